//! `fmuResourceLocation` URIs and the unit's configuration file inside them.

use std::io::Read;
use std::path::{Path, PathBuf};

use percent_encoding::percent_decode_str;

/// Turn `file:///abs/dir/`, `file:/abs/dir`, `file://localhost/abs/dir` (percent-encoded, with
/// or without the trailing slash) into a directory path. Windows drive paths
/// (`file:///C:/dir`) lose the slash before the drive letter.
pub fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost/")
        .map(|r| format!("/{r}"))
        .or_else(|| uri.strip_prefix("file:///").map(|r| format!("/{r}")))
        .or_else(|| uri.strip_prefix("file:/").filter(|r| !r.starts_with('/')).map(|r| format!("/{r}")))
        .ok_or_else(|| format!("resource location '{uri}' is not a file: URI (expected file:///path or file:/path)"))?;
    let decoded = percent_decode_str(&rest)
        .decode_utf8()
        .map_err(|e| {
            format!("resource location '{uri}' is not valid UTF-8 after percent-decoding: {e}")
        })?
        .into_owned();
    let bytes = decoded.as_bytes();
    let path = if bytes.len() >= 3
        && bytes[0] == b'/'
        && bytes[1].is_ascii_alphabetic()
        && bytes[2] == b':'
    {
        decoded[1..].to_string()
    } else {
        decoded
    };
    Ok(PathBuf::from(path))
}

