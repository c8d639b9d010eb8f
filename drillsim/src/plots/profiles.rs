//! The depth profiles (profiles.png): quantities against measured depth, depth increasing
//! down the page as drilling engineers draw them. The top row spans the whole string, surface
//! to bit: effective tension (compression negative) with the sinusoidal and helical buckling
//! limits over the compression zone, torque, side force per unit length and rotary speed. The
//! bottom row zooms into the BHA: its tension, lateral displacement beside the clearance,
//! bending stress and wall contact force per body (the string unit is a soft string: it has no
//! lateral motion or bending to show). Each panel shows the last snapshot and, shaded, the
//! range the snapshots of the summary's window span.

use std::path::Path;

use plotters::prelude::*;

use super::time_panels::{tick_decimals, tick_label};
use super::{err, range, Case, COLORS, FONT};
use crate::profiles::{Layout, Line, Part, Quantity};
use crate::shown::Shown;

/// The depth axis' quantity.
pub const DEPTH_AXIS: &str = "measured depth";

/// What a curve of a depth panel is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// The last snapshot.
    Last,
    /// The smallest and largest value over the window's snapshots (drawn as a shaded band).
    Least,
    Most,
    /// The buckling limits (dashed).
    Sinusoidal,
    Helical,
    /// The clearance the BHA's centre can move in (dotted).
    Clearance,
}

/// One curve: (value in the panel's unit, MD in the figure's unit), by increasing MD.
#[derive(Debug, Clone)]
pub struct DepthCurve {
    pub style: Style,
    pub points: Vec<(f64, f64)>,
}

#[derive(Debug, Clone)]
pub struct DepthPanel {
    pub quantity: String,
    pub unit: String,
    pub curves: Vec<DepthCurve>,
    /// Said under the panel's caption (what is drawn where, what is not).
    pub note: Option<String>,
    /// The MD span it draws, top and bottom, in the figure's unit.
    pub depth: (f64, f64),
}

impl DepthPanel {
    pub fn axis_label(&self) -> String {
        format!("{} [{}]", self.quantity, self.unit)
    }

    pub fn curve(&self, style: Style) -> Option<&DepthCurve> {
        self.curves.iter().find(|c| c.style == style)
    }
}

/// The figure: its title, the depth unit, the string's row and the BHA's row.
#[derive(Debug, Clone)]
pub struct ProfileFigure {
    pub title: String,
    pub depth_unit: String,
    pub rows: Vec<Vec<DepthPanel>>,
    /// The legend's entries, each a style and what it is.
    pub legend: Vec<(Style, String)>,
}

impl ProfileFigure {
    pub fn depth_label(&self) -> String {
        format!("{DEPTH_AXIS} [{}]", self.depth_unit)
    }

    /// Every axis' label: the depth axis and each panel's quantity.
    #[cfg(test)]
    pub fn axis_labels(&self) -> Vec<String> {
        std::iter::once(self.depth_label())
            .chain(self.rows.iter().flatten().map(DepthPanel::axis_label))
            .collect()
    }

