//! `drillsim build`: scenario → one `.fmu` per unit. Builds each unit's cdylib with cargo in
//! release mode, writes its configuration into `resources/`, its `modelDescription.xml` and
//! documentation from the same variable table the binary uses (`fmi2::describe_config`).

use std::path::{Path, PathBuf};
use std::process::Command;

use fmi2::pack::{write_fmu, Binary, FmuContents};
use fmi2::Model;

use crate::scenario::Scenario;

/// The workspace this binary was built from: the exporter builds the FMU binaries there.
const WORKSPACE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// The bit–rock unit's part of the scenario.
pub fn bitrock_config(s: &Scenario) -> fmu_bitrock::BitRockParams {
    let r = &s.bit_rock;
    fmu_bitrock::BitRockParams {
        rock_stiffness: r.rock_stiffness,
        rock_damping: r.rock_damping,
        profile_amplitude: r.profile_amplitude,
        profile_lobes: r.profile_lobes,
        bit_radius: s.bha.component[0].od / 2.0,
        friction_mu0: r.friction_mu0,
        friction_alpha: r.friction_alpha,
        friction_beta: r.friction_beta,
        friction_gamma: r.friction_gamma,
        friction_nu: r.friction_nu,
        cutting_xi: r.cutting_xi,
        rop_c1: r.rop_c1,
        rop_c2: r.rop_c2,
        cutting_threshold_wob: r.cutting_threshold_wob,
        initial_gap: r.off_bottom,
        initial_hole_depth: s.bit_depth() + r.off_bottom,
    }
}

/// Build a unit's cdylib (release) and return the path of the shared library cargo made.
fn build_library(package: &str) -> Result<PathBuf, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(&cargo)
        .current_dir(WORKSPACE)
        .args(["build", "--release", "--message-format=json-render-diagnostics", "-p", package])
        .stderr(std::process::Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run {cargo}: {e}"))?;
    if !output.status.success() {
        return Err(format!("cargo build -p {package} failed ({})", output.status));
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    for line in stdout.lines() {
        let Ok(message) = serde_json::from_str::<serde_json::Value>(line) else { continue };
        if message["reason"] != "compiler-artifact" || !message["target"]["crate_types"].as_array().is_some_and(|t| t.iter().any(|k| k == "cdylib")) {
            continue;
        }
        if let Some(file) = message["filenames"].as_array().and_then(|f| f.iter().filter_map(|x| x.as_str()).find(|x| x.ends_with(".so"))) {
            return Ok(PathBuf::from(file));
        }
    }
    Err(format!("cargo build -p {package} reported no shared library"))
}

/// Write one unit's `.fmu`.
fn export_unit<M: Model>(config: &M::Config, package: &str, out: &Path) -> Result<PathBuf, String> {
    let description = fmi2::describe_config::<M>(config)?;
    let library = build_library(package)?;
    let id = M::INFO.model_identifier;
    let config_json = serde_json::to_vec_pretty(config).map_err(|e| format!("{id}: {e}"))?;
    let path = out.join(format!("{id}.fmu"));
    write_fmu(
        &path,
        &FmuContents {
            model_identifier: id,
            model_description: &description.to_xml(),
            documentation: &description.documentation_html(),
            binaries: &[Binary { platform: "linux64", source: library }],
            resources: &[(fmi2::resources::config_file_name(id), config_json)],
        },
    )?;
    Ok(path)
}

pub fn build(scenario: &Scenario, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = export_unit::<fmu_bitrock::BitRock>(&bitrock_config(scenario), "bitrock-cdylib", out)?;
    println!("wrote {}", path.display());
    Ok(())
}
