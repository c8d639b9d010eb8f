//! One simulated second at the default communication step (1e-4 s), for instruction counting
//! under `valgrind --tool=callgrind` (repeatable whatever else the machine is doing).
//! Usage: `one_second [dol|vfd]`.

use fmu_topdrive::supply::DriveMode;
use fmu_topdrive::{Params, TopDrive};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let drive_mode = match std::env::args().nth(1).as_deref() {
        Some("vfd") => DriveMode::VariableFrequency,
        _ => DriveMode::DirectOnLine,
    };
    let mut td = TopDrive::new(Params {
        drive_mode,
        ..Default::default()
    })?;
    td.inputs.quill_torque = 10e3;
    for _ in 0..10_000 {
        td.step(1e-4)?;
    }
    println!(
        "{drive_mode:?}: quill speed after 1 s {:.4} rad/s",
        td.outputs().quill_speed
    );
    Ok(())
}
