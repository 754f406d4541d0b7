//! Scanned stone meshes: read an STL file (binary or ASCII) into an indexed
//! triangle mesh in metres and check that it can be a stone (one closed,
//! consistently and outward wound surface of ballast size), with errors that
//! say what to fix. Then its volume, area, centroid and sphericity.

use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;

use crate::error::{InputError, InputResult};
use crate::math::{Real, Vec3};

/// Length unit of the coordinates in a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum LengthUnit {
    #[default]
    #[serde(rename = "m")]
    Metre,
    #[serde(rename = "mm")]
    Millimetre,
}

impl LengthUnit {
    pub fn metres_per_unit(self) -> Real {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Millimetre => 1e-3,
        }
    }

    /// The spelling a scenario uses (`units = "mm"`).
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Metre => "m",
            LengthUnit::Millimetre => "mm",
        }
    }
}

/// Ballast-stone sizes outside these largest extents mean wrong units.
const MIN_EXTENT: Real = 1e-3;
const MAX_EXTENT: Real = 1.0;

/// Triangles with an area below this fraction of (largest extent)^2 are
/// degenerate: their normal is noise. The shipped stones' smallest is ~1e-4.
const DEGENERATE_AREA: Real = 1e-12;

/// A closed, outward-wound triangle mesh in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    pub vertices: Vec<Vec3>,
    /// Vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// Reads and validates an STL file whose coordinates are in `units`.
    pub fn read_stl(path: impl AsRef<Path>, units: LengthUnit) -> InputResult<TriangleMesh> {
        let path = path.as_ref();
        let mesh = TriangleMesh::read_stl_unchecked(path, units)?;
        mesh.validate(path, units)?;
        Ok(mesh)
    }

    /// Reads an STL file (binary or ASCII) whose coordinates are in `units`
    /// into metres, without [`TriangleMesh::validate`]'s checks that it can
    /// be a stone: for meshes of other sizes (the push test's sleeper),
    /// which run those checks their own way.
    pub fn read_stl_unchecked(path: impl AsRef<Path>, units: LengthUnit) -> InputResult<TriangleMesh> {
        let path = path.as_ref();
        let err = |message: String| InputError::new(path, "", message);
        let mut bytes = std::fs::read(path).map_err(|e| err(format!("cannot read the mesh file: {e}")))?;
        if bytes.is_empty() {
            return Err(err("the file is empty; expected a binary or ASCII STL mesh".into()));
        }
        let looks_ascii = bytes.starts_with(b"solid");
        let binary_size = bytes.get(80..84).map(|n| 84 + 50 * u32::from_le_bytes(n.try_into().unwrap()) as u64);
        if looks_ascii && binary_size == Some(bytes.len() as u64) {
            // Some exporters start a binary header with "solid"; the size
            // proves it binary, and stl_io would otherwise parse it as text.
            bytes[..5].fill(b' ');
        } else if !looks_ascii && binary_size != Some(bytes.len() as u64) {
            let found = match binary_size {
                Some(expected) => format!(
                    "its header announces {} triangles ({expected} bytes) but the file has {} bytes",
                    (expected - 84) / 50,
                    bytes.len()
                ),
                None => format!("it has only {} bytes, less than the 84-byte binary header", bytes.len()),
            };
            return Err(err(format!(
                "not an STL file: it does not start with `solid` (ASCII STL) and as binary STL {found}"
            )));
        }
        let stl = stl_io::read_stl(&mut Cursor::new(bytes))
            .map_err(|e| err(format!("not a readable STL file: {e}; expected binary or ASCII STL")))?;
        if stl.faces.is_empty() {
            return Err(err("the mesh has no triangles".into()));
        }
        // stl_io merges vertices by bit pattern, so -0.0 and 0.0 would stay
        // two vertices and open the mesh there: merge by value.
        let scale = units.metres_per_unit();
        let mut index_of: HashMap<[u32; 3], u32> = HashMap::new();
        let mut vertices = Vec::with_capacity(stl.vertices.len());
        let mut merged = Vec::with_capacity(stl.vertices.len());
        for v in &stl.vertices {
            let next = vertices.len() as u32;
            let index = *index_of.entry(v.0.map(|c| (c + 0.0).to_bits())).or_insert(next);
            if index == next {
                vertices.push(Vec3::new(v.0[0] as Real, v.0[1] as Real, v.0[2] as Real) * scale);
            }
            merged.push(index);
        }
        let triangles = stl.faces.iter().map(|f| f.vertices.map(|i| merged[i])).collect();
        Ok(TriangleMesh { vertices, triangles })
    }

    /// Checks, in order: finite coordinates, ballast size (units), no
    /// degenerate triangles, closed 2-manifold edges, consistent winding, one
    /// piece, positive volume (outward winding).
    pub fn validate(&self, file: &Path, units: LengthUnit) -> InputResult<()> {
        let err = |message: String| Err(InputError::new(file, "", message));
        if let Some(v) = self.vertices.iter().position(|v| !v.is_finite()) {
            return err(format!("vertex {v} has a non-finite coordinate {}", self.vertices[v]));
        }
        let (lo, hi) = self.bounds();
        let extent = (hi - lo).max_element();
        if !(MIN_EXTENT..=MAX_EXTENT).contains(&extent) {
            let hint = match (extent > MAX_EXTENT, units) {
                (true, LengthUnit::Metre) => "if the file is in millimetres, set units = \"mm\"",
                (false, LengthUnit::Millimetre) => "if the file is in metres, set units = \"m\"",
                _ => "check the units of the file (units = \"m\" or \"mm\")",
            };
            return err(format!(
                "largest extent is {} (read with units = \"{}\"); ballast stones are 10–150 mm; {hint}",
                format_length(extent),
                units.symbol()
            ));
        }
        self.check_degenerate(extent).or_else(&err)?;
        self.check_topology().or_else(&err)?;
        let volume = self.volume();
        if volume <= 0.0 {
            return err(format!(
                "the mesh is inside-out: its signed volume is {volume:.4e} m^3; its triangles are wound clockwise \
                 seen from outside (normals pointing in); reverse the vertex order of every triangle"
            ));
        }
        Ok(())
    }

    fn check_degenerate(&self, extent: Real) -> Result<(), String> {
        let limit = DEGENERATE_AREA * extent * extent;
        let bad: Vec<usize> = (0..self.triangles.len()).filter(|&t| self.triangle_area(t) <= limit).collect();
        if let Some(&first) = bad.first() {
            let [a, b, c] = self.corners(first);
            return Err(format!(
                "{} degenerate triangle(s) with (near) zero area, e.g. triangle {first} (counting from 0) with area \
                 {:.3e} m^2 and corners {a}, {b}, {c}; every triangle must have an area above {limit:.1e} m^2; \
                 remove or repair them",
                bad.len(),
                self.triangle_area(first)
            ));
        }
        Ok(())
    }

    fn check_topology(&self) -> Result<(), String> {
        // Per undirected edge: the triangles using it and how often it is
        // walked from its lower to its higher vertex index.
        #[derive(Default)]
        struct EdgeUse {
            triangles: Vec<usize>,
            forward: usize,
        }
        let mut edges: HashMap<(u32, u32), EdgeUse> = HashMap::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let e = edges.entry((a.min(b), a.max(b))).or_default();
                e.triangles.push(t);
                e.forward += usize::from(a < b);
            }
        }
        // Examples are the edges of the lowest triangle index, so messages do
        // not depend on hash order.
        let worst = |pred: &dyn Fn(&EdgeUse) -> bool| {
            let bad: Vec<(&(u32, u32), &EdgeUse)> = edges.iter().filter(|(_, e)| pred(e)).collect();
            let example =
                bad.iter().min_by_key(|(k, e)| (e.triangles[0], **k)).map(|(k, e)| (**k, e.triangles.clone()));
            (bad.len(), example)
        };
        let edge_text = |(a, b): (u32, u32)| format!("{} to {}", self.vertices[a as usize], self.vertices[b as usize]);

        let (open, example) = worst(&|e| e.triangles.len() == 1);
        if let Some((edge, tris)) = example {
            return Err(format!(
                "the mesh is open: {open} edge(s) belong to only one triangle, e.g. the edge from {} of triangle {} \
                 (counting from 0); a stone mesh must be closed (watertight), every edge shared by exactly two triangles",
                edge_text(edge),
                tris[0]
            ));
        }
        let (shared, example) = worst(&|e| e.triangles.len() > 2);
        if let Some((edge, tris)) = example {
            return Err(format!(
                "the mesh is not a single surface: {shared} edge(s) are shared by more than two triangles, e.g. the \
                 edge from {} is shared by triangles {tris:?}; every edge must be shared by exactly two triangles",
                edge_text(edge)
            ));
        }
        let (flipped, example) = worst(&|e| e.forward != 1);
        if let Some((edge, tris)) = example {
            return Err(format!(
                "inconsistent winding: {flipped} edge(s) are walked in the same direction by both their triangles, \
                 e.g. the edge from {} in triangles {tris:?}; all triangles must be wound the same way \
                 (counter-clockwise seen from outside)",
                edge_text(edge)
            ));
        }
        // Pieces: flood fill over triangles sharing an edge.
        let mut piece = vec![usize::MAX; self.triangles.len()];
        let mut pieces = 0;
        for seed in 0..self.triangles.len() {
            if piece[seed] != usize::MAX {
                continue;
            }
            let mut stack = vec![seed];
            piece[seed] = pieces;
            while let Some(t) = stack.pop() {
                let tri = self.triangles[t];
                for k in 0..3 {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    for &n in &edges[&(a.min(b), a.max(b))].triangles {
                        if piece[n] == usize::MAX {
                            piece[n] = pieces;
                            stack.push(n);
                        }
                    }
                }
            }
            pieces += 1;
        }
        if pieces > 1 {
            let second = piece.iter().position(|&p| p == 1).unwrap_or(0);
            return Err(format!(
                "the mesh has {pieces} separate closed surfaces (triangle 0 and triangle {second} are in different \
                 ones); a stone must be one closed surface"
            ));
        }
        Ok(())
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let lo = self.vertices.iter().copied().fold(Vec3::splat(Real::INFINITY), Vec3::min);
        let hi = self.vertices.iter().copied().fold(Vec3::splat(-Real::INFINITY), Vec3::max);
        (lo, hi)
    }

    fn corners(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    fn triangle_area(&self, t: usize) -> Real {
        let [a, b, c] = self.corners(t);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Enclosed volume (divergence theorem; positive for outward winding), m^3.
    pub fn volume(&self) -> Real {
        // Relative to the first vertex, so far-off meshes keep their digits.
        let o = self.vertices[0];
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t).map(|p| p - o);
                a.dot(b.cross(c))
            })
            .sum::<Real>()
            / 6.0
    }

    /// Surface area, m^2.
    pub fn surface_area(&self) -> Real {
        (0..self.triangles.len()).map(|t| self.triangle_area(t)).sum()
    }

    /// Centre of the enclosed volume (uniform density).
    pub fn centroid(&self) -> Vec3 {
        let o = self.vertices[0];
        let (mut moment, mut volume) = (Vec3::ZERO, 0.0);
        for t in 0..self.triangles.len() {
            let [a, b, c] = self.corners(t).map(|p| p - o);
            // Tetrahedron (o, a, b, c): signed volume x centroid.
            let v = a.dot(b.cross(c)) / 6.0;
            moment += (a + b + c) * (v / 4.0);
            volume += v;
        }
        o + moment / volume
    }

    /// Sphericity psi = (36 pi V^2)^(1/3) / A: 1 for a sphere, 0.7–0.9 for
    /// ballast stones.
    pub fn sphericity(&self) -> Real {
        (36.0 * std::f64::consts::PI * self.volume().powi(2)).cbrt() / self.surface_area()
    }
}

/// A length in the unit a reader expects for it.
fn format_length(metres: Real) -> String {
    if metres >= 1.0 { format!("{metres:.1} m") } else { format!("{:.3} mm", metres * 1e3) }
}
