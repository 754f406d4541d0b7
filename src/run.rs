//! `ballast run`: prepare (or resume), step the rig to its end, and leave
//! series.csv, summary.json, VTK snapshots, plots and a checkpoint behind.
//! Input is validated completely before the output folder is touched; rows
//! are flushed as they are written, so a blow-up keeps what came before it.

use crate::output::channel::Channel;
use crate::output::series::{Series, SeriesWriter};
use crate::output::{plot, summary, vtk};
use crate::replay::{Checkpoint, CheckpointEvery, CheckpointView, Schedule, state_hash, stop_signal};
use crate::rig::Rig;
use crate::scenario::{self, LoadedScenario, spec_of_template};
use crate::world::World;
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Replace results already in `out`.
    pub overwrite: bool,
    /// Worker threads (overrides the scenario; 0 = the scenario's).
    pub threads: usize,
    /// Continue from this checkpoint instead of preparing a new specimen.
    pub resume: Option<PathBuf>,
    /// Also write `checkpoint_<step>.bin` after this step.
    pub checkpoint_at_step: Option<u64>,
    /// Keep [`LATEST_CHECKPOINT`] up to date this often, to resume from
    /// after a crash.
    pub checkpoint_every: Option<CheckpointEvery>,
    /// Stop at the next step on SIGINT or SIGTERM, with a checkpoint
    /// ([`Interrupted`]). Only a process that runs one run asks for this
    /// (`ballast run`): a handler belongs to the whole process.
    pub stop_on_signal: bool,
    /// Draw a progress bar.
    pub progress: bool,
    /// Print the warnings to stderr as well as into summary.json (the CLI
    /// does; a diagnosis, whose what-if variants continue a specimen under
    /// other laws on purpose, does not).
    pub print_warnings: bool,
    /// Write only what a comparison reads (series.csv, summary.json and the
    /// prepared specimen): no VTK snapshots, plots or final checkpoint, as
    /// for the many runs of a diagnosis.
    pub records_only: bool,
}

/// The checkpoint that `checkpoint_every` and a stop signal write, in the
/// output folder: resuming it into the same folder continues series.csv.
pub const LATEST_CHECKPOINT: &str = "checkpoint_latest.bin";

/// A run stopped by a signal, after writing its checkpoint.
#[derive(Debug, Clone)]
pub struct Interrupted {
    pub signal: &'static str,
    pub step: u64,
    pub time: f64,
    pub checkpoint: PathBuf,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "stopped by {} at step {} (t = {} s); checkpoint written to {}",
            self.signal,
            self.step,
            self.time,
            self.checkpoint.display()
        )
    }
}

impl std::error::Error for Interrupted {}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub summary: serde_json::Value,
    pub out: PathBuf,
}

/// Runs a loaded scenario, everything in a thread pool of its own (so a run
/// started from inside another pool, as a diagnosis starts many, never
/// waits on that pool's workers).
pub fn run(loaded: &LoadedScenario, options: &RunOptions) -> anyhow::Result<RunOutcome> {
    let threads = if options.threads > 0 { options.threads } else { loaded.scenario.simulation.threads };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    pool.install(|| run_in(&pool, loaded, options))
}

