//! Whole comparisons per rig on synthetic curves: simulated curves that are
//! scaled or shifted versions of the measured ones must give the scale as
//! peak, phase, Mohr–Coulomb and LRF3.5 errors, with the right words, and a
//! headline error that follows its stated formula.

use crate::util::{comparable_rig, scratch};
use ballast::compare::report::PHASE_WEIGHT;
use ballast::compare::{Comparison, Curve, MeasuredData, compare};
use ballast::output::{Channel, SeriesWriter};
use std::fs;
use std::path::PathBuf;

/// tau = tau_peak (x / x_peak) e^(1 - x / x_peak).
fn shear(tau_peak: f64, x_peak: f64, x: f64) -> f64 {
    tau_peak * (x / x_peak) * (1.0 - x / x_peak).exp()
}

/// Dilation rising to 3 mm.
fn dilation(x: f64) -> f64 {
    3.0 * (1.0 - (-x / 10.0).exp())
}

fn grid(to: f64, step: f64) -> Vec<f64> {
    (0..=(to / step).round() as usize).map(|k| k as f64 * step).collect()
}

/// A direct shear curve to 40 mm peaking at 5 mm, keyed by its normal stress.
fn shear_curve(source: &str, sigma: f64, tau_peak: f64, dilation_scale: f64) -> Curve {
    let x = grid(40.0, 0.25);
    Curve::new(
        source,
        vec![
            (Channel::new("shear_stress", "kPa"), x.iter().map(|&x| shear(tau_peak, 5.0, x)).collect()),
            (Channel::new("vertical_displacement", "mm"), x.iter().map(|&x| dilation_scale * dilation(x)).collect()),
            (Channel::new("shear_displacement", "mm"), x),
        ],
    )
    .with_key(Channel::new("target_normal_stress", "kPa"), sigma)
}

fn words(comparison: &Comparison, curve: usize) -> Vec<&str> {
    comparison.curves[curve].phases.iter().map(|p| p.words.as_str()).collect()
}

/// Simulated shear curves that are the measured ones scaled (0.82 and 1.25,
/// dilation 0.6 and 1.1) give those scales as every phase's error, in words
/// ("18 % low") and numbers: the phases are linear fits, which a scaled curve
/// scales exactly, so 1e-9 is rounding. The headline's worst peak error is
/// 25 %. The measured peak lies within a sample spacing (0.25 mm) of the true
/// 5 mm, as a parabola fitted over a window of a skewed curve does.
#[test]
fn direct_shear_phases_say_how_much_and_which_way() {
    let measured = MeasuredData::from_curves(
        "lab.csv",
        comparable_rig("direct_shear"),
        vec![shear_curve("lab.csv", 100.0, 100.0, 1.0), shear_curve("lab.csv", 200.0, 180.0, 1.0)],
    )
    .unwrap();
    let simulated = [shear_curve("run100", 100.0, 82.0, 0.6), shear_curve("run200", 200.0, 225.0, 1.1)];
    let comparison = compare(comparable_rig("direct_shear"), &simulated, &measured).unwrap();
    assert_eq!(
        comparison.curves[0].summary,
        "at 100 kPa: pre-peak stiffness 18 % low; peak shear stress 18 % low; \
         post-peak shear stress 18 % low; dilation 40 % low"
    );
    assert_eq!(
        words(&comparison, 1),
        [
            "pre-peak stiffness 25 % high",
            "peak shear stress 25 % high",
            "post-peak shear stress 25 % high",
            "dilation 10 % high",
        ]
    );
    let curve = &comparison.curves[0];
    assert!((curve.peak.error.percent.unwrap() + 18.0).abs() < 1e-9);
    // The peak is a parabola fitted over a window (6 % of the span either
    // side) of this skewed curve, so it lies within a sample spacing of 5 mm.
    assert!((curve.peak.measured.at - 5.0).abs() < 0.25, "{:?}", curve.peak);
    assert!((curve.normal_stress.unwrap().measured - 100.0).abs() < 1e-12);
    assert_eq!(curve.coverage.fraction, 1.0);
    let dilation_fit = &curve.channels[0];
    assert_eq!(dilation_fit.column, "vertical_displacement_mm");
    assert!(dilation_fit.mean_error < 0.0);
    assert_eq!(comparison.headline.worst_peak_error_percent.map(f64::round), Some(25.0));
}

