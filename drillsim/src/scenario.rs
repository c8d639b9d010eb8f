//! The scenario file: one TOML document describing a drilling case end to end (rig, fluid,
//! well path, string, BHA, bit and rock, simulation settings). SI units throughout, except
//! survey angles in degrees as surveys are written. Unknown keys and missing sections are
//! refused by the parser; physically impossible values by [`Scenario::validate`], with the
//! field and the value in the message.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::section::Derived;

pub use fmu_topdrive::hoist::HoistMode;

pub use crate::survey_file::SurveyStation;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub meta: Meta,
    pub simulation: Simulation,
    /// `[top_drive]`: the top-drive unit's parameters (`fmu_topdrive::Params`, the `params` of
    /// its `resources/topdrive.json`), read over its defaults as `[bha]` is; what the scenario
    /// derives for it (the gear ratio, the control gains, the auto-driller's design stiffness)
    /// is set at export. Left out: the unit's defaults, the thesis's rig.
    #[serde(skip)]
    pub top_drive: fmu_topdrive::Params,
    /// `[top_drive] autodriller.wob_ramp_rate = "tuned"`: the export sets the auto-driller's
    /// WOB rate of application from the string (`configs::wob_ramp_rate`). A number is the
    /// driller's own setting; left out, the unit's 0: no limit.
    #[serde(skip)]
    pub wob_ramp_rate_tuned: bool,
    /// `[operation]`: the top drive's command inputs at the start of the run
    /// (`fmu_topdrive::Inputs` but the quill's port: `speed_setpoint`, `wob_setpoint`,
    /// `rop_setpoint`, `block_velocity_setpoint`, `pumps_on`), by the FMU's input names.
    #[serde(skip)]
    pub operation: fmu_topdrive::Inputs,
    pub fluid: Fluid,
    pub well: Well,
    /// `[string]`: the drill-string unit's configuration (`fmu_drillstring::config::Config`),
    /// read as `[bha]` is.
    #[serde(skip)]
    pub string: fmu_drillstring::config::Config,
    /// `[bha]`: the BHA unit's configuration (`fmu_bha::Config`, the schema of its
    /// `resources/bha.json`), read over its defaults (`section.rs`); what the scenario derives
    /// for it is set at export (`configs.rs`).
    #[serde(skip)]
    pub bha: fmu_bha::Config,
    pub bit_rock: BitRockSection,
    /// `[[schedule]]`: the operation sequence, values the run sets at times (`schedule.rs`).
    #[serde(default)]
    pub schedule: Vec<ScheduleEntry>,
    /// The folder of the scenario file: files the scenario names are read from there.
    #[serde(skip)]
    pub dir: Option<std::path::PathBuf>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    pub name: String,
    pub description: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Simulated time [s].
    #[serde(deserialize_with = "quantity::de::time")]
    pub stop_time: f64,
    /// Communication step of the co-simulation [s].
    #[serde(deserialize_with = "quantity::de::time")]
    pub step: f64,
    /// The unit system of what the run prints and exports: "si" (the default), "metric" or
    /// "field" (`--units` overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<String>,
    /// Record depth profiles every this many seconds into profiles.csv and draw profiles.png
    /// (`--profiles` overrides it; absent: none recorded).
    #[serde(
        default,
        deserialize_with = "quantity::de::optional::time",
        skip_serializing_if = "Option::is_none"
    )]
    pub profiles: Option<f64>,
    /// The drilling log's depth bin [m] (`--log-interval` overrides it; absent: about 30 bins
    /// over the depth the run drills).
    #[serde(
        default,
        deserialize_with = "quantity::de::optional::length",
        skip_serializing_if = "Option::is_none"
    )]
    pub log_interval: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Mud density [kg/m³].
    #[serde(deserialize_with = "quantity::de::density")]
    pub density: f64,
    /// Effective viscosity μ_e for the torsional viscous damping [Pa·s].
    #[serde(deserialize_with = "quantity::de::viscosity")]
    pub viscosity: f64,
    /// Darcy–Weisbach friction factors for the pipe and annular flow [1] (α_p, α_a).
    pub pipe_friction_factor: f64,
    pub annulus_friction_factor: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "WellSection")]
