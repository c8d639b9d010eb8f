//! The `drillsim td` command: the steady torque and drag of `torque_drag` over bit depths and
//! friction factors, written as torque_drag.csv and broomstick.png, printed at the deepest
//! depth; with `--measured`, the friction factors fitted to the rig's readings
//! (`friction_fit`, friction_fit.json), the readings drawn over the chart.

use std::path::PathBuf;

use crate::friction_fit::{self, Channel};
use crate::scenario::Scenario;
use crate::shown::Shown;
use crate::torque_drag::{self, Casing, Row, Setup};

/// What the command line asks (lengths and speeds as quantities: `30 m`, `100 ft`, `0.3 m/s`;
/// a bare number is SI).
#[derive(clap::Args)]
pub struct TdArgs {
    /// Open-hole friction factors, one line each (comma separated).
    #[arg(long, value_delimiter = ',', default_values_t = [0.1, 0.2, 0.3, 0.4])]
    pub friction: Vec<f64>,
    /// Measured depth of the casing shoe; above it the cased-hole factor applies.
    #[arg(long)]
    pub shoe: Option<String>,
    /// Friction factor in the cased hole (with --shoe; fitted when --measured is given).
    #[arg(long)]
    pub cased_friction: Option<f64>,
    /// Shallowest bit depth (default: --every).
    #[arg(long)]
    pub from: Option<String>,
    /// Bit depth interval.
    #[arg(long, default_value = "30 m")]
    pub every: String,
    /// Soft-string segment length.
    #[arg(long, default_value = "10 m")]
    pub segment_length: String,
    /// Tripping speed of the pick-up and slack-off cases.
    #[arg(long, default_value = "0.3 m/s")]
    pub trip_speed: String,
    /// Mud flow while rotating and drilling (tripping is with the pumps off).
    #[arg(long, default_value = "0")]
    pub flow: String,
    /// Rig readings to fit the friction factors to (CSV by bit depth).
    #[arg(long)]
    pub measured: Option<PathBuf>,
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Unit system of the CSV, the chart and what is printed: si, metric or field.
    #[arg(long)]
    pub units: Option<String>,
    /// No PNG.
    #[arg(long)]
    pub no_plots: bool,
}

fn quantity_of(flag: &str, text: &str, si: &str) -> Result<f64, String> {
    quantity::parse(text, si).map_err(|e| format!("--{flag} {text}: {e}"))
}

fn factor_ok(flag: &str, f: f64) -> Result<f64, String> {
    if f.is_finite() && (0.0..=2.0).contains(&f) {
        Ok(f)
    } else {
        Err(format!("--{flag} {f}: a friction factor is in [0, 2]"))
    }
}

