//! The cyclic triaxial cell with a membrane (`rigs/triaxial_cell_membrane.toml`,
//! issue 17) on its quick scenario (`scenarios/triaxial_membrane_quick.toml`:
//! the 320 spheres, seed 3, laws and loads of the walls' quick cell inside a
//! 3 mm rubber membrane of 32 x 20 facets): consolidation read inside the
//! specimen, the membrane's share of the confinement against its
//! hoop-tension estimate, the permanent strain per cycle beside the walls'
//! on the same specimen seed, and `compare` against the Sun et al. (2016)
//! long-format file. One membrane cyclic run (~45 s on one core) serves the
//! first three tests; with the walls' run and the compare run the file takes
//! ~90 s on two cores.

use crate::util::{Cores, run_rig, scratch};
use ballast::compare::MeasuredData;
use ballast::diagnose::evaluate::{Evaluator, rig_kind};
use ballast::run::RunOptions;
use ballast::scenario;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

fn membrane_quick() -> PathBuf {
    scenario_path("triaxial_membrane_quick.toml")
}

/// Runs a scenario with `overrides` on one core; its summary's results.
fn run(scenario: &Path, name: &str, overrides: &[&str]) -> Value {
    let out = scratch(name);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(scenario, &overrides).unwrap();
    run_rig(&loaded, &RunOptions { out: out.clone(), threads: 1, ..Default::default() }).unwrap();
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    summary["results"].clone()
}

/// The membrane cell's quick cyclic run (6 cycles), shared by three tests:
/// its consolidation is the same as a run stopped at cycle 0.
fn membrane_run() -> &'static Value {
    static RUN: OnceLock<Value> = OnceLock::new();
    RUN.get_or_init(|| run(&membrane_quick(), "triaxial_membrane_cyclic", &[]))
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// As consolidation ends (its full 1 s), sigma3 = 30 kPa is held within
/// +-2 % where it is measured: the stones' force on the top platen over
/// the nominal area (seed 3: 30.45 kPa; at rest this is the applied load
/// by the platen's balance, the membrane ring's pull included) and the
/// Love-Weber radial stress of every stone over the volume the membrane
/// encloses (29.67 kPa: p plus the membrane's shares, +0.41 and -1.04
/// kPa, test below). 2 % is the bound. The specimen's middle (a
/// cylinder of 0.75 radius over 0.2-0.7 of the height, as the walls' test
/// reads) is printed, not asserted: it reads 25.0 kPa radial and 25.0 kPa
/// axial, 17 % low, while the walls' cell reads 29.96 there (see the
/// ignored test below).
#[test]
fn membrane_consolidation_holds_sigma3_inside_the_specimen() {
    let at = &membrane_run()["stage_end_probes"]["consolidate"];
    let target = 30.0;
    let all = number(&at["radial_stress_all_kPa"]);
    let platen = number(&at["axial_stress_kPa"]);
    println!(
        "sigma3 {target} kPa: Love-Weber radial over the enclosed volume {all:.3}, platen {platen:.3}; middle: \
         radial {:.3}, axial {:.3} kPa; height {:.2} mm (built {:.1}); unit weight {:.2} kN/m3, volumetric strain in \
         consolidation {:.4}",
        number(&at["radial_stress_inside_kPa"]),
        number(&at["axial_stress_inside_kPa"]),
        number(&at["height_mm"]),
        1e3 * number(&at["height_built"]),
        number(&at["unit_weight_kN_m3"]),
        number(&at["volumetric_strain"]),
    );
    assert!((all - target).abs() <= 0.02 * target, "Love-Weber radial stress {all} kPa");
    assert!((platen - target).abs() <= 0.02 * target, "platen stress {platen} kPa");
}

