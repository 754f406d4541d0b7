//! Fuzzing the measured-data reader: a valid measured file of each rig,
//! edited, read by `MeasuredData::read` as each rig's data (with the rig's
//! curve column, a column of the file, or a name it lacks), and when it
//! reads, compared with itself. Whatever the file, the reader returns data
//! or an error naming the file, never a panic; and data it accepts compares
//! without a panic.
//!
//! Every file that once failed so (a panic, or a curve that asked for all
//! the memory there is) is in tests/data/fuzz/measured/, replayed with every
//! rig.

use crate::util::fuzz::{self, Dictionary, apply, edits, keep_crash, no_panic, words};
use crate::util::{comparable_rig, scratch};
use ballast::compare::{Curve, CurveKey, MeasuredData, RigKind, compare};
use proptest::prelude::*;
use proptest::sample::Index;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;

static RIGS: LazyLock<[RigKind; 3]> = LazyLock::new(|| ["direct_shear", "push_test", "cyclic_box"].map(comparable_rig));

/// A measured file of each rig, with every channel it compares: direct
/// shear at two normal stresses (and two repeats of one), a push test, a
/// cyclic box per cycle.
static SEEDS: LazyLock<Vec<String>> = LazyLock::new(|| {
    let mut shear = String::from(
        "# direct shear\ntarget_normal_stress_kPa,repeat,shear_displacement_mm,shear_stress_kPa,normal_stress_kPa,\
         vertical_displacement_mm,coordination_number,porosity\n",
    );
    for (stress, repeat) in [(100.0, 1.0), (100.0, 2.0), (200.0, 1.0), (200.0, 2.0)] {
        for k in 0..8 {
            let x = k as f64 * 2.0;
            let tau = stress * 0.8 * (1.0 - (-x / 3.0).exp()) + repeat;
            shear.push_str(&format!("{stress},{repeat},{x},{tau},{stress},{},4.5,0.4\n", -0.1 * x));
        }
    }
    let mut push = String::from("lateral_displacement_mm,lateral_force_kN\n");
    for k in 0..10 {
        let x = k as f64 * 0.5;
        push.push_str(&format!("{x},{}\n", 4.0 * (1.0 - (-x / 0.8).exp())));
    }
    let mut cyclic = String::from("cycle,permanent_settlement_mm,settlement_mm,load_kN,time_s\n");
    for k in 1..=10 {
        let n = k as f64;
        cyclic.push_str(&format!("{n},{},{},1.4,{}\n", n.ln_1p(), n.ln_1p() + 0.2, 0.1 * n));
    }
    vec![shear, push, cyclic]
});

/// Where each case's file is written.
static DIR: LazyLock<PathBuf> = LazyLock::new(|| scratch("fuzz_measured"));

/// CSV syntax and the rigs' column names and units to insert; hostile
/// numbers for numbers.
static DICTIONARY: LazyLock<Dictionary> = LazyLock::new(|| Dictionary {
    words: words(&[
        ",",
        ",,",
        "\n",
        "\r\n",
        "#",
        " ",
        "\u{feff}",
        "\"",
        "_",
        "_kPa",
        "_MPa",
        "_Pa",
        "_mm",
        "_m",
        "_kN",
        "_N",
        "_s",
        "_psi",
        "target_normal_stress_kPa",
        "shear_displacement_mm",
        "shear_stress_kPa",
        "normal_stress_kPa",
        "lateral_displacement_mm",
        "lateral_force_kN",
        "cycle",
        "permanent_settlement_mm",
        "settlement_mm",
        "repeat",
    ]),
    values: words(&[
        // Finite values (most of them: they pass the reader and reach the
        // checks of curves and the comparison), then values it refuses.
        "0", "-0", "1", "-1", "2", "3", "3.5", "-3.5", "0.5", "100", "200", "1e-9", "1e9", "1e-308", "5e-324", "1e308",
        "-1e308", "nan", "NaN", "inf", "-inf", "1e400", "", "x",
    ]),
});

