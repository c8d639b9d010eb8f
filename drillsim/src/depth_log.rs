//! The drilling log of a run (depth_log.csv, drawn as depth_log.png): the recorded time
//! series turned into depth bins as a drilling log reads them. Each bin is a stretch of
//! measured depth the hole bottom went through; its ROP is the bin's length over the time the
//! hole bottom took through it, and the WOB, rotary speeds, torques and stick-slip are those
//! recorded in that time (docs/MODEL.md §8).
//!
//! The depth is the bit–rock unit's `hole_depth` (the hole bottom's MD, which the bit is at
//! while it drills); from a unit without one, the recorded ROP integrated from 0 (the depth
//! drilled). Read from the results file, every record (CSV: in full precision; Parquet: the
//! depth to 1 nm, `master::results_file::Precision`): the run's in-memory history is decimated
//! and single precision, 0.5 mm at 4 km, too coarse for a 40 s run that drills centimetres.

use std::path::Path;

use master::Results;

use crate::results::{
    BIT_SPEED, HOLE_DEPTH, ROP, SURFACE_SPEED, SURFACE_TORQUE, TOB, WOB, WOB_TARGET,
};
use crate::risk::Stats;
use crate::shown::Shown;

/// The file's name in the output folder.
pub const FILE_NAME: &str = "depth_log.csv";

/// How many bins the automatic interval aims at: a few tens, as a log of the run's depth reads.
const AUTOMATIC_BINS: f64 = 30.0;

/// Below this the hole has not deepened [m]: a micrometre, far below a record's progress at
/// any ROP drilled (21 m/h is 6 µm per 1 ms record), far above the rounding of a depth.
const NOT_DRILLED: f64 = 1e-6;

/// The most bins a log is made of.
const MOST_BINS: usize = 100_000;

/// Where the log's depth comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum DepthSource {
    /// The bit–rock unit's hole depth (this column).
    HoleDepth(String),
    /// The recorded ROP (this column) integrated from 0 (trapezoids between records).
    RopIntegrated(String),
}

impl DepthSource {
    /// The depth axis' quantity.
    pub fn quantity(&self) -> &'static str {
        match self {
            DepthSource::HoleDepth(_) => "bit depth on bottom, MD",
            DepthSource::RopIntegrated(_) => "depth drilled since the start",
        }
    }
}

/// A recorded channel the log bins: its name in depth_log.csv, its SI unit, the
/// `role.variable` candidates it is recorded as, and whether its range is logged (min, max).
struct Channel {
    key: &'static str,
    si: &'static str,
    candidates: &'static [&'static str],
    range: bool,
}

const CHANNELS: [Channel; 6] = [
    Channel {
        key: "wob",
        si: "N",
        candidates: &WOB,
        range: false,
    },
    Channel {
        key: "wob_setpoint",
        si: "N",
        candidates: &WOB_TARGET,
        range: false,
    },
    Channel {
        key: "bit_speed",
        si: "rad/s",
        candidates: &BIT_SPEED,
        range: true,
    },
    Channel {
        key: "surface_speed",
        si: "rad/s",
        candidates: &SURFACE_SPEED,
        range: true,
    },
    Channel {
        key: "surface_torque",
        si: "N.m",
        candidates: &SURFACE_TORQUE,
        range: false,
    },
    Channel {
        key: "tob",
        si: "N.m",
        candidates: &TOB,
        range: false,
    },
];

/// One depth bin: the part of it the hole bottom went through in the run.
#[derive(Debug, Clone)]
pub struct Bin {
    /// Its top and bottom MD [m] (the first and last bins end where the drilling did).
    pub top: f64,
    pub bottom: f64,
    /// When the hole bottom passed its top and its bottom [s] (the last bin: the run's end).
    pub entered: f64,
    pub left: f64,
    /// Per channel of the log (in [`DepthLog::channels`] order), the records in that time.
    pub stats: Vec<Stats>,
    /// How many records that time holds.
    pub records: usize,
}

