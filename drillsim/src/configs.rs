//! The scenario → each unit's configuration (what `drillsim build` writes into the FMU's
//! `resources/` and as parameter start values, and what the monolithic run builds from).
//!
//! Each function starts from the unit's thesis defaults and overwrites what the scenario
//! defines, so a unit parameter the scenario does not know keeps its documented default.
#![allow(clippy::field_reassign_with_default)]

use crate::keys;
use crate::scenario::Scenario;

/// The stiffness of the string and BHA in series, Σ(L / (M·S))⁻¹, M the modulus `modulus`
/// takes from a material's (E, G) and S the section constant `section` of (OD, ID).
fn in_series(s: &Scenario, modulus: fn(f64, f64) -> f64, section: fn(f64, f64) -> f64) -> f64 {
    let string: f64 = s
        .string
        .sections
        .iter()
        .map(|x| {
            let m = modulus(x.material.youngs_modulus, x.material.shear_modulus);
            x.length / (m * section(x.outer_diameter, x.inner_diameter))
        })
        .sum();
    let m = modulus(s.bha.material.youngs_modulus, s.bha.material.shear_modulus);
    let bha: f64 = s
        .bha
        .components
        .iter()
        .map(|x| x.length / (m * section(x.outer_diameter, x.inner_diameter)))
        .sum();
    1.0 / (string + bha)
}

/// Axial stiffness of the string and BHA in series, Σ(L/EA)⁻¹ [N/m]: the auto-driller's
/// design stiffness (WOB per metre of block travel once on bottom).
fn string_axial_stiffness(s: &Scenario) -> f64 {
    in_series(
        s,
        |e, _| e,
        |od, id| std::f64::consts::FRAC_PI_4 * (od * od - id * id),
    )
}

/// Torsional stiffness of the string and BHA in series, Σ(L/GJ_p)⁻¹ [N·m/rad]: how far the
/// string winds up per newton-metre the bit carries more.
fn string_torsional_stiffness(s: &Scenario) -> f64 {
    in_series(
        s,
        |_, g| g,
        |od, id| std::f64::consts::PI / 32.0 * (od.powi(4) - id.powi(4)),
    )
}

/// The bit's lag behind the quill the auto-driller's WOB ramp may cause, as a fraction of the
/// speed set-point (docs/MODEL.md §2.7: measured on 1-5 km strings).
pub const WOB_RAMP_SPEED_LAG: f64 = 0.15;

/// The bit–rock law's steady torque on bit at (WOB, bit speed) [N·m] (the registry's
/// `LawEntry::steady_torque`).
pub type SteadyTorque = fn(&Scenario, f64, f64) -> Result<f64, String>;

/// The auto-driller's WOB rate of application tuned to the string [N/s]
/// (docs/MODEL.md §2.7): while the WOB rises at Ẇ the torque on bit rises at
/// Ṫ = (∂TOB/∂WOB) Ẇ, and the string, winding up by Ṫ/K, lets the bit lag the quill by
/// Ṫ/K (K the string's torsional stiffness). The rate that keeps that lag at
/// `WOB_RAMP_SPEED_LAG` of the speed set-point Ω*: Ẇ = f Ω* K/(∂TOB/∂WOB), the slope the law's
/// steady torque's at the run's largest WOB set-point (the steepest and least stable part of
/// the ramp) and its lowest speed set-point. 0 (no limit) without a WOB set-point or where the
/// law gives no slope.
pub fn wob_ramp_rate(s: &Scenario, steady_torque: Option<SteadyTorque>) -> f64 {
    let wob = s
        .set_points("wob_setpoint")
        .into_iter()
        .fold(s.operation.wob_setpoint, f64::max);
    let speed = s
        .set_points("speed_setpoint")
        .into_iter()
        .filter(|v| *v > 0.0)
        .reduce(f64::min);
    let (Some(speed), true) = (speed, wob > 0.0) else {
        return 0.0;
    };
    let Some(steady_torque) = steady_torque else {
        return 0.0; // an unknown law is refused where the scenario is checked
    };
    let h = 0.01 * wob;
    let slope = match (
        steady_torque(s, wob + h, speed),
        steady_torque(s, wob - h, speed),
    ) {
        (Ok(up), Ok(down)) => (up - down) / (2.0 * h),
        _ => return 0.0,
    };
    if !(slope.is_finite() && slope > 0.0) {
        return 0.0;
    }
    WOB_RAMP_SPEED_LAG * speed * string_torsional_stiffness(s) / slope
}

