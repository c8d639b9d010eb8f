//! PNG plots of a run (plotters, bitmap backend). Text uses DejaVu Sans compiled in from the
//! `dejavu` crate (Bitstream Vera licence) through plotters' `ab_glyph` feature, so plots have
//! labels on a machine without any fonts or fontconfig. Each plot is drawn only when the units
//! that ran provide its signals.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;

use master::Results;

use crate::results::{
    pick_full, probe_distance, probes, sensors, BIT_SPEED, HOOK_LOAD, ROP, SURFACE_TORQUE, TOB, WOB,
};
use crate::shown::Shown;

/// The probe and sensor fields the plots draw.
const PROBE_FIELDS: [&str; 4] = ["x", "y", "contact_force", "whirl_speed"];
const SENSOR_FIELDS: [&str; 4] = [
    "acceleration_lateral",
    "acceleration_tangential",
    "acceleration_axial",
    "speed",
];

/// The columns [`draw`] reads (`role.variable`, `*` any probe): what a streamed run keeps of
/// the whole run for its plots.
pub fn columns() -> Vec<String> {
    [
        &BIT_SPEED[..],
        &HOOK_LOAD[..],
        &SURFACE_TORQUE[..],
        &WOB[..],
        &TOB[..],
        &ROP[..],
    ]
    .concat()
    .iter()
    .map(|c| c.to_string())
    .chain(PROBE_FIELDS.iter().map(|f| format!("bha.probe[*].{f}")))
    .chain(SENSOR_FIELDS.iter().map(|f| format!("bha.sensor[*].{f}")))
    .collect()
}

pub(crate) const FONT: &str = "sans-serif";
static REGISTER: Once = Once::new();

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        if plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_err()
        {
            eprintln!("drillsim: the bundled DejaVu Sans font was refused; plots have no text");
        }
    });
}

pub(crate) const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn err(path: &Path) -> impl Fn(String) -> String + '_ {
    move |e| format!("cannot draw {}: {e}", path.display())
}

fn range(ys: &[f64]) -> (f64, f64) {
    let lo = ys
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = ys
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(0.02 * hi.abs().max(lo.abs())).max(1e-12);
    (lo - pad, hi + pad)
}

/// A panel: its label and its labelled curves.
type Panel = (String, Vec<(String, Vec<f64>)>);

/// Stacked panels sharing the time axis; each panel may hold several labelled curves.
fn panels(path: &Path, title: &str, time: &[f64], panels: &[Panel]) -> Result<(), String> {
    let e = err(path);
    // A curve from another record (the indicators' window against the whole run's time) would
    // be drawn squeezed against the wrong times: refuse it.
    for (label, curves) in panels {
        for (name, values) in curves {
            if values.len() != time.len() {
                return Err(e(format!(
                    "{label}: {name} has {} points against {} times",
                    values.len(),
                    time.len()
                )));
            }
        }
    }
    let root = BitMapBackend::new(path, (1100, 260 * panels.len() as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(1.0).max(1e-9),
    );
    for (area, (label, curves)) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
        let all: Vec<f64> = curves.iter().flat_map(|c| c.1.iter().copied()).collect();
        let (lo, hi) = range(&all);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .caption(
                if title.is_empty() {
                    label.clone()
                } else {
                    format!("{title}: {label}")
                },
                (FONT, 18),
            )
            .x_label_area_size(28)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .label_style((FONT, 13))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for (k, (name, ys)) in curves.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    time.iter().copied().zip(ys.iter().copied()),
                    color,
                ))
                .map_err(|x| e(x.to_string()))?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
        }
        if curves.len() > 1 {
            chart
                .configure_series_labels()
                .label_font((FONT, 13))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|x| e(x.to_string()))?;
        }
    }
    root.present().map_err(|x| e(x.to_string()))
}

fn probe_label(results: &Results, k: usize, shown: Shown) -> String {
    match probe_distance(results, k) {
        Some(0.0) => "at the bit".into(),
        Some(d) => format!("{} behind the bit", shown.q(d, "m", 1)),
        None => format!("probe {k}"),
    }
}

