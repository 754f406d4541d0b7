//! Angle of repose by a lifted cylinder (the calibration of seed 000 §2.2, as
//! EDEM's and PFC's repose examples do it): stones fill an upright cylinder
//! standing on a floor and settle; the cylinder is lifted at a constant speed
//! until its rim clears the highest stone; the heap spreads and comes to
//! rest; the angle is read off the heap's surface.
//!
//! The cylinder is a kinematic ring of `segments` cuboids whose inner faces
//! form a regular polygon of apothem `cylinder_radius` about the z axis
//! (x = y = 0), from the floor z = 0 to `cylinder_height`. The floor is a
//! fixed half-space z >= 0 of `floor_material`; its roughness is its pair law
//! (a high sliding and rolling friction with the stones keeps the heap's base
//! from rolling away, as a glued layer of stones would).
//!
//! How the angle is measured (`HeapProfile::measure`):
//! 1. Surface points. Around the axis, rings of width d (the mean ball
//!    diameter) are cut into cells about 2 d long; a cell's surface point is
//!    its highest ball top (radius of the ball's centre from the axis, z + r).
//! 2. Heap radius R. Going outwards ring by ring, the heap ends at the first
//!    ring whose cells' mean surface height (empty cells count as the floor)
//!    is below `toe_height` d (default 1.5 d): a skirt one stone thick and
//!    strays on the floor are not heap.
//! 3. Fit. A least-squares line z = a + b r through the surface points with
//!    `fit_range` (default 0.2 .. 0.8) x R; repose angle = atan(-b), with the
//!    fit's R^2. The inner fifth (the rounded apex) and the toe are left out.
//!    The heap height is the highest ball top within R; the fitted line meets
//!    the floor at r = -a / b (`fit_base_radius_mm`).

use super::contract::RigContract;
use super::parts::cuboid;
use super::rest;
use super::{Announced, PlotSpec};
use crate::error::InputResult;
use crate::math::{Pose, Quat, Real, Vec3};
use crate::output::channel::Channel;
use crate::scenario::rig_spec::ReposeSpec;
use crate::scenario::{BuiltWorld, LoadedScenario};
use crate::world::World;
use crate::world::structures::Motion;
use rapier3d_f64::geometry::SharedShape;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Phase {
    Settle,
    Lift,
    Heap,
    Done,
}

/// The heap's shape as measured (see the module comment).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct HeapProfile {
    /// Mean ball diameter, m (the cell size).
    pub cell: Real,
    /// Heap radius R, m.
    pub radius: Real,
    /// Highest ball top within R, m.
    pub height: Real,
    /// Fitted line z = intercept + slope r (None with fewer than 3 points).
    pub slope: Option<Real>,
    pub intercept: Option<Real>,
    pub r_squared: Option<Real>,
    pub fit_points: usize,
    /// Surface points [r, z] within R, m, by increasing r.
    pub surface: Vec<[Real; 2]>,
}

