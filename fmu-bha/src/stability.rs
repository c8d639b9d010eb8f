//! The internal step: just under the explicit stability limit of the stiffest mode.
//!
//! The leapfrog is stable for a mode ẍ + γ ẋ + ω² x = 0 while h ≤ (√(4ω² + γ²) − γ)/ω²
//! (2/ω undamped). ω_max² is the largest eigenvalue of M⁻¹K of the joints and the top
//! connection, found by power iteration on finite differences of the loads around the
//! straight BHA (one load evaluation per iteration, no matrix); the wall (k_w/m) and the stick
//! springs (K (1/m + r_o²/I_z)) are added as bounds, since λ_max(A + B) ≤ λ_max(A) + λ_max(B).
//! γ is found the same way from the dampers. The stiffest mode need not be the most damped one,
//! so the limit is the smaller of the two candidates: (ω_max, γ of the stiffest mode) and
//! (ω of the most damped mode, γ_max) — both maxima together would be 2× too conservative.
//! That lower bound then brackets a probe: the linearised leapfrog with every body resting on
//! the wall with its friction stuck (the worst contact state) is run at trial steps and the
//! largest step that does not blow up is found by bisection. The internal step is 0.85 of it.
//!
//! The torsional dampers (the joints' about the body axes and the top connection's) are taken
//! implicitly in the kicks ([`crate::spin_dampers::SpinDampers`]): they are not among the loads
//! the power iterations see, and the probe's linearised leapfrog takes them as the kicks do.
//!
//! In the default scenario (coupled, the Table 5.3 BHA below the string) the stiffest mode is
//! the shear–rocking mode of the 1 m motor-housing bodies next to the bit (ω ≈ 1.22e4 rad/s:
//! κGA/Δz shear springs at ±Δz/2 against I_x); with the wall (k_w/m ≈ 1.9e7 s⁻²), its damper and
//! the stick dampers the probe finds 1.40e-4 s, so the internal step is 1.19e-4 s and a 1e-3 s
//! communication step takes nine 1.11e-4 s internal steps. Explicit, the joints' torsional
//! dampers (500 N·m·s/rad on the 0.11 kg·m² drill-pipe bodies, between two joints:
//! γ ≈ 1.8e4 /s) held the internal step at 8.9e-5 s, and the top link's (the string's
//! half-segment damping, 1.4e4 N·m·s/rad on the 0.26 kg·m² top sub: γ = 5.6e4 /s) at 2.7e-5 s.

use fmi2::Shortest;
use serde::{Deserialize, Serialize};

use crate::bha::Bha;
use crate::body::BodyState;
use crate::config::FrictionMode;
use crate::math::{self, Quat};

/// The shortest internal step the BHA accepts [s]: fmi2's floor. Settling at the start takes
/// 0.5 s / step internal steps (5e5 at the floor, ~4 s at 35 bodies), and every 1e-4 s
/// communication step 1e-4 s / step.
pub const MIN_INTERNAL_STEP: f64 = fmi2::model::MIN_INTERNAL_STEP;

/// A parameter that alone limits the internal step: its name (the FMU parameter's where the BHA
/// has one, as `wall_damping`, else the configuration field, as `top.lateral_damping`), value
/// and unit, and the internal step (0.85 of the explicit limit) it alone would allow [s].
#[derive(Debug, Clone, PartialEq)]
pub struct Culprit {
    pub field: &'static str,
    pub value: f64,
    pub unit: &'static str,
    pub step: f64,
}

/// "field = value unit (alone: step s), ...".
pub fn describe_culprits(culprits: &[Culprit]) -> String {
    let parts: Vec<String> = culprits
        .iter()
        .map(|c| {
            let (value, step) = (Shortest(c.value), Shortest(c.step));
            format!("{} = {value} {} (alone: {step} s)", c.field, c.unit)
        })
        .collect();
    parts.join(", ")
}

