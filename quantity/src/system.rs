//! The unit system results are shown in: SI inside and on request, or what the rig floor reads.

use crate::{unit, Unit};

/// How quantities are shown (printed indicators, plot axes, an exported table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum System {
    /// SI: the FMUs' own units (rad/s, m, m³/s), forces and torques in kN and kN·m, the rate
    /// of penetration in m/h; an exported table in the FMUs' units unchanged.
    #[default]
    Si,
    /// Metric drilling units: rpm, kN, kN.m, m/h, bar, L/min, degrees.
    Metric,
    /// US oilfield units: ft, rpm, klbf, kft.lbf, ft/h, psi, ppg, gpm, degrees.
    Field,
}

/// For each SI unit shown otherwise: how SI, metric and field show it. SI shows forces in kN,
/// the rate of penetration in m/h and angles in degrees, as drilling reports do.
#[rustfmt::skip]
pub(crate) const SHOWN: &[(&str, &str, &str, &str)] = &[
    ("m", "m", "m", "ft"),
    ("N", "kN", "kN", "klbf"),
    ("N.m", "kN.m", "kN.m", "kft.lbf"),
    ("rad/s", "rad/s", "rpm", "rpm"),
    ("m/s", "m/h", "m/h", "ft/h"),
    ("Pa", "MPa", "bar", "psi"),
    ("kg/m3", "kg/m3", "kg/m3", "ppg"),
    ("m3/s", "m3/s", "L/min", "gpm"),
    ("rad", "deg", "deg", "deg"),
    ("kg", "kg", "t", "lbm"),
    ("m/s2", "m/s2", "gn", "gn"),
    ("W", "kW", "kW", "hp"),
    ("Pa.s", "Pa.s", "cP", "cP"),
    ("N/s", "kN/s", "kN/s", "klbf/s"),
];

impl System {
    pub const NAMES: [&'static str; 3] = ["si", "metric", "field"];

    pub fn from_name(name: &str) -> Option<System> {
        match name {
            "si" => Some(System::Si),
            "metric" => Some(System::Metric),
            "field" => Some(System::Field),
            _ => None,
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            System::Si => "si",
            System::Metric => "metric",
            System::Field => "field",
        }
    }

    /// The unit an SI quantity of unit `si` is shown in; `None` when `si` is no known unit.
    pub fn unit_for(&self, si: &str) -> Option<&'static Unit> {
        let own = unit(si)?;
        let shown = SHOWN.iter().find(|(s, ..)| unit(s) == Some(own));
        let name = match (self, shown) {
            (System::Si, Some((_, si, _, _))) => si,
            (System::Metric, Some((_, _, metric, _))) => metric,
            (System::Field, Some((_, _, _, field))) => field,
            _ => return Some(own),
        };
        unit(name)
    }

    /// A small length (a diameter, a lateral displacement, an orbit): mm or in.
    pub fn small_length(&self) -> &'static Unit {
        unit(if *self == System::Field { "in" } else { "mm" }).expect("defined")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn docs_units_md_is_current() {
        let written = include_str!("../../docs/UNITS.md");
        assert!(
            written == crate::markdown(),
            "docs/UNITS.md is stale: run `cargo run --release -p drillsim -- units > docs/UNITS.md`"
        );
    }

    #[test]
    fn each_system_shows_its_units_of_the_same_dimension() {
        for system in [System::Si, System::Metric, System::Field] {
            for (si, ..) in SHOWN {
                let own = unit(si).unwrap();
                let shown = system.unit_for(si).unwrap();
                assert_eq!(shown.dimension, own.dimension, "{si} in {system:?}");
            }
        }
        assert_eq!(System::Field.unit_for("N").unwrap().name, "klbf");
        assert_eq!(System::Metric.unit_for("rad/s").unwrap().name, "rpm");
        assert_eq!(System::Si.unit_for("rad/s").unwrap().name, "rad/s");
        assert_eq!(System::Si.unit_for("N").unwrap().name, "kN");
        // What has no field unit is shown in SI.
        assert_eq!(
            System::Field.unit_for("N.m.s/rad").unwrap().name,
            "N.m.s/rad"
        );
        assert!(System::Field.unit_for("furlong").is_none());
        for name in System::NAMES {
            assert_eq!(System::from_name(name).unwrap().name(), name);
        }
    }
}