impl HeapProfile {
    /// Measures the heap of balls around the z axis.
    pub fn measure(world: &World, fit_range: [Real; 2], toe_height: Real) -> HeapProfile {
        let s = &world.stones;
        if s.ball_count() == 0 {
            return HeapProfile::default();
        }
        let cell = 2.0 * s.ball_radius.iter().sum::<Real>() / s.ball_count() as Real;
        // Highest ball per polar cell (ring, sector): [r, top].
        let sectors = |ring: usize| ((PI * (ring as Real + 0.5)).floor() as usize).max(1);
        let mut cells: BTreeMap<(usize, usize), [Real; 2]> = BTreeMap::new();
        for (p, &radius) in s.ball_position.iter().zip(&s.ball_radius) {
            let r = p.x.hypot(p.y);
            let ring = (r / cell) as usize;
            let n = sectors(ring);
            let angle = p.y.atan2(p.x) + PI;
            let sector = ((angle / (2.0 * PI) * n as Real) as usize).min(n - 1);
            let top = p.z + radius;
            let entry = cells.entry((ring, sector)).or_insert([r, top]);
            if top > entry[1] {
                *entry = [r, top];
            }
        }
        // The heap ends at the first ring whose mean surface is below the toe height.
        let mut ring_sum: BTreeMap<usize, Real> = BTreeMap::new();
        for (&(ring, _), point) in &cells {
            *ring_sum.entry(ring).or_default() += point[1].max(0.0);
        }
        let mut rings = 0;
        while ring_sum.get(&rings).is_some_and(|sum| sum / sectors(rings) as Real >= toe_height * cell) {
            rings += 1;
        }
        let radius = rings as Real * cell;
        let mut surface: Vec<[Real; 2]> = cells.values().filter(|p| p[0] < radius).cloned().collect();
        surface.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let height = surface.iter().map(|p| p[1]).fold(0.0, Real::max);
        let fitted: Vec<[Real; 2]> = surface
            .iter()
            .filter(|p| p[0] >= fit_range[0] * radius && p[0] <= fit_range[1] * radius)
            .cloned()
            .collect();
        let (slope, intercept, r_squared) = match line_fit(&fitted) {
            Some((a, b, r2)) => (Some(b), Some(a), Some(r2)),
            None => (None, None, None),
        };
        HeapProfile { cell, radius, height, slope, intercept, r_squared, fit_points: fitted.len(), surface }
    }

    /// atan(-slope), degrees.
    pub fn angle_deg(&self) -> Option<Real> {
        self.slope.map(|b| (-b).atan().to_degrees())
    }

    /// Where the fitted line meets the floor, m.
    pub fn base_radius(&self) -> Option<Real> {
        match (self.intercept, self.slope) {
            (Some(a), Some(b)) if b < 0.0 => Some(-a / b),
            _ => None,
        }
    }
}

/// Kinetic energy of the stones' translation, J (the rest criteria of the
/// calibration rigs: spin about a contact normal meets no resistance and can
/// persist in a pack at rest).
pub fn translational_energy(world: &World) -> Real {
    let s = &world.stones;
    s.mass.iter().zip(&s.velocity).map(|(m, v)| 0.5 * m * v.length_squared()).sum()
}

/// Least squares z = a + b r: (a, b, R^2), or None for fewer than 3 points
/// or no spread in r.
pub fn line_fit(points: &[[Real; 2]]) -> Option<(Real, Real, Real)> {
    let n = points.len() as Real;
    if points.len() < 3 {
        return None;
    }
    let (mr, mz) = (points.iter().map(|p| p[0]).sum::<Real>() / n, points.iter().map(|p| p[1]).sum::<Real>() / n);
    let srr: Real = points.iter().map(|p| (p[0] - mr).powi(2)).sum();
    let srz: Real = points.iter().map(|p| (p[0] - mr) * (p[1] - mz)).sum();
    let szz: Real = points.iter().map(|p| (p[1] - mz).powi(2)).sum();
    if srr <= 0.0 {
        return None;
    }
    let b = srz / srr;
    let a = mz - b * mr;
    let r2 = if szz > 0.0 { srz * srz / (srr * szz) } else { 1.0 };
    Some((a, b, r2))
}

/// The rig's state (checkpointed).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Repose {
    pub spec: ReposeSpec,
    pub phase: Phase,
    cylinder: usize,
    phase_start: Real,
    /// Peak kinetic energy of the pour (settling) and of the collapse (lift
    /// and heap), J.
    peak_pour: Real,
    peak_collapse: Real,
    /// Time the cylinder came clear, s.
    clear_time: Option<Real>,
    announced: Announced,
}

impl Repose {
    /// How far the cylinder has been lifted, m.
    fn lift(&self, world: &World) -> Real {
        world.structures.body(self.cylinder).position().translation.z
    }
}

impl RigContract for Repose {
    type Spec = ReposeSpec;

