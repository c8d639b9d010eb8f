//! `drillsim check`: every unit accepts its part of the scenario, then what the case is, in a
//! few lines an engineer can check against the well plan.

use fmu_bha::mud_motor;

use crate::configs;
use crate::scenario::{spelled, Scenario};

/// Build and validate each unit's configuration as the exporter would (so `check` refuses what
/// an export would), then describe the case.
pub fn check(s: &Scenario) -> Result<String, String> {
    crate::scenario::report(crate::units::problems(s))?;
    let bha = configs::bha_config(s, crate::units::bit_contact(s)?)?;
    describe(s, &bha)
}

fn describe(s: &Scenario, bha: &fmu_bha::Config) -> Result<String, String> {
    let mut out = vec![format!("{}: {}", s.meta.name, s.meta.description)];
    let last = s.well.survey.last().map_or(0.0, |x| x.md);
    out.push(format!(
        "well: {} survey stations to {last} m MD, hole radius {} m; bit at {:.1} m MD, inclination there {:.1}°",
        s.well.survey.len(),
        s.well.hole_radius,
        s.bit_depth(),
        bha.inclination.to_degrees()
    ));
    let (td, op) = (&s.top_drive, &s.operation);
    out.push(format!(
        "top drive: {} rad/s ({}, control {}), hoist {} (WOB {:.0} kN, ROP {} m/s, block {} m/s), pumps {}",
        op.speed_setpoint,
        spelled(&td.drive_mode),
        spelled(&td.control.mode),
        spelled(&td.hoist_mode),
        op.wob_setpoint * 1e-3,
        op.rop_setpoint,
        op.block_velocity_setpoint,
        if op.pumps_on {
            format!("{} m³/s", td.pumps.mean_flow_rate)
        } else {
            "off".into()
        }
    ));
    // The rate of application the export gives the auto-driller (`configs::wob_ramp_rate`).
    let ramp = configs::topdrive_config(s).params.autodriller.wob_ramp_rate;
    if ramp > 0.0 {
        out.push(format!(
            "  auto-driller WOB ramp {:.2} kN/s{}",
            ramp * 1e-3,
            if s.wob_ramp_rate_tuned {
                " (tuned to the string)"
            } else {
                ""
            }
        ));
    }
    for c in crate::schedule::changes(s)? {
        let how = match c.ramp {
            r if r > 0.0 => format!("ramped over {r} s"),
            _ => "at once".into(),
        };
        out.push(format!(
            "  schedule: at {} s, {}.{} to {} ({how})",
            c.at, c.unit, c.variable, c.value
        ));
    }
    let f = &s.string.friction;
    out.push(format!(
        "string, top down: {} sections, {} segments; wall friction {} (axial {}/{}, rotating {}/{}, combined {}/{})",
        s.string.sections.len(),
        s.string.segment_count(),
        spelled(&f.mode),
        f.axial.static_coefficient,
        f.axial.kinetic_coefficient,
        f.rotating.static_coefficient,
        f.rotating.kinetic_coefficient,
        f.combined.static_coefficient,
        f.combined.kinetic_coefficient
    ));
    for x in &s.string.sections {
        out.push(format!(
            "  {:<34} {:>7.1} m  OD {:.3} ID {:.3} m  {:>2} segments",
            x.name, x.length, x.outer_diameter, x.inner_diameter, x.segments
        ));
    }
    let a = &s.string.agitator;
    if a.enabled {
        out.push(format!(
            "  agitator {:.0} kN at {} rad/s, {} m behind the bit",
            a.amplitude * 1e-3,
            a.frequency,
            a.distance_behind_bit
        ));
    }
    let b = &s.bha;
    out.push(format!(
        "BHA, bit upward: {} components, {} bodies; wall friction {}/{}",
        b.components.len(),
        b.body_count(),
        b.tangential_friction.static_coefficient,
        b.tangential_friction.kinetic_coefficient
    ));
    for x in &b.components {
        let mass = x.mass.map_or(String::new(), |m| format!(", {m} kg"));
        out.push(format!(
            "  {:<34} {:>7.1} m  OD {:.3} ID {:.3} m  {:>2} bodies{mass}",
            x.name, x.length, x.outer_diameter, x.inner_diameter, x.bodies
        ));
    }
    let m = &b.mud_motor;
    let mut motor = format!("  mud motor {} at {} rad/s", spelled(&m.mode), m.speed);
    if m.rotor_mass > 0.0 {
        // With the string at its set speed and the motor at its own (what the BHA computes).
        let spin = s.operation.speed_setpoint;
        let orbit = mud_motor::orbit_rate(&bha.mud_motor, m.speed, spin);
        let force = mud_motor::nutation_force(&bha.mud_motor, (0.0, m.speed), spin, 1);
        motor += &format!(
            "; rotor {} kg, {} mm off axis, {} lobes in the top {} m (at full speed: {:.0} N at {orbit:.1} rad/s)",
            m.rotor_mass,
            m.rotor_eccentricity * 1e3,
            m.rotor_lobes,
            m.power_section_length,
            force[0].hypot(force[1])
        );
    }
    out.push(motor);
    if b.bit_imbalance > 0.0 {
        out.push(format!(
            "  bit imbalance {} % of WOB",
            100.0 * b.bit_imbalance
        ));
    }
    out.push(bit_rock_line(s)?);
    out.push(format!(
        "simulation: {} s at a {} s communication step",
        s.simulation.stop_time, s.simulation.step
    ));
    Ok(out.join("\n") + "\n")
}

