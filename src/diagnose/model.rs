//! The model side of a diagnosis: every run it compares with the lab. None
//! of them depends on the measured values (only on the measured curve keys),
//! so the same runs serve the diagnosis, its null cases and its power
//! estimate, and a later diagnosis of the same scenario finds them in the
//! run cache.
//!
//! - the current model on the baseline's specimen, and on other specimen
//!   seeds (the specimen scatter);
//! - a probe: the current model again on the baseline's specimen with the
//!   stones' friction changed by one part in a million (how far a what-if
//!   run drifts from the baseline's own trajectory);
//! - each effect at the strengths of its grid, continuing the baseline's
//!   specimen, or preparing a specimen under the effect with the baseline's
//!   seed where it acts during preparation (with a probe of its own: the
//!   effect a millionth of its range on), or continuing one shared specimen
//!   (bonds prepared unbreakable).

use super::effect::{Effect, TrialSpecimen, trial_specimen};
use super::evaluate::{Evaluation, Evaluator};
use super::grid::Axis;
use crate::scenario::LoadedScenario;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Relative change of the stone-stone friction coefficient in the probe
/// run: physically nothing, but enough to show whether a what-if run on the
/// baseline's specimen stays on the baseline's trajectory. (Friction enters
/// every law; a stiffness probe would not perturb linear contacts, whose
/// stiffness is given, not derived from E.)
const PROBE: f64 = 1e-6;

/// The runs of one effect.
pub struct EffectRuns {
    pub name: &'static str,
    pub axis: Axis,
    pub specimen: TrialSpecimen,
    /// For trials that continue a shared specimen: its own run at "off"
    /// (the preparation), which they are referred to.
    pub reference: Option<Evaluation>,
    /// (strength, run) at each strength of `axis.grid()`; Err says why a
    /// run failed (a blow-up at the stiffest contacts, say).
    pub trials: Vec<(f64, Result<Evaluation, String>)>,
    /// For trials that prepare their own specimen: the effect a millionth
    /// of its range on, prepared alike (how far such a trial drifts from the
    /// baseline's specimen).
    pub probe: Option<Evaluation>,
}

/// Every run of one round of a diagnosis.
pub struct ModelRuns {
    /// The current model on the baseline's specimen (seed `seed`).
    pub current: Evaluation,
    /// The current model on the other specimen seeds.
    pub others: Vec<Evaluation>,
    pub probe: Option<Evaluation>,
    pub effects: Vec<EffectRuns>,
}

/// The overrides that put the stones' friction `PROBE` off its value.
fn probe_overrides(model: &LoadedScenario) -> Option<Vec<String>> {
    let friction = super::effects::friction::InterparticleFriction;
    friction.applicable(model).then(|| friction.overrides(model, friction.off(model) * (1.0 + PROBE)))
}

/// Runs the model side of a round: `current` (the current model's run on
/// the baseline specimen, already made) and, where `others` is empty,
/// `specimens` more seeds; the probe; and every effect of `effects`.
pub fn run_round(
    evaluator: &Evaluator,
    model: &LoadedScenario,
    current: Evaluation,
    others: Vec<Evaluation>,
    specimens: usize,
    effects: &[&dyn Effect],
) -> anyhow::Result<ModelRuns> {
    let seed = model.scenario.simulation.seed;
    let specimen = current.specimen.clone();
    let (others, (probe, effects)) = rayon::join(
        || -> anyhow::Result<Vec<Evaluation>> {
            if !others.is_empty() {
                return Ok(others);
            }
            other_seeds(evaluator, "", &[], seed, specimens)
        },
        || {
            rayon::join(
                || -> anyhow::Result<Option<Evaluation>> {
                    let Some(overrides) = probe_overrides(model) else { return Ok(None) };
                    evaluator.evaluate("probe", &overrides, specimen.as_deref()).map(Some)
                },
                || {
                    effects
                        .par_iter()
                        .map(|e| effect_runs(evaluator, *e, model, specimen.as_deref()))
                        .collect::<Vec<_>>()
                },
            )
        },
    );
    Ok(ModelRuns { current, others: others?, probe: probe?, effects })
}

/// One effect's trials (and probe, where they prepare their own specimen).
fn effect_runs(
    evaluator: &Evaluator,
    effect: &dyn Effect,
    model: &LoadedScenario,
    baseline: Option<&Path>,
) -> EffectRuns {
    let (lo, hi) = effect.range(model);
    let axis = Axis { scale: effect.scale(), lo, hi, off: effect.off(model) };
    let specimen = trial_specimen(effect, model);
    let reference = match &specimen {
        TrialSpecimen::Shared(preparation) => Some(
            evaluator
                .evaluate(&format!("{}_specimen", effect.name()), preparation, None)
                .map_err(|e| format!("its specimen could not be prepared: {e:#}")),
        ),
        _ => None,
    };
    let start: Result<Option<PathBuf>, String> = match (&specimen, &reference) {
        (TrialSpecimen::Baseline, _) => Ok(baseline.map(Path::to_path_buf)),
        (_, Some(prepared)) => prepared.as_ref().map(|e| e.specimen.clone()).map_err(Clone::clone),
        _ => Ok(None),
    };
    let grid = axis.grid();
    let run = |label: String, strength: f64| -> Result<Evaluation, String> {
        let from = start.clone()?;
        evaluator.evaluate(&label, &effect.overrides(model, strength), from.as_deref()).map_err(|e| format!("{e:#}"))
    };
    let trials: Vec<(f64, Result<Evaluation, String>)> =
        grid.par_iter().map(|&s| (s, run(format!("{}_{s:.4e}", effect.name()), s))).collect();
    let probe = (specimen == TrialSpecimen::Fresh && effect.scale() != super::effect::Scale::Levels)
        .then(|| {
            let direction = axis.sides().first().copied().unwrap_or(1.0).signum();
            run(format!("{}_probe", effect.name()), axis.at_fraction(direction * PROBE)).ok()
        })
        .flatten();
    EffectRuns { name: effect.name(), axis, specimen, reference: reference.and_then(Result::ok), trials, probe }
}

/// The variant `overrides` on `count` new specimens, seeds `seed + 1`
/// onwards, in parallel (labelled `{label}seed{n}`).
pub fn other_seeds(
    evaluator: &Evaluator,
    label: &str,
    overrides: &[String],
    seed: u64,
    count: usize,
) -> anyhow::Result<Vec<Evaluation>> {
    (1..=count as u64)
        .into_par_iter()
        .map(|k| {
            let set: Vec<String> = overrides.iter().cloned().chain([format!("simulation.seed={}", seed + k)]).collect();
            evaluator.evaluate(&format!("{label}seed{}", seed + k), &set, None)
        })
        .collect()
}
