//! The run cache on disk: a `compare` killed while its run writes leaves
//! a temporary folder, never an entry, and the next `compare` makes the run
//! again; `ballast cache list` and `prune` see and remove what is there; a
//! cache folder that cannot be written is refused by name.

use crate::util::measured::measured;
use crate::util::{Cores, scratch};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/direct_shear_quick.toml")
}

fn ballast() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ballast"))
}

fn compare(measured: &Path, cache: &Path, out: &Path) -> Command {
    let mut command = ballast();
    command.arg("compare").arg(scenario()).arg("--measured").arg(measured);
    command.arg("--cache").arg(cache).arg("--out").arg(out);
    command
}

fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

fn cache_command(args: &[&str], cache: &Path) -> String {
    let output = ballast().arg("cache").args(args).arg("--cache").arg(cache).output().unwrap();
    assert!(output.status.success(), "{}", text(&output));
    text(&output)
}

/// Folders of the cache: (finished entries, temporary folders).
fn folders(cache: &Path) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let all: Vec<PathBuf> =
        std::fs::read_dir(cache).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()).collect();
    all.into_iter().partition(|p| !p.file_name().unwrap().to_string_lossy().starts_with(".tmp-"))
}

/// A `compare` SIGKILLed while its run writes series.csv into the cache
/// leaves only a temporary folder: no entry, and `cache list` counts none.
/// The next `compare` makes the run (the entry appears, finished), and
/// `cache list` shows one entry with its size. `prune --older-than 1d`
/// removes a folder last written two days ago and keeps the fresh entry;
/// `prune --all` empties the cache.
#[test]
fn killed_run_is_never_a_cache_entry_and_list_and_prune_see_the_cache() {
    let file = measured("cache_kill", &scenario(), &["simulation.seed=99"], &["shear_stress_kPa"], 0.02);
    let dir = scratch("cache_kill");
    let cache = dir.join("cache");
    let _cores = Cores::take(1);
    let mut child =
        compare(&file, &cache, &dir.join("out")).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let start = Instant::now();
    let writing = |cache: &Path| {
        cache.is_dir()
            && folders(cache)
                .1
                .iter()
                .any(|t| std::fs::read_to_string(t.join("series.csv")).is_ok_and(|s| s.lines().count() > 3))
    };
    while !writing(&cache) {
        assert!(child.try_wait().unwrap().is_none(), "compare ended before its run could be killed");
        assert!(start.elapsed() < Duration::from_secs(300));
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL, midway through the run's outputs
    child.wait().unwrap();
    let (entries, temporaries) = folders(&cache);
    assert!(entries.is_empty(), "a killed run became an entry: {entries:?}");
    assert_eq!(temporaries.len(), 1);
    let listing = cache_command(&["list"], &cache);
    assert!(listing.contains("0 entries") && listing.contains("1 unfinished"), "{listing}");

    let output = compare(&file, &cache, &dir.join("out")).output().unwrap();
    assert!(output.status.success(), "{}", text(&output));
    let (entries, _) = folders(&cache);
    assert_eq!(entries.len(), 1, "the rerun made its run: {entries:?}");
    let summary = std::fs::read_to_string(entries[0].join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"test complete\""));
    let listing = cache_command(&["list"], &cache);
    assert!(listing.contains("1 entries") && listing.contains("direct_shear_quick"), "{listing}");
    assert!(listing.contains(&entries[0].file_name().unwrap().to_string_lossy().to_string()), "{listing}");

    // The killed run's temporary folder, backdated two days.
    let stale = folders(&cache).1[0].clone();
    let two_days_ago = SystemTime::now() - Duration::from_secs(2 * 86400);
    std::fs::File::open(&stale).unwrap().set_modified(two_days_ago).unwrap();
    let pruned = cache_command(&["prune", "--older-than", "1d"], &cache);
    assert!(pruned.contains("removed 1 folders"), "{pruned}");
    assert!(!stale.exists() && entries[0].exists());
    let pruned = cache_command(&["prune", "--all"], &cache);
    assert!(pruned.contains("removed 1 folders"), "{pruned}");
    assert_eq!(folders(&cache), (vec![], vec![]));
}

/// A cache folder that cannot be made (its parent is a file) is refused
/// before anything runs: exit 2, naming the folder and --cache.
#[test]
fn unwritable_cache_folder_is_refused_by_name() {
    let dir = scratch("cache_unwritable");
    let blocker = dir.join("not_a_folder");
    std::fs::write(&blocker, "a file").unwrap();
    let cache = blocker.join("cache");
    let file = dir.join("measured.csv");
    std::fs::write(&file, "shear_displacement_mm,shear_stress_kPa,normal_stress_kPa\n0,0,100\n1,50,100\n2,80,100\n")
        .unwrap();
    let output = compare(&file, &cache, &dir.join("out")).output().unwrap();
    let message = text(&output);
    assert_eq!(output.status.code(), Some(2), "{message}");
    for part in [cache.to_string_lossy().as_ref(), "--cache", "cannot be created"] {
        assert!(message.contains(part), "'{part}' missing from: {message}");
    }
    let output = ballast().args(["cache", "list", "--cache"]).arg(&cache).output().unwrap();
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(text(&output).contains("--cache"), "{}", text(&output));
}
