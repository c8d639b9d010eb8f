//! Joint stresses and fatigue on a horizontal 5 m collar cantilevered from the port, bent by its
//! own weight in air: the bending moment at a section a metres from the free end is w a²/2
//! (statics, exact for the lumped bodies too: their centres are the midpoints), so the
//! bending stress is w a²/2 · c / I; turning the bent cantilever at a steady speed gives every
//! fibre one cycle of that amplitude a revolution, so Miner's sum is N / N_f. A sensor half
//! way along reads gravity (−g, the specific force of a gauge at rest) turning backwards in
//! the collar's frame at the spin speed.

mod common;

use common::{no_motor, relax};
use fmu_bha::{fatigue::SnCurve, Bha, Component, Config, FrictionMode, Inputs, SensorSpec};

const OD: f64 = 0.1651;
const ID: f64 = 0.0714;
const LENGTH: f64 = 5.0;
const BODIES: usize = 20;

fn cantilever() -> Config {
    Config {
        components: vec![Component::new("collar", LENGTH, BODIES, OD, ID)],
        wellbore_radius: 0.5,
        inclination: std::f64::consts::FRAC_PI_2,
        buoyancy_factor: 1.0,
        wall_contact: false,
        friction_mode: FrictionMode::Off,
        mud_motor: no_motor(),
        settle_at_start: false,
        sensors: vec![SensorSpec {
            name: "gauge".into(),
            distance_from_bit: 2.5,
        }],
        // Well below the 39 MPa at the clamp, so every revolution counts.
        fatigue: SnCurve {
            endurance_limit: 10e6,
            cycles_at_endurance: 1e7,
            exponent: 5.0,
        },
        ..Config::default()
    }
}

#[test]
fn bending_stress_is_m_c_over_i_rotating_bend_damage_is_n_over_n_f_and_the_gauge_reads_g() {
    let cfg = cantilever();
    let mut bha = Bha::with_inputs(
        &cfg,
        Inputs {
            mud_flow_rate: 0.0,
            ..Default::default()
        },
    )
    .expect("valid cantilever");
    relax(&mut bha, 3.0, 40.0);
    let m = &cfg.material;
    let pi = std::f64::consts::PI;
    let (area, second) = (
        pi / 4.0 * (OD * OD - ID * ID),
        pi / 64.0 * (OD.powi(4) - ID.powi(4)),
    );
    let w = m.density * area * cfg.gravity;
    let dz = LENGTH / BODIES as f64;
    let mut worst: f64 = 0.0;
    for (j, out) in bha.outputs.joints.iter().enumerate() {
        let a = (j + 1) as f64 * dz;
        let want = w * a * a / 2.0 * (0.5 * OD) / second;
        let err = (out.bending_stress - want) / want;
        worst = worst.max(err.abs());
        assert!(
            err.abs() < 1e-4,
            "joint {j}: {} vs {want}",
            out.bending_stress
        );
    }
    let clamp = bha.outputs.joints.len() - 1;
    let sigma = bha.outputs.joints[clamp].bending_stress;
    eprintln!(
        "bending stress = w a²/2 · c/I at every joint within {:.1e} (at the top joint {:.2} MPa)",
        worst,
        sigma / 1e6
    );

    let at_rest = bha.outputs.sensors[0];
    let g = cfg.gravity;
    assert!(
        (at_rest.acceleration_tangential - g).abs() < 1e-3 * g,
        "{at_rest:?}"
    );
    assert!(at_rest.acceleration_lateral.abs() < 1e-3 * g);
    assert!(at_rest.acceleration_axial.abs() < 1e-2 * g);

    // Turn it at 20 rad/s for 30 revolutions.
    let speed = 20.0;
    for s in &mut bha.state.bodies {
        s.angular_velocity[2] = speed;
    }
    bha.inputs.top_angle = bha.state.bodies[BODIES - 1].spin_angle;
    bha.inputs.top_speed = speed;
    let before = bha.outputs.joints[clamp].fatigue_damage;
    let turns = 30.0;
    let angle0 = bha.state.bodies[BODIES - 1].spin_angle;
    let h = 1e-4;
    let steps = (turns * std::f64::consts::TAU / speed / h).round() as usize;
    let (mut magnitude, mut unwrapped, mut last, mut samples) = (0.0, 0.0, None, 0);
    for k in 0..steps {
        bha.step(h).expect("step");
        let s = bha.outputs.sensors[0];
        if k >= steps / 2 {
            // The gravity reading's angle in the collar frame, unwrapped over the second half.
            let angle = s.acceleration_tangential.atan2(s.acceleration_lateral);
            if let Some(prev) = last {
                let mut d: f64 = angle - prev;
                d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
                unwrapped += d;
            }
            last = Some(angle);
            magnitude += s.acceleration_lateral.hypot(s.acceleration_tangential);
            samples += 1;
        }
    }
    let magnitude = magnitude / samples as f64;
    let rate = unwrapped / ((samples - 1) as f64 * h);
    eprintln!(
        "sensor: |lateral, tangential| {magnitude:.4} m/s² (g {g}), reading turns at {rate:.4} rad/s (spin {speed}), speed {:.4}",
        bha.outputs.sensors[0].speed
    );
    assert!((magnitude - g).abs() < 0.01 * g);
    assert!((rate + speed).abs() < 0.01 * speed);
    assert!((bha.outputs.sensors[0].speed - speed).abs() < 0.01 * speed);
    let n = (bha.state.bodies[BODIES - 1].spin_angle - angle0) / std::f64::consts::TAU;
    let d = bha.outputs.joints[clamp].fatigue_damage - before;
    let want = n / cfg.fatigue.cycles_to_failure(sigma);
    let err = (d - want) / want;
    eprintln!(
        "rotating bend: {n:.3} revolutions, Miner {d:.5e}, N/N_f {want:.5e} ({:+.2} %)",
        100.0 * err
    );
    // Within the last half revolution the residue does not yet hold, plus 1 %.
    assert!(err.abs() < 0.5 / turns + 0.01, "{err}");
}
