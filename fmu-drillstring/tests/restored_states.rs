//! A state read back from bytes must fit this configuration (issue 22): one of the unit
//! exported for another scenario, under this FMU's header, was accepted, stepped, and then
//! panicked when a per-segment output was read. No damaged state may panic either.

use fmi2::instance::Instance;
use fmi2::testing::{panics_of_mutated_states, serialized, stepped, under_header_of};
use fmi2::Model;
use fmu_drillstring::Config;

type Unit = fmu_drillstring::DrillStringUnit;

/// An instance of `config` drilling (the fmpy contract tests' inputs), 200 steps in.
fn drilling(config: &Config) -> Instance<Unit> {
    stepped(
        config,
        &[
            ("top_velocity", -0.1),
            ("top_speed", 5.2),
            ("bottom_force", -50e3),
            ("mud_flow_rate", 0.022),
        ],
        200,
    )
}

#[test]
fn a_state_of_another_string_is_refused_naming_the_segments() {
    let here = Config::default();
    let mut longer = here.clone();
    longer.sections[1].segments += 15;
    let mut a = drilling(&here);
    let forged = under_header_of(&serialized(&mut drilling(&longer)), &a);
    let n = here.segment_count();
    let fail = a.deserialize_state(&forged, 0).unwrap_err();
    assert!(
        fail.message.contains(&format!(
            "does not fit this FMU's configuration: the state holds {} segments, this configuration {n}",
            n + 15
        )),
        "{}",
        fail.message
    );
    // The same count in other sections: named by section.
    let mut shifted = here.clone();
    shifted.sections[1].segments += 1;
    shifted.sections[2].segments -= 1;
    let forged = under_header_of(&serialized(&mut drilling(&shifted)), &a);
    let fail = a.deserialize_state(&forged, 0).unwrap_err();
    assert!(
        fail.message.contains("the state's section 2")
            && fail
                .message
                .contains(&format!("has {} segments", here.sections[1].segments + 1)),
        "{}",
        fail.message
    );
    // The instance is as it was.
    let t = a.time;
    a.do_step(t, Unit::INFO.default_step).expect("steps on");
}

#[test]
fn no_state_with_a_bit_flipped_panics() {
    let mut a = drilling(&Config::default());
    let state = serialized(&mut a);
    let h = Unit::INFO.default_step;
    let panics = panics_of_mutated_states(&mut a, &state, 4000, 22, 5, h);
    assert!(panics.is_empty(), "{panics:?}");
}
