//! Constrained optimizers over a generic [`ConstrainedProblem`].
//!
//! maximise f(x) subject to gᵢ(x) ≥ 0 and l ≤ x ≤ u, by one of the
//! [`Method`]s. Each method is a [`Solver`]; one [`Runner`] drives it and
//! owns the budget, the memo of evaluated points and the observers (which
//! may stop the run). See `docs/optimizers.md` for the design notes.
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
pub mod cec2006;
pub mod failure;
pub mod global;
pub mod hybrid;
pub mod kkt;
pub mod nelder_mead;
pub mod penalty;
pub mod problem;
pub mod pso;
pub mod runner;
mod select;
pub mod settings;
pub mod sqp;
pub mod surrogate;
pub mod test_problems;

pub use failure::Failure;
pub use global::GlobalSolver;
pub use hybrid::HybridSolver;
pub use kkt::Kkt;
pub use nelder_mead::NelderMeadSolver;
pub use problem::{ConstrainedProblem, Evaluation, Gradients};
pub use pso::PsoSolver;
pub use runner::{Alternative, Observer, OptResult, Record, Runner, Solver};
pub use settings::{Bounds, Method, OptError, Settings, StopReason};
pub use sqp::SqpSolver;
pub use surrogate::SurrogateSolver;

use std::ops::ControlFlow;

/// The solver of `settings.method`.
pub fn solver_for(settings: &Settings) -> Box<dyn Solver> {
    match settings.method {
        Method::NelderMead => Box::new(NelderMeadSolver),
        Method::Pso => Box::new(PsoSolver::default()),
        Method::Surrogate => Box::new(SurrogateSolver::default()),
        Method::Hybrid => Box::new(HybridSolver),
        Method::Global => Box::new(GlobalSolver),
        Method::Sqp => Box::new(SqpSolver),
    }
}

/// [`optimize`] with an observer that can stop the run: it is called once
/// per finished evaluation (from the thread that made it), and when it
/// returns `ControlFlow::Break` no new point is started, the evaluations in
/// flight finish, and the result reports [`StopReason::Interrupted`] with
/// every finished evaluation.
pub fn optimize_until<P: ConstrainedProblem + ?Sized>(
    problem: &P,
    settings: &Settings,
    observer: &(dyn Fn(&Record) -> ControlFlow<()> + Sync),
) -> Result<OptResult, OptError> {
    Runner::new(problem, settings)?.observe(observer).run()
}

/// Optimises `problem` with `settings` (the convenience entry; see
/// `optimize::Runner` for observers that can stop the run).
///
/// `observer` is called once per finished evaluation (e.g. to drive a
/// progress bar). Errors are bad settings or problem definitions, or an
/// internal solver error; failed evaluations are recorded in the history,
/// never returned as errors.
pub fn optimize<P: ConstrainedProblem + ?Sized>(
    problem: &P,
    settings: &Settings,
    observer: Option<&(dyn Fn(&Record) + Sync)>,
) -> Result<OptResult, OptError> {
    let runner = Runner::new(problem, settings)?;
    match observer {
        Some(obs) => {
            let continuing = |r: &Record| {
                obs(r);
                ControlFlow::Continue(())
            };
            runner.observe(&continuing).run()
        }
        None => runner.run(),
    }
}
