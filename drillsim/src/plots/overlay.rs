//! `drillsim plot`: the same signals of several runs' results files (CSV or Parquet) overlaid,
//! one panel per signal, each titled with the signal's unit (the header's, scaled as asked).

use std::path::{Path, PathBuf};

use super::time_panels::{Curve, Panel, TimeFigure};

/// Overlay the same signals of several runs' results files, one panel per signal (`drillsim
/// plot`): e.g. bit speed and surface torque of the three control modes. `title`: over the
/// panels (empty: the runs' labels).
pub fn overlay(
    path: &Path,
    title: &str,
    runs: &[(String, PathBuf)],
    signals: &[(String, f64)],
) -> Result<(), String> {
    super::register_font();
    let mut time = Vec::new();
    let mut panel_list: Vec<Panel> = signals
        .iter()
        .map(|(name, _)| Panel::new(name.clone(), String::new(), Vec::new()))
        .collect();
    for (k, (label, file)) in runs.iter().enumerate() {
        let table = read_table(file)?;
        let find = |name: &str| {
            table
                .columns
                .iter()
                .position(|(c, _)| c == name)
                .ok_or_else(|| format!("{}: no column '{name}'", file.display()))
        };
        let column = |name: &str| -> Result<Vec<f64>, String> {
            let i = find(name)?;
            Ok(table.rows.iter().map(|r| r[i]).collect())
        };
        if k == 0 {
            // Each panel's unit: the first run's, in SI, as the scale makes it.
            for ((name, scale), panel) in signals.iter().zip(panel_list.iter_mut()) {
                panel.unit = scaled_unit(table.columns[find(name)?].1, *scale);
            }
        }
        let t = column("time")?;
        if time.is_empty() || t.len() < time.len() {
            time = t;
        }
        for ((name, scale), panel) in signals.iter().zip(panel_list.iter_mut()) {
            let ys = column(name)?.iter().map(|v| v * scale).collect();
            panel.curves.push(Curve::solid(label.clone(), ys));
        }
    }
    for panel in &mut panel_list {
        for curve in &mut panel.curves {
            curve.values.truncate(time.len());
        }
    }
    let labels: Vec<&str> = runs.iter().map(|(l, _)| l.as_str()).collect();
    let title = if title.is_empty() {
        format!(
            "{}: {}",
            labels.join(", "),
            crate::shown::span(
                time.first().copied().unwrap_or(0.0),
                time.last().copied().unwrap_or(0.0),
            )
        )
    } else {
        title.to_string()
    };
    TimeFigure {
        file: String::new(),
        title,
        time,
        panels: panel_list,
        shaded: None,
    }
    .draw(path)
}

/// The unit of a column in SI unit `si` (None: the CSV did not say) multiplied by `scale`:
/// `kN·m` for N·m × 0.001, else the factor written out.
pub fn scaled_unit(si: Option<&str>, scale: f64) -> String {
    let Some(si) = si.map(crate::shown::label) else {
        return if scale == 1.0 {
            "no unit in the CSV".into()
        } else {
            format!("no unit in the CSV × {scale}")
        };
    };
    // A prefix only on a unit that has none yet (kN·m × 0.001 is not kkN·m).
    let prefixable = !si.starts_with(['k', 'M', 'G']);
    match scale {
        1.0 => si,
        1e-3 if prefixable => format!("k{si}"),
        1e-6 if prefixable => format!("M{si}"),
        _ => format!("{si} × {scale}"),
    }
}

/// A results table: each column's name, its values in SI, and the SI unit they are in (from
/// the header's `name [unit]`; a column in another unit, an export in field units, is read
/// back into SI).
struct Table {
    columns: Vec<(String, Option<&'static str>)>,
    rows: Vec<Vec<f64>>,
}

fn read_table(path: &Path) -> Result<Table, String> {
    let reader = master::results_file::Reader::open(path)?;
    let mut factors = Vec::new();
    let mut columns = Vec::new();
    for h in reader.headers() {
        let (name, unit) = master::results_file::csv_column(h);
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
    if columns.is_empty() {
        return Err(format!("{}: empty", path.display()));
    }
    let mut rows = Vec::new();
    let all: Vec<usize> = (0..columns.len()).collect();
    reader.for_each(&all, |r| {
        rows.push(r.iter().zip(&factors).map(|(v, f)| v * f).collect());
    })?;
    Ok(Table { columns, rows })
}
