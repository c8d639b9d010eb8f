//! The two inertial terms of the lateral dynamics against closed forms.
//!
//! Added mass: a free-free 6½" collar in an 8½" hole full of 1500 kg/m³ mud; every lateral
//! frequency drops by √(m / (m + m_a)), m_a the mud inside plus the confined annulus's
//! C_m ρ π r_o² (C_m = (r_w² + r_o²)/(r_w² − r_o²)) per metre.
//!
//! Gyroscopic: a rigid uniform shaft (r 0.1 m, 0.4 m long) on two isotropic bearings at its
//! ends (the blade ends of a stabiliser in a hole of its own diameter), spinning at Ω: its
//! conical mode splits into forward and backward whirl, I_t ω² ∓ I_p Ω ω − k L²/2 = 0
//! (the rigid-rotor result, e.g. Genta, *Dynamics of Rotating Systems*, §3.4), measured from
//! the spectrum of the shaft axis's free orbit.

mod common;

use common::no_motor;
use fmu_bha::{modal, Bha, Blades, Component, ComponentKind, Config, FrictionMode};

fn free_collar(added_mass: bool) -> Config {
    let mut c = Config {
        components: vec![Component::new("collar", 9.0, 18, 0.1651, 0.0714)],
        wellbore_radius: 0.10795,
        gravity: 0.0,
        wall_contact: false,
        friction_mode: FrictionMode::Off,
        mud_motor: no_motor(),
        settle_at_start: false,
        fluid_density: 1500.0,
        added_mass,
        ..Config::default()
    };
    c.top.boundary = fmu_bha::TopBoundary::Free;
    c
}

#[test]
fn added_mass_lowers_lateral_frequencies_by_the_closed_form_ratio() {
    let first = |added| {
        let mut bha = Bha::new(&free_collar(added)).expect("valid collar");
        let (lateral, _) = modal::lateral_and_axial(&modal::natural_modes(&mut bha));
        lateral[..3].to_vec()
    };
    let (air, mud) = (first(false), first(true));
    let pi = std::f64::consts::PI;
    let (ro, ri, rw, rho) = (0.5 * 0.1651, 0.5 * 0.0714, 0.10795, 1500.0);
    let m = 7860.0 * pi * (ro * ro - ri * ri);
    let cm = (rw * rw + ro * ro) / (rw * rw - ro * ro);
    let ma = rho * pi * (cm * ro * ro + ri * ri);
    let want = (m / (m + ma)).sqrt();
    for (a, w) in air.iter().zip(&mud) {
        let err = (w / a - want) / want;
        eprintln!(
            "lateral mode {a:.3} rad/s in air, {w:.3} in mud: ratio {:.5}, closed form {want:.5} (C_m {cm:.3}, m_a/m {:.3}), {:+.3} %",
            w / a,
            ma / m,
            100.0 * err
        );
        assert!(err.abs() < 0.01);
    }
}

const R: f64 = 0.1;
const L: f64 = 0.4;
const K: f64 = 1e7;

fn rotor(spin: f64, gyroscopic: bool) -> Config {
    let mut c = Config {
        components: vec![Component {
            kind: ComponentKind::Stabiliser(Blades {
                stiffness: Some(K),
                damping: Some(0.0),
                ..Blades::new(2.0 * R, L)
            }),
            // A mandrel the blades' own diameter, in a hole that touches them: bearings.
            ..Component::new("shaft", L, 1, 2.0 * R - 1e-9, 0.0)
        }],
        wellbore_radius: R + 1e-12,
        gravity: 0.0,
        friction_mode: FrictionMode::Off,
        mud_motor: no_motor(),
        fluid_lateral_damping: 0.0,
        fluid_axial_damping: 0.0,
        fluid_spin_damping: 0.0,
        settle_at_start: false,
        initial_spin: spin,
        gyroscopic,
        max_internal_step: Some(2e-5),
        ..Config::default()
    };
    c.top.boundary = fmu_bha::TopBoundary::Free;
    c
}

