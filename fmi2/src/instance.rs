//! One FMU instance: the FMI 2.0 Co-Simulation state machine around a [`Model`].
//!
//! Every method is safe Rust and returns a [`CallResult`]; the C shims in `api.rs` turn that
//! into a status and a log line. A call in the wrong state is refused without changing the state
//! (as the Modelica Reference-FMUs do); a failed step moves the instance to `Error`, where only
//! the calls the standard allows (get, state restore, reset, free, …) still work.

use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};

use crate::describe::{describe_with_experiment, set_input_starts};
use crate::logger::Logger;
use crate::model::{
    Model, StepError, Value, Variable, MAX_INTERNAL_STEPS_PER_CALL, MIN_INTERNAL_STEP,
};
use crate::resources::{config_bytes, Experiment};
use crate::status::{CallResult, Fail};
use model_description::{Causality, Shortest, Variability};

/// The states of FMI 2.0 §4.2.4 that a synchronous slave can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    /// Still "instantiated" in the standard's figure, with fmi2SetupExperiment called: the
    /// standard says it "must be called after fmi2Instantiate and before
    /// fmi2EnterInitializationMode", so only this state enters initialization.
    ExperimentSetUp,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// The calls whose legality depends on the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    SetReal,
    SetOther,
    State,
    DoStep,
    GetStatus,
    SetDebugLogging,
}

impl Call {
    /// The legal call sequence as data (FMI 2.0 Table in §4.2.4, as in the Reference-FMUs).
    fn allowed_in(self, phase: Phase) -> bool {
        use Phase::*;
        match self {
            Call::SetupExperiment => matches!(phase, Instantiated | ExperimentSetUp),
            Call::EnterInitializationMode => phase == ExperimentSetUp,
            Call::ExitInitializationMode => phase == InitializationMode,
            Call::Terminate => matches!(phase, StepComplete | StepFailed),
            // Every state this slave can be in, Error included: that is how one recovers.
            Call::Reset | Call::State => true,
            Call::Get => !matches!(phase, Instantiated | ExperimentSetUp),
            Call::SetReal | Call::SetOther => matches!(
                phase,
                Instantiated | ExperimentSetUp | InitializationMode | StepComplete
            ),
            Call::DoStep => phase == StepComplete,
            Call::GetStatus => matches!(phase, StepComplete | StepFailed | Terminated),
            Call::SetDebugLogging => true,
        }
    }
}

/// What `fmi2GetFMUstate` keeps: everything that determines the continuation.
#[derive(Clone, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Snapshot<M: Model> {
    pub phase: Phase,
    pub time: f64,
    pub last_successful_time: f64,
    pub stop_time: Option<f64>,
    pub outputs_stale: bool,
    pub model: M,
}

pub struct Instance<M: Model> {
    pub logger: Logger,
    pub phase: Phase,
    pub time: f64,
    pub last_successful_time: f64,
    pub stop_time: Option<f64>,
    /// Inputs or parameters changed since the outputs were last calculated.
    pub outputs_stale: bool,
    pub model: M,
    /// The model at its start values, for fmi2Reset.
    pub start_model: M,
    pub variables: Vec<Variable<M>>,
    /// Indices of the Real outputs, checked for finiteness after every step (the hot path: the
    /// drill string and the BHA have hundreds of variables, most of them not Real outputs).
    real_outputs: Vec<usize>,
    /// States handed out by fmi2GetFMUstate, by handle (never a raw pointer, so a stale or
    /// foreign handle is refused instead of dereferenced; see [`next_state_handle`]).
    pub snapshots: Vec<(usize, Box<Snapshot<M>>)>,
    pub guid: String,
    /// The variable last reported implausible: while it stays so, steps return fmi2Warning
    /// without logging it again (10 000 lines per simulated second helped nobody).
    implausible_reported: Option<&'static str>,
}

