//! The peers' `settle` (spheres) and `settle_clump` (10-sphere clumps)
//! scenarios, exactly as ../shared/peers/README.md specifies them: Hertz-
//! Mindlin with E = 5 MPa, nu = 0.25, mu = 0.5, LIGGGHTS' damping formula with
//! e = 0.4363104 (binary restitution 0.50 with the normal force clipped), walls
//! of the same material as infinite planes (R* = R, m* = m), dt = 2e-5 s,
//! Verlet skin 2 mm (LIGGGHTS `neighbor 0.002 bin`).

use super::lattice::{DENSITY, Lattice, RADIUS};
use super::{BenchResult, peak_rss_kb};
use crate::contact::law::{DampingModel, InteractionSpec, PairTable};
use crate::material::Material;
use crate::math::{Pose, Quat, Real, Vec3};
use crate::sense;
use crate::shape::{ClumpOptions, ShapeTemplate, Sphere};
use crate::specimen::placement::{random_orientation, random_positions};
use crate::world::World;
use crate::world::stones::Placement;
use crate::world::structures::Motion;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::geometry::SharedShape;
use std::time::Instant;

pub const DT: Real = 2e-5;
pub const SKIN: Real = 0.002;
/// LIGGGHTS' `coefficientRestitution 0.4363104` gives beta = 0.2330201.
pub const PEER_RESTITUTION: Real = 0.4363104;

/// An empty world with the peers' material, law and open-top box of side L.
pub fn peer_world(side: Real) -> World {
    let grain = Material { name: "grain".into(), youngs_modulus: 5e6, poisson_ratio: 0.25, density: DENSITY };
    let mut spec = InteractionSpec::new(PEER_RESTITUTION, 0.5);
    spec.damping = DampingModel::Formula;
    let mut laws = PairTable::new(1);
    laws.set(0, 0, spec.law(&grain, &grain));
    let mut world = World::new(vec![grain], laws, Vec3::new(0.0, 0.0, -9.81), DT, SKIN);
    let walls = [
        ("floor", Vec3::Z, Vec3::ZERO),
        ("x0", Vec3::X, Vec3::ZERO),
        ("x1", -Vec3::X, Vec3::new(side, 0.0, 0.0)),
        ("y0", Vec3::Y, Vec3::ZERO),
        ("y1", -Vec3::Y, Vec3::new(0.0, side, 0.0)),
    ];
    for (name, normal, point) in walls {
        world.add_structure(
            name,
            Motion::Fixed,
            Pose::IDENTITY,
            vec![(SharedShape::halfspace(normal), Pose::from_translation(point))],
            0,
            0.0,
        );
    }
    world
}

/// `settle`: N spheres of radius 10 mm on the lattice.
pub fn settle_world(lattice: &Lattice) -> World {
    let mut world = peer_world(lattice.side);
    let shape = world.add_template(ShapeTemplate::sphere("sphere", RADIUS));
    for &p in &lattice.positions {
        world.add_stone(shape, 0, Placement::at_rest(p, Quat::IDENTITY));
    }
    world
}

/// `settle_clump`: clumps of `template` at random non-overlapping positions
/// (bounding spheres) and orientations in [0, L]^2 x [0, h].
pub fn clump_world(template: &[Sphere], clumps: usize, side: Real, height: Real, seed: u64) -> anyhow::Result<World> {
    let mut world = peer_world(side);
    let t = ShapeTemplate::clump("tetra10", template, &ClumpOptions::default())?;
    let radii = vec![t.bounding_radius; clumps];
    let shape = world.add_template(t);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let positions = random_positions(&mut rng, Vec3::ZERO, Vec3::new(side, side, height), &radii, &[])
        .map_err(|e| anyhow::anyhow!("settle_clump: {e}"))?;
    for p in positions {
        let q = random_orientation(&mut rng);
        world.add_stone(shape, 0, Placement::at_rest(p, q));
    }
    Ok(world)
}

