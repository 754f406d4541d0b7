//! A fill's layers that fall in turn (`release = "in_turn"`): every layer
//! but the first is held out of the world until the stones in it are at
//! rest, then lowered to just above the highest of them. No stone then
//! falls further than its layer's slab is high, where a column of slabs
//! falling at once lands at the speed of a fall from its top (a lab places
//! ballast in layers for the same reason).

use super::World;
use super::stones::Placement;
use crate::contact::bond::BondParams;
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// A stone waiting for its layer to fall.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HeldStone {
    pub shape: u32,
    pub material: u16,
    pub at: Placement,
    /// Its bonds, for a breakable shape.
    pub bonds: Option<BondParams>,
}

/// The layers still held, and when the last one fell.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct HeldLayers {
    /// The next to fall first.
    layers: Vec<Vec<HeldStone>>,
    /// The next layer falls once the stones' kinetic energy is below this
    /// fraction of its peak since the last one fell.
    ratio: Real,
    /// When the last layer fell, s; the shortest time it needs to land (a
    /// fall from its top, s); the stones' peak kinetic energy since, J.
    released_at: Real,
    landing: Real,
    peak_energy: Real,
    /// When each layer fell, s (the first at the start).
    pub release_times: Vec<Real>,
    /// When the last layer came to rest by the same rule, s.
    pub settled_at: Option<Real>,
}

impl World {
    /// Holds `layers` (the next to fall first), the layer already in the
    /// world needing `landing` s to land.
    pub fn hold_layers(&mut self, layers: Vec<Vec<HeldStone>>, ratio: Real, landing: Real) {
        self.held_layers = HeldLayers {
            layers,
            ratio,
            released_at: self.time,
            landing,
            peak_energy: 0.0,
            release_times: vec![self.time],
            settled_at: None,
        };
    }

    /// The layers not yet in the world.
    pub fn layers_held(&self) -> usize {
        self.held_layers.layers.len()
    }

    /// Whether a fill is still falling in turn: layers held, or the last
    /// one not yet at rest.
    pub fn depositing_in_turn(&self) -> bool {
        let h = &self.held_layers;
        !h.release_times.is_empty() && h.settled_at.is_none()
    }

    /// Lets the next layer fall if the stones are at rest, or marks the
    /// deposit done after the last: `energy` is their kinetic energy now, J
    /// (the rig reads it each step). At rest: below `ratio` of its peak since
    /// the last layer fell, once that layer has had time to land.
    pub fn release_layer_when_settled(&mut self, energy: Real) {
        if !self.depositing_in_turn() {
            return;
        }
        let h = &mut self.held_layers;
        h.peak_energy = h.peak_energy.max(energy);
        let elapsed = self.time - h.released_at;
        if !crate::rig::rest::at_rest(energy, h.peak_energy, h.ratio, elapsed, h.landing) {
            return;
        }
        if h.layers.is_empty() {
            h.settled_at = Some(self.time);
        } else {
            let layer = h.layers.remove(0);
            self.release_layer(layer);
        }
    }

    /// Lowers `layer` so its lowest bounding sphere is a tenth of its
    /// largest radius above the highest stone (never raises it) and adds it.
    fn release_layer(&mut self, mut layer: Vec<HeldStone>) {
        let radius = |stone: &HeldStone| self.templates[stone.shape as usize].bounding_radius;
        let bottom = layer.iter().map(|x| x.at.position.z - radius(x)).fold(Real::INFINITY, Real::min);
        let upper = layer.iter().map(|x| x.at.position.z + radius(x)).fold(Real::NEG_INFINITY, Real::max);
        let gap = 0.1 * layer.iter().map(radius).fold(0.0, Real::max);
        let lower = self.stones.highest_top().map_or(0.0, |top| (top + gap - bottom).min(0.0));
        for stone in &mut layer {
            stone.at.position.z += lower;
        }
        for stone in layer {
            match stone.bonds {
                Some(params) => {
                    self.add_bonded_clump(stone.shape, stone.material, stone.at, params);
                }
                None => {
                    self.add_stone(stone.shape, stone.material, stone.at);
                }
            }
        }
        let g = self.gravity.length().max(Real::MIN_POSITIVE);
        let h = &mut self.held_layers;
        h.released_at = self.time;
        h.landing = (2.0 * (upper - bottom + gap) / g).sqrt();
        h.peak_energy = 0.0;
        h.release_times.push(self.time);
    }
}
