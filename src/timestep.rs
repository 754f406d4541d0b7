//! The time step: Rayleigh criterion for the smallest ball, checked against
//! the Hertz contact time at the expected impact speed, the period of any
//! linear spring (stone–stone and stone–structure), the stability limit of
//! heavily damped contacts and of bonds.

use crate::contact::law::{NormalModel, PairTable};
use crate::material::Material;
use crate::math::Real;
use crate::world::World;
use std::f64::consts::PI;

/// Fraction of the Rayleigh time used by default (docs/design.md §4).
pub const DEFAULT_RAYLEIGH_FRACTION: Real = 0.2;
/// Above this fraction of the Rayleigh time a user step is reported unsafe.
pub const UNSAFE_RAYLEIGH_FRACTION: Real = 0.4;
/// A contact must be resolved by at least this many steps.
pub const MIN_STEPS_PER_CONTACT: Real = 15.0;

/// The limits that bound a stable step, s.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TimeStepReport {
    /// Rayleigh time of the smallest ball, s.
    pub rayleigh: Real,
    /// Shortest contact duration among the pair laws (Hertz at the impact
    /// speed, or the half period of a linear spring), s.
    pub contact_time: Real,
    /// Half the critical step of the most heavily damped contact, s.
    pub damping_limit: Real,
    /// A fifth of the critical step of the stiffest bond (infinite without bonds), s.
    pub bond_limit: Real,
    /// Default step: min(0.2 Rayleigh, contact time / 30, damping limit, bond limit), s.
    pub recommended: Real,
}

/// Rayleigh time pi r sqrt(rho / G) / (0.1631 nu + 0.8766).
pub fn rayleigh_time(radius: Real, material: &Material) -> Real {
    PI * radius * (material.density / material.shear_modulus()).sqrt() / (0.1631 * material.poisson_ratio + 0.8766)
}

/// Hertz contact time 2.87 (m*^2 / (R* E*^2 v))^(1/5).
pub fn hertz_contact_time(effective_mass: Real, effective_radius: Real, effective_modulus: Real, speed: Real) -> Real {
    2.87 * (effective_mass * effective_mass / (effective_radius * effective_modulus * effective_modulus * speed))
        .powf(0.2)
}

/// Limits for balls of the given (material index, smallest radius) kinds
/// meeting each other and structures of materials `walls` (R* = r, m* = m)
/// at `impact_speed`.
pub fn analyse(
    balls: &[(u16, Real)],
    walls: &[u16],
    materials: &[Material],
    laws: &PairTable,
    impact_speed: Real,
) -> TimeStepReport {
    let mass = |r: Real, m: &Material| 4.0 / 3.0 * PI * r.powi(3) * m.density;
    let mut rayleigh = Real::INFINITY;
    let mut contact_time = Real::INFINITY;
    let mut damping_limit = Real::INFINITY;
    let mut consider = |law: &crate::contact::law::PairLaw, m_eff: Real, r_eff: Real| {
        let speed = impact_speed.max(1e-3);
        let (time, stiffness) = match law.normal {
            NormalModel::Hertz { effective_youngs_modulus: e } => {
                let overlap = (15.0 * m_eff * speed * speed / (16.0 * r_eff.sqrt() * e)).powf(0.4);
                (hertz_contact_time(m_eff, r_eff, e, speed), 2.0 * e * (r_eff * overlap).sqrt())
            }
            NormalModel::Linear { stiffness } => (PI * (m_eff / stiffness).sqrt(), stiffness),
        };
        contact_time = contact_time.min(time);
        // Explicit integration of a damped spring is stable below
        // (2 / w)(sqrt(1 + z^2) - z), w = sqrt(S / m*), z = gamma / 2: heavy
        // damping (very low restitution) shortens it far below the period.
        let zeta = 0.5 * law.normal_damping;
        let critical = 2.0 * (m_eff / stiffness).sqrt() * ((1.0 + zeta * zeta).sqrt() - zeta);
        damping_limit = damping_limit.min(0.5 * critical);
    };
    for &(a, ra) in balls {
        let ma = &materials[a as usize];
        rayleigh = rayleigh.min(rayleigh_time(ra, ma));
        for &(b, rb) in balls {
            let Some(law) = laws.get(a, b) else { continue };
            let (m1, m2) = (mass(ra, ma), mass(rb, &materials[b as usize]));
            consider(law, m1 * m2 / (m1 + m2), ra * rb / (ra + rb));
        }
        for &w in walls {
            if let Some(law) = laws.get(a, w) {
                consider(law, mass(ra, ma), ra);
            }
        }
    }
    let recommended = (DEFAULT_RAYLEIGH_FRACTION * rayleigh).min(contact_time / 30.0).min(damping_limit);
    TimeStepReport { rayleigh, contact_time, damping_limit, bond_limit: Real::INFINITY, recommended }
}

impl TimeStepReport {
    /// Tightens the report for the world's bonds.
    pub fn include_bonds(&mut self, world: &World) {
        self.bond_limit = self.bond_limit.min(bond_limit(world));
        self.recommended = self.recommended.min(self.bond_limit);
    }

