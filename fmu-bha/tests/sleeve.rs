//! A non-rotating sleeve carries side force with little torque. A stiff 2 m assembly pinned on
//! the hole axis at its top, lying on one 0.8 m sleeve (or, for comparison, stabiliser blades
//! of the same diameter) in a horizontal hole, turned at 5 rad/s: the torque to turn it is the
//! sleeve bearing's μ_b F_n r_b (r_b the mandrel's radius), not the wall's μ_k F_n r_blade.

mod common;

use common::no_motor;
use fmu_bha::{Bha, Blades, Component, ComponentKind, Config, FrictionMode, Sleeve};

const OD: f64 = 0.12;
const SLEEVE_OD: f64 = 0.198;
const BEARING: f64 = 0.05;

fn assembly(kind: ComponentKind) -> Config {
    let mut c = Config {
        components: vec![
            Component::new("tube", 0.5, 2, OD, 0.05),
            Component {
                kind,
                ..Component::new("sleeve sub", 1.0, 4, OD, 0.05)
            },
            Component::new("tube", 0.5, 2, OD, 0.05),
        ],
        wellbore_radius: 0.1,
        friction_mode: FrictionMode::Separate,
        mud_motor: no_motor(),
        fluid_spin_damping: 0.0,
        ..Config::default()
    };
    // Pinned at the top: it hangs from the port onto the sleeve, nothing else touches.
    c.top.bending_stiffness = Some(1e-3);
    c.top.bending_damping = 0.0;
    c
}

/// Mean torque at the top and mean total contact force over the second half second.
fn turn(kind: ComponentKind) -> (f64, f64) {
    let mut bha = Bha::new(&assembly(kind)).expect("valid assembly");
    let speed = 5.0;
    for s in &mut bha.state.bodies {
        s.angular_velocity[2] = speed;
    }
    let n = bha.state.bodies.len();
    bha.inputs.top_angle = bha.state.bodies[n - 1].spin_angle;
    bha.inputs.top_speed = speed;
    let h = 1e-4;
    let (mut torque, mut normal, mut samples) = (0.0, 0.0, 0);
    for k in 0..10_000 {
        bha.step(h).expect("step");
        if k >= 5000 {
            torque += bha.outputs.top_torque;
            normal += bha
                .outputs
                .bodies
                .iter()
                .map(|b| b.contact_force)
                .sum::<f64>();
            samples += 1;
        }
    }
    (torque / samples as f64, normal / samples as f64)
}

#[test]
fn a_sleeve_turns_against_its_bearing_not_the_wall() {
    let sleeve = ComponentKind::Sleeve(Sleeve {
        diameter: SLEEVE_OD,
        length: 0.8,
        bearing_friction: BEARING,
    });
    let blades = ComponentKind::Stabiliser(Blades::new(SLEEVE_OD, 0.8));
    let (t_sleeve, n_sleeve) = turn(sleeve);
    let (t_blades, n_blades) = turn(blades);
    let mu_k = Config::default().tangential_friction.kinetic_coefficient;
    let want_sleeve = BEARING * n_sleeve * 0.5 * OD;
    let want_blades = mu_k * n_blades * 0.5 * SLEEVE_OD;
    eprintln!(
        "sleeve: side force {n_sleeve:.1} N, torque {t_sleeve:.3} N·m (μ_b F r_b {want_sleeve:.3}, {:+.2} %); blades: side force {n_blades:.1} N, torque {t_blades:.3} N·m (μ_k F r {want_blades:.3}, {:+.2} %)",
        100.0 * (t_sleeve - want_sleeve) / want_sleeve,
        100.0 * (t_blades - want_blades) / want_blades,
    );
    assert!(
        ((n_sleeve - n_blades) / n_blades).abs() < 0.02,
        "same side force"
    );
    assert!(((t_sleeve - want_sleeve) / want_sleeve).abs() < 0.02);
    assert!(((t_blades - want_blades) / want_blades).abs() < 0.02);
}
