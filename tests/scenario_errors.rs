//! Malformed scenarios fail with a message that names the file, the key or
//! line, the value and what is allowed.

use ballast::scenario;
use std::path::Path;

const GOOD: &str = r#"
[simulation]
name = "t"
duration = 0.1

[[material]]
name = "rock"
youngs_modulus = 1e7
poisson_ratio = 0.25
density = 2600

[[interaction]]
materials = ["rock", "rock"]
restitution = 0.5
friction = 0.5

[[shape]]
name = "ball"
kind = "sphere"
radius = 0.01

[[fill]]
material = "rock"
shapes = { ball = 1 }
count = 10
region = [[0, 0, 0], [0.2, 0.2, 0.2]]

[rig]
kind = "settle"
"#;

fn error_of(text: &str) -> String {
    scenario::parse(text, Path::new("bad.toml"), &[]).expect_err("the scenario must be rejected").to_string()
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "error message {message:?} should mention {part:?}");
    }
}

/// The scenario the other tests break loads.
#[test]
fn the_good_scenario_loads() {
    scenario::parse(GOOD, Path::new("good.toml"), &[]).unwrap();
}

/// A misspelt key (`raduis`) is refused, naming the file, the key and the
/// keys expected (`radius` among them).
#[test]
fn unknown_key_is_named_with_its_line() {
    let text = GOOD.replace("radius = 0.01", "raduis = 0.01");
    let message = error_of(&text);
    assert_mentions(&message, &["bad.toml", "raduis", "radius"]);
}

/// A negative radius is refused at `shape[0].radius` with the value and
/// "> 0".
#[test]
fn negative_radius_is_rejected_with_the_allowed_range() {
    let message = error_of(&GOOD.replace("radius = 0.01", "radius = -0.01"));
    assert_mentions(&message, &["bad.toml", "shape[0].radius", "-0.01", "> 0"]);
}

/// A restitution of 0, above 1 or negative is refused with the value and
/// "0 < e <= 1".
#[test]
fn restitution_outside_zero_one_is_rejected() {
    for e in ["0", "1.5", "-0.2"] {
        let message = error_of(&GOOD.replace("restitution = 0.5", &format!("restitution = {e}")));
        assert_mentions(&message, &["bad.toml", "interaction[0].restitution", e, "0 < e <= 1"]);
    }
}

/// A negative friction is refused with the value and ">= 0".
#[test]
fn negative_friction_is_rejected() {
    let message = error_of(&GOOD.replace("friction = 0.5", "friction = -0.1"));
    assert_mentions(&message, &["bad.toml", "interaction[0].friction", "-0.1", ">= 0"]);
}

/// A material pair without an interaction is refused, naming the pair.
#[test]
fn missing_interaction_names_the_pair() {
    let text = GOOD.replace("materials = [\"rock\", \"rock\"]", "materials = [\"rock\", \"steel\"]").replace(
        "[[shape]]",
        "[[material]]\nname = \"steel\"\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\ndensity = 7850\n\n[[shape]]",
    );
    let message = error_of(&text);
    assert_mentions(&message, &["bad.toml", "[\"rock\", \"rock\"]"]);
}

/// A fill of an unknown material is refused, listing the known ones.
#[test]
fn unknown_material_in_a_fill_lists_the_known_ones() {
    let message = error_of(&GOOD.replace("material = \"rock\"", "material = \"granit\""));
    assert_mentions(&message, &["bad.toml", "fill[0].material", "granit", "rock"]);
}

/// A `--set` override with a bad value is refused as the same value in the
/// file is; one without `=` asks for KEY=VALUE.
#[test]
fn override_with_a_bad_value_is_rejected_like_the_file() {
    let err = scenario::parse(GOOD, Path::new("good.toml"), &["interaction.0.friction=-1".to_string()]).unwrap_err();
    assert_mentions(&err.to_string(), &["interaction[0].friction", "-1"]);
    let err = scenario::parse(GOOD, Path::new("good.toml"), &["simulation.duration".to_string()]).unwrap_err();
    assert_mentions(&err.to_string(), &["KEY=VALUE"]);
}

/// An unknown shape kind is refused, listing the kinds.
#[test]
fn unknown_shape_kind_lists_the_kinds() {
    let message = error_of(&GOOD.replace("kind = \"sphere\"", "kind = \"cube\""));
    assert_mentions(&message, &["bad.toml", "cube", "sphere", "clump", "scanned"]);
}

/// A fill falling in turn needs two layers or more, a rig file's stages to
/// wait for it (the built-in rigs deposit at once), and a release ratio
/// between 0 and 1; each refusal names the file, the key and what is allowed.
#[test]
fn a_fill_in_turn_is_refused_where_nothing_would_wait_for_it() {
    let in_turn = |extra: &str| {
        GOOD.replace(
            "region = [[0, 0, 0], [0.2, 0.2, 0.2]]",
            &format!("region = [[0, 0, 0], [0.2, 0.2, 0.2]]\n{extra}"),
        )
    };
    let message = error_of(&in_turn("layers = 2\nrelease = \"in_turn\""));
    assert_mentions(&message, &["bad.toml", "fill[0].release", "\"settle\"", "kind = \"custom\""]);
    let message = error_of(&in_turn("release = \"in_turn\""));
    assert_mentions(&message, &["bad.toml", "fill[0].layers", "is 1", "2 or more"]);
    let message = error_of(&in_turn("release_ratio = 1.5"));
    assert_mentions(&message, &["bad.toml", "fill[0].release_ratio", "1.5", "between 0 and 1"]);
    let message = error_of(&in_turn("release = \"later\""));
    assert_mentions(&message, &["bad.toml", "later", "in_turn"]);
}
