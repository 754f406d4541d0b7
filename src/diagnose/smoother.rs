//! The prediction of an effect whose trials each ran on a specimen of their
//! own (a "smoothed" family): the specimens' mean plus, on each side of
//! "off", a fit to the trials' departures from it, so that no one trial's
//! specimen makes the prediction. Per side the fit is either the
//! least-squares line through the origin or a local line (Gaussian kernel,
//! the specimens' mean at the origin among its points), whichever predicts
//! each trial best from the others (leave-one-out), preferring the line
//! unless a local fit is better by more than its own standard error
//! (Breiman's one-standard-error rule): a flexible fit through single
//! specimens mimics other effects' patterns (measured: a quadratic across
//! both sides made wall friction explain lower stone friction on the quick
//! shear box), but a response that bends, such as the cyclic box's wall
//! friction (settlement 71 mm at 0, 42 mm at 0.12, ~20 mm from 0.2 to 0.4:
//! the sleeper runs out of travel), is mispredicted by a line near its end
//! (stop 21's benchmark: both labs at wall friction 0.047 were put on stone
//! friction, whose trials fitted them better than wall friction's line).
//!
//! Weights are per profile point and per node, so that a prediction is
//! `mean + sum_k w_k (node_k - mean)`.

use super::linalg::Matrix;
use crate::math::Real;

/// Kernel widths tried for a local fit, as fractions of a side's span.
const BANDWIDTHS: [Real; 3] = [0.5, 0.3, 0.2];

/// How one side of "off" is fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideFit {
    /// +1 above "off", -1 below.
    pub side: Real,
    /// The kernel's width on the axis; None for the line through the origin.
    pub bandwidth: Option<Real>,
    /// How far the fit strays from its trials beyond their scatter, as a
    /// share of a specimen's variance (see [`side_misfit`]).
    pub misfit: Real,
}

/// The fits of both sides of an effect's trials.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoother {
    origin: Real,
    specimens: usize,
    sides: Vec<SideFit>,
}

/// The nodes' data the fits use: axis coordinates (ascending, "off" among
/// them), each node's features, the specimens behind each, the specimens'
/// mean (of `specimens`) and its precision.
pub struct Trials<'a> {
    pub xs: &'a [Real],
    pub features: &'a [&'a [Real]],
    pub counts: &'a [usize],
    pub origin: Real,
    pub mean: &'a [Real],
    pub specimens: usize,
    pub precision: &'a Matrix,
}

impl Smoother {
    /// Chooses each side's fit by leave-one-out prediction of its trials.
    pub fn choose(t: &Trials) -> Smoother {
        let sides = [-1.0, 1.0].into_iter().map(|side| choose_side(t, side)).collect();
        Smoother { origin: t.origin, specimens: t.specimens, sides }
    }

    /// The worse side's misfit.
    pub fn misfit(&self) -> Real {
        self.sides.iter().map(|s| s.misfit).fold(0.0, Real::max)
    }

    pub fn sides(&self) -> &[SideFit] {
        &self.sides
    }

    /// The weight of each node in the prediction at each of `points`
    /// (axis coordinates); 0 for "off" itself and for the other side.
    pub fn weights(&self, xs: &[Real], counts: &[usize], points: &[Real]) -> Vec<Vec<Real>> {
        points
            .iter()
            .map(|&x| {
                let mut w = vec![0.0; xs.len()];
                let Some(fit) = self.sides.iter().find(|s| (x - self.origin) * s.side > 0.0) else { return w };
                let on: Vec<usize> = (0..xs.len()).filter(|&k| (xs[k] - self.origin) * fit.side > 0.0).collect();
                let u: Vec<Real> = on.iter().map(|&k| xs[k] - self.origin).collect();
                let c: Vec<Real> = on.iter().map(|&k| counts[k] as Real).collect();
                for (k, v) in on.iter().zip(weights_at(x - self.origin, &u, &c, self.specimens, fit.bandwidth)) {
                    w[*k] = v;
                }
                w
            })
            .collect()
    }
}

