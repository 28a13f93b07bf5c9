//! Coherence between the left and right tracks.
//!
//! The tracks are a track width `B` (m) apart. With `G_d(n)` the PSD of each
//! track and `G_LR(n)` their cross-spectral density (m^3), the *coherency*
//! is `rho(n) = G_LR(n) / G_d(n)`; the models here give a real `rho` (the
//! tracks are in phase on average), and the (squared) coherence is `rho^2`.
//!
//! - [`Coherence::Independent`]: `rho = 0`.
//! - [`Coherence::Identical`]: `rho = 1` (the right track is a copy of the left).
//! - [`Coherence::Isotropic`]: the surface is a homogeneous, *isotropic*
//!   random field whose one-dimensional section along any line has the
//!   power-law PSD `G_d(n0)*(n/n0)^-w` (Dodds, C. J. and Robson, J. D.,
//!   "The description of road surface roughness", Journal of Sound and
//!   Vibration 31(2), 1973, 175-183; generalised to any `w` by Kamash, K. M. A.
//!   and Robson, J. D., "The application of isotropy in road surface
//!   modelling", Journal of Sound and Vibration 57(1), 1978, 89-100).
//!   Then the two-dimensional spectrum is `S(k) ~ |k|^-(w+1)` and, with
//!   `m` the lateral wavenumber (cycles/m),
//!   `G_d(n)   ~ integral of (n^2 + m^2)^-((w+1)/2) dm`,
//!   `G_LR(n)  ~ integral of (n^2 + m^2)^-((w+1)/2) cos(2 pi m B) dm`.
//!   Substituting `m = n u` and using
//!   `integral_0^inf cos(a u) (1+u^2)^-(nu+1/2) du = sqrt(pi) (a/2)^nu K_nu(a) / Gamma(nu+1/2)`
//!   gives, with `nu = w/2` and `a = 2 pi n B`,
//!   `rho(n) = 2 (a/2)^nu K_nu(a) / Gamma(nu)`.
//!   For `w = 2`, `rho = a K_1(a)` (Dodds and Robson's result); for `w = 1`,
//!   `exp(-a)`; for `w = 3`, `(1 + a) exp(-a)`. The two-dimensional power law
//!   is taken unbounded; the band limits only the resulting track spectra.

use crate::TerrainError;

/// How the right track relates to the left one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coherence {
    /// Two statistically independent tracks, each with the full PSD.
    Independent,
    /// The right track equals the left track (bit for bit).
    Identical,
    /// Isotropic surface (Dodds and Robson 1973; Kamash and Robson 1978),
    /// tracks `track_width_m` apart.
    Isotropic {
        /// Lateral distance between the two tracks, m.
        track_width_m: f64,
    },
}

impl Coherence {
    /// The name used on the command line and in TOML: `independent`,
    /// `identical` or `isotropic`.
    pub fn name(&self) -> &'static str {
        match self {
            Coherence::Independent => "independent",
            Coherence::Identical => "identical",
            Coherence::Isotropic { .. } => "isotropic",
        }
    }

    /// Errors on a non-positive or non-finite track width.
    pub fn validate(&self) -> Result<(), TerrainError> {
        if let Coherence::Isotropic { track_width_m } = *self {
            if !(track_width_m.is_finite() && track_width_m > 0.0) {
                return Err(TerrainError::spec(
                    "track width (--track-width / track_width_m)",
                    format!("must be a positive number of metres, got {track_width_m}"),
                ));
            }
        }
        Ok(())
    }

    /// Coherency `rho(n)` (dimensionless, in [0, 1]) between the tracks at
    /// spatial frequency `n` (cycles/m) for a PSD of waviness `w`.
    pub fn coherency(&self, n_cycles_per_m: f64, waviness: f64) -> f64 {
        match *self {
            Coherence::Independent => 0.0,
            Coherence::Identical => 1.0,
            Coherence::Isotropic { track_width_m } => isotropic_coherency(
                2.0 * std::f64::consts::PI * n_cycles_per_m.abs() * track_width_m,
                waviness,
            ),
        }
    }
}

