//! `[rig] kind = "cyclic_box"`: the keys of the cyclic sleeper box
//! (`rig::cyclic_box`), their defaults and the checks on their values
//! and on the scenario around them.

use super::rails::{RailsSpec, SleeperRow};
use crate::error::{InputError, InputResult};
use crate::load::LoadFunction;
use crate::math::Real;
use crate::scenario::LoadedScenario;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[rig] kind = "cyclic_box"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CyclicBoxSpec {
    /// Inner size of the box along x, y and its height, m (seed 003:
    /// 0.25 x 0.25 x 0.3). The walls reach up to the highest fill region.
    #[serde(default = "default_side")]
    pub length: Real,
    #[serde(default = "default_side")]
    pub width: Real,
    #[serde(default = "default_height")]
    pub height: Real,
    /// Material of the box.
    pub wall_material: String,
    /// Sleeper size [x, y, z], m.
    pub sleeper_size: [Real; 3],
    /// Sleeper material (its contact law with the stones) and density, kg/m^3.
    pub sleeper_material: String,
    #[serde(default = "default_sleeper_density")]
    pub sleeper_density: Real,
    /// Sleepers in a row along x, centred in the box.
    #[serde(default = "one")]
    pub sleepers: usize,
    /// Clear gap between neighbouring sleepers, m.
    #[serde(default)]
    pub sleeper_gap: Real,
    /// Sleepers move in vertical translation only (false: free rigid bodies).
    #[serde(default = "yes")]
    pub vertical_only: bool,
    /// Rails on the sleepers, which then take the load (seed 004); none by default.
    #[serde(default)]
    pub rails: Option<RailsSpec>,
    /// Static load on all sleepers together (rail and sleeper weights beyond
    /// the sleeper's own; on the rails where there are rails, which weigh
    /// themselves), N, held until rest before cycling (seed 003: 2200).
    #[serde(default)]
    pub preload: Real,
    /// Time over which the preload rises from 0 while the sleepers are lowered, s.
    #[serde(default = "default_ramp")]
    pub preload_ramp_time: Real,
    /// Shortest hold of the full preload, s (seed 003: 2 s).
    #[serde(default = "default_hold")]
    pub preload_time: Real,
    /// Longest hold: cycling starts then even if the rest criterion is not met
    /// (the summary says so), s.
    #[serde(default = "default_hold_max")]
    pub preload_max_time: Real,
    /// Speed limit of the sleepers while they are lowered onto the pack, m/s.
    #[serde(default = "default_approach")]
    pub approach_speed: Real,
    /// The cyclic load on all sleepers together, N, compressive positive;
    /// its time starts when cycling starts.
    pub load: LoadFunction,
    /// Keep the preload on while cycling, added to the load: for loads that
    /// leave out the static part (seed 004's pulses start from 0), not for
    /// those that hold it (seed 003's sinusoid starts at B = the preload).
    #[serde(default)]
    pub add_preload: bool,
    /// Cycles to run (periods of a periodic load, axles of a train passage) ...
    #[serde(default)]
    pub cycles: Option<u64>,
    /// ... or the time to run the load for, s (either, not both).
    #[serde(default)]
    pub test_duration: Option<Real>,
    /// Longest settling under gravity before the sleepers are placed, s ...
    #[serde(default = "default_settle")]
    pub settle_time: Real,
    /// ... and the shortest, s; default a twentieth of `settle_time` (seed
    /// 003 settles for 3 s: give both).
    #[serde(default)]
    pub settle_min_time: Option<Real>,
    /// Compact the settled bed first with a plate covering the box, pressed
    /// with this stress (its weight included) until rest and then lifted off
    /// (seed 004 §3.3 compresses every bed with a wall before the sleepers go
    /// in), kPa; none by default. The plate is lowered like the sleepers and
    /// held for at least `preload_time`.
    #[serde(default)]
    pub compaction_stress_kpa: Option<Real>,
    /// The compaction plate's speed limit while it is lowered, m/s.
    #[serde(default = "default_plate_speed")]
    pub compaction_max_velocity: Real,
    /// Longest compaction, s.
    #[serde(default = "default_hold_max")]
    pub compaction_max_time: Real,
    /// Sliding friction between stones while the bed is deposited and
    /// compacted, with cohesion off, so that every shape model starts from a
    /// bed packed as densely as its shape lets it (as a lab bed compacted to
    /// a density). Rolling resistance stays on: in a shape study it stands
    /// in for shape (seed 004 §2.1), and shape acts in the deposition too.
    /// The scenario's laws apply from the moment the sleepers are placed.
    /// Default: the scenario's laws throughout.
    #[serde(default)]
    pub preparation_friction: Option<Real>,
    /// Rest: stones' kinetic energy below this fraction of its peak ...
    #[serde(default = "default_rest")]
    pub rest_kinetic_ratio: Real,
    /// ... and every sleeper slower than this, m/s.
    #[serde(default = "default_rest_velocity")]
    pub rest_velocity: Real,
}

