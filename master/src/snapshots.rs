//! Snapshots, one job: at a coarser interval than the records, a table of chosen variables
//! written to a CSV file of its own, one line per row of the table (drillsim's depth profiles:
//! a line per drill-string segment and per BHA body). The caller says what each line is (its
//! leading label fields, e.g. a measured depth) and which variables fill its value columns;
//! the master reads the values and knows nothing of what they mean. Taken only when a record
//! is (every `every`-th record and the last), so a run without snapshots does no work for them.

use std::io::Write;
use std::path::PathBuf;

use crate::error::Error;
use crate::slave::{Kind, Slave};

/// What to snapshot and where.
#[derive(Debug, Clone, Default)]
pub struct Snapshots {
    /// The CSV file, written as the run goes.
    pub csv: PathBuf,
    /// Seconds between snapshots; taken at every record that falls on a whole multiple of it
    /// (the record interval rounded to, at least one record), and at the run's last record.
    pub interval: f64,
    /// The names of the label fields and of the value columns, in order (`time` comes first
    /// and is not named here).
    pub header: Vec<String>,
    pub lines: Vec<SnapshotLine>,
}

/// One line of every snapshot: its labels as written, then the values of `variables`
/// (`role.variable` or `component.variable`; `None` leaves the cell empty).
#[derive(Debug, Clone, Default)]
pub struct SnapshotLine {
    pub labels: Vec<String>,
    pub variables: Vec<Option<String>>,
}

/// Where a value column's cell comes from: (unit, position in its tap); `None` left empty.
type Cell = Option<(usize, usize)>;

/// The open snapshot file and where each cell's value comes from.
pub(crate) struct SnapshotWriter {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    /// Records per snapshot.
    every: usize,
    /// Records offered so far.
    seen: usize,
    /// Per unit (in `System::slaves` order): the value references read, and their values.
    taps: Vec<(Vec<u32>, Vec<f64>)>,
    /// Per line: its labels joined, and its value columns' cells.
    lines: Vec<(String, Vec<Cell>)>,
    /// The time of the last snapshot taken (the last record is taken once).
    last_taken: Option<f64>,
}

impl SnapshotWriter {
    /// The file created and its header written; every variable named resolved to a Real of a
    /// unit of `slaves` (by role through `roles`, or by component name).
    pub(crate) fn new(
        spec: &Snapshots,
        slaves: &[Box<dyn Slave>],
        roles: &[(String, String)],
        record_interval: f64,
    ) -> Result<Self, Error> {
        if !(spec.interval > 0.0 && spec.interval.is_finite()) {
            return Err(Error::options(format!(
                "snapshot interval {} s: must be a positive number of seconds",
                spec.interval
            )));
        }
        let every = ((spec.interval / record_interval).round() as usize).max(1);
        let mut taps: Vec<(Vec<u32>, Vec<f64>)> =
            slaves.iter().map(|_| (Vec::new(), Vec::new())).collect();
        let mut lines = Vec::with_capacity(spec.lines.len());
        for line in &spec.lines {
            let mut cells = Vec::with_capacity(line.variables.len());
            for variable in &line.variables {
                let Some(name) = variable else {
                    cells.push(None);
                    continue;
                };
                let (head, tail) = name.split_once('.').ok_or_else(|| {
                    Error::options(format!(
                        "snapshot variable '{name}': expected unit.variable"
                    ))
                })?;
                let component = roles
                    .iter()
                    .find(|(r, _)| r == head)
                    .map_or(head, |(_, c)| c.as_str());
                let unit = slaves
                    .iter()
                    .position(|s| s.name() == component)
                    .ok_or_else(|| {
                        Error::options(format!(
                            "snapshot variable '{name}': no unit '{component}' in the system"
                        ))
                    })?;
                let info = slaves[unit]
                    .var(tail)
                    .filter(|v| v.kind == Kind::Real)
                    .ok_or_else(|| {
                        Error::options(format!(
                            "snapshot variable '{name}': {component} has no Real '{tail}'"
                        ))
                    })?;
                let (vrs, values) = &mut taps[unit];
                let at = match vrs.iter().position(|&vr| vr == info.value_reference) {
                    Some(at) => at,
                    None => {
                        vrs.push(info.value_reference);
                        values.push(0.0);
                        vrs.len() - 1
                    }
                };
                cells.push(Some((unit, at)));
            }
            lines.push((line.labels.join(","), cells));
        }
        let file = std::fs::File::create(&spec.csv).map_err(|e| {
            Error::results(
                &spec.csv,
                format!("cannot create {}: {e}", spec.csv.display()),
            )
        })?;
        let mut out = std::io::BufWriter::new(file);
        let header: Vec<&str> = std::iter::once("time")
            .chain(spec.header.iter().map(String::as_str))
            .collect();
        writeln!(out, "{}", header.join(",")).map_err(|e| {
            Error::results(
                &spec.csv,
                format!("cannot write {}: {e}", spec.csv.display()),
            )
        })?;
        Ok(SnapshotWriter {
            path: spec.csv.clone(),
            out,
            every,
            seen: 0,
            taps,
            lines,
            last_taken: None,
        })
    }

