//! The result of a comparison: per-curve metrics, phase errors and headline
//! numbers, as JSON (serde) and as text for the terminal.

use super::align::Coverage;
use super::measured::Conversion;
use super::metrics::{CycleRange, Difference, MohrCoulomb, Peak};
use super::phases::PhaseError;
use super::rig::RigKind;
use crate::math::Real;
use crate::output::Channel;
use serde::Serialize;
use std::fmt::Write;

/// Weight of the mean absolute phase error against the main-channel NRMSE
/// in [`Comparison::headline_error`]: both are fractions (of the measured
/// range, of the measured phase value), and one half lets the whole-curve
/// fit lead while a curve that is right on average but wrong in its phases
/// still scores badly.
pub const PHASE_WEIGHT: Real = 0.5;

/// Point-by-point fit of one channel over the overlap.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelFit {
    pub column: String,
    /// Measured samples compared.
    pub points: usize,
    /// In the channel's unit.
    pub rmse: Real,
    /// RMSE over the measured range; None when the measured channel is flat.
    pub nrmse: Option<Real>,
    /// Mean of simulated - measured, in the channel's unit (the bias).
    pub mean_error: Real,
}

/// Peaks of the main channel over the overlap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeakComparison {
    pub simulated: Peak,
    pub measured: Peak,
    /// Peak values; the percent is the peak error relative to the measured peak.
    pub error: Difference,
}

/// One simulated curve against its measured one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveComparison {
    /// `200 kPa`, or "" for a file of one curve.
    pub label: String,
    pub key: Option<Real>,
    pub simulated_source: String,
    pub coverage: Coverage,
    /// The main channel (`shear_stress_kPa`; per-cycle permanent settlement
    /// for the cyclic box); its NRMSE is always defined.
    pub main: ChannelFit,
    pub peak: PeakComparison,
    /// The rig's other channels that both sides have.
    pub channels: Vec<ChannelFit>,
    /// Direct shear: normal stress (kPa) at the peak, from the
    /// `normal_stress_kPa` channel or else the curve key.
    pub normal_stress: Option<Difference>,
    /// Push test: LRF3.5 (kN mm), when both curves reach 3.5 mm.
    pub lrf35: Option<Difference>,
    /// Cyclic box: mean permanent settlement per decade of cycles.
    pub cycle_ranges: Vec<CycleRange>,
    pub phases: Vec<PhaseError>,
    /// The phase errors as one sentence.
    pub summary: String,
}

/// Mohr–Coulomb envelopes of the peaks, model against measurement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MohrCoulombComparison {
    pub simulated: MohrCoulomb,
    pub measured: MohrCoulomb,
    /// Simulated minus measured friction angle, degrees.
    pub friction_angle_error_deg: Real,
    /// Simulated minus measured cohesion, kPa.
    pub cohesion_error_kpa: Real,
}

/// The headline numbers (see [`Comparison::headline_error`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Headline {
    pub error: Real,
    /// Mean over curves of the main channel's NRMSE.
    pub mean_nrmse: Real,
    /// Mean over curves of the mean |phase percent| / 100.
    pub mean_phase_error: Real,
    /// The peak error (percent) of largest magnitude, with its sign.
    pub worst_peak_error_percent: Option<Real>,
}

impl Headline {
    /// The headline of `curves`, which must not be empty.
    pub(super) fn of(curves: &[CurveComparison]) -> Headline {
        let n = curves.len() as Real;
        let mean_nrmse = curves.iter().map(|c| c.main.nrmse.unwrap_or(0.0)).sum::<Real>() / n;
        let mean_phase_error = curves.iter().map(phase_term).sum::<Real>() / n;
        let worst_peak_error_percent =
            curves.iter().filter_map(|c| c.peak.error.percent).reduce(|a, b| if b.abs() > a.abs() { b } else { a });
        Headline {
            error: mean_nrmse + PHASE_WEIGHT * mean_phase_error,
            mean_nrmse,
            mean_phase_error,
            worst_peak_error_percent,
        }
    }
}

/// Mean |percent| / 100 over a curve's phases that have a percent (0 if none).
fn phase_term(curve: &CurveComparison) -> Real {
    let fractions: Vec<Real> = curve.phases.iter().filter_map(|p| p.error.percent).map(|p| p.abs() / 100.0).collect();
    if fractions.is_empty() { 0.0 } else { fractions.iter().sum::<Real>() / fractions.len() as Real }
}

/// A run (or several) compared with a measured file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub rig: RigKind,
    pub measured_file: String,
    /// Measured columns converted to the rig's units on reading.
    pub conversions: Vec<Conversion>,
    pub curves: Vec<CurveComparison>,
    /// Direct shear with peaks at two normal stresses or more.
    pub mohr_coulomb: Option<MohrCoulombComparison>,
    /// Labels of measured curves no simulation was given for.
    pub unmatched_measured: Vec<String>,
    /// Sources of simulated curves with no measured curve of their key.
    pub unmatched_simulated: Vec<String>,
    pub headline: Headline,
}

