//! The units drillsim exports, one entry each: which part of the chain it plays, its cdylib
//! package, how the scenario configures it, and its parameter table. The exporter, the
//! monolithic reference, `drillsim check` and the parameter reference are made from this list;
//! adding a unit is its crate plus one entry here (fmi2/ADDING_A_UNIT.md).

use std::path::{Path, PathBuf};

use fmi2::parameter::{Field, Parameter};
use fmi2::Model;

use master::slave::{InProcess, Slave};

use crate::configs;
use crate::scenario::{BitRockSection, Scenario};

pub use crate::pack::Settled;

/// A registered unit's configuration type.
type Config<R> = <<R as Registered>::M as Model>::Config;

/// What drillsim needs to know of one unit.
pub trait Registered {
    type M: Model;
    /// The part of the chain (docs/PORTS.md §3) it plays: topdrive, drillstring, bha, bitrock.
    const PART: &'static str;
    /// The cargo package of its cdylib.
    const PACKAGE: &'static str;
    /// What its parameter table's fields are in (its configuration, or a part of it).
    type Parameters: Default + 'static;
    /// Its parameter table (docs/PARAMETERS.md; a law's `[bit_rock]` keys).
    const PARAMETERS: &'static [Parameter<Self::Parameters>];
    /// Its configuration for the scenario.
    fn config(s: &Scenario) -> Result<Config<Self>, String>;
    /// Everything the unit checks before it runs (what an export would refuse), one per
    /// problem.
    fn problems(config: &Config<Self>) -> Vec<Problem>;
    /// What to say when its configuration cannot be built from the scenario (`config`'s
    /// error `e`): each line.
    fn unbuilt(_s: &Scenario, e: &str) -> Vec<Problem> {
        e.lines().map(Problem::other).collect()
    }
}

/// A unit of the bit–rock part: a law, which `[bit_rock] law` names and whose parameters are
/// the section's keys ([`read_law`]).
pub trait Law: Registered<Parameters = Config<Self>> {
    /// `[bit_rock] law = "<NAME>"`.
    const NAME: &'static str;
    /// The parameters that say which bit and rock it is, in `drillsim check`'s line.
    const SUMMARY: &'static [&'static str];
    /// Section keys without which it cannot run (its parameters have defaults).
    const REQUIRED: &'static [&'static str] = &[];
    /// The ROP [m/s] at which it carries `wob` [N] with the bit turning at `speed` [rad/s]
    /// (what a prescribed-motion source feeds a bit–rock unit alone).
    fn steady_rop(c: &Config<Self>, wob: f64, speed: f64) -> f64;
    /// The torque on bit [N·m] while it carries `wob` [N] turning steadily at `speed` [rad/s]
    /// and drilling at [`Law::steady_rop`] (the profile flat): what the auto-driller's WOB
    /// ramp is tuned by (`configs::wob_ramp_rate`).
    fn steady_torque(c: &Config<Self>, wob: f64, speed: f64) -> f64;
    /// Its rock contact's stiffness [N/m] and damping [N·s/m]: what the unit above follows
    /// its held loads by when it publishes no expansion of them (docs/PORTS.md §6.3).
    fn rock_contact(c: &Config<Self>) -> (f64, f64);
    /// A section key that is none of its parameters (a file the law reads), set in `c`;
    /// `None`: the law has no such key.
    fn other_key(
        _c: &mut Config<Self>,
        _key: &str,
        _value: &toml::Value,
        _s: &Scenario,
    ) -> Option<Result<(), String>> {
        None
    }
}

/// One problem of a unit's configuration, as the scenario names it.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The unit parameter whose range is refused (another section's key may set it, and have
    /// said so already: `keys.rs`); `None` for anything that is not one parameter's range.
    pub parameter: Option<&'static str>,
    pub message: String,
}

impl Problem {
    /// A problem that is not one parameter's range.
    fn other(message: impl Into<String>) -> Self {
        Problem {
            parameter: None,
            message: message.into(),
        }
    }

    /// The range of `e`'s parameter, said as `message`.
    fn range(e: &fmi2::ParameterError, message: String) -> Self {
        Problem {
            parameter: Some(e.parameter),
            message,
        }
    }
}

/// One registry entry: [`Registered`] as plain function pointers.
pub struct Unit {
    /// The FMU's model identifier; its file is `<id>.fmu`.
    pub id: &'static str,
    pub part: &'static str,
    pub chosen: fn(&Scenario) -> bool,
    /// Write `<out>/<id>.fmu`, its connected inputs starting at the settled values.
    pub export: fn(&Scenario, &[Settled], &Path) -> Result<PathBuf, String>,
    /// Its physics in this process, named by its part.
    pub in_process: fn(&Scenario) -> Result<Box<dyn Slave>, String>,
    /// Every problem of its configuration (`Registered::problems`).
    pub check: fn(&Scenario) -> Vec<Problem>,
    pub parameters: fn() -> String,
    pub parameter_names: fn() -> Vec<&'static str>,
    /// The value of item `item` of its enumeration parameter `parameter` (an error lists the
    /// items); `None`: it has no enumeration parameter of that name.
    pub value_of_text: fn(variable: &str, text: &str) -> Option<Result<f64, String>>,
    /// A Real variable's declared unit (`None`: no such Real variable).
    pub unit_of: fn(variable: &str) -> Option<&'static str>,
    /// What its variable table's port rows (default configuration) differ in from the port
    /// declaration of its part (`fmi2::port::problems`); for the test that keeps them so.
    #[cfg(test)]
    pub port_problems: fn() -> Vec<String>,
    /// A bit–rock law's part of the entry.
    pub law: Option<LawEntry>,
}

