//! The top-drive FMU adapter: the variable table and the glue to [`TopDrive`]. Nothing else.

use fmi2::{Implausible, Model, Plausible, StepError, UnitInfo, Variable};
use serde::{Deserialize, Serialize};

use crate::parameters::PARAMETERS;
use crate::{Inputs, Params, TopDrive};

/// The model value the FMU holds: the physics and what the adapter keeps between calls. The
/// enum-valued parameters and the auto-driller's state are FMI enumerations read and set in
/// [`TopDrive`]'s own fields (their items are the enums', `fmi2::Enumeration`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TopDriveFmu {
    pub unit: TopDrive,
    /// The string's load the hoist was balanced against at `fmi2ExitInitializationMode`, until
    /// the first step (see `do_step`).
    balanced_under: Option<(f64, f64)>,
}

/// What the exporter writes into `resources/topdrive.json` from the scenario: the parameters
/// and the start values of the inputs (an unconnected input keeps its start value, so the
/// scenario's setpoints go here).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TopDriveConfig {
    pub params: Params,
    pub inputs: Inputs,
}

/// What a real rig's top drive can reach; outside, a step returns fmi2Warning naming the
/// variable (a quill force of 1e9 N drove the block to -1.4e6 m/s and the motor to -1.4e5 rpm
/// with fmi2OK). The block: drawworks trip at 1-3 m/s, and 10 m/s is a free fall of 5 m. The
/// motor: 6000 rpm is over three times the synchronous speed of the Table B.1 motor (1800 rpm;
/// field weakening reaches about twice that). The hook: 2e7 N is twice the largest derrick
/// rating (1000 t).
#[rustfmt::skip]
const PLAUSIBLE: [Plausible<TopDriveFmu>; 3] = [
    Plausible { variable: "block_velocity", unit: "m/s", min: -10.0, max: 10.0, value: |m| m.unit.outputs().block_velocity },
    Plausible { variable: "motor_speed_rpm", unit: "rpm", min: -6000.0, max: 6000.0, value: |m| m.unit.outputs().motor_speed_rpm },
    Plausible { variable: "hook_load", unit: "N", min: -2e7, max: 2e7, value: |m| m.unit.outputs().hook_load },
];

impl Model for TopDriveFmu {
    type Config = TopDriveConfig;

    const INFO: UnitInfo = UnitInfo {
        model_name: "topdrive",
        model_identifier: "topdrive",
        description: "Top drive: induction motor (direct-on-line or V/f drive with speed control), gearbox, hoisting with auto-driller, mud pumps (thesis §3.3-3.4)",
        default_start: 0.0,
        default_stop: 10.0,
        default_step: 1e-4,
    };

    fn new(config: &TopDriveConfig) -> Result<Self, String> {
        let mut unit = TopDrive::new(config.params).map_err(|e| e.to_string())?;
        unit.inputs = config.inputs;
        unit.initialize(0.0).map_err(|e| e.to_string())?;
        Ok(TopDriveFmu {
            unit,
            balanced_under: None,
        })
    }

