//! MWD-style downhole channel files (`drillsim run --mwd RATE`), as a service company's
//! downhole recorder hands them over: `mwd.csv`, every channel of the BHA's sensors (its
//! gauges' accelerations in the turning collar frame, the collar's spin as a gyro reads it,
//! the bending moment, the whirl speed) at a fixed rate, and `mwd_summary.csv`, per second of
//! the full-rate record the lateral and axial accelerations' peak and RMS in g, the collar
//! speed's least, largest and mean, and the lateral shocks above the summary's thresholds
//! (docs/MODEL.md §8).
//!
//! Each sample of mwd.csv is the mean of the records over the period ending at its time,
//! (t − 1/RATE, t]: a whole number of records, so the rate must divide the record's. The
//! average is the low-pass an averaging recorder applies before it keeps a sample: a shock
//! shorter than the period is spread over it, which is why the summary's peaks and shock
//! counts are read from the full-rate record, as a tool counts them downhole.

use std::io::Write;
use std::path::{Path, PathBuf};

use master::Results;

use crate::risk::{Excursions, Stats, G, SHOCK_THRESHOLDS_G};
use crate::shown::Shown;

/// The files' names in the output folder.
pub const CHANNELS_FILE: &str = "mwd.csv";
pub const SUMMARY_FILE: &str = "mwd_summary.csv";

/// Records per MWD sample at `rate` [Hz] from a record every `record_interval` seconds: a
/// whole number, at least 1.
pub fn records_per_sample(rate: f64, record_interval: f64) -> Result<usize, String> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(format!("--mwd {rate} Hz: must be a positive rate"));
    }
    let record_rate = 1.0 / record_interval;
    let ratio = record_rate / rate;
    if ratio < 1.0 - 1e-9 {
        return Err(format!(
            "--mwd {}: above the record's rate, {} (a record every {record_interval} s): a channel \
             cannot be resampled finer than it was recorded; record finer (--record {}, not below \
             the step) or ask for {} or less",
            hz(rate),
            hz(record_rate),
            1.0 / rate,
            hz(record_rate)
        ));
    }
    let whole = ratio.round();
    if (ratio - whole).abs() > 1e-6 * whole {
        let rates: Vec<String> = (1..=10).map(|k| hz(record_rate / k as f64)).collect();
        return Err(format!(
            "--mwd {}: the record's rate, {}, is not a whole multiple of it (each MWD sample is the \
             mean of a whole number of records): ask for one of {} …, or record at a multiple of it",
            hz(rate),
            hz(record_rate),
            rates.join(", ")
        ));
    }
    Ok(whole as usize)
}

/// `100 Hz`, `333.3 Hz`.
fn hz(rate: f64) -> String {
    let text = format!("{rate:.1}");
    format!("{} Hz", text.strip_suffix(".0").unwrap_or(&text))
}

/// What the run has of a sensor: its channels' columns and units, and which of them the
/// summary reads.
struct Sensor {
    /// `bha.sensor[k].` as recorded (the component playing the BHA role).
    prefix: String,
    /// Index in the channel list of its radial, tangential, axial accelerations and speed.
    lateral: Option<(usize, usize)>,
    axial: Option<usize>,
    speed: Option<usize>,
}

/// One second of the summary: per sensor the lateral and axial accelerations and speed, and
/// the shocks that started in it per threshold.
#[derive(Clone, Default)]
struct Second {
    lateral: Stats,
    axial: Stats,
    speed: Stats,
    shocks: [usize; 3],
}

