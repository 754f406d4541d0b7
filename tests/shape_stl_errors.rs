//! Bad STL inputs, written to temporary files: each error names the file and
//! says what is wrong and what would be right.

use crate::util::scratch;
use std::path::{Path, PathBuf};

use ballast::shape::{LengthUnit, ScannedOptions, ShapeTemplate, TriangleMesh};
use stl_io::{Normal, Triangle, Vertex};

const STONE: &str = "assets/stones/stone_003.stl";

fn stone_triangles() -> Vec<Triangle> {
    stl_io::read_stl(&mut std::fs::File::open(STONE).unwrap()).unwrap().into_triangle_vec()
}

fn temp_path(name: &str) -> PathBuf {
    scratch(&format!("shape_stl_{name}")).join(name)
}

fn write_binary(name: &str, triangles: &[Triangle]) -> PathBuf {
    let path = temp_path(name);
    stl_io::write_stl(&mut std::fs::File::create(&path).unwrap(), triangles.iter()).unwrap();
    path
}

/// The error of reading `path` in metres; it must name the file.
fn error_of(path: &Path, units: LengthUnit) -> String {
    let e = TriangleMesh::read_stl(path, units).unwrap_err();
    let text = e.to_string();
    assert!(text.contains(&path.display().to_string()), "error does not name the file: {text}");
    println!("{text}");
    text
}

fn assert_has(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "`{part}` missing from: {text}");
    }
}

/// A stone with a triangle removed is refused as open, counting its 3 border
/// edges and asking for a closed (watertight) mesh.
#[test]
fn open_mesh() {
    let mut t = stone_triangles();
    t.remove(100);
    let text = error_of(&write_binary("open.stl", &t), LengthUnit::Metre);
    assert_has(&text, &["open", "3 edge(s) belong to only one triangle", "closed (watertight)"]);
}

/// A triangle of zero area is refused with its index, its area and the
/// minimum it must exceed.
#[test]
fn degenerate_triangle() {
    let mut t = stone_triangles();
    t[42].vertices[2] = t[42].vertices[0];
    let text = error_of(&write_binary("degenerate.stl", &t), LengthUnit::Metre);
    assert_has(&text, &["1 degenerate triangle(s)", "triangle 42", "area 0.000e0 m^2", "must have an area above"]);
}

/// A mesh wound inside out is refused with its negative signed volume and the
/// fix (reverse the vertex order); one flipped triangle is refused as
/// inconsistent winding, naming the edges and the triangles.
#[test]
fn inverted_and_inconsistent_winding() {
    let flip = |t: &mut Triangle| {
        t.vertices.swap(1, 2);
        t.normal = Normal::new(t.normal.0.map(|c| -c));
    };
    let mut all = stone_triangles();
    all.iter_mut().for_each(flip);
    let text = error_of(&write_binary("inside_out.stl", &all), LengthUnit::Metre);
    assert_has(&text, &["inside-out", "signed volume is -2.5", "reverse the vertex order"]);

    let mut one = stone_triangles();
    flip(&mut one[7]);
    let text = error_of(&write_binary("one_flipped.stl", &one), LengthUnit::Metre);
    assert_has(&text, &["inconsistent winding", "3 edge(s)", "in triangles [6, 7]", "wound the same way"]);
}

/// A stone in mm read as metres is refused for its 58.2 m extent, with
/// ballast's size range and `units = "mm"` (the scanned constructor passes
/// the error on); read as mm it has the metre file's volume to 1e-6 (its f32
/// vertices were rounded again when scaled by 1000); a metre file read as mm
/// is refused as too small.
#[test]
fn millimetres_read_as_metres_and_back() {
    let mm: Vec<Triangle> = stone_triangles()
        .into_iter()
        .map(|t| Triangle { normal: t.normal, vertices: t.vertices.map(|v| Vertex::new(v.0.map(|c| c * 1000.0))) })
        .collect();
    let path = write_binary("millimetres.stl", &mm);
    let text = error_of(&path, LengthUnit::Metre);
    assert_has(&text, &["largest extent is 58.2 m", "ballast stones are 10–150 mm", "set units = \"mm\""]);
    // The scanned-stone constructor passes the same error on.
    let e = ShapeTemplate::from_stl(&path, 15, &ScannedOptions::default()).unwrap_err();
    assert!(e.message.contains("units = \"mm\""));

    let metres = TriangleMesh::read_stl(STONE, LengthUnit::Metre).unwrap();
    let read = TriangleMesh::read_stl(&path, LengthUnit::Millimetre).unwrap();
    assert!((read.volume() / metres.volume() - 1.0).abs() < 1e-6);

    // And a metre file read as millimetres is too small.
    let text = error_of(Path::new(STONE), LengthUnit::Millimetre);
    assert_has(&text, &["largest extent is 0.058 mm", "set units = \"m\""]);
}

