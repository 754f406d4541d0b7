//! Rolling resistance: a moment opposing the relative rolling of two grains,
//! the cheap stand-in for the angularity that spheres lack.

use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// The rolling-resistance law of a material pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum RollingModel {
    None,
    /// Type A, seed 004 eq 4 as printed (and STAR-CCM+'s constant torque):
    /// a moment mu_r R* Fn against the whole relative angular velocity
    /// omega_i - omega_j, so it resists twisting about the normal as well as
    /// rolling. Its direction flips with the sign of omega, so it chatters
    /// in static packs.
    ConstantTorque {
        coefficient: Real,
    },
    /// Type C, elastic-plastic spring-dashpot (Ai et al. 2011): spring
    /// kr = 2.25 kn mu_r^2 R*^2 capped at mu_r R* Fn, plus a viscous part
    /// 2 eta_r sqrt(I_r kr) active while the spring is below the cap.
    Epsd {
        coefficient: Real,
        viscous_ratio: Real,
    },
}

/// What a rolling law needs about one contact.
#[derive(Debug, Clone, Copy)]
pub struct RollingInput {
    /// Relative angular velocity omega_i - omega_j.
    pub relative_angular_velocity: Vec3,
    pub normal: Vec3,
    pub normal_force: Real,
    pub effective_radius: Real,
    pub normal_secant_stiffness: Real,
    /// Effective rolling inertia of the pair, kg m^2.
    pub rolling_inertia: Real,
    pub dt: Real,
}

impl RollingModel {
    /// Rolling moment on grain i (grain j receives the opposite); `spring` is the
    /// EPSD history moment, unused by the other laws.
    #[inline]
    pub fn moment(&self, spring: &mut Vec3, input: &RollingInput) -> Vec3 {
        match *self {
            RollingModel::None => Vec3::ZERO,
            RollingModel::ConstantTorque { coefficient } => {
                let w = input.relative_angular_velocity;
                let speed = w.length();
                if speed > 0.0 {
                    -(coefficient * input.effective_radius * input.normal_force / speed) * w
                } else {
                    Vec3::ZERO
                }
            }
            RollingModel::Epsd { coefficient, viscous_ratio } => epsd_moment(spring, input, coefficient, viscous_ratio),
        }
    }
}

fn epsd_moment(spring: &mut Vec3, input: &RollingInput, coefficient: Real, viscous_ratio: Real) -> Vec3 {
    let n = input.normal;
    let w = input.relative_angular_velocity;
    // Ai et al.'s spring resists rolling only: the twisting part is removed.
    let rolling_velocity = w - n * n.dot(w);
    let r = input.effective_radius;
    let kr = 2.25 * input.normal_secant_stiffness * coefficient * coefficient * r * r;
    // Keep the stored moment in the current tangent plane, with its length.
    let old_len2 = spring.length_squared();
    if old_len2 > 0.0 {
        let projected = *spring - n * n.dot(*spring);
        let new_len2 = projected.length_squared();
        *spring = if new_len2 > 0.0 { projected * (old_len2 / new_len2).sqrt() } else { Vec3::ZERO };
    }
    *spring -= kr * input.dt * rolling_velocity;
    let limit = coefficient * r * input.normal_force;
    let len2 = spring.length_squared();
    if len2 > limit * limit {
        // Fully mobilised: plastic rolling, no viscous part (Ai et al. model C, f = 0).
        *spring *= if len2 > 0.0 { limit / len2.sqrt() } else { 0.0 };
        *spring
    } else {
        let damping = viscous_ratio * 2.0 * (input.rolling_inertia * kr).sqrt();
        *spring - damping * rolling_velocity
    }
}
