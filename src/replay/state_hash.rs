//! A hash of everything that evolves: stone poses and velocities, forces,
//! contact histories and structure states. Equal hashes mean bitwise-equal
//! states.

use crate::math::{Quat, Vec3};
use crate::world::World;

/// BLAKE3 of the dynamic state, as 64 hex digits.
pub fn state_hash(world: &World) -> String {
    let mut h = blake3::Hasher::new();
    let s = &world.stones;
    h.update(&world.step_count.to_le_bytes());
    h.update(&world.time.to_le_bytes());
    for list in [&s.position, &s.velocity, &s.angular_velocity, &s.force, &s.torque] {
        vectors(&mut h, list);
    }
    quaternions(&mut h, &s.orientation);
    for pair in &world.neighbors.pairs {
        h.update(&pair[0].to_le_bytes());
        h.update(&pair[1].to_le_bytes());
    }
    for history in world.neighbors.history.iter().chain(&world.surface_contacts.history) {
        vectors(&mut h, &[history.spring, history.rolling]);
    }
    for bond in &world.bonds {
        h.update(&[bond.intact as u8]);
        h.update(&bond.twist_moment.to_bits().to_le_bytes());
        vectors(&mut h, &[bond.shear_force, bond.bend_moment]);
    }
    for structure in &world.structures.list {
        let body = &world.structures.physics.bodies[structure.body];
        vectors(&mut h, &[body.position().translation, body.linvel(), body.angvel(), structure.contact_force]);
        quaternions(&mut h, &[body.position().rotation]);
    }
    for membrane in &world.membranes {
        vectors(&mut h, &membrane.position);
        vectors(&mut h, &membrane.velocity);
        vectors(&mut h, &membrane.force);
        for history in &membrane.contacts.history {
            vectors(&mut h, &[history.spring, history.rolling]);
        }
    }
    // Layers still to fall in turn (none in most runs, whose hashes stay as they were).
    if world.layers_held() > 0 {
        h.update(&(world.layers_held() as u64).to_le_bytes());
    }
    h.finalize().to_hex().to_string()
}

/// BLAKE3 of where everything is and how it moves (stone and structure
/// poses and velocities), leaving out what the contact laws make of it
/// (forces, spring histories): two specimens prepared alike but checkpointed
/// under other test laws, which cap their springs differently as the test
/// begins, hash alike.
pub fn packing_hash(world: &World) -> String {
    let mut h = blake3::Hasher::new();
    let s = &world.stones;
    h.update(&world.step_count.to_le_bytes());
    for list in [&s.position, &s.velocity, &s.angular_velocity] {
        vectors(&mut h, list);
    }
    quaternions(&mut h, &s.orientation);
    for structure in &world.structures.list {
        let body = &world.structures.physics.bodies[structure.body];
        vectors(&mut h, &[body.position().translation, body.linvel(), body.angvel()]);
        quaternions(&mut h, &[body.position().rotation]);
    }
    h.finalize().to_hex().to_string()
}

fn vectors(h: &mut blake3::Hasher, list: &[Vec3]) {
    for v in list {
        for c in v.to_array() {
            h.update(&c.to_bits().to_le_bytes());
        }
    }
}

fn quaternions(h: &mut blake3::Hasher, list: &[Quat]) {
    for q in list {
        for c in q.to_array() {
            h.update(&c.to_bits().to_le_bytes());
        }
    }
}
