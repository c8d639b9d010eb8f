//! The assembled BHA: bodies from the components bit upward, joints, wall contact and friction,
//! gravity, fluid damping, mud motor, the top connection and the bit loads, and `step(h)`.
//!
//! Integrator: leapfrog (kick–drift–kick, velocity Verlet) with the attitude drifted by the
//! exact exponential map, and the joints' springs implicit: the drift moves the bodies with
//! A⁻¹ M v, A = M + (h²/4) K ([`crate::stiff_joints`]), the trapezoidal rule on the joints and
//! the leapfrog on everything else. It stays symplectic, so with damping off the energy error
//! stays bounded (second order) instead of drifting, and it costs one load evaluation and one
//! block-tridiagonal solve per internal step. The torsional dampers (the joints' about the
//! body axes and the top connection's) are taken implicitly in the kicks (see [`Bha::kick`]),
//! since on the light drill-pipe bodies their rate alone would set the step. The internal
//! step is fixed at build time just under the stability limit of what stays explicit (the
//! contacts and the other dampers, see [`crate::stability`]) and a communication step is
//! split into equal sub-steps. Loads are evaluated into vectors sized once; `step` allocates
//! nothing.

use serde::{Deserialize, Serialize};

use crate::assembly::Assembly;
use crate::body::{BodyProps, BodyState};
use crate::config::{Config, FrictionMode};
use crate::fatigue::{self, JointFatigue};
use crate::implicit::{Anchors, Implicit};
use crate::joint::{self, Side};
use crate::math::{self, Mat3, Vec3, ZERO};
use crate::mud_motor::{motor_torque, nutation_force, MotorMode, MudMotorState};
use crate::outputs::{BodyOutput, Inputs, JointOutput, Outputs, ProbeOutput, SensorOutput};
use crate::sensor;
use crate::wall;
use crate::BhaError;
use fmi2::port::{HeldLoads, LoadExpansion};
use stick_slip::{friction_force, FrictionState};

/// The BHA model: what the build made, what the step advances, the loads it advanced by, the
/// inputs and the outputs, in one plain-data value (the FMU's state is all of it).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Bha {
    pub(crate) assembly: Assembly,
    /// Internal step bound [s]: fixed by the build, like the assembly, but public on its own
    /// since drillsim's timing reads it.
    pub internal_step: f64,
    /// What bounds the internal step: the stiffest modes of the whole BHA, probed once its
    /// assembly and start are built (so not the assembly's: the probe steps the BHA).
    pub(crate) stability: crate::stability::StabilityBound,
    pub state: State,
    pub(crate) loads: Loads,
    /// The chain's springs and dampers the integrator takes implicitly, factored at the last
    /// internal step: made from the assembly, so not saved (a restored BHA makes them again on
    /// its first step, to the same bits).
    #[serde(skip)]
    pub(crate) implicit: Implicit,
    pub inputs: Inputs,
    pub outputs: Outputs,
    pub(crate) adapter: crate::fmu::AdapterState,
}

/// What a step advances and the next one starts from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct State {
    /// Bit (0) upward.
    pub bodies: Vec<BodyState>,
    /// Friction elements (tangential, axial) per contact point.
    pub(crate) friction: Vec<[FrictionState; 2]>,
    pub(crate) motor: MudMotorState,
    /// Each joint's fatigue counters.
    pub(crate) fatigue: Vec<JointFatigue>,
    /// Simulated time [s].
    pub time: f64,
    /// Start of the current communication step: inputs are extrapolated from here [s].
    pub(crate) step_start: f64,
    /// The port's velocity and angular speed the last step was taken with (None before the
    /// first step). The top link's dampers in `top_force`/`top_torque` use these, not inputs
    /// set since: the output is the damper's load on the top body at the end of that step, so
    /// a master that sets the string's new bottom speed and reads the torque again (OMSimulator
    /// does) does not get c·(ω_new − ω_old), an explicit damper across the FMU boundary that
    /// rings at twice the step (c = 1.4e4 N·m·s/rad on a 10 m drill-pipe segment).
    pub(crate) stepped_port_rates: Option<(f64, f64)>,
    /// The bit loads' expansion the current step follows: the bit–rock unit's, or the one its
    /// contact's stated stiffness implies (None: the loads held).
    pub(crate) bit_expansion: Option<LoadExpansion>,
    /// What following a held WOB needs of the steps before ([`HeldLoads`]).
    pub(crate) held_loads: HeldLoads,
}

/// The last load evaluation, at the current state. Saved with it: the next half-kick starts
/// from these loads, and evaluating them again would advance the friction springs and the
/// motor a second time.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Loads {
    /// Per body: joints, wall, fluid, gravity and motor (internal), force inertial, torque in
    /// the body frame.
    pub(crate) force: Vec<Vec3>,
    pub(crate) torque: Vec<Vec3>,
    /// Per body: attitude as a matrix, and the angular velocity in inertial components.
    pub(crate) rot: Vec<Mat3>,
    pub(crate) omega: Vec<Vec3>,
    /// The top link's load on the last body and the bit's on the first (boundary).
    pub(crate) top: (Vec3, Vec3),
    pub(crate) bit: (Vec3, Vec3),
    /// The joints' spring moments (upper body frame) [N·m].
    pub(crate) joint_moment: Vec<Vec3>,
}

