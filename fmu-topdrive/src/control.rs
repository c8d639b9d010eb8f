//! Torsional-vibration control of the top drive: what the V/f drive's speed loop is asked to do
//! (docs/MODEL.md §2.7). Three modes, all acting through the drive's PI speed controller:
//!
//! - `stiff`: the drive's own PI gains (`vfd.speed_gain`, `vfd.speed_integral_time`), high
//!   enough that the string's top end is nearly clamped and a torsional wave coming up the
//!   string is reflected whole (reflection coefficient ≈ −1): the stick-slip mode keeps its energy.
//! - `soft_torque`: the speed loop tuned to the string (Kyllingstad and Nessjøen, SPE 119958):
//!   a PI whose proportional gain is a damper of the order of the string's torsional impedance
//!   Z = J_p √(Gρ) of the top pipe section and whose integral gain sets the top drive's own
//!   resonance √(Ki/J_a) against the inertia J_a the string sees. The real top-drive inertia
//!   (motor through the gearbox, ≈ 10⁴ kg·m² here) would leave a resonance a few hundredths
//!   wide; the measured string torque fed back through the drive (inertia compensation) lowers
//!   the inertia to `soft_torque_inertia`. The mean string torque T̄ (low-pass of
//!   `torque_filter_time`) is fed forward, so the loop acts on the fluctuation T − T̄ only and
//!   the quill does not give way to the torque the auto-driller's WOB brings on.
//! - `z_torque`: impedance matching on the measured torque (Dwars, SPE/IADC 173037): the stiff
//!   loop tracks the speed set-point less the band-passed torque fluctuation divided by an
//!   impedance, Ω = Ω_sp − L(T − T̄)/Z_z, with T̄ the low-pass of `torque_filter_time` and L the
//!   low-pass of `z_torque_lowpass_time`: the top drive is then a damper, a spring and an
//!   inertia, Z_z (1 + 1/(jωτ))(1 + jωτ_b).
//!
//! The gains (`Tuning::gains`) come from the linear stability of the string, the top drive and
//! the bit's falling torque-speed slope (docs/MODEL.md §2.7), not from r = 0 at ω_s: a matched
//! top drive is too weak a damper against a bit whose slope is −0.9 Z, and too soft below the
//! band.
//!
//! The functions here are plain physics: they know nothing of FMI.

use serde::{Deserialize, Serialize};

fmi2::enumeration! {
    /// Which control the top drive runs (`[top_drive] control.mode`; the FMU's `control_mode`,
    /// an FMI enumeration: the discriminants are the item values, the names the scenario's
    /// words).
    #[derive(Default)]
    pub enum ControlMode: "ControlMode",
        "Torsional-vibration control through the V/f drive's speed loop" {
        /// The V/f drive's PI speed loop with its own (high) gains.
        #[default]
        Stiff = 0 => "stiff", "The drive's own PI speed loop",
        /// PI speed loop tuned to the string's impedance, with inertia compensation (SPE 119958).
        SoftTorque = 1 => "soft_torque", "Speed loop tuned to the string impedance, SPE 119958",
        /// Speed set-point corrected by the torque fluctuation over Z (SPE/IADC 173037).
        ZTorque = 2 => "z_torque", "Speed corrected by torque fluctuation / Z, SPE/IADC 173037",
    }
}

