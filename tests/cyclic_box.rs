//! The quick cyclic sleeper box (scenarios/cyclic_box_quick.toml): sleeper
//! settlement under repeated load grows at a falling rate; seed 004's shape
//! study under one load on one box; resumes from the prepared specimen; and
//! input the rig must refuse.
//!
//! The shape test asserts seed 004's order on the means of six specimens
//! (seeds 5 to 10) of each model after 10 cycles: spheres > spheres with
//! rolling resistance > clumps > scanned stones, with spheres > clumps on
//! every specimen and a falling rate on every model's mean curve. Means of
//! six, not one specimen: at this scale (260 stones of one volume) one
//! specimen's settlement scatters about as much as the models differ, and
//! the smallest margin asserted (rolling resistance over clumps, 2.2 mm) is
//! about 1.2 standard errors of the means.
//!
//! Rolling resistance acts on every contact of a sphere (walls and sleeper
//! too), as seed 004's eq 3 sums it over all of a grain's contacts, and the
//! beds are deposited at a low sliding friction (`rig.preparation_friction`).
//! The per-specimen numbers, and what the alternatives to both choices gave,
//! are in docs/seeds.md §5.5.

use crate::util::{run_rig, scratch};
use ballast::error::InputError;
use ballast::run::RunOptions;
use ballast::scenario;
use std::path::{Path, PathBuf};

fn scenario_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cyclic_box_quick.toml")
}

/// Seed 004's model 2: its eq 3 sums the rolling torque over every contact
/// of a grain, so the spheres resist rolling on each other, on the walls
/// and on the sleeper (a DEM particle in the seed) alike.
const ROLLING: [&str; 6] = [
    "interaction.0.rolling=constant",
    "interaction.0.rolling_friction=0.5",
    "interaction.1.rolling=constant",
    "interaction.1.rolling_friction=0.5",
    "interaction.2.rolling=constant",
    "interaction.2.rolling_friction=0.5",
];
const CLUMPS: [&str; 1] = ["fill.0.shapes={clump=1}"];
const SCANNED: [&str; 1] = ["fill.0.shapes={stone_004=1,stone_012=1,stone_014=1,stone_020=1}"];

/// Runs the quick box with overrides on one thread, optionally from a
/// prepared specimen; returns the whole summary and the output folder.
fn cycle(name: &str, overrides: &[&str], specimen: Option<&Path>) -> (serde_json::Value, PathBuf) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(&scenario_path(), &overrides).unwrap();
    let out = scratch(&format!("cyclic_{name}"));
    let options =
        RunOptions { out: out.clone(), threads: 1, resume: specimen.map(Path::to_path_buf), ..Default::default() };
    let start = std::time::Instant::now();
    let outcome = run_rig(&loaded, &options).unwrap();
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
    assert!(permanent[n - 1] > permanent[0], "{name}: settlement must grow: {permanent:?}");
    let third = n / 3;
    let early = permanent[third - 1] / third as f64;
    let late = (permanent[n - 1] - permanent[n - 1 - third]) / third as f64;
    println!("{name:8} mean settlement per cycle: first third {early:.2} mm, last third {late:.2} mm");
    assert!(late < early, "{name}: the rate must fall: {early:.3} mm/cycle early, {late:.3} late; {permanent:?}");
    assert!(early > 0.0, "{name}: the first cycles must settle: {permanent:?}");
}

/// The specimens (seeds) every model is run on.
const SEEDS: std::ops::RangeInclusive<u64> = 5..=10;

/// The mean of curves of equal length.
fn mean_curve(curves: &[Vec<f64>]) -> Vec<f64> {
    let n = curves.len() as f64;
    (0..curves[0].len()).map(|i| curves.iter().map(|c| c[i]).sum::<f64>() / n).collect()
}

