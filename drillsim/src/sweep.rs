//! `drillsim sweep`: run every case of a parameter grid through the FMU set on a Dask cluster
//! and map the stick-slip severity (README "Sweeps").
//!
//! This side exports the FMUs (every control mode's gains are tuned into them at export),
//! reads and checks the grid against them before any case runs (an unknown variable, an empty
//! range, a value the unit refuses: each named), and writes the cases for
//! `drillsim/python/sweep.py`, which runs them on the workers, each as a `drillsim run` on the
//! FMUs, records each case as it finishes and writes `sweep.csv` from the records. Then it draws
//! `stability_map.png` from the CSV.

use std::path::Path;
use std::process::Command;

use serde_json::{json, Value};

use fmi2::enumeration::{Enumeration, Item};
use fmu_topdrive::control::ControlMode;
use master::overrides::apply_override;
use master::slave::Slave;

use crate::run::{self, RunArgs};
use crate::scenario::Scenario;

/// The grid axis named by words: the top drive's control mode, set as its `control_mode`.
const CONTROL: &str = "topdrive.control";
const CONTROL_VARIABLE: &str = "control_mode";
/// The words and the `control_mode` values: the items of the FMU's enumeration `ControlMode`.
const CONTROL_MODES: &[Item<ControlMode>] = ControlMode::ITEMS;

/// `unit.variable=value` for one axis value (the control mode's word as its item value).
fn set_text(name: &str, value: &str) -> String {
    match CONTROL_MODES.iter().find(|m| m.name == value) {
        Some(item) if name == CONTROL => {
            format!("topdrive.{CONTROL_VARIABLE}={}", item.variant.value())
        }
        _ => format!("{name}={value}"),
    }
}

/// One `--grid` axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub unit: String,
    pub variable: String,
    pub values: Vec<String>,
}

impl Axis {
    pub fn name(&self) -> String {
        format!("{}.{}", self.unit, self.variable)
    }
}

