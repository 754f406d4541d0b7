//! The scenario schema. Every table denies unknown keys, so a misspelt key is
//! an error, never silently ignored.

use super::rig_spec::RigSpec;
use crate::contact::law::InteractionSpec;
use crate::math::Real;
use crate::shape::LengthUnit;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub simulation: Simulation,
    #[serde(default, rename = "material")]
    pub materials: Vec<MaterialSpec>,
    #[serde(default, rename = "interaction")]
    pub interactions: Vec<InteractionRow>,
    #[serde(default, rename = "shape")]
    pub shapes: Vec<ShapeSpec>,
    #[serde(default)]
    pub container: Option<ContainerSpec>,
    #[serde(default, rename = "fill")]
    pub fills: Vec<FillSpec>,
    pub rig: RigSpec,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    pub name: String,
    /// Seed of every random choice (positions, orientations, noise).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Simulated time, s.
    pub duration: Real,
    /// Time step, s; default: `rayleigh_fraction` of the Rayleigh time.
    #[serde(default)]
    pub dt: Option<Real>,
    #[serde(default = "default_rayleigh_fraction")]
    pub rayleigh_fraction: Real,
    #[serde(default = "default_gravity")]
    pub gravity: [Real; 3],
    /// Verlet skin, m; default 0.1 x the smallest ball diameter (LIGGGHTS' usual).
    #[serde(default)]
    pub skin: Option<Real>,
    /// Worker threads; 0 = all cores.
    #[serde(default)]
    pub threads: usize,
    /// Time between rows of series.csv, s; default duration / 200.
    #[serde(default)]
    pub sample_interval: Option<Real>,
    /// Time between VTK snapshots, s; default duration / 10.
    #[serde(default)]
    pub snapshot_interval: Option<Real>,
    /// Expected largest impact speed, m/s, for the contact-time check;
    /// default: free fall over the container height.
    #[serde(default)]
    pub impact_speed: Option<Real>,
}

fn default_seed() -> u64 {
    1
}
fn default_rayleigh_fraction() -> Real {
    crate::timestep::DEFAULT_RAYLEIGH_FRACTION
}
fn default_gravity() -> [Real; 3] {
    [0.0, 0.0, -9.81]
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub name: String,
    /// E, Pa (give E or G).
    #[serde(default)]
    pub youngs_modulus: Option<Real>,
    /// G, Pa (seed 000 gives G).
    #[serde(default)]
    pub shear_modulus: Option<Real>,
    pub poisson_ratio: Real,
    pub density: Real,
    /// A perfectly rigid structure material (E* and G* are the stone's alone).
    #[serde(default)]
    pub rigid: bool,
}

/// One row of the pair table: the two materials and their law.
#[derive(Debug, Clone, Serialize)]
pub struct InteractionRow {
    pub materials: [String; 2],
    #[serde(flatten)]
    pub law: InteractionSpec,
}

impl<'de> Deserialize<'de> for InteractionRow {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        // `flatten` and `deny_unknown_fields` do not combine in serde: take
        // `materials` off by hand and let InteractionSpec deny the rest.
        let mut table = toml::Table::deserialize(deserializer)?;
        let materials = table.remove("materials").ok_or_else(|| D::Error::missing_field("materials"))?;
        let materials: [String; 2] = materials.try_into().map_err(|_| {
            D::Error::custom("materials must be a list of two material names, e.g. [\"ballast\", \"steel\"]")
        })?;
        let law = InteractionSpec::deserialize(toml::Value::Table(table)).map_err(D::Error::custom)?;
        Ok(InteractionRow { materials, law })
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A single sphere.
    Sphere { name: String, radius: Real },
    /// Overlapping spheres from a template file (`x y z r` per line) or inline.
    Clump {
        name: String,
        #[serde(default)]
        template: Option<PathBuf>,
        /// Inline spheres [x, y, z, r], m.
        #[serde(default)]
        spheres: Option<Vec<[Real; 4]>>,
        /// Uniform scale applied to the template.
        #[serde(default = "one")]
        scale: Real,
        /// Make the clump breakable: its spheres become bodies glued by
        /// parallel bonds.
        #[serde(default)]
        bonds: Option<BondSpec>,
    },
    /// Spheres fitted inside a scanned STL mesh.
    Scanned {
        name: String,
        stl: PathBuf,
        /// Number of spheres to fit (seed 004: 15).
        spheres: usize,
        /// Length unit of the STL: "m" or "mm".
        #[serde(default)]
        units: LengthUnit,
        /// Mass from the mesh volume (true) or from the union of the spheres.
        #[serde(default = "yes")]
        rescale_to_mesh_volume: bool,
        #[serde(default = "one")]
        scale: Real,
        /// Make the stone breakable, as a clump's `bonds`: its fitted
        /// spheres become bodies glued by parallel bonds.
        #[serde(default)]
        bonds: Option<BondSpec>,
    },
}

