//! Three-phase squirrel-cage induction motor in the stationary α-β frame (thesis §3.3).
//!
//! Frame convention: the **power-invariant** Clarke transform (docs/MODEL.md §2.1), so the α-β
//! voltage vector of a balanced supply has the line-to-line RMS voltage as its amplitude, the
//! electrical power is `v_α i_α + v_β i_β` with no 3/2 factor, and the torque is
//! `T_e = p (L_m/L_r)(λ_rα i_sβ − λ_rβ i_sα)` (thesis eq 3.11, corrected: docs/MODEL.md §2.1).
//!
//! The model knows nothing of the supply or the load: it maps stator voltages, rotor speed and
//! the four flux linkages to their derivatives, the currents and the torque.

use serde::{Deserialize, Serialize};

/// Electrical and mechanical data of the motor. Defaults: the thesis's 500 hp, 2300 V, 4-pole,
/// 60 Hz machine (Table B.1, Appx C "Induction motor constant").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorParams {
    /// Rated (line-to-line RMS) supply voltage [V].
    pub rated_voltage: f64,
    /// Rated supply angular frequency [rad/s] (377 = 60 Hz, as the thesis rounds it).
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub rated_frequency: f64,
    /// Stator resistance R_s [Ω].
    pub stator_resistance: f64,
    /// Rotor resistance referred to the stator R_r [Ω].
    pub rotor_resistance: f64,
    /// Stator leakage inductance L_ls [H].
    pub stator_leakage_inductance: f64,
    /// Rotor leakage inductance L_lr [H].
    pub rotor_leakage_inductance: f64,
    /// Magnetizing (mutual) inductance L_m [H].
    pub magnetizing_inductance: f64,
    /// Rotor inertia J_m [kg·m²].
    pub inertia: f64,
    /// Rotor viscous damping R_m [N·m·s/rad] (Table B.1 prints the unit as Ω).
    pub damping: f64,
    /// Pole pairs p (4 poles → 2); an `i32`, the FMI Integer parameter `motor_pole_pairs` of the
    /// parameter table (range 1..=64 there).
    pub pole_pairs: i32,
}

impl Default for MotorParams {
    fn default() -> Self {
        MotorParams {
            rated_voltage: 2300.0,
            rated_frequency: 377.0,
            stator_resistance: 0.262,
            rotor_resistance: 0.187,
            stator_leakage_inductance: 0.0032,
            rotor_leakage_inductance: 0.0032,
            magnetizing_inductance: 0.14329,
            inertia: 11.06,
            damping: 0.05,
            pole_pairs: 2,
        }
    }
}

impl MotorParams {
    /// Stator self inductance L_s = L_ls + L_m [H].
    pub fn stator_inductance(&self) -> f64 {
        self.stator_leakage_inductance + self.magnetizing_inductance
    }

    /// Rotor self inductance L_r = L_lr + L_m [H].
    pub fn rotor_inductance(&self) -> f64 {
        self.rotor_leakage_inductance + self.magnetizing_inductance
    }

    /// Synchronous mechanical speed at the rated frequency [rad/s] (188.5 rad/s = 1800 rpm).
    pub fn synchronous_speed(&self) -> f64 {
        self.rated_frequency / f64::from(self.pole_pairs)
    }

    /// Rated rotor flux magnitude [Wb] at rated V/f in steady no-load: |λ_s| ≈ V/ω_e and
    /// λ_r = (L_m/L_s) λ_s at zero rotor current. Used by the drive to turn torque into slip.
    pub fn rated_rotor_flux(&self) -> f64 {
        self.rated_voltage / self.rated_frequency * self.magnetizing_inductance
            / self.stator_inductance()
    }
}

/// Flux-linkage state [λ_sα, λ_sβ, λ_rα, λ_rβ] in Wb.
pub type Flux = [f64; 4];

/// Currents [i_sα, i_sβ, i_rα, i_rβ] in A (power-invariant α-β).
pub type Currents = [f64; 4];

