//! The drilling log (depth_log.png): the run's depth bins as tracks side by side against
//! measured depth, depth increasing down the page as a mud log or an MWD log is read: ROP,
//! WOB beside the auto-driller's set-point, the surface and bit rotary speeds (mean and their
//! min–max band), surface torque and torque on bit, and the bit's stick-slip severity and time
//! stuck. Each bin's value is drawn over the bin's depth, a step at each bin's edge.

use std::path::Path;

use plotters::prelude::*;

use super::time_panels::{tick_decimals, tick_label};
use super::{err, range, Case, COLORS, FONT};
use crate::depth_log::{interval_label, Bin, DepthLog};
use crate::results::MOSTLY_STUCK;
use crate::shown::Shown;

/// How a curve of a track is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A bin's value over its depth, in this colour of [`COLORS`].
    Line(usize),
    /// A set-point: dashed, black.
    SetPoint,
    /// A bin's least to largest value, shaded in this colour of [`COLORS`].
    Band(usize),
    /// A fixed value over the whole depth (a risk level's edge): dashed, grey.
    Level,
}

/// One curve: per bin its (least, largest) value in the track's unit; a line's are equal.
/// NaN: nothing recorded in that bin (crossed between two records).
#[derive(Debug, Clone)]
pub struct LogCurve {
    pub name: String,
    pub style: Style,
    pub values: Vec<(f64, f64)>,
}

impl LogCurve {
    fn line(name: impl Into<String>, color: usize, values: Vec<f64>) -> LogCurve {
        LogCurve {
            name: name.into(),
            style: Style::Line(color),
            values: values.into_iter().map(|v| (v, v)).collect(),
        }
    }
}

/// A track: the quantity it logs, its unit, its curves.
#[derive(Debug, Clone)]
pub struct Track {
    pub quantity: String,
    pub unit: String,
    pub curves: Vec<LogCurve>,
}

impl Track {
    pub fn axis_label(&self) -> String {
        format!("{} [{}]", self.quantity, self.unit)
    }
}

/// The figure: its title, the depth axis and the bins' depths in its unit, the tracks.
#[derive(Debug, Clone)]
pub struct DepthLogFigure {
    pub title: String,
    /// The depth axis' quantity and unit, and the bin length as the axis says it.
    pub depth_quantity: String,
    pub depth_unit: String,
    pub bin: String,
    /// Each bin's (top, bottom) in the depth unit.
    pub bins: Vec<(f64, f64)>,
    pub tracks: Vec<Track>,
}

impl DepthLogFigure {
    pub fn depth_label(&self) -> String {
        format!(
            "{} [{}], bins of {}",
            self.depth_quantity, self.depth_unit, self.bin
        )
    }

    /// Every axis' label: the depth axis and each track's.
    #[cfg(test)]
    pub fn axis_labels(&self) -> Vec<String> {
        std::iter::once(format!("{} [{}]", self.depth_quantity, self.depth_unit))
            .chain(self.tracks.iter().map(Track::axis_label))
            .collect()
    }

