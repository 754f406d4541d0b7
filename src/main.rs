//! The `ballast` command line: a thin layer over the library.

use ballast::replay::CheckpointEvery;
use ballast::run::{Interrupted, RunOptions, run};
use ballast::scenario;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "ballast", version, about = "Discrete-element engine for railway ballast")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Prepare the specimen (or resume a checkpoint), run the rig and write
    /// series.csv, summary.json, VTK snapshots, plots and a checkpoint.
    Run(RunArgs),
    /// Build the rig and place the stones without a time step, in seconds:
    /// preview.svg (three views and an isometric one), VTK of the parts and
    /// stones, and checks (overlaps, fills, drives, servo probes, specimen
    /// size) printed and written to preview_checks.txt.
    Preview {
        scenario: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Output folder [default: out/<scenario name>-preview].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Compare a scenario's runs with measurements: metrics and where the
    /// model fails (report.html, comparison.json, history.jsonl).
    Compare {
        scenario: PathBuf,
        /// Measured data: CSV with series.csv's channel names and units.
        #[arg(long)]
        measured: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Column that tells the measured curves apart [default: the rig's, e.g. target_normal_stress_kPa].
        #[arg(long)]
        curve_column: Option<String>,
        /// Output folder [default: out/<scenario name>-vs-<measured file stem>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folder of finished runs, shared by every compare and diagnose (a run found there is not run again).
        #[arg(long, default_value = "out/cache")]
        cache: PathBuf,
        #[command(flatten)]
        executor: ExecutorArgs,
    },
    /// Find which registered physical effect the model is missing: baseline,
    /// specimen scatter, each effect on a grid of strengths, thresholds
    /// calibrated on null cases, a ranking, detection limits, greedy rounds.
    Diagnose {
        scenario: PathBuf,
        #[arg(long)]
        measured: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        #[arg(long)]
        curve_column: Option<String>,
        /// Effects to consider, comma-separated [default: all applicable].
        #[arg(long, value_delimiter = ',')]
        effects: Option<Vec<String>>,
        /// Greedy rounds.
        #[arg(long, default_value_t = ballast::diagnose::DiagnoseOptions::default().rounds)]
        rounds: usize,
        /// Extra specimen seeds: the specimen scatter and the null cases that calibrate the thresholds.
        #[arg(long, default_value_t = ballast::diagnose::DiagnoseOptions::default().noise_seeds)]
        noise_seeds: usize,
        /// Extra specimen seeds run with a winning effect at its strength (how its size varies between specimens).
        #[arg(long, default_value_t = ballast::diagnose::DiagnoseOptions::default().model_noise_seeds)]
        model_noise_seeds: usize,
        /// False-positive rate the support thresholds are set at.
        #[arg(long, default_value_t = ballast::diagnose::DiagnoseOptions::default().alpha)]
        alpha: f64,
        /// Write the scenario with the supported effects switched on.
        #[arg(long)]
        apply: bool,
        /// Where --apply writes [default: <scenario>.diagnosed.toml beside the scenario].
        #[arg(long)]
        apply_to: Option<PathBuf>,
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folder of finished runs, shared by every compare and diagnose (a run found there is not run again).
        #[arg(long, default_value = "out/cache")]
        cache: PathBuf,
        #[command(flatten)]
        executor: ExecutorArgs,
    },
    /// Run a scenario over a grid of overrides (--vary KEY=V1,V2,...), each
    /// point on --seeds specimen seeds, through the run cache: sweep.csv
    /// (headline results, mean and scatter over the seeds, the command of
    /// each point) and a plot of each headline against each varied key.
    Sweep {
        scenario: PathBuf,
        /// A key and its values, e.g. --vary rig.normal_stress_kpa=50,100,200 (repeatable: every combination).
        #[arg(long = "vary", value_name = "KEY=V1,V2,...", required = true)]
        vary: Vec<String>,
        /// Specimen seeds per point: the scenario's seed and the next ones.
        #[arg(long, default_value_t = 1)]
        seeds: usize,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Output folder [default: out/<scenario name>-sweep].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Threads per run.
        #[arg(long, default_value_t = 1)]
        threads: usize,
        #[arg(long, default_value = "out/cache")]
        cache: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        executor: ExecutorArgs,
    },
    /// Make one run of a job folder (DIR/job.json): what the executors'
    /// worker processes and Slurm tasks run.
    #[command(hide = true)]
    Worker { dir: PathBuf },
    /// List the run cache (entries, sizes, total) or prune it.
    Cache {
        #[command(subcommand)]
        action: CacheAction,
    },
    /// Run a peer benchmark scenario (../shared/peers) and print its figures
    /// as a `RESULT key=value ...` line, as the peer scripts do.
    Bench {
        /// `settle` (spheres on the peers' lattice), `clump` (10-sphere clumps) or
        /// `seed004` (seed 004's 11,182 granite spheres at its time step).
        case: String,
        /// Spheres for `settle` (the lattice of make_lattice.py with our jitter).
        #[arg(long, default_value_t = 2000)]
        n: usize,
        /// The peers' LIGGGHTS data file (make_lattice.py output) for identical positions.
        #[arg(long)]
        data: Option<PathBuf>,
        /// Clumps for `clump` (box side scales as 0.27 m x sqrt(clumps / 200)).
        #[arg(long, default_value_t = 200)]
        clumps: usize,
        /// Steps [default: 20000 for settle, 30000 for clump].
        #[arg(long)]
        steps: Option<u64>,
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Clump template file.
        #[arg(long, default_value = "assets/clumps/tetra10.txt")]
        template: PathBuf,
    },
}

/// Where compare, diagnose and sweep make their runs.
#[derive(Args)]
struct ExecutorArgs {
    /// `local`: worker processes on this machine; `slurm`: one sbatch --array job per wave of runs.
    #[arg(long, default_value = "local")]
    executor: String,
    /// Runs at once: worker processes (local) [default: the machine's cores], or Slurm tasks under way [default: 256].
    #[arg(long)]
    jobs: Option<usize>,
    /// Slurm partition (sbatch --partition).
    #[arg(long)]
    partition: Option<String>,
    /// Slurm time limit per task (sbatch --time, e.g. 2:00:00).
    #[arg(long)]
    time: Option<String>,
    /// Slurm account (sbatch --account).
    #[arg(long)]
    account: Option<String>,
    /// TOML file of Slurm options (partition, time, account, sbatch_args, retries, poll_seconds, gather_seconds, max_tasks); flags override it.
    #[arg(long)]
    slurm_config: Option<PathBuf>,
    /// Submissions again of a Slurm task that ended FAILED, TIMEOUT, NODE_FAIL or PREEMPTED [default: 3].
    #[arg(long)]
    retries: Option<usize>,
    /// Seconds between polls of squeue [default: 10].
    #[arg(long)]
    poll: Option<f64>,
    /// Checkpoint interval of each run (steps, or 30s, 10m): a retried or requeued task resumes from it.
    #[arg(long, value_name = "INTERVAL")]
    checkpoint_every: Option<String>,
}

impl ExecutorArgs {
    fn choice(self) -> ballast::executor::ExecutorChoice {
        ballast::executor::ExecutorChoice {
            kind: self.executor,
            jobs: self.jobs,
            partition: self.partition,
            time: self.time,
            account: self.account,
            slurm_config: self.slurm_config,
            retries: self.retries,
            poll: self.poll,
            checkpoint_every: self.checkpoint_every,
        }
    }
}

/// The process's rayon pool, sized so that the runs an executor can have
/// under way are requested at once (a thread waiting on a worker process
/// or a Slurm task uses no core).
fn size_pool(choice: &ballast::executor::ExecutorChoice) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let wanted = match choice.kind.as_str() {
        "slurm" => choice.jobs.unwrap_or(256),
        _ => choice.jobs.unwrap_or(cores),
    };
    let _ = rayon::ThreadPoolBuilder::new().num_threads(wanted.clamp(cores, 1024)).build_global();
}

