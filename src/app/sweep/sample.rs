//! Space-filling samples of the unit cube, seeded and deterministic: a Latin hypercube on
//! ChaCha8 (the same seed gives the same points on every platform and rand version that keeps
//! ChaCha8's stream), and Owen-scrambled Sobol points (`sobol_burley`).

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `points` points of a Latin hypercube in `[0, 1)^dims`: in every dimension each of the
/// `points` equal strata holds exactly one point, placed uniformly within it.
pub fn latin_hypercube(points: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Dimension by dimension (the order of the draws is part of what a seed means).
    let columns: Vec<Vec<f64>> = (0..dims)
        .map(|_| {
            let mut strata: Vec<usize> = (0..points).collect();
            strata.shuffle(&mut rng);
            strata
                .into_iter()
                .map(|s| {
                    let u: f64 = rng.random();
                    (s as f64 + u) / points as f64
                })
                .collect()
        })
        .collect();
    (0..points)
        .map(|p| columns.iter().map(|c| c[p]).collect())
        .collect()
}

/// The first `points` Owen-scrambled Sobol points in `[0, 1)^dims` (at most 65536 points and
/// 256 dimensions: the limits of `sobol_burley`, checked with the sweep file). The values are
/// f32 (24 bits), ample for parameter sampling.
pub fn sobol(points: usize, dims: usize, seed: u32) -> Vec<Vec<f64>> {
    (0..points as u32)
        .map(|i| {
            (0..dims as u32)
                .map(|d| f64::from(sobol_burley::sample(i, d, seed)))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let n = 12;
        let pts = latin_hypercube(n, 3, 7);
        assert_eq!(pts, latin_hypercube(n, 3, 7), "deterministic");
        assert_ne!(pts, latin_hypercube(n, 3, 8), "seeded");
        for d in 0..3 {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[d] * n as f64) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
    }

    #[test]
    fn sobol_is_deterministic_and_balanced() {
        let pts = sobol(16, 2, 3);
        assert_eq!(pts, sobol(16, 2, 3));
        // A (0,m,2)-net: every half of each axis holds half the points.
        for d in 0..2 {
            assert_eq!(pts.iter().filter(|p| p[d] < 0.5).count(), 8);
            assert!(pts.iter().all(|p| (0.0..1.0).contains(&p[d])));
        }
    }
}
