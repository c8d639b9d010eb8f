//! Friction factors back-calculated from a rig's hook loads and torques (`drillsim td
//! --measured FILE.csv`): the open-hole factor, and the cased-hole one above a shoe, that make
//! the steady torque and drag of `torque_drag` fit the readings in least squares.
//!
//! The file is a table by bit depth with any of the columns pick-up, slack-off, rotating (off
//! bottom) hook load and off-bottom torque, each with its unit in its header (`Bit depth (ft)`,
//! `Pick-up [klbf]`, `Torque (kft.lbf)`; none: SI), an empty cell where nothing was read. They
//! are compared with the cases `drillsim td` computes (tripping with the pumps off, rotating
//! with them at their mean flow). Each channel is weighed by the RMS of its readings, so
//! hook loads and torques count alike; the fit is Gauss–Newton with Levenberg's damping on
//! the factors in [0, 2], the Jacobian by central differences.

use std::path::Path;

use fmu_drillstring::section::Segments;

use crate::torque_drag::{Casing, Row, Setup};

/// What a reading is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    PickUp,
    SlackOff,
    Rotating,
    Torque,
}

impl Channel {
    pub const ALL: [Channel; 4] = [
        Channel::PickUp,
        Channel::SlackOff,
        Channel::Rotating,
        Channel::Torque,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Channel::PickUp => "pick-up hook load",
            Channel::SlackOff => "slack-off hook load",
            Channel::Rotating => "rotating off-bottom hook load",
            Channel::Torque => "off-bottom surface torque",
        }
    }

    pub fn si(self) -> &'static str {
        match self {
            Channel::Torque => "N.m",
            _ => "N",
        }
    }

    /// The model's value of this channel.
    pub fn of(self, r: &Row) -> f64 {
        match self {
            Channel::PickUp => r.pick_up,
            Channel::SlackOff => r.slack_off,
            Channel::Rotating => r.rotating,
            Channel::Torque => r.off_bottom_torque,
        }
    }

    /// The channel a column's name (without its unit) names, by the words rig reports use.
    fn of_name(name: &str) -> Option<Channel> {
        let n = name.to_ascii_lowercase().replace(['-', '_'], " ");
        if n.contains("torque") {
            Some(Channel::Torque)
        } else if n.contains("pick") || n == "puw" || n.contains("trip out") {
            Some(Channel::PickUp)
        } else if n.contains("slack") || n == "sow" || n.contains("trip in") {
            Some(Channel::SlackOff)
        } else if n.contains("rotat") || n == "row" || n.contains("free") {
            Some(Channel::Rotating)
        } else {
            None
        }
    }
}

/// One row of readings: the bit depth [m] and the channels read there (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    pub bit_depth: f64,
    pub values: Vec<(Channel, f64)>,
}

fn is_depth(name: &str) -> bool {
    let n = name.trim().to_ascii_lowercase();
    n.contains("depth") || n == "md" || n == "bit md"
}

/// The readings of the table at `path`.
pub fn read(path: &Path) -> Result<Vec<Reading>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The readings of a CSV table's text.
pub fn parse(text: &str) -> Result<Vec<Reading>, String> {
    let mut reader = crate::survey_file::table_reader(text);
    let mut records = reader.records();
    let header = records
        .next()
        .ok_or("no header (bit depth and pick-up, slack-off, rotating, torque)")?
        .map_err(|e| e.to_string())?;
    let mut depth = None;
    let mut columns = Vec::new(); // (field, channel, unit)
    for (i, h) in header.iter().enumerate() {
        let (name, unit) = crate::survey_file::name_and_unit(h);
        if is_depth(name) {
            depth = Some((i, unit.map(str::to_string)));
        } else if let Some(c) = Channel::of_name(name) {
            columns.push((i, c, unit.map(str::to_string)));
        } else {
            return Err(format!(
                "column \"{h}\" is none of bit depth, pick-up, slack-off, rotating, torque"
            ));
        }
    }
    let (depth_field, depth_unit) = depth.ok_or("no bit depth column")?;
    if columns.is_empty() {
        return Err("no hook load or torque column".into());
    }
    let value = |text: &str, unit: &Option<String>, si: &str| {
        let text = match unit {
            Some(u) => format!("{text} {u}"),
            None => text.to_string(),
        };
        quantity::parse(&text, si).map_err(|e| e.to_string())
    };
    let mut readings = Vec::new();
    for (k, record) in records.enumerate() {
        let record = record.map_err(|e| e.to_string())?;
        let line = k + 2;
        let field = |i: usize| record.get(i).unwrap_or("");
        if record.iter().all(str::is_empty) {
            continue;
        }
        let bit_depth = value(field(depth_field), &depth_unit, "m")
            .map_err(|e| format!("line {line}: bit depth: {e}"))?;
        let mut values = Vec::new();
        for (i, c, unit) in &columns {
            if field(*i).is_empty() {
                continue;
            }
            let v = value(field(*i), unit, c.si())
                .map_err(|e| format!("line {line}: {}: {e}", c.name()))?;
            values.push((*c, v));
        }
        readings.push(Reading { bit_depth, values });
    }
    if readings.is_empty() {
        return Err("no readings under the header".into());
    }
    Ok(readings)
}

