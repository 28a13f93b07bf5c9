//! The FMU state and the inputs at any communication point, through the
//! FMI 3.0 C functions as a master calls them, on the quarter car of
//! `ridelab_model::test_support` with a valve on its damper and an
//! eccentric on its wheel: a state got at t1, the run gone on to t2 and
//! the state set back gives the same outputs at the same points again,
//! bit for bit, with communication steps off the sample grid and inputs
//! (the valve's command, `eccentric_on`) changed on the way; a NULL
//! array with a count above 0 is an error status with a logged message.

use ridelab_fmi::capi::*;
use ridelab_fmi::package::{describe, write_resources};
use ridelab_fmi::{FmuSetup, FmuSummary};
use ridelab_model::test_support::QuarterCar;
use std::ffi::{c_char, c_void, CStr, CString};

const EXTRA: &str = r#"
[[response]]
name = "body_heave"
dof = "z_s"
weighting = "Wk"

[[load]]
name = "eccentric"
body = "wheel"
law = { kind = "rotating_eccentric", eccentric_moment_kg_m = 0.05, frequency_hz = 12.0, phase_rad = 0.0 }
"#;

type Log = Vec<(i32, String)>;

unsafe extern "C" fn logger(env: *mut c_void, status: i32, _category: *const c_char, message: *const c_char) {
    let log = &mut *(env as *mut Log);
    log.push((status, CStr::from_ptr(message).to_string_lossy().into_owned()));
}

/// An instance of the FMU (its resources in a temporary folder).
struct Fmu {
    _dir: tempfile::TempDir,
    summary: FmuSummary,
    instance: Fmi3Instance,
    log: Box<Log>,
}

impl Fmu {
    fn new() -> Self {
        let toml = QuarterCar::default().with_toml(EXTRA).with_skyhook(200.0, 3000.0, 0.01).toml();
        let setup = FmuSetup { model_name: "qc".into(), mount: None, seat: None, control: Some("on".into()) };
        let dir = tempfile::tempdir().unwrap();
        write_resources(dir.path(), &toml, &setup).unwrap();
        let summary = describe(&toml, &setup).unwrap();
        let mut log = Box::new(Log::new());
        let res = CString::new(format!("{}/", dir.path().display())).unwrap();
        let token = CString::new(summary.token.clone()).unwrap();
        let name = CString::new("qc").unwrap();
        let env = &mut *log as *mut Log as *mut c_void;
        let instance = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                res.as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                env,
                Some(logger),
                std::ptr::null_mut(),
            )
        };
        assert!(!instance.is_null(), "{log:?}");
        Self { _dir: dir, summary, instance, log }
    }

    fn vr(&self, name: &str) -> u32 {
        self.summary.variables.named(name).unwrap_or_else(|| panic!("no variable {name}")).vr
    }

    fn set_f64(&self, name: &str, value: f64) {
        let s = unsafe { fmi3SetFloat64(self.instance, &self.vr(name), 1, &value, 1) };
        assert_eq!(s, FMI3_OK, "{:?}", self.log);
    }

    fn set_bool(&self, name: &str, value: bool) {
        let s = unsafe { fmi3SetBoolean(self.instance, &self.vr(name), 1, &value, 1) };
        assert_eq!(s, FMI3_OK, "{:?}", self.log);
    }

    /// The outputs (every Float64 output and the time) now.
    fn outputs(&self) -> Vec<f64> {
        let vrs: Vec<u32> = std::iter::once(0)
            .chain(self.summary.variables.list.iter().filter(|v| v.causality == "output").map(|v| v.vr))
            .collect();
        let mut x = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi3GetFloat64(self.instance, vrs.as_ptr(), vrs.len(), x.as_mut_ptr(), x.len()) };
        assert_eq!(s, FMI3_OK, "{:?}", self.log);
        x
    }

    fn init(&self, stop_s: f64) {
        let s = unsafe { fmi3EnterInitializationMode(self.instance, false, 0.0, 0.0, true, stop_s) };
        assert_eq!(s, FMI3_OK, "{:?}", self.log);
        assert_eq!(unsafe { fmi3ExitInitializationMode(self.instance) }, FMI3_OK, "{:?}", self.log);
    }

    fn step(&self, t: f64, h: f64) {
        let (mut a, mut b, mut c, mut last) = (false, false, false, 0.0);
        let s = unsafe { fmi3DoStep(self.instance, t, h, true, &mut a, &mut b, &mut c, &mut last) };
        assert_eq!(s, FMI3_OK, "{:?}", self.log);
    }

    fn logged(&self, part: &str) -> bool {
        self.log.iter().any(|(s, m)| *s == FMI3_ERROR && m.contains(part))
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.instance) };
    }
}

