//! A state read back from bytes must fit this configuration (issue 22): one of the unit
//! exported for another scenario, under this FMU's header, was accepted, stepped, and then
//! panicked when a per-body output was read. No damaged state may panic either (a contact
//! point's range or a probe's body flipped did).

use fmi2::instance::Instance;
use fmi2::testing::{
    panics_of_mutated_states, restore_and_step_both, serialized, set_real, started, stepped,
    under_header_of,
};
use fmi2::Model;
use fmu_bha::Config;

type Unit = fmu_bha::Bha;

/// An instance of `config` drilling (the fmpy contract tests' inputs), 200 steps in.
fn drilling(config: &Config) -> Instance<Unit> {
    stepped(
        config,
        &[
            ("top_speed", 5.2),
            ("bit_force", 50e3),
            ("bit_torque", 1e3),
            ("mud_flow_rate", 0.022),
        ],
        200,
    )
}

#[test]
fn a_state_of_another_bha_is_refused_naming_the_bodies() {
    let here = Config::default();
    let mut finer = here.clone();
    finer.components[2].bodies += 10;
    let mut a = drilling(&here);
    let forged = under_header_of(&serialized(&mut drilling(&finer)), &a);
    let n = here.body_count();
    let fail = a.deserialize_state(&forged, 0).unwrap_err();
    assert!(
        fail.message.contains(&format!(
            "does not fit this FMU's configuration: the state holds {} bodies, this configuration {n}",
            n + 10
        )),
        "{}",
        fail.message
    );
    let t = a.time;
    a.do_step(t, Unit::INFO.default_step).expect("steps on");
}

#[test]
fn a_state_with_another_bend_fits_the_same_configuration() {
    // The bend (a parameter) adds a contact point at the kink: a state of the same FMU with
    // the bend set is a state of this configuration.
    let mut bent = drilling_with_bend();
    let state = serialized(&mut bent);
    let mut straight = drilling(&Config::default());
    let points = |m: &Unit| {
        serde_json::to_value(m).expect("plain data")["assembly"]["contacts"]
            .as_array()
            .map_or(0, Vec::len)
    };
    assert_eq!(points(&bent.model), points(&straight.model) + 1);
    let handle = straight.deserialize_state(&state, 0).expect("fits");
    straight.set_state(handle).expect("restores");
    let (t, h) = (straight.time, Unit::INFO.default_step);
    straight.do_step(t, h).expect("steps");
    bent.do_step(t, h).expect("steps");
    assert_eq!(
        straight.model.outputs.bit_speed.to_bits(),
        bent.model.outputs.bit_speed.to_bits()
    );
}

fn drilling_with_bend() -> Instance<Unit> {
    let mut i = started::<Unit>(&Config::default(), |i| {
        set_real(i, "bend_angle", 0.02).expect("a parameter");
        set_real(i, "bend_position", 1.5).expect("a parameter");
        set_real(i, "top_speed", 5.2).expect("an input");
    })
    .expect("valid");
    let h = Unit::INFO.default_step;
    for k in 0..20 {
        i.do_step(k as f64 * h, h).expect("steps");
    }
    i
}

#[test]
fn no_state_with_a_bit_flipped_panics() {
    let mut a = drilling(&Config::default());
    let state = serialized(&mut a);
    let h = Unit::INFO.default_step;
    let panics = panics_of_mutated_states(&mut a, &state, 4000, 22, 5, h);
    assert!(panics.is_empty(), "{panics:?}");
}

#[test]
fn a_restored_state_runs_on_bit_for_bit() {
    // The loads of the last evaluation are state (the next half-kick starts from them); only
    // the spin dampers' factorisation is rebuilt.
    let mut there = drilling(&Config::default());
    let mut here = drilling(&Config::default());
    for _ in 0..7 {
        here.do_step(here.time, Unit::INFO.default_step)
            .expect("steps");
    }
    restore_and_step_both(&mut there, &mut here, 300);
    assert_eq!(
        serde_json::to_string(&there.model).expect("plain data"),
        serde_json::to_string(&here.model).expect("plain data")
    );
}
