//! The drill-string FMU adapter: the variable table and the glue to [`DrillString`]. Nothing else.
//!
//! The sections, segment counts and survey come from the [`Config`] the exporter writes into the
//! FMU's resources, so the per-segment variables (`segment[i].tension`, …) are fixed at export.
//! The scalar parameters below edit that configuration before `fmi2ExitInitializationMode`,
//! which rebuilds the string from it and, by default, settles it to its static equilibrium
//! under the bottom load then on the inputs, so a coupled run starts at rest. In
//! initialization mode the outputs already show that static start for the inputs set so far.

use fmi2::port::Alternation;
use fmi2::{Implausible, Model, Plausible, StepError, UnitInfo, Variable};
use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::friction::FrictionMode;
use crate::parameters::PARAMETERS;
use crate::string::DrillString;

/// The unit as an FMU: its configuration (parameters edit it) and the running string.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DrillStringUnit {
    pub config: Config,
    pub string: DrillString,
    /// friction mode switch: 0 separate (thesis), 1 combined
    friction_mode: i32,
    /// start from the static hanging solution for the initial inputs
    start_at_static_equilibrium: bool,
    /// past `fmi2ExitInitializationMode`
    initialized: bool,
    /// the BHA's load the string was settled under at `fmi2ExitInitializationMode`, until the
    /// first step (see `do_step`)
    settled_under: Option<(f64, f64)>,
    /// the bottom force's reversals from one communication point to the next, and the warning
    /// they gave, until the wrapper reports it
    bottom_alternation: Alternation,
    coupling_warning: Option<String>,
}

/// What a real drill string can reach; outside, a step returns fmi2Warning naming the output.
/// 2e7 N at the top is twice the largest derrick rating (1000 t), 200 rad/s at the bottom
/// (1900 rpm) ten times the default run's bit speed, 10 m/s axially a free fall of 5 m. Port
/// outputs only: per-segment checks would cost a pass over every segment per step.
#[rustfmt::skip]
const PLAUSIBLE: [Plausible<DrillStringUnit>; 3] = [
    Plausible { variable: "top_force", unit: "N", min: -2e7, max: 2e7, value: |m| m.string.outputs.top_force },
    Plausible { variable: "bottom_speed", unit: "rad/s", min: -200.0, max: 200.0, value: |m| m.string.outputs.bottom_speed },
    Plausible { variable: "bottom_velocity", unit: "m/s", min: -10.0, max: 10.0, value: |m| m.string.outputs.bottom_velocity },
];

const TOP: [&str; 4] = ["top_position", "top_velocity", "top_angle", "top_speed"];
const BOTTOM: [&str; 2] = ["bottom_force", "bottom_torque"];

impl Model for DrillStringUnit {
    type Config = Config;

    const INFO: UnitInfo = UnitInfo {
        model_name: "drillstring",
        model_identifier: "drillstring",
        description: "Drill string from the quill to the BHA: lumped axial/torsional segments over a 3-D well path with mud drag, wellbore stick-slip friction and an agitator (thesis §3.4-3.5, §4.2-4.8)",
        default_start: 0.0,
        default_stop: 10.0,
        default_step: 1e-4,
    };

    fn new(config: &Config) -> Result<Self, String> {
        let string =
            DrillString::new(config).map_err(|e| format!("drillstring configuration: {e}"))?;
        let friction_mode = match config.friction.mode {
            FrictionMode::Separate => 0,
            FrictionMode::Combined => 1,
        };
        let mut unit = DrillStringUnit {
            config: config.clone(),
            string,
            friction_mode,
            start_at_static_equilibrium: true,
            initialized: false,
            settled_under: None,
            bottom_alternation: Alternation::default(),
            coupling_warning: None,
        };
        unit.string.settle_static();
        Ok(unit)
    }

