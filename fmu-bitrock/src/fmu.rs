//! The bit–rock FMU adapter: the variable table and the glue to [`BitRock`]. Nothing else.

use fmi2::{Implausible, Model, Plausible, StepError, UnitInfo, Variable};

use crate::bit_rock::{BitRock, BitRockParams, PARAMETERS};

/// Where a Real variable lives in the unit.
type Field = fn(&mut BitRock) -> &mut f64;

/// What a real bit can see; outside, a step returns fmi2Warning naming the output (the law
/// itself is finite for any input). 2e6 N of WOB is ten times the largest bit rating (~90 t for
/// a 12 1/4 in PDC), 2e5 N.m of torque ten times a big bit's stall torque, 0.1 m/s (360 m/h)
/// several times the fastest drilling.
#[rustfmt::skip]
const PLAUSIBLE: [Plausible<BitRock>; 3] = [
    Plausible { variable: "bit_force", unit: "N", min: -2e6, max: 2e6, value: |m| m.forces.wob },
    Plausible { variable: "bit_torque", unit: "N.m", min: -2e5, max: 2e5, value: |m| m.forces.tob },
    Plausible { variable: "rop", unit: "m/s", min: 0.0, max: 0.1, value: |m| m.forces.rop },
];

impl Model for BitRock {
    type Config = BitRockParams;

    const INFO: UnitInfo = UnitInfo {
        model_name: "bitrock",
        model_identifier: "bitrock",
        description: "Bit-rock interaction: WOB and torque on bit from the bit's motion, rate of penetration, hole depth (thesis §3.6, §4.5)",
        default_start: 0.0,
        default_stop: 10.0,
        default_step: 1e-4,
    };

    fn new(config: &BitRockParams) -> Result<Self, String> {
        BitRock::new(config.clone())
    }

