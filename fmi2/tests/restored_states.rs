//! A state read back from bytes is checked against the instance before it is kept (issue 22):
//! the header's GUID is only the importer's word.

mod common;

use common::{started, ToyConfig};

/// The toy's state after a step, with `edit` applied to the instance first, as bytes.
fn state_with(edit: impl FnOnce(&mut fmi2::instance::Instance<common::Toy>)) -> Vec<u8> {
    let mut a = started(&ToyConfig::default());
    a.do_step(0.0, 1e-3).expect("steps");
    edit(&mut a);
    let handle = a.get_state(0).expect("state");
    a.serialize_state(handle).expect("bytes")
}

#[test]
fn a_state_needing_an_internal_step_below_the_floor_or_at_no_time_is_refused() {
    let mut b = started(&ToyConfig::default());
    let tiny = state_with(|a| a.model.internal_step = 1e-9);
    let fail = b.deserialize_state(&tiny, 0).unwrap_err();
    assert!(
        fail.message
            .contains("internal step of 1e-9 s, below the 1e-6 s"),
        "{}",
        fail.message
    );
    let lost = state_with(|a| a.time = f64::NAN);
    let fail = b.deserialize_state(&lost, 0).unwrap_err();
    assert!(
        fail.message.contains("state's time is NaN"),
        "{}",
        fail.message
    );
    let fine = state_with(|_| {});
    let handle = b.deserialize_state(&fine, 0).expect("a state as made");
    b.set_state(handle).expect("restores");
    assert_eq!(b.time, 1e-3);
}

#[test]
fn no_mutated_toy_state_panics() {
    let mut a = started(&ToyConfig::default());
    let state = state_with(|_| {});
    let panics = fmi2::testing::panics_of_mutated_states(&mut a, &state, 2000, 1, 5, 1e-3);
    assert!(panics.is_empty(), "{panics:?}");
}