/// The fit of one side: the line, or the widest local fit whose
/// leave-one-out score is within one standard error of the best.
fn choose_side(t: &Trials, side: Real) -> SideFit {
    let on: Vec<usize> = (0..t.xs.len()).filter(|&k| (t.xs[k] - t.origin) * side > 0.0).collect();
    let line = SideFit { side, bandwidth: None, misfit: 0.0 };
    if on.len() < 2 {
        // One trial has no other to be predicted from.
        return line;
    }
    let span = on.iter().map(|&k| (t.xs[k] - t.origin).abs()).fold(0.0, Real::max);
    let candidates: Vec<Option<Real>> =
        std::iter::once(None).chain(BANDWIDTHS.iter().map(|b| Some(b * span))).collect();
    let scored: Vec<(Option<Real>, LeaveOneOut)> =
        candidates.into_iter().map(|h| (h, leave_one_out(t, &on, h))).collect();
    let best = scored.iter().map(|(_, s)| s).min_by(|a, b| a.score.total_cmp(&b.score)).expect("candidates");
    let limit = best.score + best.standard_error;
    let (bandwidth, _) = scored.iter().find(|(_, s)| s.score <= limit).expect("the best is within its own limit");
    SideFit { side, bandwidth: *bandwidth, misfit: side_misfit(t, &on, *bandwidth) }
}

/// How far a side's fit strays from its trials beyond their scatter, as a
/// share of a specimen's variance: with residuals r_k of the fit through
/// all of them (K trials of c_k specimens), sum_k c_k r_k' P r_k / p less
/// what scatter alone gives it, sum_k c_k ((1 - w_kk)^2 / c_k +
/// sum_{j != k} w_kj^2 / c_j) (K - 1 for the line), spread over the side's
/// specimens, at least 0. In-sample, not left-one-out: leaving out the
/// end trial makes any fit extrapolate, which says little of how it
/// predicts within the range.
fn side_misfit(t: &Trials, on: &[usize], bandwidth: Option<Real>) -> Real {
    let p = t.mean.len() as Real;
    let u: Vec<Real> = on.iter().map(|&j| t.xs[j] - t.origin).collect();
    let c: Vec<Real> = on.iter().map(|&j| t.counts[j] as Real).collect();
    let (mut observed, mut expected) = (0.0, 0.0);
    for (a, &k) in on.iter().enumerate() {
        let w = weights_at(u[a], &u, &c, t.specimens, bandwidth);
        let residual: Vec<Real> = (0..t.mean.len())
            .map(|i| {
                let fitted: Real = on.iter().zip(&w).map(|(&j, wj)| wj * (t.features[j][i] - t.mean[i])).sum();
                t.features[k][i] - t.mean[i] - fitted
            })
            .collect();
        observed += c[a] * t.precision.quadratic(&residual) / p;
        let others: Real = (0..on.len()).filter(|&b| b != a).map(|b| w[b] * w[b] / c[b]).sum();
        expected += c[a] * ((1.0 - w[a]).powi(2) / c[a] + others);
    }
    ((observed - expected) / c.iter().sum::<Real>()).max(0.0)
}

/// How well a fit predicts each trial of a side from the others.
struct LeaveOneOut {
    /// Sum over trials of the residual's size over the variance scatter
    /// gives it (each term about 1 where the fit is right).
    score: Real,
    /// That sum's standard error (from its terms' spread).
    standard_error: Real,
}

