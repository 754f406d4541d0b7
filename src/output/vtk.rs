//! Snapshots for ParaView as legacy VTK poly data: the balls as points, the
//! structure surfaces as polygons and the touching contacts as lines.
//!
//! Legacy *binary* (big-endian, as the format prescribes): a snapshot of
//! 1e5 balls is a third of its ASCII size and is written without formatting
//! floats, and the f64 values arrive in ParaView bit for bit.

use crate::math::{Real, Vec3};
use crate::world::World;
use crate::world::stones::Stones;
use anyhow::{Context, bail};
use std::path::Path;
use vtkio::model::{Attribute, Attributes, ByteOrder, DataSet, IOBuffer, PolyDataPiece, Version, VertexNumbers, Vtk};

/// Side of the square that draws a half-space when there are no stones to
/// size it by, m.
const BARE_HALF_SPACE_SIDE: Real = 1.0;

/// Writes one point per ball at its centre, with point data `radius`,
/// `body` (stone index), `shape` (template index), `velocity` (of the
/// ball centre, rotation of its stone included) and `speed`. Each point is
/// also a vertex cell, so ParaView draws it without a glyph filter.
pub fn write_particles(path: impl AsRef<Path>, world: &World) -> anyhow::Result<()> {
    let s = &world.stones;
    let n = s.ball_count();
    let velocity: Vec<Vec3> = (0..n).map(|k| ball_velocity(s, k)).collect();
    let piece = PolyDataPiece {
        points: flatten(&s.ball_position),
        verts: cells((0..n as u32).map(|k| [k])),
        data: Attributes {
            point: vec![
                Attribute::scalars("radius", 1).with_data(s.ball_radius.clone()),
                Attribute::scalars("body", 1).with_data(int_data(s.ball_body.iter().copied())),
                Attribute::scalars("shape", 1).with_data(int_data(s.ball_body.iter().map(|&b| s.shape[b as usize]))),
                Attribute::vectors("velocity").with_data(flatten(&velocity)),
                Attribute::scalars("speed", 1).with_data(velocity.iter().map(|v| v.length()).collect::<Vec<_>>()),
            ],
            cell: Vec::new(),
        },
        ..Default::default()
    };
    export(path.as_ref(), title("balls", world), piece)
}

/// Writes the surfaces of every enabled structure as polygons, with cell
/// data `structure` (index in `world.structures.list`): cuboids as six
/// outward-facing quads, triangle meshes as their triangles, half-spaces as a
/// square facing out of the half-space, of side 4 x the largest extent of the
/// stones' bounding box, centred on the plane's point nearest the stones'
/// centroid. The poses are the structures' current ones (valid before the
/// first step too).
pub fn write_structures(path: impl AsRef<Path>, world: &World) -> anyhow::Result<()> {
    let (centroid, side) = half_space_frame(&world.stones);
    let mut polygons = Polygons::default();
    for (k, frame) in world.structures.frames().iter().enumerate() {
        if !frame.enabled {
            continue;
        }
        let pose = &frame.pose;
        let structure = frame.structure;
        if let Some(half_space) = frame.shape.as_halfspace() {
            let normal = pose.rotation * half_space.normal;
            let centre = centroid - normal * (centroid - pose.translation).dot(normal);
            let u = normal.any_orthonormal_vector() * (0.5 * side);
            // (u, v, normal) is right-handed: the square faces along the normal.
            let v = normal.cross(u);
            polygons.add([centre - u - v, centre + u - v, centre + u + v, centre - u + v], &[[0, 1, 2, 3]], structure);
        } else if let Some(cuboid) = frame.shape.as_cuboid() {
            let h = cuboid.half_extents;
            let corners = (0..8).map(|c| {
                let sign = |bit: u32| if c & bit == 0 { -1.0 } else { 1.0 };
                pose.transform_point(Vec3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z))
            });
            polygons.add(corners, &CUBOID_FACES, structure);
        } else if let Some(mesh) = frame.shape.as_trimesh() {
            let vertices = mesh.vertices().iter().map(|&p| pose.transform_point(p));
            polygons.add(vertices, mesh.indices(), structure);
        } else {
            bail!(
                "structure '{}': surface {k} is neither a half-space, a cuboid nor a triangle mesh, which VTK output cannot draw",
                world.structures.list[structure as usize].name
            );
        }
    }
    let piece = PolyDataPiece {
        points: flatten(&polygons.points),
        // No polygon block without polygons, as for `cells`.
        polys: (!polygons.structure.is_empty()).then_some(VertexNumbers::Legacy {
            num_cells: polygons.structure.len() as u32,
            vertices: polygons.vertices,
        }),
        data: Attributes {
            point: Vec::new(),
            cell: vec![Attribute::scalars("structure", 1).with_data(polygons.structure)],
        },
        ..Default::default()
    };
    export(path.as_ref(), title("structures", world), piece)
}

