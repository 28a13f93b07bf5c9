//! [`TerrainSpec`]: everything that defines a generated terrain, and its
//! TOML form (e.g. a vehicle file's `[terrain.default]` table).
//!
//! TOML keys (units in the names):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `kind` | `"flat"`, `"iso8608"` or `"psd"` | required |
//! | `class` | ISO 8608 class `"A"`..`"H"` (kind `iso8608` only) | - |
//! | `gd_n0_m3` | `G_d(n0)` at n0 = 0.1 cycle/m, m^3 (kind `psd` only) | - |
//! | `waviness` | `w`, dimensionless (kind `psd` only) | - |
//! | `band_cycles_per_m` | `[n_min, n_max]`, cycles/m | `[0.01, 10.0]` |
//! | `coherence` | `"independent"`, `"identical"` or `"isotropic"` | `"independent"` |
//! | `track_width_m` | track width, m (coherence `isotropic` only) | - |
//! | `seed` | RNG seed, non-negative integer | `1` |
//! | `spacing_m` | sample spacing, m | `0.01` |
//! | `scale` | roughness scale, multiplies elevations, dimensionless | `1.0` |

use crate::coherence::Coherence;
use crate::spectrum::{Band, IsoClass, PowerLawPsd};
use crate::TerrainError;

/// Default sample spacing of generated terrain, m: 10 samples per shortest
/// wavelength of the default band (n_max = 10 cycle/m), so that linear
/// interpolation keeps 97 % of the amplitude there (`sinc^2(n*dx)`), while
/// keeping kinks (one per sample) few for the adaptive integrator.
pub const DEFAULT_SPACING_M: f64 = 0.01;

/// The roughness of a terrain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Roughness {
    /// Zero elevation everywhere.
    Flat,
    /// An ISO 8608 class: its geometric-mean `G_d(n0)` and `w = 2`.
    Iso8608(IsoClass),
    /// Any power law.
    PowerLaw {
        /// `G_d(n0)` at n0 = 0.1 cycle/m, m^3.
        gd_n0_m3: f64,
        /// Waviness `w`, dimensionless.
        waviness: f64,
    },
}

/// A generated terrain: roughness, band, two-track coherence, seed, grid and
/// scale. [`crate::generate`] turns it into a [`crate::Profile`].
///
/// Serialises to the flat TOML table documented in the [module](self) docs
/// (unknown keys are refused).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "RawTerrainSpec", into = "RawTerrainSpec")]
pub struct TerrainSpec {
    /// Roughness spectrum (or flat).
    pub roughness: Roughness,
    /// Spatial band of the generated roughness, cycles/m.
    pub band: Band,
    /// Coherence between the left and right tracks.
    pub coherence: Coherence,
    /// Seed of the ChaCha8 random stream (dimensionless).
    pub seed: u64,
    /// Sample spacing, m; samples at `x = i * spacing_m`, i integer.
    pub spacing_m: f64,
    /// Roughness scale, dimensionless: multiplies every elevation.
    pub scale: f64,
}

impl TerrainSpec {
    /// The preset's default terrain (docs/model-jiao2020.md section 6; Jiao et
    /// al. 2020, source \[T3\] there): `G_d(n0) = 3782.5e-6` m^3, `w = 2.14`, band
    /// 0.01 .. 10 cycle/m, independent tracks, seed 1, spacing
    /// [`DEFAULT_SPACING_M`], scale 1.
    pub fn jiao2020() -> Self {
        TerrainSpec {
            roughness: Roughness::PowerLaw { gd_n0_m3: 3782.5e-6, waviness: 2.14 },
            band: Band::JIAO2020,
            coherence: Coherence::Independent,
            seed: 1,
            spacing_m: DEFAULT_SPACING_M,
            scale: 1.0,
        }
    }

    /// A flat terrain.
    pub fn flat() -> Self {
        TerrainSpec { roughness: Roughness::Flat, ..Self::jiao2020() }
    }

    /// The roughness spectrum, `None` for flat terrain.
    pub fn psd(&self) -> Option<PowerLawPsd> {
        match self.roughness {
            Roughness::Flat => None,
            Roughness::Iso8608(c) => Some(PowerLawPsd::iso8608(c, self.band)),
            Roughness::PowerLaw { gd_n0_m3, waviness } => {
                Some(PowerLawPsd { gd_n0_m3, waviness, band: self.band })
            }
        }
    }

    /// Checks every field: spectrum, band, band against spacing (Nyquist),
    /// coherence, scale. Flat terrain ignores spectrum, band and coherence.
    pub fn validate(&self) -> Result<(), TerrainError> {
        if !(self.scale.is_finite() && self.scale >= 0.0) {
            return Err(TerrainError::spec(
                "roughness scale (--roughness-scale / scale)",
                format!("must be a finite number >= 0, got {}", self.scale),
            ));
        }
        if !(self.spacing_m.is_finite() && self.spacing_m > 0.0) {
            return Err(TerrainError::spec(
                "terrain spacing (--terrain-spacing / spacing_m)",
                format!("must be a positive number of metres, got {}", self.spacing_m),
            ));
        }
        if let Some(psd) = self.psd() {
            psd.validate()?;
            self.band.check_spacing(self.spacing_m)?;
            self.coherence.validate()?;
        }
        Ok(())
    }
}

