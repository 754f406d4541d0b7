//! Breakable clumps: each sphere of the template becomes a rigid body of its
//! own, glued to its touching or overlapping neighbours by parallel bonds.

use super::World;
use super::stones::{Placement, Stones};
use crate::contact::bond::{Bond, BondFamily, BondParams};
use crate::material::Material;
use crate::math::Real;
use crate::shape::ShapeTemplate;
use std::f64::consts::PI;

/// Spheres this close (relative to their radii sum) are bonded.
const BOND_GAP: Real = 1e-6;

impl World {
    /// Adds a breakable clump of template `shape` at `at`: one body per
    /// sphere, with the union's mass shared in proportion to sphere volume
    /// (so the clump weighs what the rigid clump weighs), and a bond between
    /// every pair of spheres that touch or overlap. Returns the new bodies.
    pub fn add_bonded_clump(&mut self, shape: u32, material: u16, at: Placement, params: BondParams) -> Vec<usize> {
        let params = self.bond_family_index(BondFamily { template: shape, material, params });
        let bodies = self.push_bonded_clump(shape, material, at, params);
        self.invalidate();
        bodies
    }

    /// Makes the rigid clumps of the world breakable where `params_of` gives
    /// bond parameters for their template and material: each becomes bonded
    /// spheres at its balls' places, moving as it moved, so a prepared
    /// specimen can be continued with breakable stones. Balls keep their
    /// indices (and contacts their histories); bodies are renumbered.
    /// Returns how many stones were converted.
    pub fn bond_rigid_clumps(&mut self, params_of: impl Fn(&ShapeTemplate, &Material) -> Option<BondParams>) -> usize {
        let old = std::mem::take(&mut self.stones);
        let mut converted = 0;
        for b in 0..old.len() {
            let shape = old.shape[b];
            let template = &self.templates[shape as usize];
            let material = old.material[b];
            let params =
                if template.spheres.len() > 1 { params_of(template, &self.materials[material as usize]) } else { None };
            match params {
                Some(params) => {
                    let params = self.bond_family_index(BondFamily { template: shape, material, params });
                    let at = Placement {
                        position: old.position[b],
                        orientation: old.orientation[b],
                        velocity: old.velocity[b],
                        angular_velocity: old.angular_velocity[b],
                    };
                    self.push_bonded_clump(shape, material, at, params);
                    converted += 1;
                }
                None => {
                    self.stones.push_copy(&old, b);
                }
            }
        }
        if converted > 0 {
            // The new bodies need their forces before the next half kick:
            // one force pass more, which also advances the contacts'
            // tangential springs by one step (a ~1e-5 relative perturbation
            // over a test of ~1e5 steps).
            self.invalidate();
        } else {
            self.stones = old;
        }
        converted
    }

    /// Gives each family of bonds the parameters `params_of` now defines
    /// for its clump template and material (a resumed what-if run with
    /// other bond strengths). Returns the templates of the families
    /// `params_of` has none for: they keep theirs, as bonded spheres cannot
    /// become a rigid clump again.
    pub fn renew_bond_params(
        &mut self,
        params_of: impl Fn(&ShapeTemplate, &Material) -> Option<BondParams>,
    ) -> Vec<String> {
        let mut kept = Vec::new();
        for family in &mut self.bond_families {
            let template = &self.templates[family.template as usize];
            match params_of(template, &self.materials[family.material as usize]) {
                Some(params) => family.params = params,
                None => kept.push(template.name.clone()),
            }
        }
        kept
    }

    /// The index of `family` in the world's list, added if new.
    fn bond_family_index(&mut self, family: BondFamily) -> u32 {
        match self.bond_families.iter().position(|f| *f == family) {
            Some(k) => k as u32,
            None => {
                self.bond_families.push(family);
                (self.bond_families.len() - 1) as u32
            }
        }
    }

    /// The bodies and bonds of one breakable clump (see `add_bonded_clump`).
    fn push_bonded_clump(&mut self, shape: u32, material: u16, at: Placement, params: u32) -> Vec<usize> {
        let template = self.templates[shape as usize].clone();
        let sphere_volume: Real = template.spheres.iter().map(|s| 4.0 / 3.0 * PI * s.radius.powi(3)).sum();
        let density = self.materials[material as usize].density * template.volume / sphere_volume;
        let mut bodies = Vec::with_capacity(template.spheres.len());
        for sphere in &template.spheres {
            let sphere_shape = self.sphere_template(sphere.radius);
            let offset = at.orientation * sphere.centre;
            let placement = Placement {
                position: at.position + offset,
                orientation: at.orientation,
                velocity: at.velocity + at.angular_velocity.cross(offset),
                angular_velocity: at.angular_velocity,
            };
            let t = self.templates[sphere_shape as usize].clone();
            bodies.push(self.stones.add(&t, sphere_shape, material, density, placement));
        }
        let ball = |stones: &Stones, k: usize| stones.ball_start[bodies[k]];
        for (a, sa) in template.spheres.iter().enumerate() {
            for (b, sb) in template.spheres.iter().enumerate().skip(a + 1) {
                let distance = sa.centre.distance(sb.centre);
                if distance < (sa.radius + sb.radius) * (1.0 + BOND_GAP) {
                    self.bonds.push(Bond {
                        balls: [ball(&self.stones, a), ball(&self.stones, b)],
                        params,
                        rest_length: distance,
                        shear_force: Default::default(),
                        twist_moment: 0.0,
                        bend_moment: Default::default(),
                        intact: true,
                    });
                }
            }
        }
        bodies
    }

    /// The index of a sphere template of `radius`, added if there is none.
    pub fn sphere_template(&mut self, radius: Real) -> u32 {
        let existing = self.templates.iter().position(|t| {
            t.spheres.len() == 1 && t.spheres[0].radius == radius && t.spheres[0].centre == Default::default()
        });
        match existing {
            Some(k) => k as u32,
            None => self.add_template(ShapeTemplate::sphere(format!("sphere_{radius}"), radius)),
        }
    }
}
