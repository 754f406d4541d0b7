//! Running a scenario variant against the measurements: one run per
//! measured curve key (direct shear: one per normal stress, from one
//! prepared specimen), through the run cache, and its comparison.

use crate::compare::{self, Comparison, Curve, MeasuredData, RigKind};
use crate::error::InputError;
use crate::output::{Channel, Series, unit_factor};
use crate::run_cache::RunCache;
use crate::scenario::{self, LoadedScenario};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The comparison the scenario's rig declares, or an error naming the rigs that have one.
pub fn rig_kind(scenario: &LoadedScenario) -> anyhow::Result<RigKind> {
    let rig = &scenario.scenario.rig;
    rig.comparison().with_context(|| {
        let names: Vec<&str> = RigKind::all().into_iter().map(RigKind::name).collect();
        format!(
            "{}: rig '{}' has no measured-data comparison; compare supports {} and a custom rig with a [compare] table",
            scenario.path.display(),
            rig.name(),
            names.join(", ")
        )
    })
}

/// One variant's result.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub comparison: Comparison,
    /// The simulated curves it compared (one per measured curve key).
    pub curves: Vec<Curve>,
    pub error: f64,
    /// The specimen the variant prepared (or continued).
    pub specimen: Option<PathBuf>,
    /// Folders of its runs (in the cache).
    pub runs: Vec<PathBuf>,
}

/// Runs variants of one scenario against one measured file.
pub struct Evaluator {
    pub scenario_path: PathBuf,
    /// Overrides every variant starts from (the user's --set, applied effects).
    pub base: Vec<String>,
    pub measured: MeasuredData,
    pub rig: RigKind,
    pub cache: RunCache,
    /// Threads per run.
    pub threads: usize,
    /// The overrides of each measured curve key's run, in file order.
    curve_settings: Vec<Vec<String>>,
    /// Runs made (not found in the cache), and found.
    ran: AtomicUsize,
    found: AtomicUsize,
}

impl Evaluator {
    /// Checks that every measured curve key is a loading the rig sets, and
    /// opens the run cache.
    pub fn new(scenario_path: &Path, base: Vec<String>, measured: MeasuredData, cache: &Path) -> anyhow::Result<Self> {
        let loaded = scenario::load(scenario_path, &base)?;
        let rig = rig_kind(&loaded)?;
        let curve_settings = curve_settings(rig, &loaded, &measured)?;
        Ok(Evaluator {
            scenario_path: scenario_path.to_path_buf(),
            base,
            measured,
            rig,
            cache: RunCache::open(cache)?,
            threads: 1,
            curve_settings,
            ran: AtomicUsize::new(0),
            found: AtomicUsize::new(0),
        })
    }

    /// The scenario with the base overrides and `extra`.
    pub fn scenario(&self, extra: &[String]) -> anyhow::Result<LoadedScenario> {
        let all: Vec<String> = self.base.iter().chain(extra).cloned().collect();
        Ok(scenario::load(&self.scenario_path, &all)?)
    }

    /// Runs made so far, and runs found in the cache.
    pub fn run_counts(&self) -> (usize, usize) {
        (self.ran.load(Ordering::Relaxed), self.found.load(Ordering::Relaxed))
    }

