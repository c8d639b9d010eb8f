//! The string sliding steadily: every node at one axial velocity and one rotary speed, so the
//! node balances of eq 4.8 and 4.12 hold with no acceleration. That is soft-string torque and
//! drag (Johancsik et al. 1984) made of the unit's own segments, contact geometry, friction
//! elements and mud forces: tripping out and in, rotating off bottom, drilling. The unit's
//! static start ([`crate::DrillString::settle_static`]) is its case of no motion.
//!
//! Marching up from the bottom load, link i's tension is
//!
//!   T_i = T_{i+1} + W cos θ̄_i + F_p − F_A − F_f(F_n(½(T_i + T_{i+1})))
//!
//! and its torque τ_i = τ_{i+1} + R_visc Δx ω + F_t r_o. The normal force takes the segment's
//! mean tension, as the dynamic step does, so each segment is a fixed point; its slope is the
//! friction coefficient times half the tangent's change over the segment (≤ 0.02 for 10 m at
//! 10°/30 m), and a few iterations settle it to round-off. A contact that is not sliding
//! (|v| below the stick band) carries no friction here: at rest the wall's share of a load is
//! undetermined, and torque and drag takes it as 0 (the rotating hook load has no axial drag).

use crate::friction::{FrictionConfig, FrictionMode};
use crate::section::{Segment, Segments};

/// How every node of the string moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// axial velocity, downhole + [m/s] (pulling out is negative)
    pub velocity: f64,
    /// rotary speed, clockwise seen from above + [rad/s]
    pub speed: f64,
    /// mud flow rate down the pipe [m³/s]
    pub flow_rate: f64,
}

impl Motion {
    /// At rest with the given flow.
    pub fn at_rest(flow_rate: f64) -> Self {
        Motion {
            velocity: 0.0,
            speed: 0.0,
            flow_rate,
        }
    }
}

/// Loads of a steadily sliding string, index 0 at the quill.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyLoads {
    /// tension of each link, then the bottom's (−bottom force): n + 1 entries [N]
    pub tension: Vec<f64>,
    /// torque of each link, then the bottom's: n + 1 entries [N·m]
    pub torque: Vec<f64>,
    /// wall contact force of each segment [N] (0 where friction is off, as the unit reports)
    pub normal_force: Vec<f64>,
}

impl SteadyLoads {
    /// Tension at the quill: the hook load less the travelling equipment [N].
    pub fn hook_load(&self) -> f64 {
        self.tension[0]
    }

    /// Torque at the quill [N·m].
    pub fn surface_torque(&self) -> f64 {
        self.torque[0]
    }
}

/// Iterations of a segment's fixed point; it contracts by ≤ 0.02 per iteration (module note).
const MAX_ITERATIONS: usize = 50;

/// The friction force (axial, tangential) [N] of a contact sliding at (v, r ω) under `normal`,
/// opposing the motion, by the element's own sliding law; 0 for a contact in the stick band.
fn sliding_friction(friction: &FrictionConfig, normal: f64, v: f64, tangential: f64) -> (f64, f64) {
    use stick_slip::sliding_force;
    match friction.mode {
        FrictionMode::Combined => {
            let f = sliding_force(
                &friction.element(friction.combined),
                normal,
                [v, tangential],
                2,
            );
            (-f[0], -f[1])
        }
        FrictionMode::Separate => (
            -sliding_force(&friction.element(friction.axial), normal, [v, 0.0], 1)[0],
            -sliding_force(
                &friction.element(friction.rotating),
                normal,
                [tangential, 0.0],
                1,
            )[0],
        ),
    }
}

impl Segments {
    /// Fills `tension` and `torque` (n + 1 entries each, link 0 at the quill) with the loads of
    /// the string moving steadily by `motion` over the bottom load (`bottom_force`, compression
    /// +, `bottom_torque`), each segment's wall friction by `friction(segment)`.
    pub fn steady_balance(
        &self,
        friction: &dyn Fn(&Segment) -> FrictionConfig,
        motion: Motion,
        (bottom_force, bottom_torque): (f64, f64),
        tension: &mut [f64],
        torque: &mut [f64],
    ) {
        let n = self.segments.len();
        let Motion {
            velocity: v,
            speed: w,
            flow_rate: q,
        } = motion;
        tension[n] = -bottom_force;
        torque[n] = bottom_torque;
        for i in (0..n).rev() {
            let s = &self.segments[i];
            let below = tension[i + 1];
            let frictionless = below + s.axial_weight + s.hydraulics.axial_force(q, v);
            let (mut t, mut moment) = (frictionless, 0.0);
            if s.friction {
                let f = friction(s);
                for _ in 0..MAX_ITERATIONS {
                    let normal = s.contact.normal_force(0.5 * (t + below));
                    let (axial, tangential) = sliding_friction(&f, normal, v, w * s.outer_radius);
                    let next = frictionless - axial;
                    moment = tangential * s.outer_radius;
                    let settled = (next - t).abs() <= 1e-13 * next.abs().max(1.0);
                    t = next;
                    if settled {
                        break;
                    }
                }
            }
            tension[i] = t;
            torque[i] = torque[i + 1] + s.hydraulics.torque(w) + moment;
        }
    }

    /// [`Segments::steady_balance`] into new vectors, with each segment's contact force.
    pub fn steady_loads(
        &self,
        friction: &dyn Fn(&Segment) -> FrictionConfig,
        motion: Motion,
        bottom: (f64, f64),
    ) -> SteadyLoads {
        let n = self.segments.len();
        let (mut tension, mut torque) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        self.steady_balance(friction, motion, bottom, &mut tension, &mut torque);
        let normal_force = self
            .segments
            .iter()
            .enumerate()
            .map(|(i, s)| {
                if s.friction {
                    s.contact.normal_force(0.5 * (tension[i] + tension[i + 1]))
                } else {
                    0.0
                }
            })
            .collect();
        SteadyLoads {
            tension,
            torque,
            normal_force,
        }
    }
}
