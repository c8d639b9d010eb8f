//! Hoisting: drawworks, cable-and-derrick spring and travelling block (thesis §3.4, Fig 3.21,
//! Table B.1), and the auto-driller that drives the drawworks.
//!
//! Axis positive downhole. The drawworks pays out line at `v_line`; the line position is its
//! integral. The cable-and-derrick spring joins the line to the block:
//! T_c = max(0, T_0 + k (x_b − x_line) + c (v_b − v_line)), a rope that can go slack but never
//! push. The block (swivel, travelling block, top drive, quill) is a mass:
//! M dv_b/dt = M g − T_c − F_q, with F_q the quill force from the string (positive in
//! compression, so a hanging string, F_q < 0, pulls the block down).
//!
//! Hook load is what a weight indicator zeroed with the empty block shows: T_c − M g, filtered.
//! The auto-driller estimates WOB as the drop of hook load below its off-bottom value, tared when
//! the WOB setpoint is switched on (as a driller zeroes the indicator off bottom).

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HoistParams {
    /// Cable-and-derrick spring constant [N/m] (Table B.1).
    pub cable_stiffness: f64,
    /// Cable damping [N·s/m]. The thesis gives none; default ≈ 5 % of critical with the block
    /// mass (2·0.05·√(k M) ≈ 2.6e4), wire rope's internal friction.
    pub cable_damping: f64,
    /// Swivel and travelling block mass [kg] (Table B.1).
    #[serde(deserialize_with = "quantity::de::mass")]
    pub block_mass: f64,
    /// Gravitational acceleration [m/s²].
    #[serde(deserialize_with = "quantity::de::acceleration")]
    pub gravity: f64,
    /// Time constant of the hook-load (weight indicator) filter [s].
    #[serde(deserialize_with = "quantity::de::time")]
    pub hook_load_filter_time: f64,
}

impl Default for HoistParams {
    fn default() -> Self {
        HoistParams {
            cable_stiffness: 9.3e6,
            cable_damping: 2.6e4,
            block_mass: 7031.0,
            gravity: 9.81,
            hook_load_filter_time: 0.2,
        }
    }
}

impl HoistParams {
    /// Cable tension [N], never negative (slack rope).
    pub fn cable_tension(&self, pretension: f64, stretch: f64, stretch_rate: f64) -> f64 {
        (pretension + self.cable_stiffness * stretch + self.cable_damping * stretch_rate).max(0.0)
    }

    /// Block acceleration [m/s², downhole +] from the cable tension and the quill force.
    pub fn block_acceleration(&self, cable_tension: f64, quill_force: f64) -> f64 {
        self.gravity - (cable_tension + quill_force) / self.block_mass
    }
}

fmi2::enumeration! {
    /// What drives the drawworks (the FMU's `hoist_mode`, an FMI enumeration: the discriminants
    /// are the item values, the names the scenario's words).
    #[derive(Default)]
    pub enum HoistMode: "HoistMode", "What drives the drawworks" {
        /// The drawworks follows `block_velocity_setpoint` (tripping, lowering to bottom).
        #[default]
        PrescribedVelocity = 0 => "prescribed_velocity",
            "The drawworks follows block_velocity_setpoint",
        /// Auto-driller holds `wob_setpoint` while it is > 0; otherwise as `PrescribedVelocity`.
        Wob = 1 => "auto_driller_wob", "Auto-driller holding wob_setpoint",
        /// Auto-driller feeds at `rop_setpoint`, limited by `wob_setpoint` when that is > 0
        /// (the lower demand wins, as in a rig's auto-driller).
        Rop = 2 => "auto_driller_rop",
            "Auto-driller feeding at rop_setpoint, limited by wob_setpoint",
    }
}