/// `ballast cache`'s actions.
#[derive(Subcommand)]
enum CacheAction {
    /// Every finished run in the cache, its size and age, and the total;
    /// unfinished (temporary) and failed folders apart.
    List {
        #[arg(long, default_value = "out/cache")]
        cache: PathBuf,
    },
    /// Remove finished runs and temporary folders last written longer ago
    /// than --older-than (30m, 12h, 7d), or all of them.
    Prune {
        #[arg(long, default_value = "out/cache")]
        cache: PathBuf,
        #[arg(long, value_name = "AGE", required_unless_present = "all", conflicts_with = "all")]
        older_than: Option<String>,
        #[arg(long)]
        all: bool,
    },
}

/// `ballast run`'s arguments.
#[derive(Args)]
struct RunArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Override a scenario value, e.g. --set simulation.duration=0.2 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Output folder [default: out/<scenario name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace results already in the output folder.
    #[arg(long)]
    overwrite: bool,
    /// Worker threads (default: the scenario's simulation.threads; 0 there = all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Continue from a checkpoint file instead of preparing a new specimen.
    #[arg(long, value_name = "CHECKPOINT")]
    resume: Option<PathBuf>,
    /// Also write checkpoint_<STEP>.bin after this step.
    #[arg(long, value_name = "STEP")]
    checkpoint_at_step: Option<u64>,
    /// Keep checkpoint_latest.bin up to date every so many steps (50000) or so much wall time (30s, 10m, 2h), to --resume after a crash.
    #[arg(long, value_name = "INTERVAL")]
    checkpoint_every: Option<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run(args) => report(run_scenario(args)),
        Command::Preview { scenario, overrides, out } => report(preview(&scenario, &overrides, out)),
        Command::Compare { scenario, measured, overrides, curve_column, out, cache, executor } => {
            let executor = executor.choice();
            size_pool(&executor);
            report(ballast::cli::compare(
                &scenario,
                &measured,
                &overrides,
                curve_column.as_deref(),
                out,
                &cache,
                &executor,
            ))
        }
        Command::Diagnose {
            scenario,
            measured,
            overrides,
            curve_column,
            effects,
            rounds,
            noise_seeds,
            model_noise_seeds,
            alpha,
            apply,
            apply_to,
            out,
            cache,
            executor,
        } => {
            let executor = executor.choice();
            size_pool(&executor);
            let options = ballast::diagnose::DiagnoseOptions { effects, rounds, noise_seeds, model_noise_seeds, alpha };
            let request = ballast::cli::DiagnoseRequest {
                scenario,
                measured,
                overrides,
                curve_column,
                options,
                apply,
                apply_to,
                out,
                cache,
                executor,
            };
            report(ballast::cli::diagnose(&request))
        }
        Command::Sweep { scenario, vary, seeds, overrides, out, threads, cache, quiet, executor } => {
            let executor = executor.choice();
            size_pool(&executor);
            report(sweep(scenario, &vary, seeds, overrides, out, threads, &cache, quiet, &executor))
        }
        Command::Worker { dir } => report(ballast::executor::job::work(&dir)),
        Command::Cache { action } => report(cache(action)),
        Command::Bench { case, n, data, clumps, steps, threads, template } => {
            match bench(&case, n, data, clumps, steps, threads, &template) {
                Ok(line) => {
                    println!("{line}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e:#}");
                    ExitCode::from(2)
                }
            }
        }
    }
}

