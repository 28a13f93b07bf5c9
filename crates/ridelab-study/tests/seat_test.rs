//! The suspension seat and the virtual seat test (issue 20) against
//! oracles:
//! - a linear seat's SEAT factor and damping-test transmissibility equal
//!   those of its transfer function `T = (k + j w c)/(k - m w^2 + j w c)`
//!   (the class test's window holds one period of the multisine, so every
//!   bin carries the class's power exactly);
//! - a weight-adjusted seat's ride position is its static sag `m g / k`
//!   (the preset's seat in its cab, and a table spring on the
//!   `cab_chassis` example vehicle);
//! - the smoothed friction's effect converges as its smoothing shrinks;
//! - runs that hit the end stops with the default (exponential) integrator
//!   agree with a tight DOPRI5 reference.

use ridelab_comfort::Weighting;
use ridelab_model::elements::{Element, SuspensionSeat};
use ridelab_model::Assembly;
use ridelab_signal::iso7096;
use ridelab_study::scenario::{IntegratorKind, SolverRequest, VehicleSource};
use ridelab_study::seat_test::{seat_test, DampingTest, SeatTestRequest};
use std::path::{Path, PathBuf};

fn vehicle(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles").join(name)
}

/// |T(f)| of a mass m on a spring k and damper c, base acceleration to mass acceleration.
fn sdof_transmissibility(k: f64, c: f64, m: f64, f: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f;
    ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt()
}

/// The preset's linear seat: k_s = 12 kN/m, c_s = 120 N s/m [T1].
const K: f64 = 1.2e4;
const C: f64 = 120.0;

#[test]
fn linear_seat_class_test_equals_its_transfer_function() {
    let request = SeatTestRequest {
        runs: 2,
        duration_s: 60.0,
        settle_s: 10.0,
        damping_test: DampingTest { enabled: false, ..DampingTest::default() },
        ..SeatTestRequest::default()
    };
    let r = seat_test(&request).unwrap();
    assert_eq!(r.element, "kelvin_voigt");
    assert_eq!(r.test_mass_kg, 85.0);
    // The oracle: over one period P the multisine has power G(f_k)/P at every bin f_k = k/P.
    let class = iso7096::class_by_name("EM5").unwrap();
    let p = request.duration_s - request.settle_s;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 1..(256.0 * p) as usize {
        let f = k as f64 / p;
        let w2 = Weighting::Wk.magnitude(f).powi(2) * class.psd(f);
        num += w2 * sdof_transmissibility(K, C, 85.0, f).powi(2);
        den += w2;
    }
    let exact = (num / den).sqrt();
    for run in &r.runs {
        let err = (run.seat_factor - exact).abs() / exact;
        assert!(err < 2e-3, "seed {}: SEAT {} against {exact} ({:.2e})", run.seed, run.seat_factor, err);
    }
    assert!(r.runs_agree && r.runs_spread < 1e-3, "a linear seat's runs differ by {}", r.runs_spread);
    assert_eq!(r.end_stop_contacts, 0);
}

#[test]
fn linear_seat_damping_test_equals_the_sdof_transmissibility() {
    let request = SeatTestRequest { runs: 1, duration_s: 10.0, settle_s: 5.0, ..SeatTestRequest::default() };
    let d = seat_test(&request).unwrap().damping_test.unwrap();
    assert_eq!(d.inert_mass_kg, 75.0);
    assert_eq!(d.amplitude_m, 0.02, "a seat without a stroke: 20 mm");
    for (&f, &t) in d.frequency_hz.iter().zip(&d.transmissibility_curve) {
        let exact = sdof_transmissibility(K, C, 75.0, f);
        assert!((t - exact).abs() < 3e-3 * exact, "{f} Hz: {t} against {exact}");
    }
    // The analytic peak, on a fine grid.
    let (f_pk, t_pk) = (0..20_000)
        .map(|i| 1.0 + i as f64 * 1e-4)
        .map(|f| (f, sdof_transmissibility(K, C, 75.0, f)))
        .fold((0.0, 0.0), |b, p| if p.1 > b.1 { p } else { b });
    assert!((d.resonance_hz - f_pk).abs() <= 0.0051, "resonance {} Hz against {f_pk}", d.resonance_hz);
    // The refined grid (0.01 Hz) samples the peak (half-power width 2*zeta*f_n = 0.25 Hz) within 0.5 %.
    assert!((d.transmissibility - t_pk).abs() < 5e-3 * t_pk, "peak {} against {t_pk}", d.transmissibility);
}

