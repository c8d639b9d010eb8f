//! The one place that turns a unit's variable table into FMI 2.0 `modelDescription.xml`.
//!
//! The `initial` attribute is derived from causality and variability (always a legal
//! combination of FMI 2.0 §2.2.7), units are declared in `UnitDefinitions` from their SI base
//! exponents, and the GUID is a name-based UUID of the description's own content, so it changes
//! exactly when the description changes.

mod number;
mod xml;

pub use number::Shortest;

/// FMI 2.0 `causality`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// FMI 2.0 `variability`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial`, derived from causality (see [`ScalarVariable::initial`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// The typed part of a scalar variable with its start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    Real {
        unit: Option<String>,
        min: Option<f64>,
        max: Option<f64>,
        start: f64,
    },
    Integer {
        min: Option<i32>,
        max: Option<i32>,
        start: i32,
    },
    Boolean {
        start: bool,
    },
    /// An FMI 2.0 enumeration: its type (written once into `TypeDefinitions`) and the item
    /// value it starts at. FMI 2.0 reads and writes it through fmi2GetInteger/fmi2SetInteger.
    Enumeration {
        declared_type: EnumerationType,
        start: i32,
    },
}

/// A `SimpleType` of `TypeDefinitions` with an `Enumeration`: the items a variable of this type
/// may take.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationType {
    pub name: String,
    pub description: String,
    pub items: Vec<EnumerationItem>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationItem {
    pub name: String,
    pub value: i32,
    pub description: String,
}

impl EnumerationType {
    /// The item of value `value`.
    pub fn item(&self, value: i32) -> Option<&EnumerationItem> {
        self.items.iter().find(|i| i.value == value)
    }

    /// The items as `0 (direct_on_line), 1 (variable_frequency)`, for messages.
    pub fn allowed(&self) -> String {
        self.items
            .iter()
            .map(|i| format!("{} ({})", i.value, i.name))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: Kind,
}

impl ScalarVariable {
    /// Parameters and inputs carry an exact start value (inputs have no `initial` attribute);
    /// everything else is calculated by the FMU and carries no start.
    pub fn initial(&self) -> Option<Initial> {
        match self.causality {
            Causality::Parameter => Some(Initial::Exact),
            Causality::Input => None,
            Causality::CalculatedParameter | Causality::Output | Causality::Local => {
                Some(Initial::Calculated)
            }
        }
    }

    /// Whether the XML carries this variable's start value.
    pub fn has_start(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }
}

/// `CoSimulation` capability flags. They must tell the truth about what the binary does.
#[derive(Debug, Clone, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    pub can_interpolate_inputs: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// One `Unknown` of `ModelStructure`: a 1-based index into `ModelVariables` and the 1-based
/// indices it depends on. `None` writes no `dependencies` attribute (depends on all knowns);
/// `Some(vec![])` writes `dependencies=""` (depends on none).
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub index: usize,
    pub dependencies: Option<Vec<usize>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub model_name: String,
    pub description: String,
    pub generation_tool: String,
    pub version: String,
    pub co_simulation: CoSimulation,
    /// Log categories with their descriptions, in the order the FMU declares them.
    pub log_categories: Vec<(String, String)>,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<ScalarVariable>,
    /// For each output: the inputs it depends on directly (by 0-based variable index).
    pub output_dependencies: Vec<(usize, Vec<usize>)>,
    /// The bytes of the resource file the binary reads at instantiation (its configuration).
    /// Not written into the XML, but covered by the GUID: a configuration edited after export
    /// (a section length, which changes no variable) no longer matches the description.
    pub resource_content: Vec<u8>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DescriptionError {
    #[error("variable '{0}' is declared twice")]
    DuplicateName(String),
    #[error("variable '{name}' has unit '{unit}', which has no SI definition here")]
    UnknownUnit { name: String, unit: String },
    #[error("variable '{name}': causality {causality:?} with variability {variability:?} is not allowed by FMI 2.0")]
    IllegalCombination {
        name: String,
        causality: Causality,
        variability: Variability,
    },
    #[error("variable '{name}': start value {} is not finite or outside [{}, {}]", Shortest(*start), min.map_or("-inf".into(), |m| Shortest(m).to_string()), max.map_or("inf".into(), |m| Shortest(m).to_string()))]
    BadStart {
        name: String,
        start: f64,
        min: Option<f64>,
        max: Option<f64>,
    },
    #[error("output '{output}' depends on '{input}', which is not an input")]
    BadDependency { output: String, input: String },
    #[error("enumeration type '{name}': {problem}")]
    BadEnumeration { name: String, problem: String },
    #[error(
        "variable '{name}': start value {start} is not an item of {declared_type} ({allowed})"
    )]
    BadItem {
        name: String,
        start: i32,
        declared_type: String,
        allowed: String,
    },
}

