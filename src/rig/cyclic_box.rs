//! Cyclic sleeper box test (seeds 003, 004): stones settle in a box, one or
//! more sleepers (dynamic rigid cuboids) are lowered onto the pack, a preload
//! is held until the sleepers and stones are at rest, and a cyclic load
//! (`LoadFunction`) then pushes the sleepers down for N cycles while their
//! settlement is recorded.
//!
//! Physics choices:
//! - A sleeper is a rapier dynamic body loaded by the stones' contact forces,
//!   its weight (gravity) and the load function as a downward applied force.
//!   By default it moves in vertical translation only (`vertical_only`):
//!   rapier locks its other axes, as a guided actuator would. Structures do
//!   not touch each other (walls and sleepers meet stones only), so a
//!   sleeper as wide as the box does not rub its walls.
//! - Several sleepers stand in a row along x with `sleeper_gap` between
//!   them (seed 004's three sleepers). Without rails the load is the total
//!   on all sleepers and each takes an equal share, as rail seats under a
//!   flexible rail (the rails' weight belongs in the preload). With
//!   `[rig.rails]` the load goes on rails lying on the sleepers (`Rails`),
//!   which share it by how well the ballast carries each sleeper.
//!   Settlement is the mean of the sleepers'.
//! - Settlement is the sleepers' downward displacement since cycling began,
//!   positive down. The permanent settlement of a cycle is the settlement
//!   at the cycle's last instant of minimum load (within 0.1 % of the load
//!   range): for a sinusoid its end (load back at `min`), for seed 004's
//!   pulses the end of the rest, for a train passage the trough after the
//!   axle. A cycle is `LoadFunction::cycles_at`: one period, or one axle.

