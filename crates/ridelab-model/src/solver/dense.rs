//! A small dense matrix stored column-major, with an `out += M x` kernel
//! for the per-step products of [`super::exprk`] (sizes of a few dozen:
//! below where a general BLAS call pays for its dispatch).

use faer::Mat;
use std::ops::Range;

/// Column-major dense matrix for `out += M x`, each column padded with
/// zeros to a multiple of four rows (one AVX2 register of doubles), so the
/// kernel has no scalar row tail, and zero columns to a multiple of four
/// columns, so that it has no single-column passes either.
#[derive(Debug, Clone)]
pub struct Dense {
    rows: usize,
    cols: usize,
    /// Leading dimension: `rows` rounded up to a multiple of 4.
    ld: usize,
    /// Columns stored: `cols` rounded up to a multiple of 4, the extra ones zero.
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
        v.resize(ld * cols.len().div_ceil(4) * 4, 0.0);
        Self { rows: rows.len(), cols: cols.len(), ld, v }
    }

    /// `out += M x` (`x`: `cols` values, `out`: `rows` values). Each row is
    /// summed column by column with fused multiply-adds in a fixed order,
    /// `((out + m_0 x_0) + m_1 x_1) + ...`, each rounded once: vectorised
    /// with AVX2 and FMA where the CPU has them, and the same sums by
    /// [`f64::mul_add`] (correctly rounded in software where the CPU lacks
    /// FMA) otherwise, so the result is the same bit for bit on every CPU.
    #[inline]
    pub fn mul_add(&self, x: &[f64], out: &mut [f64]) {
        assert!(x.len() >= self.cols && out.len() >= self.rows, "dimensions");
        if self.rows == 0 {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                // SAFETY: the CPU supports AVX2 and FMA (checked just above).
                unsafe { mul_add_avx2_fma(self.ld, &self.v, &x[..self.cols], &mut out[..self.rows]) };
                return;
            }
        }
        mul_add_kernel(self.ld, &self.v, &x[..self.cols], &mut out[..self.rows]);
    }
}

/// [`mul_add_kernel`] in AVX2 registers, the same sums in the same order
/// (a fused multiply-add rounds once either way), with the slices checked
/// once per call instead of once per column and row block.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn mul_add_avx2_fma(ld: usize, v: &[f64], x: &[f64], out: &mut [f64]) {
    use std::arch::x86_64::{
        __m256d, __m256i, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_maskload_pd, _mm256_maskstore_pd,
        _mm256_set1_pd, _mm256_setr_epi64x, _mm256_storeu_pd,
    };
    let rows = out.len();
    let cols = x.len();
    assert!(ld % 4 == 0 && rows <= ld && v.len() >= ld * cols.div_ceil(4) * 4, "dimensions");
    // The rows in blocks of four: `full` whole blocks, then the last rows
    // (if any) as a block read and written through a lane mask (its other
    // rows are zero in `v`).
    let full = rows / 4;
    let n_rest = (rows - 4 * full) as i64;
    let lane = |l: i64| if l < n_rest { -1 } else { 0 };
    let mask = _mm256_setr_epi64x(lane(0), lane(1), lane(2), lane(3));
    let out_ptr = out.as_mut_ptr();
    // `K` columns from column `c0`: every block gets one multiply-add per
    // column, in column order.
    #[inline(always)]
    unsafe fn pass<const K: usize>(
        ld: usize,
        v: *const f64,
        xk: [f64; K],
        c0: usize,
        (out, full): (*mut f64, usize),
        tail: Option<__m256i>,
    ) {
        #[inline(always)]
        unsafe fn block<const K: usize>(o: *mut f64, col: *const f64, ld: usize, xv: &[__m256d; K]) {
            // SAFETY: four values at `o` and at `col + j ld`, j < K (caller).
            unsafe {
                let mut acc = _mm256_loadu_pd(o);
                for (j, xj) in xv.iter().enumerate() {
                    acc = _mm256_fmadd_pd(_mm256_loadu_pd(col.add(j * ld)), *xj, acc);
                }
                _mm256_storeu_pd(o, acc);
            }
        }
        // SAFETY (for the whole body): columns c0..c0+K lie within `v`
        // (checked by the caller), each holds `ld >= 4 * (full + 1)` values
        // when there is a tail block (`4 * full` otherwise); `out` holds
        // `4 * full` values and then the tail's rows, the only lanes that
        // the mask reads and writes.
        unsafe {
            let xv: [__m256d; K] = std::array::from_fn(|j| _mm256_set1_pd(xk[j]));
            let base = v.add(c0 * ld);
            for r in 0..full {
                block(out.add(4 * r), base.add(4 * r), ld, &xv);
            }
            if let Some(mask) = tail {
                let (o, col) = (out.add(4 * full), base.add(4 * full));
                let mut acc = _mm256_maskload_pd(o, mask);
                for (j, xj) in xv.iter().enumerate() {
                    acc = _mm256_fmadd_pd(_mm256_loadu_pd(col.add(j * ld)), *xj, acc);
                }
                _mm256_maskstore_pd(o, mask, acc);
            }
        }
    }
    let (o, t) = ((out_ptr, full), (n_rest > 0).then_some(mask));
    let vp = v.as_ptr();
    let mut c0 = 0;
    // SAFETY: c0 + K <= cols rounded up to four (the zero columns), within
    // `v` by the assertion; the blocks (the tail's masked lanes) lie within
    // `out`.
    unsafe {
        while c0 + 8 <= cols {
            pass::<8>(ld, vp, std::array::from_fn(|j| x[c0 + j]), c0, o, t);
            c0 += 8;
        }
        while c0 < cols {
            // Four columns, the last ones the zero padding (0 * 0 added).
            let xk = std::array::from_fn(|j| x.get(c0 + j).copied().unwrap_or(0.0));
            pass::<4>(ld, vp, xk, c0, o, t);
            c0 += 4;
        }
    }
}

