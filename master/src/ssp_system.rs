//! A system read from an SSP 1.0 file (`SystemStructure.ssd` and the FMUs it points at inside
//! the archive): its components, their connections and parameter values. Nothing here knows
//! the units: any component whose FMU honours docs/PORTS.md runs, under any name.
//!
//! The stepping order the master needs (top of the chain first, so Gauss–Seidel can go bottom
//! up) comes from the connections: motion flows down (docs/PORTS.md §1), so a component fed
//! motion by another sits below it. Ties keep the file's element order.

use std::path::Path;

use fmi2::port::MOTION;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use super::archive;
use super::isolated::{self, Isolation};
use super::schedule::Change;
use super::slave::{Kind, Slave};
use super::system::{Connection, System};
use crate::error::Error;

/// What `SystemStructure.ssd` says, before anything is loaded.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Description {
    pub name: String,
    /// (component name, source inside the archive), in the file's order.
    pub components: Vec<(String, String)>,
    /// (start element, start connector, end element, end connector); `None`: the system itself.
    pub connections: Vec<(Option<String>, String, Option<String>, String)>,
    /// (component, parameter, value) from the system's and the components' parameter sets.
    pub parameters: Vec<(String, String, f64)>,
    pub stop_time: Option<f64>,
    /// The communication step the file was made for: OSP's `osp:FixedStepAlgorithm
    /// baseStepSize` on the DefaultExperiment, else OMSimulator's `oms:FixedStepMaster
    /// stepSize` on the system (SSP 1.0 itself has none).
    pub step: Option<f64>,
    /// The operation sequence of a [`SCHEDULE_ANNOTATION`] annotation, in the file's order.
    pub schedule: Vec<Change>,
}

/// The annotation type that carries an operation sequence (values set during the run,
/// [`crate::schedule`]): `<ds:Schedule>` of `<ds:Change at ramp component variable value/>`.
pub const SCHEDULE_ANNOTATION: &str = "drillsim.schedule";
pub const SCHEDULE_NAMESPACE: &str = "urn:drillsim:schedule";

fn attribute(e: &BytesStart, name: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.local_name().as_ref() == name.as_bytes())
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

/// One `<ds:Change>` of a schedule annotation; every attribute is needed (`ramp` 0: at once)
/// but the condition's, `whenComponent`, `whenVariable` and one of `whenAbove`, `whenBelow`.
fn change(e: &BytesStart) -> Result<Change, String> {
    let text = |name: &str| {
        attribute(e, name).ok_or_else(|| format!("a schedule's Change without {name}"))
    };
    let number = |name: &str| -> Result<f64, String> {
        let t = text(name)?;
        t.trim()
            .parse()
            .map_err(|_| format!("a schedule's Change: {name}=\"{t}\" is not a number"))
    };
    let when = match attribute(e, "whenComponent") {
        None => None,
        Some(unit) => {
            let (above, threshold) =
                match (attribute(e, "whenAbove"), attribute(e, "whenBelow")) {
                    (Some(_), None) => (true, number("whenAbove")?),
                    (None, Some(_)) => (false, number("whenBelow")?),
                    _ => return Err(
                        "a schedule's Change with whenComponent needs one of whenAbove, whenBelow"
                            .into(),
                    ),
                };
            Some(crate::schedule::Condition {
                unit,
                variable: text("whenVariable")?,
                above,
                threshold,
            })
        }
    };
    Ok(Change {
        at: number("at")?,
        ramp: number("ramp")?,
        unit: text("component")?,
        variable: text("variable")?,
        value: number("value")?,
        when,
    })
}

/// Read `SystemStructure.ssd`. Parameter names of a set bound at the system are
/// `component.parameter` (SSP 1.0 hierarchical names: the layout drillsim wrote before its
/// sets moved to the components); in a set bound at a component, the component's own variable
/// names (with the binding's `prefix`, if any).
pub fn parse(xml: &str) -> Result<Description, Error> {
    parse_text(xml).map_err(Error::ssp)
}

