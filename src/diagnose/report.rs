//! The report: one self-contained HTML page (charts inlined as SVG, no
//! external resources) with measured against model curves, the residuals
//! and the failing phases, the effect ranking and the error history; the
//! same facts in the terminal text.

use super::evaluate::Evaluation;
use super::history::Entry;
use super::{Diagnosis, EffectResult, Predictions};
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
        for words in contests(d).into_iter().chain(refined_strengths(d)) {
            write!(html, "<p>{}</p>", escape(&words))?;
        }
        html.push_str(&method_paragraph(d));
        if let Some(p) = &d.predictions {
            html.push_str(&prediction_charts(rig, p)?);
        }
    } else {
        html.push_str(&raw_charts(rig, measured, models)?);
    }
    for (name, e) in models {
        for c in &e.comparison.curves {
            html.push_str(&phase_table(name, c)?);
        }
    }
    if let Some(d) = diagnosis {
        for (k, round) in d.rounds.iter().enumerate() {
            write!(
                html,
                "<h2>Round {}: effects ranked (misfit before {:.3}; support thresholds at a {:.0} % false-positive rate, set on {} null labs, each counted once over its {} noise draws; family-wise p {:.3})</h2>",
                k + 1,
                round.baseline_error,
                100.0 * round.calibration.alpha,
                round.calibration.null_specimens,
                round.calibration.null_cases / round.calibration.null_specimens.max(1),
                round.family_p
            )?;
            write!(html, "<p>Where it fails: {}</p>", escape(&round.where_it_fails))?;
            html.push_str(&ranking_table(&round.ranking)?);
        }
        if !d.refits.is_empty() {
            html.push_str("<h2>Refits, each effect with the other applied effects on</h2>");
            html.push_str(&ranking_table(&d.refits)?);
        }
        html.push_str(&limits_table(d)?);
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

/// Each round's contest run on the contenders' own runs, in words, where
/// the verdict does not already say it (an undecided one without a winner).
fn contests(d: &Diagnosis) -> Vec<String> {
    d.rounds
        .iter()
        .filter_map(|r| r.contest.as_ref().filter(|c| c.chosen.is_some() || r.winner.is_some()))
        .map(|c| c.words(d.floor))
        .collect()
}

/// For each applied effect whose strength was refined on its own runs, how:
/// the fitted strength's misfit, the others tried and which was kept.
fn refined_strengths(d: &Diagnosis) -> Vec<String> {
    d.applied
        .iter()
        .filter(|a| a.tried.len() > 1)
        .map(|a| {
            let fitted = &a.tried[0];
            let others: Vec<String> = a.tried[1..]
                .iter()
                .map(|t| format!("{:.4} ({:.3}; {:.3} with the round's covariance)", t.strength, t.misfit, t.common_misfit))
                .collect();
            format!(
                "{}: fitted at {:.4} {} between tried strengths, whose runs left the misfit {:.3} ({:.3} with the round's \
                 covariance), above the floor {:.3}; also run at {}; applied at {:.4}, the best with the round's covariance.",
                a.name,
                fitted.strength,
                a.unit,
                fitted.misfit,
                fitted.common_misfit,
                d.floor,
                others.join(", "),
                a.strength
            )
        })
        .collect()
}

/// How the verdict was reached, in one paragraph.
fn method_paragraph(d: &Diagnosis) -> String {
    let s = &d.scatter;
    let c = d.rounds.first().map(|r| &r.calibration);
    format!(
        "<p>Misfit = chi<sup>2</sup> / F over F = {} windowed features (phases and the curves at points of their range), \
         with their covariance: the scatter of {} model specimens (shrunk towards {:?} by {:.1}, the weight that predicts a left-out specimen best), how far a what-if run drifts \
         from the baseline's specimen ({}), {} lab repeat(s) and the measurement noise read off the lab curves \
         (standard deviation {}). The model's prediction is its specimens' mean; the curves below are that mean \
         (band: one standard deviation of single specimens) and, with effects on, the applied run moved to the mean \
         by the baseline specimen's offset. A correct model's misfit stays below the floor {:.3} in 99 % of {} null \
         cases; an effect is supported where its support (the fall of chi<sup>2</sup> to its best strength, with the \
         feature that matters most left out) exceeds its threshold, set at a {:.0} % false-positive rate. \
         Baseline misfit {:.3}, final {:.3}; main-curve NRMSE {}. Runs: {} made, {} found in the cache.</p>",
        s.features.len(),
        s.specimens,
        s.shrinkage.target,
        s.shrinkage.lambda,
        s.drift.map_or("not probed".to_string(), |r| format!("{r:.3} of the specimen variance")),
        s.lab_repeats,
        s.measurement_noise.main.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", "),
        d.floor,
        c.map_or(0, |c| c.null_cases),
        100.0 * c.map_or(0.05, |c| c.alpha),
        d.baseline_error,
        d.final_error,
        if d.applied.is_empty() {
            format!("{:.3}", d.nrmse.0)
        } else {
            format!("{:.3} without the applied effects, {:.3} with them", d.nrmse.0, d.nrmse.1)
        },
        d.runs.made,
        d.runs.reused
    )
}

