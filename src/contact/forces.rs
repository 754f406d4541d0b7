//! One force pass: every candidate contact evaluated at the current positions,
//! then one sum per body in a fixed order, so the forces are bitwise the same
//! for any thread count. Each pair adds its force straight into per-ball sums
//! in pair order; with several threads the pairs are cut into ranges, and a
//! ball whose pairs straddle a cut gathers them afterwards, in pair order
//! (`PairPartition`): the same additions in the same order.

use super::law::{ContactFrame, ContactHistory, PairTable, RollingModel};
use super::neighbor_list::NeighborList;
use super::partition::PairPartition;
use super::surface_list::SurfaceContacts;
use crate::math::{Real, Vec3};
use crate::team::{Team, part_len};
use crate::world::stones::Stones;
use crate::world::structures::SurfaceFrame;

/// What sensors see of one candidate contact (zero while apart).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactResult {
    /// Normal force, N.
    pub normal_force: Real,
    /// Overlap, m.
    pub overlap: Real,
    /// Normal damping coefficient, N s/m.
    pub normal_damping: Real,
}

impl ContactResult {
    pub fn is_touching(&self) -> bool {
        self.overlap > 0.0
    }
}

/// Force and torques of one contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairForce {
    /// Force on ball i (on the ball of a ball–surface contact), N.
    pub force: Vec3,
    /// Torque on i's body about its centre of mass, N m.
    pub torque_i: Vec3,
    /// Torque on j's body (or the structure) about its centre of mass, N m.
    pub torque_j: Vec3,
}

/// The most overlapping contact of a pass: (overlap / smaller radius, index);
/// non-finite values rank worst, ties go to the lower index.
pub type Worst = (Real, usize);

pub const NO_CONTACT: Worst = (0.0, usize::MAX);

/// The worse of two, deterministic.
pub fn worse(a: Worst, b: Worst) -> Worst {
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a }
}

fn severity(overlap: Real, radius: Real, force: Real) -> Real {
    let ratio = overlap / radius;
    if ratio.is_finite() && force.is_finite() { ratio } else { Real::INFINITY }
}

/// Per-ball sums of the ball–ball forces and torques (for single balls,
/// the stones' own force arrays lent for the force pass).
#[derive(Default)]
pub struct BallSums {
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
    /// Forces of the pairs that touch a boundary ball (`PairPartition`).
    spill: Vec<PairForce>,
}

/// Raw access to the sums for tasks that write disjoint balls.
#[derive(Clone, Copy)]
struct SharedSums {
    force: *mut Vec3,
    torque: *mut Vec3,
}

// SAFETY: tasks write only the balls their partition range owns (see
// `ball_ball`), so no two threads touch the same element.
unsafe impl Send for SharedSums {}
unsafe impl Sync for SharedSums {}

impl SharedSums {
    /// SAFETY: `ball` is in bounds and no other thread accesses it now.
    #[inline(always)]
    unsafe fn add(self, ball: usize, force: Vec3, torque: Vec3) {
        unsafe {
            *self.force.add(ball) += force;
            *self.torque.add(ball) += torque;
        }
    }
}

