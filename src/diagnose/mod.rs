//! `ballast diagnose`: which physical effect is the model missing?
//!
//! 1. The model side (`model`): the baseline, other specimen seeds, a probe,
//!    and every applicable effect at fixed strengths of its range (`grid`),
//!    on the baseline's specimen or on one prepared under the effect. None of
//!    these runs depends on the measured values, and all go through the run
//!    cache.
//! 2. Features (`features`): windowed fits of each curve's phases and shape,
//!    the runs resampled at the measured abscissae; the measurement noise
//!    read off the lab curves (`noise`).
//! 3. The test (`statistic`): each effect's chi^2 profile with the features'
//!    covariance (specimen scatter, drift, lab repeats and noise), its
//!    support the fall of chi^2 with any one feature left out.
//! 4. Calibration by simulation (`calibration`): null cases from the
//!    model's own specimens set the support thresholds at the stated
//!    false-positive rate and the floor; simulated effects give each
//!    effect's detection limit and interval width (`power`).
//! 5. The winner (first ranked and supported) runs at its fitted strength,
//!    on more specimens for its own scatter (`on_runs`); effects the
//!    trials cannot tell apart run so against each other (`contest`). The
//!    winner is applied, and the next round
//!    looks for a second effect; with several applied, each is refitted with
//!    the others on. The verdict (`verdict`) follows rules that keep it from
//!    contradicting the curves or claiming more than the rig can tell.

pub mod calibration;
pub mod contest;
pub mod effect;
pub mod effects;
pub mod evaluate;
pub mod features;
pub mod grid;
pub mod history;
pub mod linalg;
pub mod model;
pub mod noise;
mod on_runs;
pub mod power;
pub mod report;
pub mod smoother;
pub mod statistic;
pub mod verdict;

use crate::compare::Comparison;
use crate::math::Real;
use calibration::{Calibration, NULL_DRAWS, calibrate, interval_tolerance, null_cases};
use effect::{Effect, TrialSpecimen, registry};
use evaluate::{Evaluation, Evaluator};
use features::{Layout, Sampled, mean_sampled};
use linalg::Matrix;
use model::{ModelRuns, run_round};
use noise::MeasurementNoise;
use power::{EffectPower, PowerInputs, RemedyLimit};
use serde::Serialize;
use statistic::{CaseStat, EffectStat, Family, LabVariance, ModelFeatures, Precisions, Reference, evaluate};
use verdict::Kind;

/// How to diagnose.
#[derive(Debug, Clone)]
pub struct DiagnoseOptions {
    /// Effects to consider (names); None = every applicable one.
    pub effects: Option<Vec<String>>,
    /// Greedy rounds (effects added one after another).
    pub rounds: usize,
    /// Extra specimen seeds: the scatter, the model's mean, and the null
    /// cases of the calibration (each of them in turn as the lab).
    pub noise_seeds: usize,
    /// Extra specimen seeds run with a winning effect at its strength, for
    /// how its size varies between specimens (0: not measured).
    pub model_noise_seeds: usize,
    /// The false-positive rate the support thresholds are set at.
    pub alpha: Real,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        // 24 seeds: 25 specimens give 24 independent null cases, enough to
        // set a 5 % threshold (fewer than 19 cannot: the expected rate of a
        // threshold at the largest of m null values is 1 / (m + 1)).
        DiagnoseOptions { effects: None, rounds: 2, noise_seeds: 24, model_noise_seeds: 3, alpha: 0.05 }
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
    /// Strengths the data cannot tell from `best` (chi^2 within the
    /// calibrated tolerance of its minimum).
    pub interval: (Real, Real),
    /// Misfit (chi^2 / F) at the best strength.
    pub error: Real,
    /// Misfit at "off" in this effect's terms minus `error`.
    pub reduction: Real,
    /// chi^2 + log det C at the best strength (relative): what effects are
    /// ranked by.
    pub deviance: Real,
    /// The fall of chi^2 with any one feature left out (the smallest).
    pub support: Real,
    /// What the support must exceed (calibrated on null cases).
    pub threshold: Real,
    /// The share of null cases whose support reaches this one.
    pub p_value: Real,
    pub supported: bool,
    pub verdict: String,
    /// Where its trials got their specimens (a preparation the effect
    /// changes is prepared under it).
    pub trials_on: TrialSpecimen,
    /// How its trials predicted the specimens' mean.
    pub family: Family,
    /// How its shift varies between specimens, as a share of their scatter
    /// (the mean over features; see `statistic::EffectFeatures::interaction`).
    pub spread: Real,
    /// (strength, misfit) at each strength that ran, "off" included.
    pub trials: Vec<(Real, Real)>,
    /// Trials that failed, and why.
    pub failures: Vec<String>,
}

