//! The simulated world: stones, structures, materials and contact laws, and
//! the step that advances them.

pub mod blowup;
pub mod bonded;
mod edits;
pub mod layers;
pub mod membrane;
pub mod stones;
pub mod structures;

use crate::contact::bond::{Bond, BondFamily};
use crate::contact::forces::{self, BallSums, ContactResult, NO_CONTACT, Worst};
use crate::contact::law::PairTable;
use crate::contact::neighbor_list::{NeighborList, max_displacement};
use crate::contact::surface_list::SurfaceContacts;
use crate::material::Material;
use crate::math::{Real, Vec3};
use crate::shape::ShapeTemplate;
use crate::team::Team;
use crate::timestep;
use blowup::{BlowUp, OVERLAP_LIMIT};
use serde::{Deserialize, Serialize};
use stones::Stones;
use structures::{Structures, SurfaceFrame};

/// Balls plus candidate pairs below which a step runs on one thread: handing
/// phases to a second thread costs more than it saves on so little work.
/// Either way the forces are bitwise the same.
pub const PARALLEL_WORK: usize = 6000;

/// Relative to the skin, more than the rounding of a travel bound's sum.
const TRAVEL_SLACK: Real = 1e-6;

/// Ball–surface candidates per part of the surface phase.
const SURFACE_PART: usize = 512;

/// Everything that evolves, and everything needed to evolve it. Serialising a
/// `World` is a checkpoint: a resumed world continues bit for bit.
#[derive(Serialize, Deserialize)]
pub struct World {
    pub stones: Stones,
    pub templates: Vec<ShapeTemplate>,
    pub materials: Vec<Material>,
    /// Read through `laws()`, replaced through `replace_laws` (src/world/edits.rs).
    laws: PairTable,
    pub structures: Structures,
    pub gravity: Vec3,
    pub dt: Real,
    pub time: Real,
    pub step_count: u64,
    pub neighbors: NeighborList,
    pub surface_contacts: SurfaceContacts,
    /// Bonds of breakable clumps, intact or broken.
    pub bonds: Vec<Bond>,
    /// What `Bond::params` indexes.
    pub bond_families: Vec<BondFamily>,
    /// Flexible membranes (src/world/membrane.rs), not rapier bodies.
    pub membranes: Vec<membrane::Membrane>,
    /// A fill's layers not yet fallen (`release = "in_turn"`).
    pub held_layers: layers::HeldLayers,
    /// Forces at the current positions are in `stones.force` (velocity
    /// Verlet needs them before its first half kick).
    forces_current: bool,
    /// Set when stones or structures were added or toggled: rebuild contacts.
    contacts_stale: bool,
    /// Balls plus pairs from which steps run in parallel (`PARALLEL_WORK`).
    pub parallel_work: usize,
    /// The last force pass's contact results, which rigs read (sensors,
    /// servo gains) before the next step: kept in checkpoints, so a run
    /// resumed mid-test drives and samples as the unbroken run does.
    pair_results: Vec<ContactResult>,
    surface_output: forces::SurfaceOutput,
    /// Per-ball sums of the bond forces.
    #[serde(skip)]
    bond_force: Vec<Vec3>,
    #[serde(skip)]
    bond_torque: Vec<Vec3>,
    /// Per-ball sums of the ball–ball forces.
    #[serde(skip)]
    ball_sums: BallSums,
    #[serde(skip)]
    frames: Vec<SurfaceFrame>,
    /// Threads for the step's parallel phases.
    #[serde(skip)]
    team: Team,
}