impl Bha {
    /// Build the BHA at rest (straight, on the hole axis or resting on the low side) and fix its
    /// internal step from the stability bound.
    pub fn new(config: &Config) -> Result<Self, BhaError> {
        Self::with_inputs(config, Inputs::default())
    }

    /// As [`Bha::new`], settling on the low side under the given start inputs (e.g. a WOB).
    pub fn with_inputs(config: &Config, inputs: Inputs) -> Result<Self, BhaError> {
        if let Some((name, value)) = inputs.first_non_finite() {
            return Err(BhaError::NonFiniteInput { name, value });
        }
        config.validate()?;
        let mut assembly = Assembly::new(config);
        let bodies = assembly.straight();
        let props = &assembly.props;
        let n = props.len();
        let probes = config
            .probes
            .iter()
            .map(|p| {
                let face = bodies[0].position[2] + props[0].half_length;
                let body = (0..n).min_by(|&a, &b| {
                    let da = (face - bodies[a].position[2] - p.distance_behind_bit).abs();
                    let db = (face - bodies[b].position[2] - p.distance_behind_bit).abs();
                    da.total_cmp(&db)
                });
                ProbeOutput {
                    body: body.unwrap_or(0),
                    ..Default::default()
                }
            })
            .collect();
        let outputs = Outputs {
            bodies: vec![BodyOutput::default(); n],
            joints: vec![JointOutput::default(); n.saturating_sub(1)],
            probes,
            sensors: config
                .sensors
                .iter()
                .map(|s| SensorOutput {
                    placement: sensor::place(props, s.distance_from_bit),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        };
        let mut bha = Bha {
            state: State {
                bodies,
                friction: vec![[FrictionState::default(); 2]; assembly.contacts.len()],
                motor: MudMotorState::default(),
                fatigue: vec![
                    JointFatigue::new(config.fatigue.endurance_limit);
                    n.saturating_sub(1)
                ],
                time: 0.0,
                step_start: 0.0,
                stepped_port_rates: None,
                bit_expansion: None,
                held_loads: HeldLoads::default(),
            },
            loads: Loads {
                force: vec![ZERO; n],
                torque: vec![ZERO; n],
                rot: vec![[[0.0; 3]; 3]; n],
                omega: vec![ZERO; n],
                top: (ZERO, ZERO),
                bit: (ZERO, ZERO),
                joint_moment: vec![ZERO; n.saturating_sub(1)],
            },
            assembly,
            internal_step: 0.0,
            stability: Default::default(),
            implicit: Implicit::default(),
            inputs,
            outputs,
            adapter: Default::default(),
        };
        // Bounded work (a fixed number of load evaluations, ~0.15 s at 35 bodies) whatever the
        // parameters; what takes unbounded time at a tiny step is the settling below and every
        // step after, so a step below the floor is refused here, before either.
        bha.stability = crate::stability::bound(&mut bha);
        let bound = bha.stability.step;
        bha.internal_step = config.max_internal_step.map_or(bound, |cap| cap.min(bound));
        let step = bha.internal_step;
        if step.is_nan() || step < crate::stability::MIN_INTERNAL_STEP {
            return Err(BhaError::TooStiff {
                step: bha.internal_step,
                floor: crate::stability::MIN_INTERNAL_STEP,
                culprits: crate::stability::culprits(&bha),
            });
        }
        if config.settle_at_start {
            // No motor torque while settling: the start has the pumps' flow but no rotation.
            let mode = bha.assembly.config.mud_motor.mode;
            bha.assembly.config.mud_motor.mode = if mode == MotorMode::None {
                mode
            } else {
                MotorMode::Pdm
            };
            // Nor the bit loads' expansion (its reference time and position are the master's,
            // not the settling clock's), and the port held where it is.
            let inputs = bha.inputs;
            bha.inputs.mud_flow_rate = 0.0;
            bha.inputs.top_velocity = 0.0;
            bha.inputs.top_speed = 0.0;
            bha.inputs.bit_linearisation = Default::default();
            bha.evaluate_internal(0.0);
            bha.settle()?;
            bha.assembly.config.mud_motor.mode = mode;
            bha.inputs = inputs;
            // Made without the constant-speed motor's spring and damper, which the mode adds.
            bha.implicit = Implicit::default();
        }
        for s in &mut bha.state.bodies {
            s.angular_velocity[2] = config.initial_spin;
        }
        bha.evaluate_internal(0.0);
        bha.evaluate_boundary();
        bha.update_outputs();
        Ok(bha)
    }

    /// Let the BHA come to rest on the low side under gravity with the start inputs (dynamic
    /// relaxation: the leapfrog plus a velocity decay of 40 /s, about critical for the first
    /// lateral modes on the wall), then start the clock, the spin and the port references
    /// from there. Guessing the static shape instead (bodies on the wall, top on the axis, the
    /// bit's larger OD holding the housing up) puts 10⁷ N into the shear springs.
    fn settle(&mut self) -> Result<(), BhaError> {
        let h = self.internal_step;
        let decay = libm::exp(-40.0 * h);
        let steps = (0.5 / h).ceil() as usize;
        // A bent housing grows its bend over the first half of the settling: all at once, the
        // straight start would spring into the wall with the bend's full moment.
        let bend = crate::mud_motor::bend_joint(&self.assembly.config);
        for k in 0..steps {
            if let Some(j) = bend {
                let mut motor = self.assembly.config.mud_motor;
                motor.bend_angle *= (k as f64 / (0.5 * steps as f64)).min(1.0);
                let q0 = crate::mud_motor::bend_rotation(&motor);
                self.assembly.joints[j].rest = Some((q0, q0.to_matrix()));
            }
            self.step(h)?;
            for s in &mut self.state.bodies {
                s.velocity = math::scale(decay, s.velocity);
                s.angular_velocity = math::scale(decay, s.angular_velocity);
            }
        }
        let s = &mut self.state;
        for b in &mut s.bodies {
            b.velocity = ZERO;
            b.angular_velocity = ZERO;
            b.spin_angle = 0.0;
        }
        s.friction
            .iter_mut()
            .for_each(|f| *f = [FrictionState::default(); 2]);
        s.motor = MudMotorState::default();
        let gate = self.assembly.config.fatigue.endurance_limit;
        s.fatigue
            .iter_mut()
            .for_each(|f| *f = JointFatigue::new(gate));
        s.time = 0.0;
        s.step_start = 0.0;
        s.stepped_port_rates = None;
        s.bit_expansion = None;
        s.held_loads = HeldLoads::default();
        self.assembly.bit_z0 = s.bodies[0].position[2];
        Ok(())
    }

    pub fn config(&self) -> &Config {
        &self.assembly.config
    }

    pub fn body_props(&self) -> &[BodyProps] {
        &self.assembly.props
    }

    /// What limits the internal step.
    pub fn stability(&self) -> &crate::stability::StabilityBound {
        &self.stability
    }

    /// Advance by `h` seconds with the inputs held (port motion extrapolated with its velocity).
    pub fn step(&mut self, h: f64) -> Result<(), BhaError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(BhaError::BadStep(h));
        }
        if let Some((name, value)) = self.inputs.first_non_finite() {
            return Err(BhaError::NonFiniteInput { name, value });
        }
        // A restored BHA makes its implicit chain here, before the first kick needs it.
        self.ensure_implicit();
        let substeps = (h / self.internal_step - 1e-9).ceil().max(1.0) as usize;
        let dt = h / substeps as f64;
        let t0 = self.state.time;
        self.state.step_start = t0;
        self.state.stepped_port_rates = Some((self.inputs.top_velocity, self.inputs.top_speed));
        self.state.bit_expansion = if self.inputs.bit_linearisation.is_active() {
            Some(self.inputs.bit_linearisation)
        } else {
            self.state.held_loads.start_step(
                (
                    self.assembly.config.bit_contact_stiffness,
                    self.assembly.config.bit_contact_damping,
                ),
                (self.inputs.bit_force, self.inputs.bit_torque),
                t0,
                // The motion as sent to the bit–rock unit (the drift's rates, `update_outputs`).
                (
                    self.outputs.bit_position,
                    self.outputs.bit_velocity,
                    self.outputs.bit_speed,
                ),
            )
        };
        // The torque's slope is followed explicitly at the internal step: where a bit's torque
        // falls steeply with speed (T_ω to −1.6e4 N·m·s/rad near standstill, −5.8e3 on a bit
        // bouncing at 6.4e-3 s) it would throw the bit's spin off at ω dt > 1 and on to a
        // non-finite state. Bounded at half the bit's spin inertia per internal step (−1.3e3
        // for the default bit), past that it is held. A torque that rises steeply with speed
        // (the thesis law's cutting torque near standstill) is a damper the explicit kick
        // overshoots once T_ω dt / J > 2, and the bit's spin rings from sample to sample
        // (README "Not done yet" has the figures): bounded at J/dt, which brings the spin to
        // where the torque balances within one internal step, as the steeper slope would.
        if let Some(e) = &mut self.state.bit_expansion {
            let per_step = self.assembly.props[0].inertia[2] / self.internal_step;
            e.torque_d_speed = e.torque_d_speed.clamp(-0.5 * per_step, per_step);
        }
        // The inputs changed at the communication point: refresh the boundary loads.
        self.evaluate_boundary();
        // The bit–rock unit's view of the bit, checked at the instant it belongs to: the start
        // of this step (Jacobi, a master that steps the BHA first) or its end (the bit–rock
        // unit stepped first).
        let view_at = self
            .inputs
            .bit_linearisation
            .is_active()
            .then_some(self.inputs.bit_linearisation.reference_time);
        let at = |t: f64| view_at.is_some_and(|r| fmi2::instance::same_time(r, t, h));
        if at(t0) {
            self.check_bit_view();
        }
        // Kick–drift–kick, the second half kick of one internal step and the first of the next
        // taken as one (the same loads: the leapfrog's own economy, one damper solve fewer).
        for k in 0..substeps {
            self.kick(0.5 * dt);
            self.drift(dt);
            self.state.time = t0 + (k + 1) as f64 * dt;
            self.evaluate_internal(dt);
            self.evaluate_boundary();
            self.kick(0.5 * dt);
        }
        self.state.time = t0 + h;
        self.state.step_start = self.state.time;
        // The port goes on at its velocity until its inputs are set again (docs/PORTS.md).
        self.inputs.top_position += self.inputs.top_velocity * h;
        self.inputs.top_angle += self.inputs.top_speed * h;
        if let Some(i) = self.state.bodies.iter().position(|s| !s.is_finite()) {
            return Err(BhaError::NonFinite {
                body: i,
                time: self.state.time,
            });
        }
        self.update_outputs();
        // The bit's velocity and speed as its position and angle move: the drift's (the
        // kicked ones are momenta over the bare mass; with a stiff joint above the bit they
        // differ by its vibration, and a bit–rock unit extrapolating the bit's position with
        // the kicked velocity over 6.4e-3 s got its WOB 1.6 % RMS wrong, against 0.74 %).
        let anchors = self.anchors();
        let w = self
            .implicit
            .drift_velocities(dt, &self.state.bodies, &self.loads.rot, anchors)[0];
        self.outputs.bit_velocity = w[2];
        self.outputs.bit_speed = w[5];
        if at(self.state.time) {
            self.check_bit_view();
        }
        self.count_fatigue();
        Ok(())
    }

