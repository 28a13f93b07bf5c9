//! Roughness spectra: the ISO 8608 power-law form, its classes A-H and the
//! spatial band over which a spectrum is generated.
//!
//! `G_d(n) = G_d(n0) * (n / n0)^(-w)` with `n0 = 0.1` cycle/m (crate
//! conventions: spatial frequency in cycles/m, one-sided displacement PSD in
//! m^3).

use crate::TerrainError;

/// The ISO 8608 reference spatial frequency `n0`, cycles/m.
pub const N0_CYCLES_PER_M: f64 = 0.1;

/// A spatial frequency band `[n_min, n_max]`, cycles/m, `0 < n_min < n_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Lowest spatial frequency, cycles/m (longest wavelength `1/n_min` m).
    pub n_min: f64,
    /// Highest spatial frequency, cycles/m (shortest wavelength `1/n_max` m).
    pub n_max: f64,
}

impl Band {
    /// The band of the docs/model-jiao2020.md section 6: 0.01 .. 10 cycles/m.
    pub const JIAO2020: Band = Band { n_min: 0.01, n_max: 10.0 };

    /// A validated band (cycles/m); errors unless `0 < n_min < n_max`, both finite.
    pub fn new(n_min: f64, n_max: f64) -> Result<Self, TerrainError> {
        let b = Band { n_min, n_max };
        b.validate()?;
        Ok(b)
    }

    /// Errors unless `0 < n_min < n_max`, both finite.
    pub fn validate(&self) -> Result<(), TerrainError> {
        let opt = "terrain band (--terrain-band / band_cycles_per_m)";
        if !(self.n_min.is_finite() && self.n_max.is_finite()) {
            return Err(TerrainError::spec(
                opt,
                format!("{} .. {} cycle/m is not finite", self.n_min, self.n_max),
            ));
        }
        if self.n_min <= 0.0 {
            return Err(TerrainError::spec(opt, format!("n_min = {} cycle/m must be positive", self.n_min)));
        }
        if self.n_min >= self.n_max {
            return Err(TerrainError::spec(
                opt,
                format!("n_min = {} cycle/m must be less than n_max = {} cycle/m", self.n_min, self.n_max),
            ));
        }
        Ok(())
    }

    /// Errors unless a grid of spacing `dx_m` (m) can represent the band:
    /// `n_max <= 1/(2*dx)` (the Nyquist frequency, cycles/m).
    pub fn check_spacing(&self, dx_m: f64) -> Result<(), TerrainError> {
        if !(dx_m.is_finite() && dx_m > 0.0) {
            return Err(TerrainError::spec(
                "terrain spacing (--terrain-spacing / spacing_m)",
                format!("spacing must be a positive number of metres, got {dx_m}"),
            ));
        }
        let nyquist = 0.5 / dx_m;
        if self.n_max > nyquist {
            return Err(TerrainError::spec(
                "terrain band (--terrain-band / band_cycles_per_m)",
                format!(
                    "n_max = {} cycle/m exceeds the Nyquist frequency 1/(2*dx) = {nyquist} cycle/m of the \
                     spacing dx = {dx_m} m; use a spacing of at most {} m or a lower n_max",
                    self.n_max,
                    0.5 / self.n_max
                ),
            ));
        }
        Ok(())
    }
}

/// ISO 8608 road classes A (smoothest) to H, by the geometric-mean
/// `G_d(n0)` of each class with `w = 2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[allow(missing_docs)]
pub enum IsoClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl IsoClass {
    /// All classes, A to H.
    pub const ALL: [IsoClass; 8] = [
        IsoClass::A,
        IsoClass::B,
        IsoClass::C,
        IsoClass::D,
        IsoClass::E,
        IsoClass::F,
        IsoClass::G,
        IsoClass::H,
    ];

    /// Position 0 (A) .. 7 (H).
    pub fn index(self) -> i32 {
        self as i32
    }

    /// The class letter.
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }

    /// The class value: geometric mean `G_d(n0) = 16e-6 * 4^k` m^3 (A = 16e-6,
    /// B = 64e-6, C = 256e-6, ..., H = 262144e-6), with waviness `w = 2`.
    pub fn gd_n0_m3(self) -> f64 {
        16e-6 * 4f64.powi(self.index())
    }

    /// Lower class limit of `G_d(n0)`, m^3 (half the class value); `None` for A.
    pub fn lower_limit_m3(self) -> Option<f64> {
        (self != IsoClass::A).then(|| 0.5 * self.gd_n0_m3())
    }

    /// Upper class limit of `G_d(n0)`, m^3 (twice the class value); `None` for H.
    pub fn upper_limit_m3(self) -> Option<f64> {
        (self != IsoClass::H).then(|| 2.0 * self.gd_n0_m3())
    }

    /// The class whose limits contain `gd_n0_m3` (lower <= G < upper), m^3.
    pub fn classify(gd_n0_m3: f64) -> Result<IsoClass, TerrainError> {
        if !(gd_n0_m3.is_finite() && gd_n0_m3 > 0.0) {
            return Err(TerrainError::spec(
                "G_d(n0)",
                format!("must be a positive number of m^3, got {gd_n0_m3}"),
            ));
        }
        Ok(Self::ALL
            .into_iter()
            .find(|c| c.upper_limit_m3().is_none_or(|u| gd_n0_m3 < u))
            .unwrap_or(IsoClass::H))
    }

    /// Parses a class letter `A` .. `H` (case-insensitive).
    pub fn from_letter(s: &str) -> Result<IsoClass, TerrainError> {
        let t = s.trim();
        let mut chars = t.chars();
        match (chars.next().map(|c| c.to_ascii_uppercase()), chars.next()) {
            (Some(c @ 'A'..='H'), None) => Ok(Self::ALL[(c as u8 - b'A') as usize]),
            _ => Err(TerrainError::spec(
                "--terrain iso8608:CLASS",
                format!("unknown ISO 8608 class `{t}`; expected one of A, B, C, D, E, F, G, H"),
            )),
        }
    }
}

