//! Tangential laws: an elastic spring with history, capped by Coulomb friction.

use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// The tangential law of a material pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum TangentialModel {
    /// No tangential force (frictionless contact).
    None,
    /// Mindlin no-slip: kt = 8 G* sqrt(R* d).
    Mindlin { effective_shear_modulus: Real },
    /// Linear spring kt.
    Linear { stiffness: Real },
}

impl TangentialModel {
    /// Tangential stiffness at the current overlap, N/m.
    #[inline]
    pub fn stiffness(&self, overlap: Real, effective_radius: Real) -> Real {
        match *self {
            TangentialModel::None => 0.0,
            TangentialModel::Mindlin { effective_shear_modulus } => {
                8.0 * effective_shear_modulus * (effective_radius * overlap).sqrt()
            }
            TangentialModel::Linear { stiffness } => stiffness,
        }
    }
}

/// Tangential force from the spring displacement `spring` (history, m), the
/// tangential relative velocity `vt`, stiffness `kt`, damping coefficient `ct`
/// and Coulomb limit `limit` = mu Fn. The spring is first rotated into the
/// current tangent plane (keeping its length), then advanced by vt dt. The
/// trial force (spring + damping) is capped at the limit; when it slides the
/// damping keeps its share and the spring holds the rest of the capped force,
/// but never points against it. So Coulomb's law holds exactly while sliding
/// (Chung-Ooi test 6 gives Walton's impulse), where LAMMPS' rescaling
/// (spring = -(F + damping) / kt) lets a large damping term turn the spring
/// backwards (20 % less friction impulse at e = 0.5), and LIGGGHTS' (cap the
/// spring alone, damp only while sticking) exceeds the limit while the spring
/// builds up (13 % more).
#[inline(always)]
pub fn spring_force(spring: &mut Vec3, normal: Vec3, vt: Vec3, kt: Real, ct: Real, limit: Real, dt: Real) -> Vec3 {
    let old_len2 = spring.length_squared();
    if old_len2 > 0.0 {
        let projected = *spring - normal * normal.dot(*spring);
        let new_len2 = projected.length_squared();
        *spring = if new_len2 > 0.0 { projected * (old_len2 / new_len2).sqrt() } else { Vec3::ZERO };
    }
    *spring += vt * dt;
    let trial = -kt * *spring - ct * vt;
    let magnitude2 = trial.length_squared();
    if magnitude2 > limit * limit {
        let force = trial * (limit / magnitude2.sqrt());
        let elastic = force + ct * vt;
        *spring = if elastic.dot(force) > 0.0 { -elastic / kt } else { Vec3::ZERO };
        force
    } else {
        trial
    }
}
