//! The diagnosis benchmark (`bench/diagnosis_matrix.sh`): `diagnose` on
//! hidden-effect and null cases it was not built on, with its error rates.
//!
//! A case is "measured" data made as a lab would record them: a run with an
//! effect the model lacks (or none, a null case) on a lab specimen seed
//! disjoint from the model's and from its calibration's, Gaussian noise on
//! the recorded channels (a share of each channel's range), only the
//! channels a lab records, sometimes thinned, and for the direct shear one
//! curve or three normal stresses in one file. Every applicable effect is
//! tried at its detection limit (as the rig's first null diagnosis states
//! it), midway between the limit and its range's end (clearly above), and at
//! half the limit (below it). The model side of every case of one rig is
//! the same, so its runs come from the run cache after the first case.
//!
//! Prints, per rig: the false-positive rate on null cases (with its 95 %
//! upper bound), and above the limit the share detected (ranked first, or
//! chosen over the first by their runs where the diagnosis ran both, and
//! supported), the share ranked first, the share of detected cases whose
//! interval holds the truth and whose misfit with the effect on falls
//! within the floor; below the limit, the share of "cannot tell" (and how
//! many found the hidden effect anyway, or said "agrees"), once with the
//! cases split by the first null's limits and once by the limit each case's
//! own diagnosis states; and a table of every case. Options: `--rigs direct_shear,push_test,cyclic_box,direct_shear_multi,prismoidal_box`,
//! `--nulls N` (20), `--seeds N` (hidden cases per effect and strength, 2),
//! `--lab-seed S` (first lab seed, 5000), `--out DIR`, `--quick` (a handful).

use ballast::compare::MeasuredData;
use ballast::diagnose::effect::registry;
use ballast::diagnose::evaluate::{Evaluator, rig_kind};
use ballast::diagnose::verdict::Kind;
use ballast::diagnose::{DiagnoseOptions, Diagnosis, diagnose};
use ballast::run_cache::RunCache;
use ballast::scenario;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A rig as the benchmark tries it.
struct Rig {
    name: &'static str,
    scenario: &'static str,
    /// Normal stresses of a multi-curve file (direct shear).
    keys: Option<[f64; 3]>,
    /// Channel subsets a lab records (the independent variable and any key
    /// column are added).
    subsets: &'static [&'static [&'static str]],
    /// Keep one row in this many for the thinned cases.
    thin: usize,
}

const RIGS: [Rig; 5] = [
    Rig {
        name: "direct_shear",
        scenario: "scenarios/direct_shear_quick.toml",
        keys: None,
        subsets: &[&["shear_stress_kPa"], &["shear_stress_kPa", "vertical_displacement_mm"]],
        thin: 3,
    },
    Rig {
        name: "direct_shear_multi",
        scenario: "scenarios/direct_shear_quick.toml",
        keys: Some([50.0, 100.0, 200.0]),
        subsets: &[&["shear_stress_kPa"], &["shear_stress_kPa", "vertical_displacement_mm"]],
        thin: 3,
    },
    Rig {
        name: "push_test",
        scenario: "scenarios/push_test_quick.toml",
        keys: None,
        subsets: &[&["lateral_force_kN"]],
        thin: 4,
    },
    Rig {
        name: "cyclic_box",
        scenario: "scenarios/cyclic_box_quick.toml",
        keys: None,
        subsets: &[&["permanent_settlement_mm"]],
        thin: 1,
    },
    // A rig written as data (rigs/prismoidal_box.toml): a lab records the
    // sleeper's settlement trace, with or without the free wall's movement.
    Rig {
        name: "prismoidal_box",
        scenario: "scenarios/prismoidal_box_quick.toml",
        keys: None,
        subsets: &[&["settlement_mm"], &["settlement_mm", "wall_displacement_mm"]],
        thin: 4,
    },
];

#[derive(Clone, Debug)]
enum Truth {
    Null,
    Hidden { effect: String, strength: f64, fraction: f64, above: bool },
}

#[derive(Clone, Debug)]
struct Case {
    truth: Truth,
    seed: u64,
    noise: f64,
    subset: usize,
    thin: bool,
}

struct Outcome {
    case: Case,
    kind: Kind,
    first: String,
    supported: Vec<String>,
    interval_holds: Option<bool>,
    within_floor: bool,
    /// The detection limit this case's own diagnosis states for the hidden
    /// effect on its side (signed fraction; None: not within the range).
    /// The first null's limits place the cases, but a case's noise and
    /// channels set the limit its verdict is held to.
    own_limit: Option<f64>,
    seconds: f64,
    verdict: String,
}

impl Outcome {
    /// Whether the hidden effect lies at or beyond the limit the case's own
    /// diagnosis states.
    fn above_own_limit(&self) -> bool {
        match (&self.case.truth, self.own_limit) {
            (Truth::Hidden { fraction, .. }, Some(limit)) => fraction.abs() >= limit.abs() - 1e-9,
            _ => false,
        }
    }
}

struct Args {
    rigs: Vec<String>,
    nulls: usize,
    seeds: usize,
    lab_seed: u64,
    out: PathBuf,
    quick: bool,
}

fn args() -> Args {
    let mut a = Args {
        rigs: RIGS.iter().map(|r| r.name.to_string()).collect(),
        nulls: 20,
        seeds: 2,
        lab_seed: 5000,
        out: PathBuf::from("out/diagnosis_matrix"),
        quick: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| panic!("{flag} needs a value"));
        match flag.as_str() {
            "--rigs" => a.rigs = value().split(',').map(String::from).collect(),
            "--nulls" => a.nulls = value().parse().expect("--nulls N"),
            "--seeds" => a.seeds = value().parse().expect("--seeds N"),
            "--lab-seed" => a.lab_seed = value().parse().expect("--lab-seed S"),
            "--out" => a.out = PathBuf::from(value()),
            "--quick" => a.quick = true,
            other => panic!("unknown option {other}; see the header of examples/diagnosis_matrix.rs"),
        }
    }
    a
}