pub struct Well {
    /// Hole (wellbore) radius [m].
    pub hole_radius: f64,
    /// The stations, the section's own or read from `survey_file`.
    pub survey: Vec<SurveyStation>,
    /// The survey file the stations were read from (CSV or WITSML, `survey_file.rs`), as
    /// written: relative to the scenario's folder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey_file: Option<String>,
    /// The file's measured-depth unit when it does not say.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey_md_unit: Option<String>,
}

/// `[well]` as written: the hole by its radius or, as a bit size is quoted, its diameter; the
/// survey as stations or a file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WellSection {
    #[serde(default, deserialize_with = "quantity::de::optional::length")]
    hole_radius: Option<f64>,
    #[serde(default, deserialize_with = "quantity::de::optional::length")]
    hole_diameter: Option<f64>,
    survey: Option<Vec<SurveyStation>>,
    survey_file: Option<String>,
    survey_md_unit: Option<String>,
}

impl TryFrom<WellSection> for Well {
    type Error = String;

    fn try_from(w: WellSection) -> Result<Well, String> {
        let hole_radius = match (w.hole_radius, w.hole_diameter) {
            (Some(r), None) => r,
            (None, Some(d)) => d / 2.0,
            (Some(_), Some(_)) => {
                return Err("well: give hole_radius or hole_diameter, not both".into())
            }
            (None, None) => return Err("well: give hole_diameter (or hole_radius)".into()),
        };
        let survey = match (w.survey, &w.survey_file) {
            (Some(s), None) => s,
            // Read when the scenario's folder is known (`Scenario::read_in`).
            (None, Some(_)) => Vec::new(),
            (Some(_), Some(_)) => {
                return Err("well: give [[well.survey]] stations or survey_file, not both".into())
            }
            (None, None) => {
                return Err(
                    "well: give survey_file (CSV or WITSML) or [[well.survey]] stations".into(),
                )
            }
        };
        if w.survey_md_unit.is_some() && w.survey_file.is_none() {
            return Err(
                "well.survey_md_unit: the unit of a survey_file's MD; no survey_file is given"
                    .into(),
            );
        }
        Ok(Well {
            hole_radius,
            survey,
            survey_file: w.survey_file,
            survey_md_unit: w.survey_md_unit,
        })
    }
}

/// What the exporter sets in the top drive's parameters from the rest of the scenario
/// (`configs::topdrive_config`), refused in `[top_drive]`.
#[rustfmt::skip]
const TOPDRIVE_DERIVED: [Derived; 8] = [
    Derived { key: "gearbox.ratio", from: "the highest speed set-point, operation's or schedule's (n = 188.4 / speed, Appx C)" },
    Derived { key: "control.soft_torque_gain", from: "the string (tuned at export, docs/MODEL.md §2.7)" },
    Derived { key: "control.soft_torque_integral_gain", from: "the string (tuned at export, docs/MODEL.md §2.7)" },
    Derived { key: "control.soft_torque_inertia", from: "the string (tuned at export, docs/MODEL.md §2.7)" },
    Derived { key: "control.z_torque_impedance", from: "the string (tuned at export, docs/MODEL.md §2.7)" },
    Derived { key: "control.torque_filter_time", from: "the string (tuned at export, docs/MODEL.md §2.7)" },
    Derived { key: "control.z_torque_lowpass_time", from: "the string (tuned at export, docs/MODEL.md §2.7)" },
    Derived { key: "autodriller.design_string_stiffness", from: "the string's and BHA's axial stiffness" },
];

