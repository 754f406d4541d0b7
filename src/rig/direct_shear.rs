//! Large direct shear box (seeds 000, 001): two box halves and a top plate
//! held at the normal stress by a servo; after the specimen is compacted, one
//! half moves at constant velocity to the target displacement. Interfaces:
//! ballast–ballast, two layers (e.g. ballast over sub-ballast, by two fills),
//! or ballast over a concrete or steel block filling the lower half.

use super::contract::RigContract;
use super::parts::{PlateServo, box_walls, cuboid};
use super::preparation::{HeldLaws, Preparation};
use super::rest;
use super::{Announced, PlotSpec};
use crate::compare::rig::{Comparable, CurveKeySetting, Declared, MainSampling, Metric, Phase as CurvePhase, Role};
use crate::error::{InputError, InputResult};
use crate::math::{Pose, Real, Vec3};
use crate::output::channel::Channel;
use crate::preview::{Container, Drive, DriveKind, Layout, SizeRule};
use crate::scenario::rig_spec::{DirectShearSpec, Half};
use crate::scenario::{BuiltWorld, LoadedScenario};
use crate::sense;
use crate::world::World;
use crate::world::structures::Motion;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Phase {
    Settle,
    Compact,
    Shear,
    Done,
}

/// The rig's state (checkpointed).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DirectShear {
    pub spec: DirectShearSpec,
    pub phase: Phase,
    lower: usize,
    upper: usize,
    block: Option<usize>,
    plate: PlateServo,
    /// Height of the plate's underside while its body is at the origin, m.
    plate_bottom: Real,
    phase_start: Real,
    peak_kinetic: Real,
    /// Plate height and moving-half position when shearing began.
    plate_z0: Real,
    half_x0: Real,
    /// Time the stress has stayed within tolerance during compaction, s.
    steady_for: Real,
    /// Whether `specimen_ready` has been reported.
    announced: Announced,
    /// Shear curve so far: (displacement m, shear stress Pa, normal stress Pa, vertical m).
    curve: Vec<[Real; 4]>,
    /// The scenario's laws, held back while preparing with `preparation_friction`.
    test_laws: Option<HeldLaws>,
}

impl DirectShear {
    fn moving(&self) -> usize {
        match self.spec.moving_half {
            Half::Lower => self.lower,
            Half::Upper => self.upper,
        }
    }

    fn fixed(&self) -> usize {
        match self.spec.moving_half {
            Half::Lower => self.upper,
            Half::Upper => self.lower,
        }
    }

    /// Puts the plate just above the highest stone (the servo then presses).
    fn lower_plate_onto_pack(&self, world: &mut World) {
        let s = &world.stones;
        let top = s.ball_position.iter().zip(&s.ball_radius).map(|(p, r)| p.z + r).fold(0.0, Real::max);
        let mut pose = *world.structures.body(self.plate.structure).position();
        pose.translation.z = top + 1e-3 - self.plate_bottom;
        world.set_structure_pose(self.plate.structure, pose);
    }

    /// Height of the plate's underside, m.
    fn plate_z(&self, world: &World) -> Real {
        world.structures.body(self.plate.structure).position().translation.z + self.plate_bottom
    }

    fn shear_displacement(&self, world: &World) -> Real {
        (world.structures.body(self.moving()).position().translation.x - self.half_x0).abs()
    }

    /// Shear stress from the fixed half's reaction along x, Pa.
    fn shear_stress(&self, world: &World, displacement: Real) -> Real {
        let mut force = world.structures.list[self.fixed()].contact_force.x;
        if let Some(b) = self.block
            && self.spec.moving_half == Half::Upper
        {
            force += world.structures.list[b].contact_force.x;
        }
        let length = if self.spec.area_correction { self.spec.length - displacement } else { self.spec.length };
        force.abs() / (length * self.spec.width)
    }

