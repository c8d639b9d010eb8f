//! The co-simulation algorithm, its one job: advance a connected [`System`] from start to stop
//! — initialization (the ports iterated to rest), the coupling schemes, the grid of
//! communication points and the stepping loop. What is recorded is the observer's
//! ([`crate::observer`]), the start values set by name the overrides' ([`crate::overrides`]),
//! the values set during the run the schedule's ([`crate::schedule`]).
//!
//! Gauss–Seidel bottom-up (the default), per step t → t + h: the units from the bottom of the
//! chain up (the last of `System::slaves` first, a source at the top last), each taking its
//! inputs from the latest outputs: a lower unit gets the motion of the unit above at `t` (and
//! may extrapolate it with the velocity inside the step, docs/PORTS.md §4.1), the upper unit
//! gets the force the lower one computed for `t + h`. Top-down is the reverse order; Jacobi
//! gives every unit the outputs of `t`. Other masters step in these orders, so a set must hold
//! in all of them.
//!
//! Every scheme holds an input over the step, so a set coupled by its port variables alone is
//! first order in h, and a held force lags the motion: for a spring across a port that is a
//! negative damping of order k·h, its size set by the order. For two equal masses joined by a
//! spring it is k·h/4 under either Gauss–Seidel order and 5k·h/4 under Jacobi (whose force is
//! the spring's output after its last step, computed with the motion of the step before): the
//! tests below assert both, and the first order, against the pair's closed form. The cure for
//! a stiff link is in the units, not here: a lower unit's interface linearisation, which this
//! master connects wherever both sides offer it (docs/PORTS.md §6). What each scheme does to
//! drillsim's chain, at which steps, was measured with its units and is in master/README.md
//! ("Schemes"), not here: the step is the caller's.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;
use std::time::Instant;

use crate::error::Error;
use crate::observer::{Recorder, Recording, Results};
use crate::overrides;
use crate::schedule::Schedule;
use crate::slave::Slave;
use crate::system::{self, System};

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
    /// Values set while the run steps (an operation sequence: [`crate::schedule`]).
    pub schedule: Vec<crate::schedule::Change>,
    pub scheme: Scheme,
    /// Connect only the six variables of each port, not the optional interface linearisation
    /// and motion time: what a vendor unit that does not offer them gets.
    pub ports_only: bool,
    /// Where the records go and how many stay in memory.
    pub recording: Recording,
}

/// What each slave exchanges, precomputed so a step allocates nothing.
struct Plan {
    in_vrs: Vec<u32>,
    in_signal: Vec<usize>,
    in_buf: Vec<f64>,
    out_vrs: Vec<u32>,
    out_signal: Vec<usize>,
    out_buf: Vec<f64>,
}

/// Every slave's plan, and how many distinct signals (connected outputs) there are.
fn plan(system: &System) -> (Vec<Plan>, usize) {
    let mut signals: Vec<(usize, u32)> = Vec::new();
    for c in &system.connections {
        if !signals.contains(&(c.from, c.from_vr)) {
            signals.push((c.from, c.from_vr));
        }
    }
    let plans = (0..system.slaves.len())
        .map(|i| {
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
            Plan {
                in_buf: vec![0.0; in_vrs.len()],
                in_vrs,
                in_signal,
                out_buf: vec![0.0; outs.len()],
                out_vrs: outs.iter().map(|x| x.1).collect(),
                out_signal: outs.iter().map(|x| x.0).collect(),
            }
        })
        .collect();
    (plans, signals.len())
}

fn exchange_in(slave: &mut dyn Slave, p: &mut Plan, signals: &[f64]) -> Result<(), Error> {
    if p.in_vrs.is_empty() {
        return Ok(());
    }
    for (b, k) in p.in_buf.iter_mut().zip(&p.in_signal) {
        *b = signals[*k];
    }
    slave.set_real(&p.in_vrs, &p.in_buf)
}

fn exchange_out(slave: &mut dyn Slave, p: &mut Plan, signals: &mut [f64]) -> Result<(), Error> {
    if p.out_vrs.is_empty() {
        return Ok(());
    }
    slave.get_real(&p.out_vrs, &mut p.out_buf)?;
    for (b, k) in p.out_buf.iter().zip(&p.out_signal) {
        signals[*k] = *b;
    }
    Ok(())
}

/// One Gauss–Seidel sweep without stepping, bottom up: inputs from the latest outputs.
fn sweep(system: &mut System, plans: &mut [Plan], signals: &mut [f64]) -> Result<(), Error> {
    for i in (0..system.slaves.len()).rev() {
        exchange_in(&mut *system.slaves[i], &mut plans[i], signals)?;
        exchange_out(&mut *system.slaves[i], &mut plans[i], signals)?;
    }
    Ok(())
}

