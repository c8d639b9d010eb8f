//! The observer, its one job: recording. What is recorded of each unit (every Real output, the
//! arrays only for probes and sensors, and every connected input) under which column, how often
//! (every `record_interval`, in whole steps, which the loop decides), where it goes (a results
//! file streamed as the run goes, CSV or Parquet: [`crate::results_file`]; the last seconds
//! kept in memory, a whole-run [`History`] decimated to bounded memory) and what the caller gets back ([`Results`]). It reads the units; it never
//! sets or steps them.

use std::collections::VecDeque;
use std::path::PathBuf;

use crate::error::Error;
use crate::results_file::Writer;
use crate::slave::{Kind, Slave};
use crate::snapshots::SnapshotWriter;
use crate::system::System;

/// What the run keeps of its records. The default keeps every record in memory
/// ([`Results::rows`]) and writes no file: short runs and tests. `drillsim run` streams every
/// record to `file` and keeps only the last `keep_last` seconds (what the indicators read) and
/// a decimated [`History`] of the `history` columns (what the plots draw), so its memory does
/// not grow with the length of the run.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Write each record to this file as it is taken, CSV or Parquet by its name (columns: each
    /// column's name and its unit as the FMU declares it, `bitrock.bit_speed [rad/s]`; see
    /// [`crate::results_file`]).
    pub file: Option<PathBuf>,
    /// Keep only the records of the last this many seconds in `Results::rows` (None: all).
    pub keep_last: Option<f64>,
    /// Keep a decimated whole-run history of these columns: `role.variable` names (the column
    /// of the component playing the role), a trailing `*` matching a prefix.
    pub history: Vec<String>,
    /// Time each unit's exchange and doStep (`Results::unit_time`; two clock reads per unit
    /// and step, for `drillsim bench`).
    pub unit_times: bool,
    /// A table of variables written to a file of its own at a coarser interval (drillsim's
    /// depth profiles); `None`: nothing is read for it.
    pub snapshots: Option<crate::snapshots::Snapshots>,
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
    /// Why the run ended early (Ctrl-C: [`Error::Interrupted`]; a failed step; the results
    /// file that could not be written), if it did.
    pub stopped: Option<Error>,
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

/// Recorded: every Real output (arrays only for probes and sensors: `probe[..]`, `sensor[..]`)
/// and every connected input.
fn recorded(name: &str, causality: &str, connected_input: bool) -> bool {
    (causality == "output"
        && (!name.contains('[') || name.starts_with("probe") || name.starts_with("sensor")))
        || connected_input
}

/// Where each record goes: the results file, the rows kept, the history; and what is read of each
/// unit for it.
pub(crate) struct Recorder {
    /// Per unit (in `System::slaves` order): the value references recorded, and their values.
    taps: Vec<(Vec<u32>, Vec<f64>)>,
    columns: Vec<String>,
    units: Vec<String>,
    descriptions: Vec<String>,
    roles: Vec<(String, String)>,
    file: Option<Writer>,
    keep_last: Option<f64>,
    /// Slack on `keep_last`, so the indicators' window finds the same first record whatever
    /// the rounding of its start [s].
    margin: f64,
    rows: VecDeque<Vec<f64>>,
    history: Option<History>,
    snapshots: Option<SnapshotWriter>,
}

