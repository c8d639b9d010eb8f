//! Torque and drag of a uniform 4 in DP string on the default well, against an independent
//! soft-string integration (Johancsik et al. 1984, thesis eq 4.1–4.3) written here.
//!
//! The model runs dynamically: the quill pulls out or runs in at 0.3 m/s, or turns at
//! 5.2 rad/s with the block held, until the string slides steadily; friction is the combined
//! element with one coefficient μ = 0.25 (μ_s = μ_k), no mud flow and no fluid torque (the
//! reference has neither).
//!
//! Drag up > drag down (thesis §4.6) is what soft-string theory gives while the string ends in
//! the build; with the 2.1 km horizontal of the full string and a free bottom, the compression
//! that run-in friction builds at the heel presses the build section harder than pull-out
//! tension does, and the reference and the model both give drag down > drag up there.
// Scenarios are written as edits of the default configuration, and matrices by index.
#![allow(clippy::field_reassign_with_default, clippy::needless_range_loop)]

mod common;
use common::*;
use fmu_drillstring::{Coefficients, Config, FrictionMode};

const OD: f64 = 0.1016;
const ID: f64 = 0.0848;
const MU: f64 = 0.25;
const FULL_LENGTH: f64 = 4283.0; // 4340 m TD less the ≈57 m BHA
const IN_BUILD_LENGTH: f64 = 2100.0; // the string ends 380 m into the build

fn config(length: f64) -> Config {
    let eob = KOP + BUILD_RADIUS * std::f64::consts::FRAC_PI_2;
    let mut c = Config::default();
    let d = fmu_drillstring::config::DP_DAMPING;
    // the thesis's 10 / 20 / 25 segments over the vertical, build and horizontal (§4.6.2)
    c.sections = vec![pipe("DP vertical", KOP, OD, ID, 10, d)];
    if length > eob {
        c.sections.push(pipe("DP build", eob - KOP, OD, ID, 20, d));
        c.sections
            .push(pipe("DP horizontal", length - eob, OD, ID, 25, d));
    } else {
        let build = length - KOP;
        c.sections.push(pipe(
            "DP build",
            build,
            OD,
            ID,
            (20.0 * build / (eob - KOP)).ceil() as usize,
            d,
        ));
    }
    c.survey = fmu_drillstring::survey::default_well(4340.0);
    c.friction.mode = FrictionMode::Combined;
    c.friction.combined = Coefficients::new(MU, MU);
    c.fluid.rotational_viscosity = 0.0;
    c
}

/// Johancsik soft-string: integrate from the free bottom (F = 0) to the surface in 0.25 m
/// elements. `axial` is +1 pulling out, −1 running in, 0 rotating (no axial friction).
/// Returns (hook load [N], surface torque [N·m]; torque only when rotating).
fn johancsik(length: f64, axial: f64, w: f64) -> (f64, f64) {
    let ds = 0.25;
    let steps = (length / ds).round() as usize;
    let (mut f, mut torque) = (0.0, 0.0);
    for k in (0..steps).rev() {
        let (lower, upper) = ((k + 1) as f64 * ds, k as f64 * ds);
        let (th_lo, th_up) = (
            default_well_inclination(lower),
            default_well_inclination(upper),
        );
        let theta = 0.5 * (th_lo + th_up);
        // Δθ: inclination increase over the element in the direction of integration (upwards),
        // so a build section under tension lifts the pipe off the low side (Fig 4.1 FBD)
        let dtheta = th_up - th_lo;
        let dalpha = 0.0; // the default well does not turn
        let weight = w * ds;
        let normal = ((f * dalpha * theta.sin()).powi(2)
            + (f * dtheta + weight * theta.sin()).powi(2))
        .sqrt();
        f += weight * theta.cos() + axial * MU * normal; // eq 4.2
        if axial == 0.0 {
            torque += MU * normal * OD / 2.0; // eq 4.3
        }
    }
    (f, torque)
}

/// Runs the model with the quill at `velocity` [m/s] and `speed` [rad/s] for `seconds`;
/// returns mean hook load and surface torque over the last 5 s.
fn model(length: f64, velocity: f64, speed: f64, seconds: f64) -> (f64, f64) {
    let (hook, torque, s) = torque_and_drag(&config(length), velocity, speed, seconds);
    let sliding = s.outputs.stuck.iter().filter(|&&x| x).count();
    let friction_segments = s.layout.segments.iter().filter(|g| g.friction).count();
    println!("  quill {velocity} m/s, {speed} rad/s: {sliding} of {friction_segments} contacts stuck at the end");
    (hook, torque)
}

