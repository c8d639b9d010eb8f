//! The bottom-hole surface the blades leave behind: the history that gives the regenerative
//! depth of cut of Richard, Germay and Detournay (2007), d_n(t) = u(t) − u(t − t_n), where t_n
//! is the time the bit took to turn the last 2π/n (a state-dependent delay).
//!
//! The history is kept per *angle*, not per time sample: the surface depth (and the time it was
//! cut) at nodes θ_k = k·Δ of the bit's angle, Δ = (2π/n)/N. Looking the surface up at
//! φ − 2π/n and interpolating linearly between two nodes is the delayed position u(t − t_n) of
//! the paper, and the node's time gives t_n. Because the nodes are spaced in angle, a bit that
//! turns slowly or stops adds no nodes: the delay grows without bound at no memory cost, and
//! what is kept is capped in angle to one blade period plus two nodes (N + 2 of them), a ring
//! buffer sized once from n (no allocation while stepping). Older surface has been cut away by
//! the next blade and is never needed again.
//!
//! With n identical blades, equally spaced, all blades cut at the same depth at the same
//! instant, so the rock surface is periodic with the blade period 2π/n: rock under the blade at
//! bit angle ψ was last cut when the bit was at the largest angle θ ≤ ψ_max with θ ≡ ψ (mod
//! 2π/n), where ψ_max is the furthest the bit has turned. That is RGD's ψ − 2π/n while the bit
//! turns forward onto new rock (ψ ≥ ψ_max). When it has turned *backwards* (ψ < ψ_max) the
//! blade sits in the groove it cut itself on the way forward, so the surface ahead is that
//! groove, not the one a blade period further back: no cutting until the bit has turned forward
//! past ψ_max again, onto rock the previous blade left (a choice of this unit: the RGD model
//! has the bit stick, not turn back). A blade passing over a node in its own groove deepens
//! it if it is below it, and a blade that is lifted above the surface (bit bounce) records the
//! surface that was there, so the next blade does not cut air.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Largest node spacing Δ [rad]: 1e-3 rad is 1e-4 s of turning at 10 rad/s, the co-simulation
/// step; the surface in steady drilling is linear in the angle, so the interpolation is exact
/// there and Δ only limits how finely a stick–slip cycle's surface is kept.
pub const MAX_NODE_SPACING: f64 = 1e-3;

/// Largest bit angle the node indices k = θ/Δ cover exactly [rad] (|k| < 2⁵³; 1e12 rad is
/// 1600 years at 20 rad/s). Beyond it nothing is recorded and the unit reports an error.
pub const MAX_ANGLE: f64 = 1e12;

/// The surface left on the rock, as a function of the bit's angle over the last blade period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    /// Node spacing Δ [rad]; N·Δ is the blade period 2π/n exactly.
    spacing: f64,
    /// N: nodes per blade period.
    per_period: i64,
    /// Depth of the surface cut at node k [m], bit-position coordinates (0 = where the bit
    /// started, downhole positive), at index k mod (N + 2). Holds nodes head − N − 1 ..= head.
    depth: Vec<f64>,
    /// When node k was cut [s] (unit time since initialization), same indexing.
    time: Vec<f64>,
    /// The last node reached, floor(ψ_max/Δ).
    head: i64,
    /// ψ_max [rad], the furthest angle reached, and the surface and time there.
    head_angle: f64,
    head_depth: f64,
    head_time: f64,
}

impl Surface {
    /// A flat bottom at `depth`, cut at `time`, for a bit with `blades` blades now at `angle`.
    pub fn flat(blades: u32, angle: f64, depth: f64, time: f64) -> Surface {
        let period = 2.0 * PI / f64::from(blades.max(1));
        let per_period = (period / MAX_NODE_SPACING).ceil().max(2.0) as i64;
        let cells = (per_period + 2) as usize;
        Surface {
            spacing: period / per_period as f64,
            per_period,
            depth: vec![depth; cells],
            time: vec![time; cells],
            head: (angle / (period / per_period as f64)).floor() as i64,
            head_angle: angle,
            head_depth: depth,
            head_time: time,
        }
    }

