//! "Measured" data for hidden-effect tests: a run of a rig with an effect the
//! model lacks, on another specimen seed, with Gaussian measurement noise.

use super::run_rig;
use ballast::run::RunOptions;
use ballast::scenario;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::{Path, PathBuf};

/// Runs `scenario` with `overrides`, then writes its series with noise of
/// `noise` x range added to `noisy` columns, to a fresh file; returns its path.
pub fn measured(name: &str, scenario: &Path, overrides: &[&str], noisy: &[&str], noise: f64) -> PathBuf {
    let dir = super::scratch(&format!("measured_{name}"));
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = scenario::load(scenario, &overrides).unwrap();
    run_rig(&loaded, &RunOptions { out: dir.join("run"), ..Default::default() }).unwrap();
    let text = std::fs::read_to_string(dir.join("run/series.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for column in noisy {
        let Some(k) = header.iter().position(|h| h == column) else { continue };
        let (lo, hi) = rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r[k]), hi.max(r[k])));
        let normal = Normal::new(0.0, noise * (hi - lo)).unwrap();
        for r in &mut rows {
            r[k] += normal.sample(&mut rng);
        }
    }
    let path = dir.join(format!("{name}.csv"));
    let body: Vec<String> =
        rows.iter().map(|r| r.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(",")).collect();
    std::fs::write(&path, format!("{}\n{}\n", header.join(","), body.join("\n"))).unwrap();
    path
}
