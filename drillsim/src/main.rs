//! `drillsim`: scenario file → FMUs (and, later, co-simulation results).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod buckling;
mod chain;
mod check_fmu;
mod configs;
mod depth_log;
mod describe;
mod export;
mod friction_fit;
mod hole;
mod keys;
mod legacy;
mod monolithic;
mod mwd;
mod pack;
mod platforms;
mod plots;
mod profiles;
mod report;
mod results;
mod risk;
mod run;
mod scenario;
mod schedule;
mod section;
mod shown;
mod ssp;
mod survey_file;
mod sweep;
mod td;
mod torque_drag;
mod units;

use scenario::Scenario;

/// The scenario used when none is given: the thesis's horizontal well. Built into the binary,
/// so an installed `drillsim` finds it from any directory.
const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/septimus-horizontal.toml");
const DEFAULT_SCENARIO_FILE: &str = "scenarios/septimus-horizontal.toml";

#[derive(Parser)]
#[command(
    name = "drillsim",
    version,
    about = "Drill-string vibration in deviated wells, as FMI 2.0 Co-Simulation units"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the parameter reference of every unit (docs/PARAMETERS.md), made from the
    /// units' own parameter declarations.
    Parameters,
    /// Print docs/UNITS.md: every unit a scenario or survey file may use, and what each unit
    /// system shows.
    Units,
    /// Print the tables of docs/PORTS.md §2 (the port variables), §3 (the connections), §4.2
    /// (the direct feedthrough) and §6.1 (the interface linearisation), made from the port
    /// declaration (fmi2::port).
    Ports,
    /// Build the FMU binaries (release) and write one .fmu per unit.
    Build {
        /// Scenario file (default: scenarios/septimus-horizontal.toml).
        scenario: Option<PathBuf>,
        /// Output directory for the .fmu files.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Change a value of the scenario before it is read, `key.path=value` (repeatable).
        #[arg(long)]
        with: Vec<String>,
    },
    /// Read and check a scenario file; print what it describes.
    Check {
        scenario: Option<PathBuf>,
        /// Unit system of what is printed: si, metric or field (default: the scenario's
        /// `[simulation] units`, else si).
        #[arg(long)]
        units: Option<String>,
    },
    /// Export the FMUs and co-simulate them: results.csv (or --results), summary.json and plots
    /// in --out.
    Run {
        scenario: Option<PathBuf>,
        #[command(flatten)]
        run: RunFlags,
        /// Step the physics crates in this process instead of the FMUs (the reference).
        #[arg(long)]
        monolithic: bool,
        /// No PNG plots.
        #[arg(long)]
        no_plots: bool,
        /// Record depth profiles every INTERVAL seconds into profiles.csv (tension, torque,
        /// side force and speed of every string segment; lateral displacement, contact force
        /// and bending stress of the BHA) and draw profiles.png (default: the scenario's
        /// `[simulation] profiles`, else none).
        #[arg(long, value_name = "INTERVAL")]
        profiles: Option<f64>,
        /// The drilling log's depth bin (depth_log.csv, depth_log.png): a length ("0.05 m",
        /// "0.2 ft"; a bare number in metres). Default: the scenario's `[simulation]
        /// log_interval`, else 1, 2 or 5 × 10^k in the depth unit shown, about 30 bins over the
        /// depth the run drills.
        #[arg(long, value_name = "LENGTH")]
        log_interval: Option<String>,
        /// Write MWD-style downhole channels: mwd.csv, every channel of the BHA's sensors at
        /// RATE ("100 Hz", "1 kHz"; a bare number in Hz), each sample the mean of the records
        /// over its period (RATE must divide the record's rate), and mwd_summary.csv, per
        /// second the lateral and axial g (peak, RMS), the collar speed (min, max, mean) and the
        /// lateral shocks above 15, 25, 50 g.
        #[arg(long, value_name = "RATE")]
        mwd: Option<String>,
        /// The results file, in --out (or a path elsewhere); its extension chooses the format:
        /// .csv (text, every value exact) or .parquet (Apache Parquet: a ninth of the size,
        /// time exact, metres and radians to 2^-30, the rest in single precision).
        #[arg(long, value_name = "FILE", default_value = "results.csv")]
        results: PathBuf,
    },
    /// Write drilling.ssp (SSP 1.0) from the unit FMUs in a directory.
    ///
    /// The units are found by their ports (docs/PORTS.md §2), not by their file names: one FMU
    /// per role (topdrive, drillstring, bha, bitrock). A role no FMU in the directory fits, or
    /// one that two FMUs fit, is refused naming the role and the files — except drillsim's own
    /// bit–rock units (one per law), between which the scenario's [bit_rock] law chooses.
    /// FMUs that fit no role are listed and left out.
    ///
    /// --replace ROLE=FILE.fmu puts another FMU (a vendor's) in the role: it must have every
    /// port variable of the role (§2; it is refused naming the one it lacks). The connections
    /// it cannot take (the optional §6 variables it does not declare) are dropped with the
    /// connectors only they used, the parameter values of the unit it replaces are kept for
    /// the parameters it declares; every dropped and kept item is listed. The components keep
    /// their role names; each FMU goes under resources/ by its file name.
    Ssp {
        scenario: Option<PathBuf>,
        /// Directory with the .fmu files; drilling.ssp is written there unless --out says.
        #[arg(long, default_value = "out")]
        fmus: PathBuf,
        /// ROLE=FILE.fmu: this FMU plays the role instead of the directory's (repeatable).
        #[arg(long)]
        replace: Vec<String>,
        /// Leave a role out on purpose (repeatable): the chain is bridged as `run --skip` does,
        /// e.g. --skip bha connects the string to the bit.
        #[arg(long)]
        skip: Vec<String>,
        /// The SSP file to write (default: DIR/drilling.ssp).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Check an FMU from elsewhere against one unit's port contract (docs/PORTS.md).
    ///
    /// Checks FMI 2.0 Co-Simulation (fmiVersion, CoSimulation element); a binary for this host
    /// (binaries/linux64/<modelIdentifier>.so on Linux); every port variable of the role
    /// present, Real, of its causality, continuous, with the unit of docs/PORTS.md §2 (a
    /// missing unit is a problem too). The optional §6 variables (and a string's or BHA's
    /// mud_flow_rate) are reported as offered or not offered, and checked where offered.
    ///
    /// Then a sign test through the FMI C API from the unit's start values, at a 1e-4 s step.
    /// bitrock: the bit pressed down at 0.01 m/s while turning at 10 rad/s for 0.5 s ends with
    /// bit_force > 0 and bit_torque > 0, and bit_force is never negative. drillstring: against
    /// an instance whose top keeps its start motion, the top pulled up at 0.1 m/s for 0.01 s
    /// lowers top_force (more tension), turned 1 rad/s faster it raises top_torque. bha: the
    /// same, pushed down at 0.1 m/s raises top_force (more compression), turned faster raises
    /// top_torque. topdrive: after 1 s with speed_setpoint at 5 rad/s (if it has one) and the
    /// other inputs at their start values, quill_speed > 0 and quill_angle has grown.
    ///
    /// Prints each problem naming the variable; exit status 1 if the FMU does not fit.
    CheckFmu {
        /// The .fmu file.
        fmu: PathBuf,
        /// The unit it is to replace.
        #[arg(long, value_enum)]
        role: check_fmu::Role,
        /// Seconds one FMI call may take before the unit is reported as hanging (the FMU runs
        /// in a process of its own, so a crash, exit or hang is a problem reported, not the end
        /// of the check).
        #[arg(long, default_value_t = master::isolated::DEFAULT_CALL_TIMEOUT)]
        unit_timeout: f64,
    },
    /// Not for users: host one unit's library for a master in another process (`--isolate`).
    #[command(hide = true)]
    UnitHost {
        dir: PathBuf,
        binary: String,
        guid: String,
        name: String,
    },
    /// Run every case of a parameter grid on a Dask cluster: sweep.csv and stability_map.png.
    ///
    /// Each --grid is `unit.variable=start:stop:count` or `unit.variable=a,b,c` (a Real
    /// parameter or input of a unit, or `topdrive.control=stiff,soft_torque,z_torque`); the
    /// cases are every combination. The run options (--stop, --skip, --set, --with, ...) apply
    /// to every case; --out is the sweep's directory. A sweep run again skips the cases
    /// sweep.csv already has (failed ones are run again).
    Sweep {
        scenario: Option<PathBuf>,
        #[command(flatten)]
        run: RunFlags,
        /// A grid axis (repeatable).
        #[arg(long, required = true)]
        grid: Vec<String>,
        /// A running Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a local cluster).
        #[arg(long)]
        scheduler: Option<String>,
        /// Workers of the local cluster (one case at a time each).
        #[arg(long, default_value_t = 2)]
        workers: usize,
        /// Wall-clock limit of one case [s]; a case over it is recorded as failed.
        #[arg(long, default_value_t = 3600.0)]
        case_timeout: f64,
    },
    /// Overlay signals of several runs in one PNG, one panel per signal, e.g.
    /// `drillsim plot --run stiff=out1/results.csv --run z=out2/results.csv
    /// --signal bitrock.bit_speed --signal topdrive.surface_torque:1e-3 --out fig.png`.
    Plot {
        /// `label=FILE`, a run's results file, CSV or Parquet (repeatable).
        #[arg(long, required = true)]
        run: Vec<String>,
        /// A column of the results files, optionally `:scale` (repeatable).
        #[arg(long, required = true)]
        signal: Vec<String>,
        #[arg(long, default_value = "")]
        title: String,
        #[arg(long)]
        out: PathBuf,
    },
    /// Steady torque and drag over bit depth: pick-up, slack-off and rotating hook loads and
    /// surface torque, off bottom and drilling at the WOB set-point, for several open-hole
    /// friction factors: torque_drag.csv and broomstick.png in --out.
    ///
    /// Computed by the drill-string unit's own steady balance, the BHA below it as soft
    /// string; the string at a bit depth is the scenario's string less what a trip took off
    /// at the top. Friction is the combined element with static = kinetic = the factor.
    /// Lengths and speeds take units (`--shoe 1524m`, `--every "100 ft"`, `--trip-speed
    /// "60 ft/min"`); a bare number is SI. With --measured FILE.csv (bit depth and any of
    /// pick-up, slack-off, rotating, torque, units in the headers: `Bit depth (ft)`,
    /// `Pick-up (klbf)`), the open-hole factor (and with --shoe the cased-hole one) is
    /// fitted to the readings in least squares, printed with its standard error and misfit,
    /// and the readings are drawn over the chart.
    Td {
        scenario: Option<PathBuf>,
        #[command(flatten)]
        td: td::TdArgs,
        /// Change a value of the scenario file before it is read (repeatable).
        #[arg(long)]
        with: Vec<String>,
    },
    /// Real-time factors, medians of interleaved runs: the scenario under the Rust master, the
    /// monolithic loop and the fmpy master (with each unit's share of the time), the string
    /// alone (3337 m at 10 m segments, off bottom, 60 rpm), the cost of x2 and x4 string
    /// segments and BHA bodies.
    Bench {
        scenario: Option<PathBuf>,
        #[command(flatten)]
        run: RunFlags,
        /// Runs of each case (the medians are reported).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Also double the step until the run leaves the base step's results.
        #[arg(long)]
        largest_step: bool,
    },
}

