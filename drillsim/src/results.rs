//! What `drillsim run` writes besides the plots: the results file (every recorded variable:
//! `results.csv`, exact round-trip decimals, or Parquet, `master::results_file`), its copy in
//! another unit system, and `summary.json` (the indicators of issue 6).

use std::path::Path;

use serde_json::{json, Map, Value};

use master::Results;

use crate::shown::Shown;

pub use crate::risk::{stick_slip, STUCK_SPEED};

/// The first of `candidates` (`role.variable`, the component found by its port role) that was
/// recorded: (the recorded column's name, its series in the rows kept).
pub fn pick(results: &Results, candidates: &[&str]) -> Option<(String, Vec<f64>)> {
    candidates.iter().find_map(|c| {
        let name = results.by_role(c);
        results.series(&name).map(|s| (name, s))
    })
}

/// As [`pick`], over the whole run ([`Results::full_series`]).
pub fn pick_full(results: &Results, candidates: &[&str]) -> Option<(String, Vec<f64>)> {
    candidates.iter().find_map(|c| {
        let name = results.by_role(c);
        results.full_series(&name).map(|s| (name, s))
    })
}

pub const BIT_SPEED: [&str; 3] = ["bitrock.bit_speed", "bha.bit_speed", "source.bit_speed"];
pub const WOB: [&str; 1] = ["bitrock.bit_force"];
pub const TOB: [&str; 1] = ["bitrock.bit_torque"];
pub const ROP: [&str; 1] = ["bitrock.rop"];
/// Mechanical specific energy at the bit [Pa].
pub const MSE: [&str; 1] = ["bitrock.mse"];
pub const SURFACE_TORQUE: [&str; 2] = ["topdrive.surface_torque", "drillstring.surface_torque"];
pub const HOOK_LOAD: [&str; 2] = ["topdrive.hook_load", "drillstring.hook_load"];
/// The surface (quill) speed, drawn beside the bit's.
pub const SURFACE_SPEED: [&str; 2] = ["topdrive.quill_speed", "drillstring.top_speed"];
/// The WOB the auto-driller's loop tracks (its set-point through its ramp).
pub const WOB_TARGET: [&str; 1] = ["topdrive.wob_target"];
/// Measured depth of the hole bottom [m], what the bit–rock unit has drilled to.
pub const HOLE_DEPTH: [&str; 1] = ["bitrock.hole_depth"];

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

/// The bit speed the spectrum is taken of, its sampling interval [s] and its first time [s]:
/// the whole run's record (decimated where a streamed run kept a history) over its last half,
/// or the summary's window where that is longer (a 5 s window resolves 0.2 Hz only; the
/// stick-slip cycle of a 3 km string is 0.1–0.3 Hz).
pub fn spectrum_input(results: &Results, window: f64) -> Option<(Vec<f64>, f64, f64)> {
    let time = results.full_series("time")?;
    let (_, speed) = pick_full(results, &BIT_SPEED)?;
    let (t0, t_end) = (*time.first()?, *time.last()?);
    let span = window.max(0.5 * (t_end - t0));
    let first = time.iter().position(|t| *t >= t_end - span)?;
    let interval = median_interval(&time[first..])?;
    Some((speed[first..].to_vec(), interval, time[first]))
}

/// The interval between records [s] (the median of the first ones; 1 ms when too few).
pub fn record_interval(results: &Results) -> f64 {
    let time: Vec<f64> = results.rows.iter().map(|r| r[0]).collect();
    median_interval(&time).unwrap_or(1e-3)
}

/// The median of the first hundred intervals of `time` (None: fewer than two distinct times).
fn median_interval(time: &[f64]) -> Option<f64> {
    let mut d: Vec<f64> = time
        .windows(2)
        .take(101)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    d.sort_by(f64::total_cmp);
    d.get(d.len() / 2).copied()
}

/// Whirl at a probe from its mean whirl speed over `window` seconds against the spin: "none"
/// while the centre does not go once around the hole (net whirl angle < 2π: lying or snaking
/// on the low side) or does not move laterally; otherwise "forward" when it whirls with the
/// spin, "backward" against it.
pub fn classify_whirl(whirl: f64, spin: f64, lateral_motion: bool, window: f64) -> &'static str {
    if !lateral_motion || !whirl.is_finite() || (whirl * window).abs() < 2.0 * std::f64::consts::PI
    {
        "none"
    } else if whirl * spin > 0.0 {
        "forward"
    } else {
        "backward"
    }
}

