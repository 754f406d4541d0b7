//! `ballast diagnose`: which physical effect is the model missing? Baseline,
//! noise floor from other specimen seeds, a fit of each registered effect's
//! strength on the same prepared specimen, a ranking by error reduction with
//! a verdict per effect, then a greedy further round with the winner on, and
//! with several effects on, a refit of each with the others at theirs.

pub mod effect;
pub mod effects;
pub mod evaluate;
pub mod fit;
pub mod history;
pub mod noise;
pub mod objective;
pub mod report;

use crate::compare::Comparison;
use crate::math::Real;
use effect::{Effect, registry};
use evaluate::{Evaluation, Evaluator};
use noise::NoiseFloor;
use objective::Evidence;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How to diagnose.
#[derive(Debug, Clone)]
pub struct DiagnoseOptions {
    /// Effects to consider (names); None = every applicable one.
    pub effects: Option<Vec<String>>,
    /// Greedy rounds (effects added one after another).
    pub rounds: usize,
    /// Extra specimen seeds for the noise floor.
    pub noise_seeds: usize,
    /// Extra specimen seeds for the scatter under a winning effect that
    /// prepares specimens of its own (0: assume the baseline's scatter).
    pub model_noise_seeds: usize,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        DiagnoseOptions { effects: None, rounds: 2, noise_seeds: 8, model_noise_seeds: 3 }
    }
}

/// What one effect achieved in a round.
#[derive(Debug, Clone, Serialize)]
pub struct EffectResult {
    pub name: String,
    pub signature: String,
    pub unit: String,
    pub off: Real,
    pub best: Real,
    /// Strengths the data cannot tell from `best`: misfit within the
    /// chi-square fluctuation (floor - 1) of its minimum.
    pub interval: (Real, Real),
    /// Noise-weighted misfit at the best strength (see `objective`).
    pub error: Real,
    /// The current model's misfit minus `error`, both in the same terms
    /// (corrected to the specimens' mean, or not for an effect that needs a
    /// specimen of its own).
    pub reduction: Real,
    pub supported: bool,
    /// "supported", "not above the noise floor", or why it could not be fitted.
    pub verdict: String,
    /// (strength, error) of each evaluation.
    pub trials: Vec<(Real, Real)>,
}

/// One greedy round.
#[derive(Debug, Clone, Serialize)]
pub struct Round {
    pub baseline_error: Real,
    /// Where the model of this round fails, in words.
    pub where_it_fails: String,
    /// Best first.
    pub ranking: Vec<EffectResult>,
    pub winner: Option<String>,
}