    pub fn of(log: &DepthLog, case: &Case, shown: Shown) -> DepthLogFigure {
        let (depth_unit, depth_scale) = shown.axis("m");
        let (rop_unit, rop_scale) = shown.axis("m/s");
        let (force_unit, force_scale) = shown.axis("N");
        let (torque_unit, torque_scale) = shown.axis("N.m");
        let (speed_unit, speed_scale) = shown.axis("rad/s");
        // A channel's mean (or least, largest) per bin, scaled; NaN where the bin has none.
        let per_bin = |key: &str, scale: f64, read: fn(&crate::risk::Stats) -> f64| {
            log.stats(&log.bins[0], key).map(|_| {
                log.bins
                    .iter()
                    .map(|b| {
                        let s = log.stats(b, key).unwrap_or_default();
                        if s.count == 0 {
                            f64::NAN
                        } else {
                            read(&s) * scale
                        }
                    })
                    .collect::<Vec<f64>>()
            })
        };
        let mean = |s: &crate::risk::Stats| s.mean();
        let least = |s: &crate::risk::Stats| s.min;
        let most = |s: &crate::risk::Stats| s.max;
        let band = |name: &str, key: &str, color: usize| {
            let lo = per_bin(key, speed_scale, least)?;
            let hi = per_bin(key, speed_scale, most)?;
            Some(LogCurve {
                name: name.into(),
                style: Style::Band(color),
                values: lo.into_iter().zip(hi).collect(),
            })
        };

        let mut tracks = vec![Track {
            quantity: "ROP".into(),
            unit: rop_unit,
            curves: vec![LogCurve::line(
                "bin length / time through it",
                0,
                log.bins.iter().map(|b| b.rop() * rop_scale).collect(),
            )],
        }];
        let mut wob = Vec::new();
        if let Some(v) = per_bin("wob", force_scale, mean) {
            wob.push(LogCurve::line("WOB (mean)", 0, v));
        }
        if let Some(v) = per_bin("wob_setpoint", force_scale, mean) {
            // where the auto-driller's WOB loop ran (its target is 0 while it is off)
            if v.iter().any(|x| *x > 0.0) {
                wob.push(LogCurve {
                    name: "auto-driller set-point".into(),
                    style: Style::SetPoint,
                    values: v.into_iter().map(|x| (x, x)).collect(),
                });
            }
        }
        if !wob.is_empty() {
            tracks.push(Track {
                quantity: "WOB".into(),
                unit: force_unit,
                curves: wob,
            });
        }
        let mut speeds: Vec<LogCurve> = [
            band("surface: min–max", "surface_speed", 1),
            band("bit: min–max", "bit_speed", 0),
        ]
        .into_iter()
        .flatten()
        .collect();
        if let Some(v) = per_bin("surface_speed", speed_scale, mean) {
            speeds.push(LogCurve::line("surface (mean)", 1, v));
        }
        if let Some(v) = per_bin("bit_speed", speed_scale, mean) {
            speeds.push(LogCurve::line("bit (mean)", 0, v));
        }
        if !speeds.is_empty() {
            tracks.push(Track {
                quantity: "rotary speed".into(),
                unit: speed_unit,
                curves: speeds,
            });
        }
        let torques: Vec<LogCurve> = [
            ("surface torque (mean)", "surface_torque", 1),
            ("torque on bit (mean)", "tob", 0),
        ]
        .into_iter()
        .filter_map(|(name, key, color)| {
            per_bin(key, torque_scale, mean).map(|v| LogCurve::line(name, color, v))
        })
        .collect();
        if !torques.is_empty() {
            tracks.push(Track {
                quantity: "torque".into(),
                unit: torque_unit,
                curves: torques,
            });
        }
        if let Some(severity) = per_bin("bit_speed", 1.0, crate::risk::Stats::severity) {
            // Where the bit stood half the bin or more its mean speed is near 0 and the
            // severity no measure (as the summary says of its window): the time stuck is.
            let stuck =
                per_bin("bit_speed", 1.0, crate::risk::Stats::stuck_fraction).unwrap_or_default();
            let severity = severity
                .iter()
                .zip(&stuck)
                .map(|(s, f)| if *f < MOSTLY_STUCK { *s } else { f64::NAN })
                .collect();
            let mut curves = vec![LogCurve::line(
                format!(
                    "(max − min)/(2 mean) of the bit,\nnone where stuck ≥ {:.0} %",
                    100.0 * MOSTLY_STUCK
                ),
                0,
                severity,
            )];
            // the risk levels' edges: peak-to-peak over mean 0.5, 1.0, 1.5 (docs/MODEL.md §8)
            for band in crate::risk::STICK_SLIP_BANDS {
                curves.push(LogCurve {
                    name: String::new(),
                    style: Style::Level,
                    values: vec![(0.5 * band, 0.5 * band); log.bins.len()],
                });
            }
            curves[1].name = "risk levels 1, 2, 3 from".into();
            tracks.push(Track {
                quantity: "stick-slip severity".into(),
                unit: "1".into(),
                curves,
            });
            let stuck =
                per_bin("bit_speed", 100.0, crate::risk::Stats::stuck_fraction).unwrap_or_default();
            tracks.push(Track {
                quantity: "time stuck".into(),
                unit: "%".into(),
                curves: vec![LogCurve::line(
                    format!(
                        "|bit speed| < {}",
                        shown.qs(crate::risk::STUCK_SPEED, "rad/s", 2)
                    ),
                    0,
                    stuck,
                )],
            });
        }
        let bins: Vec<(f64, f64)> = log
            .bins
            .iter()
            .map(|b: &Bin| (b.top * depth_scale, b.bottom * depth_scale))
            .collect();
        let bin = interval_label(log.interval, shown);
        DepthLogFigure {
            title: format!(
                "{}: drilling log, {} MD in {} bins of {bin}, {}",
                case.title(shown),
                shown.range(log.start(), log.end(), "m", 3),
                log.bins.len(),
                crate::shown::span(log.span.0, log.span.1),
            ),
            depth_quantity: log.source.quantity().into(),
            depth_unit,
            bin,
            bins,
            tracks,
        }
    }

