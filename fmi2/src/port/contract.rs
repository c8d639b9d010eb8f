//! The port contract as data (docs/PORTS.md §1–§3, §6): what crosses each port, in which
//! direction, in which unit and with which sign, which variables are optional extensions, and
//! which outputs depend on inputs at once. The adapters' port rows ([`End::row`]), the master's
//! role detection and connections, `drillsim check-fmu`'s expectations and the tables of
//! docs/PORTS.md §2 and §3 (`super::markdown`) are all made from this one declaration.

use crate::model::Variable;

/// Which way a port variable flows: motion down (an output of the upper unit), effort up (an
/// output of the lower unit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    Motion,
    Effort,
}

/// An optional extension of a port (docs/PORTS.md §6): connected where both sides declare it;
/// unconnected, its input keeps the start value 0, which means "not offered".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extension {
    /// `P_motion_time`: the time the motion belongs to (§6.2).
    MotionTime,
    /// `P_force_d_position` … `P_reference_speed`: the loads' interface linearisation (§6.1).
    Linearisation,
}

/// One variable of a port `P`, declared `P_<suffix>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Quantity {
    pub suffix: &'static str,
    pub unit: &'static str,
    pub flow: Flow,
    /// `None`: one of the six variables every port has.
    pub extension: Option<Extension>,
    /// The unit that outputs it may make it depend at once on the motion inputs of the same
    /// port (direct feedthrough, §4.2). Motion outputs depend on the state only.
    pub feedthrough: bool,
    /// What it is, with its sign; `{point}` is the port point ([`End::point`]).
    pub meaning: &'static str,
}

const fn port(
    suffix: &'static str,
    unit: &'static str,
    flow: Flow,
    meaning: &'static str,
) -> Quantity {
    Quantity {
        suffix,
        unit,
        flow,
        extension: None,
        feedthrough: matches!(flow, Flow::Effort),
        meaning,
    }
}

const fn linearisation(
    suffix: &'static str,
    unit: &'static str,
    meaning: &'static str,
) -> Quantity {
    Quantity {
        suffix,
        unit,
        flow: Flow::Effort,
        extension: Some(Extension::Linearisation),
        feedthrough: true,
        meaning,
    }
}

#[rustfmt::skip]
pub const POSITION: Quantity = port("position", "m", Flow::Motion, "axial displacement of {point} from its start, downhole positive");
#[rustfmt::skip]
pub const VELOCITY: Quantity = port("velocity", "m/s", Flow::Motion, "axial velocity of {point}, downhole positive");
#[rustfmt::skip]
pub const ANGLE: Quantity = port("angle", "rad", Flow::Motion, "rotation of {point} from its start, clockwise from above positive, unbounded");
#[rustfmt::skip]
pub const SPEED: Quantity = port("speed", "rad/s", Flow::Motion, "angular speed of {point}, clockwise from above positive");
#[rustfmt::skip]
pub const FORCE: Quantity = port("force", "N", Flow::Effort, "axial force in the connection at {point}, positive in compression (the lower side pushing the upper side uphole)");
#[rustfmt::skip]
pub const TORQUE: Quantity = port("torque", "N.m", Flow::Effort, "torque of the lower side on the upper side at {point}, positive when it resists clockwise rotation");

/// The motion of a port, in the order of every table.
pub const MOTION: [Quantity; 4] = [POSITION, VELOCITY, ANGLE, SPEED];
/// The effort of a port.
pub const EFFORT: [Quantity; 2] = [FORCE, TORQUE];

pub const MOTION_TIME: Quantity = Quantity {
    suffix: "motion_time",
    unit: "s",
    flow: Flow::Motion,
    extension: Some(Extension::MotionTime),
    feedthrough: false,
    meaning: "optional: the time the motion of {point} belongs to (§6.2); before the step's start or unconnected, the start of the step",
};