    /// Porosity of the box below the plate (stones counted by centre).
    fn porosity(&self, world: &World) -> Real {
        let top = self.plate_z(world) - 0.05 * self.spec.length.min(self.spec.width);
        let (x0, x1) = (0.0, self.spec.length);
        let lo = Vec3::new(x0, 0.0, if self.block.is_some() { self.spec.lower_height } else { 0.0 });
        let hi = Vec3::new(x1, self.spec.width, top.max(lo.z + 1e-9));
        1.0 - sense::solid_fraction(world, lo, hi)
    }
}

/// The direct shear's normal stress, read at the peak for the Mohr–Coulomb line.
const NORMAL_STRESS: Declared = Declared::new("normal_stress", "kPa");

/// Dilation positive up: compared, and the curve beside the shear stress.
const VERTICAL_DISPLACEMENT: Declared = Declared::new("vertical_displacement", "mm");

/// Channels sampled into series.csv and read by a comparison, declared once.
const SHEAR_DISPLACEMENT: Declared = Declared::new("shear_displacement", "mm");
const SHEAR_STRESS: Declared = Declared::new("shear_stress", "kPa");
const TARGET_NORMAL_STRESS: Declared = Declared::new("target_normal_stress", "kPa");
const COORDINATION_NUMBER: Declared = Declared::new("coordination_number", "");
const POROSITY: Declared = Declared::new("porosity", "");

/// What a comparison reads: the shear stress against the shear
/// displacement, one run per target normal stress. Phases: the pre-peak
/// stiffness, the peak, the post-peak (residual) stress, and the dilation.
static COMPARISON: Comparable = Comparable {
    title: "direct shear",
    channels: &[
        (SHEAR_DISPLACEMENT, Role::Independent),
        (SHEAR_STRESS, Role::Main),
        (NORMAL_STRESS, Role::Context),
        (VERTICAL_DISPLACEMENT, Role::Compared),
        (COORDINATION_NUMBER, Role::Compared),
        (POROSITY, Role::Compared),
    ],
    secondary: Some(VERTICAL_DISPLACEMENT),
    curve_key: Some(CurveKeySetting {
        column: TARGET_NORMAL_STRESS,
        setting: "rig.normal_stress_kpa",
        unit: "kPa",
        measured: Some(NORMAL_STRESS),
    }),
    main_sampling: MainSampling::AsSampled,
    phases: &[
        CurvePhase::Stiffness { name: "pre-peak stiffness", unit: "kPa/mm" },
        CurvePhase::Peak { name: "peak shear stress", unit: "kPa" },
        CurvePhase::Residual { name: "post-peak shear stress", unit: "kPa" },
        CurvePhase::SecondaryChange { name: "dilation", unit: "mm" },
    ],
    metrics: &[Metric::PeakNormalStress { channel: NORMAL_STRESS }],
    long_format: None,
};

impl RigContract for DirectShear {
    type Spec = DirectShearSpec;

    fn check(spec: &Self::Spec, loaded: &LoadedScenario) -> InputResult<()> {
        spec.check(&loaded.path)?;
        spec.check_fills(loaded)
    }

