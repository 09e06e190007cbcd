//! Particle swarm on the exact penalty.
//!
//! argmin's `ParticleSwarm` (standard PSO with inertia 1/(2 ln 2) and
//! acceleration factors ½ + ln 2) over the box, minimising φ_μ of
//! [`penalty`](super::penalty). The swarm of s particles is evaluated as one
//! batch per iteration, in parallel (rayon, through the runner). Points
//! are memoised, so a swarm whose particles all sit on evaluated points
//! (collapsed, e.g. clamped onto a bound) evaluates nothing: such an
//! iteration ends the swarm, and the remaining budget goes to a fresh swarm
//! (seed + k for the k-th restart). A budget B allows ⌊B'/s⌋ − 1
//! iterations after the initial swarm of each restart (B' the budget left).
//! The run reports `Budget` when the budget is spent and `Collapsed` when a
//! fresh swarm evaluates no new point. The random generator is
//! `StdRng::seed_from_u64(seed + k)`, so runs
//! are reproducible. The start point is not used.

use argmin::core::Executor;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::rngs::StdRng;
use rand::SeedableRng;

use super::argmin_bridge::{Guarded, PenaltyCost};
use super::penalty::Penalty;
use super::runner::{Runner, Solver};
use super::settings::{OptError, Settings, StopReason};

/// Default swarm size max(10, 5n).
pub(crate) fn swarm_size(settings: &Settings, n: usize) -> usize {
    settings.swarm_size.unwrap_or((5 * n).max(10))
}

/// Method `pso`: spends `budget` evaluations (default: the run's budget).
#[derive(Clone, Copy, Debug, Default)]
pub struct PsoSolver {
    pub budget: Option<usize>,
}

impl Solver for PsoSolver {
    fn run(&mut self, runner: &Runner<'_>) -> Result<StopReason, OptError> {
        run(
            runner,
            runner.settings(),
            self.budget.unwrap_or(runner.budget()),
        )
    }
}

/// Runs PSO spending at most `budget` evaluations, restarting a collapsed
/// swarm (see the module docs).
fn run(eval: &Runner<'_>, settings: &Settings, budget: usize) -> Result<StopReason, OptError> {
    let start = eval.used();
    for restart in 0_u64.. {
        let spent = eval.used() - start;
        if spent >= budget || eval.exhausted() {
            break;
        }
        let before = eval.used();
        swarm(eval, settings, budget - spent, settings.seed.wrapping_add(restart))?;
        if eval.used() == before {
            return Ok(StopReason::Collapsed);
        }
    }
    Ok(StopReason::Budget)
}

/// One swarm with `budget` evaluations, ended early by an iteration that
/// evaluated no new point.
fn swarm(eval: &Runner<'_>, settings: &Settings, budget: usize, seed: u64) -> Result<(), OptError> {
    let bounds = eval.bounds();
    let particles = swarm_size(settings, bounds.dim()).min(budget).max(1);
    let iters = (budget / particles).saturating_sub(1) as u64;
    let solver = ParticleSwarm::new((bounds.lower.clone(), bounds.upper.clone()), particles)
        .with_rng_generator(StdRng::seed_from_u64(seed));
    let cost = PenaltyCost {
        eval,
        penalty: Penalty {
            mu: settings.penalty,
        },
    };
    Executor::new(
        cost,
        Guarded {
            inner: solver,
            eval,
            idle_stop: Some(eval.used()),
        },
    )
    .configure(|s| s.max_iters(iters))
    .ctrlc(false)
    .run()
    .map_err(|e| OptError::Solver(e.to_string()))?;
    Ok(())
}