/// `[top_drive] autodriller.wob_ramp_rate = "tuned"` taken out of the section (the rest of
/// it is the unit's parameters): the auto-driller's WOB rate of application is a rig setting,
/// a number the file may give, or the export's tuning to the string (`configs::wob_ramp_rate`).
/// Not tuned unless asked: the thesis's cases load the bit as the plain auto-driller does, and
/// their documented results (the stiff drive's stick-slip on V7) rest on that (docs/MODEL.md
/// §2.7).
fn take_tuned(top_drive: &mut toml::Table) -> bool {
    let Some(toml::Value::Table(autodriller)) = top_drive.get_mut("autodriller") else {
        return false;
    };
    match autodriller.get("wob_ramp_rate") {
        Some(toml::Value::String(word)) if word == "tuned" => {
            autodriller.remove("wob_ramp_rate");
            true
        }
        _ => false,
    }
}

/// The quill's port among the top drive's inputs, refused in `[operation]`.
#[rustfmt::skip]
const OPERATION_DERIVED: [Derived; 2] = [
    Derived { key: "quill_force", from: "the drill string (the quill's port, docs/PORTS.md)" },
    Derived { key: "quill_torque", from: "the drill string (the quill's port, docs/PORTS.md)" },
];

/// What the exporter sets in the drill string's configuration from the rest of the scenario
/// (`configs::drillstring_config`), refused in `[string]`.
#[rustfmt::skip]
const STRING_DERIVED: [Derived; 6] = [
    Derived { key: "survey", from: "well.survey" },
    Derived { key: "wellbore_radius", from: "well.hole_radius" },
    Derived { key: "fluid", from: "[fluid]" },
    Derived { key: "bha_length", from: "[bha] (its components)" },
    Derived { key: "bottom_contact_stiffness", from: "[bit_rock] (the law's rock contact)" },
    Derived { key: "bottom_contact_damping", from: "[bit_rock] (the law's rock contact)" },
];

/// What `[string]` leaves out: the unit's defaults, but `combined` friction, where rotation
/// relieves the axial drag as it does in a real well (the thesis's `separate` keeps the axial
/// static friction of a string at rest, so a deviated string can hang on the wall while it
/// turns; its scenarios say so).
fn string_defaults() -> fmu_drillstring::config::Config {
    let mut c = fmu_drillstring::config::Config::default();
    c.friction.mode = fmu_drillstring::friction::FrictionMode::Combined;
    c
}

/// What the exporter sets in the BHA's configuration from the rest of the scenario
/// (`configs::bha_config`), refused in `[bha]`.
#[rustfmt::skip]
const BHA_DERIVED: [Derived; 12] = [
    Derived { key: "wellbore_radius", from: "well.hole_radius" },
    Derived { key: "inclination", from: "well.survey (the hole's direction at the BHA's middle)" },
    Derived { key: "buoyancy_factor", from: "fluid.density and bha.material.density" },
    Derived { key: "fluid_density", from: "fluid.density" },
    Derived { key: "friction_mode", from: "string.friction.mode" },
    Derived { key: "axial_friction", from: "string.friction (one wall)" },
    Derived { key: "tangential_friction.stick_stiffness", from: "string.friction.stick_stiffness" },
    Derived { key: "tangential_friction.stick_damping", from: "string.friction.stick_damping" },
    Derived { key: "tangential_friction.stick_velocity", from: "string.friction.stick_velocity" },
    Derived { key: "top", from: "the drill string (its last half segment: docs/PORTS.md §3)" },
    Derived { key: "bit_contact_stiffness", from: "[bit_rock] (the law's rock contact)" },
    Derived { key: "bit_contact_damping", from: "[bit_rock] (the law's rock contact)" },
];

/// One `[[schedule]]` entry: at `at` seconds, set each `unit.variable = value` it lists (an
/// input or a tunable parameter, by the FMU's names), over `ramp` seconds (linearly, from the
/// value then; a Real only) or at once.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScheduleEntry {
    #[serde(deserialize_with = "quantity::de::time")]
    pub at: f64,
    #[serde(default, deserialize_with = "quantity::de::time")]
    pub ramp: f64,
    /// What the entry waits for from `at` on: `"on bottom"`, `"off bottom"` (the bit–rock
    /// unit's bit force above or below 1 kN) or `"unit.variable > value"` (or `<`, the value
    /// a number or a quantity in the variable's unit).
    #[serde(default)]
    pub when: Option<String>,
    /// `unit = { variable = value, ... }` (a dotted key `unit.variable = value`).
    #[serde(flatten)]
    pub set: toml::Table,
}

