//! `ballast preview`: the rig built and the stones placed as a run starts
//! (no time step), drawn and checked ahead of a run. It writes
//! `preview.svg` (three orthographic views and an isometric one),
//! `preview_parts.vtk` and `preview_stones.vtk` (the run's VTK writers) and
//! `preview_checks.txt`, the checks it prints.
//!
//! What a rig's code does at run time cannot be read ahead of it: a rig
//! declares its container, drives and specimen-size rules in
//! [`crate::rig::RigContract::layout`]; a rig that declares no drives gets
//! "not checkable" for the drive checks, not a pass.

pub mod checks;
pub mod geometry;
pub mod svg;

use crate::math::{Real, Vec3};
use crate::output::vtk;
use crate::rig::Rig;
use crate::scenario::{self, LoadedScenario};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a rig tells the preview about itself (the default: nothing).
#[derive(Debug, Clone, Default)]
pub struct Layout {
    /// The space that holds the specimen: its name and inner bounds, m
    /// (default: the scenario's `[container]`).
    pub container: Option<Container>,
    /// Its drives, or None where they exist only in the rig's code.
    pub drives: Option<Vec<Drive>>,
    /// Specimen sizes against the largest stone.
    pub size_rules: Vec<SizeRule>,
}

/// The inner box of a rig's container.
#[derive(Debug, Clone, Copy)]
pub struct Container {
    pub name: &'static str,
    pub lo: Vec3,
    pub hi: Vec3,
}

/// A drive on one or more structures that move together.
#[derive(Debug, Clone)]
pub struct Drive {
    /// What it is, in words ("shear: lower_half moves along +x").
    pub name: String,
    pub structures: Vec<usize>,
    pub kind: DriveKind,
}

#[derive(Debug, Clone, Copy)]
pub enum DriveKind {
    /// A prescribed motion: the whole travel from the start pose, m.
    Prescribed { travel: Vec3 },
    /// A servo pressing along `direction` (unit, into the specimen) with
    /// the stones' force on its structure as its probe.
    Servo { direction: Vec3 },
    /// A prescribed load pressing a part along `direction` onto the stones
    /// (a sleeper's cyclic load): stones must lie ahead to carry it.
    Load { direction: Vec3 },
}

/// A specimen dimension that should be at least `factor` x d_max.
#[derive(Debug, Clone, Copy)]
pub struct SizeRule {
    pub dimension: &'static str,
    /// The dimension, m.
    pub size: Real,
    pub factor: Real,
    /// Where the rule comes from.
    pub source: &'static str,
}

/// Options of `ballast preview`.
#[derive(Debug, Clone)]
pub struct PreviewOptions {
    pub out: PathBuf,
}

/// Builds the rig and its stones, checks them, draws them, and returns the
/// text printed (the checks, the wall time and the files written).
pub fn preview(loaded: &LoadedScenario, options: &PreviewOptions) -> anyhow::Result<String> {
    let start = Instant::now();
    let mut built = scenario::build_world(loaded)?;
    let rig = Rig::new(loaded, &mut built)?;
    let world = &built.world;
    let mut layout = rig.layout(world);
    if layout.container.is_none() {
        layout.container = loaded.scenario.container.as_ref().map(|c| {
            let lo = Vec3::from_array(c.origin);
            Container { name: "container", lo, hi: lo + Vec3::from_array(c.size) }
        });
    }
    let findings = checks::run(loaded, world, &layout);
    let geometry = geometry::Geometry::gather(world, layout.container);
    let out = &options.out;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let name = &loaded.scenario.simulation.name;
    svg::write(&out.join("preview.svg"), name, &geometry, layout.container, &findings)?;
    vtk::write_structures(out.join("preview_parts.vtk"), world)?;
    vtk::write_particles(out.join("preview_stones.vtk"), world)?;
    let held = match world.layers_held() {
        0 => String::new(),
        n => format!("; {n} more layers held above, to fall in turn (not drawn)"),
    };
    let mut text = format!(
        "{name}: {} parts, {} stones ({} balls){held}\n",
        world.structures.list.len(),
        world.stones.len(),
        world.stones.ball_count()
    );
    text.push_str(&checks::report(&findings));
    let checks_path = out.join("preview_checks.txt");
    std::fs::write(&checks_path, &text).with_context(|| format!("writing {}", checks_path.display()))?;
    text.push_str(&format!(
        "wall time {:.2} s (built, placed and checked; no time step)\nwritten: {}, preview_parts.vtk, preview_stones.vtk, preview_checks.txt in {}",
        start.elapsed().as_secs_f64(),
        "preview.svg",
        out.display()
    ));
    Ok(text)
}

/// `out/<scenario name>-preview`.
pub fn default_out(loaded: &LoadedScenario) -> PathBuf {
    Path::new("out").join(format!("{}-preview", loaded.scenario.simulation.name))
}
