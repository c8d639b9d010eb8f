//! `drillsim run` and `drillsim bench`: export (or reuse) the FMUs, co-simulate them with the
//! Rust master (or step the physics monolithically), write results, summary and plots.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use serde_json::{json, Map, Value};

use master::{Options, Recording, Results};

use crate::monolithic;
use crate::scenario::Scenario;
use crate::{export, plots, results, ssp};

pub struct RunArgs {
    pub stop: Option<f64>,
    pub step: Option<f64>,
    pub out: PathBuf,
    pub monolithic: bool,
    /// Use the `.fmu` files in this directory instead of exporting them.
    pub fmus: Option<PathBuf>,
    /// Units to leave out of the chain (e.g. `bha`: the string drives the bit directly).
    pub skip: Vec<String>,
    /// Output interval of the results file [s].
    pub record: f64,
    /// `--results`: the results file, in `out` unless the path leads elsewhere; its extension
    /// chooses the format (`.csv`, `.parquet`: `master::results_file`).
    pub results: PathBuf,
    /// Indicators over the last this many seconds (default: half the run, at most 5 s).
    pub window: Option<f64>,
    pub plots: bool,
    pub progress: bool,
    /// `unit.variable=value` start values of inputs and parameters.
    pub set: Vec<String>,
    pub scheme: master::Scheme,
    /// Connect only the port variables (no optional interface linearisation).
    pub ports_only: bool,
    /// Run this SSP file instead of a scenario's FMUs.
    pub ssp: Option<PathBuf>,
    /// Which units run in a process of their own, and their watchdog.
    pub isolation: master::isolated::Isolation,
    /// `--units`: the unit system of the printed indicators and of a results export besides
    /// the results file (over the scenario's `[simulation] units`).
    pub units: Option<String>,
    /// `--profiles`: depth profiles every this many seconds into profiles.csv (over the
    /// scenario's `[simulation] profiles`; neither: none, and nothing read for them).
    pub profiles: Option<f64>,
    /// `--log-interval`: the drilling log's depth bin [m] (over the scenario's `[simulation]
    /// log_interval`; neither: chosen from the depth drilled).
    pub log_interval: Option<f64>,
    /// `--mwd`: write the BHA sensors' channels at this rate [Hz] into mwd.csv and their
    /// per-second summary into mwd_summary.csv (None: neither).
    pub mwd: Option<f64>,
}

impl RunArgs {
    /// Where the results file goes.
    pub fn results_file(&self) -> PathBuf {
        self.out.join(&self.results)
    }
}

