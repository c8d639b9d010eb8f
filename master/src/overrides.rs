//! The overrides, their one job: start values set by name before the ports are settled.
//! `--set unit.variable=value` is one: a Real, a whole-numbered Integer or a Boolean 0/1, of an
//! input or a parameter, set once in initialization mode (after `fmi2EnterInitializationMode`,
//! before the ports are iterated to rest), never during the run; anything else is refused
//! naming the unit and the variable.

use crate::slave::{Kind, Slave};
use crate::system::System;

/// Set every (unit, variable, value) of `overrides` on the unit of that name in `system`, in
/// order; a unit that is not in the run is refused by name.
pub(crate) fn apply_all(
    system: &mut System,
    overrides: &[(String, String, f64)],
) -> Result<(), String> {
    for (unit, var, value) in overrides {
        let slave = system
            .slaves
            .iter_mut()
            .find(|s| s.name() == unit)
            .ok_or_else(|| format!("--set {unit}.{var}: no unit '{unit}' in this run"))?;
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
) -> Result<(), String> {
    let v = slave
        .var(var)
        .ok_or_else(|| format!("--set {unit}.{var}: {unit} has no variable '{var}'"))?;
    if !(v.causality == "input" || v.causality == "parameter") {
        return Err(format!(
            "--set {unit}.{var}: only inputs and parameters can be set, this is {} {}",
            if v.causality == "output" { "an" } else { "a" },
            v.causality
        ));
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
            return Err(format!(
                "--set {unit}.{var} = {value}: {var} is {}",
                if v.kind == Kind::Integer {
                    "an Integer: give a whole number"
                } else {
                    "a Boolean: give 0 or 1"
                }
            ))
        }
        Kind::Other => {
            return Err(format!(
                "--set {unit}.{var}: only Real, Integer and Boolean variables can be set"
            ))
        }
    }
    Ok(())
}
