//! Runs that survive faults: `ballast run --checkpoint-every` keeps a
//! checkpoint up to date; a run killed with SIGKILL and resumed from it is
//! bitwise the run that was never killed (series.csv byte for byte, state
//! hash); SIGTERM stops a run with a checkpoint and the command that
//! resumes it.
//!
//! The runs continue one prepared specimen of the quick direct shear box,
//! so what is killed is the test stage (the shearing), and the preparation
//! (most of a run's time) is paid once for the module.

use crate::util::{Cores, scratch};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/direct_shear_quick.toml")
}

/// `ballast run` of the quick box on one thread, into `out`.
fn ballast_run(out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_ballast"));
    command.arg("run").arg(scenario()).args(["--quiet", "--threads", "1", "--out"]).arg(out).args(extra);
    command
}

/// The quick box's prepared specimen, made once.
fn specimen() -> &'static Path {
    static SPECIMEN: OnceLock<PathBuf> = OnceLock::new();
    SPECIMEN.get_or_init(|| {
        let out = scratch("fault_specimen");
        let _cores = Cores::take(1);
        let output = ballast_run(&out, &[]).output().unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        out.join("specimen.bin")
    })
}

fn checked(output: Output) -> Output {
    assert!(output.status.success(), "ballast failed: {}", String::from_utf8_lossy(&output.stderr));
    output
}

fn state_hash(out: &Path) -> String {
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["state_hash"].as_str().unwrap().to_string()
}

