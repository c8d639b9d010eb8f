//! Shared test helpers: the steady-state equivalent circuit of the induction motor, written
//! independently of the α-β model (per-phase phasors, textbook T-circuit).

#![allow(dead_code)]

pub mod plot;

use fmu_topdrive::motor::MotorParams;

#[derive(Clone, Copy, Debug)]
pub struct C(pub f64, pub f64);

impl C {
    pub fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    pub fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    pub fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    pub fn abs2(self) -> f64 {
        self.0 * self.0 + self.1 * self.1
    }
}

/// Steady-state electromagnetic torque [N·m] at slip `s` from the per-phase equivalent circuit:
/// V_ph = V_LL/√3 across (R_s + jX_ls) in series with jX_m ∥ (R_r/s + jX_lr);
/// T = 3 |I_r|² (R_r/s) / (ω_e / p).
pub fn equivalent_circuit_torque(m: &MotorParams, s: f64) -> f64 {
    let w = m.rated_frequency;
    let v_phase = C(m.rated_voltage / 3.0_f64.sqrt(), 0.0);
    let zs = C(m.stator_resistance, w * m.stator_leakage_inductance);
    let zm = C(0.0, w * m.magnetizing_inductance);
    let zr = C(m.rotor_resistance / s, w * m.rotor_leakage_inductance);
    let z_parallel = zm.mul(zr).div(zm.add(zr));
    let i_s = v_phase.div(zs.add(z_parallel));
    let i_r = i_s.mul(zm).div(zm.add(zr));
    let sync = w / f64::from(m.pole_pairs);
    3.0 * i_r.abs2() * (m.rotor_resistance / s) / sync
}

/// Slip at which the equivalent-circuit torque equals `load(speed)` (bisection on the stable
/// branch, slip in (0, 0.05)).
pub fn equilibrium_slip(m: &MotorParams, load: impl Fn(f64) -> f64) -> f64 {
    let sync = m.rated_frequency / f64::from(m.pole_pairs);
    let excess = |s: f64| equivalent_circuit_torque(m, s) - load((1.0 - s) * sync);
    let (mut lo, mut hi) = (1e-9, 0.05);
    assert!(
        excess(lo) < 0.0 && excess(hi) > 0.0,
        "load outside the stable branch"
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}
