//! Effects the trials cannot tell apart, judged on their own runs.
//!
//! The ranking comes from features interpolated between tried strengths on
//! few specimens. Where it leaves two effects within a likelihood factor e
//! of each other (or the first unsupported, a supported one below it), or
//! where the winner's own runs leave the data beyond the floor while another
//! supported effect would account for them, both run at their fitted
//! strengths on the same confirmation specimens, and the one whose runs fit
//! the lab better by a deviance of `statistic::AMBIGUITY` (2, the factor e)
//! plus two standard deviations of their runs' own noise wins, if it is
//! supported. Measured on the cyclic box (stop 29): wall friction 0.016 and
//! stone friction both make the sleeper's bed give way; the trials left 4
//! labs at or above the limits undecided or wrong between them, and the
//! runs settle one (stone friction 0.2), the others staying within their
//! runs' noise.

use super::EffectResult;
use super::effect::Effect;
use super::on_runs::{AtFit, Context, run_at_fit};
use super::statistic::AMBIGUITY;
use crate::math::Real;
use serde::Serialize;

/// One contender, judged on its own runs.
#[derive(Debug, Clone, Serialize)]
pub struct Contender {
    pub name: String,
    pub strength: Real,
    pub unit: String,
    pub supported: bool,
    /// Its runs' misfit with the round's covariance.
    pub misfit: Real,
    /// That misfit's standard deviation from its prediction's uncertainty.
    pub misfit_sd: Real,
}

/// Why effects were run against each other, what their runs gave, and which
/// (if any) their runs tell apart.
#[derive(Debug, Clone, Serialize)]
pub struct Contest {
    pub why: String,
    /// Best first, by their runs.
    pub contenders: Vec<Contender>,
    pub chosen: Option<String>,
}

impl Contest {
    /// What the contenders' runs gave, in words.
    pub fn runs_words(&self, floor: Real) -> String {
        let each: Vec<String> = self
            .contenders
            .iter()
            .map(|c| format!("{} at {:.4} {} left {:.3} ± {:.3}", c.name, c.strength, c.unit, c.misfit, c.misfit_sd))
            .collect();
        let outcome = match &self.chosen {
            Some(name) => format!("{name} fits better by more than a likelihood factor e beyond their runs' noise"),
            None => "their runs do not tell them apart, or the better is not supported".to_string(),
        };
        format!(
            "run at their fitted strengths on the same specimens, {} (misfit with the round's covariance ± its sd from \
             the runs' own noise; floor {floor:.3}): {outcome}",
            each.join(", ")
        )
    }

    /// The contest in words, with why it was run.
    pub fn words(&self, floor: Real) -> String {
        format!("{}: {}.", self.why, self.runs_words(floor))
    }
}

/// A round's winner after any contest: the winner, its runs where they were
/// made in the contest, and the contest.
pub(super) struct Settled {
    pub winner: Option<EffectResult>,
    pub runs: Option<AtFit>,
    pub contest: Option<Contest>,
}

