//! Drill-string unit: the lumped axial/torsional string from the quill down to the BHA over a
//! 3-D well path (SPEC §3), with hydrodynamic drag, wellbore stick-slip friction and an agitator.
//!
//! The physics knows nothing of FMI; [`fmu`] is the adapter to the `fmi2` export layer. [`DrillString`] is built from a [`Config`], takes
//! [`Inputs`] (the top and bottom port variables and the mud flow rate), advances with
//! [`DrillString::step`] and shows [`Outputs`]. Port signs follow `PORTS.md`.

pub mod agitator;
pub mod config;
pub mod fmu;
pub mod friction;
pub mod hydro;
pub mod normal_force;
pub mod ports;
pub mod section;
pub mod string;
pub mod survey;
mod tridiagonal;

pub use agitator::{AgitatorConfig, AgitatorFrequency};
pub use config::{Config, ConfigError, Damping, Material, Section};
pub use fmu::DrillStringUnit;
pub use friction::{Coefficients, FrictionConfig, FrictionMode};
pub use hydro::FluidConfig;
pub use ports::{Inputs, Outputs};
pub use string::{DrillString, NonFinite};
pub use survey::{SurveyStation, WellPath};