/// The indices k of the columns `<array>k].field` (`array` as "bha.probe[").
fn indices(results: &Results, array: &str) -> Vec<usize> {
    let prefix = results.by_role(array);
    let mut found: Vec<usize> = results
        .columns
        .iter()
        .filter_map(|c| c.strip_prefix(&prefix)?.split(']').next()?.parse().ok())
        .collect();
    found.sort_unstable();
    found.dedup();
    found
}

/// Probe indices found among the columns (`bha.probe[k].field`).
pub fn probes(results: &Results) -> Vec<usize> {
    indices(results, "bha.probe[")
}

/// The distance behind the bit a probe's description gives ("... (4 m behind the bit)").
pub fn probe_distance(results: &Results, k: usize) -> Option<f64> {
    let i = results.column(&results.by_role(&format!("bha.probe[{k}].x")))?;
    let d = results.descriptions.get(i)?;
    let before = d.split(" m behind the bit").next()?;
    before.rsplit('(').next()?.trim().parse().ok()
}

use crate::risk::{Stats, G};

/// Sensor indices found among the columns (`bha.sensor[k].field`).
pub fn sensors(results: &Results) -> Vec<usize> {
    indices(results, "bha.sensor[")
}

/// A sensor's name and distance from its description ("... of sensor mwd (12 m from the bit)").
pub fn sensor_label(results: &Results, k: usize) -> (Option<String>, Option<f64>) {
    let d = results
        .column(&results.by_role(&format!("bha.sensor[{k}].acceleration_axial")))
        .and_then(|i| results.descriptions.get(i));
    let Some(d) = d else {
        return (None, None);
    };
    let tail = d.rsplit(" of sensor ").next().unwrap_or("");
    let name = tail.split(" (").next().map(str::to_string);
    let distance = tail
        .split(" (")
        .nth(1)
        .and_then(|x| x.split(" m from the bit").next())
        .and_then(|x| x.trim().parse().ok());
    (name, distance)
}

/// Peak and RMS of a sensor's lateral acceleration (the magnitude of the radial and
/// tangential readings, gravity included as the gauge records it) and axial, in g, from
/// sample `first` on.
fn sensor_summary(results: &Results, k: usize, first: usize) -> Value {
    let col = |f: &str| {
        results
            .series(&results.by_role(&format!("bha.sensor[{k}].{f}")))
            .map(|s| s[first..].to_vec())
            .unwrap_or_default()
    };
    let (lat, tan, ax) = (
        col("acceleration_lateral"),
        col("acceleration_tangential"),
        col("acceleration_axial"),
    );
    let lateral: Vec<f64> = lat.iter().zip(&tan).map(|(x, y)| x.hypot(*y)).collect();
    let (lateral_g, axial_g) = (Stats::of(&lateral), Stats::of(&ax));
    let (name, distance) = sensor_label(results, k);
    json!({
        "lateral_shock": crate::risk::shock_reading(&lateral, record_interval(results)),
        "sensor": k,
        "name": name,
        "distance_from_bit": distance,
        "peak_lateral_g": lateral_g.peak() / G,
        "rms_lateral_g": finite_or_null(lateral_g.rms() / G),
        "peak_axial_g": axial_g.peak() / G,
        "rms_axial_g": finite_or_null(axial_g.rms() / G),
        "mean_speed": finite_or_null(mean(&col("speed"))),
        "mean_whirl_speed": finite_or_null(mean(&col("whirl_speed"))),
        "peak_bending_moment": Stats::of(&col("bending_moment")).peak(),
    })
}

/// How much a recorded series zig-zags from one record to the next: the mean of the products
/// of successive differences where they change sign, −Δx_n Δx_{n+1} > 0, over the series' mean
/// square magnitude. 0 for a series that does not reverse at every record; 4 for one that
/// alternates between 0 and twice its mean. Measured on the default scenario's WOB: ≤ 1e-5
/// wherever the coupling holds (every master type inside docs/PORTS.md §6.4), 0.08–13 where a
/// step too large for the master type makes the bit bounce.
pub fn step_alternation(x: &[f64]) -> f64 {
    let scale = mean(&x.iter().map(|v| v.abs()).collect::<Vec<_>>());
    if x.len() < 3 || scale <= 0.0 || !scale.is_finite() {
        return 0.0;
    }
    let reversals: f64 = x
        .windows(3)
        .map(|w| (-(w[1] - w[0]) * (w[2] - w[1])).max(0.0))
        .sum();
    reversals / (x.len() - 2) as f64 / (scale * scale)
}

/// Above this `step_alternation` of the WOB the summary warns that the coupling does not hold.
pub const ALTERNATION_WARNING: f64 = 1e-2;

