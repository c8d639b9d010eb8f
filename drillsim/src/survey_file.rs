//! A well's survey read from the file a directional company sends: a CSV table of measured
//! depth, inclination and azimuth, or a WITSML 1.4.1 / 2.0 `trajectory`. Units come from the
//! file (a column's `MD (ft)` or `MD [ft]`, a row of units under the names, WITSML's `uom`)
//! or from `[well] survey_md_unit`; angles are degrees unless the file says otherwise. The
//! stations' order and ranges are checked with the scenario's own survey (`scenario.rs`).

use std::path::Path;

use quick_xml::events::Event;
use serde::{Deserialize, Serialize};

/// One survey station as a survey sheet gives it (a `[[well.survey]]` entry, or a row of a
/// survey file): m and degrees.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurveyStation {
    /// Measured depth [m].
    #[serde(deserialize_with = "quantity::de::length")]
    pub md: f64,
    /// Inclination from vertical [deg].
    #[serde(deserialize_with = "quantity::de::degrees")]
    pub inclination: f64,
    /// Azimuth from north [deg].
    #[serde(deserialize_with = "quantity::de::degrees")]
    pub azimuth: f64,
}

/// The stations of the survey file `path`, in m and degrees. `md_unit` is the measured
/// depth's unit when the file does not say (`None`: m).
pub fn read(path: &Path, md_unit: Option<&str>) -> Result<Vec<SurveyStation>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read survey {}: {e}", path.display()))?;
    let xml = text.trim_start().starts_with('<');
    let stations = if xml {
        witsml(&text, md_unit)
    } else {
        csv_table(&text, md_unit)
    };
    stations.map_err(|e| format!("survey {}: {e}", path.display()))
}

/// The three columns a survey needs, by the names survey sheets give them.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Column {
    Md,
    Inclination,
    Azimuth,
}

impl Column {
    fn of(name: &str) -> Option<Column> {
        let name = name.trim().to_ascii_lowercase();
        let name = name.trim_end_matches('.');
        match name {
            "md" | "measured depth" | "depth" | "meas. depth" | "dmea" | "mdepth" => {
                Some(Column::Md)
            }
            "inc" | "incl" | "inclination" | "inc." | "incl." => Some(Column::Inclination),
            "azi" | "az" | "azimuth" | "azim" | "azm" | "azi." | "azimuth (true)"
            | "true azimuth" => Some(Column::Azimuth),
            _ => None,
        }
    }

    const ALL: [Column; 3] = [Column::Md, Column::Inclination, Column::Azimuth];

    fn si(&self) -> &'static str {
        match self {
            Column::Md => "m",
            Column::Inclination | Column::Azimuth => "deg",
        }
    }

    /// `text` of this column in `unit` (the file's; for MD the key's `md_unit` when the file
    /// gives none; none: m or degrees) as m or degrees.
    fn reading(
        self,
        text: &str,
        unit: Option<&str>,
        md_unit: Option<&str>,
    ) -> Result<f64, quantity::ParseError> {
        match unit.or(if self == Column::Md { md_unit } else { None }) {
            Some(u) => quantity::parse(&format!("{text} {u}"), self.si()),
            None => quantity::parse(text, self.si()),
        }
    }
}

/// The station of one value per column.
fn station([md, inclination, azimuth]: [f64; 3]) -> SurveyStation {
    SurveyStation {
        md,
        inclination,
        azimuth,
    }
}

/// `MD (ft)`, `MD [ft]`, `MD ft` as the name and the unit.
pub(crate) fn name_and_unit(header: &str) -> (&str, Option<&str>) {
    let header = header.trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if let (Some(a), true) = (header.find(open), header.ends_with(close)) {
            return (&header[..a], Some(header[a + 1..header.len() - 1].trim()));
        }
    }
    match header.rsplit_once(' ') {
        Some((name, unit)) if Column::of(name).is_some() && quantity::unit(unit).is_some() => {
            (name, Some(unit))
        }
        _ => (header, None),
    }
}

/// A CSV reader of a table as rig and directional software export it: comma, semicolon or tab
/// separated (by its first line), `#` comments, fields trimmed, rows of any length, the header
/// read as a row.
pub(crate) fn table_reader(text: &str) -> csv::Reader<&[u8]> {
    let first = text
        .lines()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .unwrap_or("");
    let delimiter = if first.contains(',') {
        b','
    } else if first.contains(';') {
        b';'
    } else {
        b'\t'
    };
    csv::ReaderBuilder::new()
        .has_headers(false)
        .delimiter(delimiter)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
}

