//! The trust-region SQP subproblem, a second-order cone program for Clarabel.
//!
//! In the step d = x − x_k (minimisation form, F = −f):
//!
//! minimise   ½ dᵀBd + ∇Fᵀd
//! subject to cᵢ + aᵢᵀd ≥ bᵢ          (linearised constraints, bᵢ a margin)
//!            l − x_k ≤ d ≤ u − x_k    (the box)
//!            ‖d‖ ≤ Δ                  (trust region, a second-order cone)
//!
//! with B ⪰ 0. In Clarabel's form Ax + s = b, s ∈ K: the inequality and box
//! rows go to the nonnegative cone, and the trust region is the cone
//! s = (Δ, d) ∈ SOC(n+1): one row with zero A and b = Δ, then −I rows with
//! b = 0. If the linearised constraints miss the trust region (Clarabel
//! reports primal infeasibility) a restoration step is taken instead: the LP
//!
//! minimise Σ tᵢ  s.t.  cᵢ + aᵢᵀd + tᵢ ≥ 0, t ≥ 0, box, ‖d‖ ≤ Δ,
//!
//! gives the least l1 linearised violation t*, and the QP above is solved
//! again with the constraints relaxed by t* (as COBYLA does), so the step
//! also improves the objective among least-violation steps.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

/// Linearised data of the subproblem.
pub struct Subproblem<'a> {
    /// B ⪰ 0 (n × n).
    pub hessian: &'a DMatrix<f64>,
    /// ∇F.
    pub gradient: &'a DVector<f64>,
    /// cᵢ (constraint values at x_k) and aᵢ (their gradients).
    pub values: &'a [f64],
    pub gradients: &'a [DVector<f64>],
    /// Margins bᵢ ≥ 0 demanded of feasible linearised constraints.
    pub margins: &'a [f64],
    /// Box of d.
    pub lo: &'a DVector<f64>,
    pub hi: &'a DVector<f64>,
    pub delta: f64,
    /// Clarabel's gap and feasibility tolerances ([`DEFAULT_TOL`], 10⁻⁸,
    /// for the surrogate's models; sqp, with exact derivatives, asks for
    /// more).
    pub tol: f64,
}

/// Clarabel's own default gap and feasibility tolerance.
pub const DEFAULT_TOL: f64 = 1e-8;

/// A subproblem solution.
pub struct Step {
    pub d: DVector<f64>,
    /// Multipliers λᵢ ≥ 0 of the linearised constraints.
    pub multipliers: Vec<f64>,
    /// True if this is a restoration step.
    pub restoration: bool,
}

enum Outcome {
    Solved(Vec<f64>, Vec<f64>),
    Infeasible,
    Failed,
}