/// Runs read back from series files, one per normal stress, against one
/// measured file of three curves: the Mohr-Coulomb fits return the lines the
/// peaks were built on (40 deg and 10 kPa measured, 35 deg and 5 kPa
/// simulated) to 0.05 deg and 0.05 kPa, the bias of the fitted peaks (see the
/// comment in the body), and the report prints them. With two runs of three,
/// the third curve is listed as not simulated and the lines have two points.
#[test]
fn mohr_coulomb_errors_from_runs_read_as_files() {
    let dir = scratch("compare_mohr_coulomb");
    let x = grid(40.0, 0.25);
    let columns = |with_sigma: bool| {
        let mut channels = vec![
            Channel::new("target_normal_stress", "kPa"),
            Channel::new("shear_displacement", "mm"),
            Channel::new("shear_stress", "kPa"),
        ];
        if with_sigma {
            channels.push(Channel::new("normal_stress", "kPa"));
        }
        channels
    };
    let line = |phi: f64, c: f64, sigma: f64| c + sigma * phi.to_radians().tan();
    // Measured: one file of three curves, with a normal stress channel.
    let lab = dir.join("lab.csv");
    let mut writer = SeriesWriter::create(&lab, columns(true)).unwrap();
    for sigma in [100.0, 200.0, 350.0] {
        for &x in &x {
            writer.write_row(&[sigma, x, shear(line(40.0, 10.0, sigma), 5.0, x), sigma]).unwrap();
        }
    }
    drop(writer);
    // Simulated: one run per normal stress, keyed by its constant target column.
    let runs: Vec<PathBuf> = [100.0, 200.0, 350.0]
        .iter()
        .map(|&sigma| {
            let path = dir.join(format!("run{sigma}.csv"));
            let mut writer = SeriesWriter::create(&path, columns(false)).unwrap();
            for &x in &x {
                writer.write_row(&[sigma, x, shear(line(35.0, 5.0, sigma), 5.0, x)]).unwrap();
            }
            path
        })
        .collect();
    let measured = MeasuredData::read(&lab, comparable_rig("direct_shear"), None).unwrap();
    let simulated: Vec<Curve> = runs
        .iter()
        .flat_map(|run| MeasuredData::read(run, comparable_rig("direct_shear"), None).unwrap().curves().to_vec())
        .collect();
    fs::remove_dir_all(&dir).unwrap();

    let comparison = compare(comparable_rig("direct_shear"), &simulated, &measured).unwrap();
    let mc = comparison.mohr_coulomb.as_ref().unwrap();
    // Peaks are parabolas fitted over a window of the skewed curve: 0.05 %
    // below the true peak here (measured), the same fraction at every
    // stress, so the angles come within 0.05 deg and the cohesions within
    // 0.05 kPa of the exact lines.
    assert!((mc.measured.friction_angle_deg - 40.0).abs() < 0.05, "{mc:?}");
    assert!((mc.measured.cohesion_kpa - 10.0).abs() < 0.05, "{mc:?}");
    assert!((mc.friction_angle_error_deg + 5.0).abs() < 0.05, "{mc:?}");
    assert!((mc.cohesion_error_kpa + 5.0).abs() < 0.05, "{mc:?}");
    assert_eq!(mc.simulated.points, 3);
    let text = comparison.to_text();
    assert!(text.contains("friction angle 34.98 deg vs 39.98 measured (-5.00 deg)"), "{text}");
    assert!(text.contains("cohesion 5.00 kPa vs 9.99 measured (-5.00 kPa)"), "{text}");

    // Two runs of three: the third curve is listed, the line has two points.
    let partial = compare(comparable_rig("direct_shear"), &simulated[..2], &measured).unwrap();
    assert_eq!(partial.unmatched_measured, ["350 kPa"]);
    assert_eq!(partial.mohr_coulomb.as_ref().unwrap().measured.points, 2);
    assert!(partial.to_text().contains("not simulated: 350 kPa"));
}

