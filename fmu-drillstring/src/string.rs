//! Lumped axial and torsional string dynamics (docs/MODEL.md §3.2; thesis eq 3.15–3.24, 4.8–4.27).
//!
//! Node i (segment i), downhole and clockwise positive, with T_j the tension in link j (link 0
//! joins the quill, link n is the BHA's, T_n = −bottom_force) and τ_j the torque in link j
//! (positive when the upper side leads, τ_n = bottom_torque):
//!
//!   M_i dV_i/dt = −T_i + T_{i+1} + W_i cos θ̄_i + F_p − F_A − F_f + F_agitator   (eq 4.8)
//!   J_i dω_i/dt =  τ_i − τ_{i+1} − R_visc Δx ω_i − F_t r_o                     (eq 4.12)
//!
//! Integrated implicit–explicit: the links (springs and dampers) and the fluid's viscous torque
//! by the trapezoidal rule (x' = x + h (v + v')/2, springs at the mean extension, dampers at the
//! new velocity), the rest (weight, mud drag, the stick-slip elements, the bottom load) explicit
//! at the start of the sub-step: one tridiagonal solve per sub-step and direction for the new
//! velocities, factored once, linear in the segment count. The Appx C material damping on the
//! light kelly would force explicit sub-steps of ~3e-5 s and the 10 m links of a 3 km string
//! ~1.6e-3 s; implicit, only the stick elements limit the step (see
//! [`DrillString::stable_step`]), and accuracy sets it. One force evaluation per sub-step keeps
//! the stick-slip elements' logic simple.

use fmi2::port::{HeldLoads, LoadExpansion};
use fmi2::Shortest;
use serde::{Deserialize, Serialize};

use crate::agitator::{AgitatorConfig, AgitatorState};
use crate::config::{Config, ConfigError, MIN_INTERNAL_STEP};
use crate::friction::{FrictionConfig, FrictionMode};
use crate::ports::{Inputs, Outputs};
use crate::section::Segments;
use crate::steady::Motion;
use crate::tridiagonal::Tridiagonal;
use stick_slip::{friction_force, FrictionState};

/// A value went non-finite: which and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("non-finite {what} at segment {segment} (t = {} s)", Shortest(*time))]
pub struct NonFinite {
    pub what: &'static str,
    pub segment: usize,
    pub time: f64,
}

/// Dynamic state, apart from the fixed segments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct State {
    /// axial displacement of each node from the unstrained string [m]
    x: Vec<f64>,
    v: Vec<f64>,
    /// rotation of each node [rad]
    theta: Vec<f64>,
    omega: Vec<f64>,
    /// stick-slip elements: axial (or the combined one) and tangential
    axial_contact: Vec<FrictionState>,
    tangential_contact: Vec<FrictionState>,
    agitator: AgitatorState,
}

/// The drill string between the quill and the BHA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrillString {
    pub layout: Segments,
    friction: FrictionConfig,
    agitator: AgitatorConfig,
    state: State,
    /// node positions and angles the outputs are measured from
    x_ref: Vec<f64>,
    theta_ref: Vec<f64>,
    pub inputs: Inputs,
    pub outputs: Outputs,
    /// sub-step limit [s]
    max_step: f64,
    /// scratch: link tensions and torques, n + 1 entries
    tension: Vec<f64>,
    torque: Vec<f64>,
    /// scratch: the springs' share of the link tensions and torques, n entries
    spring_tension: Vec<f64>,
    spring_torque: Vec<f64>,
    /// scratch: the two tridiagonal systems of the implicit damping
    axial_system: Tridiagonal,
    torsional_system: Tridiagonal,
    /// the sub-step and spring share q the two systems are factored for (0: none yet) [s]
    factored: (f64, f64),
    /// the master's clock when stepped through the FMU (the bottom load's reference time is
    /// on it), else the time since construction [s]
    time: f64,
    /// the contact's stiffness and damping below the bottom for a unit that publishes no
    /// expansion of its loads, and the expansion the current step follows (None: held)
    bottom_contact: (f64, f64),
    bottom_expansion: Option<LoadExpansion>,
    held_loads: HeldLoads,
}