/// Text that is not STL, an empty file, a broken ASCII STL and a missing file
/// are each refused with the reason.
#[test]
fn not_an_stl_file() {
    let path = temp_path("notes.stl");
    std::fs::write(&path, "These are not the triangles you are looking for.\n".repeat(3)).unwrap();
    let text = error_of(&path, LengthUnit::Metre);
    assert_has(&text, &["not an STL file", "does not start with `solid`", "bytes"]);

    let path = temp_path("empty.stl");
    std::fs::write(&path, "").unwrap();
    assert_has(&error_of(&path, LengthUnit::Metre), &["the file is empty"]);

    let path = temp_path("broken_ascii.stl");
    std::fs::write(&path, "solid broken\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n").unwrap();
    assert_has(&error_of(&path, LengthUnit::Metre), &["not a readable STL file"]);

    assert_has(&error_of(Path::new("assets/stones/no_such_stone.stl"), LengthUnit::Metre), &["cannot read"]);
}

/// A regular-ish tetrahedron of 20 mm, wound outward.
fn tetrahedron(offset: f32) -> Vec<Triangle> {
    let p = [[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.02]]
        .map(|v: [f32; 3]| Vertex::new([v[0] + offset, v[1], v[2]]));
    let n = Normal::new([0.0, 0.0, 0.0]);
    [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
        .iter()
        .map(|f| Triangle { normal: n, vertices: f.map(|i| p[i]) })
        .collect()
}

/// An ASCII STL reads (a 20 mm tetrahedron's volume to 1e-6: its vertices
/// pass through f32), and so does a binary file whose header starts with
/// `solid`.
#[test]
fn ascii_and_solid_headed_binary_files_read() {
    let mut ascii = String::from("solid tetra\n");
    for t in tetrahedron(0.0) {
        ascii += "facet normal 0 0 0\nouter loop\n";
        for v in t.vertices {
            ascii += &format!("vertex {} {} {}\n", v.0[0], v.0[1], v.0[2]);
        }
        ascii += "endloop\nendfacet\n";
    }
    ascii += "endsolid tetra\n";
    let path = temp_path("tetra_ascii.stl");
    std::fs::write(&path, ascii).unwrap();
    let mesh = TriangleMesh::read_stl(&path, LengthUnit::Metre).unwrap();
    let exact = 0.02f64.powi(3) / 6.0;
    assert!((mesh.volume() / exact - 1.0).abs() < 1e-6);

    // Binary whose header starts with "solid", as some exporters write.
    let path = write_binary("tetra_solid_header.stl", &tetrahedron(0.0));
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[..11].copy_from_slice(b"solid tetra");
    std::fs::write(&path, bytes).unwrap();
    assert_eq!(TriangleMesh::read_stl(&path, LengthUnit::Metre).unwrap().triangles.len(), 4);
}

/// Two separate tetrahedra are refused as 2 closed surfaces, and two hinged
/// on one edge as not a single surface (an edge shared by four triangles).
#[test]
fn several_pieces_and_non_manifold_edges() {
    let mut two = tetrahedron(0.0);
    two.extend(tetrahedron(0.05));
    let text = error_of(&write_binary("two_pieces.stl", &two), LengthUnit::Metre);
    assert_has(&text, &["2 separate closed surfaces", "one closed surface"]);

    // Two closed tetrahedra hinged on one edge: four triangles meet there.
    let mut hinged = tetrahedron(0.0);
    // Negating turns the shared 0.0 coordinates into -0.0: still the same
    // vertices.
    let turned = |v: Vertex| Vertex::new([v.0[0], -v.0[1], -v.0[2]]);
    hinged
        .extend(tetrahedron(0.0).into_iter().map(|t| Triangle { normal: t.normal, vertices: t.vertices.map(turned) }));
    let text = error_of(&write_binary("hinged.stl", &hinged), LengthUnit::Metre);
    assert_has(&text, &["not a single surface", "1 edge(s) are shared by more than two triangles"]);
}
