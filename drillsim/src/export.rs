//! `drillsim build`: scenario → one `.fmu` per part of the chain, the unit the scenario chooses
//! for it (`units.rs`; each written by `pack.rs`), its connected inputs starting where the
//! connected set is at rest.

use std::path::Path;

use crate::scenario::Scenario;
use crate::units::{self, Settled};

/// The connected set at rest: the master's iterated initialization, run once on the physics
/// crates. Each unit's connected inputs start there, so a master that initializes every FMU
/// once, in any order, without iterating the ports, starts without a transient.
fn settled_ports(scenario: &Scenario) -> Result<Vec<Settled>, String> {
    let names: Vec<String> = master::system::ROLES.map(str::to_string).to_vec();
    let units = crate::monolithic::units(scenario, &names)?;
    let mut system =
        crate::chain::assemble(units, crate::chain::source_motion(scenario, &names[0])?)?;
    let options = master::Options {
        start: 0.0,
        stop: scenario.simulation.stop_time,
        step: scenario.simulation.step,
        record_interval: scenario.simulation.step,
        progress: false,
        overrides: Vec::new(),
        schedule: Vec::new(),
        scheme: master::Scheme::default(),
        ports_only: false,
        recording: master::Recording::default(),
    };
    master::settled_inputs(&mut system, &options)
        .map_err(|e| format!("settling the connected units for their start values: {e}"))
}

/// Export the unit the scenario chooses for each part. Another unit of the same part left in
/// `out` by an earlier export (the other bit–rock law's) is removed, so the directory holds one
/// unit per part.
pub fn build(scenario: &Scenario, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let settled = settled_ports(scenario)?;
    for unit in units::all() {
        let path = out.join(format!("{}.fmu", unit.id));
        if (unit.chosen)(scenario) {
            (unit.export)(scenario, &settled, out)?;
            println!("wrote {}", path.display());
        } else if path.exists() {
            std::fs::remove_file(&path)
                .map_err(|e| format!("cannot remove {}: {e}", path.display()))?;
            println!(
                "removed {} (not this scenario's {})",
                path.display(),
                unit.part
            );
        }
    }
    Ok(())
}