fn main() -> anyhow::Result<()> {
    let args = args();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cache = args.out.join("cache");
    std::fs::create_dir_all(&args.out)?;
    let mut log = std::fs::File::create(args.out.join("cases.tsv"))?;
    writeln!(
        log,
        "rig\tcase\tseed\tnoise\tsubset\tthin\town_limit\tkind\tfirst\tsupported\tinterval\tfloor\tseconds\tverdict"
    )?;
    let mut summary = String::new();
    let started = Instant::now();
    for rig in RIGS.iter().filter(|r| args.rigs.iter().any(|n| n == r.name)) {
        let scenario_path = root.join(rig.scenario);
        let rig_started = Instant::now();
        let mut seed = args.lab_seed;
        let mut next_seed = || {
            seed += 1;
            seed
        };
        // The first null case states the rig's detection limits.
        let first =
            Case { truth: Truth::Null, seed: next_seed(), noise: 0.02, subset: rig.subsets.len() - 1, thin: false };
        let (first_outcome, first_diagnosis) = run_case(rig, &scenario_path, &cache, &args.out, &first)?;
        let limits = limits_table(rig.name, &first_diagnosis);
        println!("{limits}");
        let _ = writeln!(summary, "{limits}");
        std::fs::write(
            args.out.join(format!("calibration_{}.json", rig.name)),
            serde_json::to_string_pretty(&serde_json::json!({
                "rig": rig.name,
                "scenario": rig.scenario,
                "case": format!("null, lab seed {}, 2 % noise, every recorded channel", first.seed),
                "scatter": first_diagnosis.scatter,
                "calibration": first_diagnosis.rounds[0].calibration,
                "floor": first_diagnosis.floor,
                "limits": first_diagnosis.limits,
                "limits_with_remedies": first_diagnosis.limits_with_remedies,
            }))?,
        )?;
        let mut cases: Vec<Case> = Vec::new();
        let nulls = if args.quick { 2 } else { args.nulls };
        for k in 1..nulls {
            cases.push(variant(rig, Truth::Null, next_seed(), k));
        }
        let model = scenario::load(&scenario_path, &[])?;
        let mut k = 0;
        for p in &first_diagnosis.limits {
            let effect = registry().into_iter().find(|e| e.name() == p.name).expect("a registered effect");
            let (lo, hi) = effect.range(&model);
            let axis = ballast::diagnose::grid::Axis { scale: effect.scale(), lo, hi, off: effect.off(&model) };
            for side in &p.sides {
                let reach = side.direction * side.reach;
                let mut fractions: Vec<(f64, bool)> = match side.fraction {
                    Some(f) if effect.scale() == ballast::diagnose::effect::Scale::Levels => vec![(f, true)],
                    Some(f) => vec![(f, true), (0.5 * (f + reach), true), (0.5 * f, false)],
                    None => vec![(reach, false)],
                };
                if args.quick {
                    fractions.truncate(1);
                }
                for (fraction, above) in fractions {
                    let strength = axis.at_fraction(fraction);
                    let strength = if effect.scale() == ballast::diagnose::effect::Scale::Levels {
                        strength.round()
                    } else {
                        strength
                    };
                    for _ in 0..(if args.quick { 1 } else { args.seeds }) {
                        let truth = Truth::Hidden { effect: p.name.clone(), strength, fraction, above };
                        cases.push(variant(rig, truth, next_seed(), k));
                        k += 1;
                    }
                }
            }
        }
        let mut outcomes = vec![first_outcome];
        for case in &cases {
            match run_case(rig, &scenario_path, &cache, &args.out, case) {
                Ok((o, _)) => {
                    println!("{} {:?} -> {:?} first {} ({:.0} s)", rig.name, o.case.truth, o.kind, o.first, o.seconds);
                    outcomes.push(o)
                }
                Err(e) => println!("{} {:?}: failed: {e:#}", rig.name, case.truth),
            }
        }
        for o in &outcomes {
            writeln!(
                log,
                "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{:?}\t{}\t{}\t{}\t{}\t{:.0}\t{}",
                rig.name,
                truth_words(&o.case.truth),
                o.case.seed,
                o.case.noise,
                rig.subsets[o.case.subset].join("+"),
                o.case.thin,
                match (&o.case.truth, o.own_limit) {
                    (Truth::Null, _) => "-".to_string(),
                    (_, Some(l)) => format!("{l:+.2}"),
                    (_, None) => "none".to_string(),
                },
                o.kind,
                o.first,
                o.supported.join(","),
                o.interval_holds.map_or("-".into(), |h| h.to_string()),
                o.within_floor,
                o.seconds,
                o.verdict
            )?;
        }
        let _ = writeln!(summary, "{}", rates(rig.name, &outcomes, rig_started.elapsed().as_secs_f64()));
        println!("{}", rates(rig.name, &outcomes, rig_started.elapsed().as_secs_f64()));
    }
    println!(
        "\n== summary (wall {:.0} s; every case in {}) ==\n{summary}",
        started.elapsed().as_secs_f64(),
        args.out.join("cases.tsv").display()
    );
    Ok(())
}

