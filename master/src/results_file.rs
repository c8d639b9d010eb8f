//! The results file, written a record at a time and read back the same way, in either of two
//! formats chosen by the file name: `.csv`, text with every value in the shortest decimals that
//! read back exactly, or `.parquet`, Apache Parquet, columnar and compressed (the default run's
//! 40 s: 84.8 MB of CSV, 9.5 MB of Parquet). Both name each column `name [unit]`
//! ([`headers`]), so pandas and polars see the same columns. A Parquet file is written in row
//! groups of [`ROW_GROUP_BYTES`] at most, each to the disk as soon as it is full: the writer
//! holds one group, and of the groups written only their descriptions for the file's footer
//! (≈ 90 KB a group of the default scenario's 116 columns).

use std::fs::File;
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{Compression, Encoding, Repetition, Type as Physical, ZstdLevel};
use parquet::column::reader::ColumnReader;
use parquet::column::writer::ColumnWriter;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::error::Error;

/// A results file's format, from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Parquet,
}

impl Format {
    /// The format `path`'s extension names (`.csv`, `.parquet`, in any case); another is
    /// refused naming the ones accepted.
    pub fn of(path: &Path) -> Result<Format, Error> {
        let extension = path.extension().and_then(|e| e.to_str());
        match extension.map(str::to_ascii_lowercase).as_deref() {
            Some("csv") => Ok(Format::Csv),
            Some("parquet") => Ok(Format::Parquet),
            _ => Err(Error::results(
                path,
                format!(
                    "{}: a results file is a .csv (text) or a .parquet (Apache Parquet) file, \
                     not {}",
                    path.display(),
                    extension.map_or("a name without an extension".into(), |e| format!(".{e}"))
                ),
            )),
        }
    }
}

/// Each column's header: `name [unit]`, the unit as the FMU declares it (`[1]` a pure number;
/// a compound unit the FMU leaves unnamed, `""`, gives the name alone).
pub fn headers(columns: &[String], units: &[String]) -> Vec<String> {
    columns
        .iter()
        .zip(units)
        .map(|(c, u)| match u.as_str() {
            "" => c.clone(),
            u => format!("{c} [{u}]"),
        })
        .collect()
}

/// The CSV header line: [`headers`] joined by commas.
pub fn csv_header(columns: &[String], units: &[String]) -> String {
    headers(columns, units).join(",")
}

/// A column's header (`name [unit]`) as its name and unit.
pub fn csv_column(header: &str) -> (&str, Option<&str>) {
    let header = header.trim();
    match header.strip_suffix(']').and_then(|h| h.rsplit_once(" [")) {
        Some((name, unit)) => (name, Some(unit)),
        None => (header, None),
    }
}

/// One CSV line: each value in the shortest form that reads back exactly (NaN, inf as Rust
/// writes them). Through zmij, several times faster than `{:e}` (measured on drillsim's
/// default scenario: README "Benchmarks"; master/README.md).
pub fn write_row(w: &mut impl Write, row: &[f64]) -> std::io::Result<()> {
    let mut text = zmij::Buffer::new();
    for (k, x) in row.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        w.write_all(text.format(*x).as_bytes())?;
    }
    w.write_all(b"\n")
}

/// How a column is kept in a Parquet file (a CSV keeps every value exactly), by its unit.
///
/// Single precision (7 digits) keeps what is read relative to its own size: forces, torques,
/// speeds, accelerations, lateral offsets (a 4 cm offset to 4 nm). Two kinds of column it would
/// not keep: time stamps, and positions along the hole and rotation angles, which grow without
/// bound. In f32 the hole depth of 4345 m resolves 0.49 mm where an ROP of 21 m/h moves the bit
/// 5.8 µm between 1 ms records, and a bit angle after an hour at 19 rad/s resolves 8e-3 rad, 40 %
/// of a record's turn. Time [s] is kept exactly (f64); metres and radians as f64 rounded to
/// 2^-30 of the unit (0.93 nm, 0.93 nrad) whatever their size, a fixed resolution like a
/// fixed-point number's: an ROP of 1 m/h from two records 1 ms apart to 0.3 %. The rounding
/// zeroes the low mantissa bits that exact f64 would fill with noise, which compresses to
/// nothing: the default 40 s run's file is 9.54 MB, 13.42 MB with its 32 columns in metres
/// and radians exact, 8.64 MB with them in f32.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// f64, exact.
    Double,
    /// f64 rounded to a multiple of [`GRID`] of the unit.
    Grid,
    /// f32.
    Single,
}

