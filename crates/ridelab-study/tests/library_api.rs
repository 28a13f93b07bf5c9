//! The library face of ridelab (issue 16): requests in, typed results out,
//! on a vehicle that is not the preset (`examples/vehicles/cab_chassis.toml`:
//! seat, cab on four mounts with three variants, chassis on four tyres).
//!
//! - A [`Scenario`] runs through [`simulate`] to a [`RunReport`] whose JSON
//!   reads back into an equal report, and whose element levels
//!   `--linearise-at` reads ([`RunLevels`]).
//! - A [`CompareRequest`] runs to a [`CompareReport`] that reads back from
//!   its JSON; each variant's numbers there equal a single run of the same
//!   scenario with that mount, bit for bit (the same engine, terrain and
//!   sinks: nothing in the comparison changes a run).
//! - The typed modes and FRF results read back from their JSON.

use ridelab_model::modal::modal_analysis_with;
use ridelab_model::Assembly;
use ridelab_study::compare_run::{self, CalibrationRequest, CompareHooks, CompareReport, CompareRequest};
use ridelab_study::linear_report::{FrfReport, ModesReport};
use ridelab_study::run_report::{RunLevels, RunReport};
use ridelab_study::scenario::{Scenario, ScenarioError, TerrainRequest, VehicleSource};
use ridelab_study::simulate::simulate;
use std::path::PathBuf;

fn cab_chassis() -> VehicleSource {
    VehicleSource::File(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/cab_chassis.toml"),
    )
}

/// A short run of the cab-and-chassis machine on its own ISO 8608 class C terrain.
fn short(mount: Option<&str>) -> Scenario {
    Scenario {
        vehicle: cab_chassis(),
        mount: mount.map(str::to_string),
        duration_s: 6.0,
        settle_s: 2.0,
        sample_rate_hz: 256.0,
        speed_m_per_s: 3.0,
        ..Default::default()
    }
}

#[test]
fn a_scenario_runs_to_a_typed_summary_that_reads_back() {
    let report = simulate(&short(Some("soft"))).unwrap();
    assert_eq!(report.vehicle, "cab_chassis");
    assert_eq!(report.mount.as_deref(), Some("soft"));
    assert!(report.responses["seat_heave"].weighted_rms.unwrap() > 0.0);
    assert_eq!(report.scenario, short(Some("soft")));
    let json = serde_json::to_string(&report).unwrap();
    let back: RunReport = serde_json::from_str(&json).unwrap();
    // Equal after the round trip (compared as JSON values: the structs hold f64s).
    assert_eq!(serde_json::to_value(&back).unwrap(), serde_json::to_value(&report).unwrap());
    // The part `--linearise-at` reads.
    let levels = RunLevels::from_json(&json).unwrap();
    assert_eq!(levels.mount.as_deref(), Some("soft"));
    assert_eq!(levels.elements.len(), report.elements.len());
    // The summary's scenario runs again to the same numbers.
    let again = simulate(&back.scenario).unwrap();
    assert_eq!(again.responses["seat_heave"].weighted_rms, report.responses["seat_heave"].weighted_rms);
}

#[test]
fn a_comparison_equals_single_runs_and_reads_back() {
    let request = CompareRequest {
        scenario: short(None),
        mounts: Some(vec!["rubber".into(), "hydraulic".into()]),
        baseline: Some("rubber".into()),
        calibration: CalibrationRequest::Off,
        ..Default::default()
    };
    let pc = compare_run::prepare(&request).unwrap();
    let report = compare_run::run(&pc, &CompareHooks::default()).unwrap();
    assert!(report.is_complete());
    assert!(report.calibration.is_none());
    for mount in ["rubber", "hydraulic"] {
        let single = simulate(&short(Some(mount))).unwrap();
        for (name, r) in &single.responses {
            let c = &report.comparison.mounts[mount].responses[name];
            assert_eq!(c.summary.rms, r.summary.rms, "{mount} {name} rms");
            assert_eq!(c.weighted_rms, r.weighted_rms, "{mount} {name} weighted rms");
        }
    }
    let json = serde_json::to_string(&report).unwrap();
    let back: CompareReport = serde_json::from_str(&json).unwrap();
    assert_eq!(serde_json::to_value(&back).unwrap(), serde_json::to_value(&report).unwrap());
    assert_eq!(back.request, request);
    assert_eq!(back.comparison.baseline, "rubber");
    // No published values: no gaps.
    assert!(back.comparison.gap.is_none() && back.comparison.published.is_none());
}

