//! The cyclic triaxial cell as a rig file (`rigs/triaxial_cell.toml`, issue
//! 17) on its quick scenario (`scenarios/triaxial_cyclic_quick.toml`, 320
//! spheres, seed 3, about 4 s a run on one core): consolidation holds sigma3
//! inside the specimen, the peak friction angle follows the stones'
//! friction, the spheres' permanent strain is their tangential dashpot's,
//! the scanned stones' (`triaxial_stones_quick.toml`) grows at a falling
//! rate at the lab's load, the long-format lab file (Sun et al. 2016,
//! copied to data/sun2016 from ../shared) loads and `compare` reads a run
//! against it, and bad input is refused before anything is written.
//! Thirteen runs, ~3.5 min on two cores (the stones' 12 cycles ~2 min,
//! the friction-angle test six runs).

use crate::util::{Cores, run_rig, scratch};
use ballast::compare::MeasuredData;
use ballast::diagnose::evaluate::{Evaluator, rig_kind};
use ballast::run::RunOptions;
use ballast::scenario;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn quick() -> PathBuf {
    scenario_file("triaxial_cyclic_quick.toml")
}

fn scenario_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

fn sun2016() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/sun2016/cyclic_triaxial_30kPa_230kPa_5Hz_20Hz.csv")
}

/// The quick cell at the measured conditions (sigma3 30, q 45-230 kPa).
const LAB_LOAD: [&str; 2] = ["rig.parameters.q_min_kpa=45", "rig.parameters.q_max_kpa=230"];

/// Runs the quick scenario with `overrides` on one core; its summary's results.
fn run(name: &str, overrides: &[&str]) -> Value {
    run_scenario(&quick(), name, overrides)
}

/// Runs `path` with `overrides` on one core; its summary's results.
fn run_scenario(path: &Path, name: &str, overrides: &[&str]) -> Value {
    run_from(path, None, name, overrides).0
}

