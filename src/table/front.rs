//! The lift-constrained efficiency front: its rows, `front.csv` and the
//! text table (`front.png` is drawn by the plot module).

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::output::{write_csv_atomic, OutputError};
use crate::format::{qty, variable};
use crate::design::DesignVariable;
use crate::optimize::Method;
use crate::params::ThoraxModel;

/// The best design found for one thorax at one required lift.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrontRow {
    pub thorax: ThoraxModel,
    pub min_lift_n: f64,
    /// The design (the best feasible one, else the least violation; empty
    /// when every simulation failed), by variable key.
    pub variables: Vec<(DesignVariable, f64)>,
    pub mean_lift_n: Option<f64>,
    pub mean_power_w: Option<f64>,
    /// PL with the problem's power measure.
    pub lift_per_power_n_per_w: Option<f64>,
    /// Simulations the optimisation at this lift spent.
    pub evaluations: usize,
    /// The method of the optimisation at this lift.
    pub method: Method,
    /// Its budget (simulations).
    pub budget: usize,
    pub feasible: bool,
    /// The required lift whose optimisation found this design: a higher
    /// one when the neighbour's optimum (feasible here too) beat this
    /// lift's own optimisation.
    pub design_from_min_lift_n: f64,
}

pub(crate) fn thorax_name(t: ThoraxModel) -> &'static str {
    match t {
        ThoraxModel::Rigid => "rigid",
        ThoraxModel::Compliant => "compliant",
    }
}

/// Write `front.csv`: one row per thorax and required lift; `columns` are
/// the design variables (the problem's own; a variable a row lacks is empty).
pub fn write_front_csv(
    path: &Path,
    columns: &[DesignVariable],
    rows: &[FrontRow],
) -> Result<(), OutputError> {
    let mut header = vec!["thorax", "min_lift_n"];
    header.extend(columns.iter().map(|v| v.key()));
    header.extend([
        "mean_lift_n",
        "mean_power_w",
        "lift_per_power_n_per_w",
        "evaluations",
        "method",
        "budget",
        "feasible",
        "design_from_min_lift_n",
    ]);
    let mut records = vec![header.into_iter().map(String::from).collect::<Vec<_>>()];
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in rows {
        let mut rec = vec![thorax_name(r.thorax).to_string(), r.min_lift_n.to_string()];
        rec.extend(
            columns
                .iter()
                .map(|c| opt(r.variables.iter().find(|(v, _)| v == c).map(|&(_, x)| x))),
        );
        rec.extend([
            opt(r.mean_lift_n),
            opt(r.mean_power_w),
            opt(r.lift_per_power_n_per_w),
            r.evaluations.to_string(),
            r.method.to_string(),
            r.budget.to_string(),
            r.feasible.to_string(),
            r.design_from_min_lift_n.to_string(),
        ]);
        records.push(rec);
    }
    write_csv_atomic(path, records)
}

/// The text table of the front.
pub fn front_text(rows: &[FrontRow]) -> String {
    let mut t = String::new();
    for r in rows {
        // Writing into a String cannot fail.
        let _ = write!(
            t,
            "  {:<9} L̄ ≥ {:<10}",
            thorax_name(r.thorax),
            qty(r.min_lift_n, "N")
        );
        match (r.feasible, r.lift_per_power_n_per_w) {
            (true, Some(pl)) => {
                let _ = write!(t, " PL {}", qty(pl, "N/W"));
            }
            _ => {
                let _ = write!(t, " no feasible design");
            }
        }
        if let (Some(l), Some(p)) = (r.mean_lift_n, r.mean_power_w) {
            let closest = if r.feasible { "" } else { "closest: " };
            let _ = write!(t, " ({closest}L̄ {}, P̄ {})", qty(l, "N"), qty(p, "W"));
        }
        let vars: Vec<String> = r.variables.iter().map(|&(v, x)| variable(v, x)).collect();
        if !vars.is_empty() {
            let _ = write!(t, "; {}", vars.join(", "));
        }
        let _ = write!(
            t,
            "; {} evaluations ({}, budget {})",
            r.evaluations, r.method, r.budget
        );
        if r.design_from_min_lift_n != r.min_lift_n {
            let _ = write!(t, "; design of L̄ ≥ {}", qty(r.design_from_min_lift_n, "N"));
        }
        t.push('\n');
    }
    t
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Four rows: both thoraxes at two lifts, the compliant one infeasible
    /// at the higher lift.
    pub(crate) fn sample_rows() -> Vec<FrontRow> {
        vec![
            row(ThoraxModel::Compliant, 0.01, Some(0.3)),
            row(ThoraxModel::Compliant, 0.02, None),
            row(ThoraxModel::Rigid, 0.01, Some(0.25)),
            row(ThoraxModel::Rigid, 0.02, Some(0.2)),
        ]
    }

    fn row(thorax: ThoraxModel, lift: f64, pl: Option<f64>) -> FrontRow {
        FrontRow {
            thorax,
            min_lift_n: lift,
            variables: vec![
                (DesignVariable::KAlpha, 5e-4),
                (DesignVariable::Amplitude, 60.0),
            ],
            mean_lift_n: Some(lift),
            mean_power_w: pl.map(|pl| lift / pl),
            lift_per_power_n_per_w: pl,
            evaluations: 7,
            method: Method::Sqp,
            budget: 12,
            feasible: pl.is_some(),
            design_from_min_lift_n: lift,
        }
    }

    #[test]
    fn csv_and_text() {
        let dir = std::env::temp_dir().join(format!("flapopt-front-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rows = sample_rows();
        let cols = [
            DesignVariable::KAlpha,
            DesignVariable::KPhi,
            DesignVariable::Amplitude,
        ];
        let csv_path = dir.join("front.csv");
        write_front_csv(&csv_path, &cols, &rows).unwrap();
        let csv = std::fs::read_to_string(&csv_path).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "thorax,min_lift_n,k_alpha_nm_per_rad,k_phi_nm_per_rad,amplitude_deg,mean_lift_n,\
             mean_power_w,lift_per_power_n_per_w,evaluations,method,budget,feasible,design_from_min_lift_n"
        );
        assert_eq!(lines.len(), 5);
        assert_eq!(lines[2], "compliant,0.02,0.0005,,60,0.02,,,7,sqp,12,false,0.02");
        let text = front_text(&rows);
        assert!(text.contains("no feasible design"), "{text}");
        assert!(text.contains("PL 0.250 N/W"), "{text}");
        assert!(text.contains("; 7 evaluations (sqp, budget 12)"), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
