//! A state read back from bytes (issue 22): the top drive's state holds its parameters and no
//! vector, so a state of another configuration is one this FMU runs as it ran there; no
//! damaged state may panic (a flipped bit made a limit negative, and f64::clamp panicked).

use fmi2::instance::Instance;
use fmi2::testing::{panics_of_mutated_states, restore_and_step_both, serialized, stepped};
use fmi2::Model;
use fmu_topdrive::fmu::{TopDriveConfig, TopDriveFmu as Unit};

/// An instance of `config` turning the string (the fmpy contract tests' inputs), 200 steps in.
fn turning(config: &TopDriveConfig) -> Instance<Unit> {
    stepped(
        config,
        &[
            ("quill_force", -300e3),
            ("quill_torque", 5e3),
            ("speed_setpoint", 5.2),
        ],
        200,
    )
}

#[test]
fn a_state_of_another_configuration_runs_as_it_ran_there() {
    let mut other = TopDriveConfig::default();
    other.params.gearbox.ratio *= 1.5;
    other.params.drive_mode = fmu_topdrive::supply::DriveMode::VariableFrequency;
    let mut there = turning(&other);
    let mut here = turning(&TopDriveConfig::default());
    restore_and_step_both(&mut there, &mut here, 10);
    let speed = |i: &Instance<Unit>| i.model.unit.outputs().quill_speed.to_bits();
    assert_eq!(speed(&here), speed(&there));
}

#[test]
fn no_state_with_a_bit_flipped_panics() {
    let mut a = turning(&TopDriveConfig::default());
    let state = serialized(&mut a);
    let h = Unit::INFO.default_step;
    // Every bit of its 750 bytes.
    let panics = panics_of_mutated_states(&mut a, &state, 8 * state.len(), 22, 5, h);
    assert!(panics.is_empty(), "{panics:?}");
}
