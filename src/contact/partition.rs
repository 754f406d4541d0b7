//! How a force pass shares the ball–ball pairs between threads and still sums
//! every ball's force in pair order, as one thread does. The pairs are cut
//! into contiguous ranges, one per task. A ball whose pairs all lie in one
//! range is summed by that range's task straight into its accumulator; a
//! ball whose pairs straddle a cut (a "boundary" ball: pairs are sorted by
//! their first ball, so with balls numbered roughly by position these are
//! few) has its pairs' forces stored and gathered afterwards, in pair order.
//! Any number of ranges gives the same additions in the same order.

use super::law::ContactHistory;
use super::neighbor_list::NeighborList;

/// The cut of one neighbour list into `ranges()` ranges.
#[derive(Debug, Clone, Default)]
pub struct PairPartition {
    /// The number of ranges asked for (there may be fewer pairs).
    pub requested: usize,
    /// Range t holds pairs cuts[t]..cuts[t + 1].
    pub cuts: Vec<usize>,
    /// Per ball: its pairs lie in more than one range.
    pub boundary: Vec<bool>,
    /// The boundary balls, ascending.
    pub boundary_balls: Vec<u32>,
}

impl PairPartition {
    /// Cuts `list` into `ranges` ranges of (nearly) equal cost: a touching
    /// pair (one with contact history) costs about four times a pair apart.
    pub fn new(list: &NeighborList, requested: usize) -> Self {
        let pairs = list.pairs.len();
        let ranges = requested.clamp(1, pairs.max(1));
        let cost = |k: usize| if list.history[k] == ContactHistory::default() { 1 } else { 4 };
        let total: usize = (0..pairs).map(cost).sum();
        let mut cuts = vec![0];
        let mut spent = 0;
        for k in 0..pairs {
            if spent * ranges >= cuts.len() * total && cuts.len() < ranges {
                cuts.push(k);
            }
            spent += cost(k);
        }
        cuts.push(pairs);
        let range_of = |pair: usize| cuts.partition_point(|&cut| cut <= pair) - 1;
        let balls = list.ball_pair_start.len().saturating_sub(1);
        let mut boundary = vec![false; balls];
        let mut boundary_balls = Vec::new();
        for (ball, flag) in boundary.iter_mut().enumerate() {
            let (lo, hi) = (list.ball_pair_start[ball] as usize, list.ball_pair_start[ball + 1] as usize);
            if lo == hi {
                continue;
            }
            // Entries are pair index * 2 (+1), ascending: the first and last
            // bound the ball's pairs.
            let (first, last) = ((list.ball_pairs[lo] >> 1) as usize, (list.ball_pairs[hi - 1] >> 1) as usize);
            if range_of(first) != range_of(last) {
                *flag = true;
                boundary_balls.push(ball as u32);
            }
        }
        PairPartition { requested, cuts, boundary, boundary_balls }
    }

    pub fn ranges(&self) -> usize {
        self.cuts.len() - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// A row of touching balls: ball k pairs with k - 1 and k + 1.
    fn row(n: usize) -> NeighborList {
        let positions: Vec<Vec3> = (0..n).map(|k| Vec3::new(k as f64, 0.0, 0.0)).collect();
        let radii = vec![0.5; n];
        let bodies: Vec<u32> = (0..n as u32).collect();
        let mut list = NeighborList::new(0.1);
        list.rebuild(&positions, &radii, &bodies);
        list
    }

    #[test]
    fn only_balls_at_a_cut_are_boundary() {
        let list = row(10);
        assert_eq!(list.pairs.len(), 9);
        let one = PairPartition::new(&list, 1);
        assert!(one.boundary_balls.is_empty());
        // Nine pairs of equal cost: cuts at 0, 5, 9; pair 4 is [4, 5] and
        // pair 5 is [5, 6], so ball 5 straddles the cut.
        let two = PairPartition::new(&list, 2);
        assert_eq!(two.cuts, vec![0, 5, 9]);
        assert_eq!(two.boundary_balls, vec![5]);
        assert_eq!(two.boundary.iter().filter(|&&b| b).count(), 1);
    }

    #[test]
    fn more_ranges_than_pairs_leave_none_empty() {
        let list = row(3);
        let p = PairPartition::new(&list, 8);
        assert_eq!(p.ranges(), 2);
        assert_eq!(p.boundary_balls, vec![1]);
    }
}
