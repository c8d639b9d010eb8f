//! One unit → its `.fmu`: builds the unit's cdylib in release mode for every platform this
//! machine can (linux64, win64: `platforms`), writes its configuration into `resources/`, its
//! `modelDescription.xml` and documentation from the same variable table the binary uses
//! (`fmi2::describe_config`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fmi2::pack::{write_fmu, FmuContents};
use fmi2::Model;

use crate::scenario::Scenario;

/// An input's settled start value: (part, input, value).
pub type Settled = (String, String, f64);

/// The source checkout this binary was built from, where the exporter has cargo build the FMU
/// binaries (and `bench` finds the fmpy master). It has to be this one, not any checkout found
/// from the current directory: the descriptions (and their GUIDs) come from the unit crates
/// linked into this binary, and the FMU binaries must be built from the same source.
pub fn checkout() -> Result<PathBuf, String> {
    let package = Path::new(env!("CARGO_MANIFEST_DIR"));
    checkout_at(package.parent().unwrap_or(package))
}

fn checkout_at(root: &Path) -> Result<PathBuf, String> {
    if root.join("Cargo.toml").is_file() && root.join("fmu-bitrock/cdylib/Cargo.toml").is_file() {
        return Ok(root.to_path_buf());
    }
    Err(format!(
        "building the FMUs needs the drillsim source checkout this binary was built from ({}), \
         and it is not there: run drillsim from a checkout (`cargo run --release -p drillsim -- ...`), \
         or run on FMUs exported before (`run --fmus DIR`)",
        root.display()
    ))
}

/// The `DefaultExperiment` every exported FMU declares: the scenario's `[simulation]` stop time
/// and communication step, so a tool that takes an FMU's defaults runs it at the step the set
/// was exported for.
pub fn experiment(scenario: &Scenario) -> fmi2::resources::Experiment {
    fmi2::resources::Experiment {
        start_time: 0.0,
        stop_time: scenario.simulation.stop_time,
        step_size: scenario.simulation.step,
    }
}

/// Write one unit's `.fmu`, its connected inputs starting at `settled` (part, input, value;
/// the unit plays `part`), declaring `experiment` as its `DefaultExperiment`.
pub fn export_unit<M: Model>(
    config: &M::Config,
    package: &str,
    part: &str,
    settled: &[Settled],
    experiment: &fmi2::resources::Experiment,
    out: &Path,
) -> Result<PathBuf, String> {
    let id = M::INFO.model_identifier;
    let input_starts: BTreeMap<String, f64> = settled
        .iter()
        .filter(|(unit, ..)| unit == part)
        .map(|(_, input, value)| (input.clone(), *value))
        .collect();
    let starts_json = serde_json::to_vec_pretty(&input_starts).map_err(|e| format!("{id}: {e}"))?;
    let input_starts: Vec<(String, f64)> = input_starts.into_iter().collect();
    let description =
        fmi2::describe_config_with_experiment::<M>(config, &input_starts, Some(experiment))?;
    let experiment_json =
        serde_json::to_vec_pretty(experiment).map_err(|e| format!("{id}: {e}"))?;
    let binaries = crate::platforms::binaries(&checkout()?, package)?;
    // Its FMUs run in this process when drillsim loads them later (`--isolate foreign`).
    let host = master::fmu::host_platform().ok().map(|(folder, _)| folder);
    for binary in binaries.iter().filter(|b| Some(b.platform) == host) {
        master::isolated::remember_own(&binary.source);
    }
    // The bytes the GUID covers (describe_config): the FMU refuses a file edited after export.
    let config_json = fmi2::resources::config_bytes(config).map_err(|e| format!("{id}: {e}"))?;
    let path = out.join(format!("{id}.fmu"));
    write_fmu(
        &path,
        &FmuContents {
            model_identifier: id,
            model_description: &description.to_xml(),
            documentation: &description.documentation_html(),
            binaries: &binaries,
            resources: &[
                (fmi2::resources::config_file_name(id), config_json),
                (fmi2::resources::input_start_file_name(id), starts_json),
                (fmi2::resources::experiment_file_name(id), experiment_json),
            ],
        },
    )?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checkout_is_found_and_a_missing_one_is_said_plainly() {
        assert!(checkout().is_ok(), "tests run in the checkout");
        let message = checkout_at(Path::new("/nonexistent/drillsim")).unwrap_err();
        assert!(
            message.contains("needs the drillsim source checkout")
                && message.contains("/nonexistent/drillsim")
                && message.contains("--fmus DIR"),
            "{message}"
        );
    }
}
