//! The scenario layout from before the sections were the units' configurations, still read:
//! its keys are moved to where the unit has them, each converted as the exporter used to, so
//! an old file builds the same FMUs. A `[bha]` with `[[bha.component]]`, a `[string]` with
//! `[[string.section]]` and a `[rig]` are the old layout.

use toml::{Table, Value};

/// `material` of `section` with E spelled as the scenarios spell it, `young_modulus`, as the
/// units spell it (`youngs_modulus`); the other keys are the same.
pub fn material(section: &mut Table) {
    if let Some(Value::Table(m)) = section.get_mut("material") {
        if let Some(e) = m.remove("young_modulus") {
            m.insert("youngs_modulus".into(), e);
        }
    }
}

/// Moves the old layout's `[rig]` (`[rig.top_drive]`, `[rig.hoist]`, `[rig.pumps]`) to the top
/// drive's parameters (`[top_drive]`) and its command inputs (`[operation]`), merged into
/// whatever of those the document already has; a key given in both is refused, naming it
/// (a `--with rig.…` on a file of the new layout, or the other way round). Without `[rig]`,
/// nothing.
pub fn rig(doc: &mut Table) -> Result<(), Vec<String>> {
    let Some(Value::Table(mut rig)) = doc.remove("rig") else {
        return Ok(());
    };
    let mut part = |name: &str| match rig.remove(name) {
        Some(Value::Table(t)) => t,
        _ => Table::new(),
    };
    let (mut td, mut hoist, mut pumps) = (part("top_drive"), part("hoist"), part("pumps"));
    let mut top_drive = Table::new();
    let mut operation = Table::new();
    #[rustfmt::skip]
    moved(&mut td, &mut top_drive, &[
        ("drive", "drive_mode"),
        ("control", "control.mode"),
        ("stator_leakage_inductance", "motor.stator_leakage_inductance"),
        ("rotor_leakage_inductance", "motor.rotor_leakage_inductance"),
        ("magnetizing_inductance", "motor.magnetizing_inductance"),
        ("stator_resistance", "motor.stator_resistance"),
        ("rotor_resistance", "motor.rotor_resistance"),
        ("rotor_inertia", "motor.inertia"),
        ("rotor_damping", "motor.damping"),
        ("pole_pairs", "motor.pole_pairs"),
        ("supply_frequency", "motor.rated_frequency"),
        ("line_voltage", "motor.rated_voltage"),
    ]);
    #[rustfmt::skip]
    moved(&mut hoist, &mut top_drive, &[
        ("mode", "hoist_mode"),
        ("block_mass", "hoist.block_mass"),
        ("cable_stiffness", "hoist.cable_stiffness"),
    ]);
    #[rustfmt::skip]
    moved(&mut pumps, &mut top_drive, &[
        ("flow_rate_mean", "pumps.mean_flow_rate"),
        ("flow_rate_amplitude", "pumps.pulsation_amplitude"),
        ("flow_rate_frequency", "pumps.pulsation_frequency"),
    ]);
    moved(
        &mut td,
        &mut operation,
        &[("speed_setpoint", "speed_setpoint")],
    );
    #[rustfmt::skip]
    moved(&mut hoist, &mut operation, &[
        ("block_velocity", "block_velocity_setpoint"),
        ("wob_setpoint", "wob_setpoint"),
        ("rop_setpoint", "rop_setpoint"),
    ]);
    moved(&mut pumps, &mut operation, &[("on", "pumps_on")]);
    // What is left is no key of the old layout either: kept where it was, so the reader
    // refuses it by its old path.
    for (name, left) in [("top_drive", td), ("hoist", hoist), ("pumps", pumps)] {
        if !left.is_empty() {
            rig.insert(name.into(), Value::Table(left));
        }
    }
    if !rig.is_empty() {
        doc.insert("rig".into(), Value::Table(rig));
    }
    let mut twice = Vec::new();
    for (name, moved) in [("top_drive", top_drive), ("operation", operation)] {
        let into = doc
            .entry(name)
            .or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(into) = into {
            merge(name, into, moved, &mut twice);
        }
    }
    match twice.is_empty() {
        true => Ok(()),
        false => Err(twice),
    }
}

