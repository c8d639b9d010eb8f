//! Build a unit's cdylib for one FMI platform and return the library's path.
//!
//! - `linux64`: `cargo zigbuild --target x86_64-unknown-linux-gnu.2.17`, so the `.so` needs no
//!   glibc newer than 2.17 (RHEL/CentOS 7, SLES 12). zig comes from PyPI's `ziglang` (the
//!   project's `.venv`, a `python3 -m ziglang`, or a `zig` on PATH). Without cargo-zigbuild or zig
//!   this falls back to a plain `cargo build`, which links against this machine's glibc, and says so.
//! - `win64`: `cargo build --target x86_64-pc-windows-gnu`, linked by mingw-w64
//!   (`.cargo/config.toml`). Without the Rust target or the linker the platform is unavailable:
//!   the exporter says why and leaves it out.
//!
//! Every unit goes through the same code; nothing here knows a unit.
//!
//! `drillsim run` exports for itself: it asks for this machine's binary only ([`host_only`]),
//! built with plain cargo, which shares its artifacts with `cargo build --release` and `cargo
//! test --release` (a first run compiles each unit once, not three times). `drillsim build`
//! makes the portable set.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

/// Set by [`host_only`]: exports build this machine's linux64 binary with plain cargo only.
static HOST_ONLY: AtomicBool = AtomicBool::new(false);

/// From now on in this process, export only this machine's binary (linux64, plain cargo): the
/// FMUs are for a run here, not for other machines.
pub fn host_only() {
    HOST_ONLY.store(true, Ordering::Relaxed);
}

/// An FMI 2.0 platform the exporter ships a binary for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
}

impl Platform {
    pub const ALL: [Platform; 2] = [Platform::Linux64, Platform::Win64];

    /// The `binaries/<folder>` name the standard gives the platform.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
        }
    }

    fn triple(self) -> &'static str {
        match self {
            Platform::Linux64 => LINUX_TRIPLE,
            Platform::Win64 => WINDOWS_TRIPLE,
        }
    }

    fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => ".so",
            Platform::Win64 => ".dll",
        }
    }
}

const LINUX_TRIPLE: &str = "x86_64-unknown-linux-gnu";
/// The glibc the linux64 binary is linked against (zig's `<triple>.<glibc>` form).
pub const GLIBC_BASELINE: &str = "2.17";
const WINDOWS_TRIPLE: &str = "x86_64-pc-windows-gnu";
/// The linker `.cargo/config.toml` names for the win64 target.
const MINGW_LINKER: &str = "x86_64-w64-mingw32-gcc";

/// What a platform build gave.
pub enum Build {
    /// The library cargo made.
    Built(PathBuf),
    /// This machine lacks the toolchain for the platform: why, and how to install it.
    Unavailable(String),
}

