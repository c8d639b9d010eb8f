//! The units, each defined once from the SI by an exact definition.
//!
//! A name is written as FMI 2.0 and the Energistics unit dictionary (WITSML's) write units:
//! `.` for a product, `/` for a quotient, a power as a trailing digit (`N.m`, `kg/m3`,
//! `m3/s`). [`unit`] also reads the spellings people type (`kN·m`, `kg/m³`, `°`, `gal/min`).

use std::f64::consts::PI;

use crate::Dimension;

/// A unit: its name, its dimension and the SI value of one of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub dimension: Dimension,
    /// One of this unit in the coherent SI unit of its dimension (`ft` → 0.3048).
    pub factor: f64,
    /// Other spellings of the same unit.
    pub aliases: &'static [&'static str],
}

impl Unit {
    /// The value `v` of this unit in SI.
    pub fn to_si(&self, v: f64) -> f64 {
        v * self.factor
    }

    /// The SI value `v` in this unit.
    pub fn from_si(&self, v: f64) -> f64 {
        v / self.factor
    }
}

// The exact definitions everything else is made of.
/// International foot (1959).
const FT: f64 = 0.3048;
/// International inch.
const IN: f64 = 0.0254;
/// International avoirdupois pound (1959).
const LBM: f64 = 0.453_592_37;
/// Standard acceleration of gravity (CGPM 1901).
const GN: f64 = 9.806_65;
/// Pound-force: a pound under standard gravity.
const LBF: f64 = LBM * GN;
/// US gallon: 231 cubic inches.
const GAL: f64 = 231.0 * IN * IN * IN;
/// Oil barrel: 42 US gallons.
const BBL: f64 = 42.0 * GAL;
const MIN: f64 = 60.0;
const HOUR: f64 = 3600.0;
const DEG: f64 = PI / 180.0;
/// One revolution.
const REV: f64 = 2.0 * PI;

const fn dim(kg: i8, m: i8, s: i8, a: i8, rad: i8) -> Dimension {
    Dimension::new(kg, m, s, a, rad)
}

const fn u(name: &'static str, dimension: Dimension, factor: f64) -> Unit {
    Unit {
        name,
        dimension,
        factor,
        aliases: &[],
    }
}

const fn alias(
    name: &'static str,
    dimension: Dimension,
    factor: f64,
    aliases: &'static [&'static str],
) -> Unit {
    Unit {
        name,
        dimension,
        factor,
        aliases,
    }
}

const LENGTH: Dimension = dim(0, 1, 0, 0, 0);
const FORCE: Dimension = dim(1, 1, -2, 0, 0);
const TORQUE: Dimension = dim(1, 2, -2, 0, 0);
const ANGULAR_SPEED: Dimension = dim(0, 0, -1, 0, 1);
const SPEED: Dimension = dim(0, 1, -1, 0, 0);
const PRESSURE: Dimension = dim(1, -1, -2, 0, 0);
const DENSITY: Dimension = dim(1, -3, 0, 0, 0);
const FLOW: Dimension = dim(0, 3, -1, 0, 0);
const ANGLE: Dimension = dim(0, 0, 0, 0, 1);
const TIME: Dimension = dim(0, 0, 1, 0, 0);
const MASS: Dimension = dim(1, 0, 0, 0, 0);
const ACCELERATION: Dimension = dim(0, 1, -2, 0, 0);
const POWER: Dimension = dim(1, 2, -3, 0, 0);

