//! The hot step allocates nothing: the table is read in place, the contact force solved on its
//! knots without a buffer (STYLE: workspaces sized at construction).

use fmu_bitrock_table::table::BitMotion;
use fmu_bitrock_table::{BitRockTable, TableParams};

#[test]
fn step_does_not_allocate() {
    let mut unit = BitRockTable::new(TableParams::default()).expect("valid");
    unit.motion = BitMotion {
        velocity: 5e-3,
        speed: 10.0,
        ..Default::default()
    };
    unit.step(1e-4);
    let during = allocation_counter::measure(|| {
        // Drilling, beyond the table's WOB, stopping, turning back, in the regularisation
        // band and lifting off: every branch of the law.
        for (velocity, speed) in [
            (5e-3, 10.0),
            (5e-2, 30.0),
            (0.0, 0.0),
            (0.0, -2.0),
            (1e-3, 0.02),
            (-0.05, 10.0),
        ] {
            unit.motion.velocity = velocity;
            unit.motion.speed = speed;
            for _ in 0..2000 {
                unit.step(1e-4);
            }
        }
    })
    .count_total;
    assert_eq!(during, 0, "{during} allocations in 12000 steps");
}