/// Four rows of `acc += sum_j c_j x_j` over the columns `cols` (each `ld`
/// long) at rows `4r..4r+4`, one fused multiply-add per column in column
/// order; `xv[j]` is `x_j` in all four lanes. The row blocks of a pass are
/// independent chains, which hides the multiply-add latency.
#[inline(always)]
fn block4<const K: usize>(acc: &mut [f64; 4], cols: &[&[f64]; K], xv: &[[f64; 4]; K], r: usize) {
    let c: [&[f64; 4]; K] = std::array::from_fn(|j| cols[j][4 * r..4 * r + 4].try_into().expect("4 rows"));
    for l in 0..4 {
        let mut s = acc[l];
        for j in 0..K {
            s = c[j][l].mul_add(xv[j][l], s);
        }
        acc[l] = s;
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
    let used = x.len() / K * K;
    let (v_used, v_rest) = v.split_at(used * ld);
    for (block, xb) in v_used.chunks_exact(K * ld).zip(x[..used].chunks_exact(K)) {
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
    (v_rest, &x[used..])
}

/// `out += M x` for column-major `v` with leading dimension `ld` (a
/// multiple of 4, at least `out.len()`) and `x.len()` columns followed by
/// zero columns up to a multiple of four: eight columns per pass over
/// `out`, then four, then the last one to three with the zero columns
/// (adding `0 * 0` leaves a sum unchanged); the last partial group of four
/// rows accumulates in a local register-sized buffer.
#[inline(always)]
fn mul_add_kernel(ld: usize, v: &[f64], x: &[f64], out: &mut [f64]) {
    let rows = out.len();
    let full = rows / 4;
    let (head, rest) = out.split_at_mut(4 * full);
    let mut tail = [0.0; 4];
    tail[..rest.len()].copy_from_slice(rest);
    let (v, x) = pass::<8>(ld, v, x, head, &mut tail);
    let (v, x) = pass::<4>(ld, v, x, head, &mut tail);
    if !x.is_empty() {
        let mut x4 = [0.0; 4];
        x4[..x.len()].copy_from_slice(x);
        pass::<4>(ld, &v[..4 * ld], &x4, head, &mut tail);
    }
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
        // Column counts through every path of the kernel: 8 + 8 + 4 + 1, 8 + 3, 13, 8, 7, 1.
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

    /// The vectorised kernel (AVX2 and FMA) and the portable one give the
    /// same bits.
    #[test]
    fn vector_and_portable_kernels_agree_bit_for_bit() {
        let m = Mat::from_fn(35, 23, |i, j| ((i * 7 + j * 13) as f64).sin() * 10f64.powi((i % 5) as i32 - 2));
        let x: Vec<f64> = (0..23).map(|j| (j as f64 * 0.7).cos()).collect();
        let d = Dense::from_mat(&m);
        let mut a = vec![0.5; 35];
        let mut b = a.clone();
        d.mul_add(&x, &mut a);
        mul_add_kernel(d.ld, &d.v, &x, &mut b);
        assert_eq!(a, b);
    }
}
