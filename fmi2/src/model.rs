//! What a unit implements to become an FMU: the [`Model`] trait and its variable table.
//!
//! The table is the single source of truth: the value references, `modelDescription.xml`, the
//! start values (read back from a freshly built model) and the get/set glue all come from it.

use serde::{de::DeserializeOwned, Serialize};

use crate::enumeration::EnumValue;

pub use model_description::{Causality, Variability};

/// Static facts about a unit, used for `modelDescription.xml` and the FMU file name.
#[derive(Debug, Clone, Copy)]
pub struct UnitInfo {
    /// `modelName` in the description.
    pub model_name: &'static str,
    /// `modelIdentifier`: the binary's file name and the `.fmu`'s name.
    pub model_identifier: &'static str,
    /// One sentence on what the unit is.
    pub description: &'static str,
    /// `DefaultExperiment`: start, stop and communication step [s].
    pub default_start: f64,
    pub default_stop: f64,
    pub default_step: f64,
}

/// Most internal steps one `fmi2DoStep` may cost. The guard refuses a longer call with
/// `fmi2Discard` before the model steps, so an importer asking for one huge step gets an answer
/// instead of a hang: 1e7 internal steps are 1000 s of simulated time at a 1e-4 s internal
/// step, a long but finite call for the slowest unit (its cost per step: README "Benchmarks").
pub const MAX_INTERNAL_STEPS_PER_CALL: f64 = 1e7;

/// The shortest internal step a unit may need [s], checked when `fmi2ExitInitializationMode`
/// has fixed the parameters. A stability limit below it means parameters far outside the
/// physical (a damper thousands of times critical, a contact spring of 1e15 N/m), and the unit
/// would be unusable: a 1e-4 s communication step would cost more than 100 internal steps, and
/// the BHA's 0.5 s of settling at initialization more than 5e5. Every unit's default internal
/// step is far above it. Units check it themselves where they can name the parameters
/// responsible; the fmi2 layer checks it for all of them (`tests/stiffness_floor.rs`).
pub const MIN_INTERNAL_STEP: f64 = 1e-6;

/// A variable outside the range a real rig can reach after a step that otherwise succeeded
/// (finite but absurd: a block at -1.4e6 m/s from a quill force of 1e9 N). The step's result
/// stands, and the importer gets fmi2Warning with the variable named.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Implausible {
    pub variable: &'static str,
    pub unit: &'static str,
    pub value: f64,
    pub min: f64,
    pub max: f64,
}

/// One row of a unit's table of plausible ranges: a variable, the range a real rig can reach
/// (the unit documents why) and how to read it from the model.
pub struct Plausible<M> {
    pub variable: &'static str,
    pub unit: &'static str,
    pub min: f64,
    pub max: f64,
    pub value: fn(&M) -> f64,
}

impl<M> Plausible<M> {
    /// The first variable of `table` outside its range (comparisons only: the step's hot path).
    pub fn first_outside(table: &[Plausible<M>], model: &M) -> Option<Implausible> {
        table.iter().find_map(|p| {
            let value = (p.value)(model);
            (!(p.min..=p.max).contains(&value)).then_some(Implausible {
                variable: p.variable,
                unit: p.unit,
                value,
                min: p.min,
                max: p.max,
            })
        })
    }
}

/// Why a step could not be completed. The wrapper logs the message and returns
/// `fmi2Discard` or `fmi2Error`.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step was not taken (state unchanged); a smaller step may succeed.
    Discard(String),
    /// The instance is unusable until reset or restored from a saved state.
    Error(String),
}

