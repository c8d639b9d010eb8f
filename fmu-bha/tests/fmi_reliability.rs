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
    // Both are implicit (issue 26), but what they leave stays explicit: the top connection's
    // lever turned by a tilted top body, the friction on the wall damper's share of the normal
    // force.
    for name in ["top_axial_damping", "wall_damping"] {
        let begin = std::time::Instant::now();
        let message = started::<Unit>(&fmu_bha::Config::default(), |i| {
            fmi2::testing::set_real(i, name, 1e12).expect("in the declared range");
        })
        .err()
        .expect("refused");
        assert!(begin.elapsed().as_secs_f64() < 5.0, "{:?}", begin.elapsed());
        assert!(
            message.contains(&format!("{name} = 1e12 N")) && message.contains("below"),
            "{message}"
        );
    }
    let instance = started::<Unit>(&fmu_bha::Config::default(), |_| {}).expect("default");
    assert!(instance.model.internal_step > 50.0 * fmi2::model::MIN_INTERNAL_STEP);
    // The top connection's torsional damper is taken implicitly (issues 14 and 26) and about
    // the top body's own axis, so even 1e12 leaves the step to what stays explicit.
    let name = "top_torsional_damping";
    let begin = std::time::Instant::now();
    let stiff = started::<Unit>(&fmu_bha::Config::default(), |i| {
        fmi2::testing::set_real(i, name, 1e12).expect("in the declared range");
    })
    .unwrap_or_else(|e| panic!("{name}: an implicit damper does not limit the step: {e}"));
    assert!(begin.elapsed().as_secs_f64() < 5.0, "{:?}", begin.elapsed());
    assert!(
        stiff.model.internal_step >= 0.99 * instance.model.internal_step,
        "{} vs {}",
        stiff.model.internal_step,
        instance.model.internal_step
    );
}