/// Parse `unit.variable=value`.
pub fn parse_set(text: &str) -> Result<(String, String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set {text}: expected unit.variable=value"))?;
    let (unit, var) = name
        .split_once('.')
        .ok_or_else(|| format!("--set {text}: expected unit.variable=value"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|e| format!("--set {text}: value '{value}' is not a number ({e})"))?;
    Ok((unit.trim().to_string(), var.trim().to_string(), value))
}

/// The FMU directory: the given one, or export into `<out>/fmus` (FMUs plus drilling.ssp).
pub fn fmu_dir(scenario: &Scenario, given: Option<&Path>, out: &Path) -> Result<PathBuf, String> {
    if let Some(dir) = given {
        return Ok(dir.to_path_buf());
    }
    let dir = out.join("fmus");
    export::build(scenario, &dir)?;
    ssp::write(scenario, &dir)?;
    Ok(dir)
}

/// The units that have an FMU in `dir`, in chain order, less `skip`.
pub fn available(dir: &Path, skip: &[String]) -> Vec<String> {
    master::system::ROLES
        .iter()
        .map(|r| r.to_string())
        .filter(|u| crate::chain::unit_fmu(dir, u).is_some() && !skip.contains(u))
        .collect()
}

/// Build the system (FMUs through the C API, or the in-process physics) and run it.
pub fn simulate(
    scenario: &Scenario,
    dir: &Path,
    skip: &[String],
    mono: bool,
    options: &Options,
    isolation: master::isolated::Isolation,
) -> Result<Results, String> {
    let units = if mono {
        monolithic::units(scenario, &available(dir, skip))?
    } else {
        crate::chain::load_fmus(dir, skip, isolation)?
    };
    let first = available(dir, skip).into_iter().next().unwrap_or_default();
    let mut system = crate::chain::assemble(units, crate::chain::source_motion(scenario, &first)?)?;
    if options.ports_only {
        system.keep_ports_only();
    }
    master::run(&mut system, options).map_err(String::from)
}

/// What the command line gives that no unit checks: a window of positive length, units to
/// skip that the chain has, the isolation's timeout (the step, stop and record interval are
/// the master's: [`Options::check`]).
pub fn check_args(args: &RunArgs) -> Result<(), String> {
    if let Some(window) = args.window {
        if !(window > 0.0 && window.is_finite()) {
            return Err(format!(
                "--window {window}: must be a positive number of seconds"
            ));
        }
    }
    if let Some(interval) = args.profiles {
        if !(interval > 0.0 && interval.is_finite()) {
            return Err(format!(
                "--profiles {interval}: must be a positive number of seconds"
            ));
        }
    }
    if let Some(interval) = args.log_interval {
        if !(interval > 0.0 && interval.is_finite()) {
            return Err(format!(
                "--log-interval {interval} m: must be a positive length"
            ));
        }
    }
    master::results_file::Format::of(&args.results).map_err(|e| format!("--results {e}"))?;
    if !(args.record > 0.0 && args.record.is_finite()) {
        return Err(format!(
            "--record {}: must be a positive number of seconds",
            args.record
        ));
    }
    let units = master::system::ROLES;
    for s in &args.skip {
        if !units.contains(&s.as_str()) {
            return Err(format!(
                "--skip {s}: no such unit (the units are {})",
                units.join(", ")
            ));
        }
    }
    args.isolation.check().map_err(String::from)
}

pub fn options(scenario: &Scenario, args: &RunArgs) -> Result<Options, String> {
    check_args(args)?;
    let step = args.step.unwrap_or(scenario.simulation.step);
    let overrides = args
        .set
        .iter()
        .map(|s| parse_set(s))
        .collect::<Result<Vec<_>, _>>()?;
    let options = Options {
        start: 0.0,
        stop: args.stop.unwrap_or(scenario.simulation.stop_time),
        step,
        record_interval: args.record.max(step),
        progress: args.progress,
        overrides,
        schedule: crate::schedule::changes(scenario)?,
        scheme: args.scheme,
        ports_only: args.ports_only,
        recording: Recording::default(),
    };
    options.check()?;
    Ok(options)
}

/// The depth profiles a run records: `--profiles`, else the scenario's `[simulation]
/// profiles`, laid out by the scenario (what the units that run output: `roles`).
pub struct ProfileRecording {
    pub interval: f64,
    pub layout: crate::profiles::Layout,
    pub roles: Vec<String>,
}

impl ProfileRecording {
    pub fn of(scenario: &Scenario, args: &RunArgs, roles: Vec<String>) -> Option<Self> {
        let interval = args.profiles.or(scenario.simulation.profiles)?;
        Some(ProfileRecording {
            interval,
            layout: crate::profiles::Layout::of(scenario),
            roles,
        })
    }
}

/// What `run` keeps: the results file written as the run goes, in memory only the indicators'
/// window (the last `--window` seconds, by default half the run, at most 5 s) and the plots'
/// decimated history, so a run's memory does not grow with its length; the depth profiles'
/// snapshots into a file of their own when asked for.
fn streamed(args: &RunArgs, stop: f64, profiles: Option<&ProfileRecording>) -> Recording {
    Recording {
        snapshots: profiles.map(|p| {
            p.layout.snapshots(
                &args.out.join(crate::profiles::FILE_NAME),
                p.interval,
                &p.roles,
            )
        }),
        file: Some(args.results_file()),
        keep_last: Some(args.window.unwrap_or((0.5 * stop).min(5.0))),
        history: if args.plots {
            plots::columns()
        } else {
            Vec::new()
        },
        unit_times: false,
    }
}

/// `drillsim run SCENARIO`: export the FMUs and the SSP, then run the SSP as `run --ssp` does
/// (the master reads the system from the file it ships). Only `--monolithic` (the physics in
/// process), `--skip` (drillsim's own chain, bridged and driven by a prescribed source) and
/// `--fmus` (FMUs exported before, maybe without an SSP) build the system from the chain.
pub fn run(scenario: &Scenario, args: &RunArgs) -> Result<(), String> {
    // The numbers first: exporting takes a while, a typo should not wait for it.
    let checked = options(scenario, args)?;
    if let Some(rate) = args.mwd {
        if scenario.bha.sensors.is_empty() || args.skip.iter().any(|s| s == "bha") {
            return Err(crate::mwd::no_sensor());
        }
        crate::mwd::records_per_sample(rate, checked.record_interval)?;
    }
    let shown = scenario.shown(args.units.as_deref())?;
    master::stop_on_ctrl_c();
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    if args.fmus.is_none() {
        // For this run on this machine: its binary only (`drillsim build` makes the set for
        // every platform).
        crate::platforms::host_only();
        eprintln!(
            "drillsim run: exporting the FMUs for this machine (linux64) into {}; `drillsim build` makes them for every platform",
            args.out.join("fmus").display()
        );
    }
    let dir = fmu_dir(scenario, args.fmus.as_deref(), &args.out)?;
    if !args.monolithic && args.skip.is_empty() && args.fmus.is_none() {
        let source = args.out.join("source.json");
        std::fs::write(
            &source,
            source_json(scenario, &dir, &args.skip)?.to_string(),
        )
        .map_err(|e| format!("cannot write {}: {e}", source.display()))?;
        let defaults = SspDefaults {
            step: scenario.simulation.step,
            stop: scenario.simulation.stop_time,
            bit_length: scenario.bha.components.first().map_or(0.0, |c| c.length),
            name: Some(scenario.meta.name.clone()),
            shown,
            case: Some(plot_case(scenario)?),
            profiles: ProfileRecording::of(scenario, args, available(&dir, &args.skip)),
            about: about(scenario, args, shown),
        };
        return run_ssp_with(&dir.join(ssp::FILE_NAME), args, &defaults);
    }
    let mut options = options(scenario, args)?;
    let profiles = ProfileRecording::of(scenario, args, available(&dir, &args.skip));
    options.recording = streamed(args, options.stop, profiles.as_ref());
    master::stop_on_ctrl_c();
    let kind = if args.monolithic {
        "monolithic"
    } else {
        "co-simulation (Rust master, FMI C API)"
    };
    let units = available(&dir, &args.skip);
    eprintln!(
        "drillsim: {} — {kind}, units {}, h = {} s, to t = {} s",
        scenario.meta.name,
        units.join(" + "),
        options.step,
        options.stop
    );
    let source = args.out.join("source.json");
    std::fs::write(
        &source,
        source_json(scenario, &dir, &args.skip)?.to_string(),
    )
    .map_err(|e| format!("cannot write {}: {e}", source.display()))?;
    let results = simulate(
        scenario,
        &dir,
        &args.skip,
        args.monolithic,
        &options,
        args.isolation,
    )?;
    let bit_length = scenario.bha.components.first().map_or(0.0, |c| c.length);
    let mode = fmi2::Enumeration::value(scenario.top_drive.hoist_mode);
    let intent = in_force(
        (Some(f64::from(mode)), Some(scenario.operation.wob_setpoint)),
        "topdrive",
        &options,
    );
    let summary = write_outputs(
        &scenario.meta.name,
        bit_length,
        &intent,
        &results,
        args,
        kind,
        &units,
    )?;
    let about = About {
        profiles: profiles.is_some(),
        ..about(scenario, args, shown)
    };
    finish(&results, &summary, args, shown, plot_case(scenario)?, about)
}

/// What the report and the readings after the run take of the case beside its results: its
/// description and case sheet, whether depth profiles were recorded, the drilling log's bin.
#[derive(Debug, Clone, Default)]
struct About {
    description: String,
    case_sheet: Option<String>,
    profiles: bool,
    log_interval: Option<f64>,
}

/// A scenario's [`About`] (its profiles said by the run that records them).
fn about(scenario: &Scenario, args: &RunArgs, shown: crate::shown::Shown) -> About {
    About {
        description: scenario.meta.description.clone(),
        case_sheet: crate::describe::check(scenario, shown).ok(),
        profiles: false,
        log_interval: args.log_interval.or(scenario.simulation.log_interval),
    }
}

/// What the pictures say of a scenario beside its results: its name, the top drive's speed
/// set-points and (when the auto-driller holds WOB from the start) its WOB set-points, the
/// bit–rock law, the hole and the BHA in it.
fn plot_case(scenario: &Scenario) -> Result<plots::Case, String> {
    let holds_wob = fmi2::Enumeration::value(scenario.top_drive.hoist_mode)
        == fmi2::Enumeration::value(crate::scenario::HoistMode::Wob);
    Ok(plots::Case {
        name: scenario.meta.name.clone(),
        speed_setpoints: scenario.set_points("speed_setpoint"),
        wob_setpoints: if holds_wob {
            scenario.set_points("wob_setpoint")
        } else {
            Vec::new()
        },
        law: Some(crate::units::bit_rock_law(scenario)?.name.to_string()),
        hole: Some(crate::hole::Hole::of(
            scenario.well.hole_radius,
            &scenario.bha.components,
        )),
        window: 0.0,
        layout: Some(crate::profiles::Layout::of(scenario)),
    })
}

/// What the pictures say of an SSP's system: its name and the top drive's set-points as it
/// starts them (its FMU's start values, the SSP's parameter values and `--set`, then the
/// schedule), the hole from the BHA's `wellbore_radius` (the BHA's components are not in the
/// SSP: no clearance circles).
fn ssp_case(system: &master::System, name: &str, options: &Options) -> plots::Case {
    let component_of = |role: &str| {
        system
            .roles()
            .into_iter()
            .find(|(r, _)| r == role)
            .map(|(_, c)| c)
    };
    let start = |role: &str, variable: &str| -> Option<f64> {
        let component = component_of(role)?;
        let slave = system.slaves.iter().find(|s| s.name() == component)?;
        let overridden = options
            .overrides
            .iter()
            .rev()
            .find(|(c, v, _)| *c == component && v == variable)
            .map(|(.., x)| *x);
        overridden.or(slave.var(variable)?.start)
    };
    let top_drive = component_of("topdrive");
    let scheduled = |variable: &str| {
        let mut changes: Vec<_> = options
            .schedule
            .iter()
            .filter(|c| Some(&c.unit) == top_drive.as_ref())
            .filter(|c| c.variable == variable && c.at <= options.stop)
            .collect();
        changes.sort_by(|a, b| a.at.total_cmp(&b.at));
        changes.into_iter().map(|c| c.value).collect::<Vec<_>>()
    };
    let sequence = |variable: &str| -> Vec<f64> {
        start("topdrive", variable)
            .into_iter()
            .chain(scheduled(variable))
            .collect()
    };
    let intent = ssp_intent(system, options);
    plots::Case {
        name: name.to_string(),
        speed_setpoints: sequence("speed_setpoint"),
        wob_setpoints: if intent.wob_setpoint.is_some() {
            sequence("wob_setpoint")
        } else {
            Vec::new()
        },
        law: None,
        hole: start("bha", "wellbore_radius").map(|radius| crate::hole::Hole {
            radius,
            tool: Vec::new(),
        }),
        window: 0.0,
        layout: None,
    }
}

/// `drillsim run --ssp FILE`: the system, its connections and parameter values from the SSP
/// file, any components that honour docs/PORTS.md, the same loop and outputs.
pub fn run_ssp(path: &Path, args: &RunArgs) -> Result<(), String> {
    if args.profiles.is_some() {
        return Err(format!(
            "--profiles needs the scenario's layout (each segment's and body's measured depth), which {} does not carry: run the scenario instead",
            path.display()
        ));
    }
    let shown = crate::shown::Shown::named(args.units.as_deref())?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    // Only the probe at the bit spins with the bit: the BHA's bit length is not in the SSP.
    let defaults = SspDefaults {
        step: 1e-4,
        stop: 10.0,
        bit_length: 1e-9,
        name: None,
        shown,
        case: None,
        profiles: None,
        about: About {
            log_interval: args.log_interval,
            ..About::default()
        },
    };
    run_ssp_with(path, args, &defaults)
}

/// What an SSP may not say: the step (when it has neither OSP's nor OMSimulator's step
/// annotation) and the stop time (when it has no DefaultExperiment), and what it never says:
/// the bit's length for the probe indicators.
struct SspDefaults {
    step: f64,
    stop: f64,
    bit_length: f64,
    /// The case's name for the summary (default: the SSP system's).
    name: Option<String>,
    /// The unit system of what is printed.
    shown: crate::shown::Shown,
    /// What the pictures say of the case (default: what the SSP's system says of itself).
    case: Option<plots::Case>,
    /// The depth profiles to record, when asked for (a scenario's run only).
    profiles: Option<ProfileRecording>,
    /// The case's description, case sheet and drilling log's bin (a scenario's, when it is
    /// one's SSP).
    about: About,
}

fn run_ssp_with(path: &Path, args: &RunArgs, defaults: &SspDefaults) -> Result<(), String> {
    check_args(args)?;
    master::stop_on_ctrl_c();
    let mut loaded = master::ssp_system::load(path, args.isolation)?;
    if let Some(name) = &defaults.name {
        loaded.name.clone_from(name);
    }
    if args.ports_only {
        loaded.system.keep_ports_only();
    }
    let mut overrides = Vec::new();
    for (component, variable, value) in &loaded.parameters {
        let slave = loaded
            .system
            .slaves
            .iter()
            .find(|s| s.name() == component)
            .ok_or_else(|| {
                format!(
                    "{}: parameter {component}.{variable}: no component '{component}'",
                    path.display()
                )
            })?;
        let v = slave.var(variable).ok_or_else(|| {
            format!(
                "{}: parameter {component}.{variable}: {component} has no variable '{variable}'",
                path.display()
            )
        })?;
        // Real, Integer and Boolean values are set like `--set` (a value equal to the FMU's
        // start value changes nothing, but is set all the same: the file says so).
        if v.kind == master::slave::Kind::Other {
            return Err(format!(
                "{}: parameter {component}.{variable} = {value}: {variable} is not a Real, Integer or Boolean",
                path.display()
            ));
        }
        overrides.push((component.clone(), variable.clone(), *value));
    }
    for s in &args.set {
        overrides.push(parse_set(s)?);
    }
    // The step: --step, else the one the SSP was made for, else the default.
    let step = args.step.or(loaded.step).unwrap_or(defaults.step);
    let options = Options {
        start: 0.0,
        stop: args.stop.or(loaded.stop_time).unwrap_or(defaults.stop),
        step,
        record_interval: args.record.max(step),
        progress: args.progress,
        overrides,
        schedule: loaded.schedule.clone(),
        scheme: args.scheme,
        ports_only: args.ports_only,
        recording: Recording::default(),
    };
    options
        .check()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if let Some(rate) = args.mwd {
        crate::mwd::records_per_sample(rate, options.record_interval)?;
        let gauge = |s: &dyn master::slave::Slave| {
            s.variables().iter().any(|v| v.name.starts_with("sensor["))
        };
        let bha = loaded.system.roles().into_iter().find(|(r, _)| r == "bha");
        let has_gauge = bha.is_some_and(|(_, component)| {
            loaded
                .system
                .slaves
                .iter()
                .filter(|s| s.name() == component)
                .any(|s| gauge(s.as_ref()))
        });
        if !has_gauge {
            return Err(crate::mwd::no_sensor());
        }
    }
    let options = Options {
        recording: streamed(args, options.stop, defaults.profiles.as_ref()),
        ..options
    };
    master::stop_on_ctrl_c();
    let units: Vec<String> = loaded
        .system
        .slaves
        .iter()
        .map(|s| s.name().to_string())
        .collect();
    let kind = "co-simulation (Rust master, FMI C API, from SSP)";
    eprintln!(
        "drillsim: {} ({}) — {kind}, components {}, h = {} s, to t = {} s",
        loaded.name,
        path.display(),
        units.join(" + "),
        options.step,
        options.stop
    );
    for (role, component) in loaded.system.roles() {
        if role != component {
            eprintln!("drillsim: {component} plays the {role} role (found by its ports)");
        }
    }
    let intent = ssp_intent(&loaded.system, &options);
    let case = match &defaults.case {
        Some(case) => case.clone(),
        None => ssp_case(&loaded.system, &loaded.name, &options),
    };
    let results = master::run(&mut loaded.system, &options)?;
    let summary = write_outputs(
        &loaded.name,
        defaults.bit_length,
        &intent,
        &results,
        args,
        kind,
        &units,
    )?;
    let about = About {
        profiles: defaults.profiles.is_some(),
        ..defaults.about.clone()
    };
    finish(&results, &summary, args, defaults.shown, case, about)
}

/// The top drive's WOB set-point and hoist mode as the SSP's system starts them: the start
/// values its FMU declares, then the SSP's parameter values and `--set` (`overrides`).
fn ssp_intent(system: &master::System, options: &Options) -> results::Intent {
    let Some((_, component)) = system
        .roles()
        .into_iter()
        .find(|(role, _)| role == "topdrive")
    else {
        return results::Intent::default();
    };
    let Some(slave) = system.slaves.iter().find(|s| s.name() == component) else {
        return results::Intent::default();
    };
    let start = |name: &str| slave.var(name).and_then(|v| v.start);
    in_force(
        (start("hoist_mode"), start("wob_setpoint")),
        &component,
        options,
    )
}

/// What the top drive's auto-driller is asked for at the end of the run: from its hoist mode
/// and WOB set-point at the start (`start`), as the run's `--set` values and then its schedule
/// (the changes up to the stop time, in time order) leave them.
fn in_force(
    start: (Option<f64>, Option<f64>),
    component: &str,
    options: &Options,
) -> results::Intent {
    let (mut mode, mut setpoint) = start;
    let overrides = options
        .overrides
        .iter()
        .filter(|(c, ..)| c == component)
        .map(|(_, v, x)| (v.as_str(), *x));
    let mut changes: Vec<_> = options
        .schedule
        .iter()
        .filter(|c| c.unit == component && c.at <= options.stop)
        .collect();
    changes.sort_by(|a, b| a.at.total_cmp(&b.at));
    for (variable, value) in overrides.chain(changes.iter().map(|c| (c.variable.as_str(), c.value)))
    {
        match variable {
            "hoist_mode" => mode = Some(value),
            "wob_setpoint" => setpoint = Some(value),
            _ => {}
        }
    }
    let holds_wob = fmi2::Enumeration::value(crate::scenario::HoistMode::Wob);
    results::Intent {
        wob_setpoint: setpoint.filter(|_| mode == Some(f64::from(holds_wob))),
    }
}

fn finish(
    results: &Results,
    summary: &Value,
    args: &RunArgs,
    shown: crate::shown::Shown,
    case: plots::Case,
    about: About,
) -> Result<(), String> {
    let mut pictures = Vec::new();
    let mut notes = Vec::new();
    let title = case.name.clone();
    if about.profiles {
        eprintln!(
            "drillsim: depth profiles in {}",
            args.out.join(crate::profiles::FILE_NAME).display()
        );
    } else {
        remove_stale(
            &args.out,
            &[crate::profiles::FILE_NAME, "profiles.png"],
            "no --profiles",
        );
    }
    let record = args.results_file();
    remove_stale(
        &args.out,
        &other_format(&args.results),
        &format!("results in {} this time", args.results.display()),
    );
    let log = match crate::depth_log::read(results, &record, about.log_interval, shown)? {
        crate::depth_log::Outcome::Log(log) => {
            let path = args.out.join(crate::depth_log::FILE_NAME);
            crate::depth_log::write_csv(&log, &path, shown)?;
            eprintln!(
                "drillsim: drilling log in {} ({} bins of {}{})",
                path.display(),
                log.bins.len(),
                crate::depth_log::interval_label(log.interval, shown),
                if log.automatic {
                    ", chosen for the depth drilled; --log-interval sets another"
                } else {
                    ""
                }
            );
            Some(log)
        }
        crate::depth_log::Outcome::NoLog(why) => {
            eprintln!("drillsim: {why}");
            remove_stale(
                &args.out,
                &[crate::depth_log::FILE_NAME, "depth_log.png"],
                "no depth drilled",
            );
            notes.push(why);
            None
        }
    };
    match args.mwd {
        Some(rate) => {
            for file in crate::mwd::write(results, &record, &args.out, rate, shown)? {
                eprintln!("drillsim: wrote {}", file.display());
            }
        }
        None => remove_stale(
            &args.out,
            &[crate::mwd::CHANNELS_FILE, crate::mwd::SUMMARY_FILE],
            "no --mwd",
        ),
    }
    if args.plots {
        let case = plots::Case {
            window: summary_window(args, results.simulated),
            ..case
        };
        for file in plots::draw(results, &args.out, &case, shown)? {
            eprintln!("drillsim: wrote {}", file.display());
            pictures.push(file);
        }
        if let Some(log) = &log {
            let file = plots::draw_depth_log(log, &args.out, &case, shown)?;
            eprintln!("drillsim: wrote {}", file.display());
            pictures.push(file);
        }
        if about.profiles {
            let file = plots::draw_profiles(
                &args.out.join(crate::profiles::FILE_NAME),
                results.simulated,
                &args.out,
                &case,
                shown,
            )?;
            eprintln!("drillsim: wrote {}", file.display());
            pictures.push(file);
        }
    }
    if shown.0 != quantity::System::Si && results.stopped.is_none() {
        let copy = in_system(&record, shown.0.name());
        results::export(&record, &copy, shown.0)?;
        eprintln!(
            "drillsim: results in {} units in {}",
            shown.0.name(),
            copy.display()
        );
    }
    eprintln!(
        "drillsim: {} steps, {:.3} s simulated in {:.2} s wall (real-time factor {:.2}); results in {}",
        results.steps,
        results.simulated,
        results.wall_time,
        results.real_time_factor(),
        args.out.display()
    );
    let digest = results::digest(summary, shown);
    print!("{digest}");
    let page = crate::report::Page {
        title: &title,
        description: &about.description,
        case_sheet: about.case_sheet.as_deref(),
        notes,
        warnings: summary["warnings"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|w| w.as_str().map(str::to_string))
            .collect(),
        indicators: &digest,
        pictures: &pictures,
        files: crate::report::files_in(&args.out, &record),
        table: None,
    };
    let report = crate::report::write(&args.out, &page)?;
    eprintln!("drillsim: wrote {}", report.display());
    match &results.stopped {
        Some(reason) => Err(format!(
            "run stopped early: {reason} (results so far written)"
        )),
        None => Ok(()),
    }
}

/// Removes `names` from `dir` where an earlier run left them: they would read as this run's
/// (`why`: what this run did not do).
/// The results file's copy in the unit system `system` (`results-field.csv` beside
/// `results.csv`).
fn in_system(record: &Path, system: &str) -> PathBuf {
    let stem = record
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("results");
    let extension = record.extension().and_then(|e| e.to_str()).unwrap_or("csv");
    record.with_file_name(format!("{stem}-{system}.{extension}"))
}

/// The results files of the format `results` is not in, which an earlier run into the same
/// directory may have left (`results.csv` and its copies in other unit systems, for a run into
/// `results.parquet`).
fn other_format(results: &Path) -> Vec<String> {
    let stem = results
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("results");
    let other = match master::results_file::Format::of(results) {
        Ok(master::results_file::Format::Parquet) => "csv",
        _ => "parquet",
    };
    ["", "-metric", "-field"]
        .iter()
        .map(|system| format!("{stem}{system}.{other}"))
        .collect()
}

fn remove_stale<S: AsRef<str>>(dir: &Path, names: &[S], why: &str) {
    for name in names {
        let path = dir.join(name.as_ref());
        if path.exists() && std::fs::remove_file(&path).is_ok() {
            eprintln!(
                "drillsim: removed {} of an earlier run ({why} this time)",
                path.display()
            );
        }
    }
}

/// The summary's window: `--window`, by default half the run, at most 5 s [s].
fn summary_window(args: &RunArgs, simulated: f64) -> f64 {
    args.window.unwrap_or((0.5 * simulated).min(5.0))
}

fn write_outputs(
    name: &str,
    bit_length: f64,
    intent: &results::Intent,
    r: &Results,
    args: &RunArgs,
    kind: &str,
    units: &[String],
) -> Result<Value, String> {
    let window = summary_window(args, r.simulated);
    let mut extra = Map::new();
    extra.insert("scenario".into(), json!(name));
    extra.insert("master".into(), json!(kind));
    extra.insert("units".into(), json!(units));
    extra.insert("step_s".into(), json!(r.step));
    extra.insert("simulated_s".into(), json!(r.simulated));
    extra.insert("wall_time_s".into(), json!(r.wall_time));
    extra.insert("real_time_factor".into(), json!(r.real_time_factor()));
    extra.insert(
        "stopped".into(),
        json!(r.stopped.as_ref().map(ToString::to_string)),
    );
    let mut summary = results::summary(r, window, bit_length, intent, extra);
    // A unit that saw the coupling fail said so (docs/PORTS.md 6.4): the recorded WOB need not
    // show it (a bit–rock unit's view of the bit off by 5 % wanders at 2.8 Hz, no alternation).
    let told = master::coupling_warnings();
    if let Some(coupling) = summary.get_mut("coupling").and_then(Value::as_object_mut) {
        if !told.is_empty() {
            coupling.insert("holds".into(), json!(false));
        }
        let told: Vec<Value> = told
            .iter()
            .map(|(unit, message)| json!({ "unit": unit, "message": message }))
            .collect();
        coupling.insert("unit_warnings".into(), json!(told));
    }
    let text = serde_json::to_string_pretty(&summary).map_err(|e| format!("summary.json: {e}"))?;
    let path = args.out.join("summary.json");
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(summary)
}

/// The string-alone benchmark case (built in, as the default scenario is).
pub const STRING_SCENARIO: &str = include_str!("../../scenarios/string-3337m-off-bottom.toml");

/// The median of `x` (NaN if empty).
fn median(x: &[f64]) -> f64 {
    let mut v: Vec<f64> = x.iter().copied().filter(|v| !v.is_nan()).collect();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

fn rtfs(label: &str, values: &[f64]) {
    let all: Vec<String> = values.iter().map(|v| format!("{v:.2}")).collect();
    println!(
        "  {label:<34} real-time factor {:8.2} (median of {}: {})",
        median(values),
        values.len(),
        all.join(", ")
    );
}

/// Where the time went in a run that timed its units: each unit's share of the loop.
fn split(r: &Results) -> String {
    let parts: Vec<String> = r
        .unit_time
        .iter()
        .map(|(name, t)| format!("{name} {:.0} %", 100.0 * t / r.wall_time.max(1e-12)))
        .collect();
    parts.join(", ")
}

/// `drillsim bench`: in one run, medians of `repeat` interleaved runs of the real-time factor
/// of (1) the scenario under the Rust master, the monolithic loop and the fmpy master
/// (tests/python/master.py), with each unit's share of the Rust master's time; (2) the string
/// alone, 3337 m at 10 m segments off bottom at 60 rpm (scenarios/string-3337m-off-bottom.toml,
/// Rust master); (3) the cost of ×2 and ×4 the string segments and the BHA bodies (monolithic,
/// each unit's own time), per simulated second and per internal step. Optionally the largest
/// communication step that holds.
pub fn bench(
    scenario: &Scenario,
    args: &RunArgs,
    repeat: usize,
    largest: bool,
) -> Result<(), String> {
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let repeat = repeat.max(1);
    let dir = fmu_dir(scenario, args.fmus.as_deref(), &args.out)?;
    let mut options = Options {
        progress: false,
        ..options(scenario, args)?
    };
    options.recording.unit_times = true;
    let units = available(&dir, &args.skip);
    println!(
        "machine: {} cores, {}; medians of {repeat} interleaved runs",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        cpu_model()
    );
    println!(
        "1. scenario {}, units {}, h = {} s, {} s simulated",
        scenario.meta.name,
        units.join(" + "),
        options.step,
        options.stop
    );
    let (mut rust, mut mono, mut fmpy) = (Vec::new(), Vec::new(), Vec::new());
    let mut base = None;
    let mut fmpy_error = None;
    for _ in 0..repeat {
        let r = simulate(scenario, &dir, &args.skip, false, &options, args.isolation)?;
        rust.push(r.real_time_factor());
        match simulate(scenario, &dir, &args.skip, true, &options, args.isolation) {
            Ok(m) => mono.push(m.real_time_factor()),
            Err(e) => println!("  monolithic: not measured: {e}"),
        }
        if fmpy_error.is_none() {
            match fmpy_rtf(scenario, &dir, args, &options) {
                Ok(rtf) => fmpy.push(rtf),
                Err(e) => fmpy_error = Some(e),
            }
        }
        base = Some(r);
    }
    rtfs("Rust master (FMI C API)", &rust);
    rtfs("monolithic (in process)", &mono);
    match &fmpy_error {
        None => rtfs("fmpy master (Python)", &fmpy),
        Some(e) => println!("  fmpy master (Python): not measured: {e}"),
    }
    if let Some(r) = &base {
        println!("  Rust master's time by unit: {}", split(r));
    }

    let string = Scenario::parse(STRING_SCENARIO)
        .map_err(|e| format!("scenarios/string-3337m-off-bottom.toml (built in): {e}"))?;
    let string_dir = args.out.join("string-fmus");
    export::build(&string, &string_dir)?;
    let skip: Vec<String> = ["topdrive", "bha", "bitrock"].map(String::from).to_vec();
    let string_options = Options {
        stop: string.simulation.stop_time,
        step: string.simulation.step,
        record_interval: args.record.max(string.simulation.step),
        overrides: Vec::new(),
        schedule: Vec::new(),
        ..options.clone()
    };
    println!(
        "2. the string alone: {}, {} segments, h = {} s, {} s simulated",
        string.meta.name,
        string.string.segment_count(),
        string_options.step,
        string_options.stop
    );
    let mut alone = Vec::new();
    for _ in 0..repeat {
        alone.push(
            simulate(
                &string,
                &string_dir,
                &skip,
                false,
                &string_options,
                args.isolation,
            )?
            .real_time_factor(),
        );
    }
    rtfs("Rust master, string alone", &alone);

    println!(
        "3. scaling (monolithic, each unit's own time; {} s simulated)",
        options.stop.min(2.0)
    );
    let short = Options {
        stop: options.stop.min(2.0),
        ..options.clone()
    };
    for (what, unit) in [("string segments", "drillstring"), ("BHA bodies", "bha")] {
        let mut per_step = Vec::new();
        for k in [1u32, 2, 4] {
            let mut s = scenario.clone();
            if unit == "drillstring" {
                s.string
                    .sections
                    .iter_mut()
                    .for_each(|x| x.segments *= k as usize);
            } else {
                s.bha
                    .components
                    .iter_mut()
                    .for_each(|c| c.bodies *= k as usize);
            }
            let internal = match unit {
                "bha" => {
                    fmu_bha::Bha::new(&crate::configs::bha_config(
                        &s,
                        crate::units::bit_contact(&s)?,
                    )?)
                    .map_err(|e| e.to_string())?
                    .internal_step
                }
                _ => fmu_drillstring::string::DrillString::new(
                    &crate::configs::drillstring_config(&s),
                )
                .map_err(|e| e.to_string())?
                .internal_step(),
            };
            let substeps = (short.step / internal - 1e-9).ceil().max(1.0);
            let mut times = Vec::new();
            for _ in 0..repeat {
                let r = simulate(&s, &dir, &args.skip, true, &short, args.isolation)?;
                let t = r
                    .unit_time
                    .iter()
                    .find(|(n, _)| n == unit)
                    .map_or(f64::NAN, |x| x.1);
                times.push(t / r.simulated);
            }
            let t = median(&times);
            let steps = substeps * short.stop / short.step;
            per_step.push(t * short.stop / steps);
            println!(
                "  {what} x{k}: {unit} {:.1} ms per simulated s, internal step {:.3e} s, {:.2} us per internal step (x{:.2} of x1)",
                1e3 * t,
                short.step / substeps,
                1e6 * t * short.stop / steps,
                per_step[per_step.len() - 1] / per_step[0]
            );
        }
    }
    if largest {
        if let Some(r) = &base {
            largest_stable_step(scenario, &dir, &args.skip, &options, r, args.isolation);
        }
    }
    Ok(())
}

/// Double the step until the run fails or leaves the reference: a step counts as stable when
/// the run completes with finite values and the mean WOB and bit speed over the second half
/// stay within 5 % of the run at the base step; as accurate when, over that half, the bit
/// speed and WOB time series also stay within 1 % RMS of their means of the base run's (the
/// co-simulation quality measure of the system tests).
fn largest_stable_step(
    scenario: &Scenario,
    dir: &Path,
    skip: &[String],
    options: &Options,
    base: &Results,
    isolation: master::isolated::Isolation,
) {
    let window = 0.5 * base.simulated;
    let summary = |r: &Results| {
        let s = results::summary(r, window, 0.0, &results::Intent::default(), Map::new());
        (s["mean_wob"].as_f64(), s["bit_speed"]["mean"].as_f64())
    };
    let reference = summary(base);
    let (mut stable, mut accurate) = (options.step, Some(options.step));
    for k in 1..=6 {
        let step = options.step * f64::from(1u32 << k);
        let o = Options {
            step,
            // A whole number of steps, so the last one does not pass the FMUs' stopTime.
            stop: (options.stop / step).floor() * step,
            record_interval: options.record_interval.max(step),
            ..options.clone()
        };
        let verdict = match simulate(scenario, dir, skip, false, &o, isolation) {
            Err(e) => Err(e),
            Ok(r) if r.stopped.is_some() => {
                Err(r.stopped.clone().map(String::from).unwrap_or_default())
            }
            Ok(r) => {
                let got = summary(&r);
                let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
                    (Some(a), Some(b)) => {
                        a.is_finite() && ((a - b) / b.abs().max(1e-12)).abs() < 0.05
                    }
                    (None, None) => true,
                    _ => false,
                };
                if close(got.0, reference.0) && close(got.1, reference.1) {
                    Ok(rms_deviation(&r, base, base.simulated - window))
                } else {
                    Err(format!(
                        "mean WOB {:?} / bit speed {:?} vs {:?} / {:?} at the base step",
                        got.0, got.1, reference.0, reference.1
                    ))
                }
            }
        };
        match verdict {
            Ok(deviation) => {
                let percent = deviation.map_or("n/a".into(), |d| format!("{:.3} %", 100.0 * d));
                println!("step {step:.3e} s: completes, means within 5 %, RMS deviation from the base step {percent}");
                stable = step;
                if accurate == Some(step / 2.0) && deviation.is_some_and(|d| d < 0.01) {
                    accurate = Some(step);
                }
            }
            Err(e) => {
                println!("step {step:.3e} s: fails or off ({e})");
                break;
            }
        }
    }
    // Means can survive a coupling that rings (the rock contact bounds it): the RMS decides.
    if let Some(step) = accurate {
        println!("largest communication step within 1 % RMS of the base step: {step:.3e} s");
    }
    println!("largest step that completes with means within 5 %: {stable:.3e} s");
}

/// The larger of the bit speed's and WOB's RMS deviation of `run` from `base` (linearly
/// interpolated at `run`'s record times from `from` on), relative to the base mean.
fn rms_deviation(run: &Results, base: &Results, from: f64) -> Option<f64> {
    let signal = |names: &[&str]| {
        names.iter().find_map(|n| {
            run.column(&run.by_role(n))
                .zip(base.column(&base.by_role(n)))
        })
    };
    let base_time: Vec<f64> = base.rows.iter().map(|row| row[0]).collect();
    if base_time.len() < 2 {
        return None;
    }
    [signal(&results::BIT_SPEED), signal(&results::WOB)]
        .into_iter()
        .flatten()
        .map(|(i, j)| {
            let (mut sq, mut sum, mut n) = (0.0, 0.0, 0.0);
            for row in run.rows.iter().filter(|row| row[0] >= from) {
                let k = base_time
                    .partition_point(|&t| t < row[0])
                    .clamp(1, base_time.len() - 1);
                let (t0, t1) = (base_time[k - 1], base_time[k]);
                let (b0, b1) = (base.rows[k - 1][j], base.rows[k][j]);
                let b = if t1 > t0 {
                    b0 + (b1 - b0) * (row[0] - t0) / (t1 - t0)
                } else {
                    b1
                };
                sq += (row[i] - b) * (row[i] - b);
                sum += b;
                n += 1.0;
            }
            (sq / n).sqrt() / (sum / n).abs()
        })
        .reduce(f64::max)
        .filter(|d| d.is_finite())
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

fn fmpy_rtf(
    scenario: &Scenario,
    dir: &Path,
    args: &RunArgs,
    options: &Options,
) -> Result<f64, String> {
    let root = crate::pack::checkout()?;
    let python = root.join(".venv/bin/python");
    let script = root.join("tests/python/master.py");
    let scenario_json = args.out.join("scenario.json");
    std::fs::write(
        &scenario_json,
        serde_json::to_string(&source_json(scenario, dir, &args.skip)?)
            .map_err(|e| e.to_string())?,
    )
    .map_err(|e| format!("cannot write {}: {e}", scenario_json.display()))?;
    let started = Instant::now();
    let output = Command::new(&python)
        .arg(&script)
        .args([
            "--fmus",
            &dir.display().to_string(),
            "--source",
            &scenario_json.display().to_string(),
        ])
        .args([
            "--stop",
            &options.stop.to_string(),
            "--step",
            &options.step.to_string(),
            "--record",
            &args.record.to_string(),
        ])
        .args(["--out", &args.out.join("fmpy.csv").display().to_string()])
        .args(
            args.skip
                .iter()
                .flat_map(|s| ["--skip".to_string(), s.clone()]),
        )
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !output.status.success() {
        return Err(format!(
            "{} failed: {}",
            script.display(),
            String::from_utf8_lossy(&output.stderr)
                .lines()
                .last()
                .unwrap_or("")
        ));
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let reported: Option<f64> = stdout
        .lines()
        .find_map(|l| l.strip_prefix("real_time_factor ")?.trim().parse().ok());
    Ok(reported.unwrap_or(options.stop / started.elapsed().as_secs_f64()))
}

/// What the fmpy master needs to reproduce the source: the prescribed motion as JSON.
pub fn source_json(
    scenario: &Scenario,
    dir: &Path,
    skip: &[String],
) -> Result<serde_json::Value, String> {
    let first = available(dir, skip).into_iter().next().unwrap_or_default();
    let m = crate::chain::source_motion(scenario, &first)?;
    Ok(
        json!({ "velocity": m.velocity, "speed": m.speed, "flow_mean": m.flow_mean, "flow_amplitude": m.flow_amplitude, "flow_frequency": m.flow_frequency }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `drillsim run`'s arguments for a run into `out` with `--profiles profiles`.
    fn run_args(out: &Path, profiles: Option<f64>) -> RunArgs {
        RunArgs {
            stop: Some(0.2),
            step: None,
            out: out.to_path_buf(),
            monolithic: true,
            fmus: None,
            skip: Vec::new(),
            record: 0.01,
            results: PathBuf::from("results.csv"),
            window: None,
            plots: false,
            progress: false,
            set: Vec::new(),
            scheme: master::Scheme::GaussSeidel,
            ports_only: false,
            ssp: None,
            isolation: master::isolated::Isolation::default(),
            units: None,
            profiles,
            log_interval: None,
            mwd: None,
        }
    }

    /// `--results` names the format by its extension, checked before anything runs; the copy
    /// in another unit system and the other format's files are named after it.
    #[test]
    fn the_results_file_name_chooses_the_format() {
        let mut args = run_args(Path::new("out"), None);
        args.results = PathBuf::from("r.xlsx");
        let e = check_args(&args).unwrap_err();
        assert!(
            e.starts_with("--results r.xlsx: ") && e.contains(".parquet"),
            "{e}"
        );
        args.results = PathBuf::from("r.parquet");
        assert!(check_args(&args).is_ok());
        assert_eq!(args.results_file(), Path::new("out/r.parquet"));
        assert_eq!(
            in_system(&args.results_file(), "field"),
            Path::new("out/r-field.parquet")
        );
        assert_eq!(
            other_format(&args.results),
            ["r.csv", "r-metric.csv", "r-field.csv"]
        );
        assert_eq!(
            other_format(Path::new("results.csv")),
            [
                "results.parquet",
                "results-metric.parquet",
                "results-field.parquet"
            ]
        );
    }

    /// The default scenario's four units in process for 0.2 s, recorded as `drillsim run`
    /// records into `args.out`.
    fn record_default(args: &RunArgs) -> Results {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let s = Scenario::load(&dir.join("septimus-horizontal.toml")).expect("default");
        let s = crate::units::checked(s).expect("checked");
        let roles: Vec<String> = master::system::ROLES
            .iter()
            .filter(|r| **r != "source")
            .map(|r| r.to_string())
            .collect();
        let units = crate::monolithic::units(&s, &roles).expect("units");
        let motion = crate::chain::source_motion(&s, "topdrive").expect("motion");
        let mut system = crate::chain::assemble(units, motion).expect("assembled");
        std::fs::create_dir_all(&args.out).expect("out");
        let mut options = options(&s, args).expect("options");
        let profiles = ProfileRecording::of(&s, args, roles);
        options.recording = streamed(args, options.stop, profiles.as_ref());
        master::run(&mut system, &options).expect("ran")
    }

    /// Profiles off (the default: neither `--profiles` nor `[simulation] profiles`) write no
    /// profiles.csv and read nothing for it; on, results.csv is the same to the byte, and
    /// profiles.csv has a snapshot at 0, 0.1 and 0.2 s of every segment, body and joint, the
    /// string's tension at segment 1 the one results.csv's hook load says.
    #[test]
    fn profiles_off_write_no_file_and_on_leave_results_csv_as_it_was() {
        let root = std::env::temp_dir().join(format!("drillsim-profiles-{}", std::process::id()));
        let (off, on) = (root.join("off"), root.join("on"));
        let off_args = run_args(&off, None);
        assert!(streamed(&off_args, 0.2, None).snapshots.is_none());
        let r_off = record_default(&off_args);
        assert!(!off.join(crate::profiles::FILE_NAME).exists());
        let r_on = record_default(&run_args(&on, Some(0.1)));
        let read = |d: &Path| std::fs::read(d.join("results.csv")).expect("results.csv");
        assert_eq!(
            read(&off),
            read(&on),
            "results.csv differs with profiles on"
        );
        assert_eq!(r_off.rows.len(), r_on.rows.len());
        let text = std::fs::read_to_string(on.join(crate::profiles::FILE_NAME)).expect("profiles");
        std::fs::remove_dir_all(&root).ok();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let s = Scenario::load(&dir.join("septimus-horizontal.toml")).expect("default");
        let places = crate::profiles::Layout::of(&s).places.len();
        assert_eq!(text.lines().count(), 1 + 3 * places);
        let times: Vec<&str> = text
            .lines()
            .skip(1)
            .step_by(places)
            .map(|l| l.split(',').next().unwrap_or(""))
            .collect();
        assert_eq!(times, ["0.0", "0.1", "0.2"]);
        let last_first = text.lines().nth(1 + 2 * places).expect("the last snapshot");
        let tension: f64 = last_first.split(',').nth(5).unwrap().parse().unwrap();
        let hook = *r_on
            .series("drillstring.hook_load")
            .expect("hook load")
            .last()
            .unwrap();
        // the hook load is the top link's tension, segment 1's centre half a segment lower
        assert!(
            (tension - hook).abs() < 0.05 * hook,
            "{tension} against {hook}"
        );
    }

    #[test]
    fn the_wob_asked_for_is_the_one_in_force_at_the_stop() {
        use master::schedule::Change;
        let change = |at: f64, variable: &str, value: f64| Change {
            at,
            ramp: 0.0,
            unit: "topdrive".into(),
            variable: variable.into(),
            value,
            when: None,
        };
        let options = |overrides: Vec<(String, String, f64)>, schedule: Vec<Change>| Options {
            start: 0.0,
            stop: 60.0,
            step: 1e-3,
            record_interval: 1e-2,
            progress: false,
            overrides,
            schedule,
            scheme: master::Scheme::GaussSeidel,
            ports_only: false,
            recording: Recording::default(),
        };
        let asked = |o: &Options| in_force((Some(1.0), Some(100e3)), "topdrive", o).wob_setpoint;
        assert_eq!(asked(&options(vec![], vec![])), Some(100e3));
        let set = vec![("topdrive".to_string(), "wob_setpoint".to_string(), 80e3)];
        assert_eq!(asked(&options(set.clone(), vec![])), Some(80e3));
        // Picked up at 20 s and never back: nothing asked at the end.
        let up = vec![change(20.0, "hoist_mode", 0.0)];
        assert_eq!(asked(&options(set.clone(), up.clone())), None);
        // Back to the auto-driller at 40 s at a new set-point; a change after the stop is not.
        let back = [
            up,
            vec![
                change(40.0, "hoist_mode", 1.0),
                change(40.0, "wob_setpoint", 60e3),
            ],
        ]
        .concat();
        assert_eq!(asked(&options(set.clone(), back.clone())), Some(60e3));
        let late = [back, vec![change(70.0, "hoist_mode", 0.0)]].concat();
        assert_eq!(asked(&options(set, late)), Some(60e3));
    }

    #[test]
    fn every_scenario_file_parses_and_validates() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let mut names = Vec::new();
        for entry in std::fs::read_dir(&dir).expect("scenarios/") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "toml") {
                let s =
                    crate::units::checked(Scenario::load(&path).unwrap_or_else(|e| panic!("{e}")))
                        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert_eq!(
                    path.file_stem().and_then(|x| x.to_str()),
                    Some(s.meta.name.as_str()),
                    "meta.name matches the file name"
                );
                names.push(s.meta.name);
            }
        }
        names.sort();
        for expected in [
            "horizontal-agitator",
            "septimus-horizontal",
            "vertical-14rads",
            "vertical-50kN",
            "vertical-mud-motor",
            "vertical-stick-slip",
        ] {
            assert!(
                names.iter().any(|n| n == expected),
                "{expected} missing from {names:?}"
            );
        }
    }

    #[test]
    fn the_agitator_case_splits_the_horizontal_dp_as_appx_c() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let base = Scenario::load(&dir.join("septimus-horizontal.toml")).expect("default");
        let agitator = Scenario::load(&dir.join("horizontal-agitator.toml")).expect("agitator");
        assert!((base.bit_depth() - agitator.bit_depth()).abs() < 1e-9);
        let tail: Vec<(f64, usize)> = agitator
            .string
            .sections
            .iter()
            .rev()
            .take(3)
            .map(|s| (s.length, s.segments))
            .collect();
        assert_eq!(tail, [(600.0, 6), (9.0, 1), (1520.0, 15)]);
        assert!(agitator.string.agitator.enabled && !base.string.agitator.enabled);
    }

    /// The string-alone benchmark case rings at its first torsional mode: without wall friction
    /// (the fluid's viscous torque, applied to the uniformly turning string at t = 0, is the
    /// step that excites it) the twist between quill and bottom oscillates with the period of
    /// a shaft fixed at the quill (speed source) and free at the bottom, pipe L1 over collars
    /// L2, one wave speed c = √(G/ρ): tan(ωL1/c)·tan(ωL2/c) = J1/J2 (polar moments).
    #[test]
    fn the_string_alone_rings_at_the_closed_form_period_of_pipe_and_collars() {
        let mut s = Scenario::parse(STRING_SCENARIO).expect("string scenario");
        let f = &mut s.string.friction;
        for pair in [&mut f.axial, &mut f.rotating, &mut f.combined] {
            (pair.static_coefficient, pair.kinetic_coefficient) = (0.0, 0.0);
        }
        let units = crate::monolithic::units(&s, &["drillstring".to_string()]).expect("units");
        let motion = crate::chain::source_motion(&s, "drillstring").expect("motion");
        let mut system = crate::chain::assemble(units, motion).expect("assembled");
        let step = s.simulation.step;
        let options = Options {
            start: 0.0,
            stop: 24.0,
            step,
            record_interval: step,
            progress: false,
            overrides: Vec::new(),
            schedule: Vec::new(),
            scheme: master::Scheme::GaussSeidel,
            ports_only: false,
            recording: Recording::default(),
        };
        let r = master::run(&mut system, &options).expect("ran");
        let (t, top, bottom) = (
            r.series("time").expect("time"),
            r.series("drillstring.top_angle").expect("quill angle"),
            r.series("drillstring.bottom_angle").expect("bottom angle"),
        );
        let twist: Vec<f64> = top.iter().zip(&bottom).map(|(a, b)| a - b).collect();
        // a periodic signal crosses any level between its extremes once a period going up
        let level = twist.iter().sum::<f64>() / twist.len() as f64;
        let ups: Vec<f64> = (1..t.len())
            .filter(|&k| twist[k - 1] < level && twist[k] >= level)
            .map(|k| {
                let a = (level - twist[k - 1]) / (twist[k] - twist[k - 1]);
                t[k - 1] + a * (t[k] - t[k - 1])
            })
            .collect();
        assert!(ups.len() >= 4, "{} up-crossings of the twist", ups.len());
        let measured = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;

        let polar = |sec: &fmu_drillstring::config::Section| {
            std::f64::consts::PI / 32.0 * (sec.outer_diameter.powi(4) - sec.inner_diameter.powi(4))
        };
        let (pipe, collars) = (&s.string.sections[0], &s.string.sections[1]);
        let m = &pipe.material;
        let c = (m.shear_modulus / m.density).sqrt();
        let ratio = polar(pipe) / polar(collars);
        let residual =
            |w: f64| (w * pipe.length / c).tan() * (w * collars.length / c).tan() - ratio;
        // the first root lies below the quarter wave of the pipe alone, where tan(ωL1/c) → ∞
        let (mut lo, mut hi) = (
            1e-6,
            0.5 * std::f64::consts::PI * c / pipe.length * 0.999_999,
        );
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if residual(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let closed = std::f64::consts::TAU / (0.5 * (lo + hi));
        assert!(
            ((measured - closed) / closed).abs() < 0.01,
            "first torsional period {measured:.4} s, closed form {closed:.4} s"
        );
    }

    /// The 3220 m vertical string (scenarios/vertical-3200m.toml, the V7 string with 2800 m of
    /// DP, the auto-driller's WOB ramp tuned to it) drilled from rest under `mode` with the
    /// scenario's text changed by `with` (`--with`) and `schedule` appended, monolithic with
    /// the string on the bit at the scenario's 1e-3 s for its 60 s: (severity, stuck fraction)
    /// of the bit speed over the last 10 s, as the run prints them, and the first time after
    /// 1 s (the start from rest) that the bit stuck.
    fn long_string(mode: &str, with: &[&str], schedule: &str) -> (f64, f64, Option<f64>) {
        let text = format!(
            "{}\n{schedule}",
            include_str!("../../scenarios/vertical-3200m.toml")
        );
        let mut overrides = vec![format!("top_drive.control.mode={mode}")];
        overrides.extend(with.iter().map(|w| w.to_string()));
        let s = crate::units::checked(Scenario::parse_with(&text, &overrides).expect("scenario"))
            .expect("checked");
        let names: Vec<String> = ["topdrive", "drillstring", "bitrock"]
            .iter()
            .map(|x| x.to_string())
            .collect();
        let units = crate::monolithic::units(&s, &names).expect("units");
        let motion = crate::chain::source_motion(&s, "topdrive").expect("motion");
        let mut system = crate::chain::assemble(units, motion).expect("assembled");
        let stop = s.simulation.stop_time;
        let options = Options {
            start: 0.0,
            stop,
            step: s.simulation.step,
            record_interval: 0.01,
            progress: false,
            overrides: Vec::new(),
            schedule: crate::schedule::changes(&s).expect("schedule"),
            scheme: master::Scheme::GaussSeidel,
            ports_only: false,
            recording: Recording::default(),
        };
        let r = master::run(&mut system, &options).expect("ran");
        let (t, speed) = (
            r.series("time").expect("time"),
            r.series("bitrock.bit_speed").expect("bit speed"),
        );
        let window: Vec<f64> = t
            .iter()
            .zip(&speed)
            .filter(|(t, _)| **t >= stop - 10.0 - 1e-9)
            .map(|(_, w)| *w)
            .collect();
        let (severity, stuck) = crate::results::stick_slip(&window);
        let first = t
            .iter()
            .zip(&speed)
            .find(|(t, w)| **t > 1.0 && **w < 0.1)
            .map(|(t, _)| *t);
        (severity, stuck, first)
    }

    /// Issue 24: the mitigating modes tuned at export from this string, with the WOB brought
    /// on at the rate tuned to it (3.4 kN/s: 80 kN at 23.6 s), keep the bit turning through
    /// the start from rest and the WOB ramp and hold 80 kN. Measured: soft_torque severity
    /// 0.05, z_torque 0.10, never stuck (without the ramp z_torque sticks at 5.7 s, 1.77 and
    /// 54 %; the stiff drive sticks either way; tools/length_sweep.py). ≈ 1.5 s of CPU each.
    #[test]
    fn soft_torque_holds_on_the_3200m_string_at_80_kn() {
        let (severity, stuck, first) = long_string("soft_torque", &[], "");
        assert!(severity < 0.2, "soft_torque: severity {severity:.3}");
        assert_eq!(stuck, 0.0, "soft_torque: stuck {:.0} %", 100.0 * stuck);
        assert_eq!(first, None, "soft_torque: the bit stuck");
    }

    #[test]
    fn z_torque_holds_on_the_3200m_string_at_80_kn() {
        let (severity, stuck, first) = long_string("z_torque", &[], "");
        assert!(severity < 0.2, "z_torque: severity {severity:.3}");
        assert_eq!(stuck, 0.0, "z_torque: stuck {:.0} %", 100.0 * stuck);
        assert_eq!(first, None, "z_torque: the bit stuck");
    }

    /// A WOB set-point step by the schedule (40 to 80 kN at 25 s, drilling steadily at 40 kN)
    /// is followed at the ramp's rate (80 kN at 36.8 s), and the mitigating modes keep the
    /// bit turning through it. Measured: soft_torque severity 0.08, z_torque 0.12 over the
    /// last 10 s, never stuck; the plain auto-driller, taking the step at once, sticks both
    /// (soft_torque at 29.5 s, 3.15 and 72 %; z_torque at 34.4 s, 2.08 and 61 %).
    #[test]
    fn the_mitigating_modes_keep_turning_through_a_wob_step_on_the_3200m_string() {
        let step = "[[schedule]]\nat = 25.0\ntopdrive.wob_setpoint = 80e3\n";
        for mode in ["soft_torque", "z_torque"] {
            let (severity, stuck, first) =
                long_string(mode, &["operation.wob_setpoint=40e3"], step);
            assert!(severity < 0.2, "{mode}: severity {severity:.3}");
            assert_eq!(stuck, 0.0, "{mode}: stuck {:.0} %", 100.0 * stuck);
            assert_eq!(first, None, "{mode}: the bit stuck");
        }
    }

    /// Every number of two JSON values, paired in order (same shape required).
    fn numbers(
        a: &serde_json::Value,
        b: &serde_json::Value,
        path: &str,
        out: &mut Vec<(String, f64, f64)>,
    ) {
        use serde_json::Value::*;
        match (a, b) {
            (Number(x), Number(y)) => {
                out.push((path.into(), x.as_f64().unwrap(), y.as_f64().unwrap()))
            }
            (Array(x), Array(y)) if x.len() == y.len() => {
                for (k, (x, y)) in x.iter().zip(y).enumerate() {
                    numbers(x, y, &format!("{path}[{k}]"), out);
                }
            }
            (Object(x), Object(y)) if x.len() == y.len() => {
                for (k, v) in x {
                    numbers(v, &y[k], &format!("{path}.{k}"), out);
                }
            }
            (x, y) => assert_eq!(x, y, "{path}"),
        }
    }

    /// Issue 24: the J-well in oilfield units (survey CSV in ft, 8 1/2 in hole, 5 in DP, rpm,
    /// klbf, ppg, gpm) and the same case written in SI by hand read to the same units'
    /// configurations and run the same: every configured number within 1e-12 (five differ in
    /// their last bit: the same exact products taken in another order, e.g. 25 × (1000 lbf)
    /// against 25000 lb × g), the string on the bit (no BHA: the test's cost, ≈ 1 s) the same
    /// time series within 1e-6 of each signal's range over 10 s. Measured by scaling the SI
    /// twin's WOB set-point: as written the series differ by 8.3e-9 of their range (the last
    /// bits grown); by uom's rounding of the pound-force (× 1 + 3.6e-8) 8.6e-8, which only
    /// the configuration check catches; by 1e-4, 1.3e-4.
    #[test]
    fn a_field_unit_scenario_runs_as_its_si_twin() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let read = |path: std::path::PathBuf| {
            crate::units::checked(Scenario::read_file(&path, &[]).expect("reads")).expect("checked")
        };
        let field = read(root.join("../scenarios/field-units-j-well.toml"));
        let si = read(root.join("tests/data/j-well-si.toml"));
        let configs = |s: &Scenario| {
            serde_json::json!({
                "topdrive": crate::configs::topdrive_config(s, crate::units::steady_torque(s)),
                "drillstring": crate::configs::drillstring_config(s),
                "bha": crate::configs::bha_config(s, crate::units::bit_contact(s).unwrap()).unwrap(),
            })
        };
        let mut pairs = Vec::new();
        numbers(&configs(&field), &configs(&si), "", &mut pairs);
        assert!(pairs.len() > 100, "{} numbers compared", pairs.len());
        for (path, a, b) in &pairs {
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
                "{path}: field {a}, SI {b}"
            );
        }
        let run = |s: &Scenario| {
            let names: Vec<String> = ["topdrive", "drillstring", "bitrock"]
                .iter()
                .map(|x| x.to_string())
                .collect();
            let units = crate::monolithic::units(s, &names).expect("units");
            let motion = crate::chain::source_motion(s, "topdrive").expect("motion");
            let mut system = crate::chain::assemble(units, motion).expect("assembled");
            let options = Options {
                start: 0.0,
                stop: 10.0,
                step: s.simulation.step,
                record_interval: 0.01,
                progress: false,
                overrides: Vec::new(),
                schedule: Vec::new(),
                scheme: master::Scheme::GaussSeidel,
                ports_only: false,
                recording: Recording::default(),
            };
            master::run(&mut system, &options).expect("ran")
        };
        let (a, b) = (run(&field), run(&si));
        assert_eq!(a.columns, b.columns);
        for (k, name) in a.columns.iter().enumerate() {
            let (x, y) = (a.series(name).unwrap(), b.series(name).unwrap());
            let range = x.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
            let worst = x
                .iter()
                .zip(&y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-6 * range,
                "column {k} {name}: differs by {worst:e} of {range:e}"
            );
        }
        // It drills: the WOB comes on towards 25 klbf and the bit turns.
        let wob = a.series("bitrock.bit_force").unwrap();
        let speed = a.series("bitrock.bit_speed").unwrap();
        let last = wob.last().unwrap().abs();
        assert!(last > 50e3, "WOB {last} N at 10 s");
        let turning = speed[speed.len() - 100..].iter().sum::<f64>() / 100.0;
        assert!(
            turning > 6.0,
            "bit speed {turning} rad/s over the last second"
        );
    }

    #[test]
    fn set_parses_unit_variable_value() {
        assert_eq!(
            parse_set("topdrive.speed_setpoint=0").expect("ok"),
            ("topdrive".into(), "speed_setpoint".into(), 0.0)
        );
        assert!(parse_set("speed=1")
            .unwrap_err()
            .contains("unit.variable=value"));
        assert!(parse_set("a.b=x").unwrap_err().contains("not a number"));
    }
}