    /// The profiles of `lines` (profiles.csv from the window's start on): the last snapshot,
    /// and the range over those at or after `t_end − window`.
    pub fn of(
        lines: &[Line],
        layout: &Layout,
        case: &Case,
        shown: Shown,
    ) -> Result<ProfileFigure, String> {
        let last_time = lines
            .iter()
            .map(|l| l.time)
            .fold(f64::NEG_INFINITY, f64::max);
        if !last_time.is_finite() {
            return Err("profiles.csv holds no snapshot".into());
        }
        let window_start = last_time - case.window;
        let in_window: Vec<&Line> = lines
            .iter()
            .filter(|l| l.time >= window_start - 1e-9)
            .collect();
        let mut times: Vec<f64> = in_window.iter().map(|l| l.time).collect();
        times.dedup();
        let snapshots = times.len();
        let (depth_unit, depth_scale) = shown.axis("m");
        let (force_unit, force_scale) = shown.axis("N");
        let (torque_unit, torque_scale) = shown.axis("N.m");
        let (speed_unit, speed_scale) = shown.axis("rad/s");
        let (stress_unit, stress_scale) = shown.axis("Pa");
        let small = shown.0.small_length();
        let md = |m: f64| m * depth_scale;

        // A quantity's value on a line, in SI, where that part has it.
        type Pick = fn(&Line) -> Option<f64>;
        let finite = |v: f64| v.is_finite().then_some(v);
        let tension: Pick = |l| match l.part {
            Part::Segment => Some(l.get(Quantity::Tension)),
            Part::Joint => Some(-l.get(Quantity::Compression)),
            Part::Body => None,
        };
        let torque: Pick = |l| match l.part {
            Part::Segment | Part::Joint => Some(l.torque_sign * l.get(Quantity::Torque)),
            Part::Body => None,
        };
        // The string's segments only: the BHA's contact is at its bodies and stabilisers,
        // drawn per body in the BHA's row.
        let side_per_length: Pick =
            |l| (l.part == Part::Segment).then(|| l.get(Quantity::SideForce) / l.length);
        let speed: Pick = |l| match l.part {
            Part::Segment | Part::Body => Some(l.get(Quantity::Speed)),
            Part::Joint => None,
        };
        let lateral: Pick =
            |l| (l.part == Part::Body).then(|| l.get(Quantity::LateralDisplacement));
        let bending: Pick = |l| (l.part == Part::Joint).then(|| l.get(Quantity::BendingStress));
        let contact: Pick = |l| (l.part == Part::Body).then(|| l.get(Quantity::SideForce));

        // The last snapshot and the window's range of one quantity over the parts `keep`
        // allows, scaled: (last, least, most) by increasing MD.
        let profile = |pick: Pick, scale: f64, keep: &dyn Fn(&Line) -> bool| {
            let mut last: Vec<(f64, f64)> = lines
                .iter()
                .filter(|l| l.time == last_time && keep(l))
                .filter_map(|l| pick(l).and_then(finite).map(|v| (v * scale, md(l.md))))
                .collect();
            last.sort_by(|a, b| a.1.total_cmp(&b.1));
            let mut spans: Vec<(f64, f64, f64)> = Vec::new();
            for l in in_window.iter().filter(|l| keep(l)) {
                let Some(v) = pick(l).and_then(finite) else {
                    continue;
                };
                let (v, d) = (v * scale, md(l.md));
                match spans.iter_mut().find(|s| s.2 == d) {
                    Some(s) => {
                        s.0 = s.0.min(v);
                        s.1 = s.1.max(v);
                    }
                    None => spans.push((v, v, d)),
                }
            }
            spans.sort_by(|a, b| a.2.total_cmp(&b.2));
            let least = spans.iter().map(|s| (s.0, s.2)).collect::<Vec<_>>();
            let most = spans.iter().map(|s| (s.1, s.2)).collect::<Vec<_>>();
            vec![
                DepthCurve {
                    style: Style::Least,
                    points: least,
                },
                DepthCurve {
                    style: Style::Most,
                    points: most,
                },
                DepthCurve {
                    style: Style::Last,
                    points: last,
                },
            ]
        };
        let everywhere = |_: &Line| true;
        let bha_top = layout.string_bottom_md;
        let in_bha = |l: &Line| l.md >= bha_top - 1e-9;
        let whole = (0.0, md(layout.bit_md));
        let bha = (md(bha_top), md(layout.bit_md));

        // Tension over the whole string, the buckling limits where it is in compression.
        let mut tension_curves = profile(tension, force_scale, &everywhere);
        let least_tension = tension_curves[0].points.clone();
        let (limits, vertical) = buckling_limits(layout, &least_tension, force_scale, depth_scale);
        let limits_note = if limits.is_empty() {
            "in tension throughout the window: no buckling limit reached".to_string()
        } else if vertical {
            "dashed: buckling limits where in compression (0 where the hole is vertical)".into()
        } else {
            "dashed: buckling limits where in compression".to_string()
        };
        tension_curves.extend(limits);
        let clipped = clip_limits(&mut tension_curves);
        let limits_note = if clipped {
            format!("{limits_note}; beyond 2.5 × the largest compression: at the edge")
        } else {
            limits_note
        };
        let per_length_unit = format!("{force_unit}/{depth_unit}");
        let string_row = vec![
            DepthPanel {
                quantity: "effective tension".into(),
                unit: force_unit.clone(),
                curves: tension_curves,
                note: Some(limits_note),
                depth: whole,
            },
            DepthPanel {
                quantity: "torque".into(),
                unit: torque_unit.clone(),
                curves: profile(torque, torque_scale, &everywhere),
                note: None,
                depth: whole,
            },
            DepthPanel {
                quantity: "side force per length".into(),
                unit: per_length_unit,
                curves: profile(side_per_length, force_scale / depth_scale, &everywhere),
                note: Some("string: each segment's wall force over its length".into()),
                depth: whole,
            },
            DepthPanel {
                quantity: "rotary speed".into(),
                unit: speed_unit,
                curves: profile(speed, speed_scale, &everywhere),
                note: None,
                depth: whole,
            },
        ];
        let mut lateral_curves = profile(lateral, small.from_si(1.0), &everywhere);
        if let Some(hole) = &case.hole {
            let clearance: Vec<(f64, f64)> = layout
                .places
                .iter()
                .filter(|p| p.part == Part::Body)
                .filter_map(|p| {
                    hole.clearance(layout.bit_md - p.md())
                        .map(|c| (small.from_si(c), md(p.md())))
                })
                .rev()
                .collect();
            lateral_curves.push(DepthCurve {
                style: Style::Clearance,
                points: clearance,
            });
        }
        let mut bha_tension = profile(tension, force_scale, &in_bha);
        let (bha_limits, _) =
            buckling_limits(layout, &bha_tension[0].points, force_scale, depth_scale);
        bha_tension.extend(bha_limits.into_iter().map(|mut c| {
            c.points.retain(|p| p.1 >= bha.0 - 1e-9);
            c
        }));
        let bha_clipped = clip_limits(&mut bha_tension);
        let bha_row = vec![
            DepthPanel {
                quantity: "BHA effective tension".into(),
                unit: force_unit.clone(),
                curves: bha_tension,
                note: bha_clipped
                    .then(|| "limits beyond 2.5 × the largest compression: at the edge".into()),
                depth: bha,
            },
            DepthPanel {
                quantity: "BHA lateral displacement".into(),
                unit: small.name.to_string(),
                curves: lateral_curves,
                note: Some("from the hole axis; dotted: the clearance".into()),
                depth: bha,
            },
            DepthPanel {
                quantity: "BHA bending stress".into(),
                unit: crate::shown::label(&stress_unit),
                curves: profile(bending, stress_scale, &everywhere),
                note: None,
                depth: bha,
            },
            DepthPanel {
                quantity: "BHA wall contact force per body".into(),
                unit: force_unit,
                curves: profile(contact, force_scale, &everywhere),
                note: None,
                depth: bha,
            },
        ];
        // Without a BHA in the run (`--skip bha`) there is nothing to zoom into.
        let has_bha = lines.iter().any(|l| l.part != Part::Segment);
        let mut rows = if has_bha {
            vec![string_row, bha_row]
        } else {
            vec![string_row]
        };
        for panel in rows.iter_mut().flatten() {
            let zero = panel
                .curves
                .iter()
                .filter(|c| matches!(c.style, Style::Last | Style::Least | Style::Most))
                .all(|c| c.points.iter().all(|p| p.0 == 0.0));
            let any = panel.curves.iter().any(|c| !c.points.is_empty());
            if zero && any {
                // said, so that an empty-looking panel reads as a measured 0, not a failure
                panel.note = Some(match panel.note.take() {
                    Some(note) => format!("0 throughout the window; {note}"),
                    None => "0 throughout the window".into(),
                });
            }
        }
        let span = crate::shown::span(times.first().copied().unwrap_or(last_time), last_time);
        Ok(ProfileFigure {
            title: format!(
                "{}: depth profiles at t = {last_time:.1} s",
                case.title(shown)
            ),
            depth_unit,
            rows,
            legend: vec![
                (Style::Last, format!("at t = {last_time:.1} s")),
                (
                    Style::Least,
                    format!("range over the summary's window ({span}, {snapshots} snapshots)"),
                ),
                (
                    Style::Sinusoidal,
                    "sinusoidal buckling (Dawson–Paslay)".into(),
                ),
                (
                    Style::Helical,
                    "helical buckling (Chen–Lin–Cheatham)".into(),
                ),
                (Style::Clearance, "clearance".into()),
            ]
            .into_iter()
            .filter(|(style, _)| has_bha || *style != Style::Clearance)
            .collect(),
        })
    }

