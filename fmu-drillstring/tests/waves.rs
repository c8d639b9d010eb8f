//! Waves: natural frequencies of a uniform vertical string, clamped at the top (quill held)
//! and free at the bottom, against f_n = (2n − 1)c/(4L) (issue 4 "What it must show").
//!
//! The model is linearized numerically through its own force evaluation (damping, friction and
//! fluid off), which gives A = M⁻¹K; its similar symmetric tridiagonal (off-diagonal
//! √(A_{i,i+1}A_{i+1,i})) is solved by Sturm bisection. A free-vibration run checks that the integrator rings at the same frequency.
// Scenarios are written as edits of the default configuration, and matrices by index.
#![allow(clippy::field_reassign_with_default, clippy::needless_range_loop)]

mod common;
use common::*;
use fmu_drillstring::{Config, Damping, DrillString};

const LENGTH: f64 = 1000.0;

fn uniform_string(segments: usize) -> DrillString {
    uniform_damped_string(
        segments,
        Damping::PerLength {
            axial: 0.0,
            torsional: 0.0,
        },
    )
}

fn uniform_damped_string(segments: usize, damping: Damping) -> DrillString {
    let mut c = Config::default();
    c.sections = vec![pipe("DP", LENGTH, 0.1016, 0.0848, segments, damping)];
    c.survey = vertical_survey(LENGTH + 10.0);
    c.fluid.rotational_viscosity = 0.0;
    c.fluid.friction_factor_inner = 0.0;
    c.fluid.friction_factor_outer = 0.0;
    let mut s = DrillString::new(&c).expect("valid");
    s.settle_static();
    s
}

/// Number of eigenvalues below `x` of the symmetric tridiagonal (d, e) (Sturm sequence).
fn count_below(d: &[f64], e: &[f64], x: f64) -> usize {
    let mut count = 0;
    let mut q = 1.0;
    for i in 0..d.len() {
        let off = if i == 0 { 0.0 } else { e[i - 1] * e[i - 1] };
        q = d[i] - x - if i == 0 { 0.0 } else { off / q };
        if q == 0.0 {
            q = -1e-300;
        }
        if q < 0.0 {
            count += 1;
        }
    }
    count
}

