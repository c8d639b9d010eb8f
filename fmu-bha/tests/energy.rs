//! With damping and friction off the leapfrog keeps the mechanical energy of a BHA: bounded
//! second-order error, no drift. Criterion (issue 5): within 0.1 % over 1 s.

use fmu_bha::{Bha, Config, FrictionMode, MotorMode, TopBoundary};

fn undamped(mut c: Config) -> Config {
    c.joint_damping = 0.0;
    c.joint_rotational_damping = 0.0;
    c.fluid_lateral_damping = 0.0;
    c.fluid_axial_damping = 0.0;
    c.fluid_spin_damping = 0.0;
    c.wall.damping = 0.0;
    c.friction_mode = FrictionMode::Off;
    c.mud_motor.mode = MotorMode::None;
    c.top.axial_damping = 0.0;
    c.top.torsional_damping = 0.0;
    c.top.lateral_damping = 0.0;
    c.top.bending_damping = 0.0;
    c
}

/// Largest |E(t) − E(0)| / E(0) over `seconds` at the default communication step.
fn drift(bha: &mut Bha, seconds: f64) -> f64 {
    let e0 = bha.mechanical_energy();
    let h = 1e-4;
    let mut worst = 0.0f64;
    for _ in 0..(seconds / h).round() as usize {
        bha.step(h).expect("step");
        worst = worst.max((bha.mechanical_energy() - e0).abs() / e0);
    }
    worst
}

fn free_bha(cap: Option<f64>) -> Bha {
    // The Table 5.3 BHA floating free (no wall, no gravity, nothing at the top).
    let mut c = undamped(Config::default());
    c.wall_contact = false;
    c.gravity = 0.0;
    c.top.boundary = TopBoundary::Free;
    c.settle_at_start = false;
    c.max_internal_step = cap;
    Bha::new(&c).expect("valid")
}

#[test]
fn free_bha_keeps_its_energy_in_smooth_motion() {
    // Bent into a smooth 3-D shape (5 mm and 3 mm bows), spinning at 10 rad/s, drifting
    // sideways and downhole: the low modes a drilling BHA lives in, at the default step.
    let mut bha = free_bha(None);
    let length: f64 = bha.config().components.iter().map(|c| c.length).sum();
    let k = std::f64::consts::PI / length;
    for s in bha.state.bodies.iter_mut() {
        let z = s.position[2];
        let (x, dx) = (0.003 * (2.0 * k * z).sin(), 0.006 * k * (2.0 * k * z).cos());
        let (y, dy) = (0.005 * (k * z).sin(), 0.005 * k * (k * z).cos());
        s.position[0] = x;
        s.position[1] = y;
        s.attitude = fmu_bha::math::Quat::from_rotation_vector([-dy, dx, 0.0]);
        s.velocity = [0.1, 0.0, 0.05];
        s.angular_velocity = [0.0, 0.0, 10.0];
    }
    let d = drift(&mut bha, 1.0);
    eprintln!("free BHA, smooth motion, internal step {:.2e} s: max relative energy error over 1 s {:.2e}", bha.internal_step, d);
    assert!(d < 1e-3);
}

#[test]
fn free_bha_keeps_its_energy_when_every_mode_is_excited() {
    // Velocities that ignore the joints excite every mode up to the shear–rocking modes at
    // 1.2e4 rad/s. The energy error is O((hω)²) per mode (the joints implicit, issue 26: the
    // scheme keeps ½ pᵀ (M + h²K/4)⁻¹ p + U, so a stiff mode's kinetic energy reads off by
    // h²ω²/4 / (1 + h²ω²/4)): report it at this free BHA's own step (1e-3 s, nothing explicit
    // bounds it), require 0.1 % at 4e-5 s. Over longer runs it grows, as it did with the joints
    // explicit (4e-5 s: 2.3e-2 then, 2.1e-2 now, after 8 s at 2.5e-4 s communication steps).
    let kick = |bha: &mut Bha| {
        let n = bha.state.bodies.len();
        for (i, s) in bha.state.bodies.iter_mut().enumerate() {
            let x = i as f64 / n as f64;
            s.velocity = [
                0.3 * (3.0 * x).sin(),
                0.2 * (5.0 * x).cos(),
                0.05 * (7.0 * x).sin(),
            ];
            s.angular_velocity = [
                0.1 * (2.0 * x).cos(),
                -0.1 * x,
                10.0 + 2.0 * (4.0 * x).sin(),
            ];
        }
    };
    let mut bha = free_bha(None);
    let step = bha.internal_step;
    kick(&mut bha);
    let at_default = drift(&mut bha, 1.0);
    let mut bha = free_bha(Some(4e-5));
    kick(&mut bha);
    let at_half = drift(&mut bha, 1.0);
    eprintln!("free BHA, every mode excited: max relative energy error over 1 s {at_default:.2e} at h = {step:.2e} s, {at_half:.2e} at h = 4e-5 s");
    assert!(at_default < 3e-2);
    assert!(at_half < 1e-3);
}

#[test]
fn clamped_bha_falling_onto_the_wall_keeps_its_energy() {
    // Held at the top port, released from the hole axis in the horizontal hole: it falls
    // onto the (undamped) wall and bounces, spinning at 10 rad/s. The impacts on the 1e9 N/m
    // wall excite every mode, so (as above) at a quarter of the default step, 2e-5 s.
    let mut c = undamped(Config::default());
    c.settle_at_start = false;
    c.initial_spin = 10.0;
    c.max_internal_step = Some(2e-5);
    let mut bha = Bha::new(&c).expect("valid");
    bha.inputs.top_speed = 0.0;
    let d = drift(&mut bha, 1.0);
    eprintln!(
        "clamped BHA bouncing on the wall: max relative energy error over 1 s {:.2e}",
        d
    );
    assert!(d < 1e-3);
}
