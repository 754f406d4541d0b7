//! Mass properties of sphere unions against closed forms, the template
//! constructors, and the clump template files (shipped ones and bad ones).

use crate::util::scratch;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use ballast::math::Vec3;
use ballast::shape::mass_properties::DEFAULT_RESOLUTION;
use ballast::shape::{ClumpOptions, ShapeKind, ShapeTemplate, Sphere, UnionMassProperties, read_clump_file};

/// Relative tolerance the integration is held to at the default resolution.
const TOLERANCE: f64 = 0.005;

/// Union of two equal spheres of radius r whose centres are d apart, about
/// its centroid (midway), x along the line of centres.
///
/// Measures add: union = S1 + S2 - lens, for volume and every moment about
/// the same point. Put sphere 2 at x = +a, a = d/2; the half of the lens with
/// x >= 0 is the cap of sphere 1 beyond the plane x = 0, i.e. the points at
/// distance u = x + a from sphere 1's centre with a <= u <= r, slices of
/// radius rho^2 = r^2 - u^2. The other half is its mirror image. A disc of
/// radius rho has area pi rho^2, polar moment pi rho^4 / 2 and in-plane
/// second moment int z^2 = pi rho^4 / 4. So, with
///   A = int_a^r (r^2 - u^2) du,
///   B = int_a^r (r^2 - u^2)^2 du,
///   C = int_a^r (u - a)^2 (r^2 - u^2) du     (x^2 = (u - a)^2),
/// lens volume = 2 pi A, lens I_xx = 2 (pi / 2) B = pi B,
/// lens I_yy = 2 (pi C + pi B / 4).
/// Each sphere: V_s = 4/3 pi r^3, I_xx = 2/5 V_s r^2, I_yy = 2/5 V_s r^2 + V_s a^2
/// (parallel axes). The union's principal moments are (I_xx, I_yy, I_yy),
/// ascending for d > 0. A is checked against the textbook lens volume
/// pi (4r + d)(2r - d)^2 / 12.
fn two_sphere_union(r: f64, d: f64) -> (f64, [f64; 3]) {
    let a = d / 2.0;
    let prim_a = |u: f64| r * r * u - u.powi(3) / 3.0;
    let prim_b = |u: f64| r.powi(4) * u - 2.0 / 3.0 * r * r * u.powi(3) + u.powi(5) / 5.0;
    let prim_c = |u: f64| {
        r * r * u.powi(3) / 3.0 - u.powi(5) / 5.0 - a * r * r * u * u + a * u.powi(4) / 2.0 + a * a * r * r * u
            - a * a * u.powi(3) / 3.0
    };
    let (ia, ib, ic) = (prim_a(r) - prim_a(a), prim_b(r) - prim_b(a), prim_c(r) - prim_c(a));
    let lens_volume = 2.0 * PI * ia;
    let textbook = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
    assert!((lens_volume - textbook).abs() < 1e-12 * textbook, "lens volume derivation");
    let vs = 4.0 / 3.0 * PI * r.powi(3);
    let volume = 2.0 * vs - lens_volume;
    let ixx = 2.0 * (0.4 * vs * r * r) - PI * ib;
    let iyy = 2.0 * (0.4 * vs * r * r + vs * a * a) - 2.0 * (PI * ic + PI * ib / 4.0);
    (volume, [ixx, iyy, iyy])
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn two_overlapping_spheres_match_the_lens_formulas() {
    // Line of centres off every axis and away from the origin, so the
    // principal frame has real work to do.
    let axis = Vec3::new(1.0, 2.0, -0.5).normalize();
    let centre = Vec3::new(0.3, -0.2, 0.7);
    for (r, d) in [(0.01, 0.005), (0.01, 0.01), (0.02, 0.03), (0.015, 0.001)] {
        let spheres = [
            Sphere { centre: centre - axis * (d / 2.0), radius: r },
            Sphere { centre: centre + axis * (d / 2.0), radius: r },
        ];
        let (volume, moments) = two_sphere_union(r, d);
        let m = UnionMassProperties::of_spheres(&spheres, DEFAULT_RESOLUTION);
        let frame = m.principal_frame();
        let got = frame.moments.to_array();
        let errors = [rel(m.volume, volume), rel(got[0], moments[0]), rel(got[1], moments[1]), rel(got[2], moments[2])];
        let shown: Vec<String> = errors.iter().map(|e| format!("{e:.1e}")).collect();
        println!("r {r} d {d}: relative errors {shown:?} (V, I1, I2, I3), reported tolerance {:.1e}", m.tolerance);
        for e in errors {
            assert!(e < TOLERANCE, "error {e} above {TOLERANCE}");
            assert!(e <= m.tolerance, "error {e} above the reported tolerance {}", m.tolerance);
        }
        assert!(m.tolerance < TOLERANCE);
        assert!((m.centroid - centre).length() < 1e-4 * r, "centroid {} vs {centre}", m.centroid);
        // Smallest moment about the line of centres; the axis is only as
        // sharp as the moments' tolerance over their relative gap.
        let e0 = frame.rotation * Vec3::X;
        let gap = (moments[1] - moments[0]) / moments[1];
        let angle = e0.dot(axis).abs().min(1.0).acos();
        println!("  first axis off the line of centres by {angle:.1e} rad (moment gap {gap:.1e})");
        assert!(angle < m.tolerance / gap, "first principal axis {e0} vs {axis}");

        let t = ShapeTemplate::clump("pair", &spheres, &ClumpOptions::default()).unwrap();
        assert_eq!(t.kind, ShapeKind::Clump);
        // In the body frame the centres sit on x at -d/2 and +d/2, up to the
        // centroid's integration error.
        let mut xs: Vec<f64> = t.spheres.iter().map(|s| s.centre.x).collect();
        xs.sort_by(f64::total_cmp);
        assert!((xs[0] + d / 2.0).abs() < 1e-4 * r && (xs[1] - d / 2.0).abs() < 1e-4 * r, "{xs:?}");
        assert!(t.spheres.iter().all(|s| s.centre.y.abs() < 1e-4 * r && s.centre.z.abs() < 1e-4 * r));
        assert!(rel(t.bounding_radius, d / 2.0 + r) < 1e-4);
        assert!(rel(t.sieve_size, 2.0 * r) < 1e-4, "sieve size is the intermediate extent, 2r");
    }
}

#[test]
fn principal_frame_is_right_handed_and_ascending() {
    let spheres = read_clump_file("assets/clumps/seed004_aspect15_10.txt").unwrap();
    let frame = UnionMassProperties::of_spheres(&spheres, DEFAULT_RESOLUTION).principal_frame();
    let (x, y, z) = (frame.rotation * Vec3::X, frame.rotation * Vec3::Y, frame.rotation * Vec3::Z);
    assert!((x.cross(y) - z).length() < 1e-12);
    assert!(frame.moments.x <= frame.moments.y && frame.moments.y <= frame.moments.z);
}

#[test]
fn single_sphere_is_exact() {
    let r = 0.0237;
    let volume = 4.0 / 3.0 * PI * r * r * r;
    let s = Sphere { centre: Vec3::new(1.0, -2.0, 3.0), radius: r };
    let m = UnionMassProperties::of_spheres(&[s], 8);
    assert_eq!(m.volume, volume);
    assert_eq!(m.centroid, s.centre);
    assert_eq!(m.tolerance, 0.0);
    assert_eq!(m.inertia_per_density[(0, 0)], 0.4 * volume * r * r);
    assert_eq!(m.inertia_per_density[(0, 1)], 0.0);

    let t = ShapeTemplate::sphere("ball", r);
    assert_eq!(t.kind, ShapeKind::Sphere);
    assert_eq!(t.volume, volume);
    assert_eq!(t.principal_inertia_per_density, Vec3::splat(0.4 * volume * r * r));
    assert_eq!((t.bounding_radius, t.sieve_size), (r, 2.0 * r));
    assert_eq!(t.spheres, vec![Sphere { centre: Vec3::ZERO, radius: r }]);
}

#[test]
fn integration_is_deterministic() {
    let spheres = read_clump_file("assets/clumps/tetra10.txt").unwrap();
    let a = ShapeTemplate::clump("t", &spheres, &ClumpOptions::default()).unwrap();
    let b = ShapeTemplate::clump("t", &spheres, &ClumpOptions::default()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn scaling_and_volume_rescaling() {
    let spheres = read_clump_file("assets/clumps/rod3.txt").unwrap();
    let t = ShapeTemplate::clump("rod", &spheres, &ClumpOptions::default()).unwrap();
    let s = t.scaled(2.0);
    assert!(rel(s.volume, 8.0 * t.volume) < 1e-14);
    assert!(
        (s.principal_inertia_per_density - t.principal_inertia_per_density * 32.0).length()
            < 1e-14 * s.principal_inertia_per_density.length()
    );
    assert!(rel(s.sieve_size, 2.0 * t.sieve_size) < 1e-14 && rel(s.bounding_radius, 2.0 * t.bounding_radius) < 1e-14);
    assert!(rel(s.spheres[0].radius, 2.0 * t.spheres[0].radius) < 1e-14);
    assert!(rel(t.scaled_to_sieve_size(0.05).sieve_size, 0.05) < 1e-14);

    let target = 1.25 * t.volume;
    let r =
        ShapeTemplate::clump("rod", &spheres, &ClumpOptions { volume: Some(target), ..Default::default() }).unwrap();
    assert_eq!(r.volume, target);
    assert_eq!(r.report.union_volume, t.report.union_volume);
    assert!(
        (r.principal_inertia_per_density - t.principal_inertia_per_density * 1.25).length()
            < 1e-14 * r.principal_inertia_per_density.length()
    );
    assert_eq!(r.spheres, t.spheres);
}

#[test]
fn shipped_clump_templates_load() {
    for name in ["seed004_aspect15_10", "tetra10", "tetra4", "pair2", "rod3"] {
        let path = format!("assets/clumps/{name}.txt");
        let t = ShapeTemplate::from_clump_file(&path, &ClumpOptions::default()).unwrap();
        assert_eq!(t.name, name);
        assert!(t.report.integration_tolerance < TOLERANCE, "{name}: {}", t.report.integration_tolerance);
        let sum: f64 = t.spheres.iter().map(|s| 4.0 / 3.0 * PI * s.radius.powi(3)).sum();
        assert!(t.volume <= sum * (1.0 + TOLERANCE), "{name}: the union is at most the sum");
        println!("{name}: {} spheres, V {:.3e} m^3, sieve {:.1} mm", t.spheres.len(), t.volume, t.sieve_size * 1e3);
    }
    // The peers' file is shipped unchanged.
    let ours = std::fs::read_to_string("assets/clumps/tetra10.txt").unwrap();
    if let Ok(theirs) = std::fs::read_to_string("../shared/peers/common/tetra10.txt") {
        assert_eq!(ours, theirs);
    }
    // Seed 004's clump: 10 equal touching-or-overlapping spheres, aspect 1.5,
    // 19 bonded (overlapping) pairs.
    let t = ShapeTemplate::from_clump_file("assets/clumps/seed004_aspect15_10.txt", &ClumpOptions::default()).unwrap();
    assert_eq!(t.spheres.len(), 10);
    let extent = |k: usize| {
        let hi = t.spheres.iter().map(|s| s.centre[k] + s.radius).fold(f64::MIN, f64::max);
        let lo = t.spheres.iter().map(|s| s.centre[k] - s.radius).fold(f64::MAX, f64::min);
        hi - lo
    };
    let mut e = [extent(0), extent(1), extent(2)];
    e.sort_by(f64::total_cmp);
    assert!((e[2] / e[1] - 1.5).abs() < 0.01, "L/I = {}", e[2] / e[1]);
    let bonds = (0..10)
        .flat_map(|i| (i + 1..10).map(move |j| (i, j)))
        .filter(|&(i, j)| (t.spheres[i].centre - t.spheres[j].centre).length() < 2.0 * t.spheres[i].radius)
        .count();
    assert_eq!(bonds, 19);
}

/// Writes `text` to a fresh file of this name.
fn temp_file(name: &str, text: &str) -> PathBuf {
    let path = scratch(&format!("shape_mass_{name}")).join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn load_error(path: &Path) -> String {
    let e = read_clump_file(path).unwrap_err();
    let text = e.to_string();
    assert!(text.contains(&path.display().to_string()), "error does not name the file: {text}");
    text
}

#[test]
fn template_file_errors_name_file_line_value_and_rule() {
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "three.txt",
            "# header\n0 0 0 0.01\n0.01 0 0.01\n",
            &["line 3", "expected 4 numbers", "found 3", "0.01 0 0.01"],
        ),
        ("word.txt", "0 0 0 0.01\n0 0 zero 0.01\n", &["line 2", "`zero` is not a number"]),
        ("negative.txt", "0 0 0 -0.01 # r\n", &["line 1", "radius -0.01", "must be positive"]),
        ("nan.txt", "\n\n0 NaN 0 0.01\n", &["line 3", "`NaN` is not finite"]),
        ("empty.txt", "# only a comment\n\n", &["no spheres", "at least one sphere"]),
        ("millimetres.txt", "0 0 0 10\n", &["line 1", "radius 10 m", "metres"]),
        (
            "apart.txt",
            "0 0 0 0.01\n0.015 0 0 0.01\n# far away\n0.1 0 0 0.01\n",
            &["line 4", "not connected", "one body"],
        ),
    ];
    for (name, text, expected) in cases {
        let message = load_error(&temp_file(name, text));
        for part in expected {
            assert!(message.contains(part), "{name}: `{part}` missing from: {message}");
        }
    }
    let missing = Path::new("assets/clumps/no_such_template.txt");
    assert!(load_error(missing).contains("cannot read"));

    let e = ShapeTemplate::clump("inline", &[], &ClumpOptions::default()).unwrap_err();
    assert_eq!(e.file, "inline");
    assert!(e.message.contains("at least one sphere"));
    let bad = [Sphere { centre: Vec3::ZERO, radius: 0.01 }, Sphere { centre: Vec3::X * 0.01, radius: 0.0 }];
    let e = ShapeTemplate::clump("inline", &bad, &ClumpOptions::default()).unwrap_err();
    assert_eq!(e.location, "sphere[1]");
    assert!(e.message.contains("radius 0 must be positive"));
}
