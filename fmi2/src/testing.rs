//! For the units' Rust tests: an instance driven through the same safe calls the C shims make,
//! without a C importer. Not used by the FMU binaries.

use crate::instance::Instance;
use crate::logger::Logger;
use crate::model::Model;

/// A logger that says nothing (the calls' results carry the messages).
pub fn quiet_logger() -> Logger {
    Logger::new(None, std::ptr::null_mut(), "test", false)
}

/// An instance of `M` for `config` as fmi2Instantiate makes it, then fmpy's normal sequence:
/// setupExperiment(start 0, no stop), enterInitializationMode, `set` (the test's values),
/// exitInitializationMode. Any refusal comes back as its message.
pub fn started<M: Model>(
    config: &M::Config,
    set: impl FnOnce(&mut Instance<M>),
) -> Result<Instance<M>, String> {
    let mut instance = Instance::<M>::from_config(quiet_logger(), config, &[])?;
    instance
        .setup_experiment(None, 0.0, None)
        .map_err(|f| f.message)?;
    instance.enter_initialization().map_err(|f| f.message)?;
    set(&mut instance);
    instance.exit_initialization().map_err(|f| f.message)?;
    Ok(instance)
}

/// The value reference of the variable called `name` (panics if there is none: a test bug).
pub fn value_reference<M: Model>(instance: &Instance<M>, name: &str) -> u32 {
    let i = instance
        .variables
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable '{name}'"));
    i as u32
}

/// fmi2SetReal of one variable by name.
pub fn set_real<M: Model>(
    instance: &mut Instance<M>,
    name: &str,
    value: f64,
) -> Result<(), String> {
    let vr = value_reference(instance, name);
    instance.set(&[vr], &[value]).map_err(|f| f.message)
}

/// An instance of `config` [`started`] with `inputs` set by name, then `steps` steps of the
/// unit's default step: a unit at work, for the state tests.
pub fn stepped<M: Model>(config: &M::Config, inputs: &[(&str, f64)], steps: usize) -> Instance<M> {
    let mut instance = started::<M>(config, |i| {
        for (name, value) in inputs {
            set_real(i, name, *value).expect("an input");
        }
    })
    .expect("valid");
    let h = M::INFO.default_step;
    for k in 0..steps {
        instance.do_step(k as f64 * h, h).expect("steps");
    }
    instance
}

/// What a master does each communication step: set `inputs` by value reference, fmi2DoStep,
/// fmi2GetReal of every Real output. The references and the output buffer are made by
/// [`MasterLoop::new`], so a caller counting allocations around [`MasterLoop::steps`] counts
/// the unit's alone.
pub struct MasterLoop {
    inputs: Vec<(u32, f64)>,
    outputs: Vec<u32>,
    values: Vec<f64>,
}

impl MasterLoop {
    pub fn new<M: Model>(instance: &Instance<M>, inputs: &[(&str, f64)]) -> Self {
        let inputs = inputs
            .iter()
            .map(|(name, v)| (value_reference(instance, name), *v))
            .collect();
        let outputs: Vec<u32> = (0..instance.variables.len() as u32)
            .filter(|&vr| {
                let v = &instance.variables[vr as usize];
                v.causality == crate::model::Causality::Output
                    && <f64 as crate::instance::Scalar<M>>::is(&v.value)
            })
            .collect();
        let values = vec![0.0; outputs.len()];
        MasterLoop {
            inputs,
            outputs,
            values,
        }
    }

    /// `steps` communication steps of `h` from `start`.
    pub fn steps<M: Model>(
        &mut self,
        instance: &mut Instance<M>,
        start: f64,
        h: f64,
        steps: usize,
    ) {
        for k in 0..steps {
            for (vr, v) in &self.inputs {
                instance.set(&[*vr], &[*v]).expect("an input");
            }
            instance
                .do_step(start + k as f64 * h, h)
                .unwrap_or_else(|f| panic!("step {k}: {}", f.message));
            instance
                .get(&self.outputs, &mut self.values)
                .expect("the outputs");
        }
    }
}

