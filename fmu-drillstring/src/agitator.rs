//! Axial excitation source (agitator, thesis §4.7–4.8, §5.5.1.1): a sinusoidal axial force
//! A·sin φ on the segment a given distance behind the bit. Its angular frequency is fixed or
//! follows the flow rate (lab data Fig 4.42: frequency rises with flow, 20 Hz at 70 gpm); the
//! phase φ integrates the frequency so a changing flow does not make the force jump.

use serde::{Deserialize, Serialize};

use crate::error::{non_negative, ConfigError};

/// The agitator tool.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgitatorConfig {
    pub enabled: bool,
    /// force amplitude A [N] (§4.8: 200 kN)
    #[serde(deserialize_with = "quantity::de::force")]
    pub amplitude: f64,
    /// angular frequency [rad/s] (§4.8: 125 rad/s), used when `frequency_from_flow` is empty
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub frequency: f64,
    /// piecewise-linear table of (flow rate [m³/s], angular frequency [rad/s]), flow rates
    /// increasing, held constant outside; when not empty it sets the frequency (Fig 4.42)
    pub frequency_from_flow: Vec<(f64, f64)>,
    /// distance from the bit up to the tool [m] (§4.8: 650 m)
    #[serde(deserialize_with = "quantity::de::length")]
    pub distance_behind_bit: f64,
}

impl Default for AgitatorConfig {
    fn default() -> Self {
        AgitatorConfig {
            enabled: false,
            amplitude: 200e3,
            frequency: 125.0,
            frequency_from_flow: Vec::new(),
            distance_behind_bit: 650.0,
        }
    }
}

impl AgitatorConfig {
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        // amplitude, frequency and distance: the parameter table's ranges.
        for (i, &(q, w)) in self.frequency_from_flow.iter().enumerate() {
            non_negative("agitator.frequency_from_flow (flow rate)", q)?;
            non_negative("agitator.frequency_from_flow (angular frequency)", w)?;
            if i > 0 && q <= self.frequency_from_flow[i - 1].0 {
                return Err(ConfigError::Field {
                    field: "agitator.frequency_from_flow (flow rate)",
                    value: q,
                    why: "flow rates must increase",
                });
            }
        }
        Ok(())
    }

    /// Angular frequency [rad/s] at flow rate `q` [m³/s].
    pub fn angular_frequency(&self, q: f64) -> f64 {
        if self.frequency_from_flow.is_empty() {
            self.frequency
        } else {
            interpolate(&self.frequency_from_flow, q)
        }
    }
}

fn interpolate(table: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = match (table.first(), table.last()) {
        (Some(f), Some(l)) => (*f, *l),
        _ => return 0.0,
    };
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    for w in table.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x <= x1 {
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        }
    }
    last.1
}

/// The running tool: its phase.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct AgitatorState {
    /// φ [rad]
    pub phase: f64,
}

impl AgitatorState {
    /// Force now [N], downhole positive.
    #[inline]
    pub fn force(&self, config: &AgitatorConfig) -> f64 {
        if config.enabled {
            config.amplitude * self.phase.sin()
        } else {
            0.0
        }
    }

    /// Advances the phase by `h` at flow rate `q`.
    #[inline]
    pub fn advance(&mut self, config: &AgitatorConfig, q: f64, h: f64) {
        // keep φ bounded so long runs lose no precision in sin
        self.phase =
            (self.phase + config.angular_frequency(q) * h).rem_euclid(std::f64::consts::TAU);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_follows_the_flow_table() {
        // Fig 4.42 shape: 20 Hz at 70 gpm (0.004416 m³/s)
        let c = AgitatorConfig {
            frequency_from_flow: vec![
                (0.002, 2.0 * std::f64::consts::PI * 10.0),
                (0.004416, 2.0 * std::f64::consts::PI * 20.0),
            ],
            ..AgitatorConfig::default()
        };
        assert!((c.angular_frequency(0.004416) - 125.66).abs() < 0.01);
        assert!((c.angular_frequency(0.003208) - 2.0 * std::f64::consts::PI * 15.0).abs() < 1e-9);
        assert!((c.angular_frequency(1.0) - 125.66).abs() < 0.01);
        assert!(c.validate().is_ok());
    }
}