/// The most communication steps one run may take: more is a run that would not end while
/// anyone waits for it (1e9 steps of four units take days), a step or stop time typed wrong.
pub const MAX_STEPS: f64 = 1e9;

impl Options {
    /// The numbers a run needs to make sense: a positive finite step that fits between start
    /// and stop, at most [`MAX_STEPS`] of them, a positive finite record interval.
    pub fn check(&self) -> Result<(), Error> {
        let (step, span) = (self.step, self.stop - self.start);
        if !(step > 0.0 && step.is_finite()) {
            return Err(Error::options(format!(
                "communication step {step} s: must be a positive number"
            )));
        }
        if !(span.is_finite() && self.start.is_finite()) || span < 0.0 {
            return Err(Error::options(format!(
                "stop time {} s: must be a finite time after the start ({} s)",
                self.stop, self.start
            )));
        }
        check_run_length(step, span)?;
        if !(self.record_interval > 0.0 && self.record_interval.is_finite()) {
            return Err(Error::options(format!(
                "record interval {} s: must be a positive number",
                self.record_interval
            )));
        }
        Ok(())
    }
}

/// A step that fits the run at least once, and not more than [`MAX_STEPS`] times (shared with
/// the scenario's own check).
pub fn check_run_length(step: f64, span: f64) -> Result<(), Error> {
    if step > span * (1.0 + 1e-9) {
        return Err(Error::options(format!(
            "the step {step} s is longer than the run ({span} s): not one step would be taken"
        )));
    }
    let steps = span / step;
    if steps > MAX_STEPS {
        return Err(Error::options(format!(
            "{span} s at a step of {step} s is {steps:.3e} steps, more than the {MAX_STEPS:e} a run may take: use a larger step or a shorter run"
        )));
    }
    Ok(())
}

