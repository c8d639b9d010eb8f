//! A unit's section of the scenario is the unit's own configuration, in the schema of its
//! `resources/<id>.json`: read over the unit's defaults, so a key left out keeps the unit's
//! documented default, inside a sub-table too (`[bha.mud_motor] mode` alone keeps the motor's
//! other values). What the scenario derives for the unit from other sections (the hole, the
//! mud, the string's friction) is refused in the section, with where it is set.

use serde::{de::DeserializeOwned, Serialize};

/// A key of a unit's configuration the scenario sets from elsewhere, and where.
pub struct Derived {
    /// Its path in the section (`a.b` inside sub-tables).
    pub key: &'static str,
    pub from: &'static str,
}

/// The configuration `C` that the section `at` (e.g. "bha") describes over `defaults` (the
/// unit's, or the scenario's where it chooses otherwise); every problem named by its key path.
pub fn read<C: Serialize + DeserializeOwned>(
    at: &str,
    section: toml::Table,
    defaults: C,
    derived: &[Derived],
) -> Result<C, Vec<String>> {
    let given: Vec<String> = derived
        .iter()
        .filter(|d| has(&section, d.key))
        .map(|d| format!("{at}.{}: set by {}, not here", d.key, d.from))
        .collect();
    if !given.is_empty() {
        return Err(given);
    }
    let defaults = match toml::Value::try_from(defaults) {
        Ok(toml::Value::Table(t)) => t,
        other => {
            return Err(vec![format!(
                "{at}: the unit's defaults are no table ({other:?})"
            )])
        }
    };
    let merged = toml::Value::Table(over(defaults, section));
    serde_path_to_error::deserialize(merged).map_err(|e| {
        let path = e.path().to_string();
        let key = if path == "." {
            at.to_string()
        } else {
            format!("{at}.{path}")
        };
        vec![format!("{key}: {}", e.into_inner())]
    })
}

/// `section` laid over `defaults`: a table into a table key by key, anything else replaces.
fn over(mut defaults: toml::Table, section: toml::Table) -> toml::Table {
    for (key, value) in section {
        let merged = match (defaults.remove(&key), value) {
            (Some(toml::Value::Table(d)), toml::Value::Table(s)) => toml::Value::Table(over(d, s)),
            (_, value) => value,
        };
        defaults.insert(key, merged);
    }
    defaults
}

/// A unit parameter's range error (`fmi2::Parameter::check`) said of the scenario key that
/// sets it: `<key> = <v> … (<unit> parameter <name>)`.
pub fn keyed(e: &fmi2::ParameterError, key: &str, unit: &str) -> String {
    format!("{key}{} ({unit} parameter {})", e.said(), e.parameter)
}

/// A TOML number as an f64 (an integer too); `None` for anything else.
pub fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Where the parameter `name` of the unit's `table` lives in its configuration `config`
/// (`motor.stator_resistance` for the top drive's `motor_stator_resistance`): the one key whose
/// value changes when the parameter is changed. The table declares each parameter once, by
/// its FMU name and its field; this finds the field's key without a second list of names.
pub fn key_of<C: Serialize + Clone>(
    table: &[fmi2::Parameter<C>],
    name: &str,
    config: &C,
) -> Option<String> {
    let spec = table.iter().find(|p| p.name == name)?;
    let mut changed = config.clone();
    let value = spec.get(&mut changed);
    let other = match spec.enumeration_type() {
        // Any other item: the field is an enum, written as the item's name.
        Some(ty) => ty
            .items
            .iter()
            .map(|i| f64::from(i.value))
            .find(|v| *v != value)?,
        None if value.is_finite() => value + 1.0 + value.abs(),
        None => 1.0,
    };
    spec.set(&mut changed, other);
    let before = toml::Value::try_from(config).ok()?;
    let after = toml::Value::try_from(&changed).ok()?;
    differs(&before, &after)
}

/// The path of the first leaf where `a` and `b` differ (`a.b`, `list[2].c`); none if equal.
fn differs(a: &toml::Value, b: &toml::Value) -> Option<String> {
    match (a, b) {
        (toml::Value::Table(a), toml::Value::Table(b)) => a.iter().find_map(|(k, x)| {
            let y = b.get(k)?;
            differs(x, y).map(|inner| {
                if inner.is_empty() {
                    k.clone()
                } else if inner.starts_with('[') {
                    format!("{k}{inner}")
                } else {
                    format!("{k}.{inner}")
                }
            })
        }),
        (toml::Value::Array(a), toml::Value::Array(b)) => {
            a.iter().zip(b).enumerate().find_map(|(i, (x, y))| {
                differs(x, y).map(|inner| match inner.as_str() {
                    "" => format!("[{i}]"),
                    _ if inner.starts_with('[') => format!("[{i}]{inner}"),
                    _ => format!("[{i}].{inner}"),
                })
            })
        }
        (a, b) if a != b => Some(String::new()),
        _ => None,
    }
}

