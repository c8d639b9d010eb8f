//! The bit-performance table: ROP and TOB measured on a rectangular grid of WOB × rotary speed,
//! read bilinearly between the grid points and held at its edges (one exception, below).
//!
//! # Outside the grid
//!
//! - **Above the highest WOB, below the lowest speed and above the highest speed: clamped**
//!   (the value at the nearest edge, slope 0 across it). A measured table says nothing about
//!   the bit beyond the data, and extrapolating the last cell's slope can take ROP or TOB
//!   negative (a TOB falling with speed, extrapolated to twice the highest speed) or without
//!   bound (a steep last WOB cell); held edge values keep every output inside the range the user
//!   measured, never negative, and finite for any input. The unit flags it (`outside_table`)
//!   so the user sees when a run lives there and can extend the table.
//! - **Below the lowest WOB, if that is above 0: linear to 0 at WOB = 0.** The one point outside
//!   any table that is known is the unloaded bit: no weight, no cut, no torque. Clamping there
//!   would give a bit that barely touches the rock the full torque and ROP of the lowest
//!   measured WOB, a jump at every touchdown (a bouncing bit would chatter between 0 and that
//!   torque); the line to 0 keeps the loads continuous in the penetration. (Still flagged
//!   `outside_table`.)
//!
//! Bilinear, not a higher-order or smoothing fit: it goes through every measured point, never
//! overshoots the data between them (each value is a convex combination of the four corners),
//! and its derivatives, which the interface linearisation publishes, are the cell's slopes.

use serde::{Deserialize, Serialize};

/// ROP and TOB over a WOB × speed grid, SI: `rop[i][j]` and `tob[i][j]` belong to `wob[i]`,
/// `speed[j]`. Built by [`BitPerformance::from_csv`] or directly; [`BitPerformance::validate`]
/// says whether it is usable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BitPerformance {
    /// WOB axis [N], strictly increasing, ≥ 0.
    pub wob: Vec<f64>,
    /// Rotary speed axis [rad/s], strictly increasing, ≥ 0 (the table is read at |bit speed|).
    pub speed: Vec<f64>,
    /// Rate of penetration [m/s], ≥ 0: one row per WOB, one column per speed.
    pub rop: Vec<Vec<f64>>,
    /// Torque on bit [N·m], ≥ 0: one row per WOB, one column per speed.
    pub tob: Vec<Vec<f64>>,
}

/// Field units of the default table: kN, rpm, m/h, kN·m.
const KN: f64 = 1e3;
const RPM: f64 = std::f64::consts::PI / 30.0;
const M_PER_H: f64 = 1.0 / 3600.0;

impl Default for BitPerformance {
    /// The Yigit–Christoforou law with the thesis constants (fmu-bitrock's defaults: C1 =
    /// 1.35e-8, C2 = −1.9e-4 m/s, r_b = 0.0795 m, μ0 = 0.06, α = 2, β = γ = 1, ν = 0.01, ξ = 1,
    /// W_fs = 10 kN) in steady drilling at WOB 0, 50, 100, 150 kN and 0, 20, 60, 240 rpm,
    /// rounded to 4 significant digits (test `the_default_table_is_the_thesis_law_rounded`).
    /// A small table for tests and examples; a scenario gives its own.
    fn default() -> Self {
        let wob = [0.0, 50.0, 100.0, 150.0];
        let speed = [0.0, 20.0, 60.0, 240.0];
        #[rustfmt::skip]
        let rop_m_per_h = [
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 2.833, 5.407, 11.50],
            [0.0, 6.349, 11.50, 23.68],
            [0.0, 9.866, 17.59, 35.86],
        ];
        #[rustfmt::skip]
        let tob_knm = [
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 1.107, 0.8739, 0.7158],
            [0.0, 2.895, 2.249, 1.778],
            [0.0, 5.100, 3.939, 3.063],
        ];
        BitPerformance {
            wob: wob.iter().map(|w| w * KN).collect(),
            speed: speed.iter().map(|s| s * RPM).collect(),
            rop: rop_m_per_h
                .iter()
                .map(|row| row.iter().map(|r| r * M_PER_H).collect())
                .collect(),
            tob: tob_knm
                .iter()
                .map(|row| row.iter().map(|t| t * KN).collect())
                .collect(),
        }
    }
}

/// A value read from the table and its slopes there (0 across a clamped edge).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    pub value: f64,
    /// ∂/∂WOB [unit/N].
    pub d_wob: f64,
    /// ∂/∂speed [unit/(rad/s)].
    pub d_speed: f64,
}

/// Where a coordinate falls on an axis: the cell `index` (axis[index] ≤ x < axis[index + 1]),
/// the fraction `u` of the way through it, and whether x is inside the axis (outside, u is 0
/// or 1: the edge value, and the slope across the edge is 0).
#[derive(Debug, Clone, Copy)]
struct Cell {
    index: usize,
    fraction: f64,
    inside: bool,
}

