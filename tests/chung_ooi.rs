//! Chung & Ooi (2011) impact benchmarks, tests 1-8 (inputs and digitized
//! curves in ../shared/data/chung_ooi/, copied into tests/data/chung_ooi/).
//!
//! Tolerances: normal impacts are checked against Hertz theory to 2 % (the
//! issue's bar; the constant 2.87 itself is 0.06 % off the exact 2.868, and a
//! time step of t_c/2000 resolves t_c to 0.05 %). Damped restitution to 1 %.
//! Oblique impacts: see each test.

use crate::util::*;
use ballast::contact::law::InteractionSpec;
use ballast::math::{Real, Vec3};
use std::f64::consts::PI;

/// Hertz theory of a normal impact at relative speed `v`.
struct Hertz {
    contact_time: Real,
    max_overlap: Real,
    max_force: Real,
}

fn hertz(m_eff: Real, r_eff: Real, e_eff: Real, v: Real) -> Hertz {
    let max_overlap = (15.0 * m_eff * v * v / (16.0 * r_eff.sqrt() * e_eff)).powf(0.4);
    Hertz {
        contact_time: 2.87 * (m_eff * m_eff / (r_eff * e_eff * e_eff * v)).powf(0.2),
        max_overlap,
        max_force: 4.0 / 3.0 * e_eff * r_eff.sqrt() * max_overlap.powf(1.5),
    }
}

fn relative_error(value: Real, reference: Real) -> Real {
    (value - reference).abs() / reference.abs()
}

/// Contact time, peak overlap and peak force of a sampled impact.
fn measured(samples: &[ContactSample], dt: Real) -> (Real, Real, Real) {
    let duration = samples.len() as Real * dt;
    let overlap = samples.iter().map(|s| s.overlap).fold(0.0, Real::max);
    let force = samples.iter().map(|s| s.normal_force).fold(0.0, Real::max);
    (duration, overlap, force)
}

fn assert_hertz(label: &str, samples: &[ContactSample], dt: Real, theory: &Hertz) {
    let (tc, overlap, force) = measured(samples, dt);
    println!(
        "{label}: t_c {:.4e} s (Hertz {:.4e}), d_max {:.4e} m ({:.4e}), F_max {:.4e} N ({:.4e})",
        tc, theory.contact_time, overlap, theory.max_overlap, force, theory.max_force
    );
    assert!(relative_error(tc, theory.contact_time) < 0.02, "{label}: contact time");
    assert!(relative_error(overlap, theory.max_overlap) < 0.02, "{label}: peak overlap");
    assert!(relative_error(force, theory.max_force) < 0.02, "{label}: peak force");
}

/// Digitized force-time curve of `material` from a Chung & Ooi CSV.
fn digitized_force(file: &str, material: &str) -> Vec<(Real, Real)> {
    let path = format!("{}/tests/data/chung_ooi/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .filter_map(|line| {
            let cols: Vec<&str> = line.split(',').collect();
            (cols[0] == material)
                .then(|| (cols[1].parse::<Real>().unwrap() * 1e-6, cols[2].parse::<Real>().unwrap() * 1e3))
        })
        .collect()
}

/// Simulated force at time t (linear interpolation of the samples, t from first contact).
fn force_at(samples: &[ContactSample], start: Real, t: Real) -> Real {
    let k = samples.partition_point(|s| s.time - start < t);
    if k == 0 || k >= samples.len() {
        return 0.0;
    }
    let (a, b) = (samples[k - 1], samples[k]);
    let s = (t - (a.time - start)) / (b.time - a.time);
    a.normal_force + s * (b.normal_force - a.normal_force)
}

/// The digitized points lie within `tolerance` x peak force of the simulation
/// (the digitizer's own scatter is about 1-2 % of the peak).
fn assert_matches_digitized(
    label: &str,
    samples: &[ContactSample],
    dt: Real,
    points: &[(Real, Real)],
    tolerance: Real,
) {
    let start = samples[0].time - dt;
    let peak = samples.iter().map(|s| s.normal_force).fold(0.0, Real::max);
    let worst = points
        .iter()
        .filter(|(t, _)| *t > 0.0)
        .map(|&(t, f)| (force_at(samples, start, t) - f).abs() / peak)
        .fold(0.0, Real::max);
    println!("{label}: worst deviation from the digitized curve {:.2} % of peak", 100.0 * worst);
    assert!(worst < tolerance, "{label}: digitized curve off by {:.1} % of peak", 100.0 * worst);
}

