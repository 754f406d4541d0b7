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
use super::linalg::{Matrix, mean_of, shrinkage_covariance};
use super::model::ModelRuns;
use crate::math::Real;
use serde::Serialize;

/// How an effect's trials predict the specimens' mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// On the baseline's specimen, corrected by its offset; `drift` is r.
    Corrected { drift: Real },
    /// On a specimen of its own, taken as it is.
    AsIs,
}

/// One effect's features along its grid.
#[derive(Debug, Clone)]
pub struct EffectFeatures {
    pub name: String,
    pub axis: Axis,
    pub family: Family,
    /// Axis coordinates of the strengths that ran, ascending, the origin
    /// (the current model) among them, and their features.
    pub nodes: Vec<(Real, Vec<Real>)>,
    pub points: Vec<ProfilePoint>,
    /// Why some trials failed.
    pub failures: Vec<String>,
}

impl EffectFeatures {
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
        let (cov, _) = shrinkage_covariance(&refs);
        let precision = cov.inverse_spd();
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
        let effects = runs
            .effects
            .iter()
            .map(|e| {
                let family = match e.specimen {
                    super::effect::TrialSpecimen::Baseline => family_of(drift),
                    super::effect::TrialSpecimen::Fresh => family_of(e.probe.as_ref().and_then(drift_of)),
                    super::effect::TrialSpecimen::Shared(_) => Family::AsIs,
                };
                let mut nodes = vec![(e.axis.origin(), current.clone())];
                let mut failures = Vec::new();
                for (strength, run) in &e.trials {
                    match run.as_ref().map(|r| features(r)) {
                        Ok(Some(f)) => nodes.push((e.axis.to(*strength), f)),
                        Ok(None) => failures.push(format!("{strength}: the run does not cover the measured range")),
                        Err(why) => failures.push(format!("{strength}: {why}")),
                    }
                }
                nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
                let xs: Vec<Real> = nodes.iter().map(|n| n.0).collect();
                let points = profile_points(&xs, e.axis.scale == super::effect::Scale::Levels);
                EffectFeatures { name: e.name.to_string(), axis: e.axis, family, nodes, points, failures }
            })
            .collect();
        Ok(ModelFeatures { current, specimens: spec_features, samples, effects, drift })
    }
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
    pub shrinkage: Real,
}

impl Reference {
    /// From the specimens `use_specimen` keeps (the baseline, index 0, must be among them).
    pub fn new(model: &ModelFeatures, use_specimen: impl Fn(usize) -> bool) -> Reference {
        let kept: Vec<&[Real]> =
            model.specimens.iter().enumerate().filter(|(k, _)| use_specimen(*k)).map(|(_, v)| v.as_slice()).collect();
        let mean = mean_of(&kept);
        let offset = model.specimens[0].iter().zip(&mean).map(|(a, b)| a - b).collect();
        let (specimen_cov, shrinkage) = shrinkage_covariance(&kept);
        Reference { n: kept.len(), mean, offset, specimen_cov, shrinkage }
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

/// The precision matrices of a case.
#[derive(Debug, Clone)]
pub struct Precisions {
    /// Of the specimens' mean against the lab.
    pub base: Matrix,
    corrected: Vec<(Real, Matrix)>,
    as_is: Matrix,
}

impl Precisions {
    pub fn new(reference: &Reference, lab: &LabVariance, model: &ModelFeatures) -> Precisions {
        let s = reference.specimen_cov.scaled(lab.specimen_factor);
        let mut lab_cov = s.combine(1.0, &lab.noise_cov, 1.0).scaled(1.0 / lab.repeats as Real);
        if let Some(extra) = &lab.interaction {
            lab_cov = lab_cov.combine(1.0, extra, 1.0);
        }
        let n = (reference.n + lab.extra_model_specimens) as Real;
        let with = |factor: Real| s.combine(factor, &lab_cov, 1.0).inverse_spd();
        let mut corrected: Vec<(Real, Matrix)> = Vec::new();
        for e in &model.effects {
            if let Family::Corrected { drift } = e.family
                && !corrected.iter().any(|(r, _)| *r == drift)
            {
                corrected.push((drift, with(1.0 / n + drift)));
            }
        }
        Precisions { base: with(1.0 / n), corrected, as_is: with(1.0) }
    }

    pub fn of(&self, family: Family) -> &Matrix {
        match family {
            Family::AsIs => &self.as_is,
            Family::Corrected { drift } => {
                &self.corrected.iter().find(|(r, _)| *r == drift).expect("a precision per drift").1
            }
        }
    }
}

/// One effect's profile for one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EffectStat {
    /// chi^2 at "off" in this effect's terms.
    pub chi2_off: Real,
    pub chi2_min: Real,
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
    /// Index of the effect whose minimum misfit is lowest (the first ranked).
    pub fn first(&self) -> Option<usize> {
        (0..self.effects.len()).min_by(|&a, &b| self.effects[a].chi2_min.total_cmp(&self.effects[b].chi2_min))
    }
}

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
    let baseline_chi2 = precisions.base.quadratic(&diff(&baseline_prediction));
    let effects = model
        .effects
        .iter()
        .map(|e| {
            let precision = precisions.of(e.family);
            let predict = |features: Vec<Real>| -> Vec<Real> {
                match e.family {
                    Family::Corrected { .. } => features.iter().zip(&reference.offset).map(|(f, o)| f - o).collect(),
                    Family::AsIs => features,
                }
            };
            let (chi2_off, off_left_out) = chi2_each_left_out(precision, &diff(&predict(model.current.clone())));
            let mut min_left_out = off_left_out.clone();
            let mut profile = Vec::with_capacity(e.points.len());
            for p in &e.points {
                let (chi2, left_out) = chi2_each_left_out(precision, &diff(&predict(e.at(p))));
                profile.push((p.x, chi2));
                for (m, v) in min_left_out.iter_mut().zip(left_out) {
                    *m = m.min(v);
                }
            }
            let (best_x, chi2_min) =
                profile.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or((e.axis.origin(), chi2_off));
            let support = off_left_out.iter().zip(&min_left_out).map(|(a, b)| a - b).fold(Real::INFINITY, Real::min);
            EffectStat { chi2_off, chi2_min, best_x, support: support.max(0.0), profile }
        })
        .collect();
    CaseStat { baseline_chi2, effects }
}
