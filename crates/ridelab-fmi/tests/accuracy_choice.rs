//! The FMU of a vehicle with unilateral contacts chooses its tolerance as
//! a standalone run does (`accuracy_check = auto`, docs/fmu.md): on
//! `examples/vehicles/drum_frame.toml` (a drum on unilateral soil, lifting
//! off under its 30 Hz eccentric) the FMU's run integrates at the
//! tolerance the library's run (`ridelab_study::simulate`, what
//! `ridelab simulate` makes) settles on after its accuracy check and
//! escalation, and its outputs are that run's samples bit for bit; a
//! tolerance the user sets, or `accuracy_check = off`, is kept.

use ridelab_fmi::package::write_resources;
use ridelab_fmi::{FmuSetup, Instance};
use ridelab_model::solver::{Tolerance, DEFAULT_TOLERANCE};
use ridelab_model::{simulate_into, RunError, SampleSink};
use ridelab_study::scenario::{Scenario, VehicleSource};
use std::path::PathBuf;

/// The run's length, s: long enough for the drum to lift off many times.
const DURATION_S: f64 = 2.0;

/// The drum lifting off, its statistics limited by the default
/// tolerance: 100 MN/m soil (plastic and elastic), an 8 kg m eccentric.
const LIMITED: (f64, f64) = (100e6, 8.0);
/// The drum's flight sensitive to its initial state: 100 MN/m, 12 kg m.
const SENSITIVE: (f64, f64) = (100e6, 12.0);

/// `examples/vehicles/drum_frame.toml` with the soil's plastic and
/// elastic stiffness `k` (N/m) and the eccentric moment `me` (kg m): the
/// drum on its unilateral soil, lifting off under the 30 Hz eccentric.
fn drum_frame_toml((k, me): (f64, f64)) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/drum_frame.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let edited = text
        .replace("plastic_stiffness_n_per_m = 50000000.0", &format!("plastic_stiffness_n_per_m = {k:?}"))
        .replace("elastic_stiffness_n_per_m = 50000000.0", &format!("elastic_stiffness_n_per_m = {k:?}"))
        .replace("eccentric_moment_kg_m = 4.0", &format!("eccentric_moment_kg_m = {me:?}"));
    assert_eq!(edited.matches(&format!("stiffness_n_per_m = {k:?}")).count(), 2, "the soil is edited");
    assert!(
        edited.contains(&format!("eccentric_moment_kg_m = {me:?}")) && edited.contains("unilateral = true")
    );
    edited
}

/// The FMU's instance of the drum, in initialization mode over the run.
fn fmu(dir: &tempfile::TempDir, case: (f64, f64)) -> Instance {
    let toml = drum_frame_toml(case);
    let setup = FmuSetup { model_name: "drum_frame".into(), mount: None, seat: None, control: None };
    write_resources(dir.path(), &toml, &setup).unwrap();
    let mut i = Instance::new(dir.path(), None).unwrap();
    i.enter_initialization_mode(0.0, Some(DURATION_S)).unwrap();
    i
}