/// The fitted factors and how well they fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub open_hole: f64,
    /// (factor, standard error) above the shoe, when a shoe was given
    pub cased_hole: Option<(f64, f64)>,
    pub open_hole_error: f64,
    /// per channel read: (channel, RMS of model − reading [SI], readings)
    pub residuals: Vec<(Channel, f64, usize)>,
    pub iterations: usize,
}

/// Factors bounds: what a wall's friction can be.
const BOUNDS: (f64, f64) = (0.0, 2.0);

/// Fits the open-hole factor (and with `shoe` the cased-hole one) to `readings`.
pub fn fit(setup: &Setup, readings: &[Reading], shoe: Option<f64>) -> Result<Fit, String> {
    let segments: Vec<Segments> = readings
        .iter()
        .map(|r| setup.segments_at(r.bit_depth))
        .collect::<Result<_, _>>()?;
    if let Some(shoe) = shoe {
        if !readings.iter().any(|r| r.bit_depth > shoe) {
            return Err(format!(
                "no reading with the bit below the shoe ({shoe} m): the open-hole factor cannot be fitted"
            ));
        }
    }
    let scale: Vec<f64> = Channel::ALL
        .iter()
        .map(|c| {
            let v: Vec<f64> = readings
                .iter()
                .flat_map(|r| r.values.iter().filter(|(k, _)| k == c).map(|(_, v)| *v))
                .collect();
            let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
            if rms > 0.0 {
                rms
            } else {
                1.0
            }
        })
        .collect();
    let channel_scale = |c: Channel| scale[Channel::ALL.iter().position(|k| *k == c).unwrap()];
    // the weighed residuals at factors p = [open] or [open, cased]
    // model − reading of every reading at factors p = [open] or [open, cased]
    let misfits = |p: &[f64]| -> Vec<(Channel, f64)> {
        let casing = shoe.map(|shoe| Casing {
            shoe,
            friction: p[1],
        });
        let mut r = Vec::new();
        for (reading, seg) in readings.iter().zip(&segments) {
            let row = setup.row_in(seg, reading.bit_depth, p[0], casing);
            r.extend(reading.values.iter().map(|(c, v)| (*c, c.of(&row) - v)));
        }
        r
    };
    // ... weighed by each channel's scale
    let residuals = |p: &[f64]| -> Vec<f64> {
        misfits(p)
            .into_iter()
            .map(|(c, m)| m / channel_scale(c))
            .collect()
    };
    let k = if shoe.is_some() { 2 } else { 1 };
    let count = residuals(&vec![0.25; k]).len();
    if count < k {
        return Err(format!("{count} readings cannot fit {k} factors"));
    }
    let cost = |r: &[f64]| 0.5 * r.iter().map(|x| x * x).sum::<f64>();
    let mut p = vec![0.25; k];
    let mut r = residuals(&p);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut jtj = [[0.0; 2]; 2];
    for it in 0..200 {
        iterations = it + 1;
        // Jacobian by central differences
        let h = 1e-5;
        let mut jac = vec![vec![0.0; count]; k];
        for (j, column) in jac.iter_mut().enumerate() {
            let (mut up, mut down) = (p.clone(), p.clone());
            up[j] += h;
            down[j] -= h;
            let (ru, rd) = (residuals(&up), residuals(&down));
            for i in 0..count {
                column[i] = (ru[i] - rd[i]) / (2.0 * h);
            }
        }
        let mut g = [0.0; 2];
        for a in 0..k {
            g[a] = (0..count).map(|i| jac[a][i] * r[i]).sum();
            for b in 0..k {
                jtj[a][b] = (0..count).map(|i| jac[a][i] * jac[b][i]).sum();
            }
        }
        let mut improved = false;
        for _ in 0..30 {
            let step = solve(&jtj, &g, k, lambda);
            let trial: Vec<f64> = (0..k)
                .map(|a| (p[a] - step[a]).clamp(BOUNDS.0, BOUNDS.1))
                .collect();
            let rt = residuals(&trial);
            if cost(&rt) <= cost(&r) {
                let moved = (0..k).map(|a| (trial[a] - p[a]).abs()).fold(0.0, f64::max);
                p = trial;
                r = rt;
                lambda = (lambda * 0.3).max(1e-12);
                improved = moved > 1e-10;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    // standard errors from the curvature: covariance s² (JᵀJ)⁻¹, s² = Σr²/(m − k)
    let dof = (count as f64 - k as f64).max(1.0);
    let s2 = 2.0 * cost(&r) / dof;
    let inverse = invert(&jtj, k);
    let error = |a: usize| (s2 * inverse[a][a]).max(0.0).sqrt();
    let fitted = misfits(&p);
    let mut rms = Vec::new();
    for c in Channel::ALL {
        let of_c: Vec<f64> = fitted
            .iter()
            .filter(|(k, _)| *k == c)
            .map(|(_, m)| *m)
            .collect();
        if !of_c.is_empty() {
            let mean_square = of_c.iter().map(|m| m * m).sum::<f64>() / of_c.len() as f64;
            rms.push((c, mean_square.sqrt(), of_c.len()));
        }
    }
    Ok(Fit {
        open_hole: p[0],
        cased_hole: shoe.map(|_| (p[1], error(1))),
        open_hole_error: error(0),
        residuals: rms,
        iterations,
    })
}

/// (JᵀJ + λ diag(JᵀJ)) δ = g for k = 1 or 2.
fn solve(a: &[[f64; 2]; 2], g: &[f64; 2], k: usize, lambda: f64) -> [f64; 2] {
    let d = |i: usize| a[i][i] * (1.0 + lambda) + 1e-300;
    if k == 1 {
        return [g[0] / d(0), 0.0];
    }
    let (a00, a11, a01) = (d(0), d(1), a[0][1]);
    let det = a00 * a11 - a01 * a01;
    [
        (a11 * g[0] - a01 * g[1]) / det,
        (a00 * g[1] - a01 * g[0]) / det,
    ]
}

fn invert(a: &[[f64; 2]; 2], k: usize) -> [[f64; 2]; 2] {
    if k == 1 {
        return [[1.0 / a[0][0], 0.0], [0.0, 0.0]];
    }
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rig_table_reads_in_its_units() {
        let text =
            "Bit depth (ft),Pick-up (klbf),Slack-off (klbf),Rotating (klbf),Torque (kft.lbf)\n\
                    10000,200,150,,12\n";
        let r = parse(text).unwrap();
        assert_eq!(r.len(), 1);
        assert!((r[0].bit_depth - 3048.0).abs() < 1e-9);
        let v = &r[0].values;
        assert_eq!(v.len(), 3, "the empty rotating cell is no reading: {v:?}");
        assert_eq!(v[0].0, Channel::PickUp);
        assert!((v[0].1 - 200.0 * 4_448.221_615_260_5).abs() < 1e-6);
        assert_eq!(v[2].0, Channel::Torque);
        assert!((v[2].1 - 12e3 * 1.355_817_948_331_400_4).abs() < 1e-6);
    }

    #[test]
    fn a_column_of_nothing_known_is_named() {
        let e = parse("md,hookload at noon\n1000,100\n").unwrap_err();
        assert!(e.contains("\"hookload at noon\""), "{e}");
        let e = parse("md,pick-up (klbf)\n1000,lots\n").unwrap_err();
        assert!(e.contains("line 2: pick-up hook load"), "{e}");
    }
}