/// A case's noise level, channel subset and thinning, rotating with `k`.
fn variant(rig: &Rig, truth: Truth, seed: u64, k: usize) -> Case {
    Case {
        truth,
        seed,
        noise: if k.is_multiple_of(2) { 0.01 } else { 0.04 },
        subset: k % rig.subsets.len(),
        thin: rig.thin > 1 && k % 3 == 2,
    }
}

fn truth_words(t: &Truth) -> String {
    match t {
        Truth::Null => "null".into(),
        Truth::Hidden { effect, strength, fraction, above, .. } => {
            format!(
                "{effect}={strength:.4} ({:+.2} of range, {})",
                fraction,
                if *above { "at/above limit" } else { "below limit" }
            )
        }
    }
}

/// The rig's detection limits (fraction of each effect's range, per side),
/// as things stand and with the remedies, as a Markdown table.
fn limits_table(rig: &str, d: &Diagnosis) -> String {
    let cell = |p: &ballast::diagnose::power::EffectPower| {
        p.sides
            .iter()
            .map(|s| {
                let side = if s.direction > 0.0 { "+" } else { "-" };
                s.fraction.map_or(format!("{side}: none"), |f| format!("{side}{:.2}", f.abs()))
            })
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let mut out =
        format!("{rig} detection limits (fraction of range; none = not within the range)\n| effect | as is |");
    for r in &d.limits_with_remedies {
        out.push_str(&format!(" {} |", r.words));
    }
    out.push_str("\n|---|---|");
    for _ in &d.limits_with_remedies {
        out.push_str("---|");
    }
    for (k, p) in d.limits.iter().enumerate() {
        out.push_str(&format!("\n| {} | {} |", p.name, cell(p)));
        for r in &d.limits_with_remedies {
            out.push_str(&format!(" {} |", r.limits.get(k).map_or("-".into(), cell)));
        }
    }
    out
}

/// Makes the case's measured file and diagnoses it.
fn run_case(
    rig: &Rig,
    scenario_path: &Path,
    cache: &Path,
    out: &Path,
    case: &Case,
) -> anyhow::Result<(Outcome, Diagnosis)> {
    let start = Instant::now();
    let model = scenario::load(scenario_path, &[])?;
    let mut overrides = vec![format!("simulation.seed={}", case.seed)];
    if let Truth::Hidden { effect, strength, .. } = &case.truth {
        let e = registry().into_iter().find(|e| e.name() == effect).expect("a registered effect");
        overrides.extend(e.overrides(&model, *strength));
    }
    let file = out.join(format!("lab_{}_{}.csv", rig.name, case.seed));
    make_lab(rig, scenario_path, cache, &overrides, case, &file)?;
    let loaded = scenario::load(scenario_path, &[])?;
    let measured = MeasuredData::read(&file, rig_kind(&loaded)?, None)?;
    let evaluator = Evaluator::new(scenario_path, Vec::new(), measured, cache)?;
    let options = DiagnoseOptions { rounds: 1, ..Default::default() };
    let d = diagnose(evaluator, &options)?;
    let round = &d.rounds[0];
    // The round's winner where its runs settled a contest, else the first ranked.
    let first = round.winner.clone().or_else(|| round.ranking.first().map(|r| r.name.clone())).unwrap_or("-".into());
    let supported: Vec<String> = round.ranking.iter().filter(|r| r.supported).map(|r| r.name.clone()).collect();
    let interval_holds = match &case.truth {
        Truth::Hidden { effect, strength, .. } => round.ranking.iter().find(|r| &r.name == effect).map(|r| {
            let (a, b) = r.interval;
            *strength >= a - 1e-9 * strength.abs() && *strength <= b + 1e-9 * strength.abs()
        }),
        Truth::Null => None,
    };
    let own_limit = match &case.truth {
        Truth::Hidden { effect, fraction, .. } => d
            .limits
            .iter()
            .find(|p| &p.name == effect)
            .and_then(|p| p.sides.iter().find(|s| s.direction * fraction > 0.0))
            .and_then(|s| s.fraction),
        Truth::Null => None,
    };
    let outcome = Outcome {
        case: case.clone(),
        kind: d.kind,
        first,
        supported,
        interval_holds,
        within_floor: d.final_error <= d.floor,
        own_limit,
        seconds: start.elapsed().as_secs_f64(),
        verdict: d.verdict.clone(),
    };
    Ok((outcome, d))
}

/// Runs the lab's specimen (through the cache: a lab run is a run like any
/// other) and writes what the lab records.
fn make_lab(
    rig: &Rig,
    scenario_path: &Path,
    cache: &Path,
    overrides: &[String],
    case: &Case,
    file: &Path,
) -> anyhow::Result<()> {
    let cache = RunCache::open(cache)?;
    let stresses: Vec<Option<f64>> = match rig.keys {
        Some(k) => k.iter().map(|s| Some(*s)).collect(),
        None => vec![None],
    };
    let mut specimen: Option<PathBuf> = None;
    let mut header: Option<Vec<String>> = None;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(case.seed);
    for stress in stresses {
        let mut set = overrides.to_vec();
        if let Some(s) = stress {
            set.push(format!("rig.normal_stress_kpa={s}"));
        }
        let loaded = scenario::load(scenario_path, &set)?;
        let run = cache.run(&loaded, specimen.as_deref(), 1)?;
        if specimen.is_none() {
            specimen = Some(run.dir.join("specimen.bin"));
        }
        let text = std::fs::read_to_string(run.dir.join("series.csv"))?;
        let mut lines = text.lines();
        let head: Vec<String> = lines.next().unwrap_or_default().split(',').map(String::from).collect();
        // The independent variable as the rig declares it.
        let independent = rig_kind(&loaded)?.independent().column();
        let mut keep: Vec<&str> = vec![&independent];
        if rig.keys.is_some() {
            keep.push("target_normal_stress_kPa");
        }
        keep.extend(rig.subsets[case.subset].iter());
        let index: Vec<usize> =
            keep.iter().map(|c| head.iter().position(|h| h == c).expect("a recorded channel")).collect();
        let mut body: Vec<Vec<f64>> =
            lines.map(|l| l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect()).collect();
        if rig.name == "cyclic_box" {
            // A lab records the permanent settlement once per cycle.
            body = per_cycle(&body, index[0]);
        }
        for (column, &k) in index.iter().enumerate().skip(if rig.keys.is_some() { 2 } else { 1 }) {
            let _ = column;
            let (lo, hi) =
                body.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r[k]), hi.max(r[k])));
            let normal = Normal::new(0.0, case.noise * (hi - lo)).expect("a finite noise");
            for r in &mut body {
                r[k] += normal.sample(&mut rng);
            }
        }
        let step = if case.thin { rig.thin } else { 1 };
        rows.extend(body.iter().step_by(step).map(|r| index.iter().map(|&k| r[k]).collect::<Vec<f64>>()));
        header = Some(keep.iter().map(|s| s.to_string()).collect());
    }
    let mut text = header.unwrap_or_default().join(",");
    text.push('\n');
    for r in rows {
        text.push_str(&r.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(","));
        text.push('\n');
    }
    std::fs::write(file, text)?;
    Ok(())
}