/// The section holds `path` (`a.b`).
fn has(section: &toml::Table, path: &str) -> bool {
    let mut table = section;
    let mut keys = path.split('.').peekable();
    while let Some(key) = keys.next() {
        match (table.get(key), keys.peek()) {
            (None, _) => return false,
            (Some(_), None) => return true,
            (Some(toml::Value::Table(inner)), Some(_)) => table = inner,
            (Some(_), Some(_)) => return false,
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).expect("toml")
    }

    #[test]
    fn a_sub_table_keeps_the_units_other_defaults() {
        let c: fmu_bha::Config = read(
            "bha",
            table("[mud_motor]\nspeed = 20.0\n"),
            fmu_bha::Config::default(),
            &[],
        )
        .unwrap();
        let default = fmu_bha::Config::default();
        assert_eq!(c.mud_motor.speed, 20.0);
        assert_eq!(
            c.mud_motor.torque_per_speed,
            default.mud_motor.torque_per_speed
        );
        assert_eq!(c.components, default.components);
    }

    #[test]
    fn an_unknown_or_derived_key_is_named_by_its_path() {
        let e = read(
            "bha",
            table("[wall]\nstifness = 1.0\n"),
            fmu_bha::Config::default(),
            &[],
        )
        .unwrap_err();
        assert!(
            e[0].starts_with("bha.wall.stifness: unknown field `stifness`"),
            "{e:?}"
        );
        let derived = [Derived {
            key: "wall.stiffness",
            from: "the rock",
        }];
        let e = read(
            "bha",
            table("[wall]\nstiffness = 1.0\n"),
            fmu_bha::Config::default(),
            &derived,
        )
        .unwrap_err();
        assert_eq!(e, ["bha.wall.stiffness: set by the rock, not here"]);
    }

    #[test]
    fn a_parameter_is_found_by_its_field() {
        let td = fmu_topdrive::Params::default();
        let table = &fmu_topdrive::parameters::PARAMETERS;
        let key = |name| key_of(table, name, &td);
        assert_eq!(
            key("motor_stator_resistance").as_deref(),
            Some("motor.stator_resistance")
        );
        assert_eq!(key("motor_pole_pairs").as_deref(), Some("motor.pole_pairs"));
        assert_eq!(key("drive_mode").as_deref(), Some("drive_mode"));
        assert_eq!(key("control_mode").as_deref(), Some("control.mode"));
        assert_eq!(
            key("mud_flow_mean").as_deref(),
            Some("pumps.mean_flow_rate")
        );
        assert_eq!(key("no_such_parameter"), None);
        // Every row of every table this reads is found, each at its own key.
        let keys: Vec<String> = table.iter().filter_map(|p| key(p.name)).collect();
        assert_eq!(keys.len(), table.len());
        let mut unique = keys.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), keys.len());
    }

    /// Every real parameter of `table` whose unit has others of its dimension (ft for m, rpm
    /// for rad/s) takes a quantity in one of them at its scenario key; the problems.
    fn quantities_read<C: Serialize + serde::de::DeserializeOwned + Clone>(
        at: &str,
        table: &[fmi2::Parameter<C>],
        defaults: &C,
    ) -> Vec<String> {
        let mut problems = Vec::new();
        for spec in table
            .iter()
            .filter(|p| matches!(p.field, fmi2::parameter::Field::Real(_)))
        {
            let Some(own) = quantity::unit(spec.unit) else {
                continue;
            };
            let Some(other) = quantity::units()
                .iter()
                .find(|u| u.dimension == own.dimension && u.factor != own.factor)
            else {
                continue;
            };
            let key = key_of(table, spec.name, defaults).expect("found");
            let mut section = toml::Table::new();
            let mut inner = &mut section;
            let keys: Vec<&str> = key.split('.').collect();
            for k in &keys[..keys.len() - 1] {
                inner = inner
                    .entry(k.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .unwrap();
            }
            let text = format!("2 {}", other.name);
            inner.insert(
                keys[keys.len() - 1].to_string(),
                toml::Value::String(text.clone()),
            );
            match read(at, section, defaults.clone(), &[]) {
                Ok(mut c) => {
                    let got = spec.get(&mut c);
                    let want = own.from_si(other.to_si(2.0));
                    if (got - want).abs() > 1e-12 * want.abs() {
                        problems.push(format!("{at}.{key} = \"{text}\" read as {got}, not {want}"));
                    }
                }
                Err(e) => problems.push(format!("{at}.{key} = \"{text}\": {e:?}")),
            }
        }
        problems
    }

    #[test]
    fn every_parameter_with_a_dimension_takes_a_quantity_in_another_unit() {
        let mut problems = quantities_read(
            "top_drive",
            &fmu_topdrive::parameters::PARAMETERS,
            &fmu_topdrive::Params::default(),
        );
        problems.extend(quantities_read(
            "string",
            &fmu_drillstring::parameters::PARAMETERS,
            &fmu_drillstring::config::Config::default(),
        ));
        problems.extend(quantities_read(
            "bha",
            &fmu_bha::parameters::PARAMETERS,
            &fmu_bha::Config::default(),
        ));
        assert!(problems.is_empty(), "{}", problems.join("\n"));
    }
}