/// What the run was asked to do, so that the summary can say when the well did not do it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Intent {
    /// The auto-driller's WOB set-point [N] when it holds WOB (hoist mode 1), else `None`.
    pub wob_setpoint: Option<f64>,
}

/// The auto-driller has reached its set-point when the window's mean WOB is within this
/// fraction below it.
pub const WOB_TOLERANCE: f64 = 0.2;
/// Above this stuck fraction the bit is stuck more than it turns: the severity's mean speed is
/// then near 0 and its ratio no measure.
pub const MOSTLY_STUCK: f64 = 0.5;

/// Warnings about the drilling itself: a set-point the well did not reach, a bit that never
/// touched bottom, a string that hangs up (the block moves off bottom, the bit does not), each
/// with what usually causes it.
/// `first`: the first row of the window the summary reads.
fn drilling_warnings(
    results: &Results,
    first: usize,
    summary: &Map<String, Value>,
    intent: &Intent,
) -> Vec<String> {
    let mut warnings = Vec::new();
    let window = summary
        .get("window_s")
        .and_then(Value::as_f64)
        .unwrap_or(0.0);
    let whole_wob = pick_full(results, &WOB).map(|(_, w)| w);
    let touched = whole_wob.as_ref().map(|w| w.iter().any(|f| *f > 0.0));
    if touched == Some(false) {
        warnings.push(format!(
            "the bit never touched bottom in {:.1} s: it started off bottom by more than the block \
             travelled ([bit_rock] initial_gap, the hoist's block velocity or WOB set-point), or the \
             string hangs on the wall before the bit reaches bottom",
            results.simulated
        ));
    }
    if let (Some(setpoint), Some(mean_wob)) = (
        intent.wob_setpoint,
        summary.get("mean_wob").and_then(Value::as_f64),
    ) {
        if setpoint > 0.0 && touched != Some(false) && mean_wob < (1.0 - WOB_TOLERANCE) * setpoint {
            warnings.push(format!(
                "the auto-driller asks {:.1} kN of WOB but the bit gets {:.1} kN over the last {window:.1} s \
                 (more than {:.0} % short): the string's weight hangs on the wall (axial wall friction; \
                 with [string.friction] mode = \"separate\" rotation does not relieve it, \"combined\" \
                 does), or the run ends before the block has slacked off (a longer --stop)",
                1e-3 * setpoint,
                1e-3 * mean_wob,
                100.0 * WOB_TOLERANCE
            ));
        }
    }
    // Off bottom the bit follows the block but for the string's stretch: a block that travels
    // while the bit stays put is a string held by the wall.
    let travel =
        |name: &[&str]| pick(results, name).and_then(|(_, x)| Some(x.last()? - x.get(first)?));
    if let (Some(block), Some(bit)) = (
        travel(&["topdrive.block_position"]),
        travel(&[
            "bitrock.bit_position",
            "bha.bit_position",
            "drillstring.bottom_position",
        ]),
    ) {
        let off_bottom =
            summary.get("mean_wob").and_then(Value::as_f64) == Some(0.0) || touched == Some(false);
        if off_bottom && block.abs() > 0.5 && bit.abs() < 0.1 * block.abs() {
            warnings.push(format!(
                "the string hangs up: over the last {window:.1} s the block moved {block:.2} m and the \
                 bit {bit:.3} m (wall friction holds the string: a lower friction factor, rotation with \
                 mode = \"combined\", or less dogleg)"
            ));
        }
    }
    let stuck = summary
        .get("stick_slip")
        .and_then(|s| s["stuck_fraction"].as_f64())
        .unwrap_or(0.0);
    if stuck >= MOSTLY_STUCK {
        warnings.push(format!(
            "the bit is stuck {:.0} % of the last {window:.1} s: stick-slip severity (max − min)/(2 mean) \
             is no measure when the mean speed is near 0; read the stuck fraction (more rotary speed, \
             less WOB, or a mitigating top-drive mode)",
            100.0 * stuck
        ));
    }
    warnings
}