/// A unit's physics seen from FMI. Physics crates implement this in one small adapter file.
///
/// The whole model value (parameters, inputs, state, outputs) is what `fmi2GetFMUstate` saves
/// (a clone) and what `fmi2SerializeFMUstate` writes (serde), so it must hold no pointers into
/// itself and nothing that is not plain data.
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// What the exporter writes into `resources/<modelIdentifier>.json` from the scenario
    /// (section sizes, parameter values); the FMU refuses to instantiate without that file, and
    /// the GUID covers its bytes. `Default` gives the thesis's default case (tests, scenarios).
    type Config: Serialize + DeserializeOwned + Default;

    const INFO: UnitInfo;

    /// Build the model at its start values. Refuse an impossible configuration with a message
    /// that names the field and the value.
    fn new(config: &Self::Config) -> Result<Self, String>;

    /// The variable table. Called once per instance (and by the exporter).
    fn variables(config: &Self::Config) -> Vec<Variable<Self>>;

    /// Leaving initialization mode: parameters are now fixed. Check them together (e.g. OD > ID)
    /// and compute the initial state and outputs.
    fn exit_initialization(&mut self) -> Result<(), String>;

    /// The experiment's start time (`fmi2SetupExperiment`), for a unit whose outputs carry a
    /// time (e.g. the reference time of an interface linearisation). Most units do not need it.
    fn set_start_time(&mut self, _start: f64) {}

    /// The longest internal step [s] `do_step` takes now: a call of `do_step(t, h)` costs
    /// `ceil(h / internal_step)` internal steps. The guard refuses a communication step that
    /// would cost more than [`MAX_INTERNAL_STEPS_PER_CALL`]; a non-positive or NaN answer
    /// refuses every step.
    fn internal_step(&self) -> f64;

    /// Recompute the outputs from the state and the current inputs. The wrapper calls this
    /// before outputs are read whenever inputs or parameters changed since the last call.
    fn calculate_outputs(&mut self);

    /// Advance from `time` by `step` seconds with the inputs held (or extrapolated from the
    /// velocity inputs) and leave the outputs at `time + step`. The outputs may be stale on
    /// entry (inputs set since `calculate_outputs`): the step must not read them.
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError>;

    /// After a successful step: a variable that left the range a real rig can reach, if any
    /// (see [`Plausible`]). The default checks nothing.
    fn implausible(&self) -> Option<Implausible> {
        None
    }

    /// A model read back by `fmi2DeSerializeFMUstate`: whether it fits the configuration
    /// `configured` (this instance's model as [`Model::new`] built it) was made from — every
    /// count the variable table was built for, every length and index the step follows —
    /// naming what differs ("the state holds 45 segments, this configuration 30"). The state's
    /// header names the FMU it came from, but only as the importer's word: a state of the same
    /// unit exported for another scenario, under this FMU's header, stepped and then panicked
    /// reading a per-segment output. The default accepts (a unit whose state has no vectors).
    fn check_restored(&self, _configured: &Self) -> Result<(), String> {
        Ok(())
    }

    /// After a successful step: why the coupling with a neighbour does not hold at this
    /// communication step (what the unit saw, and what to do), once; the wrapper logs it as
    /// fmi2Warning. The default sees nothing.
    fn coupling_warning(&mut self) -> Option<String> {
        None
    }
}

/// For [`Model::check_restored`]: the first of `lengths` (what, its length, the length the
/// configuration gives it) that differs, as "`what` has 44 entries, 45 expected".
pub fn check_lengths(lengths: &[(&str, usize, usize)]) -> Result<(), String> {
    match lengths.iter().find(|(_, len, expected)| len != expected) {
        Some((what, len, expected)) => {
            Err(format!("{what} has {len} entries, {expected} expected"))
        }
        None => Ok(()),
    }
}

/// Access to one value inside the model. Every variable, output or not, is a field of the model
/// so one accessor serves both get and set.
pub type Accessor<M, T> = Box<dyn for<'a> Fn(&'a mut M) -> &'a mut T + Send + Sync>;

/// Access to an enumeration-valued field of the model (a Rust enum, seen through
/// [`EnumValue`]): its value, its type and the set that refuses a value no item has.
pub type EnumAccessor<M> =
    Box<dyn for<'a> Fn(&'a mut M) -> &'a mut (dyn EnumValue + 'a) + Send + Sync>;

/// The typed part of a variable.
pub enum Value<M> {
    Real {
        unit: &'static str,
        min: Option<f64>,
        max: Option<f64>,
        access: Accessor<M, f64>,
    },
    Integer {
        min: Option<i32>,
        max: Option<i32>,
        access: Accessor<M, i32>,
    },
    Boolean {
        access: Accessor<M, bool>,
    },
    /// An FMI 2.0 enumeration, read and set by item value through fmi2GetInteger and
    /// fmi2SetInteger.
    Enumeration {
        access: EnumAccessor<M>,
    },
}

/// One row of the variable table. Its value reference is its index in the table.
pub struct Variable<M> {
    pub name: String,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    pub value: Value<M>,
    /// For outputs: the inputs (by name) this output depends on directly within a step
    /// (feedthrough). Empty: it depends only on the state.
    pub depends_on: Vec<String>,
}

impl<M> Variable<M> {
    fn new(
        name: impl Into<String>,
        description: impl Into<String>,
        causality: Causality,
        variability: Variability,
        value: Value<M>,
    ) -> Self {
        Variable {
            name: name.into(),
            description: description.into(),
            causality,
            variability,
            value,
            depends_on: Vec::new(),
        }
    }

    fn real(
        name: impl Into<String>,
        unit: &'static str,
        description: impl Into<String>,
        causality: Causality,
        variability: Variability,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut f64 + Send + Sync + 'static,
    ) -> Self {
        let value = Value::Real {
            unit,
            min: None,
            max: None,
            access: Box::new(access),
        };
        Self::new(name, description, causality, variability, value)
    }