/// A new FMU-state handle, never handed out before in this process by any FMU built with this
/// layer, so an instance recognises a state that is not its own: numbered per instance, A's
/// first state and B's were both 1 and `fmi2SetFMUstate(B, A's)` restored B's own state.
///
/// A counter shared by every instance of this binary, offset by a scramble of the counter's own
/// address (another FMU's binary is loaded elsewhere, so its offset is another pseudo-random
/// 64-bit number) and scrambled again; both scrambles are bijections of u64, so one binary
/// never repeats a handle, and two binaries' sequences would meet only after some 2^63 states.
pub fn next_state_handle() -> usize {
    static ISSUED: AtomicU64 = AtomicU64::new(0);
    let offset = scramble(&ISSUED as *const AtomicU64 as u64);
    loop {
        let handle = scramble(ISSUED.fetch_add(1, Ordering::Relaxed).wrapping_add(offset));
        // 0 is the NULL state pointer, "no state yet"; usize is 64 bits on linux64 and win64.
        if handle != 0 {
            return handle as usize;
        }
    }
}

/// The splitmix64 finalizer: a bijection of u64 that spreads neighbouring inputs apart.
fn scramble(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Communication points within this much of each other are the same point (FMI masters compute
/// `t + h` in floating point).
pub fn same_time(a: f64, b: f64, step: f64) -> bool {
    (a - b).abs() <= 1e-9 * step.abs().max(1.0) + 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, model: M, variables: Vec<Variable<M>>, guid: String) -> Self {
        let real_outputs = (0..variables.len())
            .filter(|&i| {
                variables[i].causality == Causality::Output
                    && <f64 as Scalar<M>>::is(&variables[i].value)
            })
            .collect();
        Instance {
            real_outputs,
            logger,
            phase: Phase::Instantiated,
            time: 0.0,
            last_successful_time: 0.0,
            stop_time: None,
            outputs_stale: true,
            start_model: model.clone(),
            model,
            variables,
            snapshots: Vec::new(),
            guid,
            implausible_reported: None,
        }
    }

    /// An instance built from `config` and the connected inputs' start values as
    /// `fmi2Instantiate` builds it, with the GUID the exporter writes for them.
    pub fn from_config(
        logger: Logger,
        config: &M::Config,
        input_starts: &[(String, f64)],
    ) -> Result<Self, String> {
        Self::from_resource(logger, config, input_starts, &config_bytes(config)?, None)
    }

    /// An instance of `config` read from the resource file `bytes` (the GUID covers them),
    /// described with the exported `experiment` (`None`: the unit's built-in default).
    pub fn from_resource(
        logger: Logger,
        config: &M::Config,
        input_starts: &[(String, f64)],
        bytes: &[u8],
        experiment: Option<&Experiment>,
    ) -> Result<Self, String> {
        let mut model = M::new(config)?;
        let variables = M::variables(config);
        set_input_starts(&mut model, &variables, input_starts)?;
        let guid = describe_with_experiment(&mut model, &variables, bytes, experiment)?.guid();
        Ok(Instance::new(logger, model, variables, guid))
    }

    pub fn check(&self, call: Call, name: &str) -> CallResult {
        if call.allowed_in(self.phase) {
            return Ok(());
        }
        let hint = if call == Call::EnterInitializationMode && self.phase == Phase::Instantiated {
            " (call fmi2SetupExperiment first: FMI 2.0 requires it after fmi2Instantiate and before fmi2EnterInitializationMode)"
        } else {
            ""
        };
        Err(Fail::error(format!(
            "{name}: illegal call sequence, not allowed in state {:?}{hint}",
            self.phase
        )))
    }

    /// fmi2SetupExperiment. The units step at fixed internal steps and use no tolerance, but
    /// a defined one must still be a tolerance (a positive number).
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        self.check(Call::SetupExperiment, "fmi2SetupExperiment")?;
        if let Some(tolerance) = tolerance {
            if !(tolerance > 0.0 && tolerance.is_finite()) {
                return Err(Fail::error(format!(
                    "fmi2SetupExperiment: tolerance = {} (toleranceDefined = fmi2True) must be positive and finite",
                    Shortest(tolerance)
                )));
            }
        }
        if !start.is_finite() {
            return Err(Fail::error(format!(
                "fmi2SetupExperiment: startTime = {} is not finite",
                Shortest(start)
            )));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(Fail::error(format!(
                    "fmi2SetupExperiment: stopTime = {} is before startTime = {}",
                    Shortest(stop),
                    Shortest(start)
                )));
            }
        }
        self.time = start;
        self.last_successful_time = start;
        self.stop_time = stop;
        self.model.set_start_time(start);
        self.phase = Phase::ExperimentSetUp;
        Ok(())
    }

    pub fn enter_initialization(&mut self) -> CallResult {
        self.check(Call::EnterInitializationMode, "fmi2EnterInitializationMode")?;
        self.phase = Phase::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> CallResult {
        self.check(Call::ExitInitializationMode, "fmi2ExitInitializationMode")?;
        self.model
            .exit_initialization()
            .map_err(|e| Fail::error(format!("fmi2ExitInitializationMode: {e}")))?;
        let internal_step = self.model.internal_step();
        // (NaN included: it compares false)
        if internal_step.is_nan() || internal_step < MIN_INTERNAL_STEP {
            return Err(Fail::error(format!(
                "fmi2ExitInitializationMode: the parameters need an internal step of {} s, below the {} s this unit accepts (a {} s communication step would cost {} internal steps); some stiffness or damping is far outside its physical range",
                Shortest(internal_step),
                Shortest(MIN_INTERNAL_STEP),
                Shortest(M::INFO.default_step),
                Shortest((M::INFO.default_step / internal_step).ceil())
            )));
        }
        self.model.calculate_outputs();
        self.outputs_stale = false;
        self.check_outputs_finite("fmi2ExitInitializationMode")?;
        self.phase = Phase::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.check(Call::Terminate, "fmi2Terminate")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    pub fn reset(&mut self) -> CallResult {
        self.check(Call::Reset, "fmi2Reset")?;
        self.model = self.start_model.clone();
        self.phase = Phase::Instantiated;
        self.time = 0.0;
        self.last_successful_time = 0.0;
        self.stop_time = None;
        self.outputs_stale = true;
        self.implausible_reported = None;
        Ok(())
    }

    /// The index of value reference `vr`, which must be a variable of type `T`.
    fn variable<T: Scalar<M>>(&self, vr: u32, call: &str) -> CallResult<usize> {
        let i = vr as usize;
        let Some(v) = self.variables.get(i) else {
            return Err(Fail::error(format!(
                "{call}: unknown value reference {vr} (this FMU has {} variables)",
                self.variables.len()
            )));
        };
        if !T::is(&v.value) {
            return Err(Fail::error(format!(
                "{call}: value reference {vr} ('{}') is not {}",
                v.name,
                T::KIND
            )));
        }
        Ok(i)
    }

    fn refresh_outputs(&mut self) {
        if self.outputs_stale && !matches!(self.phase, Phase::Instantiated | Phase::ExperimentSetUp)
        {
            self.model.calculate_outputs();
            self.outputs_stale = false;
        }
    }

    /// fmi2GetReal/Integer/Boolean: outputs are recalculated first if inputs changed.
    pub fn get<T: Scalar<M>>(&mut self, vrs: &[u32], values: &mut [T]) -> CallResult {
        let call = T::GET;
        self.check(Call::Get, call)?;
        self.refresh_outputs();
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            let i = self.variable::<T>(*vr, call)?;
            let value =
                T::read(&self.variables[i].value, &mut self.model).expect("checked by variable()");
            T::check_get(&self.variables[i], value, call)?;
            *out = value;
        }
        Ok(())
    }

    /// Who may set a variable now: parameters and inputs before initialization ends; then
    /// inputs and tunable parameters only.
    fn settable(&self, i: usize, call: &str) -> CallResult {
        let v = &self.variables[i];
        let ok = match v.causality {
            Causality::Input => true,
            Causality::Parameter => {
                v.variability == Variability::Tunable
                    || matches!(
                        self.phase,
                        Phase::Instantiated | Phase::ExperimentSetUp | Phase::InitializationMode
                    )
            }
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(Fail::error(format!(
                "{call}: '{}' ({:?}, {:?}) cannot be set in state {:?}",
                v.name, v.causality, v.variability, self.phase
            )))
        }
    }

    /// fmi2SetReal/Integer/Boolean. The whole call is checked first (causality, state, NaN,
    /// range), so a refused value changes nothing.
    pub fn set<T: Scalar<M>>(&mut self, vrs: &[u32], values: &[T]) -> CallResult {
        let call = T::SET;
        self.check(
            if T::KIND == "Real" {
                Call::SetReal
            } else {
                Call::SetOther
            },
            call,
        )?;
        for (vr, value) in vrs.iter().zip(values) {
            let i = self.variable::<T>(*vr, call)?;
            self.settable(i, call)?;
            T::check_set(&self.variables[i], &mut self.model, *value, call)?;
        }
        for (vr, value) in vrs.iter().zip(values) {
            let written = T::write(&self.variables[*vr as usize].value, &mut self.model, *value);
            debug_assert!(written, "checked above");
        }
        self.outputs_stale = true;
        Ok(())
    }

    fn check_outputs_finite(&mut self, call: &str) -> CallResult {
        for &i in &self.real_outputs {
            let v = &self.variables[i];
            let value =
                f64::read(&v.value, &mut self.model).expect("a Real output by construction");
            if !value.is_finite() {
                return Err(Fail::error(format!(
                    "{call}: output '{}' became {value}; the model state is not finite",
                    v.name
                )));
            }
        }
        Ok(())
    }

    pub fn do_step(&mut self, current: f64, step: f64) -> CallResult {
        self.check(Call::DoStep, "fmi2DoStep")?;
        if step.is_nan() || step <= 0.0 || !step.is_finite() {
            return Err(Fail::error(format!(
                "fmi2DoStep: communicationStepSize = {} must be positive and finite",
                Shortest(step)
            )));
        }
        if !same_time(current, self.time, step) {
            return Err(Fail::error(format!(
                "fmi2DoStep: expected currentCommunicationPoint = {} but was {}",
                Shortest(self.time),
                Shortest(current)
            )));
        }
        if let Some(stop) = self.stop_time {
            if current + step > stop && !same_time(current + step, stop, step) {
                return Err(Fail::error(format!(
                    "fmi2DoStep: step to {} passes stopTime = {}",
                    Shortest(current + step),
                    Shortest(stop)
                )));
            }
        }
        // Bound the work before any is done: the state stays as it was, a smaller step works.
        let internal_step = self.model.internal_step();
        let internal_steps = (step / internal_step).ceil();
        if !(internal_step > 0.0 && internal_steps <= MAX_INTERNAL_STEPS_PER_CALL) {
            self.phase = Phase::StepFailed;
            return Err(Fail::discard(format!(
                "fmi2DoStep at t = {}: communicationStepSize = {} s would take {} internal steps of {} s, more than the {} one call may take; take steps of at most {} s",
                Shortest(current),
                Shortest(step),
                Shortest(internal_steps),
                Shortest(internal_step),
                Shortest(MAX_INTERNAL_STEPS_PER_CALL),
                Shortest(MAX_INTERNAL_STEPS_PER_CALL * internal_step)
            )));
        }
        // No output refresh first: a master sets inputs before every step, and do_step leaves
        // the outputs at t + h anyway, so refreshing here computed them twice per step.
        match self.model.do_step(current, step) {
            Ok(()) => {}
            Err(StepError::Discard(message)) => {
                self.phase = Phase::StepFailed;
                return Err(Fail::discard(format!(
                    "fmi2DoStep at t = {}: {message}",
                    Shortest(current)
                )));
            }
            Err(StepError::Error(message)) => {
                self.phase = Phase::Error;
                return Err(Fail::error(format!(
                    "fmi2DoStep at t = {}: {message}",
                    Shortest(current)
                )));
            }
        }
        // No scan of every output here: each unit's step checks its own state and fails with
        // the name of what went non-finite, and fmi2GetReal refuses any non-finite value it
        // would hand out. The scan read ~900 outputs through their accessors after every step
        // (7 % of the default scenario's instructions) to repeat those two checks.
        self.outputs_stale = false;
        self.time = current + step;
        self.last_successful_time = self.time;
        if let Some(why) = self.model.coupling_warning() {
            return Err(Fail::warning(format!(
                "fmi2DoStep to t = {}: {why}",
                Shortest(self.time)
            )));
        }
        self.check_plausible()
    }

    /// fmi2Warning while a variable is outside its plausible range, logged once per excursion.
    fn check_plausible(&mut self) -> CallResult {
        let Some(i) = self.model.implausible() else {
            self.implausible_reported = None;
            return Ok(());
        };
        if self.implausible_reported == Some(i.variable) {
            return Err(Fail::warning(String::new()));
        }
        self.implausible_reported = Some(i.variable);
        Err(Fail::warning(format!(
            "fmi2DoStep to t = {}: {} = {} {} is outside its plausible range [{}, {}] {}; the step was taken, but its inputs are likely far beyond a real rig's (later steps return fmi2Warning without repeating this while it stays outside)",
            Shortest(self.time),
            i.variable,
            Shortest(i.value),
            i.unit,
            Shortest(i.min),
            Shortest(i.max),
            i.unit
        )))
    }

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            phase: self.phase,
            time: self.time,
            last_successful_time: self.last_successful_time,
            stop_time: self.stop_time,
            outputs_stale: self.outputs_stale,
            model: self.model.clone(),
        }
    }

    /// fmi2GetFMUstate: a new handle, or the given one updated in place.
    pub fn get_state(&mut self, handle: usize) -> CallResult<usize> {
        self.check(Call::State, "fmi2GetFMUstate")?;
        let snapshot = Box::new(self.snapshot());
        self.keep(snapshot, handle, "fmi2GetFMUstate")
    }

    /// Keep `snapshot` under `handle` (one of this instance's, updated in place) or, for 0, a
    /// new handle.
    fn keep(&mut self, snapshot: Box<Snapshot<M>>, handle: usize, call: &str) -> CallResult<usize> {
        if handle != 0 {
            let slot = self.slot(handle, call)?;
            self.snapshots[slot].1 = snapshot;
            return Ok(handle);
        }
        let handle = next_state_handle();
        self.snapshots.push((handle, snapshot));
        Ok(handle)
    }

    fn slot(&self, handle: usize, call: &str) -> CallResult<usize> {
        self.snapshots
            .iter()
            .position(|(h, _)| *h == handle)
            .ok_or_else(|| {
                Fail::error(format!(
                    "{call}: FMU state {handle:#x} does not belong to this instance (it was made by another instance or another FMU, or it was freed); this instance holds {} state(s)",
                    self.snapshots.len()
                ))
            })
    }

    /// fmi2SetFMUstate. Every state this instance holds is its own or one
    /// [`Instance::deserialize_state`] found to fit it, so none is checked again here.
    pub fn set_state(&mut self, handle: usize) -> CallResult {
        self.check(Call::State, "fmi2SetFMUstate")?;
        let slot = self.slot(handle, "fmi2SetFMUstate")?;
        let s = (*self.snapshots[slot].1).clone();
        self.restore(s);
        Ok(())
    }

    fn restore(&mut self, s: Snapshot<M>) {
        self.phase = s.phase;
        self.time = s.time;
        self.last_successful_time = s.last_successful_time;
        self.stop_time = s.stop_time;
        self.outputs_stale = s.outputs_stale;
        self.model = s.model;
    }

    pub fn free_state(&mut self, handle: usize) -> CallResult {
        self.check(Call::State, "fmi2FreeFMUstate")?;
        if handle == 0 {
            return Ok(()); // freeing NULL is a no-op
        }
        let slot = self.slot(handle, "fmi2FreeFMUstate")?;
        self.snapshots.swap_remove(slot);
        Ok(())
    }

    /// Serialized form: magic, format version, GUID, then the snapshot (postcard). Plain bytes,
    /// no pointers, so it can be written to disk and read by another process.
    pub fn serialize_state(&self, handle: usize) -> CallResult<Vec<u8>> {
        self.check(Call::State, "fmi2SerializeFMUstate")?;
        let slot = self.slot(handle, "fmi2SerializeFMUstate")?;
        let mut bytes = Vec::new();
        bytes.extend_from_slice(STATE_MAGIC);
        bytes.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        bytes.extend_from_slice(&(self.guid.len() as u32).to_le_bytes());
        bytes.extend_from_slice(self.guid.as_bytes());
        let payload = postcard::to_stdvec(&*self.snapshots[slot].1)
            .map_err(|e| Fail::error(format!("fmi2SerializeFMUstate: {e}")))?;
        bytes.extend_from_slice(&payload);
        Ok(bytes)
    }

    pub fn deserialize_state(&mut self, bytes: &[u8], handle: usize) -> CallResult<usize> {
        self.check(Call::State, "fmi2DeSerializeFMUstate")?;
        let call = "fmi2DeSerializeFMUstate";
        let header = STATE_MAGIC.len() + 2 + 4;
        if bytes.len() < header || &bytes[..STATE_MAGIC.len()] != STATE_MAGIC {
            return Err(Fail::error(format!(
                "{call}: these {} bytes are not a serialized state of this FMU",
                bytes.len()
            )));
        }
        let format = u16::from_le_bytes([bytes[4], bytes[5]]);
        if format != STATE_FORMAT {
            return Err(Fail::error(format!(
                "{call}: state format version {format}, this FMU reads {STATE_FORMAT}"
            )));
        }
        let guid_len = u32::from_le_bytes([bytes[6], bytes[7], bytes[8], bytes[9]]) as usize;
        let guid = bytes
            .get(header..header + guid_len)
            .ok_or_else(|| Fail::error(format!("{call}: truncated state")))?;
        if guid != self.guid.as_bytes() {
            return Err(Fail::error(format!(
                "{call}: state was saved by FMU {} but this is {}",
                String::from_utf8_lossy(guid),
                self.guid
            )));
        }
        let (snapshot, rest): (Snapshot<M>, _) =
            postcard::take_from_bytes(&bytes[header + guid_len..])
                .map_err(|e| Fail::error(format!("{call}: {e}")))?;
        if !rest.is_empty() {
            return Err(Fail::error(format!(
                "{call}: {} bytes follow the state's end at byte {}: not a state as this FMU writes it",
                rest.len(),
                bytes.len() - rest.len()
            )));
        }
        self.fits(&snapshot)
            .map_err(|e| Fail::error(format!("{call}: {e}")))?;
        self.keep(Box::new(snapshot), handle, call)
    }

    /// A snapshot read back from bytes fits this instance: its model fits the configuration
    /// ([`Model::check_restored`]), its times are finite and, past initialization, the internal
    /// step it needs is one this unit accepts (as `fmi2ExitInitializationMode` checks it), so
    /// a damaged or forged state is refused here rather than failing, panicking or running
    /// 1e7 internal steps per call later.
    fn fits(&self, s: &Snapshot<M>) -> Result<(), String> {
        s.model
            .check_restored(&self.start_model)
            .map_err(|e| format!("the state does not fit this FMU's configuration: {e}"))?;
        for (what, time) in [
            ("time", s.time),
            ("last successful time", s.last_successful_time),
        ] {
            if !time.is_finite() {
                return Err(format!("the state's {what} is {time}"));
            }
        }
        let initialized = !matches!(
            s.phase,
            Phase::Instantiated | Phase::ExperimentSetUp | Phase::InitializationMode
        );
        let internal_step = s.model.internal_step();
        if initialized && (internal_step.is_nan() || internal_step < MIN_INTERNAL_STEP) {
            return Err(format!(
                "the state needs an internal step of {} s, below the {} s this unit accepts",
                Shortest(internal_step),
                Shortest(MIN_INTERNAL_STEP)
            ));
        }
        Ok(())
    }
}

