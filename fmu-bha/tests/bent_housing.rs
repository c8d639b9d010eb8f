//! A bent-housing motor (1.5°, 1 m above the bit) with 6½" collars above, in an 8½" hole at
//! 30° under 40 kN WOB. Sliding at toolface 0 (the bit pointed to the high side), static: the
//! bit side force and the bit tilt against an independent beam-column solution with a kink
//! (`common::beam`). Rotating, in a vertical hole: the bit's side force turns with the housing
//! and averages out over a revolution.

mod common;

use common::beam::{self, PointContact, Section};
use common::relax;
use fmu_bha::{Bha, Component, Config, FrictionMode, Inputs, MotorMode};

const HOLE_RADIUS: f64 = 0.10795;
const BIT: (f64, f64) = (0.3, 0.2150); // length, OD
const HOUSING: (f64, f64, f64) = (8.05, 0.1714, 0.0889); // length, OD, ID: 23 bodies of 0.35 m
const COLLARS: (f64, f64, f64) = (20.0, 0.1651, 0.0714);
const BEND_DEG: f64 = 1.5;
const BEND_AT: f64 = 1.0; // the top of the second housing body
const WOB: f64 = 40e3;

fn bent(inclination_deg: f64, toolface: f64) -> Config {
    let mut c = Config {
        components: vec![
            Component::new("bit", BIT.0, 1, BIT.1, 0.0),
            Component::new("motor housing", HOUSING.0, 23, HOUSING.1, HOUSING.2),
            Component::new("collars", COLLARS.0, 80, COLLARS.1, COLLARS.2),
        ],
        wellbore_radius: HOLE_RADIUS,
        inclination: inclination_deg.to_radians(),
        friction_mode: FrictionMode::Off,
        ..Config::default()
    };
    c.mud_motor = fmu_bha::MudMotorConfig {
        mode: MotorMode::None,
        bend_angle: BEND_DEG.to_radians(),
        bend_position: BEND_AT,
        toolface,
        ..Default::default()
    };
    c.top.lateral_stiffness = Some(1e-3);
    c.top.bending_stiffness = Some(1e-3);
    c
}

fn start(cfg: &Config) -> Bha {
    Bha::with_inputs(
        cfg,
        Inputs {
            bit_force: WOB,
            mud_flow_rate: 0.0,
            ..Default::default()
        },
    )
    .expect("valid bent-housing BHA")
}

fn reference(cfg: &Config) -> beam::Solution {
    let m = &cfg.material;
    let pi = std::f64::consts::PI;
    let g = cfg.gravity * cfg.buoyancy_factor;
    let tube = |length: f64, od: f64, id: f64, touches: bool| Section {
        length,
        ei: m.youngs_modulus * pi / 64.0 * (od.powi(4) - id.powi(4)),
        weight: m.density * g * pi / 4.0 * (od * od - id * id),
        clearance: touches.then_some(HOLE_RADIUS - 0.5 * od),
    };
    beam::solve_kinked(
        &[
            tube(BIT.0, BIT.1, 0.0, false),
            tube(HOUSING.0, HOUSING.1, HOUSING.2, true),
            tube(COLLARS.0, COLLARS.1, COLLARS.2, true),
        ],
        // The tilted bit touches with its gauge, at the face.
        &[0.0].map(|x| PointContact {
            x,
            clearance: HOLE_RADIUS - 0.5 * BIT.1,
        }),
        &[(BEND_AT, BEND_DEG.to_radians())],
        cfg.inclination,
        WOB,
        0.025,
    )
}

