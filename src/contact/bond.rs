//! Parallel bonds between the spheres of a breakable clump (Potyondy &
//! Cundall 2004; seed 004 eqs 23-34): a bond carries normal and shear force
//! and twisting and bending moments, incrementally, and breaks for good when
//! its peak tensile or shear stress exceeds its strength. A broken clump's
//! fragments then move as separate rigid bodies and touch through the usual
//! contact law.

use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Material of a family of bonds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondParams {
    /// Bond modulus E_b, Pa: normal stiffness per area k_n = E_b / (r_i + r_j).
    pub modulus: Real,
    /// k_n / k_s.
    pub stiffness_ratio: Real,
    /// Bond radius / smaller sphere radius (lambda).
    pub radius_ratio: Real,
    /// Tensile strength, Pa: breaks when -F_n/A + |M_s| R/I exceeds it.
    pub tensile_strength: Real,
    /// Shear strength, Pa: breaks when |F_s|/A + |M_n| R/J exceeds it.
    pub shear_strength: Real,
    /// Viscous damping ratio of the bond springs (the bond would otherwise
    /// ring undamped at its own, high frequency).
    pub damping_ratio: Real,
}

/// The parameters shared by the bonds of one clump template and stone
/// material, with where they came from, so a resumed run can give the bonds
/// of that shape the parameters its scenario now defines.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondFamily {
    /// The clump template the bonded spheres were made from.
    pub template: u32,
    pub material: u16,
    pub params: BondParams,
}

/// One bond and what it carries.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bond {
    pub balls: [u32; 2],
    pub params: u32,
    /// Centre distance when the bond formed, m.
    pub rest_length: Real,
    pub shear_force: Vec3,
    pub twist_moment: Real,
    pub bend_moment: Vec3,
    pub intact: bool,
}

/// Force on ball i at `point` (j receives the opposite), moment on i.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BondForce {
    pub force: Vec3,
    pub point: Vec3,
    pub moment: Vec3,
}

impl Bond {
    /// Advances the bond by `dt` and returns its force and moment on ball i,
    /// or None once broken (it breaks in this call when overstressed).
    /// `relative_velocity(point)` is v_i - v_j at a point; `w` = omega_i - omega_j;
    /// `m_eff` the pair's effective mass (for the damping).
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &mut self,
        p: &BondParams,
        xi: Vec3,
        xj: Vec3,
        ri: Real,
        rj: Real,
        relative_velocity: impl Fn(Vec3) -> Vec3,
        w: Vec3,
        m_eff: Real,
        dt: Real,
    ) -> Option<BondForce> {
        if !self.intact {
            return None;
        }
        let d = xi - xj;
        let length = d.length();
        let n = d / length;
        let radius = p.radius_ratio * ri.min(rj);
        let area = PI * radius * radius;
        let inertia = 0.25 * PI * radius.powi(4);
        let polar = 2.0 * inertia;
        let kn = p.modulus / (ri + rj);
        let ks = kn / p.stiffness_ratio;
        let point = xj + n * (length * rj / (ri + rj));
        let v = relative_velocity(point);
        let vn = n.dot(v);
        let vt = v - vn * n;
        let wn = n.dot(w);
        let wt = w - wn * n;
        // Keep the stored shear force and bending moment in the current tangent plane.
        self.shear_force = keep_tangent(self.shear_force, n);
        self.bend_moment = keep_tangent(self.bend_moment, n);
        let normal_force = kn * area * (self.rest_length - length);
        self.shear_force -= ks * area * vt * dt;
        self.twist_moment -= ks * polar * wn * dt;
        self.bend_moment -= kn * inertia * wt * dt;
        let tensile = -normal_force / area + self.bend_moment.length() * radius / inertia;
        let shear = self.shear_force.length() / area + self.twist_moment.abs() * radius / polar;
        if tensile > p.tensile_strength || shear > p.shear_strength {
            self.intact = false;
            return None;
        }
        let damping_n = 2.0 * p.damping_ratio * (kn * area * m_eff).sqrt();
        let damping_s = 2.0 * p.damping_ratio * (ks * area * m_eff).sqrt();
        let force = (normal_force - damping_n * vn) * n + self.shear_force - damping_s * vt;
        Some(BondForce { force, point, moment: self.twist_moment * n + self.bend_moment })
    }

    /// Overlap the two spheres had when bonded (0 if they only touched or
    /// were apart): a broken bond's fragments only push back beyond it.
    pub fn rest_overlap(&self, ri: Real, rj: Real) -> Real {
        (ri + rj - self.rest_length).max(0.0)
    }
}

fn keep_tangent(v: Vec3, n: Vec3) -> Vec3 {
    let len2 = v.length_squared();
    if len2 == 0.0 {
        return v;
    }
    let projected = v - n * n.dot(v);
    let new2 = projected.length_squared();
    if new2 > 0.0 { projected * (len2 / new2).sqrt() } else { Vec3::ZERO }
}