    pub fn draw(&self, path: &Path) -> Result<(), String> {
        let e = err(path);
        let (width, title_h, legend_h) = (1800u32, 40u32, 34u32);
        let row_h = [760u32, if self.rows.len() > 1 { 560 } else { 0 }];
        let root = BitMapBackend::new(path, (width, title_h + legend_h + row_h[0] + row_h[1]))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (title, rest) = root.split_vertically(title_h);
        title
            .draw(&Text::new(self.title.clone(), (12, 10), (FONT, 19)))
            .map_err(|x| e(x.to_string()))?;
        let (legend, rest) = rest.split_vertically(legend_h);
        self.draw_legend(&legend).map_err(|x| e(x.to_string()))?;
        let (top, bottom) = rest.split_vertically(row_h[0]);
        for (row, area) in self.rows.iter().zip([top, bottom]) {
            let cells = area.split_evenly((1, row.len().max(1)));
            for (k, (cell, panel)) in cells.iter().zip(row).enumerate() {
                self.draw_panel(cell, panel, k == 0)
                    .map_err(|x| e(x.to_string()))?;
            }
        }
        root.present().map_err(|x| e(x.to_string()))
    }

    fn draw_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let mut x = 14;
        for (style, text) in &self.legend {
            let y = 16;
            match style {
                Style::Least | Style::Most => {
                    area.draw(&Rectangle::new(
                        [(x, y - 7), (x + 28, y + 7)],
                        band_color().filled(),
                    ))?;
                }
                _ => dashes(area, style_color(*style), *style, (x, y), 28)?,
            }
            area.draw(&Text::new(text.clone(), (x + 34, y - 8), (FONT, 14)))?;
            x += 44 + 8 * text.chars().count() as i32;
        }
        Ok(())
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        panel: &DepthPanel,
        first: bool,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let values: Vec<f64> = panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0))
            .chain(std::iter::once(0.0))
            .collect();
        let (lo, hi) = match range(&values) {
            // all 0 (no wall contact in a vertical hole): a unit span, not one of rounding
            (lo, hi) if hi - lo < 1e-9 * lo.abs().max(hi.abs()).max(1.0) => (-1.0, 1.0),
            span => span,
        };
        // Depth down the page: the chart's y is −MD.
        let (d0, d1) = panel.depth;
        let pad = 0.01 * (d1 - d0).max(1e-9);
        let caption = panel.axis_label();
        let mut chart = ChartBuilder::on(area)
            .margin_left(6)
            .margin_right(18)
            .margin_top(6)
            .margin_bottom(6)
            .caption(caption, (FONT, 16))
            .x_label_area_size(if panel.note.is_some() { 50 } else { 30 })
            .y_label_area_size(if first { 78 } else { 56 })
            .build_cartesian_2d(lo..hi, -(d1 + pad)..-(d0 - pad))?;
        let x_decimals = tick_decimals(lo, hi);
        let y_decimals = tick_decimals(d0, d1).min(1);
        let x_tick = |v: &f64| tick_label(*v, x_decimals);
        let y_tick = |v: &f64| tick_label(-*v, y_decimals);
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(6)
            .y_labels(12)
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14));
        if first {
            mesh.y_desc(self.depth_label());
        }
        mesh.draw()?;
        // zero force or torque: where tension turns to compression
        chart.draw_series(LineSeries::new(
            [(0.0, -(d1 + pad)), (0.0, -(d0 - pad))],
            RGBColor(150, 150, 150),
        ))?;
        if let (Some(least), Some(most)) = (panel.curve(Style::Least), panel.curve(Style::Most)) {
            if least.points.len() >= 2 {
                let band: Vec<(f64, f64)> = least
                    .points
                    .iter()
                    .chain(most.points.iter().rev())
                    .map(|&(v, d)| (v, -d))
                    .collect();
                chart.draw_series(std::iter::once(Polygon::new(band, band_color().filled())))?;
            }
        }
        for curve in &panel.curves {
            let points: Vec<(f64, f64)> = curve.points.iter().map(|&(v, d)| (v, -d)).collect();
            let color = style_color(curve.style);
            match curve.style {
                Style::Least | Style::Most => {}
                Style::Last => {
                    chart.draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))?;
                    chart.draw_series(points.iter().map(|&p| Circle::new(p, 2, color.filled())))?;
                }
                Style::Sinusoidal | Style::Helical => {
                    // Each stretch of compression its own piece: a gap in MD breaks the line.
                    for piece in pieces(&curve.points) {
                        let piece: Vec<(f64, f64)> = piece.iter().map(|&(v, d)| (v, -d)).collect();
                        chart.draw_series(DashedLineSeries::new(
                            piece,
                            9,
                            5,
                            color.stroke_width(2),
                        ))?;
                    }
                }
                Style::Clearance => {
                    chart.draw_series(DashedLineSeries::new(
                        points,
                        3,
                        4,
                        color.stroke_width(2),
                    ))?;
                }
            }
        }
        if let Some(note) = &panel.note {
            let (w, h) = area.dim_in_pixel();
            let _ = w;
            area.draw(&Text::new(
                note.clone(),
                (if first { 84 } else { 62 }, h as i32 - 16),
                (FONT, 12).into_font().color(&RGBColor(80, 80, 80)),
            ))?;
        }
        Ok(())
    }
}

