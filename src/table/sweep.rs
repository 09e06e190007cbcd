//! `sweep.csv` and the sweep's stdout table.
//!
//! One row per point: `index`, the swept values, the [`QUANTITIES`] (empty
//! when the point failed) and `error` (empty unless it failed). Floats are
//! written in Rust's shortest round-trip form, so a row read back and
//! written again is the same bytes. While a sweep runs, rows are appended
//! and flushed in completion order; at the end the file is rewritten in
//! grid order (a temporary file renamed over it, so it is never half
//! written).

use std::fmt::Write as _;
use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use csv::StringRecord;
use serde_json::{Map, Value};

use super::journal::{complete_lines, read_if_present};
use crate::output::{write_csv_atomic, OutputError};
use crate::study::{Axis, PointResult, QUANTITIES};

/// The columns of `sweep.csv` for `axes`.
pub fn sweep_header(axes: &[Axis]) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(axes.iter().map(|a| a.name.clone()));
    h.extend(QUANTITIES.iter().map(|q| q.column.to_string()));
    h.push("error".to_string());
    h
}

/// The CSV cells of one point.
pub fn sweep_row(p: &PointResult) -> Vec<String> {
    let mut row = vec![p.index.to_string()];
    row.extend(p.coordinates.iter().map(f64::to_string));
    match &p.outcome {
        Ok(values) => {
            row.extend(values.iter().map(f64::to_string));
            row.push(String::new());
        }
        Err(e) => {
            row.extend(QUANTITIES.iter().map(|_| String::new()));
            row.push(one_line(e));
        }
    }
    row
}

fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A finished sweep's rows, in grid order.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepTable {
    pub header: Vec<String>,
    pub rows: Vec<StringRecord>,
}

impl SweepTable {
    /// Rows sorted by their point index.
    pub fn new(header: Vec<String>, mut rows: Vec<StringRecord>) -> Self {
        rows.sort_by_key(row_index);
        SweepTable { header, rows }
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Column `name` as numbers, one per row (`None` where empty or not finite).
    pub fn values(&self, name: &str) -> Vec<Option<f64>> {
        let col = self.column(name);
        self.rows
            .iter()
            .map(|r| {
                col.and_then(|c| r.get(c))
                    .and_then(|s| s.parse::<f64>().ok())
                    .filter(|v| v.is_finite())
            })
            .collect()
    }

    /// How many rows carry an error.
    pub fn failed(&self) -> usize {
        let col = self.column("error");
        self.rows
            .iter()
            .filter(|r| col.and_then(|c| r.get(c)).is_some_and(|e| !e.is_empty()))
            .count()
    }

    /// Write the table to `path` through a temporary file renamed over it.
    pub fn write_atomic(&self, path: &Path) -> Result<(), OutputError> {
        let header = StringRecord::from(self.header.clone());
        write_csv_atomic(path, std::iter::once(&header).chain(&self.rows))
    }

    /// Read `sweep.csv` (any row order).
    pub fn read(path: &Path) -> Result<SweepTable, OutputError> {
        let bad = |e: &dyn std::fmt::Display| OutputError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        };
        let mut r = csv::Reader::from_path(path).map_err(|e| bad(&e))?;
        let header: Vec<String> = r
            .headers()
            .map_err(|e| bad(&e))?
            .iter()
            .map(String::from)
            .collect();
        let mut rows = Vec::new();
        for (line, record) in r.records().enumerate() {
            let record = record.map_err(|e| bad(&e))?;
            if record
                .get(0)
                .and_then(|s| s.parse::<usize>().ok())
                .is_none()
            {
                return Err(bad(&format!(
                    "row {}: index `{}` is not a point index",
                    line + 1,
                    record.get(0).unwrap_or("")
                )));
            }
            rows.push(record);
        }
        Ok(SweepTable::new(header, rows))
    }
}

/// The point index of a row (checked when read).
pub fn row_index(r: &StringRecord) -> usize {
    r.get(0).and_then(|s| s.parse().ok()).unwrap_or(usize::MAX)
}

/// `sweep.csv` growing while the sweep runs: one row appended and flushed
/// per finished point. Safe to use from the worker threads.
pub struct SweepCsv {
    path: PathBuf,
    header: Vec<String>,
    writer: Mutex<csv::Writer<File>>,
}

impl SweepCsv {
    /// Create `path` with the header of `axes`.
    pub fn create(path: &Path, axes: &[Axis]) -> Result<Self, OutputError> {
        let header = sweep_header(axes);
        let mut w = csv::Writer::from_path(path).map_err(|e| OutputError::write(path, e))?;
        w.write_record(&header)
            .and_then(|()| w.flush().map_err(csv::Error::from))
            .map_err(|e| OutputError::write(path, e))?;
        Ok(SweepCsv {
            path: path.to_path_buf(),
            header,
            writer: Mutex::new(w),
        })
    }

