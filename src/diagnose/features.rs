//! The features a diagnosis compares: for each measured curve (one per
//! curve key; the mean over its repeats), the rig's phase values
//! ([`crate::compare::phases`]) and the main curve smoothed at five points
//! of its range (and the rig's secondary curve, such as the direct shear's
//! vertical displacement, at three), all fits over windows. Every curve,
//! measured or simulated, is first resampled at the measured abscissae (the [`Layout`]), and the
//! windows are those the measured curve sets, so a run and the lab are
//! measured alike: thinned or noisy lab data change the windows, not which
//! side they favour. Features are values, not errors: a diagnosis compares
//! their differences through their covariance (see `statistic`).

use crate::compare::phases::PhaseWindows;
use crate::compare::smoothing::local_linear;
use crate::compare::{Curve, MeasuredData, RigKind};
use crate::curve::interpolate;
use crate::math::Real;
use anyhow::{Context, bail};

/// Fractions of the range where the main curve is sampled.
const MAIN_SAMPLES: [Real; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];
/// Fractions of the range where the rig's secondary curve is sampled.
const SECONDARY_SAMPLES: [Real; 3] = [0.3, 0.6, 0.9];
/// Half-width of the smoothing at those points, as a fraction of the range.
const SAMPLE_HALF_WIDTH: Real = 0.1;

/// One curve key's part of a layout.
#[derive(Debug, Clone)]
struct Block {
    key: Option<Real>,
    label: String,
    /// The main channel's column (`shear_stress_kPa`).
    column: String,
    /// The measured abscissae (strictly increasing) inside the baseline's range.
    x: Vec<Real>,
    windows: PhaseWindows,
    /// Whether the rig's secondary curve is compared (the lab has it).
    secondary: bool,
}

/// Curves resampled at a layout's abscissae: per block the main channel
/// and, where compared, the secondary curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    pub blocks: Vec<SampledBlock>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SampledBlock {
    pub y: Vec<Real>,
    pub v: Option<Vec<Real>>,
}

/// Where and how every curve is measured for a diagnosis.
#[derive(Debug, Clone)]
pub struct Layout {
    rig: RigKind,
    blocks: Vec<Block>,
    names: Vec<String>,
    /// The lab's repeats, resampled (one `Sampled` per repeat).
    lab: Vec<Sampled>,
}

impl Layout {
    /// The layout of `measured` for runs like `baseline` (its curves, one
    /// per curve key): the measured abscissae within the range the baseline
    /// covers, and the windows of the mean over the lab's repeats.
    pub fn new(rig: RigKind, measured: &MeasuredData, baseline: &[Curve]) -> anyhow::Result<Layout> {
        let mut keys: Vec<Option<Real>> = Vec::new();
        for c in measured.curves() {
            let key = c.key().map(|k| k.value);
            if !keys.contains(&key) {
                keys.push(key);
            }
        }
        let mut blocks = Vec::new();
        let mut repeats_of_block = Vec::new();
        for key in keys {
            let repeats: Vec<&Curve> = measured.curves().iter().filter(|c| c.key().map(|k| k.value) == key).collect();
            let model = find(baseline, key).with_context(|| format!("no run for the measured curve {key:?}"))?;
            let model_main = rig.main_curve(model).context("the run has the rig's main channel")?;
            let first = rig.main_curve(repeats[0]).context("a validated curve has the main channel")?;
            let (from, to) = (model_main.x[0], model_main.x[model_main.x.len() - 1]);
            let mut x: Vec<Real> = Vec::new();
            for &v in first.x.iter().filter(|&&v| v >= from && v <= to) {
                if x.last().is_none_or(|&last| v > last) {
                    x.push(v);
                }
            }
            let label = repeats[0].key().map_or_else(String::new, |k| k.label());
            if x.len() < 4 {
                bail!(
                    "{}: the measured curve{} has {} samples within the simulated range {from} to {to} of {}; \
                     a diagnosis needs at least 4",
                    measured.file(),
                    if label.is_empty() { String::new() } else { format!(" {label}") },
                    x.len(),
                    rig.independent().column()
                );
            }
            let secondary = rig.secondary().is_some_and(|channel| {
                repeats.iter().all(|r| r.values(&channel).is_some()) && model.values(&channel).is_some()
            });
            let placeholder = PhaseWindows::of(rig, &x, &vec![0.0; x.len()], None);
            blocks.push(Block { key, label, column: first.column.clone(), x, windows: placeholder, secondary });
            repeats_of_block.push(repeats);
        }
        let mut layout = Layout { rig, blocks, names: Vec::new(), lab: Vec::new() };
        let count = repeats_of_block[0].len();
        let lab: Option<Vec<Sampled>> =
            (0..count).map(|r| layout.sample_each(|k| Some(repeats_of_block[k][r]))).collect();
        layout.lab = lab.context("the measured repeats cover the layout (checked on reading)")?;
        let mean = mean_sampled(&layout.lab);
        for (block, s) in layout.blocks.iter_mut().zip(&mean.blocks) {
            block.windows = PhaseWindows::of(rig, &block.x, &s.y, s.v.as_deref());
        }
        layout.names = layout.named_features(&mean).into_iter().map(|(name, _)| name).collect();
        Ok(layout)
    }

    pub fn rig(&self) -> RigKind {
        self.rig
    }

