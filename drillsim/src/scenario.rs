//! The scenario file: one TOML document describing a drilling case end to end (rig, fluid,
//! well path, string, BHA, bit and rock, simulation settings). SI units throughout, except
//! survey angles in degrees as surveys are written. Unknown keys and missing sections are
//! refused by the parser; physically impossible values by [`Scenario::validate`], with the
//! field and the value in the message.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::section::Derived;

// The units' own types where the scenario says what the unit says.
pub use fmu_topdrive::hoist::HoistMode;
pub use fmu_topdrive::supply::DriveMode;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub meta: Meta,
    pub simulation: Simulation,
    pub rig: Rig,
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
    pub stop_time: f64,
    /// Communication step of the co-simulation [s].
    pub step: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rig {
    pub top_drive: TopDrive,
    pub hoist: Hoist,
    pub pumps: Pumps,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopDrive {
    pub drive: DriveMode,
    /// Torsional-vibration control through the V/f drive's speed loop: `stiff` (the default),
    /// `soft_torque` or `z_torque` (docs/MODEL.md §2.7); the gains are tuned from the string.
    #[serde(default)]
    pub control: fmu_topdrive::control::ControlMode,
    /// Desired string (quill) speed [rad/s]; also sets the gear ratio n = 188.4 / speed (Appx C).
    pub speed_setpoint: f64,
    /// Motor: stator/rotor leakage and magnetizing inductance [H], resistances [Ω], inertia
    /// [kg·m²], rotor damping [N·m·s], pole pairs, supply frequency [rad/s] and line voltage [V].
    pub stator_leakage_inductance: f64,
    pub rotor_leakage_inductance: f64,
    pub magnetizing_inductance: f64,
    pub stator_resistance: f64,
    pub rotor_resistance: f64,
    pub rotor_inertia: f64,
    pub rotor_damping: f64,
    pub pole_pairs: u32,
    pub supply_frequency: f64,
    pub line_voltage: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hoist {
    pub mode: HoistMode,
    /// [m/s], downhole positive.
    pub block_velocity: f64,
    /// [N].
    pub wob_setpoint: f64,
    /// [m/s].
    pub rop_setpoint: f64,
    /// Travelling block and swivel [kg] (Table B.1).
    pub block_mass: f64,
    /// Cable and derrick [N/m] (Table B.1).
    pub cable_stiffness: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pumps {
    pub on: bool,
    /// Q(t) = mean + amplitude · sin(frequency · t) [m³/s, m³/s, rad/s] (Appx C).
    pub flow_rate_mean: f64,
    pub flow_rate_amplitude: f64,
    pub flow_rate_frequency: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Mud density [kg/m³].
    pub density: f64,
    /// Effective viscosity μ_e for the torsional viscous damping [Pa·s].
    pub viscosity: f64,
    /// Darcy–Weisbach friction factors for the pipe and annular flow [1] (α_p, α_a).
    pub pipe_friction_factor: f64,
    pub annulus_friction_factor: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurveyStation {
    /// Measured depth [m].
    pub md: f64,
    /// Inclination from vertical [deg].
    pub inclination: f64,
    /// Azimuth from north [deg].
    pub azimuth: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Well {
    /// Hole (wellbore) radius [m].
    pub hole_radius: f64,
    pub survey: Vec<SurveyStation>,
}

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
            .and_then(|(_, v)| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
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
        let mut s = Self::read(&text, overrides)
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

    /// Parse with `key.path=value` overrides (`--with`, e.g. `rig.top_drive.drive=vfd`) put
    /// into the TOML before it is read, so an override is checked like the file's own value.
    /// The value is read as TOML (a number, a boolean) and otherwise taken as a string.
    pub fn read(text: &str, overrides: &[String]) -> Result<Scenario, String> {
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
            let mut table = &mut doc;
            for (i, k) in tables.iter().enumerate() {
                table = table
                    .get_mut(*k)
                    .and_then(toml::Value::as_table_mut)
                    .ok_or_else(|| {
                        format!(
                            "--with {o}: the scenario has no table [{}]",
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
        let string = doc.remove("string");
        let bha = doc.remove("bha");
        let mut scenario: Scenario = toml::Value::Table(doc)
            .try_into()
            .map_err(|e: toml::de::Error| e.to_string())?;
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
        let flow = scenario.rig.pumps.flow_rate_mean;
        crate::legacy::bha(&mut bha, flow).map_err(in_one)?;
        scenario.bha = crate::section::read("bha", bha, fmu_bha::Config::default(), &BHA_DERIVED)
            .map_err(in_one)?;
        Ok(scenario)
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
        c.positive("simulation.stop_time", self.simulation.stop_time);
        c.positive("simulation.step", self.simulation.step);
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
                format!("simulation: {}", length.clone().err().unwrap_or_default())
            });
        }

        let td = &self.rig.top_drive;
        c.positive("rig.top_drive.speed_setpoint", td.speed_setpoint);
        c.that(
            td.control == fmu_topdrive::control::ControlMode::Stiff || td.drive == DriveMode::VariableFrequency,
            || {
                format!(
                    "rig.top_drive.control = \"{}\" acts through the V/f drive's speed loop: needs drive = \"vfd\"",
                    spelled(&td.control)
                )
            },
        );
        c.that(td.pole_pairs >= 1, || {
            format!(
                "rig.top_drive.pole_pairs = {}: must be at least 1",
                td.pole_pairs
            )
        });

        let h = &self.rig.hoist;
        c.finite("rig.hoist.block_velocity", h.block_velocity);
        c.non_negative("rig.hoist.wob_setpoint", h.wob_setpoint);
        c.non_negative("rig.hoist.rop_setpoint", h.rop_setpoint);

        let p = &self.rig.pumps;
        c.that(p.flow_rate_amplitude <= p.flow_rate_mean, || {
            format!("rig.pumps.flow_rate_amplitude = {} exceeds flow_rate_mean = {}: the pumps would run backwards", p.flow_rate_amplitude, p.flow_rate_mean)
        });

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
        let e = broken("[rig.pumps]\n", "[rig.pumps]\nflow_rat = 1.0\n");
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
        const VERTICAL: &str = include_str!("../../scenarios/vertical-stick-slip.toml");
        let s = Scenario::parse_with(
            VERTICAL,
            &[
                "rig.top_drive.drive=vfd".into(),
                "rig.top_drive.control=z_torque".into(),
                "simulation.stop_time=7".into(),
            ],
        )
        .expect("valid");
        assert_eq!(s.rig.top_drive.drive, DriveMode::VariableFrequency);
        assert_eq!(s.rig.top_drive.control, ControlMode::ZTorque);
        assert_eq!(s.simulation.stop_time, 7.0);
        // The file's own drive is direct-on-line: a mitigating mode is refused, naming both.
        let e = Scenario::parse_with(VERTICAL, &["rig.top_drive.control=soft_torque".into()])
            .unwrap_err();
        assert!(
            e.contains("rig.top_drive.control = \"soft_torque\"") && e.contains("drive = \"vfd\""),
            "{e}"
        );
        let e =
            Scenario::parse_with(VERTICAL, &["rig.top_drive.control=gentle".into()]).unwrap_err();
        assert!(e.contains("gentle"), "{e}");
        let e = Scenario::parse_with(VERTICAL, &["rig.topdrive.drive=vfd".into()]).unwrap_err();
        assert!(e.contains("no table [rig.topdrive]"), "{e}");
        let e = Scenario::parse_with(VERTICAL, &["rig.top_drive.drive".into()]).unwrap_err();
        assert!(e.contains("expected key.path=value"), "{e}");
    }
}