/// The parameters that make the internal step short: each spring or damper of the contacts,
/// the top connection and the joints on its own, as the per-body rate it adds (k/m or c/m, the
/// same bounds [`bound`] adds) and the step that alone would allow. Those below
/// [`MIN_INTERNAL_STEP`] are returned, shortest first; if none is alone, the three shortest
/// (their combination is). Cheap: no load evaluation.
pub(crate) fn culprits(bha: &Bha) -> Vec<Culprit> {
    let cfg = &bha.assembly.config;
    let props = &bha.assembly.props;
    let min_of = |f: &dyn Fn(&crate::body::BodyProps) -> f64| {
        props.iter().map(f).fold(f64::INFINITY, f64::min)
    };
    let (m_min, ix_min) = (min_of(&|p| p.mass), min_of(&|p| p.inertia[0]));
    let top = props.last().expect("at least the bit");
    // (field, value, unit, stiffness rate ω² [1/s²] or damping rate γ [1/s])
    let mut rates: Vec<(&'static str, f64, &'static str, f64, f64)> = Vec::new();
    if cfg.wall_contact {
        rates.push((
            "wall_stiffness",
            cfg.wall.stiffness,
            "N/m",
            cfg.wall.stiffness / m_min,
            0.0,
        ));
        rates.push((
            "wall_damping",
            cfg.wall.damping,
            "N.s/m",
            0.0,
            cfg.wall.damping / m_min,
        ));
        if cfg.friction_mode != FrictionMode::Off {
            let inv_t = props
                .iter()
                .map(|p| 1.0 / p.mass + p.outer_radius * p.outer_radius / p.inertia[2])
                .fold(0.0, f64::max);
            let inv_a = props
                .iter()
                .map(|p| 1.0 / p.mass + p.outer_radius * p.outer_radius / p.inertia[0])
                .fold(0.0, f64::max);
            for (field, f, inv) in [
                ("tangential_friction.stick", &cfg.tangential_friction, inv_t),
                ("axial_friction.stick", &cfg.axial_friction, inv_a),
            ] {
                let (k, c) = (f.stick_stiffness, f.stick_damping);
                let name_k = if field.starts_with('t') {
                    "tangential_friction.stick_stiffness"
                } else {
                    "axial_friction.stick_stiffness"
                };
                let name_c = if field.starts_with('t') {
                    "tangential_friction.stick_damping"
                } else {
                    "axial_friction.stick_damping"
                };
                rates.push((name_k, k, "N/m", k * inv, 0.0));
                rates.push((name_c, c, "N.s/m", 0.0, c * inv));
            }
        }
    }
    if let Some(t) = &bha.assembly.top {
        let c = &cfg.top;
        rates.push((
            "top_axial_damping",
            c.axial_damping,
            "N.s/m",
            0.0,
            t.axial_damping / top.mass,
        ));
        rates.push((
            "top.lateral_damping",
            c.lateral_damping,
            "N.s/m",
            0.0,
            t.lateral_damping / top.mass,
        ));
        rates.push((
            "top.bending_damping",
            c.bending_damping,
            "N.m.s/rad",
            0.0,
            t.bending_damping / top.inertia[0],
        ));
        rates.push((
            "top.axial_stiffness",
            t.axial,
            "N/m",
            t.axial / top.mass,
            0.0,
        ));
        rates.push((
            "top.torsional_stiffness",
            t.torsion,
            "N.m/rad",
            t.torsion / top.inertia[2],
            0.0,
        ));
        rates.push((
            "top.lateral_stiffness",
            t.lateral,
            "N/m",
            t.lateral / top.mass,
            0.0,
        ));
        rates.push((
            "top.bending_stiffness",
            t.bending,
            "N.m/rad",
            t.bending / top.inertia[0],
            0.0,
        ));
    }
    if props.len() > 1 {
        // A body between two joints: Gershgorin's 2c/m.
        rates.push((
            "joint_damping",
            cfg.joint_damping,
            "N.s/m",
            0.0,
            2.0 * cfg.joint_damping / m_min,
        ));
        // Bending only: its torsional part is implicit.
        rates.push((
            "joint_rotational_damping",
            cfg.joint_rotational_damping,
            "N.m.s/rad",
            0.0,
            2.0 * cfg.joint_rotational_damping / ix_min,
        ));
        let joint_omega = bha.stability.joint_omega;
        let joint_omega2 = joint_omega * joint_omega;
        rates.push((
            "material.youngs_modulus",
            cfg.material.youngs_modulus,
            "Pa",
            joint_omega2,
            0.0,
        ));
    }
    let limit =
        |omega2: f64, gamma: f64| 0.85 * 4.0 / ((4.0 * omega2 + gamma * gamma).sqrt() + gamma);
    let mut all: Vec<Culprit> = rates
        .into_iter()
        .map(|(field, value, unit, omega2, gamma)| Culprit {
            field,
            value,
            unit,
            step: limit(omega2, gamma),
        })
        .collect();
    if let Some(cap) = cfg.max_internal_step {
        all.push(Culprit {
            field: "max_internal_step",
            value: cap,
            unit: "s",
            step: cap,
        });
    }
    all.sort_by(|a, b| a.step.total_cmp(&b.step));
    let alone = all.iter().filter(|c| c.step < MIN_INTERNAL_STEP).count();
    all.truncate(if alone > 0 { alone } else { 3 });
    all
}

