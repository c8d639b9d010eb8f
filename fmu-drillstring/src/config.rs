//! What the scenario fixes about the string: sections, well path, fluid, friction, agitator.
//!
//! `Config::default()` is the thesis's default string (docs/MODEL.md §3.8, Appx C "Drillstring
//! dimensions", "Vertical/Curved/Horizontal drillstring portion constants") in its default well.

use serde::{Deserialize, Serialize};

use crate::agitator::AgitatorConfig;
pub use crate::error::ConfigError;
use crate::friction::FrictionConfig;
use crate::hydro::FluidConfig;
use crate::survey::{default_well, SurveyStation};
pub use fmi2::model::MIN_INTERNAL_STEP;

/// Elastic and inertial properties of the pipe steel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus [Pa]
    #[serde(deserialize_with = "quantity::de::pressure")]
    pub youngs_modulus: f64,
    /// shear modulus [Pa]
    #[serde(deserialize_with = "quantity::de::pressure")]
    pub shear_modulus: f64,
    /// density [kg/m³]
    #[serde(deserialize_with = "quantity::de::density")]
    pub density: f64,
}

impl Material {
    /// Appx C "Material properties".
    pub const STEEL: Material = Material {
        youngs_modulus: 2.11e11,
        shear_modulus: 8e10,
        density: 7860.0,
    };
}

impl Default for Material {
    fn default() -> Self {
        Material::STEEL
    }
}

/// Material damping of a section's springs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Damping {
    /// The thesis's form (Appx C): a damper R = r·Δx beside each spring, so the damping
    /// depends on the discretization. axial r [N·s/m²], torsional r [N·m·s/(rad·m)].
    #[serde(alias = "per_length")]
    PerLength { axial: f64, torsional: f64 },
    /// Kelvin–Voigt: R = τ·k for every spring, independent of the mesh. The loss factor at
    /// angular frequency ω is ω·τ. retardation time τ [s].
    #[serde(alias = "kelvin_voigt")]
    KelvinVoigt { retardation_time: f64 },
}

/// One string section, listed top down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// e.g. "kelly", "DP", "HWDP", "agitator"
    pub name: String,
    /// length [m]
    #[serde(deserialize_with = "quantity::de::length")]
    pub length: f64,
    /// outer diameter [m]
    #[serde(deserialize_with = "quantity::de::length")]
    pub outer_diameter: f64,
    /// inner diameter [m] (0 for solid)
    #[serde(deserialize_with = "quantity::de::length")]
    pub inner_diameter: f64,
    /// Steel (Appx C) when absent.
    #[serde(default)]
    pub material: Material,
    pub damping: Damping,
    /// number of lumped segments
    pub segments: usize,
}

impl Section {
    fn new(name: &str, length: f64, od: f64, id: f64, damping: Damping, segments: usize) -> Self {
        Section {
            name: name.to_string(),
            length,
            outer_diameter: od,
            inner_diameter: id,
            material: Material::STEEL,
            damping,
            segments,
        }
    }
}

/// Appx C material damping of kelly and drill pipe.
pub const DP_DAMPING: Damping = Damping::PerLength {
    axial: 2000.0,
    torsional: 100.0,
};
/// Appx C material damping of heavy-weight drill pipe (and the agitator sub).
pub const HWDP_DAMPING: Damping = Damping::PerLength {
    axial: 3000.0,
    torsional: 150.0,
};

/// Everything the scenario decides about the drill string.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// string sections from the top (quill) down to the BHA
    pub sections: Vec<Section>,
    /// survey stations, MD increasing; the string's top is at MD 0
    pub survey: Vec<SurveyStation>,
    /// wellbore radius [m] (Appx C 0.10)
    #[serde(deserialize_with = "quantity::de::length")]
    pub wellbore_radius: f64,
    /// gravitational acceleration [m/s²]
    #[serde(deserialize_with = "quantity::de::acceleration")]
    pub gravity: f64,
    pub fluid: FluidConfig,
    pub friction: FrictionConfig,
    pub agitator: AgitatorConfig,
    /// length from the string's bottom port down to the bit [m] (the BHA), used to place
    /// the agitator by its distance behind the bit
    #[serde(deserialize_with = "quantity::de::length")]
    pub bha_length: f64,
    /// internal integration step limit [s]; the step used is the smaller of this and the
    /// stability limit of the stick-slip elements (the links are implicit). 5e-3 s: longer
    /// than a 10 m segment's stick limit, so the communication step (accuracy) sets it
    #[serde(deserialize_with = "quantity::de::time")]
    pub max_internal_step: f64,
    /// stiffness [N/m] and damping [N·s/m] of the contact below the bottom port, for a unit
    /// there that publishes no interface linearisation (docs/PORTS.md §6.3: a vendor's
    /// bit–rock unit states its rock contact's); 0 and 0: its loads are held over the step
    pub bottom_contact_stiffness: f64,
    pub bottom_contact_damping: f64,
}