/// Initialize (start at equilibrium as far as the units allow: the port values are iterated to
/// a fixed point in initialization mode, so every unit starts from its neighbours' start
/// values) and step to `options.stop`. A failed step or Ctrl-C ends the run with the results
/// so far and the reason in `Results::stopped`; an error before the first step is an `Err`.
pub fn run(system: &mut System, options: &Options) -> Result<Results, Error> {
    options.check()?;
    let schedule = Schedule::resolve(system, &options.schedule, options.start, options.stop)?;
    let (mut plans, n_signals) = plan(system);
    let mut signals = vec![0.0; n_signals];
    initialize(system, &mut plans, &mut signals, options)?;
    step_to_stop(system, plans, signals, schedule, options)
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
) -> Result<Vec<(String, String, f64)>, Error> {
    let (mut plans, n_signals) = plan(system);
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

/// Enter initialization, apply the overrides, iterate the ports to a fixed point, exit, and
/// sweep three more times (the units settle their states when they leave initialization).
fn initialize(
    system: &mut System,
    plans: &mut [Plan],
    signals: &mut [f64],
    options: &Options,
) -> Result<(), Error> {
    for s in system.slaves.iter_mut() {
        s.enter_initialization(options.start, options.stop)?;
    }
    overrides::apply_all(system, &options.overrides)?;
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
    mut schedule: Schedule,
    options: &Options,
) -> Result<Results, Error> {
    let grid = StepGrid::new(options.start, options.stop, options.step);
    let steps = grid.steps;
    let every = ((options.record_interval / options.step).round() as usize).max(1);
    let mut recorder = Recorder::new(
        system,
        &options.recording,
        options.record_interval,
        steps / every + 2,
    )?;
    recorder.record(&mut system.slaves, options.start, steps == 0)?;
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
            stopped = Some(Error::interrupted(options.start + n as f64 * options.step));
            break;
        }
        let (time, h) = grid.step(n);
        if let Err(e) = schedule.apply(system, time, h) {
            stopped = Some(e);
            break;
        }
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
            if let Err(e) = recorder.record(&mut system.slaves, grid.time(done), done == steps) {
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
    let mut recorded = recorder.finish();
    let failed = recorded.stopped.take();
    Ok(Results {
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
        ..recorded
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
) -> Result<(), Error> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mock::{self, SpringConfig};

    /// The pair of masses for `stop` s at `h` under `scheme`, recorded every 1e-2 s.
    fn pair_run(spring: &SpringConfig, h: f64, stop: f64, scheme: Scheme) -> Results {
        let mut system = mock::pair(spring);
        run(&mut system, &mock::options(h, stop, 1e-2, scheme)).expect("ran")
    }

    /// The largest distance of either mass from the closed form over the run [m].
    fn error(r: &Results, spring: &SpringConfig) -> f64 {
        let (t, x1, x2) = (
            r.series("time").expect("time"),
            r.series("mass.bit_position").expect("x1"),
            r.series("spring.position").expect("x2"),
        );
        (0..t.len())
            .map(|i| {
                let (e1, e2) = mock::exact(1.0, spring, t[i]);
                (x1[i] - e1).abs().max((x2[i] - e2).abs())
            })
            .fold(0.0, f64::max)
    }

    /// The pair's energy at the end of the run over its energy at the start (all in the
    /// spring: ½ k d²).
    fn energy_gain(r: &Results, spring: &SpringConfig) -> f64 {
        let last = |name: &str| *r.series(name).expect(name).last().expect("records");
        let y = last("spring.probe[1]");
        let energy = 0.5 * last("mass.bit_velocity").powi(2)
            + 0.5 * spring.mass * last("spring.velocity").powi(2)
            + 0.5 * spring.stiffness * y * y;
        energy / (0.5 * spring.stiffness * spring.position.powi(2))
    }

    const SCHEMES: [Scheme; 3] = [
        Scheme::GaussSeidel,
        Scheme::GaussSeidelTopDown,
        Scheme::Jacobi,
    ];

    /// Every scheme holds an input over the step, so each is first order: halving the step
    /// halves the distance from the closed form (measured over 4 s, two periods of the
    /// stretch, d = 0.1 m: at 1e-3 s 1.5 mm bottom-up, 3.5 mm top-down, 5.5 mm Jacobi, each
    /// ×0.50 at 5e-4 s).
    #[test]
    fn each_scheme_converges_to_the_closed_form_at_first_order_in_the_step() {
        let spring = SpringConfig::default();
        for scheme in SCHEMES {
            let errors: Vec<f64> = [2e-3, 1e-3, 5e-4]
                .iter()
                .map(|&h| error(&pair_run(&spring, h, 4.0, scheme), &spring))
                .collect();
            for pair in errors.windows(2) {
                let ratio = pair[0] / pair[1];
                assert!(
                    (1.95..2.1).contains(&ratio),
                    "{scheme:?}: errors {errors:?}, ratio {ratio}"
                );
            }
            // and small: the closed form is what they converge to
            assert!(errors[2] < 0.03 * spring.position, "{scheme:?}: {errors:?}");
        }
    }

    /// A held force lags the motion and pumps the spring: the stretch grows as e^(σt) with
    /// σ = c/2 for a negative damping c of k·h/4 under either Gauss–Seidel order (one unit
    /// holds its input half a step late on average, the other gets one half a step early
    /// from a unit stepped before it) and 5k·h/4 under Jacobi (the force handed up is the
    /// spring's output after its last step, computed with the upper motion of the step before:
    /// a step and a half late). Measured within 0.1 % of these at 1e-3 s.
    #[test]
    fn a_held_input_pumps_the_spring_at_the_rate_the_order_gives() {
        let spring = SpringConfig::default();
        let (h, stop) = (1e-3, 4.0);
        for (scheme, c) in [
            (Scheme::GaussSeidel, 0.25),
            (Scheme::GaussSeidelTopDown, 0.25),
            (Scheme::Jacobi, 1.25),
        ] {
            let r = pair_run(&spring, h, stop, scheme);
            // energy ∝ amplitude²: e^(2σT) = e^(c k h T)
            let sigma = energy_gain(&r, &spring).ln() / (2.0 * stop);
            let expected = c * spring.stiffness * h / 2.0;
            assert!(
                ((sigma - expected) / expected).abs() < 0.01,
                "{scheme:?}: σ = {sigma:e} 1/s, {expected:e} expected"
            );
        }
    }

    /// A step that does not divide the run: full steps, then a shorter one that ends on the
    /// stop time (no step past it, which an FMU set up with that stop time refuses).
    #[test]
    fn a_step_that_does_not_divide_the_run_ends_on_the_stop_time() {
        let (mut system, steps) = mock::pair_and_clock(&SpringConfig::default());
        let r = run(
            &mut system,
            &mock::options(6e-3, 0.1, 1e-2, Scheme::GaussSeidel),
        )
        .expect("ran");
        assert!(r.stopped.is_none(), "{:?}", r.stopped);
        assert_eq!(r.steps, 17, "16 steps of 6 ms and one of 4 ms");
        assert_eq!(r.simulated, 0.1);
        let taken = steps.borrow();
        assert_eq!(taken.len(), 17);
        for (n, &(t, h)) in taken[..16].iter().enumerate() {
            assert_eq!((t, h), (n as f64 * 6e-3, 6e-3));
        }
        assert_eq!(taken[16], (16.0 * 6e-3, 0.1 - 16.0 * 6e-3));
        let time = r.series("time").expect("time column");
        assert_eq!(time[time.len() - 1], 0.1);
        assert!(
            (time[1] - 0.012).abs() < 1e-15,
            "every other step: {}",
            time[1]
        );
        // and a step that divides it is not followed by a sliver of rounding
        let mut system = mock::pair(&SpringConfig::default());
        let r = run(
            &mut system,
            &mock::options(1e-3, 0.3, 1e-2, Scheme::GaussSeidel),
        )
        .expect("ran");
        assert_eq!(r.steps, 300);
        let time = r.series("time").expect("time");
        assert_eq!((time.len(), time[time.len() - 1]), (31, 0.3));
    }

    /// Communication points are start + n·h, not a running sum.
    #[test]
    fn time_is_start_plus_n_steps() {
        let (mut system, steps) = mock::pair_and_clock(&SpringConfig::default());
        let r = run(
            &mut system,
            &mock::options(1e-4, 0.05, 1e-2, Scheme::GaussSeidel),
        )
        .expect("ran");
        assert_eq!(r.steps, 500);
        let t = r.series("time").expect("time");
        assert_eq!(t[5], 5.0 * 100.0 * 1e-4);
        let taken = steps.borrow();
        assert!(taken
            .iter()
            .enumerate()
            .all(|(n, &(t, _))| t == n as f64 * 1e-4));
    }

    /// A failed step ends the run with the records so far and the unit's reason, which names
    /// the unit and the time; the run is not an `Err`.
    #[test]
    fn a_failed_step_ends_the_run_with_its_records_naming_the_unit_and_the_time() {
        let spring = SpringConfig {
            fail_at: 0.5,
            ..SpringConfig::default()
        };
        let r = pair_run(&spring, 1e-2, 1.0, Scheme::GaussSeidel);
        let stopped = r.stopped.as_ref().expect("stopped");
        assert!(
            matches!(
                stopped,
                Error::Unit { unit, call, time: Some(t), status: Some(crate::Status::Error), .. }
                    if unit == "spring" && call == "fmi2DoStep" && *t == 0.5
            ),
            "{stopped:?}"
        );
        let why = stopped.message();
        assert!(
            why.starts_with("spring: step at t = 0.5 s:") && why.contains("stretched past"),
            "{why}"
        );
        assert_eq!((r.steps, r.simulated, r.rows.len()), (50, 0.5, 51));
        assert_eq!(r.series("time").expect("time")[50], 0.5);
    }

    /// A unit that refuses to leave initialization fails the run, by its name, before a step.
    #[test]
    fn an_error_before_the_first_step_is_an_err_naming_the_unit() {
        let mut system = mock::pair_of(&mock::MassConfig { mass: 0.0 }, &SpringConfig::default());
        let Err(e) = run(
            &mut system,
            &mock::options(1e-3, 0.01, 1e-3, Scheme::GaussSeidel),
        ) else {
            panic!("a massless unit ran")
        };
        assert_eq!(
            e.to_string(),
            "mass: exit initialization: mass = 0: must be positive"
        );
        assert!(
            matches!(&e, Error::Unit { unit, call, .. } if unit == "mass" && call == "fmi2ExitInitializationMode"),
            "{e:?}"
        );
    }

    /// What the exporter writes as start values: every connected input at rest, the optional
    /// extensions left out (their 0 means "not offered").
    #[test]
    fn settled_inputs_are_the_ports_at_rest_without_the_optional_extensions() {
        let spring = SpringConfig::default();
        let mut system = mock::pair(&spring);
        let options = mock::options(1e-3, 1.0, 1e-3, Scheme::GaussSeidel);
        let settled = settled_inputs(&mut system, &options).expect("settled");
        assert_eq!(
            settled,
            [
                ("spring".to_string(), "bit_position".to_string(), 0.0),
                ("spring".to_string(), "bit_velocity".to_string(), 0.0),
                ("spring".to_string(), "bit_angle".to_string(), 0.0),
                ("spring".to_string(), "bit_speed".to_string(), 0.0),
                (
                    "mass".to_string(),
                    "bit_force".to_string(),
                    spring.stiffness * spring.position
                ),
                ("mass".to_string(), "bit_torque".to_string(), 0.0),
            ]
        );
    }
}
