//! Looking after the run cache: `ballast cache list` (its entries, their
//! sizes, the total) and `ballast cache prune` (entries older than a time,
//! or all). Temporary folders (`.tmp-*`) are runs under way, or runs killed
//! while they wrote, and `.failed-*` what the last failed run of a key
//! wrote: listed apart, never counted as entries.

use crate::error::InputError;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

/// One folder of the cache.
#[derive(Debug, Clone)]
pub struct CacheItem {
    pub path: PathBuf,
    /// The cache key (the folder's name), or the temporary folder's name.
    pub name: String,
    /// The scenario's name, from summary.json.
    pub scenario: String,
    pub bytes: u64,
    /// When it was last written.
    pub modified: SystemTime,
    /// A finished run (an entry), not a temporary folder.
    pub finished: bool,
}

/// Every entry and temporary folder of the cache at `dir`, oldest first.
pub fn list(dir: &Path) -> anyhow::Result<Vec<CacheItem>> {
    let read = std::fs::read_dir(dir)
        .map_err(|e| InputError::new(dir, "--cache", format!("the run cache folder cannot be read: {e}")))?;
    let mut items = Vec::new();
    for entry in read {
        let entry = entry?;
        let path = entry.path();
        if !entry.file_type()?.is_dir() {
            continue;
        }
        let name = entry.file_name().to_string_lossy().to_string();
        let finished = !name.starts_with('.') && path.join("summary.json").is_file();
        let scenario = std::fs::read_to_string(path.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["scenario"].as_str().map(String::from))
            .unwrap_or_default();
        let modified = entry.metadata()?.modified()?;
        items.push(CacheItem { bytes: size(&path), path, name, scenario, modified, finished });
    }
    items.sort_by(|a, b| a.modified.cmp(&b.modified).then_with(|| a.name.cmp(&b.name)));
    Ok(items)
}

/// Bytes of the files under `path`.
fn size(path: &Path) -> u64 {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => std::fs::read_dir(path)
            .map(|entries| entries.filter_map(Result::ok).map(|e| size(&e.path())).sum())
            .unwrap_or(0),
        Ok(m) => m.len(),
        Err(_) => 0,
    }
}

/// `ballast cache list`: one line per entry, then the totals.
pub fn list_text(dir: &Path) -> anyhow::Result<String> {
    let items = list(dir)?;
    let now = SystemTime::now();
    let mut text = format!("{:<34} {:>10} {:>8}  scenario\n", "entry", "size", "age");
    for item in &items {
        let age = now.duration_since(item.modified).unwrap_or_default();
        let name = match (item.finished, item.name.starts_with(".failed-")) {
            (true, _) => item.name.clone(),
            (false, true) => format!("{} (failed)", item.name),
            (false, false) => format!("{} (unfinished)", item.name),
        };
        text.push_str(&format!(
            "{name:<34} {:>10} {:>8}  {}\n",
            human_bytes(item.bytes),
            human_age(age),
            item.scenario
        ));
    }
    let (finished, unfinished): (Vec<&CacheItem>, Vec<&CacheItem>) = items.iter().partition(|i| i.finished);
    let total = |v: &[&CacheItem]| v.iter().map(|i| i.bytes).sum::<u64>();
    text.push_str(&format!(
        "{} entries, {} in {}; {} unfinished or failed folders, {}",
        finished.len(),
        human_bytes(total(&finished)),
        dir.display(),
        unfinished.len(),
        human_bytes(total(&unfinished))
    ));
    Ok(text)
}

/// What `prune` removes.
#[derive(Debug, Clone, Copy)]
pub enum Prune {
    /// Everything last written longer ago than this.
    OlderThan(Duration),
    All,
}

/// Removes the cache folders `what` selects; returns how many and their bytes.
pub fn prune(dir: &Path, what: Prune) -> anyhow::Result<(usize, u64)> {
    let now = SystemTime::now();
    let (mut count, mut bytes) = (0, 0);
    for item in list(dir)? {
        let old = match what {
            Prune::All => true,
            Prune::OlderThan(limit) => now.duration_since(item.modified).unwrap_or_default() > limit,
        };
        if old {
            std::fs::remove_dir_all(&item.path)
                .map_err(|e| anyhow::anyhow!("{}: cannot be removed: {e}", item.path.display()))?;
            count += 1;
            bytes += item.bytes;
        }
    }
    Ok((count, bytes))
}

pub fn human_bytes(bytes: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < units.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 { format!("{bytes} B") } else { format!("{value:.1} {}", units[unit]) }
}

fn human_age(age: Duration) -> String {
    let s = age.as_secs();
    match s {
        0..=119 => format!("{s}s"),
        120..=7199 => format!("{}m", s / 60),
        7200..=172_799 => format!("{}h", s / 3600),
        _ => format!("{}d", s / 86400),
    }
}
