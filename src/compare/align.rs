//! Aligning a simulated curve with a measured one on the independent
//! variable: the simulation is interpolated (linearly) at the measured
//! abscissae, over the range both cover only, since extrapolating a model
//! that stopped short would invent the part that matters.

use crate::curve::{interpolate, window};
use crate::math::Real;
use serde::Serialize;

/// How much of the measured range the simulation covers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Coverage {
    pub measured_from: Real,
    pub measured_to: Real,
    pub simulated_from: Real,
    pub simulated_to: Real,
    /// Overlap length over measured length (1 when the model covers it all).
    pub fraction: Real,
}

impl Coverage {
    /// The range both curves cover.
    pub fn overlap(&self) -> (Real, Real) {
        (self.measured_from.max(self.simulated_from), self.measured_to.min(self.simulated_to))
    }
}

/// Measured samples inside the overlap, with the simulation at their abscissae.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aligned {
    pub x: Vec<Real>,
    pub simulated: Vec<Real>,
    pub measured: Vec<Real>,
    pub coverage: Coverage,
}

/// Aligns (`x`, `y`) curves of non-decreasing abscissae: None when they
/// share fewer than two measured samples.
pub fn align(simulated: (&[Real], &[Real]), measured: (&[Real], &[Real])) -> Option<Aligned> {
    let (sx, sy) = simulated;
    let (mx, my) = measured;
    let coverage = Coverage {
        measured_from: *mx.first()?,
        measured_to: *mx.last()?,
        simulated_from: *sx.first()?,
        simulated_to: *sx.last()?,
        fraction: 0.0,
    };
    let (from, to) = coverage.overlap();
    let span = coverage.measured_to - coverage.measured_from;
    let fraction = if span > 0.0 { ((to - from) / span).clamp(0.0, 1.0) } else { 0.0 };
    let (x, measured) = window(mx, my, from, to);
    let simulated: Vec<Real> = x.iter().map(|&at| interpolate(sx, sy, at).expect("inside the overlap")).collect();
    (x.len() >= 2).then(|| Aligned {
        x: x.to_vec(),
        simulated,
        measured: measured.to_vec(),
        coverage: Coverage { fraction, ..coverage },
    })
}
