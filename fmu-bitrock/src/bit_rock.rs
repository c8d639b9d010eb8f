//! Bit–rock interaction (thesis §3.6, §4.5, Appx C "TOB effort source", "Rock compliance";
//! docs/MODEL.md §5): WOB from the rock spring against the bottom-hole profile, torque on bit
//! from a velocity-dependent friction law plus a cutting term, rate of penetration from WOB and
//! speed.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Model constants of docs/MODEL.md §5; every one is a tunable FMU parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BitRockParams {
    /// Rock contact stiffness k_c [N/m] (Appx C "Rock compliance" 1/k_c).
    pub rock_stiffness: f64,
    /// Rock contact damping c_r [N·s/m].
    pub rock_damping: f64,
    /// Bottom-hole profile amplitude s_0 [m] (eq 3.26; Appx C 1e-4, Table B.1 lists 1e-3).
    #[serde(deserialize_with = "quantity::de::length")]
    pub profile_amplitude: f64,
    /// Bottom-hole profile lobes b per revolution [1] (eq 3.26, b = 1).
    pub profile_lobes: f64,
    /// Bit radius r_b [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub bit_radius: f64,
    /// Friction law μ(φ̇) = μ0 (tanh φ̇ + α φ̇/(1 + β |φ̇|^{2γ}) + ν φ̇) (eq 3.32).
    pub friction_mu0: f64,
    pub friction_alpha: f64,
    pub friction_beta: f64,
    pub friction_gamma: f64,
    pub friction_nu: f64,
    /// Cutting coefficient ξ [1] (eq 3.31).
    pub cutting_xi: f64,
    /// ROP = C1 · WOB · √φ̇ + C2 (eq 3.34): C1 [m/(s·N·√(rad/s))].
    pub rop_c1: f64,
    /// C2 [m/s]; negative: a threshold WOB below which the bit does not penetrate.
    #[serde(deserialize_with = "quantity::de::speed")]
    pub rop_c2: f64,
    /// W_fs [N]: below this WOB the bit only rubs (no cutting torque, eq 3.27).
    #[serde(deserialize_with = "quantity::de::force")]
    pub cutting_threshold_wob: f64,
    /// Distance between the bit and the hole bottom at bit_position = 0 [m]: the bit starts
    /// off bottom by this much.
    #[serde(deserialize_with = "quantity::de::length")]
    pub initial_gap: f64,
    /// Measured depth of the hole bottom at the start [m]; `hole_depth` grows from it.
    #[serde(deserialize_with = "quantity::de::length")]
    pub initial_hole_depth: f64,
}

impl Default for BitRockParams {
    fn default() -> Self {
        BitRockParams {
            rock_stiffness: 1.16e9,
            rock_damping: 1.5e5,
            profile_amplitude: 1e-4,
            profile_lobes: 1.0,
            bit_radius: 0.0795,
            friction_mu0: 0.06,
            friction_alpha: 2.0,
            friction_beta: 1.0,
            friction_gamma: 1.0,
            friction_nu: 0.01,
            cutting_xi: 1.0,
            rop_c1: 1.35e-8,
            rop_c2: -1.9e-4,
            cutting_threshold_wob: 10e3,
            initial_gap: 0.0,
            initial_hole_depth: 4340.0,
        }
    }
}

type Parameter = fmi2::Parameter<BitRockParams>;

const INF: f64 = f64::INFINITY;