    pub fn draw(&self, path: &Path) -> Result<(), String> {
        let e = err(path);
        let (width, title_h, track_h) = (1800u32, 40u32, 1000u32);
        let root = BitMapBackend::new(path, (width, title_h + track_h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (title, rest) = root.split_vertically(title_h);
        title
            .draw(&Text::new(self.title.clone(), (12, 10), (FONT, 18)))
            .map_err(|x| e(x.to_string()))?;
        // The first track is wider by the depth axis' labels, so all plot areas match.
        let depth_axis = 100u32;
        let track_w = (width - depth_axis) / self.tracks.len().max(1) as u32;
        let (first, others) = rest.split_horizontally(depth_axis + track_w);
        let mut cells = vec![first];
        cells.extend(others.split_evenly((1, self.tracks.len().max(2) - 1)));
        // One legend height under every track, so that their depth scales line up.
        let entries = self
            .tracks
            .iter()
            .map(|t| {
                t.curves
                    .iter()
                    .map(|c| c.name.lines().count())
                    .sum::<usize>()
            })
            .max()
            .unwrap_or(0);
        let legend_h = 26 + 18 * entries as u32;
        for (k, (cell, track)) in cells.iter().zip(&self.tracks).enumerate() {
            self.draw_track(cell, track, k == 0, legend_h)
                .map_err(|x| e(x.to_string()))?;
        }
        root.present().map_err(|x| e(x.to_string()))
    }

    fn draw_track<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        track: &Track,
        first: bool,
        legend_h: u32,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (plot, legend) = area.split_vertically(area.dim_in_pixel().1 - legend_h);
        let values: Vec<f64> = track
            .curves
            .iter()
            .flat_map(|c| c.values.iter().flat_map(|v| [v.0, v.1]))
            .chain(std::iter::once(0.0))
            .collect();
        let (lo, hi) = match range(&values) {
            (lo, hi) if hi - lo < 1e-9 * lo.abs().max(hi.abs()).max(1.0) => (0.0, 1.0),
            span => span,
        };
        // From 0, as a log's tracks are read, unless a value lies below it (a bit turning back).
        let least = values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::min);
        let lo = if least >= 0.0 { 0.0 } else { lo };
        // Depth down the page: the chart's y is −MD.
        let d0 = self.bins.first().map_or(0.0, |b| b.0);
        let d1 = self.bins.last().map_or(1.0, |b| b.1);
        let pad = 0.01 * (d1 - d0).max(1e-9);
        let mut chart = ChartBuilder::on(&plot)
            .margin_left(6)
            .margin_right(18)
            .margin_top(6)
            .caption(track.axis_label(), (FONT, 16))
            .x_label_area_size(30)
            .y_label_area_size(if first { 100 } else { 8 })
            .build_cartesian_2d(lo..hi, -(d1 + pad)..-(d0 - pad))?;
        let x_decimals = tick_decimals(lo, hi);
        let y_decimals = tick_decimals(d0, d1) + 1;
        let x_tick = |v: &f64| tick_label(*v, x_decimals);
        let y_tick = |v: &f64| tick_label(-*v, y_decimals);
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(5)
            .y_labels(16)
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .light_line_style(TRANSPARENT);
        if first {
            mesh.y_desc(self.depth_label());
        } else {
            mesh.y_label_formatter(&|_| String::new());
        }
        mesh.draw()?;
        for curve in &track.curves {
            match curve.style {
                Style::Band(color) => {
                    let shade = COLORS[color].mix(0.22).filled();
                    chart.draw_series(
                        curve
                            .values
                            .iter()
                            .zip(&self.bins)
                            .filter(|(v, _)| v.0.is_finite() && v.1.is_finite())
                            .map(|(v, b)| Rectangle::new([(v.0, -b.0), (v.1, -b.1)], shade)),
                    )?;
                }
                Style::Level => {
                    let v = curve.values.first().map_or(0.0, |v| v.0);
                    chart.draw_series(DashedLineSeries::new(
                        [(v, -(d0 - pad)), (v, -(d1 + pad))],
                        6,
                        5,
                        RGBColor(150, 150, 150).stroke_width(1),
                    ))?;
                }
                Style::Line(_) | Style::SetPoint => {
                    for piece in steps(&curve.values, &self.bins) {
                        if curve.style == Style::SetPoint {
                            chart.draw_series(DashedLineSeries::new(
                                piece,
                                8,
                                5,
                                BLACK.stroke_width(2),
                            ))?;
                        } else {
                            chart.draw_series(LineSeries::new(
                                piece,
                                color_of(curve.style).stroke_width(2),
                            ))?;
                        }
                    }
                }
            }
        }
        let zero = track
            .curves
            .iter()
            .filter(|c| matches!(c.style, Style::Line(_)))
            .all(|c| c.values.iter().all(|v| v.0 == 0.0 || v.0.is_nan()));
        if zero {
            // said, so that an empty-looking track reads as a measured 0, not a failure
            let (w, _) = plot.dim_in_pixel();
            plot.draw(&Text::new(
                "0 in every bin",
                (w as i32 / 2 - 30, 60),
                (FONT, 14).into_font().color(&RGBColor(80, 80, 80)),
            ))?;
        }
        draw_legend(&legend, track, if first { 108 } else { 14 })
    }
}

