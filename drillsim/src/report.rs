//! `report.html`: one page per run, readable offline — the case sheet (`drillsim check`'s), the
//! warnings, the indicators and risk levels as `drillsim run` prints them, every picture, and
//! links to the files behind them; for a sweep, the stability map and the table of cases.
//! Written through quick-xml (escaped text, balanced elements) as HTML any browser opens; no
//! script, no external style or font.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesText, Event};
use quick_xml::Writer;

type W = Writer<Cursor<Vec<u8>>>;
type Fail = std::io::Error;

const STYLE: &str = "body{font-family:sans-serif;max-width:1150px;margin:1em auto;padding:0 1em;color:#222}\
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}\
pre{background:#f6f6f6;padding:.6em;overflow-x:auto;font-size:.85em}\
.warning{background:#fff3cd;border-left:4px solid #e0a800;padding:.4em .8em;margin:.4em 0}\
img{max-width:100%;border:1px solid #ddd;margin:.4em 0}table{border-collapse:collapse;font-size:.85em}\
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}";

/// What a run's page holds.
pub struct Page<'a> {
    pub title: &'a str,
    pub description: &'a str,
    /// `drillsim check`'s text of the scenario (none for an SSP run)
    pub case_sheet: Option<&'a str>,
    pub warnings: Vec<String>,
    /// the printed indicators
    pub indicators: &'a str,
    /// the pictures, in the report's folder
    pub pictures: &'a [PathBuf],
    /// what was not drawn and why (a run that drilled nothing has no depth log)
    pub notes: Vec<String>,
    /// files beside the report to link: (file name, what it is)
    pub files: Vec<(String, &'a str)>,
    /// a table: header and rows (a sweep's cases)
    pub table: Option<(Vec<String>, Vec<Vec<String>>)>,
}

fn text(w: &mut W, tag: &str, body: &str) -> Result<(), Fail> {
    w.create_element(tag)
        .write_text_content(BytesText::new(body))?;
    Ok(())
}