    /// Why a user-chosen step is unsafe, if it is.
    pub fn warning(&self, dt: Real) -> Option<String> {
        if dt > UNSAFE_RAYLEIGH_FRACTION * self.rayleigh {
            Some(format!(
                "time step {dt:.3e} s is {:.2} of the Rayleigh time {:.3e} s of the smallest ball (safe: <= {UNSAFE_RAYLEIGH_FRACTION}); recommended {:.3e} s",
                dt / self.rayleigh,
                self.rayleigh,
                self.recommended
            ))
        } else if dt > self.contact_time / MIN_STEPS_PER_CONTACT {
            Some(format!(
                "time step {dt:.3e} s resolves the shortest contact ({:.3e} s) with only {:.1} steps (safe: >= {MIN_STEPS_PER_CONTACT}); recommended {:.3e} s",
                self.contact_time,
                self.contact_time / dt,
                self.recommended
            ))
        } else if dt > 2.0 * self.damping_limit {
            Some(format!(
                "time step {dt:.3e} s is above the stability limit {:.3e} s of the most heavily damped contact (a very low restitution); recommended {:.3e} s",
                2.0 * self.damping_limit,
                self.recommended
            ))
        } else if exceeds_bond_step(dt, self.bond_limit) {
            Some(format!(
                "time step {dt:.3e} s is above half the critical step of the stiffest bond ({:.3e} s); recommended {:.3e} s",
                bond_critical_step(self.bond_limit),
                self.recommended
            ))
        } else {
            None
        }
    }
}

/// The default step's share of the bonds' critical step.
const BOND_LIMIT_SHARE: Real = 0.2;

/// The bonds' critical step, from their limit (`bond_limit`).
pub fn bond_critical_step(limit: Real) -> Real {
    limit / BOND_LIMIT_SHARE
}

/// Whether `dt` exceeds half the bonds' critical step, where the warnings
/// start (`limit` from `bond_limit`).
pub fn exceeds_bond_step(dt: Real, limit: Real) -> bool {
    dt > 0.5 * bond_critical_step(limit)
}

/// A fifth of the critical step of the world's bonds (infinite without
/// bonds), s. The critical step is 2 / omega_max, omega_max^2 bounded per
/// ball by Gershgorin's theorem over the mass-scaled stiffness of all its
/// bonds: translation sum_j K_ij (1/m_i + 1/sqrt(m_i m_j)), K = max(k_n,
/// k_s) A; rotation likewise with the bending and twisting stiffnesses and
/// the shear spring's lever, over the ball's inertia. A single bond's
/// 2 sqrt(m*/K), the bound this replaced, let the ten overlapping spheres
/// of a bonded scanned stone (up to nine bonds a ball) blow up at 0.5 of it
/// (stop 27, rapid at 3e-6 s where it advised 7.5e-6 s).
pub fn bond_limit(world: &World) -> Real {
    let s = &world.stones;
    let balls = s.ball_radius.len();
    let (mut translation, mut rotation) = (vec![0.0; balls], vec![0.0; balls]);
    for bond in &world.bonds {
        let p = &world.bond_families[bond.params as usize].params;
        let [i, j] = bond.balls.map(|b| b as usize);
        let (ri, rj) = (s.ball_radius[i], s.ball_radius[j]);
        let (mi, mj) = (s.ball_body_mass[i], s.ball_body_mass[j]);
        let (ji, jj) = (0.4 * mi * ri * ri, 0.4 * mj * rj * rj);
        let radius = p.radius_ratio * ri.min(rj);
        let area = PI * radius * radius;
        let inertia = 0.25 * PI * radius.powi(4);
        let kn = p.modulus / (ri + rj);
        let ks = kn / p.stiffness_ratio;
        let k = kn.max(ks) * area;
        translation[i] += k * (1.0 / mi + 1.0 / (mi * mj).sqrt());
        translation[j] += k * (1.0 / mj + 1.0 / (mi * mj).sqrt());
        // Bending (k_n I) and twisting (k_s 2I) couple the two rotations;
        // the shear spring at the bond's point turns each ball about its
        // centre with lever l and couples it to both translations.
        let turning = (kn * inertia).max(2.0 * ks * inertia);
        let (li, lj) = (bond.rest_length * ri / (ri + rj), bond.rest_length * rj / (ri + rj));
        let shear = ks * area;
        rotation[i] += (turning + shear * li * li) / ji
            + turning / (ji * jj).sqrt()
            + shear * li * (1.0 / (ji * mi).sqrt() + 1.0 / (ji * mj).sqrt());
        rotation[j] += (turning + shear * lj * lj) / jj
            + turning / (ji * jj).sqrt()
            + shear * lj * (1.0 / (jj * mj).sqrt() + 1.0 / (jj * mi).sqrt());
    }
    let omega2 = translation.iter().chain(&rotation).copied().fold(0.0, Real::max);
    if omega2 > 0.0 { BOND_LIMIT_SHARE * 2.0 / omega2.sqrt() } else { Real::INFINITY }
}
