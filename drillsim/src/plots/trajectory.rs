//! The well's trajectory (trajectory.png): the plan view (north against east) and the vertical
//! section (TVD down the page against the horizontal departure along the vertical-section
//! azimuth, the bit's closure azimuth), both on equal scales, in the unit system's length. The
//! survey's path is drawn thin, the string over it from surface to its bottom, the BHA in
//! another colour from there to the bit, the bit marked.

use std::path::Path;

use plotters::prelude::*;

use fmu_drillstring::WellPath;

use super::time_panels::tick_label;
use super::{err, Case, COLORS, FONT};
use crate::profiles::Layout;
use crate::shown::Shown;

/// Points along the path [m of MD] per drawn point: fine enough for a build of 300 m radius.
const STEP_MD: f64 = 5.0;

/// One view: its axes' labels and the curves in the figure's length unit, (x, y) with y up
/// the page (the vertical section's TVD is negated when drawn, not here).
#[derive(Debug, Clone)]
pub struct View {
    pub x_label: String,
    pub y_label: String,
    /// y grows down the page (TVD).
    pub y_down: bool,
    pub survey: Vec<(f64, f64)>,
    pub string: Vec<(f64, f64)>,
    pub bha: Vec<(f64, f64)>,
    pub bit: (f64, f64),
}

#[derive(Debug, Clone)]
pub struct TrajectoryFigure {
    pub title: String,
    pub unit: String,
    pub plan: View,
    pub section: View,
    /// The bit's MD and TVD in the figure's unit.
    pub bit_md: f64,
    pub bit_tvd: f64,
    /// The BHA's length as shown (`56.2 m`).
    pub bha_length: String,
}

impl TrajectoryFigure {
    pub fn of(layout: &Layout, case: &Case, shown: Shown) -> TrajectoryFigure {
        let (unit, scale) = shown.axis("m");
        let path: &WellPath = &layout.path;
        let bit = path.at(layout.bit_md).position;
        // The bit's closure azimuth; north for a vertical well (no departure to point along).
        let azimuth = if bit[0].hypot(bit[1]) > 1e-6 {
            bit[1].atan2(bit[0])
        } else {
            0.0
        };
        let (sa, ca) = azimuth.sin_cos();
        let sample = |from: f64, to: f64| -> Vec<[f64; 3]> {
            let n = ((to - from) / STEP_MD).ceil().max(1.0) as usize;
            (0..=n)
                .map(|k| path.at(from + (to - from) * k as f64 / n as f64).position)
                .collect()
        };
        let plan = |p: &[f64; 3]| (p[1] * scale, p[0] * scale);
        let section = |p: &[f64; 3]| ((p[0] * ca + p[1] * sa) * scale, p[2] * scale);
        let end = path.end_md().max(layout.bit_md);
        let survey = sample(0.0, end);
        let string = sample(0.0, layout.string_bottom_md);
        let bha = sample(layout.string_bottom_md, layout.bit_md);
        let view = |f: &dyn Fn(&[f64; 3]) -> (f64, f64), x: String, y: String, down: bool| View {
            x_label: x,
            y_label: y,
            y_down: down,
            survey: survey.iter().map(f).collect(),
            string: string.iter().map(f).collect(),
            bha: bha.iter().map(f).collect(),
            bit: f(&bit),
        };
        TrajectoryFigure {
            title: format!(
                "{}: trajectory, string and BHA at bit depth",
                case.title(shown)
            ),
            plan: view(
                &plan,
                format!("east [{unit}]"),
                format!("north [{unit}]"),
                false,
            ),
            section: view(
                &section,
                format!(
                    "horizontal departure along {:.1}° azimuth [{unit}]",
                    azimuth.to_degrees().rem_euclid(360.0)
                ),
                format!("true vertical depth [{unit}]"),
                true,
            ),
            bit_md: layout.bit_md * scale,
            bit_tvd: bit[2] * scale,
            bha_length: shown.q(layout.bit_md - layout.string_bottom_md, "m", 1),
            unit,
        }
    }

    #[cfg(test)]
    pub fn axis_labels(&self) -> Vec<String> {
        vec![
            self.plan.x_label.clone(),
            self.plan.y_label.clone(),
            self.section.x_label.clone(),
            self.section.y_label.clone(),
        ]
    }

