//! The custom rig's schema (`[rig] kind = "custom"` or its rig file), read
//! with serde after the expressions are evaluated, and its checks that need
//! no world: every name a joint, drive, stage or probe gives must be a part,
//! drive or probe of the rig; every error names the rig's file and key.

use super::compare::CompareSpec;
use super::regions::{Component, Top};
use crate::error::{InputError, InputResult};
use crate::load::LoadFunction;
use crate::math::Real;
use crate::output::reduction::Reduction;
use crate::sense::region::Region;
use crate::shape::LengthUnit;
use crate::world::structures::Motion;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// `[rig] kind = "custom"`: the rig's keys, inline or from its file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomSpec {
    /// The rig file the keys were read from, relative to the scenario (set
    /// when the scenario loads; for messages).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<String>,
    /// Numbers the rig's expressions name as `$name`.
    #[serde(default)]
    pub parameters: BTreeMap<String, Real>,
    #[serde(default, rename = "part")]
    pub parts: Vec<PartSpec>,
    #[serde(default, rename = "joint")]
    pub joints: Vec<JointSpec>,
    #[serde(default, rename = "drive")]
    pub drives: Vec<DriveSpec>,
    #[serde(default, rename = "stage")]
    pub stages: Vec<StageSpec>,
    #[serde(default, rename = "probe")]
    pub probes: Vec<ProbeSpec>,
    /// Flexible membranes ([`super::membranes`]): parts that are not rapier bodies.
    #[serde(default, rename = "membrane")]
    pub membranes: Vec<super::membranes::MembraneSpec>,
    /// Headline numbers of summary.json, reduced from the rows sampled
    /// while the stages run ([`super::reductions`]).
    #[serde(default, rename = "reduction")]
    pub reductions: Vec<Reduction>,
    #[serde(default)]
    pub compare: Option<CompareSpec>,
    #[serde(default)]
    pub preview: Option<PreviewSpec>,
}

/// A rigid part: one rapier body with one or more shapes.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    pub name: String,
    /// A material of the scenario (its pair table gives the contact laws).
    pub material: String,
    pub motion: Motion,
    /// Dynamic parts: kg/m^3 (default: the material's density).
    #[serde(default)]
    pub density: Option<Real>,
    /// The body's pose: its shapes are placed relative to it, m and degrees
    /// (rotations about x, then y, then z).
    #[serde(default)]
    pub position: [Real; 3],
    #[serde(default)]
    pub rotation: [Real; 3],
    pub shapes: Vec<ShapeSpec>,
    /// Dynamic parts: degrees of freedom rapier holds (`locked_axes = ["y", "rx"]`).
    #[serde(default)]
    pub locked_axes: Vec<Dof>,
    /// Whether it takes contacts from the start (a stage may enable it).
    #[serde(default = "yes")]
    pub enabled: bool,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    X,
    Y,
    Z,
    Rx,
    Ry,
    Rz,
}

/// One shape of a part, in the part's frame.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A cuboid: centre and half extents (`half`) or full `size`.
    Box {
        centre: [Real; 3],
        #[serde(default)]
        half: Option<[Real; 3]>,
        #[serde(default)]
        size: Option<[Real; 3]>,
        #[serde(default)]
        rotation: [Real; 3],
    },
    /// Four walls (and a floor) around the inner box [lo, hi], as
    /// `rig::parts::box_walls` (default thickness: a tenth of the largest inner size).
    OpenBox {
        lo: [Real; 3],
        hi: [Real; 3],
        #[serde(default)]
        floor: bool,
        #[serde(default)]
        thickness: Option<Real>,
    },
    /// A cylinder along `axis` (default z) centred at `centre`: closed (a
    /// triangulated solid of `segments` sides), or with `open = true` a tube
    /// of `segments` cuboid staves of wall `thickness` outside `radius`.
    Cylinder {
        centre: [Real; 3],
        radius: Real,
        height: Real,
        #[serde(default = "z_axis")]
        axis: [Real; 3],
        #[serde(default)]
        open: bool,
        #[serde(default)]
        thickness: Option<Real>,
        #[serde(default = "default_segments")]
        segments: usize,
    },
    /// A half-space: stones stay on the side `normal` points to.
    Plane { point: [Real; 3], normal: [Real; 3] },
    /// A closed STL mesh (refused if it is not watertight), scaled and placed.
    Stl {
        path: String,
        #[serde(default)]
        units: LengthUnit,
        #[serde(default = "one")]
        scale: Real,
        #[serde(default)]
        position: [Real; 3],
        #[serde(default)]
        rotation: [Real; 3],
    },
}

