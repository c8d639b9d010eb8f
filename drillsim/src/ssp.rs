//! `drilling.ssp` (SSP 1.0): `SystemStructure.ssd` plus the unit FMUs under `resources/`.
//!
//! - The components are the roles of docs/PORTS.md §3 (`topdrive`, `drillstring`, `bha`,
//!   `bitrock`), each played by the FMU found for it by its ports, not by its file name
//!   ([`find_units`]); `--replace ROLE=FILE.fmu` puts another FMU in a role.
//! - The connections are the Rust master's (`crate::chain::layout`, then
//!   `master::system::wiring` on the FMUs' descriptions as read): the optional §6 ones
//!   only where both sides declare them. When the top of the chain is missing, the open port of
//!   the first unit becomes a system input connector (what the Rust master's prescribed-motion
//!   source drives).
//! - Parameter values are bound at each component (`ssd:ParameterBindings` inside the
//!   `ssd:Component`, the components' own variable names), with the FMUs' start values, which
//!   are the scenario as the exporter wrote it; no set at the system level, so a tool that
//!   reads both applies no value twice. libcosim and ecos read only the components' sets.
//! - The communication step, which SSP 1.0 has no element for, is in the two annotations the
//!   tools read: OMSimulator's `org.openmodelica` `oms:FixedStepMaster stepSize` on the
//!   system, and OSP's `com.opensimulationplatform` `osp:FixedStepAlgorithm baseStepSize` on
//!   the `DefaultExperiment` (libcosim's SSP parser takes its algorithm from it, so no
//!   separate `OspSystemStructure.xml` is needed).

use master::schedule::Change;
use std::collections::{BTreeMap, BTreeSet};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use fmi2::Shortest;

use master::fmu::read_description_with_units;
use master::slave::{Kind, Slave, VarInfo};
use master::system::{Connection, Described, ROLES};

use crate::check_fmu::{contract, Role};
use crate::scenario::Scenario;

pub const FILE_NAME: &str = "drilling.ssp";

/// OMSimulator's annotation namespace, as OMSimulator writes it into the SSDs it exports.
const OMS_NAMESPACE: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
/// OSP's SSP annotation namespace (libcosim's and the OSP tools').
const OSP_NAMESPACE: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// The SSP's system as plain data: each component's name and variables (its FMU's
/// description as read; the master's source first when the top drive is missing) and the
/// connections the Rust master makes between them (`master::system::wiring`).
struct Wiring {
    units: Vec<(String, Vec<VarInfo>)>,
    connections: Vec<Connection>,
}

impl Wiring {
    fn name(&self, i: usize) -> &str {
        &self.units[i].0
    }

    fn var(&self, i: usize, name: &str) -> Option<&VarInfo> {
        self.units[i].1.iter().find(|v| v.name == name)
    }
}

/// An SSP unit: `ssc:Unit` name and its `ssc:BaseUnit` attributes.
type UnitDefinitions = BTreeMap<String, Vec<(&'static str, String)>>;

/// One FMU file and what its description says.
#[derive(Clone)]
pub struct UnitFmu {
    pub path: PathBuf,
    pub model_identifier: String,
    pub vars: Vec<VarInfo>,
    units: UnitDefinitions,
}

impl UnitFmu {
    pub fn read(path: &Path) -> Result<Self, String> {
        let (md, vars) = read_description_with_units(path)?;
        let mut units = UnitDefinitions::new();
        for u in md.unit_definitions.iter().flat_map(|d| d.units.iter()) {
            let mut base = Vec::new();
            if let Some(b) = &u.base_unit {
                for (k, v) in [
                    ("kg", b.kg),
                    ("m", b.m),
                    ("s", b.s),
                    ("A", b.a),
                    ("K", b.k),
                    ("mol", b.mol),
                    ("cd", b.cd),
                    ("rad", b.rad),
                ] {
                    if let Some(v) = v.filter(|v| *v != 0) {
                        base.push((k, v.to_string()));
                    }
                }
                if let Some(f) = b.factor.filter(|f| *f != 1.0) {
                    base.push(("factor", Shortest(f).to_string()));
                }
                if let Some(o) = b.offset.filter(|o| *o != 0.0) {
                    base.push(("offset", Shortest(o).to_string()));
                }
            }
            units.insert(u.name.clone(), base);
        }
        let model_identifier = md
            .co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.clone())
            .unwrap_or_else(|| md.model_name.clone());
        Ok(UnitFmu {
            path: path.to_path_buf(),
            model_identifier,
            vars,
            units,
        })
    }

    fn file_name(&self) -> String {
        self.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// The roles its ports fit (normally one).
    fn roles(&self) -> Vec<&'static str> {
        let unit = Described {
            name: "unit",
            variables: &self.vars,
        };
        ROLES.iter().copied().filter(|r| unit.plays(r)).collect()
    }

    /// Its parameters with a start value: what the SSP binds for a unit of ours.
    fn parameters(&self) -> Vec<VarInfo> {
        self.vars
            .iter()
            .filter(|v| v.causality == "parameter" && v.start.is_some() && v.kind != Kind::Other)
            .cloned()
            .collect()
    }
}

/// One component of the SSP: the role it plays (its name in the file), its FMU, and the
/// parameter values bound to it (each a variable of the FMU, `start` the value).
pub struct Member {
    pub role: &'static str,
    pub fmu: UnitFmu,
    pub parameters: Vec<VarInfo>,
}

impl Member {
    /// Where the FMU goes inside the archive.
    fn source(&self) -> String {
        format!("resources/{}", self.fmu.file_name())
    }
}

/// The case the SSP is for: the scenario's name (its parameter sets'), description, stop time
/// and communication step.
pub struct Case<'a> {
    pub name: &'a str,
    pub description: &'a str,
    pub stop_time: f64,
    pub step: f64,
    /// The operation sequence, written as a `drillsim.schedule` annotation of the
    /// DefaultExperiment (none: no annotation).
    pub schedule: Vec<Change>,
}

