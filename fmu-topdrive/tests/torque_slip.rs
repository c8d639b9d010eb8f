//! Steady-state torque–slip of the α-β motor model against the equivalent circuit.

mod common;

use fmu_topdrive::integrator::rk4_step;
use fmu_topdrive::motor::{self, MotorParams};
use fmu_topdrive::supply::{clarke, phase_voltages};

/// Electromagnetic torque of the α-β model with the rotor held at slip `s` on the rated DOL
/// supply, averaged over the last 10 supply cycles after 2 s (the electrical transients have
/// died out by then: slowest ≈ σL_r/R_r ≈ 34 ms).
fn simulated_torque_at_slip(m: &MotorParams, s: f64, h: f64) -> f64 {
    let rotor_speed = (1.0 - s) * m.synchronous_speed();
    let mut flux = [0.0; 4];
    let settle = (2.0 / h).round() as usize;
    let average_over = (10.0 * 2.0 * std::f64::consts::PI / m.rated_frequency / h).round() as usize;
    let mut sum = 0.0;
    for k in 0..settle + average_over {
        rk4_step(&mut flux, k as f64 * h, h, |t, f| {
            let (va, vb) = clarke(phase_voltages(m.rated_voltage, m.rated_frequency * t));
            let i = motor::currents(m, f);
            motor::flux_derivatives(m, f, &i, va, vb, rotor_speed)
        });
        if k >= settle {
            sum += motor::electromagnetic_torque(m, &flux, &motor::currents(m, &flux));
        }
    }
    sum / average_over as f64
}

#[test]
fn torque_slip_matches_equivalent_circuit_within_2_percent() {
    let m = MotorParams::default();
    for s in [0.005, 0.01, 0.02, 0.05, 0.20] {
        let sim = simulated_torque_at_slip(&m, s, 1e-4);
        let ec = common::equivalent_circuit_torque(&m, s);
        let err = (sim - ec) / ec;
        println!("slip {:5.1} %: simulated {sim:9.2} N·m, equivalent circuit {ec:9.2} N·m, error {:+.4} %", s * 100.0, err * 100.0);
        assert!(err.abs() < 0.02, "slip {s}: {sim} vs {ec}");
    }
}

/// Why the internal step is 1e-4 s: the torque error of RK4 against the equivalent circuit as
/// the step grows (printed; the bound asserted is the one the default step must meet).
#[test]
fn internal_step_accuracy() {
    let m = MotorParams::default();
    let s = 0.01;
    let ec = common::equivalent_circuit_torque(&m, s);
    for h in [1e-4, 2.5e-4, 5e-4, 1e-3, 2e-3] {
        let err = (simulated_torque_at_slip(&m, s, h) - ec) / ec;
        println!(
            "internal step {h:.1e} s: torque error at 1 % slip {:+.5} %",
            err * 100.0
        );
        if h <= 1e-4 {
            assert!(err.abs() < 1e-4, "h {h}: {err}");
        }
    }
}
