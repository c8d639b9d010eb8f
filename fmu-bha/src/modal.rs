//! Linear modal analysis around the current state: the stiffness matrix by central finite
//! differences of the loads, the (diagonal) mass matrix in translation/body-rotation
//! coordinates, and the generalised symmetric eigenproblem K φ = ω² M φ solved by cyclic
//! Jacobi rotations on M^{-1/2} K M^{-1/2}. Used to check the bodies against beam theory
//! (thesis Table 5.1); it allocates and is meant for analysis, not for the step.

use crate::bha::Bha;
use crate::stability::{directional, mass_diagonal, Perturb};

/// One natural mode.
#[derive(Debug, Clone, Copy)]
pub struct Mode {
    /// [rad/s]
    pub omega: f64,
    /// Shares of the mode's kinetic energy (M-weighted) in lateral (x, y translation and
    /// bending rotation), axial and torsional DOF; they sum to 1.
    pub lateral: f64,
    pub axial: f64,
    pub torsional: f64,
}

/// Eigenvalues and eigenvectors (columns of `v`, row-major n×n) of the symmetric `a` (row-major,
/// destroyed), by cyclic Jacobi.
pub fn symmetric_eigen(a: &mut [f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j].powi(2))
            .sum();
        let diag: f64 = (0..n).map(|i| a[i * n + i].powi(2)).sum();
        if off <= 1e-30 * diag {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq.abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = a[k * n + p];
                    let akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = a[p * n + k];
                    let aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| a[i * n + i]).collect(), v)
}

/// Stiffness matrix (row-major, 6n × 6n, symmetrised) around the current state.
pub fn stiffness_matrix(bha: &mut Bha) -> Vec<f64> {
    let base = bha.state.bodies.clone();
    let dim = 6 * base.len();
    let mut k = vec![0.0; dim * dim];
    let mut e = vec![0.0; dim];
    let mut col = vec![0.0; dim];
    for j in 0..dim {
        e[j] = 1.0;
        directional(bha, &base, &e, Perturb::Displacement, &mut col);
        e[j] = 0.0;
        for i in 0..dim {
            k[i * dim + j] = col[i];
        }
    }
    for i in 0..dim {
        for j in i + 1..dim {
            let s = 0.5 * (k[i * dim + j] + k[j * dim + i]);
            k[i * dim + j] = s;
            k[j * dim + i] = s;
        }
    }
    k
}

/// All natural modes around the current state, lowest first (rigid-body modes included, at ≈0).
pub fn natural_modes(bha: &mut Bha) -> Vec<Mode> {
    let m = mass_diagonal(bha);
    let dim = m.len();
    let mut a = stiffness_matrix(bha);
    for i in 0..dim {
        for j in 0..dim {
            a[i * dim + j] /= (m[i] * m[j]).sqrt();
        }
    }
    let (lambda, v) = symmetric_eigen(&mut a, dim);
    let mut modes: Vec<Mode> = (0..dim)
        .map(|c| {
            let (mut lat, mut ax, mut tor) = (0.0, 0.0, 0.0);
            for r in 0..dim {
                let share = v[r * dim + c].powi(2);
                match r % 6 {
                    2 => ax += share,
                    5 => tor += share,
                    _ => lat += share,
                }
            }
            let total = lat + ax + tor;
            Mode {
                omega: lambda[c].max(0.0).sqrt(),
                lateral: lat / total,
                axial: ax / total,
                torsional: tor / total,
            }
        })
        .collect();
    modes.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    modes
}

/// Distinct lateral and axial frequencies (the x/y pairs of a round pipe merged), lowest first.
pub fn lateral_and_axial(modes: &[Mode]) -> (Vec<f64>, Vec<f64>) {
    let mut lateral: Vec<f64> = Vec::new();
    let mut axial = Vec::new();
    for m in modes.iter().filter(|m| m.omega > 1e-3) {
        if m.lateral > 0.9 {
            if lateral
                .last()
                .is_none_or(|&l| (m.omega - l).abs() > 1e-6 * m.omega)
            {
                lateral.push(m.omega);
            }
        } else if m.axial > 0.9 {
            axial.push(m.omega);
        }
    }
    (lateral, axial)
}
