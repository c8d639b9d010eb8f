//! Gearbox between the motor and the quill (thesis §3.3, Appx C `gear_ratio = 188.4/desire_speed`).
//!
//! Ideal and rigid: quill speed = motor speed / n, string torque reflected to the motor as T/n,
//! the quill-side inertia reflected as J/n².

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GearboxParams {
    /// Reduction ratio n = motor speed / quill speed [-].
    pub ratio: f64,
    /// Inertia of the quill, output shaft and main gear, quill side [kg·m²]. The thesis lumps
    /// everything into J_m, so the default is 0.
    pub quill_inertia: f64,
}

/// The thesis's desired top-drive speed [rad/s] (Appx C `desire_speed`).
pub const THESIS_DESIRED_QUILL_SPEED: f64 = 5.2;

impl Default for GearboxParams {
    fn default() -> Self {
        GearboxParams {
            ratio: GearboxParams::ratio_for(THESIS_DESIRED_QUILL_SPEED),
            quill_inertia: 0.0,
        }
    }
}

impl GearboxParams {
    /// The thesis's rule: the ratio that puts the quill at `quill_speed` [rad/s] when the
    /// motor runs near synchronous speed (188.4 rad/s ≈ 1800 rpm).
    pub fn ratio_for(quill_speed: f64) -> f64 {
        188.4 / quill_speed
    }

    /// Total inertia seen at the motor shaft [kg·m²].
    pub fn inertia_at_motor(&self, motor_inertia: f64) -> f64 {
        motor_inertia + self.quill_inertia / (self.ratio * self.ratio)
    }

    /// Quill-side torque [N·m] seen at the motor shaft.
    pub fn torque_at_motor(&self, quill_torque: f64) -> f64 {
        quill_torque / self.ratio
    }

    /// Motor-side speed or angle seen at the quill.
    pub fn to_quill(&self, motor_side: f64) -> f64 {
        motor_side / self.ratio
    }
}