fn page(p: &Page) -> Result<Vec<u8>, Fail> {
    let mut w = Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 1);
    w.write_event(Event::DocType(BytesText::from_escaped("html")))?;
    w.create_element("html")
        .with_attribute(("xmlns", "http://www.w3.org/1999/xhtml"))
        .with_attribute(("lang", "en"))
        .write_inner_content(|w| {
            w.create_element("head").write_inner_content(|w| {
                w.create_element("meta")
                    .with_attribute(("charset", "utf-8"))
                    .write_empty()?;
                text(w, "title", p.title)?;
                text(w, "style", STYLE)
            })?;
            w.create_element("body").write_inner_content(|w| {
                text(w, "h1", p.title)?;
                if !p.description.is_empty() {
                    text(w, "p", p.description)?;
                }
                if !p.warnings.is_empty() {
                    text(w, "h2", "Warnings")?;
                    for warning in &p.warnings {
                        w.create_element("div")
                            .with_attribute(("class", "warning"))
                            .write_text_content(BytesText::new(warning))?;
                    }
                }
                if !p.indicators.is_empty() {
                    text(w, "h2", "Indicators and risk levels")?;
                    text(w, "pre", p.indicators)?;
                }
                if let Some((header, rows)) = &p.table {
                    text(w, "h2", "Cases")?;
                    w.create_element("table").write_inner_content(|w| {
                        w.create_element("tr").write_inner_content(|w| {
                            header.iter().try_for_each(|h| text(w, "th", h))
                        })?;
                        for row in rows {
                            w.create_element("tr").write_inner_content(|w| {
                                row.iter().try_for_each(|c| text(w, "td", c))
                            })?;
                        }
                        Ok(())
                    })?;
                }
                if !p.pictures.is_empty() || !p.notes.is_empty() {
                    text(w, "h2", "Pictures")?;
                    for note in &p.notes {
                        text(w, "p", note)?;
                    }
                    for picture in p.pictures {
                        let name = file_name(picture);
                        w.create_element("figure").write_inner_content(|w| {
                            w.create_element("img")
                                .with_attribute(("src", name.as_str()))
                                .with_attribute(("alt", name.as_str()))
                                .write_empty()?;
                            text(w, "figcaption", &name)
                        })?;
                    }
                }
                if let Some(sheet) = p.case_sheet {
                    text(w, "h2", "The case (drillsim check)")?;
                    text(w, "pre", sheet)?;
                }
                if !p.files.is_empty() {
                    text(w, "h2", "Files")?;
                    w.create_element("ul").write_inner_content(|w| {
                        for (name, what) in &p.files {
                            w.create_element("li").write_inner_content(|w| {
                                w.create_element("a")
                                    .with_attribute(("href", name.as_str()))
                                    .write_text_content(BytesText::new(name))?;
                                w.write_event(Event::Text(BytesText::new(&format!(": {what}"))))?;
                                Ok(())
                            })?;
                        }
                        Ok(())
                    })?;
                }
                Ok(())
            })?;
            Ok(())
        })?;
    Ok(w.into_inner().into_inner())
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Writes `dir/report.html`; returns its path.
pub fn write(dir: &Path, p: &Page) -> Result<PathBuf, String> {
    let path = dir.join("report.html");
    let html = page(p).map_err(|e| format!("report.html: {e}"))?;
    std::fs::write(&path, html).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

/// The files of `dir` a report links when they are there: results (`results`, the run's
/// results file, and its copies in other unit systems), summaries, tables.
pub fn files_in(dir: &Path, results: &Path) -> Vec<(String, &'static str)> {
    let name = |path: &Path| path.file_name().map(|n| n.to_string_lossy().into_owned());
    let stem = results
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned());
    let extension = results
        .extension()
        .map(|e| e.to_string_lossy().into_owned());
    let copy = |system: &str| match (&stem, &extension) {
        (Some(s), Some(e)) => format!("{s}-{system}.{e}"),
        _ => String::new(),
    };
    let mut files = vec![(
        "summary.json".to_string(),
        "the indicators, risk levels and warnings (SI)",
    )];
    // Linked only when the run wrote it into `dir`.
    if results.parent() == Some(dir) {
        if let Some(n) = name(results) {
            files.push((n, "the recorded time series (SI)"));
            files.push((copy("metric"), "the same in metric units"));
            files.push((copy("field"), "the same in field units"));
        }
    }
    let others = [
        ("profiles.csv", "the along-string profiles"),
        (
            "depth_log.csv",
            "the drilling log: ROP, WOB, speeds, torques and stick-slip per depth bin",
        ),
        ("mwd.csv", "the BHA sensors' channels at the --mwd rate"),
        (
            "mwd_summary.csv",
            "the sensors' per-second peaks, RMS, speeds and shock counts",
        ),
        ("sweep.csv", "one row per case"),
        ("source.json", "what the run was made from"),
    ];
    files.extend(others.map(|(n, what)| (n.to_string(), what)));
    files
        .into_iter()
        .filter(|(name, _)| !name.is_empty() && dir.join(name).exists())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_escapes_what_it_shows_and_links_what_is_there() {
        let dir = std::env::temp_dir().join(format!("drillsim-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("summary.json"), "{}").unwrap();
        let pictures = vec![dir.join("time_series.png")];
        let page = Page {
            title: "case <1> & co",
            description: "",
            case_sheet: Some("bit at 4345.2 m"),
            warnings: vec!["WOB < set-point".into()],
            indicators: "stick-slip risk level 0 of 3",
            pictures: &pictures,
            notes: vec!["no depth log: the hole did not deepen".into()],
            files: files_in(&dir, &dir.join("results.csv")),
            table: Some((vec!["case".into()], vec![vec!["1".into()]])),
        };
        let path = write(&dir, &page).unwrap();
        let html = std::fs::read_to_string(&path).unwrap();
        assert!(
            html.contains("<title>case &lt;1&gt; &amp; co</title>"),
            "{html}"
        );
        assert!(html.contains("WOB &lt; set-point"));
        assert!(html.contains(r#"<img src="time_series.png""#));
        assert!(
            html.contains("<p>no depth log: the hole did not deepen</p>"),
            "{html}"
        );
        assert!(html.contains(r#"<a href="summary.json">"#));
        assert!(
            !html.contains("results.csv"),
            "only files that exist are linked"
        );
        // The run's results file by its name, and its copies in other unit systems.
        for name in ["r.parquet", "r-field.parquet", "results.csv"] {
            std::fs::write(dir.join(name), "").unwrap();
        }
        let linked: Vec<String> = files_in(&dir, &dir.join("r.parquet"))
            .into_iter()
            .map(|(name, _)| name)
            .collect();
        assert_eq!(linked, ["summary.json", "r.parquet", "r-field.parquet"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
