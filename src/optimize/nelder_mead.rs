//! Nelder–Mead on the exact penalty, with restarts.
//!
//! argmin's `NelderMead` (Vec<f64> parameters) minimises the finite merit
//! φ_μ of [`penalty`](super::penalty) through [`PenaltyCost`]. A run starts
//! with the simplex {x₀, x₀ + r eᵢ} (steps flipped to −r at an upper bound)
//! and ends when the standard deviation of the vertex costs drops below
//! `tol · (1 + |φ(x₀)|)`. Each restart starts from the best merit point so
//! far with half the previous step, which repairs collapsed simplices (the
//! penalty kink on active constraints). The run stops on the budget, when a
//! restart improves the merit by less than the tolerance (`Converged`), or
//! when the step falls below `tol · max range` (`Tolerance`).

use argmin::core::Executor;
use argmin::solver::neldermead::NelderMead;

use super::argmin_bridge::{Guarded, PenaltyCost};
use super::evaluator::Evaluator;
use super::penalty::{Penalty, COST_CAP};
use super::select::argmin;
use super::settings::{OptError, Settings, StopReason};

/// Index of the best merit point in the history.
pub(crate) fn best_merit(eval: &Evaluator<'_>, penalty: Penalty) -> Option<(usize, f64)> {
    eval.with_history(|h| argmin(h, |r| Some(penalty.cost(&r.outcome))))
}

pub(crate) fn run(eval: &Evaluator<'_>, settings: &Settings) -> Result<StopReason, OptError> {
    let bounds = eval.bounds().clone();
    let penalty = Penalty {
        mu: settings.penalty,
    };
    let mut x = settings.start_point(&bounds);
    let mut step = settings.radius(&bounds);
    let min_step = settings.tol * bounds.max_range();
    let mut previous = f64::INFINITY;
    loop {
        if eval.exhausted() {
            return Ok(StopReason::Budget);
        }
        if step < min_step {
            return Ok(StopReason::Tolerance);
        }
        let simplex: Vec<Vec<f64>> = std::iter::once(x.clone())
            .chain((0..x.len()).map(|i| {
                let mut v = x.clone();
                v[i] += if v[i] + step <= bounds.upper[i] {
                    step
                } else {
                    -step
                };
                v
            }))
            .collect();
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
        if previous - value <= settings.tol * (1.0 + value.abs()) {
            return Ok(StopReason::Converged);
        }
        previous = value;
        x = eval.record(best).x;
        step *= 0.5;
    }
}
