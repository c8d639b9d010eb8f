//! The BHA FMU adapter: the variable table and the glue to [`Bha`]. Nothing else.
//!
//! The BHA's structure (components, body counts, modes) comes from the JSON config in the
//! FMU's resources; the scalar parameters below may be set during initialization, and
//! `exit_initialization` rebuilds the BHA from them (the internal step and the rest shape on
//! the low side depend on them).

use fmi2::port::{Alternation, ExtrapolationError};
use fmi2::{Implausible, Model, Plausible, StepError, UnitInfo, Variable};
use serde::{Deserialize, Serialize};

use crate::parameters::PARAMETERS;
use crate::{Bha, BhaError, BodyOutput, Config, JointOutput, ProbeOutput, SensorOutput};

/// Per-body, per-joint and per-probe outputs: name, unit, description, field.
type Field<T, V> = fn(&mut T) -> &mut V;

#[rustfmt::skip]
const BODY_REALS: [(&str, &str, &str, Field<BodyOutput, f64>); 7] = [
    ("x", "m", "Lateral position of the body centre, x (right looking downhole)", |b| &mut b.x),
    ("y", "m", "Lateral position of the body centre, y (high side)", |b| &mut b.y),
    ("radial_offset", "m", "Distance of the body centre from the hole axis (eq 5.15)", |b| &mut b.radial_offset),
    ("whirl_angle", "rad", "atan2(y, x) of the body centre (eq 5.16)", |b| &mut b.whirl_angle),
    ("whirl_speed", "rad/s", "Whirl speed of the body centre; opposite to the spin is backward whirl", |b| &mut b.whirl_speed),
    ("spin_speed", "rad/s", "Spin about the body axis", |b| &mut b.spin_speed),
    ("contact_force", "N", "Wellbore normal contact force", |b| &mut b.contact_force),
];

#[rustfmt::skip]
const BODY_FLAGS: [(&str, &str, Field<BodyOutput, bool>); 2] = [
    ("in_contact", "The body touches the wellbore wall", |b| &mut b.in_contact),
    ("sliding", "The wall friction slides (false: rolls without slip or no contact)", |b| &mut b.sliding),
];

#[rustfmt::skip]
const JOINT_REALS: [(&str, &str, &str, Field<JointOutput, f64>); 8] = [
    ("bending_moment", "N.m", "Bending moment in the joint above body j", |j| &mut j.bending_moment),
    ("axial_force", "N", "Axial force in the joint above body j, positive in compression", |j| &mut j.axial_force),
    ("torque", "N.m", "Torque carried by the joint above body j (the motor's at its bearing)", |j| &mut j.torque),
    ("bending_stress", "Pa", "Bending stress M c / I at the outer fibre of the weaker half of the joint above body j", |j| &mut j.bending_stress),
    ("axial_stress", "Pa", "Axial stress in the joint above body j, tension positive", |j| &mut j.axial_stress),
    ("torsional_stress", "Pa", "Torsional shear stress T c / J at the outer fibre of the joint above body j", |j| &mut j.torsional_stress),
    ("von_mises_stress", "Pa", "Von Mises stress at the outer fibre where bending and axial stress add, joint above body j", |j| &mut j.von_mises_stress),
    ("fatigue_damage", "1", "Miner's sum so far of the rainflow-counted fibre stress (worst of four fibres) on the S-N curve, joint above body j", |j| &mut j.fatigue_damage),
];

/// Described "<what> of sensor <name> (<d> m from the bit)".
#[rustfmt::skip]
const SENSOR_REALS: [(&str, &str, &str, Field<SensorOutput, f64>); 6] = [
    ("acceleration_axial", "m/s2", "Axial specific force (a - g, downhole positive) in the turning collar frame", |s| &mut s.acceleration_axial),
    ("acceleration_lateral", "m/s2", "Lateral (radial axis) specific force in the turning collar frame", |s| &mut s.acceleration_lateral),
    ("acceleration_tangential", "m/s2", "Tangential specific force in the turning collar frame", |s| &mut s.acceleration_tangential),
    ("speed", "rad/s", "Spin speed of the collar", |s| &mut s.speed),
    ("bending_moment", "N.m", "Bending moment of the nearest joint", |s| &mut s.bending_moment),
    ("whirl_speed", "rad/s", "Whirl speed of the collar's centre", |s| &mut s.whirl_speed),
];