/// Parse `unit.variable=start:stop:count` (count values from start to stop, ends included) or
/// `unit.variable=a,b,c`.
pub fn parse_axis(text: &str) -> Result<Axis, String> {
    let bad =
        || format!("--grid {text}: expected unit.variable=start:stop:count or unit.variable=a,b,c");
    let (name, spec) = text.split_once('=').ok_or_else(bad)?;
    let (unit, variable) = name.trim().split_once('.').ok_or_else(bad)?;
    let (unit, variable, spec) = (unit.trim(), variable.trim(), spec.trim());
    if unit.is_empty() || variable.is_empty() {
        return Err(bad());
    }
    let number = |s: &str| -> Result<f64, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("--grid {text}: '{}' is not a number", s.trim()))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("--grid {text}: '{}' is not finite", s.trim()))
        }
    };
    let control = format!("{unit}.{variable}") == CONTROL;
    let values: Vec<String> = if spec.contains(':') && !control {
        let parts: Vec<&str> = spec.split(':').collect();
        let [start, stop, count] = parts[..] else {
            return Err(bad());
        };
        let (start, stop) = (number(start)?, number(stop)?);
        let count: usize = count.trim().parse().map_err(|_| {
            format!(
                "--grid {text}: the count '{}' is not a whole number",
                count.trim()
            )
        })?;
        match count {
            0 => return Err(format!("--grid {text}: empty range (count 0)")),
            1 if start != stop => {
                return Err(format!(
                    "--grid {text}: one value cannot span {start} to {stop}; give count >= 2 or start = stop"
                ))
            }
            1 => vec![number_text(start)],
            _ => (0..count)
                .map(|k| number_text(start + (stop - start) * k as f64 / (count - 1) as f64))
                .collect(),
        }
    } else {
        let items: Vec<&str> = spec.split(',').map(str::trim).collect();
        if items.iter().any(|s| s.is_empty()) {
            return Err(format!("--grid {text}: empty value in the list"));
        }
        if control {
            for v in &items {
                if !CONTROL_MODES.iter().any(|m| m.name == *v) {
                    return Err(format!(
                        "--grid {text}: control mode '{v}' is not one of {}",
                        CONTROL_MODES
                            .iter()
                            .map(|m| m.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
            }
            items.iter().map(|s| s.to_string()).collect()
        } else {
            items
                .iter()
                .map(|s| number(s).map(number_text))
                .collect::<Result<_, _>>()?
        }
    };
    let mut seen = Vec::new();
    for v in &values {
        if seen.contains(v) {
            return Err(format!("--grid {text}: {v} is given twice"));
        }
        seen.push(v.clone());
    }
    Ok(Axis {
        unit: unit.to_string(),
        variable: variable.to_string(),
        values,
    })
}

/// A value rounded to 12 significant digits, in the shortest text that reads back as it (so
/// 4.28 + 2 × 4 is "12.28", not "12.280000000000001"; the case runs with the value shown).
fn number_text(v: f64) -> String {
    let rounded: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    let s = format!("{rounded}");
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

pub struct SweepArgs {
    pub grid: Vec<String>,
    pub scheduler: Option<String>,
    pub workers: usize,
    /// Wall-clock limit of one case [s]; a case over it is recorded as failed.
    pub case_timeout: f64,
    /// Scenario overrides (`--with`), applied to every case.
    pub with: Vec<String>,
    pub scenario_text: String,
}

/// Check the axes against the units and the FMUs: every variable an input or parameter of a
/// unit that runs (Real, Integer or Boolean), every value accepted by that unit (set and
/// initialized on its own, with the run's `--set` values of that unit). Nothing runs before
/// this passes. Returns each axis' name and unit as its FMU declares it, for the map's axes.
fn check_axes(axes: &[Axis], dir: &Path, run: &RunArgs) -> Result<Vec<(String, String)>, String> {
    let units = run::available(dir, &run.skip);
    let fixed: Vec<(String, String, f64)> = run
        .set
        .iter()
        .map(|s| run::parse_set(s))
        .collect::<Result<_, _>>()?;
    let mut names = Vec::new();
    let mut axis_units = Vec::new();
    for axis in axes {
        let name = axis.name();
        if names.contains(&name) {
            return Err(format!("--grid {name} is given twice"));
        }
        names.push(name.clone());
        let variable = if name == CONTROL {
            CONTROL_VARIABLE
        } else {
            axis.variable.as_str()
        };
        if fixed
            .iter()
            .any(|(u, v, _)| *u == axis.unit && v == variable)
        {
            return Err(format!(
                "--grid {name}: also fixed by --set; give it one or the other"
            ));
        }
        if !units.contains(&axis.unit) {
            return Err(format!(
                "--grid {name}: no unit '{}' in this run (units: {})",
                axis.unit,
                units.join(", ")
            ));
        }
        let fmu = crate::chain::unit_fmu(dir, &axis.unit)
            .ok_or_else(|| format!("--grid {name}: no FMU for unit '{}'", axis.unit))?;
        for value in &axis.values {
            let (_, _, v) = run::parse_set(&set_text(&name, value))?;
            let mut unit = master::fmu::FmuSlave::load(&fmu, &axis.unit)?;
            let Some(declared) = unit.var(variable).map(|v| v.unit.clone()) else {
                return Err(format!(
                    "--grid {name}: unit '{}' has no variable '{variable}'",
                    axis.unit
                ));
            };
            if !axis_units.iter().any(|(n, _)| *n == name) {
                axis_units.push((name.clone(), declared));
            }
            let refused =
                |e: master::Error| format!("--grid {name}={value}: the unit refuses it: {e}");
            unit.enter_initialization(0.0, 1.0).map_err(refused)?;
            for (_, var, x) in fixed.iter().filter(|(u, ..)| *u == axis.unit) {
                apply_override(&mut unit, &axis.unit, var, *x).map_err(refused)?;
            }
            apply_override(&mut unit, &axis.unit, variable, v).map_err(refused)?;
            unit.exit_initialization().map_err(refused)?;
        }
    }
    Ok(axis_units)
}

/// Every combination of the axes' values, the first axis slowest.
fn cases(axes: &[Axis]) -> Vec<Vec<(String, String)>> {
    let mut out: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|case| {
                axis.values.iter().map(move |v| {
                    let mut c = case.clone();
                    c.push((axis.name(), v.clone()));
                    c
                })
            })
            .collect();
    }
    out
}

pub fn sweep(scenario: &Scenario, run: &RunArgs, args: &SweepArgs) -> Result<(), String> {
    if args.grid.is_empty() {
        return Err("sweep needs at least one --grid unit.variable=...".into());
    }
    if run.monolithic || run.ssp.is_some() {
        return Err("sweep runs a scenario's FMUs; --monolithic and --ssp do not apply".into());
    }
    if args.workers == 0 {
        return Err("--workers 0: a cluster needs at least one worker".into());
    }
    if !(args.case_timeout.is_finite() && args.case_timeout > 0.0) {
        return Err(format!(
            "--case-timeout {}: must be > 0 s",
            args.case_timeout
        ));
    }
    let axes: Vec<Axis> = args
        .grid
        .iter()
        .map(|g| parse_axis(g))
        .collect::<Result<_, _>>()?;
    run::options(scenario, run)?;
    std::fs::create_dir_all(&run.out)
        .map_err(|e| format!("cannot create {}: {e}", run.out.display()))?;

    // One FMU set for every case: the control modes' gains are all in it (tuned at export),
    // the mode is a parameter.
    let dir = run::fmu_dir(scenario, run.fmus.as_deref(), &run.out)?;
    let axis_units = check_axes(&axes, &dir, run)?;

    let cases: Vec<Value> = cases(&axes)
        .into_iter()
        .map(|case| {
            let key = case
                .iter()
                .map(|(n, v)| format!("{n}={v}"))
                .collect::<Vec<_>>()
                .join(";");
            let set: Vec<String> = run
                .set
                .iter()
                .cloned()
                .chain(case.iter().map(|(n, v)| set_text(n, v)))
                .collect();
            let inputs: serde_json::Map<String, Value> =
                case.iter().map(|(n, v)| (n.clone(), json!(v))).collect();
            json!({"key": key, "inputs": inputs, "set": set})
        })
        .collect();
    let mut options: Vec<String> = Vec::new();
    if let Some(stop) = run.stop {
        options.extend(["--stop".into(), stop.to_string()]);
    }
    if let Some(step) = run.step {
        options.extend(["--step".into(), step.to_string()]);
    }
    if let Some(window) = run.window {
        options.extend(["--window".into(), window.to_string()]);
    }
    options.extend(["--record".into(), run.record.to_string()]);
    if let Some(scheme) = clap::ValueEnum::to_possible_value(&run.scheme) {
        options.extend(["--scheme".into(), scheme.get_name().to_string()]);
    }
    for s in &run.skip {
        options.extend(["--skip".into(), s.clone()]);
    }
    if run.ports_only {
        options.push("--ports-only".into());
    }
    // Each case is a drillsim process of its own with a timeout already, and the FMUs are the
    // ones exported here: a remote worker that did not build them need not isolate them again.
    options.extend(["--isolate".into(), "never".into()]);
    let plan = json!({
        "scenario_name": scenario.meta.name,
        "scenario_text": args.scenario_text,
        "axes": axes.iter().map(Axis::name).collect::<Vec<_>>(),
        "fmus": std::fs::canonicalize(&dir).unwrap_or(dir.clone()),
        "with": args.with,
        "options": options,
        "cases": cases,
        "drillsim": std::env::current_exe().map_err(|e| e.to_string())?,
        "case_timeout": args.case_timeout,
    });
    let plan_path = run.out.join("sweep_cases.json");
    std::fs::write(
        &plan_path,
        serde_json::to_string_pretty(&plan).unwrap_or_default(),
    )
    .map_err(|e| format!("cannot write {}: {e}", plan_path.display()))?;

    let root = crate::pack::checkout()?;
    let python = root.join(".venv/bin/python");
    let script = root.join("drillsim/python/sweep.py");
    let mut command = Command::new(&python);
    command
        .arg(&script)
        .arg(&plan_path)
        .args(["--out", &run.out.display().to_string()]);
    match &args.scheduler {
        Some(address) => command.args(["--scheduler", address]),
        None => command.args(["--workers", &args.workers.to_string()]),
    };
    let status = command.status().map_err(|e| {
        format!(
            "cannot run {} (the project's venv: python3 -m venv .venv && .venv/bin/pip install -r tests/requirements.txt): {e}",
            python.display()
        )
    })?;
    if !status.success() {
        return Err(format!("{} failed ({status})", script.display()));
    }
    let csv = run.out.join("sweep.csv");
    let map = run.out.join("stability_map.png");
    let mut pictures = Vec::new();
    if crate::plots::stability_map(&csv, CONTROL, &axis_units, &map)? {
        eprintln!("drillsim: wrote {}", map.display());
        pictures.push(map);
    }
    let table = read_table(&csv)?;
    let title = format!("{}: sweep of {} cases", scenario.meta.name, table.1.len());
    let page = crate::report::Page {
        title: &title,
        description: &scenario.meta.description,
        case_sheet: None,
        warnings: Vec::new(),
        indicators: "",
        pictures: &pictures,
        notes: Vec::new(),
        files: crate::report::files_in(&run.out, &run.out.join("results.csv")),
        table: Some(table),
    };
    let report = crate::report::write(&run.out, &page)?;
    eprintln!("drillsim: wrote {}", report.display());
    Ok(())
}

/// sweep.csv as a header and rows of text.
fn read_table(csv: &std::path::Path) -> Result<(Vec<String>, Vec<Vec<String>>), String> {
    let mut reader =
        csv::Reader::from_path(csv).map_err(|e| format!("cannot read {}: {e}", csv.display()))?;
    let header = reader
        .headers()
        .map_err(|e| format!("{}: {e}", csv.display()))?
        .iter()
        .map(str::to_string)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.map(|r| r.iter().map(str::to_string).collect()))
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{}: {e}", csv.display()))?;
    Ok((header, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_lists_and_control_modes_parse() {
        let a = parse_axis("topdrive.wob_setpoint=50e3:100e3:3").expect("ok");
        assert_eq!(a.name(), "topdrive.wob_setpoint");
        assert_eq!(a.values, ["50000", "75000", "100000"]);
        let b = parse_axis("topdrive.speed_setpoint = 4, 6.28").expect("ok");
        assert_eq!(b.values, ["4", "6.28"]);
        let c = parse_axis("topdrive.control=stiff,z_torque").expect("ok");
        assert_eq!(c.values, ["stiff", "z_torque"]);
        assert_eq!(parse_axis("x.y=2:2:1").expect("ok").values, ["2"]);
        let d = parse_axis("x.y=4.28:14.28:6").expect("ok");
        assert_eq!(
            d.values,
            ["4.28", "6.28", "8.28", "10.28", "12.28", "14.28"]
        );
        assert_eq!(cases(&[a, b]).len(), 6);
    }

    #[test]
    fn bad_grids_are_refused_naming_the_problem() {
        for (grid, says) in [
            ("topdrive.wob_setpoint=1:2:0", "empty range"),
            ("topdrive.wob_setpoint=", "empty value"),
            ("topdrive.wob_setpoint=1,,2", "empty value"),
            ("topdrive.wob_setpoint=1:2", "expected unit.variable"),
            ("wob=1,2", "expected unit.variable"),
            ("topdrive.wob_setpoint=1:x:3", "'x' is not a number"),
            ("topdrive.wob_setpoint=1:2:2.5", "not a whole number"),
            ("topdrive.wob_setpoint=1:2:1", "one value cannot span"),
            ("topdrive.wob_setpoint=1,1", "given twice"),
            ("topdrive.wob_setpoint=inf,1", "not finite"),
            ("topdrive.control=stiff,soft", "'soft' is not one of"),
        ] {
            let e = parse_axis(grid).unwrap_err();
            assert!(e.contains(says) && e.contains(grid), "{grid}: {e}");
        }
    }
}