/// A line's colour (a band's too).
fn color_of(style: Style) -> RGBColor {
    match style {
        Style::Line(c) | Style::Band(c) => COLORS[c % COLORS.len()],
        Style::SetPoint => BLACK,
        Style::Level => RGBColor(150, 150, 150),
    }
}

/// A curve's values as steps down the bins, (value, −MD): each bin's value from its top to
/// its bottom; a bin without a value breaks the line.
fn steps(values: &[(f64, f64)], bins: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut pieces = vec![Vec::new()];
    for (v, b) in values.iter().zip(bins) {
        if v.0.is_finite() {
            let piece = pieces.last_mut().expect("one piece at least");
            piece.push((v.0, -b.0));
            piece.push((v.0, -b.1));
        } else if !pieces.last().is_some_and(Vec::is_empty) {
            pieces.push(Vec::new());
        }
    }
    pieces.retain(|p| !p.is_empty());
    pieces
}

/// The track's legend under it, one entry a line (or more, at the name's line breaks): a
/// sample of the curve and its name.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    track: &Track,
    x: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut y = 18;
    for curve in track.curves.iter().filter(|c| !c.name.is_empty()) {
        match curve.style {
            Style::Band(c) => {
                area.draw(&Rectangle::new(
                    [(x, y - 6), (x + 26, y + 6)],
                    COLORS[c].mix(0.22).filled(),
                ))?;
            }
            Style::Line(_) => {
                area.draw(&PathElement::new(
                    vec![(x, y), (x + 26, y)],
                    color_of(curve.style).stroke_width(3),
                ))?;
            }
            Style::SetPoint | Style::Level => {
                for dx in [0, 14] {
                    area.draw(&PathElement::new(
                        vec![(x + dx, y), (x + dx + 8, y)],
                        color_of(curve.style).stroke_width(2),
                    ))?;
                }
            }
        }
        let mut name = curve.name.clone();
        if curve.style == Style::Level {
            let levels: Vec<String> = track
                .curves
                .iter()
                .filter(|c| c.style == Style::Level)
                .filter_map(|c| c.values.first().map(|v| format!("{}", v.0)))
                .collect();
            name = format!("{name} {}", levels.join(", "));
        }
        for line in name.lines() {
            area.draw(&Text::new(line.to_string(), (x + 34, y - 8), (FONT, 13)))?;
            y += 18;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::depth_log::DepthSource;
    use crate::risk::Stats;

    /// Three 5 mm bins from 4345.200 m, at 20, 10 and 20 m/h, the bit at 18 to 20 rad/s.
    fn log() -> DepthLog {
        let mut t = 0.0;
        let bins = [20.0, 10.0, 20.0]
            .iter()
            .enumerate()
            .map(|(k, rop)| {
                let time = 0.005 / (rop / 3600.0);
                let mut stats = vec![Stats::default(); 3];
                for v in [1e5, 1.02e5] {
                    stats[0].offer(v);
                }
                for v in [18.0, 20.0] {
                    stats[1].offer(v);
                }
                for v in [7.8e3, 8.0e3] {
                    stats[2].offer(v);
                }
                let bin = Bin {
                    top: 4345.2 + 0.005 * k as f64,
                    bottom: 4345.205 + 0.005 * k as f64,
                    entered: t,
                    left: t + time,
                    stats,
                    records: 2,
                };
                t += time;
                bin
            })
            .collect();
        DepthLog {
            source: DepthSource::HoleDepth("bitrock.hole_depth".into()),
            interval: 0.005,
            automatic: true,
            channels: vec!["wob", "bit_speed", "surface_torque"],
            bins,
            span: (0.0, t),
        }
    }

    fn case() -> Case {
        Case {
            name: "septimus-horizontal".into(),
            speed_setpoints: vec![5.2],
            wob_setpoints: vec![1e5],
            ..Default::default()
        }
    }

    #[test]
    fn the_log_says_its_bin_and_every_axis_has_a_unit_in_the_system_shown() {
        let figure = DepthLogFigure::of(&log(), &case(), Shown::default());
        assert!(
            figure
                .title
                .contains("drilling log, 4345.200–4345.215 m MD in 3 bins of 0.005 m"),
            "{}",
            figure.title
        );
        assert_eq!(
            figure.depth_label(),
            "bit depth on bottom, MD [m], bins of 0.005 m"
        );
        let labels = figure.axis_labels();
        assert_eq!(
            labels,
            [
                "bit depth on bottom, MD [m]",
                "ROP [m/h]",
                "WOB [kN]",
                "rotary speed [rad/s]",
                "torque [kN·m]",
                "stick-slip severity [1]",
                "time stuck [%]"
            ]
        );
        // ROP per bin, in m/h; the bit's band 18–20 rad/s.
        let rop: Vec<f64> = figure.tracks[0].curves[0]
            .values
            .iter()
            .map(|v| v.0)
            .collect();
        for (got, want) in rop.iter().zip([20.0, 10.0, 20.0]) {
            assert!((got - want).abs() < 1e-9, "{rop:?}");
        }
        let band = &figure.tracks[2].curves[0];
        assert_eq!(band.style, Style::Band(0));
        assert_eq!(band.values[1], (18.0, 20.0));
        // In field units: ft, ft/h, klbf, rpm, the bin in ft.
        let field = DepthLogFigure::of(&log(), &case(), Shown(quantity::System::Field));
        assert_eq!(field.depth_unit, "ft");
        assert_eq!(field.bin, "0.0164 ft");
        assert_eq!(field.tracks[0].unit, "ft/h");
        assert_eq!(field.tracks[1].unit, "klbf");
        assert_eq!(field.tracks[2].unit, "rpm");
        assert!((field.bins[0].0 - 4345.2 / 0.3048).abs() < 1e-9);
    }

    #[test]
    fn a_bin_without_records_breaks_the_line() {
        let bins = [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, 4.0)];
        let values = [(1.0, 1.0), (f64::NAN, f64::NAN), (2.0, 2.0), (3.0, 3.0)];
        let pieces = steps(&values, &bins);
        assert_eq!(
            pieces,
            vec![
                vec![(1.0, -0.0), (1.0, -1.0)],
                vec![(2.0, -2.0), (2.0, -3.0), (3.0, -3.0), (3.0, -4.0)]
            ]
        );
    }
}
