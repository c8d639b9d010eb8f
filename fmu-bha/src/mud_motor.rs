//! The mud motor between the motor housing and the bit (thesis §5.5: "Motor HS … rotates the
//! drill bit with respect to the rest of the string"; §6.3.5 for the PDM refinement).
//!
//! The joint between the two is a bearing (no torsional spring); the motor gives the torque
//! about the housing axis, +T on the bit and −T on the housing (the reaction goes up the string).
//!
//! The power section's rotor may also nutate (not in the thesis, whose motor is an ideal speed
//! source): in a Moineau motor with n rotor lobes in n + 1 stator lobes the rotor axis sits an
//! eccentricity e off the stator axis and, relative to the housing, orbits n times as fast as
//! the rotor turns, the other way. The rotor's mass is part of the solid housing already; what
//! the housing feels in addition is the reaction to the centripetal force that keeps the rotor
//! on that orbit: m e θ̇², pointing at the rotor, with θ̇ the orbit rate in the inertial frame.
//! It is the motor's own lateral excitation, at n × motor speed.

use serde::{Deserialize, Serialize};

/// How the motor turns the bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotorMode {
    /// No motor: the bit joint is an ordinary torsional joint.
    #[serde(alias = "none")]
    None,
    /// The thesis: a constant relative speed, enforced by a stiff torsional spring-damper whose
    /// reference angle advances at `speed` (a flow source made causal).
    #[serde(alias = "constant_speed")]
    ConstantSpeed,
    /// Positive-displacement motor: no-load speed proportional to the mud flow, dropping
    /// linearly with torque (leakage past the rotor/stator seal grows with differential
    /// pressure, which is proportional to torque); torque capped at the stall torque.
    #[serde(alias = "positive_displacement")]
    Pdm,
}

/// Mud motor parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MudMotorConfig {
    pub mode: MotorMode,
    /// Constant relative speed bit − housing [rad/s] (thesis 13.7).
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub speed: f64,
    /// PDM no-load speed per unit flow [rad/s per m³/s]. Default 13.7 / 0.022: the thesis's
    /// speed at the Appx C mean flow.
    pub speed_per_flow: f64,
    /// PDM torque per unit speed below no-load [N·m·s/rad]: stall torque = this × no-load
    /// speed (730 → 10 kN·m at 13.7 rad/s, a 4¾–6¾" motor).
    pub torque_per_speed: f64,
    /// Power-section rotor mass [kg]; 0 (the default, the thesis) leaves out the nutation.
    #[serde(deserialize_with = "quantity::de::mass")]
    pub rotor_mass: f64,
    /// Offset of the rotor axis from the stator axis [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub rotor_eccentricity: f64,
    /// Rotor lobes n (the stator has n + 1).
    pub rotor_lobes: u32,
    /// Length of the housing, from its top, that holds the power section [m]: the housing
    /// bodies whose centres lie in it share the nutation force.
    #[serde(deserialize_with = "quantity::de::length")]
    pub power_section_length: f64,
    /// Bent housing: the bend [rad] (0: straight, the thesis), its distance above the bit
    /// face [m] (the joint nearest it, inside the housing), and the toolface [rad]: the side
    /// the bit points to, clockwise looking downhole from the high side, at the start. The
    /// bend turns with the housing; sliding (no string rotation) it stays at the toolface.
    #[serde(deserialize_with = "quantity::de::angle")]
    pub bend_angle: f64,
    #[serde(deserialize_with = "quantity::de::length")]
    pub bend_position: f64,
    #[serde(deserialize_with = "quantity::de::angle")]
    pub toolface: f64,
}

impl Default for MudMotorConfig {
    fn default() -> Self {
        MudMotorConfig {
            mode: MotorMode::ConstantSpeed,
            speed: 13.7,
            speed_per_flow: 13.7 / 0.022,
            torque_per_speed: 730.0,
            rotor_mass: 0.0,
            rotor_eccentricity: 0.0,
            rotor_lobes: 1,
            power_section_length: 0.0,
            bend_angle: 0.0,
            bend_position: 0.0,
            toolface: 0.0,
        }
    }
}

/// The joint that carries the bend: the joint nearest `bend_position` above the bit face among
/// those inside the motor housing (components[1]) and at its top, not the bit's bearing;
/// `None` without a bend. Joint j is at the top of body j.
pub fn bend_joint(config: &crate::Config) -> Option<usize> {
    let motor = &config.mud_motor;
    if motor.bend_angle == 0.0 || config.components.len() < 2 {
        return None;
    }
    let (bit, housing) = (&config.components[0], &config.components[1]);
    let dz = housing.length / housing.bodies as f64;
    // Joint bit.bodies + k − 1 is k housing bodies up: bit.length + k dz above the face.
    (1..=housing.bodies)
        .map(|k| (bit.bodies + k - 1, bit.length + k as f64 * dz))
        .min_by(|a, b| {
            (a.1 - motor.bend_position)
                .abs()
                .total_cmp(&(b.1 - motor.bend_position).abs())
        })
        .map(|(j, _)| j)
}

