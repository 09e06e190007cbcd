//! Constrained optimizers over a generic [`ConstrainedProblem`].
//!
//! maximise f(x) subject to gᵢ(x) ≥ 0 and l ≤ x ≤ u, by one of four
//! [`Method`]s, through one memoising, budgeted, thread-safe
//! [`evaluator`]. See `docs/optimizers.md` for the design notes.
//!
//! ```
//! use flapopt::optimize::{optimize, test_problems, Method, Settings};
//! let p = test_problems::hs21();
//! let s = Settings { method: Method::Surrogate, budget: 60, start: Some(p.start.clone()), ..Settings::default() };
//! let r = optimize(&p, &s, None).unwrap();
//! let best = r.best_record().unwrap();
//! assert!(p.solved(best.objective().unwrap(), 1e-4));
//! ```

mod argmin_bridge;
pub mod evaluator;
pub mod hybrid;
pub mod nelder_mead;
pub mod penalty;
pub mod problem;
pub mod pso;
mod select;
pub mod settings;
pub mod surrogate;
pub mod test_problems;

pub use evaluator::{OptResult, Record};
pub use problem::{ConstrainedProblem, Evaluation};
pub use settings::{Method, OptError, Settings, StopReason};

use evaluator::Evaluator;

/// Optimises `problem` with `settings`.
///
/// `observer` is called after every new (non-memoised) evaluation, in
/// history order (e.g. to drive a progress bar). Errors are bad settings or
/// problem definitions, or an internal solver error; failed evaluations are
/// recorded in the history, never returned as errors.
pub fn optimize(
    problem: &dyn ConstrainedProblem,
    settings: &Settings,
    observer: Option<&(dyn Fn(&Record) + Sync)>,
) -> Result<OptResult, OptError> {
    let bounds = settings.validate(problem)?;
    let eval = Evaluator::new(problem, bounds, settings.budget, observer);
    let stop = match settings.method {
        Method::NelderMead => nelder_mead::run(&eval, settings)?,
        Method::Pso => pso::run(&eval, settings, settings.budget)?,
        Method::Surrogate => surrogate::run(&eval, settings)?,
        Method::Hybrid => hybrid::run(&eval, settings)?,
    };
    Ok(eval.into_result(settings.method, stop))
}
