//! Mock units for the master's tests: two masses joined by a spring across one port pair, as
//! `fmi2::Model`s stepped through [`InProcess`] (the master's in-process slave), and a clock
//! that logs the steps it is asked for. No unit crate: the closed form of the pair is here.
//!
//! The upper unit is a free mass m₁ at the upper end of the bit port (`bit_position`,
//! `bit_velocity` out, `bit_force` in, +x down; it does not turn); the lower one a mass m₂ with
//! a spring k from it to the upper mass (`bit_position` in, `bit_force` = k (x₂ − x₁) out: the
//! port variables of docs/PORTS.md's `bitrock` role, so it plays that role). Both declare their
//! port rows from `fmi2::port`, and [`pair`] connects them by the declaration. Each unit integrates its own mass exactly with its input held over the
//! step (the force constant: a parabola; the upper mass's position constant: a harmonic
//! oscillation about it), so every error of a run is the coupling's.

use std::cell::RefCell;
use std::rc::Rc;

use fmi2::{Model, StepError, UnitInfo, Variable};
use serde::{Deserialize, Serialize};

use crate::slave::{InProcess, Slave, VarInfo};
use fmi2::port::{
    self, ANGLE, BHA_BIT, BITROCK_BIT, FORCE, LINEARISATION, POSITION, SPEED, TORQUE, VELOCITY,
};

use crate::system::System;

const INFO: UnitInfo = UnitInfo {
    model_name: "mock",
    model_identifier: "mock",
    description: "a mock unit for the master's tests",
    default_start: 0.0,
    default_stop: 1.0,
    default_step: 1e-3,
};

/// The upper unit: a free mass driven by the spring force.
#[derive(Clone, Serialize, Deserialize)]
pub struct Mass {
    mass: f64,
    position: f64,
    velocity: f64,
    force: f64,
    /// It does not turn: angle and speed stay 0, the torque taken is ignored.
    angle: f64,
    speed: f64,
    torque: f64,
    /// An optional port extension (docs/PORTS.md §6), taken and ignored.
    force_d_position: f64,
}

#[derive(Serialize, Deserialize)]
pub struct MassConfig {
    pub mass: f64,
}

impl Default for MassConfig {
    fn default() -> Self {
        MassConfig { mass: 1.0 }
    }
}

impl Model for Mass {
    type Config = MassConfig;
    const INFO: UnitInfo = INFO;

    fn new(config: &MassConfig) -> Result<Self, String> {
        Ok(Mass {
            mass: config.mass,
            position: 0.0,
            velocity: 0.0,
            force: 0.0,
            angle: 0.0,
            speed: 0.0,
            torque: 0.0,
            force_d_position: 0.0,
        })
    }

    fn variables(_: &MassConfig) -> Vec<Variable<Self>> {
        type M = Mass;
        let bit = BHA_BIT;
        vec![
            Variable::parameter("mass", "kg", "m₁", |m: &mut M| &mut m.mass),
            bit.row(&FORCE, "the spring's pull, +x", |m: &mut M| &mut m.force),
            bit.row(&TORQUE, "ignored", |m: &mut M| &mut m.torque),
            bit.row(&LINEARISATION[0], "optional", |m: &mut M| {
                &mut m.force_d_position
            }),
            bit.row(&POSITION, "x₁", |m: &mut M| &mut m.position),
            bit.row(&VELOCITY, "v₁", |m: &mut M| &mut m.velocity),
            bit.row(&ANGLE, "0", |m: &mut M| &mut m.angle),
            bit.row(&SPEED, "0", |m: &mut M| &mut m.speed),
        ]
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        if self.mass > 0.0 {
            Ok(())
        } else {
            Err(format!("mass = {}: must be positive", self.mass))
        }
    }

    fn internal_step(&self) -> f64 {
        1.0
    }

    fn calculate_outputs(&mut self) {}

    fn do_step(&mut self, _time: f64, h: f64) -> Result<(), StepError> {
        let a = self.force / self.mass;
        self.position += self.velocity * h + 0.5 * a * h * h;
        self.velocity += a * h;
        Ok(())
    }
}

