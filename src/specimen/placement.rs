//! Placing new stones without overlap: random positions with non-overlapping
//! bounding spheres (as LIGGGHTS `insert/pack`), or a jittered lattice filled
//! layer by layer from the bottom (as the peers' `make_lattice.py`).

use crate::math::{Quat, Real, Vec3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// Attempts per stone before random placement gives up.
const MAX_ATTEMPTS: usize = 20_000;

/// Why stones could not be placed.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementError {
    pub placed: usize,
    pub requested: usize,
    /// Solid fraction of the bounding spheres asked for in the region.
    pub fraction: Real,
}

impl std::fmt::Display for PlacementError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "only {} of {} stones fit: their bounding spheres would fill {:.0} % of the region (random placement manages about 30 %, a lattice about 50 %); enlarge the region or lower the count",
            self.placed,
            self.requested,
            100.0 * self.fraction
        )
    }
}

/// Random centres in [lo, hi] for stones of the given bounding radii (each
/// bounding sphere inside the region, none overlapping another or `existing`).
///
/// The stones are placed in the order given; where that jams (a crowded
/// region, a wide grading), they are placed again largest first, which
/// packs random sequential placement tighter (small stones fill the gaps
/// the large leave). Placements that succeed in the given order keep it, so
/// the specimens of every seed that fills are unchanged.
pub fn random_positions(
    rng: &mut ChaCha8Rng,
    lo: Vec3,
    hi: Vec3,
    radii: &[Real],
    existing: &[(Vec3, Real)],
) -> Result<Vec<Vec3>, PlacementError> {
    let given: Vec<usize> = (0..radii.len()).collect();
    let first = match place_in_order(rng, lo, hi, radii, existing, &given) {
        Ok(positions) => return Ok(positions),
        Err(placed) => placed,
    };
    let mut largest_first = given;
    largest_first.sort_by(|&a, &b| radii[b].total_cmp(&radii[a]));
    place_in_order(rng, lo, hi, radii, existing, &largest_first).map_err(|placed| PlacementError {
        placed: placed.max(first),
        requested: radii.len(),
        fraction: fraction(lo, hi, radii),
    })
}

/// Places the stones in `order`; Err holds how many fitted before one did not.
fn place_in_order(
    rng: &mut ChaCha8Rng,
    lo: Vec3,
    hi: Vec3,
    radii: &[Real],
    existing: &[(Vec3, Real)],
    order: &[usize],
) -> Result<Vec<Vec3>, usize> {
    let r_max = radii.iter().chain(existing.iter().map(|(_, r)| r)).cloned().fold(0.0, Real::max);
    let cell = 2.0 * r_max.max(1e-9);
    let mut grid: HashMap<[i64; 3], Vec<(Vec3, Real)>> = HashMap::new();
    let key = |p: Vec3| [(p.x / cell).floor() as i64, (p.y / cell).floor() as i64, (p.z / cell).floor() as i64];
    for &(p, r) in existing {
        grid.entry(key(p)).or_default().push((p, r));
    }
    let mut out = vec![Vec3::ZERO; radii.len()];
    for (count, &stone) in order.iter().enumerate() {
        let r = radii[stone];
        let (a, b) = (lo + Vec3::splat(r), hi - Vec3::splat(r));
        let mut placed = None;
        if a.x <= b.x && a.y <= b.y && a.z <= b.z {
            for _ in 0..MAX_ATTEMPTS {
                let p =
                    Vec3::new(rng.random_range(a.x..=b.x), rng.random_range(a.y..=b.y), rng.random_range(a.z..=b.z));
                let k = key(p);
                let clear = (-1..=1).all(|dx| {
                    (-1..=1).all(|dy| {
                        (-1..=1).all(|dz| {
                            grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz])
                                .is_none_or(|cell| cell.iter().all(|(q, rq)| p.distance(*q) >= r + rq))
                        })
                    })
                });
                if clear {
                    placed = Some(p);
                    break;
                }
            }
        }
        let Some(p) = placed else { return Err(count) };
        grid.entry(key(p)).or_default().push((p, r));
        out[stone] = p;
    }
    Ok(out)
}

