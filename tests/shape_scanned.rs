//! Scanned stones: fitted spheres stay inside the mesh (checked without the
//! fit's own geometry code), cover a sane share of it, and the mesh figures
//! match the stones' manifest.

use std::f64::consts::PI;

use ballast::math::Vec3;
use ballast::shape::{
    LengthUnit, ScannedOptions, ShapeKind, ShapeTemplate, SphereFitOptions, TriangleMesh, fit_spheres,
};

/// The stone's triangles straight from the file, in f64 metres.
fn raw_triangles(path: &str) -> Vec<[Vec3; 3]> {
    let stl = stl_io::read_stl(&mut std::fs::File::open(path).unwrap()).unwrap();
    let v = |i: usize| {
        let p = stl.vertices[i].0;
        Vec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    };
    stl.faces.iter().map(|f| [v(f.vertices[0]), v(f.vertices[1]), v(f.vertices[2])]).collect()
}

/// Closest point to `p` on triangle (a, b, c): Ericson, Real-Time Collision
/// Detection, 5.1.5, by Voronoi regions.
fn closest_on_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Winding number of a closed surface around `p` (1 inside, 0 outside): the
/// solid angles of the triangles (Van Oosterom & Strackee) over 4 pi.
fn winding_number(p: Vec3, triangles: &[[Vec3; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| v - p);
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            let num = a.dot(b.cross(c));
            let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
            2.0 * num.atan2(den)
        })
        .sum::<f64>()
        / (4.0 * PI)
}

/// Fifteen spheres fitted to each of two stones lie inside the mesh, checked
/// on the file's own triangles: each centre has winding number 1 (to 1e-6,
/// rounding of a sum of solid angles), and each radius is at most the
/// distance to the nearest triangle (plus 1e-12 m of rounding). The same
/// input gives the same fit bit for bit.
#[test]
fn fitted_spheres_lie_inside_the_stone() {
    for stone in ["stone_003", "stone_013"] {
        let path = format!("assets/stones/{stone}.stl");
        let mesh = TriangleMesh::read_stl(&path, LengthUnit::Metre).unwrap();
        let start = std::time::Instant::now();
        let fit = fit_spheres(&mesh, &SphereFitOptions { n_spheres: 15, resolution: 64 });
        let took = start.elapsed();
        assert_eq!(fit.spheres.len(), 15);
        let triangles = raw_triangles(&path);
        for s in &fit.spheres {
            let w = winding_number(s.centre, &triangles);
            assert!((w - 1.0).abs() < 1e-6, "{stone}: centre {} has winding number {w}", s.centre);
            let gap = triangles
                .iter()
                .map(|&t| (closest_on_triangle(s.centre, t) - s.centre).length())
                .fold(f64::INFINITY, f64::min);
            assert!(s.radius <= gap + 1e-12, "{stone}: sphere {s:?} crosses the surface (distance {gap})");
        }
        println!(
            "{stone}: 15 spheres in {took:?} (test profile), radii {:.1}..{:.1} mm, voxel {:.2} mm, {:.1} % of voxels covered",
            fit.spheres.iter().map(|s| s.radius).fold(f64::INFINITY, f64::min) * 1e3,
            fit.spheres.iter().map(|s| s.radius).fold(0.0, f64::max) * 1e3,
            fit.voxel_size * 1e3,
            100.0 * fit.covered_voxels as f64 / fit.interior_voxels as f64
        );
        // Same input, same fit, bit for bit.
        assert_eq!(fit, fit_spheres(&mesh, &SphereFitOptions { n_spheres: 15, resolution: 64 }));
    }
}

