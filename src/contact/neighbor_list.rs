//! Ball–ball candidate pairs from a cell grid with a Verlet skin: built only
//! when some ball has moved more than half the skin since the last build, so
//! that every step evaluates contact geometry at the current positions without
//! searching for neighbours again.

use super::law::ContactHistory;
use super::partition::PairPartition;
use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Candidate ball pairs (i < j, different bodies), sorted, with the contact
/// history of each pair, and, per ball, the pairs it takes part in.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighborList {
    pub skin: Real,
    /// Candidate pairs [i, j], i < j, sorted lexicographically.
    pub pairs: Vec<[u32; 2]>,
    /// Contact history, one per pair (zero while apart).
    pub history: Vec<ContactHistory>,
    /// Per pair, the overlap its spheres had when bonded into a clump
    /// (empty when the world has no bonds).
    pub rest_overlap: Vec<Real>,
    /// Per ball, the range of `ball_pairs` that lists its pairs.
    pub ball_pair_start: Vec<u32>,
    /// Pair index times two, plus 1 when the ball is the pair's j side;
    /// in increasing pair order for each ball (fixed reduction order).
    pub ball_pairs: Vec<u32>,
    /// Ball positions at the last build.
    pub reference: Vec<Vec3>,
    /// At least the largest distance a ball has moved from `reference`:
    /// measured, plus each step's fastest drift since (so most steps need
    /// not compare positions with the reference).
    #[serde(default = "unknown_travel")]
    pub travel_bound: Real,
    /// Number of builds so far.
    pub builds: u64,
    /// The pairs' cut between threads, made once per build.
    #[serde(skip)]
    pub partition: Option<PairPartition>,
}

/// A checkpoint without a travel bound measures before its first step.
fn unknown_travel() -> Real {
    Real::INFINITY
}

/// Largest displacement of any ball since the positions `reference`.
pub fn max_displacement(positions: &[Vec3], reference: &[Vec3]) -> Real {
    if positions.len() != reference.len() {
        return Real::INFINITY;
    }
    positions
        .par_iter()
        .zip(reference.par_iter())
        .with_min_len(4096)
        .map(|(p, r)| p.distance_squared(*r))
        .reduce(|| 0.0, Real::max)
        .sqrt()
}

/// A uniform grid of cubic cells holding ball indices (counting sort).
struct CellGrid {
    origin: Vec3,
    inv_cell: Real,
    dims: [usize; 3],
    cell_start: Vec<u32>,
    cell_balls: Vec<u32>,
}

