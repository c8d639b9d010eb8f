//! `drillsim check`: every unit accepts its part of the scenario, then what the case is, in a
//! few lines an engineer can check against the well plan.

use fmu_bha::mud_motor;

use crate::configs;
use crate::scenario::{spelled, Scenario};
use crate::shown::Shown;

/// Build and validate each unit's configuration as the exporter would (so `check` refuses what
/// an export would), then describe the case.
pub fn check(s: &Scenario, shown: Shown) -> Result<String, String> {
    crate::scenario::report(crate::units::problems(s))?;
    let bha = configs::bha_config(s, crate::units::bit_contact(s)?)?;
    describe(s, &bha, shown)
}

/// The well path as a plan gives it: TVD and departure at the last station, and the
/// steepest dogleg severity with the interval it is in (minimum curvature, as the string's
/// unit builds the path).
pub fn trajectory(s: &Scenario, shown: Shown) -> String {
    let stations = crate::configs::survey_stations(s);
    let path = fmu_drillstring::survey::WellPath::new(&stations);
    let end = path.at(path.end_md()).position;
    // The first of the steepest intervals (a constant build has many).
    let steepest =
        path.dogleg_severities()
            .into_iter()
            .fold(None, |best: Option<(f64, f64, f64)>, x| match best {
                Some(b) if b.2 >= x.2 * (1.0 - 1e-9) => Some(b),
                _ => Some(x),
            });
    let dls = match steepest {
        Some((top, bottom, dls)) if dls > 0.0 => format!(
            "maximum dogleg severity {} at {} MD",
            shown.dogleg_severity(dls),
            shown.range(top, bottom, "m", 0)
        ),
        _ => "straight".into(),
    };
    format!(
        "{} survey stations to {} MD: TVD {}, departure {}, {dls}",
        stations.len(),
        shown.q(path.end_md(), "m", 1),
        shown.q(end[2], "m", 1),
        shown.q(end[0].hypot(end[1]), "m", 1),
    )
}

/// Where the trajectory picture of the case is: `check` writes no folder, `run` draws it.
pub fn trajectory_picture() -> String {
    format!(
        "trajectory picture: `drillsim run` draws {} (plan view and vertical section of the \
         survey, the string and the BHA at the bit's depth) into its --out folder, out/{0} by \
         default\n",
        crate::plots::TRAJECTORY_FILE
    )
}

