//! Top drive: the surface system of the drilling-vibration model (thesis §3.3–3.4,
//! docs/MODEL.md §2).
//!
//! A three-phase induction motor ([`motor`]) fed direct-on-line or by a V/f drive with a PI
//! speed controller ([`supply`]) turns the quill through a gearbox ([`gearbox`]); the quill hangs
//! from the travelling block on the cable-and-derrick spring, whose line the drawworks pays out
//! under manual or auto-driller control ([`hoist`]); the mud pumps set the flow ([`pumps`]).
//! The physics modules know nothing of FMI; [`fmu`] is the adapter (variable table and glue),
//! exported as `topdrive.fmu` by the thin `cdylib/` crate.
//!
//! Ports (docs/PORTS.md, lower port `quill_*`): the quill's motion goes down (position downhole +,
//! angle clockwise from above +); `quill_force` (positive in compression) and `quill_torque`
//! (positive resisting rotation) come back from the drill string, which owns the spring between
//! the two. Here the quill is rigid with the block (axially) and with the gear train (in rotation).
//!
//! # Integration
//!
//! [`TopDrive::step`] advances one communication step with the inputs held, using classical RK4
//! on sub-steps no longer than [`Params::max_internal_step`] (default 1e-4 s). The electrical
//! dynamics set that step, not stiffness: the fastest eigenvalues are the supply's 377 rad/s and
//! the leakage decay (R_s + R_r)/(L_ls + L_lr) ≈ 70 1/s, so RK4 would be stable up to ≈ 7 ms,
//! but resolving the 60 Hz flux waves accurately needs ≲ 5e-4 s. Measured steady torque error
//! at 1 % slip against the equivalent circuit (tests/torque_slip.rs): 0.0002 % at 1e-4 s
//! (ω_e h = 0.038, 167 steps per cycle), 0.006 % at 2.5e-4, 0.1 % at 5e-4, 1.5 % at 1e-3, 19 %
//! at 2e-3. One RK4 step costs well under a microsecond, so the default communication step
//! (1e-4 s) is a single sub-step. The axial block mode (√(k/M) = 36 rad/s) is much slower.

// Units are written in brackets, `[N/m]`, as the project's docs do; rustdoc would take them for
// links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod control;
pub mod error;
pub mod fmu;
pub mod gearbox;
pub mod hoist;
pub mod integrator;
pub mod motor;
pub mod parameters;
pub mod pumps;
pub mod supply;

use serde::{Deserialize, Serialize};

use control::{ControlMode, ControlParams};

pub use error::{ParamError, StepError};
use gearbox::GearboxParams;
use hoist::{AutoDrillerParams, AutoDrillerState, FeedDemand, HoistMode, HoistParams};
use motor::MotorParams;
use pumps::PumpParams;
use supply::{DriveFeedback, DriveMode, DriveOutput, VfdParams};

/// All parameters. `Default` is the thesis's case (Table B.1, Appx C).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    pub motor: MotorParams,
    pub drive_mode: DriveMode,
    pub vfd: VfdParams,
    /// Torsional-vibration control through the V/f drive's speed loop ([`control`]).
    pub control: ControlParams,
    pub gearbox: GearboxParams,
    pub hoist: HoistParams,
    pub hoist_mode: HoistMode,
    pub autodriller: AutoDrillerParams,
    pub pumps: PumpParams,
    /// Longest internal RK4 step [s]; see the crate docs for why 1e-4 s.
    #[serde(deserialize_with = "quantity::de::time")]
    pub max_internal_step: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            motor: MotorParams::default(),
            drive_mode: DriveMode::DirectOnLine,
            vfd: VfdParams::default(),
            control: ControlParams::default(),
            gearbox: GearboxParams::default(),
            hoist: HoistParams::default(),
            hoist_mode: HoistMode::PrescribedVelocity,
            autodriller: AutoDrillerParams::default(),
            pumps: PumpParams::default(),
            max_internal_step: 1e-4,
        }
    }
}

