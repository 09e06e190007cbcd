//! One error type for library users: every fallible entry point's error
//! converts into [`Error`], so a program can use `?` throughout.

use crate::design::DesignError;
use crate::optimize::OptError;
use crate::params::ParamError;
use crate::problem::ProblemError;
use crate::simulate::SimError;

/// Any error of the library's entry points.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A problem file (or an override) was rejected.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// A parameter outside its allowed range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A simulation produced no result.
    #[error(transparent)]
    Simulation(#[from] SimError),
    /// The design problem could not be set up.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// No design gradient at the periodic orbit.
    #[error(transparent)]
    Gradient(#[from] crate::design::GradientError),
    /// Bad optimizer settings or an internal solver error.
    #[error(transparent)]
    Optimizer(#[from] OptError),
}