    /// N ≥ 2 nodes per blade period, N + 2 of them kept and a positive node spacing, as
    /// [`Surface::flat`] makes it: what a surface read back from a serialized state must be
    /// before a node is looked up.
    pub fn check_lengths(&self) -> Result<(), String> {
        let cells = self.per_period.checked_add(2).map(usize::try_from);
        let spacing = self.spacing;
        if self.per_period < 2
            || cells != Some(Ok(self.depth.len()))
            || self.time.len() != self.depth.len()
            || !(spacing > 0.0 && spacing.is_finite())
        {
            return Err(format!(
                "the surface history keeps {} depths and {} times for {} nodes per blade period {} rad apart",
                self.depth.len(),
                self.time.len(),
                self.per_period,
                spacing
            ));
        }
        Ok(())
    }

    /// Blade period 2π/n [rad].
    pub fn period(&self) -> f64 {
        self.spacing * self.per_period as f64
    }

    /// Nodes kept (N + 2).
    pub fn capacity(&self) -> usize {
        self.depth.len()
    }

    /// The furthest angle the bit has turned [rad].
    pub fn furthest_angle(&self) -> f64 {
        self.head_angle
    }

    fn cell(&self, k: i64) -> usize {
        k.rem_euclid(self.per_period + 2) as usize
    }

    fn node(&self, k: i64) -> (f64, f64) {
        let i = self.cell(k);
        (self.depth[i], self.time[i])
    }

    /// The latest surface (depth, time cut) at bit angle θ, for θ in [ψ_max − 2π/n, ψ_max]
    /// (clamped into it): linear between the two nodes around θ, or between the last node and
    /// the head point ψ_max.
    fn latest(&self, theta: f64) -> (f64, f64) {
        let theta = theta
            .max(self.head_angle - self.period())
            .min(self.head_angle);
        let k = ((theta / self.spacing).floor() as i64).max(self.head - self.per_period - 1);
        let (lo, hi, theta_hi) = if k >= self.head {
            let lo = self.node(self.head);
            (lo, (self.head_depth, self.head_time), self.head_angle)
        } else {
            (
                self.node(k),
                self.node(k + 1),
                (k + 1) as f64 * self.spacing,
            )
        };
        let theta_lo = k.min(self.head) as f64 * self.spacing;
        let span = theta_hi - theta_lo;
        let f = if span > 0.0 {
            ((theta - theta_lo) / span).clamp(0.0, 1.0)
        } else {
            1.0
        };
        (lo.0 + f * (hi.0 - lo.0), lo.1 + f * (hi.1 - lo.1))
    }

    /// The surface ahead of a blade at bit angle ψ and the time it was cut: RGD's u(t − t_n)
    /// and t − t_n. Forward onto new rock (ψ ≥ ψ_max): the surface at ψ − 2π/n; turned back
    /// (ψ < ψ_max): the blade's own groove (module docs).
    pub fn ahead(&self, angle: f64) -> (f64, f64) {
        if angle >= self.head_angle {
            self.latest(angle - self.period())
        } else {
            let back = ((self.head_angle - angle) / self.period()).floor();
            self.latest(angle + back * self.period())
        }
    }

    /// The node `k` stands for the same rock as, within the last blade period.
    fn latest_node(&self, k: i64) -> i64 {
        k + (self.head - k).div_euclid(self.per_period) * self.per_period
    }

