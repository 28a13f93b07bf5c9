//! Real FFT plans shared by the whole process.
//!
//! A plan holds its twiddle factors, so making one costs about as much as
//! several transforms of its length (at 65536 points, several million
//! instructions). Every streaming evaluation of a run makes the same few
//! lengths (each Welch accumulator its segment, each exact weighting its
//! kernel length), so the plans come from one planner, which keeps each
//! length's plan once made. A cached plan is the one a fresh planner makes
//! for that length (its algorithm depends on the length and the CPU's
//! features only), so the transforms are the same bit for bit.

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::{Arc, Mutex, OnceLock};

static PLANNER: OnceLock<Mutex<RealFftPlanner<f64>>> = OnceLock::new();

fn planner() -> std::sync::MutexGuard<'static, RealFftPlanner<f64>> {
    PLANNER.get_or_init(|| Mutex::new(RealFftPlanner::new())).lock().unwrap_or_else(|p| p.into_inner())
}

/// The forward real FFT of length `n` (made at the first call with `n`).
pub fn forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    planner().plan_fft_forward(n)
}

/// The inverse real FFT of length `n` (made at the first call with `n`).
pub fn inverse(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    planner().plan_fft_inverse(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shared plan transforms as a fresh planner's plan does, bit for bit,
    /// also after other lengths were planned.
    #[test]
    fn shared_plans_equal_fresh_ones() {
        for n in [4096usize, 16384, 1000, 16384] {
            let _ = forward(n / 2);
            let shared = forward(n);
            let fresh = RealFftPlanner::<f64>::new().plan_fft_forward(n);
            let signal: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1013) as f64 / 1013.0 - 0.4).collect();
            let (mut a, mut b) = (signal.clone(), signal);
            let (mut sa, mut sb) = (shared.make_output_vec(), fresh.make_output_vec());
            shared.process(&mut a, &mut sa).unwrap();
            fresh.process(&mut b, &mut sb).unwrap();
            assert!(sa
                .iter()
                .zip(&sb)
                .all(|(x, y)| x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits()));
            let inv = inverse(n);
            let fresh_inv = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
            let (mut oa, mut ob) = (inv.make_output_vec(), fresh_inv.make_output_vec());
            inv.process(&mut sa, &mut oa).unwrap();
            fresh_inv.process(&mut sb, &mut ob).unwrap();
            assert!(oa.iter().zip(&ob).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }
}