/// Lateral orbits (x, y of the body centre against the hole axis) of the probes.
fn orbits(path: &Path, results: &Results, probe_ids: &[usize]) -> Result<bool, String> {
    let e = err(path);
    let mut curves = Vec::new();
    for &k in probe_ids {
        if let (Some(x), Some(y)) = (
            results.full_series(&results.by_role(&format!("bha.probe[{k}].x"))),
            results.full_series(&results.by_role(&format!("bha.probe[{k}].y"))),
        ) {
            curves.push((k, x, y));
        }
    }
    if curves.is_empty() {
        return Ok(false);
    }
    let n = curves.len() as u32;
    let root = BitMapBackend::new(path, (420 * n, 460)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    for (area, (k, x, y)) in root.split_evenly((1, curves.len())).iter().zip(&curves) {
        let r = x
            .iter()
            .chain(y.iter())
            .fold(1e-6f64, |m, v| m.max(v.abs()))
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .caption(
                // The orbit is drawn in metres whatever the unit system (issue 25 redraws it).
                format!("orbit [m], {}", probe_label(results, *k, Shown::default())),
                (FONT, 17),
            )
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .label_style((FONT, 12))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(LineSeries::new(
                x.iter().copied().zip(y.iter().copied()),
                COLORS[0],
            ))
            .map_err(|x| e(x.to_string()))?;
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(true)
}

/// Draw what the run provides into `dir`; returns the files written.
pub fn draw(results: &Results, dir: &Path, shown: Shown) -> Result<Vec<PathBuf>, String> {
    register_font();
    let time = results.full_series("time").unwrap_or_default();
    let mut written = Vec::new();
    if time.len() < 2 {
        return Ok(written);
    }
    let mut main = Vec::new();
    for (label, names, si) in [
        ("bit speed", &BIT_SPEED[..], "rad/s"),
        ("surface torque", &SURFACE_TORQUE[..], "N.m"),
        ("WOB", &WOB[..], "N"),
        ("torque on bit", &TOB[..], "N.m"),
        ("ROP", &ROP[..], "m/s"),
        ("hook load", &HOOK_LOAD[..], "N"),
    ] {
        if let Some((name, s)) = pick_full(results, names) {
            let (unit, scale) = shown.axis(si);
            main.push((
                format!("{label} [{unit}]"),
                vec![(name.to_string(), s.iter().map(|v| v * scale).collect())],
            ));
        }
    }
    if !main.is_empty() {
        let path = dir.join("time_series.png");
        panels(&path, "drilling", &time, &main)?;
        written.push(path);
    }
    let ids = probes(results);
    let path = dir.join("orbits.png");
    if orbits(&path, results, &ids)? {
        written.push(path);
    }
    for (file, field, label, si) in [
        ("contact_force.png", "contact_force", "contact force", "N"),
        ("whirl_speed.png", "whirl_speed", "whirl speed", "rad/s"),
    ] {
        let (unit, scale) = shown.axis(si);
        let label = format!("{label} [{unit}]");
        let curves: Vec<(String, Vec<f64>)> = ids
            .iter()
            .filter_map(|k| {
                results
                    .full_series(&results.by_role(&format!("bha.probe[{k}].{field}")))
                    .map(|s| {
                        (
                            probe_label(results, *k, shown),
                            s.iter().map(|v| v * scale).collect(),
                        )
                    })
            })
            .collect();
        if !curves.is_empty() {
            let path = dir.join(file);
            panels(&path, "BHA", &time, &[(label, curves)])?;
            written.push(path);
        }
    }
    // What each downhole gauge records: lateral (|radial, tangential|) and axial acceleration
    // in g, and the collar's speed.
    const G: f64 = 9.80665;
    for k in sensors(results) {
        let col = |f: &str| results.full_series(&results.by_role(&format!("bha.sensor[{k}].{f}")));
        let (Some(lat), Some(tan), Some(ax), Some(speed)) = (
            col("acceleration_lateral"),
            col("acceleration_tangential"),
            col("acceleration_axial"),
            col("speed"),
        ) else {
            continue;
        };
        let lateral = lat.iter().zip(&tan).map(|(x, y)| x.hypot(*y) / G).collect();
        let path = dir.join(if k == 0 {
            "sensor_acceleration.png".to_string()
        } else {
            format!("sensor{k}_acceleration.png")
        });
        let (name, distance) = crate::results::sensor_label(results, k);
        let title = format!(
            "sensor {} ({} from the bit)",
            name.unwrap_or_else(|| k.to_string()),
            distance.map_or("?".into(), |d| shown.q(d, "m", 1))
        );
        panels(
            &path,
            &title,
            &time,
            &[
                (
                    "lateral acceleration [g]".into(),
                    vec![("|radial, tangential|".into(), lateral)],
                ),
                (
                    "axial acceleration [g]".into(),
                    vec![("axial".into(), ax.iter().map(|v| v / G).collect())],
                ),
                {
                    let (unit, scale) = shown.axis("rad/s");
                    (
                        format!("collar speed [{unit}]"),
                        vec![("speed".into(), speed.iter().map(|v| v * scale).collect())],
                    )
                },
            ],
        )?;
        written.push(path);
    }
    Ok(written)
}

/// Overlay the same signals of several runs' results.csv, one panel per signal (`drillsim
/// plot`): e.g. bit speed and surface torque of the three control modes.
pub fn overlay(
    path: &Path,
    title: &str,
    runs: &[(String, PathBuf)],
    signals: &[(String, f64)],
) -> Result<(), String> {
    register_font();
    let mut time = Vec::new();
    let mut panel_list: Vec<Panel> = signals
        .iter()
        .map(|(name, _)| (name.clone(), Vec::new()))
        .collect();
    for (k, (label, csv)) in runs.iter().enumerate() {
        let table = read_csv(csv)?;
        let find = |name: &str| {
            table
                .columns
                .iter()
                .position(|(c, _)| c == name)
                .ok_or_else(|| format!("{}: no column '{name}'", csv.display()))
        };
        let column = |name: &str| -> Result<Vec<f64>, String> {
            let i = find(name)?;
            Ok(table.rows.iter().map(|r| r[i]).collect())
        };
        if k == 0 {
            // Each panel titled by its signal, its unit (the first run's) and its scale.
            for ((name, scale), panel) in signals.iter().zip(panel_list.iter_mut()) {
                let unit = table.columns[find(name)?].1.map(crate::shown::label);
                panel.0 = match (unit, *scale == 1.0) {
                    (Some(u), true) => format!("{name} [{u}]"),
                    (Some(u), false) => format!("{name} [{u}] × {scale}"),
                    (None, true) => name.clone(),
                    (None, false) => format!("{name} × {scale}"),
                };
            }
        }
        let t = column("time")?;
        if time.is_empty() || t.len() < time.len() {
            time = t;
        }
        for ((name, scale), panel) in signals.iter().zip(panel_list.iter_mut()) {
            let ys = column(name)?.iter().map(|v| v * scale).collect();
            panel.1.push((label.clone(), ys));
        }
    }
    for panel in &mut panel_list {
        for curve in &mut panel.1 {
            curve.1.truncate(time.len());
        }
    }
    panels(path, title, &time, &panel_list)
}

/// A results table: each column's name, its values in SI, and the SI unit they are in (from
/// the header's `name [unit]`; a column in another unit, an export in field units, is read
/// back into SI).
struct Table {
    columns: Vec<(String, Option<&'static str>)>,
    rows: Vec<Vec<f64>>,
}

fn read_csv(path: &Path) -> Result<Table, String> {
    let failed = |e: csv::Error| format!("{}: {e}", path.display());
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(failed)?;
    let mut factors = Vec::new();
    let mut columns = Vec::new();
    for h in reader.headers().map_err(failed)? {
        let (name, unit) = master::observer::csv_column(h);
        let unit =
            match unit {
                None => None,
                Some(u) => Some(quantity::unit(u).ok_or_else(|| {
                    format!("{}: column {name}: unknown unit [{u}]", path.display())
                })?),
            };
        factors.push(unit.map_or(1.0, |u| u.factor));
        let si = unit.and_then(|u| quantity::si_unit(u.dimension));
        columns.push((name.to_string(), si.map(|s| s.name)));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(failed)?;
        if record.len() != columns.len() {
            continue; // a row cut short by a run that was stopped
        }
        rows.push(
            record
                .iter()
                .zip(&factors)
                .map(|(v, f)| v.parse::<f64>().map_or(f64::NAN, |v| v * f))
                .collect(),
        );
    }
    if columns.is_empty() {
        return Err(format!("{}: empty", path.display()));
    }
    Ok(Table { columns, rows })
}

/// A CSV file of text fields (a sweep's table) as (header, rows); fields may be quoted.
fn read_fields(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), String> {
    let failed = |e: csv::Error| format!("{}: {e}", path.display());
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(failed)?;
    let header: Vec<String> = reader
        .headers()
        .map_err(failed)?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(failed)?;
        if record.len() == header.len() {
            rows.push(record.iter().map(str::to_string).collect());
        }
    }
    if header.is_empty() {
        return Err(format!("{}: empty", path.display()));
    }
    Ok((header, rows))
}

/// Severity at which the bit stops: (max − min)/(2 mean) = 1 when the minimum is 0.
const STICK_SLIP_SEVERITY: f64 = 1.0;

/// Green (smooth) through yellow to red (severity 2 and more: the bit stuck most of the time).
fn severity_color(s: f64) -> RGBColor {
    let x = (s / 2.0).clamp(0.0, 1.0);
    let (r, g) = if x < 0.5 {
        (2.0 * x, 1.0)
    } else {
        (1.0, 2.0 * (1.0 - x))
    };
    RGBColor((60.0 + 190.0 * r) as u8, (60.0 + 160.0 * g) as u8, 70)
}

/// `stability_map.png` from a sweep's CSV: severity over WOB × speed (or the first two numeric
/// axes), one panel per control mode, each cell labelled, the edge between cells where the bit
/// stops (severity ≥ 1) and cells where it does not drawn thick. Other axes: the worst case per
/// cell. `control`: the column of the control modes, one panel each. Returns false (and draws
/// nothing) when the grid has fewer than two numeric axes.
pub fn stability_map(csv: &Path, control: &str, path: &Path) -> Result<bool, String> {
    register_font();
    let (header, rows) = read_fields(csv)?;
    let col = |name: &str| header.iter().position(|c| c == name);
    let (Some(status), Some(severity)) = (col("status"), col("severity")) else {
        return Err(format!("{}: no status/severity columns", csv.display()));
    };
    let axes: Vec<usize> = (1..status).collect();
    let control = col(control);
    let numeric: Vec<usize> = axes
        .iter()
        .copied()
        .filter(|&i| Some(i) != control)
        .collect();
    let pick_axis = |name: &str, k: usize| col(name).or_else(|| numeric.get(k).copied());
    let (Some(xi), Some(yi)) = (
        pick_axis("topdrive.speed_setpoint", 0),
        pick_axis("topdrive.wob_setpoint", 1)
            .filter(|&i| Some(i) != col("topdrive.speed_setpoint"))
            .or_else(|| {
                numeric
                    .iter()
                    .copied()
                    .find(|&i| Some(i) != pick_axis("topdrive.speed_setpoint", 0))
            }),
    ) else {
        return Ok(false);
    };
    let values = |i: usize| {
        let mut v: Vec<f64> = rows.iter().filter_map(|r| r[i].parse().ok()).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (xs, ys) = (values(xi), values(yi));
    let mut modes: Vec<String> = match control {
        Some(c) => rows.iter().map(|r| r[c].clone()).collect(),
        None => vec![String::new()],
    };
    let order = |m: &String| {
        ["stiff", "soft_torque", "z_torque"]
            .iter()
            .position(|x| x == m)
    };
    modes.sort_by_key(|m| (order(m), m.clone()));
    modes.dedup();
    // Per panel and cell: the worst severity, or None where every case failed.
    let cell = |mode: &str, x: f64, y: f64| -> (Option<f64>, bool) {
        let mut worst: Option<f64> = None;
        let mut any = false;
        for r in &rows {
            let same_mode = control.is_none_or(|c| r[c] == mode);
            if same_mode && r[xi].parse() == Ok(x) && r[yi].parse() == Ok(y) {
                any = true;
                if r[status] == "ok" {
                    if let Ok(s) = r[severity].parse::<f64>() {
                        worst = Some(worst.map_or(s, |w| w.max(s)));
                    }
                }
            }
        }
        (worst, any)
    };
    let e = err(path);
    let (w, h) = (520u32, 480u32);
    let root = BitMapBackend::new(path, (w * modes.len() as u32, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (nx, ny) = (xs.len(), ys.len());
    let xname = header[xi].clone();
    let yname = header[yi].clone();
    let scale_y = if yname.ends_with("wob_setpoint") {
        1e-3
    } else {
        1.0
    };
    for (area, mode) in root.split_evenly((1, modes.len())).iter().zip(&modes) {
        let caption = if mode.is_empty() {
            "stick-slip severity".to_string()
        } else {
            format!("stick-slip severity, {mode}")
        };
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .caption(caption, (FONT, 18))
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
            .map_err(|x| e(x.to_string()))?;
        let label = |v: &[f64], f: f64, scale: f64| {
            let k = f.round();
            if (f - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < v.len() {
                format!("{:.4}", v[k as usize] * scale)
                    .trim_end_matches('0')
                    .trim_end_matches('.')
                    .to_string()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(nx)
            .y_labels(ny)
            .x_label_formatter(&|f| label(&xs, *f, 1.0))
            .y_label_formatter(&|f| label(&ys, *f, scale_y))
            .x_desc(xname.clone())
            .y_desc(if scale_y == 1.0 {
                yname.clone()
            } else {
                format!("{yname} [kN]")
            })
            .label_style((FONT, 12))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        let mut stuck = vec![vec![None; ny]; nx];
        for (i, &x) in xs.iter().enumerate() {
            for (j, &y) in ys.iter().enumerate() {
                let (s, any) = cell(mode, x, y);
                let (fill, text) = match (s, any) {
                    (Some(s), _) => (severity_color(s), format!("{s:.2}")),
                    (None, true) => (RGBColor(170, 170, 170), "failed".into()),
                    (None, false) => (WHITE, String::new()),
                };
                stuck[i][j] = s.map(|s| s >= STICK_SLIP_SEVERITY);
                let (x0, y0) = (i as f64 - 0.5, j as f64 - 0.5);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, y0), (x0 + 1.0, y0 + 1.0)],
                        fill.filled(),
                    )))
                    .map_err(|x| e(x.to_string()))?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (i as f64 - 0.25, j as f64 + 0.1),
                        (FONT, 13),
                    )))
                    .map_err(|x| e(x.to_string()))?;
            }
        }
        // The boundary: cell edges with stick-slip on one side only.
        let mut edges = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                let here = stuck[i][j];
                if i + 1 < nx
                    && here.is_some()
                    && stuck[i + 1][j].is_some()
                    && here != stuck[i + 1][j]
                {
                    let x = i as f64 + 0.5;
                    edges.push(vec![(x, j as f64 - 0.5), (x, j as f64 + 0.5)]);
                }
                if j + 1 < ny
                    && here.is_some()
                    && stuck[i][j + 1].is_some()
                    && here != stuck[i][j + 1]
                {
                    let y = j as f64 + 0.5;
                    edges.push(vec![(i as f64 - 0.5, y), (i as f64 + 0.5, y)]);
                }
            }
        }
        chart
            .draw_series(
                edges
                    .into_iter()
                    .map(|p| PathElement::new(p, BLACK.stroke_width(4))),
            )
            .map_err(|x| e(x.to_string()))?;
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_of_another_length_than_the_time_axis_is_refused() {
        let path = std::env::temp_dir().join(format!("drillsim-panels-{}.png", std::process::id()));
        let time = [0.0, 1.0, 2.0, 3.0];
        let window = vec![("bha.probe[1].contact_force".to_string(), vec![1.0, 2.0])];
        let e = panels(
            &path,
            "BHA",
            &time,
            &[("contact force [kN]".into(), window)],
        )
        .expect_err("a 2-point curve on a 4-point time axis");
        assert!(
            e.contains("bha.probe[1].contact_force has 2 points against 4 times"),
            "{e}"
        );
        assert!(!path.exists(), "nothing drawn");
    }
}
