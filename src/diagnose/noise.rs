//! The noise floor: how small a misfit a correct model can reach, given that
//! the model's specimen is not the lab's and the measurements are noisy.
//! The baseline's specimen and those of other seeds, compared pairwise (each
//! with each: n specimens give n (n - 1) / 2 differences), give each
//! feature's specimen-to-specimen scatter, and compared with the lab, the
//! model's mean over specimens; the measurements' scatter about their local
//! mean adds to it.

use super::objective::{Evidence, Objective};
use crate::compare::{self, Curve, MeasuredData, RigKind};
use crate::math::Real;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct NoiseFloor {
    /// Headline error of each pair of specimens (same model, other packings).
    pub specimen_errors: Vec<Real>,
    /// NRMSE of the measurements' scatter about their own local mean.
    pub measurement_noise: Real,
    /// Each feature's scatter, and the misfit a correct model stays below.
    pub objective: Objective,
    pub floor: Real,
    /// Where a fitted model prepares specimens of its own, their scatter
    /// (see `for_model`).
    pub model_specimens: Option<ModelSpecimens>,
}

/// The specimens of a fitted model that the scatter of runs taken as they
/// are was re-estimated from.
#[derive(Debug, Clone, Serialize)]
pub struct ModelSpecimens {
    /// The applied effect that made the model.
    pub effect: String,
    pub specimens: usize,
    /// Headline error of each pair of its specimens.
    pub specimen_errors: Vec<Real>,
}

/// The floor from the baseline specimen and those of other seeds, each
/// compared with the lab (the baseline's first), and the probe run (the
/// baseline's specimen again, laws changed imperceptibly).
pub fn noise_floor(
    rig: RigKind,
    specimens: &[Evidence],
    probe: Option<&Evidence>,
    measured: &MeasuredData,
) -> anyhow::Result<NoiseFloor> {
    let pairs = pairwise(rig, specimens)?;
    let measurement_noise = scatter(rig, measured);
    let evidence: Vec<Evidence> = pairs.iter().map(|p| p.evidence(rig)).collect();
    let objective = Objective::from_specimens(&evidence, specimens, probe, measurement_noise);
    Ok(NoiseFloor {
        specimen_errors: pairs.iter().map(|p| p.comparison.headline_error()).collect(),
        measurement_noise,
        floor: objective.floor(),
        objective,
        model_specimens: None,
    })
}

impl NoiseFloor {
    /// The floor under a model that `effect` made and that prepares specimens
    /// of its own (another shape, breakable stones): the scatter of runs
    /// taken as they are re-estimated from that model's `specimens` and
    /// kept where the baseline's is larger. The floor itself, a count of
    /// features, stays.
    pub fn for_model(&self, rig: RigKind, effect: &str, specimens: &[Evidence]) -> anyhow::Result<NoiseFloor> {
        let pairs = pairwise(rig, specimens)?;
        let evidence: Vec<Evidence> = pairs.iter().map(|p| p.evidence(rig)).collect();
        let mut objective = self.objective.clone();
        objective.widen_new_specimen_scatter(&evidence, self.measurement_noise);
        Ok(NoiseFloor {
            objective,
            model_specimens: Some(ModelSpecimens {
                effect: effect.to_string(),
                specimens: specimens.len(),
                specimen_errors: pairs.iter().map(|p| p.comparison.headline_error()).collect(),
            }),
            ..self.clone()
        })
    }
}

/// Two specimens compared, the first as the other's lab.
struct Pair<'a> {
    comparison: compare::Comparison,
    simulated: &'a [Curve],
    reference: MeasuredData,
}

impl Pair<'_> {
    fn evidence(&self, rig: RigKind) -> Evidence<'_> {
        Evidence { rig, comparison: &self.comparison, simulated: self.simulated, measured: &self.reference }
    }
}

/// Every pair of `specimens` (n give n (n - 1) / 2).
fn pairwise<'a>(rig: RigKind, specimens: &[Evidence<'a>]) -> anyhow::Result<Vec<Pair<'a>>> {
    let mut pairs = Vec::new();
    for (i, reference) in specimens.iter().enumerate() {
        let reference = MeasuredData::from_curves(format!("specimen {i}"), rig, reference.simulated.to_vec())?;
        for simulated in &specimens[i + 1..] {
            let comparison = compare::compare(rig, simulated.simulated, &reference)?;
            pairs.push(Pair { comparison, simulated: simulated.simulated, reference: reference.clone() });
        }
    }
    Ok(pairs)
}

/// Mean over curves of the main channel's scatter about a three-point moving
/// average, as a fraction of its range: for white noise of deviation s the
/// residual has deviation s sqrt(2/3), so s = rms sqrt(3/2).
fn scatter(rig: RigKind, measured: &MeasuredData) -> Real {
    let values: Vec<Real> = measured
        .curves()
        .iter()
        .filter_map(|c| rig.main_curve(c))
        .filter(|m| m.y.len() >= 5)
        .map(|m| {
            let y = &m.y;
            let residual2: Real = (1..y.len() - 1).map(|k| (y[k] - (y[k - 1] + y[k] + y[k + 1]) / 3.0).powi(2)).sum();
            let rms = (residual2 / (y.len() - 2) as Real).sqrt() * 1.5f64.sqrt();
            let range = y.iter().cloned().fold(Real::NEG_INFINITY, Real::max)
                - y.iter().cloned().fold(Real::INFINITY, Real::min);
            if range > 0.0 { rms / range } else { 0.0 }
        })
        .collect();
    if values.is_empty() { 0.0 } else { values.iter().sum::<Real>() / values.len() as Real }
}