/// `[bit_rock]`: `law` names the bit–rock unit that drives the bit (omitted: the first law
/// the registry lists, the thesis's); every other key is one of that unit's parameters by its
/// FMU name (docs/PARAMETERS.md). The unit's registry entry reads and checks them
/// (`units.rs`), so nothing here knows any law's constants.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct BitRockSection {
    pub law: Option<String>,
    #[serde(flatten)]
    pub keys: toml::Table,
}

impl BitRockSection {
    /// Older scenario spellings of parameter names, still read: `off_bottom` is every law's
    /// `initial_gap`.
    pub const ALIASES: [(&'static str, &'static str); 1] = [("off_bottom", "initial_gap")];

    /// The parameter a key of the section sets.
    pub fn parameter(key: &str) -> &str {
        Self::ALIASES
            .iter()
            .find(|(old, _)| *old == key)
            .map_or(key, |(_, name)| name)
    }

    /// The gap between bit and hole bottom at the start [m] (`initial_gap`, a parameter of
    /// every law; 0 unless given; a value that is not a number is the law's to refuse).
    pub fn initial_gap(&self) -> f64 {
        self.keys
            .iter()
            .find(|(k, _)| Self::parameter(k) == "initial_gap")
            .and_then(|(_, v)| crate::section::number(v))
            .unwrap_or(0.0)
    }
}

/// Collects "field = value: why" problems, so one run reports all of them.
struct Checker(Vec<String>);

impl Checker {
    fn positive(&mut self, field: impl AsRef<str>, value: f64) {
        if !(value > 0.0 && value.is_finite()) {
            self.0.push(format!(
                "{} = {value}: must be a positive number",
                field.as_ref()
            ));
        }
    }
    fn non_negative(&mut self, field: impl AsRef<str>, value: f64) {
        if !(value >= 0.0 && value.is_finite()) {
            self.0.push(format!(
                "{} = {value}: must be zero or positive",
                field.as_ref()
            ));
        }
    }
    fn finite(&mut self, field: impl AsRef<str>, value: f64) {
        if !value.is_finite() {
            self.0.push(format!(
                "{} = {value}: must be a finite number",
                field.as_ref()
            ));
        }
    }
    fn that(&mut self, ok: bool, message: impl FnOnce() -> String) {
        if !ok {
            self.0.push(message());
        }
    }
}

impl Scenario {
    /// Read a scenario file and check what the scenario itself knows (tests; a run also
    /// asks the units: `units::checked`).
    #[cfg(test)]
    pub fn load(path: &Path) -> Result<Scenario, String> {
        let s = Self::read_file(path, &[])?;
        report(s.problems()).map_err(|e| format!("scenario {}: {e}", path.display()))?;
        Ok(s)
    }

