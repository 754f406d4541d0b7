//! Effects: physics modules a scenario can switch on, each with a strength,
//! an "off" value, a plausible range and a signature. An effect is a
//! scenario transformation (a list of `--set` overrides), so it plugs into
//! every rig and every run without touching them. Adding one is a file in
//! `effects/` implementing `Effect` plus one line in `registry()`.

use super::effects;
use crate::scenario::{LoadedScenario, ShapeSpec};
use std::collections::BTreeSet;

/// How an effect's strength is searched.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Scale {
    Linear,
    /// Searched in log of the strength (stiffness factors, strengths).
    Log,
    /// Whole levels lo..=hi (e.g. sphere -> clump -> scanned).
    Levels,
}

impl Scale {
    /// A strength on the axis it is searched along.
    pub fn to_axis(self, strength: f64) -> f64 {
        if self == Scale::Log { strength.ln() } else { strength }
    }

    /// A point of the search axis as a strength.
    pub fn from_axis(self, x: f64) -> f64 {
        if self == Scale::Log { x.exp() } else { x }
    }
}

/// A physical effect the diagnosis can add to a scenario.
pub trait Effect: Sync {
    /// Identifier used on the command line (`--effects rolling_resistance`).
    fn name(&self) -> &'static str;
    /// Which channels and phases it moves, in words (shown in reports).
    fn signature(&self) -> &'static str;
    /// The unit of its strength, for reports.
    fn unit(&self) -> &'static str;
    /// Whether the scenario has what the effect needs (e.g. clumps to break).
    fn applicable(&self, scenario: &LoadedScenario) -> bool;
    /// The strength that reproduces the scenario as it is.
    fn off(&self, scenario: &LoadedScenario) -> f64;
    /// Plausible strengths to search.
    fn range(&self, scenario: &LoadedScenario) -> (f64, f64);
    fn scale(&self) -> Scale;
    /// The `--set` overrides that switch it on at `strength`.
    fn overrides(&self, scenario: &LoadedScenario, strength: f64) -> Vec<String>;
    /// Whether a new specimen must be prepared (shapes, bonds), rather than
    /// continuing the baseline's prepared one.
    fn needs_new_specimen(&self) -> bool {
        false
    }

    /// For an effect that needs a specimen of its own: the overrides that
    /// prepare one specimen every strength can continue (bonds prepared
    /// unbreakable, then given each trial's strength), so a fit prepares
    /// once. None: each strength prepares its own (another shape).
    fn shared_specimen(&self, _scenario: &LoadedScenario) -> Option<Vec<String>> {
        None
    }
}

/// How an effect's trials get their specimens.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialSpecimen {
    /// They continue the baseline's prepared specimen: the effect leaves the
    /// preparation as it was.
    Baseline,
    /// Each prepares its own, with the baseline's seed (common random
    /// numbers): the effect acts while the specimen is deposited and
    /// compacted (wall friction holds stones up as they settle, stiffer
    /// contacts pack otherwise), or makes stones of another shape.
    Fresh,
    /// All continue one specimen prepared with these overrides.
    Shared(Vec<String>),
}

/// How `effect`'s trials on `scenario` get their specimens, as far as the
/// effect alone says: whether it changes the preparation is for the runs to
/// show (see `model`), so an effect that might is tried as `Baseline` first.
pub fn trial_specimen(effect: &dyn Effect, scenario: &LoadedScenario) -> TrialSpecimen {
    match (effect.needs_new_specimen(), effect.shared_specimen(scenario)) {
        (true, Some(overrides)) => TrialSpecimen::Shared(overrides),
        (true, None) => TrialSpecimen::Fresh,
        (false, _) => TrialSpecimen::Baseline,
    }
}

/// Every effect the diagnosis knows, in the order reports list them.
pub fn registry() -> Vec<Box<dyn Effect>> {
    vec![
        Box::new(effects::rolling_resistance::RollingResistance),
        Box::new(effects::particle_shape::ParticleShape),
        Box::new(effects::friction::InterparticleFriction),
        Box::new(effects::breakage::Breakage),
        Box::new(effects::cohesion::Cohesion),
        Box::new(effects::boundary_friction::BoundaryFriction),
        Box::new(effects::stiffness::ContactStiffness),
    ]
}

/// Materials the fills make stones of.
pub fn stone_materials(scenario: &LoadedScenario) -> BTreeSet<String> {
    scenario.scenario.fills.iter().map(|f| f.material.clone()).collect()
}

/// Indices of the interaction rows between two stone materials.
pub fn stone_rows(scenario: &LoadedScenario) -> Vec<usize> {
    let stones = stone_materials(scenario);
    let s = &scenario.scenario;
    (0..s.interactions.len()).filter(|&k| s.interactions[k].materials.iter().all(|m| stones.contains(m))).collect()
}

/// Indices of the interaction rows between a stone and a structure material.
pub fn boundary_rows(scenario: &LoadedScenario) -> Vec<usize> {
    let stones = stone_materials(scenario);
    let s = &scenario.scenario;
    (0..s.interactions.len())
        .filter(|&k| {
            let m = &s.interactions[k].materials;
            stones.contains(&m[0]) != stones.contains(&m[1])
        })
        .collect()
}

/// Indices of the interaction rows between a stone and the rig's walls
/// (its `wall_material`): the boundary that holds the specimen, not the part
/// that loads it (a sleeper) nor a base of its own material (the push test's
/// subgrade). Every stone–structure row where the rig names no wall.
pub fn wall_rows(scenario: &LoadedScenario) -> Vec<usize> {
    let rows = boundary_rows(scenario);
    let s = &scenario.scenario;
    let Some(wall) = s.rig.wall_material() else { return rows };
    rows.into_iter().filter(|&k| s.interactions[k].materials.iter().any(|m| m == wall)).collect()
}

/// The shape names the fills use, with their specs' indices.
pub fn filled_shapes(scenario: &LoadedScenario) -> Vec<(usize, &ShapeSpec)> {
    let s = &scenario.scenario;
    let used: BTreeSet<&String> = s.fills.iter().flat_map(|f| f.shapes.keys()).collect();
    s.shapes.iter().enumerate().filter(|(_, sh)| used.iter().any(|u| *u == sh.name())).collect()
}
