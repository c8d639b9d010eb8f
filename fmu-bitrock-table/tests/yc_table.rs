//! A table sampled from the thesis law (Yigit–Christoforou, `fmu-bitrock` with the vertical
//! scenarios' constants)
//! reproduces that law between its grid points within the bilinear interpolation error, and
//! `scenarios/bit-performance-yc.csv` is that sample: regenerated here and compared, so it cannot
//! drift from the law (`UPDATE_YC_TABLE=1 cargo test -p fmu-bitrock-table --test yc_table`
//! rewrites it).

use std::f64::consts::PI;
use std::path::PathBuf;

use fmu_bitrock::bit_rock::{evaluate, steady_state, BitMotion};
use fmu_bitrock::BitRockParams;
use fmu_bitrock_table::table::{steady_rop, TableParams};
use fmu_bitrock_table::BitPerformance;

const KN: f64 = 1e3;
const M_PER_H: f64 = 1.0 / 3600.0;

/// rpm → rad/s as the CSV reader converts it (× 2π / 60), so the sample's speeds are the
/// file's to the bit.
fn rpm(s: f64) -> f64 {
    s * (2.0 * PI) / 60.0
}

/// The file's grid, field units: it covers the vertical-well scenarios' operating point
/// (100 kN, 60 rpm = 6.28 rad/s: a grid speed, between the 90 and 120 kN rows) and, with its
/// 1 rpm column, the thesis law's torque peak near standstill (3.6 kN·m at 100 kN, 0.1 rad/s)
/// that makes a bit stick.
const WOB_KN: [f64; 6] = [0.0, 30.0, 60.0, 90.0, 120.0, 150.0];
const SPEED_RPM: [f64; 6] = [0.0, 1.0, 20.0, 60.0, 120.0, 240.0];

/// The thesis law's steady ROP [m/s] and TOB [N·m] at `wob` [N] and `speed` [rad/s] on a flat
/// bottom: its own `steady_state` where it drills (ROP = C1 WOB √ω + C2 > 0, the bit advancing
/// at that ROP), else the bit resting on the rock at that WOB (ROP 0, friction only).
fn yc(p: &BitRockParams, wob: f64, speed: f64) -> (f64, f64) {
    let flat = BitRockParams {
        profile_amplitude: 0.0,
        ..p.clone()
    };
    let rop = if speed > 0.0 {
        p.rop_c1 * wob * speed.sqrt() + p.rop_c2
    } else {
        0.0
    };
    let f = if rop > 0.0 {
        steady_state(&flat, rop, speed)
    } else {
        let resting = BitMotion {
            position: wob / p.rock_stiffness + p.initial_gap,
            velocity: 0.0,
            angle: 0.0,
            speed,
        };
        evaluate(&flat, &resting, 0.0)
    };
    assert!(
        (f.wob - wob).abs() <= 1e-9 * wob.max(1.0),
        "the law's steady state at {wob} N is at {} N",
        f.wob
    );
    (f.rop, f.tob)
}

/// The thesis law sampled on the grid (SI).
fn sampled(p: &BitRockParams, wob_kn: &[f64], speed_rpm: &[f64]) -> BitPerformance {
    let wob: Vec<f64> = wob_kn.iter().map(|w| w * KN).collect();
    let speed: Vec<f64> = speed_rpm.iter().map(|&s| rpm(s)).collect();
    let at = |k: usize| -> Vec<Vec<f64>> {
        wob.iter()
            .map(|&w| {
                speed
                    .iter()
                    .map(|&s| {
                        let (rop, tob) = yc(p, w, s);
                        [rop, tob][k]
                    })
                    .collect()
            })
            .collect()
    };
    BitPerformance {
        rop: at(0),
        tob: at(1),
        wob,
        speed,
    }
}

/// Printed to 1e-5 m/h and 1e-5 kN·m.
const ROP_RESOLUTION: f64 = 1e-5 * M_PER_H;
const TOB_RESOLUTION: f64 = 1e-5 * KN;

