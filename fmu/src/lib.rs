//! The FMI 3.0 C API of railcurve's FMUs, written by hand over
//! [`railcurve::fmu::Instance`].
//!
//! One shared library serves every exported model: `fmi3Instantiate*` reads
//! `resources/setup.json` (a self-contained [`railcurve::fmu::FmuSetup`]) and builds the model
//! through the analysis library, so a built-in model runs its generated code and a model file
//! the interpreter. The exporter (`railcurve export fmu`) copies this library into the archive
//! as `binaries/x86_64-linux/<modelIdentifier>.so`.
//!
//! Why not the `fmi-export` crate (rust-fmi 0.3): its models are Rust structs whose variables
//! are fixed at compile time by a derive macro, while a railcurve FMU's variables come from
//! the model chosen at export; and its `fmi3GetDirectionalDerivative` is a `todo!()`, a panic
//! across the C boundary. The ABI here is the FMI 3.0 function set (`fmi3Functions.h`): every
//! function is exported; those of features the FMU does not declare (FMU state, clocks,
//! scheduled execution, adjoint derivatives) return `fmi3Error` with a log message.
//!
//! Every entry point catches panics (a panic becomes `fmi3Fatal`), checks its pointers and
//! array lengths, and reports NaN or a failed evaluation as `fmi3Error`, never as a number.

#![allow(clippy::missing_safety_doc)]

use railcurve::fmu::{FmuError, Instance};
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// `fmi3Status`.
pub type Status = i32;
/// `fmi3OK`.
pub const OK: Status = 0;
/// `fmi3Warning`.
pub const WARNING: Status = 1;
/// `fmi3Discard`.
pub const DISCARD: Status = 2;
/// `fmi3Error`.
pub const ERROR: Status = 3;
/// `fmi3Fatal`.
pub const FATAL: Status = 4;

/// `fmi3ValueReference`.
pub type Vr = u32;
/// `fmi3LogMessageCallback`.
pub type LogCallback = Option<
    unsafe extern "C" fn(
        env: *mut c_void,
        status: Status,
        category: *const c_char,
        message: *const c_char,
    ),
>;

/// The FMI version string.
static VERSION: &[u8] = b"3.0\0";

/// Which interface an instance was made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Interface {
    ModelExchange,
    CoSimulation,
}

/// The FMI state machine, as far as the checks here need it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Instantiated,
    Initialization,
    Running,
    Terminated,
}

/// One instance as the importer holds it (`fmi3Instance`).
pub struct Fmu {
    inst: Instance,
    interface: Interface,
    state: State,
    name: String,
    env: *mut c_void,
    log: LogCallback,
    logging: bool,
    log_statistics: bool,
}

impl Fmu {
    fn log(&self, status: Status, category: &str, message: &str) {
        if let Some(cb) = self.log {
            if self.logging || status >= ERROR {
                let cat = CString::new(category).unwrap_or_default();
                let msg = CString::new(format!("{}: {message}", self.name)).unwrap_or_default();
                // SAFETY: the importer's callback, with NUL-terminated strings that live
                // through the call.
                unsafe { cb(self.env, status, cat.as_ptr(), msg.as_ptr()) };
            }
        }
    }

    fn fail(&self, e: &FmuError) -> Status {
        self.log(ERROR, "logStatusError", &e.to_string());
        ERROR
    }

    fn statistics_line(&self) -> String {
        format!(
            "Rodas3 over {} communication steps: {} (rtol {:e})",
            self.inst.communication_steps,
            self.inst.statistics,
            self.inst.tolerance()
        )
    }
}

/// Run `f` on the instance behind `instance`, catching panics.
unsafe fn with(instance: *mut c_void, f: impl FnOnce(&mut Fmu) -> Status) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null `fmi3Instance` is a pointer this library returned from
    // `instantiate` and has not freed (the importer's obligation under FMI).
    let fmu = unsafe { &mut *(instance as *mut Fmu) };
    match catch_unwind(AssertUnwindSafe(|| f(fmu))) {
        Ok(s) => s,
        Err(_) => {
            fmu.log(
                FATAL,
                "logStatusError",
                "internal error (panic) in railcurve",
            );
            FATAL
        }
    }
}