/// [`Law`] as plain function pointers, each of the scenario's configuration of the law.
#[derive(Clone, Copy)]
pub struct LawEntry {
    pub name: &'static str,
    pub steady_rop: fn(&Scenario, f64, f64) -> Result<f64, String>,
    pub steady_torque: fn(&Scenario, f64, f64) -> Result<f64, String>,
    pub rock_contact: fn(&Scenario) -> Result<(f64, f64), String>,
    /// It publishes the expansion of its loads in the bit's motion (docs/PORTS.md §6.3).
    pub publishes_expansion: fn(&Scenario) -> Result<bool, String>,
    /// `name (id.fmu): parameter value unit, ...`.
    pub summary: fn(&Scenario) -> Result<String, String>,
}

fn entry<R: Registered + 'static>() -> Unit {
    Unit {
        id: R::M::INFO.model_identifier,
        part: R::PART,
        chosen: |_| true,
        export: |s, settled, out| {
            crate::pack::export_unit::<R::M>(
                &R::config(s)?,
                R::PACKAGE,
                R::PART,
                settled,
                &crate::pack::experiment(s),
                out,
            )
        },
        in_process: |s| Ok(Box::new(InProcess::<R::M>::new(R::PART, &R::config(s)?)?)),
        check: |s| match R::config(s) {
            Ok(c) => R::problems(&c),
            Err(e) => R::unbuilt(s, &e),
        },
        parameters: || fmi2::parameter::markdown(R::PARAMETERS),
        parameter_names: || R::PARAMETERS.iter().map(|p| p.name).collect(),
        unit_of: real_unit::<R>,
        value_of_text: |variable, text| {
            if let Some(ty) = R::PARAMETERS
                .iter()
                .find(|p| p.name == variable)
                .and_then(|p| p.enumeration_type())
            {
                return Some(
                    ty.items
                        .iter()
                        .find(|i| i.name == text)
                        .map(|i| f64::from(i.value))
                        .ok_or_else(|| {
                            format!(
                                "\"{text}\" is no item of {}: the items are {}",
                                ty.name,
                                ty.allowed()
                            )
                        }),
                );
            }
            real_unit::<R>(variable).map(|unit| in_declared_unit(text, unit))
        },
        #[cfg(test)]
        port_problems: || match fmi2::port::role(R::PART) {
            Some(role) => fmi2::port::problems(role, &R::M::variables(&Default::default())),
            None => vec![format!("{}: no such part in the port declaration", R::PART)],
        },
        law: None,
    }
}

/// The declared unit of the unit's Real variable `variable` (`None`: no such Real).
fn real_unit<R: Registered>(variable: &str) -> Option<&'static str> {
    let variables = R::M::variables(&Default::default());
    match &variables.iter().find(|v| v.name == variable)?.value {
        fmi2::model::Value::Real { unit, .. } => Some(*unit),
        _ => None,
    }
}

/// `text` (a number, or a quantity with its unit) in the declared unit `unit` of a parameter
/// or variable; `""`, a compound unit the FMU leaves unnamed, takes a bare number only.
fn in_declared_unit(text: &str, unit: &str) -> Result<f64, String> {
    let unit = if unit.is_empty() { "1" } else { unit };
    quantity::parse(text, unit).map_err(|e| e.to_string())
}

/// The units registered under the part or identifier `unit` (`topdrive`; a law's `bitrock`).
fn named(unit: &str) -> impl Iterator<Item = Unit> + '_ {
    all()
        .into_iter()
        .filter(move |u| u.part == unit || u.id == unit)
}

/// `unit.variable`'s value written as `text`: an enumeration item's value, or a quantity read
/// against the variable's declared unit; `None` when no unit of that name has such a variable.
pub fn value_of_text(unit: &str, variable: &str, text: &str) -> Option<Result<f64, String>> {
    named(unit).find_map(|u| (u.value_of_text)(variable, text))
}

/// The declared unit of `unit.variable`, a Real.
pub fn unit_of(unit: &str, variable: &str) -> Option<&'static str> {
    named(unit).find_map(|u| (u.unit_of)(variable))
}

