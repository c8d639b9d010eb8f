//! XML and HTML writers. Element order follows fmi2ModelDescription.xsd.

use std::collections::BTreeSet;
use std::io;

use quick_xml::escape::escape;
use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use quantity::{unit, Unit};

use crate::{Causality, Initial, Kind, ModelDescription, Variability};

type W = Writer<Vec<u8>>;

fn flag(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// Shortest text that reads back to the same f64.
fn real(x: f64) -> String {
    crate::Shortest(x).to_string()
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub(crate) fn write(md: &ModelDescription, guid: &str) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a Vec cannot fail; the io::Result is only quick-xml's signature.
    write_document(&mut w, md, guid).expect("writing XML into memory cannot fail");
    String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8")
}

fn write_document(w: &mut W, md: &ModelDescription, guid: &str) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "2.0"))
        .with_attribute(("modelName", md.model_name.as_str()))
        .with_attribute(("guid", guid))
        .with_attribute(("description", md.description.as_str()))
        .with_attribute(("version", md.version.as_str()))
        .with_attribute(("generationTool", md.generation_tool.as_str()))
        .with_attribute(("variableNamingConvention", "structured"))
        .with_attribute(("numberOfEventIndicators", "0"))
        .write_inner_content(|w| {
            let cs = &md.co_simulation;
            w.create_element("CoSimulation")
                .with_attribute(("modelIdentifier", cs.model_identifier.as_str()))
                .with_attribute(("needsExecutionTool", "false"))
                .with_attribute((
                    "canHandleVariableCommunicationStepSize",
                    flag(cs.can_handle_variable_communication_step_size),
                ))
                .with_attribute(("canInterpolateInputs", flag(cs.can_interpolate_inputs)))
                .with_attribute(("maxOutputDerivativeOrder", "0"))
                .with_attribute(("canRunAsynchronuously", "false"))
                .with_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"))
                .with_attribute(("canNotUseMemoryManagementFunctions", "true"))
                .with_attribute(("canGetAndSetFMUstate", flag(cs.can_get_and_set_fmu_state)))
                .with_attribute(("canSerializeFMUstate", flag(cs.can_serialize_fmu_state)))
                .with_attribute((
                    "providesDirectionalDerivative",
                    flag(cs.provides_directional_derivative),
                ))
                .write_empty()?;
            write_units(w, md)?;
            write_types(w, md)?;
            if !md.log_categories.is_empty() {
                w.create_element("LogCategories").write_inner_content(|w| {
                    for (name, description) in &md.log_categories {
                        w.create_element("Category")
                            .with_attribute(("name", name.as_str()))
                            .with_attribute(("description", description.as_str()))
                            .write_empty()?;
                    }
                    Ok(())
                })?;
            }
            if let Some(e) = &md.default_experiment {
                w.create_element("DefaultExperiment")
                    .with_attribute(("startTime", real(e.start_time).as_str()))
                    .with_attribute(("stopTime", real(e.stop_time).as_str()))
                    .with_attribute(("stepSize", real(e.step_size).as_str()))
                    .write_empty()?;
            }
            w.create_element("ModelVariables")
                .write_inner_content(|w| {
                    for i in 0..md.variables.len() {
                        write_variable(w, md, i)?;
                    }
                    Ok(())
                })?;
            write_structure(w, md)
        })?;
    Ok(())
}