/// The forward (+) and backward (−) whirl frequencies of the axis's orbit [rad/s].
fn whirl(spin: f64, gyroscopic: bool) -> (f64, f64) {
    let mut bha = Bha::new(&rotor(spin, gyroscopic)).expect("valid rotor");
    // A kick of tilt rate: only the conical modes (the bearings are symmetric).
    bha.state.bodies[0].angular_velocity[0] = 1e-3;
    let (h, n) = (1e-4, 6000);
    let mut z = Vec::with_capacity(n);
    for _ in 0..n {
        bha.step(h).expect("step");
        let q = bha.state.bodies[0].attitude.to_matrix();
        z.push((q[0][2], q[1][2]));
    }
    (
        whirl_peak(&z, h, (100.0, 2000.0), 400),
        -whirl_peak(&z, h, (-2000.0, -100.0), 400),
    )
}

#[test]
fn spinning_shaft_whirl_splits_as_the_rigid_rotor_closed_form() {
    let m = 7860.0 * std::f64::consts::PI * R * R * L;
    let (ip, it) = (0.5 * m * R * R, m * (3.0 * R * R + L * L) / 12.0);
    let k_tilt = K * L * L / 2.0;
    for spin in [0.0, 700.0] {
        let root = ((ip * spin).powi(2) + 4.0 * it * k_tilt).sqrt();
        let (fwd, bwd) = (
            (root + ip * spin) / (2.0 * it),
            (root - ip * spin) / (2.0 * it),
        );
        let (f, b) = whirl(spin, true);
        eprintln!(
            "spin {spin} rad/s: forward {f:.3} rad/s (closed form {fwd:.3}, {:+.3} %), backward {b:.3} (closed form {bwd:.3}, {:+.3} %)",
            100.0 * (f - fwd) / fwd,
            100.0 * (b - bwd) / bwd
        );
        assert!(((f - fwd) / fwd).abs() < 0.02);
        assert!(((b - bwd) / bwd).abs() < 0.02);
    }
    // Without the gyroscopic moment the spin changes nothing.
    let (f, b) = whirl(700.0, false);
    let still = (k_tilt / it).sqrt();
    eprintln!(
        "gyroscopic off, spin 700 rad/s: forward {f:.3}, backward {b:.3} (√(k_θ/I_t) {still:.3})"
    );
    assert!(((f - still) / still).abs() < 0.02 && ((b - still) / still).abs() < 0.02);
}

