//! Wellbore stick-slip friction: the coefficients and the arrangement of the thesis's §4.2
//! element (`stick_slip`, the one the BHA's contacts use) on a segment's wall contact.
//!
//! Two arrangements: `Separate` (the thesis: an axial element with its own coefficients and a
//! tangential one whose force × r_o is the friction torque) and `Combined` (one element in the
//! plane of the wall, opposing the resultant sliding velocity of the contact point, so rotation
//! takes away axial drag, as modern torque-and-drag practice has it).

use serde::{Deserialize, Serialize};

pub use stick_slip::FrictionParams;

use crate::error::{non_negative, ConfigError};

/// How axial and rotational friction are coupled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrictionMode {
    /// independent axial and rotating elements, each with its own coefficients (thesis)
    #[serde(alias = "separate")]
    Separate,
    /// one element opposing the resultant contact-point velocity, with `FrictionConfig::combined`
    #[serde(alias = "combined")]
    Combined,
}

/// A static/kinetic coefficient pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coefficients {
    /// μ_s [-]
    pub static_coefficient: f64,
    /// μ_k [-]
    pub kinetic_coefficient: f64,
}

impl Coefficients {
    pub const fn new(static_coefficient: f64, kinetic_coefficient: f64) -> Self {
        Coefficients {
            static_coefficient,
            kinetic_coefficient,
        }
    }
}

/// Friction options (Appx C "Friction constant", §4.6.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionConfig {
    pub mode: FrictionMode,
    /// axial pair in `Separate` mode (§4.6.2: 0.40 / 0.35)
    pub axial: Coefficients,
    /// rotating pair in `Separate` mode (§4.6.2: 0.25 / 0.20)
    pub rotating: Coefficients,
    /// the single pair in `Combined` mode (default: the rotating pair)
    pub combined: Coefficients,
    /// stick spring stiffness K [N/m] (Appx C 1e7)
    pub stick_stiffness: f64,
    /// stick damper C [N·s/m] (Appx C 1e5)
    pub stick_damping: f64,
    /// stick band v_threshold [m/s] (Appx C 5e-4)
    #[serde(deserialize_with = "quantity::de::speed")]
    pub stick_velocity: f64,
    /// apply friction in vertical segments too (the thesis neglects it there)
    pub vertical_section_friction: bool,
    /// a segment counts as vertical when the inclination at both its ends is below this [rad]
    #[serde(deserialize_with = "quantity::de::angle")]
    pub vertical_inclination_limit: f64,
}

impl Default for FrictionConfig {
    fn default() -> Self {
        FrictionConfig {
            mode: FrictionMode::Separate,
            axial: Coefficients::new(0.40, 0.35),
            rotating: Coefficients::new(0.25, 0.20),
            combined: Coefficients::new(0.25, 0.20),
            stick_stiffness: 1e7,
            stick_damping: 1e5,
            stick_velocity: 5e-4,
            vertical_section_friction: false,
            vertical_inclination_limit: 1f64.to_radians(),
        }
    }
}

impl FrictionConfig {
    /// The coefficients' and the stick element's ranges are the parameter table's; here what
    /// they are against each other.
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        for (field, c) in [
            ("friction.axial", self.axial),
            ("friction.rotating", self.rotating),
            ("friction.combined", self.combined),
        ] {
            if c.kinetic_coefficient > c.static_coefficient {
                return Err(ConfigError::Field {
                    field,
                    value: c.kinetic_coefficient,
                    why: "kinetic coefficient must not exceed the static one",
                });
            }
        }
        non_negative(
            "friction.vertical_inclination_limit",
            self.vertical_inclination_limit,
        )?;
        Ok(())
    }
}

impl FrictionConfig {
    /// The wall element (`stick_slip`, the BHA's too) with the coefficient pair `c`.
    pub fn element(&self, c: Coefficients) -> FrictionParams {
        FrictionParams {
            static_coefficient: c.static_coefficient,
            kinetic_coefficient: c.kinetic_coefficient,
            stick_stiffness: self.stick_stiffness,
            stick_damping: self.stick_damping,
            stick_velocity: self.stick_velocity,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stick_slip::{friction_force, FrictionState};

    #[test]
    fn combined_element_opposes_the_resultant_velocity() {
        let friction = FrictionConfig::default();
        let p = friction.element(Coefficients::new(0.25, 0.25));
        let f = friction_force(
            &p,
            &mut FrictionState::default(),
            1000.0,
            [0.003, 0.4],
            2,
            1e-4,
        );
        assert!((f[0].hypot(f[1]) - 250.0).abs() < 1e-9);
        // nearly all of it is tangential: rotation takes away axial drag
        assert!(f[0] < 0.0 && -f[0] < 250.0 * 0.003 / 0.4 * 1.0001);
    }
}
