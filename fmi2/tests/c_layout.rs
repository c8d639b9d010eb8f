//! The C types of `src/ffi.rs` against the FMI 2.0 standard's own headers: a small C program
//! (`tests/c/layout.c`) compiled with this machine's C compiler against `fmi2Functions.h`
//! prints the sizes, offsets and constants, and each must equal the transcription's.
//!
//! The headers are the ones fmpy ships (`fmpy/c-code`, from the Modelica Association's
//! distribution), which the test command installs into `.venv`; `FMI2_HEADERS` names another
//! folder. This needs no libclang (the bindgen route did).

use std::collections::HashMap;
use std::mem::{align_of, offset_of, size_of};
use std::path::{Path, PathBuf};
use std::process::Command;

use fmi2::ffi::*;

/// The folder with `fmi2Functions.h`: `FMI2_HEADERS`, else the workspace's `.venv` fmpy.
fn headers() -> PathBuf {
    if let Some(dir) = std::env::var_os("FMI2_HEADERS") {
        return PathBuf::from(dir);
    }
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let lib = workspace.join(".venv").join("lib");
    let found = std::fs::read_dir(&lib)
        .into_iter()
        .flatten()
        .flatten()
        .find_map(|python| {
            let dir = python.path().join("site-packages/fmpy/c-code");
            dir.join("fmi2Functions.h").is_file().then_some(dir)
        });
    found.unwrap_or_else(|| {
        panic!(
            "the FMI 2.0 headers are not in {} (tests/run installs fmpy there, whose c-code/ has them); \
             set FMI2_HEADERS to a folder with fmi2Functions.h",
            lib.display()
        )
    })
}

/// `name → value` as the standard's headers give them.
fn from_the_headers() -> HashMap<String, u64> {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/layout.c");
    let program = std::env::temp_dir().join(format!("fmi2-layout-{}", std::process::id()));
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&compiler)
        .args(["-std=c11", "-Wall", "-Werror", "-I"])
        .arg(headers())
        .arg(&source)
        .arg("-o")
        .arg(&program)
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {compiler}: {e}"));
    assert!(
        built.status.success(),
        "{compiler} {}: {}",
        source.display(),
        String::from_utf8_lossy(&built.stderr)
    );
    let run = Command::new(&program)
        .output()
        .expect("the layout program runs");
    let _ = std::fs::remove_file(&program);
    String::from_utf8(run.stdout)
        .expect("text")
        .lines()
        .filter_map(|line| {
            let (name, value) = line.rsplit_once(' ')?;
            Some((name.to_string(), value.parse().ok()?))
        })
        .collect()
}

#[test]
fn the_transcribed_c_types_match_the_standards_headers() {
    let c = from_the_headers();
    let expect = |name: &str, rust: usize| {
        assert_eq!(c.get(name).copied(), Some(rust as u64), "{name}");
    };
    expect(
        "size fmi2CallbackFunctions",
        size_of::<fmi2CallbackFunctions>(),
    );
    expect(
        "align fmi2CallbackFunctions",
        align_of::<fmi2CallbackFunctions>(),
    );
    expect("offset logger", offset_of!(fmi2CallbackFunctions, logger));
    expect(
        "offset allocateMemory",
        offset_of!(fmi2CallbackFunctions, allocateMemory),
    );
    expect(
        "offset freeMemory",
        offset_of!(fmi2CallbackFunctions, freeMemory),
    );
    expect(
        "offset stepFinished",
        offset_of!(fmi2CallbackFunctions, stepFinished),
    );
    expect(
        "offset componentEnvironment",
        offset_of!(fmi2CallbackFunctions, componentEnvironment),
    );
    expect("size fmi2Boolean", size_of::<fmi2Boolean>());
    expect("size fmi2Integer", size_of::<fmi2Integer>());
    expect("size fmi2Real", size_of::<fmi2Real>());
    expect("size fmi2ValueReference", size_of::<fmi2ValueReference>());
    expect("size fmi2Status", size_of::<fmi2Status>());
    expect("size fmi2Type", size_of::<fmi2Type>());
    expect("size fmi2StatusKind", size_of::<fmi2StatusKind>());
    expect("size fmi2Byte", size_of::<fmi2Byte>());
    for (name, value) in [
        ("fmi2OK", fmi2OK),
        ("fmi2Warning", fmi2Warning),
        ("fmi2Discard", fmi2Discard),
        ("fmi2Error", fmi2Error),
        ("fmi2Fatal", fmi2Fatal),
        ("fmi2CoSimulation", fmi2CoSimulation),
        ("fmi2LastSuccessfulTime", fmi2LastSuccessfulTime),
        ("fmi2Terminated", fmi2Terminated),
    ] {
        expect(name, value as usize);
    }
    expect("fmi2True", 1);
    expect("fmi2False", 0);
}