/// What limits the internal step, and the step chosen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StabilityBound {
    /// Largest natural frequency of the joint and top springs [rad/s].
    pub joint_omega: f64,
    /// Bound added by the wall and stick springs: √(max k/m) [rad/s].
    pub contact_omega: f64,
    /// Largest damping rate γ of the dampers (joints, wall, stick, motor) [1/s].
    pub damping_rate: f64,
    /// Body (0 = bit) and DOF (0–2 translation x, y, z; 3–5 rotation) with the largest share
    /// of the stiffest joint mode.
    pub limiting_body: usize,
    pub limiting_dof: usize,
    /// The explicit stability limit and the internal step (0.85 of it) [s].
    pub critical_step: f64,
    pub step: f64,
}

/// Generalised loads (force inertial, torque body frame) on every body, 6 per body, at the
/// current state without advancing any internal state.
pub(crate) fn generalized_loads(bha: &mut Bha, out: &mut [f64]) {
    bha.evaluate_internal(0.0);
    bha.evaluate_boundary();
    let n = bha.state.bodies.len();
    for i in 0..n {
        let (mut f, mut t) = (bha.loads.force[i], bha.loads.torque[i]);
        if i == 0 {
            crate::math::add_assign(&mut f, bha.loads.bit.0);
            crate::math::add_assign(&mut t, bha.loads.bit.1);
        }
        if i == n - 1 {
            crate::math::add_assign(&mut f, bha.loads.top.0);
            crate::math::add_assign(&mut t, bha.loads.top.1);
        }
        out[6 * i..6 * i + 3].copy_from_slice(&f);
        out[6 * i + 3..6 * i + 6].copy_from_slice(&t);
    }
}

/// Diagonal of the mass matrix in the coordinates (translation, body-frame rotation).
pub(crate) fn mass_diagonal(bha: &Bha) -> Vec<f64> {
    bha.assembly
        .props
        .iter()
        .flat_map(|p| {
            [
                p.lateral_mass,
                p.lateral_mass,
                p.mass,
                p.inertia[0],
                p.inertia[1],
                p.inertia[2],
            ]
        })
        .collect()
}

/// What a perturbation moves: positions/attitudes (stiffness) or velocities (damping).
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Perturb {
    Displacement,
    Velocity,
}

/// Set the state to `base` moved by `u` (6 per body).
pub(crate) fn apply(bha: &mut Bha, base: &[BodyState], u: &[f64], what: Perturb) {
    for (i, s) in bha.state.bodies.iter_mut().enumerate() {
        *s = base[i];
        let d = &u[6 * i..6 * i + 6];
        match what {
            Perturb::Displacement => {
                math::add_assign(&mut s.position, [d[0], d[1], d[2]]);
                s.attitude = s
                    .attitude
                    .compose(Quat::from_rotation_vector([d[3], d[4], d[5]]));
                s.spin_angle += d[5];
            }
            Perturb::Velocity => {
                math::add_assign(&mut s.velocity, [d[0], d[1], d[2]]);
                math::add_assign(&mut s.angular_velocity, [d[3], d[4], d[5]]);
            }
        }
    }
}