#[test]
fn test1_elastic_normal_impact_of_two_identical_spheres() {
    for (name, e, nu, rho, curve) in
        [("glass", 4.8e10, 0.20, 2800.0, "glass"), ("limestone", 2.0e10, 0.25, 2500.0, "limestone")]
    {
        let r = 0.010;
        let v = 10.0;
        let mut spec = InteractionSpec::new(1.0, 0.35);
        spec.tensile = true;
        let dt = 2e-8;
        let mut w = world(vec![material(name, e, nu, rho)], &spec, Vec3::ZERO, dt);
        add_sphere(&mut w, r, 0, Vec3::new(-r - 0.5e-6, 0.0, 0.0), Vec3::new(v, 0.0, 0.0), Vec3::ZERO);
        add_sphere(&mut w, r, 0, Vec3::new(r + 0.5e-6, 0.0, 0.0), Vec3::new(-v, 0.0, 0.0), Vec3::ZERO);
        let samples = run_impact(&mut w, 100_000);
        let m = rho * 4.0 / 3.0 * PI * r.powi(3);
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let theory = hertz(m / 2.0, r / 2.0, e_star, 2.0 * v);
        assert_hertz(&format!("test 1 {name}"), &samples, dt, &theory);
        let points = digitized_force("chung_ooi_2011_test1_force_time_digitized.csv", curve);
        assert_matches_digitized(&format!("test 1 {name}"), &samples, dt, &points, 0.04);
        // Elastic: the spheres leave with their approach speed.
        let rebound = w.stones.velocity[1].x - w.stones.velocity[0].x;
        assert!(relative_error(rebound, 2.0 * v) < 1e-3, "test 1 {name}: restitution {}", rebound / (2.0 * v));
    }
}

#[test]
fn test2_elastic_normal_impact_of_a_sphere_with_a_rigid_wall() {
    for (name, e, nu, rho) in [("aluminium_alloy", 7.0e10, 0.30, 2699.0), ("magnesium_alloy", 4.0e10, 0.35, 1800.0)] {
        let r = 0.10;
        let v = 0.2;
        let mut spec = InteractionSpec::new(1.0, 0.0);
        spec.tensile = true;
        let dt = 2e-7;
        let mut w = world(vec![material(name, e, nu, rho), rigid()], &spec, Vec3::ZERO, dt);
        add_floor(&mut w, 1);
        add_sphere(&mut w, r, 0, Vec3::new(0.0, 0.0, r + 1e-7), Vec3::new(0.0, 0.0, -v), Vec3::ZERO);
        let samples = run_impact(&mut w, 100_000);
        let m = rho * 4.0 / 3.0 * PI * r.powi(3);
        let theory = hertz(m, r, e / (1.0 - nu * nu), v);
        assert_hertz(&format!("test 2 {name}"), &samples, dt, &theory);
        let points = digitized_force("chung_ooi_2011_test2_force_time_digitized.csv", name);
        assert_matches_digitized(&format!("test 2 {name}"), &samples, dt, &points, 0.04);
    }
}

#[test]
fn test3_damped_normal_impact_restitution_equals_input() {
    for (name, e, nu, rho) in [("aluminium_oxide", 3.8e11, 0.23, 4000.0), ("cast_iron", 1.0e11, 0.25, 7000.0)] {
        for k in 1..=9 {
            let restitution = k as Real / 10.0;
            let r = 0.0025;
            let v = 3.9;
            let spec = InteractionSpec::new(restitution, 0.0);
            let dt = 5e-9;
            let mut w = world(vec![material(name, e, nu, rho), rigid()], &spec, Vec3::ZERO, dt);
            add_floor(&mut w, 1);
            add_sphere(&mut w, r, 0, Vec3::new(0.0, 0.0, r + 1e-7), Vec3::new(0.0, 0.0, -v), Vec3::ZERO);
            run_impact(&mut w, 100_000);
            let out = w.stones.velocity[0].z / v;
            println!("test 3 {name}: input e {restitution:.1} -> output {out:.5}");
            assert!(relative_error(out, restitution) < 0.01, "test 3 {name}: e {restitution} gave {out}");
        }
    }
}