/// Runs the command on scenario `s`.
pub fn run(s: &Scenario, args: &TdArgs) -> Result<(), String> {
    let shown = s.shown(args.units.as_deref())?;
    let mut setup = Setup::new(
        s,
        quantity_of("segment-length", &args.segment_length, "m")?,
        quantity_of("trip-speed", &args.trip_speed, "m/s")?,
        quantity_of("flow", &args.flow, "m3/s")?,
    )?;
    if args.friction.is_empty() {
        return Err("--friction: give at least one factor".into());
    }
    for f in &args.friction {
        factor_ok("friction", *f)?;
    }
    let shoe = match &args.shoe {
        Some(t) => Some(quantity_of("shoe", t, "m")?),
        None => None,
    };
    if let Some(f) = args.cased_friction {
        factor_ok("cased-friction", f)?;
        if shoe.is_none() {
            return Err("--cased-friction needs --shoe (where the casing ends)".into());
        }
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let readings = match &args.measured {
        Some(path) => friction_fit::read(path)?,
        None => Vec::new(),
    };
    let mut factors = args.friction.clone();
    let mut out = String::new();
    if !readings.is_empty() {
        let fit = friction_fit::fit(&setup, &readings, shoe)?;
        out += &fit_text(&fit, shoe, shown);
        let json = args.out.join("friction_fit.json");
        std::fs::write(&json, fit_json(&fit, shoe))
            .map_err(|e| format!("cannot write {}: {e}", json.display()))?;
        if let (Some(shoe), Some((cased, _))) = (shoe, fit.cased_hole) {
            setup.casing = Some(Casing {
                shoe,
                friction: args.cased_friction.unwrap_or(cased),
            });
        }
        let fitted = (fit.open_hole * 1000.0).round() / 1000.0;
        if !factors.contains(&fitted) {
            factors.push(fitted);
        }
    }
    if setup.casing.is_none() {
        if let Some(shoe) = shoe {
            let friction = args
                .cased_friction
                .ok_or("--shoe needs --cased-friction (or --measured readings to fit it from)")?;
            setup.casing = Some(Casing { shoe, friction });
        }
    }
    let total = setup.total_depth();
    let every = quantity_of("every", &args.every, "m")?;
    let from = match &args.from {
        Some(t) => quantity_of("from", t, "m")?,
        None => every.min(total),
    };
    let depths = torque_drag::depths(from, total, every)?;
    let rows = setup.rows(&depths, &factors)?;
    let csv = args.out.join("torque_drag.csv");
    torque_drag::write_csv(&csv, &rows, shown)?;
    out += &summary(s, &setup, &rows, &factors, shown);
    print!("{out}");
    eprintln!("drillsim: wrote {}", csv.display());
    if !args.no_plots {
        let png = args.out.join("broomstick.png");
        let chart = crate::plots::broomstick::Chart {
            title: title(s, &setup, shown),
            rows: &rows,
            factors: &factors,
            readings: &readings,
            shoe: setup.casing.map(|c| c.shoe),
            shown,
        };
        crate::plots::broomstick::draw(&png, &chart)?;
        eprintln!("drillsim: wrote {}", png.display());
    }
    Ok(())
}

/// The chart's title: the scenario and the conditions of its cases.
fn title(s: &Scenario, setup: &Setup, shown: Shown) -> String {
    let casing = match setup.casing {
        Some(c) => format!(", cased FF {} to {}", c.friction, shown.q(c.shoe, "m", 0)),
        None => String::new(),
    };
    let flow = if setup.flow_rate > 0.0 {
        format!(", {}", shown.qs(setup.flow_rate, "m3/s", 3))
    } else {
        ", pumps off".into()
    };
    let wob = if setup.drilling.0 > 0.0 {
        format!(", drilling WOB {}", shown.q(setup.drilling.0, "N", 0))
    } else {
        String::new()
    };
    format!(
        "{}: torque and drag; trips at {} pumps off; rotating {}{flow}{wob}{casing}",
        s.meta.name,
        shown.qs(setup.trip_speed, "m/s", 2),
        shown.q(setup.rotary_speed, "rad/s", 1),
    )
}

/// The cases at the deepest depth, one line per factor.
fn summary(s: &Scenario, setup: &Setup, rows: &[Row], factors: &[f64], shown: Shown) -> String {
    let deepest = rows.iter().map(|r| r.bit_depth).fold(0.0, f64::max);
    let mut t = format!(
        "{}: torque and drag at bit depth {} (string and BHA as soft string, {} segments)\n",
        s.meta.name,
        shown.q(deepest, "m", 1),
        shown.q(setup.segment_length, "m", 1),
    );
    let flow = if setup.flow_rate > 0.0 {
        format!("the pumps at {}", shown.qs(setup.flow_rate, "m3/s", 3))
    } else {
        "the pumps off".into()
    };
    t += &format!(
        "  tripping at {} with the pumps off; rotating at {} with {flow}",
        shown.qs(setup.trip_speed, "m/s", 2),
        shown.q(setup.rotary_speed, "rad/s", 1),
    );
    if setup.drilling.0 > 0.0 {
        t += &format!(
            "; drilling at WOB {} with torque on bit {}",
            shown.q(setup.drilling.0, "N", 1),
            shown.q(setup.drilling.1, "N.m", 2)
        );
    }
    t += "\n";
    if let Some(c) = setup.casing {
        t += &format!(
            "  cased hole to {}: friction factor {}\n",
            shown.q(c.shoe, "m", 0),
            c.friction
        );
    }
    for f in factors {
        let Some(r) = rows
            .iter()
            .find(|r| r.bit_depth == deepest && r.friction == *f)
        else {
            continue;
        };
        t += &format!(
            "  FF {f:<5}  pick-up {}  slack-off {}  rotating {}  off-bottom torque {}",
            shown.q(r.pick_up, "N", 1),
            shown.q(r.slack_off, "N", 1),
            shown.q(r.rotating, "N", 1),
            shown.q(r.off_bottom_torque, "N.m", 2),
        );
        if r.drilling.is_finite() {
            t += &format!(
                "  drilling {} / {}",
                shown.q(r.drilling, "N", 1),
                shown.q(r.drilling_torque, "N.m", 2)
            );
        }
        t += "\n";
    }
    t
}

/// The fit as printed.
fn fit_text(fit: &friction_fit::Fit, shoe: Option<f64>, shown: Shown) -> String {
    let mut t = format!(
        "friction factors fitted to the readings ({} iterations):\n  open hole {:.4} ± {:.4}\n",
        fit.iterations, fit.open_hole, fit.open_hole_error
    );
    if let (Some((f, e)), Some(shoe)) = (fit.cased_hole, shoe) {
        t += &format!(
            "  cased hole (above {}) {f:.4} ± {e:.4}\n",
            shown.q(shoe, "m", 0)
        );
    }
    for (c, rms, n) in &fit.residuals {
        let decimals = if *c == Channel::Torque { 2 } else { 1 };
        t += &format!(
            "  {}: RMS misfit {} over {n} readings\n",
            c.name(),
            shown.q(*rms, c.si(), decimals)
        );
    }
    t
}

/// The fit as friction_fit.json (SI).
fn fit_json(fit: &friction_fit::Fit, shoe: Option<f64>) -> String {
    let residuals: Vec<serde_json::Value> = fit
        .residuals
        .iter()
        .map(|(c, rms, n)| {
            serde_json::json!({"channel": c.name(), "unit": c.si(), "rms_misfit": rms, "readings": n})
        })
        .collect();
    let value = serde_json::json!({
        "open_hole_friction": fit.open_hole,
        "open_hole_standard_error": fit.open_hole_error,
        "casing_shoe_md": shoe,
        "cased_hole_friction": fit.cased_hole.map(|c| c.0),
        "cased_hole_standard_error": fit.cased_hole.map(|c| c.1),
        "iterations": fit.iterations,
        "residuals": residuals,
    });
    serde_json::to_string_pretty(&value).unwrap_or_default() + "\n"
}