impl<'a> Case<'a> {
    pub fn of(scenario: &'a Scenario) -> Result<Self, String> {
        Ok(Case {
            name: &scenario.meta.name,
            description: &scenario.meta.description,
            stop_time: scenario.simulation.stop_time,
            step: scenario.simulation.step,
            schedule: crate::schedule::changes(scenario)?,
        })
    }
}

/// A connection by names: (from component, output, to component, input).
type Link = (String, String, String, String);

fn links(system: &Wiring) -> Vec<Link> {
    system
        .connections
        .iter()
        .map(|c| {
            (
                system.name(c.from).to_string(),
                c.from_var.clone(),
                system.name(c.to).to_string(),
                c.to_var.clone(),
            )
        })
        .collect()
}

/// The connectors each component gets: (component, variable, kind), in connection order.
fn connectors(system: &Wiring) -> Vec<(String, String, &'static str)> {
    let mut list: Vec<(String, String, &'static str)> = Vec::new();
    for i in 0..system.units.len() {
        let name = system.name(i);
        if name == "source" {
            continue;
        }
        for c in &system.connections {
            for (end, var, kind) in [(c.to, &c.to_var, "input"), (c.from, &c.from_var, "output")] {
                let entry = (name.to_string(), var.clone(), kind);
                if end == i && !list.contains(&entry) {
                    list.push(entry);
                }
            }
        }
    }
    list
}

/// The connected system of `members` as the Rust master builds it (a source at the top when
/// the top drive is missing). The source's motion does not reach the SSD, only which
/// connectors it drives, so it prescribes none.
fn assemble(members: &[(&'static str, &UnitFmu)]) -> Result<Wiring, String> {
    let roles: Vec<&str> = members.iter().map(|(role, _)| *role).collect();
    let layout = crate::chain::layout(&roles)?;
    let still = master::source::Motion {
        velocity: 0.0,
        speed: 0.0,
        flow_mean: 0.0,
        flow_amplitude: 0.0,
        flow_frequency: 0.0,
    };
    let source = layout
        .source
        .map(|port| master::source::Prescribed::new(port, still));
    let mut units: Vec<(String, Vec<VarInfo>)> = source
        .iter()
        .map(|s| (s.name().to_string(), s.variables().to_vec()))
        .collect();
    units.extend(
        layout
            .order
            .iter()
            .map(|&i| (members[i].0.to_string(), members[i].1.vars.clone())),
    );
    let described: Vec<Described> = units
        .iter()
        .map(|(name, variables)| Described { name, variables })
        .collect();
    let connections = master::system::wiring(&described, &layout.places)?;
    Ok(Wiring { units, connections })
}

type W = Writer<Vec<u8>>;

fn real_type(w: &mut W, unit: &str) -> io::Result<()> {
    let element = w.create_element("ssc:Real");
    if unit.is_empty() {
        element.write_empty()?;
    } else {
        element.with_attribute(("unit", unit)).write_empty()?;
    }
    Ok(())
}

fn connector(w: &mut W, name: &str, kind: &str, unit: &str) -> io::Result<()> {
    w.create_element("ssd:Connector")
        .with_attribute(("name", name))
        .with_attribute(("kind", kind))
        .write_inner_content(|w| real_type(w, unit))?;
    Ok(())
}

/// The component's `ssd:ParameterBindings`: one inline set named after the scenario, with the
/// component's own variable names.
fn parameter_bindings(w: &mut W, set_name: &str, parameters: &[VarInfo]) -> io::Result<()> {
    w.create_element("ssd:ParameterBindings")
        .write_inner_content(|w| {
            w.create_element("ssd:ParameterBinding")
                .write_inner_content(|w| {
                    w.create_element("ssd:ParameterValues")
                        .write_inner_content(|w| {
                            w.create_element("ssv:ParameterSet")
                                .with_attribute(("version", "1.0"))
                                .with_attribute(("name", set_name))
                                .write_inner_content(|w| {
                                    w.create_element("ssv:Parameters").write_inner_content(
                                        |w| {
                                            for p in parameters {
                                                parameter(w, p)?;
                                            }
                                            Ok(())
                                        },
                                    )?;
                                    Ok(())
                                })?;
                            Ok(())
                        })?;
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

fn parameter(w: &mut W, p: &VarInfo) -> io::Result<()> {
    let Some(value) = p.start else { return Ok(()) };
    w.create_element("ssv:Parameter")
        .with_attribute(("name", p.name.as_str()))
        .write_inner_content(|w| {
            match p.kind {
                Kind::Real => {
                    let text = Shortest(value).to_string();
                    let element = w
                        .create_element("ssv:Real")
                        .with_attribute(("value", text.as_str()));
                    if p.unit.is_empty() {
                        element.write_empty()?;
                    } else {
                        element
                            .with_attribute(("unit", p.unit.as_str()))
                            .write_empty()?;
                    }
                }
                Kind::Integer => {
                    let text = (value as i64).to_string();
                    w.create_element("ssv:Integer")
                        .with_attribute(("value", text.as_str()))
                        .write_empty()?;
                }
                Kind::Boolean => {
                    w.create_element("ssv:Boolean")
                        .with_attribute(("value", if value != 0.0 { "true" } else { "false" }))
                        .write_empty()?;
                }
                Kind::Other => {}
            }
            Ok(())
        })?;
    Ok(())
}

/// The SSD text for `members` (in any order: the chain orders them).
pub fn system_description(case: &Case, members: &[Member]) -> Result<String, String> {
    let pairs: Vec<(&'static str, &UnitFmu)> = members.iter().map(|m| (m.role, &m.fmu)).collect();
    let system = assemble(&pairs)?;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_ssd(&mut w, case, &system, members).expect("writing XML into memory cannot fail");
    String::from_utf8(w.into_inner()).map_err(|e| format!("SystemStructure.ssd: {e}"))
}

fn write_ssd(w: &mut W, case: &Case, system: &Wiring, members: &[Member]) -> io::Result<()> {
    let step = Shortest(case.step).to_string();
    let stop = Shortest(case.stop_time).to_string();
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    w.create_element("ssd:SystemStructureDescription")
        .with_attribute((
            "xmlns:ssc",
            "http://ssp-standard.org/SSP1/SystemStructureCommon",
        ))
        .with_attribute((
            "xmlns:ssd",
            "http://ssp-standard.org/SSP1/SystemStructureDescription",
        ))
        .with_attribute((
            "xmlns:ssv",
            "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
        ))
        .with_attribute(("xmlns:oms", OMS_NAMESPACE))
        .with_attribute(("xmlns:osp", OSP_NAMESPACE))
        .with_attribute(("version", "1.0"))
        .with_attribute(("name", "drilling"))
        .with_attribute(("generationTool", fmi2::describe::GENERATION_TOOL))
        .write_inner_content(|w| {
            w.create_element("ssd:System")
                .with_attribute(("name", "drilling"))
                .with_attribute(("description", case.description))
                .write_inner_content(|w| write_system(w, case, system, members, &step))?;
            write_units(w, members)?;
            // SSP 1.0 has no step of its own; libcosim reads this one (its ssp_parser).
            w.create_element("ssd:DefaultExperiment")
                .with_attribute(("startTime", "0"))
                .with_attribute(("stopTime", stop.as_str()))
                .write_inner_content(|w| {
                    w.create_element("ssd:Annotations")
                        .write_inner_content(|w| {
                            w.create_element("ssc:Annotation")
                                .with_attribute(("type", "com.opensimulationplatform"))
                                .write_inner_content(|w| {
                                    w.create_element("osp:Algorithm").write_inner_content(|w| {
                                        w.create_element("osp:FixedStepAlgorithm")
                                            .with_attribute(("baseStepSize", step.as_str()))
                                            .write_empty()?;
                                        Ok(())
                                    })?;
                                    Ok(())
                                })?;
                            if !case.schedule.is_empty() {
                                write_schedule(w, &case.schedule)?;
                            }
                            Ok(())
                        })?;
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

/// The operation sequence as an annotation of the experiment (SSP 1.0 has no element for
/// values that change during a run; a tool that does not know the type skips it):
/// `<ds:Change at ramp component variable value/>` per change (with `whenComponent`,
/// `whenVariable` and `whenAbove` or `whenBelow` if it waits for a condition), in the semantics
/// of `master::schedule` (docs/PORTS.md §8).
fn write_schedule(w: &mut W, schedule: &[Change]) -> io::Result<()> {
    w.create_element("ssc:Annotation")
        .with_attribute(("type", master::ssp_system::SCHEDULE_ANNOTATION))
        .write_inner_content(|w| {
            w.create_element("ds:Schedule")
                .with_attribute(("xmlns:ds", master::ssp_system::SCHEDULE_NAMESPACE))
                .write_inner_content(|w| {
                    for c in schedule {
                        let mut e = w
                            .create_element("ds:Change")
                            .with_attribute(("at", Shortest(c.at).to_string().as_str()))
                            .with_attribute(("ramp", Shortest(c.ramp).to_string().as_str()))
                            .with_attribute(("component", c.unit.as_str()))
                            .with_attribute(("variable", c.variable.as_str()))
                            .with_attribute(("value", Shortest(c.value).to_string().as_str()));
                        if let Some(when) = &c.when {
                            let bound = if when.above { "whenAbove" } else { "whenBelow" };
                            e = e
                                .with_attribute(("whenComponent", when.unit.as_str()))
                                .with_attribute(("whenVariable", when.variable.as_str()))
                                .with_attribute((
                                    bound,
                                    Shortest(when.threshold).to_string().as_str(),
                                ));
                        }
                        e.write_empty()?;
                    }
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

fn write_system(
    w: &mut W,
    case: &Case,
    system: &Wiring,
    members: &[Member],
    step: &str,
) -> io::Result<()> {
    let source =
        (system.units.first().map(|(name, _)| name.as_str()) == Some("source")).then_some(0usize);
    let open: Vec<_> = system
        .connections
        .iter()
        .filter(|c| Some(c.from) == source)
        .collect();
    // SSP 1.0 element order: Connectors, ParameterBindings, Elements, Connections, Annotations.
    if !open.is_empty() {
        w.create_element("ssd:Connectors")
            .write_inner_content(|w| {
                let mut written = BTreeSet::new();
                for c in &open {
                    if written.insert(c.from_var.as_str()) {
                        let unit = system
                            .var(c.to, &c.to_var)
                            .map(|v| v.unit.clone())
                            .unwrap_or_default();
                        connector(w, &c.from_var, "input", &unit)?;
                    }
                }
                Ok(())
            })?;
    }
    let all_connectors = connectors(system);
    w.create_element("ssd:Elements").write_inner_content(|w| {
        for i in (0..system.units.len()).filter(|&i| system.name(i) != "source") {
            let Some(member) = members.iter().find(|m| m.role == system.name(i)) else {
                continue;
            };
            let source = member.source();
            w.create_element("ssd:Component")
                .with_attribute(("name", member.role))
                .with_attribute(("type", "application/x-fmu-sharedlibrary"))
                .with_attribute(("source", source.as_str()))
                .write_inner_content(|w| {
                    let own: Vec<_> = all_connectors
                        .iter()
                        .filter(|(c, ..)| c == member.role)
                        .collect();
                    if !own.is_empty() {
                        w.create_element("ssd:Connectors")
                            .write_inner_content(|w| {
                                for (_, var, kind) in &own {
                                    let unit = system
                                        .var(i, var)
                                        .map(|v| v.unit.clone())
                                        .unwrap_or_default();
                                    connector(w, var, kind, &unit)?;
                                }
                                Ok(())
                            })?;
                    }
                    if !member.parameters.is_empty() {
                        parameter_bindings(w, case.name, &member.parameters)?;
                    }
                    Ok(())
                })?;
        }
        Ok(())
    })?;
    if !system.connections.is_empty() {
        w.create_element("ssd:Connections")
            .write_inner_content(|w| {
                for c in &system.connections {
                    let to = system.name(c.to);
                    let element = if Some(c.from) == source {
                        w.create_element("ssd:Connection")
                            .with_attribute(("startConnector", c.from_var.as_str()))
                    } else {
                        w.create_element("ssd:Connection")
                            .with_attribute(("startElement", system.name(c.from)))
                            .with_attribute(("startConnector", c.from_var.as_str()))
                    };
                    element
                        .with_attribute(("endElement", to))
                        .with_attribute(("endConnector", c.to_var.as_str()))
                        .write_empty()?;
                }
                Ok(())
            })?;
    }
    // OMSimulator's weakly coupled system with its fixed-step master at the scenario's step.
    w.create_element("ssd:Annotations")
        .write_inner_content(|w| {
            w.create_element("ssc:Annotation")
                .with_attribute(("type", "org.openmodelica"))
                .write_inner_content(|w| {
                    w.create_element("oms:Annotations")
                        .write_inner_content(|w| {
                            w.create_element("oms:SimulationInformation")
                                .write_inner_content(|w| {
                                    w.create_element("oms:FixedStepMaster")
                                        .with_attribute(("description", "oms-ma"))
                                        .with_attribute(("stepSize", step))
                                        .write_empty()?;
                                    Ok(())
                                })?;
                            Ok(())
                        })?;
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

fn write_units(w: &mut W, members: &[Member]) -> io::Result<()> {
    let mut units = UnitDefinitions::new();
    for m in members {
        for (name, base) in &m.fmu.units {
            units.entry(name.clone()).or_insert_with(|| base.clone());
        }
    }
    if units.is_empty() {
        return Ok(());
    }
    w.create_element("ssd:Units").write_inner_content(|w| {
        for (name, base) in &units {
            w.create_element("ssc:Unit")
                .with_attribute(("name", name.as_str()))
                .write_inner_content(|w| {
                    let mut element = w.create_element("ssc:BaseUnit");
                    for (k, v) in base {
                        element = element.with_attribute((*k, v.as_str()));
                    }
                    element.write_empty()?;
                    Ok(())
                })?;
        }
        Ok(())
    })?;
    Ok(())
}

/// What `drillsim ssp` is asked to do besides finding the units in a directory.
#[derive(Default)]
pub struct Request {
    /// (role, FMU): this FMU plays the role instead of the one in the directory.
    pub replace: Vec<(String, PathBuf)>,
    /// Roles left out on purpose (the chain is bridged, as `run --skip` does).
    pub skip: Vec<String>,
    /// Where to write the SSP (default: `<dir>/drilling.ssp`).
    pub out: Option<PathBuf>,
}

/// Parse `ROLE=FILE.fmu`.
pub fn parse_replace(text: &str) -> Result<(String, PathBuf), String> {
    let (role, file) = text
        .split_once('=')
        .ok_or_else(|| format!("--replace {text}: expected ROLE=FILE.fmu"))?;
    let role = role.trim();
    if !ROLES.contains(&role) {
        return Err(format!(
            "--replace {text}: unknown role '{role}' (the roles are {})",
            ROLES.join(", ")
        ));
    }
    Ok((role.to_string(), PathBuf::from(file.trim())))
}

/// FMUs by the role their ports fit, each role's list sorted by file name.
type ByRole = BTreeMap<&'static str, Vec<UnitFmu>>;

/// The FMUs in `dir` by the role their ports fit; and the files that fit none.
fn by_role(dir: &Path) -> Result<(ByRole, Vec<PathBuf>), String> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| format!("cannot read the directory {}: {e}", dir.display()))?;
    let mut paths: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "fmu"))
        .collect();
    paths.sort();
    let mut found: BTreeMap<&'static str, Vec<UnitFmu>> = BTreeMap::new();
    let mut none = Vec::new();
    for path in paths {
        let fmu = UnitFmu::read(&path)?;
        match fmu.roles().as_slice() {
            [] => none.push(path),
            [role] => found.entry(role).or_default().push(fmu),
            several => {
                return Err(format!(
                    "{}: its ports fit several roles ({}); docs/PORTS.md §2 gives each unit one",
                    path.display(),
                    several.join(", ")
                ))
            }
        }
    }
    Ok((found, none))
}

fn names(fmus: &[UnitFmu]) -> String {
    fmus.iter()
        .map(|f| f.file_name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The one FMU of `candidates` that plays `role`. Several are allowed only when they are all
/// drillsim's own units of that role and the scenario chooses one of them (the bit–rock law:
/// `bitrock.fmu` or `bitrock_rgd.fmu`); the others are left out, and `notes` says so.
fn pick(
    scenario: &Scenario,
    dir: &Path,
    role: &str,
    mut candidates: Vec<UnitFmu>,
    notes: &mut Vec<String>,
) -> Result<UnitFmu, String> {
    if candidates.len() == 1 {
        return Ok(candidates.remove(0));
    }
    let ours = crate::units::ids_for(role);
    let chosen = crate::units::chosen(scenario, role).map(|u| u.id);
    let all_ours = candidates
        .iter()
        .all(|c| ours.contains(&c.model_identifier.as_str()));
    let position = candidates
        .iter()
        .position(|c| Some(c.model_identifier.as_str()) == chosen);
    match position {
        Some(i) if all_ours => {
            let unit = candidates.remove(i);
            notes.push(format!(
                "{role}: {} (the scenario's {role} unit); left out {}",
                unit.file_name(),
                names(&candidates)
            ));
            Ok(unit)
        }
        _ => Err(format!(
            "the {role} role is taken twice in {}: {} all fit its ports; keep one there, or name the one to use with --replace {role}=FILE.fmu",
            dir.display(),
            names(&candidates)
        )),
    }
}

/// Check that `fmu` has every port variable `role` requires (docs/PORTS.md §2) with the
/// causality a connection needs.
fn check_ports(role: &str, fmu: &UnitFmu) -> Result<(), String> {
    let Some(r) = Role::named(role) else {
        return Err(format!("unknown role '{role}'"));
    };
    let (required, _) = contract(r);
    for want in &required {
        let file = fmu.path.display();
        match fmu.vars.iter().find(|v| v.name == want.name) {
            None => {
                return Err(format!(
                    "{file} cannot play {role}: it lacks {}, a port variable the {role} role requires (docs/PORTS.md §2; drillsim check-fmu {file} --role {role} checks all of them)",
                    want.name
                ))
            }
            Some(v) if v.kind != Kind::Real || v.causality != want.causality => {
                return Err(format!(
                    "{file} cannot play {role}: its {} is a {:?} {}, the {role} role needs a Real {} (docs/PORTS.md §2)",
                    want.name, v.kind, v.causality, want.causality
                ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// The components for the SSP of `dir`: one unit per role found by its ports, the
/// replacements in their roles, and the lines that say what was found, kept and dropped.
pub fn find_units(
    scenario: &Scenario,
    dir: &Path,
    request: &Request,
) -> Result<(Vec<Member>, Vec<String>), String> {
    for role in &request.skip {
        if !ROLES.contains(&role.as_str()) {
            return Err(format!(
                "--skip {role}: unknown role (the roles are {})",
                ROLES.join(", ")
            ));
        }
    }
    let mut seen = BTreeSet::new();
    for (role, _) in &request.replace {
        if !seen.insert(role.as_str()) {
            return Err(format!("--replace {role}=… is given twice"));
        }
        if request.skip.contains(role) {
            return Err(format!("--replace {role}=… and --skip {role}: choose one"));
        }
    }
    let replaced = |role: &str| {
        request
            .replace
            .iter()
            .find(|(r, _)| r == role)
            .map(|(_, f)| f)
    };
    let (mut found, none) = by_role(dir)?;
    let mut notes = Vec::new();
    for path in none {
        notes.push(format!(
            "ignored {}: its ports fit none of the roles (docs/PORTS.md §2)",
            path.display()
        ));
    }
    // The unit each role has in the directory: a member, or the baseline a replacement is
    // compared with.
    let mut in_dir: BTreeMap<&'static str, UnitFmu> = BTreeMap::new();
    for role in ROLES {
        let candidates = found.remove(role).unwrap_or_default();
        if request.skip.iter().any(|s| s == role) {
            if !candidates.is_empty() {
                notes.push(format!(
                    "{role}: left out (--skip {role}): {}",
                    names(&candidates)
                ));
            }
            continue;
        }
        if candidates.is_empty() {
            if replaced(role).is_none() {
                return Err(format!(
                    "no FMU in {} fits the {role} role by its ports (docs/PORTS.md §2): give one with --replace {role}=FILE.fmu, or leave the role out with --skip {role}",
                    dir.display()
                ));
            }
            continue;
        }
        if replaced(role).is_some() {
            // Only the baseline of the comparison: the scenario's own unit if it is there, or
            // the one FMU that fits (several others: none to compare with).
            let chosen = crate::units::chosen(scenario, role).map(|u| u.id);
            let mut candidates = candidates;
            let own = candidates
                .iter()
                .position(|c| Some(c.model_identifier.as_str()) == chosen);
            match own {
                Some(i) => {
                    in_dir.insert(role, candidates.remove(i));
                }
                None if candidates.len() == 1 => {
                    in_dir.insert(role, candidates.remove(0));
                }
                None => {}
            }
            continue;
        }
        in_dir.insert(role, pick(scenario, dir, role, candidates, &mut notes)?);
    }
    let mut members = Vec::new();
    for role in ROLES {
        if let Some(file) = replaced(role) {
            if !file.is_file() {
                return Err(format!("--replace {role}={}: no such file", file.display()));
            }
            let vendor = UnitFmu::read(file)?;
            check_ports(role, &vendor)?;
            let baseline = in_dir.get(role);
            notes.push(match baseline {
                Some(b) => format!(
                    "{role}: {} (--replace) in place of {}",
                    vendor.path.display(),
                    b.file_name()
                ),
                None => format!(
                    "{role}: {} (--replace); {} has no {role} unit to compare it with",
                    vendor.path.display(),
                    dir.display()
                ),
            });
            let parameters = kept_parameters(role, baseline, &vendor, &mut notes);
            members.push(Member {
                role,
                fmu: vendor,
                parameters,
            });
        } else if let Some(fmu) = in_dir.get(role) {
            members.push(Member {
                role,
                fmu: fmu.clone(),
                parameters: fmu.parameters(),
            });
        }
    }
    if members.is_empty() {
        return Err(format!(
            "no unit FMUs in {} to put into {FILE_NAME}",
            dir.display()
        ));
    }
    if replaced("bitrock").is_some() {
        state_rock_contact(scenario, &mut members, &mut notes)?;
    }
    if !request.replace.is_empty() {
        notes.extend(compare_connections(&in_dir, &members)?);
    }
    let mut sources = BTreeMap::new();
    for m in &members {
        if let Some(other) = sources.insert(m.source(), m.role) {
            return Err(format!(
                "the {other} and {} FMUs have the same file name {}: rename one (the SSP keeps both under resources/)",
                m.role,
                m.fmu.file_name()
            ));
        }
    }
    Ok((members, notes))
}

/// A bit–rock unit put in by `--replace` that publishes no expansion of its loads is followed
/// by its rock contact's stiffness and damping, parameters of the unit above it (docs/PORTS.md
/// §6.3): set them to the scenario's rock contact in that unit's binding, and say so (the
/// vendor's own figures belong there).
fn state_rock_contact(
    scenario: &Scenario,
    members: &mut [Member],
    notes: &mut Vec<String>,
) -> Result<(), String> {
    let Some(bit) = members.iter().position(|m| m.role == "bitrock") else {
        return Ok(());
    };
    let expansion = fmi2::port::BITROCK_BIT.name(&fmi2::port::LINEARISATION[0]);
    if members[bit]
        .fmu
        .vars
        .iter()
        .any(|v| v.name == expansion && v.causality == "output")
    {
        return Ok(());
    }
    let Some(above) = members[..bit].last_mut() else {
        return Ok(());
    };
    let port = if above.role == "bha" { "bit" } else { "bottom" };
    let law = crate::units::bit_rock_law(scenario)?;
    let (stiffness, damping) = (law.rock_contact)(scenario)?;
    for (quantity, value) in [("stiffness", stiffness), ("damping", damping)] {
        let name = format!("{port}_contact_{quantity}");
        let Some(declared) = above
            .fmu
            .vars
            .iter()
            .find(|v| v.name == name && v.causality == "parameter")
        else {
            notes.push(format!(
                "  {}.{name}: not declared, so its held loads are held over the step",
                above.role
            ));
            continue;
        };
        let mut p = declared.clone();
        p.start = Some(value);
        above.parameters.retain(|q| q.name != name);
        above.parameters.push(p);
        notes.push(format!(
            "  set parameter {}.{name} = {}: the scenario's rock contact, by which the {} follows the vendor unit's held loads (state the vendor's own, docs/PORTS.md §6.3)",
            above.role,
            Shortest(value),
            above.role
        ));
    }
    Ok(())
}

/// The baseline's parameter values the vendor unit takes: those it declares as a parameter
/// of the same type (under the same name); each kept or dropped one noted.
fn kept_parameters(
    role: &str,
    baseline: Option<&UnitFmu>,
    vendor: &UnitFmu,
    notes: &mut Vec<String>,
) -> Vec<VarInfo> {
    let Some(baseline) = baseline else {
        return Vec::new();
    };
    let vendor_name = vendor.file_name();
    let mut kept = Vec::new();
    for p in baseline.parameters() {
        let value = p.start.map(|v| Shortest(v).to_string()).unwrap_or_default();
        match vendor.vars.iter().find(|v| v.name == p.name) {
            Some(v) if v.causality == "parameter" && v.kind == p.kind => {
                notes.push(format!("  kept parameter {role}.{} = {value}", p.name));
                kept.push(VarInfo {
                    start: p.start,
                    ..v.clone()
                });
            }
            Some(v) => notes.push(format!(
                "  dropped parameter {role}.{} = {value}: {vendor_name} declares it as a {:?} {}, not a {:?} parameter",
                p.name, v.kind, v.causality, p.kind
            )),
            None => notes.push(format!(
                "  dropped parameter {role}.{} = {value}: {vendor_name} does not declare it",
                p.name
            )),
        }
    }
    kept
}

/// The connections and connectors the replacements drop and keep, against the system the
/// directory's own units (`in_dir`) would make.
fn compare_connections(
    in_dir: &BTreeMap<&'static str, UnitFmu>,
    members: &[Member],
) -> Result<Vec<String>, String> {
    let replaced: Vec<&str> = members
        .iter()
        .filter(|m| in_dir.get(m.role).is_none_or(|own| own.path != m.fmu.path))
        .map(|m| m.role)
        .collect();
    let before: Vec<(&'static str, &UnitFmu)> = members
        .iter()
        .map(|m| (m.role, in_dir.get(m.role).unwrap_or(&m.fmu)))
        .collect();
    let after: Vec<(&'static str, &UnitFmu)> = members.iter().map(|m| (m.role, &m.fmu)).collect();
    let (before, after) = (assemble(&before)?, assemble(&after)?);
    let (before_links, after_links) = (links(&before), links(&after));
    let member = |role: &str| members.iter().find(|m| m.role == role);
    let mut notes = Vec::new();
    for link in &before_links {
        let (a, av, b, bv) = link;
        if after_links.contains(link) {
            if replaced.contains(&a.as_str()) || replaced.contains(&b.as_str()) {
                notes.push(format!("  kept connection {a}.{av} -> {b}.{bv}"));
            }
            continue;
        }
        // The end the replacement lacks.
        let missing =
            [(a, av, "output"), (b, bv, "input")]
                .into_iter()
                .find(|(role, var, causality)| {
                    replaced.contains(&role.as_str())
                        && !member(role).is_some_and(|m| {
                            m.fmu
                                .vars
                                .iter()
                                .any(|v| &v.name == *var && v.causality == *causality)
                        })
                });
        let why = match missing {
            Some((role, var, causality)) => format!(
                "{} does not declare the {causality} {var}",
                member(role).map(|m| m.fmu.file_name()).unwrap_or_default()
            ),
            None => "the new set does not make it".to_string(),
        };
        notes.push(format!("  dropped connection {a}.{av} -> {b}.{bv}: {why}"));
    }
    let after_connectors = connectors(&after);
    for entry in connectors(&before) {
        let (component, var, kind) = &entry;
        if !after_connectors.contains(&entry) && !replaced.contains(&component.as_str()) {
            let input = if *kind == "input" {
                "; the input keeps its start value"
            } else {
                ""
            };
            notes.push(format!(
                "  dropped connector {component}.{var} ({kind}): only dropped connections used it{input}"
            ));
        }
    }
    Ok(notes)
}

/// Write the SSP of `members` to `target`: the SSD and every member's FMU under `resources/`.
pub fn write_members(case: &Case, members: &[Member], target: &Path) -> Result<(), String> {
    let ssd = system_description(case, members)?;
    let file = std::fs::File::create(target)
        .map_err(|e| format!("cannot create {}: {e}", target.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let fail = |e: String| format!("cannot write {}: {e}", target.display());
    zip.start_file("SystemStructure.ssd", options)
        .map_err(|e| fail(e.to_string()))?;
    zip.write_all(ssd.as_bytes())
        .map_err(|e| fail(e.to_string()))?;
    for m in members {
        let bytes = std::fs::read(&m.fmu.path)
            .map_err(|e| format!("cannot read {}: {e}", m.fmu.path.display()))?;
        // FMUs are already compressed.
        zip.start_file(
            m.source(),
            zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Stored),
        )
        .map_err(|e| fail(e.to_string()))?;
        zip.write_all(&bytes).map_err(|e| fail(e.to_string()))?;
    }
    zip.finish().map_err(|e| fail(e.to_string()))?;
    Ok(())
}

/// `drillsim ssp`: find the units of `dir` by their ports, apply the request, print what was
/// found, kept and dropped, and write the SSP (default `<dir>/drilling.ssp`).
pub fn write_with(scenario: &Scenario, dir: &Path, request: &Request) -> Result<PathBuf, String> {
    let (members, notes) = find_units(scenario, dir, request)?;
    for line in &notes {
        println!("{line}");
    }
    let target = request.out.clone().unwrap_or_else(|| dir.join(FILE_NAME));
    write_members(&Case::of(scenario)?, &members, &target)?;
    println!("wrote {}", target.display());
    Ok(target)
}

/// Write `<dir>/drilling.ssp` from the unit FMUs the exporter wrote into `dir`.
pub fn write(scenario: &Scenario, dir: &Path) -> Result<PathBuf, String> {
    write_with(scenario, dir, &Request::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use master::ssp_system::parse;

    fn scenario() -> Scenario {
        Scenario::parse(include_str!("../../scenarios/septimus-horizontal.toml")).expect("parses")
    }

    /// Our four units as their variable tables describe them (what their FMUs declare).
    fn our_units(s: &Scenario) -> Vec<(&'static str, UnitFmu)> {
        let names: Vec<String> = ROLES.iter().map(|r| r.to_string()).collect();
        let slaves = crate::monolithic::units(s, &names).expect("builds");
        ROLES
            .iter()
            .zip(slaves)
            .map(|(role, slave)| {
                (
                    *role,
                    UnitFmu {
                        path: PathBuf::from(format!("{role}.fmu")),
                        model_identifier: role.to_string(),
                        vars: slave.variables().to_vec(),
                        units: UnitDefinitions::new(),
                    },
                )
            })
            .collect()
    }

    fn members(units: &[(&'static str, UnitFmu)]) -> Vec<Member> {
        units
            .iter()
            .map(|(role, fmu)| Member {
                role,
                fmu: fmu.clone(),
                parameters: fmu.parameters(),
            })
            .collect()
    }

    /// A bit–rock unit with the six port variables and one parameter, nothing else.
    fn six_port_bit() -> UnitFmu {
        let var = |name: &str, causality: &str, unit: &str| VarInfo {
            name: name.into(),
            value_reference: 0,
            causality: causality.into(),
            variability: if causality == "parameter" {
                "fixed"
            } else {
                "continuous"
            }
            .into(),
            kind: Kind::Real,
            unit: unit.into(),
            start: Some(0.0),
            description: String::new(),
        };
        let mut vars: Vec<VarInfo> = [
            ("position", "m"),
            ("velocity", "m/s"),
            ("angle", "rad"),
            ("speed", "rad/s"),
        ]
        .iter()
        .map(|(f, u)| var(&format!("bit_{f}"), "input", u))
        .collect();
        vars.push(var("bit_force", "output", "N"));
        vars.push(var("bit_torque", "output", "N.m"));
        vars.push(var("rock_stiffness", "parameter", "N/m"));
        UnitFmu {
            path: PathBuf::from("vendor/acme_bit.fmu"),
            model_identifier: "acme_bit".into(),
            vars,
            units: UnitDefinitions::new(),
        }
    }

    #[test]
    fn each_component_carries_its_own_parameter_values_and_the_system_none() {
        let s = scenario();
        let units = our_units(&s);
        let members = members(&units);
        let xml = system_description(&Case::of(&s).expect("case"), &members).expect("writes");
        let system_head = &xml[xml.find("<ssd:System ").expect("a system")
            ..xml.find("<ssd:Elements>").expect("elements")];
        assert!(
            !system_head.contains("ParameterBinding"),
            "no set at the system level:\n{system_head}"
        );
        let d = parse(&xml).expect("reads back");
        let expected: Vec<(String, String, f64)> = members
            .iter()
            .flat_map(|m| {
                m.parameters
                    .iter()
                    .map(|p| (m.role.to_string(), p.name.clone(), p.start.expect("bound")))
            })
            .collect();
        assert!(
            expected.len() > 40,
            "every unit binds its parameters: {}",
            expected.len()
        );
        // Shortest round-trip text: every value reads back to the same f64.
        assert_eq!(d.parameters, expected);
        for m in &members {
            assert!(
                d.parameters.iter().any(|(c, ..)| c == m.role),
                "{} has its own set",
                m.role
            );
        }
    }

    #[test]
    fn the_schedule_is_an_annotation_read_back_as_written() {
        let mut s = scenario();
        let members = members(&our_units(&s));
        let none = system_description(&Case::of(&s).expect("case"), &members).expect("writes");
        assert!(
            !none.contains("drillsim.schedule"),
            "no schedule, no annotation"
        );
        assert!(parse(&none).expect("reads").schedule.is_empty());
        s.schedule = toml::from_str::<toml::Table>(
            "[[schedule]]\nat = 5.0\nramp = 2.5\ntopdrive.speed_setpoint = 8.5\n\
             [[schedule]]\nat = 9.0\ntopdrive.hoist_mode = \"prescribed_velocity\"\n",
        )
        .expect("toml")["schedule"]
            .clone()
            .try_into()
            .expect("entries");
        let case = Case::of(&s).expect("case");
        let xml = system_description(&case, &members).expect("writes");
        assert!(
            xml.contains(r#"<ssc:Annotation type="drillsim.schedule">"#),
            "{xml}"
        );
        assert_eq!(parse(&xml).expect("reads back").schedule, case.schedule);
        assert_eq!(case.schedule.len(), 2);
        // Another tool's annotation with a Change element is not ours.
        let foreign = xml.replace(r#"type="drillsim.schedule""#, r#"type="org.other""#);
        assert!(parse(&foreign).expect("reads").schedule.is_empty());
    }

    #[test]
    fn the_step_is_in_the_osp_and_omsimulator_annotations() {
        let s = scenario();
        let members = members(&our_units(&s));
        let xml = system_description(&Case::of(&s).expect("case"), &members).expect("writes");
        let d = parse(&xml).expect("reads back");
        assert_eq!(d.step, Some(s.simulation.step));
        assert_eq!(d.stop_time, Some(s.simulation.stop_time));
        assert!(
            xml.contains(r#"<oms:FixedStepMaster description="oms-ma" stepSize="1e-3"/>"#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<osp:FixedStepAlgorithm baseStepSize="1e-3"/>"#),
            "{xml}"
        );
        let from_oms_alone = parse(
            &xml.replace(
                "osp:FixedStepAlgorithm baseStepSize",
                "osp:Other baseStepSize",
            )
            .replace(r#"stepSize="1e-3""#, r#"stepSize="2e-3""#),
        )
        .expect("reads");
        assert_eq!(
            from_oms_alone.step,
            Some(2e-3),
            "OMSimulator's annotation is read too"
        );
    }

    #[test]
    fn a_six_port_bit_drops_the_optional_connections_and_the_inputs_only_they_fed() {
        let s = scenario();
        let units = our_units(&s);
        let in_dir: BTreeMap<&'static str, UnitFmu> =
            units.iter().map(|(r, f)| (*r, f.clone())).collect();
        let vendor = six_port_bit();
        check_ports("bitrock", &vendor).expect("has the six port variables");
        let mut notes = Vec::new();
        let kept = kept_parameters("bitrock", in_dir.get("bitrock"), &vendor, &mut notes);
        assert_eq!(
            kept.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(),
            ["rock_stiffness"]
        );
        let ours = in_dir["bitrock"]
            .vars
            .iter()
            .find(|v| v.name == "rock_stiffness")
            .expect("ours has it");
        assert_eq!(
            kept[0].start, ours.start,
            "the scenario's value goes with the parameter"
        );
        assert!(
            notes
                .iter()
                .any(|n| n.starts_with("  dropped parameter bitrock.")
                    && n.ends_with("acme_bit.fmu does not declare it")),
            "{notes:?}"
        );
        let mut members = members(&units);
        members[3] = Member {
            role: "bitrock",
            fmu: vendor,
            parameters: kept,
        };
        let notes = compare_connections(&in_dir, &members).expect("compares");
        let dropped: Vec<&String> = notes
            .iter()
            .filter(|n| n.starts_with("  dropped connection "))
            .collect();
        // §6: the nine linearisation outputs and the motion time.
        assert_eq!(dropped.len(), 10, "{notes:#?}");
        assert!(notes.contains(&"  dropped connection bha.bit_motion_time -> bitrock.bit_motion_time: acme_bit.fmu does not declare the input bit_motion_time".to_string()), "{notes:#?}");
        assert!(
            notes
                .iter()
                .any(|n| n.starts_with("  dropped connector bha.bit_force_d_position (input)")),
            "{notes:#?}"
        );
        assert!(
            notes
                .iter()
                .any(|n| n.starts_with("  dropped connector bha.bit_motion_time (output)")),
            "{notes:#?}"
        );
        assert_eq!(
            notes
                .iter()
                .filter(|n| n.starts_with("  kept connection"))
                .count(),
            6,
            "{notes:#?}"
        );
        let xml = system_description(&Case::of(&s).expect("case"), &members).expect("writes");
        assert!(
            !xml.contains("bit_force_d_position") && !xml.contains("bit_motion_time"),
            "{xml}"
        );
        assert!(xml.contains(r#"source="resources/acme_bit.fmu""#));
    }

    #[test]
    fn a_unit_without_a_required_port_variable_is_refused_naming_it() {
        let mut vendor = six_port_bit();
        vendor.vars.retain(|v| v.name != "bit_torque");
        let e = check_ports("bitrock", &vendor).unwrap_err();
        assert!(
            e.contains("lacks bit_torque") && e.contains("acme_bit.fmu") && e.contains("bitrock"),
            "{e}"
        );
        let mut wrong = six_port_bit();
        wrong.vars[4].causality = "input".into();
        let e = check_ports("bitrock", &wrong).unwrap_err();
        assert!(
            e.contains("bit_force") && e.contains("needs a Real output"),
            "{e}"
        );
    }

    #[test]
    fn replace_names_a_known_role() {
        assert_eq!(
            parse_replace("bitrock=v/acme_bit.fmu").expect("parses"),
            ("bitrock".to_string(), PathBuf::from("v/acme_bit.fmu"))
        );
        let e = parse_replace("rock=acme.fmu").unwrap_err();
        assert!(
            e.contains("unknown role 'rock'") && e.contains("bitrock"),
            "{e}"
        );
        assert!(parse_replace("acme.fmu")
            .unwrap_err()
            .contains("ROLE=FILE.fmu"));
    }
}
