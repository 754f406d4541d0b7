//! The stones: rigid bodies made of one or more balls, stored as flat arrays
//! and integrated by us (velocity Verlet, as LIGGGHTS `nve/sphere` and
//! `multisphere`). rapier steps the structures; its per-body step overhead
//! (~0.3 us, docs/design.md §2) is twice LIGGGHTS' whole particle-step, so the
//! thousands of stones live here and only meet rapier bodies through contacts.

use crate::math::{Quat, Real, Vec3};
use crate::shape::ShapeTemplate;
use crate::team::{Team, part_len};
use serde::{Deserialize, Serialize};

/// All stones: per-body state, and per-ball geometry (balls of body b are
/// `ball_start[b]..ball_start[b + 1]`).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Stones {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub orientation: Vec<Quat>,
    pub angular_velocity: Vec<Vec3>,
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
    pub mass: Vec<Real>,
    /// Principal moments of inertia, body frame, kg m^2.
    pub inertia: Vec<Vec3>,
    /// Index of the body's shape template in the world's template list.
    pub shape: Vec<u32>,
    pub material: Vec<u16>,
    pub ball_start: Vec<u32>,

    pub ball_position: Vec<Vec3>,
    pub ball_radius: Vec<Real>,
    pub ball_body: Vec<u32>,
    /// Ball centre in the body frame.
    pub ball_offset: Vec<Vec3>,
    pub ball_material: Vec<u16>,
    /// Mass of the ball's body (contact damping uses the body's mass, as
    /// LIGGGHTS multisphere).
    pub ball_body_mass: Vec<Real>,
    /// Rolling inertia of the ball about its contact: I_body + m r^2.
    pub ball_rolling_inertia: Vec<Real>,
    /// Some body has several balls, an off-centre one or unequal principal
    /// moments (else ball k is body k's centre, its orientation enters no
    /// force, and a step updates both in one pass).
    #[serde(default)]
    pub clumped: bool,
}

/// Initial state of a new stone.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Placement {
    pub position: Vec3,
    pub orientation: Quat,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
}

impl Placement {
    pub fn at_rest(position: Vec3, orientation: Quat) -> Self {
        Placement { position, orientation, velocity: Vec3::ZERO, angular_velocity: Vec3::ZERO }
    }
}

impl Stones {
    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    pub fn ball_count(&self) -> usize {
        self.ball_radius.len()
    }

    /// Adds a stone of `template` (index `shape`) with the given density.
    pub fn add(&mut self, template: &ShapeTemplate, shape: u32, material: u16, density: Real, at: Placement) -> usize {
        let body = self.len();
        let mass = density * template.volume;
        let inertia = density * template.principal_inertia_per_density;
        self.position.push(at.position);
        self.velocity.push(at.velocity);
        self.orientation.push(at.orientation.normalize());
        self.angular_velocity.push(at.angular_velocity);
        self.force.push(Vec3::ZERO);
        self.torque.push(Vec3::ZERO);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.shape.push(shape);
        self.material.push(material);
        if self.ball_start.is_empty() {
            self.ball_start.push(0);
        }
        self.clumped |= template.spheres.len() != 1 || template.spheres[0].centre != Vec3::ZERO || !isotropic(inertia);
        let mean_inertia = (inertia.x + inertia.y + inertia.z) / 3.0;
        for sphere in &template.spheres {
            self.ball_position.push(at.position + at.orientation * sphere.centre);
            self.ball_radius.push(sphere.radius);
            self.ball_body.push(body as u32);
            self.ball_offset.push(sphere.centre);
            self.ball_material.push(material);
            self.ball_body_mass.push(mass);
            let lever = sphere.centre.length() + sphere.radius;
            self.ball_rolling_inertia.push(mean_inertia + mass * lever * lever);
        }
        self.ball_start.push(self.ball_radius.len() as u32);
        body
    }

