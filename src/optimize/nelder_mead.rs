//! Nelder–Mead on the exact penalty, with restarts.
//!
//! argmin's `NelderMead` (`Vec<f64>` parameters) minimises the finite merit
//! φ_μ of [`penalty`](super::penalty) through `PenaltyCost`. A run starts
//! with the simplex {x₀, x₀ + r eᵢ} (steps flipped to −r at an upper bound)
//! and ends when the standard deviation of the vertex costs drops below
//! `tol · (1 + |φ(x₀)|)`. Each restart starts from the best merit point so
//! far with half the previous step, which repairs collapsed simplices (the
//! penalty kink on active constraints). The run stops on the budget, when a
//! restart improves the merit by less than the tolerance (`Converged`),
//! when the step falls below `tol · max range` (`Tolerance`), or when a
//! restart finds no new point (`Stalled`). Restart steps alternate in sign;
//! while every evaluation so far failed, restarts double the step instead
//! (up to half the box) to search for a working region.

use argmin::core::Executor;
use argmin::solver::neldermead::NelderMead;

use super::argmin_bridge::{Guarded, PenaltyCost};
use super::penalty::{Penalty, COST_CAP, FAILURE_COST};
use super::runner::{Runner, Solver};
use super::select::argmin;
use super::settings::{OptError, Settings, StopReason};

/// Index of the best merit point in the history.
pub(crate) fn best_merit(eval: &Runner<'_>, penalty: Penalty) -> Option<(usize, f64)> {
    eval.with_history(|h| argmin(h, |r| Some(penalty.cost(&r.outcome))))
}

/// Method `nelder-mead` (see the module docs).
#[derive(Clone, Copy, Debug, Default)]
pub struct NelderMeadSolver;

impl Solver for NelderMeadSolver {
    fn run(&mut self, runner: &Runner<'_>) -> Result<StopReason, OptError> {
        run(runner, runner.settings())
    }
}

fn run(eval: &Runner<'_>, settings: &Settings) -> Result<StopReason, OptError> {
    let bounds = eval.bounds().clone();
    let penalty = Penalty {
        mu: settings.penalty,
    };
    let mut x = settings.start_point(&bounds);
    let mut step = settings.radius(&bounds);
    let min_step = settings.tol * bounds.max_range();
    let mut previous = f64::INFINITY;
    let mut restart = 0_usize;
    loop {
        if eval.exhausted() {
            return Ok(StopReason::Budget);
        }
        if step < min_step {
            return Ok(StopReason::Tolerance);
        }
        // Steps alternate in sign between restarts (flipped at a bound).
        let signed = if restart.is_multiple_of(2) {
            step
        } else {
            -step
        };
        let simplex: Vec<Vec<f64>> = std::iter::once(x.clone())
            .chain((0..x.len()).map(|i| {
                let mut v = x.clone();
                let inside = (bounds.lower[i]..=bounds.upper[i]).contains(&(v[i] + signed));
                v[i] += if inside { signed } else { -signed };
                v
            }))
            .collect();
        let used = eval.used();
        let Some(i0) = eval.evaluate(&x) else {
            return Ok(StopReason::Budget);
        };
        let c0 = penalty.cost(&eval.record(i0).outcome);
        let scale = if c0 < COST_CAP { 1.0 + c0.abs() } else { 1.0 };
        let cost = PenaltyCost { eval, penalty };
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(settings.tol * scale)
            .map_err(|e| OptError::Solver(e.to_string()))?;
        Executor::new(
            cost,
            Guarded {
                inner: solver,
                eval,
                idle_stop: None,
            },
        )
        .configure(|s| s.max_iters(eval.budget() as u64))
        .ctrlc(false)
        .run()
        .map_err(|e| OptError::Solver(e.to_string()))?;
        let Some((best, value)) = best_merit(eval, penalty) else {
            return Ok(StopReason::Stalled);
        };
        if eval.exhausted() {
            return Ok(StopReason::Budget);
        }
        if eval.used() == used {
            return Ok(StopReason::Stalled);
        }
        // Only failures so far: search wider instead of finer.
        let failed = value >= FAILURE_COST;
        if !failed && previous - value <= settings.tol * (1.0 + value.abs()) {
            return Ok(StopReason::Converged);
        }
        previous = value;
        x = eval.record(best).x;
        step = if failed {
            (2.0 * step).min(0.5 * bounds.min_range())
        } else {
            0.5 * step
        };
        restart += 1;
    }
}