/// The cell of `x` on `axis` (≥ 2 increasing values: [`BitPerformance::check_shape`]). A NaN `x`
/// gives a NaN fraction, so a NaN input makes NaN outputs (the step reports them), never a
/// panic.
fn cell(axis: &[f64], x: f64) -> Cell {
    let last = axis.len() - 1;
    if x < axis[0] {
        Cell {
            index: 0,
            fraction: 0.0,
            inside: false,
        }
    } else if x >= axis[last] {
        Cell {
            index: last - 1,
            fraction: 1.0,
            inside: false,
        }
    } else {
        let index = axis
            .partition_point(|&a| a <= x)
            .saturating_sub(1)
            .min(last - 1);
        Cell {
            index,
            fraction: (x - axis[index]) / (axis[index + 1] - axis[index]),
            inside: true,
        }
    }
}

/// (1 − u) a + u b: exactly a at u = 0 and exactly b at u = 1 (the grid values themselves).
fn lerp(a: f64, b: f64, u: f64) -> f64 {
    (1.0 - u) * a + u * b
}

impl BitPerformance {
    /// Rate of penetration [m/s] at `wob` [N] and `speed` [rad/s], with its slopes.
    pub fn rop(&self, wob: f64, speed: f64) -> Sample {
        self.sample(&self.rop, wob, speed)
    }

    /// Torque on bit [N·m] at `wob` [N] and `speed` [rad/s] (≥ 0: read it at |bit speed|),
    /// with its slopes.
    pub fn tob(&self, wob: f64, speed: f64) -> Sample {
        self.sample(&self.tob, wob, speed)
    }

    /// Whether (`wob`, `speed`) lies outside the measured grid (where the table is clamped, or
    /// taken to 0 below its lowest WOB).
    pub fn is_outside(&self, wob: f64, speed: f64) -> bool {
        let (w, s) = (&self.wob, &self.speed);
        wob < w[0] || wob > w[w.len() - 1] || speed < s[0] || speed > s[s.len() - 1]
    }

    /// The value at row `i`, read along the speed axis at `at`: (value, ∂/∂speed).
    fn along_speed(&self, m: &[Vec<f64>], i: usize, at: Cell) -> (f64, f64) {
        let row = &m[i];
        let (a, b) = (row[at.index], row[at.index + 1]);
        let slope = if at.inside {
            (b - a) / (self.speed[at.index + 1] - self.speed[at.index])
        } else {
            0.0
        };
        (lerp(a, b, at.fraction), slope)
    }

    /// Bilinear interpolation of `m` (a matrix of this grid's shape), clamped outside the grid
    /// but for the line to 0 below the lowest WOB (module docs).
    fn sample(&self, m: &[Vec<f64>], wob: f64, speed: f64) -> Sample {
        let along = cell(&self.speed, speed);
        let lowest = self.wob[0];
        if wob < lowest && lowest > 0.0 {
            let (v, dv) = self.along_speed(m, 0, along);
            let f = wob.max(0.0) / lowest;
            return Sample {
                value: f * v,
                d_wob: v / lowest,
                d_speed: f * dv,
            };
        }
        let across = cell(&self.wob, wob);
        let i = across.index;
        let (a, da) = self.along_speed(m, i, along);
        let (b, db) = self.along_speed(m, i + 1, along);
        let d_wob = if across.inside {
            (b - a) / (self.wob[i + 1] - self.wob[i])
        } else {
            0.0
        };
        Sample {
            value: lerp(a, b, across.fraction),
            d_wob,
            d_speed: lerp(da, db, across.fraction),
        }
    }

    /// The largest |∂ROP/∂WOB| anywhere in the table [m/(s·N)], the line below the lowest WOB
    /// included: between the speed columns the slope is a convex combination of theirs.
    pub fn max_rop_slope(&self) -> f64 {
        let mut max: f64 = 0.0;
        let lowest = self.wob[0];
        for j in 0..self.speed.len() {
            if lowest > 0.0 {
                max = max.max((self.rop[0][j] / lowest).abs());
            }
            for i in 0..self.wob.len() - 1 {
                let s = (self.rop[i + 1][j] - self.rop[i][j]) / (self.wob[i + 1] - self.wob[i]);
                max = max.max(s.abs());
            }
        }
        max
    }

    /// The most negative ∂ROP/∂WOB in the table [m/(s·N)] (0 if ROP never falls with WOB).
    pub fn min_rop_slope(&self) -> f64 {
        let mut min: f64 = 0.0;
        for j in 0..self.speed.len() {
            for i in 0..self.wob.len() - 1 {
                let s = (self.rop[i + 1][j] - self.rop[i][j]) / (self.wob[i + 1] - self.wob[i]);
                min = min.min(s);
            }
        }
        min
    }

