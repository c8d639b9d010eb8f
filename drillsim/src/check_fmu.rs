//! `drillsim check-fmu FILE.fmu --role ROLE`: does an FMU from elsewhere fit one unit's place in
//! the set? It checks what docs/PORTS.md asks of the role — FMI 2.0 Co-Simulation, a binary for
//! this host, every port variable of §2 with its type, causality, variability and unit, the
//! optional §6 variables where offered — and then runs a short sign test through the FMU's C API
//! with the master's loader. It reports; it changes nothing.
//!
//! The sign tests (one per role, [`sign_test`]) start from the unit's own start values and
//! check only what holds for any physical unit of that role:
//! - bitrock: the bit pressed down at 0.01 m/s while turning at 10 rad/s for 0.5 s (5 mm,
//!   enough to close a small gap) gives `bit_force` > 0 and `bit_torque` > 0 at the end, and
//!   `bit_force` is never negative;
//! - drillstring: against an instance whose top is held at its start motion, the top pulled up
//!   at 0.1 m/s for 0.01 s gives a lower `top_force` (more tension), the top turned 1 rad/s
//!   faster a higher `top_torque`;
//! - bha: the same with the top pushed down at 0.1 m/s: a higher `top_force` (compression), and
//!   turned faster: a higher `top_torque`;
//! - topdrive: with `speed_setpoint` at 5 rad/s (if the unit has one) and every other input at
//!   its start value, after 1 s `quill_speed` > 0 and `quill_angle` has grown (the motor turns
//!   the quill clockwise from above).
//!
//! The differential form of the string and BHA tests is why they hold from any start state: a
//! unit that starts off equilibrium moves on its own, and only the difference from the held
//! instance is the response to the push. The push lasts 0.01 s, shorter than the time an axial
//! or torsional wave takes down and back up any string or BHA of more than a few metres, so
//! the response at the top is the top link's own and cannot yet have reversed.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use fmi_schema::fmi2::{
    Fmi2ModelDescription, ScalarVariableElement, SimpleTypeElement, Variability,
};

use master::archive;
use master::fmu::{fmi_version, host_platform, parse_description, real_units};
use master::isolated::{self, Isolation, Mode};
use master::slave::Slave;

/// The unit an FMU is checked as: its place in the chain of docs/PORTS.md §3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Role {
    Bitrock,
    Bha,
    Drillstring,
    Topdrive,
}

impl Role {
    /// The role called `name` in docs/PORTS.md (`bitrock`, `bha`, `drillstring`, `topdrive`).
    pub fn named(name: &str) -> Option<Role> {
        [Role::Bitrock, Role::Bha, Role::Drillstring, Role::Topdrive]
            .into_iter()
            .find(|r| r.unit() == name)
    }

    /// The unit's name in docs/PORTS.md and in drillsim's chain (chain.rs).
    pub fn unit(self) -> &'static str {
        match self {
            Role::Bitrock => "bitrock",
            Role::Bha => "bha",
            Role::Drillstring => "drillstring",
            Role::Topdrive => "topdrive",
        }
    }
}

/// A variable docs/PORTS.md asks of the role.
#[derive(Debug, Clone, PartialEq)]
pub struct Expected {
    pub name: String,
    /// `input` or `output`.
    pub causality: &'static str,
    pub unit: &'static str,
}

/// The role's port variables (§2, required) and the optional ones it may offer, as the
/// declaration (`fmi2::port::ROLES`) has them: each port's six, the top drive's mud flow; the
/// ports' extensions (§6) and the mud flow a string or BHA takes.
pub fn contract(role: Role) -> (Vec<Expected>, Vec<Expected>) {
    let expected = |rows: Vec<(String, fmi2::port::Direction, &'static str)>| {
        rows.into_iter()
            .map(|(name, direction, unit)| Expected {
                name,
                causality: direction.as_str(),
                unit,
            })
            .collect()
    };
    match fmi2::port::role(role.unit()) {
        Some(r) => (expected(r.required()), expected(r.optional())),
        None => (Vec::new(), Vec::new()),
    }
}

