//! Measured files checked against a rig: curves split by the curve column,
//! units converted where they can be, and every bad input named by file,
//! column and value.

use crate::util::{comparable_rig, scratch};
use ballast::compare::{Curve, MeasuredData, compare};
use ballast::output::Channel;
use std::fs;
use std::path::PathBuf;

/// Writes `text` to a fresh file and returns its path.
fn file(name: &str, text: &str) -> PathBuf {
    let path = scratch(&format!("compare_{name}")).join(format!("{name}.csv"));
    fs::write(&path, text).unwrap();
    path
}

/// Reads `text` as direct shear data; the error message when it fails.
fn shear_error(name: &str, text: &str) -> (String, String) {
    let path = file(name, text);
    let message = MeasuredData::read(&path, comparable_rig("direct_shear"), None).unwrap_err().to_string();
    fs::remove_file(&path).unwrap();
    (path.display().to_string(), message)
}

/// Rows split into one curve per value of `target_normal_stress_kPa`, in
/// order of first appearance, even where they interleave; each curve keeps
/// the file's row numbers, and nothing is converted. Exact: values are
/// copied, not computed.
#[test]
fn rows_split_into_curves_by_the_curve_column_in_order() {
    // Rows of one curve need not be adjacent.
    let path = file(
        "split",
        "target_normal_stress_kPa,shear_displacement_mm,shear_stress_kPa\n\
         100,0,0\n200,0,0\n100,1,50\n200,1,90\n350,0,0\n350,1,150\n100,2,70\n",
    );
    let data = MeasuredData::read(&path, comparable_rig("direct_shear"), None).unwrap();
    fs::remove_file(&path).unwrap();
    let labels: Vec<String> = data.curves().iter().map(Curve::label).collect();
    assert_eq!(labels, ["100 kPa", "200 kPa", "350 kPa"]);
    let stress = Channel::new("shear_stress", "kPa");
    assert_eq!(data.curves()[0].values(&stress).unwrap(), &[0.0, 50.0, 70.0]);
    assert_eq!(data.curves()[0].row(2), 7);
    assert!(data.conversions().is_empty());
}

/// A file without `shear_stress_kPa` is refused, naming the file, the missing
/// column and the columns it has.
#[test]
fn a_missing_channel_names_the_file_the_column_and_what_there_is() {
    let (path, message) = shear_error("missing", "shear_displacement_mm,normal_stress_kPa\n0,100\n1,100\n");
    assert!(message.contains(&path), "{message}");
    assert!(message.contains("column 'shear_stress_kPa'"), "{message}");
    assert!(message.contains("missing"), "{message}");
    assert!(message.contains("'shear_displacement_mm', 'normal_stress_kPa'"), "{message}");
}

/// When the main channel seems missing, a column of it in a unit ballast does
/// not know (`shear_stress_psi`) is pointed out in the error.
#[test]
fn an_unknown_unit_is_pointed_out_when_the_channel_seems_missing() {
    let (path, message) = shear_error("unknown_unit", "shear_displacement_mm,shear_stress_psi\n0,0\n1,10\n");
    assert!(message.contains(&path), "{message}");
    assert!(message.contains("column 'shear_stress_kPa'"), "{message}");
    assert!(message.contains("'shear_stress_psi' has a unit that ballast does not know"), "{message}");
}

/// A shear displacement that falls is refused, naming the data row, the
/// column and the value it fell from; in a file of several curves, the curve
/// too.
#[test]
fn a_falling_independent_variable_names_the_row_and_the_curve() {
    let (path, message) = shear_error("falling", "shear_displacement_mm,shear_stress_kPa\n0,0\n1,40\n2,60\n1.5,65\n");
    assert!(message.contains(&path), "{message}");
    assert!(message.contains("data row 4, column 'shear_displacement_mm'"), "{message}");
    assert!(message.contains("falls from 2 (data row 3) to 1.5"), "{message}");

    // Within a curve of a file of several: the file's row and the curve.
    let (_, message) = shear_error(
        "falling_in_curve",
        "target_normal_stress_kPa,shear_displacement_mm,shear_stress_kPa\n\
         100,0,0\n200,0,0\n100,1,50\n200,2,90\n200,1,95\n",
    );
    assert!(message.contains("data row 5, column 'shear_displacement_mm'"), "{message}");
    assert!(message.contains("in the curve target_normal_stress_kPa = 200"), "{message}");
}

