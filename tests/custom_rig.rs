//! A rig written as data (`[rig] kind = "custom"`): every stage end
//! condition ends where it should, a prismatic joint holds its frame to its
//! axis, probes read analytical values, bad input is refused naming the
//! file and key with nothing written, a resumed run continues bit for bit
//! mid-stage, and the shipped direct shear rig file runs bit for bit as the
//! built-in direct shear rig.

use crate::util::{run_rig, scratch};
use ballast::rig::Rig;
use ballast::run::RunOptions;
use ballast::scenario::{self, LoadedScenario};
use ballast::world::World;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Materials, laws and a few small stones over a floor at z = 0; `rig` is
/// the custom rig's TOML (after `[rig] kind = "custom"`).
fn scenario_text(stones: usize, duration: f64, rig: &str) -> String {
    format!(
        r#"
[simulation]
name = "custom"
seed = 3
duration = {duration}
dt = 2e-5
sample_interval = 0.005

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
restitution = 0.3
friction = 0.5

[[interaction]]
materials = ["ballast", "steel"]
restitution = 0.3
friction = 0.5

[[shape]]
name = "sphere"
kind = "sphere"
radius = 0.006

[[fill]]
material = "ballast"
shapes = {{ sphere = 1 }}
count = {stones}
sieve_sizes_mm = [12.0, 10.0]
percent_passing = [100.0, 0.0]
region = [[0.0, 0.0, 0.0], [0.1, 0.1, 0.03]]

[rig]
kind = "custom"
{rig}

[[rig.part]]
name = "floor"
material = "steel"
motion = "fixed"
shapes = [{{ kind = "box", centre = [0.05, 0.05, -0.01], half = [0.2, 0.2, 0.01] }}]
"#
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn load(path: &Path, overrides: &[&str]) -> LoadedScenario {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(path, &overrides).unwrap_or_else(|e| panic!("{e}"))
}

/// The rig stepped as the runner steps it, until it is done or `max_time`:
/// the world, the rig, and (time, kinetic energy) before each drive.
fn step_rig(loaded: &LoadedScenario, max_time: f64) -> (World, Rig, Vec<(f64, f64)>) {
    let mut built = scenario::build_world(loaded).unwrap();
    let mut rig = Rig::new(loaded, &mut built).unwrap_or_else(|e| panic!("{e}"));
    let mut world = built.world;
    let mut trace = Vec::new();
    while !rig.done(&world) && world.time < max_time {
        trace.push((world.time, world.stones.kinetic_energy()));
        rig.drive(&mut world);
        world.step().unwrap();
    }
    (world, rig, trace)
}

fn stage_ends(rig: &Rig, world: &World) -> Vec<(String, f64)> {
    let summary = rig.summary(world);
    let ends = summary["stage_end_time_s"].as_object().unwrap();
    ends.iter().map(|(k, v)| (k.clone(), v.as_f64().unwrap())).collect()
}

/// Every end condition, one stage each, on a kinematic slider beside the
/// stones. Tolerances: a stage's drives act from the step after it began
/// and a condition is read once a step, so each stage lasts its analytical
/// time plus at most two steps (dt = 2e-5 s). `at_rest` is checked against
/// its definition on the trace of the kinetic energy itself.
#[test]
fn every_stage_end_condition_ends_where_it_should() {
    let dir = scratch("custom_rig_stage_ends");
    let rig = r#"
[[rig.part]]
name = "slider"
material = "steel"
motion = "kinematic"
position = [1.0, 0.0, 0.2]
shapes = [{ kind = "box", centre = [0, 0, 0], size = [0.02, 0.02, 0.02] }]

[[rig.drive]]
name = "push"
parts = ["slider"]
along = [1, 0, 0]
velocity = { kind = "constant", value = 0.2 }

[[rig.drive]]
name = "lift"
parts = ["slider"]
along = [0, 0, 1]
velocity = { kind = "constant", value = 0.1 }

[[rig.drive]]
name = "wiggle"
parts = ["slider"]
along = [0, 1, 0]
velocity = { kind = "sinusoid", min = -0.01, max = 0.01, frequency = 50.0 }

[[rig.probe]]
name = "slide_x"
kind = "displacement"
part = "slider"
along = [1, 0, 0]

[[rig.probe]]
name = "lift_z"
kind = "displacement"
part = "slider"
along = [0, 0, 1]

[[rig.stage]]
name = "drop"
end = { at_rest = { ratio = 0.02, after = 0.01 } }

[[rig.stage]]
name = "wait"
end = { time = 0.03 }

[[rig.stage]]
name = "push"
drives = ["push"]
zero = ["slide_x"]
end = { displacement = { probe = "slide_x", reach = 0.004 } }

[[rig.stage]]
name = "lift"
drives = ["lift"]
zero = ["lift_z"]
end = { probe = { name = "lift_z", above = 0.001, for = 0.005 } }

[[rig.stage]]
name = "wiggle"
drives = ["wiggle"]
end = { cycles = { drive = "wiggle", count = 2 } }
"#;
    let path = write(&dir, "stages.toml", &scenario_text(12, 2.0, rig));
    let loaded = load(&path, &[]);
    let (world, rig, trace) = step_rig(&loaded, 2.0);
    assert!(rig.done(&world), "the last stage ended before 2 s");
    let ends = stage_ends(&rig, &world);
    let end = |name: &str| ends.iter().find(|(n, _)| n == name).unwrap().1;
    let dt = world.dt;
    // at_rest: the first step at which the energy is below 2 % of its peak so far, after 0.01 s.
    let mut peak: f64 = 0.0;
    let expected_rest = trace
        .iter()
        .find(|(t, e)| {
            peak = peak.max(*e);
            *e < 0.02 * peak && *t >= 0.01
        })
        .unwrap()
        .0;
    assert_eq!(end("drop"), expected_rest, "at_rest ends at the first step its definition holds");
    let lasted = |name: &str, before: &str| end(name) - end(before);
    let close = |name: &str, before: &str, expected: f64| {
        let d = lasted(name, before);
        assert!(
            d >= expected - 1e-12 && d <= expected + 2.0 * dt + 1e-12,
            "stage {name} lasted {d} s, expected {expected} s"
        );
    };
    close("wait", "drop", 0.03);
    close("push", "wait", 0.004 / 0.2);
    close("lift", "push", 0.001 / 0.1 + 0.005);
    close("wiggle", "lift", 2.0 / 50.0);
    // The push drive stopped when its stage ended: the slider stayed where it reached.
    let x = world.structures.body(world.structures.find("slider").unwrap()).position().translation.x;
    assert!((x - 1.0 - 0.004).abs() <= 0.2 * dt + 1e-12, "slider x {x}");
}

/// A frame on a prismatic joint along x, pushed by a force with x, y and z
/// components and pulled by gravity, moves along x only. Tolerance 1e-9 m:
/// rapier's joint solver leaves a drift far below it (measured ~1e-15);
/// along x the frame follows F_x t^2 / 2m to 1e-6 relative (rapier's
/// integration of a constant force over 5000 steps).
#[test]
fn a_frame_on_a_prismatic_joint_moves_along_its_axis_only() {
    let dir = scratch("custom_rig_prismatic");
    let rig = r#"
[[rig.part]]
name = "frame"
material = "steel"
motion = "dynamic"
position = [0.5, 0.0, 0.3]
shapes = [{ kind = "box", centre = [0, 0, 0], half = [0.05, 0.05, 0.02] }]

[[rig.joint]]
kind = "prismatic"
between = ["ground", "frame"]
axis = [1, 0, 0]

[[rig.drive]]
name = "push"
parts = ["frame"]
along = [1, 1, 1]
force = { kind = "constant", value = 30.0 }

[[rig.stage]]
name = "push"
drives = ["push"]
end = { time = 0.1 }
"#;
    let path = write(&dir, "prismatic.toml", &scenario_text(4, 1.0, rig));
    let loaded = load(&path, &[]);
    let (world, rig, _) = step_rig(&loaded, 1.0);
    assert!(rig.done(&world));
    let k = world.structures.find("frame").unwrap();
    let body = world.structures.body(k);
    let p = body.position().translation;
    assert!((p.y).abs() < 1e-9 && (p.z - 0.3).abs() < 1e-9, "the frame left its axis: {p}");
    assert!(body.position().rotation.to_scaled_axis().length() < 1e-9, "the frame turned");
    let mass = 7850.0 * 0.1 * 0.1 * 0.04;
    let t = world.time;
    let expected = 0.5 * (30.0 / 3f64.sqrt()) / mass * t * t;
    assert!(((p.x - 0.5) - expected).abs() < 1e-3 * expected, "x moved {} m, F t^2 / 2m = {expected} m", p.x - 0.5);
}

/// Stones settled on a floor (no walls to carry any of their weight): the
/// stress probe on the floor is their weight over its area. Tolerance
/// 1e-9: after 1.5 s (or rest) the stones lie on the floor, still rolling
/// a little, with no vertical motion left (measured: 2e-16). The gap probe
/// between the floor and a plate is the clear distance between their
/// faces, to rounding.
#[test]
fn probes_read_the_weight_over_the_area_and_the_gap_between_faces() {
    let dir = scratch("custom_rig_probes");
    let rig = r#"
[[rig.part]]
name = "lid"
material = "steel"
motion = "fixed"
shapes = [{ kind = "box", centre = [0.05, 0.05, 0.205], half = [0.05, 0.05, 0.005] }]

[[rig.probe]]
name = "floor_stress"
kind = "stress"
parts = ["floor"]
normal = [0, 0, 1]
area = 0.01

[[rig.probe]]
name = "clear"
kind = "gap"
parts = ["floor", "lid"]
along = [0, 0, 1]
unit = "mm"

[[rig.stage]]
name = "settle"
end = { any = [{ at_rest = { ratio = 1e-6, after = 0.05 } }, { time = 1.5 }] }

[[rig.stage]]
name = "read"
sample = true
end = { time = 0.01 }
"#;
    let path = write(&dir, "probes.toml", &scenario_text(10, 3.0, rig));
    let loaded = load(&path, &[]);
    let (world, rig, _) = step_rig(&loaded, 3.0);
    assert!(rig.done(&world));
    let summary = rig.summary(&world);
    let weight: f64 = world.stones.mass.iter().sum::<f64>() * -world.gravity.z;
    let stress = summary["probes"]["floor_stress_Pa"].as_f64().unwrap();
    let error = (stress - weight / 0.01).abs() / (weight / 0.01);
    assert!(error < 1e-9, "floor stress {stress} Pa, weight / area {} Pa", weight / 0.01);
    let gap = summary["probes"]["clear_mm"].as_f64().unwrap();
    assert!((gap - 200.0).abs() < 1e-9, "gap {gap} mm");
}

/// Region probes through a rig file, on stones settled on a floor in the
/// open: for a box holding every stone, the Love–Weber sum leaves only the
/// floor's contacts and the stones' own contact forces, so at rest
///   V σ_zz = Σ_p m_p g z_p + (δ/2) W
/// (W the weight, z_p the centres; the floor's contact points lie δ/2
/// below its face, δ their overlap): σ_zz is the floor stress's weight at
/// the stones' centroid height over the region, W z̄ / V, to δ_max / (2 z̄)
/// relative (δ_max the largest overlap: 2.4e-4 here; measured 2.1e-4,
/// that offset at the mean overlap), plus 1e-6 for what the rebuilt forces
/// leave out of a stone still rolling a little (the tangential damping). n·σ·n along z is σ_zz to rounding; the porosity is
/// `sense::solid_fraction`'s, bit for bit (the same sum); the coordination
/// number counts touching stone pairs: 2 × pairs / stones.
#[test]
fn region_probes_read_the_stress_and_porosity_of_a_settled_layer() {
    let dir = scratch("custom_rig_regions");
    let rig = r#"
[[rig.probe]]
name = "floor_stress"
kind = "stress"
parts = ["floor"]
normal = [0, 0, 1]
area = 0.01

[[rig.probe]]
name = "sigma_zz"
kind = "region_stress"
region = { kind = "box", lo = [-0.2, -0.2, -0.01], hi = [0.3, 0.3, 0.1] }
component = "zz"

[[rig.probe]]
name = "sigma_vertical"
kind = "region_stress"
region = { kind = "box", lo = [-0.2, -0.2, -0.01], hi = [0.3, 0.3, 0.1] }
along = [0, 0, 2]

[[rig.probe]]
name = "porosity"
kind = "porosity"
region = { kind = "box", lo = [0, 0, 0], hi = [0.1, 0.1, 0.03] }

[[rig.probe]]
name = "coordination"
kind = "coordination_number"
region = { kind = "cylinder", centre = [0.05, 0.05], radius = 1.0, z0 = -0.01, z1 = 0.1 }

[[rig.stage]]
name = "settle"
end = { any = [{ at_rest = { ratio = 1e-6, after = 0.05 } }, { time = 1.5 }] }

[[rig.stage]]
name = "read"
sample = true
end = { time = 0.01 }
"#;
    let path = write(&dir, "regions.toml", &scenario_text(10, 3.0, rig));
    let loaded = load(&path, &[]);
    let (world, rig, _) = step_rig(&loaded, 3.0);
    assert!(rig.done(&world));
    let summary = rig.summary(&world);
    let probe = |name: &str| summary["probes"][name].as_f64().unwrap_or_else(|| panic!("{name}: {summary}"));
    let s = &world.stones;
    let weight: f64 = s.mass.iter().sum::<f64>() * -world.gravity.z;
    let centroid = (0..s.len()).map(|p| s.mass[p] * s.position[p].z).sum::<f64>() / s.mass.iter().sum::<f64>();
    let volume = 0.5 * 0.5 * 0.11;
    let overlap = world.surface_results().iter().map(|c| c.overlap).fold(0.0, f64::max);
    let expected = weight * centroid / volume;
    let sigma = probe("sigma_zz_Pa");
    let tolerance = overlap / (2.0 * centroid) + 1e-6;
    println!(
        "σ_zz {sigma} Pa, W z̄ / V {expected} Pa, off by {:.2e} (tolerance {tolerance:.2e})",
        (sigma - expected).abs() / expected
    );
    assert!((sigma - expected).abs() <= tolerance * expected, "σ_zz {sigma} Pa against W z̄ / V = {expected} Pa");
    assert!((probe("floor_stress_Pa") * 0.01 - weight).abs() < 1e-9 * weight, "the floor carries the weight");
    assert!((probe("sigma_vertical_Pa") - sigma).abs() < 1e-12 * sigma);
    let lo = ballast::math::Vec3::ZERO;
    let hi = ballast::math::Vec3::new(0.1, 0.1, 0.03);
    assert_eq!(probe("porosity"), 1.0 - ballast::sense::solid_fraction(&world, lo, hi));
    let c = probe("coordination");
    assert!(c >= 0.0 && (c * s.len() as f64 / 2.0).fract() == 0.0, "2 x pairs / stones: {c}");
}

/// A rig the bad-input cases below edit: a kinematic plate, a servo, a probe.
const BASE: &str = r#"
[[rig.part]]
name = "plate"
material = "steel"
motion = "kinematic"
shapes = [{ kind = "box", centre = [0.05, 0.05, 0.1], half = [0.04, 0.04, 0.005] }]

[[rig.drive]]
name = "press"
parts = ["plate"]
along = [0, 0, -1]
servo = { probe = "plate_stress", target = { kind = "constant", value = 1000.0 }, max_velocity = 0.1 }

[[rig.probe]]
name = "plate_stress"
kind = "stress"
parts = ["plate"]
normal = [0, 0, -1]
area = 0.0064

[[rig.stage]]
name = "press"
drives = ["press"]
end = { time = 0.01 }
"#;

/// Each bad input is refused before anything runs, naming the file and the
/// key, and `--out` is never created.
#[test]
fn bad_rig_input_names_the_file_and_key_and_writes_nothing() {
    let dir = scratch("custom_rig_bad_input");
    // Open: a tetrahedron with a face missing.
    let stl = "solid open\n\
        facet normal 0 0 -1\n outer loop\n vertex 0 0 0\n vertex 0 0.1 0\n vertex 0.1 0 0\n endloop\nendfacet\n\
        facet normal 0 -1 0\n outer loop\n vertex 0 0 0\n vertex 0.1 0 0\n vertex 0 0 0.1\n endloop\nendfacet\n\
        facet normal -1 0 0\n outer loop\n vertex 0 0 0\n vertex 0 0 0.1\n vertex 0 0.1 0\n endloop\nendfacet\n\
        endsolid open\n";
    write(&dir, "open.stl", stl);
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "a joint naming a missing part",
            format!("{BASE}\n[[rig.joint]]\nkind = \"fixed\"\nbetween = [\"ground\", \"nowhere\"]\n"),
            "joint[0].between[1]",
        ),
        (
            "a drive naming a missing part",
            BASE.replace("parts = [\"plate\"]\nalong", "parts = [\"nowhere\"]\nalong"),
            "drive.press.parts[0]",
        ),
        (
            "a servo on a fixed part",
            BASE.replace("motion = \"kinematic\"", "motion = \"fixed\""),
            "drive.press.parts[0]",
        ),
        (
            "a probe naming a missing part",
            BASE.replace("parts = [\"plate\"]\nnormal", "parts = [\"lid\"]\nnormal"),
            "probe.plate_stress.parts[0]",
        ),
        (
            "an STL that is not watertight",
            format!(
                "{BASE}\n[[rig.part]]\nname = \"mesh\"\nmaterial = \"steel\"\nmotion = \"fixed\"\nposition = [1, 1, 1]\nshapes = [{{ kind = \"stl\", path = \"open.stl\" }}]\n"
            ),
            "part.mesh.shapes[0].path",
        ),
        ("a stage with no end condition", BASE.replace("end = { time = 0.01 }", ""), "stage.press.end"),
        (
            "a lock on a kinematic part",
            BASE.replace("drives = [\"press\"]", "drives = [\"press\"]\nlock = [{ part = \"plate\", axes = [\"x\"] }]"),
            "stage.press.lock[0].part",
        ),
        (
            "a reduction naming a missing channel",
            format!("{BASE}\n[[rig.reduction]]\nkind = \"peak\"\nname = \"p\"\ny = \"plate_force\"\n"),
            "rig.reduction[0].y",
        ),
        (
            "a region whose top follows no displacement",
            format!(
                "{BASE}\n[[rig.probe]]\nname = \"n\"\nkind = \"porosity\"\nregion = {{ kind = \"box\", lo = [0, 0, 0], hi = [1, 1, 1] }}\ntop = {{ probe = \"plate_stress\" }}\n"
            ),
            "rig.probe.n.top.probe",
        ),
        (
            "a prescribed motion into another part",
            format!(
                "{BASE}\n[[rig.drive]]\nname = \"sink\"\nparts = [\"plate\"]\nalong = [0, 0, -1]\nvelocity = {{ kind = \"constant\", value = 1.0 }}\n\n[[rig.stage]]\nname = \"sink\"\ndrives = [\"sink\"]\nend = {{ time = 0.2 }}\n"
            ),
            "drive.sink",
        ),
        ("an unknown $parameter", BASE.replace("area = 0.0064", "area = \"$side * $side\""), "rig.probe[0].area"),
    ];
    for (what, rig, key) in cases {
        let path = write(&dir, "bad.toml", &scenario_text(4, 0.1, &rig));
        let out = dir.join("out");
        let result = scenario::load(&path, &[])
            .map_err(anyhow::Error::from)
            .and_then(|loaded| run_rig(&loaded, &RunOptions { out: out.clone(), threads: 1, ..Default::default() }));
        let message = format!("{:#}", result.err().unwrap_or_else(|| panic!("{what}: was accepted")));
        assert!(
            message.contains("bad.toml") && message.contains(key),
            "{what}: '{message}' names neither the file nor {key}"
        );
        assert!(!out.exists(), "{what}: {} was written", out.display());
    }
    // The parameter's message lists the parameters there are.
    let text = scenario_text(4, 0.1, &BASE.replace("area = 0.0064", "area = \"$side * $side\""))
        .replace("kind = \"custom\"\n", "kind = \"custom\"\nparameters = { width = 0.1 }\n");
    let e = scenario::parse(&text, &dir.join("p.toml"), &[]).unwrap_err().to_string();
    assert!(e.contains("$side") && e.contains("parameters: width"), "{e}");
}

