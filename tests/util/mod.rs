//! Helpers shared by the tests: a scratch folder per test, small worlds of
//! one or two spheres for the contact physics, synthetic measurements
//! (`measured`) and the fuzzing of the input readers (`fuzz`).

pub mod fuzz;
pub mod measured;
pub mod slurm;

use ballast::compare::RigKind;
use ballast::contact::law::{InteractionSpec, PairTable};
use ballast::material::Material;
use ballast::math::{Pose, Quat, Real, Vec3};
use ballast::run::{RunOptions, RunOutcome, run};
use ballast::scenario::LoadedScenario;
use ballast::shape::{ShapeKind, ShapeReport, ShapeTemplate, Sphere};
use ballast::world::World;
use ballast::world::stones::Placement;
use ballast::world::structures::Motion;
use rapier3d_f64::geometry::SharedShape;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::sync::{Condvar, Mutex};

/// The comparable rig registered as `name` (`direct_shear`).
pub fn comparable_rig(name: &str) -> RigKind {
    RigKind::from_name(name).unwrap_or_else(|| panic!("no comparable rig '{name}'"))
}

/// The cores a test holds while it runs a rig or a diagnosis, out of the
/// machine's: a rig run takes as many as its threads (the quick rigs' tests
/// run on one thread, so two go side by side; a run on every core goes
/// alone), a diagnosis one (its runs share the process's rayon pool, so two
/// diagnoses side by side do not oversubscribe it). Measured on two cores:
/// one lock for every rig run and diagnosis instead made the suite's tests
/// take 944 s, against 870 s with this (single-threaded runs left a core
/// idle); the 23 binaries before them took ~744 s.
pub struct Cores {
    held: usize,
}

static FREE: Mutex<Option<usize>> = Mutex::new(None);
static RELEASED: Condvar = Condvar::new();

fn machine_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

impl Cores {
    /// Waits until `wanted` cores (at most the machine's) are free, and holds them.
    pub fn take(wanted: usize) -> Cores {
        let held = wanted.clamp(1, machine_cores());
        // A test that failed while holding cores has given them back on drop.
        let mut free = FREE.lock().unwrap_or_else(|p| p.into_inner());
        loop {
            let available = free.get_or_insert_with(machine_cores);
            if *available >= held {
                *available -= held;
                return Cores { held };
            }
            free = RELEASED.wait(free).unwrap_or_else(|p| p.into_inner());
        }
    }
}

impl Drop for Cores {
    fn drop(&mut self) {
        let mut free = FREE.lock().unwrap_or_else(|p| p.into_inner());
        *free.get_or_insert_with(machine_cores) += self.held;
        RELEASED.notify_all();
    }
}

/// `ballast::run::run`, holding the cores its threads use (0: every core).
pub fn run_rig(loaded: &LoadedScenario, options: &RunOptions) -> anyhow::Result<RunOutcome> {
    let threads = if options.threads > 0 { options.threads } else { loaded.scenario.simulation.threads };
    let _cores = Cores::take(if threads == 0 { usize::MAX } else { threads });
    run(loaded, options)
}

/// A fresh, empty folder for test `name` (names are unique across the
/// suite: one process runs every test), under the build's scratch space.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("scratch").join(format!("{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("creating {}: {e}", dir.display()));
    dir
}

pub fn material(name: &str, youngs_modulus: Real, poisson_ratio: Real, density: Real) -> Material {
    Material { name: name.into(), youngs_modulus, poisson_ratio, density }
}

/// A perfectly rigid wall material (E = infinity: E* and G* are the sphere's alone).
pub fn rigid() -> Material {
    material("rigid", Real::INFINITY, 0.3, 7800.0)
}

pub fn sphere(radius: Real) -> ShapeTemplate {
    let volume = 4.0 / 3.0 * PI * radius.powi(3);
    ShapeTemplate {
        name: format!("sphere_{radius}"),
        kind: ShapeKind::Sphere,
        spheres: vec![Sphere { centre: Vec3::ZERO, radius }],
        volume,
        principal_inertia_per_density: Vec3::splat(0.4 * volume * radius * radius),
        bounding_radius: radius,
        sieve_size: 2.0 * radius,
        report: ShapeReport {
            union_volume: volume,
            integration_tolerance: 0.0,
            mesh_volume: None,
            volume_ratio: None,
            mesh_sphericity: None,
        },
    }
}

/// A world of the given materials where every pair interacts by `spec`.
pub fn world(materials: Vec<Material>, spec: &InteractionSpec, gravity: Vec3, dt: Real) -> World {
    let mut laws = PairTable::new(materials.len());
    for a in 0..materials.len() {
        for b in a..materials.len() {
            laws.set(a, b, spec.law(&materials[a], &materials[b]));
        }
    }
    World::new(materials, laws, gravity, dt, 1e-4)
}

/// Adds a sphere stone of `radius` and material index `material`.
pub fn add_sphere(world: &mut World, radius: Real, material: u16, position: Vec3, velocity: Vec3, spin: Vec3) -> usize {
    let shape = world.add_template(sphere(radius));
    world.add_stone(
        shape,
        material,
        Placement { position, orientation: Quat::IDENTITY, velocity, angular_velocity: spin },
    )
}

/// Adds a fixed floor z = 0 (half-space, normal +z) of material index `material`.
pub fn add_floor(world: &mut World, material: u16) {
    world.structures.add(
        "floor",
        Motion::Fixed,
        Pose::IDENTITY,
        vec![(SharedShape::halfspace(Vec3::Z), Pose::IDENTITY)],
        material,
        0.0,
    );
    world.invalidate();
}

/// One sample of a contact's history.
#[derive(Debug, Clone, Copy)]
pub struct ContactSample {
    pub time: Real,
    pub normal_force: Real,
    pub overlap: Real,
}

/// History of the first touching contact, stepping until the contact has
/// opened again.
pub fn run_impact(world: &mut World, max_steps: u64) -> Vec<ContactSample> {
    let mut history = Vec::new();
    let mut touched = false;
    for _ in 0..max_steps {
        world.step().expect("stable impact");
        let sample = world
            .pair_results()
            .iter()
            .chain(world.surface_results())
            .find(|r| r.is_touching())
            .map(|r| ContactSample { time: world.time, normal_force: r.normal_force, overlap: r.overlap });
        match sample {
            Some(sample) => {
                touched = true;
                history.push(sample);
            }
            None if touched => return history,
            None => {}
        }
    }
    panic!("contact did not end within {max_steps} steps");
}

/// Final (velocity, angular velocity) of a sphere of `radius` thrown at a
/// rigid floor with `velocity` and `spin`, run until the contact has opened.
pub fn wall_rebound(
    sphere: Material,
    radius: Real,
    spec: &InteractionSpec,
    velocity: Vec3,
    spin: Vec3,
    dt: Real,
) -> (Vec3, Vec3) {
    let mut w = world(vec![sphere, rigid()], spec, Vec3::ZERO, dt);
    add_floor(&mut w, 1);
    add_sphere(&mut w, radius, 0, Vec3::new(0.0, 0.0, radius + 1e-3 * radius), velocity, spin);
    run_impact(&mut w, 10_000_000);
    (w.stones.velocity[0], w.stones.angular_velocity[0])
}