/// The importer's side of [`resource_dir`]: the `file:///…/` URI of a directory, absolute,
/// percent-encoded (a temporary directory with spaces or `%` survives the FMU's decoding),
/// with a trailing slash; a Windows path `C:\x` becomes `file:///C:/x/`.
pub fn file_uri(dir: &Path) -> Result<String, String> {
    use percent_encoding::{utf8_percent_encode, AsciiSet, CONTROLS};
    const PATH: &AsciiSet = &CONTROLS
        .add(b' ')
        .add(b'"')
        .add(b'#')
        .add(b'%')
        .add(b'<')
        .add(b'>')
        .add(b'?')
        .add(b'`')
        .add(b'{')
        .add(b'}');
    let absolute = std::path::absolute(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut path = absolute
        .to_str()
        .ok_or_else(|| format!("{}: not UTF-8", absolute.display()))?
        .replace('\\', "/");
    if !path.starts_with('/') {
        path.insert(0, '/');
    }
    if !path.ends_with('/') {
        path.push('/');
    }
    Ok(format!("file://{}", utf8_percent_encode(&path, PATH)))
}

/// The most bytes the FMU reads of any one resource file. The largest the scenarios export is
/// 4618 bytes (horizontal-agitator's drillstring.json; the inputs and experiment files are
/// under 200); at about 420 bytes a string section and 100 a survey station, a thousand
/// sections over 20 000 stations (one every 0.25 m of a 5 km well) are 2.4 MB. A file beyond
/// the bound is refused, so a configuration replaced by a link to /dev/zero, or padded by
/// 200 MB, cannot make fmi2Instantiate take the importer's memory.
pub const MAX_RESOURCE_BYTES: u64 = 4 << 20;

/// The bytes of the resource file `path`, or `None` if there is none. Only a regular file (a
/// symlink to one is followed) of at most [`MAX_RESOURCE_BYTES`] is read: anything else is
/// refused naming what it is. On unix it is opened without blocking, so a FIFO put there is
/// refused at once instead of hanging fmi2Instantiate until something writes to it.
fn read_resource(path: &Path) -> Result<Option<Vec<u8>>, String> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NONBLOCK);
    let file = match options.open(path) {
        Ok(file) => file,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e.to_string()),
    };
    let metadata = file.metadata().map_err(|e| e.to_string())?;
    if !metadata.is_file() {
        return Err(format!(
            "it is {}, not a regular file",
            kind_of(&metadata.file_type())
        ));
    }
    let too_big = |size: u64| {
        format!("it holds {size} bytes, more than the {MAX_RESOURCE_BYTES} bytes a resource file of this FMU may have")
    };
    if metadata.len() > MAX_RESOURCE_BYTES {
        return Err(too_big(metadata.len()));
    }
    // Read one byte past the bound: a file that grows while it is read is refused too.
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    file.take(MAX_RESOURCE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_RESOURCE_BYTES {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(Some(bytes))
}

/// What a file that is not a regular file is, for the refusal.
fn kind_of(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// The file the exporter writes the unit's configuration into.
pub fn config_file_name(model_identifier: &str) -> String {
    format!("{model_identifier}.json")
}

/// The configuration file as the exporter writes it: the bytes the GUID covers.
pub fn config_bytes<C: serde::Serialize>(config: &C) -> Result<Vec<u8>, String> {
    serde_json::to_vec_pretty(config).map_err(|e| format!("configuration: {e}"))
}

/// The unit's configuration as read from the resource directory: the parsed value, the file's
/// bytes (the GUID covers them) and where it was found.
pub struct ConfigFile<C> {
    pub config: C,
    pub bytes: Vec<u8>,
    pub path: PathBuf,
}

impl<C: serde::Serialize> ConfigFile<C> {
    /// Whether the file is byte for byte what the exporter writes for the configuration it
    /// holds (a hand edit usually changes the layout, or a number's spelling).
    pub fn as_exported(&self) -> bool {
        config_bytes(&self.config).is_ok_and(|b| b == self.bytes)
    }
}

/// Read the unit's configuration `resources/<model_identifier>.json` from the resource
/// directory. Without a location, or without the file there, the FMU is refused with the file
/// named: it used to fall back to a built-in default, and the GUID mismatch that followed
/// spoke of anything but the missing file.
pub fn read_config<C: serde::de::DeserializeOwned>(
    location: Option<&str>,
    model_identifier: &str,
) -> Result<ConfigFile<C>, String> {
    let name = config_file_name(model_identifier);
    let Some(uri) = location.filter(|s| !s.trim().is_empty()) else {
        return Err(format!(
            "fmuResourceLocation is NULL or empty, so the configuration resources/{name} cannot be read (pass the URI of the unzipped FMU's resources directory)"
        ));
    };
    let path = resource_dir(uri)?.join(&name);
    let cannot = |why: &str| {
        format!(
            "cannot read the configuration resources/{name} at {} (fmuResourceLocation {uri}): {why}",
            path.display()
        )
    };
    let bytes = read_resource(&path)
        .map_err(|e| cannot(&e))?
        .ok_or_else(|| cannot("there is no such file"))?;
    let config = serde_json::from_slice(&bytes)
        .map_err(|e| format!("the configuration {}: {e}", path.display()))?;
    Ok(ConfigFile {
        config,
        bytes,
        path,
    })
}

/// The file the exporter writes the start values of the unit's connected inputs into: the
/// ports' values with the whole system at rest, so a master that initializes each unit once,
/// without iterating the loop between them, still starts every unit in equilibrium.
pub fn input_start_file_name(model_identifier: &str) -> String {
    format!("{model_identifier}.inputs.json")
}

/// Read the input start values (name → value) from the resource directory; none there: none.
/// The GUID covers them as the start values of the description, not the file's bytes: a file
/// with another value is refused by the GUID check, one with other white space is not (the
/// bound of [`MAX_RESOURCE_BYTES`] keeps such padding small).
pub fn load_input_starts(
    location: Option<&str>,
    model_identifier: &str,
) -> Result<Vec<(String, f64)>, String> {
    let Some(uri) = location.filter(|s| !s.is_empty()) else {
        return Ok(Vec::new());
    };
    let file = resource_dir(uri)?.join(input_start_file_name(model_identifier));
    let Some(bytes) =
        read_resource(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?
    else {
        return Ok(Vec::new());
    };
    let starts: std::collections::BTreeMap<String, f64> =
        serde_json::from_slice(&bytes).map_err(|e| format!("{}: {e}", file.display()))?;
    Ok(starts.into_iter().collect())
}

/// The file the exporter writes the scenario's experiment into (start, stop, communication
/// step): the FMU's `DefaultExperiment`, so a tool that takes an FMU's default steps it at the
/// step the set was exported for. The binary reads it too, since the GUID covers the
/// description it writes.
pub fn experiment_file_name(model_identifier: &str) -> String {
    format!("{model_identifier}.experiment.json")
}

/// `resources/<model_identifier>.experiment.json`: the `DefaultExperiment` of an exported unit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

impl Experiment {
    /// A start before the stop and a positive step, all finite: what a `DefaultExperiment`
    /// must be for an importer to use it.
    pub fn check(&self) -> Result<(), String> {
        let Experiment {
            start_time,
            stop_time,
            step_size,
        } = *self;
        if !(start_time.is_finite() && stop_time.is_finite() && step_size.is_finite()) {
            return Err(format!(
                "experiment start {start_time}, stop {stop_time}, step {step_size}: not all finite"
            ));
        }
        if stop_time <= start_time {
            return Err(format!(
                "experiment stop time {stop_time} s is not after its start time {start_time} s"
            ));
        }
        if step_size <= 0.0 {
            return Err(format!("experiment step {step_size} s is not positive"));
        }
        Ok(())
    }
}

/// Read the experiment from the resource directory; none there (an FMU exported before the
/// file existed, or a test instance): `None`, and the unit's built-in default applies. The GUID
/// covers it as the description's `DefaultExperiment` (as the input starts, above).
pub fn load_experiment(
    location: Option<&str>,
    model_identifier: &str,
) -> Result<Option<Experiment>, String> {
    let Some(uri) = location.filter(|s| !s.trim().is_empty()) else {
        return Ok(None);
    };
    let file = resource_dir(uri)?.join(experiment_file_name(model_identifier));
    let Some(bytes) =
        read_resource(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?
    else {
        return Ok(None);
    };
    let experiment: Experiment =
        serde_json::from_slice(&bytes).map_err(|e| format!("{}: {e}", file.display()))?;
    experiment
        .check()
        .map_err(|e| format!("{}: {e}", file.display()))?;
    Ok(Some(experiment))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_uri_forms_importers_send() {
        for uri in [
            "file:///opt/a%20b/resources/",
            "file:///opt/a%20b/resources",
            "file:/opt/a%20b/resources/",
            "file://localhost/opt/a%20b/resources",
        ] {
            let dir = resource_dir(uri).unwrap();
            assert_eq!(
                dir.components().collect::<Vec<_>>(),
                PathBuf::from("/opt/a b/resources")
                    .components()
                    .collect::<Vec<_>>(),
                "{uri}"
            );
        }
    }

    #[test]
    fn importer_uris_are_absolute_with_a_trailing_slash_and_decode_back() {
        let uri = file_uri(Path::new("/opt/a dir/100%/resources")).unwrap();
        assert_eq!(uri, "file:///opt/a%20dir/100%25/resources/");
        assert_eq!(
            resource_dir(&uri).unwrap(),
            PathBuf::from("/opt/a dir/100%/resources")
        );
    }

    #[test]
    fn windows_drive_paths_lose_the_leading_slash() {
        assert_eq!(
            resource_dir("file:///C:/fmu/resources/").unwrap(),
            PathBuf::from("C:/fmu/resources/")
        );
    }

    #[test]
    fn a_missing_location_or_file_is_refused_with_the_file_named() {
        for location in [None, Some(""), Some("  ")] {
            let e = read_config::<serde_json::Value>(location, "unit")
                .err()
                .expect("refused");
            assert!(
                e.contains("resources/unit.json") && e.contains("NULL or empty"),
                "{e}"
            );
        }
        let dir = std::env::temp_dir().join(format!("fmi2-resources-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let uri = format!("file://{}", dir.display());
        let e = read_config::<serde_json::Value>(Some(&uri), "unit")
            .err()
            .expect("refused");
        assert!(e.contains("resources/unit.json") && e.contains(&uri), "{e}");
        let exported = config_bytes(&serde_json::json!({"length": 4345.0})).expect("writes");
        std::fs::write(dir.join("unit.json"), &exported).expect("writes");
        let file = read_config::<serde_json::Value>(Some(&uri), "unit").expect("reads");
        assert!(file.as_exported() && file.bytes == exported);
        std::fs::write(dir.join("unit.json"), br#"{"length": 4344.0}"#).expect("writes");
        let edited = read_config::<serde_json::Value>(Some(&uri), "unit").expect("reads");
        assert!(!edited.as_exported());
        std::fs::remove_dir_all(&dir).expect("cleans up");
    }

    /// Issue 22: a configuration linked to /dev/zero took memory without bound, a FIFO blocked
    /// fmi2Instantiate for ever, and 200 MB of padding in the inputs file were read.
    #[cfg(unix)]
    #[test]
    fn devices_fifos_and_oversized_files_are_refused_at_once_naming_what_they_are() {
        let dir = std::env::temp_dir().join(format!("fmi2-not-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let uri = format!("file://{}", dir.display());
        let config = dir.join("unit.json");
        let begin = std::time::Instant::now();
        std::os::unix::fs::symlink("/dev/zero", &config).expect("symlink");
        let e = read_config::<serde_json::Value>(Some(&uri), "unit")
            .err()
            .expect("refused");
        assert!(
            e.contains("resources/unit.json")
                && e.contains("a character device, not a regular file"),
            "{e}"
        );
        std::fs::remove_file(&config).expect("cleans up");
        let path = std::ffi::CString::new(config.display().to_string()).expect("no NUL");
        // SAFETY: a NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(path.as_ptr(), 0o600) }, 0);
        let e = read_config::<serde_json::Value>(Some(&uri), "unit")
            .err()
            .expect("refused");
        assert!(e.contains("a FIFO (named pipe), not a regular file"), "{e}");
        assert!(begin.elapsed().as_secs_f64() < 1.0, "{:?}", begin.elapsed());
        std::fs::remove_file(&config).expect("cleans up");

        // A symlink to a regular file is read; one byte past the bound is not.
        std::fs::write(dir.join("real.json"), b"{}").expect("writes");
        std::os::unix::fs::symlink(dir.join("real.json"), &config).expect("symlink");
        assert!(read_config::<serde_json::Value>(Some(&uri), "unit").is_ok());
        let mut padded = br#"{"quill_force": 0}"#.to_vec();
        padded.resize(MAX_RESOURCE_BYTES as usize + 1, b' ');
        std::fs::write(dir.join(input_start_file_name("unit")), &padded).expect("writes");
        let e = load_input_starts(Some(&uri), "unit").unwrap_err();
        assert!(
            e.contains("unit.inputs.json")
                && e.contains(&format!(
                    "holds {} bytes, more than the {MAX_RESOURCE_BYTES}",
                    padded.len()
                )),
            "{e}"
        );
        padded.truncate(MAX_RESOURCE_BYTES as usize);
        std::fs::write(dir.join(input_start_file_name("unit")), &padded).expect("writes");
        assert_eq!(
            load_input_starts(Some(&uri), "unit").expect("at the bound"),
            [("quill_force".to_string(), 0.0)]
        );
        std::fs::create_dir(dir.join(experiment_file_name("unit"))).expect("a directory");
        let e = load_experiment(Some(&uri), "unit").unwrap_err();
        assert!(
            e.contains("unit.experiment.json") && e.contains("a directory"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).expect("cleans up");
    }

    #[test]
    fn the_experiment_file_is_read_and_a_bad_one_refused_naming_it() {
        let dir = std::env::temp_dir().join(format!("fmi2-experiment-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let uri = format!("file://{}", dir.display());
        assert_eq!(load_experiment(Some(&uri), "unit").expect("no file"), None);
        assert_eq!(load_experiment(None, "unit").expect("no location"), None);
        let experiment = Experiment {
            start_time: 0.0,
            stop_time: 40.0,
            step_size: 1e-3,
        };
        std::fs::write(
            dir.join(experiment_file_name("unit")),
            serde_json::to_vec(&experiment).expect("serializes"),
        )
        .expect("writes");
        assert_eq!(
            load_experiment(Some(&uri), "unit").expect("reads"),
            Some(experiment)
        );
        std::fs::write(
            dir.join(experiment_file_name("unit")),
            br#"{"start_time": 0, "stop_time": 40, "step_size": 0}"#,
        )
        .expect("writes");
        let e = load_experiment(Some(&uri), "unit").unwrap_err();
        assert!(
            e.contains("unit.experiment.json") && e.contains("step 0 s is not positive"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).expect("cleans up");
    }

    #[test]
    fn refuses_other_schemes() {
        let e = resource_dir("http://example.com/r").unwrap_err();
        assert!(e.contains("http://example.com/r"), "{e}");
    }
}
