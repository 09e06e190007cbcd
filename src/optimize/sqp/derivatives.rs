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

use nalgebra::{DMatrix, DVector};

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

/// The point of record `index` with its derivatives, a constraint the
/// problem does not differentiate differenced where it holds by less than
/// `margin` (the method's [`MARGIN`]; 0: only where it is violated);
/// `None` when it failed, or a difference could not be formed (both
/// sides failed or the budget ran out).
pub fn point(runner: &Runner<'_>, bounds: &Bounds, index: usize, margin: f64) -> Option<Point> {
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
                    .map(|(row, &g)| row.is_none() && g < margin)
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

/// The step (unit box) of the gradient differences of [`hessians`].
pub const HESSIAN_STEP: f64 = 1e-3;

/// Second derivatives at `p` by forward differences of the problem's own
/// gradients, step [`HESSIAN_STEP`] (backward at the upper bound), one
/// parallel batch of n evaluations through the runner: the Hessian of F
/// and of every gᵢ the problem differentiates (zero for the others).
/// `None` when the problem gives no gradient, a shifted point fails or the
/// budget runs out.
pub fn hessians(
    runner: &Runner<'_>,
    bounds: &Bounds,
    p: &Point,
) -> Option<(DMatrix<f64>, Vec<DMatrix<f64>>)> {
    let (n, m) = (p.u.len(), p.g.len());
    let width: Vec<f64> = (0..n).map(|j| bounds.upper[j] - bounds.lower[j]).collect();
    let scaled = |row: &[f64]| DVector::from_iterator(n, row.iter().zip(&width).map(|(d, w)| d * w));
    let shifted: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let mut v = p.u.clone();
            v[j] += if p.u[j] + HESSIAN_STEP > 1.0 { -HESSIAN_STEP } else { HESSIAN_STEP };
            bounds.at_unit(v.as_slice())
        })
        .collect();
    let found = runner.evaluate_batch(&shifted);
    let mut hf = DMatrix::zeros(n, n);
    let mut hg = vec![DMatrix::zeros(n, n); m];
    for (j, slot) in found.iter().enumerate() {
        let i = (*slot)?;
        let h = bounds.to_unit(&runner.record(i).x)[j] - p.u[j];
        let gr = runner.gradient(i)?.ok()?;
        if h == 0.0 {
            return None;
        }
        hf.set_column(j, &((-scaled(&gr.objective) - &p.df) / h));
        for ((row, out), base) in gr.constraints.iter().zip(&mut hg).zip(&p.dg) {
            if let Some(r) = row {
                out.set_column(j, &((scaled(r) - base) / h));
            }
        }
    }
    let sym = |a: DMatrix<f64>| 0.5 * (&a + a.transpose());
    Some((sym(hf), hg.into_iter().map(sym).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::settings::Settings;
    use crate::optimize::test_problems::analytic;

    /// HS18 (f = x₁²/100 + x₂², g₁ = x₁x₂ − 25, g₂ = x₁² + x₂² − 25) has
    /// constant Hessians, so differences of its exact gradients give them
    /// to rounding: in the unit box of [2, 50] × [0, 50],
    /// ∂²/∂uᵢ∂uⱼ = wᵢwⱼ ∂²/∂xᵢ∂xⱼ with w = (48, 50), and H_F = diag(0.02, 2)
    /// (F = f), H_g₁ = [[0, 1], [1, 0]], H_g₂ = diag(2, 2).
    #[test]
    fn gradient_differences_give_the_hessians_of_a_quadratic() {
        let p = &analytic()[0];
        let runner = Runner::new(p, &Settings::default()).expect("valid");
        let i = runner.evaluate(&[10.0, 5.0]).expect("budget");
        let bounds = runner.bounds().clone();
        let x = point(&runner, &bounds, i, MARGIN).expect("a point");
        let (hf, hg) = hessians(&runner, &bounds, &x).expect("hessians");
        let w = [48.0, 50.0];
        let f = DMatrix::from_row_slice(2, 2, &[0.02 * w[0] * w[0], 0.0, 0.0, 2.0 * w[1] * w[1]]);
        let g = DMatrix::from_row_slice(2, 2, &[0.0, w[0] * w[1], w[0] * w[1], 0.0]);
        // Measured: agreement to ~1e-12 of the largest entry.
        assert!((&hf - &f).amax() <= 1e-8 * f.amax(), "{hf} vs {f}");
        assert!((&hg[0] - &g).amax() <= 1e-8 * g.amax(), "{} vs {g}", hg[0]);
        let g2 = DMatrix::from_row_slice(2, 2, &[2.0 * w[0] * w[0], 0.0, 0.0, 2.0 * w[1] * w[1]]);
        assert!((&hg[1] - &g2).amax() <= 1e-8 * g2.amax(), "{} vs {g2}", hg[1]);
        assert_eq!(runner.used(), 3, "one evaluation per variable");
    }
}
