//! Metrics on synthetic curves with known answers: peak error and NRMSE of
//! scaled and offset curves, Mohr–Coulomb on exact lines, LRF3.5 of shapes
//! with an analytic area, alignment coverage and settlement per decade.

use ballast::compare::align::align;
use ballast::compare::metrics::{
    Difference, initial_stiffness, mean_error, mohr_coulomb, nrmse, peak, rmse, settlement_by_cycle_range,
};
use ballast::curve::{area, interpolate, lrf35};

/// Shear curve tau = tau_peak (x / x_peak) e^(1 - x / x_peak): zero at the
/// start, peak tau_peak at x_peak, softening after.
fn shear(tau_peak: f64, x_peak: f64, x: f64) -> f64 {
    tau_peak * (x / x_peak) * (1.0 - x / x_peak).exp()
}

fn grid(to: f64, step: f64) -> Vec<f64> {
    (0..=(to / step).round() as usize).map(|k| k as f64 * step).collect()
}

/// A curve scaled by 0.82 gives -18 % as peak and initial-stiffness error, an
/// RMSE of 0.18 rms(measured), that over the range 100 as NRMSE, and a
/// negative bias. Each figure is exact arithmetic on the same numbers, so the
/// tolerances (1e-12 to 1e-9) allow only for rounding.
#[test]
fn a_scaled_curve_gives_its_scale_as_peak_error_and_nrmse() {
    let x = grid(40.0, 0.25);
    let measured: Vec<f64> = x.iter().map(|&x| shear(100.0, 5.0, x)).collect();
    let simulated: Vec<f64> = measured.iter().map(|m| 0.82 * m).collect();
    let (ps, pm) = (peak(&x, &simulated).unwrap(), peak(&x, &measured).unwrap());
    assert_eq!(pm.at, 5.0);
    assert!((pm.value - 100.0).abs() < 1e-12);
    let error = Difference::relative(ps.value, pm.value);
    assert!((error.percent.unwrap() + 18.0).abs() < 1e-9);
    // sim - meas = -0.18 meas: the RMSE is 0.18 rms(meas), over a range of 100.
    let rms = (measured.iter().map(|m| m * m).sum::<f64>() / measured.len() as f64).sqrt();
    assert!((rmse(&simulated, &measured) - 0.18 * rms).abs() < 1e-9);
    assert!((nrmse(&simulated, &measured).unwrap() - 0.18 * rms / 100.0).abs() < 1e-12);
    assert!(mean_error(&simulated, &measured) < 0.0);
    // The initial secant scales with the curve.
    let stiffness =
        Difference::relative(initial_stiffness(&x, &simulated).unwrap(), initial_stiffness(&x, &measured).unwrap());
    assert!((stiffness.percent.unwrap() + 18.0).abs() < 1e-9);
}

/// A curve shifted by +7 gives a bias of 7 and an NRMSE of 7 over the range
/// 200, to 1e-12 (rounding); a flat measured curve has no NRMSE.
#[test]
fn an_offset_curve_gives_the_offset_as_bias_and_nrmse() {
    let x = grid(40.0, 0.5);
    let measured: Vec<f64> = x.iter().map(|&x| shear(200.0, 6.0, x)).collect();
    let simulated: Vec<f64> = measured.iter().map(|m| m + 7.0).collect();
    let range = 200.0 - 0.0;
    assert!((mean_error(&simulated, &measured) - 7.0).abs() < 1e-12);
    assert!((nrmse(&simulated, &measured).unwrap() - 7.0 / range).abs() < 1e-12);
    // A flat measured curve has no range to normalise by.
    assert_eq!(nrmse(&[1.0, 2.0], &[3.0, 3.0]), None);
}

/// The least-squares Mohr-Coulomb fit of three points on an exact line
/// tau = c + sigma tan(phi) returns phi and c to 1e-9 (rounding of the fit),
/// negative cohesion included; points at one normal stress give no line.
#[test]
fn mohr_coulomb_recovers_an_exact_line() {
    for (phi, c) in [(40.0f64, 10.0), (35.0, 0.0), (52.5, -3.0)] {
        let points: Vec<(f64, f64)> =
            [100.0, 200.0, 350.0].iter().map(|&sigma| (sigma, c + sigma * phi.to_radians().tan())).collect();
        let fit = mohr_coulomb(&points).unwrap();
        assert!((fit.friction_angle_deg - phi).abs() < 1e-9, "{fit:?}");
        assert!((fit.cohesion_kpa - c).abs() < 1e-9, "{fit:?}");
        assert_eq!(fit.points, 3);
    }
    // One normal stress does not make a line.
    assert_eq!(mohr_coulomb(&[(100.0, 80.0), (100.0, 90.0)]), None);
}

