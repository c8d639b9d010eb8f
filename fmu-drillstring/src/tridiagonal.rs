//! Tridiagonal linear systems, for the implicit link damping of the string.

use serde::{Deserialize, Serialize};

/// A tridiagonal system held for reuse, solved by the Thomas algorithm (the matrices here are
/// diagonally dominant, so no pivoting is needed). The matrix of the string's damping depends
/// only on the sub-step, which is the same step after step: [`Tridiagonal::factor`] does the
/// elimination once, and [`Tridiagonal::solve`] is then two passes of multiply-adds with no
/// division (the divisions of the elimination, each waiting for the one before, were a fifth
/// of the string's time).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Tridiagonal {
    pub lower: Vec<f64>,
    pub diag: Vec<f64>,
    pub upper: Vec<f64>,
    pub rhs: Vec<f64>,
    /// Elimination multipliers lower[i] / d'[i−1] of the factored matrix.
    multiplier: Vec<f64>,
    /// 1 / d'[i], the eliminated diagonal's reciprocals.
    inverse_diag: Vec<f64>,
    /// A⁻¹ e_n ([`Self::last_column`]).
    last_column: Vec<f64>,
}

impl Tridiagonal {
    pub fn new(n: usize) -> Self {
        Tridiagonal {
            lower: vec![0.0; n],
            diag: vec![0.0; n],
            upper: vec![0.0; n],
            rhs: vec![0.0; n],
            multiplier: vec![0.0; n],
            inverse_diag: vec![0.0; n],
            last_column: vec![0.0; n],
        }
    }

    /// Every vector `n` long, as [`Self::new`] makes them (a system read back from a
    /// serialized state may not be).
    pub fn has_length(&self, n: usize) -> bool {
        [
            &self.lower,
            &self.diag,
            &self.upper,
            &self.rhs,
            &self.multiplier,
            &self.inverse_diag,
            &self.last_column,
        ]
        .iter()
        .all(|v| v.len() == n)
    }

    /// Eliminates the matrix `lower`, `diag`, `upper` (left as they are) for [`Self::solve`].
    pub fn factor(&mut self) {
        let n = self.diag.len();
        if n == 0 {
            return;
        }
        let mut d = self.diag[0];
        self.inverse_diag[0] = 1.0 / d;
        for i in 1..n {
            let m = self.lower[i] * self.inverse_diag[i - 1];
            self.multiplier[i] = m;
            d = self.diag[i] - m * self.upper[i - 1];
            self.inverse_diag[i] = 1.0 / d;
        }
        let z = &mut self.last_column;
        z[n - 1] = self.inverse_diag[n - 1];
        for i in (0..n - 1).rev() {
            z[i] = -self.upper[i] * z[i + 1] * self.inverse_diag[i];
        }
    }

    /// The last column of the factored matrix's inverse, z = A⁻¹ e_n: the solution moves by
    /// r z for a change r of the last right-hand side, and by Sherman–Morrison
    /// (y − z δ y_n / (1 + δ z_n)) when δ is added to the last diagonal element, without
    /// factoring again (the bottom load's linearisation changes every communication step, the
    /// rest of the matrix never).
    pub fn last_column(&self) -> &[f64] {
        &self.last_column
    }

    /// Writes the solution for `rhs` (overwritten) into `out`, with the matrix of the last
    /// [`Self::factor`].
    pub fn solve(&mut self, out: &mut [f64]) {
        let n = self.diag.len();
        if n == 0 {
            return;
        }
        let r = &mut self.rhs;
        for i in 1..n {
            r[i] -= self.multiplier[i] * r[i - 1];
        }
        out[n - 1] = r[n - 1] * self.inverse_diag[n - 1];
        for i in (0..n - 1).rev() {
            out[i] = (r[i] - self.upper[i] * out[i + 1]) * self.inverse_diag[i];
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
        t.factor();
        for _ in 0..2 {
            // the factored matrix serves more than one right-hand side
            t.rhs.copy_from_slice(&[1.0, 0.0, 1.0]);
            let mut x = [0.0; 3];
            t.solve(&mut x);
            for xi in x {
                assert!((xi - 1.0).abs() < 1e-14);
            }
        }
        // A⁻¹ e_3 of that matrix is [1 2 3]/4
        for (z, want) in t.last_column().iter().zip([0.25, 0.5, 0.75]) {
            assert!((z - want).abs() < 1e-15, "{z}");
        }
    }
}
