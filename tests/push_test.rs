//! The single-sleeper lateral push test (scenarios/push_test_quick.toml):
//! the bed is prepared once; the lateral force rises to a plateau, LRF3.5
//! equals the area under the written curve, the end walls are gone before
//! the push and the sleeper sits in the bed; the prepared specimen resumes
//! bit for bit and under force control. Then impossible geometry and other
//! bad input, each named by key and value.

use crate::util::{run_rig, scratch};
use ballast::replay::Checkpoint;
use ballast::rig::Rig;
use ballast::run::RunOptions;
use ballast::scenario;
use std::path::{Path, PathBuf};

fn scenario_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/push_test_quick.toml")
}

/// Runs the quick rig with overrides, optionally from a prepared specimen;
/// returns the summary and the output folder.
fn push(name: &str, overrides: &[&str], specimen: Option<&Path>) -> (serde_json::Value, PathBuf) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(&scenario_path(), &overrides).unwrap();
    let out = scratch(&format!("push_{name}"));
    let options =
        RunOptions { out: out.clone(), resume: specimen.map(Path::to_path_buf), threads: 1, ..Default::default() };
    let outcome = run_rig(&loaded, &options).unwrap();
    assert_eq!(outcome.summary["status"], "test complete", "{name}: {}", outcome.summary);
    (outcome.summary, out)
}

fn number(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// Columns of series.csv by header name, read with nothing but std.
fn columns(out: &Path) -> std::collections::HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in lines {
        for (k, cell) in line.split(',').enumerate() {
            cols[k].push(cell.parse().unwrap());
        }
    }
    header.into_iter().zip(cols).collect()
}

/// Trapezoid area of y(x) from x[0] to `to`, interpolated at `to`.
fn trapezoid_to(x: &[f64], y: &[f64], to: f64) -> f64 {
    let mut sum = 0.0;
    for k in 1..x.len() {
        let (x0, x1, y0, y1) = (x[k - 1], x[k], y[k - 1], y[k]);
        if x1 <= to {
            sum += 0.5 * (x1 - x0) * (y0 + y1);
        } else {
            let y_to = y0 + (to - x0) / (x1 - x0) * (y1 - y0);
            sum += 0.5 * (to - x0) * (y0 + y_to);
            break;
        }
    }
    sum
}

/// Mean of y over rows with lo <= x <= hi.
fn mean_between(x: &[f64], y: &[f64], lo: f64, hi: f64) -> f64 {
    let v: Vec<f64> = x.iter().zip(y).filter(|(xi, _)| **xi >= lo && **xi <= hi).map(|(_, yi)| *yi).collect();
    assert!(v.len() >= 3, "too few rows between {lo} and {hi} mm");
    v.iter().sum::<f64>() / v.len() as f64
}

