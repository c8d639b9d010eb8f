//! The connected set the loop steps: slaves (top of the chain first) and connections, and what
//! the master reads off it by port role (docs/PORTS.md), never by a unit's name.

use super::slave::{Kind, Slave, VarInfo};
use crate::error::Error;

use fmi2::port::{self, End, MudFlow, Role, Side, MUD_FLOW, POSITION};

/// An optional port extension (docs/PORTS.md §6), as the declaration names them.
pub use fmi2::port::is_optional_extension;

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

/// A unit as the wiring sees it: its name and its variables (a slave's, or an FMU's
/// description read without loading it).
#[derive(Clone, Copy)]
pub struct Described<'a> {
    pub name: &'a str,
    pub variables: &'a [VarInfo],
}

impl<'a> Described<'a> {
    pub fn of(slave: &'a dyn Slave) -> Self {
        Described {
            name: slave.name(),
            variables: slave.variables(),
        }
    }

    fn var(&self, name: &str) -> Option<&'a VarInfo> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Whether it has a Real `name` of this causality (an optional port variable).
    pub fn offers(&self, name: &str, causality: &str) -> bool {
        self.var(name)
            .is_some_and(|v| v.kind == Kind::Real && v.causality == causality)
    }

    /// The value reference of its Real `name` of this causality; an error names what is
    /// missing or wrong.
    pub fn real_vr(&self, name: &str, causality: &str) -> Result<u32, Error> {
        let v = self.var(name).ok_or_else(|| {
            Error::connect(format!(
                "{} has no variable '{name}' (docs/PORTS.md port contract)",
                self.name
            ))
        })?;
        if v.kind != Kind::Real || v.causality != causality {
            return Err(Error::connect(format!(
                "{}.{name} must be a Real {causality} (docs/PORTS.md), it is a {:?} {}",
                self.name, v.kind, v.causality
            )));
        }
        Ok(v.value_reference)
    }

    /// Whether it plays `role`, by its port variables (docs/PORTS.md §2), not by its name: it
    /// offers the position of each of the role's ports the way the declaration has it (a
    /// vendor's bit–rock unit is the one that takes `bit_position`, whatever it is called; a
    /// BHA gives it). What else the role requires, [`wiring`] and `drillsim check-fmu` name
    /// when it is missing. `source` is the master's prescribed-motion source.
    pub fn plays(&self, role: &str) -> bool {
        match port::role(role) {
            Some(r) => r
                .ends()
                .all(|end| self.offers(&end.name(&POSITION), end.direction(&POSITION).as_str())),
            None => self.name == "source",
        }
    }
}

/// The roles of docs/PORTS.md §3, top of the chain first (`fmi2::port::ROLES`' names).
pub const ROLES: [&str; 4] = [
    port::ROLES[0].name,
    port::ROLES[1].name,
    port::ROLES[2].name,
    port::ROLES[3].name,
];

/// Whether `slave` plays `role` ([`Described::plays`]).
pub fn plays(slave: &dyn Slave, role: &str) -> bool {
    Described::of(slave).plays(role)
}

/// Connect `slaves`, top of the chain first, each at its place ([`wiring`]).
pub fn connect(slaves: Vec<Box<dyn Slave>>, places: &[Option<Role>]) -> Result<System, Error> {
    let units: Vec<Described> = slaves.iter().map(|s| Described::of(&**s)).collect();
    let connections = wiring(&units, places)?;
    Ok(System {
        slaves,
        connections,
    })
}

