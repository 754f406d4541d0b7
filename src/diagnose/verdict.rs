//! The conclusion of a diagnosis, by rules that keep it honest:
//!
//! - an effect is reported only where it is supported at the calibrated
//!   false-positive rate, and "explained" only where the misfit with it on
//!   falls within the floor and the main curve fits no worse (NRMSE against
//!   the measured curve) than without it: a verdict does not contradict the
//!   curves on the page;
//! - an applied effect whose interval covers (nearly) its whole plausible
//!   range is not identified: the data say that something like it acts, not
//!   how strongly, and the verdict is "cannot tell", with what would settle
//!   it;
//! - where nothing is supported but the data lie beyond the floor, the data
//!   carry something the registry lacks ("unexplained"); but where an
//!   effect would bring them within the floor and is supported but not the
//!   first ranked (or the first is too close to the second to tell), or is
//!   the first ranked but not supported, the registry may well hold the
//!   cause and the data cannot say which, or whether: "cannot tell", naming
//!   them;
//! - where nothing is supported and the data lean to an effect (its support
//!   above what most correct models reach), or the rig cannot detect an
//!   effect within half its plausible range, the verdict is "cannot tell",
//!   with what would settle it; never "no effect is needed";
//! - "agrees" is left for data the rig could have told apart from every
//!   plausible effect above its detection limit, and did not.

use super::power::EffectPower;
use crate::math::Real;
use serde::Serialize;

/// A detection limit above this fraction of an effect's plausible range
/// means the rig cannot do its job for that effect.
pub const WEAK_LIMIT: Real = 0.5;

/// How much worse (relative) the main curve's NRMSE may come out with the
/// applied effects before the verdict calls it worse: an effect that acts
/// on another channel (cohesion on the dilation) leaves the main curve's
/// fit to its third digit, which is not a worse fit.
pub const NRMSE_TOLERANCE: Real = 0.05;

/// An applied effect whose interval covers at least this share of its
/// plausible range is not identified (stop 26's triaxial calibration: stiffness
/// supported at 0.33, consistent with the whole range 0.33-3, on a cell whose
/// specimens scatter +-40 %, was called "explained").
pub const UNIDENTIFIED_SHARE: Real = 0.95;

/// Null specimens below which the thresholds and the floor are guesses: a
/// scaled chi-square fitted to fewer values than this says little about
/// its own tail (stop 26's triaxial calibration rested on 4).
pub const MIN_NULL_SPECIMENS: usize = 10;

/// The kind of conclusion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Explained,
    PartlyExplained,
    /// An effect is supported but makes the main curve fit worse.
    NotExplained,
    Unexplained,
    CannotTell,
    Agrees,
    /// No null case gave a misfit, so there is no floor to judge by.
    Uncalibrated,
}

/// What the conclusion is drawn from.
pub struct Evidence<'a> {
    /// The applied effects in words (`rolling_resistance = 0.31 mu_r`).
    pub applied: &'a [String],
    pub baseline_misfit: Real,
    pub final_misfit: Real,
    pub floor: Real,
    /// The main curve's NRMSE against the measured one, without and with
    /// the applied effects (the model's prediction: its specimens' mean).
    pub nrmse: (Real, Real),
    /// Round 1's first-ranked effect where the data lean to it: its name,
    /// strength and interval in words.
    pub lean: Option<String>,
    /// Where round 1 found no winner although effects would account for
    /// the data (supported below the first ranked, or too close to the
    /// second; or the first, unsupported): those effects and why the data
    /// cannot decide, in words.
    pub contested: Option<String>,
    /// Applied effects whose interval covers `UNIDENTIFIED_SHARE` of their
    /// plausible range or more, in words.
    pub unidentified: Option<String>,
    pub limits: &'a [EffectPower],
    /// Effects none of whose trials ran, with why, in words.
    pub untried: Option<String>,
    /// The independent null specimens the thresholds and floor rest on.
    pub null_specimens: usize,
    /// What would settle a "cannot tell", in words.
    pub settle: Option<String>,
}

