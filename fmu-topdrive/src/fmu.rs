//! The top-drive FMU adapter: the variable table and the glue to [`TopDrive`]. Nothing else.

use fmi2::{Implausible, Model, Plausible, StepError, UnitInfo, Variable};
use serde::{Deserialize, Serialize};

use crate::control::ControlMode;
use crate::hoist::HoistMode;
use crate::parameters::PARAMETERS;
use crate::supply::DriveMode;
use crate::{Inputs, Params, TopDrive};

/// The model value the FMU holds: the physics plus integer mirrors of its enum-valued
/// parameters and outputs (FMI integers need an `i32` to point at).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TopDriveFmu {
    pub unit: TopDrive,
    drive_mode: i32,
    control_mode: i32,
    hoist_mode: i32,
    pole_pairs: i32,
    autodriller_state: i32,
    /// The string's load the hoist was balanced against at `fmi2ExitInitializationMode`, until
    /// the first step (see `do_step`).
    balanced_under: Option<(f64, f64)>,
}

/// What the exporter writes into `resources/topdrive.json` from the scenario: the parameters
/// and the start values of the inputs (an unconnected input keeps its start value, so the
/// scenario's setpoints go here).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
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

fn drive_mode_from(code: i32) -> Result<DriveMode, String> {
    match code {
        0 => Ok(DriveMode::DirectOnLine),
        1 => Ok(DriveMode::VariableFrequency),
        _ => Err(format!(
            "parameter drive_mode = {code}: must be 0 (direct-on-line) or 1 (V/f drive)"
        )),
    }
}

fn control_mode_from(code: i32) -> Result<ControlMode, String> {
    match code {
        0 => Ok(ControlMode::Stiff),
        1 => Ok(ControlMode::SoftTorque),
        2 => Ok(ControlMode::ZTorque),
        _ => Err(format!(
            "parameter control_mode = {code}: must be 0 (stiff), 1 (soft_torque) or 2 (z_torque)"
        )),
    }
}

fn hoist_mode_from(code: i32) -> Result<HoistMode, String> {
    match code {
        0 => Ok(HoistMode::PrescribedVelocity),
        1 => Ok(HoistMode::Wob),
        2 => Ok(HoistMode::Rop),
        _ => Err(format!(
            "parameter hoist_mode = {code}: must be 0 (prescribed velocity), 1 (WOB) or 2 (ROP)"
        )),
    }
}

impl TopDriveFmu {
    /// Copy the integer mirrors into the physics parameters.
    fn apply_integer_parameters(&mut self) -> Result<(), String> {
        let p = &mut self.unit.params;
        p.drive_mode = drive_mode_from(self.drive_mode)?;
        p.control.mode = control_mode_from(self.control_mode)?;
        p.hoist_mode = hoist_mode_from(self.hoist_mode)?;
        p.motor.pole_pairs = u32::try_from(self.pole_pairs).map_err(|_| {
            format!(
                "parameter motor_pole_pairs = {}: must be >= 1",
                self.pole_pairs
            )
        })?;
        Ok(())
    }