/// The k-th smallest eigenvalue (k from 0) by bisection.
fn eigenvalue(d: &[f64], e: &[f64], k: usize) -> f64 {
    let bound = d
        .iter()
        .zip(0..)
        .map(|(di, i)| {
            di.abs()
                + e.get(i).map_or(0.0, |x: &f64| x.abs())
                + if i > 0 { e[i - 1].abs() } else { 0.0 }
        })
        .fold(0.0, f64::max);
    let (mut lo, mut hi) = (-bound, bound);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if count_below(d, e, mid) > k {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// First three natural frequencies [Hz], axial and torsional, of the linearized model.
fn linearized_frequencies(s: &mut DrillString) -> ([f64; 3], [f64; 3]) {
    let n = s.len();
    let (mut a0, mut w0) = (vec![0.0; n], vec![0.0; n]);
    s.accelerations(&mut a0, &mut w0);
    // columns of −∂a/∂x (axial) and −∂α/∂θ (torsional)
    let (mut ka, mut kt) = (vec![vec![0.0; n]; n], vec![vec![0.0; n]; n]);
    let (mut a, mut w) = (vec![0.0; n], vec![0.0; n]);
    let (dx, dth) = (1e-4, 1e-4);
    for j in 0..n {
        s.perturb(j, dx, dth);
        s.accelerations(&mut a, &mut w);
        s.perturb(j, -dx, -dth);
        for i in 0..n {
            ka[i][j] = -(a[i] - a0[i]) / dx;
            kt[i][j] = -(w[i] - w0[i]) / dth;
        }
    }
    let solve = |k: &Vec<Vec<f64>>| {
        for i in 0..n {
            for j in 0..n {
                if i.abs_diff(j) > 1 {
                    assert!(
                        k[i][j].abs() < 1e-9 * k[i][i].abs(),
                        "coupling beyond neighbours at ({i},{j})"
                    );
                }
            }
        }
        let d: Vec<f64> = (0..n).map(|i| k[i][i]).collect();
        // symmetrized off-diagonal: sqrt(A_{i,i+1} A_{i+1,i}) = K_{i,i+1}/sqrt(m_i m_{i+1})
        let e: Vec<f64> = (0..n - 1)
            .map(|i| -(k[i][i + 1] * k[i + 1][i]).sqrt())
            .collect();
        let mut f = [0.0; 3];
        for (mode, fm) in f.iter_mut().enumerate() {
            *fm = eigenvalue(&d, &e, mode).sqrt() / std::f64::consts::TAU;
        }
        f
    };
    (solve(&ka), solve(&kt))
}

#[test]
fn first_three_axial_and_torsional_frequencies_converge_to_the_rod() {
    let steel = fmu_drillstring::Material::STEEL;
    let (ca, ct) = (
        (steel.youngs_modulus / steel.density).sqrt(),
        (steel.shear_modulus / steel.density).sqrt(),
    );
    let exact = |c: f64, n: usize| (2 * n - 1) as f64 * c / (4.0 * LENGTH);
    let mut previous = [f64::INFINITY; 6];
    for segments in [5, 10, 20, 45, 90, 180] {
        let mut s = uniform_string(segments);
        let (fa, ft) = linearized_frequencies(&mut s);
        let mut errors = [0.0; 6];
        for m in 0..3 {
            errors[m] = (fa[m] - exact(ca, m + 1)) / exact(ca, m + 1);
            errors[3 + m] = (ft[m] - exact(ct, m + 1)) / exact(ct, m + 1);
        }
        println!(
            "N = {segments:3}: axial {:.4} {:.4} {:.4} Hz (exact {:.4} {:.4} {:.4}) errors {:+.3}% {:+.3}% {:+.3}%; torsional {:.4} {:.4} {:.4} Hz (exact {:.4} {:.4} {:.4}) errors {:+.3}% {:+.3}% {:+.3}%",
            fa[0], fa[1], fa[2], exact(ca, 1), exact(ca, 2), exact(ca, 3),
            100.0 * errors[0], 100.0 * errors[1], 100.0 * errors[2],
            ft[0], ft[1], ft[2], exact(ct, 1), exact(ct, 2), exact(ct, 3),
            100.0 * errors[3], 100.0 * errors[4], 100.0 * errors[5],
        );
        for k in 0..6 {
            assert!(
                errors[k].abs() < previous[k],
                "error must shrink with more segments (N = {segments}, entry {k})"
            );
            if segments >= 20 {
                assert!(
                    errors[k].abs() < 0.02,
                    "N = {segments}: error {:.3}% in entry {k}",
                    100.0 * errors[k]
                );
            }
        }
        previous = errors.map(f64::abs);
    }
}

#[test]
fn free_vibration_rings_at_the_linearized_frequency() {
    // hang 45 segments with an extra 100 kN pull at the bottom, release it, and time the
    // bottom's oscillation about the new rest position over ten periods
    let segments = 45;
    let mut s = uniform_string(segments);
    let (fa, _) = linearized_frequencies(&mut s);
    s.inputs.bottom_force = -100e3;
    s.settle_static();
    s.inputs.bottom_force = 0.0;
    let rest = -100e3
        / (fmu_drillstring::Material::STEEL.youngs_modulus * std::f64::consts::PI / 4.0
            * (0.1016f64.powi(2) - 0.0848f64.powi(2)))
        * (LENGTH - LENGTH / segments as f64 / 2.0);
    let h = 1e-4;
    let mut crossings = Vec::new();
    let mut last = f64::NAN;
    run(
        &mut s,
        10.0 / fa[0] + 0.5,
        h,
        |_, _| {},
        |t, s| {
            let y = s.outputs.bottom_position - rest;
            if last < 0.0 && y >= 0.0 {
                crossings.push(t - h * y / (y - last));
            }
            last = y;
        },
    );
    assert!(crossings.len() >= 10, "{} up-crossings", crossings.len());
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let err = (1.0 / period - fa[0]) / fa[0];
    println!(
        "free vibration, N = {segments}: {:.5} Hz from {} periods vs linearized {:.5} Hz ({:+.3}%)",
        1.0 / period,
        crossings.len() - 1,
        fa[0],
        100.0 * err
    );
    assert!(err.abs() < 5e-3);
}

/// Damping ratio of the first axial mode from the free vibration after releasing a 100 kN
/// bottom pull: the first mode's amplitude in successive one-period windows (a DFT at f_1,
/// which the odd higher modes do not leak into) decays as exp(−ζ ω_1 t).
fn first_mode_damping_ratio(segments: usize, damping: Damping, f1: f64) -> f64 {
    let mut s = uniform_damped_string(segments, damping);
    s.inputs.bottom_force = -100e3;
    s.settle_static();
    s.inputs.bottom_force = 0.0;
    let h = 1e-4;
    let mut y = Vec::new();
    run(
        &mut s,
        8.0,
        h,
        |_, _| {},
        |_, s| y.push(s.outputs.bottom_position),
    );
    let w1 = std::f64::consts::TAU * f1;
    let window = (1.0 / f1 / h).round() as usize;
    let amplitudes: Vec<f64> = y
        .chunks_exact(window)
        .map(|c| {
            let mean = c.iter().sum::<f64>() / c.len() as f64;
            let (re, im) = c.iter().enumerate().fold((0.0, 0.0), |(re, im), (k, v)| {
                let phase = w1 * k as f64 * h;
                (re + (v - mean) * phase.cos(), im + (v - mean) * phase.sin())
            });
            re.hypot(im)
        })
        .collect();
    let (first, last) = (amplitudes[0], amplitudes[amplitudes.len() - 1]);
    let span = (amplitudes.len() - 1) as f64 * window as f64 * h;
    (first / last).ln() / (w1 * span)
}

#[test]
fn kelvin_voigt_damping_does_not_depend_on_the_mesh() {
    let steel = fmu_drillstring::Material::STEEL;
    let f1 = (steel.youngs_modulus / steel.density).sqrt() / (4.0 * LENGTH);
    let tau = 2e-3;
    let expected = std::f64::consts::PI * f1 * tau; // ζ = ω τ / 2
    let kv = |n| {
        first_mode_damping_ratio(
            n,
            Damping::KelvinVoigt {
                retardation_time: tau,
            },
            f1,
        )
    };
    let per_length = |n| {
        first_mode_damping_ratio(
            n,
            Damping::PerLength {
                axial: 2000.0,
                torsional: 0.0,
            },
            f1,
        )
    };
    let (kv20, kv80) = (kv(20), kv(80));
    let (pl20, pl80) = (per_length(20), per_length(80));
    println!("first-mode damping ratio: Kelvin-Voigt τ = {tau} s: N=20 {kv20:.5}, N=80 {kv80:.5} (ωτ/2 = {expected:.5}); per length r = 2000 N·s/m²: N=20 {pl20:.2e}, N=80 {pl80:.2e}");
    assert!((kv20 - expected).abs() < 0.02 * expected && (kv80 - expected).abs() < 0.02 * expected);
    assert!((kv20 - kv80).abs() < 0.05 * expected);
    // the thesis's R = r·Δx: the equivalent retardation time r·Δx²/(EA) falls as 1/N²
    assert!(
        pl20 > 12.0 * pl80 && pl20 < 20.0 * pl80,
        "per-length damping should weaken with refinement: {pl20} vs {pl80}"
    );
}
