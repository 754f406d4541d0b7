//! An effect judged on its own runs: run at the strength its trials fitted
//! (and on more specimens, for how its size varies between them), with the
//! lab's misfit taken again from those runs, since the fitted strength came
//! from features interpolated between tried strengths.

use super::effect::{Effect, TrialSpecimen};
use super::evaluate::{Evaluation, Evaluator};
use super::features::{self, Layout, Sampled, mean_sampled};
use super::linalg::{self, Matrix};
use super::model::other_seeds;
use super::statistic::{self, Family, LabVariance, Reference};
use super::{Analysis, DiagnoseOptions, EffectResult, Tried};
use crate::math::Real;
use crate::scenario::LoadedScenario;

/// What an effect's runs are judged against.
pub(super) struct Context<'a> {
    pub evaluator: &'a Evaluator,
    pub model: &'a LoadedScenario,
    pub analysis: &'a Analysis,
    /// The run the round starts from (its specimen is the baseline's).
    pub current: &'a Evaluation,
    pub others: &'a [Evaluation],
    pub layout: &'a Layout,
    pub lab: &'a LabVariance,
    pub lab_features: &'a [Real],
    pub options: &'a DiagnoseOptions,
    pub floor: Real,
}

/// An effect run and judged at one strength.
pub(super) struct Attempt {
    pub strength: Real,
    pub overrides: Vec<String>,
    pub run: Evaluation,
    pub confirmed_on: usize,
    pub judged: Rejudged,
}

/// An effect judged on its own runs: the strength kept, and every strength
/// that ran.
pub(super) struct AtFit {
    pub chosen: Attempt,
    pub tried: Vec<Tried>,
}

/// Runs `result`'s effect at its fitted strength; where those runs leave the
/// data beyond the floor, the strengths halfway to its tried neighbours
/// (within its interval) run too, and the one with the lowest misfit with
/// the round's covariance is kept: one with each strength's own scatter
/// favours the strength that scatters most. Measured on the cyclic box
/// (stop 28): a lab at wall friction 0.016 fitted at 0.024 between tried 0
/// and 0.12 left 5.3 on its runs, above the floor 3.5; 0.012 gave 3.3.
/// Under a variant of the smoother (not kept) 0.056 won by its own scatter
/// (1.4), with the curve's NRMSE 0.47 against 0.13 at 0.012.
pub(super) fn run_at_fit(cx: &Context, effect: &dyn Effect, result: &EffectResult) -> anyhow::Result<AtFit> {
    let k = cx.analysis.features.effects.iter().position(|e| e.name == result.name).expect("a fitted effect");
    let trials_on = &cx.analysis.features.effects[k].specimen;
    let start = match trials_on {
        TrialSpecimen::Baseline => cx.current.specimen.clone(),
        TrialSpecimen::Fresh => None,
        TrialSpecimen::Shared(preparation) => cx.evaluator.evaluate("shared specimen", preparation, None)?.specimen,
    };
    let attempt = |strength: Real| -> anyhow::Result<Attempt> {
        let overrides = effect.overrides(cx.model, strength);
        let run = cx.evaluator.evaluate(&format!("applied_{}", result.name), &overrides, start.as_deref())?;
        let confirmation = confirm(cx, effect, strength, trials_on, &run)?;
        let judged = rejudge(cx.analysis, k, &run, cx.layout, cx.lab, cx.lab_features, &confirmation);
        Ok(Attempt { strength, overrides, run, confirmed_on: confirmation.specimens, judged })
    };
    let judged_at =
        |a: &Attempt| Tried { strength: a.strength, misfit: a.judged.misfit, common_misfit: a.judged.common };
    let mut chosen = attempt(result.best)?;
    let mut tried = vec![judged_at(&chosen)];
    if chosen.judged.misfit > cx.floor {
        let e = &cx.analysis.features.effects[k];
        let xs: Vec<Real> = e.nodes.iter().map(|n| n.0).collect();
        for strength in e.axis.halfway_to_neighbours(&xs, result.best, result.interval) {
            if let Ok(next) = attempt(strength) {
                tried.push(judged_at(&next));
                if next.judged.common < chosen.judged.common {
                    chosen = next;
                }
            }
        }
    }
    Ok(AtFit { chosen, tried })
}

