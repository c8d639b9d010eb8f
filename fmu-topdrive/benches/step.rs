//! µs of wall time per simulated second at the default communication step (1e-4 s), for DOL
//! and V/f drive modes.

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_topdrive::supply::DriveMode;
use fmu_topdrive::{Params, TopDrive};
use std::hint::black_box;
use std::time::Instant;

const STEP: f64 = 1e-4;
const STEPS_PER_SECOND: usize = 10_000;

fn running(drive_mode: DriveMode) -> TopDrive {
    let mut td = TopDrive::new(Params {
        drive_mode,
        ..Default::default()
    })
    .expect("valid");
    td.inputs.quill_torque = 10e3;
    td.inputs.quill_force = -500e3;
    td.initialize(0.0).expect("valid");
    for _ in 0..STEPS_PER_SECOND {
        td.step(STEP).expect("finite");
    }
    td
}

fn bench(c: &mut Criterion) {
    for (name, mode) in [
        ("dol", DriveMode::DirectOnLine),
        ("vfd", DriveMode::VariableFrequency),
    ] {
        let mut td = running(mode);
        c.bench_function(&format!("topdrive_{name}_one_step_1e-4"), |b| {
            b.iter(|| td.step(black_box(STEP)))
        });
        // One simulated second, timed directly, so the figure asked for is printed as is.
        let mut td = running(mode);
        let start = Instant::now();
        for _ in 0..STEPS_PER_SECOND {
            td.step(STEP).expect("finite");
        }
        let us = start.elapsed().as_secs_f64() * 1e6;
        println!(
            "topdrive {name}: {us:.0} µs per simulated second at communication step {STEP:e} s"
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
