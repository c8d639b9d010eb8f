//! The contract's tables in docs/PORTS.md (§2 the port variables, §3 the connections, §4.2 the
//! direct feedthrough, §6.1 the interface linearisation), made from the declaration
//! ([`super::contract`]): `drillsim ports` prints them, and a test keeps the file's copy current.

use super::contract::{
    Direction, End, Extension, Flow, MudFlow, Quantity, Role, Side, Wire, BITROCK_BIT,
    LINEARISATION, LINKS, MOTION_TIME, MUD_FLOW, MUD_FLOW_UNIT, ROLES,
};

/// The marks docs/PORTS.md puts around the tables.
pub const BEGIN: &str =
    "<!-- made by `drillsim ports` from fmi2::port's declaration: edit that, not this -->\n";
pub const END: &str = "<!-- end of `drillsim ports` -->\n";

fn meaning(q: &Quantity, point: &str) -> String {
    q.meaning.replace("{point}", point)
}

/// The optional rows of `end`: (variable or range, unit, causality, meaning).
fn optional_rows(end: &End) -> Vec<(String, &'static str, &'static str, String)> {
    let mut rows = Vec::new();
    if end.extensions.contains(&Extension::MotionTime) {
        rows.push((
            format!("`{}`", end.name(&MOTION_TIME)),
            MOTION_TIME.unit,
            end.direction(&MOTION_TIME).as_str(),
            meaning(&MOTION_TIME, end.point),
        ));
    }
    if end.extensions.contains(&Extension::Linearisation) {
        let (first, last) = (&LINEARISATION[0], &LINEARISATION[LINEARISATION.len() - 1]);
        rows.push((
            format!("`{}` … `{}`", end.name(first), end.name(last)),
            "",
            end.direction(first).as_str(),
            "optional: the loads' interface linearisation (§6.1)".into(),
        ));
    }
    rows
}

fn role_table(role: &Role) -> String {
    let ports: Vec<String> = role
        .ends()
        .map(|e| {
            let side = if e.side == Side::Lower {
                "upper"
            } else {
                "lower"
            };
            format!("{side} port `{}`", e.port)
        })
        .collect();
    let mut out = format!(
        "### {} ({})\n\n| variable | unit | causality | meaning |\n|---|---|---|---|\n",
        role.name,
        ports.join(", ")
    );
    for end in role.ends() {
        for q in end.quantities().iter().filter(|q| q.extension.is_none()) {
            out += &format!(
                "| `{}` | {} | {} | {} |\n",
                end.name(q),
                q.unit,
                end.direction(q).as_str(),
                meaning(q, end.point)
            );
        }
    }
    match role.mud_flow {
        MudFlow::None => {}
        MudFlow::Gives | MudFlow::Takes => {
            let causality = if role.mud_flow == MudFlow::Gives {
                "output"
            } else {
                "input"
            };
            out += &format!(
                "| `{MUD_FLOW}` | {MUD_FLOW_UNIT} | {causality} | {} |\n",
                role.mud_flow_meaning
            );
        }
    }
    for end in role.ends() {
        for (name, unit, causality, text) in optional_rows(&end) {
            out += &format!("| {name} | {unit} | {causality} | {text} |\n");
        }
    }
    out
}

/// The tables of docs/PORTS.md §2 between [`BEGIN`] and [`END`]: every port variable with its
/// unit, causality and sign, then each role's ports under the names its units declare.
pub fn markdown() -> String {
    let mut out = String::from(BEGIN);
    out += "\n| variable | unit | causality | meaning |\n|---|---|---|---|\n";
    let generic = End {
        port: "P",
        side: Side::Upper,
        extensions: &[Extension::MotionTime, Extension::Linearisation],
        point: "the port point",
    };
    for q in generic.quantities() {
        let causality = match q.flow {
            Flow::Motion => "output of the upper unit, input of the lower",
            Flow::Effort => "output of the lower unit, input of the upper",
        };
        let optional = if q.extension == Some(Extension::Linearisation) {
            "optional, interface linearisation (§6.1): "
        } else {
            ""
        };
        out += &format!(
            "| `{}` | {} | {causality} | {optional}{} |\n",
            generic.name(&q),
            q.unit,
            meaning(&q, "the port point")
        );
    }
    out += "\nThe ports of each unit, with the names as they appear in its modelDescription:\n";
    for role in &ROLES {
        out += "\n";
        out += &role_table(role);
    }
    out += "\n";
    out += END;
    out
}

/// `{prefix}port_{a,b,…}` for variables `names` of one port (`prefix` the role and a dot, or
/// nothing), one as itself, a long list by its first and last.
fn braced(prefix: &str, names: &[&String]) -> String {
    let Some(first) = names.first() else {
        return String::new();
    };
    let (port, _) = first.split_once('_').unwrap_or((first, ""));
    let suffixes: Vec<&str> = names
        .iter()
        .map(|n| n.split_once('_').map_or(n.as_str(), |(_, s)| s))
        .collect();
    match suffixes.as_slice() {
        [one] => format!("`{prefix}{port}_{one}`"),
        [first, .., last] if suffixes.len() > 4 => {
            format!("`{prefix}{port}_{first}` … `{port}_{last}`")
        }
        many => format!("`{prefix}{port}_{{{}}}`", many.join(",")),
    }
}

