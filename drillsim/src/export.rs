//! `drillsim build`: scenario → one `.fmu` per unit. Builds each unit's cdylib in release mode
//! for every platform this machine can (linux64, win64: `platforms`), writes its configuration
//! into `resources/`, its `modelDescription.xml` and documentation from the same variable table
//! the binary uses (`fmi2::describe_config`).

use std::path::{Path, PathBuf};

use fmi2::pack::{write_fmu, FmuContents};
use fmi2::Model;

use crate::configs::{bha_config, bitrock_config, drillstring_config, topdrive_config};
use crate::scenario::Scenario;

/// The workspace this binary was built from: the exporter builds the FMU binaries there.
const WORKSPACE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// Write one unit's `.fmu`.
fn export_unit<M: Model>(config: &M::Config, package: &str, out: &Path) -> Result<PathBuf, String> {
    let description = fmi2::describe_config::<M>(config)?;
    let binaries = crate::platforms::binaries(Path::new(WORKSPACE), package)?;
    let id = M::INFO.model_identifier;
    let config_json = serde_json::to_vec_pretty(config).map_err(|e| format!("{id}: {e}"))?;
    let path = out.join(format!("{id}.fmu"));
    write_fmu(
        &path,
        &FmuContents {
            model_identifier: id,
            model_description: &description.to_xml(),
            documentation: &description.documentation_html(),
            binaries: &binaries,
            resources: &[(fmi2::resources::config_file_name(id), config_json)],
        },
    )?;
    Ok(path)
}

pub fn build(scenario: &Scenario, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    for path in [
        export_unit::<fmu_topdrive::fmu::TopDriveFmu>(
            &topdrive_config(scenario),
            "topdrive-cdylib",
            out,
        )?,
        export_unit::<fmu_drillstring::fmu::DrillStringUnit>(
            &drillstring_config(scenario),
            "drillstring-cdylib",
            out,
        )?,
        export_unit::<fmu_bha::Bha>(&bha_config(scenario)?, "bha-cdylib", out)?,
        export_unit::<fmu_bitrock::BitRock>(&bitrock_config(scenario), "bitrock-cdylib", out)?,
    ] {
        println!("wrote {}", path.display());
    }
    Ok(())
}
