//! The stepping loop: fixed communication step, Gauss–Seidel bottom-up (the default),
//! Gauss–Seidel top-down or Jacobi.
//!
//! Bottom-up, per step (t → t + h): bitrock, bha, drillstring, topdrive (a source last); each
//! unit takes its inputs from the latest outputs: the lower unit gets the motion of the upper one
//! at `t` (and extrapolates it with the velocity inside the step, docs/PORTS.md §4.1), the upper
//! unit gets the force the lower one computed for `t + h`. Top-down is the reverse order; Jacobi
//! gives every unit the outputs of `t`. Other masters step in these orders, so the set must hold
//! in all of them.
//!
//! Why it does (docs/PORTS.md §6): with only the port variables, a held force lags the motion,
//! which for the rock spring k adds a negative damping ≈ k·h/2 — under Jacobi the bit bounces at
//! 1e-4 s. Bottom-up Gauss–Seidel hands the upper mass the spring force at the *predicted end*
//! of the step, which damps instead (stable for ω·h < √2, 2e-4 s at the bit). With the bit–rock
//! unit's interface linearisation connected (this master connects it wherever both sides offer
//! it), the BHA follows the rock force at every internal step and the order stops mattering.
//! How close each scheme stays to the monolithic run, at which steps, is measured by
//! tests/python/test_coupling.py and tabled in docs/PORTS.md §6.4; the step is the scenario's
//! (or the SSP's), not this loop's.

use std::collections::VecDeque;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;
use std::time::Instant;

use super::slave::{Kind, Slave};
use super::system::{self, System};

/// Set by Ctrl-C or SIGTERM; the loop stops at the next step and keeps what it has, and the
/// units and their temporary folders are released as after any run.
static STOP: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// Install the Ctrl-C and SIGTERM handler (once per process).
pub fn stop_on_ctrl_c() {
    HANDLER.call_once(|| {
        if let Err(e) = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst)) {
            eprintln!(
                "drillsim: Ctrl-C handler not installed ({e}); the run cannot be stopped cleanly"
            );
        }
    });
}

/// Coupling scheme. Gauss–Seidel bottom-up is the default (see the module docs); Jacobi is
/// offered to measure the difference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Scheme {
    /// Gauss–Seidel from the bottom of the chain up (bit–rock unit first).
    #[default]
    GaussSeidel,
    /// Gauss–Seidel from the top down (top drive first): the order of masters that step the
    /// units as they are listed.
    GaussSeidelTopDown,
    /// Every unit from the same communication point with the outputs of the previous one.
    Jacobi,
}

#[derive(Debug, Clone)]
pub struct Options {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// Record every this many seconds (rounded to whole steps).
    pub record_interval: f64,
    pub progress: bool,
    /// Start values set in initialization mode, before the ports are settled:
    /// (unit, variable, value) for inputs and parameters (Real; Integer whole; Boolean 0/1).
    pub overrides: Vec<(String, String, f64)>,
    pub scheme: Scheme,
    /// Connect only the six variables of each port, not the optional interface linearisation
    /// and motion time: what a vendor unit that does not offer them gets.
    pub ports_only: bool,
    /// Where the records go and how many stay in memory.
    pub recording: Recording,
}

/// What the run keeps of its records. The default keeps every record in memory
/// ([`Results::rows`]) and writes no file: short runs and tests. `drillsim run` streams every
/// record to `csv` and keeps only the last `keep_last` seconds (what the indicators read) and
/// a decimated [`History`] of the `history` columns (what the plots draw), so its memory does
/// not grow with the length of the run.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Write each record to this CSV file as it is taken (header: the column names).
    pub csv: Option<PathBuf>,
    /// Keep only the records of the last this many seconds in `Results::rows` (None: all).
    pub keep_last: Option<f64>,
    /// Keep a decimated whole-run history of these columns: `role.variable` names (the column
    /// of the component playing the role), a trailing `*` matching a prefix.
    pub history: Vec<String>,
    /// Time each unit's exchange and doStep (`Results::unit_time`; two clock reads per unit
    /// and step, for `drillsim bench`).
    pub unit_times: bool,
}

