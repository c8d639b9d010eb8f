//! Thesis §5.4: a 100 m drill pipe (50 bodies) in a horizontal hole, turning at 16 rad/s under
//! a growing axial load, goes straight → sinusoidal (snaking) → helical (whirling); the thesis
//! has 150 kN snaking and 200 kN whirling with about six coils. Here the load grows slowly
//! (25 kN/s) from the bit end while the top connection holds the pipe axially and turns it.
//! Measured (this test, printed): snaking from ≈61 kN, the first full coil at ≈152 kN, 2.8
//! coils at 200 kN; at 150 kN the pipe snakes (contact line swinging ≈170° along the pipe).
//! The post-buckling path is chaotic: the onsets move with the internal step by ~1 kN, the coil
//! count at 200 kN more: 2.25 ± 0.03 with the internal step capped anywhere from 3e-5 to
//! 1.2e-4 s (one 1.96), and so with the torsional dampers explicit, as before issue 14, from
//! 3e-5 to 5.5e-5 s; at the default step 2.8 (1.4e-4 s), 1.9 at 1.3e-4 s, and 3.5 at the
//! 6.2e-5 s the explicit dampers allowed.
//!
//! Reference loads for this pipe (Table 5.1 section, in air, hole radius 0.1 m, clearance
//! r_c = 0.0492 m, w = 189 N/m): Dawson–Paslay sinusoidal 2√(EIw/r_c) = 93 kN; helical
//! 2√2·√(EIw/r_c) = 132 kN (Chen) to 3.66·√(EIw/r_c) = 170 kN (Wu & Juvkam-Wold, loading).

mod common;

use fmu_bha::{Bha, Component, Config, FrictionMode, Material, MotorMode};

const SPEED: f64 = 16.0;
const RATE: f64 = 25e3;

fn pipe() -> Config {
    let mut c = Config {
        components: vec![Component::new(
            "drill pipe",
            100.0,
            50,
            common::OD,
            common::ID,
        )],
        material: Material {
            youngs_modulus: common::E,
            shear_modulus: common::E / (2.0 * (1.0 + common::NU)),
            density: common::RHO,
            poisson_ratio: common::NU,
        },
        wellbore_radius: 0.1,
        buoyancy_factor: 1.0,
        friction_mode: FrictionMode::Separate,
        ..Config::default()
    };
    c.mud_motor.mode = MotorMode::None;
    c
}

/// Shape of the pipe: angle of each body from the low side, unwrapped along the pipe.
fn angles_from_low_side(bha: &Bha) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(bha.outputs.bodies.len());
    for b in &bha.outputs.bodies {
        let a = b.x.atan2(-b.y);
        let unwrapped = match out.last() {
            Some(&prev) => {
                prev + (a - prev + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI
            }
            None => a,
        };
        out.push(unwrapped);
    }
    out
}

#[derive(Debug, Default)]
struct Onsets {
    snaking: Option<f64>,
    helical: Option<f64>,
    coils_at_200kn: f64,
    spread_at_150kn: f64,
}

fn ramp() -> Onsets {
    let mut bha = Bha::new(&pipe()).expect("valid pipe");
    for s in &mut bha.state {
        s.angular_velocity[2] = SPEED;
    }
    bha.inputs.top_speed = SPEED;
    let h = 1e-3;
    let mut on = Onsets::default();
    let steps = (250e3 / RATE / h) as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        bha.inputs.top_angle = SPEED * t;
        let load = RATE * t;
        bha.inputs.bit_force = load;
        bha.step(h).expect("step");
        if k % 10 != 0 {
            continue;
        }
        // Skip the two bodies at each end (held by the connection / loaded at the bit).
        let a = angles_from_low_side(&bha);
        let inner = &a[2..a.len() - 2];
        let (lo, hi) = inner
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        let spread = hi - lo;
        let high_side = bha.outputs.bodies.iter().filter(|b| b.y > 0.0).count();
        if k % 1000 == 0 {
            eprintln!("{:6.0} kN: angle spread along the pipe {:6.1}°, bodies above the axis {high_side:2}", load / 1e3, spread.to_degrees());
        }
        if on.snaking.is_none() && spread > 40f64.to_radians() {
            on.snaking = Some(load);
        }
        // Helical: the pipe winds a full turn round the hole.
        if on.helical.is_none() && spread > std::f64::consts::TAU {
            on.helical = Some(load);
        }
        if (load - 150e3).abs() < 0.5 * RATE * h * 10.0 {
            on.spread_at_150kn = spread;
        }
        if (load - 200e3).abs() < 0.5 * RATE * h * 10.0 {
            on.coils_at_200kn = spread / std::f64::consts::TAU;
        }
    }
    on
}

#[test]
fn straight_then_snaking_then_helical() {
    let on = ramp();
    eprintln!("{on:?}");
    let snake = on.snaking.expect("snakes");
    let helix = on.helical.expect("coils");
    // Snaking (a ≥ 40° wave of the contact line along the pipe) well before 150 kN, a full coil
    // within the Chen … Wu–Juvkam-Wold band (and by 200 kN), more than one and a half coils at
    // 200 kN (the chaotic path spreads the count, module doc).
    assert!(snake < 150e3 && snake < helix, "{on:?}");
    assert!((120e3..=200e3).contains(&helix), "{on:?}");
    assert!((1.5..=8.0).contains(&on.coils_at_200kn), "{on:?}");
}