/// For a round whose data lie beyond the floor: runs the pair the trials
/// cannot tell apart ([`without_winner`]), or the winner and its
/// [`challenger`] where the winner's own runs leave the data beyond the
/// floor, and takes the one their runs choose ([`decide`]). A winner its
/// challenger does not beat stays.
pub(super) fn settle<'e>(
    cx: &Context,
    effect_of: &dyn Fn(&str) -> &'e dyn Effect,
    ranking: &[EffectResult],
    winner: Option<EffectResult>,
    ambiguous_with: Option<&str>,
) -> anyhow::Result<Settled> {
    let mut winner_runs = None;
    let pair = match &winner {
        None => without_winner(ranking, ambiguous_with, cx.floor).map(|(x, y, why)| (x.clone(), y.clone(), why)),
        Some(w) => {
            let runs = run_at_fit(cx, effect_of(&w.name), w)?;
            let left = runs.chosen.judged.misfit;
            winner_runs = Some(runs);
            challenger(ranking, &w.name, cx.floor).filter(|_| left > cx.floor).map(|c| {
                let why = format!(
                    "{}'s runs left the misfit {left:.3}, above the floor, and {} is supported too",
                    w.name, c.name
                );
                (w.clone(), c.clone(), why)
            })
        }
    };
    let Some((x, y, why)) = pair else {
        return Ok(Settled { winner, runs: winner_runs, contest: None });
    };
    let x_runs = match winner_runs {
        Some(runs) => runs,
        None => run_at_fit(cx, effect_of(&x.name), &x)?,
    };
    let y_runs = run_at_fit(cx, effect_of(&y.name), &y)?;
    let judged = |r: &EffectResult, runs: &AtFit| Contender {
        name: r.name.clone(),
        strength: runs.chosen.strength,
        unit: r.unit.clone(),
        supported: r.supported,
        misfit: runs.chosen.judged.common,
        misfit_sd: runs.chosen.judged.common_sd,
    };
    let contenders = vec![judged(&x, &x_runs), judged(&y, &y_runs)];
    let (contest, chosen) = decide(why, contenders, cx.layout.names().len());
    let (winner, runs) = match chosen {
        Some(0) => (Some(x), Some(x_runs)),
        Some(_) => (Some(y), Some(y_runs)),
        None if winner.is_some() => (winner, Some(x_runs)),
        None => (None, None),
    };
    Ok(Settled { winner, runs, contest: Some(contest) })
}

/// The pair to run where a round has no winner: the first-ranked and the
/// second where they are within a factor e (the first supported), or the
/// unsupported first and the best supported effect that would account for
/// the data (its misfit within the floor at best).
pub fn without_winner<'a>(
    ranking: &'a [EffectResult],
    ambiguous_with: Option<&str>,
    floor: Real,
) -> Option<(&'a EffectResult, &'a EffectResult, String)> {
    let first = ranking.first()?;
    if let Some(second) = ambiguous_with {
        let second = ranking.iter().find(|r| r.name == second)?;
        return Some((
            first,
            second,
            format!("{} is supported but explains the data hardly better than {}", first.name, second.name),
        ));
    }
    let below = ranking[1..].iter().find(|r| r.supported && r.error <= floor)?;
    (!first.supported).then(|| {
        (
            first,
            below,
            format!("{} is supported and within the floor at best but ranked below {}", below.name, first.name),
        )
    })
}

/// The effect to run against a winner whose own runs left the data beyond
/// the floor: the best-ranked other supported effect that would account for
/// the data.
pub fn challenger<'a>(ranking: &'a [EffectResult], winner: &str, floor: Real) -> Option<&'a EffectResult> {
    ranking.iter().find(|r| r.name != winner && r.supported && r.error <= floor)
}

/// How many standard deviations of their runs' noise two contenders'
/// deviances must differ by, beyond [`AMBIGUITY`]. Runs prepared under an
/// effect predict by the mean of a few specimens, whose scatter moves the
/// misfit: measured on the cyclic box (stop 29), a margin of 2 alone chose
/// stone friction over the true wall friction in 2 of 4 labs, by
/// deviances of 7.5 and 7.9 that their runs' noise (sd ~4) covers.
const RUN_NOISE_SDS: Real = 2.0;

/// Judges the contenders by their runs: the best is chosen (its index in
/// `contenders`) where it is supported and beats every other by a deviance
/// (F features times the misfits' difference) of [`AMBIGUITY`] plus
/// [`RUN_NOISE_SDS`] standard deviations of that difference.
pub fn decide(why: String, mut contenders: Vec<Contender>, features: usize) -> (Contest, Option<usize>) {
    let f = features as Real;
    let best = (0..contenders.len()).min_by(|&a, &b| contenders[a].misfit.total_cmp(&contenders[b].misfit));
    let best = best.expect("two contenders");
    let b = &contenders[best];
    let clear = contenders.iter().enumerate().filter(|&(k, _)| k != best).all(|(_, c)| {
        let sd = (c.misfit_sd.powi(2) + b.misfit_sd.powi(2)).sqrt();
        f * (c.misfit - b.misfit) >= AMBIGUITY + RUN_NOISE_SDS * f * sd
    });
    let chosen = (clear && b.supported).then_some(best);
    let chosen_name = chosen.map(|k| contenders[k].name.clone());
    contenders.sort_by(|x, y| x.misfit.total_cmp(&y.misfit));
    (Contest { why, contenders, chosen: chosen_name }, chosen)
}

