//! Same scenario and seed give bitwise the same state with 1 or 2 threads,
//! and a checkpoint written at step k and resumed continues bit for bit as
//! the uninterrupted run, through the library and through `ballast run`.

use crate::util::scratch;
use ballast::replay::{Checkpoint, CheckpointView, Schedule, state_hash};
use ballast::scenario;
use ballast::world::World;
use std::path::Path;
use std::process::Command;

/// Spheres, clumps and scanned stones on a lattice, falling into a box and
/// onto each other, with EPSD rolling resistance.
fn mixed_scenario() -> scenario::LoadedScenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/settle.toml");
    let overrides = [
        "fill.0.count=60",
        "fill.0.arrangement=\"lattice\"",
        "simulation.duration=0.05",
        "interaction.0.rolling=\"epsd\"",
        "interaction.0.rolling_friction=0.1",
    ]
    .map(String::from);
    scenario::load(&path, &overrides).unwrap()
}

fn world_of(loaded: &scenario::LoadedScenario) -> World {
    scenario::build_world(loaded).unwrap().world
}

fn run_with_threads(threads: usize, steps: u64) -> String {
    let loaded = mixed_scenario();
    let mut world = world_of(&loaded);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| world.run(steps)).unwrap();
    assert!(world.pair_results().iter().any(|r| r.is_touching()), "the test must exercise contacts");
    state_hash(&world)
}

/// 30,000 steps of a mixed scenario (spheres, clumps, scanned stones, EPSD
/// rolling resistance, in contact) give the same state hash on one thread and
/// on two: forces are reduced per body in a fixed order.
#[test]
fn one_and_two_threads_give_the_same_state() {
    let one = run_with_threads(1, 30_000);
    let two = run_with_threads(2, 30_000);
    assert_eq!(one, two);
}

/// A checkpoint saved at step 12,000 and run 18,000 steps more gives the
/// state hash of 30,000 steps run straight.
#[test]
fn resumed_checkpoint_continues_bit_for_bit() {
    let loaded = mixed_scenario();
    let mut straight = world_of(&loaded);
    straight.run(30_000).unwrap();
    assert!(straight.pair_results().iter().any(|r| r.is_touching()), "the test must exercise contacts");

    let mut first = world_of(&loaded);
    first.run(12_000).unwrap();
    let file = scratch("replay_checkpoint").join("checkpoint.bin");
    CheckpointView { scenario: &loaded.text, world: &first, rig: &(), schedule: Schedule::default() }
        .save(&file)
        .unwrap();
    drop(first);
    let mut resumed: Checkpoint<()> = Checkpoint::load(&file).unwrap();
    resumed.world.run(18_000).unwrap();
    std::fs::remove_file(&file).ok();
    assert_eq!(state_hash(&straight), state_hash(&resumed.world));
}

fn ballast_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ballast"))
}
fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}
fn summary_hash(dir: &Path) -> String {
    summary(dir)["state_hash"].as_str().unwrap().to_string()
}

/// `ballast run` of 40 lattice spheres settling (scenarios/settle.toml)
/// for `duration` s with `args` into `out`, quietly; its output.
fn settle_run(duration: f64, args: &[&str], out: &Path) -> std::process::Output {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/settle.toml");
    let duration = format!("simulation.duration={duration}");
    ballast_command()
        .arg("run")
        .arg(&scenario)
        .args(["--set", "fill.0.count=40", "--set", "fill.0.arrangement=lattice", "--set", &duration])
        .args(args)
        .args(["--quiet", "--out"])
        .arg(out)
        .output()
        .unwrap()
}

/// Through `ballast run`: a run resumed on one thread from the checkpoint
/// another wrote on two threads at step 12,000 ends with that run's state
/// hash, and its series starts after t = 0.
#[test]
fn cli_resume_matches_the_uninterrupted_run() {
    let straight = scratch("replay_straight");
    assert!(settle_run(0.15, &["--threads", "2", "--checkpoint-at-step", "12000"], &straight).status.success());
    let resumed = scratch("replay_resumed");
    let checkpoint = straight.join("checkpoint_12000.bin");
    let resume = ["--threads", "1", "--resume", checkpoint.to_str().unwrap()];
    assert!(settle_run(0.15, &resume, &resumed).status.success());
    assert_eq!(summary_hash(&straight), summary_hash(&resumed));
    // The series of the resumed run continues where the checkpoint was taken.
    let series = std::fs::read_to_string(resumed.join("series.csv")).unwrap();
    let first_time: f64 = series.lines().nth(1).unwrap().split(',').next().unwrap().parse().unwrap();
    assert!(first_time > 0.0);
    for dir in [straight, resumed] {
        std::fs::remove_dir_all(dir).ok();
    }
}

/// A resume under a scenario that sets another `simulation.dt` continues
/// at that step and says so (a shorter step through a stage that blew up);
/// without one it keeps the checkpoint's (the test above). Checked: the
/// summary's step is the new one, the run still ends at its duration, and
/// the warning names both steps.
#[test]
fn a_resume_under_another_time_step_continues_at_it() {
    let first = scratch("replay_dt_first");
    assert!(settle_run(0.05, &["--threads", "1", "--checkpoint-at-step", "2000"], &first).status.success());
    let dt = summary(&first)["dt_s"].as_f64().unwrap();
    let resumed = scratch("replay_dt_resumed");
    let checkpoint = first.join("checkpoint_2000.bin");
    let half_step = format!("simulation.dt={:e}", dt / 2.0);
    let resume = ["--set", &half_step, "--threads", "1", "--resume", checkpoint.to_str().unwrap()];
    let output = settle_run(0.05, &resume, &resumed);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let after = summary(&resumed);
    println!("{stderr}first dt {dt:e}, resumed at {}", after["dt_s"]);
    assert_eq!(after["dt_s"].as_f64().unwrap(), dt / 2.0);
    assert!((after["simulated_time_s"].as_f64().unwrap() - 0.05).abs() <= dt, "{after}");
    assert!(stderr.contains("continues at simulation.dt"), "{stderr}");
    for dir in [first, resumed] {
        std::fs::remove_dir_all(dir).ok();
    }
}