impl World {
    pub fn new(materials: Vec<Material>, laws: PairTable, gravity: Vec3, dt: Real, skin: Real) -> Self {
        World {
            stones: Stones::default(),
            templates: Vec::new(),
            materials,
            laws,
            structures: Structures::default(),
            gravity,
            dt,
            time: 0.0,
            step_count: 0,
            neighbors: NeighborList::new(skin),
            surface_contacts: SurfaceContacts::default(),
            bonds: Vec::new(),
            bond_families: Vec::new(),
            membranes: Vec::new(),
            held_layers: layers::HeldLayers::default(),
            bond_force: Vec::new(),
            bond_torque: Vec::new(),
            forces_current: false,
            contacts_stale: true,
            parallel_work: PARALLEL_WORK,
            pair_results: Vec::new(),
            surface_output: forces::SurfaceOutput::default(),
            ball_sums: BallSums::default(),
            frames: Vec::new(),
            team: Team::default(),
        }
    }

    /// After a checkpoint is read: the surfaces as the last force pass saw
    /// them (the structures have not moved since), which are not stored.
    pub fn restore_after_load(&mut self) {
        self.frames = self.structures.frames();
    }

    /// Adds a shape template and returns its index.
    pub fn add_template(&mut self, template: ShapeTemplate) -> u32 {
        self.templates.push(template);
        (self.templates.len() - 1) as u32
    }

    /// Adds a stone of template `shape` made of `material`.
    pub fn add_stone(&mut self, shape: u32, material: u16, at: stones::Placement) -> usize {
        let density = self.materials[material as usize].density;
        let body = self.stones.add(&self.templates[shape as usize], shape, material, density, at);
        self.invalidate();
        body
    }

    /// Call after changing stones by hand (positions): contacts are rebuilt
    /// and forces recomputed before the next step. Structures and laws are
    /// changed through the setters of src/world/edits.rs, which call it where
    /// needed.
    pub fn invalidate(&mut self) {
        self.contacts_stale = true;
        self.forces_current = false;
    }

    /// Advances one step of velocity Verlet.
    pub fn step(&mut self) -> Result<(), Box<BlowUp>> {
        if !self.forces_current {
            self.compute_forces()?;
        }
        let dt = self.dt;
        let parts = self.parts();
        // The structures step on last step's loads.
        self.structures.step(dt, self.gravity);
        let bad_node = self.membranes_begin_step(dt);
        let (bad_body, balls_placed) = if self.stones.clumped {
            (self.stones.begin_step(dt, &self.team, parts), false)
        } else {
            let (bad, speed) = self.stones.begin_step_single_balls(dt, &self.team, parts);
            self.neighbors.travel_bound += speed * dt;
            (bad, true)
        };
        self.time += dt;
        self.step_count += 1;
        let passed = self.force_pass(Some(dt), bad_body, balls_placed);
        match bad_node.and_then(|node| self.membrane_blowup((0.0, 0, 0), Some(node))) {
            Some(blowup) => Err(Box::new(blowup)),
            None => passed,
        }
    }

    /// Runs `steps` steps.
    pub fn run(&mut self, steps: u64) -> Result<(), Box<BlowUp>> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// Contact forces at the current positions into `stones.force/torque`
    /// and the structures' `contact_force/torque`.
    pub fn compute_forces(&mut self) -> Result<(), Box<BlowUp>> {
        self.force_pass(None, None, false)
    }

