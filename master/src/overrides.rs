//! The overrides, their one job: start values set by name before the ports are settled.
//! `--set unit.variable=value` is one: a Real, a whole-numbered Integer or a Boolean 0/1, of an
//! input or a parameter, set once in initialization mode (after `fmi2EnterInitializationMode`,
//! before the ports are iterated to rest), never during the run; anything else is refused
//! naming the unit and the variable.

use crate::error::Error;
use crate::slave::{Kind, Slave};
use crate::system::System;

/// Set every (unit, variable, value) of `overrides` on the unit of that name in `system`, in
/// order; a unit that is not in the run is refused by name.
pub(crate) fn apply_all(
    system: &mut System,
    overrides: &[(String, String, f64)],
) -> Result<(), Error> {
    for (unit, var, value) in overrides {
        let slave = system
            .slaves
            .iter_mut()
            .find(|s| s.name() == unit)
            .ok_or_else(|| {
                Error::options(format!("--set {unit}.{var}: no unit '{unit}' in this run"))
            })?;
        apply_override(slave.as_mut(), unit, var, *value)?;
    }
    Ok(())
}

/// Set one `--set` value on a unit: a Real, a whole-numbered Integer, a Boolean 0/1, of an
/// input or parameter; anything else refused naming it. `drillsim sweep` checks its grid
/// values with the same call.
pub fn apply_override(
    slave: &mut dyn Slave,
    unit: &str,
    var: &str,
    value: f64,
) -> Result<(), Error> {
    let v = slave.var(var).ok_or_else(|| {
        Error::options(format!(
            "--set {unit}.{var}: {unit} has no variable '{var}'"
        ))
    })?;
    if !(v.causality == "input" || v.causality == "parameter") {
        return Err(Error::options(format!(
            "--set {unit}.{var}: only inputs and parameters can be set, this is {} {}",
            if v.causality == "output" { "an" } else { "a" },
            v.causality
        )));
    }
    let vr = v.value_reference;
    match v.kind {
        Kind::Real => slave.set_real(&[vr], &[value])?,
        Kind::Integer if value.fract() == 0.0 && value.abs() <= f64::from(i32::MAX) => {
            slave.set_integer(&[vr], &[value as i32])?
        }
        Kind::Boolean if value == 0.0 || value == 1.0 => {
            slave.set_boolean(&[vr], &[value == 1.0])?
        }
        Kind::Integer | Kind::Boolean => {
            return Err(Error::options(format!(
                "--set {unit}.{var} = {value}: {var} is {}",
                if v.kind == Kind::Integer {
                    "an Integer: give a whole number"
                } else {
                    "a Boolean: give 0 or 1"
                }
            )))
        }
        Kind::Other => {
            return Err(Error::options(format!(
                "--set {unit}.{var}: only Real, Integer and Boolean variables can be set"
            )))
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::mock::{self, SpringConfig};
    use crate::{run, Results, Scheme};

    /// The pair for 0.1 s at 1e-3 s with `overrides`.
    fn with(overrides: &[(&str, &str, f64)]) -> Result<Results, crate::Error> {
        let mut system = mock::pair(&SpringConfig::default());
        let options = crate::Options {
            overrides: overrides
                .iter()
                .map(|(u, v, x)| (u.to_string(), v.to_string(), *x))
                .collect(),
            ..mock::options(1e-3, 0.1, 1e-3, Scheme::GaussSeidel)
        };
        run(&mut system, &options)
    }

    fn refused(overrides: &[(&str, &str, f64)]) -> String {
        match with(overrides) {
            Ok(_) => panic!("{overrides:?} accepted"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn an_output_an_unknown_variable_or_unit_is_refused_by_name() {
        let e = refused(&[("spring", "bit_force", 1.0)]);
        assert!(e.contains("bit_force") && e.contains("output"), "{e}");
        let e = refused(&[("spring", "colour", 1.0)]);
        assert_eq!(e, "--set spring.colour: spring has no variable 'colour'");
        let e = refused(&[("rock", "stiffness", 1.0)]);
        assert_eq!(e, "--set rock.stiffness: no unit 'rock' in this run");
    }

    /// A Real is set before the ports settle: the first record is the new equilibrium.
    #[test]
    fn a_real_parameter_is_set_before_the_ports_are_settled() {
        let k = SpringConfig::default().stiffness;
        let r = with(&[("spring", "stiffness", 2.0 * k)]).expect("ran");
        let force = r.series("mass.bit_force").expect("recorded");
        assert_eq!(force[0], 2.0 * k * SpringConfig::default().position);
    }

    #[test]
    fn integer_parameters_are_set_and_a_fraction_is_refused() {
        assert!(with(&[("spring", "coils", 8.0)]).is_ok());
        // The value reaches the unit: it refuses a spring without coils, naming the parameter.
        let e = refused(&[("spring", "coils", 0.0)]);
        assert!(e.contains("coils = 0"), "{e}");
        let e = refused(&[("spring", "coils", 2.5)]);
        assert!(
            e.contains("coils = 2.5") && e.contains("whole number"),
            "{e}"
        );
    }

    #[test]
    fn booleans_are_set_from_0_or_1_and_nothing_else() {
        // clamped: the lower mass stays where it started
        let r = with(&[("spring", "clamped", 1.0)]).expect("ran");
        let x2 = r.series("spring.position").expect("recorded");
        assert!(x2.iter().all(|&x| x == SpringConfig::default().position));
        let r = with(&[("spring", "clamped", 0.0)]).expect("ran");
        let x2 = r.series("spring.position").expect("recorded");
        assert!(x2[x2.len() - 1] < SpringConfig::default().position);
        let e = refused(&[("spring", "clamped", 0.5)]);
        assert!(e.contains("a Boolean: give 0 or 1"), "{e}");
    }
}
