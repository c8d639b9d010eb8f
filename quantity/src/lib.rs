//! Numbers with units, at the edges only: everything inside the units is SI.
//!
//! - [`Unit`] and [`unit`]: every unit a user may write or read, defined exactly from the SI
//!   (the international foot and pound of 1959, the US gallon of 231 in³, standard gravity),
//!   with its SI dimension ([`Dimension`], FMI 2.0's `BaseUnit` exponents).
//! - [`parse`]: text such as `"8.5 in"`, `"25 klbf"` or `"120 rpm"` into the SI value of the
//!   unit the reader expects, refused with both dimensions named when they differ.
//! - [`de`]: serde `deserialize_with` readers, so a configuration field declares its
//!   dimension once and takes a bare SI number or a quantity with a unit.
//! - [`System`]: the unit an SI quantity is shown in (SI, or the oilfield units).
//!
//! Why no units crate: uom (the maintained one) rounds the pound, pound-force, gallon and
//! psi to seven digits (NIST SP 811's rounded table, and its `psi` and `lbf/in²` differ), and
//! parses none of the oilfield spellings (klbf, kft·lbf, ppg, gpm, ft/h); rink's definitions
//! are GPL. What a scenario needs is forty-odd units from eight exact definitions.

pub mod de;
mod dimension;
mod markdown;
mod parse;
mod system;
mod table;

pub use dimension::Dimension;
pub use markdown::markdown;
pub use parse::{parse, ParseError};
pub use system::System;
pub use table::{si_unit, unit, units, Unit};