/// Points (x, value) of one quantity and material from a digitized CSV whose
/// columns are `quantity, [unit,] material, x, value`.
fn digitized_points(file: &str, quantity: &str, material: &str) -> Vec<(Real, Real)> {
    let path = format!("{}/tests/data/chung_ooi/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .filter_map(|line| {
            let cols: Vec<&str> = line.split(',').collect();
            let n = cols.len();
            (cols[0] == quantity && cols[n - 3] == material)
                .then(|| (cols[n - 2].parse().unwrap(), cols[n - 1].parse().unwrap()))
        })
        .collect()
}

/// Test 4 outcome at incidence `deg` from the normal: (tangential
/// restitution v_t'/v_t, spin omega_x' rad/s, rebound angle of the contact
/// point in degrees), as Kratos' Chung_Ooi_class defines them.
fn oblique_at_constant_speed(name: &str, e: Real, nu: Real, rho: Real, deg: Real) -> (Real, Real, Real) {
    let (r, v) = (0.0025, 3.9);
    let spec = InteractionSpec::new(0.98, 0.092);
    let th = deg.to_radians();
    let v0 = Vec3::new(0.0, v * th.sin(), -v * th.cos());
    let (vf, wf) = wall_rebound(material(name, e, nu, rho), r, &spec, v0, Vec3::ZERO, 2e-9);
    let contact_point = vf.y + wf.x * r;
    (vf.y / v0.y, wf.x, (contact_point / vf.z).atan().to_degrees())
}

/// Test 4: oblique impact at 3.9 m/s, 5-85 deg. Against the digitized curves
/// of the paper (Maw-type theory), tolerances are the digitizer's scatter plus
/// the spread the paper shows between codes near the stick-slip transition:
/// 0.03 on e_t, 25 rad/s (4 % of the peak 610 rad/s) on the spin, 2 deg on the
/// rebound angle. In gross sliding (theta >= 40 deg, past the rigid-body
/// transition tan theta = 3.5 mu (1 + e) = 0.64) the closed forms
/// e_t = 1 - mu (1 + e) cot theta and |omega'| = 5 mu (1 + e) v_n / (2 R) hold
/// to 1 % (the impact is not quite impulsive: lever r - d/2, finite t_c).
#[test]
fn test4_oblique_impact_at_constant_speed() {
    let oxide = ("aluminium_oxide", 3.8e11, 0.23, 4000.0);
    let alloy = ("aluminium_alloy", 7.0e10, 0.33, 2700.0);
    let file = "chung_ooi_2011_test4_oblique_impact_digitized.csv";
    for (name, e, nu, rho) in [oxide, alloy] {
        for (deg, reference) in digitized_points(file, "tangential_restitution", name) {
            let (et, _, _) = oblique_at_constant_speed(name, e, nu, rho, deg);
            println!("test 4 {name} {deg:.1} deg: e_t {et:.4} (digitized {reference:.4})");
            assert!((et - reference).abs() < 0.03, "test 4 {name} at {deg} deg: e_t {et} vs {reference}");
        }
    }
    let (name, e, nu, rho) = oxide;
    for (deg, reference) in digitized_points(file, "post_collision_angular_velocity", "not_specified") {
        let (_, w, _) = oblique_at_constant_speed(name, e, nu, rho, deg);
        println!("test 4 spin {deg:.1} deg: {w:.1} rad/s (digitized {reference:.1})");
        assert!((w - reference).abs() < 25.0, "test 4 spin at {deg} deg: {w} vs {reference}");
    }
    for (deg, reference) in digitized_points(file, "rebound_angle", "not_specified_both_materials_file") {
        let (_, _, angle) = oblique_at_constant_speed(name, e, nu, rho, deg);
        println!("test 4 rebound {deg:.1} deg: {angle:.2} deg (digitized {reference:.2})");
        assert!((angle - reference).abs() < 2.0, "test 4 rebound at {deg} deg: {angle} vs {reference}");
    }
    let (mu, restitution, r, v) = (0.092, 0.98, 0.0025, 3.9);
    for deg in [40.0, 50.0, 60.0, 70.0, 80.0, 85.0] {
        let th: Real = (deg as Real).to_radians();
        let (et, w, _) = oblique_at_constant_speed(name, e, nu, rho, deg);
        let et_theory = 1.0 - mu * (1.0 + restitution) / th.tan();
        let w_theory = -5.0 * mu * (1.0 + restitution) * v * th.cos() / (2.0 * r);
        assert!(relative_error(et, et_theory) < 0.01, "test 4 sliding e_t at {deg}: {et} vs {et_theory}");
        assert!(relative_error(w, w_theory) < 0.01, "test 4 sliding spin at {deg}: {w} vs {w_theory}");
    }
}