#[test]
fn bad_comparison_requests_name_the_field() {
    let base = CompareRequest { scenario: short(None), ..Default::default() };
    let cases = [
        (
            CompareRequest { baseline: Some("xyz".into()), ..base.clone() },
            "baseline: unknown mount kind `xyz`; this vehicle has: rubber, soft, hydraulic",
        ),
        (
            CompareRequest { mounts: Some(vec!["tri".into()]), ..base.clone() },
            "mounts: unknown mount kind `tri`",
        ),
        (CompareRequest { seeds: 0, ..base.clone() }, "seeds: must be at least 1"),
        (
            CompareRequest {
                scenario: Scenario { mount: Some("soft".into()), ..short(None) },
                ..base.clone()
            },
            "scenario.mount: compare runs the variants in `mounts`",
        ),
        (
            CompareRequest {
                seeds: 2,
                scenario: Scenario {
                    terrain: TerrainRequest { csv: Some("t.csv".into()), ..Default::default() },
                    ..short(None)
                },
                ..base.clone()
            },
            "seeds: a terrain file has one realisation",
        ),
    ];
    for (request, want) in cases {
        let e = compare_run::prepare(&request).unwrap_err().to_string();
        assert!(e.starts_with(want), "{e}\nwanted: {want}");
    }
    // A vehicle without variants says so.
    let quarter = VehicleSource::File(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/quarter_car_liftoff.toml"),
    );
    let request = CompareRequest { scenario: Scenario { vehicle: quarter, ..short(None) }, ..base };
    let e = compare_run::prepare(&request).unwrap_err().to_string();
    assert!(e.ends_with("this vehicle defines no mount kinds ([mounts]); nothing to compare"), "{e}");
}

#[test]
fn a_scenario_file_is_checked_before_any_work() {
    // A request read from TOML, with a typo in a key and a bad value.
    let e = toml::from_str::<Scenario>("duration_s = 5\nsettle = 1").unwrap_err().to_string();
    assert!(e.contains("unknown field `settle`"), "{e}");
    let s: Scenario = toml::from_str("duration_s = 5\nsettle_s = 6").unwrap();
    let e = s.prepare().unwrap_err();
    assert!(matches!(e, ScenarioError::Field { field: "settle_s", .. }), "{e}");
}

#[test]
fn modes_and_frf_reports_read_back() {
    let (vehicle, label) = short(Some("hydraulic")).load_vehicle().unwrap();
    let asm = Assembly::new(&vehicle, Some("hydraulic"), &label).unwrap();
    let lin = ridelab_model::elements::Linearisations::Uniform(
        ridelab_model::elements::Linearisation::Statistical { velocity_rms_m_per_s: 0.05 },
    );
    let m = modal_analysis_with(&asm, &lin).unwrap();
    let modes = ModesReport::new(&asm, &m, &lin, "statistical at 0.05 m/s");
    assert!(!modes.modes.is_empty());
    assert!(!modes.linearisation_by_connection.is_empty(), "the hydraulic mounts are linearised");
    let back: ModesReport = serde_json::from_str(&serde_json::to_string(&modes).unwrap()).unwrap();
    assert_eq!(back, modes);
    let outputs = ridelab_model::frf::default_outputs(&vehicle);
    let freqs = ridelab_model::frf::log_frequencies(0.5, 30.0, 20);
    let r = ridelab_model::frf::frf_with(&asm, &outputs, &freqs, &lin).unwrap();
    let frf = FrfReport::new(&asm, &r, 3.0, "statistical at 0.05 m/s").unwrap();
    // Terrain under each of four tyres, and both tracks with the wheelbase delay.
    assert_eq!(frf.inputs.iter().filter(|i| i.name.contains("track")).count(), 2);
    assert_eq!(frf.magnitude.len(), frf.outputs.len());
    let back: FrfReport = serde_json::from_str(&serde_json::to_string(&frf).unwrap()).unwrap();
    assert_eq!(back, frf);
    let mut csv = Vec::new();
    frf.write_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert_eq!(text.lines().count(), 1 + freqs.len());
    assert_eq!(text.lines().next().unwrap().split(',').count(), 1 + 2 * frf.outputs.len() * frf.inputs.len());
}