/// The reading in the specimen's middle: the Love-Weber radial
/// stress there within +-2 % of sigma3. Ignored: with the membrane it is
/// 25.0 kPa after the rig's 1 s of consolidation (seed 3), 17 % low,
/// while the whole specimen reads 29.7: the stress is not uniform once the
/// mould is gone (the fill, loose at 13.7 kN/m^3, compacts by 16 % of its
/// volume as the membrane closes on it, and the outer stones carry more).
/// Measured at stop 27 (`--set rig.parameters.cycles=1`): not time (3 s of
/// consolidation read 25.1 as 1 s did), not the rubber's stiffness (E / 10:
/// 23.2), not one seed (seeds 4 and 5: 22.6 and 24.9); the middle's
/// porosity is the walls' cell's (0.51 and 0.50), so the 16 % is the
/// membrane pressed into the boundary's voids, and the stress it carries
/// stays in the outer stones.
#[ignore = "the membrane cell's middle reads 17 % below sigma3 (see the header)"]
#[test]
fn membrane_consolidation_holds_sigma3_in_the_middle() {
    let at = &membrane_run()["stage_end_probes"]["consolidate"];
    let inside = number(&at["radial_stress_inside_kPa"]);
    assert!((inside - 30.0).abs() <= 0.6, "Love-Weber radial stress in the middle {inside} kPa");
}

/// The membrane's share of the confinement as consolidation ends: the
/// stones' Love-Weber radial stress over the enclosed volume against the
/// applied cell pressure p. At rest it is p + elastic + ends exactly
/// (`Membrane::radial_shares`, the membrane's own virial; the test
/// tests/membrane.rs uses, to 1 %) where the platens carry no radial force;
/// here the stone-steel friction is 0.4, so the platens' friction adds its
/// own radial share and the consolidation has motion left: 2 % (seed 3:
/// 29.67 against 29.37 kPa, +1.0 %). The membrane's measured correction,
/// elastic + ends (-0.63 kPa: the rings carry part of p to the platens),
/// is printed beside the thin-walled estimate E t (e_theta + nu e_z) /
/// ((1 - nu^2) a) from the mean facet strains (-0.26 kPa: the membrane,
/// wrapped into the gaps between stones, is in hoop compression on the
/// mean, while its elements' exact share is +0.41).
#[test]
fn membrane_share_of_the_confinement_against_the_hoop_estimate() {
    let at = &membrane_run()["stage_end_probes"]["consolidate"];
    let p = number(&at["radial_stress_kPa"]);
    let all = number(&at["radial_stress_all_kPa"]);
    let elastic = number(&at["membrane_elastic_share_kPa"]);
    let ends = number(&at["membrane_end_share_kPa"]);
    let hoop = number(&at["membrane_hoop_stress_kPa"]);
    println!(
        "p {p:.3} kPa; stones (Love-Weber over the enclosed volume) {all:.3} kPa, membrane share {:.3} kPa measured \
         (elastic {elastic:.3}, ends {ends:.3}); p + shares {:.3} kPa, rel {:.3e}; hoop-tension estimate {hoop:.3} kPa \
         (hoop strain {:.4})",
        all - p,
        p + elastic + ends,
        all / (p + elastic + ends) - 1.0,
        number(&at["membrane_hoop_strain"]),
    );
    assert_eq!(p, 30.0);
    assert!((all / (p + elastic + ends) - 1.0).abs() < 0.02, "{all} against {}", p + elastic + ends);
}

/// Membrane against segmented walls on the same specimen seed (3): the
/// quick cyclic run's permanent axial strain at each cycle's minimum q,
/// printed side by side. Physics says only that with either boundary it
/// grows every cycle (a ratchet under a one-way load never recovers a
/// cycle's permanent strain); the falling rate asserted for the walls
/// (tests/triaxial_cell.rs) is printed here for the membrane, not asserted:
/// its increments on seed 3 are 2.6, 1.8, 1.8, 2.2 % (the membrane cell
/// bulges where the walls stay flat, and 6 cycles do not settle it).
#[test]
fn membrane_against_walls_permanent_strain_per_cycle() {
    let membrane = membrane_run();
    let walls = run(&scenario_path("triaxial_cyclic_quick.toml"), "triaxial_membrane_walls", &[]);
    let strains = |r: &Value| -> Vec<f64> { serde_json::from_value(r["permanent_axial_strain"].clone()).unwrap() };
    let (m, w) = (strains(membrane), strains(&walls));
    println!("cycle  membrane  walls (permanent axial strain)");
    for k in 0..m.len().max(w.len()) {
        let show = |v: &[f64]| v.get(k).map_or("-".to_string(), |x| format!("{x:.5}"));
        println!("{:5}  {:8}  {:8}", k + 1, show(&m), show(&w));
    }
    let increments = |v: &[f64]| -> Vec<f64> { v.windows(2).map(|d| d[1] - d[0]).collect() };
    println!("increments: membrane {:?}\n            walls    {:?}", increments(&m), increments(&w));
    println!(
        "volumetric: membrane {}\n            walls    {}",
        membrane["permanent_volumetric_strain"], walls["permanent_volumetric_strain"]
    );
    for (name, v) in [("membrane", &m), ("walls", &w)] {
        assert!(v.len() >= 5, "{name}: {v:?}");
        assert!(increments(v).iter().all(|&d| d > 0.0), "{name}: the permanent strain fell: {v:?}");
    }
}