/// A slice from a C array, empty when `n == 0` (the pointer may then be null).
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes an array of `n` elements (FMI's contract).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as for `slice`, writable.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

unsafe fn string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: a NUL-terminated string from the importer.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

#[allow(clippy::too_many_arguments)]
unsafe fn instantiate(
    interface: Interface,
    name: *const c_char,
    token: *const c_char,
    resources: *const c_char,
    logging: bool,
    env: *mut c_void,
    log: LogCallback,
) -> *mut c_void {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name = unsafe { string(name) }.unwrap_or_else(|| "railcurve".into());
        let report = |msg: &str| {
            if let Some(cb) = log {
                let cat = CString::new("logStatusError").unwrap_or_default();
                let m = CString::new(format!("{name}: {msg}")).unwrap_or_default();
                // SAFETY: as in `Fmu::log`.
                unsafe { cb(env, ERROR, cat.as_ptr(), m.as_ptr()) };
            }
        };
        let Some(dir) = (unsafe { string(resources) }) else {
            report("no resource path given: the FMU needs its resources/setup.json");
            return std::ptr::null_mut();
        };
        let dir = PathBuf::from(dir.strip_prefix("file://").unwrap_or(&dir));
        let inst = match Instance::from_resources(&dir) {
            Ok(i) => i,
            Err(e) => {
                report(&e.to_string());
                return std::ptr::null_mut();
            }
        };
        if let Some(t) = unsafe { string(token) } {
            if t != inst.token {
                report(&format!(
                    "instantiation token {t} does not match the resources' {}: the model description and resources/setup.json come from different exports",
                    inst.token
                ));
                return std::ptr::null_mut();
            }
        }
        let fmu = Box::new(Fmu {
            inst,
            interface,
            state: State::Instantiated,
            name,
            env,
            log,
            logging,
            log_statistics: logging,
        });
        Box::into_raw(fmu) as *mut c_void
    }));
    result.unwrap_or(std::ptr::null_mut())
}

// ---------------------------------------------------------------------------------------------
// Inquiry, logging, instantiation.

/// `fmi3GetVersion`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    VERSION.as_ptr() as *const c_char
}

/// `fmi3SetDebugLogging`: `loggingOn` for all categories, or for those named.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: *mut c_void,
    logging_on: bool,
    n_categories: usize,
    categories: *const *const c_char,
) -> Status {
    unsafe {
        with(instance, |f| {
            f.logging = logging_on;
            let Some(cats) = slice(categories, n_categories) else {
                return ERROR;
            };
            if cats.is_empty() {
                f.log_statistics = logging_on;
            }
            for &c in cats {
                match string(c).as_deref() {
                    Some("logStatistics") => f.log_statistics = logging_on,
                    Some("logStatusError") => {}
                    other => {
                        f.log(ERROR, "logStatusError", &format!("unknown log category {other:?}; the FMU has logStatistics and logStatusError"));
                        return ERROR;
                    }
                }
            }
            OK
        })
    }
}

/// `fmi3InstantiateModelExchange`.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    instance_environment: *mut c_void,
    log_message: LogCallback,
) -> *mut c_void {
    unsafe {
        instantiate(
            Interface::ModelExchange,
            instance_name,
            instantiation_token,
            resource_path,
            logging_on,
            instance_environment,
            log_message,
        )
    }
}

/// `fmi3InstantiateCoSimulation` (no event mode, no early return, no intermediate update).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate_variables: *const Vr,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: LogCallback,
    _intermediate_update: *mut c_void,
) -> *mut c_void {
    unsafe {
        instantiate(
            Interface::CoSimulation,
            instance_name,
            instantiation_token,
            resource_path,
            logging_on,
            instance_environment,
            log_message,
        )
    }
}