impl Bin {
    /// The rate of penetration through the bin [m/s]: its length over the time taken.
    pub fn rop(&self) -> f64 {
        let time = self.left - self.entered;
        if time > 0.0 {
            (self.bottom - self.top) / time
        } else {
            f64::NAN
        }
    }
}

/// The log: the bins from the hole's depth at the first record to its depth at the last.
#[derive(Debug, Clone)]
pub struct DepthLog {
    pub source: DepthSource,
    /// The bin length [m]; bins lie between whole multiples of it.
    pub interval: f64,
    /// Whether the interval was chosen from the drilled depth (no `--log-interval`).
    pub automatic: bool,
    /// The channels binned: their keys (`wob`, `bit_speed`, …) as in [`CHANNELS`], those
    /// recorded.
    pub channels: Vec<&'static str>,
    pub bins: Vec<Bin>,
    /// The run's first and last record [s].
    pub span: (f64, f64),
}

impl DepthLog {
    /// The statistics of channel `key` in bin `bin`, when the run recorded it.
    pub fn stats(&self, bin: &Bin, key: &str) -> Option<Stats> {
        let k = self.channels.iter().position(|c| *c == key)?;
        Some(bin.stats[k])
    }

    pub fn start(&self) -> f64 {
        self.bins.first().map_or(f64::NAN, |b| b.top)
    }

    pub fn end(&self) -> f64 {
        self.bins.last().map_or(f64::NAN, |b| b.bottom)
    }
}

/// What became of the log: made, or not, and why not.
#[derive(Debug)]
pub enum Outcome {
    Log(DepthLog),
    /// No log: the sentence that says why (a run off bottom, no bit–rock unit).
    NoLog(String),
}

/// The depth at each record: the hole depth as recorded (never shallower than before: the
/// hole does not fill in), or the ROP integrated by trapezoids from 0.
struct Depth {
    integrate: bool,
    last: Option<(f64, f64, f64)>,
}

impl Depth {
    fn of(source: &DepthSource) -> Depth {
        Depth {
            integrate: matches!(source, DepthSource::RopIntegrated(_)),
            last: None,
        }
    }

    /// The depth at time `t` from the recorded value `x` (hole depth or ROP).
    fn next(&mut self, t: f64, x: f64) -> f64 {
        let depth = match (self.last, self.integrate) {
            (None, false) => x,
            (None, true) => 0.0,
            (Some((_, _, d)), false) => x.max(d),
            (Some((t0, rop0, d)), true) => d + 0.5 * (rop0 + x.max(0.0)) * (t - t0),
        };
        self.last = Some((t, x.max(0.0), depth));
        depth
    }
}

/// The automatic bin length [m]: 1, 2 or 5 times a power of ten in the depth unit shown,
/// the one nearest (in ratio) to the drilled depth over [`AUTOMATIC_BINS`].
pub fn automatic_interval(drilled: f64, shown: Shown) -> f64 {
    let (_, scale) = shown.axis("m");
    let wanted = drilled * scale / AUTOMATIC_BINS;
    let decade = wanted.log10().floor();
    let candidates =
        (-1..=1).flat_map(|k| [1.0, 2.0, 5.0].map(move |m| m * 10f64.powi(decade as i32 + k)));
    let nice = candidates
        .min_by(|a, b| (a / wanted).ln().abs().total_cmp(&(b / wanted).ln().abs()))
        .unwrap_or(wanted);
    nice / scale
}

/// A bin length as the log says it: three significant digits at most, no trailing zeros
/// (`0.005 m`, `0.02 ft`, `0.164 ft`).
pub fn interval_label(interval: f64, shown: Shown) -> String {
    let (unit, scale) = shown.axis("m");
    let v = interval * scale;
    let decimals = (2 - v.abs().log10().floor() as i64).max(0) as usize;
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    format!("{text} {unit}")
}