/// The lower unit: a mass on a spring whose other end is the upper mass.
#[derive(Clone, Serialize, Deserialize)]
pub struct Spring {
    mass: f64,
    stiffness: f64,
    /// An Integer parameter (at least 1) with no effect on the motion: for the overrides.
    coils: i32,
    /// A Boolean parameter, tunable: the lower mass held where it is.
    clamped: bool,
    /// An input no connection drives, shown as `push_seen` (for the schedule).
    push: f64,
    /// A step from this time on fails [s].
    fail_at: f64,
    position: f64,
    velocity: f64,
    upper_position: f64,
    /// The rest of the upper mass's motion, taken and ignored.
    upper_velocity: f64,
    upper_angle: f64,
    upper_speed: f64,
    force: f64,
    /// No torque: 0.
    torque: f64,
    force_d_position: f64,
    /// `probe[1]`, recorded (a probe array), and `coil_stretch[1]`, not (another array).
    probe: f64,
    coil_stretch: f64,
}

#[derive(Serialize, Deserialize)]
pub struct SpringConfig {
    pub mass: f64,
    pub stiffness: f64,
    /// x₂ at the start, the upper mass at 0: the spring's initial stretch [m].
    pub position: f64,
    pub fail_at: f64,
}

impl Default for SpringConfig {
    fn default() -> Self {
        SpringConfig {
            mass: 1.0,
            stiffness: 2.0 * std::f64::consts::PI.powi(2),
            position: 0.1,
            fail_at: f64::INFINITY,
        }
    }
}

impl Spring {
    fn stretch(&self) -> f64 {
        self.position - self.upper_position
    }
}

impl Model for Spring {
    type Config = SpringConfig;
    const INFO: UnitInfo = INFO;

    fn new(c: &SpringConfig) -> Result<Self, String> {
        Ok(Spring {
            mass: c.mass,
            stiffness: c.stiffness,
            coils: 1,
            clamped: false,
            push: 0.0,
            fail_at: c.fail_at,
            position: c.position,
            velocity: 0.0,
            upper_position: 0.0,
            upper_velocity: 0.0,
            upper_angle: 0.0,
            upper_speed: 0.0,
            force: 0.0,
            torque: 0.0,
            force_d_position: 0.0,
            probe: 0.0,
            coil_stretch: 0.0,
        })
    }

    fn variables(_: &SpringConfig) -> Vec<Variable<Self>> {
        vec![
            Variable::parameter("mass", "kg", "m₂", |s: &mut Spring| &mut s.mass),
            Variable::parameter("stiffness", "N/m", "k", |s: &mut Spring| &mut s.stiffness),
            Variable::integer_parameter("coils", "coils", 0, 1000, |s: &mut Spring| &mut s.coils),
            Variable::boolean_parameter("clamped", "the lower mass held", |s: &mut Spring| {
                &mut s.clamped
            })
            .tunable(),
            BITROCK_BIT.row(&POSITION, "x₁", |s: &mut Spring| &mut s.upper_position),
            BITROCK_BIT.row(&VELOCITY, "v₁", |s: &mut Spring| &mut s.upper_velocity),
            BITROCK_BIT.row(&ANGLE, "ignored", |s: &mut Spring| &mut s.upper_angle),
            BITROCK_BIT.row(&SPEED, "ignored", |s: &mut Spring| &mut s.upper_speed),
            BITROCK_BIT.row(
                &FORCE,
                "k (x₂ − x₁), on the upper mass",
                |s: &mut Spring| &mut s.force,
            ),
            BITROCK_BIT.row(&TORQUE, "0", |s: &mut Spring| &mut s.torque),
            BITROCK_BIT.row(&LINEARISATION[0], "optional", |s: &mut Spring| {
                &mut s.force_d_position
            }),
            Variable::output("position", "m", "x₂", |s: &mut Spring| &mut s.position),
            Variable::output("velocity", "m/s", "v₂", |s: &mut Spring| &mut s.velocity),
            Variable::output("probe[1]", "m", "x₂ − x₁", |s: &mut Spring| {
                &mut s.probe
            }),
            Variable::output("coil_stretch[1]", "m", "per coil", |s: &mut Spring| {
                &mut s.coil_stretch
            }),
            Variable::input(
                "push",
                "N",
                "unconnected, shown as push_seen",
                |s: &mut Spring| &mut s.push,
            ),
            Variable::output(
                "push_seen",
                "N",
                "push at the last step",
                |s: &mut Spring| &mut s.push,
            ),
        ]
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        if self.coils < 1 {
            return Err(format!(
                "coils = {}: a spring has a coil at least",
                self.coils
            ));
        }
        self.calculate_outputs();
        Ok(())
    }

