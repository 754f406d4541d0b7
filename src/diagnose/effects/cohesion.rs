//! Cohesion between stones (fouling, moisture): an attraction while they touch.

use crate::diagnose::effect::{Effect, Scale, stone_rows};
use crate::scenario::LoadedScenario;

pub struct Cohesion;

impl Effect for Cohesion {
    fn name(&self) -> &'static str {
        "cohesion"
    }
    fn signature(&self) -> &'static str {
        "adds a stress-independent shear strength (Mohr-Coulomb intercept), most visible at low normal stress"
    }
    fn unit(&self) -> &'static str {
        "J/m^3"
    }
    fn applicable(&self, scenario: &LoadedScenario) -> bool {
        !stone_rows(scenario).is_empty()
    }
    fn off(&self, scenario: &LoadedScenario) -> f64 {
        stone_rows(scenario)
            .first()
            .map(|&k| scenario.scenario.interactions[k].law.cohesion_energy_density)
            .unwrap_or(0.0)
    }
    fn range(&self, _scenario: &LoadedScenario) -> (f64, f64) {
        (0.0, 2e5)
    }
    fn scale(&self) -> Scale {
        Scale::Linear
    }
    fn overrides(&self, scenario: &LoadedScenario, strength: f64) -> Vec<String> {
        stone_rows(scenario)
            .into_iter()
            .map(|k| format!("interaction.{k}.cohesion_energy_density={strength}"))
            .collect()
    }
}
