//! Cost of simulating the string: µs of wall time per simulated second at the default
//! communication step 1e-4 s, for the default string (52 segments: Appx C's 45 of Table 5.2's
//! Section One plus the agitator sub and the 6 segments below it), a 45-segment and a
//! 180-segment version of it (section counts scaled), rotating on the default well with
//! friction and mud flow on.

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_drillstring::{Config, DrillString};
use std::time::Instant;

const STEP: f64 = 1e-4;

/// The default string with its section segment counts scaled to about `total`.
fn config(total: usize) -> Config {
    let mut c = Config::default();
    c.agitator.enabled = true;
    let base = c.segment_count() as f64;
    for s in &mut c.sections {
        s.segments = ((s.segments as f64 * total as f64 / base).round() as usize).max(1);
    }
    // land exactly on `total` by adjusting the longest section
    let diff = total as isize - c.segment_count() as isize;
    let longest = (0..c.sections.len())
        .max_by(|&a, &b| c.sections[a].length.total_cmp(&c.sections[b].length))
        .unwrap_or(0);
    c.sections[longest].segments = (c.sections[longest].segments as isize + diff).max(1) as usize;
    c
}

fn running_string(total: usize) -> DrillString {
    let mut s = DrillString::new(&config(total)).expect("default-derived config is valid");
    s.inputs.mud_flow_rate = 0.022;
    s.settle_static();
    s.inputs.top_speed = 5.2;
    // spin up for a second so the friction elements are in their working state
    for _ in 0..(1.0 / STEP) as usize {
        s.inputs.top_angle += 5.2 * STEP;
        s.step(STEP).expect("finite");
    }
    s
}

fn bench(c: &mut Criterion) {
    for total in [52usize, 45, 180] {
        let mut s = running_string(total);
        // a plain timing for the µs-per-simulated-second line
        let steps = 20_000;
        let start = Instant::now();
        for _ in 0..steps {
            s.inputs.top_angle += 5.2 * STEP;
            s.step(STEP).expect("finite");
        }
        let wall = start.elapsed().as_secs_f64();
        let simulated = steps as f64 * STEP;
        println!(
            "{total} segments: {:.0} µs per simulated second ({:.2} µs per 1e-4 s step, internal step {:.2e} s)",
            1e6 * wall / simulated,
            1e6 * wall / steps as f64,
            s.internal_step()
        );
        c.bench_function(&format!("do_step 1e-4 s, {total} segments"), |b| {
            b.iter(|| {
                s.inputs.top_angle += 5.2 * STEP;
                s.step(STEP).expect("finite")
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
