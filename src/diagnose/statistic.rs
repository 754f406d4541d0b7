//! The test a diagnosis makes, for one set of lab features (the real lab's,
//! or a null or simulated case's; see `calibration`).
//!
//! The model's prediction is its mean over specimens. A run on the
//! baseline's specimen is corrected to that mean by the specimen's offset
//! from it (common random numbers), so a correct model's corrected error has
//! covariance (1/n + r) S + L: S the specimens' covariance (a shrinkage
//! estimate from n specimens), r S how far a what-if run drifts from the
//! baseline's own trajectory on the same specimen (its probe), L the lab's
//! own: (S + N) / R for R repeats with measurement noise N (a parametric
//! bootstrap). A run on a specimen of its own (another shape, bonded stones,
//! a preparation the effect changed beyond the probe's gain) is taken as it
//! is, with covariance S + L.
//!
//! Each effect's profile is chi^2(strength) = d' C^-1 d along its grid (the
//! features interpolated between the strengths that ran). Its support is the
//! fall of chi^2 from "off" to the profile's minimum, taken with each feature
//! left out in turn and the smallest of those kept: no single feature can
//! carry a verdict. The misfit reported is chi^2 / F for F features, about 1
//! for a correct model.

use super::features::{Layout, Sampled};
use super::grid::{Axis, ProfilePoint, profile_points};
use super::linalg::{Matrix, Shrinkage, mean_of};
use super::model::ModelRuns;
use super::smoother::{Smoother, Trials};
use crate::math::Real;
use serde::Serialize;

/// How an effect's trials predict the specimens' mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// On the baseline's specimen (or re-referenced to it), corrected by its
    /// offset; `drift` is r.
    Corrected { drift: Real },
    /// Each trial on a specimen of its own: the specimens' mean plus a fit
    /// per side to the trials' departures from it (see `smoother`), so no
    /// one specimen's scatter makes the prediction; `factor` is its
    /// variance as a share of a specimen's, `local` whether a side bends
    /// enough that a local fit took the line's place.
    Smoothed { factor: Real, local: bool },
    /// One trial per whole level, on a specimen of its own, taken as it is.
    AsIs,
}

impl Family {
    /// How far a trial's prediction strays from the effect's true mean,
    /// beyond the specimens' mean's own error, as a share of a specimen's
    /// variance: the drift of a what-if run, or a fitted surface's error.
    /// (Taken-as-is trials stray by a whole specimen; see `calibration`.)
    pub fn prediction_error(self, n: Real) -> Real {
        match self {
            Family::Corrected { drift } => drift,
            Family::Smoothed { factor, .. } => (factor - 1.0 / n).max(0.0),
            Family::AsIs => 0.0,
        }
    }

    /// How many specimens' departures from the effect's mean shift (its
    /// interaction) a comparison with the lab carries: the lab's, and the
    /// trial's where one specimen's run makes the prediction; a smoothed
    /// prediction is a mean shift.
    pub fn shift_departures(self) -> Real {
        match self {
            Family::Smoothed { .. } => 1.0,
            Family::Corrected { .. } | Family::AsIs => 2.0,
        }
    }

    /// The prediction's variance as a share of a specimen's, for `n` specimens.
    fn factor(self, n: Real) -> Real {
        match self {
            Family::Corrected { drift } => 1.0 / n + drift,
            Family::Smoothed { factor, .. } => factor,
            Family::AsIs => 1.0,
        }
    }
}

/// One effect's features along its grid.
#[derive(Debug, Clone)]
pub struct EffectFeatures {
    pub name: String,
    pub axis: Axis,
    /// Where its trials got their specimens.
    pub specimen: super::effect::TrialSpecimen,
    pub family: Family,
    /// Axis coordinates of the strengths that ran, ascending, the origin
    /// (the current model) among them, and their features.
    pub nodes: Vec<(Real, Vec<Real>)>,
    pub points: Vec<ProfilePoint>,
    /// For a smoothed family: at each profile point, the weight of each
    /// node's departure from the specimens' mean in the fitted prediction.
    weights: Vec<Vec<Real>>,
    /// Added to a trial's features to refer it to the baseline's specimen
    /// (trials that continue a shared specimen of their own: the baseline's
    /// features minus that specimen's at "off").
    pub reference_shift: Option<Vec<Real>>,
    /// How the effect's shift varies between specimens, per feature: the
    /// variance of one specimen's shift about the mean shift, measured at
    /// the end strengths (they also ran on other specimens): for trials on
    /// the baseline's specimen, half the mean square of the differences of
    /// their shifts; for smoothed trials, how far the specimens prepared
    /// under the effect scatter beyond those at "off" ([`excess_scatter`]);
    /// empty where not measured. It adds to the covariance of every
    /// prediction of the effect ([`Family::shift_departures`] times), as
    /// large as at the end of its range.
    pub interaction: Vec<Real>,
    /// Why some trials failed.
    pub failures: Vec<String>,
}