/// Described "<what> at <probe> (<d> m behind the bit)".
#[rustfmt::skip]
const PROBE_REALS: [(&str, &str, &str, Field<ProbeOutput, f64>); 5] = [
    ("x", "m", "Lateral x", |p| &mut p.x),
    ("y", "m", "Lateral y", |p| &mut p.y),
    ("radial_offset", "m", "Radial offset", |p| &mut p.radial_offset),
    ("whirl_speed", "rad/s", "Whirl speed", |p| &mut p.whirl_speed),
    ("contact_force", "N", "Wall contact force", |p| &mut p.contact_force),
];

/// What a real BHA can reach; outside, a step returns fmi2Warning naming the output. 200 rad/s
/// (1900 rpm) is twice a high-speed turbine's bit speed (the default run: 18.9 rad/s, stick-slip
/// peaks about three times the mean), 10 m/s of axial bit speed a free fall of 5 m, 2e7 N in the
/// top link twice the largest derrick rating. Port outputs only: the per-body checks would cost
/// a pass over every body per step.
#[rustfmt::skip]
const PLAUSIBLE: [Plausible<Bha>; 3] = [
    Plausible { variable: "bit_speed", unit: "rad/s", min: -200.0, max: 200.0, value: |m| m.outputs.bit_speed },
    Plausible { variable: "bit_velocity", unit: "m/s", min: -10.0, max: 10.0, value: |m| m.outputs.bit_velocity },
    Plausible { variable: "top_force", unit: "N", min: -2e7, max: 2e7, value: |m| m.outputs.top_force },
];

/// What the adapter keeps between its calls, saved with the model.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(crate) struct AdapterState {
    /// The bit loads the BHA was settled under at `fmi2ExitInitializationMode`, until the first
    /// step (see `do_step`).
    settled_under: Option<(f64, f64)>,
    /// The WOB's reversals from one communication point to the next, and the warning they
    /// gave, until the wrapper reports it.
    wob_alternation: Alternation,
    /// How far the bit–rock unit's view of the bit strays (`Bha::check_bit_view`), and what it
    /// found once, until the adapter words it.
    pub(crate) bit_view: ExtrapolationError,
    pub(crate) bit_view_off: Option<(f64, f64)>,
    coupling_warning: Option<String>,
}

fn step_error(e: BhaError) -> StepError {
    match e {
        BhaError::BadStep(_) | BhaError::NonFiniteInput { .. } => StepError::Discard(e.to_string()),
        _ => StepError::Error(e.to_string()),
    }
}

impl Model for Bha {
    type Config = Config;

    const INFO: UnitInfo = UnitInfo {
        model_name: "bha",
        model_identifier: "bha",
        description: "Bottom-hole assembly: 3-D multibody rigid cylinders with wellbore contact, stick-slip/rolling friction, whirl and the mud motor (thesis §5.2-5.5)",
        default_start: 0.0,
        default_stop: 10.0,
        default_step: 1e-4,
    };

    fn new(config: &Config) -> Result<Self, String> {
        Bha::new(config).map_err(|e| e.to_string())
    }