/// A unit of another dimension (a stress in mm) is refused, naming the unit
/// the channel is compared in; so is a unit on a dimensionless channel.
#[test]
fn a_unit_of_another_dimension_is_refused() {
    let (path, message) = shear_error("wrong_dimension", "shear_displacement_mm,shear_stress_mm\n0,0\n1,10\n");
    assert!(message.contains(&path), "{message}");
    assert!(message.contains("column 'shear_stress_mm'"), "{message}");
    assert!(message.contains("compared in kPa"), "{message}");
    assert!(message.contains("is in mm"), "{message}");

    // A dimensionless channel given a unit.
    let (_, message) = shear_error(
        "dimensionless_with_unit",
        "shear_displacement_mm,shear_stress_kPa,porosity_m\n0,0,0.4\n1,10,0.41\n",
    );
    assert!(message.contains("column 'porosity_m'"), "{message}");
    assert!(message.contains("is dimensionless"), "{message}");
}

/// Metres and MPa convert to mm and kPa; each conversion is recorded with its
/// factor and reported by the comparison, and a run keyed in kPa matches a
/// key given in MPa. Values to 1e-9: a multiplication by a power of ten,
/// which rounds.
#[test]
fn a_convertible_unit_is_converted_and_recorded() {
    let path = file(
        "convertible",
        "shear_displacement_m,shear_stress_MPa,target_normal_stress_MPa\n\
         0,0,0.1\n0.001,0.05,0.1\n0.002,0.08,0.1\n",
    );
    let data = MeasuredData::read(&path, comparable_rig("direct_shear"), None).unwrap();
    fs::remove_file(&path).unwrap();
    let curve = &data.curves()[0];
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(a, b)| (a - b).abs() < 1e-9);
    let stress = curve.values(&Channel::new("shear_stress", "kPa")).unwrap();
    assert!(close(stress, &[0.0, 50.0, 80.0]), "{stress:?}");
    let x = curve.values(&Channel::new("shear_displacement", "mm")).unwrap();
    assert!(close(x, &[0.0, 1.0, 2.0]), "{x:?}");
    assert!((curve.key().unwrap().value - 100.0).abs() < 1e-9);
    let converted: Vec<(&str, &str)> =
        data.conversions().iter().map(|c| (c.column.as_str(), c.into.as_str())).collect();
    assert_eq!(
        converted,
        [
            ("shear_displacement_m", "shear_displacement_mm"),
            ("shear_stress_MPa", "shear_stress_kPa"),
            ("target_normal_stress_MPa", "target_normal_stress_kPa"),
        ]
    );
    assert!((data.conversions()[1].factor - 1000.0).abs() < 1e-9);

    // The comparison reports it, and a run keyed in kPa matches the MPa key.
    let simulated = Curve::new(
        "run",
        vec![
            (Channel::new("shear_displacement", "mm"), vec![0.0, 2.0]),
            (Channel::new("shear_stress", "kPa"), vec![0.0, 80.0]),
        ],
    )
    .with_key(Channel::new("target_normal_stress", "kPa"), 100.0);
    let text = compare(comparable_rig("direct_shear"), &[simulated], &data).unwrap().to_text();
    assert!(text.contains("converted shear_stress_MPa to shear_stress_kPa (x 1000)"), "{text}");
}

/// A value that is not a finite number (`NaN`) is refused, naming the file,
/// the column and the value.
#[test]
fn a_value_that_is_not_a_number_names_the_file_and_column() {
    let (path, message) = shear_error("nan", "shear_displacement_mm,shear_stress_kPa\n0,0\n1,NaN\n");
    assert!(message.contains(&path), "{message}");
    assert!(message.contains("column 'shear_stress_kPa'"), "{message}");
    assert!(message.contains("'NaN' is not a finite number"), "{message}");
}

/// A curve column the user names (`bbi`) that the file lacks is refused,
/// naming the file and the column.
#[test]
fn a_named_curve_column_must_exist() {
    let path = file("no_curve_column", "lateral_displacement_mm,lateral_force_kN\n0,0\n1,5\n");
    let message = MeasuredData::read(&path, comparable_rig("push_test"), Some("bbi")).unwrap_err().to_string();
    fs::remove_file(&path).unwrap();
    assert!(message.contains(&path.display().to_string()), "{message}");
    assert!(message.contains("column 'bbi'"), "{message}");
    assert!(message.contains("curve column"), "{message}");
}