    pub fn draw(&self, path: &Path) -> Result<(), String> {
        let e = err(path);
        let root = BitMapBackend::new(path, (1600, 820)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (title, body) = root.split_vertically(40);
        title
            .draw(&Text::new(self.title.clone(), (12, 10), (FONT, 19)))
            .map_err(|x| e(x.to_string()))?;
        let (body, legend) = body.split_vertically(740);
        let halves = body.split_evenly((1, 2));
        self.draw_view(&halves[0], &self.plan, "plan view")
            .map_err(|x| e(x.to_string()))?;
        self.draw_view(&halves[1], &self.section, "vertical section")
            .map_err(|x| e(x.to_string()))?;
        let entries = [
            (
                RGBColor(170, 170, 170),
                "survey (minimum curvature)".to_string(),
            ),
            (COLORS[0], "drill string".to_string()),
            (COLORS[1], format!("BHA ({})", self.bha_length)),
            (
                BLACK,
                format!(
                    "bit at MD {:.0} {u}, TVD {:.0} {u}",
                    self.bit_md,
                    self.bit_tvd,
                    u = self.unit
                ),
            ),
        ];
        let mut x = 20;
        for (color, text) in entries {
            if color == BLACK {
                legend.draw(&Circle::new((x + 14, 18), 6, BLACK.filled()))
            } else {
                legend.draw(&PathElement::new(
                    vec![(x, 18), (x + 28, 18)],
                    color.stroke_width(4),
                ))
            }
            .map_err(|y| e(y.to_string()))?;
            legend
                .draw(&Text::new(text.clone(), (x + 34, 10), (FONT, 14)))
                .map_err(|y| e(y.to_string()))?;
            x += 60 + 8 * text.chars().count() as i32;
        }
        root.present().map_err(|x| e(x.to_string()))
    }

    fn draw_view<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        view: &View,
        caption: &str,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let sign = if view.y_down { -1.0 } else { 1.0 };
        let flip = |&(x, y): &(f64, f64)| (x, sign * y);
        // Equal scales: one span for both axes, centred on the survey, the plot square.
        let xs = view.survey.iter().map(|p| p.0);
        let ys = view.survey.iter().map(|p| sign * p.1);
        let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let (y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let half = 0.55 * (x1 - x0).max(y1 - y0).max(10.0);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let (w, h) = area.dim_in_pixel();
        let side = w.min(h);
        let area = area.margin(
            0,
            h.saturating_sub(side) as i32,
            0,
            w.saturating_sub(side) as i32,
        );
        let mut chart = ChartBuilder::on(&area)
            .margin(10)
            .caption(caption, (FONT, 16))
            .x_label_area_size(46)
            .y_label_area_size(78)
            .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
        let tick = |v: &f64| tick_label(*v, 0);
        let y_tick = |v: &f64| tick_label(sign * *v, 0);
        chart
            .configure_mesh()
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&tick)
            .y_label_formatter(&y_tick)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .x_desc(view.x_label.clone())
            .y_desc(view.y_label.clone())
            .draw()?;
        chart.draw_series(LineSeries::new(
            view.survey.iter().map(flip),
            RGBColor(170, 170, 170).stroke_width(2),
        ))?;
        chart.draw_series(LineSeries::new(
            view.string.iter().map(flip),
            COLORS[0].stroke_width(4),
        ))?;
        chart.draw_series(LineSeries::new(
            view.bha.iter().map(flip),
            COLORS[1].stroke_width(7),
        ))?;
        let bit = flip(&view.bit);
        chart.draw_series(std::iter::once(Circle::new(bit, 4, BLACK.filled())))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The picture's bit lies at WellPath's TVD of the bit's MD, in the unit system's
    /// length, at the far end of the vertical section; the BHA runs from the string's bottom.
    #[test]
    fn the_bit_is_drawn_at_the_well_paths_tvd_of_the_bit() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        for file in ["septimus-horizontal.toml", "vertical-stick-slip.toml"] {
            let s = crate::scenario::Scenario::load(&dir.join(file)).expect("scenario");
            let layout = Layout::of(&s);
            let path = fmu_drillstring::WellPath::new(&crate::configs::survey_stations(&s));
            let tvd = path.at(s.bit_depth()).position[2];
            for (system, per_metre) in [
                (quantity::System::Si, 1.0),
                (quantity::System::Field, 1.0 / 0.3048),
            ] {
                let f = TrajectoryFigure::of(&layout, &Case::default(), Shown(system));
                assert!(
                    (f.section.bit.1 - tvd * per_metre).abs() < 1e-6,
                    "{file}: {:?}",
                    f.section.bit
                );
                assert!((f.bit_tvd - tvd * per_metre).abs() < 1e-6);
                assert!(f.section.y_down && !f.plan.y_down);
                let bha_end = *f.section.bha.last().expect("BHA drawn");
                assert!((bha_end.1 - f.section.bit.1).abs() < 1e-6);
                let string_end = *f.section.string.last().expect("string drawn");
                assert_eq!(string_end, f.section.bha[0]);
                for label in f.axis_labels() {
                    assert!(
                        label.ends_with(if per_metre == 1.0 { "[m]" } else { "[ft]" }),
                        "{label}"
                    );
                }
            }
        }
    }
}
