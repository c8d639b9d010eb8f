//! Shared test rigs.
#![allow(dead_code)]

pub mod beam;
pub mod buckling;

use fmu_bha::{Bha, Component, Config, FrictionMode, Material, MotorMode, MudMotorConfig};

/// Table 5.1 pipe: OD 0.1016, ID 0.08484, 7850 kg/m³, E 2.1e11.
pub const OD: f64 = 0.1016;
pub const ID: f64 = 0.08484;
pub const E: f64 = 2.1e11;
pub const RHO: f64 = 7850.0;
pub const NU: f64 = 0.3;

/// The thesis's 10 m drill-pipe cantilever (§5.2.2): clamped at the top connection, free at
/// the "bit" end, no wall, no gravity, no motor.
pub fn cantilever(bodies: usize) -> Config {
    Config {
        components: vec![Component::new("pipe", 10.0, bodies, OD, ID)],
        material: Material {
            youngs_modulus: E,
            shear_modulus: E / (2.0 * (1.0 + NU)),
            density: RHO,
            poisson_ratio: NU,
        },
        wellbore_radius: 0.5,
        gravity: 0.0,
        wall_contact: false,
        friction_mode: FrictionMode::Off,
        mud_motor: no_motor(),
        settle_at_start: false,
        ..Config::default()
    }
}

/// No mud motor: the BHA turns with its top.
pub fn no_motor() -> MudMotorConfig {
    MudMotorConfig {
        mode: MotorMode::None,
        ..Default::default()
    }
}

/// Dynamic relaxation to a static equilibrium: 1 ms steps, every body's velocities decayed at
/// `rate` per second after each.
pub fn relax(bha: &mut Bha, seconds: f64, rate: f64) {
    let h = 1e-3;
    let decay = (-rate * h).exp();
    for _ in 0..(seconds / h).round() as usize {
        bha.step(h).expect("step");
        for s in &mut bha.state.bodies {
            s.velocity = s.velocity.map(|v| v * decay);
            s.angular_velocity = s.angular_velocity.map(|v| v * decay);
        }
    }
}

/// Area and second moment of the Table 5.1 pipe.
pub fn section() -> (f64, f64) {
    let pi = std::f64::consts::PI;
    (
        pi / 4.0 * (OD * OD - ID * ID),
        pi / 64.0 * (OD.powi(4) - ID.powi(4)),
    )
}