#[derive(clap::Args)]
struct RunFlags {
    /// Simulated time [s] (default: the scenario's stop_time).
    #[arg(long)]
    stop: Option<f64>,
    /// Communication step [s] (default: the scenario's step).
    #[arg(long)]
    step: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Use the .fmu files in this directory instead of exporting them.
    #[arg(long)]
    fmus: Option<PathBuf>,
    /// Leave a unit out of the chain (repeatable), e.g. --skip bha wires the string to the bit.
    #[arg(long)]
    skip: Vec<String>,
    /// Output interval of the results file [s].
    #[arg(long, default_value_t = 1e-3)]
    record: f64,
    /// Indicators over the last this many seconds (default: half the run, at most 5 s).
    #[arg(long)]
    window: Option<f64>,
    /// Start value of an input or parameter, `unit.variable=value` (repeatable; an Integer
    /// takes a whole number, a Boolean 0 or 1), e.g. --set topdrive.speed_setpoint=0,
    /// --set topdrive.drive_mode=1.
    #[arg(long)]
    set: Vec<String>,
    /// Change a value of the scenario file before it is read, `key.path=value` (repeatable),
    /// e.g. --with top_drive.drive_mode=variable_frequency --with top_drive.control.mode=z_torque.
    #[arg(long)]
    with: Vec<String>,
    /// Coupling scheme: Gauss-Seidel bottom-up (the default), top-down, or Jacobi (every
    /// unit from the same communication point), as other masters step.
    #[arg(long, value_enum, default_value = "gauss-seidel")]
    scheme: master::Scheme,
    /// Connect only the six variables of each port, without the optional interface
    /// linearisation (what a vendor unit that does not offer it gets; docs/PORTS.md §6).
    #[arg(long)]
    ports_only: bool,
    /// Run the system of this SSP 1.0 file (components, connections, parameter values; any
    /// FMUs that honour docs/PORTS.md, under any names) instead of a scenario's FMUs.
    #[arg(long, conflicts_with_all = ["fmus", "skip", "with"])]
    ssp: Option<PathBuf>,
    /// Which units run in a process of their own, where a crash, exit or hang of the unit's
    /// library is an error naming the unit and the call instead of the end of drillsim:
    /// `foreign` (the default) isolates every FMU whose library this machine's drillsim did not
    /// build; `always`; `never`.
    #[arg(long, value_enum, default_value = "foreign")]
    isolate: master::isolated::Mode,
    /// Unit system of the printed indicators: si, metric or field (default: the scenario's
    /// `[simulation] units`, else si); other than si, results-<system>.csv is written too.
    #[arg(long)]
    units: Option<String>,
    /// Seconds one FMI call of an isolated unit may take before it is stopped as hanging.
    #[arg(long, default_value_t = master::isolated::DEFAULT_CALL_TIMEOUT)]
    unit_timeout: f64,
}

