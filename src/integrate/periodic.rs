//! The periodic steady state (MODEL.md §5): start from rest in the neutral
//! position and iterate the cycle map X ↦ Φ(X), X = (w, ẇ) at the cycle
//! start, until ‖Φ(X) − X‖ ≤ tol in the scaled norm (angles in rad, rates
//! divided by 2πf, u divided by R).
//!
//! Plain iteration ([`Acceleration::None`]) is marching cycle after cycle.
//! The in-plane mode u is undamped, so its start-up ringing never decays and
//! plain marching never meets a tight tolerance; the default
//! ([`Acceleration::Anderson`]) instead solves Φ(X) = X for the whole state,
//! u included, by Anderson mixing of the cycle-start states. Both integrate
//! the same equations with the same Newmark steps; only the start state of
//! each cycle differs, and `tests/periodic.rs` shows L̄ and P̄ agree.

use nalgebra::DVector;

use super::anderson::Anderson;
use super::cycle::{run, Cycle, CycleError};
use super::newmark::Newmark;
use crate::params::Acceleration;
use crate::physics::model::Model;
use crate::physics::{dof, DofVec, NDOF};
use crate::simulate::Stats;

/// Largest Anderson step beyond the plain iterate, in units of the current
/// cycle-start mismatch.
const MAX_EXTRAPOLATION: f64 = 10.0;

/// Cycles without a new smallest mismatch before the mixing is restarted.
const STALL_CYCLES: usize = 8;
/// Plain cycles marched after a stall, before mixing resumes.
const PLAIN_CYCLES: usize = 4;

/// Periodic-search settings.
#[derive(Clone, Copy, Debug)]
pub struct PeriodicSettings {
    pub steps_per_cycle: usize,
    pub max_cycles: usize,
    pub tol: f64,
    pub acceleration: Acceleration,
}

/// Why no periodic state was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PeriodicError {
    Step { cycle: usize, error: CycleError },
    NotPeriodic { cycles: usize, residual: f64 },
}

/// The converged cycle (started from the periodic state) and the counters.
#[derive(Clone, Debug)]
pub struct Periodic {
    pub cycle: Cycle,
    pub stats: Stats,
}

struct Scale {
    rate: f64,
    span: f64,
}

impl Scale {
    fn pack(&self, w: &DofVec, wd: &DofVec) -> DVector<f64> {
        DVector::from_fn(2 * NDOF, |i, _| {
            let (v, j) = if i < NDOF {
                (w[i], i)
            } else {
                (wd[i - NDOF] / self.rate, i - NDOF)
            };
            if j == dof::U {
                v / self.span
            } else {
                v
            }
        })
    }

    fn unpack(&self, x: &DVector<f64>) -> (DofVec, DofVec) {
        let un = |i: usize| if i % NDOF == dof::U { self.span } else { 1.0 };
        let w = DofVec::from_fn(|i, _| x[i] * un(i));
        let wd = DofVec::from_fn(|i, _| x[NDOF + i] * un(i) * self.rate);
        (w, wd)
    }
}

/// Find the periodic steady state of `model`.
pub fn steady_state(model: &Model, set: &PeriodicSettings) -> Result<Periodic, PeriodicError> {
    let period = model.drive.period();
    let rate = 2.0 * std::f64::consts::PI / period;
    let nm = Newmark::new(period, set.steps_per_cycle, rate * rate, model.geom.span);
    let scale = Scale {
        rate,
        span: model.geom.span,
    };
    let mut stats = Stats::default();
    // Rest in the neutral position (the rigid thorax imposes φ̇_w = φ̇(0)).
    let (mut w, mut wd) = (DofVec::zeros(), DofVec::zeros());
    let d0 = model.driver(0.0);
    model.prescribe(&d0, &mut w, &mut wd, &mut DofVec::zeros());
    let mut x = scale.pack(&w, &wd);
    let mut anderson = Anderson::new(NDOF);
    let mut residual = f64::INFINITY;
    // The end state of the last completed cycle: a state the wing really
    // reaches, to fall back on when a mixed start state fails.
    let mut reached: Option<DVector<f64>> = None;
    let (mut best, mut since_best, mut plain_left) = (f64::INFINITY, 0, 0);
    for cycle in 1..=set.max_cycles {
        let (w0, wd0) = scale.unpack(&x);
        let c = match run(model, &nm, set.steps_per_cycle, &w0, &wd0, &mut stats) {
            Ok(c) => c,
            Err(error) => match reached.take() {
                // An extrapolated start failed: restart plainly from there.
                Some(g) if set.acceleration == Acceleration::Anderson => {
                    anderson = Anderson::new(NDOF);
                    x = g;
                    stats.cycles = cycle;
                    continue;
                }
                _ => return Err(PeriodicError::Step { cycle, error }),
            },
        };
        stats.cycles = cycle;
        let g = scale.pack(&c.end.w, &c.end.wd);
        residual = (&g - &x).amax();
        stats.periodic_residual = residual;
        if residual <= set.tol {
            return Ok(Periodic { cycle: c, stats });
        }
        if residual < best {
            best = residual;
            since_best = 0;
        } else {
            since_best += 1;
        }
        // Stalled mixing: forget the memory and march plainly for a while.
        if since_best >= STALL_CYCLES {
            anderson = Anderson::new(NDOF);
            plain_left = PLAIN_CYCLES;
            since_best = 0;
            best = residual;
        }
        x = match set.acceleration {
            Acceleration::None => g.clone(),
            // Plain cycles first (from rest the map is far from linear) and
            // after a stall.
            Acceleration::Anderson if cycle == 1 || plain_left > 0 => {
                plain_left = plain_left.saturating_sub(1);
                g.clone()
            }
            Acceleration::Anderson => {
                let next = anderson.next(&x, &g);
                // Distrust extrapolations far beyond the current mismatch.
                if (&next - &g).amax() > MAX_EXTRAPOLATION * residual {
                    anderson = Anderson::new(NDOF);
                    g.clone()
                } else {
                    next
                }
            }
        };
        reached = Some(g);
    }
    Err(PeriodicError::NotPeriodic {
        cycles: set.max_cycles,
        residual,
    })
}
