//! `history.csv`: one row per evaluation of a design run.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::output::{write_csv_atomic, OutputError};
use crate::design::WingDesign;
use crate::optimize::{Evaluation, Failure};
use crate::optimize::OptResult;

/// The header of `history.csv` for `design`.
pub fn history_header(design: &WingDesign) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(design.variables().iter().map(|(v, _)| v.key().to_string()));
    h.extend(
        [
            "mean_lift_n",
            "mean_power_w",
            "mean_positive_power_w",
            "lift_per_power_n_per_w",
            "stable",
            "max_floquet_modulus",
            "max_floquet_modulus_error",
            "verdict_resolved",
        ]
        .map(String::from),
    );
    h.extend(
        design
            .constraints()
            .iter()
            .map(|c| format!("g_{}", c.name())),
    );
    h.extend(["feasible", "failure"].map(String::from));
    h
}

/// One row of `history.csv`: index, variables in physical units, the
/// simulation's means (empty when it failed), PL with the problem's power
/// measure, the Floquet verdict (stable, the largest multiplier, its error
/// estimate, empty where none was made, and whether it is resolved), the
/// normalised constraints, feasibility and the failure reason.
pub fn history_row(
    design: &WingDesign,
    index: usize,
    x: &[f64],
    outcome: &Result<Evaluation, Failure>,
) -> Vec<String> {
    let cell = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
    let mut row = vec![index.to_string()];
    row.extend(design.to_physical(x).into_iter().map(|v| v.to_string()));
    let r = design.result_at(x);
    row.push(cell(r.as_ref().map(|r| r.mean_lift_n)));
    row.push(cell(r.as_ref().map(|r| r.mean_power_w)));
    row.push(cell(r.as_ref().map(|r| r.mean_positive_power_w)));
    let eval = outcome.as_ref().ok();
    row.push(cell(eval.map(|e| e.objective)));
    let st = r.as_ref().map(|r| &r.stability);
    row.push(st.map_or_else(String::new, |s| s.stable.to_string()));
    row.push(cell(st.map(|s| s.max_floquet_modulus)));
    row.push(st.and_then(|s| s.modulus_error).map_or_else(String::new, |e| e.to_string()));
    row.push(st.map_or_else(String::new, |s| s.resolved.to_string()));
    row.extend(
        (0..design.constraints().len())
            .map(|k| cell(eval.and_then(|e| e.constraints.get(k).copied()))),
    );
    row.push(eval.is_some_and(Evaluation::is_feasible).to_string());
    row.push(outcome.as_ref().err().map(Failure::to_string).unwrap_or_default());
    row
}

/// The rows of `history.csv` for a finished run.
pub fn history_rows(design: &WingDesign, run: &OptResult) -> Vec<Vec<String>> {
    run.history
        .iter()
        .enumerate()
        .map(|(i, rec)| history_row(design, i, &rec.x, &rec.outcome))
        .collect()
}

/// `history.csv` written row by row while the optimizer runs, flushed after
/// each evaluation, so an interrupted run keeps every finished simulation.
/// Safe to call from the optimizer's worker threads.
pub struct HistoryLog<'a> {
    design: &'a WingDesign,
    path: PathBuf,
    inner: Mutex<(csv::Writer<File>, usize)>,
}

impl<'a> HistoryLog<'a> {
    /// Create `path` and write the header.
    pub fn create(path: &Path, design: &'a WingDesign) -> Result<Self, OutputError> {
        let mut w = csv::Writer::from_path(path).map_err(|e| OutputError::write(path, e))?;
        w.write_record(history_header(design))
            .and_then(|()| w.flush().map_err(csv::Error::from))
            .map_err(|e| OutputError::write(path, e))?;
        Ok(HistoryLog {
            design,
            path: path.to_path_buf(),
            inner: Mutex::new((w, 0)),
        })
    }

    /// Append one evaluation (in the order the optimizer records them).
    pub fn append(
        &self,
        x: &[f64],
        outcome: &Result<Evaluation, Failure>,
    ) -> Result<(), OutputError> {
        let mut guard = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        let (w, n) = &mut *guard;
        let row = history_row(self.design, *n, x, outcome);
        *n += 1;
        w.write_record(row)
            .and_then(|()| w.flush().map_err(csv::Error::from))
            .map_err(|e| OutputError::write(&self.path, e))
    }
}

/// Write `history.csv` of `run` to `path` (atomically: a kill leaves the
/// old file or the new one).
pub fn write_history_csv(
    path: &Path,
    design: &WingDesign,
    run: &OptResult,
) -> Result<(), OutputError> {
    write_csv_atomic(
        path,
        std::iter::once(history_header(design)).chain(history_rows(design, run)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::tests::sample_run;
    use crate::problem::{ProblemFile, HAWKMOTH_BENCHMARK};

    /// Rows logged one by one are on disk at once (before the run ends) and
    /// equal the rows of the finished run's history.csv.
    #[test]
    fn log_keeps_each_row_as_it_arrives() {
        let problem = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[]).unwrap();
        let design = problem.design(None).unwrap();
        let run = sample_run();
        let path = std::env::temp_dir().join(format!("flapopt-log-{}.csv", std::process::id()));
        let log = HistoryLog::create(&path, &design).unwrap();
        let rows = history_rows(&design, &run);
        for (k, rec) in run.history.iter().enumerate() {
            log.append(&rec.x, &rec.outcome).unwrap();
            let on_disk: Vec<Vec<String>> = csv::Reader::from_path(&path)
                .unwrap()
                .records()
                .map(|r| r.unwrap().iter().map(String::from).collect())
                .collect();
            assert_eq!(on_disk, rows[..=k], "after {} rows", k + 1);
        }
        std::fs::remove_file(&path).ok();
    }
}