/// The grid of [`Precision::Grid`]: 2^-30 of the unit.
pub const GRID: f64 = 1.0 / (1u64 << 30) as f64;

impl Precision {
    /// The precision a column in `unit` is kept at (the unit as the FMU declares it: SI).
    pub fn of_unit(unit: &str) -> Precision {
        match unit {
            "s" => Precision::Double,
            "m" | "rad" => Precision::Grid,
            _ => Precision::Single,
        }
    }

    /// `x` as this precision keeps it, in f64. Rounding to [`GRID`] is exact arithmetic in
    /// f64 (powers of two); a value beyond 2^23 of the unit is on the grid already.
    pub fn kept(self, x: f64) -> f64 {
        match self {
            Precision::Double => x,
            // (2^23 on a grid of 2^-30: 2^53, where f64's integers end)
            Precision::Grid if x.abs() < (1u64 << 23) as f64 => (x / GRID).round() * GRID,
            Precision::Grid => x,
            Precision::Single => f64::from(x as f32),
        }
    }
}

/// The most a Parquet writer holds of a row group before writing it out [bytes]: 13 617 rows
/// of the default scenario's 116 columns, 13.6 s at the default 1 ms record. Four times as
/// much makes the default 40 s run 0.4 % smaller (9.50 against 9.54 MB) for four times the
/// memory.
pub const ROW_GROUP_BYTES: usize = 8 << 20;

/// zstd's level for Parquet pages. On the default 40 s run: 1 → 9.97 MB, 3 → 9.82 MB, 6 →
/// 9.54 MB, 9 → 9.56 MB, 12 → 9.22 MB; the run's CPU time the same from 1 to 9 (2.1 s, ±0.1),
/// 0.25 s more at 12 (`/usr/bin/time`, the machine's load not recorded: not a firm figure).
const ZSTD_LEVEL: i32 = 6;

/// A results file being written: [`Writer::create`], a [`Writer::write`] per record, then
/// [`Writer::finish`] (a Parquet file without its footer, written at the finish, is not
/// readable; a CSV file is, to its last whole line).
pub struct Writer {
    path: PathBuf,
    sink: Sink,
}

enum Sink {
    Csv(BufWriter<File>),
    Parquet(Box<ParquetSink>),
}

impl Writer {
    /// Creates `path` in the format its name says, with these columns (`name [unit]`, as
    /// [`headers`]) kept at these precisions (Parquet; see [`Precision`]).
    pub fn create(path: &Path, headers: &[String], precision: &[Precision]) -> Result<Self, Error> {
        Writer::grouped(path, headers, precision, ROW_GROUP_BYTES)
    }

    /// [`Writer::create`] with row groups of at most `group_bytes`.
    fn grouped(
        path: &Path,
        headers: &[String],
        precision: &[Precision],
        group_bytes: usize,
    ) -> Result<Self, Error> {
        let format = Format::of(path)?;
        if headers.len() != precision.len() {
            return Err(Error::results(
                path,
                format!(
                    "{}: {} columns, {} precisions",
                    path.display(),
                    headers.len(),
                    precision.len()
                ),
            ));
        }
        let failed = |e: &dyn std::fmt::Display| {
            Error::results(path, format!("cannot create {}: {e}", path.display()))
        };
        let file = File::create(path).map_err(|e| failed(&e))?;
        let sink = match format {
            Format::Csv => {
                let mut w = BufWriter::new(file);
                writeln!(w, "{}", headers.join(",")).map_err(|e| failed(&e))?;
                Sink::Csv(w)
            }
            Format::Parquet => Sink::Parquet(Box::new(
                ParquetSink::new(file, headers, precision, group_bytes).map_err(|e| failed(&e))?,
            )),
        };
        Ok(Writer {
            path: path.to_path_buf(),
            sink,
        })
    }