/// The scenario of `docs/library.md` parses and passes every check, so the
/// document cannot drift from the type.
#[test]
fn the_documented_scenario_is_valid() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/library.md")).unwrap();
    let block = doc.split("```toml\n").nth(1).and_then(|b| b.split("```").next()).expect("a toml block");
    let s: Scenario = toml::from_str(block).unwrap();
    let prepared = s.prepare().unwrap();
    assert_eq!(prepared.mount_name().as_deref(), Some("hpi"));
    let t = prepared.terrain.unwrap();
    assert_eq!((t.seed, t.coherence), (7, ridelab_terrain::Coherence::Isotropic { track_width_m: 2.0 }));
    assert_eq!(prepared.loads_report()[0].frequency_hz, 30.0);
}

/// `--set`-style edits on a vehicle that is not the preset: a named
/// connection's value, every variant element under `*`, and a run option;
/// the edited scenario runs and differs from the unedited one only by them.
/// `prepare_with_edits` (a study's point: one validation, no copies) gives
/// the same preparation and the same errors as `with_edits` then `prepare`.
#[test]
fn edits_reach_the_vehicle_and_the_run() {
    use ridelab_study::param_path::Edit;
    let edits: Vec<Edit> = [
        "connection.seat_suspension.element.stiffness_n_per_m=30000",
        "mounts.variants.hydraulic.elements.*.orifice_damping_n_s2_per_m2=5000",
        "run.terrain.scale=0.5",
    ]
    .iter()
    .map(|s| s.parse().unwrap())
    .collect();
    let base = short(Some("hydraulic"));
    let edited = base.with_edits(&edits).unwrap();
    assert_eq!(edited.terrain.scale, Some(0.5));
    let (v, _) = edited.load_vehicle().unwrap();
    let seat = v.connections.iter().find(|c| c.name == "seat_suspension").unwrap();
    let text = toml::to_string(&seat.element).unwrap();
    assert!(text.contains("stiffness_n_per_m = 30000"), "{text}");
    let variants = &v.mounts.as_ref().unwrap().variants["hydraulic"].elements;
    assert!(!variants.is_empty());
    for e in variants.values() {
        assert!(toml::to_string(e).unwrap().contains("orifice_damping_n_s2_per_m2 = 5000"));
    }
    let a = simulate(&base).unwrap().responses["seat_heave"].weighted_rms.unwrap();
    let b = simulate(&edited).unwrap().responses["seat_heave"].weighted_rms.unwrap();
    assert!((a - b).abs() > 1e-3 * a, "the edits change the ride: {a} vs {b}");
    // The summary records the edited request, inline vehicle included, and it runs again.
    let r = simulate(&edited).unwrap();
    assert_eq!(r.scenario, edited);
    let (fused, two) = (base.prepare_with_edits(&edits).unwrap(), edited.prepare().unwrap());
    assert_eq!(
        (&fused.scenario, &fused.vehicle, &fused.label, &fused.terrain),
        (&two.scenario, &two.vehicle, &two.label, &two.terrain)
    );
    assert_eq!(format!("{:?}", fused.assembly), format!("{:?}", two.assembly));
    // Bad edits name the path or the field, the same by either route.
    let bad = |s: &str| {
        let edits = [s.parse().unwrap()];
        let two = base.with_edits(&edits).and_then(|s| s.prepare().map(|_| ())).unwrap_err().to_string();
        assert_eq!(base.prepare_with_edits(&edits).map(|_| ()).unwrap_err().to_string(), two);
        two
    };
    assert!(bad("connection.seat_suspenson.element.stiffness_n_per_m=1").contains("nearest: seat_suspension"));
    assert!(bad("run.seed=3").contains("no key `seed` at `run`"));
    assert!(
        bad("connection.seat_suspension.element.stiffness_n_per_m=-1").contains("must be finite and >= 0")
    );
}

