//! The readings service companies report a run by (docs/MODEL.md §8): stick-slip as the bit's
//! peak-to-peak rpm over its mean with a 0–3 level, lateral shocks at a downhole gauge as
//! counts above g thresholds per second with a 0–3 level, and the time-resolved stick-slip
//! (severity and stuck fraction over a moving window) and the bit speed's spectrum.

use serde_json::{json, Value};

/// Bit speed below this counts as stuck [rad/s].
pub const STUCK_SPEED: f64 = 0.1;

/// A series' least, largest, mean and RMS value gathered one sample at a time, and how many
/// samples were stuck (|value| < [`STUCK_SPEED`], what the stick-slip readings of a bit speed
/// are made of). The summary's window, the trend's moving window and a depth log's bin read
/// it alike.
#[derive(Debug, Clone, Copy)]
pub struct Stats {
    pub min: f64,
    pub max: f64,
    sum: f64,
    sum_of_squares: f64,
    pub count: usize,
    stuck: usize,
}

impl Default for Stats {
    fn default() -> Self {
        Stats {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            sum: 0.0,
            sum_of_squares: 0.0,
            count: 0,
            stuck: 0,
        }
    }
}

impl Stats {
    pub fn of(speed: &[f64]) -> Stats {
        let mut s = Stats::default();
        speed.iter().for_each(|v| s.offer(*v));
        s
    }

    pub fn offer(&mut self, v: f64) {
        self.min = self.min.min(v);
        self.max = self.max.max(v);
        self.sum += v;
        self.sum_of_squares += v * v;
        self.count += 1;
        if v.abs() < STUCK_SPEED {
            self.stuck += 1;
        }
    }

    /// The mean (NaN without samples).
    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            self.sum / self.count as f64
        }
    }

    /// The root mean square (NaN without samples).
    pub fn rms(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            (self.sum_of_squares / self.count as f64).sqrt()
        }
    }

    /// The largest magnitude, |min| or |max| (0 without samples: nothing exceeded).
    pub fn peak(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.min.abs().max(self.max.abs())
        }
    }

    /// Stick-slip severity (max − min)/(2·|mean|); NaN for a mean of 0.
    pub fn severity(&self) -> f64 {
        let m = self.mean().abs();
        if m > 0.0 {
            (self.max - self.min) / (2.0 * m)
        } else {
            f64::NAN
        }
    }

    /// The fraction of samples stuck (0 without samples).
    pub fn stuck_fraction(&self) -> f64 {
        self.stuck as f64 / self.count.max(1) as f64
    }
}

/// Stick-slip severity (max − min)/(2·mean) of the bit speed and the fraction of samples with
/// |speed| < [`STUCK_SPEED`].
pub fn stick_slip(speed: &[f64]) -> (f64, f64) {
    let s = Stats::of(speed);
    (s.severity(), s.stuck_fraction())
}

/// Peak-to-peak bit speed over its mean at which the stick-slip level steps up to 1, 2, 3.
pub const STICK_SLIP_BANDS: [f64; 3] = [0.5, 1.0, 1.5];

/// Standard gravity, the g a downhole gauge reports in [m/s²].
pub const G: f64 = 9.80665;

/// Lateral acceleration thresholds of the shock counts [g].
pub const SHOCK_THRESHOLDS_G: [f64; 3] = [15.0, 25.0, 50.0];

/// A shock rate at or above this [1/s] counts a threshold as reached (one per 10 s).
pub const SHOCK_RATE_LEVEL: f64 = 0.1;

/// The stick-slip level of a peak-to-peak over mean ratio: the bands passed.
pub fn stick_slip_level(ratio: f64) -> u8 {
    if !ratio.is_finite() {
        return 3; // a bit that does not turn on average
    }
    STICK_SLIP_BANDS.iter().filter(|b| ratio >= **b).count() as u8
}

