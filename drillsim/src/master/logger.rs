//! The importer-side logger: fmi-sys's C shim formats the FMU's variadic message and hands it to
//! the `log` crate; this backend prints warnings and errors to stderr and keeps the last error
//! per instance so a failed call's message names why it failed.

use std::collections::HashMap;
use std::sync::{LazyLock, Mutex, Once};

struct Backend {
    last_error: LazyLock<Mutex<HashMap<String, String>>>,
}

static BACKEND: Backend = Backend {
    last_error: LazyLock::new(|| Mutex::new(HashMap::new())),
};
static INSTALL: Once = Once::new();

impl log::Log for Backend {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::Level::Warn
    }
    fn log(&self, record: &log::Record) {
        if record.level() > log::Level::Warn {
            return;
        }
        let message = record.args().to_string();
        if record.level() == log::Level::Error {
            if let Ok(mut map) = self.last_error.lock() {
                map.insert(record.target().to_string(), message.clone());
            }
        }
        // The progress bar redraws over stderr; a logged line above it is fine.
        eprintln!("[{}] {}: {message}", record.level(), record.target());
    }
    fn flush(&self) {}
}

/// Route the FMUs' log messages here (once per process; a logger set by someone else wins).
pub fn install() {
    INSTALL.call_once(|| {
        if log::set_logger(&BACKEND).is_ok() {
            log::set_max_level(log::LevelFilter::Warn);
        }
    });
}

/// The last error message the instance `name` logged, taken (so it is reported once).
pub fn last_error(name: &str) -> Option<String> {
    BACKEND
        .last_error
        .lock()
        .ok()
        .and_then(|mut map| map.remove(name))
}
