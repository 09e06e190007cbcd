//! `timeseries.csv`: the final cycle's time series, one named column each.

use std::path::Path;

use crate::output::OutputError;

pub use crate::simulate::timeseries_columns;

/// Write named columns as CSV (a header row, then one row per index).
pub fn write_columns_csv(path: &Path, columns: &[(&str, &[f64])]) -> Result<(), OutputError> {
    let rows = columns.first().map_or(0, |(_, c)| c.len());
    if let Some((name, c)) = columns.iter().find(|(_, c)| c.len() != rows) {
        return Err(OutputError::write(
            path,
            format!("column {name} has {} rows, expected {rows}", c.len()),
        ));
    }
    let mut w = csv::Writer::from_path(path).map_err(|e| OutputError::write(path, e))?;
    w.write_record(columns.iter().map(|(name, _)| *name))
        .map_err(|e| OutputError::write(path, e))?;
    for i in 0..rows {
        w.write_record(columns.iter().map(|(_, c)| c[i].to_string()))
            .map_err(|e| OutputError::write(path, e))?;
    }
    w.flush().map_err(|e| OutputError::write(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ragged_columns_are_an_error() {
        let path = std::env::temp_dir().join("flapopt-ragged.csv");
        let e = write_columns_csv(&path, &[("a", &[1.0, 2.0]), ("b", &[1.0])]).unwrap_err();
        assert!(e.to_string().contains("column b has 1 rows, expected 2"));
    }
}