    /// The force the bit–rock unit's view of the bit (its reference position and velocity) is
    /// off by at the bit's motion now, into the adapter's [`ExtrapolationError`].
    fn check_bit_view(&mut self) {
        let lin = &self.inputs.bit_linearisation;
        let error = lin.force_d_position * (self.outputs.bit_position - lin.reference_position)
            + lin.force_d_velocity * (self.outputs.bit_velocity - lin.reference_velocity);
        if let Some(found) = self.adapter.bit_view.record(error, self.inputs.bit_force) {
            self.adapter.bit_view_off = Some(found);
        }
    }

    /// One sample of every joint's fibres into its rainflow counters: once per communication
    /// step (work per joint: four compares, more only at a turning point).
    fn count_fatigue(&mut self) {
        let sn = self.assembly.config.fatigue;
        for (j, f) in self.state.fatigue.iter_mut().enumerate() {
            let s = &self.assembly.joint_sections[j];
            let m = self.loads.joint_moment[j];
            let axial = -self.outputs.joints[j].axial_force / s.area;
            f.sample(&sn, [m[0], m[1]], axial, s.outer_radius / s.second_moment);
            let d = f.damage();
            self.outputs.joints[j].fatigue_damage = d;
            if d > self.outputs.fatigue_damage_max {
                self.outputs.fatigue_damage_max = d;
                self.outputs.fatigue_worst_joint = j as f64;
            }
        }
    }

