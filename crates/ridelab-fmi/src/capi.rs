//! The FMI 3.0 C API (co-simulation), written by hand over
//! [`crate::instance::Instance`].
//!
//! Every function catches panics (`catch_unwind`): a panic becomes
//! `fmi3Error` with its message logged, and the instance refuses every call
//! after it but `fmi3FreeInstance`. Every error is logged through the
//! master's `logMessage` callback (category `logStatusError`) whether
//! logging is on or not; warnings (`logStatusWarning`) only with logging on.
//! The functions of the interface types this FMU does not have (model
//! exchange, scheduled execution) and of the features it does not offer
//! (serialized FMU state, directional derivatives, clocks, event mode, other variable
//! types) exist, as the standard's header declares them, and return
//! `fmi3Error` with a logged reason (the instantiation functions of the
//! other interface types return NULL).

#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::instance::{FmuError, Instance, SavedState};
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// `fmi3Status`.
pub type Fmi3Status = i32;
/// `fmi3OK`.
pub const FMI3_OK: Fmi3Status = 0;
/// `fmi3Warning`.
pub const FMI3_WARNING: Fmi3Status = 1;
/// `fmi3Error`.
pub const FMI3_ERROR: Fmi3Status = 3;

/// `fmi3Instance`.
pub type Fmi3Instance = *mut c_void;
/// `fmi3LogMessageCallback`: `(instanceEnvironment, status, category, message)`.
pub type LogMessage = Option<unsafe extern "C" fn(*mut c_void, Fmi3Status, *const c_char, *const c_char)>;

/// What a C `fmi3Instance` points to.
pub struct Handle {
    name: String,
    env: *mut c_void,
    log: LogMessage,
    logging_on: bool,
    inner: Instance,
    /// The strings last returned by `fmi3GetString` (valid until the next call).
    strings: Vec<CString>,
    /// A panic happened inside: every call but free is refused.
    broken: bool,
}

/// Sends `message` to the master's callback (if any).
unsafe fn send(log: LogMessage, env: *mut c_void, status: Fmi3Status, category: &str, message: &str) {
    if let Some(f) = log {
        let cat = CString::new(category).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        f(env, status, cat.as_ptr(), msg.as_ptr());
    }
}

impl Handle {
    unsafe fn error(&self, message: &str) {
        send(self.log, self.env, FMI3_ERROR, "logStatusError", &format!("{}: {message}", self.name));
    }
    unsafe fn warning(&self, message: &str) {
        if self.logging_on {
            send(self.log, self.env, FMI3_WARNING, "logStatusWarning", &format!("{}: {message}", self.name));
        }
    }
}

/// A panic's message.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}

/// Runs `f` on the instance behind `instance`: its error logged and
/// returned as `fmi3Error`, a panic caught.
unsafe fn with(
    instance: Fmi3Instance,
    call: &str,
    f: impl FnOnce(&mut Handle) -> Result<Fmi3Status, FmuError>,
) -> Fmi3Status {
    if instance.is_null() {
        return FMI3_ERROR;
    }
    let h = &mut *(instance as *mut Handle);
    if h.broken {
        h.error(&format!("{call}: refused: an earlier call failed inside the FMU; free this instance"));
        return FMI3_ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *h))) {
        Ok(Ok(status)) => status,
        Ok(Err(e)) => {
            h.error(&format!("{call}: {e}"));
            FMI3_ERROR
        }
        Err(p) => {
            h.broken = true;
            h.error(&format!("{call}: internal error inside the FMU: {}", panic_text(&*p)));
            FMI3_ERROR
        }
    }
}

/// A C array of `n` elements as a slice: empty for `n` = 0; a NULL
/// pointer with `n` > 0 is an error naming the argument `what`.
unsafe fn array<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], FmuError> {
    match (n, p.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => Err(null_array(what, n)),
        _ => Ok(std::slice::from_raw_parts(p, n)),
    }
}

/// A mutable C array of `n` elements, as [`array`].
unsafe fn array_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], FmuError> {
    match (n, p.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => Err(null_array(what, n)),
        _ => Ok(std::slice::from_raw_parts_mut(p, n)),
    }
}

fn null_array(what: &str, n: usize) -> FmuError {
    FmuError::Value { name: what.into(), reason: format!("is NULL but its count is {n}") }
}

/// A C string (None: NULL or not UTF-8).
unsafe fn text(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok().map(str::to_string)
    }
}

