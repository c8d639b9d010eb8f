//! Bottom-hole assembly unit: a 3-D multibody model of the BHA (thesis §5.2–5.5, Table 5.3,
//! Appx C "3D segment constants") — rigid cylinders with 6 DOF joined by zero-free-length
//! springs, wellbore contact with stick-slip friction that lets the BHA roll (backward whirl)
//! or slide (forward whirl), gravity, fluid damping, the mud motor and the two ports.
//!
//! The physics knows nothing of FMI: build a [`Bha`] from a [`Config`], set `inputs`, call
//! [`Bha::step`], read `outputs`.

mod assembly;
pub mod bha;
pub mod body;
pub mod config;
pub mod contact;
mod energy;
pub mod fatigue;
pub mod fmu;
mod implicit;
pub mod joint;
pub mod math;
pub mod modal;
pub mod mud_motor;
pub mod outputs;
pub mod parameters;
pub mod rainflow;
pub mod sensor;
pub mod stability;
pub mod wall;

pub use bha::Bha;
pub use config::{
    Blades, Component, ComponentKind, Config, FrictionMode, Material, ProbeSpec, Sleeve,
    TopBoundary, TopConnection,
};
pub use mud_motor::{MotorMode, MudMotorConfig};
pub use outputs::{BodyOutput, Inputs, JointOutput, Outputs, ProbeOutput, SensorOutput};
pub use sensor::SensorSpec;
pub use stability::StabilityBound;

use fmi2::Shortest;

/// Why the BHA cannot be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BhaError {
    /// Outside its declared range (`parameters::PARAMETERS`).
    #[error("invalid configuration: {0}")]
    Parameter(fmi2::ParameterError),
    #[error("invalid configuration: {field} = {value}: {reason}")]
    Config {
        field: String,
        value: String,
        reason: String,
    },
    #[error("the BHA needs an internal step of {} s, below the {} s the unit accepts (a 1e-4 s communication step would cost {} internal steps, settling at the start {}): too stiff or too damped: {}", Shortest(*step), Shortest(*floor), Shortest((1e-4 / step).ceil()), Shortest((0.5 / step).ceil()), stability::describe_culprits(culprits))]
    TooStiff {
        step: f64,
        floor: f64,
        /// The parameters responsible, shortest allowed step first.
        culprits: Vec<stability::Culprit>,
    },
    #[error("communication step {} must be finite and > 0 s", Shortest(*.0))]
    BadStep(f64),
    #[error("input {name} = {value} is not finite")]
    NonFiniteInput { name: &'static str, value: f64 },
    #[error("state of body {body} became non-finite at t = {} s", Shortest(*time))]
    NonFinite { body: usize, time: f64 },
}
