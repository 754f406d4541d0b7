//! Rig inputs that cannot work are rejected before anything runs, with a
//! message naming the file, the key and the value: impossible direct shear
//! geometry, gradings whose fractions do not sum to 100 %, and the repose and
//! bulk density rigs' own checks (specimens outside the cylinder or box,
//! structures the stones would pass through, non-finite values).

use ballast::scenario;
use std::path::Path;

/// A small direct shear box (150 x 150 mm, halves of 50 mm).
const SHEAR: &str = r#"
[simulation]
name = "shear"
duration = 1.0

[[material]]
name = "ballast"
youngs_modulus = 5.0e7
poisson_ratio = 0.25
density = 2700.0

[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
density = 7850.0

[[interaction]]
materials = ["ballast", "ballast"]
restitution = 0.5
friction = 0.7

[[interaction]]
materials = ["ballast", "steel"]
restitution = 0.5
friction = 0.01

[[shape]]
name = "sphere"
kind = "sphere"
radius = 0.008

[[fill]]
material = "ballast"
shapes = { sphere = 1 }
count = 100
sieve_sizes_mm = [20.0, 16.0, 12.0]
percent_passing = [100.0, 50.0, 0.0]
region = [[0.0, 0.0, 0.0], [0.15, 0.15, 0.25]]

[rig]
kind = "direct_shear"
length = 0.15
width = 0.15
lower_height = 0.05
upper_height = 0.05
wall_material = "steel"
normal_stress_kpa = 100.0
shear_velocity = 0.05
shear_displacement = 0.015
plate_start_height = 0.26
"#;

/// A small repose cylinder (radius 60 mm, height 300 mm) on a floor.
const REPOSE: &str = r#"
[simulation]
name = "repose"
duration = 1.0

[[material]]
name = "stone"
youngs_modulus = 2.0e7
poisson_ratio = 0.25
density = 2600.0

[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
density = 7850.0

[[material]]
name = "floor"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
density = 7850.0

[[interaction]]
materials = ["stone", "stone"]
restitution = 0.5
friction = 0.5

[[interaction]]
materials = ["stone", "steel"]
restitution = 0.5
friction = 0.3

[[interaction]]
materials = ["stone", "floor"]
restitution = 0.5
friction = 0.8

[[shape]]
name = "sphere"
kind = "sphere"
radius = 0.005

[[fill]]
material = "stone"
shapes = { sphere = 1 }
count = 100
region = [[-0.042, -0.042, 0.0], [0.042, 0.042, 0.3]]

[rig]
kind = "repose"
cylinder_radius = 0.06
cylinder_height = 0.3
wall_material = "steel"
floor_material = "floor"
lift_speed = 0.1
"#;

/// A small bulk density box (120 mm cube, walls to 360 mm).
const BULK: &str = r#"
[simulation]
name = "bulk"
duration = 1.0

[[material]]
name = "stone"
youngs_modulus = 2.0e7
poisson_ratio = 0.25
density = 2600.0

[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
density = 7850.0

[[interaction]]
materials = ["stone", "stone"]
restitution = 0.5
friction = 0.3

[[interaction]]
materials = ["stone", "steel"]
restitution = 0.5
friction = 0.3

[[shape]]
name = "sphere"
kind = "sphere"
radius = 0.006

[[fill]]
material = "stone"
shapes = { sphere = 1 }
count = 100
region = [[0.0, 0.0, 0.0], [0.12, 0.12, 0.36]]

[rig]
kind = "bulk_density"
length = 0.12
width = 0.12
height = 0.12
wall_height = 0.36
wall_material = "steel"
"#;

fn error_of(text: &str, file: &str) -> String {
    scenario::parse(text, Path::new(file), &[]).expect_err("the scenario must be rejected").to_string()
}

/// `text` with `old` replaced by `new`, which must be there exactly once.
fn with(text: &str, old: &str, new: &str) -> String {
    assert_eq!(text.matches(old).count(), 1, "{old:?} must occur once");
    text.replace(old, new)
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "error message {message:?} should mention {part:?}");
    }
}

/// The three scenarios the other tests break (direct shear, repose, bulk
/// density) load.
#[test]
fn the_base_scenarios_load() {
    for (text, file) in [(SHEAR, "shear.toml"), (REPOSE, "repose.toml"), (BULK, "bulk.toml")] {
        scenario::parse(text, Path::new(file), &[]).unwrap_or_else(|e| panic!("{file}: {e}"));
    }
}

/// A direct shear fill longer than the box, above the plate's start, or
/// reaching into a lower block is refused, naming the file, the region, the
/// limit and the axis.
#[test]
fn direct_shear_specimen_larger_than_the_box_is_rejected() {
    // Longer than the 0.15 m box.
    let text = with(SHEAR, "[0.15, 0.15, 0.25]]", "[0.2, 0.15, 0.25]]");
    let message = error_of(&text, "shear.toml");
    assert_mentions(&message, &["shear.toml", "fill[0].region", "0.2", "0.15", "along x"]);
    // Above the plate's start (0.26 m).
    let text = with(SHEAR, "[0.15, 0.15, 0.25]]", "[0.15, 0.15, 0.4]]");
    assert_mentions(&error_of(&text, "shear.toml"), &["shear.toml", "fill[0].region", "0.4", "0.26", "along z"]);
    // Reaching into a lower block.
    let text = with(SHEAR, "wall_material = \"steel\"", "wall_material = \"steel\"\nlower_block = \"steel\"");
    assert_mentions(
        &error_of(&text, "shear.toml"),
        &["shear.toml", "fill[0].region", "[0.0, 0.0, 0.0]", "above the lower block", "0.05"],
    );
}

/// A gap between the halves of half the smaller half's height or more is
/// refused at `rig.gap` with its value.
#[test]
fn direct_shear_gap_of_half_the_height_or_more_is_rejected() {
    for gap in ["0.05", "0.08"] {
        let text = with(SHEAR, "plate_start_height = 0.26", &format!("plate_start_height = 0.26\ngap = {gap}"));
        assert_mentions(&error_of(&text, "shear.toml"), &["shear.toml", "rig.gap", gap, "smaller half height"]);
    }
}

/// A shear displacement of the box length or more is refused at
/// `rig.shear_displacement` with the value and the length.
#[test]
fn direct_shear_displacement_of_the_box_length_or_more_is_rejected() {
    for u in ["0.15", "0.2"] {
        let text = with(SHEAR, "shear_displacement = 0.015", &format!("shear_displacement = {u}"));
        assert_mentions(&error_of(&text, "shear.toml"), &["shear.toml", "rig.shear_displacement", u, "0.15"]);
    }
}

/// A grading whose largest sieve passes only 90 % is refused at
/// `fill[0].percent_passing`, naming the sieve and the sum it makes.
#[test]
fn grading_that_does_not_reach_100_percent_is_rejected() {
    let text = with(SHEAR, "percent_passing = [100.0, 50.0, 0.0]", "percent_passing = [90.0, 50.0, 0.0]");
    let message = error_of(&text, "shear.toml");
    // The key as the scenario names it, the value and the sum it makes.
    assert_mentions(&message, &["shear.toml", "fill[0].percent_passing", "90", "20 mm", "sum to 90 %", "100 %"]);
}

/// A grading of which 5 % passes the smallest sieve is refused: the tail must
/// close at 0 %.
#[test]
fn grading_that_does_not_close_at_0_percent_is_rejected() {
    let text = with(SHEAR, "percent_passing = [100.0, 50.0, 0.0]", "percent_passing = [100.0, 50.0, 5.0]");
    let message = error_of(&text, "shear.toml");
    assert_mentions(
        &message,
        &["shear.toml", "fill[0].percent_passing", "5 % passes the smallest sieve (12 mm)", "0 %"],
    );
}

/// A repose fill whose corners lie outside the cylinder (0.0707 m from the
/// axis of a 0.06 m cylinder), or above it, is refused, naming the region and
/// the limit.
#[test]
fn repose_specimen_outside_the_cylinder_is_rejected() {
    // Corners 0.0707 m from the axis, outside the 0.06 m cylinder.
    let text = with(REPOSE, "[[-0.042, -0.042, 0.0], [0.042, 0.042, 0.3]]", "[[-0.05, -0.05, 0.0], [0.05, 0.05, 0.3]]");
    let message = error_of(&text, "repose.toml");
    assert_mentions(&message, &["repose.toml", "fill[0].region", "0.05", "0.0707", "rig.cylinder_radius = 0.06"]);
    // Above the cylinder.
    let text = with(REPOSE, "[0.042, 0.042, 0.3]]", "[0.042, 0.042, 0.35]]");
    assert_mentions(&error_of(&text, "repose.toml"), &["repose.toml", "fill[0].region", "0.35", "0.3"]);
}

/// A floor material without a law with the stones, or one that does not
/// exist, is refused at `rig.floor_material`, naming it and the materials
/// there are.
#[test]
fn repose_structure_without_a_law_with_the_stones_is_rejected() {
    let text = with(REPOSE, "materials = [\"stone\", \"floor\"]", "materials = [\"floor\", \"floor\"]");
    let message = error_of(&text, "repose.toml");
    assert_mentions(&message, &["repose.toml", "rig.floor_material", "'floor'", "[\"stone\", \"floor\"]"]);
    let text = with(REPOSE, "floor_material = \"floor\"", "floor_material = \"wood\"");
    assert_mentions(&error_of(&text, "repose.toml"), &["repose.toml", "rig.floor_material", "'wood'", "steel"]);
}

/// Repose settings that cannot work (a non-finite or negative lift speed, a
/// zero cylinder radius, a fit range that falls, 4 segments) are refused at
/// their key with the value and what is allowed.
#[test]
fn repose_values_that_cannot_work_are_rejected() {
    for (old, new, key, value) in [
        ("lift_speed = 0.1", "lift_speed = inf", "rig.lift_speed", "inf"),
        ("lift_speed = 0.1", "lift_speed = nan", "rig.lift_speed", "NaN"),
        ("lift_speed = 0.1", "lift_speed = -0.1", "rig.lift_speed", "-0.1"),
        ("cylinder_radius = 0.06", "cylinder_radius = 0.0", "rig.cylinder_radius", "0"),
        ("lift_speed = 0.1", "lift_speed = 0.1\nfit_range = [0.8, 0.2]", "rig.fit_range", "[0.8, 0.2]"),
        ("lift_speed = 0.1", "lift_speed = 0.1\nsegments = 4", "rig.segments", "4"),
    ] {
        let message = error_of(&with(REPOSE, old, new), "repose.toml");
        assert_mentions(&message, &["repose.toml", key, value, "allowed"]);
    }
}

/// A bulk density fill outside the box, sideways or above the walls, is
/// refused, naming the region and the limit; a wall height of 0.1 m, a NaN
/// height and a non-finite or negative compaction stress are refused at their
/// key with the value and what is allowed.
#[test]
fn bulk_density_specimen_outside_the_box_and_bad_values_are_rejected() {
    let text = with(BULK, "[0.12, 0.12, 0.36]]", "[0.12, 0.2, 0.36]]");
    assert_mentions(&error_of(&text, "bulk.toml"), &["bulk.toml", "fill[0].region", "0.2", "0.12", "along y"]);
    let text = with(BULK, "wall_height = 0.36", "wall_height = 0.3");
    assert_mentions(&error_of(&text, "bulk.toml"), &["bulk.toml", "fill[0].region", "0.36", "0.3", "along z"]);
    for (old, new, key, value) in [
        ("wall_height = 0.36", "wall_height = 0.1", "rig.wall_height", "0.1"),
        ("height = 0.12\n", "height = nan\n", "rig.height", "NaN"),
        (
            "wall_material = \"steel\"",
            "wall_material = \"steel\"\ncompaction_stress_kpa = inf",
            "rig.compaction_stress_kpa",
            "inf",
        ),
        (
            "wall_material = \"steel\"",
            "wall_material = \"steel\"\ncompaction_stress_kpa = -5.0",
            "rig.compaction_stress_kpa",
            "-5",
        ),
    ] {
        let message = error_of(&with(BULK, old, new), "bulk.toml");
        assert_mentions(&message, &["bulk.toml", key, value, "allowed"]);
    }
}
