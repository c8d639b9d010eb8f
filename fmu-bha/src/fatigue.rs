//! Section stresses at a joint and their fatigue: σ = M c / I at the outer fibre, the axial
//! stress, the torsional shear T c / J and von Mises; the rotating bending stress of four
//! fibres (0°, 90°, 180°, 270° round the section) counted by rainflow ([`crate::rainflow`])
//! into Miner's sum on a Basquin S–N curve with an endurance limit.
//!
//! Why fibres and not the moment: a pipe turning through a bend carries a steady moment, yet
//! every point of its surface goes from tension to compression once a revolution; that
//! alternation, not the moment's magnitude, is what fatigues it. Four fibres a quarter turn
//! apart see every reversal a rotating or sliding BHA puts on the section; the joint's damage
//! is the worst of them.

use serde::{Deserialize, Serialize};

use crate::body::BodyProps;
use crate::rainflow::{Cycle, Rainflow};

/// Basquin's S–N curve with an endurance limit: N_f = N_e (S_e / S_a)^m for a stress
/// amplitude S_a above S_e, no damage at or below it. No mean-stress correction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnCurve {
    /// S_e: amplitude below which a cycle does no damage [Pa].
    #[serde(deserialize_with = "quantity::de::pressure")]
    pub endurance_limit: f64,
    /// N_e: cycles to failure at the endurance limit [-].
    pub cycles_at_endurance: f64,
    /// m: the slope of log N against log S [-].
    pub exponent: f64,
}

impl Default for SnCurve {
    /// Illustrative values for a drill-collar body in air (100 MPa amplitude at 1e7 cycles,
    /// slope 5); a real assessment takes its connection's curve (API RP 7G-2, DNV-RP-C203).
    fn default() -> Self {
        SnCurve {
            endurance_limit: 100e6,
            cycles_at_endurance: 1e7,
            exponent: 5.0,
        }
    }
}

impl SnCurve {
    /// Cycles to failure at stress amplitude `amplitude` (∞ at or below the endurance limit).
    pub fn cycles_to_failure(&self, amplitude: f64) -> f64 {
        if amplitude <= self.endurance_limit {
            f64::INFINITY
        } else {
            self.cycles_at_endurance * (self.endurance_limit / amplitude).powf(self.exponent)
        }
    }

    /// Miner's damage of a counted range.
    pub fn damage(&self, c: &Cycle) -> f64 {
        c.count / self.cycles_to_failure(0.5 * c.range)
    }
}

/// The section a joint's stresses are taken in: the weaker (smaller I/c) of its two halves.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Section {
    /// c [m], A [m²], I [m⁴], J [m⁴]
    pub outer_radius: f64,
    pub area: f64,
    pub second_moment: f64,
    pub polar_moment: f64,
}

impl Section {
    pub fn of_joint(lower: &BodyProps, upper: &BodyProps) -> Self {
        let modulus = |p: &BodyProps| p.second_moment / p.outer_radius;
        let p = if modulus(lower) <= modulus(upper) {
            lower
        } else {
            upper
        };
        Section {
            outer_radius: p.outer_radius,
            area: p.area,
            second_moment: p.second_moment,
            polar_moment: p.polar_moment,
        }
    }
}

/// Stresses at the outer fibre [Pa].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stresses {
    /// M c / I.
    pub bending: f64,
    /// Axial force / A, tension positive.
    pub axial: f64,
    /// T c / J.
    pub torsional: f64,
    /// √((|σ_b| + |σ_a|)² + 3τ²): the fibre where bending and axial add.
    pub von_mises: f64,
}

/// Stresses from the bending moment magnitude, the axial force (compression +) and the torque.
pub fn stresses(s: &Section, bending_moment: f64, compression: f64, torque: f64) -> Stresses {
    let bending = bending_moment * s.outer_radius / s.second_moment;
    let axial = -compression / s.area;
    let torsional = torque * s.outer_radius / s.polar_moment;
    let normal = bending.abs() + axial.abs();
    Stresses {
        bending,
        axial,
        torsional,
        von_mises: (normal * normal + 3.0 * torsional * torsional).sqrt(),
    }
}

