//! The dimension of a unit: exponents of the SI base units FMI 2.0 names in `BaseUnit`.

/// Exponents of kg, m, s, A and rad (FMI 2.0 counts the radian as a base unit, so an angular
/// speed is not a frequency).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dimension {
    pub kg: i8,
    pub m: i8,
    pub s: i8,
    pub a: i8,
    pub rad: i8,
}

impl Dimension {
    pub const fn new(kg: i8, m: i8, s: i8, a: i8, rad: i8) -> Self {
        Dimension { kg, m, s, a, rad }
    }

    /// What a quantity of this dimension is, in words, for messages ("a length").
    pub fn noun(&self) -> &'static str {
        match (self.kg, self.m, self.s, self.a, self.rad) {
            (0, 1, 0, 0, 0) => "a length",
            (1, 1, -2, 0, 0) => "a force",
            (1, 2, -2, 0, 0) => "a torque (or energy)",
            (0, 0, -1, 0, 1) => "an angular speed",
            (0, 0, -1, 0, 0) => "a frequency",
            (0, 1, -1, 0, 0) => "a speed",
            (1, -1, -2, 0, 0) => "a pressure (or stress)",
            (1, -3, 0, 0, 0) => "a density",
            (0, 3, -1, 0, 0) => "a flow rate",
            (0, 0, 0, 0, 1) => "an angle",
            (0, 0, 1, 0, 0) => "a time",
            (1, 0, 0, 0, 0) => "a mass",
            (0, 1, -2, 0, 0) => "an acceleration",
            (1, 2, -3, 0, 0) => "a power",
            (0, 0, 0, 0, 0) => "a pure number",
            _ => "a quantity",
        }
    }
}