/// Writes mwd.csv and mwd_summary.csv into `dir` from the results file (`record`, CSV or
/// Parquet) at `rate` [Hz], in the unit system `shown`; returns the files written. A run
/// without a sensor is refused.
pub fn write(
    results: &Results,
    record: &Path,
    dir: &Path,
    rate: f64,
    shown: Shown,
) -> Result<Vec<PathBuf>, String> {
    let per_sample = records_per_sample(rate, crate::results::record_interval(results))?;
    let sensors = crate::results::sensors(results);
    if sensors.is_empty() {
        return Err(no_sensor());
    }
    // Every channel of every sensor, in the order the BHA outputs them.
    let mut channels: Vec<(String, String)> = Vec::new();
    let mut list = Vec::new();
    for k in &sensors {
        let prefix = results.by_role(&format!("bha.sensor[{k}]."));
        for (c, u) in results.columns.iter().zip(&results.units) {
            if c.starts_with(&prefix) {
                channels.push((c.clone(), u.clone()));
            }
        }
        let at = |field: &str| {
            channels
                .iter()
                .position(|(c, _)| *c == format!("{prefix}{field}"))
        };
        list.push(Sensor {
            lateral: at("acceleration_lateral").zip(at("acceleration_tangential")),
            axial: at("acceleration_axial"),
            speed: at("speed"),
            prefix,
        });
    }
    let fail = |p: &Path, e: std::io::Error| format!("cannot write {}: {e}", p.display());
    let channels_path = dir.join(CHANNELS_FILE);
    let summary_path = dir.join(SUMMARY_FILE);
    let mut samples = std::io::BufWriter::new(
        std::fs::File::create(&channels_path).map_err(|e| fail(&channels_path, e))?,
    );
    let mut seconds = std::io::BufWriter::new(
        std::fs::File::create(&summary_path).map_err(|e| fail(&summary_path, e))?,
    );

    // mwd.csv: each channel in its unit as results.csv has it (SI), or in the unit system's
    // unit of it as results-<system>.csv (`results::export`).
    let in_system = |u: &str| match shown.0 {
        quantity::System::Si => None,
        system => crate::results::in_system(u, system),
    };
    let factors: Vec<f64> = channels
        .iter()
        .map(|(_, u)| in_system(u).map_or(1.0, |(_, factor)| factor))
        .collect();
    let mut header = vec!["time [s]".to_string()];
    header.extend(channels.iter().map(|(c, u)| {
        let unit = in_system(u).map_or(u.as_str(), |(name, _)| name);
        format!("{c} [{unit}]")
    }));
    writeln!(samples, "{}", header.join(",")).map_err(|e| fail(&channels_path, e))?;

    // mwd_summary.csv: accelerations in g (the gauges' and the shock thresholds' unit),
    // speeds in the unit system's.
    let (speed_unit, speed_scale) = shown.axis("rad/s");
    let mut header = vec!["time_start [s]".to_string(), "time_end [s]".to_string()];
    for s in &list {
        let p = &s.prefix;
        if s.lateral.is_some() {
            header.extend([
                format!("{p}lateral_peak [g]"),
                format!("{p}lateral_rms [g]"),
            ]);
        }
        if s.axial.is_some() {
            header.extend([format!("{p}axial_peak [g]"), format!("{p}axial_rms [g]")]);
        }
        if s.speed.is_some() {
            for what in ["min", "max", "mean"] {
                header.push(format!("{p}speed_{what} [{speed_unit}]"));
            }
        }
        if s.lateral.is_some() {
            for t in SHOCK_THRESHOLDS_G {
                header.push(format!("{p}shocks_above_{t}g [1]"));
            }
        }
    }
    writeln!(seconds, "{}", header.join(",")).map_err(|e| fail(&summary_path, e))?;

    let mut names = vec!["time".to_string()];
    names.extend(channels.iter().map(|(c, _)| c.clone()));
    let mut sums = vec![0.0; channels.len()];
    let (mut in_sample, mut records) = (0usize, 0usize);
    let mut row = Vec::with_capacity(channels.len() + 1);
    let mut counters: Vec<[Excursions; 3]> = list
        .iter()
        .map(|_| SHOCK_THRESHOLDS_G.map(|t| Excursions::above(t * G)))
        .collect();
    // The summary's open second: its number from the first record's time, that time.
    let mut second: Option<(i64, f64)> = None;
    let mut current = vec![Second::default(); list.len()];
    let mut error = None;
    master::results_file::stream(record, &names, |r| {
        if error.is_some() {
            return;
        }
        let t = r[0];
        let (open, origin) = *second.get_or_insert((0, t));
        // The second [origin + n, origin + n + 1) this record is in; a record in a later one
        // closes the open one.
        let n = (t - origin + 1e-9).floor() as i64;
        if n > open {
            let start = origin + open as f64;
            if let Err(e) = summary_row(&mut seconds, start, &list, &current, speed_scale) {
                error = Some(fail(&summary_path, e));
            }
            current.iter_mut().for_each(|s| *s = Second::default());
            second = Some((n, origin));
        }
        for ((s, now), counter) in list.iter().zip(&mut current).zip(&mut counters) {
            if let Some((x, y)) = s.lateral {
                let m = r[1 + x].hypot(r[1 + y]);
                now.lateral.offer(m);
                for (count, c) in now.shocks.iter_mut().zip(counter.iter_mut()) {
                    *count += usize::from(c.offer(m));
                }
            }
            if let Some(a) = s.axial {
                now.axial.offer(r[1 + a]);
            }
            if let Some(v) = s.speed {
                now.speed.offer(r[1 + v]);
            }
        }
        // The first record is the period that ends at the start: no sample of its own.
        records += 1;
        if records == 1 {
            return;
        }
        for (sum, v) in sums.iter_mut().zip(&r[1..]) {
            *sum += v;
        }
        in_sample += 1;
        if in_sample == per_sample {
            row.clear();
            row.push(t);
            row.extend(
                sums.iter()
                    .zip(&factors)
                    .map(|(s, k)| s / per_sample as f64 * k),
            );
            if let Err(e) = master::results_file::write_row(&mut samples, &row) {
                error = Some(fail(&channels_path, e));
            }
            sums.iter_mut().for_each(|s| *s = 0.0);
            in_sample = 0;
        }
    })?;
    if let Some(e) = error {
        return Err(e);
    }
    samples.flush().map_err(|e| fail(&channels_path, e))?;
    seconds.flush().map_err(|e| fail(&summary_path, e))?;
    Ok(vec![channels_path, summary_path])
}