/// `fmi3InstantiateScheduledExecution`: not offered.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _instance_environment: *mut c_void,
    _log_message: LogCallback,
    _clock_update: *mut c_void,
    _lock_preemption: *mut c_void,
    _unlock_preemption: *mut c_void,
) -> *mut c_void {
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: *mut c_void) {
    if !instance.is_null() {
        // SAFETY: a pointer from `instantiate`, freed once (the importer's obligation).
        let fmu = unsafe { Box::from_raw(instance as *mut Fmu) };
        let _ = catch_unwind(AssertUnwindSafe(|| drop(fmu)));
    }
}

// ---------------------------------------------------------------------------------------------
// Modes.

/// `fmi3EnterInitializationMode`: takes the importer's tolerance for the co-simulation
/// integrator and the start time.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: *mut c_void,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> Status {
    unsafe {
        with(instance, |f| {
            if tolerance_defined {
                if let Err(e) = f.inst.set_tolerance(tolerance) {
                    return f.fail(&e);
                }
            }
            if let Err(e) = f.inst.set_time(start_time) {
                return f.fail(&e);
            }
            f.state = State::Initialization;
            OK
        })
    }
}

/// `fmi3ExitInitializationMode`: checks that the model evaluates at the initial values.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: *mut c_void) -> Status {
    unsafe {
        with(instance, |f| {
            let mut dx = vec![0.0; f.inst.states().len()];
            if let Err(e) = f.inst.derivatives(&mut dx) {
                return f.fail(&e);
            }
            f.state = State::Running;
            OK
        })
    }
}

/// `fmi3EnterEventMode` (model exchange: there are no events; accepted).
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: *mut c_void) -> Status {
    unsafe { with(instance, |_| OK) }
}

/// `fmi3Terminate`: logs the co-simulation statistics.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: *mut c_void) -> Status {
    unsafe {
        with(instance, |f| {
            if f.interface == Interface::CoSimulation {
                f.log(OK, "logStatistics", &f.statistics_line());
            }
            f.state = State::Terminated;
            OK
        })
    }
}

/// `fmi3Reset`: start values again.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: *mut c_void) -> Status {
    unsafe {
        with(instance, |f| match f.inst.reset() {
            Ok(()) => {
                f.state = State::Instantiated;
                OK
            }
            Err(e) => f.fail(&e),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Values.

/// `fmi3GetFloat64` (every variable is a scalar `Float64`).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: *mut c_void,
    vrs: *const Vr,
    n_vr: usize,
    values: *mut f64,
    n_values: usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            let (Some(vrs), Some(values)) = (slice(vrs, n_vr), slice_mut(values, n_values)) else {
                return ERROR;
            };
            if vrs.len() != values.len() {
                f.log(ERROR, "logStatusError", "fmi3GetFloat64: nValues must equal nValueReferences (all variables are scalars)");
                return ERROR;
            }
            for (vr, v) in vrs.iter().zip(values.iter_mut()) {
                match f.inst.get(*vr) {
                    Ok(x) => *v = x,
                    Err(e) => return f.fail(&e),
                }
            }
            OK
        })
    }
}

/// `fmi3SetFloat64`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: *mut c_void,
    vrs: *const Vr,
    n_vr: usize,
    values: *const f64,
    n_values: usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            let (Some(vrs), Some(values)) = (slice(vrs, n_vr), slice(values, n_values)) else {
                return ERROR;
            };
            if vrs.len() != values.len() {
                f.log(
                    ERROR,
                    "logStatusError",
                    "fmi3SetFloat64: nValues must equal nValueReferences",
                );
                return ERROR;
            }
            for (vr, v) in vrs.iter().zip(values) {
                if let Err(e) = f.inst.set(*vr, *v) {
                    return f.fail(&e);
                }
            }
            OK
        })
    }
}