fn rows(out: &Path) -> usize {
    std::fs::read_to_string(out.join("series.csv")).map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Waits until `child`, running into `out`, has written a checkpoint and
/// at least `min_rows` series rows: it is then well inside the shearing.
fn wait_for_checkpoint(child: &mut Child, out: &Path, min_rows: usize) {
    let start = Instant::now();
    while !(out.join("checkpoint_latest.bin").is_file() && rows(out) >= min_rows) {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be interrupted");
        }
        assert!(start.elapsed() < Duration::from_secs(300), "no checkpoint within 300 s");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A run SIGKILLed in the middle of its shearing (after a checkpoint, and
/// after rows that followed it) and resumed with `--resume
/// checkpoint_latest.bin` into the same folder gives series.csv byte for
/// byte and the state hash of the run never killed: rows written after the
/// checkpoint are cut, not doubled. Bitwise, as determinism promises: no
/// tolerance.
#[test]
fn sigkilled_run_resumes_bitwise_equal_to_the_unbroken_run() {
    // The specimen first: its preparation takes a core of its own, and
    // taking it while holding one deadlocks two tests that each hold one.
    let specimen = specimen().to_str().unwrap();
    let _cores = Cores::take(1);
    let unbroken = scratch("fault_unbroken");
    checked(ballast_run(&unbroken, &["--resume", specimen]).output().unwrap());
    let killed = scratch("fault_killed");
    let mut child = ballast_run(&killed, &["--resume", specimen, "--checkpoint-every", "500"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for_checkpoint(&mut child, &killed, 10);
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(!status.success() && !killed.join("summary.json").exists(), "the run was killed before it finished");
    let before = rows(&killed);
    let checkpoint = killed.join("checkpoint_latest.bin");
    let checkpoint = checkpoint.to_str().unwrap();
    checked(ballast_run(&killed, &["--resume", checkpoint, "--checkpoint-every", "500"]).output().unwrap());
    let series = |dir: &Path| std::fs::read(dir.join("series.csv")).unwrap();
    assert!(before > 0 && before < rows(&unbroken), "killed midway: {before} of {} rows", rows(&unbroken));
    assert!(series(&killed) == series(&unbroken), "series.csv differs from the unbroken run's");
    assert_eq!(state_hash(&killed), state_hash(&unbroken));
}

/// SIGTERM stops a run at its next step: it exits non-zero, writes
/// checkpoint_latest.bin, and prints the command that resumes it; that
/// command, run as printed, finishes the run with the unbroken run's state
/// hash.
#[test]
fn sigterm_writes_a_checkpoint_and_prints_how_to_resume() {
    // The specimen first: its preparation takes a core of its own, and
    // taking it while holding one deadlocks two tests that each hold one.
    let specimen = specimen().to_str().unwrap();
    let _cores = Cores::take(1);
    let unbroken = scratch("fault_term_unbroken");
    checked(ballast_run(&unbroken, &["--resume", specimen]).output().unwrap());
    let out = scratch("fault_term");
    let mut child =
        ballast_run(&out, &["--resume", specimen]).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let start = Instant::now();
    while rows(&out) < 5 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it could be stopped");
        assert!(start.elapsed() < Duration::from_secs(300));
        std::thread::sleep(Duration::from_millis(5));
    }
    // SAFETY: signalling our own child by its id.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) }, 0);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "stopped, not finished nor killed: {stderr}");
    assert!(stderr.contains("stopped by SIGTERM"), "{stderr}");
    assert!(out.join("checkpoint_latest.bin").is_file(), "{stderr}");
    let command = stderr.lines().skip_while(|l| !l.contains("resume the run with")).nth(1).unwrap_or("").trim();
    assert!(command.starts_with("ballast run ") && command.contains("--resume"), "{stderr}");
    // The printed command, with this build's executable for `ballast`.
    let words: Vec<&str> = command.split(' ').collect();
    let resumed = Command::new(env!("CARGO_BIN_EXE_ballast")).args(&words[1..]).output().unwrap();
    checked(resumed);
    assert_eq!(state_hash(&out), state_hash(&unbroken));
    assert_eq!(std::fs::read(out.join("series.csv")).unwrap(), std::fs::read(unbroken.join("series.csv")).unwrap());
}

/// A bad `--checkpoint-every` is refused before anything runs, naming the
/// flag, the value and what is allowed (exit 2, an input error).
#[test]
fn bad_checkpoint_interval_is_named() {
    let out = scratch("fault_bad_interval");
    let output = ballast_run(&out.join("run"), &["--checkpoint-every", "10 minutes"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    for part in ["--checkpoint-every", "'10 minutes'", "30s, 10m, 2h"] {
        assert!(stderr.contains(part), "'{part}' missing from: {stderr}");
    }
    assert!(!out.join("run").exists(), "nothing is written for bad input");
}

/// A numerical blow-up stops the run with its diagnosis and keeps what it
/// wrote: `ballast run` in its own folder, and a run made through the cache
/// (here by `ballast sweep`) in the cache's `.failed-<key>` folder, which
/// the message names, and which `ballast cache list` shows as failed, not
/// as an entry. (settle.toml at 18 Rayleigh times a step blows up at its
/// first contact, within 20 steps.)
#[test]
fn a_blown_up_run_keeps_what_it_wrote_and_says_where() {
    let dir = scratch("fault_blowup");
    let settle = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/settle.toml");
    let ballast = || Command::new(env!("CARGO_BIN_EXE_ballast"));
    let out = dir.join("run");
    let output = ballast()
        .arg("run")
        .arg(&settle)
        .args(["--quiet", "--threads", "1", "--set", "simulation.dt=1e-3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success() && stderr.contains("numerical blow-up"), "{stderr}");
    assert!(stderr.contains(&format!("Results up to the blow-up are in {}", out.display())), "{stderr}");
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    assert_eq!(summary(&out)["status"], "numerical blow-up");
    assert!(rows(&out) > 0, "the rows before the blow-up are kept");

    let cache = dir.join("cache");
    let output = ballast()
        .arg("sweep")
        .arg(&settle)
        .args(["--quiet", "--vary", "simulation.seed=7", "--set", "simulation.dt=1e-3", "--cache"])
        .arg(&cache)
        .arg("--out")
        .arg(dir.join("sweep"))
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let table = std::fs::read_to_string(dir.join("sweep/sweep.csv")).unwrap();
    let kept: Vec<PathBuf> = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(".failed-"))
        .collect();
    assert_eq!(kept.len(), 1, "one failed run kept: {kept:?}");
    assert!(table.contains("numerical blow-up") && table.contains(&kept[0].display().to_string()), "{table}");
    assert_eq!(summary(&kept[0])["status"], "numerical blow-up");
    assert!(!kept[0].join("worker.pid").exists(), "nothing of a run under way is left");
    let listing = ballast().args(["cache", "list", "--cache"]).arg(&cache).output().unwrap();
    let listing = String::from_utf8_lossy(&listing.stdout);
    assert!(listing.contains("(failed)") && listing.contains("0 entries"), "never an entry: {listing}");
}