/// The indicators over the last `window` seconds. `bit_length`: probes closer to the bit than
/// this spin with the bit, the others with the string above the motor.
pub fn summary(
    results: &Results,
    window: f64,
    bit_length: f64,
    intent: &Intent,
    extra: Map<String, Value>,
) -> Value {
    let t_end = results.rows.last().map_or(0.0, |r| r[0]);
    let first = results
        .rows
        .iter()
        .position(|r| r[0] >= t_end - window)
        .unwrap_or(0);
    let tail = |name: &[&str]| pick(results, name).map(|(n, s)| (n, s[first..].to_vec()));
    let mut out = Map::new();
    out.insert(
        "window_s".into(),
        json!(t_end - results.rows.get(first).map_or(0.0, |r| r[0])),
    );
    if let Some((name, speed)) = tail(&BIT_SPEED) {
        let (severity, stuck) = stick_slip(&speed);
        out.insert("bit_speed".into(), json!({ "signal": name, "mean": finite_or_null(mean(&speed)), "min": finite_or_null(speed.iter().cloned().fold(f64::INFINITY, f64::min)), "max": finite_or_null(speed.iter().cloned().fold(f64::NEG_INFINITY, f64::max)) }));
        out.insert("stick_slip".into(), json!({ "severity": finite_or_null(severity), "stuck_fraction": stuck, "stuck_below_rad_s": STUCK_SPEED }));
        let mut risk = crate::risk::stick_slip_reading(&speed);
        if let Some((speed, interval, from)) = spectrum_input(results, window) {
            let spectrum = crate::risk::spectrum(&speed, interval);
            risk["dominant_frequency_hz"] = json!(crate::risk::dominant_frequency(&spectrum));
            risk["spectrum_from_s"] = json!(from);
        }
        out.insert("stick_slip_risk".into(), risk);
    }
    for (key, names) in [
        ("wob", &WOB[..]),
        ("tob", &TOB[..]),
        ("rop", &ROP[..]),
        ("mse", &MSE[..]),
        ("surface_torque", &SURFACE_TORQUE[..]),
        ("hook_load", &HOOK_LOAD[..]),
    ] {
        if let Some((name, x)) = tail(names) {
            out.insert(format!("mean_{key}"), finite_or_null(mean(&x)));
            out.insert(format!("{key}_signal"), json!(name));
        }
    }
    if let Some((name, wob)) = tail(&WOB) {
        let alternation = step_alternation(&wob);
        out.insert("coupling".into(), json!({ "signal": name, "step_alternation": finite_or_null(alternation), "holds": alternation <= ALTERNATION_WARNING }));
    }
    let spin_default = tail(&["bha.top_speed", "drillstring.bottom_speed"]).map(|(_, s)| mean(&s));
    let mut probe_list = Vec::new();
    let (mut peak_all, mut sq_all, mut n_all) = (0.0f64, 0.0, 0usize);
    for k in probes(results) {
        let col = |f: &str| {
            results
                .series(&results.by_role(&format!("bha.probe[{k}].{f}")))
                .map(|s| s[first..].to_vec())
        };
        let whirl = col("whirl_speed").map(|s| mean(&s)).unwrap_or(f64::NAN);
        let distance = probe_distance(results, k);
        let at_bit = distance.is_some_and(|d| d < bit_length);
        let bit_spin = if at_bit {
            tail(&BIT_SPEED).map(|(_, s)| mean(&s))
        } else {
            None
        };
        let spin = col("spin_speed")
            .map(|s| mean(&s))
            .or(bit_spin)
            .or(spin_default)
            .unwrap_or(f64::NAN);
        let force = col("contact_force").unwrap_or_default();
        let offset = col("radial_offset").unwrap_or_default();
        let (lo, hi) = offset
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        let moving = hi - lo > 1e-4 || force.iter().any(|f| *f > 0.0);
        let peak = force.iter().cloned().fold(0.0, f64::max);
        // Lateral shocks: separate strikes of the wall (no contact → contact between records).
        let impacts = force
            .windows(2)
            .filter(|w| w[0] <= 0.0 && w[1] > 0.0)
            .count();
        let touching = force.iter().filter(|f| **f > 0.0).count();
        peak_all = peak_all.max(peak);
        sq_all += force.iter().map(|f| f * f).sum::<f64>();
        n_all += force.len();
        probe_list.push(json!({
            "probe": k,
            "distance_behind_bit": distance,
            "whirl": classify_whirl(whirl, spin, moving, t_end - results.rows.get(first).map_or(0.0, |r| r[0])),
            "mean_whirl_speed": finite_or_null(whirl),
            "mean_spin_speed": finite_or_null(spin),
            "peak_contact_force": peak,
            "rms_contact_force": finite_or_null(rms(&force)),
            "wall_impacts": impacts,
            "contact_fraction": finite_or_null(touching as f64 / force.len() as f64),
            "mean_radial_offset": finite_or_null(mean(&offset)),
        }));
    }
    if !probe_list.is_empty() {
        out.insert("probes".into(), Value::Array(probe_list));
        out.insert("peak_contact_force".into(), json!(peak_all));
        out.insert(
            "rms_contact_force".into(),
            finite_or_null(if n_all > 0 {
                (sq_all / n_all as f64).sqrt()
            } else {
                f64::NAN
            }),
        );
    }
    let window_s = t_end - results.rows.get(first).map_or(0.0, |r| r[0]);
    let sensor_list: Vec<Value> = sensors(results)
        .into_iter()
        .map(|k| sensor_summary(results, k, first))
        .collect();
    if !sensor_list.is_empty() {
        out.insert("sensors".into(), Value::Array(sensor_list));
    }
    if let Some(d) = results.series(&results.by_role("bha.fatigue_damage_max")) {
        let (start, end) = (d[first], d.last().copied().unwrap_or(0.0));
        let joint = results
            .series(&results.by_role("bha.fatigue_worst_joint"))
            .and_then(|j| j.last().copied());
        out.insert(
            "fatigue".into(),
            json!({
                // No joint is "worst" while none has any damage.
                "worst_joint": joint.filter(|_| end > 0.0).map(|j| j.round() as i64),
                "damage": finite_or_null(end),
                "damage_per_hour": finite_or_null(if window_s > 0.0 { (end - start) / window_s * 3600.0 } else { f64::NAN }),
                "damage_per_hour_whole_run": finite_or_null(if t_end > 0.0 { end / t_end * 3600.0 } else { f64::NAN }),
            }),
        );
    }
    out.insert(
        "columns".into(),
        Value::Object(
            results
                .columns
                .iter()
                .zip(&results.units)
                .map(|(c, u)| (c.clone(), json!(u)))
                .collect(),
        ),
    );
    let warnings = drilling_warnings(results, first, &out, intent);
    out.insert("warnings".into(), json!(warnings));
    out.extend(extra);
    Value::Object(out)
}