/// Most samples a [`History`] series holds: a 40 s run recorded every 1 ms (40 001 records)
/// fits whole, a longer one keeps every 2nd, 4th, … record.
pub const HISTORY_CAP: usize = 1 << 16;

/// A whole-run record of a few columns at bounded memory: every `stride`-th record, the stride
/// doubling (every other sample dropped) whenever a series reaches [`HISTORY_CAP`]. Single
/// precision: the plots drawn from it resolve 1e-3 of their height, f32 7 digits.
#[derive(Debug, Clone, Default)]
pub struct History {
    /// The kept columns' names (the first is `time`).
    pub columns: Vec<String>,
    /// Their indices in [`Results::columns`].
    index: Vec<usize>,
    /// One series per column.
    series: Vec<Vec<f32>>,
    /// Records per kept sample.
    pub stride: usize,
    /// Records offered so far.
    seen: usize,
    /// The last record offered, when it was not kept (so the history ends where the run did).
    last: Option<Vec<f32>>,
}

impl History {
    fn new(columns: &[String], wanted: &[String], roles: &[(String, String)]) -> Option<Self> {
        if wanted.is_empty() {
            return None;
        }
        let resolve = |w: &str| {
            let (head, tail) = w.split_once('.').unwrap_or((w, ""));
            let component = roles
                .iter()
                .find(|(r, _)| r == head)
                .map_or(head, |(_, c)| c.as_str());
            if tail.is_empty() {
                component.to_string()
            } else {
                format!("{component}.{tail}")
            }
        };
        let patterns: Vec<String> = wanted.iter().map(|w| resolve(w)).collect();
        let index: Vec<usize> = (0..columns.len())
            .filter(|&i| {
                i == 0
                    || patterns.iter().any(|p| match p.split_once('*') {
                        Some((pre, post)) => {
                            let c = &columns[i];
                            c.len() >= pre.len() + post.len()
                                && c.starts_with(pre)
                                && c.ends_with(post)
                        }
                        None => columns[i] == *p,
                    })
            })
            .collect();
        Some(History {
            columns: index.iter().map(|&i| columns[i].clone()).collect(),
            series: index
                .iter()
                .map(|_| Vec::with_capacity(HISTORY_CAP))
                .collect(),
            index,
            stride: 1,
            seen: 0,
            last: None,
        })
    }

    fn offer(&mut self, row: &[f64]) {
        let take = self.seen.is_multiple_of(self.stride);
        self.seen += 1;
        if !take {
            let last = self.last.get_or_insert_with(|| vec![0.0; self.index.len()]);
            for (l, &i) in last.iter_mut().zip(&self.index) {
                *l = row[i] as f32;
            }
            return;
        }
        self.last = None;
        for (s, &i) in self.series.iter_mut().zip(&self.index) {
            s.push(row[i] as f32);
        }
        if self.series[0].len() >= HISTORY_CAP {
            for s in &mut self.series {
                let mut k = 0;
                s.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
            }
            self.stride *= 2;
        }
    }

    /// The kept samples of `name` (the run's last record appended if the stride skipped it).
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        let mut out: Vec<f64> = self.series[k].iter().map(|&v| f64::from(v)).collect();
        if let Some(last) = &self.last {
            out.push(f64::from(last[k]));
        }
        Some(out)
    }
}

/// The recorded time series: `columns[0]` is `time`, then `unit.variable`.
#[derive(Debug, Clone, Default)]
pub struct Results {
    pub columns: Vec<String>,
    pub units: Vec<String>,
    pub descriptions: Vec<String>,
    /// The records kept in memory: all of them, or the last `Recording::keep_last` seconds.
    pub rows: Vec<Vec<f64>>,
    /// The decimated whole-run history of `Recording::history`, when asked for.
    pub history: Option<History>,
    /// Why the run ended early (Ctrl-C, a failed step), if it did.
    pub stopped: Option<String>,
    /// Wall-clock seconds of the stepping loop and the simulated time it covered.
    pub wall_time: f64,
    pub simulated: f64,
    pub steps: usize,
    pub step: f64,
    /// Which component plays which port role (docs/PORTS.md §2): (role, component name).
    pub roles: Vec<(String, String)>,
    /// Wall-clock seconds spent in each unit's exchange and doStep, by unit name (when
    /// `Recording::unit_times`).
    pub unit_time: Vec<(String, f64)>,
}

