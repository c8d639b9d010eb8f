//! Bit–rock interaction unit: the physics ([`bit_rock`], no FMI) and its FMU adapter
//! ([`fmu`]). The exported `fmi2*` symbols live in the `bitrock-cdylib` crate (`cdylib/`), so
//! this library can be linked next to the other units (the monolithic reference).

pub mod bit_rock;
pub mod fmu;

pub use bit_rock::{BitRock, BitRockParams};
