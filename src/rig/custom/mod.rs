//! `[rig] kind = "custom"`: a rig written as data. Its keys are inline in
//! the scenario's `[rig]`, or in a rig file shared between scenarios
//! (`file = "rigs/direct_shear_box.toml"`, its path relative to the
//! scenario) with `[rig.parameters]` overriding the file's `[parameters]`
//! (`--set rig.parameters.normal_stress_kpa=200`). The file is read into
//! the scenario as it loads ([`source`]), so checkpoints and the run
//! cache's key hold the whole rig. Every table refuses unknown keys; every
//! error names the rig's file and key, before anything is written.
//!
//! - `[parameters]`: numbers. Any number of the rig may be a string
//!   expression of them: `"$length * 0.5 + $gap"`, with `min`, `max`,
//!   `atan2`, `sqrt`, `degrees` ([`expr`]).
//! - `[[part]]`: `name`, `material` (the scenario's), `motion = "fixed" |
//!   "kinematic" | "dynamic"` (mass and inertia from the shapes and
//!   `density`, default the material's), `position`, `rotation` (degrees
//!   about x, y, z), `enabled`, `locked_axes = ["y", "rx", ...]`, and
//!   `shapes`: `{ kind = "box", centre, half | size, rotation }`,
//!   `{ kind = "open_box", lo, hi, floor, thickness }` (the built-in
//!   boxes' walls), `{ kind = "cylinder", centre, radius, height, axis,
//!   open, thickness, segments }`, `{ kind = "plane", point, normal }`,
//!   `{ kind = "stl", path, units, scale, position, rotation }` (refused
//!   unless watertight).
//! - `[[joint]]`: `kind = "prismatic" | "revolute" | "fixed"`, `between =
//!   [part or "ground", part]`, `axis`, `anchor`, `limits` (m or degrees).
//! - `[[drive]]`: `name`, `parts` (moving together), `along = [x, y, z]`
//!   or `about = [x, y, z]`, and one of `velocity`, `displacement`,
//!   `force`, `moment` (load functions of the stage's time, `crate::load`;
//!   a `velocity` on a dynamic part drives that one degree of freedom)
//!   or `servo = { probe, target, max_velocity }` (PFC's adaptive gain,
//!   the built-in rigs' [`crate::rig::parts::PlateServo`]).
//! - `[[stage]]`, in order: `name`, `drives`, start actions (`enable`,
//!   `disable`, `remove`, `lock`, `place_on_stones`, `preparation_friction`
//!   and `preparation_friction_on` on the first, `test_laws`,
//!   `save_specimen`, `zero`), `begin_at_row` (it begins at the next row),
//!   `sample` (rows go to series.csv in sampled stages), and `end`: `{ time = s }`,
//!   `{ at_rest = { ratio, after } }`, `{ probe = { name, above | below |
//!   within = { target, tolerance }, for } }`, `{ cycles = { drive, count } }`,
//!   `{ displacement = { probe, reach } }`, `{ any = [...] }`, `{ all = [...] }`,
//!   or `"duration"` (the last stage only). The run is over when the last
//!   stage ends; its servos keep holding until the run stops.
//! - `[[probe]]`: channels of series.csv, `name`, `kind` (`force`,
//!   `moment`, `displacement`, `rotation`, `velocity`, `stress`, `gap`,
//!   `cycle`, `time`, `parameter`, in a region: `porosity`,
//!   `coordination_number`, `region_stress`, [`regions`], and from other
//!   probes: `formula`, `prism_volume`, [`derived`]), `unit`,
//!   `absolute`, `mean_since_last_row` ([`means`]). Values, targets and
//!   thresholds are SI inside the rig.
//! - `[[reduction]]`: summary.json's headline numbers from the rows
//!   ([`reductions`]).
//! - `[compare]`: the comparison as data ([`compare`]); `[preview]`: the
//!   container and the specimen-size rules `ballast preview` checks.
//!
//! summary.json holds each probe's last value and its value as each stage
//! ended, the time each stage ended, the stage the run stopped in and each
//! reduction. Stress servos hold targets > 0 and periodic loads span at
//! least 20 steps ([`load_checks`]).

pub mod compare;
mod derived;
mod drives;
pub mod expr;
mod joints;
mod load_checks;
mod means;
pub mod membranes;
mod parts;
mod probes;
mod reductions;
mod regions;
pub mod source;
pub mod spec;
mod stages;

