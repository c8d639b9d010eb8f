//! Quantities as an engineer reads them, in the unit system chosen (`--units`, `[simulation]
//! units`): the printed case and indicators. Inside, everything stays SI.

use quantity::System;

/// Formats SI values in one unit system.
#[derive(Debug, Clone, Copy, Default)]
pub struct Shown(pub System);

impl Shown {
    /// The system named `name` (`si`, `metric`, `field`; `None`: si).
    pub fn named(name: Option<&str>) -> Result<Shown, String> {
        let name = name.unwrap_or("si");
        System::from_name(name)
            .map(Shown)
            .ok_or_else(|| format!("units = \"{name}\": one of {}", System::NAMES.join(", ")))
    }

    /// `value` (in the SI unit `si`) in the system's unit, with `decimals` decimals:
    /// `"120.0 rpm"`, `"25.0 klbf"`. A unit the table does not know is shown as given.
    pub fn q(&self, value: f64, si: &str, decimals: usize) -> String {
        match self.0.unit_for(si) {
            Some(u) => format!("{:.decimals$} {}", u.from_si(value), label(u.name)),
            None => format!("{value:.decimals$} {si}"),
        }
    }

    /// `value` with `significant` significant digits (a flow rate reads 600.0 gpm or
    /// 0.03785 m³/s).
    pub fn qs(&self, value: f64, si: &str, significant: usize) -> String {
        let shown = self.0.unit_for(si).map_or(value, |u| u.from_si(value));
        let magnitude = if shown == 0.0 {
            0
        } else {
            shown.abs().log10().floor() as i64
        };
        let decimals = (significant as i64 - 1 - magnitude).max(0) as usize;
        self.q(value, si, decimals)
    }

    /// The interval `top`–`bottom` (SI unit `si`): `2000–2250 ft`.
    pub fn range(&self, top: f64, bottom: f64, si: &str, decimals: usize) -> String {
        let bottom = self.q(bottom, si, decimals);
        let top = self.0.unit_for(si).map_or(top, |u| u.from_si(top));
        format!("{top:.decimals$}–{bottom}")
    }

    /// A plot axis of SI unit `si`: the label of the unit shown and the factor from SI to it.
    pub fn axis(&self, si: &str) -> (String, f64) {
        match self.0.unit_for(si) {
            Some(u) => (label(u.name), 1.0 / u.factor),
            None => (si.to_string(), 1.0),
        }
    }

    /// A small length (a diameter, an offset): mm to 0.1 mm or in to 0.001 in.
    pub fn small(&self, metres: f64) -> String {
        let u = self.0.small_length();
        let decimals = if u.name == "in" { 3 } else { 1 };
        format!("{:.decimals$} {}", u.from_si(metres), u.name)
    }

    /// The dogleg severity `rad_per_m` as the system states it: °/30 m or °/100 ft.
    pub fn dogleg_severity(&self, rad_per_m: f64) -> String {
        match self.0 {
            System::Field => format!("{:.2}°/100 ft", rad_per_m.to_degrees() * 30.48),
            _ => format!("{:.2}°/30 m", rad_per_m.to_degrees() * 30.0),
        }
    }
}

/// A unit's name as printed: `kN·m`, `kg/m³`.
pub fn label(name: &str) -> String {
    name.replace('.', "·")
        .replace("m3", "m³")
        .replace("m2", "m²")
}

/// `0–40 s`.
pub fn span(t0: f64, t1: f64) -> String {
    format!("{}–{} s", trimmed_time(t0), trimmed_time(t1))
}

/// A time to 0.1 s, without a trailing `.0`.
pub fn trimmed_time(t: f64) -> String {
    let s = format!("{t:.1}");
    s.strip_suffix(".0").map_or(s.clone(), str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_read_in_each_system() {
        let (si, field) = (Shown(System::Si), Shown(System::Field));
        assert_eq!(si.q(4.0 * std::f64::consts::PI, "rad/s", 2), "12.57 rad/s");
        assert_eq!(
            Shown(System::Metric).q(4.0 * std::f64::consts::PI, "rad/s", 0),
            "120 rpm"
        );
        assert_eq!(field.q(111_205.540_381_512_5, "N", 1), "25.0 klbf");
        assert_eq!(si.q(1355.8, "N.m", 2), "1.36 kN·m");
        assert_eq!(field.q(2743.2, "m", 0), "9000 ft");
        assert_eq!(field.small(0.2159), "8.500 in");
        assert_eq!(si.small(0.2159), "215.9 mm");
        assert_eq!(field.qs(0.037_854_117_84, "m3/s", 4), "600.0 gpm");
        assert_eq!(si.qs(0.037_854_117_84, "m3/s", 4), "0.03785 m³/s");
        assert_eq!(field.range(609.6, 685.8, "m", 0), "2000–2250 ft");
        // 3°/100 ft is 2.95°/30 m.
        let bur = 3f64.to_radians() / 30.48;
        assert_eq!(field.dogleg_severity(bur), "3.00°/100 ft");
        assert_eq!(si.dogleg_severity(bur), "2.95°/30 m");
    }
}
