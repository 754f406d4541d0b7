//! When a rig counts its stones as at rest. The rigs differ in the energy
//! they watch, the fraction of its peak and the shortest time, and say so in
//! their arguments.

use crate::math::Real;

/// Whether the stones are at rest: `energy`, their kinetic energy now (J),
/// is below `ratio` of `peak`, its largest so far (never while nothing has
/// moved yet: a pour that has not begun), and the phase has lasted
/// `elapsed` >= `shortest` (s).
pub fn at_rest(energy: Real, peak: Real, ratio: Real, elapsed: Real, shortest: Real) -> bool {
    energy < ratio * peak && elapsed >= shortest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_rest_needs_the_energy_down_and_the_shortest_time_past() {
        assert!(at_rest(0.5e-3, 1.0, 1e-3, 0.2, 0.1));
        assert!(at_rest(0.5e-3, 1.0, 1e-3, 0.1, 0.1), "the shortest time itself counts");
        assert!(!at_rest(2e-3, 1.0, 1e-3, 0.2, 0.1), "still moving");
        assert!(!at_rest(0.5e-3, 1.0, 1e-3, 0.05, 0.1), "too early");
        assert!(!at_rest(0.0, 0.0, 1e-3, 1.0, 0.0), "nothing has moved yet");
    }
}
