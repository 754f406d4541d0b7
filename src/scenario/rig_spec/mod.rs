//! The keys of each rig's `[rig]` table, with every check that needs no
//! world (values, geometry, structure materials, fills inside the
//! apparatus). The rigs (`rig::`) read these specs and the rig registry
//! (`rig::registry`) makes [`RigSpec`] of them: `kind` names the rig.

mod bounds;
mod bulk_density;
mod cyclic_box;
mod direct_shear;
mod push_test;
mod rails;
mod repose;
mod settle;
mod sleeper_mesh;

pub use bulk_density::BulkDensitySpec;
pub use cyclic_box::CyclicBoxSpec;
pub use direct_shear::{DirectShearSpec, Half};
pub use push_test::{PushControl, PushTestSpec};
pub use rails::{RailsSpec, SleeperRow};
pub use repose::ReposeSpec;
pub use settle::SettleSpec;

pub use crate::rig::RigSpec;
