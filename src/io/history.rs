//! `history.csv`: one row per evaluation of a design run.

use std::path::Path;

use super::opt_run::OptRun;
use super::output::OutputError;
use crate::design::WingDesign;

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

/// The rows of `history.csv`: variables in physical units, the simulation's
/// means (empty when it failed), PL with the problem's power measure, the
/// normalised constraints, feasibility and the failure reason.
pub fn history_rows(design: &WingDesign, run: &OptRun) -> Vec<Vec<String>> {
    let cell = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
    run.history
        .iter()
        .enumerate()
        .map(|(i, rec)| {
            let mut row = vec![i.to_string()];
            row.extend(
                design
                    .to_physical(&rec.x)
                    .into_iter()
                    .map(|v| v.to_string()),
            );
            let r = design.result_at(&rec.x);
            row.push(cell(r.as_ref().map(|r| r.mean_lift_n)));
            row.push(cell(r.as_ref().map(|r| r.mean_power_w)));
            row.push(cell(r.as_ref().map(|r| r.mean_positive_power_w)));
            let eval = rec.outcome.as_ref().ok();
            row.push(cell(eval.map(|e| e.objective)));
            row.extend(
                (0..design.constraints().len())
                    .map(|k| cell(eval.and_then(|e| e.constraints.get(k).copied()))),
            );
            row.push(rec.is_feasible().to_string());
            row.push(rec.outcome.as_ref().err().cloned().unwrap_or_default());
            row
        })
        .collect()
}

/// Write `history.csv` of `run` to `path`.
pub fn write_history_csv(
    path: &Path,
    design: &WingDesign,
    run: &OptRun,
) -> Result<(), OutputError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| OutputError::write(path, e))?;
    w.write_record(history_header(design))
        .map_err(|e| OutputError::write(path, e))?;
    for row in history_rows(design, run) {
        w.write_record(row)
            .map_err(|e| OutputError::write(path, e))?;
    }
    w.flush().map_err(|e| OutputError::write(path, e))
}
