//! Buckling onsets of the thesis's 100 m pipe (the rig of tests/buckling.rs) at a given body
//! count: `cargo run --release -p fmu-bha --example buckling_mesh -- <bodies> [ends|centres]
//! [rate kN/s]` (default: ends, 5 kN/s). The 200-body point of the convergence study, too
//! slow for the test (≈ 3 min).

#[path = "../tests/common/buckling.rs"]
mod buckling;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bodies: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(50);
    let at_ends = args.get(2).map(String::as_str) != Some("centres");
    let rate: f64 = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(5.0) * 1e3;
    let on = buckling::ramp(&buckling::pipe(bodies, at_ends), rate, 200e3, true);
    let [sinusoidal, helical, developed] = buckling::formulas();
    let kn = |f: Option<f64>| f.map_or("none".into(), |f| format!("{:.2} kN", f / 1e3));
    println!(
        "{bodies} bodies, contact at the body {}, {:.1} kN/s: snaking {}, first coil {}; internal \
         step {:.2e} s; formulas: sinusoidal {:.1}, helical \
         {:.1} … {:.1} kN",
        if at_ends { "ends" } else { "centres" },
        rate / 1e3,
        kn(on.snaking),
        kn(on.first_coil),
        on.internal_step,
        sinusoidal / 1e3,
        helical / 1e3,
        developed / 1e3
    );
}
