//! A pendulum BHA (bit, 9 m of 6½" collar, a near-gauge stabiliser, collars above) resting on
//! the low side of a 30° 8½" hole under 40 kN WOB, static: the bit side force, the stabiliser
//! reaction and the tangency point above the stabiliser against an independent beam-column
//! solution (`common::beam`: continuous Euler–Bernoulli beam, rigid wall, active set).

mod common;

use common::beam::{self, PointContact, Section};
use common::{no_motor, relax};
use fmu_bha::{Bha, Blades, Component, ComponentKind, Config, FrictionMode, Inputs};

const HOLE_RADIUS: f64 = 0.10795; // 8½"
const BIT_OD: f64 = 0.2150;
const COLLAR_OD: f64 = 0.1651; // 6½" × 2 13/16"
const COLLAR_ID: f64 = 0.0714;
const BLADE_OD: f64 = 0.2150;
const INCLINATION_DEG: f64 = 30.0;
const WOB: f64 = 40e3;
/// Bit, collar below the stabiliser, stabiliser (blades centred), collars above [m].
const BIT_LENGTH: f64 = 0.3;
const LOWER: f64 = 9.0;
const STAB: f64 = 1.2;
const BLADE: f64 = 0.4;
const UPPER: f64 = 27.0;

fn pendulum() -> Config {
    let mut cfg = Config {
        components: vec![
            Component::new("bit", BIT_LENGTH, 1, BIT_OD, 0.0),
            Component::new("collar", LOWER, 36, COLLAR_OD, COLLAR_ID),
            Component {
                kind: ComponentKind::Stabiliser(Blades::new(BLADE_OD, BLADE)),
                ..Component::new("stabiliser", STAB, 4, COLLAR_OD, COLLAR_ID)
            },
            Component::new("collars", UPPER, 108, COLLAR_OD, COLLAR_ID),
        ],
        wellbore_radius: HOLE_RADIUS,
        inclination: INCLINATION_DEG.to_radians(),
        friction_mode: FrictionMode::Off,
        mud_motor: no_motor(),
        settle_at_start: false,
        ..Config::default()
    };
    // The top lies on the wall like the rest: no lateral or bending hold at the port.
    cfg.top.lateral_stiffness = Some(1e-3);
    cfg.top.bending_stiffness = Some(1e-3);
    cfg
}

/// Dynamic relaxation: 1 ms steps, velocities decayed at `rate` per second.
/// Distance of body i's centre from the bit face [m].
fn from_face(bha: &Bha, i: usize) -> f64 {
    let face = bha.state.bodies[0].position[2] + bha.body_props()[0].half_length;
    face - bha.state.bodies[i].position[2]
}

fn reference(cfg: &Config) -> beam::Solution {
    let m = &cfg.material;
    let pi = std::f64::consts::PI;
    let g = cfg.gravity * cfg.buoyancy_factor;
    let tube = |length: f64, od: f64, id: f64, clearance: Option<f64>| Section {
        length,
        ei: m.youngs_modulus * pi / 64.0 * (od.powi(4) - id.powi(4)),
        weight: m.density * g * pi / 4.0 * (od * od - id * id),
        clearance,
    };
    let collar = |l| tube(l, COLLAR_OD, COLLAR_ID, Some(HOLE_RADIUS - 0.5 * COLLAR_OD));
    let mandrel = 0.5 * (STAB - BLADE);
    beam::solve(
        &[
            tube(BIT_LENGTH, BIT_OD, 0.0, None),
            collar(LOWER),
            collar(mandrel),
            Section {
                clearance: Some(HOLE_RADIUS - 0.5 * BLADE_OD),
                ..collar(BLADE)
            },
            collar(mandrel),
            collar(UPPER),
        ],
        &[PointContact {
            x: 0.5 * BIT_LENGTH,
            clearance: HOLE_RADIUS - 0.5 * BIT_OD,
        }],
        cfg.inclination,
        WOB,
        0.02,
    )
}

#[test]
fn pendulum_bha_matches_the_beam_column_within_two_percent() {
    let cfg = pendulum();
    let mut bha = Bha::with_inputs(
        &cfg,
        Inputs {
            bit_force: WOB,
            mud_flow_rate: 0.0,
            ..Default::default()
        },
    )
    .expect("valid pendulum BHA");
    relax(&mut bha, 3.0, 15.0);
    let early = bha.outputs.bodies[0].contact_force;
    relax(&mut bha, 1.0, 15.0);
    let out = &bha.outputs.bodies;
    let bit = out[0].contact_force;
    let stab_bodies = 37..41;
    let stab: f64 = stab_bodies.clone().map(|i| out[i].contact_force).sum();
    let tangent = (41..out.len())
        .find(|&i| out[i].contact_force > 0.0)
        .expect("the collars above touch");
    let stab_centre = BIT_LENGTH + LOWER + 0.5 * STAB;
    let model_tangency = from_face(&bha, tangent) - stab_centre;

    let r = reference(&cfg);
    let ref_bit = r.reaction[r
        .x
        .iter()
        .position(|x| (x - 0.5 * BIT_LENGTH).abs() < 1e-7)
        .expect("bit node")];
    let blades = stab_centre - 0.5 * BLADE..stab_centre + 0.5 * BLADE;
    let ref_stab = r.reaction_between(blades.start, blades.end);
    let ref_tangency = r
        .first_contact_above(BIT_LENGTH + LOWER + STAB)
        .expect("reference tangency")
        - stab_centre;
    let err = |a: f64, b: f64| (a - b) / b;
    eprintln!(
        "bit side force {bit:.1} N (reference {ref_bit:.1} N, {:+.2} %; {:.1e} change over the last 1 s), stabiliser {stab:.1} N (reference {ref_stab:.1} N, {:+.2} %), tangency {model_tangency:.3} m above the stabiliser (reference {ref_tangency:.3} m, {:+.2} %), internal step {:.2e} s",
        100.0 * err(bit, ref_bit),
        (bit - early) / bit,
        100.0 * err(stab, ref_stab),
        100.0 * err(model_tangency, ref_tangency),
        bha.internal_step,
    );
    assert!(((bit - early) / bit).abs() < 1e-3, "not at rest");
    assert!(err(bit, ref_bit).abs() < 0.02);
    assert!(err(stab, ref_stab).abs() < 0.02);
    assert!(err(model_tangency, ref_tangency).abs() < 0.02);
}
