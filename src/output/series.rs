//! Time series of named channels as CSV: one column per channel (unit in the
//! column name), one row per output instant. Written row by row during a run,
//! read back for plots and for comparison with measured data.

use super::channel::Channel;
use crate::error::{InputError, InputResult};
use crate::math::Real;
use std::fs::File;
use std::io;
use std::path::Path;

/// Writes a series while the run goes on.
pub struct SeriesWriter {
    csv: csv::Writer<File>,
    width: usize,
}

impl SeriesWriter {
    /// Creates (truncates) `path` and writes the header of `channels`.
    pub fn create(path: impl AsRef<Path>, channels: impl AsRef<[Channel]>) -> io::Result<Self> {
        let columns: Vec<String> = channels.as_ref().iter().map(Channel::column).collect();
        if let Some(k) = (1..columns.len()).find(|&k| columns[..k].contains(&columns[k])) {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("column '{}' is given twice", columns[k])));
        }
        let mut csv = csv::Writer::from_writer(File::create(path)?);
        csv.write_record(&columns)?;
        csv.flush()?;
        Ok(SeriesWriter { csv, width: columns.len() })
    }

    /// Continues the series at `path` after its first `rows` rows (a run
    /// resumed from a checkpoint taken then): later rows, which the
    /// interrupted run wrote after its checkpoint, are cut off, so the rows
    /// the resumed run appends are neither doubled nor missing. The header
    /// must be `channels`'.
    pub fn resume(path: impl AsRef<Path>, channels: impl AsRef<[Channel]>, rows: u64) -> io::Result<Self> {
        let path = path.as_ref();
        let columns: Vec<String> = channels.as_ref().iter().map(Channel::column).collect();
        let bytes = std::fs::read(path)?;
        let invalid = |why: String| io::Error::new(io::ErrorKind::InvalidData, format!("{}: {why}", path.display()));
        // Byte offsets just past each line end: the header's, then each row's.
        let ends: Vec<usize> = bytes.iter().enumerate().filter(|(_, b)| **b == b'\n').map(|(k, _)| k + 1).collect();
        let header_end = *ends.first().ok_or_else(|| invalid("has no header line".into()))?;
        let header = String::from_utf8_lossy(&bytes[..header_end]);
        if header.trim_end() != columns.join(",") {
            return Err(invalid(format!(
                "its columns ({}) are not this run's ({}): resume into another --out",
                header.trim_end(),
                columns.join(",")
            )));
        }
        let Some(&keep) = ends.get(rows as usize) else {
            return Err(invalid(format!(
                "holds {} complete rows, but the checkpoint was taken after row {rows}: resume into another --out",
                ends.len() - 1
            )));
        };
        let file = std::fs::OpenOptions::new().write(true).open(path)?;
        file.set_len(keep as u64)?;
        drop(file);
        let file = std::fs::OpenOptions::new().append(true).open(path)?;
        Ok(SeriesWriter { csv: csv::WriterBuilder::new().has_headers(false).from_writer(file), width: columns.len() })
    }

    /// Appends one row, one value per channel. Every row reaches the file
    /// before this returns, so a run that crashes or blows up keeps all rows
    /// written until then (the process's buffers die with it; the OS's do not).
    pub fn write_row(&mut self, row: &[Real]) -> io::Result<()> {
        if row.len() != self.width {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("row of {} values for a series of {} channels", row.len(), self.width),
            ));
        }
        self.csv.write_record(row.iter().map(|&x| format_value(x)))?;
        self.csv.flush()
    }
}

/// Shortest text that parses back to the same f64 (Rust's `Display` and
/// `LowerExp` both round-trip); exponent form outside [1e-4, 1e15), where
/// plain digits would be long runs of zeros.
fn format_value(x: Real) -> String {
    let magnitude = x.abs();
    if magnitude == 0.0 || (1e-4..1e15).contains(&magnitude) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A series read back: channels and one column of values per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    channels: Vec<Channel>,
    columns: Vec<Vec<Real>>,
}