/// Isotropic-surface coherency `2 (a/2)^nu K_nu(a) / Gamma(nu)`, `nu = w/2`,
/// at `a = 2 pi n B` (dimensionless). Clamped to [0, 1].
pub fn isotropic_coherency(a: f64, waviness: f64) -> f64 {
    let nu = 0.5 * waviness;
    if a <= 1e-12 {
        return 1.0;
    }
    if a > 700.0 {
        return 0.0;
    }
    let r = 2.0 * (0.5 * a).powf(nu) * bessel_k(nu, a) / gamma(nu);
    r.clamp(0.0, 1.0)
}

/// Modified Bessel function of the second kind `K_nu(a)`, `a > 0`, real order,
/// from `K_nu(a) = integral_0^inf exp(-a cosh t) cosh(nu t) dt` by the
/// trapezoidal rule (step 0.05, exponentially convergent for this analytic,
/// doubly-exponentially decaying integrand).
pub fn bessel_k(nu: f64, a: f64) -> f64 {
    let h = 0.05;
    let f = |t: f64| (-a * t.cosh() + nu.abs() * t).exp() * 0.5 * (1.0 + (-2.0 * nu.abs() * t).exp());
    let mut sum = 0.5 * f(0.0);
    let mut k = 1;
    loop {
        let t = k as f64 * h;
        let v = f(t);
        sum += v;
        if (a * t.cosh() > 50.0 + nu.abs() * t && v < 1e-18 * sum) || k > 100_000 {
            break;
        }
        k += 1;
    }
    sum * h
}

/// Gamma function for `x > 0` (musl's `tgamma` via the `libm` crate).
pub fn gamma(x: f64) -> f64 {
    libm::tgamma(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_at_known_points() {
        let sp = std::f64::consts::PI.sqrt();
        for (x, g) in
            [(0.5, sp), (1.0, 1.0), (1.5, 0.5 * sp), (2.0, 1.0), (5.0, 24.0), (1.07, 0.964_152_042_541_366_4)]
        {
            assert!((gamma(x) - g).abs() < 1e-9 * g, "Gamma({x}) = {} vs {g}", gamma(x));
        }
    }

    #[test]
    fn bessel_k_matches_closed_forms_and_tables() {
        // K_1/2(a) = sqrt(pi/(2a)) exp(-a); K_3/2 = K_1/2 (1 + 1/a).
        for a in [0.01, 0.3, 1.0, 4.0, 20.0] {
            let k12 = (std::f64::consts::PI / (2.0 * a)).sqrt() * (-a).exp();
            assert!((bessel_k(0.5, a) / k12 - 1.0).abs() < 1e-12, "a = {a}");
            assert!((bessel_k(1.5, a) / (k12 * (1.0 + 1.0 / a)) - 1.0).abs() < 1e-12, "a = {a}");
        }
        // Abramowitz and Stegun, Table 9.8: K_1(1) = 0.601907230, K_1(2) = 0.139865882.
        assert!((bessel_k(1.0, 1.0) - 0.601_907_230_197).abs() < 1e-9);
        assert!((bessel_k(1.0, 2.0) - 0.139_865_881_817).abs() < 1e-9);
    }

    #[test]
    fn isotropic_coherency_closed_forms() {
        for a in [1e-3, 0.1, 0.5, 1.0, 2.0, 5.0] {
            assert!((isotropic_coherency(a, 1.0) - (-a).exp()).abs() < 1e-12);
            assert!((isotropic_coherency(a, 3.0) - (1.0 + a) * (-a).exp()).abs() < 1e-12);
            assert!((isotropic_coherency(a, 2.0) - a * bessel_k(1.0, a)).abs() < 1e-12);
        }
        assert!((isotropic_coherency(1.0, 2.0) - 0.601_907_230_197).abs() < 1e-9);
        assert_eq!(isotropic_coherency(0.0, 2.14), 1.0);
        assert_eq!(isotropic_coherency(1e4, 2.14), 0.0);
        // Monotone decreasing in a.
        let v: Vec<f64> = (1..200).map(|i| isotropic_coherency(i as f64 * 0.05, 2.14)).collect();
        assert!(v.windows(2).all(|w| w[1] < w[0]));
    }
}