    fn variables(config: &Config) -> Vec<Variable<Self>> {
        type U = DrillStringUnit;
        let advanced = " Held over a step, advanced by the velocity/speed x step until set again.";
        use fmi2::port::{
            expansion_rows, mud_flow_row, DRILLSTRING as ROLE, STRING_BOTTOM as BOTTOM_END,
            STRING_TOP as TOP_END,
        };
        use fmi2::port::{ANGLE, FORCE, MOTION_TIME, POSITION, SPEED, TORQUE, VELOCITY};
        let mut v = vec![
            TOP_END.row(&POSITION, format!("Quill displacement from its initial position, downhole positive.{advanced}"), |m: &mut U| &mut m.string.inputs.top_position),
            TOP_END.row(&VELOCITY, "Quill velocity, downhole positive", |m: &mut U| &mut m.string.inputs.top_velocity),
            TOP_END.row(&ANGLE, format!("Quill rotation, clockwise from above positive, unbounded.{advanced}"), |m: &mut U| &mut m.string.inputs.top_angle),
            TOP_END.row(&SPEED, "Quill angular speed, clockwise from above positive", |m: &mut U| &mut m.string.inputs.top_speed),
            BOTTOM_END.row(&FORCE, "Axial force in the BHA's top link, positive in compression (hanging BHA: negative)", |m: &mut U| &mut m.string.inputs.bottom_force),
            BOTTOM_END.row(&TORQUE, "Torque of the BHA on the string, positive when it resists clockwise rotation", |m: &mut U| &mut m.string.inputs.bottom_torque),
        ];
        v.extend(mud_flow_row(
            &ROLE,
            "Mud flow rate, down the pipe and up the annulus",
            |m: &mut U| &mut m.string.inputs.mud_flow_rate,
        ));
        v.extend(expansion_rows(BOTTOM_END, |m: &mut U| &mut m.string.inputs.bottom_linearisation, [
            "Interface linearisation from a bit-rock unit below (docs/PORTS.md 6.1): d bottom_force/d bottom_position (all 0: the loads held over the step, or followed through bottom_contact_stiffness)",
            "Interface linearisation: d bottom_force/d bottom_velocity",
            "Interface linearisation: d bottom_force/dt with the bottom's axial motion held",
            "Interface linearisation: d bottom_torque/d bottom_force at fixed speed",
            "Interface linearisation: d bottom_torque/d bottom_speed at fixed force",
            "Interface linearisation: the time bottom_force and bottom_torque belong to",
            "Interface linearisation: the bottom position they belong to (off bottom: where the contact force would reach 0)",
            "Interface linearisation: the bottom velocity they belong to",
            "Interface linearisation: the bottom speed they belong to",
        ]));
        v.extend([
            TOP_END.row(&FORCE, "Axial force in the top link (quill to first segment), positive in compression; a hanging string gives a negative value", |m: &mut U| &mut m.string.outputs.top_force),
            TOP_END.row(&TORQUE, "Torque of the string on the quill, positive when it resists clockwise rotation", |m: &mut U| &mut m.string.outputs.top_torque),
            BOTTOM_END.row(&POSITION, "Axial displacement of the last segment from its initial position, downhole positive", |m: &mut U| &mut m.string.outputs.bottom_position),
            BOTTOM_END.row(&VELOCITY, "Axial velocity of the last segment, downhole positive", |m: &mut U| &mut m.string.outputs.bottom_velocity),
            BOTTOM_END.row(&ANGLE, "Rotation of the last segment from its initial angle, clockwise from above positive", |m: &mut U| &mut m.string.outputs.bottom_angle),
            BOTTOM_END.row(&SPEED, "Angular speed of the last segment, clockwise from above positive", |m: &mut U| &mut m.string.outputs.bottom_speed),
            BOTTOM_END.row(&MOTION_TIME, "The time the bottom motion outputs belong to (docs/PORTS.md 6.2)", |m: &mut U| &mut m.string.outputs.bottom_motion_time),
            Variable::output("hook_load", "N", "Tension at the top of the string (-top_force), without the travelling block", |m: &mut U| &mut m.string.outputs.hook_load).depends_on(&TOP),
            Variable::output("surface_torque", "N.m", "Torque at the top of the string", |m: &mut U| &mut m.string.outputs.surface_torque).depends_on(&TOP),
            Variable::output("agitator_force", "N", "Axial force of the agitator on its segment, downhole positive", |m: &mut U| &mut m.string.outputs.agitator_force),
        ]);
        let n = config.segment_count();
        for i in 0..n {
            // the first and last segments' centre values include the top link and the BHA's
            let feed: &[&str] = if i == 0 && n == 1 {
                &[
                    "top_position",
                    "top_velocity",
                    "top_angle",
                    "top_speed",
                    "bottom_force",
                    "bottom_torque",
                ]
            } else if i == 0 {
                &TOP
            } else if i + 1 == n {
                &BOTTOM
            } else {
                &[]
            };
            let name = |q: &str| format!("segment[{}].{q}", i + 1);
            v.push(
                Variable::output(
                    name("tension"),
                    "N",
                    format!(
                        "Tension at the centre of segment {}, positive in tension",
                        i + 1
                    ),
                    move |m: &mut U| &mut m.string.outputs.tension[i],
                )
                .depends_on(feed),
            );
            v.push(Variable::output(name("torque"), "N.m", "Torque at the segment's centre, positive when the part above drives it clockwise", move |m: &mut U| &mut m.string.outputs.torque[i]).depends_on(feed));
            v.push(Variable::output(
                name("displacement"),
                "m",
                "Axial displacement of the segment from its initial position, downhole positive",
                move |m: &mut U| &mut m.string.outputs.displacement[i],
            ));
            v.push(Variable::output(
                name("velocity"),
                "m/s",
                "Axial velocity of the segment, downhole positive",
                move |m: &mut U| &mut m.string.outputs.velocity[i],
            ));
            v.push(Variable::output(
                name("speed"),
                "rad/s",
                "Angular speed of the segment, clockwise from above positive",
                move |m: &mut U| &mut m.string.outputs.speed[i],
            ));
            v.push(
                Variable::output(
                    name("normal_force"),
                    "N",
                    "Wellbore normal contact force on the segment (soft string)",
                    move |m: &mut U| &mut m.string.outputs.normal_force[i],
                )
                .depends_on(feed),
            );
            v.push(
                Variable::output(
                    name("friction_force"),
                    "N",
                    "Axial wall friction on the segment, positive when it opposes downhole motion",
                    move |m: &mut U| &mut m.string.outputs.friction_force[i],
                )
                .depends_on(feed),
            );
            v.push(Variable::output(name("friction_torque"), "N.m", "Wall friction torque on the segment, positive when it opposes clockwise rotation", move |m: &mut U| &mut m.string.outputs.friction_torque[i]).depends_on(feed));
            v.push(Variable::boolean_output(
                name("stuck"),
                "The segment's wall contact sticks (true) or slides",
                move |m: &mut U| &mut m.string.outputs.stuck[i],
            ));
        }
        v.extend(fmi2::parameter::variables(&PARAMETERS, |m: &mut U| {
            &mut m.config
        }));
        v.push(Variable::integer_parameter("friction_mode", "Wall friction: 0 separate axial and rotating coefficients (thesis), 1 combined, opposing the contact point's resultant sliding velocity", 0, 1, |m: &mut U| &mut m.friction_mode));
        v.push(Variable::boolean_parameter(
            "vertical_section_friction",
            "Apply wall friction in vertical segments too (the thesis neglects it there)",
            |m: &mut U| &mut m.config.friction.vertical_section_friction,
        ));
        v.push(Variable::boolean_parameter(
            "agitator_enabled",
            "Switch the agitator on",
            |m: &mut U| &mut m.config.agitator.enabled,
        ));
        v.push(Variable::boolean_parameter("start_at_static_equilibrium", "Start every segment where the string hangs at rest under the initial inputs (bottom_force, mud_flow_rate)", |m: &mut U| &mut m.start_at_static_equilibrium));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        self.config.friction.mode = match self.friction_mode {
            0 => FrictionMode::Separate,
            1 => FrictionMode::Combined,
            other => {
                return Err(format!(
                    "friction_mode = {other}: must be 0 (separate) or 1 (combined)"
                ))
            }
        };
        let inputs = self.string.inputs;
        self.string =
            DrillString::new(&self.config).map_err(|e| format!("drillstring parameters: {e}"))?;
        self.string.inputs = inputs;
        if self.start_at_static_equilibrium {
            self.string.settle_static();
            let inputs = &self.string.inputs;
            self.settled_under = Some((inputs.bottom_force, inputs.bottom_torque));
        }
        self.initialized = true;
        Ok(())
    }