fn law<R: Law + 'static>() -> Unit {
    Unit {
        chosen: |s| law_name(s) == R::NAME,
        law: Some(LawEntry {
            name: R::NAME,
            steady_rop: |s, wob, speed| Ok(R::steady_rop(&R::config(s)?, wob, speed)),
            steady_torque: |s, wob, speed| Ok(R::steady_torque(&R::config(s)?, wob, speed)),
            rock_contact: |s| Ok(R::rock_contact(&R::config(s)?)),
            publishes_expansion: |s| {
                let variables = R::M::variables(&R::config(s)?);
                let first = fmi2::port::BITROCK_BIT.name(&fmi2::port::LINEARISATION[0]);
                Ok(variables.iter().any(|v| v.name == first))
            },
            summary: |s| {
                let mut c = R::config(s)?;
                let values: Vec<String> = R::SUMMARY
                    .iter()
                    .filter_map(|name| R::PARAMETERS.iter().find(|p| p.name == *name))
                    .map(|p| {
                        let unit = match p.unit {
                            "" | "1" => String::new(),
                            u => format!(" {u}"),
                        };
                        format!("{} {}{unit}", p.name, fmi2::Shortest(p.get(&mut c)))
                    })
                    .collect();
                Ok(format!(
                    "{} ({}.fmu): {}",
                    R::NAME,
                    R::M::INFO.model_identifier,
                    values.join(", ")
                ))
            },
        }),
        ..entry::<R>()
    }
}

/// Every unit, top of the chain first; the bit–rock laws last, the default law first of them.
pub fn all() -> [Unit; 6] {
    [
        entry::<TopDrive>(),
        entry::<DrillString>(),
        entry::<Bha>(),
        law::<BitRock>(),
        law::<BitRockRgd>(),
        law::<BitRockTable>(),
    ]
}

/// The unit the scenario asks for in `part`.
pub fn chosen(s: &Scenario, part: &str) -> Option<Unit> {
    all().into_iter().find(|u| u.part == part && (u.chosen)(s))
}

/// The model identifiers of the units that may play `part`.
pub fn ids_for(part: &str) -> Vec<&'static str> {
    all()
        .into_iter()
        .filter(|u| u.part == part)
        .map(|u| u.id)
        .collect()
}

/// The names of the registered bit–rock laws, the default first.
pub fn law_names() -> Vec<&'static str> {
    all().iter().filter_map(|u| u.law.map(|l| l.name)).collect()
}

/// The law `[bit_rock]` names, or the default.
fn law_name(s: &Scenario) -> String {
    s.bit_rock
        .law
        .clone()
        .or_else(|| law_names().first().map(|n| n.to_string()))
        .unwrap_or_default()
}

/// The chosen law's steady torque on bit, for what is tuned to the bit (the auto-driller's WOB
/// ramp); `None` for a law the registry does not know (refused where the scenario is checked).
pub fn steady_torque(s: &Scenario) -> Option<crate::configs::SteadyTorque> {
    bit_rock_law(s).ok().map(|law| law.steady_torque)
}

/// The scenario's bit–rock law.
pub fn bit_rock_law(s: &Scenario) -> Result<LawEntry, String> {
    chosen(s, "bitrock").and_then(|u| u.law).ok_or_else(|| {
        format!(
            "bit_rock.law = \"{}\": unknown bit-rock law (known: \"{}\")",
            law_name(s),
            law_names().join("\", \"")
        )
    })
}

/// The rock contact the BHA follows the bit's held loads by, when the scenario's law publishes
/// no expansion of them (docs/PORTS.md §6.3); `None` when it does.
pub fn bit_contact(s: &Scenario) -> Result<Option<(f64, f64)>, String> {
    let law = bit_rock_law(s)?;
    Ok(if (law.publishes_expansion)(s)? {
        None
    } else {
        Some((law.rock_contact)(s)?)
    })
}

/// Every problem of the units' parts of the scenario: the keys that are unit parameters as
/// they stand (`keys.rs`), then each chosen unit's own check of its configuration, less the
/// range of a parameter a key already named.
pub fn problems(s: &Scenario) -> Vec<String> {
    let mut problems = crate::keys::check_all(s);
    let covered = crate::keys::parameters();
    if chosen(s, "bitrock").is_none() {
        problems.extend(bit_rock_law(s).err());
    }
    for unit in all().into_iter().filter(|u| (u.chosen)(s)) {
        for p in (unit.check)(s) {
            let said = p
                .parameter
                .is_some_and(|name| covered.contains(&(unit.part, name)));
            if !said && !problems.contains(&p.message) {
                problems.push(p.message);
            }
        }
    }
    problems
}

/// A scenario read from a file (or the built-in one) checked whole: its own problems and its
/// units' parts, in one message.
pub fn checked(s: Scenario) -> Result<Scenario, String> {
    let mut all = s.problems();
    all.extend(problems(&s));
    crate::scenario::report(all)?;
    Ok(s)
}

