//! `[rig] kind = "direct_shear"`: the keys of the large direct shear box
//! (`rig::direct_shear`), their defaults and the checks on their values.

use super::bounds;
use crate::error::{InputError, InputResult};
use crate::math::Real;
use crate::scenario::LoadedScenario;
use serde::{Deserialize, Serialize};

/// `[rig] kind = "direct_shear"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectShearSpec {
    /// Inner length along the shear direction x, m.
    #[serde(default = "default_side")]
    pub length: Real,
    /// Inner width, m.
    #[serde(default = "default_side")]
    pub width: Real,
    /// Heights of the lower and upper halves, m (seed 001: 0.1 + 0.1).
    #[serde(default = "default_half")]
    pub lower_height: Real,
    #[serde(default = "default_half")]
    pub upper_height: Real,
    /// Gap between the halves, m.
    #[serde(default)]
    pub gap: Real,
    /// Material of the box and the plate.
    pub wall_material: String,
    /// A solid block of this material fills the lower half (ballast–concrete
    /// or ballast–steel interface).
    #[serde(default)]
    pub lower_block: Option<String>,
    /// Normal stress held by the top plate, kPa.
    pub normal_stress_kpa: Real,
    /// Speed of the moving half, m/s (seed 000: 2 mm/s; 001: 0.5 mm/s).
    pub shear_velocity: Real,
    /// Shear displacement at which the test ends, m.
    pub shear_displacement: Real,
    /// Which half moves: "lower" or "upper".
    #[serde(default)]
    pub moving_half: Half,
    /// Height of the top plate above the box when the run starts (stones
    /// are deposited below it), m; default: the box height.
    #[serde(default)]
    pub plate_start_height: Option<Real>,
    /// Longest settling under gravity before compaction, s.
    #[serde(default = "default_settle")]
    pub settle_time: Real,
    /// The servo's speed limit, m/s.
    #[serde(default = "default_servo_speed")]
    pub servo_max_velocity: Real,
    /// Compaction is done once the plate stress is within this fraction of
    /// the target and the stones' kinetic energy is below `rest_kinetic_ratio`
    /// of its peak.
    #[serde(default = "default_tolerance")]
    pub stress_tolerance: Real,
    #[serde(default = "default_rest")]
    pub rest_kinetic_ratio: Real,
    /// Divide the shear force by the shrinking contact area L (L - u) W
    /// instead of the nominal L W.
    #[serde(default)]
    pub area_correction: bool,
    /// Sliding friction between stones while the specimen is deposited and
    /// compacted, with rolling resistance and cohesion off: the specimen's
    /// density then does not depend on the contact laws under test (as a
    /// lab specimen compacted to a density). The scenario's laws apply from
    /// the start of shearing. Default: the scenario's laws throughout.
    #[serde(default)]
    pub preparation_friction: Option<Real>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Half {
    #[default]
    Lower,
    Upper,
}

fn default_side() -> Real {
    0.3
}
fn default_half() -> Real {
    0.1
}
fn default_settle() -> Real {
    0.5
}
fn default_servo_speed() -> Real {
    0.05
}
fn default_tolerance() -> Real {
    0.02
}
fn default_rest() -> Real {
    1e-3
}

impl DirectShearSpec {
    /// The fills inside the space stones may occupy before compaction: the
    /// box footprint, from the floor (or the lower block's top) to the
    /// plate's start.
    pub fn check_fills(&self, loaded: &LoadedScenario) -> InputResult<()> {
        let top = self.plate_start_height.unwrap_or(2.0 * self.box_height()).max(self.box_height() * 1.01);
        let floor = if self.lower_block.is_some() { self.lower_height } else { 0.0 };
        let what = if self.lower_block.is_some() {
            "the direct shear box above the lower block (length x width x from lower_height to the plate start)"
        } else {
            "the direct shear box (length x width x plate start height)"
        };
        bounds::check_fill_inside_box(loaded, [0.0, 0.0, floor], [self.length, self.width, top], what)
    }

    /// Geometry and loading that cannot work, with the key and value.
    pub fn check(&self, file: &std::path::Path) -> InputResult<()> {
        let fail = |key: &str, message: String| Err(InputError::new(file, format!("rig.{key}"), message));
        for (key, value) in [
            ("length", self.length),
            ("width", self.width),
            ("lower_height", self.lower_height),
            ("upper_height", self.upper_height),
            ("normal_stress_kpa", self.normal_stress_kpa),
            ("shear_velocity", self.shear_velocity),
            ("shear_displacement", self.shear_displacement),
            ("settle_time", self.settle_time),
            ("servo_max_velocity", self.servo_max_velocity),
            ("stress_tolerance", self.stress_tolerance),
            ("rest_kinetic_ratio", self.rest_kinetic_ratio),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return fail(key, format!("is {value}; allowed: a finite value > 0"));
            }
        }
        let half = self.lower_height.min(self.upper_height);
        if !(self.gap >= 0.0 && self.gap < half) {
            return fail(
                "gap",
                format!(
                    "is {} m; allowed: 0 <= gap < the smaller half height ({half} m), or the halves do not hold the specimen",
                    self.gap
                ),
            );
        }
        if self.shear_displacement >= self.length {
            return fail(
                "shear_displacement",
                format!("is {} m; allowed: less than the box length {} m", self.shear_displacement, self.length),
            );
        }
        if let Some(mu) = self.preparation_friction
            && !(mu >= 0.0 && mu.is_finite())
        {
            return fail("preparation_friction", format!("is {mu}; allowed: a finite value >= 0"));
        }
        if let Some(h) = self.plate_start_height
            && h <= self.box_height()
        {
            return fail("plate_start_height", format!("is {h} m; allowed: above the box top {} m", self.box_height()));
        }
        Ok(())
    }

    pub fn box_height(&self) -> Real {
        self.lower_height + self.gap + self.upper_height
    }
}