/// Stick-slip reading of the bit speed [rad/s] over the window.
pub fn stick_slip_reading(speed: &[f64]) -> Value {
    let stats = Stats::of(speed);
    let (lo, hi, mean) = (stats.min, stats.max, stats.mean());
    let rpm = 60.0 / (2.0 * std::f64::consts::PI);
    let ratio = (hi - lo) / mean.abs();
    json!({
        "peak_to_peak_rpm": (hi - lo) * rpm,
        "mean_rpm": mean * rpm,
        "peak_to_peak_over_mean": if ratio.is_finite() { json!(ratio) } else { Value::Null },
        "level": stick_slip_level(ratio),
        "bands": STICK_SLIP_BANDS,
    })
}

/// Separate excursions of a magnitude above a threshold, counted as the samples come: a
/// shock counts once, at the sample it first exceeds the threshold, however long it lasts
/// (and across the summary's window or an MWD summary's second alike).
#[derive(Debug, Clone, Copy)]
pub struct Excursions {
    threshold: f64,
    above: bool,
}

impl Excursions {
    pub fn above(threshold: f64) -> Excursions {
        Excursions {
            threshold,
            above: false,
        }
    }

    /// Whether `m` starts a new excursion.
    pub fn offer(&mut self, m: f64) -> bool {
        let starts = m > self.threshold && !self.above;
        self.above = m > self.threshold;
        starts
    }
}

/// Separate excursions of `magnitude` above `threshold` (an excursion counts once).
fn excursions(magnitude: &[f64], threshold: f64) -> usize {
    let mut counter = Excursions::above(threshold);
    magnitude.iter().filter(|m| counter.offer(**m)).count()
}

/// Lateral shock reading of a gauge's lateral acceleration magnitude [m/s²] sampled every
/// `interval` seconds: per threshold the shocks per second, and the level (thresholds reached
/// at [`SHOCK_RATE_LEVEL`] or more).
pub fn shock_reading(lateral: &[f64], interval: f64) -> Value {
    let seconds = lateral.len() as f64 * interval;
    let rates: Vec<f64> = SHOCK_THRESHOLDS_G
        .iter()
        .map(|t| excursions(lateral, t * G) as f64 / seconds.max(f64::MIN_POSITIVE))
        .collect();
    let level = rates.iter().filter(|r| **r >= SHOCK_RATE_LEVEL).count();
    json!({
        "thresholds_g": SHOCK_THRESHOLDS_G,
        "shocks_per_second": rates,
        "level": level,
        "sample_rate_hz": 1.0 / interval,
    })
}

/// Severity and stuck fraction of the bit speed over a moving window of `window` seconds,
/// every `every` seconds: (window end time, severity, stuck fraction).
pub fn stick_slip_trend(time: &[f64], speed: &[f64], window: f64, every: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    let (Some(&t0), Some(&t1)) = (time.first(), time.last()) else {
        return out;
    };
    let mut end = t0 + window;
    let mut start_index = 0;
    while end <= t1 + 1e-9 {
        while start_index < time.len() && time[start_index] < end - window {
            start_index += 1;
        }
        let end_index = time.partition_point(|t| *t <= end + 1e-12);
        if end_index > start_index + 1 {
            let (severity, stuck) = stick_slip(&speed[start_index..end_index]);
            out.push([end, severity, stuck]);
        }
        end += every;
    }
    out
}

