//! A run's terrain, described for summaries and reports.

use super::terrain::TerrainOptions;
use ridelab_terrain::spec::Roughness;
use ridelab_terrain::TerrainSpec;
use serde_json::json;

impl TerrainOptions {
    /// `{"summary": text, "csv": path?, "spec": TerrainSpec?}` of the terrain these options select.
    pub fn describe(&self, default: &TerrainSpec) -> serde_json::Value {
        if let Some(p) = &self.terrain_csv {
            let scale = self.roughness_scale.unwrap_or(1.0);
            return json!({
                "summary": format!("CSV profile {} (scale {scale})", p.display()),
                "csv": p.display().to_string(),
                "scale": scale,
            });
        }
        match self.spec(default) {
            Ok(s) => json!({ "summary": summary(&s), "spec": s }),
            Err(e) => json!({ "summary": format!("invalid: {e:#}") }),
        }
    }
}

/// One line describing a terrain spec.
pub fn summary(s: &TerrainSpec) -> String {
    let rough = match s.roughness {
        Roughness::Flat => return "flat".to_string(),
        Roughness::Iso8608(c) => format!("ISO 8608 class {c:?}"),
        Roughness::PowerLaw { gd_n0_m3, waviness } => format!("G_d(n0) = {gd_n0_m3:e} m^3, w = {waviness}"),
    };
    format!(
        "{rough}, band {}-{} cycle/m, {:?} tracks, seed {}, spacing {} m, scale {}",
        s.band.n_min,
        s.band.n_max,
        s.coherence,
        s.seed,
        s.spacing_m,
        // Five significant digits of a calibrated scale; the exact value is in the JSON.
        format!("{:.5}", s.scale).trim_end_matches('0').trim_end_matches('.')
    )
}