/// The law's configuration from `[bit_rock]`: the unit's defaults, the bit's radius from the
/// BHA, then each key by the unit's parameter table (or [`Law::other_key`]), and the hole
/// bottom the gap below the bit unless given. Every problem is named, one per line.
pub fn read_law<R: Law>(s: &Scenario) -> Result<Config<R>, String> {
    let mut c = Config::<R>::default();
    let set = |c: &mut Config<R>, name: &str, value: f64| {
        if let Some(p) = R::PARAMETERS.iter().find(|p| p.name == name) {
            p.set(c, value);
        }
    };
    let bit_radius = s
        .bha
        .components
        .first()
        .map_or(0.0, |b| b.outer_diameter / 2.0);
    set(&mut c, "bit_radius", bit_radius);
    let mut problems = Vec::new();
    for (key, value) in &s.bit_rock.keys {
        let name = BitRockSection::parameter(key);
        let Some(spec) = R::PARAMETERS.iter().find(|p| p.name == name) else {
            match R::other_key(&mut c, key, value, s) {
                Some(Ok(())) => {}
                Some(Err(e)) => problems.push(format!("bit_rock.{key}: {e}")),
                None => problems.push(unknown_key::<R>(key)),
            }
            continue;
        };
        let number = match (value, spec.field) {
            (toml::Value::Integer(i), _) => Ok(*i as f64),
            (toml::Value::Float(x), Field::Real(_)) => Ok(*x),
            // A quantity with its unit, read against the parameter's declared unit.
            (toml::Value::String(text), Field::Real(_)) => in_declared_unit(text, spec.unit),
            (_, Field::Integer(_)) => Err("must be an integer".to_string()),
            _ => Err("must be a number".to_string()),
        };
        match number {
            Ok(v) => match spec.check(v) {
                Ok(()) => spec.set(&mut c, v),
                Err(e) => problems.push(crate::section::keyed(
                    &e,
                    &format!("bit_rock.{key}"),
                    R::M::INFO.model_identifier,
                )),
            },
            Err(e) => problems.push(format!("bit_rock.{key} = {value}: {e}")),
        }
    }
    let given = |name: &str| {
        s.bit_rock
            .keys
            .keys()
            .any(|k| BitRockSection::parameter(k) == name)
    };
    for key in R::REQUIRED.iter().filter(|k| !given(k)) {
        problems.push(format!("bit_rock (law = \"{}\"): missing {key}", R::NAME));
    }
    if !given("initial_hole_depth") {
        set(
            &mut c,
            "initial_hole_depth",
            s.bit_depth() + s.bit_rock.initial_gap(),
        );
    }
    if problems.is_empty() {
        Ok(c)
    } else {
        Err(problems.join("\n"))
    }
}