    /// Record the blades' passage from (ψ0, z0, t0) to (ψ1, z1, t1): each node crossed gets
    /// the surface cut there, linear in between. New rock (beyond ψ_max) overwrites the oldest
    /// node; rock already cut by this pass is only deepened. At most the last N + 2 nodes
    /// crossed are written (a larger jump cuts them all anyway), so the work is bounded.
    pub fn record(&mut self, from: (f64, f64, f64), to: (f64, f64, f64)) {
        let (a0, z0, t0) = from;
        let (a1, z1, t1) = to;
        if a1 == a0 || !(a0.abs() < MAX_ANGLE && a1.abs() < MAX_ANGLE) {
            return;
        }
        // What the previous blade left where the head now arrives (before any node changes).
        let previous_at_head = if a1 > self.head_angle {
            self.ahead(a1).0
        } else {
            0.0
        };
        let at = |theta: f64| {
            let f = ((theta - a0) / (a1 - a0)).clamp(0.0, 1.0);
            (z0 + f * (z1 - z0), t0 + f * (t1 - t0))
        };
        let cap = self.per_period + 2;
        let (first, last) = if a1 > a0 {
            (
                (a0 / self.spacing).floor() as i64 + 1,
                (a1 / self.spacing).floor() as i64,
            )
        } else {
            (
                (a1 / self.spacing).ceil() as i64,
                (a0 / self.spacing).ceil() as i64 - 1,
            )
        };
        let first = first.max(last - cap + 1);
        for j in first..=last {
            // Forward: in increasing order; backward: from a0 down.
            let k = if a1 > a0 { j } else { first + last - j };
            let (z, t) = at(k as f64 * self.spacing);
            if k > self.head {
                // New rock: never shallower than what the previous blade left there.
                let previous = self.node(k - self.per_period).0;
                let i = self.cell(k);
                self.depth[i] = z.max(previous);
                self.time[i] = t;
                self.head = k;
            } else {
                let i = self.cell(self.latest_node(k));
                if z > self.depth[i] {
                    self.depth[i] = z;
                    self.time[i] = t;
                }
            }
        }
        if a1 > self.head_angle {
            self.head_angle = a1;
            self.head_depth = z1.max(previous_at_head);
            self.head_time = t1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_history_that_cannot_be_indexed_is_named() {
        let flat = Surface::flat(4, 0.0, 0.0, 0.0);
        assert_eq!(flat.check_lengths(), Ok(()));
        for broken in [
            Surface {
                per_period: flat.per_period + 1,
                ..flat.clone()
            },
            Surface {
                per_period: -2,
                ..flat.clone()
            },
            Surface {
                time: vec![0.0; 3],
                ..flat.clone()
            },
            Surface {
                spacing: f64::NAN,
                ..flat.clone()
            },
        ] {
            let e = broken.check_lengths().unwrap_err();
            assert!(e.contains("the surface history keeps"), "{e}");
        }
    }

    /// Turn at `speed(t)` while the bit is at `position(t)`, recording every `dt`.
    fn turn(
        s: &mut Surface,
        t0: f64,
        t1: f64,
        dt: f64,
        angle: impl Fn(f64) -> f64,
        position: impl Fn(f64) -> f64,
    ) {
        let n = ((t1 - t0) / dt).round() as usize;
        for i in 0..n {
            let (a, b) = (t0 + i as f64 * dt, t0 + (i + 1) as f64 * dt);
            s.record((angle(a), position(a), a), (angle(b), position(b), b));
        }
    }

    #[test]
    fn the_delay_and_the_depth_of_cut_of_a_hand_computed_case() {
        // Two blades (period π). The bit turns at 2 rad/s for 1 s, then at 1 rad/s; it is at
        // u(t) = 1e-3 t² m. At t = 2.2 s it is at ψ = 2 + 1.2 = 3.2 rad; ψ − π = 0.058407 rad was
        // reached at t' = 0.058407/2 = 0.029204 s, so t_n = 2.170796 s and
        // d_n = u(2.2) − u(t') = 1e-3 (4.84 − 0.000853) = 4.839147e-3 m.
        let angle = |t: f64| if t <= 1.0 { 2.0 * t } else { 2.0 + (t - 1.0) };
        let position = |t: f64| 1e-3 * t * t;
        let mut s = Surface::flat(2, 0.0, 0.0, 0.0);
        turn(&mut s, 0.0, 2.2, 1e-4, angle, position);
        let t_prime = (3.2 - PI) / 2.0;
        let (depth, cut_at) = s.ahead(3.2);
        assert!(
            (cut_at - t_prime).abs() < 1e-9,
            "cut at {cut_at} s, expected {t_prime}"
        );
        assert!(
            (2.2 - cut_at - 2.170796).abs() < 1e-6,
            "delay {}",
            2.2 - cut_at
        );
        let d_n = position(2.2) - depth;
        // Linear interpolation of u between nodes 5e-4 s apart: error ≤ u'' Δt²/8 ≈ 6e-11 m.
        assert!((d_n - 4.839147e-3).abs() < 1e-9, "d_n = {d_n}");
    }

    #[test]
    fn a_stopped_bit_keeps_its_surface_and_the_delay_grows() {
        let mut s = Surface::flat(4, 0.0, 0.0, 0.0);
        // 10 rad/s for 1 s at u = 1e-3 t, then stopped for 5 s while the bit advances.
        turn(&mut s, 0.0, 1.0, 1e-4, |t| 10.0 * t, |t| 1e-3 * t);
        let cut_before = s.ahead(10.0);
        turn(&mut s, 1.0, 6.0, 1e-4, |_| 10.0, |t| 1e-3 * t);
        assert_eq!(s.ahead(10.0), cut_before, "nothing recorded while stopped");
        // Ahead of the blade: the surface cut at angle 10 − π/2, i.e. at t = 0.842920 s.
        let t_ahead = (10.0 - PI / 2.0) / 10.0;
        assert!((cut_before.1 - t_ahead).abs() < 1e-9);
        assert!((cut_before.0 - 1e-3 * t_ahead).abs() < 1e-12);
        // The buffer did not grow: one blade period of nodes plus two.
        assert_eq!(
            s.capacity(),
            (PI / 2.0 / MAX_NODE_SPACING).ceil() as usize + 2
        );
    }

    #[test]
    fn turning_back_the_blade_rides_in_its_own_groove() {
        let mut s = Surface::flat(4, 0.0, 0.0, 0.0);
        // Forward to 3 rad at u = 1e-3 m per rad of turn, so the groove at angle a is 1e-3 a.
        turn(&mut s, 0.0, 3.0, 1e-3, |t| t, |t| 1e-3 * t);
        // Back to 2.5 rad with the bit lifted to 2e-3 m, above its groove there.
        turn(&mut s, 3.0, 3.5, 1e-3, |t| 3.0 - (t - 3.0), |_| 2e-3);
        let (own, _) = s.ahead(2.5);
        assert!((own - 2.5e-3).abs() < 1e-9, "own groove at 2.5 rad: {own}");
        // Forward again: new rock only past 3 rad, where the previous blade (at 3 − π/2) cut.
        let (new_rock, _) = s.ahead(3.0 + 1e-9);
        assert!(
            (new_rock - 1e-3 * (3.0 - PI / 2.0)).abs() < 1e-8,
            "{new_rock}"
        );
        // Turned back by more than a blade period: the groove of the latest pass over that
        // rock, at 1 + π/2 rad.
        turn(&mut s, 3.5, 5.0, 1e-3, |t| 2.5 - (t - 3.5), |_| 2e-3);
        let (far, _) = s.ahead(1.0);
        assert!((far - 1e-3 * (1.0 + PI / 2.0)).abs() < 1e-8, "{far}");
        // A blade pressed below its own groove deepens it as it passes (here backwards).
        turn(&mut s, 5.0, 5.2, 1e-3, |t| 1.0 - (t - 5.0), |_| 5e-3);
        let (deepened, _) = s.ahead(0.9);
        assert!((deepened - 5e-3).abs() < 1e-12, "{deepened}");
        assert_eq!(s.furthest_angle(), 3.0);
    }

    #[test]
    fn a_lifted_blade_leaves_the_surface_that_was_there() {
        let mut s = Surface::flat(1, 0.0, 0.0, 0.0);
        turn(&mut s, 0.0, 1.0, 1e-3, |t| 2.0 * PI * t, |_| 1e-3);
        // Next revolution lifted to 0.5e-3 m: the recorded surface stays at 1e-3 m.
        turn(&mut s, 1.0, 2.0, 1e-3, |t| 2.0 * PI * t, |_| 0.5e-3);
        assert!((s.ahead(4.0 * PI + 0.1).0 - 1e-3).abs() < 1e-12);
    }
}