impl ModelDescription {
    /// Check what FMI 2.0 requires of the table.
    pub fn validate(&self) -> Result<(), DescriptionError> {
        let mut seen = std::collections::HashSet::new();
        for v in &self.variables {
            if !seen.insert(v.name.as_str()) {
                return Err(DescriptionError::DuplicateName(v.name.clone()));
            }
            use Causality as C;
            use Variability as V;
            let legal = match v.causality {
                C::Parameter | C::CalculatedParameter => {
                    matches!(v.variability, V::Fixed | V::Tunable)
                }
                C::Input | C::Output | C::Local => {
                    matches!(v.variability, V::Discrete | V::Continuous)
                }
            };
            let real_ok = !matches!(v.kind, Kind::Real { .. })
                || v.variability != V::Discrete
                || v.causality != C::Input;
            if !legal || !real_ok {
                return Err(DescriptionError::IllegalCombination {
                    name: v.name.clone(),
                    causality: v.causality,
                    variability: v.variability,
                });
            }
            if let Kind::Real {
                unit,
                min,
                max,
                start,
            } = &v.kind
            {
                if let Some(u) = unit {
                    if quantity::unit(u).is_none() {
                        return Err(DescriptionError::UnknownUnit {
                            name: v.name.clone(),
                            unit: u.clone(),
                        });
                    }
                }
                let outside = min.is_some_and(|m| *start < m) || max.is_some_and(|m| *start > m);
                if v.has_start() && (!start.is_finite() || outside) {
                    return Err(DescriptionError::BadStart {
                        name: v.name.clone(),
                        start: *start,
                        min: *min,
                        max: *max,
                    });
                }
            }
        }
        self.validate_enumerations()?;
        for (output, inputs) in &self.output_dependencies {
            for i in inputs {
                if self.variables.get(*i).map(|v| v.causality) != Some(Causality::Input) {
                    return Err(DescriptionError::BadDependency {
                        output: self.variables[*output].name.clone(),
                        input: self
                            .variables
                            .get(*i)
                            .map_or_else(|| format!("#{i}"), |v| v.name.clone()),
                    });
                }
            }
        }
        Ok(())
    }

    /// FMI 2.0 §2.2.3: item names and values unique within a type, a type name unique and no
    /// variable's name; here also one definition per name (the types are collected from the
    /// variables) and every start value an item.
    fn validate_enumerations(&self) -> Result<(), DescriptionError> {
        let bad = |ty: &EnumerationType, problem: String| DescriptionError::BadEnumeration {
            name: ty.name.clone(),
            problem,
        };
        let mut types: Vec<&EnumerationType> = Vec::new();
        for v in &self.variables {
            let Kind::Enumeration {
                declared_type: ty,
                start,
            } = &v.kind
            else {
                continue;
            };
            if ty.items.is_empty() {
                return Err(bad(ty, "has no items".into()));
            }
            for (k, item) in ty.items.iter().enumerate() {
                let before = &ty.items[..k];
                if before.iter().any(|i| i.name == item.name) {
                    return Err(bad(ty, format!("item name '{}' is given twice", item.name)));
                }
                if before.iter().any(|i| i.value == item.value) {
                    return Err(bad(ty, format!("item value {} is given twice", item.value)));
                }
            }
            if self.variables.iter().any(|w| w.name == ty.name) {
                return Err(bad(ty, "is also a variable's name".into()));
            }
            match types.iter().find(|t| t.name == ty.name) {
                Some(known) if *known != ty => {
                    return Err(bad(ty, "is defined twice, differently".into()));
                }
                Some(_) => {}
                None => types.push(ty),
            }
            if v.has_start() && ty.item(*start).is_none() {
                return Err(DescriptionError::BadItem {
                    name: v.name.clone(),
                    start: *start,
                    declared_type: ty.name.clone(),
                    allowed: ty.allowed(),
                });
            }
        }
        Ok(())
    }

    /// The enumeration types of the variables, each once, by name.
    pub fn enumeration_types(&self) -> Vec<&EnumerationType> {
        let mut types: std::collections::BTreeMap<&str, &EnumerationType> = Default::default();
        for v in &self.variables {
            if let Kind::Enumeration { declared_type, .. } = &v.kind {
                types
                    .entry(declared_type.name.as_str())
                    .or_insert(declared_type);
            }
        }
        types.into_values().collect()
    }

    /// The GUID: a name-based (v5) UUID of the XML written with an empty GUID followed by the
    /// resource content.
    pub fn guid(&self) -> String {
        let mut body = xml::write(self, "").into_bytes();
        body.extend_from_slice(&self.resource_content);
        let id = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, &body);
        format!("{{{id}}}")
    }

    /// The complete `modelDescription.xml`.
    pub fn to_xml(&self) -> String {
        xml::write(self, &self.guid())
    }

    /// `documentation/index.html`: what the unit is and every variable with unit and meaning.
    pub fn documentation_html(&self) -> String {
        xml::documentation(self)
    }
}