use super::contract::RigContract;
use super::preparation::{HeldLaws, Preparation};
use super::{Announced, PlotSpec};
use crate::compare::rig::Comparable;
use crate::error::{InputError, InputResult};
use crate::math::{Real, Vec3};
use crate::output::channel::Channel;
use crate::preview::{Container, Drive, DriveKind, Layout, SizeRule, checks};
use crate::scenario::{BuiltWorld, LoadedScenario};
use crate::world::World;
use drives::DriveState;
use serde::{Deserialize, Serialize};
use spec::{Checker, CustomSpec, End, FrictionOn, ProbeKind};
use std::path::PathBuf;

/// The custom rig's state (checkpointed).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Custom {
    /// As TOML text in checkpoints: load functions are internally tagged
    /// enums, which postcard cannot read back.
    #[serde(with = "spec_as_toml")]
    spec: CustomSpec,
    /// Each part's structure.
    structures: Vec<usize>,
    /// The present stage; `spec.stages.len()` once the last has ended.
    stage: usize,
    stage_start: Real,
    peak_kinetic: Real,
    /// The present stage's held-time counters (`stages::counters`).
    held: Vec<Real>,
    /// Each probe's zero.
    zero: Vec<Real>,
    drives: Vec<DriveState>,
    /// When each stage ended, s.
    ended: Vec<Real>,
    /// Whether the present stage has driven a step yet.
    started: bool,
    announced: Announced,
    test_laws: Option<HeldLaws>,
    /// Where the present stage is in beginning (`begin_at_row`).
    begin: Begin,
    /// Sums of the `mean_since_last_row` probes since the last row.
    means: means::RowMeans,
    /// The rows sampled while a stage ran (time, then each probe in its
    /// unit), kept for the `[[reduction]]`s when the rig has any.
    rows: Vec<Vec<Real>>,
    /// Each probe's value (its unit) as each stage ended: summary.json's
    /// `stage_end_probes` (the consolidated state before the deviator).
    #[serde(default)]
    stage_end_probes: Vec<Vec<Real>>,
}

/// A `begin_at_row` stage begins at the first row after its predecessor
/// ended: the row reads its zeros (so zeroed probes start the curve at 0)
/// and its clock, and its other start actions run in the drive that
/// follows, on the same state (the runner samples, then drives, then steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
enum Begin {
    Begun,
    AtRow,
    ActionsNext,
}

mod spec_as_toml {
    use super::CustomSpec;
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::Error as _, ser::Error as _};

    pub fn serialize<S: Serializer>(spec: &CustomSpec, serializer: S) -> Result<S::Ok, S::Error> {
        toml::to_string(spec).map_err(S::Error::custom)?.serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<CustomSpec, D::Error> {
        let text = String::deserialize(deserializer)?;
        toml::from_str(&text).map_err(D::Error::custom)
    }
}

/// The file that holds the rig's keys, for messages.
fn file_of(spec: &CustomSpec, loaded: &LoadedScenario) -> PathBuf {
    source::rig_file(&loaded.path, spec.from.as_deref())
}

/// Keys inline in a scenario are under `rig.`; a rig file's are its own.
fn in_scenario<T>(spec: &CustomSpec, result: InputResult<T>) -> InputResult<T> {
    result.map_err(|mut e| {
        if spec.from.is_none() && !e.location.starts_with("rig") && !e.location.starts_with("simulation.") {
            e.location = format!("rig.{}", e.location);
        }
        e
    })
}

impl Custom {
    fn stage_end_summary(&self) -> serde_json::Value {
        let stages = self.spec.stages.iter().zip(&self.stage_end_probes).map(|(stage, values)| {
            let probes: serde_json::Map<String, serde_json::Value> =
                self.spec.probes.iter().zip(values).map(|(p, v)| (probes::channel(p).column(), (*v).into())).collect();
            (stage.name.clone(), serde_json::Value::Object(probes))
        });
        serde_json::Value::Object(stages.collect())
    }

    fn part_index(&self, name: &str) -> usize {
        self.spec.parts.iter().position(|p| p.name == name).expect("checked part name")
    }

    fn structure(&self, name: &str) -> usize {
        self.structures[self.part_index(name)]
    }

    fn drive_structures(&self, k: usize) -> Vec<usize> {
        self.spec.drives[k].parts.iter().map(|p| self.structure(p)).collect()
    }

    fn drive_index(&self, name: &str) -> usize {
        self.spec.drives.iter().position(|d| d.name == name).expect("checked drive name")
    }

