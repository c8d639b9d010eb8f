//! The C ABI layer: pointer checks, the panic guard and status/log conversion. Each function
//! here is generic over the model; `export_fmu!` instantiates them under the `fmi2*` names.
//!
//! Call flow: exported shim (macro) → function here (pointers → slices, guard) → safe method of
//! [`Instance`] returning a `CallResult`.

use std::cell::Cell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::*;

use crate::instance::{Instance, Phase};
use crate::logger::{log_raw, Logger};
use crate::model::Model;
use crate::resources::{load_experiment, load_input_starts, read_config};
use crate::status::{CallResult, Fail, Status};

const TYPES_PLATFORM: &[u8] = b"default\0";
const VERSION: &[u8] = b"2.0\0";

pub fn types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr() as *const c_char
}

pub fn version() -> *const c_char {
    VERSION.as_ptr() as *const c_char
}

thread_local! {
    /// This thread is inside [`catch_panic`], and where its last panic there happened.
    static GUARDED: Cell<bool> = const { Cell::new(false) };
    static PANICKED_AT: Cell<Option<String>> = const { Cell::new(None) };
}

/// Run `f`, catching a panic: the guard of every call from C. A panic inside prints nothing
/// (the default hook wrote "thread panicked at …" and a backtrace note to the importer's
/// stderr, beside the guard's log line); where it happened goes into that line instead
/// ([`panic_message`]). Panics outside it (a test harness linking this crate) reach the hook
/// that was there before, as they did.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if GUARDED.get() {
                PANICKED_AT.set(info.location().map(|l| l.to_string()));
            } else {
                previous(info);
            }
        }));
    });
    let outer = GUARDED.replace(true);
    let result = catch_unwind(AssertUnwindSafe(f));
    GUARDED.set(outer);
    result
}

/// A caught panic's message and, if the hook saw it, where it happened.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let message = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    match PANICKED_AT.take() {
        Some(at) => format!("{message} (at {at})"),
        None => message,
    }
}

/// The one guard every instance call goes through: NULL check, panic catch, result → status
/// plus a log line.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`instantiate`] for the same model and not yet freed.
unsafe fn guard<M: Model>(
    c: fmi2Component,
    name: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return Status::Error as fmi2Status;
    }
    let instance = c as *mut Instance<M>;
    // SAFETY: per the contract above, `c` points to a live Instance<M>; FMI forbids concurrent
    // calls on one instance, so this is the only reference.
    let result = catch_panic(|| f(unsafe { &mut *instance }));
    let instance = unsafe { &mut *instance };
    match result {
        Ok(Ok(())) => {
            instance.logger.trace(|| format!("{name}: ok"));
            Status::Ok as fmi2Status
        }
        Ok(Err(fail)) => {
            if !fail.message.is_empty() {
                instance.logger.log(fail.status, &fail.message);
            }
            fail.status as fmi2Status
        }
        Err(payload) => {
            instance.phase = Phase::Error;
            instance.logger.log(
                Status::Error,
                &format!(
                    "{name}: internal error (a bug, please report): {}",
                    panic_message(&*payload)
                ),
            );
            Status::Error as fmi2Status
        }
    }
}

/// A C array as a slice; NULL is an error unless the length is 0.
unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Fail::error(format!("{what} is NULL but its length is {n}")));
    }
    // SAFETY: the importer promises `n` valid elements at `ptr`.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Fail::error(format!("{what} is NULL but its length is {n}")));
    }
    // SAFETY: the importer promises `n` writable elements at `ptr`.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

unsafe fn string<'a>(ptr: fmi2String) -> Option<&'a str> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-NULL FMI strings are NUL-terminated.
    unsafe { CStr::from_ptr(ptr) }.to_str().ok()
}