/// One greedy round.
#[derive(Debug, Clone, Serialize)]
pub struct Round {
    /// Misfit of the model the round starts from.
    pub baseline_error: Real,
    /// Where it fails, in words.
    pub where_it_fails: String,
    /// Best first (lowest misfit reached).
    pub ranking: Vec<EffectResult>,
    pub winner: Option<String>,
    pub calibration: Calibration,
    /// Family-wise p of the strongest support.
    pub family_p: Real,
    /// Where the first-ranked effect is supported but the second explains
    /// the data nearly as well (deviance within `statistic::AMBIGUITY`): its
    /// name.
    pub ambiguous_with: Option<String>,
    /// Where effects the trials could not tell apart (or a winner whose
    /// runs left the data beyond the floor, and another supported effect)
    /// were run against each other: what their runs gave.
    pub contest: Option<contest::Contest>,
}

/// An effect the diagnosis switched on.
#[derive(Debug, Clone, Serialize)]
pub struct Applied {
    pub name: String,
    pub strength: Real,
    pub unit: String,
    pub interval: (Real, Real),
    /// The share of its plausible range the interval covers: near 1, the
    /// data say that it acts, not how strongly.
    pub interval_share: Real,
    pub overrides: Vec<String>,
    /// Specimens its strength was run on to measure how its size varies
    /// between specimens (besides the baseline's).
    pub confirmed_on: usize,
    /// Each strength its runs were judged at: the fitted one first, then,
    /// where that left the data beyond the floor, those halfway to its
    /// tried neighbours.
    pub tried: Vec<Tried>,
}

/// The winner's runs at one strength, judged.
#[derive(Debug, Clone, Serialize)]
pub struct Tried {
    pub strength: Real,
    /// With its own specimens' scatter: what the floor is compared with.
    pub misfit: Real,
    /// With the round's covariance: what strengths are chosen by.
    pub common_misfit: Real,
}

/// The specimens and noise behind the covariance.
#[derive(Debug, Clone, Serialize)]
pub struct Scatter {
    pub features: Vec<String>,
    pub specimens: usize,
    /// How the specimen covariance was estimated.
    pub shrinkage: linalg::Shrinkage,
    /// The test probe's drift as a share of the specimen variance.
    pub drift: Option<Real>,
    pub lab_repeats: usize,
    pub measurement_noise: MeasurementNoise,
}

/// Runs made and runs found in the cache.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RunCounts {
    pub made: usize,
    pub reused: usize,
}

/// The model's prediction of the main curve of each measured curve key,
/// and the lab's (mean over its repeats), for the report.
#[derive(Debug, Clone)]
pub struct Predictions {
    pub labels: Vec<String>,
    pub columns: Vec<String>,
    pub x: Vec<Vec<Real>>,
    pub lab: Sampled,
    /// The specimens' mean and standard deviation.
    pub baseline: Sampled,
    pub baseline_sd: Vec<Vec<Real>>,
    /// With the applied effects (None without).
    pub applied: Option<Sampled>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Diagnosis {
    pub scenario: String,
    pub measured: String,
    pub scatter: Scatter,
    pub rounds: Vec<Round>,
    /// With several effects applied: each refitted with the others on.
    pub refits: Vec<EffectResult>,
    pub applied: Vec<Applied>,
    /// Each effect's detection limits as things stand (round 1).
    pub limits: Vec<EffectPower>,
    /// Each effect's detection limits with 3 lab repeats, and with twice
    /// the model specimens.
    pub limits_with_remedies: Vec<power::RemedyLimits>,
    /// For a "cannot tell": the remedies tried for the effect in question.
    pub remedies: Vec<RemedyLimit>,
    /// Effects none of whose trials ran: left out of the ranking, the
    /// calibration and the limits, as nothing is known of them.
    pub untried: Vec<Untried>,
    pub baseline_error: Real,
    pub final_error: Real,
    /// The floor a correct model's misfit stays below.
    pub floor: Real,
    /// Main-curve NRMSE against the measured curve, without and with the applied effects.
    pub nrmse: (Real, Real),
    pub kind: Kind,
    pub verdict: String,
    pub runs: RunCounts,
    #[serde(skip)]
    pub predictions: Option<Predictions>,
    #[serde(skip)]
    pub baseline: Option<Comparison>,
    #[serde(skip)]
    pub best: Option<Evaluation>,
    #[serde(skip)]
    pub baseline_evaluation: Option<Evaluation>,
}

/// An effect that could not be tried: why, in words (its first trial's
/// failure, long lists elided), and every trial's failure in full.
#[derive(Debug, Clone, Serialize)]
pub struct Untried {
    pub name: String,
    pub why: String,
    pub failures: Vec<String>,
}

/// Takes the effects none of whose trials ran out of `features` and
/// `candidates` (stop 27: breakage on scanned stones blew up in every
/// trial at the cell's step, and was ranked "not supported" from its "off"
/// alone, and called beyond the rig's sight).
fn drop_untried<'a>(
    features: &mut ModelFeatures,
    candidates: Vec<&'a dyn Effect>,
) -> (Vec<&'a dyn Effect>, Vec<Untried>) {
    let mut untried = Vec::new();
    let mut kept = Vec::new();
    let effects = std::mem::take(&mut features.effects);
    for (e, candidate) in effects.into_iter().zip(candidates) {
        // The "off" node is the baseline's own: a trial must add one.
        if e.nodes.len() < 2 {
            let why = e.failures.first().map_or("no trial ran".to_string(), |f| {
                format!(
                    "every trial failed; the first: {}",
                    elide_long_parentheses(f.lines().next().unwrap_or_default())
                )
            });
            untried.push(Untried { name: e.name, why, failures: e.failures });
        } else {
            features.effects.push(e);
            kept.push(candidate);
        }
    }
    (kept, untried)
}

