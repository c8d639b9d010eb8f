//! A unit's scalar parameters, each declared once: name (the FMU parameter and the key users
//! set), unit, meaning, physical range, whether it may change between steps, and the field of
//! the unit's configuration it is. The one table per unit feeds the unit's validation
//! ([`check`]), the FMU's variables ([`variables`]), the exported description and SSP (both
//! made from those variables) and the parameter reference in the docs ([`markdown`]). The
//! default is the configuration's `Default`, read through the same field, so it is written
//! once too.

use model_description::EnumerationType;

use crate::enumeration::{EnumValue, Enumeration};
use crate::model::Variable;
use crate::Shortest;

/// Where a parameter lives in the configuration `P`.
pub enum Field<P> {
    Real(fn(&mut P) -> &mut f64),
    Integer(fn(&mut P) -> &mut i32),
    /// A Rust enum that is an FMI enumeration: the field, and its type (the enum's items).
    Enumeration {
        field: fn(&mut P) -> &mut dyn EnumValue,
        ty: fn() -> EnumerationType,
        type_name: &'static str,
    },
}

impl<P> Clone for Field<P> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<P> Copy for Field<P> {}

pub struct Parameter<P> {
    pub name: &'static str,
    /// SI unit as the FMU declares it ("1" dimensionless, "" for a compound unit the
    /// description spells out).
    pub unit: &'static str,
    pub description: &'static str,
    /// Physical range, inclusive (FMI 2.0 has no exclusive bound): a value outside is refused.
    pub min: f64,
    pub max: f64,
    /// May change between communication steps (the physics reads it at every evaluation).
    pub tunable: bool,
    pub field: Field<P>,
}

impl<P> Parameter<P> {
    /// A real parameter, fixed after initialization.
    pub const fn real(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        (min, max): (f64, f64),
        field: fn(&mut P) -> &mut f64,
    ) -> Self {
        Parameter {
            name,
            unit,
            description,
            min,
            max,
            tunable: false,
            field: Field::Real(field),
        }
    }

    /// An integer parameter (a count), fixed after initialization.
    pub const fn integer(
        name: &'static str,
        description: &'static str,
        (min, max): (i32, i32),
        field: fn(&mut P) -> &mut i32,
    ) -> Self {
        Parameter {
            name,
            unit: "",
            description,
            min: min as f64,
            max: max as f64,
            tunable: false,
            field: Field::Integer(field),
        }
    }

    /// An enumeration parameter, fixed after initialization: the field is a Rust enum `E`
    /// ([`Enumeration`]), whose items are the values it takes and what the description's
    /// `TypeDefinitions` lists. (`E` is named as well as the field because a table row is a
    /// constant, and a constant cannot wrap the field in a function of `E`;
    /// [`problems`] checks that the field is an `E`.)
    pub const fn enumeration<E: Enumeration>(
        name: &'static str,
        description: &'static str,
        field: fn(&mut P) -> &mut dyn EnumValue,
    ) -> Self {
        Parameter {
            name,
            unit: "",
            description,
            // The items are the range; min and max stay unbounded and unused.
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            tunable: false,
            field: Field::Enumeration {
                field,
                ty: E::declared_type,
                type_name: E::NAME,
            },
        }
    }

    /// The same parameter, settable between steps.
    pub const fn tunable(self) -> Self {
        Parameter {
            tunable: true,
            ..self
        }
    }

    /// Its value in `p`.
    pub fn get(&self, p: &mut P) -> f64 {
        match self.field {
            Field::Real(f) => *f(p),
            Field::Integer(f) => f64::from(*f(p)),
            Field::Enumeration { field, .. } => f64::from(field(p).value()),
        }
    }

    /// Set it in `p` (an integer parameter takes `value` rounded, an enumeration the item of
    /// that value; [`Parameter::check`] first: an enumeration keeps its variant if no item has
    /// the value).
    pub fn set(&self, p: &mut P, value: f64) {
        match self.field {
            Field::Real(f) => *f(p) = value,
            Field::Integer(f) => *f(p) = value.round() as i32,
            Field::Enumeration { field, .. } => {
                field(p).set_value(value.round() as i32);
            }
        }
    }