/// Gains of the two mitigating modes, all quill side (the drive converts them through the
/// gearbox). `Default` is tuned for the thesis's 4" drill pipe (Z = 144.87 N·m·s/rad) and a
/// stick-slip frequency of 1.8 rad/s; a scenario's export retunes them for its string
/// ([`Tuning::gains`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlParams {
    pub mode: ControlMode,
    /// soft_torque: proportional gain of the speed loop [N·m·s/rad], the damper (3Z tuned).
    pub soft_torque_gain: f64,
    /// soft_torque: integral gain of the speed loop [N·m/rad]: J_a (ω_s/2)² tuned, the top
    /// drive's own resonance half the string's.
    pub soft_torque_integral_gain: f64,
    /// soft_torque: the top-drive inertia the string sees once the measured string torque is
    /// fed back [kg·m²]; at or above the real inertia there is no compensation.
    pub soft_torque_inertia: f64,
    /// z_torque: the impedance Z_z the speed correction divides by [N·m·s/rad] (3Z tuned).
    pub z_torque_impedance: f64,
    /// soft_torque and z_torque: time constant τ of the first-order low-pass that gives the
    /// mean torque T̄ [s] (3.5/ω_s tuned). First order keeps both top drives dampers at every
    /// frequency in the band.
    #[serde(deserialize_with = "quantity::de::time")]
    pub torque_filter_time: f64,
    /// z_torque: time constant of the first-order low-pass on the torque fluctuation T − T̄ [s],
    /// the band-pass's upper corner; 0: none.
    #[serde(deserialize_with = "quantity::de::time")]
    pub z_torque_lowpass_time: f64,
    /// z_torque: largest speed correction as a fraction of the speed set-point [-], so a torque
    /// ramp (the auto-driller bringing WOB on) cannot stop or reverse the top drive.
    pub z_torque_correction_limit: f64,
}

impl Default for ControlParams {
    fn default() -> Self {
        let drill_pipe = Tuning {
            impedance: 144.87,
            stick_slip_frequency: 1.8,
        };
        drill_pipe.gains()
    }
}

/// What the tuning is made from: the string's top impedance and its lowest stick-slip mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// Z = J_p √(Gρ) of the top pipe section [N·m·s/rad].
    pub impedance: f64,
    /// Lowest torsional mode of the string clamped at the top [rad/s].
    pub stick_slip_frequency: f64,
}

impl Tuning {
    /// The gains, from the linear stability analysis of docs/MODEL.md §2.7 (the string, the
    /// top drive and the bit's falling torque-speed slope): soft_torque with Kp = 3Z, an
    /// apparent inertia 4Z/ω_s and Ki = J_a (ω_s/2)², so the top drive's own resonance
    /// √(Ki/J_a) sits at ω_s/2, below the string's mode, and the mean torque T̄ (over 10/ω_s)
    /// fed forward; z_torque with Z and T̄ over 10/ω_s; the mode itself stays `stiff`.
    pub fn gains(&self) -> ControlParams {
        let inertia = 4.0 * self.impedance / self.stick_slip_frequency;
        ControlParams {
            mode: ControlMode::Stiff,
            soft_torque_gain: 3.0 * self.impedance,
            soft_torque_integral_gain: inertia * (0.5 * self.stick_slip_frequency).powi(2),
            soft_torque_inertia: inertia,
            z_torque_impedance: 3.0 * self.impedance,
            torque_filter_time: 3.5 / self.stick_slip_frequency,
            z_torque_lowpass_time: 1.4 / self.stick_slip_frequency,
            z_torque_correction_limit: 0.9,
        }
    }
}

/// Characteristic torsional impedance Z = J_p √(Gρ) [N·m·s/rad] of a pipe with outer and inner
/// diameters `od`, `id` [m], shear modulus `shear_modulus` [Pa] and density [kg/m³]: the torque
/// a wave running along the pipe carries per unit of angular speed.
pub fn pipe_impedance(od: f64, id: f64, shear_modulus: f64, density: f64) -> f64 {
    polar_moment(od, id) * (shear_modulus * density).sqrt()
}

fn polar_moment(od: f64, id: f64) -> f64 {
    std::f64::consts::PI / 32.0 * (od.powi(4) - id.powi(4))
}

/// A pipe section for [`lowest_mode`]: length [m], diameters [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub length: f64,
    pub od: f64,
    pub id: f64,
}