/// The buckling limits as negative tension (compression) at every place with a pipe where
/// `least` (the least tension by MD, in the figure's units) is below zero; and whether any of
/// them lies in a vertical stretch (where the limits are 0).
fn buckling_limits(
    layout: &Layout,
    least: &[(f64, f64)],
    force_scale: f64,
    depth_scale: f64,
) -> (Vec<DepthCurve>, bool) {
    let compressed = |md: f64| interpolate(least, md).is_some_and(|t| t < 0.0);
    let mut places: Vec<_> = layout
        .places
        .iter()
        .filter_map(|p| {
            p.pipe.map(|pipe| {
                (
                    p.md() * depth_scale,
                    (p.md_top * depth_scale, p.md_bottom * depth_scale),
                    pipe,
                )
            })
        })
        .collect();
    places.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut sinusoidal = Vec::new();
    let mut helical = Vec::new();
    let mut vertical = false;
    let mut previous_in = false;
    for (md, (top, bottom), pipe) in places {
        if compressed(md) {
            if !previous_in && !sinusoidal.is_empty() {
                // a NaN point breaks the line between stretches of compression
                sinusoidal.push((f64::NAN, md));
                helical.push((f64::NAN, md));
            }
            vertical |= pipe.inclination.sin() < 0.02;
            // the place's limit over its whole span: a step where the pipe changes
            let (fs, fh) = (
                -pipe.sinusoidal() * force_scale,
                -pipe.helical() * force_scale,
            );
            sinusoidal.extend([(fs, top), (fs, bottom)]);
            helical.extend([(fh, top), (fh, bottom)]);
            previous_in = true;
        } else {
            previous_in = false;
        }
    }
    if sinusoidal.is_empty() {
        return (Vec::new(), false);
    }
    (
        vec![
            DepthCurve {
                style: Style::Sinusoidal,
                points: sinusoidal,
            },
            DepthCurve {
                style: Style::Helical,
                points: helical,
            },
        ],
        vertical,
    )
}

