//! What crosses the bit port (docs/PORTS.md §2, §6): the bit's motion as a bit–rock unit
//! receives it, and the contact loads' expansion that the unit publishes and its neighbour
//! follows inside its step. Plain data the units' physics use, and the variable rows every
//! bit–rock unit that offers them declares the same way.

use serde::{Deserialize, Serialize};

use crate::model::Variable;

/// The bit's motion as a bit–rock unit receives it (docs/PORTS.md §2: `bit_position`,
/// `bit_velocity`, `bit_angle`, `bit_speed`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BitMotion {
    /// Axial displacement from the start, downhole positive [m].
    pub position: f64,
    pub velocity: f64,
    /// Rotation, clockwise from above positive [rad].
    pub angle: f64,
    pub speed: f64,
}

impl BitMotion {
    /// The motion `tau` later along its held velocity and speed (§4.1); a negative `tau`
    /// moves it back.
    pub fn advanced(&self, tau: f64) -> BitMotion {
        BitMotion {
            position: self.position + self.velocity * tau,
            angle: self.angle + self.speed * tau,
            ..*self
        }
    }
}

mod contract;
mod markdown;

pub use contract::*;
pub use markdown::{blocks as markdown_blocks, connections_markdown, markdown};

/// The motion inputs the bit–rock unit's loads depend on within a step (their feedthrough):
/// [`BITROCK_BIT`]'s motion, as the `depends_on` of the unit's other outputs takes them.
pub const BIT_MOTION: [&str; 4] = ["bit_position", "bit_velocity", "bit_angle", "bit_speed"];

/// A bit–rock unit's motion inputs at [`BITROCK_BIT`]: the four of [`MOTION`] at `motion`,
/// and, with `motion_time`, the optional `bit_motion_time` (§6.2) there.
pub fn bit_motion_inputs<M: 'static>(
    motion: fn(&mut M) -> &mut BitMotion,
    motion_time: Option<fn(&mut M) -> &mut f64>,
) -> Vec<Variable<M>> {
    let advanced =
        " Held over a step, the position/angle advanced by velocity/speed x step until set again.";
    let bit = BITROCK_BIT;
    let mut rows = vec![
        bit.row(
            &POSITION,
            format!("Axial displacement of the bit from its start, downhole positive.{advanced}"),
            move |m: &mut M| &mut motion(m).position,
        ),
        bit.row(
            &VELOCITY,
            "Axial velocity of the bit, downhole positive",
            move |m: &mut M| &mut motion(m).velocity,
        ),
        bit.row(
            &ANGLE,
            format!("Rotation of the bit, clockwise from above positive, unbounded.{advanced}"),
            move |m: &mut M| &mut motion(m).angle,
        ),
        bit.row(
            &SPEED,
            "Angular speed of the bit, clockwise from above positive",
            move |m: &mut M| &mut motion(m).speed,
        ),
    ];
    rows.extend(motion_time.map(|access| {
        bit.row(
            &MOTION_TIME,
            "Optional: the time bit_position, bit_velocity, bit_angle and bit_speed belong to (the BHA's bit_motion_time); before the step's start or unconnected, they belong to the start of the step",
            access,
        )
    }));
    rows
}

/// A bit–rock unit's [`LoadExpansion`] at `expansion` as its nine outputs at [`BITROCK_BIT`]
/// (§6.1).
#[rustfmt::skip]
pub fn expansion_outputs<M: 'static>(expansion: fn(&mut M) -> &mut LoadExpansion) -> Vec<Variable<M>> {
    expansion_rows(BITROCK_BIT, expansion, [
        "Interface linearisation: dWOB/d bit_position",
        "Interface linearisation: dWOB/d bit_velocity",
        "Interface linearisation: dWOB/dt with the bit's axial motion held (the hole drilled on, the bit turning on)",
        "Interface linearisation: dTOB/dWOB at fixed bit speed",
        "Interface linearisation: dTOB/d bit_speed at fixed WOB",
        "Interface linearisation: the time bit_force, bit_torque and their derivatives belong to",
        "Interface linearisation: the bit position they belong to (bit_position advanced to bit_reference_time); off bottom, where the contact force would reach 0",
        "Interface linearisation: the bit velocity they belong to",
        "Interface linearisation: the bit speed they belong to",
    ])
}

