//! Where a model fails: each rig's curve split into the phases that
//! different physics govern, with the signed error of each, in numbers and
//! in words ("peak shear stress 18 % low").
//!
//! Every phase is a fit over a window ([`super::smoothing`]), and both
//! curves are measured on the measured abscissae (the simulation
//! interpolated there) with windows the measured curve sets, so a noisy
//! sample cannot decide a phase and the two sides share any bias of the
//! windows. A rig lists its phases ([`Phase`], in its
//! [`super::rig::Comparable`]); every phase lies within the range both
//! curves cover.

use super::align::Aligned;
use super::curve::Curve;
use super::metrics::{Difference, PEAK_HALF_WIDTH, range, slope, stiffness_window_end};
use super::rig::{Phase, RigKind};
use super::smoothing::{MIN_SLOPE_SAMPLES, local_linear, smoothed, smoothed_peak, window_mean, window_slope};
use crate::curve::{area, interpolate};
use crate::math::Real;
use serde::Serialize;

/// Share of the range, at its end, whose mean is the post-peak (residual) stress.
pub const RESIDUAL_FRACTION: Real = 0.2;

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
    /// Range of the smoothed measured secondary curve (its change's scale).
    secondary_scale: Option<Real>,
}

impl PhaseWindows {
    /// The windows the measured main curve `y` (and secondary curve `v`,
    /// where the rig has one) at abscissae `x` set.
    pub fn of(rig: RigKind, x: &[Real], y: &[Real], v: Option<&[Real]>) -> PhaseWindows {
        let (from, to) = (x.first().copied().unwrap_or(0.0), x.last().copied().unwrap_or(0.0));
        let half_width = PEAK_HALF_WIDTH * (to - from);
        let tail_from = to - RESIDUAL_FRACTION * (to - from);
        let has = |wanted: fn(&Phase) -> bool| rig.phases().iter().any(wanted);
        let post_peak_from = has(|p| matches!(p, Phase::Residual { .. }))
            .then(|| smoothed_peak(x, y, half_width).filter(|p| p.at < tail_from).map(|_| tail_from))
            .flatten();
        let secondary_scale = v
            .filter(|_| has(|p| matches!(p, Phase::SecondaryChange { .. })))
            .and_then(|v| smoothed(x, v, half_width))
            .map(|s| range(&s));
        let stiffness_end = has(|p| matches!(p, Phase::Stiffness { .. })).then(|| stiffness_window_end(x, y)).flatten();
        PhaseWindows { rig, from, to, stiffness_end, post_peak_from, secondary_scale }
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
        for phase in self.rig.phases() {
            match *phase {
                Phase::Stiffness { name, unit } => push(name.into(), unit, self.stiffness_end.and_then(stiffness)),
                Phase::Peak { name, unit } => push(name.into(), unit, smoothed_peak(x, y, half_width).map(|p| p.value)),
                Phase::Residual { name, unit } => {
                    if let Some(tail) = self.post_peak_from {
                        push(name.into(), unit, window_mean(x, y, tail, self.to));
                    }
                }
                Phase::SecondaryChange { name, unit } => {
                    if let (Some(v), Some(_)) = (v, self.secondary_scale) {
                        let net = local_linear(x, v, self.to, half_width)
                            .zip(local_linear(x, v, self.from, half_width))
                            .map(|(end, start)| end - start);
                        push(name.into(), unit, net);
                    }
                }
                Phase::MeanBetween { name, unit, from, to } => {
                    let from = from.unwrap_or(self.from.max(0.0));
                    if from < to && to <= self.to {
                        push(name.into(), unit, area(x, y, from, to).map(|area| area / (to - from)));
                    }
                }
                Phase::ValueBy { name, unit, at, half_width } => {
                    if let Some(&last) = x.iter().rev().find(|&&c| c <= at) {
                        push(format!("{name} {last}"), unit, local_linear(x, y, last, half_width));
                    }
                }
                Phase::LogSlope { name, unit } => {
                    let later: Vec<usize> = (0..x.len()).filter(|&k| x[k] >= (0.5 * self.to).max(1.0)).collect();
                    if later.len() >= 3 {
                        let log_n: Vec<Real> = later.iter().map(|&k| x[k].log10()).collect();
                        let values: Vec<Real> = later.iter().map(|&k| y[k]).collect();
                        push(name.into(), unit, slope(&log_n, &values));
                    }
                }
            }
        }
        out
    }

    /// What a phase's error is relative to: the measured value's magnitude,
    /// or for the secondary curve's change that curve's measured range.
    fn scale(&self, phase: &str, measured: Real) -> Real {
        let secondary = |p: &Phase| matches!(p, Phase::SecondaryChange { name, .. } if *name == phase);
        match self.secondary_scale {
            Some(scale) if self.rig.phases().iter().any(secondary) => scale,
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

/// The rig's secondary curve of `curve` at the aligned abscissae, where it has one.
fn secondary_at(pair: &Pair, curve: &Curve) -> Option<Vec<Real>> {
    let x = curve.values(&pair.rig.independent())?;
    let v = curve.values(&pair.rig.secondary()?)?;
    pair.aligned.x.iter().map(|&at| interpolate(x, v, at)).collect()
}

/// The phase errors of `pair`'s rig; a phase the curves do not reach (a
/// push that stops before 3.5 mm) is left out.
pub(super) fn phases(pair: &Pair) -> Vec<PhaseError> {
    let aligned = pair.aligned;
    let (vs, vm) = (secondary_at(pair, pair.simulated), secondary_at(pair, pair.measured));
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
