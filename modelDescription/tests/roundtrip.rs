//! The written XML read back by an independent FMI 2.0 parser (fmi-schema).

use std::str::FromStr;

use fmi_schema::fmi2::Fmi2ModelDescription;
use model_description::*;

fn sample() -> ModelDescription {
    let real = |name: &str, causality, variability, unit: &str, start| ScalarVariable {
        name: name.into(),
        description: format!("the {name}"),
        causality,
        variability,
        kind: Kind::Real {
            unit: Some(unit.into()),
            min: None,
            max: None,
            start,
        },
    };
    ModelDescription {
        model_name: "sample".into(),
        description: "a test unit".into(),
        generation_tool: "drillsim test".into(),
        version: "0.1.0".into(),
        co_simulation: CoSimulation {
            model_identifier: "sample".into(),
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
            can_interpolate_inputs: false,
        },
        log_categories: vec![
            ("logStatusError".into(), "errors".into()),
            ("logAll".into(), "everything".into()),
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: 0.0,
            stop_time: 2.0,
            step_size: 1e-4,
        }),
        variables: vec![
            real(
                "stiffness",
                Causality::Parameter,
                Variability::Fixed,
                "N/m",
                1.16e9,
            ),
            real(
                "bit_position",
                Causality::Input,
                Variability::Continuous,
                "m",
                0.0,
            ),
            real(
                "bit_force",
                Causality::Output,
                Variability::Continuous,
                "N",
                0.0,
            ),
            real(
                "hole_depth",
                Causality::Output,
                Variability::Continuous,
                "m",
                0.0,
            ),
            ScalarVariable {
                name: "mode".into(),
                description: "a switch".into(),
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                kind: Kind::Integer {
                    min: Some(0),
                    max: Some(2),
                    start: 1,
                },
            },
        ],
        output_dependencies: vec![(2, vec![1]), (3, vec![])],
        resource_content: b"{}".to_vec(),
    }
}

