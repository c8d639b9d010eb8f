//! The drill string's scalar parameters, each declared once (name, unit, range, meaning, field
//! of [`Config`]): [`Config::validate`], the FMU's parameters and the parameter reference in
//! the docs come from this table; the defaults are `Config::default()`. The sections, survey
//! and segment counts are the configuration's structure, not parameters.

use fmi2::model::MIN_INTERNAL_STEP;

use crate::config::Config;

type Parameter = fmi2::Parameter<Config>;

const INF: f64 = f64::INFINITY;
// Minima of what must be positive (FMI 2.0 has no exclusive minimum; f64::MIN_POSITIVE, what
// stood here, is no physical bound): a hole of 1 cm radius, narrower than any drilled (slim-hole
// coring bits start near 38 mm); a tenth of a m/s2, below the Moon's 1.6; a stick spring of
// 1 kN/m, 1e-4 of Appx C's, below which no segment stays stuck under its own friction.
const MIN_WELLBORE_RADIUS: f64 = 0.01;
const MIN_GRAVITY: f64 = 0.1;
const MIN_STICK_STIFFNESS: f64 = 1e3;

#[rustfmt::skip]
pub const PARAMETERS: [Parameter; 22] = [
    Parameter::real("wellbore_radius", "m", "Wellbore radius r_w (Appx C 0.10)", (MIN_WELLBORE_RADIUS, INF), |c| &mut c.wellbore_radius),
    Parameter::real("gravity", "m/s2", "Gravitational acceleration", (MIN_GRAVITY, INF), |c| &mut c.gravity),
    Parameter::real("bha_length", "m", "Length from the bottom port to the bit, to place the agitator behind the bit", (0.0, INF), |c| &mut c.bha_length),
    Parameter::real("max_internal_step", "s", "Upper limit of the internal integration step (the stability limit may set a smaller one)", (MIN_INTERNAL_STEP, INF), |c| &mut c.max_internal_step),
    Parameter::real("bottom_contact_stiffness", "N/m", "Stiffness of the contact below the bottom port when the unit there publishes no interface linearisation (a vendor bit-rock unit's rock contact, docs/PORTS.md 6.3); 0 with bottom_contact_damping 0: its loads are held over the step", (0.0, INF), |c| &mut c.bottom_contact_stiffness),
    Parameter::real("bottom_contact_damping", "N.s/m", "Damping of that contact (see bottom_contact_stiffness)", (0.0, INF), |c| &mut c.bottom_contact_damping),
    Parameter::real("mud_density", "kg/m3", "Mud density rho_m", (0.0, INF), |c| &mut c.fluid.mud_density),
    Parameter::real("friction_factor_inner", "1", "Weisbach friction factor of the pipe flow alpha_p (eq 3.14)", (0.0, INF), |c| &mut c.fluid.friction_factor_inner),
    Parameter::real("friction_factor_outer", "1", "Weisbach friction factor of the annular flow alpha_a (eq 3.13)", (0.0, INF), |c| &mut c.fluid.friction_factor_outer),
    Parameter::real("rotational_viscosity", "Pa.s", "Equivalent viscosity of the fluid resistance to rotation mu_e (eq 3.20)", (0.0, INF), |c| &mut c.fluid.rotational_viscosity),
    Parameter::real("axial_static_friction", "1", "Axial static friction coefficient, separate mode (thesis 0.40)", (0.0, INF), |c| &mut c.friction.axial.static_coefficient),
    Parameter::real("axial_kinetic_friction", "1", "Axial kinetic friction coefficient, separate mode (thesis 0.35)", (0.0, INF), |c| &mut c.friction.axial.kinetic_coefficient),
    Parameter::real("rotating_static_friction", "1", "Rotating static friction coefficient, separate mode (thesis 0.25)", (0.0, INF), |c| &mut c.friction.rotating.static_coefficient),
    Parameter::real("rotating_kinetic_friction", "1", "Rotating kinetic friction coefficient, separate mode (thesis 0.20)", (0.0, INF), |c| &mut c.friction.rotating.kinetic_coefficient),
    Parameter::real("combined_static_friction", "1", "Static friction coefficient, combined mode", (0.0, INF), |c| &mut c.friction.combined.static_coefficient),
    Parameter::real("combined_kinetic_friction", "1", "Kinetic friction coefficient, combined mode", (0.0, INF), |c| &mut c.friction.combined.kinetic_coefficient),
    Parameter::real("stick_stiffness", "N/m", "Stick-spring stiffness of the friction element K (Appx C 1e7)", (MIN_STICK_STIFFNESS, INF), |c| &mut c.friction.stick_stiffness),
    Parameter::real("stick_damping", "N.s/m", "Stick damper of the friction element C (Appx C 1e5)", (0.0, INF), |c| &mut c.friction.stick_damping),
    Parameter::real("stick_velocity", "m/s", "Stick band: the contact sticks below this sliding speed (Appx C 5e-4)", (0.0, INF), |c| &mut c.friction.stick_velocity),
    Parameter::real("agitator_amplitude", "N", "Agitator force amplitude A (thesis §4.8: 200 kN)", (0.0, INF), |c| &mut c.agitator.amplitude),
    Parameter::real("agitator_frequency", "rad/s", "Agitator angular frequency (thesis §4.8: 125 rad/s); a flow-rate table in the configuration overrides it", (0.0, INF), |c| &mut c.agitator.frequency),
    Parameter::real("agitator_distance_behind_bit", "m", "Distance from the bit up to the agitator (thesis §4.8: 650 m)", (0.0, INF), |c| &mut c.agitator.distance_behind_bit),
];
