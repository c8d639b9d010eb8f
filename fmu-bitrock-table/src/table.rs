//! A data-driven bit–rock law: the bit's response is a user's measured bit-performance table
//! ([`BitPerformance`]: ROP and TOB over a WOB × rotary-speed grid), the route the thesis
//! recommends for an experimentally parameterised bit model; the rock contact is the other
//! laws' (docs/MODEL.md §5.1).
//!
//! # The law
//!
//! - **Contact.** δ = x − g_0 − d, x the bit position (downhole positive), g_0 the start gap,
//!   d = ∫ROP dt the depth drilled (the only state). In contact (δ > 0) the rock pushes with
//!   WOB = k δ + c dδ/dt, dδ/dt = ẋ − ROP; off bottom, or while the bit leaves faster than the
//!   rock relaxes (k δ + c ẋ ≤ 0), WOB = 0. Never negative.
//! - **ROP** = ρ(ω) · R(WOB, ω) while in contact and turning forward (ω > 0), else 0; R the
//!   table's ROP. WOB appears on both sides (through the damper), and R is piecewise linear in
//!   WOB at a fixed speed, so WOB + c ρ R(WOB, ω) = k δ + c ẋ is solved exactly, cell by cell,
//!   instead of lagging ROP (as the thesis law solves its linear ROP in closed form).
//!   [`TableParams::validate`] refuses a table whose ROP falls with WOB so steeply (slope below
//!   −1/c) that the left side would not increase: then the contact force is unique.
//! - **TOB** = sign(ω) · ρ(|ω|) · T(WOB, |ω|), T the table's TOB: it resists the rotation
//!   either way. (The thesis law resists a backward turn with its friction part only; a table
//!   does not split friction from cutting, so backwards it gives the whole measured torque.)
//! - **ρ(|ω|) = min(1, |ω|/ω_s)**, ω_s = `regularisation_speed`: the regularisation at
//!   standstill (below).
//!
//! # Why the regularisation at ω = 0, and why this one
//!
//! A measured table holds the torque a bit takes at (or near) zero speed, T(W, 0) > 0: the
//! static torque that makes a bit stick. Taken as sign(ω) T, that is a jump of 2 T(W, 0) at
//! ω = 0: set-valued at standstill, and a unit that must answer a speed with one torque, to a
//! neighbour that integrates the bit's spin explicitly, cannot give it (the torque would flip
//! sign every step as the speed dithers about 0). The thesis law (`fmu-bitrock`) has no jump
//! there: its friction μ(ω) = μ0 (tanh ω + …) is odd and smooth with μ(0) = 0, and its cutting
//! torque rises continuously from 0 once the ROP threshold is passed (0 at 0.02 rad/s, 3.5 kN·m
//! at 0.08 rad/s at 100 kN with the thesis constants, a slope ≈ 6e4 N·m·s/rad), so TOB(0) = 0
//! and a bit sticks by creeping where the torque of the string above balances the steep
//! torque near standstill. This law does the equivalent: TOB is odd, continuous, 0 at ω = 0,
//! and reaches the table's value at |ω| = ω_s, with a bounded slope T(W, 0)/ω_s in between —
//! a steep viscous friction the neighbour can step (it is published as ∂TOB/∂ω, so a unit that
//! takes the interface linearisation implicitly takes it so too). A bit turned by less torque
//! than the table's near standstill creeps below ω_s: it sticks (test
//! `a_spring_driven_bit_sticks_and_slips`).
//! - A linear ramp, not the thesis's tanh: tanh(|ω|/ω_s) never reaches 1, so it would bias the
//!   measured table at every speed (0.5 % still at 3 ω_s); the ramp reproduces the table exactly
//!   for |ω| ≥ ω_s, and for a given width it has the smallest largest slope, which is what the
//!   explicit stepping of the neighbour sees.
//! - The same factor on ROP: a bit that does not turn does not cut, and the depth of cut per
//!   revolution 2π ROP/ω stays bounded (≤ 2π R/ω_s) as ω → 0 even if the table gives a ROP at
//!   its zero-speed column.
//! - Default ω_s = 0.05 rad/s: the slope T(W, 0)/ω_s is then of the order of the thesis law's
//!   own rise near standstill (7e4 N·m·s/rad for 3.5 kN·m), and a creeping bit counts as stuck
//!   in drillsim's indicators (below 0.1 rad/s).
//!
//! Outside the grid the table is clamped (below its lowest WOB it goes to 0 at WOB = 0):
//! [`crate::performance`] says why. Integration: the drilled depth by RK4, the bit's motion
//! extrapolated inside the step (docs/PORTS.md §4.1), as the thesis unit does.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::performance::BitPerformance;

/// The configuration (the FMU's resources JSON): the table and the scalar parameters of
/// [`PARAMETERS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TableParams {
    /// The bit's measured response (SI).
    pub performance: BitPerformance,
    /// Bit radius r_b [m] (the mechanical specific energy's area).
    #[serde(deserialize_with = "quantity::de::length")]
    pub bit_radius: f64,
    /// Rock contact stiffness k [N/m].
    pub rock_stiffness: f64,
    /// Rock contact damping c [N·s/m].
    pub rock_damping: f64,
    /// ω_s [rad/s]: below this |bit speed| TOB and ROP are scaled by |ω|/ω_s (module docs).
    #[serde(deserialize_with = "quantity::de::angular_speed")]
    pub regularisation_speed: f64,
    /// Distance between the bit and the hole bottom at bit_position = 0 [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub initial_gap: f64,
    /// Measured depth of the hole bottom at the start [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub initial_hole_depth: f64,
}