fn counts(nvr: usize, nvalues: usize) -> Result<(), FmuError> {
    if nvr == nvalues {
        Ok(())
    } else {
        Err(FmuError::Value {
            name: "nValues".into(),
            reason: format!("every variable of this FMU is a scalar: nValues must be nValueReferences ({nvr}), got {nvalues}"),
        })
    }
}

/// `fmi3GetVersion`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3InstantiateCoSimulation`: reads the FMU's resources at
/// `resourcePath` (its `resources/` folder) and checks the token; NULL on
/// an error, logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate_variables: *const u32,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: LogMessage,
    _intermediate_update: *mut c_void,
) -> Fmi3Instance {
    let name = text(instance_name).unwrap_or_else(|| "ridelab_fmi".into());
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Instance, String> {
        let Some(res) = text(resource_path) else {
            return Err(
                "no resourcePath: the FMU's resources/ folder, where its vehicle is, is needed".into()
            );
        };
        let token = text(instantiation_token);
        Instance::new(&resource_dir(&res), token.as_deref()).map_err(|e| e.to_string())
    }));
    let fail = |m: String| {
        send(
            log_message,
            instance_environment,
            FMI3_ERROR,
            "logStatusError",
            &format!("{name}: fmi3InstantiateCoSimulation: {m}"),
        );
        std::ptr::null_mut()
    };
    match made {
        Ok(Ok(inner)) => Box::into_raw(Box::new(Handle {
            name,
            env: instance_environment,
            log: log_message,
            logging_on,
            inner,
            strings: Vec::new(),
            broken: false,
        })) as Fmi3Instance,
        Ok(Err(m)) => fail(m),
        Err(p) => fail(format!("internal error inside the FMU: {}", panic_text(&*p))),
    }
}

/// The resources folder of a `resourcePath` (a path; a `file://` URI, as
/// some FMI 2 masters pass, is accepted too).
fn resource_dir(p: &str) -> std::path::PathBuf {
    let p = p.strip_prefix("file://").unwrap_or(p);
    std::path::PathBuf::from(p)
}

/// `fmi3FreeInstance`.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: Fmi3Instance) {
    if instance.is_null() {
        return;
    }
    let h = Box::from_raw(instance as *mut Handle);
    let _ = catch_unwind(AssertUnwindSafe(move || drop(h)));
}

/// `fmi3SetDebugLogging`: warnings are logged with logging on (errors always).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: Fmi3Instance,
    logging_on: bool,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Fmi3Status {
    with(instance, "fmi3SetDebugLogging", |h| {
        h.logging_on = logging_on;
        Ok(FMI3_OK)
    })
}

/// `fmi3EnterInitializationMode` (the master's tolerance is not used: the
/// run's integrator tolerance is the parameters' `rtol`, `atol`, or the
/// one the accuracy check chooses, [`crate::instance::tolerance`]).
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: Fmi3Instance,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Fmi3Status {
    with(instance, "fmi3EnterInitializationMode", |h| {
        h.inner.enter_initialization_mode(start_time, stop_time_defined.then_some(stop_time))?;
        Ok(FMI3_OK)
    })
}

/// `fmi3ExitInitializationMode`: builds the run (terrain, equilibrium).
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: Fmi3Instance) -> Fmi3Status {
    with(instance, "fmi3ExitInitializationMode", |h| {
        h.inner.exit_initialization_mode()?;
        for w in &h.inner.warnings {
            h.warning(w);
        }
        Ok(FMI3_OK)
    })
}

/// `fmi3DoStep`.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    for p in [event_handling_needed, terminate_simulation, early_return] {
        if !p.is_null() {
            *p = false;
        }
    }
    with(instance, "fmi3DoStep", |h| {
        let r = h.inner.do_step(current_communication_point, communication_step_size);
        if !last_successful_time.is_null() {
            *last_successful_time = h.inner.get_f64(0).unwrap_or(current_communication_point);
        }
        r.map(|_| FMI3_OK)
    })
}

/// `fmi3Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: Fmi3Instance) -> Fmi3Status {
    with(instance, "fmi3Terminate", |h| h.inner.terminate().map(|_| FMI3_OK))
}

/// `fmi3Reset`: back to the state after instantiation, every value at its start.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: Fmi3Instance) -> Fmi3Status {
    with(instance, "fmi3Reset", |h| {
        h.inner.reset();
        Ok(FMI3_OK)
    })
}