/// A `[bit_rock]` key the law does not know, and the law it belongs to if another has it.
fn unknown_key<R: Law>(key: &str) -> String {
    let name = BitRockSection::parameter(key);
    let owner = all()
        .into_iter()
        .filter_map(|u| u.law.map(|l| (l.name, (u.parameter_names)())))
        .find(|(_, names)| names.contains(&name));
    match owner {
        Some((law, _)) => format!(
            "bit_rock.{key} belongs to law = \"{law}\", not to law = \"{}\"",
            R::NAME
        ),
        None => format!(
            "bit_rock.{key}: unknown key for law = \"{}\" (its keys: {})",
            R::NAME,
            R::PARAMETERS
                .iter()
                .map(|p| p.name)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

struct TopDrive;
impl Registered for TopDrive {
    type M = fmu_topdrive::fmu::TopDriveFmu;
    const PART: &'static str = "topdrive";
    const PACKAGE: &'static str = "topdrive-cdylib";
    type Parameters = fmu_topdrive::Params;
    const PARAMETERS: &'static [Parameter<fmu_topdrive::Params>] =
        &fmu_topdrive::parameters::PARAMETERS;
    fn config(s: &Scenario) -> Result<fmu_topdrive::fmu::TopDriveConfig, String> {
        Ok(configs::topdrive_config(s, steady_torque(s)))
    }
    /// Named as the scenario's `[top_drive]` holds them (its section is the unit's parameters),
    /// with the FMU parameter's name.
    fn problems(c: &fmu_topdrive::fmu::TopDriveConfig) -> Vec<Problem> {
        use fmu_topdrive::ParamError as E;
        let key = |name: &str| {
            crate::section::key_of(&fmu_topdrive::parameters::PARAMETERS, name, &c.params)
                .map_or_else(
                    || format!("top_drive: parameter {name}"),
                    |k| format!("top_drive.{k}"),
                )
        };
        c.params
            .problems()
            .into_iter()
            .map(|e| match e {
                E::Range(e) => {
                    Problem::range(&e, crate::section::keyed(&e, &key(e.parameter), "topdrive"))
                }
                E::Inconsistent {
                    name,
                    value,
                    reason,
                } => Problem::other(format!(
                    "{} = {}: {reason} (topdrive parameter {name})",
                    key(name),
                    fmi2::Shortest(value)
                )),
            })
            .collect()
    }
}

struct DrillString;
impl Registered for DrillString {
    type M = fmu_drillstring::fmu::DrillStringUnit;
    const PART: &'static str = "drillstring";
    const PACKAGE: &'static str = "drillstring-cdylib";
    type Parameters = fmu_drillstring::config::Config;
    const PARAMETERS: &'static [Parameter<fmu_drillstring::config::Config>] =
        &fmu_drillstring::parameters::PARAMETERS;
    fn config(s: &Scenario) -> Result<fmu_drillstring::config::Config, String> {
        Ok(configs::drillstring_config(s))
    }
    /// Named as the scenario's `[string]` holds them, the survey as `[well]` does.
    fn problems(c: &fmu_drillstring::config::Config) -> Vec<Problem> {
        use fmu_drillstring::config::ConfigError as E;
        c.problems()
            .into_iter()
            .map(|e| match e {
                E::NoSurvey
                | E::SurveyNotIncreasing { .. }
                | E::SurveyReversal { .. }
                | E::SurveyNotFinite { .. }
                | E::SurveyTooShort { .. } => Problem::other(format!("well.{e}")),
                E::Parameter(e) => Problem::range(&e, format!("string: {e}")),
                e => Problem::other(format!("string.{e}")),
            })
            .collect()
    }
}

struct Bha;
impl Registered for Bha {
    type M = fmu_bha::Bha;
    const PART: &'static str = "bha";
    const PACKAGE: &'static str = "bha-cdylib";
    type Parameters = fmu_bha::Config;
    const PARAMETERS: &'static [Parameter<fmu_bha::Config>] = &fmu_bha::parameters::PARAMETERS;
    fn config(s: &Scenario) -> Result<fmu_bha::Config, String> {
        configs::bha_config(s, bit_contact(s)?)
    }
    /// Its top link is made from the drill string's configuration: while that has problems,
    /// they are the string's to name (its own check does, once), not the BHA's.
    fn unbuilt(s: &Scenario, e: &str) -> Vec<Problem> {
        if configs::drillstring_config(s).problems().is_empty() {
            e.lines().map(Problem::other).collect()
        } else {
            Vec::new()
        }
    }
    /// Named as the scenario's `[bha]` holds them (its section is the unit's configuration).
    fn problems(c: &fmu_bha::Config) -> Vec<Problem> {
        c.problems()
            .into_iter()
            .map(|e| match e {
                fmu_bha::BhaError::Config {
                    field,
                    value,
                    reason,
                } => Problem::other(format!("bha.{field} = {value}: {reason}")),
                fmu_bha::BhaError::Parameter(ref p) => Problem::range(p, format!("bha: {e}")),
                e => Problem::other(format!("bha: {e}")),
            })
            .collect()
    }
}

struct BitRock;
impl Registered for BitRock {
    type M = fmu_bitrock::BitRock;
    const PART: &'static str = "bitrock";
    const PACKAGE: &'static str = "bitrock-cdylib";
    type Parameters = fmu_bitrock::BitRockParams;
    const PARAMETERS: &'static [Parameter<fmu_bitrock::BitRockParams>] =
        &fmu_bitrock::bit_rock::PARAMETERS;
    fn config(s: &Scenario) -> Result<fmu_bitrock::BitRockParams, String> {
        read_law::<Self>(s)
    }
    fn problems(c: &fmu_bitrock::BitRockParams) -> Vec<Problem> {
        c.validate().err().into_iter().map(Problem::other).collect()
    }
}
impl Law for BitRock {
    const NAME: &'static str = "yigit_christoforou";
    const SUMMARY: &'static [&'static str] = &["rock_stiffness", "rop_c1", "rop_c2"];
    fn steady_rop(c: &fmu_bitrock::BitRockParams, wob: f64, speed: f64) -> f64 {
        fmu_bitrock::bit_rock::steady_rop(c, wob, speed)
    }
    /// The law itself (`evaluate`) with the bit advancing as fast as it drills, so the rock
    /// spring carries `wob`: δ = WOB/k, dδ/dt = 0.
    fn steady_torque(c: &fmu_bitrock::BitRockParams, wob: f64, speed: f64) -> f64 {
        let flat = fmu_bitrock::BitRockParams {
            profile_amplitude: 0.0,
            ..c.clone()
        };
        let motion = fmu_bitrock::bit_rock::BitMotion {
            position: c.initial_gap + wob / c.rock_stiffness,
            velocity: Self::steady_rop(c, wob, speed),
            angle: 0.0,
            speed,
        };
        fmu_bitrock::bit_rock::evaluate(&flat, &motion, 0.0).tob
    }
    fn rock_contact(c: &fmu_bitrock::BitRockParams) -> (f64, f64) {
        (c.rock_stiffness, c.rock_damping)
    }
}

struct BitRockRgd;
impl Registered for BitRockRgd {
    type M = fmu_bitrock_rgd::BitRockRgd;
    const PART: &'static str = "bitrock";
    const PACKAGE: &'static str = "bitrock-rgd-cdylib";
    type Parameters = fmu_bitrock_rgd::RgdParams;
    const PARAMETERS: &'static [Parameter<fmu_bitrock_rgd::RgdParams>] =
        &fmu_bitrock_rgd::rgd::PARAMETERS;
    fn config(s: &Scenario) -> Result<fmu_bitrock_rgd::RgdParams, String> {
        read_law::<Self>(s)
    }
    fn problems(c: &fmu_bitrock_rgd::RgdParams) -> Vec<Problem> {
        c.validate().err().into_iter().map(Problem::other).collect()
    }
}
impl Law for BitRockRgd {
    const NAME: &'static str = "rgd";
    const SUMMARY: &'static [&'static str] = &[
        "bit_radius",
        "blades",
        "intrinsic_specific_energy",
        "cutter_inclination",
        "contact_strength",
        "wear_flat_length",
        "contact_friction",
        "bit_geometry_factor",
    ];
    fn steady_rop(c: &fmu_bitrock_rgd::RgdParams, wob: f64, speed: f64) -> f64 {
        fmu_bitrock_rgd::rgd::steady_rop(c, wob, speed)
    }
    /// The rigid law's steady state at that ROP (below the wear-flat force, where the bit
    /// only rubs, the wear-flat torque of the whole force).
    fn steady_torque(c: &fmu_bitrock_rgd::RgdParams, wob: f64, speed: f64) -> f64 {
        let (_, carried, torque) =
            fmu_bitrock_rgd::rgd::steady_state(c, Self::steady_rop(c, wob, speed), speed);
        if carried > wob && carried > 0.0 {
            torque * wob / carried
        } else {
            torque
        }
    }
    fn rock_contact(c: &fmu_bitrock_rgd::RgdParams) -> (f64, f64) {
        (c.contact_stiffness, c.contact_damping)
    }
}

struct BitRockTable;
impl Registered for BitRockTable {
    type M = fmu_bitrock_table::BitRockTable;
    const PART: &'static str = "bitrock";
    const PACKAGE: &'static str = "bitrock-table-cdylib";
    type Parameters = fmu_bitrock_table::TableParams;
    const PARAMETERS: &'static [Parameter<fmu_bitrock_table::TableParams>] =
        &fmu_bitrock_table::table::PARAMETERS;
    fn config(s: &Scenario) -> Result<fmu_bitrock_table::TableParams, String> {
        read_law::<Self>(s)
    }
    fn problems(c: &fmu_bitrock_table::TableParams) -> Vec<Problem> {
        c.validate().err().into_iter().map(Problem::other).collect()
    }
}
impl Law for BitRockTable {
    const NAME: &'static str = "table";
    const SUMMARY: &'static [&'static str] = &["rock_stiffness", "regularisation_speed"];
    const REQUIRED: &'static [&'static str] = &["performance"];
    fn steady_rop(c: &fmu_bitrock_table::TableParams, wob: f64, speed: f64) -> f64 {
        fmu_bitrock_table::table::steady_rop(c, wob, speed)
    }
    /// The law itself (`evaluate`) with the bit advancing as fast as it drills.
    fn steady_torque(c: &fmu_bitrock_table::TableParams, wob: f64, speed: f64) -> f64 {
        let motion = fmu_bitrock_table::table::BitMotion {
            position: c.initial_gap + wob / c.rock_stiffness,
            velocity: Self::steady_rop(c, wob, speed),
            angle: 0.0,
            speed,
        };
        fmu_bitrock_table::table::evaluate(c, &motion, 0.0).tob
    }
    fn rock_contact(c: &fmu_bitrock_table::TableParams) -> (f64, f64) {
        (c.rock_stiffness, c.rock_damping)
    }
    /// `performance = "FILE.csv"`: the measured table, beside the scenario file.
    fn other_key(
        c: &mut fmu_bitrock_table::TableParams,
        key: &str,
        value: &toml::Value,
        s: &Scenario,
    ) -> Option<Result<(), String>> {
        (key == "performance").then(|| {
            let file = value.as_str().ok_or("must be a file name (a string)")?;
            let path = s.dir.clone().unwrap_or_default().join(file);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            c.performance = fmu_bitrock_table::BitPerformance::from_csv(&text)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            Ok(())
        })
    }
}

