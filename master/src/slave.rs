//! What the master drives: a co-simulation slave seen through the calls every FMI 2.0 importer
//! makes (set/get by value reference, initialization mode, `doStep`). Two kinds implement it:
//! [`crate::fmu::FmuSlave`] (a `.fmu` loaded through its C API) and [`InProcess`] (a
//! unit's `fmi2::Model` stepped in this process: the monolithic reference).

use fmi2::{Model, StepError, Value, Variable};

use crate::error::{Error, Status};

/// FMI 2.0 scalar types the master handles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    Other,
}

/// One scalar variable of a slave, as the model description (or the variable table) lists it.
#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub value_reference: u32,
    /// `input`, `output`, `parameter`, `local`, ...
    pub causality: String,
    /// `fixed`, `tunable`, `discrete`, `continuous`, `constant`: a parameter is set while the
    /// run steps only when `tunable`.
    pub variability: String,
    pub kind: Kind,
    pub unit: String,
    pub start: Option<f64>,
    pub description: String,
}

/// A co-simulation slave. Errors name the slave and the call that failed ([`Error::Unit`] for
/// what the unit refuses).
pub trait Slave {
    fn name(&self) -> &str;
    fn variables(&self) -> &[VarInfo];
    /// `fmi2SetupExperiment` + `fmi2EnterInitializationMode`.
    fn enter_initialization(&mut self, start: f64, stop: f64) -> Result<(), Error>;
    fn exit_initialization(&mut self) -> Result<(), Error>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error>;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Error>;
    /// Integer and Boolean values: parameters and inputs set before the run (modes, switches).
    fn set_integer(&mut self, _vrs: &[u32], _values: &[i32]) -> Result<(), Error> {
        Err(Error::unit(
            self.name(),
            "fmi2SetInteger",
            format!("{}: takes no Integer values", self.name()),
        ))
    }
    fn set_boolean(&mut self, _vrs: &[u32], _values: &[bool]) -> Result<(), Error> {
        Err(Error::unit(
            self.name(),
            "fmi2SetBoolean",
            format!("{}: takes no Boolean values", self.name()),
        ))
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), Error>;

    /// The variable called `name`, if the slave has it.
    fn var(&self, name: &str) -> Option<&VarInfo> {
        self.variables().iter().find(|v| v.name == name)
    }
}

/// A unit's [`Model`] stepped directly, with the same semantics as its FMU wrapper: outputs are
/// recalculated before a read whenever inputs changed since the last calculation.
pub struct InProcess<M: Model> {
    name: String,
    model: M,
    table: Vec<Variable<M>>,
    infos: Vec<VarInfo>,
    stale: bool,
}

impl<M: Model> InProcess<M> {
    pub fn new(name: &str, config: &M::Config) -> Result<Self, Error> {
        let mut model = M::new(config).map_err(|e| Error::Unit {
            unit: name.to_string(),
            call: "fmi2Instantiate".into(),
            time: None,
            status: None,
            message: format!("{name}: {e}"),
            reason: Some(e),
        })?;
        let table = M::variables(config);
        let infos = table
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let (kind, unit, start) = match &v.value {
                    Value::Real { unit, access, .. } => {
                        (Kind::Real, unit.to_string(), Some(*access(&mut model)))
                    }
                    Value::Integer { access, .. } => (
                        Kind::Integer,
                        String::new(),
                        Some(f64::from(*access(&mut model))),
                    ),
                    Value::Boolean { access } => (
                        Kind::Boolean,
                        String::new(),
                        Some(if *access(&mut model) { 1.0 } else { 0.0 }),
                    ),
                    // Set and read as an Integer, by item value (FMI 2.0).
                    Value::Enumeration { access } => (
                        Kind::Integer,
                        String::new(),
                        Some(f64::from(access(&mut model).value())),
                    ),
                };
                VarInfo {
                    name: v.name.clone(),
                    value_reference: i as u32,
                    causality: format!("{:?}", v.causality).to_lowercase(),
                    variability: format!("{:?}", v.variability).to_lowercase(),
                    kind,
                    unit,
                    start,
                    description: v.description.clone(),
                }
            })
            .collect();
        Ok(InProcess {
            name: name.to_string(),
            model,
            table,
            infos,
            stale: true,
        })
    }

    /// A refusal of `call` (its FMI function `function`), in the words `message`.
    fn refused(&self, function: &str, message: String) -> Error {
        Error::unit(&self.name, function, message)
    }

    fn real(&mut self, vr: u32, (call, function): (&str, &str)) -> Result<&mut f64, Error> {
        let Some(v) = self.table.get(vr as usize) else {
            let message = format!("{}: {call}: unknown value reference {vr}", self.name);
            return Err(self.refused(function, message));
        };
        match &v.value {
            Value::Real { access, .. } => Ok(access(&mut self.model)),
            _ => Err(Error::unit(
                &self.name,
                function,
                format!("{}: {call}: '{}' is not a Real", self.name, v.name),
            )),
        }
    }
}

