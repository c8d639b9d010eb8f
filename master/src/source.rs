//! A prescribed-motion source: stands in for the missing upper units at the top of the chain
//! (e.g. drives the bit–rock unit alone). Its outputs are closed-form functions of time, so the
//! fmpy master (tests/python/master.py) reproduces them bit for bit:
//! `position = velocity * t`, `angle = speed * t`, `mud_flow_rate = mean + amplitude * sin(frequency * t)`.

use fmi2::port::{MOTION, MUD_FLOW, MUD_FLOW_UNIT};

use super::slave::{Kind, Slave, VarInfo};
use crate::error::Error;

/// What the source prescribes at the port it drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Axial velocity, downhole positive [m/s].
    pub velocity: f64,
    /// Angular speed [rad/s].
    pub speed: f64,
    /// Mud flow Q = mean + amplitude sin(frequency t) [m³/s, m³/s, rad/s].
    pub flow_mean: f64,
    pub flow_amplitude: f64,
    pub flow_frequency: f64,
}

pub struct Prescribed {
    motion: Motion,
    vars: Vec<VarInfo>,
    time: f64,
}

impl Prescribed {
    /// A source whose outputs are `<port>_{position,velocity,angle,speed}` and `mud_flow_rate`.
    pub fn new(port: &str, motion: Motion) -> Self {
        // value references 0..3: the port's motion in the declaration's order
        let mut vars: Vec<VarInfo> = MOTION
            .iter()
            .enumerate()
            .map(|(i, q)| VarInfo {
                name: format!("{port}_{}", q.suffix),
                value_reference: i as u32,
                causality: "output".into(),
                variability: "continuous".into(),
                kind: Kind::Real,
                unit: q.unit.to_string(),
                start: None,
                description: format!("prescribed {} of the port {port}", q.suffix),
            })
            .collect();
        vars.push(VarInfo {
            name: MUD_FLOW.into(),
            value_reference: 4,
            causality: "output".into(),
            variability: "continuous".into(),
            kind: Kind::Real,
            unit: MUD_FLOW_UNIT.into(),
            start: None,
            description: "prescribed mud flow rate".into(),
        });
        Prescribed {
            motion,
            vars,
            time: 0.0,
        }
    }

    fn value(&self, vr: u32) -> f64 {
        let (m, t) = (&self.motion, self.time);
        match vr {
            0 => m.velocity * t,
            1 => m.velocity,
            2 => m.speed * t,
            3 => m.speed,
            _ => m.flow_mean + m.flow_amplitude * (m.flow_frequency * t).sin(),
        }
    }
}

impl Slave for Prescribed {
    fn name(&self) -> &str {
        "source"
    }
    fn variables(&self) -> &[VarInfo] {
        &self.vars
    }
    fn enter_initialization(&mut self, start: f64, _stop: f64) -> Result<(), Error> {
        self.time = start;
        Ok(())
    }
    fn exit_initialization(&mut self) -> Result<(), Error> {
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], _values: &[f64]) -> Result<(), Error> {
        if vrs.is_empty() {
            Ok(())
        } else {
            Err(Error::unit(
                "source",
                "fmi2SetReal",
                "source: has no inputs",
            ))
        }
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Error> {
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            if *vr > 4 {
                return Err(Error::unit(
                    "source",
                    "fmi2GetReal",
                    format!("source: unknown value reference {vr}"),
                ));
            }
            *out = self.value(*vr);
        }
        Ok(())
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), Error> {
        self.time = time + step;
        Ok(())
    }
}