    /// Contacts at the current positions, forces per body and, with `kick`,
    /// the closing half kick; stops at the first sign of instability.
    /// `balls_placed`: the caller has placed the balls and kept the
    /// neighbour list's travel bound.
    fn force_pass(
        &mut self,
        kick: Option<Real>,
        bad_body: Option<usize>,
        balls_placed: bool,
    ) -> Result<(), Box<BlowUp>> {
        let parts = self.parts();
        if !balls_placed {
            self.neighbors.travel_bound = self.stones.update_balls(&self.neighbors.reference, &self.team, parts);
        }
        self.frames = self.structures.frames();
        self.refresh_contact_lists();
        // Single balls: the pairs sum straight into the stones' force arrays
        // (a pass over separate sums less), zeroed by the opening half kick.
        let in_place = !self.stones.clumped;
        if in_place {
            if !balls_placed {
                self.stones.force.fill(Vec3::ZERO);
                self.stones.torque.fill(Vec3::ZERO);
            }
            self.swap_force_sums();
        }
        let (stones, laws, dt, frames, team) = (&self.stones, &self.laws, self.dt, &self.frames, &self.team);
        let worst_pair = forces::ball_ball(
            stones,
            &mut self.neighbors,
            laws,
            dt,
            &mut self.pair_results,
            &mut self.ball_sums,
            team,
            parts,
        );
        let surface_parts = parts.min(self.surface_contacts.keys.len().div_ceil(SURFACE_PART));
        let worst_surface = forces::ball_surface(
            stones,
            &mut self.surface_contacts,
            frames,
            laws,
            dt,
            &mut self.surface_output,
            team,
            surface_parts,
        );
        let bonded = self.advance_bonds();
        let (bonded, worst_membrane) = self.membranes_force_pass(kick, bonded);
        let finish = if in_place { forces::finish_single_balls } else { forces::finish_bodies };
        finish(
            &mut self.stones,
            &mut self.ball_sums,
            (&self.surface_contacts, &self.surface_output.forces),
            bonded.then_some((&self.bond_force[..], &self.bond_torque[..])),
            self.gravity,
            kick,
            &self.team,
            parts,
        );
        if in_place {
            // Back to the stones; the sums stay empty until lent again.
            self.swap_force_sums();
            self.ball_sums.force.clear();
            self.ball_sums.torque.clear();
        }
        self.collect_structure_reactions();
        self.collect_membrane_reactions();
        self.forces_current = true;
        if let Some(blowup) = self.membrane_blowup(worst_membrane, None) {
            return Err(Box::new(blowup));
        }
        if worst_pair.0 <= OVERLAP_LIMIT && worst_surface.0 <= OVERLAP_LIMIT && bad_body.is_none() {
            return Ok(());
        }
        Err(Box::new(self.diagnose_blowup(worst_pair, worst_surface, bad_body)))
    }

    /// Advances every intact bond and sums its forces per ball (in bond
    /// order); false when the world has no bonds.
    fn advance_bonds(&mut self) -> bool {
        if self.bonds.is_empty() {
            return false;
        }
        let balls = self.stones.ball_count();
        self.bond_force.clear();
        self.bond_force.resize(balls, Vec3::ZERO);
        self.bond_torque.clear();
        self.bond_torque.resize(balls, Vec3::ZERO);
        let s = &self.stones;
        for bond in &mut self.bonds {
            let [i, j] = bond.balls.map(|b| b as usize);
            let (bi, bj) = (s.ball_body[i] as usize, s.ball_body[j] as usize);
            let (xi, xj) = (s.ball_position[i], s.ball_position[j]);
            let relative = |p: Vec3| {
                (s.velocity[bi] + s.angular_velocity[bi].cross(p - s.position[bi]))
                    - (s.velocity[bj] + s.angular_velocity[bj].cross(p - s.position[bj]))
            };
            let (mi, mj) = (s.mass[bi], s.mass[bj]);
            let params = &self.bond_families[bond.params as usize].params;
            let w = s.angular_velocity[bi] - s.angular_velocity[bj];
            let Some(f) = bond.advance(
                params,
                xi,
                xj,
                s.ball_radius[i],
                s.ball_radius[j],
                relative,
                w,
                mi * mj / (mi + mj),
                self.dt,
            ) else {
                continue;
            };
            self.bond_force[i] += f.force;
            self.bond_torque[i] += (f.point - s.position[bi]).cross(f.force) + f.moment;
            self.bond_force[j] -= f.force;
            self.bond_torque[j] += -(f.point - s.position[bj]).cross(f.force) - f.moment;
        }
        true
    }

