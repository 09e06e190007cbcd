//! The generic constrained problem every optimizer sees.
//!
//! maximise f(x) subject to g_i(x) ≥ 0 (i = 1..m) and lower ≤ x ≤ upper.
//!
//! One call evaluates the objective and all constraints together (one wing
//! simulation yields lift and power at once). A failed evaluation (for the
//! wing: the simulation diverged or found no periodic state) is reported as
//! `Err(Self::Error)`; optimizers treat it as an infeasible point and keep
//! the error's text (its `Display`) in the history, they never panic on it.

use std::fmt::Display;

use super::failure::Failure;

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

    /// True when every constraint holds (violation exactly 0).
    pub fn is_feasible(&self) -> bool {
        self.violation() == 0.0
    }
}

/// The gradients of the objective and of each constraint at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradients {
    /// ∇f, of length n.
    pub objective: Vec<f64>,
    /// ∇g_i, m rows of length n; `None` for a constraint the problem does
    /// not differentiate (a method that needs it differences
    /// [`ConstrainedProblem::evaluate`]).
    pub constraints: Vec<Option<Vec<f64>>>,
}

/// A box-bounded problem with inequality constraints, in the optimizer's
/// own coordinates (the wing problem maps its variables to [0, 1]ⁿ).
pub trait ConstrainedProblem: Sync {
    /// Why an evaluation failed; recorded by its `Display` text.
    type Error: Display;
    /// Number of variables n.
    fn dimension(&self) -> usize;
    /// Box bounds (lower, upper), each of length n, lower < upper.
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Number of inequality constraints m.
    fn num_constraints(&self) -> usize;
    /// Objective and constraints at `x` (inside the bounds), or why not.
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, Self::Error>;
    /// The gradients at `x`, when the problem supplies them; the default
    /// supplies none (`None`), and a method that needs them differences
    /// [`ConstrainedProblem::evaluate`].
    fn gradient(&self, _x: &[f64]) -> Option<Result<Gradients, Self::Error>> {
        None
    }
}

/// The object-safe view the runner keeps of any [`ConstrainedProblem`]:
/// the same calls, with the error turned into a [`Failure`].
pub(crate) trait DynProblem: Sync {
    fn dimension(&self) -> usize;
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    fn num_constraints(&self) -> usize;
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, Failure>;
    fn gradient(&self, x: &[f64]) -> Option<Result<Gradients, Failure>>;
}

/// Wraps a (possibly unsized) problem as a [`DynProblem`].
pub(crate) struct Erased<'a, P: ?Sized>(pub &'a P);

impl<P: ConstrainedProblem + ?Sized> DynProblem for Erased<'_, P> {
    fn dimension(&self) -> usize {
        self.0.dimension()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.0.bounds()
    }
    fn num_constraints(&self) -> usize {
        self.0.num_constraints()
    }
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, Failure> {
        self.0
            .evaluate(x)
            .map_err(|e| Failure::Problem(e.to_string()))
    }
    fn gradient(&self, x: &[f64]) -> Option<Result<Gradients, Failure>> {
        self.0
            .gradient(x)
            .map(|g| g.map_err(|e| Failure::Problem(e.to_string())))
    }
}