fn assembled(path: &Path, seat: &str) -> Assembly {
    let v = ridelab_model::VehicleFile::from_path(path).unwrap().with_seat(seat, path).unwrap();
    Assembly::new(&v, None, path).unwrap()
}

fn ride_compression(asm: &Assembly, connection: &str) -> f64 {
    let c = asm.connections.iter().find(|c| c.name == connection).unwrap();
    match &c.element {
        Element::SuspensionSeat(s) => s.ride_compression_m.expect("resolved when compiled"),
        other => panic!("{} is a {}", connection, other.kind_name()),
    }
}

#[test]
fn weight_adjusted_ride_position_is_the_static_sag() {
    // The preset's seat body (85 kg) in its cab: the sag relative to the cab floor.
    let v = ridelab_model::presets::by_name("jiao2020").unwrap();
    let label = Path::new("<preset jiao2020>");
    let v = v.with_seat("suspension", label).unwrap();
    let asm = Assembly::new(&v, Some("hpi"), label).unwrap();
    let d = ride_compression(&asm, "seat suspension");
    assert!((d - 85.0 * 9.81 / K).abs() < 1e-9, "{d}");
    // A table spring on another vehicle: F(d) = 750 + 15000 (d - 0.06) = 90 * 9.81.
    let asm = assembled(&vehicle("cab_chassis.toml"), "suspension");
    let d = ride_compression(&asm, "seat_suspension");
    let sag = 0.06 + (90.0 * 9.81 - 750.0) / 15_000.0;
    assert!((d - sag).abs() < 1e-9, "{d} against {sag}");
    // And the stops are open at rest: the equilibrium has the spring alone carrying the body.
    let eq = ridelab_model::equilibrium::static_equilibrium(
        &asm,
        &ridelab_model::Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false },
    )
    .unwrap();
    let ci = asm.connections.iter().position(|c| c.name == "seat_suspension").unwrap();
    let f = asm.connection_forces(
        0.0,
        &eq.state,
        &ridelab_model::Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false },
    )[ci];
    assert!((f - 90.0 * 9.81).abs() < 1e-6, "{f}");
}

/// The preset's suspension seat with changes, inline.
fn preset_with(seat: impl Fn(&mut SuspensionSeat)) -> VehicleSource {
    let label = Path::new("<preset jiao2020>");
    let mut v = ridelab_model::presets::by_name("jiao2020").unwrap().with_seat("suspension", label).unwrap();
    let c = v.connections.iter_mut().find(|c| c.name == "seat suspension").unwrap();
    let Element::SuspensionSeat(s) = &mut c.element else { panic!("the suspension variant") };
    seat(s);
    VehicleSource::Inline(std::sync::Arc::new(v))
}

fn class_seat_factor(vehicle: VehicleSource, class: &str, solver: SolverRequest) -> (f64, usize) {
    let request = SeatTestRequest {
        vehicle,
        class: class.into(),
        runs: 1,
        duration_s: 30.0,
        damping_test: DampingTest { enabled: false, ..DampingTest::default() },
        solver,
        ..SeatTestRequest::default()
    };
    let r = seat_test(&request).unwrap();
    (r.seat_factor, r.end_stop_contacts)
}