fn vr(i: &Instance, name: &str) -> u32 {
    i.variables.named(name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

/// The standalone run of the FMU's run (the vehicle written to `dir`):
/// the defaults, from t = 0.
fn standalone(dir: &tempfile::TempDir, case: (f64, f64)) -> Scenario {
    let path = dir.path().join("drum_frame.toml");
    std::fs::write(&path, drum_frame_toml(case)).unwrap();
    Scenario {
        vehicle: VehicleSource::File(path),
        duration_s: DURATION_S,
        settle_s: 0.0,
        accuracy_check: ridelab_study::accuracy::AccuracyCheck::Auto,
        ..Default::default()
    }
}

#[derive(Default)]
struct Accelerations(Vec<Vec<f64>>);

impl SampleSink for Accelerations {
    fn push(&mut self, _t: f64, _y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        self.0.push(dy.to_vec());
        Ok(())
    }
}

#[test]
fn the_fmu_integrates_at_the_tolerance_the_standalone_default_settles_on() {
    let here = tempfile::tempdir().unwrap();
    let scenario = standalone(&here, LIMITED);
    let prepared = scenario.prepare().unwrap();
    let asm = &prepared.assembly;
    assert!(asm.connections.iter().any(|c| c.element.is_unilateral_contact()), "the soil is unilateral");
    let report = ridelab_study::simulate::simulate(&scenario).unwrap();
    let a = &report.solver.accuracy;
    assert!(a.contact_switches > 10, "the drum lifts off: {} contact switches", a.contact_switches);
    assert!(a.attempts.len() > 1, "the standalone run escalates: {a:#?}");
    let last = a.attempts.last().unwrap();
    let settled = Tolerance { rtol: report.solver.rtol, atol: report.solver.atol };
    assert_eq!((last.rtol, last.atol), (settled.rtol, settled.atol));
    assert!(settled.rtol < DEFAULT_TOLERANCE.rtol);

    let dir = tempfile::tempdir().unwrap();
    let mut i = fmu(&dir, LIMITED);
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.run_tolerance(), Some(settled));
    let logged = i.warnings.iter().find(|w| w.starts_with("accuracy check")).expect("the choice is logged");
    assert!(logged.contains(&format!("rtol {:.3e}, atol {:.3e}", settled.rtol, settled.atol)), "{logged}");
    assert!(logged.contains(&format!("{} run(s)", a.attempts.len())), "{logged}");

    // Its outputs are the samples of the standalone run at that tolerance.
    let mut tight = scenario.clone();
    tight.solver.rtol = Some(settled.rtol);
    tight.solver.atol = Some(settled.atol);
    let p = tight.prepare().unwrap();
    let terrain = p.profile(0, 1.0).unwrap();
    let mut whole = Accelerations::default();
    simulate_into(&p.assembly, terrain.as_ref(), &tight.run_config(), &mut whole).unwrap();
    let n = p.assembly.n_dof();
    let (drum, frame) = (vr(&i, "drum_heave"), vr(&i, "frame_heave"));
    let (zd, zf) = (p.assembly.dof_index("z_d").unwrap(), p.assembly.dof_index("z_f").unwrap());
    let fs = scenario.sample_rate_hz;
    let last_k = (DURATION_S * fs).round() as usize;
    for k in (5..=last_k).step_by(5) {
        let t = k as f64 / fs;
        i.do_step((k - 5) as f64 / fs, 5.0 / fs).unwrap();
        assert_eq!(i.get_f64(drum).unwrap(), whole.0[k][n + zd], "drum_heave at t = {t} s");
        assert_eq!(i.get_f64(frame).unwrap(), whole.0[k][n + zf], "frame_heave at t = {t} s");
    }
}

#[test]
fn a_tolerance_set_by_the_user_or_the_check_off_is_kept() {
    let dir = tempfile::tempdir().unwrap();
    let mut i = fmu(&dir, LIMITED);
    i.set_f64(vr(&i, "rtol"), 1e-3).unwrap();
    i.exit_initialization_mode().unwrap();
    let kept = Tolerance { rtol: 1e-3, atol: DEFAULT_TOLERANCE.atol };
    assert_eq!(i.run_tolerance(), Some(kept));
    assert!(!i.warnings.iter().any(|w| w.starts_with("accuracy check")), "{:?}", i.warnings);

    let mut i = fmu(&dir, LIMITED);
    i.set_string(vr(&i, "accuracy_check"), "off").unwrap();
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.run_tolerance(), Some(DEFAULT_TOLERANCE));
    assert!(!i.warnings.iter().any(|w| w.starts_with("accuracy check")), "{:?}", i.warnings);
}

#[test]
fn a_regime_sensitive_to_its_initial_state_is_logged_as_the_standalone_run_warns() {
    let here = tempfile::tempdir().unwrap();
    let report = ridelab_study::simulate::simulate(&standalone(&here, SENSITIVE)).unwrap();
    let a = &report.solver.accuracy;
    assert_eq!(a.verdict, Some(ridelab_study::accuracy::AccuracyVerdict::InitialStateSensitive), "{a:#?}");
    let warning = a.warning().expect("the standalone run warns");
    let dir = tempfile::tempdir().unwrap();
    let mut i = fmu(&dir, SENSITIVE);
    i.exit_initialization_mode().unwrap();
    assert!(i.warnings.contains(&warning), "{:?}", i.warnings);
    assert_eq!(i.run_tolerance(), Some(Tolerance { rtol: report.solver.rtol, atol: report.solver.atol }));
    let logged = i.warnings.iter().find(|w| w.starts_with("accuracy check")).expect("the choice is logged");
    assert!(logged.contains("verdict initial_state_sensitive"), "{logged}");
}
