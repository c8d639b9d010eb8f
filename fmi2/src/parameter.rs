//! A unit's scalar parameters, each declared once: name (the FMU parameter and the key users
//! set), unit, meaning, physical range, whether it may change between steps, and the field of
//! the unit's configuration it is. The one table per unit feeds the unit's validation
//! ([`check`]), the FMU's variables ([`variables`]), the exported description and SSP (both
//! made from those variables) and the parameter reference in the docs ([`markdown`]). The
//! default is the configuration's `Default`, read through the same field, so it is written
//! once too.

use crate::model::Variable;
use crate::Shortest;

/// Where a parameter lives in the configuration `P`.
pub enum Field<P> {
    Real(fn(&mut P) -> &mut f64),
    Integer(fn(&mut P) -> &mut i32),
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
        }
    }

    /// Set it in `p` (an integer parameter takes `value` rounded; [`Parameter::check`] first).
    pub fn set(&self, p: &mut P, value: f64) {
        match self.field {
            Field::Real(f) => *f(p) = value,
            Field::Integer(f) => *f(p) = value.round() as i32,
        }
    }

    /// `value` is finite, inside the range and, for an integer parameter, whole. The message
    /// names the parameter, the value with its unit and the range.
    pub fn check(&self, value: f64) -> Result<(), String> {
        let whole = matches!(self.field, Field::Real(_)) || value.fract() == 0.0;
        if value.is_finite() && whole && value >= self.min && value <= self.max {
            return Ok(());
        }
        let unit = match self.unit {
            "" | "1" => String::new(),
            u => format!(" {u}"),
        };
        let kind = if whole { "" } else { " (a whole number)" };
        Err(format!(
            "parameter {} = {}{unit} is outside its physical range [{}, {}]{kind}",
            self.name,
            Shortest(value),
            Shortest(self.min),
            Shortest(self.max)
        ))
    }
}

/// Every parameter of `table` in `p` is inside its range; the error names the first that is
/// not. The unit's own validation adds what one value alone cannot say (one field against
/// another, the structure).
pub fn check<P: Clone>(table: &[Parameter<P>], p: &P) -> Result<(), String> {
    problems(table, p).into_iter().next().map_or(Ok(()), Err)
}

/// Every parameter of `table` in `p` that is outside its range, one message each.
pub fn problems<P: Clone>(table: &[Parameter<P>], p: &P) -> Vec<String> {
    let mut p = p.clone();
    table
        .iter()
        .filter_map(|spec| {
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
        out.push_str(&format!(
            "| `{}` | {} | {} | [{}, {}] | {} | {} |\n",
            spec.name,
            unit,
            Shortest(spec.get(&mut defaults)),
            bound(spec.min),
            bound(spec.max),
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
            check(&TABLE, &soft).unwrap_err(),
            "parameter stiffness = 999 N/m is outside its physical range [1000, inf]"
        );
        let nan = Params {
            stiffness: f64::NAN,
            ..good.clone()
        };
        assert!(check(&TABLE, &nan).unwrap_err().contains("stiffness = NaN"));
        let none = Params { blades: 0, ..good };
        assert!(check(&TABLE, &none).unwrap_err().contains("blades = 0 is"));
        assert!(TABLE[1]
            .check(2.5)
            .unwrap_err()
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