/// Runs `path` with `overrides` on one core, continuing `specimen` if
/// given, in a fresh folder for `name`: its summary's results and the folder.
fn run_from(path: &Path, specimen: Option<&Path>, name: &str, overrides: &[&str]) -> (Value, PathBuf) {
    let out = scratch(name);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(path, &overrides).unwrap();
    let options =
        RunOptions { out: out.clone(), threads: 1, resume: specimen.map(Path::to_path_buf), ..Default::default() };
    run_rig(&loaded, &options).unwrap();
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (summary["results"].clone(), out)
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// As consolidation ends, sigma3 = 30 kPa is held within +-2 % where it is
/// measured, not where it is applied: the Love-Weber radial stress of the
/// stones in the specimen's middle (a cylinder of 0.75 radius over 0.2-0.7
/// of the height, ~70 stones) and the stones' force on the top platen over
/// the specimen's area. 2 % is the bound; seed 3 gives 29.94 and
/// 30.04 kPa (the consolidation ends in 0.17 s, the walls' mean at 29.98;
/// it ran its full second, 1.2 % off, while a wound servo integral could
/// hold a wall 10 % low). The axial Love-Weber stress is printed beside
/// them: with ~70 stones its scatter is a few per cent (32.3 kPa here). The run stops at cycle 0.
#[test]
fn isotropic_consolidation_holds_sigma3_inside_the_specimen() {
    let results = run("triaxial_consolidation", &["rig.parameters.cycles=0"]);
    let at = &results["stage_end_probes"]["consolidate"];
    let target = 30.0;
    let inside = number(&at["radial_stress_inside_kPa"]);
    let platen = number(&at["axial_stress_kPa"]);
    println!(
        "sigma3 {target} kPa: Love-Weber radial {inside:.3}, platen {platen:.3}, Love-Weber axial {:.3} kPa; unit \
         weight {:.2} kN/m3",
        number(&at["axial_stress_inside_kPa"]),
        number(&at["unit_weight_kN_m3"])
    );
    assert!((inside - target).abs() <= 0.02 * target, "Love-Weber radial stress {inside} kPa");
    assert!((platen - target).abs() <= 0.02 * target, "platen stress {platen} kPa");
}

/// A monotonic, strain-controlled compression of the quick cell (the rig's
/// `monotonic = 1`: after consolidation at sigma3 = 30 kPa the platen moves
/// down at 0.1 /s while the walls hold sigma3, to 15 % axial strain) with
/// the stones' sliding friction 0.1 and 0.8 (rolling resistance 0.5 as the
/// scenario has it; frictionless walls as a membrane is, rough platens
/// 0.4), on seeds 1-3: the peak mobilised friction angle, sin(phi) =
/// (sigma1 - sigma3) / (sigma1 + sigma3), sigma1 on the present area,
/// rises with the friction on every seed, and the mean rise is above 2
/// degrees and above 2.92 standard errors of the seeds' rises (Student's t,
/// one-sided 95 %, 2 degrees of freedom): the rise is told apart from the
/// seeds' scatter. Both runs of a seed share the deposit (it settles at the
/// preparation friction), so the rises are paired.
///
/// Measured (peaks in degrees, 0.1 / 0.8): seed 1 23.22 / 29.68, seed 2
/// 24.00 / 32.30, seed 3 21.37 / 24.93; means 22.86 +- 0.78 and 28.97 +-
/// 2.16 (SE); rises 6.46, 8.30, 3.56, mean 6.11 +- 1.38 (t = 4.4). The
/// rate is quasi-static: inertial number eps' d sqrt(rho / p) = 0.1 x
/// 0.021 x sqrt(2700 / 30000) = 6e-4 (< 1e-3); at 0.8 on seeds 1 and 2 the
/// peaks were 34.4, 31.3 at 0.05 /s, 31.2, 34.2 at 0.1 and 31.8, 38.1 at
/// 0.2 (nominal area), within the seeds' scatter up to 0.1. The
/// stress-controlled compression this replaces (a slow half sinusoid of q)
/// gave results that flipped with the consolidation tolerance. Six runs,
/// ~12 s each on one core, two side by side.
#[test]
fn peak_friction_angle_rises_with_stone_friction() {
    let seeds = ["1", "2", "3"];
    let peaks: Vec<[f64; 2]> = std::thread::scope(|s| {
        let runs: Vec<_> = seeds
            .iter()
            .flat_map(|seed| ["0.1", "0.8"].map(move |mu| (seed, mu)))
            .map(|(seed, mu)| {
                s.spawn(move || {
                    let overrides = [
                        "rig.parameters.monotonic=1".to_string(),
                        "interaction.1.friction=0".to_string(),
                        format!("interaction.0.friction={mu}"),
                        format!("simulation.seed={seed}"),
                    ];
                    let overrides: Vec<&str> = overrides.iter().map(String::as_str).collect();
                    let results = run(&format!("triaxial_monotonic_{mu}_{seed}"), &overrides);
                    number(&results["peak_friction_angle"]["value"])
                })
            })
            .collect();
        let angles: Vec<f64> = runs.into_iter().map(|r| r.join().unwrap()).collect();
        angles.chunks(2).map(|p| [p[0], p[1]]).collect()
    });
    let rises: Vec<f64> = peaks.iter().map(|[low, high]| high - low).collect();
    let n = rises.len() as f64;
    let mean = rises.iter().sum::<f64>() / n;
    let se = (rises.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    for (seed, [low, high]) in seeds.iter().zip(&peaks) {
        println!("seed {seed}: peak friction angle {low:.2} deg at stone friction 0.1, {high:.2} deg at 0.8");
    }
    println!("rises {rises:.2?}: mean {mean:.2} +- {se:.2} deg (SE)");
    assert!(rises.iter().all(|&r| r > 0.0), "peaks {peaks:?}");
    assert!(mean > 2.0 && mean > 2.92 * se, "mean rise {mean} deg, SE {se}; peaks {peaks:?}");
}

/// The quick spheres cell's permanent strain (6 cycles at 5 Hz, q 10-50
/// kPa) is its tangential dashpot's, not its stones' friction: on the
/// prepared specimen it grows every cycle with the dashpot (seed 3: 6.8 %
/// after 5 cycles; seeds 1-4: 5.0-6.8 %), and with `tangential_damping =
/// false` from the same specimen it is nil (-0.04 to -0.06 % on seeds
/// 1-4, a slight swell). At restitution 0.005 the dashpot is near critical
/// (ratio 0.86): a contact that slips leaves the dashpot its share of the
/// Coulomb force, so its spring comes to rest unloaded and every cycle
/// slips again. Bounds: above 2 % with it, within +-0.5 % without.
/// Each cycle's volumetric strain and resilient modulus are reported, the
/// moduli that are defined positive.
#[test]
fn the_sphere_cells_permanent_strain_is_its_tangential_dashpots() {
    let (results, out) = run_from(&quick(), None, "triaxial_cyclic", &[]);
    let strain: Vec<f64> = serde_json::from_value(results["permanent_axial_strain"].clone()).unwrap();
    let volumetric = results["permanent_volumetric_strain"].as_array().unwrap();
    let no_dashpot = ["interaction.0.tangential_damping=false"];
    let specimen = out.join("specimen.bin");
    let (frictional, _) = run_from(&quick(), Some(&specimen), "triaxial_cyclic_no_dashpot", &no_dashpot);
    let frictional: Vec<f64> = serde_json::from_value(frictional["permanent_axial_strain"].clone()).unwrap();
    println!(
        "permanent axial strain {strain:?}\nwithout the tangential dashpot {frictional:?}\nvolumetric {volumetric:?}\nresilient modulus kPa {}",
        results["resilient_modulus_kPa"]
    );
    assert!(strain.len() >= 5, "{strain:?}");
    assert_eq!(volumetric.len(), strain.len());
    assert!(strain.windows(2).all(|w| w[1] > w[0]), "the permanent strain fell: {strain:?}");
    assert!(*strain.last().unwrap() > 0.02, "{strain:?}");
    assert_eq!(frictional.len(), strain.len());
    assert!(frictional.iter().all(|e| e.abs() < 0.005), "{frictional:?}");
    let moduli = results["resilient_modulus_kPa"].as_array().unwrap();
    assert!(moduli.iter().filter_map(Value::as_f64).all(|m| m > 0.0), "{moduli:?}");
}

/// The scanned stones at the lab's load (sigma3 30 kPa, q 45-230 kPa, 5
/// Hz, 12 cycles, seed 3) strain permanently at a falling rate: every
/// cycle adds to it, and the power law fitted by least squares to
/// ln(strain) against ln(N), over the 11 whole cycles, has an exponent
/// below 0.8 (a steady ratchet gives 1). Measured on seeds 1-3, at 5 and
/// 20 Hz, with and without the tangential dashpot (12 runs): exponents
/// 0.16-0.61, every increment positive; seed 3, 0.43. This cell's strain
/// is the stones' own: without the dashpot it is within the seeds'
/// scatter (docs/triaxial_calibration.md, stop 31).
#[test]
fn scanned_stones_permanent_strain_grows_at_a_falling_rate() {
    let strain = stones_at_the_lab_load();
    assert!(strain.len() >= 11, "{strain:?}");
    assert!(strain.windows(2).all(|w| w[1] > w[0]), "the permanent strain fell: {strain:?}");
    let points: Vec<(f64, f64)> = strain.iter().enumerate().map(|(i, e)| (((i + 1) as f64).ln(), e.ln())).collect();
    let mean = |f: fn(&(f64, f64)) -> f64| points.iter().map(f).sum::<f64>() / points.len() as f64;
    let (mx, my) = (mean(|p| p.0), mean(|p| p.1));
    let exponent = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("permanent axial strain {strain:?}: power-law exponent {exponent:.3}");
    assert!(exponent > 0.0 && exponent < 0.8, "exponent {exponent}, strain {strain:?}");
}

/// The stones quick cell at the lab's load for 12 cycles on one core
/// (~2 min), run once for the tests that read it: its permanent axial
/// strain per whole cycle.
fn stones_at_the_lab_load() -> Vec<f64> {
    static STRAIN: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    STRAIN
        .get_or_init(|| {
            let results = run_scenario(
                &scenario_file("triaxial_stones_quick.toml"),
                "triaxial_stones_lab_load",
                &["rig.parameters.cycles=12"],
            );
            serde_json::from_value(results["permanent_axial_strain"].clone()).unwrap()
        })
        .clone()
}

/// At the lab's load (sigma3 30 kPa, q 45-230 kPa, 5 Hz) the scanned
/// stones of `triaxial_stones_quick.toml` stand where the quick cell's
/// spheres collapse: the lab's stress ratio needs a mobilised friction
/// angle of 52.5 degrees, which the stones exceed (56.7 at 9.3 % in the
/// monotonic compression) and the spheres do not reach (28). The stones'
/// permanent axial strain at the first whole cycle's end (its minimum
/// load) stays below 10 % (seeds 3-5: 2.6, 3.0, 3.6 %) and after two
/// cycles the spheres' axial strain passes 10 % (they ratchet toward
/// collapse: 28.0 % on seed 3); 10 % lies between. The stones' run is the falling-rate
/// test's; the spheres' ~20 s on one core.
#[test]
fn scanned_stones_carry_the_lab_load_that_collapses_spheres() {
    let stones = stones_at_the_lab_load()[0];
    let mut spheres_load = LAB_LOAD.to_vec();
    spheres_load.push("rig.parameters.cycles=2");
    // The spheres' run may stop at the rig's collapse strain before its
    // second cycle ends: their strain is the last row's.
    let spheres = number(&run("triaxial_spheres_lab_load", &spheres_load)["probes"]["axial_strain"]);
    println!("axial strain: stones {stones} (permanent, first cycle), spheres {spheres} (after two cycles)");
    assert!(stones < 0.10, "the stones' permanent axial strain {stones}");
    assert!(spheres > 0.10, "the spheres' permanent axial strain {spheres}");
}

/// The long-format file reads as it is: at the scenario's conditions its
/// 5 Hz rows (29 axial, the volumetric strain read at their cycles), at
/// 20 Hz its 28 others, strains as fractions (the first axial value is the
/// file's 0.0018041237113402553 exactly); the quick scenario's own q_max
/// (50 kPa) matches no row, an error naming the file and the values the
/// file has. `compare` then runs the quick cell at the lab's conditions
/// (4 cycles: it ratchets toward collapse, see the scenario's header)
/// against the 5 Hz curve: the permanent axial strain at each whole cycle
/// is compared (4 points). The volumetric strain is the rig's compared
/// channel, but the curve's next row after N = 1 is at N = 24 (the axial
/// grid, which the volumetric strain is read at), so a 4-cycle run shares
/// one row with it: it is not
/// listed, rather than fitted on one point.
#[test]
fn the_long_format_file_loads_and_compare_runs_against_it() {
    let rig_at = |overrides: &[&str]| {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        rig_kind(&scenario::load(&quick(), &overrides).unwrap()).unwrap()
    };
    let data = MeasuredData::read(sun2016(), rig_at(&LAB_LOAD), None).unwrap();
    let curve = &data.curves()[0];
    assert_eq!((data.curves().len(), curve.len()), (1, 29));
    let axial = curve.values(&ballast::output::Channel::new("axial_strain", "")).unwrap();
    assert_eq!(axial[0], 0.0018041237113402553);
    assert!(curve.values(&ballast::output::Channel::new("volumetric_strain", "")).is_some());
    let at_20 = [LAB_LOAD[0], LAB_LOAD[1], "rig.parameters.frequency=20"];
    assert_eq!(MeasuredData::read(sun2016(), rig_at(&at_20), None).unwrap().curves()[0].len(), 28);
    let e = MeasuredData::read(sun2016(), rig_at(&[]), None).unwrap_err().to_string();
    assert!(
        e.contains("cyclic_triaxial_30kPa") && e.contains("max_deviator_stress_kPa = 50 (the file has 230)"),
        "{e}"
    );

    let mut overrides: Vec<String> = LAB_LOAD.iter().map(|s| s.to_string()).collect();
    overrides.extend(["rig.parameters.cycles=4".to_string(), "rig.parameters.max_axial_strain=0.6".to_string()]);
    let cache = scratch("triaxial_compare_cache");
    let evaluator = Evaluator::new(&quick(), overrides, data, &cache).unwrap();
    let model = {
        let _cores = Cores::take(1);
        evaluator.evaluate("model", &[], None).unwrap()
    };
    println!("{}", ballast::diagnose::report::comparison_text(&model.comparison));
    let fit = &model.comparison.curves[0];
    assert_eq!(fit.main.column, "permanent_axial_strain");
    assert!(fit.main.points >= 3, "{} points", fit.main.points);
    assert!(rig_at(&LAB_LOAD).compared().iter().any(|c| c.column() == "volumetric_strain"));
    assert!(fit.channels.iter().all(|c| c.points >= 2), "{:?}", fit.channels);
    assert!(model.error.is_finite());
}

/// Both curves of the file at once (`--curve-column frequency_Hz`): read as
/// two curves keyed 5 and 20 Hz (29 and 28 rows, as read one at a time
/// above), each run at its own frequency (the rig's curve key sets
/// `rig.parameters.frequency`; the runs record no frequency channel, so
/// each takes its key from its scenario), and compared curve by curve: the
/// comparison has one fit per frequency, and the 20 Hz run is not the 5 Hz
/// one (its cycles are 4x shorter, so its series is not the same). A
/// column that is not a condition is an error naming the conditions.
#[test]
fn both_frequencies_of_the_long_format_file_are_compared_at_once() {
    let overrides: Vec<String> = LAB_LOAD
        .iter()
        .map(|s| s.to_string())
        .chain(["rig.parameters.cycles=4".into(), "rig.parameters.max_axial_strain=0.6".into()])
        .collect();
    let rig = rig_kind(&scenario::load(&quick(), &overrides).unwrap()).unwrap();
    let data = MeasuredData::read(sun2016(), rig, Some("frequency_Hz")).unwrap();
    let keyed: Vec<(String, usize)> =
        data.curves().iter().map(|c| (c.key().map_or("-".into(), |k| k.label()), c.len())).collect();
    assert_eq!(keyed, [("5 Hz".to_string(), 29), ("20 Hz".to_string(), 28)]);
    let e = MeasuredData::read(sun2016(), rig, Some("load_cycles")).unwrap_err().to_string();
    assert!(e.contains("'load_cycles'") && e.contains("'frequency_Hz'"), "{e}");

    let cache = scratch("triaxial_both_frequencies_cache");
    let evaluator = Evaluator::new(&quick(), overrides, data, &cache).unwrap();
    let model = {
        let _cores = Cores::take(1);
        evaluator.evaluate("model", &[], None).unwrap()
    };
    println!("{}", ballast::diagnose::report::comparison_text(&model.comparison));
    let labels: Vec<&str> = model.comparison.curves.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["5 Hz", "20 Hz"]);
    assert_eq!(model.runs.len(), 2);
    let series = |k: usize| std::fs::read_to_string(model.runs[k].join("series.csv")).unwrap();
    assert_ne!(series(0), series(1));
    assert!(
        model.comparison.curves.iter().all(|c| c.main.points >= 3),
        "{:?}",
        model.comparison.curves.iter().map(|c| c.main.points).collect::<Vec<_>>()
    );
}

/// Bad layouts of a long-format file: a quantity the rig does not read, a
/// strain that is not a number, and a missing condition column are errors
/// naming the file, the line, the column and the value.
#[test]
fn bad_long_format_files_name_line_column_and_value() {
    let dir = scratch("triaxial_bad_long_format");
    let rig = rig_kind(&scenario::load(&quick(), &LAB_LOAD.map(String::from)).unwrap()).unwrap();
    let header = "quantity,confining_pressure_kPa,max_deviator_stress_kPa,frequency_Hz,load_cycles,strain";
    let cases = [
        (
            "quantity.csv",
            format!("{header}\naxial_strain,30,230,5,1,0.01\nshear_strain,30,230,5,2,0.02\n"),
            "line 3, column 'quantity'",
            "'shear_strain'",
        ),
        (
            "strain.csv",
            format!("{header}\naxial_strain,30,230,5,1,0.01\naxial_strain,30,230,5,2,lots\n"),
            "line 3, column 'strain'",
            "'lots'",
        ),
        (
            "condition.csv",
            "quantity,confining_pressure_kPa,load_cycles,strain\naxial_strain,30,1,0.01\n".to_string(),
            "column 'frequency_Hz'",
            "missing",
        ),
    ];
    for (name, text, location, value) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let e = MeasuredData::read(&path, rig, None).unwrap_err();
        assert!(e.file.ends_with(name) && e.location.contains(location), "{e}");
        assert!(e.message.contains(value), "{e}");
    }
}