    fn check(spec: &Self::Spec, loaded: &LoadedScenario) -> InputResult<()> {
        spec.check(loaded)?;
        spec.check_fills(loaded)
    }

    fn new(loaded: &LoadedScenario, built: &mut BuiltWorld, spec: &ReposeSpec) -> InputResult<Self> {
        spec.check(loaded)?;
        let material = |name: &str| built.material(name).expect("checked: a material");
        let (wall, floor) = (material(&spec.wall_material), material(&spec.floor_material));
        let world = &mut built.world;
        world.add_structure(
            "floor",
            Motion::Fixed,
            Pose::IDENTITY,
            vec![(SharedShape::halfspace(Vec3::Z), Pose::IDENTITY)],
            floor,
            0.0,
        );
        let (r, h, n) = (spec.cylinder_radius, spec.cylinder_height, spec.segments);
        let thickness = 0.2 * r;
        // Each segment's inner face spans its polygon side; the outer corners
        // overlap the neighbours' so the ring has no slit.
        let half_side = (r + thickness) * (PI / n as Real).tan();
        let parts = (0..n)
            .map(|k| {
                let angle = 2.0 * PI * k as Real / n as Real;
                let rotation = Quat::from_rotation_z(angle);
                let centre = rotation * Vec3::new(r + 0.5 * thickness, 0.0, 0.5 * h);
                let (shape, _) = cuboid(Vec3::ZERO, Vec3::new(0.5 * thickness, half_side, 0.5 * h));
                (shape, Pose::from_parts(centre, rotation))
            })
            .collect();
        let cylinder = world.add_structure("cylinder", Motion::Kinematic, Pose::IDENTITY, parts, wall, 0.0);
        Ok(Repose {
            spec: spec.clone(),
            phase: Phase::Settle,
            cylinder,
            phase_start: 0.0,
            peak_pour: 0.0,
            peak_collapse: 0.0,
            clear_time: None,
            announced: Announced::default(),
        })
    }

    /// Takes the lifting and measuring parameters of `spec`, keeping the
    /// filled cylinder (what-if runs from specimen.bin: other lift speed, or
    /// other laws such as rolling resistance).
    fn reconfigure(&mut self, spec: &ReposeSpec) {
        self.spec.lift_speed = spec.lift_speed;
        self.spec.lift_clearance = spec.lift_clearance;
        self.spec.heap_time = spec.heap_time;
        self.spec.rest_kinetic_ratio = spec.rest_kinetic_ratio;
        self.spec.fit_range = spec.fit_range;
        self.spec.toe_height = spec.toe_height;
    }

    fn drive(&mut self, world: &mut World) {
        // Translational energy: a sphere spinning about the vertical on the
        // floor (nothing resists twisting) would keep the total from falling.
        let energy = translational_energy(world);
        let elapsed = world.time - self.phase_start;
        match self.phase {
            Phase::Settle => {
                self.peak_pour = self.peak_pour.max(energy);
                let ratio = self.spec.rest_kinetic_ratio;
                let at_rest = rest::at_rest(energy, self.peak_pour, ratio, elapsed, 0.1 * self.spec.settle_time);
                if at_rest || elapsed >= self.spec.settle_time {
                    self.phase = Phase::Lift;
                    self.phase_start = world.time;
                }
            }
            Phase::Lift => {
                self.peak_collapse = self.peak_collapse.max(energy);
                let s = &world.stones;
                let top = s.ball_position.iter().zip(&s.ball_radius).map(|(p, r)| p.z + r).fold(0.0, Real::max);
                if self.lift(world) > top + self.spec.lift_clearance {
                    world.structures.set_velocity(self.cylinder, Vec3::ZERO, Vec3::ZERO);
                    // Clear of every stone: it takes no more contacts.
                    world.set_structure_enabled(self.cylinder, false);
                    self.phase = Phase::Heap;
                    self.phase_start = world.time;
                    self.clear_time = Some(world.time);
                } else {
                    world.structures.set_velocity(self.cylinder, Vec3::new(0.0, 0.0, self.spec.lift_speed), Vec3::ZERO);
                }
            }
            Phase::Heap => {
                self.peak_collapse = self.peak_collapse.max(energy);
                let ratio = self.spec.rest_kinetic_ratio;
                let at_rest = rest::at_rest(energy, self.peak_collapse, ratio, elapsed, 0.1 * self.spec.heap_time);
                if at_rest || elapsed >= self.spec.heap_time {
                    self.phase = Phase::Done;
                }
            }
            Phase::Done => {}
        }
    }