/// The typed get and set functions of this FMU's scalar types, one pair
/// per type: the counts checked, each value reference read or set in turn
/// (the first refused one ends the call with its error). `$in as $read`:
/// the values' C type, and the type they are read as.
macro_rules! get_and_set {
    ($($get:ident, $set:ident: $out:ty, $in:ty as $read:ty, $getter:ident, $setter:ident, $conv:expr;)*) => {$(
        #[doc = concat!("`", stringify!($get), "`.")]
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: Fmi3Instance,
            vrs: *const u32,
            nvr: usize,
            values: *mut $out,
            nvalues: usize,
        ) -> Fmi3Status {
            with(instance, stringify!($get), |h| {
                counts(nvr, nvalues)?;
                let vrs = array(vrs, nvr, "valueReferences")?;
                for (vr, out) in vrs.iter().zip(array_mut(values, nvalues, "values")?) {
                    *out = h.inner.$getter(*vr)?;
                }
                Ok(FMI3_OK)
            })
        }

        #[doc = concat!("`", stringify!($set), "`.")]
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: Fmi3Instance,
            vrs: *const u32,
            nvr: usize,
            values: *const $in,
            nvalues: usize,
        ) -> Fmi3Status {
            with(instance, stringify!($set), |h| {
                counts(nvr, nvalues)?;
                let vrs = array(vrs, nvr, "valueReferences")?;
                for (vr, x) in vrs.iter().zip(array(values as *const $read, nvalues, "values")?) {
                    h.inner.$setter(*vr, $conv(x))?;
                }
                Ok(FMI3_OK)
            })
        }
    )*};
}

get_and_set! {
    fmi3GetFloat64, fmi3SetFloat64: f64, f64 as f64, get_f64, set_f64, |x: &f64| *x;
    fmi3GetUInt64, fmi3SetUInt64: u64, u64 as u64, get_u64, set_u64, |x: &u64| *x;
    // A Boolean is read as a byte: a master may pass any non-zero byte for true.
    fmi3GetBoolean, fmi3SetBoolean: bool, bool as u8, get_bool, set_bool, |b: &u8| *b != 0;
}

/// `fmi3GetString`: the strings stay valid until the next call on the instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: Fmi3Instance,
    vrs: *const u32,
    nvr: usize,
    values: *mut *const c_char,
    nvalues: usize,
) -> Fmi3Status {
    with(instance, "fmi3GetString", |h| {
        counts(nvr, nvalues)?;
        let mut strings = Vec::new();
        let out = array_mut(values, nvalues, "values")?;
        for vr in array(vrs, nvr, "valueReferences")? {
            strings.push(CString::new(h.inner.get_string(*vr)?).unwrap_or_default());
        }
        for (s, out) in strings.iter().zip(out) {
            *out = s.as_ptr();
        }
        h.strings = strings;
        Ok(FMI3_OK)
    })
}

/// `fmi3SetString`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: Fmi3Instance,
    vrs: *const u32,
    nvr: usize,
    values: *const *const c_char,
    nvalues: usize,
) -> Fmi3Status {
    with(instance, "fmi3SetString", |h| {
        counts(nvr, nvalues)?;
        let vrs = array(vrs, nvr, "valueReferences")?;
        for (vr, p) in vrs.iter().zip(array(values, nvalues, "values")?) {
            let s = text(*p).ok_or_else(|| FmuError::Value {
                name: format!("value reference {vr}"),
                reason: "NULL or not UTF-8".into(),
            })?;
            h.inner.set_string(*vr, &s)?;
        }
        Ok(FMI3_OK)
    })
}

/// `fmi3GetFMUState`: a new state in `*state` (NULL there), or the state
/// there overwritten (`crate::instance::SavedState`).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance: Fmi3Instance, state: *mut *mut c_void) -> Fmi3Status {
    with(instance, "fmi3GetFMUState", |h| {
        if state.is_null() {
            return Err(null_array("FMUState", 1));
        }
        let saved = h.inner.get_state();
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(saved)) as *mut c_void;
        } else {
            *(*state as *mut SavedState) = saved;
        }
        Ok(FMI3_OK)
    })
}

/// `fmi3SetFMUState`: back to `state` (in step mode the run is built again
/// and replayed to the saved time: `crate::instance::SavedState`).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: Fmi3Instance, state: *mut c_void) -> Fmi3Status {
    with(instance, "fmi3SetFMUState", |h| {
        if state.is_null() {
            return Err(null_array("FMUState", 1));
        }
        h.inner.set_state(&*(state as *const SavedState))?;
        Ok(FMI3_OK)
    })
}