macro_rules! no_variables_of_type {
    ($get:ident, $set:ident, $t:ty) => {
        /// No variables of this type: any value reference is an error.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: *mut c_void,
            _vrs: *const Vr,
            n_vr: usize,
            _values: *mut $t,
            _n_values: usize,
        ) -> Status {
            unsafe {
                with(instance, |f| {
                    if n_vr == 0 {
                        OK
                    } else {
                        f.log(
                            ERROR,
                            "logStatusError",
                            concat!(stringify!($get), ": the FMU has only Float64 variables"),
                        );
                        ERROR
                    }
                })
            }
        }
        /// No variables of this type: any value reference is an error.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: *mut c_void,
            _vrs: *const Vr,
            n_vr: usize,
            _values: *const $t,
            _n_values: usize,
        ) -> Status {
            unsafe {
                with(instance, |f| {
                    if n_vr == 0 {
                        OK
                    } else {
                        f.log(
                            ERROR,
                            "logStatusError",
                            concat!(stringify!($set), ": the FMU has only Float64 variables"),
                        );
                        ERROR
                    }
                })
            }
        }
    };
}

no_variables_of_type!(fmi3GetFloat32, fmi3SetFloat32, f32);
no_variables_of_type!(fmi3GetInt8, fmi3SetInt8, i8);
no_variables_of_type!(fmi3GetUInt8, fmi3SetUInt8, u8);
no_variables_of_type!(fmi3GetInt16, fmi3SetInt16, i16);
no_variables_of_type!(fmi3GetUInt16, fmi3SetUInt16, u16);
no_variables_of_type!(fmi3GetInt32, fmi3SetInt32, i32);
no_variables_of_type!(fmi3GetUInt32, fmi3SetUInt32, u32);
no_variables_of_type!(fmi3GetInt64, fmi3SetInt64, i64);
no_variables_of_type!(fmi3GetUInt64, fmi3SetUInt64, u64);
no_variables_of_type!(fmi3GetBoolean, fmi3SetBoolean, bool);
no_variables_of_type!(fmi3GetString, fmi3SetString, *const c_char);

/// `fmi3GetBinary`: no binary variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: *mut c_void,
    _vrs: *const Vr,
    n_vr: usize,
    _sizes: *mut usize,
    _values: *mut *const u8,
    _n_values: usize,
) -> Status {
    unsafe { with(instance, |_| if n_vr == 0 { OK } else { ERROR }) }
}

/// `fmi3SetBinary`: no binary variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: *mut c_void,
    _vrs: *const Vr,
    n_vr: usize,
    _sizes: *const usize,
    _values: *const *const u8,
    _n_values: usize,
) -> Status {
    unsafe { with(instance, |_| if n_vr == 0 { OK } else { ERROR }) }
}

/// `fmi3GetClock`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: *mut c_void,
    _vrs: *const Vr,
    n_vr: usize,
    _values: *mut bool,
) -> Status {
    unsafe { with(instance, |_| if n_vr == 0 { OK } else { ERROR }) }
}

/// `fmi3SetClock`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: *mut c_void,
    _vrs: *const Vr,
    n_vr: usize,
    _values: *const bool,
) -> Status {
    unsafe { with(instance, |_| if n_vr == 0 { OK } else { ERROR }) }
}

// ---------------------------------------------------------------------------------------------
// Dependencies, FMU state, derivatives.

/// `fmi3GetNumberOfVariableDependencies`: not provided (the model description lists them).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: *mut c_void,
    _vr: Vr,
    _n: *mut usize,
) -> Status {
    unsafe {
        unsupported(
            instance,
            "fmi3GetNumberOfVariableDependencies (read ModelStructure in modelDescription.xml)",
        )
    }
}

/// `fmi3GetVariableDependencies`: not provided.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: *mut c_void,
    _dependent: Vr,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut Vr,
    _element_indices_of_independents: *mut usize,
    _dependency_kinds: *mut i32,
    _n_dependencies: usize,
) -> Status {
    unsafe {
        unsupported(
            instance,
            "fmi3GetVariableDependencies (read ModelStructure in modelDescription.xml)",
        )
    }
}