/// `compare` runs the membrane cell at the lab's conditions (sigma3 30,
/// q 45-230 kPa, 4 cycles at 5 Hz) against the 5 Hz curve of the
/// long-format file, as tests/triaxial_cell.rs does for the walls: the
/// file's 29 rows at those conditions load through the membrane rig's
/// [compare], the permanent axial strain at each whole cycle is compared
/// (at least 3 points), the rig's compared channel is the membrane's
/// volumetric strain, and the error is finite.
#[test]
fn membrane_cell_compare_runs_against_the_long_format_file() {
    let lab = ["rig.parameters.q_min_kpa=45", "rig.parameters.q_max_kpa=230"].map(String::from);
    let rig = rig_kind(&scenario::load(&membrane_quick(), &lab).unwrap()).unwrap();
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/sun2016/cyclic_triaxial_30kPa_230kPa_5Hz_20Hz.csv");
    let data = MeasuredData::read(file, rig, None).unwrap();
    assert_eq!((data.curves().len(), data.curves()[0].len()), (1, 29));
    assert!(rig.compared().iter().any(|c| c.column() == "volumetric_strain"));
    let mut overrides = lab.to_vec();
    overrides.extend(["rig.parameters.cycles=4", "rig.parameters.max_axial_strain=0.6"].map(String::from));
    let cache = scratch("triaxial_membrane_compare_cache");
    let evaluator = Evaluator::new(&membrane_quick(), overrides, data, &cache).unwrap();
    let model = {
        let _cores = Cores::take(1);
        evaluator.evaluate("membrane", &[], None).unwrap()
    };
    println!("{}", ballast::diagnose::report::comparison_text(&model.comparison));
    let fit = &model.comparison.curves[0];
    assert_eq!(fit.main.column, "permanent_axial_strain");
    assert!(fit.main.points >= 3, "{} points", fit.main.points);
    assert!(model.error.is_finite());
}

/// Bad membranes for this specimen, refused before anything is written,
/// naming the rig file or the scenario, the key and what is allowed: 16
/// segments (facets of longest edge 27 mm, above the 21 mm stones: they would
/// pass between the nodes), a 1 mm membrane (its nodes too light for the
/// stone-rubber contact at dt = 2e-5 s: its stable step is 1.7e-5 s), and
/// a cell pressure of 0.
#[test]
fn bad_membrane_cells_are_refused_before_anything_is_written() {
    let cases: [(&str, &str, &str); 3] = [
        ("rig.parameters.membrane_segments=16", "membrane.membrane.segments", "allowed: at most"),
        ("rig.parameters.membrane_thickness=0.001", "simulation.dt", "allowed: dt <="),
        ("rig.parameters.confining_pressure_kpa=0", "drive.cell_pressure.pressure", "falls to 0 Pa"),
    ];
    for (k, (set, key, allowed)) in cases.iter().enumerate() {
        let out = scratch(&format!("triaxial_membrane_bad_{k}")).join("run");
        let outcome = scenario::load(&membrane_quick(), &[set.to_string()])
            .map_err(anyhow::Error::from)
            .and_then(|loaded| run_rig(&loaded, &RunOptions { out: out.clone(), threads: 1, ..Default::default() }));
        let e = outcome.err().unwrap_or_else(|| panic!("{set} was accepted")).to_string();
        println!("{set}: {e}");
        assert!(e.contains("triaxial") && e.contains(key) && e.contains(allowed), "{set}: {e}");
        assert!(!out.join("series.csv").exists() && !out.join("summary.json").exists(), "{set}: output written");
    }
}