impl Default for TableParams {
    /// The default table (the thesis law sampled, [`BitPerformance::default`]) on the thesis's
    /// bit and rock (fmu-bitrock's defaults: r_b, k_c, c_r, hole depth).
    fn default() -> Self {
        TableParams {
            performance: BitPerformance::default(),
            bit_radius: 0.0795,
            rock_stiffness: 1.16e9,
            rock_damping: 1.5e5,
            regularisation_speed: 0.05,
            initial_gap: 0.0,
            initial_hole_depth: 4340.0,
        }
    }
}

type Parameter = fmi2::Parameter<TableParams>;

const INF: f64 = f64::INFINITY;

/// The scalar parameters (the table itself is in the resources JSON only). Names, units and
/// ranges as the other bit–rock laws declare them where the meaning is the same.
#[rustfmt::skip]
pub const PARAMETERS: [Parameter; 6] = [
    Parameter::real("bit_radius", "m", "Bit radius r_b (the area of the mechanical specific energy; the bit's response is the table's)", (0.01, INF), |p| &mut p.bit_radius).tunable(),
    Parameter::real("rock_stiffness", "N/m", "Rock contact stiffness k_c: WOB = k_c penetration + c_r penetration rate", (1e3, INF), |p| &mut p.rock_stiffness).tunable(),
    Parameter::real("rock_damping", "N.s/m", "Rock contact damping c_r", (0.0, INF), |p| &mut p.rock_damping).tunable(),
    Parameter::real("regularisation_speed", "rad/s", "Below this |bit speed| the table's TOB and ROP are scaled by |speed|/regularisation_speed: TOB continuous through 0 at standstill, a sticking bit creeps below it", (1e-6, INF), |p| &mut p.regularisation_speed).tunable(),
    Parameter::real("initial_gap", "m", "Gap between bit and hole bottom at bit_position = 0 (start off bottom)", (0.0, INF), |p| &mut p.initial_gap),
    Parameter::real("initial_hole_depth", "m", "Measured depth of the hole bottom at the start", (0.0, INF), |p| &mut p.initial_hole_depth),
];

impl TableParams {
    /// Refuse values outside the physical range and an unusable table, naming the parameter or
    /// the table entry and the value.
    pub fn validate(&self) -> Result<(), String> {
        fmi2::parameter::check(&PARAMETERS, self).map_err(|e| format!("bit-rock (table) {e}"))?;
        self.performance
            .validate()
            .map_err(|e| format!("bit-rock (table): {e}"))?;
        let falling = self.performance.min_rop_slope();
        if 1.0 + self.rock_damping * falling <= 0.0 {
            return Err(format!(
                "bit-rock (table): the table's ROP falls with WOB at {falling:e} m/s per N: with rock_damping = {} N.s/m, WOB + rock_damping ROP(WOB) does not increase there and the contact force is not unique (ROP may fall with WOB no faster than 1/rock_damping)",
                self.rock_damping
            ));
        }
        Ok(())
    }

    /// ρ(|ω|) = min(1, |ω|/ω_s) and dρ/d|ω|.
    fn ramp(&self, speed_abs: f64) -> (f64, f64) {
        if speed_abs < self.regularisation_speed {
            let inv = 1.0 / self.regularisation_speed;
            (speed_abs * inv, inv)
        } else {
            (1.0, 0.0)
        }
    }
}

/// The bit's motion as the law sees it (the FMU's inputs): the bit port's.
pub use fmi2::port::BitMotion;

/// Everything the law gives at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TableForces {
    /// Weight on bit [N], ≥ 0.
    pub wob: f64,
    /// Torque on bit [N·m], positive resisting clockwise rotation.
    pub tob: f64,
    /// Rate of penetration [m/s], ≥ 0.
    pub rop: f64,
    /// Depth of cut per revolution 2π ROP/ω [m]; 0 while the bit does not cut.
    pub depth_of_cut: f64,
    /// Penetration of the bit into the rock spring [m]; negative: off bottom.
    pub penetration: f64,
    /// Mechanical specific energy WOB/A + ω TOB/(A ROP) [Pa]; 0 while the bit does not cut.
    pub mse: f64,
    pub on_bottom: bool,
    /// On bottom with the WOB or |speed| outside the table's grid (clamped there).
    pub outside_table: bool,
}

/// The law's slopes where it was evaluated: what [`linearise`] needs.
#[derive(Debug, Clone, Copy, Default)]
struct Slopes {
    /// k δ + c ẋ [N].
    elastic: f64,
    /// ∂ROP/∂WOB at fixed speed [m/(s·N)], ρ included (0 unless turning forward).
    rop_d_wob: f64,
    /// ∂TOB/∂WOB at fixed speed [m].
    tob_d_wob: f64,
    /// ∂TOB/∂ω at fixed WOB [N·m·s/rad].
    tob_d_speed: f64,
}