unsafe fn unsupported(instance: *mut c_void, what: &str) -> Status {
    unsafe {
        with(instance, |f| {
            f.log(
                ERROR,
                "logStatusError",
                &format!("{what} is not supported by this FMU"),
            );
            ERROR
        })
    }
}

/// `fmi3GetFMUState`: not supported (`canGetAndSetFMUState="false"`).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: *mut c_void,
    _state: *mut *mut c_void,
) -> Status {
    unsafe { unsupported(instance, "fmi3GetFMUState") }
}

/// `fmi3SetFMUState`: not supported.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: *mut c_void, _state: *mut c_void) -> Status {
    unsafe { unsupported(instance, "fmi3SetFMUState") }
}

/// `fmi3FreeFMUState`: not supported.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: *mut c_void,
    _state: *mut *mut c_void,
) -> Status {
    unsafe { unsupported(instance, "fmi3FreeFMUState") }
}

/// `fmi3SerializedFMUStateSize`: not supported.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: *mut c_void,
    _state: *mut c_void,
    _size: *mut usize,
) -> Status {
    unsafe { unsupported(instance, "fmi3SerializedFMUStateSize") }
}

/// `fmi3SerializeFMUState`: not supported.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: *mut c_void,
    _state: *mut c_void,
    _bytes: *mut u8,
    _size: usize,
) -> Status {
    unsafe { unsupported(instance, "fmi3SerializeFMUState") }
}

/// `fmi3DeserializeFMUState`: not supported.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: *mut c_void,
    _bytes: *const u8,
    _size: usize,
    _state: *mut *mut c_void,
) -> Status {
    unsafe { unsupported(instance, "fmi3DeserializeFMUState") }
}

/// `fmi3GetDirectionalDerivative`: exact Jacobians for state derivatives with respect to
/// states, central differences otherwise ([`Instance::directional_derivative`]).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: *mut c_void,
    unknowns: *const Vr,
    n_unknowns: usize,
    knowns: *const Vr,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            let (Some(u), Some(k), Some(s), Some(out)) = (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_mut(sensitivity, n_sensitivity),
            ) else {
                return ERROR;
            };
            if out.len() != u.len() {
                f.log(
                    ERROR,
                    "logStatusError",
                    "fmi3GetDirectionalDerivative: nSensitivity must equal nUnknowns",
                );
                return ERROR;
            }
            match f.inst.directional_derivative(u, k, s) {
                Ok(v) => {
                    out.copy_from_slice(&v);
                    OK
                }
                Err(e) => f.fail(&e),
            }
        })
    }
}

/// `fmi3GetAdjointDerivative`: not provided.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: *mut c_void,
    _unknowns: *const Vr,
    _n_unknowns: usize,
    _knowns: *const Vr,
    _n_knowns: usize,
    _seed: *const f64,
    _n_seed: usize,
    _sensitivity: *mut f64,
    _n_sensitivity: usize,
) -> Status {
    unsafe { unsupported(instance, "fmi3GetAdjointDerivative") }
}

/// `fmi3EnterConfigurationMode`: no structural parameters.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: *mut c_void) -> Status {
    unsafe {
        unsupported(
            instance,
            "fmi3EnterConfigurationMode (no structural parameters)",
        )
    }
}

/// `fmi3ExitConfigurationMode`: no structural parameters.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: *mut c_void) -> Status {
    unsafe {
        unsupported(
            instance,
            "fmi3ExitConfigurationMode (no structural parameters)",
        )
    }
}

/// `fmi3GetIntervalDecimal`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _i: *mut f64,
    _q: *mut i32,
) -> Status {
    unsafe { unsupported(instance, "fmi3GetIntervalDecimal (no clocks)") }
}

/// `fmi3GetIntervalFraction`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _c: *mut u64,
    _r: *mut u64,
    _q: *mut i32,
) -> Status {
    unsafe { unsupported(instance, "fmi3GetIntervalFraction (no clocks)") }
}