    /// The drives of stage `stage` (the last stage's servos after it has
    /// ended; none while a `begin_at_row` stage waits for its row).
    fn active_drives(&self) -> Vec<usize> {
        if self.begin == Begin::AtRow {
            return Vec::new();
        }
        match self.spec.stages.get(self.stage) {
            Some(stage) => stage.drives.iter().map(|d| self.drive_index(d)).collect(),
            None => self.spec.stages.last().map_or(Vec::new(), |last| {
                last.drives
                    .iter()
                    .map(|d| self.drive_index(d))
                    .filter(|&k| self.spec.drives[k].servo.is_some())
                    .collect()
            }),
        }
    }

    fn raw(&self, world: &World, k: usize) -> Real {
        // Once the run is over, the time and cycle probes read the last
        // stage at its end (the sample the runner stops at), not zero.
        let active = match self.spec.stages.get(self.stage) {
            Some(_) => self.active_drives(),
            None => self
                .spec
                .stages
                .last()
                .map_or(Vec::new(), |last| last.drives.iter().map(|d| self.drive_index(d)).collect()),
        };
        let is_active = |name: &str| active.iter().any(|&d| self.spec.drives[d].name == name);
        let named = |name: &str| self.probe_named(world, name);
        let cx = probes::Context {
            spec: &self.spec,
            structures: &self.structures,
            stage_time: world.time - self.stage_start,
            drive_active: &is_active,
            probe: &named,
        };
        probes::raw(&self.spec.probes[k], world, &cx)
    }

    /// Probe `k`'s value, SI.
    fn probe(&self, world: &World, k: usize) -> Real {
        probes::value(&self.spec.probes[k], self.raw(world, k), self.zero[k])
    }

    fn probe_named(&self, world: &World, name: &str) -> Real {
        let k = self.spec.probes.iter().position(|p| p.name == name).expect("checked probe name");
        self.probe(world, k)
    }

    /// Stage `self.stage` begins: its start actions.
    fn begin_stage(&mut self, world: &mut World) {
        // After the last stage the clock keeps that stage's start, so the
        // time and cycle probes read it at its end.
        if self.stage < self.spec.stages.len() {
            self.start_clock(world.time);
        }
        self.act(world);
        self.zero_probes(world);
        self.begin_drives(world);
    }

    fn start_clock(&mut self, time: Real) {
        self.stage_start = time;
        self.started = false;
        self.means.clear();
        self.held =
            vec![0.0; self.spec.stages.get(self.stage).and_then(|s| s.end.as_ref()).map_or(0, stages::counters)];
    }

    /// The start actions that change the world.
    fn act(&mut self, world: &mut World) {
        let Some(stage) = self.spec.stages.get(self.stage).cloned() else { return };
        for name in &stage.enable {
            world.set_structure_enabled(self.structure(name), true);
        }
        for name in stage.disable.iter().chain(&stage.remove) {
            world.set_structure_enabled(self.structure(name), false);
        }
        for lock in &stage.lock {
            world.structures.body_mut(self.structure(&lock.part)).set_locked_axes(parts::locked(&lock.axes), true);
        }
        if let Some(place) = &stage.place_on_stones {
            self.place_on_stones(world, self.structure(&place.part), place.underside);
        }
        if stage.test_laws
            && let Some(laws) = self.test_laws.take()
        {
            laws.release(world);
        }
    }

    fn zero_probes(&mut self, world: &World) {
        let Some(stage) = self.spec.stages.get(self.stage) else { return };
        for name in stage.zero.clone() {
            let k = self.spec.probes.iter().position(|p| p.name == name).expect("checked probe name");
            self.zero[k] = 0.0;
            self.zero[k] = self.raw(world, k);
        }
    }

    fn begin_drives(&mut self, world: &World) {
        let Some(stage) = self.spec.stages.get(self.stage) else { return };
        for name in stage.drives.clone() {
            let k = self.drive_index(&name);
            let structures = self.drive_structures(k);
            let drive = self.spec.drives[k].clone();
            self.drives[k].begin(world, &drive, &structures);
        }
    }

