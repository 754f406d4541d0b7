//! Rolling resistance: a rolling and a twisting sphere decelerate as the
//! constant-torque theory predicts, and a tetrahedral heap stands still
//! under EPSD while type A chatters.

use crate::util::*;
use ballast::contact::law::{InteractionSpec, RollingChoice};
use ballast::math::{Real, Vec3};
use std::f64::consts::PI;

const G: Real = 9.81;

/// Hertz static overlap of a sphere resting on a rigid plane.
fn resting_overlap(m: Real, r: Real, e_star: Real) -> Real {
    (3.0 * m * G / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0)
}

/// A sphere rolling without slip on a plane under a constant rolling moment
/// mu_r R Fn decelerates at a = 5/7 mu_r g (m a = F, I a / R = -F R - mu_r R m g
/// with I = 2/5 m R^2), so it stops after v0 / a and travels v0^2 / (2 a).
/// Checked to 2 % (the lever is R - d/2 and the stop is resolved to one step).
#[test]
fn constant_torque_rolling_decelerates_at_five_sevenths_mu_r_g() {
    let (r, rho, e, nu, v0, mu_r): (Real, Real, Real, Real, Real, Real) = (0.01, 2600.0, 1e8, 0.25, 0.3, 0.05);
    let mut spec = InteractionSpec::new(0.5, 0.8);
    spec.rolling = RollingChoice::Constant;
    spec.rolling_friction = mu_r;
    let dt = 2e-5;
    let mut w = world(vec![material("rock", e, nu, rho), rigid()], &spec, Vec3::new(0.0, 0.0, -G), dt);
    add_floor(&mut w, 1);
    let m = rho * 4.0 / 3.0 * PI * r.powi(3);
    let z = r - resting_overlap(m, r, e / (1.0 - nu * nu));
    // Rolling along +x: omega about +y with omega r = v0.
    add_sphere(&mut w, r, 0, Vec3::new(0.0, 0.0, z), Vec3::new(v0, 0.0, 0.0), Vec3::new(0.0, v0 / r, 0.0));
    let a = 5.0 / 7.0 * mu_r * G;
    let mut stop_time = None;
    while w.time < 2.0 * v0 / a {
        w.step().unwrap();
        if stop_time.is_none() && w.stones.velocity[0].x <= 0.0 {
            stop_time = Some(w.time);
        }
    }
    let stop_time = stop_time.expect("the sphere stops");
    let distance = w.stones.position[0].x;
    println!("stop after {stop_time:.4} s (theory {:.4}), {distance:.5} m (theory {:.5})", v0 / a, v0 * v0 / (2.0 * a));
    assert!((stop_time - v0 / a).abs() / (v0 / a) < 0.02);
    assert!((distance - v0 * v0 / (2.0 * a)).abs() / (v0 * v0 / (2.0 * a)) < 0.02);
}

/// Seed 004's eq 4 opposes the whole relative angular velocity, twisting
/// included: a sphere resting on a plane and spinning about the plane's
/// normal (no rolling, no slip at the contact point) is braked by the moment
/// mu_r R m g, so it decelerates at mu_r R m g / I = 5/2 mu_r g / R and stops
/// after omega0 R / (5/2 mu_r g). Checked to 2 %. EPSD (Ai et al.) resists
/// rolling only and leaves the spin alone (to 0.1 %).
#[test]
fn constant_torque_brakes_a_twisting_sphere_at_five_halves_mu_r_g_over_r() {
    let (r, rho, e, nu, spin, mu_r): (Real, Real, Real, Real, Real, Real) = (0.01, 2600.0, 1e8, 0.25, 20.0, 0.05);
    let twirl = |rolling: RollingChoice, duration: Real| {
        let mut spec = InteractionSpec::new(0.5, 0.8);
        spec.rolling = rolling;
        spec.rolling_friction = mu_r;
        let mut w = world(vec![material("rock", e, nu, rho), rigid()], &spec, Vec3::new(0.0, 0.0, -G), 2e-5);
        add_floor(&mut w, 1);
        let m = rho * 4.0 / 3.0 * PI * r.powi(3);
        let z = r - resting_overlap(m, r, e / (1.0 - nu * nu));
        add_sphere(&mut w, r, 0, Vec3::new(0.0, 0.0, z), Vec3::ZERO, Vec3::new(0.0, 0.0, spin));
        let mut stop_time = None;
        while w.time < duration {
            w.step().unwrap();
            if stop_time.is_none() && w.stones.angular_velocity[0].z <= 0.0 {
                stop_time = Some(w.time);
            }
        }
        (stop_time, w.stones.angular_velocity[0].z)
    };
    let theory = spin * r / (2.5 * mu_r * G);
    let (stop_time, _) = twirl(RollingChoice::Constant, 1.5 * theory);
    let stop_time = stop_time.expect("type A stops the spin");
    println!("type A: spin stops after {stop_time:.4} s (theory {theory:.4})");
    assert!((stop_time - theory).abs() / theory < 0.02);
    let (epsd_stop, epsd_spin) = twirl(RollingChoice::Epsd, theory);
    println!("EPSD: spin {epsd_spin:.4} rad/s after {theory:.4} s (started at {spin})");
    assert!(epsd_stop.is_none() && (epsd_spin - spin).abs() / spin < 1e-3, "EPSD must not resist twisting");
}

