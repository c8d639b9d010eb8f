//! Stacked panels against time: the case's title over them, each panel captioned by its
//! quantity and unit, the legend in a margin of its own right of the data (so it never covers
//! a curve), room under the last panel for the time axis' label below its tick labels.

use std::path::Path;

use plotters::prelude::*;

use super::{err, range, COLORS, FONT};

/// The time axis' label, every time plot's x axis.
pub const TIME_AXIS: &str = "time [s]";

/// Width of the legend margin right of each panel [px].
const LEGEND_WIDTH: u32 = 230;
/// Height of the band the figure's title is written in [px].
const TITLE_HEIGHT: u32 = 34;
/// Height of one panel [px].
const PANEL_HEIGHT: u32 = 250;

/// One labelled curve; a dashed one is a set-point, what the solid ones are asked to follow.
#[derive(Debug, Clone)]
pub struct Curve {
    pub name: String,
    pub values: Vec<f64>,
    pub dashed: bool,
}

impl Curve {
    pub fn solid(name: impl Into<String>, values: Vec<f64>) -> Curve {
        Curve {
            name: name.into(),
            values,
            dashed: false,
        }
    }
}

/// A panel: the quantity it shows, its unit (the y axis'), its curves and a note on them for
/// its caption (a peak and the window it is over).
#[derive(Debug, Clone)]
pub struct Panel {
    pub quantity: String,
    pub unit: String,
    pub curves: Vec<Curve>,
    pub note: Option<String>,
}

impl Panel {
    pub fn new(quantity: impl Into<String>, unit: impl Into<String>, curves: Vec<Curve>) -> Panel {
        Panel {
            quantity: quantity.into(),
            unit: unit.into(),
            curves,
            note: None,
        }
    }

    /// The y axis' label: `bit speed [rpm]`.
    pub fn axis_label(&self) -> String {
        format!("{} [{}]", self.quantity, self.unit)
    }
}

/// A figure of panels sharing the time axis.
#[derive(Debug, Clone)]
pub struct TimeFigure {
    /// The file's name in the output folder.
    pub file: String,
    /// Over all panels: the case, its set-points, the window.
    pub title: String,
    pub time: Vec<f64>,
    pub panels: Vec<Panel>,
    /// A stretch of time shaded in every panel (the summary's window), with what it is.
    pub shaded: Option<(f64, f64, String)>,
}

impl TimeFigure {
    /// Every axis' label: the time axis and each panel's y axis.
    #[cfg(test)]
    pub fn axis_labels(&self) -> Vec<String> {
        std::iter::once(TIME_AXIS.to_string())
            .chain(self.panels.iter().map(Panel::axis_label))
            .collect()
    }

