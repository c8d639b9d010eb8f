//! Thesis Table 5.1: natural frequencies of the 10 m cantilever against beam/bar theory, and
//! convergence with the number of bodies.

mod common;

use fmu_bha::{modal, Bha};

/// Euler–Bernoulli cantilever ω_n = (β_n L)² √(EI/(ρAL⁴)) and fixed–free bar
/// ω_n = (2n−1)π/2 · √(E/ρ)/L.
fn theory() -> (Vec<f64>, Vec<f64>) {
    let (a, i) = common::section();
    let l: f64 = 10.0;
    let beta_l = [1.875_104_07, 4.694_091_13, 7.854_757_44, 10.995_540_73];
    let lateral = beta_l
        .iter()
        .map(|b| b * b * (common::E * i / (common::RHO * a * l.powi(4))).sqrt())
        .collect();
    let axial = (1..=3)
        .map(|n| {
            (2 * n - 1) as f64 * std::f64::consts::FRAC_PI_2 * (common::E / common::RHO).sqrt() / l
        })
        .collect();
    (lateral, axial)
}

fn errors(bodies: usize) -> (Vec<f64>, Vec<f64>) {
    let mut bha = Bha::new(&common::cantilever(bodies)).expect("valid cantilever");
    let modes = modal::natural_modes(&mut bha);
    let (lat, ax) = modal::lateral_and_axial(&modes);
    let (lt, at) = theory();
    let el = lt.iter().zip(&lat).map(|(t, m)| (m - t) / t).collect();
    let ea = at.iter().zip(&ax).map(|(t, m)| (m - t) / t).collect();
    eprintln!(
        "{bodies:3} bodies: lateral {:?}\n            axial {:?}",
        &lat[..4.min(lat.len())],
        &ax[..3.min(ax.len())]
    );
    (el, ea)
}

#[test]
fn theory_is_table_5_1() {
    let (lat, ax) = theory();
    for (t, thesis) in lat.iter().zip([6.01, 37.71, 105.57, 206.92]) {
        assert!((t - thesis).abs() < 0.01 * thesis, "{t} vs {thesis}");
    }
    for (t, thesis) in ax.iter().zip([812.44, 2437.34, 4062.24]) {
        assert!((t - thesis).abs() < 0.005 * thesis, "{t} vs {thesis}");
    }
}

#[test]
fn twenty_five_bodies_within_three_percent() {
    let (el, ea) = errors(25);
    eprintln!(
        "25 bodies: lateral errors {:?}, axial errors {:?}",
        pct(&el),
        pct(&ea)
    );
    assert_eq!(el.len(), 4);
    assert_eq!(ea.len(), 3);
    for e in el.iter().chain(&ea) {
        assert!(e.abs() < 0.03, "error {:.2} %", 100.0 * e);
    }
}

fn pct(v: &[f64]) -> Vec<String> {
    v.iter().map(|e| format!("{:+.2}%", 100.0 * e)).collect()
}

#[test]
fn converges_with_body_count() {
    let mut worst = Vec::new();
    for n in [10, 25, 50] {
        let (el, ea) = errors(n);
        eprintln!("{n} bodies: lateral {:?} axial {:?}", pct(&el), pct(&ea));
        worst.push(el.iter().chain(&ea).fold(0.0f64, |m, e| m.max(e.abs())));
    }
    eprintln!("worst error at 10 / 25 / 50 bodies: {:?}", pct(&worst));
    assert!(worst[1] < worst[0] && worst[2] < worst[1], "{worst:?}");
    // What is left at 50 bodies is mostly the shear and rotary inertia of a real (Timoshenko)
    // pipe, which Euler–Bernoulli theory leaves out; the bodies themselves converge faster:
    // the change 25 → 50 is under half the change 10 → 25 in every mode.
    let (a, b, c) = (errors(10), errors(25), errors(50));
    for k in 0..4 {
        assert!(
            (c.0[k] - b.0[k]).abs() < 0.5 * (b.0[k] - a.0[k]).abs(),
            "lateral mode {k}"
        );
    }
    for k in 0..3 {
        assert!(
            (c.1[k] - b.1[k]).abs() < 0.5 * (b.1[k] - a.1[k]).abs(),
            "axial mode {k}"
        );
    }
}
