//! The push test's sleeper mesh (`rig.sleeper_stl`): an STL read into
//! metres and checked as a stone mesh is, at sleeper size.

use crate::error::{InputError, InputResult};
use crate::math::Real;
use crate::shape::{LengthUnit, TriangleMesh};
use std::path::Path;

/// Sleepers are between these largest extents, m (an STL outside them is in
/// the wrong units).
const SLEEPER_EXTENT: (Real, Real) = (0.1, 10.0);

/// Reads and validates a sleeper STL. `TriangleMesh::read_stl` checks stone
/// meshes and rejects anything over 1 m, so this reads the file the same way
/// (`read_stl_unchecked`) and runs the same checks (closed, one surface,
/// consistent outward winding, no degenerate triangles: all independent of
/// scale) on a copy scaled to stone size.
pub(super) fn read_sleeper_stl(path: &Path, units: LengthUnit) -> InputResult<TriangleMesh> {
    let err = |message: String| InputError::new(path, "", message);
    let mesh = TriangleMesh::read_stl_unchecked(path, units)?;
    if let Some(v) = mesh.vertices.iter().position(|v| !v.is_finite()) {
        return Err(err(format!("vertex {v} has a non-finite coordinate {}", mesh.vertices[v])));
    }
    let (lo, hi) = mesh.bounds();
    let extent = (hi - lo).max_element();
    if !(SLEEPER_EXTENT.0..=SLEEPER_EXTENT.1).contains(&extent) {
        return Err(err(format!(
            "largest extent is {extent:.4} m (read with sleeper_stl_units = \"{}\"); sleepers are {} to {} m long; \
             check the units (\"m\" or \"mm\")",
            units.symbol(),
            SLEEPER_EXTENT.0,
            SLEEPER_EXTENT.1
        )));
    }
    let factor = 0.5 / extent;
    let probe = TriangleMesh {
        vertices: mesh.vertices.iter().map(|&v| (v - lo) * factor).collect(),
        triangles: mesh.triangles.clone(),
    };
    probe.validate(path, LengthUnit::Metre).map_err(|e| InputError {
        message: format!(
            "{} (checked on the mesh scaled by {factor:.4e} and moved to the origin: divide lengths above by that \
             factor, areas by its square)",
            e.message.replace("a stone mesh", "a sleeper mesh").replace("a stone must", "a sleeper must")
        ),
        ..e
    })?;
    Ok(mesh)
}
