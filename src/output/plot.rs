//! Line charts of a run's main curves (stress-strain, settlement-cycles) as
//! SVG: readable in any browser and diff-able as text, with no font or
//! raster library to install.

use anyhow::Context;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

const SIZE: (u32, u32) = (900, 600);

/// Tableau 10: distinct in hue and lightness, readable on white.
const PALETTE: [RGBColor; 10] = [
    RGBColor(0x4e, 0x79, 0xa7),
    RGBColor(0xf2, 0x8e, 0x2b),
    RGBColor(0xe1, 0x57, 0x59),
    RGBColor(0x76, 0xb7, 0xb2),
    RGBColor(0x59, 0xa1, 0x4f),
    RGBColor(0xed, 0xc9, 0x48),
    RGBColor(0xb0, 0x7a, 0xa1),
    RGBColor(0xff, 0x9d, 0xa7),
    RGBColor(0x9c, 0x75, 0x5f),
    RGBColor(0xba, 0xb0, 0xac),
];

/// Writes an SVG chart of `series` (legend name, (x, y) points), one colour
/// each. Labels should carry the unit (`Channel::axis_label`: `shear_strain
/// (%)`). Ranges fit the data with a 5 % margin. Non-finite points are
/// skipped and break the line, so a gap shows where data is missing; a point
/// with no finite neighbour is drawn as a dot. Empty series, or no series,
/// give an empty frame.
pub fn line_chart(
    path: impl AsRef<Path>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    let path = path.as_ref();
    draw(path, title, x_label, y_label, series).with_context(|| format!("drawing chart {}", path.display()))
}

/// More than three decades of positive abscissae (cycles 1 to 5e5 of a
/// long cyclic test) are drawn on a log axis, as the labs plot them: on a
/// linear one the first hundred cycles, where a model's run lies, are a
/// vertical line at the origin. The log axis's span, or None for a linear one.
fn log_x_span(xs: impl Iterator<Item = f64>) -> Option<Range<f64>> {
    let (low, high) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), v| (low.min(v), high.max(v)));
    (low > 0.0 && high / low > 1e3).then(|| low / 1.2..high * 1.2)
}

fn draw(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    let points = || series.iter().flat_map(|(_, p)| p).filter(|p| is_finite(p));
    let y_range = axis_range(points().map(|p| p.1));
    match log_x_span(points().map(|p| p.0)) {
        Some(span) => {
            let x_label = format!("{x_label} (log scale)");
            draw_on(path, title, &x_label, y_label, series, span.log_scale(), y_range)
        }
        None => draw_on(path, title, x_label, y_label, series, axis_range(points().map(|p| p.0)), y_range),
    }
}

fn draw_on<X>(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    x_range: X,
    y_range: Range<f64>,
) -> anyhow::Result<()>
where
    X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range, y_range)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.03))
        .draw()?;
    for (k, (name, points)) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let runs: Vec<&[(f64, f64)]> = points.split(|p| !is_finite(p)).filter(|run| !run.is_empty()).collect();
        chart
            .draw_series(
                runs.iter()
                    .filter(|run| run.len() > 1)
                    .map(|run| PathElement::new(run.to_vec(), colour.stroke_width(2))),
            )?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        chart
            .draw_series(runs.iter().filter(|run| run.len() == 1).map(|run| Circle::new(run[0], 3, colour.filled())))?;
    }
    if !series.is_empty() {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn is_finite(p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// The values' span widened by 5 % each side; a single value gets +-10 % of
/// itself (+-1 about 0), and no value at all 0..1.
fn axis_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), v| (low.min(v), high.max(v)));
    if low > high {
        return 0.0..1.0;
    }
    let margin = if high > low {
        // Scaled before subtracting: high - low may overflow.
        0.05 * high - 0.05 * low
    } else if low != 0.0 {
        0.1 * low.abs()
    } else {
        1.0
    };
    (low - margin).max(f64::MIN)..(high + margin).min(f64::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(name: &str, series: &[(String, Vec<(f64, f64)>)]) -> String {
        let path = std::env::temp_dir().join(format!("ballast_{name}_{}.svg", std::process::id()));
        line_chart(&path, "Shear box", "shear strain (%)", "shear stress (kPa)", series).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        svg
    }

    #[test]
    fn chart_has_title_labels_legend_and_lines() {
        let curve = (0..20).map(|i| (i as f64, (i as f64).sqrt())).collect();
        let gappy = vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0), (3.0, 3.5), (f64::INFINITY, 0.0)];
        let svg = chart("chart", &[("simulated".into(), curve), ("measured".into(), gappy)]);
        for text in ["Shear box", "shear strain (%)", "shear stress (kPa)", "simulated", "measured"] {
            assert!(svg.contains(text), "no '{text}' in the chart");
        }
        assert!(svg.contains("<polyline"));
        assert!(svg.contains("<circle"), "the isolated point (0, 1) is drawn as a dot");
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }

    /// Cycles 1 to 5e5 (a long cyclic test against a model's first 25) go
    /// on a log axis, labelled so; a curve from 0, or of under three
    /// decades, stays linear.
    #[test]
    fn long_positive_abscissae_get_a_log_axis() {
        let lab = (0..=57).map(|k| (10f64.powf(k as f64 / 10.0), k as f64)).collect();
        let model = (1..=25).map(|n| (n as f64, n as f64)).collect();
        let svg = chart("log", &[("measured".into(), lab), ("model".into(), model)]);
        assert!(svg.contains("shear strain (%) (log scale)"), "no log axis label");
        let from_zero = (0..=1000).map(|n| (n as f64, 1.0)).collect();
        assert!(!chart("linear", &[("run".into(), from_zero)]).contains("log scale"));
        assert!(log_x_span([1.0, 999.0].into_iter()).is_none());
        assert!(log_x_span([1.0, 1001.0].into_iter()).is_some());
    }

    #[test]
    fn degenerate_series_do_not_panic() {
        for series in [
            vec![],
            vec![("empty".to_string(), vec![])],
            vec![("one point".to_string(), vec![(2.0, 5.0)])],
            vec![("zero".to_string(), vec![(0.0, 0.0), (0.0, 0.0)])],
            vec![("all NaN".to_string(), vec![(f64::NAN, 1.0), (1.0, f64::NAN)])],
        ] {
            assert!(chart("degenerate", &series).contains("Shear box"));
        }
    }

    #[test]
    fn ranges_have_margins() {
        assert_eq!(axis_range([0.0, 10.0].into_iter()), -0.5..10.5);
        assert_eq!(axis_range([2.0].into_iter()), 1.8..2.2);
        assert_eq!(axis_range([0.0].into_iter()), -1.0..1.0);
        assert_eq!(axis_range(std::iter::empty()), 0.0..1.0);
        let huge = axis_range([f64::MIN, f64::MAX].into_iter());
        assert!(huge.start.is_finite() && huge.end.is_finite());
    }
}
