//! Fuzzing the STL reader of scanned stones (`TriangleMesh::read_stl`, whose
//! parsing the push test's sleeper mesh shares): a closed mesh (an
//! octahedron, or a shipped scanned stone) edited as a mesh (hostile
//! coordinates, welded corners, dropped, repeated and flipped triangles,
//! wrong units), written as binary STL, as binary STL whose header starts
//! with `solid`, or as ASCII STL, then edited as bytes, and read in metres
//! and in millimetres. Mesh edits keep the file readable, so the checks
//! behind the parser (size, degenerate triangles, topology, winding) see
//! them; byte edits test the parsing. Whatever the bytes, the reader returns
//! a mesh or an error naming the file, never a panic.
//!
//! A file that panics is left in target/tmp/fuzz_crashes/stl/.

use crate::util::fuzz::{Dictionary, Edit, apply, edits, keep_crash, no_panic, words};
use crate::util::scratch;
use ballast::shape::{LengthUnit, TriangleMesh};
use proptest::prelude::*;
use proptest::sample::Index;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;

type Triangle = [[f32; 3]; 3];

/// An octahedron of 40 mm half-diagonal, outward wound, in metres.
fn octahedron() -> Vec<Triangle> {
    let r = 0.04;
    let (px, nx, py, ny, pz, nz) =
        ([r, 0.0, 0.0], [-r, 0.0, 0.0], [0.0, r, 0.0], [0.0, -r, 0.0], [0.0, 0.0, r], [0.0, 0.0, -r]);
    vec![[px, py, pz], [py, nx, pz], [nx, ny, pz], [ny, px, pz], [py, px, nz], [nx, py, nz], [ny, nx, nz], [px, ny, nz]]
}

/// The triangles of a binary STL file.
fn binary_triangles(bytes: &[u8]) -> Vec<Triangle> {
    let float = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().expect("four bytes"));
    (84..bytes.len())
        .step_by(50)
        .map(|record| std::array::from_fn(|v| std::array::from_fn(|c| float(record + 12 + 12 * v + 4 * c))))
        .collect()
}

/// The meshes edits start from: small (every case reads fast) and a
/// scanned stone of 3,000 triangles (what users give).
static MESHES: LazyLock<Vec<Vec<Triangle>>> = LazyLock::new(|| {
    let stone = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/stones/stone_004.stl");
    vec![octahedron(), binary_triangles(&std::fs::read(stone).expect("a shipped stone"))]
});

/// Coordinates that break naive geometry: non-finite, zero, extremes,
/// subnormal, and sizes of the wrong units.
const HOSTILE_FLOATS: [f32; 14] = [
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    0.0,
    -0.0,
    1e38,
    -1e38,
    f32::MAX,
    f32::MIN_POSITIVE,
    1e-45,
    1e-30,
    0.04,
    -0.04,
    40.0,
];

/// One edit of a mesh.
#[derive(Debug, Clone)]
enum MeshEdit {
    /// Set a corner's coordinate to a hostile float.
    Coordinate { triangle: Index, corner: Index, axis: Index, value: Index },
    /// Move a corner onto another triangle's corner: degenerate triangles,
    /// edges shared by more than two triangles.
    Weld { triangle: Index, corner: Index, onto: Index, onto_corner: Index },
    /// Remove a triangle: an open mesh.
    Drop { triangle: Index },
    /// Repeat a triangle.
    Repeat { triangle: Index },
    /// Reverse a triangle's winding.
    Flip { triangle: Index },
    /// Scale every coordinate (wrong units, a mirrored or flattened mesh).
    Scale { factor: Index },
}

const SCALES: [f32; 6] = [1e-3, 1e3, 1e6, -1.0, 0.0, 1e-9];

fn mesh_edit() -> impl Strategy<Value = MeshEdit> {
    let k = any::<Index>;
    prop_oneof![
        4 => (k(), k(), k(), k()).prop_map(|(triangle, corner, axis, value)| MeshEdit::Coordinate { triangle, corner, axis, value }),
        2 => (k(), k(), k(), k()).prop_map(|(triangle, corner, onto, onto_corner)| MeshEdit::Weld { triangle, corner, onto, onto_corner }),
        2 => k().prop_map(|triangle| MeshEdit::Drop { triangle }),
        1 => k().prop_map(|triangle| MeshEdit::Repeat { triangle }),
        2 => k().prop_map(|triangle| MeshEdit::Flip { triangle }),
        1 => k().prop_map(|factor| MeshEdit::Scale { factor }),
    ]
}

fn edit_mesh(mesh: &mut Vec<Triangle>, edit: &MeshEdit) {
    if mesh.is_empty() {
        return;
    }
    let pick = |k: &Index, n: usize| k.index(n);
    match edit {
        MeshEdit::Coordinate { triangle, corner, axis, value } => {
            let t = pick(triangle, mesh.len());
            mesh[t][pick(corner, 3)][pick(axis, 3)] = HOSTILE_FLOATS[pick(value, HOSTILE_FLOATS.len())];
        }
        MeshEdit::Weld { triangle, corner, onto, onto_corner } => {
            let target = mesh[pick(onto, mesh.len())][pick(onto_corner, 3)];
            let t = pick(triangle, mesh.len());
            mesh[t][pick(corner, 3)] = target;
        }
        MeshEdit::Drop { triangle } => {
            mesh.remove(pick(triangle, mesh.len()));
        }
        MeshEdit::Repeat { triangle } => {
            let t = pick(triangle, mesh.len());
            mesh.insert(t, mesh[t]);
        }
        MeshEdit::Flip { triangle } => {
            let t = pick(triangle, mesh.len());
            mesh[t].swap(1, 2);
        }
        MeshEdit::Scale { factor } => {
            let factor = SCALES[pick(factor, SCALES.len())];
            mesh.iter_mut().flatten().flatten().for_each(|c| *c *= factor);
        }
    }
}