    /// Offered every record at `time`; takes a snapshot at every `every`-th and at the last.
    pub(crate) fn offer(
        &mut self,
        slaves: &mut [Box<dyn Slave>],
        time: f64,
        last: bool,
    ) -> Result<(), Error> {
        let due = self.seen.is_multiple_of(self.every);
        self.seen += 1;
        if !(due || last) || self.last_taken == Some(time) {
            return Ok(());
        }
        self.last_taken = Some(time);
        for (slave, (vrs, values)) in slaves.iter_mut().zip(self.taps.iter_mut()) {
            if !vrs.is_empty() {
                slave.get_real(vrs, values)?;
            }
        }
        self.write(time).map_err(|e| {
            Error::results(
                &self.path,
                format!("cannot write {}: {e}", self.path.display()),
            )
        })
    }

    fn write(&mut self, time: f64) -> std::io::Result<()> {
        let mut text = zmij::Buffer::new();
        let time = text.format(time).to_string();
        for (labels, cells) in &self.lines {
            self.out.write_all(time.as_bytes())?;
            if !labels.is_empty() {
                self.out.write_all(b",")?;
                self.out.write_all(labels.as_bytes())?;
            }
            for cell in cells {
                self.out.write_all(b",")?;
                if let Some((unit, at)) = cell {
                    self.out
                        .write_all(text.format(self.taps[*unit].1[*at]).as_bytes())?;
                }
            }
            self.out.write_all(b"\n")?;
        }
        Ok(())
    }

    /// Flushed; an error names the file.
    pub(crate) fn finish(mut self) -> Option<Error> {
        let e = self.out.flush().err()?;
        Some(Error::results(
            &self.path,
            format!("cannot write {}: {e}", self.path.display()),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mock::{self, SpringConfig};
    use crate::{run, Recording, Scheme};

    /// A snapshot every 0.1 s of a run recorded every 0.01 s for 0.25 s: at 0, 0.1, 0.2 and
    /// the last record (0.25), each one line per table row with its labels and the values the
    /// records hold at that time; a variable named by role (`bitrock` is the spring).
    #[test]
    fn snapshots_come_every_interval_and_at_the_end_with_the_recorded_values() {
        let csv = std::env::temp_dir().join(format!("master-snapshots-{}.csv", std::process::id()));
        let spec = Snapshots {
            csv: csv.clone(),
            interval: 0.1,
            header: vec!["name".into(), "force".into(), "nothing".into()],
            lines: vec![
                SnapshotLine {
                    labels: vec!["upper".into()],
                    variables: vec![Some("mass.bit_force".into()), None],
                },
                SnapshotLine {
                    labels: vec!["lower".into()],
                    variables: vec![Some("bitrock.bit_force".into()), None],
                },
            ],
        };
        let mut system = mock::pair(&SpringConfig::default());
        let options = crate::Options {
            recording: Recording {
                snapshots: Some(spec.clone()),
                ..Recording::default()
            },
            ..mock::options(1e-3, 0.25, 0.01, Scheme::GaussSeidel)
        };
        let r = run(&mut system, &options).expect("ran");
        let text = std::fs::read_to_string(&csv).expect("snapshot file");
        std::fs::remove_file(&csv).ok();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time,name,force,nothing");
        assert_eq!(lines.len(), 1 + 2 * 4, "{text}");
        let force = r.column("mass.bit_force").expect("recorded");
        for (k, t) in [0.0, 0.1, 0.2, 0.25].iter().enumerate() {
            let row = r
                .rows
                .iter()
                .find(|row| (row[0] - t).abs() < 1e-9)
                .expect("a record at the snapshot's time");
            let fields: Vec<&str> = lines[1 + 2 * k].split(',').collect();
            assert_eq!(fields.len(), 4, "{}", lines[1 + 2 * k]);
            assert!((fields[0].parse::<f64>().unwrap() - t).abs() < 1e-9);
            assert_eq!(fields[1], "upper");
            assert_eq!(fields[2].parse::<f64>().unwrap(), row[force]);
            assert_eq!(fields[3], "");
            assert!(lines[2 + 2 * k].contains(",lower,"));
        }
        // An unknown variable is refused by name before the run.
        let mut bad = spec;
        bad.lines[0].variables[0] = Some("mass.no_such".into());
        let mut system = mock::pair(&SpringConfig::default());
        let options = crate::Options {
            recording: Recording {
                snapshots: Some(bad),
                ..Recording::default()
            },
            ..mock::options(1e-3, 0.05, 0.01, Scheme::GaussSeidel)
        };
        let e = run(&mut system, &options)
            .expect_err("no such variable")
            .to_string();
        assert!(e.contains("mass has no Real 'no_such'"), "{e}");
    }
}