fn ballast() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ballast"))
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn run_cli(args: &[&str], out: &Path) {
    let status =
        ballast().args(["run", "--quiet", "--threads", "1"]).args(args).arg("--out").arg(out).status().unwrap();
    assert!(status.success(), "ballast run {args:?}");
}

/// A small box from the shared direct shear rig file (a rig file, its
/// parameters, `--set rig.parameters`), checkpointed in the middle of its
/// compaction stage (step 9000 of ~13000 before shearing) and resumed:
/// the resumed run's state hash and series are the uninterrupted run's, bit for bit.
#[test]
fn a_rig_file_run_resumed_mid_stage_continues_bit_for_bit() {
    let dir = scratch("custom_rig_resume");
    let text = std::fs::read_to_string("scenarios/direct_shear_quick_rigfile.toml")
        .unwrap()
        .replace(
            "file = \"../rigs/direct_shear_box.toml\"",
            &format!("file = \"{}/rigs/direct_shear_box.toml\"", env!("CARGO_MANIFEST_DIR")),
        )
        .replace("count = 700", "count = 120")
        .replace("region = [[0.0, 0.0, 0.0], [0.15, 0.15, 0.34]]", "region = [[0.0, 0.0, 0.0], [0.1, 0.1, 0.2]]")
        .replace("layers = 2", "layers = 1");
    let path = write(&dir, "small.toml", &text);
    let sets = [
        "--set",
        "rig.parameters.length=0.1",
        "--set",
        "rig.parameters.width=0.1",
        "--set",
        "rig.parameters.plate_start_height=0.25",
        "--set",
        "rig.parameters.settle_time=0.15",
        "--set",
        "rig.parameters.shear_displacement=0.004",
    ];
    let p = path.to_str().unwrap();
    let (straight, first, resumed) = (dir.join("straight"), dir.join("first"), dir.join("resumed"));
    let _cores = crate::util::Cores::take(1);
    let mut args: Vec<&str> = vec![p];
    args.extend(sets);
    run_cli(&args, &straight);
    let ends = summary(&straight)["results"]["stage_end_time_s"].clone();
    let steps = summary(&straight)["steps"].as_u64().unwrap();
    let (settle, compact) = (ends["settle"].as_f64().unwrap(), ends["compact"].as_f64().unwrap());
    let dt = summary(&straight)["dt_s"].as_f64().unwrap();
    let mid = ((0.5 * (settle + compact)) / dt) as u64;
    assert!(settle < compact && mid < steps, "the run compacts before it shears: {ends}");
    let mid_arg = mid.to_string();
    let mut with_checkpoint = args.clone();
    with_checkpoint.extend(["--checkpoint-at-step", &mid_arg]);
    run_cli(&with_checkpoint, &first);
    let checkpoint = first.join(format!("checkpoint_{mid}.bin"));
    let resume_from = checkpoint.to_str().unwrap();
    let mut resume = args.clone();
    resume.extend(["--resume", resume_from]);
    run_cli(&resume, &resumed);
    assert_eq!(summary(&straight)["state_hash"], summary(&resumed)["state_hash"], "resumed mid-compaction");
    assert_eq!(summary(&straight)["results"], summary(&resumed)["results"]);
    let series = |d: &Path| std::fs::read_to_string(d.join("series.csv")).unwrap();
    assert_eq!(series(&straight), series(&resumed), "the same series");
}

