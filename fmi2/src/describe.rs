//! The unit's variable table turned into a [`ModelDescription`]. The FMU (to check the GUID it
//! is instantiated with) and the exporter (to write `modelDescription.xml`) both call this, so
//! the two cannot disagree.

use model_description::{CoSimulation, DefaultExperiment, Kind, ModelDescription, ScalarVariable};

use crate::logger::CATEGORIES;
use crate::model::{Model, Value, Variable};
use crate::resources::{config_bytes, Experiment};

/// `generationTool` in every description.
pub const GENERATION_TOOL: &str = concat!("drillsim ", env!("CARGO_PKG_VERSION"));

/// Describe a model built from `config`, with start values read from `model` (a freshly built
/// instance) through the same accessors the FMU uses; `resource_content` is the configuration
/// file's bytes, which the GUID covers. The `DefaultExperiment` is the unit's built-in one.
pub fn describe<M: Model>(
    model: &mut M,
    variables: &[Variable<M>],
    resource_content: &[u8],
) -> Result<ModelDescription, String> {
    describe_with_experiment(model, variables, resource_content, None)
}

/// [`describe`] with the `DefaultExperiment` an export chose (the scenario's start, stop and
/// step); `None`: the unit's built-in one ([`crate::UnitInfo`]).
pub fn describe_with_experiment<M: Model>(
    model: &mut M,
    variables: &[Variable<M>],
    resource_content: &[u8],
    experiment: Option<&Experiment>,
) -> Result<ModelDescription, String> {
    let info = M::INFO;
    let experiment = experiment.copied().unwrap_or(Experiment {
        start_time: info.default_start,
        stop_time: info.default_stop,
        step_size: info.default_step,
    });
    experiment
        .check()
        .map_err(|e| format!("{}: {e}", info.model_identifier))?;
    let mut scalars = Vec::with_capacity(variables.len());
    for v in variables {
        let kind = match &v.value {
            Value::Real {
                unit,
                min,
                max,
                access,
            } => Kind::Real {
                unit: (!unit.is_empty()).then(|| unit.to_string()),
                min: *min,
                max: *max,
                start: *access(model),
            },
            Value::Integer { min, max, access } => Kind::Integer {
                min: *min,
                max: *max,
                start: *access(model),
            },
            Value::Boolean { access } => Kind::Boolean {
                start: *access(model),
            },
            Value::Enumeration { access } => {
                let value = access(model);
                Kind::Enumeration {
                    declared_type: value.enumeration_type(),
                    start: value.value(),
                }
            }
        };
        scalars.push(ScalarVariable {
            name: v.name.clone(),
            description: v.description.clone(),
            causality: v.causality,
            variability: v.variability,
            kind,
        });
    }
    let index_of = |name: &str| variables.iter().position(|v| v.name == name);
    let mut output_dependencies = Vec::new();
    for (i, v) in variables.iter().enumerate() {
        if v.causality != model_description::Causality::Output {
            continue;
        }
        let mut deps = Vec::with_capacity(v.depends_on.len());
        for name in &v.depends_on {
            deps.push(index_of(name).ok_or_else(|| {
                format!(
                    "output '{}' depends on '{name}', which is not a variable",
                    v.name
                )
            })?);
        }
        deps.sort_unstable();
        output_dependencies.push((i, deps));
    }
    let description = ModelDescription {
        model_name: info.model_name.to_string(),
        description: info.description.to_string(),
        generation_tool: GENERATION_TOOL.to_string(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        co_simulation: CoSimulation {
            model_identifier: info.model_identifier.to_string(),
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
            can_interpolate_inputs: false,
        },
        log_categories: CATEGORIES
            .iter()
            .map(|(n, d)| (n.to_string(), d.to_string()))
            .collect(),
        default_experiment: Some(DefaultExperiment {
            start_time: experiment.start_time,
            stop_time: experiment.stop_time,
            step_size: experiment.step_size,
        }),
        variables: scalars,
        output_dependencies,
        resource_content: resource_content.to_vec(),
    };
    description.validate().map_err(|e| e.to_string())?;
    Ok(description)
}

/// Build the model from a configuration and its inputs' start values, and describe it: what
/// the exporter calls. The GUID covers the configuration as the exporter writes it
/// ([`crate::resources::config_bytes`]); the start values are in the XML.
pub fn describe_config<M: Model>(
    config: &M::Config,
    input_starts: &[(String, f64)],
) -> Result<ModelDescription, String> {
    describe_config_with_experiment::<M>(config, input_starts, None)
}

/// [`describe_config`] with the experiment the exporter writes into the FMU's resources
/// ([`crate::resources::experiment_file_name`]); the binary describes itself with the same one.
pub fn describe_config_with_experiment<M: Model>(
    config: &M::Config,
    input_starts: &[(String, f64)],
    experiment: Option<&Experiment>,
) -> Result<ModelDescription, String> {
    let mut model = M::new(config)?;
    let variables = M::variables(config);
    set_input_starts(&mut model, &variables, input_starts)?;
    describe_with_experiment(&mut model, &variables, &config_bytes(config)?, experiment)
}

/// Give Real inputs their start values (after `Model::new`, before anything reads them).
pub fn set_input_starts<M: Model>(
    model: &mut M,
    variables: &[Variable<M>],
    input_starts: &[(String, f64)],
) -> Result<(), String> {
    for (name, value) in input_starts {
        let variable = variables.iter().find(|v| &v.name == name);
        let Some(Variable {
            causality: model_description::Causality::Input,
            value: Value::Real { access, .. },
            ..
        }) = variable
        else {
            return Err(format!(
                "input start value for '{name}': {} has no Real input of that name",
                M::INFO.model_identifier
            ));
        };
        if !value.is_finite() {
            return Err(format!("input start value {name} = {value} is not finite"));
        }
        *access(model) = *value;
    }
    Ok(())
}