/// What the top drive's soft_torque and z_torque are tuned to (docs/MODEL.md §2.7): the
/// impedance Z = J_p √(Gρ) of the top pipe section and the lowest torsional mode of the whole
/// string, BHA included, clamped at the top (the stick-slip mode).
pub fn control_tuning(s: &Scenario) -> fmu_topdrive::control::Tuning {
    use fmu_topdrive::control::{lowest_mode, pipe_impedance, Section, Tuning};
    // The BHA's steel (and the lower sections') may differ from the top pipe's; the mode of a
    // kilometre of pipe barely feels it, so every section is taken in the top pipe's material.
    let sections: Vec<Section> = s
        .string
        .sections
        .iter()
        .map(|x| (x.length, x.outer_diameter, x.inner_diameter))
        .chain(
            s.bha
                .components
                .iter()
                .map(|x| (x.length, x.outer_diameter, x.inner_diameter)),
        )
        .map(|(length, od, id)| Section { length, od, id })
        .collect();
    let top = &s.string.sections[0];
    let m = &top.material;
    Tuning {
        impedance: pipe_impedance(
            top.outer_diameter,
            top.inner_diameter,
            m.shear_modulus,
            m.density,
        ),
        // The unit has checked the string; a root always exists for a finite string with
        // positive lengths (the quarter wave of its total length bounds it from above).
        stick_slip_frequency: lowest_mode(&sections, m.shear_modulus, m.density, 0.0)
            .unwrap_or(1.0),
    }
}

/// The top drive's configuration: the scenario's `[top_drive]` with what the rest of the
/// scenario sets in it (`scenario::TOPDRIVE_DERIVED`: the gear ratio from the speed setpoint,
/// the control gains and the auto-driller's design stiffness from the string; its WOB ramp
/// from the string and the bit when the scenario asks for it tuned), and
/// `[operation]` as the start values of its (normally unconnected) command inputs.
/// `steady_torque`: the law's (`units::steady_torque`), for a ramp tuned to the bit.
pub fn topdrive_config(
    s: &Scenario,
    steady_torque: Option<SteadyTorque>,
) -> fmu_topdrive::fmu::TopDriveConfig {
    use fmu_topdrive::gearbox::GearboxParams;
    let mut c = fmu_topdrive::fmu::TopDriveConfig {
        params: s.top_drive,
        inputs: s.operation,
    };
    let p = &mut c.params;
    // The motor at its synchronous speed turns the quill at the highest speed set-point of
    // the run (a schedule may ramp it up), as Appx C sizes the gear for the one set-point.
    let top_speed = s
        .set_points("speed_setpoint")
        .into_iter()
        .fold(s.operation.speed_setpoint, f64::max);
    p.gearbox.ratio = GearboxParams::ratio_for(top_speed);
    let tuned = control_tuning(s).gains();
    p.control = fmu_topdrive::control::ControlParams {
        mode: p.control.mode,
        z_torque_correction_limit: p.control.z_torque_correction_limit,
        ..tuned
    };
    p.autodriller.design_string_stiffness = string_axial_stiffness(s);
    if s.wob_ramp_rate_tuned {
        p.autodriller.wob_ramp_rate = wob_ramp_rate(s, steady_torque);
    }
    c
}

/// The well's survey as the drill string takes it (m, rad).
pub fn survey_stations(s: &Scenario) -> Vec<fmu_drillstring::survey::SurveyStation> {
    s.well
        .survey
        .iter()
        .map(|x| {
            fmu_drillstring::survey::SurveyStation::from_degrees(x.md, x.inclination, x.azimuth)
        })
        .collect()
}

/// The drill string's configuration: the scenario's `[string]` with what the rest of the
/// scenario sets in it (`scenario::STRING_DERIVED`): the well's survey and hole, the mud, and
/// the BHA's length below it.
pub fn drillstring_config(s: &Scenario) -> fmu_drillstring::config::Config {
    let mut c = s.string.clone();
    c.survey = survey_stations(s);
    keys::apply(
        &keys::DRILLSTRING,
        &fmu_drillstring::parameters::PARAMETERS,
        s,
        &mut c,
    );
    // Buoyancy from the mud and steel densities (1 - 1198/7860 = 0.848; Appx C rounds to 0.85).
    c.fluid.buoyancy_factor = None;
    c.bha_length = s.bha.components.iter().map(|x| x.length).sum();
    c
}

/// Springs in series.
fn series(a: f64, b: f64) -> f64 {
    1.0 / (1.0 / a + 1.0 / b)
}

