//! Curve features taken from fits over windows, never from single samples,
//! so that one or two noisy samples cannot decide them: a local linear fit
//! (tricube weights) for a value, a least-squares line for a slope. Every
//! window holds at least [`MIN_WINDOW_SAMPLES`] samples, widened where the
//! data are thin. A window depends on the abscissae alone, so a simulated
//! curve resampled at the measured abscissae is smoothed exactly as the
//! measured one is, and the two share the smoothing's bias.

use super::metrics::{Peak, mean};
use crate::math::Real;

/// Fewest samples a window holds (a line through two is an interpolation).
pub const MIN_WINDOW_SAMPLES: usize = 3;

/// Fewest samples the initial-stiffness window holds: its slope is the
/// feature, and a line through three noisy samples still swings widely.
pub const MIN_SLOPE_SAMPLES: usize = 4;

/// The local linear estimate of `y` at `at`: a line fitted by weighted least
/// squares to the samples within `half_width` (tricube weights), widened to
/// reach [`MIN_WINDOW_SAMPLES`] samples. None for fewer samples than that.
pub fn local_linear(x: &[Real], y: &[Real], at: Real, half_width: Real) -> Option<Real> {
    if x.len() < MIN_WINDOW_SAMPLES {
        return None;
    }
    let mut distances: Vec<Real> = x.iter().map(|xi| (xi - at).abs()).collect();
    distances.sort_by(Real::total_cmp);
    // Just past the nearest samples that make up the minimum, so their
    // tricube weights stay above zero.
    let h = half_width.max(distances[MIN_WINDOW_SAMPLES - 1] * 1.5).max(Real::MIN_POSITIVE);
    let (mut sw, mut swx, mut swy, mut swxx, mut swxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&xi, &yi) in x.iter().zip(y) {
        let u = (xi - at).abs() / h;
        if u >= 1.0 {
            continue;
        }
        let w = (1.0 - u * u * u).powi(3);
        let dx = xi - at;
        sw += w;
        swx += w * dx;
        swy += w * yi;
        swxx += w * dx * dx;
        swxy += w * dx * yi;
    }
    let determinant = sw * swxx - swx * swx;
    if sw <= 0.0 {
        return None;
    }
    // Intercept of the weighted line at `at`; a window whose samples all sit
    // at one abscissa has no slope, and its weighted mean is the estimate.
    if determinant.abs() <= 1e-12 * sw * swxx.max(Real::MIN_POSITIVE) {
        return Some(swy / sw);
    }
    Some((swxx * swy - swx * swxy) / determinant)
}

/// The local linear estimate at every sample.
pub fn smoothed(x: &[Real], y: &[Real], half_width: Real) -> Option<Vec<Real>> {
    x.iter().map(|&at| local_linear(x, y, at, half_width)).collect()
}

/// Fewest samples the quadratic fit at the peak holds.
const PEAK_SAMPLES: usize = 5;

/// The peak of a curve from a fit: the largest value of the local linear
/// smoothing finds it, and a least-squares parabola through the samples
/// within `half_width` of it (at least five) gives its height and place, so
/// the smoothing does not flatten a sharp peak. Where the parabola has no
/// maximum inside its window, its value at the smoothed maximum.
pub fn smoothed_peak(x: &[Real], y: &[Real], half_width: Real) -> Option<Peak> {
    let s = smoothed(x, y, half_width)?;
    let k = (0..s.len()).reduce(|best, k| if s[k] > s[best] { k } else { best })?;
    let centre = x[k];
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| (x[a] - centre).abs().total_cmp(&(x[b] - centre).abs()));
    let reach = half_width.max(order.get(PEAK_SAMPLES - 1).map_or(0.0, |&i| (x[i] - centre).abs()));
    let picked: Vec<usize> = order.into_iter().filter(|&i| (x[i] - centre).abs() <= reach).collect();
    let Some([a, b, c]) = quadratic(picked.iter().map(|&i| (x[i] - centre, y[i]))) else {
        return Some(Peak { at: centre, value: s[k] });
    };
    let vertex = -b / (2.0 * c);
    if c < 0.0 && vertex.abs() <= reach {
        Some(Peak { at: centre + vertex, value: a + b * vertex + c * vertex * vertex })
    } else {
        Some(Peak { at: centre, value: a })
    }
}

