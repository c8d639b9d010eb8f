//! Why a configuration cannot describe a drill string: the one error type its parts' checks
//! (sections, survey, fluid, friction, agitator) report in.

use fmi2::Shortest;

/// Why a configuration cannot describe a drill string. Every variant names the field and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// Outside its declared range (`parameters::PARAMETERS`).
    #[error("{0}")]
    Parameter(fmi2::ParameterError),
    #[error("sections: the string has no sections")]
    NoSections,
    #[error("sections[{index}] ({name}).{field} = {}: {why}", Shortest(*value))]
    Section {
        index: usize,
        name: String,
        field: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error("survey: needs at least one station")]
    NoSurvey,
    #[error("survey[{index}].md = {} does not increase (previous station at {})", Shortest(*value), Shortest(*previous))]
    SurveyNotIncreasing {
        index: usize,
        value: f64,
        previous: f64,
    },
    #[error("survey[{index}]: dogleg {} rad from the previous station reverses the hole", Shortest(*dogleg))]
    SurveyReversal { index: usize, dogleg: f64 },
    #[error("survey[{index}].{field} = {value}: not finite")]
    SurveyNotFinite {
        index: usize,
        field: &'static str,
        value: f64,
    },
    #[error("survey ends at MD {} m, above the string's bottom at {} m", Shortest(*end), Shortest(*bottom))]
    SurveyTooShort { end: f64, bottom: f64 },
    #[error("{field} = {}: {why}", Shortest(*value))]
    Field {
        field: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error("the string needs an internal step of {} s, below the {} s the unit accepts (a 1e-4 s communication step would cost {} internal steps): {culprits}", Shortest(*step), Shortest(*floor), Shortest((1e-4 / step).ceil()))]
    TooStiff {
        step: f64,
        floor: f64,
        /// The parameters responsible, with their values and what each alone would allow.
        culprits: String,
    },
}

pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::Field {
            field,
            value,
            why: "must be finite and >= 0",
        })
    }
}
