//! One evaluation: build the model, find the periodic steady state from rest
//! or from a given state (MODEL.md §5), reduce the final cycle to cycle
//! means, and judge the orbit's stability by its Floquet multipliers.

use serde::Serialize;

use crate::integrate::cycle::CycleError;
use crate::integrate::floquet::analyse;
use crate::integrate::newmark::StepError;
use crate::integrate::periodic::{steady_state_from, PeriodicError, PeriodicSettings, Scale};
use crate::params::{Acceleration, ParamError, Params};
use crate::physics::model::Model;
use crate::physics::{DofVec, NDOF};

pub use crate::integrate::floquet::Stability;
pub use crate::integrate::record::{Stats, TimeSeries};

/// How the periodic state was found: the solver and the final cycle-start
/// mismatch against its tolerance (scaled units, docs/numerics.md).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Status {
    /// The solver that produced the state (`anderson` when shooting fell
    /// back to it).
    pub solver: Acceleration,
    /// The solver requested in `numerics.acceleration`.
    pub requested: Acceleration,
    /// ‖X(T) − X(0)‖∞ of the final cycle.
    pub periodic_residual: f64,
    pub periodic_tol: f64,
    /// `periodic_residual <= periodic_tol`.
    pub converged: bool,
    /// Whether the search started from a given state ([`simulate_from`]).
    pub warm_start: bool,
}

/// A periodic cycle-start state X = (w, ẇ), w = [φ_w, α, η1, η2, u, ζ1, ζ2]
/// (rad, m) at t = 0: what a warm start ([`simulate_from`]) begins from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct PeriodicState {
    pub w: [f64; NDOF],
    pub wd: [f64; NDOF],
}

/// Half peak-to-peak amplitudes over the final cycle, in degrees.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct Amplitudes {
    pub phi_w: f64,
    pub alpha: f64,
    pub tip_twist: f64,
    pub tip_bending: f64,
}

/// What one simulation reports.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct SimResult {
    pub mean_lift_n: f64,
    /// Net mean driver power P̄ (negative work recovered).
    pub mean_power_w: f64,
    /// Mean of max(P, 0) (no recovery).
    pub mean_positive_power_w: f64,
    /// Mean power delivered to the air, −Q_aero·q̇.
    pub mean_aero_dissipation_w: f64,
    /// L̄ / P̄.
    pub lift_per_power_n_per_w: f64,
    /// `status.converged` (kept for callers of the flat field).
    pub converged: bool,
    pub status: Status,
    /// Floquet multipliers of the periodic orbit and the verdict.
    pub stability: Stability,
    /// The periodic cycle-start state (for warm starts of neighbours).
    pub periodic_state: PeriodicState,
    pub cycles: usize,
    pub amplitude_deg: Amplitudes,
    /// Phase lag of φ_w behind φ, first harmonic (degrees).
    pub phase_lag_deg: f64,
    pub stats: Stats,
    #[serde(skip)]
    pub final_cycle: TimeSeries,
}

/// Why a simulation produced no result.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    #[error("invalid parameter: {0}")]
    Param(#[from] ParamError),
    #[error("simulation diverged: non-finite state at cycle {cycle}, step {step}")]
    NonFinite { cycle: usize, step: usize },
    #[error("Newton-Raphson failed at cycle {cycle}, step {step}: residual {residual:.3e} after {iterations} iterations")]
    NewtonFailed {
        cycle: usize,
        step: usize,
        iterations: usize,
        residual: f64,
    },
    #[error("no periodic state within {cycles} cycles (cycle-start mismatch {residual:.3e}, tolerance {tol:.1e})")]
    NotPeriodic {
        cycles: usize,
        residual: f64,
        tol: f64,
    },
}

/// Simulate `params` to periodic steady state and return the cycle means.
pub fn simulate(params: &Params) -> Result<SimResult, SimError> {
    let model = Model::new(params)?;
    simulate_model(&model, &settings(params))
}

/// [`simulate`] starting the periodic search from `start` (e.g. the
/// `periodic_state` of a neighbouring design's result) instead of rest.
pub fn simulate_from(params: &Params, start: &PeriodicState) -> Result<SimResult, SimError> {
    let model = Model::new(params)?;
    simulate_model_from(&model, &settings(params), Some(start))
}

/// The periodic-search settings of `params.numerics`.
pub fn settings(params: &Params) -> PeriodicSettings {
    let n = &params.numerics;
    PeriodicSettings {
        steps_per_cycle: n.steps_per_cycle,
        max_cycles: n.max_cycles,
        tol: n.periodic_tol,
        acceleration: n.acceleration,
    }
}