/// Least-squares coefficients [a, b, c] of y = a + b u + c u^2; None when the
/// points do not determine them.
fn quadratic(points: impl Iterator<Item = (Real, Real)>) -> Option<[Real; 3]> {
    // Normal equations, solved by Cramer's rule (3 x 3).
    let mut m = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for (u, v) in points {
        let powers = [1.0, u, u * u];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += powers[i] * powers[j];
            }
            r[i] += powers[i] * v;
        }
    }
    let det = |m: &[[Real; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    if d.abs() <= 1e-12 * m[0][0] * m[1][1] * m[2][2] {
        return None;
    }
    let mut out = [0.0; 3];
    for (k, coefficient) in out.iter_mut().enumerate() {
        let mut replaced = m;
        for i in 0..3 {
            replaced[i][k] = r[i];
        }
        *coefficient = det(&replaced) / d;
    }
    Some(out)
}

/// Least-squares slope of the samples with `from <= x <= to`, the window
/// extended past `to` to hold at least `min_samples`; None where the curve
/// has fewer samples or they do not spread.
pub fn window_slope(x: &[Real], y: &[Real], from: Real, to: Real, min_samples: usize) -> Option<Real> {
    let start = x.partition_point(|&v| v < from);
    let end = x.partition_point(|&v| v <= to).max(start + min_samples);
    if end > x.len() {
        return None;
    }
    super::metrics::slope(&x[start..end], &y[start..end])
}

/// Mean of the samples with `from <= x <= to`, extended past `from`
/// (backwards) to hold at least [`MIN_WINDOW_SAMPLES`].
pub fn window_mean(x: &[Real], y: &[Real], from: Real, to: Real) -> Option<Real> {
    let end = x.partition_point(|&v| v <= to);
    let start = x.partition_point(|&v| v < from).min(end.saturating_sub(MIN_WINDOW_SAMPLES));
    (end > start).then(|| mean(&y[start..end]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, to: Real) -> Vec<Real> {
        (0..n).map(|k| to * k as Real / (n - 1) as Real).collect()
    }

    #[test]
    fn a_line_is_reproduced_exactly_and_noise_is_averaged_out() {
        let x = grid(101, 10.0);
        let line: Vec<Real> = x.iter().map(|v| 3.0 + 2.0 * v).collect();
        for at in [0.0, 2.5, 10.0] {
            assert!((local_linear(&x, &line, at, 1.0).unwrap() - (3.0 + 2.0 * at)).abs() < 1e-9);
        }
        assert!((window_slope(&x, &line, 0.0, 3.0, MIN_SLOPE_SAMPLES).unwrap() - 2.0).abs() < 1e-12);
        // Alternating noise of +-1 cancels in a window of many samples but
        // decides a single sample.
        let noisy: Vec<Real> = line.iter().enumerate().map(|(k, v)| v + if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let at = 5.0;
        let error = (local_linear(&x, &noisy, at, 1.5).unwrap() - (3.0 + 2.0 * at)).abs();
        assert!(error < 0.15, "windowed error {error}, a single sample's is 1");
    }

    #[test]
    fn thin_data_widen_the_window_to_three_samples() {
        let x = [0.0, 4.0, 8.0, 12.0];
        let y = [0.0, 4.0, 8.0, 12.0];
        // Half-width 0.5 holds one sample; widened it still fits the line.
        assert!((local_linear(&x, &y, 6.0, 0.5).unwrap() - 6.0).abs() < 1e-9);
        assert_eq!(local_linear(&x[..2], &y[..2], 1.0, 0.5), None);
        assert!((window_slope(&x, &y, 0.0, 0.1, 3).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(window_slope(&x, &y, 4.0, 4.0, 4), None, "only three samples from x = 4 on");
    }

    #[test]
    fn the_peak_of_a_parabola_is_found_between_samples() {
        let x = grid(41, 10.0);
        let y: Vec<Real> = x.iter().map(|v| 7.0 - (v - 3.1) * (v - 3.1)).collect();
        let p = smoothed_peak(&x, &y, 0.6).unwrap();
        assert!((p.at - 3.1).abs() < 1e-9 && (p.value - 7.0).abs() < 1e-9, "{p:?}");
    }
}