impl EffectFeatures {
    /// The prediction of the specimens' mean at profile point `k`, given the
    /// reference's mean and offset.
    fn predict(&self, k: usize, reference: &Reference) -> Vec<Real> {
        match self.family {
            Family::Corrected { .. } => {
                self.at(&self.points[k]).iter().zip(&reference.offset).map(|(f, o)| f - o).collect()
            }
            Family::Smoothed { .. } => {
                let mut out = reference.mean.clone();
                for (w, (_, node)) in self.weights[k].iter().zip(&self.nodes) {
                    if *w != 0.0 {
                        for ((o, v), m) in out.iter_mut().zip(node).zip(&reference.mean) {
                            *o += w * (v - m);
                        }
                    }
                }
                out
            }
            Family::AsIs => self.at(&self.points[k]),
        }
    }

    /// The predicted change of the features from "off" to axis coordinate
    /// `x` (linear between profile points).
    pub fn shift_at(&self, x: Real, reference: &Reference) -> Vec<Real> {
        let origin = self.origin_point();
        let base = self.predict(origin, reference);
        let k = self.points.partition_point(|p| p.x < x).min(self.points.len() - 1);
        let at = if k == 0 || self.points[k].x == x {
            self.predict(k, reference)
        } else {
            let (a, b) = (self.predict(k - 1, reference), self.predict(k, reference));
            let (x0, x1) = (self.points[k - 1].x, self.points[k].x);
            let w = (x - x0) / (x1 - x0);
            a.iter().zip(&b).map(|(p, q)| p + w * (q - p)).collect()
        };
        at.iter().zip(&base).map(|(a, b)| a - b).collect()
    }

    /// The axis coordinate of the farthest strength that ran on `x`'s side
    /// of "off" (where the interaction was measured).
    pub fn side_end(&self, x: Real) -> Real {
        let origin = self.axis.origin();
        self.nodes
            .iter()
            .map(|n| n.0)
            .filter(|n| (n - origin) * (x - origin) > 0.0)
            .max_by(|a, b| (a - origin).abs().total_cmp(&(b - origin).abs()))
            .unwrap_or(x)
    }

    /// The profile point at "off".
    fn origin_point(&self) -> usize {
        self.points.iter().position(|p| p.x == self.axis.origin() && p.weight == 0.0).unwrap_or(0)
    }

    /// The features at a profile point.
    pub fn at(&self, p: &ProfilePoint) -> Vec<Real> {
        let (a, b) = (&self.nodes[p.from].1, &self.nodes[p.to].1);
        a.iter().zip(b).map(|(x, y)| x + p.weight * (y - x)).collect()
    }

    /// The features at axis coordinate `x` (clamped to the nodes).
    pub fn at_x(&self, x: Real) -> Vec<Real> {
        let k = self.nodes.partition_point(|n| n.0 < x);
        if k == 0 {
            return self.nodes[0].1.clone();
        }
        if k == self.nodes.len() {
            return self.nodes[k - 1].1.clone();
        }
        let (x0, x1) = (self.nodes[k - 1].0, self.nodes[k].0);
        let w = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
        self.at(&ProfilePoint { x, from: k - 1, to: k, weight: w })
    }
}

/// The features of every run of a round.
#[derive(Debug, Clone)]
pub struct ModelFeatures {
    /// The current model on the baseline's specimen.
    pub current: Vec<Real>,
    /// The specimens at "off" (the baseline's first), for the scatter and
    /// the mean.
    pub specimens: Vec<Vec<Real>>,
    /// Their curves resampled (null cases are made of them).
    pub samples: Vec<Sampled>,
    pub effects: Vec<EffectFeatures>,
    /// The test probe's drift r.
    pub drift: Option<Real>,
    /// How the specimen covariance is estimated (chosen on all specimens,
    /// kept for every null case's subset).
    pub shrinkage: Shrinkage,
}

