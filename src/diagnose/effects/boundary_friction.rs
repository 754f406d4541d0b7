//! Friction between stones and the rig's walls and base: the boundary that
//! holds the specimen. It acts from the first stone that touches a wall, so
//! the specimen is prepared under it.

use crate::diagnose::effect::{Effect, Scale, wall_rows};
use crate::scenario::LoadedScenario;

pub struct BoundaryFriction;

impl Effect for BoundaryFriction {
    fn name(&self) -> &'static str {
        "boundary_friction"
    }
    fn signature(&self) -> &'static str {
        "walls hold stones up while they settle and add wall shear under test: a looser specimen, shear stress raised from the start, more at low normal stress"
    }
    fn unit(&self) -> &'static str {
        "mu_wall"
    }
    fn applicable(&self, scenario: &LoadedScenario) -> bool {
        !wall_rows(scenario).is_empty()
    }
    fn off(&self, scenario: &LoadedScenario) -> f64 {
        wall_rows(scenario).first().map(|&k| scenario.scenario.interactions[k].law.friction).unwrap_or(0.0)
    }
    fn range(&self, scenario: &LoadedScenario) -> (f64, f64) {
        // A rig's walls are steel or concrete, calibrated on their own (a
        // greased steel box: mu ~ 0.01-0.1, rough concrete ~ 0.5): plausibly
        // up to 0.3 above the scenario's value.
        (0.0, self.off(scenario) + 0.3)
    }
    fn scale(&self) -> Scale {
        Scale::Linear
    }
    fn overrides(&self, scenario: &LoadedScenario, strength: f64) -> Vec<String> {
        wall_rows(scenario).into_iter().map(|k| format!("interaction.{k}.friction={strength}")).collect()
    }
}