    /// Read a scenario file without checking its values (its structure is checked).
    pub fn read_file(path: &Path, overrides: &[String]) -> Result<Scenario, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read scenario {}: {e}", path.display()))?;
        let mut s = Self::read_in(&text, overrides, path.parent())
            .map_err(|e| format!("scenario {}: {e}", path.display()))?;
        s.dir = path.parent().map(Path::to_path_buf);
        Ok(s)
    }

    pub fn parse(text: &str) -> Result<Scenario, String> {
        Self::parse_with(text, &[])
    }

    pub fn parse_with(text: &str, overrides: &[String]) -> Result<Scenario, String> {
        let s = Self::read(text, overrides)?;
        report(s.problems())?;
        Ok(s)
    }

    /// Parse with `key.path=value` overrides (`--with`, e.g. `top_drive.control.mode=z_torque`) put
    /// into the TOML before it is read, so an override is checked like the file's own value.
    /// The value is read as TOML (a number, a boolean) and otherwise taken as a string.
    pub fn read(text: &str, overrides: &[String]) -> Result<Scenario, String> {
        Self::read_in(text, overrides, None)
    }

    /// How to show quantities: `cli` (`--units`) over `[simulation] units`, SI if neither.
    pub fn shown(&self, cli: Option<&str>) -> Result<crate::shown::Shown, String> {
        crate::shown::Shown::named(cli.or(self.simulation.units.as_deref()))
    }

    /// [`Scenario::read`], the files it names (the survey) read from `dir` (`None`: the
    /// working folder).
    fn read_in(text: &str, overrides: &[String], dir: Option<&Path>) -> Result<Scenario, String> {
        let mut doc: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
        for o in overrides {
            let (path, value) = o
                .split_once('=')
                .ok_or_else(|| format!("--with {o}: expected key.path=value"))?;
            let value = value.trim();
            let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| toml::Value::String(value.to_string()));
            let keys: Vec<&str> = path.trim().split('.').collect();
            let (last, tables) = keys
                .split_last()
                .ok_or_else(|| format!("--with {o}: no key"))?;
            // A table the file leaves out is made: its section keeps the unit's defaults, and
            // a key no section has is refused when the scenario is read, by its path.
            let mut table = &mut doc;
            for (i, k) in tables.iter().enumerate() {
                table = table
                    .entry(k.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .ok_or_else(|| {
                        format!(
                            "--with {o}: {} is a value in the scenario, not a table",
                            keys[..=i].join(".")
                        )
                    })?;
            }
            table.insert(last.to_string(), parsed);
        }
        for part in ["string", "bha"] {
            if let Some(toml::Value::Table(section)) = doc.get_mut(part) {
                crate::legacy::material(section);
            }
        }
        crate::legacy::rig(&mut doc).map_err(in_one)?;
        let top_drive = match doc.remove("top_drive") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t,
            Some(other) => return Err(format!("top_drive: a table, not {other}")),
        };
        let operation = doc.remove("operation");
        let string = doc.remove("string");
        let bha = doc.remove("bha");
        let mut scenario: Scenario = toml::Value::Table(doc)
            .try_into()
            .map_err(|e: toml::de::Error| e.to_string())?;
        let mut top_drive = top_drive;
        scenario.wob_ramp_rate_tuned = take_tuned(&mut top_drive);
        scenario.top_drive = crate::section::read(
            "top_drive",
            top_drive,
            fmu_topdrive::Params::default(),
            &TOPDRIVE_DERIVED,
        )
        .map_err(in_one)?;
        let Some(toml::Value::Table(operation)) = operation else {
            return Err(
                "missing field `operation`: the scenario needs its [operation] section (the set-points)"
                    .into(),
            );
        };
        scenario.operation = crate::section::read(
            "operation",
            operation,
            fmu_topdrive::Inputs::default(),
            &OPERATION_DERIVED,
        )
        .map_err(in_one)?;
        let Some(toml::Value::Table(mut string)) = string else {
            return Err("missing field `string`: the scenario needs its [string] section".into());
        };
        crate::legacy::string(&mut string);
        scenario.string =
            crate::section::read("string", string, string_defaults(), &STRING_DERIVED)
                .map_err(in_one)?;
        let Some(toml::Value::Table(mut bha)) = bha else {
            return Err("missing field `bha`: the scenario needs its [bha] section".into());
        };
        let flow = scenario.top_drive.pumps.mean_flow_rate;
        crate::legacy::bha(&mut bha, flow).map_err(in_one)?;
        scenario.bha = crate::section::read("bha", bha, fmu_bha::Config::default(), &BHA_DERIVED)
            .map_err(in_one)?;
        if let Some(file) = &scenario.well.survey_file {
            let path = dir.map_or_else(|| Path::new(file).to_path_buf(), |d| d.join(file));
            scenario.well.survey =
                crate::survey_file::read(&path, scenario.well.survey_md_unit.as_deref())
                    .map_err(|e| format!("well.survey_file: {e}"))?;
        }
        Ok(scenario)
    }

    /// Every value the top drive's command input `variable` (an `[operation]` key, the FMU's
    /// input name) takes in the run, in SI: `[operation]`'s, then each one the schedule sets,
    /// read as `[operation]` reads it (a number or a quantity, `"160 rpm"`; one that does not
    /// read is `schedule.rs`'s to refuse).
    pub fn set_points(&self, variable: &str) -> Vec<f64> {
        let value = |inputs: fmu_topdrive::Inputs| {
            toml::Value::try_from(inputs)
                .ok()?
                .get(variable)
                .and_then(crate::section::number)
        };
        let scheduled = self
            .schedule
            .iter()
            .filter_map(|e| e.set.get("topdrive")?.get(variable))
            .filter_map(|v| {
                let given = toml::Table::from_iter([(variable.to_string(), v.clone())]);
                crate::section::read("operation", given, self.operation, &[]).ok()
            });
        std::iter::once(self.operation)
            .chain(scheduled)
            .filter_map(value)
            .collect()
    }

    /// Measured depth of the bit at the start: string plus BHA [m].
    pub fn bit_depth(&self) -> f64 {
        self.string.sections.iter().map(|s| s.length).sum::<f64>()
            + self.bha.components.iter().map(|c| c.length).sum::<f64>()
    }

    /// What is wrong with the scenario that no unit is asked about (the units' own checks of
    /// their parts are the registry's: `units::problems`).
    pub fn problems(&self) -> Vec<String> {
        let mut c = Checker(Vec::new());
        if let Err(e) = self.shown(None) {
            c.0.push(format!("simulation.{e}"));
        }
        c.positive("simulation.stop_time", self.simulation.stop_time);
        c.positive("simulation.step", self.simulation.step);
        if let Some(interval) = self.simulation.profiles {
            c.positive("simulation.profiles", interval);
        }
        if let Some(interval) = self.simulation.log_interval {
            c.positive("simulation.log_interval", interval);
        }
        c.that(self.simulation.step <= self.simulation.stop_time, || {
            format!(
                "simulation.step = {} is longer than simulation.stop_time = {}",
                self.simulation.step, self.simulation.stop_time
            )
        });
        if self.simulation.step > 0.0 && self.simulation.step <= self.simulation.stop_time {
            let length = master::algorithm::check_run_length(
                self.simulation.step,
                self.simulation.stop_time,
            );
            c.that(length.is_ok(), || {
                format!(
                    "simulation: {}",
                    length.clone().err().map(String::from).unwrap_or_default()
                )
            });
        }

        // The gear ratio is made from the speed setpoint (n = 188.4 / speed), so it must be
        // one a gearbox can have; the unit's input ranges say the rest.
        let o = &self.operation;
        c.positive("operation.speed_setpoint", o.speed_setpoint);
        c.finite(
            "operation.block_velocity_setpoint",
            o.block_velocity_setpoint,
        );
        c.non_negative("operation.wob_setpoint", o.wob_setpoint);
        c.non_negative("operation.rop_setpoint", o.rop_setpoint);

        let w = &self.well;
        c.that(w.survey.len() >= 2, || {
            format!(
                "well.survey has {} stations: at least 2 are needed",
                w.survey.len()
            )
        });
        for (i, s) in w.survey.iter().enumerate() {
            c.non_negative(format!("well.survey[{i}].md"), s.md);
            c.that((0.0..=180.0).contains(&s.inclination), || {
                format!(
                    "well.survey[{i}].inclination = {}: must be in [0, 180] degrees",
                    s.inclination
                )
            });
            c.that((0.0..360.0).contains(&s.azimuth), || {
                format!(
                    "well.survey[{i}].azimuth = {}: must be in [0, 360) degrees",
                    s.azimuth
                )
            });
            if i > 0 {
                let prev = w.survey[i - 1].md;
                c.that(s.md > prev, || format!("well.survey[{i}].md = {}: measured depth must increase (previous station {prev})", s.md));
            }
        }

        let off_bottom = self.bit_rock.initial_gap();

        if let Some(last) = w.survey.last() {
            let depth = self.bit_depth() + off_bottom;
            c.that(depth <= last.md + 1e-6, || {
                format!(
                    "well.survey ends at md = {} but the string and BHA reach {depth:.2} m",
                    last.md
                )
            });
        }
        c.0
    }
}