/// Lowest torsional natural frequency [rad/s] of sections (top down) clamped at the top, with
/// a lumped inertia `bottom_inertia` [kg·m²] at the free bottom end: the stick-slip mode. Each
/// section carries (angle, torque) by the wave solution, θ(L) = cos kL θ₀ + sin kL/(Zω) T₀,
/// T(L) = −Zω sin kL θ₀ + cos kL T₀ with k = ω/c, c = √(G/ρ); the frequency is the first root
/// of T(L) − J_b ω² θ(L) from θ₀ = 0. None when no root lies below 1000 rad/s.
pub fn lowest_mode(
    sections: &[Section],
    shear_modulus: f64,
    density: f64,
    bottom_inertia: f64,
) -> Option<f64> {
    let c = (shear_modulus / density).sqrt();
    let residual = |omega: f64| {
        let (mut theta, mut torque) = (0.0, 1.0);
        for s in sections {
            let z = pipe_impedance(s.od, s.id, shear_modulus, density);
            let (sin, cos) = (omega * s.length / c).sin_cos();
            (theta, torque) = (
                cos * theta + sin / (z * omega) * torque,
                -z * omega * sin * theta + cos * torque,
            );
        }
        torque - bottom_inertia * omega * omega * theta
    };
    // Scan finely enough not to step over a root (the first one is below π c / 2 L / 2 for
    // any realistic string), then bisect.
    let (mut lo, mut f_lo): (f64, f64) = (1e-3, residual(1e-3));
    let step = 1e-3;
    while lo < 1000.0 {
        let hi = lo + step * lo.max(1.0);
        let f_hi = residual(hi);
        if f_lo.signum() != f_hi.signum() {
            let (mut a, mut b, mut fa) = (lo, hi, f_lo);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                let fm = residual(m);
                if fm.signum() == fa.signum() {
                    (a, fa) = (m, fm);
                } else {
                    b = m;
                }
            }
            return Some(0.5 * (a + b));
        }
        (lo, f_lo) = (hi, f_hi);
    }
    None
}

/// What the drive's speed loop gets in one evaluation: all motor side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLoop {
    /// Speed set-point [rad/s].
    pub setpoint: f64,
    /// Proportional gain [N·m·s/rad].
    pub gain: f64,
    /// Integral time [s].
    pub integral_time: f64,
    /// Torque added to the PI output before the limits [N·m] (the inertia compensation).
    pub feedforward: f64,
}

/// The speed loop for `params.mode`. `quill_setpoint` [rad/s], `string_torque` the measured
/// torque at the quill [N·m], `mean_torque` its low-pass T̄, `band_passed_torque` the fluctuation
/// T − T̄ through z_torque's low-pass; `ratio` the gear ratio and
/// `inertia` the real top-drive inertia at the quill [kg·m²]; `stiff_gain` and
/// `stiff_integral_time` the drive's own (motor-side) PI.
#[allow(clippy::too_many_arguments)]
pub fn speed_loop(
    params: &ControlParams,
    ratio: f64,
    inertia: f64,
    stiff_gain: f64,
    stiff_integral_time: f64,
    quill_setpoint: f64,
    string_torque: f64,
    mean_torque: f64,
    band_passed_torque: f64,
) -> SpeedLoop {
    let n2 = ratio * ratio;
    match params.mode {
        ControlMode::Stiff => SpeedLoop {
            setpoint: quill_setpoint * ratio,
            gain: stiff_gain,
            integral_time: stiff_integral_time,
            feedforward: 0.0,
        },
        ControlMode::SoftTorque => {
            // T_m = (PI + T̄ − (1 − a) T)/a with a = J_a/J turns J dΩ/dt = T_m − T into
            // J_a dΩ/dt = PI − (T − T̄): the string sees the apparent inertia J_a, and the loop
            // only the torque's fluctuation, the mean being fed forward (no speed sag while the
            // auto-driller brings the torque on). No compensation if J_a is asked to exceed J.
            let kept = (params.soft_torque_inertia / inertia).min(1.0);
            SpeedLoop {
                setpoint: quill_setpoint * ratio,
                gain: params.soft_torque_gain / n2 / kept,
                integral_time: if params.soft_torque_integral_gain > 0.0 {
                    params.soft_torque_gain / params.soft_torque_integral_gain
                } else {
                    f64::INFINITY
                },
                feedforward: (mean_torque - (1.0 - kept) * string_torque) / kept / ratio,
            }
        }
        ControlMode::ZTorque => {
            let limit = params.z_torque_correction_limit * quill_setpoint.abs();
            // max/min, not clamp: no panic on a degenerate bound (a forged state's, issue 22).
            let correction = (band_passed_torque / params.z_torque_impedance)
                .max(-limit)
                .min(limit);
            SpeedLoop {
                setpoint: (quill_setpoint - correction) * ratio,
                gain: stiff_gain,
                integral_time: stiff_integral_time,
                feedforward: 0.0,
            }
        }
    }
}