fn run_in(pool: &rayon::ThreadPool, loaded: &LoadedScenario, options: &RunOptions) -> anyhow::Result<RunOutcome> {
    let (mut world, mut rig, mut schedule, warnings) = match &options.resume {
        Some(path) => resume(loaded, path)?,
        None => prepare(loaded)?,
    };
    prepare_output(&options.out, options.overwrite, !options.records_only)?;
    if options.print_warnings {
        for w in &warnings {
            eprintln!("warning: {w}");
        }
    }
    let sim = &loaded.scenario.simulation;
    let duration = sim.duration;
    let sample_interval = sim.sample_interval.unwrap_or(duration / 200.0);
    let snapshot_interval = sim.snapshot_interval.unwrap_or(duration / 10.0);

    let mut channels = vec![Channel::new("time", "s")];
    channels.extend(rig.channels());
    // A checkpoint resumed into the folder of the run that wrote it
    // continues that run's series; elsewhere (a specimen continued under
    // other laws) the series starts afresh.
    let series_path = options.out.join("series.csv");
    let mut series = if options.resume.is_some() && series_path.exists() {
        SeriesWriter::resume(&series_path, &channels, schedule.series_rows)?
    } else {
        schedule.series_rows = 0;
        SeriesWriter::create(&series_path, &channels)?
    };
    if options.stop_on_signal {
        stop_signal::install();
    }
    let mut last_checkpoint = Instant::now();
    let total_steps = ((duration - world.time) / world.dt).ceil().max(0.0) as u64;
    let bar = progress_bar(options.progress, total_steps);
    let start_step = world.step_count;
    let start = Instant::now();
    let mut status = "completed";
    let mut blowup = None;
    (|| -> anyhow::Result<()> {
        while world.time < duration - 0.5 * world.dt {
            if world.time >= schedule.next_sample - 0.5 * world.dt {
                if let Some(values) = rig.sample(&world) {
                    let mut row = vec![world.time];
                    row.extend(values);
                    series.write_row(&row)?;
                    schedule.series_rows += 1;
                }
                schedule.next_sample += sample_interval;
                if rig.done(&world) {
                    status = "test complete";
                    break;
                }
            }
            if world.time >= schedule.next_snapshot - 0.5 * world.dt {
                if !options.records_only {
                    write_snapshot(&options.out, &world, schedule.snapshots)?;
                }
                schedule.snapshots += 1;
                schedule.next_snapshot += snapshot_interval;
            }
            rig.drive(&mut world);
            if let Err(e) = world.step() {
                status = "numerical blow-up";
                blowup = Some(*e);
                break;
            }
            if rig.specimen_ready() {
                // The prepared specimen: later stages and what-if runs start here.
                checkpoint(loaded, &world, &rig, &schedule).save(&options.out.join("specimen.bin"))?;
            }
            if Some(world.step_count) == options.checkpoint_at_step {
                let path = options.out.join(format!("checkpoint_{}.bin", world.step_count));
                checkpoint(loaded, &world, &rig, &schedule).save(&path)?;
            }
            let due = match options.checkpoint_every {
                Some(CheckpointEvery::Steps(n)) => world.step_count % n == 0,
                // The clock is read every 64 steps: a step is far shorter than any interval.
                Some(CheckpointEvery::Wall(every)) => world.step_count % 64 == 0 && last_checkpoint.elapsed() >= every,
                None => false,
            };
            let signal = if options.stop_on_signal { stop_signal::received() } else { None };
            if due || signal.is_some() {
                let path = options.out.join(LATEST_CHECKPOINT);
                checkpoint(loaded, &world, &rig, &schedule).save(&path)?;
                last_checkpoint = Instant::now();
                if let Some(signal) = signal {
                    bar.abandon();
                    return Err(
                        Interrupted { signal, step: world.step_count, time: world.time, checkpoint: path }.into()
                    );
                }
            }
            if world.step_count % 256 == 0 {
                bar.set_position(world.step_count - start_step);
            }
        }
        Ok(())
    })()?;
    let loop_seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(values) = rig.sample(&world) {
        let mut row = vec![world.time];
        row.extend(values);
        series.write_row(&row)?;
        schedule.series_rows += 1;
    }
    if status == "completed" && !rig.completes_at_duration() {
        status = "time limit reached before the test finished (raise simulation.duration)";
    }
    if !options.records_only {
        write_snapshot(&options.out, &world, schedule.snapshots)?;
        if blowup.is_none() {
            checkpoint(loaded, &world, &rig, &schedule).save(&options.out.join("checkpoint.bin"))?;
        }
    }
    let steps = world.step_count - start_step;
    let summary_value = serde_json::json!({
        "scenario": sim.name,
        "status": status,
        "blowup": blowup.as_ref().map(|b| serde_json::json!({ "diagnosis": b.to_string(), "details": b })),
        "simulated_time_s": world.time,
        "steps": steps,
        "dt_s": world.dt,
        "rayleigh_time_s": crate::timestep::analyse(&ball_kinds(&world), &[], &world.materials, world.laws(), 1.0).rayleigh,
        "stones": world.stones.len(),
        "balls": world.stones.ball_count(),
        // A fill falling in turn: when each layer fell, and any still held.
        "layers_fell_at_s": world.held_layers.release_times,
        "layers_at_rest_at_s": world.held_layers.settled_at,
        "layers_held": world.layers_held(),
        "threads": pool.current_num_threads(),
        "loop_wall_time_s": loop_seconds,
        "particle_steps_per_s": world.stones.len() as f64 * steps as f64 / loop_seconds.max(1e-9),
        "neighbour_rebuilds": world.neighbors.builds,
        "state_hash": state_hash(&world),
        "warnings": warnings,
        "results": rig.summary(&world),
        "scenario_toml": loaded.text,
    });
    summary::write_summary(options.out.join("summary.json"), &summary_value)?;
    if blowup.is_none() && !options.records_only {
        // After a blow-up the last rows may hold non-finite values; the
        // diagnosis matters more than the charts.
        write_plots(&options.out, &rig)?;
    }
    if let Some(b) = blowup {
        bail!("{b}\nResults up to the blow-up are in {}", options.out.display());
    }
    Ok(RunOutcome { summary: summary_value, out: options.out.clone() })
}