impl Results {
    /// The component playing `role` (`topdrive`, `drillstring`, `bha`, `bitrock`, `source`).
    pub fn component(&self, role: &str) -> Option<&str> {
        self.roles
            .iter()
            .find(|(r, _)| r == role)
            .map(|(_, c)| c.as_str())
    }

    /// `role.variable` → the recorded column `component.variable` of the component playing
    /// that role (the name as given when no component plays it).
    pub fn by_role(&self, role_variable: &str) -> String {
        match role_variable.split_once('.') {
            Some((role, variable)) => match self.component(role) {
                Some(component) => format!("{component}.{variable}"),
                None => role_variable.to_string(),
            },
            None => role_variable.to_string(),
        }
    }

    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column(name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
    /// The whole run of `name`: from the history when one was kept (decimated), else the rows.
    pub fn full_series(&self, name: &str) -> Option<Vec<f64>> {
        match &self.history {
            Some(h) => h.series(name),
            None => self.series(name),
        }
    }
    pub fn real_time_factor(&self) -> f64 {
        if self.wall_time > 0.0 {
            self.simulated / self.wall_time
        } else {
            f64::INFINITY
        }
    }
}

/// What each slave exchanges, precomputed so a step allocates nothing.
struct Plan {
    in_vrs: Vec<u32>,
    in_signal: Vec<usize>,
    in_buf: Vec<f64>,
    out_vrs: Vec<u32>,
    out_signal: Vec<usize>,
    out_buf: Vec<f64>,
    rec_vrs: Vec<u32>,
    rec_buf: Vec<f64>,
}

/// Recorded: every Real output (arrays only for probes and sensors: `probe[..]`, `sensor[..]`)
/// and every connected input.
fn recorded(name: &str, causality: &str, connected_input: bool) -> bool {
    (causality == "output"
        && (!name.contains('[') || name.starts_with("probe") || name.starts_with("sensor")))
        || connected_input
}

fn plan(system: &System) -> (Vec<Plan>, usize, Vec<String>, Vec<String>, Vec<String>) {
    let mut signals: Vec<(usize, u32)> = Vec::new();
    for c in &system.connections {
        if !signals.contains(&(c.from, c.from_vr)) {
            signals.push((c.from, c.from_vr));
        }
    }
    let mut columns = vec!["time".to_string()];
    let mut units = vec!["s".to_string()];
    let mut descriptions = vec!["simulated time".to_string()];
    let plans = system
        .slaves
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let inputs: Vec<_> = system.connections.iter().filter(|c| c.to == i).collect();
            let in_vrs: Vec<u32> = inputs.iter().map(|c| c.to_vr).collect();
            let in_signal = inputs
                .iter()
                .map(|c| {
                    signals
                        .iter()
                        .position(|x| *x == (c.from, c.from_vr))
                        .unwrap_or(0)
                })
                .collect();
            let outs: Vec<(usize, u32)> = signals
                .iter()
                .enumerate()
                .filter(|(_, x)| x.0 == i)
                .map(|(k, x)| (k, x.1))
                .collect();
            let mut rec_vrs = Vec::new();
            for v in s.variables() {
                if v.kind == Kind::Real
                    && recorded(&v.name, &v.causality, in_vrs.contains(&v.value_reference))
                {
                    rec_vrs.push(v.value_reference);
                    columns.push(format!("{}.{}", s.name(), v.name));
                    units.push(v.unit.clone());
                    descriptions.push(v.description.clone());
                }
            }
            Plan {
                in_buf: vec![0.0; in_vrs.len()],
                in_vrs,
                in_signal,
                out_buf: vec![0.0; outs.len()],
                out_vrs: outs.iter().map(|x| x.1).collect(),
                out_signal: outs.iter().map(|x| x.0).collect(),
                rec_buf: vec![0.0; rec_vrs.len()],
                rec_vrs,
            }
        })
        .collect();
    (plans, signals.len(), columns, units, descriptions)
}

