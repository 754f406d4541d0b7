//! The `compare` and `diagnose` commands: read the measurements, run the
//! variants, and write report.html, a JSON of the same facts, and the error
//! history.

use crate::compare::MeasuredData;
use crate::diagnose::evaluate::{Evaluator, rig_kind};
use crate::diagnose::history::{self, Entry};
use crate::diagnose::{self as diagnosis, DiagnoseOptions, report};
use crate::executor::ExecutorChoice;
use crate::run_cache::RunCache;
use crate::scenario;
use anyhow::Context;
use std::path::{Path, PathBuf};

/// `out/<scenario name>-vs-<measured stem>`, so repeated commands share a history.
fn out_dir(loaded: &scenario::LoadedScenario, measured: &Path, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| {
        let stem = measured.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        PathBuf::from("out").join(format!("{}-vs-{stem}", loaded.scenario.simulation.name))
    })
}

fn describe_model(overrides: &[String]) -> String {
    if overrides.is_empty() { "scenario as written".to_string() } else { overrides.join(" ") }
}

pub fn compare(
    scenario_path: &Path,
    measured_path: &Path,
    overrides: &[String],
    curve_column: Option<&str>,
    out: Option<PathBuf>,
    cache: &Path,
    executor: &ExecutorChoice,
) -> anyhow::Result<String> {
    let loaded = scenario::load(scenario_path, overrides)?;
    let rig = rig_kind(&loaded)?;
    let measured = MeasuredData::read(measured_path, rig, curve_column)?;
    let out = out_dir(&loaded, measured_path, out);
    let mut evaluator = Evaluator::new(scenario_path, overrides.to_vec(), measured, cache)?;
    evaluator.cache = with_executor(&evaluator.cache, executor)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let model = evaluator.evaluate("model", &[], None)?;
    evaluator.cache.executor().check_complete()?;
    std::fs::write(out.join("comparison.json"), serde_json::to_string_pretty(&model.comparison)?)?;
    let entries = history::append(
        &out.join("history.jsonl"),
        &[Entry { time: history::now(), step: "compare".into(), model: describe_model(overrides), error: model.error }],
    )?;
    report::write_html(&out.join("report.html"), rig, &evaluator.measured, &[("model", &model)], None, &entries)?;
    Ok(format!(
        "{}\nheadline error {:.4}\nreport: {}",
        report::comparison_text(&model.comparison),
        model.error,
        out.join("report.html").display()
    ))
}

/// A `diagnose` invocation.
#[derive(Debug, Clone)]
pub struct DiagnoseRequest {
    pub scenario: PathBuf,
    pub measured: PathBuf,
    pub overrides: Vec<String>,
    pub curve_column: Option<String>,
    pub options: DiagnoseOptions,
    pub apply: bool,
    pub apply_to: Option<PathBuf>,
    pub out: Option<PathBuf>,
    /// The run cache folder.
    pub cache: PathBuf,
    /// Where the runs are made.
    pub executor: ExecutorChoice,
}

pub fn diagnose(request: &DiagnoseRequest) -> anyhow::Result<String> {
    let loaded = scenario::load(&request.scenario, &request.overrides)?;
    let rig = rig_kind(&loaded)?;
    let measured = MeasuredData::read(&request.measured, rig, request.curve_column.as_deref())?;
    let out = out_dir(&loaded, &request.measured, request.out.clone());
    let mut evaluator = Evaluator::new(&request.scenario, request.overrides.clone(), measured.clone(), &request.cache)?;
    evaluator.cache = with_executor(&evaluator.cache, &request.executor)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let executor = evaluator.cache.clone();
    let d = diagnosis::diagnose(evaluator, &request.options)?;
    // A run the executor could not make is missing from the diagnosis, not
    // a trial that failed: no verdict from it.
    executor.executor().check_complete()?;
    std::fs::write(out.join("diagnosis.json"), serde_json::to_string_pretty(&d)?)?;
    let mut entries = vec![Entry {
        time: history::now(),
        step: "diagnose baseline".into(),
        model: describe_model(&request.overrides),
        error: d.baseline_error,
    }];
    let mut model = Vec::new();
    for (k, a) in d.applied.iter().enumerate() {
        model.push(format!("{} = {:.4}", a.name, a.strength));
        let error = d.rounds.get(k + 1).map(|r| r.baseline_error).unwrap_or(d.final_error);
        entries.push(Entry {
            time: history::now(),
            step: format!("diagnose round {}", k + 1),
            model: model.join(", "),
            error,
        });
    }
    let all = history::append(&out.join("history.jsonl"), &entries)?;
    let baseline = d.baseline_evaluation.as_ref().context("the diagnosis has a baseline")?;
    let best = d.best.as_ref().context("the diagnosis has a final model")?;
    let models: Vec<(&str, &crate::diagnose::evaluate::Evaluation)> = if d.applied.is_empty() {
        vec![("baseline", baseline)]
    } else {
        vec![("baseline", baseline), ("with effects", best)]
    };
    report::write_html(&out.join("report.html"), rig, &measured, &models, Some(&d), &all)?;
    let mut text = report::diagnosis_text(&d);
    if request.apply && !d.applied.is_empty() {
        let path = apply(request, &d)?;
        text.push_str(&format!("\nscenario with the supported effects: {}", path.display()));
    }
    text.push_str(&format!("\nreport: {}", out.join("report.html").display()));
    Ok(text)
}

/// The cache with its misses made by the chosen executor, whose workers
/// are this executable.
pub fn with_executor(cache: &RunCache, choice: &ExecutorChoice) -> anyhow::Result<RunCache> {
    let worker = std::env::current_exe().context("finding this executable, which the workers run")?;
    let executor = choice.open(&worker, cache.dir())?;
    Ok(cache.clone().with_executor(executor, choice.checkpoint_every.clone()))
}

/// Writes the scenario with the user's and the applied effects' overrides.
fn apply(request: &DiagnoseRequest, d: &crate::diagnose::Diagnosis) -> anyhow::Result<PathBuf> {
    let text = std::fs::read_to_string(&request.scenario)?;
    let mut table: toml::Table = text.parse()?;
    for assignment in request.overrides.iter().chain(d.applied.iter().flat_map(|a| a.overrides.iter())) {
        scenario::apply_override(&mut table, assignment)?;
    }
    let path = request.apply_to.clone().unwrap_or_else(|| request.scenario.with_extension("diagnosed.toml"));
    // The verdict goes with the file: an applied effect the data do not
    // identify is a choice, not a measurement.
    let header = format!(
        "# {} with the effects `ballast diagnose` found supported against {}:\n# {}\n# verdict: {}\n\n",
        request.scenario.display(),
        request.measured.display(),
        d.applied.iter().map(|a| format!("{} = {}", a.name, a.strength)).collect::<Vec<_>>().join(", "),
        d.verdict.replace('\n', " ")
    );
    std::fs::write(&path, header + &toml::to_string(&table)?).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}