    fn internal_step(&self) -> f64 {
        1.0
    }

    fn calculate_outputs(&mut self) {
        let y = self.stretch();
        self.force = self.stiffness * y;
        self.force_d_position = -self.stiffness;
        self.probe = y;
        self.coil_stretch = y / f64::from(self.coils);
    }

    fn do_step(&mut self, time: f64, h: f64) -> Result<(), StepError> {
        if time >= self.fail_at {
            return Err(StepError::Error(format!(
                "stretched past its limit at {time}"
            )));
        }
        if !self.clamped {
            // x₁ held: y'' = −(k/m₂) y, exactly.
            let w = (self.stiffness / self.mass).sqrt();
            let (y, v) = (self.stretch(), self.velocity);
            let (sin, cos) = (w * h).sin_cos();
            self.position = self.upper_position + y * cos + v / w * sin;
            self.velocity = -y * w * sin + v * cos;
        }
        self.calculate_outputs();
        Ok(())
    }
}

/// The pair's closed form from rest at x₁ = 0, x₂ = d: the centre of mass stays, the stretch
/// oscillates as d cos ωt with ω² = k (1/m₁ + 1/m₂). (x₁, x₂) at `t`.
pub fn exact(m1: f64, c: &SpringConfig, t: f64) -> (f64, f64) {
    let (m2, k, d) = (c.mass, c.stiffness, c.position);
    let total = m1 + m2;
    let w = (k * (1.0 / m1 + 1.0 / m2)).sqrt();
    let centre = m2 * d / total;
    let y = d * (w * t).cos();
    (centre - m2 / total * y, centre + m1 / total * y)
}

/// The pair, `mass` (m₁ = 1 kg) above `spring`, connected by the declaration (the mass at
/// the BHA's place, the spring at the bit–rock unit's): the bit port both ways, the optional
/// `bit_force_d_position` too.
pub fn pair(spring: &SpringConfig) -> System {
    pair_of(&MassConfig::default(), spring)
}

/// The pair with an upper mass of `mass`.
pub fn pair_of(mass: &MassConfig, spring: &SpringConfig) -> System {
    let upper = InProcess::<Mass>::new("mass", mass).expect("mass");
    let lower = InProcess::<Spring>::new("spring", spring).expect("spring");
    crate::system::connect(
        vec![Box::new(upper), Box::new(lower)],
        &[Some(port::BHA), Some(port::BITROCK)],
    )
    .expect("the pair connects")
}

/// The steps a [`Clock`] was asked to take: (time, step), in order.
pub type StepLog = Rc<RefCell<Vec<(f64, f64)>>>;

/// A unit with no variables that logs every `(time, step)` it is asked to take.
pub struct Clock {
    pub steps: StepLog,
}

impl Slave for Clock {
    fn name(&self) -> &str {
        "clock"
    }
    fn variables(&self) -> &[VarInfo] {
        &[]
    }
    fn enter_initialization(&mut self, _start: f64, _stop: f64) -> Result<(), crate::Error> {
        Ok(())
    }
    fn exit_initialization(&mut self) -> Result<(), crate::Error> {
        Ok(())
    }
    fn set_real(&mut self, _vrs: &[u32], _values: &[f64]) -> Result<(), crate::Error> {
        Ok(())
    }
    fn get_real(&mut self, _vrs: &[u32], _values: &mut [f64]) -> Result<(), crate::Error> {
        Ok(())
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), crate::Error> {
        self.steps.borrow_mut().push((time, step));
        Ok(())
    }
}

/// The pair and a clock beside it; the clock's log.
pub fn pair_and_clock(spring: &SpringConfig) -> (System, StepLog) {
    let mut system = pair(spring);
    let steps = Rc::new(RefCell::new(Vec::new()));
    system.slaves.push(Box::new(Clock {
        steps: steps.clone(),
    }));
    (system, steps)
}

/// Options for a run of `stop` s at `step`, recorded every `record` s, as `scheme`.
pub fn options(step: f64, stop: f64, record: f64, scheme: crate::Scheme) -> crate::Options {
    crate::Options {
        start: 0.0,
        stop,
        step,
        record_interval: record,
        progress: false,
        overrides: Vec::new(),
        schedule: Vec::new(),
        scheme,
        ports_only: false,
        recording: crate::Recording::default(),
    }
}