/// A recorded column's unit `unit` in the unit system `system`: the unit's name there and the
/// factor from the recorded value to it (None: a unit the system keeps, or one not known).
pub fn in_system(unit: &str, system: quantity::System) -> Option<(&'static str, f64)> {
    let (own, shown) = (quantity::unit(unit)?, system.unit_for(unit)?);
    Some((shown.name, own.factor / shown.factor))
}

/// The results file `from` (SI) in the unit system `system`, written to `to` (CSV or Parquet,
/// by its name): each column in the system's unit of its SI unit, the header saying which
/// (`bitrock.bit_speed [rpm]`), a Parquet column at the precision of its SI unit
/// (`master::results_file::Precision`).
pub fn export(from: &Path, to: &Path, system: quantity::System) -> Result<(), String> {
    use master::results_file::{csv_column, Precision, Reader, Writer};
    let reader = Reader::open(from)?;
    let mut factors = Vec::new();
    let mut headers = Vec::new();
    let mut precision = Vec::new();
    for h in reader.headers() {
        let (name, unit) = csv_column(h);
        precision.push(Precision::of_unit(unit.unwrap_or("")));
        match unit.and_then(|u| in_system(u, system)) {
            Some((shown, factor)) => {
                factors.push(factor);
                headers.push(format!("{name} [{shown}]"));
            }
            None => {
                factors.push(1.0);
                headers.push(h.clone());
            }
        }
    }
    let mut writer = Writer::create(to, &headers, &precision)?;
    let all: Vec<usize> = (0..headers.len()).collect();
    let mut row = Vec::with_capacity(factors.len());
    let mut failed = None;
    reader.for_each(&all, |r| {
        if failed.is_none() {
            row.clear();
            row.extend(r.iter().zip(&factors).map(|(v, f)| v * f));
            failed = writer.write(&row).err();
        }
    })?;
    match failed {
        Some(e) => Err(e.into()),
        None => Ok(writer.finish()?),
    }
}

/// The records `rows` of `columns` in `units` written into `dir` as `results.parquet` and as
/// `kept.csv`, which holds each value as the Parquet file keeps it: what a reader makes of the
/// two must be the same to the bit.
#[cfg(test)]
pub(crate) fn in_both_formats(
    dir: &Path,
    columns: &[String],
    units: &[String],
    rows: &[Vec<f64>],
) -> (std::path::PathBuf, std::path::PathBuf) {
    use master::results_file::{Precision, Writer};
    let (parquet, csv) = (dir.join("results.parquet"), dir.join("kept.csv"));
    let precision: Vec<Precision> = units.iter().map(|u| Precision::of_unit(u)).collect();
    let mut p = Writer::for_columns(&parquet, columns, units).expect("parquet");
    let mut c = Writer::for_columns(&csv, columns, units).expect("csv");
    for row in rows {
        p.write(row).expect("written");
        let kept: Vec<f64> = row
            .iter()
            .zip(&precision)
            .map(|(x, p)| p.kept(*x))
            .collect();
        c.write(&kept).expect("written");
    }
    p.finish().expect("finished");
    c.finish().expect("finished");
    (csv, parquet)
}

