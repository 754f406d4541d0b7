//! `[rig] kind = "settle"`: the stones settle under gravity until the
//! duration, or until they are at rest.

use crate::error::{InputError, InputResult};
use crate::math::Real;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[rig] kind = "settle"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettleSpec {
    /// Stop early once kinetic energy falls below this fraction of its peak.
    #[serde(default)]
    pub rest_kinetic_ratio: Option<Real>,
}

impl SettleSpec {
    pub fn check(&self, file: &Path) -> InputResult<()> {
        if let Some(r) = self.rest_kinetic_ratio
            && !(r > 0.0 && r < 1.0)
        {
            return Err(InputError::new(
                file,
                "rig.rest_kinetic_ratio",
                format!("is {r}; allowed: 0 < ratio < 1 (e.g. 1e-4)"),
            ));
        }
        Ok(())
    }
}