/// Simulate an already built model. If a Newmark step fails (Newton–Raphson
/// diverges, or the state turns non-finite), which happens when a stiff,
/// lightly damped twist mode is far under-resolved, the whole search is
/// repeated with twice, then four times, the steps per cycle; the steps
/// actually used are reported in [`Stats::steps_per_cycle`].
pub fn simulate_model(model: &Model, set: &PeriodicSettings) -> Result<SimResult, SimError> {
    simulate_model_from(model, set, None)
}

/// [`simulate_model`] from a given cycle-start state (or rest).
pub fn simulate_model_from(
    model: &Model,
    set: &PeriodicSettings,
    start: Option<&PeriodicState>,
) -> Result<SimResult, SimError> {
    let start = start.map(|s| (DofVec::from(s.w), DofVec::from(s.wd)));
    let mut attempt = *set;
    let mut failure = None;
    for _ in 0..=MAX_REFINEMENTS {
        match steady_state_from(model, &attempt, start.as_ref()) {
            Ok(mut p) => {
                p.stats.steps_per_cycle = attempt.steps_per_cycle;
                let status = Status {
                    solver: p.solver,
                    requested: set.acceleration,
                    periodic_residual: p.stats.periodic_residual,
                    periodic_tol: set.tol,
                    converged: p.stats.periodic_residual <= set.tol,
                    warm_start: start.is_some(),
                };
                let stability = p
                    .monodromy
                    .as_ref()
                    .map(|(m, offset)| Stability {
                        monodromy_offset: *offset,
                        ..analyse(&Scale::of(model).monodromy(m))
                    })
                    .unwrap_or_default();
                let state = PeriodicState {
                    w: p.start.0.into(),
                    wd: p.start.1.into(),
                };
                let series = p.cycle.series(model);
                let mut r = reduce(series, p.stats, model.drive.frequency, status);
                r.stability = stability;
                r.periodic_state = state;
                return Ok(r);
            }
            Err(PeriodicError::NotPeriodic { cycles, residual }) => {
                return Err(SimError::NotPeriodic {
                    cycles,
                    residual,
                    tol: set.tol,
                })
            }
            Err(PeriodicError::Step { cycle, error }) => {
                failure.get_or_insert(step_error(cycle, error));
                attempt.steps_per_cycle *= 2;
            }
        }
    }
    Err(failure.unwrap_or(SimError::NotPeriodic {
        cycles: 0,
        residual: f64::NAN,
        tol: set.tol,
    }))
}

/// Refinements (doublings of the steps per cycle) tried after a failed step.
const MAX_REFINEMENTS: usize = 2;

fn step_error(cycle: usize, e: CycleError) -> SimError {
    match e.error {
        StepError::NonFinite => SimError::NonFinite {
            cycle,
            step: e.step,
        },
        StepError::NoConvergence {
            iterations,
            correction,
        } => SimError::NewtonFailed {
            cycle,
            step: e.step,
            iterations,
            residual: correction,
        },
    }
}

/// Mean of a series.
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Half the peak-to-peak range of an angle series, in degrees.
pub fn half_range_deg(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    0.5 * (hi - lo).to_degrees()
}

/// Phase of the first harmonic of a periodic series.
fn first_harmonic_phase(t: &[f64], x: &[f64], frequency: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * frequency;
    let (re, im) = t.iter().zip(x).fold((0.0, 0.0), |(re, im), (&t, &x)| {
        (re + x * (w * t).cos(), im - x * (w * t).sin())
    });
    im.atan2(re)
}

/// Cycle means and amplitudes of the final cycle (its samples cover one
/// period uniformly, so plain means are the trapezoidal cycle averages).
fn reduce(series: TimeSeries, stats: Stats, frequency: f64, status: Status) -> SimResult {
    let s = &series;
    let mean_lift_n = mean(&s.lift_n);
    let mean_power_w = mean(&s.power_w);
    let positive: Vec<f64> = s.power_w.iter().map(|p| p.max(0.0)).collect();
    let lag = (first_harmonic_phase(&s.t_s, &s.phi, frequency)
        - first_harmonic_phase(&s.t_s, &s.phi_w, frequency))
    .to_degrees();
    let lag = (lag + 180.0).rem_euclid(360.0) - 180.0;
    SimResult {
        mean_lift_n,
        mean_power_w,
        mean_positive_power_w: mean(&positive),
        mean_aero_dissipation_w: mean(&s.power_aero_w),
        lift_per_power_n_per_w: mean_lift_n / mean_power_w,
        converged: status.converged,
        status,
        stability: Stability::default(),
        periodic_state: PeriodicState::default(),
        cycles: stats.cycles,
        amplitude_deg: Amplitudes {
            phi_w: half_range_deg(&s.phi_w),
            alpha: half_range_deg(&s.alpha),
            tip_twist: half_range_deg(&s.tip_twist),
            tip_bending: half_range_deg(&s.tip_bending),
        },
        phase_lag_deg: lag,
        stats,
        final_cycle: series,
    }
}