#[cfg(test)]
mod tests {
    use super::super::tests::result;
    use super::*;

    fn contender(name: &str, strength: Real, misfit: Real, misfit_sd: Real, supported: bool) -> Contender {
        Contender { name: name.into(), strength, unit: "mu".into(), supported, misfit, misfit_sd }
    }

    /// The pair run without a winner: the first and the second where they
    /// are within a factor e; else an unsupported first and the best
    /// supported effect within the floor below it; none otherwise.
    #[test]
    fn the_pair_without_a_winner_is_the_first_and_who_rivals_it() {
        let floor = 3.5;
        let ranking = [result("a", 2.0, true), result("b", 2.5, false), result("c", 3.0, true)];
        let (x, y, why) = without_winner(&ranking, Some("b"), floor).unwrap();
        assert_eq!((x.name.as_str(), y.name.as_str()), ("a", "b"));
        assert!(why.contains("hardly better than b"), "{why}");
        let unsupported_first = [result("a", 2.0, false), result("b", 4.0, true), result("c", 3.0, true)];
        let (x, y, _) = without_winner(&unsupported_first, None, floor).unwrap();
        assert_eq!((x.name.as_str(), y.name.as_str()), ("a", "c"), "b is beyond the floor");
        let none_within = [result("a", 2.0, false), result("b", 4.0, true)];
        assert!(without_winner(&none_within, None, floor).is_none());
        assert_eq!(challenger(&ranking, "a", floor).map(|r| r.name.as_str()), Some("c"));
    }

    /// The runs decide only by a deviance (F times the misfits' difference)
    /// of 2 plus 2 sd of their noise, and only for a supported effect: with
    /// 7 features and no noise, misfits 3.0 and 3.2 differ by 1.4
    /// (undecided), 3.0 and 3.4 by 2.8 (decided); with sd 0.2 each the
    /// difference must reach 2 + 2 * 7 * 0.28 = 5.96 (misfits 3.0 and 3.8: 5.6, undecided).
    #[test]
    fn the_runs_decide_by_a_likelihood_factor_e_beyond_their_noise_for_a_supported_effect() {
        let (contest, chosen) =
            decide("why".into(), vec![contender("a", 0.2, 3.2, 0.0, true), contender("b", 0.1, 3.0, 0.0, true)], 7);
        assert_eq!((chosen, contest.chosen), (None, None));
        assert_eq!(contest.contenders[0].name, "b", "best first");
        let (contest, chosen) =
            decide("why".into(), vec![contender("a", 0.2, 3.4, 0.0, true), contender("b", 0.1, 3.0, 0.0, true)], 7);
        assert_eq!((chosen, contest.chosen.as_deref()), (Some(1), Some("b")));
        assert!(contest.words(3.5).starts_with("why: run at"), "{}", contest.words(3.5));
        assert!(contest.runs_words(3.5).contains("b at 0.1000 mu left 3.000 ± 0.000"), "{}", contest.runs_words(3.5));
        let (_, chosen) =
            decide("why".into(), vec![contender("a", 0.2, 3.8, 0.2, true), contender("b", 0.1, 3.0, 0.2, true)], 7);
        assert_eq!(chosen, None, "within the runs' noise");
        let (_, chosen) =
            decide("why".into(), vec![contender("a", 0.2, 3.9, 0.2, true), contender("b", 0.1, 3.0, 0.2, true)], 7);
        assert_eq!(chosen, Some(1), "6.3 beyond 5.96");
        let unsupported = vec![contender("a", 0.2, 3.4, 0.0, true), contender("b", 0.1, 3.0, 0.0, false)];
        let (_, chosen) = decide("why".into(), unsupported, 7);
        assert_eq!(chosen, None, "an unsupported effect is never chosen");
    }
}