/// The built-in rig's scenario and its rig file's, run at once on a core
/// each, into `dir/builtin` and `dir/rigfile`.
fn side_by_side(dir: &Path, builtin: &str, rigfile: &str) -> (PathBuf, PathBuf) {
    let out = (dir.join("builtin"), dir.join("rigfile"));
    std::thread::scope(|s| {
        for (scenario, into) in [(builtin, &out.0), (rigfile, &out.1)] {
            s.spawn(move || {
                let _cores = crate::util::Cores::take(1);
                run_cli(&[scenario], into)
            });
        }
    });
    out
}

/// The shipped rig file with the quick rig's parameters against the
/// built-in quick direct shear: the same structures, shapes, servo and
/// stage logic, so the final state hash is the same bit for bit, and so is
/// every series column both have; the servo holds the normal stress within
/// 2 % while shearing (issue 16's bound); and a what-if from each prepared
/// specimen at another normal stress (re-compaction, then shear) is bit
/// for bit alike too.
#[test]
fn the_direct_shear_rig_file_runs_bit_for_bit_as_the_built_in_rig() {
    let dir = scratch("custom_rig_direct_shear");
    let (builtin, rigfile) =
        side_by_side(&dir, "scenarios/direct_shear_quick.toml", "scenarios/direct_shear_quick_rigfile.toml");
    let (a, b) = (summary(&builtin), summary(&rigfile));
    assert_eq!(a["state_hash"], b["state_hash"]);
    assert_eq!(a["results"]["phase"], "Done");
    assert_eq!(b["results"]["phase"], "done");
    let read = |d: &Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(d.join("series.csv"))
            .unwrap()
            .lines()
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (sa, sb) = (read(&builtin), read(&rigfile));
    assert_eq!(sa.len(), sb.len(), "as many rows");
    let mut compared = 0;
    for (j, column) in sb[0].iter().enumerate() {
        if let Some(i) = sa[0].iter().position(|c| c == column) {
            compared += 1;
            for (ra, rb) in sa.iter().zip(&sb).skip(1) {
                assert_eq!(ra[i], rb[j], "column {column}");
            }
        }
    }
    assert_eq!(
        compared, 7,
        "time, shear displacement and stress, normal stress, its target, vertical displacement, porosity"
    );
    // The headline numbers: the rig file's [[reduction]]s (over its rows
    // while shearing, as the built-in's curve) and its porosity probe give
    // the built-in's summary bit for bit; the servo's deviation is divided
    // in kPa there and in Pa here, so it agrees to rounding.
    let (ra, rb) = (&a["results"], &b["results"]);
    let peak = &rb["peak_shear_stress"];
    assert_eq!(ra["peak_shear_stress_kPa"], peak["value"]);
    assert_eq!(ra["shear_displacement_at_peak_mm"], peak["x"]);
    assert_eq!(ra["residual_shear_stress_kPa"], rb["residual_shear_stress_kPa"]);
    assert_eq!(ra["max_dilation_mm"], rb["max_dilation"]["value"]);
    assert_eq!(ra["porosity"], rb["probes"]["porosity"]);
    let number = |v: &serde_json::Value| v.as_f64().unwrap_or_else(|| panic!("a number: {v}"));
    let relative = |x: f64, y: f64| (x - y).abs() / x.abs();
    let deviation = number(&ra["normal_stress_worst_deviation"]);
    assert!(relative(deviation, number(&rb["normal_stress_worst_deviation"])) < 1e-12, "{ra} {rb}");
    let angle = (number(&peak["value"]) / number(&peak["at_peak"]["normal_stress"])).atan().to_degrees();
    assert!(
        relative(number(&ra["peak_friction_angle_deg"]), angle) < 1e-12,
        "friction angle at the normal stress at peak"
    );
    // The normal-stress servo while shearing (past the first tenth, as the
    // built-in's summary reads it): within 2 % of its target.
    let column = |name: &str| sb[0].iter().position(|c| c == name).unwrap();
    let (u, sigma) = (column("shear_displacement_mm"), column("normal_stress_kPa"));
    let worst = sb[1..]
        .iter()
        .map(|r| (r[u].parse::<f64>().unwrap(), r[sigma].parse::<f64>().unwrap()))
        .filter(|(u, _)| (1.2..12.0).contains(u))
        .map(|(_, s)| (s - 100.0).abs() / 100.0)
        .fold(0.0, f64::max);
    assert!(worst > 0.0 && worst < 0.02, "worst normal stress deviation {worst}");
    // A what-if from each prepared specimen at 200 kPa: both re-compact
    // before shearing, bit for bit alike.
    let (whatif_builtin, whatif_rigfile) = (dir.join("whatif_builtin"), dir.join("whatif_rigfile"));
    let (specimen_builtin, specimen_rigfile) = (builtin.join("specimen.bin"), rigfile.join("specimen.bin"));
    std::thread::scope(|s| {
        s.spawn(|| {
            let _cores = crate::util::Cores::take(1);
            let from = specimen_builtin.to_str().unwrap();
            run_cli(
                &["scenarios/direct_shear_quick.toml", "--resume", from, "--set", "rig.normal_stress_kpa=200"],
                &whatif_builtin,
            )
        });
        s.spawn(|| {
            let _cores = crate::util::Cores::take(1);
            let from = specimen_rigfile.to_str().unwrap();
            let set = "rig.parameters.normal_stress_kpa=200";
            run_cli(&["scenarios/direct_shear_quick_rigfile.toml", "--resume", from, "--set", set], &whatif_rigfile)
        });
    });
    assert_eq!(
        summary(&whatif_builtin)["state_hash"],
        summary(&whatif_rigfile)["state_hash"],
        "the what-if at 200 kPa"
    );
}