use super::parts::{box_walls, cap_downward_speed, cuboid};
use super::preparation::{HeldLaws, Preparation};
use super::rails::{Rails, RailsSpec, SleeperRow};
use super::rest;
use super::{Announced, PlotSpec};
use crate::error::{InputError, InputResult};
use crate::load::LoadFunction;
use crate::math::{Pose, Real, Vec3};
use crate::output::channel::Channel;
use crate::scenario::{BuiltWorld, LoadedScenario};
use crate::sense;
use crate::world::World;
use crate::world::structures::Motion;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Height above the highest sleeper top from which the rails are let
/// fall onto the sleepers, as a fraction of the sleeper height.
const RAIL_DROP: Real = 0.01;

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
    fn sleeper_row(&self) -> SleeperRow {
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
    fn check_scenario(&self, loaded: &LoadedScenario) -> InputResult<()> {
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

/// Serde adapter: the spec as a TOML string (exact for finite floats).
mod spec_as_toml {
    use super::CyclicBoxSpec;
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::Error as _, ser::Error as _};

    pub fn serialize<S: Serializer>(spec: &CyclicBoxSpec, serializer: S) -> Result<S::Ok, S::Error> {
        toml::to_string(spec).map_err(S::Error::custom)?.serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<CyclicBoxSpec, D::Error> {
        let text = String::deserialize(deserializer)?;
        toml::from_str(&text).map_err(D::Error::custom)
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Phase {
    Settle,
    Compact,
    PlaceSleeper,
    Preload,
    Cycle,
    Done,
}

/// One sleeper: its structure and the height of its underside while the
/// body is at the origin.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Sleeper {
    structure: usize,
    bottom: Real,
    /// Centre in plan, m.
    x: Real,
    y: Real,
    /// Height of the body when cycling began, m.
    z0: Real,
}

/// Per-cycle record.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct CycleRecord {
    /// Settlement at the cycle's last instant of minimum load, m.
    permanent: Real,
    /// Largest settlement during the cycle, m.
    peak: Real,
}

/// The rig's state (checkpointed).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CyclicBox {
    /// Kept as TOML text in checkpoints: the load function is an internally
    /// tagged enum, which the checkpoint format (postcard) cannot read back.
    #[serde(with = "spec_as_toml")]
    pub spec: CyclicBoxSpec,
    pub phase: Phase,
    sleepers: Vec<Sleeper>,
    /// The compaction plate (a dynamic body like the sleepers) and its plan area, m^2.
    plate: Option<Sleeper>,
    plate_area: Real,
    /// Bed height when compaction ended (highest stone top), m, and
    /// whether it ended at rest (false: at its longest time).
    compacted_height: Option<Real>,
    compaction_at_rest: Option<bool>,
    /// When each phase began, s.
    phase_times: Vec<(Phase, Real)>,
    /// Time the present phase began (NaN: at the next drive), s.
    phase_start: Real,
    peak_kinetic: Real,
    /// Whether the preload phase ended at rest (false: at its longest hold).
    preload_at_rest: Option<bool>,
    rails: Option<Rails>,
    /// When cycling began (at rest under the preload): the rails' load on
    /// each sleeper and the stones' support of the rails, N.
    seat_loads_at_rest: Vec<Real>,
    stone_support_at_rest: Real,
    /// Highest stone top when the sleepers were placed, m.
    pack_height: Real,
    /// Time cycling began, s.
    cycle_start: Real,
    /// The load applied in the last drive (total), N.
    load_now: Real,
    /// Largest |load| so far, N (scales the minimum-load tolerance).
    load_scale: Real,
    /// Index of the present cycle, its smallest load so far, and the
    /// settlement at its latest instant of (near) minimum load.
    cycle_index: u64,
    cycle_min_load: Real,
    cycle_permanent: Real,
    cycle_peak: Real,
    /// Largest settlement so far, m.
    max_settlement: Real,
    records: Vec<CycleRecord>,
    announced: Announced,
    /// The scenario's laws, held back while preparing with `preparation_friction`.
    pub(super) test_laws: Option<HeldLaws>,
}

impl CyclicBox {
    pub fn new(loaded: &LoadedScenario, built: &mut BuiltWorld, spec: &CyclicBoxSpec) -> InputResult<Self> {
        spec.check(&loaded.path)?;
        spec.check_scenario(loaded)?;
        let wall = built.material(&spec.wall_material).expect("checked material");
        let sleeper_material = built.material(&spec.sleeper_material).expect("checked material");
        let fill_top = loaded.scenario.fills.iter().filter_map(|f| f.region.map(|r| r[1][2])).fold(0.0, Real::max);
        let test_laws = spec.preparation_friction.map(|friction| {
            HeldLaws::hold(loaded, &mut built.world, Preparation::StoneFriction { friction, keep_rolling: true })
        });
        let world = &mut built.world;
        let (l, w) = (spec.length, spec.width);
        let wall_top = spec.height.max(fill_top);
        world.add_structure(
            "box",
            Motion::Fixed,
            Pose::IDENTITY,
            box_walls(Vec3::ZERO, Vec3::new(l, w, wall_top), true),
            wall,
            0.0,
        );
        // Sleepers wait above the deposition region, locked and without
        // contacts, until the stones have settled.
        let [sx, sy, sz] = spec.sleeper_size;
        let first_x = 0.5 * (l - spec.row_length()) + 0.5 * sx;
        let wait = wall_top + 0.1 * sz;
        let mut sleepers = Vec::with_capacity(spec.sleepers);
        for i in 0..spec.sleepers {
            let x = first_x + i as Real * (sx + spec.sleeper_gap);
            let y = 0.5 * w;
            let part = cuboid(Vec3::new(x, y, wait + 0.5 * sz), Vec3::new(0.5 * sx, 0.5 * sy, 0.5 * sz));
            let name = if spec.sleepers == 1 { "sleeper".to_string() } else { format!("sleeper_{i}") };
            let k = world.add_structure(
                &name,
                Motion::Dynamic,
                Pose::IDENTITY,
                vec![part],
                sleeper_material,
                spec.sleeper_density,
            );
            let body = world.structures.body_mut(k);
            body.set_enabled_translations(false, false, false, true);
            body.lock_rotations(true, true);
            world.set_structure_enabled(k, false);
            sleepers.push(Sleeper { structure: k, bottom: wait, x, y, z0: 0.0 });
        }
        // The compaction plate: the box's plan less a small inset, above the
        // sleepers, as heavy as a sleeper-material slab a tenth of the box wide.
        let plate_bottom = wait + 1.2 * sz;
        let inset = 0.002 * l.max(w);
        let plate_area = (l - 2.0 * inset) * (w - 2.0 * inset);
        let plate = spec.compaction_stress_kpa.map(|_| {
            let thickness = 0.1 * l.min(w);
            let part = cuboid(
                Vec3::new(0.5 * l, 0.5 * w, plate_bottom + 0.5 * thickness),
                Vec3::new(0.5 * l - inset, 0.5 * w - inset, 0.5 * thickness),
            );
            let k = world.add_structure(
                "compaction_plate",
                Motion::Dynamic,
                Pose::IDENTITY,
                vec![part],
                wall,
                spec.sleeper_density,
            );
            let body = world.structures.body_mut(k);
            body.set_enabled_translations(false, false, false, true);
            body.lock_rotations(true, true);
            world.set_structure_enabled(k, false);
            Sleeper { structure: k, bottom: plate_bottom, x: 0.5 * l, y: 0.5 * w, z0: 0.0 }
        });
        let rails = spec.rails.as_ref().map(|rails| {
            let material = built.material(&rails.material).expect("checked material");
            let structures: Vec<usize> = sleepers.iter().map(|s| s.structure).collect();
            let above_plate = plate_bottom + 0.1 * l.min(w) + 0.1 * sz;
            Rails::add(&mut built.world, rails, &spec.sleeper_row(), &structures, material, above_plate)
        });
        Ok(CyclicBox {
            spec: spec.clone(),
            phase: Phase::Settle,
            sleepers,
            plate,
            plate_area,
            compacted_height: None,
            compaction_at_rest: None,
            phase_times: Vec::new(),
            phase_start: 0.0,
            peak_kinetic: 0.0,
            preload_at_rest: None,
            rails,
            seat_loads_at_rest: Vec::new(),
            stone_support_at_rest: 0.0,
            pack_height: 0.0,
            cycle_start: 0.0,
            load_now: 0.0,
            load_scale: 0.0,
            cycle_index: 0,
            cycle_min_load: Real::INFINITY,
            cycle_permanent: 0.0,
            cycle_peak: 0.0,
            max_settlement: 0.0,
            records: Vec::new(),
            announced: Announced::default(),
            test_laws,
        })
    }

    /// Takes the loading of `spec` (load, cycles or duration, preload and
    /// rest criteria), keeping the specimen: a what-if run from a prepared
    /// specimen. A new preload re-runs the preload hold before cycling.
    pub fn reconfigure(&mut self, spec: &CyclicBoxSpec) {
        let unstarted = self.phase == Phase::Cycle && self.records.is_empty() && self.max_settlement == 0.0;
        if self.phase == Phase::Cycle && spec.preload != self.spec.preload {
            self.phase = Phase::Preload;
            self.phase_start = Real::NAN;
            self.announced = Announced::default();
        }
        if unstarted || self.phase < Phase::Cycle {
            self.spec.load = spec.load.clone();
        }
        self.spec.preload = spec.preload;
        self.spec.add_preload = spec.add_preload;
        self.spec.cycles = spec.cycles;
        self.spec.test_duration = spec.test_duration;
        self.spec.preload_time = spec.preload_time;
        self.spec.preload_max_time = spec.preload_max_time;
        self.spec.rest_kinetic_ratio = spec.rest_kinetic_ratio;
        self.spec.rest_velocity = spec.rest_velocity;
        // A finished test given more cycles (or time) goes on cycling.
        let more = match (spec.cycles, spec.test_duration) {
            (Some(n), _) => n > self.cycle_index,
            (None, Some(_)) => true,
            (None, None) => false,
        };
        if self.phase == Phase::Done && more {
            self.phase = Phase::Cycle;
        }
    }

    fn sleeper_z(&self, world: &World, k: usize) -> Real {
        world.structures.body(self.sleepers[k].structure).position().translation.z
    }

    /// Mean settlement of the sleepers since cycling began, m, positive down.
    fn settlement(&self, world: &World) -> Real {
        let n = self.sleepers.len() as Real;
        (0..self.sleepers.len()).map(|k| self.sleepers[k].z0 - self.sleeper_z(world, k)).sum::<Real>() / n
    }

    /// Highest stone top, m.
    fn pack_top(world: &World) -> Real {
        let s = &world.stones;
        s.ball_position.iter().zip(&s.ball_radius).map(|(p, r)| p.z + r).fold(0.0, Real::max)
    }

    /// Puts a block (sleeper or plate) of plan `half` (half sizes) just above
    /// the highest stone under it, frees it to move (vertically unless `free`)
    /// and gives it contacts.
    fn lower_block(world: &mut World, block: &Sleeper, half: [Real; 2], free: bool) {
        let s = &world.stones;
        let r_min = s.ball_radius.iter().cloned().fold(Real::INFINITY, Real::min);
        let gap = if r_min.is_finite() { 0.1 * r_min } else { 1e-3 };
        let under = |p: &Vec3, r: Real| (p.x - block.x).abs() < half[0] + r && (p.y - block.y).abs() < half[1] + r;
        let top = s
            .ball_position
            .iter()
            .zip(&s.ball_radius)
            .filter(|(p, r)| under(p, **r))
            .map(|(p, r)| p.z + r)
            .fold(0.0, Real::max);
        let mut pose = *world.structures.body(block.structure).position();
        pose.translation.z = top + gap - block.bottom;
        world.set_structure_pose(block.structure, pose);
        let body = world.structures.body_mut(block.structure);
        body.set_linvel(Vec3::ZERO, true);
        body.set_angvel(Vec3::ZERO, true);
        body.set_enabled_translations(free, free, true, true);
        body.lock_rotations(!free, true);
        world.set_structure_enabled(block.structure, true);
    }

    /// Lowers the compaction plate onto the bed.
    fn lower_plate(&mut self, world: &mut World) {
        let Some(plate) = &self.plate else { return };
        let half = [0.5 * self.spec.length, 0.5 * self.spec.width];
        Self::lower_block(world, plate, half, false);
    }

    /// Presses the plate with `fraction` of the compaction stress (its weight included).
    fn press_plate(&self, world: &mut World, fraction: Real) {
        let (Some(plate), Some(stress)) = (&self.plate, self.spec.compaction_stress_kpa) else { return };
        let weight = world.structures.body(plate.structure).mass() * -world.gravity.z;
        let force = (fraction * 1e3 * stress * self.plate_area - weight).max(0.0);
        world.structures.list[plate.structure].applied_force = Vec3::new(0.0, 0.0, -force);
    }

    /// Takes the compaction plate out of the box: locked, without contacts.
    fn lift_plate(&mut self, world: &mut World) {
        let Some(plate) = &self.plate else { return };
        self.compacted_height = Some(Self::pack_top(world));
        world.structures.list[plate.structure].applied_force = Vec3::ZERO;
        world.set_structure_enabled(plate.structure, false);
        let body = world.structures.body_mut(plate.structure);
        body.set_enabled_translations(false, false, false, true);
        body.set_linvel(Vec3::ZERO, true);
        let mut pose = *body.position();
        pose.translation.z = 0.0;
        world.set_structure_pose(plate.structure, pose);
    }

    /// Puts each sleeper just above the highest stone under it and frees it.
    fn place_sleepers(&mut self, world: &mut World) {
        if let Some(laws) = self.test_laws.take() {
            laws.release(world);
        }
        self.pack_height = Self::pack_top(world);
        let half = [0.5 * self.spec.sleeper_size[0], 0.5 * self.spec.sleeper_size[1]];
        for sleeper in &self.sleepers {
            Self::lower_block(world, sleeper, half, !self.spec.vertical_only);
        }
        if let Some(rails) = &self.rails {
            let bottoms: Vec<Real> = self.sleepers.iter().map(|s| s.bottom).collect();
            let height = self.spec.sleeper_size[2];
            rails.place(world, &bottoms, height, RAIL_DROP * height);
        }
    }

    /// Applies `total` (N, downward) to the rails, or split equally over the
    /// sleepers where there are none.
    fn push(&mut self, world: &mut World, total: Real) {
        self.load_now = total;
        if let Some(rails) = &self.rails {
            rails.push(world, total);
            return;
        }
        let share = total / self.sleepers.len() as Real;
        for sleeper in &self.sleepers {
            world.structures.list[sleeper.structure].applied_force = Vec3::new(0.0, 0.0, -share);
        }
    }

    /// Stones, sleepers and rails at rest, the preload held for
    /// `preload_time` (`elapsed`: time in the phase).
    fn at_rest(&self, world: &World, energy: Real, elapsed: Real) -> bool {
        let ratio = self.spec.rest_kinetic_ratio;
        let quiet = rest::at_rest(energy, self.peak_kinetic, ratio, elapsed, self.spec.preload_time);
        let still = self
            .sleepers
            .iter()
            .all(|s| world.structures.body(s.structure).linvel().length() < self.spec.rest_velocity);
        let rails_still = self.rails.as_ref().is_none_or(|r| r.still(world, self.spec.rest_velocity));
        quiet && still && rails_still
    }

    fn start_cycling(&mut self, world: &World, rested: bool) {
        self.phase = Phase::Cycle;
        self.phase_start = world.time;
        self.cycle_start = world.time;
        self.preload_at_rest = Some(rested);
        if let Some(rails) = &self.rails {
            self.seat_loads_at_rest = rails.seat_loads(world);
            self.stone_support_at_rest = rails.stone_support(world);
        }
        for k in 0..self.sleepers.len() {
            self.sleepers[k].z0 = self.sleeper_z(world, k);
        }
    }

    /// Cycles of the load at time `t`.
    fn cycles_at(&self, t: Real) -> Real {
        self.spec.load.cycles_at(t - self.cycle_start)
    }

    pub fn drive(&mut self, world: &mut World) {
        let before = self.phase;
        self.step_phase(world);
        if self.phase != before {
            self.phase_times.push((self.phase, world.time));
        }
    }

    fn step_phase(&mut self, world: &mut World) {
        let energy = world.stones.kinetic_energy();
        self.peak_kinetic = self.peak_kinetic.max(energy);
        if self.phase_start.is_nan() {
            self.phase_start = world.time;
        }
        let elapsed = world.time - self.phase_start;
        match self.phase {
            Phase::Settle => {
                let shortest = self.spec.settle_min_time.unwrap_or(0.05 * self.spec.settle_time);
                let settled = rest::at_rest(energy, self.peak_kinetic, self.spec.rest_kinetic_ratio, elapsed, shortest);
                if settled || elapsed >= self.spec.settle_time {
                    self.phase_start = world.time;
                    if self.plate.is_some() {
                        self.phase = Phase::Compact;
                        self.lower_plate(world);
                    } else {
                        self.phase = Phase::PlaceSleeper;
                        self.place_sleepers(world);
                        self.push(world, 0.0);
                    }
                }
            }
            Phase::Compact => {
                let Some(plate) = self.plate.clone() else { return };
                let ramp = (elapsed / self.spec.preload_ramp_time).min(1.0);
                self.press_plate(world, ramp);
                if ramp < 1.0 {
                    cap_downward_speed(world, plate.structure, self.spec.compaction_max_velocity);
                }
                let still = world.structures.body(plate.structure).linvel().length() < self.spec.rest_velocity;
                let shortest = self.spec.preload_ramp_time + self.spec.preload_time;
                let quiet = rest::at_rest(energy, self.peak_kinetic, self.spec.rest_kinetic_ratio, elapsed, shortest);
                let touching = world.structures.list[plate.structure].contact_force.z > 0.0;
                let rested = quiet && touching && still;
                if rested || elapsed >= self.spec.compaction_max_time {
                    self.compaction_at_rest = Some(rested);
                    self.lift_plate(world);
                    self.phase = Phase::PlaceSleeper;
                    self.phase_start = world.time;
                    self.place_sleepers(world);
                    self.push(world, 0.0);
                }
            }
            Phase::PlaceSleeper => {
                let ramp = (elapsed / self.spec.preload_ramp_time).min(1.0);
                self.push(world, ramp * self.spec.preload);
                let mut touching = true;
                for sleeper in &self.sleepers {
                    touching &= world.structures.list[sleeper.structure].contact_force.z > 0.0;
                    cap_downward_speed(world, sleeper.structure, self.spec.approach_speed);
                }
                if let Some(rails) = &self.rails {
                    rails.cap_speed(world, self.spec.approach_speed);
                }
                // A sleeper with nothing under it would sink for ever (it does
                // not meet the floor): move on, and the summary says the
                // preload was not held to rest.
                if (ramp >= 1.0 && touching) || elapsed >= self.spec.preload_max_time {
                    self.phase = Phase::Preload;
                    self.phase_start = world.time;
                }
            }
            Phase::Preload => {
                self.push(world, self.spec.preload);
                let rested = self.at_rest(world, energy, elapsed);
                if rested || elapsed >= self.spec.preload_max_time {
                    self.start_cycling(world, rested);
                    let load = self.spec.load.value(0.0) + if self.spec.add_preload { self.spec.preload } else { 0.0 };
                    self.push(world, load);
                }
            }
            Phase::Cycle => {
                let t = world.time - self.cycle_start;
                let load = self.spec.load.value(t) + if self.spec.add_preload { self.spec.preload } else { 0.0 };
                self.push(world, load);
                self.track(world, t, load);
                let over = match (self.spec.cycles, self.spec.test_duration) {
                    (Some(n), _) => self.cycle_index >= n,
                    (None, Some(d)) => t >= d - 0.5 * world.dt,
                    (None, None) => true,
                };
                if over {
                    self.phase = Phase::Done;
                }
            }
            Phase::Done => {}
        }
    }

    /// Per-cycle bookkeeping at test time `t` under `load`.
    fn track(&mut self, world: &World, t: Real, load: Real) {
        let settlement = self.settlement(world);
        self.max_settlement = self.max_settlement.max(settlement);
        self.load_scale = self.load_scale.max(load.abs());
        let cycle = self.spec.load.cycles_at(t).floor().max(0.0) as u64;
        while self.cycle_index < cycle {
            // The cycle just ended (several at once only if a step spans them).
            self.records.push(CycleRecord { permanent: self.cycle_permanent, peak: self.cycle_peak });
            self.cycle_index += 1;
            self.cycle_min_load = Real::INFINITY;
            self.cycle_peak = settlement;
        }
        self.cycle_peak = self.cycle_peak.max(settlement);
        let tolerance = 1e-3 * self.load_scale;
        if load <= self.cycle_min_load + tolerance {
            self.cycle_min_load = self.cycle_min_load.min(load);
            self.cycle_permanent = settlement;
        }
    }

    /// True once, when the preload has been held to rest and cycling starts.
    pub fn specimen_ready(&mut self) -> bool {
        self.announced.first_time(self.phase >= Phase::Cycle)
    }

    pub fn channels(&self) -> Vec<Channel> {
        vec![
            Channel::dimensionless("cycle"),
            Channel::new("load", "kN"),
            Channel::new("settlement", "mm"),
            Channel::new("permanent_settlement", "mm"),
            Channel::new("max_settlement", "mm"),
            Channel::new("sleeper_reaction", "kN"),
            Channel::new("sleeper_velocity", "mm_s"),
            Channel::dimensionless("coordination_number"),
        ]
    }

    /// A row while cycling; None before.
    pub fn sample(&mut self, world: &World) -> Option<Vec<Real>> {
        if self.phase < Phase::Cycle {
            return None;
        }
        let n = self.sleepers.len() as Real;
        let reaction: Real = self.sleepers.iter().map(|s| world.structures.list[s.structure].contact_force.z).sum();
        let velocity: Real =
            self.sleepers.iter().map(|s| world.structures.body(s.structure).linvel().z).sum::<Real>() / n;
        let permanent = self.records.last().map_or(0.0, |r| r.permanent);
        let c = sense::contact_stats(world);
        Some(vec![
            self.cycles_at(world.time),
            1e-3 * self.load_now,
            1e3 * self.settlement(world),
            1e3 * permanent,
            1e3 * self.max_settlement,
            1e-3 * reaction,
            -1e3 * velocity,
            c.coordination,
        ])
    }

    pub fn done(&self, _world: &World) -> bool {
        self.phase == Phase::Done
    }

    pub fn summary(&self, world: &World) -> serde_json::Value {
        let mm = |m: Real| 1e3 * m;
        let kn = |forces: &[Real]| forces.iter().map(|f| 1e-3 * f).collect::<Vec<_>>();
        let permanent: Vec<Real> = self.records.iter().map(|r| mm(r.permanent)).collect();
        let peaks: Vec<Real> = self.records.iter().map(|r| mm(r.peak)).collect();
        let n = permanent.len();
        let at_cycle: serde_json::Map<String, serde_json::Value> = [1usize, 10, 100, 1000]
            .iter()
            .filter(|&&c| c <= n)
            .map(|&c| (c.to_string(), serde_json::json!(permanent[c - 1])))
            .collect();
        // Mean rate over the first and the last tenth of the cycles, mm/cycle.
        let tenth = n.div_ceil(10).max(1);
        let first_rate = (n >= tenth).then(|| permanent[tenth - 1] / tenth as Real);
        let last_rate = (n > tenth).then(|| (permanent[n - 1] - permanent[n - 1 - tenth]) / tenth as Real);
        let cycling = self.phase >= Phase::Cycle;
        let per_sleeper: Vec<Real> = (0..self.sleepers.len())
            .map(|k| if cycling { mm(self.sleepers[k].z0 - self.sleeper_z(world, k)) } else { 0.0 })
            .collect();
        let sleeper_mass: Real = self.sleepers.iter().map(|s| world.structures.body(s.structure).mass()).sum::<Real>();
        let stone_volume: Real = (0..world.stones.len()).map(|b| world.solid_volume(b)).sum();
        let stone_mass: Real = world.stones.mass.iter().sum();
        serde_json::json!({
            "phase": format!("{:?}", self.phase),
            "stones": world.stones.len(),
            "stone_volume_m3": stone_volume,
            "stone_mass_kg": stone_mass,
            "pack_height_m": self.pack_height,
            "compaction_stress_kPa": self.spec.compaction_stress_kpa,
            "preparation_friction": self.spec.preparation_friction,
            "compacted_height_m": self.compacted_height,
            "compaction_at_rest": self.compaction_at_rest,
            "phase_start_times_s": self.phase_times.iter().map(|(p, t)| (format!("{p:?}"), serde_json::json!(*t))).collect::<serde_json::Map<_, _>>(),
            "sleepers": self.sleepers.len(),
            "sleeper_mass_kg": sleeper_mass,
            "rails": self.spec.rails.as_ref().map_or(0, |r| r.count),
            "rail_mass_kg": self.rails.as_ref().map(|r| r.mass(world)),
            "rail_load_per_sleeper_kN": self.rails.as_ref().map(|r| kn(&r.seat_loads(world))),
            "stone_support_of_rails_kN": self.rails.as_ref().map(|r| 1e-3 * r.stone_support(world)),
            "rail_load_per_sleeper_at_rest_kN": self.rails.as_ref().map(|_| kn(&self.seat_loads_at_rest)),
            "stone_support_of_rails_at_rest_kN": self.rails.as_ref().map(|_| 1e-3 * self.stone_support_at_rest),
            "preload_N": self.spec.preload,
            "preload_at_rest": self.preload_at_rest,
            "cycles_completed": n,
            "cycle": if cycling { self.cycles_at(world.time) } else { 0.0 },
            "settlement_mm": if cycling { mm(self.settlement(world)) } else { 0.0 },
            "max_settlement_mm": mm(self.max_settlement),
            "permanent_settlement_mm": permanent.last().copied().unwrap_or(0.0),
            "permanent_settlement_at_cycle_mm": at_cycle,
            "permanent_settlement_per_cycle_mm": permanent,
            "peak_settlement_per_cycle_mm": peaks,
            "mean_rate_first_tenth_mm_per_cycle": first_rate,
            "mean_rate_last_tenth_mm_per_cycle": last_rate,
            "settlement_per_sleeper_mm": per_sleeper,
            "broken_bonds": world.broken_bonds(),
        })
    }

    pub fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec {
                file: "settlement.svg".into(),
                title: "Sleeper settlement".into(),
                x: "cycle".into(),
                y: vec!["settlement_mm".into(), "permanent_settlement_mm".into()],
            },
            PlotSpec {
                file: "load.svg".into(),
                title: "Load on the sleepers and the stones' reaction".into(),
                x: "time_s".into(),
                y: vec!["load_kN".into(), "sleeper_reaction_kN".into()],
            },
        ]
    }
}
