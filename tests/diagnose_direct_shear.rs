//! Hidden-effect tests of `diagnose` on the quick direct shear box: the
//! "measured" curves come from a run with an effect the model lacks (on
//! specimen seed 99; the model's specimens are seeds 11-19), with 2 %
//! Gaussian noise on the shear stress and dilation. Each diagnosis fits every
//! applicable registered effect's strength on the model's prepared specimen.

mod common;

use ballast::compare::MeasuredData;
use ballast::diagnose::evaluate::{Evaluator, rig_kind};
use ballast::diagnose::{DiagnoseOptions, Diagnosis, EffectResult, diagnose};
use ballast::scenario;
use common::measured::measured;
use std::path::{Path, PathBuf};

fn scenario_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/direct_shear_quick.toml")
}

/// The quick box with clumps defined as a second shape model.
fn shapes_scenario_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/direct_shear_shapes_quick.toml")
}

const NOISY: [&str; 2] = ["shear_stress_kPa", "vertical_displacement_mm"];

fn run_diagnosis(name: &str, measured_file: &Path, rounds: usize) -> Diagnosis {
    run_diagnosis_of(&scenario_path(), name, measured_file, rounds)
}

fn run_diagnosis_of(scenario_path: &Path, name: &str, measured_file: &Path, rounds: usize) -> Diagnosis {
    run_diagnosis_with(scenario_path, &[], name, measured_file, rounds)
}

/// A diagnosis of the scenario with `base` overrides (the user's `--set`).
fn run_diagnosis_with(
    scenario_path: &Path,
    base: &[&str],
    name: &str,
    measured_file: &Path,
    rounds: usize,
) -> Diagnosis {
    let base: Vec<String> = base.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(scenario_path, &base).unwrap();
    let data = MeasuredData::read(measured_file, rig_kind(&loaded).unwrap(), None).unwrap();
    let work = std::env::temp_dir().join(format!("ballast_diagnose_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    let evaluator = Evaluator::new(scenario_path, base, data, &work).unwrap();
    let options = DiagnoseOptions { rounds, ..Default::default() };
    let d = diagnose(evaluator, &options).unwrap();
    println!("{}", ballast::diagnose::report::diagnosis_text(&d));
    d
}

/// The first round's best-ranked effect, asserted to be `name` and supported.
fn supported_first<'a>(d: &'a Diagnosis, name: &str) -> &'a EffectResult {
    let ranking = &d.rounds[0].ranking;
    let first = &ranking[0];
    assert_eq!(first.name, name, "ranking: {:?}", ranking.iter().map(|r| (&r.name, r.error)).collect::<Vec<_>>());
    assert!(first.supported, "{name} is first but not supported: {}", first.verdict);
    first
}

/// Hidden rolling resistance (EPSD, mu_r = 0.3; it raises the peak
/// shear stress by a third, where single specimens scatter by ~8 %). It
/// must rank first among the effects and with it the misfit must fall
/// within the noise floor. Its strength is recovered within what the data
/// can tell: the fitted interval (strengths whose misfit lies within the
/// chi-square fluctuation of the best) must hold the true 0.3 and exclude
/// "off". The interval is wide on this rig because the lab's specimen is one
/// draw: seed 99 peaks ~15 % above the model's specimen mean without the
/// effect, which the fit can only read as more rolling resistance.
#[test]
fn hidden_rolling_resistance_is_ranked_first_and_recovered() {
    let file = measured(
        "rolling",
        &scenario_path(),
        &["simulation.seed=99", "interaction.0.rolling=epsd", "interaction.0.rolling_friction=0.3"],
        &NOISY,
        0.02,
    );
    let d = run_diagnosis("rolling", &file, 1);
    let first = supported_first(&d, "rolling_resistance");
    let (lo, hi) = first.interval;
    assert!(lo <= 0.3 && 0.3 <= hi, "mu_r = 0.3 outside the fitted interval {lo:.3} to {hi:.3}");
    assert!(lo > first.off, "the interval {lo:.3} to {hi:.3} reaches 'off'");
    assert_eq!(d.applied.len(), 1);
    assert!(d.final_error <= d.noise.floor, "misfit {} after applying it, floor {}", d.final_error, d.noise.floor);
}

