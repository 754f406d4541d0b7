//! Where an effect is tried: fixed strengths from its "off" value toward
//! each end of its plausible range, on its search scale. Fixed, not chosen
//! as the fit goes: the runs of a diagnosis then do not depend on the
//! measurements, so one set of runs serves the diagnosis, its null cases and
//! its power (see `calibration`), and every diagnosis of the same scenario
//! (a cached run is not run again). Between the tried strengths the features
//! are interpolated linearly on the search axis. Halving the gaps whose ends
//! differ by over 2 specimen sd (beyond the trials' own scatter) was tried
//! at stop 28: it fixed the cyclic box's wall friction near 0, but every
//! added trial also moves the calibration, and the limits at the ranges'
//! ends went (push test rolling resistance -0.60 -> "none"; the cyclic box's
//! stone friction -0.62 too, with a smoother change); the winner's strength
//! is refined on its own runs instead (`Axis::halfway_to_neighbours`;
//! docs/diagnosis.md, stop 28).

use super::effect::Scale;

/// Fractions of each side of the range (from "off" to that end) tried: dense
/// near "off", where the smallest detectable strength lies.
const SIDE_POINTS: [f64; 5] = [0.1, 0.25, 0.45, 0.7, 1.0];

/// A side shorter than this fraction of the range is not tried (a wall
/// friction of 0.01 has no room below it).
const SHORTEST_SIDE: f64 = 0.05;

/// Points evaluated between neighbouring tried strengths.
pub const SUBSTEPS: usize = 4;

/// An effect's strengths on its search axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Axis {
    pub scale: Scale,
    pub lo: f64,
    pub hi: f64,
    pub off: f64,
}

impl Axis {
    /// "Off" on the search axis, inside the range (an unbreakable bond's
    /// strength lies far beyond its range's top).
    pub fn origin(&self) -> f64 {
        self.to(self.off).clamp(self.to(self.lo), self.to(self.hi))
    }

    /// The range's length on the search axis.
    fn span(&self) -> f64 {
        (self.to(self.hi) - self.to(self.lo)).max(f64::MIN_POSITIVE)
    }

    pub fn to(&self, strength: f64) -> f64 {
        self.scale.to_axis(strength)
    }

    pub fn from(&self, x: f64) -> f64 {
        self.scale.from_axis(x)
    }

    /// The strengths tried, "off" excluded, in ascending order on the axis.
    pub fn grid(&self) -> Vec<f64> {
        if self.scale == Scale::Levels {
            return (self.lo.round() as i64..=self.hi.round() as i64)
                .map(|l| l as f64)
                .filter(|&l| l != self.off.round())
                .collect();
        }
        let (origin, span) = (self.origin(), self.span());
        let mut points: Vec<f64> = Vec::new();
        for end in [self.to(self.lo), self.to(self.hi)] {
            let side = end - origin;
            if side.abs() >= SHORTEST_SIDE * span {
                points.extend(SIDE_POINTS.iter().map(|f| origin + f * side));
            }
        }
        points.sort_by(f64::total_cmp);
        points.into_iter().map(|x| self.from(x)).collect()
    }

    /// How far `strength` lies from "off", as a signed fraction of the
    /// range (negative below "off").
    pub fn fraction(&self, strength: f64) -> f64 {
        (self.to(strength) - self.origin()) / self.span()
    }

    /// The share of the range the strengths from `lo` to `hi` cover.
    pub fn share_of_range(&self, lo: f64, hi: f64) -> f64 {
        (self.fraction(hi) - self.fraction(lo)).abs()
    }

    /// The strength a signed fraction of the range away from "off".
    pub fn at_fraction(&self, fraction: f64) -> f64 {
        self.from(self.origin() + fraction * self.span())
    }

    /// The strengths halfway, on the axis, from `best` to the nearest of
    /// `nodes` (axis coordinates of the tried strengths) on each side,
    /// clamped into `interval` and without `best` itself; none at whole
    /// levels (every level is tried).
    pub fn halfway_to_neighbours(&self, nodes: &[f64], best: f64, interval: (f64, f64)) -> Vec<f64> {
        if self.scale == Scale::Levels {
            return Vec::new();
        }
        let x = self.to(best);
        let gap = 1e-9 * self.span();
        let below = nodes.iter().copied().filter(|n| *n < x - gap).fold(f64::NEG_INFINITY, f64::max);
        let above = nodes.iter().copied().filter(|n| *n > x + gap).fold(f64::INFINITY, f64::min);
        let (lo, hi) = (self.to(interval.0).min(self.to(interval.1)), self.to(interval.0).max(self.to(interval.1)));
        [below, above]
            .into_iter()
            .filter(|n| n.is_finite())
            .map(|n| (0.5 * (n + x)).clamp(lo, hi))
            .filter(|m| (m - x).abs() > gap)
            .map(|m| self.from(m))
            .collect()
    }

    /// The signed fractions of the range each side reaches (one or two).
    pub fn sides(&self) -> Vec<f64> {
        let (origin, span) = (self.origin(), self.span());
        [self.to(self.lo), self.to(self.hi)]
            .into_iter()
            .map(|end| (end - origin) / span)
            .filter(|f| f.abs() >= SHORTEST_SIDE)
            .collect()
    }
}

