//! What the BHA reports: port variables, per-body lateral motion and contact, joint loads and
//! the named probes of thesis Figs 5.29–5.34. Plain fields, so an FMU adapter can point at them.

use fmi2::port::LoadExpansion;
use serde::{Deserialize, Serialize};

/// Inputs from the neighbouring units (docs/PORTS.md): the drill string's bottom motion and the
/// bit–rock unit's forces, plus the mud flow.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Drill-string bottom axial displacement from its start, downhole + [m].
    pub top_position: f64,
    /// [m/s]
    pub top_velocity: f64,
    /// Drill-string bottom angle, clockwise from above +, unbounded [rad].
    pub top_angle: f64,
    /// [rad/s]
    pub top_speed: f64,
    /// Weight on bit, positive pushing the bit uphole [N].
    pub bit_force: f64,
    /// Torque on bit, positive resisting positive rotation [N·m].
    pub bit_torque: f64,
    /// Mud flow through the motor [m³/s] (Appx C mean 0.022).
    pub mud_flow_rate: f64,
    /// External torque on the bit body about its axis, driving + [N·m] (test rigs: the
    /// rolling shaft of §5.3.2; 0 in a drilling run).
    pub bit_drive_torque: f64,
    /// The bit–rock unit's expansion of `bit_force` and `bit_torque` (all 0: loads held).
    pub bit_linearisation: LoadExpansion,
}

/// The expansion's inputs by their variable names, for naming a non-finite one.
fn bit_expansion_fields(e: &LoadExpansion) -> [(&'static str, f64); 9] {
    [
        ("bit_force_d_position", e.force_d_position),
        ("bit_force_d_velocity", e.force_d_velocity),
        ("bit_force_d_time", e.force_d_time),
        ("bit_torque_d_force", e.torque_d_force),
        ("bit_torque_d_speed", e.torque_d_speed),
        ("bit_reference_time", e.reference_time),
        ("bit_reference_position", e.reference_position),
        ("bit_reference_velocity", e.reference_velocity),
        ("bit_reference_speed", e.reference_speed),
    ]
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            top_position: 0.0,
            top_velocity: 0.0,
            top_angle: 0.0,
            top_speed: 0.0,
            bit_force: 0.0,
            bit_torque: 0.0,
            mud_flow_rate: 0.022,
            bit_drive_torque: 0.0,
            bit_linearisation: LoadExpansion::default(),
        }
    }
}

impl Inputs {
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        [
            ("top_position", self.top_position),
            ("top_velocity", self.top_velocity),
            ("top_angle", self.top_angle),
            ("top_speed", self.top_speed),
            ("bit_force", self.bit_force),
            ("bit_torque", self.bit_torque),
            ("mud_flow_rate", self.mud_flow_rate),
            ("bit_drive_torque", self.bit_drive_torque),
        ]
        .into_iter()
        .chain(bit_expansion_fields(&self.bit_linearisation))
        .find(|(_, v)| !v.is_finite())
    }
}

/// One body's lateral motion and contact.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BodyOutput {
    /// Lateral position of the centre, x to the right looking downhole, y to the high side [m].
    pub x: f64,
    pub y: f64,
    /// Distance of the centre from the hole axis [m] (eq 5.15).
    pub radial_offset: f64,
    /// atan2(y, x) [rad] (eq 5.16); the low side of a deviated hole is −π/2.
    pub whirl_angle: f64,
    /// d/dt of the whirl angle [rad/s]; negative against a positive spin is backward whirl.
    pub whirl_speed: f64,
    /// Spin about the body axis, clockwise from above + [rad/s].
    pub spin_speed: f64,
    /// Wall normal force [N].
    pub contact_force: f64,
    pub in_contact: bool,
    /// The tangential friction is sliding (forward whirl or skidding); false while it holds
    /// the contact point (rolling without slip, backward whirl) or out of contact.
    pub sliding: bool,
}

/// Loads in one joint.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct JointOutput {
    /// Magnitude of the bending moment [N·m].
    pub bending_moment: f64,
    /// Axial force, positive in compression [N].
    pub axial_force: f64,
    /// Torque carried, the springs' (the motor's at its bearing) [N·m].
    pub torque: f64,
    /// At the outer fibre of the weaker half: M c / I, axial (tension +), T c / J, von Mises
    /// [Pa].
    pub bending_stress: f64,
    pub axial_stress: f64,
    pub torsional_stress: f64,
    pub von_mises_stress: f64,
    /// Miner's sum of the rotating bending stress so far (worst of four fibres) [-].
    pub fatigue_damage: f64,
}

/// A named point behind the bit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ProbeOutput {
    /// Index of the body it reads (0 = bit).
    pub body: usize,
    pub x: f64,
    pub y: f64,
    pub radial_offset: f64,
    pub whirl_speed: f64,
    pub contact_force: f64,
}

/// A virtual downhole sensor's readings ([`crate::sensor`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorOutput {
    pub placement: crate::sensor::Placement,
    /// Specific force a − g in the turning collar's frame: axial (downhole +), lateral (the
    /// radial axis x), tangential (y) [m/s²].
    pub acceleration_axial: f64,
    pub acceleration_lateral: f64,
    pub acceleration_tangential: f64,
    /// Spin of the collar [rad/s].
    pub speed: f64,
    /// Bending moment of the nearest joint [N·m].
    pub bending_moment: f64,
    /// Whirl speed of the body it sits on [rad/s].
    pub whirl_speed: f64,
}

/// Everything the unit outputs.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// Axial force in the top connection, positive in compression [N].
    pub top_force: f64,
    /// Torque the BHA exerts on the string, positive resisting positive rotation [N·m].
    pub top_torque: f64,
    /// Bit axial displacement from its start, downhole + [m].
    pub bit_position: f64,
    /// [m/s]
    pub bit_velocity: f64,
    /// Bit angle, unbounded [rad].
    pub bit_angle: f64,
    /// [rad/s]
    pub bit_speed: f64,
    /// The time the bit's motion belongs to [s]: a master that steps this unit before the
    /// bit–rock unit hands the bit–rock unit motion from the end of the step.
    pub bit_motion_time: f64,
    /// Torque the motor gives the bit [N·m].
    pub motor_torque: f64,
    /// Speed of the bit relative to the housing [rad/s].
    pub motor_speed: f64,
    /// The largest Miner's sum of any joint so far, and that joint's index (as a Real, so a
    /// master recording scalars has it).
    pub fatigue_damage_max: f64,
    pub fatigue_worst_joint: f64,
    /// Bodies, bit (0) upward.
    pub bodies: Vec<BodyOutput>,
    /// Joints, joint j between body j and j + 1.
    pub joints: Vec<JointOutput>,
    pub probes: Vec<ProbeOutput>,
    pub sensors: Vec<SensorOutput>,
}
