//! An FMI 2.0 Co-Simulation master: loads `.fmu` files through their C API (like any
//! importer, [`fmu`], unpacked safely by [`archive`], foreign ones in a child process of their
//! own, [`isolated`]), takes the system from an SSP file ([`ssp_system`]) or from the caller
//! ([`System`]), and steps it with a fixed communication step: the schemes and the loop in
//! [`algorithm`], what is recorded in [`observer`] (into a CSV or Parquet file, [`results_file`]), start values set by name in
//! [`overrides`], changed during the run by [`schedule`]. It knows the FMI C API, SSP and the port contract of docs/PORTS.md — not the
//! units: it depends on no unit crate. drillsim's own chain of four units and its monolithic
//! reference live outside it (drillsim's `chain` and `monolithic`).

pub mod algorithm;
pub mod archive;
mod error;
pub mod fmu;
pub mod isolated;
mod logger;
#[cfg(test)]
mod mock;
pub mod observer;
pub mod overrides;
pub mod results_file;
pub mod schedule;
pub mod slave;
pub mod snapshots;
pub mod source;
pub mod ssp_system;
pub mod system;

pub use algorithm::{run, settled_inputs, stop_on_ctrl_c, Options, Scheme};
pub use error::{Error, Status};
pub use logger::coupling_warnings;
pub use observer::{Recording, Results};
pub use system::System;
