//! `stability_map.png` of a sweep: the stick-slip severity over the grid's two numeric axes,
//! one panel per control mode, each axis labelled with its unit, and a colour bar.

use std::path::Path;

use plotters::prelude::*;

use super::{err, FONT};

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
/// cell. `control`: the column of the control modes, one panel each. `units`: each axis' unit
/// (`topdrive.speed_setpoint`, `rad/s`), as its FMU declares it. Returns false (and draws
/// nothing) when the grid has fewer than two numeric axes.
pub fn stability_map(
    csv: &Path,
    control: &str,
    units: &[(String, String)],
    path: &Path,
) -> Result<bool, String> {
    super::register_font();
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
    let stuck_column = col("stuck_fraction");
    // Per panel and cell: the worst case's (severity, stuck fraction), or None where every
    // case failed. A bit stuck most of the time is worse than any severity: its mean speed is
    // near 0 and the severity no measure (a bit that never turns reads 0.1, "smooth").
    let cell = |mode: &str, x: f64, y: f64| -> (Option<(f64, f64)>, bool) {
        let mut worst: Option<(f64, f64)> = None;
        let rank = |(s, stuck): (f64, f64)| {
            if stuck >= crate::results::MOSTLY_STUCK {
                f64::INFINITY
            } else {
                s
            }
        };
        let mut any = false;
        for r in &rows {
            let same_mode = control.is_none_or(|c| r[c] == mode);
            if same_mode && r[xi].parse() == Ok(x) && r[yi].parse() == Ok(y) {
                any = true;
                if r[status] == "ok" {
                    if let Ok(s) = r[severity].parse::<f64>() {
                        let stuck = stuck_column
                            .and_then(|c| r[c].parse::<f64>().ok())
                            .unwrap_or(0.0);
                        let case = (s, stuck);
                        if worst.is_none_or(|w| rank(case) > rank(w)) {
                            worst = Some(case);
                        }
                    }
                }
            }
        }
        (worst, any)
    };
    let e = err(path);
    let (w, h) = (520u32, 480u32);
    let width = w * modes.len() as u32;
    let root = BitMapBackend::new(path, (width + COLOUR_BAR_WIDTH, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (maps, bar) = root.split_horizontally(width);
    draw_colour_bar(&bar).map_err(|x| e(x.to_string()))?;
    let (nx, ny) = (xs.len(), ys.len());
    let unit_of = |name: &str| {
        units
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, u)| u.as_str())
    };
    let (x_label, scale_x) = axis_label(&header[xi], unit_of(&header[xi]));
    let (y_label, scale_y) = axis_label(&header[yi], unit_of(&header[yi]));
    for (area, mode) in maps.split_evenly((1, modes.len())).iter().zip(&modes) {
        let caption = if mode.is_empty() {
            "stick-slip severity".to_string()
        } else {
            format!("stick-slip severity, {mode}")
        };
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .caption(caption, (FONT, 18))
            .x_label_area_size(46)
            .y_label_area_size(66)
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
            .x_label_formatter(&|f| label(&xs, *f, scale_x))
            .y_label_formatter(&|f| label(&ys, *f, scale_y))
            .x_desc(x_label.clone())
            .y_desc(y_label.clone())
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 14))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        let mut stuck = vec![vec![None; ny]; nx];
        for (i, &x) in xs.iter().enumerate() {
            for (j, &y) in ys.iter().enumerate() {
                let (s, any) = cell(mode, x, y);
                let (fill, text) = match (s, any) {
                    (Some((_, stuck)), _) if stuck >= crate::results::MOSTLY_STUCK => (
                        severity_color(f64::INFINITY),
                        format!("stuck {:.0}%", 100.0 * stuck),
                    ),
                    (Some((s, _)), _) => (severity_color(s), format!("{s:.2}")),
                    (None, true) => (RGBColor(170, 170, 170), "failed".into()),
                    (None, false) => (WHITE, String::new()),
                };
                stuck[i][j] = s.map(|(s, stuck)| {
                    s >= STICK_SLIP_SEVERITY || stuck >= crate::results::MOSTLY_STUCK
                });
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
                        (i as f64 - 0.4, j as f64 + 0.1),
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

/// Width of the colour bar's strip right of the maps [px].
const COLOUR_BAR_WIDTH: u32 = 150;

/// An axis' label and the factor its tick values are shown with: the grid variable and its
/// unit, a force in kN (`topdrive.wob_setpoint [kN]`), a variable whose unit is not known
/// said so.
pub fn axis_label(name: &str, unit: Option<&str>) -> (String, f64) {
    match unit {
        Some("N") => (format!("{name} [kN]"), 1e-3),
        Some("") | Some("1") => (format!("{name} [1]"), 1.0),
        Some(u) => (format!("{name} [{}]", crate::shown::label(u)), 1.0),
        None => (format!("{name} [unit unknown]"), 1.0),
    }
}

/// The severity's colour scale: 0 (smooth) to 2 and more, the bit's stop at 1 marked, and the
/// grey of a failed case.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, top, w, h) = (20i32, 60i32, 26i32, 320i32);
    area.draw(&Text::new("severity", (x0 - 4, top - 40), (FONT, 14)))?;
    area.draw(&Text::new(
        "(max−min)/2 mean",
        (x0 - 14, top - 22),
        (FONT, 11),
    ))?;
    for i in 0..h {
        // Top: 2 and more; bottom: 0.
        let s = 2.0 * (1.0 - i as f64 / (h - 1) as f64);
        area.draw(&Rectangle::new(
            [(x0, top + i), (x0 + w, top + i + 1)],
            severity_color(s).filled(),
        ))?;
    }
    area.draw(&Rectangle::new([(x0, top), (x0 + w, top + h)], BLACK))?;
    for (s, text) in [
        (0.0, "0"),
        (0.5, "0.5"),
        (1.0, "1 bit stops"),
        (1.5, "1.5"),
        (2.0, "≥ 2"),
    ] {
        let y = top + ((1.0 - s / 2.0) * (h - 1) as f64).round() as i32;
        area.draw(&PathElement::new(vec![(x0 + w, y), (x0 + w + 5, y)], BLACK))?;
        area.draw(&Text::new(text, (x0 + w + 8, y - 6), (FONT, 12)))?;
    }
    let y = top + h + 20;
    area.draw(&Rectangle::new(
        [(x0, y), (x0 + w, y + 14)],
        RGBColor(170, 170, 170).filled(),
    ))?;
    area.draw(&Text::new("failed", (x0 + w + 8, y), (FONT, 12)))?;
    area.draw(&PathElement::new(
        vec![(x0, y + 36), (x0 + w, y + 36)],
        BLACK.stroke_width(4),
    ))?;
    area.draw(&Text::new(
        "stops / turns",
        (x0 + w + 8, y + 30),
        (FONT, 12),
    ))?;
    area.draw(&Text::new("stuck N%: stuck", (x0 - 14, y + 52), (FONT, 11)))?;
    area.draw(&Text::new(
        "over half the time",
        (x0 - 14, y + 66),
        (FONT, 11),
    ))?;
    Ok(())
}
