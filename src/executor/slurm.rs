//! The Slurm executor (`--executor slurm`): the runs a diagnosis or sweep
//! asks for together (one wave of a round: its specimen seeds, its trials)
//! go to Slurm as one `sbatch --array` job, one task per run, each working
//! in its run's folder under the cache (which must be on a file system the
//! nodes share). Progress comes from `squeue`, final states from `sacct`
//! (or `scontrol` where accounting is off), and each run is handed back as
//! its task finishes.
//!
//! A task that ends FAILED, TIMEOUT, NODE_FAIL, PREEMPTED, BOOT_FAIL or
//! OUT_OF_MEMORY is submitted again, up to `retries` times, and resumes from
//! its run's latest checkpoint; one whose run itself failed (an input
//! error, a blow-up) is not, since it would fail again; one the user
//! cancelled is not. SIGINT or SIGTERM to this process cancels its arrays
//! (`scancel`).

use super::job::{PID_FILE, worker_error};
use crate::error::InputError;
use crate::replay::stop_signal;
use anyhow::{Context, bail};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// How tasks are submitted: the command line's options, or a config file
/// (TOML, the same names) that they override.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmOptions {
    #[serde(default)]
    pub partition: Option<String>,
    /// Per task, in sbatch's `--time` format (`30:00`, `2:00:00`).
    #[serde(default)]
    pub time: Option<String>,
    #[serde(default)]
    pub account: Option<String>,
    /// Further sbatch options, one per element (`--qos=normal`).
    #[serde(default)]
    pub sbatch_args: Vec<String>,
    /// Submissions of a task after its first that ended in a fault.
    #[serde(default = "default_retries")]
    pub retries: usize,
    /// Seconds between polls of squeue.
    #[serde(default = "default_poll")]
    pub poll_seconds: f64,
    /// Seconds without a new request after which the requests waiting are
    /// submitted as one array.
    #[serde(default = "default_gather")]
    pub gather_seconds: f64,
    /// Tasks under way at most (the rest wait for a later array).
    #[serde(default = "default_max_tasks")]
    pub max_tasks: usize,
}

fn default_retries() -> usize {
    3
}
fn default_poll() -> f64 {
    10.0
}
fn default_gather() -> f64 {
    2.0
}
fn default_max_tasks() -> usize {
    256
}

impl Default for SlurmOptions {
    fn default() -> Self {
        SlurmOptions {
            partition: None,
            time: None,
            account: None,
            sbatch_args: Vec::new(),
            retries: default_retries(),
            poll_seconds: default_poll(),
            gather_seconds: default_gather(),
            max_tasks: default_max_tasks(),
        }
    }
}

impl SlurmOptions {
    /// Reads a `--slurm-config` file; an unknown key or bad value is named.
    pub fn read(path: &Path) -> anyhow::Result<SlurmOptions> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(path, "", format!("cannot read the Slurm config: {e}")))?;
        let options: SlurmOptions = toml::from_str(&text).map_err(|e| {
            InputError::new(
                path,
                "",
                format!(
                    "{}; allowed keys: partition, time, account, sbatch_args, retries, poll_seconds, gather_seconds, max_tasks",
                    e.message().trim()
                ),
            )
        })?;
        Ok(options)
    }
}

/// One run waiting for, or under, a task.
struct Request {
    dir: PathBuf,
    result: Mutex<Option<anyhow::Result<()>>>,
    done: Condvar,
}

/// Submits runs as Slurm array tasks.
pub struct Slurm {
    options: SlurmOptions,
    /// The `ballast` executable the tasks run (on a shared file system).
    worker: PathBuf,
    /// Where each array keeps its task list, script and task logs.
    arrays: PathBuf,
    waiting: Arc<(Mutex<Vec<Arc<Request>>>, Condvar)>,
    /// Arrays under way, for scancel on a stop signal.
    active: Arc<Mutex<Vec<String>>>,
    started: std::sync::Once,
    /// Runs that Slurm could not make (cancelled, out of retries, refused
    /// by sbatch, stopped by a signal), as opposed to runs that failed.
    faults: Arc<Mutex<Vec<String>>>,
    /// Arrays submitted (they name their folders).
    submitted: Arc<std::sync::atomic::AtomicUsize>,
}