/// `fmi3FreeFMUState`: frees `*state` and sets it to NULL (nothing for NULL).
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: Fmi3Instance, state: *mut *mut c_void) -> Fmi3Status {
    with(instance, "fmi3FreeFMUState", |_| {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw(*state as *mut SavedState));
            *state = std::ptr::null_mut();
        }
        Ok(FMI3_OK)
    })
}

/// Refuses a call to a feature this FMU does not have.
unsafe fn unsupported(instance: Fmi3Instance, call: &str, why: &str) -> Fmi3Status {
    with(instance, call, |_| Err(FmuError::Value { name: call.into(), reason: why.into() }))
}

/// The functions of the other variable types: this FMU has none of them,
/// so any value reference is refused (and none is an error-free no-op).
macro_rules! no_variables_of_type {
    ($($name:ident($ty:ty, $kind:literal);)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: this FMU has no ", $kind, " variables.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: Fmi3Instance,
            vrs: *const u32,
            nvr: usize,
            _values: $ty,
            _nvalues: usize,
        ) -> Fmi3Status {
            with(instance, stringify!($name), |_| match array(vrs, nvr, "valueReferences")?.first() {
                None => Ok(FMI3_OK),
                Some(vr) => Err(FmuError::ValueReference {
                    vr: *vr,
                    reason: concat!("this FMU has no ", $kind, " variables").into(),
                }),
            })
        }
    )*};
}

no_variables_of_type! {
    fmi3GetFloat32(*mut f32, "Float32");
    fmi3SetFloat32(*const f32, "Float32");
    fmi3GetInt8(*mut i8, "Int8");
    fmi3SetInt8(*const i8, "Int8");
    fmi3GetUInt8(*mut u8, "UInt8");
    fmi3SetUInt8(*const u8, "UInt8");
    fmi3GetInt16(*mut i16, "Int16");
    fmi3SetInt16(*const i16, "Int16");
    fmi3GetUInt16(*mut u16, "UInt16");
    fmi3SetUInt16(*const u16, "UInt16");
    fmi3GetInt32(*mut i32, "Int32");
    fmi3SetInt32(*const i32, "Int32");
    fmi3GetUInt32(*mut u32, "UInt32");
    fmi3SetUInt32(*const u32, "UInt32");
    fmi3GetInt64(*mut i64, "Int64");
    fmi3SetInt64(*const i64, "Int64");
}

/// Functions of features this FMU does not offer: each exists with the
/// standard's signature and returns `fmi3Error` with the reason logged.
macro_rules! not_offered {
    ($($name:ident($($arg:ident: $ty:ty),*) => $why:literal;)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: not offered (", $why, ").")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: Fmi3Instance $(, $arg: $ty)*) -> Fmi3Status {
            $(let _ = $arg;)*
            unsupported(instance, stringify!($name), $why)
        }
    )*};
}

