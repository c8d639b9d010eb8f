//! What one section of the scenario sets in another unit as it stands: which unit parameter
//! each such key sets (the hole and the mud in the string and the BHA, the string's axial wall
//! friction in the BHA). A unit's own section is its configuration (`section.rs`) and needs no
//! entry here. The parameter itself (unit, range, meaning) is declared once, in the unit's
//! table (`fmi2::Parameter`); the exporter sets it through these entries and the scenario's
//! validation checks it against the unit's declared range, naming the scenario key. What the
//! exporter computes (gear ratio, buoyancy, the link springs) is built in `configs.rs` and
//! checked by the unit itself.

use fmi2::Parameter;

use crate::scenario::Scenario;

/// A scenario key and the unit parameter it sets.
pub struct Key<S> {
    pub scenario: &'static str,
    pub parameter: &'static str,
    pub value: fn(&S) -> f64,
}

const fn key<S>(scenario: &'static str, parameter: &'static str, value: fn(&S) -> f64) -> Key<S> {
    Key {
        scenario,
        parameter,
        value,
    }
}

/// What the scenario sets in the drill string from elsewhere: the hole and the mud. The rest of
/// its parameters are its section's own (`[string]`, the unit's configuration).
#[rustfmt::skip]
pub const DRILLSTRING: [Key<Scenario>; 5] = [
    key("well.hole_radius", "wellbore_radius", |s| s.well.hole_radius),
    key("fluid.density", "mud_density", |s| s.fluid.density),
    key("fluid.viscosity", "rotational_viscosity", |s| s.fluid.viscosity),
    key("fluid.pipe_friction_factor", "friction_factor_inner", |s| s.fluid.pipe_friction_factor),
    key("fluid.annulus_friction_factor", "friction_factor_outer", |s| s.fluid.annulus_friction_factor),
];

/// What the scenario sets in the BHA from elsewhere: the hole, the mud, and the axial wall
/// friction, which is the string's (one wall, one axial pair). The rest of the BHA's
/// parameters are its section's own (`[bha]`, the unit's configuration).
#[rustfmt::skip]
pub const BHA: [Key<Scenario>; 4] = [
    key("well.hole_radius", "wellbore_radius", |s| s.well.hole_radius),
    key("string.friction.axial.static_coefficient", "axial_static_friction", |s| s.string.friction.axial.static_coefficient),
    key("string.friction.axial.kinetic_coefficient", "axial_kinetic_friction", |s| s.string.friction.axial.kinetic_coefficient),
    key("fluid.density", "fluid_density", |s| s.fluid.density),
];

fn parameter<'a, P>(table: &'a [Parameter<P>], name: &str) -> &'a Parameter<P> {
    table.iter().find(|p| p.name == name).unwrap_or_else(|| {
        panic!(
            "no unit parameter {name} (drillsim/src/keys.rs names one the unit does not declare)"
        )
    })
}

/// Set every key's parameter in the unit's configuration `p`.
pub fn apply<S, P>(keys: &[Key<S>], table: &[Parameter<P>], scenario: &S, p: &mut P) {
    for k in keys {
        parameter(table, k.parameter).set(p, (k.value)(scenario));
    }
}

/// Each key's value against its parameter's declared range: the scenario key and one message
/// per key outside, naming the key, the value, the range and the unit parameter.
pub fn check<S, P>(
    unit: &str,
    keys: &[Key<S>],
    table: &[Parameter<P>],
    scenario: &S,
) -> Vec<(&'static str, String)> {
    keys.iter()
        .filter_map(|k| {
            let value = (k.value)(scenario);
            parameter(table, k.parameter)
                .check(value)
                .err()
                .map(|e| (k.scenario, crate::section::keyed(&e, k.scenario, unit)))
        })
        .collect()
}

/// The parameters the keys set, each with the part of the unit it is in (docs/PORTS.md §3).
pub fn parameters() -> Vec<(&'static str, &'static str)> {
    let of = |part, keys: &[Key<Scenario>]| -> Vec<_> {
        keys.iter().map(|k| (part, k.parameter)).collect()
    };
    [of("drillstring", &DRILLSTRING), of("bha", &BHA)].concat()
}

/// Every key of the scenario, for every unit, against the unit's declaration.
pub fn check_all(s: &Scenario) -> Vec<String> {
    let mut problems = check(
        "drillstring",
        &DRILLSTRING,
        &fmu_drillstring::parameters::PARAMETERS,
        s,
    );
    problems.extend(check("bha", &BHA, &fmu_bha::parameters::PARAMETERS, s));
    // A key that sets two parameters (the hole radius: string and BHA) is said once.
    let mut said = std::collections::BTreeSet::new();
    problems
        .into_iter()
        .filter(|(key, _)| said.insert(*key))
        .map(|(_, message)| message)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_names_a_parameter_its_unit_declares() {
        let names = |t: &[&str]| t.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        for (keys, table) in [
            (
                names(&DRILLSTRING.map(|k| k.parameter)),
                names(&fmu_drillstring::parameters::PARAMETERS.map(|p| p.name)),
            ),
            (
                names(&BHA.map(|k| k.parameter)),
                names(&fmu_bha::parameters::PARAMETERS.map(|p| p.name)),
            ),
        ] {
            for k in keys {
                assert!(table.contains(&k), "{k}");
            }
        }
    }

    #[test]
    fn a_key_outside_its_units_range_is_named_with_the_parameter() {
        let mut s = Scenario::parse(include_str!("../../scenarios/septimus-horizontal.toml"))
            .expect("default");
        assert!(check_all(&s).is_empty(), "{:?}", check_all(&s));
        s.fluid.density = -1.0;
        assert_eq!(
            check_all(&s),
            [
                "fluid.density = -1 kg/m3 is outside its physical range [0, inf] (drillstring parameter mud_density)",
            ]
        );
    }
}
