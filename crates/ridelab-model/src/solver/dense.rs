//! A small dense matrix stored column-major, with an `out += M x` kernel
//! for the per-step products of [`super::exprk`] (sizes of a few dozen:
//! below where a general BLAS call pays for its dispatch).

use faer::Mat;
use std::ops::Range;

/// Column-major dense matrix for `out += M x`.
#[derive(Debug, Clone)]
pub struct Dense {
    rows: usize,
    cols: usize,
    v: Vec<f64>,
}

impl Dense {
    /// Copies a faer matrix.
    pub fn from_mat(m: &Mat<f64>) -> Self {
        Self::block(m, 0..m.nrows(), 0..m.ncols())
    }

    /// Copies the block `rows x cols` of a faer matrix.
    pub fn block(m: &Mat<f64>, rows: Range<usize>, cols: Range<usize>) -> Self {
        let mut v = Vec::with_capacity(rows.len() * cols.len());
        for j in cols.clone() {
            for i in rows.clone() {
                v.push(m[(i, j)]);
            }
        }
        Self { rows: rows.len(), cols: cols.len(), v }
    }

    /// `out += M x` (`x`: `cols` values, `out`: `rows` values). Uses AVX2
    /// where the CPU has it, with separate multiplies and adds (no fused
    /// multiply-add), so the rounding is the same on every x86-64 CPU.
    #[inline]
    pub fn mul_add(&self, x: &[f64], out: &mut [f64]) {
        assert!(x.len() >= self.cols && out.len() >= self.rows, "dimensions");
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                unsafe { mul_add_avx2(self.rows, &self.v, &x[..self.cols], &mut out[..self.rows]) };
                return;
            }
        }
        mul_add_kernel(self.rows, &self.v, &x[..self.cols], &mut out[..self.rows]);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn mul_add_avx2(rows: usize, v: &[f64], x: &[f64], out: &mut [f64]) {
    mul_add_kernel(rows, v, x, out)
}

/// `out += M x` for column-major `v` with `rows` rows, four columns per pass
/// over `out`.
#[inline(always)]
fn mul_add_kernel(rows: usize, v: &[f64], x: &[f64], out: &mut [f64]) {
    let n = rows;
    let out = &mut out[..n];
    let mut cols = v.chunks_exact(4 * n);
    let mut xs = x.chunks_exact(4);
    for (block, xb) in (&mut cols).zip(&mut xs) {
        let (c0, rest) = block.split_at(n);
        let (c1, rest) = rest.split_at(n);
        let (c2, c3) = rest.split_at(n);
        let (x0, x1, x2, x3) = (xb[0], xb[1], xb[2], xb[3]);
        for ((((o, a), b), c), d) in out.iter_mut().zip(c0).zip(c1).zip(c2).zip(&c3[..n]) {
            *o += (a * x0 + b * x1) + (c * x2 + d * x3);
        }
    }
    for (col, &xj) in cols.remainder().chunks_exact(n).zip(xs.remainder()) {
        for (o, &m) in out.iter_mut().zip(col) {
            *o += m * xj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_product_matches_the_definition() {
        let m =
            Mat::from_fn(9, 11, |i, j| (i as f64 + 1.0) * 0.37 - (j as f64) * 0.11 + (i * j) as f64 * 0.01);
        let x: Vec<f64> = (0..11).map(|j| (j as f64).sin()).collect();
        for (rows, cols) in [(0..9, 0..11), (2..7, 3..10), (0..1, 0..1)] {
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
