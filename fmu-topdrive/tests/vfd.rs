//! V/f drive with PI speed control: setpoint step 5.2 → 6.28 rad/s at the quill under a
//! constant 10 kN·m string torque.

mod common;

use fmu_topdrive::supply::DriveMode;
use fmu_topdrive::{Params, TopDrive};

/// The thesis's higher top-drive speed (§3.7, Fig 3.42) [rad/s]; a drilling figure, not 2π.
#[allow(clippy::approx_constant)]
const HIGH_SPEED: f64 = 6.28;

#[test]
fn vfd_tracks_speed_step_within_1_percent() {
    let params = Params {
        drive_mode: DriveMode::VariableFrequency,
        ..Default::default()
    };
    let mut td = TopDrive::new(params).expect("valid");
    td.inputs.quill_torque = 10e3;
    td.inputs.speed_setpoint = 5.2;
    let h = 1e-3;
    // Start from rest; settle at 5.2 rad/s.
    for _ in 0..3000 {
        td.step(h).expect("finite");
    }
    let before = td.outputs().quill_speed;
    let start_err = (before - 5.2) / 5.2;
    td.inputs.speed_setpoint = HIGH_SPEED;
    let (from, to) = (before, HIGH_SPEED);
    let mut speeds = Vec::new();
    let (mut time, mut torque, mut current) = (Vec::new(), Vec::new(), Vec::new());
    let mut peak_current: f64 = 0.0;
    let mut peak_torque: f64 = 0.0;
    for _ in 0..4000 {
        td.step(h).expect("finite");
        let o = td.outputs();
        speeds.push(o.quill_speed);
        time.push(td.time());
        torque.push(o.electromagnetic_torque);
        current.push(o.current_a);
        peak_current = peak_current.max(o.current_a.abs());
        peak_torque = peak_torque.max(o.electromagnetic_torque);
    }
    let crossing = |frac: f64| {
        speeds
            .iter()
            .position(|&w| w >= from + frac * (to - from))
            .map(|k| (k + 1) as f64 * h)
    };
    let rise = crossing(0.9).expect("reaches 90 %") - crossing(0.1).expect("reaches 10 %");
    let peak = speeds.iter().copied().fold(f64::MIN, f64::max);
    let overshoot = (peak - to) / (to - from);
    let tail = &speeds[speeds.len() - 1000..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let worst = tail.iter().map(|w| (w - to).abs()).fold(0.0, f64::max);
    let steady_err = (mean - to) / to;
    println!(
        "VFD step 5.2 → 6.28 rad/s at 10 kN·m: speed before step {before:.4} ({:+.3} %); rise time (10–90 %) {rise:.3} s; \
         overshoot {:.2} %; steady error (mean of last 1 s) {:+.4} %, worst deviation {:.4} %; \
         peak phase current {peak_current:.0} A, peak T_e {peak_torque:.0} N·m, final slip {:.4}, supply {:.2} Hz",
        start_err * 100.0,
        overshoot * 100.0,
        steady_err * 100.0,
        worst / to * 100.0,
        td.outputs().slip,
        td.outputs().supply_frequency
    );
    {
        use plotters::style::{BLACK, BLUE, RED};
        common::plot::panels(
            "vfd_step.png",
            "V/f drive, quill setpoint 5.2 -> 6.28 rad/s at 10 kN·m",
            &time,
            &[
                ("quill speed [rad/s]", &speeds, BLUE),
                ("electromagnetic torque [N·m]", &torque, RED),
                ("phase current i_a [A]", &current, BLACK),
            ],
        );
    }
    assert!(
        start_err.abs() < 0.01,
        "not settled at 5.2 before the step: {before}"
    );
    assert!(
        steady_err.abs() < 0.01 && worst / to < 0.01,
        "steady error {steady_err}, worst {worst}"
    );
    assert!(rise < 0.5, "rise time {rise} s");
    assert!(overshoot < 0.2, "overshoot {overshoot}");
    assert!(
        peak_torque <= params.vfd.torque_limit * 1.1,
        "torque limit not respected: {peak_torque}"
    );
}
