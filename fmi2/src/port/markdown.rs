//! The port tables of docs/PORTS.md §2, made from the declaration ([`super::contract`]):
//! `drillsim ports` prints them, and a test keeps the file's copy current.

use super::contract::{
    End, Extension, Flow, MudFlow, Quantity, Role, Side, LINEARISATION, MOTION_TIME, MUD_FLOW,
    MUD_FLOW_UNIT, ROLES,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_port_tables_in_docs_are_current() {
        let written = include_str!("../../../docs/PORTS.md");
        let tables = written
            .split_once(BEGIN)
            .and_then(|(_, rest)| rest.split_once(END))
            .map(|(tables, _)| format!("{BEGIN}{tables}{END}"));
        assert!(
            tables.as_deref() == Some(markdown().as_str()),
            "docs/PORTS.md §2 is stale: put the output of `cargo run --release -p drillsim -- ports` in place of its tables"
        );
    }
}