/// `fmi3GetShiftDecimal`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _s: *mut f64,
) -> Status {
    unsafe { unsupported(instance, "fmi3GetShiftDecimal (no clocks)") }
}

/// `fmi3GetShiftFraction`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _c: *mut u64,
    _r: *mut u64,
) -> Status {
    unsafe { unsupported(instance, "fmi3GetShiftFraction (no clocks)") }
}

/// `fmi3SetIntervalDecimal`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _i: *const f64,
) -> Status {
    unsafe { unsupported(instance, "fmi3SetIntervalDecimal (no clocks)") }
}

/// `fmi3SetIntervalFraction`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _c: *const u64,
    _r: *const u64,
) -> Status {
    unsafe { unsupported(instance, "fmi3SetIntervalFraction (no clocks)") }
}

/// `fmi3SetShiftDecimal`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _s: *const f64,
) -> Status {
    unsafe { unsupported(instance, "fmi3SetShiftDecimal (no clocks)") }
}

/// `fmi3SetShiftFraction`: no clocks.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n: usize,
    _c: *const u64,
    _r: *const u64,
) -> Status {
    unsafe { unsupported(instance, "fmi3SetShiftFraction (no clocks)") }
}

/// `fmi3EvaluateDiscreteStates`: there are none.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: *mut c_void) -> Status {
    unsafe { with(instance, |_| OK) }
}

/// `fmi3UpdateDiscreteStates`: nothing to update, no time events.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: *mut c_void,
    discrete_states_need_update: *mut bool,
    terminate_simulation: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_event_time_defined: *mut bool,
    next_event_time: *mut f64,
) -> Status {
    unsafe {
        with(instance, |_| {
            for p in [
                discrete_states_need_update,
                terminate_simulation,
                nominals_changed,
                values_changed,
                next_event_time_defined,
            ] {
                if !p.is_null() {
                    *p = false;
                }
            }
            if !next_event_time.is_null() {
                *next_event_time = 0.0;
            }
            OK
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Model exchange.

/// `fmi3EnterContinuousTimeMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: *mut c_void) -> Status {
    unsafe { with(instance, |_| OK) }
}

/// `fmi3CompletedIntegratorStep`: no step events.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: *mut c_void,
    _no_set_prior: bool,
    enter_event_mode: *mut bool,
    terminate_simulation: *mut bool,
) -> Status {
    unsafe {
        with(instance, |_| {
            for p in [enter_event_mode, terminate_simulation] {
                if !p.is_null() {
                    *p = false;
                }
            }
            OK
        })
    }
}

/// `fmi3SetTime`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: *mut c_void, time: f64) -> Status {
    unsafe {
        with(instance, |f| {
            f.inst.set_time(time).map_or_else(|e| f.fail(&e), |_| OK)
        })
    }
}

/// `fmi3SetContinuousStates`: `(q, q̇)`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: *mut c_void,
    x: *const f64,
    nx: usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            let Some(x) = slice(x, nx) else { return ERROR };
            f.inst.set_states(x).map_or_else(|e| f.fail(&e), |_| OK)
        })
    }
}

/// `fmi3GetContinuousStateDerivatives`: `(q̇, M⁻¹ f)` from the generated equations.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: *mut c_void,
    dx: *mut f64,
    nx: usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            let Some(dx) = slice_mut(dx, nx) else {
                return ERROR;
            };
            f.inst.derivatives(dx).map_or_else(|e| f.fail(&e), |_| OK)
        })
    }
}

/// `fmi3GetEventIndicators`: none.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: *mut c_void,
    _z: *mut f64,
    nz: usize,
) -> Status {
    unsafe { with(instance, |_| if nz == 0 { OK } else { ERROR }) }
}

/// `fmi3GetContinuousStates`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: *mut c_void,
    x: *mut f64,
    nx: usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            let Some(x) = slice_mut(x, nx) else {
                return ERROR;
            };
            if x.len() != f.inst.states().len() {
                return f.fail(&FmuError::Dimension {
                    what: "continuous states",
                    expected: f.inst.states().len(),
                    found: x.len(),
                });
            }
            x.copy_from_slice(f.inst.states());
            OK
        })
    }
}

