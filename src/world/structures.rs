//! Structures: box walls, plates, sleepers and rails as rapier rigid bodies.
//! rapier integrates them (fixed, kinematic velocity-driven, or dynamic under
//! gravity, stone contacts and driver loads, with joints if a rig adds them);
//! their colliders carry the contact geometry but take part in no rapier
//! contact (empty interaction groups), because every DEM contact is ours,
//! unless a rig lets two structures meet through rapier (rails on sleepers).

use crate::contact::surface::SurfaceGeometry;
use crate::math::{Pose, Real, Vec3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

/// How a structure moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Never moves (box floor, walls).
    Fixed,
    /// Moves with the velocity a driver sets (shear box half, servo plate).
    Kinematic,
    /// Moves under gravity, stone contacts and the driver's load (sleeper).
    Dynamic,
}

/// One structure and the loads on it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Structure {
    pub name: String,
    pub body: RigidBodyHandle,
    pub material: u16,
    pub motion: Motion,
    /// Surfaces of this structure: `first_surface..first_surface + surface_count`.
    pub first_surface: usize,
    pub surface_count: usize,
    /// Disabled structures take no contacts (e.g. STPT end walls removed).
    /// Read through `enabled()`; set through `World::set_structure_enabled`,
    /// which records the change.
    pub(super) enabled: bool,
    /// Load a driver applies this step (dynamic structures), N and N m.
    pub applied_force: Vec3,
    pub applied_torque: Vec3,
    /// Force and torque about the centre of mass that the stones exerted on
    /// the structure in the last step.
    pub contact_force: Vec3,
    pub contact_torque: Vec3,
}

/// A collider of a structure.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Surface {
    pub structure: u32,
    pub collider: ColliderHandle,
}

/// A surface at the current step, for contact evaluation.
#[derive(Clone)]
pub struct SurfaceFrame {
    pub shape: SharedShape,
    pub pose: Pose,
    pub geometry: SurfaceGeometry,
    pub linvel: Vec3,
    pub angvel: Vec3,
    pub centre_of_mass: Vec3,
    /// Mass of a dynamic structure (infinite otherwise), kg.
    pub mass: Real,
    pub structure: u32,
    pub material: u16,
    pub enabled: bool,
}

impl SurfaceFrame {
    /// Velocity of the structure's material point at `x`.
    #[inline]
    pub fn velocity_at(&self, x: Vec3) -> Vec3 {
        self.linvel + self.angvel.cross(x - self.centre_of_mass)
    }
}

/// All structures and the rapier world that steps them.
#[derive(Serialize, Deserialize)]
pub struct Structures {
    pub physics: PhysicsWorld,
    pub list: Vec<Structure>,
    pub surfaces: Vec<Surface>,
}

impl Default for Structures {
    fn default() -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vec3::ZERO;
        Structures { physics, list: Vec::new(), surfaces: Vec::new() }
    }
}

impl Structure {
    /// Whether it takes contacts with the stones.
    pub fn enabled(&self) -> bool {
        self.enabled
    }
}

impl Structures {
    /// Adds a structure with one or more colliders (shape and pose relative to
    /// the body). Dynamic bodies get their mass from the colliders at `density`.
    pub fn add(
        &mut self,
        name: &str,
        motion: Motion,
        pose: Pose,
        parts: Vec<(SharedShape, Pose)>,
        material: u16,
        density: Real,
    ) -> usize {
        let builder = match motion {
            Motion::Fixed => RigidBodyBuilder::fixed(),
            Motion::Kinematic => RigidBodyBuilder::kinematic_velocity_based(),
            Motion::Dynamic => RigidBodyBuilder::dynamic(),
        };
        let body = self.physics.insert_body(builder.pose(pose).can_sleep(false));
        let index = self.list.len();
        let first_surface = self.surfaces.len();
        for (shape, local) in parts {
            let collider = ColliderBuilder::new(shape)
                .position(local)
                .density(density)
                .collision_groups(InteractionGroups::none())
                .solver_groups(InteractionGroups::none())
                .build();
            let handle = self.physics.insert_collider(collider, Some(body));
            self.surfaces.push(Surface { structure: index as u32, collider: handle });
        }
        self.list.push(Structure {
            name: name.to_string(),
            body,
            material,
            motion,
            first_surface,
            surface_count: self.surfaces.len() - first_surface,
            enabled: true,
            applied_force: Vec3::ZERO,
            applied_torque: Vec3::ZERO,
            contact_force: Vec3::ZERO,
            contact_torque: Vec3::ZERO,
        });
        index
    }

