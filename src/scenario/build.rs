//! From a validated scenario to a ready world: materials, pair laws, shape
//! templates, the time step, the container and the generated stones.

use super::LoadedScenario;
use super::spec::*;
use crate::contact::bond::BondParams;
use crate::contact::law::PairTable;
use crate::error::{InputError, InputResult};
use crate::material::Material;
use crate::math::{Pose, Quat, Real, Vec3};
use crate::shape::{ClumpOptions, ScannedOptions, ShapeTemplate, Sphere, read_clump_file};
use crate::specimen::placement::{lattice_positions, random_orientation, random_positions};
use crate::specimen::psd::{Amount, Basis, Grading};
use crate::timestep::{self, TimeStepReport};
use crate::world::World;
use crate::world::layers::HeldStone;
use crate::world::stones::Placement;
use crate::world::structures::Motion;
use rand::SeedableRng;
use rand::distr::{Distribution, weighted::WeightedIndex};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::geometry::SharedShape;

/// The world of a scenario, with the names that index it.
pub struct BuiltWorld {
    pub world: World,
    pub material_names: Vec<String>,
    pub shape_names: Vec<String>,
    pub timestep: TimeStepReport,
    /// Things the user should know (an unsafe user time step).
    pub warnings: Vec<String>,
}

impl BuiltWorld {
    pub fn material(&self, name: &str) -> Option<u16> {
        self.material_names.iter().position(|n| n == name).map(|i| i as u16)
    }

    pub fn shape(&self, name: &str) -> Option<u32> {
        self.shape_names.iter().position(|n| n == name).map(|i| i as u32)
    }
}

/// The scenario's materials and its pair table.
pub fn materials_and_laws(loaded: &LoadedScenario) -> (Vec<Material>, PairTable) {
    let s = &loaded.scenario;
    let materials: Vec<Material> = s.materials.iter().map(material).collect();
    let index = |name: &str| s.materials.iter().position(|m| m.name == name).expect("validated material name");
    let mut laws = PairTable::new(materials.len());
    for row in &s.interactions {
        let (a, b) = (index(&row.materials[0]), index(&row.materials[1]));
        laws.set(a, b, row.law.law(&materials[a], &materials[b]));
    }
    (materials, laws)
}