#[rustfmt::skip]
static UNITS: &[Unit] = &[
    // The coherent SI units the FMUs declare (docs/PARAMETERS.md), factor 1.
    u("1", dim(0, 0, 0, 0, 0), 1.0),
    u("s", TIME, 1.0),
    u("m", LENGTH, 1.0),
    u("kg", MASS, 1.0),
    u("rad", ANGLE, 1.0),
    u("m/s", SPEED, 1.0),
    u("m/s2", ACCELERATION, 1.0),
    u("rad/s", ANGULAR_SPEED, 1.0),
    u("rad/s2", dim(0, 0, -2, 0, 1), 1.0),
    u("Hz", dim(0, 0, -1, 0, 0), 1.0),
    u("N", FORCE, 1.0),
    u("N.m", TORQUE, 1.0),
    u("N/m", dim(1, 0, -2, 0, 0), 1.0),
    u("N.s/m", dim(1, 0, -1, 0, 0), 1.0),
    u("N/s", dim(1, 1, -3, 0, 0), 1.0),
    u("N.s/m2", dim(1, -1, -1, 0, 0), 1.0),
    u("N.m/rad", dim(1, 2, -2, 0, -1), 1.0),
    u("N.m.s/rad", dim(1, 2, -1, 0, -1), 1.0),
    u("N.m.s/m", dim(1, 1, -1, 0, 0), 1.0),
    u("Pa", PRESSURE, 1.0),
    u("Pa.s", dim(1, -1, -1, 0, 0), 1.0),
    u("J", TORQUE, 1.0),
    u("W", POWER, 1.0),
    u("kg/m3", DENSITY, 1.0),
    u("kg.m2", dim(1, 2, 0, 0, 0), 1.0),
    u("m2", dim(0, 2, 0, 0, 0), 1.0),
    u("m3/s", FLOW, 1.0),
    u("1/m", dim(0, -1, 0, 0, 0), 1.0),
    u("1/s", dim(0, 0, -1, 0, 0), 1.0),
    u("m/N", dim(-1, 0, 2, 0, 0), 1.0),
    u("V", dim(1, 2, -3, -1, 0), 1.0),
    u("A", dim(0, 0, 0, 1, 0), 1.0),
    u("Ohm", dim(1, 2, -3, -2, 0), 1.0),
    u("H", dim(1, 2, -2, -2, 0), 1.0),
    u("Wb", dim(1, 2, -2, -1, 0), 1.0),
    // Length.
    u("mm", LENGTH, 1e-3),
    u("cm", LENGTH, 1e-2),
    u("km", LENGTH, 1e3),
    alias("in", LENGTH, IN, &["inch", "\""]),
    alias("ft", LENGTH, FT, &["foot", "feet", "'"]),
    // Force.
    u("kN", FORCE, 1e3),
    u("daN", FORCE, 10.0),
    u("MN", FORCE, 1e6),
    u("lbf", FORCE, LBF),
    alias("klbf", FORCE, 1e3 * LBF, &["kip"]),
    u("kgf", FORCE, GN),
    // Metric tonne-force, the "tonnes on bit" of many rigs.
    u("tf", FORCE, 1e3 * GN),
    // Force rate: a driller's WOB rate of application.
    u("kN/s", dim(1, 1, -3, 0, 0), 1e3),
    u("klbf/s", dim(1, 1, -3, 0, 0), 1e3 * LBF),
    // Torque.
    u("kN.m", TORQUE, 1e3),
    alias("ft.lbf", TORQUE, FT * LBF, &["lbf.ft"]),
    alias("kft.lbf", TORQUE, 1e3 * FT * LBF, &["klbf.ft", "ft.klbf"]),
    // Angular speed and angle.
    alias("rpm", ANGULAR_SPEED, REV / MIN, &["rev/min", "r/min"]),
    u("deg/s", ANGULAR_SPEED, DEG),
    // `dega` is the Energistics (WITSML) symbol of the degree.
    alias("deg", ANGLE, DEG, &["dega", "°", "degree", "degrees"]),
    // Speed (rate of penetration, block speed).
    u("m/h", SPEED, 1.0 / HOUR),
    u("m/min", SPEED, 1.0 / MIN),
    u("ft/h", SPEED, FT / HOUR),
    u("ft/min", SPEED, FT / MIN),
    u("ft/s", SPEED, FT),
    // Pressure and stress.
    u("kPa", PRESSURE, 1e3),
    u("MPa", PRESSURE, 1e6),
    u("GPa", PRESSURE, 1e9),
    u("bar", PRESSURE, 1e5),
    alias("psi", PRESSURE, LBF / (IN * IN), &["lbf/in2"]),
    alias("ksi", PRESSURE, 1e3 * LBF / (IN * IN), &["kpsi"]),
    // Density (mud weight).
    alias("g/cm3", DENSITY, 1e3, &["kg/L", "sg"]),
    alias("ppg", DENSITY, LBM / GAL, &["lbm/galUS", "lb/gal", "lbm/gal"]),
    alias("lbm/ft3", DENSITY, LBM / (FT * FT * FT), &["lb/ft3", "pcf"]),
    // Flow rate.
    u("L/s", FLOW, 1e-3),
    u("L/min", FLOW, 1e-3 / MIN),
    u("m3/min", FLOW, 1.0 / MIN),
    u("m3/h", FLOW, 1.0 / HOUR),
    alias("gpm", FLOW, GAL / MIN, &["galUS/min", "gal/min"]),
    u("bbl/min", FLOW, BBL / MIN),
    // Viscosity: the centipoise of mud reports.
    alias("cP", dim(1, -1, -1, 0, 0), 1e-3, &["cp", "mPa.s"]),
    // Frequency: a downhole recorder's sampling rate.
    u("kHz", dim(0, 0, -1, 0, 0), 1e3),
    // Time.
    u("ms", TIME, 1e-3),
    u("min", TIME, MIN),
    alias("h", TIME, HOUR, &["hr"]),
    // Mass.
    u("t", MASS, 1e3),
    alias("lbm", MASS, LBM, &["lb"]),
    // Acceleration: `gn`, the standard gravity in which shocks are counted.
    alias("gn", ACCELERATION, GN, &["g"]),
    // Power.
    u("kW", POWER, 1e3),
    // Mechanical horsepower: 550 ft·lbf/s.
    u("hp", POWER, 550.0 * FT * LBF),
];

