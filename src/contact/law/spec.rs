//! A material pair's interaction as a user writes it (seed 000 table 2: e,
//! mu_s, mu_r per pair, plus the choice of sub-laws), and its translation into
//! a ready-to-evaluate `PairLaw`.

use super::cohesion::CohesionModel;
use super::damping::DampingModel;
use super::normal::NormalModel;
use super::pair::PairLaw;
use super::rolling::RollingModel;
use super::tangential::TangentialModel;
use crate::material::{Material, effective_shear_modulus, effective_youngs_modulus};
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// Normal law choice.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalChoice {
    #[default]
    Hertz,
    Linear,
}

/// Tangential law choice.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialChoice {
    #[default]
    Mindlin,
    Linear,
    None,
}

/// Rolling-resistance law choice.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RollingChoice {
    #[default]
    None,
    /// Type A, constant torque.
    Constant,
    /// Type C, elastic-plastic spring-dashpot.
    Epsd,
}

/// One row of the pair interaction table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InteractionSpec {
    /// Coefficient of restitution e, in (0, 1].
    pub restitution: Real,
    /// Sliding friction mu_s >= 0.
    pub friction: Real,
    /// Rolling friction mu_r >= 0 (used by `rolling`).
    #[serde(default)]
    pub rolling_friction: Real,
    #[serde(default)]
    pub normal: NormalChoice,
    #[serde(default)]
    pub tangential: TangentialChoice,
    #[serde(default)]
    pub rolling: RollingChoice,
    /// Linear normal stiffness kn, N/m (normal = "linear").
    #[serde(default)]
    pub normal_stiffness: Option<Real>,
    /// Linear tangential stiffness kt, N/m (tangential = "linear"; default kn).
    #[serde(default)]
    pub tangential_stiffness: Option<Real>,
    #[serde(default)]
    pub damping: DampingModel,
    /// EPSD viscous ratio eta_r (Ai et al. recommend 0.3).
    #[serde(default = "default_viscous_ratio")]
    pub rolling_viscous_ratio: Real,
    /// Cohesion energy density, J/m^3 (0 = none).
    #[serde(default)]
    pub cohesion_energy_density: Real,
    /// Allow a tensile (pulling) damping force; false clips the normal force at zero.
    #[serde(default)]
    pub tensile: bool,
    /// A tangential dashpot beside the spring (LIGGGHTS' `tangential_damping
    /// on|off`); false leaves the normal dashpot alone to dissipate impacts.
    #[serde(default = "default_tangential_damping")]
    pub tangential_damping: bool,
}

fn default_tangential_damping() -> bool {
    true
}

fn default_viscous_ratio() -> Real {
    0.3
}

impl InteractionSpec {
    /// Defaults for a pair with restitution `e` and friction `mu`.
    pub fn new(restitution: Real, friction: Real) -> Self {
        InteractionSpec {
            restitution,
            friction,
            rolling_friction: 0.0,
            normal: NormalChoice::Hertz,
            tangential: TangentialChoice::Mindlin,
            rolling: RollingChoice::None,
            normal_stiffness: None,
            tangential_stiffness: None,
            damping: DampingModel::Exact,
            rolling_viscous_ratio: default_viscous_ratio(),
            cohesion_energy_density: 0.0,
            tensile: false,
            tangential_damping: true,
        }
    }

    /// What is wrong with this row, as (key, message) pairs.
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if !(self.restitution > 0.0 && self.restitution <= 1.0) {
            out.push(("restitution", format!("is {}; allowed: 0 < e <= 1", self.restitution)));
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            out.push(("friction", format!("is {}; allowed: a finite value >= 0", self.friction)));
        }
        if !(self.rolling_friction >= 0.0 && self.rolling_friction.is_finite()) {
            out.push(("rolling_friction", format!("is {}; allowed: a finite value >= 0", self.rolling_friction)));
        }
        if self.normal == NormalChoice::Linear && !self.normal_stiffness.is_some_and(|k| k > 0.0 && k.is_finite()) {
            out.push((
                "normal_stiffness",
                format!("is {:?}; normal = \"linear\" needs a finite kn > 0 in N/m", self.normal_stiffness),
            ));
        }
        if let Some(k) = self.tangential_stiffness.filter(|k| !(*k > 0.0 && k.is_finite())) {
            out.push(("tangential_stiffness", format!("is {k}; allowed: a finite kt > 0 in N/m")));
        }
        if self.tangential == TangentialChoice::Linear && self.tangential_stiffness.or(self.normal_stiffness).is_none()
        {
            out.push((
                "tangential_stiffness",
                "is missing; tangential = \"linear\" needs kt (or kn) in N/m".to_string(),
            ));
        }
        if !(self.cohesion_energy_density >= 0.0 && self.cohesion_energy_density.is_finite()) {
            out.push((
                "cohesion_energy_density",
                format!("is {}; allowed: a finite value >= 0 J/m^3", self.cohesion_energy_density),
            ));
        }
        out
    }

    /// The composed law between materials `a` and `b` (assumes `problems()` is empty).
    pub fn law(&self, a: &Material, b: &Material) -> PairLaw {
        let normal = match self.normal {
            NormalChoice::Hertz => NormalModel::Hertz { effective_youngs_modulus: effective_youngs_modulus(a, b) },
            NormalChoice::Linear => NormalModel::Linear { stiffness: self.normal_stiffness.unwrap_or(0.0) },
        };
        let tangential = match self.tangential {
            TangentialChoice::Mindlin => {
                TangentialModel::Mindlin { effective_shear_modulus: effective_shear_modulus(a, b) }
            }
            TangentialChoice::Linear => TangentialModel::Linear {
                stiffness: self.tangential_stiffness.or(self.normal_stiffness).unwrap_or(0.0),
            },
            TangentialChoice::None => TangentialModel::None,
        };
        let rolling = match self.rolling {
            RollingChoice::None => RollingModel::None,
            RollingChoice::Constant => RollingModel::ConstantTorque { coefficient: self.rolling_friction },
            RollingChoice::Epsd => {
                RollingModel::Epsd { coefficient: self.rolling_friction, viscous_ratio: self.rolling_viscous_ratio }
            }
        };
        let cohesion = if self.cohesion_energy_density > 0.0 {
            CohesionModel::Sjkr { energy_density: self.cohesion_energy_density }
        } else {
            CohesionModel::None
        };
        let gamma = self.damping.coefficient(normal.kind(), self.restitution, self.tensile);
        let tangential_gamma = if self.tangential_damping { gamma } else { 0.0 };
        let hertz_mindlin_damping = match (normal, tangential) {
            (
                NormalModel::Hertz { effective_youngs_modulus: e },
                TangentialModel::Mindlin { effective_shear_modulus: g },
            ) => Some([gamma * (2.0 * e).sqrt(), tangential_gamma * (8.0 * g).sqrt()]),
            _ => None,
        };
        PairLaw {
            hertz_mindlin_damping,
            normal,
            tangential,
            rolling,
            cohesion,
            normal_damping: gamma,
            tangential_damping: tangential_gamma,
            friction: self.friction,
            tensile: self.tensile,
        }
    }
}