const STATE_MAGIC: &[u8; 4] = b"DSFM";
/// 2: the phase ExperimentSetUp.
const STATE_FORMAT: u16 = 2;

/// The FMI scalar types, so one get and one set serve Real, Integer (and the enumerations,
/// which FMI 2.0 reads and writes as Integer) and Boolean.
pub trait Scalar<M>: Copy + std::fmt::Display {
    const KIND: &'static str;
    /// The call names, for messages (no formatting on the hot path).
    const GET: &'static str;
    const SET: &'static str;
    /// Whether a variable of `value` is read and set as this type.
    fn is(value: &Value<M>) -> bool;
    /// The variable's value in `model`; `None` if it is not of this type.
    fn read(value: &Value<M>, model: &mut M) -> Option<Self>;
    /// Write `v` into `model`; `false` if the variable is not of this type or takes no such
    /// value (an enumeration's value no item has). [`Scalar::check_set`] first.
    fn write(value: &Value<M>, model: &mut M, v: Self) -> bool;
    /// Refuse handing out a value (non-finite reals).
    fn check_get(_variable: &Variable<M>, _value: Self, _call: &str) -> CallResult {
        Ok(())
    }
    /// Refuse setting a value (non-finite, out of the declared range, no item's value).
    fn check_set(_variable: &Variable<M>, _model: &mut M, _value: Self, _call: &str) -> CallResult {
        Ok(())
    }
}

