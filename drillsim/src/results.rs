//! What `drillsim run` writes besides the plots: `results.csv` (every recorded variable, exact
//! round-trip decimals) and `summary.json` (the indicators of issue 6).

use std::io::Write;
use std::path::Path;

use serde_json::{json, Map, Value};

use crate::master::Results;

/// Bit speed below this counts as stuck [rad/s].
pub const STUCK_SPEED: f64 = 0.1;

pub fn write_csv(results: &Results, path: &Path) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut w = std::io::BufWriter::new(file);
    let fail = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
    writeln!(w, "{}", results.columns.join(",")).map_err(fail)?;
    for row in &results.rows {
        let line: Vec<String> = row.iter().map(|x| format!("{x:e}")).collect();
        writeln!(w, "{}", line.join(",")).map_err(fail)?;
    }
    w.flush().map_err(fail)
}

/// The first of `candidates` that was recorded.
pub fn pick<'a>(results: &Results, candidates: &[&'a str]) -> Option<(&'a str, Vec<f64>)> {
    candidates.iter().find_map(|c| results.series(c).map(|s| (*c, s)))
}

pub const BIT_SPEED: [&str; 3] = ["bitrock.bit_speed", "bha.bit_speed", "source.bit_speed"];
pub const WOB: [&str; 1] = ["bitrock.bit_force"];
pub const TOB: [&str; 1] = ["bitrock.bit_torque"];
pub const ROP: [&str; 1] = ["bitrock.rop"];
pub const SURFACE_TORQUE: [&str; 2] = ["topdrive.surface_torque", "drillstring.surface_torque"];
pub const HOOK_LOAD: [&str; 2] = ["topdrive.hook_load", "drillstring.hook_load"];

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        f64::NAN
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        f64::NAN
    } else {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// Stick-slip severity (max − min)/(2·mean) of the bit speed and the fraction of samples with
/// |speed| < [`STUCK_SPEED`].
pub fn stick_slip(speed: &[f64]) -> (f64, f64) {
    let (lo, hi) = speed.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let m = mean(speed);
    let severity = if m.abs() > 0.0 { (hi - lo) / (2.0 * m.abs()) } else { f64::NAN };
    let stuck = speed.iter().filter(|v| v.abs() < STUCK_SPEED).count() as f64 / speed.len().max(1) as f64;
    (severity, stuck)
}

/// Whirl at a probe from its mean whirl speed against the spin: below 10 % of the spin (or
/// without lateral motion) "none", same sign "forward", opposite sign "backward".
pub fn classify_whirl(whirl: f64, spin: f64, lateral_motion: bool) -> &'static str {
    if !lateral_motion || !whirl.is_finite() || whirl.abs() < 0.1 * spin.abs().max(1.0) {
        "none"
    } else if whirl * spin > 0.0 {
        "forward"
    } else {
        "backward"
    }
}

/// Probe indices found among the columns (`bha.probe[k].field`).
pub fn probes(results: &Results) -> Vec<usize> {
    let mut found: Vec<usize> = results
        .columns
        .iter()
        .filter_map(|c| c.strip_prefix("bha.probe[")?.split(']').next()?.parse().ok())
        .collect();
    found.sort_unstable();
    found.dedup();
    found
}