    /// Force and torque on body `i`: its joints, wall and fluid, plus the bit's load on the
    /// first body and the top link's on the last.
    #[inline(always)]
    fn total_load(&self, i: usize) -> ([f64; 3], [f64; 3]) {
        let (mut f, mut t) = (self.loads.force[i], self.loads.torque[i]);
        if i == 0 {
            math::add_assign(&mut f, self.loads.bit.0);
            math::add_assign(&mut t, self.loads.bit.1);
        }
        if i == self.state.bodies.len() - 1 {
            math::add_assign(&mut f, self.loads.top.0);
            math::add_assign(&mut t, self.loads.top.1);
        }
        (f, t)
    }

    /// Half a kick: the loads explicitly, then the chain's dampers implicitly (backward Euler
    /// over the half step, [`Implicit::damp`]). Explicit, the joints' torsional dampers
    /// (500 N·m·s/rad on the 0.11 kg·m² drill-pipe bodies, between two joints: γ ≈ 1.8e4 /s)
    /// held the default scenario's internal step at 8.9e-5 s, the top link's (in a coupled run
    /// the string's last half segment, 1.4e4 N·m·s/rad on the 0.26 kg·m² top sub) at 2.7e-5 s,
    /// and with the springs implicit the joints' lateral dampers still at 1.6e-4 s.
    fn kick(&mut self, h: f64) {
        for i in 0..self.state.bodies.len() {
            let (f, t) = self.total_load(i);
            self.state.bodies[i].kick(
                &self.assembly.props[i],
                f,
                t,
                h,
                self.assembly.config.gyroscopic,
            );
        }
        self.implicit
            .damp(h, &mut self.state.bodies, &self.loads.rot);
    }

    /// The drift: the bodies move with the velocities the implicit springs leave of the kicked
    /// ones ([`Implicit::drift_velocities`]), their anchors (the port, the constant-speed
    /// motor) moving on.
    fn drift(&mut self, h: f64) {
        let anchors = self.anchors();
        let bodies = &mut self.state.bodies;
        let drift = self
            .implicit
            .drift_velocities(h, bodies, &self.loads.rot, anchors);
        for (s, w) in bodies.iter_mut().zip(drift) {
            s.drift_with(h, [w[0], w[1], w[2]], [w[3], w[4], w[5]]);
        }
    }