/// `text` with every parenthesis longer than a line (a trial's list of
/// overrides) shortened to "(...)", so a verdict names a failure's cause
/// without its settings.
fn elide_long_parentheses(text: &str) -> String {
    const LONGEST: usize = 80;
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find('(') {
        let close = rest[open..].char_indices().scan(0i32, |depth, (k, c)| {
            *depth += match c {
                '(' => 1,
                ')' => -1,
                _ => 0,
            };
            Some((k, *depth))
        });
        let Some(end) = close.filter(|(_, depth)| *depth == 0).map(|(k, _)| open + k).next() else { break };
        out += &rest[..open];
        out += if end - open > LONGEST { "(...)" } else { &rest[open..=end] };
        rest = &rest[end + 1..];
    }
    out + rest
}

/// A round's statistics on the real lab, with its calibration.
struct Analysis {
    features: ModelFeatures,
    case: CaseStat,
    calibration: Calibration,
    results: Vec<EffectResult>,
}

/// Runs the diagnosis. `evaluator` holds the scenario (with the user's
/// overrides) and the measurements.
pub fn diagnose(mut evaluator: Evaluator, options: &DiagnoseOptions) -> anyhow::Result<Diagnosis> {
    let registered: Vec<Box<dyn Effect>> = registry()
        .into_iter()
        .filter(|e| options.effects.as_ref().is_none_or(|names| names.iter().any(|n| n == e.name())))
        .collect();
    let model = evaluator.scenario(&[])?;
    let baseline = evaluator.evaluate("baseline", &[], None)?;
    let layout = Layout::new(evaluator.rig, &evaluator.measured, &baseline.curves)?;
    let candidates: Vec<&dyn Effect> = registered.iter().map(|e| e.as_ref()).filter(|e| e.applicable(&model)).collect();
    if candidates.is_empty() {
        anyhow::bail!("no registered effect applies to {}", evaluator.scenario_path.display());
    }
    let runs = run_round(&evaluator, &model, baseline.clone(), Vec::new(), options.noise_seeds, &candidates, true)?;
    let others = runs.others.clone();
    let specimens: Vec<&Evaluation> = std::iter::once(&baseline).chain(&others).collect();
    let mut features = ModelFeatures::new(&layout, &runs, &specimens)?;
    let (candidates, untried) = drop_untried(&mut features, candidates);
    if candidates.is_empty() {
        let why: Vec<String> = untried.iter().map(|u| format!("{}: {}", u.name, u.why)).collect();
        anyhow::bail!("no effect could be tried on {}: {}", evaluator.scenario_path.display(), why.join("; "));
    }
    let mean = mean_sampled(&features.samples);
    let noise = MeasurementNoise::estimate(&layout, &mean);
    let lab = LabVariance {
        repeats: layout.lab().len(),
        noise_cov: noise.feature_covariance(&layout, &mean),
        specimen_factor: 1.0,
        extra_model_specimens: 0,
        interaction: None,
    };
    let lab_features = layout.lab_features().ok_or_else(|| {
        anyhow::anyhow!(
            "{}: a feature cannot be taken from the measured curve (does it rise?)",
            evaluator.measured.file()
        )
    })?;
    let first = analyse(features, &layout, &noise, &lab, &lab_features, &candidates, &model, options);
    let floor = first.calibration.floor;
    let units: Vec<String> = candidates.iter().map(|e| e.unit().to_string()).collect();
    let power = PowerInputs {
        model: &first.features,
        layout: &layout,
        noise: &noise,
        lab: &lab,
        calibration: &first.calibration,
    };
    let limits = power.limits(&units);
    let limits_with_remedies = power.limits_with_remedies(&units);
    let scatter = Scatter {
        features: layout.names().to_vec(),
        specimens: first.features.specimens.len(),
        shrinkage: first.features.shrinkage,
        drift: first.features.drift,
        lab_repeats: lab.repeats,
        measurement_noise: noise.clone(),
    };
    let baseline_error = first.case.baseline_chi2 / layout.names().len() as Real;
    let base_specimens: Vec<Vec<Real>> = first.features.specimens.clone();
    let interactions: Vec<(String, Vec<Real>)> =
        first.features.effects.iter().map(|e| (e.name.clone(), e.interaction.clone())).collect();
    let base_samples = first.features.samples.clone();

    let user_base = evaluator.base.clone();
    let mut rounds = Vec::new();
    let mut applied: Vec<Applied> = Vec::new();
    let mut current = baseline.clone();
    let mut final_error = baseline_error;
    let mut applied_prediction: Option<Sampled> = None;
    let mut analysis = Some(first);
    let mut remedies = Vec::new();
    let mut contested_words = None;
    for round in 0..options.rounds {
        let a = match analysis.take() {
            Some(a) => a,
            None => {
                let model = evaluator.scenario(&[])?;
                let candidates: Vec<&dyn Effect> = registered
                    .iter()
                    .map(|e| e.as_ref())
                    .filter(|e| !applied.iter().any(|a| a.name == e.name()) && e.applicable(&model))
                    .filter(|e| !untried.iter().any(|u| u.name == e.name()))
                    .collect();
                if candidates.is_empty() {
                    break;
                }
                let runs = run_round(&evaluator, &model, current.clone(), others.clone(), 0, &candidates, false)?;
                let mut features = ModelFeatures::new(&layout, &runs, &specimens)?;
                features.specimens = base_specimens.clone();
                features.samples = base_samples.clone();
                for e in &mut features.effects {
                    e.interaction =
                        interactions.iter().find(|(n, _)| *n == e.name).map_or(Vec::new(), |(_, v)| v.clone());
                }
                analyse(features, &layout, &noise, &lab, &lab_features, &candidates, &model, options)
            }
        };
        let model = evaluator.scenario(&[])?;
        let mut ranking = a.results.clone();
        ranking.sort_by(|x, y| x.deviance.total_cmp(&y.deviance));
        let detected = a.case.detected(&a.calibration.thresholds);
        let winner = detected.map(|k| a.results[k].clone());
        let family_p = a.calibration.family_p(&a.case);
        let ambiguous_with = (winner.is_none() && ranking.first().is_some_and(|r| r.supported))
            .then(|| ranking.get(1).map(|r| r.name.clone()))
            .flatten();
        let beyond_floor = a.case.baseline_chi2 / layout.names().len() as Real > floor;
        let cx = on_runs::Context {
            evaluator: &evaluator,
            model: &model,
            analysis: &a,
            current: &current,
            others: &others,
            layout: &layout,
            lab: &lab,
            lab_features: &lab_features,
            options,
            floor,
        };
        let effect_of =
            |name: &str| registered.iter().find(|e| e.name() == name).expect("a registered effect").as_ref();
        let contest::Settled { winner, runs: winner_runs, contest } = if round == 0 && beyond_floor {
            contest::settle(&cx, &effect_of, &ranking, winner, ambiguous_with.as_deref())?
        } else {
            contest::Settled { winner, runs: None, contest: None }
        };
        let winner_share = winner.as_ref().map(|w| {
            let k = a.features.effects.iter().position(|e| e.name == w.name).expect("the winner was fitted");
            a.features.effects[k].axis.share_of_range(w.interval.0, w.interval.1)
        });
        let unidentified = winner_share.is_some_and(|share| share >= verdict::UNIDENTIFIED_SHARE);
        if round == 0 && winner.is_none() {
            contested_words =
                contested(&ranking, ambiguous_with.as_deref(), family_p, floor).map(|words| match &contest {
                    Some(c) => format!("{words}; {}", c.runs_words(floor)),
                    None => words,
                });
        }
        if round == 0 && (winner.is_none() || unidentified) {
            // Beyond the floor, effects that would account for the data
            // are what the remedies are for.
            let leaning = family_p < calibration::LEAN_P
                || ambiguous_with.is_some()
                || unidentified
                || (beyond_floor && contested_words.is_some());
            remedies = settle(&power_of(&a, &layout, &noise, &lab), &a, &ranking, &limits, leaning);
        }
        rounds.push(Round {
            baseline_error: a.case.baseline_chi2 / layout.names().len() as Real,
            where_it_fails: describe(&current.comparison),
            ranking: ranking.clone(),
            winner: winner.as_ref().map(|w| w.name.clone()),
            calibration: a.calibration.clone(),
            family_p,
            ambiguous_with,
            contest,
        });
        let Some(win) = winner else { break };
        let on_runs::AtFit { chosen, tried } = match winner_runs {
            Some(runs) => runs,
            None => on_runs::run_at_fit(&cx, effect_of(&win.name), &win)?,
        };
        let on_runs::Attempt { strength, overrides, run, confirmed_on, judged } = chosen;
        applied.push(Applied {
            name: win.name.clone(),
            strength,
            unit: win.unit.clone(),
            interval: win.interval,
            interval_share: winner_share.expect("a winner has its share"),
            overrides: overrides.clone(),
            confirmed_on,
            tried,
        });
        final_error = judged.misfit;
        applied_prediction = Some(judged.prediction);
        evaluator.base.extend(overrides);
        current = run;
    }
    let refits = if applied.len() > 1 {
        refit(&mut evaluator, &user_base, &mut applied, &registered, &layout, &lab_features, &others, &specimens)?
    } else {
        Vec::new()
    };
    let predictions = predictions(&layout, &base_samples, applied_prediction);
    let nrmse = (
        nrmse_of(&predictions.baseline, &predictions.lab),
        predictions.applied.as_ref().map_or(Real::NAN, |p| nrmse_of(p, &predictions.lab)),
    );
    let applied_words: Vec<String> =
        applied.iter().map(|a| format!("{} = {:.4} {}", a.name, a.strength, a.unit)).collect();
    let lean = rounds.first().filter(|r| r.winner.is_none()).and_then(|r| {
        let first = r.ranking.first()?;
        let words = format!(
            "{} at {:.4} {} (consistent with {:.4} to {:.4}; p = {:.2} family-wise)",
            first.name, first.best, first.unit, first.interval.0, first.interval.1, r.family_p
        );
        match &r.ambiguous_with {
            Some(second) => Some(format!(
                "{words} or to {second}, which explains them nearly as well (their likelihoods within a factor e): the rig cannot tell which"
            )),
            None => (r.family_p < calibration::LEAN_P).then_some(words),
        }
    });
    let unidentified: Vec<String> = applied
        .iter()
        .filter(|a| a.interval_share >= verdict::UNIDENTIFIED_SHARE)
        .map(|a| {
            format!(
                "{} (consistent with {:.4} to {:.4} {}: {:.0} % of its plausible range)",
                a.name,
                a.interval.0,
                a.interval.1,
                a.unit,
                100.0 * a.interval_share
            )
        })
        .collect();
    let settle_words = remedy_sentence(&remedies);
    let (kind, verdict) = verdict::conclude(&verdict::Evidence {
        applied: &applied_words,
        baseline_misfit: baseline_error,
        final_misfit: final_error,
        floor,
        nrmse: (nrmse.0, if nrmse.1.is_nan() { nrmse.0 } else { nrmse.1 }),
        lean,
        contested: contested_words,
        unidentified: (!unidentified.is_empty()).then(|| unidentified.join(", ")),
        limits: &limits,
        untried: (!untried.is_empty())
            .then(|| untried.iter().map(|u| format!("{} ({})", u.name, u.why)).collect::<Vec<_>>().join("; ")),
        null_specimens: rounds.first().map_or(0, |r| r.calibration.null_specimens),
        settle: settle_words,
    });
    let (made, reused) = evaluator.run_counts();
    Ok(Diagnosis {
        scenario: evaluator.scenario_path.display().to_string(),
        measured: evaluator.measured.file().to_string(),
        scatter,
        rounds,
        refits,
        applied,
        limits,
        limits_with_remedies,
        untried,
        remedies,
        baseline_error,
        final_error,
        floor,
        nrmse,
        kind,
        verdict,
        runs: RunCounts { made, reused },
        predictions: Some(predictions),
        baseline: Some(baseline.comparison.clone()),
        best: Some(current),
        baseline_evaluation: Some(baseline),
    })
}

