//! Settling: stones fall and come to rest in a container. Reports the pack the
//! peers report (contacts, coordination, heights, solid fraction).

use super::PlotSpec;
use super::contract::RigContract;
use super::rest;
use crate::error::InputResult;
use crate::math::{Real, Vec3};
use crate::output::channel::Channel;
use crate::scenario::rig_spec::SettleSpec;
use crate::scenario::{BuiltWorld, LoadedScenario};
use crate::sense;
use crate::world::World;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Settle {
    /// Stop once kinetic energy < this fraction of its peak.
    pub rest_kinetic_ratio: Option<Real>,
    pub peak_kinetic_energy: Real,
    pub last_kinetic_energy: Real,
    /// Container footprint [lo, hi] for the solid fraction, if any.
    pub footprint: Option<[Vec3; 2]>,
    /// Smallest sieve size of the stones, m (slab margins of the solid fraction).
    pub stone_size: Real,
}

impl RigContract for Settle {
    type Spec = SettleSpec;

    fn check(spec: &Self::Spec, loaded: &LoadedScenario) -> InputResult<()> {
        spec.check(&loaded.path)
    }

    fn new(loaded: &LoadedScenario, built: &mut BuiltWorld, spec: &SettleSpec) -> InputResult<Self> {
        let footprint = loaded.scenario.container.as_ref().map(|c| {
            let lo = Vec3::from_array(c.origin);
            [lo, lo + Vec3::from_array(c.size)]
        });
        let world = &built.world;
        let stone_size = (0..world.stones.len())
            .map(|b| world.templates[world.stones.shape[b] as usize].sieve_size)
            .fold(Real::INFINITY, Real::min);
        Ok(Settle {
            rest_kinetic_ratio: spec.rest_kinetic_ratio,
            peak_kinetic_energy: 0.0,
            last_kinetic_energy: 0.0,
            footprint,
            stone_size,
        })
    }

    fn reconfigure(&mut self, spec: &SettleSpec) {
        self.rest_kinetic_ratio = spec.rest_kinetic_ratio;
    }

    /// Settling is the whole run: there is no specimen to save.
    fn specimen_ready(&mut self) -> bool {
        false
    }

    fn channels(&self) -> Vec<Channel> {
        vec![
            Channel::new("kinetic_energy", "J"),
            Channel::dimensionless("contacts"),
            Channel::dimensionless("coordination_number"),
            Channel::dimensionless("wall_contacts"),
            Channel::new("mean_normal_force", "N"),
            Channel::new("max_normal_force", "N"),
            Channel::new("max_speed", "m_s"),
            Channel::new("pack_height", "m"),
            Channel::new("mean_height", "m"),
        ]
    }

    /// Nothing is driven: the stones fall under gravity.
    fn drive(&mut self, _world: &mut World) {}

    /// A row from the first step: settling is the test.
    fn sample(&mut self, world: &World) -> Option<Vec<Real>> {
        let energy = world.stones.kinetic_energy();
        self.peak_kinetic_energy = self.peak_kinetic_energy.max(energy);
        self.last_kinetic_energy = energy;
        let c = sense::contact_stats(world);
        let (zmax, zmean) = sense::heights(world);
        Some(vec![
            energy,
            c.contacts as Real,
            c.coordination,
            c.wall_contacts as Real,
            c.mean_normal_force,
            c.max_normal_force,
            sense::max_speed(world),
            zmax,
            zmean,
        ])
    }

    fn done(&self, world: &World) -> bool {
        self.rest_kinetic_ratio.is_some_and(|ratio| {
            rest::at_rest(self.last_kinetic_energy, self.peak_kinetic_energy, ratio, world.time, 0.0)
        })
    }

    /// Settling until the duration is a complete run.
    fn completes_at_duration(&self) -> bool {
        true
    }

    fn summary(&self, world: &World) -> serde_json::Value {
        let c = sense::contact_stats(world);
        let (zmax, zmean) = sense::heights(world);
        // The peers' solid fraction: stones counted by centre in the slab
        // 2d < z < zmax - 2d over the whole footprint.
        let solid_fraction = self.footprint.and_then(|[lo, hi]| {
            let d = self.stone_size;
            (zmax - 4.0 * d > lo.z).then(|| {
                sense::solid_fraction(
                    world,
                    Vec3::new(lo.x, lo.y, lo.z + 2.0 * d),
                    Vec3::new(hi.x, hi.y, zmax - 2.0 * d),
                )
            })
        });
        serde_json::json!({
            "stones": world.stones.len(),
            "contacts": c.contacts,
            "coordination_number": c.coordination,
            "wall_contacts": c.wall_contacts,
            "pack_height_m": zmax,
            "mean_height_m": zmean,
            "solid_fraction": solid_fraction,
            "kinetic_energy_J": self.last_kinetic_energy,
            "kinetic_energy_over_peak": if self.peak_kinetic_energy > 0.0 { self.last_kinetic_energy / self.peak_kinetic_energy } else { 0.0 },
        })
    }

    fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec {
                file: "kinetic_energy.svg".into(),
                title: "Kinetic energy".into(),
                x: "time_s".into(),
                y: vec!["kinetic_energy_J".into()],
            },
            PlotSpec {
                file: "coordination.svg".into(),
                title: "Coordination number".into(),
                x: "time_s".into(),
                y: vec!["coordination_number".into()],
            },
        ]
    }
}
