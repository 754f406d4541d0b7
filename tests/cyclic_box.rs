//! The quick cyclic sleeper box (scenarios/cyclic_box_quick.toml): sleeper
//! settlement under repeated load grows at a falling rate; seed 004's shape
//! study under one load on one box; resumes from the prepared specimen; and
//! input the rig must refuse.
//!
//! Seed 004 finds, in settlement, spheres (108 mm), then spheres with
//! rolling resistance (58 mm), clumps (27 mm) and scanned stones (14 mm). At
//! this scale (260 stones of one volume, 10 cycles) one specimen's
//! settlement scatters more than the models differ, and only rolling
//! resistance stands out on a mean. Runs of 2026-12-15 with this scenario,
//! seeds 5 to 10 (mm after 10 cycles; spheres / rolling (type A, mu_r 0.5)
//! / clumps / scanned): 26.3 / 11.0 / 19.8 / 19.9, 31.1 / 15.9* / 16.8 /
//! 18.4, 11.1 / 16.3 / 14.6 / 12.8, 14.9 / 13.5 / 21.2 / 20.2,
//! 34.7 / 12.9 / 15.8 / 19.9, 30.3 / 10.9 / 24.2 / 27.3 (* seed 6's type-A
//! bed never came to rest under the preload: type A chatters, and the test
//! requires a bed at rest). Means: spheres 24.7 (sd 9.6), clumps 18.7
//! (sd 3.6). A build whose contact arithmetic differed only in rounding
//! gave, for the same seeds, spheres 16.5, 16.8, 28.8, 13.3, 25.7, 28.2 and
//! clumps 25.6, 23.1, 13.6, 17.5, 25.7, 19.8: on one specimen the order of
//! spheres, clumps and scanned stones is chance, and even rolling
//! resistance settled more than spheres on one specimen (seed 7). Earlier
//! variants (20 cycles; beds compacted at 5 to 60 kPa; equal volume by mesh
//! or by sphere composite; a 0.14 m sleeper at 43 kPa) did not order the
//! shapes either: the beds of clumps and stones deposit much looser (0.15 to
//! 0.18 m high against 0.13 m for the same solid volume of spheres), and in
//! a bed four to six stones deep the compaction of those voids competes with
//! their interlocking. So the test asserts what held on the mean of five
//! specimens (rolling resistance well below spheres), checks that every
//! model settles at a falling rate, prints all four, and leaves the full
//! order to the seed-scale scenario (scenarios/seed004_shapes.toml, where
//! after 5 cycles spheres settled 15.2 mm and clumps 6.99 mm: docs/seeds.md
//! §5.1).

use ballast::error::InputError;
use ballast::run::{RunOptions, run};
use ballast::scenario;
use std::path::{Path, PathBuf};

fn scenario_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cyclic_box_quick.toml")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ballast_cyclic_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const ROLLING: [&str; 2] = ["interaction.0.rolling=constant", "interaction.0.rolling_friction=0.5"];
const CLUMPS: [&str; 1] = ["fill.0.shapes={clump=1}"];
const SCANNED: [&str; 1] = ["fill.0.shapes={stone_004=1,stone_012=1,stone_014=1,stone_020=1}"];

/// Runs the quick box with overrides on one thread, optionally from a
/// prepared specimen; returns the whole summary and the output folder.
fn cycle(name: &str, overrides: &[&str], specimen: Option<&Path>) -> (serde_json::Value, PathBuf) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(&scenario_path(), &overrides).unwrap();
    let out = scratch(name);
    let options =
        RunOptions { out: out.clone(), threads: 1, resume: specimen.map(Path::to_path_buf), ..Default::default() };
    let start = std::time::Instant::now();
    let outcome = run(&loaded, &options).unwrap();
    let results = &outcome.summary["results"];
    println!(
        "{name:8} {:5.1} s wall, {} balls: settlement after {} cycles {:.2} mm (max {:.2}), per cycle {:?}",
        start.elapsed().as_secs_f64(),
        outcome.summary["balls"],
        results["cycles_completed"],
        number(results, "permanent_settlement_mm"),
        number(results, "max_settlement_mm"),
        per_cycle(results).iter().map(|s| (s * 100.0).round() / 100.0).collect::<Vec<_>>()
    );
    assert_eq!(outcome.summary["status"], "test complete", "{name}: {}", outcome.summary);
    assert_eq!(results["preload_at_rest"], true, "{name}: the sleeper came to rest before cycling");
    (outcome.summary, out)
}

