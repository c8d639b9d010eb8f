//! Compiles the master's FMI logger (src/logger.c): `fmi2CallbackLogger` is C-variadic,
//! which stable Rust cannot define. gcc (or the target's C compiler) is all it needs — no
//! bindgen, no libclang.
fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new()
        .file("src/logger.c")
        .warnings(true)
        .compile("drillsim_fmi2_logger");
}