#[rustfmt::skip]
pub const PARAMETERS: [Parameter; 16] = [
    Parameter::real("rock_stiffness", "N/m", "Rock contact stiffness k_c", (1e3, INF), |p| &mut p.rock_stiffness).tunable(),
    Parameter::real("rock_damping", "N.s/m", "Rock contact damping c_r", (0.0, INF), |p| &mut p.rock_damping).tunable(),
    Parameter::real("profile_amplitude", "m", "Bottom-hole profile amplitude s_0 (eq 3.26)", (0.0, INF), |p| &mut p.profile_amplitude).tunable(),
    Parameter::real("profile_lobes", "1", "Bottom-hole profile lobes b per revolution (eq 3.26)", (0.1, INF), |p| &mut p.profile_lobes).tunable(),
    Parameter::real("bit_radius", "m", "Bit radius r_b", (0.01, INF), |p| &mut p.bit_radius).tunable(),
    Parameter::real("friction_mu0", "1", "Friction law mu_0 (eq 3.32)", (0.0, INF), |p| &mut p.friction_mu0).tunable(),
    Parameter::real("friction_alpha", "", "Friction law alpha [s/rad] (eq 3.32)", (0.0, INF), |p| &mut p.friction_alpha).tunable(),
    Parameter::real("friction_beta", "", "Friction law beta [(s/rad)^(2 gamma)] (eq 3.32)", (0.0, INF), |p| &mut p.friction_beta).tunable(),
    Parameter::real("friction_gamma", "1", "Friction law exponent gamma (eq 3.32)", (0.01, INF), |p| &mut p.friction_gamma).tunable(),
    Parameter::real("friction_nu", "", "Friction law nu [s/rad] (eq 3.32)", (0.0, INF), |p| &mut p.friction_nu).tunable(),
    Parameter::real("cutting_xi", "1", "Cutting torque coefficient xi (eq 3.31)", (0.0, INF), |p| &mut p.cutting_xi).tunable(),
    Parameter::real("rop_c1", "", "ROP coefficient C1 [m/(s N sqrt(rad/s))] in ROP = C1 WOB sqrt(speed) + C2 (eq 3.34)", (0.0, INF), |p| &mut p.rop_c1).tunable(),
    Parameter::real("rop_c2", "m/s", "ROP offset C2 (eq 3.34); negative gives a threshold WOB", (-INF, INF), |p| &mut p.rop_c2).tunable(),
    Parameter::real("cutting_threshold_wob", "N", "W_fs: below this WOB the bit only rubs, no cutting torque", (0.0, INF), |p| &mut p.cutting_threshold_wob).tunable(),
    Parameter::real("initial_gap", "m", "Gap between bit and hole bottom at bit_position = 0 (start off bottom)", (0.0, INF), |p| &mut p.initial_gap).tunable(),
    Parameter::real("initial_hole_depth", "m", "Measured depth of the hole bottom at the start", (0.0, INF), |p| &mut p.initial_hole_depth).tunable(),
];

impl BitRockParams {
    /// Refuse values outside the physical range, naming the parameter and the value.
    pub fn validate(&self) -> Result<(), String> {
        fmi2::parameter::check(&PARAMETERS, self).map_err(|e| format!("bit-rock {e}"))
    }

    /// μ(φ̇) of eq 3.32; odd in φ̇, so it always opposes the rotation.
    pub fn friction_coefficient(&self, speed: f64) -> f64 {
        let w = speed;
        self.friction_mu0
            * (w.tanh()
                + self.friction_alpha * w
                    / (1.0 + self.friction_beta * w.abs().powf(2.0 * self.friction_gamma))
                + self.friction_nu * w)
    }
}

/// The bit's motion as the bit–rock law sees it (the FMU's inputs): the bit port's.
pub use fmi2::port::BitMotion;

/// Everything the law gives at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BitRockForces {
    /// Weight on bit [N], ≥ 0.
    pub wob: f64,
    /// Torque on bit [N·m], positive resisting clockwise rotation.
    pub tob: f64,
    pub torque_friction: f64,
    pub torque_cutting: f64,
    /// Rate of penetration [m/s], ≥ 0.
    pub rop: f64,
    /// Depth of cut per revolution [m] (eq 3.33).
    pub depth_of_cut: f64,
    /// Penetration of the bit into the rock spring [m]; negative: off bottom.
    pub penetration: f64,
    /// Mechanical specific energy [Pa]; 0 while the bit is not cutting (undefined there).
    pub mse: f64,
    pub on_bottom: bool,
}