/// The indicators over the last `window` seconds.
pub fn summary(results: &Results, window: f64, extra: Map<String, Value>) -> Value {
    let t_end = results.rows.last().map_or(0.0, |r| r[0]);
    let first = results.rows.iter().position(|r| r[0] >= t_end - window).unwrap_or(0);
    let tail = |name: &[&'static str]| pick(results, name).map(|(n, s)| (n, s[first..].to_vec()));
    let mut out = Map::new();
    out.insert("window_s".into(), json!(t_end - results.rows.get(first).map_or(0.0, |r| r[0])));
    if let Some((name, speed)) = tail(&BIT_SPEED) {
        let (severity, stuck) = stick_slip(&speed);
        out.insert("bit_speed".into(), json!({ "signal": name, "mean": finite_or_null(mean(&speed)), "min": finite_or_null(speed.iter().cloned().fold(f64::INFINITY, f64::min)), "max": finite_or_null(speed.iter().cloned().fold(f64::NEG_INFINITY, f64::max)) }));
        out.insert("stick_slip".into(), json!({ "severity": finite_or_null(severity), "stuck_fraction": stuck, "stuck_below_rad_s": STUCK_SPEED }));
    }
    for (key, names) in [("wob", &WOB[..]), ("tob", &TOB[..]), ("rop", &ROP[..]), ("surface_torque", &SURFACE_TORQUE[..]), ("hook_load", &HOOK_LOAD[..])] {
        if let Some((name, x)) = tail(names) {
            out.insert(format!("mean_{key}"), finite_or_null(mean(&x)));
            out.insert(format!("{key}_signal"), json!(name));
        }
    }
    let spin_default = tail(&["bha.top_speed", "drillstring.bottom_speed"]).map(|(_, s)| mean(&s));
    let mut probe_list = Vec::new();
    let (mut peak_all, mut sq_all, mut n_all) = (0.0f64, 0.0, 0usize);
    for k in probes(results) {
        let col = |f: &str| results.series(&format!("bha.probe[{k}].{f}")).map(|s| s[first..].to_vec());
        let whirl = col("whirl_speed").map(|s| mean(&s)).unwrap_or(f64::NAN);
        let spin = col("spin_speed").map(|s| mean(&s)).or(spin_default).unwrap_or(f64::NAN);
        let force = col("contact_force").unwrap_or_default();
        let offset = col("radial_offset").unwrap_or_default();
        let (lo, hi) = offset.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        let moving = hi - lo > 1e-4 || force.iter().any(|f| *f > 0.0);
        let peak = force.iter().cloned().fold(0.0, f64::max);
        peak_all = peak_all.max(peak);
        sq_all += force.iter().map(|f| f * f).sum::<f64>();
        n_all += force.len();
        probe_list.push(json!({
            "probe": k,
            "whirl": classify_whirl(whirl, spin, moving),
            "mean_whirl_speed": finite_or_null(whirl),
            "mean_spin_speed": finite_or_null(spin),
            "peak_contact_force": peak,
            "rms_contact_force": finite_or_null(rms(&force)),
            "mean_radial_offset": finite_or_null(mean(&offset)),
        }));
    }
    if !probe_list.is_empty() {
        out.insert("probes".into(), Value::Array(probe_list));
        out.insert("peak_contact_force".into(), json!(peak_all));
        out.insert("rms_contact_force".into(), finite_or_null(if n_all > 0 { (sq_all / n_all as f64).sqrt() } else { f64::NAN }));
    }
    out.insert("columns".into(), Value::Object(results.columns.iter().zip(&results.units).map(|(c, u)| (c.clone(), json!(u))).collect()));
    out.extend(extra);
    Value::Object(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn severity_of_a_speed_touching_zero_is_one() {
        let speed: Vec<f64> = (0..1000).map(|i| 5.0 * (1.0 + (i as f64 * 4.0 * std::f64::consts::PI / 1000.0).sin())).collect();
        let (severity, stuck) = stick_slip(&speed);
        assert!((severity - 1.0).abs() < 1e-3, "{severity}");
        assert!(stuck > 0.0 && stuck < 0.1, "{stuck}");
        let (steady, none) = stick_slip(&[10.0; 50]);
        assert_eq!((steady, none), (0.0, 0.0));
    }

    #[test]
    fn whirl_direction_follows_the_sign_against_spin() {
        assert_eq!(classify_whirl(-20.0, 5.0, true), "backward");
        assert_eq!(classify_whirl(4.0, 5.0, true), "forward");
        assert_eq!(classify_whirl(0.01, 5.0, true), "none");
        assert_eq!(classify_whirl(-20.0, 5.0, false), "none");
    }
}
