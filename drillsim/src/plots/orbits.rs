//! The probes' orbits: the body centre's lateral path in the hole, looking downhole with the
//! high side up (docs/PORTS.md §5: x to the right looking downhole, y to the high side), in
//! the unit system's small length (mm, in). Every panel on one scale, equal in x and y, with
//! the hole wall and the circle the tool's centre can move in; the path coloured by time.

use std::path::Path;

use plotters::prelude::*;

use master::Results;

use super::{err, Case, FONT};
use crate::hole::Hole;
use crate::shown::Shown;

/// One probe's panel, in the figure's unit.
#[derive(Debug, Clone)]
pub struct OrbitPanel {
    pub caption: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// The hole wall's radius, and the radius the centre can move in, when known.
    pub wall: Option<f64>,
    pub clearance: Option<f64>,
}

/// The orbit figure: its panels on one scale.
#[derive(Debug, Clone)]
pub struct OrbitFigure {
    pub title: String,
    /// The small length's unit (mm or in) every panel is in.
    pub unit: String,
    /// Each panel spans ±this in x and y.
    pub half_range: f64,
    pub panels: Vec<OrbitPanel>,
    /// The times of the first and last points, for the time colour scale [s].
    pub time: (f64, f64),
}

impl OrbitFigure {
    /// The orbits of `probes` (with their labels) from `results`, `None` when none was
    /// recorded.
    pub fn of(
        results: &Results,
        case: &Case,
        shown: Shown,
        probes: &[(usize, String)],
    ) -> Option<OrbitFigure> {
        let unit = shown.0.small_length();
        let to_unit = |metres: f64| unit.from_si(metres);
        let time = results.full_series("time")?;
        let mut panels = Vec::new();
        for (k, label) in probes {
            let series =
                |f: &str| results.full_series(&results.by_role(&format!("bha.probe[{k}].{f}")));
            let (Some(x), Some(y)) = (series("x"), series("y")) else {
                continue;
            };
            let distance = crate::results::probe_distance(results, *k);
            let hole = case.hole.as_ref();
            let clearance = hole.zip(distance).and_then(|(h, d)| h.clearance(d));
            panels.push(OrbitPanel {
                caption: match clearance {
                    Some(c) => format!("{label}: clearance {}", shown.small(c)),
                    None => label.clone(),
                },
                x: x.into_iter().map(to_unit).collect(),
                y: y.into_iter().map(to_unit).collect(),
                wall: hole.map(|h: &Hole| to_unit(h.radius)),
                clearance: clearance.map(to_unit),
            });
        }
        if panels.is_empty() {
            return None;
        }
        // One scale for all: the wall where it is known, else the widest path, with a margin.
        let reach = panels
            .iter()
            .flat_map(|p| p.x.iter().chain(&p.y).map(|v| v.abs()).chain(p.wall))
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let half_range = 1.08 * if reach > 0.0 { reach } else { 1.0 };
        let (t0, t1) = (
            time.first().copied().unwrap_or(0.0),
            time.last().copied().unwrap_or(0.0),
        );
        let wall = match case.hole.as_ref() {
            Some(h) => format!(
                "; the hole wall (⌀ {}, solid) and the tool's clearance (dashed)",
                shown.small(2.0 * h.radius)
            ),
            None => String::new(),
        };
        Some(OrbitFigure {
            title: format!(
                "{}: centre orbits {}, looking downhole, high side up{wall}",
                case.title(shown),
                crate::shown::span(t0, t1)
            ),
            unit: unit.name.to_string(),
            half_range,
            panels,
            time: (t0, t1),
        })
    }

    /// The x axis' label: to the right looking downhole (docs/PORTS.md §5).
    pub fn x_label(&self) -> String {
        format!("right of high side, looking downhole [{}]", self.unit)
    }

    /// The y axis' label: to the high side.
    pub fn y_label(&self) -> String {
        format!("towards high side [{}]", self.unit)
    }

    #[cfg(test)]
    pub fn axis_labels(&self) -> Vec<String> {
        vec![self.x_label(), self.y_label()]
    }

