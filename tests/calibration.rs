//! The calibration rigs of seed 000 (docs/seeds.md §1.2) on their quick
//! scenarios: the angle of repose of a lifted cylinder, with and without
//! rolling resistance, and the bulk density of a deposited pack, loose and
//! pressed by a plate.

use crate::util::{run_rig, scratch};
use ballast::run::RunOptions;
use ballast::scenario;
use std::path::{Path, PathBuf};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

/// Runs a scenario with overrides, optionally from a prepared specimen;
/// returns the whole summary and the output folder.
fn run_scenario(file: &str, name: &str, overrides: &[&str], specimen: Option<&Path>) -> (serde_json::Value, PathBuf) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(&scenario_path(file), &overrides).unwrap();
    let out = scratch(&format!("calibration_{name}"));
    let options = RunOptions { out: out.clone(), resume: specimen.map(Path::to_path_buf), ..Default::default() };
    let outcome = run_rig(&loaded, &options).unwrap();
    assert_eq!(outcome.summary["status"], "test complete", "{name}: {}", outcome.summary);
    (outcome.summary, out)
}

fn number(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// The angle refitted here from the surface points the summary lists: the
/// same rule (points within 0.2 .. 0.8 of the heap radius, least squares),
/// computed independently of the rig's code.
fn refit_angle(results: &serde_json::Value) -> f64 {
    let radius = number(results, "heap_radius_mm");
    let points: Vec<(f64, f64)> = results["surface_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .filter(|&(r, _)| r >= 0.2 * radius && r <= 0.8 * radius)
        .collect();
    let n = points.len() as f64;
    let (sr, sz) = points.iter().fold((0.0, 0.0), |(a, b), &(r, z)| (a + r, b + z));
    let (mr, mz) = (sr / n, sz / n);
    let srr: f64 = points.iter().map(|&(r, _)| (r - mr).powi(2)).sum();
    let srz: f64 = points.iter().map(|&(r, z)| (r - mr) * (z - mz)).sum();
    (-srz / srr).atan().to_degrees()
}

/// Spheres with sliding friction only (mu = 0.5) form a low heap; rolling
/// resistance (EPSD, mu_r = 0.3) on the same settled column raises it.
///
/// The band for mu_r = 0, 18..26 deg: frictional spheres without rolling
/// resistance cannot interlock, so their heap stands near the friction angle
/// of a sphere assembly, about 20-26 deg in 3D DEM for mu >= 0.4 (the range
/// quoted in the brief for these rigs, not checked here against a paper;
/// qualitatively Zhou et al. 2001, Phys. Rev. E 64 021301: the angle of
/// monosized spheres rises with both sliding and rolling friction, and heaps
/// without rolling friction are low). The lower edge is
/// widened by 2 deg for the scatter of a heap nine stones in radius (fit
/// R^2 ~ 0.8; seeds 3, 4, 5 of this scenario gave 22.4, 22.6, 23.2 deg, and
/// 29.8, 33.6, 33.1 deg with rolling resistance).
#[test]
fn repose_angle_of_frictional_spheres_and_rolling_resistance_raises_it() {
    let (plain, prepared) = run_scenario("repose_quick.toml", "repose", &[], None);
    let specimen = prepared.join("specimen.bin");
    assert!(specimen.exists(), "the filled, settled cylinder is kept as specimen.bin");
    let rolling = ["interaction.0.rolling=epsd", "interaction.0.rolling_friction=0.3"];
    let (with_rolling, _) = run_scenario("repose_quick.toml", "repose_rolling", &rolling, Some(&specimen));
    let (a, b) = (&plain["results"], &with_rolling["results"]);
    let (angle, angle_rolling) = (number(a, "repose_angle_deg"), number(b, "repose_angle_deg"));
    println!(
        "repose angle: mu_r = 0: {angle:.1} deg (R^2 {:.2}, height {:.0} mm, radius {:.0} mm, {:.1} s); \
         mu_r = 0.3: {angle_rolling:.1} deg (R^2 {:.2}, height {:.0} mm, radius {:.0} mm, {:.1} s)",
        number(a, "fit_r_squared"),
        number(a, "heap_height_mm"),
        number(a, "heap_radius_mm"),
        number(&plain, "loop_wall_time_s"),
        number(b, "fit_r_squared"),
        number(b, "heap_height_mm"),
        number(b, "heap_radius_mm"),
        number(&with_rolling, "loop_wall_time_s"),
    );
    assert!((18.0..=26.0).contains(&angle), "repose angle without rolling resistance {angle:.1} deg outside 18..26");
    assert!(
        angle_rolling > angle + 5.0,
        "rolling resistance must raise the angle by more than 5 deg: {angle:.1} -> {angle_rolling:.1}"
    );
    for (r, total) in [(a, &plain), (b, &with_rolling)] {
        // A heap, not a column: the cylinder came clear, the heap is wider
        // than the cylinder (60 mm) and lower than the settled column.
        assert!(r["cylinder_clear_time_s"].as_f64().is_some(), "the cylinder never came clear: {total}");
        assert!(number(r, "heap_radius_mm") > 60.0 && number(r, "heap_height_mm") < 70.0, "{r}");
        assert!(number(r, "fit_r_squared") > 0.5, "the surface is not a slope: {r}");
        assert!(number(r, "fit_points") >= 20.0, "{r}");
        // At rest when measured.
        assert!(number(r, "translational_energy_over_collapse_peak") < 1e-2, "{r}");
        // The summary's angle is the fit to the surface points it lists.
        let refit = refit_angle(r);
        assert!((refit - number(r, "repose_angle_deg")).abs() < 1e-6, "refit {refit} vs {r}");
    }
    // The rolling-resistant heap is steeper: higher on a smaller base.
    assert!(number(b, "heap_height_mm") > number(a, "heap_height_mm"));
}

/// Bulk density of equal spheres rained into a box: the stones' mass over
/// the box volume up to the top agrees with the same figure computed here
/// from the scenario's inputs and the written results, and the solid
/// fraction lies between random loose (0.55) and random close (0.64)
/// packing of monodisperse spheres. Pressing with a plate to 20 kPa holds
/// the stress and does not loosen the pack.
#[test]
fn bulk_density_of_a_deposited_pack_and_its_compaction() {
    let (loose, prepared) = run_scenario("bulk_density_quick.toml", "bulk", &[], None);
    let r = &loose["results"];
    // Independent figures: 1000 spheres of radius 6 mm and 2600 kg/m^3 (the
    // scenario's inputs) in a 120 x 120 mm box up to the written top height.
    let (count, radius, density, side) = (1000.0, 0.006, 2600.0, 0.12);
    assert_eq!(number(r, "stones_in_box"), count, "every stone stays in the box");
    let volume = count * 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius;
    let top = 1e-3 * number(r, "top_height_mm");
    let container = side * side * top;
    let expected_density = count * density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) / container;
    let bulk = number(r, "bulk_density_kg_m3");
    println!(
        "bulk density {bulk:.1} kg/m^3, solid fraction {:.4} (core {:.4}), top {:.1} mm, {:.1} s",
        number(r, "solid_fraction"),
        number(r, "solid_fraction_core"),
        1e3 * top,
        number(&loose, "loop_wall_time_s")
    );
    assert!((bulk - expected_density).abs() < 1e-9 * expected_density, "{bulk} vs {expected_density}");
    assert!((number(r, "stone_mass_kg") - volume * density).abs() < 1e-12, "{r}");
    let phi = number(r, "solid_fraction");
    assert!((phi - volume / container).abs() < 1e-12, "{phi} vs {}", volume / container);
    assert!((number(r, "porosity") - (1.0 - phi)).abs() < 1e-12);
    assert!((number(r, "particle_density_kg_m3") - density).abs() < 1e-9);
    // The top is the surface of the pack: below the highest possible level,
    // within a few diameters of the box height filled by 1000 stones.
    assert!(top > 0.08 && top < 0.13, "top at {top} m");
    // Between random loose and random close packing, the whole box and its
    // core (where wall and surface layers do not loosen it).
    let core = number(r, "solid_fraction_core");
    for (name, value) in [("solid fraction", phi), ("core solid fraction", core)] {
        assert!((0.55..=0.64).contains(&value), "{name} {value:.4} outside 0.55..0.64");
    }
    assert!(core >= phi - 0.005, "the core ({core:.4}) is not looser than the whole box ({phi:.4})");
    // The series' last row agrees with the summary.
    let series = ballast::output::series::Series::read(prepared.join("series.csv")).unwrap();
    let column = series.column("bulk_density_kg_m3").unwrap();
    assert!((column.last().unwrap() - bulk).abs() < 1e-9 * bulk);

    // Pressed by a plate from the settled pack.
    let specimen = prepared.join("specimen.bin");
    let (pressed, _) =
        run_scenario("bulk_density_quick.toml", "bulk_pressed", &["rig.compaction_stress_kpa=20"], Some(&specimen));
    let p = &pressed["results"];
    println!(
        "pressed to {:.2} kPa: bulk density {:.1} kg/m^3, solid fraction {:.4} (core {:.4})",
        number(p, "plate_stress_kPa"),
        number(p, "bulk_density_kg_m3"),
        number(p, "solid_fraction"),
        number(p, "solid_fraction_core")
    );
    assert_eq!(p["compaction_target_reached"], true, "{p}");
    assert!((number(p, "plate_stress_kPa") - 20.0).abs() < 0.02 * 20.0, "{p}");
    assert!(number(p, "solid_fraction_core") >= core, "pressing loosened the core: {p}");
    assert!((0.55..=0.64).contains(&number(p, "solid_fraction")), "{p}");
}