fn parse_text(xml: &str) -> Result<Description, String> {
    let mut reader = Reader::from_str(xml);
    let mut d = Description::default();
    let (mut osp_step, mut oms_step) = (None, None);
    let step = |e: &BytesStart, name: &str| -> Result<Option<f64>, String> {
        let Some(text) = attribute(e, name) else {
            return Ok(None);
        };
        match text.trim().parse::<f64>() {
            Ok(h) if h > 0.0 && h.is_finite() => Ok(Some(h)),
            _ => Err(format!(
                "{}: {name}=\"{text}\" is not a positive step",
                String::from_utf8_lossy(e.name().as_ref())
            )),
        }
    };
    // Where we are: the component being read (None: the system level), the binding's prefix,
    // the parameter being read.
    let (mut component, mut prefix, mut parameter): (Option<String>, String, Option<String>) =
        (None, String::new(), None);
    let mut in_schedule = false;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("SystemStructure.ssd: {e}"))?;
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                match e.local_name().as_ref() {
                    b"Component" => component = None,
                    b"ParameterBinding" => prefix.clear(),
                    b"Parameter" => parameter = None,
                    b"Annotation" => in_schedule = false,
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match e.local_name().as_ref() {
            b"System" if d.name.is_empty() => d.name = attribute(e, "name").unwrap_or_default(),
            b"Component" => {
                let name = attribute(e, "name").ok_or("a Component without a name")?;
                let source = attribute(e, "source")
                    .ok_or_else(|| format!("Component {name} has no source"))?;
                d.components.push((name.clone(), source));
                if !empty {
                    component = Some(name);
                }
            }
            b"ParameterBinding" => {
                if attribute(e, "source").is_some() {
                    return Err("parameter sets in separate .ssv files are not read yet: bind them inline (ssd:ParameterValues)".into());
                }
                prefix = attribute(e, "prefix").unwrap_or_default();
            }
            b"Parameter" => parameter = attribute(e, "name"),
            b"Real" | b"Integer" | b"Boolean" if parameter.is_some() => {
                let name = format!("{prefix}{}", parameter.clone().unwrap_or_default());
                let text = attribute(e, "value").unwrap_or_default();
                let value = match text.as_str() {
                    "true" => 1.0,
                    "false" => 0.0,
                    _ => text
                        .parse()
                        .map_err(|_| format!("parameter {name}: value '{text}' is not a number"))?,
                };
                let (owner, variable) = match &component {
                    Some(c) => (c.clone(), name),
                    None => match name.split_once('.') {
                        Some((c, v)) => (c.to_string(), v.to_string()),
                        None => {
                            return Err(format!(
                                "system parameter '{name}' names no component (expected component.parameter)"
                            ))
                        }
                    },
                };
                d.parameters.push((owner, variable, value));
            }
            b"Connection" => d.connections.push((
                attribute(e, "startElement"),
                attribute(e, "startConnector").ok_or("a Connection without startConnector")?,
                attribute(e, "endElement"),
                attribute(e, "endConnector").ok_or("a Connection without endConnector")?,
            )),
            b"DefaultExperiment" => {
                d.stop_time = attribute(e, "stopTime").and_then(|t| t.parse().ok());
            }
            b"Annotation" => {
                in_schedule =
                    attribute(e, "type").as_deref() == Some(SCHEDULE_ANNOTATION) && !empty;
            }
            b"Change" if in_schedule => d.schedule.push(change(e)?),
            b"FixedStepAlgorithm" => osp_step = osp_step.or(step(e, "baseStepSize")?),
            b"FixedStepMaster" => oms_step = oms_step.or(step(e, "stepSize")?),
            _ => {}
        }
    }
    d.step = osp_step.or(oms_step);
    if d.components.is_empty() {
        return Err("SystemStructure.ssd has no components".into());
    }
    Ok(d)
}

/// A port's motion variable: `<port>_<position|velocity|angle|speed>` (not the interface
/// linearisation's `bit_reference_speed` or `bit_force_d_velocity`).
fn is_motion(connector: &str) -> bool {
    connector
        .split_once('_')
        .is_some_and(|(_, what)| MOTION.iter().any(|q| q.suffix == what))
}

/// The (upper, lower) component indices of every motion connection ([`is_motion`]).
fn motion_links(d: &Description) -> Vec<(usize, usize)> {
    let index = |name: &Option<String>| {
        name.as_ref()
            .and_then(|name| d.components.iter().position(|(c, _)| c == name))
    };
    d.connections
        .iter()
        .filter(|(_, from, _, _)| is_motion(from))
        .filter_map(|(a, _, b, _)| Some((index(a)?, index(b)?)))
        .collect()
}

/// Each component's depth in the chain: one more than that of any component that gives it
/// motion; `None` if motion goes round in a circle.
fn depths(d: &Description) -> Option<Vec<usize>> {
    let n = d.components.len();
    let motion = motion_links(d);
    let mut depth = vec![0usize; n];
    for _ in 0..=n {
        let mut changed = false;
        for &(upper, lower) in &motion {
            if depth[lower] < depth[upper] + 1 {
                depth[lower] = depth[upper] + 1;
                changed = true;
            }
        }
        if !changed {
            return Some(depth);
        }
    }
    None
}

/// Top of the chain first ([`depths`]); ties keep the file's order.
fn chain_order(d: &Description) -> Vec<usize> {
    let depth = depths(d).unwrap_or_else(|| vec![0; d.components.len()]);
    let mut order: Vec<usize> = (0..d.components.len()).collect();
    order.sort_by_key(|&i| (depth[i], i));
    order
}