    fn variables(config: &Config) -> Vec<Variable<Self>> {
        use fmi2::port::{
            expansion_rows, mud_flow_row, BHA as ROLE, BHA_BIT as BIT, BHA_TOP as TOP,
        };
        use fmi2::port::{ANGLE, FORCE, MOTION_TIME, POSITION, SPEED, TORQUE, VELOCITY};
        let advanced =
            " Advanced by its rate (velocity/speed) from the time it is set until it is set again.";
        let mut v = vec![
            TOP.row(&POSITION, format!("Axial displacement of the drill string's bottom from its start, downhole positive.{advanced}"), |m: &mut Bha| &mut m.inputs.top_position),
            TOP.row(&VELOCITY, "Axial velocity of the drill string's bottom, downhole positive", |m: &mut Bha| &mut m.inputs.top_velocity),
            TOP.row(&ANGLE, format!("Rotation of the drill string's bottom, clockwise from above positive, unbounded.{advanced}"), |m: &mut Bha| &mut m.inputs.top_angle),
            TOP.row(&SPEED, "Angular speed of the drill string's bottom", |m: &mut Bha| &mut m.inputs.top_speed),
            BIT.row(&FORCE, "Weight on bit from the bit-rock unit, positive pushing the bit uphole", |m: &mut Bha| &mut m.inputs.bit_force),
            BIT.row(&TORQUE, "Torque on bit from the bit-rock unit, positive resisting clockwise rotation", |m: &mut Bha| &mut m.inputs.bit_torque),
        ];
        v.extend(mud_flow_row(
            &ROLE,
            "Mud flow through the motor (drives the PDM)",
            |m: &mut Bha| &mut m.inputs.mud_flow_rate,
        ));
        v.extend(expansion_rows(BIT, |m: &mut Bha| &mut m.inputs.bit_linearisation, [
            "Interface linearisation from the bit-rock unit: dWOB/d bit_position (0: WOB held over the step)",
            "Interface linearisation: dWOB/d bit_velocity",
            "Interface linearisation: dWOB/dt with the bit's axial motion held",
            "Interface linearisation: dTOB/dWOB at fixed bit speed",
            "Interface linearisation: dTOB/d bit_speed at fixed WOB",
            "Interface linearisation: the time bit_force and bit_torque belong to",
            "Interface linearisation: the bit position bit_force and bit_torque belong to (off bottom: where the contact force would reach 0)",
            "Interface linearisation: the bit velocity they belong to",
            "Interface linearisation: the bit speed they belong to",
        ]));
        v.extend([
            TOP.row(&FORCE, "Axial force in the top connection, positive in compression", |m: &mut Bha| &mut m.outputs.top_force),
            TOP.row(&TORQUE, "Torque the BHA exerts on the drill string, positive resisting clockwise rotation", |m: &mut Bha| &mut m.outputs.top_torque),
            BIT.row(&POSITION, "Axial displacement of the bit from its start, downhole positive", |m: &mut Bha| &mut m.outputs.bit_position),
            BIT.row(&VELOCITY, "Axial velocity of the bit", |m: &mut Bha| &mut m.outputs.bit_velocity),
            BIT.row(&ANGLE, "Rotation of the bit, clockwise from above positive, unbounded", |m: &mut Bha| &mut m.outputs.bit_angle),
            BIT.row(&SPEED, "Angular speed of the bit", |m: &mut Bha| &mut m.outputs.bit_speed),
            BIT.row(&MOTION_TIME, "The time bit_position, bit_velocity, bit_angle and bit_speed belong to (optional port extension for the bit-rock unit)", |m: &mut Bha| &mut m.outputs.bit_motion_time),
            Variable::output("motor_torque", "N.m", "Torque the mud motor gives the bit (reaction on the housing)", |m: &mut Bha| &mut m.outputs.motor_torque),
            Variable::output("motor_speed", "rad/s", "Speed of the bit relative to the motor housing", |m: &mut Bha| &mut m.outputs.motor_speed),
            Variable::output("fatigue_damage_max", "1", "Largest Miner's sum of any joint so far (joint[j].fatigue_damage)", |m: &mut Bha| &mut m.outputs.fatigue_damage_max),
            Variable::output("fatigue_worst_joint", "1", "Index j of the joint with the largest fatigue damage", |m: &mut Bha| &mut m.outputs.fatigue_worst_joint),
        ]);
        let n = config.body_count();
        for i in 0..n {
            for (field, unit, description, access) in BODY_REALS {
                v.push(Variable::output(
                    format!("body[{i}].{field}"),
                    unit,
                    description,
                    move |m: &mut Bha| access(&mut m.outputs.bodies[i]),
                ));
            }
            for (field, description, access) in BODY_FLAGS {
                v.push(Variable::boolean_output(
                    format!("body[{i}].{field}"),
                    description,
                    move |m: &mut Bha| access(&mut m.outputs.bodies[i]),
                ));
            }
        }
        for j in 0..n.saturating_sub(1) {
            for (field, unit, description, access) in JOINT_REALS {
                v.push(Variable::output(
                    format!("joint[{j}].{field}"),
                    unit,
                    description,
                    move |m: &mut Bha| access(&mut m.outputs.joints[j]),
                ));
            }
        }
        for (k, p) in config.probes.iter().enumerate() {
            let at = format!(
                " at {} ({} m behind the bit)",
                p.name, p.distance_behind_bit
            );
            for (field, unit, description, access) in PROBE_REALS {
                v.push(Variable::output(
                    format!("probe[{k}].{field}"),
                    unit,
                    format!("{description}{at}"),
                    move |m: &mut Bha| access(&mut m.outputs.probes[k]),
                ));
            }
        }
        for (k, sensor) in config.sensors.iter().enumerate() {
            let at = format!(
                " of sensor {} ({} m from the bit)",
                sensor.name, sensor.distance_from_bit
            );
            for (field, unit, description, access) in SENSOR_REALS {
                v.push(Variable::output(
                    format!("sensor[{k}].{field}"),
                    unit,
                    format!("{description}{at}"),
                    move |m: &mut Bha| access(&mut m.outputs.sensors[k]),
                ));
            }
        }
        v.extend(fmi2::parameter::variables(&PARAMETERS, |m: &mut Bha| {
            &mut m.assembly.config
        }));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        let mut rebuilt =
            Bha::with_inputs(&self.assembly.config, self.inputs).map_err(|e| e.to_string())?;
        rebuilt.state.time = self.state.time;
        rebuilt.refresh_outputs();
        rebuilt.adapter.settled_under = Some((rebuilt.inputs.bit_force, rebuilt.inputs.bit_torque));
        *self = rebuilt;
        Ok(())
    }

