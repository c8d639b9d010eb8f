use fmu_bha::{Bha, Config};
fn main() {
    let mut cfg = Config::default();
    cfg.start_on_low_side = false;
    let bha = Bha::new(&cfg).unwrap();
    println!("{:?} internal {:e}", bha.stability, bha.internal_step);
}