/// The loads' interface linearisation (§6.1), in the order of every table.
#[rustfmt::skip]
pub const LINEARISATION: [Quantity; 9] = [
    linearisation("force_d_position", "N/m", "F_x = ∂force/∂position"),
    linearisation("force_d_velocity", "N.s/m", "F_v = ∂force/∂velocity"),
    linearisation("force_d_time", "N/s", "F_t = ∂force/∂t with the axial motion held"),
    linearisation("torque_d_force", "m", "T_F = ∂torque/∂force at fixed speed"),
    linearisation("torque_d_speed", "N.m.s/rad", "T_ω = ∂torque/∂speed at fixed force"),
    Quantity { feedthrough: false, ..linearisation("reference_time", "s", "t_r: the time force, torque and the derivatives belong to") },
    linearisation("reference_position", "m", "x_r: the position they belong to; off bottom, where the contact force would reach 0"),
    linearisation("reference_velocity", "m/s", "v_r"),
    linearisation("reference_speed", "rad/s", "ω_r"),
];

/// Which side of a port a unit is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The unit above the port (the port is its lower one): it gives motion, takes effort.
    Upper,
    /// The unit below (its upper port): it takes motion, gives effort, and owns the
    /// compliant element between the two (§1).
    Lower,
}

/// Input or output, as FMI names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Input,
    Output,
}

impl Direction {
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Input => "input",
            Direction::Output => "output",
        }
    }
}

/// One end of a port as one unit declares it: the port's name in that unit, its side, the
/// optional extensions the contract lets it offer there, and what its port point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct End {
    pub port: &'static str,
    pub side: Side,
    pub extensions: &'static [Extension],
    pub point: &'static str,
}

const BOTH: &[Extension] = &[Extension::MotionTime, Extension::Linearisation];

/// The top drive's lower port.
#[rustfmt::skip]
pub const TOPDRIVE_QUILL: End = End { port: "quill", side: Side::Upper, extensions: &[], point: "the quill (rigid with the block)" };
/// The drill string's upper port, driven by the quill.
#[rustfmt::skip]
pub const STRING_TOP: End = End { port: "top", side: Side::Lower, extensions: &[], point: "the quill" };
/// The drill string's lower port: the BHA's top, or the bit when there is no BHA.
#[rustfmt::skip]
pub const STRING_BOTTOM: End = End { port: "bottom", side: Side::Upper, extensions: BOTH, point: "the last string segment" };
/// The BHA's upper port, driven by the string's bottom.
#[rustfmt::skip]
pub const BHA_TOP: End = End { port: "top", side: Side::Lower, extensions: &[], point: "the drill string's bottom" };
/// The BHA's lower port.
#[rustfmt::skip]
pub const BHA_BIT: End = End { port: "bit", side: Side::Upper, extensions: BOTH, point: "the bit" };
/// The bit–rock unit's port.
#[rustfmt::skip]
pub const BITROCK_BIT: End = End { port: "bit", side: Side::Lower, extensions: BOTH, point: "the bit" };

impl End {
    /// The variable of `q` at this end, `<port>_<suffix>`.
    pub fn name(&self, q: &Quantity) -> String {
        format!("{}_{}", self.port, q.suffix)
    }

    /// Whether this end's unit outputs `q` or takes it.
    pub fn direction(&self, q: &Quantity) -> Direction {
        match (self.side, q.flow) {
            (Side::Upper, Flow::Motion) | (Side::Lower, Flow::Effort) => Direction::Output,
            _ => Direction::Input,
        }
    }

    /// The six variables every port has, then the optional ones this end may offer.
    pub fn quantities(&self) -> Vec<Quantity> {
        let mut all = [MOTION.as_slice(), &EFFORT].concat();
        if self.extensions.contains(&Extension::MotionTime) {
            all.push(MOTION_TIME);
        }
        if self.extensions.contains(&Extension::Linearisation) {
            all.extend(LINEARISATION);
        }
        all
    }

    /// The inputs an output `q` of this end may depend on at once: the port's motion inputs
    /// where `q` has feedthrough and this unit takes the motion; else none.
    pub fn feedthrough(&self, q: &Quantity) -> Vec<String> {
        if q.feedthrough && self.direction(q) == Direction::Output && self.side == Side::Lower {
            MOTION.iter().map(|m| self.name(m)).collect()
        } else {
            Vec::new()
        }
    }

    /// The variable table's row of `q` at this end: name, unit, causality and dependencies
    /// from the declaration, the description the unit gives it.
    pub fn row<M>(
        &self,
        q: &Quantity,
        description: impl Into<String>,
        access: impl for<'a> Fn(&'a mut M) -> &'a mut f64 + Send + Sync + 'static,
    ) -> Variable<M> {
        let name = self.name(q);
        let row = match self.direction(q) {
            Direction::Input => Variable::input(name, q.unit, description, access),
            Direction::Output => Variable::output(name, q.unit, description, access),
        };
        Variable {
            depends_on: self.feedthrough(q),
            ..row
        }
    }
}