    fn calculate_outputs(&mut self) {
        // In initialization mode the outputs already show the static start for the inputs set
        // so far, so a master can iterate bottom_force → top_force to a consistent start.
        if !self.initialized && self.start_at_static_equilibrium {
            self.string.settle_static();
        } else {
            self.string.update_outputs(0.0);
        }
    }

    fn internal_step(&self) -> f64 {
        self.string.internal_step()
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        // A master that sets the BHA's load only after initialization (a container FMU that
        // cuts the loop there hands the string 0 for what comes round it) would start it off
        // its rest: it settles again under the load of the first step.
        if let Some(settled) = self.settled_under.take() {
            let inputs = &self.string.inputs;
            if settled != (inputs.bottom_force, inputs.bottom_torque) {
                self.string.settle_static();
            }
        }
        // The master's clock: the bottom load's reference time is on it.
        self.string.set_time(time);
        self.string
            .step(step)
            .map_err(|e| StepError::Error(format!("drillstring: {e}")))?;
        // Only where the string sits on the bit (its loads followed): the BHA's top force has a
        // mean near 0 in a horizontal well, and its own link is no contact.
        if self.string.follows_bottom_load() {
            let force = self.string.inputs.bottom_force;
            if let Some((share, mean)) = self.bottom_alternation.record(force) {
                self.coupling_warning = Some(format!(
                    "bottom_force reversed its change at {}% of the last {} communication points, about a mean of {} N: the bit rings on the rock within a step of {} s and the coupling does not hold; these results are not the model's. Take a smaller communication step (docs/PORTS.md 6.4 gives the largest per master type)",
                (100.0 * share).round(), fmi2::port::ALTERNATION_MEMORY, fmi2::Shortest(mean.round()), fmi2::Shortest((step * 1e9).round() / 1e9)
            ));
            }
        }
        Ok(())
    }

