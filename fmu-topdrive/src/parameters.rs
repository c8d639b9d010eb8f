//! The top drive's parameters, each declared once (name, unit, range, meaning, field of
//! [`Params`]): [`Params::validate`](crate::Params::validate), the FMU's parameters and the
//! parameter reference in the docs all come from this table; the defaults are `Params::default()`.
//! The modes are the Rust enums themselves, FMI enumerations whose items each enum declares
//! ([`fmi2::Enumeration`]).

use fmi2::model::MIN_INTERNAL_STEP;

use crate::control::ControlMode;
use crate::hoist::HoistMode;
use crate::supply::DriveMode;
use crate::Params;

type Parameter = fmi2::Parameter<Params>;

const INF: f64 = f64::INFINITY;

// Minima of the parameters that must be positive: FMI 2.0 has no exclusive minimum, and
// f64::MIN_POSITIVE (what stood here) is no physical bound. Each is decades below any rig's
// value (Table B.1: 2300 V, 377 rad/s, 0.26 Ohm, 3.2e-3 H, 7031 kg, 9.3e6 N/m) yet still the
// thing it names: volts and rad/s of a motor that turns at all, 1e-4 kg.m2 of a small servo
// rotor, 0.1 A, 1 N.m, 1e-3 rad/s of slip, a gearbox of 1000:1 either way, 1 kg, a 1 kN/m cable,
// 1 N/m of string, a feed of 3.6 mm/h. Time constants stop at the internal-step floor.
/// Resistances [Ohm] and inductances [H]: a micro-ohm and a micro-henry.
const OHM: f64 = 1e-6;
const HENRY: f64 = 1e-6;
/// Filter and controller time constants [s]: none shorter than the internal step can resolve.
const TIME: f64 = MIN_INTERNAL_STEP;

