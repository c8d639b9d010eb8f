//! Agitator: 200 kN at 125 rad/s, 650 m behind the bit in the default string (thesis §4.8).
//! The tool's force must oscillate at the set frequency and amplitude, and the string around it
//! must respond at that frequency (and not without the tool).
// Scenarios are written as edits of the default configuration, and matrices by index.
#![allow(clippy::field_reassign_with_default, clippy::needless_range_loop)]

mod common;
use common::*;
use fmu_drillstring::{Config, DrillString};

const AMPLITUDE: f64 = 200e3;
const OMEGA: f64 = 125.0;

/// Amplitude of the component at OMEGA of samples taken every `h` (whole periods).
fn amplitude_at(samples: &[f64], h: f64) -> f64 {
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, x) in samples.iter().enumerate() {
        let phase = OMEGA * k as f64 * h;
        re += (x - mean) * phase.cos();
        im += (x - mean) * phase.sin();
    }
    2.0 * re.hypot(im) / samples.len() as f64
}

struct Record {
    force: Vec<f64>,
    near_tension: Vec<f64>,
    tool_displacement: Vec<f64>,
    displacement_350: Vec<f64>,
    far_tension: Vec<f64>,
    tool: usize,
    at_350: usize,
    far: usize,
}

fn simulate(enabled: bool) -> Record {
    let mut c = Config::default();
    c.agitator.enabled = enabled;
    c.agitator.amplitude = AMPLITUDE;
    c.agitator.frequency = OMEGA;
    c.agitator.distance_behind_bit = 650.0;
    let mut probe = c.clone();
    probe.agitator.enabled = true;
    let layout = DrillString::new(&probe).expect("valid").layout;
    let tool = layout.agitator_segment.expect("inside the string");
    let bit = c.string_length() + c.bha_length;
    let at_350 = layout
        .segments
        .iter()
        .position(|s| s.md_top <= bit - 350.0 && bit - 350.0 <= s.md_bottom)
        .expect("350 m behind the bit");
    let far = tool - 10; // ≈1000 m further up the horizontal
    let mut s = DrillString::new(&c).expect("valid");
    s.settle_static();
    let h = 1e-4;
    // record 30 whole periods after 1 s of settling
    let period = std::f64::consts::TAU / OMEGA;
    let start = 1.0;
    let samples = (30.0 * period / h).round() as usize;
    let mut r = Record {
        force: vec![],
        near_tension: vec![],
        tool_displacement: vec![],
        displacement_350: vec![],
        far_tension: vec![],
        tool,
        at_350,
        far,
    };
    run(
        &mut s,
        start + samples as f64 * h,
        h,
        |_, _| {},
        |t, s| {
            if t > start + 0.5 * h {
                r.force.push(s.outputs.agitator_force);
                r.near_tension.push(s.outputs.tension[tool - 1]);
                r.tool_displacement.push(s.outputs.displacement[tool]);
                r.displacement_350.push(s.outputs.displacement[at_350]);
                r.far_tension.push(s.outputs.tension[far]);
            }
        },
    );
    r
}

#[test]
fn agitator_oscillates_as_set_and_the_string_responds() {
    let h = 1e-4;
    let on = simulate(true);
    let off = simulate(false);
    let peak = on.force.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    // frequency from the up-crossings of the tool force
    let mut crossings = vec![];
    for k in 1..on.force.len() {
        let (a, b) = (on.force[k - 1], on.force[k]);
        if a < 0.0 && b >= 0.0 {
            crossings.push((k as f64 - b / (b - a)) * h);
        }
    }
    let measured = std::f64::consts::TAU * (crossings.len() - 1) as f64
        / (crossings[crossings.len() - 1] - crossings[0]);
    let force_amplitude = amplitude_at(&on.force, h);
    println!("tool force: peak {peak:.0} N, amplitude at ω {force_amplitude:.0} N (set {AMPLITUDE}), frequency {measured:.3} rad/s (set {OMEGA})");
    assert!((peak - AMPLITUDE).abs() < 0.005 * AMPLITUDE);
    assert!((force_amplitude - AMPLITUDE).abs() < 0.005 * AMPLITUDE);
    assert!((measured - OMEGA).abs() < 0.005 * OMEGA);

    let near = amplitude_at(&on.near_tension, h);
    let far = amplitude_at(&on.far_tension, h);
    let tool_disp = amplitude_at(&on.tool_displacement, h);
    let disp_350 = amplitude_at(&on.displacement_350, h);
    let (near_off, disp_off) = (
        amplitude_at(&off.near_tension, h),
        amplitude_at(&off.tool_displacement, h),
    );
    println!(
        "response at ω: tension above the tool (segment {}) {near:.0} N, ≈1000 m up (segment {}) {far:.1} N; displacement of the tool {:.3} mm, 350 m behind the bit (segment {}) {:.3} mm; without the tool {near_off:.2e} N, {:.2e} mm",
        on.tool - 1,
        on.far,
        1e3 * tool_disp,
        on.at_350,
        1e3 * disp_350,
        1e3 * disp_off
    );
    assert!(
        near > 0.05 * AMPLITUDE,
        "the segment above the tool must carry the oscillation"
    );
    assert!(
        far < near && far > 0.0,
        "the response must decay along the string"
    );
    assert!(tool_disp > 0.0 && disp_350 > 0.0);
    assert!(
        near_off < 1e-6 * near && disp_off < 1e-6 * tool_disp,
        "no response at ω without the tool"
    );
}

#[test]
fn agitator_frequency_follows_the_mud_flow() {
    // a rising frequency–flow table (the shape of Fig 4.42): 0.022 m³/s → 108 rad/s
    let mut c = Config::default();
    c.agitator.enabled = true;
    c.agitator.frequency_from_flow = vec![(0.01, 60.0), (0.03, 140.0)];
    let mut s = DrillString::new(&c).expect("valid");
    s.inputs.mud_flow_rate = 0.022;
    s.settle_static();
    let h = 1e-4;
    let (mut last, mut crossings) = (0.0f64, Vec::new());
    run(
        &mut s,
        1.0,
        h,
        |_, _| {},
        |t, s| {
            let f = s.outputs.agitator_force;
            if last < 0.0 && f >= 0.0 {
                crossings.push(t - h * f / (f - last));
            }
            last = f;
        },
    );
    let measured = std::f64::consts::TAU * (crossings.len() - 1) as f64
        / (crossings[crossings.len() - 1] - crossings[0]);
    println!("flow 0.022 m³/s: agitator at {measured:.3} rad/s (table gives 108)");
    assert!((measured - 108.0).abs() < 0.005 * 108.0);
}