/// Matrix-free −∂Q/∂u · u by central differences around `base`.
pub(crate) fn directional(
    bha: &mut Bha,
    base: &[BodyState],
    u: &[f64],
    what: Perturb,
    out: &mut [f64],
) {
    let umax = u.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    let eps = 1e-7 / umax;
    let dim = u.len();
    let mut plus = vec![0.0; dim];
    let mut minus = vec![0.0; dim];
    let scaled: Vec<f64> = u.iter().map(|x| eps * x).collect();
    apply(bha, base, &scaled, what);
    generalized_loads(bha, &mut plus);
    let neg: Vec<f64> = scaled.iter().map(|x| -x).collect();
    apply(bha, base, &neg, what);
    generalized_loads(bha, &mut minus);
    for k in 0..dim {
        out[k] = -(plus[k] - minus[k]) / (2.0 * eps);
    }
    bha.state.bodies.copy_from_slice(base);
}

/// Rayleigh quotient yᵀ M^{-1/2} A M^{-1/2} y of a unit `y`.
fn rayleigh(bha: &mut Bha, y: &[f64], what: Perturb) -> f64 {
    let base = bha.state.bodies.clone();
    let m = mass_diagonal(bha);
    let u: Vec<f64> = y.iter().zip(&m).map(|(y, m)| y / m.sqrt()).collect();
    let mut au = vec![0.0; u.len()];
    directional(bha, &base, &u, what, &mut au);
    u.iter().zip(&au).map(|(u, a)| u * a).sum()
}

/// Largest eigenvalue of M^{-1/2} A M^{-1/2} (A = K or C) by power iteration; returns it with
/// its eigenvector (in M^{1/2}-scaled coordinates).
fn largest(bha: &mut Bha, what: Perturb, iterations: usize) -> (f64, Vec<f64>) {
    let base = bha.state.bodies.clone();
    let m = mass_diagonal(bha);
    let dim = m.len();
    // A deterministic start with a share of every DOF and no symmetry.
    let mut y: Vec<f64> = (0..dim)
        .map(|k| ((k as f64 + 1.0) * 0.618_033_988_75).fract() - 0.5)
        .collect();
    let (mut u, mut ku) = (vec![0.0; dim], vec![0.0; dim]);
    let mut lambda = 0.0;
    for _ in 0..iterations {
        let norm = y.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            break;
        }
        for k in 0..dim {
            y[k] /= norm;
            u[k] = y[k] / m[k].sqrt();
        }
        directional(bha, &base, &u, what, &mut ku);
        lambda = 0.0;
        for k in 0..dim {
            ku[k] /= m[k].sqrt();
            lambda += y[k] * ku[k];
        }
        std::mem::swap(&mut y, &mut ku);
    }
    bha.state.bodies.copy_from_slice(&base);
    let norm = y.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    y.iter_mut().for_each(|x| *x /= norm);
    (lambda.max(0.0), y)
}

/// Wall and stick springs acting on a body resting on the low side (normal −y, tangent x).
struct Contact {
    on: bool,
    tangential: (f64, f64),
    axial: (f64, f64),
}

fn stick(cfg: &crate::Config, f: &crate::friction::FrictionParams) -> (f64, f64) {
    if cfg.friction_mode == FrictionMode::Off {
        (0.0, 0.0)
    } else {
        (f.stick_stiffness, f.stick_damping)
    }
}

