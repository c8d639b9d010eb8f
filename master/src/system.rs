//! The connected set the loop steps: slaves (top of the chain first) and connections, and what
//! the master reads off it by port role (docs/PORTS.md), never by a unit's name.

use super::slave::{Kind, Slave};

/// Motion flows down, force flows up.
pub const MOTION: [&str; 4] = ["position", "velocity", "angle", "speed"];
pub const EFFORT: [&str; 2] = ["force", "torque"];
/// The optional interface linearisation of a port's force and torque (docs/PORTS.md),
/// connected wherever the lower unit offers it and the upper unit takes it.
pub const LINEARISATION: [&str; 9] = [
    "force_d_position",
    "force_d_velocity",
    "force_d_time",
    "torque_d_force",
    "torque_d_speed",
    "reference_time",
    "reference_position",
    "reference_velocity",
    "reference_speed",
];

/// An optional port extension (docs/PORTS.md §6): the interface linearisation or a motion's
/// time. Left unconnected, such an input keeps its start value 0, which means "not offered".
pub fn is_optional_extension(var: &str) -> bool {
    var.ends_with("_motion_time")
        || LINEARISATION
            .iter()
            .any(|f| var.strip_suffix(f).is_some_and(|head| head.ends_with('_')))
}

/// output `from.from_var` → input `to.to_var`.
#[derive(Debug, Clone)]
pub struct Connection {
    pub from: usize,
    pub from_var: String,
    pub from_vr: u32,
    pub to: usize,
    pub to_var: String,
    pub to_vr: u32,
}

/// The slaves in chain order (a source first if the top is missing) and the connections.
pub struct System {
    pub slaves: Vec<Box<dyn Slave>>,
    pub connections: Vec<Connection>,
}

/// Whether `slave` has a Real `name` of this causality (an optional port variable).
pub fn offered(slave: &dyn Slave, name: &str, causality: &str) -> bool {
    slave
        .var(name)
        .is_some_and(|v| v.kind == Kind::Real && v.causality == causality)
}

pub fn real_vr(slave: &dyn Slave, name: &str, causality: &str) -> Result<u32, String> {
    let v = slave.var(name).ok_or_else(|| {
        format!(
            "{} has no variable '{name}' (docs/PORTS.md port contract)",
            slave.name()
        )
    })?;
    if v.kind != Kind::Real || v.causality != causality {
        return Err(format!(
            "{}.{name} must be a Real {causality} (docs/PORTS.md), it is a {:?} {}",
            slave.name(),
            v.kind,
            v.causality
        ));
    }
    Ok(v.value_reference)
}

/// The roles of docs/PORTS.md §3, top of the chain first.
pub const ROLES: [&str; 4] = ["topdrive", "drillstring", "bha", "bitrock"];

/// Whether `slave` plays `role`, by its port variables (docs/PORTS.md §2), not by its name: a
/// vendor's bit–rock unit is the one that takes `bit_position` and gives `bit_force`, whatever
/// it is called. `source` is the master's prescribed-motion source.
pub fn plays(slave: &dyn Slave, role: &str) -> bool {
    match role {
        "bitrock" => {
            offered(slave, "bit_position", "input") && offered(slave, "bit_force", "output")
        }
        "bha" => {
            offered(slave, "top_position", "input") && offered(slave, "bit_position", "output")
        }
        "drillstring" => {
            offered(slave, "top_position", "input") && offered(slave, "bottom_position", "output")
        }
        "topdrive" => offered(slave, "quill_position", "output"),
        _ => slave.name() == "source",
    }
}

impl System {
    /// Which slave plays which role ([`plays`]): (role, slave name), first match per role.
    pub fn roles(&self) -> Vec<(String, String)> {
        ROLES
            .iter()
            .chain(&["source"])
            .filter_map(|role| {
                self.slaves
                    .iter()
                    .find(|s| plays(&***s, role))
                    .map(|s| (role.to_string(), s.name().to_string()))
            })
            .collect()
    }

    /// Drop the optional connections (interface linearisation, motion time): the set as it
    /// couples with a unit that offers only the port variables.
    pub fn keep_ports_only(&mut self) {
        self.connections
            .retain(|c| !is_optional_extension(&c.to_var));
    }
}
