use fmu_bha::{Bha, Component, Config, FrictionMode, Material, MotorMode, TopBoundary};
fn main() {
    let a: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20.0);
    let mut c = Config {
        components: vec![Component::new("shaft", 0.1, 1, 0.1016, 0.0)],
        material: Material { youngs_modulus: 2.1e11, shear_modulus: 8.08e10, density: 8.0e4, poisson_ratio: 0.3 },
        wellbore_radius: 0.09, buoyancy_factor: 1.0, friction_mode: FrictionMode::Separate,
        fluid_lateral_damping: 0.0, fluid_axial_damping: 0.0, fluid_spin_damping: 0.0, ..Config::default()
    };
    c.wall.stiffness = 1.3e8; c.wall.damping = 2e3;
    for f in [&mut c.tangential_friction, &mut c.axial_friction] { f.static_coefficient = 0.6; f.kinetic_coefficient = 0.5; }
    c.mud_motor.mode = MotorMode::None; c.top.boundary = TopBoundary::Free;
    let mut bha = Bha::new(&c).unwrap();
    println!("step {:e} {:?}", bha.internal_step, bha.stability);
    let h = 1e-4;
    for k in 0..(4.0 / h) as usize {
        bha.inputs.bit_drive_torque = a * (5.0 * k as f64 * h).sin();
        bha.step(h).unwrap();
        let b = bha.outputs.bodies[0];
        let ratio = -b.whirl_speed*(0.0392)/(0.0508*b.spin_speed);
        let st = &bha.state[0];
        if b.in_contact && !b.sliding && b.spin_speed.abs() > 1.0 && (ratio - 1.0).abs() > 0.02 { println!("BAD t {:.4} ratio {ratio:.4} spin {:.3} whirl {:.3} Fn {:.1} r {:.6} w {:?} q {:?}", k as f64*h, b.spin_speed, b.whirl_speed, b.contact_force, b.radial_offset, st.angular_velocity, st.attitude); }
        if k % 500 == 0 { println!("t {:.2} psi {:.3} r {:.5} whirl {:.3} spin {:.3} ratio {:.4} Fn {:.0} contact {} sliding {}", k as f64*h, b.whirl_angle, b.radial_offset, b.whirl_speed, b.spin_speed, -b.whirl_speed*(0.0392)/(0.0508*b.spin_speed), b.contact_force, b.in_contact, b.sliding); }
    }
}
