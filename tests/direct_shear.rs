//! The quick direct shear rig (scenarios/direct_shear_quick.toml): one
//! specimen prepared and compacted, then sheared at three normal stresses
//! and with rolling resistance, each from the same prepared specimen; and
//! the servo over a clump specimen (scenarios/direct_shear_shapes_quick.toml).

use crate::util::{run_rig, scratch};
use ballast::run::RunOptions;
use ballast::scenario;
use std::path::{Path, PathBuf};

fn scenario_path() -> PathBuf {
    shipped("direct_shear_quick.toml")
}

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

/// Runs the quick rig with overrides, optionally from a prepared specimen;
/// returns the summary's results.
fn shear(name: &str, overrides: &[&str], specimen: Option<&Path>) -> (serde_json::Value, PathBuf) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(&scenario_path(), &overrides).unwrap();
    let out = scratch(&format!("shear_{name}"));
    let options = RunOptions { out: out.clone(), resume: specimen.map(Path::to_path_buf), ..Default::default() };
    let outcome = run_rig(&loaded, &options).unwrap();
    assert_eq!(outcome.summary["status"], "test complete", "{name}: {}", outcome.summary);
    (outcome.summary["results"].clone(), out)
}

fn number(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {v}"))
}

#[test]
fn peak_rises_with_normal_stress_rolling_resistance_raises_friction_and_the_servo_holds() {
    let (at_100, prepared) = shear("100", &[], None);
    let specimen = prepared.join("specimen.bin");
    assert!(specimen.exists(), "the prepared specimen is kept");
    let (at_50, _) = shear("50", &["rig.normal_stress_kpa=50"], Some(&specimen));
    let (at_200, _) = shear("200", &["rig.normal_stress_kpa=200"], Some(&specimen));
    let peaks: Vec<f64> = [&at_50, &at_100, &at_200].iter().map(|r| number(r, "peak_shear_stress_kPa")).collect();
    println!("peak shear stress at 50 / 100 / 200 kPa: {peaks:?}");
    assert!(peaks[0] < peaks[1] && peaks[1] < peaks[2], "peak shear stress must rise with normal stress: {peaks:?}");

    // Servo: the normal stress stays within 2 % of its target while shearing
    // (after the first tenth of the displacement).
    for r in [&at_50, &at_100, &at_200] {
        let deviation = number(r, "normal_stress_worst_deviation");
        println!("worst normal stress deviation {:.2} %", 100.0 * deviation);
        assert!(deviation < 0.02, "servo off by {:.1} %", 100.0 * deviation);
    }

    // Rolling resistance (EPSD, mu_r = 0.3) on the same specimen.
    let rolling = ["interaction.0.rolling=epsd", "interaction.0.rolling_friction=0.3"];
    let (with_rolling, _) = shear("rolling", &rolling, Some(&specimen));
    let (plain, rolling_angle) =
        (number(&at_100, "peak_friction_angle_deg"), number(&with_rolling, "peak_friction_angle_deg"));
    println!("peak friction angle: spheres {plain:.1} deg, with rolling resistance {rolling_angle:.1} deg");
    assert!(rolling_angle > plain + 1.0, "rolling resistance must raise the peak friction angle");
}

/// Clumps of four spheres: each sub-sphere's dashpot carries its whole
/// stone's mass, so the plate's stress jumps more with its velocity than
/// over spheres; the servo cuts its gains for that (before, the stress
/// alternated step by step between the target and 6 % above it).
#[test]
fn the_servo_holds_a_clump_specimen_within_2_percent() {
    let loaded =
        scenario::load(&shipped("direct_shear_shapes_quick.toml"), &["fill.0.shapes={ clump = 1 }".to_string()])
            .unwrap();
    let out = scratch("shear_clumps");
    let outcome = run_rig(&loaded, &RunOptions { out, threads: 1, ..Default::default() }).unwrap();
    assert_eq!(outcome.summary["status"], "test complete", "{}", outcome.summary);
    let results = &outcome.summary["results"];
    let deviation = number(results, "normal_stress_worst_deviation");
    println!("clumps: worst normal stress deviation {:.2} %", 100.0 * deviation);
    assert!(deviation < 0.02, "servo off by {:.1} % over clumps", 100.0 * deviation);
}
