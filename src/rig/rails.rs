//! Rails on the sleepers of the cyclic box (seed 004 §3.4): steel cuboids
//! along x, lying across the row of sleepers, loaded by the cyclic load as
//! a body force, so that a sleeper the ballast supports less gets less of
//! the load ("to be able to model unevenly distributed load").
//!
//! Physics choices:
//! - A rail is a free rapier rigid body under gravity, the load and the
//!   stones' contacts (a rail that sinks far enough meets the ballast:
//!   "spheres will deform until the rails reach the track ballast").
//! - Rails rest on the sleepers through rapier's own rigid contacts with
//!   friction (`SEAT_FRICTION`), compression only, as the seed's rails rest
//!   on its sleepers as DEM particles. The seed's seat is a linear spring of
//!   1e9 N/m (Table 3): under its peak load (31 kN a rail on three seats) it
//!   deflects about 10 µm, which is rigid beside millimetres of settlement.
//! - Only rails and sleepers meet in rapier; every other contact is ours.

use crate::math::{Pose, Real, Vec3};
use crate::scenario::rig_spec::{RailsSpec, SleeperRow};
use crate::world::World;
use crate::world::structures::Motion;
use rapier3d_f64::prelude::{Group, InteractionGroups, InteractionTestMode};
use serde::{Deserialize, Serialize};

use super::parts::{cap_downward_speed, cuboid};

/// Sliding friction of a rail on a sleeper's seat (steel on a rail pad).
const SEAT_FRICTION: Real = 0.5;

/// rapier groups: rails meet sleepers, and nothing else meets anything.
const RAIL_GROUPS: InteractionGroups = InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
const SLEEPER_GROUPS: InteractionGroups =
    InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And);

/// The rails in the world, and the sleepers they rest on.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Rails {
    structures: Vec<usize>,
    sleepers: Vec<usize>,
    /// Height of a rail's underside while its body is at the origin, m.
    bottom: Real,
}

impl Rails {
    /// Adds the rails, waiting locked and without stone contacts with their
    /// underside at `wait`, and lets them meet the `sleepers` in rapier.
    pub fn add(
        world: &mut World,
        spec: &RailsSpec,
        row: &SleeperRow,
        sleepers: &[usize],
        material: u16,
        wait: Real,
    ) -> Rails {
        let [lx, ly, lz] = spec.size;
        let first_y = 0.5 * row.box_width - 0.5 * spec.spacing * (spec.count - 1) as Real;
        let structures = (0..spec.count)
            .map(|i| {
                let centre = Vec3::new(0.5 * row.box_length, first_y + i as Real * spec.spacing, wait + 0.5 * lz);
                let part = cuboid(centre, Vec3::new(0.5 * lx, 0.5 * ly, 0.5 * lz));
                let name = format!("rail_{i}");
                let k = world.add_structure(&name, Motion::Dynamic, Pose::IDENTITY, vec![part], material, spec.density);
                world.structures.meet_in_rapier(k, RAIL_GROUPS, SEAT_FRICTION);
                let body = world.structures.body_mut(k);
                body.set_enabled_translations(false, false, false, true);
                body.lock_rotations(true, true);
                world.set_structure_enabled(k, false);
                k
            })
            .collect();
        for &sleeper in sleepers {
            world.structures.meet_in_rapier(sleeper, SLEEPER_GROUPS, SEAT_FRICTION);
        }
        Rails { structures, sleepers: sleepers.to_vec(), bottom: wait }
    }

    /// Puts the rails just above the highest sleeper top (a sleeper's
    /// underside is at `sleeper_bottoms` while its body is at the origin)
    /// and frees them, with stone contacts.
    pub fn place(&self, world: &mut World, sleeper_bottoms: &[Real], sleeper_height: Real, gap: Real) {
        let top = self
            .sleepers
            .iter()
            .zip(sleeper_bottoms)
            .map(|(&k, bottom)| world.structures.body(k).position().translation.z + bottom + sleeper_height)
            .fold(Real::NEG_INFINITY, Real::max);
        for &k in &self.structures {
            let mut pose = *world.structures.body(k).position();
            pose.translation.z = top + gap - self.bottom;
            world.set_structure_pose(k, pose);
            let body = world.structures.body_mut(k);
            body.set_linvel(Vec3::ZERO, true);
            body.set_angvel(Vec3::ZERO, true);
            body.set_enabled_translations(true, true, true, true);
            body.lock_rotations(false, true);
            world.set_structure_enabled(k, true);
        }
    }

