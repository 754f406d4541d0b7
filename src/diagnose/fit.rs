//! Fitting one effect's strength: a coarse scan of its range, then
//! successive parabolic interpolation around the best point (a misfit is
//! near-quadratic about its minimum, as chi-square is), on the effect's
//! scale; whole levels are all tried.

use super::effect::Scale;

/// The strengths tried and the best one.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Fit {
    pub best: f64,
    pub error: f64,
    /// (strength, error) of every evaluation, in order.
    pub trials: Vec<(f64, f64)>,
}

/// Points of the coarse scan (ends included).
const SCAN: usize = 4;
/// Refinement evaluations after the scan.
const REFINE: usize = 3;

/// Minimises `error(strength)` over [lo, hi] on `scale`; failed evaluations
/// count as infinite error.
pub fn fit(lo: f64, hi: f64, scale: Scale, mut error: impl FnMut(f64) -> Option<f64>) -> Fit {
    let (to, from) = (|x| scale.to_axis(x), |x| scale.from_axis(x));
    // Trials on the fit's scale.
    let mut trials: Vec<(f64, f64)> = Vec::new();
    let mut eval = |x: f64, trials: &mut Vec<(f64, f64)>| trials.push((x, error(from(x)).unwrap_or(f64::INFINITY)));
    if scale == Scale::Levels {
        for level in lo.round() as i64..=hi.round() as i64 {
            eval(level as f64, &mut trials);
        }
    } else {
        let (a, b) = (to(lo), to(hi));
        for k in 0..SCAN {
            eval(a + (b - a) * k as f64 / (SCAN - 1) as f64, &mut trials);
        }
        for _ in 0..REFINE {
            let next = next_point(&trials, (b - a) / (SCAN - 1) as f64);
            eval(next, &mut trials);
        }
    }
    Fit::from_trials(trials.into_iter().map(|(x, e)| (from(x), e)).collect(), lo)
}

/// The next strength to try: the vertex of the parabola through the best
/// trial and its neighbours, or, where that is not a minimum inside their
/// bracket (or nearly repeats a trial), the middle of the wider side.
fn next_point(trials: &[(f64, f64)], scan_step: f64) -> f64 {
    let mut sorted = trials.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let k = (0..sorted.len()).min_by(|&i, &j| sorted[i].1.total_cmp(&sorted[j].1)).unwrap_or(0);
    let (x1, e1) = sorted[k];
    let left = k.checked_sub(1).map(|i| sorted[i]);
    let right = sorted.get(k + 1).copied();
    let (Some((x0, e0)), Some((x2, e2))) = (left, right) else {
        // Best at an end: halve the step towards the inside.
        let inner = left.or(right).map_or(x1 + scan_step, |p| p.0);
        return 0.5 * (x1 + inner);
    };
    let middle_of_wider = if x2 - x1 > x1 - x0 { 0.5 * (x1 + x2) } else { 0.5 * (x0 + x1) };
    if !(e0.is_finite() && e2.is_finite()) {
        return middle_of_wider;
    }
    let p = (x1 - x0).powi(2) * (e1 - e2) - (x1 - x2).powi(2) * (e1 - e0);
    let q = (x1 - x0) * (e1 - e2) - (x1 - x2) * (e1 - e0);
    let vertex = x1 - 0.5 * p / q;
    let min_gap = 0.02 * (x2 - x0);
    let repeats = sorted.iter().any(|t| (t.0 - vertex).abs() < min_gap);
    // q < 0 here means the parabola opens upwards (x0 < x1 < x2).
    if q < 0.0 && vertex > x0 && vertex < x2 && !repeats { vertex } else { middle_of_wider }
}

impl Fit {
    /// The fit that (strength, error) `trials` show: the best of them
    /// (`fallback` with infinite error where there are none).
    pub fn from_trials(trials: Vec<(f64, f64)>, fallback: f64) -> Fit {
        let (best, error) =
            trials.iter().cloned().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or((fallback, f64::INFINITY));
        Fit { best, error, trials }
    }

    /// The strengths the data cannot tell from the best: where the misfit
    /// stays within `tolerance` of its minimum, the crossings interpolated
    /// between neighbouring trials (on the fit's scale) and the range's ends
    /// taken where the misfit never rises that far.
    pub fn interval(&self, lo: f64, hi: f64, scale: Scale, tolerance: f64) -> (f64, f64) {
        let (to, from) = (|x| scale.to_axis(x), |x| scale.from_axis(x));
        let mut trials: Vec<(f64, f64)> = self.trials.iter().map(|&(x, e)| (to(x), e)).collect();
        trials.sort_by(|a, b| a.0.total_cmp(&b.0));
        let limit = self.error + tolerance;
        let Some(best) = trials.iter().position(|t| t.0 == to(self.best)) else { return (lo, hi) };
        let crossing = |inside: (f64, f64), outside: (f64, f64)| {
            if scale == Scale::Levels || !outside.1.is_finite() {
                return inside.0;
            }
            inside.0 + (outside.0 - inside.0) * (limit - inside.1) / (outside.1 - inside.1)
        };
        let mut left = to(lo);
        for k in (0..best).rev() {
            if trials[k].1 > limit {
                left = crossing(trials[k + 1], trials[k]);
                break;
            }
        }
        let mut right = to(hi);
        for k in best + 1..trials.len() {
            if trials[k].1 > limit {
                right = crossing(trials[k - 1], trials[k]);
                break;
            }
        }
        (from(left), from(right))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_parabola_within_its_bracket() {
        let f = fit(0.0, 0.5, Scale::Linear, |x| Some((x - 0.2f64).powi(2)));
        assert!((f.best - 0.2).abs() < 0.01, "{f:?}");
        assert_eq!(f.trials.len(), SCAN + REFINE);
        let g = fit(1e4, 1e8, Scale::Log, |x| Some((x.ln() - 1e6f64.ln()).powi(2)));
        assert!((g.best.ln() - 1e6f64.ln()).abs() < 0.1, "{g:?}");
        let edge = fit(0.0, 0.5, Scale::Linear, |x| Some((x - 0.6f64).powi(2)));
        assert_eq!(edge.best, 0.5, "a minimum beyond the range: its end, {edge:?}");
        let h = fit(0.0, 2.0, Scale::Levels, |x| Some((x - 1.0).abs()));
        assert_eq!(h.best, 1.0);
    }

    #[test]
    fn interval_spans_the_strengths_within_the_tolerance() {
        let f = Fit { best: 0.5, error: 0.0, trials: vec![(0.0, 4.0), (0.25, 1.0), (0.5, 0.0), (1.0, 0.5)] };
        let (lo, hi) = f.interval(0.0, 1.0, Scale::Linear, 2.0);
        // Between 0 (4) and 0.25 (1) the misfit crosses 2 at a third of the way.
        assert!((lo - 0.25 * 2.0 / 3.0).abs() < 1e-12, "{lo}");
        assert_eq!(hi, 1.0, "never rises above 2 on the right: the range's end");
        let g = Fit { best: 2.0, error: 0.0, trials: vec![(0.0, 9.0), (1.0, 0.5), (2.0, 0.0), (3.0, 5.0)] };
        assert_eq!(g.interval(0.0, 3.0, Scale::Levels, 1.0), (1.0, 2.0));
    }
}