    /// Feature names, in the order of every feature vector.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The lab's repeats, resampled.
    pub fn lab(&self) -> &[Sampled] {
        &self.lab
    }

    /// The abscissae and main column of each block, with its label.
    pub fn blocks(&self) -> impl Iterator<Item = (&str, &str, &[Real])> {
        self.blocks.iter().map(|b| (b.label.as_str(), b.column.as_str(), b.x.as_slice()))
    }

    /// A run's curves (one per key) resampled; None where a curve is
    /// missing or does not cover the layout.
    pub fn sample(&self, curves: &[Curve]) -> Option<Sampled> {
        self.sample_each(|k| find(curves, self.blocks[k].key))
    }

    fn sample_each<'a>(&self, curve_of: impl Fn(usize) -> Option<&'a Curve>) -> Option<Sampled> {
        let blocks = self
            .blocks
            .iter()
            .enumerate()
            .map(|(k, block)| {
                let curve = curve_of(k)?;
                let main = self.rig.main_curve(curve)?;
                let y = at(&main.x, &main.y, &block.x)?;
                let v = if block.secondary {
                    let x = curve.values(&self.rig.independent())?;
                    Some(at(x, curve.values(&self.rig.secondary()?)?, &block.x)?)
                } else {
                    None
                };
                Some(SampledBlock { y, v })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Sampled { blocks })
    }

    /// The feature vector of resampled curves; None where a feature cannot
    /// be taken (a curve that does not rise has no stiffness).
    pub fn features(&self, sampled: &Sampled) -> Option<Vec<Real>> {
        let named = self.named_features(sampled);
        self.names.iter().map(|name| named.iter().find(|(n, _)| n == name).map(|(_, v)| *v)).collect()
    }

    /// The lab's feature vector: the mean over its repeats.
    pub fn lab_features(&self) -> Option<Vec<Real>> {
        let each: Option<Vec<Vec<Real>>> = self.lab.iter().map(|s| self.features(s)).collect();
        let each = each?;
        let refs: Vec<&[Real]> = each.iter().map(|v| v.as_slice()).collect();
        Some(super::linalg::mean_of(&refs))
    }

    fn named_features(&self, sampled: &Sampled) -> Vec<(String, Real)> {
        let mut out = Vec::new();
        for (block, s) in self.blocks.iter().zip(&sampled.blocks) {
            let prefix = if block.label.is_empty() { String::new() } else { format!("{} ", block.label) };
            for p in block.windows.values(&block.x, &s.y, s.v.as_deref()) {
                out.push((format!("{prefix}{}", p.phase), p.value));
            }
            let (x0, x1) = (block.x[0], block.x[block.x.len() - 1]);
            let half_width = SAMPLE_HALF_WIDTH * (x1 - x0);
            let mut curve = |column: &str, y: &[Real], fractions: &[Real]| {
                for f in fractions {
                    if let Some(value) = local_linear(&block.x, y, x0 + f * (x1 - x0), half_width) {
                        out.push((format!("{prefix}{column} at {:.0} %", 100.0 * f), value));
                    }
                }
            };
            curve(&block.column, &s.y, &MAIN_SAMPLES);
            if let (Some(v), Some(channel)) = (&s.v, self.rig.secondary()) {
                curve(&channel.column(), v, &SECONDARY_SAMPLES);
            }
        }
        out.retain(|(_, v)| v.is_finite());
        out
    }
}

/// The curve of `curves` with curve key `key` (the one curve where the
/// layout has no key).
fn find(curves: &[Curve], key: Option<Real>) -> Option<&Curve> {
    match key {
        None => curves.first(),
        Some(value) => curves.iter().find(|c| c.key().is_some_and(|k| (k.value - value).abs() <= 1e-9 * value.abs())),
    }
}

/// How far past a run's last (or before its first) sample a measured
/// abscissa may lie and still take the run's end value, as a fraction of the
/// run's span: runs of one rig stop within a sample interval of each other
/// (12.0 mm against 11.98 mm), which must not make a specimen unusable.
const END_TOLERANCE: Real = 0.02;

/// `y(x)` at each of `points`; None if one lies outside `x` by more than
/// [`END_TOLERANCE`].
fn at(x: &[Real], y: &[Real], points: &[Real]) -> Option<Vec<Real>> {
    let (first, last) = (*x.first()?, *x.last()?);
    let slack = END_TOLERANCE * (last - first);
    points
        .iter()
        .map(|&p| match p {
            p if p > last && p <= last + slack => y.last().copied(),
            p if p < first && p >= first - slack => y.first().copied(),
            p => interpolate(x, y, p),
        })
        .collect()
}

/// The elementwise mean of resampled curves of one layout.
pub fn mean_sampled(samples: &[Sampled]) -> Sampled {
    let n = samples.len() as Real;
    let blocks = (0..samples[0].blocks.len())
        .map(|b| {
            let mean = |get: &dyn Fn(&Sampled) -> Option<&Vec<Real>>| -> Option<Vec<Real>> {
                let first = get(&samples[0])?;
                Some((0..first.len()).map(|k| samples.iter().filter_map(get).map(|v| v[k]).sum::<Real>() / n).collect())
            };
            SampledBlock {
                y: mean(&|s| Some(&s.blocks[b].y)).expect("every block has a main curve"),
                v: mean(&|s| s.blocks[b].v.as_ref()),
            }
        })
        .collect();
    Sampled { blocks }
}