/// The CSV of the sample in field units, with the comment that says where it comes from.
fn csv(p: &BitRockParams, t: &BitPerformance) -> String {
    let mut s = format!(
        "# Bit-performance table sampled from the Yigit-Christoforou law (thesis eq 3.27-3.34) with the\n\
         # constants of scenarios/vertical-stick-slip.toml (C1 = {:e} m/(s N sqrt(rad/s)), C2 = {:e} m/s,\n\
         # r_b = {} m, mu0 = {}, alpha = {}, beta = {}, gamma = {}, nu = {}, xi = {}, W_fs = {} kN), in steady\n\
         # drilling on a flat bottom. Written and checked by fmu-bitrock-table/tests/yc_table.rs, test\n\
         # the_yc_sample_file_is_the_thesis_law_sampled (it fails when this file and the law differ;\n\
         # UPDATE_YC_TABLE=1 cargo test -p fmu-bitrock-table --test yc_table rewrites it).\n\
         wob [kN], speed [rpm], rop [m/h], tob [kN.m]\n",
        p.rop_c1,
        p.rop_c2,
        p.bit_radius,
        p.friction_mu0,
        p.friction_alpha,
        p.friction_beta,
        p.friction_gamma,
        p.friction_nu,
        p.cutting_xi,
        p.cutting_threshold_wob / KN,
    );
    for (i, w) in WOB_KN.iter().enumerate() {
        for (j, r) in SPEED_RPM.iter().enumerate() {
            s += &format!(
                "{w}, {r}, {:.5}, {:.5}\n",
                t.rop[i][j] / M_PER_H,
                t.tob[i][j] / KN
            );
        }
    }
    s
}

/// The law the sample file is drawn from: the thesis constants (fmu-bitrock's defaults) with
/// the field torque's C1 = 4e-8 of the vertical-well scenarios (thesis Table 3.3), so that
/// `scenarios/vertical-table.toml` drills the rock `scenarios/vertical-stick-slip.toml` does.
fn sample_law() -> BitRockParams {
    BitRockParams {
        rop_c1: 4e-8,
        ..Default::default()
    }
}

fn file() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/bit-performance-yc.csv")
}

#[test]
fn the_yc_sample_file_is_the_thesis_law_sampled() {
    let p = sample_law();
    let law = sampled(&p, &WOB_KN, &SPEED_RPM);
    if std::env::var_os("UPDATE_YC_TABLE").is_some() {
        std::fs::write(file(), csv(&p, &law)).unwrap();
    }
    let text = std::fs::read_to_string(file()).expect("scenarios/bit-performance-yc.csv");
    let read = BitPerformance::from_csv(&text).expect("the file reads");
    assert_eq!(read.wob, law.wob);
    assert_eq!(read.speed, law.speed);
    for (i, w) in WOB_KN.iter().enumerate() {
        for (j, s) in SPEED_RPM.iter().enumerate() {
            for (name, file, law, resolution) in [
                ("rop", read.rop[i][j], law.rop[i][j], ROP_RESOLUTION),
                ("tob", read.tob[i][j], law.tob[i][j], TOB_RESOLUTION),
            ] {
                assert!(
                    (file - law).abs() <= 0.5 * resolution * (1.0 + 1e-6),
                    "{name} at {w} kN, {s} rpm: the file has {file}, the law {law} (UPDATE_YC_TABLE=1 rewrites the file)"
                );
            }
        }
    }
    // The header comment is the generator's, constants included.
    let comment: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
    let expect = csv(&p, &law);
    let expect: Vec<&str> = expect.lines().take_while(|l| l.starts_with('#')).collect();
    assert_eq!(comment, expect);
}

/// The default table (`BitPerformance::default`) is the thesis law at its grid, rounded to 4
/// significant digits, as its documentation says.
#[test]
fn the_default_table_is_the_thesis_law_rounded() {
    let d = BitPerformance::default();
    let wob_kn: Vec<f64> = d.wob.iter().map(|w| w / KN).collect();
    let speed_rpm: Vec<f64> = d.speed.iter().map(|s| (s / rpm(1.0)).round()).collect();
    let law = sampled(&BitRockParams::default(), &wob_kn, &speed_rpm);
    for (i, w) in wob_kn.iter().enumerate() {
        for (j, s) in speed_rpm.iter().enumerate() {
            for (name, got, want) in [
                ("rop", d.rop[i][j], law.rop[i][j]),
                ("tob", d.tob[i][j], law.tob[i][j]),
            ] {
                assert!(
                    (got - want).abs() <= 5e-4 * want.abs(),
                    "{name} at {w} kN, {s} rpm: {got} vs the law {want}"
                );
            }
        }
    }
}

