//! The report: one self-contained HTML page (charts inlined as SVG, no
//! external resources) with measured against model curves, the residuals
//! and the failing phases, the effect ranking and the error history; the
//! same facts in the terminal text.

use super::evaluate::Evaluation;
use super::history::Entry;
use super::{Diagnosis, EffectResult};
use crate::compare::{Comparison, MeasuredData, RigKind};
use crate::math::Real;
use crate::output::plot;
use std::fmt::Write;
use std::path::Path;

/// A phase error of this magnitude (fraction) or more is marked as failing.
const FAILING: Real = 0.10;

/// Writes `path` for the model variants `models` (label, evaluation) against
/// `measured`, with the diagnosis and history when given.
pub fn write_html(
    path: &Path,
    rig: RigKind,
    measured: &MeasuredData,
    models: &[(&str, &Evaluation)],
    diagnosis: Option<&Diagnosis>,
    history: &[Entry],
) -> anyhow::Result<()> {
    let mut html = String::new();
    let title = format!("ballast: {} against {}", rig.title(), measured.file());
    write!(
        html,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>",
        escape(&title)
    )?;
    write!(html, "<h1>{}</h1>", escape(&title))?;
    if let Some(d) = diagnosis {
        write!(html, "<p class=\"verdict\">{}</p>", escape(&d.verdict))?;
        write!(
            html,
            "<p>Misfit = mean over the features (phase errors, the curve at five points) of (error / scatter)<sup>2</sup>, the scatter being how far a correct model may lie from the lab given that specimens differ; a correct model scores about 1. Runs on the baseline's specimen are corrected to the mean over the model's specimens by that specimen's offset from it where a probe run shows they stay on its trajectory (here: {}; the curves below are drawn as simulated, uncorrected). Noise floor {:.3} (features: {}; specimen pairs: {}; measurement scatter {:.4}). Baseline misfit {:.3}, final {:.3}.</p>",
            if d.noise.objective.corrected { "corrected" } else { "not corrected, the rig drifts too far" },
            d.noise.floor,
            d.noise.objective.scatter.len(),
            d.noise.specimen_errors.len(),
            d.noise.measurement_noise,
            d.baseline_error,
            d.final_error
        )?;
        if let Some(line) = model_scatter_line(d) {
            write!(html, "<p>{}.</p>", escape(&line))?;
        }
    }
    // Curves: measured points against each model variant.
    for (k, measured_curve) in measured.curves().iter().enumerate() {
        let Some(m) = rig.main_curve(measured_curve) else { continue };
        let label = measured_curve.label();
        let mut lines =
            vec![("measured".to_string(), m.x.iter().cloned().zip(m.y.iter().cloned()).collect::<Vec<_>>())];
        // The measured curve is the zero line: each model keeps its colour.
        let span = m.x.first().zip(m.x.last()).map(|(&a, &b)| vec![(a, 0.0), (b, 0.0)]).unwrap_or_default();
        let mut residuals = vec![("measured".to_string(), span)];
        for (name, e) in models {
            let Some(sim) =
                e.curves.iter().find(|c| c.key().map(|key| key.value) == measured_curve.key().map(|key| key.value))
            else {
                continue;
            };
            let Some(s) = rig.main_curve(sim) else { continue };
            lines.push((name.to_string(), s.x.iter().cloned().zip(s.y.iter().cloned()).collect()));
            let residual: Vec<(f64, f64)> =
                m.x.iter()
                    .zip(&m.y)
                    .filter_map(|(&x, &y)| crate::compare::align::interpolate(&s.x, &s.y, x).map(|v| (x, v - y)))
                    .collect();
            residuals.push((format!("{name} - measured"), residual));
        }
        let x_label = rig.independent().axis_label();
        write!(
            html,
            "<h2>{}</h2><div class=\"charts\">",
            escape(&format!("Curve {}", if label.is_empty() { (k + 1).to_string() } else { label.clone() }))
        )?;
        html.push_str(&svg(&format!("{} {}", m.column, label), &x_label, &m.column, &lines)?);
        html.push_str(&svg("Residual (model - measured)", &x_label, &m.column, &residuals)?);
        html.push_str("</div>");
        for (name, e) in models {
            if let Some(c) = e.comparison.curves.iter().find(|c| c.key == measured_curve.key().map(|key| key.value)) {
                write!(
                    html,
                    "<h3>{} — NRMSE {:.3}</h3><table><tr><th>phase</th><th>model</th><th>measured</th><th>error</th></tr>",
                    escape(name),
                    c.main.nrmse.unwrap_or(0.0)
                )?;
                for p in &c.phases {
                    let fraction = p.error.percent.unwrap_or(0.0) / 100.0;
                    let class = if fraction.abs() >= FAILING { " class=\"failing\"" } else { "" };
                    write!(
                        html,
                        "<tr{class}><td>{}</td><td>{:.4} {}</td><td>{:.4} {}</td><td>{}</td></tr>",
                        escape(&p.phase),
                        p.error.simulated,
                        escape(&p.unit),
                        p.error.measured,
                        escape(&p.unit),
                        escape(&p.words)
                    )?;
                }
                html.push_str("</table>");
            }
        }
    }
    if let Some(d) = diagnosis {
        for (k, round) in d.rounds.iter().enumerate() {
            write!(html, "<h2>Round {}: effects ranked (misfit before {:.3})</h2>", k + 1, round.baseline_error)?;
            write!(html, "<p>Where it fails: {}</p>", escape(&round.where_it_fails))?;
            html.push_str(&ranking_table(&round.ranking)?);
        }
        if !d.refits.is_empty() {
            html.push_str("<h2>Refits, each effect with the other applied effects on</h2>");
            html.push_str(&ranking_table(&d.refits)?);
        }
    }
    if !history.is_empty() {
        html.push_str("<h2>Error history</h2>");
        let points: Vec<(f64, f64)> = history.iter().enumerate().map(|(k, e)| (k as f64, e.error)).collect();
        html.push_str(&svg("Headline error", "entry", "error", &[("error".to_string(), points)])?);
        html.push_str("<table><tr><th>#</th><th>step</th><th>model</th><th>error</th></tr>");
        for (k, e) in history.iter().enumerate() {
            write!(
                html,
                "<tr><td>{k}</td><td>{}</td><td>{}</td><td>{:.4}</td></tr>",
                escape(&e.step),
                escape(&e.model),
                e.error
            )?;
        }
        html.push_str("</table>");
    }
    html.push_str("</body></html>");
    std::fs::write(path, html)?;
    Ok(())
}