/// The BHA's configuration: the scenario's `[bha]` with what the rest of the scenario sets in
/// it (`scenario::BHA_DERIVED`): the hole at the bit, the mud, the string's wall friction and
/// stick element, and the top link to the drill string. `bit_contact`: the rock contact's
/// stiffness and damping when the bit–rock law publishes no expansion of its loads.
pub fn bha_config(
    s: &Scenario,
    bit_contact: Option<(f64, f64)>,
) -> Result<fmu_bha::config::Config, String> {
    use fmu_bha::config::FrictionMode;
    let mut c = s.bha.clone();
    let m = &s.bha.material;
    keys::apply(&keys::BHA, &fmu_bha::parameters::PARAMETERS, s, &mut c);
    // The BHA lies straight along the hole's direction at its middle (the default well is
    // horizontal there, 90°).
    let string = drillstring_config(s);
    let bha_length: f64 = s.bha.components.iter().map(|x| x.length).sum();
    let path = fmu_drillstring::survey::WellPath::new(&string.survey);
    let tangent = path.at(s.bit_depth() - 0.5 * bha_length).tangent;
    c.inclination = tangent[2].clamp(-1.0, 1.0).acos();
    // Same buoyancy as the drill string: from the mud and steel densities.
    c.buoyancy_factor = 1.0 - s.fluid.density / m.density;
    let f = &s.string.friction;
    c.friction_mode = match f.mode {
        fmu_drillstring::friction::FrictionMode::Separate => FrictionMode::Separate,
        fmu_drillstring::friction::FrictionMode::Combined => FrictionMode::Combined,
    };
    // The stick element is the string's (one wall).
    for params in [&mut c.tangential_friction, &mut c.axial_friction] {
        params.stick_stiffness = f.stick_stiffness;
        params.stick_damping = f.stick_damping;
        params.stick_velocity = f.stick_velocity;
    }
    // The top link stands for the drill string's last half segment in series with the top
    // body's upper half, so splitting the string into two units does not change its compliance
    // (docs/PORTS.md §3: the lower unit owns the link, the exporter sets it from the scenario).
    let link = fmu_drillstring::section::bottom_half_link(&string)
        .map_err(|e| format!("drill string: {e}"))?;
    let top = s.bha.components.last().ok_or("bha.components is empty")?;
    let half = 0.5 * top.length / top.bodies as f64;
    let (od, id) = (top.outer_diameter, top.inner_diameter);
    let area = std::f64::consts::FRAC_PI_4 * (od * od - id * id);
    let polar = std::f64::consts::PI / 32.0 * (od.powi(4) - id.powi(4));
    c.top.axial_stiffness = Some(series(link.axial_stiffness, m.youngs_modulus * area / half));
    c.top.torsional_stiffness = Some(series(
        link.torsional_stiffness,
        m.shear_modulus * polar / half,
    ));
    c.top.axial_damping = link.axial_damping.max(c.top.axial_damping);
    c.top.torsional_damping = link.torsional_damping.max(c.top.torsional_damping);
    // A law that publishes its loads' expansion is followed by that; one that does not, by its
    // contact's stiffness (docs/PORTS.md §6.3). 0 otherwise: a master that prescribes the bit
    // loads (a test rig) gets them as it set them.
    if let Some(contact) = bit_contact {
        (c.bit_contact_stiffness, c.bit_contact_damping) = contact;
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_scenario() -> Scenario {
        Scenario::parse(include_str!("../../scenarios/septimus-horizontal.toml")).unwrap()
    }

    #[test]
    fn unit_configs_of_the_default_scenario_are_valid() {
        let s = default_scenario();
        let td = topdrive_config(&s, crate::units::steady_torque(&s));
        td.params.validate().unwrap();
        // Appx C: n = 188.4 / desired string speed.
        assert!((td.params.gearbox.ratio - 188.4 / 5.2).abs() < 1e-9);
        let ds = drillstring_config(&s);
        ds.validate().unwrap();
        assert_eq!(ds.segment_count(), 45);
        let bha = bha_config(&s, None).unwrap();
        bha.validate().unwrap();
        assert!(
            (bha.inclination - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "{}",
            bha.inclination
        );
        // 71 m of DP (half the last string segment) dominates the series link.
        let dp = 2.11e11 * std::f64::consts::FRAC_PI_4 * (0.101f64.powi(2) - 0.082f64.powi(2))
            / (2129.0 / 15.0 / 2.0);
        assert!((bha.top.axial_stiffness.unwrap() / dp - 1.0).abs() < 0.01);
    }

    #[test]
    fn the_directional_scenario_builds_its_stabilisers_bend_and_sensor() {
        let text = include_str!("../../scenarios/septimus-directional.toml");
        let s = Scenario::parse(text).unwrap();
        let c = bha_config(&s, None).unwrap();
        c.validate().unwrap();
        let stabilisers = c
            .components
            .iter()
            .filter(|x| matches!(x.kind, fmu_bha::ComponentKind::Stabiliser(_)))
            .count();
        assert_eq!(stabilisers, 2);
        assert!((c.mud_motor.bend_angle - 1.5f64.to_radians()).abs() < 1e-12);
        assert_eq!(c.sensors.len(), 1);
        assert!(c.added_mass && c.gyroscopic);
        // A key the scenario derives is refused where it is written.
        let bad = text.replacen("[bha]\n", "[bha]\nwellbore_radius = 0.2\n", 1);
        let e = Scenario::parse(&bad).unwrap_err();
        assert!(
            e.contains("bha.wellbore_radius: set by well.hole_radius, not here"),
            "{e}"
        );
    }

    #[test]
    fn string_stiffness_is_the_series_sum() {
        let s = default_scenario();
        let k = string_axial_stiffness(&s);
        // 4.3 km of mostly 4 in DP: EA/L of a few 10^5 N/m.
        assert!((1e5..1e6).contains(&k), "{k}");
    }
}
