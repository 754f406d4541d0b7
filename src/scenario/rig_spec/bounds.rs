//! Checks that a rig's specimen fits its apparatus: each fill's region (the
//! space its stones are generated in, bounding spheres included) must lie
//! inside the rig's box or cylinder (each spec's `check_fills`), and every structure material a rig adds
//! must have a law with every stone material (a pair without a law does not
//! interact, so stones would fall through the floor).

use crate::error::{InputError, InputResult};
use crate::math::Real;
use crate::scenario::LoadedScenario;

/// Slack for rounding in user coordinates, m.
const TOLERANCE: Real = 1e-9;

/// The region of fill `k` (its own, or the scenario's container).
fn fill_region(loaded: &LoadedScenario, k: usize) -> Option<[[Real; 3]; 2]> {
    let s = &loaded.scenario;
    s.fills[k].region.or_else(|| {
        s.container.as_ref().map(|c| {
            let hi = [c.origin[0] + c.size[0], c.origin[1] + c.size[1], c.origin[2] + c.size[2]];
            [c.origin, hi]
        })
    })
}

/// Every fill region inside the box [lo, hi].
pub fn check_fill_inside_box(loaded: &LoadedScenario, lo: [Real; 3], hi: [Real; 3], what: &str) -> InputResult<()> {
    for k in 0..loaded.scenario.fills.len() {
        let Some([a, b]) = fill_region(loaded, k) else { continue };
        let outside = (0..3).any(|i| a[i] < lo[i] - TOLERANCE || b[i] > hi[i] + TOLERANCE);
        if outside {
            let axis = (0..3).find(|&i| a[i] < lo[i] - TOLERANCE || b[i] > hi[i] + TOLERANCE).unwrap_or(0);
            return Err(InputError::new(
                &loaded.path,
                format!("fill[{k}].region"),
                format!(
                    "is {a:?} .. {b:?} m, which reaches outside {what}, {lo:?} .. {hi:?} m (along {}); \
                     allowed: a region inside it, or a larger box",
                    ["x", "y", "z"][axis]
                ),
            ));
        }
    }
    Ok(())
}

/// Every fill region inside the upright cylinder of inner radius `radius`
/// about the z axis, from z = 0 to `height`.
pub fn check_fill_inside_cylinder(loaded: &LoadedScenario, radius: Real, height: Real) -> InputResult<()> {
    for k in 0..loaded.scenario.fills.len() {
        let Some([a, b]) = fill_region(loaded, k) else { continue };
        // The farthest corner of the region's footprint from the axis.
        let far = a[0].abs().max(b[0].abs()).hypot(a[1].abs().max(b[1].abs()));
        if far > radius + TOLERANCE || a[2] < -TOLERANCE || b[2] > height + TOLERANCE {
            return Err(InputError::new(
                &loaded.path,
                format!("fill[{k}].region"),
                format!(
                    "is {a:?} .. {b:?} m: its footprint reaches {far:.4} m from the cylinder axis (x = y = 0) and it \
                     spans z {} .. {} m; allowed: inside the cylinder, corners within rig.cylinder_radius = {radius} m \
                     of the axis (a square of half side up to {:.4} m) and 0 <= z <= rig.cylinder_height = {height} m",
                    a[2],
                    b[2],
                    radius / std::f64::consts::SQRT_2
                ),
            ));
        }
    }
    Ok(())
}

/// `material` (the value of `rig.<key>`) is a material and has an
/// [[interaction]] with every stone material of the fills.
pub fn check_structure_material(loaded: &LoadedScenario, key: &str, material: &str) -> InputResult<()> {
    let s = &loaded.scenario;
    let fail = |message: String| Err(InputError::new(&loaded.path, format!("rig.{key}"), message));
    if !s.materials.iter().any(|m| m.name == material) {
        let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
        return fail(format!("is '{material}', which is not a material; materials: {}", names.join(", ")));
    }
    for fill in &s.fills {
        let stone = fill.material.as_str();
        let has_law = s.interactions.iter().any(|row| {
            let [a, b] = [row.materials[0].as_str(), row.materials[1].as_str()];
            (a == stone && b == material) || (a == material && b == stone)
        });
        if !has_law {
            return fail(format!(
                "is '{material}', but there is no [[interaction]] for materials [\"{stone}\", \"{material}\"]; \
                 without one the stones pass through this structure"
            ));
        }
    }
    Ok(())
}
