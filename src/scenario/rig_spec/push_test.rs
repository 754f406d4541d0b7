//! `[rig] kind = "push_test"`: the keys of the single-sleeper push test
//! (`rig::push_test`), their defaults, the checks on their values, and
//! the bed's and sleeper's geometry they define.

use super::sleeper_mesh::read_sleeper_stl;
use crate::error::{InputError, InputResult};
use crate::math::{Real, Vec3};
use crate::shape::{LengthUnit, TriangleMesh};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `[rig] kind = "push_test"`. Lengths in m, forces in N, times in s.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushTestSpec {
    /// Width of the bed's base along the push direction x (seed 002: 4.84 m).
    #[serde(default = "default_base_width")]
    pub base_width: Real,
    /// Width of the bed's crest at `height` (default 3.4 m: a 2.6 m sleeper
    /// plus seed 002's two 0.4 m shoulders).
    #[serde(default = "default_top_width")]
    pub top_width: Real,
    /// Bed height above the base (seed 002: 0.57 m).
    #[serde(default = "default_height")]
    pub height: Real,
    /// Bay length along the track y (seed 002: 0.6 m, one sleeper spacing).
    #[serde(default = "default_length")]
    pub length: Real,
    /// Height of the bay walls and of the vertical end walls above the
    /// slopes, which hold the loose deposit; default 2 x `height`.
    #[serde(default)]
    pub wall_height: Option<Real>,
    /// Material of the bay walls and the end walls (seed 002: mu 0.9).
    pub wall_material: String,
    /// Material of the base (seed 002: mu 0.57); default `wall_material`.
    #[serde(default)]
    pub base_material: Option<String>,
    /// Material of the sleeper.
    pub sleeper_material: String,
    /// Sleeper cuboid: length along x, width along y, height, m (B70-like
    /// defaults). Ignored when `sleeper_stl` is given.
    #[serde(default = "default_sleeper_length")]
    pub sleeper_length: Real,
    #[serde(default = "default_sleeper_width")]
    pub sleeper_width: Real,
    #[serde(default = "default_sleeper_height")]
    pub sleeper_height: Real,
    /// A closed STL mesh of the sleeper (path relative to the scenario),
    /// long axis along x; its bounding box is placed like the cuboid's.
    #[serde(default)]
    pub sleeper_stl: Option<PathBuf>,
    /// Length unit of the STL: "m" or "mm".
    #[serde(default)]
    pub sleeper_stl_units: LengthUnit,
    /// Sleeper density, kg/m^3 (seed 002: 2500).
    #[serde(default = "default_sleeper_density")]
    pub sleeper_density: Real,
    /// Height of the sleeper's underside above the base when the run starts
    /// (seed 002 lays it on a 350 mm layer). With a loose deposit it starts
    /// higher and settles with the stones; fill regions must leave it clear.
    #[serde(default = "default_sleeper_base_height")]
    pub sleeper_base_height: Real,
    /// "velocity" (default) or "force".
    #[serde(default)]
    pub control: PushControl,
    /// Push speed, m/s (control = "velocity").
    #[serde(default = "default_push_velocity")]
    pub push_velocity: Real,
    /// Keep the sleeper's rotations locked during the push too (held level,
    /// as rails and neighbouring sleepers would); default free, as seed 002's
    /// lone sleeper.
    #[serde(default)]
    pub lock_rotations: bool,
    /// Load step, N, and how long each step is held, s (control = "force").
    #[serde(default = "default_force_increment")]
    pub force_increment: Real,
    #[serde(default = "default_hold_time")]
    pub hold_time: Real,
    /// Lateral displacement at which the push ends, m (LRF3.5 needs 3.5 mm).
    #[serde(default = "default_push_displacement")]
    pub push_displacement: Real,
    /// Longest settling before the walls are removed, and longest settling
    /// after, s.
    #[serde(default = "default_settle_time")]
    pub settle_time: Real,
    /// Shortest settling after the end walls are removed, s.
    #[serde(default = "default_release_time")]
    pub release_time: Real,
    /// At rest: the stones' kinetic energy below this fraction of its peak
    /// during settling, and the sleeper's vertical speed below
    /// `sleeper_rest_velocity` (m/s), both for 10 ms.
    #[serde(default = "default_rest")]
    pub rest_kinetic_ratio: Real,
    #[serde(default = "default_rest_velocity")]
    pub sleeper_rest_velocity: Real,
    /// Sliding friction of every pair while settling (capped at each pair's
    /// own), restored before the end walls are removed: a denser deposit,
    /// and no crib stones wedged between sleeper and bay walls holding the
    /// sleeper up. Default: the pairs' own friction throughout.
    #[serde(default)]
    pub settle_friction: Option<Real>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PushControl {
    #[default]
    Velocity,
    Force,
}

fn default_base_width() -> Real {
    4.84
}
fn default_top_width() -> Real {
    3.4
}
fn default_height() -> Real {
    0.57
}
fn default_length() -> Real {
    0.6
}
fn default_sleeper_length() -> Real {
    2.6
}
fn default_sleeper_width() -> Real {
    0.3
}
fn default_sleeper_height() -> Real {
    0.2
}
fn default_sleeper_density() -> Real {
    2500.0
}
fn default_sleeper_base_height() -> Real {
    0.35
}
fn default_push_velocity() -> Real {
    0.01
}
fn default_force_increment() -> Real {
    100.0
}
fn default_hold_time() -> Real {
    0.01
}
fn default_push_displacement() -> Real {
    0.0035
}
fn default_settle_time() -> Real {
    2.0
}
fn default_release_time() -> Real {
    0.1
}
fn default_rest() -> Real {
    1e-3
}
fn default_rest_velocity() -> Real {
    1e-3
}

impl PushTestSpec {
    /// Geometry and loading that cannot work, with the key and value.
    pub fn check(&self, file: &Path) -> InputResult<()> {
        let fail = |key: &str, message: String| Err(InputError::new(file, format!("rig.{key}"), message));
        let mut positive = vec![
            ("base_width", self.base_width),
            ("top_width", self.top_width),
            ("height", self.height),
            ("length", self.length),
            ("sleeper_density", self.sleeper_density),
            ("sleeper_base_height", self.sleeper_base_height),
            ("push_velocity", self.push_velocity),
            ("force_increment", self.force_increment),
            ("hold_time", self.hold_time),
            ("push_displacement", self.push_displacement),
            ("settle_time", self.settle_time),
            ("sleeper_rest_velocity", self.sleeper_rest_velocity),
        ];
        if self.sleeper_stl.is_none() {
            positive.extend([
                ("sleeper_length", self.sleeper_length),
                ("sleeper_width", self.sleeper_width),
                ("sleeper_height", self.sleeper_height),
            ]);
        }
        if let Some(h) = self.wall_height {
            positive.push(("wall_height", h));
        }
        for (key, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return fail(key, format!("is {value}; allowed: a finite value > 0"));
            }
        }
        if let Some(mu) = self.settle_friction
            && !(mu >= 0.0 && mu.is_finite())
        {
            return fail("settle_friction", format!("is {mu}; allowed: a finite value >= 0"));
        }
        if !(self.release_time >= 0.0 && self.release_time.is_finite()) {
            return fail("release_time", format!("is {}; allowed: a finite value >= 0 s", self.release_time));
        }
        if !(self.rest_kinetic_ratio > 0.0 && self.rest_kinetic_ratio < 1.0) {
            return fail(
                "rest_kinetic_ratio",
                format!("is {}; allowed: 0 < ratio < 1 (e.g. 1e-3)", self.rest_kinetic_ratio),
            );
        }
        if self.top_width > self.base_width {
            return fail(
                "top_width",
                format!(
                    "is {} m, wider than base_width {} m; allowed: top_width <= base_width (the bed's slopes lean \
                     inward; a crest wider than the base would overhang)",
                    self.top_width, self.base_width
                ),
            );
        }
        if self.wall_height() < self.height {
            return fail(
                "wall_height",
                format!("is {} m; allowed: at least the bed height {} m", self.wall_height(), self.height),
            );
        }
        let size = self.sleeper_size(file)?;
        let key = |name: &str| if self.sleeper_stl.is_some() { "sleeper_stl".to_string() } else { name.to_string() };
        let what = if self.sleeper_stl.is_some() { "the sleeper mesh's x extent" } else { "the sleeper" };
        if size.x >= self.top_width {
            return fail(
                &key("sleeper_length"),
                format!(
                    "is {} m ({what}), not shorter than the bed top top_width {} m; allowed: a sleeper shorter than \
                     the crest, which leaves the shoulders (top_width - sleeper_length) / 2 on each side",
                    size.x, self.top_width
                ),
            );
        }
        if size.y >= self.length {
            return fail(
                &key("sleeper_width"),
                format!(
                    "is {} m, not narrower than the bay length {} m; allowed: less than the bay, which leaves the \
                     cribs (length - sleeper_width) / 2 on each side",
                    size.y, self.length
                ),
            );
        }
        if self.sleeper_base_height + size.z > self.wall_height() {
            return fail(
                "sleeper_base_height",
                format!(
                    "is {} m: the sleeper's top ({} m) is above the walls (wall_height {} m); lower it or raise \
                     wall_height",
                    self.sleeper_base_height,
                    self.sleeper_base_height + size.z,
                    self.wall_height()
                ),
            );
        }
        Ok(())
    }

    pub fn wall_height(&self) -> Real {
        self.wall_height.unwrap_or(2.0 * self.height)
    }

    /// Horizontal run of each slope, m.
    pub fn slope_run(&self) -> Real {
        0.5 * (self.base_width - self.top_width)
    }

    /// Width of the bed's inside at height z (the vertical end walls above
    /// `height`).
    pub fn width_at(&self, z: Real) -> Real {
        let z = z.clamp(0.0, self.height);
        self.base_width - 2.0 * self.slope_run() * z / self.height
    }

    /// Signed distance of a point (x, z) inside the end walls (negative
    /// outside): the slope segment from the base to the crest edge, and the
    /// vertical wall above the crest.
    pub fn end_wall_clearance(&self, x: Real, z: Real) -> Real {
        let (run, h) = (self.slope_run(), self.height);
        let slant = (run * run + h * h).sqrt();
        // In the (|x|, z) plane: foot (B/2, 0), crest edge (T/2, h).
        let (px, pz) = (x.abs() - 0.5 * self.base_width, z);
        let along = (-run * px + h * pz) / slant;
        let plane = (-h * px - run * pz) / slant;
        let edge = (x.abs() - 0.5 * self.top_width).hypot(z - h);
        // Beyond the crest edge: the distance to that edge, inside when on the
        // slope's inner side or within the vertical wall above.
        let inner = plane >= 0.0 || (z >= h && x.abs() <= 0.5 * self.top_width);
        let slope = if along <= slant {
            plane
        } else if inner {
            edge
        } else {
            -edge
        };
        let upper = if z >= h { 0.5 * self.top_width - x.abs() } else { edge };
        slope.min(upper)
    }

    /// The sleeper's bounding box size (the cuboid, or the mesh's extents).
    fn sleeper_size(&self, file: &Path) -> InputResult<Vec3> {
        Ok(match self.sleeper_mesh(file)? {
            Some(mesh) => {
                let (lo, hi) = mesh.bounds();
                hi - lo
            }
            None => Vec3::new(self.sleeper_length, self.sleeper_width, self.sleeper_height),
        })
    }

    /// The sleeper mesh in metres, if one is given.
    pub fn sleeper_mesh(&self, file: &Path) -> InputResult<Option<TriangleMesh>> {
        let Some(stl) = &self.sleeper_stl else { return Ok(None) };
        let path = if stl.is_absolute() { stl.clone() } else { file.parent().unwrap_or(Path::new(".")).join(stl) };
        let mesh = read_sleeper_stl(&path, self.sleeper_stl_units)
            .map_err(|e| InputError::new(file, "rig.sleeper_stl", format!("{}: {}", path.display(), e.message)))?;
        let (lo, hi) = mesh.bounds();
        let size = hi - lo;
        if size.x < size.y.max(size.z) {
            return Err(InputError::new(
                file,
                "rig.sleeper_stl",
                format!(
                    "{}: the mesh's extents are {:.3} x {:.3} x {:.3} m (x, y, z); its long axis must be x, the \
                     push direction: rotate the mesh",
                    path.display(),
                    size.x,
                    size.y,
                    size.z
                ),
            ));
        }
        Ok(Some(mesh))
    }
}
