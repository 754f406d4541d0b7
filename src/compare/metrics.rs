//! Measures of misfit between a simulated and a measured curve, and the rig
//! summaries that are compared (Mohr–Coulomb line, settlement per cycle
//! range; LRF3.5 is [`crate::curve::lrf35`], which the push test reports
//! too). Every error is simulated minus measured: positive means the model is
//! high.

use super::smoothing;
use crate::math::Real;
use serde::Serialize;

/// A simulated value against its measured one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Difference {
    pub simulated: Real,
    pub measured: Real,
    /// `simulated - measured`.
    pub difference: Real,
    /// `100 difference / scale`; None when the scale is zero.
    pub percent: Option<Real>,
}

impl Difference {
    /// The difference relative to `scale` (a measured magnitude or range).
    pub fn new(simulated: Real, measured: Real, scale: Real) -> Difference {
        let difference = simulated - measured;
        Difference { simulated, measured, difference, percent: (scale > 0.0).then(|| 100.0 * difference / scale) }
    }

    /// The difference relative to the measured value's magnitude.
    pub fn relative(simulated: Real, measured: Real) -> Difference {
        Difference::new(simulated, measured, measured.abs())
    }
}

/// The largest value of a curve and where it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    pub at: Real,
    pub value: Real,
}

/// The maximum of `y` (the first on ties); None for an empty curve.
pub fn peak(x: &[Real], y: &[Real]) -> Option<Peak> {
    let k = (0..y.len()).reduce(|best, k| if y[k] > y[best] { k } else { best })?;
    Some(Peak { at: x[k], value: y[k] })
}

/// Root mean square of `simulated - measured` (equal lengths, not empty).
pub fn rmse(simulated: &[Real], measured: &[Real]) -> Real {
    let sum: Real = simulated.iter().zip(measured).map(|(s, m)| (s - m).powi(2)).sum();
    (sum / measured.len() as Real).sqrt()
}

/// RMSE normalised by the measured range (max - min), so curves of any
/// scale and sign compare; None when the measured curve is flat.
pub fn nrmse(simulated: &[Real], measured: &[Real]) -> Option<Real> {
    let range = range(measured);
    (range > 0.0).then(|| rmse(simulated, measured) / range)
}

/// Mean of `simulated - measured`: the bias, in the channel's unit.
pub fn mean_error(simulated: &[Real], measured: &[Real]) -> Real {
    let sum: Real = simulated.iter().zip(measured).map(|(s, m)| s - m).sum();
    sum / measured.len() as Real
}

/// `max - min` of `values` (0 when empty).
pub fn range(values: &[Real]) -> Real {
    let max = values.iter().copied().fold(Real::NEG_INFINITY, Real::max);
    let min = values.iter().copied().fold(Real::INFINITY, Real::min);
    if values.is_empty() { 0.0 } else { max - min }
}

pub fn mean(values: &[Real]) -> Real {
    values.iter().sum::<Real>() / values.len() as Real
}

/// Fraction of the rise to the peak over which the initial stiffness is
/// taken: 30 % lies on the near-linear start of shear and push curves
/// whatever the box size, where a fixed displacement (1 mm) would not.
pub const STIFFNESS_FRACTION: Real = 0.3;

/// Half-width of the smoothing that finds the peak and the stiffness
/// window, as a fraction of the curve's span: wide enough to average a few
/// samples on a lab's thinned record, narrow enough to keep a shear peak.
pub const PEAK_HALF_WIDTH: Real = 0.06;

/// Where the initial-stiffness window of a curve ends: where the smoothed
/// curve first reaches [`STIFFNESS_FRACTION`] of its rise from the start to
/// its smoothed peak. None when it does not rise.
pub fn stiffness_window_end(x: &[Real], y: &[Real]) -> Option<Real> {
    let half_width = PEAK_HALF_WIDTH * (x.last()? - x.first()?);
    let s = smoothing::smoothed(x, y, half_width)?;
    let top = s.iter().copied().fold(Real::NEG_INFINITY, Real::max);
    let level = s[0] + STIFFNESS_FRACTION * (top - s[0]);
    if level <= s[0] {
        return None;
    }
    let k = s.iter().position(|&v| v >= level)?;
    Some(x[k])
}

/// Initial stiffness: the least-squares slope of the samples from the start
/// to [`stiffness_window_end`] (at least [`smoothing::MIN_SLOPE_SAMPLES`]),
/// so no single sample decides it. None when the curve does not rise.
pub fn initial_stiffness(x: &[Real], y: &[Real]) -> Option<Real> {
    let end = stiffness_window_end(x, y)?;
    smoothing::window_slope(x, y, x[0], end, smoothing::MIN_SLOPE_SAMPLES)
}

/// A Mohr–Coulomb envelope tau = c + sigma tan(phi).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MohrCoulomb {
    pub friction_angle_deg: Real,
    pub cohesion_kpa: Real,
    /// Number of (sigma, tau) points fitted.
    pub points: usize,
}

/// Least-squares line through (normal stress, peak shear stress) points in
/// kPa; None unless two normal stresses differ.
pub fn mohr_coulomb(points: &[(Real, Real)]) -> Option<MohrCoulomb> {
    let sigma: Vec<Real> = points.iter().map(|p| p.0).collect();
    let tau: Vec<Real> = points.iter().map(|p| p.1).collect();
    let tan_phi = slope(&sigma, &tau)?;
    Some(MohrCoulomb {
        friction_angle_deg: tan_phi.atan().to_degrees(),
        cohesion_kpa: mean(&tau) - tan_phi * mean(&sigma),
        points: points.len(),
    })
}

/// Least-squares slope of `y` on `x` (centred sums, so that large offsets
/// lose no digits); None unless two `x` differ.
pub fn slope(x: &[Real], y: &[Real]) -> Option<Real> {
    if x.is_empty() {
        return None;
    }
    let (mx, my) = (mean(x), mean(y));
    let sxx: Real = x.iter().map(|xi| (xi - mx).powi(2)).sum();
    let sxy: Real = x.iter().zip(y).map(|(xi, yi)| (xi - mx) * (yi - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Settlement error over a decade of cycles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleRange {
    pub from_cycle: u64,
    pub to_cycle: u64,
    /// Cycles of the range present in both curves.
    pub cycles: usize,
    /// Mean settlement over those cycles (mm), simulated against measured;
    /// the percent is relative to the measured mean.
    #[serde(flatten)]
    pub settlement: Difference,
}

/// Settlement error per decade of cycles (1–10, 11–100, 101–1000, ...) from
/// aligned per-cycle settlement: decades weigh early compaction and
/// long-term accumulation alike, where one mean over all cycles would be
/// ruled by the many late ones.
pub fn settlement_by_cycle_range(cycles: &[Real], simulated: &[Real], measured: &[Real]) -> Vec<CycleRange> {
    let last = cycles.iter().copied().fold(0.0, Real::max);
    let mut ranges = Vec::new();
    let (mut from, mut to) = (1u64, 10u64);
    while from as Real <= last {
        let picked: Vec<usize> =
            (0..cycles.len()).filter(|&k| cycles[k] >= from as Real && cycles[k] <= to as Real).collect();
        if !picked.is_empty() {
            let s: Vec<Real> = picked.iter().map(|&k| simulated[k]).collect();
            let m: Vec<Real> = picked.iter().map(|&k| measured[k]).collect();
            ranges.push(CycleRange {
                from_cycle: from,
                to_cycle: to,
                cycles: picked.len(),
                settlement: Difference::relative(mean(&s), mean(&m)),
            });
        }
        (from, to) = (to + 1, to * 10);
    }
    ranges
}
