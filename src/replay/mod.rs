//! Deterministic replay: a hash of the full dynamic state, and checkpoints a
//! run can be resumed from bit for bit (written when asked, periodically,
//! and when a stop signal arrives).

pub mod checkpoint;
pub mod checkpoint_every;
pub mod state_hash;
pub mod stop_signal;

pub use checkpoint::{Checkpoint, CheckpointView, Schedule};
pub use checkpoint_every::CheckpointEvery;
pub use state_hash::{packing_hash, state_hash};

/// The packing hash of the world a checkpoint holds (see [`packing_hash`]):
/// two specimens are the same packing if and only if these agree.
pub fn checkpoint_packing_hash(path: &std::path::Path) -> anyhow::Result<String> {
    Ok(packing_hash(&Checkpoint::<crate::rig::Rig>::load(path)?.world))
}