/// WOB, ROP and torques for a given motion and drilled depth.
///
/// WOB = k δ + c dδ/dt (eq 4.28) with dδ/dt = v − ṡ − ROP and ROP = C1·WOB·√φ̇ + C2 (eq 3.34):
/// WOB appears on both sides, so the pair is solved in closed form instead of lagging ROP.
pub fn evaluate(p: &BitRockParams, m: &BitMotion, drilled: f64) -> BitRockForces {
    let profile = p.profile_amplitude * (p.profile_lobes * m.angle).sin();
    let profile_rate =
        p.profile_amplitude * p.profile_lobes * (p.profile_lobes * m.angle).cos() * m.speed;
    let penetration = m.position - p.initial_gap - profile - drilled;
    let mut out = BitRockForces {
        penetration,
        ..Default::default()
    };
    if penetration <= 0.0 {
        return out;
    }
    let elastic = p.rock_stiffness * penetration + p.rock_damping * (m.velocity - profile_rate);
    if elastic <= 0.0 {
        // In contact but separating faster than the rock relaxes: no pull.
        return out;
    }
    // A bit that does not turn clockwise does not cut (√φ̇ undefined below zero).
    let root_speed = if m.speed > 0.0 { m.speed.sqrt() } else { 0.0 };
    let (wob, rop) = if root_speed > 0.0 {
        let wob =
            (elastic - p.rock_damping * p.rop_c2) / (1.0 + p.rock_damping * p.rop_c1 * root_speed);
        let rop = p.rop_c1 * wob * root_speed + p.rop_c2;
        if wob > 0.0 && rop > 0.0 {
            (wob, rop)
        } else {
            (elastic, 0.0)
        }
    } else {
        (elastic, 0.0)
    };
    let r = p.bit_radius;
    let torque_friction = wob * r * p.friction_coefficient(m.speed);
    // eq 3.33, capped at the bit radius: deeper cuts per turn are not physical.
    let depth_of_cut = if m.speed > 0.0 {
        (2.0 * PI * rop / m.speed).min(r)
    } else {
        0.0
    };
    // eq 3.27–3.31 with the erratum of docs/MODEL.md §5.3: cutting adds to friction when
    // WOB > W_fs, φ̇ > 0.
    let torque_cutting = if wob > p.cutting_threshold_wob && m.speed > 0.0 {
        wob * r * p.cutting_xi * (depth_of_cut / r).sqrt()
    } else {
        0.0
    };
    let tob = torque_friction + torque_cutting;
    let area = PI * r * r;
    let mse = if rop > 0.0 {
        wob / area + m.speed * tob / (area * rop)
    } else {
        0.0
    };
    out.wob = wob;
    out.rop = rop;
    out.tob = tob;
    out.torque_friction = torque_friction;
    out.torque_cutting = torque_cutting;
    out.depth_of_cut = depth_of_cut;
    out.mse = mse;
    out.on_bottom = true;
    out
}

/// First-order expansion of WOB and TOB about the motion and time they were evaluated at
/// (docs/PORTS.md, "interface linearisation"), for the unit that integrates the bit's motion:
///
///   F(τ) = max(0, F + F_x (x(τ) − x_r) + F_v (v(τ) − v_r) + F_t (τ − t_r)),
///   T(τ) = T + T_F (F(τ) − F) + T_ω (ω(τ) − ω_r), and 0 when F(τ) = 0.
///
/// F_t is the rate at which the force changes with the bit's axial motion held at the
/// reference while the bit turns on at ω_r and the hole is drilled on at the ROP (the rock
/// recedes from a bit that stands still). With it the expansion is exact for the linear rock
/// spring in any coupling order, which is what lets the upper unit integrate the stiff contact
/// inside its own step. Off bottom (or leaving it faster than the rock relaxes) F = T = 0 and
/// the expansion is the contact's own about the point of touch: F_x = k, F_v = c, with x_r
/// where k δ + c (v − ṡ) would reach 0 at the present velocity, so the upper unit sees the
/// bit land inside its step instead of one exchange late (with a delayed touch a Jacobi
/// master made the bit bounce from its first contact at 3.2e-3 s).
/// The type is the port contract's ([`fmi2::port::LoadExpansion`]), which the BHA and the string
/// follow.
pub use fmi2::port::LoadExpansion as Linearisation;