/// A flexible uniform shaft (solid 0.1 m, 4.1 m between pins) spinning at 400 rad/s, pinned
/// at both ends (short stiff blades in a hole of their diameter), first bending mode: the
/// Rayleigh-beam closed form (ρA + ρI k²) ω² ∓ ρJ Ω k² ω − EI k⁴ = 0, k = π/L (e.g. Genta,
/// *Dynamics of Rotating Systems*, §6), splits it into forward and backward whirl; the split
/// ρJΩk²/(ρA + ρIk²) is what the gyroscopic moment of the bodies adds, and what is checked.
#[test]
fn flexible_shaft_first_mode_splits_as_the_rayleigh_beam() {
    let (d, span, pin) = (0.1, 4.0, 0.1);
    let pin_body = || Component {
        kind: ComponentKind::Stabiliser(Blades {
            stiffness: Some(1e11),
            damping: Some(0.0),
            ..Blades::new(0.12, 1e-5)
        }),
        ..Component::new("pin", pin, 1, d, 0.0)
    };
    let spin = 400.0;
    let mut cfg = Config {
        components: vec![
            pin_body(),
            Component::new("shaft", span, 40, d, 0.0),
            pin_body(),
        ],
        wellbore_radius: 0.06 + 1e-12,
        gravity: 0.0,
        friction_mode: FrictionMode::Off,
        mud_motor: no_motor(),
        fluid_lateral_damping: 0.0,
        fluid_axial_damping: 0.0,
        fluid_spin_damping: 0.0,
        joint_damping: 0.0,
        joint_rotational_damping: 0.0,
        settle_at_start: false,
        initial_spin: spin,
        // The spin's coupling of the tilts through the stiff joints is integrated to first
        // order in the step: at the automatic 6.6e-6 s both whirl frequencies come out +1.5 %
        // and the split +30 % (+4.7 % at 2e-6 s); at drilling speeds (Ω h < 1e-3) it is small.
        max_internal_step: Some(2e-6),
        ..Config::default()
    };
    cfg.top.boundary = fmu_bha::TopBoundary::Free;
    let mut bha = Bha::new(&cfg).expect("valid shaft");
    let l = span + pin; // between the pins (the pin bodies' centres)
    let top = bha.state.bodies.last().expect("bodies").position[2];
    for s in &mut bha.state.bodies {
        let z = s.position[2] - top;
        s.velocity[0] = 1e-3 * (std::f64::consts::PI * z / l).sin();
    }
    let mid = bha.state.bodies.len() / 2;
    let (h, n) = (2e-4, 10_000);
    let mut orbit = Vec::with_capacity(n);
    for _ in 0..n {
        bha.step(h).expect("step");
        let p = bha.state.bodies[mid].position;
        orbit.push((p[0], p[1]));
    }
    let pi = std::f64::consts::PI;
    let (e, rho) = (cfg.material.youngs_modulus, cfg.material.density);
    let (area, i) = (pi * d * d / 4.0, pi * d.powi(4) / 64.0);
    let k = pi / l;
    let (m, g) = (rho * area + rho * i * k * k, rho * 2.0 * i * spin * k * k);
    let root = (g * g + 4.0 * m * e * i * k.powi(4)).sqrt();
    let (fwd, bwd) = ((root + g) / (2.0 * m), (root - g) / (2.0 * m));
    let (f, b) = (
        whirl_peak(&orbit, h, (0.5 * bwd, 1.5 * fwd), 600),
        -whirl_peak(&orbit, h, (-1.5 * fwd, -0.5 * bwd), 600),
    );
    let split = f - b;
    eprintln!(
        "flexible shaft at {spin} rad/s: forward {f:.3} rad/s (closed form {fwd:.3}, {:+.2} %), backward {b:.3} ({bwd:.3}, {:+.2} %), split {split:.4} ({:.4}, {:+.2} %)",
        100.0 * (f - fwd) / fwd,
        100.0 * (b - bwd) / bwd,
        fwd - bwd,
        100.0 * (split - (fwd - bwd)) / (fwd - bwd)
    );
    assert!(((f - fwd) / fwd).abs() < 0.02 && ((b - bwd) / bwd).abs() < 0.02);
    // The split itself (0.29 rad/s, 0.4 % of the frequency) to 10 %.
    assert!((split - (fwd - bwd)).abs() < 0.1 * (fwd - bwd));
}

/// The frequency in `(lo, hi)` [rad/s] where an orbit sampled every `h` has the most power:
/// |Σ w_k z_k e^{-iωt_k}| with a Hann window w (z = x + iy; positive ω turns forward), scanned
/// at `scan` points then refined by golden section. Its maxima are the whirl frequencies.
fn whirl_peak(orbit: &[(f64, f64)], h: f64, (lo, hi): (f64, f64), scan: usize) -> f64 {
    let n = orbit.len();
    let power = |omega: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for (k, (x, y)) in orbit.iter().enumerate() {
            let t = (k + 1) as f64 * h;
            let w = 0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / n as f64).cos();
            let (c, s) = ((omega * t).cos(), (omega * t).sin());
            re += w * (x * c + y * s);
            im += w * (y * c - x * s);
        }
        re * re + im * im
    };
    let best = (0..=scan)
        .map(|k| lo + (hi - lo) * k as f64 / scan as f64)
        .max_by(|a, b| power(*a).total_cmp(&power(*b)))
        .expect("scan");
    let step = (hi - lo) / scan as f64;
    let (mut a, mut b) = (best - step, best + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if power(c) > power(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}
