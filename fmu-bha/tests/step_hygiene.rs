//! The hot step allocates nothing (workspace sized once), and the same inputs give bitwise the
//! same outputs (what co-simulation and FMU state restore rely on).

use fmu_bha::{Bha, Config};

fn drilling(bha: &mut Bha, steps: std::ops::Range<usize>) {
    for k in steps {
        bha.inputs.top_speed = 5.2;
        bha.inputs.top_angle = 5.2e-4 * k as f64;
        bha.inputs.bit_force = 1e5;
        bha.inputs.bit_torque = 2e3;
        bha.step(1e-4).expect("step");
    }
}

#[test]
fn step_does_not_allocate_and_is_deterministic() {
    let mut a = Bha::new(&Config::default()).expect("default BHA");
    let mut b = a.clone();
    drilling(&mut a, 0..10);
    let during = allocation_counter::measure(|| drilling(&mut a, 10..510)).count_total;
    assert_eq!(during, 0, "{during} allocations in 500 steps");
    drilling(&mut b, 0..510);
    assert_eq!(a.outputs, b.outputs);
    assert!(a
        .state
        .bodies
        .iter()
        .zip(&b.state.bodies)
        .all(|(x, y)| x.position == y.position && x.angular_velocity == y.angular_velocity));
}