fn binary_stl(header: &[u8], triangles: &[Triangle]) -> Vec<u8> {
    let mut bytes = vec![b' '; 80];
    bytes[..header.len()].copy_from_slice(header);
    bytes.extend((triangles.len() as u32).to_le_bytes());
    for triangle in triangles {
        // A zero normal: readers recompute it from the winding.
        bytes.extend([0u8; 12]);
        for coordinate in triangle.iter().flatten() {
            bytes.extend(coordinate.to_le_bytes());
        }
        bytes.extend([0u8; 2]);
    }
    bytes
}

fn ascii_stl(triangles: &[Triangle]) -> Vec<u8> {
    let mut text = String::from("solid stone\n");
    for triangle in triangles {
        text.push_str("  facet normal 0 0 0\n    outer loop\n");
        for [x, y, z] in triangle {
            text.push_str(&format!("      vertex {x:e} {y:e} {z:e}\n"));
        }
        text.push_str("    endloop\n  endfacet\n");
    }
    text.push_str("endsolid stone\n");
    text.into_bytes()
}

/// How a mesh is written.
fn encode(triangles: &[Triangle], encoding: usize) -> Vec<u8> {
    match encoding {
        0 => binary_stl(b"a stone", triangles),
        // Some exporters start a binary header with `solid`.
        1 => binary_stl(b"solid stone, but binary", triangles),
        _ => ascii_stl(triangles),
    }
}

/// STL keywords and binary fields (hostile floats and triangle counts) to
/// insert and write over; hostile numbers for the numbers of ASCII STL.
static DICTIONARY: LazyLock<Dictionary> = LazyLock::new(|| {
    let mut entries = words(&[
        "solid",
        "solid ",
        "facet normal 0 0 1\n",
        "facet",
        "normal",
        "outer loop\n",
        "vertex",
        "vertex 0 0 0\n",
        "endloop\n",
        "endfacet\n",
        "endsolid\n",
        "\n",
        " ",
    ]);
    entries.extend(HOSTILE_FLOATS.iter().map(|f| f.to_le_bytes().to_vec()));
    for count in [0u32, 1, 7, 9, 0x7fff_ffff, u32::MAX] {
        entries.push(count.to_le_bytes().to_vec());
    }
    let values = words(&["nan", "inf", "-inf", "1e38", "1e39", "-0", "0", "0.04", "-0.04", "1e-30", "x"]);
    Dictionary { words: entries, values }
});

/// Where each case's file is written.
static DIR: LazyLock<PathBuf> = LazyLock::new(|| scratch("fuzz_stl"));

/// Reads `path` in `units`: whether the reader refused it, or what went
/// wrong (a panic, or an error that does not name the file).
fn read(path: &Path, units: LengthUnit) -> Result<bool, String> {
    match no_panic(|| TriangleMesh::read_stl(path, units)) {
        Err(panic) => Err(format!("the STL reader panicked: {panic}")),
        Ok(Ok(_)) => Ok(false),
        Ok(Err(e)) if e.file != path.display().to_string() || e.message.is_empty() => {
            Err(format!("the error does not name the file or say what: {e:?}"))
        }
        Ok(Err(_)) => Ok(true),
    }
}

/// The meshes are valid stones in every encoding: edits start from a file
/// that reads.
#[test]
fn the_seeds_read() {
    for (k, mesh) in MESHES.iter().enumerate() {
        for encoding in 0..3 {
            let path = scratch(&format!("fuzz_stl_seed_{k}_{encoding}")).join("seed.stl");
            std::fs::write(&path, encode(mesh, encoding)).expect("writing a seed");
            TriangleMesh::read_stl(&path, LengthUnit::Metre)
                .unwrap_or_else(|e| panic!("mesh {k} in encoding {encoding}: {e}"));
        }
    }
}

/// Byte edits of the written file: none in half the cases, so that the
/// mesh edits reach the checks behind the parser.
fn byte_edits() -> impl Strategy<Value = Vec<Edit>> {
    prop_oneof![Just(Vec::new()), edits(16, 1..4)]
}

proptest! {
    #[test]
    fn edited_stl_files_give_a_mesh_or_an_error(
        mesh in any::<Index>(),
        mesh_edits in prop::collection::vec(mesh_edit(), 0..5),
        encoding in 0usize..3,
        byte_edits in byte_edits(),
        // Mostly metres, the meshes' own unit, so that the checks behind the
        // size check see them.
        units in prop_oneof![3 => Just(LengthUnit::Metre), 1 => Just(LengthUnit::Millimetre)],
    ) {
        let mut triangles = MESHES[mesh.index(MESHES.len())].clone();
        for edit in &mesh_edits {
            edit_mesh(&mut triangles, edit);
        }
        let bytes = apply(&encode(&triangles, encoding), &byte_edits, &DICTIONARY);
        let path = DIR.join("mesh.stl");
        std::fs::write(&path, &bytes).expect("writing the fuzzed file");
        if let Err(failure) = read(&path, units) {
            let kept = keep_crash("stl", "last.stl", &bytes);
            prop_assert!(false, "{failure} (units {units:?})\ninput kept in {}", kept.display());
        }
    }
}
