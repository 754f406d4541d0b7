//! Load functions against hand-computed values, their TOML form, and the
//! errors for bad parameters.

use ballast::load::{LoadFunction, Seed004Rest};
use std::path::Path;

fn parse(text: &str) -> LoadFunction {
    toml::from_str(text).expect("load function parses")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn error_of(load: &LoadFunction) -> String {
    load.validate(Path::new("case.toml"), "rig.load").expect_err("must be rejected").to_string()
}

/// A constant is its value at every time, with no period and no cycles; a
/// ramp holds `from` before its start, rises linearly (to 1e-9 N: rounding)
/// and holds `to` after its end.
#[test]
fn constant_and_ramp() {
    let c = parse("kind = \"constant\"\nvalue = 2200.0");
    assert_eq!(c.value(-1.0), 2200.0);
    assert_eq!(c.value(5.0), 2200.0);
    assert_eq!(c.period(), None);
    assert_eq!(c.cycles_at(5.0), 0.0);

    let r = parse("kind = \"ramp\"\nfrom = 100.0\nto = 2200.0\nstart = 1.0\nduration = 2.0");
    assert_eq!(r.value(0.5), 100.0);
    assert!(close(r.value(2.0), 1150.0, 1e-9));
    assert_eq!(r.value(3.0), 2200.0);
    assert_eq!(r.value(10.0), 2200.0);
}

/// Seed 003's sinusoid starts at its minimum B, is at the mean a quarter
/// period in, peaks at A half a period in and is back at B after one, still
/// exact at the 1000th peak (the phase is reduced per cycle); a start phase
/// of pi starts it at the peak. Tolerances are rounding: 1e-12 to 1e-6 N on
/// loads up to 54 kN.
#[test]
fn seed003_sinusoid_starts_at_b_and_peaks_at_a() {
    let s = parse("kind = \"sinusoid\"\nmin = 2210.0\nmax = 54000.0\nfrequency = 11.11");
    s.validate(Path::new("case.toml"), "rig.load").unwrap();
    let f = 11.11;
    assert!(close(s.value(0.0), 2210.0, 1e-9));
    assert!(close(s.value(0.5 / f), 54000.0, 1e-9));
    assert!(close(s.value(1.0 / f), 2210.0, 1e-6));
    // The mean (A + B)/2 = 28105 N a quarter cycle in.
    assert!(close(s.value(0.25 / f), 28105.0, 1e-6));
    // The 1000th peak is still exact (phase reduced per cycle).
    assert!(close(s.value(999.5 / f), 54000.0, 1e-6));
    assert!(close(s.period().unwrap(), 1.0 / f, 1e-15));
    assert!(close(s.cycles_at(90.0), 999.9, 1e-9));

    let shifted = LoadFunction::Sinusoid { min: 0.0, max: 10.0, frequency: 1.0, start_phase: std::f64::consts::PI };
    assert!(close(shifted.value(0.0), 10.0, 1e-12));
    assert!(close(shifted.value(0.5), 0.0, 1e-12));
}

/// A haversine pulse rises from the base to base + amplitude at mid-pulse,
/// rests at the base, repeats every pulse + rest (0.4 s), and counts cycles
/// as time over period; values to 1e-9 N, period and cycles to 1e-15 and
/// 1e-12: rounding.
#[test]
fn haversine_pulse_then_rest() {
    let h = parse("kind = \"haversine\"\namplitude = 1000.0\npulse_duration = 0.1\nrest_time = 0.3\nbase = 50.0");
    assert_eq!(h.value(-0.1), 50.0);
    assert!(close(h.value(0.0), 50.0, 1e-9));
    assert!(close(h.value(0.05), 1050.0, 1e-9));
    assert!(close(h.value(0.025), 550.0, 1e-9));
    assert_eq!(h.value(0.2), 50.0);
    assert!(close(h.value(0.45), 1050.0, 1e-9));
    assert!(close(h.period().unwrap(), 0.4, 1e-15));
    assert!(close(h.cycles_at(2.0), 5.0, 1e-12));
}

fn seed004(rest: Seed004Rest) -> LoadFunction {
    LoadFunction::Seed004Pulse { amplitude: 62_000.0, cycle_time: 0.05, rest }
}

/// Pulse peaks (t in units of Tc, at mid-pulse) and zeros of each equation.
#[test]
fn seed004_pulses_peak_and_rest() {
    let tc = 0.05;
    let cases = [
        (Seed004Rest::Eq35RestTc, 2.0, vec![0.5, 2.5, 4.5], vec![1.5, 3.5]),
        (Seed004Rest::Eq36NoRest, 1.0, vec![0.5, 1.5, 2.5], vec![]),
        (Seed004Rest::Eq37Rest3Tc, 4.0, vec![0.5, 4.5, 8.5], vec![1.5, 2.5, 3.5, 5.5, 6.5, 7.5]),
        (Seed004Rest::Eq38Rest7Tc, 8.0, vec![0.5, 8.5], vec![1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 9.5]),
    ];
    for (rest, period, peaks, zeros) in cases {
        let f = seed004(rest);
        f.validate(Path::new("case.toml"), "rig.load").unwrap();
        assert!(close(f.period().unwrap(), period * tc, 1e-15), "{rest:?}");
        for p in peaks {
            assert!(close(f.value(p * tc), 62_000.0, 1e-6), "{rest:?} peak at {p} Tc");
        }
        for z in zeros {
            assert_eq!(f.value(z * tc), 0.0, "{rest:?} rest at {z} Tc");
        }
        // Half-sine: a quarter into the pulse the load is sin(pi/4) F_amp.
        assert!(close(f.value(0.25 * tc), 62_000.0 * std::f64::consts::FRAC_1_SQRT_2, 1e-6));
        // Never tensile, never above F_amp, also 1000 cycles in.
        for i in 0..4000 {
            let t = 1000.0 * period * tc + i as f64 * period * tc / 4000.0;
            let v = f.value(t);
            assert!((0.0..=62_000.0 + 1e-6).contains(&v), "{rest:?} {v} at {t}");
        }
        assert!(close(f.cycles_at(20.0 * period * tc), 20.0, 1e-12));
    }
}

/// The seed 004 pulse's `rest` parses by its equation's name and defaults to
/// eq 35 (a rest of Tc).
#[test]
fn seed004_rest_variants_parse_by_name() {
    let f = parse("kind = \"seed004_pulse\"\namplitude = 62000.0\ncycle_time = 0.05\nrest = \"eq37_rest_3tc\"");
    assert_eq!(f, seed004(Seed004Rest::Eq37Rest3Tc));
    let default = parse("kind = \"seed004_pulse\"\namplitude = 62000.0\ncycle_time = 0.05");
    assert_eq!(default, seed004(Seed004Rest::Eq35RestTc));
}

/// A table interpolates linearly between its points (to 1e-12 N: rounding)
/// and holds its first and last values outside them.
#[test]
fn table_interpolates_and_holds_the_ends() {
    let t = parse("kind = \"table\"\npoints = [[0.0, 0.0], [1.0, 100.0], [3.0, -100.0]]");
    t.validate(Path::new("case.toml"), "rig.load").unwrap();
    assert_eq!(t.value(-1.0), 0.0);
    assert!(close(t.value(0.5), 50.0, 1e-12));
    assert_eq!(t.value(1.0), 100.0);
    assert!(close(t.value(2.0), 0.0, 1e-12));
    assert_eq!(t.value(9.0), -100.0);
}

/// An unknown `kind` does not parse, and a misspelt field is named.
#[test]
fn unknown_kind_and_field_are_rejected() {
    assert!(toml::from_str::<LoadFunction>("kind = \"square\"\nvalue = 1.0").is_err());
    let err = toml::from_str::<LoadFunction>("kind = \"constant\"\nvalu = 1.0").unwrap_err().to_string();
    assert!(err.contains("valu"), "{err}");
}

/// NaN and infinite parameters, which TOML writes literally, are refused at
/// their key (`rig.load.points[1]`, `.frequency`, `.amplitude`) with the
/// value.
#[test]
fn non_finite_parameters_name_the_key_and_value() {
    // TOML writes nan and inf literally; they parse and must then be refused.
    let table = parse("kind = \"table\"\npoints = [[0.0, 0.0], [1.0, nan]]");
    let msg = error_of(&table);
    assert!(msg.contains("case.toml") && msg.contains("rig.load.points[1]"), "{msg}");
    assert!(msg.contains("NaN"), "{msg}");

    let sine = parse("kind = \"sinusoid\"\nmin = 0.0\nmax = 1.0\nfrequency = inf");
    let msg = error_of(&sine);
    assert!(msg.contains("rig.load.frequency") && msg.contains("inf"), "{msg}");

    let pulse = parse("kind = \"seed004_pulse\"\namplitude = nan\ncycle_time = 0.05");
    let msg = error_of(&pulse);
    assert!(msg.contains("rig.load.amplitude") && msg.contains("NaN"), "{msg}");
}

/// Out-of-range parameters are refused at their key, saying what is allowed:
/// a sinusoid in seed 003's negative sign (with the positive form to write),
/// a negative pulse amplitude, table times that do not increase, a zero ramp
/// duration, a negative rest.
#[test]
fn out_of_range_parameters_say_what_is_allowed() {
    let seed_sign = parse("kind = \"sinusoid\"\nmin = -2210.0\nmax = -54000.0\nfrequency = 11.11");
    let msg = error_of(&seed_sign);
    assert!(msg.contains("rig.load.max") && msg.contains("max = 54000"), "{msg}");

    let negative = parse("kind = \"seed004_pulse\"\namplitude = -62000.0\ncycle_time = 0.05");
    assert!(error_of(&negative).contains("62000"));

    let unsorted = parse("kind = \"table\"\npoints = [[0.0, 0.0], [2.0, 1.0], [1.0, 2.0]]");
    let msg = error_of(&unsorted);
    assert!(msg.contains("rig.load.points[2]") && msg.contains("strictly increasing"), "{msg}");

    let ramp = parse("kind = \"ramp\"\nto = 1.0\nduration = 0.0");
    assert!(error_of(&ramp).contains("rig.load.duration"));

    let rest = parse("kind = \"haversine\"\namplitude = 1.0\npulse_duration = 0.1\nrest_time = -1.0");
    assert!(error_of(&rest).contains("rig.load.rest_time"));
}