/// The bilinear interpolation error bound at (w, s) in the cell [w0, w1] × [s0, s1] for a
/// function `f` smooth there: |f − I f| ≤ (w − w0)(w1 − w)/2 max|f_ww| + (s − s0)(s1 − s)/2
/// max|f_ss| (interpolating along one axis, then the other; linear interpolation between a
/// and b errs by f''(ξ)/2 (x − a)(b − x), Δ²/8 max|f''| at the middle), the second derivatives
/// estimated by central differences (steps of 1/200 of the cell) at 21 × 21 points of the
/// cell, its edges included.
fn bilinear_bound(
    f: impl Fn(f64, f64) -> f64,
    (w, s): (f64, f64),
    (w0, w1): (f64, f64),
    (s0, s1): (f64, f64),
) -> f64 {
    let (dw, ds) = (w1 - w0, s1 - s0);
    let (hw, hs) = (dw / 200.0, ds / 200.0);
    let (mut fww, mut fss) = (0.0_f64, 0.0_f64);
    for a in 0..=20 {
        for b in 0..=20 {
            let x = w0 + dw * a as f64 / 20.0;
            let y = s0 + ds * b as f64 / 20.0;
            let c = f(x, y);
            fww = fww.max(((f(x + hw, y) - 2.0 * c + f(x - hw, y)) / (hw * hw)).abs());
            fss = fss.max(((f(x, y + hs) - 2.0 * c + f(x, y - hs)) / (hs * hs)).abs());
        }
    }
    (w - w0) * (w1 - w) / 2.0 * fww + (s - s0) * (s1 - s) / 2.0 * fss
}

#[test]
fn a_table_sampled_from_the_thesis_law_reproduces_it_between_grid_points() {
    let p = sample_law();
    let text = std::fs::read_to_string(file()).expect("scenarios/bit-performance-yc.csv");
    let table = TableParams {
        performance: BitPerformance::from_csv(&text).unwrap(),
        ..Default::default()
    };
    let t = &table.performance;
    // (WOB kN, speed rpm) in cells where the thesis law is smooth: WOB ≥ 30 kN (above W_fs,
    // and above the ROP threshold for speeds ≥ 20 rpm), speed ≥ 20 rpm. The operating point of
    // the vertical-well scenarios first (60 rpm is a grid speed: only the WOB interpolates).
    let points = [
        (100.0, 60.0),
        (110.0, 50.0),
        (75.0, 40.0),
        (135.0, 90.0),
        (45.0, 180.0),
        (100.0, 30.0),
    ];
    let cell = |axis: &[f64], x: f64| {
        let i = axis.partition_point(|&a| a <= x) - 1;
        (axis[i], axis[i + 1])
    };
    for (wob_kn, speed_rpm) in points {
        let (wob, speed) = (wob_kn * KN, rpm(speed_rpm));
        let (rop_law, tob_law) = yc(&p, wob, speed);
        let rop = steady_rop(&table, wob, speed);
        let tob = t.tob(wob, speed).value;
        let (cw, cs) = (cell(&t.wob, wob), cell(&t.speed, speed));
        let rop_bound =
            bilinear_bound(|w, s| yc(&p, w, s).0, (wob, speed), cw, cs) + ROP_RESOLUTION;
        let tob_bound =
            bilinear_bound(|w, s| yc(&p, w, s).1, (wob, speed), cw, cs) + TOB_RESOLUTION;
        println!(
            "{wob_kn} kN, {speed_rpm} rpm: ROP {:.4} m/h vs the law {:.4} ({:+.2e}, bound {:.2e}); TOB {:.2} N.m vs {:.2} ({:+.2e}, bound {:.2e})",
            rop / M_PER_H,
            rop_law / M_PER_H,
            rop / rop_law - 1.0,
            rop_bound / rop_law,
            tob,
            tob_law,
            tob / tob_law - 1.0,
            tob_bound / tob_law
        );
        assert!(
            (rop - rop_law).abs() <= rop_bound,
            "{wob_kn} kN, {speed_rpm} rpm: ROP {rop} vs {rop_law}, bound {rop_bound}"
        );
        assert!(
            (tob - tob_law).abs() <= tob_bound,
            "{wob_kn} kN, {speed_rpm} rpm: TOB {tob} vs {tob_law}, bound {tob_bound}"
        );
        // And the table law's own steady state there is the thesis law's.
        let s = fmu_bitrock_table::table::steady_state(&table, rop, speed).unwrap();
        assert!((s.wob - wob).abs() < 1e-6 * wob && (s.tob - tob).abs() < 1e-9 * tob);
    }
}