/// The table of docs/PORTS.md §3 between [`BEGIN`] and [`END`]: every link's connections,
/// motion down and effort up, the optional extensions apart, and the mud flow.
pub fn connections_markdown() -> String {
    let mut out = String::from(BEGIN);
    out += "\n| link | from (output) | to (input) | note |\n|---|---|---|---|\n";
    for link in &LINKS {
        let wires = link.wires();
        let mut name = link.name;
        for (motion, optional) in [(true, false), (false, false), (true, true), (false, true)] {
            let group: Vec<&Wire> = wires
                .iter()
                .filter(|w| w.from_upper == motion && w.quantity.extension.is_some() == optional)
                .collect();
            if group.is_empty() {
                continue;
            }
            let (from_role, to_role) = if motion {
                (link.upper.name, link.lower.name)
            } else {
                (link.lower.name, link.upper.name)
            };
            let from: Vec<&String> = group.iter().map(|w| &w.from).collect();
            let to: Vec<&String> = group.iter().map(|w| &w.to).collect();
            let note = if optional {
                "optional: where both declare it"
            } else {
                ""
            };
            out += &format!(
                "| {name} | {} | {} | {note} |\n",
                braced(&format!("{from_role}."), &from),
                braced(&format!("{to_role}."), &to)
            );
            name = "";
        }
    }
    let takers: Vec<String> = ROLES
        .iter()
        .filter(|r| r.mud_flow == MudFlow::Takes)
        .map(|r| format!("`{}.{MUD_FLOW}`", r.name))
        .collect();
    for giver in ROLES.iter().filter(|r| r.mud_flow == MudFlow::Gives) {
        out += &format!(
            "| mud flow | `{}.{MUD_FLOW}` | {} | where declared |\n",
            giver.name,
            takers.join(", ")
        );
    }
    out += "\n";
    out += END;
    out
}

/// The table of docs/PORTS.md §4.2 between [`BEGIN`] and [`END`]: each unit's port outputs
/// and the inputs they depend on at once (the declaration's `feedthrough`).
pub fn feedthrough_markdown() -> String {
    let mut out = String::from(BEGIN);
    out += "\n| unit | port output | depends at once on |\n|---|---|---|\n";
    for role in &ROLES {
        for end in role.ends() {
            let outputs: Vec<Quantity> = end
                .quantities()
                .into_iter()
                .filter(|q| q.extension.is_none() && end.direction(q) == Direction::Output)
                .collect();
            let mut rest = outputs.as_slice();
            while let Some(first) = rest.first() {
                let on = end.feedthrough(first);
                let same = rest.iter().take_while(|q| end.feedthrough(q) == on).count();
                let names: Vec<String> = rest[..same].iter().map(|q| end.name(q)).collect();
                let on = if on.is_empty() {
                    "nothing (state only)".to_string()
                } else {
                    braced("", &on.iter().collect::<Vec<_>>())
                };
                let names: Vec<&String> = names.iter().collect();
                out += &format!("| {} | {} | {on} |\n", role.name, braced("", &names));
                rest = &rest[same..];
            }
        }
    }
    out += "\n";
    out += END;
    out
}

/// The table of docs/PORTS.md §6.1 between [`BEGIN`] and [`END`]: the interface
/// linearisation's variables under the bit port's names.
pub fn linearisation_markdown() -> String {
    let mut out = String::from(BEGIN);
    out += "\n| variable | unit | meaning |\n|---|---|---|\n";
    for q in &LINEARISATION {
        let unit = match q.unit {
            "" | "1" => "—",
            u => u,
        };
        out += &format!(
            "| `{}` | {unit} | {} |\n",
            BITROCK_BIT.name(q),
            meaning(q, BITROCK_BIT.point)
        );
    }
    out += "\n";
    out += END;
    out
}

/// What docs/PORTS.md holds between its [`BEGIN`] and [`END`] marks, in order: §2's port
/// tables ([`markdown`]), §3's connections ([`connections_markdown`]), §4.2's feedthrough
/// ([`feedthrough_markdown`]) and §6.1's linearisation ([`linearisation_markdown`]).
pub fn blocks() -> [String; 4] {
    [
        markdown(),
        connections_markdown(),
        feedthrough_markdown(),
        linearisation_markdown(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_port_tables_in_docs_are_current() {
        let written = include_str!("../../../docs/PORTS.md");
        let found: Vec<String> = written
            .split(BEGIN)
            .skip(1)
            .filter_map(|rest| rest.split_once(END))
            .map(|(block, _)| format!("{BEGIN}{block}{END}"))
            .collect();
        assert!(
            found == blocks(),
            "docs/PORTS.md's tables of §2, §3, §4.2 and §6.1 are stale: put the four blocks `cargo run --release -p drillsim -- ports` prints in place of them"
        );
    }
}