/// A one-dimensional re-implementation of a solid sphere (radius `r`,
/// contact radius `r_eff`) hitting a rigid wall with centre tangential speed
/// `initial_vt` and spin `initial_spin` (contact-point speed vt + spin r), with Hertz normal force,
/// Mindlin no-slip tangential spring with Coulomb cap on spring + damping
/// (the spring keeps what damping leaves of the capped force) and the damping of `spec`, integrated with 200,000 steps per
/// contact. As in the engine (and LIGGGHTS) the contact point sits at
/// r - d/2 from the centre. Returns (contact-point tangential velocity ratio
/// V'/V, normal restitution). It checks the engine's 3-D kinematics where no
/// closed form exists (the stick regime).
#[allow(clippy::too_many_arguments)]
fn reference_wall_impact(
    m: Real,
    r: Real,
    r_eff: Real,
    e_star: Real,
    g_star: Real,
    spec: &InteractionSpec,
    vn: Real,
    initial_vt: Real,
    initial_spin: Real,
) -> (Real, Real) {
    use ballast::contact::law::damping_for_restitution;
    use ballast::contact::law::normal::NormalKind;
    let gamma = damping_for_restitution(NormalKind::Hertz, spec.restitution, false);
    let inertia = 0.4 * m * r * r;
    let t_c = 2.87 * (m * m / (r_eff * e_star * e_star * vn)).powf(0.2);
    let h = t_c / 200_000.0;
    // Overlap, its rate, centre tangential velocity and spin (slip = vt + w (r - d/2)).
    let (mut d, mut vd, mut vt, mut w): (Real, Real, Real, Real) = (0.0, vn, initial_vt, initial_spin);
    let v_contact = initial_vt + initial_spin * r;
    let mut spring: Real = 0.0;
    loop {
        let lever = r - 0.5 * d.max(0.0);
        let slip = vt + w * lever;
        let root = (r_eff * d.max(0.0)).sqrt();
        let normal = (4.0 / 3.0 * e_star * root * d + gamma * (2.0 * e_star * root * m).sqrt() * vd).max(0.0);
        let kt = 8.0 * g_star * root;
        spring += slip * h;
        let limit = spec.friction * normal;
        let trial = -kt * spring - gamma * (kt * m).sqrt() * slip;
        let tangential = if trial.abs() > limit {
            let force = limit.copysign(trial);
            let elastic = force + gamma * (kt * m).sqrt() * slip;
            spring = if elastic * force > 0.0 { -elastic / kt } else { 0.0 };
            force
        } else {
            trial
        };
        vd -= normal / m * h;
        vt += tangential / m * h;
        w += tangential * lever / inertia * h;
        d += vd * h;
        if d < 0.0 {
            return ((vt + w * r) / v_contact, -vd / vn);
        }
    }
}

/// Rigid-body impulse theory of gross sliding (Walton): the contact point
/// loses 3.5 mu (1 + e) v_n of tangential speed; beta = -V'/V = psi - 1 with
/// psi = 3.5 mu (1 + e) v_n / V.
fn sliding_beta(mu: Real, e: Real, vn: Real, v_contact: Real) -> Real {
    3.5 * mu * (1.0 + e) * vn / v_contact - 1.0
}