/// Every structural problem of the system, each naming the component and connector, before
/// anything is loaded: component names unique, connections between known components, each
/// input driven at most once, every component connected, motion flowing one way.
pub fn validate(d: &Description) -> Vec<String> {
    let mut problems = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for (name, _) in &d.components {
        if !seen.insert(name.as_str()) {
            problems.push(format!("two components are named {name}"));
        }
    }
    if d.connections.is_empty() && d.components.len() > 1 {
        problems.push("the system has no connections: its components would run unconnected".into());
    }
    let known = |e: &Option<String>| e.as_ref().is_none_or(|e| seen.contains(e.as_str()));
    let mut driven: std::collections::BTreeMap<(String, String), Vec<String>> = Default::default();
    for (a, from, b, to) in &d.connections {
        let end = |e: &Option<String>, c: &str| match e {
            Some(e) => format!("{e}.{c}"),
            None => format!("the system's {c}"),
        };
        for (element, connector) in [(a, from), (b, to)] {
            if !known(element) {
                problems.push(format!(
                    "the connection {} → {} names the component {}, which the system does not have",
                    end(a, from),
                    end(b, to),
                    end(element, connector)
                ));
            }
        }
        if let Some(b) = b {
            driven
                .entry((b.clone(), to.clone()))
                .or_default()
                .push(end(a, from));
        }
    }
    for ((component, input), sources) in &driven {
        if sources.len() > 1 {
            problems.push(format!(
                "the input {component}.{input} is driven by {} connections ({}): one at most",
                sources.len(),
                sources.join(", ")
            ));
        }
    }
    if d.components.len() > 1 {
        for (name, _) in &d.components {
            let connected = d.connections.iter().any(|(a, _, b, _)| {
                a.as_deref() == Some(name.as_str()) || b.as_deref() == Some(name.as_str())
            });
            if !connected && !d.connections.is_empty() {
                problems.push(format!(
                    "the component {name} is connected to nothing: its outputs would reach no unit (and its indicators would be read from a unit outside the system)"
                ));
            }
        }
    }
    if depths(d).is_none() {
        let names: Vec<String> = motion_links(d)
            .iter()
            .map(|&(u, l)| format!("{} → {}", d.components[u].0, d.components[l].0))
            .collect();
        problems.push(format!(
            "motion goes round in a circle ({}): it must flow down the chain, top drive to bit (docs/PORTS.md §1)",
            names.join(", ")
        ));
    }
    problems
}

/// A loaded SSP, ready to run.
pub struct Loaded {
    pub system: System,
    /// The SSD's system name.
    pub name: String,
    /// Parameter values to set in initialization mode: (component, variable, value).
    pub parameters: Vec<(String, String, f64)>,
    pub stop_time: Option<f64>,
    /// The step the file says it was made for ([`Description::step`]).
    pub step: Option<f64>,
    /// Values set during the run ([`Description::schedule`]).
    pub schedule: Vec<Change>,
}