/// Centres on a cubic lattice of pitch 2 r_max + gap, filled layer by layer
/// from the bottom of [lo, hi], each jittered by up to `jitter` per axis.
pub fn lattice_positions(
    rng: &mut ChaCha8Rng,
    lo: Vec3,
    hi: Vec3,
    radii: &[Real],
    gap: Real,
    jitter: Real,
) -> Result<Vec<Vec3>, PlacementError> {
    let r_max = radii.iter().cloned().fold(0.0, Real::max);
    let pitch = 2.0 * r_max + gap;
    let n = |extent: Real| ((extent - gap) / pitch).floor().max(0.0) as usize;
    let (nx, ny, nz) = (n(hi.x - lo.x), n(hi.y - lo.y), n(hi.z - lo.z));
    if nx * ny * nz < radii.len() {
        return Err(PlacementError { placed: nx * ny * nz, requested: radii.len(), fraction: fraction(lo, hi, radii) });
    }
    let origin = lo + Vec3::splat(0.5 * gap + r_max);
    Ok((0..radii.len())
        .map(|k| {
            let (i, j, l) = (k % nx, (k / nx) % ny, k / (nx * ny));
            let offset = Vec3::new(
                rng.random_range(-jitter..=jitter),
                rng.random_range(-jitter..=jitter),
                rng.random_range(-jitter..=jitter),
            );
            origin + pitch * Vec3::new(i as Real, j as Real, l as Real) + offset
        })
        .collect())
}

/// A uniformly distributed random rotation (Shoemake's method).
pub fn random_orientation(rng: &mut ChaCha8Rng) -> Quat {
    let (u1, u2, u3): (Real, Real, Real) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    Quat::from_xyzw(a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos()).normalize()
}

fn fraction(lo: Vec3, hi: Vec3, radii: &[Real]) -> Real {
    let volume = (hi - lo).x * (hi - lo).y * (hi - lo).z;
    radii.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)).sum::<Real>() / volume.max(Real::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn random_positions_never_overlap_and_stay_inside() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let radii: Vec<Real> = (0..150).map(|k| 0.01 + 0.005 * (k % 4) as Real).collect();
        let (lo, hi) = (Vec3::ZERO, Vec3::new(0.3, 0.3, 0.3));
        let p = random_positions(&mut rng, lo, hi, &radii, &[]).unwrap();
        for i in 0..p.len() {
            assert!(
                (p[i] - Vec3::splat(radii[i])).min_element() >= -1e-12
                    && (p[i] + Vec3::splat(radii[i])).max_element() <= 0.3 + 1e-12
            );
            for j in i + 1..p.len() {
                assert!(p[i].distance(p[j]) >= radii[i] + radii[j]);
            }
        }
    }

    /// A wide grading (25 stones of 18 mm radius among 300 of 5 mm, 23 % of
    /// the region) jams in random order, where a late large stone finds no
    /// room, and places largest first.
    #[test]
    fn a_jammed_random_order_is_placed_largest_first() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let radii: Vec<Real> = (0..325).map(|k| if k % 13 == 6 { 0.018 } else { 0.005 }).collect();
        let hi = Vec3::new(0.15, 0.15, 0.15);
        let given: Vec<usize> = (0..radii.len()).collect();
        assert!(place_in_order(&mut ChaCha8Rng::seed_from_u64(5), Vec3::ZERO, hi, &radii, &[], &given).is_err());
        let p = random_positions(&mut rng, Vec3::ZERO, hi, &radii, &[]).unwrap();
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                assert!(p[i].distance(p[j]) >= radii[i] + radii[j]);
            }
        }
    }

    #[test]
    fn too_many_stones_is_an_error_not_a_hang() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let err = random_positions(&mut rng, Vec3::ZERO, Vec3::splat(0.1), &[0.02; 200], &[]).unwrap_err();
        assert!(err.placed < 200 && err.fraction > 1.0);
    }
}