/// Currents from flux linkages: invert [λ_s; λ_r] = [[L_s, L_m], [L_m, L_r]]·[i_s; i_r] per axis
/// (thesis eq 3.7–3.10 with the α/β subscripts of 3.9/3.10 corrected, docs/MODEL.md §2.1; the
/// I-field of Fig 3.8).
pub fn currents(params: &MotorParams, flux: &Flux) -> Currents {
    let ls = params.stator_inductance();
    let lr = params.rotor_inductance();
    let lm = params.magnetizing_inductance;
    let det = ls * lr - lm * lm;
    let [ls_a, ls_b, lr_a, lr_b] = *flux;
    [
        (lr * ls_a - lm * lr_a) / det,
        (lr * ls_b - lm * lr_b) / det,
        (ls * lr_a - lm * ls_a) / det,
        (ls * lr_b - lm * ls_b) / det,
    ]
}

/// Electromagnetic torque [N·m]: T_e = p (L_m/L_r)(λ_rα i_sβ − λ_rβ i_sα)
/// (thesis eq 3.11, corrected: docs/MODEL.md §2.1).
pub fn electromagnetic_torque(params: &MotorParams, flux: &Flux, currents: &Currents) -> f64 {
    let p = f64::from(params.pole_pairs);
    p * params.magnetizing_inductance / params.rotor_inductance()
        * (flux[2] * currents[1] - flux[3] * currents[0])
}

/// Flux-linkage derivatives for stator voltages (v_α, v_β) and mechanical rotor speed ω_r:
/// dλ_s/dt = v_s − R_s i_s (eq 3.3–3.4), dλ_rα/dt = −R_r i_rα − p ω_r λ_rβ,
/// dλ_rβ/dt = −R_r i_rβ + p ω_r λ_rα (eq 3.5–3.6, shorted rotor).
pub fn flux_derivatives(
    params: &MotorParams,
    flux: &Flux,
    currents: &Currents,
    v_alpha: f64,
    v_beta: f64,
    rotor_speed: f64,
) -> Flux {
    let electrical_speed = f64::from(params.pole_pairs) * rotor_speed;
    [
        v_alpha - params.stator_resistance * currents[0],
        v_beta - params.stator_resistance * currents[1],
        -params.rotor_resistance * currents[2] - electrical_speed * flux[3],
        -params.rotor_resistance * currents[3] + electrical_speed * flux[2],
    ]
}

/// Phase currents (i_a, i_b, i_c) from the stator α-β currents: the inverse of the
/// power-invariant Clarke transform (its transpose).
pub fn phase_currents(i_alpha: f64, i_beta: f64) -> [f64; 3] {
    let k = (2.0_f64 / 3.0).sqrt();
    let half_sqrt3 = 0.5 * 3.0_f64.sqrt();
    [
        k * i_alpha,
        k * (-0.5 * i_alpha + half_sqrt3 * i_beta),
        k * (-0.5 * i_alpha - half_sqrt3 * i_beta),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn currents_reproduce_flux() {
        let p = MotorParams::default();
        let i = [12.0, -7.0, -3.0, 5.0];
        let ls = p.stator_inductance();
        let lr = p.rotor_inductance();
        let lm = p.magnetizing_inductance;
        let flux = [
            ls * i[0] + lm * i[2],
            ls * i[1] + lm * i[3],
            lr * i[2] + lm * i[0],
            lr * i[3] + lm * i[1],
        ];
        let back = currents(&p, &flux);
        for k in 0..4 {
            assert!(
                (back[k] - i[k]).abs() < 1e-9,
                "{k}: {} vs {}",
                back[k],
                i[k]
            );
        }
    }

    #[test]
    fn phase_currents_are_balanced_and_invert_clarke() {
        let [a, b, c] = phase_currents(3.0, -4.0);
        assert!((a + b + c).abs() < 1e-12);
        let k = (2.0_f64 / 3.0).sqrt();
        let alpha = k * (a - 0.5 * b - 0.5 * c);
        let beta = k * (0.5 * 3.0_f64.sqrt()) * (b - c);
        assert!((alpha - 3.0).abs() < 1e-12 && (beta + 4.0).abs() < 1e-12);
    }
}