#[rustfmt::skip]
pub const PARAMETERS: [Parameter; 45] = [
    Parameter::enumeration::<DriveMode>("drive_mode", "Motor supply: direct-on-line at the rated grid, or a V/f drive with PI speed control", |p| &mut p.drive_mode),
    Parameter::enumeration::<ControlMode>("control_mode", "Torsional-vibration control through the V/f drive (drive_mode variable_frequency): the stiff speed loop, soft_torque (speed loop tuned to the string impedance, SPE 119958) or z_torque (speed corrected by torque fluctuation / Z, SPE/IADC 173037)", |p| &mut p.control.mode),
    Parameter::enumeration::<HoistMode>("hoist_mode", "Drawworks: prescribed block velocity, auto-driller WOB, or auto-driller ROP (WOB-limited)", |p| &mut p.hoist_mode).tunable(),
    Parameter::integer("motor_pole_pairs", "Motor pole pairs (4 poles: 2)", (1, 64), |p| &mut p.motor.pole_pairs),
    Parameter::real("motor_rated_voltage", "V", "Rated supply voltage, line-to-line RMS (Table B.1: 2300 V)", (1.0, INF), |p| &mut p.motor.rated_voltage),
    Parameter::real("motor_rated_frequency", "rad/s", "Rated supply angular frequency; the direct-on-line frequency (377 rad/s = 60 Hz)", (1.0, INF), |p| &mut p.motor.rated_frequency),
    Parameter::real("motor_stator_resistance", "Ohm", "Stator resistance R_s", (OHM, INF), |p| &mut p.motor.stator_resistance),
    Parameter::real("motor_rotor_resistance", "Ohm", "Rotor resistance referred to the stator R_r", (OHM, INF), |p| &mut p.motor.rotor_resistance),
    Parameter::real("motor_stator_leakage_inductance", "H", "Stator leakage inductance L_ls", (HENRY, INF), |p| &mut p.motor.stator_leakage_inductance),
    Parameter::real("motor_rotor_leakage_inductance", "H", "Rotor leakage inductance L_lr", (HENRY, INF), |p| &mut p.motor.rotor_leakage_inductance),
    Parameter::real("motor_magnetizing_inductance", "H", "Magnetizing inductance L_m", (HENRY, INF), |p| &mut p.motor.magnetizing_inductance),
    Parameter::real("motor_inertia", "kg.m2", "Rotor inertia J_m", (1e-4, INF), |p| &mut p.motor.inertia),
    Parameter::real("motor_damping", "N.m.s/rad", "Rotor viscous damping R_m", (0.0, INF), |p| &mut p.motor.damping),
    Parameter::real("vfd_base_frequency", "rad/s", "V/f drive: stator frequency at which rated voltage is reached (field weakening above)", (1.0, INF), |p| &mut p.vfd.base_frequency).tunable(),
    Parameter::real("vfd_boost_voltage", "V", "V/f drive: low-frequency voltage boost, line-to-line RMS", (0.0, INF), |p| &mut p.vfd.boost_voltage).tunable(),
    Parameter::real("vfd_speed_gain", "N.m.s/rad", "V/f drive: proportional gain of the PI speed controller, motor side", (0.0, INF), |p| &mut p.vfd.speed_gain).tunable(),
    Parameter::real("vfd_speed_integral_time", "s", "V/f drive: integral time of the PI speed controller", (TIME, INF), |p| &mut p.vfd.speed_integral_time).tunable(),
    Parameter::real("vfd_torque_limit", "N.m", "V/f drive: motor torque limit", (1.0, INF), |p| &mut p.vfd.torque_limit).tunable(),
    Parameter::real("vfd_current_limit", "A", "V/f drive: stator current limit, phase RMS (folds the torque limit back)", (0.1, INF), |p| &mut p.vfd.current_limit).tunable(),
    Parameter::real("vfd_current_filter_time", "s", "V/f drive: time constant of the current measurement filter", (TIME, INF), |p| &mut p.vfd.current_filter_time).tunable(),
    Parameter::real("vfd_slip_limit", "rad/s", "V/f drive: largest commanded slip frequency (electrical), below breakdown", (1e-3, INF), |p| &mut p.vfd.slip_limit).tunable(),
    Parameter::real("soft_torque_gain", "N.m.s/rad", "soft_torque (control_mode 1): proportional gain of the speed loop, quill side (tuned at export: 3 Z)", (0.0, INF), |p| &mut p.control.soft_torque_gain).tunable(),
    Parameter::real("soft_torque_integral_gain", "N.m/rad", "soft_torque: integral gain of the speed loop, quill side (tuned at export: apparent inertia x (stick-slip frequency / 2)^2)", (0.0, INF), |p| &mut p.control.soft_torque_integral_gain).tunable(),
    Parameter::real("soft_torque_inertia", "kg.m2", "soft_torque: top-drive inertia the string sees once the measured string torque is fed back (at or above the real inertia: no compensation; tuned at export: 4 Z / stick-slip frequency)", (1e-4, INF), |p| &mut p.control.soft_torque_inertia).tunable(),
    Parameter::real("z_torque_impedance", "N.m.s/rad", "z_torque (control_mode 2): impedance the speed correction divides the band-passed torque by (tuned at export: 3 Z)", (1e-6, INF), |p| &mut p.control.z_torque_impedance).tunable(),
    Parameter::real("torque_filter_time", "s", "soft_torque, z_torque: time constant of the first-order low-pass giving the mean string torque (tuned at export: 3.5 / stick-slip frequency)", (TIME, INF), |p| &mut p.control.torque_filter_time).tunable(),
    Parameter::real("z_torque_lowpass_time", "s", "z_torque: time constant of the first-order low-pass on the torque fluctuation, the band-pass's upper corner; 0: none (tuned at export: 1.4 / stick-slip frequency)", (0.0, INF), |p| &mut p.control.z_torque_lowpass_time).tunable(),
    Parameter::real("z_torque_correction_limit", "1", "z_torque: largest speed correction as a fraction of the speed setpoint", (0.0, INF), |p| &mut p.control.z_torque_correction_limit).tunable(),
    Parameter::real("gear_ratio", "1", "Gearbox reduction, motor speed / quill speed (thesis: 188.4 / desired quill speed)", (1e-3, INF), |p| &mut p.gearbox.ratio),
    Parameter::real("quill_inertia", "kg.m2", "Quill, output shaft and main gear inertia, quill side", (0.0, INF), |p| &mut p.gearbox.quill_inertia),
    Parameter::real("cable_stiffness", "N/m", "Cable-and-derrick spring constant (Table B.1: 9.3e6 N/m)", (1e3, INF), |p| &mut p.hoist.cable_stiffness),
    Parameter::real("cable_damping", "N.s/m", "Cable damping (not in the thesis; about 5 % of critical with the block)", (0.0, INF), |p| &mut p.hoist.cable_damping),
    Parameter::real("block_mass", "kg", "Swivel, travelling block and top drive mass (Table B.1: 7031 kg)", (1.0, INF), |p| &mut p.hoist.block_mass),
    Parameter::real("gravity", "m/s2", "Gravitational acceleration", (0.0, INF), |p| &mut p.hoist.gravity),
    Parameter::real("hook_load_filter_time", "s", "Time constant of the weight-indicator filter the auto-driller reads", (TIME, INF), |p| &mut p.hoist.hook_load_filter_time).tunable(),
    Parameter::real("autodriller_design_string_stiffness", "N/m", "Auto-driller: axial string stiffness the WOB loop is tuned for (gain = 1/(stiffness x response time))", (1.0, INF), |p| &mut p.autodriller.design_string_stiffness).tunable(),
    Parameter::real("autodriller_wob_response_time", "s", "Auto-driller: WOB time constant on the design string", (TIME, INF), |p| &mut p.autodriller.wob_response_time).tunable(),
    Parameter::real("autodriller_wob_integral_time", "s", "Auto-driller: integral time of the WOB loop", (TIME, INF), |p| &mut p.autodriller.wob_integral_time).tunable(),
    Parameter::real("autodriller_max_feed_velocity", "m/s", "Auto-driller: largest line speed it commands, lowering or raising", (1e-6, INF), |p| &mut p.autodriller.max_feed_velocity).tunable(),
    Parameter::real("autodriller_tare_delay", "s", "Auto-driller: time the WOB setpoint must be on before the hook load is tared and the WOB loop starts", (0.0, INF), |p| &mut p.autodriller.tare_delay).tunable(),
    Parameter::real("autodriller_wob_ramp_rate", "N/s", "Auto-driller: largest rate at which the WOB set-point its loop tracks follows wob_setpoint, up or down, from 0 at the tare (the WOB rate of application); 0: no limit (a scenario's wob_ramp_rate = \"tuned\": the string's torsional stiffness x 0.15 of the speed set-point / the bit's dTOB/dWOB)", (0.0, INF), |p| &mut p.autodriller.wob_ramp_rate).tunable(),
    Parameter::real("mud_flow_mean", "m3/s", "Mud pumps: mean flow rate Q_m (Appx C: 0.022); at least mud_flow_pulsation_amplitude, or the pumps would run backwards (checked at initialization: with 0 here, set the amplitude to 0 too)", (0.0, INF), |p| &mut p.pumps.mean_flow_rate).tunable(),
    Parameter::real("mud_flow_pulsation_amplitude", "m3/s", "Mud pumps: flow pulsation amplitude Q_a (Appx C: 0.002); at most mud_flow_mean", (0.0, INF), |p| &mut p.pumps.pulsation_amplitude).tunable(),
    Parameter::real("mud_flow_pulsation_frequency", "rad/s", "Mud pumps: flow pulsation frequency q (Appx C: 25.13)", (0.0, INF), |p| &mut p.pumps.pulsation_frequency).tunable(),
    Parameter::real("max_internal_step", "s", "Longest internal RK4 step; 1e-4 s resolves the 60 Hz electrical dynamics to < 0.001 % torque error", (MIN_INTERNAL_STEP, 1e-3), |p| &mut p.max_internal_step),
];