/// docs/PARAMETERS.md: every unit's parameter table, made from the units' declarations.
pub fn parameter_reference() -> String {
    let mut out = String::from(
        "# Parameters\n\n\
         Every FMU parameter of every unit, made from the one declaration each parameter has in \
         its unit's crate (`cargo run --release -p drillsim -- parameters > docs/PARAMETERS.md` \
         writes this file; a test keeps it current). Defaults are the thesis's values the unit \
         starts from; an exported FMU's start values are the scenario's. A value outside the \
         range is refused when set and when the unit is configured. Tunable parameters may be \
         changed between communication steps. An enumeration (the top drive's `drive_mode`, \
         `control_mode`, `hoist_mode`) is an FMI Enumeration: its range is its items, each \
         `value name`, set by value through fmi2SetInteger. The other modes and switches \
         (integer and boolean parameters such as `friction_mode`) are declared with each \
         unit's variables and listed in its `modelDescription.xml`.\n",
    );
    for u in all() {
        out.push_str(&format!(
            "\n## {} (`{}.fmu`, part `{}`)\n\n",
            u.id, u.id, u.part
        ));
        out.push_str(&(u.parameters)());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every unit's port rows are the declaration's: names, units, causalities, at most the
    /// declared feedthrough.
    #[test]
    fn every_units_port_rows_are_the_declarations() {
        let problems: Vec<String> = all().iter().flat_map(|u| (u.port_problems)()).collect();
        assert_eq!(problems, Vec::<String>::new());
    }

    #[test]
    fn the_parameter_reference_in_docs_is_current() {
        let written = include_str!("../../docs/PARAMETERS.md");
        assert!(
            written == parameter_reference(),
            "docs/PARAMETERS.md is stale: run `cargo run --release -p drillsim -- parameters > docs/PARAMETERS.md`"
        );
    }

    /// The default scenario with `from` replaced by `to`, checked whole: its problems.
    fn problems_of_default_with(from: &str, to: &str) -> String {
        let text = include_str!("../../scenarios/septimus-horizontal.toml");
        assert!(text.contains(from), "{from}");
        let s = Scenario::read(&text.replacen(from, to, 1), &[]).expect("reads");
        checked(s).expect_err("refused")
    }

    /// A key one section sets in other units (the hole radius: the string's and the BHA's
    /// `wellbore_radius`) is named once, by its key, whichever units' checks meet it: the
    /// string's own range check and the BHA's, whose top link is built from the string, say
    /// nothing more of it.
    #[test]
    fn a_key_set_in_two_units_is_named_once() {
        let e = problems_of_default_with("hole_radius = 0.10 ", "hole_radius = -0.1 ");
        let said: Vec<&str> = e
            .lines()
            .filter(|l| l.contains("wellbore_radius"))
            .collect();
        assert_eq!(
            said,
            ["  well.hole_radius = -0.1 m is outside its physical range [0.01, inf] (drillstring parameter wellbore_radius)"],
            "{e}"
        );
    }

    #[test]
    fn the_units_own_checks_are_named_by_their_section_keys() {
        for (from, to, said) in [
            (
                "outer_diameter = 0.132\ninner_diameter = 0.060",
                "outer_diameter = 0.05\ninner_diameter = 0.060",
                "string.sections[2] (HWDP vertical).outer_diameter = 0.05: must exceed inner_diameter",
            ),
            (
                "length = 1300.0",
                "length = -1300.0",
                "string.sections[1] (DP vertical).length = -1300: must be finite and > 0",
            ),
            (
                "segments = 6",
                "segments = 0",
                "string.sections[1] (DP vertical).segments = 0",
            ),
            (
                "power_section_length = 4.0",
                "power_section_length = 9.0",
                "bha.mud_motor.power_section_length = 9: must be in [0.5, 8] m",
            ),
            (
                "mode = \"constant_speed\"",
                "mode = \"none\"",
                "bha.mud_motor.rotor_mass = 70: a nutating rotor needs a motor",
            ),
        ] {
            let e = problems_of_default_with(from, to);
            assert!(e.contains(said), "{e}");
        }
        // Every problem at once, the component by its name.
        let e = problems_of_default_with(
            "inner_diameter = 0.06\nbodies = 20",
            "inner_diameter = 0.2\nbodies = 0",
        );
        assert!(e.contains("2 problem(s)"), "{e}");
        assert!(
            e.contains("bha.components[2] (collars).bodies = 0: must be ≥ 1"),
            "{e}"
        );
        assert!(
            e.contains("bha.components[2] (collars).inner_diameter = 0.2: must be ≥ 0 and < outer_diameter"),
            "{e}"
        );
    }

    fn scenario(text: &str) -> Scenario {
        checked(Scenario::parse(text).expect("parses")).expect("valid")
    }

    const DEFAULT: &str = include_str!("../../scenarios/septimus-horizontal.toml");
    const RGD: &str = include_str!("../../scenarios/vertical-rgd.toml");

    #[test]
    fn one_unit_per_part_is_chosen_and_the_law_picks_the_bit_rock_unit() {
        let default = scenario(DEFAULT);
        let rgd = scenario(RGD);
        for part in ["topdrive", "drillstring", "bha", "bitrock"] {
            assert!(chosen(&default, part).is_some(), "{part}");
        }
        assert_eq!(chosen(&default, "bitrock").map(|u| u.id), Some("bitrock"));
        assert_eq!(chosen(&rgd, "bitrock").map(|u| u.id), Some("bitrock_rgd"));
        assert_eq!(
            ids_for("bitrock"),
            ["bitrock", "bitrock_rgd", "bitrock_table"]
        );
        assert_eq!(law_names(), ["yigit_christoforou", "rgd", "table"]);
    }

    #[test]
    fn the_default_law_reads_its_section_by_parameter_name() {
        let s = scenario(DEFAULT);
        let p = BitRock::config(&s).unwrap();
        assert!((p.bit_radius - 0.0795).abs() < 1e-12, "half the bit's OD");
        assert_eq!(p.rop_c1, 1.35e-8);
        assert!((p.initial_hole_depth - s.bit_depth()).abs() < 1e-9);
        fmu_bitrock::BitRock::new(p).unwrap();
        // off_bottom, the older name of initial_gap, moves the hole bottom below the bit.
        let off = scenario(&DEFAULT.replacen("off_bottom = 0.0", "off_bottom = 0.05", 1));
        let p = BitRock::config(&off).unwrap();
        assert_eq!(p.initial_gap, 0.05);
        assert!((p.initial_hole_depth - (s.bit_depth() + 0.05)).abs() < 1e-9);
        assert_eq!(
            bit_contact(&s).unwrap(),
            None,
            "publishes its loads' expansion"
        );
    }

    #[test]
    fn the_rgd_scenario_configures_the_rgd_unit() {
        let s = scenario(RGD);
        let p = BitRockRgd::config(&s).unwrap();
        fmu_bitrock_rgd::BitRockRgd::new(p.clone()).unwrap();
        assert_eq!(p.blades, 4);
        assert!((p.bit_radius - 0.0795).abs() < 1e-12, "half the bit's OD");
        assert!(
            (p.initial_hole_depth - 1720.0).abs() < 1e-9,
            "the bit's depth"
        );
        assert_eq!(p.intrinsic_specific_energy, 150e6);
        // The source feeds the bit at the steady ROP of the law at the WOB setpoint.
        let law = bit_rock_law(&s).unwrap();
        let v = (law.steady_rop)(&s, 100e3, 6.0).unwrap();
        let (_, wob, _) = fmu_bitrock_rgd::rgd::steady_state(&p, v, 6.0);
        assert!((wob - 100e3).abs() < 1e-6, "{wob}");
        // It publishes no expansion: the BHA follows it by its contact.
        assert_eq!(bit_contact(&s).unwrap(), Some((1.16e9, 1.5e5)));
        assert_eq!(
            (law.summary)(&s).unwrap(),
            "rgd (bitrock_rgd.fmu): bit_radius 0.0795 m, blades 4, intrinsic_specific_energy 1.5e8 Pa, \
             cutter_inclination 0.6, contact_strength 1.5e8 Pa, wear_flat_length 0.0012 m, \
             contact_friction 0.6, bit_geometry_factor 1"
        );
    }

    #[test]
    fn the_table_scenario_reads_its_performance_file_beside_it() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let read = |text: &str| {
            let mut s = Scenario::parse(text).expect("parses");
            s.dir = Some(dir.clone());
            s
        };
        const TABLE: &str = include_str!("../../scenarios/vertical-table.toml");
        let s = checked(read(TABLE)).expect("valid");
        let p = BitRockTable::config(&s).unwrap();
        let csv = std::fs::read_to_string(dir.join("bit-performance-yc.csv")).unwrap();
        assert_eq!(
            p.performance,
            fmu_bitrock_table::BitPerformance::from_csv(&csv).unwrap()
        );
        assert!((p.bit_radius - 0.0795).abs() < 1e-12, "half the bit's OD");
        assert_eq!(
            bit_contact(&s).unwrap(),
            None,
            "publishes its loads' expansion"
        );
        let line = "performance = \"bit-performance-yc.csv\"";
        let problems = |to: &str| problems(&read(&TABLE.replacen(line, to, 1)));
        assert_eq!(
            problems(""),
            ["bit_rock (law = \"table\"): missing performance"]
        );
        assert_eq!(
            problems("performance = 3"),
            ["bit_rock.performance: must be a file name (a string)"]
        );
        let missing = problems("performance = \"nowhere.csv\"");
        assert!(
            missing.len() == 1
                && missing[0].starts_with("bit_rock.performance: cannot read ")
                && missing[0].contains("nowhere.csv"),
            "{missing:?}"
        );
    }

    fn broken(text: &str, from: &str, to: &str) -> String {
        assert!(text.contains(from), "{from}");
        let s = Scenario::parse(&text.replacen(from, to, 1)).expect("parses");
        checked(s).unwrap_err()
    }

    #[test]
    fn the_bit_rock_law_is_named_and_its_keys_belong_to_it() {
        let e = broken(RGD, "law = \"rgd\"", "law = \"detournay\"");
        assert!(
            e.contains("bit_rock.law = \"detournay\": unknown bit-rock law (known: \"yigit_christoforou\", \"rgd\", \"table\")"),
            "{e}"
        );
        let e = broken(RGD, "blades = 4", "blades = 4\nrop_c1 = 4e-8");
        assert!(
            e.contains(
                "bit_rock.rop_c1 belongs to law = \"yigit_christoforou\", not to law = \"rgd\""
            ),
            "{e}"
        );
        let e = broken(DEFAULT, "off_bottom = 0.0", "off_bottom = 0.0\nblades = 4");
        assert!(
            e.contains("bit_rock.blades belongs to law = \"rgd\""),
            "{e}"
        );
        let e = broken(RGD, "blades = 4", "blade = 4");
        assert!(
            e.contains("bit_rock.blade: unknown key for law = \"rgd\" (its keys: bit_radius, "),
            "{e}"
        );
        let e = broken(RGD, "blades = 4", "blades = 4.5");
        assert!(
            e.contains("bit_rock.blades = 4.5: must be an integer"),
            "{e}"
        );
        let e = broken(RGD, "contact_strength = 150e6", "contact_strength = -150e6");
        assert!(
            e.contains("bit_rock.contact_strength = -1.5e8 Pa is outside its physical range [0, inf] (bitrock_rgd parameter contact_strength)"),
            "{e}"
        );
        let e = broken(DEFAULT, "rop_c1 = 1.35e-8", "rop_c1 = \"fast\"");
        assert!(
            e.contains("bit_rock.rop_c1 = \"fast\": \"fast\" is no quantity"),
            "{e}"
        );
        // Every problem of the file at once, the scenario's own and the units'.
        let e = broken(DEFAULT, "rop_c1 = 1.35e-8", "rop_c1 = -1\nblade = 3");
        assert!(e.starts_with("2 problem(s)"), "{e}");
    }
}
