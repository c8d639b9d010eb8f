//! Errors of the top-drive physics: bad parameters, bad inputs, a state that left the reals.

use fmi2::Shortest;
use thiserror::Error;

/// A parameter the top drive cannot run with. Names the parameter and the value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// Outside its declared range (`parameters::PARAMETERS`); the error names it and the range.
    #[error("{0}")]
    Range(fmi2::ParameterError),
    /// Fine alone, wrong against another parameter (the reason names it and the rule).
    #[error("parameter `{name}` = {}: {reason}", Shortest(*value))]
    Inconsistent {
        name: &'static str,
        value: f64,
        reason: String,
    },
}

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
    #[error("input `{name}` = {value} is not finite")]
    NonFiniteInput { name: &'static str, value: f64 },
    #[error("step size {} s must be finite and > 0", Shortest(*.0))]
    BadStepSize(f64),
    #[error("state `{name}` became {value} at t = {} s", Shortest(*time))]
    NonFiniteState {
        name: &'static str,
        value: f64,
        time: f64,
    },
}