/// The rows at whole cycles (the first row at or past each cycle number).
fn per_cycle(body: &[Vec<f64>], cycle: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    let mut next = 1.0;
    for r in body {
        if r[cycle] >= next {
            let mut row = r.clone();
            row[cycle] = next;
            out.push(row);
            next += 1.0;
        }
    }
    out
}

/// The rig's rates, with counts: false positives on the nulls, then the
/// hidden cases split twice, by where they were placed (the first null's
/// limits) and by the limit each case's own diagnosis states.
fn rates(rig: &str, outcomes: &[Outcome], seconds: f64) -> String {
    let nulls: Vec<&Outcome> = outcomes.iter().filter(|o| matches!(o.case.truth, Truth::Null)).collect();
    let flagged = |o: &&&Outcome| matches!(o.kind, Kind::Explained | Kind::PartlyExplained | Kind::NotExplained);
    let fp = nulls.iter().filter(flagged).count();
    let agrees_nulls = nulls.iter().filter(|o| o.kind == Kind::Agrees).count();
    let hidden: Vec<&Outcome> = outcomes.iter().filter(|o| matches!(o.case.truth, Truth::Hidden { .. })).collect();
    let placed = |o: &&Outcome| matches!(o.case.truth, Truth::Hidden { above: true, .. });
    format!(
        "{rig}: false positives {fp}/{} nulls ({:.1} %, 95 % upper bound {:.1} %; agrees {agrees_nulls}, cannot tell {}); \
         by the first null's limits: {}; by each case's own stated limit: {}; wall {seconds:.0} s",
        nulls.len(),
        100.0 * fp as f64 / nulls.len().max(1) as f64,
        100.0 * upper_bound(fp, nulls.len()),
        nulls.iter().filter(|o| o.kind == Kind::CannotTell).count(),
        hidden_rates(&hidden, placed),
        hidden_rates(&hidden, |o: &&Outcome| o.above_own_limit()),
    )
}

