//! Where the runs of a cache miss are made: in this process (the library's
//! default), in a pool of worker processes on this machine (`--jobs N`, the
//! command line's default), or as Slurm array tasks (`--executor slurm`).
//! Every executor makes the same run, bit for bit: a worker is this build
//! run on the same job (see [`job`]).

pub mod job;
pub mod local;
pub mod slurm;

use crate::run::{RunOptions, run};
use crate::scenario::LoadedScenario;
use std::path::Path;

/// Stack of an in-process run's own thread (the main thread's default).
const RUN_STACK: usize = 8 << 20;

#[derive(Debug, Default)]
pub enum Executor {
    /// On a thread of this process.
    #[default]
    InProcess,
    Local(local::ProcessPool),
    Slurm(slurm::Slurm),
}

impl Executor {
    /// Makes the run described by `job` (already written to `dir`) in `dir`.
    pub fn make(&self, dir: &Path, loaded: &LoadedScenario, job: &job::Job) -> anyhow::Result<()> {
        match self {
            Executor::InProcess => in_process(dir, loaded, job),
            Executor::Local(pool) => pool.make(dir),
            Executor::Slurm(slurm) => slurm.make(dir),
        }
    }

    /// Runs the executor could not make (a worker killed, a task cancelled
    /// or out of retries, a stop signal), as opposed to runs that failed on
    /// their own: a diagnosis or sweep that met one is incomplete.
    pub fn faults(&self) -> Vec<String> {
        let mut faults = match self {
            Executor::InProcess => Vec::new(),
            Executor::Local(pool) => pool.faults(),
            Executor::Slurm(slurm) => slurm.faults(),
        };
        if let Some(signal) = crate::replay::stop_signal::received() {
            faults.insert(0, format!("stopped by {signal}"));
        }
        faults
    }

    /// Fails where [`Executor::faults`] found any: the results would miss
    /// runs that were never made. The finished ones are in the cache.
    pub fn check_complete(&self) -> anyhow::Result<()> {
        let faults = self.faults();
        if let Some(first) = faults.first() {
            anyhow::bail!(
                "{} of the runs could not be made ({first}); the finished runs are in the cache: run the same command again to continue",
                faults.len()
            );
        }
        Ok(())
    }
}

fn in_process(dir: &Path, loaded: &LoadedScenario, job: &job::Job) -> anyhow::Result<()> {
    let options = RunOptions {
        out: dir.to_path_buf(),
        overwrite: true,
        threads: job.threads,
        resume: job.resume.clone(),
        records_only: true,
        ..Default::default()
    };
    // On a thread of its own: a rayon worker that waits for a run's own
    // pool steals other queued runs meanwhile, on the same stack, and
    // enough of them nested overflow it.
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("ballast-run".into())
            .stack_size(RUN_STACK)
            .spawn_scoped(scope, || run(loaded, &options))
            .map(|h| h.join().unwrap_or_else(|_| Err(anyhow::anyhow!("the run panicked"))))
    })
    .map_err(|e| anyhow::anyhow!("cannot start a run thread: {e}"))
    .and_then(|r| r)
    .map(|_| ())
}

/// The executor the command line asks for (`--executor`, `--jobs`, the
/// Slurm options), checked before anything runs.
#[derive(Debug, Clone, Default)]
pub struct ExecutorChoice {
    /// `local` or `slurm`.
    pub kind: String,
    /// Worker processes at once (local), or tasks under way at most (Slurm).
    pub jobs: Option<usize>,
    pub partition: Option<String>,
    pub time: Option<String>,
    pub account: Option<String>,
    pub slurm_config: Option<std::path::PathBuf>,
    pub retries: Option<usize>,
    /// Seconds between polls of Slurm.
    pub poll: Option<f64>,
    /// `--checkpoint-every` for the runs made by workers.
    pub checkpoint_every: Option<String>,
}

impl ExecutorChoice {
    /// The executor, its workers running `worker` (this `ballast`); Slurm's
    /// arrays live under `cache`.
    pub fn open(&self, worker: &Path, cache: &Path) -> anyhow::Result<std::sync::Arc<Executor>> {
        use crate::error::InputError;
        let flag = |flag: &str, value: &dyn std::fmt::Display, allowed: &str| {
            InputError::new("<command line>", flag, format!("'{value}' is not allowed; allowed: {allowed}"))
        };
        if let Some(every) = &self.checkpoint_every {
            crate::replay::CheckpointEvery::parse(every)?;
        }
        if self.jobs == Some(0) {
            return Err(flag("--jobs", &0, "1 or more").into());
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let executor = match self.kind.as_str() {
            "local" | "" => Executor::Local(local::ProcessPool::new(worker.to_path_buf(), self.jobs.unwrap_or(cores))),
            "slurm" => {
                let mut options = match &self.slurm_config {
                    Some(path) => slurm::SlurmOptions::read(path)?,
                    None => slurm::SlurmOptions::default(),
                };
                options.partition = self.partition.clone().or(options.partition);
                options.time = self.time.clone().or(options.time);
                options.account = self.account.clone().or(options.account);
                options.retries = self.retries.unwrap_or(options.retries);
                options.max_tasks = self.jobs.unwrap_or(options.max_tasks);
                if let Some(poll) = self.poll {
                    if !(poll.is_finite() && poll > 0.0) {
                        return Err(flag("--poll", &poll, "a positive number of seconds").into());
                    }
                    options.poll_seconds = poll;
                    options.gather_seconds = options.gather_seconds.min(poll.max(0.5));
                }
                Executor::Slurm(slurm::Slurm::new(options, worker.to_path_buf(), cache)?)
            }
            other => return Err(flag("--executor", &other, "local, slurm").into()),
        };
        Ok(std::sync::Arc::new(executor))
    }
}
