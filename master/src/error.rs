//! The master's error: what went wrong, by what a caller can do about it — a unit that failed
//! a call, an FMU or an archive that cannot be used, an SSP that does not hold, a system that
//! cannot be connected, an option the run cannot take, the results file, the file system, the
//! user's Ctrl-C. Each variant keeps the fields a caller acts on, and its `message`: the text
//! the error is shown as (`Display`), built where the error arose and prefixed on its way out
//! with where it happened (`component bitrock: …`, the FMU's path), so a program that shows
//! errors to people shows the same words whichever way it takes them.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The status of a failed FMI call (fmi2OK and fmi2Warning are not failures).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// `fmi2Discard`: the call was not carried out (a step not taken); the unit is usable.
    Discard,
    /// `fmi2Error`: the instance is unusable until reset.
    Error,
    /// `fmi2Fatal`: no instance of the model is usable any more.
    Fatal,
    /// A status FMI 2.0 does not define as a result of the call.
    Other(u32),
}

impl Status {
    /// The failure an FMI status is, `None` for fmi2OK and fmi2Warning.
    pub fn of(status: fmi2::ffi::fmi2Status) -> Option<Status> {
        use fmi2::ffi;
        match status {
            ffi::fmi2OK | ffi::fmi2Warning => None,
            ffi::fmi2Discard => Some(Status::Discard),
            ffi::fmi2Error => Some(Status::Error),
            ffi::fmi2Fatal => Some(Status::Fatal),
            other => Some(Status::Other(other)),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Other(_) => "unknown status",
        })
    }
}

/// What went wrong in the master. `Display` is `message`.
#[derive(Debug, Clone, thiserror::Error)]
pub enum Error {
    /// A unit's call failed: its FMI function returned a failure ([`Status`]), an in-process
    /// unit refused, or an isolated unit's process crashed, exited or hung during the call.
    #[error("{message}")]
    Unit {
        /// The instance's name (the component, the role).
        unit: String,
        /// The FMI function (`fmi2DoStep`, `fmi2SetReal`, `fmi2Instantiate`, …).
        call: String,
        /// The communication point of a step.
        time: Option<f64>,
        /// The status the call returned, when it returned one (not for a crash, a hang, a
        /// unit in another process, whose replies carry only text, or a refusal of the master).
        status: Option<Status>,
        /// What the unit said: its logged error, or its model's message.
        reason: Option<String>,
        message: String,
    },
    /// An FMU that cannot be used: its `modelDescription.xml` (version, schema, identifier),
    /// no binary for this platform, a library that does not load or lacks a function.
    #[error("{message}")]
    Fmu {
        /// The `.fmu` file, when the error is about one (not a description given as text).
        path: Option<PathBuf>,
        message: String,
    },
    /// A zip archive (an FMU, an SSP) that cannot be read or is refused: not a zip, an entry
    /// that would land outside it or is a link, past the size bounds, a file it lacks.
    #[error("{message}")]
    Archive {
        /// The archive (for a path inside one, [`crate::archive::inside`]: the folder it was
        /// unpacked to).
        path: PathBuf,
        message: String,
    },
    /// An SSP whose `SystemStructure.ssd` does not parse, is refused by its checks, or names
    /// what the archive does not have.
    #[error("{message}")]
    Ssp {
        /// The `.ssp` file, when the error is about one (not a description given as text).
        path: Option<PathBuf>,
        message: String,
    },
    /// The units cannot be connected: a port variable missing or of another type or
    /// causality, a connection between variables that do not fit.
    #[error("{message}")]
    Connect { message: String },
    /// An option the run cannot take: the step, the stop time, the run's length, a `--set`
    /// value, a schedule, a snapshot, the unit timeout, an archive bound's variable.
    #[error("{message}")]
    Options { message: String },
    /// The results file (or a snapshot file) cannot be created, written or read, or is not
    /// one.
    #[error("{message}")]
    Results { path: PathBuf, message: String },
    /// The file system or the operating system refused (a file or folder, a child process).
    #[error("{message}")]
    Io {
        path: Option<PathBuf>,
        message: String,
        #[source]
        source: Arc<std::io::Error>,
    },
    /// The run was stopped by Ctrl-C or SIGTERM (the results hold the records so far).
    #[error("{message}")]
    Interrupted {
        /// The communication point it stopped at.
        time: f64,
        message: String,
    },
}

impl Error {
    /// The text the error is shown as.
    pub fn message(&self) -> &str {
        match self {
            Error::Unit { message, .. }
            | Error::Fmu { message, .. }
            | Error::Archive { message, .. }
            | Error::Ssp { message, .. }
            | Error::Connect { message }
            | Error::Options { message }
            | Error::Results { message, .. }
            | Error::Io { message, .. }
            | Error::Interrupted { message, .. } => message,
        }
    }