/// One-sided amplitude spectrum of `x` sampled every `interval` seconds, its mean removed and
/// a Hann window applied: (frequency [Hz], amplitude in x's unit).
pub fn spectrum(x: &[f64], interval: f64) -> Vec<(f64, f64)> {
    use rustfft::{num_complex::Complex, FftPlanner};
    let n = x.len();
    if n < 4 {
        return Vec::new();
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let hann = |k: usize| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n as f64).cos();
    let mut buffer: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(k, v)| Complex::new((v - mean) * hann(k), 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
    // the Hann window's coherent gain is ½: a sine of amplitude A reads A
    let scale = 2.0 / (0.5 * n as f64);
    (1..n / 2)
        .map(|k| (k as f64 / (n as f64 * interval), buffer[k].norm() * scale))
        .collect()
}

/// The frequency of the spectrum's highest peak [Hz] (None: an empty or flat spectrum).
pub fn dominant_frequency(spectrum: &[(f64, f64)]) -> Option<f64> {
    spectrum
        .iter()
        .filter(|(_, a)| *a > 0.0)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(f, _)| *f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn stick_slip_levels_follow_the_bands() {
        assert_eq!(stick_slip_level(0.2), 0);
        assert_eq!(stick_slip_level(0.5), 1);
        assert_eq!(stick_slip_level(1.2), 2);
        assert_eq!(stick_slip_level(2.0), 3);
        assert_eq!(stick_slip_level(f64::INFINITY), 3);
        // 120 rpm ± 72 rpm: 144 rpm peak to peak over a 120 rpm mean, level 2
        let speed: Vec<f64> = (0..1000)
            .map(|k| 4.0 * PI * (1.0 + 0.6 * (2.0 * PI * k as f64 / 100.0).sin()))
            .collect();
        let r = stick_slip_reading(&speed);
        assert!(
            (r["peak_to_peak_rpm"].as_f64().unwrap() - 144.0).abs() < 0.1,
            "{r}"
        );
        assert_eq!(r["level"], 2);
    }

    #[test]
    fn shocks_count_separate_excursions_per_second() {
        let g = G;
        // 10 s at 1 kHz: 3 g, with five 20 g spikes of 3 samples and one 60 g
        let mut a = vec![3.0 * g; 10_000];
        for s in [1000, 3000, 5000, 7000, 9000] {
            a[s..s + 3].fill(20.0 * g);
        }
        a[4000] = 60.0 * g;
        let r = shock_reading(&a, 1e-3);
        let rates: Vec<f64> = serde_json::from_value(r["shocks_per_second"].clone()).unwrap();
        assert_eq!(rates, vec![0.6, 0.1, 0.1]);
        assert_eq!(r["level"], 3);
        assert_eq!(shock_reading(&vec![3.0 * g; 10_000], 1e-3)["level"], 0);
    }

    #[test]
    fn the_spectrum_finds_a_sine_at_its_frequency_and_amplitude() {
        // 0.25 Hz stick-slip-like oscillation of 3 rad/s over 40 s at 100 Hz
        let x: Vec<f64> = (0..4000)
            .map(|k| 10.0 + 3.0 * (2.0 * PI * 0.25 * k as f64 * 0.01).sin())
            .collect();
        let s = spectrum(&x, 0.01);
        let f = dominant_frequency(&s).unwrap();
        assert!((f - 0.25).abs() < 1e-9, "{f}");
        let peak = s.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!((peak - 3.0).abs() < 0.05, "{peak}");
    }

    #[test]
    fn the_trend_windows_move_over_the_run() {
        let time: Vec<f64> = (0..=2000).map(|k| k as f64 * 0.01).collect();
        // smooth for 10 s, then stopping half the time
        let speed: Vec<f64> = time
            .iter()
            .map(|t| {
                if *t < 10.0 {
                    5.0
                } else if (t * 2.0).floor() as i64 % 2 == 0 {
                    0.0
                } else {
                    10.0
                }
            })
            .collect();
        let trend = stick_slip_trend(&time, &speed, 5.0, 1.0);
        assert_eq!(trend.len(), 16);
        assert_eq!(trend[0][0], 5.0);
        assert!(trend[0][1].abs() < 1e-12 && trend[0][2] == 0.0);
        let last = trend.last().unwrap();
        assert!(
            (last[1] - 1.0).abs() < 0.02 && (last[2] - 0.5).abs() < 0.02,
            "{last:?}"
        );
    }
}
