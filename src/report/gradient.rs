//! The design gradient's output: `flapopt simulate --gradient` (text, and
//! the JSON `gradient` and `elasticities` objects) and `--check-gradient`.

use std::collections::BTreeMap;

use serde::Serialize;

use super::simulate::SimulateReport;
use crate::design::{CheckRow, Gradient};

/// The JSON of `simulate --gradient`: the simulation report with
/// `gradient {variable: {quantity: derivative}}` (per unit of the
/// variable's field) and `elasticities {variable: ∂ln PL/∂ln p}`.
#[derive(Debug, Serialize)]
pub struct GradientReport<'a> {
    #[serde(flatten)]
    pub report: SimulateReport<'a>,
    pub gradient: BTreeMap<&'static str, BTreeMap<&'static str, f64>>,
    pub elasticities: BTreeMap<&'static str, f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<&'a [CheckRow]>,
}

impl<'a> GradientReport<'a> {
    pub fn new(report: SimulateReport<'a>, g: &Gradient, check: Option<&'a [CheckRow]>) -> Self {
        let gradient = g
            .derivatives
            .iter()
            .map(|(v, d)| (v.key(), d.named().into_iter().collect()))
            .collect();
        let elasticities = (0..g.derivatives.len())
            .map(|i| (g.derivatives[i].0.key(), g.elasticity(i)))
            .collect();
        GradientReport {
            report,
            gradient,
            elasticities,
            check,
        }
    }
}

/// The text table of the derivatives: one row per quantity, one column per
/// variable, then the elasticities of PL.
pub fn gradient_text(g: &Gradient) -> String {
    let mut s = String::from("design gradient at the periodic orbit (per unit of each variable):\n");
    s.push_str(&format!("  {:34}", "quantity"));
    for (v, _) in &g.derivatives {
        s.push_str(&format!(" {:>14}", format!("d/d {}", short(v.key()))));
    }
    s.push('\n');
    for (i, (name, _)) in g.values.named().iter().enumerate() {
        s.push_str(&format!("  {name:34}"));
        for (_, d) in &g.derivatives {
            s.push_str(&format!(" {:>14.6e}", d.named()[i].1));
        }
        s.push('\n');
    }
    s.push_str(&format!("  {:34}", "elasticity dln PL/dln p"));
    for i in 0..g.derivatives.len() {
        s.push_str(&format!(" {:>14.6}", g.elasticity(i)));
    }
    s.push_str(
        "\n  (peaks and mean positive power: the derivative of the discrete formula, one-sided where a sample ties)\n",
    );
    s
}

/// The text of `--check-gradient`: per variable and quantity the exact
/// derivative, the central differences and their relative differences.
pub fn check_text(rows: &[CheckRow]) -> String {
    let mut s = String::from("gradient check: exact derivative beside central differences (relative step h):\n");
    if let Some(r) = rows.first() {
        s.push_str(&format!("  {:18} {:34} {:>14}", "variable", "quantity", "exact"));
        for (h, ..) in &r.central {
            s.push_str(&format!(" {:>14} {:>9}", format!("h={h:.0e}"), "rel diff"));
        }
        s.push('\n');
    }
    for r in rows {
        s.push_str(&format!("  {:18} {:34} {:>14.6e}", r.variable.key(), r.quantity, r.exact));
        for (_, d, e) in &r.central {
            s.push_str(&format!(" {d:>14.6e} {e:>9.1e}"));
        }
        s.push('\n');
    }
    s
}

fn short(key: &str) -> &str {
    match key {
        "k_alpha_nm_per_rad" => "k_alpha",
        "k_phi_nm_per_rad" => "k_phi",
        "amplitude_deg" => "amplitude",
        "frequency_hz" => "frequency",
        other => other,
    }
}
