//! The loader's FMI logger is C: `fmi2CallbackLogger` is variadic, stable Rust cannot define a
//! variadic function, and on win64 the FMU calls it with the MS x64 variadic convention.
fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new()
        .file("src/logger.c")
        .warnings(true)
        .compile("smoke_logger");
}