    /// [`Writer::create`] with the headers and precisions of columns in these units.
    pub fn for_columns(path: &Path, columns: &[String], units: &[String]) -> Result<Self, Error> {
        let precision: Vec<Precision> = units.iter().map(|u| Precision::of_unit(u)).collect();
        Writer::create(path, &headers(columns, units), &precision)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds one record (a value per column).
    pub fn write(&mut self, row: &[f64]) -> Result<(), Error> {
        let path = &self.path;
        let failed = |e: &dyn std::fmt::Display| {
            Error::results(path, format!("cannot write {}: {e}", path.display()))
        };
        match &mut self.sink {
            Sink::Csv(w) => write_row(w, row).map_err(|e| failed(&e)),
            Sink::Parquet(p) => p.write(row).map_err(|e| failed(&e)),
        }
    }

    /// Writes what is held and closes the file (a Parquet file's last row group and footer).
    pub fn finish(self) -> Result<(), Error> {
        let path = &self.path;
        let failed = |e: &dyn std::fmt::Display| {
            Error::results(path, format!("cannot write {}: {e}", path.display()))
        };
        match self.sink {
            Sink::Csv(mut w) => w.flush().map_err(|e| failed(&e)),
            Sink::Parquet(p) => p.finish().map_err(|e| failed(&e)),
        }
    }
}

/// A column of the row group being filled.
enum Held {
    Double(Vec<f64>),
    Single(Vec<f32>),
}

struct ParquetSink {
    file: SerializedFileWriter<File>,
    precision: Vec<Precision>,
    held: Vec<Held>,
    /// Rows held, and the most a row group takes.
    rows: usize,
    group_rows: usize,
}

impl ParquetSink {
    fn new(
        file: File,
        headers: &[String],
        precision: &[Precision],
        group_bytes: usize,
    ) -> parquet::errors::Result<Self> {
        let fields = headers
            .iter()
            .zip(precision)
            .map(|(h, p)| {
                let physical = match p {
                    Precision::Single => Physical::FLOAT,
                    Precision::Double | Precision::Grid => Physical::DOUBLE,
                };
                Type::primitive_type_builder(h, physical)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .map(Arc::new)
            })
            .collect::<parquet::errors::Result<Vec<_>>>()?;
        let schema = Type::group_type_builder("results")
            .with_fields(fields)
            .build()?;
        // BYTE_STREAM_SPLIT lays each value's bytes out as planes (all first bytes, all second
        // bytes, ...), where the slowly changing sign, exponent and leading mantissa bytes
        // compress; a dictionary would not fit measured values.
        let properties = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?))
            .set_dictionary_enabled(false)
            .set_encoding(Encoding::BYTE_STREAM_SPLIT)
            .build();
        let row_bytes: usize = precision
            .iter()
            .map(|p| match p {
                Precision::Single => 4,
                Precision::Double | Precision::Grid => 8,
            })
            .sum();
        let group_rows = (group_bytes / row_bytes.max(1)).max(1);
        let held = precision
            .iter()
            .map(|p| match p {
                Precision::Single => Held::Single(Vec::with_capacity(group_rows)),
                Precision::Double | Precision::Grid => Held::Double(Vec::with_capacity(group_rows)),
            })
            .collect();
        Ok(ParquetSink {
            // (the writer buffers its output itself)
            file: SerializedFileWriter::new(file, Arc::new(schema), Arc::new(properties))?,
            precision: precision.to_vec(),
            held,
            rows: 0,
            group_rows,
        })
    }

    fn write(&mut self, row: &[f64]) -> parquet::errors::Result<()> {
        if row.len() != self.held.len() {
            return Err(parquet::errors::ParquetError::General(format!(
                "a record of {} values for {} columns",
                row.len(),
                self.held.len()
            )));
        }
        for ((held, p), &x) in self.held.iter_mut().zip(&self.precision).zip(row) {
            match held {
                Held::Double(v) => v.push(p.kept(x)),
                Held::Single(v) => v.push(x as f32),
            }
        }
        self.rows += 1;
        if self.rows == self.group_rows {
            self.flush_group()?;
        }
        Ok(())
    }

    /// Writes the rows held as one row group, to the disk.
    fn flush_group(&mut self) -> parquet::errors::Result<()> {
        let mut group = self.file.next_row_group()?;
        for held in &mut self.held {
            let Some(mut column) = group.next_column()? else {
                break;
            };
            match (column.untyped(), &mut *held) {
                (ColumnWriter::DoubleColumnWriter(w), Held::Double(v)) => {
                    w.write_batch(v, None, None)?;
                    v.clear();
                }
                (ColumnWriter::FloatColumnWriter(w), Held::Single(v)) => {
                    w.write_batch(v, None, None)?;
                    v.clear();
                }
                _ => {
                    return Err(parquet::errors::ParquetError::General(
                        "a column's type differs from the schema's".into(),
                    ))
                }
            }
            column.close()?;
        }
        group.close()?;
        self.rows = 0;
        self.file.flush()?;
        Ok(())
    }

    fn finish(mut self) -> parquet::errors::Result<()> {
        if self.rows > 0 {
            self.flush_group()?;
        }
        self.file.close().map(|_| ())
    }
}