/// The quick push at 20 mm/s. Rows start at zero displacement and advance at
/// the set speed (to 1e-6 mm/s, rounding of a prescribed speed, from the
/// third row: the second averages in the step before the drive took hold).
/// The force levels off: the mean of the last 20 % is within 25 % of the mean
/// around 70 %, a loose bound for the noisy force of a small bed that still
/// tells a plateau from a steep rise, and the first millimetre stays below
/// it. LRF3.5 is the trapezoid area of the written rows to 1e-9 (the same
/// numbers: the CSV round-trips them). The end walls are gone before the push
/// and the sleeper sits in the bed.
///
/// The specimen resumes bit for bit. Under force control the sleeper hardly
/// moves below half the plateau, and LRF3.5 is within a factor of 2 of the
/// velocity push's: a staircase load, so only the order of magnitude must
/// agree.
#[test]
fn lateral_force_plateaus_lrf_matches_the_curve_and_the_specimen_resumes() {
    let (summary, out) = push("velocity", &[], None);
    let r = &summary["results"];
    println!("{}", serde_json::to_string_pretty(r).unwrap());
    let cols = columns(&out);
    let (u, f) = (&cols["lateral_displacement_mm"], &cols["lateral_force_kN"]);
    let target = 5.0;

    // The curve starts at the push start and moves forward at the set speed.
    assert_eq!(u[0], 0.0, "first row at zero displacement");
    assert!(u.windows(2).all(|w| w[1] > w[0]), "displacement increases row by row under velocity control");
    assert!(*u.last().unwrap() >= target, "pushed to {} mm", u.last().unwrap());
    let v = &cols["lateral_velocity_mm_s"];
    assert!(v[2..].iter().all(|v| (v - 20.0).abs() < 1e-6), "held at 20 mm/s: {:?}", &v[..5]);

    // A plateau: the mean force over the last 20 % of the push is within
    // 25 % of the force around 70 % (the mean of the rows at 65-75 %, so one
    // noisy row does not decide), and the first millimetre's mean force is
    // below the plateau. Quick-variant figures: ~0.17 kN at 1 mm, ~0.24 kN
    // plateau (the sleeper weighs 0.34 kN).
    let reached = *u.last().unwrap();
    let plateau = mean_between(u, f, 0.8 * reached, reached);
    let at_70 = mean_between(u, f, 0.65 * reached, 0.75 * reached);
    let first_mm = mean_between(u, f, 0.0, 1.0);
    println!("first mm {first_mm:.4} kN, at 70 % {at_70:.4} kN, last 20 % {plateau:.4} kN");
    assert!(plateau > 0.0 && (plateau - at_70).abs() < 0.25 * at_70, "no plateau: {at_70} then {plateau} kN");
    assert!(first_mm < plateau, "the first millimetre ({first_mm} kN) must stay below the plateau ({plateau} kN)");

    // LRF3.5: positive and the trapezoid area of the written columns.
    let lrf = number(r, "lrf35_kN_mm");
    let area = trapezoid_to(u, f, 3.5);
    println!("LRF3.5 {lrf:.4} kN mm (series.csv trapezoid {area:.4})");
    assert!(lrf > 0.0);
    assert!((lrf - area).abs() <= 1e-9 * area.abs(), "summary {lrf} vs series {area}");
    let peak = f.iter().cloned().fold(f64::MIN, f64::max);
    assert_eq!(number(r, "peak_lateral_force_kN"), peak);
    assert!(number(r, "force_at_2mm_kN") > 0.0);

    // The end walls were removed before the push, the base and bay walls kept.
    assert_eq!(r["walls_removed"], serde_json::json!(["end_wall_x0", "end_wall_x1"]));
    assert!(number(r, "walls_removed_at_s") < number(r, "push_started_at_s"));
    assert!(cols["time_s"][0] >= number(r, "push_started_at_s"));
    let end: Checkpoint<Rig> = Checkpoint::load(&out.join("checkpoint.bin")).unwrap();
    for s in &end.world.structures.list {
        let removed = s.name.starts_with("end_wall");
        assert_eq!(s.enabled(), !removed, "structure {} enabled = {}", s.name, s.enabled());
    }

    // The sleeper settled into the bed under its weight and is carried by
    // the stones throughout the push.
    let settled = number(r, "sleeper_settlement_mm");
    assert!(settled > 50.0, "the sleeper settles from its start onto the layer below: {settled} mm");
    assert!(number(r, "sleeper_base_height_at_push_m") < 0.25, "sleeper underside within the bed");
    assert!(cols["contacts_on_sleeper"].iter().all(|&c| c >= 5.0), "the stones carry the sleeper");
    let heave = &cols["vertical_displacement_mm"];
    assert!(heave.iter().all(|z| z.abs() < 5.0), "vertical displacement stays small: {heave:?}");
    let porosity = number(r, "porosity_under_sleeper");
    assert!(porosity > 0.3 && porosity < 0.6, "porosity under the sleeper {porosity}");

    // The prepared specimen: the same push again from it gives the same rows bit for bit.
    let specimen = out.join("specimen.bin");
    assert!(specimen.exists(), "the prepared specimen is kept");
    let (_, again) = push("again", &[], Some(&specimen));
    assert_eq!(
        std::fs::read_to_string(again.join("series.csv")).unwrap(),
        std::fs::read_to_string(out.join("series.csv")).unwrap(),
        "a push resumed from specimen.bin repeats the first bit for bit"
    );

    // Force control from the same specimen (10 N every 20 ms, quasi-static
    // steps): the lateral force is the applied load, a staircase; the sleeper
    // barely moves below the velocity plateau and runs off above it.
    let (forced, forced_out) =
        push("force", &["rig.control=force", "rig.force_increment=10", "rig.hold_time=0.02"], Some(&specimen));
    let fr = &forced["results"];
    let fc = columns(&forced_out);
    let (fu, ff) = (&fc["lateral_displacement_mm"], &fc["lateral_force_kN"]);
    let moved_at_half = fu.iter().zip(ff).filter(|(_, f)| **f <= 0.5 * plateau).map(|(u, _)| *u).fold(0.0, f64::max);
    println!(
        "force control: LRF3.5 {:.4} kN mm, peak load {:.3} kN; displacement {:.3} mm up to half the plateau",
        number(fr, "lrf35_kN_mm"),
        number(fr, "peak_lateral_force_kN"),
        moved_at_half
    );
    assert!(moved_at_half < 0.5, "below half the plateau the sleeper hardly moves: {moved_at_half} mm");
    assert!(*fu.last().unwrap() >= target);
    let lrf_force = number(fr, "lrf35_kN_mm");
    assert!(lrf_force > 0.5 * lrf && lrf_force < 2.0 * lrf, "force control LRF3.5 {lrf_force} vs velocity {lrf}");
}