/// `ballast run`: the results as JSON and where they are.
fn run_scenario(args: RunArgs) -> anyhow::Result<String> {
    let checkpoint_every = args.checkpoint_every.as_deref().map(CheckpointEvery::parse).transpose()?;
    let loaded = scenario::load(&args.scenario, &args.overrides)?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&loaded.scenario.simulation.name));
    let options = RunOptions {
        out: out.clone(),
        overwrite: args.overwrite,
        threads: args.threads,
        resume: args.resume.clone(),
        checkpoint_at_step: args.checkpoint_at_step,
        checkpoint_every,
        stop_on_signal: true,
        progress: !args.quiet,
        print_warnings: true,
        records_only: false,
    };
    let outcome = run(&loaded, &options).map_err(|e| match e.downcast_ref::<Interrupted>() {
        Some(stopped) => {
            let hint = resume_command(&args, &out, &stopped.checkpoint);
            anyhow::anyhow!("{stopped}\nresume the run with:\n  {hint}")
        }
        None => e,
    })?;
    Ok(format!(
        "{}\nresults in {}",
        serde_json::to_string_pretty(&outcome.summary["results"]).unwrap_or_default(),
        outcome.out.display()
    ))
}

/// `ballast preview`: the same loader (and input errors) as `run`.
fn preview(scenario: &std::path::Path, overrides: &[String], out: Option<PathBuf>) -> anyhow::Result<String> {
    let loaded = scenario::load(scenario, overrides)?;
    let out = out.unwrap_or_else(|| ballast::preview::default_out(&loaded));
    ballast::preview::preview(&loaded, &ballast::preview::PreviewOptions { out })
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    scenario: PathBuf,
    vary: &[String],
    seeds: usize,
    overrides: Vec<String>,
    out: Option<PathBuf>,
    threads: usize,
    cache: &std::path::Path,
    quiet: bool,
    executor: &ballast::executor::ExecutorChoice,
) -> anyhow::Result<String> {
    use ballast::sweep::{Axis, SweepRequest};
    let axes = vary.iter().map(|v| Axis::parse(v)).collect::<Result<Vec<_>, _>>()?;
    let loaded = scenario::load(&scenario, &overrides)?;
    let out = out.unwrap_or_else(|| ballast::sweep::default_out(&loaded));
    let cache = ballast::cli::with_executor(&ballast::run_cache::RunCache::open(cache)?, executor)?;
    let request = SweepRequest { scenario, overrides, axes, seeds, out, threads, progress: !quiet };
    ballast::sweep::sweep(&request, &cache)
}

