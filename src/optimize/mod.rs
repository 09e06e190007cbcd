//! Constrained optimizers over a generic [`ConstrainedProblem`].

pub mod problem;

pub use problem::{ConstrainedProblem, Evaluation};
