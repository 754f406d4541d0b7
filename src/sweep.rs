//! `ballast sweep`: a scenario over a grid of overrides (`--vary
//! key=v1,v2,...`, the grid of every combination), each point on one or
//! more specimen seeds, through the run cache and the executor. It writes
//! `sweep.csv` (one row per point: the headline results of summary.json,
//! their mean and scatter over the seeds, and the command that reproduces
//! the point) and a plot of each headline against each varied key.

use crate::error::InputError;
use crate::output::plot;
use crate::run_cache::RunCache;
use crate::scenario::{self, LoadedScenario};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// One `--vary key=v1,v2,...`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<String>,
}

const FLAG: &str = "--vary";

impl Axis {
    /// Parses `key=v1,v2,...`; commas inside brackets, braces or quotes
    /// belong to the value (`fill.0.region=[[...]],[[...]]`).
    pub fn parse(text: &str) -> Result<Axis, InputError> {
        let Some((key, list)) = text.split_once('=') else {
            return Err(InputError::new(
                "<command line>",
                FLAG,
                format!("'{text}' has no '=': expected KEY=V1,V2,..., e.g. rig.normal_stress_kpa=50,100,200"),
            ));
        };
        let key = key.trim().to_string();
        if key.is_empty() {
            return Err(InputError::new("<command line>", FLAG, format!("'{text}' names no key before '='")));
        }
        let values = split_top_level(list);
        if values.is_empty() || values.iter().any(|v| v.is_empty()) {
            return Err(InputError::new(
                "<command line>",
                format!("{FLAG} {key}"),
                format!(
                    "the value list '{list}' is empty or has an empty value; give one or more values, e.g. {key}=1,2"
                ),
            ));
        }
        Ok(Axis { key, values })
    }
}

fn split_top_level(list: &str) -> Vec<String> {
    let (mut depth, mut quoted, mut current, mut out) = (0i32, false, String::new(), Vec::new());
    for c in list.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(current.trim().to_string());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    if !current.trim().is_empty() || !out.is_empty() {
        out.push(current.trim().to_string());
    }
    out
}

/// A `sweep` invocation.
#[derive(Debug, Clone)]
pub struct SweepRequest {
    pub scenario: PathBuf,
    /// `--set` values every point starts from.
    pub overrides: Vec<String>,
    pub axes: Vec<Axis>,
    /// Specimen seeds per point: the scenario's seed and the next ones.
    pub seeds: usize,
    pub out: PathBuf,
    pub threads: usize,
    pub progress: bool,
}

/// One point's results.
struct PointResult {
    values: Vec<String>,
    /// Per seed: the summary's numeric results, or why the run failed.
    runs: Vec<Result<Vec<(String, f64)>, String>>,
}

/// Runs the sweep through `cache`; returns the table as text.
pub fn sweep(request: &SweepRequest, cache: &RunCache) -> anyhow::Result<String> {
    let base = scenario::load(&request.scenario, &request.overrides)?;
    check_axes(request, &base)?;
    if request.seeds == 0 {
        return Err(InputError::new("<command line>", "--seeds", "'0' is not allowed; allowed: 1 or more").into());
    }
    let points = grid(&request.axes);
    let seed = base.scenario.simulation.seed;
    std::fs::create_dir_all(request.out.join("plots"))
        .with_context(|| format!("creating {}", request.out.display()))?;
    let bar = progress_bar(request.progress, points.len());
    let results: Vec<PointResult> = points
        .par_iter()
        .map(|values| {
            let runs = (0..request.seeds as u64)
                .into_par_iter()
                .map(|k| run_point(request, cache, values, seed + k))
                .collect();
            bar.inc(1);
            PointResult { values: values.clone(), runs }
        })
        .collect();
    bar.finish_and_clear();
    cache.executor().check_complete()?;
    let headlines = headlines(&results);
    let table = write_table(request, &results, &headlines)?;
    let plots = write_plots(request, &results, &headlines)?;
    let failed = results.iter().filter(|p| p.runs.iter().any(Result::is_err)).count();
    Ok(format!(
        "{table}\n{} points x {} seeds: {}\ntable: {}\nplots: {} in {}",
        results.len(),
        request.seeds,
        if failed == 0 {
            "all runs finished".to_string()
        } else {
            format!("{failed} points with failed runs (see status)")
        },
        request.out.join("sweep.csv").display(),
        plots,
        request.out.join("plots").display()
    ))
}

