//! Time to build (stability bound + probe + settle) the 35 / 70 / 140-body BHA.
use std::time::Instant;
fn main() {
    for factor in [1usize, 2, 4] {
        let mut c = fmu_bha::Config::default();
        for comp in c.components.iter_mut().skip(1) {
            comp.bodies *= factor;
        }
        let n = c.body_count();
        c.components[2].bodies += 35 * factor - n;
        let t = Instant::now();
        let bha = fmu_bha::Bha::new(&c).expect("valid");
        println!(
            "{} bodies: built in {:.3} s, internal step {:.3e} s (critical {:.3e})",
            c.body_count(),
            t.elapsed().as_secs_f64(),
            bha.internal_step,
            bha.stability().critical_step
        );
    }
}
