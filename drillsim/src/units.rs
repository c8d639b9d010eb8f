//! The units drillsim exports, one entry each: which part of the chain it plays, its cdylib
//! package, how the scenario configures it, and its parameter table. The exporter, the
//! monolithic reference, `drillsim check` and the parameter reference are made from this list;
//! adding a unit is its crate plus one entry here (fmi2/ADDING_A_UNIT.md).

use std::path::{Path, PathBuf};

use fmi2::Model;

use crate::configs::{self, BitRockConfig};
use crate::master::slave::{InProcess, Slave};
use crate::scenario::Scenario;

/// An input's settled start value: (part, input, value).
pub type Settled = (String, String, f64);

/// What drillsim needs to know of one unit.
pub trait Registered {
    type M: Model;
    /// The part of the chain (docs/PORTS.md §3) it plays: topdrive, drillstring, bha, bitrock.
    const PART: &'static str;
    /// The cargo package of its cdylib.
    const PACKAGE: &'static str;
    /// Its configuration for the scenario.
    fn config(s: &Scenario) -> Result<<Self::M as Model>::Config, String>;
    /// Everything the unit checks before it runs (what an export would refuse).
    fn validate(config: &<Self::M as Model>::Config) -> Result<(), String>;
    /// Its parameter table as Markdown (docs/PARAMETERS.md).
    fn parameters() -> String;
    /// The scenario asks for this unit in its part (one of several that play the same part).
    fn chosen(_s: &Scenario) -> bool {
        true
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
    pub check: fn(&Scenario) -> Result<(), String>,
    pub parameters: fn() -> String,
}

fn entry<R: Registered + 'static>() -> Unit {
    Unit {
        id: R::M::INFO.model_identifier,
        part: R::PART,
        chosen: R::chosen,
        export: |s, settled, out| {
            crate::export::export_unit::<R::M>(
                &R::config(s)?,
                R::PACKAGE,
                R::PART,
                settled,
                &crate::export::experiment(s),
                out,
            )
        },
        in_process: |s| Ok(Box::new(InProcess::<R::M>::new(R::PART, &R::config(s)?)?)),
        check: |s| R::validate(&R::config(s)?),
        parameters: R::parameters,
    }
}

/// Every unit, top of the chain first.
pub fn all() -> [Unit; 5] {
    [
        entry::<TopDrive>(),
        entry::<DrillString>(),
        entry::<Bha>(),
        entry::<BitRock>(),
        entry::<BitRockRgd>(),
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

struct TopDrive;
impl Registered for TopDrive {
    type M = fmu_topdrive::fmu::TopDriveFmu;
    const PART: &'static str = "topdrive";
    const PACKAGE: &'static str = "topdrive-cdylib";
    fn config(s: &Scenario) -> Result<fmu_topdrive::fmu::TopDriveConfig, String> {
        Ok(configs::topdrive_config(s))
    }
    fn validate(c: &fmu_topdrive::fmu::TopDriveConfig) -> Result<(), String> {
        c.params.validate().map_err(|e| format!("top drive: {e}"))
    }
    fn parameters() -> String {
        fmi2::parameter::markdown(&fmu_topdrive::parameters::PARAMETERS)
    }
}

struct DrillString;
impl Registered for DrillString {
    type M = fmu_drillstring::fmu::DrillStringUnit;
    const PART: &'static str = "drillstring";
    const PACKAGE: &'static str = "drillstring-cdylib";
    fn config(s: &Scenario) -> Result<fmu_drillstring::config::Config, String> {
        Ok(configs::drillstring_config(s))
    }
    fn validate(c: &fmu_drillstring::config::Config) -> Result<(), String> {
        c.validate().map_err(|e| format!("drill string: {e}"))
    }
    fn parameters() -> String {
        fmi2::parameter::markdown(&fmu_drillstring::parameters::PARAMETERS)
    }
}

struct Bha;
impl Registered for Bha {
    type M = fmu_bha::Bha;
    const PART: &'static str = "bha";
    const PACKAGE: &'static str = "bha-cdylib";
    fn config(s: &Scenario) -> Result<fmu_bha::Config, String> {
        configs::bha_config(s)
    }
    fn validate(c: &fmu_bha::Config) -> Result<(), String> {
        c.validate().map_err(|e| format!("BHA: {e}"))
    }
    fn parameters() -> String {
        fmi2::parameter::markdown(&fmu_bha::parameters::PARAMETERS)
    }
}

struct BitRock;
impl Registered for BitRock {
    type M = fmu_bitrock::BitRock;
    const PART: &'static str = "bitrock";
    const PACKAGE: &'static str = "bitrock-cdylib";
    fn config(s: &Scenario) -> Result<fmu_bitrock::BitRockParams, String> {
        match configs::bitrock_config(s) {
            BitRockConfig::YigitChristoforou(p) => Ok(p),
            BitRockConfig::Rgd(_) => Err("the scenario's bit-rock law is rgd".into()),
        }
    }
    fn validate(c: &fmu_bitrock::BitRockParams) -> Result<(), String> {
        c.validate()
    }
    fn parameters() -> String {
        fmi2::parameter::markdown(&fmu_bitrock::bit_rock::PARAMETERS)
    }
    fn chosen(s: &Scenario) -> bool {
        matches!(
            configs::bitrock_config(s),
            BitRockConfig::YigitChristoforou(_)
        )
    }
}

struct BitRockRgd;
impl Registered for BitRockRgd {
    type M = fmu_bitrock_rgd::BitRockRgd;
    const PART: &'static str = "bitrock";
    const PACKAGE: &'static str = "bitrock-rgd-cdylib";
    fn config(s: &Scenario) -> Result<fmu_bitrock_rgd::RgdParams, String> {
        Ok(configs::rgd_config(s))
    }
    fn validate(c: &fmu_bitrock_rgd::RgdParams) -> Result<(), String> {
        c.validate()
    }
    fn parameters() -> String {
        fmi2::parameter::markdown(&fmu_bitrock_rgd::rgd::PARAMETERS)
    }
    fn chosen(s: &Scenario) -> bool {
        !BitRock::chosen(s)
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
         changed between communication steps. The modes and switches (integer and boolean \
         parameters such as `drive_mode` or `friction_mode`) are declared with each unit's \
         variables and listed in its `modelDescription.xml`.\n",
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

    #[test]
    fn the_parameter_reference_in_docs_is_current() {
        let written = include_str!("../../docs/PARAMETERS.md");
        assert!(
            written == parameter_reference(),
            "docs/PARAMETERS.md is stale: run `cargo run --release -p drillsim -- parameters > docs/PARAMETERS.md`"
        );
    }

    #[test]
    fn one_unit_per_part_is_chosen_and_the_law_picks_the_bit_rock_unit() {
        let default = Scenario::parse(include_str!("../../scenarios/septimus-horizontal.toml"))
            .expect("default");
        let rgd = Scenario::parse(include_str!("../../scenarios/vertical-rgd.toml")).expect("rgd");
        for part in ["topdrive", "drillstring", "bha", "bitrock"] {
            assert!(chosen(&default, part).is_some(), "{part}");
        }
        assert_eq!(chosen(&default, "bitrock").map(|u| u.id), Some("bitrock"));
        assert_eq!(chosen(&rgd, "bitrock").map(|u| u.id), Some("bitrock_rgd"));
        assert_eq!(ids_for("bitrock"), ["bitrock", "bitrock_rgd"]);
    }
}