#[test]
fn friction_smoothing_converges_as_it_shrinks() {
    // The SEAT factor with v_s halved from 40 mm/s to 1.25 mm/s, at a tolerance
    // tight enough that the integration error is far below the differences
    // (DOPRI5 at rtol 1e-10 gives the same values to 0.05 %).
    let tight = SolverRequest { rtol: Some(1e-7), ..SolverRequest::default() };
    let scales = [0.04, 0.02, 0.01, 0.005, 0.0025, 0.00125];
    let seats: Vec<f64> = scales
        .iter()
        .map(|&vs| {
            class_seat_factor(preset_with(|s| s.friction_smoothing_m_per_s = Some(vs)), "EM5", tight).0
        })
        .collect();
    let rel: Vec<f64> = seats.windows(2).map(|w| (w[1] - w[0]).abs() / w[1]).collect();
    println!("SEAT by v_s {scales:?}: {seats:?}; relative changes {rel:?}");
    // From 40 mm/s the changes shrink by halving (0.17 %, 0.05 %, ...) ...
    assert!(rel[1] < rel[0] && rel[2] < rel[1], "not converging: SEAT {seats:?}, changes {rel:?}");
    // ... and below the default 10 mm/s each halving moves SEAT by under
    // 0.05 %: the default is within 0.1 % of the smallest scale.
    for &r in &rel[2..] {
        assert!(r < 5e-4, "SEAT {seats:?}, changes {rel:?}");
    }
    assert!((seats[2] - seats[5]).abs() < 1e-3 * seats[5], "SEAT {seats:?}");
}

#[test]
fn end_stop_runs_with_the_default_integrator_match_a_reference() {
    // Less free travel in extension (h = 30 mm: 20 mm up, 80 mm down) under EM1,
    // the class that drives this seat into its stops.
    let source = || preset_with(|s| s.height_adjustment_m = 0.03);
    let (fast, contacts) = class_seat_factor(source(), "EM1", SolverRequest::default());
    let reference =
        SolverRequest { integrator: IntegratorKind::Dopri5, rtol: Some(1e-9), ..SolverRequest::default() };
    let (exact, ref_contacts) = class_seat_factor(source(), "EM1", reference);
    assert!(ref_contacts >= 10, "the case must hit the stops: {ref_contacts} contacts");
    assert!((fast - exact).abs() < 5e-3 * exact, "SEAT {fast} against the reference {exact}");
    assert!(
        contacts.abs_diff(ref_contacts) <= ref_contacts / 20,
        "{contacts} contacts against {ref_contacts}"
    );
}

/// The seat a_w of a 10 s `hpi` run of the preset with `vehicle`.
fn seat_aw(vehicle: VehicleSource) -> f64 {
    let s = ridelab_study::scenario::Scenario {
        vehicle,
        mount: Some("hpi".into()),
        duration_s: 10.0,
        settle_s: 2.0,
        ..Default::default()
    };
    let r = ridelab_study::simulate::simulate(&s).unwrap();
    r.responses["seat_heave"].weighted_rms.unwrap()
}

#[test]
fn suspension_seat_reduces_to_the_linear_seat() {
    // Equal compression and rebound damping, no friction, stops out of reach:
    // the law is the Kelvin-Voigt seat's, and so is the run in the full roller.
    let reduced = preset_with(|s| {
        s.compression_damping_n_s_per_m = C;
        s.rebound_damping_n_s_per_m = C;
        s.friction_n = 0.0;
        s.stroke_m = 10.0;
    });
    let linear = seat_aw(VehicleSource::Preset("jiao2020".into()));
    let suspension = seat_aw(reduced);
    assert!((suspension - linear).abs() < 1e-6 * linear, "{suspension} against {linear}");
}

/// The shipped seat study (`examples/studies/jiao2020_seat_friction.toml`)
/// is a valid study of the suspension seat's parameters on the preset.
#[test]
fn the_shipped_seat_study_is_valid() {
    use ridelab_study::design::spec::StudyFile;
    use ridelab_study::design::Study;
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/jiao2020_seat_friction.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let file = StudyFile::from_toml_str(&text, &path).unwrap();
    let study = Study::new(file, path.to_str().unwrap()).unwrap();
    assert_eq!(study.file.parameter.len(), 2);
}