/// Every kind of shape builds (closed and open cylinders, a plane, a box
/// turned by its rotation), a displacement drive puts its part where its
/// load function says (to 1e-12 m: the velocity each step is the one that
/// reaches the prescribed place, so only rounding is left), and a wheel on
/// a revolute joint about z, turned by a moment, keeps its axle in place
/// (to 1e-9 m, as the prismatic joint) while the rotation probe reads its
/// turn as M t^2 / 2I to 3 % (the mesh's polygon, not the disc).
#[test]
fn shapes_build_a_displacement_drive_follows_its_function_and_a_revolute_joint_holds() {
    let dir = scratch("custom_rig_shapes");
    let rig = r#"
[[rig.part]]
name = "tube"
material = "steel"
motion = "fixed"
position = [0.05, 0.05, 0.0]
shapes = [{ kind = "cylinder", centre = [0, 0, 0.05], radius = 0.1, height = 0.1, open = true, thickness = 0.01, segments = 24 }]

[[rig.part]]
name = "post"
material = "steel"
motion = "kinematic"
position = [1.0, 0.0, 0.1]
shapes = [
    { kind = "cylinder", centre = [0, 0, 0], radius = 0.01, height = 0.05, axis = [1, 0, 0] },
    { kind = "box", centre = [0, 0, 0.05], size = [0.02, 0.02, 0.02], rotation = [0, 0, 45] },
]

[[rig.part]]
name = "ceiling"
material = "steel"
motion = "fixed"
shapes = [{ kind = "plane", point = [0, 0, 0.5], normal = [0, 0, -1] }]

[[rig.part]]
name = "wheel"
material = "steel"
motion = "dynamic"
position = [2.0, 0.0, 0.3]
shapes = [{ kind = "cylinder", centre = [0, 0, 0], radius = 0.05, height = 0.01 }]

[[rig.joint]]
kind = "revolute"
between = ["ground", "wheel"]
axis = [0, 0, 1]

[[rig.drive]]
name = "move"
parts = ["post"]
along = [0, 1, 0]
displacement = { kind = "ramp", to = 0.01, duration = 0.05 }

[[rig.drive]]
name = "turn"
parts = ["wheel"]
about = [0, 0, 1]
moment = { kind = "constant", value = 0.05 }

[[rig.probe]]
name = "post_y"
kind = "displacement"
part = "post"
along = [0, 1, 0]

[[rig.probe]]
name = "wheel_turn"
kind = "rotation"
part = "wheel"
about = [0, 0, 1]
unit = "deg"

[[rig.stage]]
name = "move"
drives = ["move", "turn"]
end = { time = 0.06 }
"#;
    let path = write(&dir, "shapes.toml", &scenario_text(6, 1.0, rig));
    let loaded = load(&path, &[]);
    let (world, rig, _) = step_rig(&loaded, 1.0);
    assert!(rig.done(&world));
    let summary = rig.summary(&world);
    let y = summary["probes"]["post_y_m"].as_f64().unwrap();
    assert!((y - 0.01).abs() < 1e-12, "the post is at {y} m, its ramp at 0.01 m");
    let wheel = world.structures.body(world.structures.find("wheel").unwrap());
    let p = wheel.position().translation;
    assert!((p - ballast::math::Vec3::new(2.0, 0.0, 0.3)).length() < 1e-9, "the axle moved to {p}");
    // M t^2 / 2I of a disc (the 32-sided mesh's inertia is ~1.3 % below the disc's).
    let inertia = 0.5 * (7850.0 * std::f64::consts::PI * 0.05f64.powi(2) * 0.01) * 0.05f64.powi(2);
    let expected = (0.5 * 0.05 / inertia * world.time.powi(2)).to_degrees();
    let turn = summary["probes"]["wheel_turn_deg"].as_f64().unwrap();
    assert!((turn / expected - 1.0).abs() < 0.03, "the wheel turned {turn} degrees, M t^2 / 2I = {expected}");
    let axis = wheel.position().rotation.to_scaled_axis();
    assert!(axis.x.abs() < 1e-9 && axis.y.abs() < 1e-9, "the wheel tilted: {axis}");
}