/// One line of mwd_summary.csv: the second from `start`.
fn summary_row(
    w: &mut impl Write,
    start: f64,
    sensors: &[Sensor],
    seconds: &[Second],
    speed_scale: f64,
) -> std::io::Result<()> {
    let mut row = vec![start, start + 1.0];
    for (s, now) in sensors.iter().zip(seconds) {
        if s.lateral.is_some() {
            row.extend([now.lateral.peak() / G, now.lateral.rms() / G]);
        }
        if s.axial.is_some() {
            row.extend([now.axial.peak() / G, now.axial.rms() / G]);
        }
        if s.speed.is_some() {
            row.extend([now.speed.min, now.speed.max, now.speed.mean()].map(|v| v * speed_scale));
        }
        if s.lateral.is_some() {
            row.extend(now.shocks.map(|c| c as f64));
        }
    }
    master::results_file::write_row(w, &row)
}

/// Why a run without a downhole sensor has no MWD channels.
pub fn no_sensor() -> String {
    "--mwd: the run has no downhole sensor to record (a [[bha.sensors]] gauge with name and \
     distance_from_bit in the scenario's BHA, and the BHA in the run: not --skip bha)"
        .into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rate_is_a_whole_fraction_of_the_records_and_never_above_it() {
        assert_eq!(records_per_sample(100.0, 1e-3), Ok(10));
        assert_eq!(records_per_sample(1000.0, 1e-3), Ok(1));
        assert_eq!(records_per_sample(250.0, 2e-3), Ok(2));
        let above = records_per_sample(1000.0, 0.01).unwrap_err();
        assert!(
            above.starts_with(
                "--mwd 1000 Hz: above the record's rate, 100 Hz (a record every 0.01 s)"
            ) && above.contains("--record 0.001"),
            "{above}"
        );
        let uneven = records_per_sample(300.0, 1e-3).unwrap_err();
        assert!(
            uneven.contains("1000 Hz, is not a whole multiple of it")
                && uneven.contains("333.3 Hz, 250 Hz"),
            "{uneven}"
        );
        assert!(records_per_sample(-5.0, 1e-3).is_err());
        assert!(records_per_sample(f64::NAN, 1e-3).is_err());
    }

    /// A gauge recorded at 1 kHz for 2.5 s into `dir`/results.csv.
    fn gauge(dir: &Path) -> Results {
        std::fs::create_dir_all(dir).unwrap();
        let fields = [
            "acceleration_axial",
            "acceleration_lateral",
            "acceleration_tangential",
            "speed",
        ];
        let mut columns = vec!["time".to_string()];
        let mut units = vec!["s".to_string()];
        for (f, u) in fields.iter().zip(["m/s2", "m/s2", "m/s2", "rad/s"]) {
            columns.push(format!("bha.sensor[0].{f}"));
            units.push(u.into());
        }
        let header: Vec<String> = columns
            .iter()
            .zip(&units)
            .map(|(c, u)| format!("{c} [{u}]"))
            .collect();
        let mut text = header.join(",") + "\n";
        let mut rows = Vec::new();
        for k in 0..=2500 {
            let t = k as f64 * 1e-3;
            // 1 g lateral with a 30 g shock of 3 ms at 0.5 s and at 1.999–2.001 s (across a
            // second's edge: one shock, counted in the second it starts in); axial k mod 10.
            let shock = (500..503).contains(&k) || (1999..=2001).contains(&k);
            let lateral = if shock { 30.0 * G } else { G };
            let row = vec![t, (k % 10) as f64, lateral, 0.0, 10.0 + (k % 2) as f64];
            text += &format!("{t},{},{lateral},0,{}\n", row[1], row[4]);
            rows.push(row);
        }
        std::fs::write(dir.join("results.csv"), text).unwrap();
        Results {
            columns,
            units,
            descriptions: vec![String::new(); 5],
            rows,
            ..Default::default()
        }
    }

    /// From a Parquet record mwd.csv and mwd_summary.csv are the ones its values give in a CSV,
    /// to the bit.
    #[test]
    fn a_parquet_record_gives_the_channels_its_values_give() {
        let dir = std::env::temp_dir().join(format!("drillsim-mwd-pq-{}", std::process::id()));
        let mut results = gauge(&dir);
        for (k, row) in results.rows.iter_mut().enumerate() {
            row[1] += (0.37 * k as f64).sin(); // not on f32's grid
        }
        let (csv, parquet) =
            crate::results::in_both_formats(&dir, &results.columns, &results.units, &results.rows);
        let files = |record: &Path, into: &str| {
            let out = dir.join(into);
            std::fs::create_dir_all(&out).unwrap();
            write(&results, record, &out, 100.0, Shown::default()).unwrap();
            [CHANNELS_FILE, SUMMARY_FILE].map(|f| std::fs::read_to_string(out.join(f)).unwrap())
        };
        assert_eq!(files(&csv, "a"), files(&parquet, "b"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn samples_are_the_means_of_their_periods_and_seconds_count_each_shock_once() {
        let dir = std::env::temp_dir().join(format!("drillsim-mwd-{}", std::process::id()));
        let results = gauge(&dir);
        write(
            &results,
            &dir.join("results.csv"),
            &dir,
            100.0,
            Shown::default(),
        )
        .unwrap();
        let samples = std::fs::read_to_string(dir.join(CHANNELS_FILE)).unwrap();
        let lines: Vec<&str> = samples.lines().collect();
        assert_eq!(
            lines[0],
            "time [s],bha.sensor[0].acceleration_axial [m/s2],bha.sensor[0].acceleration_lateral [m/s2],bha.sensor[0].acceleration_tangential [m/s2],bha.sensor[0].speed [rad/s]"
        );
        // 250 samples of 10 records: (0, 0.01], the axial 1..9, 0 averages 4.5.
        assert_eq!(lines.len(), 251);
        let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
        assert!((first[0] - 0.01).abs() < 1e-12);
        assert!((first[1] - 4.5).abs() < 1e-12, "{first:?}");
        assert!((first[4] - 10.5).abs() < 1e-12, "{first:?}");
        let summary = std::fs::read_to_string(dir.join(SUMMARY_FILE)).unwrap();
        let lines: Vec<&str> = summary.lines().collect();
        assert!(
            lines[0].contains("bha.sensor[0].lateral_peak [g]"),
            "{}",
            lines[0]
        );
        assert!(
            lines[0].ends_with("bha.sensor[0].shocks_above_50g [1]"),
            "{}",
            lines[0]
        );
        // Whole seconds only: 0–1 and 1–2 (2–2.5 s is not one).
        assert_eq!(lines.len(), 3, "{summary}");
        let second =
            |k: usize| -> Vec<f64> { lines[k].split(',').map(|v| v.parse().unwrap()).collect() };
        let (s0, s1) = (second(1), second(2));
        assert_eq!(&s0[..2], &[0.0, 1.0]);
        assert!((s0[2] - 30.0).abs() < 1e-9, "lateral peak {s0:?}");
        assert!((s0[4] - 9.0 / G).abs() < 1e-9, "axial peak {s0:?}");
        assert_eq!((s0[6], s0[7]), (10.0, 11.0), "speed min and max");
        assert_eq!(&s0[9..], &[1.0, 1.0, 0.0], "one shock above 15 and 25 g");
        // the shock from 1.999 s starts in the second second, not again in the third
        assert_eq!(&s1[9..], &[1.0, 1.0, 0.0]);
        // In field units the channels in gn and rpm, the summary's accelerations still in g.
        write(
            &results,
            &dir.join("results.csv"),
            &dir,
            1000.0,
            Shown(quantity::System::Field),
        )
        .unwrap();
        let samples = std::fs::read_to_string(dir.join(CHANNELS_FILE)).unwrap();
        assert!(
            samples.starts_with("time [s],bha.sensor[0].acceleration_axial [gn]"),
            "{samples:.200}"
        );
        assert!(samples.lines().next().unwrap().ends_with("speed [rpm]"));
        assert_eq!(samples.lines().count(), 2501);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