/// Keeps the tension panel's scale on its data: a buckling limit more than 2.5 times the
/// largest compression away is drawn at that bound (else the HWDP's or the collars' limits,
/// hundreds of kN, squeeze the pipe's tension and its limit into a few pixels). Whether any
/// was.
fn clip_limits(curves: &mut [DepthCurve]) -> bool {
    let compression = curves
        .iter()
        .filter(|c| matches!(c.style, Style::Last | Style::Least | Style::Most))
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::min);
    let floor = 2.5 * compression;
    let mut clipped = false;
    for c in curves
        .iter_mut()
        .filter(|c| matches!(c.style, Style::Sinusoidal | Style::Helical))
    {
        for p in &mut c.points {
            if p.0 < floor {
                p.0 = floor;
                clipped = true;
            }
        }
    }
    clipped
}

/// `points` (value, md) by increasing MD, linearly between them; `None` outside.
fn interpolate(points: &[(f64, f64)], md: f64) -> Option<f64> {
    let first = points.first()?;
    let last = points.last()?;
    if md < first.1 - 1e-9 || md > last.1 + 1e-9 {
        return None;
    }
    let k = points
        .iter()
        .position(|p| p.1 >= md)
        .unwrap_or(points.len() - 1);
    if k == 0 {
        return Some(first.0);
    }
    let (a, b) = (points[k - 1], points[k]);
    let f = if b.1 > a.1 {
        (md - a.1) / (b.1 - a.1)
    } else {
        1.0
    };
    Some(a.0 + f * (b.0 - a.0))
}