fn prepare(loaded: &LoadedScenario) -> anyhow::Result<(World, Rig, Schedule, Vec<String>)> {
    let mut built = scenario::build_world(loaded)?;
    let rig = Rig::new(loaded, &mut built)?;
    Ok((built.world, rig, Schedule::default(), built.warnings))
}

fn resume(loaded: &LoadedScenario, path: &Path) -> anyhow::Result<(World, Rig, Schedule, Vec<String>)> {
    let c: Checkpoint<Rig> = Checkpoint::load(path)?;
    let mut warnings = Vec::new();
    if c.scenario != loaded.text {
        warnings.push(format!(
            "{} was written by a different scenario (or other --set values); continuing its specimen under {}",
            path.display(),
            loaded.path.display()
        ));
    }
    let mut rig = c.rig;
    rig.reconfigure(loaded);
    let mut world = c.world;
    // What-if runs may change the contact laws (friction, rolling resistance,
    // cohesion); the specimen's stones and masses stay as they were.
    let (materials, laws) = scenario::materials_and_laws(loaded);
    if materials.len() != world.materials.len() || materials.iter().zip(&world.materials).any(|(a, b)| a.name != b.name)
    {
        anyhow::bail!(
            "{}: its materials ({}) differ from the checkpoint's ({}); a resumed run may change laws, not materials",
            loaded.path.display(),
            materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", "),
            world.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
        );
    }
    world.replace_laws(laws);
    world.materials = materials;
    rig.resume_preparation(loaded, &mut world);
    // A scenario that makes the clumps breakable continues the specimen's
    // rigid clumps as bonded ones where they lie (rather than ignoring its
    // bonds); bonds that would have broken in the preparation are missing.
    // Bonded clumps already in the specimen take the scenario's bond
    // parameters (a what-if with other strengths).
    let s = &loaded.scenario;
    let params_of = |template: &crate::shape::ShapeTemplate, material: &crate::material::Material| {
        spec_of_template(s, &template.name).and_then(|spec| scenario::bond_params(spec, material))
    };
    let kept = world.renew_bond_params(params_of);
    if !kept.is_empty() {
        warnings.push(format!(
            "the bonded clumps of {} ({}) keep the checkpoint's bonds: {} defines none for their shape, and bonded spheres cannot become rigid clumps again",
            path.display(),
            kept.join(", "),
            loaded.path.display()
        ));
    }
    let converted = world.bond_rigid_clumps(params_of);
    if converted > 0 {
        warnings.push(format!(
            "{converted} rigid clumps of {} continue as breakable (bonded) clumps, as {} defines their shape",
            path.display(),
            loaded.path.display()
        ));
    }
    // A scenario that sets another step continues at it (a shorter one
    // through a stage that blew up, say); left to its default, the
    // checkpoint's step is kept.
    if let Some(dt) = loaded.scenario.simulation.dt.filter(|dt| *dt != world.dt) {
        warnings.push(format!(
            "{} continues at simulation.dt = {dt:.3e} s, not at the checkpoint's {:.3e} s",
            path.display(),
            world.dt
        ));
        world.dt = dt;
    }
    // A stiffer bond may need a shorter step.
    let limit = crate::timestep::bond_limit(&world);
    if crate::timestep::exceeds_bond_step(world.dt, limit) {
        warnings.push(format!(
            "the time step {:.3e} s is above half the critical step of the stiffest bond ({:.3e} s): set simulation.dt <= {limit:.3e} s (a resume continues at it)",
            world.dt,
            crate::timestep::bond_critical_step(limit)
        ));
    }
    Ok((world, rig, c.schedule, warnings))
}

