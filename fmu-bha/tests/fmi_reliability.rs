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

/// Nothing but physics in fmi2DoStep (issue 26: text was formatted and a backtrace captured
/// during the run): a master's steps with the bit loads' linearisation set, its reads of every
/// output, allocate nothing.
#[test]
fn a_masters_steps_and_reads_allocate_nothing_in_the_bha() {
    let inputs = [
        ("top_speed", 5.2),
        ("mud_flow_rate", 0.022),
        ("bit_force", 5e4),
        ("bit_torque", 1e3),
        ("bit_force_d_position", 1.16e9),
        ("bit_force_d_velocity", 1.5e5),
        ("bit_torque_d_speed", -10.0),
    ];
    let mut instance = started::<Unit>(&fmu_bha::Config::default(), |_| {}).expect("default");
    // The bit's reference where it is: the linearised rock holds it at 5e4 N.
    let at = instance.model.outputs.bit_position;
    let inputs: Vec<(&str, f64)> = inputs
        .into_iter()
        .chain([("bit_reference_position", at)])
        .collect();
    let h = 1e-3;
    let mut master = fmi2::testing::MasterLoop::new(&instance, &inputs);
    master.steps(&mut instance, 0.0, h, 20);
    let allocations =
        allocation_counter::measure(|| master.steps(&mut instance, 20.0 * h, h, 500)).count_total;
    assert_eq!(allocations, 0, "500 steps and reads of the BHA");
}

/// The rock resists the bit's turning and never drives it (docs/PORTS.md §6.1): an expansion
/// whose falling slope would carry the torque past 0 within the step stops at 0. The bit's
/// reference speed 10 or 1000 rad/s below its own, with T_ω = −500 N·m·s/rad on a held 1 kN·m,
/// puts the expansion at −4 kN·m or −0.5 MN·m on the 0.29 kg·m² bit; stopped at 0, the two
/// steps are the same one.
#[test]
fn the_bit_torque_stops_at_zero_rather_than_pass_its_sign() {
    let bit_speed_after = |reference_below: f64| {
        let mut instance = started::<Unit>(&fmu_bha::Config::default(), |_| {}).expect("default");
        let (at, speed) = (
            instance.model.outputs.bit_position,
            instance.model.outputs.bit_speed,
        );
        for (name, value) in [
            ("top_speed", 5.0),
            ("bit_force", 5e4),
            ("bit_torque", 1e3),
            ("bit_force_d_position", 1.16e9),
            ("bit_torque_d_speed", -500.0),
            ("bit_reference_position", at),
            ("bit_reference_speed", speed - reference_below),
        ] {
            fmi2::testing::set_real(&mut instance, name, value).expect("an input");
        }
        instance.do_step(0.0, 1e-2).expect("a step");
        instance.model.outputs.bit_speed
    };
    let (near, far) = (bit_speed_after(10.0), bit_speed_after(1000.0));
    assert!(
        near.is_finite() && (near - far).abs() < 1e-9 * (1.0 + far.abs()),
        "{near} rad/s against {far} rad/s"
    );
}