/// Test 5: constant normal speed 5 m/s, tangential 0.1-70 m/s, e = 1, mu =
/// 0.3; normalized recoil Psi2 = V_cp' / (mu V_n') and spin R omega' / (mu V_n)
/// vs normalized incidence Psi1 = V_t / (mu V_n).
/// Gross sliding (Psi1 >= 9, clear of the transition 3.5 (1 + e) = 7): closed
/// forms Psi2 = Psi1 - 7 to 1 % of the change 7 the impulse makes (the
/// tangential spring needs a short stick phase to reach mu Fn), spin = -5 to
/// 1.5 % (the same stick phase, longest for the softer polyethylene), and the digitized curves to 0.15 (their scatter about
/// the closed form is 0.05-0.1). Below Psi1 = 7 the paper's curves follow Maw
/// et al.'s micro-slip theory, which a no-slip Mindlin spring does not claim
/// to reproduce (Kratos compares only the sliding points for the same
/// reason); there we check full stick (Psi1 = 0.05, 0.1) against the
/// continuous no-slip model to 1 %.
#[test]
fn test5_oblique_impact_at_constant_normal_speed() {
    let (r, vn, mu) = (1.0e-5, 5.0, 0.3);
    let spec = InteractionSpec::new(1.0, mu);
    let file = "chung_ooi_2011_test5_normalized_digitized.csv";
    let run = |mat: (&str, Real, Real, Real), psi1: Real| {
        let (name, e, nu, rho) = mat;
        let v0 = Vec3::new(0.0, psi1 * mu * vn, -vn);
        let (vf, wf) = wall_rebound(material(name, e, nu, rho), r, &spec, v0, Vec3::ZERO, 2e-11);
        ((vf.y + wf.x * r) / (mu * vf.z), wf.x * r / (mu * vn))
    };
    for mat in [("steel", 2.08e11, 0.30, 7850.0), ("polyethylene", 1.0e9, 0.40, 1400.0)] {
        for psi1 in [10.0, 14.0, 20.0] {
            let (psi2, spin) = run(mat, psi1);
            assert!((psi2 - (psi1 - 7.0)).abs() < 0.07, "test 5 {} sliding recoil at {psi1}: {psi2}", mat.0);
            assert!(relative_error(spin, -5.0) < 0.015, "test 5 {} sliding spin at {psi1}: {spin}", mat.0);
        }
        let sliding =
            |points: Vec<(Real, Real)>| points.into_iter().filter(|(psi1, _)| *psi1 >= 9.0).collect::<Vec<_>>();
        for (psi1, reference) in sliding(digitized_points(file, "normalized_recoil_angle", mat.0)) {
            let (psi2, _) = run(mat, psi1);
            println!("test 5 {} Psi1 {psi1:.3}: Psi2 {psi2:.3} (digitized {reference:.3})", mat.0);
            assert!((psi2 - reference).abs() < 0.15, "test 5 {} recoil at {psi1}: {psi2} vs {reference}", mat.0);
        }
        for (psi1, reference) in sliding(digitized_points(file, "normalized_post_collision_angular_velocity", mat.0)) {
            let (_, spin) = run(mat, psi1);
            println!("test 5 {} Psi1 {psi1:.3}: spin {spin:.3} (digitized {reference:.3})", mat.0);
            assert!((spin - reference).abs() < 0.15, "test 5 {} spin at {psi1}: {spin} vs {reference}", mat.0);
        }
        let (name, e, nu, rho) = mat;
        let m = rho * 4.0 / 3.0 * PI * r.powi(3);
        let sphere_material = material(name, e, nu, rho);
        let e_star = e / (1.0 - nu * nu);
        let g_star = sphere_material.shear_modulus() / (2.0 - nu);
        for psi1 in [0.05, 0.1] {
            let (psi2, _) = run(mat, psi1);
            let (ratio, _) = reference_wall_impact(m, r, r, e_star, g_star, &spec, vn, psi1 * mu * vn, 0.0);
            println!("test 5 {name} stick Psi1 {psi1}: Psi2/Psi1 {:.4} (no-slip reference {ratio:.4})", psi2 / psi1);
            assert!(relative_error(psi2 / psi1, ratio) < 0.01, "test 5 {name} stick at {psi1}");
        }
    }
}