    /// Puts `total` (N, downward) on the rails, shared equally, at their centres of mass.
    pub fn push(&self, world: &mut World, total: Real) {
        let share = total / self.structures.len() as Real;
        for &k in &self.structures {
            world.structures.list[k].applied_force = Vec3::new(0.0, 0.0, -share);
        }
    }

    /// Caps the rails' downward speed at `limit` (while they are being lowered).
    pub fn cap_speed(&self, world: &mut World, limit: Real) {
        for &k in &self.structures {
            cap_downward_speed(world, k, limit);
        }
    }

    /// Whether every rail moves slower than `speed`, m/s.
    pub fn still(&self, world: &World, speed: Real) -> bool {
        self.structures.iter().all(|&k| world.structures.body(k).linvel().length() < speed)
    }

    /// Downward force the rails put on each sleeper in the last step, N.
    pub fn seat_loads(&self, world: &World) -> Vec<Real> {
        self.sleepers
            .iter()
            .map(|&sleeper| {
                let on_sleeper: Vec3 = self
                    .structures
                    .iter()
                    .map(|&rail| world.structures.rapier_contact_force(sleeper, rail, world.dt))
                    .sum();
                -on_sleeper.z
            })
            .collect()
    }

    /// Upward force the stones put on the rails in the last step, N.
    pub fn stone_support(&self, world: &World) -> Real {
        self.structures.iter().map(|&k| world.structures.list[k].contact_force.z).sum()
    }

    /// Total mass of the rails, kg.
    pub fn mass(&self, world: &World) -> Real {
        self.structures.iter().map(|&k| world.structures.body(k).mass()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::structures::Structures;

    /// A rigid rail on two narrow fixed seats carries its weight to them by
    /// the lever rule: seats at x = 0.2 and 1.0 m under a rail centred at
    /// 0.5 m take 5/8 and 3/8 of it. The seats are 0.02 m wide, so where in
    /// a seat the force acts moves the shares by at most 0.0125.
    #[test]
    fn a_rail_on_two_seats_shares_its_weight_by_the_lever_rule() {
        let mut s = Structures::default();
        let seat = |s: &mut Structures, x: Real| {
            let part = cuboid(Vec3::new(x, 0.0, 0.0), Vec3::new(0.01, 0.5, 0.1));
            let k = s.add("seat", Motion::Fixed, Pose::IDENTITY, vec![part], 0, 0.0);
            s.meet_in_rapier(k, SLEEPER_GROUPS, SEAT_FRICTION);
            k
        };
        let (a, b) = (seat(&mut s, 0.2), seat(&mut s, 1.0));
        let part = cuboid(Vec3::new(0.5, 0.0, 0.1505), Vec3::new(0.6, 0.05, 0.05));
        let rail = s.add("rail", Motion::Dynamic, Pose::IDENTITY, vec![part], 0, 7850.0);
        s.meet_in_rapier(rail, RAIL_GROUPS, SEAT_FRICTION);
        let (dt, g) = (2e-5, 9.81);
        for _ in 0..10_000 {
            s.step(dt, Vec3::new(0.0, 0.0, -g));
        }
        let weight = s.body(rail).mass() * g;
        let share = |seat: usize| -s.rapier_contact_force(seat, rail, dt).z / weight;
        let (fa, fb) = (share(a), share(b));
        println!("seat shares {fa:.4} and {fb:.4} of the rail's weight");
        assert!((fa + fb - 1.0).abs() < 1e-3, "the seats carry the whole weight: {fa} + {fb}");
        assert!((fa - 0.625).abs() < 0.0125 + 1e-3, "near seat: {fa}, lever rule 0.625");
        assert!((fb - 0.375).abs() < 0.0125 + 1e-3, "far seat: {fb}, lever rule 0.375");
        assert!(s.body(rail).linvel().length() < 1e-4, "the rail rests");
    }
}
