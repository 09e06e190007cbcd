//! Glue between the runner and argmin: a penalised cost function and a
//! solver wrapper that stops when the budget is spent.
//!
//! The cost of x is φ_μ(P(x)) + μ·‖x − P(x)‖₁ with P the projection onto
//! the box: the problem is only evaluated inside the box (memoised on P(x))
//! and the extra term pulls simplex vertices back into it. When the budget
//! is spent no new point is evaluated: the cost becomes [`FAILURE_COST`]
//! and [`Guarded`] ends the run at the end of the iteration.

use argmin::core::{
    CostFunction, Error, Problem, Solver, State, SyncAlias, TerminationReason, TerminationStatus,
    KV,
};

use super::penalty::{Penalty, FAILURE_COST};
use super::runner::Runner;

/// Text of the termination reason set by [`Guarded`].
pub(crate) const BUDGET_EXIT: &str = "evaluation budget spent";
/// Text of the termination reason of an idle iteration ([`Guarded::idle_stop`]).
pub(crate) const IDLE_EXIT: &str = "an iteration evaluated no new point";

/// φ_μ through the runner, as an argmin cost function.
pub(crate) struct PenaltyCost<'e, 'a> {
    pub eval: &'e Runner<'a>,
    pub penalty: Penalty,
}

impl PenaltyCost<'_, '_> {
    fn outside(&self, x: &[f64]) -> f64 {
        let b = self.eval.bounds();
        x.iter()
            .zip(b.lower.iter().zip(&b.upper))
            .map(|(&v, (&l, &u))| (l - v).max(0.0) + (v - u).max(0.0))
            .sum::<f64>()
    }

    fn cost_of(&self, x: &[f64], index: Option<usize>) -> f64 {
        match index {
            None => FAILURE_COST,
            Some(i) => {
                let c = self.eval.with_history(|h| self.penalty.cost(&h[i].outcome));
                let out = self.outside(x);
                if c >= FAILURE_COST || !out.is_finite() {
                    FAILURE_COST
                } else {
                    (c + self.penalty.mu * out).min(FAILURE_COST)
                }
            }
        }
    }
}

impl CostFunction for PenaltyCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.cost_of(x, self.eval.evaluate(x)))
    }

    /// A whole swarm goes to the runner at once, which evaluates the
    /// new points in parallel (rayon) and records them in input order.
    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + SyncAlias,
        f64: argmin::core::SendAlias,
        Self: SyncAlias,
    {
        let xs: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        let idx = self.eval.evaluate_batch(&xs);
        Ok(xs
            .iter()
            .zip(idx)
            .map(|(x, i)| self.cost_of(x, i))
            .collect())
    }
}

/// Wraps an argmin solver and terminates it once the budget is spent
/// (and, with `idle_stop`, after an iteration that evaluated no new point).
pub(crate) struct Guarded<'e, 'a, S> {
    pub inner: S,
    pub eval: &'e Runner<'a>,
    /// Evaluations used when last checked, when idle iterations stop the
    /// run (PSO: a swarm whose particles all sit on evaluated points).
    pub idle_stop: Option<usize>,
}

impl<O, I: State, S: Solver<O, I>> Solver<O, I> for Guarded<'_, '_, S> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn init(&mut self, problem: &mut Problem<O>, state: I) -> Result<(I, Option<KV>), Error> {
        self.inner.init(problem, state)
    }

    fn next_iter(&mut self, problem: &mut Problem<O>, state: I) -> Result<(I, Option<KV>), Error> {
        self.inner.next_iter(problem, state)
    }

    fn terminate(&mut self, state: &I) -> TerminationStatus {
        if self.eval.exhausted() {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(
                BUDGET_EXIT.into(),
            ));
        }
        if let Some(last) = self.idle_stop.as_mut() {
            let used = self.eval.used();
            if used == *last {
                return TerminationStatus::Terminated(TerminationReason::SolverExit(
                    IDLE_EXIT.into(),
                ));
            }
            *last = used;
        }
        self.inner.terminate(state)
    }
}