fn power_of<'a>(
    a: &'a Analysis,
    layout: &'a Layout,
    noise: &'a MeasurementNoise,
    lab: &'a LabVariance,
) -> PowerInputs<'a> {
    PowerInputs { model: &a.features, layout, noise, lab, calibration: &a.calibration }
}

/// Calibrates a round on null cases and judges every effect on the lab.
#[allow(clippy::too_many_arguments)]
fn analyse(
    features: ModelFeatures,
    layout: &Layout,
    noise: &MeasurementNoise,
    lab: &LabVariance,
    lab_features: &[Real],
    effects: &[&dyn Effect],
    model: &crate::scenario::LoadedScenario,
    options: &DiagnoseOptions,
) -> Analysis {
    let nulls = null_cases(&features, layout, noise, lab, NULL_DRAWS);
    let null_specimens = features.specimens.len().saturating_sub(1) / lab.repeats.max(1);
    let calibration = calibrate(&nulls, features.effects.len(), layout.names().len(), options.alpha, null_specimens);
    let reference = Reference::new(&features, |_| true);
    let precisions = Precisions::new(&reference, lab, &features);
    let case = evaluate(&features, &reference, &precisions, lab_features);
    let scatter = reference.specimen_cov.diag();
    let results = (0..features.effects.len())
        .map(|k| {
            let tolerance = interval_tolerance(&features, layout, noise, lab, &calibration, k);
            judge(
                effects[k],
                model,
                &features.effects[k],
                &case.effects[k],
                k,
                &calibration,
                tolerance,
                layout.names().len(),
                &scatter,
            )
        })
        .collect();
    Analysis { features, case, calibration, results }
}