fmi2::enumeration! {
    /// What the auto-driller is doing (the FMU's output `autodriller_state`, an FMI
    /// enumeration).
    #[derive(Default)]
    pub enum AutoDrillerState: "AutoDrillerState", "What the auto-driller is doing" {
        /// Drawworks follows the prescribed block velocity.
        #[default]
        Manual = 0 => "manual", "The drawworks follows the prescribed block velocity",
        /// WOB loop in control.
        WobControl = 1 => "wob_control", "WOB loop in control",
        /// Feeding at the ROP setpoint.
        RopControl = 2 => "rop_control", "Feeding at the ROP setpoint",
        /// In ROP mode, the WOB limit has taken over.
        WobLimited = 3 => "wob_limited", "ROP mode, the WOB limit has taken over",
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AutoDrillerParams {
    /// Axial stiffness of the string the WOB loop is tuned for [N/m]: 4 km of 4" drill pipe,
    /// E A / L ≈ 1.5e5 N/m. Between the block and the rock the string is what gives.
    pub design_string_stiffness: f64,
    /// WOB response time the loop is tuned for [s]: the proportional gain is
    /// 1 / (design_string_stiffness · wob_response_time) [(m/s)/N], so on the design string a
    /// WOB error decays with this time constant (≈ 7 s, a typical auto-driller response).
    #[serde(deserialize_with = "quantity::de::time")]
    pub wob_response_time: f64,
    /// Integral time of the WOB loop [s]; the integral removes the offset that drilling
    /// (the bit moving away at ROP) would otherwise leave.
    #[serde(deserialize_with = "quantity::de::time")]
    pub wob_integral_time: f64,
    /// Largest feed (lowering or raising) speed the auto-driller commands [m/s].
    #[serde(deserialize_with = "quantity::de::speed")]
    pub max_feed_velocity: f64,
    /// Time the WOB setpoint must have been on before the hook load is tared and the WOB loop
    /// starts [s]. 0: tare at once. Give the string time to settle when it starts unloaded.
    #[serde(deserialize_with = "quantity::de::time")]
    pub tare_delay: f64,
    /// Largest rate [N/s] at which the WOB set-point the loop tracks follows `wob_setpoint`
    /// (a driller's "WOB rate of application"), up and down, from 0 at the tare. 0: no limit,
    /// the loop tracks `wob_setpoint` itself. On a long string the torque the WOB brings on
    /// winds the string up, and the bit lags the quill by the torque's rate over the string's
    /// torsional stiffness; a scenario's `wob_ramp_rate = "tuned"` has the export set it from
    /// that (docs/MODEL.md §2.4, §2.7).
    #[serde(deserialize_with = "quantity::de::force_rate")]
    pub wob_ramp_rate: f64,
}

impl Default for AutoDrillerParams {
    fn default() -> Self {
        AutoDrillerParams {
            design_string_stiffness: 1.5e5,
            wob_response_time: 6.7,
            wob_integral_time: 10.0,
            max_feed_velocity: 0.05,
            tare_delay: 0.0,
            wob_ramp_rate: 0.0,
        }
    }
}

impl AutoDrillerParams {
    /// Proportional gain of the WOB loop [(m/s)/N].
    pub fn wob_gain(&self) -> f64 {
        1.0 / (self.design_string_stiffness * self.wob_response_time)
    }

    /// Rate [N/s] of the tracked WOB set-point `target` toward `setpoint`: the ramp rate
    /// toward it, 0 once there (and 0 without a limit, where the target is the set-point).
    pub fn wob_target_rate(&self, setpoint: f64, target: f64) -> f64 {
        if self.wob_ramp_rate > 0.0 && target != setpoint {
            self.wob_ramp_rate.copysign(setpoint - target)
        } else {
            0.0
        }
    }
}

/// Setpoints and measurements the drawworks command depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedDemand {
    pub block_velocity_setpoint: f64,
    /// The WOB set-point the loop tracks [N]: `wob_setpoint` through the ramp-rate limit.
    pub wob_target: f64,
    /// Its rate [N/s] (what the feed adds to raise the WOB with it on the design string).
    pub wob_target_rate: f64,
    pub rop_setpoint: f64,
    /// WOB estimate from the hook-load drop [N] (meaningful only when `wob_loop_on`).
    pub wob_estimate: f64,
    /// WOB loop integrator [m/s].
    pub integrator: f64,
    /// The WOB setpoint is on and the hook load has been tared.
    pub wob_loop_on: bool,
}

/// Drawworks line speed [m/s, downhole +], the integrator rate and the auto-driller state.
pub fn drawworks_command(
    mode: HoistMode,
    ad: &AutoDrillerParams,
    d: &FeedDemand,
) -> (f64, f64, AutoDrillerState) {
    let vmax = ad.max_feed_velocity;
    let error = d.wob_target - d.wob_estimate;
    // The ramp's own feed fed forward (its rate on the design string): the integrator need
    // not wind up to follow the ramp, so the WOB does not overshoot when the ramp ends.
    let feedforward = d.wob_target_rate / ad.design_string_stiffness;
    let unlimited = ad.wob_gain() * error + d.integrator + feedforward;
    // max/min, not clamp: no panic on a degenerate bound (a forged state's, issue 22).
    let wob_feed = unlimited.max(-vmax).min(vmax);
    let saturated = (unlimited > vmax && error > 0.0) || (unlimited < -vmax && error < 0.0);
    let rate = if saturated {
        0.0
    } else {
        ad.wob_gain() * error / ad.wob_integral_time
    };
    match mode {
        HoistMode::PrescribedVelocity => (d.block_velocity_setpoint, 0.0, AutoDrillerState::Manual),
        HoistMode::Wob if d.wob_loop_on => (wob_feed, rate, AutoDrillerState::WobControl),
        HoistMode::Wob => (d.block_velocity_setpoint, 0.0, AutoDrillerState::Manual),
        HoistMode::Rop => {
            let rop_feed = d.rop_setpoint.max(-vmax).min(vmax);
            if d.wob_loop_on && wob_feed < rop_feed {
                (wob_feed, rate, AutoDrillerState::WobLimited)
            } else {
                // Hold the WOB integrator where it would take over bumplessly.
                (rop_feed, 0.0, AutoDrillerState::RopControl)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rope_never_pushes() {
        let h = HoistParams::default();
        assert_eq!(h.cable_tension(1000.0, -1.0, 0.0), 0.0);
        assert!((h.cable_tension(1000.0, 1e-3, 0.0) - (1000.0 + 9.3e3)).abs() < 1e-9);
    }

    #[test]
    fn rop_mode_hands_over_to_wob_limit() {
        let ad = AutoDrillerParams::default();
        let d = FeedDemand {
            block_velocity_setpoint: 0.0,
            wob_target: 100e3,
            wob_target_rate: 0.0,
            rop_setpoint: 0.01,
            wob_estimate: 200e3,
            integrator: 0.0,
            wob_loop_on: true,
        };
        let (v, _, s) = drawworks_command(HoistMode::Rop, &ad, &d);
        assert_eq!(s, AutoDrillerState::WobLimited);
        assert!((v - (-0.05)).abs() < 1e-12);
        let (v, _, s) = drawworks_command(
            HoistMode::Rop,
            &ad,
            &FeedDemand {
                wob_estimate: 50e3,
                ..d
            },
        );
        assert_eq!((v, s), (0.01, AutoDrillerState::RopControl));
    }
}
