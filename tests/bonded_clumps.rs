//! Parallel bonds of breakable clumps: the bond spring's stiffness, breakage
//! at its strength, and clumps that stay whole or break when dropped.

use crate::util::*;
use ballast::contact::bond::BondParams;
use ballast::contact::law::InteractionSpec;
use ballast::math::{Quat, Real, Vec3};
use ballast::shape::{ClumpOptions, ShapeTemplate, Sphere};
use ballast::world::World;
use ballast::world::stones::Placement;
use std::f64::consts::PI;

const R: Real = 0.01;
const RHO: Real = 2600.0;

fn params(tensile: Real, damping: Real) -> BondParams {
    BondParams {
        modulus: 1e9,
        stiffness_ratio: 1.0,
        radius_ratio: 1.0,
        tensile_strength: tensile,
        shear_strength: 1e12,
        damping_ratio: damping,
    }
}

/// Two spheres of radius R bonded at centre distance 2R, along x.
fn pair(p: BondParams, dt: Real) -> World {
    let spec = InteractionSpec::new(0.5, 0.5);
    let mut w = world(vec![material("rock", 1e9, 0.25, RHO), rigid()], &spec, Vec3::ZERO, dt);
    let spheres =
        [Sphere { centre: Vec3::new(-R, 0.0, 0.0), radius: R }, Sphere { centre: Vec3::new(R, 0.0, 0.0), radius: R }];
    let t = ShapeTemplate::clump("pair", &spheres, &ClumpOptions::default()).unwrap();
    let shape = w.add_template(t);
    w.add_bonded_clump(shape, 0, Placement::at_rest(Vec3::ZERO, Quat::IDENTITY), p);
    w
}

/// Pulls the pair apart at 0.4 m/s; the stretch from 2R in the step before
/// its bond broke (None if it held for 200,000 steps).
fn stretch_at_break(w: &mut World) -> Option<Real> {
    w.stones.velocity[0] = Vec3::new(-0.2, 0.0, 0.0);
    w.stones.velocity[1] = Vec3::new(0.2, 0.0, 0.0);
    for _ in 0..200_000 {
        let before = w.stones.position[1].x - w.stones.position[0].x - 2.0 * R;
        w.step().unwrap();
        if w.broken_bonds() == 1 {
            return Some(before);
        }
    }
    None
}

/// Bond normal stiffness K = k_n A = E_b / (2R) x pi R^2; two equal spheres
/// of mass m oscillate about the rest length with period 2 pi sqrt(m* / K),
/// m* = m / 2. Checked to 1 % over three periods (undamped).
#[test]
fn bonded_pair_oscillates_at_the_bond_stiffness() {
    let mut w = pair(params(1e12, 0.0), 2e-7);
    assert_eq!(w.bonds.len(), 1);
    let m = w.stones.mass[0];
    let stiffness = 1e9 / (2.0 * R) * PI * R * R;
    let period = 2.0 * PI * (0.5 * m / stiffness).sqrt();
    // Stretch by 1 um and release.
    w.stones.position[1].x += 1e-6;
    w.invalidate();
    let mut crossings = Vec::new();
    let mut last = 1e-6;
    while crossings.len() < 7 {
        w.step().unwrap();
        let stretch = w.stones.position[1].x - w.stones.position[0].x - 2.0 * R;
        if last > 0.0 && stretch <= 0.0 || last < 0.0 && stretch >= 0.0 {
            crossings.push(w.time);
        }
        last = stretch;
    }
    let measured = (crossings[6] - crossings[0]) / 3.0;
    println!("period {measured:.4e} s (theory {period:.4e} s)");
    assert!((measured - period).abs() / period < 0.01);
}

/// Thrown apart at 0.4 m/s (enough to stretch the undamped bond past its
/// strength), the bond breaks when its tensile stress k_n * stretch reaches
/// the strength: stretch = sigma_t (2R) / E_b (to 2 %; the step resolves the
/// stretch to 0.1 %).
#[test]
fn bond_breaks_at_its_tensile_strength() {
    let strength = 2e5;
    let mut w = pair(params(strength, 0.0), 1e-7);
    let stretch = stretch_at_break(&mut w).expect("the bond must break");
    let theory = strength * 2.0 * R / 1e9;
    println!("stretch at break {stretch:.4e} m (theory {theory:.4e} m)");
    assert!((stretch - theory).abs() / theory < 0.02);
    // Free fragments: no force, they keep moving apart.
    let gap = w.stones.position[1].x - w.stones.position[0].x;
    w.run(1000).unwrap();
    assert!(w.stones.position[1].x - w.stones.position[0].x > gap);
}