    /// Appends a copy of `other`'s body `b` with its balls, bit for bit.
    pub fn push_copy(&mut self, other: &Stones, b: usize) -> usize {
        let body = self.len();
        self.position.push(other.position[b]);
        self.velocity.push(other.velocity[b]);
        self.orientation.push(other.orientation[b]);
        self.angular_velocity.push(other.angular_velocity[b]);
        self.force.push(other.force[b]);
        self.torque.push(other.torque[b]);
        self.mass.push(other.mass[b]);
        self.inertia.push(other.inertia[b]);
        self.shape.push(other.shape[b]);
        self.material.push(other.material[b]);
        if self.ball_start.is_empty() {
            self.ball_start.push(0);
        }
        let balls = other.ball_start[b] as usize..other.ball_start[b + 1] as usize;
        self.clumped |=
            balls.len() != 1 || other.ball_offset[balls.start] != Vec3::ZERO || !isotropic(other.inertia[b]);
        for k in balls {
            self.ball_position.push(other.ball_position[k]);
            self.ball_radius.push(other.ball_radius[k]);
            self.ball_body.push(body as u32);
            self.ball_offset.push(other.ball_offset[k]);
            self.ball_material.push(other.ball_material[k]);
            self.ball_body_mass.push(other.ball_body_mass[k]);
            self.ball_rolling_inertia.push(other.ball_rolling_inertia[k]);
        }
        self.ball_start.push(self.ball_radius.len() as u32);
        body
    }

    /// Places every ball at its body's current pose; returns the largest
    /// distance any ball has moved from `reference` (infinite if the
    /// reference does not list every ball). The balls are cut into `parts`
    /// parts run on `team`.
    pub fn update_balls(&mut self, reference: &[Vec3], team: &Team, parts: usize) -> Real {
        let (position, orientation, start) = (&self.position, &self.orientation, &self.ball_start);
        let compare = reference.len() == self.ball_position.len();
        let len = part_len(self.ball_position.len(), parts);
        let items: Vec<_> = self
            .ball_position
            .chunks_mut(len)
            .zip(self.ball_body.chunks(len).zip(self.ball_offset.chunks(len)))
            .enumerate()
            .collect();
        let moved2 = team.map(items, |(part, (balls, (bodies, offsets)))| {
            let mut moved2: Real = 0.0;
            for (k, (p, (&b, offset))) in balls.iter_mut().zip(bodies.iter().zip(offsets)).enumerate() {
                let b = b as usize;
                *p = if start[b + 1] - start[b] == 1 && *offset == Vec3::ZERO {
                    position[b]
                } else {
                    position[b] + orientation[b] * *offset
                };
                let d2 = if compare { p.distance_squared(reference[part * len + k]) } else { Real::INFINITY };
                moved2 = moved2.max(d2);
            }
            moved2
        });
        moved2.into_iter().fold(0.0, Real::max).sqrt()
    }

    /// The opening half of a velocity-Verlet step for stones that are single
    /// centred balls, with the balls' update in the same pass: returns the
    /// first body whose state is no longer finite and the fastest drift
    /// speed (the neighbour list bounds how far balls have moved with it, so
    /// this pass need not read the list's reference positions). Their
    /// orientation is not advanced: it enters none of their forces (as
    /// LIGGGHTS' `nve/sphere`, which does not track it either). Their force
    /// and torque are left at zero for the force pass to sum into.
    pub fn begin_step_single_balls(&mut self, dt: Real, team: &Team, parts: usize) -> (Option<usize>, Real) {
        debug_assert!(!self.clumped);
        let (mass, inertia) = (&self.mass, &self.inertia);
        let len = part_len(self.position.len(), parts);
        let items: Vec<_> = self
            .position
            .chunks_mut(len)
            .zip(self.velocity.chunks_mut(len).zip(self.angular_velocity.chunks_mut(len)))
            .zip(self.ball_position.chunks_mut(len).zip(self.force.chunks_mut(len).zip(self.torque.chunks_mut(len))))
            .enumerate()
            .collect();
        let parts = team.map(items, |(part, ((xs, (vs, ws)), (balls, (fs, ts))))| {
            let (mut bad, mut speed2): (Option<usize>, Real) = (None, 0.0);
            let bodies = xs
                .iter_mut()
                .zip(vs.iter_mut().zip(ws.iter_mut()))
                .zip(balls.iter_mut().zip(fs.iter_mut().zip(ts.iter_mut())));
            for (k, ((x, (v, w)), (ball, (f, t)))) in bodies.enumerate() {
                let b = part * len + k;
                kick(v, w, *f, *t, mass[b], inertia[b], Quat::IDENTITY, 0.5 * dt);
                // The force pass sums the contacts straight into these.
                (*f, *t) = (Vec3::ZERO, Vec3::ZERO);
                *x += *v * dt;
                *ball = *x;
                if bad.is_none() && !(x.is_finite() && v.is_finite() && w.is_finite()) {
                    bad = Some(b);
                }
                speed2 = speed2.max(v.length_squared());
            }
            (bad, speed2)
        });
        let bad = parts.iter().find_map(|p| p.0);
        (bad, parts.iter().map(|p| p.1).fold(0.0, Real::max).sqrt())
    }