impl DrillString {
    /// Builds the string unstrained and at rest (see [`DrillString::settle_static`]).
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        config.validate()?;
        let layout = Segments::new(config);
        let n = layout.segments.len();
        if config.agitator.enabled && layout.agitator_segment.is_none() {
            return Err(ConfigError::Field {
                field: "agitator.distance_behind_bit",
                value: config.agitator.distance_behind_bit,
                why: "lies outside the string (in the BHA or above the top)",
            });
        }
        let zeros = vec![0.0; n];
        let stable = Self::stable_step(&layout, &config.friction);
        // A stability limit this short means a parameter far outside the physical; stepping at
        // it would take over an hour per simulated second (stick_damping = 1e12 N.s/m: 6.3e-10 s,
        // 0.45 s of work per 1e-4 s step).
        if stable.is_nan() || stable < MIN_INTERNAL_STEP {
            return Err(ConfigError::TooStiff {
                step: stable,
                floor: MIN_INTERNAL_STEP,
                culprits: Self::stiffness_culprits(&layout, &config.friction),
            });
        }
        let mut s = DrillString {
            layout,
            friction: config.friction,
            agitator: config.agitator.clone(),
            state: State {
                x: zeros.clone(),
                v: zeros.clone(),
                theta: zeros.clone(),
                omega: zeros.clone(),
                axial_contact: vec![FrictionState::default(); n],
                tangential_contact: vec![FrictionState::default(); n],
                agitator: AgitatorState::default(),
            },
            x_ref: zeros.clone(),
            theta_ref: zeros.clone(),
            inputs: Inputs::default(),
            outputs: Outputs {
                tension: zeros.clone(),
                torque: zeros.clone(),
                displacement: zeros.clone(),
                velocity: zeros.clone(),
                speed: zeros.clone(),
                normal_force: zeros.clone(),
                friction_force: zeros.clone(),
                friction_torque: zeros,
                stuck: vec![true; n],
                ..Outputs::default()
            },
            max_step: config.max_internal_step.min(stable),
            tension: vec![0.0; n + 1],
            torque: vec![0.0; n + 1],
            spring_tension: vec![0.0; n],
            spring_torque: vec![0.0; n],
            axial_system: Tridiagonal::new(n),
            torsional_system: Tridiagonal::new(n),
            factored: (0.0, 0.0),
            time: 0.0,
            bottom_contact: (
                config.bottom_contact_stiffness,
                config.bottom_contact_damping,
            ),
            bottom_expansion: None,
            held_loads: HeldLoads::default(),
        };
        s.update_outputs(0.0);
        Ok(s)
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.layout.segments.len()
    }

    pub fn is_empty(&self) -> bool {
        self.layout.segments.is_empty()
    }

    /// Every per-segment vector of the state, the scratch and the outputs [`DrillString::len`]
    /// long (the link tensions and torques one more), and the agitator on one of the segments:
    /// what a string read back from a serialized state must hold before a step indexes it.
    pub fn check_lengths(&self) -> Result<(), String> {
        let n = self.len();
        let (s, o) = (&self.state, &self.outputs);
        fmi2::model::check_lengths(&[
            ("the links", self.layout.links.len(), n),
            ("the axial state", s.x.len(), n),
            ("the axial velocities", s.v.len(), n),
            ("the angles", s.theta.len(), n),
            ("the angular speeds", s.omega.len(), n),
            ("the axial contacts", s.axial_contact.len(), n),
            ("the tangential contacts", s.tangential_contact.len(), n),
            ("the reference positions", self.x_ref.len(), n),
            ("the reference angles", self.theta_ref.len(), n),
            ("the link tensions", self.tension.len(), n + 1),
            ("the link torques", self.torque.len(), n + 1),
            ("the spring tensions", self.spring_tension.len(), n),
            ("the spring torques", self.spring_torque.len(), n),
            ("the tension output", o.tension.len(), n),
            ("the torque output", o.torque.len(), n),
            ("the displacement output", o.displacement.len(), n),
            ("the velocity output", o.velocity.len(), n),
            ("the speed output", o.speed.len(), n),
            ("the normal force output", o.normal_force.len(), n),
            ("the friction force output", o.friction_force.len(), n),
            ("the friction torque output", o.friction_torque.len(), n),
            ("the stuck output", o.stuck.len(), n),
        ])?;
        if !(self.axial_system.has_length(n) && self.torsional_system.has_length(n)) {
            return Err(format!(
                "the damping systems are not sized for {n} segments"
            ));
        }
        match self.layout.agitator_segment {
            Some(i) if i >= n => Err(format!(
                "the agitator is on segment {}, of {n}",
                i.saturating_add(1)
            )),
            _ => Ok(()),
        }
    }

    /// Time since construction, or the master's clock once [`DrillString::set_time`] set it [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The last step followed the load below by its expansion (a bit–rock unit under the
    /// string), not held.
    pub fn follows_bottom_load(&self) -> bool {
        self.bottom_expansion.is_some()
    }

    /// Puts the string on the master's clock (the communication point a step starts at).
    pub fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// The internal sub-step limit in use [s].
    pub fn internal_step(&self) -> f64 {
        self.max_step
    }

    /// Largest stable step [s] with a 0.8 margin. The links (springs and dampers) and the
    /// fluid's viscous torque are implicit (trapezoidal rule, [`DrillString::factor`]) and do
    /// not limit it; what remains is the explicit stick element, spring K and damper C, stable
    /// for h²ω² + 2hγ < 4 with ω² = K/M and γ = C/M per node, axially and torsionally (the
    /// tangential stick spring seen at r_o), so h = (√(γ² + 4ω²) − γ)/ω². Where no segment
    /// has friction the step is `max_internal_step`'s alone.
    pub fn stable_step(layout: &Segments, friction: &FrictionConfig) -> f64 {
        let mut h = f64::INFINITY;
        let limit = |w2: f64, g: f64| {
            if w2 > 0.0 {
                ((g * g + 4.0 * w2).sqrt() - g) / w2
            } else if g > 0.0 {
                2.0 / g
            } else {
                f64::INFINITY
            }
        };
        for s in layout.segments.iter().filter(|s| s.friction) {
            let (kst, cst) = (friction.stick_stiffness, friction.stick_damping);
            h = h.min(limit(kst / s.mass, cst / s.mass));
            let r2 = s.outer_radius * s.outer_radius;
            h = h.min(limit(kst * r2 / s.inertia, cst * r2 / s.inertia));
        }
        0.8 * h
    }

    /// What makes [`DrillString::stable_step`] short: each stick element term alone, with the
    /// step it allows; those below
    /// [`MIN_INTERNAL_STEP`] are named (or all of them, shortest first, when only their
    /// combination is below it).
    fn stiffness_culprits(layout: &Segments, friction: &FrictionConfig) -> String {
        let with = |stiffness: f64, damping: f64| {
            let only = FrictionConfig {
                stick_stiffness: stiffness,
                stick_damping: damping,
                ..*friction
            };
            Self::stable_step(layout, &only)
        };
        let mut terms = [
            (
                format!("stick_damping = {} N.s/m", Shortest(friction.stick_damping)),
                with(0.0, friction.stick_damping),
            ),
            (
                format!(
                    "stick_stiffness = {} N/m",
                    Shortest(friction.stick_stiffness)
                ),
                with(friction.stick_stiffness, 0.0),
            ),
        ];
        terms.sort_by(|a, b| a.1.total_cmp(&b.1));
        let describe = |(what, h): &(String, f64)| format!("{what} (alone: {} s)", Shortest(*h));
        let named: Vec<String> = terms
            .iter()
            .filter(|(_, h)| *h < MIN_INTERNAL_STEP)
            .map(describe)
            .collect();
        if named.is_empty() {
            let all: Vec<String> = terms.iter().map(describe).collect();
            format!("only together: {}", all.join(", "))
        } else {
            named.join(", ")
        }
    }

    /// Puts every node where the string hangs at rest under gravity, the flow `mud_flow_rate`
    /// and the bottom load of `inputs` (frictionless balance: at rest the stuck contacts carry
    /// nothing), with the quill at `inputs.top_position`/`top_angle`. Positions and angles are
    /// measured from here on.
    pub fn settle_static(&mut self) {
        let n = self.len();
        // the steady balance with no motion: T_i = T_{i+1} + W cos θ̄ + F_p − F_A, the torque
        // passed up unchanged (no contact slides)
        let friction = self.friction;
        self.layout.steady_balance(
            &|_| friction,
            Motion::at_rest(self.inputs.mud_flow_rate),
            (self.inputs.bottom_force, self.inputs.bottom_torque),
            &mut self.tension,
            &mut self.torque,
        );
        let st = &mut self.state;
        let (mut x, mut th) = (self.inputs.top_position, self.inputs.top_angle);
        for i in 0..n {
            let l = &self.layout.links[i];
            x += self.tension[i] / l.axial_stiffness;
            th -= self.torque[i] / l.torsional_stiffness;
            st.x[i] = x;
            st.theta[i] = th;
            st.v[i] = self.inputs.top_velocity;
            st.omega[i] = self.inputs.top_speed;
            st.axial_contact[i] = FrictionState::default();
            st.tangential_contact[i] = FrictionState::default();
        }
        self.x_ref.copy_from_slice(&st.x);
        self.theta_ref.copy_from_slice(&st.theta);
        self.update_outputs(0.0);
    }

    /// Advances `h` seconds with the inputs held, the quill position and angle extrapolated
    /// from its velocity and speed (and left advanced in `inputs`, so an input that is not set
    /// again goes on moving); leaves the outputs at the end of the step.
    pub fn step(&mut self, h: f64) -> Result<(), NonFinite> {
        if h <= 0.0 {
            self.update_outputs(0.0);
            return Ok(());
        }
        let substeps = (h / self.max_step).ceil().max(1.0);
        let dt = h / substeps;
        let n = self.len();
        let inp = &self.inputs;
        self.bottom_expansion = if inp.bottom_linearisation.is_active() {
            Some(inp.bottom_linearisation)
        } else {
            self.held_loads.start_step(
                self.bottom_contact,
                (inp.bottom_force, inp.bottom_torque),
                self.time,
                (
                    self.state.x[n - 1] - self.x_ref[n - 1],
                    self.state.v[n - 1],
                    self.state.omega[n - 1],
                ),
            )
        };
        for k in 0..substeps as usize {
            self.substep(k as f64 * dt, dt);
        }
        self.time += h;
        // the quill goes on at its velocity until its inputs are set again (docs/PORTS.md §4.1)
        self.inputs.top_position += self.inputs.top_velocity * h;
        self.inputs.top_angle += self.inputs.top_speed * h;
        self.update_outputs(0.0);
        self.check_finite()
    }

    /// Link tensions and torques now, with the quill `age` seconds past the inputs; and the
    /// springs' share for a sub-step of `dt` (0: now), the spring at the trapezoidal rule's
    /// start-velocity part k·(e + dt/4·ė) (see [`DrillString::factor`]).
    fn link_forces(&mut self, age: f64, dt: f64) {
        let n = self.len();
        let q = 0.25 * dt;
        let inp = &self.inputs;
        let st = &self.state;
        let (xq, vq) = (inp.top_position + inp.top_velocity * age, inp.top_velocity);
        let (tq, wq) = (inp.top_angle + inp.top_speed * age, inp.top_speed);
        for j in 0..n {
            let l = &self.layout.links[j];
            let (xa, va, ta, wa) = if j == 0 {
                (xq, vq, tq, wq)
            } else {
                (st.x[j - 1], st.v[j - 1], st.theta[j - 1], st.omega[j - 1])
            };
            let (stretch, rate) = (st.x[j] - xa, st.v[j] - va);
            let (twist, spin) = (ta - st.theta[j], wa - st.omega[j]);
            self.spring_tension[j] = l.axial_stiffness * (stretch + q * rate);
            self.spring_torque[j] = l.torsional_stiffness * (twist + q * spin);
            self.tension[j] = l.axial_stiffness * stretch + l.axial_damping * rate;
            self.torque[j] = l.torsional_stiffness * twist + l.torsional_damping * spin;
        }
        self.tension[n] = -inp.bottom_force;
        self.torque[n] = inp.bottom_torque;
    }

    /// The implicit part's matrices for sub-step `dt`, eliminated once: they hold the masses,
    /// the link dampers and springs and the fluid's viscous torque, none of which changes in a
    /// run. The links are integrated by the trapezoidal rule (x' = x + dt (v + v')/2, the
    /// spring at the mean extension, the damper at v'): for a link of stiffness k and damping
    /// c the velocity system holds c + dt k/4 where the dampers alone held c, and the explicit
    /// side the spring at k (e + dt ė/4) ([`DrillString::link_forces`]). Unconditionally
    /// stable and without numerical damping for the linear links, so the links do not limit
    /// the sub-step; the explicit stick-slip elements do ([`DrillString::stable_step`]).
    fn factor(&mut self, dt: f64, q: f64) {
        let n = self.len();
        for (i, s) in self.layout.segments.iter().enumerate() {
            let (up, down) = (
                &self.layout.links[i],
                self.layout.links.get(i + 1).filter(|_| i + 1 < n),
            );
            let (ca, ct) = up.implicit(q);
            let (cb, cbt) = down.map_or((0.0, 0.0), |l| l.implicit(q));
            let (ax, tq) = (&mut self.axial_system, &mut self.torsional_system);
            ax.lower[i] = -dt * ca;
            ax.diag[i] = s.mass + dt * (ca + cb);
            ax.upper[i] = -dt * cb;
            tq.lower[i] = -dt * ct;
            tq.diag[i] = s.inertia + dt * (ct + cbt + s.hydraulics.rotational_damping);
            tq.upper[i] = -dt * cbt;
        }
        self.axial_system.factor();
        self.torsional_system.factor();
        self.factored = (dt, q);
    }

    fn substep(&mut self, age: f64, dt: f64) {
        self.substep_with(age, dt, 0.25 * dt);
    }

    /// A sub-step with the springs' implicit share q (dt/4: the trapezoidal rule; 0: springs
    /// explicit, dampers implicit, what [`DrillString::accelerations`] measures with).
    fn substep_with(&mut self, age: f64, dt: f64, share: f64) {
        if (dt, share) != self.factored {
            self.factor(dt, share);
        }
        self.link_forces(age, 4.0 * share);
        let q = self.inputs.mud_flow_rate;
        let agitator_force = self.state.agitator.force(&self.agitator);
        let (axial_law, rotating_law, combined_law) = (
            self.friction.element(self.friction.axial),
            self.friction.element(self.friction.rotating),
            self.friction.element(self.friction.combined),
        );
        let combined = self.friction.mode == FrictionMode::Combined;
        let st = &mut self.state;
        for (i, s) in self.layout.segments.iter().enumerate() {
            let (v, w) = (st.v[i], st.omega[i]);
            let (ff, ft) = if s.friction {
                let normal = s
                    .contact
                    .normal_force(0.5 * (self.tension[i] + self.tension[i + 1]));
                let tangential = w * s.outer_radius;
                // The element gives the force on the segment; (ff, ft) oppose the motion.
                if combined {
                    let f = friction_force(
                        &combined_law,
                        &mut st.axial_contact[i],
                        normal,
                        [v, tangential],
                        2,
                        dt,
                    );
                    (-f[0], -f[1])
                } else {
                    let fa = friction_force(
                        &axial_law,
                        &mut st.axial_contact[i],
                        normal,
                        [v, 0.0],
                        1,
                        dt,
                    );
                    let fr = friction_force(
                        &rotating_law,
                        &mut st.tangential_contact[i],
                        normal,
                        [tangential, 0.0],
                        1,
                        dt,
                    );
                    (-fa[0], -fr[0])
                }
            } else {
                (0.0, 0.0)
            };
            // everything but the link dampers, which are implicit below
            let n = self.spring_tension.len();
            let below = if i + 1 < n {
                self.spring_tension[i + 1]
            } else {
                self.tension[n]
            };
            let mut force =
                -self.spring_tension[i] + below + s.axial_weight + s.hydraulics.axial_force(q, v)
                    - ff;
            if s.agitator {
                force += agitator_force;
            }
            let below = if i + 1 < n {
                self.spring_torque[i + 1]
            } else {
                self.torque[n]
            };
            let moment = self.spring_torque[i] - below - ft * s.outer_radius;
            // (M + h Σc) v' − h c v'_above − h c v'_below = M v + h F  (and likewise in torsion,
            // with the fluid's viscous torque on the diagonal): the matrices are the sub-step's,
            // factored once (`factor`); here only the right-hand sides
            self.axial_system.rhs[i] = s.mass * v + dt * force;
            self.torsional_system.rhs[i] = s.inertia * w + dt * moment;
            // what the outputs report: the force the element carried over this sub-step
            self.outputs.friction_force[i] = ff;
            self.outputs.friction_torque[i] = ft * s.outer_radius;
        }
        // the quill's side of the top link is known
        if let Some(top) = self.layout.links.first() {
            let (ca, ct) = top.implicit(share);
            self.axial_system.rhs[0] += dt * ca * self.inputs.top_velocity;
            self.torsional_system.rhs[0] += dt * ct * self.inputs.top_speed;
        }
        // trapezoidal positions: half the step at the old velocities, half at the new
        let half = 0.5 * dt;
        for i in 0..st.x.len() {
            st.x[i] += half * st.v[i];
            st.theta[i] += half * st.omega[i];
        }
        match self.bottom_expansion {
            None => {
                self.axial_system.solve(&mut st.v);
                self.torsional_system.solve(&mut st.omega);
            }
            Some(e) => {
                let held = (self.inputs.bottom_force, self.inputs.bottom_torque);
                let last = st.x.len() - 1;
                // the positions are half a step on already
                let x_start = st.x[last] - self.x_ref[last] - half * st.v[last];
                Self::solve_with_bottom_load(
                    (&mut self.axial_system, &mut self.torsional_system),
                    (&mut st.v, &mut st.omega),
                    &e,
                    held,
                    x_start,
                    (dt, self.time + age + dt),
                );
            }
        }
        for i in 0..st.x.len() {
            st.x[i] += half * st.v[i];
            st.theta[i] += half * st.omega[i];
        }
        st.agitator.advance(&self.agitator, q, dt);
    }

    /// The sub-step's velocity solves with the bottom load followed implicitly
    /// ([`LoadExpansion`]) at the end of the sub-step: F(v') = a + b v' with b = F_v + F_x dt
    /// (backward Euler for the contact's position: the trapezoidal rule, undamped at ω dt > 1,
    /// let the stiff contact ring), T(ω') = c + T_ω ω'; the right-hand sides hold the held loads,
    /// which are swapped for these, and the matrices take b and T_ω on their last diagonal
    /// (Sherman–Morrison, no new factoring). Where F would pull (the bit leaves the rock) both
    /// loads are 0 instead.
    fn solve_with_bottom_load(
        (axial, torsional): (&mut Tridiagonal, &mut Tridiagonal),
        (v, omega): (&mut [f64], &mut [f64]),
        e: &LoadExpansion,
        (held_force, held_torque): (f64, f64),
        x_start: f64,
        (dt, t_end): (f64, f64),
    ) {
        let last = v.len() - 1;
        let b = e.force_d_velocity + dt * e.force_d_position;
        let a = held_force + e.force_d_position * (x_start - e.reference_position)
            - e.force_d_velocity * e.reference_velocity
            + e.force_d_time * (t_end - e.reference_time);
        // the node's load from below is −F (compression pushes it uphole)
        axial.rhs[last] += dt * (held_force - a);
        axial.solve(v);
        let (z, delta) = (axial.last_column(), dt * b);
        let scale = delta * v[last] / (1.0 + delta * z[last]);
        let force = a + b * (v[last] - scale * z[last]);
        if force > 0.0 {
            v.iter_mut().zip(z).for_each(|(v, z)| *v -= scale * z);
        } else {
            v.iter_mut().zip(z).for_each(|(v, z)| *v += dt * a * z);
        }
        if force > 0.0 {
            // Only a resisting slope is followed: a bit's torque falls with speed where its
            // depth of cut grows as it slows (T_ω to −1.6e4 N·m·s/rad at 0.1 rad/s in the
            // vertical case), and the expansion taken implicitly there would make the last
            // segment's J + dt T_ω negative and throw it to −4700 rad/s; held, that part of
            // the slope acts one step late, as it did without the expansion.
            let slope = e.torque_d_speed.max(0.0);
            let c =
                held_torque + e.torque_d_force * (force - held_force) - slope * e.reference_speed;
            torsional.rhs[last] += dt * (held_torque - c);
            torsional.solve(omega);
            let (z, delta) = (torsional.last_column(), dt * slope);
            let mut scale = delta * omega[last] / (1.0 + delta * z[last]);
            let turning = e.reference_speed;
            if turning * (omega[last] - scale * z[last]) < 0.0 {
                // The speed would pass through 0 inside the step, where a bit's torque jumps
                // (it cuts turning forward only) and the expansion about the other sign does
                // not hold: taken past it, the bit chattered ±0.3 rad/s from step to step
                // where it should creep at 0.002 rad/s, and the string never wound up to the
                // stick-slip cycle's peak. It slows to half its speed instead, and the next
                // step starts from the expansion there, nearer standstill.
                scale = (omega[last] - 0.5 * turning) / z[last];
            }
            omega.iter_mut().zip(z).for_each(|(w, z)| *w -= scale * z);
        } else {
            torsional.rhs[last] += dt * held_torque;
            torsional.solve(omega);
        }
    }

    /// Recomputes the outputs from the state, with the quill `age` seconds past the inputs.
    pub fn update_outputs(&mut self, age: f64) {
        self.link_forces(age, 0.0);
        let n = self.len();
        let st = &self.state;
        let o = &mut self.outputs;
        let combined = self.friction.mode == FrictionMode::Combined;
        // one pass of slices cut to n, so the loop runs without bounds checks
        let (tension, torque) = (&self.tension[..=n], &self.torque[..=n]);
        let (x, x_ref) = (&st.x[..n], &self.x_ref[..n]);
        let (axial, tangential) = (&st.axial_contact[..n], &st.tangential_contact[..n]);
        let (o_tension, o_torque) = (&mut o.tension[..n], &mut o.torque[..n]);
        let (o_normal, o_stuck) = (&mut o.normal_force[..n], &mut o.stuck[..n]);
        let o_displacement = &mut o.displacement[..n];
        for (i, s) in self.layout.segments[..n].iter().enumerate() {
            let t = 0.5 * (tension[i] + tension[i + 1]);
            o_tension[i] = t;
            o_torque[i] = 0.5 * (torque[i] + torque[i + 1]);
            o_displacement[i] = x[i] - x_ref[i];
            o_normal[i] = if s.friction {
                s.contact.normal_force(t)
            } else {
                0.0
            };
            // friction_force and friction_torque are the last sub-step's (set there): computing
            // the elements' force again here, at the end state, cost as much as the sub-step's
            o_stuck[i] = s.friction && !axial[i].sliding && (combined || !tangential[i].sliding);
        }
        o.velocity.copy_from_slice(&st.v);
        o.speed.copy_from_slice(&st.omega);
        o.top_force = -self.tension[0];
        o.top_torque = self.torque[0];
        o.hook_load = self.tension[0];
        o.surface_torque = self.torque[0];
        o.bottom_position = st.x[n - 1] - self.x_ref[n - 1];
        o.bottom_velocity = st.v[n - 1];
        o.bottom_angle = st.theta[n - 1] - self.theta_ref[n - 1];
        o.bottom_speed = st.omega[n - 1];
        o.bottom_motion_time = self.time;
        o.agitator_force = if self.layout.agitator_segment.is_some() {
            st.agitator.force(&self.agitator)
        } else {
            0.0
        };
    }

    fn check_finite(&self) -> Result<(), NonFinite> {
        let st = &self.state;
        for i in 0..self.len() {
            for (what, value) in [
                ("axial displacement", st.x[i]),
                ("axial velocity", st.v[i]),
                ("angle", st.theta[i]),
                ("angular speed", st.omega[i]),
            ] {
                if !value.is_finite() {
                    return Err(NonFinite {
                        what,
                        segment: i,
                        time: self.time,
                    });
                }
            }
        }
        Ok(())
    }

    /// Axial and torsional accelerations for the current state and inputs, without touching
    /// the friction elements' state (for linearization and tests).
    pub fn accelerations(&mut self, axial: &mut [f64], angular: &mut [f64]) {
        let saved = (
            self.state.axial_contact.clone(),
            self.state.tangential_contact.clone(),
            self.state.agitator,
            self.outputs.friction_force.clone(),
            self.outputs.friction_torque.clone(),
        );
        let (x, v, th, w) = (
            self.state.x.clone(),
            self.state.v.clone(),
            self.state.theta.clone(),
            self.state.omega.clone(),
        );
        // the implicit dampers make a sub-step's velocity change (v' − v)/h the explicit
        // acceleration only as h → 0
        let h = 1e-7;
        self.substep_with(0.0, h, 0.0);
        for i in 0..self.len() {
            axial[i] = (self.state.v[i] - v[i]) / h;
            angular[i] = (self.state.omega[i] - w[i]) / h;
        }
        self.state.x = x;
        self.state.v = v;
        self.state.theta = th;
        self.state.omega = w;
        self.state.axial_contact = saved.0;
        self.state.tangential_contact = saved.1;
        self.state.agitator = saved.2;
        self.outputs.friction_force = saved.3;
        self.outputs.friction_torque = saved.4;
    }

    /// Sets node displacements and angles relative to the reference (for linearization).
    pub fn perturb(&mut self, segment: usize, dx: f64, dtheta: f64) {
        self.state.x[segment] += dx;
        self.state.theta[segment] += dtheta;
    }
}