/// The WOB and ROP at `elastic` = k δ + c ẋ > 0 and bit speed `speed`, with ρ = `rho`:
/// WOB = elastic − c ROP(WOB) (the damper sees dδ/dt = ẋ − ROP), solved exactly: ROP is
/// piecewise linear in WOB at a fixed speed (knots at 0 and at the table's WOB values, held
/// beyond the last), so WOB + c ρ R(WOB) is too, and the root is found on the first knot
/// interval that brackets it (the lowest root, and the only one for a table that
/// [`TableParams::validate`] accepts).
fn solve(p: &TableParams, elastic: f64, speed: f64, rho: f64) -> (f64, f64) {
    let t = &p.performance;
    let cr = p.rock_damping * rho;
    // A bit that does not turn forward does not cut (a NaN speed neither).
    if speed.is_nan() || speed <= 0.0 {
        return (elastic, 0.0);
    }
    let rate = |wob: f64| t.rop(wob, speed).value;
    if cr == 0.0 {
        return (elastic, rho * rate(elastic));
    }
    let g = |(w, r): (f64, f64)| w + cr * r;
    let mut below = (0.0, rate(0.0));
    if elastic <= g(below) {
        // Only for a table that drills at WOB 0: the damper takes it all, c ROP = elastic.
        return (0.0, elastic / p.rock_damping);
    }
    for &w in &t.wob {
        if w <= below.0 {
            continue;
        }
        let knot = (w, rate(w));
        if elastic <= g(knot) {
            let f = (elastic - g(below)) / (g(knot) - g(below));
            let wob = below.0 + f * (w - below.0);
            return (wob, rho * rate(wob));
        }
        below = knot;
    }
    // Beyond the highest WOB the table's ROP is held: WOB = elastic − c ρ R(W_max).
    (elastic - cr * below.1, rho * below.1)
}

/// The loads and the law's slopes for a motion and a drilled depth.
fn contact(p: &TableParams, m: &BitMotion, drilled: f64) -> (TableForces, Slopes) {
    let penetration = m.position - p.initial_gap - drilled;
    let elastic = p.rock_stiffness * penetration + p.rock_damping * m.velocity;
    let mut out = TableForces {
        penetration,
        ..Default::default()
    };
    let speed_abs = m.speed.abs();
    let (rho, rho_d) = p.ramp(speed_abs);
    let sign = if m.speed < 0.0 { -1.0 } else { 1.0 };
    let forward = m.speed > 0.0;
    let t = &p.performance;
    // The slopes at WOB → 0+: what the expansion about the point of touch uses.
    let mut slopes = Slopes {
        elastic,
        rop_d_wob: if forward {
            rho * t.rop(0.0, m.speed).d_wob
        } else {
            0.0
        },
        tob_d_wob: sign * rho * t.tob(0.0, speed_abs).d_wob,
        tob_d_speed: 0.0,
    };
    // A NaN penetration or force passes both tests: NaN loads, which the step reports.
    if penetration <= 0.0 || elastic <= 0.0 {
        return (out, slopes);
    }
    let (wob, rop) = solve(p, elastic, m.speed, rho);
    if wob <= 0.0 {
        // Only for a table that drills at WOB 0: the damper carries the push, nothing the rock.
        out.rop = rop;
        return (out, slopes);
    }
    let tob = t.tob(wob, speed_abs);
    out.wob = wob;
    out.rop = rop;
    out.tob = sign * rho * tob.value;
    out.on_bottom = true;
    out.outside_table = t.is_outside(wob, speed_abs);
    out.depth_of_cut = if forward && rop > 0.0 {
        2.0 * PI * rop / m.speed
    } else {
        0.0
    };
    let area = PI * p.bit_radius * p.bit_radius;
    out.mse = if rop > 0.0 {
        wob / area + m.speed * out.tob / (area * rop)
    } else {
        0.0
    };
    slopes.rop_d_wob = if forward {
        rho * t.rop(wob, m.speed).d_wob
    } else {
        0.0
    };
    slopes.tob_d_wob = sign * rho * tob.d_wob;
    // d/dω of sign(ω) ρ(|ω|) T(W, |ω|): even in ω.
    slopes.tob_d_speed = rho_d * tob.value + rho * tob.d_speed;
    (out, slopes)
}

/// WOB, TOB, ROP for a given motion and drilled depth.
pub fn evaluate(p: &TableParams, m: &BitMotion, drilled: f64) -> TableForces {
    contact(p, m, drilled).0
}

/// The loads' expansion for the unit that integrates the bit's motion (docs/PORTS.md §6.1),
/// the type of the port contract.
pub use fmi2::port::LoadExpansion as Linearisation;

/// [`Linearisation`] of the law at `m`, `drilled` and `time`: the slopes of the contact and of
/// the table's cell, in closed form (the tests check them against central differences).
///
/// On bottom, with D = 1 + c ∂ROP/∂WOB: F_x = k/D, F_v = c/D, F_t = −k ROP/D (with the bit
/// held the rock recedes at the ROP), T_F = sign(ω) ρ ∂T/∂WOB, T_ω = ρ' T + ρ ∂T/∂|ω|. Off bottom
/// (F = T = 0) the expansion is the contact's own about its point of touch, as the thesis unit
/// gives it: the slopes of the law at WOB → 0+ and the reference position where k δ + c ẋ
/// would reach 0 at the present velocity, so the unit above sees the bit land inside its step.
pub fn linearise(p: &TableParams, m: &BitMotion, drilled: f64, time: f64) -> Linearisation {
    let (at, s) = contact(p, m, drilled);
    let mut lin = Linearisation {
        reference_time: time,
        reference_position: m.position,
        reference_velocity: m.velocity,
        reference_speed: m.speed,
        ..Default::default()
    };
    let divisor = 1.0 + p.rock_damping * s.rop_d_wob;
    lin.force_d_position = p.rock_stiffness / divisor;
    lin.force_d_velocity = p.rock_damping / divisor;
    lin.torque_d_force = s.tob_d_wob;
    if at.wob > 0.0 {
        lin.force_d_time = -p.rock_stiffness * at.rop / divisor;
        lin.torque_d_speed = s.tob_d_speed;
    } else {
        // (≤ 0: where δ ≤ 0 the law gives no force even if c ẋ would push; the expansion then
        // starts from 0 here too.)
        lin.reference_position = m.position - s.elastic.min(0.0) / p.rock_stiffness;
    }
    lin
}