/// Hidden particle shape: the lab's stones are 4-sphere tetrahedral clumps,
/// the model's spheres (peak ~143 kPa against ~90). Particle shape must rank
/// first, at its level 1 (the clump: levels are whole, so the recovery is
/// exact or wrong), and with it the misfit must fall within the noise floor.
/// Rolling resistance, the usual stand-in for shape, comes close (misfit
/// 0.39 against the shape's 0.09 in the run that set this test up) but
/// misses the curve's shape; the shape run prepares a specimen of its own
/// and is judged uncorrected (see `objective`).
#[test]
fn hidden_particle_shape_is_ranked_first_and_recovered() {
    let scenario = shapes_scenario_path();
    let file = measured("shape", &scenario, &["simulation.seed=99", "fill.0.shapes={ clump = 1 }"], &NOISY, 0.02);
    let d = run_diagnosis_of(&scenario, "shape", &file, 1);
    let first = supported_first(&d, "particle_shape");
    assert_eq!(first.best, 1.0, "recovered shape level");
    assert_eq!(d.applied.len(), 1);
    assert!(d.final_error <= d.noise.floor, "misfit {} after applying it, floor {}", d.final_error, d.noise.floor);
}

/// Hidden breakage: the lab's clumps are bonded and break (tensile bond
/// strength 0.3 MPa, shear 0.48 MPa; ~400 bonds fail, the peak falls from
/// ~143 to ~104 kPa), the model's clumps are rigid. Breakage must rank first
/// and bring the misfit within the noise floor, its strength's interval
/// holding 0.3 MPa. Bonded specimens scatter more than rigid ones before the
/// peak (at 5 % of the displacement, 12 to 21 kPa where rigid ones lie
/// between 16 and 19), so the winner is judged with the scatter of its own
/// model's specimens (`model_noise_seeds`): in the run that set this test up,
/// breakage first at misfit 3.86 against the rigid specimens' scatter
/// (interval 3.4e5 to 4.2e5 Pa, excluding the truth), 1.59 against the
/// bonded ones' (tensile strength 3.95e5 Pa, interval 2.6e5 to 4.4e5); next
/// interparticle friction at 5.93. About 7 minutes on two cores: the trials
/// continue one bonded specimen, and the scatter takes three more.
#[test]
fn hidden_breakage_is_ranked_first_and_recovered() {
    let scenario = shapes_scenario_path();
    let clumps = "fill.0.shapes={ clump = 1 }";
    let bonds = "shape.1.bonds={ tensile_strength = 3e5, shear_strength = 4.8e5 }";
    let file = measured("breakage", &scenario, &["simulation.seed=99", clumps, bonds], &NOISY, 0.02);
    let d = run_diagnosis_with(&scenario, &[clumps], "breakage", &file, 1);
    let first = supported_first(&d, "breakage");
    let (lo, hi) = first.interval;
    assert!(lo <= 3e5 && 3e5 <= hi, "3e5 Pa outside the fitted interval {lo:.3e} to {hi:.3e}");
    assert!(d.final_error <= d.noise.floor, "misfit {} after applying it, floor {}", d.final_error, d.noise.floor);
}

/// No hidden effect: the same physics on another specimen. No effect may be
/// reported as supported.
#[test]
fn null_data_support_no_effect() {
    let file = measured("null", &scenario_path(), &["simulation.seed=99"], &NOISY, 0.02);
    let d = run_diagnosis("null", &file, 1);
    let supported: Vec<&String> =
        d.rounds.iter().flat_map(|r| r.ranking.iter().filter(|e| e.supported).map(|e| &e.name)).collect();
    assert!(supported.is_empty(), "effects supported on null data: {supported:?}");
    assert!(d.applied.is_empty());
}

