//! The FMI 3.0 C functions, called as a master calls them, on the quarter
//! car of `ridelab_model::test_support` with a mount variant and a valve:
//! a run stepped through `fmi3DoStep` gives the samples of one
//! `simulate_into` run; a missing terrain file, an unknown value
//! reference, a wrong type, a wrong token, a point after the run's end and a call out of order are
//! `fmi3Error` (or NULL) with a logged message, never a crash.

use ridelab_fmi::capi::*;
use ridelab_fmi::package::{describe, write_resources};
use ridelab_fmi::{FmuSetup, FmuSummary};
use ridelab_model::test_support::AllSamples as All;
use ridelab_model::test_support::QuarterCar;
use ridelab_model::{simulate_into, Assembly, RunConfig, VehicleFile};
use ridelab_terrain::{Profile, Terrain};
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;

const EXTRA: &str = r#"
[[response]]
name = "body_heave"
dof = "z_s"
weighting = "Wk"

[mounts]
default = "base"

[mounts.variants.stiff]
source = "test"

[mounts.variants.stiff.elements]
suspension = { kind = "kelvin_voigt", stiffness_n_per_m = 32000.0, damping_n_s_per_m = 1000.0 }
"#;

fn vehicle_toml() -> String {
    QuarterCar::default().with_toml(EXTRA).with_skyhook(200.0, 3000.0, 0.01).toml()
}

fn setup() -> FmuSetup {
    FmuSetup { model_name: "qc".into(), mount: Some("base".into()), seat: None, control: Some("on".into()) }
}

/// The messages logged: (status, text).
type Log = Vec<(i32, String)>;

unsafe extern "C" fn logger(env: *mut c_void, status: i32, _category: *const c_char, message: *const c_char) {
    let log = &mut *(env as *mut Log);
    log.push((status, CStr::from_ptr(message).to_string_lossy().into_owned()));
}

struct Fmu {
    _dir: tempfile::TempDir,
    summary: FmuSummary,
    instance: Fmi3Instance,
    log: Box<Log>,
}

impl Fmu {
    fn new(token: Option<&str>) -> Self {
        let dir = tempfile::tempdir().unwrap();
        write_resources(dir.path(), &vehicle_toml(), &setup()).unwrap();
        let summary = describe(&vehicle_toml(), &setup()).unwrap();
        let mut log = Box::new(Log::new());
        let res = CString::new(format!("{}/", dir.path().display())).unwrap();
        let token = CString::new(token.unwrap_or(&summary.token)).unwrap();
        let name = CString::new("qc").unwrap();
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
                &mut *log as *mut Log as *mut c_void,
                Some(logger),
                std::ptr::null_mut(),
            )
        };
        Self { _dir: dir, summary, instance, log }
    }

    fn vr(&self, name: &str) -> u32 {
        self.summary.variables.named(name).unwrap_or_else(|| panic!("no variable {name}")).vr
    }

    fn set_string(&self, name: &str, value: &str) -> i32 {
        let v = CString::new(value).unwrap();
        unsafe { fmi3SetString(self.instance, &self.vr(name), 1, &v.as_ptr(), 1) }
    }

    fn set_f64(&self, name: &str, value: f64) -> i32 {
        unsafe { fmi3SetFloat64(self.instance, &self.vr(name), 1, &value, 1) }
    }

    fn get_f64(&self, vr: u32) -> (i32, f64) {
        let mut x = f64::NAN;
        let s = unsafe { fmi3GetFloat64(self.instance, &vr, 1, &mut x, 1) };
        (s, x)
    }

    fn init(&self, stop_s: f64) -> i32 {
        let s = unsafe { fmi3EnterInitializationMode(self.instance, false, 0.0, 0.0, true, stop_s) };
        assert_eq!(s, FMI3_OK, "{:?}", self.log);
        unsafe { fmi3ExitInitializationMode(self.instance) }
    }

    fn step(&self, t: f64, h: f64) -> i32 {
        let (mut a, mut b, mut c, mut last) = (false, false, false, 0.0);
        unsafe { fmi3DoStep(self.instance, t, h, true, &mut a, &mut b, &mut c, &mut last) }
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

/// A smooth profile on the left track, the right flat, as a CSV file.
fn profile_file(dir: &Path) -> (std::path::PathBuf, Terrain) {
    let dx = 0.01;
    let n = 1001;
    let left: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64 * dx;
            0.01 * (2.0 * std::f64::consts::PI * x / 1.3).sin()
                + 0.004 * (2.0 * std::f64::consts::PI * x / 0.37).sin()
        })
        .collect();
    let p = Profile::uniform(0.0, dx, left, vec![0.0; n]).unwrap();
    let path = dir.join("profile.csv");
    p.write_csv_path(&path).unwrap();
    let read = Profile::read_csv_path(&path).unwrap();
    (path, Terrain::from(read))
}

