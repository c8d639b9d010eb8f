//! results.csv read back a record at a time, only the columns asked for: what the depth log
//! and the MWD channels are made from after a run. The file holds every record of the run in
//! full precision (the run keeps only the summary's window in memory and a decimated,
//! single-precision history for the plots), and is read as a stream, so a long run's files
//! cost no more memory than a short one's.

use std::io::BufRead;
use std::path::Path;

/// Calls `each` with the values of `names` (columns of results.csv without their units, in
/// that order) for every record, in SI as results.csv holds them. A column the file does not
/// have is refused by name; a line cut short (a run stopped mid-write) is left out.
pub fn stream(path: &Path, names: &[String], mut each: impl FnMut(&[f64])) -> Result<(), String> {
    let failed = |e: std::io::Error| format!("{}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(failed)?;
    let mut lines = std::io::BufReader::with_capacity(1 << 20, file).lines();
    let header = lines
        .next()
        .ok_or_else(|| format!("{}: empty", path.display()))?
        .map_err(failed)?;
    let columns: Vec<&str> = header
        .split(',')
        .map(|h| master::observer::csv_column(h).0)
        .collect();
    // For each field of a line, the place of its value in `each`'s row (None: not asked for).
    let mut slot = vec![None; columns.len()];
    for (k, name) in names.iter().enumerate() {
        let i = columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| format!("{}: no column '{name}'", path.display()))?;
        slot[i] = Some(k);
    }
    let mut row = vec![f64::NAN; names.len()];
    for line in lines {
        let line = line.map_err(failed)?;
        let mut fields = 0;
        for (i, field) in line.split(',').enumerate() {
            fields += 1;
            if let Some(k) = slot.get(i).copied().flatten() {
                row[k] = field.parse().unwrap_or(f64::NAN);
            }
        }
        if fields == columns.len() {
            each(&row);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_asked_for_come_in_the_order_asked_and_a_torn_line_is_left_out() {
        let path =
            std::env::temp_dir().join(format!("drillsim-results-{}.csv", std::process::id()));
        std::fs::write(
            &path,
            "time [s],bitrock.rop [m/s],bitrock.hole_depth [m]\n0,0,4345.2\n0.001,1e-3,4345.200001\n0.002,1e-3",
        )
        .unwrap();
        let mut rows = Vec::new();
        let names = ["bitrock.hole_depth", "time"].map(String::from);
        stream(&path, &names, |r| rows.push(r.to_vec())).unwrap();
        assert_eq!(rows, vec![vec![4345.2, 0.0], vec![4345.200001, 0.001]]);
        let e = stream(&path, &["bitrock.bit_speed".to_string()], |_| {}).unwrap_err();
        assert!(e.ends_with("no column 'bitrock.bit_speed'"), "{e}");
        std::fs::remove_file(&path).unwrap();
    }
}