/// The inputs before step `j`: the command every 7th step, the eccentric
/// off from step 40 to 90 and from 160 on.
fn inputs(fmu: &Fmu, j: usize) {
    if j % 7 == 0 {
        fmu.set_f64("suspension.damping_n_s_per_m", 300.0 + 37.0 * (j % 60) as f64);
    }
    if j == 40 || j == 160 {
        fmu.set_bool("eccentric_on", false);
    }
    if j == 90 {
        fmu.set_bool("eccentric_on", true);
    }
}

/// Steps `from..to` of 1/300 s (off the 512 Hz grid but every 75th), with
/// their inputs; the outputs after each.
fn steps(fmu: &Fmu, from: usize, to: usize) -> Vec<Vec<f64>> {
    let h = 1.0 / 300.0;
    (from..to)
        .map(|j| {
            inputs(fmu, j);
            fmu.step(j as f64 * h, h);
            fmu.outputs()
        })
        .collect()
}

#[test]
fn a_state_set_back_gives_the_same_outputs_again_bit_for_bit() {
    let fmu = Fmu::new();
    fmu.set_f64("speed_m_per_s", 1.0);
    fmu.init(1.0);
    steps(&fmu, 0, 120);
    // Saved with an input set but not yet stepped on (it acts at the next step).
    fmu.set_f64("suspension.damping_n_s_per_m", 2500.0);
    let mut state: *mut c_void = std::ptr::null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(fmu.instance, &mut state) }, FMI3_OK, "{:?}", fmu.log);
    let at_t1 = fmu.outputs();
    let first = steps(&fmu, 120, 250);
    // The run went on past a switch of the eccentric and many commands.
    assert_ne!(first[0], first[129]);
    assert_eq!(unsafe { fmi3SetFMUState(fmu.instance, state) }, FMI3_OK, "{:?}", fmu.log);
    assert_eq!(fmu.outputs(), at_t1, "the outputs at t1 once the state is set back");
    let again = steps(&fmu, 120, 250);
    assert_eq!(again, first, "the same steps from the state set back");
    // A state is overwritten in place by a later get, and freed.
    assert_eq!(unsafe { fmi3GetFMUState(fmu.instance, &mut state) }, FMI3_OK);
    assert_eq!(unsafe { fmi3FreeFMUState(fmu.instance, &mut state) }, FMI3_OK);
    assert!(state.is_null());
}

#[test]
fn a_state_of_an_instance_before_its_run_sets_it_back_there() {
    let fmu = Fmu::new();
    let mut state: *mut c_void = std::ptr::null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(fmu.instance, &mut state) }, FMI3_OK);
    fmu.init(0.5);
    steps(&fmu, 0, 10);
    assert_eq!(unsafe { fmi3SetFMUState(fmu.instance, state) }, FMI3_OK, "{:?}", fmu.log);
    // Instantiated again: the parameters can be set and a new run made.
    fmu.set_f64("speed_m_per_s", 1.0);
    fmu.init(0.5);
    steps(&fmu, 0, 10);
    assert_eq!(unsafe { fmi3FreeFMUState(fmu.instance, &mut state) }, FMI3_OK);
}

#[test]
fn a_null_array_with_a_count_above_zero_is_an_error_status() {
    let fmu = Fmu::new();
    let mut x = [0.0; 2];
    let s = unsafe { fmi3GetFloat64(fmu.instance, std::ptr::null(), 2, x.as_mut_ptr(), 2) };
    assert_eq!(s, FMI3_ERROR);
    assert!(fmu.logged("`valueReferences`: is NULL but its count is 2"), "{:?}", fmu.log);
    let vr = fmu.vr("speed_m_per_s");
    let s = unsafe { fmi3SetFloat64(fmu.instance, &vr, 1, std::ptr::null(), 1) };
    assert_eq!(s, FMI3_ERROR);
    assert!(fmu.logged("`values`: is NULL but its count is 1"), "{:?}", fmu.log);
    let s = unsafe { fmi3SetBoolean(fmu.instance, std::ptr::null(), 1, std::ptr::null(), 1) };
    assert_eq!(s, FMI3_ERROR);
    let mut state: *mut c_void = std::ptr::null_mut();
    assert_eq!(unsafe { fmi3SetFMUState(fmu.instance, state) }, FMI3_ERROR);
    assert!(fmu.logged("`FMUState`: is NULL"), "{:?}", fmu.log);
    // No values asked for: nothing to read, OK.
    let s = unsafe { fmi3GetFloat64(fmu.instance, std::ptr::null(), 0, std::ptr::null_mut(), 0) };
    assert_eq!(s, FMI3_OK);
    assert_eq!(unsafe { fmi3FreeFMUState(fmu.instance, &mut state) }, FMI3_OK);
}
