//! Calibration by simulation, from the model's own specimens: null cases
//! (another specimen of the same model, measured with noise of the lab's
//! size) set the support threshold at a stated false-positive rate and the
//! floor a correct model's misfit stays below; simulated effects (a null
//! case shifted by what an effect does to the model's features) give the
//! power, the detection limit of each effect, and the interval's width.
//!
//! A null case leaves its specimens out of the model's mean and scatter and
//! goes through the same statistics as the lab, on the same trial runs, so
//! the calibration holds for exactly these runs, these features and this
//! noise. What it cannot see: how an effect's size varies from specimen to
//! specimen (a simulated effect shifts every specimen alike), which the
//! winner's own specimens measure afterwards (see `mod`).

use super::features::{Layout, Sampled, SampledBlock, mean_sampled};
use super::linalg::Matrix;
use super::noise::MeasurementNoise;
use super::statistic::{CaseStat, EffectFeatures, Family, LabVariance, ModelFeatures, Precisions, Reference, evaluate};
use crate::math::Real;
use rand::SeedableRng;
use rand_distr::Distribution;
use rayon::prelude::*;
use serde::Serialize;

/// Noise draws per null specimen.
pub const NULL_DRAWS: usize = 8;
/// Noise draws per specimen in a power estimate.
const POWER_DRAWS: usize = 2;
/// Power at which an effect counts as detected.
pub const DETECTION_POWER: Real = 0.9;
/// Quantile of a correct model's misfit taken as the floor.
const FLOOR_QUANTILE: Real = 0.99;
/// The chi-square (1 degree of freedom) 95 % quantile: the least interval
/// tolerance, that of a correctly specified one-parameter fit.
const CHI2_1_95: Real = 3.841;
/// Bisection steps on a detection limit (1/64 of a side).
const LIMIT_STEPS: usize = 6;
/// The data lean to an effect when its support is beyond what this share
/// of null cases reach (family-wise): above the null median, the data are
/// more like an effect than like most correct models.
pub const LEAN_P: Real = 0.5;

/// What the null cases give.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The false-positive rate the thresholds are set at (family-wise).
    pub alpha: Real,
    pub null_cases: usize,
    /// Independent null specimens among them (each with several noise draws).
    pub null_specimens: usize,
    /// Support each effect must exceed, in chi^2 units.
    pub thresholds: Vec<Real>,
    /// The misfit a correct model stays below (its 99 % quantile).
    pub floor: Real,
    /// Each effect's null supports, one per null lab (the largest of its
    /// draws), ascending (for p-values).
    #[serde(skip)]
    null_support: Vec<Vec<Real>>,
    /// Share of null cases that would report an effect at these thresholds.
    pub null_false_positive_rate: Real,
}

impl Calibration {
    /// The chance that a correct model's support for effect `k` reaches
    /// `support`: from the tail the threshold was fitted with (so a support
    /// past the threshold has p below alpha / K), but never below the share
    /// of null labs that reached it; without a fit, that share with the
    /// usual +1 (a support beyond every null lab is not given p = 0).
    pub fn p_value(&self, k: usize, support: Real) -> Real {
        let v = &self.null_support[k];
        let above = (v.len() - v.partition_point(|&s| s < support)) as Real;
        let n = v.len() as Real + 1.0;
        match fitted_tail(v) {
            Some(tail) => tail.exceedance(support).max(above / n),
            None => (above + 1.0) / n,
        }
    }

    /// The family-wise p of the strongest effect of `case` (Bonferroni).
    pub fn family_p(&self, case: &CaseStat) -> Real {
        let k = self.thresholds.len() as Real;
        let p = (0..case.effects.len()).map(|e| self.p_value(e, case.effects[e].support)).fold(1.0, Real::min);
        (p * k).min(1.0)
    }
}