/// The [`LoadExpansion`] at `expansion` as the nine [`LINEARISATION`] rows at `end` (outputs
/// of the unit below the port, inputs of the one above), with the unit's `descriptions`.
pub fn expansion_rows<M: 'static>(
    end: End,
    expansion: fn(&mut M) -> &mut LoadExpansion,
    descriptions: [&str; 9],
) -> Vec<Variable<M>> {
    type Field = fn(&mut LoadExpansion) -> &mut f64;
    let fields: [Field; 9] = [
        |e| &mut e.force_d_position,
        |e| &mut e.force_d_velocity,
        |e| &mut e.force_d_time,
        |e| &mut e.torque_d_force,
        |e| &mut e.torque_d_speed,
        |e| &mut e.reference_time,
        |e| &mut e.reference_position,
        |e| &mut e.reference_velocity,
        |e| &mut e.reference_speed,
    ];
    LINEARISATION
        .iter()
        .zip(fields.into_iter().zip(descriptions))
        .map(|(q, (field, description))| {
            end.row(q, description, move |m: &mut M| field(expansion(m)))
        })
        .collect()
}

/// A contact's loads expanded about the instant they were computed for (docs/PORTS.md §6.1):
/// what a bit–rock unit publishes with `bit_force` and `bit_torque`, and what the unit above
/// it (the BHA at its bit, the drill string at its bottom when it sits on the bit) follows
/// inside its step at its own motion x, v, ω and time t:
///
///   F(t) = max(0, F + F_x (x − x_r) + F_v (v − v_r) + F_t (t − t_r)),
///   T(t) = T + T_F (F(t) − F) + T_ω (ω − ω_r), and 0 where F(t) = 0,
///
/// instead of holding loads computed for another instant. All 0: not offered.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadExpansion {
    /// F_x [N/m], F_v [N·s/m], F_t [N/s]
    pub force_d_position: f64,
    pub force_d_velocity: f64,
    pub force_d_time: f64,
    /// T_F [m], T_ω [N·m·s/rad]
    pub torque_d_force: f64,
    pub torque_d_speed: f64,
    /// t_r [s], x_r [m], v_r [m/s], ω_r [rad/s]
    pub reference_time: f64,
    pub reference_position: f64,
    pub reference_velocity: f64,
    pub reference_speed: f64,
}

impl LoadExpansion {
    /// Some derivative is given: the loads follow the motion inside the step.
    pub fn is_active(&self) -> bool {
        self.force_d_position != 0.0
            || self.force_d_velocity != 0.0
            || self.force_d_time != 0.0
            || self.torque_d_speed != 0.0
    }
}

/// A motion line sent: position and velocity at a time [m, m/s, s].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct Line {
    x: f64,
    v: f64,
    t: f64,
}

impl Line {
    fn at(&self, t: f64) -> f64 {
        self.x + self.v * (t - self.t)
    }
}

/// How fast the order scores forget: a reading's weight after n exchanges is 0.9ⁿ.
const MEMORY: f64 = 0.9;
/// The time over which the drilling rate is averaged from the rock's position [s].
const DRILLING_RATE_TIME: f64 = 0.02;

/// Where the contact puts the rock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Rock {
    /// The hole bottom in the port's coordinates at `time` [m], and how fast it is drilled
    /// away, averaged [m/s].
    position: f64,
    time: f64,
    rate: f64,
    /// TOB / WOB [m].
    torque_per_force: f64,
}