/// The curve column to read with: the rig's default, one of the file's
/// header words, or a name that is not there.
fn curve_column() -> impl Strategy<Value = Option<Result<Index, String>>> {
    prop_oneof![2 => Just(None), 2 => any::<Index>().prop_map(|k| Some(Ok(k))), 1 => "\\PC{0,12}".prop_map(|s| Some(Err(s)))]
}

/// The first curve of each key (its first repeat), as simulated curves:
/// a simulation has one curve per key.
fn one_per_key(measured: &MeasuredData) -> Vec<Curve> {
    let mut seen = HashSet::new();
    measured.curves().iter().filter(|c| seen.insert(c.key().map(CurveKey::label))).cloned().collect()
}

/// Reads `path` as `rig`'s data and compares it with itself: whether the
/// reader refused it, or what went wrong (a panic, or an error that does not
/// name the file).
fn read(path: &Path, rig: RigKind, curve_column: Option<&str>) -> Result<bool, String> {
    let outcome = no_panic(|| {
        let measured = MeasuredData::read(path, rig, curve_column)?;
        // The data it accepts is what `compare` trusts: it must compare.
        let _ = compare(rig, &one_per_key(&measured), &measured);
        Ok::<_, ballast::error::InputError>(())
    });
    match outcome {
        Err(panic) => Err(format!("reading or comparing {rig:?} data panicked: {panic}")),
        Ok(Ok(())) => Ok(false),
        Ok(Err(e)) if e.file != path.display().to_string() || e.message.is_empty() => {
            Err(format!("the error does not name the file or say what: {e:?}"))
        }
        Ok(Err(_)) => Ok(true),
    }
}

/// The seeds are valid measurements of their rigs: edits start from a file
/// that reads.
#[test]
fn the_seeds_read() {
    for (seed, rig) in SEEDS.iter().zip(*RIGS) {
        let path = scratch(&format!("fuzz_measured_seed_{rig:?}")).join("seed.csv");
        std::fs::write(&path, seed).expect("writing a seed");
        let measured = MeasuredData::read(&path, rig, None).unwrap_or_else(|e| panic!("{rig:?}: {e}"));
        compare(rig, &one_per_key(&measured), &measured).unwrap_or_else(|e| panic!("{rig:?}: {e:#}"));
    }
}

proptest! {
    #[test]
    fn edited_measured_files_give_data_or_an_error(
        seed in any::<Index>(),
        edits in edits(1, 1..5),
        other_rig in prop::option::weighted(0.25, any::<Index>()),
        column in curve_column(),
    ) {
        let seed_index = seed.index(SEEDS.len());
        let seed = &SEEDS[seed_index];
        let bytes = apply(seed.as_bytes(), &edits, &DICTIONARY);
        // Mostly the seed's own rig, whose checks the file then reaches.
        let rig = other_rig.map_or(RIGS[seed_index], |k| RIGS[k.index(RIGS.len())]);
        let text = String::from_utf8_lossy(&bytes);
        let header: Vec<&str> = text.lines().find(|l| !l.starts_with('#')).unwrap_or("").split(',').collect();
        let column = column.map(|c| match c {
            Ok(k) => header[k.index(header.len())].trim().to_string(),
            Err(name) => name,
        });
        let path = DIR.join("measured.csv");
        std::fs::write(&path, &bytes).expect("writing the fuzzed file");
        if let Err(failure) = read(&path, rig, column.as_deref()) {
            let kept = keep_crash("measured", "last.csv", &bytes);
            prop_assert!(false, "{failure} (curve column {column:?})\ninput kept in {}", kept.display());
        }
    }
}

/// Each file that once failed gives data or an error, with every rig.
#[test]
fn the_crash_corpus_gives_data_or_errors() {
    for file in fuzz::corpus("measured") {
        for rig in *RIGS {
            assert!(read(&file, rig, None).is_ok(), "{} as {rig:?} data", file.display());
        }
    }
}
