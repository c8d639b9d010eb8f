//! The importer-side logger. The FMU calls the variadic C function in `logger.c`, which formats
//! the message and hands it to [`drillsim_fmi2_log_message`] here: warnings and errors are printed
//! to stderr, and the last error per instance is kept so a failed call's message says why it
//! failed.

use std::collections::HashMap;
use std::ffi::{c_char, c_void, CStr};
use std::io::Write;
use std::sync::{LazyLock, Mutex};

// The status constants by path (`ffi::fmi2OK`): a bare lower-case constant in a pattern reads
// like a binding.
use fmi2::ffi::{self, fmi2ComponentEnvironment, fmi2Status, fmi2String};

extern "C" {
    /// `logger.c`: the `fmi2CallbackLogger` the master passes to `fmi2Instantiate`.
    pub fn drillsim_fmi2_logger(
        environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
}

/// Last error message per instance name, taken by [`last_error`].
static LAST_ERROR: LazyLock<Mutex<HashMap<String, String>>> =
    LazyLock::new(|| Mutex::new(HashMap::new()));

/// The warnings, per instance, in which a unit says the coupling does not hold (docs/PORTS.md
/// 6.4: each such unit warns once per run), taken by [`coupling_warnings`].
static COUPLING_WARNINGS: LazyLock<Mutex<Vec<(String, String)>>> =
    LazyLock::new(|| Mutex::new(Vec::new()));

/// What a unit's coupling warning says, in every unit of this project (docs/PORTS.md 6.4).
pub const COUPLING_DOES_NOT_HOLD: &str = "the coupling does not hold";

/// How a status is printed: `None` for the ones the master does not show (OK is chatter, and a
/// Discard is reported by the call that returns it).
fn level(status: fmi2Status) -> Option<&'static str> {
    match status {
        ffi::fmi2OK | ffi::fmi2Discard => None,
        ffi::fmi2Error | ffi::fmi2Fatal => Some("ERROR"),
        // fmi2Warning, and statuses a logger should never see (fmi2Pending): shown, not hidden.
        _ => Some("WARN"),
    }
}

/// A C string from the FMU, or `NULL` for a null pointer (the FMU's mistake, still worth printing).
///
/// # Safety
/// `text` is null or a NUL-terminated string valid for the call.
unsafe fn text_or_null(text: *const c_char) -> String {
    if text.is_null() {
        "NULL".into()
    } else {
        // SAFETY: by the caller.
        unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned()
    }
}

/// Keep an error as the instance's last, and print what the master shows to `out`.
fn record(instance: &str, status: fmi2Status, message: &str, out: &mut impl Write) {
    let Some(level) = level(status) else {
        return;
    };
    if level == "ERROR" {
        if let Ok(mut map) = LAST_ERROR.lock() {
            map.insert(instance.to_string(), message.to_string());
        }
    } else if message.contains(COUPLING_DOES_NOT_HOLD) {
        if let Ok(mut list) = COUPLING_WARNINGS.lock() {
            list.push((instance.to_string(), message.to_string()));
        }
    }
    // A failed write to stderr is ignored: there is nowhere else to say it.
    let _ = writeln!(out, "[{level}] {instance}: {message}");
}

/// Called by `logger.c` with the formatted message.
///
/// # Safety
/// The pointers are null or NUL-terminated strings valid for the call (what the FMU passed).
#[no_mangle]
pub unsafe extern "C" fn drillsim_fmi2_log_message(
    _environment: *mut c_void,
    instance_name: *const c_char,
    status: fmi2Status,
    _category: *const c_char,
    message: *const c_char,
) {
    // Nothing here should panic; if something does anyway, it must not unwind into the FMU's C
    // frames (that aborts the process), so it is caught and the message dropped.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: by the caller.
        let (instance, message) = unsafe { (text_or_null(instance_name), text_or_null(message)) };
        // The progress bar redraws over stderr; a logged line above it is fine.
        record(&instance, status, &message, &mut std::io::stderr());
    });
}

/// The last error message the instance `name` logged, taken (so it is reported once).
pub fn last_error(name: &str) -> Option<String> {
    LAST_ERROR.lock().ok().and_then(|mut map| map.remove(name))
}

/// The units' coupling warnings (instance, message) since the last call, taken: a run reads
/// them once it has ended (runs in one process one after another; a sweep's parallel runs
/// share the list, so they do not read it).
pub fn coupling_warnings() -> Vec<(String, String)> {
    COUPLING_WARNINGS
        .lock()
        .map(|mut list| std::mem::take(&mut *list))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    #[test]
    fn the_c_logger_formats_the_variadic_message_and_keeps_the_last_error() {
        let instance = CString::new("logger-test").unwrap();
        let category = CString::new("logStatusError").unwrap();
        let format = CString::new("fmuGUID %s does not match, %d of %.1f").unwrap();
        let guid = CString::new("{1234}").unwrap();
        // SAFETY: valid strings, and the arguments match the format (as an FMU must pass them).
        unsafe {
            drillsim_fmi2_logger(
                std::ptr::null_mut(),
                instance.as_ptr(),
                ffi::fmi2Error,
                category.as_ptr(),
                format.as_ptr(),
                guid.as_ptr(),
                3 as std::ffi::c_int,
                2.5f64,
            );
        }
        assert_eq!(
            last_error("logger-test").as_deref(),
            Some("fmuGUID {1234} does not match, 3 of 2.5")
        );
        assert_eq!(last_error("logger-test"), None, "taken once");
    }

    #[test]
    fn a_message_longer_than_the_fixed_buffer_arrives_whole() {
        let instance = CString::new("logger-long").unwrap();
        let format = CString::new("%s!").unwrap();
        let long = "x".repeat(1100); // the C side's fixed buffer is 1024 bytes
        let argument = CString::new(long.clone()).unwrap();
        // SAFETY: as above.
        unsafe {
            drillsim_fmi2_logger(
                std::ptr::null_mut(),
                instance.as_ptr(),
                ffi::fmi2Fatal,
                std::ptr::null(),
                format.as_ptr(),
                argument.as_ptr(),
            );
        }
        assert_eq!(last_error("logger-long"), Some(format!("{long}!")));
    }

    #[test]
    fn warnings_and_errors_are_printed_as_before_ok_and_discard_are_not() {
        let printed = |status| {
            let mut out = Vec::new();
            record("logger-print", status, "careful", &mut out);
            String::from_utf8(out).unwrap()
        };
        assert_eq!(printed(ffi::fmi2Warning), "[WARN] logger-print: careful\n");
        assert_eq!(
            last_error("logger-print"),
            None,
            "a warning is not an error"
        );
        assert_eq!(printed(ffi::fmi2OK), "");
        assert_eq!(printed(ffi::fmi2Discard), "");
        assert_eq!(printed(ffi::fmi2Fatal), "[ERROR] logger-print: careful\n");
        assert_eq!(last_error("logger-print").as_deref(), Some("careful"));
    }
}