/// A bonded specimen continued with other bond parameters (a resumed
/// what-if): the pair, bonded unbreakable, takes a tensile strength of
/// 2e5 Pa and then breaks at that strength's stretch (to 2 %, as above); a
/// shape the new parameters do not cover is reported as keeping its bonds.
#[test]
fn bonds_take_renewed_parameters() {
    let strength = 2e5;
    let mut w = pair(params(1e12, 0.0), 1e-7);
    let kept = w.renew_bond_params(|t, _| (t.name == "pair").then(|| params(strength, 0.0)));
    assert!(kept.is_empty(), "{kept:?}");
    assert_eq!(w.bond_families[0].params.tensile_strength, strength);
    let stretch = stretch_at_break(&mut w).expect("the renewed bond must break");
    let theory = strength * 2.0 * R / 1e9;
    assert!((stretch - theory).abs() / theory < 0.02, "stretch at break {stretch:.4e} m, theory {theory:.4e} m");
    assert_eq!(w.renew_bond_params(|_, _| None), ["pair"]);
}

/// A bonded seed 004 clump falling onto a floor, hitting it at `speed`.
fn drop_clump(tensile: Real, speed: Real) -> (World, usize) {
    let spec = InteractionSpec::new(0.3, 0.5);
    let mut w = world(vec![material("rock", 1e9, 0.25, RHO), rigid()], &spec, Vec3::new(0.0, 0.0, -9.81), 5e-7);
    add_floor(&mut w, 1);
    let path = format!("{}/assets/clumps/seed004_aspect15_10.txt", env!("CARGO_MANIFEST_DIR"));
    let spheres = ballast::shape::read_clump_file(&path).unwrap();
    let t = ShapeTemplate::clump("c", &spheres, &ClumpOptions::default()).unwrap();
    let r = t.bounding_radius;
    let shape = w.add_template(t);
    let q = Quat::from_rotation_y(0.4) * Quat::from_rotation_x(0.3);
    let mut at = Placement::at_rest(Vec3::new(0.0, 0.0, r + 1e-3), q);
    at.velocity = Vec3::new(0.0, 0.0, -speed);
    let bodies = w.add_bonded_clump(shape, 0, at, params(tensile, 0.1));
    (w, bodies.len())
}

/// A bonded clump's spheres hold the rigid clump's solid volume between
/// them (their template spheres overlap: counted by sphere, the volume would
/// be larger), so porosities and bulk densities of bonded specimens are
/// those of the stones.
#[test]
fn bonded_spheres_share_their_clump_volume() {
    let (w, spheres) = drop_clump(1e9, 0.3);
    let clump = w.templates.iter().find(|t| t.name == "c").unwrap().volume;
    let solid: Real = (0..spheres).map(|b| w.solid_volume(b)).sum();
    let by_sphere: Real = (0..spheres).map(|b| w.templates[w.stones.shape[b] as usize].volume).sum();
    assert!((solid - clump).abs() < 1e-12 * clump, "bonded spheres {solid} m^3, clump {clump} m^3");
    assert!(by_sphere > 1.01 * clump, "the clump's spheres overlap: {by_sphere} m^3 against {clump} m^3");
}

/// Strong bonds: the clump lands at 0.3 m/s and comes to rest whole (19
/// bonds, none broken; every sphere keeps its bonded distance to 0.1 %).
/// Weak bonds: landing at 2 m/s breaks some.
#[test]
fn dropped_clump_stays_whole_with_strong_bonds_and_breaks_with_weak_ones() {
    let (mut w, spheres) = drop_clump(1e9, 0.3);
    assert_eq!(spheres, 10);
    assert_eq!(w.bonds.len(), 19, "seed 004's clump has 19 bonds");
    w.run(200_000).unwrap();
    assert_eq!(w.broken_bonds(), 0);
    for b in &w.bonds {
        let [i, j] = b.balls.map(|k| k as usize);
        let d = w.stones.ball_position[i].distance(w.stones.ball_position[j]);
        assert!((d - b.rest_length).abs() / b.rest_length < 1e-3, "bond stretched to {d} from {}", b.rest_length);
    }
    let (mut weak, _) = drop_clump(1e5, 2.0);
    weak.run(20_000).unwrap();
    println!("weak bonds: {} of 19 broken", weak.broken_bonds());
    assert!(weak.broken_bonds() > 0);
}