    fn new(loaded: &LoadedScenario, built: &mut BuiltWorld, spec: &DirectShearSpec) -> InputResult<Self> {
        spec.check(&loaded.path)?;
        let material = |name: &str, key: &str| {
            built.material(name).ok_or_else(|| {
                InputError::new(
                    &loaded.path,
                    format!("rig.{key}"),
                    format!("'{name}' is not a material; materials: {}", built.material_names.join(", ")),
                )
            })
        };
        let wall = material(&spec.wall_material, "wall_material")?;
        let block_material = spec.lower_block.as_deref().map(|m| material(m, "lower_block")).transpose()?;
        let test_laws = spec.preparation_friction.map(|friction| {
            HeldLaws::hold(loaded, &mut built.world, Preparation::StoneFriction { friction, keep_rolling: false })
        });
        let world = &mut built.world;
        let (l, w) = (spec.length, spec.width);
        let h1 = spec.lower_height;
        let upper_lo = h1 + spec.gap;
        let top = spec.plate_start_height.unwrap_or(2.0 * spec.box_height()).max(spec.box_height() * 1.01);
        // The upper walls reach the plate's start so deposited stones stay in.
        let lower = world.add_structure(
            "lower_half",
            Motion::Kinematic,
            Pose::IDENTITY,
            box_walls(Vec3::ZERO, Vec3::new(l, w, h1), true),
            wall,
            0.0,
        );
        let upper = world.add_structure(
            "upper_half",
            Motion::Kinematic,
            Pose::IDENTITY,
            box_walls(Vec3::new(0.0, 0.0, upper_lo), Vec3::new(l, w, top), false),
            wall,
            0.0,
        );
        let block = block_material.map(|m| {
            let part = cuboid(Vec3::new(0.5 * l, 0.5 * w, 0.5 * h1), Vec3::new(0.5 * l, 0.5 * w, 0.5 * h1));
            world.add_structure("lower_block", Motion::Kinematic, Pose::IDENTITY, vec![part], m, 0.0)
        });
        // The plate: slightly smaller than the box so it never rubs the walls.
        let inset = 0.002 * l.max(w);
        let thickness = 0.1 * l.min(w);
        let plate_part = cuboid(
            Vec3::new(0.5 * l, 0.5 * w, top + 0.5 * thickness),
            Vec3::new(0.5 * l - inset, 0.5 * w - inset, 0.5 * thickness),
        );
        let plate_index =
            world.add_structure("top_plate", Motion::Kinematic, Pose::IDENTITY, vec![plate_part], wall, 0.0);
        let plate =
            PlateServo::new(plate_index, l * w, -Vec3::Z, 1e3 * spec.normal_stress_kpa, spec.servo_max_velocity);
        Ok(DirectShear {
            spec: spec.clone(),
            phase: Phase::Settle,
            lower,
            upper,
            block,
            plate,
            plate_bottom: top,
            phase_start: 0.0,
            peak_kinetic: 0.0,
            plate_z0: 0.0,
            half_x0: 0.0,
            steady_for: 0.0,
            announced: Announced::default(),
            curve: Vec::new(),
            test_laws,
        })
    }

    /// The box from its floor to the plate's start, the shear (the moving
    /// half, with the block when it is the lower one) and the plate's servo;
    /// box length and width against 5 x d_max.
    fn layout(&self, world: &World) -> Layout {
        let spec = &self.spec;
        let floor = if self.block.is_some() { spec.lower_height } else { 0.0 };
        let top = self.plate_z(world);
        let mut shear = vec![self.moving()];
        if spec.moving_half == Half::Lower {
            shear.extend(self.block);
        }
        let travel = Vec3::new(spec.shear_displacement, 0.0, 0.0);
        let moving = world.structures.list[self.moving()].name.clone();
        // A warning only: real ballast boxes come close to it (300 mm / 53 mm = 5.7).
        let rule = "issue 16's rule for ballast in large shear boxes, which real boxes come close to \
                    (300 mm / 53 mm = 5.7); ASTM D3080 asks 10 x d_max of soil specimens";
        Layout {
            container: Some(Container {
                name: "shear box",
                lo: Vec3::new(0.0, 0.0, floor),
                hi: Vec3::new(spec.length, spec.width, top),
            }),
            drives: Some(vec![
                Drive {
                    name: format!("shear: {moving} moves {:.1} mm along +x", 1e3 * spec.shear_displacement),
                    structures: shear,
                    kind: DriveKind::Prescribed { travel },
                },
                Drive {
                    name: "normal stress servo".into(),
                    structures: vec![self.plate.structure],
                    kind: DriveKind::Servo { direction: self.plate.into_specimen },
                },
            ]),
            size_rules: vec![
                SizeRule { dimension: "box width", size: spec.width, factor: 5.0, source: rule },
                SizeRule { dimension: "box length", size: spec.length, factor: 5.0, source: rule },
            ],
        }
    }