impl ModelFeatures {
    /// The features of `runs` on `layout`. `specimens` are the round's
    /// specimens at "off" (in round 1, `runs.current` and `runs.others`).
    pub fn new(layout: &Layout, runs: &ModelRuns, specimens: &[&super::evaluate::Evaluation]) -> anyhow::Result<Self> {
        let sample = |e: &super::evaluate::Evaluation| layout.sample(&e.curves);
        let features = |e: &super::evaluate::Evaluation| sample(e).and_then(|s| layout.features(&s));
        let current = features(&runs.current)
            .ok_or_else(|| anyhow::anyhow!("the current model's run does not cover the measured range"))?;
        let mut spec_features = Vec::new();
        let mut samples = Vec::new();
        for e in specimens {
            if let (Some(s), Some(f)) = (sample(e), features(e)) {
                samples.push(s);
                spec_features.push(f);
            }
        }
        if spec_features.len() < 4 {
            anyhow::bail!(
                "only {} specimens cover the measured range; a diagnosis needs at least 4",
                spec_features.len()
            );
        }
        let refs: Vec<&[Real]> = spec_features.iter().map(|v| v.as_slice()).collect();
        let shrinkage = Shrinkage::chosen_for(&refs);
        let cov = shrinkage.covariance(&refs);
        let precision = cov.inverse_spd();
        let mean = mean_of(&refs);
        let drift_of = |probe: &super::evaluate::Evaluation| -> Option<Real> {
            let p = features(probe)?;
            let d: Vec<Real> = p.iter().zip(&current).map(|(a, b)| a - b).collect();
            Some(precision.quadratic(&d) / d.len() as Real)
        };
        let drift = runs.probe.as_ref().and_then(drift_of);
        let n = spec_features.len() as Real;
        let family_of = |r: Option<Real>| match r {
            Some(r) if 1.0 / n + r < 1.0 => Family::Corrected { drift: r },
            _ => Family::AsIs,
        };
        let effects: Vec<EffectFeatures> = runs
            .effects
            .iter()
            .map(|e| {
                let reference_shift = e
                    .reference
                    .as_ref()
                    .and_then(&features)
                    .map(|off| current.iter().zip(&off).map(|(c, o)| c - o).collect::<Vec<Real>>());
                let levels = e.axis.scale == super::effect::Scale::Levels;
                let mut family = match e.specimen {
                    super::effect::TrialSpecimen::Baseline => family_of(drift),
                    super::effect::TrialSpecimen::Shared(_) if reference_shift.is_some() => family_of(drift),
                    super::effect::TrialSpecimen::Fresh if !levels => family_of(e.probe.as_ref().and_then(drift_of)),
                    _ => Family::AsIs,
                };
                // Fresh trials that the probe shows on specimens of their own
                // (a preparation the effect changes) are smoothed, not taken
                // one by one.
                let smoothed = family == Family::AsIs && !levels;
                let mut nodes = vec![(e.axis.origin(), current.clone())];
                let mut failures = Vec::new();
                for (strength, run) in &e.trials {
                    match run.as_ref().map(&features) {
                        Ok(Some(f)) => {
                            let f = match &reference_shift {
                                Some(shift) => f.iter().zip(shift).map(|(a, b)| a + b).collect(),
                                None => f,
                            };
                            nodes.push((e.axis.to(*strength), f))
                        }
                        Ok(None) => failures.push(format!("{strength}: the run does not cover the measured range")),
                        Err(why) => failures.push(format!("{strength}: {why}")),
                    }
                }
                nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
                // Specimens behind each node: a smoothed effect's end
                // strengths also ran on other seeds, each a specimen prepared
                // under it like the trial's, and their mean is the node.
                let mut counts = vec![1usize; nodes.len()];
                // The specimens prepared under the effect at each end strength.
                let mut under: Vec<(usize, Vec<Vec<Real>>)> = Vec::new();
                if smoothed {
                    for (strength, _, run) in &e.spread {
                        let x = e.axis.to(*strength);
                        if let (Some(k), Some(f)) = (nodes.iter().position(|(nx, _)| *nx == x), features(run)) {
                            match under.iter_mut().find(|(node, _)| *node == k) {
                                Some((_, rows)) => rows.push(f.clone()),
                                None => under.push((k, vec![nodes[k].1.clone(), f.clone()])),
                            }
                            let c = counts[k] as Real;
                            for (v, new) in nodes[k].1.iter_mut().zip(&f) {
                                *v = (*v * c + new) / (c + 1.0);
                            }
                            counts[k] += 1;
                        }
                    }
                }
                let xs: Vec<Real> = nodes.iter().map(|n| n.0).collect();
                let points = profile_points(&xs, levels);
                let mut weights = Vec::new();
                if smoothed {
                    let node_features: Vec<&[Real]> = nodes.iter().map(|n| n.1.as_slice()).collect();
                    let smoother = Smoother::choose(&Trials {
                        xs: &xs,
                        features: &node_features,
                        counts: &counts,
                        origin: e.axis.origin(),
                        mean: &mean,
                        specimens: spec_features.len(),
                        precision: &precision,
                    });
                    let at: Vec<Real> = points.iter().map(|p| p.x).collect();
                    weights = smoother.weights(&xs, &counts, &at);
                    // The prediction's variance, at the point where it is
                    // largest: the mean's 1/n and each node's weight squared
                    // over its specimens; and how far the fit strays from
                    // its trials beyond their scatter.
                    let spread = weights
                        .iter()
                        .map(|w| w.iter().zip(&counts).map(|(v, c)| v * v / *c as Real).sum::<Real>())
                        .fold(0.0, Real::max);
                    let local = smoother.sides().iter().any(|s| s.bandwidth.is_some());
                    family = Family::Smoothed { factor: 1.0 / n + spread + smoother.misfit(), local };
                }
                let interaction = if smoothed {
                    let rows: Vec<&[Vec<Real>]> = under.iter().map(|(_, rows)| rows.as_slice()).collect();
                    excess_scatter(&rows, &cov.diag())
                } else {
                    interaction_of(e, &nodes, &current, specimens, &features)
                };
                EffectFeatures {
                    name: e.name.to_string(),
                    axis: e.axis,
                    specimen: e.specimen.clone(),
                    family,
                    nodes,
                    points,
                    weights,
                    reference_shift,
                    interaction,
                    failures,
                }
            })
            .collect();
        Ok(ModelFeatures { current, specimens: spec_features, samples, effects, drift, shrinkage })
    }
}

