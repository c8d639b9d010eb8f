//! The internal step: just under the stability limit of what the integrator keeps explicit.
//!
//! The chain's springs and dampers — the joints', the top connection's and the constant-speed
//! motor's — are implicit ([`crate::implicit`]): with A = M + (h²/4) K in the drift the scheme
//! is stable for the explicit springs K_c exactly when h² K_c < 4 M, whatever K, and the
//! kicks' backward Euler on C for any C. What stays explicit: the wall (k_w/m) and stick
//! springs (K (1/m + r_o²/I_z)) and their dampers, the fluid's, and what the chain's linear
//! loads differ from the exact ones by (the top connection's turned lever, bounded by
//! [`top_lever_remainder`]). The leapfrog is stable for a mode ẍ + γ ẋ + ω² x = 0 while
//! h ≤ (√(4ω² + γ²) − γ)/ω² (2/ω undamped); the explicit dampers' largest rate is found by
//! power iteration on finite differences of the loads around the straight BHA (one load
//! evaluation per iteration, no matrix), and the contacts are added as per-body bounds
//! (λ_max(A + B) ≤ λ_max(A) + λ_max(B)). That lower bound then brackets a probe: the
//! linearised scheme with every body resting on the wall with its friction stuck (the worst
//! contact state) is run at trial steps and the largest step that does not blow up is found by
//! bisection, up to [`MAX_INTERNAL_STEP`]. The internal step is 0.85 of it.
//!
//! In the default scenario (coupled, the Table 5.3 BHA below the string) that is the wall and
//! stick springs and dampers on the 90 kg housing bodies: 1.94e-4 s, six internal steps per
//! 1e-3 s communication step (with the joints explicit it was the shear–rocking of those
//! bodies, 1.2e4 rad/s: 1.19e-4 s, nine).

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