impl<M> Scalar<M> for f64 {
    const KIND: &'static str = "Real";
    const GET: &'static str = "fmi2GetReal";
    const SET: &'static str = "fmi2SetReal";
    fn is(value: &Value<M>) -> bool {
        matches!(value, Value::Real { .. })
    }
    fn read(value: &Value<M>, model: &mut M) -> Option<f64> {
        match value {
            Value::Real { access, .. } => Some(*access(model)),
            _ => None,
        }
    }
    fn write(value: &Value<M>, model: &mut M, v: f64) -> bool {
        match value {
            Value::Real { access, .. } => {
                *access(model) = v;
                true
            }
            _ => false,
        }
    }
    fn check_get(variable: &Variable<M>, value: f64, call: &str) -> CallResult {
        if value.is_finite() {
            return Ok(());
        }
        Err(Fail::error(format!(
            "{call}: '{}' is {value}; the model state is not finite",
            variable.name
        )))
    }
    fn check_set(variable: &Variable<M>, _model: &mut M, value: f64, call: &str) -> CallResult {
        let Value::Real { unit, min, max, .. } = &variable.value else {
            return Ok(());
        };
        let name = &variable.name;
        if !value.is_finite() {
            return Err(Fail::error(format!(
                "{call}: '{name}' = {value} [{unit}] is not a finite number; value not applied"
            )));
        }
        if min.is_some_and(|m| value < m) || max.is_some_and(|m| value > m) {
            let bound = |b: Option<f64>, none: &str| {
                b.map_or(none.to_string(), |m| Shortest(m).to_string())
            };
            return Err(Fail::error(format!(
                "{call}: '{name}' = {} [{unit}] is outside its range [{}, {}]; value not applied",
                Shortest(value),
                bound(*min, "-inf"),
                bound(*max, "inf")
            )));
        }
        Ok(())
    }
}