pub fn build_world(loaded: &LoadedScenario) -> InputResult<BuiltWorld> {
    let s = &loaded.scenario;
    let (materials, laws) = materials_and_laws(loaded);
    let material_names: Vec<String> = s.materials.iter().map(|m| m.name.clone()).collect();
    let index = |name: &str| material_names.iter().position(|n| n == name).expect("validated material name");

    let templates: Vec<ShapeTemplate> =
        s.shapes.iter().enumerate().map(|(k, spec)| template(loaded, k, spec)).collect::<InputResult<_>>()?;

    let gravity = Vec3::from_array(s.simulation.gravity);
    // The step and skin are set below, from the stones actually generated.
    let mut world = World::new(materials, laws, gravity, Real::NAN, Real::NAN);
    for t in &templates {
        world.add_template(t.clone());
    }
    if let Some(c) = &s.container {
        add_container(&mut world, c, index(&c.material) as u16);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(s.simulation.seed);
    for (k, fill) in s.fills.iter().enumerate() {
        add_fill(loaded, &mut world, &mut rng, k, fill, index(&fill.material) as u16)?;
    }
    // The time step: the smallest ball of every stone material, as generated
    // (gradings scale the templates), and the stiffest bond.
    let mut balls: Vec<(u16, Real)> = Vec::new();
    for (&m, &r) in world.stones.ball_material.iter().zip(&world.stones.ball_radius) {
        match balls.iter_mut().find(|b| b.0 == m) {
            Some(b) => b.1 = b.1.min(r),
            None => balls.push((m, r)),
        }
    }
    let drop_height = s.container.as_ref().map(|c| c.size[2]).unwrap_or(0.1);
    let impact_speed = s.simulation.impact_speed.unwrap_or((2.0 * gravity.length() * drop_height).sqrt().max(0.1));
    let stone_materials: Vec<u16> = balls.iter().map(|b| b.0).collect();
    let walls: Vec<u16> = (0..world.materials.len() as u16).filter(|m| !stone_materials.contains(m)).collect();
    let mut report = timestep::analyse(&balls, &walls, &world.materials, world.laws(), impact_speed);
    report.include_bonds(&world);
    let mut warnings = Vec::new();
    world.dt = match s.simulation.dt {
        Some(dt) => {
            warnings.extend(report.warning(dt).map(|w| format!("{}: simulation.dt: {w}", loaded.path.display())));
            dt
        }
        None => {
            (s.simulation.rayleigh_fraction * report.rayleigh).min(report.contact_time / 30.0).min(report.bond_limit)
        }
    };
    let smallest = balls.iter().map(|b| b.1).fold(Real::INFINITY, Real::min);
    world.neighbors.skin = s.simulation.skin.unwrap_or(if smallest.is_finite() { 0.2 * smallest } else { 1e-3 });
    Ok(BuiltWorld {
        world,
        material_names,
        shape_names: s.shapes.iter().map(|x| x.name().to_string()).collect(),
        timestep: report,
        warnings,
    })
}

fn material(spec: &MaterialSpec) -> Material {
    if spec.rigid {
        return Material {
            name: spec.name.clone(),
            youngs_modulus: Real::INFINITY,
            poisson_ratio: spec.poisson_ratio,
            density: spec.density,
        };
    }
    match (spec.youngs_modulus, spec.shear_modulus) {
        (Some(e), _) => Material {
            name: spec.name.clone(),
            youngs_modulus: e,
            poisson_ratio: spec.poisson_ratio,
            density: spec.density,
        },
        (None, Some(g)) => Material::from_shear_modulus(&spec.name, g, spec.poisson_ratio, spec.density),
        (None, None) => unreachable!("validated: E or G is given"),
    }
}

fn template(loaded: &LoadedScenario, k: usize, spec: &ShapeSpec) -> InputResult<ShapeTemplate> {
    let with_key = |e: InputError| {
        if e.file == loaded.path.display().to_string() {
            e
        } else {
            InputError { location: format!("{} (shape[{k}])", e.location), ..e }
        }
    };
    match spec {
        ShapeSpec::Sphere { name, radius } => Ok(ShapeTemplate::sphere(name.clone(), *radius)),
        ShapeSpec::Clump { name, template, spheres, scale, .. } => {
            let list: Vec<Sphere> = match (template, spheres) {
                (Some(file), _) => read_clump_file(loaded.resolve(file)).map_err(with_key)?,
                (None, Some(inline)) => {
                    inline.iter().map(|s| Sphere { centre: Vec3::new(s[0], s[1], s[2]), radius: s[3] }).collect()
                }
                (None, None) => unreachable!("validated: template or spheres"),
            };
            let scaled: Vec<Sphere> =
                list.iter().map(|s| Sphere { centre: s.centre * *scale, radius: s.radius * *scale }).collect();
            ShapeTemplate::clump(name.clone(), &scaled, &ClumpOptions::default()).map_err(with_key)
        }
        ShapeSpec::Scanned { name, stl, spheres, units, rescale_to_mesh_volume, scale, .. } => {
            let options =
                ScannedOptions { units: *units, rescale_to_mesh_volume: *rescale_to_mesh_volume, ..Default::default() };
            let mut t = ShapeTemplate::from_stl(loaded.resolve(stl), *spheres, &options).map_err(with_key)?;
            if *scale != 1.0 {
                t = t.scaled(*scale);
            }
            t.name = name.clone();
            Ok(t)
        }
    }
}

/// Floor and four walls (and a lid when closed) around the container's inside.
fn add_container(world: &mut World, c: &ContainerSpec, material: u16) {
    let lo = Vec3::from_array(c.origin);
    let size = Vec3::from_array(c.size);
    let hi = lo + size;
    let mut faces = vec![
        ("floor", Vec3::Z, lo),
        ("wall_x0", Vec3::X, lo),
        ("wall_x1", -Vec3::X, hi),
        ("wall_y0", Vec3::Y, lo),
        ("wall_y1", -Vec3::Y, hi),
    ];
    if c.closed {
        faces.push(("lid", -Vec3::Z, hi));
    }
    for (name, inward, point) in faces {
        let part = match c.walls {
            WallKind::Planes => (SharedShape::halfspace(inward), Pose::from_translation(point)),
            WallKind::Cuboids => {
                // A slab one tenth of the box thick behind the face, spanning the box plus margins.
                let thickness = 0.1 * size.max_element();
                let span = size + Vec3::splat(2.0 * thickness);
                let half = (span * (Vec3::ONE - inward.abs()) + inward.abs() * thickness) * 0.5;
                let centre =
                    (lo + hi) * 0.5 * (Vec3::ONE - inward.abs()) + inward.abs() * (point - inward * 0.5 * thickness);
                (SharedShape::cuboid(half.x, half.y, half.z), Pose::from_translation(centre))
            }
        };
        world.add_structure(name, Motion::Fixed, Pose::IDENTITY, vec![part], material, 0.0);
    }
}

fn add_fill(
    loaded: &LoadedScenario,
    world: &mut World,
    rng: &mut ChaCha8Rng,
    k: usize,
    fill: &FillSpec,
    material: u16,
) -> InputResult<()> {
    let s = &loaded.scenario;
    let shape_index = |name: &str| s.shapes.iter().position(|x| x.name() == name).expect("validated shape name");
    let names: Vec<&String> = fill.shapes.keys().collect();
    let weights: Vec<Real> = fill.shapes.values().cloned().collect();
    let pick = WeightedIndex::new(&weights).expect("validated positive weights");
    let mut chosen: Vec<u32> = (0..fill.count).map(|_| shape_index(names[pick.sample(rng)]) as u32).collect();
    if let Some(grading) = fill_grading(loaded, k, fill)? {
        let sizes = grading.sample_sizes(rng, Amount::Count(fill.count), Basis::Mass);
        for (shape, size) in chosen.iter_mut().zip(sizes) {
            *shape = graded_template(world, *shape, size);
        }
    }
    let radii: Vec<Real> = chosen.iter().map(|&i| world.templates[i as usize].bounding_radius).collect();
    let (lo, hi) = match (fill.region, &s.container) {
        (Some([lo, hi]), _) => (Vec3::from_array(lo), Vec3::from_array(hi)),
        (None, Some(c)) => (Vec3::from_array(c.origin), Vec3::from_array(c.origin) + Vec3::from_array(c.size)),
        (None, None) => unreachable!("validated: region or container"),
    };
    let existing: Vec<(Vec3, Real)> = (0..world.stones.len())
        .map(|b| (world.stones.position[b], world.templates[world.stones.shape[b] as usize].bounding_radius))
        .collect();
    let mut positions = Vec::with_capacity(fill.count);
    let mut placed = existing;
    for layer in 0..fill.layers {
        // Stones of this layer and its slab of the region.
        let (first, last) = (layer * fill.count / fill.layers, (layer + 1) * fill.count / fill.layers);
        let height = (hi.z - lo.z) / fill.layers as Real;
        let (slab_lo, slab_hi) = (
            Vec3::new(lo.x, lo.y, lo.z + layer as Real * height),
            Vec3::new(hi.x, hi.y, lo.z + (layer + 1) as Real * height),
        );
        let layer_radii = &radii[first..last];
        let layer_positions = match fill.arrangement {
            Arrangement::Random => random_positions(rng, slab_lo, slab_hi, layer_radii, &placed),
            Arrangement::Lattice => {
                let r_max = layer_radii.iter().cloned().fold(0.0, Real::max);
                lattice_positions(rng, slab_lo, slab_hi, layer_radii, 0.25 * r_max, 0.025 * r_max)
            }
        }
        .map_err(|e| InputError::new(&loaded.path, format!("fill[{k}].count"), format!("is {}; {e}", fill.count)))?;
        placed.extend(layer_positions.iter().cloned().zip(layer_radii.iter().cloned()));
        positions.extend(layer_positions);
    }
    let velocity = Vec3::from_array(fill.velocity);
    // In turn, every layer but the first is held (drawn the same as at once).
    let in_world = match fill.release {
        Release::AtOnce => fill.count,
        Release::InTurn => fill.count / fill.layers,
    };
    let mut held: Vec<Vec<HeldStone>> = vec![Vec::new(); fill.layers];
    for (i, (&shape, position)) in chosen.iter().zip(positions).enumerate() {
        let orientation = if fill.random_orientation { random_orientation(rng) } else { Quat::IDENTITY };
        let at = Placement { position, orientation, velocity, angular_velocity: Vec3::ZERO };
        let spec = spec_of_template(s, &world.templates[shape as usize].name);
        let bonds = spec.and_then(|spec| bond_params(spec, &world.materials[material as usize]));
        if i >= in_world {
            // Layer l holds stones l * count / layers .. (l + 1) * count / layers.
            let layer =
                (0..fill.layers).rev().find(|&l| i >= l * fill.count / fill.layers).expect("layer 0 starts at 0");
            held[layer].push(HeldStone { shape, material, at, bonds });
            continue;
        }
        match bonds {
            Some(params) => {
                world.add_bonded_clump(shape, material, at, params);
            }
            None => {
                world.add_stone(shape, material, at);
            }
        }
    }
    if fill.release == Release::InTurn {
        // The first layer lands within a fall from its slab's top.
        let slab = (hi.z - lo.z) / fill.layers as Real;
        let landing = (2.0 * slab / world.gravity.length().max(Real::MIN_POSITIVE)).sqrt();
        world.hold_layers(held.split_off(1), fill.release_ratio, landing);
    }
    Ok(())
}

/// The shape spec a (possibly graded, "name@size") template came from.
pub fn spec_of_template<'a>(scenario: &'a Scenario, template: &str) -> Option<&'a ShapeSpec> {
    scenario.shapes.iter().find(|x| template == x.name() || template.starts_with(&format!("{}@", x.name())))
}

