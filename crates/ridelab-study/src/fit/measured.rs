//! The measured record as the fit sees it: the mapped columns read by the
//! measurement reader ([`ridelab_comfort::csv_input::read_csv`], every
//! dialect `evaluate` reads, at the file's own sample rate), cut to the
//! run's statistics window `[settle_s, duration_s]` (the record's time
//! zero is the run's), its spectra and r.m.s. values and the bands' noise
//! floor and weights ([`super::objective`]).

use super::objective::{self, MeasuredBands};
use super::request::{FitError, FitRequest};
use ridelab_comfort::csv_input::read_csv;
use ridelab_comfort::{evaluate_channel, EvaluationOptions, Weighting};

/// The measured channels over the window.
#[derive(Debug, Clone)]
pub struct Measured {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The record's length, s.
    pub duration_s: f64,
    /// Per channel: the window's samples, m/s^2.
    pub series: Vec<Vec<f64>>,
    /// Per channel: the PSD over the window.
    pub psd: Vec<ridelab_signal::Psd>,
    /// Per channel: the fit bands.
    pub bands: Vec<MeasuredBands>,
    /// Per channel: a_w with the response's weighting (or the unweighted r.m.s.), m/s^2.
    pub rms: Vec<f64>,
}

/// Reads the request's measured file for the fit bands `bands` with Welch
/// segments of `segment_s`; `weightings` per channel (None: unweighted).
pub fn read(
    req: &FitRequest,
    bands: &[i32],
    segment_s: f64,
    weightings: &[Option<Weighting>],
) -> Result<Measured, FitError> {
    let s = &req.scenario;
    let columns: Vec<String> = req.channels.iter().map(|c| c.column.clone()).collect();
    let opts = req
        .measured_read
        .options(req.measured_sample_rate_hz, Some(columns.clone()))
        .map_err(super::request::measured_read_error)?;
    let signals = read_csv(&req.measured, &opts)?;
    let fs = signals.sample_rate_hz;
    let n_all = signals.channels.first().map_or(0, Vec::len);
    // The time of the last sample (the first is at 0).
    let have_s = n_all.saturating_sub(1) as f64 / fs;
    let window_s = s.duration_s - s.settle_s;
    // The run's window holds its samples at settle <= t <= duration, both
    // ends included; the measured window is the same span at the record's
    // rate, so the record must reach t = duration.
    let need = (s.duration_s * fs + 1e-6).floor() as usize + 1;
    if n_all < need {
        return Err(FitError::TooShort {
            file: req.measured.clone(),
            have_s,
            need_s: s.duration_s,
            settle_s: s.settle_s,
            window_s,
        });
    }
    let start = ((s.settle_s - 1e-9) * fs).ceil().max(0.0) as usize;
    let end = need.min(n_all);
    let last_floor_band = (10.0 * (0.45 * fs).log10() - 0.5).floor() as i32;
    let first = bands[0];
    if last_floor_band < *bands.last().expect("bands") {
        return Err(FitError::NoBands {
            file: req.measured.clone(),
            fs_hz: fs,
            lo: req.band_hz[0],
            hi: req.band_hz[1],
        });
    }
    let mut m = Measured {
        sample_rate_hz: fs,
        duration_s: have_s,
        series: Vec::new(),
        psd: Vec::new(),
        bands: Vec::new(),
        rms: Vec::new(),
    };
    let bad = |c: &str, reason: String| FitError::MeasuredChannel {
        file: req.measured.clone(),
        column: c.to_string(),
        reason,
    };
    for (c, w) in columns.iter().zip(weightings) {
        let all = signals.require(c)?;
        let window = &all[start..end];
        let psd = objective::psd(window, fs, segment_s).map_err(|e| bad(c, e.to_string()))?;
        let all_rms = objective::band_rms(&psd, first, last_floor_band);
        m.bands.push(objective::measured_bands(&all_rms, first, bands));
        m.psd.push(psd);
        let rms = match w {
            Some(w) => {
                let opts = EvaluationOptions {
                    stats_start_s: s.settle_s,
                    skip_start_up: false,
                    ..Default::default()
                };
                evaluate_channel(&all[..end], fs, *w, &opts).map_err(|e| bad(c, e.to_string()))?.weighted_rms
            }
            None => (window.iter().map(|x| x * x).sum::<f64>() / window.len() as f64).sqrt(),
        };
        m.rms.push(rms);
        m.series.push(window.to_vec());
    }
    Ok(m)
}
