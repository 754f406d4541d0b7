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
use crate::math::Real;
use serde::Serialize;

/// How an effect's trials predict the specimens' mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// On the baseline's specimen (or re-referenced to it), corrected by its
    /// offset; `drift` is r.
    Corrected { drift: Real },
    /// Each trial on a specimen of its own: the specimens' mean plus a
    /// quadratic in the strength fitted to the trials' departures from it,
    /// so no one specimen's scatter makes the prediction; `factor` is its
    /// variance as a share of a specimen's.
    Smoothed { factor: Real },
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
            Family::Smoothed { factor } => (factor - 1.0 / n).max(0.0),
            Family::AsIs => 0.0,
        }
    }

    /// The prediction's variance as a share of a specimen's, for `n` specimens.
    fn factor(self, n: Real) -> Real {
        match self {
            Family::Corrected { drift } => 1.0 / n + drift,
            Family::Smoothed { factor } => factor,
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
    /// How much the effect's size varies between specimens: the mean
    /// squared departure, from 1, of another specimen's shift measured in
    /// units of the baseline's (its end strengths run on other specimens);
    /// 0 where not measured. The prediction of a lab's shift d from the
    /// baseline's then errs by a random multiple of d itself: covariance
    /// `spread` d d'.
    pub spread: Real,
    /// Why some trials failed.
    pub failures: Vec<String>,
}

/// The least spread assumed where it was measured: three other specimens
/// can agree by chance.
const SPREAD_FLOOR: Real = 0.01;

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
                let reference_shift = e.reference.as_ref().and_then(|r| features(r)).map(|off| {
                    current.iter().zip(&off).map(|(c, o)| c - o).collect::<Vec<Real>>()
                });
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
                    match run.as_ref().map(|r| features(r)) {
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
                if smoothed {
                    for (strength, _, run) in &e.spread {
                        let x = e.axis.to(*strength);
                        if let (Some(k), Some(f)) = (nodes.iter().position(|(nx, _)| *nx == x), features(run)) {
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
                let weights =
                    if smoothed { smoothing_weights(&xs, &counts, e.axis.origin(), &points) } else { Vec::new() };
                if smoothed {
                    // The prediction's variance, at the point where it is
                    // largest: the mean's 1/n and each node's weight squared
                    // over its specimens.
                    let spread = weights
                        .iter()
                        .map(|w| w.iter().zip(&counts).map(|(v, c)| v * v / *c as Real).sum::<Real>())
                        .fold(0.0, Real::max);
                    family = Family::Smoothed { factor: 1.0 / n + spread };
                }
                // A smoothed effect's specimens already carry how its size
                // varies from one to the next.
                let spread =
                    if smoothed { 0.0 } else { spread_of(e, &nodes, &current, specimens, &features, &precision) };
                EffectFeatures {
                    name: e.name.to_string(),
                    axis: e.axis,
                    specimen: e.specimen.clone(),
                    family,
                    nodes,
                    points,
                    weights,
                    reference_shift,
                    spread,
                    failures,
                }
            })
            .collect();
        if std::env::var("BALLAST_DEBUG_SHIFTS").is_ok() {
            let sd: Vec<Real> = (0..current.len()).map(|i| cov[(i, i)].sqrt()).collect();
            eprintln!("names: {:?}", layout.names());
            let m = mean_of(&refs);
            eprintln!("cv: {:?}", m.iter().zip(&sd).map(|(a, b)| format!("{:.3}/{:.3}", a, b)).collect::<Vec<_>>());
            for e in effects.iter().map(|e: &EffectFeatures| e) {
                for (x, f) in &e.nodes {
                    let z: Vec<String> = f.iter().zip(&current).zip(&sd).map(|((a, b), s)| format!("{:+.1}", (a - b) / s)).collect();
                    eprintln!("{:<24} {:>10.4}: {}", e.name, e.axis.from(*x), z.join(" "));
                }
            }
        }
        Ok(ModelFeatures { current, specimens: spec_features, samples, effects, drift, shrinkage })
    }
}

/// How much an effect's size varies between specimens (see
/// [`EffectFeatures::spread`]): each other specimen's shift at an end
/// strength projected on the baseline's (in the specimens' metric).
fn spread_of(
    e: &super::model::EffectRuns,
    nodes: &[(Real, Vec<Real>)],
    current: &[Real],
    specimens: &[&super::evaluate::Evaluation],
    features: &dyn Fn(&super::evaluate::Evaluation) -> Option<Vec<Real>>,
    precision: &Matrix,
) -> Real {
    let mut squares = Vec::new();
    for (strength, k, run) in &e.spread {
        let Some((_, at)) = nodes.iter().find(|(x, _)| *x == e.axis.to(*strength)) else { continue };
        let (Some(f), Some(off)) = (features(run), specimens.get(k + 1).and_then(|s| features(s))) else { continue };
        let base: Vec<Real> = at.iter().zip(current).map(|(a, b)| a - b).collect();
        let other: Vec<Real> = f.iter().zip(&off).map(|(a, b)| a - b).collect();
        let pb = precision.apply(&base);
        let size: Real = base.iter().zip(&pb).map(|(a, b)| a * b).sum();
        if size > 0.0 {
            let c = other.iter().zip(&pb).map(|(a, b)| a * b).sum::<Real>() / size;
            squares.push((c - 1.0).powi(2));
        }
    }
    if squares.is_empty() { 0.0 } else { (squares.iter().sum::<Real>() / squares.len() as Real).max(SPREAD_FLOOR) }
}

/// For each profile point, the weights of the nodes in a least-squares
/// line through the origin, y = a u (u the signed distance from the origin
/// on the axis), fitted to the nodes on the point's side of the origin alone
/// (an effect need not act alike both ways: softer contacts settle a box,
/// stiffer ones hardly change it), so that a prediction is
/// sum_k w_k (node_k - mean). A line, not a curve: every trial is a specimen
/// of its own, and a more flexible fit through their scatter mimics other
/// effects' patterns (measured: a quadratic made wall friction explain lower
/// stone friction on the quick shear box).
fn smoothing_weights(xs: &[Real], counts: &[usize], origin: Real, points: &[ProfilePoint]) -> Vec<Vec<Real>> {
    let u: Vec<Real> = xs.iter().map(|x| x - origin).collect();
    points
        .iter()
        .map(|p| {
            let at = p.x - origin;
            let side: Vec<usize> = (0..u.len()).filter(|&k| u[k] * at > 0.0).collect();
            // Least squares weighted by each node's specimens.
            let sum_sq: Real = side.iter().map(|&k| counts[k] as Real * u[k] * u[k]).sum();
            let mut w = vec![0.0; xs.len()];
            if sum_sq > 0.0 {
                for &k in &side {
                    w[k] = at * counts[k] as Real * u[k] / sum_sq;
                }
            }
            w
        })
        .collect()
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
pub fn chi2_of(reference: &Reference, lab: &LabVariance, factor: Real, prediction: &[Real], lab_features: &[Real]) -> Real {
    let s = reference.specimen_cov.scaled(lab.specimen_factor);
    let mut c = s.combine(factor + 1.0 / lab.repeats as Real, &lab.noise_cov, 1.0 / lab.repeats as Real);
    if let Some(extra) = &lab.interaction {
        c = c.combine(1.0, extra, 1.0);
    }
    let d: Vec<Real> = prediction.iter().zip(lab_features).map(|(p, l)| p - l).collect();
    c.inverse_spd().quadratic(&d)
}

/// The precision matrices of a case, one per prediction variance, with
/// the log-determinants that make misfits of different families comparable
/// (a family that predicts less sharply explains more of any difference,
/// and pays for it in log det C: ranking by chi^2 + log det C is ranking by
/// likelihood).
#[derive(Debug, Clone)]
pub struct Precisions {
    n: Real,
    /// (variance factor, precision, log det of the covariance).
    by_factor: Vec<(Real, Matrix, Real)>,
}

impl Precisions {
    pub fn new(reference: &Reference, lab: &LabVariance, model: &ModelFeatures) -> Precisions {
        let s = reference.specimen_cov.scaled(lab.specimen_factor);
        let mut lab_cov = s.combine(1.0, &lab.noise_cov, 1.0).scaled(1.0 / lab.repeats as Real);
        if let Some(extra) = &lab.interaction {
            lab_cov = lab_cov.combine(1.0, extra, 1.0);
        }
        let n = (reference.n + lab.extra_model_specimens) as Real;
        let mut by_factor: Vec<(Real, Matrix, Real)> = Vec::new();
        let factors = std::iter::once(1.0 / n).chain(model.effects.iter().map(|e| e.family.factor(n)));
        for factor in factors {
            if !by_factor.iter().any(|(f, _, _)| *f == factor) {
                let (precision, log_det) = s.combine(factor, &lab_cov, 1.0).inverse_spd_with_log_det();
                by_factor.push((factor, precision, log_det));
            }
        }
        Precisions { n, by_factor }
    }

    fn entry(&self, factor: Real) -> &(Real, Matrix, Real) {
        self.by_factor.iter().find(|(f, _, _)| *f == factor).expect("a precision per variance factor")
    }

    /// The precision of the specimens' mean against the lab.
    pub fn base(&self) -> &Matrix {
        &self.entry(1.0 / self.n).1
    }

    pub fn of(&self, family: Family) -> &Matrix {
        &self.entry(family.factor(self.n)).1
    }

    /// log det C of `family` less that of the specimens' mean.
    pub fn log_det_excess(&self, family: Family) -> Real {
        self.entry(family.factor(self.n)).2 - self.entry(1.0 / self.n).2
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
}

/// The chi^2 of `d` and, for each feature k, chi^2 with k left out
/// (d' P d - (P d)_k^2 / P_kk: the precision of the others is the Schur
/// complement, so no matrix is inverted again); and the log-determinant
/// the covariance gains. With a `spread` s of the effect's size along its
/// shift `shift`, the covariance is C + s shift shift' and its precision
/// P - s (P shift)(P shift)' / (1 + s shift' P shift) (Sherman & Morrison).
fn chi2_each_left_out(precision: &Matrix, d: &[Real], spread: Option<(Real, &[Real])>) -> (Real, Vec<Real>, Real) {
    let mut z = precision.apply(d);
    let mut diag = precision.diag();
    let mut log_det = 0.0;
    if let Some((s, shift)) = spread.filter(|(s, _)| *s > 0.0) {
        let ps = precision.apply(shift);
        let q: Real = shift.iter().zip(&ps).map(|(a, b)| a * b).sum();
        let denominator = 1.0 + s * q;
        let along: Real = ps.iter().zip(d).map(|(a, b)| a * b).sum();
        for k in 0..d.len() {
            z[k] -= s * ps[k] * along / denominator;
            diag[k] -= s * ps[k] * ps[k] / denominator;
        }
        log_det = denominator.ln();
    }
    let chi2: Real = d.iter().zip(&z).map(|(a, b)| a * b).sum();
    let left_out = (0..d.len()).map(|k| chi2 - z[k] * z[k] / diag[k]).collect();
    (chi2, left_out, log_det)
}

/// The statistics of lab features `lab` against the model side.
pub fn evaluate(model: &ModelFeatures, reference: &Reference, precisions: &Precisions, lab: &[Real]) -> CaseStat {
    let diff = |prediction: &[Real]| -> Vec<Real> { prediction.iter().zip(lab).map(|(p, l)| p - l).collect() };
    let baseline_prediction: Vec<Real> = model.current.iter().zip(&reference.offset).map(|(c, o)| c - o).collect();
    let baseline_chi2 = precisions.base().quadratic(&diff(&baseline_prediction));
    let effects = model
        .effects
        .iter()
        .map(|e| {
            let precision = precisions.of(e.family);
            let origin = e.origin_point();
            let base = e.predict(origin, reference);
            let (chi2_off, off_left_out, _) = chi2_each_left_out(precision, &diff(&base), None);
            let mut min_left_out = off_left_out.clone();
            let mut profile = Vec::with_capacity(e.points.len());
            let mut best = (e.axis.origin(), chi2_off, 0.0);
            for (k, p) in e.points.iter().enumerate() {
                let prediction = e.predict(k, reference);
                let shift: Vec<Real> = prediction.iter().zip(&base).map(|(a, b)| a - b).collect();
                let (chi2, left_out, log_det) =
                    chi2_each_left_out(precision, &diff(&prediction), Some((e.spread, &shift)));
                profile.push((p.x, chi2));
                if chi2 < best.1 {
                    best = (p.x, chi2, log_det);
                }
                for (m, v) in min_left_out.iter_mut().zip(left_out) {
                    *m = m.min(v);
                }
            }
            let (best_x, chi2_min, log_det) = best;
            let support = off_left_out.iter().zip(&min_left_out).map(|(a, b)| a - b).fold(Real::INFINITY, Real::min);
            let deviance = chi2_min + log_det + precisions.log_det_excess(e.family);
            EffectStat { chi2_off, chi2_min, deviance, best_x, support: support.max(0.0), profile }
        })
        .collect();
    CaseStat { baseline_chi2, effects }
}