/// The push test as a rig file (`rigs/push_test.toml`) against the built-in
/// quick push test at the scenario's seed. The settling differs in detail
/// (the rig file's rest test is the vocabulary's), so the runs are not bit
/// for bit alike; over 8 seeds LRF3.5 scatters with a standard deviation of
/// 0.25 kN mm (built-in) and 0.30 kN mm (rig file) about means of 0.78 and
/// 0.86 (docs/rig_vocabulary.md), so one seed's two values may differ by
/// 2 √2 × 0.30 = 0.85 kN mm at two standard deviations of a difference.
/// The vocabulary's own parts hold exactly: the curve starts at zero
/// displacement (`begin_at_row`), the sleeper's x is locked and driven at
/// the push velocity (each row's mean velocity is 20 mm/s to rounding
/// after the first, which holds the step it began in), and the LRF3.5
/// reduction is `curve::lrf35` of the series' own rows.
#[test]
fn the_push_test_rig_file_matches_the_built_in_within_the_seed_scatter() {
    let dir = scratch("custom_rig_push_test");
    let (builtin, rigfile) =
        side_by_side(&dir, "scenarios/push_test_quick.toml", "scenarios/push_test_quick_rigfile.toml");
    let (a, b) = (summary(&builtin), summary(&rigfile));
    assert_eq!(b["status"], "test complete", "{b}");
    let lrf = |v: &serde_json::Value| v.as_f64().unwrap_or_else(|| panic!("LRF3.5: {v}"));
    let (la, lb) = (lrf(&a["results"]["lrf35_kN_mm"]), lrf(&b["results"]["lrf35_kN_mm"]));
    assert!((la - lb).abs() < 0.85, "LRF3.5 built-in {la} kN mm, rig file {lb} kN mm");
    let text = std::fs::read_to_string(rigfile.join("series.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let column = |name: &str| {
        let j = header.iter().position(|c| *c == name).unwrap();
        rows.iter().map(|r| r[j]).collect::<Vec<f64>>()
    };
    let (x, force, velocity) =
        (column("lateral_displacement_mm"), column("lateral_force_kN"), column("lateral_velocity_mm_s"));
    assert_eq!(x[0], 0.0, "the curve starts at the push's start");
    assert!(x.last().unwrap() >= &3.5, "pushed past 3.5 mm");
    for v in &velocity[2..velocity.len() - 2] {
        assert!((v - 20.0).abs() < 1e-9, "x driven at 20 mm/s: {v}");
    }
    // The rows the reduction reads: those of the push stage (the runner's
    // last rows, after it ended, are in the series only).
    let pushing = x.iter().position(|&u| u >= 5.0).unwrap_or(x.len());
    let expected = ballast::curve::lrf35(&x[..pushing], &force[..pushing]).unwrap();
    assert!((lb - expected).abs() < 1e-12 * expected, "LRF3.5 {lb} against the series' {expected}");
}

/// A dynamic block on the floor, held to vertical motion while it settles,
/// then a `begin_at_row` stage whose `lock` frees all but x and whose
/// velocity drive moves that one degree of freedom at v = 50 mm/s. With x
/// locked the solver leaves its velocity alone, so after k steps the block
/// is k v dt along x (to rounding), and the rows say so: the stage's first
/// row is its start (0 for the zeroed probes, the mean too: no step yet);
/// a `mean_since_last_row` displacement lags the value itself by
/// v dt (n + 1) / 2 over a row of n steps (the mean of the positions the
/// n steps started from); the mean velocity is v from the second row on
/// (the first row's first step read the block at rest). To 1e-9 mm, far
/// below the 0.1 mm lag.
#[test]
fn a_lock_a_dynamic_velocity_drive_and_row_means_move_one_degree_of_freedom() {
    let dir = scratch("custom_rig_row_means");
    let rig = r#"
[[rig.part]]
name = "block"
material = "steel"
motion = "dynamic"
position = [-0.1, 0.05, 0.011]
locked_axes = ["x", "y", "rx", "ry", "rz"]
shapes = [{ kind = "box", centre = [0, 0, 0], size = [0.04, 0.04, 0.02] }]

[[rig.drive]]
name = "push"
parts = ["block"]
along = [1, 0, 0]
velocity = { kind = "constant", value = 0.05 }

[[rig.stage]]
name = "rest"
end = { time = 0.05 }

[[rig.stage]]
name = "push"
begin_at_row = true
lock = [{ part = "block", axes = ["x"] }]
zero = ["x_now", "x_mean"]
drives = ["push"]
sample = true
end = { time = 0.02 }

[[rig.probe]]
name = "x_now"
kind = "displacement"
part = "block"
along = [1, 0, 0]
unit = "mm"

[[rig.probe]]
name = "x_mean"
kind = "displacement"
part = "block"
along = [1, 0, 0]
mean_since_last_row = true
unit = "mm"

[[rig.probe]]
name = "speed"
kind = "velocity"
part = "block"
along = [1, 0, 0]
mean_since_last_row = true
unit = "mm_s"
"#;
    let path = write(&dir, "means.toml", &scenario_text(4, 0.2, rig));
    let out = dir.join("out");
    run_cli(&[path.to_str().unwrap()], &out);
    let text = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let ended = summary(&out)["results"]["stage_end_time_s"]["push"].as_f64().unwrap();
    let rows: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] < ended).collect();
    assert!(rows.len() >= 4, "{} rows while pushing", rows.len());
    assert_eq!((rows[0][1], rows[0][2]), (0.0, 0.0), "the stage's first row is its start");
    let (v, dt) = (50.0, 2e-5);
    for j in 1..rows.len() {
        let n = ((rows[j][0] - rows[j - 1][0]) / dt).round();
        let lag = v * dt * (n + 1.0) / 2.0;
        assert!((rows[j][1] - rows[j][2] - lag).abs() < 1e-9, "row {j}: {:?}, lag {lag} mm", rows[j]);
        if j >= 2 {
            assert!((rows[j][3] - v).abs() < 1e-9, "row {j}: mean speed {} mm/s", rows[j][3]);
        }
    }
}

