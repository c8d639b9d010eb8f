//! Wellbore stick-slip friction (thesis §4.2, Margolis-type self-contained C-element).
//!
//! While stuck, a stiff spring-damper (asperity deformation) carries the friction force and its
//! deflection integrates the relative velocity. When that force reaches μ_s·F_n the deflection is
//! held (force saturated at μ_s·F_n); once the relative velocity leaves the stick band
//! |v| ≥ v_threshold the element slides with μ_k·F_n opposing the velocity, and it sticks again
//! when |v| < v_threshold, starting from the sliding force so the force is continuous.
//!
//! Two arrangements: `Separate` (the thesis: an axial element with its own coefficients and a
//! tangential one whose force × r_o is the friction torque) and `Combined` (one element in the
//! plane of the wall, opposing the resultant sliding velocity of the contact point, so rotation
//! takes away axial drag, as modern torque-and-drag practice has it).

use serde::{Deserialize, Serialize};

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

/// One stick-slip element acting in up to two directions (axial, tangential).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StickSlip {
    /// stick-spring deflection [m]
    pub deflection: [f64; 2],
    /// sliding (false) or stuck (true)
    pub stuck: bool,
    /// unit direction of the last sliding force, used when the velocity is exactly zero
    slip_direction: [f64; 2],
}

/// Parameters of one element as used in a step.
#[derive(Debug, Clone, Copy)]
pub struct ElementLaw {
    pub coefficients: Coefficients,
    pub stiffness: f64,
    pub damping: f64,
    pub stick_velocity: f64,
}

impl ElementLaw {
    /// The force of the element sliding at `v` [m/s] under `normal` [N]: μ_k·F_n along v (it is
    /// subtracted in Newton's law); 0 without contact or inside the stick band, where the
    /// element holds whatever its spring carries ([`StickSlip::force`]).
    pub fn sliding_force(&self, normal: f64, v: [f64; 2]) -> [f64; 2] {
        let speed = length(v);
        if normal <= 0.0 || speed < self.stick_velocity {
            return [0.0; 2];
        }
        slide(v, speed, self.coefficients.kinetic_coefficient * normal)
    }
}

/// μ_k·F_n along `v`, of length `speed` (> 0); the unit direction first, as the element's
/// slip direction is kept.
#[inline]
fn slide(v: [f64; 2], speed: f64, kinetic: f64) -> [f64; 2] {
    scaled(scaled(v, 1.0 / speed), kinetic)
}

fn length(a: [f64; 2]) -> f64 {
    // sqrt(x² + y²), not hypot: no overflow risk at these magnitudes and several times faster
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}

fn scaled(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}

impl StickSlip {
    /// A new element, stuck with a relaxed spring.
    pub fn new() -> Self {
        StickSlip {
            deflection: [0.0; 2],
            stuck: true,
            slip_direction: [1.0, 0.0],
        }
    }

    /// Friction force [N] (each component opposes the matching velocity component, so it is
    /// subtracted in Newton's law) for normal force `normal` [N] and relative velocity `v` [m/s];
    /// then advances the stick spring over `h` seconds.
    pub fn force(&mut self, law: &ElementLaw, normal: f64, v: [f64; 2], h: f64) -> [f64; 2] {
        if normal <= 0.0 {
            self.deflection = [0.0; 2];
            self.stuck = true;
            return [0.0; 2];
        }
        let speed = length(v);
        let kinetic = law.coefficients.kinetic_coefficient * normal;
        if !self.stuck {
            if speed >= law.stick_velocity {
                self.slip_direction = scaled(v, 1.0 / speed);
                return slide(v, speed, kinetic);
            }
            // back into the stick band: start the spring from the sliding force
            self.stuck = true;
            let f = scaled(self.slip_direction, kinetic);
            for k in 0..2 {
                self.deflection[k] = (f[k] - law.damping * v[k]) / law.stiffness;
            }
        }
        let mut f = [0.0; 2];
        for k in 0..2 {
            f[k] = law.stiffness * self.deflection[k] + law.damping * v[k];
        }
        let limit = law.coefficients.static_coefficient * normal;
        let magnitude = length(f);
        if magnitude >= limit {
            if speed >= law.stick_velocity {
                self.stuck = false;
                self.slip_direction = scaled(v, 1.0 / speed);
                return slide(v, speed, kinetic);
            }
            // saturated: hold the deflection so the force stays at μ_s·F_n
            f = if magnitude > 0.0 {
                scaled(f, limit / magnitude)
            } else {
                f
            };
            for k in 0..2 {
                self.deflection[k] = (f[k] - law.damping * v[k]) / law.stiffness;
            }
            if magnitude > 0.0 {
                self.slip_direction = scaled(f, 1.0 / limit.max(f64::MIN_POSITIVE));
            }
        }
        for (z, vk) in self.deflection.iter_mut().zip(v) {
            *z += h * vk;
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(mus: f64, muk: f64) -> ElementLaw {
        ElementLaw {
            coefficients: Coefficients::new(mus, muk),
            stiffness: 1e7,
            damping: 1e5,
            stick_velocity: 5e-4,
        }
    }

    /// Thesis §4.2 V3: a 10 kg block pushed by F = 35 sin(50 t) N, μ_s 0.3, μ_k 0.2: the block
    /// sticks while |F| < μ_s·m·g and slides otherwise; a larger force sticks for less time.
    fn stuck_fraction(amplitude: f64) -> (f64, f64) {
        let (m, g) = (10.0, 9.81);
        let law = law(0.3, 0.2);
        let mut e = StickSlip::new();
        let (mut v, mut stuck_steps, mut max_f) = (0.0f64, 0usize, 0.0f64);
        let h = 1e-5;
        let steps = (2.0 * std::f64::consts::TAU / 50.0 / h) as usize;
        for n in 0..steps {
            let t = n as f64 * h;
            let push = amplitude * (50.0 * t).sin();
            let f = e.force(&law, m * g, [v, 0.0], h);
            max_f = max_f.max(f[0].abs());
            v += h * (push - f[0]) / m;
            if e.stuck {
                stuck_steps += 1;
            }
        }
        (stuck_steps as f64 / steps as f64, max_f)
    }

    #[test]
    fn block_sticks_and_slips_and_a_larger_push_sticks_less() {
        let (frac35, max35) = stuck_fraction(35.0);
        let (frac40, _) = stuck_fraction(40.0);
        let (frac25, _) = stuck_fraction(25.0);
        assert!(
            frac35 > 0.05 && frac35 < 0.95,
            "35 N: stuck fraction {frac35}"
        );
        assert!(frac40 < frac35, "40 N sticks {frac40}, 35 N {frac35}");
        // 25 N < μ_s m g = 29.4 N: it never breaks loose
        assert!(frac25 > 0.999, "25 N: stuck fraction {frac25}");
        // the friction force never exceeds μ_s·m·g
        assert!(max35 <= 0.3 * 98.1 * (1.0 + 1e-9), "max friction {max35}");
    }

    #[test]
    fn combined_element_opposes_the_resultant_velocity() {
        let law = law(0.25, 0.25);
        let mut e = StickSlip::new();
        e.stuck = false;
        let f = e.force(&law, 1000.0, [0.003, 0.4], 1e-4);
        assert!((length(f) - 250.0).abs() < 1e-9);
        // nearly all of it is tangential: rotation takes away axial drag
        assert!(f[0].abs() < 250.0 * 0.003 / 0.4 * 1.0001 && f[0] > 0.0);
    }
}