    /// Puts the part's lowest point 1 mm above the highest stone (the
    /// direct shear's plate, lowered before its servo presses).
    fn place_on_stones(&self, world: &mut World, structure: usize, underside: Option<Real>) {
        let top = world.stones.highest_top().map_or(0.0, |t| t.max(0.0));
        let st = &world.structures.list[structure];
        let surfaces = &world.structures.surfaces[st.first_surface..st.first_surface + st.surface_count];
        let body = world.structures.body(structure).position().translation.z;
        // The underside's height while the body is at z = 0: as given, or
        // from the colliders' bounds.
        let bottom = underside.unwrap_or_else(|| {
            surfaces
                .iter()
                .map(|surface| world.structures.physics.colliders[surface.collider].compute_aabb().mins.z)
                .fold(Real::INFINITY, Real::min)
                - body
        });
        let mut pose = *world.structures.body(structure).position();
        pose.translation.z = top + 1e-3 - bottom;
        world.set_structure_pose(structure, pose);
    }

    fn end_stage(&mut self, world: &mut World) {
        let leaving: Vec<usize> = self.active_drives();
        self.ended.push(world.time);
        let values = (0..self.spec.probes.len()).map(|k| probes::factor(&self.spec.probes[k]) * self.probe(world, k));
        self.stage_end_probes.push(values.collect());
        self.stage += 1;
        self.begin = match self.spec.stages.get(self.stage) {
            Some(next) if next.begin_at_row => Begin::AtRow,
            _ => Begin::Begun,
        };
        let staying = self.active_drives();
        for k in leaving.into_iter().filter(|k| !staying.contains(k)) {
            let structures = self.drive_structures(k);
            self.drives[k].stop(world, &self.spec.drives[k], &structures);
        }
        if self.begin == Begin::Begun {
            self.begin_stage(world);
        }
    }

    fn sampled(&self) -> bool {
        let n = self.spec.stages.len();
        self.spec.stages[self.stage.min(n - 1)].sample
    }

    /// Each drive's declared travel for the preview: a prescribed motion
    /// over its stage as far as its end says (a displacement reached, or
    /// the load function over the stage's time).
    fn travel(&self, k: usize) -> Option<Real> {
        let drive = &self.spec.drives[k];
        let stage = self.spec.stages.iter().find(|s| s.drives.contains(&drive.name))?;
        fn reach(end: &End) -> Option<Real> {
            match end {
                End::Displacement(d) => Some(d.reach.abs()),
                End::Any(list) | End::All(list) => list.iter().find_map(reach),
                _ => None,
            }
        }
        fn time(end: &End) -> Option<Real> {
            match end {
                End::Time(t) => Some(*t),
                End::Any(list) | End::All(list) => list.iter().find_map(time),
                _ => None,
            }
        }
        let end = stage.end.as_ref()?;
        if let Some(r) = reach(end) {
            let sign = drive.velocity.as_ref().map_or(1.0, |v| v.value(0.0).signum());
            return Some(sign * r);
        }
        let t = time(end)?;
        if let Some(u) = &drive.displacement {
            return Some(u.value(t));
        }
        let v = drive.velocity.as_ref()?;
        let n = 200;
        let h = t / n as Real;
        Some((0..n).map(|i| 0.5 * h * (v.value(i as Real * h) + v.value((i + 1) as Real * h))).sum())
    }
}

impl RigContract for Custom {
    type Spec = CustomSpec;

    fn check(spec: &CustomSpec, loaded: &LoadedScenario) -> InputResult<()> {
        let file = file_of(spec, loaded);
        in_scenario(spec, Checker { file: &file, spec }.check())?;
        if let Some(c) = &spec.compare {
            in_scenario(spec, c.check(&file, spec))?;
        }
        Ok(())
    }

    fn new(loaded: &LoadedScenario, built: &mut BuiltWorld, spec: &CustomSpec) -> InputResult<Self> {
        in_scenario(spec, Custom::build(loaded, built, spec))
    }

    /// The container of `[preview]`, every drive of the rig, and its size rules.
    fn layout(&self, _world: &World) -> Layout {
        let preview = self.spec.preview.as_ref();
        let drives = (0..self.spec.drives.len())
            .filter_map(|k| {
                let drive = &self.spec.drives[k];
                let d = Vec3::from_array(drive.along.or(drive.about)?).normalize();
                let kind = if drive.servo.is_some() {
                    DriveKind::Servo { direction: d }
                } else if drive.force.is_some() {
                    let sign = drive.force.as_ref().map_or(1.0, |f| f.value(0.0).signum());
                    DriveKind::Load { direction: if sign < 0.0 { -d } else { d } }
                } else if drive.about.is_none() {
                    DriveKind::Prescribed { travel: d * self.travel(k)? }
                } else {
                    return None;
                };
                Some(Drive { name: drive.name.clone(), structures: self.drive_structures(k), kind })
            })
            .collect();
        Layout {
            container: preview.and_then(|p| p.container).map(|[lo, hi]| Container {
                name: "container",
                lo: Vec3::from_array(lo),
                hi: Vec3::from_array(hi),
            }),
            drives: Some(drives),
            size_rules: preview
                .map(|p| {
                    p.size_rules
                        .iter()
                        .map(|r| SizeRule {
                            dimension: compare::interned(&r.dimension),
                            size: r.size,
                            factor: r.factor,
                            source: compare::interned(&r.source),
                        })
                        .collect()
                })
                .unwrap_or_default(),
        }
    }