/// Following a contact's loads that come without their expansion (docs/PORTS.md §6.3: a
/// vendor's bit–rock unit with the six port variables), from the contact's stiffness k and
/// damping c stated as parameters. The unit above keeps one and asks it, at the start of each
/// step, for the expansion to follow.
///
/// Such a unit computes the force from the motion it was given, advanced along its velocity
/// (PORTS.md §4.1): the force belongs to a *line* x_L + v_L (t − t_L) of the motion sent at some
/// communication point, a step on along it. Inside its step the upper unit then applies
///
///   F(t) = max(0, F + k (x(t) − x_L(t_F) − ṡ (t − t_F)) + c (v(t) − v_L)),   T(t) = T F(t)/F,
///
/// the contact's response to the motion leaving that line, the rock drilled away at ṡ
/// (averaged from where the readings put it). Which line depends on the master's order, which a
/// unit cannot see: a Gauss–Seidel master that steps the bit–rock unit first (or last) hands
/// over a force made from the motion sent at the start of this step; a Jacobi master (libcosim,
/// ecos, OMSimulator) one made from the motion sent a step earlier. Taken with the wrong line
/// the correction is a step out of phase and the bit bounces. So the two are told apart by the
/// loads themselves: with a contact of stiffness k, the force changes from one exchange to the
/// next by k times the shift between the two lines it was made from; each reading scores both
/// orders by that prediction's error (squared, decaying over ~10 exchanges) and the step follows
/// the better. In steady drilling they agree and the choice does not matter; in a bouncing
/// contact they differ by the bounce. While the held force is 0 the contact is followed at the
/// rock where the last contact left it (held at 0, a Jacobi master's bit fell onto the rock for
/// a whole step and bounced off it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HeldLoads {
    /// The motion at the last three step starts, newest first; `count` of them are set.
    sent: [Line; 3],
    count: usize,
    /// The force received at the start of the last step (0: none, or off the rock).
    last_force: f64,
    /// Decaying sums of the squared prediction errors: the force made from the motion sent at
    /// this step's start, and from the one a step before [N²].
    scores: [f64; 2],
    rock: Option<Rock>,
}

impl HeldLoads {
    /// The expansion to follow over the step that starts at `time` with the port at `x`, `v`,
    /// `w` and the held loads `force`, `torque`; None where nothing is known of the contact
    /// (none stated, or never touched).
    pub fn start_step(
        &mut self,
        (stiffness, damping): (f64, f64),
        (force, torque): (f64, f64),
        time: f64,
        (x, v, w): (f64, f64, f64),
    ) -> Option<LoadExpansion> {
        if stiffness.is_nan() || stiffness <= 0.0 {
            return None;
        }
        let step = time - self.sent[0].t;
        self.sent = [Line { x, v, t: time }, self.sent[0], self.sent[1]];
        self.count = (self.count + 1).min(3);
        if self.count == 3 && force > 0.0 && self.last_force > 0.0 {
            // Each force a step on along its line, the rock drilled on meanwhile.
            let drilled = self.rock.map_or(0.0, |r| r.rate) * step;
            let shift = |a: Line, b: Line| {
                stiffness * (a.at(a.t + step) - b.at(b.t + step) - drilled) + damping * (a.v - b.v)
            };
            let change = force - self.last_force;
            for (score, (a, b)) in self.scores.iter_mut().zip([(0, 1), (1, 2)]) {
                let error = change - shift(self.sent[a], self.sent[b]);
                *score = MEMORY * *score + error * error;
            }
        }
        self.last_force = force;
        let line = if self.scores[1] < self.scores[0] {
            self.sent[1]
        } else {
            self.sent[0]
        };
        let t_force = line.t + step;
        if force > 0.0 {
            let position = line.at(t_force) - force / stiffness;
            let rate = match self.rock {
                Some(r) if t_force > r.time => {
                    let weight = ((t_force - r.time) / DRILLING_RATE_TIME).min(1.0);
                    r.rate + weight * ((position - r.position) / (t_force - r.time) - r.rate)
                }
                Some(r) => r.rate,
                None => 0.0,
            };
            self.rock = Some(Rock {
                position,
                time: t_force,
                rate,
                torque_per_force: torque / force,
            });
            return Some(LoadExpansion {
                force_d_position: stiffness,
                force_d_velocity: damping,
                force_d_time: -stiffness * rate,
                torque_d_force: torque / force,
                torque_d_speed: 0.0,
                reference_time: t_force,
                reference_position: line.at(t_force),
                reference_velocity: line.v,
                reference_speed: w,
            });
        }
        // Off the rock by the held force, made from a motion a step old: the port may be back
        // where the last contact left the rock (not drilled since).
        self.rock.map(|rock| LoadExpansion {
            force_d_position: stiffness,
            force_d_velocity: damping,
            torque_d_force: rock.torque_per_force,
            reference_time: time,
            reference_position: rock.position,
            reference_speed: w,
            ..LoadExpansion::default()
        })
    }
}