/// Generalised force of the contact springs on `x` (displacements or velocities) for
/// stiffness/damping pick `which` (0 stiffness, 1 damping), added into `out` (as +K x).
fn contact_term(bha: &Bha, c: &Contact, x: &[f64], which: usize, out: &mut [f64]) {
    if !c.on {
        return;
    }
    let pick = |p: (f64, f64)| if which == 0 { p.0 } else { p.1 };
    for i in 0..bha.assembly.props.len() {
        let d = &x[6 * i..6 * i + 6];
        let o = &mut out[6 * i..6 * i + 6];
        for cp in
            &bha.assembly.contacts[bha.assembly.contact_first[i]..bha.assembly.contact_first[i + 1]]
        {
            let (r, s) = (cp.radius, cp.offset);
            // A point s along the axis: lateral y − s θ_x, x + s θ_y.
            let wall = pick((cp.wall.stiffness, cp.wall.damping)) * (d[1] - s * d[3]);
            o[1] += wall;
            o[3] -= s * wall;
            // Contact point slip on the low side: tangential v_x + s ω_y + r ω_z, axial
            // v_z − r ω_x.
            let st = pick(c.tangential) * (d[0] + s * d[4] + r * d[5]);
            o[0] += st;
            o[4] += s * st;
            o[5] += r * st;
            let sa = pick(c.axial) * (d[2] - r * d[3]);
            o[2] += sa;
            o[3] -= r * sa;
        }
    }
}

/// Does the linearised leapfrog at step `h` blow up? Runs it from a start with a share of
/// every DOF and compares the discrete energy after 1500 steps with that after 500: past the
/// limit the error grows by orders of magnitude per hundred steps.
fn unstable(bha: &mut Bha, base: &[BodyState], c: &Contact, h: f64) -> bool {
    let m = mass_diagonal(bha);
    let dim = m.len();
    let mut u: Vec<f64> = (0..dim)
        .map(|k| (((k as f64 + 1.0) * 0.754_877_666).fract() - 0.5) * 1e-3 / m[k].sqrt())
        .collect();
    let mut v = vec![0.0; dim];
    let (mut ku, mut cv, mut a) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
    let accel = |bha: &mut Bha,
                 u: &[f64],
                 v: &[f64],
                 ku: &mut Vec<f64>,
                 cv: &mut Vec<f64>,
                 a: &mut Vec<f64>| {
        directional(bha, base, u, Perturb::Displacement, ku);
        contact_term(bha, c, u, 0, ku);
        directional(bha, base, v, Perturb::Velocity, cv);
        contact_term(bha, c, v, 1, cv);
        for k in 0..dim {
            a[k] = -(ku[k] + cv[k]) / m[k];
        }
    };
    let energy = |u: &[f64], v: &[f64], ku: &[f64]| {
        (0..dim)
            .map(|k| 0.5 * (m[k] * v[k] * v[k] + u[k] * ku[k]))
            .sum::<f64>()
    };
    // The kicks' implicit torsional dampers, as `Bha::kick` takes them (on perturbations: the
    // top damper pulls towards 0).
    let dampers = crate::spin_dampers::SpinDampers::new(
        &bha.assembly.props,
        &bha.assembly.spin_damping,
        bha.top_spin_damper().0,
        0.5 * h,
    );
    let mut spin = vec![0.0; dim / 6];
    let mut damp = |v: &mut [f64]| {
        for (i, w) in spin.iter_mut().enumerate() {
            *w = v[6 * i + 5];
        }
        dampers.solve(&mut spin, |w| w, 0.0);
        for (i, w) in spin.iter().enumerate() {
            v[6 * i + 5] = *w;
        }
    };
    accel(bha, &u, &v, &mut ku, &mut cv, &mut a);
    let mut e500 = 0.0;
    for n in 1..=1500 {
        for k in 0..dim {
            v[k] += 0.5 * h * a[k];
        }
        damp(&mut v);
        for k in 0..dim {
            u[k] += h * v[k];
        }
        accel(bha, &u, &v, &mut ku, &mut cv, &mut a);
        for k in 0..dim {
            v[k] += 0.5 * h * a[k];
        }
        damp(&mut v);
        let e = energy(&u, &v, &ku);
        if !e.is_finite() {
            return true;
        }
        if n == 500 {
            e500 = e.abs();
        }
    }
    energy(&u, &v, &ku).abs() > 100.0 * e500.max(1e-300)
}