/// Each `(old, new)` key of `from` moved to its path `new` (`a.b`) in `to`.
fn moved(from: &mut Table, to: &mut Table, moves: &[(&str, &str)]) {
    for (old, new) in moves {
        if let Some(v) = from.remove(*old) {
            put(to, new, v);
        }
    }
}

/// `moved` into `into`, table by table; a key both give is named in `twice` (at `path`).
fn merge(path: &str, into: &mut Table, moved: Table, twice: &mut Vec<String>) {
    for (key, value) in moved {
        let at = format!("{path}.{key}");
        match (into.get_mut(&key), value) {
            (Some(Value::Table(inner)), Value::Table(value)) => merge(&at, inner, value, twice),
            (Some(_), _) => twice.push(format!(
                "{at} is given twice: in [{path}] and, in the old layout, in [rig]"
            )),
            (None, value) => {
                into.insert(key, value);
            }
        }
    }
}

/// Moves `[string]` of the old layout (`[[string.section]]`, one `[string.material]`, flat
/// friction pairs) to the drill-string unit's own keys; a section in the unit's layout is left
/// as it is.
pub fn string(section: &mut Table) {
    let Some(Value::Array(sections)) = section.remove("section") else {
        return;
    };
    // One material for the string: each section's, without the BHA's Poisson ratio.
    let mut material = match section.remove("material") {
        Some(Value::Table(m)) => m,
        _ => Table::new(),
    };
    material.remove("poisson_ratio");
    let sections = sections
        .into_iter()
        .map(|s| match s {
            Value::Table(mut s) => {
                for (old, new) in [("od", "outer_diameter"), ("id", "inner_diameter")] {
                    if let Some(v) = s.remove(old) {
                        s.insert(new.into(), v);
                    }
                }
                let damping = take(
                    &mut s,
                    &[
                        ("axial_damping", "axial"),
                        ("torsional_damping", "torsional"),
                    ],
                );
                if !damping.is_empty() {
                    s.insert(
                        "damping".into(),
                        Value::Table(Table::from_iter([(
                            "PerLength".to_string(),
                            Value::Table(damping),
                        )])),
                    );
                }
                if !material.is_empty() {
                    s.insert("material".into(), Value::Table(material.clone()));
                }
                Value::Table(s)
            }
            other => other,
        })
        .collect();
    section.insert("sections".into(), Value::Array(sections));
    let friction = section
        .entry("friction")
        .or_insert_with(|| Value::Table(Table::new()));
    if let Value::Table(f) = friction {
        // The old layout's default: rotation relieves the axial drag.
        f.entry("mode").or_insert(Value::String("combined".into()));
        let pair = |f: &mut Table, s: &str, k: &str| {
            take(f, &[(s, "static_coefficient"), (k, "kinetic_coefficient")])
        };
        let axial = pair(f, "axial_static", "axial_kinetic");
        let rotating = pair(f, "rotating_static", "rotating_kinetic");
        if !axial.is_empty() {
            f.insert("axial".into(), Value::Table(axial));
        }
        if !rotating.is_empty() {
            // The one pair of the combined mode is the rotating one.
            f.insert("combined".into(), Value::Table(rotating.clone()));
            f.insert("rotating".into(), Value::Table(rotating));
        }
        if let Some(v) = f.remove("in_vertical") {
            f.insert("vertical_section_friction".into(), v);
        }
    }
}

