//! The wing design problem: the `[optimize]` schema and (phase 2) the
//! [`ConstrainedProblem`](crate::optimize::ConstrainedProblem) that runs it.

pub mod spec;

pub use spec::{
    DesignVariable, Objective, OptimizeSpec, PowerMeasure, Scale, VariableSpec, Vehicle, METHODS,
};