    #[rustfmt::skip]
    fn variables(_config: &TopDriveConfig) -> Vec<Variable<Self>> {
        type M = TopDriveFmu;
        use fmi2::port::{mud_flow_row, TOPDRIVE, TOPDRIVE_QUILL as QUILL};
        use fmi2::port::{ANGLE, FORCE, POSITION, SPEED, TORQUE, VELOCITY};
        const DRAWWORKS: [&str; 3] = ["block_velocity_setpoint", "wob_setpoint", "rop_setpoint"];
        // The setpoints' ranges are the scenario's (drillsim/src/scenario.rs refuses a negative
        // one; a speed of 0, which stops the quill, is the FMU's to accept), so fmi2SetReal
        // refuses what a scenario does: a sweep axis through one is refused before any case
        // runs, where a negative WOB setpoint ran and was recorded as a coupling failure.
        let mut v = vec![
            QUILL.row(&FORCE, "Axial force from the drill string on the quill, positive in compression (a hanging string gives a negative value)", |m: &mut M| &mut m.unit.inputs.quill_force),
            QUILL.row(&TORQUE, "Torque from the drill string on the quill, positive when it resists clockwise rotation", |m: &mut M| &mut m.unit.inputs.quill_torque),
            Variable::input("speed_setpoint", "rad/s", "Quill speed setpoint of the V/f drive (ignored direct-on-line); 0 stops the quill", |m: &mut M| &mut m.unit.inputs.speed_setpoint).range(0.0, f64::INFINITY),
            Variable::input("block_velocity_setpoint", "m/s", "Drawworks line speed in manual hoisting, downhole positive (lowering)", |m: &mut M| &mut m.unit.inputs.block_velocity_setpoint),
            Variable::input("wob_setpoint", "N", "Auto-driller WOB setpoint; switching it above 0 tares the off-bottom hook load and starts the WOB loop (hoist_mode 1, and as a limit in hoist_mode 2)", |m: &mut M| &mut m.unit.inputs.wob_setpoint).range(0.0, f64::INFINITY),
            Variable::input("rop_setpoint", "m/s", "Auto-driller feed rate in hoist_mode 2", |m: &mut M| &mut m.unit.inputs.rop_setpoint).range(0.0, f64::INFINITY),
            Variable::boolean_input("pumps_on", "Mud pumps running", |m: &mut M| &mut m.unit.inputs.pumps_on),
            QUILL.row(&POSITION, "Axial displacement of the quill (block) from its start, downhole positive", |m: &mut M| &mut m.unit.outputs_mut().quill_position),
            QUILL.row(&VELOCITY, "Axial velocity of the quill, downhole positive", |m: &mut M| &mut m.unit.outputs_mut().quill_velocity),
            QUILL.row(&ANGLE, "Rotation of the quill, clockwise from above positive, unbounded", |m: &mut M| &mut m.unit.outputs_mut().quill_angle),
            QUILL.row(&SPEED, "Angular speed of the quill, clockwise from above positive", |m: &mut M| &mut m.unit.outputs_mut().quill_speed),
            Variable::output("hook_load", "N", "Hook load: cable tension less the block weight (weight indicator zeroed with the empty block)", |m: &mut M| &mut m.unit.outputs_mut().hook_load).depends_on(&DRAWWORKS),
            Variable::output("surface_torque", "N.m", "Torque in the string at the quill", |m: &mut M| &mut m.unit.outputs_mut().surface_torque).depends_on(&["quill_torque"]),
            Variable::output("motor_speed_rpm", "rpm", "Motor speed", |m: &mut M| &mut m.unit.outputs_mut().motor_speed_rpm),
            Variable::output("electromagnetic_torque", "N.m", "Electromagnetic torque of the motor (eq 3.11 corrected)", |m: &mut M| &mut m.unit.outputs_mut().electromagnetic_torque),
            Variable::output("current_a", "A", "Stator phase current i_a", |m: &mut M| &mut m.unit.outputs_mut().current_a),
            Variable::output("current_b", "A", "Stator phase current i_b", |m: &mut M| &mut m.unit.outputs_mut().current_b),
            Variable::output("current_c", "A", "Stator phase current i_c", |m: &mut M| &mut m.unit.outputs_mut().current_c),
            Variable::output("slip", "1", "Slip (stator frequency - electrical rotor speed) / stator frequency", |m: &mut M| &mut m.unit.outputs_mut().slip).depends_on(&["speed_setpoint"]),
            Variable::output("electrical_power", "W", "Electrical input power of the motor", |m: &mut M| &mut m.unit.outputs_mut().electrical_power).depends_on(&["speed_setpoint"]),
            Variable::output("supply_frequency", "Hz", "Stator supply frequency", |m: &mut M| &mut m.unit.outputs_mut().supply_frequency).depends_on(&["speed_setpoint"]),
            Variable::output("block_position", "m", "Travelling block displacement from its start, downhole positive", |m: &mut M| &mut m.unit.outputs_mut().block_position),
            Variable::output("block_velocity", "m/s", "Travelling block velocity, downhole positive", |m: &mut M| &mut m.unit.outputs_mut().block_velocity),
            Variable::output("drawworks_velocity", "m/s", "Drawworks line speed, downhole positive", |m: &mut M| &mut m.unit.outputs_mut().drawworks_velocity).depends_on(&DRAWWORKS),
            Variable::enumeration_output("autodriller_state", "What the auto-driller is doing: manual, WOB control, ROP control, or ROP limited by WOB", |m: &mut M| &mut m.unit.outputs_mut().autodriller_state).depends_on(&DRAWWORKS),
            Variable::output("wob_estimate", "N", "WOB the auto-driller sees: off-bottom hook load - filtered hook load (0 while its WOB loop is off)", |m: &mut M| &mut m.unit.outputs_mut().wob_estimate),
            Variable::output("wob_target", "N", "WOB set-point the auto-driller's loop tracks: wob_setpoint through autodriller_wob_ramp_rate (0 while its WOB loop is off)", |m: &mut M| &mut m.unit.outputs_mut().wob_target).depends_on(&["wob_setpoint"]),
        ];
        v.extend(mud_flow_row(&TOPDRIVE, "Mud flow rate into the string, Q_m + Q_a sin(q t) while the pumps run", |m: &mut M| &mut m.unit.outputs_mut().mud_flow_rate).map(|row| row.depends_on(&["pumps_on"])));
        v.extend(fmi2::parameter::variables(&PARAMETERS, |m: &mut M| &mut m.unit.params));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        let time = self.unit.time();
        self.unit.initialize(time).map_err(|e| e.to_string())?;
        let inputs = self.unit.inputs;
        self.balanced_under = Some((inputs.quill_force, inputs.quill_torque));
        Ok(())
    }

    fn internal_step(&self) -> f64 {
        self.unit.params.max_internal_step
    }

