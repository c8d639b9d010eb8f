//! A bit-performance table read from CSV ([`BitPerformance::from_csv`]).
//!
//! ```text
//! # any comment; blank lines are skipped too
//! wob [kN], speed [rpm], rop [m/h], tob [kN.m]
//! 50, 60, 5.407, 0.8739
//! 100, 60, 11.50, 2.249
//! …
//! ```
//!
//! The first line that is neither blank nor a comment (`#` first) is the header: the four
//! columns `wob`, `speed`, `rop`, `tob` in any order (names in any case), each with its unit in
//! brackets. Then one row per (WOB, speed) point, in any order; every WOB value × every speed
//! value must be there exactly once. Units, converted exactly to SI on reading (international
//! foot 0.3048 m, avoirdupois pound 0.45359237 kg, standard gravity 9.80665 m/s², so
//! 1 lbf = 4.4482216152605 N exactly):
//!
//! | column | units |
//! |---|---|
//! | wob | N, kN (1e3 N), lbf (4.4482216152605 N), klbf (4448.2216152605 N) |
//! | speed | rad/s, rpm (2π/60 rad/s) |
//! | rop | m/s, m/h (1/3600 m/s), ft/h (0.3048/3600 m/s) |
//! | tob | N.m, kN.m (1e3 N·m), ft.lbf (1.3558179483314004 N·m), kft.lbf (1355.8179483314004 N·m) |
//!
//! Every error names the line and what is wrong with it.

use crate::performance::BitPerformance;

/// The four columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Wob,
    Speed,
    Rop,
    Tob,
}

const QUANTITIES: [(Quantity, &str); 4] = [
    (Quantity::Wob, "wob"),
    (Quantity::Speed, "speed"),
    (Quantity::Rop, "rop"),
    (Quantity::Tob, "tob"),
];

/// A unit: SI value = value · `times` / `over` (two factors, so that 1 rpm is exactly
/// 2π/60 rad/s and 1 ft/h exactly 0.3048/3600 m/s in floating point).
#[derive(Debug, Clone, Copy)]
struct Unit {
    name: &'static str,
    times: f64,
    over: f64,
}

const fn unit(name: &'static str, times: f64, over: f64) -> Unit {
    Unit { name, times, over }
}

const TAU: f64 = 2.0 * std::f64::consts::PI;

/// The units each column accepts.
fn units(q: Quantity) -> &'static [Unit] {
    const WOB: [Unit; 4] = [
        unit("N", 1.0, 1.0),
        unit("kN", 1e3, 1.0),
        unit("lbf", 4.4482216152605, 1.0),
        unit("klbf", 4448.2216152605, 1.0),
    ];
    const SPEED: [Unit; 2] = [unit("rad/s", 1.0, 1.0), unit("rpm", TAU, 60.0)];
    const ROP: [Unit; 3] = [
        unit("m/s", 1.0, 1.0),
        unit("m/h", 1.0, 3600.0),
        unit("ft/h", 0.3048, 3600.0),
    ];
    const TOB: [Unit; 4] = [
        unit("N.m", 1.0, 1.0),
        unit("kN.m", 1e3, 1.0),
        unit("ft.lbf", 1.3558179483314004, 1.0),
        unit("kft.lbf", 1355.8179483314004, 1.0),
    ];
    match q {
        Quantity::Wob => &WOB,
        Quantity::Speed => &SPEED,
        Quantity::Rop => &ROP,
        Quantity::Tob => &TOB,
    }
}

fn name(q: Quantity) -> &'static str {
    QUANTITIES
        .iter()
        .find(|(x, _)| *x == q)
        .map_or("", |(_, n)| n)
}

const EXAMPLE: &str = "wob [kN], speed [rpm], rop [m/h], tob [kN.m]";

/// The header: the four columns in file order, and the unit of each quantity (indexed by it).
struct Header {
    order: [(Quantity, Unit); 4],
    unit: [Unit; 4],
}

