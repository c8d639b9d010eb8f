//! The drillstring unit through the fmi2 layer's calls (issue 13: a bounded doStep, ...).

use fmi2::status::Status;
use fmi2::testing::started;

type Unit = fmu_drillstring::DrillStringUnit;

#[test]
fn a_huge_step_is_discarded_at_once_with_the_bound_named() {
    let mut instance = started::<Unit>(&fmu_drillstring::Config::default(), |_| {})
        .expect("default configuration");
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
fn a_stick_damper_far_beyond_critical_is_refused_at_exit_initialization_by_name() {
    // Before: accepted, and every 1e-4 s step then took 0.45 s (a 4.4e-9 s internal step).
    let message = started::<Unit>(&fmu_drillstring::Config::default(), |i| {
        fmi2::testing::set_real(i, "stick_damping", 1e12).expect("in the declared range");
    })
    .err()
    .expect("refused");
    assert!(
        message.contains("stick_damping = 1e12 N.s/m") && message.contains("below"),
        "{message}"
    );
    assert!(!message.contains("stick_stiffness ="), "{message}");
    // The default's step stays far above the floor.
    let instance = started::<Unit>(&fmu_drillstring::Config::default(), |_| {}).expect("default");
    assert!(instance.model.string.internal_step() > 100.0 * fmi2::model::MIN_INTERNAL_STEP);
}

#[test]
fn a_state_read_back_into_another_instance_continues_bitwise_with_and_without_the_agitator() {
    // The agitator's segment is a per-segment flag in the state, not an Option compared in the
    // step (valgrind flagged that comparison after fmi2DeSerializeFMUstate: tests/python/
    // test_platforms.py runs the restored instance under valgrind).
    for enabled in [false, true] {
        let mut config = fmu_drillstring::Config::default();
        config.agitator.enabled = enabled;
        let drive = |i: &mut fmi2::instance::Instance<Unit>| {
            fmi2::testing::set_real(i, "top_speed", 5.2).expect("input");
            fmi2::testing::set_real(i, "mud_flow_rate", 0.022).expect("input");
        };
        let mut a = started::<Unit>(&config, drive).expect("valid");
        let mut b = started::<Unit>(&config, drive).expect("valid");
        let h = 1e-4;
        for k in 0..50 {
            a.do_step(k as f64 * h, h).expect("steps");
        }
        let state = a.get_state(0).expect("state");
        let bytes = a.serialize_state(state).expect("bytes");
        let restored = b.deserialize_state(&bytes, 0).expect("reads back");
        b.set_state(restored).expect("restores");
        let tool = a.model.string.layout.agitator_segment;
        assert_eq!(b.model.string.layout.agitator_segment, tool);
        for (i, s) in b.model.string.layout.segments.iter().enumerate() {
            assert_eq!(s.agitator, tool == Some(i), "segment {i}");
        }
        for k in 50..100 {
            a.do_step(k as f64 * h, h).expect("steps");
            b.do_step(k as f64 * h, h).expect("steps");
        }
        let (oa, ob) = (&a.model.string.outputs, &b.model.string.outputs);
        assert_eq!(oa.agitator_force.to_bits(), ob.agitator_force.to_bits());
        assert_eq!(oa.top_force.to_bits(), ob.top_force.to_bits());
        assert!(oa
            .tension
            .iter()
            .zip(&ob.tension)
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_eq!(enabled, oa.agitator_force != 0.0, "{}", oa.agitator_force);
    }
}

/// Nothing but physics in fmi2DoStep (issue 26): a master's steps and its reads of every
/// output allocate nothing.
#[test]
fn a_masters_steps_and_reads_allocate_nothing_in_the_string() {
    let inputs = [
        ("top_speed", 5.2),
        ("top_velocity", -1e-3),
        ("mud_flow_rate", 0.022),
        ("bottom_force", -5e4),
        ("bottom_torque", 1e3),
    ];
    let mut config = fmu_drillstring::Config::default();
    config.agitator.enabled = true;
    let mut instance = started::<Unit>(&config, |_| {}).expect("default");
    let h = 1e-3;
    let mut master = fmi2::testing::MasterLoop::new(&instance, &inputs);
    master.steps(&mut instance, 0.0, h, 20);
    let allocations =
        allocation_counter::measure(|| master.steps(&mut instance, 20.0 * h, h, 500)).count_total;
    assert_eq!(allocations, 0, "500 steps and reads of the string");
}