fn leave_one_out(t: &Trials, on: &[usize], bandwidth: Option<Real>) -> LeaveOneOut {
    let p = t.mean.len() as Real;
    let n = t.specimens as Real;
    let mut ratios = Vec::new();
    for &k in on {
        let others: Vec<usize> = on.iter().copied().filter(|&j| j != k).collect();
        let u: Vec<Real> = others.iter().map(|&j| t.xs[j] - t.origin).collect();
        let c: Vec<Real> = others.iter().map(|&j| t.counts[j] as Real).collect();
        let w = weights_at(t.xs[k] - t.origin, &u, &c, t.specimens, bandwidth);
        let residual: Vec<Real> = (0..t.mean.len())
            .map(|i| {
                let predicted: Real = others.iter().zip(&w).map(|(&j, wj)| wj * (t.features[j][i] - t.mean[i])).sum();
                t.features[k][i] - t.mean[i] - predicted
            })
            .collect();
        let sum_w: Real = w.iter().sum();
        let variance = 1.0 / t.counts[k] as Real
            + (1.0 - sum_w).powi(2) / n
            + w.iter().zip(&c).map(|(wj, cj)| wj * wj / cj).sum::<Real>();
        let size = t.precision.quadratic(&residual) / p;
        ratios.push(size / variance);
    }
    let count = ratios.len() as Real;
    let score: Real = ratios.iter().sum();
    let mean = score / count;
    let spread = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<Real>() / (count - 1.0).max(1.0)).sqrt();
    LeaveOneOut { score, standard_error: spread * count.sqrt() }
}

