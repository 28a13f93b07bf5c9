//! Frequency-domain response statistics of a linear(ised) vehicle: the
//! "spectral method", no time integration.
//!
//! With the vehicle linearised about its static equilibrium (flat ground,
//! loads off; [`ridelab_model::frf`]), a one-sided terrain elevation PSD
//! `G_d(n)` (m^3, n in cycle/m) seen at speed v gives the temporal PSD
//! `S_r(f) = G_d(f/v)/v` (m^2/Hz) on each track. Each track's FRF
//! `H_L`, `H_R` sums its contacts with their wheelbase delays
//! ([`ridelab_model::frf::Frf::track`]); the tracks' coherency is
//! `gamma(n)` (0 independent, 1 identical, the isotropic model otherwise),
//! so a response has the one-sided PSD
//!
//! ```text
//! S_y(f) = S_r(f)*(|H_L|^2 + |H_R|^2 + 2*gamma*Re(H_L*conj(H_R)))
//! ```
//!
//! plus a spectral line at each rotating eccentric's frequency f_e with
//! variance `|H_e(f_e)*m_e*e*(2*pi*f_e)^2|^2/2`. The r.m.s. is the square
//! root of `integral S_y df` (trapezoid on a log grid over the terrain's
//! temporal band) plus the lines; the weighted r.m.s. weights both by
//! `|W(f)|^2`. The sampled profile's linear interpolation (sample spacing
//! dx) is included as the factor `sinc^2(n*dx)` on `G_d`, so that the
//! result is comparable with a time-domain run on the same terrain grid.
//!
//! Exact for linear elements and Gaussian terrain, in the limit of long
//! runs (no start-up transient, no finite-record scatter). For the preset it
//! is an approximation: the Bekker tyre law (n = 1.01) and the |v|v dampers
//! are linearised (tangent by default: the |v|v terms then give no damping
//! at rest, which is far from the truth for HPI/HI/PI; use
//! `Linearisation::Statistical` with a velocity r.m.s., or per element
//! `Linearisation::Gaussian` from a run's response levels), and unilateral
//! contacts are assumed closed unless a contact probability is given. Where
//! contacts open often the method is not a good approximation even so: on
//! the preset at roughness scale 1 (rear tyres unloaded 10-25 % of the
//! time) the cab pitch is 16 % low with closed contacts and 18 % low with
//! the contacts linearised statistically (`docs/accuracy.md`, "The
//! spectral method against the time domain"); at the calibrated scale
//! 0.143 it agrees with long runs within their statistical error.

use ridelab_model::elements::Linearisations;
use ridelab_model::frf::{default_outputs, frf_with, log_frequencies, FrfError, InputKind};
use ridelab_model::vehicle::LoadLaw;
use ridelab_model::{Assembly, VehicleFile};
use ridelab_terrain::{TerrainSpec, Track};
use std::collections::BTreeMap;

/// One response by the spectral method.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SpectralResponse {
    /// Unit of the response (e.g. `m/s^2`).
    pub unit: String,
    /// Weighting applied for `weighted_rms` (None: none named).
    pub weighting: Option<String>,
    /// Unweighted r.m.s., in `unit`.
    pub rms: f64,
    /// Weighted r.m.s., in `unit`.
    pub weighted_rms: Option<f64>,
    /// r.m.s. of the terrain-driven (continuous) part alone, in `unit`.
    pub terrain_rms: f64,
    /// r.m.s. of the eccentric lines alone, in `unit`.
    pub eccentric_rms: f64,
    /// The continuous PSD on `frequency_hz`, unit^2/Hz (not serialised).
    #[serde(skip, default)]
    pub psd: Vec<f64>,
}

/// The spectral method's result.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpectralResult {
    /// Frequency grid of the continuous part, Hz (not serialised).
    #[serde(skip)]
    pub frequency_hz: Vec<f64>,
    /// Responses by name.
    pub responses: BTreeMap<String, SpectralResponse>,
    /// What was assumed.
    pub method: &'static str,
}

