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
use crate::replay::checkpoint_packing_hash;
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
    /// The end strengths (and, for trials that prepare their own specimen,
    /// the strengths next to them) on other specimens, (strength, index
    /// into the round's other specimens, run).
    pub spread: Vec<(f64, usize, Evaluation)>,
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

/// Specimens besides the baseline's that the end strengths of an effect
/// whose trials continue the baseline's specimen also run on: how its size
/// varies between specimens.
const SPREAD_SPECIMENS: usize = 3;

/// Runs the model side of a round: `current` (the current model's run on
/// the baseline specimen, already made) and, where `others` is empty,
/// `specimens` more seeds; the probe; and every effect of `effects`, with
/// its spread between specimens where `spread`.
pub fn run_round(
    evaluator: &Evaluator,
    model: &LoadedScenario,
    current: Evaluation,
    others: Vec<Evaluation>,
    specimens: usize,
    effects: &[&dyn Effect],
    spread: bool,
) -> anyhow::Result<ModelRuns> {
    let seed = model.scenario.simulation.seed;
    let specimen = current.specimen.clone();
    let (others, probe) = rayon::join(
        || -> anyhow::Result<Vec<Evaluation>> {
            if !others.is_empty() {
                return Ok(others);
            }
            other_seeds(evaluator, "", &[], seed, specimens)
        },
        || -> anyhow::Result<Option<Evaluation>> {
            let Some(overrides) = probe_overrides(model) else { return Ok(None) };
            evaluator.evaluate("probe", &overrides, specimen.as_deref()).map(Some)
        },
    );
    let others = others?;
    let spread_on = if spread { &others[..SPREAD_SPECIMENS.min(others.len())] } else { &[][..] };
    let effects = effects
        .par_iter()
        .map(|e| effect_runs(evaluator, *e, model, specimen.as_deref(), spread_on))
        .collect::<Vec<_>>();
    Ok(ModelRuns { current, others, probe: probe?, effects })
}