    fn message_mut(&mut self) -> &mut String {
        match self {
            Error::Unit { message, .. }
            | Error::Fmu { message, .. }
            | Error::Archive { message, .. }
            | Error::Ssp { message, .. }
            | Error::Connect { message }
            | Error::Options { message }
            | Error::Results { message, .. }
            | Error::Io { message, .. }
            | Error::Interrupted { message, .. } => message,
        }
    }

    /// A unit's call refused, without a status: what an implementor of
    /// [`crate::slave::Slave`] returns when it does not take a call.
    pub fn unit(
        unit: impl Into<String>,
        call: impl Into<String>,
        message: impl Into<String>,
    ) -> Error {
        Error::Unit {
            unit: unit.into(),
            call: call.into(),
            time: None,
            status: None,
            reason: None,
            message: message.into(),
        }
    }

    pub(crate) fn fmu(message: impl Into<String>) -> Error {
        Error::Fmu {
            path: None,
            message: message.into(),
        }
    }

    pub(crate) fn archive(path: &Path, message: impl Into<String>) -> Error {
        Error::Archive {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn ssp(message: impl Into<String>) -> Error {
        Error::Ssp {
            path: None,
            message: message.into(),
        }
    }

    pub(crate) fn connect(message: impl Into<String>) -> Error {
        Error::Connect {
            message: message.into(),
        }
    }

    pub(crate) fn options(message: impl Into<String>) -> Error {
        Error::Options {
            message: message.into(),
        }
    }

    pub(crate) fn results(path: &Path, message: impl Into<String>) -> Error {
        Error::Results {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: &Path, message: impl Into<String>, source: std::io::Error) -> Error {
        Error::Io {
            path: Some(path.to_path_buf()),
            message: message.into(),
            source: Arc::new(source),
        }
    }

    /// [`Error::io`] where no one path is to blame (the running executable not found, a pipe
    /// missing).
    pub(crate) fn io_without_path(message: impl Into<String>, source: std::io::Error) -> Error {
        Error::Io {
            path: None,
            message: message.into(),
            source: Arc::new(source),
        }
    }

    pub(crate) fn interrupted(time: f64) -> Error {
        Error::Interrupted {
            time,
            message: format!("interrupted (Ctrl-C or SIGTERM) at t = {time} s"),
        }
    }

    /// The same error, its message prefixed with where it happened: `{prefix}: {message}`.
    pub(crate) fn context(mut self, prefix: impl fmt::Display) -> Error {
        let message = self.message_mut();
        *message = format!("{prefix}: {message}");
        self
    }

    /// [`Error::context`] with the file it happened in, which also becomes the error's path
    /// where the variant has one not yet known.
    pub(crate) fn in_file(mut self, file: &Path) -> Error {
        match &mut self {
            Error::Fmu { path, .. } | Error::Ssp { path, .. } if path.is_none() => {
                *path = Some(file.to_path_buf())
            }
            _ => {}
        }
        self.context(file.display())
    }

    /// The same error with its path set where the variant has one not yet known (the
    /// message unchanged).
    pub(crate) fn about(mut self, file: &Path) -> Error {
        if let Error::Fmu { path, .. } | Error::Ssp { path, .. } = &mut self {
            if path.is_none() {
                *path = Some(file.to_path_buf());
            }
        }
        self
    }
}

/// For a program whose errors end as text for its user (drillsim's String errors).
impl From<Error> for String {
    fn from(mut e: Error) -> String {
        std::mem::take(e.message_mut())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_text_is_the_message_prefixed_where_it_happened() {
        let e = Error::fmu("modelDescription.xml has no fmiVersion: not an FMI description")
            .in_file(Path::new("a/b.fmu"))
            .context("component bitrock");
        assert_eq!(
            e.to_string(),
            "component bitrock: a/b.fmu: modelDescription.xml has no fmiVersion: not an FMI description"
        );
        assert!(matches!(&e, Error::Fmu { path: Some(p), .. } if p == Path::new("a/b.fmu")));
        assert_eq!(String::from(e.clone()), e.to_string());
        assert_eq!(
            Error::interrupted(0.25).to_string(),
            "interrupted (Ctrl-C or SIGTERM) at t = 0.25 s"
        );
        assert_eq!(Status::of(fmi2::ffi::fmi2Warning), None);
        assert_eq!(
            Status::of(fmi2::ffi::fmi2Discard).unwrap().to_string(),
            "fmi2Discard"
        );
    }
}