/// What `ridelab simulate --method spectral --json` prints.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SpectralReport {
    /// The ridelab version that made it.
    pub ridelab_version: String,
    /// The vehicle's name.
    pub vehicle: String,
    /// The mount variant (None: the vehicle has none).
    pub mount: Option<String>,
    /// The settings.
    pub config: SpectralSettings,
    /// Responses by name.
    pub responses: BTreeMap<String, SpectralResponse>,
    /// What was assumed.
    pub method: String,
    /// Wall time, s (not reproducible).
    pub wall_time_s: f64,
    /// Parameters outside their plausible ranges
    /// ([`crate::scenario::Prepared::warnings`]); the method went on with them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// The `config` block of a spectral summary.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SpectralSettings {
    /// Always `spectral` (what `--linearise-at` refuses to read levels from).
    pub method: String,
    /// Travel speed, m/s.
    pub speed_m_per_s: f64,
    /// The linearisation, in words.
    pub linearisation: String,
    /// Connection -> its linearisation (those not at their tangent).
    pub linearisation_by_connection: BTreeMap<String, crate::linear_report::ConnectionLinearisation>,
    /// The terrain whose PSD drives it.
    pub terrain: crate::scenario::TerrainReport,
    /// The rotating eccentric loads.
    pub loads: Vec<crate::scenario::LoadReport>,
}

/// Frequencies of the spectral method's continuous part.
pub const SPECTRAL_POINTS: usize = 4000;

/// The spectral method on a prepared scenario (its generated terrain's PSD,
/// its speed and loads), linearised as `lin` (`lin_text` describes it).
pub fn spectral_report(
    prepared: &crate::scenario::Prepared,
    lin: &Linearisations,
    lin_text: &str,
) -> Result<SpectralReport, SpectralError> {
    let Some(spec) = prepared.terrain else {
        return Err(SpectralError::Invalid("needs a terrain PSD, not a profile file".into()));
    };
    let (asm, speed) = (&prepared.assembly, prepared.scenario.speed_m_per_s);
    let wall = std::time::Instant::now();
    let r = spectral_response(&prepared.vehicle, asm, &spec, speed, SPECTRAL_POINTS, lin.clone())?;
    Ok(SpectralReport {
        ridelab_version: env!("CARGO_PKG_VERSION").into(),
        vehicle: asm.name.clone(),
        mount: prepared.mount_name(),
        config: SpectralSettings {
            method: "spectral".into(),
            speed_m_per_s: speed,
            linearisation: lin_text.into(),
            linearisation_by_connection: crate::linear_report::linearisation_by_connection(asm, lin),
            terrain: prepared.terrain_report(0, 1.0),
            loads: prepared.loads_report(),
        },
        responses: r.responses,
        method: r.method.into(),
        wall_time_s: wall.elapsed().as_secs_f64(),
        warnings: prepared.warnings.clone(),
    })
}

/// Errors of the spectral method.
#[derive(Debug, thiserror::Error)]
pub enum SpectralError {
    /// The FRF failed.
    #[error(transparent)]
    Frf(#[from] FrfError),
    /// A bad parameter.
    #[error("spectral method: {0}")]
    Invalid(String),
}

fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        1.0
    } else {
        (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x)
    }
}