/// One effect's result from its profile.
#[allow(clippy::too_many_arguments)]
fn judge(
    effect: &dyn Effect,
    model: &crate::scenario::LoadedScenario,
    e: &statistic::EffectFeatures,
    stat: &EffectStat,
    k: usize,
    calibration: &Calibration,
    tolerance: Real,
    features: usize,
    reference_scatter: &[Real],
) -> EffectResult {
    let f = features as Real;
    let axis = e.axis;
    let (a, b) = stat.interval(tolerance);
    let (a, b) = (axis.from(a), axis.from(b));
    let supported = stat.support > calibration.thresholds[k];
    let p_value = calibration.p_value(k, stat.support);
    let verdict = if supported {
        format!(
            "supported (support {:.2} > threshold {:.2}; p = {p_value:.3})",
            stat.support, calibration.thresholds[k]
        )
    } else {
        format!(
            "not supported (support {:.2} <= threshold {:.2}; p = {p_value:.2})",
            stat.support, calibration.thresholds[k]
        )
    };
    let trials = e
        .nodes
        .iter()
        .map(|(x, _)| (axis.from(*x), stat.profile.iter().find(|p| p.0 == *x).map_or(Real::NAN, |p| p.1 / f)))
        .collect();
    EffectResult {
        name: e.name.clone(),
        signature: effect.signature().to_string(),
        unit: effect.unit().to_string(),
        off: effect.off(model),
        best: axis.from(stat.best_x),
        interval: (a.min(b), a.max(b)),
        error: stat.chi2_min / f,
        reduction: (stat.chi2_off - stat.chi2_min) / f,
        deviance: stat.deviance,
        support: stat.support,
        threshold: calibration.thresholds[k],
        p_value,
        supported,
        verdict,
        trials_on: e.specimen.clone(),
        family: e.family,
        spread: spread_share(e, reference_scatter),
        trials,
        failures: e.failures.clone(),
    }
}

