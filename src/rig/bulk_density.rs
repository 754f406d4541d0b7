//! Bulk density (the calibration of seed 000 §2.2: 1672 kg/m³ for ballast,
//! 1632 for sub-ballast, "for a completely filled lower box"): stones are
//! deposited into an open box (the fills' regions, under gravity), settle to
//! rest, and are optionally pressed by a top plate held at a target stress by
//! a servo until steady.
//!
//! Bulk density = mass of the stones in the box / volume of the box up to its
//! top surface; solid fraction = the stones' volume / that volume; porosity =
//! 1 - solid fraction.
//!
//! How the top is found: the footprint is cut into a grid of square columns
//! about one mean ball diameter d wide (at least one); each column's height is
//! its highest ball top (z + r of the balls whose centres lie in it; an empty
//! column counts as the floor); the top is the mean of the columns' heights,
//! the level a straight-edge laid across the stones would reach on average.
//! Under a compaction plate the top is the plate's underside. The peers'
//! solid fraction of the core (stones counted by centre in the slab
//! 2 d < z < top - 2 d, `solid_fraction_core`) is reported as well: it is free
//! of the top and floor layers' loose packing.

use super::contract::RigContract;
use super::parts::{PlateServo, box_walls, cuboid};
use super::rest;
use super::{Announced, PlotSpec};
use crate::error::InputResult;
use crate::math::{Pose, Real, Vec3};
use crate::output::channel::Channel;
use crate::scenario::rig_spec::BulkDensitySpec;
use crate::scenario::{BuiltWorld, LoadedScenario};
use crate::sense;
use crate::world::World;
use crate::world::structures::Motion;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Phase {
    Settle,
    Compact,
    Done,
}

/// The pack as measured.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Pack {
    /// Top surface height, m.
    pub top: Real,
    /// Stones with their centre over the footprint: count, mass kg, volume m^3.
    pub stones: usize,
    pub mass: Real,
    pub volume: Real,
    /// Box volume up to the top, m^3.
    pub container_volume: Real,
}

impl Pack {
    pub fn bulk_density(&self) -> Real {
        if self.container_volume > 0.0 { self.mass / self.container_volume } else { 0.0 }
    }

    pub fn solid_fraction(&self) -> Real {
        if self.container_volume > 0.0 { self.volume / self.container_volume } else { 0.0 }
    }
}

/// Mean of the columns' highest ball tops over the footprint [0, l] x [0, w], m.
pub fn mean_top(world: &World, length: Real, width: Real) -> Real {
    let s = &world.stones;
    if s.ball_count() == 0 {
        return 0.0;
    }
    let d = 2.0 * s.ball_radius.iter().sum::<Real>() / s.ball_count() as Real;
    let (nx, ny) = (((length / d).round() as usize).max(1), ((width / d).round() as usize).max(1));
    let mut columns = vec![0.0; nx * ny];
    for (p, &r) in s.ball_position.iter().zip(&s.ball_radius) {
        if p.x < 0.0 || p.x > length || p.y < 0.0 || p.y > width {
            continue;
        }
        let i = ((p.x / length * nx as Real) as usize).min(nx - 1);
        let j = ((p.y / width * ny as Real) as usize).min(ny - 1);
        let column = &mut columns[i * ny + j];
        *column = Real::max(*column, p.z + r);
    }
    columns.iter().sum::<Real>() / columns.len() as Real
}

/// The rig's state (checkpointed).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BulkDensity {
    pub spec: BulkDensitySpec,
    pub phase: Phase,
    plate: PlateServo,
    /// Height of the plate's underside while its body is at the origin, m.
    plate_bottom: Real,
    /// Whether the plate has been lowered onto the stones.
    pressing: bool,
    phase_start: Real,
    peak_kinetic: Real,
    steady_for: Real,
    target_reached: bool,
    announced: Announced,
}

impl BulkDensity {
    /// Height of the plate's underside, m.
    fn plate_z(&self, world: &World) -> Real {
        world.structures.body(self.plate.structure).position().translation.z + self.plate_bottom
    }

    /// Puts the plate just above the highest stone (the servo then presses).
    fn lower_plate_onto_pack(&mut self, world: &mut World) {
        let s = &world.stones;
        let top = s.ball_position.iter().zip(&s.ball_radius).map(|(p, r)| p.z + r).fold(0.0, Real::max);
        let mut pose = *world.structures.body(self.plate.structure).position();
        pose.translation.z = top + 1e-3 - self.plate_bottom;
        world.set_structure_pose(self.plate.structure, pose);
        self.pressing = true;
    }

