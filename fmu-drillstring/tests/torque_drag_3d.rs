//! Torque and drag in a 3-D well that builds and turns: the model's vector soft-string normal
//! force against Johancsik's eq 4.1 with its azimuth term, integrated here along a path
//! re-derived from the survey (tangents interpolated on the minimum-curvature arc).

// Scenarios are written as edits of the default configuration.
#![allow(clippy::field_reassign_with_default)]

mod common;
use common::*;
use fmu_drillstring::{Coefficients, Config, FrictionMode, SurveyStation};

const OD: f64 = 0.1016;
const ID: f64 = 0.0848;
const MU: f64 = 0.25;
const LENGTH: f64 = 3000.0;

fn stations() -> Vec<SurveyStation> {
    vec![
        SurveyStation::from_degrees(0.0, 0.0, 0.0),
        SurveyStation::from_degrees(800.0, 0.0, 0.0),
        SurveyStation::from_degrees(1400.0, 50.0, 60.0),
        SurveyStation::from_degrees(1900.0, 70.0, 150.0),
        SurveyStation::from_degrees(3200.0, 70.0, 150.0),
    ]
}

fn config() -> Config {
    let mut c = Config::default();
    let d = fmu_drillstring::config::DP_DAMPING;
    c.sections = vec![
        pipe("DP vertical", 800.0, OD, ID, 8, d),
        pipe("DP build and turn", 1100.0, OD, ID, 44, d),
        pipe("DP tangent", LENGTH - 1900.0, OD, ID, 22, d),
    ];
    c.survey = stations();
    c.friction.mode = FrictionMode::Combined;
    c.friction.combined = Coefficients::new(MU, MU);
    c.fluid.rotational_viscosity = 0.0;
    c
}

/// (inclination, azimuth) at `md` on the minimum-curvature path: the unit tangent turns
/// uniformly between stations, t = [sin((1−f)β) t1 + sin(fβ) t2] / sin β.
fn direction(md: f64) -> (f64, f64) {
    let s = stations();
    let tangent = |st: &SurveyStation| {
        [
            st.inclination.sin() * st.azimuth.cos(),
            st.inclination.sin() * st.azimuth.sin(),
            st.inclination.cos(),
        ]
    };
    let k = s
        .iter()
        .rposition(|st| st.md <= md)
        .unwrap_or(0)
        .min(s.len() - 2);
    let (t1, t2) = (tangent(&s[k]), tangent(&s[k + 1]));
    let f = ((md - s[k].md) / (s[k + 1].md - s[k].md)).clamp(0.0, 1.0);
    let cos_beta = (t1[0] * t2[0] + t1[1] * t2[1] + t1[2] * t2[2]).clamp(-1.0, 1.0);
    let beta = cos_beta.acos();
    let t: Vec<f64> = if beta < 1e-12 {
        t1.to_vec()
    } else {
        let (a, b) = (
            ((1.0 - f) * beta).sin() / beta.sin(),
            (f * beta).sin() / beta.sin(),
        );
        (0..3).map(|i| a * t1[i] + b * t2[i]).collect()
    };
    (t[2].clamp(-1.0, 1.0).acos(), t[1].atan2(t[0]))
}

/// Johancsik eq 4.1–4.3 from the free bottom up in 0.25 m elements; `axial` +1 pull-out,
/// −1 run-in, 0 rotating. Δθ and Δα are the increases over the element going up.
fn johancsik(axial: f64, w: f64) -> (f64, f64) {
    let ds = 0.25;
    let (mut f, mut torque) = (0.0, 0.0);
    for k in (0..(LENGTH / ds).round() as usize).rev() {
        let ((th_lo, az_lo), (th_up, az_up)) =
            (direction((k + 1) as f64 * ds), direction(k as f64 * ds));
        let theta = 0.5 * (th_lo + th_up);
        let dtheta = th_up - th_lo;
        let mut dalpha = az_up - az_lo;
        dalpha -= std::f64::consts::TAU * (dalpha / std::f64::consts::TAU).round();
        let weight = w * ds;
        let normal = ((f * dalpha * theta.sin()).powi(2)
            + (f * dtheta + weight * theta.sin()).powi(2))
        .sqrt();
        f += weight * theta.cos() + axial * MU * normal;
        if axial == 0.0 {
            torque += MU * normal * OD / 2.0;
        }
    }
    (f, torque)
}

fn model(velocity: f64, speed: f64, seconds: f64) -> (f64, f64) {
    let (hook, torque, _) = torque_and_drag(&config(), velocity, speed, seconds);
    (hook, torque)
}

#[test]
fn build_and_turn_well_matches_johancsik_with_the_azimuth_term() {
    let bf = config().fluid.buoyancy_factor.expect("default fixes BF");
    let w = buoyed_weight_per_length(&config().sections[0], bf);
    let rel = |a: f64, b: f64| (a - b) / b;
    let (ref_up, _) = johancsik(1.0, w);
    let (ref_down, _) = johancsik(-1.0, w);
    let (ref_rot, ref_torque) = johancsik(0.0, w);
    let (up, _) = model(-0.3, 0.0, 40.0);
    let (down, _) = model(0.3, 0.0, 40.0);
    let (rot, torque) = model(0.0, 5.2, 60.0);
    println!("3-D well: pull-out {up:.0} N vs {ref_up:.0} N ({:+.2}%), run-in {down:.0} N vs {ref_down:.0} N ({:+.2}%), rotating {rot:.0} N vs {ref_rot:.0} N ({:+.2}%), torque {torque:.0} N·m vs {ref_torque:.0} N·m ({:+.2}%)",
        100.0 * rel(up, ref_up), 100.0 * rel(down, ref_down), 100.0 * rel(rot, ref_rot), 100.0 * rel(torque, ref_torque));
    for (name, a, b) in [
        ("pull-out", up, ref_up),
        ("run-in", down, ref_down),
        ("rotating", rot, ref_rot),
        ("torque", torque, ref_torque),
    ] {
        assert!(rel(a, b).abs() < 0.03, "{name}: {a} vs {b}");
    }
}