/// The steady ROP [m/s] at which the law carries `wob` [N] with the bit turning at `speed`
/// [rad/s]: the table's ROP there (ρ included), 0 unless the bit turns forward. What a
/// prescribed-motion source feeds a bit–rock unit alone to settle at `wob`.
pub fn steady_rop(p: &TableParams, wob: f64, speed: f64) -> f64 {
    if speed.is_nan() || speed <= 0.0 {
        return 0.0;
    }
    p.ramp(speed).0 * p.performance.rop(wob.max(0.0), speed).value
}

/// The steady state for a bit advancing at `velocity` while turning at `speed` (the shape of
/// the other laws' `steady_state`): the hole is drilled as fast as the bit advances, so the WOB
/// is the lowest at which the table's ROP is `velocity` at this speed (exact on its piecewise
/// linear ROP), δ = WOB/k, and the loads are the law's there. `None` where the table never
/// drills at `velocity` at this speed (ROP is held beyond the grid, so it is bounded), for a
/// negative velocity or a bit not turning forward.
pub fn steady_state(p: &TableParams, velocity: f64, speed: f64) -> Option<TableForces> {
    if speed.is_nan() || speed <= 0.0 || velocity.is_nan() || velocity < 0.0 {
        return None;
    }
    let rate = |wob: f64| steady_rop(p, wob, speed);
    let mut below = (0.0, rate(0.0));
    let mut wob = (below.1 == velocity).then_some(0.0);
    for &w in &p.performance.wob {
        if wob.is_some() {
            break;
        }
        if w <= below.0 {
            continue;
        }
        let knot = (w, rate(w));
        let (lo, hi) = (below.1.min(knot.1), below.1.max(knot.1));
        if lo <= velocity && velocity <= hi {
            wob = Some(if knot.1 == below.1 {
                below.0
            } else {
                below.0 + (velocity - below.1) / (knot.1 - below.1) * (w - below.0)
            });
        }
        below = knot;
    }
    let wob = wob?;
    let motion = BitMotion {
        position: 0.0,
        velocity,
        angle: 0.0,
        speed,
    };
    Some(evaluate(
        p,
        &motion,
        -wob / p.rock_stiffness - p.initial_gap,
    ))
}

/// Largest internal step [s], the thesis unit's: RK4 on dd/dt = ROP(d) is stable for
/// h |λ| < 2.78; here λ = ∂ROP/∂d = −k s/(1 + c s) for the table's slope s = ∂ROP/∂WOB, at most
/// 78 1/s for the default table (so h |λ| ≤ 0.08).
pub const MAX_INTERNAL_STEP: f64 = 1e-3;

/// The internal step for `p`: [`MAX_INTERNAL_STEP`], shorter where the table is steep enough
/// that h |λ| would pass 0.5 (|λ| ≤ k s/(1 + c s) ≤ k/c for the steepest rising slope s,
/// k |s|/(1 − c |s|) for the steepest falling one).
pub fn internal_step(p: &TableParams) -> f64 {
    let (k, c) = (p.rock_stiffness, p.rock_damping);
    let steepest = p.performance.max_rop_slope();
    let falling = -p.performance.min_rop_slope();
    let lambda = (k * steepest / (1.0 + c * steepest)).max(k * falling / (1.0 - c * falling));
    // max/min: a NaN (a damaged state) gives the default, and the step reports the NaN loads.
    MAX_INTERNAL_STEP.min(0.5 / lambda)
}

/// The bit–rock unit: parameters, inputs, the drilled depth (its only state) and outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BitRockTable {
    pub params: TableParams,
    pub motion: BitMotion,
    /// Depth drilled since the start, ∫ROP dt [m].
    pub drilled: f64,
    pub forces: TableForces,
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

impl BitRockTable {
    pub fn new(params: TableParams) -> Result<Self, String> {
        params.validate()?;
        let mut unit = BitRockTable {
            hole_depth: params.initial_hole_depth,
            params,
            motion: BitMotion::default(),
            drilled: 0.0,
            forces: TableForces::default(),
            linearisation: Linearisation::default(),
            time: 0.0,
            motion_time: 0.0,
        };
        unit.update_outputs();
        Ok(unit)
    }

    /// The bit's motion at this unit's time: the inputs moved back by how far they lead it.
    fn motion_now(&self) -> BitMotion {
        fmu_bitrock::bit_rock::motion_at(&self.motion, self.motion_time, self.time)
    }

    pub fn update_outputs(&mut self) {
        let now = self.motion_now();
        self.forces = evaluate(&self.params, &now, self.drilled);
        self.linearisation = linearise(&self.params, &now, self.drilled, self.time);
        self.hole_depth = self.params.initial_hole_depth + self.drilled;
    }

    /// Advance by `h` with the bit's velocity and speed held and its position and angle
    /// extrapolated from them (docs/PORTS.md §4.1), classic RK4 on the drilled depth. The motion
    /// is left at its extrapolated value at the end of the step, so the outputs belong to `t + h`.
    pub fn step(&mut self, h: f64) {
        // Never 0 internal steps, never unbounded (the FMU's guard refuses a step of more than
        // fmi2's limit before it gets here).
        let n = (h / internal_step(&self.params))
            .ceil()
            .clamp(1.0, fmi2::model::MAX_INTERNAL_STEPS_PER_CALL);
        let dt = h / n;
        let start = self.motion_now();
        self.drilled = fmu_bitrock::bit_rock::drill(&start, self.drilled, n, dt, |m, d| {
            evaluate(&self.params, m, d).rop
        });
        self.time += h;
        self.motion = start.advanced(h);
        self.update_outputs();
    }