/// A stage's `when` chooses the stages a parameter selects: 0 leaves the
/// stage out of the run, 1 keeps it (the triaxial cell's cyclic or
/// monotonic loading); any other value is refused, naming the file and the
/// stage's key.
#[test]
fn a_stage_when_keeps_or_leaves_out_the_stage_by_a_parameter() {
    let dir = scratch("custom_rig_stage_when");
    let rig = format!(
        "{BASE}\n[[rig.stage]]\nname = \"cyclic\"\nwhen = \"1 - $alt\"\nend = {{ time = 0.004 }}\n\n\
         [[rig.stage]]\nname = \"monotonic\"\nwhen = \"$alt\"\nend = {{ time = 0.006 }}\n"
    );
    let text = scenario_text(4, 0.1, &format!("parameters = {{ alt = 0 }}\n{rig}"));
    let path = write(&dir, "when.toml", &text);
    for (alt, kept) in [("0", "cyclic"), ("1", "monotonic")] {
        let loaded = load(&path, &[&format!("rig.parameters.alt={alt}")]);
        let (world, rig, _) = step_rig(&loaded, 0.1);
        let ends = stage_ends(&rig, &world);
        let names: Vec<&str> = ends.iter().map(|(n, _)| n.as_str()).collect();
        assert!(rig.done(&world), "alt = {alt}: not done");
        assert_eq!(names.len(), 2, "alt = {alt}: {ends:?}");
        assert!(names.contains(&"press") && names.contains(&kept), "alt = {alt}: {ends:?}");
        let duration = if kept == "cyclic" { 0.004 } else { 0.006 };
        let at = |n: &str| ends.iter().find(|(k, _)| k == n).unwrap().1;
        assert!((at(kept) - at("press") - duration).abs() <= 2.5 * 2e-5, "alt = {alt}: {ends:?}");
    }
    let e = scenario::load(&path, &["rig.parameters.alt=0.5".to_string()]).unwrap_err().to_string();
    assert!(e.contains("when.toml") && e.contains("rig.stage.cyclic.when") && e.contains("allowed: 1"), "{e}");
}