    /// Stone `b`'s solid volume, m^3: its mass over its material's density.
    /// Not its template's volume, which for a sphere of a bonded clump
    /// counts the lenses it shares with its neighbours twice.
    pub fn solid_volume(&self, b: usize) -> Real {
        self.stones.mass[b] / self.materials[self.stones.material[b] as usize].density
    }

    /// Number of bonds broken so far.
    pub fn broken_bonds(&self) -> usize {
        self.bonds.iter().filter(|b| !b.intact).count()
    }

    /// How many parts each phase of a step is cut into: one per thread of
    /// the calling rayon pool, or 1 (this thread) below `parallel_work`. The
    /// team is (re)made to match.
    fn parts(&mut self) -> usize {
        let work = self.stones.ball_count() + self.neighbors.pairs.len();
        let threads = if work < self.parallel_work { 1 } else { rayon::current_num_threads() };
        if self.team.threads() != threads {
            self.team = Team::new(threads);
        }
        threads
    }

    /// Lends the stones' force arrays to the ball sums, or takes them back.
    fn swap_force_sums(&mut self) {
        std::mem::swap(&mut self.stones.force, &mut self.ball_sums.force);
        std::mem::swap(&mut self.stones.torque, &mut self.ball_sums.torque);
    }

    fn refresh_contact_lists(&mut self) {
        let surface_move = self.surface_contacts.max_displacement(&self.frames);
        let skin = self.neighbors.skin;
        let too_far = |ball_move: Real| ball_move > 0.5 * skin || ball_move + surface_move > skin;
        let mut rebuild = self.contacts_stale;
        // The travel bound exceeds the balls' true displacement by the
        // rounding of its sum at most; where it cannot rule a rebuild out,
        // the displacement is measured (the same decision as measuring on
        // every step).
        if !rebuild && too_far(self.neighbors.travel_bound + TRAVEL_SLACK * skin) {
            let measured = max_displacement(&self.stones.ball_position, &self.neighbors.reference);
            self.neighbors.travel_bound = measured;
            rebuild = too_far(measured);
        }
        if rebuild {
            let s = &self.stones;
            self.neighbors.rebuild(&s.ball_position, &s.ball_radius, &s.ball_body);
            self.neighbors.rest_overlap = bonded_overlaps(&self.bonds, &self.neighbors.pairs, &s.ball_radius);
            self.surface_contacts.rebuild(&s.ball_position, &s.ball_radius, &self.frames, skin);
            self.contacts_stale = false;
        }
    }

    fn collect_structure_reactions(&mut self) {
        for s in &mut self.structures.list {
            s.contact_force = Vec3::ZERO;
            s.contact_torque = Vec3::ZERO;
        }
        for ((key, result), force) in
            self.surface_contacts.keys.iter().zip(&self.surface_output.results).zip(&self.surface_output.forces)
        {
            if result.is_touching() {
                let s = &mut self.structures.list[self.frames[key[1] as usize].structure as usize];
                s.contact_force -= force.force;
                s.contact_torque += force.torque_j;
            }
        }
    }