    /// The pack now: top, stones over the footprint, volumes.
    pub fn pack(&self, world: &World) -> Pack {
        let (l, w) = (self.spec.length, self.spec.width);
        let top = if self.pressing && self.phase >= Phase::Compact && self.spec.compaction_stress_kpa.is_some() {
            self.plate_z(world)
        } else {
            mean_top(world, l, w)
        };
        let s = &world.stones;
        let inside: Vec<usize> = (0..s.len())
            .filter(|&b| (0.0..=l).contains(&s.position[b].x) && (0.0..=w).contains(&s.position[b].y))
            .collect();
        Pack {
            top,
            stones: inside.len(),
            mass: inside.iter().map(|&b| s.mass[b]).sum(),
            volume: inside.iter().map(|&b| world.solid_volume(b)).sum(),
            container_volume: l * w * top,
        }
    }
}

impl RigContract for BulkDensity {
    type Spec = BulkDensitySpec;

    fn check(spec: &Self::Spec, loaded: &LoadedScenario) -> InputResult<()> {
        spec.check(loaded)?;
        spec.check_fills(loaded)
    }

    fn new(loaded: &LoadedScenario, built: &mut BuiltWorld, spec: &BulkDensitySpec) -> InputResult<Self> {
        spec.check(loaded)?;
        let wall = built.material(&spec.wall_material).expect("checked: a material");
        let world = &mut built.world;
        let (l, w, top) = (spec.length, spec.width, spec.wall_height());
        world.add_structure(
            "container",
            Motion::Fixed,
            Pose::IDENTITY,
            box_walls(Vec3::ZERO, Vec3::new(l, w, top), true),
            wall,
            0.0,
        );
        // The plate waits above the walls until compaction; slightly smaller
        // than the box so it never rubs the walls.
        let inset = 0.002 * l.max(w);
        let thickness = 0.1 * l.min(w);
        let plate_bottom = top * 1.01;
        let part = cuboid(
            Vec3::new(0.5 * l, 0.5 * w, plate_bottom + 0.5 * thickness),
            Vec3::new(0.5 * l - inset, 0.5 * w - inset, 0.5 * thickness),
        );
        let plate_index = world.add_structure("plate", Motion::Kinematic, Pose::IDENTITY, vec![part], wall, 0.0);
        let target = 1e3 * spec.compaction_stress_kpa.unwrap_or(0.0);
        let plate = PlateServo::new(plate_index, l * w, -Vec3::Z, target, spec.servo_max_velocity);
        Ok(BulkDensity {
            spec: spec.clone(),
            phase: Phase::Settle,
            plate,
            plate_bottom,
            pressing: false,
            phase_start: 0.0,
            peak_kinetic: 0.0,
            steady_for: 0.0,
            target_reached: false,
            announced: Announced::default(),
        })
    }

    /// Takes the compaction parameters of `spec`, keeping the settled pack:
    /// a run resumed from specimen.bin may press it to another stress.
    fn reconfigure(&mut self, spec: &BulkDensitySpec) {
        let changed = spec.compaction_stress_kpa != self.spec.compaction_stress_kpa;
        self.spec.compaction_stress_kpa = spec.compaction_stress_kpa;
        self.spec.servo_max_velocity = spec.servo_max_velocity;
        self.spec.stress_tolerance = spec.stress_tolerance;
        self.spec.compaction_time = spec.compaction_time;
        self.spec.rest_kinetic_ratio = spec.rest_kinetic_ratio;
        self.plate.servo.target = 1e3 * spec.compaction_stress_kpa.unwrap_or(0.0);
        self.plate.servo.max_velocity = spec.servo_max_velocity;
        if changed && self.phase > Phase::Settle {
            self.phase = if spec.compaction_stress_kpa.is_some() { Phase::Compact } else { Phase::Done };
            self.steady_for = 0.0;
            self.target_reached = false;
        }
    }