fn csv_table(text: &str, md_unit: Option<&str>) -> Result<Vec<SurveyStation>, String> {
    let mut reader = table_reader(text);
    let mut records = reader.records();
    let header = records
        .next()
        .ok_or("no header (MD, Inc, Azi)")?
        .map_err(|e| e.to_string())?;
    // Per column (indexed by `Column as usize`): its field in a row, and its unit.
    let mut index: [Option<usize>; 3] = [None; 3];
    let mut units: [Option<String>; 3] = Default::default();
    for (i, field) in header.iter().enumerate() {
        let (name, unit) = name_and_unit(field);
        if let Some(c) = Column::of(name) {
            if index[c as usize].is_none() {
                index[c as usize] = Some(i);
                units[c as usize] = unit.map(str::to_string);
            }
        }
    }
    let mut fields = [0; 3];
    for c in Column::ALL {
        fields[c as usize] = index[c as usize].ok_or_else(|| {
            format!(
                "line 1: no {c:?} column among {:?} (name them MD, Inc, Azi; units as \"MD (ft)\")",
                header.iter().collect::<Vec<_>>()
            )
        })?;
    }
    let mut stations = Vec::new();
    let mut units_row_allowed = true;
    for record in records {
        let record = record.map_err(|e| e.to_string())?;
        let line = record.position().map_or(0, |p| p.line());
        let texts = fields.map(|i| record.get(i).unwrap_or(""));
        // A row of units under the names, as many exports write it: `ft, deg, deg`.
        if std::mem::take(&mut units_row_allowed) && texts[0].parse::<f64>().is_err() {
            let row = texts.map(|t| quantity::unit(t.trim_matches(['(', ')', '[', ']'])));
            if row.iter().all(Option::is_some) {
                units = row.map(|u| u.map(|u| u.name.to_string()));
                continue;
            }
        }
        let mut values = [0.0; 3];
        for c in Column::ALL {
            let k = c as usize;
            values[k] = c
                .reading(texts[k], units[k].as_deref(), md_unit)
                .map_err(|e| format!("line {line}: {c:?} {e}"))?;
        }
        stations.push(station(values));
    }
    Ok(stations)
}