fn cache(action: CacheAction) -> anyhow::Result<String> {
    use ballast::run_cache_admin::{Prune, human_bytes, list_text, prune};
    match action {
        CacheAction::List { cache } => list_text(&cache),
        CacheAction::Prune { cache, older_than, all } => {
            let what = match older_than {
                _ if all => Prune::All,
                Some(age) => Prune::OlderThan(ballast::duration_arg::parse_duration("--older-than", &age)?),
                None => anyhow::bail!("give --older-than AGE or --all"),
            };
            let (count, bytes) = prune(&cache, what)?;
            Ok(format!("removed {count} folders ({}) from {}", human_bytes(bytes), cache.display()))
        }
    }
}

/// The `ballast run` command that continues an interrupted run in its folder.
fn resume_command(args: &RunArgs, out: &std::path::Path, checkpoint: &std::path::Path) -> String {
    let quote =
        |s: &str| if s.contains([' ', '"', '\'']) { format!("'{}'", s.replace('\'', "'\\''")) } else { s.to_string() };
    let mut words = vec!["ballast".to_string(), "run".into(), quote(&args.scenario.to_string_lossy())];
    for set in &args.overrides {
        words.extend(["--set".into(), quote(set)]);
    }
    words.extend(["--out".into(), quote(&out.to_string_lossy())]);
    if let Some(every) = &args.checkpoint_every {
        words.extend(["--checkpoint-every".into(), quote(every)]);
    }
    if args.threads > 0 {
        words.extend(["--threads".into(), args.threads.to_string()]);
    }
    words.extend(["--resume".into(), quote(&checkpoint.to_string_lossy())]);
    words.join(" ")
}

fn bench(
    case: &str,
    n: usize,
    data: Option<PathBuf>,
    clumps: usize,
    steps: Option<u64>,
    threads: usize,
    template: &std::path::Path,
) -> anyhow::Result<String> {
    use ballast::bench::{lattice, settle};
    match case {
        "settle" => {
            let packing = match data {
                Some(path) => lattice::read(&path)?,
                None => lattice::generate(n, 12345),
            };
            let side = packing.side;
            let world = settle::settle_world(&packing);
            Ok(settle::run("settle", world, steps.unwrap_or(20_000), threads, side)?.line())
        }
        "clump" => {
            let spheres = ballast::shape::read_clump_file(template)?;
            let side = 0.27 * (clumps as f64 / 200.0).sqrt();
            let world = settle::clump_world(&spheres, clumps, side, 0.6, 49979687)?;
            Ok(settle::run("clump", world, steps.unwrap_or(30_000), threads, side)?.line())
        }
        "seed004" => {
            let steps = steps.unwrap_or(10_000);
            let world = settle::seed004_world(7);
            let dt = world.dt;
            let result = settle::run("seed004", world, steps, threads, 1.0)?;
            let per_second = result.loop_seconds / (steps as f64 * dt);
            Ok(format!("{} wall_s_per_simulated_s={per_second:.1}", result.line()))
        }
        other => anyhow::bail!("unknown benchmark '{other}'; allowed: settle, clump, seed004"),
    }
}

/// Prints a command's outcome; input errors exit with 2, others with 1.
fn report(result: anyhow::Result<String>) -> ExitCode {
    match result {
        Ok(text) => {
            println!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            if is_input_error(&e) { ExitCode::from(2) } else { ExitCode::FAILURE }
        }
    }
}

/// Whether an `InputError` caused `e`, at any depth: one raised inside a
/// run (a rig refusing its specimen, say) arrives wrapped in the run's
/// context, and is still the user's to fix.
fn is_input_error(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| cause.is::<ballast::error::InputError>())
}