/// The string's steady balance (`Segments::steady_loads`) at the quill's motion: hook load and
/// surface torque.
fn steady(length: f64, velocity: f64, speed: f64) -> (f64, f64) {
    let c = config(length);
    let segments = fmu_drillstring::section::Segments::new(&c);
    let motion = fmu_drillstring::Motion {
        velocity,
        speed,
        flow_rate: 0.0,
    };
    let loads = segments.steady_loads(&|_| c.friction, motion, (0.0, 0.0));
    (loads.hook_load(), loads.surface_torque())
}

/// (pick-up, slack-off, rotating hook load, rotating torque) from the model and the reference.
fn compare(length: f64) -> ([f64; 4], [f64; 4]) {
    let bf = config(length)
        .fluid
        .buoyancy_factor
        .expect("default fixes BF");
    let w = buoyed_weight_per_length(&config(length).sections[0], bf);
    let (ref_up, _) = johancsik(length, 1.0, w);
    let (ref_down, _) = johancsik(length, -1.0, w);
    let (ref_rot, ref_torque) = johancsik(length, 0.0, w);
    println!("string length {length} m:");
    let (up, _) = model(length, -0.3, 0.0, 40.0);
    let (down, _) = model(length, 0.3, 0.0, 40.0);
    let (rot, torque) = model(length, 0.0, 5.2, 60.0);
    let rel = |a: f64, b: f64| (a - b) / b;
    println!(
        "  pull-out hook load   {up:.0} N vs Johancsik {ref_up:.0} N ({:+.2}%)",
        100.0 * rel(up, ref_up)
    );
    println!(
        "  run-in hook load     {down:.0} N vs Johancsik {ref_down:.0} N ({:+.2}%)",
        100.0 * rel(down, ref_down)
    );
    println!(
        "  rotating hook load   {rot:.0} N vs Johancsik {ref_rot:.0} N ({:+.2}%)",
        100.0 * rel(rot, ref_rot)
    );
    println!(
        "  rotating torque      {torque:.0} N·m vs Johancsik {ref_torque:.0} N·m ({:+.2}%)",
        100.0 * rel(torque, ref_torque)
    );
    println!(
        "  drag up {:.0} N, drag down {:.0} N (reference {:.0} / {:.0})",
        up - rot,
        rot - down,
        ref_up - ref_rot,
        ref_rot - ref_down
    );
    // the steady balance is the dynamic string's once it slides steadily: the same segments,
    // elements and mud forces, without the time stepping
    let (steady_up, _) = steady(length, -0.3, 0.0);
    let (steady_down, _) = steady(length, 0.3, 0.0);
    let (steady_rot, steady_torque) = steady(length, 0.0, 5.2);
    for (name, a, b) in [
        ("pull-out", steady_up, up),
        ("run-in", steady_down, down),
        ("rotating", steady_rot, rot),
        ("torque", steady_torque, torque),
    ] {
        println!(
            "  steady {name} {a:.1} vs dynamic {b:.1} ({:+.4}%)",
            100.0 * rel(a, b)
        );
        assert!(
            rel(a, b).abs() < 2e-4,
            "{length} m, steady {name}: {a} vs {b}"
        ); // measured ≤ 6.3e-5
    }
    for (name, a, b) in [
        ("pull-out", up, ref_up),
        ("run-in", down, ref_down),
        ("rotating", rot, ref_rot),
        ("torque", torque, ref_torque),
    ] {
        assert!(rel(a, b).abs() < 0.03, "{length} m, {name}: {a} vs {b}");
    }
    (
        [up, down, rot, torque],
        [ref_up, ref_down, ref_rot, ref_torque],
    )
}

#[test]
fn full_string_matches_the_soft_string_reference() {
    let (m, r) = compare(FULL_LENGTH);
    // the model orders the drags as the reference does (see the module note)
    assert_eq!(m[0] - m[2] > m[2] - m[1], r[0] - r[2] > r[2] - r[1]);
}

#[test]
fn string_ending_in_the_build_drags_more_up_than_down() {
    let (m, r) = compare(IN_BUILD_LENGTH);
    assert!(
        r[0] - r[2] > r[2] - r[1],
        "reference: drag up must exceed drag down"
    );
    assert!(
        m[0] - m[2] > m[2] - m[1],
        "model: drag up must exceed drag down (thesis §4.6)"
    );
}