impl CellGrid {
    fn new(positions: &[Vec3], min_cell: Real) -> Self {
        let (lo, hi) =
            positions.iter().fold((Vec3::splat(Real::INFINITY), Vec3::splat(Real::NEG_INFINITY)), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            });
        let extent = (hi - lo).max(Vec3::splat(min_cell));
        // Cap the cell count near a few per ball so sparse scenes stay cheap.
        let max_cells = (4 * positions.len()).max(64) as Real;
        let mut cell = min_cell;
        while (extent.x / cell + 1.0) * (extent.y / cell + 1.0) * (extent.z / cell + 1.0) > max_cells {
            cell *= 1.25;
        }
        let dims = [(extent.x / cell) as usize + 1, (extent.y / cell) as usize + 1, (extent.z / cell) as usize + 1];
        let mut grid =
            CellGrid { origin: lo, inv_cell: 1.0 / cell, dims, cell_start: Vec::new(), cell_balls: Vec::new() };
        let cells: Vec<u32> = positions.iter().map(|p| grid.cell_index(grid.cell_of(*p)) as u32).collect();
        let ncell = dims[0] * dims[1] * dims[2];
        let mut start = vec![0u32; ncell + 1];
        for &c in &cells {
            start[c as usize + 1] += 1;
        }
        for k in 0..ncell {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut balls = vec![0u32; positions.len()];
        for (i, &c) in cells.iter().enumerate() {
            balls[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        grid.cell_start = start;
        grid.cell_balls = balls;
        grid
    }

    fn cell_of(&self, p: Vec3) -> [usize; 3] {
        let q = (p - self.origin) * self.inv_cell;
        [
            (q.x.max(0.0) as usize).min(self.dims[0] - 1),
            (q.y.max(0.0) as usize).min(self.dims[1] - 1),
            (q.z.max(0.0) as usize).min(self.dims[2] - 1),
        ]
    }

    fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Calls `f` with every ball in the 27 cells around `p`.
    fn for_each_near(&self, p: Vec3, mut f: impl FnMut(u32)) {
        let c = self.cell_of(p);
        let range = |k: usize, d: usize| k.saturating_sub(1)..(k + 2).min(d);
        for z in range(c[2], self.dims[2]) {
            for y in range(c[1], self.dims[1]) {
                for x in range(c[0], self.dims[0]) {
                    let cell = self.cell_index([x, y, z]);
                    let (a, b) = (self.cell_start[cell] as usize, self.cell_start[cell + 1] as usize);
                    for &j in &self.cell_balls[a..b] {
                        f(j);
                    }
                }
            }
        }
    }
}

impl NeighborList {
    pub fn new(skin: Real) -> Self {
        NeighborList { skin, ..Default::default() }
    }

    /// True when some ball may have come within reach of a pair not listed.
    pub fn is_stale(&self, positions: &[Vec3]) -> bool {
        max_displacement(positions, &self.reference) > 0.5 * self.skin
    }

    /// Rebuilds the candidate pairs and carries the history of pairs that stay.
    pub fn rebuild(&mut self, positions: &[Vec3], radii: &[Real], bodies: &[u32]) {
        let n = positions.len();
        let max_radius = radii.iter().cloned().fold(0.0, Real::max);
        let skin = self.skin;
        let pairs: Vec<[u32; 2]> = if n == 0 {
            Vec::new()
        } else {
            let grid = CellGrid::new(positions, 2.0 * max_radius + skin);
            (0..n)
                .into_par_iter()
                .with_min_len(1024)
                .fold(Vec::new, |mut out: Vec<[u32; 2]>, i| {
                    let (pi, ri, bi) = (positions[i], radii[i], bodies[i]);
                    let first = out.len();
                    grid.for_each_near(pi, |j| {
                        let j = j as usize;
                        if j > i && bodies[j] != bi {
                            let reach = ri + radii[j] + skin;
                            if pi.distance_squared(positions[j]) < reach * reach {
                                out.push([i as u32, j as u32]);
                            }
                        }
                    });
                    out[first..].sort_unstable_by_key(|p| p[1]);
                    out
                })
                .collect::<Vec<_>>()
                .concat()
        };
        // `fold` chunks are contiguous ranges of i in order, so `concat` is sorted.
        self.history = carry_history(&self.pairs, &self.history, &pairs);
        self.pairs = pairs;
        self.index_balls(n);
        self.reference = positions.to_vec();
        self.travel_bound = 0.0;
        self.builds += 1;
    }

    fn index_balls(&mut self, n: usize) {
        let mut start = vec![0u32; n + 1];
        for p in &self.pairs {
            start[p[0] as usize + 1] += 1;
            start[p[1] as usize + 1] += 1;
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; 2 * self.pairs.len()];
        for (k, p) in self.pairs.iter().enumerate() {
            for (side, &ball) in p.iter().enumerate() {
                let b = ball as usize;
                entries[fill[b] as usize] = 2 * k as u32 + side as u32;
                fill[b] += 1;
            }
        }
        self.ball_pair_start = start;
        self.ball_pairs = entries;
        self.partition = None;
    }
}

/// History of `new` pairs, copied from `old` where the pair was already listed
/// (both lists sorted).
pub fn carry_history<K: Ord + Copy>(old: &[K], old_history: &[ContactHistory], new: &[K]) -> Vec<ContactHistory> {
    let mut history = vec![ContactHistory::default(); new.len()];
    let mut k = 0;
    for (slot, key) in history.iter_mut().zip(new) {
        while k < old.len() && old[k] < *key {
            k += 1;
        }
        if k < old.len() && old[k] == *key {
            *slot = old_history[k];
        }
    }
    history
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_pairs_within_reach() {
        let mut positions = Vec::new();
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..500 {
            positions.push(Vec3::new(next(), next(), next()) * 0.3);
        }
        let radii: Vec<Real> = (0..500).map(|k| 0.008 + 0.004 * (k % 3) as Real).collect();
        let bodies: Vec<u32> = (0..500).map(|k| k / 2).collect();
        let mut list = NeighborList::new(0.002);
        list.rebuild(&positions, &radii, &bodies);
        let mut brute = Vec::new();
        for i in 0..500 {
            for j in i + 1..500 {
                let reach = radii[i] + radii[j] + 0.002;
                if bodies[i] != bodies[j] && positions[i].distance_squared(positions[j]) < reach * reach {
                    brute.push([i as u32, j as u32]);
                }
            }
        }
        assert_eq!(list.pairs, brute);
        assert_eq!(list.ball_pairs.len(), 2 * brute.len());
    }
}