/// fmi2Instantiate: NULL with a logged reason for anything it cannot accept.
///
/// # Safety
/// Pointers are NULL or valid per the FMI 2.0 standard.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL, and the importer keeps it valid while the instance lives; we copy it.
    let functions = unsafe { *functions };
    let name = unsafe { string(instance_name) }.unwrap_or("");
    let refuse = |message: String| {
        let cname = CString::new(name).unwrap_or_default();
        log_raw(
            functions.logger,
            functions.componentEnvironment,
            &cname,
            Status::Error,
            "logStatusError",
            &format!("fmi2Instantiate: {message}"),
        );
        std::ptr::null_mut()
    };
    let result = catch_panic(|| -> Result<Instance<M>, String> {
        // FMI 2.0: "a non empty string (i.e. must have at least one character that is no white
        // space)".
        if name.trim().is_empty() {
            return Err(format!(
                "instanceName '{name}' is NULL, empty or only white space"
            ));
        }
        if fmu_type != fmi2CoSimulation {
            return Err(format!(
                "fmuType = {fmu_type}: this FMU supports Co-Simulation (fmi2CoSimulation = 1) only"
            ));
        }
        let given_guid = unsafe { string(guid) }.ok_or("fmuGUID is NULL")?;
        let location = unsafe { string(resource_location) };
        let file = read_config::<M::Config>(location, M::INFO.model_identifier)?;
        let input_starts = load_input_starts(location, M::INFO.model_identifier)?;
        let experiment = load_experiment(location, M::INFO.model_identifier)?;
        let logger = Logger::new(
            functions.logger,
            functions.componentEnvironment,
            name,
            logging_on != 0,
        );
        let instance = Instance::<M>::from_resource(
            logger,
            &file.config,
            &input_starts,
            &file.bytes,
            experiment.as_ref(),
        )?;
        if given_guid != instance.guid {
            let layout = if file.as_exported() {
                ""
            } else {
                ", and it is not laid out as the exporter writes it"
            };
            return Err(format!(
                "fmuGUID {given_guid} does not match {}, the GUID of this binary's variable table with the configuration {}{layout}: the modelDescription.xml is from another build or scenario, or the configuration was edited after export (export the FMU again with drillsim build)",
                instance.guid,
                file.path.display()
            ));
        }
        Ok(instance)
    });
    match result {
        Ok(Ok(instance)) => Box::into_raw(Box::new(instance)) as fmi2Component,
        Ok(Err(message)) => refuse(message),
        Err(payload) => refuse(format!(
            "internal error (a bug, please report): {}",
            panic_message(&*payload)
        )),
    }
}

/// # Safety
/// `c` is NULL or from [`instantiate`]; it must not be used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // Dropping plain data cannot reasonably panic; guard anyway so nothing unwinds into C.
    let _ = catch_panic(|| drop(unsafe { Box::from_raw(c as *mut Instance<M>) }));
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetDebugLogging", |i| {
            let names = slice(categories, n, "categories[]")?;
            let mut list = Vec::with_capacity(n);
            for &p in names {
                list.push(
                    string(p)
                        .ok_or_else(|| {
                            Fail::error("fmi2SetDebugLogging: a category name is NULL or not UTF-8")
                        })?
                        .to_string(),
                );
            }
            i.logger
                .set_debug_logging(on != 0, &list)
                .map_err(|e| Fail::error(format!("fmi2SetDebugLogging: {e}")))
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tol_defined: fmi2Boolean,
    tol: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetupExperiment", |i| {
            i.setup_experiment(
                (tol_defined != 0).then_some(tol),
                start,
                (stop_defined != 0).then_some(stop),
            )
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2EnterInitializationMode", |i| {
            i.enter_initialization()
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization()) }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2Reset", |i| i.reset()) }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut f64,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetReal", |i| {
            i.get(slice(vr, n, "vr[]")?, slice_mut(value, n, "value[]")?)
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetInteger", |i| {
            i.get(slice(vr, n, "vr[]")?, slice_mut(value, n, "value[]")?)
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetBoolean", |i| {
            let out = slice_mut(value, n, "value[]")?;
            let mut flags = vec![false; n];
            i.get(slice(vr, n, "vr[]")?, &mut flags)?;
            for (o, f) in out.iter_mut().zip(flags) {
                *o = f as fmi2Boolean;
            }
            Ok(())
        })
    }
}