/// The stations of a WITSML 1.4.1 (`trajectoryStation` with `md`, `incl`, `azi`) or 2.0
/// (`TrajectoryStation` with `Md`, `Incl`, `Azi`) trajectory, each value with its `uom`.
fn witsml(text: &str, md_unit: Option<&str>) -> Result<Vec<SurveyStation>, String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut stations = Vec::new();
    // The station being read: its three values as found.
    let mut current: Option<[Option<f64>; 3]> = None;
    // The station's field being read, and the unit its element gives.
    let mut field: Option<(Column, Option<String>)> = None;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("byte {}: {e}", reader.buffer_position()))?;
        match event {
            Event::Start(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).to_ascii_lowercase();
                if name == "trajectorystation" {
                    current = Some([None; 3]);
                } else if current.is_some() {
                    let column = match name.as_str() {
                        "md" => Some(Column::Md),
                        "incl" => Some(Column::Inclination),
                        "azi" => Some(Column::Azimuth),
                        _ => None,
                    };
                    let uom = e
                        .try_get_attribute("uom")
                        .ok()
                        .flatten()
                        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()));
                    match (column, &mut field) {
                        (Some(c), _) => field = Some((c, uom)),
                        // A measure inside the field's element (WITSML 2.1's MeasuredDepth).
                        (None, Some((_, unit))) if uom.is_some() => *unit = uom,
                        _ => {}
                    }
                }
            }
            Event::Text(t) => {
                if let (Some((column, unit)), Some(values)) = (&field, &mut current) {
                    let text = t.decode().map_err(|e| e.to_string())?;
                    let text = text.trim();
                    if !text.is_empty() {
                        let v = column
                            .reading(text, unit.as_deref(), md_unit)
                            .map_err(|e| {
                                format!("station {}: {column:?} {e}", stations.len() + 1)
                            })?;
                        values[*column as usize] = Some(v);
                    }
                }
            }
            Event::End(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).to_ascii_lowercase();
                if matches!(name.as_str(), "md" | "incl" | "azi") {
                    field = None;
                } else if name == "trajectorystation" {
                    let found = current.take().expect("started");
                    let n = stations.len() + 1;
                    let mut values = [0.0; 3];
                    for c in Column::ALL {
                        values[c as usize] =
                            found[c as usize].ok_or_else(|| format!("station {n}: no {c:?}"))?;
                    }
                    stations.push(station(values));
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if stations.is_empty() {
        return Err("no trajectoryStation (WITSML 1.4.1) or TrajectoryStation (2.0)".into());
    }
    Ok(stations)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stations(list: &[SurveyStation]) -> Vec<(f64, f64, f64)> {
        list.iter()
            .map(|s| (s.md, s.inclination, s.azimuth))
            .collect()
    }

    const CSV_FT: &str = "# Directional survey, well A-1, true north\n\
        MD (ft),Inc (deg),Azi (deg),TVD (ft)\n\
        \n\
        0,0,0,0\n\
        1640.42,0,0,1640.42\n\
        # build\n\
        2500,25.5,45.25,2467.1\n";

    const WITSML_141: &str = r#"<?xml version="1.0" encoding="utf-8"?>
<trajectorys xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
  <trajectory uidWell="W-1" uidWellbore="B-1" uid="T-1">
    <nameWell>A-1</nameWell>
    <trajectoryStation uid="1"><typeTrajStation>tie in point</typeTrajStation>
      <md uom="ft">0</md><tvd uom="ft">0</tvd><incl uom="dega">0</incl><azi uom="dega">0</azi></trajectoryStation>
    <trajectoryStation uid="2"><md uom="ft">1640.42</md><incl uom="dega">0</incl><azi uom="dega">0</azi></trajectoryStation>
    <trajectoryStation uid="3"><md uom="m">762</md><incl uom="dega">25.5</incl><azi uom="dega">45.25</azi></trajectoryStation>
  </trajectory>
</trajectorys>"#;

    const WITSML_20: &str = r#"<?xml version="1.0" encoding="utf-8"?>
<Trajectory xmlns="http://www.energistics.org/energyml/data/witsmlv2" xmlns:eml="http://www.energistics.org/energyml/data/commonv2" uuid="0c1a" schemaVersion="2.0">
  <eml:Citation><eml:Title>A-1</eml:Title></eml:Citation>
  <TrajectoryStation uid="1"><Md uom="ft" datum="KB">0</Md><TypeTrajStation>tie in point</TypeTrajStation><Incl uom="dega">0</Incl><Azi uom="dega">0</Azi></TrajectoryStation>
  <TrajectoryStation uid="2"><Md uom="ft" datum="KB">1640.42</Md><Incl uom="dega">0</Incl><Azi uom="dega">0</Azi></TrajectoryStation>
  <TrajectoryStation uid="3"><Md uom="ft" datum="KB">2500</Md><Incl uom="rad">0.445058959258554</Incl><Azi uom="dega">45.25</Azi></TrajectoryStation>
</Trajectory>"#;

    #[test]
    fn a_csv_and_witsml_trajectories_of_one_well_read_to_the_same_stations() {
        let csv = csv_table(CSV_FT, None).unwrap();
        let w141 = witsml(WITSML_141, None).unwrap();
        let w20 = witsml(WITSML_20, None).unwrap();
        let want = [
            (0.0, 0.0, 0.0),
            (500.000016, 0.0, 0.0),
            (762.0, 25.5, 45.25),
        ];
        for (name, got) in [("csv", &csv), ("witsml 1.4.1", &w141), ("witsml 2.0", &w20)] {
            let got = stations(got);
            assert_eq!(got.len(), 3, "{name}");
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g.0 - w.0).abs() < 1e-9
                        && (g.1 - w.1).abs() < 1e-9
                        && (g.2 - w.2).abs() < 1e-9,
                    "{name}: {got:?}"
                );
            }
        }
    }

    #[test]
    fn units_come_from_a_units_row_or_the_key_and_bad_rows_are_named() {
        let row = csv_table("MD;Incl;Azim\nft;deg;deg\n0;0;0\n100;1;2\n", None).unwrap();
        assert_eq!(stations(&row)[1], (30.48, 1.0, 2.0));
        let keyed = csv_table("MD\tInc\tAzi\n0\t0\t0\n100\t1\t2\n", Some("ft")).unwrap();
        assert_eq!(stations(&keyed), stations(&row));
        let metres = csv_table("md,inc,azi\n0,0,0\n100,1,2\n", None).unwrap();
        assert_eq!(stations(&metres)[1], (100.0, 1.0, 2.0));
        let e = csv_table("MD (ft),Inc,Azi\n0,0,0\n100,x,2\n", None).unwrap_err();
        assert!(
            e.starts_with("line 3: Inclination \"x\" is no quantity"),
            "{e}"
        );
        let e = csv_table("MD (klbf),Inc,Azi\n0,0,0\n", None).unwrap_err();
        assert!(
            e.contains("is a force (klbf), but a length (m) is expected"),
            "{e}"
        );
        let e = csv_table("Depth,Dip\n0,0\n", None).unwrap_err();
        assert!(e.starts_with("line 1: no Inclination column"), "{e}");
        let e = witsml(
            "<trajectory><trajectoryStation><md uom=\"m\">5</md></trajectoryStation></trajectory>",
            None,
        )
        .unwrap_err();
        assert_eq!(e, "station 1: no Inclination");
    }
}