impl Params {
    /// The first of [`Params::problems`], if any.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.problems().into_iter().next().map_or(Ok(()), Err)
    }

    /// Every parameter the top drive cannot run with, each naming the parameter and its value.
    /// The ranges are the table's (`parameters::PARAMETERS`); what one value alone cannot say
    /// is here.
    pub fn problems(&self) -> Vec<ParamError> {
        let mut problems: Vec<ParamError> =
            fmi2::parameter::problems(&parameters::PARAMETERS, self)
                .into_iter()
                .map(ParamError::Range)
                .collect();
        let mut inconsistent = |name, value, reason: String| {
            problems.push(ParamError::Inconsistent {
                name,
                value,
                reason,
            })
        };
        if self.vfd.boost_voltage >= self.motor.rated_voltage {
            inconsistent(
                "vfd_boost_voltage",
                self.vfd.boost_voltage,
                "must be below motor_rated_voltage".into(),
            );
        }
        // The mitigating modes act through the drive's speed loop; on the fixed supply there
        // is none, and silently running stiff would mislead.
        if self.control.mode != ControlMode::Stiff
            && self.drive_mode != DriveMode::VariableFrequency
        {
            inconsistent(
                "control_mode",
                self.control.mode as u8 as f64,
                "soft_torque (1) and z_torque (2) act through the V/f drive: needs drive_mode = variable_frequency (1)".into(),
            );
        }
        if self.control.mode == ControlMode::SoftTorque && self.control.soft_torque_gain == 0.0 {
            inconsistent(
                "soft_torque_gain",
                0.0,
                "must be > 0 with control_mode = 1 (soft_torque): the drive would not hold the speed".into(),
            );
        }
        let pumps = &self.pumps;
        if pumps.pulsation_amplitude > pumps.mean_flow_rate {
            inconsistent(
                "mud_flow_pulsation_amplitude",
                pumps.pulsation_amplitude,
                format!(
                    "exceeds mud_flow_mean = {} m3/s; the rule is mud_flow_pulsation_amplitude <= mud_flow_mean, for the flow Q_m + Q_a sin(q t) would run the pumps backwards (with mud_flow_mean = 0, set mud_flow_pulsation_amplitude = 0 too)",
                    fmi2::Shortest(pumps.mean_flow_rate)
                ),
            );
        }
        problems
    }
}

/// Inputs, held over a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Inputs {
    /// Axial force from the string at the quill [N], positive in compression.
    #[serde(deserialize_with = "quantity::de::force")]
    pub quill_force: f64,
    /// Torque from the string on the quill [N·m], positive resisting clockwise rotation.
    #[serde(deserialize_with = "quantity::de::torque")]
    pub quill_torque: f64,
    /// Quill speed setpoint for the V/f drive [rad/s].
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub speed_setpoint: f64,
    /// Drawworks line speed in manual mode [m/s], downhole +.
    #[serde(deserialize_with = "quantity::de::speed")]
    pub block_velocity_setpoint: f64,
    /// Auto-driller WOB setpoint [N]; > 0 switches the WOB loop on (and tares the hook load).
    #[serde(deserialize_with = "quantity::de::force")]
    pub wob_setpoint: f64,
    /// Auto-driller feed rate in ROP mode [m/s].
    #[serde(deserialize_with = "quantity::de::speed")]
    pub rop_setpoint: f64,
    /// Mud pumps running.
    pub pumps_on: bool,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            quill_force: 0.0,
            quill_torque: 0.0,
            speed_setpoint: gearbox::THESIS_DESIRED_QUILL_SPEED,
            block_velocity_setpoint: 0.0,
            wob_setpoint: 0.0,
            rop_setpoint: 0.0,
            pumps_on: true,
        }
    }
}

/// What the unit shows after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Outputs {
    pub quill_position: f64,
    pub quill_velocity: f64,
    pub quill_angle: f64,
    pub quill_speed: f64,
    /// Cable tension less the block weight [N] (weight indicator zeroed with the empty block).
    pub hook_load: f64,
    /// Torque in the string at surface [N·m] (the connection torque, `quill_torque`).
    pub surface_torque: f64,
    pub motor_speed_rpm: f64,
    pub electromagnetic_torque: f64,
    pub current_a: f64,
    pub current_b: f64,
    pub current_c: f64,
    /// (ω_s − p ω_r)/ω_s [-]; 0 when the stator frequency is 0.
    pub slip: f64,
    /// Electrical input power v_α i_α + v_β i_β [W].
    pub electrical_power: f64,
    /// Stator frequency [Hz].
    pub supply_frequency: f64,
    pub block_position: f64,
    pub block_velocity: f64,
    pub drawworks_velocity: f64,
    pub autodriller_state: AutoDrillerState,
    /// WOB the auto-driller sees (off-bottom hook load − filtered hook load) [N]; 0 when off.
    pub wob_estimate: f64,
    /// The WOB set-point its loop tracks [N]: `wob_setpoint` through the ramp-rate limit; 0
    /// when off.
    pub wob_target: f64,
    pub mud_flow_rate: f64,
}

