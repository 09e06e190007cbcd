//! Values and first derivatives at an evaluated point, in the unit box.
//!
//! The problem's own gradients ([`Runner::gradient`]) are used where it
//! gives them, scaled by the box (∂/∂uⱼ = (uⱼ − lⱼ) ∂/∂xⱼ). What it leaves
//! out — every row when it gives none, else the constraints it does not
//! differentiate — is a forward difference with step h = [`FD_STEP`] of
//! the unit box (backward at the upper bound, and on the other side when
//! the point there fails), evaluated as one parallel batch through the
//! runner: those evaluations are in the history and in the budget. A
//! constraint the problem does not differentiate is differenced only when
//! it holds by less than [`MARGIN`] (the wing's `require_stable` is a
//! largest Floquet modulus that jumps by up to 0.1 between points 10⁻³
//! apart, where the verdict is re-solved at other step counts: its
//! difference quotients would throttle every step).

use nalgebra::DVector;

use super::super::runner::Runner;
use super::super::settings::Bounds;

/// The finite-difference step in unit coordinates.
pub const FD_STEP: f64 = 1e-5;

/// A constraint the problem does not differentiate is differenced only
/// where it holds with less than this margin (normalised units); elsewhere
/// its row is 0: the QP ignores it and the merit still rejects a step that
/// breaks it.
pub const MARGIN: f64 = 0.1;

/// A successful evaluation with its derivatives (minimisation form).
#[derive(Clone, Debug)]
pub struct Point {
    /// History index.
    pub index: usize,
    /// Unit coordinates.
    pub u: DVector<f64>,
    /// F = −f.
    pub f: f64,
    /// gᵢ.
    pub g: Vec<f64>,
    /// ∇F.
    pub df: DVector<f64>,
    /// ∇gᵢ.
    pub dg: Vec<DVector<f64>>,
}

/// Which rows need differences: the objective, then each constraint.
struct Missing {
    objective: bool,
    constraints: Vec<bool>,
}

impl Missing {
    fn any(&self) -> bool {
        self.objective || self.constraints.iter().any(|&c| c)
    }
}

/// The point of record `index` with its derivatives; `None` when it
/// failed, or a difference could not be formed (both sides failed or the
/// budget ran out).
pub fn point(runner: &Runner<'_>, bounds: &Bounds, index: usize) -> Option<Point> {
    let record = runner.record(index);
    let e = record.outcome.ok()?;
    let u = DVector::from_vec(bounds.to_unit(&record.x));
    let (n, m) = (u.len(), e.constraints.len());
    let width: Vec<f64> = (0..n).map(|j| bounds.upper[j] - bounds.lower[j]).collect();
    let scaled = |row: &[f64]| DVector::from_iterator(n, row.iter().zip(&width).map(|(d, w)| d * w));
    let mut p = Point {
        index,
        u,
        f: -e.objective,
        g: e.constraints.clone(),
        df: DVector::zeros(n),
        dg: vec![DVector::zeros(n); m],
    };
    let missing = match runner.gradient(index) {
        Some(Ok(gr)) => {
            p.df = -scaled(&gr.objective);
            for (row, out) in gr.constraints.iter().zip(&mut p.dg) {
                if let Some(r) = row {
                    *out = scaled(r);
                }
            }
            Missing {
                objective: false,
                constraints: gr
                    .constraints
                    .iter()
                    .zip(&e.constraints)
                    .map(|(row, &g)| row.is_none() && g < MARGIN)
                    .collect(),
            }
        }
        _ => Missing {
            objective: true,
            constraints: vec![true; m],
        },
    };
    if missing.any() {
        differences(runner, bounds, &mut p, &missing)?;
    }
    Some(p)
}

/// Fills the missing rows of `p` by forward differences.
fn differences(runner: &Runner<'_>, bounds: &Bounds, p: &mut Point, missing: &Missing) -> Option<()> {
    let n = p.u.len();
    let step = |j: usize, side: f64| {
        let h = if p.u[j] + FD_STEP > 1.0 { -FD_STEP } else { FD_STEP };
        side * h
    };
    let shifted = |j: usize, h: f64| {
        let mut v = p.u.clone();
        v[j] += h;
        bounds.at_unit(v.as_slice())
    };
    let mut found = runner.evaluate_batch(&(0..n).map(|j| shifted(j, step(j, 1.0))).collect::<Vec<_>>());
    let failed: Vec<usize> = (0..n)
        .filter(|&j| found[j].is_none_or(|i| runner.record(i).outcome.is_err()))
        .collect();
    if !failed.is_empty() {
        let retry: Vec<Vec<f64>> = failed.iter().map(|&j| shifted(j, step(j, -1.0))).collect();
        for (&j, i) in failed.iter().zip(runner.evaluate_batch(&retry)) {
            found[j] = i;
        }
    }
    for (j, slot) in found.iter().enumerate() {
        let r = runner.record((*slot)?);
        // The step as taken (the box maps round).
        let h = bounds.to_unit(&r.x)[j] - p.u[j];
        let e = r.outcome.ok()?;
        if h == 0.0 {
            return None;
        }
        if missing.objective {
            p.df[j] = (-e.objective - p.f) / h;
        }
        for (i, _) in missing.constraints.iter().enumerate().filter(|(_, &c)| c) {
            p.dg[i][j] = (e.constraints[i] - p.g[i]) / h;
        }
    }
    Some(())
}