fn z_axis() -> [Real; 3] {
    [0.0, 0.0, 1.0]
}
fn default_segments() -> usize {
    32
}
fn one() -> Real {
    1.0
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    Prismatic,
    Revolute,
    Fixed,
}

/// A rapier joint between two parts, or a part and `"ground"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    pub kind: JointKind,
    /// `[first, second]`: part names or "ground".
    pub between: [String; 2],
    /// Prismatic: the sliding axis; revolute: the hinge axis (world frame).
    #[serde(default)]
    pub axis: Option<[Real; 3]>,
    /// Where the joint is, world frame (default: the second part's position).
    #[serde(default)]
    pub anchor: Option<[Real; 3]>,
    /// Prismatic: m along the axis; revolute: degrees about it.
    #[serde(default)]
    pub limits: Option<[Real; 2]>,
}

/// The ground a joint may hold a part to.
pub const GROUND: &str = "ground";

/// A drive on one or more parts that move together, along `along` (a
/// translation) or about `about` (a rotation), by exactly one of
/// velocity, displacement, force, moment or servo.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    pub name: String,
    /// Empty for a pressure drive, which names its membrane.
    #[serde(default)]
    pub parts: Vec<String>,
    #[serde(default)]
    pub along: Option<[Real; 3]>,
    #[serde(default)]
    pub about: Option<[Real; 3]>,
    /// Kinematic parts: m/s along (rad/s about), against the stage's time.
    #[serde(default)]
    pub velocity: Option<LoadFunction>,
    /// Kinematic parts: m along from where the stage found them.
    #[serde(default)]
    pub displacement: Option<LoadFunction>,
    /// Dynamic parts: N along `along` (the value times the unit direction).
    #[serde(default)]
    pub force: Option<LoadFunction>,
    /// Dynamic parts: N m about `about`.
    #[serde(default)]
    pub moment: Option<LoadFunction>,
    /// A kinematic part moved along `along` to hold a probe at a target.
    #[serde(default)]
    pub servo: Option<ServoSpec>,
    /// A membrane's cell pressure, Pa, on its outside ([`super::membranes`]).
    #[serde(default)]
    pub pressure: Option<LoadFunction>,
    #[serde(default)]
    pub membrane: Option<String>,
}

/// PFC's servo: the part moves along the drive's direction (into the
/// specimen) with the adaptive gain from the measured contact stiffness,
/// capped at `max_velocity`, to hold `probe` (a stress, Pa, or a force, N) at `target`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoSpec {
    pub probe: String,
    pub target: LoadFunction,
    pub max_velocity: Real,
}

/// One stage: its start actions, its drives and when it ends.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    pub name: String,
    #[serde(default)]
    pub drives: Vec<String>,
    #[serde(default)]
    pub enable: Vec<String>,
    #[serde(default)]
    pub disable: Vec<String>,
    /// Parts taken out for good: disabled, and no later stage may enable them.
    #[serde(default)]
    pub remove: Vec<String>,
    /// A part lowered along -z to 1 mm above the highest stone.
    #[serde(default)]
    pub place_on_stones: Option<Place>,
    /// First stage only: the stones slide on this friction, with rolling
    /// resistance and cohesion off, until a stage says `test_laws`.
    #[serde(default)]
    pub preparation_friction: Option<Real>,
    /// Which pairs `preparation_friction` acts on.
    #[serde(default)]
    pub preparation_friction_on: FrictionOn,
    #[serde(default)]
    pub test_laws: bool,
    /// Dynamic parts whose locked degrees of freedom change: each part's
    /// `axes` replace those it had (`[]` frees it).
    #[serde(default)]
    pub lock: Vec<Lock>,
    /// The runner writes specimen.bin when this stage starts.
    #[serde(default)]
    pub save_specimen: bool,
    /// Probes that read relative to their value at this stage's start.
    #[serde(default)]
    pub zero: Vec<String>,
    /// Rows go to series.csv in sampled stages only.
    #[serde(default)]
    pub sample: bool,
    /// The stage begins at the first row after its predecessor ended, so
    /// its first row is its start (zeroed probes read 0: a curve from its
    /// origin, as the push test's); until then no drive runs.
    #[serde(default)]
    pub begin_at_row: bool,
    pub end: Option<End>,
}