/// The mud flow: out of the top drive, into every unit below that takes it (a port of no
/// pair: the master connects it from the top of the chain to each taker, §3).
pub const MUD_FLOW: &str = "mud_flow_rate";
pub const MUD_FLOW_UNIT: &str = "m3/s";

/// What a role does with the mud flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MudFlow {
    None,
    /// Gives it (required).
    Gives,
    /// Takes it where it declares it (optional).
    Takes,
}

/// A unit's place in the chain (docs/PORTS.md §3): its ports and the mud flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Role {
    pub name: &'static str,
    pub upper: Option<End>,
    pub lower: Option<End>,
    pub mud_flow: MudFlow,
    /// What the mud flow is to it, for the docs.
    pub mud_flow_meaning: &'static str,
}

/// The mud flow's row in the table of a unit playing `role`: an output where it gives it, an
/// input where it takes it; `None` for a role that has nothing to do with it.
pub fn mud_flow_row<M>(
    role: &Role,
    description: impl Into<String>,
    access: impl for<'a> Fn(&'a mut M) -> &'a mut f64 + Send + Sync + 'static,
) -> Option<Variable<M>> {
    match role.mud_flow {
        MudFlow::None => None,
        MudFlow::Gives => Some(Variable::output(
            MUD_FLOW,
            MUD_FLOW_UNIT,
            description,
            access,
        )),
        MudFlow::Takes => Some(Variable::input(
            MUD_FLOW,
            MUD_FLOW_UNIT,
            description,
            access,
        )),
    }
}

#[rustfmt::skip]
pub const TOPDRIVE: Role = Role { name: "topdrive", upper: None, lower: Some(TOPDRIVE_QUILL), mud_flow: MudFlow::Gives, mud_flow_meaning: "mud flow into the string, while the pumps run" };
#[rustfmt::skip]
pub const DRILLSTRING: Role = Role { name: "drillstring", upper: Some(STRING_TOP), lower: Some(STRING_BOTTOM), mud_flow: MudFlow::Takes, mud_flow_meaning: "optional: mud flow, down the pipe and up the annulus" };
#[rustfmt::skip]
pub const BHA: Role = Role { name: "bha", upper: Some(BHA_TOP), lower: Some(BHA_BIT), mud_flow: MudFlow::Takes, mud_flow_meaning: "optional: mud flow through the mud motor (drives a positive-displacement motor)" };
#[rustfmt::skip]
pub const BITROCK: Role = Role { name: "bitrock", upper: Some(BITROCK_BIT), lower: None, mud_flow: MudFlow::None, mud_flow_meaning: "" };

/// The roles, top of the chain first.
pub const ROLES: [Role; 4] = [TOPDRIVE, DRILLSTRING, BHA, BITROCK];

/// The role called `name`.
pub fn role(name: &str) -> Option<&'static Role> {
    ROLES.iter().find(|r| r.name == name)
}

impl Role {
    /// Its ends, upper first.
    pub fn ends(&self) -> impl Iterator<Item = End> {
        self.upper.into_iter().chain(self.lower)
    }

    /// The port variables the role must have (name, direction, unit): the six of each port,
    /// and the mud flow if it gives it.
    pub fn required(&self) -> Vec<(String, Direction, &'static str)> {
        let mut all: Vec<_> = self
            .ends()
            .flat_map(|end| {
                end.quantities()
                    .into_iter()
                    .filter(|q| q.extension.is_none())
                    .map(move |q| (end.name(&q), end.direction(&q), q.unit))
            })
            .collect();
        if self.mud_flow == MudFlow::Gives {
            all.push((MUD_FLOW.into(), Direction::Output, MUD_FLOW_UNIT));
        }
        all
    }

    /// The optional variables it may offer: the ports' extensions and the mud flow it takes.
    pub fn optional(&self) -> Vec<(String, Direction, &'static str)> {
        let mut all: Vec<_> = self
            .ends()
            .flat_map(|end| {
                end.quantities()
                    .into_iter()
                    .filter(|q| q.extension.is_some())
                    .map(move |q| (end.name(&q), end.direction(&q), q.unit))
            })
            .collect();
        if self.mud_flow == MudFlow::Takes {
            all.push((MUD_FLOW.into(), Direction::Input, MUD_FLOW_UNIT));
        }
        all
    }
}