/// An effect's interaction as a share of the specimens' scatter: the mean
/// over features of its variance over theirs.
fn spread_share(e: &statistic::EffectFeatures, scatter: &[Real]) -> Real {
    if e.interaction.is_empty() {
        return 0.0;
    }
    let shares: Vec<Real> = e.interaction.iter().zip(scatter).filter(|(_, s)| **s > 0.0).map(|(v, s)| v / s).collect();
    shares.iter().sum::<Real>() / shares.len().max(1) as Real
}

/// With several effects applied, each refitted with the others at their
/// strengths (an early winner may have taken over part of a later one's
/// work), kept where it lowers the misfit.
#[allow(clippy::too_many_arguments)]
fn refit(
    evaluator: &mut Evaluator,
    user_base: &[String],
    applied: &mut [Applied],
    registered: &[Box<dyn Effect>],
    layout: &Layout,
    lab_features: &[Real],
    others: &[Evaluation],
    specimens: &[&Evaluation],
) -> anyhow::Result<Vec<EffectResult>> {
    let mut out = Vec::new();
    for k in 0..applied.len() {
        let with_others: Vec<String> =
            applied.iter().enumerate().filter(|&(j, _)| j != k).flat_map(|(_, a)| a.overrides.clone()).collect();
        evaluator.base = user_base.iter().cloned().chain(with_others).collect();
        let model = evaluator.scenario(&[])?;
        let effect = registered.iter().find(|e| e.name() == applied[k].name).expect("a registered effect").as_ref();
        let base_specimen = specimens[0].specimen.clone();
        let start = evaluator.evaluate("refit_base", &[], base_specimen.as_deref())?;
        let runs: ModelRuns = run_round(evaluator, &model, start, others.to_vec(), 0, &[effect], false)?;
        let features = ModelFeatures::new(layout, &runs, specimens)?;
        let reference = Reference::new(&features, |_| true);
        let lab = LabVariance {
            repeats: layout.lab().len(),
            noise_cov: Matrix::zeros(layout.names().len()),
            specimen_factor: 1.0,
            extra_model_specimens: 0,
            interaction: None,
        };
        let precisions = Precisions::new(&reference, &lab, &features);
        let case = evaluate(&features, &reference, &precisions, lab_features);
        let stat = &case.effects[0];
        let e = &features.effects[0];
        let f = layout.names().len() as Real;
        let best = e.axis.from(stat.best_x);
        let (lo, hi) = stat.interval(calibration::chi2_quantile(1.0, 0.95));
        let (lo, hi) = (e.axis.from(lo), e.axis.from(hi));
        let improved = stat.chi2_min < stat.chi2_at(e.axis.to(applied[k].strength));
        let verdict = if improved {
            format!("refitted with the others on: {best:.4} instead of {:.4}", applied[k].strength)
        } else {
            format!("refit no better: {:.4} kept", applied[k].strength)
        };
        let trials = e
            .nodes
            .iter()
            .map(|(x, _)| (e.axis.from(*x), stat.profile.iter().find(|p| p.0 == *x).map_or(Real::NAN, |p| p.1 / f)))
            .collect();
        if improved {
            applied[k].strength = best;
            applied[k].interval = (lo.min(hi), lo.max(hi));
            applied[k].interval_share = e.axis.share_of_range(lo, hi);
            applied[k].overrides = effect.overrides(&model, best);
        }
        out.push(EffectResult {
            name: e.name.clone(),
            signature: effect.signature().to_string(),
            unit: effect.unit().to_string(),
            off: effect.off(&model),
            best,
            interval: (lo.min(hi), lo.max(hi)),
            error: stat.chi2_min / f,
            reduction: (stat.chi2_off - stat.chi2_min) / f,
            deviance: stat.deviance,
            support: stat.support,
            threshold: Real::NAN,
            p_value: Real::NAN,
            supported: improved,
            verdict,
            trials_on: e.specimen.clone(),
            family: e.family,
            spread: spread_share(e, &reference.specimen_cov.diag()),
            trials,
            failures: e.failures.clone(),
        });
    }
    evaluator.base = user_base.iter().cloned().chain(applied.iter().flat_map(|a| a.overrides.clone())).collect();
    Ok(out)
}

