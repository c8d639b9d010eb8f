//! A third bit–rock unit, data-driven: the bit's WOB–TOB–ROP response from a user's measured
//! bit-performance table ([`performance`], read from CSV by [`csv`]), on the same rock contact
//! as the other two laws ([`table`]; no FMI), and its FMU adapter ([`fmu`]) with the ports of
//! `bitrock`. The exported `fmi2*` symbols live in the `bitrock-table-cdylib` crate
//! (`cdylib/`), so this library links next to the other units.

pub mod csv;
pub mod fmu;
pub mod performance;
pub mod table;

pub use performance::BitPerformance;
pub use table::{BitRockTable, TableParams};