/// A scanned template of stone_003: its 15 spheres' union holds 0.55 to 0.95
/// of the mesh volume (a wide band about seed 004's ~0.75 for 15-sphere
/// stones: a sane share, not a measured one), weighed by the union by default
/// and integrated within 0.5 %. Rescaled to the mesh volume, the inertia
/// scales by the same factor (to 1e-12: rounding) and the spheres stay. Zero
/// spheres are refused.
#[test]
fn scanned_template_reports_volume_ratio_and_sphericity() {
    let path = "assets/stones/stone_003.stl";
    let mesh = TriangleMesh::read_stl(path, LengthUnit::Metre).unwrap();
    let t = ShapeTemplate::from_stl(path, 15, &ScannedOptions::default()).unwrap();
    assert_eq!((t.kind, t.name.as_str(), t.spheres.len()), (ShapeKind::Scanned, "stone_003", 15));
    let ratio = t.report.volume_ratio.unwrap();
    println!(
        "stone_003: union / mesh volume {ratio:.3} with 15 spheres (seed 004: ~0.75), psi {:.3}, sieve {:.1} mm",
        t.report.mesh_sphericity.unwrap(),
        t.sieve_size * 1e3
    );
    assert!((0.55..0.95).contains(&ratio), "volume ratio {ratio}");
    assert_eq!(t.report.mesh_volume, Some(mesh.volume()));
    assert_eq!(t.volume, t.report.union_volume, "mass from the union by default");
    assert!(t.report.integration_tolerance < 0.005);
    // Body frame: centre of mass at the origin, so sphere centres balance
    // roughly (exactly only for non-overlapping spheres).
    let spread = t.spheres.iter().map(|s| s.centre.length()).fold(0.0, f64::max);
    assert!(t.bounding_radius >= spread);

    let heavy = ShapeTemplate::from_stl(
        path,
        15,
        &ScannedOptions { rescale_to_mesh_volume: true, ..ScannedOptions::default() },
    )
    .unwrap();
    assert_eq!(heavy.volume, mesh.volume());
    let factor = mesh.volume() / t.report.union_volume;
    assert!(
        (heavy.principal_inertia_per_density - t.principal_inertia_per_density * factor).length()
            < 1e-12 * heavy.principal_inertia_per_density.length()
    );
    assert_eq!(heavy.spheres, t.spheres);

    let e = ShapeTemplate::from_stl(path, 0, &ScannedOptions::default()).unwrap_err();
    assert!(e.to_string().contains(path) && e.location == "n_spheres" && e.message.contains("at least 1"));
}

/// Each of the 27 meshes matches the manifest: volume and surface area to
/// 1e-5, a margin over the manifest's 7 significant digits (5e-7) and the f32
/// vertices (about 1e-7); sphericity to 0.0006, its 3 decimals' half unit
/// (0.0005) with room for rounding; and the mesh is centred on its volume
/// centroid to 1 um, far above the f32 vertices' nanometres.
#[test]
fn mesh_figures_match_the_manifest() {
    let manifest = std::fs::read_to_string("assets/stones/manifest.csv").unwrap();
    let mut lines = manifest.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (file, volume, area, psi) = (col("file"), col("volume_m3"), col("surface_area_m2"), col("sphericity"));
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let mesh = TriangleMesh::read_stl(format!("assets/stones/{}", f[file]), LengthUnit::Metre).unwrap();
        let number = |i: usize| f[i].parse::<f64>().unwrap();
        // The manifest rounds to 7 significant digits and psi to 3 decimals.
        assert!((mesh.volume() / number(volume) - 1.0).abs() < 1e-5, "{}: volume {}", f[file], mesh.volume());
        assert!((mesh.surface_area() / number(area) - 1.0).abs() < 1e-5, "{}: area", f[file]);
        assert!((mesh.sphericity() - number(psi)).abs() <= 0.0006, "{}: psi {}", f[file], mesh.sphericity());
        // Centred on the volume centroid, as the README says.
        assert!(mesh.centroid().length() < 1e-6, "{}: centroid {}", f[file], mesh.centroid());
        rows += 1;
    }
    assert_eq!(rows, 27);
}