/// How far the bit's motion strays, between two exchanges, from the line the bit–rock unit
/// drills along: at the expansion's reference time the unit's view of the bit
/// (`bit_reference_position`, `_velocity`: the motion it was sent, extrapolated) against where
/// the bit is, as the force it is off by, F_x (x − x_r) + F_v (v − v_r). Its RMS over the last
/// ~`EXTRAPOLATION_MEMORY` exchanges, counted once the bit has been on the rock without a break
/// for as many, over the force's level there, is the share of the WOB the unit gets wrong, and
/// of the hole it drills with it. Measured on the default scenario (20 s; the largest value
/// after the first 2 s), from results.csv recorded at every communication point, the view
/// taken as the last record's motion extrapolated (F_x (x_n − x_{n−1} − v_{n−1} h), this
/// average over it): 0.0015 with Gauss–Seidel at 1e-3 s, 0.0064 with Jacobi at 2e-3 s
/// (WOB 0.30 % RMS off the monolithic run), 0.020 at 3.2e-3 s (0.98 %), 0.018 with top-down
/// Gauss–Seidel at 3.2e-3 s, 0.0076 with bottom-up at 6.4e-3 s (0.74 %); 0.030–0.068 with
/// Jacobi at 6.4e-3 s (4.9 %: the WOB wanders at 2.8 Hz, with no reversal from one exchange to
/// the next for [`Alternation`] to see). The landing taps, off the rock in between, and the
/// first, light touches (a shorter memory warned at 0.8 s with Gauss–Seidel at 1e-3 s) do not
/// count.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ExtrapolationError {
    on_rock: u32,
    /// Exchanges averaged so far: the averages start at 0, and are read corrected for it.
    averaged: u32,
    square: f64,
    level: f64,
    warned: bool,
}

/// The exchanges the view's error is averaged over.
pub const EXTRAPOLATION_MEMORY: f64 = 300.0;
/// Above this RMS error of the bit–rock unit's view, over the force's level, the coupling does
/// not hold.
pub const EXTRAPOLATION_SHARE: f64 = 0.025;

impl ExtrapolationError {
    /// One exchange: the force the unit's view is off by, and the force. The first time the
    /// share passes [`EXTRAPOLATION_SHARE`] the share and the mean force (once per run), else None.
    pub fn record(&mut self, error: f64, force: f64) -> Option<(f64, f64)> {
        if force <= 0.0 {
            self.on_rock = 0;
            return None;
        }
        self.on_rock = self.on_rock.saturating_add(1);
        if f64::from(self.on_rock) <= EXTRAPOLATION_MEMORY {
            return None;
        }
        let weight = 1.0 / EXTRAPOLATION_MEMORY;
        self.square += weight * (error * error - self.square);
        self.level += weight * (force - self.level);
        self.averaged = self.averaged.saturating_add(1);
        // Both averages are short of their value by the same factor while they fill.
        let filled = 1.0 - (1.0 - weight).powi(self.averaged.min(10_000) as i32);
        let share = (self.square / filled).sqrt() / (self.level / filled);
        let full = f64::from(self.averaged) >= EXTRAPOLATION_MEMORY;
        (full && !self.warned && share > EXTRAPOLATION_SHARE).then(|| {
            self.warned = true;
            (share, self.level / filled)
        })
    }
}