/// The stretches of a curve between its NaN breaks.
fn pieces(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|p| !p.0.is_finite())
        .filter(|s| !s.is_empty())
        .map(<[(f64, f64)]>::to_vec)
        .collect()
}

fn band_color() -> RGBAColor {
    COLORS[0].mix(0.22)
}

fn style_color(style: Style) -> RGBColor {
    match style {
        Style::Last | Style::Least | Style::Most => COLORS[0],
        Style::Sinusoidal => COLORS[4],
        Style::Helical => COLORS[1],
        Style::Clearance => RGBColor(90, 90, 90),
    }
}

/// A legend's sample of a line style, `length` px from `at`.
fn dashes<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    color: RGBColor,
    style: Style,
    at: (i32, i32),
    length: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x, y) = at;
    let (dash, gap) = match style {
        Style::Sinusoidal | Style::Helical => (9, 5),
        Style::Clearance => (3, 4),
        _ => (length, 0),
    };
    let mut s = 0;
    while s < length {
        let end = (s + dash).min(length);
        area.draw(&PathElement::new(
            vec![(x + s, y), (x + end, y)],
            color.stroke_width(if style == Style::Last { 3 } else { 2 }),
        ))?;
        s = end + gap;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profiles::Place;

    fn layout() -> Layout {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let s = crate::scenario::Scenario::load(&dir.join("septimus-horizontal.toml"))
            .expect("default scenario");
        Layout::of(&s)
    }

    /// Two snapshots (1 s and 2 s) of every place: the string's tension falling 100 kN per
    /// 1000 m from 400 kN at surface (in compression below 4000 m), the BHA's joints at 50 kN
    /// compression, every other quantity 1 in SI.
    fn lines(layout: &Layout) -> Vec<Line> {
        let mut out = Vec::new();
        for time in [1.0, 2.0] {
            for p in &layout.places {
                let mut values = [f64::NAN; 7];
                let set = |values: &mut [f64; 7], q: Quantity, v: f64| {
                    values[Quantity::ALL.iter().position(|x| *x == q).unwrap()] = v;
                };
                match p.part {
                    Part::Segment => {
                        set(
                            &mut values,
                            Quantity::Tension,
                            400e3 - 100.0 * p.md() * time / 2.0,
                        );
                        set(&mut values, Quantity::Torque, 1.0);
                        set(&mut values, Quantity::SideForce, 1.0);
                        set(&mut values, Quantity::Speed, 1.0);
                    }
                    Part::Body => {
                        set(&mut values, Quantity::SideForce, 1.0);
                        set(&mut values, Quantity::Speed, 1.0);
                        set(&mut values, Quantity::LateralDisplacement, 1.0);
                    }
                    Part::Joint => {
                        set(&mut values, Quantity::Compression, 50e3);
                        set(&mut values, Quantity::Torque, 1.0);
                        set(&mut values, Quantity::BendingStress, 1.0);
                    }
                }
                out.push(Line {
                    time,
                    part: p.part,
                    index: p.index,
                    md: p.md(),
                    length: if p.part == Part::Joint {
                        f64::NAN
                    } else {
                        p.length()
                    },
                    values,
                    torque_sign: p.torque_sign,
                });
            }
        }
        out
    }

    fn case() -> Case {
        Case {
            name: "septimus-horizontal".into(),
            window: 5.0,
            ..Case::default()
        }
    }

    /// The depth axis puts segment i at its segment's MD (its centre, from the string unit's
    /// layout) in the unit system's length; every panel says its unit; depth runs down.
    #[test]
    fn segment_i_is_drawn_at_its_segments_measured_depth_and_every_panel_has_a_unit() {
        let layout = layout();
        let segments: Vec<&Place> = layout
            .places
            .iter()
            .filter(|p| p.part == Part::Segment)
            .collect();
        for (system, per_metre) in [
            (quantity::System::Si, 1.0),
            (quantity::System::Field, 1.0 / 0.3048),
        ] {
            let figure = ProfileFigure::of(&lines(&layout), &layout, &case(), Shown(system))
                .expect("planned");
            let torque = &figure.rows[0][1];
            let last = torque.curve(Style::Last).expect("last snapshot");
            // the string's segments and the BHA's joints, by increasing MD
            assert_eq!(
                last.points.len(),
                segments.len()
                    + layout
                        .places
                        .iter()
                        .filter(|p| p.part == Part::Joint)
                        .count()
            );
            for (k, seg) in segments.iter().enumerate() {
                let expected = seg.md() * per_metre;
                assert!(
                    (last.points[k].1 - expected).abs() < 1e-9 * expected.max(1.0),
                    "segment {} drawn at {} against {expected}",
                    seg.index,
                    last.points[k].1
                );
            }
            assert_eq!(figure.rows[0][0].depth.0, 0.0);
            assert!((figure.rows[0][0].depth.1 - layout.bit_md * per_metre).abs() < 1e-6);
            for label in figure.axis_labels() {
                let unit = label
                    .rsplit_once(" [")
                    .map(|(_, u)| u.trim_end_matches(']'));
                assert!(unit.is_some_and(|u| !u.is_empty()), "axis '{label}'");
            }
        }
        let field = ProfileFigure::of(
            &lines(&layout),
            &layout,
            &case(),
            Shown(quantity::System::Field),
        )
        .expect("planned");
        assert_eq!(field.depth_label(), "measured depth [ft]");
        assert_eq!(field.rows[0][0].unit, "klbf");
        assert_eq!(field.rows[0][2].unit, "klbf/ft");
        assert_eq!(field.rows[1][1].unit, "in");
        // Without the BHA's lines (`--skip bha`) the string's row alone.
        let string_only: Vec<Line> = lines(&layout)
            .into_iter()
            .filter(|l| l.part == Part::Segment)
            .collect();
        let figure = ProfileFigure::of(&string_only, &layout, &case(), Shown(quantity::System::Si))
            .expect("planned");
        assert_eq!(figure.rows.len(), 1);
    }

    /// The buckling limits are drawn only where the string is in compression (below 4000 m
    /// at the 2 s snapshot, the range's least), as compression (negative), and over the BHA
    /// (its joints at −50 kN) too; the window's range spans both snapshots.
    #[test]
    fn the_buckling_limits_lie_over_the_compression_zone_only() {
        let layout = layout();
        let figure = ProfileFigure::of(
            &lines(&layout),
            &layout,
            &case(),
            Shown(quantity::System::Si),
        )
        .expect("planned");
        let tension = &figure.rows[0][0];
        let sinusoidal = tension
            .curve(Style::Sinusoidal)
            .expect("a sinusoidal limit");
        let helical = tension.curve(Style::Helical).expect("a helical limit");
        let drawn: Vec<&(f64, f64)> = sinusoidal
            .points
            .iter()
            .filter(|p| p.0.is_finite())
            .collect();
        assert!(!drawn.is_empty());
        // whole places: a segment's span may start above 4000 m if its centre is below
        let top = drawn.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let first_compressed = layout
            .places
            .iter()
            .filter(|p| p.part == Part::Segment && 400e3 - 100.0 * p.md() < 0.0)
            .map(|p| p.md_top)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (top - first_compressed).abs() < 1e-9,
            "{top} against {first_compressed}"
        );
        // The BHA's joints at 50 kN are the largest compression: a limit beyond 2.5 × that is
        // drawn at −125 kN, the rest at its value, the helical √2 × the sinusoidal.
        let floor = -125.0;
        let mut clipped = 0;
        for (s, h) in sinusoidal.points.iter().zip(&helical.points) {
            if !s.0.is_finite() {
                continue;
            }
            assert!(s.0 < 0.0 && s.0 >= floor - 1e-9, "{s:?}");
            if h.0 > floor + 1e-9 {
                assert!((h.0 / s.0 - 2f64.sqrt()).abs() < 1e-9, "{s:?} {h:?}");
            } else {
                assert!((h.0 - floor).abs() < 1e-9, "{h:?}");
                clipped += 1;
            }
        }
        assert!(
            clipped > 0,
            "the collars' limits (361 kN) are beyond 125 kN"
        );
        assert!(tension
            .note
            .as_deref()
            .unwrap_or("")
            .contains("at the edge"));
        let least = tension.curve(Style::Least).expect("range");
        let most = tension.curve(Style::Most).expect("range");
        let (a, b) = (least.points[3], most.points[3]);
        assert!((b.0 - a.0 - 0.1 * 0.5 * a.1).abs() < 1e-6, "{a:?} {b:?}");
    }
}