/// How a smoothed effect's shift varies between specimens: per feature, how
/// far the specimens prepared under it at a strength (its trial and the
/// extra seeds, at each end and the strength next to it) scatter beyond the
/// specimens at "off" (their variance less `scatter`, at least 0; the
/// largest over those strengths; empty where none ran on more than one
/// specimen). A specimen's response to an
/// effect varies too, and where the effect makes specimens scatter more than
/// at "off" the baseline's scatter understates a lab's: measured on the push
/// test, peak force at rolling resistance 0 scatters with sd ~0.7 kN (four
/// specimens) against ~0.12 kN at 0.3, and labs at 0.047 peaked anywhere
/// from 0.8 to 2.6 kN, so limits simulated with the baseline's scatter were
/// detected in 5 of 8 cases at or beyond them (stop 22's benchmark).
fn excess_scatter(groups: &[&[Vec<Real>]], scatter: &[Real]) -> Vec<Real> {
    let mut out: Vec<Real> = Vec::new();
    for rows in groups.iter().filter(|r| r.len() >= 2) {
        let refs: Vec<&[Real]> = rows.iter().map(|r| r.as_slice()).collect();
        let mean = mean_of(&refs);
        let m = rows.len() as Real;
        if out.is_empty() {
            out = vec![0.0; mean.len()];
        }
        for i in 0..mean.len() {
            let variance = rows.iter().map(|r| (r[i] - mean[i]).powi(2)).sum::<Real>() / (m - 1.0);
            out[i] = out[i].max(variance - scatter[i]);
        }
    }
    out
}

