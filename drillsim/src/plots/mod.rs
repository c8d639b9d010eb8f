//! PNG plots of a run (plotters, bitmap backend). Text uses DejaVu Sans compiled in from the
//! `dejavu` crate (Bitstream Vera licence) through plotters' `ab_glyph` feature, so plots have
//! labels on a machine without any fonts or fontconfig. Each plot is drawn only when the units
//! that ran provide its signals; each is first planned ([`plan`]: its curves, axes and titles)
//! and then drawn, so what the axes say is checked without reading pixels.

pub mod broomstick;
mod depth_log;
mod orbits;
mod overlay;
mod profiles;
mod spectrum;
mod stability_map;
mod time_panels;
mod trajectory;

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;

use master::Results;

pub use depth_log::DepthLogFigure;
pub use orbits::OrbitFigure;
pub use overlay::overlay;
pub use profiles::ProfileFigure;
pub use stability_map::stability_map;
use time_panels::{Curve, Panel, TimeFigure};
pub use trajectory::TrajectoryFigure;

use crate::hole::Hole;
use crate::results::{
    pick_full, probe_distance, probes, sensors, BIT_SPEED, HOOK_LOAD, ROP, SURFACE_SPEED,
    SURFACE_TORQUE, TOB, WOB, WOB_TARGET,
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
        &SURFACE_SPEED[..],
        &HOOK_LOAD[..],
        &SURFACE_TORQUE[..],
        &WOB[..],
        &WOB_TARGET[..],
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

const FONT: &str = "sans-serif";
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        if plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_err()
        {
            eprintln!("drillsim: the bundled DejaVu Sans font was refused; plots have no text");
        }
    });
}

