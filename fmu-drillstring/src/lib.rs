//! Drill-string unit: the lumped axial/torsional string from the quill down to the BHA over a
//! 3-D well path (docs/MODEL.md §3), with hydrodynamic drag, wellbore stick-slip friction and an
//! agitator.
//!
//! The physics knows nothing of FMI; [`fmu`] is the adapter to the `fmi2` export layer.
//! [`DrillString`] is built from a [`Config`], takes [`Inputs`] (the top and bottom port
//! variables and the mud flow rate), advances with [`DrillString::step`] and shows [`Outputs`].
//! Port signs follow `docs/PORTS.md`.
//!
//! # Model choices
//!
//! - **Nodes at segment centres** ([`section`]): each segment's spring is split around its mass,
//!   the top link is the upper half of the first segment, and the lower half of the last
//!   segment belongs to the BHA's top link (`Segments::bottom_half_link` gives its stiffness;
//!   the exporter puts it in series with the BHA's own half body). `bottom_*` is the motion of
//!   the last segment's centre. A clamped-free rod then converges at second order (tests/waves).
//! - **Damping**: the thesis's R = r·Δx by default (Appx C), each link taking the mean of the two
//!   half segments it spans; [`Damping::KelvinVoigt`] (R = τ·k) is mesh independent.
//! - **Integration** ([`string`]): implicit–explicit, the links (springs and dampers) and the
//!   fluid's viscous torque by the trapezoidal rule inside one tridiagonal solve per sub-step
//!   and direction (factored once, linear in the segment count), the rest explicit. The
//!   sub-step is `min(max_internal_step = 5e-3 s, 0.8 × stability limit)`; the links do not
//!   limit it, only the explicit stick-slip elements do (3.1e-3 s for 10 m of 5 in DP), so
//!   accuracy sets it: the communication step (one sub-step per step up to that limit).
//! - **Gravity along the hole** is W·ΔTVD/Δx, exact for a curved segment; the weight's part
//!   normal to the pipe enters the soft-string normal force ([`normal_force`]) with the mean
//!   of the tensions at the segment's ends times t⃗_bottom − t⃗_top.
//! - **Friction** ([`friction`]): off in segments whose ends are both within 1° of vertical
//!   unless switched on; `Separate` (thesis) or `Combined` (one pair opposing the contact
//!   point's resultant velocity). A segment is reported `stuck` when its contact point rests
//!   on the wall (every element stuck).
//! - **Mud**: Appx C buoyancy factor 0.85 by default (`None` computes 1 − ρ_mud/ρ_steel);
//!   annular drag with (r_w + r_o) as in thesis eq 3.13.
//! - **Agitator**: on the segment that contains the point `distance_behind_bit` above the bit
//!   (`bha_length` below the bottom port); with the default 56.2 m BHA, 650 m behind the bit is
//!   the first DP segment under the 9 m agitator sub.
//! - **Start**: [`DrillString::settle_static`] puts the string where it hangs at rest for the
//!   current bottom load and flow, so a coupled set starts in equilibrium.
//! - The FMU names segments from 1 (`segment[1]` is at the top), as FMI structured names do.
//!
//! # Measured (`cargo test --release -p fmu-drillstring -- --nocapture`)
//!
//! - Vertical hanging string: hook load = buoyed weight to 4e-16 (static start), 1.6e-14
//!   after 2 s, −1.3e-6 released unstrained and settled for 60 s (tests/statics.rs).
//! - Default well, combined friction, rotating 5.2 rad/s after a pull that trapped +8.6 %
//!   drag: hook load = Σ w·ΔTVD to 4e-14 (tests/statics.rs).
//! - Uniform 1000 m vertical string, clamped-free, first three axial and torsional modes:
//!   errors −0.10/−0.92/−2.55 % (N = 10), −0.026/−0.23/−0.64 % (20), −0.005/−0.046/−0.13 %
//!   (45), −0.001/−0.011/−0.032 % (90), 0.000/−0.003/−0.008 % (180): second order
//!   (tests/waves.rs); free vibration rings within 0.03 % of the linearization.
//! - Torque and drag, 4 in DP, μ = 0.25 combined, vs Johancsik: 4283 m on the default well
//!   pull-out +0.34 %, run-in −0.77 %, rotating 0.00 %, torque −0.02 %; 2100 m (ends in the
//!   build) +0.17/−0.18/0.00/−0.26 %; 3000 m build-and-turn 3-D well +0.27/−0.30/0.00/0.00 %
//!   (tests/torque_drag*.rs).
//! - Agitator 200 kN, 125 rad/s, 650 m behind the bit: force amplitude and frequency to
//!   5e-6; 40 kN oscillation in the segment above, 36 N a kilometre up; 4.2 mm at the tool,
//!   0.37 mm 350 m behind the bit (tests/agitator.rs).
//! - `cargo bench -p fmu-drillstring`: ≈ 6–12 µs per 1e-4 s step for 45–52 segments and
//!   25–48 µs for 180 (0.06–0.12 s and 0.25–0.48 s per simulated second; the spread is the
//!   shared machine's load), cost linear in the segment count.

// Units are written in brackets, `[N/m]`, as the project's docs do; they are not links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod agitator;
pub mod config;
pub mod error;
pub mod fmu;
pub mod friction;
pub mod hydro;
pub mod normal_force;
pub mod parameters;
pub mod ports;
pub mod section;
pub mod steady;
pub mod string;
pub mod survey;
mod tridiagonal;

pub use agitator::AgitatorConfig;
pub use config::{Config, ConfigError, Damping, Material, Section};
pub use fmu::DrillStringUnit;
pub use friction::{Coefficients, FrictionConfig, FrictionMode};
pub use hydro::FluidConfig;
pub use ports::{Inputs, Outputs};
pub use steady::{Motion, SteadyLoads};
pub use string::{DrillString, NonFinite};
pub use survey::{SurveyStation, WellPath};
