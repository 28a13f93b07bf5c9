//! `ridelab._ridelab`: the Python extension behind the package `ridelab`
//! (`python/ridelab`), built by maturin from the library crates.
//!
//! Conventions: every function takes its request as JSON text, built by the
//! Python layer from keyword arguments, and returns the result as JSON text
//! (the same serialiser as the command line's `--json`, so the same keys
//! and the same numbers; the Python layer parses it with `json.loads`,
//! which reads the shortest round-trip form back to the same f64). Sample
//! arrays cross as little-endian f64 bytes (`numpy.frombuffer`), row after
//! row. Bad input raises `ValueError`; a failure of a run raises
//! `ridelab.RunError` (a `RuntimeError`). The GIL is released during runs.
#![deny(missing_docs)]

mod request;
mod study;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use request::{chain, parse, scenario_failure, Failure, RunCall, VehicleCall};
use ridelab_comfort::assessment::{assess, EvaluationReport};
use ridelab_comfort::iso2631_5::{assess_shocks, ShockOptions, WorkingLife};
use ridelab_comfort::total_value::{Axis, ChannelPlace, Location};
use ridelab_comfort::{evaluate_channel, EvaluationOptions, Realisation, Weighting};
use ridelab_model::{Assembly, Recorder};
use ridelab_study::compare_run::{self, CalibrationRequest, CompareHooks, CompareRequest, CompareRunError};
use ridelab_study::linear_report::{damper_linearisation, FrfReport, ModesReport};
use ridelab_study::simulate::SimulateError;
use serde::Deserialize;

pyo3::create_exception!(
    ridelab,
    RunError,
    PyRuntimeError,
    "A run failed after its request was accepted (it diverged, or a resource ran out); the message says when and which state."
);

impl From<Failure> for PyErr {
    fn from(f: Failure) -> Self {
        match f {
            Failure::Input(m) => PyValueError::new_err(m),
            Failure::Run(m) => RunError::new_err(m),
        }
    }
}

fn json<T: serde::Serialize>(v: &T) -> Result<String, Failure> {
    serde_json::to_string(v).map_err(|e| Failure::Run(format!("serialising the result: {e}")))
}

fn simulate_failure(e: SimulateError) -> Failure {
    match e {
        SimulateError::Scenario(s) => scenario_failure(s),
        e @ SimulateError::Evaluation(_) => Failure::Input(chain(&e)),
        e => Failure::Run(chain(&e)),
    }
}