/// Bad loads, each refused before anything is written, naming the rig file,
/// the key, the value and what is allowed: q_min above q_max (the cyclic
/// load's sinusoid min above its max), a frequency whose period is under 20
/// time steps (5 kHz at dt = 2e-5 s is 10 steps), a confining pressure of 0
/// and below (the wall servos' stress target).
#[test]
fn bad_triaxial_loads_are_refused_before_anything_is_written() {
    let cases: [(&str, &str, &str); 4] = [
        ("rig.parameters.q_min_kpa=80", "drive.cyclic_load.force.max", "not above min"),
        ("rig.parameters.frequency=5000", "drive.cyclic_load.force.frequency", "at most 2500"),
        ("rig.parameters.confining_pressure_kpa=0", "drive.servo_0.servo.target", "> 0 Pa"),
        ("rig.parameters.confining_pressure_kpa=-10", "drive.servo_0.servo.target", "falls to -10000"),
    ];
    for (k, (set, key, allowed)) in cases.iter().enumerate() {
        let out = scratch(&format!("triaxial_bad_load_{k}"));
        let run = out.join("run");
        let outcome = scenario::load(&quick(), &[set.to_string()])
            .map_err(anyhow::Error::from)
            .and_then(|loaded| run_rig(&loaded, &RunOptions { out: run.clone(), threads: 1, ..Default::default() }));
        let e = outcome.err().unwrap_or_else(|| panic!("{set} was accepted")).to_string();
        assert!(e.contains("triaxial_cell.toml") && e.contains(key) && e.contains(allowed), "{set}: {e}");
        assert!(!run.join("series.csv").exists() && !run.join("summary.json").exists(), "{set}: output written");
    }
}