/// Rainflow and Miner's sum of a joint's four fibres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointFatigue {
    fibres: [Rainflow; 4],
    /// Damage of the closed cycles and of the open residue, per fibre.
    closed: [f64; 4],
    open: [f64; 4],
}

impl JointFatigue {
    /// Turns smaller than `gate` are not counted: with a gate at most twice the endurance
    /// limit they do no damage, and the gate keeps vibration noise off the counters.
    pub fn new(gate: f64) -> Self {
        JointFatigue {
            fibres: std::array::from_fn(|_| Rainflow::new(gate)),
            closed: [0.0; 4],
            open: [0.0; 4],
        }
    }

    /// One sample of the section: the bending moment in the section's own (body) frame
    /// (x, y), the axial stress (tension +) and σ per unit moment, c / I.
    pub fn sample(&mut self, sn: &SnCurve, moment: [f64; 2], axial: f64, c_over_i: f64) {
        let (mx, my) = (c_over_i * moment[0], c_over_i * moment[1]);
        // Fibre at angle ψ: σ = axial + (M_x sin ψ − M_y cos ψ) c / I.
        let fibre = [axial - my, axial + mx, axial + my, axial - mx];
        let counters = self
            .fibres
            .iter_mut()
            .zip(&mut self.closed)
            .zip(&mut self.open);
        for (((rf, closed), open), sigma) in counters.zip(fibre) {
            if rf.sample(sigma, &mut |c| *closed += sn.damage(&c)) {
                *open = 0.0;
                rf.residue(&mut |c| *open += sn.damage(&c));
            }
        }
    }

    /// Every fibre's counter within its stack ([`Rainflow::within_its_stack`]).
    pub fn within_its_stacks(&self) -> bool {
        self.fibres.iter().all(Rainflow::within_its_stack)
    }

    /// Miner's sum of the worst fibre so far (closed cycles plus the open halves).
    pub fn damage(&self) -> f64 {
        (0..4)
            .map(|k| self.closed[k] + self.open[k])
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_amplitude_rotating_bend_is_n_over_n_f() {
        // A steady 2 kN·m bend on a section turning 200 times: every fibre sees 200 cycles.
        let sn = SnCurve::default();
        let c_over_i = 1.0e5; // 200 MPa amplitude at 2 kN·m
        let mut f = JointFatigue::new(0.5 * sn.endurance_limit);
        let turns = 200;
        let per_turn = 64;
        for k in 0..=turns * per_turn {
            let phi = std::f64::consts::TAU * k as f64 / per_turn as f64;
            f.sample(&sn, [2e3 * phi.cos(), 2e3 * phi.sin()], -5e6, c_over_i);
        }
        let n_f = sn.cycles_to_failure(200e6);
        assert!((n_f - 1e7 / 32.0).abs() < 1e-6);
        let want = turns as f64 / n_f;
        // The open residue is at most one range of the last turn short.
        let err = (f.damage() - want) / want;
        eprintln!(
            "damage {:.6e}, N/N_f {want:.6e}, {:+.3} %",
            f.damage(),
            100.0 * err
        );
        assert!(err.abs() <= 0.5 / turns as f64 + 1e-9, "{err}");
        // Below the endurance limit nothing.
        let mut g = JointFatigue::new(0.0);
        for k in 0..1000 {
            let phi = k as f64 * 0.1;
            g.sample(&sn, [900.0 * phi.cos(), 900.0 * phi.sin()], 0.0, c_over_i);
        }
        assert_eq!(g.damage(), 0.0);
    }

    #[test]
    fn stresses_of_a_tube() {
        let p = BodyProps::cylinder(1.0, 0.1651, 0.0714, 7860.0, 0.3, None);
        let s = Section::of_joint(&p, &p);
        let st = stresses(&s, 10e3, 100e3, 5e3);
        assert_eq!(st.bending, 10e3 * p.outer_radius / p.second_moment);
        assert_eq!(st.axial, -100e3 / p.area);
        assert_eq!(st.torsional, 5e3 * p.outer_radius / p.polar_moment);
        let n = st.bending + 100e3 / p.area;
        assert!((st.von_mises - (n * n + 3.0 * st.torsional.powi(2)).sqrt()).abs() < 1e-6);
    }
}
