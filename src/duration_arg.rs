//! Durations on the command line: a positive number with a unit, `30s`,
//! `10m`, `2h`, `7d` (`--checkpoint-every`, `--older-than`, `--time`).

use crate::error::InputError;
use std::time::Duration;

/// Parses `text`, the value of `flag`; the error names both and what is allowed.
pub fn parse_duration(flag: &str, text: &str) -> Result<Duration, InputError> {
    let error = |why: &str| {
        InputError::new(
            "<command line>",
            flag,
            format!("'{text}' {why}; allowed: a positive number with a unit s, m, h or d, such as 30s, 10m, 2h, 7d"),
        )
    };
    let trimmed = text.trim();
    let (number, seconds_per_unit) = match trimmed.char_indices().last() {
        Some((k, 's')) => (&trimmed[..k], 1.0),
        Some((k, 'm')) => (&trimmed[..k], 60.0),
        Some((k, 'h')) => (&trimmed[..k], 3600.0),
        Some((k, 'd')) => (&trimmed[..k], 86400.0),
        _ => return Err(error("has no unit")),
    };
    match number.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(Duration::from_secs_f64(x * seconds_per_unit)),
        _ => Err(error("is not a positive time")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_parse_and_nonsense_is_named() {
        assert_eq!(parse_duration("--x", "10m").unwrap(), Duration::from_secs(600));
        assert_eq!(parse_duration("--x", "1.5h").unwrap(), Duration::from_secs(5400));
        assert_eq!(parse_duration("--x", "7d").unwrap(), Duration::from_secs(7 * 86400));
        for bad in ["10", "-3m", "ten", "10y", "", "0s"] {
            let e = parse_duration("--x", bad).unwrap_err().to_string();
            assert!(e.contains("--x") && e.contains(&format!("'{bad}'")), "{e}");
        }
    }
}