impl<M> Scalar<M> for i32 {
    const KIND: &'static str = "Integer";
    const GET: &'static str = "fmi2GetInteger";
    const SET: &'static str = "fmi2SetInteger";
    fn is(value: &Value<M>) -> bool {
        matches!(value, Value::Integer { .. } | Value::Enumeration { .. })
    }
    fn read(value: &Value<M>, model: &mut M) -> Option<i32> {
        match value {
            Value::Integer { access, .. } => Some(*access(model)),
            Value::Enumeration { access } => Some(access(model).value()),
            _ => None,
        }
    }
    fn write(value: &Value<M>, model: &mut M, v: i32) -> bool {
        match value {
            Value::Integer { access, .. } => {
                *access(model) = v;
                true
            }
            Value::Enumeration { access } => access(model).set_value(v),
            _ => false,
        }
    }
    fn check_set(variable: &Variable<M>, model: &mut M, value: i32, call: &str) -> CallResult {
        if let Value::Enumeration { access } = &variable.value {
            let field = access(model);
            let ty = field.enumeration_type();
            if ty.item(value).is_some() {
                return Ok(());
            }
            return Err(Fail::error(format!(
                "{call}: {}; value not applied",
                crate::enumeration::refusal(&variable.name, value, &ty)
            )));
        }
        let Value::Integer { min, max, .. } = &variable.value else {
            return Ok(());
        };
        if min.is_some_and(|m| value < m) || max.is_some_and(|m| value > m) {
            return Err(Fail::error(format!(
                "{call}: '{}' = {value} is outside its range [{min:?}, {max:?}]; value not applied",
                variable.name
            )));
        }
        Ok(())
    }
}

impl<M> Scalar<M> for bool {
    const KIND: &'static str = "Boolean";
    const GET: &'static str = "fmi2GetBoolean";
    const SET: &'static str = "fmi2SetBoolean";
    fn is(value: &Value<M>) -> bool {
        matches!(value, Value::Boolean { .. })
    }
    fn read(value: &Value<M>, model: &mut M) -> Option<bool> {
        match value {
            Value::Boolean { access } => Some(*access(model)),
            _ => None,
        }
    }
    fn write(value: &Value<M>, model: &mut M, v: bool) -> bool {
        match value {
            Value::Boolean { access } => {
                *access(model) = v;
                true
            }
            _ => false,
        }
    }
}