/// Whether `var` is an optional extension's variable at some end of the contract.
pub fn is_optional_extension(var: &str) -> bool {
    ROLES.iter().flat_map(Role::ends).any(|end| {
        end.quantities()
            .iter()
            .any(|q| q.extension.is_some() && end.name(q) == var)
    })
}

/// One connection of a port: output `from` of the upper (true) or lower unit → input `to` of
/// the other.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Wire {
    pub quantity: Quantity,
    pub from_upper: bool,
    pub from: String,
    pub to: String,
}

/// The connections between the lower port `upper` of one unit and the upper port `lower` of
/// the unit below it: each quantity both ends declare, motion down and effort up, optional
/// ones flagged by their quantity's `extension` (connect them where both units offer them).
pub fn wires(upper: &End, lower: &End) -> Vec<Wire> {
    let theirs = lower.quantities();
    let mut both: Vec<Quantity> = upper
        .quantities()
        .into_iter()
        .filter(|q| theirs.contains(q))
        .collect();
    // what goes down first, then what comes up
    both.sort_by_key(|q| q.flow == Flow::Effort);
    both.into_iter()
        .map(|q| {
            let from_upper = q.flow == Flow::Motion;
            let (from, to) = if from_upper {
                (upper.name(&q), lower.name(&q))
            } else {
                (lower.name(&q), upper.name(&q))
            };
            Wire {
                quantity: q,
                from_upper,
                from,
                to,
            }
        })
        .collect()
}

/// A pair of ends the contract joins (docs/PORTS.md §3): the upper role's lower port to the
/// lower role's upper port.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Link {
    pub name: &'static str,
    pub upper: Role,
    pub lower: Role,
}

impl Link {
    /// Its connections ([`wires`]).
    pub fn wires(&self) -> Vec<Wire> {
        match (self.upper.lower, self.lower.upper) {
            (Some(above), Some(below)) => wires(&above, &below),
            _ => Vec::new(),
        }
    }
}

/// The links, top down; the last joins the string straight to the bit when there is no BHA.
#[rustfmt::skip]
pub const LINKS: [Link; 4] = [
    Link { name: "quill", upper: TOPDRIVE, lower: DRILLSTRING },
    Link { name: "string to BHA", upper: DRILLSTRING, lower: BHA },
    Link { name: "bit", upper: BHA, lower: BITROCK },
    Link { name: "string on the bit (no BHA)", upper: DRILLSTRING, lower: BITROCK },
];

