//! Parsing of the command-line terrain strings: `--terrain`,
//! `--terrain-band` and `--track-coherence`. Errors name the option.

use crate::coherence::Coherence;
use crate::spec::Roughness;
use crate::spectrum::{Band, IsoClass};
use crate::TerrainError;

const TERRAIN: &str = "--terrain";

/// Parses `--terrain`: `flat`, `iso8608:CLASS` (A..H) or
/// `psd:gd=G,w=W` (G = `G_d(n0)` in m^3 at n0 = 0.1 cycle/m, W the
/// waviness; keys in any order). Values are validated.
pub fn parse_roughness(s: &str) -> Result<Roughness, TerrainError> {
    let t = s.trim();
    let (head, rest) = match t.split_once(':') {
        Some((h, r)) => (h.trim(), Some(r.trim())),
        None => (t, None),
    };
    let expected = "expected `flat`, `iso8608:CLASS` (CLASS = A..H) or `psd:gd=G_D_N0_M3,w=WAVINESS`";
    match (head.to_ascii_lowercase().as_str(), rest) {
        ("flat", None) => Ok(Roughness::Flat),
        ("iso8608", Some(c)) => IsoClass::from_letter(c).map(Roughness::Iso8608).map_err(|_| {
            TerrainError::spec(TERRAIN, format!("unknown ISO 8608 class `{c}` in `{t}`; expected A..H"))
        }),
        ("psd", Some(kv)) => {
            let (mut gd, mut w) = (None, None);
            for item in kv.split(',') {
                let Some((k, v)) = item.split_once('=') else {
                    return Err(TerrainError::spec(
                        TERRAIN,
                        format!("`{item}` in `{t}` is not KEY=VALUE; {expected}"),
                    ));
                };
                let v: f64 = v.trim().parse().map_err(|_| {
                    TerrainError::spec(TERRAIN, format!("`{}` in `{t}` is not a number", v.trim()))
                })?;
                let slot = match k.trim() {
                    "gd" => &mut gd,
                    "w" => &mut w,
                    other => {
                        return Err(TerrainError::spec(
                            TERRAIN,
                            format!("unknown key `{other}` in `{t}`; the keys are gd (m^3) and w"),
                        ))
                    }
                };
                if slot.replace(v).is_some() {
                    return Err(TerrainError::spec(
                        TERRAIN,
                        format!("key `{}` given twice in `{t}`", k.trim()),
                    ));
                }
            }
            let (Some(gd_n0_m3), Some(waviness)) = (gd, w) else {
                return Err(TerrainError::spec(TERRAIN, format!("`{t}` needs both gd= and w=; {expected}")));
            };
            if !(gd_n0_m3.is_finite() && gd_n0_m3 > 0.0) {
                return Err(TerrainError::spec(
                    TERRAIN,
                    format!("gd = {gd_n0_m3} must be a positive G_d(n0) in m^3 (e.g. gd=3782.5e-6)"),
                ));
            }
            if !(waviness.is_finite() && waviness > 0.0 && waviness <= 10.0) {
                return Err(TerrainError::spec(TERRAIN, format!("w = {waviness} must be in (0, 10]")));
            }
            Ok(Roughness::PowerLaw { gd_n0_m3, waviness })
        }
        _ => Err(TerrainError::spec(TERRAIN, format!("cannot read `{t}`; {expected}"))),
    }
}

/// Parses `--terrain-band N_MIN,N_MAX` (cycles/m) and validates it.
pub fn parse_band(s: &str) -> Result<Band, TerrainError> {
    let opt = "--terrain-band";
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [a, b] = parts[..] else {
        return Err(TerrainError::spec(opt, format!("`{s}` must be N_MIN,N_MAX in cycles/m, e.g. 0.01,10")));
    };
    let num = |v: &str| {
        v.parse::<f64>().map_err(|_| TerrainError::spec(opt, format!("`{v}` in `{s}` is not a number")))
    };
    let band = Band { n_min: num(a)?, n_max: num(b)? };
    band.validate().map_err(|e| match e {
        TerrainError::Spec { reason, .. } => TerrainError::spec(opt, reason),
        other => other,
    })?;
    Ok(band)
}

/// Parses `--track-coherence`: `independent`, `identical` or `isotropic`
/// (the latter needs `track_width_m`, m, e.g. from `--track-width`).
pub fn parse_coherence(s: &str, track_width_m: Option<f64>) -> Result<Coherence, TerrainError> {
    let opt = "--track-coherence";
    let c = match s.trim().to_ascii_lowercase().as_str() {
        "independent" => Coherence::Independent,
        "identical" => Coherence::Identical,
        "isotropic" => Coherence::Isotropic {
            track_width_m: track_width_m.ok_or_else(|| {
                TerrainError::spec(opt, "`isotropic` needs the track width: give --track-width M (m)")
            })?,
        },
        other => {
            return Err(TerrainError::spec(
                opt,
                format!("unknown coherence `{other}`; expected independent, identical or isotropic"),
            ))
        }
    };
    c.validate()?;
    Ok(c)
}