/// Writes one line per touching ball–ball pair of the last force pass (none
/// before the first step), between the two ball centres, with cell data
/// `normal_force` (N).
pub fn write_contacts(path: impl AsRef<Path>, world: &World) -> anyhow::Result<()> {
    let s = &world.stones;
    let mut points = Vec::new();
    let mut normal_force = Vec::new();
    for (pair, result) in world.neighbors.pairs.iter().zip(world.pair_results()) {
        if result.is_touching() {
            points.push(s.ball_position[pair[0] as usize]);
            points.push(s.ball_position[pair[1] as usize]);
            normal_force.push(result.normal_force);
        }
    }
    let piece = PolyDataPiece {
        points: flatten(&points),
        lines: cells((0..normal_force.len() as u32).map(|k| [2 * k, 2 * k + 1])),
        data: Attributes {
            point: Vec::new(),
            cell: vec![Attribute::scalars("normal_force", 1).with_data(normal_force)],
        },
        ..Default::default()
    };
    export(path.as_ref(), title("contacts", world), piece)
}

/// Corners of a cuboid are numbered by the signs of (x, y, z) as bits 0-2
/// (bit set: +). Each face lists its corners counter-clockwise seen from
/// outside, so polygon normals point out of the solid.
const CUBOID_FACES: [[u32; 4]; 6] = [
    [0, 4, 6, 2], // -x
    [1, 3, 7, 5], // +x
    [0, 1, 5, 4], // -y
    [2, 6, 7, 3], // +y
    [0, 2, 3, 1], // -z
    [4, 5, 7, 6], // +z
];

/// Polygon soup with the structure of each polygon.
#[derive(Default)]
struct Polygons {
    points: Vec<Vec3>,
    /// Legacy layout: `n i_1 .. i_n` per polygon.
    vertices: Vec<u32>,
    structure: Vec<i32>,
}

impl Polygons {
    /// Adds `corners` and the faces that index them (from 0).
    fn add<const N: usize>(&mut self, corners: impl IntoIterator<Item = Vec3>, faces: &[[u32; N]], structure: u32) {
        let base = self.points.len() as u32;
        self.points.extend(corners);
        for face in faces {
            self.vertices.push(N as u32);
            self.vertices.extend(face.iter().map(|&i| base + i));
            self.structure.push(structure as i32);
        }
    }
}

/// Centroid of the stones and the side of a half-space square: 4 x the
/// largest extent of the balls' bounding box, so the plane is seen well past
/// the specimen.
fn half_space_frame(stones: &Stones) -> (Vec3, Real) {
    if stones.is_empty() {
        return (Vec3::ZERO, BARE_HALF_SPACE_SIDE);
    }
    let centroid = stones.position.iter().sum::<Vec3>() / stones.len() as Real;
    let (low, high) = stones
        .ball_position
        .iter()
        .zip(&stones.ball_radius)
        .fold((Vec3::splat(Real::INFINITY), Vec3::splat(Real::NEG_INFINITY)), |(low, high), (&x, &r)| {
            (low.min(x - r), high.max(x + r))
        });
    (centroid, 4.0 * (high - low).max_element())
}

/// Velocity of ball `k`'s centre as a point of its rigid stone.
fn ball_velocity(s: &Stones, k: usize) -> Vec3 {
    let b = s.ball_body[k] as usize;
    s.velocity[b] + s.angular_velocity[b].cross(s.ball_position[k] - s.position[b])
}

fn flatten(points: &[Vec3]) -> IOBuffer {
    points.iter().flat_map(|p| p.to_array()).collect::<Vec<Real>>().into()
}

/// Indices as VTK `int` (32-bit signed, what ParaView's legacy reader takes;
/// ball, stone and template counts stay far below 2^31).
fn int_data(values: impl Iterator<Item = u32>) -> Vec<i32> {
    values.map(|v| v as i32).collect()
}