fn number(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {v}"))
}

fn per_cycle(results: &serde_json::Value) -> Vec<f64> {
    results["permanent_settlement_per_cycle_mm"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

/// Settlement grows with the cycles at a falling rate: more after the last
/// cycle than after the first, and a smaller mean increment per cycle over
/// the last third of the cycles than over the first third.
fn assert_grows_at_a_falling_rate(name: &str, permanent: &[f64]) {
    let n = permanent.len();
    assert_eq!(n, 10, "{name}: ten cycles complete");
    assert!(permanent[n - 1] > permanent[0], "{name}: settlement must grow: {permanent:?}");
    let third = n / 3;
    let early = permanent[third - 1] / third as f64;
    let late = (permanent[n - 1] - permanent[n - 1 - third]) / third as f64;
    println!("{name:8} mean settlement per cycle: first third {early:.2} mm, last third {late:.2} mm");
    assert!(late < early, "{name}: the rate must fall: {early:.3} mm/cycle early, {late:.3} late; {permanent:?}");
    assert!(early > 0.0, "{name}: the first cycles must settle: {permanent:?}");
}

/// Specimens (seeds) on which spheres and spheres with rolling resistance
/// are compared: 5 to 10 but 6 (see the header).
const PAIRED_SEEDS: [u64; 5] = [5, 7, 8, 9, 10];

#[test]
fn settlement_grows_at_a_falling_rate_and_rolling_resistance_cuts_it_on_average() {
    let seed_set = |seed: u64| format!("simulation.seed={seed}");
    let mut jobs: Vec<(String, Vec<String>)> = Vec::new();
    for seed in PAIRED_SEEDS {
        jobs.push((format!("spheres{seed}"), vec![seed_set(seed)]));
        let rolling = ROLLING.iter().map(|s| s.to_string()).chain([seed_set(seed)]).collect();
        jobs.push((format!("rolling{seed}"), rolling));
    }
    jobs.push(("clumps5".into(), CLUMPS.iter().map(|s| s.to_string()).collect()));
    jobs.push(("scanned5".into(), SCANNED.iter().map(|s| s.to_string()).collect()));
    // Two at a time, each on one thread.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<(usize, f64)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some((name, set)) = jobs.get(k) else { return done };
                        let set: Vec<&str> = set.iter().map(String::as_str).collect();
                        let (summary, _) = cycle(name, &set, None);
                        let r = &summary["results"];
                        assert_grows_at_a_falling_rate(name, &per_cycle(r));
                        // The same solid volume in every model (equal stones, equal count).
                        let volume = number(r, "stone_volume_m3");
                        assert!((volume / 260.0 / 1.4137e-5 - 1.0).abs() < 0.01, "{name}: stone volume {volume} m^3");
                        assert_eq!(r["broken_bonds"], 0);
                        done.push((k, number(r, "permanent_settlement_mm")));
                    }
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().unwrap()).collect()
    });
    let settlement = |name: &str| {
        let k = jobs.iter().position(|(n, _)| n == name).unwrap();
        results.iter().find(|(j, _)| *j == k).unwrap().1
    };
    let (mut spheres, mut rolling) = (0.0, 0.0);
    for seed in PAIRED_SEEDS {
        spheres += settlement(&format!("spheres{seed}")) / PAIRED_SEEDS.len() as f64;
        rolling += settlement(&format!("rolling{seed}")) / PAIRED_SEEDS.len() as f64;
    }
    let (clumps, scanned) = (settlement("clumps5"), settlement("scanned5"));
    println!(
        "settlement after 10 cycles: spheres {spheres:.2} mm, spheres + rolling resistance {rolling:.2} mm \
         (means of specimens {PAIRED_SEEDS:?}), clumps {clumps:.2} mm, scanned stones {scanned:.2} mm (specimen 5) \
         (seed 004: 108 > 58 > 27 > 14 mm)"
    );
    // These five specimens give 0.55 of the spheres' mean (single specimens
    // 0.36 to 1.47); 0.75 asks for a clear cut.
    assert!(rolling < 0.75 * spheres, "rolling resistance must cut the mean settlement: {rolling} vs {spheres}");
}