    /// Takes the new scenario's rig as it is, keeping the specimen and the
    /// stage reached (a what-if from a prepared specimen): its parameters,
    /// drives and stage ends. A specimen saved for other servo targets
    /// (another normal stress) runs the stage before again first, as the
    /// built-in direct shear re-compacts.
    fn reconfigure(&mut self, spec: &CustomSpec) {
        let same_shape = spec.parts.len() == self.spec.parts.len()
            && spec.drives.len() == self.spec.drives.len()
            && spec.probes.len() == self.spec.probes.len()
            && spec.stages.len() == self.spec.stages.len();
        if !same_shape {
            return;
        }
        let target = |d: &spec::DriveSpec| d.servo.as_ref().map(|s| s.target.clone());
        let retargeted = self.spec.drives.iter().zip(&spec.drives).any(|(a, b)| target(a) != target(b));
        let saved = self.spec.stages.iter().position(|s| s.save_specimen);
        if retargeted && !self.started && self.stage > 0 && saved == Some(self.stage) {
            self.stage -= 1;
            self.ended.pop();
            self.held = vec![0.0; spec.stages[self.stage].end.as_ref().map_or(0, stages::counters)];
        }
        for (state, drive) in self.drives.iter_mut().zip(&spec.drives) {
            if let (Some(servo), Some(s)) = (state.servo.as_mut(), &drive.servo) {
                servo.servo.max_velocity = s.max_velocity;
            }
        }
        self.spec = spec.clone();
    }

    fn resume_preparation(&mut self, loaded: &LoadedScenario, world: &mut World) {
        if let Some(held) = self.test_laws.as_mut() {
            held.resume(loaded, world);
        }
    }

    fn specimen_ready(&mut self) -> bool {
        let saved = self.spec.stages.iter().position(|s| s.save_specimen);
        self.announced.first_time(saved.is_some_and(|k| self.stage >= k))
    }

    fn channels(&self) -> Vec<Channel> {
        self.spec.probes.iter().map(probes::channel).collect()
    }

    fn drive(&mut self, world: &mut World) {
        self.started = true;
        match self.begin {
            Begin::AtRow => {
                self.peak_kinetic = self.peak_kinetic.max(world.stones.kinetic_energy());
                return;
            }
            Begin::ActionsNext => {
                self.act(world);
                self.begin_drives(world);
                self.begin = Begin::Begun;
            }
            Begin::Begun => {}
        }
        if self.spec.probes.iter().any(|p| p.mean_since_last_row) {
            let values: Vec<Option<Real>> = (0..self.spec.probes.len())
                .map(|k| self.spec.probes[k].mean_since_last_row.then(|| self.probe(world, k)))
                .collect();
            self.means.add(&values);
        }
        let energy = world.stones.kinetic_energy();
        self.peak_kinetic = self.peak_kinetic.max(energy);
        world.release_layer_when_settled(energy);
        let t = world.time - self.stage_start;
        for k in self.active_drives() {
            let structures = self.drive_structures(k);
            let measured = self.spec.drives[k].servo.as_ref().map(|s| self.probe_named(world, &s.probe));
            self.drives[k].apply(world, &self.spec.drives[k], &structures, t, measured);
        }
        let Some(end) = self.spec.stages.get(self.stage).and_then(|s| s.end.as_ref()) else { return };
        let mut held = std::mem::take(&mut self.held);
        let active = self.active_drives();
        let cycles = |name: &str| {
            let d = &self.spec.drives[self.drive_index(name)];
            let load = d.velocity.as_ref().or(d.displacement.as_ref()).or(d.force.as_ref()).or(d.moment.as_ref());
            match load {
                Some(load) if active.iter().any(|&k| self.spec.drives[k].name == name) => load.cycles_at(t),
                _ => 0.0,
            }
        };
        let probe = |name: &str| self.probe_named(world, name);
        let reading = stages::Reading {
            elapsed: t,
            dt: world.dt,
            energy,
            peak_energy: self.peak_kinetic,
            probe: &probe,
            cycles: &cycles,
        };
        // No stage ends while a fill still falls in turn (its stones would
        // land on whatever the next stage places).
        let ended = stages::met(end, &reading, &mut held, &mut 0) && !world.depositing_in_turn();
        self.held = held;
        if ended {
            self.end_stage(world);
        }
    }