not_offered! {
    fmi3GetBinary(vrs: *const u32, nvr: usize, sizes: *mut usize, values: *mut *const u8, nvalues: usize) => "this FMU has no Binary variables";
    fmi3SetBinary(vrs: *const u32, nvr: usize, sizes: *const usize, values: *const *const u8, nvalues: usize) => "this FMU has no Binary variables";
    fmi3GetClock(vrs: *const u32, nvr: usize, values: *mut bool) => "this FMU has no clocks";
    fmi3SetClock(vrs: *const u32, nvr: usize, values: *const bool) => "this FMU has no clocks";
    fmi3GetNumberOfVariableDependencies(vr: u32, n: *mut usize) => "the model structure lists no dependencies";
    fmi3GetVariableDependencies(dependent: u32, element_of_dependent: *mut usize, independents: *mut u32, element_of_independents: *mut usize, kinds: *mut i32, n: usize) => "the model structure lists no dependencies";
    fmi3SerializedFMUStateSize(state: *mut c_void, size: *mut usize) => "canSerializeFMUState is false";
    fmi3SerializeFMUState(state: *mut c_void, bytes: *mut u8, size: usize) => "canSerializeFMUState is false";
    fmi3DeserializeFMUState(bytes: *const u8, size: usize, state: *mut *mut c_void) => "canSerializeFMUState is false";
    fmi3GetDirectionalDerivative(unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize) => "providesDirectionalDerivatives is false";
    fmi3GetAdjointDerivative(unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize) => "providesAdjointDerivatives is false";
    fmi3EnterConfigurationMode() => "this FMU has no structural parameters";
    fmi3ExitConfigurationMode() => "this FMU has no structural parameters";
    fmi3GetIntervalDecimal(vrs: *const u32, nvr: usize, intervals: *mut f64, qualifiers: *mut i32) => "this FMU has no clocks";
    fmi3GetIntervalFraction(vrs: *const u32, nvr: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut i32) => "this FMU has no clocks";
    fmi3GetShiftDecimal(vrs: *const u32, nvr: usize, shifts: *mut f64) => "this FMU has no clocks";
    fmi3GetShiftFraction(vrs: *const u32, nvr: usize, counters: *mut u64, resolutions: *mut u64) => "this FMU has no clocks";
    fmi3SetIntervalDecimal(vrs: *const u32, nvr: usize, intervals: *const f64) => "this FMU has no clocks";
    fmi3SetIntervalFraction(vrs: *const u32, nvr: usize, counters: *const u64, resolutions: *const u64) => "this FMU has no clocks";
    fmi3SetShiftDecimal(vrs: *const u32, nvr: usize, shifts: *const f64) => "this FMU has no clocks";
    fmi3SetShiftFraction(vrs: *const u32, nvr: usize, counters: *const u64, resolutions: *const u64) => "this FMU has no clocks";
    fmi3EvaluateDiscreteStates() => "hasEventMode is false";
    fmi3UpdateDiscreteStates(needs_update: *mut bool, terminate: *mut bool, nominals_changed: *mut bool, values_changed: *mut bool, next_event_defined: *mut bool, next_event_time: *mut f64) => "hasEventMode is false";
    fmi3EnterEventMode() => "hasEventMode is false";
    fmi3EnterStepMode() => "hasEventMode is false: the FMU is in step mode after fmi3ExitInitializationMode";
    fmi3GetOutputDerivatives(vrs: *const u32, nvr: usize, orders: *const i32, values: *mut f64, nvalues: usize) => "maxOutputDerivativeOrder is 0";
    fmi3EnterContinuousTimeMode() => "a co-simulation FMU only";
    fmi3CompletedIntegratorStep(no_set_prior: bool, enter_event_mode: *mut bool, terminate: *mut bool) => "a co-simulation FMU only";
    fmi3SetTime(time: f64) => "a co-simulation FMU only";
    fmi3SetContinuousStates(x: *const f64, n: usize) => "a co-simulation FMU only";
    fmi3GetContinuousStateDerivatives(dx: *mut f64, n: usize) => "a co-simulation FMU only";
    fmi3GetEventIndicators(z: *mut f64, n: usize) => "a co-simulation FMU only";
    fmi3GetContinuousStates(x: *mut f64, n: usize) => "a co-simulation FMU only";
    fmi3GetNominalsOfContinuousStates(x: *mut f64, n: usize) => "a co-simulation FMU only";
    fmi3GetNumberOfEventIndicators(n: *mut usize) => "a co-simulation FMU only";
    fmi3GetNumberOfContinuousStates(n: *mut usize) => "a co-simulation FMU only";
    fmi3ActivateModelPartition(clock: u32, time: f64) => "a co-simulation FMU only";
}

/// `fmi3InstantiateModelExchange`: NULL (a co-simulation FMU only), logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    instance_environment: *mut c_void,
    log_message: LogMessage,
) -> Fmi3Instance {
    let name = text(instance_name).unwrap_or_default();
    send(
        log_message,
        instance_environment,
        FMI3_ERROR,
        "logStatusError",
        &format!("{name}: this FMU offers co-simulation only"),
    );
    std::ptr::null_mut()
}

/// `fmi3InstantiateScheduledExecution`: NULL (a co-simulation FMU only), logged.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    instance_environment: *mut c_void,
    log_message: LogMessage,
    _clock_update: *mut c_void,
    _lock_preemption: *mut c_void,
    _unlock_preemption: *mut c_void,
) -> Fmi3Instance {
    let name = text(instance_name).unwrap_or_default();
    send(
        log_message,
        instance_environment,
        FMI3_ERROR,
        "logStatusError",
        &format!("{name}: this FMU offers co-simulation only"),
    );
    std::ptr::null_mut()
}
