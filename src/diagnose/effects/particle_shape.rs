//! Particle shape: spheres -> 10-sphere clumps -> scanned stones, using the
//! shapes the scenario defines (the fills switch to the next model).

use crate::diagnose::effect::{Effect, Scale, filled_shapes};
use crate::scenario::{LoadedScenario, ShapeSpec};

pub struct ParticleShape;

/// Level of a shape model: 0 sphere, 1 clump, 2 scanned.
fn level(shape: &ShapeSpec) -> usize {
    match shape {
        ShapeSpec::Sphere { .. } => 0,
        ShapeSpec::Clump { .. } => 1,
        ShapeSpec::Scanned { .. } => 2,
    }
}

/// The scenario's shape (name) of each level, if it defines one.
fn shape_of_level(scenario: &LoadedScenario, wanted: usize) -> Option<String> {
    scenario.scenario.shapes.iter().find(|s| level(s) == wanted && s.bonds().is_none()).map(|s| s.name().to_string())
}

impl Effect for ParticleShape {
    fn name(&self) -> &'static str {
        "particle_shape"
    }
    fn signature(&self) -> &'static str {
        "angularity: raises peak strength, dilation and push resistance, cuts settlement (sphere < clump < scanned)"
    }
    fn unit(&self) -> &'static str {
        "level (0 sphere, 1 clump, 2 scanned)"
    }
    fn applicable(&self, scenario: &LoadedScenario) -> bool {
        let (lo, hi) = self.range(scenario);
        hi > lo
    }
    fn off(&self, scenario: &LoadedScenario) -> f64 {
        filled_shapes(scenario).iter().map(|(_, s)| level(s)).min().unwrap_or(0) as f64
    }
    fn range(&self, scenario: &LoadedScenario) -> (f64, f64) {
        let off = self.off(scenario) as usize;
        let top = (off..=2).filter(|&l| l == off || shape_of_level(scenario, l).is_some()).max().unwrap_or(off);
        (off as f64, top as f64)
    }
    fn scale(&self) -> Scale {
        Scale::Levels
    }
    fn overrides(&self, scenario: &LoadedScenario, strength: f64) -> Vec<String> {
        let wanted = strength.round() as usize;
        if wanted as f64 == self.off(scenario) {
            return Vec::new();
        }
        let Some(name) = shape_of_level(scenario, wanted) else { return Vec::new() };
        (0..scenario.scenario.fills.len()).map(|k| format!("fill.{k}.shapes={{ {name} = 1 }}")).collect()
    }
    fn needs_new_specimen(&self) -> bool {
        true
    }
}