/// The bond parameters of a breakable clump or scanned shape (None for rigid shapes).
pub fn bond_params(shape: &ShapeSpec, stone: &Material) -> Option<BondParams> {
    let b = shape.bonds()?;
    Some(BondParams {
        modulus: b.modulus.unwrap_or(stone.youngs_modulus),
        stiffness_ratio: b.stiffness_ratio,
        radius_ratio: b.radius_ratio,
        tensile_strength: b.tensile_strength,
        shear_strength: b.shear_strength,
        damping_ratio: b.damping_ratio,
    })
}

/// The grading of a fill, if it has one (validated: name known, table sound).
pub fn fill_grading(loaded: &LoadedScenario, k: usize, fill: &FillSpec) -> InputResult<Option<Grading>> {
    let key = format!("fill[{k}]");
    match (&fill.grading, &fill.sieve_sizes_mm, &fill.percent_passing) {
        (None, None, None) => Ok(None),
        (Some(name), None, None) => Grading::named(&loaded.path, &format!("{key}.grading"), name).map(Some),
        (None, Some(sizes), Some(passing)) => Grading::from_table(&loaded.path, &key, sizes, passing)
            .map(Some)
            // The table's fields are named as the scenario names them.
            .map_err(|e| InputError {
                location: e.location.replace(".sizes", ".sieve_sizes_mm").replace(".passing", ".percent_passing"),
                ..e
            }),
        _ => Err(InputError::new(
            &loaded.path,
            key,
            "give either grading = \"<name>\" or both sieve_sizes_mm and percent_passing",
        )),
    }
}

/// A template of shape `shape` scaled to sieve size `size` (m), shared by
/// stones whose sizes agree to 0.1 mm.
fn graded_template(world: &mut World, shape: u32, size: Real) -> u32 {
    let size = (size * 1e4).round() / 1e4;
    let base = world.templates[shape as usize].clone();
    let name = format!("{}@{:.1}mm", base.name, size * 1e3);
    match world.templates.iter().position(|t| t.name == name) {
        Some(k) => k as u32,
        None => {
            let mut t = base.scaled_to_sieve_size(size);
            t.name = name;
            world.add_template(t)
        }
    }
}