/// The weights of points at `u` (with `c` specimens each, one side of the
/// origin) in the fit's prediction at `at`: for the line through the
/// origin, least squares weighted by specimens; for a local line, kernel-
/// and specimen-weighted least squares with the origin (the specimens' mean,
/// of `specimens`, departure 0) as a point too, falling back to a local
/// mean where the points cannot set a slope.
fn weights_at(at: Real, u: &[Real], c: &[Real], specimens: usize, bandwidth: Option<Real>) -> Vec<Real> {
    match bandwidth {
        None => {
            let sum_sq: Real = u.iter().zip(c).map(|(u, c)| c * u * u).sum();
            if sum_sq > 0.0 { u.iter().zip(c).map(|(u, c)| at * c * u / sum_sq).collect() } else { vec![0.0; u.len()] }
        }
        Some(h) => {
            let kernel = |v: Real| (-0.5 * ((v - at) / h).powi(2)).exp();
            let origin = specimens as Real * kernel(0.0);
            let s: Vec<Real> = u.iter().zip(c).map(|(&v, c)| c * kernel(v)).collect();
            let s0 = origin + s.iter().sum::<Real>();
            let s1 = origin * (0.0 - at) + s.iter().zip(u).map(|(s, v)| s * (v - at)).sum::<Real>();
            let s2 = origin * at * at + s.iter().zip(u).map(|(s, v)| s * (v - at) * (v - at)).sum::<Real>();
            let det = s0 * s2 - s1 * s1;
            if det > 1e-12 * s0 * s2 && s0 > 0.0 {
                s.iter().zip(u).map(|(s, v)| s * (s2 - (v - at) * s1) / det).collect()
            } else if s0 > 0.0 {
                s.iter().map(|s| s / s0).collect()
            } else {
                vec![0.0; u.len()]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One feature of unit scatter, six trials a side at u = 0.5 ... 3 with
    /// one specimen each, about a mean of n = 1e9 specimens (its own error
    /// vanishes).
    fn trials(y: impl Fn(Real) -> Real) -> (Vec<Real>, Vec<Vec<Real>>) {
        let xs: Vec<Real> = (-6..=6).map(|k| 0.5 * k as Real).collect();
        let f = xs.iter().map(|&u| vec![y(u)]).collect();
        (xs, f)
    }

    fn choose(xs: &[Real], f: &[Vec<Real>]) -> Smoother {
        let refs: Vec<&[Real]> = f.iter().map(|v| v.as_slice()).collect();
        let precision = Matrix::diagonal(&[1.0]);
        Smoother::choose(&Trials {
            xs,
            features: &refs,
            counts: &vec![1; xs.len()],
            origin: 0.0,
            mean: &[0.0],
            specimens: 1_000_000_000,
            precision: &precision,
        })
    }

    /// A straight response keeps the line on both sides and leaves no
    /// misfit (exact: the line reproduces every trial; the excess is
    /// clipped at 0 since scatter alone would give the residuals K - 1
    /// specimen variances).
    #[test]
    fn a_straight_response_keeps_the_line() {
        let (xs, f) = trials(|u| 2.0 * u);
        let s = choose(&xs, &f);
        assert!(s.sides().iter().all(|side| side.bandwidth.is_none()), "{s:?}");
        assert_eq!(s.misfit(), 0.0);
    }

    /// A response that is flat and then climbs steeply near the end of one
    /// side (20 specimen deviations over its last 1.5 units, like the
    /// cyclic box's wall friction near 0) takes a local fit there, which
    /// predicts a point between the last trials within 10 % of the curve
    /// (the line misses it by ~40 %), and keeps the line on the straight side.
    #[test]
    fn a_bent_response_takes_a_local_fit_that_follows_it() {
        let curve = |u: Real| if u > 1.5 { 20.0 * (u - 1.5) / 1.5 } else { 0.0 };
        let (xs, f) = trials(|u| if u > 0.0 { curve(u) } else { -u });
        let s = choose(&xs, &f);
        let above = s.sides().iter().find(|side| side.side > 0.0).expect("a side above");
        assert!(above.bandwidth.is_some(), "{s:?}");
        let below = s.sides().iter().find(|side| side.side < 0.0).expect("a side below");
        assert!(below.bandwidth.is_none(), "{s:?}");
        let at = 2.75;
        let w = &s.weights(&xs, &vec![1; xs.len()], &[at])[0];
        let predicted: Real = w.iter().zip(&f).map(|(w, f)| w * f[0]).sum();
        assert!((predicted - curve(at)).abs() < 0.1 * curve(at), "{predicted} against {}", curve(at));
    }

    /// The line's misfit, three trials at u = 1, 2, 3 bent as y = c u^2:
    /// the line through the origin, y = 36 c / 14 u, leaves residuals whose
    /// squares sum to 38/7 c^2 (by hand); scatter alone gives K - 1 = 2, so
    /// at c = 1/2 (1.357) none, at c = 1 (38/7 - 2) / 3 = 1.143 specimen
    /// variances; a straight side leaves none.
    #[test]
    fn the_line_misfit_counts_only_the_bend_beyond_the_scatter() {
        let precision = Matrix::diagonal(&[1.0]);
        let xs = [0.0, 1.0, 2.0, 3.0];
        let misfit = |y: &dyn Fn(Real) -> Real| {
            let f: Vec<Vec<Real>> = xs.iter().map(|&u| vec![y(u)]).collect();
            let refs: Vec<&[Real]> = f.iter().map(|v| v.as_slice()).collect();
            let t = Trials {
                xs: &xs,
                features: &refs,
                counts: &[1, 1, 1, 1],
                origin: 0.0,
                mean: &[0.0],
                specimens: 1_000_000_000,
                precision: &precision,
            };
            side_misfit(&t, &[1, 2, 3], None)
        };
        assert_eq!(misfit(&|u| 2.0 * u), 0.0);
        assert_eq!(misfit(&|u| 0.5 * u * u), 0.0);
        let bent = misfit(&|u| u * u);
        assert!((bent - (38.0 / 7.0 - 2.0) / 3.0).abs() < 1e-6, "{bent}");
    }

    /// The local weights at a trial's own coordinate, with the trial among
    /// the points and a narrow kernel, come close to picking that trial
    /// alone, and weights of a local line reproduce a straight line exactly.
    #[test]
    fn local_weights_reproduce_lines() {
        let u = [0.5, 1.0, 1.5, 2.0];
        let c = [1.0, 1.0, 4.0, 1.0];
        for h in [0.3, 1.0, 10.0] {
            let w = weights_at(1.25, &u, &c, 25, Some(h));
            let line: Real = w.iter().zip(&u).map(|(w, u)| w * (3.0 * u)).sum();
            assert!((line - 3.75).abs() < 1e-9, "h {h}: {line}");
        }
        let w = weights_at(1.5, &u, &c, 25, Some(0.05));
        assert!((w[2] - 1.0).abs() < 1e-3, "{w:?}");
    }
}