/// `fmi3GetNominalsOfContinuousStates`: 1e-3 (m, rad) for positions, 1e-2 for rates.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: *mut c_void,
    x: *mut f64,
    nx: usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            let Some(x) = slice_mut(x, nx) else {
                return ERROR;
            };
            let n = f.inst.layout.n_dof;
            if x.len() != 2 * n {
                return f.fail(&FmuError::Dimension {
                    what: "nominals",
                    expected: 2 * n,
                    found: x.len(),
                });
            }
            for (i, v) in x.iter_mut().enumerate() {
                *v = if i < n { 1e-3 } else { 1e-2 };
            }
            OK
        })
    }
}

/// `fmi3GetNumberOfEventIndicators`: 0.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: *mut c_void,
    n: *mut usize,
) -> Status {
    unsafe {
        with(instance, |_| {
            if n.is_null() {
                return ERROR;
            }
            *n = 0;
            OK
        })
    }
}

/// `fmi3GetNumberOfContinuousStates`: `2n`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: *mut c_void,
    n: *mut usize,
) -> Status {
    unsafe {
        with(instance, |f| {
            if n.is_null() {
                return ERROR;
            }
            *n = f.inst.states().len();
            OK
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Co-simulation.

/// `fmi3EnterStepMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: *mut c_void) -> Status {
    unsafe { with(instance, |_| OK) }
}

/// `fmi3GetOutputDerivatives`: not provided.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: *mut c_void,
    _vrs: *const Vr,
    _n_vr: usize,
    _orders: *const i32,
    _values: *mut f64,
    _n_values: usize,
) -> Status {
    unsafe { unsupported(instance, "fmi3GetOutputDerivatives") }
}

/// `fmi3DoStep`: Rodas3 over the communication interval, inputs extrapolated with their rates.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    unsafe {
        with(instance, |f| {
            for p in [event_handling_needed, terminate_simulation, early_return] {
                if !p.is_null() {
                    *p = false;
                }
            }
            if f.interface != Interface::CoSimulation || f.state != State::Running {
                f.log(
                    ERROR,
                    "logStatusError",
                    "fmi3DoStep needs a co-simulation instance after fmi3ExitInitializationMode",
                );
                return ERROR;
            }
            let r = f
                .inst
                .do_step(current_communication_point, communication_step_size);
            if !last_successful_time.is_null() {
                *last_successful_time = f.inst.time();
            }
            match r {
                Ok(s) => {
                    if f.log_statistics && f.logging {
                        f.log(OK, "logStatistics", &format!("step at t = {current_communication_point} s over {communication_step_size} s: {s}"));
                    }
                    OK
                }
                Err(e) => f.fail(&e),
            }
        })
    }
}

/// `fmi3ActivateModelPartition`: scheduled execution is not offered.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: *mut c_void,
    _clock: Vr,
    _time: f64,
) -> Status {
    unsafe { unsupported(instance, "fmi3ActivateModelPartition") }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The version string is FMI 3.0, NUL-terminated.
    #[test]
    fn the_version_is_fmi_3() {
        let v = unsafe { CStr::from_ptr(fmi3GetVersion()) };
        assert_eq!(v.to_str(), Ok("3.0"));
    }

    /// A missing resource directory gives a null instance, not a panic.
    #[test]
    fn missing_resources_give_no_instance() {
        let p = CString::new("/nonexistent/railcurve-fmu-resources/").unwrap();
        let inst = unsafe {
            fmi3InstantiateModelExchange(
                std::ptr::null(),
                std::ptr::null(),
                p.as_ptr(),
                false,
                false,
                std::ptr::null_mut(),
                None,
            )
        };
        assert!(inst.is_null());
        let _ = (WARNING, DISCARD);
    }
}