/// A results file opened for reading, in either format (by its name): its columns' headers
/// and then its records, each with the columns asked for, in the order asked for.
pub struct Reader {
    path: PathBuf,
    headers: Vec<String>,
    source: Source,
}

enum Source {
    Csv(std::io::Lines<std::io::BufReader<File>>),
    Parquet(SerializedFileReader<File>),
}

impl Reader {
    pub fn open(path: &Path) -> Result<Reader, Error> {
        let failed =
            |e: &dyn std::fmt::Display| Error::results(path, format!("{}: {e}", path.display()));
        let format = Format::of(path)?;
        let file = File::open(path).map_err(|e| failed(&e))?;
        let (headers, source) = match format {
            Format::Csv => {
                let mut lines = std::io::BufReader::with_capacity(1 << 20, file).lines();
                let header = lines
                    .next()
                    .ok_or_else(|| failed(&"empty"))?
                    .map_err(|e| failed(&e))?;
                let headers = header.split(',').map(|h| h.trim().to_string()).collect();
                (headers, Source::Csv(lines))
            }
            Format::Parquet => {
                let reader = SerializedFileReader::new(file).map_err(|e| failed(&e))?;
                let schema = reader.metadata().file_metadata().schema_descr();
                let headers = schema
                    .columns()
                    .iter()
                    .map(|c| c.name().to_string())
                    .collect();
                (headers, Source::Parquet(reader))
            }
        };
        Ok(Reader {
            path: path.to_path_buf(),
            headers,
            source,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Each column's header, `name [unit]`.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// The column whose name (its header less the unit) is `name`; refused by name.
    pub fn column(&self, name: &str) -> Result<usize, Error> {
        let path = &self.path;
        self.headers
            .iter()
            .position(|h| csv_column(h).0 == name)
            .ok_or_else(|| Error::results(path, format!("{}: no column '{name}'", path.display())))
    }

    /// Calls `each` with the values of the columns `wanted` (indices into [`Reader::headers`],
    /// in that order) of every record, as the file holds them (f32 columns widened to f64).
    /// A CSV line cut short (a run stopped mid-write) is left out. Memory: a row group's
    /// wanted columns at most.
    pub fn for_each(self, wanted: &[usize], mut each: impl FnMut(&[f64])) -> Result<(), Error> {
        let path = &self.path;
        let failed =
            |e: &dyn std::fmt::Display| Error::results(path, format!("{}: {e}", path.display()));
        if let Some(&i) = wanted.iter().find(|&&i| i >= self.headers.len()) {
            return Err(failed(&format!("no column {i}")));
        }
        let mut row = vec![f64::NAN; wanted.len()];
        match self.source {
            Source::Csv(lines) => {
                // For each field of a line, the place of its value in `row` (None: not asked for).
                let mut slot = vec![Vec::new(); self.headers.len()];
                for (k, &i) in wanted.iter().enumerate() {
                    slot[i].push(k);
                }
                for line in lines {
                    let line = line.map_err(|e| failed(&e))?;
                    let mut fields = 0;
                    for (i, field) in line.split(',').enumerate() {
                        fields += 1;
                        if let Some(places) = slot.get(i).filter(|p| !p.is_empty()) {
                            let x = field.trim().parse().unwrap_or(f64::NAN);
                            for &k in places {
                                row[k] = x;
                            }
                        }
                    }
                    if fields == self.headers.len() {
                        each(&row);
                    }
                }
            }
            Source::Parquet(reader) => {
                let mut columns: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
                let mut singles = Vec::new();
                for g in 0..reader.num_row_groups() {
                    let group = reader.get_row_group(g).map_err(|e| failed(&e))?;
                    let rows = usize::try_from(group.metadata().num_rows()).unwrap_or(0);
                    for (values, &i) in columns.iter_mut().zip(wanted) {
                        values.clear();
                        let header = &self.headers[i];
                        let read = match group.get_column_reader(i).map_err(|e| failed(&e))? {
                            ColumnReader::DoubleColumnReader(mut r) => {
                                r.read_records(rows, None, None, values)
                            }
                            ColumnReader::FloatColumnReader(mut r) => {
                                singles.clear();
                                let read = r.read_records(rows, None, None, &mut singles);
                                values.extend(singles.iter().map(|&x| f64::from(x)));
                                read
                            }
                            _ => {
                                return Err(failed(&format!(
                                    "column '{header}' does not hold floating-point numbers"
                                )))
                            }
                        };
                        let (records, ..) =
                            read.map_err(|e| failed(&format!("column '{header}': {e}")))?;
                        if records != rows || values.len() != rows {
                            return Err(failed(&format!(
                                "column '{header}': {} values in a row group of {rows} rows \
                                 (a column with missing values is not a results file's)",
                                values.len()
                            )));
                        }
                    }
                    for r in 0..rows {
                        for (x, values) in row.iter_mut().zip(&columns) {
                            *x = values[r];
                        }
                        each(&row);
                    }
                }
            }
        }
        Ok(())
    }
}

/// Calls `each` with the values of `names` (columns without their units, in that order) for
/// every record of the results file `path`, in either format: [`Reader::for_each`]. A column
/// the file does not have is refused by name.
pub fn stream(path: &Path, names: &[String], each: impl FnMut(&[f64])) -> Result<(), Error> {
    let reader = Reader::open(path)?;
    let wanted = names
        .iter()
        .map(|n| reader.column(n))
        .collect::<Result<Vec<_>, _>>()?;
    reader.for_each(&wanted, each)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mock::{self, SpringConfig};
    use crate::{run, Recording, Scheme};

    fn temp(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("master-results-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    fn read_all(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
        let reader = Reader::open(path).expect("opens");
        let headers = reader.headers().to_vec();
        let all: Vec<usize> = (0..headers.len()).collect();
        let mut rows = Vec::new();
        reader
            .for_each(&all, |r| rows.push(r.to_vec()))
            .expect("reads");
        (headers, rows)
    }

    /// A streamed run into results.parquet reads back as the records the run took, each value
    /// as its column's precision keeps it (bit for bit): time exact, metres and radians within
    /// half of 2^-30, the rest f32 (within 2^-24 of the value); and the same columns, named as
    /// in results.csv.
    #[test]
    fn a_parquet_run_reads_back_its_records_to_each_columns_precision() {
        let dir = temp("round-trip");
        let (step, stop) = (1e-3, 2.0);
        let run_into = |file: Option<PathBuf>| {
            let mut system = mock::pair(&SpringConfig::default());
            let options = crate::Options {
                recording: Recording {
                    file,
                    ..Recording::default()
                },
                ..mock::options(step, stop, step, Scheme::GaussSeidel)
            };
            run(&mut system, &options).expect("ran")
        };
        let r = run_into(Some(dir.join("results.parquet")));
        let csv = run_into(Some(dir.join("results.csv")));
        assert_eq!(r.rows, csv.rows, "the format changes nothing of the run");
        let (headers, rows) = read_all(&dir.join("results.parquet"));
        let (csv_headers, csv_rows) = read_all(&dir.join("results.csv"));
        assert_eq!(headers, csv_headers);
        assert_eq!(headers, super::headers(&r.columns, &r.units));
        assert_eq!(csv_rows, r.rows, "CSV: every value exact");
        assert_eq!(rows.len(), r.rows.len());
        let precision: Vec<Precision> = r.units.iter().map(|u| Precision::of_unit(u)).collect();
        assert_eq!(precision[0], Precision::Double, "time [s]");
        assert!(precision.contains(&Precision::Grid) && precision.contains(&Precision::Single));
        for (read, taken) in rows.iter().zip(&r.rows) {
            for ((&x, &y), p) in read.iter().zip(taken).zip(&precision) {
                assert_eq!(x.to_bits(), p.kept(y).to_bits(), "{p:?}: {x} for {y}");
                let bound = match p {
                    Precision::Double => 0.0,
                    Precision::Grid => 0.5 * GRID,
                    Precision::Single => y.abs() / f64::from(1u32 << 24),
                };
                assert!((x - y).abs() <= bound, "{p:?}: {x} for {y}");
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A Parquet file is written a row group at a time as the records come: on the disk as
    /// soon as each group is full, never more than a group held.
    #[test]
    fn row_groups_go_to_the_disk_as_the_records_come() {
        let dir = temp("groups");
        let path = dir.join("r.parquet");
        let headers = ["time [s]", "x [m]", "f [N]"].map(String::from);
        let precision = [Precision::Double, Precision::Grid, Precision::Single];
        // 8 + 8 + 4 bytes a row: 1000 rows a group.
        let mut w = Writer::grouped(&path, &headers, &precision, 20_000).expect("created");
        let on_disk = || std::fs::metadata(&path).expect("exists").len();
        let mut sizes = Vec::new();
        for k in 0..3500 {
            let t = k as f64 * 1e-3;
            w.write(&[t, 4345.2 + 1e-3 * t, (50.0 * t).sin()])
                .expect("written");
            if let Sink::Parquet(p) = &w.sink {
                assert!(p.rows < 1000, "held {}", p.rows);
            }
            if k % 1000 == 999 {
                sizes.push(on_disk());
            }
        }
        assert!(
            sizes.windows(2).all(|s| s[1] > s[0] + 4000) && sizes[0] > 4000,
            "each group written when full: {sizes:?}"
        );
        w.finish().expect("finished");
        let file = SerializedFileReader::new(File::open(&path).expect("open")).expect("parquet");
        let groups: Vec<i64> = file
            .metadata()
            .row_groups()
            .iter()
            .map(|g| g.num_rows())
            .collect();
        assert_eq!(groups, [1000, 1000, 1000, 500]);
        let (_, rows) = read_all(&path);
        assert_eq!(rows.len(), 3500);
        assert_eq!(rows[3499][0], 3.499);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Both formats give the columns asked for in the order asked, refuse a column they do not
    /// have by name; a CSV line cut short (a run stopped mid-write) is left out.
    #[test]
    fn either_format_streams_the_columns_asked_for() {
        let dir = temp("stream");
        let columns = ["time", "bitrock.rop", "bitrock.hole_depth"].map(String::from);
        let units = ["s", "m/s", "m"].map(String::from);
        let rows = [[0.0, 0.0, 4345.2], [0.001, 1e-3, 4345.200001]];
        for name in ["r.csv", "r.parquet"] {
            let path = dir.join(name);
            let mut w = Writer::for_columns(&path, &columns, &units).expect("created");
            for r in &rows {
                w.write(r).expect("written");
            }
            w.finish().expect("finished");
            let mut read = Vec::new();
            let names = ["bitrock.hole_depth", "time"].map(String::from);
            stream(&path, &names, |r| read.push(r.to_vec())).expect("streams");
            let depth = |x: f64| Precision::Grid.kept(x);
            let expected = if name.ends_with("csv") {
                vec![vec![4345.2, 0.0], vec![4345.200001, 0.001]]
            } else {
                vec![vec![depth(4345.2), 0.0], vec![depth(4345.200001), 0.001]]
            };
            assert_eq!(read, expected, "{name}");
            let e = stream(&path, &["bitrock.bit_speed".to_string()], |_| {})
                .unwrap_err()
                .to_string();
            assert!(e.ends_with("no column 'bitrock.bit_speed'"), "{e}");
        }
        let torn = dir.join("torn.csv");
        std::fs::write(&torn, "time [s],x [m]\n0,1\n0.001,2\n0.002").expect("written");
        let mut read = Vec::new();
        stream(&torn, &["x".to_string()], |r| read.push(r[0])).expect("streams");
        assert_eq!(read, [1.0, 2.0]);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// An extension that names no format, a directory that is not there, a file that is not
    /// Parquet: errors that say which file and why.
    #[test]
    fn a_bad_results_file_is_refused_naming_it() {
        let dir = temp("bad");
        let headers = ["time [s]".to_string()];
        let create = |name: &str| {
            Writer::create(&dir.join(name), &headers, &[Precision::Double])
                .err()
                .expect("refused")
                .to_string()
        };
        let e = create("results.xlsx");
        assert!(
            e.contains("results.xlsx")
                && e.contains(".csv")
                && e.contains(".parquet")
                && e.contains("not .xlsx"),
            "{e}"
        );
        assert!(create("results").contains("without an extension"));
        let e = create("nowhere/results.parquet");
        assert!(
            e.starts_with("cannot create ") && e.contains("nowhere/results.parquet"),
            "{e}"
        );
        assert_eq!(
            Format::of(Path::new("R.PARQUET")).ok(),
            Some(Format::Parquet)
        );
        let fake = dir.join("fake.parquet");
        std::fs::write(&fake, "time [s]\n0\n").expect("written");
        let e = Reader::open(&fake).err().expect("refused");
        assert!(
            matches!(&e, Error::Results { path, .. } if *path == fake),
            "{e:?}"
        );
        let e = e.to_string();
        assert!(e.starts_with(&fake.display().to_string()), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// The grid keeps NaN and infinities, is exact where a value is on it, and leaves a value
    /// too large for it (beyond 2^23 of the unit) as it was.
    #[test]
    fn the_grid_keeps_what_it_cannot_round() {
        let g = Precision::Grid;
        assert!(g.kept(f64::NAN).is_nan());
        assert_eq!(g.kept(f64::INFINITY), f64::INFINITY);
        assert_eq!(g.kept(-0.75), -0.75);
        assert_eq!(g.kept(1e300), 1e300);
        assert_eq!(g.kept(GRID * 0.4), 0.0);
        assert_eq!(Precision::of_unit("m"), g);
        assert_eq!(Precision::of_unit("rad"), g);
        assert_eq!(Precision::of_unit("s"), Precision::Double);
        assert_eq!(Precision::of_unit("rad/s"), Precision::Single);
    }
}
