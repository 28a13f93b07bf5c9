//! `ridelab terrain`, and the terrain options shared by the run commands
//! ([`TerrainOptions`], flattened into `simulate` and `compare`).

use super::scenario_flags::lift;
use anyhow::Context;
use ridelab_study::scenario::{read_profile, TerrainRequest};
use ridelab_terrain::spec_parse::parse_band;
use ridelab_terrain::{check, generate, Profile, TerrainSpec};
use std::path::PathBuf;

/// Terrain options of a run. Unset options keep the vehicle's default
/// terrain; `--terrain-csv` replaces generation by a profile file.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct TerrainOptions {
    /// Terrain roughness: `flat`, `iso8608:CLASS` (A..H, w = 2) or
    /// `psd:gd=G,w=W` (G = G_d(n0) in m^3 at n0 = 0.1 cycle/m, W = waviness).
    #[arg(long, value_name = "SPEC")]
    pub terrain: Option<String>,
    /// Read the terrain from a CSV profile (`x_m,left_m,right_m`, metres)
    /// instead of generating it.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with_all = ["terrain", "terrain_band", "track_coherence", "track_width", "seed", "terrain_spacing"]
    )]
    pub terrain_csv: Option<PathBuf>,
    /// Spatial band of generated roughness, N_MIN,N_MAX in cycles/m (e.g. 0.01,10).
    #[arg(long, value_name = "N_MIN,N_MAX")]
    pub terrain_band: Option<String>,
    /// Roughness scale: multiplies every elevation (generated or read), dimensionless.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub roughness_scale: Option<f64>,
    /// Coherence between the left and right tracks: independent, identical or
    /// isotropic (isotropic surface, Dodds & Robson 1973; needs --track-width).
    #[arg(long, value_name = "MODEL")]
    pub track_coherence: Option<String>,
    /// Lateral distance between the two tracks, m (for --track-coherence isotropic).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub track_width: Option<f64>,
    /// Seed of the terrain's random stream (non-negative integer).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_seed)]
    pub seed: Option<u64>,
    /// Sample spacing of generated terrain, m (default: the vehicle's, 0.01 m
    /// for the preset).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub terrain_spacing: Option<f64>,
}

impl TerrainOptions {
    /// The scenario's terrain request these options make. `--terrain-band`
    /// is parsed here (its errors name the option).
    pub fn request(&self) -> anyhow::Result<TerrainRequest> {
        Ok(TerrainRequest {
            roughness: self.terrain.clone(),
            band_cycles_per_m: match &self.terrain_band {
                Some(b) => {
                    let band = parse_band(b)?;
                    Some([band.n_min, band.n_max])
                }
                None => None,
            },
            scale: self.roughness_scale,
            coherence: self.track_coherence.clone(),
            track_width_m: self.track_width,
            seed: self.seed,
            spacing_m: self.terrain_spacing,
            csv: self.terrain_csv.clone(),
        })
    }

    /// The generated terrain's specification: `default` with the options
    /// applied (None: `--terrain-csv`). Errors name the option at fault.
    pub fn spec(&self, default: &TerrainSpec) -> anyhow::Result<Option<TerrainSpec>> {
        self.request()?.spec(default).map_err(lift)
    }

    /// The profile over `need_start_m .. need_end_m` (m along the tracks):
    /// the CSV file, checked to cover the range and scaled; or the
    /// generated terrain covering it. A profile written by `ridelab terrain`
    /// and read back gives the same look-ups bit for bit as generating it
    /// in a run.
    pub fn build_profile(
        &self,
        default: &TerrainSpec,
        need_start_m: f64,
        need_end_m: f64,
    ) -> anyhow::Result<Profile> {
        let Some(spec) = self.spec(default)? else {
            let path = self.terrain_csv.as_ref().expect("no spec means a CSV file");
            let scale = self.roughness_scale.unwrap_or(1.0);
            return read_profile(path, need_start_m, need_end_m, scale).map_err(lift);
        };
        Ok(generate(&spec, need_start_m, need_end_m)?)
    }
}

fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("`{s}` is not a seed: expected an integer 0 ..= {}", u64::MAX))
}

