//! `[rig] kind = "bulk_density"`: the keys of the bulk density box
//! (`rig::bulk_density`), their defaults and the checks on their values.

use super::bounds;
use crate::error::{InputError, InputResult};
use crate::math::Real;
use crate::scenario::LoadedScenario;
use serde::{Deserialize, Serialize};

/// `[rig] kind = "bulk_density"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BulkDensitySpec {
    /// Inner length (x), width (y) and height (z) of the box, m.
    pub length: Real,
    pub width: Real,
    pub height: Real,
    /// Height the walls reach so that deposited stones stay in, m; default
    /// three times the box height. The fill regions must lie below it.
    #[serde(default)]
    pub wall_height: Option<Real>,
    /// Material of the box and the plate.
    pub wall_material: String,
    /// Longest settling under gravity, s.
    #[serde(default = "default_settle")]
    pub settle_time: Real,
    /// At rest: translational kinetic energy below this fraction of its peak.
    #[serde(default = "default_rest")]
    pub rest_kinetic_ratio: Real,
    /// Press the settled stones with a plate to this stress, kPa (none: loose).
    #[serde(default)]
    pub compaction_stress_kpa: Option<Real>,
    /// The servo's speed limit, m/s.
    #[serde(default = "default_servo_speed")]
    pub servo_max_velocity: Real,
    /// Compaction is done once the plate stress has stayed within this
    /// fraction of the target for 0.02 s and the stones are at rest.
    #[serde(default = "default_tolerance")]
    pub stress_tolerance: Real,
    /// Longest compaction, s.
    #[serde(default = "default_compaction_time")]
    pub compaction_time: Real,
}

fn default_settle() -> Real {
    1.0
}
fn default_rest() -> Real {
    1e-5
}
fn default_servo_speed() -> Real {
    0.05
}
fn default_tolerance() -> Real {
    0.02
}
fn default_compaction_time() -> Real {
    1.0
}

impl BulkDensitySpec {
    /// The fills inside the container.
    pub fn check_fills(&self, loaded: &LoadedScenario) -> InputResult<()> {
        bounds::check_fill_inside_box(
            loaded,
            [0.0, 0.0, 0.0],
            [self.length, self.width, self.wall_height()],
            "the container (length x width x wall height)",
        )
    }

    pub fn wall_height(&self) -> Real {
        self.wall_height.unwrap_or(3.0 * self.height)
    }

    /// Values that cannot work, with the key and value; the box material must
    /// exist and meet the stones through a law.
    pub fn check(&self, loaded: &LoadedScenario) -> InputResult<()> {
        let fail = |key: &str, message: String| Err(InputError::new(&loaded.path, format!("rig.{key}"), message));
        for (key, value) in [
            ("length", self.length),
            ("width", self.width),
            ("height", self.height),
            ("settle_time", self.settle_time),
            ("servo_max_velocity", self.servo_max_velocity),
            ("stress_tolerance", self.stress_tolerance),
            ("compaction_time", self.compaction_time),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return fail(key, format!("is {value}; allowed: a finite value > 0"));
            }
        }
        if let Some(h) = self.wall_height
            && !(h >= self.height && h.is_finite())
        {
            return fail("wall_height", format!("is {h} m; allowed: at least the box height {} m", self.height));
        }
        if let Some(p) = self.compaction_stress_kpa
            && !(p > 0.0 && p.is_finite())
        {
            return fail(
                "compaction_stress_kpa",
                format!("is {p}; allowed: a finite stress > 0 kPa (or leave it out)"),
            );
        }
        if !(self.rest_kinetic_ratio > 0.0 && self.rest_kinetic_ratio < 1.0) {
            return fail(
                "rest_kinetic_ratio",
                format!("is {}; allowed: 0 < ratio < 1 (e.g. 1e-5)", self.rest_kinetic_ratio),
            );
        }
        bounds::check_structure_material(loaded, "wall_material", &self.wall_material)
    }
}