impl Recorder {
    /// The columns of `system` (`time`, then `unit.variable` unit by unit, in the order the
    /// units list their variables) and the files `recording` asks for, opened (a CSV's header
    /// written). Records come every `interval` seconds, `capacity` of them at most.
    pub(crate) fn new(
        system: &System,
        recording: &Recording,
        interval: f64,
        capacity: usize,
    ) -> Result<Self, Error> {
        let mut columns = vec!["time".to_string()];
        let mut units = vec!["s".to_string()];
        let mut descriptions = vec!["simulated time".to_string()];
        let taps = system
            .slaves
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let connected: Vec<u32> = system
                    .connections
                    .iter()
                    .filter(|c| c.to == i)
                    .map(|c| c.to_vr)
                    .collect();
                let mut vrs = Vec::new();
                for v in s.variables() {
                    if v.kind == Kind::Real
                        && recorded(
                            &v.name,
                            &v.causality,
                            connected.contains(&v.value_reference),
                        )
                    {
                        vrs.push(v.value_reference);
                        columns.push(format!("{}.{}", s.name(), v.name));
                        units.push(v.unit.clone());
                        descriptions.push(v.description.clone());
                    }
                }
                let values = vec![0.0; vrs.len()];
                (vrs, values)
            })
            .collect();
        let roles = system.roles();
        let file = match &recording.file {
            Some(path) => Some(Writer::for_columns(path, &columns, &units)?),
            None => None,
        };
        let capacity = match recording.keep_last {
            Some(seconds) => capacity.min((seconds / interval) as usize + 4),
            None => capacity,
        };
        let snapshots = match &recording.snapshots {
            Some(spec) => Some(SnapshotWriter::new(spec, &system.slaves, &roles, interval)?),
            None => None,
        };
        Ok(Recorder {
            history: History::new(&columns, &recording.history, &roles),
            snapshots,
            taps,
            columns,
            units,
            descriptions,
            roles,
            file,
            keep_last: recording.keep_last,
            margin: 2.0 * interval,
            rows: VecDeque::with_capacity(capacity),
        })
    }

    /// Take one record of every unit at `time` (`last`: the run's last, which a snapshot
    /// takes whatever its interval).
    pub(crate) fn record(
        &mut self,
        slaves: &mut [Box<dyn Slave>],
        time: f64,
        last: bool,
    ) -> Result<(), Error> {
        // Reuse the oldest row's allocation once the kept window is full.
        let mut row = match (self.keep_last, self.rows.front()) {
            (Some(keep), Some(first)) if first[0] < time - keep - self.margin => {
                self.rows.pop_front().unwrap_or_default()
            }
            _ => Vec::with_capacity(self.columns.len()),
        };
        row.clear();
        row.push(time);
        for (s, (vrs, values)) in slaves.iter_mut().zip(self.taps.iter_mut()) {
            s.get_real(vrs, values)?;
            row.extend_from_slice(values);
        }
        if let Some(file) = &mut self.file {
            file.write(&row)?;
        }
        if let Some(h) = &mut self.history {
            h.offer(&row);
        }
        if let Some(snapshots) = &mut self.snapshots {
            snapshots.offer(slaves, time, last)?;
        }
        self.rows.push_back(row);
        Ok(())
    }

    /// What was recorded, as [`Results`] (the run's own figures left for the loop to fill),
    /// with `stopped` set if the results file could not be written to the end.
    pub(crate) fn finish(mut self) -> Results {
        let failed = self.file.take().and_then(|f| f.finish().err());
        let failed = failed.or(self.snapshots.take().and_then(SnapshotWriter::finish));
        Results {
            columns: self.columns,
            units: self.units,
            descriptions: self.descriptions,
            rows: self.rows.into(),
            history: self.history,
            stopped: failed,
            roles: self.roles,
            ..Results::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mock::{self, SpringConfig};
    use crate::results_file::{csv_column, csv_header, write_row};
    use crate::{run, Scheme};

    /// Every Real output (of the arrays only probes and sensors) and every connected input,
    /// unit by unit in the order they list them; a record every `record_interval` in whole
    /// steps, and one at the end.
    #[test]
    fn outputs_and_connected_inputs_are_recorded_every_interval_and_at_the_end() {
        let mut system = mock::pair(&SpringConfig::default());
        let r = run(
            &mut system,
            &mock::options(1e-3, 0.01, 3e-3, Scheme::GaussSeidel),
        )
        .expect("ran");
        assert_eq!(
            r.columns,
            [
                "time",
                "mass.bit_force",
                "mass.bit_torque",
                "mass.bit_force_d_position",
                "mass.bit_position",
                "mass.bit_velocity",
                "mass.bit_angle",
                "mass.bit_speed",
                "spring.bit_position",
                "spring.bit_velocity",
                "spring.bit_angle",
                "spring.bit_speed",
                "spring.bit_force",
                "spring.bit_torque",
                "spring.bit_force_d_position",
                "spring.position",
                "spring.velocity",
                "spring.probe[1]",
                "spring.push_seen",
            ]
        );
        assert_eq!(r.units[..5], ["s", "N", "N.m", "N/m", "m"]);
        assert_eq!(r.descriptions.len(), r.columns.len());
        // every 3rd step (n·h) and the last
        let h = 1e-3;
        assert_eq!(
            r.series("time").expect("time"),
            [0.0, 3.0 * h, 6.0 * h, 9.0 * h, 0.01]
        );
        assert!(r.rows.iter().all(|row| row.len() == r.columns.len()));
        assert_eq!(r.roles, [("bitrock".to_string(), "spring".to_string())]);
        assert_eq!(r.by_role("bitrock.bit_force"), "spring.bit_force");
    }

    /// A streamed run writes every record to the file, keeps only the last `keep_last`
    /// seconds in memory and a history that halves its resolution instead of growing.
    #[test]
    fn a_streamed_run_keeps_its_window_and_a_bounded_history() {
        let dir = std::env::temp_dir().join(format!("master-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let csv = dir.join("results.csv");
        // records every 1e-2 s step for 800 s: 80 001, more than the history's 65 536
        let (step, stop) = (1e-2, 800.0);
        let run_with = |recording: Recording| {
            let mut system = mock::pair(&SpringConfig::default());
            let options = crate::Options {
                recording,
                ..mock::options(step, stop, step, Scheme::GaussSeidel)
            };
            run(&mut system, &options).expect("ran")
        };
        let r = run_with(Recording {
            file: Some(csv.clone()),
            keep_last: Some(5.0),
            // by role: the component playing `bitrock` is the spring
            history: vec!["bitrock.bit_force".into()],
            unit_times: true,
            snapshots: None,
        });
        let all = run_with(Recording::default());
        assert_eq!(all.rows.len(), 80_001);
        let text = std::fs::read_to_string(&csv).expect("streamed file");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], csv_header(&all.columns, &all.units));
        assert!(lines[0].starts_with("time [s],"), "{}", lines[0]);
        let names: Vec<&str> = lines[0].split(',').map(|h| csv_column(h).0).collect();
        assert_eq!(names, all.columns);
        assert_eq!(lines.len(), 1 + all.rows.len(), "every record in the file");
        let mut last = Vec::new();
        write_row(&mut last, &all.rows[all.rows.len() - 1]).expect("format");
        assert_eq!(
            lines[lines.len() - 1],
            String::from_utf8(last).expect("utf8").trim_end()
        );
        // in memory: the last 5 s (plus the two-record margin), the same values
        let first = r.rows[0][0];
        assert!(
            first <= stop - 5.0 && first > stop - 5.0 - 3.0 * step,
            "kept from {first}"
        );
        assert_eq!(r.rows[..], all.rows[all.rows.len() - r.rows.len()..]);
        // the history: every 2nd record of the whole run, and the last one
        let h = r.history.as_ref().expect("history");
        assert_eq!(h.columns, ["time", "spring.bit_force"]);
        assert_eq!(h.stride, 2);
        let t = r.full_series("time").expect("time");
        assert_eq!(t.len(), 40_001);
        assert_eq!(
            (t[0], t[1], t[t.len() - 1]),
            (0.0, f64::from(0.02_f32), stop)
        );
        let force = r.full_series("spring.bit_force").expect("kept");
        let exact = all.series("spring.bit_force").expect("recorded");
        assert_eq!(force[1], f64::from(exact[2] as f32));
        assert!(
            r.full_series("spring.position").is_none(),
            "only the columns asked for"
        );
        assert_eq!(r.unit_time.len(), 2, "{:?}", r.unit_time);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A history's names: `role.variable` (the component playing the role), a trailing `*`
    /// for a prefix, `time` always first.
    #[test]
    fn a_history_takes_roles_and_prefixes() {
        let columns: Vec<String> = ["time", "a.x", "a.x_dot", "b.x", "b.y"]
            .map(String::from)
            .to_vec();
        let roles = [("bitrock".to_string(), "b".to_string())];
        let wanted = ["a.x*".to_string(), "bitrock.y".to_string()];
        let h = History::new(&columns, &wanted, &roles).expect("asked for");
        assert_eq!(h.columns, ["time", "a.x", "a.x_dot", "b.y"]);
        assert!(History::new(&columns, &[], &roles).is_none());
    }
}