/// Arguments of `ridelab terrain`.
#[derive(clap::Args, Clone, Debug)]
pub struct Args {
    /// Length of the profile, m (samples from x = 0 to at least the length).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub length: f64,
    /// Sample spacing, m (default: the preset terrain's, 0.01 m).
    #[arg(long, value_name = "M", conflicts_with = "terrain_spacing", allow_negative_numbers = true)]
    pub spacing: Option<f64>,
    /// Output CSV file (`x_m,left_m,right_m`, metres).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Print the estimated PSD against the target, the r.m.s. and the ISO 8608 class.
    #[arg(long)]
    pub check: bool,
    /// Print what was written (and the check, with --check) as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Terrain options.
    #[command(flatten)]
    pub terrain: TerrainOptions,
}

/// Checks the options of `ridelab terrain` (usage errors, exit code 2) and
/// returns the terrain options with `--spacing` applied. Generates nothing
/// and reads no file.
pub fn prepare(args: &Args) -> anyhow::Result<TerrainOptions> {
    if !(args.length.is_finite() && args.length > 0.0) {
        crate::usage!("--length: must be a positive number of metres, got {}", args.length);
    }
    let mut opts = args.terrain.clone();
    if let Some(dx) = args.spacing {
        opts.terrain_spacing = Some(dx);
    }
    if opts.terrain_csv.is_none() {
        opts.spec(&TerrainSpec::jiao2020())?;
    }
    Ok(opts)
}

/// Runs `ridelab terrain`: generates (or reads and rescales) a profile over
/// `0 .. length` and writes it as CSV.
pub fn run(args: Args) -> anyhow::Result<()> {
    let opts = prepare(&args)?;
    let default = TerrainSpec::jiao2020();
    let profile = opts.build_profile(&default, 0.0, args.length)?;
    if let Err(e) = profile.write_csv_path(&args.out) {
        // A write failure is a runtime error (exit code 1), not bad input.
        let cause = std::error::Error::source(&e).map_or_else(|| e.to_string(), ToString::to_string);
        anyhow::bail!("--out {}: cannot write the profile: {cause}", args.out.display());
    }
    let (a, b) = profile.range_m();
    eprintln!("wrote {} samples, x = {a} .. {b} m, to {}", profile.x_m().len(), args.out.display());
    let checked = if args.check { Some(check_against_spectrum(&opts, &default, &profile)?) } else { None };
    if args.json {
        let doc = serde_json::json!({
            "out": args.out.display().to_string(),
            "samples": profile.x_m().len(),
            "x_first_m": a,
            "x_last_m": b,
            "spacing_m": profile.uniform_spacing_m(),
            "check": checked.as_ref().map(Checked::to_json),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else if let Some(c) = &checked {
        print!("{c}");
    }
    Ok(())
}

/// The outcome of `--check`: against which spectrum, and the report.
enum Checked {
    /// A flat terrain: nothing to check.
    Flat,
    /// The report; `default_spectrum` when a CSV profile was checked against
    /// the default terrain's spectrum at its scale.
    Report { report: Box<check::CheckReport>, default_spectrum: bool },
}

impl std::fmt::Display for Checked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Checked::Flat => writeln!(f, "flat terrain: nothing to check"),
            Checked::Report { report, default_spectrum } => {
                if *default_spectrum {
                    writeln!(f, "(checked against the default terrain spectrum)")?;
                }
                write!(f, "{report}")
            }
        }
    }
}

impl Checked {
    /// The check as JSON, units in the keys.
    fn to_json(&self) -> serde_json::Value {
        let Checked::Report { report: r, default_spectrum } = self else {
            return serde_json::json!({ "flat": true });
        };
        let bands = |b: &[check::BandCheck]| -> Vec<serde_json::Value> {
            b.iter()
                .map(|b| {
                    serde_json::json!({
                        "n_lo_cycles_per_m": b.n_lo, "n_hi_cycles_per_m": b.n_hi, "bins": b.bins,
                        "estimate_m3": b.estimate_m3, "target_m3": b.target_m3,
                        "ratio": b.ratio(), "ratio_rel_sd": b.rel_sd,
                    })
                })
                .collect()
        };
        let fit =
            |f: Option<(f64, f64)>| f.map(|(gd, w)| serde_json::json!({ "gd_n0_m3": gd, "waviness": w }));
        serde_json::json!({
            "flat": false,
            "against_default_spectrum": default_spectrum,
            "target": {
                "gd_n0_m3": r.target.gd_n0_m3, "waviness": r.target.waviness,
                "n_min_cycles_per_m": r.target.band.n_min, "n_max_cycles_per_m": r.target.band.n_max,
            },
            "welch_segments": r.segments,
            "segment_m": r.segment_m,
            "length_m": r.length_m,
            "rms_m": { "left": r.rms_m[0], "right": r.rms_m[1] },
            "target_rms_m": r.target_rms_m,
            "rms_rel_sd": r.rms_rel_sd,
            "fit": { "left": fit(r.fit[0]), "right": fit(r.fit[1]) },
            "bands": { "left": bands(&r.bands[0]), "right": bands(&r.bands[1]) },
            "coherency": r.coherency,
        })
    }
}