/// [`Linearisation`] of [`evaluate`] at `m` and `time`, `at` being `evaluate`'s result there:
/// the law's own derivatives in closed form, branch by branch as `evaluate` takes them (the
/// tests check them against central differences of `evaluate`).
pub fn linearise(p: &BitRockParams, m: &BitMotion, at: &BitRockForces, time: f64) -> Linearisation {
    let mut lin = Linearisation {
        reference_time: time,
        reference_position: m.position,
        reference_velocity: m.velocity,
        reference_speed: m.speed,
        ..Default::default()
    };
    let (w, b, r) = (m.speed, p.profile_lobes, p.bit_radius);
    // With the bit held axially the rock recedes at the ROP and the profile turns past it:
    // dδ/dt = −(ṡ + ROP), d(v − ṡ)/dt = −s̈, ṡ = s0 b cos(bφ) φ̇, s̈ = −s0 b² sin(bφ) φ̇².
    let profile_rate = p.profile_amplitude * b * (b * m.angle).cos() * w;
    let profile_acceleration = -p.profile_amplitude * b * b * (b * m.angle).sin() * w * w;
    if at.wob <= 0.0 {
        // Touching, the bit rubs before it cuts (ROP = C1 W √φ̇ + C2 < 0 at small W for the
        // law's C2 < 0; below W_fs no cutting torque): F = k δ + c (v − ṡ), T = μ(φ̇) r F.
        // (≤ 0: where δ ≤ 0 the law gives no force even if c v would push; the expansion
        // then starts from 0 here too.)
        let elastic = (p.rock_stiffness * at.penetration
            + p.rock_damping * (m.velocity - profile_rate))
            .min(0.0);
        lin.reference_position = m.position - elastic / p.rock_stiffness;
        lin.force_d_position = p.rock_stiffness;
        lin.force_d_velocity = p.rock_damping;
        lin.force_d_time = -p.rock_stiffness * profile_rate - p.rock_damping * profile_acceleration;
        lin.torque_d_force = r * p.friction_coefficient(w);
        return lin;
    }
    // WOB = (k δ + c (v − ṡ) − c C2)/D while cutting (D = 1 + c C1 √φ̇), k δ + c (v − ṡ) else.
    let divisor = if at.rop > 0.0 {
        1.0 + p.rock_damping * p.rop_c1 * w.sqrt()
    } else {
        1.0
    };
    lin.force_d_position = p.rock_stiffness / divisor;
    lin.force_d_velocity = p.rock_damping / divisor;
    lin.force_d_time = (-p.rock_stiffness * (profile_rate + at.rop)
        - p.rock_damping * profile_acceleration)
        / divisor;
    // TOB = W r μ(φ̇) + W r ξ √(d/r), d = min(2π ROP/φ̇, r), ROP = C1 W √φ̇ + C2 (eq 3.27–3.33).
    let g = p.friction_beta * w.abs().powf(2.0 * p.friction_gamma);
    let friction_slope = p.friction_mu0
        * (1.0 - w.tanh().powi(2)
            + p.friction_alpha * (1.0 + g * (1.0 - 2.0 * p.friction_gamma)) / (1.0 + g).powi(2)
            + p.friction_nu);
    lin.torque_d_force = r * p.friction_coefficient(w);
    lin.torque_d_speed = at.wob * r * friction_slope;
    if at.torque_cutting > 0.0 && at.depth_of_cut < r {
        let root = (at.depth_of_cut / r).sqrt();
        let per_depth = at.wob * p.cutting_xi / (2.0 * root);
        let depth_d_force = 2.0 * PI * p.rop_c1 / w.sqrt();
        let depth_d_speed = 2.0 * PI * (0.5 * p.rop_c1 * at.wob / w.sqrt() - at.rop / w) / w;
        lin.torque_d_force += r * p.cutting_xi * root + per_depth * depth_d_force;
        lin.torque_d_speed += per_depth * depth_d_speed;
    } else if at.torque_cutting > 0.0 {
        lin.torque_d_force += r * p.cutting_xi;
    }
    lin
}

/// The steady ROP [m/s] at which the law carries `wob` with the bit turning at `speed`:
/// eq 3.34, ROP = C1 · WOB · √ω + C2, and 0 where that is negative (the bit only rubs).
pub fn steady_rop(p: &BitRockParams, wob: f64, speed: f64) -> f64 {
    (p.rop_c1 * wob * speed.max(0.0).sqrt() + p.rop_c2).max(0.0)
}

/// The closed-form steady state for a bit advancing at `velocity` while turning at `speed`
/// with the profile flat: the hole is drilled as fast as the bit advances, ROP = v, so
/// WOB = (v − C2)/(C1 √φ̇) and δ = WOB/k. Used by the tests as the analytic reference.
pub fn steady_state(p: &BitRockParams, velocity: f64, speed: f64) -> BitRockForces {
    let wob = (velocity - p.rop_c2) / (p.rop_c1 * speed.sqrt());
    let drilled_at_zero = -wob / p.rock_stiffness - p.initial_gap;
    evaluate(
        &BitRockParams {
            profile_amplitude: 0.0,
            ..p.clone()
        },
        &BitMotion {
            position: 0.0,
            velocity,
            angle: 0.0,
            speed,
        },
        drilled_at_zero,
    )
}

/// Largest internal step [s]: RK4 on dd/dt = ROP(d) is stable for h·λ < 2.78 with
/// λ = C1 √φ̇ k/(1 + c C1 √φ̇) ≈ 200 1/s at the thesis's largest C1 and 20 rad/s, and the
/// profile (period 2π/(b φ̇) ≈ 0.3 s) is resolved many times over.
pub const MAX_INTERNAL_STEP: f64 = 1e-3;

