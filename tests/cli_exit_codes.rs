//! The `ballast` command's exit status: 2 for input the user must fix,
//! wherever the input is found wrong (loading the scenario, or the rig
//! refusing its specimen once the run has begun), with a message that
//! names the file and the key.

use crate::util::scratch;
use std::path::Path;
use std::process::{Command, Output};

/// `ballast run` on a shipped scenario with `overrides`, writing into a
/// scratch folder.
fn ballast_run(test: &str, scenario: &str, overrides: &[&str]) -> Output {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut command = Command::new(env!("CARGO_BIN_EXE_ballast"));
    command.arg("run").arg(manifest.join("scenarios").join(scenario)).arg("--quiet");
    command.arg("--out").arg(scratch(test).join("out"));
    for assignment in overrides {
        command.arg("--set").arg(assignment);
    }
    command.output().expect("the ballast binary starts")
}

fn assert_input_error(output: &Output, parts: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "an input error exits with 2; stderr: {stderr}");
    for part in parts {
        assert!(stderr.contains(part), "'{part}' missing from: {stderr}");
    }
}

#[test]
fn run_exits_2_when_the_scenario_does_not_load() {
    let output = ballast_run("exit_load", "push_test_quick.toml", &["rig.push_velocity=-1.0"]);
    assert_input_error(&output, &["push_test_quick.toml", "rig.push_velocity", "-1"]);
}

/// The stones of fill 1 are placed across the sleeper: only the rig, once
/// the stones stand in the world, can tell (the scenario loads).
#[test]
fn run_exits_2_when_the_rig_refuses_the_specimen() {
    let region = "fill.1.region=[[-0.5, 0.0, 0.3], [0.5, 0.34, 0.5]]";
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/push_test_quick.toml");
    ballast::scenario::load(&scenario, &[region.to_string()]).expect("the scenario loads");
    let output = ballast_run("exit_rig", "push_test_quick.toml", &[region]);
    assert_input_error(&output, &["push_test_quick.toml", "fill[1].region", "overlaps the sleeper"]);
}
