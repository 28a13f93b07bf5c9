//! Variance-based sensitivity: Saltelli's sampling scheme and the
//! Saltelli (2010) first-order and Jansen (1999) total-order estimators,
//! with bootstrap confidence intervals.
//!
//! For `d` parameters and a base sample of `N`, the design holds `N*(d+2)`
//! points in the order SALib uses (`calc_second_order = False`): for each
//! row `j`, the row `A_j`, then `AB^(i)_j` (`A_j` with column `i` taken from
//! `B_j`) for `i = 1..d`, then `B_j`. With the output standardised
//! (`Y = (Y - mean)/std`, as SALib does) and `V = var([f_A, f_B])`:
//!
//! - first order `S_i = mean(f_B * (f_ABi - f_A)) / V` (Saltelli et al. 2010,
//!   Comput. Phys. Commun. 181, 259-270, Table 2 (b));
//! - total order `ST_i = mean((f_A - f_ABi)^2) / (2 V)` (Jansen 1999, same
//!   table (f)).
//!
//! Confidence: the half-width of the 95 % interval, `1.96 * std` over
//! `resamples` bootstrap resamples of the rows (a seeded ChaCha8 stream).

use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// One parameter's indices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SobolIndex {
    /// First-order index `S_i`, dimensionless.
    pub first_order: f64,
    /// Total-order index `ST_i`, dimensionless.
    pub total: f64,
    /// Half-width of the 95 % bootstrap interval of `first_order`.
    pub first_order_conf: f64,
    /// Half-width of the 95 % bootstrap interval of `total`.
    pub total_conf: f64,
}

/// The unit-cube design of Saltelli's scheme: `N*(d+2)` rows of `d`
/// coordinates in `[0, 1)`, from an Owen-scrambled Sobol sequence of `2d`
/// dimensions (`sobol_burley`; `A` from dimensions `0..d`, `B` from `d..2d`).
pub fn saltelli_design(n: usize, d: usize, seed: u32) -> Vec<Vec<f64>> {
    let mut rows = Vec::with_capacity(n * (d + 2));
    for j in 0..n {
        let a: Vec<f64> = (0..d).map(|k| sobol_burley::sample(j as u32, k as u32, seed) as f64).collect();
        let b: Vec<f64> =
            (0..d).map(|k| sobol_burley::sample(j as u32, (d + k) as u32, seed) as f64).collect();
        rows.push(a.clone());
        for i in 0..d {
            let mut ab = a.clone();
            ab[i] = b[i];
            rows.push(ab);
        }
        rows.push(b);
    }
    rows
}

/// Largest base sample [`saltelli_design`] supports (the sequence's index range).
pub const MAX_BASE_SAMPLES: usize = 1 << 16;

/// Largest number of parameters (twice it must be below the sequence's dimensions).
pub const MAX_PARAMETERS: usize = (sobol_burley::NUM_DIMENSIONS as usize) / 2;

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn var(v: &[f64]) -> f64 {
    let m = mean(v);
    v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64
}

/// `(S_i, ST_i)` from rows `rows` of the standardised outputs.
fn estimate(fa: &[f64], fb: &[f64], fab: &[f64], rows: &[usize]) -> (f64, f64) {
    let a: Vec<f64> = rows.iter().map(|&r| fa[r]).collect();
    let b: Vec<f64> = rows.iter().map(|&r| fb[r]).collect();
    let ab: Vec<f64> = rows.iter().map(|&r| fab[r]).collect();
    let both: Vec<f64> = a.iter().chain(&b).copied().collect();
    let v = var(&both);
    if v == 0.0 {
        return (0.0, 0.0);
    }
    let s1 = a.iter().zip(&b).zip(&ab).map(|((a, b), ab)| b * (ab - a)).sum::<f64>() / a.len() as f64 / v;
    let st = a.iter().zip(&ab).map(|(a, ab)| (a - ab) * (a - ab)).sum::<f64>() / a.len() as f64 / (2.0 * v);
    (s1, st)
}