    /// The lengths fit: at least 2 WOB values and 2 speeds, each matrix one row per WOB value
    /// and one column per speed. What [`BitPerformance::rop`] and [`BitPerformance::tob`] index
    /// by (checked again on a restored state: a damaged one must be refused, not panic).
    pub fn check_shape(&self) -> Result<(), String> {
        let (n, m) = (self.wob.len(), self.speed.len());
        if n < 2 || m < 2 {
            return Err(format!(
                "the bit-performance table has {n} WOB value(s) and {m} speed(s): it needs at least 2 of each (a 2 x 2 grid)"
            ));
        }
        for (name, matrix) in [("rop", &self.rop), ("tob", &self.tob)] {
            if matrix.len() != n {
                return Err(format!(
                    "the bit-performance table's {name} has {} rows, one per WOB value ({n}) expected",
                    matrix.len()
                ));
            }
            if let Some((i, row)) = matrix.iter().enumerate().find(|(_, r)| r.len() != m) {
                return Err(format!(
                    "the bit-performance table's {name} row {i} (WOB {} N) has {} values, one per speed ({m}) expected",
                    self.wob[i],
                    row.len()
                ));
            }
        }
        Ok(())
    }

    /// Usable as a law: the shape ([`BitPerformance::check_shape`]), every number finite, both
    /// axes strictly increasing and ≥ 0, every ROP and TOB ≥ 0. The message names the entry.
    pub fn validate(&self) -> Result<(), String> {
        self.check_shape()?;
        for (name, unit, axis) in [("wob", "N", &self.wob), ("speed", "rad/s", &self.speed)] {
            for (i, &x) in axis.iter().enumerate() {
                if !x.is_finite() || x < 0.0 {
                    return Err(format!(
                        "the bit-performance table's {name} axis value {i} is {x} {unit}: it must be finite and >= 0"
                    ));
                }
                if i > 0 && x <= axis[i - 1] {
                    return Err(format!(
                        "the bit-performance table's {name} axis is not strictly increasing: value {i} ({x} {unit}) follows {} {unit}",
                        axis[i - 1]
                    ));
                }
            }
        }
        for (name, unit, matrix) in [("rop", "m/s", &self.rop), ("tob", "N.m", &self.tob)] {
            for (i, row) in matrix.iter().enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    if !v.is_finite() || v < 0.0 {
                        return Err(format!(
                            "the bit-performance table's {name} at WOB {} N, speed {} rad/s is {v} {unit}: it must be finite and >= 0",
                            self.wob[i], self.speed[j]
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 3 table whose lowest WOB and lowest speed are above 0, with round numbers, so
    /// every value below is a hand computation.
    fn table() -> BitPerformance {
        BitPerformance {
            wob: vec![20e3, 60e3, 100e3],
            speed: vec![2.0, 6.0, 10.0],
            rop: vec![
                vec![1e-3, 2e-3, 3e-3],
                vec![3e-3, 5e-3, 6e-3],
                vec![4e-3, 8e-3, 9e-3],
            ],
            tob: vec![
                vec![1000.0, 900.0, 850.0],
                vec![3000.0, 2600.0, 2500.0],
                vec![5000.0, 4400.0, 4000.0],
            ],
        }
    }

    #[test]
    fn at_the_grid_points_the_table_is_exact() {
        let t = table();
        for (i, &w) in t.wob.iter().enumerate() {
            for (j, &s) in t.speed.iter().enumerate() {
                assert_eq!(t.rop(w, s).value, t.rop[i][j], "rop at ({w}, {s})");
                assert_eq!(t.tob(w, s).value, t.tob[i][j], "tob at ({w}, {s})");
            }
        }
        let d = BitPerformance::default();
        for (i, &w) in d.wob.iter().enumerate() {
            for (j, &s) in d.speed.iter().enumerate() {
                assert_eq!(d.rop(w, s).value, d.rop[i][j]);
                assert_eq!(d.tob(w, s).value, d.tob[i][j]);
            }
        }
    }

    #[test]
    fn between_the_grid_points_it_is_bilinear() {
        let t = table();
        // WOB 70 kN: a quarter of the way from 60 to 100 kN; speed 7 rad/s: a quarter from 6
        // to 10. Corners (60, 6) 2600, (60, 10) 2500, (100, 6) 4400, (100, 10) 4000 N·m:
        // at 60 kN 2600 + (2500 − 2600)/4 = 2575, at 100 kN 4400 + (4000 − 4400)/4 = 4300,
        // between them 2575 + (4300 − 2575)/4 = 3006.25 N·m.
        let tob = t.tob(70e3, 7.0);
        assert!((tob.value - 3006.25).abs() < 1e-9, "{tob:?}");
        // Slopes: ∂/∂WOB = (4300 − 2575)/40e3 = 0.043125 N·m/N; ∂/∂speed at 60 kN −25, at
        // 100 kN −100 N·m/(rad/s), a quarter of the way: −43.75.
        assert!((tob.d_wob - 0.043125).abs() < 1e-12, "{tob:?}");
        assert!((tob.d_speed + 43.75).abs() < 1e-9, "{tob:?}");
        // ROP at (40 kN, 4 rad/s), the middle of the first cell: the mean of its corners
        // (1 + 2 + 3 + 5)/4 = 2.75e-3 m/s.
        let rop = t.rop(40e3, 4.0);
        assert!((rop.value - 2.75e-3).abs() < 1e-15, "{rop:?}");
    }

    #[test]
    fn outside_the_grid_it_is_clamped_and_below_the_lowest_wob_it_goes_to_zero() {
        let t = table();
        // Above the highest WOB: the last row; beyond either end of the speed axis: the end
        // column; slope 0 across the clamped edge.
        let high = t.tob(150e3, 6.0);
        assert_eq!(high.value, 4400.0);
        assert_eq!(high.d_wob, 0.0);
        assert!(
            (high.d_speed + 100.0).abs() < 1e-9,
            "along the speed axis: {high:?}"
        );
        let fast = t.rop(60e3, 30.0);
        assert_eq!((fast.value, fast.d_speed), (6e-3, 0.0));
        let slow = t.rop(60e3, 0.5);
        assert_eq!((slow.value, slow.d_speed), (3e-3, 0.0));
        let corner = t.tob(1e9, 1e9);
        assert_eq!(corner.value, 4000.0);
        // Below the lowest WOB (20 kN): the line to 0 at WOB 0. At 5 kN and 4 rad/s, a
        // quarter of the first row's 950 N·m there.
        let low = t.tob(5e3, 4.0);
        assert!((low.value - 237.5).abs() < 1e-9, "{low:?}");
        assert!((low.d_wob - 950.0 / 20e3).abs() < 1e-12, "{low:?}");
        assert_eq!(t.tob(0.0, 4.0).value, 0.0);
        assert!(t.is_outside(5e3, 4.0) && t.is_outside(60e3, 11.0) && t.is_outside(60e3, 1.0));
        assert!(!t.is_outside(60e3, 6.0) && !t.is_outside(100e3, 10.0));
        // A NaN reads NaN, without a panic.
        assert!(t.tob(f64::NAN, 4.0).value.is_nan());
        assert!(t.tob(50e3, f64::NAN).value.is_nan());
    }

    #[test]
    fn the_largest_rop_slope_counts_the_line_below_the_lowest_wob() {
        let t = table();
        // Cells: (3 − 1)/40e3 = 5e-8, (5 − 2)/40e3 = 7.5e-8, … (8 − 5)/40e3 = 7.5e-8; the
        // line to 0: 3e-3/20e3 = 1.5e-7 at 10 rad/s, the largest.
        assert!((t.max_rop_slope() - 1.5e-7).abs() < 1e-20);
        assert_eq!(t.min_rop_slope(), 0.0);
    }

    #[test]
    fn a_bad_table_is_refused_naming_what_is_wrong() {
        let check = |t: BitPerformance, expect: &str| {
            let e = t.validate().unwrap_err();
            assert!(e.contains(expect), "{e}: want '{expect}'");
        };
        let base = table();
        check(
            BitPerformance {
                wob: vec![20e3],
                rop: vec![vec![1e-3, 2e-3, 3e-3]],
                tob: vec![vec![1.0, 2.0, 3.0]],
                ..base.clone()
            },
            "1 WOB value(s) and 3 speed(s)",
        );
        check(
            BitPerformance {
                wob: vec![20e3, 20e3, 100e3],
                ..base.clone()
            },
            "wob axis is not strictly increasing: value 1 (20000 N)",
        );
        check(
            BitPerformance {
                speed: vec![-1.0, 6.0, 10.0],
                ..base.clone()
            },
            "speed axis value 0 is -1 rad/s",
        );
        let mut t = base.clone();
        t.tob[1][2] = -5.0;
        check(t, "tob at WOB 60000 N, speed 10 rad/s is -5 N.m");
        let mut t = base.clone();
        t.rop[2][0] = f64::NAN;
        check(t, "rop at WOB 100000 N, speed 2 rad/s is NaN");
        let mut t = base.clone();
        t.rop[1].pop();
        check(t, "rop row 1 (WOB 60000 N) has 2 values");
        let mut t = base;
        t.tob.pop();
        check(t, "tob has 2 rows");
        BitPerformance::default().validate().unwrap();
    }
}
