//! Buckling limits of pipe lying on the low side of an inclined hole (docs/MODEL.md,
//! "Buckling limits"): the axial compression at which it first snakes along the low side
//! (sinusoidal, Dawson and Paslay 1984) and at which it coils into a helix (Chen, Lin and
//! Cheatham 1990, loading). The string unit is a soft string: it carries any compression
//! straight, so the depth profiles draw these limits beside its tension for the engineer to
//! read where real pipe would buckle.

/// What the limits of one stretch of pipe are made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pipe {
    /// Young's modulus E [Pa].
    pub youngs_modulus: f64,
    /// Outer and inner diameter [m].
    pub outer_diameter: f64,
    pub inner_diameter: f64,
    /// Buoyed weight per length w [N/m].
    pub buoyed_weight: f64,
    /// Inclination θ from vertical [rad].
    pub inclination: f64,
    /// Radial clearance r_c: hole radius less the pipe's outer radius [m].
    pub clearance: f64,
}

impl Pipe {
    /// Second moment of area of the annular section I = π (D⁴ − d⁴) / 64 [m⁴].
    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI / 64.0 * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4))
    }

    /// Dawson–Paslay sinusoidal buckling load F_s = 2 √(E I w sin θ / r_c) [N], a compression.
    /// 0 in a vertical hole (sin θ = 0: nothing holds the pipe on a side) and for a pipe
    /// without clearance (it cannot buckle).
    pub fn sinusoidal(&self) -> f64 {
        let lateral = self.buoyed_weight * self.inclination.sin().abs();
        if self.clearance <= 0.0 || lateral <= 0.0 {
            return 0.0;
        }
        2.0 * (self.youngs_modulus * self.second_moment() * lateral / self.clearance).sqrt()
    }

    /// Helical buckling load under increasing compression, Chen, Lin and Cheatham:
    /// F_h = 2√2 √(E I w sin θ / r_c) = √2 F_s [N].
    pub fn helical(&self) -> f64 {
        std::f64::consts::SQRT_2 * self.sinusoidal()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 5 in, 19.5 lb/ft drill pipe (ID 4.276 in) in an 8½ in hole at 90°, 10 ppg mud, worked
    /// by hand in field units: I = π/64 (5⁴ − 4.276⁴) = 14.27 in⁴; BF = 1 − 10/65.5 = 0.8473,
    /// w = 19.5 × 0.8473 / 12 = 1.3769 lbf/in; r_c = (8.5 − 5)/2 = 1.75 in; E = 30e6 psi.
    /// F_s = 2 √(30e6 × 14.27 × 1.3769 / 1.75) = 2 √(3.368e8) = 36 706 lbf ≈ 36.7 klbf;
    /// F_h = √2 F_s = 51.9 klbf. At 30° the lateral weight halves: F_s / √2 = 25.96 klbf.
    #[test]
    fn the_dawson_paslay_limit_of_5_in_pipe_in_an_8_half_in_hole_is_36_7_klbf() {
        let (inch, lbf, psi) = (0.0254, 4.448_221_615_260_5, 6_894.757_293_168);
        let foot = 12.0 * inch;
        let bf = 1.0 - 10.0 / 65.5;
        let pipe = Pipe {
            youngs_modulus: 30e6 * psi,
            outer_diameter: 5.0 * inch,
            inner_diameter: 4.276 * inch,
            buoyed_weight: 19.5 * bf * lbf / foot,
            inclination: 90f64.to_radians(),
            clearance: 1.75 * inch,
        };
        let i_in4 = pipe.second_moment() / inch.powi(4);
        assert!((i_in4 - 14.27).abs() < 0.01, "I = {i_in4} in⁴");
        let klbf = |n: f64| n / lbf / 1e3;
        let fs = klbf(pipe.sinusoidal());
        assert!((fs - 36.706).abs() < 0.02, "F_s = {fs} klbf");
        let fh = klbf(pipe.helical());
        assert!((fh - 51.91).abs() < 0.03, "F_h = {fh} klbf");
        let at_30 = Pipe {
            inclination: 30f64.to_radians(),
            ..pipe
        };
        let fs30 = klbf(at_30.sinusoidal());
        assert!((fs30 - 36.706 / 2f64.sqrt()).abs() < 0.02, "{fs30}");
        // Vertical, or no room to snake: no finite limit is given (0).
        let vertical = Pipe {
            inclination: 0.0,
            ..pipe
        };
        assert_eq!(vertical.sinusoidal(), 0.0);
        let tight = Pipe {
            clearance: 0.0,
            ..pipe
        };
        assert_eq!(tight.helical(), 0.0);
    }
}