    fn variables(_config: &BitRockParams) -> Vec<Variable<Self>> {
        const MOTION: [&str; 4] = ["bit_position", "bit_velocity", "bit_angle", "bit_speed"];
        let advanced = " Held over a step, the position/angle advanced by velocity/speed x step until set again.";
        let mut v = vec![
            Variable::input(
                "bit_position",
                "m",
                format!(
                    "Axial displacement of the bit from its start, downhole positive.{advanced}"
                ),
                |m: &mut BitRock| &mut m.motion.position,
            ),
            Variable::input(
                "bit_velocity",
                "m/s",
                "Axial velocity of the bit, downhole positive",
                |m: &mut BitRock| &mut m.motion.velocity,
            ),
            Variable::input(
                "bit_angle",
                "rad",
                format!("Rotation of the bit, clockwise from above positive, unbounded.{advanced}"),
                |m: &mut BitRock| &mut m.motion.angle,
            ),
            Variable::input(
                "bit_speed",
                "rad/s",
                "Angular speed of the bit, clockwise from above positive",
                |m: &mut BitRock| &mut m.motion.speed,
            ),
            Variable::input(
                "bit_motion_time",
                "s",
                "Optional: the time bit_position, bit_velocity, bit_angle and bit_speed belong to (the BHA's bit_motion_time); before the step's start or unconnected, they belong to the start of the step",
                |m: &mut BitRock| &mut m.motion_time,
            ),
            Variable::output(
                "bit_force",
                "N",
                "Weight on bit (WOB): axial force of the rock on the bit, positive in compression",
                |m: &mut BitRock| &mut m.forces.wob,
            )
            .depends_on(&MOTION),
            Variable::output(
                "bit_torque",
                "N.m",
                "Torque on bit (TOB), positive when it resists clockwise rotation",
                |m: &mut BitRock| &mut m.forces.tob,
            )
            .depends_on(&MOTION),
            Variable::output(
                "rop",
                "m/s",
                "Rate of penetration (eq 3.34), >= 0",
                |m: &mut BitRock| &mut m.forces.rop,
            )
            .depends_on(&MOTION),
            Variable::output(
                "depth_of_cut",
                "m",
                "Depth of cut per revolution, 2 pi ROP / bit speed (eq 3.33)",
                |m: &mut BitRock| &mut m.forces.depth_of_cut,
            )
            .depends_on(&MOTION),
            Variable::output(
                "hole_depth",
                "m",
                "Measured depth of the hole bottom",
                |m: &mut BitRock| &mut m.hole_depth,
            ),
            Variable::output(
                "penetration",
                "m",
                "Penetration of the bit into the rock spring; negative while off bottom",
                |m: &mut BitRock| &mut m.forces.penetration,
            )
            .depends_on(&MOTION),
            Variable::output(
                "torque_friction",
                "N.m",
                "Friction part of the torque on bit, WOB r_b mu(speed) (eq 3.30)",
                |m: &mut BitRock| &mut m.forces.torque_friction,
            )
            .depends_on(&MOTION),
            Variable::output(
                "torque_cutting",
                "N.m",
                "Cutting part of the torque on bit, WOB r_b xi sqrt(depth_of_cut / r_b) (eq 3.31)",
                |m: &mut BitRock| &mut m.forces.torque_cutting,
            )
            .depends_on(&MOTION),
            Variable::output(
                "mse",
                "Pa",
                "Mechanical specific energy WOB/A + speed TOB/(A ROP); 0 while not drilling",
                |m: &mut BitRock| &mut m.forces.mse,
            )
            .depends_on(&MOTION),
            Variable::boolean_output(
                "on_bottom",
                "The bit presses on the rock",
                |m: &mut BitRock| &mut m.forces.on_bottom,
            )
            .depends_on(&MOTION),
        ];
        #[rustfmt::skip]
        let linearisation: [(&str, &str, &str, Field); 9] = [
            ("bit_force_d_position", "N/m", "Interface linearisation: dWOB/d bit_position", |m| &mut m.linearisation.force_d_position),
            ("bit_force_d_velocity", "N.s/m", "Interface linearisation: dWOB/d bit_velocity", |m| &mut m.linearisation.force_d_velocity),
            ("bit_force_d_time", "N/s", "Interface linearisation: dWOB/dt with the bit's axial motion held (the hole drilled on, the bit turning on)", |m| &mut m.linearisation.force_d_time),
            ("bit_torque_d_force", "m", "Interface linearisation: dTOB/dWOB at fixed bit speed", |m| &mut m.linearisation.torque_d_force),
            ("bit_torque_d_speed", "N.m.s/rad", "Interface linearisation: dTOB/d bit_speed at fixed WOB", |m| &mut m.linearisation.torque_d_speed),
            ("bit_reference_time", "s", "Interface linearisation: the time bit_force, bit_torque and their derivatives belong to", |m| &mut m.linearisation.reference_time),
            ("bit_reference_position", "m", "Interface linearisation: the bit position they belong to (bit_position advanced to bit_reference_time); off bottom, where the contact force would reach 0", |m| &mut m.linearisation.reference_position),
            ("bit_reference_velocity", "m/s", "Interface linearisation: the bit velocity they belong to", |m| &mut m.linearisation.reference_velocity),
            ("bit_reference_speed", "rad/s", "Interface linearisation: the bit speed they belong to", |m| &mut m.linearisation.reference_speed),
        ];
        for (name, unit, description, field) in linearisation {
            let output = Variable::output(name, unit, description, field);
            v.push(if name == "bit_reference_time" {
                output
            } else {
                output.depends_on(&MOTION)
            });
        }
        v.extend(fmi2::parameter::variables(
            &PARAMETERS,
            |m: &mut BitRock| &mut m.params,
        ));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        self.params.validate()?;
        self.hole_depth = self.params.initial_hole_depth;
        Ok(())
    }

    fn set_start_time(&mut self, start: f64) {
        self.time = start;
    }

    fn calculate_outputs(&mut self) {
        self.update_outputs();
    }

    fn internal_step(&self) -> f64 {
        crate::bit_rock::MAX_INTERNAL_STEP
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        // The master's clock, not a sum of steps: the reference time must match the other side's.
        self.time = time;
        self.step(step);
        if !self.drilled.is_finite() {
            return Err(StepError::Error(format!(
                "the drilled depth became {} at t = {}",
                self.drilled,
                time + step
            )));
        }
        Ok(())
    }

    fn implausible(&self) -> Option<Implausible> {
        Plausible::first_outside(&PLAUSIBLE, self)
    }
}
