//! How often a long run writes the checkpoint it can be resumed from after a
//! crash: every so much wall time (`10m`, `30s`, `2h`) or every so many
//! steps (`50000`). Wall time keeps the work lost to a kill bounded whatever
//! the run's speed; a step count makes the checkpoints fall on the same
//! steps every time (what the tests use).

use crate::error::InputError;
use std::time::Duration;

/// A checkpoint interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CheckpointEvery {
    Steps(u64),
    Wall(Duration),
}

impl CheckpointEvery {
    /// Parses `--checkpoint-every`'s value: a whole number of steps, or a
    /// positive number with the unit `s`, `m`, `h` or `d`.
    pub fn parse(text: &str) -> Result<CheckpointEvery, InputError> {
        let error = |why: &str| {
            InputError::new(
                "<command line>",
                "--checkpoint-every",
                format!("'{text}' {why}; allowed: a step count such as 50000, or a wall time such as 30s, 10m, 2h"),
            )
        };
        let text = text.trim();
        if let Ok(steps) = text.parse::<u64>() {
            return if steps == 0 { Err(error("is no interval")) } else { Ok(CheckpointEvery::Steps(steps)) };
        }
        crate::duration_arg::parse_duration("--checkpoint-every", text)
            .map(CheckpointEvery::Wall)
            .map_err(|_| error("is neither a step count nor a positive time with a unit"))
    }
}

impl std::fmt::Display for CheckpointEvery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CheckpointEvery::Steps(n) => write!(f, "{n}"),
            CheckpointEvery::Wall(d) => write!(f, "{}s", d.as_secs_f64()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_wall_times_parse_and_nonsense_is_named() {
        assert_eq!(CheckpointEvery::parse("50000").unwrap(), CheckpointEvery::Steps(50000));
        assert_eq!(CheckpointEvery::parse("10m").unwrap(), CheckpointEvery::Wall(Duration::from_secs(600)));
        assert_eq!(CheckpointEvery::parse("1.5h").unwrap(), CheckpointEvery::Wall(Duration::from_secs(5400)));
        assert_eq!(CheckpointEvery::parse("30s").unwrap(), CheckpointEvery::Wall(Duration::from_secs(30)));
        for bad in ["0", "-3m", "ten", "10y", "", "0s"] {
            let e = CheckpointEvery::parse(bad).unwrap_err().to_string();
            assert!(e.contains("--checkpoint-every") && e.contains(&format!("'{bad}'")), "{e}");
        }
    }
}
