//! The buckling rig of thesis §5.4, shared by `tests/buckling.rs` and
//! `examples/buckling_mesh.rs`: the Table 5.1 drill pipe, 100 m, in a horizontal 0.2 m hole in
//! air, turned at 16 rad/s by the top connection (which also holds it axially and on the hole
//! axis) and pushed at the bit end by a load growing at a constant rate.
//!
//! How the shape is read, in physical units whatever the mesh: the angle of each body centre
//! round the hole from the low side, unwrapped along the pipe, within the part of the pipe
//! more than [`FROM_ENDS`] from either end. Snaking: that angle spans more than
//! [`SNAKING_SPAN`]; the first full coil: it spans a full turn.

use fmu_bha::{Bha, Component, Config, FrictionMode, Material, MotorMode};

pub const LENGTH: f64 = 100.0;
pub const OD: f64 = 0.1016;
pub const ID: f64 = 0.08484;
pub const E: f64 = 2.1e11;
pub const RHO: f64 = 7850.0;
pub const NU: f64 = 0.3;
pub const HOLE_RADIUS: f64 = 0.1;
pub const SPEED: f64 = 16.0;
/// The free end snakes first, at its own lower load; its disturbance decays along the pipe
/// over (4 EI r_c / w)^¼ = 4.9 m (a beam on the gravity's foundation w / r_c), so 20 m from
/// either end the pipe is the long pipe the formulas are for.
pub const FROM_ENDS: f64 = 20.0;
pub const SNAKING_SPAN: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// The pipe in `bodies` equal bodies, touching the wall at its body ends or (the thesis, eq
/// 5.15) at its body centres.
pub fn pipe(bodies: usize, contact_at_ends: bool) -> Config {
    let mut c = Config {
        components: vec![Component::new("drill pipe", LENGTH, bodies, OD, ID)],
        material: Material {
            youngs_modulus: E,
            shear_modulus: E / (2.0 * (1.0 + NU)),
            density: RHO,
            poisson_ratio: NU,
        },
        wellbore_radius: HOLE_RADIUS,
        buoyancy_factor: 1.0,
        friction_mode: FrictionMode::Separate,
        tube_contact_at_ends: contact_at_ends,
        ..Config::default()
    };
    c.mud_motor.mode = MotorMode::None;
    c
}

/// The closed forms for this pipe (EI, w in air, r_c = r_w − r_o): Dawson & Paslay's sinusoidal
/// onset 2 √(EI w / r_c) (SPE 11167, 1984, horizontal: sin θ = 1), Chen, Lin & Cheatham's
/// helical onset 2√2 √(EI w / r_c) (SPE 19176, 1990) and Wu & Juvkam-Wold's fully developed
/// helix on loading 2 (2√2 − 1) √(EI w / r_c) (J. Energy Resour. Technol. 115, 1993) [N].
pub fn formulas() -> [f64; 3] {
    let pi = std::f64::consts::PI;
    let ei = E * pi / 64.0 * (OD.powi(4) - ID.powi(4));
    let w = RHO * pi / 4.0 * (OD * OD - ID * ID) * 9.81;
    let scale = (ei * w / (HOLE_RADIUS - 0.5 * OD)).sqrt();
    [
        2.0 * scale,
        2.0 * 2f64.sqrt() * scale,
        2.0 * (2.0 * 2f64.sqrt() - 1.0) * scale,
    ]
}

#[derive(Debug, Default)]
pub struct Onsets {
    /// Loads at the bit end [N].
    pub snaking: Option<f64>,
    pub first_coil: Option<f64>,
    /// Turns round the hole within the window at the last load [-].
    pub coils_at_end: f64,
    pub internal_step: f64,
}

/// Spin the pipe up and let it settle at its friction angle, then ramp the load at `rate`
/// [N/s] up to `until` [N] (or until the first coil when `stop_at_coil`).
pub fn ramp(config: &Config, rate: f64, until: f64, stop_at_coil: bool) -> Onsets {
    let mut bha = Bha::new(config).expect("valid pipe");
    for s in &mut bha.state.bodies {
        s.angular_velocity[2] = SPEED;
    }
    bha.inputs.top_speed = SPEED;
    let h: f64 = 1e-3;
    // Switched on at once, the kinetic friction would throw the pipe up the wall and leave it
    // swinging about the friction angle (period 2π √(r_c / g) = 0.45 s), damped only by the
    // fluid dampers of each body, so by different amounts at different body counts. A
    // critical velocity decay on the lateral motion for 2 s starts the ramp from rest there.
    let decay = (-40.0 * h).exp();
    for _ in 0..2000 {
        bha.step(h).expect("step");
        for s in &mut bha.state.bodies {
            s.velocity[0] *= decay;
            s.velocity[1] *= decay;
            s.angular_velocity[0] *= decay;
            s.angular_velocity[1] *= decay;
        }
    }
    let mut on = Onsets {
        internal_step: bha.internal_step,
        ..Default::default()
    };
    let dz = LENGTH / config.body_count() as f64;
    let inside: Vec<usize> = (0..config.body_count())
        .filter(|&i| {
            let z = (i as f64 + 0.5) * dz;
            z > FROM_ENDS && z < LENGTH - FROM_ENDS
        })
        .collect();
    let steps = (until / rate / h).round() as usize;
    let mut angles: Vec<f64> = Vec::with_capacity(inside.len());
    for k in 1..=steps {
        let load = rate * k as f64 * h;
        bha.inputs.bit_force = load;
        bha.step(h).expect("step");
        // Sampled every 10 ms: 0.05 kN at 5 kN/s.
        if k % 10 != 0 && k != steps {
            continue;
        }
        angles.clear();
        for &i in &inside {
            let b = &bha.outputs.bodies[i];
            let a = b.x.atan2(-b.y);
            angles.push(match angles.last() {
                Some(&prev) => {
                    prev + (a - prev + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI
                }
                None => a,
            });
        }
        let (lo, hi) = angles
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        let span = hi - lo;
        on.coils_at_end = span / std::f64::consts::TAU;
        if on.snaking.is_none() && span > SNAKING_SPAN {
            on.snaking = Some(load);
        }
        if on.first_coil.is_none() && span > std::f64::consts::TAU {
            on.first_coil = Some(load);
            if stop_at_coil {
                break;
            }
        }
    }
    on
}
