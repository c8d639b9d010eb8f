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
}