/// How an effect's shift varies between specimens (see
/// [`EffectFeatures::interaction`]).
fn interaction_of(
    e: &super::model::EffectRuns,
    nodes: &[(Real, Vec<Real>)],
    current: &[Real],
    specimens: &[&super::evaluate::Evaluation],
    features: &dyn Fn(&super::evaluate::Evaluation) -> Option<Vec<Real>>,
) -> Vec<Real> {
    let mut sums: Vec<Real> = Vec::new();
    let mut count = 0usize;
    for (strength, k, run) in &e.spread {
        let Some((_, at)) = nodes.iter().find(|(x, _)| *x == e.axis.to(*strength)) else { continue };
        let (Some(f), Some(off)) = (features(run), specimens.get(k + 1).and_then(|s| features(s))) else { continue };
        if sums.is_empty() {
            sums = vec![0.0; f.len()];
        }
        for i in 0..f.len() {
            let difference = (f[i] - off[i]) - (at[i] - current[i]);
            sums[i] += difference * difference;
        }
        count += 1;
    }
    sums.iter().map(|v| v / (2.0 * count.max(1) as Real)).collect()
}

/// The model's side of one case: the specimens that make its mean and
/// scatter (all of them, or all but a null case's own).
#[derive(Debug, Clone)]
pub struct Reference {
    pub n: usize,
    pub mean: Vec<Real>,
    /// The baseline specimen's departure from the mean.
    pub offset: Vec<Real>,
    pub specimen_cov: Matrix,
}

impl Reference {
    /// From the specimens `use_specimen` keeps (the baseline, index 0, must be among them).
    pub fn new(model: &ModelFeatures, use_specimen: impl Fn(usize) -> bool) -> Reference {
        let kept: Vec<&[Real]> =
            model.specimens.iter().enumerate().filter(|(k, _)| use_specimen(*k)).map(|(_, v)| v.as_slice()).collect();
        let mean = mean_of(&kept);
        let offset = model.specimens[0].iter().zip(&mean).map(|(a, b)| a - b).collect();
        let specimen_cov = model.shrinkage.covariance(&kept);
        Reference { n: kept.len(), mean, offset, specimen_cov }
    }
}

/// The lab's side of the variance: its repeats and measurement noise.
#[derive(Debug, Clone)]
pub struct LabVariance {
    pub repeats: usize,
    pub noise_cov: Matrix,
    /// Specimen scatter of the lab relative to the model's (1: the same;
    /// below 1 for a hypothetical larger specimen).
    pub specimen_factor: Real,
    /// Model specimens assumed beyond those that ran (a hypothetical
    /// "more model specimens"); 0 for the real case.
    pub extra_model_specimens: usize,
    /// How an applied effect's size varies between specimens, where its
    /// own specimens measured it (added to every prediction's covariance).
    pub interaction: Option<Matrix>,
}

/// chi^2 of `prediction` against lab features `lab`, the prediction's
/// variance `factor` times the specimens' covariance, plus the lab's own.
pub fn chi2_of(
    reference: &Reference,
    lab: &LabVariance,
    factor: Real,
    prediction: &[Real],
    lab_features: &[Real],
) -> Real {
    chi2_with_variance(reference, lab, factor, prediction, lab_features).0
}

/// [`chi2_of`], and the variance the prediction's own uncertainty gives that
/// chi^2 (to first order: 4 z'Vz, z = C^-1 d, V = `factor` times the
/// specimens' covariance), for comparing two predictions' chi^2 by more
/// than their noise.
pub fn chi2_with_variance(
    reference: &Reference,
    lab: &LabVariance,
    factor: Real,
    prediction: &[Real],
    lab_features: &[Real],
) -> (Real, Real) {
    let s = reference.specimen_cov.scaled(lab.specimen_factor);
    let mut c = s.combine(factor + 1.0 / lab.repeats as Real, &lab.noise_cov, 1.0 / lab.repeats as Real);
    if let Some(extra) = &lab.interaction {
        c = c.combine(1.0, extra, 1.0);
    }
    let d: Vec<Real> = prediction.iter().zip(lab_features).map(|(p, l)| p - l).collect();
    let z = c.inverse_spd().apply(&d);
    let chi2 = d.iter().zip(&z).map(|(a, b)| a * b).sum();
    let variance = 4.0 * factor * s.quadratic(&z);
    (chi2, variance)
}

/// The precision matrices of a case, one per prediction variance, with
/// the log-determinants that make misfits of different families comparable
/// (a family that predicts less sharply explains more of any difference,
/// and pays for it in log det C: ranking by chi^2 + log det C is ranking by
/// likelihood).
#[derive(Debug, Clone)]
pub struct Precisions {
    /// Of the specimens' mean against the lab, with its log det.
    base: (Matrix, Real),
    /// Of each effect's predictions, with the log det of their covariance.
    effects: Vec<(Matrix, Real)>,
}