/// The winner at its fitted strength on more specimens.
struct Confirmation {
    specimens: usize,
    /// Where its trials continue the baseline's specimen: the effect's shift
    /// (features at the strength minus at "off") on each specimen, the
    /// baseline's first.
    shifts: Vec<Vec<Real>>,
    /// Otherwise: the features of each specimen prepared under it (the
    /// applied run's first).
    specimens_under: Vec<Vec<Real>>,
    /// Their curves, for the prediction on the page.
    samples: Vec<Sampled>,
}

/// Runs an effect at `strength` on `options.model_noise_seeds` more
/// specimens: continuing their prepared specimens where its trials continue
/// the baseline's (the spread of its shift is how its size varies between
/// specimens), else preparing them under it (their mean is the prediction,
/// their scatter its own).
fn confirm(
    cx: &Context,
    effect: &dyn Effect,
    strength: Real,
    trials_on: &TrialSpecimen,
    applied: &Evaluation,
) -> anyhow::Result<Confirmation> {
    let (evaluator, model, features, others, layout) =
        (cx.evaluator, cx.model, &cx.analysis.features, cx.others, cx.layout);
    use rayon::prelude::*;
    let m = cx.options.model_noise_seeds.min(others.len());
    let feat = |e: &Evaluation| layout.sample(&e.curves).and_then(|s| layout.features(&s));
    let overrides = effect.overrides(model, strength);
    let label = format!("{}_confirm_", effect.name());
    let mut c = Confirmation { specimens: 0, shifts: Vec::new(), specimens_under: Vec::new(), samples: Vec::new() };
    if *trials_on == TrialSpecimen::Baseline {
        if let Some(f) = feat(applied) {
            c.shifts.push(f.iter().zip(&features.current).map(|(a, b)| a - b).collect());
        }
        let runs: Vec<(Evaluation, &Evaluation)> = others[..m]
            .par_iter()
            .map(|o| Ok((evaluator.evaluate(&label, &overrides, o.specimen.as_deref())?, o)))
            .collect::<anyhow::Result<_>>()?;
        c.specimens = runs.len();
        for (run, off) in &runs {
            if let (Some(f), Some(f0)) = (feat(run), feat(off)) {
                c.shifts.push(f.iter().zip(&f0).map(|(a, b)| a - b).collect());
            }
        }
    } else {
        let seed = model.scenario.simulation.seed;
        let runs = other_seeds(evaluator, &label, &overrides, seed, m)?;
        c.specimens = runs.len();
        for run in std::iter::once(applied).chain(&runs) {
            if let Some(s) = layout.sample(&run.curves)
                && let Some(f) = layout.features(&s)
            {
                c.specimens_under.push(f);
                c.samples.push(s);
            }
        }
    }
    Ok(c)
}

/// Per-feature sample variances of `rows` (None for fewer than three).
fn variances(rows: &[Vec<Real>]) -> Option<Vec<Real>> {
    (rows.len() >= 3).then(|| {
        let refs: Vec<&[Real]> = rows.iter().map(|r| r.as_slice()).collect();
        let mean = linalg::mean_of(&refs);
        (0..mean.len())
            .map(|i| rows.iter().map(|r| (r[i] - mean[i]).powi(2)).sum::<Real>() / (rows.len() - 1) as Real)
            .collect()
    })
}

/// A winner judged again on its own runs.
pub(super) struct Rejudged {
    pub misfit: Real,
    /// The misfit with the round's covariance, before the winner's own
    /// scatter is added: what strengths are compared by (a strength whose
    /// specimens scatter more would otherwise fit better for it).
    pub common: Real,
    /// The standard deviation the prediction's own uncertainty (its
    /// specimens' mean, or the drift of a run continuing the baseline's)
    /// gives `common`: what two effects' runs must differ by more than.
    pub common_sd: Real,
    pub prediction: Sampled,
}