fn header(line: usize, text: &str) -> Result<Header, String> {
    let fields: Vec<&str> = text.split(',').map(str::trim).collect();
    let mut columns: Vec<(Quantity, Unit)> = Vec::new();
    for (k, field) in fields.iter().enumerate() {
        let column = k + 1;
        let (label, unit) = match (field.find('['), field.strip_suffix(']')) {
            (Some(open), Some(inner)) => (field[..open].trim(), inner[open + 1..].trim()),
            _ => {
                return Err(format!(
                    "line {line}: header column {column} `{field}` has no unit in brackets (the header is e.g. `{EXAMPLE}`)"
                ))
            }
        };
        let Some(&(q, _)) = QUANTITIES
            .iter()
            .find(|(_, n)| n.eq_ignore_ascii_case(label))
        else {
            return Err(format!(
                "line {line}: header column {column} `{label}` is not one of wob, speed, rop, tob (the header is e.g. `{EXAMPLE}`)"
            ));
        };
        if let Some(before) = columns.iter().position(|(c, _)| *c == q) {
            return Err(format!(
                "line {line}: header columns {} and {column} are both `{}`",
                before + 1,
                name(q)
            ));
        }
        let accepted = units(q);
        let Some(&u) = accepted.iter().find(|u| u.name == unit) else {
            let list: Vec<&str> = accepted.iter().map(|u| u.name).collect();
            return Err(format!(
                "line {line}: `{unit}` is not a unit of {} (accepted: {})",
                name(q),
                list.join(", ")
            ));
        };
        columns.push((q, u));
    }
    for (q, n) in QUANTITIES {
        if !columns.iter().any(|(c, _)| *c == q) {
            return Err(format!(
                "line {line}: the header has no `{n}` column (it names wob, speed, rop and tob, each with its unit in brackets, e.g. `{EXAMPLE}`)"
            ));
        }
    }
    let mut unit = [units(Quantity::Wob)[0]; 4];
    for (q, u) in &columns {
        unit[*q as usize] = *u;
    }
    Ok(Header {
        order: [columns[0], columns[1], columns[2], columns[3]],
        unit,
    })
}

/// One data row: the four values as written (file units) in the order wob, speed, rop, tob,
/// the WOB and speed as they were spelled, and the line.
struct Row<'a> {
    values: [f64; 4],
    wob_text: &'a str,
    speed_text: &'a str,
    line: usize,
}

/// An axis value in file units, how it was first spelled and on which line.
struct AxisValue<'a> {
    value: f64,
    text: &'a str,
    line: usize,
}

/// The distinct values of one axis, increasing.
fn axis<'a>(rows: &[Row<'a>], k: usize, text: impl Fn(&Row<'a>) -> &'a str) -> Vec<AxisValue<'a>> {
    let mut axis: Vec<AxisValue> = Vec::new();
    for row in rows {
        if !axis.iter().any(|a| a.value == row.values[k]) {
            axis.push(AxisValue {
                value: row.values[k],
                text: text(row),
                line: row.line,
            });
        }
    }
    axis.sort_by(|a, b| a.value.total_cmp(&b.value));
    axis
}