/// A scenario's enum in snake_case, as a file may spell it (the units' enums serialise as
/// their variant names, `ConstantSpeed`, and read the file's `constant_speed` as an alias).
pub fn spelled(value: &impl Serialize) -> String {
    let name = serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    let mut out = String::new();
    for (i, ch) in name.chars().enumerate() {
        if ch.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(ch.to_ascii_lowercase());
    }
    out
}

/// One message for every problem found, or none.
pub fn report(problems: Vec<String>) -> Result<(), String> {
    if problems.is_empty() {
        Ok(())
    } else {
        Err(in_one(problems))
    }
}

/// Problems as one message.
fn in_one(problems: Vec<String>) -> String {
    format!(
        "{} problem(s):\n  {}",
        problems.len(),
        problems.join("\n  ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEFAULT: &str = include_str!("../../scenarios/septimus-horizontal.toml");

    #[test]
    fn the_default_scenario_is_valid() {
        let s = Scenario::parse(DEFAULT).unwrap();
        assert_eq!(s.string.segment_count(), 45, "Table 5.2");
        assert_eq!(s.bha.body_count(), 35, "Table 5.3");
        assert!((s.bha.components.iter().map(|c| c.length).sum::<f64>() - 56.2).abs() < 1e-9);
    }

    #[test]
    fn a_string_without_a_friction_mode_gets_combined_friction() {
        let line =
            "mode = \"combined\"                   # \"separate\" (thesis) or \"combined\"\n";
        assert!(DEFAULT.contains(line));
        let s = Scenario::parse(&DEFAULT.replacen(line, "", 1)).expect("valid");
        assert_eq!(
            s.string.friction.mode,
            fmu_drillstring::friction::FrictionMode::Combined
        );
        // The unit's own default is the thesis's.
        assert_eq!(
            fmu_drillstring::config::Config::default().friction.mode,
            fmu_drillstring::friction::FrictionMode::Separate
        );
    }

    #[test]
    fn unknown_key_is_refused_by_name() {
        let e = broken("[top_drive.pumps]\n", "[top_drive.pumps]\nflow_rat = 1.0\n");
        assert!(e.contains("unknown field `flow_rat`"), "{e}");
    }

    #[test]
    fn missing_section_is_refused_by_name() {
        let start = DEFAULT.find("[fluid]").unwrap();
        let end = DEFAULT[start..].find("\n[").unwrap() + start + 1;
        let text = format!("{}{}", &DEFAULT[..start], &DEFAULT[end..]);
        let e = Scenario::parse(&text).unwrap_err();
        assert!(e.contains("missing field `fluid`"), "{e}");
    }

    fn broken(from: &str, to: &str) -> String {
        assert!(DEFAULT.contains(from), "{from}");
        Scenario::parse(&DEFAULT.replacen(from, to, 1)).unwrap_err()
    }

    #[test]
    fn survey_md_must_increase() {
        let e = broken("md = 1720.0", "md = 0.0");
        assert!(
            e.contains("well.survey[1].md = 0: measured depth must increase"),
            "{e}"
        );
    }

    #[test]
    fn with_overrides_are_read_and_checked_like_the_files_own_values() {
        use fmu_topdrive::control::ControlMode;
        use fmu_topdrive::supply::DriveMode;
        const VERTICAL: &str = include_str!("../../scenarios/vertical-stick-slip.toml");
        let checked = |withs: &[&str]| {
            let withs: Vec<String> = withs.iter().map(|w| w.to_string()).collect();
            Scenario::read(VERTICAL, &withs).and_then(crate::units::checked)
        };
        // `control` is a table the file leaves out: --with makes it.
        let s = checked(&[
            "top_drive.drive_mode=variable_frequency",
            "top_drive.control.mode=z_torque",
            "simulation.stop_time=7",
        ])
        .expect("valid");
        assert_eq!(s.top_drive.drive_mode, DriveMode::VariableFrequency);
        assert_eq!(s.top_drive.control.mode, ControlMode::ZTorque);
        assert_eq!(s.simulation.stop_time, 7.0);
        // The depth profiles' interval: absent by default, a quantity of time, positive.
        assert_eq!(s.simulation.profiles, None);
        let s = checked(&["simulation.profiles=\"500 ms\""]).expect("valid");
        assert_eq!(s.simulation.profiles, Some(0.5));
        let e = checked(&["simulation.profiles=-1"]).unwrap_err();
        assert!(
            e.contains("simulation.profiles = -1: must be a positive number"),
            "{e}"
        );
        // The drilling log's bin: a length, positive.
        assert_eq!(s.simulation.log_interval, None);
        let s = checked(&["simulation.log_interval=\"2 in\""]).expect("valid");
        assert!((s.simulation.log_interval.unwrap() - 0.0508).abs() < 1e-15);
        let e = checked(&["simulation.log_interval=0"]).unwrap_err();
        assert!(
            e.contains("simulation.log_interval = 0: must be a positive number"),
            "{e}"
        );
        let e = checked(&["simulation.log_interval=\"5 s\""]).unwrap_err();
        assert!(e.contains("simulation.log_interval"), "{e}");
        // The file's own drive is direct-on-line: a mitigating mode is refused by the unit,
        // named by the scenario's key and the FMU parameter.
        let e = checked(&["top_drive.control.mode=soft_torque"]).unwrap_err();
        assert!(
            e.contains("top_drive.control.mode = 1: soft_torque (1) and z_torque (2) act through the V/f drive: needs drive_mode = variable_frequency (1) (topdrive parameter control_mode)"),
            "{e}"
        );
        let e = checked(&["top_drive.control.mode=gentle"]).unwrap_err();
        assert!(
            e.contains("top_drive.control.mode: unknown variant `gentle`"),
            "{e}"
        );
        let e = checked(&["top_drive.motr.inertia=1"]).unwrap_err();
        assert!(e.contains("top_drive.motr: unknown field `motr`"), "{e}");
        let e = checked(&["meta.name.x=1"]).unwrap_err();
        assert!(
            e.contains("meta.name is a value in the scenario, not a table"),
            "{e}"
        );
        let e = checked(&["top_drive.drive_mode"]).unwrap_err();
        assert!(e.contains("expected key.path=value"), "{e}");
        // A unit range, named by the section's key.
        let e = checked(&["top_drive.motor.rated_voltage=-1"]).unwrap_err();
        assert!(
            e.contains("top_drive.motor.rated_voltage = -1 V is outside its physical range [1, inf] (topdrive parameter motor_rated_voltage)"),
            "{e}"
        );
        // The old layout's spelling on a file of the new one that says the same: refused, not
        // silently one or the other.
        let e = checked(&["rig.top_drive.drive=vfd"]).unwrap_err();
        assert!(e.contains("top_drive.drive_mode is given twice"), "{e}");
        // What the exporter makes is refused where it would be ignored.
        let e = checked(&["top_drive.gearbox.ratio=30"]).unwrap_err();
        assert!(
            e.contains("top_drive.gearbox.ratio: set by the highest speed set-point"),
            "{e}"
        );
        let e = checked(&["operation.quill_force=1"]).unwrap_err();
        assert!(
            e.contains("operation.quill_force: set by the drill string"),
            "{e}"
        );
    }
}