/// The rest rotation of the lower body relative to the upper at the bend: the lower body's
/// axis (downhole) turned by `bend_angle` towards the toolface side, u = (sin tf, cos tf, 0)
/// in the housing frame (x right looking downhole, y the high side at the start).
pub fn bend_rotation(motor: &MudMotorConfig) -> crate::math::Quat {
    let (s, c) = (libm::sin(motor.toolface), libm::cos(motor.toolface));
    // e_z turned about e_z × u = (−u_y, u_x, 0) goes to e_z cos β + u sin β.
    crate::math::Quat::from_rotation_vector([-c * motor.bend_angle, s * motor.bend_angle, 0.0])
}

/// The motor's own state.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct MudMotorState {
    /// Reference relative angle of the constant-speed mode [rad].
    pub reference_angle: f64,
}

/// Torque the motor puts on the bit (positive drives the bit clockwise from above) for relative
/// angle and speed bit − housing. `stiffness`/`damping` are the constant-speed spring; `h`
/// advances the reference angle (0 evaluates without changing the state).
#[inline]
pub fn motor_torque(
    cfg: &MudMotorConfig,
    state: &mut MudMotorState,
    (relative_angle, relative_speed): (f64, f64),
    flow: f64,
    (stiffness, damping): (f64, f64),
    h: f64,
) -> f64 {
    match cfg.mode {
        MotorMode::None => 0.0,
        MotorMode::ConstantSpeed => {
            state.reference_angle += h * cfg.speed;
            stiffness * (state.reference_angle - relative_angle)
                + damping * (cfg.speed - relative_speed)
        }
        MotorMode::Pdm => {
            let no_load = cfg.speed_per_flow * flow.max(0.0);
            let stall = cfg.torque_per_speed * no_load;
            // max/min, not clamp: no panic on a degenerate bound (a forged state's, issue 22).
            (cfg.torque_per_speed * (no_load - relative_speed))
                .max(-stall)
                .min(stall)
        }
    }
}

/// The inertial rate of the rotor's orbit [rad/s]: the housing's spin less n times the motor
/// speed (bit − housing), backward for a turning motor.
#[inline]
pub fn orbit_rate(cfg: &MudMotorConfig, relative_speed: f64, spin_speed: f64) -> f64 {
    spin_speed - f64::from(cfg.rotor_lobes) * relative_speed
}

/// The nutation force on one of `bodies` power-section bodies, in that body's frame (lateral:
/// z = 0). `relative_angle`/`relative_speed`: bit − this body, i.e. the rotor − the stator;
/// `spin_speed`: the body's own spin, so the orbit rate is the inertial one. Speed changes are
/// slow against the orbit (a tangential m e θ̈ term is left out: ~1 N per rad/s² here).
#[inline]
pub fn nutation_force(
    cfg: &MudMotorConfig,
    (relative_angle, relative_speed): (f64, f64),
    spin_speed: f64,
    bodies: usize,
) -> [f64; 3] {
    let orbit_angle = -f64::from(cfg.rotor_lobes) * relative_angle;
    let orbit_rate = orbit_rate(cfg, relative_speed, spin_speed);
    let f = cfg.rotor_mass * cfg.rotor_eccentricity * orbit_rate * orbit_rate / bodies as f64;
    [f * libm::cos(orbit_angle), f * libm::sin(orbit_angle), 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pdm_speed_follows_flow_and_drops_with_torque() {
        let cfg = MudMotorConfig {
            mode: MotorMode::Pdm,
            ..Default::default()
        };
        let mut s = MudMotorState::default();
        // No load at the default flow: the thesis's 13.7 rad/s.
        assert!(motor_torque(&cfg, &mut s, (0.0, 13.7), 0.022, (0.0, 0.0), 0.0).abs() < 1e-9);
        // Steady speed under 3 kN·m: 13.7 − 3000/730.
        let w = 13.7 - 3000.0 / 730.0;
        assert!(
            (motor_torque(&cfg, &mut s, (0.0, w), 0.022, (0.0, 0.0), 0.0) - 3000.0).abs() < 1e-6
        );
        // Half the flow, half the no-load speed.
        assert!(motor_torque(&cfg, &mut s, (0.0, 6.85), 0.011, (0.0, 0.0), 0.0).abs() < 1e-9);
        // Stalled: capped at the stall torque.
        assert!(
            (motor_torque(&cfg, &mut s, (0.0, -5.0), 0.022, (0.0, 0.0), 0.0) - 730.0 * 13.7).abs()
                < 1e-6
        );
    }
}
