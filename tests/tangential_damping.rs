//! The tangential dashpot (`tangential_damping`, on by default): a contact
//! held at a fixed overlap and sheared back and forth below its Coulomb
//! limit dissipates, per cycle, what a Kelvin–Voigt element does, π c_t ω A²
//! with c_t = γ sqrt(k_t m*) (γ from the restitution, k_t = 8 G* sqrt(R* d)),
//! and with the dashpot off only the explicit spring update's own loss,
//! k_t dt π ω A² / 2 (its spring lags a step behind the motion). The normal
//! force, its dashpot included, is the same either way.
//!
//! Why it matters: in the cyclic triaxial cells the near-critical tangential
//! dashpot (restitution 0.005) drives most of the permanent strain
//! (docs/triaxial_calibration.md, stop 31).

use crate::util::*;
use ballast::contact::law::normal::NormalKind;
use ballast::contact::law::{ContactFrame, ContactHistory, InteractionSpec, damping_for_restitution};
use ballast::material::{effective_shear_modulus, effective_youngs_modulus};
use ballast::math::{Real, Vec3};
use std::f64::consts::PI;

/// Two equal spheres of this radius, m, and density, kg/m^3.
const RADIUS: Real = 0.01;
const DENSITY: Real = 2600.0;

fn stone() -> ballast::material::Material {
    material("rock", 1e8, 0.25, DENSITY)
}

/// The pair's effective radius and mass (half a sphere's).
fn effective_radius_and_mass() -> (Real, Real) {
    (RADIUS / 2.0, DENSITY * 4.0 / 3.0 * PI * RADIUS.powi(3) / 2.0)
}

/// Energy the contact takes out of one cycle of tangential motion A sin(ωt)
/// at overlap `overlap`, approaching at 1 mm/s, J; and the normal force at
/// the first step.
fn dissipated_per_cycle(
    spec: &InteractionSpec,
    overlap: Real,
    amplitude: Real,
    omega: Real,
    steps: usize,
) -> (Real, Real) {
    let law = spec.law(&stone(), &stone());
    let (radius, mass) = effective_radius_and_mass();
    let dt = 2.0 * PI / omega / steps as Real;
    let mut history = ContactHistory::default();
    let mut dissipated = 0.0;
    let mut first_normal_force = Real::NAN;
    for n in 0..steps {
        // The velocity at the step's middle, so the spring's path closes.
        let t = (n as Real + 0.5) * dt;
        let velocity = Vec3::new(amplitude * omega * (omega * t).cos(), 0.0, -1e-3);
        let frame = ContactFrame {
            normal: Vec3::Z,
            overlap,
            velocity,
            angular_velocity: Vec3::ZERO,
            effective_radius: radius,
            effective_mass: mass,
            rolling_inertia: 0.0,
            dt,
        };
        let force = law.evaluate(&frame, &mut history);
        if n == 0 {
            first_normal_force = force.normal_force;
        }
        let tangential = force.force - force.normal_force * Vec3::Z;
        dissipated -= tangential.dot(Vec3::new(velocity.x, 0.0, 0.0)) * dt;
    }
    (dissipated, first_normal_force)
}

/// The dashpot on: π c_t ω A² to 1 % (the step is a 20,000th of the
/// period); off: the explicit spring's k_t dt π ω A² / 2 to 1 %, which
/// is under 0.5 % of the dashpot's here. The normal force agrees to 1e-12.
#[test]
fn a_sticking_contact_dissipates_the_kelvin_voigt_energy_only_with_its_tangential_dashpot() {
    let (overlap, restitution, steps): (Real, Real, usize) = (1e-5, 0.005, 20_000);
    let stone = stone();
    let (radius, mass) = effective_radius_and_mass();
    let kt = 8.0 * effective_shear_modulus(&stone, &stone) * (radius * overlap).sqrt();
    let gamma = damping_for_restitution(NormalKind::Hertz, restitution, false);
    let ct = gamma * (kt * mass).sqrt();
    let normal_force = 4.0 / 3.0 * effective_youngs_modulus(&stone, &stone) * (radius * overlap).sqrt() * overlap;
    // A tenth of the spring's force in the dashpot; the peak force half the
    // Coulomb limit, so the contact sticks throughout.
    let omega = 0.1 * kt / ct;
    let amplitude = 0.5 * 0.8 * normal_force / (kt * (1.0 + 0.01_f64).sqrt());
    let mut spec = InteractionSpec::new(restitution, 0.8);
    let (on, normal_on) = dissipated_per_cycle(&spec, overlap, amplitude, omega, steps);
    spec.tangential_damping = false;
    let (off, normal_off) = dissipated_per_cycle(&spec, overlap, amplitude, omega, steps);
    let kelvin_voigt = PI * ct * omega * amplitude * amplitude;
    let spring_lag = kt * (2.0 * PI / omega / steps as Real) * PI * omega * amplitude * amplitude / 2.0;
    println!(
        "dissipated per cycle: on {on:.6e} J (pi c w A^2 {kelvin_voigt:.6e}), off {off:.6e} J (spring lag {spring_lag:.6e})"
    );
    assert!((on - kelvin_voigt).abs() < 0.01 * kelvin_voigt, "on: {on} against {kelvin_voigt}");
    assert!((off - spring_lag).abs() < 0.01 * spring_lag, "off: {off} against {spring_lag}");
    assert!(off < 0.005 * on);
    assert!((normal_on - normal_off).abs() < 1e-12 * normal_on.abs() && normal_on > normal_force);
}
