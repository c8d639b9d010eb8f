//! The schedule, its one job: values set by name while the run steps — an operation sequence
//! (a rotary-speed ramp, a WOB step, a hoist-mode change at a time). Each change sets one
//! unconnected input or tunable parameter of one unit at a time, at once or along a linear
//! ramp from the value it has when the ramp starts; between changes the value stays. A change
//! is applied at the first communication point at or after its time, before the step from
//! there, so every coupling scheme sees it at the same point (as `--set` values are, once, in
//! initialization: [`crate::overrides`]). A change may also wait, from its time on, for a
//! [`Condition`] on a unit's variable (the bit on bottom: the bit–rock unit's force above a
//! threshold): it starts at the first communication point where the condition holds.

use crate::error::Error;
use crate::slave::Kind;
use crate::system::System;

/// One change of a schedule: from `at` [s] the variable `unit.variable` goes to `value`, over
/// `ramp` seconds (linearly; 0: at once). Values are numbers: an Integer or an enumeration's
/// item value whole, a Boolean 0 or 1; only a Real ramps.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    pub at: f64,
    pub ramp: f64,
    pub unit: String,
    pub variable: String,
    pub value: f64,
    /// What the change waits for from `at` on (None: it starts at `at`).
    pub when: Option<Condition>,
}

/// A condition on a Real variable of a unit (an output, mostly), read at communication points:
/// `unit.variable > threshold` (`above`) or `<`.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    pub unit: String,
    pub variable: String,
    pub above: bool,
    pub threshold: f64,
}

impl std::fmt::Display for Condition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sign = if self.above { ">" } else { "<" };
        write!(
            f,
            "{}.{} {sign} {}",
            self.unit, self.variable, self.threshold
        )
    }
}

/// Whether `changes` can run on `system` from `start` to `stop` ([`Schedule::resolve`]'s
/// checks, for a caller that checks before it runs).
pub fn check(system: &System, changes: &[Change], start: f64, stop: f64) -> Result<(), Error> {
    Schedule::resolve(system, changes, start, stop).map(|_| ())
}

/// A change checked against the system it runs on.
struct Resolved {
    change: Change,
    slave: usize,
    vr: u32,
    kind: Kind,
    /// The value when the ramp started (read then).
    from: Option<f64>,
    /// The condition's variable (unit index, value reference), if the change waits for one.
    when: Option<(usize, u32)>,
    /// When the change started: its time, or the point where its condition first held.
    started: Option<f64>,
    done: bool,
}

/// The changes of a run, resolved, applied as the loop reaches their times.
pub(crate) struct Schedule(Vec<Resolved>);

impl Schedule {
    /// Every change checked against `system`: the unit is in the run, the variable is an input
    /// no connection drives or a tunable parameter, of a kind a value can be set to, the time
    /// inside the run and the ramp a Real's. Every problem is named, at once.
    pub(crate) fn resolve(
        system: &System,
        changes: &[Change],
        start: f64,
        stop: f64,
    ) -> Result<Schedule, Error> {
        let mut problems = Vec::new();
        let mut resolved = Vec::new();
        for c in changes {
            let name = format!("schedule: {}.{} at {} s", c.unit, c.variable, c.at);
            let Some(slave) = system.slaves.iter().position(|s| s.name() == c.unit) else {
                problems.push(format!("{name}: no unit '{}' in this run", c.unit));
                continue;
            };
            let Some(v) = system.slaves[slave].var(&c.variable) else {
                problems.push(format!(
                    "{name}: {} has no variable '{}'",
                    c.unit, c.variable
                ));
                continue;
            };
            let connected = system
                .connections
                .iter()
                .any(|k| k.to == slave && k.to_vr == v.value_reference);
            let why_not = match (v.causality.as_str(), v.variability.as_str()) {
                ("input", _) if connected => Some(
                    "an input a connection drives: the connection would overwrite it".to_string(),
                ),
                ("input", _) | ("parameter", "tunable") => None,
                ("parameter", variability) => Some(format!(
                    "a {variability} parameter: it can only be set before the run (--set)"
                )),
                (causality, _) => Some(format!(
                    "{} {causality}: only inputs and tunable parameters can be scheduled",
                    if causality == "output" { "an" } else { "a" }
                )),
            };
            let value_ok = match v.kind {
                Kind::Real => c.value.is_finite(),
                Kind::Integer => c.value.fract() == 0.0 && c.value.abs() <= f64::from(i32::MAX),
                Kind::Boolean => c.value == 0.0 || c.value == 1.0,
                Kind::Other => false,
            };
            let problem = why_not
                .or_else(|| {
                    (!value_ok).then(|| match v.kind {
                        Kind::Real => format!("{} is not a finite number", c.value),
                        Kind::Integer => format!("{}: an Integer, give a whole number", c.value),
                        Kind::Boolean => format!("{}: a Boolean, give 0 or 1", c.value),
                        Kind::Other => "only Real, Integer and Boolean variables can be set".into(),
                    })
                })
                .or_else(|| {
                    (!(c.at.is_finite() && c.at >= start && c.at <= stop))
                        .then(|| format!("the time is outside the run [{start}, {stop}] s"))
                })
                .or_else(|| {
                    (!(c.ramp >= 0.0 && c.ramp.is_finite()))
                        .then(|| format!("ramp {} s: must be zero or positive", c.ramp))
                })
                .or_else(|| {
                    (c.ramp > 0.0 && v.kind != Kind::Real)
                        .then(|| "only a Real ramps; an Integer or Boolean changes at once".into())
                });
            let when = match &c.when {
                None => Ok(None),
                Some(w) => match system.slaves.iter().position(|s| s.name() == w.unit) {
                    None => Err(format!("condition {w}: no unit '{}' in this run", w.unit)),
                    Some(i) => match system.slaves[i].var(&w.variable) {
                        Some(v) if v.kind == Kind::Real && w.threshold.is_finite() => {
                            Ok(Some((i, v.value_reference)))
                        }
                        Some(_) => Err(format!(
                            "condition {w}: a condition compares a Real variable with a finite number"
                        )),
                        None => Err(format!(
                            "condition {w}: {} has no variable '{}'",
                            w.unit, w.variable
                        )),
                    },
                },
            };
            match (problem, when) {
                (Some(p), _) | (None, Err(p)) => problems.push(format!("{name}: {p}")),
                (None, Ok(when)) => resolved.push(Resolved {
                    change: c.clone(),
                    slave,
                    vr: v.value_reference,
                    kind: v.kind,
                    from: None,
                    when,
                    started: None,
                    done: false,
                }),
            }
        }
        if !problems.is_empty() {
            return Err(Error::options(problems.join("\n")));
        }
        // In time order, so that of two changes of one variable the later one wins.
        resolved.sort_by(|a, b| a.change.at.total_cmp(&b.change.at));
        Ok(Schedule(resolved))
    }

