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
    // The implicit chain takes the top connection's lever along the hole axis (issue 26): what
    // a tilted top body turns it by stays explicit.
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
    // The top connection's torsional damper is taken implicitly (issues 14 and 26) and acts
    // about the top body's own axis, so even 1e12 N.m.s/rad leaves the step to the contacts
    // instead of refusing it.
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