/// The connections of `units`, top of the chain first, each at its place: the declared role it
/// plays, or `None` for the master's prescribed-motion source, which drives the upper port of
/// the unit below it and takes nothing back. Each unit's lower port is joined to the upper port
/// of the next (a unit left out: its neighbours are joined directly), variable by variable as
/// [`fmi2::port::wires`] declares them — motion down, effort up, the optional extensions where
/// both units offer them — and the mud flow runs from the top of the chain to every unit that
/// takes it. A required variable missing or of another type or causality is an error naming
/// it. Plain data in, plain data out: an SSP writer wires FMUs it has only read.
pub fn wiring(units: &[Described], places: &[Option<Role>]) -> Result<Vec<Connection>, Error> {
    if units.len() != places.len() {
        return Err(Error::connect(format!(
            "{} units for {} places",
            units.len(),
            places.len()
        )));
    }
    let mut connections = Vec::new();
    let mut wire = |from: usize, a: &str, to: usize, b: &str, optional: bool| {
        if optional && !(units[from].offers(a, "output") && units[to].offers(b, "input")) {
            return Ok(());
        }
        connections.push(Connection {
            from,
            from_vr: units[from].real_vr(a, "output")?,
            from_var: a.to_string(),
            to,
            to_vr: units[to].real_vr(b, "input")?,
            to_var: b.to_string(),
        });
        Ok::<(), Error>(())
    };
    for upper in 0..units.len().saturating_sub(1) {
        let lower = upper + 1;
        let Some(below) = places[lower].and_then(|r| r.upper) else {
            continue;
        };
        let source = places[upper].is_none();
        let above = match places[upper] {
            Some(r) => match r.lower {
                Some(end) => end,
                None => continue,
            },
            // the source drives the port below under its name
            None => End {
                port: below.port,
                side: Side::Upper,
                extensions: &[],
                point: "the source",
            },
        };
        for w in port::wires(&above, &below) {
            if source && !w.from_upper {
                continue;
            }
            let (from, to) = if w.from_upper {
                (upper, lower)
            } else {
                (lower, upper)
            };
            wire(from, &w.from, to, &w.to, w.quantity.extension.is_some())?;
        }
    }
    // The mud flow: from the top of the chain (the top drive or the source) to every taker.
    for to in 1..units.len() {
        let takes = places[to].is_some_and(|r| r.mud_flow == MudFlow::Takes);
        if takes && units[to].offers(MUD_FLOW, "input") {
            wire(0, MUD_FLOW, to, MUD_FLOW, false)?;
        }
    }
    Ok(connections)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mock::{self, MassConfig, SpringConfig};
    use crate::slave::InProcess;
    use crate::source::{Motion, Prescribed};

    fn wires(system: &System) -> Vec<(usize, &str, usize, &str)> {
        let c = &system.connections;
        c.iter()
            .map(|c| (c.from, c.from_var.as_str(), c.to, c.to_var.as_str()))
            .collect()
    }

    /// The mock pair at the BHA's and the bit–rock unit's places: the bit port's motion down,
    /// its effort up, and of the optional ones only what both offer (the mass takes
    /// `bit_force_d_position`, the spring gives it; neither has `bit_motion_time`).
    #[test]
    fn mock_units_are_connected_port_to_port_by_the_declaration() {
        let system = mock::pair(&SpringConfig::default());
        assert_eq!(
            wires(&system),
            [
                (0, "bit_position", 1, "bit_position"),
                (0, "bit_velocity", 1, "bit_velocity"),
                (0, "bit_angle", 1, "bit_angle"),
                (0, "bit_speed", 1, "bit_speed"),
                (1, "bit_force", 0, "bit_force"),
                (1, "bit_torque", 0, "bit_torque"),
                (1, "bit_force_d_position", 0, "bit_force_d_position"),
            ]
        );
        for c in &system.connections {
            let from = system.slaves[c.from].var(&c.from_var).expect("from");
            assert_eq!(
                (from.value_reference, from.causality.as_str()),
                (c.from_vr, "output")
            );
            let to = system.slaves[c.to].var(&c.to_var).expect("to");
            assert_eq!(
                (to.value_reference, to.causality.as_str()),
                (c.to_vr, "input")
            );
        }
        assert_eq!(
            system.roles(),
            [("bitrock".to_string(), "spring".to_string())]
        );
        let mut ports_only = mock::pair(&SpringConfig::default());
        ports_only.keep_ports_only();
        assert_eq!(ports_only.connections.len(), 6);
    }

    /// A source above the spring drives the declared upper port's motion and takes nothing
    /// back; a unit at a place whose port it lacks is refused, naming the variable.
    #[test]
    fn a_source_drives_the_upper_port_and_a_missing_port_variable_is_named() {
        let motion = Motion {
            velocity: 1.0,
            speed: 2.0,
            flow_mean: 0.0,
            flow_amplitude: 0.0,
            flow_frequency: 0.0,
        };
        let spring =
            InProcess::<mock::Spring>::new("spring", &SpringConfig::default()).expect("spring");
        let system = connect(
            vec![Box::new(Prescribed::new("bit", motion)), Box::new(spring)],
            &[None, Some(port::BITROCK)],
        )
        .expect("connects");
        assert_eq!(
            wires(&system),
            [
                (0, "bit_position", 1, "bit_position"),
                (0, "bit_velocity", 1, "bit_velocity"),
                (0, "bit_angle", 1, "bit_angle"),
                (0, "bit_speed", 1, "bit_speed"),
            ]
        );
        // the mass as if it were a drill string: it has no bottom_* port
        let mass = InProcess::<mock::Mass>::new("mass", &MassConfig::default()).expect("mass");
        let spring =
            InProcess::<mock::Spring>::new("spring", &SpringConfig::default()).expect("spring");
        let e = connect(
            vec![Box::new(mass), Box::new(spring)],
            &[Some(port::DRILLSTRING), Some(port::BITROCK)],
        )
        .err()
        .expect("refused");
        assert!(matches!(e, Error::Connect { .. }), "{e:?}");
        let e = e.to_string();
        assert!(e.contains("mass has no variable 'bottom_position'"), "{e}");
    }
}