/// The winner's misfit against the lab from its runs at the fitted
/// strength: where its trials continue the baseline's specimen, the applied
/// run corrected by the baseline's offset, with how the effect's size
/// varies between specimens added to the variance; else the mean of the
/// specimens prepared under it, with their scatter where it is larger.
fn rejudge(
    a: &Analysis,
    k: usize,
    run: &Evaluation,
    layout: &Layout,
    lab: &LabVariance,
    lab_features: &[Real],
    confirmation: &Confirmation,
) -> Rejudged {
    let features = &a.features;
    let e = &features.effects[k];
    let mut reference = Reference::new(features, |_| true);
    let mut lab = lab.clone();
    let f = layout.names().len() as Real;
    let mean = mean_sampled(&features.samples);
    let sampled = layout.sample(&run.curves);
    if !confirmation.specimens_under.is_empty() {
        let rows = &confirmation.specimens_under;
        let refs: Vec<&[Real]> = rows.iter().map(|r| r.as_slice()).collect();
        let prediction = linalg::mean_of(&refs);
        let factor = 1.0 / rows.len() as Real;
        let (chi2, variance) = statistic::chi2_with_variance(&reference, &lab, factor, &prediction, lab_features);
        let (common, common_sd) = (chi2 / f, variance.sqrt() / f);
        if let Some(v) = variances(rows) {
            reference.specimen_cov = reference.specimen_cov.with_variances_at_least(&v);
        }
        let misfit = statistic::chi2_of(&reference, &lab, factor, &prediction, lab_features) / f;
        return Rejudged { misfit, common, common_sd, prediction: mean_sampled(&confirmation.samples) };
    }
    let drift = match e.family {
        Family::Corrected { drift } => drift,
        _ => features.drift.unwrap_or(1.0),
    };
    let predicted: Option<Vec<Real>> = sampled.as_ref().and_then(|s| layout.features(s)).map(|rf| {
        let shift = e.reference_shift.clone().unwrap_or_else(|| vec![0.0; rf.len()]);
        rf.iter().zip(&shift).zip(&reference.offset).map(|((x, s), o)| x + s - o).collect()
    });
    let factor = 1.0 / reference.n as Real + drift;
    let chi2 = |lab: &LabVariance| {
        predicted.as_ref().map_or((Real::INFINITY, 0.0), |p| {
            let (chi2, variance) = statistic::chi2_with_variance(&reference, lab, factor, p, lab_features);
            (chi2 / f, variance.sqrt() / f)
        })
    };
    let (common, common_sd) = chi2(&lab);
    // The lab's shift and the baseline's each depart from the mean shift.
    if let Some(v) = variances(&confirmation.shifts) {
        lab.interaction = Some(Matrix::diagonal(&v.iter().map(|x| 2.0 * x).collect::<Vec<_>>()));
    }
    let (misfit, _) = chi2(&lab);
    let prediction = match sampled {
        Some(s) => corrected_curve(&s, &features.samples[0], &mean),
        None => mean,
    };
    Rejudged { misfit, common, common_sd, prediction }
}

/// A run on the baseline's specimen moved to the specimens' mean:
/// `run - (baseline - mean)`, sample by sample.
fn corrected_curve(run: &Sampled, baseline: &Sampled, mean: &Sampled) -> Sampled {
    let fix =
        |r: &[Real], b: &[Real], m: &[Real]| r.iter().zip(b).zip(m).map(|((r, b), m)| r - b + m).collect::<Vec<_>>();
    Sampled {
        blocks: run
            .blocks
            .iter()
            .zip(&baseline.blocks)
            .zip(&mean.blocks)
            .map(|((r, b), m)| features::SampledBlock {
                y: fix(&r.y, &b.y, &m.y),
                v: match (&r.v, &b.v, &m.v) {
                    (Some(r), Some(b), Some(m)) => Some(fix(r, b, m)),
                    _ => None,
                },
            })
            .collect(),
    }
}