    /// Set what the schedule says at the communication point `time` (the step `h` long that
    /// starts there): a change whose time has come, and every ramp under way.
    pub(crate) fn apply(&mut self, system: &mut System, time: f64, h: f64) -> Result<(), Error> {
        // Within a millionth of a step, a time on the grid is reached (no rounding miss).
        let reached = |at: f64| time >= at - 1e-6 * h;
        for r in self
            .0
            .iter_mut()
            .filter(|r| !r.done && reached(r.change.at))
        {
            let c = &r.change;
            let start = match (r.started, r.when, &c.when) {
                (Some(t), ..) => t,
                (None, Some((unit, vr)), Some(w)) => {
                    let mut now = [0.0];
                    system.slaves[unit].get_real(&[vr], &mut now)?;
                    let holds = if w.above {
                        now[0] > w.threshold
                    } else {
                        now[0] < w.threshold
                    };
                    if !holds {
                        continue;
                    }
                    *r.started.insert(time)
                }
                _ => *r.started.insert(c.at),
            };
            let slave = &mut *system.slaves[r.slave];
            let value = if c.ramp > 0.0 {
                let from = match r.from {
                    Some(f) => f,
                    None => {
                        let mut now = [0.0];
                        slave.get_real(&[r.vr], &mut now)?;
                        *r.from.insert(now[0])
                    }
                };
                let share = ((time - start) / c.ramp).clamp(0.0, 1.0);
                r.done = share >= 1.0;
                from + (c.value - from) * share
            } else {
                r.done = true;
                c.value
            };
            let set = match r.kind {
                Kind::Real => slave.set_real(&[r.vr], &[value]),
                Kind::Integer => slave.set_integer(&[r.vr], &[value as i32]),
                Kind::Boolean => slave.set_boolean(&[r.vr], &[value == 1.0]),
                Kind::Other => Ok(()),
            };
            set.map_err(|e| {
                e.context(format_args!(
                    "schedule: {}.{} at t = {time} s",
                    c.unit, c.variable
                ))
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Change;
    use crate::mock::{self, SpringConfig};
    use crate::{run, Results, Scheme};

    fn change(at: f64, ramp: f64, variable: &str, value: f64) -> Change {
        Change {
            at,
            ramp,
            unit: "spring".into(),
            variable: variable.into(),
            value,
            when: None,
        }
    }

    /// The pair for 1 s at 0.01 s with `schedule`, under `scheme`.
    fn with(schedule: Vec<Change>, scheme: Scheme) -> Result<Results, crate::Error> {
        let mut system = mock::pair(&SpringConfig::default());
        let options = crate::Options {
            schedule,
            ..mock::options(0.01, 1.0, 0.01, scheme)
        };
        run(&mut system, &options)
    }

    /// Every record of the pushed spring holds `want` of the point before it: what was set
    /// there, before the step from it.
    fn push_seen_is(r: &Results, case: &str, want: impl Fn(f64) -> f64) {
        let time = r.series("time").expect("time");
        let seen = r.series("spring.push_seen").expect("recorded");
        for (k, &t) in time.iter().enumerate().skip(1) {
            let want = want(time[k - 1]);
            assert!(
                (seen[k] - want).abs() < 1e-9,
                "{case} t = {t}: {} not {want}",
                seen[k]
            );
        }
    }

    #[test]
    fn a_ramp_and_a_switch_arrive_when_and_as_said_in_every_scheme() {
        for scheme in [
            Scheme::GaussSeidel,
            Scheme::GaussSeidelTopDown,
            Scheme::Jacobi,
        ] {
            let r = with(
                vec![
                    change(0.5, 0.0, "clamped", 1.0),
                    // From 2 N (the step at 0.1 s) to 12 N over 0.2 s from 0.2 s.
                    change(0.2, 0.2, "push", 12.0),
                    change(0.1, 0.0, "push", 2.0),
                ],
                scheme,
            )
            .expect("ran");
            let time = r.series("time").expect("time");
            push_seen_is(&r, &format!("{scheme:?}"), |set_at| {
                if set_at < 0.1 - 1e-9 {
                    0.0
                } else if set_at < 0.2 - 1e-9 {
                    2.0
                } else {
                    2.0 + 10.0 * ((set_at - 0.2) / 0.2).min(1.0)
                }
            });
            // Clamped from 0.5 s: the lower mass stops where it is.
            let x2 = r.series("spring.position").expect("recorded");
            let at = time
                .iter()
                .position(|&t| t > 0.5 + 1e-9)
                .expect("after 0.5 s");
            assert!(x2[at..].iter().all(|&x| x == x2[at]), "{scheme:?}");
            assert_ne!(x2[at - 2], x2[at], "{scheme:?}: it moved before");
        }
    }

    #[test]
    fn a_change_on_a_condition_starts_where_the_condition_first_holds() {
        let when = |variable: &str, above: bool, threshold: f64| {
            Some(super::Condition {
                unit: "spring".into(),
                variable: variable.into(),
                above,
                threshold,
            })
        };
        let r = with(
            vec![
                change(0.1, 0.0, "push", 2.0),
                // From 0.05 s on, waits until the push is seen (the record at 0.11 s): a ramp
                // of the push from there, 2 → 4 N over 0.1 s.
                Change {
                    when: when("push_seen", true, 1.5),
                    ..change(0.05, 0.1, "push", 4.0)
                },
                // Never holds: never applied.
                Change {
                    when: when("push_seen", false, -1.0),
                    ..change(0.0, 0.0, "clamped", 1.0)
                },
            ],
            Scheme::GaussSeidel,
        )
        .expect("ran");
        push_seen_is(&r, "conditional", |set_at| {
            if set_at < 0.1 - 1e-9 {
                0.0
            } else if set_at < 0.11 - 1e-9 {
                2.0
            } else {
                2.0 + 2.0 * ((set_at - 0.11) / 0.1).min(1.0)
            }
        });
        let x2 = r.series("spring.position").expect("recorded");
        assert_ne!(x2[x2.len() - 2], x2[x2.len() - 1], "never clamped");
        let e = with(
            vec![Change {
                when: when("colour", true, 0.0),
                ..change(0.1, 0.0, "push", 1.0)
            }],
            Scheme::GaussSeidel,
        )
        .unwrap_err();
        assert!(matches!(e, crate::Error::Options { .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            "schedule: spring.push at 0.1 s: condition spring.colour > 0: spring has no variable 'colour'"
        );
    }

    #[test]
    fn what_cannot_be_scheduled_is_refused_before_the_run_every_problem_named() {
        let e = with(
            vec![
                change(0.1, 0.0, "stiffness", 1.0),
                change(0.1, 0.0, "bit_position", 1.0),
                change(0.1, 0.0, "bit_force", 1.0),
                change(0.1, 0.0, "colour", 1.0),
                change(2.0, 0.0, "push", 1.0),
                change(0.1, 0.1, "clamped", 1.0),
                change(0.1, 0.0, "clamped", 0.5),
                Change {
                    unit: "rock".into(),
                    ..change(0.1, 0.0, "push", 1.0)
                },
            ],
            Scheme::GaussSeidel,
        )
        .unwrap_err()
        .to_string();
        let lines: Vec<&str> = e.lines().collect();
        assert_eq!(
            lines,
            [
                "schedule: spring.stiffness at 0.1 s: a fixed parameter: it can only be set before the run (--set)",
                "schedule: spring.bit_position at 0.1 s: an input a connection drives: the connection would overwrite it",
                "schedule: spring.bit_force at 0.1 s: an output: only inputs and tunable parameters can be scheduled",
                "schedule: spring.colour at 0.1 s: spring has no variable 'colour'",
                "schedule: spring.push at 2 s: the time is outside the run [0, 1] s",
                "schedule: spring.clamped at 0.1 s: only a Real ramps; an Integer or Boolean changes at once",
                "schedule: spring.clamped at 0.1 s: 0.5: a Boolean, give 0 or 1",
                "schedule: rock.push at 0.1 s: no unit 'rock' in this run",
            ]
        );
    }
}
