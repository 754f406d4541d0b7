//! Contact stiffness: every contact a stone makes, stiffer or softer by a
//! factor: the stones' Young's modulus (Hertz contacts) and the spring
//! constants of the linear contact rows that involve a stone.

use crate::contact::law::NormalChoice;
use crate::diagnose::effect::{Effect, Scale, boundary_rows, stone_materials, stone_rows};
use crate::scenario::LoadedScenario;

pub struct ContactStiffness;

/// The rows with a stone on one side and a linear normal spring.
fn linear_rows(scenario: &LoadedScenario) -> Vec<usize> {
    let rows = &scenario.scenario.interactions;
    let mut linear: Vec<usize> = stone_rows(scenario)
        .into_iter()
        .chain(boundary_rows(scenario))
        .filter(|&k| rows[k].law.normal == NormalChoice::Linear && rows[k].law.normal_stiffness.is_some())
        .collect();
    linear.sort_unstable();
    linear
}

impl Effect for ContactStiffness {
    fn name(&self) -> &'static str {
        "contact_stiffness"
    }
    fn signature(&self) -> &'static str {
        "changes the initial (pre-peak) stiffness and the elastic part of settlement, hardly the peak strength"
    }
    fn unit(&self) -> &'static str {
        "x k"
    }
    fn applicable(&self, scenario: &LoadedScenario) -> bool {
        let stones = stone_materials(scenario);
        let hertz = scenario.scenario.materials.iter().any(|m| stones.contains(&m.name) && m.youngs_modulus.is_some());
        hertz || !linear_rows(scenario).is_empty()
    }
    fn off(&self, _scenario: &LoadedScenario) -> f64 {
        1.0
    }
    fn range(&self, _scenario: &LoadedScenario) -> (f64, f64) {
        // Above ~3x a prepared specimen's time step (chosen for the baseline
        // stiffness) nears the stability limit.
        (0.33, 3.0)
    }
    fn scale(&self) -> Scale {
        Scale::Log
    }
    fn overrides(&self, scenario: &LoadedScenario, strength: f64) -> Vec<String> {
        let stones = stone_materials(scenario);
        let s = &scenario.scenario;
        let moduli = s
            .materials
            .iter()
            .enumerate()
            .filter(|(_, m)| stones.contains(&m.name))
            .filter_map(|(k, m)| m.youngs_modulus.map(|e| format!("material.{k}.youngs_modulus={}", e * strength)));
        let springs = linear_rows(scenario).into_iter().flat_map(|k| {
            let law = &s.interactions[k].law;
            let normal = law.normal_stiffness.map(|kn| format!("interaction.{k}.normal_stiffness={}", kn * strength));
            let tangential =
                law.tangential_stiffness.map(|kt| format!("interaction.{k}.tangential_stiffness={}", kt * strength));
            normal.into_iter().chain(tangential)
        });
        moduli.chain(springs).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario;
    use std::path::Path;

    fn quick(name: &str, overrides: &[String]) -> LoadedScenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
        scenario::load(&path, overrides).expect("shipped scenario loads with the overrides")
    }

    #[test]
    fn linear_contacts_get_their_springs_scaled() {
        // The quick push test's contacts are all linear springs.
        let push = quick("push_test_quick.toml", &[]);
        assert!(ContactStiffness.applicable(&push));
        let overrides = ContactStiffness.overrides(&push, 2.0);
        assert!(overrides.iter().any(|o| o == "interaction.0.normal_stiffness=2000000"), "{overrides:?}");
        assert!(overrides.iter().any(|o| o == "interaction.0.tangential_stiffness=2660000"), "{overrides:?}");
        let scaled = quick("push_test_quick.toml", &overrides);
        assert_eq!(scaled.scenario.interactions[0].law.normal_stiffness, Some(2.0e6));
    }
}
