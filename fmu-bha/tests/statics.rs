//! Thesis Fig 5.5: static tip deflection of the 10 m cantilever under an end load against
//! Timoshenko beam theory, δ = PL³/(3EI) + PL/(κGA).

mod common;

use fmu_bha::{body::hutchinson_shear_coefficient, modal, Bha};

/// Solve `a x = b` (row-major n×n) by Gaussian elimination with partial pivoting.
fn solve(mut a: Vec<f64>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
            .expect("non-empty");
        for k in 0..n {
            a.swap(c * n + k, p * n + k);
        }
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for k in c..n {
                a[r * n + k] -= f * a[c * n + k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r * n + k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r * n + r];
    }
    x
}

/// Tip deflection of the chain under a lateral force `p` at the free end point.
fn tip_deflection(bodies: usize, p: f64) -> f64 {
    let mut bha = Bha::new(&common::cantilever(bodies)).expect("valid cantilever");
    let hl = bha.body_props()[0].half_length;
    let k = modal::stiffness_matrix(&mut bha);
    let mut f = vec![0.0; 6 * bodies];
    // Force P along x at the end point (0, 0, +hl) of body 0: moment (0,0,hl) × (P,0,0) = (0, hl·P, 0).
    f[0] = p;
    f[4] = hl * p;
    let u = solve(k, f);
    u[0] + hl * u[4]
}

fn timoshenko(p: f64) -> f64 {
    let (a, i) = common::section();
    let g = common::E / (2.0 * (1.0 + common::NU));
    let kappa = hutchinson_shear_coefficient(0.5 * common::ID, 0.5 * common::OD, common::NU);
    let l: f64 = 10.0;
    p * l.powi(3) / (3.0 * common::E * i) + p * l / (kappa * g * a)
}

#[test]
fn tip_deflection_matches_timoshenko_within_two_percent() {
    for p in [100.0, 500.0, 1000.0] {
        let d = tip_deflection(25, p);
        let t = timoshenko(p);
        let err = (d - t) / t;
        eprintln!(
            "P = {p} N: tip deflection {d:.6} m, Timoshenko {t:.6} m, error {:+.3} %",
            100.0 * err
        );
        assert!(err.abs() < 0.02, "{:.3} %", 100.0 * err);
    }
}

#[test]
fn deflection_converges_with_body_count() {
    let t = timoshenko(1000.0);
    let errs: Vec<f64> = [5, 10, 25]
        .iter()
        .map(|&n| (tip_deflection(n, 1000.0) - t).abs() / t)
        .collect();
    eprintln!(
        "tip deflection error at 5 / 10 / 25 bodies: {:?}",
        errs.iter()
            .map(|e| format!("{:.3} %", 100.0 * e))
            .collect::<Vec<_>>()
    );
    assert!(errs[2] < errs[1] && errs[1] < errs[0]);
}
