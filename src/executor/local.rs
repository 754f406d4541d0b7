//! The local executor: runs as worker processes on this machine, at most
//! `jobs` at once (`--jobs N`). Each worker is this executable again
//! (`ballast worker DIR`), so a run is made by the same build as in one
//! process, and bit for bit the same.

use super::job::worker_error;
use anyhow::bail;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Condvar, Mutex};

/// A pool of worker process slots.
#[derive(Debug)]
pub struct ProcessPool {
    /// The `ballast` executable the workers run.
    worker: PathBuf,
    jobs: usize,
    busy: Mutex<usize>,
    freed: Condvar,
    /// Workers that ended without their run's own error (killed, stopped
    /// by a signal), as opposed to runs that failed.
    faults: Mutex<Vec<String>>,
}

impl ProcessPool {
    pub fn new(worker: PathBuf, jobs: usize) -> ProcessPool {
        ProcessPool { worker, jobs: jobs.max(1), busy: Mutex::new(0), freed: Condvar::new(), faults: Mutex::default() }
    }

    pub fn faults(&self) -> Vec<String> {
        self.faults.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    pub fn jobs(&self) -> usize {
        self.jobs
    }

    /// Makes the run whose job file is in `dir`, in a worker process, once
    /// a slot is free.
    pub fn make(&self, dir: &Path) -> anyhow::Result<()> {
        {
            let mut busy = self.busy.lock().unwrap_or_else(|e| e.into_inner());
            while *busy >= self.jobs {
                busy = self.freed.wait(busy).unwrap_or_else(|e| e.into_inner());
            }
            *busy += 1;
        }
        let output = Command::new(&self.worker)
            .arg("worker")
            .arg(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .output();
        {
            *self.busy.lock().unwrap_or_else(|e| e.into_inner()) -= 1;
            self.freed.notify_one();
        }
        let output = output.map_err(|e| anyhow::anyhow!("{}: cannot start a worker: {e}", self.worker.display()))?;
        if output.status.success() {
            return Ok(());
        }
        match worker_error(dir) {
            Some((false, message)) => bail!("{message}"),
            other => {
                let message = match other {
                    Some((_, message)) => message,
                    None => format!(
                        "the worker for {} ended with {}: {}",
                        dir.display(),
                        output.status,
                        String::from_utf8_lossy(&output.stderr).trim()
                    ),
                };
                self.faults.lock().unwrap_or_else(|e| e.into_inner()).push(message.clone());
                bail!("{message}")
            }
        }
    }
}