    /// A continuous real input [unit]. Its start value is the model's value after `new`.
    pub fn input(
        name: impl Into<String>,
        unit: &'static str,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut f64 + Send + Sync + 'static,
    ) -> Self {
        Self::real(
            name,
            unit,
            description,
            Causality::Input,
            Variability::Continuous,
            access,
        )
    }

    /// A real output, continuous in time.
    pub fn output(
        name: impl Into<String>,
        unit: &'static str,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut f64 + Send + Sync + 'static,
    ) -> Self {
        Self::real(
            name,
            unit,
            description,
            Causality::Output,
            Variability::Continuous,
            access,
        )
    }

    /// A real parameter, fixed after initialization. Add `.tunable()` to allow changes between
    /// steps and `.range(min, max)` for its physical range (checked on every set).
    pub fn parameter(
        name: impl Into<String>,
        unit: &'static str,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut f64 + Send + Sync + 'static,
    ) -> Self {
        Self::real(
            name,
            unit,
            description,
            Causality::Parameter,
            Variability::Fixed,
            access,
        )
    }

    /// An integer parameter (fixed), e.g. a mode switch.
    pub fn integer_parameter(
        name: impl Into<String>,
        description: impl Into<String>,
        min: i32,
        max: i32,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut i32 + Send + Sync + 'static,
    ) -> Self {
        Self::new(
            name,
            description,
            Causality::Parameter,
            Variability::Fixed,
            Value::Integer {
                min: Some(min),
                max: Some(max),
                access: Box::new(access),
            },
        )
    }

    /// An enumeration parameter (fixed; `.tunable()` to allow changes between steps): a Rust
    /// enum implementing [`crate::enumeration::Enumeration`], reached through `access`.
    pub fn enumeration_parameter(
        name: impl Into<String>,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut (dyn EnumValue + 'a) + Send + Sync + 'static,
    ) -> Self {
        Self::new(
            name,
            description,
            Causality::Parameter,
            Variability::Fixed,
            Value::Enumeration {
                access: Box::new(access),
            },
        )
    }

    /// An enumeration output (discrete), e.g. a controller state.
    pub fn enumeration_output(
        name: impl Into<String>,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut (dyn EnumValue + 'a) + Send + Sync + 'static,
    ) -> Self {
        Self::new(
            name,
            description,
            Causality::Output,
            Variability::Discrete,
            Value::Enumeration {
                access: Box::new(access),
            },
        )
    }

    /// A boolean parameter (fixed).
    pub fn boolean_parameter(
        name: impl Into<String>,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut bool + Send + Sync + 'static,
    ) -> Self {
        Self::boolean(
            name,
            description,
            Causality::Parameter,
            Variability::Fixed,
            access,
        )
    }

    /// A boolean input, e.g. pumps on/off.
    pub fn boolean_input(
        name: impl Into<String>,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut bool + Send + Sync + 'static,
    ) -> Self {
        Self::boolean(
            name,
            description,
            Causality::Input,
            Variability::Discrete,
            access,
        )
    }

    /// An integer output (discrete), e.g. a controller state.
    pub fn integer_output(
        name: impl Into<String>,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut i32 + Send + Sync + 'static,
    ) -> Self {
        Self::new(
            name,
            description,
            Causality::Output,
            Variability::Discrete,
            Value::Integer {
                min: None,
                max: None,
                access: Box::new(access),
            },
        )
    }

    /// A boolean output (discrete), e.g. a stuck/sliding flag.
    pub fn boolean_output(
        name: impl Into<String>,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut bool + Send + Sync + 'static,
    ) -> Self {
        Self::boolean(
            name,
            description,
            Causality::Output,
            Variability::Discrete,
            access,
        )
    }

    fn boolean(
        name: impl Into<String>,
        description: impl Into<String>,
        causality: Causality,
        variability: Variability,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut bool + Send + Sync + 'static,
    ) -> Self {
        Self::new(
            name,
            description,
            causality,
            variability,
            Value::Boolean {
                access: Box::new(access),
            },
        )
    }

    /// Parameter may be changed between steps.
    pub fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Physical range of a real or integer variable, written to the XML and checked on set.
    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        match &mut self.value {
            Value::Real { min, max, .. } => {
                *min = lo.is_finite().then_some(lo);
                *max = hi.is_finite().then_some(hi);
            }
            Value::Integer { min, max, .. } => {
                *min = Some(lo as i32);
                *max = Some(hi as i32);
            }
            Value::Boolean { .. } | Value::Enumeration { .. } => {}
        }
        self
    }

    /// Outputs: the inputs this output depends on directly (feedthrough).
    pub fn depends_on(mut self, inputs: &[&str]) -> Self {
        self.depends_on = inputs.iter().map(|s| s.to_string()).collect();
        self
    }
}
