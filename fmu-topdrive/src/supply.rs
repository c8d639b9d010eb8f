//! Motor supply: direct-on-line at the fixed grid of the thesis, or a variable-frequency drive
//! (scalar V/f with slip regulation) whose frequency a PI speed controller sets.
//!
//! Both produce balanced phase voltages V_k = V̂ sin(θ_e − k·2π/3), k = 0, 1, 2, with phase peak
//! V̂ = √2·V/√3 for a line-to-line RMS voltage V, turned into α-β by the power-invariant Clarke
//! transform (thesis eq 3.1–3.2, corrected: docs/MODEL.md §2.1). The motor's electrical dynamics
//! stay in the loop: the drive sets voltage and frequency, never the torque directly.

use serde::{Deserialize, Serialize};

use crate::motor::MotorParams;

fmi2::enumeration! {
    /// How the motor is fed (the FMU's `drive_mode`, an FMI enumeration: the discriminants are
    /// the item values, the names the scenario's words).
    #[derive(Default)]
    pub enum DriveMode: "DriveMode", "How the motor is fed" {
        /// Fixed rated voltage and frequency from t = 0 (the thesis's run-up, Figs 3.15–3.20).
        #[default]
        DirectOnLine = 0 => "direct_on_line",
            "Direct-on-line at the rated grid voltage and frequency (the thesis)",
        /// V/f drive; the PI speed controller tracks the quill speed setpoint.
        #[serde(alias = "vfd")]
        VariableFrequency = 1 => "variable_frequency",
            "V/f drive whose PI speed controller tracks speed_setpoint",
    }
}

/// Data of the variable-frequency drive and its speed controller (docs/MODEL.md §2.2; the thesis
/// has none, values are what a drive of this 500 hp motor would be set to, see each field).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VfdParams {
    /// Stator frequency at which the rated voltage is reached [rad/s]; above it the voltage is
    /// held (field weakening).
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub base_frequency: f64,
    /// Low-frequency voltage boost [V line-to-line RMS], covering the stator resistance drop.
    /// Default 2 % of 2300 V ≈ R_s × rated current.
    pub boost_voltage: f64,
    /// Proportional gain of the speed controller, motor side [N·m·s/rad]. Default J_m × 20 rad/s.
    pub speed_gain: f64,
    /// Integral time of the speed controller [s].
    #[serde(deserialize_with = "quantity::de::time")]
    pub speed_integral_time: f64,
    /// Motor torque limit [N·m]; default 1.5 × rated torque of the 500 hp motor (≈ 2000 N·m).
    #[serde(deserialize_with = "quantity::de::torque")]
    pub torque_limit: f64,
    /// Stator current limit, phase RMS [A]; default ≈ 1.5 × rated current (116 A).
    pub current_limit: f64,
    /// Time constant of the current measurement filter used by the current limit [s].
    #[serde(deserialize_with = "quantity::de::time")]
    pub current_filter_time: f64,
    /// Largest commanded slip frequency, electrical [rad/s]; kept below breakdown
    /// (≈ 29 rad/s for the default motor) so the drive never stalls the motor.
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub slip_limit: f64,
}

impl Default for VfdParams {
    fn default() -> Self {
        VfdParams {
            base_frequency: 377.0,
            boost_voltage: 46.0,
            speed_gain: 220.0,
            speed_integral_time: 0.25,
            torque_limit: 3000.0,
            current_limit: 175.0,
            current_filter_time: 0.005,
            slip_limit: 20.0,
        }
    }
}

impl VfdParams {}

/// Balanced phase voltages [V] for a line-to-line RMS voltage and electrical angle θ_e
/// (thesis eq 3.1 with the amplitude restored: docs/MODEL.md §2.1).
pub fn phase_voltages(line_voltage_rms: f64, electrical_angle: f64) -> [f64; 3] {
    let peak = 2.0_f64.sqrt() * line_voltage_rms / 3.0_f64.sqrt();
    // sin(θ ∓ 2π/3) = −½ sin θ ∓ (√3/2) cos θ: one sin_cos instead of three sines (hot path).
    let (sin, cos) = electrical_angle.sin_cos();
    let half_sqrt3 = 0.5 * 3.0_f64.sqrt();
    [
        peak * sin,
        peak * (-0.5 * sin - half_sqrt3 * cos),
        peak * (-0.5 * sin + half_sqrt3 * cos),
    ]
}

/// Power-invariant Clarke transform (thesis eq 3.2, corrected: docs/MODEL.md §2.1).
pub fn clarke(phase: [f64; 3]) -> (f64, f64) {
    let k = (2.0_f64 / 3.0).sqrt();
    let half_sqrt3 = 0.5 * 3.0_f64.sqrt();
    (
        k * (phase[0] - 0.5 * phase[1] - 0.5 * phase[2]),
        k * half_sqrt3 * (phase[1] - phase[2]),
    )
}

/// What the drive applies during one evaluation of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveOutput {
    /// Stator electrical frequency [rad/s] (dθ_e/dt).
    pub stator_frequency: f64,
    /// Line-to-line RMS voltage [V].
    pub line_voltage: f64,
    /// Torque the speed controller asks for, after limits [N·m] (0 for direct-on-line).
    pub torque_demand: f64,
    /// Rate of the speed controller's integrator [N·m/s].
    pub integrator_rate: f64,
}