/// A contact force that keeps reversing from one communication point to the next, as a unit
/// that receives it sees it: the sign of the force's change flips between successive exchanges,
/// by more than a tenth of the force's level, at more than `ALTERNATION_SHARE` of the last
/// ~`ALTERNATION_MEMORY` exchanges. That is a bit ringing on the rock within each step, the force
/// jumping between 0 and up to twice its mean (libcosim at 6.4e-3 s: 56 % of the exchanges, in
/// runs of up to 19). A vibration sampled finer than its period reverses at its turning points
/// only, the bit's first taps on landing twice per tap (28 % for a tap every 7 exchanges), noise
/// by less than a tenth of the level: none of them gets there. (`drillsim run`'s step
/// alternation measures the same on the recorded WOB.)
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Alternation {
    last: [f64; 2],
    count: u32,
    /// The share of reversing exchanges, and the mean |force|, both averaged over the memory.
    share: f64,
    level: f64,
    warned: bool,
}

/// The exchanges the share is averaged over.
pub const ALTERNATION_MEMORY: f64 = 100.0;
/// A reversal smaller than this is not counted [N]: a bit landing touches the rock with tens of
/// newtons, tapping from one exchange to the next (a vendor bit–rock unit in Jacobi at 1e-3 s:
/// 40 % of the exchanges about a mean of 36 N, at 1.7 s), which is no coupling failing; the
/// one this looks for alternates between 0 and twice a WOB of kilonewtons.
pub const ALTERNATION_FLOOR: f64 = 100.0;
/// Above this share of reversing exchanges the coupling does not hold.
pub const ALTERNATION_SHARE: f64 = 0.4;