fn default_side() -> Real {
    0.25
}
fn default_height() -> Real {
    0.3
}
fn default_sleeper_density() -> Real {
    2400.0
}
fn one() -> usize {
    1
}
fn yes() -> bool {
    true
}
fn default_ramp() -> Real {
    0.05
}
fn default_hold() -> Real {
    0.1
}
fn default_hold_max() -> Real {
    1.0
}
fn default_approach() -> Real {
    0.05
}
fn default_plate_speed() -> Real {
    0.2
}
fn default_settle() -> Real {
    0.5
}
fn default_rest() -> Real {
    1e-3
}
fn default_rest_velocity() -> Real {
    1e-3
}

impl CyclicBoxSpec {
    /// Geometry and loading that cannot work, with the key and value.
    pub fn check(&self, file: &Path) -> InputResult<()> {
        let fail = |key: &str, message: String| Err(InputError::new(file, format!("rig.{key}"), message));
        for (key, value) in [
            ("length", self.length),
            ("width", self.width),
            ("height", self.height),
            ("sleeper_density", self.sleeper_density),
            ("preload_ramp_time", self.preload_ramp_time),
            ("preload_time", self.preload_time),
            ("preload_max_time", self.preload_max_time),
            ("approach_speed", self.approach_speed),
            ("settle_time", self.settle_time),
            ("compaction_max_velocity", self.compaction_max_velocity),
            ("compaction_max_time", self.compaction_max_time),
            ("rest_kinetic_ratio", self.rest_kinetic_ratio),
            ("rest_velocity", self.rest_velocity),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return fail(key, format!("is {value}; allowed: a finite value > 0"));
            }
        }
        for (axis, size) in ["x", "y", "z"].iter().zip(self.sleeper_size) {
            if !(size > 0.0 && size.is_finite()) {
                return fail(
                    "sleeper_size",
                    format!("is {:?} ({axis} = {size}); allowed: three finite sizes > 0, m", self.sleeper_size),
                );
            }
        }
        if let Some(mu) = self.preparation_friction
            && !(mu >= 0.0 && mu.is_finite())
        {
            return fail("preparation_friction", format!("is {mu}; allowed: a finite value >= 0"));
        }
        if let Some(stress) = self.compaction_stress_kpa
            && !(stress > 0.0 && stress.is_finite())
        {
            return fail("compaction_stress_kpa", format!("is {stress}; allowed: a finite value > 0, kPa"));
        }
        if let Some(min) = self.settle_min_time
            && !(min >= 0.0 && min <= self.settle_time)
        {
            return fail(
                "settle_min_time",
                format!("is {min} s; allowed: 0 <= settle_min_time <= settle_time ({} s)", self.settle_time),
            );
        }
        if self.sleepers == 0 {
            return fail("sleepers", "is 0; allowed: 1 or more".into());
        }
        if !(self.sleeper_gap >= 0.0 && self.sleeper_gap.is_finite()) {
            return fail("sleeper_gap", format!("is {}; allowed: a finite value >= 0, m", self.sleeper_gap));
        }
        let row = self.row_length();
        if row > self.length {
            let what = if self.sleepers == 1 {
                format!("is {:?}: the sleeper is {} m long in x", self.sleeper_size, self.sleeper_size[0])
            } else {
                format!(
                    "is {:?}: {} sleepers with gaps of {} m take {row} m in x",
                    self.sleeper_size, self.sleepers, self.sleeper_gap
                )
            };
            return fail("sleeper_size", format!("{what}; allowed: at most the box length {} m", self.length));
        }
        if self.sleeper_size[1] > self.width {
            return fail(
                "sleeper_size",
                format!(
                    "is {:?}: the sleeper is {} m wide in y; allowed: at most the box width {} m",
                    self.sleeper_size, self.sleeper_size[1], self.width
                ),
            );
        }
        if let Some(rails) = &self.rails {
            rails.check(file, &self.sleeper_row())?;
        }
        if !(self.preload >= 0.0 && self.preload.is_finite()) {
            return fail(
                "preload",
                format!("is {}; allowed: a finite value >= 0, N (compressive positive)", self.preload),
            );
        }
        if self.preload_max_time < self.preload_time {
            return fail(
                "preload_max_time",
                format!("is {} s; allowed: at least preload_time ({} s)", self.preload_max_time, self.preload_time),
            );
        }
        if self.rest_kinetic_ratio >= 1.0 {
            return fail(
                "rest_kinetic_ratio",
                format!("is {}; allowed: 0 < ratio < 1 (e.g. 1e-3)", self.rest_kinetic_ratio),
            );
        }
        self.load.validate(file, "rig.load")?;
        match (self.cycles, self.test_duration) {
            (Some(_), Some(_)) => {
                return fail("cycles", "and test_duration are both given; give one".into());
            }
            (None, None) => {
                return fail("cycles", "is missing; give cycles (a count of load cycles) or test_duration (s)".into());
            }
            (Some(0), None) => return fail("cycles", "is 0; allowed: 1 or more".into()),
            (Some(n), None) => match &self.load {
                LoadFunction::TrainPassage(train) => {
                    let axles = train.axle_loads.len() as u64 * u64::from(train.cars);
                    if n > axles {
                        return fail(
                            "cycles",
                            format!(
                                "is {n}; the train has only {axles} axles ({} per car x {} cars) and a cycle is \
                                 one axle: allowed at most {axles}, or more cars (rig.load.cars)",
                                train.axle_loads.len(),
                                train.cars
                            ),
                        );
                    }
                }
                load if load.period().is_none() => {
                    return fail(
                        "cycles",
                        format!(
                            "is {n}, but this load ({}) has no cycles; give test_duration (s) instead",
                            load_kind(load)
                        ),
                    );
                }
                _ => {}
            },
            (None, Some(d)) => {
                if !(d > 0.0 && d.is_finite()) {
                    return fail("test_duration", format!("is {d}; allowed: a finite value > 0, s"));
                }
            }
        }
        Ok(())
    }

    /// Length of the row of sleepers along x, m.
    pub fn row_length(&self) -> Real {
        self.sleepers as Real * self.sleeper_size[0] + self.sleepers.saturating_sub(1) as Real * self.sleeper_gap
    }

    /// The plan of the sleepers, for the rails.
    pub fn sleeper_row(&self) -> SleeperRow {
        SleeperRow {
            box_length: self.length,
            box_width: self.width,
            sleepers: self.sleepers,
            row_length: self.row_length(),
            sleeper_size: self.sleeper_size,
        }
    }

    /// Checks that need the whole scenario: materials, contact laws, and fill
    /// regions inside the box.
    pub fn check_scenario(&self, loaded: &LoadedScenario) -> InputResult<()> {
        let s = &loaded.scenario;
        let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
        let mut parts = vec![("wall_material", &self.wall_material), ("sleeper_material", &self.sleeper_material)];
        if let Some(rails) = &self.rails {
            parts.push(("rails.material", &rails.material));
        }
        for (key, name) in parts {
            if !names.contains(&name.as_str()) {
                return Err(InputError::new(
                    &loaded.path,
                    format!("rig.{key}"),
                    format!("is '{name}', which is not a material; materials: {}", names.join(", ")),
                ));
            }
            for fill in &s.fills {
                let meets = s.interactions.iter().any(|row| {
                    let [a, b] = &row.materials;
                    (a == name && *b == fill.material) || (b == name && *a == fill.material)
                });
                if !meets {
                    return Err(InputError::new(
                        &loaded.path,
                        format!("rig.{key}"),
                        format!(
                            "is '{name}', but there is no [[interaction]] for materials [\"{}\", \"{name}\"], \
                             which meet in this rig",
                            fill.material
                        ),
                    ));
                }
            }
        }
        for (k, fill) in s.fills.iter().enumerate() {
            let Some([lo, hi]) = fill.region else {
                if s.container.is_none() {
                    return Err(InputError::new(
                        &loaded.path,
                        format!("fill[{k}].region"),
                        "is missing; the cyclic box needs a region inside the box for each fill".to_string(),
                    ));
                }
                continue;
            };
            let inside = lo[0] >= 0.0 && lo[1] >= 0.0 && lo[2] >= 0.0 && hi[0] <= self.length && hi[1] <= self.width;
            if !inside {
                return Err(InputError::new(
                    &loaded.path,
                    format!("fill[{k}].region"),
                    format!(
                        "is {lo:?} .. {hi:?}, which is not inside the box [0, 0, 0] .. [{}, {}, ...] \
                         (rig.length x rig.width; the walls rise to the top of the highest region); \
                         allowed: 0 <= x <= {}, 0 <= y <= {}, z >= 0",
                        self.length, self.width, self.length, self.width
                    ),
                ));
            }
        }
        Ok(())
    }
}

fn load_kind(load: &LoadFunction) -> &'static str {
    match load {
        LoadFunction::Constant { .. } => "constant",
        LoadFunction::Ramp { .. } => "ramp",
        LoadFunction::Sinusoid { .. } => "sinusoid",
        LoadFunction::Haversine { .. } => "haversine",
        LoadFunction::Seed004Pulse { .. } => "seed004_pulse",
        LoadFunction::TrainPassage(_) => "train_passage",
        LoadFunction::Table { .. } => "table",
    }
}