/// The null cases: each specimen but the baseline's (whose runs the trials
/// continue) in turn as the lab, R of them averaged for R repeats, with
/// `draws` noise draws each, against the others; one list per null lab.
pub fn null_cases(
    model: &ModelFeatures,
    layout: &Layout,
    noise: &MeasurementNoise,
    lab: &LabVariance,
    draws: usize,
) -> Vec<Vec<CaseStat>> {
    let groups = groups(model.samples.len(), lab.repeats);
    groups
        .par_iter()
        .enumerate()
        .map(|(g, group)| {
            let reference = Reference::new(model, |k| !group.contains(&k));
            let precisions = Precisions::new(&reference, lab, model);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1000 + g as u64);
            (0..draws)
                .filter_map(|_| {
                    let f = pseudo_lab(model, layout, noise, group, 1.0, &mut rng)?;
                    Some(evaluate(model, &reference, &precisions, &f))
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Groups of `repeats` specimens (indices 1..n) that serve as one null lab.
fn groups(n: usize, repeats: usize) -> Vec<Vec<usize>> {
    let others = n.saturating_sub(1);
    // At least four specimens must remain for the scatter.
    if others < repeats || n - repeats < 4 {
        return Vec::new();
    }
    (0..others).map(|g| (0..repeats).map(|r| 1 + (g + r) % others).collect()).collect()
}

/// The mean features of the specimens of `group`, each measured with noise
/// (and its departure from the specimens' mean scaled by sqrt(`factor`), for
/// a specimen that scatters less).
fn pseudo_lab(
    model: &ModelFeatures,
    layout: &Layout,
    noise: &MeasurementNoise,
    group: &[usize],
    factor: Real,
    rng: &mut impl rand::Rng,
) -> Option<Vec<Real>> {
    let mean = (factor != 1.0).then(|| mean_sampled(&model.samples));
    // A later round's model has an effect on: its null lab has it too.
    let shift: Vec<Real> = model.current.iter().zip(&model.specimens[0]).map(|(c, b)| c - b).collect();
    let mut sum: Option<Vec<Real>> = None;
    for &k in group {
        let sample = match &mean {
            Some(m) => shrink(&model.samples[k], m, factor.sqrt()),
            None => model.samples[k].clone(),
        };
        let f = layout.features(&noise.perturb(&sample, rng))?;
        sum = Some(match sum {
            None => f,
            Some(s) => s.iter().zip(&f).map(|(a, b)| a + b).collect(),
        });
    }
    sum.map(|s| s.iter().zip(&shift).map(|(v, d)| v / group.len() as Real + d).collect())
}

/// `mean + scale (sample - mean)`, channel by channel.
fn shrink(sample: &Sampled, mean: &Sampled, scale: Real) -> Sampled {
    let mix = |a: &[Real], m: &[Real]| a.iter().zip(m).map(|(a, m)| m + scale * (a - m)).collect::<Vec<_>>();
    Sampled {
        blocks: sample
            .blocks
            .iter()
            .zip(&mean.blocks)
            .map(|(s, m)| SampledBlock {
                y: mix(&s.y, &m.y),
                v: s.v.as_ref().zip(m.v.as_ref()).map(|(v, mv)| mix(v, mv)),
            })
            .collect(),
    }
}

/// Thresholds and floor from `nulls` (per null lab, its noise draws) at
/// family-wise rate `alpha` over the effects.
///
/// The unit is the null lab, not the draw: a null case's support is set by
/// its specimen far more than by its noise (on the quick box, the largest
/// supports of every effect came from two or three of the 24 specimens, each
/// in most of its eight draws), so 192 cases hold 24 independent values, and
/// a threshold at their empirical 99 % quantile was reached by about one
/// new specimen in twelve (2 of 9 held-out null labs had wall friction
/// supported). Each null lab counts once, by the largest support of its
/// draws (its upper noise, conservatively), and the threshold is the
/// larger of the empirical and the fitted (scaled chi-square) quantile of
/// those values at 1 - alpha / K, the fit reaching past the largest of a few
/// dozen where the empirical quantile cannot. The floor likewise.
pub fn calibrate(
    nulls: &[Vec<CaseStat>],
    effects: usize,
    features: usize,
    alpha: Real,
    null_specimens: usize,
) -> Calibration {
    let level = 1.0 - alpha / effects.max(1) as Real;
    let largest = |value: &dyn Fn(&CaseStat) -> Real| -> Vec<Real> {
        let mut v: Vec<Real> = nulls
            .iter()
            .filter(|draws| !draws.is_empty())
            .map(|draws| draws.iter().map(value).fold(Real::NEG_INFINITY, Real::max))
            .collect();
        v.sort_by(Real::total_cmp);
        v
    };
    let null_support: Vec<Vec<Real>> = (0..effects).map(|e| largest(&|c: &CaseStat| c.effects[e].support)).collect();
    let thresholds: Vec<Real> = null_support.iter().map(|v| tail_quantile(v, level)).collect();
    let misfits = largest(&|c: &CaseStat| c.baseline_chi2 / features as Real);
    let floor = tail_quantile(&misfits, FLOOR_QUANTILE);
    let cases: Vec<&CaseStat> = nulls.iter().flatten().collect();
    let flagged = cases.iter().filter(|c| c.effects.iter().zip(&thresholds).any(|(s, t)| s.support > *t)).count();
    Calibration {
        alpha,
        null_cases: cases.len(),
        null_specimens,
        thresholds,
        floor,
        null_support,
        null_false_positive_rate: flagged as Real / cases.len().max(1) as Real,
    }
}

/// A scaled chi-square fitted by moments to the positive values of a null
/// distribution, with the share of values at zero kept aside.
struct FittedTail {
    /// Share of the values above zero.
    share: Real,
    scale: Real,
    dof: Real,
}

impl FittedTail {
    /// P(value >= x).
    fn exceedance(&self, x: Real) -> Real {
        if x <= 0.0 {
            return 1.0;
        }
        self.share * (1.0 - lower_gamma_regularised(0.5 * self.dof, 0.5 * x / self.scale))
    }

    /// The `level` quantile, where the positive share reaches it.
    fn quantile(&self, level: Real) -> Option<Real> {
        let conditional = 1.0 - (1.0 - level) / self.share.max(1e-12);
        (conditional > 0.0).then(|| self.scale * chi2_quantile(self.dof, conditional))
    }
}

/// The tail of ascending non-negative `values`; None where fewer than three
/// are positive or they do not vary.
fn fitted_tail(values: &[Real]) -> Option<FittedTail> {
    let positive: Vec<Real> = values.iter().copied().filter(|v| *v > 0.0).collect();
    if positive.len() < 3 {
        return None;
    }
    let m = positive.iter().sum::<Real>() / positive.len() as Real;
    let v = positive.iter().map(|x| (x - m).powi(2)).sum::<Real>() / (positive.len() - 1) as Real;
    (v > 0.0).then(|| FittedTail {
        share: positive.len() as Real / values.len() as Real,
        scale: v / (2.0 * m),
        dof: 2.0 * m * m / v,
    })
}

/// The `level` quantile of ascending non-negative `values`: the larger of
/// the empirical one and that of a scaled chi-square fitted by moments to
/// the positive values (the share at zero kept), which reaches past the
/// largest of a few dozen values where the empirical one cannot.
pub fn tail_quantile(values: &[Real], level: Real) -> Real {
    if values.is_empty() {
        return Real::INFINITY;
    }
    let empirical = values[((level * values.len() as Real).ceil() as usize).clamp(1, values.len()) - 1];
    let fitted = fitted_tail(values).and_then(|tail| tail.quantile(level));
    empirical.max(fitted.unwrap_or(empirical))
}

/// The chi-square quantile with `dof` degrees of freedom (any positive real
/// number) at probability `p`: the regularised incomplete gamma function
/// inverted by bisection on [0, a generous upper bound].
pub fn chi2_quantile(dof: Real, p: Real) -> Real {
    let cdf = |x: Real| lower_gamma_regularised(0.5 * dof, 0.5 * x);
    let (mut lo, mut hi) = (0.0, dof + 20.0 * (2.0 * dof).sqrt() + 50.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// P(a, x), the regularised lower incomplete gamma function: its series
/// below x = a + 1, else one minus Lentz's continued fraction for Q
/// (Numerical Recipes 6.2).
fn lower_gamma_regularised(a: Real, x: Real) -> Real {
    if x <= 0.0 {
        return 0.0;
    }
    let log_prefactor = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        for _ in 0..500 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        (sum.ln() + log_prefactor).exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..500 {
            let an = -(i as Real) * (i as Real - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let step = d * c;
            h *= step;
            if (step - 1.0).abs() < 1e-15 {
                break;
            }
        }
        1.0 - (log_prefactor + h.ln()).exp()
    }
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, nine terms: relative error ~1e-15).
fn ln_gamma(x: Real) -> Real {
    const G: [Real; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let sum: Real = G[0] + (1..9).map(|k| G[k] / (x + k as Real)).sum::<Real>();
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// The standard normal quantile (Acklam's rational approximation, relative
/// error below 1.2e-9).
pub fn normal_quantile(p: Real) -> Real {
    const A: [Real; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [Real; 5] =
        [-5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1];
    const C: [Real; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [Real; 4] = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let tail = |q: Real| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// How a simulated effect fared.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Power {
    /// Ranked first and supported.
    pub detected: Real,
    /// Ranked first.
    pub first: Real,
    pub cases: usize,
}

/// The simulated cases of effect `effect` at signed fraction `fraction` of
/// its range: each null lab shifted by what the effect does at that
/// strength (on the baseline's specimen; for an effect taken as it is,
/// against another specimen, so the shift carries a specimen's scatter as a
/// real one would). With `shift` at [`Shift::LowerBound`], by the least the
/// trials say it does (see [`lower_bound`]). Returns the case statistics and
/// the true axis point.
fn simulated(
    model: &ModelFeatures,
    layout: &Layout,
    noise: &MeasurementNoise,
    lab: &LabVariance,
    effect: usize,
    fraction: Real,
    size: Shift,
) -> (Vec<CaseStat>, Real) {
    let e = &model.effects[effect];
    let x = e.axis.to(e.axis.at_fraction(fraction));
    let groups = groups(model.samples.len(), lab.repeats);
    let others = model.samples.len() - 1;
    let cases = groups
        .par_iter()
        .enumerate()
        .flat_map_iter(|(g, group)| {
            let reference = Reference::new(model, |k| !group.contains(&k));
            let precisions = Precisions::new(&reference, lab, model);
            let shift: Vec<Real> = match e.family {
                Family::AsIs => {
                    let other = &model.specimens[1 + (g + lab.repeats) % others];
                    e.at_x(x).iter().zip(other).map(|(a, b)| a - b).collect()
                }
                _ => e.shift_at(x, &reference),
            };
            let end = e.side_end(x);
            let reach = if end != e.axis.origin() { (x - e.axis.origin()) / (end - e.axis.origin()) } else { 0.0 };
            let shift = match (size, e.family) {
                (Shift::LowerBound, Family::Corrected { .. } | Family::Smoothed { .. }) => {
                    let scatter = reference.specimen_cov.diag();
                    let error = prediction_error_share(e, reference.n, &scatter, reach);
                    lower_bound(&shift, &reference.specimen_cov.scaled(lab.specimen_factor), error)
                }
                _ => shift,
            };
            // The true effect differs from what the trials predict as a
            // real one would: by the family's prediction error.
            let stray =
                reference.specimen_cov.scaled(lab.specimen_factor * e.family.prediction_error(reference.n as Real));
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5000 + g as u64);
            (0..POWER_DRAWS)
                .filter_map(|_| {
                    let f = pseudo_lab(model, layout, noise, group, lab.specimen_factor, &mut rng)?;
                    let eta = stray.sample(&mut rng);
                    let f: Vec<Real> = f
                        .iter()
                        .zip(&shift)
                        .zip(&eta)
                        .enumerate()
                        .map(|(i, ((a, b), c))| {
                            // ... and by how its shift varies between specimens,
                            // growing with the strength to its measured size at
                            // the end of the range.
                            let v = e
                                .interaction
                                .get(i)
                                .map_or(0.0, |v| e.family.shift_departures() * v * lab.specimen_factor)
                                * reach
                                * reach;
                            let xi: Real = rand_distr::StandardNormal.sample(&mut rng);
                            a + b + c + v.sqrt() * xi
                        })
                        .collect();
                    Some(evaluate(model, &reference, &precisions, &f))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    (cases, x)
}

/// Which shift a simulated case gets.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shift {
    /// The trials' prediction (interval tolerances: the truth must be where
    /// the case was put).
    AsPredicted,
    /// The least the trials' prediction allows (detection limits).
    LowerBound,
}

/// The predicted shift `shift`, shortened by one standard error of its
/// size: the trials predict what the effect does only to within their own
/// error, and a limit computed at the predicted size claims power that a
/// smaller true effect does not give. Measured (stop 20's benchmark): at
/// limits computed at the predicted size the hidden effects were detected
/// in 2 of 4 push tests and 4 of 8 cyclic boxes where 90 % was claimed; on
/// the cyclic box, wall friction's trials (each a specimen of its own,
/// prediction error 1.3 specimens' variance) predicted a shift its labs did
/// not show. The size is the shift's Mahalanobis length over the specimens'
/// scatter `cov`; `error`, the prediction's error variance as a share of a
/// specimen's ([`prediction_error_share`]).
fn lower_bound(shift: &[Real], cov: &Matrix, error: Real) -> Vec<Real> {
    let size = cov.inverse_spd().quadratic(shift).sqrt();
    let keep = if size > 0.0 { (1.0 - error.sqrt() / size).max(0.0) } else { 0.0 };
    shift.iter().map(|v| v * keep).collect()
}

/// How far effect `e`'s predicted shift at `reach` (of its side's end) may
/// stray from the true mean shift, as a share of a specimen's variance: the
/// family's error (a what-if run's drift, a smoothed fit's scatter and
/// misfit) plus how the shift varies between specimens (its interaction,
/// measured at the end and grown as the reach squared).
fn prediction_error_share(e: &EffectFeatures, specimens: usize, scatter: &[Real], reach: Real) -> Real {
    let interaction = if e.interaction.is_empty() {
        0.0
    } else {
        e.interaction.iter().zip(scatter).map(|(v, s)| v / s.max(Real::MIN_POSITIVE)).sum::<Real>()
            / e.interaction.len() as Real
    };
    e.family.prediction_error(specimens as Real) + interaction * reach * reach
}

/// The power of effect `effect` at signed fraction `fraction` of its range.
pub fn power(
    model: &ModelFeatures,
    layout: &Layout,
    noise: &MeasurementNoise,
    lab: &LabVariance,
    calibration: &Calibration,
    effect: usize,
    fraction: Real,
) -> Power {
    let (cases, _) = simulated(model, layout, noise, lab, effect, fraction, Shift::LowerBound);
    let n = cases.len().max(1) as Real;
    let first = cases.iter().filter(|c| c.first() == Some(effect)).count();
    let detected = cases.iter().filter(|c| c.detected(&calibration.thresholds) == Some(effect)).count();
    Power { detected: detected as Real / n, first: first as Real / n, cases: cases.len() }
}

/// The smallest strength on one side of "off" (as a fraction of the range,
/// signed as `side`) at which effect `effect` is detected in
/// [`DETECTION_POWER`] of simulated cases; None where not even the side's
/// end is. Levels are tried as they are.
pub fn detection_limit(
    model: &ModelFeatures,
    layout: &Layout,
    noise: &MeasurementNoise,
    lab: &LabVariance,
    calibration: &Calibration,
    effect: usize,
    side: Real,
) -> Option<Real> {
    let e = &model.effects[effect];
    let detected = |f: Real| power(model, layout, noise, lab, calibration, effect, f).detected >= DETECTION_POWER;
    if e.axis.scale == super::effect::Scale::Levels {
        let mut levels: Vec<Real> =
            e.axis.grid().iter().map(|&l| e.axis.fraction(l)).filter(|f| f.signum() == side.signum()).collect();
        levels.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        return levels.into_iter().find(|&f| detected(f));
    }
    if !detected(side) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, side);
    for _ in 0..LIMIT_STEPS {
        let mid = 0.5 * (lo + hi);
        if detected(mid) { hi = mid } else { lo = mid }
    }
    Some(hi)
}

/// The interval tolerance of effect `effect`: the 95 % quantile, over
/// simulated cases where it is detected, of how far chi^2 at the true
/// strength lies above the profile's minimum (at least chi-square's 3.84).
pub fn interval_tolerance(
    model: &ModelFeatures,
    layout: &Layout,
    noise: &MeasurementNoise,
    lab: &LabVariance,
    calibration: &Calibration,
    effect: usize,
) -> Real {
    let sides = model.effects[effect].axis.sides();
    let mut excess: Vec<Real> = Vec::new();
    for side in sides {
        for f in [0.5 * side, side] {
            let (cases, x) = simulated(model, layout, noise, lab, effect, f, Shift::AsPredicted);
            for c in cases.iter().filter(|c| c.effects[effect].support > calibration.thresholds[effect]) {
                let s = &c.effects[effect];
                excess.push(s.chi2_at(x) - s.chi2_min);
            }
        }
    }
    excess.sort_by(Real::total_cmp);
    let q = if excess.is_empty() {
        0.0
    } else {
        excess[((0.95 * excess.len() as Real).ceil() as usize).clamp(1, excess.len()) - 1]
    };
    q.max(CHI2_1_95)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_their_tables() {
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-5);
        assert!((normal_quantile(0.01) + 2.326348).abs() < 1e-5);
        // Against the tables: chi^2_1(0.95) = 3.8415, chi^2_10(0.99) = 23.209,
        // chi^2_0.5(0.9) = 1.642 (half a degree of freedom).
        assert!((chi2_quantile(1.0, 0.95) - 3.8415).abs() < 1e-3);
        assert!((chi2_quantile(10.0, 0.99) - 23.209).abs() < 1e-2);
        assert!((chi2_quantile(2.0, 0.5) - 2.0 * 2f64.ln()).abs() < 1e-9, "chi^2_2 is exponential");
    }

    fn case(support: Real) -> CaseStat {
        let effect = super::super::statistic::EffectStat {
            chi2_off: 10.0,
            chi2_min: 10.0 - support,
            deviance: 0.0,
            best_x: 0.0,
            support,
            profile: Vec::new(),
        };
        CaseStat { baseline_chi2: 10.0, effects: vec![effect] }
    }

    /// 24 null labs of 8 draws, each lab's support in one draw only (0.1 to
    /// 2.4): counted by draw, 24 positive values of 192 put the 99 %
    /// threshold in their upper 92 %; counted by lab, it lies at the 99 %
    /// quantile of all 24, beyond the largest, and a support past it has
    /// p below 1 %.
    #[test]
    fn a_null_lab_counts_once_however_many_draws_it_has() {
        let nulls: Vec<Vec<CaseStat>> =
            (1..=24).map(|j| (0..8).map(|d| case(if d == 0 { j as Real / 10.0 } else { 0.0 })).collect()).collect();
        let c = calibrate(&nulls, 1, 10, 0.01, 24);
        let mut labs: Vec<Real> = (1..=24).map(|j| j as Real / 10.0).collect();
        labs.sort_by(Real::total_cmp);
        let mut draws: Vec<Real> = nulls.iter().flatten().map(|c| c.effects[0].support).collect();
        draws.sort_by(Real::total_cmp);
        assert_eq!(c.thresholds[0], tail_quantile(&labs, 0.99));
        assert!(c.thresholds[0] > 2.4 && c.thresholds[0] > tail_quantile(&draws, 0.99), "{:?}", c.thresholds);
        assert!(c.p_value(0, 1.001 * c.thresholds[0]) < 0.01);
        assert_eq!(c.null_cases, 192);
    }

    /// A shift 4 standard deviations long (two features of unit scatter,
    /// uncorrelated) with a prediction error of one specimen's variance
    /// keeps 3/4 of its length; one shorter than its error vanishes.
    #[test]
    fn a_lower_bound_shortens_a_shift_by_its_error() {
        let cov = Matrix::diagonal(&[1.0, 1.0]);
        let shift = [4.0 * 0.6, 4.0 * 0.8];
        let kept = lower_bound(&shift, &cov, 1.0);
        assert!((kept[0] - 3.0 * 0.6).abs() < 1e-12 && (kept[1] - 3.0 * 0.8).abs() < 1e-12, "{kept:?}");
        assert_eq!(lower_bound(&[0.5, 0.0], &cov, 1.0), vec![0.0, 0.0]);
    }

    #[test]
    fn a_tail_quantile_reaches_beyond_few_values() {
        let values: Vec<Real> = (1..=20).map(|k| k as Real / 10.0).collect();
        let q = tail_quantile(&values, 0.99);
        assert!(q >= 2.0, "at least the largest of 20 values: {q}");
        let zeros = vec![0.0; 50];
        assert_eq!(tail_quantile(&zeros, 0.99), 0.0);
    }
}