/// The headline error is the mean over curves of NRMSE plus PHASE_WEIGHT
/// times the mean absolute phase error: recomputed here from the report's
/// parts to 1e-12 (the same arithmetic). The JSON carries it, and a perfect
/// model gives 0 with every phase "within 0.5 %".
#[test]
fn the_headline_follows_its_formula_and_is_zero_for_a_perfect_model() {
    let measured = MeasuredData::from_curves(
        "lab.csv",
        comparable_rig("direct_shear"),
        vec![shear_curve("lab.csv", 100.0, 100.0, 1.0), shear_curve("lab.csv", 200.0, 180.0, 1.0)],
    )
    .unwrap();
    let simulated = [shear_curve("a", 100.0, 90.0, 0.5), shear_curve("b", 200.0, 200.0, 1.2)];
    let comparison = compare(comparable_rig("direct_shear"), &simulated, &measured).unwrap();
    let n = comparison.curves.len() as f64;
    let expected: f64 = comparison
        .curves
        .iter()
        .map(|c| {
            let phases: Vec<f64> = c.phases.iter().map(|p| p.error.percent.unwrap().abs() / 100.0).collect();
            c.main.nrmse.unwrap() + PHASE_WEIGHT * phases.iter().sum::<f64>() / phases.len() as f64
        })
        .sum::<f64>()
        / n;
    assert!((comparison.headline_error() - expected).abs() < 1e-12);
    assert!(comparison.headline_error() > 0.05);

    let json = serde_json::to_value(&comparison).unwrap();
    assert_eq!(json["rig"], "direct_shear");
    assert_eq!(json["headline"]["error"].as_f64(), Some(comparison.headline_error()));
    assert_eq!(json["curves"][1]["phases"][3]["words"], "dilation 20 % high");

    let perfect = compare(comparable_rig("direct_shear"), measured.curves(), &measured).unwrap();
    assert_eq!(perfect.headline_error(), 0.0);
    assert!(words(&perfect, 0).iter().all(|w| w.ends_with("within 0.5 %")));
}

/// A push curve F = f_max (1 - e^(-x / 0.8)) to `to` mm.
fn push_curve(source: &str, f_max: f64, to: f64) -> Curve {
    let x = grid(to, 0.01);
    Curve::new(
        source,
        vec![
            (Channel::new("lateral_force", "kN"), x.iter().map(|&x| f_max * (1.0 - (-x / 0.8).exp())).collect()),
            (Channel::new("lateral_displacement", "mm"), x),
        ],
    )
}