/// The conclusion, kind and words, naming the effects that could not be
/// tried, with a caution where the calibration rests on too few null
/// specimens to hold its stated rates.
pub fn conclude(e: &Evidence) -> (Kind, String) {
    let (kind, mut words) = judge(e);
    if let Some(untried) = &e.untried {
        words += &format!("; not tried, so nothing is said of them: {untried}");
    }
    if kind != Kind::Uncalibrated && e.null_specimens < MIN_NULL_SPECIMENS {
        words += &format!(
            "; caution: the thresholds and the floor rest on {} null specimens, too few to hold the stated \
             false-positive rate; run with more specimens (--noise-seeds) for {} or more",
            e.null_specimens, MIN_NULL_SPECIMENS
        );
    }
    (kind, words)
}

/// The conclusion by the rules in the module's header.
fn judge(e: &Evidence) -> (Kind, String) {
    // An infinite floor would make every misfit "within" it: no verdict.
    if !e.floor.is_finite() {
        return (
            Kind::Uncalibrated,
            format!(
                "uncalibrated: no null case gave a misfit (the floor is {}), so the misfit {:.3} cannot be judged; \
                 run with more specimens (--noise-seeds) so that the model's own specimens calibrate the floor",
                e.floor, e.baseline_misfit
            ),
        );
    }
    let names = e.applied.join(", ");
    let within = e.final_misfit <= e.floor;
    let settle = e.settle.as_ref().map_or(String::new(), |s| format!("; {s}"));
    if !e.applied.is_empty() {
        let (before, after) = e.nrmse;
        if after > before * (1.0 + NRMSE_TOLERANCE) {
            return (
                Kind::NotExplained,
                format!(
                    "not explained: {names} lowers the misfit from {:.3} to {:.3} but makes the main curve fit worse \
                     (NRMSE {before:.3} -> {after:.3}); the effect fits the features, not the curve: something else is missing",
                    e.baseline_misfit, e.final_misfit
                ),
            );
        }
        if let Some(unidentified) = &e.unidentified {
            return (
                Kind::CannotTell,
                format!(
                    "cannot tell: {names} is supported and lowers the misfit from {:.3} to {:.3} (floor {:.3}), but its \
                     strength is not identified: {unidentified}; the data say that it acts, not how strongly{settle}",
                    e.baseline_misfit, e.final_misfit, e.floor
                ),
            );
        }
        return if within {
            (
                Kind::Explained,
                format!(
                    "explained by {names}: the misfit fell from {:.3} to {:.3}, within the floor {:.3} (NRMSE {before:.3} -> {after:.3})",
                    e.baseline_misfit, e.final_misfit, e.floor
                ),
            )
        } else {
            (
                Kind::PartlyExplained,
                format!(
                    "partly explained by {names}: the misfit fell from {:.3} to {:.3}, still above the floor {:.3}; something else is missing",
                    e.baseline_misfit, e.final_misfit, e.floor
                ),
            )
        };
    }
    if let (true, Some(contested)) = (e.baseline_misfit > e.floor, &e.contested) {
        return (
            Kind::CannotTell,
            format!(
                "cannot tell: the misfit {:.3} is above the floor {:.3}, and {contested}{settle}",
                e.baseline_misfit, e.floor
            ),
        );
    }
    if e.baseline_misfit > e.floor {
        return (
            Kind::Unexplained,
            format!(
                "unexplained: the misfit {:.3} is above the floor {:.3} a correct model stays below, but no registered effect \
                 accounts for it beyond chance; the data carry something the registry lacks (see where it fails)",
                e.baseline_misfit, e.floor
            ),
        );
    }
    if let Some(lean) = &e.lean {
        return (
            Kind::CannotTell,
            format!(
                "cannot tell: the misfit {:.3} is within the floor {:.3}, but the data lean to {lean}, \
                 more than most correct models do and less than the rig needs to report it{settle}",
                e.baseline_misfit, e.floor
            ),
        );
    }
    if let Some(weak) = weak_effects(e.limits) {
        return (
            Kind::CannotTell,
            format!(
                "cannot tell: the misfit {:.3} is within the floor {:.3}, but within half of the plausible range this rig \
                 cannot see {weak}{settle}",
                e.baseline_misfit, e.floor
            ),
        );
    }
    let limits: Vec<String> = e.limits.iter().map(|p| format!("{} {:.0} %", p.name, 100.0 * p.worst())).collect();
    (
        Kind::Agrees,
        format!(
            "agrees with the measurements within what this rig can tell (misfit {:.3}, floor {:.3}): \
             no registered effect is present above its detection limit ({} of its range)",
            e.baseline_misfit,
            e.floor,
            limits.join(", ")
        ),
    )
}

