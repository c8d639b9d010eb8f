//! The FMI 2.0 Co-Simulation C API, written once.
pub mod model;
pub use model::{Model, StepError, UnitInfo, Value, Variable};
