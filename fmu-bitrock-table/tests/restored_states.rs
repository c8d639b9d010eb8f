//! A state read back from bytes (issue 22): the table unit's state holds its parameters and its
//! table, so a state of another configuration is one this FMU runs as it ran there; no damaged
//! state may panic (a state whose table lengths or axes were damaged is refused).

use fmi2::instance::Instance;
use fmi2::testing::{panics_of_mutated_states, restore_and_step_both, serialized, stepped};
use fmi2::Model;

type Unit = fmu_bitrock_table::BitRockTable;
type Config = fmu_bitrock_table::TableParams;

/// An instance of `config` drilling (the fmpy contract tests' inputs), 200 steps in.
fn drilling(config: &Config) -> Instance<Unit> {
    stepped(
        config,
        &[
            ("bit_position", 2e-5),
            ("bit_velocity", 5e-3),
            ("bit_speed", 18.9),
        ],
        200,
    )
}

#[test]
fn a_state_of_another_configuration_runs_as_it_ran_there() {
    // Another table (a bit half as aggressive) on another rock.
    let mut other = Config {
        rock_stiffness: 2.0 * Config::default().rock_stiffness,
        ..Config::default()
    };
    for row in &mut other.performance.rop {
        row.iter_mut().for_each(|r| *r *= 0.5);
    }
    other.performance.wob.push(300e3);
    other.performance.rop.push(vec![0.0, 0.02, 0.03, 0.04]);
    other.performance.tob.push(vec![0.0, 9e3, 8e3, 7e3]);
    let mut there = drilling(&other);
    let mut here = drilling(&Config::default());
    restore_and_step_both(&mut there, &mut here, 10);
    assert_eq!(
        here.model.forces.wob.to_bits(),
        there.model.forces.wob.to_bits()
    );
    assert_eq!(here.model.params, other);
}

#[test]
fn no_state_with_a_bit_flipped_panics() {
    let mut a = drilling(&Config::default());
    let state = serialized(&mut a);
    let h = Unit::INFO.default_step;
    let panics = panics_of_mutated_states(&mut a, &state, 8000, 22, 5, h);
    assert!(panics.is_empty(), "{panics:?}");
}