/// A complex number, just enough for [`top_impedance`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Complex) -> Complex {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn div(self, o: Complex) -> Complex {
        let d = o.re * o.re + o.im * o.im;
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    fn real(x: f64) -> Complex {
        Complex::new(x, 0.0)
    }
}

/// The top drive's mechanical impedance at the quill, Z_td(jω) = −δT/δΩ [N·m·s/rad], of the
/// linearised loop (ideal torque actuator, no limits): stiff and soft_torque J_a jω + Kp +
/// Ki/(jω) with J_a the inertia the string sees, z_torque (J jω + C)/(1 + C H/Z) with C the
/// stiff PI and H = jωτ/(1 + jωτ) the high-pass of the torque. Gains as in [`speed_loop`].
pub fn top_impedance(
    params: &ControlParams,
    ratio: f64,
    inertia: f64,
    stiff_gain: f64,
    stiff_integral_time: f64,
    omega: f64,
) -> Complex {
    let s = Complex::new(0.0, omega);
    let n2 = ratio * ratio;
    let pi = |kp: f64, ki: f64| Complex::real(kp).add(Complex::real(ki).div(s));
    let stiff = pi(stiff_gain * n2, stiff_gain * n2 / stiff_integral_time);
    // T − T̄: the torque's fluctuation about its first-order low-pass.
    let tau = Complex::real(params.torque_filter_time).mul(s);
    let high_pass = tau.div(Complex::real(1.0).add(tau));
    match params.mode {
        ControlMode::Stiff => Complex::real(inertia).mul(s).add(stiff),
        ControlMode::SoftTorque => Complex::real(params.soft_torque_inertia.min(inertia))
            .mul(s)
            .add(pi(
                params.soft_torque_gain,
                params.soft_torque_integral_gain,
            ))
            .div(high_pass),
        ControlMode::ZTorque => {
            let low_pass = Complex::real(1.0)
                .div(Complex::real(1.0).add(Complex::real(params.z_torque_lowpass_time).mul(s)));
            let load = Complex::real(1.0).add(
                stiff
                    .mul(high_pass)
                    .mul(low_pass)
                    .div(Complex::real(params.z_torque_impedance)),
            );
            Complex::real(inertia).mul(s).add(stiff).div(load)
        }
    }
}