    /// What the implicit springs' far ends move with: the port, the constant-speed motor.
    fn anchors(&self) -> Anchors {
        let motor = &self.assembly.config.mud_motor;
        Anchors {
            port_velocity: self.inputs.top_velocity,
            port_speed: self.inputs.top_speed,
            motor_speed: if motor.mode == MotorMode::ConstantSpeed {
                motor.speed
            } else {
                0.0
            },
        }
    }

    /// The chain's implicit springs and dampers, made again where they are not this BHA's
    /// (built, restored, or the motor's mode changed).
    fn ensure_implicit(&mut self) {
        if self.implicit.bodies() != self.state.bodies.len() {
            self.implicit = Implicit::new(&self.assembly);
        }
    }

    /// Loads that do not depend on the inputs, at the current state. `h` is the time the
    /// friction springs and the motor reference advance over (0: evaluate only).
    pub(crate) fn evaluate_internal(&mut self, h: f64) {
        self.ensure_implicit();
        let a = &self.assembly;
        let cfg = &a.config;
        let n = self.state.bodies.len();
        for i in 0..n {
            let s = &self.state.bodies[i];
            let p = &a.props[i];
            let r = s.attitude.to_matrix();
            self.loads.rot[i] = r;
            let w_in = math::mat_vec(&r, s.angular_velocity);
            self.loads.omega[i] = w_in;
            let mut f = math::scale(p.mass, a.gravity);
            // Fluid damping in the body frame (Appx C Rfluid = diag(4, 4, 5), Rfluid_tor 0.1):
            // R diag(c_l, c_l, c_a) Rᵀ v = c_l v + (c_a − c_l)(ẑ·v) ẑ with ẑ the body axis (R
            // orthonormal), one dot product instead of two matrix products.
            let axis = math::column_z(&r);
            let along =
                (cfg.fluid_axial_damping - cfg.fluid_lateral_damping) * math::dot(axis, s.velocity);
            math::sub_assign(&mut f, math::scale(cfg.fluid_lateral_damping, s.velocity));
            math::sub_assign(&mut f, math::scale(along, axis));
            let mut t = [0.0, 0.0, -cfg.fluid_spin_damping * s.angular_velocity[2]];
            let out = &mut self.outputs.bodies[i];
            out.contact_force = 0.0;
            out.in_contact = false;
            out.sliding = false;
            for k in a.contact_first[i]..a.contact_first[i + 1] {
                let cp = &a.contacts[k];
                // A point off the centre (a blade end) moves with the body's rotation too.
                let arm = math::scale(cp.offset, math::column_z(&r));
                let (pos, vel) = if cp.offset == 0.0 {
                    (s.position, s.velocity)
                } else {
                    (
                        math::add(s.position, arm),
                        math::add(s.velocity, math::cross(w_in, arm)),
                    )
                };
                let touching = if cfg.wall_contact {
                    wall::contact(&cp.wall, cp.clearance, pos, vel)
                } else {
                    None
                };
                match touching {
                    Some(c) if c.normal_force > 0.0 => {
                        out.contact_force += c.normal_force;
                        out.in_contact = true;
                        let push = math::scale(c.normal_force, c.normal);
                        math::sub_assign(&mut f, push);
                        if cp.offset != 0.0 {
                            math::sub_assign(&mut t, math::mat_t_vec(&r, math::cross(arm, push)));
                        }
                        if cfg.friction_mode != FrictionMode::Off {
                            // Contact point velocity: whirl of the point plus r × spin (§5.3).
                            let rim = math::scale(cp.radius, c.normal);
                            // A sleeve's surface does not turn with the pipe: its friction sees
                            // the point's own motion and reaches the body at the axis.
                            let (vc, lever) = match cp.bearing {
                                None => (
                                    math::add(vel, math::cross(w_in, rim)),
                                    if cp.offset == 0.0 {
                                        rim
                                    } else {
                                        math::add(arm, rim)
                                    },
                                ),
                                Some(_) => (vel, arm),
                            };
                            let tangent = [-c.normal[1], c.normal[0], 0.0];
                            let (vt, va) = (math::dot(vc, tangent), vc[2]);
                            let [tangential, axial] = cp.friction.as_ref().map_or(
                                [&cfg.tangential_friction, &cfg.axial_friction],
                                |[t, a]| [t, a],
                            );
                            let fr = &mut self.state.friction[k];
                            let (ft, fa) = match cfg.friction_mode {
                                FrictionMode::Combined => {
                                    let f2 = friction_force(
                                        tangential,
                                        &mut fr[0],
                                        c.normal_force,
                                        [vt, va],
                                        2,
                                        h,
                                    );
                                    (f2[0], f2[1])
                                }
                                _ => (
                                    friction_force(
                                        tangential,
                                        &mut fr[0],
                                        c.normal_force,
                                        [vt, 0.0],
                                        1,
                                        h,
                                    )[0],
                                    friction_force(
                                        axial,
                                        &mut fr[1],
                                        c.normal_force,
                                        [va, 0.0],
                                        1,
                                        h,
                                    )[0],
                                ),
                            };
                            out.sliding |= fr[0].sliding;
                            let ff = [ft * tangent[0], ft * tangent[1], fa];
                            math::add_assign(&mut f, ff);
                            math::add_assign(&mut t, math::mat_t_vec(&r, math::cross(lever, ff)));
                            if let Some(b) = &cp.bearing {
                                // The pipe turns in the sleeve against the bearing's friction,
                                // smoothed through zero speed (0.05 rad/s) so it does not chatter.
                                t[2] -= b.friction
                                    * c.normal_force
                                    * b.radius
                                    * libm::tanh(s.angular_velocity[2] / 0.05);
                            }
                        }
                    }
                    _ => {
                        if h > 0.0 {
                            self.state.friction[k] = [FrictionState::default(); 2];
                        }
                    }
                }
            }
            self.loads.force[i] = f;
            self.loads.torque[i] = t;
        }
        for j in 0..n.saturating_sub(1) {
            let loads = joint::evaluate(
                &a.joints[j],
                &Side {
                    props: &a.props[j],
                    state: &self.state.bodies[j],
                    rot: &self.loads.rot[j],
                },
                &Side {
                    props: &a.props[j + 1],
                    state: &self.state.bodies[j + 1],
                    rot: &self.loads.rot[j + 1],
                },
            );
            math::add_assign(&mut self.loads.force[j], loads.lower_force);
            math::add_assign(&mut self.loads.torque[j], loads.lower_torque);
            math::add_assign(&mut self.loads.force[j + 1], loads.upper_force);
            math::add_assign(&mut self.loads.torque[j + 1], loads.upper_torque);
            let out = &mut self.outputs.joints[j];
            out.bending_moment = loads.bending_moment;
            out.axial_force = loads.axial_force;
            self.loads.joint_moment[j] = loads.moment;
        }
        if cfg.mud_motor.mode != MotorMode::None && n >= 2 {
            // Motor torque about the housing axis: +T on the bit, −T on the housing.
            let axis = math::column_z(&self.loads.rot[1]);
            let (w_bit, w_housing) = (self.loads.omega[0], self.loads.omega[1]);
            let rel = (
                self.state.bodies[0].spin_angle - self.state.bodies[1].spin_angle,
                math::dot(math::sub(w_bit, w_housing), axis),
            );
            let torque = motor_torque(
                &cfg.mud_motor,
                &mut self.state.motor,
                rel,
                self.inputs.mud_flow_rate,
                a.motor_spring,
                h,
            );
            // The constant-speed damper on the relative spin is the kicks' (implicit, with the
            // chain's): the loads keep the rest, its pull towards the set speed included.
            let damper = if cfg.mud_motor.mode == MotorMode::ConstantSpeed {
                -a.motor_spring.1 * rel.1
            } else {
                0.0
            };
            let t_in = math::scale(torque - damper, axis);
            math::add_assign(
                &mut self.loads.torque[0],
                math::mat_t_vec(&self.loads.rot[0], t_in),
            );
            math::sub_assign(
                &mut self.loads.torque[1],
                math::mat_t_vec(&self.loads.rot[1], t_in),
            );
            self.outputs.motor_torque = torque;
            self.outputs.motor_speed = rel.1;
            if cfg.mud_motor.rotor_mass > 0.0 {
                let bodies = a.power_section.len();
                for i in a.power_section.clone() {
                    let s = &self.state.bodies[i];
                    let rel = (
                        self.state.bodies[0].spin_angle - s.spin_angle,
                        math::dot(
                            math::sub(w_bit, self.loads.omega[i]),
                            math::column_z(&self.loads.rot[i]),
                        ),
                    );
                    let f = nutation_force(&cfg.mud_motor, rel, s.angular_velocity[2], bodies);
                    math::add_assign(
                        &mut self.loads.force[i],
                        math::mat_vec(&self.loads.rot[i], f),
                    );
                }
            }
        }
    }