/// Effects that would account for the data (their misfit at their best
/// strength within the floor) in a round without a winner, and why the data
/// cannot decide, in words: the registry may hold the cause. Supported ones
/// below the first (or the first too close to the second) cannot be told
/// apart; an unsupported first that accounts for the data is below what the
/// rig can tell from chance (stop 23's benchmark: 3 of 4 hidden effects
/// below the limit called "unexplained" were ranked first). One that leaves
/// the data beyond the floor accounts for part of a misfit it does not
/// explain (an oscillation no effect makes): None, and the verdict stays
/// "unexplained".
fn contested(ranking: &[EffectResult], ambiguous_with: Option<&str>, family_p: Real, floor: Real) -> Option<String> {
    let first = ranking.first()?;
    let accounts = |e: &&EffectResult| e.supported && e.error <= floor;
    let supported: Vec<&str> = ranking.iter().filter(accounts).map(|e| e.name.as_str()).collect();
    let undecided =
        "but no one effect is both ranked first and supported: the data cannot tell which of them is missing";
    match (accounts(&first), ambiguous_with) {
        (true, Some(second)) => {
            Some(format!("{} is supported but explains them hardly better than {second}, {undecided}", first.name))
        }
        (false, _) if !supported.is_empty() => Some(format!(
            "{} {} supported and within the floor at best but ranked below {}, {undecided}",
            supported.join(", "),
            if supported.len() == 1 { "is" } else { "are" },
            first.name
        )),
        _ if !first.supported && first.error <= floor => Some(format!(
            "{} at {:.4} {} (consistent with {:.4} to {:.4}) would bring the misfit within the floor ({:.3}), but is \
             not supported beyond chance (p = {family_p:.2} family-wise): the data cannot tell whether it is missing",
            first.name, first.best, first.unit, first.interval.0, first.interval.1, first.error
        )),
        _ => None,
    }
}

/// For a round without a winner: the remedies for the effect in question:
/// the first-ranked where the data lean to it or it cannot be told from the
/// second (brought to detect the strength it was fitted at), else the effect
/// the rig sees least (brought to half its range).
fn settle(
    power: &PowerInputs,
    a: &Analysis,
    ranking: &[EffectResult],
    limits: &[EffectPower],
    leaning: bool,
) -> Vec<RemedyLimit> {
    let index = |name: &str| a.features.effects.iter().position(|e| e.name == name);
    if leaning
        && let Some(first) = ranking.first()
        && let Some(k) = index(&first.name)
    {
        let fraction = a.features.effects[k].axis.fraction(first.best);
        if fraction != 0.0 {
            return power.remedies(
                k,
                fraction.signum() * a.features.effects[k].axis.sides().iter().map(|s| s.abs()).fold(0.0, Real::max),
                fraction.abs(),
            );
        }
    }
    let weakest = limits.iter().enumerate().max_by(|x, y| x.1.worst().total_cmp(&y.1.worst()));
    match weakest {
        Some((k, p)) if p.worst() > verdict::WEAK_LIMIT => {
            let side =
                p.sides.iter().max_by(|x, y| x.size().total_cmp(&y.size())).map_or(1.0, |s| s.direction * s.reach);
            power.remedies(k, side, verdict::WEAK_LIMIT)
        }
        _ => Vec::new(),
    }
}

/// The remedies in words: the one that settles it, with the cheaper ones
/// that did not; or that none tried does.
fn remedy_sentence(remedies: &[RemedyLimit]) -> Option<String> {
    let (last, cheaper) = remedies.split_last()?;
    let limit = |r: &RemedyLimit| r.fraction.map(|f| format!("{:.0} %", 100.0 * f.abs()));
    let (detected, blind): (Vec<&RemedyLimit>, Vec<&RemedyLimit>) = cheaper.iter().partition(|r| r.fraction.is_some());
    let mut others: Vec<String> = detected.iter().map(|r| format!("{} from {}", r.words, limit(r).unwrap())).collect();
    if !blind.is_empty() {
        let words: Vec<&str> = blind.iter().map(|r| r.words.as_str()).collect();
        others.push(format!("not with {}", words.join(", ")));
    }
    let others = if others.is_empty() { String::new() } else { format!("; {}", others.join("; ")) };
    Some(match (last.settles, limit(last)) {
        (true, Some(from)) => {
            format!("what would settle it: {} (it detects the effect from {from} of the range{others})", last.words)
        }
        (_, Some(from)) => {
            format!("nothing tried settles it: {} detects the effect only from {from} of the range{others}", last.words)
        }
        (_, None) => format!("nothing tried settles it: not even {} detects the effect{others}", last.words),
    })
}

/// The prediction curves for the report.
fn predictions(layout: &Layout, samples: &[Sampled], applied: Option<Sampled>) -> Predictions {
    let baseline = mean_sampled(samples);
    let baseline_sd = (0..baseline.blocks.len())
        .map(|b| {
            let m = &baseline.blocks[b].y;
            (0..m.len())
                .map(|i| {
                    let v = samples.iter().map(|s| (s.blocks[b].y[i] - m[i]).powi(2)).sum::<Real>()
                        / (samples.len().max(2) - 1) as Real;
                    v.sqrt()
                })
                .collect()
        })
        .collect();
    let (mut labels, mut columns, mut x) = (Vec::new(), Vec::new(), Vec::new());
    for (label, column, xs) in layout.blocks() {
        labels.push(label.to_string());
        columns.push(column.to_string());
        x.push(xs.to_vec());
    }
    Predictions { labels, columns, x, lab: mean_sampled(layout.lab()), baseline, baseline_sd, applied }
}