    /// Takes the test parameters of `spec` (normal stress, speed, target),
    /// keeping the specimen: a what-if run from a prepared specimen.
    fn reconfigure(&mut self, spec: &DirectShearSpec) {
        if self.phase == Phase::Shear && self.curve.is_empty() && spec.normal_stress_kpa != self.spec.normal_stress_kpa
        {
            // A specimen compacted at another stress: re-compact before shearing.
            self.phase = Phase::Compact;
            self.steady_for = 0.0;
        }
        self.plate.servo.target = 1e3 * spec.normal_stress_kpa;
        self.plate.servo.max_velocity = spec.servo_max_velocity;
        self.spec.normal_stress_kpa = spec.normal_stress_kpa;
        self.spec.shear_velocity = spec.shear_velocity;
        self.spec.shear_displacement = spec.shear_displacement;
        self.spec.area_correction = spec.area_correction;
    }

    fn resume_preparation(&mut self, loaded: &LoadedScenario, world: &mut World) {
        if let Some(held) = self.test_laws.as_mut() {
            held.resume(loaded, world);
        }
    }

    fn drive(&mut self, world: &mut World) {
        let energy = world.stones.kinetic_energy();
        self.peak_kinetic = self.peak_kinetic.max(energy);
        let elapsed = world.time - self.phase_start;
        let ratio = self.spec.rest_kinetic_ratio;
        match self.phase {
            Phase::Settle => {
                let settled = rest::at_rest(energy, self.peak_kinetic, ratio, elapsed, 0.05 * self.spec.settle_time);
                if settled || elapsed >= self.spec.settle_time {
                    self.phase = Phase::Compact;
                    self.phase_start = world.time;
                    self.lower_plate_onto_pack(world);
                }
            }
            Phase::Compact => {
                self.plate.drive(world);
                let error = (self.plate.stress(world) - self.plate.servo.target).abs() / self.plate.servo.target;
                self.steady_for = if error < self.spec.stress_tolerance { self.steady_for + world.dt } else { 0.0 };
                let quiet = rest::at_rest(energy, self.peak_kinetic, ratio, elapsed, 0.0);
                if self.steady_for > 0.02 && quiet {
                    if let Some(laws) = self.test_laws.take() {
                        laws.release(world);
                    }
                    self.phase = Phase::Shear;
                    self.phase_start = world.time;
                    self.plate_z0 = self.plate_z(world);
                    self.half_x0 = world.structures.body(self.moving()).position().translation.x;
                }
            }
            Phase::Shear => {
                self.plate.drive(world);
                let v = Vec3::new(self.spec.shear_velocity, 0.0, 0.0);
                world.structures.set_velocity(self.moving(), v, Vec3::ZERO);
                if self.spec.moving_half == Half::Lower
                    && let Some(b) = self.block
                {
                    world.structures.set_velocity(b, v, Vec3::ZERO);
                }
                if self.shear_displacement(world) >= self.spec.shear_displacement {
                    self.phase = Phase::Done;
                    world.structures.set_velocity(self.moving(), Vec3::ZERO, Vec3::ZERO);
                    if let Some(b) = self.block {
                        world.structures.set_velocity(b, Vec3::ZERO, Vec3::ZERO);
                    }
                }
            }
            // The servo keeps holding the normal stress, as a lab's does.
            Phase::Done => self.plate.drive(world),
        }
    }

    /// True once, when the specimen is compacted and shearing starts.
    fn specimen_ready(&mut self) -> bool {
        self.announced.first_time(self.phase >= Phase::Shear)
    }

    fn channels(&self) -> Vec<Channel> {
        vec![
            SHEAR_DISPLACEMENT.channel(),
            SHEAR_STRESS.channel(),
            NORMAL_STRESS.channel(),
            TARGET_NORMAL_STRESS.channel(),
            VERTICAL_DISPLACEMENT.channel(),
            COORDINATION_NUMBER.channel(),
            Channel::dimensionless("contacts"),
            Channel::new("max_contact_force", "N"),
            Channel::new("mean_contact_force", "N"),
            POROSITY.channel(),
        ]
    }