/// The log of a run from its results file (`record`, CSV or Parquet), in bins of `interval`
/// metres (None: the automatic interval for the depth drilled, in the unit system `shown`).
pub fn read(
    results: &Results,
    record: &Path,
    interval: Option<f64>,
    shown: Shown,
) -> Result<Outcome, String> {
    let recorded = |candidates: &[&str]| {
        candidates
            .iter()
            .map(|c| results.by_role(c))
            .find(|name| results.column(name).is_some())
    };
    let source =
        match (recorded(&HOLE_DEPTH), recorded(&ROP)) {
            (Some(hole), _) => DepthSource::HoleDepth(hole),
            (None, Some(rop)) => DepthSource::RopIntegrated(rop),
            (None, None) => return Ok(Outcome::NoLog(
                "no depth log: the run recorded neither a hole depth nor an ROP (no bit–rock unit)"
                    .into(),
            )),
        };
    let depth_column = match &source {
        DepthSource::HoleDepth(c) | DepthSource::RopIntegrated(c) => c.clone(),
    };

    // First pass: the depth drilled, which the bins are laid over.
    let (mut start, mut end, mut span) = (None, f64::NAN, (f64::NAN, f64::NAN));
    let mut depth = Depth::of(&source);
    master::results_file::stream(record, &["time".into(), depth_column.clone()], |r| {
        let d = depth.next(r[0], r[1]);
        if start.is_none() {
            start = Some(d);
            span.0 = r[0];
        }
        end = d;
        span.1 = r[0];
    })?;
    let Some(start) = start else {
        return Ok(Outcome::NoLog(format!(
            "no depth log: {} holds no record",
            record.display()
        )));
    };
    let drilled = end - start;
    // (NaN, a depth that is no number, counts as not drilled)
    if drilled.is_nan() || drilled < NOT_DRILLED {
        return Ok(Outcome::NoLog(format!(
            "no depth log: the hole did not deepen from {} in {}: the bit stayed off bottom, or \
             on bottom it did not cut (a WOB below the bit–rock law's threshold)",
            shown.q(start, "m", 3),
            crate::shown::span(span.0, span.1),
        )));
    }
    let automatic = interval.is_none();
    let interval = interval.unwrap_or_else(|| automatic_interval(drilled, shown));
    let count = (drilled / interval).ceil() + 1.0;
    if count.is_nan() || count > MOST_BINS as f64 {
        return Err(format!(
            "--log-interval {}: {count:.0} bins over the {} drilled; at most {MOST_BINS} (a longer interval)",
            interval_label(interval, shown),
            shown.q(drilled, "m", 3)
        ));
    }
    // The bins' edges: the start, the whole multiples of the interval inside, the end (none
    // within a millionth of the interval of the start or end: no sliver of rounding).
    let mut edges = vec![start];
    let first = (start / interval).floor() as i64 + 1;
    let mut k = first;
    loop {
        let e = k as f64 * interval;
        if e >= end - 1e-6 * interval {
            break;
        }
        if e > start + 1e-6 * interval {
            edges.push(e);
        }
        k += 1;
    }
    edges.push(end);

    // Second pass: when the hole bottom passed each edge, and what was recorded in each bin.
    let channels: Vec<(&Channel, String)> = CHANNELS
        .iter()
        .filter_map(|c| recorded(c.candidates).map(|name| (c, name)))
        .collect();
    let mut names = vec!["time".to_string(), depth_column];
    names.extend(channels.iter().map(|(_, name)| name.clone()));
    let bins = edges.len() - 1;
    let mut passed = vec![f64::NAN; edges.len()];
    let mut stats = vec![vec![Stats::default(); channels.len()]; bins];
    let mut records = vec![0usize; bins];
    let mut depth = Depth::of(&source);
    let mut previous: Option<(f64, f64)> = None;
    let mut next_edge = 0;
    master::results_file::stream(record, &names, |r| {
        let (t, d) = (r[0], depth.next(r[0], r[1]));
        // The hole bottom passes an edge between two records where it went from above it to
        // below it: linearly in between (the start: the last record before it deepened).
        if let Some((t0, d0)) = previous {
            while next_edge + 1 < edges.len() && edges[next_edge] < d {
                let e = edges[next_edge];
                passed[next_edge] = t0 + (e - d0) / (d - d0) * (t - t0);
                next_edge += 1;
            }
        }
        previous = Some((t, d));
        // Before the hole first deepens the bit is getting to or onto bottom, not drilling:
        // the first bin starts with the last such record.
        if d <= start {
            stats[0].iter_mut().for_each(|s| *s = Stats::default());
            records[0] = 0;
        }
        let bin = edges[1..bins].partition_point(|e| *e <= d);
        for (s, v) in stats[bin].iter_mut().zip(&r[2..]) {
            s.offer(*v);
        }
        records[bin] += 1;
    })?;
    passed[bins] = span.1;
    let bins = (0..bins)
        .map(|k| Bin {
            top: edges[k],
            bottom: edges[k + 1],
            entered: passed[k],
            left: passed[k + 1],
            stats: stats[k].clone(),
            records: records[k],
        })
        .collect();
    Ok(Outcome::Log(DepthLog {
        source,
        interval,
        automatic,
        channels: channels.iter().map(|(c, _)| c.key).collect(),
        bins,
        span,
    }))
}