    /// An enumeration parameter's type with its items; `None` for a number.
    pub fn enumeration_type(&self) -> Option<EnumerationType> {
        match self.field {
            Field::Enumeration { ty, .. } => Some(ty()),
            _ => None,
        }
    }

    /// `value` is finite, inside the range and, for an integer parameter, whole; for an
    /// enumeration, an item's value. The error names the parameter, the value with its unit
    /// and the range (the items).
    pub fn check(&self, value: f64) -> Result<(), ParameterError> {
        let refused = |said: String| ParameterError {
            parameter: self.name,
            value,
            said,
        };
        if let Some(ty) = self.enumeration_type() {
            let item = (value.fract() == 0.0 && value.abs() <= f64::from(i32::MAX))
                .then(|| ty.item(value as i32))
                .flatten();
            return match item {
                Some(_) => Ok(()),
                None => Err(refused(format!(
                    " = {} is not an item of the enumeration {}; the items are {}",
                    Shortest(value),
                    ty.name,
                    ty.allowed()
                ))),
            };
        }
        let whole = matches!(self.field, Field::Real(_)) || value.fract() == 0.0;
        if value.is_finite() && whole && value >= self.min && value <= self.max {
            return Ok(());
        }
        let unit = match self.unit {
            "" | "1" => String::new(),
            u => format!(" {u}"),
        };
        let kind = if whole { "" } else { " (a whole number)" };
        Err(refused(format!(
            " = {}{unit} is outside its physical range [{}, {}]{kind}",
            Shortest(value),
            Shortest(self.min),
            Shortest(self.max)
        )))
    }
}

/// Why a unit cannot take a parameter's value: which parameter (its name in the table and the
/// FMU), the value, and what it may be. Displayed as `parameter <name> = <value> <unit> is
/// outside its physical range [min, max]` (or the enumeration's items); a caller that knows
/// the parameter by another name (a scenario key) says it with [`ParameterError::said`].
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterError {
    /// The parameter's name in its table.
    pub parameter: &'static str,
    /// The value refused (NaN for a field of the wrong enumeration type).
    pub value: f64,
    /// What follows the name: ` = <value> <unit> is outside …`.
    said: String,
}

impl ParameterError {
    /// What is wrong with the value, after the parameter's name: ` = -1 kg/m3 is outside its
    /// physical range [0, inf]`.
    pub fn said(&self) -> &str {
        &self.said
    }
}

impl std::fmt::Display for ParameterError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "parameter {}{}", self.parameter, self.said)
    }
}

impl std::error::Error for ParameterError {}

/// A unit's `Model::new` reports in text (the FMI logger's message): `?` says the error there.
impl From<ParameterError> for String {
    fn from(e: ParameterError) -> String {
        e.to_string()
    }
}

/// Every parameter of `table` in `p` is inside its range; the error names the first that is
/// not. The unit's own validation adds what one value alone cannot say (one field against
/// another, the structure).
pub fn check<P: Clone>(table: &[Parameter<P>], p: &P) -> Result<(), ParameterError> {
    problems(table, p).into_iter().next().map_or(Ok(()), Err)
}

/// Every parameter of `table` in `p` that is outside its range, one error each. (An
/// enumeration's value is always one of its items; here it is checked that the field is of
/// the type the row names.)
pub fn problems<P: Clone>(table: &[Parameter<P>], p: &P) -> Vec<ParameterError> {
    let mut p = p.clone();
    table
        .iter()
        .filter_map(|spec| {
            if let Field::Enumeration {
                field, type_name, ..
            } = spec.field
            {
                let actual = field(&mut p).enumeration_type().name;
                return (actual != type_name).then(|| ParameterError {
                    parameter: spec.name,
                    value: f64::NAN,
                    said: format!(
                        ": the table names the enumeration {type_name}, the field is a {actual}"
                    ),
                });
            }
            let value = spec.get(&mut p);
            spec.check(value).err()
        })
        .collect()
}