fn exchange_in(slave: &mut dyn Slave, p: &mut Plan, signals: &[f64]) -> Result<(), String> {
    if p.in_vrs.is_empty() {
        return Ok(());
    }
    for (b, k) in p.in_buf.iter_mut().zip(&p.in_signal) {
        *b = signals[*k];
    }
    slave.set_real(&p.in_vrs, &p.in_buf)
}

fn exchange_out(slave: &mut dyn Slave, p: &mut Plan, signals: &mut [f64]) -> Result<(), String> {
    if p.out_vrs.is_empty() {
        return Ok(());
    }
    slave.get_real(&p.out_vrs, &mut p.out_buf)?;
    for (b, k) in p.out_buf.iter().zip(&p.out_signal) {
        signals[*k] = *b;
    }
    Ok(())
}

/// Where each record goes: the CSV file, the rows kept, the history.
struct Recorder {
    csv: Option<(PathBuf, std::io::BufWriter<std::fs::File>)>,
    keep_last: Option<f64>,
    /// Slack on `keep_last`, so the indicators' window finds the same first record whatever
    /// the rounding of its start [s].
    margin: f64,
    rows: VecDeque<Vec<f64>>,
    history: Option<History>,
    width: usize,
}

impl Recorder {
    fn new(
        options: &Options,
        columns: &[String],
        roles: &[(String, String)],
        capacity: usize,
    ) -> Result<Self, String> {
        let r = &options.recording;
        let csv = match &r.csv {
            Some(path) => {
                let file = std::fs::File::create(path)
                    .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
                let mut w = std::io::BufWriter::new(file);
                writeln!(w, "{}", columns.join(","))
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                Some((path.clone(), w))
            }
            None => None,
        };
        let capacity = match r.keep_last {
            Some(seconds) => capacity.min((seconds / options.record_interval) as usize + 4),
            None => capacity,
        };
        Ok(Recorder {
            csv,
            keep_last: r.keep_last,
            margin: 2.0 * options.record_interval,
            rows: VecDeque::with_capacity(capacity),
            history: History::new(columns, &r.history, roles),
            width: columns.len(),
        })
    }

    fn record(&mut self, system: &mut System, plans: &mut [Plan], time: f64) -> Result<(), String> {
        // Reuse the oldest row's allocation once the kept window is full.
        let mut row = match (self.keep_last, self.rows.front()) {
            (Some(keep), Some(first)) if first[0] < time - keep - self.margin => {
                self.rows.pop_front().unwrap_or_default()
            }
            _ => Vec::with_capacity(self.width),
        };
        row.clear();
        row.push(time);
        for (s, p) in system.slaves.iter_mut().zip(plans.iter_mut()) {
            s.get_real(&p.rec_vrs, &mut p.rec_buf)?;
            row.extend_from_slice(&p.rec_buf);
        }
        if let Some((path, w)) = &mut self.csv {
            write_row(w, &row).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
        if let Some(h) = &mut self.history {
            h.offer(&row);
        }
        self.rows.push_back(row);
        Ok(())
    }

    fn finish(mut self) -> (Vec<Vec<f64>>, Option<History>, Option<String>) {
        let failed = match &mut self.csv {
            Some((path, w)) => w
                .flush()
                .err()
                .map(|e| format!("cannot write {}: {e}", path.display())),
            None => None,
        };
        (self.rows.into(), self.history, failed)
    }
}

/// One CSV line: each value in the shortest form that reads back exactly (NaN, inf as Rust
/// writes them). Through zmij, not `{:e}`: at 114 columns every 1 ms, `{:e}` took a fifth of
/// the default scenario's wall time.
pub fn write_row(w: &mut impl Write, row: &[f64]) -> std::io::Result<()> {
    let mut text = zmij::Buffer::new();
    for (k, x) in row.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        w.write_all(text.format(*x).as_bytes())?;
    }
    w.write_all(b"\n")
}