    /// A row in sampled stages (and after the last, if it was sampled).
    fn sample(&mut self, world: &World) -> Option<Vec<Real>> {
        if self.begin == Begin::AtRow {
            self.start_clock(world.time);
            self.zero_probes(world);
            self.begin = Begin::ActionsNext;
        }
        let means = std::mem::take(&mut self.means);
        if !self.sampled() {
            return None;
        }
        let row: Vec<Real> = (0..self.spec.probes.len())
            .map(|k| {
                let probe = &self.spec.probes[k];
                let now = self.probe(world, k);
                probes::factor(probe) * if probe.mean_since_last_row { means.mean(k, now) } else { now }
            })
            .collect();
        if !self.spec.reductions.is_empty() && self.stage < self.spec.stages.len() {
            self.rows.push(std::iter::once(world.time).chain(row.iter().copied()).collect());
        }
        Some(row)
    }

    fn done(&self, _world: &World) -> bool {
        self.stage >= self.spec.stages.len()
    }

    fn completes_at_duration(&self) -> bool {
        matches!(self.spec.stages.last().and_then(|s| s.end.as_ref()), Some(End::Duration))
    }

    /// Each probe's last value in its unit, when each stage ended, the
    /// stage the run stopped in, and each `[[reduction]]` under its name.
    fn summary(&self, world: &World) -> serde_json::Value {
        let probes: serde_json::Map<String, serde_json::Value> = self
            .spec
            .probes
            .iter()
            .enumerate()
            .map(|(k, p)| (probes::channel(p).column(), (probes::factor(p) * self.probe(world, k)).into()))
            .collect();
        let stages: serde_json::Map<String, serde_json::Value> =
            self.spec.stages.iter().zip(&self.ended).map(|(s, t)| (s.name.clone(), (*t).into())).collect();
        let mut summary = serde_json::json!({
            "phase": self.spec.stages.get(self.stage).map_or("done", |s| s.name.as_str()),
            "stones": world.stones.len(),
            "probes": probes,
            "stage_end_time_s": stages,
            "broken_bonds": world.broken_bonds(),
            "stage_end_probes": self.stage_end_summary(),
        });
        let channels = reductions::channel_names(&self.spec);
        let reduced = reductions::summarise(&self.spec.reductions, &channels, &self.rows);
        summary.as_object_mut().expect("an object").extend(reduced);
        summary
    }

    /// The main comparison's curve when the rig declares one.
    fn plots(&self) -> Vec<PlotSpec> {
        let Some(c) = &self.spec.compare else { return Vec::new() };
        let column = |name: &str| {
            self.spec.probes.iter().find(|p| p.name == name).map(|p| probes::channel(p).column()).unwrap_or_default()
        };
        vec![PlotSpec {
            file: "main.svg".to_string(),
            title: c.title.clone(),
            x: column(&c.independent),
            y: c.main.iter().map(|m| column(m)).collect(),
        }]
    }

    fn comparison(spec: &CustomSpec) -> Option<&'static Comparable> {
        spec.compare.as_ref().map(|c| c.comparable(&spec.probes))
    }

    fn wall_material(spec: &CustomSpec) -> Option<&str> {
        spec.compare.as_ref()?.wall_material.as_deref()
    }

    fn curve_key_value(spec: &CustomSpec) -> Option<Real> {
        let key = spec.compare.as_ref()?.curve_key.as_ref()?;
        spec.parameters.get(&key.parameter).copied()
    }
}

