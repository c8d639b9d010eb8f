//! The control modes on the whole top drive (motor, V/f drive, gearbox) against the closed form
//! of a torsional wave meeting it: the quill carries an endless 4" drill pipe of impedance Z,
//! down which a wave of angular speed a sin ωt comes up. The string's torque on the quill is
//! then T = T₀ + Z (Ω − Ω₀) − 2 Z a sin ωt (the wave relation T = Z(Ω_down − Ω_up)), the
//! reflected wave Ω − Ω₀ − a sin ωt, and its ratio to the incident one at ω the reflection
//! coefficient r: −1 at a clamped top, 0 at a matched one (docs/MODEL.md §2.7).

use fmu_topdrive::control::{
    pipe_impedance, reflection as linear_reflection, top_impedance, ControlMode, ControlParams,
    Tuning,
};
use fmu_topdrive::supply::DriveMode;
use fmu_topdrive::{Params, TopDrive};

const SPEED: f64 = 5.2;
const MEAN_TORQUE: f64 = 5e3;
const OMEGA: f64 = 1.8;
const AMPLITUDE: f64 = 0.5;

fn params(mode: ControlMode) -> Params {
    let tuning = Tuning {
        impedance: pipe_impedance(0.101, 0.082, 8.0e10, 7860.0),
        stick_slip_frequency: OMEGA,
    };
    Params {
        drive_mode: DriveMode::VariableFrequency,
        control: ControlParams {
            mode,
            ..tuning.gains()
        },
        ..Default::default()
    }
}

/// The measured reflection coefficient (re, im) at OMEGA, over the last 10 periods of 60 s.
fn reflection(mode: ControlMode) -> (f64, f64) {
    let z = pipe_impedance(0.101, 0.082, 8.0e10, 7860.0);
    let mut td = TopDrive::new(params(mode)).expect("valid");
    td.inputs.speed_setpoint = SPEED;
    let h = 1e-3;
    let period = 2.0 * std::f64::consts::PI / OMEGA;
    let (stop, from) = (60.0, 60.0 - 10.0 * period);
    let (mut re_in, mut im_in, mut re_out, mut im_out) = (0.0, 0.0, 0.0, 0.0);
    let mut t = 0.0;
    while t < stop {
        // The wave arrives once the drive has run up (2 s).
        let incident = |t: f64| {
            if t > 2.0 {
                AMPLITUDE * (OMEGA * t).sin()
            } else {
                0.0
            }
        };
        let speed = td.outputs().quill_speed;
        td.inputs.quill_torque = MEAN_TORQUE + z * (speed - SPEED) - 2.0 * z * incident(t);
        td.step(h).expect("finite");
        t += h;
        if t > from {
            let (s, c) = (OMEGA * t).sin_cos();
            let reflected = td.outputs().quill_speed - SPEED - incident(t);
            re_in += incident(t) * s;
            im_in += incident(t) * c;
            re_out += reflected * s;
            im_out += reflected * c;
        }
    }
    // r = out/in as complex amplitudes of sin ωt (in is real: a sin ωt → (a, 0)).
    let d = re_in * re_in + im_in * im_in;
    (
        (re_out * re_in + im_out * im_in) / d,
        (im_out * re_in - re_out * im_in) / d,
    )
}

/// The linear loop's r at OMEGA (control::top_impedance: ideal torque actuator).
fn linear(mode: ControlMode) -> (f64, f64) {
    let p = params(mode);
    let td = TopDrive::new(p).expect("valid");
    let top = top_impedance(
        &p.control,
        p.gearbox.ratio,
        td.quill_inertia(),
        p.vfd.speed_gain,
        p.vfd.speed_integral_time,
        OMEGA,
    );
    let r = linear_reflection(pipe_impedance(0.101, 0.082, 8.0e10, 7860.0), top);
    (r.re, r.im)
}

#[test]
fn stiff_reflects_the_wave_whole() {
    let (re, im) = reflection(ControlMode::Stiff);
    println!("stiff: r = {re:+.4} {im:+.4}j");
    assert!(re < -0.97 && im.abs() < 0.05, "r = {re} {im}j");
}

/// The mitigating modes are tuned for the damping of the coupled string (docs/MODEL.md §2.7),
/// not for r = 0: at ω_s they take half of a wave's energy (|r| ≈ 0.7). The whole top drive
/// measures what the linear loop says, within the motor's torque lag (slip regulation through
/// the rotor's electrical dynamics), which the linear loop leaves out.
#[test]
fn mitigating_modes_reflect_as_the_linear_loop_says() {
    for mode in [ControlMode::SoftTorque, ControlMode::ZTorque] {
        let (re, im) = reflection(mode);
        let (lre, lim) = linear(mode);
        println!("{mode:?}: measured r = {re:+.4} {im:+.4}j, linear {lre:+.4} {lim:+.4}j");
        assert!(
            (re - lre).hypot(im - lim) < 0.05,
            "{mode:?}: r = {re} {im}j, linear {lre} {lim}j"
        );
        let energy_absorbed = 1.0 - re * re - im * im;
        assert!(energy_absorbed > 0.4, "{mode:?}: {energy_absorbed}");
    }
}

/// The failure of the first design: the auto-driller brings the torque on at a few hundred
/// N·m/s and a top drive soft below the band gives way (the quill sagged to 1.7 rad/s, the bit
/// stuck). Under a torque ramp Ṫ soft_torque, which carries the mean torque forward, dips while
/// its loop takes the ramp up (a few tenths of a rad/s) and is back on speed before the ramp
/// ends; z_torque's speed drops by its spring's closed form τ Ṫ/Z_z for as long as the ramp
/// lasts. Both return to the set-point once the torque is steady.
#[test]
fn a_torque_ramp_does_not_make_the_quill_give_way() {
    let ramp = 400.0; // N·m/s, as the vertical case's auto-driller brings 100 kN on
    for mode in [ControlMode::SoftTorque, ControlMode::ZTorque] {
        let p = params(mode);
        let mut td = TopDrive::new(p).expect("valid");
        td.inputs.speed_setpoint = SPEED;
        let h = 1e-3;
        let mut t: f64 = 0.0;
        let (mut sag, mut late_sag): (f64, f64) = (0.0, 0.0);
        while t < 30.0 {
            // Run up for 3 s against 1 kN·m, then ramp the torque for 10 s and hold it.
            td.inputs.quill_torque = 1e3 + ramp * (t - 3.0).clamp(0.0, 10.0);
            td.step(h).expect("finite");
            t += h;
            let below = SPEED - td.outputs().quill_speed;
            if (3.0..13.0).contains(&t) {
                sag = sag.max(below);
            }
            if (11.0..13.0).contains(&t) {
                late_sag = late_sag.max(below.abs());
            }
        }
        let settled = (td.outputs().quill_speed - SPEED).abs();
        println!(
            "{mode:?}: sag {sag:.3} rad/s, at the ramp's end {late_sag:.3}, settled {settled:.4}"
        );
        assert!(settled < 0.01 * SPEED, "{mode:?}: {settled}");
        match mode {
            ControlMode::ZTorque => {
                let closed_form =
                    p.control.torque_filter_time * ramp / p.control.z_torque_impedance;
                assert!(
                    (late_sag - closed_form).abs() < 0.02 * SPEED,
                    "z_torque: {late_sag} vs {closed_form}"
                );
            }
            _ => {
                assert!(sag < 0.1 * SPEED, "soft_torque: sag {sag}");
                assert!(
                    late_sag < 0.02 * SPEED,
                    "soft_torque: {late_sag} at the ramp's end"
                );
            }
        }
    }
}