/// Moves `[bha]` of the old layout to the BHA unit's own keys; `pumps_mean_flow` is the
/// scenario's `rig.pumps.flow_rate_mean` (the old positive-displacement motor was given per
/// mean flow). A section in the unit's layout is left as it is.
pub fn bha(section: &mut Table, pumps_mean_flow: f64) -> Result<(), Vec<String>> {
    let Some(components) = section.remove("component") else {
        return Ok(());
    };
    let mut problems = Vec::new();
    for (old, new) in [
        ("wall_stiffness", "wall.stiffness"),
        ("wall_damping", "wall.damping"),
        (
            "wall_friction_static",
            "tangential_friction.static_coefficient",
        ),
        (
            "wall_friction_kinetic",
            "tangential_friction.kinetic_coefficient",
        ),
        ("contact_at_ends", "tube_contact_at_ends"),
        ("sensor", "sensors"),
    ] {
        if let Some(v) = section.remove(old) {
            put(section, new, v);
        }
    }
    // The old layout moved the mud with the BHA unless told otherwise.
    section.entry("added_mass").or_insert(Value::Boolean(true));
    let components = match components {
        Value::Array(list) => list
            .into_iter()
            .enumerate()
            .map(|(i, c)| match c {
                Value::Table(t) => Value::Table(component(i, t, &mut problems)),
                other => other,
            })
            .collect(),
        other => vec![other],
    };
    section.insert("components".into(), Value::Array(components));
    if let Some(Value::Table(motor)) = section.get_mut("mud_motor") {
        if let Err(e) = mud_motor(motor, pumps_mean_flow) {
            problems.push(e);
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

/// A stabiliser's flat keys and the unit's names for them in its blades.
const BLADE_KEYS: [(&str, &str); 6] = [
    ("blade_od", "diameter"),
    ("blade_length", "length"),
    ("blade_stiffness", "stiffness"),
    ("blade_damping", "damping"),
    ("blade_friction_static", "static_friction"),
    ("blade_friction_kinetic", "kinetic_friction"),
];
/// A sleeve's.
const SLEEVE_KEYS: [(&str, &str); 3] = [
    ("sleeve_od", "diameter"),
    ("sleeve_length", "length"),
    ("sleeve_bearing_friction", "bearing_friction"),
];

/// `[[bha.component]]` i: `od`/`id`, and `kind` with its flat `blade_*`/`sleeve_*` keys as the
/// unit's kind.
fn component(i: usize, mut c: Table, problems: &mut Vec<String>) -> Table {
    for (old, new) in [("od", "outer_diameter"), ("id", "inner_diameter")] {
        if let Some(v) = c.remove(old) {
            c.insert(new.into(), v);
        }
    }
    let name = c.get("name").and_then(Value::as_str).unwrap_or("?");
    let at = format!("bha.component[{i}] ({name})");
    let kind = c.remove("kind");
    let kind = kind.as_ref().map_or(Some("tube"), Value::as_str);
    let misplaced = |c: &Table, keys: &[(&str, &str)], kind: &str, what: &str| -> Vec<String> {
        keys.iter()
            .filter(|(old, _)| c.contains_key(*old))
            .map(|(old, _)| format!("{at}.{old}: only a kind = \"{kind}\" has {what}"))
            .collect()
    };
    if kind != Some("stabiliser") {
        problems.extend(misplaced(&c, &BLADE_KEYS, "stabiliser", "blades"));
    }
    if kind != Some("sleeve") {
        problems.extend(misplaced(&c, &SLEEVE_KEYS, "sleeve", "a sleeve"));
    }
    let blades = take(&mut c, &BLADE_KEYS);
    let sleeve = take(&mut c, &SLEEVE_KEYS);
    let tagged = |variant: &str, fields: Table| {
        Value::Table(Table::from_iter([(
            variant.to_string(),
            Value::Table(fields),
        )]))
    };
    match kind {
        Some("tube") => {}
        Some("stabiliser") if blades.contains_key("diameter") && blades.contains_key("length") => {
            c.insert("kind".into(), tagged("Stabiliser", blades));
        }
        Some("stabiliser") => problems.push(format!(
            "{at}: a stabiliser needs blade_od and blade_length"
        )),
        Some("sleeve") if sleeve.len() == SLEEVE_KEYS.len() => {
            c.insert("kind".into(), tagged("Sleeve", sleeve));
        }
        Some("sleeve") => problems.push(format!(
            "{at}: a sleeve needs sleeve_od, sleeve_length and sleeve_bearing_friction"
        )),
        other => problems.push(format!(
            "{at}.kind = {}: must be \"tube\", \"stabiliser\" or \"sleeve\"",
            other.map_or("?".to_string(), |k| format!("\"{k}\""))
        )),
    }
    c
}

/// The keys of `c` named in `keys` (old → new), removed from it, under their new names.
fn take(c: &mut Table, keys: &[(&str, &str)]) -> Table {
    keys.iter()
        .filter_map(|(old, new)| c.remove(*old).map(|v| (new.to_string(), v)))
        .collect()
}

/// `[bha.mud_motor]`: angles in degrees, the rotor as a sub-table, the motor's speed per
/// torque; the unit has radians, `rotor_*` keys and its torque and speed per flow.
fn mud_motor(m: &mut Table, pumps_mean_flow: f64) -> Result<(), String> {
    for key in ["bend_angle", "toolface"] {
        if let Some(deg) = m.get(key).and_then(crate::section::number) {
            m.insert(key.into(), Value::Float(deg.to_radians()));
        }
    }
    // The old exporter set the bend's position whether given or not.
    m.entry("bend_position").or_insert(Value::Float(0.0));
    if let Some(Value::Table(rotor)) = m.remove("rotor") {
        for (key, v) in rotor {
            let key = if key == "power_section_length" {
                key
            } else {
                format!("rotor_{key}")
            };
            m.insert(key, v);
        }
    }
    let drop = m.remove("speed_drop_per_torque");
    let pdm = matches!(
        m.get("mode").and_then(Value::as_str),
        Some("positive_displacement" | "Pdm")
    );
    if pdm {
        let drop = drop
            .as_ref()
            .and_then(crate::section::number)
            .unwrap_or(0.0);
        let flow = pumps_mean_flow;
        let speed = m
            .get("speed")
            .and_then(crate::section::number)
            .unwrap_or(0.0);
        if !(flow > 0.0 && drop > 0.0) {
            return Err(format!(
                "bha.mud_motor: a positive-displacement motor needs rig.pumps.flow_rate_mean > 0 (is {flow}) and speed_drop_per_torque > 0 (is {drop})"
            ));
        }
        m.insert("speed_per_flow".into(), Value::Float(speed / flow));
        m.insert("torque_per_speed".into(), Value::Float(1.0 / drop));
    }
    Ok(())
}

/// Put `v` at `path` (`a.b`) in `t`, making the tables on the way.
fn put(t: &mut Table, path: &str, v: Value) {
    match path.split_once('.') {
        None => {
            t.insert(path.into(), v);
        }
        Some((head, rest)) => {
            let inner = t.entry(head).or_insert_with(|| Value::Table(Table::new()));
            if let Value::Table(inner) = inner {
                put(inner, rest, v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;

    const OLD: &str = include_str!("../tests/data/septimus-directional-old-layout.toml");
    const NEW: &str = include_str!("../../scenarios/septimus-directional.toml");

    #[test]
    fn the_old_layout_reads_as_the_units_own() {
        // Stabilisers, a bend in degrees, a rotor table, a sensor, the fatigue curve; one
        // string material, flat friction pairs and per-length damping; the rig's three tables.
        let old = Scenario::parse(OLD).expect("old layout");
        let new = Scenario::parse(NEW).expect("unit layout");
        assert_eq!(old.bha, new.bha);
        assert_eq!(old.string, new.string);
        // `[rig]`: the top drive's parameters and its command inputs.
        assert_eq!(old.top_drive, new.top_drive);
        assert_eq!(old.operation, new.operation);
        assert_eq!(old.bha.mud_motor.bend_angle, 1.5f64.to_radians());
    }

    #[test]
    fn the_old_layouts_mistakes_are_named_with_its_keys() {
        let bad = OLD.replacen(
            "name = \"MWD collars\"",
            "name = \"MWD collars\"\nblade_od = 0.19",
            1,
        );
        let e = Scenario::parse(&bad).unwrap_err();
        assert!(
            e.contains(
                "bha.component[3] (MWD collars).blade_od: only a kind = \"stabiliser\" has blades"
            ),
            "{e}"
        );
        let bad = OLD.replacen("blade_length = 0.4\n", "", 1);
        let e = Scenario::parse(&bad).unwrap_err();
        assert!(e.contains("bha.component[2] (near-bit stabiliser): a stabiliser needs blade_od and blade_length"), "{e}");
        let pdm = OLD.replacen(
            "mode = \"constant_speed\"",
            "mode = \"positive_displacement\"",
            1,
        );
        let e = Scenario::parse(&pdm).unwrap_err();
        assert!(e.contains("speed_drop_per_torque > 0 (is 0)"), "{e}");
    }
}