impl Default for Config {
    fn default() -> Self {
        let (dp_od, dp_id) = (0.101, 0.082);
        let (hw_od, hw_id) = (0.132, 0.060);
        let sections = vec![
            Section::new("kelly", 10.0, dp_od, dp_id, DP_DAMPING, 1),
            Section::new("DP vertical", 1300.0, dp_od, dp_id, DP_DAMPING, 6),
            Section::new("HWDP vertical", 390.0, hw_od, hw_id, HWDP_DAMPING, 3),
            Section::new("HWDP curved", 171.0, hw_od, hw_id, HWDP_DAMPING, 7),
            Section::new("DP curved", 289.0, dp_od, dp_id, DP_DAMPING, 13),
            Section::new("DP horizontal", 1520.0, dp_od, dp_id, DP_DAMPING, 15),
            // Appx C: the agitator sub has HWDP dimensions and damping
            Section::new("agitator", 9.0, hw_od, hw_id, HWDP_DAMPING, 1),
            Section::new("DP below agitator", 600.0, dp_od, dp_id, DP_DAMPING, 6),
        ];
        // docs/MODEL.md §4.8: bit 0.2 + motor 8 + collars 36 + sub 1 + DP 10 + sub 1
        let bha_length = 56.2;
        let string_length: f64 = sections.iter().map(|s| s.length).sum();
        Config {
            sections,
            survey: default_well(string_length + bha_length),
            wellbore_radius: 0.10,
            gravity: 9.81,
            fluid: FluidConfig::default(),
            friction: FrictionConfig::default(),
            agitator: AgitatorConfig::default(),
            bha_length,
            max_internal_step: 5e-3,
            bottom_contact_stiffness: 0.0,
            bottom_contact_damping: 0.0,
        }
    }
}

impl Config {
    /// Total string length [m].
    pub fn string_length(&self) -> f64 {
        self.sections.iter().map(|s| s.length).sum()
    }

    /// Total number of segments.
    pub fn segment_count(&self) -> usize {
        self.sections.iter().map(|s| s.segments).sum()
    }