/// Every value of every axis must load: a key the scenario does not have
/// (or a value it refuses) is named before anything runs.
fn check_axes(request: &SweepRequest, base: &LoadedScenario) -> anyhow::Result<()> {
    if request.axes.is_empty() {
        return Err(InputError::new("<command line>", FLAG, "no --vary given: give at least one KEY=V1,V2,...").into());
    }
    for (k, axis) in request.axes.iter().enumerate() {
        if request.axes[..k].iter().any(|a| a.key == axis.key) {
            return Err(
                InputError::new("<command line>", format!("{FLAG} {}", axis.key), "the key is varied twice").into()
            );
        }
        let table: toml::Table = base.text.parse().context("the effective scenario parses")?;
        if !has_key(&table, &axis.key) && !loads_unchanged(request, axis) {
            return Err(InputError::new(
                &request.scenario,
                format!("{FLAG} {}", axis.key),
                format!("the scenario has no key '{}' to vary (keys are written as in --set, e.g. rig.normal_stress_kpa, fill.0.count)", axis.key),
            )
            .into());
        }
        for value in &axis.values {
            let mut set = request.overrides.clone();
            set.push(format!("{}={value}", axis.key));
            scenario::load(&request.scenario, &set).map_err(|e| {
                InputError::new(&request.scenario, format!("{FLAG} {}={value}", axis.key), e.to_string())
            })?;
        }
    }
    Ok(())
}

/// Whether `key` (a.b.0.c) is in `table`.
fn has_key(table: &toml::Table, key: &str) -> bool {
    let mut node = toml::Value::Table(table.clone());
    for part in key.split('.') {
        let next = match &node {
            toml::Value::Table(t) => t.get(part).cloned(),
            toml::Value::Array(items) => part.parse::<usize>().ok().and_then(|i| items.get(i).cloned()),
            _ => None,
        };
        match next {
            Some(v) => node = v,
            None => return false,
        }
    }
    true
}

/// A key the file leaves at its default is still a key: setting it to its
/// first value loads (an unknown key is refused by the scenario's checks).
fn loads_unchanged(request: &SweepRequest, axis: &Axis) -> bool {
    let mut set = request.overrides.clone();
    set.push(format!("{}={}", axis.key, axis.values[0]));
    scenario::load(&request.scenario, &set).is_ok()
}

/// Every combination of the axes' values, the first axis slowest.
fn grid(axes: &[Axis]) -> Vec<Vec<String>> {
    let mut points: Vec<Vec<String>> = vec![Vec::new()];
    for axis in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                axis.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(v.clone());
                    q
                })
            })
            .collect();
    }
    points
}

fn point_overrides(request: &SweepRequest, values: &[String]) -> Vec<String> {
    let mut set = request.overrides.clone();
    set.extend(request.axes.iter().zip(values).map(|(a, v)| format!("{}={v}", a.key)));
    set
}

fn run_point(
    request: &SweepRequest,
    cache: &RunCache,
    values: &[String],
    seed: u64,
) -> Result<Vec<(String, f64)>, String> {
    let mut set = point_overrides(request, values);
    set.push(format!("simulation.seed={seed}"));
    let loaded = scenario::load(&request.scenario, &set).map_err(|e| e.to_string())?;
    let run = cache.run(&loaded, None, request.threads).map_err(|e| format!("{e:#}"))?;
    let text = std::fs::read_to_string(run.dir.join("summary.json")).map_err(|e| e.to_string())?;
    let summary: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let results = summary["results"].as_object().cloned().unwrap_or_default();
    Ok(results.into_iter().filter_map(|(k, v)| v.as_f64().map(|x| (k, x))).collect())
}

