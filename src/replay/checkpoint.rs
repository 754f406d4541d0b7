//! Checkpoints: the whole world plus the rig's and the runner's state, in a
//! versioned binary file a user can keep. Resuming one continues the run bit
//! for bit.

use crate::world::World;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File signature and format version (5: the schedule counts the series
/// rows written, so a resumed run continues its series.csv exactly; the
/// world keeps its last contact results, which servos read; 6: the world
/// holds its membranes; 7: and a fill's layers still to fall in turn).
const MAGIC: &[u8; 12] = b"BALLASTCKPT\x07";

/// A checkpoint as read back.
#[derive(Deserialize)]
pub struct Checkpoint<R> {
    /// The effective scenario (overrides applied) the run was started with.
    pub scenario: String,
    pub world: World,
    /// The rig's own state (phase, controller integrators, recorded peaks).
    pub rig: R,
    pub schedule: Schedule,
}

/// A checkpoint of a running world, written without copying it (same
/// fields and order as `Checkpoint`, so the bytes read back into one).
#[derive(Serialize)]
pub struct CheckpointView<'a, R> {
    pub scenario: &'a str,
    pub world: &'a World,
    pub rig: &'a R,
    pub schedule: Schedule,
}

/// The runner's schedule: when the next sample and snapshot are due, and
/// how many rows series.csv held when the checkpoint was taken.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct Schedule {
    pub next_sample: f64,
    pub next_snapshot: f64,
    pub snapshots: u64,
    pub series_rows: u64,
}

impl<R: Serialize> CheckpointView<'_, R> {
    /// Writes atomically: a temporary file in the same folder, synced to
    /// disk, then a rename, so an interrupted write (a kill, a lost node)
    /// never replaces a good checkpoint with part of one.
    pub fn save(&self, path: &Path) -> anyhow::Result<()> {
        use std::io::Write;
        let mut bytes = MAGIC.to_vec();
        bytes.extend(postcard::to_stdvec(self)?);
        let tmp = path.with_extension("tmp");
        let write = || -> std::io::Result<()> {
            let mut file = std::fs::File::create(&tmp)?;
            file.write_all(&bytes)?;
            file.sync_all()
        };
        write().map_err(|e| anyhow::anyhow!("{}: cannot write the checkpoint: {e}", tmp.display()))?;
        std::fs::rename(&tmp, path)
            .map_err(|e| anyhow::anyhow!("{}: cannot move the checkpoint into place: {e}", path.display()))?;
        Ok(())
    }
}

impl<R: for<'de> Deserialize<'de>> Checkpoint<R> {
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let bytes =
            std::fs::read(path).map_err(|e| anyhow::anyhow!("{}: cannot read the checkpoint: {e}", path.display()))?;
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            anyhow::bail!(
                "{}: not a ballast checkpoint of this version (the file does not start with its signature)",
                path.display()
            );
        }
        let mut checkpoint: Self = postcard::from_bytes(&bytes[MAGIC.len()..]).map_err(|e| {
            anyhow::anyhow!("{}: the checkpoint is damaged or from another version: {e}", path.display())
        })?;
        checkpoint.world.restore_after_load();
        Ok(checkpoint)
    }
}
