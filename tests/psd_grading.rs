//! Gradings: the shipped tables are valid, drawn stones reproduce the table's
//! mass (or number) fractions, and every bad table is refused with the key,
//! the values and what is allowed.

use ballast::specimen::psd::{self, Amount, Basis, Grading, NAMED};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::path::Path;

fn volume(d: f64) -> f64 {
    PI / 6.0 * d.powi(3)
}

/// Index of the fraction holding diameter `d` (m).
fn fraction_of(g: &Grading, d: f64) -> usize {
    let mm = d * 1e3;
    g.fractions()
        .iter()
        .position(|f| mm >= f.lower_mm * (1.0 - 1e-12) && mm <= f.upper_mm * (1.0 + 1e-12))
        .unwrap_or_else(|| panic!("{mm} mm lies in no fraction"))
}

/// Every shipped grading's shares sum to 1 (to 1e-12: rounding of the sum),
/// each name is unique and loads by name, seed 002's misprinted No. 4 row is
/// corrected, and a name that is not shipped is refused, listing those that
/// are.
#[test]
fn shipped_tables_are_closed_and_named_once() {
    for (i, table) in NAMED.iter().enumerate() {
        let g = table.grading();
        let total: f64 = g.fractions().iter().map(|f| f.share).sum();
        assert!((total - 1.0).abs() < 1e-12, "{}", table.name);
        assert!(NAMED[..i].iter().all(|t| t.name != table.name));
        let by_name = Grading::named(Path::new("case.toml"), "fill[0].grading", table.name);
        assert_eq!(by_name.unwrap(), g);
    }
    // Seed 002's misprinted No. 4 value (50 % passing 50 mm) is corrected.
    assert_eq!(psd::AREMA_NO_4.sizes_mm[0], 50.0);
    assert_eq!(psd::AREMA_NO_4.passing[0], 100.0);
    let msg = Grading::named(Path::new("case.toml"), "fill[0].grading", "no24").unwrap_err().to_string();
    assert!(msg.contains("fill[0].grading") && msg.contains("'arema_no24'"), "{msg}");
}

/// 2000 stones by mass: each fraction's volume share is the table's within
/// two of its largest stones plus its share of the others' rounding, i.e.
/// within about one stone per fraction. For these tables that bound is at
/// most 2.6 percentage points (No. 4's few coarse stones); the drawn shares
/// are within 0.5 points.
#[test]
fn drawn_mass_fractions_match_the_table() {
    let mut worst: f64 = 0.0;
    for (table, seed) in NAMED.iter().flat_map(|t| (0..5).map(move |s| (t, s))) {
        let g = table.grading();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sizes = g.sample_sizes(&mut rng, Amount::Count(2000), Basis::Mass);
        assert_eq!(sizes.len(), 2000);
        let fractions = g.fractions();
        let mut drawn = vec![0.0; fractions.len()];
        for &d in &sizes {
            drawn[fraction_of(&g, d)] += volume(d);
        }
        let total: f64 = drawn.iter().sum();
        let slack: f64 = fractions.iter().filter(|f| f.share > 0.0).map(|f| 2.0 * volume(f.upper_mm * 1e-3)).sum();
        for (f, v) in fractions.iter().zip(&drawn) {
            let share = v / total;
            let bound = (2.0 * volume(f.upper_mm * 1e-3) + f.share * slack) / total;
            assert!(
                (share - f.share).abs() <= bound,
                "{} {}-{} mm: drawn {share:.4}, table {:.4}, bound {bound:.4}",
                table.name,
                f.lower_mm,
                f.upper_mm,
                f.share
            );
            worst = worst.max((share - f.share).abs());
        }
    }
    println!("worst share error {worst}");
    assert!(worst < 0.005, "worst share error {worst}");
}

/// By number, 2000 stones of No. 4 split over its fractions in the table's
/// shares to within one stone: the counts are apportioned by largest
/// remainder.
#[test]
fn number_basis_counts_stones_per_fraction() {
    let g = psd::AREMA_NO_4.grading();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let sizes = g.sample_sizes(&mut rng, Amount::Count(2000), Basis::Number);
    let mut counts = vec![0usize; g.fractions().len()];
    for &d in &sizes {
        counts[fraction_of(&g, d)] += 1;
    }
    for (f, &n) in g.fractions().iter().zip(&counts) {
        assert!((n as f64 - 2000.0 * f.share).abs() <= 1.0, "{f:?}: {n}");
    }
}

/// Drawn to a solid volume (0.05 m^3 of No. 24), the stones' volume meets the
/// target within two of the largest stones per fraction: each fraction's
/// count is rounded to a whole stone, and its sizes are stratified so that
/// their volume stays within a stone of its expectation.
#[test]
fn solid_volume_is_met_to_within_a_stone_per_fraction() {
    let g = psd::AREMA_NO_24.grading();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let target = 0.05; // m^3 of solid
    let sizes = g.sample_sizes(&mut rng, Amount::SolidVolume(target), Basis::Mass);
    let drawn: f64 = sizes.iter().map(|&d| volume(d)).sum();
    let slack: f64 = g.fractions().iter().map(|f| 2.0 * volume(f.upper_mm * 1e-3)).sum();
    assert!((drawn - target).abs() <= slack, "{drawn} vs {target}");
}