    /// Loads from the inputs: the top connection (port motion extrapolated from the start of
    /// the communication step) and the bit force and torque. Needs `rot` of the current state.
    pub(crate) fn evaluate_boundary(&mut self) {
        self.ensure_implicit();
        let n = self.state.bodies.len();
        let inp = self.inputs;
        // Bit: WOB pushes the bit face uphole, TOB resists the spin (docs/PORTS.md signs). An
        // imbalanced cutting structure adds a side force that turns with the bit (along its
        // body x axis), in proportion to WOB: the classic trigger of bit whirl.
        let r0 = &self.loads.rot[0];
        let face = math::scale(self.assembly.props[0].half_length, math::column_z(r0));
        let (bit_force, bit_torque) = self.bit_loads();
        let side = self.assembly.config.bit_imbalance * bit_force.max(0.0);
        let wob = [
            side * r0[0][0],
            side * r0[1][0],
            side * r0[2][0] - bit_force,
        ];
        let mut t_bit = math::mat_t_vec(r0, math::cross(face, wob));
        t_bit[2] += inp.bit_drive_torque - bit_torque;
        self.loads.bit = (wob, t_bit);
        let Some(k) = self.assembly.top else {
            self.loads.top = (ZERO, ZERO);
            return;
        };
        let dt = self.state.time - self.state.step_start;
        let s = &self.state.bodies[n - 1];
        let r = &self.loads.rot[n - 1];
        let lever = math::scale(-self.assembly.props[n - 1].half_length, math::column_z(r));
        let port = [
            0.0,
            0.0,
            self.assembly.top_z0 + inp.top_position + inp.top_velocity * dt,
        ];
        let d = math::sub(math::add(s.position, lever), port);
        // The top point's axial velocity, for the axial damper's share of the output.
        let w_in = math::mat_vec(r, s.angular_velocity);
        let point_velocity = s.velocity[2] + math::cross(w_in, lever)[2];
        // The springs here; the dampers (on the point's velocity relative to the port, and
        // bending and torsion) are linear in the chain's coordinates and the kicks take them
        // implicitly ([`Implicit::damp`]), all but the port's own motion, which pulls here.
        let f = [
            -k.lateral * d[0],
            -k.lateral * d[1],
            -k.axial * d[2] + k.axial_damping * inp.top_velocity,
        ];
        let mut t = math::mat_t_vec(r, math::cross(lever, f));
        // Parasitic bending spring holding the top body's axis on the hole axis (potential
        // 2 k_b (v_x² + v_y²) of the attitude quaternion, as in the joints).
        let q = s.attitude;
        let kv = [k.bending * q.v[0], k.bending * q.v[1], 0.0];
        math::sub_assign(
            &mut t,
            math::scale(2.0, math::add(math::scale(q.w, kv), math::cross(kv, q.v))),
        );
        let twist = inp.top_angle + inp.top_speed * dt - s.spin_angle;
        let spring = k.torsion * twist;
        t[2] += spring + k.torsion_damping * inp.top_speed;
        self.loads.top = (f, t);
        // Compression positive: the string pushes the BHA downhole (f_z > 0). The dampers at
        // the rates of the last step (`stepped_port_rates`).
        let (v_step, w_step) = self
            .state
            .stepped_port_rates
            .unwrap_or((inp.top_velocity, inp.top_speed));
        self.outputs.top_force = -k.axial * d[2] - k.axial_damping * (point_velocity - v_step);
        self.outputs.top_torque = spring + k.torsion_damping * (w_step - s.angular_velocity[2]);
    }

