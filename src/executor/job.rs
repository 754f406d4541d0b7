//! One run as a worker process makes it: `job.json` in the run's folder
//! says what to run (the effective scenario, the specimen it continues, its
//! threads), and `ballast worker DIR` makes it there. A worker started again
//! in the same folder (a retried or requeued task) resumes from the run's
//! latest checkpoint rather than from the start.

use crate::replay::CheckpointEvery;
use crate::run::{Interrupted, LATEST_CHECKPOINT, RunOptions, run};
use crate::scenario;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What `job.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    /// The scenario file (the files it names are found beside it).
    pub scenario_path: PathBuf,
    /// The effective scenario (overrides applied).
    pub scenario_text: String,
    /// The specimen the run continues.
    pub resume: Option<PathBuf>,
    pub threads: usize,
    /// `--checkpoint-every` for the run (a step count or a wall time).
    pub checkpoint_every: Option<String>,
}

/// The job file in a run's folder.
pub const JOB_FILE: &str = "job.json";
/// What a worker that failed leaves: its error, first line `interrupted`
/// where a signal stopped it (it may be retried) and `error` where the run
/// itself failed (it would fail again: runs are deterministic).
pub const ERROR_FILE: &str = "worker_error.txt";
/// The worker's process id and, in a Slurm task, its job id (`4242 17`),
/// for whoever must find it (the tests kill and requeue it).
pub const PID_FILE: &str = "worker.pid";

impl Job {
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = dir.join(JOB_FILE);
        std::fs::write(&path, serde_json::to_string_pretty(self)?)
            .with_context(|| format!("writing {}", path.display()))
    }

    pub fn read(dir: &Path) -> anyhow::Result<Job> {
        let path = dir.join(JOB_FILE);
        let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not a ballast job file", path.display()))
    }
}

/// `ballast worker DIR`: makes the run of `DIR/job.json` in `DIR`, from its
/// latest checkpoint where an earlier attempt left one. A failure is also
/// written to [`ERROR_FILE`].
pub fn work(dir: &Path) -> anyhow::Result<String> {
    let _ = std::fs::remove_file(dir.join(ERROR_FILE));
    let slurm_job = std::env::var("SLURM_JOB_ID").unwrap_or_else(|_| "-".into());
    std::fs::write(dir.join(PID_FILE), format!("{} {slurm_job}\n", std::process::id()))
        .with_context(|| format!("{}: the run folder cannot be written", dir.display()))?;
    let outcome = (|| -> anyhow::Result<String> {
        let job = Job::read(dir)?;
        let loaded = scenario::parse(&job.scenario_text, &job.scenario_path, &[])?;
        let latest = dir.join(LATEST_CHECKPOINT);
        let from_checkpoint = latest.is_file();
        if from_checkpoint {
            eprintln!("resuming from {}", latest.display());
        }
        let options = RunOptions {
            out: dir.to_path_buf(),
            // An attempt without a checkpoint starts over: earlier rows go.
            overwrite: !from_checkpoint,
            threads: job.threads,
            resume: if from_checkpoint { Some(latest) } else { job.resume.clone() },
            checkpoint_every: job.checkpoint_every.as_deref().map(CheckpointEvery::parse).transpose()?,
            stop_on_signal: true,
            records_only: true,
            ..Default::default()
        };
        let outcome = run(&loaded, &options)?;
        Ok(format!("{} ({})", outcome.out.display(), outcome.summary["status"]))
    })();
    if let Err(e) = &outcome {
        let kind = if e.downcast_ref::<Interrupted>().is_some() { "interrupted" } else { "error" };
        let _ = std::fs::write(dir.join(ERROR_FILE), format!("{kind}\n{e:#}\n"));
    }
    outcome
}

/// The error a failed worker left in `dir`: (interrupted, message).
pub fn worker_error(dir: &Path) -> Option<(bool, String)> {
    let text = std::fs::read_to_string(dir.join(ERROR_FILE)).ok()?;
    let (kind, message) = text.split_once('\n').unwrap_or((text.as_str(), ""));
    Some((kind == "interrupted", message.trim().to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A worker re-reads the effective scenario it is given: reading it
    /// again must give the same text (the checkpoint and summary keep it).
    #[test]
    fn effective_scenario_reads_back_to_itself() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/push_test_quick.toml");
        let loaded = scenario::load(&path, &["rig.push_velocity=0.02".to_string()]).unwrap();
        let again = scenario::parse(&loaded.text, &path, &[]).unwrap();
        assert_eq!(again.text, loaded.text);
    }
}