/// The FMU's parameter variables of `table`, reached in the model `M` through `config`.
pub fn variables<M: 'static, P: 'static>(
    table: &[Parameter<P>],
    config: fn(&mut M) -> &mut P,
) -> Vec<Variable<M>> {
    table
        .iter()
        .map(|spec| {
            let variable = match spec.field {
                Field::Real(f) => {
                    Variable::parameter(spec.name, spec.unit, spec.description, move |m: &mut M| {
                        f(config(m))
                    })
                    .range(spec.min, spec.max)
                }
                Field::Integer(f) => Variable::integer_parameter(
                    spec.name,
                    spec.description,
                    spec.min as i32,
                    spec.max as i32,
                    move |m: &mut M| f(config(m)),
                ),
                Field::Enumeration { field, .. } => Variable::enumeration_parameter(
                    spec.name,
                    spec.description,
                    move |m: &mut M| field(config(m)),
                ),
            };
            if spec.tunable {
                variable.tunable()
            } else {
                variable
            }
        })
        .collect()
}

/// The table as a Markdown table (name, unit, default, range, tunable, meaning), the defaults
/// read from `P::default()`.
pub fn markdown<P: Default>(table: &[Parameter<P>]) -> String {
    let mut defaults = P::default();
    let bound = |x: f64| {
        if x.is_finite() {
            Shortest(x).to_string()
        } else if x > 0.0 {
            "∞".to_string()
        } else {
            "−∞".to_string()
        }
    };
    let mut out = String::from(
        "| parameter | unit | default | range | tunable | meaning |\n|---|---|---|---|---|---|\n",
    );
    for spec in table {
        let unit = if spec.unit.is_empty() {
            "—"
        } else {
            spec.unit
        };
        let value = spec.get(&mut defaults);
        // An enumeration: the default as value and item name, the items as its range.
        let (default, range) = match spec.enumeration_type() {
            Some(ty) => {
                let name = ty.item(value as i32).map_or("?", |i| i.name.as_str());
                (
                    format!("{} (`{name}`)", Shortest(value)),
                    ty.items
                        .iter()
                        .map(|i| format!("{} `{}`", i.value, i.name))
                        .collect::<Vec<_>>()
                        .join(", "),
                )
            }
            None => (
                Shortest(value).to_string(),
                format!("[{}, {}]", bound(spec.min), bound(spec.max)),
            ),
        };
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            spec.name,
            unit,
            default,
            range,
            if spec.tunable { "yes" } else { "no" },
            spec.description.replace('|', "\\|"),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Default)]
    struct Params {
        stiffness: f64,
        blades: i32,
    }

    type P = Parameter<Params>;

    const TABLE: [P; 2] = [
        P::real("stiffness", "N/m", "A spring", (1e3, f64::INFINITY), |p| {
            &mut p.stiffness
        })
        .tunable(),
        P::integer("blades", "Blades", (1, 64), |p| &mut p.blades),
    ];

    #[test]
    fn a_value_outside_the_range_is_refused_by_name_with_its_unit() {
        let good = Params {
            stiffness: 1e3,
            blades: 64,
        };
        assert_eq!(check(&TABLE, &good), Ok(()));
        let soft = Params {
            stiffness: 999.0,
            ..good.clone()
        };
        assert_eq!(
            check(&TABLE, &soft).unwrap_err().to_string(),
            "parameter stiffness = 999 N/m is outside its physical range [1000, inf]"
        );
        let nan = Params {
            stiffness: f64::NAN,
            ..good.clone()
        };
        assert!(check(&TABLE, &nan)
            .unwrap_err()
            .to_string()
            .contains("stiffness = NaN"));
        let none = Params { blades: 0, ..good };
        assert!(check(&TABLE, &none)
            .unwrap_err()
            .to_string()
            .contains("blades = 0 is"));
        assert!(TABLE[1]
            .check(2.5)
            .unwrap_err()
            .said()
            .contains("(a whole number)"));
    }

    #[test]
    fn the_variables_and_the_docs_come_from_the_same_declaration() {
        let v = variables::<Params, Params>(&TABLE, |p: &mut Params| p);
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].name, "stiffness");
        assert_eq!(v[0].variability, crate::model::Variability::Tunable);
        assert_eq!(v[1].variability, crate::model::Variability::Fixed);
        let doc = markdown(&TABLE);
        assert!(
            doc.contains("| `stiffness` | N/m | 0 | [1000, ∞] | yes | A spring |"),
            "{doc}"
        );
        assert!(
            doc.contains("| `blades` | — | 0 | [1, 64] | no | Blades |"),
            "{doc}"
        );
    }
}