impl Precisions {
    pub fn new(reference: &Reference, lab: &LabVariance, model: &ModelFeatures) -> Precisions {
        let s = reference.specimen_cov.scaled(lab.specimen_factor);
        let mut lab_cov = s.combine(1.0, &lab.noise_cov, 1.0).scaled(1.0 / lab.repeats as Real);
        if let Some(extra) = &lab.interaction {
            lab_cov = lab_cov.combine(1.0, extra, 1.0);
        }
        let n = (reference.n + lab.extra_model_specimens) as Real;
        let with = |factor: Real, interaction: &[Real], departures: Real| {
            // The lab's shift (and a trial's, where one makes the
            // prediction) departs from the effect's mean shift.
            let mut c = s.combine(factor, &lab_cov, 1.0);
            for (i, v) in interaction.iter().enumerate() {
                c[(i, i)] += departures * v * lab.specimen_factor;
            }
            c.inverse_spd_with_log_det()
        };
        let base = with(1.0 / n, &[], 0.0);
        let mut effects: Vec<(Matrix, Real)> = Vec::new();
        for (k, e) in model.effects.iter().enumerate() {
            // Effects of one family without an interaction share a matrix.
            let twin = model.effects[..k]
                .iter()
                .position(|o| o.family == e.family && o.interaction.is_empty() && e.interaction.is_empty());
            effects.push(match twin {
                Some(j) => effects[j].clone(),
                None => with(e.family.factor(n), &e.interaction, e.family.shift_departures()),
            });
        }
        Precisions { base, effects }
    }

    /// The precision of the specimens' mean against the lab.
    pub fn base(&self) -> &Matrix {
        &self.base.0
    }

    /// The precision of effect `k`'s predictions.
    pub fn of(&self, k: usize) -> &Matrix {
        &self.effects[k].0
    }

    /// log det C of effect `k` less that of the specimens' mean.
    pub fn log_det_excess(&self, k: usize) -> Real {
        self.effects[k].1 - self.base.1
    }
}

/// One effect's profile for one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EffectStat {
    /// chi^2 at "off" in this effect's terms.
    pub chi2_off: Real,
    pub chi2_min: Real,
    /// chi^2_min + log det C less the specimens' mean's: what effects are
    /// ranked by (see [`Precisions`]).
    pub deviance: Real,
    /// Where the minimum lies, on the search axis.
    pub best_x: Real,
    /// The fall of chi^2 to the minimum with the feature that contributes
    /// most left out (the smallest fall over all features left out in turn).
    pub support: Real,
    /// (axis coordinate, chi^2) along the profile.
    pub profile: Vec<(Real, Real)>,
}

impl EffectStat {
    /// chi^2 at axis coordinate `x`, interpolated along the profile.
    pub fn chi2_at(&self, x: Real) -> Real {
        let p = &self.profile;
        let k = p.partition_point(|q| q.0 < x);
        if k == 0 {
            return p[0].1;
        }
        if k == p.len() {
            return p[k - 1].1;
        }
        let (a, b) = (p[k - 1], p[k]);
        if b.0 > a.0 { a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0) } else { a.1 }
    }

    /// The axis coordinates where chi^2 stays within `tolerance` of its
    /// minimum, the crossings interpolated, the ends where it never rises
    /// that far.
    pub fn interval(&self, tolerance: Real) -> (Real, Real) {
        let p = &self.profile;
        let limit = self.chi2_min + tolerance;
        let best = p.iter().position(|q| q.0 == self.best_x).unwrap_or(0);
        let crossing = |inside: (Real, Real), outside: (Real, Real)| {
            inside.0 + (outside.0 - inside.0) * (limit - inside.1) / (outside.1 - inside.1)
        };
        let left = (0..best).rev().find(|&k| p[k].1 > limit).map_or(p[0].0, |k| crossing(p[k + 1], p[k]));
        let right =
            (best + 1..p.len()).find(|&k| p[k].1 > limit).map_or(p[p.len() - 1].0, |k| crossing(p[k - 1], p[k]));
        (left, right)
    }
}

/// What a case gives: the baseline's chi^2 and each effect's profile.
#[derive(Debug, Clone)]
pub struct CaseStat {
    pub baseline_chi2: Real,
    pub effects: Vec<EffectStat>,
}