/// Largest stable step between `stable` (known stable) and `limit` by bisection.
fn probe(bha: &mut Bha, c: &Contact, stable: f64, limit: f64) -> f64 {
    let base = bha.state.bodies.clone();
    let (mut lo, mut hi) = (stable, limit);
    if hi <= lo || !unstable(bha, &base, c, hi) {
        bha.state.bodies.copy_from_slice(&base);
        return hi.max(lo);
    }
    for _ in 0..6 {
        let mid = 0.5 * (lo + hi);
        if unstable(bha, &base, c, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    bha.state.bodies.copy_from_slice(&base);
    lo
}

/// The stability bound of `bha` in its current (straight, resting) state.
pub(crate) fn bound(bha: &mut Bha) -> StabilityBound {
    let (lambda_k, mode) = largest(bha, Perturb::Displacement, 300);
    let (lambda_c, damped) = largest(bha, Perturb::Velocity, 200);
    let gamma_of_stiffest = rayleigh(bha, &mode, Perturb::Velocity).max(0.0);
    let omega2_of_damped = rayleigh(bha, &damped, Perturb::Displacement).max(0.0);
    let cfg = bha.assembly.config.clone();
    // Per-body bounds of the wall (lateral) and of the stick springs (contact point: lateral
    // and spin), added to the joint operator.
    let (mut k_wall, mut c_wall, mut k_stick, mut c_stick) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    if cfg.wall_contact {
        for (i, p) in bha.assembly.props.iter().enumerate() {
            // Each point adds k (1/m + s²/I_x) laterally (a blade end also rocks the body).
            let (mut kw, mut cw, mut ks, mut cs) = (0.0, 0.0, 0.0, 0.0);
            for cp in &bha.assembly.contacts
                [bha.assembly.contact_first[i]..bha.assembly.contact_first[i + 1]]
            {
                // Written so a centre point (s = 0) gives exactly the k/m of before.
                let rock = cp.offset * cp.offset / p.inertia[0];
                kw += cp.wall.stiffness / p.mass + cp.wall.stiffness * rock;
                cw += cp.wall.damping / p.mass + cp.wall.damping * rock;
                if cfg.friction_mode != FrictionMode::Off {
                    let inv = 1.0 / p.mass + cp.radius * cp.radius / p.inertia[2] + rock;
                    let f = cp.friction.map_or(cfg.tangential_friction, |[t, _]| t);
                    ks += f.stick_stiffness * inv;
                    cs += f.stick_damping * inv;
                }
            }
            k_wall = k_wall.max(kw);
            c_wall = c_wall.max(cw);
            k_stick = k_stick.max(ks);
            c_stick = c_stick.max(cs);
        }
    }
    let (k_add, c_add) = (k_wall + k_stick, c_wall + c_stick);
    // (√(4ω² + γ²) − γ)/ω² written without the cancellation.
    let limit = |omega2: f64, gamma: f64| 4.0 / ((4.0 * omega2 + gamma * gamma).sqrt() + gamma);
    // Candidates: the stiffest mode with everything a contact can add; the most damped joint
    // mode (torsion, where the wall does not act but the stick spring does, through the spin).
    let critical = limit(lambda_k + k_add, gamma_of_stiffest + c_add)
        .min(limit(omega2_of_damped + k_stick, lambda_c + c_stick));
    let gamma = lambda_c + c_add;
    // The two candidates bound the limit from below; the probe finds the actual limit of the
    // linearised scheme with every body on the wall and stuck, between that and the undamped
    // joint limit 2/ω_max.
    let contact = Contact {
        tangential: stick(&cfg, &cfg.tangential_friction),
        axial: stick(&cfg, &cfg.axial_friction),
        on: cfg.wall_contact,
    };
    let critical = probe(
        bha,
        &contact,
        critical,
        1.05 * 2.0 / lambda_k.sqrt().max(1e-12),
    );
    let (arg, _) = mode
        .iter()
        .enumerate()
        .fold((0, 0.0f64), |(ai, am), (k, x)| {
            if x.abs() > am {
                (k, x.abs())
            } else {
                (ai, am)
            }
        });
    StabilityBound {
        joint_omega: lambda_k.sqrt(),
        contact_omega: k_add.sqrt(),
        damping_rate: gamma,
        limiting_body: arg / 6,
        limiting_dof: arg % 6,
        critical_step: critical,
        step: (0.85 * critical).min(1e-3),
    }
}