/// An effect the diagnosis switched on.
#[derive(Debug, Clone, Serialize)]
pub struct Applied {
    pub name: String,
    pub strength: Real,
    pub overrides: Vec<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Diagnosis {
    pub scenario: String,
    pub measured: String,
    pub noise: NoiseFloor,
    pub rounds: Vec<Round>,
    /// With several effects applied: each refitted with the others on, in
    /// the order they were applied (empty with fewer than two).
    pub refits: Vec<EffectResult>,
    pub applied: Vec<Applied>,
    pub baseline_error: Real,
    pub final_error: Real,
    /// The conclusion in words.
    pub verdict: String,
    #[serde(skip)]
    pub baseline: Option<Comparison>,
    #[serde(skip)]
    pub best: Option<Evaluation>,
    #[serde(skip)]
    pub baseline_evaluation: Option<Evaluation>,
}

/// Runs the diagnosis. `evaluator` holds the scenario (with the user's
/// overrides) and the measurements.
pub fn diagnose(mut evaluator: Evaluator, options: &DiagnoseOptions) -> anyhow::Result<Diagnosis> {
    let scenario = evaluator.scenario(&[])?;
    let baseline = evaluator.evaluate("baseline", &[], None)?;
    let seed = scenario.scenario.simulation.seed;
    let (seeds, probe) = rayon::join(
        || other_seeds(&evaluator, "", &[], seed, options.noise_seeds),
        || probe(&evaluator, &scenario, &baseline),
    );
    let (seeds, probe) = (seeds?, probe?);
    let specimens: Vec<Evidence> = std::iter::once(&baseline).chain(&seeds).map(|e| evaluator.evidence(e)).collect();
    let probe = probe.as_ref().map(|p| evaluator.evidence(p));
    let mut noise = noise::noise_floor(evaluator.rig, &specimens, probe.as_ref(), &evaluator.measured)?;
    let baseline_misfit = noise.objective.misfit(&evaluator.evidence(&baseline), true);

    let effects: Vec<Box<dyn Effect>> = registry()
        .into_iter()
        .filter(|e| options.effects.as_ref().is_none_or(|names| names.iter().any(|n| n == e.name())))
        .collect();
    let user_base = evaluator.base.clone();
    let mut applied: Vec<Applied> = Vec::new();
    let mut rounds = Vec::new();
    let mut current = baseline.clone();
    let mut current_misfit = baseline_misfit;
    // Whether the current model runs on the baseline's specimen (its offset
    // from the specimens' mean known), or on one of its own (a shape effect).
    let mut on_baseline_specimen = true;
    for _ in 0..options.rounds {
        let model = evaluator.scenario(&[])?;
        let candidates: Vec<&Box<dyn Effect>> =
            effects.iter().filter(|e| !applied.iter().any(|a| a.name == e.name()) && e.applicable(&model)).collect();
        if candidates.is_empty() {
            break;
        }
        let specimen = current.specimen.clone();
        let on = Current { evaluation: &current, on_baseline_specimen };
        let mut ranking: Vec<Fitted> = candidates
            .par_iter()
            .map(|e| fit_effect(&evaluator, e.as_ref(), &model, specimen.as_deref(), &on, &noise))
            .collect();
        // By the misfit reached: each is chi-square / F with mean 1 for a
        // correct model, corrected or not, so they rank alike.
        ranking.sort_by(|a, b| a.result.error.total_cmp(&b.result.error));
        // A winner that prepares specimens of its own is judged again with
        // the scatter of its own model's specimens.
        if let Some(first) = ranking.first_mut().filter(|f| f.result.supported) {
            let effect = effects.iter().find(|e| e.name() == first.result.name).expect("a registered effect");
            if effect.needs_new_specimen() && options.model_noise_seeds > 0 {
                let widened =
                    model_noise(&evaluator, effect.as_ref(), &model, first, &noise, options.model_noise_seeds)?;
                first.result = judge(&evaluator, effect.as_ref(), &model, &first.trials, &on, &widened);
                if first.result.supported {
                    noise = widened;
                }
            }
        }
        let winner = ranking.first().filter(|f| f.result.supported).map(|f| (f.result.clone(), f.best().cloned()));
        rounds.push(Round {
            baseline_error: current_misfit,
            where_it_fails: describe(&current.comparison),
            ranking: ranking.iter().map(|f| f.result.clone()).collect(),
            winner: winner.as_ref().map(|w| w.0.name.clone()),
        });
        let Some((result, Some(evaluation))) = winner else { break };
        let effect = effects.iter().find(|e| e.name() == result.name).expect("a registered effect");
        let overrides = effect.overrides(&model, result.best);
        evaluator.base.extend(overrides.iter().cloned());
        applied.push(Applied { name: result.name.clone(), strength: result.best, overrides });
        on_baseline_specimen &= !effect.needs_new_specimen();
        current_misfit = result.error;
        current = evaluation;
    }
    // Each effect was fitted while the later ones were still off, so an
    // early one may have taken over part of a later one's work (rolling
    // resistance raising the pre-peak stiffness too). One pass of coordinate
    // descent: refit each with all the others at their applied strengths,
    // kept where it lowers the misfit.
    let mut refits = Vec::new();
    if applied.len() > 1 {
        for k in 0..applied.len() {
            let others = applied.iter().enumerate().filter(|&(j, _)| j != k).flat_map(|(_, a)| a.overrides.clone());
            evaluator.base = user_base.iter().cloned().chain(others).collect();
            let model = evaluator.scenario(&[])?;
            let effect = effects.iter().find(|e| e.name() == applied[k].name).expect("a registered effect");
            let on = Current { evaluation: &current, on_baseline_specimen };
            let fitted = fit_effect(&evaluator, effect.as_ref(), &model, current.specimen.as_deref(), &on, &noise);
            let mut result = fitted.result.clone();
            let better = fitted.best().cloned().filter(|_| result.error < current_misfit);
            result.supported = better.is_some();
            result.verdict = match &better {
                Some(_) => {
                    format!("refitted with the others on: {:.4} instead of {:.4}", result.best, applied[k].strength)
                }
                None => format!("refit no better: {:.4} kept", applied[k].strength),
            };
            if let Some(evaluation) = better {
                applied[k].strength = result.best;
                applied[k].overrides = effect.overrides(&model, result.best);
                current_misfit = result.error;
                current = evaluation;
            }
            refits.push(result);
        }
    }
    let verdict = conclude(&applied, baseline_misfit, current_misfit, &noise);
    Ok(Diagnosis {
        scenario: evaluator.scenario_path.display().to_string(),
        measured: evaluator.measured.file().to_string(),
        noise,
        rounds,
        refits,
        applied,
        baseline_error: baseline_misfit,
        final_error: current_misfit,
        verdict,
        baseline: Some(baseline.comparison.clone()),
        best: Some(current),
        baseline_evaluation: Some(baseline),
    })
}

/// Relative change of the stone-stone friction coefficient in the probe
/// run: physically nothing, but enough to show whether a what-if run on the
/// baseline's specimen stays on the baseline's trajectory. (Friction enters
/// every law; a stiffness probe would not perturb linear contacts, whose
/// stiffness is given, not derived from E.)
const PROBE: Real = 1e-6;

/// The baseline again on its own specimen with the stones' friction changed
/// by `PROBE` (None where no interaction is between stones).
fn probe(
    evaluator: &Evaluator,
    scenario: &crate::scenario::LoadedScenario,
    baseline: &Evaluation,
) -> anyhow::Result<Option<Evaluation>> {
    let friction = effects::friction::InterparticleFriction;
    if !friction.applicable(scenario) {
        return Ok(None);
    }
    let overrides = friction.overrides(scenario, friction.off(scenario) * (1.0 + PROBE));
    evaluator.evaluate("probe", &overrides, baseline.specimen.as_deref()).map(Some)
}

/// The model a round starts from.
struct Current<'a> {
    evaluation: &'a Evaluation,
    /// Whether it runs on the baseline's specimen (its misfits corrected).
    on_baseline_specimen: bool,
}