/// `--check`: the profile against its spectrum (a CSV profile against the
/// default spectrum at its scale).
fn check_against_spectrum(
    opts: &TerrainOptions,
    default: &TerrainSpec,
    profile: &Profile,
) -> anyhow::Result<Checked> {
    let scaled_default = TerrainSpec { scale: opts.roughness_scale.unwrap_or(1.0), ..*default };
    let spec = opts.spec(default)?.unwrap_or(scaled_default);
    match spec.psd() {
        Some(mut psd) if spec.scale > 0.0 => {
            // Elevations times `scale`: the PSD times `scale^2`.
            psd.gd_n0_m3 *= spec.scale * spec.scale;
            let report = check::check_profile(profile, &psd).context("--check")?;
            Ok(Checked::Report { report: Box::new(report), default_spectrum: opts.terrain_csv.is_some() })
        }
        _ => Ok(Checked::Flat),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_terrain::{Coherence, Track};

    /// `ridelab terrain` then `--terrain-csv` gives the same profile look-ups,
    /// bit for bit, as generating the terrain inside the run.
    #[test]
    fn written_profile_read_back_equals_in_run_generation() {
        let dir = std::env::temp_dir().join(format!("ridelab-terrain-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("t.csv");
        let opts = TerrainOptions {
            terrain: Some("psd:gd=3782.5e-6,w=2.14".into()),
            seed: Some(42),
            roughness_scale: Some(0.5),
            terrain_spacing: Some(0.02),
            ..Default::default()
        };
        // Written unscaled, scaled when read (and the reverse: written scaled, read at scale 1).
        let unscaled = TerrainOptions { roughness_scale: None, ..opts.clone() };
        run(Args {
            length: 200.0,
            spacing: None,
            out: out.clone(),
            check: false,
            json: false,
            terrain: unscaled,
        })
        .unwrap();
        let default = TerrainSpec::jiao2020();
        let need = 2.86 + 0.83 * 100.0;
        let in_run = opts.build_profile(&default, 0.0, need).unwrap();
        let csv = TerrainOptions {
            terrain_csv: Some(out.clone()),
            roughness_scale: Some(0.5),
            ..Default::default()
        };
        let read = csv.build_profile(&default, 0.0, need).unwrap();
        for k in 0..3000 {
            let x = need * k as f64 / 2999.0;
            for t in [Track::Left, Track::Right] {
                assert_eq!(in_run.elevation_and_slope(t, x), read.elevation_and_slope(t, x));
            }
        }
        // Too short a file is refused, naming the option.
        let e = csv.build_profile(&default, 0.0, 250.0).unwrap_err();
        assert!(format!("{e:#}").contains("--terrain-csv"), "{e:#}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn options_override_the_default_and_name_bad_values() {
        let d = TerrainSpec::jiao2020();
        assert_eq!(TerrainOptions::default().spec(&d).unwrap(), Some(d));
        let o = TerrainOptions {
            terrain: Some("iso8608:C".into()),
            terrain_band: Some("0.05,5".into()),
            track_coherence: Some("isotropic".into()),
            track_width: Some(1.89),
            seed: Some(7),
            ..Default::default()
        };
        let s = o.spec(&d).unwrap().unwrap();
        assert_eq!(s.roughness, ridelab_terrain::Roughness::Iso8608(ridelab_terrain::IsoClass::C));
        assert_eq!(s.coherence, Coherence::Isotropic { track_width_m: 1.89 });
        assert_eq!((s.seed, s.band.n_min, s.band.n_max), (7, 0.05, 5.0));
        let bad = TerrainOptions { track_width: Some(1.0), ..Default::default() };
        assert!(bad.spec(&d).unwrap_err().to_string().contains("--track-width"));
        let bad = TerrainOptions { roughness_scale: Some(f64::NAN), ..Default::default() };
        assert!(bad.spec(&d).unwrap_err().to_string().contains("--roughness-scale"));
        assert!(parse_seed("-1").unwrap_err().contains("seed"));
        assert_eq!(parse_seed("18446744073709551615"), Ok(u64::MAX));
    }
}