/// Within a fraction (10-40 mm) sizes are log-uniform: the median and
/// quartiles of 1001 stones lie within 0.1 mm of 20 mm, 10 x 4^(1/4) and
/// 10 x 4^(3/4). The draws are stratified, one per 1/1001 of log size, so the
/// k-th smallest lies within 0.03 mm of its quantile. The same seed draws the
/// same sizes, another seed others.
#[test]
fn sizes_are_log_uniform_within_a_fraction_and_repeatable() {
    let g = Grading::from_table(Path::new("t.toml"), "g", &[10.0, 40.0], &[0.0, 100.0]).unwrap();
    let draw = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        g.sample_sizes(&mut rng, Amount::Count(1001), Basis::Mass)
    };
    let mut sizes = draw(5);
    assert_eq!(sizes, draw(5));
    assert_ne!(sizes, draw(6));
    sizes.sort_by(f64::total_cmp);
    // Log-uniform on [10, 40] mm: median sqrt(10 x 40) = 20 mm, quartiles
    // 10 x 4^(1/4) and 10 x 4^(3/4).
    let at = |q: f64| sizes[(q * 1000.0) as usize] * 1e3;
    assert!((at(0.5) - 20.0).abs() < 0.1, "median {}", at(0.5));
    assert!((at(0.25) - 10.0 * 4f64.powf(0.25)).abs() < 0.1);
    assert!((at(0.75) - 10.0 * 4f64.powf(0.75)).abs() < 0.1);
    assert!(sizes[0] >= 0.010 && sizes[1000] <= 0.040);
}

/// A table may list its sieves largest or smallest first: both give the same
/// grading.
#[test]
fn either_sieve_order_is_accepted() {
    let file = Path::new("t.toml");
    let down = Grading::from_table(file, "g", &[75.0, 63.0, 37.5, 19.05], &[100.0, 90.0, 25.0, 0.0]);
    assert_eq!(down.unwrap(), psd::AREMA_NO_24.grading());
    let up = Grading::from_table(file, "g", &[19.05, 37.5, 63.0, 75.0], &[0.0, 25.0, 90.0, 100.0]);
    assert_eq!(up.unwrap().sizes_mm(), &[19.05, 37.5, 63.0, 75.0]);
}

fn error_of(sizes: &[f64], passing: &[f64]) -> String {
    Grading::from_table(Path::new("bed.toml"), "fill[0].grading", sizes, passing)
        .expect_err("must be rejected")
        .to_string()
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "{message:?} should mention {part:?}");
    }
}

/// Each bad table is refused at its key with the values and the rule: counts
/// that differ, one sieve, a NaN size, passing above 100 %, sizes out of
/// order, seed 002's misprinted No. 4 column, shares that do not sum to
/// 100 %, a tail not closed at 0 %.
#[test]
fn each_bad_table_names_its_problem() {
    let sizes = [75.0, 63.0, 37.5, 19.05];
    assert_mentions(
        &error_of(&sizes, &[100.0, 90.0, 0.0]),
        &["bed.toml", "fill[0].grading.passing", "3 values for 4 sieves"],
    );
    assert_mentions(&error_of(&[75.0], &[100.0]), &["fill[0].grading.sizes", "at least two"]);
    assert_mentions(
        &error_of(&[75.0, f64::NAN, 37.5, 19.05], &[100.0, 90.0, 25.0, 0.0]),
        &["fill[0].grading.sizes[1]", "NaN"],
    );
    assert_mentions(&error_of(&sizes, &[100.0, 120.0, 25.0, 0.0]), &["fill[0].grading.passing[1]", "120", "0 to 100"]);
    assert_mentions(
        &error_of(&[75.0, 37.5, 63.0, 19.05], &[100.0, 90.0, 25.0, 0.0]),
        &["fill[0].grading.sizes", "[75.0, 37.5, 63.0, 19.05]", "strictly"],
    );
    // Seed 002's misprinted No. 4 column as printed.
    assert_mentions(
        &error_of(&[50.0, 37.5, 25.0, 19.05, 12.5, 4.75], &[50.0, 90.0, 20.0, 15.0, 5.0, 0.0]),
        &["fill[0].grading.passing", "90 % passes 37.5 mm", "50 %", "50 mm"],
    );
    assert_mentions(
        &error_of(&[63.0, 37.5, 19.05], &[90.0, 25.0, 0.0]),
        &["fill[0].grading.passing", "sum to 90 %", "100 %"],
    );
    // AREMA No. 57 stops at 5 % passing 2.36 mm: the tail must be closed.
    assert_mentions(
        &error_of(&[37.5, 25.0, 12.5, 4.75, 2.36], &[100.0, 95.0, 60.0, 10.0, 5.0]),
        &["fill[0].grading.passing", "5 % passes the smallest sieve (2.36 mm)", "0 %"],
    );
}