/// The pairs a preparation friction acts on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionOn {
    /// Between stone materials: sliding at the friction, rolling resistance
    /// and cohesion off; stone–part laws as written (the direct shear).
    #[default]
    Stones,
    /// Every pair's sliding friction capped at it, parts included, all else
    /// as written (the push test: no crib stone wedged between the sleeper
    /// and a wall holds the sleeper up while it settles).
    EveryPair,
}

/// `lock = [{ part = "sleeper", axes = ["x"] }]`: the part's locked degrees
/// of freedom from this stage on.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lock {
    pub part: String,
    pub axes: Vec<Dof>,
}

/// `place_on_stones = { part = "top_plate", underside = 0.35 }`: the part's
/// lowest point goes 1 mm above the highest stone. `underside` is that
/// point's height while the body is at z = 0 (default: from its shapes' bounds).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Place {
    pub part: String,
    #[serde(default)]
    pub underside: Option<Real>,
}

/// When a stage ends.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum End {
    /// Never by itself: the last stage may run to the scenario's duration.
    Duration,
    /// After this long in the stage, s.
    Time(Real),
    /// The stones' kinetic energy below `ratio` of its peak so far in the
    /// run, once the stage has lasted `after` s (`rig::rest::at_rest`).
    AtRest(AtRest),
    Probe(ProbeEnd),
    /// Whole cycles of a drive's load function in this stage.
    Cycles(CyclesEnd),
    /// A displacement probe reaches `reach` (>= for a positive value, <= for a negative).
    Displacement(DisplacementEnd),
    Any(Vec<End>),
    All(Vec<End>),
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtRest {
    pub ratio: Real,
    #[serde(default)]
    pub after: Real,
}

/// A probe above, below or within a relative tolerance of a target,
/// held for longer than `for` seconds (0: the first step it is).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeEnd {
    pub name: String,
    #[serde(default)]
    pub above: Option<Real>,
    #[serde(default)]
    pub below: Option<Real>,
    #[serde(default)]
    pub within: Option<Within>,
    #[serde(default, rename = "for")]
    pub held: Real,
}

/// |value - target| / |target| < tolerance.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Within {
    pub target: Real,
    pub tolerance: Real,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CyclesEnd {
    pub drive: String,
    pub count: Real,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisplacementEnd {
    pub probe: String,
    pub reach: Real,
}

/// A probe: a channel of series.csv (`name_unit`), in SI inside the rig
/// (targets and thresholds too) and in `unit` in the series. Unknown keys
/// are refused by the kind's table (serde cannot deny them through `flatten`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProbeSpec {
    pub name: String,
    #[serde(flatten)]
    pub kind: ProbeKind,
    /// The series' unit (default: the SI unit of the kind).
    #[serde(default)]
    pub unit: Option<String>,
    /// Report the magnitude (after zeroing).
    #[serde(default)]
    pub absolute: bool,
    /// A row holds the mean of the value over the steps since the previous
    /// row (the first row of a stage: the value then), so quantities
    /// sampled together stay paired (the push test's force and
    /// displacement). Stage ends and servos read the value itself.
    #[serde(default)]
    pub mean_since_last_row: bool,
}

