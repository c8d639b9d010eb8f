//! serde readers for configuration fields that hold a quantity: a field declares its
//! dimension once, `#[serde(deserialize_with = "quantity::de::length")]`, and then takes a
//! bare number (SI, as the unit's `resources/<id>.json` writes it) or text with a unit
//! (`"8.5 in"`). Writing is unchanged: an SI number.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};

/// Reads a number or a quantity into the SI unit `.0`.
struct Quantity(&'static str);

impl Visitor<'_> for Quantity {
    type Value = f64;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a number in {} or a quantity with its unit (\"8.5 in\")",
            self.0
        )
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        crate::parse(v, self.0).map_err(E::custom)
    }
}

/// A quantity in the SI unit `si` (`"m"`), for a unit this module has no reader of. Only a
/// human-readable format (TOML, JSON) may hold text; a binary one (the FMU state's postcard)
/// holds the number alone and cannot be asked what it holds.
pub fn quantity<'de, D: Deserializer<'de>>(d: D, si: &'static str) -> Result<f64, D::Error> {
    if d.is_human_readable() {
        d.deserialize_any(Quantity(si))
    } else {
        <f64 as serde::Deserialize>::deserialize(d)
    }
}

/// An optional quantity (`#[serde(default, deserialize_with = "quantity::de::optional::length")]`):
/// absent or null is `None` (a configuration written back by serde has `null` there).
pub fn optional_quantity<'de, D: Deserializer<'de>>(
    d: D,
    si: &'static str,
) -> Result<Option<f64>, D::Error> {
    struct Optional(&'static str);
    impl<'de> Visitor<'de> for Optional {
        type Value = Option<f64>;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(
                f,
                "nothing, a number in {} or a quantity with its unit",
                self.0
            )
        }
        fn visit_none<E: de::Error>(self) -> Result<Option<f64>, E> {
            Ok(None)
        }
        fn visit_unit<E: de::Error>(self) -> Result<Option<f64>, E> {
            Ok(None)
        }
        fn visit_some<D2: Deserializer<'de>>(self, d: D2) -> Result<Option<f64>, D2::Error> {
            quantity(d, self.0).map(Some)
        }
    }
    if d.is_human_readable() {
        d.deserialize_option(Optional(si))
    } else {
        <Option<f64> as serde::Deserialize>::deserialize(d)
    }
}

macro_rules! readers {
    ($($(#[$doc:meta])* $name:ident => $si:literal,)*) => {
        $(
            $(#[$doc])*
            pub fn $name<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
                quantity(d, $si)
            }
        )*
        /// The same readers for an `Option<f64>` field that is left out when absent
        /// (`#[serde(default, ...)]`).
        pub mod optional {
            use serde::de::Deserializer;
            $(
                pub fn $name<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
                    super::optional_quantity(d, $si)
                }
            )*
        }
    };
}

readers! {
    /// [m]
    length => "m",
    /// [N]
    force => "N",
    /// [N/s]: a load's rate of application
    force_rate => "N/s",
    /// [N.m]
    torque => "N.m",
    /// [rad/s]
    angular_speed => "rad/s",
    /// [m/s]
    speed => "m/s",
    /// [Pa]
    pressure => "Pa",
    /// [kg/m3]
    density => "kg/m3",
    /// [m3/s]
    flow_rate => "m3/s",
    /// [rad]
    angle => "rad",
    /// [s]
    time => "s",
    /// [kg]
    mass => "kg",
    /// [m/s2]
    acceleration => "m/s2",
    /// [Pa.s]
    viscosity => "Pa.s",
    /// [deg]: an angle whose bare number is in degrees, as survey sheets write them.
    degrees => "deg",
}

#[cfg(test)]
mod tests {
    #[derive(serde::Deserialize, Debug)]
    struct Hole {
        #[serde(deserialize_with = "super::length")]
        diameter: f64,
        #[serde(deserialize_with = "super::degrees")]
        inclination: f64,
    }

    #[test]
    fn a_field_takes_a_bare_number_or_a_quantity() {
        let h: Hole = toml::from_str("diameter = \"8.5 in\"\ninclination = \"0.5 rad\"").unwrap();
        assert!((h.diameter - 0.2159).abs() < 1e-15);
        assert!((h.inclination - 0.5f64.to_degrees()).abs() < 1e-12);
        let h: Hole = serde_json::from_str(r#"{"diameter": 0.2159, "inclination": 30}"#).unwrap();
        assert_eq!((h.diameter, h.inclination), (0.2159, 30.0));
    }

    #[derive(serde::Deserialize, Debug)]
    struct Bit {
        #[serde(default, deserialize_with = "super::optional::mass")]
        mass: Option<f64>,
    }

    #[test]
    fn an_optional_quantity_is_absent_null_a_number_or_a_quantity() {
        let mass = |json: &str| serde_json::from_str::<Bit>(json).unwrap().mass;
        assert_eq!(mass("{}"), None);
        assert_eq!(mass(r#"{"mass": null}"#), None);
        assert_eq!(mass(r#"{"mass": 68}"#), Some(68.0));
        let lb = toml::from_str::<Bit>("mass = \"150 lb\"")
            .unwrap()
            .mass
            .unwrap();
        assert!((lb - 150.0 * 0.453_592_37).abs() < 1e-12);
    }

    #[test]
    fn a_wrong_dimension_is_refused_at_its_key() {
        let e = toml::from_str::<Hole>("diameter = \"25 klbf\"\ninclination = 0").unwrap_err();
        let e = e.to_string();
        assert!(e.contains("diameter") || e.contains("line 1"), "{e}");
        assert!(
            e.contains("is a force (klbf), but a length (m) is expected"),
            "{e}"
        );
    }
}