/// A simulated curve without the rig's main channel is refused like a
/// measured one, naming its source and the missing column.
#[test]
fn simulated_curves_are_checked_like_measured_ones() {
    let measured = MeasuredData::from_curves(
        "lab.csv",
        comparable_rig("push_test"),
        vec![Curve::new(
            "lab.csv",
            vec![
                (Channel::new("lateral_displacement", "mm"), vec![0.0, 1.0]),
                (Channel::new("lateral_force", "kN"), vec![0.0, 5.0]),
            ],
        )],
    )
    .unwrap();
    let no_force = Curve::new("runs/a/series.csv", vec![(Channel::new("lateral_displacement", "mm"), vec![0.0, 1.0])]);
    let message = compare(comparable_rig("push_test"), &[no_force], &measured).unwrap_err().to_string();
    assert!(message.contains("runs/a/series.csv"), "{message}");
    assert!(message.contains("column 'lateral_force_kN'"), "{message}");
}

/// The cyclic box compares the settlement at every whole cycle, so a cycle
/// number past the rig's bound (`MainSampling::WholeCycles`) is refused rather than asking for a
/// curve of that many points (found by fuzzing: 1e308 ran out of memory).
#[test]
fn a_cycle_past_the_largest_compared_is_refused() {
    let path = file("cycle_1e308", "cycle,permanent_settlement_mm\n1,0.5\n2,0.7\n1e308,0.9\n");
    let message = MeasuredData::read(&path, comparable_rig("cyclic_box"), None).unwrap_err().to_string();
    fs::remove_file(&path).unwrap();
    assert!(message.contains(&path.display().to_string()), "{message}");
    assert!(message.contains("data row 3, column 'cycle'"), "{message}");
    assert!(message.contains("value 1e308"), "{message}");
    assert!(message.contains("largest cycle compared, 1e7"), "{message}");
}

/// Curves that share two measured samples are refused by the comparison
/// (its peak is read off a smoothed curve of at least three), not a panic
/// (found by fuzzing).
#[test]
fn curves_sharing_fewer_than_three_samples_are_not_compared() {
    let curve = |source: &str| {
        Curve::new(
            source,
            vec![
                (Channel::new("lateral_displacement", "mm"), vec![0.5, 1.0]),
                (Channel::new("lateral_force", "kN"), vec![1.9, 2.0]),
            ],
        )
    };
    let measured = MeasuredData::from_curves("lab.csv", comparable_rig("push_test"), vec![curve("lab.csv")]).unwrap();
    let message = format!("{:#}", compare(comparable_rig("push_test"), &[curve("run")], &measured).unwrap_err());
    assert!(message.contains("share fewer than 3 measured samples of lateral_displacement_mm"), "{message}");
}

/// A `repeat` column tells repeats of one test apart: each (key, repeat) is
/// a curve of its own, labelled with its repeat.
#[test]
fn repeats_split_into_curves_of_their_own() {
    let path = file(
        "repeats",
        "target_normal_stress_kPa,repeat,shear_displacement_mm,shear_stress_kPa\n\
         100,1,0,0\n100,1,1,50\n100,2,0,0\n100,2,1,55\n200,1,0,0\n200,1,1,90\n200,2,0,0\n200,2,1,95\n",
    );
    let data = MeasuredData::read(&path, comparable_rig("direct_shear"), None).unwrap();
    fs::remove_file(&path).unwrap();
    let labels: Vec<String> = data.curves().iter().map(Curve::label).collect();
    assert_eq!(labels, ["100 kPa, repeat 1", "100 kPa, repeat 2", "200 kPa, repeat 1", "200 kPa, repeat 2"]);
    assert_eq!(data.curves()[1].values(&Channel::new("shear_stress", "kPa")).unwrap(), &[0.0, 55.0]);
}

/// Bad repeats are named with the column and what is wrong: one repeat
/// only, repeats of unequal length, curves repeated unequally often.
#[test]
fn bad_repeats_are_refused_with_the_reason() {
    let (path, message) =
        shear_error("one_repeat", "repeat,shear_displacement_mm,shear_stress_kPa\n1,0,0\n1,1,50\n1,2,60\n");
    assert!(message.contains(&path) && message.contains("column 'repeat'"), "{message}");
    assert!(message.contains("every curve has one repeat"), "{message}");
    let (_, message) =
        shear_error("unequal", "repeat,shear_displacement_mm,shear_stress_kPa\n1,0,0\n1,1,50\n1,2,60\n2,0,0\n2,1,52\n");
    assert!(
        message.contains("repeats of unequal length") && message.contains("3 rows") && message.contains("2"),
        "{message}"
    );
    let (_, message) = shear_error(
        "uneven",
        "target_normal_stress_kPa,repeat,shear_displacement_mm,shear_stress_kPa\n\
         100,1,0,0\n100,1,1,50\n100,2,0,0\n100,2,1,55\n200,1,0,0\n200,1,1,90\n",
    );
    assert!(
        message.contains("the curve 200 kPa has 1 repeats") && message.contains("same number of repeats"),
        "{message}"
    );
}
