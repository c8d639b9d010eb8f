//! Write `bha.fmu` (linux64, default thesis config) without the `drillsim` exporter, for
//! testing the adapter on its own:
//! `cargo build --release -p bha-cdylib && cargo run --release -p fmu-bha --example export_fmu -- OUT_DIR`
//! (with CARGO_TARGET_DIR honoured for the library's location).

use std::path::PathBuf;

use fmi2::pack::{write_fmu, Binary, FmuContents};
use fmi2::Model;
use fmu_bha::{Bha, Config};

fn main() -> Result<(), String> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let target = std::env::var("CARGO_TARGET_DIR")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/../target").into());
    let config = Config::default();
    let description = fmi2::describe_config::<Bha>(&config)?;
    let id = Bha::INFO.model_identifier;
    let json = serde_json::to_vec_pretty(&config).map_err(|e| e.to_string())?;
    let binaries = [Binary {
        platform: "linux64",
        source: PathBuf::from(target).join("release/libbha.so"),
    }];
    std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
    let path = out.join(format!("{id}.fmu"));
    write_fmu(
        &path,
        &FmuContents {
            model_identifier: id,
            model_description: &description.to_xml(),
            documentation: &description.documentation_html(),
            binaries: &binaries,
            resources: &[(fmi2::resources::config_file_name(id), json)],
        },
    )?;
    println!("wrote {}", path.display());
    Ok(())
}