#[test]
fn settlement_grows_at_a_falling_rate_and_orders_the_shape_models() {
    let models: [(&str, &[&str]); 4] =
        [("spheres", &[]), ("rolling", &ROLLING), ("clumps", &CLUMPS), ("scanned", &SCANNED)];
    let mut jobs: Vec<(usize, u64, Vec<String>)> = Vec::new();
    for seed in SEEDS {
        for (m, (_, set)) in models.iter().enumerate() {
            let set = set.iter().map(|s| s.to_string()).chain([format!("simulation.seed={seed}")]).collect();
            jobs.push((m, seed, set));
        }
    }
    // Two at a time, each on one thread.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<(usize, Vec<f64>)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some((m, seed, set)) = jobs.get(k) else { return done };
                        let name = format!("{}{seed}", models[*m].0);
                        let set: Vec<&str> = set.iter().map(String::as_str).collect();
                        let (summary, _) = cycle(&name, &set, None);
                        let r = &summary["results"];
                        // The same solid volume in every model (equal stones, equal count).
                        let volume = number(r, "stone_volume_m3");
                        assert!((volume / 260.0 / 1.4137e-5 - 1.0).abs() < 0.01, "{name}: stone volume {volume} m^3");
                        assert_eq!(r["broken_bonds"], 0);
                        let permanent = per_cycle(r);
                        assert_eq!(permanent.len(), 10, "{name}: ten cycles complete");
                        assert!(permanent[9] > 0.0, "{name}: the sleeper must settle: {permanent:?}");
                        done.push((k, permanent));
                    }
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().unwrap()).collect()
    });
    // Each model's curves in seed order (jobs run seed by seed).
    results.sort_by_key(|(k, _)| *k);
    let mut by_model: Vec<Vec<(u64, Vec<f64>)>> = vec![Vec::new(); models.len()];
    for (k, curve) in results {
        let (m, seed, _) = &jobs[k];
        by_model[*m].push((*seed, curve));
    }
    let mut means = Vec::new();
    for ((name, _), of_model) in models.iter().zip(&by_model) {
        let curves: Vec<Vec<f64>> = of_model.iter().map(|(_, c)| c.clone()).collect();
        let mean = mean_curve(&curves);
        assert_grows_at_a_falling_rate(&format!("{name} (mean)"), &mean);
        means.push(mean[9]);
    }
    let [spheres, rolling, clumps, scanned] = [means[0], means[1], means[2], means[3]];
    println!(
        "mean settlement after 10 cycles, specimens {SEEDS:?}: spheres {spheres:.2} mm, spheres + rolling \
         resistance {rolling:.2}, clumps {clumps:.2}, scanned stones {scanned:.2} (seed 004: 108 > 58 > 27 > 14 mm, \
         at 20, 310, 74 and 122 cycles)"
    );
    for ((seed, sphere), (_, clump)) in by_model[0].iter().zip(&by_model[2]) {
        assert!(sphere[9] > clump[9], "seed {seed}: spheres must settle more than clumps: {sphere:?} vs {clump:?}");
    }
    // Measured: rolling resistance 0.69 of the spheres' mean and 1.32 of the
    // clumps', clumps 0.53 of the spheres', stones 0.69 of the clumps'.
    assert!(rolling < 0.85 * spheres, "rolling resistance must cut the spheres' settlement: {rolling} vs {spheres}");
    assert!(
        rolling > 1.15 * clumps,
        "spheres with rolling resistance must settle more than clumps: {rolling} vs {clumps}"
    );
    assert!(clumps < 0.75 * spheres, "clumps must settle well below spheres: {clumps} vs {spheres}");
    assert!(scanned < 0.9 * clumps, "scanned stones must settle below clumps: {scanned} vs {clumps}");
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

/// Three sleepers under two rails (seed 004's track panel on the quick box,
/// the load on the rails): 6 cm sleepers 3 cm apart, 2 cm steel rails.
const RAILS: [&str; 5] = [
    "rig.sleepers=3",
    "rig.sleeper_gap=0.03",
    "rig.sleeper_size=[0.06, 0.2, 0.06]",
    "rig.rails={count=2, size=[0.28, 0.02, 0.02], spacing=0.12, material=\"steel\"}",
    "rig.load.amplitude=2500",
];