/// Response statistics of `asm` (mount already chosen) driving at
/// `speed_m_per_s` over terrain `terrain`, with the vehicle's eccentric
/// loads, on `points` log-spaced frequencies of the terrain band.
pub fn spectral_response(
    vehicle: &VehicleFile,
    asm: &Assembly,
    terrain: &TerrainSpec,
    speed_m_per_s: f64,
    points: usize,
    lin: impl Into<Linearisations>,
) -> Result<SpectralResult, SpectralError> {
    let lin = lin.into();
    if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
        return Err(SpectralError::Invalid(format!("speed must be > 0 m/s, got {speed_m_per_s}")));
    }
    let outputs = default_outputs(vehicle);
    let psd = terrain.psd();
    let (f_lo, f_hi) = match &psd {
        Some(p) => (p.band.n_min * speed_m_per_s, p.band.n_max * speed_m_per_s),
        None => (0.1, 1.0),
    };
    let freqs = log_frequencies(f_lo, f_hi, points.max(2));
    let frf = frf_with(asm, &outputs, &freqs, &lin)?;
    let hl = frf.track(Track::Left, speed_m_per_s)?;
    let hr = frf.track(Track::Right, speed_m_per_s)?;
    let n_out = outputs.len();
    let mut cont = vec![vec![0.0; freqs.len()]; n_out];
    if let Some(p) = &psd {
        for (k, &f) in freqs.iter().enumerate() {
            let n = f / speed_m_per_s;
            let s_r = terrain.scale * terrain.scale * p.psd_m3(n) * sinc(n * terrain.spacing_m).powi(2)
                / speed_m_per_s;
            let gamma = terrain.coherence.coherency(n, p.waviness);
            for (o, c) in cont.iter_mut().enumerate() {
                let a = hl.as_ref().map(|h| h[k][o]).unwrap_or((0.0, 0.0));
                let b = hr.as_ref().map(|h| h[k][o]).unwrap_or((0.0, 0.0));
                let cross = a.0 * b.0 + a.1 * b.1; // Re(a*conj(b))
                c[k] = s_r * (a.0 * a.0 + a.1 * a.1 + b.0 * b.0 + b.1 * b.1 + 2.0 * gamma * cross);
            }
        }
    }
    // Eccentric lines: the FRF of each load at its own frequency.
    let mut lines: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n_out]; // (frequency, variance)
    for (li, l) in asm.loads.iter().enumerate() {
        let LoadLaw::RotatingEccentric(_) = &vehicle.loads[li].law;
        let fe = l.eccentric.frequency_hz;
        let amp = l.eccentric.amplitude_n();
        if fe <= 0.0 || amp == 0.0 {
            continue;
        }
        let h = frf_with(asm, &outputs, &[fe], &lin)?;
        let idx = h
            .inputs
            .iter()
            .position(|i| matches!(i.kind, InputKind::Load { load } if load == li))
            .ok_or_else(|| SpectralError::Invalid(format!("no FRF input for load `{}`", l.name)))?;
        for (o, line) in lines.iter_mut().enumerate() {
            let (re, im) = h.h[0][o][idx];
            line.push((fe, 0.5 * (re * re + im * im) * amp * amp));
        }
    }
    let trapz = |g: &dyn Fn(usize) -> f64| -> f64 {
        freqs.windows(2).enumerate().map(|(k, w)| 0.5 * (g(k) + g(k + 1)) * (w[1] - w[0])).sum()
    };
    let mut responses = BTreeMap::new();
    for (o, out) in outputs.iter().enumerate() {
        let r = vehicle.responses.iter().find(|r| r.name == out.name).expect("outputs come from responses");
        let weighting: Option<ridelab_comfort::Weighting> =
            r.weighting.as_deref().and_then(|w| w.parse().ok());
        let var_t = trapz(&|k| cont[o][k]);
        let var_e: f64 = lines[o].iter().map(|l| l.1).sum();
        let weighted_rms = weighting.map(|w| {
            let wt = trapz(&|k| w.magnitude(freqs[k]).powi(2) * cont[o][k]);
            let we: f64 = lines[o].iter().map(|(f, v)| w.magnitude(*f).powi(2) * v).sum();
            (wt + we).sqrt()
        });
        let d = asm.dof_index(&out.dof).expect("checked by the FRF");
        responses.insert(
            out.name.clone(),
            SpectralResponse {
                unit: out.unit(asm.dof_units[d]),
                weighting: weighting.map(|w| w.to_string()),
                rms: (var_t + var_e).sqrt(),
                weighted_rms,
                terrain_rms: var_t.sqrt(),
                eccentric_rms: var_e.sqrt(),
                psd: cont[o].clone(),
            },
        );
    }
    Ok(SpectralResult {
        frequency_hz: freqs,
        responses,
        method: "spectral: linearised about static equilibrium; Gaussian terrain PSD with track coherency and wheelbase delays; eccentric as spectral lines; long-run limit",
    })
}