/// Tests 6 and 8: a sphere spinning with contact-point speed V = v_n tan(theta)
/// hits a rigid wall (test 6) or a sphere 5x larger and 1000x denser (test 8),
/// v_n = 0.2 m/s, mu = 0.4, e = 0.5. Gross sliding (psi < 0.8, clear of the
/// rigid-body transition psi = 1): beta against Walton's closed form to 0.01
/// (absolute; beta in -1..0) and the recoil tangent V'/v_n' to 1 %. Stick
/// (psi > 1.25): beta against the 1-D reference model to 0.01. The stick-slip
/// tail (normal force clipped to zero while the spring unloads) converges
/// slowly in dt: t_c/3600 is needed here (t_c/360 gives beta 0.04 instead
/// of 0.26 at 30 deg).
fn spinning_impact(big_sphere: bool) {
    let (r, vn, mu, e): (Real, Real, Real, Real) = (0.10, 0.2, 0.4, 0.5);
    let spec = InteractionSpec::new(e, mu);
    for (name, youngs, nu, rho) in [("aluminium_alloy", 7.0e10, 0.33, 2700.0), ("nylon", 2.5e9, 0.40, 1000.0)] {
        let m = rho * 4.0 / 3.0 * PI * r.powi(3);
        let sphere_material = material(name, youngs, nu, rho);
        let big_material = material("big", youngs, nu, 1000.0 * rho);
        for deg in [10.0, 20.0, 30.0, 50.0, 65.0, 75.0, 85.0] {
            let v_contact = vn * (deg as Real).to_radians().tan();
            // omega_y = -V / R moves the lowest point at +x with speed V
            // (omega x (-R z) = -omega_y R x).
            let spin = Vec3::new(0.0, -v_contact / r, 0.0);
            let dt = 2e-7;
            let (velocity, omega) = if big_sphere {
                let big_r = 0.5;
                let mut w = world(vec![sphere_material.clone(), big_material.clone()], &spec, Vec3::ZERO, dt);
                add_sphere(&mut w, big_r, 1, Vec3::new(0.0, 0.0, -big_r), Vec3::ZERO, Vec3::ZERO);
                add_sphere(&mut w, r, 0, Vec3::new(0.0, 0.0, r + 1e-6), Vec3::new(0.0, 0.0, -vn), spin);
                run_impact(&mut w, 1_000_000);
                (w.stones.velocity[1] - w.stones.velocity[0], w.stones.angular_velocity[1])
            } else {
                wall_rebound(sphere_material.clone(), r, &spec, Vec3::new(0.0, 0.0, -vn), spin, dt)
            };
            let v_after = velocity.x - omega.y * r;
            let beta = -v_after / v_contact;
            let psi = 3.5 * mu * (1.0 + e) * vn / v_contact;
            let label = format!("test {} {name} {deg} deg (psi {psi:.3})", if big_sphere { 8 } else { 6 });
            if psi < 0.8 {
                let theory = sliding_beta(mu, e, vn, v_contact);
                let recoil = v_after / velocity.z;
                let recoil_theory = (v_contact - 3.5 * mu * (1.0 + e) * vn) / (e * vn);
                println!("{label}: beta {beta:.4} (Walton {theory:.4}), recoil {recoil:.4} ({recoil_theory:.4})");
                assert!((beta - theory).abs() < 0.01, "{label}: beta");
                assert!(relative_error(recoil, recoil_theory) < 0.01, "{label}: recoil tangent");
            } else if psi > 1.25 {
                let (e_star, g_star, r_eff) = if big_sphere {
                    let pair = |a: &ballast::material::Material| {
                        (
                            a.youngs_modulus / (1.0 - a.poisson_ratio.powi(2)),
                            a.shear_modulus() / (2.0 - a.poisson_ratio),
                        )
                    };
                    let (es, gs) = pair(&sphere_material);
                    (es / 2.0, gs / 2.0, r * 0.5 / (r + 0.5))
                } else {
                    (youngs / (1.0 - nu * nu), sphere_material.shear_modulus() / (2.0 - nu), r)
                };
                let (ratio, _) = reference_wall_impact(m, r, r_eff, e_star, g_star, &spec, vn, 0.0, v_contact / r);
                println!("{label}: beta {beta:.4} (reference {:.4})", -ratio);
                assert!((beta + ratio).abs() < 0.01, "{label}: stick beta");
            }
        }
    }
}