/// Reflection coefficient r = (Z − Z_td)/(Z + Z_td) of a torsional wave meeting the top drive
/// from a string of impedance Z: the reflected wave's angular speed over the incident one's
/// (−1 at a clamped end, 0 when the top drive matches the string).
pub fn reflection(string_impedance: f64, top: Complex) -> Complex {
    let z = Complex::real(string_impedance);
    z.sub(top).div(z.add(top))
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 8.0e10;
    const RHO: f64 = 7860.0;
    /// The default top drive: J_m n² with J_m = 11.06 kg·m², n = 188.4/5.2.
    const RATIO: f64 = 188.4 / 5.2;

    fn inertia() -> f64 {
        11.06 * RATIO * RATIO
    }

    #[test]
    fn impedance_of_4_inch_drill_pipe() {
        // J_p = π/32 (0.101⁴ − 0.082⁴) = 5.77741e-6 m⁴, √(Gρ) = 2.507589e7 kg/(m² s).
        let z = pipe_impedance(0.101, 0.082, G, RHO);
        assert!((z - 144.874).abs() < 1e-3, "{z}");
    }

    #[test]
    fn lowest_mode_matches_the_closed_forms() {
        // One uniform pipe, clamped–free: quarter wave, ω = π c / 2L.
        let c = (G / RHO).sqrt();
        let pipe = [Section {
            length: 1000.0,
            od: 0.101,
            id: 0.082,
        }];
        let w = lowest_mode(&pipe, G, RHO, 0.0).expect("root");
        let quarter = std::f64::consts::PI * c / 2000.0;
        assert!((w / quarter - 1.0).abs() < 1e-9, "{w} vs {quarter}");
        // Split into two sections: the same pipe, the same mode.
        let halves = [
            Section {
                length: 400.0,
                ..pipe[0]
            },
            Section {
                length: 600.0,
                ..pipe[0]
            },
        ];
        let w2 = lowest_mode(&halves, G, RHO, 0.0).expect("root");
        assert!((w2 / quarter - 1.0).abs() < 1e-9);
        // With a heavy BHA at the bottom: x tan x = J_pipe/J_b, x = ωL/c. J_b = 10 J_pipe →
        // x = 0.31105 (root of x tan x = 0.1).
        let j_pipe = RHO * polar_moment(0.101, 0.082) * 1000.0;
        let w3 = lowest_mode(&pipe, G, RHO, 10.0 * j_pipe).expect("root");
        let x = w3 * 1000.0 / c;
        assert!((x * x.tan() - 0.1).abs() < 1e-9, "x = {x}");
        assert!((x - 0.31105).abs() < 1e-4);
    }

    #[test]
    fn soft_torque_and_z_torque_damp_the_band_and_hold_the_mean() {
        let (z, w_s) = (144.9, 1.8);
        let tuning = Tuning {
            impedance: z,
            stick_slip_frequency: w_s,
        };
        let gains = tuning.gains();
        let (kp, ti) = (220.0, 0.25);
        let at = |mode, omega| {
            let p = ControlParams { mode, ..gains };
            top_impedance(&p, RATIO, inertia(), kp, ti, omega)
        };
        // Soft torque (Tuning::gains): (J_a jω + Kp + Ki/(jω))(1 + 1/(jωτ)) with J_a ω_s = 4Z,
        // Kp = 3Z, Ki/ω_s = Z, ω_s τ = 3.5: at ω_s, 3Z (1 + j)(1 − j/3.5) = Z (27 + 15j)/7,
        // r = −(20 + 15j)/(34 + 15j), |r| = 25/√1381 = 0.6727.
        let soft = at(ControlMode::SoftTorque, w_s);
        assert!(
            (soft.re - 27.0 / 7.0 * z).abs() < 1e-9 && (soft.im - 15.0 / 7.0 * z).abs() < 1e-9,
            "{soft:?}"
        );
        let r = reflection(z, soft).abs();
        assert!((r - 25.0 / 1381f64.sqrt()).abs() < 1e-12, "{r}");
        // A damper of about 4Z over the band: Re Z_td = Kp + J_a/τ − Ki/(ω²τ)
        // = Z (29/7 − (2/7)(ω_s/ω)²).
        for omega in [0.5 * w_s, w_s, 2.0 * w_s] {
            let re = at(ControlMode::SoftTorque, omega).re;
            let expected = z * (29.0 - 2.0 * (w_s / omega).powi(2)) / 7.0;
            assert!((re - expected).abs() < 1e-9, "{omega}: {re} vs {expected}");
        }
        // Z-torque: where the stiff loop tracks, Z_td = Z_z (1 + 1/(jωτ))(1 + jωτ_b), Z_z = 3Z,
        // ω_s τ = 3.5, ω_s τ_b = 1.4: a damper Z_z (1 + τ_b/τ) = 4.2 Z at every frequency, a
        // spring Z_z/τ and an inertia Z_z τ_b. At ω_s: Z (4.2 + 3.343j), |r| = 0.7486. The finite
        // loop (C ≈ 2.9e5 against J ω = 1.8e4 N·m·s/rad at ω_s) moves r by 0.01 (0.744), more
        // above ω_s as J ω grows.
        for omega in [0.5 * w_s, w_s] {
            let ideal = Complex::real(3.0 * z)
                .mul(Complex::new(1.0, -w_s / (3.5 * omega)))
                .mul(Complex::new(1.0, 1.4 * omega / w_s));
            let top = at(ControlMode::ZTorque, omega);
            assert!(
                reflection(z, top).sub(reflection(z, ideal)).abs() < 0.02,
                "z_torque at {omega}: {top:?} vs {ideal:?}"
            );
            assert!((ideal.re - 4.2 * z).abs() < 1e-9);
        }
        let r = reflection(z, at(ControlMode::ZTorque, w_s)).abs();
        assert!((r - 0.7486).abs() < 0.01, "{r}");
        // Below the band soft_torque holds the mean: it carries T̄ forward, and the torque per
        // radian the quill lags, |jω Z_td| → Ki/(ωτ), is far above the 333 N·m/rad twist
        // stiffness of the vertical case's string, so the quill does not give way while the
        // auto-driller brings the torque on. Z-torque stays a spring Z_z/τ there (its speed
        // sags by τ Ṫ/Z_z under a torque ramp Ṫ).
        let omega = 0.02 * w_s;
        let soft = at(ControlMode::SoftTorque, omega).abs() * omega;
        assert!(soft > 3.0 * 333.0, "soft_torque: {soft} N·m/rad");
        let spring = at(ControlMode::ZTorque, omega).abs() * omega;
        let closed_form = 3.0 * z / (3.5 / w_s);
        assert!(
            (spring / closed_form - 1.0).abs() < 0.02,
            "{spring} vs {closed_form}"
        );
        // Stiff: the top drive is a wall, |Z_td| ≈ 1e5 Z, the wave comes back whole.
        let stiff = at(ControlMode::Stiff, 1.8);
        assert!(stiff.abs() > 1e3 * 144.9);
        let r = reflection(144.9, stiff);
        assert!(r.re < -0.998, "{r:?}");
    }

    #[test]
    fn soft_torque_compensation_gives_the_apparent_inertia() {
        // Through speed_loop: feeding back T and T̄ and scaling the PI. Check the torque balance
        // J dΩ/dt = T_m − T reduces to J_a dΩ/dt = Kp e + ∫... − (T − T̄) for one evaluation.
        let p = ControlParams {
            mode: ControlMode::SoftTorque,
            ..ControlParams::default()
        };
        let j = inertia();
        let l = speed_loop(&p, RATIO, j, 220.0, 0.25, 5.0, 8000.0, 6500.0, 0.0);
        let speed_error = 0.01; // quill side
        let motor_torque = l.gain * speed_error * RATIO + l.feedforward; // integrator at 0
        let accel = (motor_torque * RATIO - 8000.0) / j; // quill side
                                                         // J_a dΩ/dt = PI − (T − T̄): the loop sees only the fluctuation 8000 − 6500.
        let expected = (p.soft_torque_gain * speed_error - 1500.0) / p.soft_torque_inertia;
        assert!(
            (accel / expected - 1.0).abs() < 1e-12,
            "{accel} vs {expected}"
        );
        assert!(
            (l.gain * l.integral_time.recip() * RATIO * RATIO * p.soft_torque_inertia / j
                - p.soft_torque_integral_gain)
                .abs()
                < 1e-9
        );
    }

    #[test]
    fn z_torque_correction_is_bounded() {
        let p = ControlParams {
            mode: ControlMode::ZTorque,
            ..ControlParams::default()
        };
        let l = speed_loop(
            &p,
            30.0,
            1e4,
            220.0,
            0.25,
            6.0,
            1000.0,
            0.0,
            p.z_torque_impedance,
        );
        assert!((l.setpoint - 5.0 * 30.0).abs() < 1e-9);
        let l = speed_loop(&p, 30.0, 1e4, 220.0, 0.25, 6.0, 1e6, 0.0, 1e6);
        assert!((l.setpoint - 0.6 * 30.0).abs() < 1e-9);
    }
}