    pub fn draw(&self, path: &Path) -> Result<(), String> {
        let e = err(path);
        let n = self.panels.len() as u32;
        let (panel_w, panel_h, title_h, scale_h) = (470u32, 500u32, 34u32, 58u32);
        let width = (panel_w * n).max(900);
        let root =
            BitMapBackend::new(path, (width, title_h + panel_h + scale_h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (title, rest) = root.split_vertically(title_h);
        let (row, scale) = rest.split_vertically(panel_h);
        title
            .draw(&Text::new(self.title.clone(), (12, 8), (FONT, 17)))
            .map_err(|x| e(x.to_string()))?;
        let (row, _) = row.split_horizontally(panel_w * n);
        let r = self.half_range;
        for (area, panel) in row
            .split_evenly((1, self.panels.len()))
            .iter()
            .zip(&self.panels)
        {
            let build = |xr: f64, yr: f64| {
                ChartBuilder::on(area)
                    .margin(12)
                    .margin_right(20)
                    .caption(panel.caption.clone(), (FONT, 15))
                    .x_label_area_size(44)
                    .y_label_area_size(62)
                    .build_cartesian_2d(-xr..xr, -yr..yr)
            };
            // Equal scales: the longer side of the plotting area spans more.
            let (w, h) = build(r, r)
                .map_err(|x| e(x.to_string()))?
                .plotting_area()
                .dim_in_pixel();
            let (xr, yr) = if w >= h {
                (r * w as f64 / h.max(1) as f64, r)
            } else {
                (r, r * h as f64 / w.max(1) as f64)
            };
            let mut chart = build(xr, yr).map_err(|x| e(x.to_string()))?;
            chart
                .configure_mesh()
                .x_desc(self.x_label())
                .y_desc(self.y_label())
                .label_style((FONT, 12))
                .axis_desc_style((FONT, 13))
                .draw()
                .map_err(|x| e(x.to_string()))?;
            let circle = |radius: f64| {
                (0..=360).map(move |d| {
                    let a = (d as f64).to_radians();
                    (radius * a.cos(), radius * a.sin())
                })
            };
            if let Some(wall) = panel.wall {
                chart
                    .draw_series(LineSeries::new(circle(wall), BLACK.stroke_width(2)))
                    .map_err(|x| e(x.to_string()))?;
            }
            if let Some(c) = panel.clearance.filter(|c| *c > 0.0) {
                chart
                    .draw_series(DashedLineSeries::new(
                        circle(c),
                        6,
                        4,
                        RGBColor(110, 110, 110).stroke_width(1),
                    ))
                    .map_err(|x| e(x.to_string()))?;
            }
            let count = panel.x.len().max(2) - 1;
            chart
                .draw_series(panel.x.windows(2).zip(panel.y.windows(2)).enumerate().map(
                    |(k, (x, y))| {
                        PathElement::new(
                            vec![(x[0], y[0]), (x[1], y[1])],
                            time_color(k as f64 / count as f64).stroke_width(1),
                        )
                    },
                ))
                .map_err(|x| e(x.to_string()))?;
        }
        self.draw_time_scale(&scale).map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))
    }

    /// The colour bar under the panels: the path's colour at each time.
    fn draw_time_scale<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (x0, y0, w, h) = (130i32, 8i32, 400i32, 16i32);
        area.draw(&Text::new("path colour: time", (12, y0 + 1), (FONT, 13)))?;
        for i in 0..w {
            area.draw(&Rectangle::new(
                [(x0 + i, y0), (x0 + i + 1, y0 + h)],
                time_color(i as f64 / (w - 1) as f64).filled(),
            ))?;
        }
        area.draw(&Rectangle::new([(x0, y0), (x0 + w, y0 + h)], BLACK))?;
        let (t0, t1) = self.time;
        for (x, t) in [(x0, t0), (x0 + w / 2, 0.5 * (t0 + t1)), (x0 + w, t1)] {
            area.draw(&Text::new(
                format!("{} s", crate::shown::trimmed_time(t)),
                (x - 10, y0 + h + 4),
                (FONT, 12),
            ))?;
        }
        Ok(())
    }
}

/// Light (the start) to dark (the end), through viridis' stops: the last, steady orbit reads
/// darkest over the transient.
fn time_color(f: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 4] = [
        (0.99, 0.91, 0.15),
        (0.37, 0.79, 0.38),
        (0.13, 0.57, 0.55),
        (0.27, 0.00, 0.33),
    ];
    let f = f.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (f.floor() as usize).min(STOPS.len() - 2);
    let u = f - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| ((p + (q - p) * u) * 255.0).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}