    /// A row while shearing; None before.
    fn sample(&mut self, world: &World) -> Option<Vec<Real>> {
        if self.phase < Phase::Shear {
            return None;
        }
        let u = self.shear_displacement(world);
        let tau = self.shear_stress(world, u);
        let sigma = self.plate.stress(world);
        let dz = self.plate_z(world) - self.plate_z0;
        // The curve (peak, residual, servo accuracy) is the shearing; rows
        // after the half has stopped are in the series only.
        if self.phase == Phase::Shear {
            self.curve.push([u, tau, sigma, dz]);
        }
        let c = sense::contact_stats(world);
        Some(vec![
            1e3 * u,
            1e-3 * tau,
            1e-3 * sigma,
            self.spec.normal_stress_kpa,
            1e3 * dz,
            c.coordination,
            c.contacts as Real,
            c.max_normal_force,
            c.mean_normal_force,
            self.porosity(world),
        ])
    }

    fn done(&self, _world: &World) -> bool {
        self.phase == Phase::Done
    }

    fn summary(&self, world: &World) -> serde_json::Value {
        let peak = self.curve.iter().cloned().fold(None, |best: Option<[Real; 4]>, row| match best {
            Some(b) if b[1] >= row[1] => Some(b),
            _ => Some(row),
        });
        let tail: Vec<&[Real; 4]> = self.curve.iter().filter(|r| r[0] >= 0.9 * self.spec.shear_displacement).collect();
        let residual =
            if tail.is_empty() { None } else { Some(tail.iter().map(|r| r[1]).sum::<Real>() / tail.len() as Real) };
        // Servo accuracy after the first tenth of the displacement.
        let late: Vec<Real> =
            self.curve.iter().filter(|r| r[0] >= 0.1 * self.spec.shear_displacement).map(|r| r[2]).collect();
        let target = 1e3 * self.spec.normal_stress_kpa;
        let worst = late.iter().map(|s| (s - target).abs() / target).fold(0.0, Real::max);
        let sigma = peak.map(|p| p[2]).unwrap_or(target);
        serde_json::json!({
            "phase": format!("{:?}", self.phase),
            "stones": world.stones.len(),
            "normal_stress_target_kPa": self.spec.normal_stress_kpa,
            "peak_shear_stress_kPa": peak.map(|p| 1e-3 * p[1]),
            "shear_displacement_at_peak_mm": peak.map(|p| 1e3 * p[0]),
            "residual_shear_stress_kPa": residual.map(|r| 1e-3 * r),
            "peak_friction_angle_deg": peak.map(|p| (p[1] / sigma).atan().to_degrees()),
            "max_dilation_mm": self.curve.iter().map(|r| 1e3 * r[3]).fold(None, |m: Option<Real>, v| Some(m.map_or(v, |m| m.max(v)))),
            "normal_stress_worst_deviation": if late.is_empty() { None } else { Some(worst) },
            "porosity": self.porosity(world),
            "broken_bonds": world.broken_bonds(),
        })
    }

    fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec {
                file: "shear_stress.svg".into(),
                title: "Shear stress".into(),
                x: "shear_displacement_mm".into(),
                y: vec!["shear_stress_kPa".into(), "normal_stress_kPa".into()],
            },
            PlotSpec {
                file: "dilation.svg".into(),
                title: "Vertical displacement of the top plate".into(),
                x: "shear_displacement_mm".into(),
                y: vec!["vertical_displacement_mm".into()],
            },
        ]
    }

    fn fixed_comparison() -> Option<&'static Comparable> {
        Some(&COMPARISON)
    }

    fn curve_key_value(spec: &Self::Spec) -> Option<Real> {
        Some(spec.normal_stress_kpa)
    }

    fn wall_material(spec: &Self::Spec) -> Option<&str> {
        Some(&spec.wall_material)
    }
}