    fn drive(&mut self, world: &mut World) {
        let energy = super::repose::translational_energy(world);
        self.peak_kinetic = self.peak_kinetic.max(energy);
        let elapsed = world.time - self.phase_start;
        let ratio = self.spec.rest_kinetic_ratio;
        match self.phase {
            Phase::Settle => {
                let settled = rest::at_rest(energy, self.peak_kinetic, ratio, elapsed, 0.1 * self.spec.settle_time);
                if settled || elapsed >= self.spec.settle_time {
                    self.phase_start = world.time;
                    self.phase = if self.spec.compaction_stress_kpa.is_some() { Phase::Compact } else { Phase::Done };
                }
            }
            Phase::Compact => {
                if !self.pressing {
                    self.lower_plate_onto_pack(world);
                }
                self.plate.drive(world);
                let target = self.plate.servo.target;
                let error = (self.plate.stress(world) - target).abs() / target;
                self.steady_for = if error < self.spec.stress_tolerance { self.steady_for + world.dt } else { 0.0 };
                let quiet = rest::at_rest(energy, self.peak_kinetic, ratio, elapsed, 0.0);
                if self.steady_for > 0.02 && quiet {
                    self.target_reached = true;
                    self.phase = Phase::Done;
                } else if elapsed >= self.spec.compaction_time {
                    self.phase = Phase::Done;
                }
                if self.phase == Phase::Done {
                    world.structures.set_velocity(self.plate.structure, Vec3::ZERO, Vec3::ZERO);
                }
            }
            Phase::Done => {}
        }
    }

    /// True once, when the deposited stones are at rest (before compaction).
    fn specimen_ready(&mut self) -> bool {
        self.announced.first_time(self.phase > Phase::Settle)
    }

    fn channels(&self) -> Vec<Channel> {
        vec![
            Channel::new("kinetic_energy", "J"),
            Channel::new("top_height", "mm"),
            Channel::new("bulk_density", "kg_m3"),
            Channel::dimensionless("solid_fraction"),
            Channel::new("plate_stress", "kPa"),
        ]
    }

    /// Every row: deposition, settling and compaction are the test.
    fn sample(&mut self, world: &World) -> Option<Vec<Real>> {
        let pack = self.pack(world);
        let stress = if self.pressing { self.plate.stress(world) } else { 0.0 };
        Some(vec![
            world.stones.kinetic_energy(),
            1e3 * pack.top,
            pack.bulk_density(),
            pack.solid_fraction(),
            1e-3 * stress,
        ])
    }

    fn done(&self, _world: &World) -> bool {
        self.phase == Phase::Done
    }

    fn summary(&self, world: &World) -> serde_json::Value {
        let pack = self.pack(world);
        let s = &world.stones;
        let d =
            if s.ball_count() > 0 { 2.0 * s.ball_radius.iter().sum::<Real>() / s.ball_count() as Real } else { 0.0 };
        let core = (pack.top - 4.0 * d > 0.0).then(|| {
            sense::solid_fraction(
                world,
                Vec3::new(0.0, 0.0, 2.0 * d),
                Vec3::new(self.spec.length, self.spec.width, pack.top - 2.0 * d),
            )
        });
        let energy = s.kinetic_energy();
        let compacted = self.pressing && self.spec.compaction_stress_kpa.is_some();
        serde_json::json!({
            "phase": format!("{:?}", self.phase),
            "stones": s.len(),
            "stones_in_box": pack.stones,
            "bulk_density_kg_m3": pack.bulk_density(),
            "porosity": 1.0 - pack.solid_fraction(),
            "solid_fraction": pack.solid_fraction(),
            "solid_fraction_core": core,
            "top_height_mm": 1e3 * pack.top,
            "top_method": if compacted {
                "underside of the compaction plate"
            } else {
                "mean over a grid of columns (about one mean ball diameter wide) of each column's highest ball top"
            },
            "box_height_mm": 1e3 * self.spec.height,
            "stone_mass_kg": pack.mass,
            "stone_volume_m3": pack.volume,
            "particle_density_kg_m3": if pack.volume > 0.0 { pack.mass / pack.volume } else { 0.0 },
            "container_volume_m3": pack.container_volume,
            "compaction_target_kPa": self.spec.compaction_stress_kpa,
            "plate_stress_kPa": compacted.then(|| 1e-3 * self.plate.stress(world)),
            "compaction_target_reached": compacted.then_some(self.target_reached),
            "kinetic_energy_J": energy,
            "translational_energy_over_peak": if self.peak_kinetic > 0.0 { super::repose::translational_energy(world) / self.peak_kinetic } else { 0.0 },
        })
    }

    fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec {
                file: "bulk_density.svg".into(),
                title: "Bulk density".into(),
                x: "time_s".into(),
                y: vec!["bulk_density_kg_m3".into()],
            },
            PlotSpec {
                file: "kinetic_energy.svg".into(),
                title: "Kinetic energy".into(),
                x: "time_s".into(),
                y: vec!["kinetic_energy_J".into()],
            },
        ]
    }

    fn wall_material(spec: &Self::Spec) -> Option<&str> {
        Some(&spec.wall_material)
    }
}