fn describe(s: &Scenario, bha: &fmu_bha::Config, shown: Shown) -> Result<String, String> {
    let q = |v: f64, si: &str, d: usize| shown.q(v, si, d);
    let mut out = vec![format!("{}: {}", s.meta.name, s.meta.description)];
    let source = match &s.well.survey_file {
        Some(f) => format!(" (from {f})"),
        None => String::new(),
    };
    out.push(format!("well: {}{source}", trajectory(s, shown)));
    out.push(format!(
        "  hole {} diameter; bit at {} MD, inclination there {:.1}°",
        shown.small(2.0 * s.well.hole_radius),
        q(s.bit_depth(), "m", 1),
        bha.inclination.to_degrees()
    ));
    let (td, op) = (&s.top_drive, &s.operation);
    out.push(format!(
        "top drive: {} ({}, control {}), hoist {} (WOB {}, ROP {}, block {}), pumps {}",
        shown.qs(op.speed_setpoint, "rad/s", 4),
        spelled(&td.drive_mode),
        spelled(&td.control.mode),
        spelled(&td.hoist_mode),
        shown.qs(op.wob_setpoint, "N", 4),
        shown.qs(op.rop_setpoint, "m/s", 3),
        shown.qs(op.block_velocity_setpoint, "m/s", 3),
        if op.pumps_on {
            shown.qs(td.pumps.mean_flow_rate, "m3/s", 4)
        } else {
            "off".into()
        }
    ));
    // The rate of application the export gives the auto-driller (`configs::wob_ramp_rate`).
    let ramp = configs::topdrive_config(s, crate::units::steady_torque(s))
        .params
        .autodriller
        .wob_ramp_rate;
    if ramp > 0.0 {
        out.push(format!(
            "  auto-driller WOB ramp {}{}",
            shown.qs(ramp, "N/s", 3),
            if s.wob_ramp_rate_tuned {
                " (tuned to the string)"
            } else {
                ""
            }
        ));
    }
    for c in crate::schedule::changes(s)? {
        let how = match c.ramp {
            r if r > 0.0 => format!("ramped over {}", shown.q(r, "s", 1)),
            _ => "at once".into(),
        };
        // A Real in the unit system, with its unit; an item or a switch as its number.
        let value = |unit: &str, variable: &str, v: f64| match crate::units::unit_of(unit, variable)
        {
            Some(si) if !si.is_empty() && si != "1" => shown.qs(v, si, 4),
            _ => format!("{v}"),
        };
        let when = match &c.when {
            Some(w) => {
                let sign = if w.above { ">" } else { "<" };
                let threshold = value(&w.unit, &w.variable, w.threshold);
                format!(" once {}.{} {sign} {threshold}", w.unit, w.variable)
            }
            None => String::new(),
        };
        out.push(format!(
            "  schedule: at {}{when}, {}.{} to {} ({how})",
            shown.q(c.at, "s", 1),
            c.unit,
            c.variable,
            value(&c.unit, &c.variable, c.value)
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
    // A section of the string or a component of the BHA: name, length, OD, ID, and the rest.
    let tube = |name: &str, length: f64, od: f64, id: f64, rest: String| {
        format!(
            "  {name:<34} {:>10}  OD {} ID {}  {rest}",
            q(length, "m", 1),
            shown.small(od),
            shown.small(id)
        )
    };
    for x in &s.string.sections {
        let rest = format!("{:>2} segments", x.segments);
        out.push(tube(
            &x.name,
            x.length,
            x.outer_diameter,
            x.inner_diameter,
            rest,
        ));
    }
    let a = &s.string.agitator;
    if a.enabled {
        out.push(format!(
            "  agitator {} at {}, {} behind the bit",
            shown.qs(a.amplitude, "N", 3),
            shown.qs(a.frequency, "rad/s", 4),
            q(a.distance_behind_bit, "m", 1)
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
        let mass = x
            .mass
            .map_or(String::new(), |m| format!(", {}", q(m, "kg", 0)));
        let rest = format!("{:>2} bodies{mass}", x.bodies);
        out.push(tube(
            &x.name,
            x.length,
            x.outer_diameter,
            x.inner_diameter,
            rest,
        ));
    }
    let m = &b.mud_motor;
    let mut motor = match m.mode {
        mud_motor::MotorMode::None => "  no mud motor".to_string(),
        _ => format!(
            "  mud motor {} at {}",
            spelled(&m.mode),
            shown.qs(m.speed, "rad/s", 4)
        ),
    };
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
    out.push(bit_rock_line(s, shown)?);
    out.push(format!(
        "simulation: {} s at a {} s communication step",
        s.simulation.stop_time, s.simulation.step
    ));
    Ok(out.join("\n") + "\n")
}

/// The bit–rock law, its unit and the steady drilling it gives at the WOB setpoint and the
/// bit's speed (top drive plus motor).
fn bit_rock_line(s: &Scenario, shown: Shown) -> Result<String, String> {
    let law = crate::units::bit_rock_law(s)?;
    let motor = match s.bha.mud_motor.mode {
        fmu_bha::mud_motor::MotorMode::None => 0.0,
        _ => s.bha.mud_motor.speed,
    };
    let speed = s.operation.speed_setpoint + motor;
    let wob = s.operation.wob_setpoint;
    let rop = (law.steady_rop)(s, wob, speed)?;
    Ok(format!(
        "bit-rock law {}; steady ROP at {} and {}: {}",
        (law.summary)(s)?,
        shown.qs(wob, "N", 4),
        shown.qs(speed, "rad/s", 4),
        shown.qs(rop, "m/s", 3)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scenario_reads_as_the_thesis_well() {
        let s = Scenario::parse(include_str!("../../scenarios/septimus-horizontal.toml")).unwrap();
        let text = check(&s, Shown::default()).unwrap();
        for line in [
            "bit at 4345.2 m MD, inclination there 90.0°",
            "hoist auto_driller_wob (WOB 100.0 kN",
            "6 sections, 45 segments; wall friction combined",
            "6 components, 35 bodies",
            "rotor 70 kg, 4 mm off axis, 4 lobes in the top 4 m (at full speed: 689 N at -49.6 rad/s)",
            "bit imbalance 1 % of WOB",
            "bit-rock law yigit_christoforou (bitrock.fmu)",
        ] {
            assert!(text.contains(line), "{line}\n{text}");
        }
    }

    /// A build-and-hold well read from its survey sheet (ft) gives the minimum-curvature
    /// closed form: TVD = KOP + R sin I + L cos I, departure = R (1 − cos I) + L sin I,
    /// R the build radius, I the hold angle, L the hold length; and the build rate back.
    #[test]
    fn a_build_and_hold_survey_gives_the_closed_form_tvd_and_departure() {
        let s = Scenario::read_file(
            std::path::Path::new(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../scenarios/field-units-j-well.toml"
            )),
            &[],
        )
        .expect("reads");
        let (kop, bur, hold, td) = (2000.0, 3.0, 30.0, 9100.0); // ft, °/100 ft, °, ft
        let r = 100.0 / f64::to_radians(bur);
        let i = f64::to_radians(hold);
        let l = td - (kop + hold / bur * 100.0);
        let tvd = kop + r * i.sin() + l * i.cos();
        let departure = r * (1.0 - i.cos()) + l * i.sin();
        let text = trajectory(&s, Shown(quantity::System::Field));
        let want = format!(
            "22 survey stations to {td:.1} ft MD: TVD {tvd:.1} ft, departure {departure:.1} ft, \
             maximum dogleg severity 3.00°/100 ft at 2000–2250 ft MD"
        );
        assert_eq!(text, want);
        // The same well from its WITSML 1.4.1 trajectory: the same stations.
        let witsml =
            crate::survey_file::read(&s.dir.as_ref().unwrap().join("j-well-trajectory.xml"), None)
                .expect("witsml");
        assert_eq!(format!("{witsml:?}"), format!("{:?}", s.well.survey));
        // And the printed numbers are the path's own to a millimetre.
        let path = fmu_drillstring::survey::WellPath::new(&crate::configs::survey_stations(&s));
        let end = path.at(td * 0.3048).position;
        assert!((end[2] - tvd * 0.3048).abs() < 1e-3, "{}", end[2] / 0.3048);
        assert!((end[0].hypot(end[1]) - departure * 0.3048).abs() < 1e-3);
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
