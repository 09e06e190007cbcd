//! The wing design problem: the `[optimize]`/`[vehicle]` schema and the
//! [`ConstrainedProblem`](crate::optimize::ConstrainedProblem) that runs it.

pub mod analysis;
pub mod gradient;
pub mod problem;
pub mod spec;
mod unit_gradient;

pub use analysis::{BetterStep, OnBound, Sensitivity};
pub use gradient::{
    check_gradient, simulate_with_gradient, CheckRow, Gradient, GradientError, Quantities,
};
pub use problem::{Constraint, DesignError, DriverPeaks, EvalError, RunChoice, WingDesign};
pub use spec::{
    DesignVariable, Objective, OptimizeSpec, PowerMeasure, Scale, UnresolvedVerdict,
    VariableSpec, Vehicle, BUDGET_RULE, INTEGER_RULES, SEED_RULE,
};
