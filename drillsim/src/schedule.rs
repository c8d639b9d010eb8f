//! The scenario's `[[schedule]]` as the master's changes: each `unit.variable = value` of an
//! entry becomes one [`Change`] at the entry's time and ramp. A value is a number (SI), a
//! quantity with its unit (`topdrive.speed_setpoint = "120 rpm"`, read against the unit the
//! FMU declares), a boolean (0 or 1) or, for an enumeration parameter of one of drillsim's
//! units, the item's name (`topdrive.hoist_mode = "prescribed_velocity"`). Whether the variable can be scheduled (an
//! unconnected input, a tunable parameter) is the master's to check against the units that
//! run (`master::schedule`), before the first step.

use master::schedule::{Change, Condition};

use crate::scenario::Scenario;

/// Every change the scenario's schedule makes; every problem named, at once.
pub fn changes(s: &Scenario) -> Result<Vec<Change>, String> {
    let mut changes = Vec::new();
    let mut problems = Vec::new();
    for (i, entry) in s.schedule.iter().enumerate() {
        let when = match entry.when.as_deref().map(condition).transpose() {
            Ok(w) => w,
            Err(e) => {
                problems.push(format!("schedule[{i}].when: {e}"));
                None
            }
        };
        if entry.set.is_empty() {
            problems.push(format!(
                "schedule[{i}]: sets nothing (give unit.variable = value)"
            ));
        }
        for (unit, variables) in &entry.set {
            let toml::Value::Table(variables) = variables else {
                problems.push(format!(
                    "schedule[{i}].{unit}: expected unit.variable = value (a unit's table)"
                ));
                continue;
            };
            for (variable, value) in variables {
                match number(unit, variable, value) {
                    Ok(value) => changes.push(Change {
                        at: entry.at,
                        ramp: entry.ramp,
                        unit: unit.clone(),
                        variable: variable.clone(),
                        value,
                        when: when.clone(),
                    }),
                    Err(e) => problems.push(format!("schedule[{i}].{unit}.{variable}: {e}")),
                }
            }
        }
    }
    match problems.is_empty() {
        true => Ok(changes),
        false => Err(problems.join("\n")),
    }
}

/// The schedule against the scenario's own chain, its units in this process: every change
/// names an input no connection drives, or a tunable parameter, of one of its units, inside
/// the scenario's run (a run checks again against the units it runs: another `--stop`, a
/// `--skip`, a vendor's unit).
pub fn check(s: &Scenario) -> Result<(), String> {
    if s.schedule.is_empty() {
        return Ok(());
    }
    let changes = changes(s)?;
    let parts: Vec<String> = master::system::ROLES
        .iter()
        .map(|r| r.to_string())
        .collect();
    let units = crate::monolithic::units(s, &parts)?;
    let system = crate::chain::assemble(units, crate::chain::source_motion(s, &parts[0])?)?;
    master::schedule::check(&system, &changes, 0.0, s.simulation.stop_time).map_err(String::from)
}

/// The bit force that counts as on bottom [N]: well above what an off-bottom bit–rock unit
/// reports (0) and far below a drilling WOB.
pub const ON_BOTTOM_FORCE: f64 = 1e3;

/// An entry's `when`: `on bottom`, `off bottom`, or `unit.variable > value` (`<`).
fn condition(text: &str) -> Result<Condition, String> {
    let bit = || {
        let force = fmi2::port::BITROCK_BIT.name(&fmi2::port::FORCE);
        ("bitrock".to_string(), force)
    };
    let (unit, variable, above, threshold) = match text.trim() {
        "on bottom" => {
            let (u, v) = bit();
            (u, v, true, ON_BOTTOM_FORCE)
        }
        "off bottom" => {
            let (u, v) = bit();
            (u, v, false, ON_BOTTOM_FORCE)
        }
        other => {
            let (lhs, rhs, above) = match (other.split_once('>'), other.split_once('<')) {
                (Some((l, r)), None) => (l, r, true),
                (None, Some((l, r))) => (l, r, false),
                _ => {
                    return Err(format!(
                        "\"{other}\": give \"on bottom\", \"off bottom\" or \"unit.variable > value\" (or <)"
                    ))
                }
            };
            let (unit, variable) = lhs
                .trim()
                .split_once('.')
                .ok_or_else(|| format!("\"{other}\": the left side is unit.variable"))?;
            let rhs = rhs.trim();
            let threshold = match rhs.parse::<f64>() {
                Ok(x) => x,
                Err(_) => crate::units::value_of_text(unit, variable, rhs)
                    .unwrap_or_else(|| Err(format!("{unit} has no real variable {variable}")))?,
            };
            (
                unit.to_string(),
                variable.trim().to_string(),
                above,
                threshold,
            )
        }
    };
    Ok(Condition {
        unit,
        variable,
        above,
        threshold,
    })
}

