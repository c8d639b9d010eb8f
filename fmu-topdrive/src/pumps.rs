//! Mud pumps: Q(t) = Q_m + Q_a sin(q t) while on (Appx C "Mud flow rate"; the pulsation is the
//! triplex pumps' flow ripple).

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PumpParams {
    /// Mean flow rate Q_m [m³/s].
    #[serde(deserialize_with = "quantity::de::flow_rate")]
    pub mean_flow_rate: f64,
    /// Pulsation amplitude Q_a [m³/s].
    #[serde(deserialize_with = "quantity::de::flow_rate")]
    pub pulsation_amplitude: f64,
    /// Pulsation frequency q [rad/s].
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub pulsation_frequency: f64,
}

impl Default for PumpParams {
    fn default() -> Self {
        PumpParams {
            mean_flow_rate: 0.022,
            pulsation_amplitude: 0.002,
            pulsation_frequency: 25.13,
        }
    }
}

impl PumpParams {
    /// Flow rate into the string at time `t` [m³/s].
    pub fn flow_rate(&self, pumps_on: bool, t: f64) -> f64 {
        if pumps_on {
            self.mean_flow_rate + self.pulsation_amplitude * (self.pulsation_frequency * t).sin()
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flow_rate_follows_thesis_formula() {
        let p = PumpParams::default();
        let t = 0.0625; // q t = 1.570625 ≈ π/2
        assert!((p.flow_rate(true, t) - (0.022 + 0.002 * (25.13 * t).sin())).abs() < 1e-15);
        assert!((p.flow_rate(true, t) - 0.024).abs() < 1e-8);
        assert_eq!(p.flow_rate(false, t), 0.0);
    }
}