impl std::fmt::Debug for Slurm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Slurm").field("options", &self.options).field("worker", &self.worker).finish()
    }
}

impl Slurm {
    /// A Slurm executor whose arrays live under `cache/.slurm`. Refuses at
    /// once where `sbatch` is not on the PATH.
    pub fn new(options: SlurmOptions, worker: PathBuf, cache: &Path) -> anyhow::Result<Slurm> {
        for tool in ["sbatch", "squeue", "scancel"] {
            if find_on_path(tool).is_none() {
                return Err(InputError::new(
                    "<command line>",
                    "--executor slurm",
                    format!(
                        "'{tool}' is not on the PATH ({}): the Slurm executor needs Slurm's commands (sbatch, squeue, scancel, sacct or scontrol); load Slurm's module, or use --executor local",
                        std::env::var("PATH").unwrap_or_default()
                    ),
                )
                .into());
            }
        }
        stop_signal::install();
        Ok(Slurm {
            options,
            worker,
            arrays: cache.join(".slurm"),
            waiting: Arc::new((Mutex::new(Vec::new()), Condvar::new())),
            active: Arc::new(Mutex::new(Vec::new())),
            started: std::sync::Once::new(),
            faults: Arc::default(),
            submitted: Arc::default(),
        })
    }

    /// What Slurm could not make so far.
    pub fn faults(&self) -> Vec<String> {
        self.faults.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    pub fn max_tasks(&self) -> usize {
        self.options.max_tasks
    }

    /// Makes the run whose job file is in `dir` as an array task: waits
    /// until its array's task has finished (retried as needed).
    pub fn make(&self, dir: &Path) -> anyhow::Result<()> {
        if let Some(signal) = stop_signal::received() {
            bail!("stopped by {signal}: no more Slurm tasks are submitted");
        }
        self.started.call_once(|| self.start_dispatcher());
        let request = Arc::new(Request { dir: dir.to_path_buf(), result: Mutex::new(None), done: Condvar::new() });
        {
            let (waiting, arrived) = &*self.waiting;
            waiting.lock().unwrap_or_else(|e| e.into_inner()).push(request.clone());
            arrived.notify_all();
        }
        let mut result = request.result.lock().unwrap_or_else(|e| e.into_inner());
        while result.is_none() {
            result = request.done.wait(result).unwrap_or_else(|e| e.into_inner());
        }
        result.take().expect("a result was set")
    }

    /// The thread that gathers requests into arrays: once requests wait
    /// and none has arrived for `gather_seconds`, they go as one array (at
    /// most `max_tasks`), watched by a thread of its own.
    fn start_dispatcher(&self) {
        let waiting = self.waiting.clone();
        let submitter = Submitter {
            options: self.options.clone(),
            worker: self.worker.clone(),
            arrays: self.arrays.clone(),
            active: self.active.clone(),
            faults: self.faults.clone(),
            submitted: self.submitted.clone(),
        };
        let gather = Duration::from_secs_f64(self.options.gather_seconds);
        std::thread::spawn(move || {
            let (queue, arrived) = &*waiting;
            loop {
                let mut pending = queue.lock().unwrap_or_else(|e| e.into_inner());
                while pending.is_empty() {
                    pending = arrived.wait(pending).unwrap_or_else(|e| e.into_inner());
                }
                // Let the rest of this wave arrive.
                loop {
                    let count = pending.len();
                    let (p, _) = arrived.wait_timeout(pending, gather).unwrap_or_else(|e| e.into_inner());
                    pending = p;
                    if pending.len() == count {
                        break;
                    }
                }
                let take = pending.len().min(submitter.options.max_tasks.max(1));
                let batch: Vec<Arc<Request>> = pending.drain(..take).collect();
                drop(pending);
                let submitter = submitter.clone();
                std::thread::spawn(move || submitter.run_array(batch));
            }
        });
    }
}

/// What an array's thread needs.
#[derive(Clone)]
struct Submitter {
    options: SlurmOptions,
    worker: PathBuf,
    arrays: PathBuf,
    active: Arc<Mutex<Vec<String>>>,
    faults: Arc<Mutex<Vec<String>>>,
    submitted: Arc<std::sync::atomic::AtomicUsize>,
}

/// A task's state as Slurm reports it.
#[derive(Debug, Clone, PartialEq)]
enum TaskState {
    Live(String),
    Ended(String),
}

/// States after which a task is submitted again.
const RETRIED_STATES: [&str; 6] = ["FAILED", "TIMEOUT", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL", "OUT_OF_MEMORY"];

impl Submitter {
    /// Submits `batch` and hands each request its result as its task ends.
    fn run_array(&self, batch: Vec<Arc<Request>>) {
        let mut tasks: Vec<(Arc<Request>, usize)> = batch.into_iter().map(|r| (r, 0)).collect();
        while !tasks.is_empty() {
            let dirs: Vec<PathBuf> = tasks.iter().map(|(r, _)| r.dir.clone()).collect();
            let outcomes = match self.submit_and_watch(&dirs) {
                Ok(outcomes) => outcomes,
                Err(e) => {
                    // Each run gets the error; an input error stays one (exit 2).
                    let input = e.downcast_ref::<InputError>().cloned();
                    let message = format!("{e:#}");
                    self.fault(&message);
                    for (request, _) in tasks {
                        let error =
                            input.clone().map(anyhow::Error::from).unwrap_or_else(|| anyhow::anyhow!("{message}"));
                        deliver(&request, Err(error));
                    }
                    return;
                }
            };
            let mut again = Vec::new();
            for ((request, attempts), outcome) in tasks.into_iter().zip(outcomes) {
                match outcome {
                    Outcome::Done => deliver(&request, Ok(())),
                    Outcome::Fault(state) if attempts < self.options.retries => {
                        eprintln!(
                            "slurm: the task for {} ended {state}; submitting it again ({} of {} retries), from its checkpoint",
                            request.dir.display(),
                            attempts + 1,
                            self.options.retries
                        );
                        again.push((request, attempts + 1));
                    }
                    Outcome::Fault(state) => {
                        let message = format!(
                            "the Slurm task for {} ended {state} after {attempts} retries",
                            request.dir.display()
                        );
                        self.fault(&message);
                        deliver(&request, Err(anyhow::anyhow!("{message}")));
                    }
                    Outcome::Cancelled(message) => {
                        self.fault(&message);
                        deliver(&request, Err(anyhow::anyhow!("{message}")));
                    }
                    Outcome::Failed(message) => deliver(&request, Err(anyhow::anyhow!("{message}"))),
                }
            }
            tasks = again;
        }
    }

    fn fault(&self, message: &str) {
        self.faults.lock().unwrap_or_else(|e| e.into_inner()).push(message.to_string());
    }

    /// One array of `dirs`: submitted, watched until every task has ended.
    fn submit_and_watch(&self, dirs: &[PathBuf]) -> anyhow::Result<Vec<Outcome>> {
        let job = self.submit(dirs)?;
        self.active.lock().unwrap_or_else(|e| e.into_inner()).push(job.clone());
        let result = self.watch(&job, dirs);
        self.active.lock().unwrap_or_else(|e| e.into_inner()).retain(|j| *j != job);
        result
    }

    fn submit(&self, dirs: &[PathBuf]) -> anyhow::Result<String> {
        let n = self.submitted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let folder = self.arrays.join(format!("array-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
        let list: Vec<String> = dirs.iter().map(|d| absolute(d).display().to_string()).collect();
        std::fs::write(folder.join("tasks.txt"), list.join("\n") + "\n")?;
        // The task replaces the shell with the worker: a kill of the task's
        // process is a kill of the run (FAILED, as on a lost node).
        let script = format!(
            "#!/bin/sh\ndir=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" '{}')\nexec '{}' worker \"$dir\"\n",
            absolute(&folder.join("tasks.txt")).display(),
            absolute(&self.worker).display()
        );
        std::fs::write(folder.join("task.sh"), script)?;
        let o = &self.options;
        let mut command = Command::new("sbatch");
        command.arg("--parsable").arg(format!("--array=0-{}", dirs.len() - 1)).arg("--job-name=ballast");
        command.arg(format!("--output={}/task-%a.log", absolute(&folder).display()));
        command.arg("--ntasks=1").arg("--cpus-per-task=1");
        for (flag, value) in [("--partition", &o.partition), ("--time", &o.time), ("--account", &o.account)] {
            if let Some(value) = value {
                command.arg(format!("{flag}={value}"));
            }
        }
        command.args(&o.sbatch_args).arg(folder.join("task.sh"));
        let output = command.output().context("starting sbatch")?;
        if !output.status.success() {
            let stderr = String::from_utf8_lossy(&output.stderr).trim().to_string();
            let setting = if stderr.to_lowercase().contains("partition") {
                format!("--partition '{}'", o.partition.as_deref().unwrap_or("(default)"))
            } else if stderr.to_lowercase().contains("account") {
                format!("--account '{}'", o.account.as_deref().unwrap_or("(default)"))
            } else if stderr.to_lowercase().contains("time limit") {
                format!("--time '{}'", o.time.as_deref().unwrap_or("(default)"))
            } else {
                "--executor slurm".to_string()
            };
            return Err(
                InputError::new("<command line>", setting, format!("sbatch refused the array: {stderr}")).into()
            );
        }
        let stdout = String::from_utf8_lossy(&output.stdout);
        let job = stdout.trim().split(';').next().unwrap_or("").to_string();
        if job.is_empty() {
            bail!("sbatch gave no job id: {}", stdout.trim());
        }
        eprintln!("slurm: array {job} of {} tasks ({})", dirs.len(), folder.display());
        Ok(job)
    }

    /// Polls until every task of `job` has ended; cancels the array on a
    /// stop signal.
    fn watch(&self, job: &str, dirs: &[PathBuf]) -> anyhow::Result<Vec<Outcome>> {
        let poll = Duration::from_secs_f64(self.options.poll_seconds);
        let mut ended: BTreeMap<usize, String> = BTreeMap::new();
        let start = Instant::now();
        loop {
            if let Some(signal) = stop_signal::received() {
                let jobs = self.active.lock().unwrap_or_else(|e| e.into_inner()).clone();
                let _ = Command::new("scancel").args(&jobs).status();
                let message = format!("stopped by {signal}: cancelled the Slurm arrays {}", jobs.join(", "));
                eprintln!("slurm: {message}");
                bail!("{message}");
            }
            let states = task_states(job, dirs.len())?;
            for (task, state) in states {
                if let TaskState::Ended(s) = state {
                    ended.entry(task).or_insert(s);
                }
            }
            if ended.len() == dirs.len() {
                break;
            }
            if start.elapsed() < 10 * poll {
                std::thread::sleep(poll.min(Duration::from_millis(500)).max(poll / 4));
            } else {
                std::thread::sleep(poll);
            }
        }
        Ok(dirs.iter().enumerate().map(|(k, dir)| outcome(dir, &ended[&k])).collect())
    }
}

/// How a task ended, for its run.
enum Outcome {
    Done,
    /// A fault of the task (the node, the limits, a kill): retried.
    Fault(String),
    /// The user cancelled it: not retried.
    Cancelled(String),
    /// The run itself failed: not retried (it would fail again).
    Failed(String),
}

fn outcome(dir: &Path, state: &str) -> Outcome {
    let error = worker_error(dir);
    if dir.join("summary.json").is_file() && error.is_none() {
        return Outcome::Done;
    }
    let state = state.split_whitespace().next().unwrap_or(state).to_string();
    if state.starts_with("CANCELLED") {
        return Outcome::Failed(format!(
            "the Slurm task for {} was cancelled (by the user): not retried",
            dir.display()
        ));
    }
    match error {
        // A signal (Slurm's at the time limit or a pre-emption) stopped it
        // at a checkpoint: a fault.
        Some((true, _)) => Outcome::Fault(state),
        Some((false, message)) => Outcome::Failed(message),
        None if RETRIED_STATES.contains(&state.as_str()) => Outcome::Fault(state),
        None => Outcome::Cancelled(format!(
            "the Slurm task for {} ended {state} without a result (see {} and the task log)",
            dir.display(),
            dir.join(PID_FILE).display()
        )),
    }
}

/// Every task's state: live ones from squeue, ended ones from sacct, or
/// scontrol where Slurm keeps no accounting.
fn task_states(job: &str, tasks: usize) -> anyhow::Result<BTreeMap<usize, TaskState>> {
    let mut states = BTreeMap::new();
    let output =
        Command::new("squeue").args(["-h", "-r", "-j", job, "-o", "%K %T"]).output().context("running squeue")?;
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        if let Some((task, state)) = line.trim().split_once(' ')
            && let Ok(task) = task.parse::<usize>()
        {
            states.insert(task, TaskState::Live(state.to_string()));
        }
    }
    if states.len() == tasks {
        return Ok(states);
    }
    let ended = ended_by_sacct(job).filter(|m| !m.is_empty()).unwrap_or_else(|| ended_by_scontrol(job));
    for task in 0..tasks {
        if states.contains_key(&task) {
            continue;
        }
        if let Some(state) = ended.get(&task) {
            let live = ["PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "REQUEUED", "RESIZING", "SUSPENDED"];
            if live.iter().any(|l| state.starts_with(l)) {
                states.insert(task, TaskState::Live(state.clone()));
            } else {
                states.insert(task, TaskState::Ended(state.clone()));
            }
        }
    }
    Ok(states)
}

fn ended_by_sacct(job: &str) -> Option<BTreeMap<usize, String>> {
    let output = Command::new("sacct").args(["-n", "-P", "-X", "-j", job, "-o", "JobID,State"]).output().ok()?;
    if !output.status.success() {
        return None;
    }
    let mut states = BTreeMap::new();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let Some((id, state)) = line.split_once('|') else { continue };
        if let Some(task) = id.split_once('_').and_then(|(_, t)| t.parse::<usize>().ok()) {
            states.insert(task, state.to_string());
        }
    }
    Some(states)
}

fn ended_by_scontrol(job: &str) -> BTreeMap<usize, String> {
    let mut states = BTreeMap::new();
    let Ok(output) = Command::new("scontrol").args(["show", "job", "-o", job]).output() else {
        return states;
    };
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let field = |name: &str| line.split_whitespace().find_map(|w| w.strip_prefix(name).map(String::from));
        if let (Some(task), Some(state)) = (field("ArrayTaskId="), field("JobState="))
            && let Ok(task) = task.parse::<usize>()
        {
            states.insert(task, state);
        }
    }
    states
}

fn deliver(request: &Request, result: anyhow::Result<()>) {
    *request.result.lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
    request.done.notify_all();
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Where `tool` is on the PATH.
pub fn find_on_path(tool: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| std::env::split_paths(&paths).map(|p| p.join(tool)).find(|p| p.is_file()))
}