impl RunFlags {
    fn args(self, monolithic: bool, plots: bool) -> run::RunArgs {
        use std::io::IsTerminal;
        run::RunArgs {
            stop: self.stop,
            step: self.step,
            out: self.out,
            monolithic,
            fmus: self.fmus,
            skip: self.skip,
            record: self.record,
            results: PathBuf::from("results.csv"),
            window: self.window,
            plots,
            progress: std::io::stderr().is_terminal(),
            set: self.set,
            scheme: self.scheme,
            ports_only: self.ports_only,
            ssp: self.ssp,
            isolation: master::isolated::Isolation {
                mode: self.isolate,
                call_timeout: self.unit_timeout,
            },
            units: self.units,
            profiles: None,
            log_interval: None,
            mwd: None,
        }
    }
}

/// Everything a scenario is checked for before it is used: what it and each unit refuse
/// (`units::checked`), then its schedule against its chain's units (`schedule::check`).
fn checked(s: Scenario) -> Result<Scenario, String> {
    let s = units::checked(s)?;
    schedule::check(&s)?;
    Ok(s)
}

fn load(path: Option<PathBuf>) -> Result<Scenario, String> {
    load_with(path, &[])
}

fn load_with(path: Option<PathBuf>, with: &[String]) -> Result<Scenario, String> {
    match path {
        Some(path) => Scenario::read_file(&path, with)
            .and_then(checked)
            .map_err(|e| {
                // read_file names the file already.
                if e.starts_with("scenario ") || e.starts_with("cannot read") {
                    e
                } else {
                    format!("scenario {}: {e}", path.display())
                }
            }),
        None => Scenario::read(DEFAULT_SCENARIO, with)
            .and_then(checked)
            .map_err(|e| format!("scenario {DEFAULT_SCENARIO_FILE} (built in): {e}")),
    }
}

