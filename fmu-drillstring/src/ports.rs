//! The values that cross the unit's boundary: port inputs and everything it shows.

use fmi2::port::LoadExpansion;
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