fn write_units(w: &mut W, md: &ModelDescription) -> io::Result<()> {
    let used: BTreeSet<&str> = md
        .variables
        .iter()
        .filter_map(|v| match &v.kind {
            Kind::Real { unit: Some(u), .. } => Some(u.as_str()),
            _ => None,
        })
        .collect();
    if used.is_empty() {
        return Ok(());
    }
    w.create_element("UnitDefinitions")
        .write_inner_content(|w| {
            for name in used {
                // validate() refuses unknown units; an unknown one here is written without BaseUnit.
                let Some(b) = unit(name) else {
                    w.create_element("Unit")
                        .with_attribute(("name", name))
                        .write_empty()?;
                    continue;
                };
                w.create_element("Unit")
                    .with_attribute(("name", name))
                    .write_inner_content(|w| {
                        let d = b.dimension;
                        let mut e = w.create_element("BaseUnit");
                        for (key, exp) in [
                            ("kg", d.kg),
                            ("m", d.m),
                            ("s", d.s),
                            ("A", d.a),
                            ("rad", d.rad),
                        ] {
                            if exp != 0 {
                                e = e.with_attribute((key, exp.to_string().as_str()));
                            }
                        }
                        if b.factor != 1.0 {
                            e = e.with_attribute(("factor", real(b.factor).as_str()));
                        }
                        e.write_empty()?;
                        // What an importer may show instead (FMI 2.0 §2.2.2: display value =
                        // factor · value): the field and metric units of this dimension.
                        for shown in display_units(b) {
                            w.create_element("DisplayUnit")
                                .with_attribute(("name", shown.name))
                                .with_attribute(("factor", real(b.factor / shown.factor).as_str()))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// The units of `of`'s dimension but its coherent SI ones (`J` is no display unit of `N.m`)
/// and itself.
fn display_units(of: &Unit) -> impl Iterator<Item = &'static Unit> + '_ {
    quantity::units()
        .iter()
        .filter(move |u| u.dimension == of.dimension && u.factor != 1.0 && u.name != of.name)
}

/// `TypeDefinitions`: one `SimpleType` per enumeration type the variables declare (XSD order:
/// after `UnitDefinitions`, before `LogCategories`).
fn write_types(w: &mut W, md: &ModelDescription) -> io::Result<()> {
    let types = md.enumeration_types();
    if types.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for ty in types {
                let mut e = w
                    .create_element("SimpleType")
                    .with_attribute(("name", ty.name.as_str()));
                if !ty.description.is_empty() {
                    e = e.with_attribute(("description", ty.description.as_str()));
                }
                e.write_inner_content(|w| {
                    w.create_element("Enumeration").write_inner_content(|w| {
                        for item in &ty.items {
                            let mut e = w
                                .create_element("Item")
                                .with_attribute(("name", item.name.as_str()))
                                .with_attribute(("value", item.value.to_string().as_str()));
                            if !item.description.is_empty() {
                                e = e.with_attribute(("description", item.description.as_str()));
                            }
                            e.write_empty()?;
                        }
                        Ok(())
                    })?;
                    Ok(())
                })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_variable(w: &mut W, md: &ModelDescription, i: usize) -> io::Result<()> {
    let v = &md.variables[i];
    let mut e = w
        .create_element("ScalarVariable")
        .with_attribute(("name", v.name.as_str()))
        .with_attribute(("valueReference", i.to_string().as_str()))
        .with_attribute(("description", v.description.as_str()))
        .with_attribute(("causality", causality(v.causality)))
        .with_attribute(("variability", variability(v.variability)));
    if let Some(initial) = v.initial() {
        e = e.with_attribute((
            "initial",
            if initial == Initial::Exact {
                "exact"
            } else {
                "calculated"
            },
        ));
    }
    e.write_inner_content(|w| {
        match &v.kind {
            Kind::Real {
                unit,
                min,
                max,
                start,
            } => {
                let mut t = w.create_element("Real");
                if let Some(u) = unit {
                    t = t.with_attribute(("unit", u.as_str()));
                }
                if let Some(m) = min {
                    t = t.with_attribute(("min", real(*m).as_str()));
                }
                if let Some(m) = max {
                    t = t.with_attribute(("max", real(*m).as_str()));
                }
                if v.has_start() {
                    t = t.with_attribute(("start", real(*start).as_str()));
                }
                t.write_empty()?;
            }
            Kind::Integer { min, max, start } => {
                let mut t = w.create_element("Integer");
                if let Some(m) = min {
                    t = t.with_attribute(("min", m.to_string().as_str()));
                }
                if let Some(m) = max {
                    t = t.with_attribute(("max", m.to_string().as_str()));
                }
                if v.has_start() {
                    t = t.with_attribute(("start", start.to_string().as_str()));
                }
                t.write_empty()?;
            }
            Kind::Boolean { start } => {
                let mut t = w.create_element("Boolean");
                if v.has_start() {
                    t = t.with_attribute(("start", flag(*start)));
                }
                t.write_empty()?;
            }
            Kind::Enumeration {
                declared_type,
                start,
            } => {
                // No min/max: the items are the range.
                let mut t = w
                    .create_element("Enumeration")
                    .with_attribute(("declaredType", declared_type.name.as_str()));
                if v.has_start() {
                    t = t.with_attribute(("start", start.to_string().as_str()));
                }
                t.write_empty()?;
            }
        }
        Ok(())
    })?;
    Ok(())
}

fn index_list(indices: &[usize]) -> String {
    indices
        .iter()
        .map(|i| (i + 1).to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// `Outputs` lists each output with its direct-feedthrough inputs (`dependencies=""` when it
/// depends on the state only). `InitialUnknowns` lists the outputs again (they are
/// `initial="calculated"`) with the knowns they depend on in initialization mode: the same
/// feedthrough inputs plus the parameters (`initial="exact"`, FMI 2.0 §2.2.8). Without the
/// list an importer must assume every output depends on every input, and the connected units
/// form one spurious algebraic loop; a motion output depends on no input. No `Derivatives`:
/// a Co-Simulation FMU exposes no states, and the XSD forbids an empty element.
fn write_structure(w: &mut W, md: &ModelDescription) -> io::Result<()> {
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            if !md.output_dependencies.is_empty() {
                w.create_element("Outputs").write_inner_content(|w| {
                    for (output, inputs) in &md.output_dependencies {
                        w.create_element("Unknown")
                            .with_attribute(("index", (output + 1).to_string().as_str()))
                            .with_attribute(("dependencies", index_list(inputs).as_str()))
                            .write_empty()?;
                    }
                    Ok(())
                })?;
                let parameters: Vec<usize> = (0..md.variables.len())
                    .filter(|&i| md.variables[i].causality == Causality::Parameter)
                    .collect();
                w.create_element("InitialUnknowns")
                    .write_inner_content(|w| {
                        for (output, inputs) in &md.output_dependencies {
                            let mut knowns: Vec<usize> =
                                inputs.iter().chain(&parameters).copied().collect();
                            knowns.sort_unstable();
                            w.create_element("Unknown")
                                .with_attribute(("index", (output + 1).to_string().as_str()))
                                .with_attribute(("dependencies", index_list(&knowns).as_str()))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// A self-contained HTML page: what the unit is, then a table of every variable.
pub(crate) fn documentation(md: &ModelDescription) -> String {
    let mut rows = String::new();
    for (i, v) in md.variables.iter().enumerate() {
        let (ty, unit, start) = match &v.kind {
            Kind::Real { unit, start, .. } => {
                ("Real", unit.clone().unwrap_or_default(), real(*start))
            }
            Kind::Integer { start, .. } => ("Integer", String::new(), start.to_string()),
            Kind::Boolean { start } => ("Boolean", String::new(), flag(*start).to_string()),
            Kind::Enumeration {
                declared_type,
                start,
            } => (
                "Enumeration",
                String::new(),
                match declared_type.item(*start) {
                    Some(item) => format!("{start} ({})", item.name),
                    None => start.to_string(),
                },
            ),
        };
        let start = if v.has_start() { start } else { String::new() };
        rows.push_str(&format!(
            "<tr><td>{i}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{ty}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(v.name.as_str()),
            causality(v.causality),
            variability(v.variability),
            escape(unit.as_str()),
            escape(start.as_str()),
            escape(v.description.as_str()),
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name}</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left}}</style></head><body>\n\
         <h1>{name}</h1>\n<p>{description}</p>\n\
         <p>FMI 2.0 Co-Simulation, model identifier <code>{id}</code>, generated by {tool}. \
         Signs and units follow the project's port contract: axial positions positive downhole, \
         rotation positive clockwise seen from above, port forces positive in compression, port \
         torques positive when they resist rotation.</p>\n\
         <table><tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>type</th>\
         <th>unit</th><th>start</th><th>meaning</th></tr>\n{rows}</table>\n</body></html>\n",
        name = escape(md.model_name.as_str()),
        description = escape(md.description.as_str()),
        id = escape(md.co_simulation.model_identifier.as_str()),
        tool = escape(md.generation_tool.as_str()),
    )
}