/// Direct-on-line: rated voltage at the rated frequency.
pub fn direct_on_line(motor: &MotorParams) -> DriveOutput {
    DriveOutput {
        stator_frequency: motor.rated_frequency,
        line_voltage: motor.rated_voltage,
        torque_demand: 0.0,
        integrator_rate: 0.0,
    }
}

/// Measured quantities the V/f drive uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveFeedback {
    /// Motor speed setpoint [rad/s] (quill setpoint × gear ratio).
    pub speed_setpoint: f64,
    /// Mechanical rotor speed [rad/s].
    pub rotor_speed: f64,
    /// Speed controller integrator state [N·m].
    pub integrator: f64,
    /// Rotor flux magnitude |λ_r| [Wb] (an ideal flux observer).
    pub rotor_flux: f64,
    /// Filtered stator current, phase RMS [A].
    pub current: f64,
    /// Torque added to the PI output before the limits [N·m] (soft_torque's inertia
    /// compensation, docs/MODEL.md §2.7; 0 otherwise).
    pub torque_feedforward: f64,
}

/// V/f drive with slip regulation: the PI speed controller asks for a torque; the torque limit
/// (folded back when the current exceeds its limit) bounds it; the steady-state rotor relation
/// T = p λ_r² ω_sl / R_r turns it into a slip frequency added to the rotor's electrical speed;
/// the voltage follows the frequency (V/f with boost, held above base frequency).
pub fn variable_frequency(vfd: &VfdParams, motor: &MotorParams, fb: &DriveFeedback) -> DriveOutput {
    let p = f64::from(motor.pole_pairs);
    let error = fb.speed_setpoint - fb.rotor_speed;
    let current_fold_back = if fb.current > vfd.current_limit {
        vfd.current_limit / fb.current
    } else {
        1.0
    };
    let limit = vfd.torque_limit * current_fold_back;
    let unlimited = vfd.speed_gain * error + fb.integrator + fb.torque_feedforward;
    // max/min, not clamp: no panic on a degenerate bound (a forged state's, issue 22).
    let torque_demand = unlimited.max(-limit).min(limit);
    // Conditional integration (anti-windup): stop integrating while the output is saturated
    // and the error would push it further into saturation.
    let saturated = (unlimited > limit && error > 0.0) || (unlimited < -limit && error < 0.0);
    let integrator_rate = if saturated {
        0.0
    } else {
        vfd.speed_gain * error / vfd.speed_integral_time
    };
    // Floor on the flux: at start-up λ_r = 0 and the slip limit takes over.
    let flux = fb.rotor_flux.max(0.05 * motor.rated_rotor_flux());
    let slip_frequency = (torque_demand * motor.rotor_resistance / (p * flux * flux))
        .max(-vfd.slip_limit)
        .min(vfd.slip_limit);
    let stator_frequency = p * fb.rotor_speed + slip_frequency;
    let line_voltage = (vfd.boost_voltage
        + (motor.rated_voltage - vfd.boost_voltage) * stator_frequency.abs() / vfd.base_frequency)
        .min(motor.rated_voltage);
    DriveOutput {
        stator_frequency,
        line_voltage,
        torque_demand,
        integrator_rate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_voltages_are_the_shifted_sines() {
        let shift = 2.0 * std::f64::consts::PI / 3.0;
        let peak = 2.0_f64.sqrt() * 2300.0 / 3.0_f64.sqrt();
        for k in 0..12 {
            let angle = 0.3 + k as f64 * 0.5;
            let v = phase_voltages(2300.0, angle);
            assert!((v[0] - peak * angle.sin()).abs() < 1e-9);
            assert!((v[1] - peak * (angle - shift).sin()).abs() < 1e-9);
            assert!((v[2] - peak * (angle + shift).sin()).abs() < 1e-9);
        }
    }

    #[test]
    fn clarke_of_balanced_supply_has_line_voltage_amplitude() {
        for k in 0..12 {
            let angle = 0.3 + k as f64 * 0.5;
            let (a, b) = clarke(phase_voltages(2300.0, angle));
            assert!(((a * a + b * b).sqrt() - 2300.0).abs() < 1e-9);
            // Positive sequence: the vector is (sin θ, −cos θ)·V, i.e. at θ − π/2.
            assert!((a - 2300.0 * angle.sin()).abs() < 1e-9);
            assert!((b + 2300.0 * angle.cos()).abs() < 1e-9);
        }
    }

    #[test]
    fn vfd_saturates_at_torque_limit_and_holds_integrator() {
        let vfd = VfdParams::default();
        let motor = MotorParams::default();
        let fb = DriveFeedback {
            speed_setpoint: 200.0,
            rotor_speed: 0.0,
            integrator: 0.0,
            rotor_flux: 6.0,
            current: 0.0,
            torque_feedforward: 0.0,
        };
        let out = variable_frequency(&vfd, &motor, &fb);
        assert_eq!(out.torque_demand, vfd.torque_limit);
        assert_eq!(out.integrator_rate, 0.0);
        let folded = variable_frequency(
            &vfd,
            &motor,
            &DriveFeedback {
                current: 2.0 * vfd.current_limit,
                ..fb
            },
        );
        assert!((folded.torque_demand - 0.5 * vfd.torque_limit).abs() < 1e-9);
    }
}
