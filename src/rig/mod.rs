//! Rigs: the laboratory tests a run drives. Each rig names its channels,
//! drives its structures before every step, samples its channels, says when
//! its test is over and summarises the result. Its state is serialisable, so
//! checkpoints carry it.

pub mod bulk_density;
pub mod cyclic_box;
pub mod direct_shear;
pub mod parts;
pub mod preparation;
pub mod push_test;
pub mod rails;
pub mod repose;
pub mod rest;
pub mod settle;

use crate::error::InputResult;
use crate::math::Real;
use crate::output::channel::Channel;
use crate::scenario::{BuiltWorld, LoadedScenario, RigSpec};
use crate::world::World;
use serde::{Deserialize, Serialize};

/// A curve to plot after the run: y channels against an x channel.
#[derive(Debug, Clone)]
pub struct PlotSpec {
    pub file: String,
    pub title: String,
    pub x: String,
    pub y: Vec<String>,
}

/// Whether a rig has said that its specimen is ready (checkpointed, so a
/// resumed run does not say it again).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct Announced(bool);

impl Announced {
    /// True the first time `prepared` is.
    pub fn first_time(&mut self, prepared: bool) -> bool {
        let first = prepared && !self.0;
        self.0 |= prepared;
        first
    }
}

/// The rig of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Rig {
    Settle(settle::Settle),
    DirectShear(Box<direct_shear::DirectShear>),
    PushTest(Box<push_test::PushTest>),
    Repose(Box<repose::Repose>),
    BulkDensity(Box<bulk_density::BulkDensity>),
    CyclicBox(Box<cyclic_box::CyclicBox>),
}

impl Rig {
    /// The rig a scenario asks for, set up in its world (it may add structures).
    pub fn new(loaded: &LoadedScenario, built: &mut BuiltWorld) -> InputResult<Rig> {
        Ok(match &loaded.scenario.rig {
            RigSpec::Settle { rest_kinetic_ratio } => {
                Rig::Settle(settle::Settle::new(loaded, built, *rest_kinetic_ratio))
            }
            RigSpec::DirectShear(spec) => {
                Rig::DirectShear(Box::new(direct_shear::DirectShear::new(loaded, built, spec)?))
            }
            RigSpec::PushTest(spec) => Rig::PushTest(Box::new(push_test::PushTest::new(loaded, built, spec)?)),
            RigSpec::Repose(spec) => Rig::Repose(Box::new(repose::Repose::new(loaded, built, spec)?)),
            RigSpec::BulkDensity(spec) => {
                Rig::BulkDensity(Box::new(bulk_density::BulkDensity::new(loaded, built, spec)?))
            }
            RigSpec::CyclicBox(spec) => Rig::CyclicBox(Box::new(cyclic_box::CyclicBox::new(loaded, built, spec)?)),
        })
    }

    /// Takes a new scenario's test parameters, keeping the specimen (a run
    /// resumed from a prepared specimen with other loading).
    pub fn reconfigure(&mut self, loaded: &LoadedScenario) {
        match (self, &loaded.scenario.rig) {
            (Rig::DirectShear(r), RigSpec::DirectShear(spec)) => r.reconfigure(spec),
            (Rig::PushTest(r), RigSpec::PushTest(spec)) => r.reconfigure(spec),
            (Rig::Repose(r), RigSpec::Repose(spec)) => r.reconfigure(spec),
            (Rig::BulkDensity(r), RigSpec::BulkDensity(spec)) => r.reconfigure(spec),
            (Rig::CyclicBox(r), RigSpec::CyclicBox(spec)) => r.reconfigure(spec),
            (Rig::Settle(r), RigSpec::Settle { rest_kinetic_ratio }) => r.rest_kinetic_ratio = *rest_kinetic_ratio,
            _ => {}
        }
    }

    /// After a resume has given `world` the scenario's laws: a rig still
    /// preparing its specimen with other laws goes on with them.
    pub fn resume_preparation(&mut self, loaded: &LoadedScenario, world: &mut World) {
        let held = match self {
            Rig::DirectShear(r) => r.test_laws.as_mut(),
            Rig::PushTest(r) => r.test_laws.as_mut(),
            Rig::CyclicBox(r) => r.test_laws.as_mut(),
            _ => None,
        };
        if let Some(held) = held {
            held.resume(loaded, world);
        }
    }

    /// True once, when the specimen is prepared and the test proper begins
    /// (the runner then writes specimen.bin).
    pub fn specimen_ready(&mut self) -> bool {
        match self {
            Rig::Settle(_) => false,
            Rig::DirectShear(r) => r.specimen_ready(),
            Rig::PushTest(r) => r.specimen_ready(),
            Rig::Repose(r) => r.specimen_ready(),
            Rig::BulkDensity(r) => r.specimen_ready(),
            Rig::CyclicBox(r) => r.specimen_ready(),
        }
    }

    /// Channels sampled into series.csv (after time_s).
    pub fn channels(&self) -> Vec<Channel> {
        match self {
            Rig::Settle(r) => r.channels(),
            Rig::DirectShear(r) => r.channels(),
            Rig::PushTest(r) => r.channels(),
            Rig::Repose(r) => r.channels(),
            Rig::BulkDensity(r) => r.channels(),
            Rig::CyclicBox(r) => r.channels(),
        }
    }

    /// Sets loads and velocities of driven structures for the next step.
    pub fn drive(&mut self, world: &mut World) {
        match self {
            Rig::Settle(_) => {}
            Rig::DirectShear(r) => r.drive(world),
            Rig::PushTest(r) => r.drive(world),
            Rig::Repose(r) => r.drive(world),
            Rig::BulkDensity(r) => r.drive(world),
            Rig::CyclicBox(r) => r.drive(world),
        }
    }

    /// One row of the rig's channels, or None while the specimen is being
    /// prepared (series.csv holds the test proper).
    pub fn sample(&mut self, world: &World) -> Option<Vec<Real>> {
        match self {
            Rig::Settle(r) => Some(r.sample(world)),
            Rig::DirectShear(r) => r.sample(world),
            Rig::PushTest(r) => r.sample(world),
            Rig::Repose(r) => r.sample(world),
            Rig::BulkDensity(r) => r.sample(world),
            Rig::CyclicBox(r) => r.sample(world),
        }
    }

    /// True when the test is over before the scenario's duration.
    pub fn done(&self, world: &World) -> bool {
        match self {
            Rig::Settle(r) => r.done(world),
            Rig::DirectShear(r) => r.done(world),
            Rig::PushTest(r) => r.done(world),
            Rig::Repose(r) => r.done(world),
            Rig::BulkDensity(r) => r.done(world),
            Rig::CyclicBox(r) => r.done(world),
        }
    }

    /// Headline results for summary.json.
    pub fn summary(&self, world: &World) -> serde_json::Value {
        match self {
            Rig::Settle(r) => r.summary(world),
            Rig::DirectShear(r) => r.summary(world),
            Rig::PushTest(r) => r.summary(world),
            Rig::Repose(r) => r.summary(world),
            Rig::BulkDensity(r) => r.summary(world),
            Rig::CyclicBox(r) => r.summary(world),
        }
    }

    pub fn plots(&self) -> Vec<PlotSpec> {
        match self {
            Rig::Settle(r) => r.plots(),
            Rig::DirectShear(r) => r.plots(),
            Rig::PushTest(r) => r.plots(),
            Rig::Repose(r) => r.plots(),
            Rig::BulkDensity(r) => r.plots(),
            Rig::CyclicBox(r) => r.plots(),
        }
    }
}