    /// The state and the loads are finite (the FMU adapter's check after a step).
    pub fn state_is_finite(&self) -> Result<(), String> {
        for (name, v) in [
            ("the drilled depth", self.drilled),
            ("the weight on bit", self.forces.wob),
            ("the torque on bit", self.forces.tob),
        ] {
            if !v.is_finite() {
                return Err(format!(
                    "bit-rock (table): {name} became {v} at t = {}",
                    self.time
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KN: f64 = 1e3;
    const RPM: f64 = PI / 30.0;
    const M_PER_H: f64 = 1.0 / 3600.0;

    fn run(unit: &mut BitRockTable, seconds: f64, h: f64) {
        for _ in 0..(seconds / h).round() as usize {
            unit.step(h);
        }
    }

    /// A unit pushed down at `velocity` while turning at `speed`, from touching the rock,
    /// stepped as the FMU steps it (1e-4 s) for `seconds`.
    fn drilling(p: TableParams, velocity: f64, speed: f64, seconds: f64) -> BitRockTable {
        let mut unit = BitRockTable::new(p).unwrap();
        unit.motion = BitMotion {
            velocity,
            speed,
            ..Default::default()
        };
        run(&mut unit, seconds, 1e-4);
        unit
    }

    #[test]
    fn steady_drilling_settles_on_the_table() {
        // The bit pushed down at the table's ROP for a WOB: it must settle at that WOB, drill
        // at that ROP and take the table's torque there. Expected values by hand from the
        // default table (field units, BitPerformance::default): a grid point, the middle of a
        // cell, and a point off the middle of another.
        // (100 kN, 60 rpm): the grid point itself, 11.50 m/h and 2.249 kN·m.
        // (75 kN, 40 rpm): the middle of [50, 100] kN × [20, 60] rpm, the corners' mean:
        //   ROP (2.833 + 5.407 + 6.349 + 11.50)/4, TOB (1.107 + 0.8739 + 2.895 + 2.249)/4.
        // (120 kN, 100 rpm): 0.4 of [100, 150] kN, 2/9 of [60, 240] rpm:
        //   at 100 kN 11.50 + (23.68 − 11.50)·2/9, at 150 kN 17.59 + (35.86 − 17.59)·2/9, …
        let between = |a: f64, b: f64, f: f64| a + (b - a) * f;
        let cases = [
            (100.0, 60.0, 11.50, 2.249),
            (
                75.0,
                40.0,
                (2.833 + 5.407 + 6.349 + 11.50) / 4.0,
                (1.107 + 0.8739 + 2.895 + 2.249) / 4.0,
            ),
            (
                120.0,
                100.0,
                between(
                    between(11.50, 23.68, 2.0 / 9.0),
                    between(17.59, 35.86, 2.0 / 9.0),
                    0.4,
                ),
                between(
                    between(2.249, 1.778, 2.0 / 9.0),
                    between(3.939, 3.063, 2.0 / 9.0),
                    0.4,
                ),
            ),
        ];
        for (wob_kn, rpm, rop_m_per_h, tob_knm) in cases {
            let p = TableParams::default();
            let (wob, speed) = (wob_kn * KN, rpm * RPM);
            let (rop, tob) = (rop_m_per_h * M_PER_H, tob_knm * KN);
            let velocity = steady_rop(&p, wob, speed);
            assert!(
                (velocity / rop - 1.0).abs() < 1e-12,
                "steady_rop {velocity} vs {rop}"
            );
            let unit = drilling(p.clone(), velocity, speed, 2.0);
            let f = unit.forces;
            let reached = p.performance.tob(f.wob, speed).value;
            for (name, got, want) in [
                ("WOB", f.wob, wob),
                ("ROP", f.rop, rop),
                ("TOB", f.tob, tob),
                ("TOB vs the table at the reached WOB", f.tob, reached),
                (
                    "ROP vs the table at the reached WOB",
                    f.rop,
                    p.performance.rop(f.wob, speed).value,
                ),
            ] {
                let error = got / want - 1.0;
                println!("{wob_kn} kN, {rpm} rpm: {name} {got:.6e} vs {want:.6e}: {error:+.1e}");
                assert!(
                    error.abs() < 5e-3,
                    "{wob_kn} kN, {rpm} rpm: {name} {got} vs {want}"
                );
            }
            assert!(f.on_bottom && !f.outside_table);
            // The hole deepens as fast as the bit advances.
            let mut later = unit.clone();
            run(&mut later, 0.1, 1e-4);
            let rate = (later.hole_depth - unit.hole_depth) / 0.1;
            assert!(
                (rate / velocity - 1.0).abs() < 5e-3,
                "hole {rate} m/s vs {velocity}"
            );
        }
    }

    #[test]
    fn steady_state_inverts_steady_rop() {
        let p = TableParams::default();
        for (wob, speed) in [(100e3, 2.0 * PI), (75e3, 3.0), (140e3, 20.0), (10e3, 25.0)] {
            let v = steady_rop(&p, wob, speed);
            let s = steady_state(&p, v, speed).unwrap();
            assert!((s.wob - wob).abs() < 1e-9 * wob, "{} vs {wob}", s.wob);
            assert!((s.rop - v).abs() < 1e-12 * v, "{} vs {v}", s.rop);
            assert!((s.penetration - wob / p.rock_stiffness).abs() < 1e-15);
            assert_eq!(s.tob, p.performance.tob(s.wob, speed).value);
        }
        // Faster than the table drills at this speed (36 m/h at 150 kN, 240 rpm): none.
        assert!(steady_state(&p, 40.0 * M_PER_H, 240.0 * RPM).is_none());
        assert!(steady_state(&p, 1e-3, 0.0).is_none());
        assert!(steady_state(&p, -1e-3, 5.0).is_none());
        assert_eq!(steady_rop(&p, 100e3, -5.0), 0.0);
    }

    /// A table with a static torque (TOB at speed 0) falling with speed, ROP 0 (nothing
    /// drilled, so a held bit keeps its WOB); no damping, so WOB = k δ exactly.
    fn sticky() -> TableParams {
        let tob = |scale: f64| vec![4000.0 * scale, 3000.0 * scale, 2500.0 * scale];
        TableParams {
            performance: BitPerformance {
                wob: vec![0.0, 100e3, 200e3],
                speed: vec![0.0, 1.0, 10.0],
                rop: vec![vec![0.0; 3]; 3],
                tob: vec![tob(0.0), tob(1.0), tob(2.0)],
            },
            rock_damping: 0.0,
            ..Default::default()
        }
    }

    fn at(p: &TableParams, wob: f64, speed: f64) -> TableForces {
        let m = BitMotion {
            position: wob / p.rock_stiffness,
            speed,
            ..Default::default()
        };
        evaluate(p, &m, 0.0)
    }

    #[test]
    fn tob_is_odd_and_continuous_through_standstill() {
        let p = sticky();
        let w_s = p.regularisation_speed;
        // The table at 100 kN: 4000 N·m at rest, 3000 at 1 rad/s.
        assert_eq!(at(&p, 100e3, 0.0).tob, 0.0);
        let half = at(&p, 100e3, 0.5 * w_s);
        let table = p.performance.tob(100e3, 0.5 * w_s).value;
        assert!(
            (half.tob - 0.5 * table).abs() < 1e-9,
            "{} vs {table}/2",
            half.tob
        );
        assert!((at(&p, 100e3, -0.5 * w_s).tob + half.tob).abs() < 1e-12);
        // Continuous: a nano-rad/s gives a micro-fraction of the static torque.
        let tiny = at(&p, 100e3, 1e-9).tob;
        assert!(tiny > 0.0 && tiny < 4000.0 * 1e-9 / w_s * 1.0001, "{tiny}");
        assert!(at(&p, 100e3, -1e-9).tob < 0.0);
        // From ω_s on, the table itself, either way.
        for speed in [w_s, 0.5, 3.0, 12.0] {
            let f = at(&p, 100e3, speed);
            let t = p.performance.tob(f.wob, speed).value;
            assert_eq!(f.tob, t);
            assert_eq!(at(&p, 100e3, -speed).tob, -t);
        }
        // ROP: 0 turning backwards or at rest, ramped like TOB in the band.
        let q = TableParams::default();
        assert_eq!(at(&q, 100e3, -3.0).rop, 0.0);
        assert_eq!(at(&q, 100e3, 0.0).rop, 0.0);
        let f = at(&q, 100e3, 0.02);
        let (rop, table) = (f.rop, q.performance.rop(f.wob, 0.02).value);
        assert!(
            (rop - 0.4 * table).abs() < 1e-6 * table,
            "{rop} vs 0.4 × {table}"
        );
    }

    /// A bit of inertia J on a torsional spring k_t wound from above at Ω (the simplest
    /// string), its spin stepped explicitly (semi-implicit Euler) at `h`, the torque on bit
    /// from the unit stepped at the same time: the fraction of the time the bit is stuck
    /// (below 0.1 rad/s), the largest bit speed, and how often the bit speed changed sign.
    fn spring_driven(p: TableParams, h: f64, seconds: f64) -> (f64, f64, usize) {
        let (inertia, k_t, top_speed) = (10.0, 2000.0, 1.0);
        let mut unit = BitRockTable::new(p).unwrap();
        unit.motion.position = 100e3 / unit.params.rock_stiffness;
        let (mut angle, mut speed) = (0.0, 0.0);
        let (mut stuck, mut fastest, mut flips) = (0, 0.0_f64, 0);
        let n = (seconds / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            unit.motion.angle = angle;
            unit.motion.speed = speed;
            unit.update_outputs();
            let torque = k_t * (top_speed * t - angle) - unit.forces.tob;
            let before = speed;
            speed += h * torque / inertia;
            angle += h * speed;
            unit.step(h);
            stuck += usize::from(speed.abs() < 0.1);
            fastest = fastest.max(speed);
            flips += usize::from(before * speed < 0.0);
        }
        (stuck as f64 / n as f64, fastest, flips)
    }

    #[test]
    fn a_spring_driven_bit_sticks_and_slips() {
        // The string winds 4000 N·m (the static torque at 100 kN) in 2 s at 1 rad/s; the bit
        // creeps below the regularisation speed meanwhile (stuck), then slips and overshoots.
        let (stuck, fastest, flips) = spring_driven(sticky(), 1e-4, 20.0);
        println!(
            "ω_s = 0.05 rad/s: stuck {:.0} %, fastest {fastest:.2} rad/s, {flips} sign changes",
            100.0 * stuck
        );
        assert!(stuck > 0.3 && stuck < 0.95, "stuck {stuck}");
        assert!(fastest > 1.5, "slips to {fastest} rad/s");
        // Each stop can cross 0 once or twice; a chattering bit crosses it every step or two.
        assert!(
            flips < 100,
            "{flips} sign changes of the bit speed in 2e5 steps"
        );
        // Without the regularisation (ω_s → 1e-6 rad/s, TOB nearly the jump sign(ω) T): the
        // same explicit step cannot take it and the stuck bit chatters about 0.
        let jump = TableParams {
            regularisation_speed: 1e-6,
            ..sticky()
        };
        let (_, _, chatter) = spring_driven(jump, 1e-4, 20.0);
        println!("ω_s = 1e-6 rad/s: {chatter} sign changes");
        assert!(chatter > 10 * flips.max(100), "{chatter} sign changes");
    }

    #[test]
    fn the_damper_s_share_is_solved_not_lagged() {
        // WOB + c ROP(WOB) = k δ + c ẋ exactly, in every part of the table: inside, beyond the
        // highest WOB, on the line below the lowest.
        let mut low = TableParams::default();
        low.performance.wob[0] = 20e3;
        low.performance.rop[0] = vec![0.0, 1e-4, 5e-4, 1e-3];
        low.performance.tob[0] = vec![0.0, 200.0, 180.0, 150.0];
        for p in [TableParams::default(), low] {
            for elastic in [5e3, 30e3, 77e3, 120e3, 149e3, 400e3] {
                for speed in [0.03, 3.0, 2.0 * PI, 25.0, 40.0] {
                    // Half from the spring, half from the damper.
                    let m = BitMotion {
                        position: 0.5 * elastic / p.rock_stiffness,
                        velocity: 0.5 * elastic / p.rock_damping,
                        angle: 0.0,
                        speed,
                    };
                    let f = evaluate(&p, &m, 0.0);
                    let residual = f.wob + p.rock_damping * f.rop - elastic;
                    assert!(
                        residual.abs() < 1e-9 * elastic,
                        "{elastic} N at {speed} rad/s: {f:?}"
                    );
                    assert_eq!(f.rop, steady_rop(&p, f.wob, speed));
                    assert_eq!(
                        f.outside_table,
                        f.wob > 150e3 || speed > 240.0 * RPM || f.wob < p.performance.wob[0]
                    );
                }
            }
        }
    }

    /// Central differences of `evaluate`, steps small against the table's cells and large
    /// against rounding (as the thesis unit's test takes them).
    fn finite_differences(p: &TableParams, m: &BitMotion, time: f64) -> Linearisation {
        let at = evaluate(p, m, 0.0);
        let shifted = |dx: f64, dv: f64, dw: f64, dt: f64| {
            let moved = BitMotion {
                position: m.position + dx,
                velocity: m.velocity + dv,
                angle: m.angle + m.speed * dt,
                speed: m.speed + dw,
            };
            evaluate(p, &moved, at.rop * dt)
        };
        let (dx, dv, dt) = (1e-8, 1e-5, 1e-6);
        let dw = 1e-6 * m.speed.abs().max(1.0);
        let (xp, xm) = (shifted(dx, 0.0, 0.0, 0.0), shifted(-dx, 0.0, 0.0, 0.0));
        let (vp, vm) = (shifted(0.0, dv, 0.0, 0.0), shifted(0.0, -dv, 0.0, 0.0));
        let (tp, tm) = (shifted(0.0, 0.0, 0.0, dt), shifted(0.0, 0.0, 0.0, -dt));
        let (wp, wm) = (shifted(0.0, 0.0, dw, 0.0), shifted(0.0, 0.0, -dw, 0.0));
        let torque_d_force = (xp.tob - xm.tob) / (xp.wob - xm.wob);
        Linearisation {
            force_d_position: (xp.wob - xm.wob) / (2.0 * dx),
            force_d_velocity: (vp.wob - vm.wob) / (2.0 * dv),
            force_d_time: (tp.wob - tm.wob) / (2.0 * dt),
            torque_d_force,
            // ∂T/∂ω at fixed x, less what comes through WOB's own (small) speed dependence.
            torque_d_speed: (wp.tob - wm.tob - torque_d_force * (wp.wob - wm.wob)) / (2.0 * dw),
            reference_time: time,
            reference_position: m.position,
            reference_velocity: m.velocity,
            reference_speed: m.speed,
        }
    }

    #[test]
    fn the_linearisation_matches_finite_differences_of_the_law() {
        let p = TableParams::default();
        let cases = [
            (6.5e-5, 3e-3, 4.0),   // 75 kN, between the 20 and 60 rpm columns
            (1.1e-4, 5e-3, 12.0),  // 128 kN, between 60 and 240 rpm
            (6.5e-5, -1e-3, 0.02), // in the regularisation band, backing off
            (6.5e-5, 1e-3, -3.0),  // turning backwards: no cutting, TOB < 0
            (2.0e-4, 1e-3, 8.0),   // 232 kN: beyond the highest WOB, held
        ];
        for (position, velocity, speed) in cases {
            let m = BitMotion {
                position,
                velocity,
                angle: 0.3,
                speed,
            };
            let at = evaluate(&p, &m, 0.0);
            assert!(at.wob > 0.0, "{m:?} must press on the rock");
            let (got, want) = (linearise(&p, &m, 0.0, 1.0), finite_differences(&p, &m, 1.0));
            for (name, g, e, scale) in [
                (
                    "dW/dx",
                    got.force_d_position,
                    want.force_d_position,
                    p.rock_stiffness,
                ),
                (
                    "dW/dv",
                    got.force_d_velocity,
                    want.force_d_velocity,
                    p.rock_damping,
                ),
                (
                    "dW/dt",
                    got.force_d_time,
                    want.force_d_time,
                    1e-3 * p.rock_stiffness,
                ),
                (
                    "dT/dW",
                    got.torque_d_force,
                    want.torque_d_force,
                    at.tob.abs() / at.wob,
                ),
                (
                    "dT/dspeed",
                    got.torque_d_speed,
                    want.torque_d_speed,
                    at.tob.abs() / speed.abs(),
                ),
            ] {
                assert!(
                    (g - e).abs() <= 1e-5 * scale,
                    "{m:?} {name}: {g} vs differences {e}"
                );
            }
            assert_eq!(got.reference_time, 1.0);
        }
        // The band's slope is the ramp's: ρ' T + ρ ∂T/∂ω.
        let m = BitMotion {
            position: 6.5e-5,
            velocity: 0.0,
            angle: 0.0,
            speed: 0.02,
        };
        let at = evaluate(&p, &m, 0.0);
        let t = p.performance.tob(at.wob, 0.02);
        let lin = linearise(&p, &m, 0.0, 0.0);
        let expect = t.value / 0.05 + 0.4 * t.d_speed;
        assert!((lin.torque_d_speed - expect).abs() < 1e-9 * expect);
    }

    /// Off bottom the loads are 0 and the expansion is the contact's about its point of
    /// touch: 0 at the motion it was made for, the law itself once the bit has landed.
    #[test]
    fn off_bottom_the_expansion_lands_the_bit_where_the_law_does() {
        let p = TableParams::default();
        let m = BitMotion {
            position: -3e-4, // 0.3 mm above the rock
            velocity: 2e-3,
            angle: 0.0,
            speed: 12.0,
        };
        let at = evaluate(&p, &m, 0.0);
        assert!(!at.on_bottom && at.wob == 0.0 && at.tob == 0.0);
        let lin = linearise(&p, &m, 0.0, 2.0);
        let expanded = |x: f64, v: f64| {
            (lin.force_d_position * (x - lin.reference_position)
                + lin.force_d_velocity * (v - lin.reference_velocity))
                .max(0.0)
        };
        assert_eq!(expanded(m.position, m.velocity), 0.0);
        // Landed: 20 µm into the rock at 1 mm/s, WOB ≈ 23 kN, inside the first WOB cell.
        let (x, v) = (2e-5, 1e-3);
        let law = evaluate(
            &p,
            &BitMotion {
                position: x,
                velocity: v,
                ..m
            },
            0.0,
        );
        assert!(law.wob > 1e4 && law.wob < 50e3 && law.rop > 0.0, "{law:?}");
        let force = expanded(x, v);
        assert!(
            (force - law.wob).abs() < 1e-9 * law.wob,
            "WOB {force} vs {}",
            law.wob
        );
        let torque = lin.torque_d_force * force;
        assert!(
            (torque - law.tob).abs() < 1e-9 * law.tob,
            "TOB {torque} vs {}",
            law.tob
        );
    }

    #[test]
    fn wob_is_never_negative_and_zero_off_bottom() {
        let p = TableParams::default();
        for (position, velocity) in [(-1e-3, 0.0), (1e-6, -1.0), (0.0, 0.0), (-1e-6, 1.0)] {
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
            assert_eq!(
                (f.wob, f.rop, f.tob),
                (0.0, 0.0, 0.0),
                "{position}, {velocity}"
            );
            assert!(!f.on_bottom);
        }
    }

    #[test]
    fn an_initial_gap_keeps_the_bit_off_bottom_until_it_closes() {
        let p = TableParams {
            initial_gap: 0.01,
            ..Default::default()
        };
        let mut unit = BitRockTable::new(p).unwrap();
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
    fn the_internal_step_shortens_for_a_steep_table() {
        let p = TableParams::default();
        assert_eq!(internal_step(&p), MAX_INTERNAL_STEP);
        // ROP 100 times the default's: the steepest slope is then 100 × 12.18 m/h per 50 kN
        // (at 240 rpm) = 6.77e-6 m/(s·N), λ = k s/(1 + c s) = 3.9e3 1/s, h = 0.5/λ = 1.3e-4 s.
        let mut steep = p.clone();
        for row in &mut steep.performance.rop {
            row.iter_mut().for_each(|r| *r *= 100.0);
        }
        let s = (23.68 - 11.50) * M_PER_H / 50e3 * 100.0;
        let lambda = 1.16e9 * s / (1.0 + 1.5e5 * s);
        assert!(
            (internal_step(&steep) - 0.5 / lambda).abs() < 1e-12,
            "{}",
            internal_step(&steep)
        );
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let refused = |p: TableParams, expect: &str| {
            let e = BitRockTable::new(p).unwrap_err();
            assert!(e.contains(expect), "{e}: want '{expect}'");
        };
        refused(
            TableParams {
                bit_radius: -0.1,
                ..Default::default()
            },
            "bit_radius = -0.1",
        );
        refused(
            TableParams {
                rock_damping: f64::NAN,
                ..Default::default()
            },
            "rock_damping",
        );
        refused(
            TableParams {
                regularisation_speed: 0.0,
                ..Default::default()
            },
            "regularisation_speed = 0",
        );
        let mut bad = TableParams::default();
        bad.performance.speed[2] = bad.performance.speed[1];
        refused(bad, "speed axis is not strictly increasing");
        // ROP falling from 1.2 m/s at 100 kN to 0 at 150 kN (240 rpm): −2.4e-5 m/s per N,
        // steeper than 1/c = 6.7e-6: WOB + c ROP(WOB) would fall, the WOB not be unique.
        let mut founder = TableParams::default();
        founder.performance.rop[2][3] = 1.2;
        founder.performance.rop[3][3] = 0.0;
        refused(founder, "does not increase there");
    }
}