/// A fit recovers the seat stiffness that produced its targets (the seat's
/// weighted and unweighted r.m.s. of a run at 12 kN/m), from 20 kN/m.
#[test]
fn a_fit_recovers_the_parameter_that_made_its_targets() {
    use ridelab_study::design::spec::StudyFile;
    use ridelab_study::design::{run, RunOptions, Study};
    let truth = short(Some("soft"))
        .with_edits(&["connection.seat_suspension.element.stiffness_n_per_m=12000".parse().unwrap()])
        .unwrap();
    let r = simulate(&truth).unwrap();
    let seat = &r.responses["seat_heave"];
    let VehicleSource::File(v) = cab_chassis() else { unreachable!() };
    let text = format!(
        r#"[study]
kind = "fit"
vehicle = "{}"
mount = "soft"
max_runs = 40
[run]
duration_s = 6.0
settle_s = 2.0
sample_rate_hz = 256.0
speed_m_per_s = 3.0
[[parameter]]
path = "connection.seat_suspension.element.stiffness_n_per_m"
range = [6000.0, 30000.0]
scale = "log"
initial = 20000.0
[[objective]]
response = "seat_heave"
metric = "weighted_rms"
target = {}
[[objective]]
response = "seat_heave"
metric = "rms"
target = {}
"#,
        v.display(),
        seat.weighted_rms.unwrap(),
        seat.summary.rms
    );
    let file = StudyFile::from_toml_str(&text, std::path::Path::new("fit.toml")).unwrap();
    let study = Study::new(file, "fit.toml").unwrap();
    let rep = run(&study, &RunOptions::default()).unwrap();
    let fit = rep.fit.as_ref().unwrap();
    let best = rep.best.as_ref().unwrap();
    let k = best.parameters["connection.seat_suspension.element.stiffness_n_per_m"].as_f64().unwrap();
    assert!((k / 12000.0 - 1.0).abs() < 0.01, "recovered {k} N/m ({})", fit.stopped);
    assert!(fit.rms_relative_residual < 1e-3, "{fit:?}");
    let se = fit.standard_errors.as_ref().expect("two targets, one parameter: estimable");
    assert!(se["connection.seat_suspension.element.stiffness_n_per_m"] < 0.01 * k, "{se:?}");
}

/// A comparison study on the cab-and-chassis machine: each point compares
/// two variants, names their responses `MOUNT.RESPONSE` and their
/// reductions `reduction.MOUNT.RESPONSE`, and a sweep with targets picks
/// the least sum of squared relative residuals; a point's numbers equal a
/// direct comparison's.
#[test]
fn a_comparison_study_names_mounts_and_reductions() {
    use ridelab_study::design::spec::StudyFile;
    use ridelab_study::design::{run, squared_residuals, RunOptions, Study};
    let VehicleSource::File(v) = cab_chassis() else { unreachable!() };
    let text = format!(
        r#"[study]
kind = "sweep"
vehicle = "{}"
compare = ["rubber", "hydraulic"]
[run]
duration_s = 4.0
settle_s = 1.0
sample_rate_hz = 256.0
speed_m_per_s = 3.0
[[parameter]]
path = "run.terrain.scale"
values = [0.5, 1.0]
[[objective]]
response = "hydraulic.seat_heave"
metric = "weighted_rms"
target = 1.0
[[objective]]
response = "reduction.hydraulic.seat_heave"
metric = "weighted_rms_percent"
target = 10.0
"#,
        v.display()
    );
    let study =
        Study::new(StudyFile::from_toml_str(&text, std::path::Path::new("c.toml")).unwrap(), "c.toml")
            .unwrap();
    let rep = run(&study, &RunOptions::default()).unwrap();
    assert_eq!(rep.points.len(), 2);
    let p = &rep.points[1];
    assert!(p.ok(), "{}", p.status);
    // The point's numbers are a comparison's at scale 1.
    let request = CompareRequest {
        scenario: Scenario {
            terrain: TerrainRequest { scale: Some(1.0), ..Default::default() },
            duration_s: 4.0,
            settle_s: 1.0,
            ..short(None)
        },
        mounts: Some(vec!["rubber".into(), "hydraulic".into()]),
        calibration: CalibrationRequest::Off,
        ..Default::default()
    };
    let direct =
        compare_run::run(&compare_run::prepare(&request).unwrap(), &CompareHooks::default()).unwrap();
    let c = &direct.comparison;
    assert_eq!(
        p.responses["hydraulic.seat_heave"]["weighted_rms"],
        c.mounts["hydraulic"].responses["seat_heave"].weighted_rms.unwrap()
    );
    assert_eq!(
        p.responses["reduction.hydraulic.seat_heave"]["weighted_rms_percent"],
        c.reductions["hydraulic"]["seat_heave"].weighted_rms_percent.unwrap()
    );
    let best = rep.best.unwrap();
    let ssr: Vec<f64> = rep.points.iter().map(|p| squared_residuals(&study.file, p).unwrap()).collect();
    assert_eq!(best.objective, ssr.iter().copied().fold(f64::INFINITY, f64::min));
    // A response not named MOUNT.RESPONSE is refused.
    let bad = text.replace(
        "hydraulic.seat_heave\"\nmetric = \"weighted_rms\"",
        "seat_heave\"\nmetric = \"weighted_rms\"",
    );
    let e = Study::new(StudyFile::from_toml_str(&bad, std::path::Path::new("c.toml")).unwrap(), "c.toml")
        .unwrap_err();
    assert!(e.to_string().contains("MOUNT.RESPONSE"), "{e}");
}

