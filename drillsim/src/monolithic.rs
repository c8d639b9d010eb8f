//! The monolithic reference: the units' physics crates linked into this process and stepped
//! together through their `fmi2::Model` implementations (`Model::new` with the exporter's
//! configuration, inputs set through the variable table's accessors, `do_step`) — the same
//! connections and loop as the co-simulation, without the C API. Run with a communication step
//! at or below the units' internal steps it is one partitioned explicit integrator with every
//! coupling updated at every integration step: the yardstick for co-simulation error. Run at
//! the co-simulation step it measures the cost of the FMI boundary.

use master::slave::Slave;

use crate::scenario::Scenario;

/// The in-process units of the parts named in `names` (the ones the exporter wrote FMUs for),
/// in any order: for each, the unit the scenario chooses for that part (`units.rs`).
pub fn units(scenario: &Scenario, names: &[String]) -> Result<Vec<Box<dyn Slave>>, String> {
    names
        .iter()
        .map(|part| {
            let unit = crate::units::chosen(scenario, part).ok_or_else(|| {
                format!("no unit plays the part '{part}' (drillsim/src/units.rs)")
            })?;
            (unit.in_process)(scenario)
        })
        .collect()
}