impl Series {
    /// Reads a CSV of numeric columns with a header of column names (units
    /// as suffixes, see [`Channel::parse_column`]). Spaces and double quotes
    /// around fields are ignored, and so are blank lines and lines starting
    /// with `#` (comments). Every value must be a finite number and every row
    /// as wide as the header.
    pub fn read(path: impl AsRef<Path>) -> InputResult<Series> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| InputError::new(path, "", format!("cannot read: {e}")))?;
        // Lines are parsed here rather than by the csv crate, whose record
        // positions do not count skipped blank and comment lines.
        let mut lines = text
            .trim_start_matches('\u{feff}')
            .lines()
            .enumerate()
            .map(|(k, line)| (k as u64 + 1, line.trim()))
            .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            return Err(InputError::new(
                path,
                "line 1",
                "the file is empty: expected a header line of column names such as 'time_s,force_N'",
            ));
        };
        let columns: Vec<&str> = fields(header).collect();
        let channels = parse_header(path, header_line, &columns)?;
        let mut values = vec![Vec::new(); columns.len()];
        for (line, row) in lines {
            let row: Vec<&str> = fields(row).collect();
            if row.len() != columns.len() {
                return Err(InputError::new(path, format!("line {line}"), width_message(&row, &columns, header_line)));
            }
            for ((text, column), out) in row.iter().zip(&columns).zip(&mut values) {
                out.push(parse_value(text).ok_or_else(|| {
                    InputError::new(
                        path,
                        format!("line {line}, column '{column}'"),
                        format!("value '{text}' is not a finite number"),
                    )
                })?);
            }
        }
        Ok(Series { channels, columns: values })
    }

    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Values of the column named `column` in full (`shear_stress_kPa`).
    pub fn column(&self, column: &str) -> Option<&[Real]> {
        self.channels.iter().position(|c| c.column() == column).map(|k| self.columns[k].as_slice())
    }

    /// The channel called `name` whatever its unit (`shear_stress`), with its
    /// values: measured data may be in other units than the run's.
    pub fn channel(&self, name: &str) -> Option<(&Channel, &[Real])> {
        self.channels.iter().position(|c| c.name == name).map(|k| (&self.channels[k], self.columns[k].as_slice()))
    }
}

/// Channels of the header; a channel may appear once only (in one unit), so
/// that [`Series::channel`] is unambiguous.
fn parse_header(path: &Path, line: u64, columns: &[&str]) -> InputResult<Vec<Channel>> {
    let mut channels: Vec<Channel> = Vec::with_capacity(columns.len());
    for (k, column) in columns.iter().enumerate() {
        let location = format!("line {line}, column {} '{column}'", k + 1);
        if column.is_empty() {
            return Err(InputError::new(path, location, "the column has no name"));
        }
        let channel = Channel::parse_column(column);
        if let Some(first) = channels.iter().position(|c| c.name == channel.name) {
            let message = if columns[first] == *column {
                format!("duplicate column: also column {}", first + 1)
            } else {
                format!("duplicate channel '{}': also column {} '{}'", channel.name, first + 1, columns[first])
            };
            return Err(InputError::new(path, location, message));
        }
        channels.push(channel);
    }
    Ok(channels)
}

fn parse_value(text: &str) -> Option<Real> {
    text.parse::<Real>().ok().filter(|x| x.is_finite())
}

/// Which column a row of the wrong width lacks, or which value is extra.
fn width_message(row: &[&str], columns: &[&str], header_line: u64) -> String {
    let found = row.len();
    let expected = columns.len();
    let detail = if found < expected {
        format!("column '{}' and after are missing", columns[found])
    } else {
        format!("value '{}' in column {} has no column name", row[expected], expected + 1)
    };
    format!("{found} values, but the header (line {header_line}) has {expected} columns: {detail}")
}

/// Fields of a line: split at commas, trimmed, outer double quotes removed
/// (numeric series hold no commas inside a field).
fn fields(line: &str) -> impl Iterator<Item = &str> {
    line.split(',').map(|field| {
        let field = field.trim();
        field.strip_prefix('"').and_then(|f| f.strip_suffix('"')).unwrap_or(field)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_print_short_and_round_trip() {
        assert_eq!(format_value(0.1), "0.1");
        assert_eq!(format_value(-0.0), "-0");
        assert_eq!(format_value(1e-300), "1e-300");
        assert_eq!(format_value(2.5e20), "2.5e20");
        assert_eq!(format_value(Real::NAN), "NaN");
        for x in [0.1 + 0.2, 1.0 / 3.0, 1e-5, 123456.789e10, -Real::MIN_POSITIVE, Real::MAX] {
            assert_eq!(format_value(x).parse::<Real>().unwrap().to_bits(), x.to_bits());
        }
    }
}
