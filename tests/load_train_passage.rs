//! The BOEF train passage: equilibrium of a static axle over many sleepers,
//! the peak under an axle, superposition over a long train, axle counting
//! and its input errors.

use ballast::load::{LoadFunction, TrainPassage, influence};
use std::path::Path;

/// UIC60-like rail (EI = 210 GPa x 30.38e-6 m^4) on 0.6 m sleepers with a
/// soft pad; one 180 kN axle at 100 km/h. Illustrative, not from a seed.
const ONE_AXLE: &str = r#"
kind = "train_passage"
axle_loads = [180000.0]
speed = 27.78
sleeper_spacing = 0.6
rail_bending_stiffness = 6.38e6
pad_stiffness = 1.0e8
"#;

fn train(text: &str) -> TrainPassage {
    match toml::from_str::<LoadFunction>(text).expect("train parses") {
        LoadFunction::TrainPassage(t) => t,
        other => panic!("parsed as {other:?}"),
    }
}

fn error_of(text: &str) -> String {
    toml::from_str::<LoadFunction>(text)
        .unwrap()
        .validate(Path::new("case.toml"), "rig.load")
        .expect_err("must be rejected")
        .to_string()
}

/// Time at which the first axle stands `x` ahead of the sleeper.
fn time_at(t: &TrainPassage, x: f64) -> f64 {
    (t.lead_in() - x) / t.speed
}

/// Equilibrium: under one static axle the rail-seat forces of all sleepers
/// sum to the axle load to 1 %, with the axle over a sleeper, a quarter and
/// half way between. The smeared foundation's influence line integrates to
/// the axle load exactly; sampled at sleepers beta s = 0.96 apart it is off
/// by up to about 0.5 %.
#[test]
fn a_static_axle_is_carried_by_the_sleepers_around_it() {
    let t = train(ONE_AXLE);
    let s = t.sleeper_spacing;
    // Sleeper i sees the axle at distance i s + shift; summing over sleepers
    // is the same as sampling this sleeper's history at those distances.
    for shift in [0.0, 0.25 * s, 0.5 * s] {
        let total: f64 = (-60..=60).map(|i| t.value(time_at(&t, i as f64 * s + shift))).sum();
        let error = total / 180_000.0 - 1.0;
        assert!(error.abs() < 0.01, "shift {shift}: sum {total} N, error {error}");
    }
}

/// Under the axle a rail seat carries Q beta s / 2 of a wheel load Q (two
/// seats for a sleeper, plus the preload), with beta the BOEF formula's;
/// at the default lead-in of 3 pi / beta the load is the preload to 1e-4 of
/// the peak (|eta| < 1e-4 there); at beta x = pi the uplift is e^-pi of the
/// peak. The other tolerances (1e-12, 1e-6 N, 1e-6 of the peak) are rounding
/// of the same closed forms.
#[test]
fn peak_under_the_axle_is_q_beta_s_over_2_per_rail_seat() {
    let mut t = train(ONE_AXLE);
    let beta = ((1.0e8_f64 / 0.6) / (4.0 * 6.38e6)).powf(0.25);
    assert!((t.beta() - beta).abs() < 1e-12);
    let peak = 90_000.0 * beta * 0.6 / 2.0;
    assert!((t.value(time_at(&t, 0.0)) - 2.0 * peak).abs() < 1e-6);
    t.rail_seats = 1;
    t.preload = 2200.0;
    assert!((t.value(time_at(&t, 0.0)) - (2200.0 + peak)).abs() < 1e-6);
    // Far ahead (t = 0, default lead-in) the load is the preload.
    assert!((t.value(0.0) - 2200.0).abs() < 1e-4 * peak);
    // Uplift: the influence line's minimum -e^-pi at beta x = pi.
    let uplift = t.value(time_at(&t, std::f64::consts::PI / beta)) - 2200.0;
    assert!((uplift + peak * (-std::f64::consts::PI).exp()).abs() < 1e-6 * peak);
}

