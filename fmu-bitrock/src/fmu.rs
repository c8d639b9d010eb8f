//! The bit–rock FMU adapter: the variable table and the glue to [`BitRock`]. Nothing else.

use fmi2::{Implausible, Model, Plausible, StepError, UnitInfo, Variable};

use crate::bit_rock::{BitRock, BitRockParams, PARAMETERS};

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
        use fmi2::port::{
            bit_motion_inputs, expansion_outputs, BITROCK_BIT as BIT, BIT_MOTION as MOTION, FORCE,
            TORQUE,
        };
        let mut v = bit_motion_inputs(
            |m: &mut BitRock| &mut m.motion,
            Some(|m: &mut BitRock| &mut m.motion_time),
        );
        v.extend([
            BIT.row(
                &FORCE,
                "Weight on bit (WOB): axial force of the rock on the bit, positive in compression",
                |m: &mut BitRock| &mut m.forces.wob,
            ),
            BIT.row(
                &TORQUE,
                "Torque on bit (TOB), positive when it resists clockwise rotation",
                |m: &mut BitRock| &mut m.forces.tob,
            ),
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
        ]);
        v.extend(expansion_outputs(|m: &mut BitRock| &mut m.linearisation));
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