/// The error of loading the quick scenario with overrides (validation).
fn load_error(overrides: &[&str]) -> String {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match scenario::load(&scenario_path(), &overrides) {
        Ok(_) => panic!("{overrides:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

/// The error of preparing a run (validation, then world and rig building).
fn run_error(text: &str, overrides: &[&str]) -> String {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = match scenario::parse(text, &scenario_path(), &overrides) {
        Ok(l) => l,
        Err(e) => return e.to_string(),
    };
    let out = scratch("push_bad");
    let options = RunOptions { out: out.clone(), ..Default::default() };
    let e = run_rig(&loaded, &options).expect_err("a bad scenario must not run").to_string();
    assert!(!out.join("summary.json").exists(), "nothing is written for a bad scenario");
    e
}

fn assert_names(error: &str, words: &[&str]) {
    for w in words {
        assert!(error.contains(w), "error should name '{w}': {error}");
    }
}

/// Geometry that cannot be built is refused at its key with the value and the
/// limit it breaks: a sleeper longer than the crest or wider than the bay, a
/// crest wider than the base, sizes, density and push settings that are not
/// positive, walls lower than the bed, a sleeper above the walls; an unknown
/// control and a misspelt key are named.
#[test]
fn impossible_geometry_is_refused_with_key_and_value() {
    let e = load_error(&["rig.sleeper_length=1.5"]);
    assert_names(&e, &["rig.sleeper_length", "1.5", "top_width", "1.4"]);
    let e = load_error(&["rig.sleeper_width=0.4"]);
    assert_names(&e, &["rig.sleeper_width", "0.4", "bay length", "0.34"]);
    let e = load_error(&["rig.top_width=2.5"]);
    assert_names(&e, &["rig.top_width", "2.5", "base_width", "2.1"]);
    for (key, value) in [
        ("height", "0"),
        ("length", "-0.3"),
        ("base_width", "0"),
        ("sleeper_height", "0"),
        ("sleeper_density", "-2500"),
        ("push_velocity", "0"),
        ("push_displacement", "0"),
    ] {
        let e = load_error(&[&format!("rig.{key}={value}")]);
        assert_names(&e, &[&format!("rig.{key}"), &format!("is {value}"), "allowed"]);
    }
    let e = load_error(&["rig.wall_height=0.2"]);
    assert_names(&e, &["rig.wall_height", "0.2", "bed height", "0.25"]);
    let e = load_error(&["rig.sleeper_base_height=0.99"]);
    assert_names(&e, &["rig.sleeper_base_height", "0.99", "wall_height"]);
    let e = load_error(&["rig.control=jack"]);
    assert!(e.contains("jack"), "{e}");
    let e = load_error(&["rig.sleeper_lenght=2.6"]);
    assert!(e.contains("sleeper_lenght"), "a misspelt key is an error: {e}");
}

/// Preparing a run refuses, naming the fill or key: a sleeper lowered into a
/// fill, a fill past the slopes, no law between the stones and the sleeper's
/// material, an unknown sleeper material; nothing is written.
#[test]
fn stones_in_the_sleeper_or_outside_the_walls_missing_laws_and_materials_are_named() {
    let text = std::fs::read_to_string(scenario_path()).unwrap();
    // The sleeper lowered into the first fill's stones.
    let e = run_error(&text, &["rig.sleeper_base_height=0.2"]);
    assert_names(&e, &["fill[0].region", "overlaps the sleeper", "sleeper_base_height"]);
    // A fill reaching past the slopes.
    let wide = text.replace("[[-0.7, 0.0, 0.0], [0.7, 0.34, 0.33]]", "[[-1.0, 0.0, 0.0], [1.0, 0.34, 0.33]]");
    assert_ne!(wide, text);
    let e = run_error(&wide, &[]);
    assert_names(&e, &["fill[0].region", "not inside the bed's walls", "2.1 m wide"]);
    // No law between the stones and the sleeper's material.
    let lawless = text.replace("materials = [\"ballast\", \"concrete\"]", "materials = [\"wall\", \"concrete\"]");
    assert_ne!(lawless, text);
    let e = run_error(&lawless, &[]);
    assert_names(&e, &["interaction", "ballast", "concrete", "sleeper"]);
    // A material that does not exist.
    let e = run_error(&text, &["rig.sleeper_material=steel"]);
    assert_names(&e, &["rig.sleeper_material", "steel", "materials"]);
}

/// An ASCII STL of the axis-aligned box [0, size], outward wound.
fn box_stl(size: [f64; 3]) -> String {
    let [a, b, c] = size;
    let v = |i: usize| [(i & 1) as f64 * a, ((i >> 1) & 1) as f64 * b, ((i >> 2) & 1) as f64 * c];
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut text = String::from("solid box\n");
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            text.push_str("facet normal 0 0 0\nouter loop\n");
            for i in t {
                let p = v(i);
                text.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            text.push_str("endloop\nendfacet\n");
        }
    }
    text.push_str("endsolid box\n");
    text
}

/// A sleeper from a closed box mesh in mm weighs its density times its volume
/// and has its centre of mass where the box sleeper's is, to 1e-9 (a box
/// mesh's volume and centroid are exact up to rounding); a mesh in the wrong
/// units, longer than the crest, open, or long across the push is refused
/// with the reason.
#[test]
fn a_mesh_sleeper_gets_the_mass_of_its_volume_and_bad_meshes_are_named() {
    let dir = scratch("push_mesh");
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("sleeper.stl");
    std::fs::write(&good, box_stl([1000.0, 140.0, 100.0])).unwrap();
    let set = format!("rig.sleeper_stl={}", good.display());
    let loaded = scenario::load(&scenario_path(), &[set, "rig.sleeper_stl_units=mm".into()]).unwrap();
    let mut built = scenario::build_world(&loaded).unwrap();
    let Rig::PushTest(rig) = Rig::new(&loaded, &mut built).unwrap() else { panic!("not a push test") };
    let body = built.world.structures.body(rig.sleeper);
    let mass = 2500.0 * 1.0 * 0.14 * 0.1;
    assert!((body.mass() - mass).abs() < 1e-9 * mass, "mesh sleeper mass {} kg, expected {mass}", body.mass());
    let com = body.center_of_mass();
    assert!(com.x.abs() < 1e-9 && (com.y - 0.17).abs() < 1e-9 && (com.z - (0.335 + 0.05)).abs() < 1e-9, "{com}");

    // Wrong units, a sleeper longer than the crest, an open mesh, a mesh across the push.
    let e = load_error(&[&format!("rig.sleeper_stl={}", good.display())]);
    assert_names(&e, &["largest extent", "1000", "sleeper_stl_units = \"m\""]);
    let long = dir.join("long.stl");
    std::fs::write(&long, box_stl([1.6, 0.14, 0.1])).unwrap();
    let e = load_error(&[&format!("rig.sleeper_stl={}", long.display())]);
    assert_names(&e, &["rig.sleeper_stl", "1.6", "top_width"]);
    let open = dir.join("open.stl");
    let text = box_stl([1.0, 0.14, 0.1]);
    let cut = text.find("facet").unwrap();
    let end = text[cut..].find("endfacet\n").unwrap() + cut + "endfacet\n".len();
    std::fs::write(&open, format!("{}{}", &text[..cut], &text[end..])).unwrap();
    let e = load_error(&[&format!("rig.sleeper_stl={}", open.display())]);
    assert_names(&e, &["open.stl", "open", "sleeper mesh must be closed"]);
    let across = dir.join("across.stl");
    std::fs::write(&across, box_stl([0.14, 1.0, 0.1])).unwrap();
    let e = load_error(&[&format!("rig.sleeper_stl={}", across.display())]);
    assert_names(&e, &["rig.sleeper_stl", "long axis must be x"]);
}