    /// Index of the structure called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.list.iter().position(|s| s.name == name)
    }

    pub fn body(&self, structure: usize) -> &RigidBody {
        &self.physics.bodies[self.list[structure].body]
    }

    pub fn body_mut(&mut self, structure: usize) -> &mut RigidBody {
        let handle = self.list[structure].body;
        &mut self.physics.bodies[handle]
    }

    /// Lets the structure's colliders meet, in rapier's own (rigid) contact
    /// solver, the colliders of structures whose groups pass `groups`' test.
    pub fn meet_in_rapier(&mut self, structure: usize, groups: InteractionGroups, friction: Real) {
        let s = &self.list[structure];
        for surface in &self.surfaces[s.first_surface..s.first_surface + s.surface_count] {
            let collider = &mut self.physics.colliders[surface.collider];
            collider.set_collision_groups(groups);
            collider.set_solver_groups(groups);
            collider.set_friction(friction);
            collider.set_restitution(0.0);
        }
    }

    /// Force that rapier's contacts between two structures' colliders
    /// exerted in the last step of `dt`, on `a`, N (zero where they do not touch).
    pub fn rapier_contact_force(&self, a: usize, b: usize, dt: Real) -> Vec3 {
        let (sa, sb) = (&self.list[a], &self.list[b]);
        let mut impulse = Vec3::ZERO;
        for ca in &self.surfaces[sa.first_surface..sa.first_surface + sa.surface_count] {
            for cb in &self.surfaces[sb.first_surface..sb.first_surface + sb.surface_count] {
                if let Some(pair) = self.physics.narrow_phase.contact_pair(ca.collider, cb.collider) {
                    // The pair's impulse pushes its first collider's body away from the second.
                    let sign = if pair.collider1 == ca.collider { -1.0 } else { 1.0 };
                    impulse += sign * pair.total_impulse();
                }
            }
        }
        impulse / dt
    }

    /// Sets the velocity of a kinematic structure.
    pub fn set_velocity(&mut self, structure: usize, linvel: Vec3, angvel: Vec3) {
        let body = self.body_mut(structure);
        body.set_linvel(linvel, true);
        body.set_angvel(angvel, true);
    }

    /// Advances every structure by `dt` with the loads of the last step.
    pub fn step(&mut self, dt: Real, gravity: Vec3) {
        for s in &self.list {
            if s.motion == Motion::Dynamic {
                let body = &mut self.physics.bodies[s.body];
                body.reset_forces(true);
                body.reset_torques(true);
                body.add_force(s.contact_force + s.applied_force, true);
                body.add_torque(s.contact_torque + s.applied_torque, true);
            }
        }
        self.physics.gravity = gravity;
        self.physics.integration_parameters.dt = dt;
        self.physics.step();
    }

    /// Every surface at the current pose.
    pub fn frames(&self) -> Vec<SurfaceFrame> {
        self.surfaces
            .iter()
            .map(|surface| {
                let structure = &self.list[surface.structure as usize];
                let body = &self.physics.bodies[structure.body];
                let collider = &self.physics.colliders[surface.collider];
                SurfaceFrame {
                    shape: collider.shared_shape().clone(),
                    pose: *collider.position(),
                    geometry: SurfaceGeometry::new(collider.shared_shape(), collider.position()),
                    linvel: body.linvel(),
                    angvel: body.angvel(),
                    centre_of_mass: body.center_of_mass(),
                    mass: if structure.motion == Motion::Dynamic { body.mass() } else { Real::INFINITY },
                    structure: surface.structure,
                    material: structure.material,
                    enabled: structure.enabled,
                }
            })
            .collect()
    }
}