#[test]
fn test6_sphere_with_spin_on_a_rigid_wall() {
    spinning_impact(false);
}

#[test]
fn test8_sphere_with_spin_on_a_much_larger_sphere() {
    spinning_impact(true);
}

/// Test 7: two identical spheres meet head-on at 0.2 m/s each, spinning
/// about y with 0.175-22 rad/s; mu = 0.4, e = 0.5 (Al alloy E = 70 GPa, not
/// PySPH's 700 GPa typo; copper). With opposite spin vectors, as the public
/// re-implementations set it up, the surfaces move together at the contact
/// (like meshing gears), so the spins and tangential velocities must come
/// out unchanged. With equal spin vectors the surfaces slide at 2 omega R:
/// for omega > 3.5 mu (1 + e) v / R = 4.2 rad/s gross sliding gives
/// omega' = omega - 2.5 mu (1 + e) v / R and v_t' = mu (1 + e) v (to 1 %);
/// below, the pair is the 1-D reference with m* = m/2 (to 0.01 in V'/V).
#[test]
fn test7_two_spheres_with_spin() {
    let (r, v, mu, e): (Real, Real, Real, Real) = (0.10, 0.2, 0.4, 0.5);
    let spec = InteractionSpec::new(e, mu);
    for (name, youngs, nu, rho) in [("aluminium_alloy", 7.0e10, 0.33, 2700.0), ("copper", 1.2e11, 0.35, 8900.0)] {
        let mat = material(name, youngs, nu, rho);
        for omega in [0.175, 1.0, 2.5, 6.0, 10.0, 16.0, 22.0] {
            for same_direction in [false, true] {
                let mut w = world(vec![mat.clone()], &spec, Vec3::ZERO, 2e-7);
                let spin = Vec3::new(0.0, omega, 0.0);
                let other_spin = if same_direction { spin } else { -spin };
                add_sphere(&mut w, r, 0, Vec3::new(-r - 1e-6, 0.0, 0.0), Vec3::new(v, 0.0, 0.0), spin);
                add_sphere(&mut w, r, 0, Vec3::new(r + 1e-6, 0.0, 0.0), Vec3::new(-v, 0.0, 0.0), other_spin);
                run_impact(&mut w, 1_000_000);
                let (v1, w1) = (w.stones.velocity[0], w.stones.angular_velocity[0]);
                let label = format!("test 7 {name} omega {omega} same {same_direction}");
                if !same_direction {
                    println!("{label}: omega' {:.6}, v_t' {:.2e}", w1.y, v1.z);
                    assert!(relative_error(w1.y, omega) < 1e-9 && v1.z.abs() < 1e-9 * v, "{label}");
                    continue;
                }
                let sliding_limit = 3.5 * mu * (1.0 + e) * v / r;
                if omega > 1.2 * sliding_limit {
                    let omega_theory = omega - 2.5 * mu * (1.0 + e) * v / r;
                    let vt_theory = mu * (1.0 + e) * v;
                    println!("{label}: omega' {:.4} ({omega_theory:.4}), v_t' {:.5} ({vt_theory:.5})", w1.y, v1.z);
                    assert!(relative_error(w1.y, omega_theory) < 0.01, "{label}: spin");
                    assert!(relative_error(v1.z, vt_theory) < 0.01, "{label}: tangential velocity");
                } else if omega < 0.8 * sliding_limit {
                    let m = rho * 4.0 / 3.0 * PI * r.powi(3);
                    let e_star = youngs / (2.0 * (1.0 - nu * nu));
                    let g_star = mat.shear_modulus() / (2.0 * (2.0 - nu));
                    let (ratio, _) =
                        reference_wall_impact(m / 2.0, r, r / 2.0, e_star, g_star, &spec, 2.0 * v, 0.0, 2.0 * omega);
                    // Sphere 1's contact point moves at v_z - omega_y r (x-side contact), sphere 2's the opposite.
                    let slip_ratio = (v1.z - w1.y * r) / (-omega * r);
                    println!("{label}: V'/V {slip_ratio:.4} (reference {ratio:.4})");
                    assert!((slip_ratio - ratio).abs() < 0.01, "{label}: stick");
                }
            }
        }
    }
}