/// The prepared specimen (written when cycling starts) continues bit for bit,
/// and a what-if run from it with a lighter load settles less.
#[test]
fn resumes_from_the_prepared_specimen() {
    let (first, out) = cycle("base", &["rig.cycles=4"], None);
    let specimen = out.join("specimen.bin");
    assert!(specimen.exists(), "the prepared specimen is kept");
    let (again, _) = cycle("again", &["rig.cycles=4"], Some(&specimen));
    assert_eq!(first["state_hash"], again["state_hash"], "a resumed run continues bit for bit");
    assert_eq!(
        first["results"]["permanent_settlement_per_cycle_mm"],
        again["results"]["permanent_settlement_per_cycle_mm"]
    );
    let (lighter, _) = cycle("lighter", &["rig.cycles=4", "rig.load.amplitude=500"], Some(&specimen));
    let (heavy, light) =
        (number(&first["results"], "permanent_settlement_mm"), number(&lighter["results"], "permanent_settlement_mm"));
    println!("after 4 cycles: {heavy:.2} mm at 1.4 kN, {light:.2} mm at 0.5 kN from the same specimen");
    assert!(light < heavy, "a lighter load must settle less: {light} vs {heavy}");
}

fn load_error(overrides: &[&str]) -> InputError {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(&scenario_path(), &overrides).expect_err("the scenario must be refused")
}

fn assert_names(e: &impl std::fmt::Display, parts: &[&str]) {
    let text = e.to_string();
    for part in parts {
        assert!(text.contains(part), "'{part}' missing from: {text}");
    }
}

#[test]
fn a_sleeper_wider_than_the_box_is_refused() {
    let e = load_error(&["rig.sleeper_size=[0.1, 0.3, 0.06]"]);
    println!("{e}");
    assert_eq!(e.location, "rig.sleeper_size");
    assert_names(&e, &["cyclic_box_quick.toml", "[0.1, 0.3, 0.06]", "0.3 m wide", "box width 0.2 m"]);
    // Three sleepers with gaps do not fit the 0.28 m box either.
    let e = load_error(&["rig.sleepers=3", "rig.sleeper_gap=0.02"]);
    println!("{e}");
    assert_eq!(e.location, "rig.sleeper_size");
    assert_names(&e, &["3 sleepers", "0.34", "box length 0.28 m"]);
}

#[test]
fn a_specimen_region_larger_than_the_box_is_refused() {
    // The region is checked against the box when the rig is built, before
    // the output folder is touched.
    let loaded =
        scenario::load(&scenario_path(), &["fill.0.region=[[0.0, 0.0, 0.0], [0.4, 0.2, 1.6]]".to_string()]).unwrap();
    let out = scratch("region");
    let e = run(&loaded, &RunOptions { out: out.clone(), threads: 1, ..Default::default() }).unwrap_err();
    println!("{e}");
    assert_names(&e, &["cyclic_box_quick.toml", "fill[0].region", "0.4", "not inside the box", "0 <= x <= 0.28"]);
    assert!(!out.join("summary.json").exists(), "nothing is written for a refused scenario");
}

#[test]
fn a_load_function_with_non_finite_values_is_refused() {
    let e = load_error(&["rig.load.amplitude=inf"]);
    println!("{e}");
    assert_eq!(e.location, "rig.load.amplitude");
    assert_names(&e, &["is inf", "finite"]);
    let e = load_error(&["rig.load={ kind = \"sinusoid\", min = 100.0, max = nan, frequency = 10.0 }"]);
    println!("{e}");
    assert_eq!(e.location, "rig.load.max");
    assert_names(&e, &["is NaN", "finite"]);
    let e = load_error(&["rig.load={ kind = \"table\", points = [[0.0, 0.0], [0.1, inf]] }"]);
    println!("{e}");
    assert_eq!(e.location, "rig.load.points[1]");
    assert_names(&e, &["[0.1, inf]", "finite"]);
    // A load without cycles needs a duration.
    let e = load_error(&["rig.load={ kind = \"constant\", value = 1000.0 }"]);
    println!("{e}");
    assert_eq!(e.location, "rig.cycles");
    assert_names(&e, &["constant", "test_duration"]);
}