impl<M: Model> Slave for InProcess<M> {
    fn name(&self) -> &str {
        &self.name
    }
    fn variables(&self) -> &[VarInfo] {
        &self.infos
    }
    fn enter_initialization(&mut self, _start: f64, _stop: f64) -> Result<(), Error> {
        Ok(())
    }
    fn exit_initialization(&mut self) -> Result<(), Error> {
        self.model.exit_initialization().map_err(|e| Error::Unit {
            unit: self.name.clone(),
            call: "fmi2ExitInitializationMode".into(),
            time: None,
            status: None,
            message: format!("{}: exit initialization: {e}", self.name),
            reason: Some(e),
        })?;
        self.model.calculate_outputs();
        self.stale = false;
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        for (vr, value) in vrs.iter().zip(values) {
            if !value.is_finite() {
                return Err(self.refused(
                    "fmi2SetReal",
                    format!(
                        "{}: set real: value reference {vr} = {value} is not finite",
                        self.name
                    ),
                ));
            }
            *self.real(*vr, ("set real", "fmi2SetReal"))? = *value;
        }
        self.stale = true;
        Ok(())
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Error> {
        let refused = |name: &str, message| Error::unit(name, "fmi2SetInteger", message);
        for (vr, value) in vrs.iter().zip(values) {
            let v = self.table.get(*vr as usize).ok_or_else(|| {
                let message = format!("{}: set integer: unknown value reference {vr}", self.name);
                refused(&self.name, message)
            })?;
            match &v.value {
                Value::Integer { access, .. } => *access(&mut self.model) = *value,
                Value::Enumeration { access } => {
                    let field = access(&mut self.model);
                    if !field.set_value(*value) {
                        let ty = field.enumeration_type();
                        return Err(refused(
                            &self.name,
                            format!(
                                "{}: set integer: {}",
                                self.name,
                                fmi2::enumeration::refusal(&v.name, *value, &ty)
                            ),
                        ));
                    }
                }
                _ => {
                    return Err(refused(
                        &self.name,
                        format!("{}: set integer: '{}' is not an Integer", self.name, v.name),
                    ))
                }
            }
        }
        self.stale = true;
        Ok(())
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), Error> {
        let refused = |name: &str, message| Error::unit(name, "fmi2SetBoolean", message);
        for (vr, value) in vrs.iter().zip(values) {
            let v = self.table.get(*vr as usize).ok_or_else(|| {
                let message = format!("{}: set boolean: unknown value reference {vr}", self.name);
                refused(&self.name, message)
            })?;
            match &v.value {
                Value::Boolean { access } => *access(&mut self.model) = *value,
                _ => {
                    return Err(refused(
                        &self.name,
                        format!("{}: set boolean: '{}' is not a Boolean", self.name, v.name),
                    ))
                }
            }
        }
        self.stale = true;
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Error> {
        if self.stale {
            self.model.calculate_outputs();
            self.stale = false;
        }
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            *out = *self.real(*vr, ("get real", "fmi2GetReal"))?;
        }
        Ok(())
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), Error> {
        // No output refresh first, as in the FMU wrapper (fmi2 `do_step`): the step leaves the
        // outputs at t + h, so refreshing them for the inputs just set computed them twice.
        self.model.do_step(time, step).map_err(|e| {
            // The statuses the FMU wrapper returns for these.
            let (status, reason) = match &e {
                StepError::Discard(m) => (Status::Discard, m.clone()),
                StepError::Error(m) => (Status::Error, m.clone()),
            };
            Error::Unit {
                unit: self.name.clone(),
                call: "fmi2DoStep".into(),
                time: Some(time),
                status: Some(status),
                reason: Some(reason),
                message: format!("{}: step at t = {time} s: {e:?}", self.name),
            }
        })?;
        self.stale = false;
        Ok(())
    }
}
