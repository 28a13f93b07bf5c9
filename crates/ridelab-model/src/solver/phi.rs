//! The matrix exponential and the phi-functions of exponential integrators.
//!
//! `phi_0(Z) = e^Z`, `phi_k(Z) = sum_{j>=0} Z^j/(j+k)!`, so that
//! `phi_k(Z) = (phi_{k-1}(Z) - I/(k-1)!) Z^-1` where `Z` is invertible and
//! `h*phi_k(hA)` are the weights of exponential quadrature:
//! `int_0^h e^{(h-s)A} s^{k-1}/(k-1)! ds = h^k phi_k(hA)`.
//!
//! Method: scaling and modified squaring (B. Skaflestad, W. M. Wright, "The
//! scaling and modified squaring method for matrix functions related to the
//! exponential", Appl. Numer. Math. 59 (2009) 783-799): the functions are
//! summed as truncated Taylor series at `Z/2^s` with `||Z/2^s||_1 <= 1/2`
//! (16 terms of `phi_3`, the others by `phi_{k-1} = Z phi_k + I/(k-1)!`:
//! truncation below 2e-22), then doubled `s` times with
//! `e^{2Z} = (e^Z)^2` and
//! `phi_k(2Z) = 2^-k (e^Z phi_k(Z) + sum_{j=1..k} phi_j(Z)/(k-j)!)`.
//! The second-to-last doubling level gives the functions at `Z/2` for free.

use faer::Mat;

/// `[e^Z, phi_1(Z), phi_2(Z), phi_3(Z)]` at `Z/2` and at `Z`.
#[derive(Debug, Clone)]
pub struct PhiPair {
    /// At `Z/2`.
    pub half: [Mat<f64>; 4],
    /// At `Z`.
    pub full: [Mat<f64>; 4],
}

