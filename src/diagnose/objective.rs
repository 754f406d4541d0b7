//! The misfit the diagnosis minimises: every phase error of every curve
//! (peak, pre-peak stiffness, post-peak, dilation; push-test and cyclic
//! phases likewise) and the main curve's value at five points along the
//! measured range (its shape: effects that raise the same peak can differ
//! in how they get there), each divided by how much a correct model may
//! differ from the lab given that their specimens differ, squared and
//! averaged. A correct model scores about 1 whatever the rig; features that
//! specimens scatter widely (the dilation of a small box) weigh little, sharp
//! ones (the peak) much.

use crate::curve::interpolate;
use crate::compare::{Comparison, Curve, MeasuredData, RigKind};
use crate::math::Real;
use serde::Serialize;
use std::collections::BTreeMap;

/// Smallest specimen scatter assumed for a feature (fraction): two or three
/// seeds can by chance agree closely, and a tiny scatter would let one
/// feature dominate.
const MIN_SCATTER: Real = 0.02;

/// Per feature (curve label / phase): how far a correct model may lie from
/// the lab, and how far the baseline's specimen lies from the model's mean.
///
/// The model's prediction is its mean over specimens; runs on the baseline
/// specimen are corrected to it by subtracting that specimen's offset from
/// the mean (common random numbers). The lab's specimen is one more draw, so
/// a correct model's corrected error has variance s^2 (1 + 1/n + r) for
/// specimen variance s^2 over n specimens, r s^2 being how far a what-if run
/// drifts from the baseline's own run on the same specimen (measured by a
/// probe run with the laws changed imperceptibly; a chaotic rig forgets its
/// start, r ~ 1). A run on a new specimen (another shape), or any run when
/// the drift leaves the correction no gain (r >= 1 - 1/n), is taken as it is:
/// variance 2 s^2 (s^2 of a fitted model's own specimens where
/// `widen_new_specimen_scatter` re-estimated it). Measurement noise adds in
/// quadrature.
#[derive(Debug, Clone, Serialize)]
pub struct Objective {
    /// Scatter of a corrected run on the baseline specimen.
    pub scatter: BTreeMap<String, Real>,
    /// Scatter of a run taken as it is.
    pub new_specimen_scatter: BTreeMap<String, Real>,
    /// The baseline specimen's departure from the specimens' mean.
    pub offset: BTreeMap<String, Real>,
    /// The probe's drift from the baseline, mean over features of
    /// (drift / specimen scatter)^2 (None: no probe run).
    pub drift: Option<Real>,
    /// Whether runs on the baseline specimen are corrected.
    pub corrected: bool,
}

/// Fractions of the measured range where the main curve is sampled.
const SAMPLES: [Real; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// What a misfit is computed from: a comparison and the curves behind it.
pub struct Evidence<'a> {
    pub rig: RigKind,
    pub comparison: &'a Comparison,
    pub simulated: &'a [Curve],
    pub measured: &'a MeasuredData,
}

/// Signed fractional errors by feature name: phase errors, and the main
/// curve at `SAMPLES` of the measured range (error over the measured range
/// of the main channel).
pub fn features(evidence: &Evidence) -> BTreeMap<String, Real> {
    let mut out = BTreeMap::new();
    for curve in &evidence.comparison.curves {
        for p in &curve.phases {
            if let Some(percent) = p.error.percent.filter(|v| v.is_finite()) {
                out.insert(format!("{} {}", curve.label, p.phase), percent / 100.0);
            }
        }
    }
    for measured in evidence.measured.curves() {
        let key = measured.key().map(|k| k.value);
        let Some(simulated) = evidence.simulated.iter().find(|c| c.key().map(|k| k.value) == key) else { continue };
        let (Some(m), Some(s)) = (evidence.rig.main_curve(measured), evidence.rig.main_curve(simulated)) else {
            continue;
        };
        let (Some(&x0), Some(&x1)) = (m.x.first(), m.x.last()) else { continue };
        let range = m.y.iter().cloned().fold(Real::NEG_INFINITY, Real::max)
            - m.y.iter().cloned().fold(Real::INFINITY, Real::min);
        if range <= 0.0 {
            continue;
        }
        for f in SAMPLES {
            let x = x0 + f * (x1 - x0);
            if let (Some(ym), Some(ys)) = (interpolate(&m.x, &m.y, x), interpolate(&s.x, &s.y, x)) {
                out.insert(format!("{} {} at {:.0} %", measured.label(), m.column, 100.0 * f), (ys - ym) / range);
            }
        }
    }
    out
}