/// A scheduled value as the number the master sets.
fn number(unit: &str, variable: &str, value: &toml::Value) -> Result<f64, String> {
    if let Some(x) = crate::section::number(value) {
        return Ok(x);
    }
    match value {
        toml::Value::Boolean(b) => Ok(if *b { 1.0 } else { 0.0 }),
        toml::Value::String(text) => crate::units::value_of_text(unit, variable, text)
            .unwrap_or_else(|| {
                Err(format!(
                    "\"{text}\": text is a quantity with its unit or an enumeration item, and {unit} has no real variable or enumeration parameter {variable}"
                ))
            }),
        other => Err(format!(
            "{other}: give a number, a quantity (\"120 rpm\"), true/false or an item's name"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(schedule: &str) -> Result<Scenario, String> {
        let text = include_str!("../../scenarios/vertical-stick-slip.toml").to_string() + schedule;
        Scenario::parse(&text)
    }

    #[test]
    fn entries_become_changes_names_and_booleans_as_numbers() {
        let s = scenario(
            "[[schedule]]\nat = 5.0\nramp = 10.0\ntopdrive.speed_setpoint = 16.76\n\n\
             [[schedule]]\nat = 20.0\ntopdrive.hoist_mode = \"prescribed_velocity\"\n\
             topdrive.block_velocity_setpoint = -0.1\ntopdrive.pumps_on = false\n\
             [[schedule]]\nat = \"0.5 min\"\nramp = \"5 s\"\ntopdrive.speed_setpoint = \"120 rpm\"\n\
             topdrive.wob_setpoint = \"25 klbf\"\n",
        )
        .expect("scenario");
        let c = changes(&s).expect("changes");
        let seen: Vec<(f64, f64, &str, f64)> = c
            .iter()
            .map(|c| (c.at, c.ramp, c.variable.as_str(), c.value))
            .collect();
        assert_eq!(
            seen,
            [
                (5.0, 10.0, "speed_setpoint", 16.76),
                (20.0, 0.0, "block_velocity_setpoint", -0.1),
                (20.0, 0.0, "hoist_mode", 0.0),
                (20.0, 0.0, "pumps_on", 0.0),
                // Quantities with units, read against the FMU's declared rad/s and N.
                (30.0, 5.0, "speed_setpoint", 4.0 * std::f64::consts::PI),
                (
                    30.0,
                    5.0,
                    "wob_setpoint",
                    25.0 * (1e3 * (0.453_592_37 * 9.806_65))
                ),
            ]
        );
        assert!(c.iter().all(|c| c.unit == "topdrive"));
        // The gear is sized for the highest speed set-point of the run, the scheduled one.
        let ratio = crate::configs::topdrive_config(&s, crate::units::steady_torque(&s))
            .params
            .gearbox
            .ratio;
        assert_eq!(
            ratio,
            fmu_topdrive::gearbox::GearboxParams::ratio_for(16.76)
        );
        // A set-point given as a quantity sizes the gear too (200 rpm = 20.94 rad/s).
        let s =
            scenario("[[schedule]]\nat = 1.0\ntopdrive.speed_setpoint = \"200 rpm\"\n").unwrap();
        let ratio = crate::configs::topdrive_config(&s, crate::units::steady_torque(&s))
            .params
            .gearbox
            .ratio;
        let fast =
            fmu_topdrive::gearbox::GearboxParams::ratio_for(200.0 * std::f64::consts::PI / 30.0);
        assert!(
            (ratio - fast).abs() < 1e-12 * fast,
            "gear {ratio}, not {fast}"
        );
        let e = changes(
            &scenario("[[schedule]]\nat = 1.0\ntopdrive.wob_setpoint = \"25 ft\"\n").unwrap(),
        )
        .unwrap_err();
        assert_eq!(
            e,
            "schedule[0].topdrive.wob_setpoint: \"25 ft\" is a length (ft), but a force (N) is expected here"
        );
    }

    #[test]
    fn what_no_unit_of_the_chain_can_take_is_refused_when_the_scenario_is_read() {
        let checked = |schedule: &str| {
            let s = scenario(schedule).and_then(crate::units::checked)?;
            check(&s)
        };
        assert!(checked("[[schedule]]\nat = 1.0\ntopdrive.wob_setpoint = 5e4\n").is_ok());
        let e = checked(
            "[[schedule]]\nat = 1.0\ntopdrive.gear_ratio = 20.0\nbha.top_speed = 1.0\n\
             [[schedule]]\nat = 99.0\ntopdrive.wob_setpoint = 5e4\n",
        )
        .unwrap_err();
        let lines: Vec<&str> = e.lines().collect();
        assert_eq!(
            lines,
            [
                "schedule: bha.top_speed at 1 s: an input a connection drives: the connection would overwrite it",
                "schedule: topdrive.gear_ratio at 1 s: a fixed parameter: it can only be set before the run (--set)",
                "schedule: topdrive.wob_setpoint at 99 s: the time is outside the run [0, 30] s",
            ],
            "{e}"
        );
    }

    #[test]
    fn a_wrong_item_or_shape_is_named() {
        let s = scenario(
            "[[schedule]]\nat = 1.0\ntopdrive.hoist_mode = \"hover\"\ntopdrive.speed_setpoint = [1]\n\
             [[schedule]]\nat = 2.0\n",
        )
        .expect("scenario");
        let e = changes(&s).unwrap_err();
        let lines: Vec<&str> = e.lines().collect();
        assert_eq!(lines.len(), 3, "{e}");
        assert!(lines[0].starts_with("schedule[0].topdrive.hoist_mode: \"hover\" is no item of HoistMode: the items are 0 (prescribed_velocity)"), "{e}");
        assert_eq!(
            lines[1],
            "schedule[0].topdrive.speed_setpoint: [1]: give a number, a quantity (\"120 rpm\"), true/false or an item's name"
        );
        assert_eq!(
            lines[2],
            "schedule[1]: sets nothing (give unit.variable = value)"
        );
    }
}
