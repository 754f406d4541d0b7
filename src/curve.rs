//! Sampled curves y(x) of non-decreasing x: linear interpolation, windows,
//! trapezoid areas and LRF3.5. Below both the rigs (which summarise their own
//! curves, the push test its LRF3.5) and the comparison (which aligns and
//! scores curves), so that neither needs the other.

use crate::math::Real;

/// `y` at `at` by linear interpolation on non-decreasing `x`; None outside
/// `[x[0], x[last]]`. At an abscissa held by several rows, the first row's
/// value.
pub fn interpolate(x: &[Real], y: &[Real], at: Real) -> Option<Real> {
    let k = x.partition_point(|&v| v < at);
    if k == x.len() {
        return None;
    }
    if x[k] == at {
        return Some(y[k]);
    }
    if k == 0 {
        return None;
    }
    let t = (at - x[k - 1]) / (x[k] - x[k - 1]);
    Some(y[k - 1] + t * (y[k] - y[k - 1]))
}

/// The samples of (non-decreasing) `x`, `y` with `from <= x <= to`.
pub fn window<'a>(x: &'a [Real], y: &'a [Real], from: Real, to: Real) -> (&'a [Real], &'a [Real]) {
    let start = x.partition_point(|&v| v < from);
    let end = x.partition_point(|&v| v <= to);
    let end = end.max(start);
    (&x[start..end], &y[start..end])
}

/// Trapezoid area under `y(x)` from `from` to `to`, interpolating the ends;
/// None unless the curve spans `[from, to]`.
pub fn area(x: &[Real], y: &[Real], from: Real, to: Real) -> Option<Real> {
    let start = interpolate(x, y, from)?;
    let end = interpolate(x, y, to)?;
    let (inner_x, inner_y) = window(x, y, from, to);
    let mut points = vec![(from, start)];
    points.extend(inner_x.iter().zip(inner_y).filter(|(xi, _)| **xi > from && **xi < to).map(|(&xi, &yi)| (xi, yi)));
    points.push((to, end));
    Some(points.windows(2).map(|p| 0.5 * (p[1].0 - p[0].0) * (p[0].1 + p[1].1)).sum())
}

/// The push displacement LRF3.5 integrates to.
pub const LRF_DISPLACEMENT_MM: Real = 3.5;

/// LRF3.5 (kN mm, which is N m): area under lateral force (kN) against
/// displacement (mm) from 0 (or the first sample, if later) to 3.5 mm.
/// None when the curve stops short of 3.5 mm.
pub fn lrf35(displacement_mm: &[Real], force_kn: &[Real]) -> Option<Real> {
    let from = displacement_mm.first()?.max(0.0);
    area(displacement_mm, force_kn, from, LRF_DISPLACEMENT_MM)
}