/// One Gauss–Seidel sweep without stepping, bottom up: inputs from the latest outputs.
fn sweep(system: &mut System, plans: &mut [Plan], signals: &mut [f64]) -> Result<(), String> {
    for i in (0..system.slaves.len()).rev() {
        exchange_in(&mut *system.slaves[i], &mut plans[i], signals)?;
        exchange_out(&mut *system.slaves[i], &mut plans[i], signals)?;
    }
    Ok(())
}

/// Initialize (start at equilibrium as far as the units allow: the port values are iterated to
/// a fixed point in initialization mode, so every unit starts from its neighbours' start
/// values) and step to `options.stop`. A failed step or Ctrl-C ends the run with the results
/// so far and the reason in `Results::stopped`; an error before the first step is an `Err`.
/// The most communication steps one run may take: more is a run that would not end while
/// anyone waits for it (1e9 steps of four units take days), a step or stop time typed wrong.
pub const MAX_STEPS: f64 = 1e9;

impl Options {
    /// The numbers a run needs to make sense: a positive finite step that fits between start
    /// and stop, at most [`MAX_STEPS`] of them, a positive finite record interval.
    pub fn check(&self) -> Result<(), String> {
        let (step, span) = (self.step, self.stop - self.start);
        if !(step > 0.0 && step.is_finite()) {
            return Err(format!(
                "communication step {step} s: must be a positive number"
            ));
        }
        if !(span.is_finite() && self.start.is_finite()) || span < 0.0 {
            return Err(format!(
                "stop time {} s: must be a finite time after the start ({} s)",
                self.stop, self.start
            ));
        }
        check_run_length(step, span)?;
        if !(self.record_interval > 0.0 && self.record_interval.is_finite()) {
            return Err(format!(
                "record interval {} s: must be a positive number",
                self.record_interval
            ));
        }
        Ok(())
    }
}

/// A step that fits the run at least once, and not more than [`MAX_STEPS`] times (shared with
/// the scenario's own check).
pub fn check_run_length(step: f64, span: f64) -> Result<(), String> {
    if step > span * (1.0 + 1e-9) {
        return Err(format!(
            "the step {step} s is longer than the run ({span} s): not one step would be taken"
        ));
    }
    let steps = span / step;
    if steps > MAX_STEPS {
        return Err(format!(
            "{span} s at a step of {step} s is {steps:.3e} steps, more than the {MAX_STEPS:e} a run may take: use a larger step or a shorter run"
        ));
    }
    Ok(())
}

pub fn run(system: &mut System, options: &Options) -> Result<Results, String> {
    options.check()?;
    let (mut plans, n_signals, columns, units, descriptions) = plan(system);
    let mut signals = vec![0.0; n_signals];
    initialize(system, &mut plans, &mut signals, options)?;
    step_to_stop(
        system,
        plans,
        signals,
        options,
        columns,
        units,
        descriptions,
    )
}

/// The value every connected input has once the system is initialized (iterated to rest):
/// what the exporter writes as the inputs' start values, so a master that initializes each
/// unit once, without iterating, starts at the same equilibrium. (unit, input, value). The
/// optional extensions are left out: their start value 0 is what tells a unit that its
/// neighbour does not offer them (a vendor unit that leaves them unconnected), and a settled
/// expansion held over the whole run would be a wrong one.
pub fn settled_inputs(
    system: &mut System,
    options: &Options,
) -> Result<Vec<(String, String, f64)>, String> {
    let (mut plans, n_signals, ..) = plan(system);
    let mut signals = vec![0.0; n_signals];
    initialize(system, &mut plans, &mut signals, options)?;
    let mut settled = Vec::with_capacity(system.connections.len());
    for c in system
        .connections
        .iter()
        .filter(|c| !system::is_optional_extension(&c.to_var))
    {
        let mut value = [0.0];
        system.slaves[c.from].get_real(&[c.from_vr], &mut value)?;
        settled.push((
            system.slaves[c.to].name().to_string(),
            c.to_var.clone(),
            value[0],
        ));
    }
    Ok(settled)
}

