//! A cache of finished runs. A run is deterministic, so what makes it is
//! what it gives: the key is a content hash of the effective scenario (file
//! plus overrides), of every file the scenario names (clump templates, STL
//! meshes), of the specimen it continues, and of the build (the executable's
//! own bytes: the crate's version never changes, so it cannot tell builds
//! apart). A run whose key is present is read, not run again.
//!
//! A run is written to a temporary folder and renamed into place only once
//! it has finished, so an entry that exists is complete: a run killed while
//! it writes leaves a temporary folder, never an entry.

use crate::error::InputError;
use crate::executor::Executor;
use crate::executor::job::{ERROR_FILE, Job, PID_FILE};
use crate::run::LATEST_CHECKPOINT;
use crate::scenario::LoadedScenario;
use anyhow::{Context, bail};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// Runs through a cache folder; a miss is made by the executor.
#[derive(Debug, Clone)]
pub struct RunCache {
    dir: PathBuf,
    executor: Arc<Executor>,
    /// `--checkpoint-every` for the runs made (workers resume from it).
    checkpoint_every: Option<String>,
}

/// A finished run in the cache.
#[derive(Debug, Clone)]
pub struct CachedRun {
    /// Its folder: `series.csv`, `summary.json`, and `specimen.bin` where it
    /// prepared one.
    pub dir: PathBuf,
    /// Whether it was found rather than run.
    pub hit: bool,
}

impl RunCache {
    /// The cache in `dir`, created if missing; an error names a folder that
    /// cannot be written.
    pub fn open(dir: &Path) -> anyhow::Result<RunCache> {
        std::fs::create_dir_all(dir).map_err(|e| {
            InputError::new(
                dir,
                "--cache",
                format!("the run cache folder cannot be created: {e}; give a writable --cache"),
            )
        })?;
        let probe = dir.join(format!(".write-test-{}", std::process::id()));
        std::fs::write(&probe, b"").map_err(|e| {
            InputError::new(
                dir,
                "--cache",
                format!("the run cache folder cannot be written: {e}; give a writable --cache"),
            )
        })?;
        let _ = std::fs::remove_file(probe);
        Ok(RunCache { dir: dir.to_path_buf(), executor: Arc::new(Executor::InProcess), checkpoint_every: None })
    }

    /// The same cache, its misses made by `executor`, with periodic
    /// checkpoints where `checkpoint_every` is given.
    pub fn with_executor(self, executor: Arc<Executor>, checkpoint_every: Option<String>) -> RunCache {
        RunCache { executor, checkpoint_every, ..self }
    }

    pub fn executor(&self) -> &Executor {
        &self.executor
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The run of `loaded` (continuing `resume` where given), from the cache
    /// or run now with `threads` threads. Only a run whose rig finished its
    /// test enters the cache.
    pub fn run(&self, loaded: &LoadedScenario, resume: Option<&Path>, threads: usize) -> anyhow::Result<CachedRun> {
        let key = key(loaded, resume)?;
        let entry = self.dir.join(&key);
        if entry.join("summary.json").is_file() {
            return Ok(CachedRun { dir: entry, hit: true });
        }
        // One run of a key at a time in this process: diagnoses running side
        // by side (tests of one binary) would otherwise each make it.
        let _claim = Claim::take(&entry);
        if entry.join("summary.json").is_file() {
            return Ok(CachedRun { dir: entry, hit: true });
        }
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let temporary =
            self.dir.join(format!(".tmp-{key}-{}-{}", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed)));
        let job = Job {
            scenario_path: loaded.path.clone(),
            scenario_text: loaded.text.clone(),
            resume: resume.map(Path::to_path_buf),
            threads,
            checkpoint_every: self.checkpoint_every.clone(),
        };
        let made = job.write(&temporary).and_then(|()| self.executor.make(&temporary, loaded, &job));
        let status = std::fs::read_to_string(temporary.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|v| v["status"].clone());
        if made.is_err() || status.as_ref().is_none_or(|s| s != "test complete") {
            // What the failed run wrote stays for its diagnosis (a blow-up's
            // summary, the series up to it), the key's last failure only.
            let kept = self.dir.join(format!(".failed-{key}"));
            let _ = std::fs::remove_dir_all(&kept);
            let _ = std::fs::remove_file(temporary.join(PID_FILE));
            let place = match std::fs::rename(&temporary, &kept) {
                Ok(()) => kept.display().to_string(),
                Err(_) => {
                    let _ = std::fs::remove_dir_all(&temporary);
                    "nowhere (it could not be kept)".into()
                }
            };
            if let Err(e) = made {
                // An input error keeps its type (the exit code reads it) and names no folder.
                if e.chain().any(|cause| cause.is::<crate::error::InputError>()) {
                    return Err(e);
                }
                bail!("{}", format!("{e:#}").replace(&temporary.display().to_string(), &place));
            }
            bail!(
                "the rig did not finish ({}); raise simulation.duration; what it wrote is in {place}",
                status.unwrap_or_else(|| "no summary".into())
            );
        }
        // What only a run under way needs.
        for name in [LATEST_CHECKPOINT, PID_FILE, ERROR_FILE] {
            let _ = std::fs::remove_file(temporary.join(name));
        }
        // Another process may have finished the same run first: its entry
        // is the same run, bit for bit.
        if std::fs::rename(&temporary, &entry).is_err() {
            let _ = std::fs::remove_dir_all(&temporary);
            if !entry.join("summary.json").is_file() {
                bail!("{}: the finished run could not be moved into the cache", entry.display());
            }
        }
        Ok(CachedRun { dir: entry, hit: false })
    }
}