/// This FMU has no String variables; any value reference is unknown.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetString", |i| {
            i.check(crate::instance::Call::Get, "fmi2GetString")?;
            match slice(vr, n, "vr[]")?.first() {
                None => Ok(()),
                Some(vr) => Err(Fail::error(format!(
                    "fmi2GetString: value reference {vr} is not a String (this FMU has none)"
                ))),
            }
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const f64,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetReal", |i| {
            i.set(slice(vr, n, "vr[]")?, slice(value, n, "value[]")?)
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetInteger", |i| {
            i.set(slice(vr, n, "vr[]")?, slice(value, n, "value[]")?)
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetBoolean", |i| {
            let flags: Vec<bool> = slice(value, n, "value[]")?
                .iter()
                .map(|&b| b != 0)
                .collect();
            i.set(slice(vr, n, "vr[]")?, &flags)
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetString", |i| {
            i.check(crate::instance::Call::SetOther, "fmi2SetString")?;
            match slice(vr, n, "vr[]")?.first() {
                None => Ok(()),
                Some(vr) => Err(Fail::error(format!(
                    "fmi2SetString: value reference {vr} is not a String (this FMU has none)"
                ))),
            }
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetFMUstate", |i| {
            if state.is_null() {
                return Err(Fail::error("fmi2GetFMUstate: FMUstate pointer is NULL"));
            }
            let handle = i.get_state(*state as usize)?;
            *state = handle as fmi2FMUstate;
            Ok(())
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2SetFMUstate", |i| i.set_state(state as usize)) }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2FreeFMUstate", |i| {
            if state.is_null() {
                return Ok(());
            }
            i.free_state(*state as usize)?;
            *state = std::ptr::null_mut();
            Ok(())
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SerializedFMUstateSize", |i| {
            if size.is_null() {
                return Err(Fail::error(
                    "fmi2SerializedFMUstateSize: size pointer is NULL",
                ));
            }
            *size = i.serialize_state(state as usize)?.len();
            Ok(())
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SerializeFMUstate", |i| {
            let data = i.serialize_state(state as usize)?;
            if data.len() != size {
                return Err(Fail::error(format!(
                    "fmi2SerializeFMUstate: buffer has {size} bytes, the state needs {}",
                    data.len()
                )));
            }
            let out = slice_mut(bytes as *mut u8, size, "serializedState[]")?;
            out.copy_from_slice(&data);
            Ok(())
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2DeSerializeFMUstate", |i| {
            if state.is_null() {
                return Err(Fail::error(
                    "fmi2DeSerializeFMUstate: FMUstate pointer is NULL",
                ));
            }
            let data = slice(bytes as *const u8, size, "serializedState[]")?;
            let handle = i.deserialize_state(data, *state as usize)?;
            *state = handle as fmi2FMUstate;
            Ok(())
        })
    }
}

/// Capability not offered (the description says so); refused with a reason.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, name: &str, why: &str) -> fmi2Status {
    unsafe {
        guard::<M>(c, name, |_| {
            Err(Fail::error(format!("{name} is not supported: {why}")))
        })
    }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current: f64,
    step: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2DoStep", |i| i.do_step(current, step)) }
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2CancelStep", |i| {
            Err(Fail::error(format!(
                "fmi2CancelStep: no step in progress (doStep is synchronous; state {:?})",
                i.phase
            )))
        })
    }
}

/// Status queries: only what a synchronous slave knows. Anything else is Discard with a
/// reason, as FMI 2.0 §4.2.3 prescribes for unavailable status.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_status<M: Model, T>(
    c: fmi2Component,
    name: &str,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, name, |i| {
            i.check(crate::instance::Call::GetStatus, name)?;
            if value.is_null() {
                return Err(Fail::error(format!("{name}: value pointer is NULL")));
            }
            match answer(i, kind) {
                Some(v) => {
                    *value = v;
                    Ok(())
                }
                None => Err(Fail::discard(format!(
                    "{name}: status kind {kind} is not available from this synchronous slave"
                ))),
            }
        })
    }
}

pub fn real_status<M: Model>(i: &Instance<M>, kind: fmi2StatusKind) -> Option<f64> {
    (kind == fmi2LastSuccessfulTime).then_some(i.last_successful_time)
}

pub fn boolean_status<M: Model>(_i: &Instance<M>, kind: fmi2StatusKind) -> Option<fmi2Boolean> {
    // The slave never asks the master to end the simulation.
    (kind == fmi2Terminated).then_some(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_caught_by_the_guard_says_where_it_happened() {
        let payload = catch_panic(|| panic!("the test's panic")).unwrap_err();
        let message = panic_message(&*payload);
        assert!(
            message.starts_with("the test's panic (at fmi2/src/api.rs:"),
            "{message}"
        );
        // Said once: the next message has no stale place.
        assert_eq!(panic_message(&"no hook saw this"), "no hook saw this");
    }
}