/// A push curve 10 % below the measured one gives -10 % on LRF3.5 (to 1e-9,
/// rounding) and on every phase; the measured LRF3.5 matches the closed form
/// to 1e-4, a margin over the trapezoid rule's error at 0.01 mm steps (about
/// 4e-6). A model that stops at 2 mm covers half the range and has no LRF3.5
/// and no late phase.
#[test]
fn push_test_lrf35_and_phases() {
    let measured =
        MeasuredData::from_curves("stpt.csv", comparable_rig("push_test"), vec![push_curve("stpt.csv", 20.0, 4.0)])
            .unwrap();
    let comparison = compare(comparable_rig("push_test"), &[push_curve("run", 18.0, 4.0)], &measured).unwrap();
    let curve = &comparison.curves[0];
    let lrf = curve.lrf35.unwrap();
    let exact = 20.0 * (3.5 - 0.8 * (1.0 - (-3.5f64 / 0.8).exp()));
    assert!((lrf.measured - exact).abs() < 1e-4 * exact);
    assert!((lrf.percent.unwrap() + 10.0).abs() < 1e-9);
    assert_eq!(curve.summary, "initial stiffness 10 % low; force up to 1 mm 10 % low; force from 1 to 3.5 mm 10 % low");

    // A model that stops at 2 mm: half the range, no LRF3.5, no late phase.
    let short = compare(comparable_rig("push_test"), &[push_curve("run", 22.0, 2.0)], &measured).unwrap();
    let curve = &short.curves[0];
    assert!((curve.coverage.fraction - 0.5).abs() < 1e-12);
    assert_eq!(curve.lrf35, None);
    assert_eq!(words(&short, 0), ["initial stiffness 10 % high", "force up to 1 mm 10 % high"]);
    assert!(short.to_text().contains("the model covers 50 % of the measured range: 0 to 2 of 0 to 4"));
}

/// A trace of 20 samples a cycle (10 + 2 log10 N, plus an elastic part that
/// vanishes at whole cycles) against lab data of one row a cycle (5 + 4
/// log10 N): the main curve is the trace at whole cycles (100 points), the
/// phases say "33 % high" by cycle 10 and "50 % low" on the long-term rate,
/// and the rates are 2 and 4 mm per decade. Both curves are exact lines in
/// log N at whole cycles, where the trace has samples, so 1e-6 and 1e-9 are
/// margins for rounding.
#[test]
fn cyclic_box_first_cycles_and_long_term_rate() {
    // Lab data: permanent settlement once per cycle, 5 + 4 log10 N mm.
    let cycles: Vec<f64> = (1..=100).map(f64::from).collect();
    let lab = Curve::new(
        "box.csv",
        vec![
            (Channel::dimensionless("cycle"), cycles.clone()),
            (Channel::new("permanent_settlement", "mm"), cycles.iter().map(|n| 5.0 + 4.0 * n.log10()).collect()),
        ],
    );
    let measured = MeasuredData::from_curves("box.csv", comparable_rig("cyclic_box"), vec![lab]).unwrap();
    // Model: a trace of 20 samples a cycle, 10 + 2 log10 N at each cycle's
    // end plus an elastic part that vanishes there.
    let cycle: Vec<f64> = (0..=1980).map(|k| 1.0 + k as f64 / 20.0).collect();
    let settlement = cycle.iter().map(|c| 10.0 + 2.0 * c.log10() + 0.5 * (std::f64::consts::PI * c).sin().powi(2));
    let run = Curve::new(
        "run",
        vec![
            (Channel::new("time", "s"), cycle.iter().map(|c| 0.09 * c).collect()),
            (Channel::new("settlement", "mm"), settlement.collect()),
            (Channel::dimensionless("cycle"), cycle),
        ],
    );
    let comparison = compare(comparable_rig("cyclic_box"), &[run], &measured).unwrap();
    let curve = &comparison.curves[0];
    assert_eq!(curve.main.column, "permanent_settlement_mm");
    assert_eq!(curve.main.points, 100);
    // 12 mm against 9 mm by cycle 10; 2 against 4 mm per decade late on.
    assert_eq!(words(&comparison, 0), ["settlement by cycle 10 33 % high", "long-term settlement rate 50 % low"]);
    let rate = &curve.phases[1].error;
    assert!((rate.simulated - 2.0).abs() < 1e-6 && (rate.measured - 4.0).abs() < 1e-9, "{rate:?}");
    let spans: Vec<(u64, u64)> = curve.cycle_ranges.iter().map(|r| (r.from_cycle, r.to_cycle)).collect();
    assert_eq!(spans, [(1, 10), (11, 100)]);
    assert!(curve.cycle_ranges.iter().all(|r| r.settlement.difference > 0.0));
}