/// Three spheres in a touching triangle with a fourth on top, on a floor
/// inclined at 0.1 rad (gravity tilted). A sphere at rest on a slope needs a
/// rolling moment m g R sin(theta) <= mu_r R m g cos(theta): with mu_r = 0.3 >
/// tan(0.1) the heap can stand; without rolling resistance it rolls away.
/// Returns (distance the top sphere travelled over the run, largest
/// displacement of any sphere over the last half of the run, RMS angular
/// velocity over the same half).
fn heap(rolling: RollingChoice, mu_r: Real) -> (Real, Real, Real) {
    let (r, rho, e, nu): (Real, Real, Real, Real) = (0.01, 2600.0, 1e8, 0.25);
    let mut spec = InteractionSpec::new(0.3, 0.8);
    spec.rolling = rolling;
    spec.rolling_friction = mu_r;
    let dt = 2e-5;
    let slope: Real = 0.1;
    let gravity = G * Vec3::new(slope.sin(), 0.0, -slope.cos());
    let mut w = world(vec![material("rock", e, nu, rho), rigid()], &spec, gravity, dt);
    add_floor(&mut w, 1);
    let side = 2.0 * r;
    let base =
        [Vec3::new(0.0, 0.0, 0.0), Vec3::new(side, 0.0, 0.0), Vec3::new(0.5 * side, 0.5 * 3f64.sqrt() * side, 0.0)];
    let centroid = (base[0] + base[1] + base[2]) / 3.0;
    for p in base {
        add_sphere(&mut w, r, 0, p + Vec3::new(0.0, 0.0, r), Vec3::ZERO, Vec3::ZERO);
    }
    let top = centroid + Vec3::new(0.0, 0.0, r + (2.0f64 / 3.0).sqrt() * side + 1e-5);
    add_sphere(&mut w, r, 0, top, Vec3::ZERO, Vec3::ZERO);
    let steps = 50_000;
    let top_start = w.stones.position[3];
    w.run(steps / 2).unwrap();
    let start = w.stones.position.clone();
    let mut spin2 = 0.0;
    for _ in 0..steps / 2 {
        w.step().unwrap();
        spin2 += w.stones.angular_velocity.iter().map(|o| o.length_squared()).sum::<Real>();
    }
    let creep = w.stones.position.iter().zip(&start).map(|(a, b)| a.distance(*b)).fold(0.0, Real::max);
    (top_start.distance(w.stones.position[3]), creep, (spin2 / (2.0 * steps as Real)).sqrt())
}

/// Without rolling resistance the heap rolls down the slope (centimetres in
/// 1 s). With EPSD (mu_r = 0.3) it stands still: over the last 0.5 s no
/// sphere moves more than 0.1 um and the spin decays below 1e-4 rad/s. With
/// the constant torque of type A it stands too, but the moment flips with the
/// sign of omega every step: the spins chatter at more than 100 times EPSD's
/// and the heap creeps (micrometres per second).
#[test]
fn epsd_heap_stands_still_where_type_a_chatters() {
    let (collapse, _, _) = heap(RollingChoice::None, 0.0);
    let (epsd_drop, epsd_creep, epsd_spin) = heap(RollingChoice::Epsd, 0.3);
    let (a_drop, a_creep, a_spin) = heap(RollingChoice::Constant, 0.3);
    println!("no rolling resistance: top sphere travelled {collapse:.3e} m");
    println!("EPSD: travelled {epsd_drop:.3e} m, creep {epsd_creep:.3e} m, rms spin {epsd_spin:.3e} rad/s");
    println!("type A: travelled {a_drop:.3e} m, creep {a_creep:.3e} m, rms spin {a_spin:.3e} rad/s");
    assert!(collapse > 0.01, "without rolling resistance the heap must roll away");
    assert!(epsd_drop < 1e-3 && a_drop < 1e-3, "with rolling resistance the heap must stand");
    assert!(epsd_creep < 1e-7 && epsd_spin < 1e-4, "EPSD heap must stand still");
    assert!(a_spin > 100.0 * epsd_spin, "type A must chatter");
    assert!(a_creep > 1e-6, "type A's chatter makes the heap creep down the slope");
}
