//! The two lateral excitations, each against the closed form of the momentum it feeds into a
//! free BHA (no wall, gravity, mud or top connection, bit and housing turning steadily): the
//! only external lateral force is the excitation, so the assembly's lateral momentum must be its
//! time integral, P(t) = F/Ω (sin Ωt, 1 − cos Ωt) for a force of size F turning at rate Ω from
//! the x axis. That checks size, rate, phase and sense of rotation at once.

use fmu_bha::{Bha, Config, TopBoundary};

const H: f64 = 1e-4;

/// Bit + 8 m motor housing, floating, every body spinning at `spin`, the bit `motor` faster.
fn free_bit_and_housing(spin: f64, motor: f64, tune: impl FnOnce(&mut Config)) -> Bha {
    let mut c = Config::default();
    c.components.truncate(2);
    c.wall_contact = false;
    c.gravity = 0.0;
    c.fluid_lateral_damping = 0.0;
    c.fluid_axial_damping = 0.0;
    c.fluid_spin_damping = 0.0;
    c.top.boundary = TopBoundary::Free;
    c.settle_at_start = false;
    c.initial_spin = spin;
    c.mud_motor.speed = motor;
    tune(&mut c);
    let mut bha = Bha::new(&c).expect("valid");
    // The motor already at its speed: its spring and damper then carry no torque.
    bha.state.bodies[0].angular_velocity[2] = spin + motor;
    bha
}

/// Worst |P − F/Ω (sin Ωt, 1 − cos Ωt)| over `steps`, relative to the amplitude F/|Ω|.
fn worst_momentum_error(bha: &mut Bha, force: f64, rate: f64, steps: usize) -> f64 {
    let mut worst = 0.0f64;
    for k in 1..=steps {
        bha.step(H).expect("step");
        let p = bha
            .state
            .bodies
            .iter()
            .zip(bha.body_props())
            .fold([0.0; 2], |p, (s, b)| {
                [p[0] + b.mass * s.velocity[0], p[1] + b.mass * s.velocity[1]]
            });
        let a = rate * k as f64 * H;
        let expected = [force / rate * a.sin(), force / rate * (1.0 - a.cos())];
        let error = (p[0] - expected[0]).hypot(p[1] - expected[1]);
        worst = worst.max(error / (force / rate).abs());
    }
    worst
}

/// Power-section rotor nutation, m e Ω² with Ω = spin − n × motor speed (4 lobes, 5.2 rad/s
/// housing, 13.7 rad/s motor: Ω = −49.6 rad/s, backward).
#[test]
fn rotor_nutation_pushes_the_housing_with_m_e_orbit_rate_squared() {
    let (rotor_mass, e, lobes, spin, motor) = (65.0, 0.004, 4, 5.2, 13.7);
    let mut bha = free_bit_and_housing(spin, motor, |c| {
        c.mud_motor.rotor_mass = rotor_mass;
        c.mud_motor.rotor_eccentricity = e;
        c.mud_motor.rotor_lobes = lobes;
        c.mud_motor.power_section_length = 4.0;
    });
    let rate = spin - f64::from(lobes) * motor;
    let worst = worst_momentum_error(&mut bha, rotor_mass * e * rate * rate, rate, 5_000);
    eprintln!("rotor nutation: worst momentum error {worst:.2e} of the amplitude");
    assert!(worst < 5e-3, "worst relative momentum error {worst}");
}

/// Bit imbalance, a fraction of WOB turning with the bit (Ω = 18.9 rad/s, forward).
#[test]
fn bit_imbalance_turns_with_the_bit_in_proportion_to_wob() {
    let (imbalance, wob, spin, motor) = (0.02, 50e3, 5.2, 13.7);
    let mut bha = free_bit_and_housing(spin, motor, |c| c.bit_imbalance = imbalance);
    bha.inputs.bit_force = wob;
    let worst = worst_momentum_error(&mut bha, imbalance * wob, spin + motor, 5_000);
    eprintln!("bit imbalance: worst momentum error {worst:.2e} of the amplitude");
    assert!(worst < 5e-3, "worst relative momentum error {worst}");
}