/// Rails take the load to the sleepers through rapier contacts: at rest
/// before cycling (no preload here) the sleepers' seats and any stones under
/// the rails carry the rails' weight (statics, 2 %); the sleepers settle (on
/// the mean: on this coarse bed one of three may heave a little); a
/// run resumed from the prepared specimen continues bit for bit (rapier's
/// contact state is in the checkpoint).
#[test]
fn rails_carry_their_weight_to_the_sleepers_and_resume_bit_for_bit() {
    let overrides: Vec<&str> = RAILS.iter().copied().chain(["rig.cycles=3"]).collect();
    let (first, out) = cycle("rails", &overrides, None);
    let r = &first["results"];
    let seats: Vec<f64> =
        r["rail_load_per_sleeper_at_rest_kN"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let carried = 1e3 * (seats.iter().sum::<f64>() + number(r, "stone_support_of_rails_at_rest_kN"));
    let weight = number(r, "rail_mass_kg") * 9.81;
    println!("rails: weight {weight:.2} N, carried {carried:.2} N (seats {seats:?} kN)");
    assert!((carried / weight - 1.0).abs() < 0.02, "the rails' weight {weight} N must be carried: {carried} N");
    assert!(seats.iter().all(|&f| f >= 0.0), "seats push only: {seats:?}");
    assert!(number(r, "permanent_settlement_mm") > 0.0, "the sleepers settle: {}", r["settlement_per_sleeper_mm"]);
    let (again, _) = cycle("rails_again", &overrides, Some(&out.join("specimen.bin")));
    assert_eq!(first["state_hash"], again["state_hash"], "a resumed run with rails continues bit for bit");
}

/// A checkpoint written while the bed is still deposited at the preparation
/// friction resumes with that friction (the resumed scenario's laws are the
/// test's) and continues bit for bit.
#[test]
fn resumes_bit_for_bit_from_a_checkpoint_during_the_preparation() {
    let loaded = scenario::load(&scenario_path(), &["rig.cycles=1".to_string()]).unwrap();
    let step = 5_000; // 0.1 s: the stones are still falling
    let out = scratch("cyclic_midprep");
    let options = RunOptions { out: out.clone(), threads: 1, checkpoint_at_step: Some(step), ..Default::default() };
    let straight = run_rig(&loaded, &options).unwrap();
    let checkpoint = out.join(format!("checkpoint_{step}.bin"));
    let resumed = run_rig(
        &loaded,
        &RunOptions {
            out: scratch("cyclic_midprep_resumed"),
            threads: 1,
            resume: Some(checkpoint),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(straight.summary["status"], "test complete");
    assert_eq!(straight.summary["state_hash"], resumed.summary["state_hash"], "the resumed preparation must not drift");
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
fn rails_that_cannot_lie_on_the_sleepers_are_refused() {
    let rails = |table: &str| format!("rig.rails={{{table}, material=\"steel\"}}");
    // One sleeper: a rail on it would tip over.
    let e = load_error(&[&rails("count=2, size=[0.28, 0.02, 0.02], spacing=0.12")]);
    println!("{e}");
    assert_eq!(e.location, "rig.rails.count");
    assert_names(&e, &["cyclic_box_quick.toml", "rig.sleepers is 1", "2 or more sleepers"]);
    // The three sleepers of `RAILS`, with the rails given.
    let refused = |table: &str| {
        let rails = rails(table);
        let overrides: Vec<&str> = RAILS[..3].iter().copied().chain([rails.as_str()]).collect();
        load_error(&overrides)
    };
    let e = refused("count=2, size=[0.3, 0.02, 0.02], spacing=0.12");
    println!("{e}");
    assert_eq!(e.location, "rig.rails.size");
    assert_names(&e, &["0.3 m long", "box length 0.28 m"]);
    let e = refused("count=2, size=[0.1, 0.02, 0.02], spacing=0.12");
    println!("{e}");
    assert_eq!(e.location, "rig.rails.size");
    assert_names(&e, &["do not reach the middle of the end sleepers", "0.18 m apart"]);
    let e = refused("count=2, size=[0.28, 0.02, 0.02], spacing=0.25");
    println!("{e}");
    assert_eq!(e.location, "rig.rails.spacing");
    assert_names(&e, &["is 0.25 m", "span 0.27 m", "sleeper length 0.2 m"]);
}

#[test]
fn a_specimen_region_larger_than_the_box_is_refused() {
    // The region is checked against the box when the rig is built, before
    // the output folder is touched.
    let loaded =
        scenario::load(&scenario_path(), &["fill.0.region=[[0.0, 0.0, 0.0], [0.4, 0.2, 1.6]]".to_string()]).unwrap();
    let out = scratch("cyclic_region");
    let e = run_rig(&loaded, &RunOptions { out: out.clone(), threads: 1, ..Default::default() }).unwrap_err();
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

#[test]
fn a_negative_preparation_friction_is_refused() {
    let e = load_error(&["rig.preparation_friction=-0.3"]);
    println!("{e}");
    assert_eq!(e.location, "rig.preparation_friction");
    assert_names(&e, &["cyclic_box_quick.toml", "is -0.3", ">= 0"]);
}
