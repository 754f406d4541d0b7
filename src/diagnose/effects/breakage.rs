//! Breakage: the scenario's clumps and scanned stones become bonded
//! (breakable) ones whose bonds fail at a tensile strength (shear strength
//! 1.6 times it, the ratio of seed 004's strengths).

use crate::diagnose::effect::{Effect, Scale, filled_shapes};
use crate::scenario::LoadedScenario;

pub struct Breakage;

/// Ratio of shear to tensile bond strength (seed 004: 40 / 25).
const SHEAR_OVER_TENSILE: f64 = 1.6;
/// Strength that never breaks in a ballast test, Pa (the "off" value).
pub const UNBREAKABLE: f64 = 1e12;

impl Effect for Breakage {
    fn name(&self) -> &'static str {
        "breakage"
    }
    fn signature(&self) -> &'static str {
        "stones split under load: softer, lower post-peak strength, extra settlement in the first cycles"
    }
    fn unit(&self) -> &'static str {
        "bond tensile strength, Pa"
    }
    fn applicable(&self, scenario: &LoadedScenario) -> bool {
        filled_shapes(scenario).iter().any(|(_, s)| s.is_multi_sphere())
    }
    fn off(&self, scenario: &LoadedScenario) -> f64 {
        filled_shapes(scenario).iter().find_map(|(_, s)| s.bonds().map(|b| b.tensile_strength)).unwrap_or(UNBREAKABLE)
    }
    fn range(&self, _scenario: &LoadedScenario) -> (f64, f64) {
        (1e4, 1e8)
    }
    fn scale(&self) -> Scale {
        Scale::Log
    }
    fn overrides(&self, scenario: &LoadedScenario, strength: f64) -> Vec<String> {
        filled_shapes(scenario)
            .iter()
            .filter(|(_, s)| s.is_multi_sphere())
            .map(|(k, _)| {
                format!(
                    "shape.{k}.bonds={{ tensile_strength = {strength}, shear_strength = {} }}",
                    SHEAR_OVER_TENSILE * strength
                )
            })
            .collect()
    }
    fn needs_new_specimen(&self) -> bool {
        true
    }
    /// Bonded clumps pack as rigid ones do only roughly (their spheres
    /// yield a little), so the trials run on a bonded specimen; prepared
    /// once with bonds that hold, it is continued at each strength (a
    /// preparation breaks almost none: 4 at 0.3 MPa on the quick shapes
    /// box, where shearing breaks ~400).
    fn shared_specimen(&self, scenario: &LoadedScenario) -> Option<Vec<String>> {
        Some(self.overrides(scenario, UNBREAKABLE))
    }
}