/// A band-limited power-law displacement PSD (ISO 8608 form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawPsd {
    /// `G_d(n0)` at `n0 = 0.1` cycle/m, m^3 (one-sided, per cycle/m).
    pub gd_n0_m3: f64,
    /// Waviness `w`, dimensionless (ISO 8608 classes: 2).
    pub waviness: f64,
    /// Band outside which the PSD is zero, cycles/m.
    pub band: Band,
}

impl PowerLawPsd {
    /// A validated spectrum: `G_d(n0)` (m^3) positive, `w` (dimensionless)
    /// in `(0, 10]`, a valid band.
    pub fn new(gd_n0_m3: f64, waviness: f64, band: Band) -> Result<Self, TerrainError> {
        let p = PowerLawPsd { gd_n0_m3, waviness, band };
        p.validate()?;
        Ok(p)
    }

    /// Errors on a non-positive `G_d(n0)`, a waviness outside `(0, 10]` or a bad band.
    pub fn validate(&self) -> Result<(), TerrainError> {
        if !(self.gd_n0_m3.is_finite() && self.gd_n0_m3 > 0.0) {
            return Err(TerrainError::spec(
                "G_d(n0) (--terrain psd:gd=.. / gd_n0_m3)",
                format!("must be a positive number of m^3, got {}", self.gd_n0_m3),
            ));
        }
        if !(self.waviness.is_finite() && self.waviness > 0.0 && self.waviness <= 10.0) {
            return Err(TerrainError::spec(
                "waviness (--terrain psd:w=.. / waviness)",
                format!("must be in (0, 10], got {}", self.waviness),
            ));
        }
        self.band.validate()
    }

    /// The ISO 8608 class spectrum (`w = 2`) over `band`.
    pub fn iso8608(class: IsoClass, band: Band) -> Self {
        PowerLawPsd { gd_n0_m3: class.gd_n0_m3(), waviness: 2.0, band }
    }

    /// `G_d(n0)*(n/n0)^-w`, m^3, for any `n > 0` cycles/m (ignores the band).
    pub fn unbounded_m3(&self, n: f64) -> f64 {
        self.gd_n0_m3 * (n / N0_CYCLES_PER_M).powf(-self.waviness)
    }

    /// The band-limited PSD, m^3, at `n` cycles/m (zero outside the band).
    pub fn psd_m3(&self, n: f64) -> f64 {
        if n >= self.band.n_min && n <= self.band.n_max {
            self.unbounded_m3(n)
        } else {
            0.0
        }
    }

    /// `integral of G_d(n) dn` over `[a, b]` intersected with the band, m^2
    /// (zero when empty).
    pub fn integral_m2(&self, a: f64, b: f64) -> f64 {
        let (lo, hi) = (a.max(self.band.n_min), b.min(self.band.n_max));
        if hi <= lo {
            return 0.0;
        }
        self.gd_n0_m3 * N0_CYCLES_PER_M.powf(self.waviness) * power_integral(self.waviness, lo, hi)
    }

    /// Variance of the band-limited profile, `integral of G_d over the band`, m^2.
    /// For `w = 2`: `G_d(n0)*n0^2*(1/n_min - 1/n_max)`.
    pub fn variance_m2(&self) -> f64 {
        self.integral_m2(self.band.n_min, self.band.n_max)
    }

    /// `integral of G_d(n)^2 dn` over `[a, b]` within the band, m^5; sets
    /// the statistical error of sample variances and correlations
    /// ([`crate::check`]).
    pub fn square_integral_m5(&self, a: f64, b: f64) -> f64 {
        let (lo, hi) = (a.max(self.band.n_min), b.min(self.band.n_max));
        if hi <= lo {
            return 0.0;
        }
        let c = self.gd_n0_m3 * N0_CYCLES_PER_M.powf(self.waviness);
        c * c * power_integral(2.0 * self.waviness, lo, hi)
    }
}

/// `integral of n^-p dn` over `[a, b]`, `0 < a <= b`, accurate near `p = 1`.
fn power_integral(p: f64, a: f64, b: f64) -> f64 {
    let q = 1.0 - p;
    let l = (b / a).ln();
    if (q * l).abs() < 1e-12 {
        a.powf(q) * l
    } else {
        a.powf(q) * (q * l).exp_m1() / q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_integral_matches_closed_forms() {
        assert!((power_integral(2.0, 0.01, 10.0) - (100.0 - 0.1)).abs() < 1e-10);
        assert!((power_integral(1.0, 1.0, std::f64::consts::E) - 1.0).abs() < 1e-15);
        let near = power_integral(1.0 + 1e-14, 0.5, 4.0);
        assert!((near - 8f64.ln()).abs() < 1e-12);
    }
}