    fn calculate_outputs(&mut self) {
        self.unit.update_outputs();
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        // A master that sets the string's load only after initialization (a container FMU that
        // cuts the loop there hands the top drive 0 for the 700 kN string) would drop the
        // block at 100 m/s²: the hoist is balanced again under the load of the first step.
        if let Some(balanced) = self.balanced_under.take() {
            let inputs = self.unit.inputs;
            if balanced != (inputs.quill_force, inputs.quill_torque) {
                self.unit
                    .initialize(time)
                    .map_err(|e| StepError::Error(e.to_string()))?;
            }
        }
        self.unit.set_time(time);
        self.unit.step(step).map_err(|e| match e {
            crate::StepError::NonFiniteInput { .. } | crate::StepError::BadStepSize(_) => {
                StepError::Discard(e.to_string())
            }
            crate::StepError::NonFiniteState { .. } => StepError::Error(e.to_string()),
        })?;
        Ok(())
    }

    fn implausible(&self) -> Option<Implausible> {
        Plausible::first_outside(&PLAUSIBLE, self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hoist::HoistMode;
    use crate::supply::DriveMode;

    #[test]
    fn description_is_valid_and_has_the_ports() {
        let d = fmi2::describe_config::<TopDriveFmu>(&TopDriveConfig::default(), &[])
            .expect("valid description");
        let xml = d.to_xml();
        for name in [
            "quill_position",
            "quill_velocity",
            "quill_angle",
            "quill_speed",
            "quill_force",
            "quill_torque",
            "mud_flow_rate",
            "hook_load",
        ] {
            assert!(xml.contains(&format!("name=\"{name}\"")), "{name} missing");
        }
    }

    #[test]
    fn steps_through_the_trait() {
        let mut m = TopDriveFmu::new(&TopDriveConfig::default()).expect("valid");
        m.unit.params.drive_mode = DriveMode::VariableFrequency;
        m.unit.inputs.quill_force = -300e3;
        m.exit_initialization().expect("valid");
        for k in 0..20_000 {
            m.do_step(k as f64 * 1e-4, 1e-4).expect("finite");
        }
        let o = *m.unit.outputs();
        assert!(
            (o.quill_speed - 5.2).abs() < 0.01 * 5.2,
            "quill speed {}",
            o.quill_speed
        );
        assert!((o.hook_load - 300e3).abs() < 1.0);
    }

    /// The modes through fmi2SetInteger/fmi2GetInteger by item value, as an importer sets them;
    /// a value no item has is refused naming the variable, the value and the items.
    #[test]
    fn the_modes_are_enumerations_set_by_item_value() {
        let config = TopDriveConfig::default();
        let variables = TopDriveFmu::variables(&config);
        let vr = |name: &str| variables.iter().position(|v| v.name == name).unwrap() as u32;
        let (hoist, state) = (vr("hoist_mode"), vr("autodriller_state"));
        let mut instance = fmi2::testing::started::<TopDriveFmu>(&config, |i| {
            i.set(&[vr("drive_mode")], &[1])
                .expect("variable_frequency");
        })
        .expect("valid");
        let mut got = [0; 2];
        instance
            .get(&[vr("drive_mode"), hoist], &mut got)
            .expect("reads");
        assert_eq!(got, [1, 0]);
        instance
            .set(&[hoist], &[1])
            .expect("auto_driller_wob, tunable");
        instance.do_step(0.0, 1e-4).expect("steps");
        instance.get(&[hoist, state], &mut got).expect("reads");
        assert_eq!(got, [1, 0], "the WOB loop waits for a WOB setpoint");
        let fail = instance.set(&[hoist], &[7]).unwrap_err();
        assert_eq!(fail.status, fmi2::status::Status::Error);
        assert_eq!(
            fail.message,
            "fmi2SetInteger: 'hoist_mode' = 7 is not an item of the enumeration HoistMode; the \
             items are 0 (prescribed_velocity), 1 (auto_driller_wob), 2 (auto_driller_rop); value \
             not applied"
        );
        let fail = instance.set(&[state], &[1]).unwrap_err();
        assert!(fail.message.contains("cannot be set"), "{}", fail.message);
    }

    /// The default parameters are inside every declared range. (Each enum's item names are
    /// its serde words by construction: `fmi2::enumeration!` declares both from one list.)
    #[test]
    fn the_default_parameters_are_in_range() {
        assert_eq!(
            fmi2::parameter::problems(&PARAMETERS, &Params::default()),
            Vec::new()
        );
    }

    #[test]
    fn config_reads_the_scenario_words_and_fills_the_rest_with_defaults() {
        let json = r#"{"params": {"drive_mode": "vfd", "hoist_mode": "auto_driller_wob",
                       "gearbox": {"ratio": 30.0}}, "inputs": {"wob_setpoint": 1e5}}"#;
        let c: TopDriveConfig = serde_json::from_str(json).expect("parses");
        assert_eq!(c.params.drive_mode, DriveMode::VariableFrequency);
        assert_eq!(c.params.hoist_mode, HoistMode::Wob);
        assert_eq!(c.params.gearbox.ratio, 30.0);
        assert_eq!(c.params.motor, crate::motor::MotorParams::default());
        assert_eq!(c.inputs.wob_setpoint, 1e5);
        assert_eq!(c.inputs.speed_setpoint, 5.2);
        TopDriveFmu::new(&c).expect("valid");
    }
}
