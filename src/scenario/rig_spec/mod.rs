//! The `[rig]` table: which rig a run drives and that rig's keys, with every
//! check that needs no world (values, geometry, structure materials, fills
//! inside the apparatus). The rigs (`rig::`) read these specs; the
//! scenario owns them, so reading and validating a scenario needs nothing of
//! the rigs.

mod bounds;
mod bulk_density;
mod cyclic_box;
mod direct_shear;
mod push_test;
mod rails;
mod repose;
mod sleeper_mesh;

pub use bulk_density::BulkDensitySpec;
pub use cyclic_box::CyclicBoxSpec;
pub use direct_shear::{DirectShearSpec, Half};
pub use push_test::{PushControl, PushTestSpec};
pub use rails::{RailsSpec, SleeperRow};
pub use repose::ReposeSpec;

use super::LoadedScenario;
use crate::error::{InputError, InputResult};
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// The rig the run drives. New rigs add a variant here.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RigSpec {
    /// Let the stones settle under gravity until the duration or rest.
    Settle {
        /// Stop early once kinetic energy falls below this fraction of its peak.
        #[serde(default)]
        rest_kinetic_ratio: Option<Real>,
    },
    /// Large direct shear box (seeds 000, 001).
    DirectShear(DirectShearSpec),
    /// Single-sleeper lateral push test, STPT (seed 002).
    PushTest(PushTestSpec),
    /// Angle of repose by a lifted cylinder (seed 000 calibration).
    Repose(ReposeSpec),
    /// Bulk density of stones deposited in a box (seed 000 calibration).
    BulkDensity(BulkDensitySpec),
    /// Cyclic sleeper box test (seeds 003, 004).
    CyclicBox(Box<CyclicBoxSpec>),
}

impl RigSpec {
    /// The rig's own checks, then its fills against its box or cylinder.
    pub fn check(&self, loaded: &LoadedScenario) -> InputResult<()> {
        match self {
            RigSpec::DirectShear(spec) => spec.check(&loaded.path)?,
            RigSpec::PushTest(spec) => spec.check(&loaded.path)?,
            RigSpec::Repose(spec) => spec.check(loaded)?,
            RigSpec::BulkDensity(spec) => spec.check(loaded)?,
            RigSpec::CyclicBox(spec) => spec.check(&loaded.path)?,
            RigSpec::Settle { rest_kinetic_ratio } => {
                if let Some(r) = rest_kinetic_ratio
                    && !(*r > 0.0 && *r < 1.0)
                {
                    return Err(InputError::new(
                        &loaded.path,
                        "rig.rest_kinetic_ratio",
                        format!("is {r}; allowed: 0 < ratio < 1 (e.g. 1e-4)"),
                    ));
                }
            }
        }
        bounds::check_fills_inside_rig(loaded)
    }
}