/// The runs of one effect's fit.
struct Trials {
    /// (strength, run) of each trial in order; None where it failed.
    runs: Vec<(Real, Option<Evaluation>)>,
    /// Why a trial failed (the last failure).
    failure: Option<String>,
    /// Whether its misfits are corrected by the baseline specimen's offset.
    corrected: bool,
}

/// One effect's fit: its trials and what they show.
struct Fitted {
    result: EffectResult,
    trials: Trials,
}

impl Fitted {
    /// The run at the best strength.
    fn best(&self) -> Option<&Evaluation> {
        self.trials.runs.iter().find(|(s, _)| *s == self.result.best).and_then(|(_, e)| e.as_ref())
    }
}

/// Fits one effect's strength on top of the current model. Runs that keep
/// the baseline's specimen are corrected by its offset; an effect that needs
/// a specimen of its own is judged on uncorrected misfits, its reduction
/// measured from the current model's uncorrected misfit.
fn fit_effect(
    evaluator: &Evaluator,
    effect: &dyn Effect,
    model: &crate::scenario::LoadedScenario,
    specimen: Option<&Path>,
    current: &Current,
    noise: &NoiseFloor,
) -> Fitted {
    let (lo, hi) = effect.range(model);
    let specimen: Result<Option<PathBuf>, String> = match (effect.needs_new_specimen(), effect.shared_specimen(model)) {
        (false, _) => Ok(specimen.map(Path::to_path_buf)),
        (true, None) => Ok(None),
        (true, Some(preparation)) => evaluator
            .evaluate(&format!("{}_specimen", effect.name()), &preparation, None)
            .map(|e| e.specimen)
            .map_err(|e| format!("{e:#}")),
    };
    let corrected = current.on_baseline_specimen && !effect.needs_new_specimen();
    let mut runs = Vec::new();
    let mut failure = None;
    fit::fit(lo, hi, effect.scale(), |strength| {
        let run = match &specimen {
            Ok(specimen) => {
                let label = format!("{}_{strength:.4e}", effect.name());
                evaluator.evaluate(&label, &effect.overrides(model, strength), specimen.as_deref())
            }
            Err(why) => Err(anyhow::anyhow!("its specimen could not be prepared: {why}")),
        };
        let run = run.map_err(|e| failure = Some(format!("{e:#}"))).ok();
        let error = run.as_ref().map(|e| noise.objective.misfit(&evaluator.evidence(e), corrected));
        runs.push((strength, run));
        error
    });
    let trials = Trials { runs, failure, corrected };
    Fitted { result: judge(evaluator, effect, model, &trials, current, noise), trials }
}