    /// Runs the variant `extra` for every measured curve key, continuing
    /// `specimen` when given (else preparing one with the first key's run),
    /// and compares it with the measurements.
    pub fn evaluate(&self, label: &str, extra: &[String], specimen: Option<&Path>) -> anyhow::Result<Evaluation> {
        let mut specimen = specimen.map(Path::to_path_buf);
        let mut curves = Vec::new();
        let mut runs = Vec::new();
        let keyed = self.measured.curves().iter().any(|c| c.key().is_some());
        for set in &self.curve_settings {
            let overrides: Vec<String> = extra.iter().cloned().chain(set.iter().cloned()).collect();
            let loaded = self.scenario(&overrides)?;
            let run = self.cache.run(&loaded, specimen.as_deref(), self.threads).with_context(|| {
                format!(
                    "variant '{label}' ({})",
                    if overrides.is_empty() { "as written".into() } else { overrides.join(" ") }
                )
            })?;
            let counter = if run.hit { &self.found } else { &self.ran };
            counter.fetch_add(1, Ordering::Relaxed);
            if specimen.is_none() && run.dir.join("specimen.bin").exists() {
                specimen = Some(run.dir.join("specimen.bin"));
            }
            let series_path = run.dir.join("series.csv");
            let series = Series::read(&series_path)?;
            let data = MeasuredData::from_series(&series_path, &series, self.rig, None)?;
            // A file of one curve without a key is compared with the run as it
            // is; a run whose series lacks the curve column (a cyclic cell's
            // frequency) takes its key from its scenario.
            let own_key = self.rig.default_curve_column().zip(loaded.scenario.rig.curve_key_value());
            curves.extend(data.curves().iter().map(|c| match (keyed, c.key(), &own_key) {
                (false, _, _) => c.clone().without_key(),
                (true, None, Some((channel, value))) => c.clone().with_key(channel.clone(), *value),
                (true, _, _) => c.clone(),
            }));
            runs.push(run.dir);
        }
        let comparison = compare::compare(self.rig, &curves, &self.measured)?;
        Ok(Evaluation { error: comparison.headline_error(), comparison, curves, specimen, runs })
    }
}

/// One override set per measured curve key: the key as the rig's loading.
/// A file of one curve without a key is run as the scenario stands; a key
/// the rig cannot set, or that contradicts the scenario, is an input error.
fn curve_settings(rig: RigKind, loaded: &LoadedScenario, measured: &MeasuredData) -> anyhow::Result<Vec<Vec<String>>> {
    let mut keys: Vec<(Channel, f64)> = Vec::new();
    for c in measured.curves() {
        if let Some(k) = c.key()
            && !keys.iter().any(|(_, v)| *v == k.value)
        {
            keys.push((k.channel.clone(), k.value));
        }
    }
    if keys.is_empty() {
        check_single_curve(rig, loaded, measured)?;
        return Ok(vec![Vec::new()]);
    }
    let Some((setting, unit)) = rig.curve_key_setting(&keys[0].0) else {
        let allowed = rig.default_curve_column().map_or("none: give one curve per file".to_string(), |c| c.column());
        return Err(InputError::new(
            measured.file(),
            format!("column '{}'", keys[0].0.column()),
            format!(
                "its curve keys ({}) match no value of the scenario: the {} rig sets no loading from this column; allowed curve columns: {allowed}",
                keys.iter().map(|(_, v)| v.to_string()).collect::<Vec<_>>().join(", "),
                rig.title()
            ),
        )
        .into());
    };
    keys.iter()
        .map(|(channel, value)| {
            let factor = unit_factor(&channel.unit, unit).context("a curve key converts to its setting's unit")?;
            Ok(vec![format!("{setting}={}", value * factor)])
        })
        .collect()
}

/// A file of one curve without a key is run at the scenario's loading (the
/// direct shear's normal stress): its measured loading channel, where it
/// has one, must agree.
fn check_single_curve(rig: RigKind, loaded: &LoadedScenario, measured: &MeasuredData) -> anyhow::Result<()> {
    let Some(key) = rig.curve_key() else {
        return Ok(());
    };
    let (setting, unit) = (key.setting, key.unit);
    let Some(channel) = key.measured.map(|m| m.channel()) else {
        return Ok(());
    };
    let Some(sigma) = measured.curves().first().and_then(|c| c.values(&channel)) else {
        return Ok(());
    };
    let scenario_value = loaded.scenario.rig.curve_key_value();
    let mut sorted = sigma.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    if let Some(expected) = scenario_value
        && (median - expected).abs() > 0.25 * expected.abs()
    {
        return Err(InputError::new(
            measured.file(),
            format!("column '{}'", channel.column()),
            format!(
                "the measured {} is about {median:.4} {unit}, but {} runs at {setting} = {expected}: \
                 add a curve column ({}) or pass --set {setting}={median:.4}",
                channel.name.replace('_', " "),
                loaded.path.display(),
                key.column.channel().column()
            ),
        )
        .into());
    }
    Ok(())
}