/// The measured shear stress carries an oscillation no registered effect
/// can make, x (1 + 0.4 sin(6 pi u / u_max)) (a loading frame's stick-slip,
/// say): effects move the curve smoothly, this alternates along it. The
/// verdict must not claim the data explained: whatever is applied, the
/// misfit stays above the noise floor and the verdict says so.
#[test]
fn data_with_an_unregistered_effect_get_an_honest_verdict() {
    let file = measured("oscillation", &scenario_path(), &["simulation.seed=99"], &NOISY, 0.02);
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (u, tau) = (
        header.iter().position(|h| *h == "shear_displacement_mm").unwrap(),
        header.iter().position(|h| *h == "shear_stress_kPa").unwrap(),
    );
    let mut rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let u_max = rows.iter().map(|r| r[u]).fold(0.0, f64::max);
    for r in &mut rows {
        r[tau] *= 1.0 + 0.4 * (6.0 * std::f64::consts::PI * r[u] / u_max).sin();
    }
    let body: Vec<String> =
        rows.iter().map(|r| r.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(",")).collect();
    std::fs::write(&file, format!("{}\n{}\n", header.join(","), body.join("\n"))).unwrap();
    let d = run_diagnosis("oscillation", &file, 1);
    assert!(d.final_error > d.noise.floor, "misfit {} fell within the floor {}", d.final_error, d.noise.floor);
    assert!(
        !d.verdict.starts_with("explained") && !d.verdict.starts_with("the model agrees"),
        "verdict: {}",
        d.verdict
    );
    assert!(
        d.verdict.contains("unexplained") || d.verdict.contains("something else is missing"),
        "verdict: {}",
        d.verdict
    );
}

/// Two hidden effects, rolling resistance (EPSD, mu_r = 0.3) and 2.5 x
/// stiffer contacts (E = 125 MPa): the first raises the peak, the second
/// the pre-peak stiffness, so the greedy rounds must apply both (in either
/// order) and end within the noise floor, and the data must accept the true
/// mu_r with the stiffness on (see below why not more). The stiffness comes back raised but short of 2.5 (1.4 in the
/// run that set this test up): the model's what-if runs continue a specimen
/// prepared with the softer contacts, and the pre-peak stiffness depends on
/// the fabric the preparation left as well as on the contact law.
#[test]
fn two_hidden_effects_are_recovered_by_the_greedy_rounds() {
    let file = measured(
        "two",
        &scenario_path(),
        &[
            "simulation.seed=99",
            "interaction.0.rolling=epsd",
            "interaction.0.rolling_friction=0.3",
            "material.0.youngs_modulus=1.25e8",
        ],
        &NOISY,
        0.02,
    );
    let d = run_diagnosis("two", &file, 2);
    let mut applied: Vec<&str> = d.applied.iter().map(|a| a.name.as_str()).collect();
    applied.sort();
    assert_eq!(applied, ["contact_stiffness", "rolling_resistance"], "verdict: {}", d.verdict);
    // On this rig rolling resistance and contact stiffness trade off: both
    // raise the pre-peak stiffness and the peak. Round 1 puts mu_r at 0.50
    // (top of its range, interval 0.28 to 0.50) because it also makes up for
    // the softer contacts; refitted with the stiffness on it came back at
    // 0.40 (0.16 to 0.50), the stiffness at 1.44, misfit 0.24 (floor 2.41).
    // A build that differed only in rounding (other specimens) kept 0.50
    // with an interval of 0.31 to 0.50, yet its misfit at 0.3 was 1.89,
    // inside the floor. So the test asks that the data accept the true mu_r
    // with the other effect on: the refit's misfit at 0.3, interpolated
    // between its trials, within the floor.
    let refit = d.refits.iter().find(|r| r.name == "rolling_resistance").expect("each applied effect is refitted");
    let at_true = misfit_at(&refit.trials, 0.3);
    println!("refit misfit at mu_r = 0.3: {at_true:.3} (floor {:.3})", d.noise.floor);
    assert!(at_true <= d.noise.floor, "the data reject mu_r = 0.3: misfit {at_true:.3}, floor {}", d.noise.floor);
    let stiffness = d.applied.iter().find(|a| a.name == "contact_stiffness").unwrap().strength;
    assert!(stiffness > 1.1, "contact stiffness factor {stiffness}: the lab's contacts are stiffer");
    assert!(d.final_error <= d.noise.floor, "misfit {} after both, floor {}", d.final_error, d.noise.floor);
}

/// A fit's misfit at `strength`, interpolated linearly between the two
/// nearest trials around it.
fn misfit_at(trials: &[(f64, f64)], strength: f64) -> f64 {
    let mut sorted = trials.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let above = sorted.iter().position(|t| t.0 >= strength).expect("a trial at or above the strength");
    let (x1, y1) = sorted[above];
    if above == 0 || x1 == strength {
        return y1;
    }
    let (x0, y0) = sorted[above - 1];
    y0 + (y1 - y0) * (strength - x0) / (x1 - x0)
}