#[test]
fn sliding_bent_motor_matches_the_kinked_beam_column_within_two_percent() {
    let cfg = bent(30.0, 0.0);
    let mut bha = start(&cfg);
    relax(&mut bha, 3.0, 15.0);
    let early = bha.outputs.bodies[0].contact_force;
    relax(&mut bha, 1.0, 15.0);
    let bit = bha.outputs.bodies[0];
    let r0 = bha.state.bodies[0].attitude.to_matrix();
    let tilt = r0[1][2].atan2(r0[2][2]);

    let r = reference(&cfg);
    let at_bit =
        r.x.iter()
            .position(|x| (x - 0.5 * BIT.0).abs() < 1e-7)
            .expect("bit node");
    let ref_force = r.reaction_between(0.0, BIT.0);
    let ref_tilt = r.slope[at_bit];
    let err = |a: f64, b: f64| (a - b) / b;
    let touching: Vec<String> =
        r.x.iter()
            .zip(&r.side)
            .filter(|(_, s)| **s != 0)
            .map(|(x, s)| format!("{x:.2}{}", if *s > 0 { "L" } else { "H" }))
            .take(8)
            .collect();
    eprintln!(
        "bit side force {:.1} N (reference {ref_force:.1} N on the {} side, {:+.2} %; {:.1e} change over the last 1 s), bit tilt {:.4}° (reference {:.4}°, {:+.2} %); reference touches at {touching:?}",
        bit.contact_force,
        if r.side[0] < 0 { "high" } else { "low" },
        100.0 * err(bit.contact_force, ref_force),
        (bit.contact_force - early) / bit.contact_force,
        tilt.to_degrees(),
        ref_tilt.to_degrees(),
        100.0 * err(tilt, ref_tilt),
    );
    assert!(((bit.contact_force - early) / bit.contact_force).abs() < 1e-3);
    assert!(err(bit.contact_force, ref_force).abs() < 0.02);
    assert!(err(tilt, ref_tilt).abs() < 0.02);
}

#[test]
fn rotating_bent_motor_side_force_turns_with_the_housing() {
    let mut cfg = bent(0.0, 0.0);
    // Vertical: the string above holds the top on the hole axis (a free top would drift
    // round the hole with nothing to centre it).
    cfg.top.lateral_stiffness = None;
    cfg.top.bending_stiffness = None;
    let mut bha = start(&cfg);
    relax(&mut bha, 1.5, 15.0);
    let speed = 3.0;
    let n = bha.state.bodies.len();
    bha.inputs.top_angle = bha.state.bodies[n - 1].spin_angle;
    // The string spun up over 1 s (a step in speed would ring the BHA's bending modes), a
    // revolution to settle into the turning, then two averaged.
    let h = 1e-4;
    let period = std::f64::consts::TAU / speed;
    for k in 0..((1.0 + period) / h) as usize {
        bha.inputs.top_speed = speed * (k as f64 * h).min(1.0);
        bha.step(h).expect("step");
    }
    let (mut sum, mut magnitude, mut samples) = ([0.0, 0.0], 0.0, 0);
    let (mut turned, mut last) = (0.0, None::<f64>);
    for _ in 0..(2.0 * period / h).round() as usize {
        bha.step(h).expect("step");
        let b = bha.outputs.bodies[0];
        if b.contact_force > 0.0 {
            let (ux, uy) = (b.x / b.radial_offset, b.y / b.radial_offset);
            sum[0] += b.contact_force * ux;
            sum[1] += b.contact_force * uy;
            let angle = uy.atan2(ux);
            if let Some(prev) = last {
                let mut d = angle - prev;
                d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
                turned += d;
            }
            last = Some(angle);
        }
        magnitude += b.contact_force;
        samples += 1;
    }
    let mean = [sum[0] / samples as f64, sum[1] / samples as f64];
    let magnitude = magnitude / samples as f64;
    let ratio = mean[0].hypot(mean[1]) / magnitude;
    eprintln!(
        "rotating at {speed} rad/s: bit side force {magnitude:.1} N on average, its mean vector {:.1} N ({:.2} % of it); the contact turned {:.3} revolutions in 2",
        mean[0].hypot(mean[1]),
        100.0 * ratio,
        turned / std::f64::consts::TAU
    );
    assert!(magnitude > 100.0, "the bit is pushed into the wall");
    assert!(ratio < 0.05);
    assert!((turned / std::f64::consts::TAU - 2.0).abs() < 0.05);
}