/// Rates of hidden cases split by `above` (at or beyond the limit): above
/// it, detected (ranked first and supported), ranked first, interval holds
/// the truth and within the floor after applying; below it, "cannot tell",
/// the hidden effect found anyway, and "agrees" (an error there).
fn hidden_rates(hidden: &[&Outcome], above: impl Fn(&&Outcome) -> bool) -> String {
    let name = |o: &Outcome| match &o.case.truth {
        Truth::Hidden { effect, .. } => effect.clone(),
        Truth::Null => String::new(),
    };
    let found = |o: &&&Outcome| o.supported.contains(&name(o)) && o.first == name(o);
    let (above, below): (Vec<&Outcome>, Vec<&Outcome>) = hidden.iter().partition(|o| above(o));
    let detected: Vec<&&Outcome> = above.iter().filter(found).collect();
    let first = above.iter().filter(|o| o.first == name(o)).count();
    let holds = detected.iter().filter(|o| o.interval_holds == Some(true)).count();
    let floor = detected.iter().filter(|o| o.within_floor).count();
    let cannot = below.iter().filter(|o| o.kind == Kind::CannotTell).count();
    let found_below = below.iter().filter(found).count();
    let agrees_below = below.iter().filter(|o| o.kind == Kind::Agrees).count();
    format!(
        "at/above the limit: detected {}/{} ({:.0} %), ranked first {first}/{}, interval holds the truth {holds}/{} \
         detected, within the floor after applying {floor}/{}; below the limit: cannot tell {cannot}/{}, the hidden \
         effect found anyway {found_below}, agrees {agrees_below}",
        detected.len(),
        above.len(),
        100.0 * detected.len() as f64 / above.len().max(1) as f64,
        above.len(),
        detected.len(),
        detected.len(),
        below.len()
    )
}

/// The one-sided 95 % Clopper-Pearson upper bound of a rate seen `k` times in `n`.
fn upper_bound(k: usize, n: usize) -> f64 {
    if n == 0 {
        return 1.0;
    }
    if k >= n {
        return 1.0;
    }
    // Bisection on p: P(X <= k | n, p) = 0.05.
    let cdf = |p: f64| -> f64 {
        let mut term = (1.0 - p).powi(n as i32);
        let mut sum = term;
        for i in 0..k {
            term *= (n - i) as f64 / (i + 1) as f64 * p / (1.0 - p);
            sum += term;
        }
        sum
    };
    let (mut lo, mut hi) = (k as f64 / n as f64, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) > 0.05 { lo = mid } else { hi = mid }
    }
    hi
}