/// The bit–rock unit: parameters, inputs, the drilled depth (its only state) and outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BitRock {
    pub params: BitRockParams,
    pub motion: BitMotion,
    /// Depth drilled since the start, ∫ROP dt [m].
    pub drilled: f64,
    pub forces: BitRockForces,
    /// The loads' expansion for the unit that moves the bit.
    pub linearisation: Linearisation,
    /// Measured depth of the hole bottom [m].
    pub hole_depth: f64,
    /// Time the motion and outputs belong to [s].
    pub time: f64,
    /// The time the motion inputs belong to, when the unit above says (`bit_motion_time`);
    /// earlier than `time` (or never set): they belong to the start of the step [s].
    pub motion_time: f64,
}

impl BitRock {
    pub fn new(params: BitRockParams) -> Result<Self, String> {
        params.validate()?;
        let mut unit = BitRock {
            hole_depth: params.initial_hole_depth,
            params,
            motion: BitMotion::default(),
            drilled: 0.0,
            forces: BitRockForces::default(),
            linearisation: Linearisation::default(),
            time: 0.0,
            motion_time: 0.0,
        };
        unit.update_outputs();
        Ok(unit)
    }

    /// The bit's motion at this unit's time: the inputs moved back by how far they lead it.
    fn motion_now(&self) -> BitMotion {
        motion_at(&self.motion, self.motion_time, self.time)
    }

    pub fn update_outputs(&mut self) {
        let now = self.motion_now();
        self.forces = evaluate(&self.params, &now, self.drilled);
        self.linearisation = linearise(&self.params, &now, &self.forces, self.time);
        self.hole_depth = self.params.initial_hole_depth + self.drilled;
    }

    /// Advance by `h` with the bit's velocity and speed held and its position and angle
    /// extrapolated from them (docs/PORTS.md §4.1), classic RK4 on the drilled depth. The motion
    /// is left at its extrapolated value at the end of the step, so the outputs belong to `t + h`.
    pub fn step(&mut self, h: f64) {
        let n = (h / MAX_INTERNAL_STEP).ceil().max(1.0);
        let dt = h / n;
        // A master that steps the BHA before this unit hands over the bit's motion at the end
        // of the step; with `motion_time` it is extrapolated from when it belongs to.
        let start = self.motion_now();
        self.drilled = drill(&start, self.drilled, n, dt, |m, d| {
            evaluate(&self.params, m, d).rop
        });
        self.time += h;
        self.motion = start.advanced(h);
        self.update_outputs();
    }
}

/// The bit's motion `motion` (its inputs, belonging to `motion_time`) at the unit's `time`:
/// moved back by how far it leads, held where it lags (then it belongs to the step's start).
pub fn motion_at(motion: &BitMotion, motion_time: f64, time: f64) -> BitMotion {
    motion.advanced(-(motion_time - time).max(0.0))
}

