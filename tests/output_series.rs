//! Series CSV: exact round trip, rows on disk as they are written, and input
//! errors that name the file, the line and the column.

use crate::util::scratch;
use ballast::output::channel::{Channel, unit_factor};
use ballast::output::series::{Series, SeriesWriter};
use std::fs;
use std::path::PathBuf;

/// A fresh series file path for test `name`.
fn series_file(name: &str) -> PathBuf {
    scratch(&format!("series_{name}")).join("series.csv")
}

fn channels() -> Vec<Channel> {
    vec![
        Channel::new("time", "s"),
        Channel::new("shear_stress", "kPa"),
        Channel::new("speed", "mm_s"),
        Channel::dimensionless("coordination_number"),
    ]
}

#[test]
fn awkward_values_round_trip_bit_for_bit() {
    let rows = [
        [0.0, 0.1 + 0.2, 1.0 / 3.0, -0.0],
        [1e-300, 5e-324, f64::MIN_POSITIVE, -f64::MAX],
        [1e15, 999_999_999_999_999.9, -1.234_567_890_123_456_7e17, 3.0],
        [1e-4, 9.999_999_999_999_999e-5, 2.0f64.sqrt(), std::f64::consts::PI],
    ];
    let path = series_file("round_trip");
    let mut writer = SeriesWriter::create(&path, channels()).unwrap();
    for row in &rows {
        writer.write_row(row).unwrap();
    }
    // Read while the writer is still open: every row is already on disk.
    let series = Series::read(&path).unwrap();
    drop(writer);
    fs::remove_file(&path).unwrap();
    assert_eq!(series.channels(), channels().as_slice());
    assert_eq!(series.len(), rows.len());
    for (k, channel) in channels().iter().enumerate() {
        let column = series.column(&channel.column()).unwrap();
        for (row, value) in rows.iter().zip(column) {
            assert_eq!(value.to_bits(), row[k].to_bits(), "{} {value}", channel.column());
        }
    }
}

#[test]
fn header_only_series_reads_as_empty() {
    let path = series_file("header_only");
    drop(SeriesWriter::create(&path, channels()).unwrap());
    let series = Series::read(&path).unwrap();
    fs::remove_file(&path).unwrap();
    assert!(series.is_empty());
    assert_eq!(series.column("time_s"), Some(&[][..]));
}

#[test]
fn writer_refuses_rows_of_the_wrong_width_and_duplicate_columns() {
    let path = series_file("width");
    let mut writer = SeriesWriter::create(&path, channels()).unwrap();
    let error = writer.write_row(&[1.0, 2.0]).unwrap_err();
    assert!(error.to_string().contains("2 values"), "{error}");
    let twice = [Channel::new("time", "s"), Channel::new("time", "s")];
    let error = SeriesWriter::create(&path, twice).err().unwrap();
    assert!(error.to_string().contains("time_s"), "{error}");
    fs::remove_file(&path).unwrap();
}

#[test]
fn measured_data_in_other_units_converts() {
    let path = series_file("measured");
    fs::write(
        &path,
        // Byte-order mark, CRLF and quotes, as spreadsheets write them.
        "\u{feff}# digitized from a paper\r\n \"time_us\" , normal_contact_force_kN\r\n1.5, 0.25\r\n\r\n3.0,0.5\r\n",
    )
    .unwrap();
    let series = Series::read(&path).unwrap();
    fs::remove_file(&path).unwrap();
    let (channel, force) = series.channel("normal_contact_force").unwrap();
    assert_eq!(channel.unit, "kN");
    let factor = unit_factor(&channel.unit, "N").unwrap();
    let newtons: Vec<f64> = force.iter().map(|f| f * factor).collect();
    assert_eq!(newtons, [250.0, 500.0]);
    assert_eq!(series.column("time_us"), Some(&[1.5, 3.0][..]));
    assert!(series.channel("time_s").is_none() && series.column("time_s").is_none());
}

/// Reads `text` as a series file and returns the error message.
fn error_of(name: &str, text: &str) -> (String, String) {
    let path = series_file(name);
    fs::write(&path, text).unwrap();
    let error = Series::read(&path).expect_err("bad input accepted");
    fs::remove_file(&path).unwrap();
    (error.to_string(), path.display().to_string())
}

/// Asserts that `text` is refused with a message naming the file and all of `parts`.
fn assert_refused(name: &str, text: &str, parts: &[&str]) {
    let (message, file) = error_of(name, text);
    assert!(message.starts_with(&file), "file not named: {message}");
    for part in parts {
        assert!(message.contains(part), "'{part}' not in: {message}");
    }
}

#[test]
fn non_numeric_value() {
    assert_refused(
        "non_numeric",
        "time_s,force_N\n0,1\n0.1,abc\n",
        &["line 3", "column 'force_N'", "'abc'", "not a finite number"],
    );
}

#[test]
fn nan_and_infinity() {
    assert_refused("nan", "time_s,force_N\n0,1\n0.1,NaN\n", &["line 3", "column 'force_N'", "'NaN'"]);
    assert_refused("inf", "time_s,force_N\n-inf,1\n", &["line 2", "column 'time_s'", "'-inf'"]);
}

#[test]
fn empty_value() {
    assert_refused("empty_value", "time_s,force_N\n0,1\n0.1,\n", &["line 3", "column 'force_N'", "value ''"]);
}

#[test]
fn too_few_values() {
    assert_refused(
        "too_few",
        "time_s,force_N,stress_kPa\n0,1,2\n0.1,2\n",
        &["line 3", "2 values", "3 columns", "column 'stress_kPa'"],
    );
}

#[test]
fn too_many_values() {
    assert_refused(
        "too_many",
        "time_s,force_N\n0,1\n0.1,2,7\n",
        &["line 3", "3 values", "2 columns", "value '7' in column 3"],
    );
}

#[test]
fn lines_count_comments_and_blank_lines() {
    assert_refused(
        "comments",
        "# source: test\ntime_s,force_N\n\n0,1\n# pause\n0.1,x\n",
        &["line 6", "column 'force_N'", "'x'"],
    );
}

#[test]
fn empty_file() {
    assert_refused("empty", "", &["line 1", "empty", "header"]);
    assert_refused("only_comments", "# nothing here\n", &["empty", "header"]);
}

#[test]
fn duplicate_column() {
    assert_refused(
        "duplicate",
        "time_s,force_N,time_s\n0,1,0\n",
        &["line 1", "column 3 'time_s'", "duplicate column", "column 1"],
    );
}

#[test]
fn same_channel_in_two_units() {
    assert_refused(
        "two_units",
        "force_N,force_kN\n1,0.001\n",
        &["line 1", "column 2 'force_kN'", "channel 'force'", "column 1 'force_N'"],
    );
}

#[test]
fn unnamed_column() {
    assert_refused("unnamed", "time_s,,force_N\n0,1,2\n", &["line 1", "column 2", "no name"]);
}

#[test]
fn missing_file() {
    let path = series_file("missing");
    let error = Series::read(&path).unwrap_err().to_string();
    assert!(error.starts_with(&path.display().to_string()), "{error}");
    assert!(error.contains("cannot read"), "{error}");
}