/// depth_log.csv in the unit system `shown`: per bin its top and bottom MD, the times the hole
/// bottom passed them, the ROP, each channel's mean (the speeds' min and max too), the bit
/// speed's stick-slip severity and stuck fraction, the records it holds. An empty cell: a bin
/// crossed between two records, with none in it.
pub fn write_csv(log: &DepthLog, path: &Path, shown: Shown) -> Result<(), String> {
    let unit = |si: &str| shown.axis(si);
    let (md_unit, md) = unit("m");
    let (rop_unit, rop) = unit("m/s");
    let mut header = vec![
        format!("md_top [{md_unit}]"),
        format!("md_bottom [{md_unit}]"),
        "time_top [s]".to_string(),
        "time_bottom [s]".to_string(),
        format!("rop [{rop_unit}]"),
    ];
    let channels: Vec<&Channel> = log
        .channels
        .iter()
        .filter_map(|key| CHANNELS.iter().find(|c| c.key == *key))
        .collect();
    for c in &channels {
        let (u, _) = unit(c.si);
        header.push(format!("{} [{u}]", c.key));
        if c.range {
            header.push(format!("{}_min [{u}]", c.key));
            header.push(format!("{}_max [{u}]", c.key));
        }
    }
    let bit_speed = log.channels.contains(&"bit_speed");
    if bit_speed {
        header.push("stick_slip_severity [1]".into());
        header.push("stuck_fraction [1]".into());
    }
    header.push("records [1]".into());
    let number = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    let mut w = csv::Writer::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let fail = |e: csv::Error| format!("{}: {e}", path.display());
    w.write_record(&header).map_err(fail)?;
    for bin in &log.bins {
        let mut row = vec![
            number(bin.top * md),
            number(bin.bottom * md),
            number(bin.entered),
            number(bin.left),
            number(bin.rop() * rop),
        ];
        for (c, s) in channels.iter().zip(&bin.stats) {
            let (_, k) = unit(c.si);
            let empty = s.count == 0;
            let value = |v: f64| if empty { String::new() } else { number(v * k) };
            row.push(value(s.mean()));
            if c.range {
                row.push(value(s.min));
                row.push(value(s.max));
            }
        }
        if let Some(s) = log.stats(bin, "bit_speed") {
            let (severity, stuck) = if s.count == 0 {
                (f64::NAN, f64::NAN)
            } else {
                (s.severity(), s.stuck_fraction())
            };
            row.push(number(severity));
            row.push(number(stuck));
        }
        row.push(bin.records.to_string());
        w.write_record(&row).map_err(fail)?;
    }
    w.flush().map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run recorded every 10 ms into `dir`/results.csv: on bottom without drilling for 1 s,
    /// then drilling at `rop(t)`; WOB 100 kN, the bit at 10 rad/s.
    fn run(dir: &Path, seconds: f64, rop: impl Fn(f64) -> f64) -> Results {
        std::fs::create_dir_all(dir).unwrap();
        let columns: Vec<String> = [
            "time",
            "bitrock.bit_speed",
            "bitrock.bit_force",
            "bitrock.rop",
            "bitrock.hole_depth",
        ]
        .map(String::from)
        .into();
        let mut text = "time [s],bitrock.bit_speed [rad/s],bitrock.bit_force [N],bitrock.rop [m/s],bitrock.hole_depth [m]\n".to_string();
        let (mut depth, mut rows) = (1000.0, Vec::new());
        let n = (seconds / 0.01).round() as usize;
        for k in 0..=n {
            let t = 0.01 * k as f64;
            let r = if k <= 100 { 0.0 } else { rop(t) };
            if k > 0 {
                depth += r * 0.01;
            }
            let row = vec![t, 10.0, 1e5, r, depth];
            text += &format!("{t},10,100000,{r},{depth}\n");
            rows.push(row);
        }
        std::fs::write(dir.join("results.csv"), text).unwrap();
        Results {
            columns,
            rows,
            simulated: seconds,
            ..Default::default()
        }
    }

    fn log(dir: &Path, results: &Results, interval: Option<f64>) -> DepthLog {
        match read(
            results,
            &dir.join("results.csv"),
            interval,
            Shown::default(),
        )
        .unwrap()
        {
            Outcome::Log(log) => log,
            Outcome::NoLog(why) => panic!("{why}"),
        }
    }

    #[test]
    fn the_bins_cover_the_drilled_depth_and_read_its_rop() {
        let dir = std::env::temp_dir().join(format!("drillsim-log-{}", std::process::id()));
        // 36 m/h (0.01 m/s) from 1 s to 11 s: 0.1 m drilled.
        let results = run(&dir, 11.0, |_| 0.01);
        let log = log(&dir, &results, Some(0.01));
        assert_eq!(log.bins.len(), 10);
        assert!((log.start() - 1000.0).abs() < 1e-12);
        assert!((log.end() - 1000.1).abs() < 1e-9, "{}", log.end());
        for pair in log.bins.windows(2) {
            assert_eq!(pair[0].bottom, pair[1].top, "contiguous");
        }
        for bin in &log.bins {
            assert!((bin.rop() - 0.01).abs() < 1e-9, "{}", bin.rop());
        }
        // The 1 s on bottom before the hole deepens is not in the first bin: it starts at the
        // last record before (1.00 s), and holds the records of its 1 s.
        let first = &log.bins[0];
        assert!((first.entered - 1.0).abs() < 1e-9, "{}", first.entered);
        let wob = log.stats(first, "wob").unwrap();
        assert!((99..=101).contains(&first.records), "{}", first.records);
        assert_eq!(wob.count, first.records);
        assert!((wob.mean() - 1e5).abs() < 1e-6);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_slower_stretch_reads_slower_and_partial_end_bins_keep_their_own_rate() {
        let dir = std::env::temp_dir().join(format!("drillsim-log-slow-{}", std::process::id()));
        // 0.01 m/s to 6 s (0.05 m), then 0.002 m/s to 11 s (0.01 m), in 0.02 m bins: two at
        // 0.01 m/s, the last from 1000.04 m (at 5 s) to the end at 1000.06 m at its own rate,
        // 0.02 m in 6 s.
        let results = run(&dir, 11.0, |t| if t < 5.995 { 0.01 } else { 0.002 });
        let log = log(&dir, &results, Some(0.02));
        let rops: Vec<f64> = log.bins.iter().map(Bin::rop).collect();
        assert_eq!(log.bins.len(), 3, "{rops:?}");
        assert!((rops[0] - 0.01).abs() < 1e-9, "{rops:?}");
        assert!((rops[1] - 0.01).abs() < 1e-9, "{rops:?}");
        let last = &log.bins[2];
        // 1000 sums of 0.1 mm onto 1000 m: 1e-10 m of rounding, 1e-8 s at 0.01 m/s
        assert!((last.entered - 5.0).abs() < 1e-6, "{}", last.entered);
        assert!((last.left - 11.0).abs() < 1e-12, "{}", last.left);
        assert!((last.bottom - 1000.06).abs() < 1e-3, "{}", last.bottom);
        assert!(
            (rops[2] - (last.bottom - 1000.04) / 6.0).abs() < 1e-12,
            "{rops:?}"
        );
        assert!((rops[2] - 0.02 / 6.0).abs() < 2e-5, "{rops:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// From a Parquet record the log is the one its values give in a CSV, to the bit: the
    /// reader is the same for both.
    #[test]
    fn a_parquet_record_gives_the_log_its_values_give() {
        let dir = std::env::temp_dir().join(format!("drillsim-log-pq-{}", std::process::id()));
        let results = run(&dir, 11.0, |t| 0.01 + 0.005 * (3.0 * t).sin());
        let units = ["s", "rad/s", "N", "m/s", "m"].map(String::from);
        let (csv, parquet) =
            crate::results::in_both_formats(&dir, &results.columns, &units, &results.rows);
        let text = |record: &Path, name: &str| {
            let Outcome::Log(log) = read(&results, record, Some(0.01), Shown::default()).unwrap()
            else {
                panic!("no log");
            };
            let path = dir.join(name);
            write_csv(&log, &path, Shown::default()).unwrap();
            std::fs::read_to_string(path).unwrap()
        };
        let (from_csv, from_parquet) = (text(&csv, "a.csv"), text(&parquet, "b.csv"));
        assert!(from_csv.lines().count() > 10, "{from_csv}");
        assert_eq!(from_csv, from_parquet);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_that_does_not_drill_has_no_log_and_says_so() {
        let dir = std::env::temp_dir().join(format!("drillsim-log-off-{}", std::process::id()));
        let results = run(&dir, 3.0, |_| 0.0);
        let outcome = read(&results, &dir.join("results.csv"), None, Shown::default()).unwrap();
        match outcome {
            Outcome::NoLog(why) => assert!(
                why.contains("the hole did not deepen from 1000.000 m in 0–3 s"),
                "{why}"
            ),
            Outcome::Log(_) => panic!("a log of nothing"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_automatic_interval_gives_a_few_tens_of_round_bins_in_the_unit_shown() {
        let si = Shown::default();
        let field = Shown(quantity::System::Field);
        // The default run's 0.179 m: 0.005 m (36 bins), 0.02 ft (29 bins).
        assert!((automatic_interval(0.179, si) - 0.005).abs() < 1e-15);
        assert!((automatic_interval(0.179, field) - 0.02 * 0.3048).abs() < 1e-15);
        assert_eq!(interval_label(0.005, si), "0.005 m");
        assert_eq!(interval_label(0.02 * 0.3048, field), "0.02 ft");
        assert_eq!(interval_label(0.05, field), "0.164 ft");
        assert_eq!(interval_label(10.0, si), "10 m");
        for drilled in [1e-4, 0.03, 0.179, 2.0, 75.0, 900.0] {
            let bins = drilled / automatic_interval(drilled, si);
            assert!((15.0..=60.0).contains(&bins), "{drilled} m: {bins} bins");
        }
    }
}