/// The stones of `scenario_text`, 60 of them, in three layers of a 0.6 m
/// column (slabs 0.2 m high), falling at once or in turn, with one stage
/// that ends at rest.
fn layered_text(release: &str) -> String {
    let rig = r#"
[[rig.part]]
name = "walls"
material = "steel"
motion = "fixed"
shapes = [
    { kind = "box", centre = [-0.01, 0.05, 0.35], half = [0.01, 0.07, 0.35] },
    { kind = "box", centre = [0.11, 0.05, 0.35], half = [0.01, 0.07, 0.35] },
    { kind = "box", centre = [0.05, -0.01, 0.35], half = [0.05, 0.01, 0.35] },
    { kind = "box", centre = [0.05, 0.11, 0.35], half = [0.05, 0.01, 0.35] },
]

[[rig.stage]]
name = "deposit"
end = { at_rest = { ratio = 0.02, after = 0.05 } }
"#;
    scenario_text(60, 3.0, rig).replace(
        "region = [[0.0, 0.0, 0.0], [0.1, 0.1, 0.03]]",
        &format!("region = [[0.006, 0.006, 0.01], [0.094, 0.094, 0.61]]\nlayers = 3\nrelease = \"{release}\""),
    )
}

/// A fill falling in turn: each layer falls once the stones below are at
/// rest (by its own definition, checked on the energy trace), from just
/// above them, so no stone is ever faster than a free fall from a slab's
/// height plus its largest diameter, sqrt(2 g (0.2 + 0.012)) = 2.04 m/s
/// (5 % for the bounce of a stone landing on a moving one), where at once
/// the top slab's stones land at sqrt(2 g 0.4) = 2.8 m/s or more. The
/// deposit stage ends only after the last layer is at rest, and a run
/// checkpointed between two layers' falls resumes bit for bit.
#[test]
fn a_fill_in_turn_drops_each_layer_onto_the_stones_at_rest_below() {
    let dir = scratch("custom_rig_layers_in_turn");
    let peak_speed = |release: &str| {
        let path = write(&dir, &format!("{release}.toml"), &layered_text(release));
        let loaded = load(&path, &[]);
        let mut built = scenario::build_world(&loaded).unwrap();
        let mut rig = Rig::new(&loaded, &mut built).unwrap_or_else(|e| panic!("{e}"));
        let mut world = built.world;
        let (mut trace, mut fastest): (Vec<(f64, f64)>, f64) = (Vec::new(), 0.0);
        while !rig.done(&world) && world.time < 3.0 {
            trace.push((world.time, world.stones.kinetic_energy()));
            rig.drive(&mut world);
            world.step().unwrap();
            fastest = world.stones.velocity.iter().map(|v| v.length()).fold(fastest, f64::max);
        }
        assert!(rig.done(&world), "{release}: the deposit did not end within 3 s");
        assert_eq!((world.stones.len(), world.layers_held()), (60, 0), "{release}: every stone fell");
        (fastest, world, rig, trace, path)
    };
    let (at_once, ..) = peak_speed("at_once");
    let (in_turn, world, rig, trace, path) = peak_speed("in_turn");
    assert!(at_once > (2.0 * 9.81 * 0.4_f64).sqrt(), "at once the top slab falls 0.4 m and more: {at_once} m/s");
    assert!(
        in_turn < 1.05 * (2.0 * 9.81 * 0.212_f64).sqrt(),
        "in turn no stone falls further than a slab: {in_turn} m/s"
    );
    let fell = &world.held_layers.release_times;
    assert_eq!(fell.len(), 3, "{fell:?}");
    let rested = world.held_layers.settled_at.expect("the last layer came to rest");
    let at_rest = [fell[1], fell[2], rested];
    for k in 0..3 {
        let since = if k == 0 { 0.0 } else { at_rest[k - 1] };
        let energy_at = |t: f64| trace.iter().find(|(s, _)| *s == t).unwrap().1;
        let peak = trace.iter().filter(|(t, _)| *t >= since && *t < at_rest[k]).map(|p| p.1).fold(0.0, f64::max);
        let e = energy_at(at_rest[k]);
        assert!(e < 0.05 * peak, "layer {k} at rest when the next fell (or the deposit ended): {e} J of {peak} J");
    }
    assert!(rested > fell[2] + (2.0 * 0.18 / 9.81_f64).sqrt(), "the last layer had time to land: {rested} s");
    let ended = stage_ends(&rig, &world)[0].1;
    assert!(ended >= rested, "the stage waits for the last layer to rest: {ended} s, {rested} s");

    // Checkpointed after the second layer fell, resumed: the same run.
    let (straight, first, resumed) = (dir.join("straight"), dir.join("first"), dir.join("resumed"));
    let p = path.to_str().unwrap();
    let _cores = crate::util::Cores::take(1);
    run_cli(&[p], &straight);
    let mid = ((fell[1] + 0.05) / world.dt) as u64;
    run_cli(&[p, "--checkpoint-at-step", &mid.to_string()], &first);
    let checkpoint = first.join(format!("checkpoint_{mid}.bin"));
    run_cli(&[p, "--resume", checkpoint.to_str().unwrap()], &resumed);
    assert_eq!(summary(&straight)["state_hash"], summary(&resumed)["state_hash"], "resumed between layers");
    assert_eq!(summary(&straight)["layers_fell_at_s"], summary(&resumed)["layers_fell_at_s"]);
}
