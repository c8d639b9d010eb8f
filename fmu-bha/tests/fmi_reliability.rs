//! The bha unit through the fmi2 layer's calls (issue 13: a bounded doStep, ...).

use fmi2::status::Status;
use fmi2::testing::started;

type Unit = fmu_bha::Bha;

#[test]
fn a_huge_step_is_discarded_at_once_with_the_bound_named() {
    let mut instance =
        started::<Unit>(&fmu_bha::Config::default(), |_| {}).expect("default configuration");
    let begin = std::time::Instant::now();
    let fail = instance.do_step(0.0, 1e9).unwrap_err();
    assert!(begin.elapsed().as_secs_f64() < 1.0, "{:?}", begin.elapsed());
    assert_eq!(fail.status, Status::Discard, "{}", fail.message);
    assert!(
        fail.message.contains("1e9 s") && fail.message.contains("internal steps of"),
        "{}",
        fail.message
    );
}

#[test]
fn stiff_dampers_are_refused_at_exit_initialization_by_name_in_bounded_time() {
    // Before: fmi2ExitInitializationMode did not return within 120 s (the start's settling at
    // a 1e-10 to 4e-13 s internal step).
    for name in ["wall_damping", "top_axial_damping"] {
        let begin = std::time::Instant::now();
        let message = started::<Unit>(&fmu_bha::Config::default(), |i| {
            fmi2::testing::set_real(i, name, 1e12).expect("in the declared range");
        })
        .err()
        .expect("refused");
        assert!(
            begin.elapsed().as_secs_f64() < 5.0,
            "{name}: {:?}",
            begin.elapsed()
        );
        assert!(
            message.contains(&format!("{name} = 1e12 N")) && message.contains("below"),
            "{name}: {message}"
        );
    }
    let instance = started::<Unit>(&fmu_bha::Config::default(), |_| {}).expect("default");
    assert!(instance.model.internal_step > 50.0 * fmi2::model::MIN_INTERNAL_STEP);
    // The top torsional damper is taken implicitly (issue 14), so even 1e12 N.m.s/rad leaves
    // the step to the joints instead of refusing it.
    let begin = std::time::Instant::now();
    let stiff = started::<Unit>(&fmu_bha::Config::default(), |i| {
        fmi2::testing::set_real(i, "top_torsional_damping", 1e12).expect("in the declared range");
    })
    .expect("an implicit damper does not limit the step");
    assert!(begin.elapsed().as_secs_f64() < 5.0, "{:?}", begin.elapsed());
    assert!(
        stiff.model.internal_step >= 0.99 * instance.model.internal_step,
        "{} vs {}",
        stiff.model.internal_step,
        instance.model.internal_step
    );
}

#[test]
fn the_declared_minima_of_radius_and_wall_stiffness_are_what_initialization_accepts() {
    // Before: declared min="0", and 0 was then refused at fmi2ExitInitializationMode.
    let instance = fmi2::instance::Instance::<Unit>::from_config(
        fmi2::testing::quiet_logger(),
        &fmu_bha::Config::default(),
        &[],
    )
    .expect("default");
    for (name, min) in [
        ("wellbore_radius", fmu_bha::config::MIN_WELLBORE_RADIUS),
        ("wall_stiffness", fmu_bha::config::MIN_WALL_STIFFNESS),
    ] {
        let declared = instance
            .variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| match &v.value {
                fmi2::Value::Real { min, .. } => *min,
                _ => None,
            })
            .expect("declared");
        assert_eq!(declared, Some(min), "{name}");
        assert!(min > 0.0);
        let mut refused = fmi2::instance::Instance::<Unit>::from_config(
            fmi2::testing::quiet_logger(),
            &fmu_bha::Config::default(),
            &[],
        )
        .expect("default");
        let message = fmi2::testing::set_real(&mut refused, name, 0.0).unwrap_err();
        assert!(message.contains("outside its range"), "{message}");
    }
    // At the minimum the configuration check agrees (the wall: the radius must also fit the
    // components, so it is checked on a configuration alone).
    let mut c = fmu_bha::Config::default();
    c.wall.stiffness = fmu_bha::config::MIN_WALL_STIFFNESS;
    c.validate().expect("the declared minimum is accepted");
    c.wall.stiffness = 0.5 * fmu_bha::config::MIN_WALL_STIFFNESS;
    assert!(c.validate().is_err());
    let c = fmu_bha::Config {
        wellbore_radius: 0.5 * fmu_bha::config::MIN_WELLBORE_RADIUS,
        ..Default::default()
    };
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("wellbore_radius = 5e-3 m is outside its physical range [0.01, inf]"),
        "{e}"
    );
}