/// What a probe reads.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProbeKind {
    /// The stones' force on parts, N: along a direction, or its magnitude.
    Force {
        parts: Vec<String>,
        #[serde(default)]
        along: Option<[Real; 3]>,
    },
    /// The stones' moment on a part about its centre of mass, N m, about an axis.
    Moment { part: String, about: [Real; 3] },
    /// A point of a part (`at`, in the part's frame at the origin) along a direction, m.
    Displacement {
        part: String,
        along: [Real; 3],
        #[serde(default)]
        at: [Real; 3],
    },
    /// A part's rotation about an axis, rad.
    Rotation { part: String, about: [Real; 3] },
    /// A part's velocity along a direction (its speed without `along`), m/s.
    Velocity {
        part: String,
        #[serde(default)]
        along: Option<[Real; 3]>,
    },
    /// Compressive stress on a face: -(F . normal) / area, Pa, with
    /// `normal` the direction the parts push into the specimen.
    Stress { parts: Vec<String>, normal: [Real; 3], area: Real },
    /// Lowest point of the second part minus highest of the first along
    /// `along` (x, y or z), m: the clear gap between them.
    Gap { parts: [String; 2], along: [Real; 3] },
    /// Cycles of a drive's load function in its stage.
    Cycle { drive: String },
    /// Time since the present stage began, s.
    Time,
    /// Bonds broken so far in the run's breakable stones.
    BrokenBonds,
    /// A parameter's value (a curve key's column).
    Parameter { parameter: String },
    /// Porosity of the stones with their centre in a region ([`super::regions`]).
    Porosity {
        region: Region,
        #[serde(default)]
        top: Option<Top>,
    },
    /// Mean stone–stone contacts of a stone with its centre in a region.
    CoordinationNumber {
        region: Region,
        #[serde(default)]
        top: Option<Top>,
    },
    /// The region's Love–Weber mean stress, Pa, compressive positive: a
    /// component, or the normal stress n·σ·n on the plane of normal `along`.
    RegionStress {
        region: Region,
        #[serde(default)]
        top: Option<Top>,
        #[serde(default)]
        component: Option<Component>,
        #[serde(default)]
        along: Option<[Real; 3]>,
    },
    /// An expression of probes defined above it (`"axial_stress -
    /// radial_stress"`) and `$parameters`, in `si` ([`super::derived`]).
    Formula {
        value: String,
        #[serde(default)]
        si: Option<String>,
    },
    /// The volume between two platens inside a ring of flat walls, m^3:
    /// `faces`, displacement probes of each wall's inner face from the axis
    /// at equally spaced angles in order, times `height` ([`super::derived`]).
    PrismVolume { faces: Vec<String>, height: String },
    /// A membrane's enclosed volume, m^3 ([`super::membranes`]).
    EnclosedVolume { part: String },
    /// ln(V_first / V) of a membrane, compression positive.
    VolumetricStrain { part: String },
    /// A membrane's mean facet hoop strain.
    MembraneHoopStrain { part: String },
    /// A membrane's hoop-tension estimate of the radial stress it adds, Pa.
    MembraneHoopStress { part: String },
    /// A membrane's exact share of the radial stress on what it encloses,
    /// Pa (`Membrane::radial_shares`): `share = "elastic"` (its elements'
    /// hoop tension) or `"ends"` (what its clamped rings carry to the parts).
    MembraneRadialShare { part: String, share: MembraneShare },
}

/// Which of `Membrane::radial_shares` a `membrane_radial_share` probe reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MembraneShare {
    Elastic,
    Ends,
}

impl ProbeKind {
    pub fn si_unit(&self) -> &'static str {
        match self {
            ProbeKind::Force { .. } => "N",
            ProbeKind::Moment { .. } => "N_m",
            ProbeKind::Displacement { .. } | ProbeKind::Gap { .. } => "m",
            ProbeKind::Rotation { .. } => "rad",
            ProbeKind::Velocity { .. } => "m_s",
            ProbeKind::Stress { .. }
            | ProbeKind::RegionStress { .. }
            | ProbeKind::MembraneHoopStress { .. }
            | ProbeKind::MembraneRadialShare { .. } => "Pa",
            ProbeKind::EnclosedVolume { .. } => "m3",
            ProbeKind::VolumetricStrain { .. } | ProbeKind::MembraneHoopStrain { .. } => "",
            ProbeKind::Cycle { .. }
            | ProbeKind::Parameter { .. }
            | ProbeKind::Porosity { .. }
            | ProbeKind::CoordinationNumber { .. } => "",
            ProbeKind::Time => "s",
            ProbeKind::BrokenBonds => "",
            ProbeKind::Formula { si, .. } => si.as_deref().map_or("", super::compare::interned),
            ProbeKind::PrismVolume { .. } => "m3",
        }
    }
}

/// What `ballast preview` draws and checks beyond the parts.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PreviewSpec {
    #[serde(default)]
    pub container: Option<[[Real; 3]; 2]>,
    #[serde(default)]
    pub size_rules: Vec<SizeRuleSpec>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeRuleSpec {
    pub dimension: String,
    pub size: Real,
    pub factor: Real,
    pub source: String,
}

fn motion_word(motion: Motion) -> &'static str {
    match motion {
        Motion::Fixed => "fixed",
        Motion::Kinematic => "kinematic",
        Motion::Dynamic => "dynamic",
    }
}

/// Checks with the rig's file and key in every error.
pub struct Checker<'a> {
    pub file: &'a Path,
    pub spec: &'a CustomSpec,
}