    /// The opening half of a velocity-Verlet step: half kick with the
    /// current forces, then drift. Returns the first body whose state is no
    /// longer finite.
    pub fn begin_step(&mut self, dt: Real, team: &Team, parts: usize) -> Option<usize> {
        let (force, torque, mass, inertia) = (&self.force, &self.torque, &self.mass, &self.inertia);
        let len = part_len(self.position.len(), parts);
        let items: Vec<_> = self
            .position
            .chunks_mut(len)
            .zip(self.orientation.chunks_mut(len))
            .zip(self.velocity.chunks_mut(len).zip(self.angular_velocity.chunks_mut(len)))
            .enumerate()
            .collect();
        let bad = team.map(items, |(part, ((xs, qs), (vs, ws)))| {
            let bodies = xs.iter_mut().zip(qs.iter_mut()).zip(vs.iter_mut().zip(ws.iter_mut()));
            let mut bad = None;
            for (k, ((x, q), (v, w))) in bodies.enumerate() {
                let b = part * len + k;
                kick(v, w, force[b], torque[b], mass[b], inertia[b], *q, 0.5 * dt);
                *x += *v * dt;
                rotate(q, *w, dt);
                if bad.is_none() && !(x.is_finite() && v.is_finite() && w.is_finite()) {
                    bad = Some(b);
                }
            }
            bad
        });
        bad.into_iter().flatten().next()
    }

    /// The height of the highest ball's top, m (None without balls).
    pub fn highest_top(&self) -> Option<Real> {
        let top = self.ball_position.iter().zip(&self.ball_radius).map(|(p, r)| p.z + r);
        top.reduce(Real::max)
    }

    /// Kinetic energy (translational + rotational), J.
    pub fn kinetic_energy(&self) -> Real {
        (0..self.len())
            .map(|b| {
                let q = self.orientation[b];
                let wb = q.inverse() * self.angular_velocity[b];
                0.5 * self.mass[b] * self.velocity[b].length_squared() + 0.5 * wb.dot(self.inertia[b] * wb)
            })
            .sum()
    }
}

/// Half kick of one body: v += h F/m, omega += h I_w^-1 (T - omega x I_w omega).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn kick(v: &mut Vec3, w: &mut Vec3, force: Vec3, torque: Vec3, mass: Real, inertia: Vec3, q: Quat, h: Real) {
    *v += force * (h / mass);
    if isotropic(inertia) {
        *w += torque * (h / inertia.x);
    } else {
        // Euler's equations in the body frame (explicit gyroscopic term).
        let inverse = q.inverse();
        let wb = inverse * *w;
        let tb = inverse * torque;
        let dwb = (tb - wb.cross(inertia * wb)) / inertia;
        *w += q * (dwb * h);
    }
}

/// Whether all principal moments are equal (a sphere's: the body frame's
/// orientation does not matter).
#[inline(always)]
fn isotropic(inertia: Vec3) -> bool {
    inertia.x == inertia.y && inertia.y == inertia.z
}

/// q <- q + dt/2 (omega, 0) q, renormalised: the exponential map to second
/// order in omega dt (~1e-3 per step in DEM), without its sine and cosine.
#[inline(always)]
fn rotate(q: &mut Quat, w: Vec3, dt: Real) {
    if w != Vec3::ZERO {
        let h = 0.5 * dt;
        let spin = Quat::from_xyzw(w.x * h, w.y * h, w.z * h, 0.0);
        *q = (*q + spin * *q).normalize();
    }
}