/// The indicators of `summary.json` as a few lines for the terminal: what the engineer reads
/// first after a run.
pub fn digest(summary: &Value, shown: Shown) -> String {
    let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let mut out = format!("over the last {} s:\n", num(&summary["window_s"]));
    let told = summary["coupling"]["unit_warnings"]
        .as_array()
        .filter(|w| !w.is_empty());
    if let Some(told) = told {
        for w in told {
            out += &format!(
                "  WARNING: the coupling does not hold, {} says: {}\n",
                w["unit"].as_str().unwrap_or("a unit"),
                w["message"].as_str().unwrap_or(""),
            );
        }
    } else if summary["coupling"]["holds"] == json!(false) {
        out += &format!(
            "  WARNING: {} reverses from one record to the next (step alternation {:.3}): the bit bounces \
             on the coupling, not on the rock. The communication step is too large for this master type \
             (docs/PORTS.md §6.4); these results are not the model's.\n",
            summary["coupling"]["signal"].as_str().unwrap_or("WOB"),
            num(&summary["coupling"]["step_alternation"]),
        );
    }
    for w in summary["warnings"].as_array().into_iter().flatten() {
        out += &format!("  WARNING: {}\n", w.as_str().unwrap_or("?"));
    }
    if summary["bit_speed"].is_object() {
        let speed = &summary["bit_speed"];
        out += &format!(
            "  bit speed {} ({}), stick-slip severity {:.3}, stuck {:.0} % of the time\n",
            shown.q(num(&speed["mean"]), "rad/s", 2),
            shown.range(num(&speed["min"]), num(&speed["max"]), "rad/s", 2),
            num(&summary["stick_slip"]["severity"]),
            100.0 * num(&summary["stick_slip"]["stuck_fraction"]),
        );
    }
    if summary["stick_slip_risk"].is_object() {
        let r = &summary["stick_slip_risk"];
        let frequency = match r["dominant_frequency_hz"].as_f64() {
            Some(f) => format!(
                ", strongest at {f:.3} Hz ({:.1} s period; from {:.1} s on)",
                1.0 / f,
                num(&r["spectrum_from_s"])
            ),
            None => String::new(),
        };
        out += &format!(
            "  stick-slip risk level {} of 3: bit speed {:.0} rpm peak to peak, {:.0} % of its mean{frequency}\n",
            r["level"].as_u64().unwrap_or(0),
            num(&r["peak_to_peak_rpm"]),
            100.0 * num(&r["peak_to_peak_over_mean"]),
        );
    }
    let means: Vec<String> = [
        ("WOB", "mean_wob", "N"),
        ("TOB", "mean_tob", "N.m"),
        ("ROP", "mean_rop", "m/s"),
        ("surface torque", "mean_surface_torque", "N.m"),
        ("hook load", "mean_hook_load", "N"),
    ]
    .into_iter()
    .filter_map(|(label, key, si)| {
        let v = summary.get(key)?.as_f64()?;
        Some(format!("{label} {}", shown.q(v, si, 1)))
    })
    .collect();
    if !means.is_empty() {
        out += &format!("  {}\n", means.join(", "));
    }
    for p in summary["probes"].as_array().into_iter().flatten() {
        let distance = num(&p["distance_behind_bit"]);
        let at = if distance == 0.0 {
            "at the bit".to_string()
        } else {
            format!("{} behind the bit", shown.q(distance, "m", 1))
        };
        out += &format!(
            "  {at}: whirl {}, {} wall impacts, in contact {:.0} % of the time, contact force peak {}, RMS {}\n",
            p["whirl"].as_str().unwrap_or("?"),
            p["wall_impacts"].as_u64().unwrap_or(0),
            100.0 * num(&p["contact_fraction"]),
            shown.q(num(&p["peak_contact_force"]), "N", 1),
            shown.q(num(&p["rms_contact_force"]), "N", 1),
        );
    }
    for p in summary["sensors"].as_array().into_iter().flatten() {
        out += &format!(
            "  sensor {} ({} from the bit): lateral acceleration peak {:.2} g, RMS {:.2} g; axial peak {:.2} g\n",
            p["name"].as_str().unwrap_or("?"),
            shown.q(num(&p["distance_from_bit"]), "m", 1),
            num(&p["peak_lateral_g"]),
            num(&p["rms_lateral_g"]),
            num(&p["peak_axial_g"]),
        );
        let shock = &p["lateral_shock"];
        if shock.is_object() {
            let rates: Vec<String> = shock["thresholds_g"]
                .as_array()
                .into_iter()
                .flatten()
                .zip(shock["shocks_per_second"].as_array().into_iter().flatten())
                .map(|(t, r)| format!("{:.2}/s above {} g", num(r), num(t)))
                .collect();
            out += &format!(
                "    lateral shock risk level {} of 3: {} (sampled at {:.0} Hz)\n",
                shock["level"].as_u64().unwrap_or(0),
                rates.join(", "),
                num(&shock["sample_rate_hz"]),
            );
        }
    }
    if summary["fatigue"].is_object() {
        let f = &summary["fatigue"];
        out += &match f["worst_joint"].as_i64() {
            Some(j) => format!(
                "  fatigue: worst joint {j}, Miner damage {:.3e} ({:.3e} per hour over the window)\n",
                num(&f["damage"]),
                num(&f["damage_per_hour"]),
            ),
            None => "  fatigue: no joint above the S-N curve's endurance limit (no damage)\n".into(),
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digest_reads_the_indicators_in_engineering_units() {
        let summary = json!({
            "window_s": 5.0,
            "bit_speed": {"mean": 18.89, "min": 18.5, "max": 19.2},
            "stick_slip": {"severity": 0.04, "stuck_fraction": 0.0},
            "mean_wob": 103.2e3, "mean_rop": 21.1 / 3600.0,
            "probes": [{"distance_behind_bit": 4.0, "whirl": "none", "wall_impacts": 25,
                        "contact_fraction": 0.017, "peak_contact_force": 32.25e3,
                        "rms_contact_force": 1.02e3}],
        });
        let text = digest(&summary, Shown::default());
        assert!(
            text.contains("bit speed 18.89 rad/s (18.50–19.20 rad/s), stick-slip severity 0.040"),
            "{text}"
        );
        assert!(text.contains("WOB 103.2 kN, ROP 21.1 m/h"), "{text}");
        assert!(text.contains("4.0 m behind the bit: whirl none, 25 wall impacts, in contact 2 % of the time, contact force peak 32.2 kN"), "{text}");
        // The same indicators in oilfield units: 18.89 rad/s = 180.39 rpm, 103.2 kN = 23.2 klbf.
        let text = digest(&summary, Shown(quantity::System::Field));
        assert!(
            text.contains("bit speed 180.39 rpm (176.66–183.35 rpm)"),
            "{text}"
        );
        assert!(text.contains("WOB 23.2 klbf, ROP 69.2 ft/h"), "{text}");
        assert!(text.contains("13.1 ft behind the bit"), "{text}");
    }

    #[test]
    fn step_alternation_tells_a_bouncing_coupling_from_a_vibrating_bit() {
        // 100 kN with a 30 % swing at 3 Hz, recorded every ms: smooth, however large the swing.
        let smooth: Vec<f64> = (0..5000)
            .map(|n| 1e5 * (1.0 + 0.3 * (2.0 * std::f64::consts::PI * 3.0 * n as f64 * 1e-3).sin()))
            .collect();
        assert!(
            step_alternation(&smooth) < 1e-5,
            "{}",
            step_alternation(&smooth)
        );
        // 0 and twice the mean, every other record: (2m)² / m² = 4.
        let bouncing: Vec<f64> = (0..5000)
            .map(|n| if n % 2 == 0 { 0.0 } else { 2e5 })
            .collect();
        assert!((step_alternation(&bouncing) - 4.0).abs() < 1e-9);
        // half the records bouncing still warns; a constant or empty series does not.
        let half: Vec<f64> = smooth
            .iter()
            .zip(&bouncing)
            .enumerate()
            .map(|(n, (s, b))| if n < 2500 { *s } else { *b })
            .collect();
        assert!(step_alternation(&half) > ALTERNATION_WARNING);
        assert_eq!(step_alternation(&[5.0; 10]), 0.0);
        assert_eq!(step_alternation(&[]), 0.0);
        let warned = digest(
            &json!({"window_s": 5.0, "coupling": {"signal": "bitrock.bit_force", "step_alternation": 2.46, "holds": false}}),
            Shown::default(),
        );
        assert!(
            warned.contains("WARNING: bitrock.bit_force reverses") && warned.contains("§6.4"),
            "{warned}"
        );
        let fine = digest(
            &json!({"window_s": 5.0, "coupling": {"signal": "bitrock.bit_force", "step_alternation": 1e-6, "holds": true}}),
            Shown::default(),
        );
        assert!(!fine.contains("WARNING"), "{fine}");
        // a unit's own warning is what the terminal shows, in place of the alternation's
        let told = digest(
            &json!({"window_s": 5.0, "coupling": {"signal": "bitrock.bit_force", "step_alternation": 1e-6, "holds": false,
                "unit_warnings": [{"unit": "bha", "message": "the bit's motion strayed"}]}}),
            Shown::default(),
        );
        assert!(
            told.contains(
                "WARNING: the coupling does not hold, bha says: the bit's motion strayed"
            ) && !told.contains("reverses"),
            "{told}"
        );
    }

    /// 10 s at 10 ms of a bit whose speed and WOB are given per sample.
    fn run(speed: impl Fn(usize) -> f64, wob: impl Fn(usize) -> f64) -> Results {
        Results {
            columns: ["time", "bitrock.bit_speed", "bitrock.bit_force"]
                .map(String::from)
                .into(),
            rows: (0..=1000)
                .map(|k| vec![0.01 * k as f64, speed(k), wob(k)])
                .collect(),
            simulated: 10.0,
            ..Default::default()
        }
    }

    fn warnings(r: &Results, setpoint: Option<f64>) -> Vec<String> {
        let intent = Intent {
            wob_setpoint: setpoint,
        };
        let s = summary(r, 5.0, 0.0, &intent, Map::new());
        serde_json::from_value(s["warnings"].clone()).unwrap()
    }

    #[test]
    fn a_run_that_does_not_drill_says_why() {
        // Drilling at the set-point: nothing to say.
        let drilling = run(|_| 6.0, |_| 98e3);
        assert!(warnings(&drilling, Some(100e3)).is_empty());
        // 25 % short of it: named with both figures.
        let short = warnings(&run(|_| 6.0, |_| 75e3), Some(100e3));
        assert!(
            short.len() == 1 && short[0].contains("asks 100.0 kN of WOB but the bit gets 75.0 kN"),
            "{short:?}"
        );
        // A set-point of another mode (none given) is not checked.
        assert!(warnings(&run(|_| 6.0, |_| 75e3), None).is_empty());
        // Never on bottom: said once, not as a WOB shortfall too.
        let off = warnings(&run(|_| 6.0, |_| 0.0), Some(100e3));
        assert!(
            off.len() == 1 && off[0].starts_with("the bit never touched bottom in 10.0 s"),
            "{off:?}"
        );
        // Off bottom, the block lowered 2 m and the bit not moved: the string hangs up.
        let hung = Results {
            columns: [
                "time",
                "bitrock.bit_force",
                "topdrive.block_position",
                "bitrock.bit_position",
            ]
            .map(String::from)
            .into(),
            rows: (0..=1000)
                .map(|k| vec![0.01 * k as f64, 0.0, 2e-3 * k as f64, 0.0])
                .collect(),
            simulated: 10.0,
            ..Default::default()
        };
        let said = warnings(&hung, None);
        assert!(
            said.len() == 2
                && said[1].starts_with("the string hangs up: over the last 5.0 s the block moved 1.00 m and the bit 0.000 m"),
            "{said:?}"
        );
        // Stuck 90 % of the time: the stuck fraction is the measure, not the severity.
        let stuck = warnings(
            &run(|k| if k % 10 == 0 { 8.0 } else { 0.0 }, |_| 99e3),
            Some(100e3),
        );
        assert!(
            stuck.len() == 1 && stuck[0].starts_with("the bit is stuck 90 % of the last 5.0 s"),
            "{stuck:?}"
        );
    }

    #[test]
    fn severity_of_a_speed_touching_zero_is_one() {
        let speed: Vec<f64> = (0..1000)
            .map(|i| 5.0 * (1.0 + (i as f64 * 4.0 * std::f64::consts::PI / 1000.0).sin()))
            .collect();
        let (severity, stuck) = stick_slip(&speed);
        assert!((severity - 1.0).abs() < 1e-3, "{severity}");
        assert!(stuck > 0.0 && stuck < 0.1, "{stuck}");
        let (steady, none) = stick_slip(&[10.0; 50]);
        assert_eq!((steady, none), (0.0, 0.0));
    }

    #[test]
    fn whirl_direction_follows_the_sign_against_spin() {
        assert_eq!(classify_whirl(-20.0, 5.0, true, 2.0), "backward");
        assert_eq!(classify_whirl(4.0, 5.0, true, 2.0), "forward");
        assert_eq!(
            classify_whirl(1.0, 5.0, true, 2.0),
            "none",
            "less than one turn in the window"
        );
        assert_eq!(classify_whirl(-20.0, 5.0, false, 2.0), "none");
    }
}