/// A variable as the FMU's modelDescription.xml declares it.
struct Declared {
    causality: String,
    /// `Real`, `Integer`, `Boolean`, `String`, `Enumeration`.
    type_name: &'static str,
    variability: Variability,
    /// The `unit` of `<Real>`, or else of the `SimpleType` it declares (FMI 2.0 §2.2.3).
    unit: Option<String>,
}

fn declared_variables(
    md: &Fmi2ModelDescription,
    xml: &str,
) -> Result<HashMap<String, Declared>, String> {
    let explicit_units = real_units(xml)?;
    let type_units: HashMap<&str, &str> = md
        .type_definitions
        .iter()
        .flat_map(|t| t.types.iter())
        .filter_map(|t| match &t.elem {
            SimpleTypeElement::Real(r) => r.unit.as_deref().map(|u| (t.name.as_str(), u)),
            _ => None,
        })
        .collect();
    let mut declared = HashMap::new();
    for v in &md.model_variables.variables {
        let (type_name, declared_type) = match &v.elem {
            ScalarVariableElement::Real(r) => ("Real", r.declared_type.as_deref()),
            ScalarVariableElement::Integer(_) => ("Integer", None),
            ScalarVariableElement::Boolean(_) => ("Boolean", None),
            ScalarVariableElement::String => ("String", None),
            ScalarVariableElement::Enumeration => ("Enumeration", None),
        };
        let unit = explicit_units.get(&v.name).cloned().or_else(|| {
            declared_type
                .and_then(|t| type_units.get(t))
                .map(|u| u.to_string())
        });
        declared.insert(
            v.name.clone(),
            Declared {
                causality: master::fmu::causality_name(&v.causality).into(),
                type_name,
                // FMI 2.0: continuous when the attribute is absent.
                variability: v.variability.unwrap_or_default(),
                unit,
            },
        );
    }
    Ok(declared)
}

/// What is wrong with a declared variable against what the contract asks.
fn mismatches(want: &Expected, got: &Declared) -> Vec<String> {
    let name = &want.name;
    let mut wrong = Vec::new();
    if got.type_name != "Real" {
        wrong.push(format!("{name}: declared {}, must be Real", got.type_name));
        // Causality, variability and unit of a non-Real say nothing more.
        return wrong;
    }
    if got.causality != want.causality {
        wrong.push(format!(
            "{name}: causality {}, must be {}",
            got.causality, want.causality
        ));
    }
    if got.variability != Variability::Continuous {
        wrong.push(format!(
            "{name}: variability {}, must be continuous",
            got.variability
        ));
    }
    match got.unit.as_deref() {
        None => wrong.push(format!("{name}: no unit, must be {}", want.unit)),
        Some(unit) if unit != want.unit => {
            wrong.push(format!("{name}: unit {unit}, must be {}", want.unit))
        }
        Some(_) => {}
    }
    wrong
}

/// What the check found: lines to read and problems that make the FMU unfit.
#[derive(Default)]
struct Report {
    lines: Vec<String>,
    problems: Vec<String>,
}

/// Check `fmu` as `role`, print the report, and fail (with a one-line verdict) if it does not fit.
pub fn run(fmu: &Path, role: Role, unit_timeout: f64) -> Result<(), String> {
    let isolation = Isolation {
        mode: Mode::Always,
        call_timeout: unit_timeout,
    };
    isolation.check()?;
    let report = check(fmu, role, isolation);
    let mut out = String::new();
    for line in &report.lines {
        let _ = writeln!(out, "{line}");
    }
    for problem in &report.problems {
        let _ = writeln!(out, "problem: {problem}");
    }
    let file = fmu.display();
    let role = role.unit();
    if report.problems.is_empty() {
        let _ = writeln!(out, "{file} fits the {role} contract (docs/PORTS.md)");
        print!("{out}");
        Ok(())
    } else {
        print!("{out}");
        let n = report.problems.len();
        Err(format!(
            "{file} does not fit the {role} contract (docs/PORTS.md): {n} problem{}",
            if n == 1 { "" } else { "s" }
        ))
    }
}