/// The effects the rig cannot see within `WEAK_LIMIT` of their range, in
/// words (those it sees nowhere named together), or None.
fn weak_effects(limits: &[EffectPower]) -> Option<String> {
    let weak: Vec<&EffectPower> = limits.iter().filter(|p| p.worst() > WEAK_LIMIT).collect();
    let (partly, blind): (Vec<&EffectPower>, Vec<&EffectPower>) = weak.iter().partition(|p| p.worst().is_finite());
    let mut parts = Vec::new();
    if !blind.is_empty() {
        let names: Vec<&str> = blind.iter().map(|p| p.name.as_str()).collect();
        parts.push(format!("{} (anywhere in the range)", names.join(", ")));
    }
    parts.extend(partly.iter().map(|p| format!("{} (only from {:.0} %)", p.name, 100.0 * p.worst())));
    (!parts.is_empty()).then(|| parts.join(" or "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::power::SideLimit;

    fn limits(worst: Option<Real>) -> Vec<EffectPower> {
        vec![EffectPower {
            name: "rolling_resistance".into(),
            unit: "mu_r".into(),
            sides: vec![SideLimit { direction: 1.0, reach: 1.0, fraction: worst, strength: None }],
        }]
    }

    fn evidence<'a>(applied: &'a [String], limits: &'a [EffectPower]) -> Evidence<'a> {
        Evidence {
            applied,
            baseline_misfit: 1.2,
            final_misfit: 0.9,
            floor: 2.0,
            nrmse: (0.30, 0.20),
            lean: None,
            contested: None,
            unidentified: None,
            limits,
            untried: None,
            null_specimens: 24,
            settle: None,
        }
    }

    /// Without null cases the floor is infinite: the verdict must not say
    /// "agrees" (every misfit would be within it), nor any other kind.
    #[test]
    fn an_infinite_floor_is_uncalibrated() {
        let l = limits(Some(0.2));
        let mut e = evidence(&[], &l);
        e.floor = Real::INFINITY;
        let (kind, words) = conclude(&e);
        assert_eq!(kind, Kind::Uncalibrated, "{words}");
        assert!(words.starts_with("uncalibrated") && words.contains("--noise-seeds"), "{words}");
    }

    #[test]
    fn an_effect_that_worsens_the_curve_is_not_an_explanation() {
        let applied = ["rolling_resistance = 0.3 mu_r".to_string()];
        let l = limits(Some(0.2));
        let mut e = evidence(&applied, &l);
        assert_eq!(conclude(&e).0, Kind::Explained);
        e.nrmse = (0.322, 0.380);
        let (kind, words) = conclude(&e);
        assert_eq!(kind, Kind::NotExplained, "{words}");
        assert!(words.contains("0.322 -> 0.380"), "{words}");
        e.nrmse = (0.3, 0.2);
        e.final_misfit = 2.5;
        assert_eq!(conclude(&e).0, Kind::PartlyExplained);
    }

    #[test]
    fn without_power_the_verdict_is_cannot_tell_never_agrees() {
        let l = limits(Some(0.8));
        let mut e = evidence(&[], &l);
        e.settle = Some("3 lab repeats would detect it from 30 %".into());
        let (kind, words) = conclude(&e);
        assert_eq!(kind, Kind::CannotTell, "{words}");
        assert!(words.contains("3 lab repeats") && words.contains("80 %"), "{words}");
        let undetectable = limits(None);
        let (kind, words) = conclude(&evidence(&[], &undetectable));
        assert_eq!(kind, Kind::CannotTell);
        assert!(words.contains("cannot see rolling_resistance (anywhere in the range)"), "{words}");
        let strong = limits(Some(0.2));
        let (kind, words) = conclude(&evidence(&[], &strong));
        assert_eq!(kind, Kind::Agrees, "{words}");
        assert!(!words.contains("no effect is needed"));
        let mut leaning = evidence(&[], &strong);
        leaning.lean = Some("rolling_resistance at 0.1".into());
        assert_eq!(conclude(&leaning).0, Kind::CannotTell);
        let mut beyond = evidence(&[], &strong);
        beyond.baseline_misfit = 3.0;
        assert_eq!(conclude(&beyond).0, Kind::Unexplained);
    }

    /// An applied effect consistent with its whole range is no explanation
    /// however far the misfit fell: the verdict names its interval and what
    /// would settle it; a curve it makes worse is still "not explained".
    #[test]
    fn an_effect_whose_strength_is_not_identified_is_cannot_tell() {
        let applied = ["contact_stiffness = 0.33 x E".to_string()];
        let l = limits(None);
        let mut e = evidence(&applied, &l);
        e.unidentified =
            Some("contact_stiffness (consistent with 0.33 to 3.0 x E: 100 % of its plausible range)".into());
        e.settle = Some("what would settle it: 3 lab repeats".into());
        let (kind, words) = conclude(&e);
        assert_eq!(kind, Kind::CannotTell, "{words}");
        assert!(
            words.contains("not identified") && words.contains("0.33 to 3.0") && words.contains("3 lab repeats"),
            "{words}"
        );
        e.nrmse = (0.322, 0.380);
        assert_eq!(conclude(&e).0, Kind::NotExplained);
    }

    /// A calibration on a handful of null specimens keeps its kind but says
    /// that its rates are not held, and how many specimens would hold them;
    /// an effect that could not be tried is named with why.
    #[test]
    fn few_null_specimens_are_named_in_the_verdict() {
        let applied = ["rolling_resistance = 0.3 mu_r".to_string()];
        let l = limits(Some(0.2));
        let mut e = evidence(&applied, &l);
        assert!(!conclude(&e).1.contains("caution"));
        e.null_specimens = 4;
        e.untried = Some("breakage (every trial failed; the first: 1e4: numerical blow-up)".into());
        let (kind, words) = conclude(&e);
        assert_eq!(kind, Kind::Explained);
        assert!(words.contains("rest on 4 null specimens") && words.contains("for 10 or more"), "{words}");
        assert!(words.contains("not tried, so nothing is said of them: breakage (every trial failed"), "{words}");
    }

    /// Data beyond the floor with an effect supported but ranked below an
    /// unsupported one: the registry may hold the cause, so the verdict is
    /// "cannot tell" naming it, not "unexplained" (stop 22: cyclic boxes
    /// with wall friction 0.047 ranked wall friction first, unsupported,
    /// and stone friction second, supported, and were called unexplained).
    #[test]
    fn a_supported_effect_below_the_first_is_cannot_tell_not_unexplained() {
        let strong = limits(Some(0.2));
        let mut e = evidence(&[], &strong);
        e.baseline_misfit = 6.4;
        e.contested = Some("interparticle_friction is supported but ranked below boundary_friction".into());
        e.settle = Some("3 lab repeats".into());
        let (kind, words) = conclude(&e);
        assert_eq!(kind, Kind::CannotTell, "{words}");
        assert!(words.contains("interparticle_friction") && words.contains("3 lab repeats"), "{words}");
        e.baseline_misfit = 1.2;
        e.contested = None;
        assert_eq!(conclude(&e).0, Kind::Agrees);
    }
}