/// A train of 50 four-axle cars: the load is the brute-force sum over every
/// wheel to 1e-6 N (the same terms in another order, less those past the
/// cutoff, each below e^-40 of a wheel's), and with k_pad = 2e8 N/m the load
/// midway between a bogie's axles is back at the preload within 2 % of the
/// peak (seed 003's point B: 1.25 m from each axle the influence line is near
/// its zero at 3 pi / 4).
#[test]
fn a_long_train_is_the_sum_of_every_wheel() {
    // 50 cars of two 2.5 m bogies with centres 14 m apart, 20 m cars.
    let text = r#"
kind = "train_passage"
axle_loads = [180000.0, 180000.0, 170000.0, 170000.0]
axle_spacings = [2.5, 11.5, 2.5]
cars = 50
car_length = 20.0
speed = 27.78
sleeper_spacing = 0.6
rail_bending_stiffness = 6.38e6
pad_stiffness = 2.0e8
rail_seats = 1
preload = 2200.0
"#;
    let t = train(text);
    toml::from_str::<LoadFunction>(text).unwrap().validate(Path::new("case.toml"), "rig.load").unwrap();
    let offsets = [0.0, 2.5, 14.0, 16.5];
    for k in 0..400 {
        let time = k as f64 * 0.0917;
        let travelled = t.speed * time - t.lead_in();
        let mut brute = 2200.0;
        for c in 0..50 {
            for (load, o) in t.axle_loads.iter().zip(offsets) {
                brute += t.rail_seat_force(load / 2.0, c as f64 * 20.0 + o - travelled);
            }
        }
        assert!((t.value(time) - brute).abs() < 1e-6, "t = {time}: {} vs {brute}", t.value(time));
    }
    // docs/seeds.md §4.3: with k_pad ~ 2e8 N/m the load midway between a
    // bogie's axles returns to about the preload (seed 003's point B).
    let mid_bogie = t.value(time_at(&t, -1.25)) - 2200.0;
    let peak = t.value(time_at(&t, 0.0)) - 2200.0;
    assert!(mid_bogie.abs() < 0.02 * peak, "{mid_bogie} vs {peak}");
    assert!((influence(0.0) - 1.0).abs() < 1e-15);
}

/// A train passage has no period; its cycles are the axles that have passed
/// the sleeper (at 10 m/s, axles 5 to 27.5 m ahead), counted exactly.
#[test]
fn cycles_count_axles_passed() {
    let text = r#"
kind = "train_passage"
axle_loads = [1.0e5, 1.0e5]
axle_spacings = [2.5]
cars = 3
car_length = 10.0
speed = 10.0
sleeper_spacing = 0.6
rail_bending_stiffness = 6.38e6
pad_stiffness = 1.0e8
lead_in = 5.0
"#;
    let f: LoadFunction = toml::from_str(text).unwrap();
    assert_eq!(f.period(), None);
    // Axles at 5, 7.5, 15, 17.5, 25, 27.5 m reach the sleeper at v = 10 m/s.
    for (time, passed) in
        [(0.0, 0.0), (0.49, 0.0), (0.5, 1.0), (0.76, 2.0), (1.6, 3.0), (2.0, 4.0), (2.6, 5.0), (2.8, 6.0), (100.0, 6.0)]
    {
        assert_eq!(f.cycles_at(time), passed, "at {time} s");
    }
}

/// Bad trains are refused at their key: spacings that do not fit the axles,
/// several cars without `car_length`, 3 rail seats, a NaN speed, a negative
/// axle load; a misspelt field does not parse.
#[test]
fn bad_trains_are_named() {
    let spacing = ONE_AXLE.replace("[180000.0]", "[180000.0, 180000.0]");
    let msg = error_of(&spacing);
    assert!(msg.contains("rig.load.axle_spacings") && msg.contains("2 axles"), "{msg}");

    let cars = ONE_AXLE.replace("speed", "cars = 4\nspeed");
    assert!(error_of(&cars).contains("rig.load.car_length"));

    let seats = ONE_AXLE.replace("speed", "rail_seats = 3\nspeed");
    assert!(error_of(&seats).contains("rig.load.rail_seats"));

    let speed = ONE_AXLE.replace("27.78", "nan");
    let msg = error_of(&speed);
    assert!(msg.contains("rig.load.speed") && msg.contains("NaN"), "{msg}");

    let axle = ONE_AXLE.replace("[180000.0]", "[-180000.0]");
    assert!(error_of(&axle).contains("rig.load.axle_loads[0]"));

    let typo = ONE_AXLE.replace("pad_stiffness", "pad_stifness");
    assert!(toml::from_str::<LoadFunction>(&typo).is_err());
}
