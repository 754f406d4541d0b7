//! `[rig.rails]` of the cyclic box: the rails' keys (`rig::rails`),
//! their defaults and the checks that they can lie on the sleepers.

use crate::error::{InputError, InputResult};
use crate::math::Real;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[rig.rails]`: rails along x, centred on the box.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailsSpec {
    /// Number of rails (seed 004: 2).
    #[serde(default = "two")]
    pub count: usize,
    /// Rail size [x (length), y (width), z (height)], m (seed 004: 2.1 x 0.1 x 0.1).
    pub size: [Real; 3],
    /// Distance between neighbouring rails' centre lines, m (standard gauge
    /// 1.435 m plus a rail head: 1.5 m).
    #[serde(default = "default_spacing")]
    pub spacing: Real,
    /// Material (its contact law with the stones) and density, kg/m^3.
    pub material: String,
    #[serde(default = "steel_density")]
    pub density: Real,
}

fn two() -> usize {
    2
}
fn default_spacing() -> Real {
    1.5
}
fn steel_density() -> Real {
    7850.0
}

/// The row of sleepers the rails lie on: its plan and the sleeper's size.
pub struct SleeperRow {
    pub box_length: Real,
    pub box_width: Real,
    pub sleepers: usize,
    pub row_length: Real,
    pub sleeper_size: [Real; 3],
}

impl RailsSpec {
    /// Rails that cannot lie on the sleepers, with the key and value.
    pub fn check(&self, file: &Path, row: &SleeperRow) -> InputResult<()> {
        let fail = |key: &str, message: String| Err(InputError::new(file, format!("rig.rails.{key}"), message));
        if self.count == 0 {
            return fail("count", "is 0; allowed: 1 or more (or leave [rig.rails] out)".into());
        }
        if row.sleepers < 2 {
            return fail(
                "count",
                format!(
                    "is {}, but rig.sleepers is {}: a rail on one sleeper tips over; allowed: rails with 2 or \
                     more sleepers",
                    self.count, row.sleepers
                ),
            );
        }
        for (axis, size) in ["x", "y", "z"].iter().zip(self.size) {
            if !(size > 0.0 && size.is_finite()) {
                return fail(
                    "size",
                    format!("is {:?} ({axis} = {size}); allowed: three finite sizes > 0, m", self.size),
                );
            }
        }
        for (key, value) in [("spacing", self.spacing), ("density", self.density)] {
            if !(value > 0.0 && value.is_finite()) {
                return fail(key, format!("is {value}; allowed: a finite value > 0"));
            }
        }
        if self.size[0] > row.box_length {
            return fail(
                "size",
                format!(
                    "is {:?}: the rails are {} m long; allowed: at most the box length {} m",
                    self.size, self.size[0], row.box_length
                ),
            );
        }
        let reach = row.row_length - row.sleeper_size[0];
        if self.size[0] <= reach {
            return fail(
                "size",
                format!(
                    "is {:?}: {} m long rails do not reach the middle of the end sleepers, {reach} m apart; \
                     allowed: longer than {reach} m",
                    self.size, self.size[0]
                ),
            );
        }
        let span = self.spacing * (self.count - 1) as Real + self.size[1];
        if span > row.sleeper_size[1] {
            return fail(
                "spacing",
                format!(
                    "is {} m: {} rails {} m wide span {span} m in y; allowed: at most the sleeper length {} m",
                    self.spacing, self.count, self.size[1], row.sleeper_size[1]
                ),
            );
        }
        Ok(())
    }
}
