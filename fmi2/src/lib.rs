//! The FMI 2.0 Co-Simulation C API, written once.
//!
//! A unit implements [`Model`] (physics crates know nothing of FMI; the adapter is one small
//! file) and a `cdylib` crate calls [`export_fmu!`] once. Call flow:
//!
//! ```text
//! fmi2DoStep (export_fmu! shim) → api::do_step (pointer checks, panic guard, status + log)
//!                              → Instance::do_step (state machine, time checks)
//!                              → Model::do_step (the unit's physics)
//! ```
//!
//! `describe` turns the variable table into `modelDescription.xml` for both the FMU (GUID
//! check) and the exporter; `pack` (feature `pack`) zips an `.fmu`.

pub mod api;
pub mod describe;
pub mod enumeration;
mod export;
pub mod instance;
pub mod logger;
pub mod model;
#[cfg(feature = "pack")]
pub mod pack;
pub mod parameter;
pub mod port;
pub mod resources;
pub mod status;
pub mod testing;

pub use describe::{
    describe, describe_config, describe_config_with_experiment, describe_with_experiment,
    set_input_starts,
};
pub use enumeration::{EnumValue, Enumeration};
pub use model::{Implausible, Model, Plausible, StepError, UnitInfo, Value, Variable};
/// Reals in messages: the shortest text that reads back to the same f64.
pub use model_description::Shortest;
pub use parameter::{Parameter, ParameterError};

#[allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]
pub mod ffi;