/// What is wrong with the port rows of a unit's variable table `rows` for `role`: a required
/// variable missing, and any port variable (required or optional, where declared) that is
/// not a continuous Real of the declared causality and unit, or whose output depends at once
/// on more than the declaration allows (a unit may declare fewer dependencies: the RGD law's
/// WOB does not see the bit's rotation). Empty: the rows are the declaration's.
pub fn problems<M>(role: &Role, rows: &[Variable<M>]) -> Vec<String> {
    use crate::model::{Causality, Value, Variability};
    let mut problems = Vec::new();
    let mut check =
        |name: &str, direction: Direction, unit: &str, allowed: &[String], required: bool| {
            let Some(row) = rows.iter().find(|r| r.name == name) else {
                if required {
                    problems.push(format!("{}: {name} missing", role.name));
                }
                return;
            };
            let causality = match direction {
                Direction::Input => Causality::Input,
                Direction::Output => Causality::Output,
            };
            match &row.value {
                Value::Real { unit: got, .. } if *got == unit => {}
                Value::Real { unit: got, .. } => {
                    problems.push(format!("{}: {name} in {got}, declared {unit}", role.name))
                }
                _ => problems.push(format!("{}: {name} is no Real", role.name)),
            }
            if row.causality != causality || row.variability != Variability::Continuous {
                problems.push(format!(
                    "{}: {name} is a {:?} {:?}, declared a continuous {}",
                    role.name,
                    row.variability,
                    row.causality,
                    direction.as_str()
                ));
            }
            if let Some(extra) = row.depends_on.iter().find(|d| !allowed.contains(d)) {
                problems.push(format!(
                    "{}: {name} depends on {extra}, which the declaration does not allow",
                    role.name
                ));
            }
        };
    for end in role.ends() {
        for q in end.quantities() {
            check(
                &end.name(&q),
                end.direction(&q),
                q.unit,
                &end.feedthrough(&q),
                q.extension.is_none(),
            );
        }
    }
    match role.mud_flow {
        MudFlow::None => {}
        MudFlow::Gives => check(
            MUD_FLOW,
            Direction::Output,
            MUD_FLOW_UNIT,
            &["pumps_on".into()],
            true,
        ),
        MudFlow::Takes => check(MUD_FLOW, Direction::Input, MUD_FLOW_UNIT, &[], false),
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Unit {
        x: [f64; 8],
    }

    fn bit_rows() -> Vec<Variable<Unit>> {
        let mut rows: Vec<Variable<Unit>> = [MOTION.as_slice(), &EFFORT]
            .concat()
            .iter()
            .enumerate()
            .map(|(i, q)| BITROCK_BIT.row(q, "", move |u: &mut Unit| &mut u.x[i]))
            .collect();
        rows.push(BITROCK_BIT.row(&MOTION_TIME, "", |u: &mut Unit| &mut u.x[6]));
        rows
    }

    #[test]
    fn rows_made_from_the_declaration_fit_it_and_others_are_named() {
        assert_eq!(problems(&BITROCK, &bit_rows()), Vec::<String>::new());
        let bit_force = &bit_rows()[4];
        assert_eq!(bit_force.name, "bit_force");
        assert_eq!(bit_force.causality, crate::model::Causality::Output);
        assert_eq!(
            bit_force.depends_on,
            ["bit_position", "bit_velocity", "bit_angle", "bit_speed"]
        );
        let mut wrong = bit_rows();
        wrong[0] = Variable::output("bit_position", "mm", "", |u: &mut Unit| &mut u.x[0]);
        let torque = wrong.remove(5).depends_on(&["pumps_on"]);
        wrong.insert(5, torque);
        wrong[6] = Variable::input("bit_motion_time", "ms", "", |u: &mut Unit| &mut u.x[6]);
        wrong.remove(3);
        assert_eq!(
            problems(&BITROCK, &wrong),
            [
                "bitrock: bit_position in mm, declared m",
                "bitrock: bit_position is a Continuous Output, declared a continuous input",
                "bitrock: bit_speed missing",
                "bitrock: bit_torque depends on pumps_on, which the declaration does not allow",
                "bitrock: bit_motion_time in ms, declared s",
            ]
        );
        // a unit may declare fewer dependencies, and leave the optional ones out
        let mut fewer = bit_rows();
        fewer.pop();
        let force = fewer.remove(4).depends_on(&["bit_position"]);
        fewer.insert(4, force);
        assert_eq!(problems(&BITROCK, &fewer), Vec::<String>::new());
    }

    #[test]
    fn the_ports_wire_motion_down_and_effort_up_with_the_extensions_both_declare() {
        let names = |w: Vec<Wire>| {
            w.into_iter()
                .map(|w| (w.from_upper, w.from, w.to))
                .collect::<Vec<_>>()
        };
        let bit = names(wires(&BHA_BIT, &BITROCK_BIT));
        assert_eq!(bit.len(), 4 + 1 + 2 + 9);
        assert_eq!(
            bit[4],
            (true, "bit_motion_time".into(), "bit_motion_time".into())
        );
        assert_eq!(bit[5], (false, "bit_force".into(), "bit_force".into()));
        // the string on the bit: its bottom to the bit, extensions included
        let on_bit = names(wires(&STRING_BOTTOM, &BITROCK_BIT));
        assert_eq!(
            on_bit[0],
            (true, "bottom_position".into(), "bit_position".into())
        );
        assert_eq!(on_bit.len(), 16);
        // the string over the BHA: the six only
        let over_bha = names(wires(&STRING_BOTTOM, &BHA_TOP));
        assert_eq!(over_bha.len(), 6);
        assert_eq!(
            over_bha[5],
            (false, "top_torque".into(), "bottom_torque".into())
        );
        assert!(is_optional_extension("bottom_force_d_time"));
        assert!(!is_optional_extension("bit_force"));
    }
}
