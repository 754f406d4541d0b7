//! `ballast sweep`'s input and its runs: a `--vary` key the scenario does
//! not have, an empty value list or a value the scenario refuses are named
//! before anything runs; a point run by the local executor's worker
//! processes is bitwise the run made in this process.

use crate::util::{Cores, scratch};
use ballast::run_cache::RunCache;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/direct_shear_quick.toml")
}

fn sweep(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ballast"))
        .arg("sweep")
        .arg(scenario())
        .args(args)
        .arg("--cache")
        .arg(dir.join("cache"))
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--quiet")
        .output()
        .unwrap()
}

fn assert_refused(output: &Output, parts: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "an input error exits with 2: {stderr}");
    for part in parts {
        assert!(stderr.contains(part), "'{part}' missing from: {stderr}");
    }
}

/// A key the scenario does not have (a typo of a rig key; a key in no
/// section), an empty value list, an empty value in a list, and a value the
/// scenario's checks refuse: each exits 2 naming --vary, the key and the
/// value, and writes no table.
#[test]
fn bad_vary_input_is_named_before_anything_runs() {
    let dir = scratch("sweep_bad_input");
    let typo = sweep(&dir, &["--vary", "rig.normal_stres_kpa=50,100"]);
    assert_refused(&typo, &["--vary rig.normal_stres_kpa", "has no key 'rig.normal_stres_kpa'"]);
    let nowhere = sweep(&dir, &["--vary", "simulation.bogus=1"]);
    assert_refused(&nowhere, &["--vary simulation.bogus", "has no key"]);
    let empty = sweep(&dir, &["--vary", "rig.normal_stress_kpa="]);
    assert_refused(&empty, &["--vary rig.normal_stress_kpa", "value list '' is empty"]);
    let hole = sweep(&dir, &["--vary", "rig.normal_stress_kpa=50,,100"]);
    assert_refused(&hole, &["--vary rig.normal_stress_kpa", "empty value"]);
    let refused = sweep(&dir, &["--vary", "rig.normal_stress_kpa=50,-5"]);
    assert_refused(&refused, &["--vary rig.normal_stress_kpa=-5", "allowed: a finite value > 0"]);
    let no_seeds = sweep(&dir, &["--vary", "rig.normal_stress_kpa=50", "--seeds", "0"]);
    assert_refused(&no_seeds, &["--seeds", "'0'"]);
    assert!(!dir.join("out/sweep.csv").exists(), "bad input writes no table");
}

/// One point run by `ballast sweep --jobs 2` (a worker process) has the
/// state hash of the same run made in this process (the library's
/// executor): bitwise the same whatever the executor.
#[test]
fn worker_process_run_is_bitwise_the_in_process_run() {
    let dir = scratch("sweep_executors");
    let _cores = Cores::take(1);
    let output = sweep(&dir, &["--vary", "rig.normal_stress_kpa=150", "--jobs", "2"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let hash = |entry: &Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(entry.join("summary.json")).unwrap()).unwrap();
        v["state_hash"].as_str().unwrap().to_string()
    };
    let entries: Vec<PathBuf> = std::fs::read_dir(dir.join("cache"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("summary.json").is_file())
        .collect();
    assert_eq!(entries.len(), 1);
    let loaded = ballast::scenario::load(&scenario(), &["rig.normal_stress_kpa=150".to_string()]).unwrap();
    let in_process = RunCache::open(&dir.join("cache_in_process")).unwrap().run(&loaded, None, 1).unwrap();
    assert!(!in_process.hit);
    assert_eq!(hash(&entries[0]), hash(&in_process.dir));
}
