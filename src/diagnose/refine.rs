//! Trials added where an effect's response changes most. A fixed grid misses a
//! response that changes in a short stretch of the range: the cyclic box's
//! sleeper settles 70 mm at wall friction 0 and 0.03 (its bed pushed out
//! from under it), 36-52 mm at 0.06 and 25-47 mm at 0.12 (four specimens
//! each), and with trials only at 0 and 0.12 labs at 0.016-0.03 were fitted
//! anywhere from 0.02 to 0.1. Where the model's own runs show a gap in the
//! grid whose change is resolved beyond the scatter between trials, a trial
//! goes at the middle of the gap of largest change, at most [`ROUNDS`] times
//! per side. Only for trials that prepare their own specimens: those that
//! continue the baseline's specimen change smoothly with strength (common
//! random numbers), and a line between them strays little. The choice reads the simulated main
//! curves only, never the measurements, so one set of runs still serves
//! every diagnosis of a scenario (see `grid`).

use crate::compare::rig::MainCurve;
use crate::curve::interpolate;
use crate::math::Real;

/// Trials added per side, at most (each halves the gap of largest change).
pub const ROUNDS: usize = 2;

/// A gap is halved where the main curve changes across it by this many
/// times the scatter between two trials that prepare their own specimens
/// (sqrt(2) specimen sd): there a straight line between its ends can stray
/// by more than that scatter. Measured on the cyclic box's wall friction
/// (seed 5, specimen sd 6.0 mm): the gap 0-0.12 changes 20.8 mm RMS, the
/// others 2.5-15.1 mm (packings, not wall friction: 0.36 against 0.30 is
/// 15.1, 0.30 against 0.22 is 5.9).
const RESOLVED: Real = 2.0;

/// One tried strength's main curves (one per measured curve key), at `x`
/// on the search axis.
pub struct Node<'a> {
    pub x: Real,
    pub curves: &'a [MainCurve],
}

/// The squared differences between two runs' main curves, key by key, over
/// the x both cover (`b` interpolated at `a`'s points).
fn squared_differences(a: &[MainCurve], b: &[MainCurve]) -> Vec<Real> {
    a.iter()
        .zip(b)
        .flat_map(|(a, b)| {
            a.x.iter().zip(&a.y).filter_map(|(&x, &y)| interpolate(&b.x, &b.y, x).map(|v| (v - y).powi(2)))
        })
        .collect()
}

/// The RMS difference between two runs' main curves, or None where they
/// share no point.
pub fn rms_difference(a: &[MainCurve], b: &[MainCurve]) -> Option<Real> {
    let squares = squared_differences(a, b);
    (!squares.is_empty()).then(|| (squares.iter().sum::<Real>() / squares.len() as Real).sqrt())
}

/// The specimens' standard deviation about their mean curve (RMS over the
/// first specimen's points, every key), or None with fewer than two.
pub fn specimen_sd(specimens: &[&[MainCurve]]) -> Option<Real> {
    let first = specimens.first()?;
    if specimens.len() < 2 {
        return None;
    }
    let mut sum = 0.0;
    let mut count = 0usize;
    for (key, curve) in first.iter().enumerate() {
        for (&x, &y) in curve.x.iter().zip(&curve.y) {
            let others = specimens[1..].iter().map(|s| s.get(key).and_then(|c| interpolate(&c.x, &c.y, x)));
            let Some(values) = std::iter::once(Some(y)).chain(others).collect::<Option<Vec<Real>>>() else { continue };
            let m = values.len() as Real;
            let mean = values.iter().sum::<Real>() / m;
            sum += values.iter().map(|v| (v - mean).powi(2)).sum::<Real>() / (m - 1.0);
            count += 1;
        }
    }
    (count > 0).then(|| (sum / count as Real).sqrt())
}

/// The middle of the gap of largest change on each side of `origin`,
/// where that change is resolved (see [`RESOLVED`]). `nodes` holds "off"
/// (at `origin`) and every trial that ran, in any order.
pub fn coarse_gaps(nodes: &[Node], origin: Real, sd: Real) -> Vec<Real> {
    let between = std::f64::consts::SQRT_2 * sd;
    let mut out = Vec::new();
    for side in [-1.0, 1.0] {
        let mut on: Vec<&Node> = nodes.iter().filter(|n| (n.x - origin) * side >= 0.0).collect();
        on.sort_by(|a, b| ((a.x - origin) * side).total_cmp(&((b.x - origin) * side)));
        let largest = on
            .windows(2)
            .filter_map(|w| rms_difference(w[0].curves, w[1].curves).map(|d| (d, 0.5 * (w[0].x + w[1].x))))
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((d, middle)) = largest
            && d >= RESOLVED * between
        {
            out.push(middle);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(level: Real) -> [MainCurve; 1] {
        [MainCurve { column: "y".into(), x: vec![0.0, 1.0, 2.0], y: vec![level; 3] }]
    }

    /// A response that drops 50 between 0 and 0.12 and 5 over the rest of
    /// its side (off at 0.4) is refined at 0.06; nothing is refined where
    /// the largest change (2) is within twice the scatter between two
    /// trials (sd 1: 2.83).
    #[test]
    fn only_a_resolved_change_is_halved() {
        let c = [flat(70.0), flat(20.0), flat(17.0), flat(15.0)];
        let nodes = [
            Node { x: 0.0, curves: &c[0] },
            Node { x: 0.12, curves: &c[1] },
            Node { x: 0.3, curves: &c[2] },
            Node { x: 0.4, curves: &c[3] },
        ];
        let got = coarse_gaps(&nodes, 0.4, 1.0);
        assert_eq!(got.len(), 1);
        assert!((got[0] - 0.06).abs() < 1e-12, "{got:?}");
        let small = [flat(2.0), flat(0.0), flat(0.0), flat(0.0)];
        let nodes: Vec<Node> = small.iter().enumerate().map(|(k, c)| Node { x: 0.1 * k as Real, curves: c }).collect();
        assert!(coarse_gaps(&nodes, 0.3, 1.0).is_empty());
    }

    /// Specimens 1 and 3 everywhere: sd sqrt(2); curves on different x are
    /// compared where both are defined.
    #[test]
    fn scatter_and_differences_use_the_shared_points() {
        let (a, b) = (flat(1.0), flat(3.0));
        assert!((specimen_sd(&[&a, &b]).unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!(specimen_sd(&[&a]).is_none());
        let shifted = [MainCurve { column: "y".into(), x: vec![1.0, 5.0], y: vec![3.0, 3.0] }];
        assert_eq!(rms_difference(&a, &shifted), Some(2.0));
        let apart = [MainCurve { column: "y".into(), x: vec![10.0, 11.0], y: vec![0.0, 0.0] }];
        assert_eq!(rms_difference(&a, &apart), None);
    }
}
