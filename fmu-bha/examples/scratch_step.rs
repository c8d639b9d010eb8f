use fmu_bha::{Bha, Config};
fn main() {
    let hs: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1e-4);
    let mut cfg = Config::default();
    let mut bha = Bha::new(&cfg).unwrap();
    let crit = bha.stability.critical_step;
    bha.internal_step = hs;
    cfg.max_internal_step = Some(hs);
    bha.inputs.top_speed = 5.2;
    bha.inputs.bit_force = 1e5;
    bha.inputs.bit_torque = 2e3;
    let h = hs.max(1e-4);
    let mut maxv: f64 = 0.0;
    for k in 0..((2.0 / h) as usize) {
        bha.inputs.top_angle = 5.2 * k as f64 * h;
        if let Err(e) = bha.step(h) { println!("h={hs:e} crit={crit:e}: FAILED {e}"); return; }
        for s in &bha.state { maxv = maxv.max(s.velocity[0].abs().max(s.velocity[1].abs())); }
    }
    println!("h={hs:e} crit={crit:e}: ok, max lateral v {maxv:.3}, bit speed {:.2}", bha.outputs.bit_speed);
}