    /// WOB and TOB now: held as set, or followed from the bit–rock unit's expansion
    /// ([`LoadExpansion`]: the bit–rock unit's, or the held loads' by the stated contact) at
    /// the bit's current motion and time.
    fn bit_loads(&self) -> (f64, f64) {
        let inp = &self.inputs;
        let Some(lin) = &self.state.bit_expansion else {
            return (inp.bit_force, inp.bit_torque);
        };
        let bit = &self.state.bodies[0];
        let force = inp.bit_force
            + lin.force_d_position
                * (bit.position[2] - self.assembly.bit_z0 - lin.reference_position)
            + lin.force_d_velocity * (bit.velocity[2] - lin.reference_velocity)
            + lin.force_d_time * (self.state.time - lin.reference_time);
        if force <= 0.0 {
            return (0.0, 0.0);
        }
        let torque = inp.bit_torque
            + lin.torque_d_force * (force - inp.bit_force)
            + lin.torque_d_speed * (bit.angular_velocity[2] - lin.reference_speed);
        // The rock resists the bit's turning, it never drives it: the expansion stops at 0
        // rather than pass the torque's sign (as the force stops at 0). On a bit hammering the
        // rock in Jacobi at 1.28e-2 s (WOB 550 kN, T_ω −900 N·m·s/rad) the falling slope
        // carried the torque through 0 within the step: the default scenario's bit swung
        // between −427 and 730 rad/s (with the contacts' dampers implicit it ran away to
        // 1600 rad/s and a non-finite state); stopped at 0 it stays within 0–30 rad/s, and the
        // run is flagged as past the coupling's range.
        let torque = if inp.bit_torque >= 0.0 {
            torque.max(0.0)
        } else {
            torque.min(0.0)
        };
        (force, torque)
    }

    fn update_outputs(&mut self) {
        let s0 = &self.state.bodies[0];
        self.outputs.bit_position = s0.position[2] - self.assembly.bit_z0;
        self.outputs.bit_velocity = s0.velocity[2];
        self.outputs.bit_angle = s0.spin_angle;
        self.outputs.bit_speed = s0.angular_velocity[2];
        self.outputs.bit_motion_time = self.state.time;
        for (s, out) in self.state.bodies.iter().zip(self.outputs.bodies.iter_mut()) {
            let [x, y, _] = s.position;
            let r2 = x * x + y * y;
            out.x = x;
            out.y = y;
            out.radial_offset = r2.sqrt();
            out.whirl_angle = libm::atan2(y, x);
            out.whirl_speed = if r2 > 1e-18 {
                (x * s.velocity[1] - y * s.velocity[0]) / r2
            } else {
                0.0
            };
            out.spin_speed = s.angular_velocity[2];
        }
        for (j, out) in self.outputs.joints.iter_mut().enumerate() {
            // At the motor's bearing the torque is the motor's, not a spring's.
            out.torque = if self.assembly.joints[j].bearing {
                self.outputs.motor_torque
            } else {
                self.loads.joint_moment[j][2]
            };
            let st = fatigue::stresses(
                &self.assembly.joint_sections[j],
                out.bending_moment,
                out.axial_force,
                out.torque,
            );
            out.bending_stress = st.bending;
            out.axial_stress = st.axial;
            out.torsional_stress = st.torsional;
            out.von_mises_stress = st.von_mises;
        }
        for p in &mut self.outputs.probes {
            let b = &self.outputs.bodies[p.body];
            (p.x, p.y, p.radial_offset, p.whirl_speed, p.contact_force) =
                (b.x, b.y, b.radial_offset, b.whirl_speed, b.contact_force);
        }
        self.read_sensors();
    }

