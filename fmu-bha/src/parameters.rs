//! The BHA's scalar parameters, each declared once (name, unit, range, meaning, field of
//! [`Config`]): [`Config::validate`], the FMU's parameters and the parameter reference in the
//! docs come from this table; the defaults are `Config::default()` (the thesis's BHA). The
//! BHA's structure (components, bodies, probes) is the configuration's, not a parameter.

use crate::config::{MIN_WALL_STIFFNESS, MIN_WELLBORE_RADIUS};
use crate::Config;

type Parameter = fmi2::Parameter<Config>;

const INF: f64 = f64::INFINITY;

#[rustfmt::skip]
pub const PARAMETERS: [Parameter; 26] = [
    Parameter::real("wellbore_radius", "m", "Radius of the hole", (MIN_WELLBORE_RADIUS, INF), |c| &mut c.wellbore_radius),
    Parameter::real("inclination", "rad", "Hole inclination at the bit: 0 vertical, pi/2 horizontal", (0.0, std::f64::consts::PI), |c| &mut c.inclination),
    Parameter::real("buoyancy_factor", "1", "Weight in mud / weight in air", (0.0, 1.0), |c| &mut c.buoyancy_factor),
    Parameter::real("wall_stiffness", "N/m", "Wellbore contact stiffness k_w (eq 5.17)", (MIN_WALL_STIFFNESS, INF), |c| &mut c.wall.stiffness),
    Parameter::real("wall_damping", "N.s/m", "Wellbore contact damping c_w (eq 5.17)", (0.0, INF), |c| &mut c.wall.damping),
    Parameter::real("tangential_static_friction", "1", "Wall friction mu_s, tangential (whirl)", (0.0, INF), |c| &mut c.tangential_friction.static_coefficient).tunable(),
    Parameter::real("tangential_kinetic_friction", "1", "Wall friction mu_k, tangential (whirl)", (0.0, INF), |c| &mut c.tangential_friction.kinetic_coefficient).tunable(),
    Parameter::real("axial_static_friction", "1", "Wall friction mu_s, axial", (0.0, INF), |c| &mut c.axial_friction.static_coefficient).tunable(),
    Parameter::real("axial_kinetic_friction", "1", "Wall friction mu_k, axial", (0.0, INF), |c| &mut c.axial_friction.kinetic_coefficient).tunable(),
    Parameter::real("motor_speed_setpoint", "rad/s", "Mud motor relative speed bit - housing (constant-speed mode)", (-INF, INF), |c| &mut c.mud_motor.speed).tunable(),
    Parameter::real("motor_speed_per_flow", "", "PDM no-load speed per flow [rad/s per m3/s]", (0.0, INF), |c| &mut c.mud_motor.speed_per_flow).tunable(),
    Parameter::real("motor_torque_per_speed", "N.m.s/rad", "PDM torque per speed below no-load", (0.0, INF), |c| &mut c.mud_motor.torque_per_speed).tunable(),
    Parameter::real("bit_imbalance", "1", "Side force of the bit's cutting structure, turning with the bit, as a fraction of WOB (0: balanced, the thesis)", (0.0, INF), |c| &mut c.bit_imbalance).tunable(),
    Parameter::real("motor_rotor_mass", "kg", "Power-section rotor mass whose nutation shakes the housing (0: ideal motor, the thesis)", (0.0, INF), |c| &mut c.mud_motor.rotor_mass),
    Parameter::real("motor_rotor_eccentricity", "m", "Offset of the power-section rotor axis from the stator axis", (0.0, INF), |c| &mut c.mud_motor.rotor_eccentricity),
    Parameter::real("fluid_density", "kg/m3", "Mud density: the fluid's lateral added mass (with added_mass on)", (0.0, INF), |c| &mut c.fluid_density),
    Parameter::real("bend_angle", "rad", "Bent housing: the bend (0: straight, the thesis; at most 0.1 rad, where the BHA's axis still lies along the hole's)", (0.0, 0.1), |c| &mut c.mud_motor.bend_angle),
    Parameter::real("bend_position", "m", "Bent housing: distance of the bend above the bit face (the nearest joint inside the motor housing)", (0.0, INF), |c| &mut c.mud_motor.bend_position),
    Parameter::real("toolface", "rad", "Bent housing: the side the bit points to at the start, clockwise looking downhole from the high side", (-INF, INF), |c| &mut c.mud_motor.toolface),
    Parameter::real("fatigue_endurance_limit", "Pa", "S-N curve: stress amplitude below which a cycle does no fatigue damage", (1.0, INF), |c| &mut c.fatigue.endurance_limit),
    Parameter::real("fatigue_cycles_at_endurance", "1", "S-N curve: cycles to failure at the endurance limit", (1.0, INF), |c| &mut c.fatigue.cycles_at_endurance),
    Parameter::real("fatigue_exponent", "1", "S-N curve: Basquin slope m, N = N_e (S_e / S_a)^m above the endurance limit", (1.0, INF), |c| &mut c.fatigue.exponent),
    Parameter::real("bit_contact_stiffness", "N/m", "Rock contact stiffness of a bit-rock unit that publishes no interface linearisation (docs/PORTS.md 6.3): the held WOB is followed by it inside the step; 0 with bit_contact_damping 0: the loads are held", (0.0, INF), |c| &mut c.bit_contact_stiffness),
    Parameter::real("bit_contact_damping", "N.s/m", "Rock contact damping of such a unit (see bit_contact_stiffness)", (0.0, INF), |c| &mut c.bit_contact_damping),
    Parameter::real("top_axial_damping", "N.s/m", "Damper of the top axial spring", (0.0, INF), |c| &mut c.top.axial_damping),
    Parameter::real("top_torsional_damping", "N.m.s/rad", "Damper of the top torsional spring", (0.0, INF), |c| &mut c.top.torsional_damping),
];
