//! `ballast preview`: the rig and its stones drawn and checked without a
//! time step, in seconds, with `run`'s input errors.

use crate::util::scratch;
use std::path::Path;
use std::process::{Command, Output};

fn ballast_preview(out: &Path, scenario: &str, overrides: &[&str]) -> Output {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut command = Command::new(env!("CARGO_BIN_EXE_ballast"));
    command.arg("preview").arg(manifest.join("scenarios").join(scenario)).arg("--out").arg(out);
    for assignment in overrides {
        command.arg("--set").arg(assignment);
    }
    command.output().expect("the ballast binary starts")
}

/// The wall time the preview prints, s.
fn wall_time(stdout: &str) -> f64 {
    let line = stdout.lines().find(|l| l.starts_with("wall time ")).expect("a wall time line");
    line.split_whitespace().nth(2).and_then(|s| s.parse().ok()).expect("seconds")
}

#[test]
fn preview_draws_and_checks_every_quick_rig_in_seconds() {
    let dir = scratch("preview_quick");
    for (scenario, parts) in [
        ("direct_shear_quick.toml", &["lower_half", "upper_half", "top_plate"][..]),
        ("push_test_quick.toml", &["sleeper"][..]),
        ("cyclic_box_quick.toml", &["sleeper"][..]),
        ("repose_quick.toml", &[][..]),
        ("bulk_density_quick.toml", &[][..]),
    ] {
        let out = dir.join(scenario);
        let output = ballast_preview(&out, scenario, &[]);
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success(), "{scenario}: {stdout}{}", String::from_utf8_lossy(&output.stderr));
        assert!(wall_time(&stdout) < 10.0, "{scenario}: {stdout}");
        assert!(stdout.contains("0 errors"), "{scenario}: {stdout}");
        for file in ["preview.svg", "preview_parts.vtk", "preview_stones.vtk", "preview_checks.txt"] {
            assert!(out.join(file).is_file(), "{scenario}: {file} written");
        }
        let svg = std::fs::read_to_string(out.join("preview.svg")).unwrap();
        for view in ["front (x-z)", "side (y-z)", "top (x-y)", "isometric"] {
            assert!(svg.contains(view), "{scenario}: view {view}");
        }
        for part in parts {
            assert!(svg.contains(part), "{scenario}: part {part} labelled");
        }
        let checks = std::fs::read_to_string(out.join("preview_checks.txt")).unwrap();
        assert!(stdout.contains(checks.trim_end()), "{scenario}: the checks printed are the ones written");
    }
    let svg = std::fs::read_to_string(dir.join("direct_shear_quick.toml/preview.svg")).unwrap();
    assert!(svg.contains(">150 mm<") && svg.contains(">350 mm<"), "the shear box's dimensions are marked");
}

#[test]
fn preview_reports_a_small_box_as_a_warning_and_still_draws() {
    let out = scratch("preview_small_box").join("out");
    let output = ballast_preview(
        &out,
        "direct_shear_quick.toml",
        &["fill.0.count=20", "fill.0.sieve_sizes_mm=[40.0, 16.0, 12.0]"],
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    assert!(stdout.contains("WARNING  specimen size: box width 150 mm / d_max 40.0 mm"), "{stdout}");
    assert!(out.join("preview.svg").is_file());
}

#[test]
fn preview_refuses_bad_input_as_run_does_and_writes_nothing() {
    let out = scratch("preview_bad_input").join("out");
    let output =
        ballast_preview(&out, "direct_shear_quick.toml", &["fill.0.region=[[0.0, 0.0, 0.0], [0.2, 0.15, 0.34]]"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    for part in
        ["direct_shear_quick.toml", "fill[0].region", "[0.2, 0.15, 0.34]", "reaches outside the direct shear box"]
    {
        assert!(stderr.contains(part), "'{part}' missing from: {stderr}");
    }
    assert!(!out.exists(), "nothing written");
}
