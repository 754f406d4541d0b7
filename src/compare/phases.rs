//! Where a model fails: each rig's curve split into the phases that
//! different physics govern, with the signed error of each, in numbers and
//! in words ("peak shear stress 18 % low").
//!
//! Every phase is a fit over a window ([`super::smoothing`]), and both
//! curves are measured on the measured abscissae (the simulation
//! interpolated there) with windows the measured curve sets, so a noisy
//! sample cannot decide a phase and the two sides share any bias of the
//! windows. Phases, all within the range both curves cover:
//! - direct shear: pre-peak stiffness (the least-squares slope from the
//!   start to where the smoothed measured curve reaches 30 % of its rise to
//!   its peak), peak shear stress (the peak of the smoothed curve), post-peak
//!   shear stress (the mean over the last fifth of the range, when that
//!   lies past the measured peak: the residual), dilation (net vertical
//!   displacement between the smoothed ends, relative to the smoothed
//!   measured range, since the net value of a contract-then-dilate curve
//!   can be near zero);
//! - push test: initial stiffness (as above), mean force up to 1 mm, mean
//!   force from 1 to 3.5 mm (the two parts of LRF3.5, kept apart to tell
//!   early contact stiffness from shoulder and crib resistance);
//! - cyclic box: permanent settlement by cycle 10 (the rapid compaction
//!   stage; the smoothed value there), and the long-term rate: the slope of
//!   permanent settlement against log10(cycle) over the later half of the
//!   cycles. Box-test settlement grows about linearly in log N once
//!   compaction is done, so mm per decade stays steady where mm per cycle
//!   keeps falling with N, and the later half keeps the fit clear of the
//!   first cycles.

use super::align::Aligned;
use super::curve::Curve;
use super::metrics::{Difference, PEAK_HALF_WIDTH, range, slope, stiffness_window_end};
use super::rig::{RigKind, vertical_displacement};
use super::smoothing::{MIN_SLOPE_SAMPLES, local_linear, smoothed, smoothed_peak, window_mean, window_slope};
use crate::curve::{area, interpolate};
use crate::math::Real;
use serde::Serialize;

/// Share of the range, at its end, whose mean is the post-peak (residual) stress.
pub const RESIDUAL_FRACTION: Real = 0.2;

/// Last cycle of the cyclic box's first-cycles phase.
pub const FIRST_CYCLES: Real = 10.0;

/// The signed error of one phase of one curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseError {
    /// The phase in words (`peak shear stress`).
    pub phase: String,
    /// Unit of the simulated and measured values (`kPa/mm`).
    pub unit: String,
    #[serde(flatten)]
    pub error: Difference,
    /// The error in words (`peak shear stress 18 % low`).
    pub words: String,
}

impl PhaseError {
    fn new(phase: impl Into<String>, unit: &str, error: Difference) -> PhaseError {
        let phase = phase.into();
        PhaseError { words: words(&phase, unit, &error), phase, unit: unit.to_string(), error }
    }
}

/// A phase's value on one curve.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseValue {
    pub phase: String,
    pub unit: &'static str,
    pub value: Real,
}

/// The windows of a rig's phases, set by the measured curve on its own
/// abscissae (within the overlap) and applied alike to every curve resampled
/// there: which phases exist, and where each one's window lies.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseWindows {
    rig: RigKind,
    from: Real,
    to: Real,
    /// End of the initial-stiffness window.
    stiffness_end: Option<Real>,
    /// Start of the post-peak window, where the measured peak comes before it.
    post_peak_from: Option<Real>,
    /// Range of the smoothed measured vertical displacement (the dilation's scale).
    dilation_scale: Option<Real>,
}

impl PhaseWindows {
    /// The windows the measured main curve `y` (and vertical displacement
    /// `v`, direct shear) at abscissae `x` set.
    pub fn of(rig: RigKind, x: &[Real], y: &[Real], v: Option<&[Real]>) -> PhaseWindows {
        let (from, to) = (x.first().copied().unwrap_or(0.0), x.last().copied().unwrap_or(0.0));
        let half_width = PEAK_HALF_WIDTH * (to - from);
        let tail_from = to - RESIDUAL_FRACTION * (to - from);
        let post_peak_from = (rig == RigKind::DirectShear)
            .then(|| smoothed_peak(x, y, half_width).filter(|p| p.at < tail_from).map(|_| tail_from))
            .flatten();
        let dilation_scale =
            v.filter(|_| rig == RigKind::DirectShear).and_then(|v| smoothed(x, v, half_width)).map(|s| range(&s));
        let stiffness_end = (rig != RigKind::CyclicBox).then(|| stiffness_window_end(x, y)).flatten();
        PhaseWindows { rig, from, to, stiffness_end, post_peak_from, dilation_scale }
    }