/// The coherent SI unit of `dimension` (factor 1: `m`, `N`, `rad/s`), if the table has one.
pub fn si_unit(dimension: Dimension) -> Option<&'static Unit> {
    UNITS
        .iter()
        .find(|u| u.dimension == dimension && u.factor == 1.0)
}

/// Every unit known.
pub fn units() -> &'static [Unit] {
    UNITS
}

/// The unit named `name`, in any of its spellings: `·`, `⋅`, `*` or a space for the
/// product's `.`, `²`/`³` or `^2`/`^3` for the power.
pub fn unit(name: &str) -> Option<&'static Unit> {
    let name = normalised(name);
    UNITS
        .iter()
        .find(|u| u.name == name || u.aliases.contains(&name.as_str()))
}

fn normalised(name: &str) -> String {
    let name = name.trim();
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        match c {
            '·' | '⋅' | '*' | ' ' => {
                if !out.ends_with('.') {
                    out.push('.')
                }
            }
            '²' => out.push('2'),
            '³' => out.push('3'),
            '^' => {}
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn si(value: f64, name: &str) -> f64 {
        unit(name)
            .unwrap_or_else(|| panic!("{name} unknown"))
            .to_si(value)
    }

    #[test]
    fn oilfield_units_are_their_exact_definitions() {
        // Factors from the definitions' own arithmetic, written out here (NIST HB 44, App. C).
        assert_eq!(si(1.0, "ft"), 0.3048);
        assert_eq!(si(12.0, "in"), 12.0 * 0.0254);
        assert!((si(1.0, "lbf") - 4.448_221_615_260_5).abs() < 1e-12);
        assert!((si(1.0, "gpm") - 6.309_019_64e-5).abs() < 1e-13);
        assert!((si(1.0, "ppg") - 119.826_427_3).abs() < 1e-6);
        assert!((si(1.0, "psi") - 6_894.757_293_168).abs() < 1e-6);
        assert!((si(1.0, "kft.lbf") - 1_355.817_948_331_4).abs() < 1e-6);
        assert!((si(1.0, "bbl/min") - 0.158_987_294_928 / 60.0).abs() < 1e-12);
        assert!((si(60.0, "rpm") - 2.0 * PI).abs() < 1e-15);
        assert!((si(1.0, "hp") - 745.699_871_582_270_2).abs() < 1e-9);
    }

    #[test]
    fn spellings_people_type_are_read() {
        for (typed, name) in [
            ("kN·m", "kN.m"),
            ("kN m", "kN.m"),
            ("ft*lbf", "ft.lbf"),
            ("kg/m³", "kg/m3"),
            ("m^3/s", "m3/s"),
            ("°", "deg"),
            ("dega", "deg"),
            ("gal/min", "gpm"),
            ("lbm/galUS", "ppg"),
            ("kip", "klbf"),
            ("\"", "in"),
        ] {
            assert_eq!(unit(typed).map(|u| u.name), Some(name), "{typed}");
        }
        assert!(unit("furlong").is_none());
    }

    #[test]
    fn names_are_unique() {
        let mut names: Vec<&str> = UNITS
            .iter()
            .flat_map(|u| std::iter::once(u.name).chain(u.aliases.iter().copied()))
            .collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
    }
}