/// A scenario's `bonds` table makes its clumps breakable: every stone of the
/// fill becomes ten bonded sphere bodies with 19 bonds, and the default time
/// step respects the bonds' critical step.
#[test]
fn scenario_bonds_table_builds_breakable_clumps() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/settle.toml");
    let overrides = [
        "fill.0.shapes={ clump = 1 }",
        "fill.0.count=5",
        "shape.1.bonds={ tensile_strength = 1e6, shear_strength = 1.6e6 }",
    ]
    .map(String::from);
    let loaded = ballast::scenario::load(&path, &overrides).unwrap();
    let built = ballast::scenario::build_world(&loaded).unwrap();
    assert_eq!(built.world.stones.len(), 50, "5 clumps of 10 sphere bodies");
    assert_eq!(built.world.bonds.len(), 5 * 19);
    assert!(
        built.world.dt <= built.timestep.bond_limit,
        "dt {} above the bond limit {}",
        built.world.dt,
        built.timestep.bond_limit
    );
}

/// A prepared specimen's rigid clumps made breakable where they lie (the
/// breakage what-if of `diagnose`): every ball keeps its index, position and
/// velocity, the mass and the momentum stay the same, the other stones are
/// copied bit for bit, and the new bonds start unstressed, so a clump in
/// free flight stays whole at its rigid distances.
#[test]
fn rigid_clumps_become_bonded_clumps_where_they_lie() {
    let spec = InteractionSpec::new(0.5, 0.5);
    let mut w = world(vec![material("rock", 1e9, 0.25, RHO), rigid()], &spec, Vec3::ZERO, 1e-6);
    let spheres =
        [Sphere { centre: Vec3::new(-R, 0.0, 0.0), radius: R }, Sphere { centre: Vec3::new(R, 0.0, 0.0), radius: R }];
    let pair = w.add_template(ShapeTemplate::clump("pair", &spheres, &ClumpOptions::default()).unwrap());
    let single = w.add_template(ShapeTemplate::sphere("single", R));
    let mut at = Placement::at_rest(Vec3::new(0.0, 0.0, 0.0), Quat::from_rotation_z(0.3));
    at.velocity = Vec3::new(0.1, -0.2, 0.05);
    at.angular_velocity = Vec3::new(0.0, 0.0, 3.0);
    w.add_stone(pair, 0, at);
    w.add_stone(single, 0, Placement::at_rest(Vec3::new(0.0, 0.1, 0.0), Quat::IDENTITY));
    w.run(10).unwrap();
    let (balls, mass) = (w.stones.ball_position.clone(), w.stones.mass.iter().sum::<Real>());
    let momentum = w.stones.velocity[0] * w.stones.mass[0];
    let single_state = (w.stones.position[1], w.stones.velocity[1], w.stones.mass[1]);

    let converted = w.bond_rigid_clumps(|t, _| (t.name == "pair").then(|| params(1e12, 0.0)));
    assert_eq!(converted, 1);
    assert_eq!(w.stones.len(), 3, "two sphere bodies and the single stone");
    assert_eq!(w.stones.ball_position, balls, "balls keep their indices and places");
    assert_eq!(w.bonds.len(), 1);
    assert!((w.stones.mass.iter().sum::<Real>() - mass).abs() < 1e-12 * mass);
    let new_momentum = w.stones.velocity[0] * w.stones.mass[0] + w.stones.velocity[1] * w.stones.mass[1];
    assert!((new_momentum - momentum).length() < 1e-12 * momentum.length());
    assert_eq!((w.stones.position[2], w.stones.velocity[2], w.stones.mass[2]), single_state);

    w.run(20_000).unwrap();
    assert_eq!(w.broken_bonds(), 0);
    let d = w.stones.ball_position[0].distance(w.stones.ball_position[1]);
    assert!((d - 2.0 * R).abs() < 1e-4 * R, "the spinning pair's spheres at {d}, bonded at {}", 2.0 * R);
}