    fn calculate_outputs(&mut self) {
        self.refresh_outputs();
    }

    fn set_start_time(&mut self, start: f64) {
        self.state.time = start;
    }

    fn internal_step(&self) -> f64 {
        self.internal_step
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        // A master that sets the bit loads only after initialization (a container FMU that
        // cuts the loop there hands every unit 0 for what comes round it) would start the BHA
        // off its rest: it settles again under the loads of the first step.
        if let Some(settled) = self.adapter.settled_under.take() {
            if settled != (self.inputs.bit_force, self.inputs.bit_torque) {
                self.exit_initialization().map_err(StepError::Error)?;
                self.adapter.settled_under = None;
            }
        }
        // The master's clock: the bit loads' reference time is on it.
        self.state.time = time;
        self.step(step).map_err(step_error)?;
        if let Some((share, mean)) = self.adapter.wob_alternation.record(self.inputs.bit_force) {
            self.adapter.coupling_warning = Some(format!(
                "bit_force reversed its change at {}% of the last {} communication points, about a mean of {} N: the bit rings on the rock within a step of {} s and the coupling does not hold; these results are not the model's. Take a smaller communication step (docs/PORTS.md 6.4 gives the largest per master type)",
                (100.0 * share).round(), fmi2::port::ALTERNATION_MEMORY, fmi2::Shortest(mean.round()), fmi2::Shortest((step * 1e9).round() / 1e9)
            ));
        }
        if let Some((share, mean)) = self.adapter.bit_view_off.take() {
            self.adapter.coupling_warning.get_or_insert(format!(
                "the bit's motion strayed from the line the bit-rock unit extrapolated it along by {}% of the WOB (RMS over the last {} communication points on the rock, about a mean of {} N) with a step of {} s: the coupling does not hold, and the WOB and the hole drilled are off by about as much; take a smaller communication step (docs/PORTS.md 6.4 gives the largest per master type)",
                fmi2::Shortest((1000.0 * share).round() / 10.0), fmi2::port::EXTRAPOLATION_MEMORY, fmi2::Shortest(mean.round()), fmi2::Shortest((step * 1e9).round() / 1e9)
            ));
        }
        Ok(())
    }

    fn implausible(&self) -> Option<Implausible> {
        Plausible::first_outside(&PLAUSIBLE, self)
    }

    fn coupling_warning(&mut self) -> Option<String> {
        self.adapter.coupling_warning.take()
    }

    /// The bodies, probes and sensors the variable table has, in the BHA and in the
    /// configuration it is rebuilt from at `fmi2ExitInitializationMode`, component by
    /// component.
    fn check_restored(&self, configured: &Self) -> Result<(), String> {
        let counts = |m: &Bha| {
            [
                ("bodies", m.state.bodies.len()),
                ("probes", m.outputs.probes.len()),
                ("sensors", m.outputs.sensors.len()),
                ("configured probes", m.assembly.config.probes.len()),
                ("configured sensors", m.assembly.config.sensors.len()),
                ("components", m.assembly.config.components.len()),
            ]
        };
        for ((what, held), (_, expected)) in counts(self).into_iter().zip(counts(configured)) {
            if held != expected {
                return Err(format!(
                    "the state holds {held} {what}, this configuration {expected}"
                ));
            }
        }
        let pairs = self
            .assembly
            .config
            .components
            .iter()
            .zip(&configured.assembly.config.components);
        for (i, (c, e)) in pairs.enumerate() {
            if c.bodies != e.bodies {
                return Err(format!(
                    "the state's component {} ({}) has {} bodies, this configuration's {}",
                    i + 1,
                    e.name,
                    c.bodies,
                    e.bodies
                ));
            }
        }
        self.check_lengths()
    }
}