    fn mirror_outputs(&mut self) {
        self.autodriller_state = self.unit.outputs().autodriller_state as i32;
    }
}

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
        let config = &config.params;
        let drive_mode = match config.drive_mode {
            DriveMode::DirectOnLine => 0,
            DriveMode::VariableFrequency => 1,
        };
        let hoist_mode = match config.hoist_mode {
            HoistMode::PrescribedVelocity => 0,
            HoistMode::Wob => 1,
            HoistMode::Rop => 2,
        };
        let pole_pairs = i32::try_from(config.motor.pole_pairs).map_err(|e| e.to_string())?;
        let mut m = TopDriveFmu {
            unit,
            drive_mode,
            control_mode: config.control.mode as i32,
            hoist_mode,
            pole_pairs,
            autodriller_state: 0,
            balanced_under: None,
        };
        m.mirror_outputs();
        Ok(m)
    }

    #[rustfmt::skip]
    fn variables(_config: &TopDriveConfig) -> Vec<Variable<Self>> {
        type M = TopDriveFmu;
        const DRAWWORKS: [&str; 3] = ["block_velocity_setpoint", "wob_setpoint", "rop_setpoint"];
        // The setpoints' ranges are the scenario's (drillsim/src/scenario.rs refuses a negative
        // one; a speed of 0, which stops the quill, is the FMU's to accept), so fmi2SetReal
        // refuses what a scenario does: a sweep axis through one is refused before any case
        // runs, where a negative WOB setpoint ran and was recorded as a coupling failure.
        let mut v = vec![
            Variable::input("quill_force", "N", "Axial force from the drill string on the quill, positive in compression (a hanging string gives a negative value)", |m: &mut M| &mut m.unit.inputs.quill_force),
            Variable::input("quill_torque", "N.m", "Torque from the drill string on the quill, positive when it resists clockwise rotation", |m: &mut M| &mut m.unit.inputs.quill_torque),
            Variable::input("speed_setpoint", "rad/s", "Quill speed setpoint of the V/f drive (ignored direct-on-line); 0 stops the quill", |m: &mut M| &mut m.unit.inputs.speed_setpoint).range(0.0, f64::INFINITY),
            Variable::input("block_velocity_setpoint", "m/s", "Drawworks line speed in manual hoisting, downhole positive (lowering)", |m: &mut M| &mut m.unit.inputs.block_velocity_setpoint),
            Variable::input("wob_setpoint", "N", "Auto-driller WOB setpoint; switching it above 0 tares the off-bottom hook load and starts the WOB loop (hoist_mode 1, and as a limit in hoist_mode 2)", |m: &mut M| &mut m.unit.inputs.wob_setpoint).range(0.0, f64::INFINITY),
            Variable::input("rop_setpoint", "m/s", "Auto-driller feed rate in hoist_mode 2", |m: &mut M| &mut m.unit.inputs.rop_setpoint).range(0.0, f64::INFINITY),
            Variable::boolean_input("pumps_on", "Mud pumps running", |m: &mut M| &mut m.unit.inputs.pumps_on),
            Variable::output("quill_position", "m", "Axial displacement of the quill (block) from its start, downhole positive", |m: &mut M| &mut m.unit.outputs_mut().quill_position),
            Variable::output("quill_velocity", "m/s", "Axial velocity of the quill, downhole positive", |m: &mut M| &mut m.unit.outputs_mut().quill_velocity),
            Variable::output("quill_angle", "rad", "Rotation of the quill, clockwise from above positive, unbounded", |m: &mut M| &mut m.unit.outputs_mut().quill_angle),
            Variable::output("quill_speed", "rad/s", "Angular speed of the quill, clockwise from above positive", |m: &mut M| &mut m.unit.outputs_mut().quill_speed),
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
            Variable::integer_output("autodriller_state", "Auto-driller: 0 manual, 1 WOB control, 2 ROP control, 3 ROP limited by WOB", |m: &mut M| &mut m.autodriller_state).depends_on(&DRAWWORKS),
            Variable::output("wob_estimate", "N", "WOB the auto-driller sees: off-bottom hook load - filtered hook load (0 while its WOB loop is off)", |m: &mut M| &mut m.unit.outputs_mut().wob_estimate),
            Variable::output("mud_flow_rate", "m3/s", "Mud flow rate into the string, Q_m + Q_a sin(q t) while the pumps run", |m: &mut M| &mut m.unit.outputs_mut().mud_flow_rate).depends_on(&["pumps_on"]),
            Variable::integer_parameter("drive_mode", "Motor supply: 0 direct-on-line at the rated grid, 1 V/f drive with PI speed control", 0, 1, |m: &mut M| &mut m.drive_mode),
            Variable::integer_parameter("control_mode", "Torsional-vibration control through the V/f drive (drive_mode 1): 0 stiff speed loop, 1 soft_torque (speed loop tuned to the string impedance, SPE 119958), 2 z_torque (speed corrected by torque fluctuation / Z, SPE/IADC 173037)", 0, 2, |m: &mut M| &mut m.control_mode),
            Variable::integer_parameter("hoist_mode", "Drawworks: 0 prescribed block velocity, 1 auto-driller WOB, 2 auto-driller ROP (WOB-limited)", 0, 2, |m: &mut M| &mut m.hoist_mode).tunable(),
            Variable::integer_parameter("motor_pole_pairs", "Motor pole pairs (4 poles: 2)", 1, 64, |m: &mut M| &mut m.pole_pairs),
        ];
        v.extend(fmi2::parameter::variables(&PARAMETERS, |m: &mut M| &mut m.unit.params));
        v
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        self.apply_integer_parameters()?;
        let time = self.unit.time();
        self.unit.initialize(time).map_err(|e| e.to_string())?;
        self.mirror_outputs();
        let inputs = self.unit.inputs;
        self.balanced_under = Some((inputs.quill_force, inputs.quill_torque));
        Ok(())
    }

    fn internal_step(&self) -> f64 {
        self.unit.params.max_internal_step
    }

    fn calculate_outputs(&mut self) {
        // Ranges are checked on set, so the mirrors are valid; keep the last good modes if not.
        let _ = self.apply_integer_parameters();
        self.unit.update_outputs();
        self.mirror_outputs();
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        self.apply_integer_parameters().map_err(StepError::Error)?;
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
        self.mirror_outputs();
        Ok(())
    }

    fn implausible(&self) -> Option<Implausible> {
        Plausible::first_outside(&PLAUSIBLE, self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn steps_through_the_trait_and_rejects_bad_modes() {
        let mut m = TopDriveFmu::new(&TopDriveConfig::default()).expect("valid");
        m.drive_mode = 1;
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
        m.hoist_mode = 7;
        let err = m.do_step(2.0, 1e-4).unwrap_err();
        assert!(
            matches!(err, StepError::Error(ref s) if s.contains("hoist_mode = 7")),
            "{err:?}"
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
        let m = TopDriveFmu::new(&c).expect("valid");
        assert_eq!((m.drive_mode, m.hoist_mode), (1, 1));
    }
}