// State layout. Flux linkages first so `motor` functions take a slice of them.
const LAMBDA_S_ALPHA: usize = 0;
const LAMBDA_R_ALPHA: usize = 2;
const LAMBDA_R_BETA: usize = 3;
const ROTOR_SPEED: usize = 4;
const ROTOR_ANGLE: usize = 5;
const SUPPLY_ANGLE: usize = 6;
const SPEED_INTEGRATOR: usize = 7;
const CURRENT_FILTERED: usize = 8;
const LINE_POSITION: usize = 9;
const BLOCK_POSITION: usize = 10;
const BLOCK_VELOCITY: usize = 11;
const FEED_INTEGRATOR: usize = 12;
const HOOK_LOAD_FILTERED: usize = 13;
/// Low-pass of the measured string torque (z_torque's T̄).
const TORQUE_FILTERED: usize = 14;
/// z_torque's band-passed torque: the fluctuation T − T̄ low-pass filtered.
const TORQUE_FLUCTUATION_FILTERED: usize = 15;
/// The WOB set-point the auto-driller's loop tracks: `wob_setpoint` through the ramp-rate
/// limit (`AutoDrillerParams::wob_ramp_rate`).
const WOB_TARGET: usize = 16;
const NX: usize = 17;
const STATE_NAMES: [&str; NX] = [
    "stator_flux_alpha",
    "stator_flux_beta",
    "rotor_flux_alpha",
    "rotor_flux_beta",
    "rotor_speed",
    "rotor_angle",
    "supply_angle",
    "speed_controller_integrator",
    "current_filtered",
    "drawworks_line_position",
    "block_position",
    "block_velocity",
    "autodriller_integrator",
    "hook_load_filtered",
    "string_torque_filtered",
    "string_torque_fluctuation_filtered",
    "autodriller_wob_target",
];

/// Algebraic quantities of one model evaluation.
#[derive(Debug, Clone, Copy)]
struct Signals {
    currents: motor::Currents,
    torque: f64,
    v_alpha: f64,
    v_beta: f64,
    drive: DriveOutput,
    line_velocity: f64,
    cable_tension: f64,
    wob_estimate: f64,
    autodriller_state: AutoDrillerState,
}

/// The top drive unit: parameters, inputs, state, outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopDrive {
    pub params: Params,
    pub inputs: Inputs,
    state: [f64; NX],
    time: f64,
    /// Cable tension at zero stretch [N], set so the block starts at rest (see `initialize`).
    cable_pretension: f64,
    /// Off-bottom hook load the auto-driller tared [N].
    off_bottom_hook_load: f64,
    wob_loop_on: bool,
    /// When the WOB setpoint was switched on [s] (for the tare delay).
    wob_requested_at: Option<f64>,
    outputs: Outputs,
}