/// Runs of this process under way, by entry: a second request for one
/// waits for the first to finish and then finds it.
static RUNNING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
static FINISHED: std::sync::Condvar = std::sync::Condvar::new();

/// The claim on an entry while its run is made.
struct Claim(PathBuf);

impl Claim {
    fn take(entry: &Path) -> Claim {
        let mut running = RUNNING.lock().unwrap_or_else(|e| e.into_inner());
        while running.iter().any(|p| p == entry) {
            running = FINISHED.wait(running).unwrap_or_else(|e| e.into_inner());
        }
        running.push(entry.to_path_buf());
        Claim(entry.to_path_buf())
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        let mut running = RUNNING.lock().unwrap_or_else(|e| e.into_inner());
        running.retain(|p| *p != self.0);
        FINISHED.notify_all();
    }
}

/// The cache key of a run of `loaded` continuing `resume`.
pub fn key(loaded: &LoadedScenario, resume: Option<&Path>) -> anyhow::Result<String> {
    let mut h = blake3::Hasher::new();
    h.update(b"ballast run cache 1\0");
    h.update(build_id().as_bytes());
    // Parsed once for both: the scenario as it reads and the files it names.
    let table = loaded.text.parse::<toml::Table>().ok().map(toml::Value::Table);
    let files = referenced_files(loaded, table.as_ref());
    h.update(canonical_text(loaded, table).as_bytes());
    for file in files {
        let bytes = std::fs::read(&file).with_context(|| format!("reading {}", file.display()))?;
        h.update(blake3::hash(&bytes).as_bytes());
    }
    if let Some(specimen) = resume {
        let bytes = std::fs::read(specimen).with_context(|| format!("reading {}", specimen.display()))?;
        h.update(b"resume\0");
        h.update(blake3::hash(&bytes).as_bytes());
    }
    Ok(h.finalize().to_hex()[..32].to_string())
}

/// The effective scenario with every integer written as a float: the
/// scenario reads `100` and `100.0` alike, and a curve key set by
/// `--set rig.normal_stress_kpa=100` must find the run of the scenario's own
/// `normal_stress_kpa = 100.0` (with the text as written, every run of a
/// diagnosis was made twice).
fn canonical_text(loaded: &LoadedScenario, table: Option<toml::Value>) -> String {
    fn floats(value: &mut toml::Value) {
        match value {
            toml::Value::Integer(i) => *value = toml::Value::Float(*i as f64),
            toml::Value::Array(items) => items.iter_mut().for_each(floats),
            toml::Value::Table(table) => table.iter_mut().for_each(|(_, v)| floats(v)),
            _ => {}
        }
    }
    match table {
        Some(mut value) => {
            floats(&mut value);
            value.to_string()
        }
        None => loaded.text.clone(),
    }
}

/// The files a scenario names: every string value that resolves to a file
/// beside the scenario (templates, meshes, tables), whatever its key, so a
/// file a future key reads is covered too.
fn referenced_files(loaded: &LoadedScenario, table: Option<&toml::Value>) -> Vec<PathBuf> {
    fn walk(value: &toml::Value, loaded: &LoadedScenario, out: &mut Vec<PathBuf>) {
        match value {
            toml::Value::String(s) => {
                let path = loaded.resolve(Path::new(s));
                if !s.is_empty() && path.is_file() {
                    out.push(path);
                }
            }
            toml::Value::Array(items) => items.iter().for_each(|v| walk(v, loaded, out)),
            toml::Value::Table(table) => table.values().for_each(|v| walk(v, loaded, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Some(table) = table {
        walk(table, loaded, &mut out);
    }
    out.sort();
    out.dedup();
    out
}

/// The build: a hash of this executable's bytes, read once; or the value of
/// `BALLAST_BUILD_ID`, for whoever changes the diagnosis (not the physics)
/// and vouches that the runs of another build are the same.
fn build_id() -> &'static str {
    static ID: OnceLock<String> = OnceLock::new();
    ID.get_or_init(|| {
        if let Ok(id) = std::env::var("BALLAST_BUILD_ID") {
            return id;
        }
        std::env::current_exe()
            .and_then(std::fs::read)
            .map(|bytes| blake3::hash(&bytes).to_hex().to_string())
            .unwrap_or_else(|_| format!("unreadable executable, {}", std::process::id()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quick_box(overrides: &[&str]) -> LoadedScenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/direct_shear_quick.toml");
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        crate::scenario::load(&path, &overrides).unwrap()
    }

    /// A value written as an integer keys the same run as the float the
    /// scenario holds; another value keys another run.
    #[test]
    fn integer_and_float_spellings_key_one_run() {
        let as_written = key(&quick_box(&[]), None).unwrap();
        assert_eq!(key(&quick_box(&["rig.normal_stress_kpa=100"]), None).unwrap(), as_written);
        assert_ne!(key(&quick_box(&["rig.normal_stress_kpa=200"]), None).unwrap(), as_written);
    }
}