impl BitPerformance {
    /// Read a table from CSV text (the format is in [`crate::csv`]); SI inside. The error
    /// names the line and what is wrong there, or the missing (WOB, speed) pair and the lines
    /// its WOB and its speed appear on.
    pub fn from_csv(text: &str) -> Result<BitPerformance, String> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header_text)) = lines.next() else {
            return Err(format!(
                "the CSV has no header line, only blank lines and comments (the header is e.g. `{EXAMPLE}`)"
            ));
        };
        let Header {
            order: columns,
            unit,
        } = header(header_line, header_text)?;
        let order: Vec<&str> = columns.iter().map(|(q, _)| name(*q)).collect();
        let mut rows: Vec<Row> = Vec::new();
        for (line, text) in lines {
            let fields: Vec<&str> = text.split(',').map(str::trim).collect();
            if fields.len() != 4 {
                return Err(format!(
                    "line {line}: {} values, 4 expected ({}, as the header on line {header_line} orders them)",
                    fields.len(),
                    order.join(", ")
                ));
            }
            let mut values = [0.0; 4];
            let (mut wob_text, mut speed_text) = ("", "");
            for (field, (q, u)) in fields.iter().zip(columns) {
                let n = name(q);
                let v: f64 = field.parse().map_err(|_| {
                    format!("line {line}: `{field}` in the {n} column is not a number")
                })?;
                if !v.is_finite() {
                    return Err(format!("line {line}: {n} = {field} is not a finite number"));
                }
                if v < 0.0 {
                    return Err(format!(
                        "line {line}: {n} = {field} {} is negative (WOB, speed, ROP and TOB are >= 0: the table is read at |bit speed|)",
                        u.name
                    ));
                }
                let k = q as usize;
                values[k] = v;
                match q {
                    Quantity::Wob => wob_text = field,
                    Quantity::Speed => speed_text = field,
                    _ => {}
                }
            }
            rows.push(Row {
                values,
                wob_text,
                speed_text,
                line,
            });
        }
        let Some(last) = rows.last().map(|r| r.line) else {
            return Err(format!(
                "line {header_line}: the header is followed by no data rows"
            ));
        };
        let [wu, su, ru, tu] = unit;
        let wobs = axis(&rows, Quantity::Wob as usize, |r| r.wob_text);
        let speeds = axis(&rows, Quantity::Speed as usize, |r| r.speed_text);
        for (what, axis) in [("WOB value", &wobs), ("speed", &speeds)] {
            if axis.len() < 2 {
                return Err(format!(
                    "lines {}–{last}: only one {what} ({}, line {}): a table needs at least 2 WOB values x 2 speeds",
                    header_line + 1,
                    axis[0].text,
                    axis[0].line
                ));
            }
        }
        // grid[i][j]: the row at wobs[i], speeds[j].
        let mut grid: Vec<Vec<Option<&Row>>> = vec![vec![None; speeds.len()]; wobs.len()];
        for row in &rows {
            let i = wobs.partition_point(|a| a.value < row.values[0]);
            let j = speeds.partition_point(|a| a.value < row.values[1]);
            if let Some(first) = grid[i][j] {
                return Err(format!(
                    "line {}: wob = {} {}, speed = {} {} is given again (first on line {})",
                    row.line, row.wob_text, wu.name, row.speed_text, su.name, first.line
                ));
            }
            grid[i][j] = Some(row);
        }
        for (i, w) in wobs.iter().enumerate() {
            for (j, s) in speeds.iter().enumerate() {
                if grid[i][j].is_none() {
                    return Err(format!(
                        "no row for wob = {} {}, speed = {} {} (wob = {} first on line {}, speed = {} first on line {}): every WOB value x speed pair must be given once ({} x {} rows)",
                        w.text, wu.name, s.text, su.name, w.text, w.line, s.text, s.line,
                        wobs.len(), speeds.len()
                    ));
                }
            }
        }
        let si = |v: f64, u: Unit| v * u.times / u.over;
        let matrix = |k: usize, u: Unit| -> Vec<Vec<f64>> {
            grid.iter()
                .map(|r| {
                    r.iter()
                        .map(|c| c.map_or(f64::NAN, |row| si(row.values[k], u)))
                        .collect()
                })
                .collect()
        };
        let table = BitPerformance {
            wob: wobs.iter().map(|a| si(a.value, wu)).collect(),
            speed: speeds.iter().map(|a| si(a.value, su)).collect(),
            rop: matrix(Quantity::Rop as usize, ru),
            tob: matrix(Quantity::Tob as usize, tu),
        };
        table.validate()?;
        Ok(table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const SI: &str = "\
# a 2 x 2 table in SI
wob [N], speed [rad/s], rop [m/s], tob [N.m]
1000, 1, 0.001, 10
1000, 2, 0.002, 20

2000, 1, 0.003, 30
2000, 2, 0.004, 40
";

    #[test]
    fn a_table_in_si_is_read_as_written() {
        let t = BitPerformance::from_csv(SI).unwrap();
        assert_eq!(t.wob, [1000.0, 2000.0]);
        assert_eq!(t.speed, [1.0, 2.0]);
        assert_eq!(t.rop, [[0.001, 0.002], [0.003, 0.004]]);
        assert_eq!(t.tob, [[10.0, 20.0], [30.0, 40.0]]);
    }

    #[test]
    fn field_units_are_converted_exactly_to_si() {
        // Columns in another order, rows in any order, names in any case, CRLF line ends.
        let text = "TOB [kft.lbf],rop [ft/h], Speed [rpm], WOB [klbf]\r\n\
                    1, 1, 60, 1\r\n\
                    2, 3, 120, 2\r\n\
                    1, 2, 120, 1\r\n\
                    # a comment between rows\r\n\
                    2, 4, 60, 2\r\n";
        let t = BitPerformance::from_csv(text).unwrap();
        assert_eq!(t.wob, [4448.2216152605, 2.0 * 4448.2216152605]);
        assert!(
            (t.speed[0] - 2.0 * PI).abs() < 4e-15,
            "60 rpm = 2π rad/s: {}",
            t.speed[0]
        );
        assert!((t.speed[1] - 4.0 * PI).abs() < 1e-14);
        // row wob 1 klbf: (60 rpm: rop 1 ft/h, tob 1 kft.lbf), (120 rpm: 2 ft/h, 1 kft.lbf)
        assert_eq!(t.rop[0][0], 0.3048 / 3600.0);
        assert_eq!(t.rop[0][1], 2.0 * 0.3048 / 3600.0);
        assert_eq!(t.rop[1], [4.0 * 0.3048 / 3600.0, 3.0 * 0.3048 / 3600.0]);
        assert!((t.tob[0][0] - 1355.8179483314).abs() < 1e-9);
        assert_eq!(t.tob[1][1], 2.0 * 1355.8179483314004);
        let one = |header: &str, k: usize| {
            let text = format!("{header}\n1,1,1,1\n1,2,1,1\n2,1,1,1\n2,2,1,1\n");
            let t = BitPerformance::from_csv(&text).unwrap();
            [t.wob[0], t.speed[0], t.rop[0][0], t.tob[0][0]][k]
        };
        let rpm = "speed [rpm], rop [m/s], tob [N.m]";
        assert_eq!(one(&format!("wob [lbf], {rpm}"), 0), 4.4482216152605);
        assert_eq!(one(&format!("wob [kN], {rpm}"), 0), 1e3);
        assert_eq!(
            one("wob [N], speed [rpm], rop [m/s], tob [N.m]", 1),
            2.0 * PI / 60.0
        );
        assert_eq!(
            one("wob [N], speed [rad/s], rop [m/h], tob [N.m]", 2),
            1.0 / 3600.0
        );
        assert_eq!(one("wob [N], speed [rad/s], rop [m/s], tob [kN.m]", 3), 1e3);
        let ft_lbf = one("wob [N], speed [rad/s], rop [m/s], tob [ft.lbf]", 3);
        assert!(
            (ft_lbf - 0.3048 * 4.4482216152605).abs() < 1e-15,
            "{ft_lbf}"
        );
    }

    /// The error for `text`, which must name every one of `expect`.
    fn refused(text: &str, expect: &[&str]) {
        let e = BitPerformance::from_csv(text).unwrap_err();
        for x in expect {
            assert!(e.contains(x), "{e}\n  should name: {x}");
        }
    }

    #[test]
    fn a_missing_pair_is_named_with_the_lines_of_its_wob_and_speed() {
        let text = SI.replace("2000, 1, 0.003, 30\n", "");
        refused(
            &text,
            &[
                "no row for wob = 2000 N, speed = 1 rad/s",
                "wob = 2000 first on line 6",
                "speed = 1 first on line 3",
            ],
        );
    }

    #[test]
    fn a_duplicate_pair_is_named_with_both_lines() {
        let text = format!("{SI}2000.0, 1, 0.005, 50\n");
        refused(
            &text,
            &["line 8: wob = 2000.0 N, speed = 1 rad/s is given again (first on line 6)"],
        );
    }

    #[test]
    fn a_bad_unit_is_named_with_its_line_and_the_accepted_units() {
        refused(
            &SI.replace("rop [m/s]", "rop [km/h]"),
            &["line 2: `km/h` is not a unit of rop (accepted: m/s, m/h, ft/h)"],
        );
        refused(
            &SI.replace("speed [rad/s]", "speed"),
            &["line 2: header column 2 `speed` has no unit in brackets"],
        );
    }

    #[test]
    fn a_value_that_is_not_a_number_is_named_with_its_line_and_column() {
        refused(
            &SI.replace("2000, 2, 0.004, 40", "2000, 2, fast, 40"),
            &["line 7: `fast` in the rop column is not a number"],
        );
        refused(
            &SI.replace("1000, 2, 0.002, 20", "1000, 2, 0.002"),
            &["line 4: 3 values, 4 expected (wob, speed, rop, tob"],
        );
        refused(
            &SI.replace("1000, 2, 0.002, 20", "1000, 2, 0.002, -20"),
            &["line 4: tob = -20 N.m is negative"],
        );
        refused(
            &SI.replace("1000, 2, 0.002, 20", "1000, 2, inf, 20"),
            &["line 4: rop = inf is not a finite number"],
        );
    }

    #[test]
    fn a_missing_or_unknown_or_repeated_column_is_named_with_the_header_line() {
        refused(
            &SI.replace(", tob [N.m]", ""),
            &["line 2: the header has no `tob` column"],
        );
        refused(
            &SI.replace("tob [N.m]", "torque [N.m]"),
            &["line 2: header column 4 `torque` is not one of wob, speed, rop, tob"],
        );
        refused(
            &SI.replace("tob [N.m]", "wob [kN]"),
            &["line 2: header columns 1 and 4 are both `wob`"],
        );
        refused("# nothing\n\n", &["no header line"]);
        refused(
            "wob [N], speed [rad/s], rop [m/s], tob [N.m]\n# no rows\n",
            &["line 1: the header is followed by no data rows"],
        );
    }

    #[test]
    fn the_readme_example_reads() {
        let readme = include_str!("../README.md");
        let start = readme.find("```text\n# Comments").expect("the example") + 8;
        let end = start + readme[start..].find("```").unwrap();
        let t = BitPerformance::from_csv(&readme[start..end]).unwrap();
        assert_eq!(t.wob, [0.0, 100e3]);
        assert!((t.speed[1] - 2.0 * PI).abs() < 4e-15);
        assert_eq!(t.rop[1][1], 11.50 / 3600.0);
        assert_eq!(t.tob[1][1], 2249.0);
    }

    #[test]
    fn a_single_wob_or_speed_is_refused_naming_its_lines() {
        let text = "wob [N], speed [rad/s], rop [m/s], tob [N.m]\n1000, 1, 0.001, 10\n1000, 2, 0.002, 20\n";
        refused(text, &["lines 2–3: only one WOB value (1000, line 2)"]);
    }
}