fn plot(runs: &[String], signals: &[String], title: &str, out: &Path) -> Result<(), String> {
    let runs = runs
        .iter()
        .map(|r| {
            r.split_once('=')
                .map(|(l, p)| (l.to_string(), PathBuf::from(p)))
                .ok_or_else(|| format!("--run {r}: expected label=FILE (results.csv, .parquet)"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let signals = signals
        .iter()
        .map(|s| match s.rsplit_once(':') {
            Some((name, scale)) => scale
                .parse()
                .map(|k| (name.to_string(), k))
                .map_err(|_| format!("--signal {s}: scale '{scale}' is not a number")),
            None => Ok((s.clone(), 1.0)),
        })
        .collect::<Result<Vec<_>, _>>()?;
    plots::overlay(out, title, &runs, &signals)?;
    eprintln!("drillsim: wrote {}", out.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Build {
            scenario,
            out,
            with,
        } => load_with(scenario, &with)
            .and_then(|s| export::build(&s, &out).and_then(|()| ssp::write(&s, &out).map(|_| ()))),
        Command::Run {
            scenario,
            run,
            monolithic,
            no_plots,
            profiles,
            log_interval,
            mwd,
            results,
        } => {
            let with = run.with.clone();
            let quantity = |flag: &str, text: Option<String>, si: &str| {
                text.map(|t| quantity::parse(&t, si).map_err(|e| format!("{flag} {t}: {e}")))
                    .transpose()
            };
            let args = quantity("--log-interval", log_interval, "m").and_then(|log_interval| {
                Ok(run::RunArgs {
                    profiles,
                    log_interval,
                    mwd: quantity("--mwd", mwd, "Hz")?,
                    results,
                    ..run.args(monolithic, !no_plots)
                })
            });
            args.and_then(|args| match (&args.ssp, scenario) {
                (Some(_), Some(_)) => Err("give a scenario or --ssp FILE, not both".into()),
                (Some(_), None) if monolithic => {
                    Err("--monolithic steps the physics of a scenario; it cannot run an SSP".into())
                }
                (Some(path), None) => run::run_ssp(path, &args),
                (None, scenario) => load_with(scenario, &with).and_then(|s| run::run(&s, &args)),
            })
        }
        Command::Sweep {
            scenario,
            run,
            grid,
            scheduler,
            workers,
            case_timeout,
        } => {
            let with = run.with.clone();
            let text = match &scenario {
                Some(path) => std::fs::read_to_string(path)
                    .map_err(|e| format!("cannot read scenario {}: {e}", path.display())),
                None => Ok(DEFAULT_SCENARIO.to_string()),
            };
            let sweep_args = text.map(|scenario_text| sweep::SweepArgs {
                grid,
                scheduler,
                workers,
                case_timeout,
                with: with.clone(),
                scenario_text,
            });
            let args = run.args(false, false);
            sweep_args
                .and_then(|a| load_with(scenario, &with).and_then(|s| sweep::sweep(&s, &args, &a)))
        }
        Command::Plot {
            run,
            signal,
            title,
            out,
        } => plot(&run, &signal, &title, &out),
        Command::Ssp {
            scenario,
            fmus,
            replace,
            skip,
            out,
        } => replace
            .iter()
            .map(|r| ssp::parse_replace(r))
            .collect::<Result<Vec<_>, _>>()
            .and_then(|replace| {
                let request = ssp::Request { replace, skip, out };
                load(scenario).and_then(|s| ssp::write_with(&s, &fmus, &request).map(|_| ()))
            }),
        Command::Bench {
            scenario,
            run,
            repeat,
            largest_step,
        } => load_with(scenario, &run.with.clone())
            .and_then(|s| run::bench(&s, &run.args(false, false), repeat, largest_step)),
        Command::Td { scenario, td, with } => {
            load_with(scenario, &with).and_then(|s| td::run(&s, &td))
        }
        Command::CheckFmu {
            fmu,
            role,
            unit_timeout,
        } => check_fmu::run(&fmu, role, unit_timeout),
        Command::UnitHost {
            dir,
            binary,
            guid,
            name,
        } => return master::isolated::host(&dir, &binary, &guid, &name),
        Command::Parameters => {
            print!("{}", units::parameter_reference());
            Ok(())
        }
        Command::Units => {
            print!("{}", quantity::markdown());
            Ok(())
        }
        Command::Ports => {
            print!("{}", fmi2::port::markdown_blocks().join("\n"));
            Ok(())
        }
        Command::Check { scenario, units } => load(scenario)
            .and_then(|s| describe::check(&s, s.shown(units.as_deref())?))
            .map(|text| print!("{text}{}", describe::trajectory_picture())),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("drillsim: {message}");
            ExitCode::FAILURE
        }
    }
}