/// The parameters that make the internal step short: each explicit spring or damper (the
/// contacts'; the joints' and the top connection's are implicit) on its own, as the per-body rate it adds (k/m or c/m, the
/// same bounds [`bound`] adds) and the step that alone would allow. Those below
/// [`MIN_INTERNAL_STEP`] are returned, shortest first; if none is alone, the three shortest
/// (their combination is). Cheap: no load evaluation.
pub(crate) fn culprits(bha: &Bha) -> Vec<Culprit> {
    let cfg = &bha.assembly.config;
    let props = &bha.assembly.props;
    let min_of = |f: &dyn Fn(&crate::body::BodyProps) -> f64| {
        props.iter().map(f).fold(f64::INFINITY, f64::min)
    };
    let m_min = min_of(&|p| p.mass);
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
    if let Some(t) = &bha.assembly.top {
        let (k_rate, c_rate) = top_lever_remainder(bha, t);
        let c = &cfg.top;
        for (field, value, unit, omega2, gamma) in [
            ("top.axial_stiffness", t.axial, "N/m", k_rate, 0.0),
            ("top.lateral_stiffness", t.lateral, "N/m", k_rate, 0.0),
            ("top_axial_damping", c.axial_damping, "N.s/m", 0.0, c_rate),
            (
                "top.lateral_damping",
                c.lateral_damping,
                "N.s/m",
                0.0,
                c_rate,
            ),
        ] {
            all.push(Culprit {
                field,
                value,
                unit,
                step: limit(omega2, gamma),
            });
        }
    }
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

/// What the implicit chain leaves of the top connection's springs and dampers, as rates on the
/// top body (k/m [1/s²], c/m [1/s]). The chain takes their lever along the hole axis
/// ([`crate::implicit`]); on a body tilted by α the lever turns by α and couples the axial and
/// lateral pulls with the tilt by α times each, explicitly. The hole bounds the tilt at
/// clearance / half length.
fn top_lever_remainder(bha: &Bha, t: &crate::assembly::TopSprings) -> (f64, f64) {
    let Some(p) = bha.assembly.props.last() else {
        return (0.0, 0.0);
    };
    let clearance = (bha.assembly.config.wellbore_radius - p.outer_radius).max(0.0);
    let tilt = (clearance / p.half_length).min(1.0);
    (
        (t.axial + t.lateral) * tilt / p.mass,
        (t.axial_damping + t.lateral_damping) * tilt / p.mass,
    )
}

/// The longest internal step [s]: a communication step of 1e-3 s or less is one internal step.
pub const MAX_INTERNAL_STEP: f64 = 1e-3;

/// What limits the internal step, and the step chosen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StabilityBound {
    /// Bound of the wall and stick springs: √(max k/m) [rad/s].
    pub contact_omega: f64,
    /// Largest damping rate γ of the explicit dampers (wall, stick, fluid) [1/s].
    pub damping_rate: f64,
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
        .flat_map(|p| p.mass_diagonal())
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

fn stick(cfg: &crate::Config, f: &stick_slip::FrictionParams) -> (f64, f64) {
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
    // The chain's implicit dampers and springs, as `Bha::kick` and `Bha::drift` take them (the
    // straight start's body frames are the inertial one; on perturbations the anchors stand
    // still).
    let mut implicit = crate::implicit::Implicit::new(&bha.assembly);
    let mut chain = vec![[0.0; 6]; dim / 6];
    enum Solve {
        Kick(f64),
        Drift,
    }
    use Solve::{Drift, Kick};
    let mut through = |v: &mut [f64], solve: Solve| {
        for (c, v) in chain.iter_mut().zip(v.chunks_exact(6)) {
            c.copy_from_slice(v);
        }
        match solve {
            Drift => implicit.drift_of(h, &mut chain, Default::default()),
            Kick(k) => implicit.damp_of(k, &mut chain),
        }
        for (c, v) in chain.iter().zip(v.chunks_exact_mut(6)) {
            v.copy_from_slice(c);
        }
    };
    accel(bha, &u, &v, &mut ku, &mut cv, &mut a);
    let mut e500 = 0.0;
    for n in 1..=1500 {
        for k in 0..dim {
            v[k] += 0.5 * h * a[k];
        }
        through(&mut v, Kick(0.5 * h));
        let mut w = v.clone();
        through(&mut w, Drift);
        for k in 0..dim {
            u[k] += h * w[k];
        }
        accel(bha, &u, &v, &mut ku, &mut cv, &mut a);
        for k in 0..dim {
            v[k] += 0.5 * h * a[k];
        }
        through(&mut v, Kick(0.5 * h));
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
    // A lower bound from sums of bounds, so stable but for what they leave out (the joints'
    // departure from their linear part): checked, and halved where it is not.
    for _ in 0..10 {
        if !unstable(bha, &base, c, lo) {
            break;
        }
        (hi, lo) = (lo, 0.5 * lo);
    }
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
    let (lambda_c, _) = largest(bha, Perturb::Velocity, 200);
    let cfg = bha.assembly.config.clone();
    // Per-body bounds of the wall (lateral) and of the stick springs (contact point: lateral
    // and spin): the explicit springs.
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
    // The joints are implicit (`crate::stiff_joints`): what bounds the step is what is
    // explicit, the contact springs and every damper but the torsional ones. Their sum bounds
    // the limit from below; the probe finds the actual limit of the linearised scheme with
    // every body on the wall and stuck, up to the longest internal step.
    let gamma = lambda_c + c_add;
    let contact = Contact {
        tangential: stick(&cfg, &cfg.tangential_friction),
        axial: stick(&cfg, &cfg.axial_friction),
        on: cfg.wall_contact,
    };
    // The top connection's turned lever, which the straight probe does not see.
    let (k_top, c_top) = bha
        .assembly
        .top
        .map_or((0.0, 0.0), |t| top_lever_remainder(bha, &t));
    let critical = probe(
        bha,
        &contact,
        limit(k_add + k_top, gamma + c_top).min(MAX_INTERNAL_STEP),
        MAX_INTERNAL_STEP / 0.85,
    )
    .min(limit(k_top, c_top));
    StabilityBound {
        contact_omega: k_add.sqrt(),
        damping_rate: gamma,
        critical_step: critical,
        step: (0.85 * critical).min(MAX_INTERNAL_STEP),
    }
}