    /// Checks every field; the error names the first bad one and its value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.problems().into_iter().next().map_or(Ok(()), Err)
    }

    /// Every problem of the configuration, each naming its field and value.
    pub fn problems(&self) -> Vec<ConfigError> {
        let mut problems: Vec<ConfigError> =
            fmi2::parameter::problems(&crate::parameters::PARAMETERS, self)
                .into_iter()
                .map(ConfigError::Parameter)
                .collect();
        if self.sections.is_empty() {
            problems.push(ConfigError::NoSections);
        }
        for (index, s) in self.sections.iter().enumerate() {
            let mut bad = |ok: bool, field, value, why| {
                if !ok {
                    problems.push(ConfigError::Section {
                        index,
                        name: s.name.clone(),
                        field,
                        value,
                        why,
                    });
                }
            };
            let positive = |v: f64| v.is_finite() && v > 0.0;
            let non_negative = |v: f64| v.is_finite() && v >= 0.0;
            bad(
                positive(s.length),
                "length",
                s.length,
                "must be finite and > 0",
            );
            bad(
                positive(s.outer_diameter),
                "outer_diameter",
                s.outer_diameter,
                "must be finite and > 0",
            );
            bad(
                non_negative(s.inner_diameter),
                "inner_diameter",
                s.inner_diameter,
                "must be finite and >= 0",
            );
            bad(
                s.outer_diameter > s.inner_diameter,
                "outer_diameter",
                s.outer_diameter,
                "must exceed inner_diameter",
            );
            bad(
                s.outer_diameter < 2.0 * self.wellbore_radius,
                "outer_diameter",
                s.outer_diameter,
                "must be smaller than the wellbore diameter",
            );
            bad(
                s.segments > 0,
                "segments",
                0.0,
                "needs at least one segment",
            );
            let m = &s.material;
            bad(
                positive(m.youngs_modulus),
                "material.youngs_modulus",
                m.youngs_modulus,
                "must be finite and > 0",
            );
            bad(
                positive(m.shear_modulus),
                "material.shear_modulus",
                m.shear_modulus,
                "must be finite and > 0",
            );
            bad(
                positive(m.density),
                "material.density",
                m.density,
                "must be finite and > 0",
            );
            match s.damping {
                Damping::PerLength { axial, torsional } => {
                    bad(
                        non_negative(axial),
                        "damping.axial",
                        axial,
                        "must be finite and >= 0",
                    );
                    bad(
                        non_negative(torsional),
                        "damping.torsional",
                        torsional,
                        "must be finite and >= 0",
                    );
                }
                Damping::KelvinVoigt { retardation_time } => bad(
                    non_negative(retardation_time),
                    "damping.retardation_time",
                    retardation_time,
                    "must be finite and >= 0",
                ),
            }
        }
        if self.survey.is_empty() {
            problems.push(ConfigError::NoSurvey);
        }
        for (index, st) in self.survey.iter().enumerate() {
            for (field, value) in [
                ("md", st.md),
                ("inclination", st.inclination),
                ("azimuth", st.azimuth),
            ] {
                if !value.is_finite() {
                    problems.push(ConfigError::SurveyNotFinite {
                        index,
                        field,
                        value,
                    });
                }
            }
            if index > 0 && st.md <= self.survey[index - 1].md {
                problems.push(ConfigError::SurveyNotIncreasing {
                    index,
                    value: st.md,
                    previous: self.survey[index - 1].md,
                });
            }
            if index > 0 {
                // a 180° turn between two stations has no unique minimum-curvature arc
                let t = |s: &SurveyStation| {
                    let (si, ci) = s.inclination.sin_cos();
                    [si * s.azimuth.cos(), si * s.azimuth.sin(), ci]
                };
                let dogleg = crate::survey::dogleg(t(&self.survey[index - 1]), t(st));
                if dogleg > std::f64::consts::PI - 1e-6 {
                    problems.push(ConfigError::SurveyReversal { index, dogleg });
                }
            }
        }
        if let Some(last) = self.survey.last() {
            let (end, bottom) = (last.md, self.string_length());
            if end < bottom {
                problems.push(ConfigError::SurveyTooShort { end, bottom });
            }
        }
        problems.extend(self.fluid.validate().err());
        problems.extend(self.friction.validate().err());
        problems.extend(self.agitator.validate().err());
        problems
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_has_the_thesis_segment_count() {
        let c = Config::default();
        assert_eq!(c.validate(), Ok(()));
        assert_eq!(c.segment_count(), 52);
        assert!((c.string_length() - 4289.0).abs() < 1e-9);
    }

    #[test]
    fn impossible_strings_are_refused_by_name() {
        let mut c = Config::default();
        c.sections[1].inner_diameter = 0.2;
        let e = c.validate().unwrap_err().to_string();
        assert!(
            e.contains("sections[1]") && e.contains("outer_diameter"),
            "{e}"
        );

        let mut c = Config::default();
        c.sections[2].segments = 0;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("sections[2]") && e.contains("segments"), "{e}");

        let mut c = Config::default();
        c.survey[2].md = 100.0;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("survey[2].md = 100"), "{e}");

        let mut c = Config::default();
        c.survey[3].inclination = -std::f64::consts::FRAC_PI_2;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("survey[3]") && e.contains("dogleg"), "{e}");

        let mut c = Config::default();
        c.sections[0].length = -1.0;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("sections[0] (kelly).length = -1"), "{e}");
    }

    #[test]
    fn config_round_trips_through_json() {
        let c = Config::default();
        let json = serde_json::to_string(&c).expect("serializes");
        let back: Config = serde_json::from_str(&json).expect("parses");
        assert_eq!(back, c);
    }
}