/// The points a profile is evaluated at, given the axis coordinates of the
/// strengths that ran (ascending): each of them, with [`SUBSTEPS`]
/// interpolated between neighbours (none between whole levels).
pub fn profile_points(nodes: &[f64], levels: bool) -> Vec<ProfilePoint> {
    let substeps = if levels { 0 } else { SUBSTEPS };
    let mut out = Vec::new();
    for (i, &x) in nodes.iter().enumerate() {
        out.push(ProfilePoint { x, from: i, to: i, weight: 0.0 });
        if let Some(&next) = nodes.get(i + 1) {
            for s in 1..=substeps {
                let weight = s as f64 / (substeps + 1) as f64;
                out.push(ProfilePoint { x: x + weight * (next - x), from: i, to: i + 1, weight });
            }
        }
    }
    out
}

/// A point of an effect's profile between two strengths that ran.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// On the search axis.
    pub x: f64,
    /// Indices of the neighbouring nodes.
    pub from: usize,
    pub to: usize,
    /// Weight of `to`.
    pub weight: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_run_from_off_toward_each_end() {
        let rolling = Axis { scale: Scale::Linear, lo: 0.0, hi: 0.5, off: 0.0 };
        let g = rolling.grid();
        assert_eq!(g.len(), 5);
        assert!((g[0] - 0.05).abs() < 1e-12 && (g[4] - 0.5).abs() < 1e-12, "{g:?}");
        assert_eq!(rolling.sides(), vec![1.0]);
        let friction = Axis { scale: Scale::Linear, lo: 0.2, hi: 1.0, off: 0.7 };
        assert_eq!(friction.grid().len(), 10);
        assert!((friction.fraction(0.5) + 0.25).abs() < 1e-12);
        assert!((friction.at_fraction(0.25) - 0.9).abs() < 1e-12);
        // The share of the range an interval covers, on the axis's own scale.
        assert!((friction.share_of_range(0.5, 0.9) - 0.5).abs() < 1e-12);
        let stiffness = Axis { scale: Scale::Log, lo: 0.33, hi: 3.0, off: 1.0 };
        assert!((stiffness.share_of_range(0.33, 3.0) - 1.0).abs() < 1e-12);
        assert!((stiffness.share_of_range(1.0, 3.0) - 3f64.ln() / (3.0f64 / 0.33).ln()).abs() < 1e-12);
        // An unbreakable bond lies beyond the range: the grid starts at its top.
        let bonds = Axis { scale: Scale::Log, lo: 1e4, hi: 1e8, off: 1e12 };
        let g = bonds.grid();
        assert!((g[4] / 10f64.powf(7.6) - 1.0).abs() < 1e-9 && (g[0] / 1e4 - 1.0).abs() < 1e-9, "{g:?}");
        let shape = Axis { scale: Scale::Levels, lo: 0.0, hi: 2.0, off: 0.0 };
        assert_eq!(shape.grid(), vec![1.0, 2.0]);
        assert_eq!(profile_points(&[0.0, 1.0, 2.0], true).len(), 3);
    }

    /// The cyclic box's wall friction (stop 27): fitted at 0.024 between
    /// tried 0 and 0.12, interval 0-0.06: halfway down is 0.012, halfway up
    /// 0.072 clamped to the interval's 0.06; at a tried end only the inner
    /// side remains; none at whole levels.
    #[test]
    fn halfway_strengths_lie_between_the_fit_and_its_tried_neighbours() {
        let wall = Axis { scale: Scale::Linear, lo: 0.0, hi: 0.7, off: 0.4 };
        let nodes = [0.0, 0.12, 0.22, 0.4];
        let got = wall.halfway_to_neighbours(&nodes, 0.024, (0.0, 0.06));
        assert_eq!(got.len(), 2, "{got:?}");
        assert!((got[0] - 0.012).abs() < 1e-12 && (got[1] - 0.06).abs() < 1e-12, "{got:?}");
        let end = wall.halfway_to_neighbours(&nodes, 0.0, (0.0, 0.3));
        assert_eq!(end.len(), 1);
        assert!((end[0] - 0.06).abs() < 1e-12, "{end:?}");
        let stiffness = Axis { scale: Scale::Log, lo: 0.33, hi: 3.0, off: 1.0 };
        let log = stiffness.halfway_to_neighbours(&[0.0, 3f64.ln()], 1.5, (0.33, 3.0));
        assert!((log[0] - 1.5f64.sqrt()).abs() < 1e-12 && (log[1] - 4.5f64.sqrt()).abs() < 1e-12, "{log:?}");
        let shape = Axis { scale: Scale::Levels, lo: 0.0, hi: 2.0, off: 0.0 };
        assert!(shape.halfway_to_neighbours(&[0.0, 1.0, 2.0], 1.0, (0.0, 2.0)).is_empty());
    }

    #[test]
    fn profile_points_interpolate_between_neighbours() {
        let points = profile_points(&[0.0, 0.05, 0.125], false);
        assert_eq!(points.len(), 3 + 2 * SUBSTEPS);
        let p = points[1];
        assert_eq!((p.from, p.to), (0, 1));
        assert!((p.x - 0.05 * p.weight).abs() < 1e-12);
    }
}