    /// The sensors from the loads of the last evaluation: the body's acceleration (its
    /// internal loads plus the bit's or the port's), Euler's equation for its angular one.
    fn read_sensors(&mut self) {
        let g = self.assembly.config.gravity;
        let inc = self.assembly.config.inclination;
        let gravity = [0.0, -g * libm::sin(inc), g * libm::cos(inc)];
        for k in 0..self.outputs.sensors.len() {
            let i = self.outputs.sensors[k].placement.body;
            // With the dampers the kicks take implicitly, at the current velocities.
            let (mut f, mut t) = self.total_load(i);
            let (f_lin, t_lin) = self
                .implicit
                .damper_load(i, &self.state.bodies, &self.loads.rot);
            math::add_assign(&mut f, f_lin);
            math::add_assign(&mut t, t_lin);
            let (s, p) = (&self.state.bodies[i], &self.assembly.props[i]);
            let out = &mut self.outputs.sensors[k];
            let w = s.angular_velocity;
            let net = math::sub(t, math::cross(w, math::hadamard(p.inertia, w)));
            let alpha = [
                net[0] / p.inertia[0],
                net[1] / p.inertia[1],
                net[2] / p.inertia[2],
            ];
            let a = sensor::specific_force(
                &self.loads.rot[i],
                [f[0] / p.lateral_mass, f[1] / p.lateral_mass, f[2] / p.mass],
                w,
                alpha,
                out.placement.offset,
                gravity,
            );
            out.acceleration_lateral = a[0];
            out.acceleration_tangential = a[1];
            out.acceleration_axial = a[2];
            out.speed = w[2];
            out.whirl_speed = self.outputs.bodies[i].whirl_speed;
            out.bending_moment = out
                .placement
                .joint
                .map_or(0.0, |j| self.outputs.joints[j].bending_moment);
        }
    }

    /// Recompute the outputs that depend on the inputs (top force and torque) without
    /// advancing; call after changing inputs to read consistent outputs.
    pub fn refresh_outputs(&mut self) {
        self.state.step_start = self.state.time;
        self.evaluate_boundary();
        self.update_outputs();
    }

    /// Every per-body vector as long as the bodies' states, every per-joint one a body less,
    /// the contact points' ranges in order and within the points, and every body or joint an
    /// index names among them: what a BHA read back from a serialized state must hold before
    /// a step indexes it.
    pub fn check_lengths(&self) -> Result<(), String> {
        let (a, l, o) = (&self.assembly, &self.loads, &self.outputs);
        let n = self.state.bodies.len();
        let joints = n.saturating_sub(1);
        fmi2::model::check_lengths(&[
            ("the body properties", a.props.len(), n),
            ("the rotations", l.rot.len(), n),
            ("the angular velocities", l.omega.len(), n),
            ("the forces", l.force.len(), n),
            ("the torques", l.torque.len(), n),
            ("the body outputs", o.bodies.len(), n),
            ("the joints", a.joints.len(), joints),
            ("the joint moments", l.joint_moment.len(), joints),
            ("the joint sections", a.joint_sections.len(), joints),
            ("the fatigue counters", self.state.fatigue.len(), joints),
            ("the joint outputs", o.joints.len(), joints),
            ("the contact ranges", a.contact_first.len(), n + 1),
            (
                "the friction elements",
                self.state.friction.len(),
                a.contacts.len(),
            ),
        ])?;
        let first = &a.contact_first;
        if first[0] != 0 || first.windows(2).any(|w| w[0] > w[1]) || first[n] != a.contacts.len() {
            return Err(format!(
                "the bodies' contact points are not {} points in order",
                a.contacts.len()
            ));
        }
        let range = &a.power_section;
        if range.start > range.end || range.end > n {
            return Err(format!(
                "the power section spans bodies {}..{}, of {n}",
                range.start, range.end
            ));
        }
        if let Some(p) = o.probes.iter().find(|p| p.body >= n) {
            return Err(format!("a probe is on body {}, of {n}", p.body));
        }
        for s in &o.sensors {
            let at = s.placement;
            if at.body >= n || at.joint.is_some_and(|j| j >= joints) {
                return Err(format!(
                    "a sensor is on body {} (joint {:?}), of {n} bodies",
                    at.body, at.joint
                ));
            }
        }
        if !self
            .state
            .fatigue
            .iter()
            .all(JointFatigue::within_its_stacks)
        {
            return Err("a fatigue counter holds more reversals than its stack".into());
        }
        Ok(())
    }
}