impl Custom {
    fn build(loaded: &LoadedScenario, built: &mut BuiltWorld, spec: &CustomSpec) -> InputResult<Self> {
        let file = file_of(spec, loaded);
        Checker { file: &file, spec }.check()?;
        load_checks::check_periods(&file, spec, built.world.dt)?;
        let first = &spec.stages[0];
        let test_laws = first.preparation_friction.map(|friction| {
            let preparation = match first.preparation_friction_on {
                FrictionOn::Stones => Preparation::StoneFriction { friction, keep_rolling: false },
                FrictionOn::EveryPair => Preparation::CappedFriction { friction },
            };
            HeldLaws::hold(loaded, &mut built.world, preparation)
        });
        let structures = parts::build(&file, loaded, built, &spec.parts)?;
        joints::build(&mut built.world, &spec.parts, &structures, &spec.joints);
        membranes::build(&file, loaded, built, spec, &structures)?;
        let drives = spec
            .drives
            .iter()
            .map(|d| {
                let on: Vec<usize> = d
                    .parts
                    .iter()
                    .map(|p| structures[spec.parts.iter().position(|q| &q.name == p).expect("checked")])
                    .collect();
                let area = d.servo.as_ref().map_or(1.0, |s| {
                    match &spec.probes.iter().find(|p| p.name == s.probe).expect("checked probe").kind {
                        ProbeKind::Stress { area, .. } => *area,
                        _ => 1.0,
                    }
                });
                DriveState::new(d, &on, area)
            })
            .collect();
        let mut rig = Custom {
            spec: spec.clone(),
            structures,
            stage: 0,
            stage_start: 0.0,
            peak_kinetic: 0.0,
            held: Vec::new(),
            zero: vec![0.0; spec.probes.len()],
            drives,
            ended: Vec::new(),
            started: false,
            announced: Announced::default(),
            test_laws,
            begin: Begin::Begun,
            means: means::RowMeans::default(),
            rows: Vec::new(),
            stage_end_probes: Vec::new(),
        };
        rig.refuse_motions_into_parts(&file, &built.world)?;
        rig.begin_stage(&mut built.world);
        Ok(rig)
    }