/// Measured against the model's prediction, curve key by curve key.
fn prediction_charts(rig: RigKind, p: &Predictions) -> anyhow::Result<String> {
    let mut html = String::new();
    let x_label = rig.independent().axis_label();
    for b in 0..p.x.len() {
        let x = &p.x[b];
        let line = |y: &[f64]| x.iter().cloned().zip(y.iter().cloned()).collect::<Vec<_>>();
        let mean = &p.baseline.blocks[b].y;
        let band = |sign: f64| mean.iter().zip(&p.baseline_sd[b]).map(|(m, s)| m + sign * s).collect::<Vec<_>>();
        let mut lines = vec![
            ("measured".to_string(), line(&p.lab.blocks[b].y)),
            ("model (specimens' mean)".to_string(), line(mean)),
            ("mean + 1 sd".to_string(), line(&band(1.0))),
            ("mean - 1 sd".to_string(), line(&band(-1.0))),
        ];
        let mut residuals = vec![("model - measured".to_string(), line(&diff(mean, &p.lab.blocks[b].y)))];
        if let Some(a) = &p.applied {
            lines.push(("with the applied effects".to_string(), line(&a.blocks[b].y)));
            residuals.push(("with effects - measured".to_string(), line(&diff(&a.blocks[b].y, &p.lab.blocks[b].y))));
        }
        let label = if p.labels[b].is_empty() { format!("Curve {}", b + 1) } else { format!("Curve {}", p.labels[b]) };
        write!(html, "<h2>{}</h2><div class=\"charts\">", escape(&label))?;
        html.push_str(&svg(&format!("{} {}", p.columns[b], p.labels[b]), &x_label, &p.columns[b], &lines)?);
        html.push_str(&svg("Residual (model - measured)", &x_label, &p.columns[b], &residuals)?);
        html.push_str("</div>");
    }
    Ok(html)
}

fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// Measured points against each run as simulated (`compare`).
fn raw_charts(rig: RigKind, measured: &MeasuredData, models: &[(&str, &Evaluation)]) -> anyhow::Result<String> {
    let mut html = String::new();
    for (k, measured_curve) in measured.curves().iter().enumerate() {
        let Some(m) = rig.main_curve(measured_curve) else { continue };
        let label = measured_curve.label();
        let mut lines =
            vec![("measured".to_string(), m.x.iter().cloned().zip(m.y.iter().cloned()).collect::<Vec<_>>())];
        let span = m.x.first().zip(m.x.last()).map(|(&a, &b)| vec![(a, 0.0), (b, 0.0)]).unwrap_or_default();
        let mut residuals = vec![("measured".to_string(), span)];
        for (name, e) in models {
            let key = measured_curve.key().map(|key| key.value);
            let Some(sim) = e.curves.iter().find(|c| c.key().map(|k| k.value) == key) else { continue };
            let Some(s) = rig.main_curve(sim) else { continue };
            lines.push((name.to_string(), s.x.iter().cloned().zip(s.y.iter().cloned()).collect()));
            let residual: Vec<(f64, f64)> =
                m.x.iter()
                    .zip(&m.y)
                    .filter_map(|(&x, &y)| crate::curve::interpolate(&s.x, &s.y, x).map(|v| (x, v - y)))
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
    }
    Ok(html)
}

/// One run's phase errors against one measured curve.
fn phase_table(name: &str, c: &crate::compare::CurveComparison) -> anyhow::Result<String> {
    let mut html = String::new();
    write!(
        html,
        "<h3>{} {} (as simulated) — NRMSE {:.3}</h3><table><tr><th>phase</th><th>model</th><th>measured</th><th>error</th></tr>",
        escape(name),
        escape(&c.label),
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
    Ok(html)
}

/// Each effect's detection limits, and the remedies tried.
fn limits_table(d: &Diagnosis) -> anyhow::Result<String> {
    let mut html = String::from(
        "<h2>What this rig can tell</h2><p>Detection limit: the smallest strength at which an effect is ranked first and supported in 90 % of simulated cases (the model's own specimens, measured with the lab's noise, shifted by what the effect does, its size varying between specimens as measured), as a fraction of its plausible range from its present value.</p><table><tr><th>effect</th><th>side</th><th>limit (fraction of range)</th><th>limit (strength)</th>",
    );
    for r in &d.limits_with_remedies {
        write!(html, "<th>with {}</th>", escape(&r.words))?;
    }
    html.push_str("</tr>");
    let fraction = |s: &crate::diagnose::power::SideLimit| {
        s.fraction.map_or(format!("beyond the range ({:.2})", s.reach), |f| format!("{:.3}", f.abs()))
    };
    for (k, p) in d.limits.iter().enumerate() {
        for (j, s) in p.sides.iter().enumerate() {
            write!(
                html,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td>",
                escape(&p.name),
                if s.direction > 0.0 { "above" } else { "below" },
                fraction(s),
                s.strength.map_or("-".to_string(), |v| format!("{v:.4} {}", escape(&p.unit)))
            )?;
            for r in &d.limits_with_remedies {
                write!(html, "<td>{}</td>", r.limits.get(k).and_then(|l| l.sides.get(j)).map_or("-".into(), fraction))?;
            }
            html.push_str("</tr>");
        }
    }
    html.push_str("</table>");
    if !d.remedies.is_empty() {
        html.push_str(
            "<h3>What would settle it</h3><table><tr><th>remedy</th><th>detection limit (fraction of range)</th></tr>",
        );
        for r in &d.remedies {
            write!(
                html,
                "<tr><td>{}</td><td>{}</td></tr>",
                escape(&r.words),
                r.fraction.map_or("not detected".to_string(), |f| format!("{:.3}", f.abs()))
            )?;
        }
        html.push_str("</table>");
    }
    Ok(html)
}

fn ranking_table(rows: &[EffectResult]) -> anyhow::Result<String> {
    let mut html = String::from(
        "<table><tr><th>effect</th><th>best strength</th><th>consistent with the data</th><th>off</th><th>misfit</th><th>reduction</th><th>support</th><th>threshold</th><th>p</th><th>verdict</th><th>trials</th><th>signature</th></tr>",
    );
    for r in rows {
        let class = if r.supported { " class=\"supported\"" } else { "" };
        write!(
            html,
            "<tr{class}><td>{}</td><td>{:.4} {}</td><td>{:.4} to {:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:+.4}</td><td>{:.2}</td><td>{:.2}</td><td>{:.3}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&r.name),
            r.best,
            escape(&r.unit),
            r.interval.0,
            r.interval.1,
            r.off,
            r.error,
            r.reduction,
            r.support,
            r.threshold,
            r.p_value,
            escape(&r.verdict),
            escape(&trials_words(r)),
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

/// The diagnosis in the terminal.
pub fn diagnosis_text(d: &Diagnosis) -> String {
    let mut out = String::new();
    let s = &d.scatter;
    let _ = writeln!(
        out,
        "baseline misfit {:.3}; floor {:.3}; {} features, {} specimens (shrinkage {:?}), drift {}, {} lab repeat(s), measurement noise {:?}",
        d.baseline_error,
        d.floor,
        s.features.len(),
        s.specimens,
        s.shrinkage,
        s.drift.map_or("not probed".to_string(), |r| format!("{r:.3}")),
        s.lab_repeats,
        s.measurement_noise.main
    );
    for (k, round) in d.rounds.iter().enumerate() {
        let _ = writeln!(
            out,
            "round {} (misfit {:.3}; {} null labs, false-positive rate {:.0} %, family-wise p {:.3}): where it fails: {}",
            k + 1,
            round.baseline_error,
            round.calibration.null_specimens,
            100.0 * round.calibration.alpha,
            round.family_p,
            round.where_it_fails
        );
        for r in &round.ranking {
            let _ = writeln!(out, "  {}", effect_line(r));
        }
    }
    if !d.refits.is_empty() {
        let _ = writeln!(out, "refits, each with the other applied effects on:");
    }
    for r in &d.refits {
        let _ = writeln!(out, "  {}", effect_line(r));
    }
    let limits: Vec<String> = d
        .limits
        .iter()
        .map(|p| {
            let sides: Vec<String> = p
                .sides
                .iter()
                .map(|s| s.fraction.map_or("beyond the range".to_string(), |f| format!("{:+.3}", f)))
                .collect();
            format!("{} {}", p.name, sides.join("/"))
        })
        .collect();
    let _ = writeln!(out, "detection limits (fraction of range): {}", limits.join(", "));
    let _ = writeln!(out, "runs: {} made, {} found in the cache", d.runs.made, d.runs.reused);
    for words in contests(d).into_iter().chain(refined_strengths(d)) {
        let _ = writeln!(out, "{words}");
    }
    let _ = writeln!(out, "{}", d.verdict);
    out
}

fn effect_line(r: &EffectResult) -> String {
    format!(
        "{:<24} best {:>10.4} {:<12} ({:.4} to {:.4}) misfit {:.3} (reduction {:+.3}, support {:.2} / {:.2}; {}): {}",
        r.name,
        r.best,
        r.unit,
        r.interval.0,
        r.interval.1,
        r.error,
        r.reduction,
        r.support,
        r.threshold,
        trials_words(r),
        r.verdict
    )
}

/// Where an effect's trials ran and how they predict, in words.
pub fn trials_words(r: &EffectResult) -> String {
    let on = match &r.trials_on {
        crate::diagnose::effect::TrialSpecimen::Baseline => "on the baseline's specimen (the preparation is unchanged)",
        crate::diagnose::effect::TrialSpecimen::Fresh => "each prepared under the effect",
        crate::diagnose::effect::TrialSpecimen::Shared(_) => "on one specimen prepared for them",
    };
    let how = match r.family {
        crate::diagnose::statistic::Family::Corrected { drift } => format!("corrected, drift {drift:.3}"),
        crate::diagnose::statistic::Family::Smoothed { factor, local } => {
            let fit = if local { "a local fit (the line bends)" } else { "a line" };
            format!("{fit} through the trials, variance {factor:.2}")
        }
        crate::diagnose::statistic::Family::AsIs => "taken as they are".to_string(),
    };
    format!("trials {on}, {how}, size spread {:.3}", r.spread)
}