    /// The phase values of the curve `y` (and `v`) at the abscissae the
    /// windows were set on.
    pub fn values(&self, x: &[Real], y: &[Real], v: Option<&[Real]>) -> Vec<PhaseValue> {
        let mut out = Vec::new();
        let mut push = |phase: String, unit: &'static str, value: Option<Real>| {
            if let Some(value) = value.filter(|v| v.is_finite()) {
                out.push(PhaseValue { phase, unit, value });
            }
        };
        let stiffness = |end: Real| window_slope(x, y, self.from, end, MIN_SLOPE_SAMPLES);
        let half_width = PEAK_HALF_WIDTH * (self.to - self.from);
        match self.rig {
            RigKind::DirectShear => {
                push("pre-peak stiffness".into(), "kPa/mm", self.stiffness_end.and_then(stiffness));
                push("peak shear stress".into(), "kPa", smoothed_peak(x, y, half_width).map(|p| p.value));
                if let Some(tail) = self.post_peak_from {
                    push("post-peak shear stress".into(), "kPa", window_mean(x, y, tail, self.to));
                }
                if let (Some(v), Some(_)) = (v, self.dilation_scale) {
                    let net = local_linear(x, v, self.to, half_width)
                        .zip(local_linear(x, v, self.from, half_width))
                        .map(|(end, start)| end - start);
                    push("dilation".into(), "mm", net);
                }
            }
            RigKind::PushTest => {
                push("initial stiffness".into(), "kN/mm", self.stiffness_end.and_then(stiffness));
                let start = self.from.max(0.0);
                for (phase, a, b) in [("force up to 1 mm", start, 1.0), ("force from 1 to 3.5 mm", 1.0, 3.5)] {
                    if a < b && b <= self.to {
                        push(phase.into(), "kN", area(x, y, a, b).map(|area| area / (b - a)));
                    }
                }
            }
            RigKind::CyclicBox => {
                if let Some(&at) = x.iter().rev().find(|&&c| c <= FIRST_CYCLES) {
                    // Two cycles either side: the compaction curve bends too
                    // sharply there for a window on the span's scale.
                    let half_width = 0.2 * FIRST_CYCLES;
                    push(format!("settlement by cycle {at}"), "mm", local_linear(x, y, at, half_width));
                }
                let later: Vec<usize> = (0..x.len()).filter(|&k| x[k] >= (0.5 * self.to).max(1.0)).collect();
                if later.len() >= 3 {
                    let log_n: Vec<Real> = later.iter().map(|&k| x[k].log10()).collect();
                    let values: Vec<Real> = later.iter().map(|&k| y[k]).collect();
                    push("long-term settlement rate".into(), "mm/decade", slope(&log_n, &values));
                }
            }
        }
        out
    }

    /// What a phase's error is relative to: the measured value's magnitude,
    /// or for the dilation the measured vertical displacement's range.
    fn scale(&self, phase: &str, measured: Real) -> Real {
        match (phase, self.dilation_scale) {
            ("dilation", Some(scale)) => scale,
            _ => measured.abs(),
        }
    }
}

/// The two curves of one comparison, as the phases need them.
pub(super) struct Pair<'a> {
    pub rig: RigKind,
    pub simulated: &'a Curve,
    pub measured: &'a Curve,
    pub aligned: &'a Aligned,
}

/// The vertical displacement of `curve` at the aligned abscissae, where it has one.
fn vertical_at(pair: &Pair, curve: &Curve) -> Option<Vec<Real>> {
    let x = curve.values(&pair.rig.independent())?;
    let v = curve.values(&vertical_displacement())?;
    pair.aligned.x.iter().map(|&at| interpolate(x, v, at)).collect()
}

/// The phase errors of `pair`'s rig; a phase the curves do not reach (a
/// push that stops before 3.5 mm) is left out.
pub(super) fn phases(pair: &Pair) -> Vec<PhaseError> {
    let aligned = pair.aligned;
    let (vs, vm) = (vertical_at(pair, pair.simulated), vertical_at(pair, pair.measured));
    let (vs, vm) = if vs.is_some() && vm.is_some() { (vs, vm) } else { (None, None) };
    let windows = PhaseWindows::of(pair.rig, &aligned.x, &aligned.measured, vm.as_deref());
    let simulated = windows.values(&aligned.x, &aligned.simulated, vs.as_deref());
    let measured = windows.values(&aligned.x, &aligned.measured, vm.as_deref());
    simulated
        .into_iter()
        .filter_map(|s| {
            let m = measured.iter().find(|m| m.phase == s.phase)?;
            let error = Difference::new(s.value, m.value, windows.scale(&s.phase, m.value));
            Some(PhaseError::new(s.phase, s.unit, error))
        })
        .collect()
}

/// The phases of one curve as a sentence: "at 100 kPa: peak shear stress
/// 18 % low; dilation 40 % low".
pub fn sentence(label: &str, phases: &[PhaseError]) -> String {
    let list = phases.iter().map(|p| p.words.as_str()).collect::<Vec<_>>().join("; ");
    if label.is_empty() { list } else { format!("at {label}: {list}") }
}

/// An error in words from its sign and magnitude: percent when there is a
/// scale, else the difference in `unit`.
pub fn words(phase: &str, unit: &str, error: &Difference) -> String {
    let side = |value: Real| if value > 0.0 { "high" } else { "low" };
    match error.percent {
        Some(p) if p.abs() < 0.5 => format!("{phase} within 0.5 %"),
        Some(p) => format!("{phase} {:.0} % {}", p.abs(), side(p)),
        None if error.difference == 0.0 => format!("{phase} exact"),
        None => format!("{phase} {:.3} {unit} {}", error.difference.abs(), side(error.difference)),
    }
}