/// The numeric results of the runs, in the order the first run gives them.
fn headlines(results: &[PointResult]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for run in results.iter().flat_map(|p| p.runs.iter()).filter_map(|r| r.as_ref().ok()) {
        for (name, _) in run {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    names
}

/// Mean and sample standard deviation (None with one value) of `name` over a point's seeds.
fn statistics(point: &PointResult, name: &str) -> Option<(f64, Option<f64>, Vec<f64>)> {
    let values: Vec<f64> = point
        .runs
        .iter()
        .filter_map(|r| r.as_ref().ok())
        .filter_map(|run| run.iter().find(|(n, _)| n == name).map(|(_, x)| *x))
        .collect();
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.len() > 1).then(|| (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    Some((mean, sd, values))
}

/// The command that reproduces one point (all its seeds).
fn command(request: &SweepRequest, values: &[String]) -> String {
    let quote = |s: &str| {
        if s.chars().any(|c| c.is_whitespace() || "\"'[]{}*?$".contains(c)) {
            format!("'{}'", s.replace('\'', "'\\''"))
        } else {
            s.to_string()
        }
    };
    let mut words = vec!["ballast".to_string(), "sweep".into(), quote(&request.scenario.to_string_lossy())];
    for set in &request.overrides {
        words.push(format!("--set {}", quote(set)));
    }
    for (axis, value) in request.axes.iter().zip(values) {
        words.push(format!("--vary {}", quote(&format!("{}={value}", axis.key))));
    }
    words.push(format!("--seeds {}", request.seeds));
    words.join(" ")
}

fn write_table(request: &SweepRequest, results: &[PointResult], headlines: &[String]) -> anyhow::Result<String> {
    let path = request.out.join("sweep.csv");
    let mut csv = csv::Writer::from_path(&path).with_context(|| format!("writing {}", path.display()))?;
    let mut header: Vec<String> = request.axes.iter().map(|a| a.key.clone()).collect();
    header.push("seeds".into());
    for h in headlines {
        header.push(format!("{h}_mean"));
        header.push(format!("{h}_sd"));
    }
    header.extend(["status".to_string(), "command".to_string()]);
    csv.write_record(&header)?;
    let mut text = String::new();
    for point in results {
        let finished = point.runs.iter().filter(|r| r.is_ok()).count();
        let mut row = point.values.clone();
        row.push(finished.to_string());
        for h in headlines {
            match statistics(point, h) {
                Some((mean, sd, _)) => {
                    row.push(mean.to_string());
                    row.push(sd.map(|s| s.to_string()).unwrap_or_default());
                }
                None => row.extend([String::new(), String::new()]),
            }
        }
        let errors: Vec<&String> = point.runs.iter().filter_map(|r| r.as_ref().err()).collect();
        row.push(if errors.is_empty() { "ok".into() } else { format!("failed: {}", errors[0]) });
        row.push(command(request, &point.values));
        csv.write_record(&row)?;
        let shown: Vec<String> = request
            .axes
            .iter()
            .zip(&point.values)
            .map(|(a, v)| format!("{}={v}", a.key))
            .chain(headlines.iter().filter_map(|h| {
                statistics(point, h).map(|(m, sd, _)| match sd {
                    Some(sd) => format!("{h}={m:.4}±{sd:.2}"),
                    None => format!("{h}={m:.4}"),
                })
            }))
            .collect();
        text.push_str(&shown.join(" "));
        text.push('\n');
    }
    csv.flush()?;
    Ok(text.trim_end().to_string())
}

/// `plots/<headline>_vs_<key>.svg`: the mean over the seeds against the
/// key's values, one line per combination of the other keys, each seed's
/// value a dot. A key with values that are not numbers is plotted at its
/// values' positions (0, 1, ...). Returns how many were written.
fn write_plots(request: &SweepRequest, results: &[PointResult], headlines: &[String]) -> anyhow::Result<usize> {
    let mut written = 0;
    for (a, axis) in request.axes.iter().enumerate() {
        let numeric = axis.values.iter().all(|v| v.parse::<f64>().is_ok());
        let x_of = |v: &str| {
            if numeric {
                v.parse::<f64>().unwrap_or(f64::NAN)
            } else {
                axis.values.iter().position(|x| x == v).unwrap_or(0) as f64
            }
        };
        let x_label = if numeric { axis.key.clone() } else { format!("{} ({})", axis.key, axis.values.join(", ")) };
        for h in headlines {
            // Lines by the values of the other keys.
            let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
            let mut dots: Vec<(f64, f64)> = Vec::new();
            for point in results {
                let label: Vec<String> = request
                    .axes
                    .iter()
                    .zip(&point.values)
                    .enumerate()
                    .filter(|(b, _)| *b != a)
                    .map(|(_, (other, v))| format!("{}={v}", other.key))
                    .collect();
                let label =
                    if label.is_empty() { format!("mean of {} seeds", request.seeds) } else { label.join(", ") };
                let Some((mean, _, values)) = statistics(point, h) else { continue };
                let x = x_of(&point.values[a]);
                match lines.iter_mut().find(|(l, _)| *l == label) {
                    Some((_, points)) => points.push((x, mean)),
                    None => lines.push((label, vec![(x, mean)])),
                }
                for y in values {
                    // NaN between dots: each is drawn alone (see plot::line_chart).
                    dots.extend([(x, y), (f64::NAN, f64::NAN)]);
                }
            }
            for (_, points) in &mut lines {
                points.sort_by(|p, q| p.0.total_cmp(&q.0));
            }
            if request.seeds > 1 {
                lines.push(("each seed".into(), dots));
            }
            let file = request.out.join("plots").join(format!("{h}_vs_{}.svg", axis.key));
            plot::line_chart(&file, &format!("{h} against {}", axis.key), &x_label, h, &lines)?;
            written += 1;
        }
    }
    Ok(written)
}

fn progress_bar(show: bool, points: usize) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(points as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} points (eta {eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar
}

/// The default output folder: `out/<scenario name>-sweep`.
pub fn default_out(loaded: &LoadedScenario) -> PathBuf {
    Path::new("out").join(format!("{}-sweep", loaded.scenario.simulation.name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_at_top_level_commas_and_empty_lists_are_named() {
        let a = Axis::parse("fill.0.region=[[0,0,0],[1,1,1]],[[0,0,0],[2,2,2]]").unwrap();
        assert_eq!(a.values, vec!["[[0,0,0],[1,1,1]]", "[[0,0,0],[2,2,2]]"]);
        assert_eq!(Axis::parse("rig.x=1, 2").unwrap().values, vec!["1", "2"]);
        for bad in ["rig.x=", "rig.x=1,,2", "rig.x=,"] {
            let e = Axis::parse(bad).unwrap_err().to_string();
            assert!(e.contains("--vary rig.x") && e.contains("empty"), "{e}");
        }
        assert!(Axis::parse("rig.x").unwrap_err().to_string().contains("'rig.x'"));
    }
}
