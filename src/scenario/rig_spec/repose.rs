//! `[rig] kind = "repose"`: the keys of the lifted cylinder
//! (`rig::repose`), their defaults and the checks on their values.

use super::bounds;
use crate::error::{InputError, InputResult};
use crate::math::Real;
use crate::scenario::LoadedScenario;
use serde::{Deserialize, Serialize};

/// `[rig] kind = "repose"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReposeSpec {
    /// Inner radius (apothem of the polygon) of the cylinder, m.
    pub cylinder_radius: Real,
    /// Height of the cylinder, m (the fill region must lie below it).
    pub cylinder_height: Real,
    /// Cuboid segments of the ring (8 ..= 360).
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// Material of the cylinder.
    pub wall_material: String,
    /// Material of the floor (its pair law with the stones is its roughness).
    pub floor_material: String,
    /// Lifting speed of the cylinder, m/s.
    pub lift_speed: Real,
    /// The cylinder is clear once its bottom is this far above the highest
    /// ball top, m.
    #[serde(default)]
    pub lift_clearance: Real,
    /// Longest settling in the cylinder before lifting, s.
    #[serde(default = "default_settle")]
    pub settle_time: Real,
    /// Longest settling of the heap after the cylinder is clear, s.
    #[serde(default = "default_heap_time")]
    pub heap_time: Real,
    /// At rest: translational kinetic energy below this fraction of its peak
    /// (the pour's peak while settling, the collapse's peak for the heap).
    #[serde(default = "default_rest")]
    pub rest_kinetic_ratio: Real,
    /// Part of the heap radius fitted, as fractions [from, to].
    #[serde(default = "default_fit_range")]
    pub fit_range: [Real; 2],
    /// The heap ends where the surface is lower than this many mean ball
    /// diameters.
    #[serde(default = "default_toe")]
    pub toe_height: Real,
}

fn default_segments() -> usize {
    24
}
fn default_settle() -> Real {
    0.5
}
fn default_heap_time() -> Real {
    1.0
}
fn default_rest() -> Real {
    1e-3
}
fn default_fit_range() -> [Real; 2] {
    [0.2, 0.8]
}
fn default_toe() -> Real {
    1.5
}

impl ReposeSpec {
    /// The fills inside the cylinder.
    pub fn check_fills(&self, loaded: &LoadedScenario) -> InputResult<()> {
        bounds::check_fill_inside_cylinder(loaded, self.cylinder_radius, self.cylinder_height)
    }

    /// Values that cannot work, with the key and value; the structure
    /// materials must exist and meet the stones through a law.
    pub fn check(&self, loaded: &LoadedScenario) -> InputResult<()> {
        let file = &loaded.path;
        let fail = |key: &str, message: String| Err(InputError::new(file, format!("rig.{key}"), message));
        for (key, value) in [
            ("cylinder_radius", self.cylinder_radius),
            ("cylinder_height", self.cylinder_height),
            ("lift_speed", self.lift_speed),
            ("settle_time", self.settle_time),
            ("heap_time", self.heap_time),
            ("toe_height", self.toe_height),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return fail(key, format!("is {value}; allowed: a finite value > 0"));
            }
        }
        if !(self.lift_clearance >= 0.0 && self.lift_clearance.is_finite()) {
            return fail("lift_clearance", format!("is {} m; allowed: a finite value >= 0", self.lift_clearance));
        }
        if !(8..=360).contains(&self.segments) {
            return fail("segments", format!("is {}; allowed: 8 ..= 360 (24 is usual)", self.segments));
        }
        if !(self.rest_kinetic_ratio > 0.0 && self.rest_kinetic_ratio < 1.0) {
            return fail(
                "rest_kinetic_ratio",
                format!("is {}; allowed: 0 < ratio < 1 (e.g. 1e-3)", self.rest_kinetic_ratio),
            );
        }
        let [a, b] = self.fit_range;
        if !(a >= 0.0 && a < b && b <= 1.0) {
            return fail("fit_range", format!("is [{a}, {b}]; allowed: 0 <= from < to <= 1 (e.g. [0.2, 0.8])"));
        }
        bounds::check_structure_material(loaded, "wall_material", &self.wall_material)?;
        bounds::check_structure_material(loaded, "floor_material", &self.floor_material)?;
        Ok(())
    }
}
