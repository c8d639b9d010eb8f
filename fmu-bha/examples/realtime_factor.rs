//! Real-time factor (simulated seconds per wall-clock second) of the BHA on one core at the
//! communication step (default 1e-3 s, the scenarios'), for the Table 5.3 BHA (35 bodies) and the same BHA with
//! every component but the bit split into 2× and 4× as many bodies (70 / 140 bodies).
//!
//! `cargo run --release -p fmu-bha --example realtime_factor [simulated seconds] [communication step] [1|2|4]`
//!
//! Load case: drilling ahead — top turning at 5.2 rad/s, WOB 100 kN, TOB 2 kN·m, mud motor at
//! 13.7 rad/s, the BHA lying on the low side of the horizontal hole.

use std::time::Instant;

use fmu_bha::{Bha, Config};

fn refined(factor: usize) -> Config {
    let mut c = Config::default();
    for comp in c.components.iter_mut().skip(1) {
        comp.bodies *= factor;
    }
    // Keep 35 → 70 → 140 exact: the bit stays one body, add the rest to the collars.
    let n = c.body_count();
    c.components[2].bodies += 35 * factor - n;
    c
}

/// CPU time of this process [s] (Linux `/proc/self/stat` utime + stime), so the factor is
/// per core even when the machine is shared; `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let sim_time: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2.0);
    let h: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1e-3);
    println!(
        "bodies  internal step [s]  substeps/comm  contact ω [rad/s]  γ [1/s]  RTF wall  RTF cpu"
    );
    // A third argument picks one refinement (1, 2 or 4) instead of all three.
    let only: Option<usize> = std::env::args().nth(3).and_then(|s| s.parse().ok());
    for factor in [1, 2, 4]
        .into_iter()
        .filter(|f| only.is_none_or(|o| o == *f))
    {
        let cfg = refined(factor);
        let mut bha = match Bha::new(&cfg) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("cannot build the BHA: {e}");
                std::process::exit(1);
            }
        };
        bha.inputs.top_speed = 5.2;
        bha.inputs.bit_force = 1e5;
        bha.inputs.bit_torque = 2e3;
        let steps = (sim_time / h).round() as usize;
        let start = Instant::now();
        let cpu0 = cpu_seconds();
        for k in 0..steps {
            bha.inputs.top_angle = 5.2 * k as f64 * h;
            if let Err(e) = bha.step(h) {
                eprintln!("step failed: {e}");
                std::process::exit(1);
            }
        }
        let wall = start.elapsed().as_secs_f64();
        let cpu = match (cpu0, cpu_seconds()) {
            (Some(a), Some(b)) if b > a => format!("{:.1}", sim_time / (b - a)),
            _ => "-".into(),
        };
        let s = bha.stability();
        println!(
            "{:6}  {:17.3e}  {:13}  {:17.0}  {:7.0}  {:8.1}  {cpu:>7}",
            cfg.body_count(),
            bha.internal_step,
            (h / bha.internal_step - 1e-9).ceil(),
            s.contact_omega,
            s.damping_rate,
            sim_time / wall
        );
        let o = &bha.outputs;
        println!(
            "        after {sim_time} s: bit speed {:.2} rad/s, motor torque {:.0} N·m, top force {:.0} N, top torque {:.0} N·m, bit contact {:.0} N",
            o.bit_speed, o.motor_torque, o.top_force, o.top_torque, o.bodies[0].contact_force
        );
    }
}