/// What an effect's `trials` show under `noise`: the best strength, its
/// interval, the misfit reached and the verdict.
fn judge(
    evaluator: &Evaluator,
    effect: &dyn Effect,
    model: &crate::scenario::LoadedScenario,
    trials: &Trials,
    current: &Current,
    noise: &NoiseFloor,
) -> EffectResult {
    let (lo, hi) = effect.range(model);
    let misfit = |e: &Evaluation| noise.objective.misfit(&evaluator.evidence(e), trials.corrected);
    let errors = trials.runs.iter().map(|(s, e)| (*s, e.as_ref().map_or(Real::INFINITY, misfit))).collect();
    let fit = fit::Fit::from_trials(errors, lo);
    let reduction = misfit(current.evaluation) - fit.error;
    // Supported: the effect lowers the misfit by more than chi-square's own
    // fluctuation (floor - 1), a test of the nested model; the current model
    // need not fail the floor first, since a mean over many features can hide
    // one feature's clear miss (a pre-peak stiffness 50 % low).
    let supported = fit.error.is_finite() && reduction > noise.floor - 1.0;
    let verdict = match (&trials.failure, fit.error.is_finite()) {
        (Some(why), false) => format!("could not be evaluated: {why}"),
        _ if supported => "supported".to_string(),
        _ => "not above the noise floor".to_string(),
    };
    EffectResult {
        name: effect.name().to_string(),
        signature: effect.signature().to_string(),
        unit: effect.unit().to_string(),
        off: effect.off(model),
        best: fit.best,
        interval: fit.interval(lo, hi, effect.scale(), noise.floor - 1.0),
        error: fit.error,
        reduction,
        supported,
        verdict,
        trials: fit.trials,
    }
}

/// The noise under the model a supported `fitted` effect makes, where it
/// prepares specimens of its own: from its best run and `seeds` more
/// specimens prepared with it at that strength.
fn model_noise(
    evaluator: &Evaluator,
    effect: &dyn Effect,
    model: &crate::scenario::LoadedScenario,
    fitted: &Fitted,
    noise: &NoiseFloor,
    seeds: usize,
) -> anyhow::Result<NoiseFloor> {
    let best = fitted.best().expect("a supported fit has its best run");
    let overrides = effect.overrides(model, fitted.result.best);
    let label = format!("{}_", effect.name());
    let runs = other_seeds(evaluator, &label, &overrides, model.scenario.simulation.seed, seeds)?;
    let specimens: Vec<Evidence> = std::iter::once(best).chain(&runs).map(|e| evaluator.evidence(e)).collect();
    noise.for_model(evaluator.rig, effect.name(), &specimens)
}

/// The variant `overrides` on `count` new specimens, seeds `seed + 1`
/// onwards, in parallel (labelled `{label}seed{n}`).
fn other_seeds(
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

/// The phase errors of every curve, in words.
pub fn describe(comparison: &Comparison) -> String {
    comparison.curves.iter().map(|c| c.summary.clone()).collect::<Vec<_>>().join("; ")
}

fn conclude(applied: &[Applied], baseline: Real, last: Real, noise: &NoiseFloor) -> String {
    // Misfits: noise-weighted (see `objective`).
    let names = applied.iter().map(|a| format!("{} = {:.3}", a.name, a.strength)).collect::<Vec<_>>().join(", ");
    match (applied.is_empty(), last <= noise.floor) {
        (true, true) => format!(
            "the model agrees with the measurements within the noise floor ({:.3} <= {:.3}): no effect is needed",
            baseline, noise.floor
        ),
        (true, false) => format!(
            "unexplained: the error {baseline:.3} is above the noise floor {:.3}, but no registered effect lowers it by more than the floor; the data carry something the registry lacks (see where it fails)",
            noise.floor
        ),
        (false, true) => format!(
            "explained by {names}: the error fell from {baseline:.3} to {last:.3}, within the noise floor {:.3}",
            noise.floor
        ),
        (false, false) => format!(
            "partly explained by {names}: the error fell from {baseline:.3} to {last:.3}, still above the noise floor {:.3}; something else is missing",
            noise.floor
        ),
    }
}

/// Where `diagnose` writes its runs by default.
pub fn default_work_dir(out: &std::path::Path) -> PathBuf {
    out.join("runs")
}