/// How to build for a platform on this machine, decided once per run.
#[derive(Clone)]
enum Toolchain {
    /// `cargo zigbuild`, with the environment that points it at zig.
    Zigbuild(Vec<(&'static str, String)>),
    /// Plain `cargo build`; the caveat (said once), if the build misses a guarantee.
    Cargo(Option<String>),
    Missing(String),
}

fn succeeds(program: impl AsRef<std::ffi::OsStr>, args: &[&str], dir: &Path) -> bool {
    Command::new(program)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Where cargo-zigbuild will find zig: the environment it needs, or None if there is no zig.
fn zig_environment(workspace: &Path) -> Option<Vec<(&'static str, String)>> {
    if let Ok(zig) = std::env::var("CARGO_ZIGBUILD_ZIG_PATH") {
        return succeeds(&zig, &["version"], workspace).then(Vec::new);
    }
    if let Ok(python) = std::env::var("CARGO_ZIGBUILD_PYTHON_PATH") {
        return succeeds(&python, &["-m", "ziglang", "version"], workspace).then(Vec::new);
    }
    let venv = workspace.join(".venv/bin/python");
    if succeeds(&venv, &["-m", "ziglang", "version"], workspace) {
        return Some(vec![(
            "CARGO_ZIGBUILD_PYTHON_PATH",
            venv.display().to_string(),
        )]);
    }
    (succeeds("python3", &["-m", "ziglang", "version"], workspace)
        || succeeds("zig", &["version"], workspace))
    .then(Vec::new)
}

fn linux_toolchain(workspace: &Path, cargo: &str) -> Toolchain {
    let fallback = |why: &str| {
        Toolchain::Cargo(Some(format!(
            "linux64: {why}, so the .so is built with plain cargo against this machine's glibc and may not load on \
             older Linux (RHEL/CentOS 7-8, SLES 12); for the glibc {GLIBC_BASELINE} baseline: \
             `cargo install cargo-zigbuild --locked` and `.venv/bin/pip install ziglang` (tests/requirements.txt)"
        )))
    };
    if !succeeds(cargo, &["zigbuild", "--help"], workspace) {
        return fallback("cargo-zigbuild is not installed");
    }
    match zig_environment(workspace) {
        Some(env) => Toolchain::Zigbuild(env),
        None => fallback(
            "cargo-zigbuild finds no zig (no .venv ziglang, `python3 -m ziglang` or `zig` on PATH)",
        ),
    }
}

fn windows_toolchain(workspace: &Path) -> Toolchain {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let libdir = Command::new(&rustc)
        .args(["--print", "target-libdir", "--target", WINDOWS_TRIPLE])
        .current_dir(workspace)
        .stderr(Stdio::null())
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    let has_std = libdir
        .and_then(|d| std::fs::read_dir(d).ok())
        .is_some_and(|mut entries| {
            entries.any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("libstd-")))
        });
    if !has_std {
        return Toolchain::Missing(format!("win64: the Rust target {WINDOWS_TRIPLE} is not installed (`rustup target add {WINDOWS_TRIPLE}`)"));
    }
    let linker = std::env::var("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER")
        .unwrap_or_else(|_| MINGW_LINKER.into());
    if !succeeds(&linker, &["--version"], workspace) {
        return Toolchain::Missing(format!("win64: the linker {linker} is not installed (Debian: `apt-get install gcc-mingw-w64-x86-64`)"));
    }
    Toolchain::Cargo(None)
}

/// The toolchain for a platform, probed once per run; a missing one is said once on stderr.
fn toolchain(workspace: &Path, cargo: &str, platform: Platform) -> Toolchain {
    static LINUX: OnceLock<Toolchain> = OnceLock::new();
    static WINDOWS: OnceLock<Toolchain> = OnceLock::new();
    let (cell, probe): (_, &dyn Fn() -> Toolchain) = match platform {
        Platform::Linux64 => (&LINUX, &|| linux_toolchain(workspace, cargo)),
        Platform::Win64 => (&WINDOWS, &|| windows_toolchain(workspace)),
    };
    cell.get_or_init(|| {
        let found = probe();
        match &found {
            Toolchain::Cargo(Some(caveat)) => eprintln!("drillsim build: warning: {caveat}"),
            Toolchain::Missing(why) => eprintln!(
                "drillsim build: warning: {why}; the FMUs will have no {} binary",
                platform.folder()
            ),
            _ => {}
        }
        found
    })
    .clone()
}

/// Build `package`'s cdylib (release profile) for `platform` in `workspace` and return its path.
pub fn build_cdylib(workspace: &Path, package: &str, platform: Platform) -> Result<Build, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut command = Command::new(&cargo);
    let chosen = if HOST_ONLY.load(Ordering::Relaxed) && platform == Platform::Linux64 {
        Toolchain::Cargo(None)
    } else {
        toolchain(workspace, &cargo, platform)
    };
    match chosen {
        Toolchain::Missing(why) => return Ok(Build::Unavailable(why)),
        Toolchain::Zigbuild(env) => command
            .args([
                "zigbuild",
                "--target",
                &format!("{}.{GLIBC_BASELINE}", platform.triple()),
            ])
            .envs(env),
        // The host build: shares its artifacts with `cargo test --release`.
        Toolchain::Cargo(_) if platform == Platform::Linux64 => command.arg("build"),
        Toolchain::Cargo(_) => command.args(["build", "--target", platform.triple()]),
    };
    let output = command
        .current_dir(workspace)
        .args([
            "--release",
            "--message-format=json-render-diagnostics",
            "-p",
            package,
        ])
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run {cargo}: {e}"))?;
    let what = format!("building {package} for {}", platform.folder());
    if !output.status.success() {
        return Err(format!("{what} failed ({})", output.status));
    }
    let path = cdylib_path(
        &String::from_utf8_lossy(&output.stdout),
        platform.extension(),
    )
    .ok_or_else(|| format!("{what}: cargo reported no {} library", platform.extension()))?;
    Ok(Build::Built(path))
}

/// The cdylib in cargo's JSON messages.
fn cdylib_path(messages: &str, extension: &str) -> Option<PathBuf> {
    messages
        .lines()
        .filter_map(|line| serde_json::from_str::<serde_json::Value>(line).ok())
        .find_map(|message| {
            let is_cdylib = message["reason"] == "compiler-artifact"
                && message["target"]["crate_types"]
                    .as_array()
                    .is_some_and(|t| t.iter().any(|k| k == "cdylib"));
            if !is_cdylib {
                return None;
            }
            message["filenames"]
                .as_array()?
                .iter()
                .filter_map(|f| f.as_str())
                .find(|f| f.ends_with(extension))
                .map(PathBuf::from)
        })
}

/// Every platform's binary of `package` for the `.fmu`. linux64 is required; a platform whose
/// toolchain is missing is left out (the reason is on stderr).
pub fn binaries(workspace: &Path, package: &str) -> Result<Vec<fmi2::pack::Binary>, String> {
    let mut binaries = Vec::new();
    let host_only = HOST_ONLY.load(Ordering::Relaxed);
    for platform in Platform::ALL
        .into_iter()
        .filter(|p| !host_only || *p == Platform::Linux64)
    {
        match build_cdylib(workspace, package, platform)? {
            Build::Built(path) => binaries.push(fmi2::pack::Binary {
                platform: platform.folder(),
                source: path,
            }),
            Build::Unavailable(why) if platform == Platform::Linux64 => return Err(why),
            Build::Unavailable(_) => {}
        }
    }
    Ok(binaries)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_cdylib_in_cargo_messages() {
        let messages = [
            r#"{"reason":"compiler-artifact","target":{"crate_types":["lib"]},"filenames":["/t/libfmi2.rlib"]}"#,
            r#"not json"#,
            r#"{"reason":"compiler-artifact","target":{"crate_types":["cdylib"]},"filenames":["/t/bitrock.dll","/t/libbitrock.dll.a"]}"#,
        ]
        .join("\n");
        assert_eq!(
            cdylib_path(&messages, ".dll"),
            Some(PathBuf::from("/t/bitrock.dll"))
        );
        assert_eq!(cdylib_path(&messages, ".so"), None);
    }

    #[test]
    fn platform_folders_are_the_standards() {
        assert_eq!(Platform::ALL.map(Platform::folder), ["linux64", "win64"]);
    }
}
