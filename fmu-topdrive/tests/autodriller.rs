//! Auto-driller against a stand-in string written here: one lumped string mass hanging from the
//! quill on a spring-damper (≈ 4 km of 4" drill pipe: 1.5e5 N/m), landing on a rock
//! spring-damper whose bottom advances with an ROP proportional to WOB.

use fmu_topdrive::hoist::{AutoDrillerState, HoistMode};
use fmu_topdrive::{Params, TopDrive};

struct StandInString {
    mass: f64,
    stiffness: f64,
    damping: f64,
    rock_stiffness: f64,
    rock_damping: f64,
    /// ROP per unit WOB [m/s per N].
    drillability: f64,
    position: f64,
    velocity: f64,
    hole_bottom: f64,
}

impl StandInString {
    /// 50 t hanging at rest on `stiffness` [N/m], `gap` [m] above the hole bottom; ROP 30 m/h
    /// at 100 kN.
    fn hanging(stiffness: f64, gap: f64) -> Self {
        let mass = 50e3;
        let static_stretch = mass * 9.81 / stiffness;
        StandInString {
            mass,
            stiffness,
            damping: 1.7e4,
            rock_stiffness: 5e7,
            rock_damping: 2e5,
            drillability: 30.0 / 3600.0 / 100e3,
            position: static_stretch,
            velocity: 0.0,
            hole_bottom: static_stretch + gap,
        }
    }

    /// Force in the quill connection, positive in compression (hanging: negative).
    fn top_force(&self, quill_position: f64, quill_velocity: f64) -> f64 {
        self.stiffness * (quill_position - self.position)
            + self.damping * (quill_velocity - self.velocity)
    }

    fn wob(&self) -> f64 {
        let penetration = self.position - self.hole_bottom;
        if penetration > 0.0 {
            (self.rock_stiffness * penetration + self.rock_damping * self.velocity).max(0.0)
        } else {
            0.0
        }
    }

    /// Semi-implicit Euler with the quill moving at constant velocity over `h`.
    fn advance(&mut self, quill_position: f64, quill_velocity: f64, h: f64, substeps: usize) {
        let dt = h / substeps as f64;
        for k in 0..substeps {
            let xq = quill_position + quill_velocity * k as f64 * dt;
            let wob = self.wob();
            let accel = 9.81 + (self.top_force(xq, quill_velocity) - wob) / self.mass;
            self.velocity += accel * dt;
            self.position += self.velocity * dt;
            self.hole_bottom += self.drillability * wob * dt;
        }
    }
}

#[test]
fn autodriller_holds_100_kn_within_5_percent() {
    let params = Params {
        hoist_mode: HoistMode::Wob,
        ..Default::default()
    };
    let mut td = TopDrive::new(params).expect("valid");
    let mut string = StandInString::hanging(1.5e5, 0.5);
    let mass = string.mass;
    td.inputs.quill_force = string.top_force(0.0, 0.0);
    td.initialize(0.0).expect("valid");
    let off_bottom = td.outputs().hook_load;
    let h = 1e-3;
    let setpoint = 100e3;
    let mut wob_tail = Vec::new();
    let mut estimate_tail = Vec::new();
    let mut tag_time = None;
    let mut peak_wob: f64 = 0.0;
    let mut last_outside = 0.0;
    let total = 150.0;
    let steps = (total / h) as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        td.inputs.wob_setpoint = if t >= 1.0 { setpoint } else { 0.0 };
        let (xq, vq) = (td.outputs().quill_position, td.outputs().quill_velocity);
        td.inputs.quill_force = string.top_force(xq, vq);
        td.step(h).expect("finite");
        string.advance(xq, vq, h, 10);
        if tag_time.is_none() && string.wob() > 0.0 {
            tag_time = Some(t);
        }
        peak_wob = peak_wob.max(string.wob());
        if t >= 1.0 && (string.wob() - setpoint).abs() > 0.05 * setpoint {
            last_outside = t;
        }
        if t >= total - 60.0 {
            wob_tail.push(string.wob());
            estimate_tail.push(td.outputs().wob_estimate);
        }
    }
    let o = td.outputs();
    assert_eq!(o.autodriller_state, AutoDrillerState::WobControl);
    let lo = wob_tail.iter().copied().fold(f64::MAX, f64::min);
    let hi = wob_tail.iter().copied().fold(f64::MIN, f64::max);
    let mean = wob_tail.iter().sum::<f64>() / wob_tail.len() as f64;
    let est = estimate_tail.iter().sum::<f64>() / estimate_tail.len() as f64;
    let rop = string.drillability * mean * 3600.0;
    println!(
        "auto-driller: off-bottom hook load {:.1} kN; tagged bottom at {:.2} s; last 60 s WOB {:.2}..{:.2} kN, mean {:.3} kN \
         (error {:+.3} %, worst {:.3} %); peak WOB {:.1} kN; within ±5 % from {:.1} s on; auto-driller estimate {:.3} kN; ROP {rop:.2} m/h; hook load {:.1} kN",
        off_bottom / 1e3,
        tag_time.unwrap_or(f64::NAN),
        lo / 1e3,
        hi / 1e3,
        mean / 1e3,
        (mean - setpoint) / setpoint * 100.0,
        ((lo - setpoint).abs().max((hi - setpoint).abs())) / setpoint * 100.0,
        peak_wob / 1e3,
        last_outside,
        est / 1e3,
        o.hook_load / 1e3
    );
    assert!((off_bottom - mass * 9.81).abs() < 1.0);
    assert!(tag_time.is_some(), "never reached bottom");
    assert!(
        lo > 0.95 * setpoint && hi < 1.05 * setpoint,
        "WOB {lo}..{hi}"
    );
}