#[test]
fn a_run_stepped_through_the_c_api_gives_the_samples_of_one_run() {
    let fmu = Fmu::new(None);
    assert!(!fmu.instance.is_null(), "{:?}", fmu.log);
    let dir = tempfile::tempdir().unwrap();
    let (csv, terrain) = profile_file(dir.path());
    assert_eq!(fmu.set_string("terrain_csv", csv.to_str().unwrap()), FMI3_OK, "{:?}", fmu.log);
    assert_eq!(fmu.set_f64("speed_m_per_s", 2.0), FMI3_OK);
    // The vehicle's own law drives the valve.
    let ext = fmu.vr("external_control");
    assert_eq!(unsafe { fmi3SetBoolean(fmu.instance, &ext, 1, &false, 1) }, FMI3_OK);
    assert_eq!(fmu.init(2.0), FMI3_OK, "{:?}", fmu.log);
    // The same run without the FMU.
    let label = Path::new("qc");
    let v = VehicleFile::from_toml_str(&vehicle_toml(), label).unwrap().with_control("on", label).unwrap();
    let asm = Assembly::new(&v, Some("base"), label).unwrap();
    let config = RunConfig { duration_s: 2.0, speed_m_per_s: 2.0, ..Default::default() };
    let mut whole = All::default();
    simulate_into(&asm, Some(&terrain), &config, &mut whole).unwrap();
    let (heave, defl, valve) =
        (fmu.vr("body_heave"), fmu.vr("suspension.deflection"), fmu.vr("suspension.valve"));
    let n = asm.n_dof();
    let valve_state = 2 * n + asm.controllers[0].state;
    let mut k = 0;
    while k + 3 <= 1024 {
        let t = k as f64 / 512.0;
        assert_eq!(fmu.step(t, 3.0 / 512.0), FMI3_OK, "{:?}", fmu.log);
        k += 3;
        assert_eq!(fmu.get_f64(heave), (FMI3_OK, whole.dy[k][n]), "body_heave at sample {k}");
        assert_eq!(fmu.get_f64(defl), (FMI3_OK, whole.y[k][1] - whole.y[k][0]), "deflection at sample {k}");
        assert_eq!(fmu.get_f64(valve), (FMI3_OK, whole.y[k][valve_state]), "valve at sample {k}");
        assert_eq!(fmu.get_f64(0), (FMI3_OK, t + 3.0 / 512.0));
    }
    assert_eq!(unsafe { fmi3Terminate(fmu.instance) }, FMI3_OK);
}

#[test]
fn an_input_commands_the_valve_from_outside() {
    let fmu = Fmu::new(None);
    let input = fmu.vr("suspension.damping_n_s_per_m");
    assert_eq!(fmu.set_f64("suspension.damping_n_s_per_m", 500.0), FMI3_OK);
    assert_eq!(fmu.init(1.0), FMI3_OK, "{:?}", fmu.log);
    let valve = fmu.vr("suspension.valve");
    assert!((fmu.get_f64(valve).1 - 500.0).abs() < 1e-9);
    assert_eq!(fmu.step(0.0, 0.5), FMI3_OK);
    // Above c_max: the valve goes to c_max with its 10 ms time constant.
    assert_eq!(unsafe { fmi3SetFloat64(fmu.instance, &input, 1, &1e6, 1) }, FMI3_OK);
    assert_eq!(fmu.step(0.5, 0.25), FMI3_OK);
    let c = fmu.get_f64(valve).1;
    let exact = 3000.0 - 2500.0 * (-0.25f64 / 0.01).exp();
    assert!((c - exact).abs() < 1e-6 * exact, "valve {c} against {exact}");
    // A non-finite command is refused.
    assert_eq!(unsafe { fmi3SetFloat64(fmu.instance, &input, 1, &f64::NAN, 1) }, FMI3_ERROR);
    assert!(fmu.logged("must be finite"), "{:?}", fmu.log);
}