impl Comparison {
    /// The one number a diagnosis minimises:
    ///
    /// `E = (1/C) sum_c [ NRMSE_c + w (1/P_c) sum_p |e_cp| ]`
    ///
    /// over the C compared curves, where NRMSE_c is the main channel's RMSE
    /// over its measured range, e_cp the relative error (a fraction) of
    /// phase p of curve c over its P_c phases that have one, and
    /// w = [`PHASE_WEIGHT`]. Zero is a perfect fit; 0.1 is about "10 % off".
    pub fn headline_error(&self) -> f64 {
        self.headline.error
    }

    /// The comparison as text for the terminal.
    pub fn to_text(&self) -> String {
        let mut text = String::new();
        let _ = writeln!(text, "{} compared with {}", self.rig.title(), self.measured_file);
        for c in &self.conversions {
            let _ = writeln!(text, "  converted {} to {} (x {})", c.column, c.into, c.factor);
        }
        let h = &self.headline;
        let _ = writeln!(
            text,
            "headline error {:.4} = mean NRMSE {:.4} + {PHASE_WEIGHT} x mean phase error {:.4}",
            h.error, h.mean_nrmse, h.mean_phase_error
        );
        for curve in &self.curves {
            curve_text(&mut text, curve);
        }
        if let Some(mc) = &self.mohr_coulomb {
            let _ = writeln!(
                text,
                "Mohr-Coulomb ({} curves): friction angle {:.2} deg vs {:.2} measured ({:+.2} deg), \
                 cohesion {:.2} kPa vs {:.2} measured ({:+.2} kPa)",
                mc.measured.points,
                mc.simulated.friction_angle_deg,
                mc.measured.friction_angle_deg,
                mc.friction_angle_error_deg,
                mc.simulated.cohesion_kpa,
                mc.measured.cohesion_kpa,
                mc.cohesion_error_kpa
            );
        }
        if !self.unmatched_measured.is_empty() {
            let _ = writeln!(text, "not simulated: {}", self.unmatched_measured.join(", "));
        }
        if !self.unmatched_simulated.is_empty() {
            let _ = writeln!(text, "no measured curve for: {}", self.unmatched_simulated.join(", "));
        }
        text
    }
}

fn curve_text(text: &mut String, curve: &CurveComparison) {
    let title = if curve.label.is_empty() { "curve" } else { &curve.label };
    let _ = writeln!(text, "\n{title} (simulated: {})", curve.simulated_source);
    let cov = &curve.coverage;
    if cov.fraction < 1.0 {
        let _ = writeln!(
            text,
            "  the model covers {:.0} % of the measured range: {} to {} of {} to {}",
            100.0 * cov.fraction,
            cov.simulated_from,
            cov.simulated_to,
            cov.measured_from,
            cov.measured_to
        );
    }
    for fit in std::iter::once(&curve.main).chain(&curve.channels) {
        let nrmse = fit.nrmse.map_or_else(|| "n/a".to_string(), |e| format!("{:.1} %", 100.0 * e));
        let unit = Channel::parse_column(&fit.column).unit;
        let _ = writeln!(
            text,
            "  {}: NRMSE {nrmse} of the measured range, mean error {:+.4} {unit}, {} points",
            fit.column, fit.mean_error, fit.points
        );
    }
    let p = &curve.peak;
    let _ = writeln!(
        text,
        "  peak {:.4} at {:.4} vs {:.4} at {:.4} measured ({})",
        p.simulated.value,
        p.simulated.at,
        p.measured.value,
        p.measured.at,
        percent(&p.error)
    );
    if let Some(sigma) = &curve.normal_stress {
        let _ =
            writeln!(text, "  normal stress at the peak {:.2} kPa vs {:.2} measured", sigma.simulated, sigma.measured);
    }
    if let Some(lrf) = &curve.lrf35 {
        let _ =
            writeln!(text, "  LRF3.5 {:.3} kN mm vs {:.3} measured ({})", lrf.simulated, lrf.measured, percent(lrf));
    }
    // The main channel's own name and unit: the cyclic box's settlement
    // (mm) or the triaxial cell's permanent axial strain (a fraction).
    let main = Channel::parse_column(&curve.main.column);
    for r in &curve.cycle_ranges {
        let _ = writeln!(
            text,
            "  cycles {}-{}: mean {} {:.4} {} vs {:.4} measured ({})",
            r.from_cycle,
            r.to_cycle,
            main.name,
            r.settlement.simulated,
            main.unit,
            r.settlement.measured,
            percent(&r.settlement)
        );
    }
    for phase in &curve.phases {
        let _ = writeln!(
            text,
            "  {}: {:.4} vs {:.4} {} measured ({})",
            phase.phase,
            phase.error.simulated,
            phase.error.measured,
            phase.unit,
            percent(&phase.error)
        );
    }
    if !curve.summary.is_empty() {
        let _ = writeln!(text, "  => {}", curve.summary);
    }
}

fn percent(error: &Difference) -> String {
    error.percent.map_or_else(|| format!("{:+.4}", error.difference), |p| format!("{p:+.1} %"))
}