    fn diagnose_blowup(&self, pair: Worst, surface: Worst, bad_body: Option<usize>) -> BlowUp {
        let s = &self.stones;
        let ball_name = |ball: usize| format!("stone {} (ball {ball})", s.ball_body[ball]);
        // The culprit contact, its smaller ball (whose radius and stone mass set the overlap).
        let (culprit, ratio, result, speed, ball) = if pair.0 >= surface.0 && pair != NO_CONTACT {
            let [i, j] = self.neighbors.pairs[pair.1].map(|k| k as usize);
            let speed = (s.velocity[s.ball_body[i] as usize] - s.velocity[s.ball_body[j] as usize]).length();
            let smaller = if s.ball_radius[i] <= s.ball_radius[j] { i } else { j };
            let name = format!("{} - {}", ball_name(i), ball_name(j));
            (name, pair.0, self.pair_results[pair.1], speed, smaller)
        } else if surface != NO_CONTACT {
            let [ball, k] = self.surface_contacts.keys[surface.1].map(|k| k as usize);
            let frame = &self.frames[k];
            let structure = &self.structures.list[frame.structure as usize].name;
            let speed = (s.velocity[s.ball_body[ball] as usize] - frame.linvel).length();
            let name = format!("{} - structure '{structure}'", ball_name(ball));
            (name, surface.0, self.surface_output.results[surface.1], speed, ball)
        } else {
            let b = bad_body.unwrap_or(0);
            let name = format!("stone {b} has a non-finite position or velocity");
            (name, Real::NAN, ContactResult::default(), Real::NAN, s.ball_start[b] as usize)
        };
        let balls: Vec<(u16, Real)> = s.ball_material.iter().zip(&s.ball_radius).map(|(&m, &r)| (m, r)).collect();
        let walls: Vec<u16> = self.structures.list.iter().map(|st| st.material).collect();
        let report = timestep::analyse(&balls, &walls, &self.materials, &self.laws, speed.max(0.1));
        // The bonds first: a bond that rings unstable throws its spheres
        // apart at speeds that make every contact look under-resolved.
        let bond_limit = timestep::bond_limit(self);
        let advice = if timestep::exceeds_bond_step(self.dt, bond_limit) {
            let critical = timestep::bond_critical_step(bond_limit);
            format!(
                "The time step is above half the critical step of the stiffest bond ({critical:.3e} s): set simulation.dt <= {:.3e} s (or remove it: the default counts the bonds).",
                0.5 * critical
            )
        } else if report.warning(self.dt).is_some() {
            format!(
                "The time step is too large for these materials: set simulation.dt <= {:.3e} s (or remove it to use the Rayleigh-based default).",
                report.recommended
            )
        } else if ratio.is_finite() {
            format!(
                "The time step resolves the contact, so the contact is too soft for the impact: a ball of radius {:.3e} m carrying a stone of {:.3e} kg at {:.2} m/s sinks by more than {:.0} % of its radius. Raise the Young's modulus (or kn) of this pair, use fewer and larger sub-spheres, or lower the impact speed (drop height, driven-part velocity).",
                s.ball_radius[ball],
                s.ball_body_mass[ball],
                speed,
                100.0 * OVERLAP_LIMIT
            )
        } else {
            "A value became non-finite although the time step is safe: look for an input that injects energy, such as stones generated overlapping each other or a wall.".to_string()
        };
        BlowUp {
            step: self.step_count,
            time: self.time,
            culprit,
            overlap_ratio: ratio,
            normal_force: result.normal_force,
            speed,
            dt: self.dt,
            rayleigh: report.rayleigh,
            advice,
        }
    }

    /// Results of the ball–ball candidate pairs of the last force pass.
    pub fn pair_results(&self) -> &[ContactResult] {
        &self.pair_results
    }

    /// Results of the ball–surface candidates of the last force pass.
    pub fn surface_results(&self) -> &[ContactResult] {
        &self.surface_output.results
    }

    /// The surfaces as they were in the last force pass.
    pub fn surface_frames(&self) -> &[SurfaceFrame] {
        &self.frames
    }
}

/// Per candidate pair, the overlap its spheres had when bonded (empty when
/// there are no bonds).
fn bonded_overlaps(bonds: &[Bond], pairs: &[[u32; 2]], radii: &[Real]) -> Vec<Real> {
    if bonds.is_empty() {
        return Vec::new();
    }
    let mut rest: Vec<([u32; 2], Real)> = bonds
        .iter()
        .map(|b| (b.balls, b.rest_overlap(radii[b.balls[0] as usize], radii[b.balls[1] as usize])))
        .collect();
    rest.sort_by_key(|r| r.0);
    pairs.iter().map(|p| rest.binary_search_by_key(p, |r| r.0).map_or(0.0, |k| rest[k].1)).collect()
}
