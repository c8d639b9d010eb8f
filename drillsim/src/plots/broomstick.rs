//! The torque-and-drag "broomstick" (`drillsim td`): hook loads and surface torque against bit
//! depth, depth down the page, one colour per open-hole friction factor (pick-up solid,
//! slack-off dashed; the rotating and drilling hook loads, which axial friction does not
//! touch, in black and grey), the rig's readings as marks over them.

use std::path::Path;

use plotters::prelude::*;

use super::{register_font, COLORS, FONT};
use crate::friction_fit::{Channel, Reading};
use crate::shown::Shown;
use crate::torque_drag::Row;

/// What the chart shows beside the rows.
pub struct Chart<'a> {
    pub title: String,
    pub rows: &'a [Row],
    pub factors: &'a [f64],
    pub readings: &'a [Reading],
    pub shoe: Option<f64>,
    pub shown: Shown,
}

fn err(path: &Path) -> impl Fn(String) -> String + '_ {
    move |e| format!("cannot draw {}: {e}", path.display())
}

/// The axis from 0 to a little past the largest of `values`.
fn upper(values: impl Iterator<Item = f64>) -> f64 {
    let hi = values.filter(|v| v.is_finite()).fold(0.0, f64::max);
    if hi > 0.0 {
        1.08 * hi
    } else {
        1.0
    }
}

/// One panel's curve: its name, colour, dashed or not, its factor's rows (`None`: a value no
/// factor changes, drawn from the first's), and the row's value.
type Curve<'a> = (String, RGBColor, bool, Option<f64>, &'a dyn Fn(&Row) -> f64);

/// Draws the chart to `path` (PNG).
pub fn draw(path: &Path, chart: &Chart) -> Result<(), String> {
    register_font();
    let e = err(path);
    let shown = chart.shown;
    let (depth_unit, depth_k) = shown.axis("m");
    let (force_unit, force_k) = shown.axis("N");
    let (torque_unit, torque_k) = shown.axis("N.m");
    let deepest = chart.rows.iter().map(|r| r.bit_depth).fold(0.0, f64::max) * depth_k;
    let root = BitMapBackend::new(path, (1400, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let root = root
        .titled(&chart.title, (FONT, 20))
        .map_err(|x| e(x.to_string()))?;
    let (left, right) = root.split_horizontally(760);
    let grey = RGBColor(140, 140, 140);
    let pick_up = |r: &Row| r.pick_up;
    let slack_off = |r: &Row| r.slack_off;
    let rotating = |r: &Row| r.rotating;
    let drilling = |r: &Row| r.drilling;
    let off_bottom = |r: &Row| r.off_bottom_torque;
    let drilling_torque = |r: &Row| r.drilling_torque;
    let mut hook: Vec<Curve> = Vec::new();
    let mut torque: Vec<Curve> = Vec::new();
    for (k, f) in chart.factors.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        // one legend entry per factor (the solid curve's); the panel's caption says which
        // line is which case
        let name = format!("FF {f}");
        let f = Some(*f);
        hook.push((name.clone(), color, false, f, &pick_up));
        hook.push((String::new(), color, true, f, &slack_off));
        torque.push((name, color, false, f, &off_bottom));
        torque.push((String::new(), color, true, f, &drilling_torque));
    }
    hook.push(("rotating off bottom".into(), BLACK, false, None, &rotating));
    hook.push(("drilling".into(), grey, false, None, &drilling));
    let panels = [
        (
            left,
            "hook load",
            "solid pick-up, dashed slack-off",
            force_unit,
            force_k,
            hook,
            [Channel::PickUp, Channel::SlackOff, Channel::Rotating].as_slice(),
        ),
        (
            right,
            "surface torque",
            "solid off bottom, dashed drilling",
            torque_unit,
            torque_k,
            torque,
            [Channel::Torque].as_slice(),
        ),
    ];
    for (area, name, key, unit, k, curves, channels) in panels {
        // a rotating curve does not depend on the factor: draw the first factor's
        let rows_of = |f: f64| chart.rows.iter().filter(move |r| r.friction == f);
        let lo = chart
            .rows
            .iter()
            .flat_map(|r| [r.slack_off, r.pick_up, r.rotating])
            .filter(|v| v.is_finite())
            .fold(0.0, f64::min);
        let hi = upper(
            chart
                .rows
                .iter()
                .flat_map(|r| curves.iter().map(|c| (c.4)(r)))
                .chain(chart.readings.iter().flat_map(|r| {
                    r.values
                        .iter()
                        .filter(|(c, _)| channels.contains(c))
                        .map(|(_, v)| *v)
                })),
        );
        let lo = if channels.contains(&Channel::Torque) {
            0.0
        } else {
            lo * 1.08
        };
        let mut c = ChartBuilder::on(&area)
            .margin(12)
            .margin_right(28) // room for the last tick's label
            .caption(format!("{name} [{unit}]: {key}"), (FONT, 17))
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(lo * k..hi * k, deepest..0.0)
            .map_err(|x| e(x.to_string()))?;
        c.configure_mesh()
            .x_desc(format!("{name} [{unit}]"))
            .y_desc(format!("bit depth, MD [{depth_unit}]"))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        if let Some(shoe) = chart.shoe {
            let y = shoe * depth_k;
            let brown = RGBColor(140, 81, 10);
            c.draw_series(DashedLineSeries::new(
                [(lo * k, y), (hi * k, y)],
                4,
                4,
                brown.stroke_width(2),
            ))
            .map_err(|x| e(x.to_string()))?
            .label(format!("casing shoe {}", shown.q(shoe, "m", 0)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], brown));
        }
        for (label, color, dashed, factor, value) in &curves {
            let factor = factor.unwrap_or(chart.factors[0]);
            let points: Vec<(f64, f64)> = rows_of(factor)
                .map(|r| (value(r) * k, r.bit_depth * depth_k))
                .filter(|p| p.0.is_finite())
                .collect();
            if points.is_empty() {
                continue;
            }
            let style = color.stroke_width(2);
            let color = *color;
            let series = if *dashed {
                c.draw_series(DashedLineSeries::new(points, 8, 5, style))
            } else {
                c.draw_series(LineSeries::new(points, style))
            }
            .map_err(|x| e(x.to_string()))?;
            if !label.is_empty() {
                series
                    .label(label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
            }
        }
        for (n, channel) in channels.iter().enumerate() {
            let marks: Vec<(f64, f64)> = chart
                .readings
                .iter()
                .flat_map(|r| {
                    r.values
                        .iter()
                        .filter(move |(ch, _)| ch == channel)
                        .map(move |(_, v)| (v * k, r.bit_depth * depth_k))
                })
                .collect();
            if marks.is_empty() {
                continue;
            }
            let shade = [BLACK, RGBColor(90, 90, 90), RGBColor(170, 0, 120)][n % 3];
            c.draw_series(
                marks
                    .iter()
                    .map(|&p| Circle::new(p, 4, shade.stroke_width(2))),
            )
            .map_err(|x| e(x.to_string()))?
            .label(format!("measured {}", channel.name()))
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, shade.stroke_width(2)));
        }
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(|x| e(x.to_string()))?;
    }
    root.present().map_err(|x| e(x.to_string()))
}

/// A tick label with as many decimals as a round axis needs: 500, 2.5.
fn tick(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        format!("{v:.0}")
    } else {
        format!("{v}")
    }
}