/// Every ball–ball pair, summed per ball in pair order into `sums` with the
/// pairs cut into `ranges` ranges run as tasks on `team`.
/// Balls inside one range are summed by its task as it goes; the forces of
/// pairs touching a boundary ball are stored and gathered afterwards in pair
/// order, so the sums are bitwise the same for any number of ranges.
#[allow(clippy::too_many_arguments)]
pub fn ball_ball(
    stones: &Stones,
    list: &mut NeighborList,
    laws: &PairTable,
    dt: Real,
    results: &mut Vec<ContactResult>,
    sums: &mut BallSums,
    team: &Team,
    ranges: usize,
) -> Worst {
    // `finish_bodies` leaves the sums at zero for the next pass.
    let balls = stones.ball_count();
    if sums.force.len() != balls {
        for v in [&mut sums.force, &mut sums.torque] {
            v.clear();
            v.resize(balls, Vec3::ZERO);
        }
    }
    let pairs = list.pairs.len();
    results.resize(pairs, ContactResult::default());
    if list.partition.as_ref().is_none_or(|p| p.requested != ranges) {
        list.partition = Some(PairPartition::new(list, ranges));
    }
    let NeighborList { pairs, history, rest_overlap, partition, ball_pair_start, ball_pairs, .. } = list;
    let partition = partition.as_ref().expect("made above");
    let spilled = if partition.boundary_balls.is_empty() { 0 } else { pairs.len() };
    sums.spill.resize(spilled, PairForce::default());
    let shared = SharedSums { force: sums.force.as_mut_ptr(), torque: sums.torque.as_mut_ptr() };

    // Each range's pairs with their results, histories and spill slots.
    let mut tasks = Vec::with_capacity(partition.ranges());
    let (mut results, mut history, mut spill) = (&mut results[..], &mut history[..], &mut sums.spill[..]);
    for t in 0..partition.ranges() {
        let (lo, hi) = (partition.cuts[t], partition.cuts[t + 1]);
        let (r, rest_r) = results.split_at_mut(hi - lo);
        let (h, rest_h) = history.split_at_mut(hi - lo);
        let (s, rest_s) = spill.split_at_mut(if spill.is_empty() { 0 } else { hi - lo });
        tasks.push((lo, r, h, s));
        (results, history, spill) = (rest_r, rest_h, rest_s);
    }
    let boundary = &partition.boundary;
    let whole = partition.boundary_balls.is_empty();
    let run =
        |(lo, results, history, spill): (usize, &mut [ContactResult], &mut [ContactHistory], &mut [PairForce])| {
            let mut worst = NO_CONTACT;
            for (offset, (result, history)) in results.iter_mut().zip(history.iter_mut()).enumerate() {
                let k = lo + offset;
                let (i, j) = (pairs[k][0] as usize, pairs[k][1] as usize);
                let rest = if rest_overlap.is_empty() { 0.0 } else { rest_overlap[k] };
                let contact = ball_ball_contact(stones, laws, dt, i, j, rest, history);
                let f = match contact {
                    Some((r, f)) => {
                        *result = r;
                        let radius = stones.ball_radius[i].min(stones.ball_radius[j]);
                        worst = worse(worst, (severity(r.overlap, radius, r.normal_force), k));
                        f
                    }
                    None => {
                        if result.overlap != 0.0 {
                            *result = ContactResult::default();
                        }
                        PairForce::default()
                    }
                };
                let (own_i, own_j) = if whole { (true, true) } else { (!boundary[i], !boundary[j]) };
                if !(own_i && own_j) {
                    spill[offset] = f;
                }
                if contact.is_some() {
                    // SAFETY: a ball that is not a boundary ball has all its
                    // pairs in this range, so only this task writes it.
                    unsafe {
                        if own_i {
                            shared.add(i, f.force, f.torque_i);
                        }
                        if own_j {
                            shared.add(j, -f.force, f.torque_j);
                        }
                    }
                }
            }
            worst
        };
    let worst = team.map(tasks, run).into_iter().fold(NO_CONTACT, worse);

    // Boundary balls: their pairs' forces in pair order, as one thread sums them.
    let spill = &sums.spill;
    let gather = |ball: usize| {
        let (mut force, mut torque) = (Vec3::ZERO, Vec3::ZERO);
        let (lo, hi) = (ball_pair_start[ball] as usize, ball_pair_start[ball + 1] as usize);
        for &entry in &ball_pairs[lo..hi] {
            let pair = &spill[(entry >> 1) as usize];
            if entry & 1 == 0 {
                force += pair.force;
                torque += pair.torque_i;
            } else {
                force -= pair.force;
                torque += pair.torque_j;
            }
        }
        (force, torque)
    };
    for &ball in &partition.boundary_balls {
        let ball = ball as usize;
        (sums.force[ball], sums.torque[ball]) = gather(ball);
    }
    worst
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn ball_ball_contact(
    stones: &Stones,
    laws: &PairTable,
    dt: Real,
    i: usize,
    j: usize,
    rest_overlap: Real,
    history: &mut ContactHistory,
) -> Option<(ContactResult, PairForce)> {
    let (xi, xj) = (stones.ball_position[i], stones.ball_position[j]);
    let (ri, rj) = (stones.ball_radius[i], stones.ball_radius[j]);
    let d = xi - xj;
    // Fragments of a broken clump push back only beyond their bonded overlap.
    let reach = ri + rj - rest_overlap;
    let dist2 = d.length_squared();
    if dist2 >= reach * reach {
        if *history != ContactHistory::default() {
            *history = ContactHistory::default();
        }
        return None;
    }
    let law = laws.get(stones.ball_material[i], stones.ball_material[j])?;
    // The arithmetic below is kept operation for operation: a reordering
    // (one division for R* and m*, d * (1 / |d|)) measured no faster and
    // would change every trajectory in the last bits, and with them the
    // chaotic specimens that earlier results were computed on.
    let dist = dist2.sqrt();
    let n = d / dist;
    let overlap = reach - dist;
    let contact = xi - n * (ri - 0.5 * overlap);
    let (bi, bj) = (stones.ball_body[i] as usize, stones.ball_body[j] as usize);
    let (li, lj) = (contact - stones.position[bi], contact - stones.position[bj]);
    let (wi, wj) = (stones.angular_velocity[bi], stones.angular_velocity[bj]);
    let velocity = (stones.velocity[bi] + wi.cross(li)) - (stones.velocity[bj] + wj.cross(lj));
    let (mi, mj) = (stones.ball_body_mass[i], stones.ball_body_mass[j]);
    let rolling_inertia = if law.rolling == RollingModel::None {
        0.0
    } else {
        let (ii, ij) = (stones.ball_rolling_inertia[i], stones.ball_rolling_inertia[j]);
        ii * ij / (ii + ij)
    };
    let frame = ContactFrame {
        normal: n,
        overlap,
        velocity,
        angular_velocity: wi - wj,
        effective_radius: ri * rj / (ri + rj),
        effective_mass: mi * mj / (mi + mj),
        rolling_inertia,
        dt,
    };
    let out = law.evaluate(&frame, history);
    Some((
        ContactResult { normal_force: out.normal_force, overlap, normal_damping: out.normal_damping },
        PairForce {
            force: out.force,
            torque_i: li.cross(out.force) + out.moment,
            torque_j: -lj.cross(out.force) - out.moment,
        },
    ))
}

/// Per ball–surface candidate: what it measured and what it exerts. The
/// results are kept in checkpoints (the servos and sensors read the last
/// pass's before the next step); the forces are summed within the pass.
#[derive(Default, serde::Serialize, serde::Deserialize)]
pub struct SurfaceOutput {
    pub results: Vec<ContactResult>,
    #[serde(skip)]
    pub forces: Vec<PairForce>,
}

/// Every ball–surface candidate, in `parts` parts on `team` (each candidate
/// writes its own result and force; they are summed in list order later).
#[allow(clippy::too_many_arguments)]
pub fn ball_surface(
    stones: &Stones,
    contacts: &mut SurfaceContacts,
    frames: &[SurfaceFrame],
    laws: &PairTable,
    dt: Real,
    output: &mut SurfaceOutput,
    team: &Team,
    parts: usize,
) -> Worst {
    let SurfaceOutput { results, forces } = output;
    let count = contacts.keys.len();
    results.resize(count, ContactResult::default());
    forces.resize(count, PairForce::default());
    let len = part_len(count, parts);
    let items: Vec<_> = results
        .chunks_mut(len)
        .zip(forces.chunks_mut(len))
        .zip(contacts.history.chunks_mut(len).zip(contacts.keys.chunks(len)))
        .enumerate()
        .collect();
    let worst = team.map(items, |(part, ((results, forces), (histories, keys)))| {
        let mut worst = NO_CONTACT;
        let candidates = results.iter_mut().zip(forces.iter_mut()).zip(histories.iter_mut().zip(keys));
        for (k, ((result, force), (history, key))) in candidates.enumerate() {
            let ball = key[0] as usize;
            (*result, *force) = match ball_surface_contact(stones, &frames[key[1] as usize], laws, dt, ball, history) {
                Some((r, f)) => {
                    let severity = severity(r.overlap, stones.ball_radius[ball], r.normal_force);
                    worst = worse(worst, (severity, part * len + k));
                    (r, f)
                }
                None => (ContactResult::default(), PairForce::default()),
            };
        }
        worst
    });
    worst.into_iter().fold(NO_CONTACT, worse)
}

#[inline]
fn ball_surface_contact(
    stones: &Stones,
    surface: &SurfaceFrame,
    laws: &PairTable,
    dt: Real,
    ball: usize,
    history: &mut ContactHistory,
) -> Option<(ContactResult, PairForce)> {
    let x = stones.ball_position[ball];
    let r = stones.ball_radius[ball];
    let touching = if surface.enabled { surface.geometry.closest_point(x) } else { None };
    let (point, law) = match (touching, laws.get(stones.ball_material[ball], surface.material)) {
        (Some(p), Some(law)) if p.distance < r => (p, law),
        _ => {
            *history = ContactHistory::default();
            return None;
        }
    };
    let n = point.normal;
    let overlap = r - point.distance;
    let contact = x - n * (r - 0.5 * overlap);
    let b = stones.ball_body[ball] as usize;
    let lever = contact - stones.position[b];
    let w = stones.angular_velocity[b];
    let velocity = stones.velocity[b] + w.cross(lever) - surface.velocity_at(contact);
    let m = stones.ball_body_mass[ball];
    let effective_mass = if surface.mass.is_finite() { m * surface.mass / (m + surface.mass) } else { m };
    let frame = ContactFrame {
        normal: n,
        overlap,
        velocity,
        angular_velocity: w - surface.angvel,
        effective_radius: r,
        effective_mass,
        rolling_inertia: stones.ball_rolling_inertia[ball],
        dt,
    };
    let out = law.evaluate(&frame, history);
    Some((
        ContactResult { normal_force: out.normal_force, overlap, normal_damping: out.normal_damping },
        PairForce {
            force: out.force,
            torque_i: lever.cross(out.force) + out.moment,
            torque_j: -(contact - surface.centre_of_mass).cross(out.force) - out.moment,
        },
    ))
}

/// A ball's force and torque: its pairs' sums, then its surface contacts
/// (list order) and its bonds.
#[inline(always)]
fn ball_total(
    ball: usize,
    (mut force, mut torque): (Vec3, Vec3),
    (surfaces, surface_forces): (&SurfaceContacts, &[PairForce]),
    bonds: Option<(&[Vec3], &[Vec3])>,
) -> (Vec3, Vec3) {
    let (lo, hi) = (surfaces.ball_start[ball] as usize, surfaces.ball_start[ball + 1] as usize);
    for s in &surface_forces[lo..hi] {
        force += s.force;
        torque += s.torque_i;
    }
    if let Some((bond_force, bond_torque)) = bonds {
        force += bond_force[ball];
        torque += bond_torque[ball];
    }
    (force, torque)
}

/// `finish_bodies` for stones that are single centred balls (ball b is body
/// b), whose pair sums are their stones' force arrays, lent by the force
/// pass (`World::force_pass`): each sum becomes the body's force in place,
/// with the same additions in the same order.
#[allow(clippy::too_many_arguments)]
pub fn finish_single_balls(
    stones: &mut Stones,
    sums: &mut BallSums,
    surfaces: (&SurfaceContacts, &[PairForce]),
    bonds: Option<(&[Vec3], &[Vec3])>,
    gravity: Vec3,
    kick: Option<Real>,
    team: &Team,
    parts: usize,
) {
    debug_assert!(!stones.clumped);
    let (mass, inertia) = (&stones.mass, &stones.inertia);
    let len = part_len(mass.len(), parts);
    let items: Vec<_> = sums
        .force
        .chunks_mut(len)
        .zip(sums.torque.chunks_mut(len))
        .zip(stones.velocity.chunks_mut(len).zip(stones.angular_velocity.chunks_mut(len)))
        .enumerate()
        .collect();
    team.map(items, |(part, ((forces, torques), (vs, ws)))| {
        let bodies = forces.iter_mut().zip(torques.iter_mut()).zip(vs.iter_mut().zip(ws.iter_mut()));
        for (k, ((force, torque), (v, w))) in bodies.enumerate() {
            let b = part * len + k;
            let mut f = mass[b] * gravity;
            let mut t = Vec3::ZERO;
            let (pf, pt) = ball_total(b, (*force, *torque), surfaces, bonds);
            f += pf;
            t += pt;
            *force = f;
            *torque = t;
            if let Some(dt) = kick {
                crate::world::stones::kick(v, w, f, t, mass[b], inertia[b], crate::math::Quat::IDENTITY, 0.5 * dt);
            }
        }
    });
}

/// Each body's force and torque: gravity, then per ball (in order) the sum of
/// its pairs (pair order), surfaces (list order) and bonds (summed in bond
/// order); the ball sums are left at zero for the next pass. With
/// `kick = Some(dt)` the velocity Verlet closing half kick follows at once.
#[allow(clippy::too_many_arguments)]
pub fn finish_bodies(
    stones: &mut Stones,
    sums: &mut BallSums,
    surfaces: (&SurfaceContacts, &[PairForce]),
    bonds: Option<(&[Vec3], &[Vec3])>,
    gravity: Vec3,
    kick: Option<Real>,
    team: &Team,
    parts: usize,
) {
    let (ball_start, mass, inertia, orientation) =
        (&stones.ball_start, &stones.mass, &stones.inertia, &stones.orientation);
    let len = part_len(stones.force.len(), parts);
    // Each part's bodies with their balls' sums (balls of a body are contiguous).
    let mut ball_sums = Vec::new();
    let (mut force_sums, mut torque_sums) = (&mut sums.force[..], &mut sums.torque[..]);
    for lo in (0..stones.force.len()).step_by(len) {
        let balls = (ball_start[(lo + len).min(stones.force.len())] - ball_start[lo]) as usize;
        let (f, rest_f) = force_sums.split_at_mut(balls);
        let (t, rest_t) = torque_sums.split_at_mut(balls);
        ball_sums.push((f, t));
        (force_sums, torque_sums) = (rest_f, rest_t);
    }
    let items: Vec<_> = stones
        .force
        .chunks_mut(len)
        .zip(stones.torque.chunks_mut(len))
        .zip(stones.velocity.chunks_mut(len).zip(stones.angular_velocity.chunks_mut(len)))
        .zip(ball_sums)
        .enumerate()
        .collect();
    team.map(items, |(part, (((forces, torques), (vs, ws)), (force_sums, torque_sums)))| {
        let first_ball = ball_start[part * len] as usize;
        let bodies = forces.iter_mut().zip(torques.iter_mut()).zip(vs.iter_mut().zip(ws.iter_mut()));
        for (k, ((force, torque), (v, w))) in bodies.enumerate() {
            let b = part * len + k;
            let mut f = mass[b] * gravity;
            let mut t = Vec3::ZERO;
            for ball in ball_start[b] as usize..ball_start[b + 1] as usize {
                let local = ball - first_ball;
                let pairs = (force_sums[local], torque_sums[local]);
                (force_sums[local], torque_sums[local]) = (Vec3::ZERO, Vec3::ZERO);
                let (pf, pt) = ball_total(ball, pairs, surfaces, bonds);
                f += pf;
                t += pt;
            }
            *force = f;
            *torque = t;
            if let Some(dt) = kick {
                crate::world::stones::kick(v, w, f, t, mass[b], inertia[b], orientation[b], 0.5 * dt);
            }
        }
    });
}