    /// `path` of a resumed sweep: its whole rows of points in `own` (each
    /// once) are kept, the file is rewritten to them, and new rows are
    /// appended; returns the points kept. A file with other columns is
    /// refused; a missing or empty one starts afresh.
    pub fn resume(
        path: &Path,
        axes: &[Axis],
        own: Range<usize>,
    ) -> Result<(Self, BTreeSet<usize>), OutputError> {
        let text = read_if_present(path)?;
        let header = sweep_header(axes);
        let record = |line: &str| {
            csv::ReaderBuilder::new()
                .has_headers(false)
                .from_reader(line.as_bytes())
                .records()
                .next()
                .and_then(Result::ok)
        };
        let mut lines = complete_lines(&text);
        let Some(head) = lines.next() else {
            return Ok((SweepCsv::create(path, axes)?, BTreeSet::new()));
        };
        if record(head).is_none_or(|h| h.iter().ne(header.iter().map(String::as_str))) {
            return Err(OutputError::write(
                path,
                format!("columns differ from this sweep's ({})", header.join(",")),
            ));
        }
        let mut done = BTreeSet::new();
        let rows: Vec<StringRecord> = lines
            .filter_map(record)
            .filter(|r| r.len() == header.len())
            .filter(|r| {
                let i = r.get(0).and_then(|s| s.parse::<usize>().ok());
                i.is_some_and(|i| own.contains(&i) && done.insert(i))
            })
            .collect();
        SweepTable::new(header.clone(), rows).write_atomic(path)?;
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| OutputError::write(path, e))?;
        let csv = SweepCsv {
            path: path.to_path_buf(),
            header,
            writer: Mutex::new(csv::Writer::from_writer(file)),
        };
        Ok((csv, done))
    }

    /// Append one point and flush it to disk.
    pub fn append(&self, p: &PointResult) -> Result<(), OutputError> {
        let mut w = self.writer.lock().unwrap_or_else(|e| e.into_inner());
        w.write_record(sweep_row(p))
            .and_then(|()| w.flush().map_err(csv::Error::from))
            .map_err(|e| OutputError::write(&self.path, e))
    }

    /// Rewrite the file in grid order and return its rows.
    pub fn finish(self) -> Result<SweepTable, OutputError> {
        drop(self.writer);
        let table = SweepTable::read(&self.path)?;
        if table.header != self.header {
            return Err(OutputError::write(
                &self.path,
                "the header changed while running",
            ));
        }
        table.write_atomic(&self.path)?;
        Ok(table)
    }
}

/// The rows as a JSON array of objects (numbers, `null` where empty).
pub fn sweep_json(table: &SweepTable) -> Value {
    let rows = table.rows.iter().map(|r| {
        let mut o = Map::new();
        for (name, cell) in table.header.iter().zip(r.iter()) {
            let v = if name == "error" {
                if cell.is_empty() {
                    Value::Null
                } else {
                    Value::String(cell.to_string())
                }
            } else {
                cell.parse::<f64>()
                    .ok()
                    .and_then(serde_json::Number::from_f64)
                    .map_or(Value::Null, |n| {
                        // Indices and cycle counts stay integers.
                        match cell.parse::<u64>() {
                            Ok(i) => Value::from(i),
                            Err(_) => Value::Number(n),
                        }
                    })
            };
            o.insert(name.clone(), v);
        }
        Value::Object(o)
    });
    Value::Array(rows.collect())
}