#[test]
fn tare_waits_for_the_delay_and_zeroes_the_estimate() {
    let mut params = Params {
        hoist_mode: HoistMode::Wob,
        ..Default::default()
    };
    params.autodriller.tare_delay = 2.0;
    let mut td = TopDrive::new(params).expect("valid");
    td.inputs.wob_setpoint = 100e3;
    // The string's weight arrives after start (a string that starts unloaded and sags).
    td.inputs.quill_force = -400e3;
    let h = 1e-3;
    let mut states = Vec::new();
    for _ in 0..3000 {
        td.step(h).expect("finite");
        states.push((
            td.time(),
            td.outputs().autodriller_state,
            td.outputs().wob_estimate,
        ));
    }
    for &(t, s, _) in &states {
        let expected = if t < 2.0 + 0.5 * h {
            AutoDrillerState::Manual
        } else {
            AutoDrillerState::WobControl
        };
        assert_eq!(s, expected, "t = {t}");
    }
    // Tared after the hook load had settled at the string weight, so the estimate starts near
    // 0 instead of −400 kN.
    let (_, _, first) = states
        .iter()
        .find(|(_, s, _)| *s == AutoDrillerState::WobControl)
        .copied()
        .expect("switched on");
    assert!(first.abs() < 5e3, "estimate right after tare {first}");
}

/// Co-simulate the top drive with a short stand-in string (1.5e6 N/m, ≈ 400 m of drill pipe,
/// 5 cm off bottom; the WOB loop tuned for it) for `total` s at 1 ms; returns the mean true WOB
/// and ROP over the last 30 s and the final auto-driller state. On the 4 km string the ROP
/// loop's WOB builds with τ = 1/(k · drillability) ≈ 80 s, too slow for a unit test.
fn drill(
    mut params: Params,
    wob_setpoint: f64,
    rop_setpoint: f64,
    total: f64,
) -> (f64, f64, AutoDrillerState) {
    let stiffness = 1.5e6;
    params.autodriller.design_string_stiffness = stiffness;
    let mut td = TopDrive::new(params).expect("valid");
    let mut string = StandInString::hanging(stiffness, 0.05);
    td.inputs.quill_force = string.top_force(0.0, 0.0);
    td.initialize(0.0).expect("valid");
    td.inputs.wob_setpoint = wob_setpoint;
    td.inputs.rop_setpoint = rop_setpoint;
    let h = 1e-3;
    let steps = (total / h) as usize;
    let (mut wob_sum, mut count, mut bottom_start) = (0.0, 0, None);
    for k in 0..steps {
        let (xq, vq) = (td.outputs().quill_position, td.outputs().quill_velocity);
        td.inputs.quill_force = string.top_force(xq, vq);
        td.step(h).expect("finite");
        string.advance(xq, vq, h, 10);
        if (k as f64) * h >= total - 30.0 {
            bottom_start.get_or_insert(string.hole_bottom);
            wob_sum += string.wob();
            count += 1;
        }
    }
    let rop = (string.hole_bottom - bottom_start.unwrap_or(string.hole_bottom)) / 30.0;
    (wob_sum / count as f64, rop, td.outputs().autodriller_state)
}