/// The bytes of `instance`'s state now (fmi2GetFMUstate, then fmi2SerializeFMUstate).
pub fn serialized<M: Model>(instance: &mut Instance<M>) -> Vec<u8> {
    let handle = instance.get_state(0).expect("state");
    instance.serialize_state(handle).expect("bytes")
}

/// `state`, serialized by any instance of any configuration, under `instance`'s header (magic,
/// format, GUID): what an importer can hand fmi2DeSerializeFMUstate, since the header is only
/// its word.
pub fn under_header_of<M: Model>(state: &[u8], instance: &Instance<M>) -> Vec<u8> {
    let guid_len = u32::from_le_bytes([state[6], state[7], state[8], state[9]]) as usize;
    let mut forged = state[..6].to_vec();
    forged.extend_from_slice(&(instance.guid.len() as u32).to_le_bytes());
    forged.extend_from_slice(instance.guid.as_bytes());
    forged.extend_from_slice(&state[10 + guid_len..]);
    forged
}

/// `there`'s state, under `here`'s header, restored into `here`, then both stepped `steps`
/// default steps on: a state of another configuration that fits must run on as it ran there.
pub fn restore_and_step_both<M: Model>(
    there: &mut Instance<M>,
    here: &mut Instance<M>,
    steps: usize,
) {
    let forged = under_header_of(&serialized(there), here);
    let handle = here.deserialize_state(&forged, 0).expect("fits");
    here.set_state(handle).expect("restores");
    let (t, h) = (there.time, M::INFO.default_step);
    for k in 0..steps {
        there.do_step(t + k as f64 * h, h).expect("steps");
        here.do_step(t + k as f64 * h, h).expect("steps");
    }
}

/// Every variable read, as an importer reads them after a step (Reals, Integers and enumerations, Booleans).
fn read_every_variable<M: Model>(instance: &mut Instance<M>) {
    use crate::model::Value;
    for vr in 0..instance.variables.len() as u32 {
        let _ = match instance.variables[vr as usize].value {
            Value::Real { .. } => instance.get(&[vr], &mut [0.0]),
            Value::Integer { .. } | Value::Enumeration { .. } => instance.get(&[vr], &mut [0]),
            Value::Boolean { .. } => instance.get(&[vr], &mut [false]),
        };
    }
}

/// Flip one bit at a time of `state` (a serialized state of `instance`'s configuration),
/// `count` times (every bit once if the state has no more bits than that, else bits drawn from
/// `seed` by xorshift: the same bits every run), and restore each mutant into `instance`, take
/// `steps` steps of `step` s and read every variable: the panics caught, as "bit N: message".
/// What an importer handing the FMU a damaged or forged state can reach; every mutant must be
/// refused or run, none may panic.
pub fn panics_of_mutated_states<M: Model>(
    instance: &mut Instance<M>,
    state: &[u8],
    count: usize,
    seed: u64,
    steps: usize,
    step: f64,
) -> Vec<String> {
    let bits = 8 * state.len();
    let mut x = seed.max(1);
    let mut panics = Vec::new();
    for k in 0..count.min(bits) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let bit = if bits <= count {
            k
        } else {
            (x % bits as u64) as usize
        };
        let mut mutant = state.to_vec();
        mutant[bit / 8] ^= 1 << (bit % 8);
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let Ok(handle) = instance.deserialize_state(&mutant, 0) else {
                return;
            };
            let restored = instance.set_state(handle);
            let _ = instance.free_state(handle);
            if restored.is_err() {
                return;
            }
            read_every_variable(instance);
            let mut t = instance.time;
            for _ in 0..steps {
                if instance.do_step(t, step).is_err() {
                    break;
                }
                t += step;
            }
            read_every_variable(instance);
        }));
        if let Err(payload) = run {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            panics.push(format!("bit {bit}: {message}"));
        }
    }
    panics
}