/// One effect's trials (and probe, where they prepare their own specimen).
///
/// Whether the effect acts during the preparation is read off the runs, not
/// assumed: the strength at each end of its range is prepared afresh with
/// the baseline's seed, and where every such specimen is the baseline's
/// packing, bit for bit (the rig prepares without it: the direct shear box
/// deposits at its own low friction, without cohesion), the other strengths continue the
/// baseline's specimen; where one differs (wall friction, stiffer contacts),
/// every strength prepares its own.
fn effect_runs(
    evaluator: &Evaluator,
    effect: &dyn Effect,
    model: &LoadedScenario,
    baseline: Option<&Path>,
    spread_on: &[Evaluation],
) -> EffectRuns {
    let (lo, hi) = effect.range(model);
    let axis = Axis { scale: effect.scale(), lo, hi, off: effect.off(model) };
    let grid = axis.grid();
    let label = |s: f64| format!("{}_{s:.4e}", effect.name());
    let run = |strength: f64, from: Option<&Path>| -> Result<Evaluation, String> {
        evaluator.evaluate(&label(strength), &effect.overrides(model, strength), from).map_err(|e| format!("{e:#}"))
    };
    let mut specimen = trial_specimen(effect, model);
    let mut ends: Vec<(f64, Result<Evaluation, String>)> = Vec::new();
    if specimen == TrialSpecimen::Baseline {
        // The tried strength farthest from "off" on each side.
        let mut end_strengths: Vec<f64> = Vec::new();
        for side in [-1.0, 1.0] {
            let far = grid.iter().copied().filter(|&s| axis.fraction(s) * side > 0.0);
            if let Some(s) = far.max_by(|a, b| axis.fraction(*a).abs().total_cmp(&axis.fraction(*b).abs())) {
                end_strengths.push(s);
            }
        }
        ends = end_strengths.par_iter().map(|&s| (s, run(s, None))).collect();
        let same = |e: &Evaluation| match (e.specimen.as_deref(), baseline) {
            (Some(a), Some(b)) => {
                matches!((checkpoint_packing_hash(a), checkpoint_packing_hash(b)), (Ok(x), Ok(y)) if x == y)
            }
            _ => false,
        };
        if !ends.iter().all(|(_, e)| e.as_ref().is_ok_and(same)) {
            specimen = TrialSpecimen::Fresh;
        }
    }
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
    let trials: Vec<(f64, Result<Evaluation, String>)> = grid
        .par_iter()
        .map(|&s| {
            if let Some((_, done)) = ends.iter().find(|(e, _)| *e == s) {
                return (s, done.clone());
            }
            (s, start.clone().and_then(|from| run(s, from.as_deref())))
        })
        .collect();
    let probe = (specimen == TrialSpecimen::Fresh && effect.scale() != super::effect::Scale::Levels)
        .then(|| {
            let direction = axis.sides().first().copied().unwrap_or(1.0).signum();
            run(axis.at_fraction(direction * PROBE), None).ok()
        })
        .flatten();
    // The end strengths on other specimens: continuing theirs, or prepared
    // under the effect with their seeds.
    let spread: Vec<(f64, usize, Evaluation)> = if ends.is_empty() {
        Vec::new()
    } else {
        let ends: Vec<f64> = ends.iter().map(|(s, _)| *s).collect();
        let strengths = if specimen == TrialSpecimen::Fresh { with_neighbours(&axis, &grid, &ends) } else { ends };
        let jobs: Vec<(f64, usize)> =
            strengths.iter().flat_map(|s| (0..spread_on.len()).map(move |k| (*s, k))).collect();
        jobs.par_iter()
            .filter_map(|&(s, k)| {
                let result = match specimen {
                    TrialSpecimen::Baseline => run(s, spread_on[k].specimen.as_deref()),
                    _ => {
                        let mut set = effect.overrides(model, s);
                        set.push(format!("simulation.seed={}", model.scenario.simulation.seed + 1 + k as u64));
                        evaluator
                            .evaluate(&format!("{}_spread", effect.name()), &set, None)
                            .map_err(|e| format!("{e:#}"))
                    }
                };
                result.ok().map(|e| (s, k, e))
            })
            .collect()
    };
    EffectRuns { name: effect.name(), axis, specimen, reference: reference.and_then(Result::ok), trials, probe, spread }
}

/// The end strengths and, for each, the tried strength next to it on its
/// side. Where an effect prepares its own specimens, its scatter under the
/// effect is measured at both: at an end the response can sit on a ceiling
/// with no scatter left. Measured on the cyclic box (wall friction, four
/// specimens each): at 0 every sleeper stops at 70-73 mm (its bed pushed
/// out from under it), at 0.12 (the neighbour) they settle 25-47 mm, at
/// 0.22 22-30 mm, and labs in between (0.04-0.09) scatter like the
/// neighbour, not the end.
fn with_neighbours(axis: &Axis, grid: &[f64], ends: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = ends.to_vec();
    for &end in ends {
        let side = axis.fraction(end).signum();
        let inner = grid.iter().copied().filter(|&s| axis.fraction(s) * side > 0.0 && s != end);
        if let Some(s) = inner.max_by(|a, b| axis.fraction(*a).abs().total_cmp(&axis.fraction(*b).abs())) {
            out.push(s);
        }
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::effect::Scale;

    /// Wall friction from 0.4 over [0, 0.7]: the ends 0 and 0.7 and their
    /// neighbours on each side's grid (0.12 below, 0.61 above).
    #[test]
    fn each_end_brings_its_neighbour_on_its_own_side() {
        let axis = Axis { scale: Scale::Linear, lo: 0.0, hi: 0.7, off: 0.4 };
        let grid = axis.grid();
        let got = with_neighbours(&axis, &grid, &[0.0, 0.7]);
        let want = [0.0, 0.7, 0.12, 0.61];
        assert_eq!(got.len(), want.len(), "{got:?}");
        assert!(got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-12), "{got:?}");
        // A side of one tried strength has no neighbour.
        assert_eq!(with_neighbours(&axis, &[0.7], &[0.7]), vec![0.7]);
    }
}