#[test]
fn rop_mode_feeds_at_the_setpoint_below_the_wob_limit_and_is_limited_above_it() {
    let params = Params {
        hoist_mode: HoistMode::Rop,
        ..Default::default()
    };
    let drillability = StandInString::hanging(1.5e6, 0.05).drillability;
    // 20 m/h needs 66.7 kN on this rock: below the 100 kN limit, the ROP loop rules.
    let slow = 20.0 / 3600.0;
    let (wob, rop, state) = drill(params, 100e3, slow, 100.0);
    println!(
        "ROP mode 20 m/h: WOB {:.2} kN (rock needs {:.2}), ROP {:.3} m/h, {state:?}",
        wob / 1e3,
        slow / drillability / 1e3,
        rop * 3600.0
    );
    assert_eq!(state, AutoDrillerState::RopControl);
    assert!((rop - slow).abs() < 0.02 * slow, "ROP {rop}");
    assert!(
        (wob - slow / drillability).abs() < 0.02 * slow / drillability,
        "WOB {wob}"
    );
    // 40 m/h would need 133 kN: the WOB limit takes over and holds 100 kN.
    let fast = 40.0 / 3600.0;
    let (wob, rop, state) = drill(params, 100e3, fast, 100.0);
    println!(
        "ROP mode 40 m/h, 100 kN limit: WOB {:.2} kN, ROP {:.3} m/h, {state:?}",
        wob / 1e3,
        rop * 3600.0
    );
    assert_eq!(state, AutoDrillerState::WobLimited);
    assert!((wob - 100e3).abs() < 0.05 * 100e3, "WOB {wob}");
}

/// The WOB ramp (`autodriller_wob_ramp_rate`): the set-point the loop tracks rises from 0 at
/// the tare at the ramp's rate and stops on the set-point; a step of the set-point (as a
/// schedule sets it) is followed at the same rate, down as up. The true WOB follows the
/// ramp (its feed fed forward) and does not overshoot it, where the plain loop, taking the
/// whole set-point as a step, overshoots.
#[test]
fn the_wob_ramp_brings_the_setpoint_on_at_its_rate_and_follows_a_step_at_it() {
    let run = |rate: f64| {
        let mut params = Params {
            hoist_mode: HoistMode::Wob,
            ..Default::default()
        };
        params.autodriller.wob_ramp_rate = rate;
        let mut td = TopDrive::new(params).expect("valid");
        let mut string = StandInString::hanging(1.5e5, 1e-3);
        td.inputs.quill_force = string.top_force(0.0, 0.0);
        td.initialize(0.0).expect("valid");
        let h = 1e-3;
        let mut series = Vec::new();
        for k in 0..(100.0 / h) as usize {
            let t = k as f64 * h;
            td.inputs.wob_setpoint = if t < 60.0 { 100e3 } else { 60e3 };
            let (xq, vq) = (td.outputs().quill_position, td.outputs().quill_velocity);
            td.inputs.quill_force = string.top_force(xq, vq);
            td.step(h).expect("finite");
            string.advance(xq, vq, h, 10);
            series.push((t + h, td.outputs().wob_target, string.wob()));
        }
        series
    };
    let rate = 5e3;
    let ramped = run(rate);
    // The target: 5 kN/s from the tare at t = 0 to 100 kN at 20 s, held, then 5 kN/s down from
    // 60 s to 60 kN at 68 s.
    let expected = |t: f64| {
        if t < 60.0 {
            (rate * t).min(100e3)
        } else {
            (100e3 - rate * (t - 60.0)).max(60e3)
        }
    };
    for &(t, target, _) in &ramped {
        assert!(
            (target - expected(t)).abs() < rate * 1e-3 + 1e-6,
            "t = {t}: target {target}, expected {}",
            expected(t)
        );
    }
    let peak = |s: &[(f64, f64, f64)], from: f64, to: f64| {
        s.iter()
            .filter(|x| x.0 >= from && x.0 < to)
            .map(|x| x.2)
            .fold(f64::MIN, f64::max)
    };
    let low = |s: &[(f64, f64, f64)], from: f64, to: f64| {
        s.iter()
            .filter(|x| x.0 >= from && x.0 < to)
            .map(|x| x.2)
            .fold(f64::MAX, f64::min)
    };
    // Through the ramp the WOB stays within 5 kN of the target (a second's ramp).
    let lag = ramped
        .iter()
        .filter(|x| x.0 > 2.0 && x.0 < 20.0)
        .map(|x| (x.1 - x.2).abs())
        .fold(0.0, f64::max);
    let (over, under) = (peak(&ramped, 20.0, 60.0), low(&ramped, 68.0, 100.0));
    let plain = run(0.0);
    let plain_over = peak(&plain, 0.0, 60.0);
    println!(
        "WOB ramp 5 kN/s: WOB within {:.2} kN of the target through the ramp, peak {:.1} kN after it, \
         lowest {:.1} kN after the step down; without the ramp peak {:.1} kN",
        lag / 1e3,
        over / 1e3,
        under / 1e3,
        plain_over / 1e3
    );
    assert!(lag < 5e3, "WOB {lag} N off the ramp");
    assert!(over < 102e3, "ramped WOB overshoots to {over}");
    assert!(
        under > 57e3,
        "ramped WOB undershoots the step down to {under}"
    );
    assert!(
        plain_over > over + 2e3,
        "plain loop peak {plain_over}, ramped {over}"
    );
}