fn one_norm(z: &Mat<f64>) -> f64 {
    (0..z.ncols()).map(|j| (0..z.nrows()).map(|i| z[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// `a*x + b*y` elementwise.
fn axpby(a: f64, x: &Mat<f64>, b: f64, y: &Mat<f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(x.nrows(), x.ncols());
    for j in 0..x.ncols() {
        let (xc, yc) = (x.col_as_slice(j), y.col_as_slice(j));
        for ((o, xv), yv) in out.col_as_slice_mut(j).iter_mut().zip(xc).zip(yc) {
            *o = a * xv + b * yv;
        }
    }
    out
}

/// `m + c I` in place.
fn add_identity(mut m: Mat<f64>, c: f64) -> Mat<f64> {
    for i in 0..m.nrows().min(m.ncols()) {
        m[(i, i)] += c;
    }
    m
}

/// Taylor terms summed for `phi_3` (the others follow by recurrence):
/// truncation `||w||^16 / 19!`, below 2e-22 for `||w||_1 <= 1/2`.
const TAYLOR_TERMS: usize = 16;

/// Taylor sums of `phi_0..phi_3` at a small `w` (`||w||_1 <= 1/2`):
/// `phi_3 = sum_{j<16} w^j/(j+3)!` by Paterson-Stockmeyer (blocks of 4
/// powers, Horner in `w^4`: 6 products), then `phi_{k-1} = w phi_k + I/(k-1)!`.
fn taylor(w: &Mat<f64>) -> [Mat<f64>; 4] {
    const BLOCK: usize = 4;
    let n = w.nrows();
    let id = Mat::<f64>::identity(n, n);
    let w2 = mat_mul(w, w);
    let w3 = mat_mul(&w2, w);
    let w4 = mat_mul(&w2, &w2);
    let powers = [&id, w, &w2, &w3];
    let fact = |m: usize| (1..=m).map(|v| v as f64).product::<f64>();
    // Block i: sum_r w^r / (4i + r + 3)!, smallest terms first.
    let block = |i: usize| {
        let mut b = Mat::<f64>::zeros(n, n);
        for r in (0..BLOCK).rev() {
            b = axpby(1.0, &b, 1.0 / fact(BLOCK * i + r + 3), powers[r]);
        }
        b
    };
    let blocks = TAYLOR_TERMS / BLOCK;
    let mut p3 = block(blocks - 1);
    for i in (0..blocks - 1).rev() {
        p3 = axpby(1.0, &mat_mul(&p3, &w4), 1.0, &block(i));
    }
    let p2 = add_identity(mat_mul(w, &p3), 0.5);
    let p1 = add_identity(mat_mul(w, &p2), 1.0);
    let p0 = add_identity(mat_mul(w, &p1), 1.0);
    [p0, p1, p2, p3]
}

/// `a b`, computed on the calling thread (faer's operator would use its
/// global parallelism: a thread pool whose workers allocate and run
/// asynchronously; runs are single-threaded by design).
pub(crate) fn mat_mul(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    faer::linalg::matmul::matmul(&mut out, faer::Accum::Replace, a, b, 1.0, faer::Par::Seq);
    out
}

/// One doubling step: functions at `W` to functions at `2W`. The four
/// products with `e^W` are one product with `[e^W, phi_1, phi_2, phi_3]`.
fn double(p: &[Mat<f64>; 4]) -> [Mat<f64>; 4] {
    let n = p[0].nrows();
    let mut stacked = Mat::<f64>::zeros(n, 4 * n);
    for j in 0..4 * n {
        stacked.col_as_slice_mut(j).copy_from_slice(p[j / n].col_as_slice(j % n));
    }
    let prod = mat_mul(&p[0], &stacked);
    let part = |k: usize| {
        let mut m = Mat::<f64>::zeros(n, n);
        for j in 0..n {
            m.col_as_slice_mut(j).copy_from_slice(prod.col_as_slice(k * n + j));
        }
        m
    };
    let mut out: [Mat<f64>; 4] = [part(0), Mat::zeros(0, 0), Mat::zeros(0, 0), Mat::zeros(0, 0)];
    let inv_fact = [1.0, 1.0, 0.5];
    for k in 1..=3 {
        let mut acc = part(k);
        for j in 1..=k {
            acc = axpby(1.0, &acc, inv_fact[k - j], &p[j]);
        }
        let scale = 0.5f64.powi(k as i32);
        out[k] = axpby(scale, &acc, 0.0, &acc);
    }
    out
}

/// `phi_0..phi_3` at `z/2` and `z` (`z` square).
pub fn phi_pair(z: &Mat<f64>) -> PhiPair {
    assert_eq!(z.nrows(), z.ncols(), "square matrix");
    let norm = one_norm(z);
    // At least one doubling, so that the level Z/2 exists.
    let s = if norm > 0.5 { ((norm / 0.5).log2().ceil() as i32).max(1) } else { 1 };
    let scale = 0.5f64.powi(s);
    let w = Mat::from_fn(z.nrows(), z.ncols(), |i, j| scale * z[(i, j)]);
    let mut p = taylor(&w);
    for _ in 0..s - 1 {
        p = double(&p);
    }
    let full = double(&p);
    PhiPair { half: p, full }
}

/// [`phi_pair`] at `z / 2^l` for `l = 0..=levels` (index `l`), each equal
/// bit for bit to its own [`phi_pair`]: where `||z/2^l||_1 > 1`, the direct
/// evaluation at level `l` is the one at level `l + 1` followed by one more
/// doubling (the same Taylor argument, one doubling more), so that level is
/// one doubling (`double`) of the finer one; the others (small norms, at most one
/// doubling each) are evaluated directly. Extra doublings beyond those would
/// each double the relative rounding error of `e^Z`.
pub fn phi_ladder(z: &Mat<f64>, levels: usize) -> Vec<PhiPair> {
    let mut ladder: Vec<PhiPair> = Vec::with_capacity(levels + 1);
    for l in (0..=levels).rev() {
        let scale = 0.5f64.powi(l as i32);
        let zl = Mat::from_fn(z.nrows(), z.ncols(), |i, j| scale * z[(i, j)]);
        let next = phi_pair_from_finer(&zl, ladder.last());
        ladder.push(next);
    }
    ladder.reverse();
    ladder
}

/// [`phi_pair`] of `z`, equal to it bit for bit, given (if known) `finer`
/// `= phi_pair(z / 2)`: where `||z||_1 > 1` the direct evaluation is
/// `finer`'s followed by one more doubling (the same Taylor argument), so
/// it costs one doubling; otherwise `z` is evaluated directly.
pub fn phi_pair_from_finer(z: &Mat<f64>, finer: Option<&PhiPair>) -> PhiPair {
    match finer {
        Some(f) if one_norm(z) > 1.0 => PhiPair { half: f.full.clone(), full: double(&f.full) },
        _ => phi_pair(z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(z: f64) -> [f64; 4] {
        let p = phi_pair(&Mat::from_fn(1, 1, |_, _| z)).full;
        [p[0][(0, 0)], p[1][(0, 0)], p[2][(0, 0)], p[3][(0, 0)]]
    }

    #[test]
    fn scalar_closed_forms() {
        for z in [-250.0, -1e4, -17.6, -3.0, -0.1, 0.0, 0.3, 2.5] {
            let [e, p1, p2, p3] = scalar(z);
            let (ee, q1, q2, q3) = if z == 0.0 {
                (1.0, 1.0, 0.5, 1.0 / 6.0)
            } else {
                let ee = f64::exp(z);
                let q1 = (ee - 1.0) / z;
                let q2 = (q1 - 1.0) / z;
                (ee, q1, q2, (q2 - 0.5) / z)
            };
            // The closed forms lose digits to cancellation at small |z|; compare loosely there.
            let tol = if z.abs() < 1.0 { 1e-9 } else { 1e-13 };
            for (a, b) in [(e, ee), (p1, q1), (p2, q2), (p3, q3)] {
                assert!((a - b).abs() <= tol * b.abs().max(1.0), "z = {z}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn rotation_block_is_exact_and_half_level_is_consistent() {
        // Z = [[0, -w], [w, 0]]: e^Z is the rotation by w; phi_1(Z) = Z^-1 (e^Z - I).
        let w = 7.3;
        let z = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => -w,
            (1, 0) => w,
            _ => 0.0,
        });
        let p = phi_pair(&z);
        let (c, s) = (w.cos(), w.sin());
        assert!((p.full[0][(0, 0)] - c).abs() < 1e-13 && (p.full[0][(1, 0)] - s).abs() < 1e-13);
        // phi_1 = Z^-1 (e^Z - I), Z^-1 = [[0, 1/w], [-1/w, 0]]
        let want10 = -(c - 1.0) / w;
        assert!((p.full[1][(1, 0)] - want10).abs() < 1e-13, "{}", p.full[1][(1, 0)]);
        let (ch, sh) = ((w / 2.0).cos(), (w / 2.0).sin());
        assert!((p.half[0][(0, 0)] - ch).abs() < 1e-13 && (p.half[0][(1, 0)] - sh).abs() < 1e-13);
    }

    /// A stiff, non-normal 4x4 with a 1-norm of about 40, like the preset's `hA`.
    fn stiff_non_normal() -> Mat<f64> {
        Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 0) => -34.0,
            (0, 1) => 5.0,
            (1, 0) => -2.0,
            (1, 1) => -0.3,
            (1, 2) => 1.1,
            (2, 1) => -1.1,
            (2, 0) => 0.7,
            (3, 0) => 3.0,
            (3, 3) => -8.0,
            (2, 3) => 0.4,
            _ => 0.0,
        })
    }

    /// The ladder's levels equal separate scaling-and-squaring runs at each
    /// `z/2^l`, bit for bit: [`stiff_non_normal`] and the same scaled to
    /// norm 0.3 (no doubling shared).
    #[test]
    fn ladder_equals_separate_evaluations() {
        let z = stiff_non_normal();
        let small = Mat::from_fn(4, 4, |i, j| z[(i, j)] * 0.3 / 40.0);
        for z in [z, small] {
            let ladder = phi_ladder(&z, 3);
            assert_eq!(ladder.len(), 4);
            for (l, p) in ladder.iter().enumerate() {
                let s = 0.5f64.powi(l as i32);
                let direct = phi_pair(&Mat::from_fn(4, 4, |i, j| s * z[(i, j)]));
                for (a, b) in p.full.iter().chain(&p.half).zip(direct.full.iter().chain(&direct.half)) {
                    for i in 0..4 {
                        for j in 0..4 {
                            assert_eq!(a[(i, j)], b[(i, j)], "level {l}");
                        }
                    }
                }
            }
        }
    }

    /// The defining recurrence `phi_k(Z) Z = phi_{k-1}(Z) - I/(k-1)!` and
    /// `e^Z Z = Z e^Z` hold for a stiff non-normal matrix (norm ~40, as the
    /// preset's `hA`) and a mild one, to rounding relative to the terms.
    #[test]
    fn recurrence_holds_for_non_normal_matrices() {
        let z = stiff_non_normal();
        let mild = Mat::from_fn(4, 4, |i, j| z[(i, j)] * 0.05);
        for z in [z, mild] {
            let p = phi_pair(&z).full;
            let inv_fact = [1.0, 1.0, 0.5];
            for k in 1..=3 {
                let lhs = mat_mul(&p[k], &z);
                let scale = p[k - 1].norm_max().max(1.0);
                for i in 0..4 {
                    for j in 0..4 {
                        let rhs = p[k - 1][(i, j)] - if i == j { inv_fact[k - 1] } else { 0.0 };
                        assert!(
                            (lhs[(i, j)] - rhs).abs() < 1e-13 * scale,
                            "k = {k} ({i}, {j}): {} vs {rhs}",
                            lhs[(i, j)]
                        );
                    }
                }
            }
            let (a, b) = (mat_mul(&p[0], &z), mat_mul(&z, &p[0]));
            let scale = a.norm_max();
            for i in 0..4 {
                for j in 0..4 {
                    assert!((a[(i, j)] - b[(i, j)]).abs() < 1e-13 * scale, "commute ({i}, {j})");
                }
            }
        }
    }
}