/// Legacy cell list of cells with `N` points each; None when there are no
/// cells, as VTK's reader fails on an empty cell block (`VERTICES 0 0`).
fn cells<const N: usize>(list: impl ExactSizeIterator<Item = [u32; N]>) -> Option<VertexNumbers> {
    (list.len() > 0).then(|| VertexNumbers::Legacy {
        num_cells: list.len() as u32,
        vertices: list.flat_map(|c| std::iter::once(N as u32).chain(c)).collect(),
    })
}

fn title(what: &str, world: &World) -> String {
    format!("ballast {what} at t = {} s (step {})", world.time, world.step_count)
}

fn export(path: &Path, title: String, piece: PolyDataPiece) -> anyhow::Result<()> {
    let vtk = Vtk {
        version: Version::new((2, 0)),
        title,
        byte_order: ByteOrder::BigEndian,
        data: DataSet::inline(piece),
        file_path: None,
    };
    // Into memory first: a buffered file writer would lose the error of its
    // last flush.
    let mut bytes = Vec::new();
    vtk.write_legacy(&mut bytes).with_context(|| format!("encoding VTK file {}", path.display()))?;
    std::fs::write(path, bytes).with_context(|| format!("writing VTK file {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::law::{InteractionSpec, PairTable};
    use crate::material::Material;
    use crate::math::{Pose, Quat};
    use crate::shape::ShapeTemplate;
    use crate::world::stones::Placement;
    use crate::world::structures::Motion;
    use rapier3d_f64::geometry::SharedShape;
    use std::path::PathBuf;

    /// Two overlapping balls on a floor, beside a box and a one-triangle mesh.
    fn small_world() -> World {
        let rock = Material { name: "rock".into(), youngs_modulus: 1e8, poisson_ratio: 0.25, density: 2600.0 };
        let mut laws = PairTable::new(1);
        laws.set(0, 0, InteractionSpec::new(0.5, 0.5).law(&rock, &rock));
        let mut world = World::new(vec![rock], laws, Vec3::ZERO, 1e-7, 1e-3);
        let shape = world.add_template(ShapeTemplate::sphere("ball", 0.01));
        for (x, v) in [(0.0, 0.5), (0.0199, -0.5)] {
            let mut at = Placement::at_rest(Vec3::new(x, 0.0, 0.0105), Quat::IDENTITY);
            at.velocity = Vec3::new(v, 0.0, 0.0);
            world.add_stone(shape, 0, at);
        }
        let fixed = |world: &mut World, name: &str, pose: Pose, shape: SharedShape| {
            world.add_structure(name, Motion::Fixed, pose, vec![(shape, Pose::IDENTITY)], 0, 0.0);
        };
        fixed(&mut world, "floor", Pose::IDENTITY, SharedShape::halfspace(Vec3::Z));
        fixed(
            &mut world,
            "block",
            Pose::from_parts(Vec3::new(1.0, 0.0, 0.5), Quat::from_rotation_z(0.3)),
            SharedShape::cuboid(0.1, 0.2, 0.3),
        );
        let triangle = SharedShape::trimesh(
            vec![Vec3::new(-1.0, 0.0, 0.0), Vec3::new(-1.0, 1.0, 0.0), Vec3::new(-1.0, 0.0, 1.0)],
            vec![[0, 1, 2]],
        )
        .unwrap();
        fixed(&mut world, "plate", Pose::IDENTITY, triangle);
        world.step().unwrap();
        world
    }

    fn scratch(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("ballast_{name}_{}.vtk", std::process::id()))
    }

    /// Reads a legacy file back with vtkio and returns its single piece.
    fn read_back(path: &Path) -> PolyDataPiece {
        let vtk = Vtk::import(path).unwrap();
        std::fs::remove_file(path).unwrap();
        match vtk.data {
            DataSet::PolyData { mut pieces, .. } => match pieces.remove(0) {
                vtkio::model::Piece::Inline(piece) => *piece,
                _ => panic!("piece not inline"),
            },
            _ => panic!("not poly data"),
        }
    }

    fn point_data<'a>(piece: &'a PolyDataPiece, name: &str) -> &'a IOBuffer {
        attribute(&piece.data.point, name)
    }

    fn attribute<'a>(attributes: &'a [Attribute], name: &str) -> &'a IOBuffer {
        match attributes.iter().find(|a| a.name() == name) {
            Some(Attribute::DataArray(array)) => &array.data,
            _ => panic!("no attribute '{name}'"),
        }
    }

    fn doubles(buffer: &IOBuffer) -> Vec<f64> {
        buffer.iter::<f64>().expect("f64 data").copied().collect()
    }

    #[test]
    fn particles_read_back() {
        let world = small_world();
        let path = scratch("particles");
        write_particles(&path, &world).unwrap();
        let piece = read_back(&path);
        assert_eq!(piece.num_points(), 2);
        let s = &world.stones;
        let x = doubles(&piece.points);
        assert_eq!(x[3..6], s.ball_position[1].to_array());
        assert_eq!(doubles(point_data(&piece, "radius")), [0.01, 0.01]);
        let body: Vec<i32> = point_data(&piece, "body").iter::<i32>().unwrap().copied().collect();
        assert_eq!(body, [0, 1]);
        let velocity = doubles(point_data(&piece, "velocity"));
        assert_eq!(velocity[0], s.velocity[0].x);
        assert_eq!(doubles(point_data(&piece, "speed"))[1], s.velocity[1].length());
        assert_eq!(piece.verts.unwrap().num_cells(), 2);
    }

    #[test]
    fn structures_read_back_as_outward_polygons() {
        let world = small_world();
        let path = scratch("structures");
        write_structures(&path, &world).unwrap();
        let piece = read_back(&path);
        // Floor square (4) + box corners (8) + triangle (3).
        assert_eq!(piece.num_points(), 15);
        let structure: Vec<i32> = attribute(&piece.data.cell, "structure").iter::<i32>().unwrap().copied().collect();
        assert_eq!(structure, [0, 1, 1, 1, 1, 1, 1, 2]);
        let x = doubles(&piece.points);
        let point = |i: u32| Vec3::from_slice(&x[3 * i as usize..]);
        let (_, vertices) = piece.polys.unwrap().into_legacy();
        let mut cursor = vertices.as_slice();
        let block = Vec3::new(1.0, 0.0, 0.5);
        for (k, &s) in structure.iter().enumerate() {
            let (n, rest) = cursor.split_first().unwrap();
            let (face, rest) = rest.split_at(*n as usize);
            cursor = rest;
            let corners: Vec<Vec3> = face.iter().map(|&i| point(i)).collect();
            let normal = (corners[1] - corners[0]).cross(corners[2] - corners[1]);
            let centre = corners.iter().sum::<Vec3>() / corners.len() as Real;
            if s == 0 {
                // The floor square: on z = 0, facing up, under the stones.
                assert!(normal.normalize().abs_diff_eq(Vec3::Z, 1e-12));
                assert!(corners.iter().all(|c| c.z.abs() < 1e-12));
                assert!((centre.x - 0.00995).abs() < 1e-9 && centre.y.abs() < 1e-9);
                // Bounding box extent 0.0399 m (along x, less one step's approach), times 4.
                assert!(((corners[1] - corners[0]).length() - 0.1596).abs() < 1e-6);
            } else if s == 1 {
                assert!(normal.dot(centre - block) > 0.0, "box face {k} faces inwards");
            }
        }
    }

    #[test]
    fn an_empty_world_writes_files_without_cell_blocks() {
        let world = World::new(Vec::new(), PairTable::new(0), Vec3::ZERO, 1e-7, 1e-3);
        let path = scratch("empty");
        for write in [write_particles, write_structures, write_contacts] {
            write(&path, &world).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            let text = String::from_utf8_lossy(&bytes);
            assert!(!text.contains(" 0 0\n"), "empty cell block in {text}");
            let piece = read_back(&path);
            assert_eq!(piece.num_points(), 0);
        }
    }

    #[test]
    fn contacts_read_back() {
        let world = small_world();
        let touching = world.pair_results()[0];
        assert!(touching.is_touching());
        let path = scratch("contacts");
        write_contacts(&path, &world).unwrap();
        let piece = read_back(&path);
        assert_eq!(piece.num_points(), 2);
        assert_eq!(piece.lines.unwrap().num_cells(), 1);
        assert_eq!(doubles(attribute(&piece.data.cell, "normal_force")), [touching.normal_force]);
    }
}
