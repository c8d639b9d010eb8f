//! `spectrum.png`: the amplitude spectrum of the bit speed over the summary's window, its
//! strongest line marked (the stick-slip or torsional mode's frequency), up to 5 Hz where the
//! string's torsional modes and the stick-slip cycle lie.

use std::path::Path;

use plotters::prelude::*;

use super::{register_font, COLORS, FONT};
use crate::shown::Shown;

/// The highest frequency drawn [Hz].
const TOP: f64 = 5.0;

/// Draws the spectrum of `speed` [rad/s] sampled every `interval` s to `path`.
pub fn draw(
    path: &Path,
    title: &str,
    speed: &[f64],
    interval: f64,
    shown: Shown,
) -> Result<bool, String> {
    let e = |x: String| format!("cannot draw {}: {x}", path.display());
    let spectrum = crate::risk::spectrum(speed, interval);
    let (unit, k) = shown.axis("rad/s");
    let shown_lines: Vec<(f64, f64)> = spectrum
        .iter()
        .filter(|(f, _)| *f <= TOP)
        .map(|(f, a)| (*f, a * k))
        .collect();
    if shown_lines.len() < 2 {
        return Ok(false);
    }
    register_font();
    let hi = shown_lines
        .iter()
        .map(|p| p.1)
        .fold(0.0, f64::max)
        .max(1e-12)
        * 1.15;
    let root = BitMapBackend::new(path, (1100, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let mut c = ChartBuilder::on(&root)
        .margin(12)
        .margin_right(28)
        .caption(title, (FONT, 17))
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..TOP, 0.0..hi)
        .map_err(|x| e(x.to_string()))?;
    c.configure_mesh()
        .x_desc("frequency [Hz]")
        .y_desc(format!("bit speed amplitude [{unit}]"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    c.draw_series(LineSeries::new(
        shown_lines.clone(),
        COLORS[0].stroke_width(2),
    ))
    .map_err(|x| e(x.to_string()))?;
    if let Some(f) = crate::risk::dominant_frequency(&spectrum).filter(|f| *f <= TOP) {
        let a = shown_lines
            .iter()
            .min_by(|x, y| (x.0 - f).abs().total_cmp(&(y.0 - f).abs()))
            .map_or(0.0, |p| p.1);
        c.draw_series(std::iter::once(Circle::new((f, a), 5, COLORS[1].filled())))
            .map_err(|x| e(x.to_string()))?;
        c.draw_series(std::iter::once(Text::new(
            format!("  {f:.3} Hz ({:.1} s period)", 1.0 / f),
            (f, a),
            (FONT, 14),
        )))
        .map_err(|x| e(x.to_string()))?;
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(true)
}