/// Set one `--set` value on a unit: a Real, a whole-numbered Integer, a Boolean 0/1, of an
/// input or parameter; anything else refused naming it. `drillsim sweep` checks its grid
/// values with the same call.
pub fn apply_override(
    slave: &mut dyn Slave,
    unit: &str,
    var: &str,
    value: f64,
) -> Result<(), String> {
    let v = slave
        .var(var)
        .ok_or_else(|| format!("--set {unit}.{var}: {unit} has no variable '{var}'"))?;
    if !(v.causality == "input" || v.causality == "parameter") {
        return Err(format!(
            "--set {unit}.{var}: only inputs and parameters can be set, this is {} {}",
            if v.causality == "output" { "an" } else { "a" },
            v.causality
        ));
    }
    let vr = v.value_reference;
    match v.kind {
        Kind::Real => slave.set_real(&[vr], &[value])?,
        Kind::Integer if value.fract() == 0.0 && value.abs() <= f64::from(i32::MAX) => {
            slave.set_integer(&[vr], &[value as i32])?
        }
        Kind::Boolean if value == 0.0 || value == 1.0 => {
            slave.set_boolean(&[vr], &[value == 1.0])?
        }
        Kind::Integer | Kind::Boolean => {
            return Err(format!(
                "--set {unit}.{var} = {value}: {var} is {}",
                if v.kind == Kind::Integer {
                    "an Integer: give a whole number"
                } else {
                    "a Boolean: give 0 or 1"
                }
            ))
        }
        Kind::Other => {
            return Err(format!(
                "--set {unit}.{var}: only Real, Integer and Boolean variables can be set"
            ))
        }
    }
    Ok(())
}

/// Enter initialization, apply the overrides, iterate the ports to a fixed point, exit, and
/// sweep three more times (the units settle their states when they leave initialization).
fn initialize(
    system: &mut System,
    plans: &mut [Plan],
    signals: &mut [f64],
    options: &Options,
) -> Result<(), String> {
    for s in system.slaves.iter_mut() {
        s.enter_initialization(options.start, options.stop)?;
    }
    for (unit, var, value) in &options.overrides {
        let slave = system
            .slaves
            .iter_mut()
            .find(|s| s.name() == unit)
            .ok_or_else(|| format!("--set {unit}.{var}: no unit '{unit}' in this run"))?;
        apply_override(slave.as_mut(), unit, var, *value)?;
    }
    for (slave, p) in system.slaves.iter_mut().zip(plans.iter_mut()) {
        exchange_out(&mut **slave, p, signals)?;
    }
    let mut previous = signals.to_vec();
    for _ in 0..20 {
        sweep(system, plans, signals)?;
        let settled = signals
            .iter()
            .zip(&previous)
            .all(|(a, b)| (a - b).abs() <= 1e-12 * (a.abs() + b.abs()) + 1e-300);
        previous.copy_from_slice(signals);
        if settled {
            break;
        }
    }
    for s in system.slaves.iter_mut() {
        s.exit_initialization()?;
    }
    for _ in 0..3 {
        sweep(system, plans, signals)?;
    }
    Ok(())
}