impl ShapeSpec {
    pub fn name(&self) -> &str {
        match self {
            ShapeSpec::Sphere { name, .. } | ShapeSpec::Clump { name, .. } | ShapeSpec::Scanned { name, .. } => name,
        }
    }

    /// The bonds of a breakable clump or scanned stone.
    pub fn bonds(&self) -> Option<&BondSpec> {
        match self {
            ShapeSpec::Sphere { .. } => None,
            ShapeSpec::Clump { bonds, .. } | ShapeSpec::Scanned { bonds, .. } => bonds.as_ref(),
        }
    }

    /// A shape of several spheres, which bonds can make breakable.
    pub fn is_multi_sphere(&self) -> bool {
        !matches!(self, ShapeSpec::Sphere { .. })
    }
}

fn one() -> Real {
    1.0
}
fn yes() -> bool {
    true
}

/// Parallel bonds of a breakable clump (seed 004 eqs 23-34).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondSpec {
    /// Tensile strength, Pa.
    pub tensile_strength: Real,
    /// Shear strength, Pa.
    pub shear_strength: Real,
    /// Bond modulus, Pa; default the stone material's E.
    #[serde(default)]
    pub modulus: Option<Real>,
    /// k_n / k_s.
    #[serde(default = "one")]
    pub stiffness_ratio: Real,
    /// Bond radius / smaller sphere radius.
    #[serde(default = "one")]
    pub radius_ratio: Real,
    /// Viscous damping ratio of the bond springs.
    #[serde(default = "default_bond_damping")]
    pub damping_ratio: Real,
}

fn default_bond_damping() -> Real {
    0.1
}

/// An open-top box: floor and four walls.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContainerSpec {
    /// Inner size [x, y, z], m.
    pub size: [Real; 3],
    /// Inner minimum corner, m.
    #[serde(default)]
    pub origin: [Real; 3],
    pub material: String,
    /// "planes" (infinite half-spaces, as the peers' walls) or "cuboids".
    #[serde(default)]
    pub walls: WallKind,
    /// Add a lid at the top (closed box).
    #[serde(default)]
    pub closed: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    #[default]
    Planes,
    Cuboids,
}

/// Stones to generate before the run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FillSpec {
    pub material: String,
    /// Shapes to draw from, with relative numbers (e.g. { ball = 1, tetra = 1 }).
    pub shapes: std::collections::BTreeMap<String, Real>,
    pub count: usize,
    /// Region [min, max] for the stones' centres, m; default: the container.
    #[serde(default)]
    pub region: Option<[[Real; 3]; 2]>,
    #[serde(default)]
    pub arrangement: Arrangement,
    /// Random orientations (true) or all aligned.
    #[serde(default = "yes")]
    pub random_orientation: bool,
    /// Initial velocity of every stone, m/s.
    #[serde(default)]
    pub velocity: [Real; 3],
    /// A named grading (AREMA_NO_24, AREMA_NO_4, EN13450_31.5/50, ...): each
    /// stone's shape is scaled to a sieve size drawn from it by mass.
    #[serde(default)]
    pub grading: Option<String>,
    /// Or a sieve table: sizes, mm ...
    #[serde(default)]
    pub sieve_sizes_mm: Option<Vec<Real>>,
    /// ... and percent passing each.
    #[serde(default)]
    pub percent_passing: Option<Vec<Real>>,
    /// Deposit in this many layers stacked from the bottom of the region
    /// (each layer's stones in its own slab, so they land in order).
    #[serde(default = "one_layer")]
    pub layers: usize,
    /// How the layers fall: all at once from their slabs, or in turn (each
    /// lowered onto the stones below once those are at rest; custom rigs).
    #[serde(default)]
    pub release: Release,
    /// In turn: the next layer falls once the stones' kinetic energy is
    /// below this fraction of its peak since the last layer fell.
    #[serde(default = "release_ratio")]
    pub release_ratio: Real,
}

fn one_layer() -> usize {
    1
}

fn release_ratio() -> Real {
    0.05
}

/// How a fill's layers fall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Release {
    /// Every layer falls from its slab of the region at the start.
    #[default]
    AtOnce,
    /// The first layer falls from its slab; each next one is held out of the
    /// world until the stones are at rest, then lowered to just above the
    /// highest stone, so no stone falls further than a slab is high (a lab
    /// places ballast in layers; a column of slabs falling at once lands at
    /// the speed of a fall from its top).
    InTurn,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arrangement {
    /// Random positions with non-overlapping bounding spheres.
    #[default]
    Random,
    /// A jittered cubic lattice filled layer by layer from the bottom.
    Lattice,
}
