//! A material pair's composed contact law and its evaluation on one contact.

use super::cohesion::CohesionModel;
use super::normal::{NormalModel, NormalResponse};
use super::rolling::{RollingInput, RollingModel};
use super::tangential::{TangentialModel, spring_force};
use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// Everything the contact between two materials needs, precomputed once.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairLaw {
    pub normal: NormalModel,
    pub tangential: TangentialModel,
    pub rolling: RollingModel,
    pub cohesion: CohesionModel,
    /// gamma_n: normal damping force = -gamma_n sqrt(S_n m*) v_n.
    pub normal_damping: Real,
    /// gamma_t: tangential damping force = -gamma_t sqrt(k_t m*) v_t.
    pub tangential_damping: Real,
    /// Coulomb sliding friction coefficient mu_s.
    pub friction: Real,
    /// Whether the normal force may pull (false: clipped at zero, as LIGGGHTS
    /// `limitForce on` and YADE).
    pub tensile: bool,
    /// For Hertz with Mindlin: [gamma_n sqrt(2 E*), gamma_t sqrt(8 G*)], so the
    /// damping coefficients are these times sqrt(sqrt(R* d) m*) (one square
    /// root for both instead of two). None for other combinations.
    pub hertz_mindlin_damping: Option<[Real; 2]>,
}

/// Geometry and kinematics of one contact, from grain i's side.
#[derive(Debug, Clone, Copy)]
pub struct ContactFrame {
    /// Unit normal pointing from j (or the structure) to i.
    pub normal: Vec3,
    /// Overlap d > 0, m.
    pub overlap: Real,
    /// Velocity of i relative to j at the contact point, m/s.
    pub velocity: Vec3,
    /// omega_i - omega_j, rad/s.
    pub angular_velocity: Vec3,
    /// R* = r_i r_j / (r_i + r_j) (r_i against a structure).
    pub effective_radius: Real,
    /// m* = m_i m_j / (m_i + m_j) (m_i against a fixed structure).
    pub effective_mass: Real,
    /// Effective rolling inertia of the pair (EPSD viscous part), kg m^2.
    pub rolling_inertia: Real,
    pub dt: Real,
}

/// What a contact remembers between steps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactHistory {
    /// Tangential spring displacement, m.
    pub spring: Vec3,
    /// EPSD rolling spring moment, N m.
    pub rolling: Vec3,
}

/// Force and moment on grain i; j receives the opposite force and moment.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForce {
    /// Force on i, applied at the contact point, N.
    pub force: Vec3,
    /// Pure moment on i (rolling resistance), N m.
    pub moment: Vec3,
    /// Normal force magnitude (signed: negative = net attraction), N.
    pub normal_force: Real,
    /// Normal damping coefficient, N s/m (0 while the force is clipped at
    /// zero): how much the force jumps when the normal velocity does.
    pub normal_damping: Real,
}

impl PairLaw {
    // Inlined into the pair loops: the frame then stays in registers.
    #[inline(always)]
    pub fn evaluate(&self, frame: &ContactFrame, history: &mut ContactHistory) -> ContactForce {
        let n = frame.normal;
        let (elastic, cn, kt, ct) = self.stiffness_and_damping(frame);
        let vn = n.dot(frame.velocity);
        let mut repulsion = elastic.force - cn * vn;
        let mut normal_damping = cn;
        if !self.tensile && repulsion < 0.0 {
            repulsion = 0.0;
            normal_damping = 0.0;
        }
        let normal_force = repulsion - self.cohesion.attraction(frame.overlap, frame.effective_radius);

        let vt = frame.velocity - vn * n;
        let tangential = if kt > 0.0 {
            let limit = self.friction * repulsion.max(0.0);
            spring_force(&mut history.spring, n, vt, kt, ct, limit, frame.dt)
        } else {
            Vec3::ZERO
        };

        let moment = match self.rolling {
            RollingModel::None => Vec3::ZERO,
            rolling => {
                let input = RollingInput {
                    relative_angular_velocity: frame.angular_velocity,
                    normal: n,
                    normal_force: repulsion.max(0.0),
                    effective_radius: frame.effective_radius,
                    normal_secant_stiffness: elastic.secant_stiffness,
                    rolling_inertia: frame.rolling_inertia,
                    dt: frame.dt,
                };
                rolling.moment(&mut history.rolling, &input)
            }
        };

        ContactForce { force: normal_force * n + tangential, moment, normal_force, normal_damping }
    }

    /// Elastic normal response, normal damping coefficient, tangential
    /// stiffness and tangential damping coefficient at this contact.
    #[inline(always)]
    fn stiffness_and_damping(&self, frame: &ContactFrame) -> (NormalResponse, Real, Real, Real) {
        if let (
            NormalModel::Hertz { effective_youngs_modulus: e_star },
            TangentialModel::Mindlin { effective_shear_modulus: g_star },
            Some([normal_scale, tangential_scale]),
        ) = (self.normal, self.tangential, self.hertz_mindlin_damping)
        {
            let root = (frame.effective_radius * frame.overlap).sqrt();
            let q = (root * frame.effective_mass).sqrt();
            let secant = 4.0 / 3.0 * e_star * root;
            let elastic = NormalResponse {
                force: secant * frame.overlap,
                secant_stiffness: secant,
                tangent_stiffness: 2.0 * e_star * root,
            };
            return (elastic, normal_scale * q, 8.0 * g_star * root, tangential_scale * q);
        }
        let elastic = self.normal.response(frame.overlap, frame.effective_radius);
        let cn = self.normal_damping * (elastic.tangent_stiffness * frame.effective_mass).sqrt();
        let kt = self.tangential.stiffness(frame.overlap, frame.effective_radius);
        let ct = self.tangential_damping * (kt * frame.effective_mass).sqrt();
        (elastic, cn, kt, ct)
    }
}