/// Step from the initialized state to `options.stop`, recording.
fn step_to_stop(
    system: &mut System,
    mut plans: Vec<Plan>,
    mut signals: Vec<f64>,
    options: &Options,
    columns: Vec<String>,
    units: Vec<String>,
    descriptions: Vec<String>,
) -> Result<Results, String> {
    let grid = StepGrid::new(options.start, options.stop, options.step);
    let steps = grid.steps;
    let every = ((options.record_interval / options.step).round() as usize).max(1);
    let roles = system.roles();
    let mut recorder = Recorder::new(options, &columns, &roles, steps / every + 2)?;
    recorder.record(system, &mut plans, options.start)?;
    let bar = progress_bar(options.progress, steps);
    let started = Instant::now();
    let mut stopped = None;
    let mut done = 0;
    let mut held = signals.clone();
    let mut unit_time = options
        .recording
        .unit_times
        .then(|| vec![0.0; system.slaves.len()]);
    for n in 0..steps {
        if STOP.load(Ordering::Relaxed) {
            stopped = Some(format!(
                "interrupted (Ctrl-C or SIGTERM) at t = {} s",
                options.start + n as f64 * options.step
            ));
            break;
        }
        let (time, h) = grid.step(n);
        let held = match options.scheme {
            Scheme::Jacobi => {
                held.copy_from_slice(&signals);
                Some(&held[..])
            }
            _ => None,
        };
        let top_down = options.scheme == Scheme::GaussSeidelTopDown;
        let stepped = step(
            system,
            &mut plans,
            held,
            top_down,
            &mut signals,
            (time, h),
            unit_time.as_deref_mut(),
        );
        if let Err(e) = stepped {
            stopped = Some(e);
            break;
        }
        done = n + 1;
        if done % every == 0 || done == steps {
            if let Err(e) = recorder.record(system, &mut plans, grid.time(done)) {
                stopped = Some(e);
                break;
            }
        }
        if done % 1000 == 0 {
            if let Some(b) = &bar {
                b.set_position(done as u64);
            }
        }
    }
    let wall_time = started.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let (rows, history, failed) = recorder.finish();
    Ok(Results {
        columns,
        units,
        descriptions,
        rows,
        history,
        stopped: stopped.or(failed),
        wall_time,
        simulated: grid.time(done) - options.start,
        steps: done,
        step: options.step,
        unit_time: match unit_time {
            Some(t) => system
                .slaves
                .iter()
                .map(|s| s.name().to_string())
                .zip(t)
                .collect(),
            None => Vec::new(),
        },
        roles,
    })
}

/// The communication points from start to stop at step h: full steps, then, when h does not
/// divide the span, one shorter last step that lands on stop (an FMU set up with a stop time
/// refuses a step past it). A remainder within a millionth of a step is rounding, not a step.
struct StepGrid {
    start: f64,
    stop: f64,
    h: f64,
    steps: usize,
}

impl StepGrid {
    fn new(start: f64, stop: f64, h: f64) -> StepGrid {
        let steps = ((stop - start) / h - 1e-6).ceil().max(0.0) as usize;
        StepGrid {
            start,
            stop,
            h,
            steps,
        }
    }

    /// Communication point n (n * h from the start, not a running sum: no drift).
    fn time(&self, n: usize) -> f64 {
        if n >= self.steps {
            self.stop
        } else {
            self.start + n as f64 * self.h
        }
    }

    /// Step n: where it starts and how long it is (h itself but for the last, so that a unit
    /// that sub-steps by ceil(h / its step) is not handed h plus a rounding error).
    fn step(&self, n: usize) -> (f64, f64) {
        let t = self.time(n);
        if n + 1 < self.steps {
            (t, self.h)
        } else {
            (t, self.stop - t)
        }
    }
}

/// One communication step. Gauss–Seidel (`held` None): each unit takes what the units stepped
/// before it have just published, bottom up or `top_down`. Jacobi (`held` the values of `t`):
/// every unit takes those, then all publish.
fn step(
    system: &mut System,
    plans: &mut [Plan],
    held: Option<&[f64]>,
    top_down: bool,
    signals: &mut [f64],
    (time, h): (f64, f64),
    mut unit_time: Option<&mut [f64]>,
) -> Result<(), String> {
    let n = system.slaves.len();
    for k in 0..n {
        let i = if top_down { k } else { n - 1 - k };
        let started = unit_time.as_ref().map(|_| Instant::now());
        let slave = &mut *system.slaves[i];
        match held {
            Some(values) => exchange_in(slave, &mut plans[i], values)?,
            None => exchange_in(slave, &mut plans[i], signals)?,
        }
        slave.do_step(time, h)?;
        exchange_out(slave, &mut plans[i], signals)?;
        if let (Some(t), Some(started)) = (unit_time.as_deref_mut(), started) {
            t[i] += started.elapsed().as_secs_f64();
        }
    }
    Ok(())
}

fn progress_bar(show: bool, steps: usize) -> Option<indicatif::ProgressBar> {
    if !show {
        return None;
    }
    let bar = indicatif::ProgressBar::new(steps as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:40} {percent:>3}% of {len} steps, eta {eta}",
    ) {
        bar.set_style(style);
    }
    Some(bar)
}
