//! Tridiagonal linear systems, for the implicit link damping of the string.

use serde::{Deserialize, Serialize};

/// A tridiagonal system held for reuse; solved in place by the Thomas algorithm (the matrices
/// here are diagonally dominant, so no pivoting is needed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Tridiagonal {
    pub lower: Vec<f64>,
    pub diag: Vec<f64>,
    pub upper: Vec<f64>,
    pub rhs: Vec<f64>,
}

impl Tridiagonal {
    pub fn new(n: usize) -> Self {
        Tridiagonal {
            lower: vec![0.0; n],
            diag: vec![0.0; n],
            upper: vec![0.0; n],
            rhs: vec![0.0; n],
        }
    }

    /// Writes the solution into `out`; overwrites `diag` and `rhs`.
    pub fn solve(&mut self, out: &mut [f64]) {
        let n = self.diag.len();
        for i in 1..n {
            let m = self.lower[i] / self.diag[i - 1];
            self.diag[i] -= m * self.upper[i - 1];
            self.rhs[i] -= m * self.rhs[i - 1];
        }
        out[n - 1] = self.rhs[n - 1] / self.diag[n - 1];
        for i in (0..n - 1).rev() {
            out[i] = (self.rhs[i] - self.upper[i] * out[i + 1]) / self.diag[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_known_system() {
        // [2 -1 0; -1 2 -1; 0 -1 2] x = [1 0 1] has x = [1 1 1]
        let mut t = Tridiagonal::new(3);
        t.lower.copy_from_slice(&[0.0, -1.0, -1.0]);
        t.diag.copy_from_slice(&[2.0, 2.0, 2.0]);
        t.upper.copy_from_slice(&[-1.0, -1.0, 0.0]);
        t.rhs.copy_from_slice(&[1.0, 0.0, 1.0]);
        let mut x = [0.0; 3];
        t.solve(&mut x);
        for xi in x {
            assert!((xi - 1.0).abs() < 1e-14);
        }
    }
}