impl TopDrive {
    /// Build at rest: motor unpowered (zero flux, standstill), block at rest for the current
    /// inputs (see [`TopDrive::initialize`]).
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        let mut td = TopDrive {
            params,
            inputs: Inputs::default(),
            state: [0.0; NX],
            time: 0.0,
            cable_pretension: 0.0,
            off_bottom_hook_load: 0.0,
            wob_loop_on: false,
            wob_requested_at: None,
            outputs: Outputs::default(),
        };
        td.initialize(0.0)?;
        Ok(td)
    }

    /// Reset to the start state at `time` for the present parameters and inputs: motor at rest
    /// with zero flux, block in static equilibrium with the present `quill_force` (the cable
    /// carries block weight plus string), drawworks at zero.
    pub fn initialize(&mut self, time: f64) -> Result<(), ParamError> {
        self.params.validate()?;
        let h = &self.params.hoist;
        self.state = [0.0; NX];
        self.time = time;
        self.cable_pretension = (h.block_mass * h.gravity - self.inputs.quill_force).max(0.0);
        self.state[HOOK_LOAD_FILTERED] = self.cable_pretension - h.block_mass * h.gravity;
        self.state[TORQUE_FILTERED] = self.inputs.quill_torque;
        self.off_bottom_hook_load = self.state[HOOK_LOAD_FILTERED];
        self.wob_loop_on = false;
        self.wob_requested_at = None;
        self.update_outputs();
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// The outputs by `&mut`, for an adapter whose variable accessors hand out `&mut f64`;
    /// anything written here is overwritten by the next [`TopDrive::update_outputs`].
    pub fn outputs_mut(&mut self) -> &mut Outputs {
        &mut self.outputs
    }

    /// Set the communication time (the FMU adapter keeps it as t0 + n·h).
    pub fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// Recompute the outputs from the state and the present inputs.
    pub fn update_outputs(&mut self) {
        let (_, s) = self.evaluate(&self.state);
        let x = &self.state;
        let p = &self.params;
        let pole_pairs = f64::from(p.motor.pole_pairs);
        let [i_a, i_b, i_c] = motor::phase_currents(s.currents[0], s.currents[1]);
        let fs = s.drive.stator_frequency;
        self.outputs = Outputs {
            quill_position: x[BLOCK_POSITION],
            quill_velocity: x[BLOCK_VELOCITY],
            quill_angle: p.gearbox.to_quill(x[ROTOR_ANGLE]),
            quill_speed: p.gearbox.to_quill(x[ROTOR_SPEED]),
            hook_load: s.cable_tension - p.hoist.block_mass * p.hoist.gravity,
            surface_torque: self.inputs.quill_torque,
            motor_speed_rpm: x[ROTOR_SPEED] * 60.0 / (2.0 * std::f64::consts::PI),
            electromagnetic_torque: s.torque,
            current_a: i_a,
            current_b: i_b,
            current_c: i_c,
            slip: if fs.abs() > 1e-9 {
                (fs - pole_pairs * x[ROTOR_SPEED]) / fs
            } else {
                0.0
            },
            electrical_power: s.v_alpha * s.currents[0] + s.v_beta * s.currents[1],
            supply_frequency: fs / (2.0 * std::f64::consts::PI),
            block_position: x[BLOCK_POSITION],
            block_velocity: x[BLOCK_VELOCITY],
            drawworks_velocity: s.line_velocity,
            autodriller_state: s.autodriller_state,
            wob_estimate: if self.wob_loop_on {
                s.wob_estimate
            } else {
                0.0
            },
            wob_target: if self.wob_loop_on {
                self.wob_target(x)
            } else {
                0.0
            },
            mud_flow_rate: p.pumps.flow_rate(self.inputs.pumps_on, self.time),
        };
    }

    /// Advance by `h` seconds with the inputs held. On error the state is left as it was.
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        let substeps = (h / self.params.max_internal_step).ceil().max(1.0);
        // How many internal steps one FMU call may cost is bounded by the fmi2 layer for every
        // unit (fmi2::model::MAX_INTERNAL_STEPS_PER_CALL), before this is called.
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError::BadStepSize(h));
        }
        self.check_inputs()?;
        self.update_wob_tare();
        let saved = self.state;
        let dt = h / substeps;
        let t0 = self.time;
        let mut x = self.state;
        let setpoint = self.inputs.wob_setpoint;
        if self.params.autodriller.wob_ramp_rate <= 0.0 {
            // No limit: the target is the set-point, kept in the state so that a limit set
            // later ramps from where the loop stands, not from 0.
            x[WOB_TARGET] = if self.wob_loop_on { setpoint } else { 0.0 };
        }
        for k in 0..substeps as u64 {
            let before = setpoint - x[WOB_TARGET];
            integrator::rk4_step(&mut x, t0 + k as f64 * dt, dt, |_, s| self.evaluate(s).0);
            // The ramp moves at its rate until it meets the set-point and stops there: the
            // sub-step that would carry it past ends on it.
            if before != 0.0 && (setpoint - x[WOB_TARGET]) * before <= 0.0 {
                x[WOB_TARGET] = setpoint;
            }
        }
        x[SUPPLY_ANGLE] = x[SUPPLY_ANGLE].rem_euclid(2.0 * std::f64::consts::PI);
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            self.state = saved;
            return Err(StepError::NonFiniteState {
                name: STATE_NAMES[i],
                value: x[i],
                time: t0 + h,
            });
        }
        self.state = x;
        self.time = t0 + h;
        self.update_outputs();
        Ok(())
    }

    fn check_inputs(&self) -> Result<(), StepError> {
        let i = &self.inputs;
        for (name, value) in [
            ("quill_force", i.quill_force),
            ("quill_torque", i.quill_torque),
            ("speed_setpoint", i.speed_setpoint),
            ("block_velocity_setpoint", i.block_velocity_setpoint),
            ("wob_setpoint", i.wob_setpoint),
            ("rop_setpoint", i.rop_setpoint),
        ] {
            if !value.is_finite() {
                return Err(StepError::NonFiniteInput { name, value });
            }
        }
        Ok(())
    }

    /// Switching the WOB setpoint on tares the off-bottom hook load and resets the loop, as a
    /// driller zeroes the weight indicator before tagging bottom. With a tare delay the loop
    /// waits that long after the switch (the string settling), the drawworks meanwhile manual.
    fn update_wob_tare(&mut self) {
        let wants = self.params.hoist_mode != HoistMode::PrescribedVelocity
            && self.inputs.wob_setpoint > 0.0;
        if !wants {
            self.wob_requested_at = None;
            self.wob_loop_on = false;
            self.state[WOB_TARGET] = 0.0;
            return;
        }
        let since = *self.wob_requested_at.get_or_insert(self.time);
        let delay = self.params.autodriller.tare_delay;
        if !self.wob_loop_on && self.time - since >= delay - 1e-9 * delay.max(1.0) {
            self.off_bottom_hook_load = self.state[HOOK_LOAD_FILTERED];
            self.state[FEED_INTEGRATOR] = 0.0;
            // The ramp starts from the WOB the loop sees at the tare, 0 by its definition.
            self.state[WOB_TARGET] = 0.0;
            self.wob_loop_on = true;
        }
    }

    /// The rotating inertia at the quill [kg·m²]: motor through the gearbox plus the quill's.
    pub fn quill_inertia(&self) -> f64 {
        let g = &self.params.gearbox;
        g.inertia_at_motor(self.params.motor.inertia) * g.ratio * g.ratio
    }

    /// The WOB set-point the auto-driller's loop tracks [N] at state `x`: the ramp's state
    /// under a rate limit, `wob_setpoint` itself without one.
    fn wob_target(&self, x: &[f64; NX]) -> f64 {
        if self.params.autodriller.wob_ramp_rate > 0.0 {
            x[WOB_TARGET]
        } else {
            self.inputs.wob_setpoint
        }
    }

    /// z_torque's band-passed torque: T − T̄ through the low-pass of `z_torque_lowpass_time`
    /// (T − T̄ itself when that is 0).
    fn band_passed_torque(&self, x: &[f64; NX]) -> f64 {
        if self.params.control.z_torque_lowpass_time > 0.0 {
            x[TORQUE_FLUCTUATION_FILTERED]
        } else {
            self.inputs.quill_torque - x[TORQUE_FILTERED]
        }
    }

    /// dx/dt and the algebraic signals at state `x` with the present inputs.
    fn evaluate(&self, x: &[f64; NX]) -> ([f64; NX], Signals) {
        let p = &self.params;
        let u = &self.inputs;
        let flux: motor::Flux = [x[0], x[1], x[2], x[3]];
        let currents = motor::currents(&p.motor, &flux);
        let torque = motor::electromagnetic_torque(&p.motor, &flux, &currents);
        // Plain sqrt, not hypot: the magnitudes are far from overflow and hypot costs 5× more
        // on this hot path. |i_s| of the power-invariant vector is √3 × the phase RMS.
        let current_rms =
            (currents[0] * currents[0] + currents[1] * currents[1]).sqrt() / 3.0_f64.sqrt();
        let drive = match p.drive_mode {
            DriveMode::DirectOnLine => supply::direct_on_line(&p.motor),
            DriveMode::VariableFrequency => {
                let speed_loop = control::speed_loop(
                    &p.control,
                    p.gearbox.ratio,
                    self.quill_inertia(),
                    p.vfd.speed_gain,
                    p.vfd.speed_integral_time,
                    u.speed_setpoint,
                    u.quill_torque,
                    x[TORQUE_FILTERED],
                    self.band_passed_torque(x),
                );
                let vfd = VfdParams {
                    speed_gain: speed_loop.gain,
                    speed_integral_time: speed_loop.integral_time,
                    ..p.vfd
                };
                supply::variable_frequency(
                    &vfd,
                    &p.motor,
                    &DriveFeedback {
                        speed_setpoint: speed_loop.setpoint,
                        rotor_speed: x[ROTOR_SPEED],
                        integrator: x[SPEED_INTEGRATOR],
                        rotor_flux: (x[LAMBDA_R_ALPHA] * x[LAMBDA_R_ALPHA]
                            + x[LAMBDA_R_BETA] * x[LAMBDA_R_BETA])
                            .sqrt(),
                        current: x[CURRENT_FILTERED],
                        torque_feedforward: speed_loop.feedforward,
                    },
                )
            }
        };
        let (v_alpha, v_beta) =
            supply::clarke(supply::phase_voltages(drive.line_voltage, x[SUPPLY_ANGLE]));
        let dflux =
            motor::flux_derivatives(&p.motor, &flux, &currents, v_alpha, v_beta, x[ROTOR_SPEED]);

        let inertia = p.gearbox.inertia_at_motor(p.motor.inertia);
        let load = p.gearbox.torque_at_motor(u.quill_torque);
        let rotor_accel = (torque - p.motor.damping * x[ROTOR_SPEED] - load) / inertia;

        let wob_estimate = self.off_bottom_hook_load - x[HOOK_LOAD_FILTERED];
        let wob_target_rate = if self.wob_loop_on {
            p.autodriller.wob_target_rate(u.wob_setpoint, x[WOB_TARGET])
        } else {
            0.0
        };
        let demand = FeedDemand {
            block_velocity_setpoint: u.block_velocity_setpoint,
            wob_target: self.wob_target(x),
            wob_target_rate,
            rop_setpoint: u.rop_setpoint,
            wob_estimate,
            integrator: x[FEED_INTEGRATOR],
            wob_loop_on: self.wob_loop_on,
        };
        let (line_velocity, feed_rate, autodriller_state) =
            hoist::drawworks_command(p.hoist_mode, &p.autodriller, &demand);
        let h = &p.hoist;
        let cable_tension = h.cable_tension(
            self.cable_pretension,
            x[BLOCK_POSITION] - x[LINE_POSITION],
            x[BLOCK_VELOCITY] - line_velocity,
        );
        let hook_load = cable_tension - h.block_mass * h.gravity;

        let mut dx = [0.0; NX];
        dx[LAMBDA_S_ALPHA..LAMBDA_S_ALPHA + 4].copy_from_slice(&dflux);
        dx[ROTOR_SPEED] = rotor_accel;
        dx[ROTOR_ANGLE] = x[ROTOR_SPEED];
        dx[SUPPLY_ANGLE] = drive.stator_frequency;
        dx[SPEED_INTEGRATOR] = drive.integrator_rate;
        dx[CURRENT_FILTERED] = (current_rms - x[CURRENT_FILTERED]) / p.vfd.current_filter_time;
        dx[LINE_POSITION] = line_velocity;
        dx[BLOCK_POSITION] = x[BLOCK_VELOCITY];
        dx[BLOCK_VELOCITY] = h.block_acceleration(cable_tension, u.quill_force);
        dx[FEED_INTEGRATOR] = feed_rate;
        dx[WOB_TARGET] = wob_target_rate;
        dx[HOOK_LOAD_FILTERED] = (hook_load - x[HOOK_LOAD_FILTERED]) / h.hook_load_filter_time;
        dx[TORQUE_FILTERED] = (u.quill_torque - x[TORQUE_FILTERED]) / p.control.torque_filter_time;
        if p.control.z_torque_lowpass_time > 0.0 {
            dx[TORQUE_FLUCTUATION_FILTERED] =
                (u.quill_torque - x[TORQUE_FILTERED] - x[TORQUE_FLUCTUATION_FILTERED])
                    / p.control.z_torque_lowpass_time;
        }
        let signals = Signals {
            currents,
            torque,
            v_alpha,
            v_beta,
            drive,
            line_velocity,
            cable_tension,
            wob_estimate,
            autodriller_state,
        };
        (dx, signals)
    }
}