/// The bit–rock law, its unit and the steady drilling it gives at the WOB setpoint and the
/// bit's speed (top drive plus motor).
fn bit_rock_line(s: &Scenario) -> Result<String, String> {
    let law = crate::units::bit_rock_law(s)?;
    let motor = match s.bha.mud_motor.mode {
        fmu_bha::mud_motor::MotorMode::None => 0.0,
        _ => s.bha.mud_motor.speed,
    };
    let speed = s.operation.speed_setpoint + motor;
    let wob = s.operation.wob_setpoint;
    let rop = (law.steady_rop)(s, wob, speed)?;
    Ok(format!(
        "bit-rock law {}; steady ROP at {:.0} kN and {speed} rad/s: {:.1} m/h",
        (law.summary)(s)?,
        wob * 1e-3,
        rop * 3600.0
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scenario_reads_as_the_thesis_well() {
        let s = Scenario::parse(include_str!("../../scenarios/septimus-horizontal.toml")).unwrap();
        let text = check(&s).unwrap();
        for line in [
            "bit at 4345.2 m MD, inclination there 90.0°",
            "hoist auto_driller_wob (WOB 100 kN",
            "6 sections, 45 segments; wall friction combined",
            "6 components, 35 bodies",
            "rotor 70 kg, 4 mm off axis, 4 lobes in the top 4 m (at full speed: 689 N at -49.6 rad/s)",
            "bit imbalance 1 % of WOB",
            "bit-rock law yigit_christoforou (bitrock.fmu)",
        ] {
            assert!(text.contains(line), "{line}\n{text}");
        }
    }

    #[test]
    fn a_motor_without_its_torque_law_is_refused() {
        // A PDM with no speed drop per torque: its configuration cannot be made.
        let text = include_str!("../../scenarios/septimus-horizontal.toml").replacen(
            "mode = \"constant_speed\"",
            "mode = \"positive_displacement\"\ntorque_per_speed = 0.0",
            1,
        );
        let s = Scenario::parse(&text).expect("reads");
        let e = crate::units::checked(s).unwrap_err();
        assert!(
            e.contains("bha.mud_motor.torque_per_speed = 0: must be finite and > 0"),
            "{e}"
        );
    }
}