/// The depth drilled after `n` internal steps of `dt` from `drilled`: classic RK4 on
/// dd/dt = `rop`(motion, d), the motion advanced from `start` along its held velocity and speed
/// (docs/PORTS.md §4.1). The rock contact every drilling law shares (the table law's too).
pub fn drill(
    start: &BitMotion,
    drilled: f64,
    n: f64,
    dt: f64,
    rop: impl Fn(&BitMotion, f64) -> f64,
) -> f64 {
    let rate = |tau: f64, drilled: f64| rop(&start.advanced(tau), drilled);
    let mut d = drilled;
    for k in 0..n as usize {
        let tau = k as f64 * dt;
        let k1 = rate(tau, d);
        let k2 = rate(tau + 0.5 * dt, d + 0.5 * dt * k1);
        let k3 = rate(tau + 0.5 * dt, d + 0.5 * dt * k2);
        let k4 = rate(tau + dt, d + dt * k3);
        d += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(unit: &mut BitRock, seconds: f64, h: f64) {
        for _ in 0..(seconds / h).round() as usize {
            unit.step(h);
        }
    }

    #[test]
    fn settles_at_the_closed_form_steady_state() {
        let params = BitRockParams {
            profile_amplitude: 0.0,
            ..Default::default()
        };
        let (velocity, speed) = (5e-3, 18.9);
        let expect = steady_state(&params, velocity, speed);
        let mut unit = BitRock::new(params).unwrap();
        unit.motion = BitMotion {
            velocity,
            speed,
            ..Default::default()
        };
        run(&mut unit, 3.0, 1e-4);
        let got = unit.forces;
        for (name, g, e) in [
            ("WOB", got.wob, expect.wob),
            ("TOB", got.tob, expect.tob),
            ("ROP", got.rop, expect.rop),
        ] {
            assert!(((g - e) / e).abs() < 1e-3, "{name}: {g} vs closed form {e}");
        }
        assert!((expect.rop - velocity).abs() < 1e-12);
    }

    /// The reference: central differences of `evaluate` itself, steps small against the
    /// motion's scales and large against rounding (WOB ≈ 1e5 N moves by ~10 N).
    fn finite_differences(
        p: &BitRockParams,
        m: &BitMotion,
        drilled: f64,
        at: &BitRockForces,
        time: f64,
    ) -> Linearisation {
        let mut lin = Linearisation {
            reference_time: time,
            reference_position: m.position,
            reference_velocity: m.velocity,
            reference_speed: m.speed,
            ..Default::default()
        };
        if at.wob <= 0.0 {
            return lin;
        }
        let shifted = |dx: f64, dv: f64, dw: f64, dt: f64| {
            let moved = BitMotion {
                position: m.position + dx,
                velocity: m.velocity + dv,
                angle: m.angle + m.speed * dt,
                speed: m.speed + dw,
            };
            evaluate(p, &moved, drilled + at.rop * dt)
        };
        let (dx, dv, dt) = (1e-8, 1e-5, 1e-6);
        let dw = 1e-6 * m.speed.abs().max(1.0);
        let (xp, xm) = (shifted(dx, 0.0, 0.0, 0.0), shifted(-dx, 0.0, 0.0, 0.0));
        let (vp, vm) = (shifted(0.0, dv, 0.0, 0.0), shifted(0.0, -dv, 0.0, 0.0));
        let (tp, tm) = (shifted(0.0, 0.0, 0.0, dt), shifted(0.0, 0.0, 0.0, -dt));
        let (wp, wm) = (shifted(0.0, 0.0, dw, 0.0), shifted(0.0, 0.0, -dw, 0.0));
        lin.force_d_position = (xp.wob - xm.wob) / (2.0 * dx);
        lin.force_d_velocity = (vp.wob - vm.wob) / (2.0 * dv);
        lin.force_d_time = (tp.wob - tm.wob) / (2.0 * dt);
        if xp.wob != xm.wob {
            lin.torque_d_force = (xp.tob - xm.tob) / (xp.wob - xm.wob);
        }
        // ∂T/∂φ̇ at fixed x, less what comes through WOB's own (small) speed dependence.
        lin.torque_d_speed =
            (wp.tob - wm.tob - lin.torque_d_force * (wp.wob - wm.wob)) / (2.0 * dw);
        lin
    }

    #[test]
    fn the_closed_form_linearisation_matches_finite_differences_of_the_law() {
        let p = BitRockParams::default();
        let cases = [
            (1.2e-4, 5e-3, 18.9, 0.7), // cutting, profile mid-slope
            (9.5e-5, 0.0, 10.0, 2.0),  // below W_fs: rubbing only
            (1e-4, -2e-3, 3.0, 4.0),   // slow, bit backing off
            (1e-4, 1e-3, -1.5, 1.0),   // turning backwards: no cutting
        ];
        for (position, velocity, speed, angle) in cases {
            let m = BitMotion {
                position,
                velocity,
                angle,
                speed,
            };
            let at = evaluate(&p, &m, 0.0);
            assert!(at.wob > 0.0, "case {m:?} must press on the rock");
            let (got, expect) = (
                linearise(&p, &m, &at, 1.0),
                finite_differences(&p, &m, 0.0, &at, 1.0),
            );
            for (name, g, e, scale) in [
                (
                    "dW/dx",
                    got.force_d_position,
                    expect.force_d_position,
                    expect.force_d_position,
                ),
                (
                    "dW/dv",
                    got.force_d_velocity,
                    expect.force_d_velocity,
                    expect.force_d_velocity,
                ),
                (
                    "dW/dt",
                    got.force_d_time,
                    expect.force_d_time,
                    1e-3 * p.rock_stiffness,
                ),
                (
                    "dT/dW",
                    got.torque_d_force,
                    expect.torque_d_force,
                    expect.torque_d_force,
                ),
                (
                    "dT/dspeed",
                    got.torque_d_speed,
                    expect.torque_d_speed,
                    at.wob * p.bit_radius * 1e-3,
                ),
            ] {
                assert!(
                    (g - e).abs() <= 1e-4 * scale.abs().max(1e-300),
                    "{m:?} {name}: {g} vs differences {e}"
                );
            }
        }
    }

    /// Off bottom the loads are 0 and the expansion is the contact's about its point of
    /// touch: 0 at the motion it was made for, the law itself once the bit has landed and rubs.
    #[test]
    fn off_bottom_the_expansion_lands_the_bit_where_the_law_does() {
        let p = BitRockParams {
            profile_amplitude: 0.0,
            ..Default::default()
        };
        let m = BitMotion {
            position: -3e-4, // 0.3 mm above the rock
            velocity: 2e-3,
            angle: 0.0,
            speed: 12.0,
        };
        let at = evaluate(&p, &m, 0.0);
        assert!(!at.on_bottom && at.wob == 0.0);
        let lin = linearise(&p, &m, &at, 2.0);
        let expanded = |x: f64, v: f64, dt: f64| {
            (lin.force_d_position * (x - lin.reference_position)
                + lin.force_d_velocity * (v - lin.reference_velocity)
                + lin.force_d_time * dt)
                .max(0.0)
        };
        assert_eq!(expanded(m.position, m.velocity, 0.0), 0.0);
        // landed: 2 µm into the rock at 1 mm/s, WOB ≈ 2.5 kN, below W_fs and the ROP threshold
        let (x, v) = (2e-6, 1e-3);
        let law = evaluate(
            &p,
            &BitMotion {
                position: x,
                velocity: v,
                ..m
            },
            0.0,
        );
        assert!(
            law.wob > 1e3 && law.rop == 0.0 && law.torque_cutting == 0.0,
            "{law:?}"
        );
        let force = expanded(x, v, 1e-4);
        assert!(
            (force - law.wob).abs() < 1e-9 * law.wob,
            "WOB {force} vs {}",
            law.wob
        );
        let torque =
            lin.torque_d_force * force + lin.torque_d_speed * (m.speed - lin.reference_speed);
        assert!(
            (torque - law.tob).abs() < 1e-9 * law.tob,
            "TOB {torque} vs {}",
            law.tob
        );
    }

    #[test]
    fn the_linearisation_is_the_law_s_own_slope() {
        // Steady drilling: WOB = (k δ + c δ' − c C2)/(1 + c C1 √φ̇), so ∂W/∂x = k/(1 + c C1 √φ̇),
        // ∂W/∂v = c/(1 + c C1 √φ̇), and with the bit held the rock recedes at the ROP:
        // ∂W/∂t = −k ROP/(1 + c C1 √φ̇) (flat profile).
        let p = BitRockParams {
            profile_amplitude: 0.0,
            ..Default::default()
        };
        let (velocity, speed) = (5e-3, 18.9);
        let at = steady_state(&p, velocity, speed);
        let drilled = -at.wob / p.rock_stiffness - p.initial_gap;
        let m = BitMotion {
            velocity,
            speed,
            ..Default::default()
        };
        let lin = linearise(&p, &m, &at, 3.0);
        let divisor = 1.0 + p.rock_damping * p.rop_c1 * speed.sqrt();
        for (name, got, expect) in [
            ("dW/dx", lin.force_d_position, p.rock_stiffness / divisor),
            ("dW/dv", lin.force_d_velocity, p.rock_damping / divisor),
            (
                "dW/dt",
                lin.force_d_time,
                -p.rock_stiffness * at.rop / divisor,
            ),
        ] {
            assert!(
                ((got - expect) / expect).abs() < 1e-5,
                "{name}: {got} vs {expect}"
            );
        }
        assert_eq!(lin.reference_time, 3.0);
        // The expansion predicts the law at a nearby motion and time to second order.
        let (dx, dv, dw, dt) = (2e-6, 1e-3, 0.05, 2e-4);
        let moved = BitMotion {
            position: dx,
            velocity: velocity + dv,
            angle: (speed + dw) * dt,
            speed: speed + dw,
        };
        let exact = evaluate(&p, &moved, drilled + at.rop * dt);
        let force =
            at.wob + lin.force_d_position * dx + lin.force_d_velocity * dv + lin.force_d_time * dt;
        let torque = at.tob + lin.torque_d_force * (force - at.wob) + lin.torque_d_speed * dw;
        assert!(
            (force - exact.wob).abs() < 1e-3 * (exact.wob - at.wob).abs(),
            "WOB {force} vs {}",
            exact.wob
        );
        assert!(
            (torque - exact.tob).abs() < 2e-2 * (exact.tob - at.tob).abs(),
            "TOB {torque} vs {}",
            exact.tob
        );
    }

    #[test]
    fn torque_at_the_table_3_3_operating_point() {
        // WOB 100 kN, bit speed 14.76 rad/s; thesis Table 3.3 (coupled simulation) values.
        let thesis = [
            (1e-8, 1850.0),
            (2e-8, 2360.0),
            (3e-8, 2750.0),
            (4e-8, 3000.0),
        ];
        for (c1, torque) in thesis {
            let p = BitRockParams {
                rop_c1: c1,
                ..Default::default()
            };
            let velocity = c1 * 1e5 * 14.76_f64.sqrt() + p.rop_c2;
            let s = steady_state(&p, velocity, 14.76);
            assert!((s.wob - 1e5).abs() < 1e-6 * 1e5);
            let error = (s.tob - torque) / torque;
            assert!(
                error.abs() < 0.10,
                "C1 = {c1}: TOB {} vs thesis {torque} ({:+.1} %)",
                s.tob,
                100.0 * error
            );
        }
    }

    #[test]
    fn wob_is_never_negative_and_zero_off_bottom() {
        let p = BitRockParams::default();
        for (position, velocity) in [(-1e-3, 0.0), (1e-6, -1.0), (0.0, 0.0)] {
            let f = evaluate(
                &p,
                &BitMotion {
                    position,
                    velocity,
                    speed: 10.0,
                    ..Default::default()
                },
                0.0,
            );
            assert_eq!(f.wob, 0.0);
            assert_eq!(f.rop, 0.0);
            assert_eq!(f.tob, 0.0);
        }
    }

    #[test]
    fn torque_resists_reverse_rotation_without_cutting() {
        let p = BitRockParams::default();
        let f = evaluate(
            &p,
            &BitMotion {
                position: 1e-4,
                speed: -2.0,
                ..Default::default()
            },
            0.0,
        );
        assert!(f.wob > 0.0);
        assert!(f.tob < 0.0, "TOB {} must oppose negative rotation", f.tob);
        assert_eq!(f.torque_cutting, 0.0);
        assert_eq!(f.rop, 0.0);
    }

    #[test]
    fn below_the_threshold_only_friction_acts() {
        let p = BitRockParams::default();
        let position = 5e3 / p.rock_stiffness; // 5 kN < W_fs = 10 kN
        let f = evaluate(
            &p,
            &BitMotion {
                position,
                speed: 10.0,
                ..Default::default()
            },
            0.0,
        );
        assert!(f.wob > 0.0 && f.wob < p.cutting_threshold_wob);
        assert_eq!(f.torque_cutting, 0.0);
        assert!((f.tob - f.wob * p.bit_radius * p.friction_coefficient(10.0)).abs() < 1e-9);
    }

    #[test]
    fn an_initial_gap_keeps_the_bit_off_bottom_until_it_closes() {
        let p = BitRockParams {
            initial_gap: 0.01,
            profile_amplitude: 0.0,
            ..Default::default()
        };
        let mut unit = BitRock::new(p).unwrap();
        unit.motion = BitMotion {
            velocity: 0.02,
            speed: 10.0,
            ..Default::default()
        };
        run(&mut unit, 0.4, 1e-4);
        assert_eq!(unit.forces.wob, 0.0, "gap 10 mm, 8 mm travelled");
        run(&mut unit, 0.2, 1e-4);
        assert!(unit.forces.wob > 0.0);
    }

    #[test]
    fn the_profile_makes_wob_oscillate_at_the_rotation_frequency() {
        // s0 = 1e-4 m against k_c = 1.16e9 N/m: ±116 kN of forcing at φ̇ (docs/MODEL.md §5.1).
        let p = BitRockParams::default();
        let (velocity, speed) = (5e-3, 18.9);
        let mean = steady_state(&p, velocity, speed).wob;
        let mut unit = BitRock::new(p).unwrap();
        unit.motion = BitMotion {
            velocity,
            speed,
            ..Default::default()
        };
        run(&mut unit, 3.0, 1e-4);
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for _ in 0..3400 {
            unit.step(1e-4);
            lo = lo.min(unit.forces.wob);
            hi = hi.max(unit.forces.wob);
        }
        assert!(hi - lo > 0.05 * mean, "WOB range {lo}..{hi} around {mean}");
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let e = BitRock::new(BitRockParams {
            bit_radius: -0.1,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.contains("bit_radius") && e.contains("-0.1"), "{e}");
        let e = BitRock::new(BitRockParams {
            rock_damping: f64::NAN,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.contains("rock_damping"), "{e}");
    }
}