/// Load an SSP: unpack it ([`archive::unpack`]), check its structure ([`validate`]), load
/// every component's FMU (host platform binary, from inside the archive) under its component
/// name, in this process or its own ([`Isolation`]), and connect as the file says.
pub fn load(path: &Path, isolation: Isolation) -> Result<Loaded, Error> {
    // The description is read and checked from the archive before anything is unpacked.
    let xml = archive::read_text(path, "SystemStructure.ssd")?;
    let d = parse(&xml).map_err(|e| e.in_file(path))?;
    let problems = validate(&d);
    if !problems.is_empty() {
        return Err(Error::ssp(format!(
            "{}: SystemStructure.ssd is refused:\n  {}",
            path.display(),
            problems.join("\n  ")
        ))
        .about(path));
    }
    let unpacked = archive::unpack(path)?;
    let dir = &unpacked.0;
    let order = chain_order(&d);
    let mut slaves: Vec<Box<dyn Slave>> = Vec::with_capacity(order.len());
    for &i in &order {
        let (name, source) = &d.components[i];
        let fmu = archive::inside(dir, source).map_err(|e| {
            Error::ssp(format!("{}: component {name}: source {e}", path.display())).about(path)
        })?;
        slaves.push(
            isolated::load(&fmu, name, isolation)
                .map_err(|e| e.context(format_args!("component {name}")))?,
        );
    }
    let slot = |name: &str| slaves.iter().position(|s| s.name() == name);
    let mut connections = Vec::with_capacity(d.connections.len());
    for (a, from_var, b, to_var) in &d.connections {
        let (Some(a), Some(b)) = (a, b) else {
            eprintln!(
                "drillsim: the system connector {} is not driven by this master; the input keeps its start value",
                if a.is_none() { from_var } else { to_var }
            );
            continue;
        };
        let unknown = |message: String| Error::ssp(message).about(path);
        let (from, to) = (
            slot(a)
                .ok_or_else(|| unknown(format!("a connection starts at unknown element {a}")))?,
            slot(b).ok_or_else(|| unknown(format!("a connection ends at unknown element {b}")))?,
        );
        let real = |s: &dyn Slave, var: &str, causality: &str| {
            s.var(var)
                .filter(|v| v.kind == Kind::Real && v.causality == causality)
                .map(|v| v.value_reference)
                .ok_or_else(|| {
                    Error::connect(format!(
                        "connection {a}.{from_var} → {b}.{to_var}: {}.{var} is not a Real {causality}",
                        s.name()
                    ))
                })
        };
        connections.push(Connection {
            from,
            from_vr: real(&*slaves[from], from_var, "output")?,
            from_var: from_var.clone(),
            to,
            to_vr: real(&*slaves[to], to_var, "input")?,
            to_var: to_var.clone(),
        });
    }
    Ok(Loaded {
        system: System {
            slaves,
            connections,
        },
        name: d.name,
        parameters: d.parameters,
        stop_time: d.stop_time,
        step: d.step,
        schedule: d.schedule,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="x">
  <ssd:System name="drilling">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="case"><ssv:Parameters>
        <ssv:Parameter name="rock.rock_stiffness"><ssv:Real value="2e9"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="rock" source="resources/acme.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding prefix="law."><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="own"><ssv:Parameters>
            <ssv:Parameter name="mu"><ssv:Boolean value="true"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="assembly" source="resources/bha.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="assembly" startConnector="bit_position" endElement="rock" endConnector="bit_position"/>
      <ssd:Connection startElement="rock" startConnector="bit_force" endElement="assembly" endConnector="bit_force"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="4e1"/>
</ssd:SystemStructureDescription>"#;

    #[test]
    fn reads_components_connections_and_both_kinds_of_parameter_set() {
        let d = parse(SSD).expect("parses");
        assert_eq!(d.name, "drilling");
        assert_eq!(
            d.components,
            vec![
                ("rock".to_string(), "resources/acme.fmu".to_string()),
                ("assembly".to_string(), "resources/bha.fmu".to_string())
            ]
        );
        assert_eq!(
            d.parameters,
            vec![
                ("rock".to_string(), "rock_stiffness".to_string(), 2e9),
                ("rock".to_string(), "law.mu".to_string(), 1.0)
            ]
        );
        assert_eq!(d.connections.len(), 2);
        assert_eq!(d.stop_time, Some(40.0));
        assert_eq!(d.step, None, "this file names no step");
    }

    #[test]
    fn the_step_comes_from_the_osp_annotation_else_the_omsimulator_one() {
        let oms = r#"<ssd:Annotations><ssc:Annotation type="org.openmodelica"><oms:Annotations><oms:SimulationInformation><oms:FixedStepMaster description="oms-ma" stepSize="2e-3"/></oms:SimulationInformation></oms:Annotations></ssc:Annotation></ssd:Annotations>
  </ssd:System>"#;
        let osp = r#"<ssd:DefaultExperiment startTime="0" stopTime="4e1"><ssd:Annotations><ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.001"/></osp:Algorithm></ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>"#;
        let with_oms = SSD.replace("  </ssd:System>", oms);
        assert_eq!(parse(&with_oms).expect("parses").step, Some(2e-3));
        let with_both = with_oms.replace(
            r#"<ssd:DefaultExperiment startTime="0" stopTime="4e1"/>"#,
            osp,
        );
        let d = parse(&with_both).expect("parses");
        assert_eq!((d.step, d.stop_time), (Some(1e-3), Some(40.0)));
        let e = parse(&with_both.replace("0.001", "-1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("baseStepSize") && e.contains("-1"), "{e}");
    }

    #[test]
    fn motion_flows_down_so_the_unit_that_gives_the_bit_motion_comes_first() {
        let d = parse(SSD).expect("parses");
        let order: Vec<&str> = chain_order(&d)
            .into_iter()
            .map(|i| d.components[i].0.as_str())
            .collect();
        assert_eq!(order, ["assembly", "rock"]);
    }

    #[test]
    fn a_system_parameter_without_a_component_is_refused_by_name() {
        let bad = SSD.replace("rock.rock_stiffness", "rock_stiffness");
        let e = parse(&bad).unwrap_err().to_string();
        assert!(
            e.contains("rock_stiffness") && e.contains("component"),
            "{e}"
        );
    }
}