#[test]
fn a_missing_terrain_file_is_an_error_status_with_a_logged_message() {
    let fmu = Fmu::new(None);
    assert_eq!(fmu.set_string("terrain_csv", "no/such/profile.csv"), FMI3_OK);
    assert_eq!(fmu.init(1.0), FMI3_ERROR);
    assert!(fmu.logged("no/such/profile.csv"), "{:?}", fmu.log);
    // The instance is still usable: a step is refused as out of order.
    assert_eq!(fmu.step(0.0, 0.1), FMI3_ERROR);
    assert!(fmu.logged("fmi3DoStep is not allowed in initialization mode"), "{:?}", fmu.log);
}

#[test]
fn an_unreadable_terrain_file_is_an_error_status_with_a_logged_message() {
    let fmu = Fmu::new(None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.csv");
    std::fs::write(&path, "x_m,left_m,right_m\n0,0,zero\n").unwrap();
    assert_eq!(fmu.set_string("terrain_csv", path.to_str().unwrap()), FMI3_OK);
    assert_eq!(fmu.init(1.0), FMI3_ERROR);
    assert!(fmu.logged("bad.csv"), "{:?}", fmu.log);
}

#[test]
fn an_unknown_value_reference_or_a_wrong_type_is_an_error_status() {
    let fmu = Fmu::new(None);
    let (s, _) = fmu.get_f64(9999);
    assert_eq!(s, FMI3_ERROR);
    assert!(fmu.logged("value reference 9999: no variable of this FMU has it"), "{:?}", fmu.log);
    let csv = fmu.vr("terrain_csv");
    let (s, _) = fmu.get_f64(csv);
    assert_eq!(s, FMI3_ERROR);
    assert!(fmu.logged("`terrain_csv` is a String, not a Float64"), "{:?}", fmu.log);
    let mut x = 0i32;
    assert_eq!(unsafe { fmi3GetInt32(fmu.instance, &csv, 1, &mut x, 1) }, FMI3_ERROR);
    // An output cannot be set; an output is not known before the run.
    assert_eq!(fmu.set_f64("body_heave", 1.0), FMI3_ERROR);
    let (s, _) = fmu.get_f64(fmu.vr("body_heave"));
    assert_eq!(s, FMI3_ERROR);
}

#[test]
fn a_wrong_instantiation_token_gives_null_with_a_logged_message() {
    let fmu = Fmu::new(Some("{not-this-one}"));
    assert!(fmu.instance.is_null());
    assert!(fmu.logged("instantiation token `{not-this-one}` is not this FMU's"), "{:?}", fmu.log);
}

#[test]
fn a_communication_point_after_the_run_is_an_error_status() {
    let fmu = Fmu::new(None);
    assert_eq!(fmu.init(1.0), FMI3_OK, "{:?}", fmu.log);
    assert_eq!(fmu.step(0.0, 1.5), FMI3_ERROR);
    assert!(fmu.logged("after the run's end 1 s"), "{:?}", fmu.log);
    // Reset: back to instantiated; a new run starts.
    assert_eq!(unsafe { fmi3Reset(fmu.instance) }, FMI3_OK);
    assert_eq!(fmu.init(1.0), FMI3_OK, "{:?}", fmu.log);
    assert_eq!(fmu.step(0.0, 1.0), FMI3_OK, "{:?}", fmu.log);
}

#[test]
fn a_tolerance_not_above_zero_or_an_unknown_accuracy_check_is_an_error_status() {
    let fmu = Fmu::new(None);
    for (name, x) in [("rtol", 0.0), ("rtol", -1e-3), ("atol", 0.0), ("atol", f64::NAN)] {
        assert_eq!(fmu.set_f64(name, x), FMI3_ERROR, "{name} = {x}");
    }
    assert!(fmu.logged("`rtol`: must be > 0, got 0"), "{:?}", fmu.log);
    assert!(fmu.logged("`rtol`: must be > 0, got -0.001"), "{:?}", fmu.log);
    assert!(fmu.logged("`atol`: must be > 0, got 0"), "{:?}", fmu.log);
    assert!(fmu.logged("`atol`: must be finite, got NaN"), "{:?}", fmu.log);
    assert_eq!(fmu.set_string("accuracy_check", "always"), FMI3_ERROR);
    assert!(fmu.logged("`accuracy_check`: must be `auto` or `off`, got `always`"), "{:?}", fmu.log);
    // Good values are taken, and the run starts with them.
    assert_eq!(fmu.set_f64("rtol", 1e-4), FMI3_OK);
    assert_eq!(fmu.set_string("accuracy_check", "off"), FMI3_OK);
    assert_eq!(fmu.init(0.5), FMI3_OK, "{:?}", fmu.log);
}