/// The simulated operator's judgements (issue 19, item 5) on the
/// cab-and-chassis machine, held to the formulas: A(8) = a_w sqrt(T/8 h)
/// for the seat's Wk response, the comfort total its a_w, the health zone
/// by the guidance bounds at T, the daily VDV scaled from the window.
#[test]
fn the_operator_is_judged_for_the_stated_exposure() {
    let s = Scenario { exposure_hours: 3.0, ..short(Some("rubber")) };
    let r = simulate(&s).unwrap();
    let j = r.operator.clone().expect("the vehicle has a Wk seat response");
    let seat = &r.responses["seat_heave"];
    let (a_w, vdv) = (seat.weighted_rms.unwrap(), seat.vdv.unwrap());
    assert_eq!(j.seat_response, "seat_heave");
    assert_eq!(j.exposure_hours, 3.0);
    assert_eq!(j.comfort.total_value, a_w);
    assert!((j.directive.a8 - a_w * (3.0f64 / 8.0).sqrt()).abs() < 1e-12);
    let daily_vdv = vdv * (3.0f64 * 3600.0 / (6.0 - 2.0)).powf(0.25);
    assert!((j.directive.daily_vdv.unwrap() - daily_vdv).abs() < 1e-9 * daily_vdv);
    let h = &j.health;
    assert!(h.lower_bound < h.upper_bound && h.weighted_acceleration == a_w);
    use ridelab_comfort::judgement::HealthZone;
    let zone = if a_w < h.lower_bound {
        HealthZone::Below
    } else if a_w <= h.upper_bound {
        HealthZone::Caution
    } else {
        HealthZone::Above
    };
    assert_eq!(h.zone, zone);
    // The same request at 8 h a day scales A(8) by sqrt(8/3).
    let eight = simulate(&short(Some("rubber"))).unwrap().operator.unwrap();
    assert!((eight.directive.a8 / j.directive.a8 - (8.0f64 / 3.0).sqrt()).abs() < 1e-12);
    // A day longer than a day is refused by field.
    let e = Scenario { exposure_hours: 30.0, ..short(None) }.prepare().unwrap_err().to_string();
    assert!(e.starts_with("exposure_hours: must be in (0, 24] h"), "{e}");
}

/// A fit stopped before its first step (cancelled) says so, and does not
/// report that it converged or ran out of its budget.
#[test]
fn a_cancelled_fit_says_cancelled_not_converged() {
    use ridelab_study::design::spec::StudyFile;
    use ridelab_study::design::{run, RunOptions, Study};
    let VehicleSource::File(v) = cab_chassis() else { unreachable!() };
    let text = format!(
        r#"[study]
kind = "fit"
vehicle = "{}"
mount = "soft"
max_runs = 40
[run]
duration_s = 3.0
settle_s = 1.0
sample_rate_hz = 256.0
speed_m_per_s = 3.0
[[parameter]]
path = "connection.seat_suspension.element.stiffness_n_per_m"
range = [6000.0, 30000.0]
initial = 20000.0
[[objective]]
response = "seat_heave"
metric = "rms"
target = 0.5
"#,
        v.display()
    );
    let study =
        Study::new(StudyFile::from_toml_str(&text, std::path::Path::new("fit.toml")).unwrap(), "fit.toml")
            .unwrap();
    let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let rep = run(&study, &RunOptions { cancel: Some(cancel), ..Default::default() }).unwrap();
    let fit = rep.fit.as_ref().unwrap();
    assert_eq!(fit.stopped, "cancelled after 1 run", "{fit:?}");
}