/// The indices of each of `d` parameters from the outputs `y` of
/// [`saltelli_design`]'s points (length `N*(d+2)`, its order), with
/// `resamples` bootstrap resamples seeded by `seed`.
pub fn sobol_indices(y: &[f64], d: usize, resamples: usize, seed: u64) -> Vec<SobolIndex> {
    let step = d + 2;
    let n = y.len() / step;
    let (m, sd) = (mean(y), var(y).sqrt());
    let z: Vec<f64> = y.iter().map(|v| if sd > 0.0 { (v - m) / sd } else { 0.0 }).collect();
    let fa: Vec<f64> = (0..n).map(|j| z[j * step]).collect();
    let fb: Vec<f64> = (0..n).map(|j| z[j * step + d + 1]).collect();
    let all: Vec<usize> = (0..n).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let draws: Vec<Vec<usize>> =
        (0..resamples).map(|_| (0..n).map(|_| rng.random_range(0..n)).collect()).collect();
    (0..d)
        .map(|i| {
            let fab: Vec<f64> = (0..n).map(|j| z[j * step + 1 + i]).collect();
            let (s1, st) = estimate(&fa, &fb, &fab, &all);
            let boot: Vec<(f64, f64)> = draws.iter().map(|r| estimate(&fa, &fb, &fab, r)).collect();
            let sd = |v: Vec<f64>| {
                let m = mean(&v);
                (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len().max(2) - 1) as f64).sqrt()
            };
            SobolIndex {
                first_order: s1,
                total: st,
                first_order_conf: 1.96 * sd(boot.iter().map(|b| b.0).collect()),
                total_conf: 1.96 * sd(boot.iter().map(|b| b.1).collect()),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ishigami and Homma (1990), a = 7, b = 0.1, on `[-pi, pi]^3`.
    fn ishigami(x: &[f64]) -> f64 {
        x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
    }

    /// The estimators on the Ishigami function recover its analytic indices
    /// (S = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437) within their
    /// bootstrap intervals (widened to three half-widths: a 99.7 % check)
    /// and within 0.03 absolute at N = 4096.
    #[test]
    fn ishigami_indices_match_the_analytic_values() {
        let d = 3;
        let pi = std::f64::consts::PI;
        let rows = saltelli_design(4096, d, 7);
        let y: Vec<f64> = rows
            .iter()
            .map(|r| ishigami(&r.iter().map(|u| -pi + 2.0 * pi * u).collect::<Vec<_>>()))
            .collect();
        let idx = sobol_indices(&y, d, 200, 1);
        let exact = [(0.3139, 0.5576), (0.4424, 0.4424), (0.0, 0.2437)];
        for (i, (s, (e1, et))) in idx.iter().zip(exact).enumerate() {
            assert!(
                (s.first_order - e1).abs() < (3.0 * s.first_order_conf).clamp(0.01, 0.03),
                "S{}: {s:?} vs {e1}",
                i + 1
            );
            assert!(
                (s.total - et).abs() < (3.0 * s.total_conf).clamp(0.01, 0.03),
                "ST{}: {s:?} vs {et}",
                i + 1
            );
            assert!(s.first_order_conf > 0.0 && s.first_order_conf < 0.05, "{s:?}");
        }
    }

    #[test]
    fn the_design_has_salibs_order() {
        let rows = saltelli_design(4, 2, 3);
        assert_eq!(rows.len(), 4 * 4);
        for j in 0..4 {
            let (a, ab1, ab2, b) = (&rows[4 * j], &rows[4 * j + 1], &rows[4 * j + 2], &rows[4 * j + 3]);
            assert_eq!((ab1[0], ab1[1]), (b[0], a[1]));
            assert_eq!((ab2[0], ab2[1]), (a[0], b[1]));
            assert!(a.iter().chain(b).all(|u| (0.0..1.0).contains(u)));
        }
    }
}
