//! The generic constrained problem every optimizer sees.
//!
//! maximise f(x) subject to g_i(x) ≥ 0 (i = 1..m) and lower ≤ x ≤ upper.
//!
//! One call evaluates the objective and all constraints together (one wing
//! simulation yields lift and power at once). A failed evaluation (for the
//! wing: the simulation diverged or found no periodic state) is reported as
//! `Err(reason)`; optimizers treat it as an infeasible point and record the
//! reason, they never panic on it.

/// Objective and constraint values at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The objective to maximise.
    pub objective: f64,
    /// Constraint values g_i(x); the point is feasible when all are ≥ 0.
    pub constraints: Vec<f64>,
}

impl Evaluation {
    /// Largest constraint violation max(0, −g_i) (0 when feasible).
    pub fn violation(&self) -> f64 {
        self.constraints
            .iter()
            .fold(0.0_f64, |acc, &g| acc.max((-g).max(0.0)))
    }

    pub fn is_feasible(&self) -> bool {
        self.violation() == 0.0
    }
}

/// A box-bounded problem with inequality constraints, in the optimizer's
/// own coordinates (the wing problem maps its variables to [0, 1]ⁿ).
pub trait ConstrainedProblem: Sync {
    /// Number of variables n.
    fn dimension(&self) -> usize;
    /// Box bounds (lower, upper), each of length n, lower < upper.
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Number of inequality constraints m.
    fn num_constraints(&self) -> usize;
    /// Objective and constraints at `x` (inside the bounds), or why not.
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String>;
}