fn bytes_of(rows: &[&[f64]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(rows.iter().map(|r| r.len() * 8).sum());
    for r in rows {
        for x in *r {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

/// The time series of a simulate call: its columns' names and the rows.
#[derive(serde::Serialize)]
struct RecordLayout {
    samples: usize,
    columns: Vec<String>,
}

// No `deny_unknown_fields`: serde does not support it with `flatten`; the
// Python layer sends only known keys.
#[derive(Deserialize)]
struct SimulateCall {
    #[serde(flatten)]
    run: RunCall,
    #[serde(default)]
    method: Option<String>,
    #[serde(default)]
    velocity_rms: Option<f64>,
    #[serde(default)]
    max_record_mb: Option<f64>,
}

/// One run (`ridelab simulate --json`); with `record`, also the time series
/// (layout JSON and bytes: `time_s`, then per DOF displacement, velocity,
/// acceleration, the columns of `timeseries.csv`).
#[pyfunction]
#[pyo3(signature = (request, record=false))]
fn simulate<'py>(
    py: Python<'py>,
    request: &str,
    record: bool,
) -> PyResult<(String, Option<String>, Option<Bound<'py, PyBytes>>)> {
    let call: SimulateCall = parse(request, "simulate")?;
    let prepared = call.run.scenario()?.prepare().map_err(scenario_failure)?;
    match call.method.as_deref().unwrap_or("time") {
        "spectral" => {
            if record {
                return Err(Failure::Input("record: the spectral method makes no time series".into()).into());
            }
            if prepared.terrain.is_none() {
                return Err(
                    Failure::Input("method spectral needs a terrain PSD, not terrain_csv".into()).into()
                );
            }
            let (lin, text) = damper_linearisation(call.velocity_rms)
                .map_err(|e| Failure::Input(format!("velocity_rms: {e}")))?;
            let lin = lin.into();
            let r = py
                .detach(|| ridelab_study::spectral::spectral_report(&prepared, &lin, &text))
                .map_err(|e| Failure::Run(chain(&e)))?;
            return Ok((json(&r)?, None, None));
        }
        "time" => {}
        other => {
            return Err(Failure::Input(format!("method: `{other}` is neither `time` nor `spectral`")).into());
        }
    }
    if call.velocity_rms.is_some() {
        return Err(Failure::Input("velocity_rms: only used with method=\"spectral\"".into()).into());
    }
    if !record {
        let report = py.detach(|| ridelab_study::simulate::run(&prepared, None)).map_err(simulate_failure)?;
        return Ok((json(&report)?, None, None));
    }
    let asm = &prepared.assembly;
    let config = prepared.scenario.run_config();
    let samples = ridelab_model::run::sample_count(&config);
    // A vehicle with a seat on a body gets the floor under it, as in timeseries.csv.
    let floor = ridelab_study::seat_floor::SeatFloorPoint::find(&prepared.vehicle, asm);
    let columns = ridelab_study::timeseries::csv_columns(asm, floor.as_ref());
    let limit_mb = call.max_record_mb.unwrap_or(2000.0);
    if !(limit_mb.is_finite() && limit_mb > 0.0) {
        return Err(Failure::Input(format!(
            "max_record_mb: must be a finite number of MB > 0, got {limit_mb}"
        ))
        .into());
    }
    let mb = (samples * columns * 8) as f64 / 1e6;
    if mb > limit_mb {
        return Err(Failure::Input(format!(
            "record: the time series would take {mb:.0} MB ({samples} samples x {columns} columns of 8 bytes); the limit is max_record_mb={limit_mb}. Shorten duration, lower sample_rate or raise max_record_mb"
        ))
        .into());
    }
    let n = asm.n_dof();
    let dofs: Vec<usize> = (0..n).collect();
    let mut rec = Recorder::new(n, &dofs, samples);
    let report =
        py.detach(|| ridelab_study::simulate::run(&prepared, Some(&mut rec))).map_err(simulate_failure)?;
    let mut rows: Vec<&[f64]> = vec![&rec.time_s];
    for s in &rec.series {
        rows.extend([&s.displacement[..], &s.velocity[..], &s.acceleration[..]]);
    }
    // The floor point's vertical acceleration, as `CsvSink` writes it.
    let floor_series: Option<Vec<f64>> = floor.as_ref().map(|p| {
        let mut acc = vec![0.0; n];
        (0..rec.time_s.len())
            .map(|k| {
                for (a, s) in acc.iter_mut().zip(&rec.series) {
                    *a = s.acceleration[k];
                }
                p.row.dot(&acc)
            })
            .collect()
    });
    if let Some(f) = &floor_series {
        rows.push(&f[..]);
    }
    let names = ridelab_study::timeseries::column_names(asm, floor_series.is_some())
        .map_err(|e| Failure::Input(format!("record: {e}")))?;
    let layout = RecordLayout { samples: rec.time_s.len(), columns: names };
    Ok((json(&report)?, Some(json(&layout)?), Some(PyBytes::new(py, &bytes_of(&rows)))))
}

// No `deny_unknown_fields`: serde does not support it with `flatten`; the
// Python layer sends only known keys.
#[derive(Deserialize)]
struct CompareCall {
    #[serde(flatten)]
    run: RunCall,
    #[serde(default)]
    mounts: Option<Vec<String>>,
    #[serde(default)]
    baseline: Option<String>,
    #[serde(default)]
    seeds: Option<u64>,
    #[serde(default)]
    calibrate: Option<String>,
    #[serde(default)]
    controls: Option<Vec<String>>,
    #[serde(default)]
    control_mount: Option<String>,
}

/// Mount variants on the same terrain (`ridelab compare --json`).
#[pyfunction]
fn compare(py: Python<'_>, request: &str) -> PyResult<String> {
    let call: CompareCall = parse(request, "compare")?;
    if call.run.options.contains_key("mount") {
        return Err(
            Failure::Input("mount: compare runs the variants in `mounts`; give mounts=[...]".into()).into()
        );
    }
    let calibration = match call.calibrate.as_deref() {
        None | Some("published") => CalibrationRequest::Published,
        Some("off") => CalibrationRequest::Off,
        Some(t) => CalibrationRequest::Target(
            t.parse().map_err(|e| Failure::Input(format!("calibrate `{t}`: {e}")))?,
        ),
    };
    let req = CompareRequest {
        scenario: call.run.scenario()?,
        mounts: call.mounts,
        baseline: call.baseline,
        seeds: call.seeds.unwrap_or(1),
        calibration,
        keep_series: false,
        controls: call.controls,
        control_mount: call.control_mount,
    };
    let fail = |e: CompareRunError| match e {
        CompareRunError::Scenario(s) => scenario_failure(s),
        e @ CompareRunError::NoVariants { .. } => Failure::Input(chain(&e)),
        e @ CompareRunError::Calibration(_) => Failure::Run(format!("calibrate: {}", chain(&e))),
        e => Failure::Run(chain(&e)),
    };
    let pc = compare_run::prepare(&req).map_err(fail)?;
    let report = py.detach(|| compare_run::run(&pc, &CompareHooks::default())).map_err(fail)?;
    Ok(json(&report)?)
}

// No `deny_unknown_fields`: serde does not support it with `flatten`; the
// Python layer sends only known keys.
#[derive(Deserialize)]
struct LinearCall {
    #[serde(flatten)]
    vehicle: VehicleCall,
    #[serde(default)]
    mount: Option<String>,
    #[serde(default)]
    velocity_rms: Option<f64>,
    #[serde(default)]
    f_min: Option<f64>,
    #[serde(default)]
    f_max: Option<f64>,
    #[serde(default)]
    points: Option<usize>,
    #[serde(default)]
    speed: Option<f64>,
}

impl LinearCall {
    fn assemble(
        &self,
    ) -> Result<
        (ridelab_model::VehicleFile, Assembly, ridelab_model::elements::Linearisations, String),
        Failure,
    > {
        let (v, label) = self.vehicle.load()?;
        let asm = Assembly::new(&v, self.mount.as_deref(), &label).map_err(|e| Failure::Input(chain(&e)))?;
        let (lin, text) = damper_linearisation(self.velocity_rms)
            .map_err(|e| Failure::Input(format!("velocity_rms: {e}")))?;
        Ok((v, asm, lin.into(), text))
    }
}

/// Modes about the static equilibrium (`ridelab modes --json`).
#[pyfunction]
fn modes(request: &str) -> PyResult<String> {
    let call: LinearCall = parse(request, "modes")?;
    if call.f_min.is_some() || call.f_max.is_some() || call.points.is_some() || call.speed.is_some() {
        return Err(
            Failure::Input("modes takes no f_min, f_max, points or speed (those are frf's)".into()).into()
        );
    }
    let (_, asm, lin, text) = call.assemble()?;
    let m = ridelab_model::modal::modal_analysis_with(&asm, &lin).map_err(|e| Failure::Run(chain(&e)))?;
    Ok(json(&ModesReport::new(&asm, &m, &lin, &text))?)
}

/// Frequency responses of the linearised vehicle (`ridelab frf --json`).
#[pyfunction]
fn frf(request: &str) -> PyResult<String> {
    let call: LinearCall = parse(request, "frf")?;
    let (f_min, f_max) = (call.f_min.unwrap_or(0.1), call.f_max.unwrap_or(60.0));
    let (points, speed) = (call.points.unwrap_or(400), call.speed.unwrap_or(0.83));
    if !(f_min.is_finite() && f_min > 0.0) {
        return Err(Failure::Input(format!("f_min: must be a finite number of Hz > 0, got {f_min}")).into());
    }
    if !(f_max.is_finite() && f_max > f_min) {
        return Err(Failure::Input(format!(
            "f_max: must be finite and above f_min ({f_min} Hz), got {f_max}"
        ))
        .into());
    }
    if !(2..=100_000).contains(&points) {
        return Err(Failure::Input(format!("points: must be between 2 and 100000, got {points}")).into());
    }
    if !(speed.is_finite() && speed > 0.0) {
        return Err(Failure::Input(format!("speed: must be a finite number of m/s > 0, got {speed}")).into());
    }
    let (v, asm, lin, text) = call.assemble()?;
    let outputs = ridelab_model::frf::default_outputs(&v);
    if outputs.is_empty() {
        return Err(Failure::Input("the vehicle defines no responses: nothing to compute".into()).into());
    }
    let freqs = ridelab_model::frf::log_frequencies(f_min, f_max, points);
    let r =
        ridelab_model::frf::frf_with(&asm, &outputs, &freqs, &lin).map_err(|e| Failure::Run(chain(&e)))?;
    let report = FrfReport::new(&asm, &r, speed, &text).map_err(|e| Failure::Run(chain(&e)))?;
    Ok(json(&report)?)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TerrainCall {
    length: f64,
    #[serde(default)]
    options: serde_json::Map<String, serde_json::Value>,
}

/// A two-track profile (`ridelab terrain`): its summary (JSON) and the rows
/// `x_m`, `left_m`, `right_m` (bytes).
#[pyfunction]
fn terrain<'py>(py: Python<'py>, request: &str) -> PyResult<(String, Bound<'py, PyBytes>)> {
    let call: TerrainCall = parse(request, "terrain")?;
    if !(call.length.is_finite() && call.length > 0.0) {
        return Err(Failure::Input(format!(
            "length: must be a positive number of metres, got {}",
            call.length
        ))
        .into());
    }
    if let Some(k) = call.options.keys().find(|k| {
        ridelab_study::run_options::RUN_OPTIONS
            .iter()
            .find(|(o, _)| o == k)
            .is_some_and(|(_, f)| !f.starts_with("terrain."))
    }) {
        return Err(Failure::Input(format!("{k}: not a terrain option")).into());
    }
    let s = ridelab_study::run_options::apply(&Default::default(), &call.options)
        .map_err(|e| Failure::Input(e.to_string()))?;
    let default = ridelab_terrain::TerrainSpec::jiao2020();
    let spec = s.terrain.spec(&default).map_err(scenario_failure)?;
    let (profile, summary) = match &spec {
        Some(spec) => (
            py.detach(|| ridelab_terrain::generate(spec, 0.0, call.length))
                .map_err(|e| Failure::Input(chain(&e)))?,
            serde_json::json!({"summary": ridelab_study::scenario::terrain_summary(spec), "spec": spec}),
        ),
        None => {
            let path = s.terrain.csv.clone().expect("no spec means a CSV file");
            let p = ridelab_study::scenario::read_profile(
                &path,
                0.0,
                call.length,
                s.terrain.scale.unwrap_or(1.0),
            )
            .map_err(scenario_failure)?;
            (p, serde_json::json!({"summary": format!("profile file {}", path.display()), "spec": null}))
        }
    };
    use ridelab_terrain::Track;
    let rows = [profile.x_m(), profile.track_m(Track::Left), profile.track_m(Track::Right)];
    Ok((json(&summary)?, PyBytes::new(py, &bytes_of(&rows))))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ChannelCall {
    name: String,
    place: String,
    #[serde(default)]
    weighting: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvaluateCall {
    channels: Vec<ChannelCall>,
    samples: usize,
    sample_rate_hz: f64,
    #[serde(default)]
    exposure_hours: Option<f64>,
    #[serde(default)]
    stats_start: Option<f64>,
    #[serde(default)]
    realisation: Option<String>,
    #[serde(default)]
    integration_time: Option<f64>,
    /// ISO 2631-5 of the `seat:z` channel, with this working life (Annex C).
    #[serde(default)]
    iso2631_5: Option<WorkingLife>,
}

/// ISO 2631-1 evaluation of sampled channels (`ridelab evaluate --json`);
/// `data` holds the channels' samples, one row per channel.
#[pyfunction]
fn evaluate(py: Python<'_>, request: &str, data: &[u8]) -> PyResult<String> {
    let call: EvaluateCall = parse(request, "evaluate")?;
    let realisation_text = call.realisation.as_deref().unwrap_or("exact");
    let Ok(realisation) = realisation_text.parse::<Realisation>() else {
        return Err(Failure::Input(format!(
            "realisation: `{realisation_text}` is neither `exact` nor `iir`"
        ))
        .into());
    };
    let hours = call.exposure_hours.unwrap_or(8.0);
    if let Err(reason) = ridelab_comfort::judgement::check_exposure_hours(hours) {
        return Err(Failure::Input(format!("exposure_hours: {reason}")).into());
    }
    let fs = call.sample_rate_hz;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(
            Failure::Input(format!("sample_rate_hz: must be a finite number of Hz > 0, got {fs}")).into()
        );
    }
    let n = call.samples;
    if data.len() != 8 * n * call.channels.len() {
        return Err(Failure::Input(format!(
            "signal: {} bytes for {} channels of {n} samples",
            data.len(),
            call.channels.len()
        ))
        .into());
    }
    let values: Vec<f64> =
        data.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
    let opts = EvaluationOptions {
        realisation,
        stats_start_s: call.stats_start.unwrap_or(0.0),
        // As `evaluate`: without a start, the statistics start after the filter's start-up.
        skip_start_up: call.stats_start.is_none(),
        integration_time_s: call.integration_time.unwrap_or(1.0),
        ..Default::default()
    };
    let mut channels = Vec::new();
    for (k, c) in call.channels.iter().enumerate() {
        let samples = &values[k * n..(k + 1) * n];
        if let Some(i) = samples.iter().position(|x| !x.is_finite()) {
            return Err(Failure::Input(format!(
                "signal `{}`: sample {i} is {} (every sample must be finite)",
                c.name, samples[i]
            ))
            .into());
        }
        let place: ChannelPlace =
            c.place.parse().map_err(|e| Failure::Input(format!("place of `{}`: {}", c.name, chain(&e))))?;
        if let Some((other, _, _)) = channels.iter().find(|(_, p, _)| *p == place) {
            return Err(Failure::Input(format!(
                "place: `{other}` and `{}` are both mapped to {place}; one channel per location and axis",
                c.name
            ))
            .into());
        }
        let weighting: Weighting = match &c.weighting {
            Some(w) => {
                w.parse().map_err(|e| Failure::Input(format!("weighting of `{}`: {}", c.name, chain(&e))))?
            }
            None => place
                .default_weighting()
                .map_err(|e| Failure::Input(format!("place of `{}`: {}", c.name, chain(&e))))?,
        };
        let eval = py
            .detach(|| evaluate_channel(samples, fs, weighting, &opts))
            .map_err(|e| Failure::Input(format!("signal `{}`: {}", c.name, chain(&e))))?;
        channels.push((c.name.clone(), place, eval));
    }
    let iso2631_5 = match call.iso2631_5 {
        Some(working_life) => {
            let seat_z = ChannelPlace { location: Location::Seat, axis: Axis::Z };
            let Some(k) = channels.iter().position(|(_, p, _)| *p == seat_z) else {
                return Err(Failure::Input(
                    "iso2631_5: needs a channel at place `seat:z` (the seat's vertical acceleration)".into(),
                )
                .into());
            };
            let samples = &values[k * n..(k + 1) * n];
            // The statistics start as ISO 2631-1's do: the caller's, or after the spine filter's start-up.
            let shock = ShockOptions {
                exposure_hours: hours,
                working_life,
                stats_start_s: opts.stats_start_s,
                skip_start_up: opts.skip_start_up,
            };
            let s = py
                .detach(|| assess_shocks(samples, fs, &shock))
                .map_err(|e| Failure::Input(format!("iso2631_5: {}", chain(&e))))?;
            Some(s)
        }
        None => None,
    };
    // SEAT and the transmissibility for a `seat:z` and a `floor:z` channel, as for a file.
    let seat_transmission = ridelab_comfort::measurement::seat_transmission_of(
        &channels,
        |name| call.channels.iter().position(|c| c.name == name).map(|k| &values[k * n..(k + 1) * n]),
        fs,
    )
    .transpose()
    .map_err(|e| Failure::Input(format!("seat_transmission: {}", chain(&e))))?;
    let assessment = assess(channels, hours).map_err(|e| Failure::Input(chain(&e)))?;
    let report = EvaluationReport {
        file: "<numpy>".into(),
        sample_rate_hz: fs,
        realisation,
        assessment,
        iso2631_5,
        seat_transmission,
    };
    Ok(json(&report)?)
}

#[derive(Deserialize)]
struct SeatTestCall {
    #[serde(flatten)]
    vehicle: VehicleCall,
    /// The request's other fields ([`SeatTestRequest`]'s serde form, without `vehicle`).
    #[serde(default)]
    test: serde_json::Value,
}

/// A seat on a virtual shaker (`ridelab seat-test --json`).
#[pyfunction]
fn seat_test(py: Python<'_>, request: &str) -> PyResult<String> {
    use ridelab_study::seat_test::{SeatTestError, SeatTestRequest};
    let call: SeatTestCall = parse(request, "seat_test")?;
    let mut req: SeatTestRequest = match call.test {
        serde_json::Value::Null => SeatTestRequest::default(),
        v => serde_path_to_error::deserialize(v).map_err(|e| {
            let path = e.path().to_string();
            Failure::Input(format!("seat_test: {path}: {}", e.into_inner()))
        })?,
    };
    req.vehicle = if call.vehicle.set.is_empty() {
        call.vehicle.source()?
    } else {
        ridelab_study::scenario::VehicleSource::Inline(std::sync::Arc::new(call.vehicle.load()?.0))
    };
    let report = py.detach(|| ridelab_study::seat_test::seat_test(&req)).map_err(|e| match e {
        SeatTestError::Scenario(s) => scenario_failure(s),
        e @ (SeatTestError::Run { .. } | SeatTestError::Comfort(_)) => Failure::Run(chain(&e)),
        e => Failure::Input(chain(&e)),
    })?;
    Ok(json(&report)?)
}

/// What `compaction` takes besides the samples.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CompactionCall {
    /// Samples per channel.
    samples: usize,
    /// Their sample rate, Hz.
    sample_rate_hz: f64,
    /// The excitation frequency, Hz (None: found between 20 and 60 Hz).
    #[serde(default)]
    frequency_hz: Option<f64>,
    /// The drum's masses and load. With them the rows after the drum's
    /// acceleration hold the eccentric's angle (rad) and, with a frame
    /// mass, the frame's acceleration.
    #[serde(default)]
    drum: Option<ridelab_signal::drum_contact::DrumParameters>,
}

/// Compaction meter values of a drum's acceleration and, with the
/// eccentric's angle, its contact, mode and k_B (`ridelab compaction
/// --json`); `data` holds the rows: acceleration, angle, frame acceleration.
#[pyfunction]
fn compaction(py: Python<'_>, request: &str, data: &[u8]) -> PyResult<String> {
    use ridelab_signal::compaction::compaction_values;
    use ridelab_signal::drum_contact::{drum_contact, DrumChannels};
    let call: CompactionCall = parse(request, "compaction")?;
    let frame = call.drum.is_some_and(|d| d.frame_mass_kg.is_some());
    let rows = 1 + usize::from(call.drum.is_some()) + usize::from(frame);
    let n = call.samples;
    if data.len() != 8 * n * rows {
        return Err(
            Failure::Input(format!("signal: {} bytes for {rows} rows of {n} samples", data.len())).into()
        );
    }
    let v: Vec<f64> =
        data.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
    let fs = call.sample_rate_hz;
    let bad = |what: &str, e: ridelab_signal::SignalError| Failure::Input(format!("{what}: {e}"));
    let report = py.detach(|| -> Result<serde_json::Value, Failure> {
        let a = &v[..n];
        let values = compaction_values(a, fs, call.frequency_hz).map_err(|e| bad("acceleration", e))?;
        let mut out = serde_json::json!({ "sample_rate_hz": fs });
        let map = out.as_object_mut().expect("an object");
        if let serde_json::Value::Object(m) = serde_json::to_value(&values).expect("serialises") {
            map.extend(m);
        }
        if let Some(p) = &call.drum {
            let channels = DrumChannels {
                drum_acceleration: a,
                eccentric_angle_rad: &v[n..2 * n],
                frame_acceleration: frame.then(|| &v[2 * n..3 * n]),
            };
            let d = drum_contact(&channels, fs, values.fundamental_hz, p).map_err(|e| bad("drum", e))?;
            map.insert("drum".into(), serde_json::to_value(d).expect("serialises"));
        }
        Ok(out)
    })?;
    Ok(json(&report)?)
}

/// The extension module.
// No `deny_unknown_fields`: serde does not support it with `flatten`; the
// Python layer sends only known keys.
#[derive(Deserialize)]
struct FitCall {
    #[serde(flatten)]
    run: RunCall,
    measured: String,
    #[serde(default)]
    measured_sample_rate: Option<f64>,
    /// The measured file's reading options (`time_column`, `delimiter`,
    /// `decimal`, `skip_rows`, `units`).
    #[serde(default)]
    measured_read: Option<ridelab_comfort::csv_input::ReadFields>,
    /// `[column, response]` pairs.
    channels: Vec<(String, String)>,
    /// `[path, lo, hi]` triples.
    params: Vec<(String, f64, f64)>,
    #[serde(default)]
    band: Option<[f64; 2]>,
    #[serde(default)]
    starts: Option<usize>,
    #[serde(default)]
    refine: Option<usize>,
    #[serde(default)]
    start_seed: Option<u64>,
    #[serde(default)]
    max_runs: Option<usize>,
}

/// The model's parameters fitted to a measured record (`ridelab fit --json`).
#[pyfunction]
fn fit(py: Python<'_>, request: &str) -> PyResult<String> {
    use ridelab_study::fit::{ChannelMapping, FitError, FitParameter, FitRequest};
    let call: FitCall = parse(request, "fit")?;
    let channels =
        call.channels.into_iter().map(|(column, response)| ChannelMapping { column, response }).collect();
    let params = call.params.into_iter().map(|(path, lo, hi)| FitParameter { path, lo, hi }).collect();
    let mut req = FitRequest::new(call.run.scenario()?, call.measured.into(), channels, params);
    req.measured_sample_rate_hz = call.measured_sample_rate;
    req.measured_read = call.measured_read.unwrap_or_default();
    if let Some(b) = call.band {
        req.band_hz = b;
    }
    req.starts = call.starts;
    req.refine = call.refine.unwrap_or(req.refine);
    req.seed = call.start_seed.unwrap_or(0);
    req.max_runs = call.max_runs.unwrap_or(req.max_runs);
    let fail = |e: FitError| match e {
        FitError::Scenario(s) => scenario_failure(*s),
        e @ (FitError::BaseRun(_) | FitError::NoStart(_)) => Failure::Run(chain(&e)),
        FitError::UnknownParameter { source, .. } => Failure::Input(format!("params: {}", chain(&*source))),
        e => Failure::Input(chain(&e)),
    };
    let pf = ridelab_study::fit::prepare(&req).map_err(fail)?;
    let report = py.detach(|| ridelab_study::fit::run(&pf)).map_err(fail)?;
    Ok(json(&report)?)
}

#[pymodule]
fn _ridelab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RunError", m.py().get_type::<RunError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    let options: Vec<&str> = ridelab_study::run_options::RUN_OPTIONS.iter().map(|(o, _)| *o).collect();
    m.add("RUN_OPTIONS", options)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(terrain, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(seat_test, m)?)?;
    m.add_function(wrap_pyfunction!(compaction, m)?)?;
    study::register(m)?;
    Ok(())
}