impl CaseStat {
    /// Index of the effect of lowest deviance (the first ranked).
    pub fn first(&self) -> Option<usize> {
        (0..self.effects.len()).min_by(|&a, &b| self.effects[a].deviance.total_cmp(&self.effects[b].deviance))
    }

    /// How far the second-ranked effect's deviance lies above the first's
    /// (infinite with one effect).
    pub fn margin(&self) -> Real {
        let mut d: Vec<Real> = self.effects.iter().map(|e| e.deviance).collect();
        d.sort_by(Real::total_cmp);
        d.get(1).map_or(Real::INFINITY, |second| second - d[0])
    }

    /// The first-ranked effect where it is supported at `thresholds` and
    /// clear of the second by [`AMBIGUITY`].
    pub fn detected(&self, thresholds: &[Real]) -> Option<usize> {
        self.first().filter(|&k| self.effects[k].support > thresholds[k] && self.margin() >= AMBIGUITY)
    }
}

/// Deviance by which the first-ranked effect must beat the second for the
/// data to tell them apart: 2, a likelihood ratio of e (the difference below
/// which Burnham & Anderson call two models equally supported). Closer, the
/// verdict names both and cannot tell which.
pub const AMBIGUITY: Real = 2.0;

/// The chi^2 of `d` and, for each feature k, chi^2 with k left out
/// (d' P d - (P d)_k^2 / P_kk: the precision of the others is the Schur
/// complement, so no matrix is inverted again).
fn chi2_each_left_out(precision: &Matrix, d: &[Real]) -> (Real, Vec<Real>) {
    let z = precision.apply(d);
    let chi2: Real = d.iter().zip(&z).map(|(a, b)| a * b).sum();
    let left_out = (0..d.len()).map(|k| chi2 - z[k] * z[k] / precision[(k, k)]).collect();
    (chi2, left_out)
}

/// The statistics of lab features `lab` against the model side.
pub fn evaluate(model: &ModelFeatures, reference: &Reference, precisions: &Precisions, lab: &[Real]) -> CaseStat {
    let diff = |prediction: &[Real]| -> Vec<Real> { prediction.iter().zip(lab).map(|(p, l)| p - l).collect() };
    let baseline_prediction: Vec<Real> = model.current.iter().zip(&reference.offset).map(|(c, o)| c - o).collect();
    let baseline_chi2 = precisions.base().quadratic(&diff(&baseline_prediction));
    let effects = model
        .effects
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let precision = precisions.of(k);
            let origin = e.origin_point();
            let (chi2_off, off_left_out) = chi2_each_left_out(precision, &diff(&e.predict(origin, reference)));
            let mut min_left_out = off_left_out.clone();
            let mut profile = Vec::with_capacity(e.points.len());
            for (j, p) in e.points.iter().enumerate() {
                let (chi2, left_out) = chi2_each_left_out(precision, &diff(&e.predict(j, reference)));
                profile.push((p.x, chi2));
                for (m, v) in min_left_out.iter_mut().zip(left_out) {
                    *m = m.min(v);
                }
            }
            let (best_x, chi2_min) =
                profile.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or((e.axis.origin(), chi2_off));
            let support = off_left_out.iter().zip(&min_left_out).map(|(a, b)| a - b).fold(Real::INFINITY, Real::min);
            let deviance = chi2_min + precisions.log_det_excess(k);
            EffectStat { chi2_off, chi2_min, deviance, best_x, support: support.max(0.0), profile }
        })
        .collect();
    CaseStat { baseline_chi2, effects }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Specimens under an effect at two end strengths: values 1, 3 (sample
    /// variance 2) and 0, 4 (variance 8) against a scatter of 3 at "off"
    /// leave an excess of 5, the larger; a group of one specimen says
    /// nothing, and a scatter smaller than at "off" is no excess.
    #[test]
    fn excess_scatter_is_the_variance_beyond_the_specimens_at_off() {
        let a = vec![vec![1.0, 0.0], vec![3.0, 0.1]];
        let b = vec![vec![0.0, 0.0], vec![4.0, 0.1]];
        let single = vec![vec![100.0, 100.0]];
        let v = excess_scatter(&[&a, &b, &single], &[3.0, 1.0]);
        assert!((v[0] - 5.0).abs() < 1e-12 && v[1] == 0.0, "{v:?}");
        assert!(excess_scatter(&[&single], &[1.0, 1.0]).is_empty());
    }
}