/// A scanned stone's `bonds` table makes it breakable as a clump's does:
/// each of its ten fitted spheres becomes a body, glued to the others by
/// bonds that hold the stone together (at least nine, a spanning tree),
/// and bad bond parameters are refused with the shape's key.
#[test]
fn scanned_stones_with_bonds_are_breakable() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/triaxial_stones_quick.toml");
    let bonded = |extra: &str| {
        let overrides = [
            "fill.0.shapes={ stone_004 = 1 }".to_string(),
            "fill.0.count=4".to_string(),
            format!("shape.0.bonds={{ tensile_strength = 1e6, shear_strength = 1.6e6{extra} }}"),
        ];
        ballast::scenario::load(&path, &overrides)
    };
    let built = ballast::scenario::build_world(&bonded("").unwrap()).unwrap();
    assert_eq!(built.world.stones.len(), 40, "4 stones of 10 sphere bodies");
    assert!(built.world.bonds.len() >= 4 * 9, "{} bonds for 4 stones of 10 spheres", built.world.bonds.len());
    let error = bonded(", radius_ratio = 2.0").unwrap_err().to_string();
    assert!(error.contains("shape[0].bonds.radius_ratio") && error.contains("is 2"), "{error}");
}

/// Six spheres overlapping along a line (spacing 0.4 R: each is bonded to
/// all five others, as the ten fitted spheres of a scanned stone are to up
/// to nine),
/// perturbed and left undamped for 20,000 steps at dt = 0.9 x the single
/// bond's critical step 2 sqrt(m*/K), the bound `bond_limit` used before
/// stop 27: the cluster blows up. At half the critical step that
/// `bond_limit` now states (2.5 x the limit, where the warning starts) it
/// stays bounded: no blow-up, and no ball moves from its place by more than
/// 0.1 R (the perturbation is 1e-4 R; a growing mode passes 0.1 R within a
/// few hundred steps). The blow-up's advice names the bond's step.
#[test]
fn the_bond_step_limit_holds_a_cluster_of_overlapping_spheres() {
    let cluster = |dt: Real| {
        let spec = InteractionSpec::new(0.5, 0.5);
        let mut w = world(vec![material("rock", 1e9, 0.25, RHO), rigid()], &spec, Vec3::ZERO, dt);
        let spheres: Vec<Sphere> =
            (0..6).map(|k| Sphere { centre: Vec3::new(0.4 * R * k as Real, 0.0, 0.0), radius: R }).collect();
        let t = ShapeTemplate::clump("line", &spheres, &ClumpOptions::default()).unwrap();
        let shape = w.add_template(t);
        w.add_bonded_clump(shape, 0, Placement::at_rest(Vec3::ZERO, Quat::IDENTITY), params(1e12, 0.0));
        for (k, p) in w.stones.position.iter_mut().enumerate() {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            *p += Vec3::new(s, 0.5 * s, -0.3 * s) * 1e-4 * R;
        }
        w.invalidate();
        w
    };
    let probe = cluster(1.0);
    assert_eq!(probe.bonds.len(), 15, "every pair is bonded: the farthest, 2 R apart, touch");
    let start = probe.stones.position.clone();
    let m = probe.stones.mass[0];
    let single_bond_critical = 2.0 * (0.5 * m / (1e9 / (2.0 * R) * PI * R * R)).sqrt();
    let limit = ballast::timestep::bond_limit(&probe);
    println!(
        "single bond's critical step {single_bond_critical:.3e} s; bond_limit {limit:.3e} s (critical {:.3e} s)",
        5.0 * limit
    );
    let moved = |dt: Real| -> Result<Real, String> {
        let mut w = cluster(dt);
        w.run(20_000).map_err(|e| e.to_string())?;
        Ok(w.stones.position.iter().zip(&start).map(|(a, b)| a.distance(*b)).fold(0.0, Real::max))
    };
    match moved(0.9 * single_bond_critical) {
        Ok(d) => assert!(d > 0.1 * R, "at 0.9 x the single bond's step it must blow up: moved {d:.3e} m"),
        // The blow-up names the bond, not the contacts its fling makes.
        Err(why) => assert!(why.contains("critical step of the stiffest bond"), "{why}"),
    }
    let now = moved(2.5 * limit).expect("no blow-up at half the stated critical step");
    assert!(now < 0.1 * R, "bounded at half the stated critical step: moved {now:.3e} m");
}