    /// Draw into `path`. A curve of another length than the time axis is refused: one from
    /// another record (the indicators' window against the whole run's time) would be drawn
    /// squeezed against the wrong times.
    pub fn draw(&self, path: &Path) -> Result<(), String> {
        let e = err(path);
        for panel in &self.panels {
            for curve in &panel.curves {
                if curve.values.len() != self.time.len() {
                    return Err(e(format!(
                        "{}: {} has {} points against {} times",
                        panel.quantity,
                        curve.name,
                        curve.values.len(),
                        self.time.len()
                    )));
                }
            }
        }
        let n = self.panels.len().max(1) as u32;
        // A lone panel gets the height of one and a half.
        let panel_height = if n == 1 {
            3 * PANEL_HEIGHT / 2
        } else {
            PANEL_HEIGHT
        };
        let root = BitMapBackend::new(path, (1200, TITLE_HEIGHT + panel_height * n + 16))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (title, body) = root.split_vertically(TITLE_HEIGHT);
        title
            .draw(&Text::new(self.title.clone(), (12, 8), (FONT, 19)))
            .map_err(|x| e(x.to_string()))?;
        let (t0, t1) = (
            self.time.first().copied().unwrap_or(0.0),
            self.time.last().copied().unwrap_or(1.0),
        );
        let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
        let areas = body.split_evenly((self.panels.len(), 1));
        for (k, (area, panel)) in areas.iter().zip(&self.panels).enumerate() {
            let (plot, legend) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
            let all: Vec<f64> = panel
                .curves
                .iter()
                .flat_map(|c| c.values.iter().copied())
                .collect();
            let (lo, hi) = range(&all);
            let caption = match &panel.note {
                Some(note) => format!("{} — {note}", panel.axis_label()),
                None => panel.axis_label(),
            };
            // Every panel gets the time axis' tick labels, the last its label too; the right
            // margin keeps the last tick label inside the picture.
            let last = k + 1 == self.panels.len();
            let mut chart = ChartBuilder::on(&plot)
                .margin_left(8)
                .margin_right(24)
                .margin_top(4)
                .margin_bottom(4)
                .caption(caption, (FONT, 16))
                .x_label_area_size(if last { 46 } else { 26 })
                .y_label_area_size(86)
                .build_cartesian_2d(t0..t1, lo..hi)
                .map_err(|x| e(x.to_string()))?;
            let mut mesh = chart.configure_mesh();
            let decimals = tick_decimals(lo, hi);
            let tick = |v: &f64| tick_label(*v, decimals);
            mesh.y_desc(format!("[{}]", panel.unit))
                .y_label_formatter(&tick)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 14));
            if last {
                mesh.x_desc(TIME_AXIS);
            }
            mesh.draw().map_err(|x| e(x.to_string()))?;
            if let Some((from, to, _)) = &self.shaded {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(from.max(t0), lo), (to.min(t1), hi)],
                        RGBColor(225, 225, 225).mix(0.6).filled(),
                    )))
                    .map_err(|x| e(x.to_string()))?;
            }
            for (c, curve) in panel.curves.iter().enumerate() {
                let color = curve_color(panel, c);
                let points = self.time.iter().copied().zip(curve.values.iter().copied());
                if curve.dashed {
                    chart.draw_series(DashedLineSeries::new(points, 8, 5, color.stroke_width(2)))
                } else {
                    chart.draw_series(LineSeries::new(points, color))
                }
                .map_err(|x| e(x.to_string()))?;
            }
            let mut entries: Vec<(String, RGBColor, bool)> = panel
                .curves
                .iter()
                .enumerate()
                .map(|(c, curve)| (curve.name.clone(), curve_color(panel, c), curve.dashed))
                .collect();
            if let Some((_, _, what)) = &self.shaded {
                entries.push((what.clone(), RGBColor(200, 200, 200), false));
            }
            draw_legend(&legend, &entries).map_err(|x| e(x.to_string()))?;
        }
        root.present().map_err(|x| e(x.to_string()))
    }
}

/// Decimals of the tick labels of an axis from `lo` to `hi`: enough for its about ten ticks'
/// spacing.
pub(super) fn tick_decimals(lo: f64, hi: f64) -> usize {
    let spacing = (hi - lo).abs() / 10.0;
    if spacing > 0.0 && spacing.is_finite() {
        (-spacing.log10().floor()).max(0.0) as usize
    } else {
        1
    }
}

/// A tick's label; a value that rounds to zero reads 0, not −0.0.
pub(super) fn tick_label(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// A set-point is drawn black, so it reads apart from the curves it is for.
fn curve_color(panel: &Panel, k: usize) -> RGBColor {
    if panel.curves[k].dashed {
        BLACK
    } else {
        let solid = panel.curves[..k].iter().filter(|c| !c.dashed).count();
        COLORS[solid % COLORS.len()]
    }
}

/// The legend in its margin: a short line of each curve's colour and its name.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(String, RGBColor, bool)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for (k, (name, color, dashed)) in entries.iter().enumerate() {
        let y = 40 + 20 * k as i32;
        if *dashed {
            for x in [4, 16] {
                area.draw(&PathElement::new(
                    vec![(x, y), (x + 8, y)],
                    color.stroke_width(2),
                ))?;
            }
        } else {
            area.draw(&PathElement::new(
                vec![(4, y), (28, y)],
                color.stroke_width(3),
            ))?;
        }
        area.draw(&Text::new(name.clone(), (34, y - 7), (FONT, 13)))?;
    }
    Ok(())
}