/// LRF3.5 is the trapezoid area to 3.5 mm: exact to rounding (1e-12) on a
/// piecewise-linear curve, with the end between samples interpolated. On
/// F = 20 (1 - e^(-x/0.8)) sampled every 1 um it matches the closed form to
/// 1e-5, a margin over the trapezoid rule's error there (about 4e-8). A push
/// that stops short of 3.5 mm has none.
#[test]
fn lrf35_is_the_area_to_3_5_mm() {
    // 10 kN/mm to 1 mm, then 10 kN: 5 + 2.5 x 10 = 30 kN mm; 3.5 mm falls
    // between samples and is interpolated.
    let x = [0.0, 0.5, 1.0, 2.0, 3.0, 4.0];
    let f = [0.0, 5.0, 10.0, 10.0, 10.0, 10.0];
    assert!((lrf35(&x, &f).unwrap() - 30.0).abs() < 1e-12);
    assert!((area(&x, &f, 0.25, 0.75).unwrap() - 2.5).abs() < 1e-12);

    // F = 20 (1 - e^(-x/0.8)): area 20 (3.5 - 0.8 (1 - e^(-3.5/0.8))).
    let x = grid(5.0, 0.001);
    let f: Vec<f64> = x.iter().map(|&x| 20.0 * (1.0 - (-x / 0.8).exp())).collect();
    let exact = 20.0 * (3.5 - 0.8 * (1.0 - (-3.5f64 / 0.8).exp()));
    assert!((lrf35(&x, &f).unwrap() - exact).abs() < 1e-5 * exact);

    // A push that stops short of 3.5 mm has no LRF3.5.
    assert_eq!(lrf35(&[0.0, 1.0, 3.0], &[0.0, 5.0, 8.0]), None);
}

/// Two curves align on the measured abscissae within their overlap (0 to 20
/// of the measured 0 to 40 mm), the simulation interpolated there, with
/// coverage 20.5 / 40. Lines interpolate exactly, so 1e-12 is rounding. At a
/// repeated abscissa interpolation takes the later point; curves that do not
/// overlap do not align.
#[test]
fn alignment_interpolates_over_the_overlap_and_reports_coverage() {
    let measured_x = grid(40.0, 1.0);
    let measured_y: Vec<f64> = measured_x.iter().map(|x| 2.0 * x).collect();
    // The model stops at 20.5 mm and samples differently.
    let simulated_x = grid(20.5, 0.5);
    let simulated_y: Vec<f64> = simulated_x.iter().map(|x| 2.0 * x + 1.0).collect();
    let aligned = align((&simulated_x, &simulated_y), (&measured_x, &measured_y)).unwrap();
    assert_eq!(aligned.x, grid(20.0, 1.0));
    assert!(aligned.simulated.iter().zip(&aligned.measured).all(|(s, m)| (s - m - 1.0).abs() < 1e-12));
    let coverage = aligned.coverage;
    assert!((coverage.fraction - 20.5 / 40.0).abs() < 1e-12);
    assert_eq!(coverage.overlap(), (0.0, 20.5));
    assert_eq!(coverage.simulated_to, 20.5);

    assert_eq!(interpolate(&[0.0, 1.0, 1.0, 2.0], &[0.0, 1.0, 5.0, 7.0], 1.5), Some(6.0));
    assert_eq!(interpolate(&[0.0, 1.0], &[0.0, 1.0], 1.5), None);
    // Curves that do not overlap do not align.
    assert_eq!(align((&[5.0, 6.0], &[0.0, 1.0]), (&[0.0, 1.0], &[0.0, 1.0])), None);
}

/// Settlement errors are kept per decade of cycles (1-10, 11-100, 101-1000,
/// the last cut at 150): +10 % in the first decade, where the simulation is
/// 10 % high, zero after. Means of the same numbers, so 1e-9 and 1e-12 are
/// rounding.
#[test]
fn settlement_errors_are_kept_per_decade_of_cycles() {
    let cycles: Vec<f64> = (1..=150).map(f64::from).collect();
    let measured: Vec<f64> = cycles.iter().map(|n| 2.0 + n.log10()).collect();
    // 10 % high in the first ten cycles, right afterwards.
    let simulated: Vec<f64> =
        cycles.iter().zip(&measured).map(|(n, m)| if *n <= 10.0 { 1.1 * m } else { *m }).collect();
    let ranges = settlement_by_cycle_range(&cycles, &simulated, &measured);
    let spans: Vec<(u64, u64, usize)> = ranges.iter().map(|r| (r.from_cycle, r.to_cycle, r.cycles)).collect();
    assert_eq!(spans, [(1, 10, 10), (11, 100, 90), (101, 1000, 50)]);
    assert!((ranges[0].settlement.percent.unwrap() - 10.0).abs() < 1e-9);
    assert!(ranges[1].settlement.percent.unwrap().abs() < 1e-12);
}
