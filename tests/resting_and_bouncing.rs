//! A sphere resting on a plane settles at the Hertz static overlap, and an
//! elastic sphere bouncing on a plane keeps its energy.

use crate::util::*;
use ballast::contact::law::InteractionSpec;
use ballast::math::{Real, Vec3};
use std::f64::consts::PI;

const G: Real = 9.81;

/// Hertz static overlap d = (3 m g / (4 E* sqrt(R)))^(2/3), to 0.5 % after
/// the damped oscillation has died out (e = 0.3).
#[test]
fn resting_sphere_settles_at_the_hertz_static_overlap() {
    for (e, r) in [(1e8, 0.01), (5e6, 0.02), (6e10, 0.03)] {
        let (nu, rho): (Real, Real) = (0.25, 2600.0);
        let spec = InteractionSpec::new(0.3, 0.5);
        let m = rho * 4.0 / 3.0 * PI * r * r * r;
        let e_star = e / (1.0 - nu * nu);
        let overlap = (3.0 * m * G / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
        let t_c = ballast::timestep::hertz_contact_time(m, r, e_star, 0.1);
        let dt = t_c / 100.0;
        let mut w = world(vec![material("rock", e, nu, rho), rigid()], &spec, Vec3::new(0.0, 0.0, -G), dt);
        add_floor(&mut w, 1);
        add_sphere(&mut w, r, 0, Vec3::new(0.0, 0.0, r), Vec3::ZERO, Vec3::ZERO);
        w.run(20_000).unwrap();
        let measured = r - w.stones.position[0].z;
        println!("E {e:.1e}, R {r}: overlap {measured:.5e} m (Hertz {overlap:.5e})");
        assert!((measured - overlap).abs() / overlap < 0.005);
    }
}

/// With e = 1 (no damping) the energy m g z + m v^2 / 2 (+ the contact's
/// elastic energy, zero at the apex) of a sphere dropped from 0.1 m is the
/// same at each apex: after 10 bounces the apex height equals
/// the drop height to 0.01 % (velocity Verlet's energy error is O(dt^2) per contact and
/// does not drift).
#[test]
fn elastic_bouncing_sphere_conserves_energy() {
    let (e, nu, rho, r): (Real, Real, Real, Real) = (1e8, 0.25, 2600.0, 0.01);
    let mut spec = InteractionSpec::new(1.0, 0.5);
    spec.tensile = true;
    let drop = 0.1;
    let m = rho * 4.0 / 3.0 * PI * r * r * r;
    let speed = (2.0 * G * drop).sqrt();
    let dt = ballast::timestep::hertz_contact_time(m, r, e / (1.0 - nu * nu), speed) / 200.0;
    let mut w = world(vec![material("rock", e, nu, rho), rigid()], &spec, Vec3::new(0.0, 0.0, -G), dt);
    add_floor(&mut w, 1);
    add_sphere(&mut w, r, 0, Vec3::new(0.0, 0.0, r + drop), Vec3::ZERO, Vec3::ZERO);
    let energy = |w: &ballast::world::World| {
        m * G * (w.stones.position[0].z - r) + 0.5 * m * w.stones.velocity[0].length_squared()
    };
    let initial = energy(&w);
    let mut apexes = Vec::new();
    let mut rising = false;
    while apexes.len() < 10 {
        w.step().unwrap();
        let vz = w.stones.velocity[0].z;
        if rising && vz <= 0.0 {
            apexes.push(w.stones.position[0].z - r);
        }
        rising = vz > 0.0;
    }
    let worst = apexes.iter().map(|h| (h - drop).abs() / drop).fold(0.0, Real::max);
    println!(
        "apex heights {apexes:?}; worst deviation {:.2e}; energy now {:.6e} J (start {initial:.6e})",
        worst,
        energy(&w)
    );
    assert!(worst < 1e-4);
}
