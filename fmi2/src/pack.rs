//! Writes an `.fmu`: a zip with `modelDescription.xml` at the root, the binaries under
//! `binaries/<platform>/<modelIdentifier>.<ext>`, `documentation/index.html` and `resources/`.

use std::io::Write;
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

/// One platform binary to include.
pub struct Binary {
    /// FMI 2.0 platform folder: `linux64`, `win64`, `darwin64`.
    pub platform: &'static str,
    /// Path of the built library on disk.
    pub source: PathBuf,
}

pub struct FmuContents<'a> {
    pub model_identifier: &'a str,
    pub model_description: &'a str,
    pub documentation: &'a str,
    pub binaries: &'a [Binary],
    /// File name (relative to `resources/`) and content.
    pub resources: &'a [(String, Vec<u8>)],
}

fn extension(platform: &str) -> &'static str {
    match platform {
        "win64" | "win32" => "dll",
        "darwin64" => "dylib",
        _ => "so",
    }
}

pub fn write_fmu(path: &Path, fmu: &FmuContents) -> Result<(), String> {
    let file = std::fs::File::create(path)
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut add = |name: &str, data: &[u8]| -> Result<(), String> {
        zip.start_file(name, options)
            .map_err(|e| format!("{}: {name}: {e}", path.display()))?;
        zip.write_all(data)
            .map_err(|e| format!("{}: {name}: {e}", path.display()))
    };
    add("modelDescription.xml", fmu.model_description.as_bytes())?;
    add("documentation/index.html", fmu.documentation.as_bytes())?;
    for b in fmu.binaries {
        let data = std::fs::read(&b.source)
            .map_err(|e| format!("cannot read {}: {e}", b.source.display()))?;
        add(
            &format!(
                "binaries/{}/{}.{}",
                b.platform,
                fmu.model_identifier,
                extension(b.platform)
            ),
            &data,
        )?;
    }
    for (name, data) in fmu.resources {
        add(&format!("resources/{name}"), data)?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}