fn ranking_table(rows: &[EffectResult]) -> anyhow::Result<String> {
    let mut html = String::from(
        "<table><tr><th>effect</th><th>best strength</th><th>consistent with the data</th><th>off</th><th>misfit</th><th>reduction</th><th>verdict</th><th>signature</th></tr>",
    );
    for r in rows {
        let class = if r.supported { " class=\"supported\"" } else { "" };
        write!(
            html,
            "<tr{class}><td>{}</td><td>{:.4} {}</td><td>{:.4} to {:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:+.4}</td><td>{}</td><td>{}</td></tr>",
            escape(&r.name),
            r.best,
            escape(&r.unit),
            r.interval.0,
            r.interval.1,
            r.off,
            r.error,
            r.reduction,
            escape(&r.verdict),
            escape(&r.signature)
        )?;
    }
    html.push_str("</table>");
    Ok(html)
}

/// A chart as inline SVG.
fn svg(title: &str, x: &str, y: &str, series: &[(String, Vec<(f64, f64)>)]) -> anyhow::Result<String> {
    let file = std::env::temp_dir().join(format!(
        "ballast_chart_{}_{}.svg",
        std::process::id(),
        CHARTS.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    plot::line_chart(&file, title, x, y, series)?;
    let text = std::fs::read_to_string(&file)?;
    std::fs::remove_file(&file).ok();
    Ok(format!("<figure>{text}</figure>"))
}

static CHARTS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;margin:0.5em 0}\
td,th{border:1px solid #bbb;padding:3px 8px;font-size:13px;text-align:left}.failing td{background:#fdd}\
.supported td{background:#dfd}.verdict{font-size:18px;font-weight:bold}.charts{display:flex;flex-wrap:wrap;gap:1em}\
figure{margin:0}svg{max-width:640px;height:auto}";

/// The comparison in the terminal.
pub fn comparison_text(comparison: &Comparison) -> String {
    comparison.to_text()
}

/// How the scatter of runs on specimens of their own was re-estimated under
/// a fitted model, in words (None where it was not).
fn model_scatter_line(d: &Diagnosis) -> Option<String> {
    let m = d.noise.model_specimens.as_ref()?;
    Some(format!(
        "{} prepares specimens of its own: the scatter of such runs was re-estimated from {} of them ({} pairs, kept where the baseline's is larger)",
        m.effect,
        m.specimens,
        m.specimen_errors.len()
    ))
}

/// The diagnosis in the terminal.
pub fn diagnosis_text(d: &Diagnosis) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "baseline misfit {:.3}; noise floor {:.3} (feature scatter {:?}, measurement scatter {:.4})",
        d.baseline_error, d.noise.floor, d.noise.objective.scatter, d.noise.measurement_noise
    );
    let _ = writeln!(
        out,
        "what-if drift on the baseline's specimen: {} ({})",
        d.noise.objective.drift.map_or("not probed".to_string(), |r| format!("{r:.3} of the specimen variance")),
        if d.noise.objective.corrected {
            "runs on it are corrected to the specimens' mean"
        } else {
            "too large to correct by: runs are taken as they are"
        }
    );
    if let Some(line) = model_scatter_line(d) {
        let _ = writeln!(out, "{line}");
    }
    for (k, round) in d.rounds.iter().enumerate() {
        let _ = writeln!(
            out,
            "round {} (misfit {:.3}): where it fails: {}",
            k + 1,
            round.baseline_error,
            round.where_it_fails
        );
        for r in &round.ranking {
            let _ = writeln!(
                out,
                "  {:<24} best {:>10.4} {:<12} ({:.4} to {:.4}) misfit {:.3} (reduction {:+.3}): {}",
                r.name, r.best, r.unit, r.interval.0, r.interval.1, r.error, r.reduction, r.verdict
            );
        }
    }
    if !d.refits.is_empty() {
        let _ = writeln!(out, "refits, each with the other applied effects on:");
    }
    for r in &d.refits {
        let _ = writeln!(
            out,
            "  {:<24} best {:>10.4} {:<12} ({:.4} to {:.4}) misfit {:.3}: {}",
            r.name, r.best, r.unit, r.interval.0, r.interval.1, r.error, r.verdict
        );
    }
    let _ = writeln!(out, "{}", d.verdict);
    out
}
