//! `fmuResourceLocation` URIs and the unit's configuration file inside them.

use std::path::PathBuf;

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
    let bytes = std::fs::read(&path).map_err(|e| {
        format!(
            "cannot read the configuration resources/{name} at {} (fmuResourceLocation {uri}): {e}",
            path.display()
        )
    })?;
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
pub fn load_input_starts(
    location: Option<&str>,
    model_identifier: &str,
) -> Result<Vec<(String, f64)>, String> {
    let Some(uri) = location.filter(|s| !s.is_empty()) else {
        return Ok(Vec::new());
    };
    let file = resource_dir(uri)?.join(input_start_file_name(model_identifier));
    if !file.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(&file)
        .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let starts: std::collections::BTreeMap<String, f64> =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", file.display()))?;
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
/// file existed, or a test instance): `None`, and the unit's built-in default applies.
pub fn load_experiment(
    location: Option<&str>,
    model_identifier: &str,
) -> Result<Option<Experiment>, String> {
    let Some(uri) = location.filter(|s| !s.trim().is_empty()) else {
        return Ok(None);
    };
    let file = resource_dir(uri)?.join(experiment_file_name(model_identifier));
    if !file.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&file)
        .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let experiment: Experiment =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", file.display()))?;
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