    /// True once, when the column has settled and lifting begins.
    fn specimen_ready(&mut self) -> bool {
        self.announced.first_time(self.phase >= Phase::Lift)
    }

    fn channels(&self) -> Vec<Channel> {
        vec![
            Channel::new("cylinder_lift", "mm"),
            Channel::new("heap_height", "mm"),
            Channel::new("heap_radius", "mm"),
            Channel::new("repose_angle", "deg"),
            Channel::new("kinetic_energy", "J"),
        ]
    }

    /// A row from the start of lifting on; None while the column settles.
    fn sample(&mut self, world: &World) -> Option<Vec<Real>> {
        if self.phase < Phase::Lift {
            return None;
        }
        let profile = HeapProfile::measure(world, self.spec.fit_range, self.spec.toe_height);
        Some(vec![
            1e3 * self.lift(world),
            1e3 * profile.height,
            1e3 * profile.radius,
            // 0 while no slope can be fitted (series hold finite numbers only).
            profile.angle_deg().unwrap_or(0.0),
            world.stones.kinetic_energy(),
        ])
    }

    fn done(&self, _world: &World) -> bool {
        self.phase == Phase::Done
    }

    fn summary(&self, world: &World) -> serde_json::Value {
        let profile = HeapProfile::measure(world, self.spec.fit_range, self.spec.toe_height);
        let energy = world.stones.kinetic_energy();
        serde_json::json!({
            "phase": format!("{:?}", self.phase),
            "stones": world.stones.len(),
            "repose_angle_deg": profile.angle_deg(),
            "fit_r_squared": profile.r_squared,
            "fit_points": profile.fit_points,
            "heap_height_mm": 1e3 * profile.height,
            "heap_radius_mm": 1e3 * profile.radius,
            "fit_base_radius_mm": profile.base_radius().map(|r| 1e3 * r),
            "cell_size_mm": 1e3 * profile.cell,
            "cylinder_lift_mm": 1e3 * self.lift(world),
            "cylinder_clear_time_s": self.clear_time,
            "kinetic_energy_J": energy,
            "translational_energy_over_collapse_peak": if self.peak_collapse > 0.0 { translational_energy(world) / self.peak_collapse } else { 0.0 },
            "method": format!(
                "highest ball top per polar cell (rings of one mean ball diameter, cells ~2 diameters long) about the \
                 cylinder axis; heap radius where a ring's mean surface falls below {} diameters; least-squares line \
                 z = a + b r over {}..{} of the heap radius; angle = atan(-b)",
                self.spec.toe_height, self.spec.fit_range[0], self.spec.fit_range[1]
            ),
            "surface_mm": profile.surface.iter().map(|p| [1e3 * p[0], 1e3 * p[1]]).collect::<Vec<_>>(),
        })
    }

    fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec {
                file: "heap.svg".into(),
                title: "Heap height and radius".into(),
                x: "time_s".into(),
                y: vec!["cylinder_lift_mm".into(), "heap_height_mm".into(), "heap_radius_mm".into()],
            },
            PlotSpec {
                file: "repose_angle.svg".into(),
                title: "Angle of repose".into(),
                x: "time_s".into(),
                y: vec!["repose_angle_deg".into()],
            },
        ]
    }

    fn wall_material(spec: &Self::Spec) -> Option<&str> {
        Some(&spec.wall_material)
    }
}