    /// A prescribed motion that would move a part into another is an input
    /// error: the preview's own sweep, drive by drive, so the error names it.
    fn refuse_motions_into_parts(&self, file: &std::path::Path, world: &World) -> InputResult<()> {
        let layout = self.layout(world);
        let frames = world.structures.frames();
        for drive in layout.drives.into_iter().flatten() {
            if !matches!(drive.kind, DriveKind::Prescribed { .. }) {
                continue;
            }
            let name = drive.name.clone();
            let one = Layout { drives: Some(vec![drive]), ..Layout::default() };
            if let Some(f) =
                checks::motions_into_parts(world, &frames, &one).into_iter().find(|f| f.level == checks::Level::Error)
            {
                return Err(InputError::new(
                    file,
                    format!("drive.{name}"),
                    format!("would move a part inside another: {}", f.text),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario;
    use std::path::Path;

    fn rig_file_scenario(overrides: &[&str]) -> crate::scenario::LoadedScenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/direct_shear_quick_rigfile.toml");
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        scenario::load(&path, &overrides).unwrap()
    }

    /// The rig file's comparison declares the built-in direct shear's
    /// channels (those it has) with the same roles and units, is handed out
    /// once however often the scenario loads, and its curve key sets
    /// `rig.parameters.normal_stress_kpa`.
    #[test]
    fn a_custom_rig_declares_its_comparison_as_data_once() {
        let loaded = rig_file_scenario(&[]);
        let rig = loaded.scenario.rig.comparison().expect("[compare] declares a comparison");
        let builtin = crate::compare::RigKind::from_name("direct_shear").unwrap();
        for channel in rig.channels() {
            assert!(builtin.channels().contains(&channel), "{channel:?} is the built-in's");
        }
        assert_eq!(rig.phases(), builtin.phases());
        assert_eq!(
            rig.curve_key_setting(&builtin.default_curve_column().unwrap()),
            Some(("rig.parameters.normal_stress_kpa", "kPa"))
        );
        let again = rig_file_scenario(&[]).scenario.rig.comparison().unwrap();
        assert_eq!(rig, again, "one declaration for one text");
        assert_ne!(rig, builtin, "a custom rig is not the built-in");
        assert_eq!(loaded.scenario.rig.curve_key_value(), Some(100.0));
        let other = rig_file_scenario(&["rig.parameters.normal_stress_kpa=200"]);
        assert_eq!(other.scenario.rig.curve_key_value(), Some(200.0));
    }

    /// The rig file is part of the effective scenario: a parameter set from
    /// the command line changes the run cache's key, and so does reading the
    /// same scenario text again with another parameter.
    #[test]
    fn the_custom_rig_file_is_read_into_the_scenario_and_its_key() {
        let loaded = rig_file_scenario(&[]);
        assert!(loaded.text.contains("open_box") && loaded.text.contains("from = \"../rigs/direct_shear_box.toml\""));
        let again = scenario::parse(&loaded.text, &loaded.path, &[]).unwrap();
        assert_eq!(again.text, loaded.text, "the effective scenario reads back as itself");
        let key = crate::run_cache::key(&loaded, None).unwrap();
        assert_eq!(crate::run_cache::key(&again, None).unwrap(), key);
        let other = rig_file_scenario(&["rig.parameters.normal_stress_kpa=200"]);
        assert_ne!(crate::run_cache::key(&other, None).unwrap(), key);
        let unknown = scenario::load(&loaded.path, &["rig.parameters.nope=1".to_string()]).unwrap_err().to_string();
        assert!(unknown.contains("rig.parameters.nope") && unknown.contains("normal_stress_kpa"), "{unknown}");
    }

    /// Checkpoints keep the spec as TOML text: every kind of shape, joint,
    /// drive, end condition, probe and reduction reads back as it was written.
    #[test]
    fn every_kind_of_key_survives_the_checkpoint_text() {
        let text = r#"
            parameters = { a = 1.5 }
            [[part]]
            name = "p"
            material = "steel"
            motion = "dynamic"
            locked_axes = ["y", "rx"]
            shapes = [
                { kind = "box", centre = [0, 0, 0], size = [1, 1, 1] },
                { kind = "open_box", lo = [0, 0, 0], hi = [1, 1, 1], floor = true, thickness = 0.1 },
                { kind = "cylinder", centre = [0, 0, 0], radius = 1, height = 1, open = true, thickness = 0.1 },
                { kind = "plane", point = [0, 0, 0], normal = [0, 0, 1] },
                { kind = "stl", path = "x.stl", units = "mm", scale = 2 },
            ]
            [[joint]]
            kind = "revolute"
            between = ["ground", "p"]
            axis = [0, 0, 1]
            limits = [-10, 10]
            [[drive]]
            name = "d"
            parts = ["p"]
            along = [1, 0, 0]
            force = { kind = "sinusoid", min = 0, max = 1, frequency = 2 }
            [[stage]]
            name = "s"
            drives = ["d"]
            preparation_friction = 0.2
            preparation_friction_on = "every_pair"
            zero = ["t"]
            end = { any = [{ time = 1 }, { at_rest = { ratio = 0.1 } }, { cycles = { drive = "d", count = 2 } },
                           { all = [{ probe = { name = "f", above = 1, for = 0.1 } }, { displacement = { probe = "x", reach = -1 } }] }] }
            [[stage]]
            name = "last"
            begin_at_row = true
            lock = [{ part = "p", axes = ["x", "rz"] }]
            end = "duration"
            [[probe]]
            name = "f"
            kind = "force"
            parts = ["p"]
            [[probe]]
            name = "x"
            kind = "displacement"
            part = "p"
            along = [1, 0, 0]
            at = [0, 0, 1]
            absolute = true
            unit = "mm"
            [[probe]]
            name = "t"
            kind = "time"
            [[probe]]
            name = "g"
            kind = "gap"
            parts = ["p", "p"]
            along = [0, 0, 1]
            [[probe]]
            name = "s"
            kind = "region_stress"
            region = { kind = "box", lo = [0, 0, 0], hi = [1, 1, 1] }
            top = { probe = "x", offset = -0.1 }
            component = "xz"
            [[probe]]
            name = "v"
            kind = "velocity"
            part = "p"
            mean_since_last_row = true
            [[probe]]
            name = "n"
            kind = "coordination_number"
            region = { kind = "cylinder", centre = [0, 0], radius = 1, z0 = 0, z1 = 1 }
            [[probe]]
            name = "fm"
            kind = "formula"
            value = "f * 2 - v"
            si = "N"
            [[probe]]
            name = "pv"
            kind = "prism_volume"
            faces = ["x", "x", "x"]
            height = "g"
            [[reduction]]
            kind = "resilient_modulus_per_cycle"
            name = "m"
            stress = "f"
            strain = "x"
            cycle = "t"
            [[reduction]]
            kind = "max_deviation"
            name = "worst"
            y = "f"
            target = 2.0
            x = "x"
            from = 0.5
        "#;
        let spec: super::CustomSpec = toml::from_str(text).unwrap();
        let written = toml::to_string(&spec).unwrap();
        let read: super::CustomSpec = toml::from_str(&written).unwrap();
        assert_eq!(toml::to_string(&read).unwrap(), written);
        let typo = text.replace("kind = \"gap\"", "kind = \"gap\"\n            colour = 1");
        assert!(toml::from_str::<super::CustomSpec>(&typo).is_err(), "a probe's unknown key is refused");
    }
}