    fn coupling_warning(&mut self) -> Option<String> {
        self.coupling_warning.take()
    }

    /// The segments the variable table has, in the string and in the configuration it is
    /// rebuilt from at `fmi2ExitInitializationMode`, section by section.
    fn check_restored(&self, configured: &Self) -> Result<(), String> {
        let (held, expected) = (self.string.len(), configured.string.len());
        if held != expected {
            return Err(format!(
                "the state holds {held} segments, this configuration {expected}"
            ));
        }
        let (sections, expected) = (&self.config.sections, &configured.config.sections);
        if sections.len() != expected.len() {
            return Err(format!(
                "the state's configuration has {} sections, this one {}",
                sections.len(),
                expected.len()
            ));
        }
        for (i, (s, e)) in sections.iter().zip(expected).enumerate() {
            if s.segments != e.segments {
                return Err(format!(
                    "the state's section {} ({}) has {} segments, this configuration's {}",
                    i + 1,
                    e.name,
                    s.segments,
                    e.segments
                ));
            }
        }
        self.string.check_lengths()
    }

    fn implausible(&self) -> Option<Implausible> {
        Plausible::first_outside(&PLAUSIBLE, self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variable_table_describes_every_segment() {
        let config = Config::default();
        let vars = DrillStringUnit::variables(&config);
        let n = config.segment_count();
        assert_eq!(
            vars.iter().filter(|v| v.name.ends_with(".tension")).count(),
            n
        );
        assert!(vars.iter().any(|v| v.name == format!("segment[{n}].stuck")));
        let description =
            fmi2::describe_config::<DrillStringUnit>(&config, &[]).expect("describes");
        let _ = description;
    }

    #[test]
    fn exit_initialization_settles_to_the_hanging_load() {
        let mut unit = DrillStringUnit::new(&Config::default()).expect("default is valid");
        unit.string.inputs.bottom_force = -50e3;
        unit.exit_initialization().expect("valid parameters");
        let bottom_tension = *unit.string.outputs.tension.last().expect("segments");
        assert!(
            bottom_tension > 50e3,
            "the BHA's pull reaches the last segment: {bottom_tension}"
        );
        let before = unit.string.outputs.hook_load;
        unit.do_step(0.0, 1e-4).expect("finite");
        assert!((unit.string.outputs.hook_load - before).abs() < 1e-6 * before);
        // in initialization mode the outputs follow the bottom load already
        let mut fresh = DrillStringUnit::new(&Config::default()).expect("default is valid");
        let hanging = fresh.string.outputs.hook_load;
        fresh.string.inputs.bottom_force = -50e3;
        fresh.calculate_outputs();
        assert!((fresh.string.outputs.hook_load - hanging - 50e3).abs() < 1e-6 * hanging);
        unit.friction_mode = 7;
        assert!(unit
            .exit_initialization()
            .unwrap_err()
            .contains("friction_mode = 7"));
    }
}