impl Checker<'_> {
    pub fn fail<T>(&self, key: impl Into<String>, message: String) -> InputResult<T> {
        Err(InputError::new(self.file, key, message))
    }

    fn part<'a>(&'a self, key: &str, name: &str) -> InputResult<&'a PartSpec> {
        match self.spec.parts.iter().find(|p| p.name == name) {
            Some(p) => Ok(p),
            None => self.fail(key, format!("'{name}' is not a part; parts: {}", self.names(&self.part_names()))),
        }
    }

    fn part_names(&self) -> Vec<&str> {
        self.spec.parts.iter().map(|p| p.name.as_str()).collect()
    }

    fn names(&self, names: &[&str]) -> String {
        if names.is_empty() { "none".into() } else { names.join(", ") }
    }

    pub(super) fn probe<'a>(&'a self, key: &str, name: &str) -> InputResult<&'a ProbeSpec> {
        match self.spec.probes.iter().find(|p| p.name == name) {
            Some(p) => Ok(p),
            None => {
                let names: Vec<&str> = self.spec.probes.iter().map(|p| p.name.as_str()).collect();
                self.fail(key, format!("'{name}' is not a probe; probes: {}", self.names(&names)))
            }
        }
    }

    fn drive(&self, key: &str, name: &str) -> InputResult<&DriveSpec> {
        match self.spec.drives.iter().find(|d| d.name == name) {
            Some(d) => Ok(d),
            None => {
                let names: Vec<&str> = self.spec.drives.iter().map(|d| d.name.as_str()).collect();
                self.fail(key, format!("'{name}' is not a drive; drives: {}", self.names(&names)))
            }
        }
    }

    pub(super) fn direction(&self, key: &str, v: [Real; 3]) -> InputResult<()> {
        let length = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(length > 0.0 && length.is_finite()) {
            return self.fail(key, format!("is {v:?}; allowed: a finite, non-zero direction"));
        }
        Ok(())
    }

    fn unique<'a>(&self, what: &str, names: impl Iterator<Item = &'a str>) -> InputResult<()> {
        let mut seen = Vec::new();
        for name in names {
            if seen.contains(&name) {
                return self.fail(format!("{what}.{name}"), format!("two {what}s are called '{name}'"));
            }
            seen.push(name);
        }
        Ok(())
    }

    /// Every check that needs no world.
    pub fn check(&self) -> InputResult<()> {
        let spec = self.spec;
        self.unique("part", spec.parts.iter().map(|p| p.name.as_str()))?;
        self.unique("drive", spec.drives.iter().map(|d| d.name.as_str()))?;
        self.unique("probe", spec.probes.iter().map(|p| p.name.as_str()))?;
        self.check_membranes()?;
        for part in &spec.parts {
            let key = format!("part.{}", part.name);
            if part.name == GROUND {
                return self
                    .fail(key, "'ground' is the joints' name for the world; name the part otherwise".to_string());
            }
            if part.shapes.is_empty() {
                return self.fail(format!("{key}.shapes"), "is empty; a part needs a shape".to_string());
            }
            if !part.locked_axes.is_empty() && part.motion != Motion::Dynamic {
                return self.fail(format!("{key}.locked_axes"), "only a dynamic part has axes to lock".to_string());
            }
            if let Some(d) = part.density
                && !(d > 0.0 && d.is_finite())
            {
                return self.fail(format!("{key}.density"), format!("is {d}; allowed: a finite value > 0, kg/m^3"));
            }
        }
        for (k, joint) in spec.joints.iter().enumerate() {
            let key = format!("joint[{k}]");
            for (side, name) in joint.between.iter().enumerate() {
                if name != GROUND {
                    self.part(&format!("{key}.between[{side}]"), name)?;
                }
            }
            if joint.between[0] == joint.between[1] {
                return self.fail(format!("{key}.between"), "joins a part to itself".to_string());
            }
            match (joint.kind, joint.axis) {
                (JointKind::Fixed, _) => {}
                (_, Some(axis)) => self.direction(&format!("{key}.axis"), axis)?,
                (_, None) => {
                    return self.fail(
                        format!("{key}.axis"),
                        "is missing; a prismatic or revolute joint needs its axis".to_string(),
                    );
                }
            }
        }
        for drive in &spec.drives {
            self.check_drive(drive)?;
        }
        for probe in &spec.probes {
            self.check_probe(probe)?;
        }
        self.check_stages()?;
        self.check_reductions()
    }

    fn check_drive(&self, drive: &DriveSpec) -> InputResult<()> {
        let key = format!("drive.{}", drive.name);
        if drive.pressure.is_some() {
            return self.check_pressure_drive(drive);
        }
        if drive.parts.is_empty() {
            return self.fail(format!("{key}.parts"), "is empty; a drive moves at least one part".to_string());
        }
        let actions = [
            drive.velocity.is_some(),
            drive.displacement.is_some(),
            drive.force.is_some(),
            drive.moment.is_some(),
            drive.servo.is_some(),
        ];
        if actions.iter().filter(|&&a| a).count() != 1 {
            return self.fail(key, "needs exactly one of velocity, displacement, force, moment, servo".to_string());
        }
        let rotational = drive.moment.is_some() || drive.about.is_some();
        match (drive.along, drive.about) {
            (Some(v), None) => self.direction(&format!("{key}.along"), v)?,
            (None, Some(v)) => self.direction(&format!("{key}.about"), v)?,
            _ => return self.fail(key, "needs exactly one of along (a translation) or about (a rotation)".to_string()),
        }
        if drive.force.is_some() && rotational {
            return self.fail(
                format!("{key}.force"),
                "pushes along a direction: give along, or use moment with about".to_string(),
            );
        }
        if drive.moment.is_some() && drive.about.is_none() {
            return self.fail(format!("{key}.moment"), "turns about an axis: give about".to_string());
        }
        if (drive.displacement.is_some() || drive.servo.is_some()) && rotational {
            return self.fail(key, "a displacement or servo drive moves along a direction: give along".to_string());
        }
        for (which, load) in [
            ("velocity", &drive.velocity),
            ("displacement", &drive.displacement),
            ("force", &drive.force),
            ("moment", &drive.moment),
        ] {
            if let Some(load) = load {
                load.validate(self.file, &format!("{key}.{which}"))?;
            }
        }
        let wants = if drive.force.is_some() || drive.moment.is_some() { Motion::Dynamic } else { Motion::Kinematic };
        for (k, name) in drive.parts.iter().enumerate() {
            let part = self.part(&format!("{key}.parts[{k}]"), name)?;
            // A velocity drives a dynamic part's one degree of freedom too.
            let velocity_of_dynamic = drive.velocity.is_some() && part.motion == Motion::Dynamic;
            if part.motion != wants && !velocity_of_dynamic {
                let what = if drive.servo.is_some() { "a servo" } else { "this drive" };
                return self.fail(
                    format!("{key}.parts[{k}]"),
                    format!(
                        "'{name}' is {}; {what} moves {} parts only",
                        motion_word(part.motion),
                        if wants == Motion::Dynamic { "dynamic" } else { "kinematic" }
                    ),
                );
            }
        }
        if let Some(servo) = &drive.servo {
            if drive.parts.len() != 1 {
                return self.fail(format!("{key}.parts"), "a servo moves one part".to_string());
            }
            let probe = self.probe(&format!("{key}.servo.probe"), &servo.probe)?;
            if !matches!(probe.kind, ProbeKind::Stress { .. } | ProbeKind::Force { along: Some(_), .. }) {
                return self.fail(
                    format!("{key}.servo.probe"),
                    format!("'{}' is not a stress or a force along a direction, which a servo can hold", probe.name),
                );
            }
            servo.target.validate(self.file, &format!("{key}.servo.target"))?;
            if matches!(probe.kind, ProbeKind::Stress { .. }) {
                self.check_stress_servo_target(&key, &servo.target)?;
            }
            if !(servo.max_velocity > 0.0 && servo.max_velocity.is_finite()) {
                return self.fail(
                    format!("{key}.servo.max_velocity"),
                    format!("is {}; allowed: a finite value > 0, m/s", servo.max_velocity),
                );
            }
        }
        Ok(())
    }

    fn check_probe(&self, probe: &ProbeSpec) -> InputResult<()> {
        let key = format!("probe.{}", probe.name);
        let parts = |names: &[String]| -> InputResult<()> {
            if names.is_empty() {
                return self.fail(format!("{key}.parts"), "is empty; name the parts it reads".to_string());
            }
            for (k, name) in names.iter().enumerate() {
                self.part(&format!("{key}.parts[{k}]"), name)?;
            }
            Ok(())
        };
        match &probe.kind {
            ProbeKind::Force { parts: names, along } => {
                parts(names)?;
                if let Some(v) = along {
                    self.direction(&format!("{key}.along"), *v)?;
                }
            }
            ProbeKind::Moment { part, about } | ProbeKind::Rotation { part, about } => {
                self.part(&format!("{key}.part"), part)?;
                self.direction(&format!("{key}.about"), *about)?;
            }
            ProbeKind::Displacement { part, along, .. } => {
                self.part(&format!("{key}.part"), part)?;
                self.direction(&format!("{key}.along"), *along)?;
            }
            ProbeKind::Velocity { part, along } => {
                self.part(&format!("{key}.part"), part)?;
                if let Some(v) = along {
                    self.direction(&format!("{key}.along"), *v)?;
                }
            }
            ProbeKind::Stress { parts: names, normal, area } => {
                parts(names)?;
                self.direction(&format!("{key}.normal"), *normal)?;
                if !(*area > 0.0 && area.is_finite()) {
                    return self.fail(format!("{key}.area"), format!("is {area}; allowed: a finite value > 0, m^2"));
                }
            }
            ProbeKind::Gap { parts: names, along } => {
                parts(names)?;
                if along.iter().filter(|&&c| c != 0.0).count() != 1 {
                    return self
                        .fail(format!("{key}.along"), format!("is {along:?}; allowed: x, y or z ([1, 0, 0] ...)"));
                }
            }
            ProbeKind::Cycle { drive } => {
                let d = self.drive(&format!("{key}.drive"), drive)?;
                if d.servo.is_some() {
                    return self
                        .fail(format!("{key}.drive"), format!("'{drive}' is a servo, which has no load cycles"));
                }
            }
            ProbeKind::Time | ProbeKind::BrokenBonds => {}
            ProbeKind::Formula { .. } | ProbeKind::PrismVolume { .. } => self.check_derived_probe(&key, probe)?,
            ProbeKind::EnclosedVolume { part }
            | ProbeKind::VolumetricStrain { part }
            | ProbeKind::MembraneHoopStrain { part }
            | ProbeKind::MembraneHoopStress { part }
            | ProbeKind::MembraneRadialShare { part, .. } => {
                self.membrane(&format!("{key}.part"), part)?;
            }
            ProbeKind::Porosity { .. } | ProbeKind::CoordinationNumber { .. } | ProbeKind::RegionStress { .. } => {
                self.check_region_probe(&key, &probe.kind)?
            }
            ProbeKind::Parameter { parameter } => {
                if !self.spec.parameters.contains_key(parameter) {
                    let names: Vec<&str> = self.spec.parameters.keys().map(String::as_str).collect();
                    return self.fail(
                        format!("{key}.parameter"),
                        format!("'{parameter}' is not a parameter; parameters: {}", self.names(&names)),
                    );
                }
            }
        }
        let si = probe.kind.si_unit();
        // A parameter is in whatever unit the rig gives it.
        let fits = |unit: &str| match probe.kind {
            ProbeKind::Parameter { .. } => crate::output::channel::is_known_unit(unit),
            _ => crate::output::unit_factor(si, unit).is_some(),
        };
        if let Some(unit) = &probe.unit
            && !fits(unit)
        {
            return self.fail(
                format!("{key}.unit"),
                format!("'{unit}' is not a unit of {}", if si.is_empty() { "a count" } else { si }),
            );
        }
        Ok(())
    }

    fn check_stages(&self) -> InputResult<()> {
        let stages = &self.spec.stages;
        if stages.is_empty() {
            return self.fail("stage", "is missing; a rig runs one stage or more ([[stage]])".to_string());
        }
        let mut removed: Vec<&str> = Vec::new();
        for (k, stage) in stages.iter().enumerate() {
            let key = format!("stage.{}", stage.name);
            let last = k + 1 == stages.len();
            match &stage.end {
                None => {
                    return self.fail(
                        format!("{key}.end"),
                        "is missing; a stage ends on time, at_rest, probe, cycles or displacement \
                         (the last one may say end = \"duration\")"
                            .into(),
                    );
                }
                Some(end) => self.check_end(&format!("{key}.end"), end, last, stage)?,
            }
            for (which, names) in [
                ("drives", &stage.drives),
                ("zero", &stage.zero),
                ("enable", &stage.enable),
                ("disable", &stage.disable),
                ("remove", &stage.remove),
            ] {
                for (j, name) in names.iter().enumerate() {
                    let key = format!("{key}.{which}[{j}]");
                    match which {
                        "drives" => {
                            self.drive(&key, name)?;
                        }
                        "zero" => {
                            self.probe(&key, name)?;
                        }
                        _ => {
                            self.part(&key, name)?;
                        }
                    }
                    if which == "enable" && removed.contains(&name.as_str()) {
                        return self.fail(key, format!("'{name}' was removed by an earlier stage"));
                    }
                }
            }
            removed.extend(stage.remove.iter().map(String::as_str));
            if stage.begin_at_row && (k == 0 || stage.place_on_stones.is_some()) {
                return self.fail(
                    format!("{key}.begin_at_row"),
                    "belongs to a later stage without place_on_stones (its zeros are read at the row, before it \
                     moves a part)"
                        .to_string(),
                );
            }
            for (j, lock) in stage.lock.iter().enumerate() {
                let part = self.part(&format!("{key}.lock[{j}].part"), &lock.part)?;
                if part.motion != Motion::Dynamic {
                    return self.fail(
                        format!("{key}.lock[{j}].part"),
                        format!(
                            "'{}' is {}; only a dynamic part has axes to lock",
                            lock.part,
                            motion_word(part.motion)
                        ),
                    );
                }
            }
            if let Some(place) = &stage.place_on_stones {
                self.part(&format!("{key}.place_on_stones.part"), &place.part)?;
            }
            if let Some(mu) = stage.preparation_friction {
                if k != 0 {
                    return self.fail(format!("{key}.preparation_friction"), "belongs to the first stage".to_string());
                }
                if !(mu >= 0.0 && mu.is_finite()) {
                    return self
                        .fail(format!("{key}.preparation_friction"), format!("is {mu}; allowed: a finite value >= 0"));
                }
            }
        }
        Ok(())
    }

    fn check_end(&self, key: &str, end: &End, last: bool, stage: &StageSpec) -> InputResult<()> {
        let positive = |what: &str, v: Real| -> InputResult<()> {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                self.fail(format!("{key}.{what}"), format!("is {v}; allowed: a finite value >= 0"))
            }
        };
        match end {
            End::Duration if !last => {
                self.fail(key, "only the last stage may end at the scenario's duration".to_string())
            }
            End::Duration => Ok(()),
            End::Time(t) => positive("time", *t),
            End::AtRest(rest) => {
                positive("at_rest.after", rest.after)?;
                if rest.ratio > 0.0 && rest.ratio < 1.0 {
                    Ok(())
                } else {
                    self.fail(format!("{key}.at_rest.ratio"), format!("is {}; allowed: 0 < ratio < 1", rest.ratio))
                }
            }
            End::Probe(p) => {
                self.probe(&format!("{key}.probe.name"), &p.name)?;
                positive("probe.for", p.held)?;
                let given = [p.above.is_some(), p.below.is_some(), p.within.is_some()];
                if given.iter().filter(|&&g| g).count() != 1 {
                    return self.fail(format!("{key}.probe"), "needs exactly one of above, below, within".to_string());
                }
                Ok(())
            }
            End::Cycles(c) => {
                let drive = self.drive(&format!("{key}.cycles.drive"), &c.drive)?;
                if !stage.drives.contains(&c.drive) {
                    return self
                        .fail(format!("{key}.cycles.drive"), format!("'{}' does not run in this stage", c.drive));
                }
                let load = drive
                    .velocity
                    .as_ref()
                    .or(drive.displacement.as_ref())
                    .or(drive.force.as_ref())
                    .or(drive.moment.as_ref());
                if load.is_none_or(|l| l.period().is_none() && !matches!(l, LoadFunction::TrainPassage(_))) {
                    return self
                        .fail(format!("{key}.cycles.drive"), format!("'{}' has no periodic load function", c.drive));
                }
                positive("cycles.count", c.count)
            }
            End::Displacement(d) => {
                let probe = self.probe(&format!("{key}.displacement.probe"), &d.probe)?;
                if !matches!(
                    probe.kind,
                    ProbeKind::Displacement { .. } | ProbeKind::Gap { .. } | ProbeKind::Rotation { .. }
                ) {
                    return self.fail(
                        format!("{key}.displacement.probe"),
                        format!("'{}' is not a displacement probe", d.probe),
                    );
                }
                Ok(())
            }
            End::Any(list) | End::All(list) => {
                if list.is_empty() {
                    return self.fail(key, "lists no condition".to_string());
                }
                for (k, e) in list.iter().enumerate() {
                    if matches!(e, End::Duration) {
                        return self.fail(format!("{key}[{k}]"), "\"duration\" stands alone".to_string());
                    }
                    self.check_end(&format!("{key}[{k}]"), e, last, stage)?;
                }
                Ok(())
            }
        }
    }
}
