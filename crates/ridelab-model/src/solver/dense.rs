//! A small dense matrix stored column-major, with an `out += M x` kernel
//! for the per-step products of [`super::exprk`] (sizes of a few dozen:
//! below where a general BLAS call pays for its dispatch).

use faer::Mat;
use std::ops::Range;

/// Column-major dense matrix for `out += M x`, each column padded with
/// zeros to a multiple of four rows (one AVX2 register of doubles), so the
/// kernel has no scalar row tail.
#[derive(Debug, Clone)]
pub struct Dense {
    rows: usize,
    cols: usize,
    /// Leading dimension: `rows` rounded up to a multiple of 4.
    ld: usize,
    v: Vec<f64>,
}

impl Dense {
    /// Copies a faer matrix.
    pub fn from_mat(m: &Mat<f64>) -> Self {
        Self::block(m, 0..m.nrows(), 0..m.ncols())
    }

    /// Copies the block `rows x cols` of a faer matrix.
    pub fn block(m: &Mat<f64>, rows: Range<usize>, cols: Range<usize>) -> Self {
        let ld = rows.len().div_ceil(4) * 4;
        let mut v = Vec::with_capacity(ld * cols.len());
        for j in cols.clone() {
            v.extend_from_slice(&m.col_as_slice(j)[rows.clone()]);
            v.resize(v.len() + ld - rows.len(), 0.0);
        }
        Self { rows: rows.len(), cols: cols.len(), ld, v }
    }

    /// `out += M x` (`x`: `cols` values, `out`: `rows` values). Uses AVX2
    /// where the CPU has it, with separate multiplies and adds (no fused
    /// multiply-add), so the rounding is the same on every x86-64 CPU.
    #[inline]
    pub fn mul_add(&self, x: &[f64], out: &mut [f64]) {
        assert!(x.len() >= self.cols && out.len() >= self.rows, "dimensions");
        if self.rows == 0 {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                unsafe { mul_add_avx2(self.ld, &self.v, &x[..self.cols], &mut out[..self.rows]) };
                return;
            }
        }
        mul_add_kernel(self.ld, &self.v, &x[..self.cols], &mut out[..self.rows]);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn mul_add_avx2(ld: usize, v: &[f64], x: &[f64], out: &mut [f64]) {
    mul_add_kernel(ld, v, x, out)
}

/// Four rows of `acc += sum_j c_j x_j` over the columns `cols` (each `ld`
/// long) at rows `4r..4r+4`, summed in pairs: `((c0 x0 + c1 x1) + (c2 x2 +
/// c3 x3)) + (...)`; `xv[j]` is `x_j` in all four lanes.
#[inline(always)]
fn block4<const K: usize>(acc: &mut [f64; 4], cols: &[&[f64]; K], xv: &[[f64; 4]; K], r: usize) {
    let c: [&[f64; 4]; K] = std::array::from_fn(|j| cols[j][4 * r..4 * r + 4].try_into().expect("4 rows"));
    for l in 0..4 {
        let s = match K {
            8 => {
                ((c[0][l] * xv[0][l] + c[1][l] * xv[1][l]) + (c[2][l] * xv[2][l] + c[3][l] * xv[3][l]))
                    + ((c[4][l] * xv[4][l] + c[5][l] * xv[5][l]) + (c[6][l] * xv[6][l] + c[7][l] * xv[7][l]))
            }
            4 => (c[0][l] * xv[0][l] + c[1][l] * xv[1][l]) + (c[2][l] * xv[2][l] + c[3][l] * xv[3][l]),
            _ => c[0][l] * xv[0][l],
        };
        acc[l] += s;
    }
}

/// Columns `K` at a time: `out += M[:, j..j+K] x[j..j+K]` for every whole
/// group of `K` columns; returns the columns and values left over.
#[inline(always)]
fn pass<'a, const K: usize>(
    ld: usize,
    v: &'a [f64],
    x: &'a [f64],
    out: &mut [f64],
    tail: &mut [f64; 4],
) -> (&'a [f64], &'a [f64]) {
    let full = out.len() / 4;
    let mut blocks = v.chunks_exact(K * ld);
    let mut xs = x.chunks_exact(K);
    for (block, xb) in (&mut blocks).zip(&mut xs) {
        let cols: [&[f64]; K] = std::array::from_fn(|j| &block[j * ld..(j + 1) * ld]);
        // Broadcast once per column group, not once per group of rows.
        let xv: [[f64; 4]; K] = std::array::from_fn(|j| [xb[j]; 4]);
        for (r, o) in out.chunks_exact_mut(4).enumerate() {
            block4(o.try_into().expect("4 rows"), &cols, &xv, r);
        }
        if full * 4 < ld {
            block4(tail, &cols, &xv, full);
        }
    }
    (blocks.remainder(), xs.remainder())
}

/// `out += M x` for column-major `v` with leading dimension `ld` (a
/// multiple of 4, at least `out.len()`): eight columns per pass over `out`,
/// then four, then one; the last partial group of four rows accumulates in
/// a local register-sized buffer.
#[inline(always)]
fn mul_add_kernel(ld: usize, v: &[f64], x: &[f64], out: &mut [f64]) {
    let rows = out.len();
    let full = rows / 4;
    let (head, rest) = out.split_at_mut(4 * full);
    let mut tail = [0.0; 4];
    tail[..rest.len()].copy_from_slice(rest);
    let (v, x) = pass::<8>(ld, v, x, head, &mut tail);
    let (v, x) = pass::<4>(ld, v, x, head, &mut tail);
    pass::<1>(ld, v, x, head, &mut tail);
    let n_rest = rest.len();
    rest.copy_from_slice(&tail[..n_rest]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_product_matches_the_definition() {
        let m =
            Mat::from_fn(9, 21, |i, j| (i as f64 + 1.0) * 0.37 - (j as f64) * 0.11 + (i * j) as f64 * 0.01);
        let x: Vec<f64> = (0..21).map(|j| (j as f64).sin()).collect();
        // Column counts through every path of the kernel: 8 + 8 + 4 + 1, 8 + 4 + 1, 8, 7, 1.
        for (rows, cols) in
            [(0..9, 0..21), (0..9, 0..11), (1..9, 2..15), (0..5, 4..12), (2..7, 3..10), (0..1, 0..1)]
        {
            let d = Dense::block(&m, rows.clone(), cols.clone());
            let mut out = vec![1.0; rows.len()];
            d.mul_add(&x[cols.clone()], &mut out);
            for (k, i) in rows.enumerate() {
                let want: f64 = 1.0 + cols.clone().map(|j| m[(i, j)] * x[j]).sum::<f64>();
                assert!((out[k] - want).abs() < 1e-13, "{} vs {want}", out[k]);
            }
        }
    }
}