impl Alternation {
    /// One received force; the first time the share of reversals passes
    /// [`ALTERNATION_SHARE`] after a full memory of exchanges, the share and the mean force
    /// (once per run: a unit warns once), else None.
    pub fn record(&mut self, force: f64) -> Option<(f64, f64)> {
        let [a, b] = self.last;
        let (before, after) = (b - a, force - b);
        let floor = (0.1 * (a.abs() + b.abs() + force.abs()) / 3.0).max(ALTERNATION_FLOOR);
        let reverses =
            self.count >= 2 && before * after < 0.0 && before.abs().min(after.abs()) > floor;
        let weight = 1.0 / ALTERNATION_MEMORY;
        self.share += weight * (f64::from(u8::from(reverses)) - self.share);
        self.level += weight * (force.abs() - self.level);
        self.last = [b, force];
        self.count = self.count.saturating_add(1);
        let full = f64::from(self.count) > ALTERNATION_MEMORY;
        (full && !self.warned && self.share > ALTERNATION_SHARE).then(|| {
            self.warned = true;
            (self.share, self.level)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bit_motion_is_the_bit_ports_motion() {
        assert_eq!(BIT_MOTION.to_vec(), BITROCK_BIT.feedthrough(&FORCE));
    }

    /// A contact of stiffness k: F = k (x − s) with the rock s drilled away at a steady rate,
    /// the force made by a Jacobi master from the motion sent a step earlier; the motion sent
    /// rings at twice the step. The order is recognised, and the expansion's force at the motion
    /// sent equals the contact's there.
    #[test]
    fn held_loads_recognise_the_master_order_and_follow_the_contact() {
        let (k, h, rate) = (8e8, 1e-3, 5e-3);
        let rock = |t: f64| rate * t;
        let motion = |n: usize| {
            let t = n as f64 * h;
            let ring = if n.is_multiple_of(2) { 1e-6 } else { -1e-6 };
            (rock(t) + 1e-4 + ring, rate - 2.0 * ring / h, t)
        };
        let mut held = HeldLoads::default();
        let mut expansion = None;
        for n in 1..120 {
            let (x, v, t) = motion(n);
            // the force a step on along the line sent a step before (Jacobi)
            let (xp, vp, tp) = motion(n - 1);
            let force = k * (xp + vp * (t - tp) - rock(t));
            expansion = held.start_step((k, 0.0), (force, 0.1 * force), t, (x, v, 10.0));
        }
        assert!(held.scores[1] < 0.01 * held.scores[0], "{:?}", held.scores);
        let e = expansion.expect("on the rock");
        let (x, v, t) = motion(119);
        let predicted = k * (x - e.reference_position)
            + e.force_d_time * (t - e.reference_time)
            + e.force_d_velocity * (v - e.reference_velocity);
        let (xp, vp, tp) = motion(118);
        let held_force = k * (xp + vp * (t - tp) - rock(t));
        let truth = k * (x - rock(t));
        assert!(
            (held_force + predicted - truth).abs() < 1e-3 * truth,
            "{} vs {truth}",
            held_force + predicted
        );
        assert!(
            (e.force_d_time + k * rate).abs() < 0.02 * k * rate,
            "drilling rate {}",
            -e.force_d_time / k
        );
        assert!((e.torque_d_force - 0.1).abs() < 1e-12);
        // without a stated contact nothing is followed
        assert!(HeldLoads::default()
            .start_step((0.0, 0.0), (1e5, 1e4), 1.0, (0.0, 0.0, 1.0))
            .is_none());
    }

    #[test]
    fn alternation_tells_a_bouncing_coupling_from_a_vibrating_bit() {
        let mut smooth = Alternation::default();
        for n in 0..5000 {
            let f = 1e5 * (1.0 + 0.3 * (2.0 * std::f64::consts::PI * 3.0 * n as f64 * 1e-3).sin());
            assert_eq!(smooth.record(f), None, "at {n}");
        }
        // landing: taps of 50 kN every 7 exchanges, then on the rock with 1 % noise
        let mut landing = Alternation::default();
        for n in 0..5000u32 {
            let f = if n < 1000 {
                if n % 7 == 0 {
                    5e4
                } else {
                    0.0
                }
            } else {
                1e5 * (1.0 + 0.01 * if n.is_multiple_of(2) { 1.0 } else { -1.0 })
            };
            assert_eq!(landing.record(f), None, "at {n}");
        }
        // a landing's light taps, every other exchange at tens of newtons
        let mut tapping = Alternation::default();
        assert!((0..5000).all(|n| tapping
            .record(if n % 2 == 0 { 0.0 } else { 70.0 })
            .is_none()));
        let mut bouncing = Alternation::default();
        let warned: Vec<_> = (0..5000)
            .filter_map(|n| bouncing.record(if n % 2 == 0 { 0.0 } else { 2e5 }))
            .collect();
        assert_eq!(warned.len(), 1, "once");
        assert!(warned[0].0 > ALTERNATION_SHARE, "{:?}", warned[0]);
    }

    /// A view 1 % off warns not; 5 % off it warns once, after a memory on the rock; taps off
    /// the rock in between (30 % off each) never fill the memory.
    #[test]
    fn extrapolation_error_warns_once_where_the_view_is_off() {
        let wave = |n: u32| (0.7 * f64::from(n)).sin();
        let mut close = ExtrapolationError::default();
        assert!((0..5000).all(|n| close.record(1e3 * wave(n), 1e5).is_none()));
        let mut taps = ExtrapolationError::default();
        assert!((0..5000).all(|n| taps
            .record(3e4 * wave(n), if n % 250 == 0 { 0.0 } else { 1e5 })
            .is_none()));
        let mut off = ExtrapolationError::default();
        let warned: Vec<_> = (0..5000)
            .filter_map(|n| off.record(5e3 * wave(n), 1e5).map(|w| (n, w)))
            .collect();
        assert_eq!(warned.len(), 1, "{warned:?}");
        let (n, (share, level)) = warned[0];
        assert!(
            n >= 599 && (share - 0.05 / 2f64.sqrt()).abs() < 0.01 && (level - 1e5).abs() < 1.0,
            "{warned:?}"
        );
    }
}