/// Dense → CSC, optionally keeping only the upper triangle.
fn csc(m: &DMatrix<f64>, upper: bool) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..cols {
        for i in 0..rows {
            let v = m[(i, j)];
            if v != 0.0 && (!upper || i <= j) {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// Solves min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ (R₊^k × SOC(n+1)).
fn solve_conic(
    p: &DMatrix<f64>,
    q: &[f64],
    a: &DMatrix<f64>,
    b: &[f64],
    nonneg: usize,
    soc: usize,
    tol: f64,
) -> Outcome {
    let cones = [
        SupportedConeT::NonnegativeConeT(nonneg),
        SupportedConeT::SecondOrderConeT(soc),
    ];
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        tol_feas: tol,
        ..DefaultSettings::default()
    };
    let Ok(mut solver) = DefaultSolver::new(&csc(p, true), q, &csc(a, false), b, &cones, settings)
    else {
        return Outcome::Failed;
    };
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved
            if sol.x.iter().all(|v| v.is_finite()) =>
        {
            Outcome::Solved(sol.x.clone(), sol.z.clone())
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Outcome::Infeasible
        }
        _ => Outcome::Failed,
    }
}

impl Subproblem<'_> {
    fn n(&self) -> usize {
        self.gradient.len()
    }

    fn m(&self) -> usize {
        self.values.len()
    }

    /// Rows of the constraints, box and trust region for variables (d, t)
    /// with `extra` trailing variables t (zero columns here).
    fn rows(&self, extra: usize, rhs: &[f64]) -> (DMatrix<f64>, Vec<f64>) {
        let (n, m) = (self.n(), self.m());
        let rows = m + 2 * n + 1 + n;
        let mut a = DMatrix::zeros(rows, n + extra);
        let mut b = vec![0.0; rows];
        for i in 0..m {
            for k in 0..n {
                a[(i, k)] = -self.gradients[i][k];
            }
            b[i] = rhs[i];
        }
        for k in 0..n {
            a[(m + k, k)] = 1.0;
            b[m + k] = self.hi[k].max(0.0);
            a[(m + n + k, k)] = -1.0;
            b[m + n + k] = (-self.lo[k]).max(0.0);
        }
        b[m + 2 * n] = self.delta;
        for k in 0..n {
            a[(m + 2 * n + 1 + k, k)] = -1.0;
        }
        (a, b)
    }

    fn qp(&self, relax: &[f64]) -> Outcome {
        let rhs: Vec<f64> = (0..self.m())
            .map(|i| self.values[i] - self.margins[i] + relax[i])
            .collect();
        let (a, b) = self.rows(0, &rhs);
        solve_conic(
            self.hessian,
            self.gradient.as_slice(),
            &a,
            &b,
            self.m() + 2 * self.n(),
            self.n() + 1,
            self.tol,
        )
    }

    /// Least l1 linearised violation t* within the trust region, and the
    /// restoring step.
    fn restoration(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let (n, m) = (self.n(), self.m());
        let (a0, b0) = self.rows(m, self.values);
        // Insert m rows −t ≤ 0 after the constraint rows; add −t to them.
        let rows = a0.nrows() + m;
        let mut a = DMatrix::zeros(rows, n + m);
        let mut b = vec![0.0; rows];
        for i in 0..m {
            a.row_mut(i).copy_from(&a0.row(i));
            a[(i, n + i)] = -1.0;
            b[i] = b0[i];
            a[(m + i, n + i)] = -1.0;
        }
        for r in m..a0.nrows() {
            a.row_mut(r + m).copy_from(&a0.row(r));
            b[r + m] = b0[r];
        }
        let mut q = vec![0.0; n + m];
        q[n..].iter_mut().for_each(|v| *v = 1.0);
        match solve_conic(
            &DMatrix::zeros(n + m, n + m),
            &q,
            &a,
            &b,
            2 * m + 2 * n,
            n + 1,
            self.tol,
        ) {
            Outcome::Solved(x, _) => {
                Some((x[n..].iter().map(|t| t.max(0.0)).collect(), x[..n].to_vec()))
            }
            _ => None,
        }
    }

    /// Solves the subproblem; `None` on numerical failure.
    pub fn solve(&self) -> Option<Step> {
        let m = self.m();
        let step = |x: Vec<f64>, z: Vec<f64>, restoration| Step {
            d: DVector::from_vec(x),
            multipliers: z[..m].iter().map(|v| v.max(0.0)).collect(),
            restoration,
        };
        match self.qp(&vec![0.0; m]) {
            Outcome::Solved(x, z) => Some(step(x, z, false)),
            Outcome::Failed => None,
            Outcome::Infeasible => {
                let (t, d) = self.restoration()?;
                // Relax by t* and the margins, plus slack for the solver's
                // tolerances; fall back to the pure restoration step.
                let relax: Vec<f64> = t
                    .iter()
                    .zip(self.margins.iter().zip(self.values))
                    .map(|(t, (b, c))| t * (1.0 + 1e-6) + b + 1e-7 * (1.0 + c.abs()))
                    .collect();
                match self.qp(&relax) {
                    Outcome::Solved(x, z) => Some(step(x, z, true)),
                    _ => Some(step(d, vec![0.0; m], true)),
                }
            }
        }
    }
}

/// Projection of a symmetric matrix onto the PSD cone (negative
/// eigenvalues set to zero); zero (no curvature) when the eigenvalues
/// cannot be computed ([`crate::linalg::symmetric_eigen`]).
pub fn project_psd(h: &DMatrix<f64>) -> DMatrix<f64> {
    let sym = 0.5 * (h + h.transpose());
    let Some(eig) = crate::linalg::symmetric_eigen(&sym) else {
        return DMatrix::zeros(sym.nrows(), sym.ncols());
    };
    let lam = eig.eigenvalues.map(|v| v.max(0.0));
    let v = &eig.eigenvectors;
    let out = v * DMatrix::from_diagonal(&lam) * v.transpose();
    0.5 * (&out + out.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Q diag(2, −1) Qᵀ projects to Q diag(2, 0) Qᵀ (Q a rotation); a
    /// non-finite matrix to zero.
    #[test]
    fn the_psd_projection_drops_the_negative_eigenvalue() {
        let t = 0.3_f64;
        let q = DMatrix::from_row_slice(2, 2, &[t.cos(), -t.sin(), t.sin(), t.cos()]);
        let h = &q * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, -1.0])) * q.transpose();
        let want = &q * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, 0.0])) * q.transpose();
        assert!((project_psd(&h) - want).amax() < 1e-14);
        let mut bad = h.clone();
        bad[(0, 1)] = f64::NAN;
        assert_eq!(project_psd(&bad), DMatrix::zeros(2, 2));
    }
}
