//! The values that cross the unit's boundary: port inputs and everything it shows.

use serde::{Deserialize, Serialize};

/// Values set from outside before a step (the port inputs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Inputs {
    /// quill displacement from its initial position, downhole + [m]
    pub top_position: f64,
    /// [m/s]
    pub top_velocity: f64,
    /// quill rotation, clockwise from above + [rad]
    pub top_angle: f64,
    /// [rad/s]
    pub top_speed: f64,
    /// force of the BHA link on the last segment, positive in compression [N]
    pub bottom_force: f64,
    /// torque of the BHA link, positive when it resists positive rotation [N·m]
    pub bottom_torque: f64,
    /// mud flow rate, down the pipe and up the annulus [m³/s]
    pub mud_flow_rate: f64,
    /// the unit below's expansion of `bottom_force` and `bottom_torque` in the bottom's motion
    /// (docs/PORTS.md §6.1; all 0: not offered)
    pub bottom_linearisation: LoadExpansion,
}

/// A contact's loads expanded about the instant they were computed for (docs/PORTS.md §6.1),
/// from a bit–rock unit that publishes it when the string sits on the bit:
///
///   F(t) = max(0, F + F_x (x − x_r) + F_v (v − v_r) + F_t (t − t_r)),
///   T(t) = T + T_F (F(t) − F) + T_ω (ω − ω_r), and 0 where F(t) = 0,
///
/// with x, v, ω the last segment's motion. The string takes F_x, F_v and T_ω implicitly with
/// its links, so the stiff rock contact does not ring at a step the contact's period exceeds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadExpansion {
    /// F_x [N/m], F_v [N·s/m], F_t [N/s]
    pub force_d_position: f64,
    pub force_d_velocity: f64,
    pub force_d_time: f64,
    /// T_F [m], T_ω [N·m·s/rad]
    pub torque_d_force: f64,
    pub torque_d_speed: f64,
    /// t_r [s], x_r [m], v_r [m/s], ω_r [rad/s]
    pub reference_time: f64,
    pub reference_position: f64,
    pub reference_velocity: f64,
    pub reference_speed: f64,
}

impl LoadExpansion {
    /// Some derivative is given: the loads follow the motion inside the step.
    pub fn is_active(&self) -> bool {
        self.force_d_position != 0.0
            || self.force_d_velocity != 0.0
            || self.force_d_time != 0.0
            || self.torque_d_speed != 0.0
    }

    /// What a unit that publishes no expansion implies, from its contact's stiffness and
    /// damping stated as parameters (docs/PORTS.md §6.3): about the motion `x`, `v`, `w` at
    /// `time` (the start of the step), the contact moving on at `v`, so the held force is kept
    /// while the motion goes on as it started and only the departure from it changes the force;
    /// the torque in proportion to the force. None while the held force is 0 (off bottom: a
    /// phantom contact would press wherever the motion turned downhole).
    pub fn implied(
        stiffness: f64,
        damping: f64,
        (force, torque): (f64, f64),
        time: f64,
        (x, v, w): (f64, f64, f64),
    ) -> Option<Self> {
        (force > 0.0 && (stiffness > 0.0 || damping > 0.0)).then(|| LoadExpansion {
            force_d_position: stiffness,
            force_d_velocity: damping,
            force_d_time: -stiffness * v,
            torque_d_force: torque / force,
            torque_d_speed: 0.0,
            reference_time: time,
            reference_position: x,
            reference_velocity: v,
            reference_speed: w,
        })
    }
}

/// What the unit shows.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Outputs {
    /// force in the top link, positive in compression (hanging string: negative) [N]
    pub top_force: f64,
    /// torque in the top link, positive when resisting the quill's rotation [N·m]
    pub top_torque: f64,
    /// last segment's displacement from its initial position [m]
    pub bottom_position: f64,
    pub bottom_velocity: f64,
    /// last segment's rotation from its initial angle [rad]
    pub bottom_angle: f64,
    pub bottom_speed: f64,
    /// the time the bottom motion belongs to (docs/PORTS.md §6.2) [s]
    pub bottom_motion_time: f64,
    /// tension at the top, −top_force [N]
    pub hook_load: f64,
    /// torque at the top [N·m]
    pub surface_torque: f64,
    /// agitator force now [N]
    pub agitator_force: f64,
    /// per segment, at its centre: tension (+ in tension) [N]
    pub tension: Vec<f64>,
    /// torque [N·m]
    pub torque: Vec<f64>,
    /// displacement from the initial position [m]
    pub displacement: Vec<f64>,
    /// axial velocity [m/s]
    pub velocity: Vec<f64>,
    /// angular speed [rad/s]
    pub speed: Vec<f64>,
    /// wall normal contact force [N]
    pub normal_force: Vec<f64>,
    /// axial friction force, opposing downhole motion when positive [N]
    pub friction_force: Vec<f64>,
    /// friction torque, opposing positive rotation when positive [N·m]
    pub friction_torque: Vec<f64>,
    /// the contact point is at rest on the wall (every element stuck) or slides
    pub stuck: Vec<bool>,
}