/// The TOML/serde form of [`TerrainSpec`].
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTerrainSpec {
    kind: RawKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    class: Option<IsoClass>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gd_n0_m3: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    waviness: Option<f64>,
    #[serde(default = "default_band")]
    band_cycles_per_m: [f64; 2],
    #[serde(default)]
    coherence: RawCoherence,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    track_width_m: Option<f64>,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default = "default_spacing")]
    spacing_m: f64,
    #[serde(default = "default_scale")]
    scale: f64,
}

#[derive(serde::Serialize, serde::Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawKind {
    Flat,
    Iso8608,
    Psd,
}

#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Default)]
#[serde(rename_all = "lowercase")]
enum RawCoherence {
    #[default]
    Independent,
    Identical,
    Isotropic,
}

fn default_band() -> [f64; 2] {
    [Band::JIAO2020.n_min, Band::JIAO2020.n_max]
}
fn default_seed() -> u64 {
    1
}
fn default_spacing() -> f64 {
    DEFAULT_SPACING_M
}
fn default_scale() -> f64 {
    1.0
}

impl TryFrom<RawTerrainSpec> for TerrainSpec {
    type Error = TerrainError;

    fn try_from(r: RawTerrainSpec) -> Result<Self, TerrainError> {
        let only = |key: &str, present: bool, kind: &str| {
            if present {
                Err(TerrainError::spec(key, format!("only allowed with kind = \"{kind}\"")))
            } else {
                Ok(())
            }
        };
        let roughness = match r.kind {
            RawKind::Flat => {
                only("class", r.class.is_some(), "iso8608")?;
                only("gd_n0_m3", r.gd_n0_m3.is_some(), "psd")?;
                only("waviness", r.waviness.is_some(), "psd")?;
                Roughness::Flat
            }
            RawKind::Iso8608 => {
                only("gd_n0_m3", r.gd_n0_m3.is_some(), "psd")?;
                only("waviness", r.waviness.is_some(), "psd")?;
                Roughness::Iso8608(r.class.ok_or_else(|| {
                    TerrainError::spec("class", "kind = \"iso8608\" needs class = \"A\"..\"H\"")
                })?)
            }
            RawKind::Psd => {
                only("class", r.class.is_some(), "iso8608")?;
                let need = |v: Option<f64>, key: &str| {
                    v.ok_or_else(|| {
                        TerrainError::spec(key, "kind = \"psd\" needs gd_n0_m3 (m^3) and waviness")
                    })
                };
                Roughness::PowerLaw {
                    gd_n0_m3: need(r.gd_n0_m3, "gd_n0_m3")?,
                    waviness: need(r.waviness, "waviness")?,
                }
            }
        };
        let coherence = match r.coherence {
            RawCoherence::Independent | RawCoherence::Identical => {
                if r.track_width_m.is_some() {
                    return Err(TerrainError::spec(
                        "track_width_m",
                        "only allowed with coherence = \"isotropic\"",
                    ));
                }
                if matches!(r.coherence, RawCoherence::Identical) {
                    Coherence::Identical
                } else {
                    Coherence::Independent
                }
            }
            RawCoherence::Isotropic => Coherence::Isotropic {
                track_width_m: r.track_width_m.ok_or_else(|| {
                    TerrainError::spec(
                        "track_width_m",
                        "coherence = \"isotropic\" needs the track width in m",
                    )
                })?,
            },
        };
        let spec = TerrainSpec {
            roughness,
            band: Band { n_min: r.band_cycles_per_m[0], n_max: r.band_cycles_per_m[1] },
            coherence,
            seed: r.seed,
            spacing_m: r.spacing_m,
            scale: r.scale,
        };
        spec.validate()?;
        Ok(spec)
    }
}

impl From<TerrainSpec> for RawTerrainSpec {
    fn from(s: TerrainSpec) -> Self {
        let (kind, class, gd_n0_m3, waviness) = match s.roughness {
            Roughness::Flat => (RawKind::Flat, None, None, None),
            Roughness::Iso8608(c) => (RawKind::Iso8608, Some(c), None, None),
            Roughness::PowerLaw { gd_n0_m3, waviness } => {
                (RawKind::Psd, None, Some(gd_n0_m3), Some(waviness))
            }
        };
        let (coherence, track_width_m) = match s.coherence {
            Coherence::Independent => (RawCoherence::Independent, None),
            Coherence::Identical => (RawCoherence::Identical, None),
            Coherence::Isotropic { track_width_m } => (RawCoherence::Isotropic, Some(track_width_m)),
        };
        RawTerrainSpec {
            kind,
            class,
            gd_n0_m3,
            waviness,
            band_cycles_per_m: [s.band.n_min, s.band.n_max],
            coherence,
            track_width_m,
            seed: s.seed,
            spacing_m: s.spacing_m,
            scale: s.scale,
        }
    }
}