fn checkpoint<'a>(
    loaded: &'a LoadedScenario,
    world: &'a World,
    rig: &'a Rig,
    schedule: &Schedule,
) -> CheckpointView<'a, Rig> {
    CheckpointView { scenario: &loaded.text, world, rig, schedule: *schedule }
}

/// Refuses to mix a new run into earlier results unless asked to replace them.
fn prepare_output(out: &Path, overwrite: bool, snapshots: bool) -> anyhow::Result<()> {
    if out.join("summary.json").exists() && !overwrite {
        bail!(
            "{} already holds results (summary.json); pass --overwrite to replace them, or --out to write elsewhere",
            out.display()
        );
    }
    if overwrite && out.exists() {
        for name in ["series.csv", "summary.json", "checkpoint.bin", LATEST_CHECKPOINT] {
            let _ = std::fs::remove_file(out.join(name));
        }
        let _ = std::fs::remove_dir_all(out.join("vtk"));
    }
    let dir = if snapshots { out.join("vtk") } else { out.to_path_buf() };
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", out.display()))?;
    Ok(())
}

fn write_snapshot(out: &Path, world: &World, index: u64) -> anyhow::Result<()> {
    let dir = out.join("vtk");
    vtk::write_particles(dir.join(format!("stones_{index:05}.vtk")), world)?;
    vtk::write_structures(dir.join(format!("structures_{index:05}.vtk")), world)?;
    Ok(())
}

fn write_plots(out: &Path, rig: &Rig) -> anyhow::Result<()> {
    let series = Series::read(out.join("series.csv"))?;
    for p in rig.plots() {
        let Some(x) = series.column(&p.x) else {
            continue;
        };
        let lines: Vec<(String, Vec<(f64, f64)>)> =
            p.y.iter()
                .filter_map(|name| {
                    series.column(name).map(|y| (name.clone(), x.iter().cloned().zip(y.iter().cloned()).collect()))
                })
                .collect();
        let y_label = p.y.join(", ");
        plot::line_chart(out.join(&p.file), &p.title, &p.x, &y_label, &lines)?;
    }
    Ok(())
}

fn ball_kinds(world: &World) -> Vec<(u16, f64)> {
    let s = &world.stones;
    let mut kinds: Vec<(u16, f64)> = Vec::new();
    for (&m, &r) in s.ball_material.iter().zip(&s.ball_radius) {
        match kinds.iter_mut().find(|k| k.0 == m) {
            Some(k) => k.1 = k.1.min(r),
            None => kinds.push((m, r)),
        }
    }
    kinds
}

fn progress_bar(show: bool, steps: u64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(steps);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} steps ({per_sec}, eta {eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar
}