/// The file's modelDescription.xml (bounded: [`archive::read_text`]) and the names of its
/// entries.
fn read_archive(fmu: &Path) -> Result<(String, Vec<String>), String> {
    let file =
        std::fs::File::open(fmu).map_err(|e| format!("cannot open {}: {e}", fmu.display()))?;
    let archive = zip::ZipArchive::new(file).map_err(|e| {
        format!(
            "{} is not a zip archive (an FMU is one): {e}",
            fmu.display()
        )
    })?;
    let entries = archive.file_names().map(str::to_string).collect();
    let xml = archive::read_text(fmu, "modelDescription.xml")?;
    Ok((xml, entries))
}

/// The sign test's instances run in a process of their own (`isolation`): a crash, exit or
/// hang of the FMU is a problem of the report, naming the call.
fn check(fmu: &Path, role: Role, isolation: Isolation) -> Report {
    let mut report = Report::default();
    report.lines.push(format!(
        "{} as {} (docs/PORTS.md)",
        fmu.display(),
        role.unit()
    ));
    let (xml, entries) = match read_archive(fmu) {
        Ok(read) => read,
        Err(e) => {
            report.problems.push(e);
            return report;
        }
    };
    match fmi_version(&xml) {
        Ok(Some(version)) if version == "2.0" => {}
        Ok(Some(version)) => {
            report.problems.push(format!(
                "fmiVersion is \"{version}\", must be \"2.0\" (FMI 2.0)"
            ));
            return report;
        }
        Ok(None) => {
            report
                .problems
                .push("modelDescription.xml has no fmiVersion: not an FMI description".into());
            return report;
        }
        Err(e) => {
            report.problems.push(e.into());
            return report;
        }
    }
    let md = match parse_description(&xml) {
        Ok(md) => md,
        Err(e) => {
            report
                .problems
                .push(format!("{e} (does not parse as FMI 2.0)"));
            return report;
        }
    };
    let binary = match &md.co_simulation {
        None => {
            report.problems.push(
                "no CoSimulation element: not an FMI 2.0 Co-Simulation FMU (Model Exchange only?)"
                    .into(),
            );
            None
        }
        Some(cs) => binary_for_this_host(&cs.model_identifier, &entries, &mut report),
    };
    let declared = match declared_variables(&md, &xml) {
        Ok(declared) => declared,
        Err(e) => {
            report.problems.push(e);
            return report;
        }
    };
    let (required, optional) = contract(role);
    let problems_before = report.problems.len();
    for want in &required {
        match declared.get(&want.name) {
            None => report.problems.push(format!(
                "{}: missing (a Real {}, continuous, unit {}: docs/PORTS.md §2)",
                want.name, want.causality, want.unit
            )),
            Some(got) => report.problems.extend(mismatches(want, got)),
        }
    }
    let ports_fit = report.problems.len() == problems_before;
    // The sign test drives and reads the port variables by value reference: it needs each to
    // be there as a Real of its causality (a wrong unit or variability does not stop it).
    let drivable = required.iter().all(|want| {
        declared
            .get(&want.name)
            .is_some_and(|got| got.type_name == "Real" && got.causality == want.causality)
    });
    if ports_fit {
        report.lines.push(format!(
            "port variables: {} — each a continuous Real with the causality and unit of docs/PORTS.md §2",
            required
                .iter()
                .map(|v| v.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let (mut offered, mut not_offered) = (Vec::new(), Vec::new());
    for want in &optional {
        match declared.get(&want.name) {
            None => not_offered.push(want.name.as_str()),
            Some(got) => {
                offered.push(want.name.as_str());
                report.problems.extend(mismatches(want, got));
            }
        }
    }
    for (list, what) in [
        (&offered, "offered"),
        (
            &not_offered,
            "not offered (the master leaves them unconnected)",
        ),
    ] {
        if !list.is_empty() {
            report
                .lines
                .push(format!("optional, {what}: {}", list.join(", ")));
        }
    }
    match (binary, drivable) {
        (Some(_), true) => sign_test(fmu, role, &declared, &mut report, isolation),
        (None, _) => report
            .lines
            .push("sign test: not run (no binary for this host)".into()),
        (_, false) => report.lines.push(
            "sign test: not run (a port variable is missing or not a Real of its causality)".into(),
        ),
    }
    report
}

/// The path of this host's binary in the archive, or a problem naming what is there instead.
fn binary_for_this_host(id: &str, entries: &[String], report: &mut Report) -> Option<String> {
    if let Err(e) = archive::library_name(id) {
        report.problems.push(e.into());
        return None;
    }
    let (folder, extension) = match host_platform() {
        Ok(platform) => platform,
        Err(e) => {
            report.problems.push(e.into());
            return None;
        }
    };
    let binary = format!("binaries/{folder}/{id}.{extension}");
    if entries.contains(&binary) {
        report.lines.push(format!(
            "FMI 2.0 Co-Simulation, model identifier {id}, binary {binary}"
        ));
        Some(binary)
    } else {
        let mut present: Vec<&str> = entries
            .iter()
            .map(String::as_str)
            .filter(|e| e.starts_with("binaries/") && !e.ends_with('/'))
            .collect();
        present.sort_unstable();
        report.problems.push(format!(
            "no {binary}: no binary for this platform ({folder}) under the model identifier {id}; the archive has {}",
            if present.is_empty() {
                "no binaries at all".to_string()
            } else {
                present.join(", ")
            }
        ));
        None
    }
}

/// The communication step of the sign tests: `drillsim run`'s default.
const STEP: f64 = 1e-4;

/// An input set before every step to `value + rate · t`.
struct Ramp {
    value_reference: u32,
    value: f64,
    rate: f64,
}

/// The unit's variable `name` (checked to exist as a Real before the test runs).
fn value_reference(slave: &dyn Slave, name: &str) -> Result<u32, String> {
    slave
        .var(name)
        .map(|v| v.value_reference)
        .ok_or_else(|| format!("{name}: not in the loaded description"))
}

/// A port's motion inputs moving at `velocity` and `speed` from their start values
/// (position and angle integrate them; docs/PORTS.md §4.1).
fn port_motion(
    slave: &dyn Slave,
    port: &str,
    velocity: f64,
    speed: f64,
) -> Result<Vec<Ramp>, String> {
    let start = |suffix: &str| {
        slave
            .var(&format!("{port}_{suffix}"))
            .and_then(|v| v.start)
            .unwrap_or(0.0)
    };
    let ramp = |suffix: &str, value: f64, rate: f64| -> Result<Ramp, String> {
        Ok(Ramp {
            value_reference: value_reference(slave, &format!("{port}_{suffix}"))?,
            value,
            rate,
        })
    };
    Ok(vec![
        ramp("position", start("position"), velocity)?,
        ramp("velocity", velocity, 0.0)?,
        ramp("angle", start("angle"), speed)?,
        ramp("speed", speed, 0.0)?,
    ])
}

/// The start value of a port input (0 where the description gives none).
fn start_value(slave: &dyn Slave, name: &str) -> f64 {
    slave.var(name).and_then(|v| v.start).unwrap_or(0.0)
}

/// Load and initialize an instance with its start values, as the master does.
fn instance(
    fmu: &Path,
    name: &str,
    duration: f64,
    isolation: Isolation,
) -> Result<Box<dyn Slave>, String> {
    let mut slave = isolated::load(fmu, name, isolation)?;
    slave.enter_initialization(0.0, duration + 10.0 * STEP)?;
    slave.exit_initialization()?;
    Ok(slave)
}

/// Step `slave` for `duration` with `ramps` set before each step; `outputs` after initialization
/// and after each step. A non-finite output is an error naming it.
fn drive(
    slave: &mut dyn Slave,
    ramps: &[Ramp],
    outputs: &[&str],
    duration: f64,
) -> Result<Vec<Vec<f64>>, String> {
    let output_vrs = outputs
        .iter()
        .map(|name| value_reference(slave, name))
        .collect::<Result<Vec<_>, _>>()?;
    let input_vrs: Vec<u32> = ramps.iter().map(|r| r.value_reference).collect();
    let inputs_at =
        |time: f64| -> Vec<f64> { ramps.iter().map(|r| r.value + r.rate * time).collect() };
    let steps = (duration / STEP).round() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    let mut values = vec![0.0; output_vrs.len()];
    let mut sample = |slave: &mut dyn Slave, time: f64| -> Result<(), String> {
        slave.get_real(&output_vrs, &mut values)?;
        if let Some((name, value)) = outputs
            .iter()
            .zip(&values)
            .find(|(_, value)| !value.is_finite())
        {
            return Err(format!("{name}: {value} at t = {time} s (must be finite)"));
        }
        samples.push(values.clone());
        Ok(())
    };
    slave.set_real(&input_vrs, &inputs_at(0.0))?;
    sample(slave, 0.0)?;
    for k in 1..=steps {
        let (start, end) = ((k - 1) as f64 * STEP, k as f64 * STEP);
        slave.do_step(start, STEP)?;
        // The outputs of a step are read before the next inputs are set (docs/PORTS.md §4.2).
        sample(slave, end)?;
        slave.set_real(&input_vrs, &inputs_at(end))?;
    }
    Ok(samples)
}

/// The last sample's value of output `index`.
fn last(samples: &[Vec<f64>], index: usize) -> f64 {
    samples
        .last()
        .and_then(|s| s.get(index))
        .copied()
        .unwrap_or(f64::NAN)
}

fn sign_test(
    fmu: &Path,
    role: Role,
    declared: &HashMap<String, Declared>,
    report: &mut Report,
    isolation: Isolation,
) {
    let outcome = match role {
        Role::Bitrock => bitrock_sign_test(fmu, isolation),
        Role::Drillstring => top_response_test(fmu, role, -0.1, isolation),
        Role::Bha => top_response_test(fmu, role, 0.1, isolation),
        Role::Topdrive => {
            let has_setpoint = declared
                .get("speed_setpoint")
                .is_some_and(|v| v.type_name == "Real" && v.causality == "input");
            topdrive_sign_test(fmu, has_setpoint, isolation)
        }
    };
    match outcome {
        Ok((lines, problems)) => {
            report.lines.extend(lines);
            report.problems.extend(problems);
        }
        Err(e) => report.problems.push(format!("sign test: {e}")),
    }
}

type Outcome = Result<(Vec<String>, Vec<String>), String>;

/// Pressed down while turning, the bit must carry weight and torque (both positive).
fn bitrock_sign_test(fmu: &Path, isolation: Isolation) -> Outcome {
    const VELOCITY: f64 = 0.01;
    const SPEED: f64 = 10.0;
    const DURATION: f64 = 0.5;
    let mut slave = instance(fmu, "check-bitrock", DURATION, isolation)?;
    let ramps = port_motion(&*slave, "bit", VELOCITY, SPEED)?;
    let samples = drive(&mut *slave, &ramps, &["bit_force", "bit_torque"], DURATION)?;
    let (force, torque) = (last(&samples, 0), last(&samples, 1));
    let lowest = samples
        .iter()
        .enumerate()
        .filter_map(|(k, s)| s.first().map(|f| (k as f64 * STEP, *f)))
        .fold(
            (0.0, f64::INFINITY),
            |low, s| if s.1 < low.1 { s } else { low },
        );
    let what = format!(
        "bit pressed down at {VELOCITY} m/s while turning at {SPEED} rad/s for {DURATION} s from its start values"
    );
    let lines = vec![format!(
        "sign test: {what}: bit_force {force:.4e} N, bit_torque {torque:.4e} N.m at the end (both must be > 0), lowest bit_force {:.4e} N (must not be negative)",
        lowest.1
    )];
    let mut problems = Vec::new();
    if force.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        problems.push(format!(
            "bit_force: {force:.4e} N with the {what}; must be > 0 (positive in compression, docs/PORTS.md §1)"
        ));
    }
    if lowest.1 < 0.0 {
        problems.push(format!(
            "bit_force: {:.4e} N at t = {:.4} s; the weight on bit is never negative (docs/PORTS.md §2)",
            lowest.1, lowest.0
        ));
    }
    if torque.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        problems.push(format!(
            "bit_torque: {torque:.4e} N.m with the {what}; must be > 0 (positive when it resists clockwise rotation, docs/PORTS.md §1)"
        ));
    }
    Ok((lines, problems))
}

/// A string's or BHA's top moved against an instance whose top keeps its start motion: pushed
/// axially at `push` m/s (negative: pulled up) the top force must change with the push's sign,
/// turned 1 rad/s faster the top torque must grow.
fn top_response_test(fmu: &Path, role: Role, push: f64, isolation: Isolation) -> Outcome {
    const TURN: f64 = 1.0;
    const DURATION: f64 = 0.01;
    let unit = role.unit();
    let outputs = ["top_force", "top_torque"];
    let run = |name: &str, extra_velocity: f64, extra_speed: f64| -> Result<Vec<f64>, String> {
        let mut slave = instance(fmu, &format!("check-{unit}-{name}"), DURATION, isolation)?;
        let velocity = start_value(&*slave, "top_velocity") + extra_velocity;
        let speed = start_value(&*slave, "top_speed") + extra_speed;
        let ramps = port_motion(&*slave, "top", velocity, speed)?;
        let samples = drive(&mut *slave, &ramps, &outputs, DURATION)?;
        Ok(vec![last(&samples, 0), last(&samples, 1)])
    };
    let held = run("held", 0.0, 0.0)?;
    let pushed = run("pushed", push, 0.0)?;
    let turned = run("turned", 0.0, TURN)?;
    let force_change = pushed[0] - held[0];
    let torque_change = turned[1] - held[1];
    let (pushed_how, sign, meaning) = if push < 0.0 {
        ("pulled up", "< 0", "more tension is more negative")
    } else {
        ("pushed down", "> 0", "more compression is more positive")
    };
    let speed_push = push.abs();
    let lines = vec![format!(
        "sign test: against an instance whose top keeps its start motion, the top {pushed_how} at {speed_push} m/s for {DURATION} s changes top_force by {force_change:.4e} N (must be {sign}), turned {TURN} rad/s faster it changes top_torque by {torque_change:.4e} N.m (must be > 0)"
    )];
    let mut problems = Vec::new();
    let force_ok = if push < 0.0 {
        force_change < 0.0
    } else {
        force_change > 0.0
    };
    if !force_ok {
        problems.push(format!(
            "top_force: changes by {force_change:.4e} N when the top is {pushed_how} at {speed_push} m/s for {DURATION} s; must be {sign} (positive in compression: {meaning}, docs/PORTS.md §1)"
        ));
    }
    if torque_change.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        problems.push(format!(
            "top_torque: changes by {torque_change:.4e} N.m when the top turns {TURN} rad/s faster for {DURATION} s; must be > 0 (positive when it resists clockwise rotation, docs/PORTS.md §1)"
        ));
    }
    Ok((lines, problems))
}

/// With the motor running, the quill turns clockwise from above: positive speed, growing angle.
fn topdrive_sign_test(fmu: &Path, has_setpoint: bool, isolation: Isolation) -> Outcome {
    const SETPOINT: f64 = 5.0;
    const DURATION: f64 = 1.0;
    let mut slave = instance(fmu, "check-topdrive", DURATION, isolation)?;
    let ramps = if has_setpoint {
        vec![Ramp {
            value_reference: value_reference(&*slave, "speed_setpoint")?,
            value: SETPOINT,
            rate: 0.0,
        }]
    } else {
        Vec::new()
    };
    let samples = drive(
        &mut *slave,
        &ramps,
        &["quill_speed", "quill_angle"],
        DURATION,
    )?;
    let speed = last(&samples, 0);
    let turned = last(&samples, 1)
        - samples
            .first()
            .and_then(|s| s.get(1))
            .copied()
            .unwrap_or(f64::NAN);
    let how = if has_setpoint {
        format!("speed_setpoint {SETPOINT} rad/s and the other inputs at their start values")
    } else {
        "every input at its start value (no speed_setpoint)".to_string()
    };
    let lines = vec![format!(
        "sign test: {DURATION} s with {how}: quill_speed {speed:.4e} rad/s at the end (must be > 0), quill_angle grew by {turned:.4e} rad (must be > 0)"
    )];
    let mut problems = Vec::new();
    if speed.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        problems.push(format!(
            "quill_speed: {speed:.4e} rad/s after {DURATION} s with {how}; must be > 0 (rotation positive clockwise from above, docs/PORTS.md §1{})",
            if speed == 0.0 { "; a motor that does not run cannot show its sign" } else { "" }
        ));
    }
    if turned.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        problems.push(format!(
            "quill_angle: grew by {turned:.4e} rad in {DURATION} s with {how}; must be > 0 (clockwise from above positive, docs/PORTS.md §1)"
        ));
    }
    Ok((lines, problems))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::port::{MUD_FLOW, MUD_FLOW_UNIT};

    fn expected(name: String, causality: &'static str, unit: &'static str) -> Expected {
        Expected {
            name,
            causality,
            unit,
        }
    }

    #[test]
    fn the_bitrock_contract_is_six_port_variables_and_ten_optional_ones() {
        let (required, optional) = contract(Role::Bitrock);
        let inputs: Vec<_> = required
            .iter()
            .filter(|v| v.causality == "input")
            .map(|v| (v.name.as_str(), v.unit))
            .collect();
        assert_eq!(
            inputs,
            [
                ("bit_position", "m"),
                ("bit_velocity", "m/s"),
                ("bit_angle", "rad"),
                ("bit_speed", "rad/s")
            ]
        );
        let outputs: Vec<_> = required
            .iter()
            .filter(|v| v.causality == "output")
            .map(|v| (v.name.as_str(), v.unit))
            .collect();
        assert_eq!(outputs, [("bit_force", "N"), ("bit_torque", "N.m")]);
        assert_eq!(optional.len(), 10);
        assert!(optional.contains(&expected("bit_motion_time".into(), "input", "s")));
        assert!(optional.contains(&expected(
            "bit_torque_d_speed".into(),
            "output",
            "N.m.s/rad"
        )));
    }

    #[test]
    fn the_bha_has_two_ports_and_takes_the_bit_linearisation() {
        let (required, optional) = contract(Role::Bha);
        assert_eq!(required.len(), 12);
        assert!(required.contains(&expected("top_force".into(), "output", "N")));
        assert!(required.contains(&expected("bit_force".into(), "input", "N")));
        assert!(optional.contains(&expected("bit_motion_time".into(), "output", "s")));
        assert!(optional.contains(&expected("bit_force_d_position".into(), "input", "N/m")));
        assert!(optional.contains(&expected(MUD_FLOW.into(), "input", MUD_FLOW_UNIT)));
    }

    /// The string may sit on the bit (no BHA): its bottom port offers the bit port's
    /// extensions.
    #[test]
    fn the_string_may_offer_the_bit_ports_extensions_at_its_bottom() {
        let (required, optional) = contract(Role::Drillstring);
        assert_eq!(required.len(), 12);
        assert!(optional.contains(&expected("bottom_motion_time".into(), "output", "s")));
        assert!(optional.contains(&expected("bottom_reference_speed".into(), "input", "rad/s")));
        assert_eq!(optional.len(), 11);
    }

    #[test]
    fn the_top_drive_must_give_the_mud_flow() {
        let (required, optional) = contract(Role::Topdrive);
        assert_eq!(required.len(), 7);
        assert!(required.contains(&expected("quill_speed".into(), "output", "rad/s")));
        assert!(required.contains(&expected(MUD_FLOW.into(), "output", MUD_FLOW_UNIT)));
        assert!(optional.is_empty());
    }

    fn declared(causality: &str, type_name: &'static str, unit: Option<&str>) -> Declared {
        Declared {
            causality: causality.into(),
            type_name,
            variability: Variability::Continuous,
            unit: unit.map(str::to_string),
        }
    }

    #[test]
    fn a_missing_or_different_unit_and_a_wrong_causality_are_problems_naming_the_variable() {
        let want = expected("bit_force".into(), "output", "N");
        assert!(mismatches(&want, &declared("output", "Real", Some("N"))).is_empty());
        assert_eq!(
            mismatches(&want, &declared("output", "Real", None)),
            ["bit_force: no unit, must be N"]
        );
        assert_eq!(
            mismatches(&want, &declared("input", "Real", Some("kN"))),
            [
                "bit_force: causality input, must be output",
                "bit_force: unit kN, must be N"
            ]
        );
        assert_eq!(
            mismatches(&want, &declared("output", "Integer", None)),
            ["bit_force: declared Integer, must be Real"]
        );
        let mut discrete = declared("output", "Real", Some("N"));
        discrete.variability = Variability::Discrete;
        assert_eq!(
            mismatches(&want, &discrete),
            ["bit_force: variability discrete, must be continuous"]
        );
    }

    #[test]
    fn a_unit_declared_through_a_simple_type_counts() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="x" guid="{0}">
  <CoSimulation modelIdentifier="x"/>
  <TypeDefinitions><SimpleType name="Force"><Real quantity="Force" unit="N"/></SimpleType></TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="bit_force" valueReference="0" causality="output"><Real declaredType="Force"/></ScalarVariable>
    <ScalarVariable name="bit_torque" valueReference="1" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
        let md = parse_description(xml).unwrap();
        let vars = declared_variables(&md, xml).unwrap();
        assert_eq!(vars["bit_force"].unit.as_deref(), Some("N"));
        assert_eq!(vars["bit_torque"].unit, None);
        assert_eq!(
            vars["bit_torque"].variability,
            Variability::Continuous,
            "the default"
        );
    }

    #[test]
    fn the_fmi_version_is_read_before_the_schema() {
        assert_eq!(
            fmi_version(r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="3.0"/>"#).ok(),
            Some(Some("3.0".into()))
        );
        assert_eq!(fmi_version("<x/>").ok(), Some(None));
    }

    /// A zip holding only a modelDescription.xml with the bit-rock ports, `bit_torque` in kN.m.
    fn fmu_without_binary(path: &Path) {
        use std::io::Write;
        let port = |name: &str, vr: u32, causality: &str, unit: &str| {
            format!(
                r#"<ScalarVariable name="{name}" valueReference="{vr}" causality="{causality}"><Real unit="{unit}"/></ScalarVariable>"#
            )
        };
        let xml = format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="x" guid="{{0}}">
  <CoSimulation modelIdentifier="x"/>
  <ModelVariables>{}{}{}{}{}{}</ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#,
            port("bit_position", 0, "input", "m"),
            port("bit_velocity", 1, "input", "m/s"),
            port("bit_angle", 2, "input", "rad"),
            port("bit_speed", 3, "input", "rad/s"),
            port("bit_force", 4, "output", "N"),
            port("bit_torque", 5, "output", "kN.m"),
        );
        let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        zip.start_file(
            "modelDescription.xml",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        zip.write_all(xml.as_bytes()).unwrap();
        zip.finish().unwrap();
    }

    #[test]
    fn a_wrong_unit_and_a_missing_binary_are_each_a_problem_and_no_sign_test_runs() {
        let path = std::env::temp_dir().join(format!(
            "drillsim-check-{}-nobinary.fmu",
            std::process::id()
        ));
        fmu_without_binary(&path);
        let report = check(&path, Role::Bitrock, Isolation::never());
        std::fs::remove_file(&path).ok();
        let (folder, extension) = host_platform().unwrap();
        assert_eq!(report.problems.len(), 2, "{:?}", report.problems);
        assert!(report.problems[0].starts_with(&format!("no binaries/{folder}/x.{extension}")));
        assert!(report.problems[0].ends_with("the archive has no binaries at all"));
        assert_eq!(report.problems[1], "bit_torque: unit kN.m, must be N.m");
        assert!(report
            .lines
            .iter()
            .any(|l| l == "sign test: not run (no binary for this host)"));
    }

    #[test]
    fn a_file_that_is_no_fmu_is_one_problem_not_a_panic() {
        let path = std::env::temp_dir().join(format!("drillsim-check-{}.fmu", std::process::id()));
        std::fs::write(&path, b"not a zip").unwrap();
        let report = check(&path, Role::Bitrock, Isolation::never());
        std::fs::remove_file(&path).ok();
        assert_eq!(report.problems.len(), 1, "{:?}", report.problems);
        assert!(report.problems[0].contains("is not a zip archive"));
    }
}