#[test]
fn fmi_schema_reads_what_we_write() {
    let md = sample();
    md.validate().unwrap();
    let xml = md.to_xml();
    let parsed = Fmi2ModelDescription::from_str(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
    assert_eq!(parsed.fmi_version, "2.0");
    assert_eq!(parsed.guid, md.guid());
    assert_eq!(parsed.num_variables(), 5);
    let force = parsed.model_variable_by_name("bit_force").unwrap();
    assert_eq!(force.value_reference, 2);
    let outputs = &parsed.model_structure.outputs.unknowns;
    assert_eq!(outputs.len(), 2);
    assert_eq!(parsed.model_structure.initial_unknowns.unknowns.len(), 2);
    let units = parsed.unit_definitions.unwrap();
    let names: Vec<_> = units.units.iter().map(|u| u.name.as_str()).collect();
    assert_eq!(names, ["N", "N/m", "m"]);
    // Field units an importer can show: 1 klbf = 4448.2216152605 N, 1 ft = 0.3048 m (exact).
    let display = |unit: &str, shown: &str| {
        let u = units.units.iter().find(|u| u.name == unit).unwrap();
        u.display_unit
            .iter()
            .find(|d| d.name == shown)
            .and_then(|d| d.factor)
    };
    let klbf = display("N", "klbf").unwrap();
    assert!((klbf * 4_448.221_615_260_5 - 1.0).abs() < 1e-14, "{klbf}");
    assert!((display("m", "ft").unwrap() * 0.3048 - 1.0).abs() < 1e-15);
    assert!(
        display("m", "klbf").is_none(),
        "only units of the variable's dimension"
    );
    assert_eq!(parsed.default_experiment.unwrap().step_size, Some(1e-4));
}

#[test]
fn empty_dependencies_are_written_and_derivatives_are_not() {
    let xml = sample().to_xml();
    assert!(
        xml.contains(r#"<Unknown index="4" dependencies=""/>"#),
        "{xml}"
    );
    assert!(
        xml.contains(r#"<Unknown index="3" dependencies="2"/>"#),
        "{xml}"
    );
    assert!(!xml.contains("Derivatives"));
    // XSD order of the top-level elements.
    let order = [
        "<CoSimulation",
        "<UnitDefinitions",
        "<LogCategories",
        "<DefaultExperiment",
        "<ModelVariables",
        "<ModelStructure",
    ];
    let positions: Vec<_> = order.iter().map(|tag| xml.find(tag).unwrap()).collect();
    assert!(positions.windows(2).all(|p| p[0] < p[1]), "{positions:?}");
    // Outputs carry no start, parameters and inputs do.
    assert!(xml.contains(r#"start="1.16e9""#));
    let after_force = &xml[xml.find(r#"name="bit_force""#).unwrap()..];
    assert!(
        after_force.contains("initial=\"calculated\">\n      <Real unit=\"N\"/>"),
        "{xml}"
    );
}

#[test]
fn guid_follows_the_content() {
    let a = sample();
    let mut b = sample();
    assert_eq!(a.guid(), b.guid());
    b.variables[0].kind = Kind::Real {
        unit: Some("N/m".into()),
        min: None,
        max: None,
        start: 1.0e9,
    };
    assert_ne!(a.guid(), b.guid());
    // The resource file the binary reads is content too, though the XML does not show it.
    let mut c = sample();
    c.resource_content = br#"{"length": 4345.0}"#.to_vec();
    assert_eq!(
        a.to_xml().replace(&a.guid(), ""),
        c.to_xml().replace(&c.guid(), "")
    );
    assert_ne!(a.guid(), c.guid());
}

#[test]
fn invalid_tables_are_refused_by_name() {
    let mut md = sample();
    md.variables[3].name = "bit_force".into();
    assert_eq!(
        md.validate(),
        Err(DescriptionError::DuplicateName("bit_force".into()))
    );

    let mut md = sample();
    md.variables[1].kind = Kind::Real {
        unit: Some("furlong".into()),
        min: None,
        max: None,
        start: 0.0,
    };
    let e = md.validate().unwrap_err().to_string();
    assert!(e.contains("bit_position") && e.contains("furlong"), "{e}");

    let mut md = sample();
    md.variables[0].variability = Variability::Continuous;
    assert!(matches!(
        md.validate(),
        Err(DescriptionError::IllegalCombination { .. })
    ));

    let mut md = sample();
    md.output_dependencies = vec![(2, vec![0])];
    assert!(matches!(
        md.validate(),
        Err(DescriptionError::BadDependency { .. })
    ));

    let mut md = sample();
    md.variables[0].kind = Kind::Real {
        unit: Some("N/m".into()),
        min: Some(0.0),
        max: None,
        start: -1.0,
    };
    assert!(matches!(
        md.validate(),
        Err(DescriptionError::BadStart { .. })
    ));
}

#[test]
fn documentation_lists_every_variable_with_unit() {
    let html = sample().documentation_html();
    for name in [
        "stiffness",
        "bit_position",
        "bit_force",
        "hole_depth",
        "mode",
    ] {
        assert!(html.contains(&format!("<code>{name}</code>")), "{name}");
    }
    assert!(html.contains("<td>N/m</td>"));
}

fn with_enumeration() -> ModelDescription {
    let mut md = sample();
    let gear = EnumerationType {
        name: "Gear".into(),
        description: "Gearbox range".into(),
        items: vec![
            EnumerationItem {
                name: "low".into(),
                value: 1,
                description: "for torque".into(),
            },
            EnumerationItem {
                name: "high".into(),
                value: 4,
                description: "for speed".into(),
            },
        ],
    };
    for (name, causality, variability) in [
        ("gear", Causality::Parameter, Variability::Fixed),
        ("engaged", Causality::Output, Variability::Discrete),
    ] {
        md.variables.push(ScalarVariable {
            name: name.into(),
            description: format!("the {name}"),
            causality,
            variability,
            kind: Kind::Enumeration {
                declared_type: gear.clone(),
                start: 4,
            },
        });
    }
    md
}

#[test]
fn fmi_schema_reads_the_enumeration_types() {
    let md = with_enumeration();
    md.validate().unwrap();
    let xml = md.to_xml();
    let parsed = Fmi2ModelDescription::from_str(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
    let types = parsed.type_definitions.as_ref().expect("TypeDefinitions");
    assert_eq!(types.types.len(), 1, "one SimpleType for two variables");
    assert_eq!(types.types[0].name, "Gear");
    let gear = parsed.model_variable_by_name("gear").unwrap();
    assert!(matches!(
        gear.elem,
        fmi_schema::fmi2::ScalarVariableElement::Enumeration
    ));
    assert!(
        xml.contains(r#"<Enumeration declaredType="Gear" start="4"/>"#),
        "{xml}"
    );
    assert!(
        xml.contains(r#"<Item name="high" value="4" description="for speed"/>"#),
        "{xml}"
    );
}

#[test]
fn bad_enumerations_are_refused_by_name() {
    let mut md = with_enumeration();
    md.variables[5].kind = Kind::Enumeration {
        declared_type: match &md.variables[5].kind {
            Kind::Enumeration { declared_type, .. } => declared_type.clone(),
            _ => unreachable!(),
        },
        start: 2,
    };
    assert_eq!(
        md.validate().unwrap_err().to_string(),
        "variable 'gear': start value 2 is not an item of Gear (1 (low), 4 (high))"
    );
    let mut md = with_enumeration();
    if let Kind::Enumeration { declared_type, .. } = &mut md.variables[6].kind {
        declared_type.items[1].value = 1;
    }
    let e = md.validate().unwrap_err().to_string();
    assert!(
        e.contains("Gear") && e.contains("value 1 is given twice"),
        "{e}"
    );
    let mut md = with_enumeration();
    if let Kind::Enumeration { declared_type, .. } = &mut md.variables[6].kind {
        declared_type.description = "other".into();
    }
    let e = md.validate().unwrap_err().to_string();
    assert!(e.contains("defined twice"), "{e}");
}