/// Main-curve NRMSE of `prediction` against `lab`, the mean over curve keys
/// (RMSE over the lab curve's range).
fn nrmse_of(prediction: &Sampled, lab: &Sampled) -> Real {
    let values: Vec<Real> = prediction
        .blocks
        .iter()
        .zip(&lab.blocks)
        .filter_map(|(p, l)| crate::compare::metrics::nrmse(&p.y, &l.y))
        .collect();
    values.iter().sum::<Real>() / values.len().max(1) as Real
}

/// The phase errors of every curve, in words.
pub fn describe(comparison: &Comparison) -> String {
    comparison.curves.iter().map(|c| c.summary.clone()).collect::<Vec<_>>().join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use power::Remedy;

    pub(super) fn result(name: &str, error: Real, supported: bool) -> EffectResult {
        EffectResult {
            name: name.into(),
            signature: String::new(),
            unit: "mu".into(),
            off: 0.0,
            best: 0.2,
            interval: (0.1, 0.3),
            error,
            reduction: 0.0,
            deviance: 0.0,
            support: 0.0,
            threshold: 1.0,
            p_value: 0.5,
            supported,
            verdict: String::new(),
            trials_on: TrialSpecimen::Baseline,
            family: Family::Corrected { drift: 0.0 },
            spread: 0.0,
            trials: Vec::new(),
            failures: Vec::new(),
        }
    }

    /// A failure's cause is named without the trial's list of overrides;
    /// short parentheses (a time, an advice) stay.
    #[test]
    fn long_parentheses_are_elided() {
        let long = format!(
            "1e4: variant 'breakage_specimen' ({}): blow-up at step 44 (t = 1.3e-4 s)",
            "shape.0.bonds={ a = 1 } ".repeat(6)
        );
        assert_eq!(
            elide_long_parentheses(&long),
            "1e4: variant 'breakage_specimen' (...): blow-up at step 44 (t = 1.3e-4 s)"
        );
        assert_eq!(elide_long_parentheses("unbalanced (open"), "unbalanced (open");
    }

    /// Beyond the floor without a winner: an effect that would account for
    /// the data leaves the verdict "cannot tell", naming it, whether it is
    /// supported below the first or is the first unsupported; none that
    /// accounts for them leaves it "unexplained" (None).
    #[test]
    fn effects_that_would_account_for_the_data_are_named() {
        let floor = 2.0;
        let unsupported_first = [result("cohesion", 1.5, false), result("rolling_resistance", 3.0, false)];
        let words = contested(&unsupported_first, None, 0.3, floor).unwrap();
        assert!(words.starts_with("cohesion at 0.2000 mu") && words.contains("not supported beyond chance"), "{words}");
        let below_first = [result("cohesion", 2.5, false), result("rolling_resistance", 1.8, true)];
        let words = contested(&below_first, None, 0.3, floor).unwrap();
        assert!(
            words.starts_with("rolling_resistance is supported") && words.contains("ranked below cohesion"),
            "{words}"
        );
        let close = [result("cohesion", 1.5, true), result("rolling_resistance", 1.6, false)];
        assert!(contested(&close, Some("rolling_resistance"), 0.01, floor).unwrap().contains("hardly better"));
        let none_accounts = [result("cohesion", 2.5, false), result("rolling_resistance", 3.0, true)];
        assert_eq!(contested(&none_accounts, None, 0.3, floor), None);
    }

    fn tried(remedy: Remedy, fraction: Option<Real>, settles: bool) -> RemedyLimit {
        RemedyLimit { remedy, words: remedy.words(), fraction, settles }
    }

    /// The sentence names the remedy that settles it only when one does
    /// (stop 23's said "what would settle it: a specimen 4x larger" of a
    /// remedy that did not detect the effect either).
    #[test]
    fn the_remedy_sentence_says_what_settles_it_only_when_one_does() {
        let blind = tried(Remedy::LabRepeats(2), None, false);
        let settles = [blind.clone(), tried(Remedy::LargerSpecimen(4), Some(0.3), true)];
        let words = remedy_sentence(&settles).unwrap();
        assert_eq!(
            words,
            "what would settle it: a specimen 4x larger (it detects the effect from 30 % of the range; not with 2 lab repeats)"
        );
        let short = [blind.clone(), tried(Remedy::LargerSpecimen(4), Some(0.7), false)];
        assert!(remedy_sentence(&short).unwrap().starts_with("nothing tried settles it: a specimen 4x larger detects"));
        let none = [blind, tried(Remedy::LargerSpecimen(4), None, false)];
        assert!(remedy_sentence(&none).unwrap().starts_with("nothing tried settles it: not even a specimen 4x larger"));
        assert_eq!(remedy_sentence(&[]), None);
    }
}