const COLORS: [RGBColor; 6] = [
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

/// What the pictures say of the case beside its recorded results: its name and set-points for
/// the titles, the hole for the orbits, the summary's window for the sensor plot.
#[derive(Debug, Clone, Default)]
pub struct Case {
    /// The scenario's name (or the SSP system's).
    pub name: String,
    /// The top drive's speed set-points [rad/s] in the order the run sets them, the start's
    /// first.
    pub speed_setpoints: Vec<f64>,
    /// The auto-driller's WOB set-points [N] so (empty: it does not hold WOB).
    pub wob_setpoints: Vec<f64>,
    /// The bit–rock law, when known.
    pub law: Option<String>,
    /// The hole and the BHA's outer surface, when known.
    pub hole: Option<Hole>,
    /// The summary's window: its indicators are over the last this many seconds [s].
    pub window: f64,
    /// The string laid out along the well (a scenario's run): the trajectory and the depth
    /// profiles are drawn from it.
    pub layout: Option<crate::profiles::Layout>,
}

impl Case {
    /// `vertical-stick-slip (top drive 60.0 rpm, WOB set-point 100 kN, bit–rock law
    /// yigit_christoforou)`: what every picture's title begins with.
    pub fn title(&self, shown: Shown) -> String {
        let sequence = |values: &[f64], si: &str| {
            let mut shown_values: Vec<String> =
                values.iter().map(|v| shown.qs(*v, si, 3)).collect();
            shown_values.dedup();
            shown_values.join(" → ")
        };
        let mut parts = Vec::new();
        if !self.speed_setpoints.is_empty() {
            parts.push(format!(
                "top drive {}",
                sequence(&self.speed_setpoints, "rad/s")
            ));
        }
        if !self.wob_setpoints.is_empty() {
            parts.push(format!(
                "WOB set-point {}",
                sequence(&self.wob_setpoints, "N")
            ));
        }
        if let Some(law) = &self.law {
            parts.push(format!("bit–rock law {law}"));
        }
        match (self.name.is_empty(), parts.is_empty()) {
            (_, true) => self.name.clone(),
            (true, false) => parts.join(", "),
            (false, false) => format!("{} ({})", self.name, parts.join(", ")),
        }
    }
}

/// The trajectory picture's file (`drillsim check` names it).
pub const TRAJECTORY_FILE: &str = "trajectory.png";

/// A picture of a run, planned: what it draws, its titles and axes.
#[derive(Debug, Clone)]
pub enum Figure {
    Time(TimeFigure),
    Orbits(OrbitFigure),
    Trajectory(Box<TrajectoryFigure>),
}

impl Figure {
    pub fn file(&self) -> &str {
        match self {
            Figure::Time(f) => &f.file,
            Figure::Orbits(_) => "orbits.png",
            Figure::Trajectory(_) => TRAJECTORY_FILE,
        }
    }

    /// Every axis' label.
    #[cfg(test)]
    pub fn axis_labels(&self) -> Vec<String> {
        match self {
            Figure::Time(f) => f.axis_labels(),
            Figure::Orbits(f) => f.axis_labels(),
            Figure::Trajectory(f) => f.axis_labels(),
        }
    }

    fn draw(&self, path: &Path) -> Result<(), String> {
        match self {
            Figure::Time(f) => f.draw(path),
            Figure::Orbits(f) => f.draw(path),
            Figure::Trajectory(f) => f.draw(path),
        }
    }
}

fn probe_label(results: &Results, k: usize, shown: Shown) -> String {
    match probe_distance(results, k) {
        Some(0.0) => "at the bit".into(),
        Some(d) => format!("{} behind the bit", shown.q(d, "m", 1)),
        None => format!("probe {k}"),
    }
}

use crate::risk::G;

/// The pictures of a run: what the units that ran recorded allows.
pub fn plan(results: &Results, case: &Case, shown: Shown) -> Vec<Figure> {
    let time = results.full_series("time").unwrap_or_default();
    let mut figures = Vec::new();
    if time.len() < 2 {
        return figures;
    }
    let whole = crate::shown::span(time[0], time[time.len() - 1]);
    let title = format!("{}, {whole}", case.title(shown));
    let in_unit = |si: &str, values: &[f64]| -> (String, Vec<f64>) {
        let (unit, scale) = shown.axis(si);
        (unit, values.iter().map(|v| v * scale).collect())
    };
    let mut main = Vec::new();
    if let Some((name, bit)) = pick_full(results, &BIT_SPEED) {
        let (unit, bit) = in_unit("rad/s", &bit);
        let mut curves = vec![Curve::solid(format!("bit ({name})"), bit)];
        let mut quantity = "bit speed";
        if let Some((name, surface)) = pick_full(results, &SURFACE_SPEED) {
            curves.push(Curve::solid(
                format!("surface ({name})"),
                in_unit("rad/s", &surface).1,
            ));
            quantity = "bit and surface speed";
        }
        main.push(Panel::new(quantity, unit, curves));
    }
    for (quantity, names, si) in [
        ("surface torque", &SURFACE_TORQUE[..], "N.m"),
        ("WOB", &WOB[..], "N"),
        ("torque on bit", &TOB[..], "N.m"),
        ("ROP", &ROP[..], "m/s"),
        ("hook load", &HOOK_LOAD[..], "N"),
    ] {
        if let Some((name, s)) = pick_full(results, names) {
            let (unit, s) = in_unit(si, &s);
            let mut curves = vec![Curve::solid(name, s)];
            if quantity == "WOB" {
                // The auto-driller's target, where its WOB loop ran (0 while it is off).
                if let Some((name, target)) = pick_full(results, &WOB_TARGET) {
                    if target.iter().any(|v| *v > 0.0) {
                        curves.push(Curve {
                            name: format!("set-point ({name})"),
                            values: in_unit(si, &target).1,
                            dashed: true,
                        });
                    }
                }
            }
            main.push(Panel::new(quantity, unit, curves));
        }
    }
    if !main.is_empty() {
        figures.push(Figure::Time(TimeFigure {
            file: "time_series.png".into(),
            title: title.clone(),
            time: time.clone(),
            panels: main,
            shaded: None,
        }));
    }
    if let Some(f) = stick_slip_trend(results, case, &time) {
        figures.push(f);
    }
    let ids = probes(results);
    let labelled: Vec<(usize, String)> = ids
        .iter()
        .map(|k| (*k, probe_label(results, *k, shown)))
        .collect();
    if let Some(f) = OrbitFigure::of(results, case, shown, &labelled) {
        figures.push(Figure::Orbits(f));
    }
    for (file, field, quantity, si) in [
        (
            "contact_force.png",
            "contact_force",
            "wall contact force",
            "N",
        ),
        ("whirl_speed.png", "whirl_speed", "whirl speed", "rad/s"),
    ] {
        let (unit, scale) = shown.axis(si);
        let curves: Vec<Curve> = labelled
            .iter()
            .filter_map(|(k, label)| {
                results
                    .full_series(&results.by_role(&format!("bha.probe[{k}].{field}")))
                    .map(|s| Curve::solid(label.clone(), s.iter().map(|v| v * scale).collect()))
            })
            .collect();
        if !curves.is_empty() {
            figures.push(Figure::Time(TimeFigure {
                file: file.into(),
                title: format!("{title}: {quantity} at the BHA's probes"),
                time: time.clone(),
                panels: vec![Panel::new(quantity, unit, curves)],
                shaded: None,
            }));
        }
    }
    figures.extend(
        sensors(results)
            .into_iter()
            .filter_map(|k| sensor_figure(results, case, shown, k, &time, &title)),
    );
    if let Some(layout) = &case.layout {
        figures.push(Figure::Trajectory(Box::new(TrajectoryFigure::of(
            layout, case, shown,
        ))));
    }
    figures
}

/// The stick-slip over the run: severity and stuck fraction over a moving window as long as
/// the summary's, every tenth of it, with the risk levels' bands (peak-to-peak over mean 0.5,
/// 1.0, 1.5 are severity 0.25, 0.5, 0.75); the rpm spectrum is `spectrum.png`.
fn stick_slip_trend(results: &Results, case: &Case, time: &[f64]) -> Option<Figure> {
    let (_, speed) = pick_full(results, &BIT_SPEED)?;
    let window = case.window.min(time[time.len() - 1] - time[0]);
    if window <= 0.0 {
        return None;
    }
    let trend = crate::risk::stick_slip_trend(time, &speed, window, 0.1 * window);
    if trend.len() < 2 {
        return None;
    }
    let ends: Vec<f64> = trend.iter().map(|r| r[0]).collect();
    let severity: Vec<f64> = trend.iter().map(|r| r[1]).collect();
    let stuck: Vec<f64> = trend.iter().map(|r| 100.0 * r[2]).collect();
    let mut curves = vec![Curve::solid("severity (max − min)/(2 mean)", severity)];
    for (level, band) in crate::risk::STICK_SLIP_BANDS.iter().enumerate() {
        curves.push(Curve {
            name: format!("risk level {} above {}", level + 1, 0.5 * band),
            values: vec![0.5 * band; ends.len()],
            dashed: true,
        });
    }
    Some(Figure::Time(TimeFigure {
        file: "stick_slip_trend.png".into(),
        title: format!(
            "{}: stick-slip over a moving {window:.1} s window (at its end), {}",
            case.name,
            crate::shown::span(time[0], time[time.len() - 1])
        ),
        time: ends,
        panels: vec![
            Panel::new("stick-slip severity", "-", curves),
            Panel::new(
                "time stuck",
                "%",
                vec![Curve::solid(
                    format!("|bit speed| < {} rad/s", crate::results::STUCK_SPEED),
                    stuck,
                )],
            ),
        ],
        shaded: None,
    }))
}

/// What a downhole gauge records: lateral (|radial, tangential|) and axial acceleration in g,
/// and the collar's speed; the peaks over the whole run and over the summary's window (the
/// one it prints), that window shaded.
fn sensor_figure(
    results: &Results,
    case: &Case,
    shown: Shown,
    k: usize,
    time: &[f64],
    title: &str,
) -> Option<Figure> {
    let role = |f: &str| results.by_role(&format!("bha.sensor[{k}].{f}"));
    let whole = |f: &str| results.full_series(&role(f));
    let (lat, tan, ax, speed) = (
        whole("acceleration_lateral")?,
        whole("acceleration_tangential")?,
        whole("acceleration_axial")?,
        whole("speed")?,
    );
    let lateral: Vec<f64> = lat.iter().zip(&tan).map(|(x, y)| x.hypot(*y) / G).collect();
    let axial: Vec<f64> = ax.iter().map(|v| v / G).collect();
    // The summary's window: the rows from the first at or after t_end − window, as
    // results::summary takes them.
    let t_end = results.rows.last().map_or(0.0, |r| r[0]);
    let first = results
        .rows
        .iter()
        .position(|r| r[0] >= t_end - case.window)
        .unwrap_or(0);
    let t_first = results.rows.get(first).map_or(0.0, |r| r[0]);
    let in_window = |f: &str| results.series(&role(f)).map(|s| s[first..].to_vec());
    let peak = |x: &[f64]| x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let window_lateral = in_window("acceleration_lateral")
        .zip(in_window("acceleration_tangential"))
        .map(|(x, y)| {
            peak(
                &x.iter()
                    .zip(&y)
                    .map(|(a, b)| a.hypot(*b))
                    .collect::<Vec<_>>(),
            ) / G
        });
    let window_axial = in_window("acceleration_axial").map(|a| peak(&a) / G);
    let whole_span = crate::shown::span(time[0], time[time.len() - 1]);
    let window_span = crate::shown::span(t_first, t_end);
    let note = |whole: f64, window: Option<f64>| {
        match window {
        Some(w) => format!("peak {whole:.2} g over the run ({whole_span}), {w:.2} g over the summary's window ({window_span}, shaded)"),
        None => format!("peak {whole:.2} g over the run ({whole_span})"),
    }
    };
    let (name, distance) = crate::results::sensor_label(results, k);
    let (speed_unit, scale) = shown.axis("rad/s");
    let mut lateral_panel = Panel::new(
        "lateral acceleration",
        "g",
        vec![Curve::solid("|radial, tangential|", lateral.clone())],
    );
    lateral_panel.note = Some(note(peak(&lateral), window_lateral));
    let mut axial_panel = Panel::new(
        "axial acceleration",
        "g",
        vec![Curve::solid("axial", axial.clone())],
    );
    axial_panel.note = Some(note(peak(&axial), window_axial));
    Some(Figure::Time(TimeFigure {
        file: if k == 0 {
            "sensor_acceleration.png".to_string()
        } else {
            format!("sensor{k}_acceleration.png")
        },
        title: format!(
            "{title}: sensor {} ({} from the bit)",
            name.unwrap_or_else(|| k.to_string()),
            distance.map_or("?".into(), |d| shown.q(d, "m", 1))
        ),
        time: time.to_vec(),
        panels: vec![
            lateral_panel,
            axial_panel,
            Panel::new(
                "collar speed",
                speed_unit,
                vec![Curve::solid(
                    "speed",
                    speed.iter().map(|v| v * scale).collect(),
                )],
            ),
        ],
        shaded: Some((t_first, t_end, "the summary's window".into())),
    }))
}

/// Draw what the run provides into `dir`; returns the files written.
pub fn draw(
    results: &Results,
    dir: &Path,
    case: &Case,
    shown: Shown,
) -> Result<Vec<PathBuf>, String> {
    register_font();
    let mut written = Vec::new();
    for figure in plan(results, case, shown) {
        let path = dir.join(figure.file());
        figure.draw(&path)?;
        written.push(path);
    }
    // the bit speed's spectrum over the run's last half (or the summary's window if longer)
    if let Some((speed, interval, from)) = crate::results::spectrum_input(results, case.window) {
        let t_end = results.rows.last().map_or(from, |r| r[0]);
        let path = dir.join("spectrum.png");
        let title = format!(
            "{}: bit speed spectrum over {}",
            case.title(shown),
            crate::shown::span(from, t_end)
        );
        if spectrum::draw(&path, &title, &speed, interval, shown)? {
            written.push(path);
        }
    }
    Ok(written)
}

/// depth_log.png of `log` into `dir`; the file written.
pub fn draw_depth_log(
    log: &crate::depth_log::DepthLog,
    dir: &Path,
    case: &Case,
    shown: Shown,
) -> Result<PathBuf, String> {
    register_font();
    let path = dir.join("depth_log.png");
    DepthLogFigure::of(log, case, shown).draw(&path)?;
    Ok(path)
}

/// profiles.png from the snapshots of `csv` over the summary's window before `simulated`
/// (the run's end), into `dir`; the file written.
pub fn draw_profiles(
    csv: &Path,
    simulated: f64,
    dir: &Path,
    case: &Case,
    shown: Shown,
) -> Result<PathBuf, String> {
    register_font();
    let layout = case
        .layout
        .as_ref()
        .ok_or("the depth profiles need the scenario's layout")?;
    let mut lines = crate::profiles::read(csv, simulated - case.window)?;
    crate::profiles::sign_torques(&mut lines, layout);
    let figure = ProfileFigure::of(&lines, layout, case, shown)
        .map_err(|e| format!("{}: {e}", csv.display()))?;
    let path = dir.join("profiles.png");
    figure.draw(&path)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_bha::Component;

    /// 2 s at 10 ms of a run that recorded every signal the pictures draw: the bit lying on
    /// the low side, probes at the bit and 4 m behind it, a gauge 12 m behind it.
    fn recorded() -> Results {
        let mut columns = vec![("time", "")];
        for c in [
            "bitrock.bit_speed",
            "topdrive.quill_speed",
            "topdrive.surface_torque",
            "bitrock.bit_force",
            "topdrive.wob_target",
            "bitrock.bit_torque",
            "bitrock.rop",
            "topdrive.hook_load",
        ] {
            columns.push((c, ""));
        }
        for (k, at) in [(0, "0"), (1, "4")] {
            for f in ["x", "y", "contact_force", "whirl_speed"] {
                let name: &'static str = format!("bha.probe[{k}].{f}").leak();
                let description: &'static str =
                    format!("{f} of probe p{k} ({at} m behind the bit)").leak();
                columns.push((name, description));
            }
        }
        for f in SENSOR_FIELDS {
            let name: &'static str = format!("bha.sensor[0].{f}").leak();
            columns.push((name, "reading of sensor mwd (12 m from the bit)"));
        }
        let rows = (0..=200)
            .map(|n| {
                let t = 0.01 * n as f64;
                let mut row = vec![t];
                row.extend([18.0, 5.2, 7.9e3, 1e5, 1e5, 1.9e3, 21.0 / 3600.0, 6e5]);
                for _ in 0..2 {
                    row.extend([0.01 * t.sin(), -0.0205, 3e3, 0.0]);
                }
                row.extend([0.5, 9.0, 1.0, 5.2]);
                row
            })
            .collect();
        Results {
            columns: columns.iter().map(|(c, _)| c.to_string()).collect(),
            units: vec![String::new(); columns.len()],
            descriptions: columns.iter().map(|(_, d)| d.to_string()).collect(),
            rows,
            simulated: 2.0,
            ..Default::default()
        }
    }

    /// A 0.10 m hole, a 159 mm bit 0.3 m long and a 121 mm motor housing above it.
    fn case() -> Case {
        Case {
            name: "septimus-horizontal".into(),
            speed_setpoints: vec![5.2],
            wob_setpoints: vec![1e5],
            law: Some("yigit_christoforou".into()),
            hole: Some(Hole::of(
                0.10,
                &[
                    Component::new("bit", 0.3, 1, 0.159, 0.0),
                    Component::new("motor housing", 7.0, 4, 0.121, 0.07),
                ],
            )),
            window: 1.0,
            layout: None,
        }
    }

    fn orbit_figure(shown: Shown) -> OrbitFigure {
        plan(&recorded(), &case(), shown)
            .into_iter()
            .find_map(|f| match f {
                Figure::Orbits(o) => Some(o),
                _ => None,
            })
            .expect("an orbit figure")
    }

    #[test]
    fn the_orbit_wall_is_the_hole_and_the_clearance_the_hole_less_the_tool_in_the_plots_unit() {
        let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-9);
        let mm = orbit_figure(Shown(quantity::System::Si));
        assert_eq!(mm.unit, "mm");
        assert_eq!(mm.panels.len(), 2);
        for panel in &mm.panels {
            assert!(near(panel.wall, 100.0), "{:?}", panel.wall);
        }
        // 100 − 159/2 at the bit, 100 − 121/2 on the housing 4 m behind it.
        assert!(
            near(mm.panels[0].clearance, 20.5),
            "{:?}",
            mm.panels[0].clearance
        );
        assert!(
            near(mm.panels[1].clearance, 39.5),
            "{:?}",
            mm.panels[1].clearance
        );
        // The path in mm too: the bit lies 20.5 mm below the axis.
        assert!((mm.panels[0].y[0] + 20.5).abs() < 1e-9);
        // One scale holding the wall in every panel, and said in each axis.
        assert!(
            mm.half_range >= 100.0 && mm.half_range < 115.0,
            "{}",
            mm.half_range
        );
        assert_eq!(mm.x_label(), "right of high side, looking downhole [mm]");
        assert_eq!(mm.y_label(), "towards high side [mm]");
        // In oilfield units: a 7.874 in hole, its wall at 3.937 in.
        let inches = orbit_figure(Shown(quantity::System::Field));
        assert_eq!(inches.unit, "in");
        assert!(near(inches.panels[0].wall, 0.10 / 0.0254));
        assert!(inches.y_label().ends_with("[in]"));
        assert!(inches.title.contains("⌀ 7.874 in"), "{}", inches.title);
    }

    /// `quantity [unit]` with a unit.
    fn has_unit(label: &str) -> bool {
        label
            .strip_suffix(']')
            .and_then(|l| l.rsplit_once(" ["))
            .is_some_and(|(quantity, unit)| !quantity.is_empty() && !unit.trim().is_empty())
    }

    #[test]
    fn every_axis_of_every_picture_has_a_unit() {
        for system in [quantity::System::Si, quantity::System::Field] {
            let figures = plan(&recorded(), &case(), Shown(system));
            let files: Vec<&str> = figures.iter().map(Figure::file).collect();
            assert_eq!(
                files,
                [
                    "time_series.png",
                    "stick_slip_trend.png",
                    "orbits.png",
                    "contact_force.png",
                    "whirl_speed.png",
                    "sensor_acceleration.png"
                ]
            );
            for figure in &figures {
                let labels = figure.axis_labels();
                assert!(labels.len() >= 2, "{}: {labels:?}", figure.file());
                for label in labels {
                    assert!(has_unit(&label), "{}: axis '{label}'", figure.file());
                }
            }
        }
        assert!(!has_unit("bit speed []") && !has_unit("bit speed") && has_unit("t [s]"));
        // The map's axes and `drillsim plot`'s panels, whatever the unit is known as.
        for unit in [Some("rad/s"), Some("N"), Some(""), None] {
            let (label, _) = stability_map::axis_label("topdrive.speed_setpoint", unit);
            assert!(has_unit(&label), "{label}");
        }
        assert_eq!(
            stability_map::axis_label("topdrive.wob_setpoint", Some("N")),
            ("topdrive.wob_setpoint [kN]".to_string(), 1e-3)
        );
        for (unit, scale, shown) in [
            (Some("N.m"), 1e-3, "kN·m"),
            (Some("rad/s"), 1.0, "rad/s"),
            (Some("kg"), 1e-3, "kg × 0.001"),
            (None, 1.0, "no unit in the CSV"),
        ] {
            assert_eq!(overlay::scaled_unit(unit, scale), shown);
        }
    }

    #[test]
    fn the_titles_name_the_case_and_its_set_points_in_the_unit_system() {
        let figures = plan(&recorded(), &case(), Shown(quantity::System::Metric));
        let Figure::Time(series) = &figures[0] else {
            panic!("the time series first");
        };
        assert_eq!(
            series.title,
            "septimus-horizontal (top drive 49.7 rpm, WOB set-point 100 kN, bit–rock law yigit_christoforou), 0–2 s"
        );
        // The bit's speed beside the surface's, the WOB beside its set-point.
        assert_eq!(series.panels[0].curves.len(), 2);
        assert!(series.panels[2].curves[1].dashed);
        // The sensor's peaks over the run and over the summary's last 1 s.
        let Some(Figure::Time(sensor)) = figures.last() else {
            panic!("the sensor last");
        };
        let note = sensor.panels[0].note.as_deref().unwrap_or("");
        assert!(
            note.contains("over the run (0–2 s)")
                && note.contains("over the summary's window (1–2 s, shaded)"),
            "{note}"
        );
    }

    #[test]
    fn a_curve_of_another_length_than_the_time_axis_is_refused() {
        let path = std::env::temp_dir().join(format!("drillsim-panels-{}.png", std::process::id()));
        let figure = TimeFigure {
            file: String::new(),
            title: "BHA".into(),
            time: vec![0.0, 1.0, 2.0, 3.0],
            panels: vec![Panel::new(
                "contact force",
                "kN",
                vec![Curve::solid("bha.probe[1].contact_force", vec![1.0, 2.0])],
            )],
            shaded: None,
        };
        let e = figure
            .draw(&path)
            .expect_err("a 2-point curve on a 4-point time axis");
        assert!(
            e.contains("bha.probe[1].contact_force has 2 points against 4 times"),
            "{e}"
        );
        assert!(!path.exists(), "nothing drawn");
    }
}