impl Objective {
    /// From the pairwise comparisons of the model's specimens (the mean
    /// squared difference of a pair is twice the specimen variance), the
    /// comparisons of each specimen with the lab (the baseline's first), the
    /// probe run's comparison, and the measurement scatter `noise` (fraction).
    pub fn from_specimens(
        pairs: &[Evidence],
        specimens: &[Evidence],
        probe: Option<&Evidence>,
        noise: Real,
    ) -> Objective {
        let n = specimens.len().max(1) as Real;
        let variance = pair_variance(pairs);
        let scatter_for = |factor: Real| scatter(&variance, factor, noise);
        let to_lab: Vec<BTreeMap<String, Real>> = specimens.iter().map(features).collect();
        let baseline = to_lab.first().cloned().unwrap_or_default();
        let offset = baseline
            .iter()
            .filter_map(|(name, e)| {
                let values: Vec<Real> = to_lab.iter().filter_map(|f| f.get(name).copied()).collect();
                (values.len() == to_lab.len()).then(|| (name.clone(), e - values.iter().sum::<Real>() / n))
            })
            .collect();
        let drift = probe.map(|p| {
            let ratios: Vec<Real> = features(p)
                .iter()
                .filter_map(|(name, e)| {
                    let (b, v) = (baseline.get(name)?, variance.get(name).filter(|v| **v > 0.0)?);
                    Some((e - b).powi(2) / v)
                })
                .collect();
            if ratios.is_empty() { Real::INFINITY } else { ratios.iter().sum::<Real>() / ratios.len() as Real }
        });
        let gainful = drift.filter(|r| *r < 1.0 - 1.0 / n);
        Objective {
            scatter: scatter_for(gainful.map_or(2.0, |r| 1.0 + 1.0 / n + r)),
            new_specimen_scatter: scatter_for(2.0),
            offset,
            drift,
            corrected: gainful.is_some(),
        }
    }

    /// Widens the scatter of runs taken as they are to that of a model
    /// whose specimens differ as `pairs` do (a fitted model that prepares
    /// its own: stones of another shape, or bonded ones, elastic within, need
    /// not scatter as the baseline's do), feature by feature, keeping the
    /// baseline's where it is larger (a few seeds can agree by chance).
    pub fn widen_new_specimen_scatter(&mut self, pairs: &[Evidence], noise: Real) {
        let model = scatter(&pair_variance(pairs), 2.0, noise);
        for (name, s) in &mut self.new_specimen_scatter {
            if let Some(wider) = model.get(name) {
                *s = s.max(*wider);
            }
        }
    }

    /// Mean over the features of (error / scatter)^2, the error of a run on
    /// the baseline specimen corrected by its offset (when `corrected`), else
    /// taken as it is; features the specimens never had are skipped.
    pub fn misfit(&self, evidence: &Evidence, on_baseline_specimen: bool) -> Real {
        let correct = on_baseline_specimen && self.corrected;
        let scatter = if correct { &self.scatter } else { &self.new_specimen_scatter };
        let terms: Vec<Real> = features(evidence)
            .into_iter()
            .filter_map(|(name, e)| {
                let offset = if correct { self.offset.get(&name).copied().unwrap_or(0.0) } else { 0.0 };
                scatter.get(&name).map(|s| ((e - offset) / s).powi(2))
            })
            .collect();
        if terms.is_empty() { Real::INFINITY } else { terms.iter().sum::<Real>() / terms.len() as Real }
    }

    /// The misfit below which a model agrees within the noise: chi-square / F
    /// for F features has mean 1 and deviation sqrt(2 / F); three deviations
    /// above (about the 99.9 % quantile for known scatters) leave room for
    /// scatters estimated from only a few specimens.
    pub fn floor(&self) -> Real {
        1.0 + 3.0 * (2.0 / self.scatter.len().max(1) as Real).sqrt()
    }
}

/// Each feature's specimen variance: the mean squared difference over the
/// pairs of specimens is twice it.
fn pair_variance(pairs: &[Evidence]) -> BTreeMap<String, Real> {
    let mut squares: BTreeMap<String, (Real, usize)> = BTreeMap::new();
    for c in pairs {
        for (name, e) in features(c) {
            let entry = squares.entry(name).or_insert((0.0, 0));
            entry.0 += e * e;
            entry.1 += 1;
        }
    }
    squares.into_iter().map(|(name, (sum, count))| (name, sum / count as Real / 2.0)).collect()
}

/// Scatters for `factor` times the specimen variance plus the measurement
/// scatter `noise`, none below `MIN_SCATTER`.
fn scatter(variance: &BTreeMap<String, Real>, factor: Real, noise: Real) -> BTreeMap<String, Real> {
    variance.iter().map(|(name, v)| (name.clone(), (factor * v + noise * noise).sqrt().max(MIN_SCATTER))).collect()
}