/// Seed 004's sphere model at its size: 11,182 spheres of 40 mm, granite
/// (E = 60 GPa, nu = 0.1, rho = 2700 kg/m3, mu = 0.7, e = 5e-3), dt = 4.43e-6 s
/// (0.2 x Rayleigh, seed 004 table 4), as a packed specimen: a lattice with
/// 0.1 mm gaps in its 1.0 m x 2.1 m box, so the run measures a dense pack
/// (the seed's cost is for its loaded specimen), not free fall.
pub fn seed004_world(seed: u64) -> World {
    let granite = Material { name: "granite".into(), youngs_modulus: 60e9, poisson_ratio: 0.1, density: 2700.0 };
    let mut laws = PairTable::new(1);
    laws.set(0, 0, InteractionSpec::new(5e-3, 0.7).law(&granite, &granite));
    let (radius, pitch, nx, ny) = (0.02, 0.0401, 24usize, 52usize);
    let mut world = World::new(vec![granite], laws, Vec3::new(0.0, 0.0, -9.81), 4.43e-6, 0.2 * radius);
    let (lx, ly) = (1.0, 2.1);
    let walls = [
        ("floor", Vec3::Z, Vec3::ZERO),
        ("x0", Vec3::X, Vec3::ZERO),
        ("x1", -Vec3::X, Vec3::new(lx, 0.0, 0.0)),
        ("y0", Vec3::Y, Vec3::ZERO),
        ("y1", -Vec3::Y, Vec3::new(0.0, ly, 0.0)),
    ];
    for (name, normal, point) in walls {
        world.add_structure(
            name,
            Motion::Fixed,
            Pose::IDENTITY,
            vec![(SharedShape::halfspace(normal), Pose::from_translation(point))],
            0,
            0.0,
        );
    }
    let shape = world.add_template(ShapeTemplate::sphere("sphere", radius));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for k in 0..11_182usize {
        let (i, j, l) = (k % nx, (k / nx) % ny, k / (nx * ny));
        let jitter =
            Vec3::new(rng.random_range(-4e-5..4e-5), rng.random_range(-4e-5..4e-5), rng.random_range(-4e-5..4e-5));
        let p = Vec3::new(pitch * (i as Real + 0.5), pitch * (j as Real + 0.5), pitch * (l as Real + 0.5)) + jitter;
        world.add_stone(shape, 0, Placement::at_rest(p, Quat::IDENTITY));
    }
    world
}

/// Steps `world` `steps` times on `threads` threads, timing only the loop.
pub fn run(case: &str, mut world: World, steps: u64, threads: usize, footprint: Real) -> anyhow::Result<BenchResult> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    world.compute_forces().map_err(|e| anyhow::anyhow!("{e}"))?;
    let start = Instant::now();
    pool.install(|| world.run(steps)).map_err(|e| anyhow::anyhow!("{e}"))?;
    let loop_seconds = start.elapsed().as_secs_f64();
    let stats = sense::contact_stats(&world);
    // Heights of the ball centres (the peers report sphere centres for clumps).
    let z: Vec<Real> = world.stones.ball_position.iter().map(|p| p.z).collect();
    let zmax = z.iter().cloned().fold(Real::NEG_INFINITY, Real::max);
    let zmean = z.iter().sum::<Real>() / z.len().max(1) as Real;
    let d = 2.0 * RADIUS;
    let phi = (world.stones.ball_count() == world.stones.len()).then(|| {
        sense::solid_fraction(&world, Vec3::new(0.0, 0.0, 2.0 * d), Vec3::new(footprint, footprint, zmax - 2.0 * d))
    });
    Ok(BenchResult {
        case: case.to_string(),
        stones: world.stones.len(),
        balls: world.stones.ball_count(),
        threads: pool.current_num_threads(),
        steps,
        loop_seconds,
        contacts: stats.contacts,
        coordination: stats.coordination,
        zmax,
        zmean,
        phi,
        rebuilds: world.neighbors.builds,
        peak_rss_kb: peak_rss_kb(),
    })
}
