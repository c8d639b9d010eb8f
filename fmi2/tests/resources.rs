//! fmi2Instantiate needs the configuration file, and the GUID covers its content (issue 13,
//! finding 7): no resource location fell back to built-in defaults, and an edited file that
//! changed no variable kept the GUID.

mod common;

use common::{instantiate, resources, Toy, ToyConfig};

#[test]
fn no_location_is_refused_and_an_edited_configuration_no_longer_matches_the_guid() {
    let config = ToyConfig::default();
    let exported = fmi2::describe_config::<Toy>(&config, &[]).expect("describes");
    let guid = exported.guid();
    assert!(instantiate("toy", &guid, None).is_null());
    assert!(instantiate("toy", &guid, Some("")).is_null());

    let (dir, uri) = resources("resources", &config);
    let file = dir.join("toy.json");
    std::fs::remove_file(&file).expect("remove");
    assert!(
        instantiate("toy", &guid, Some(&uri)).is_null(),
        "no toy.json there"
    );
    std::fs::write(
        &file,
        fmi2::resources::config_bytes(&config).expect("bytes"),
    )
    .expect("write");
    let component = instantiate("toy", &guid, Some(&uri));
    assert!(!component.is_null(), "the file as exported");
    // SAFETY: from instantiate, freed once.
    unsafe { fmi2::api::free_instance::<Toy>(component) };

    // The toy's internal step is no variable: editing it changes nothing in the XML…
    let edited = ToyConfig {
        internal_step: 2e-4,
        ..config.clone()
    };
    let described = fmi2::describe_config::<Toy>(&edited, &[]).expect("describes");
    assert_eq!(
        described.to_xml().replace(&described.guid(), ""),
        exported.to_xml().replace(&guid, "")
    );
    // …but the file's content is covered by the GUID, so the FMU refuses it.
    std::fs::write(
        &file,
        fmi2::resources::config_bytes(&edited).expect("bytes"),
    )
    .expect("write");
    assert!(instantiate("toy", &guid, Some(&uri)).is_null());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// The exporter's experiment file sets the description's DefaultExperiment, and the binary
/// describes itself with the same one: instantiated with the GUID of that description it
/// accepts, with the GUID of the built-in experiment it refuses (the file is part of the FMU).
#[test]
fn the_experiment_file_sets_the_default_experiment_the_guid_covers() {
    let config = ToyConfig::default();
    let experiment = fmi2::resources::Experiment {
        start_time: 0.0,
        stop_time: 40.0,
        step_size: 1e-3,
    };
    let built_in = fmi2::describe_config::<Toy>(&config, &[]).expect("describes");
    let exported = fmi2::describe_config_with_experiment::<Toy>(&config, &[], Some(&experiment))
        .expect("describes");
    assert!(
        exported
            .to_xml()
            .contains(r#"<DefaultExperiment startTime="0" stopTime="40" stepSize="1e-3"/>"#),
        "{}",
        exported.to_xml()
    );
    assert_ne!(exported.guid(), built_in.guid());
    let (dir, uri) = resources("experiment", &config);
    std::fs::write(
        dir.join(fmi2::resources::experiment_file_name("toy")),
        serde_json::to_vec(&experiment).expect("serializes"),
    )
    .expect("write");
    let component = instantiate("toy", &exported.guid(), Some(&uri));
    assert!(!component.is_null(), "the description as exported");
    // SAFETY: from instantiate, freed once.
    unsafe { fmi2::api::free_instance::<Toy>(component) };
    assert!(instantiate("toy", &built_in.guid(), Some(&uri)).is_null());
    std::fs::remove_dir_all(&dir).expect("clean up");
}