/// A number in at most 4 significant digits, for people.
pub fn human(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

/// The rows as an aligned text table with units in the header.
pub fn sweep_text(axes: &[Axis], table: &SweepTable) -> String {
    let mut head = vec!["#".to_string()];
    head.extend(axes.iter().map(|a| match a.unit() {
        "" => a.name.clone(),
        u => format!("{} ({u})", a.name),
    }));
    head.extend(QUANTITIES.iter().map(|q| match q.unit {
        "" => q.symbol.to_string(),
        u => format!("{} ({u})", q.symbol),
    }));
    let numeric = head.len();
    head.push("error".to_string());
    let cells: Vec<Vec<String>> = table
        .rows
        .iter()
        .map(|r| {
            r.iter()
                .enumerate()
                .map(|(k, c)| match c.parse::<f64>() {
                    Ok(v) if k > 0 && k < numeric => human(v),
                    _ => c.to_string(),
                })
                .collect()
        })
        .collect();
    let width = |k: usize| {
        cells
            .iter()
            .filter_map(|r| r.get(k))
            .chain(std::iter::once(&head[k]))
            .map(|c| c.chars().count())
            .max()
            .unwrap_or(0)
    };
    let widths: Vec<usize> = (0..head.len()).map(width).collect();
    let mut t = String::new();
    for row in std::iter::once(&head).chain(&cells) {
        let mut line = String::new();
        for (k, c) in row.iter().enumerate() {
            let pad = widths[k].saturating_sub(c.chars().count());
            if k + 1 == row.len() && k >= numeric {
                let _ = write!(line, "  {c}");
            } else {
                let _ = write!(line, "  {}{c}", " ".repeat(pad));
            }
        }
        t.push_str(line.trim_end());
        t.push('\n');
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> Vec<Axis> {
        vec![Axis::parse("--x", "amplitude_deg=30..60:3").unwrap()]
    }

    fn point(index: usize, ok: bool) -> PointResult {
        PointResult {
            index,
            coordinates: vec![30.0 + 15.0 * index as f64],
            outcome: if ok {
                Ok((0..QUANTITIES.len())
                    .map(|k| 0.1 * k as f64 + 1e-3)
                    .collect())
            } else {
                Err("simulation diverged,\n badly".to_string())
            },
        }
    }

    #[test]
    fn rows_stream_then_sort() {
        let dir = std::env::temp_dir().join(format!("flapopt-sweepcsv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sweep.csv");
        let log = SweepCsv::create(&path, &axes()).unwrap();
        log.append(&point(2, true)).unwrap();
        // On disk at once, in completion order.
        let now = SweepTable::read(&path).unwrap();
        assert_eq!(now.rows.len(), 1);
        log.append(&point(0, false)).unwrap();
        log.append(&point(1, true)).unwrap();
        let table = log.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(
            lines[0],
            "index,amplitude_deg,mean_lift_n,mean_power_w,mean_positive_power_w,\
             lift_per_power_n_per_w,phi_w_amplitude_deg,alpha_amplitude_deg,\
             tip_twist_amplitude_deg,tip_bending_amplitude_deg,phase_lag_deg,cycles,steps_per_cycle,\
             max_floquet_modulus,stable,max_floquet_modulus_error,verdict_resolved,error"
        );
        assert_eq!(lines[1], "0,30,,,,,,,,,,,,,,,,\"simulation diverged, badly\"");
        assert!(lines[2].starts_with("1,45,0.001,0.101,"));
        assert_eq!(table.failed(), 1);
        assert_eq!(
            table.values("mean_lift_n"),
            vec![None, Some(0.001), Some(0.001)]
        );
        // Reading and writing again keeps the bytes.
        table.write_atomic(&dir.join("again.csv")).unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("again.csv")).unwrap(),
            text
        );
        let json = sweep_json(&table);
        assert_eq!(json[0]["error"], "simulation diverged, badly");
        assert_eq!(json[0]["mean_lift_n"], Value::Null);
        assert_eq!(json[1]["cycles"], 0.901);
        assert_eq!(json[2]["index"], 2);
        let text = sweep_text(&axes(), &table);
        assert!(
            text.lines().next().unwrap().contains("amplitude_deg (°)"),
            "{text}"
        );
        assert!(text.contains("simulation diverged, badly"), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A resumed table keeps its whole rows of its own points once each,
    /// drops a cut last line, and appends after them.
    #[test]
    fn resume_keeps_whole_rows_and_appends() {
        let dir = std::env::temp_dir().join(format!("flapopt-sweepres-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sweep.csv");
        let log = SweepCsv::create(&path, &axes()).unwrap();
        log.append(&point(2, true)).unwrap();
        log.append(&point(0, false)).unwrap();
        log.append(&point(2, true)).unwrap();
        drop(log);
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.push_str("1,45,0.00");
        std::fs::write(&path, &text).unwrap();
        let (log, done) = SweepCsv::resume(&path, &axes(), 0..3).unwrap();
        assert_eq!(done.into_iter().collect::<Vec<_>>(), [0, 2]);
        log.append(&point(1, true)).unwrap();
        let table = log.finish().unwrap();
        let again = SweepCsv::create(&dir.join("whole.csv"), &axes()).unwrap();
        for i in [1, 0, 2] {
            again.append(&point(i, i != 0)).unwrap();
        }
        assert_eq!(table, again.finish().unwrap());
        let other = vec![Axis::parse("--x", "frequency_hz=20..30:3").unwrap()];
        let e = SweepCsv::resume(&path, &other, 0..3)
            .err()
            .expect("other columns are refused");
        assert!(e.to_string().contains("columns differ"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn human_numbers() {
        for (v, s) in [
            (43.36823, "43.37"),
            (3.79e-4, "3.79e-4"),
            (0.0238, "0.0238"),
            (1e9, "1e9"),
            (21.0, "21"),
            (-0.5, "-0.5"),
            (0.0, "0"),
        ] {
            assert_eq!(human(v), s);
        }
    }
}
