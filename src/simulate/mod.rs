//! One evaluation: build the model, find the periodic steady state from rest
//! or from a given state (docs/model.md §5), reduce the final cycle to cycle
//! means, and judge the orbit's stability by its Floquet multipliers.

use serde::Serialize;

pub mod checks;
pub use checks::Violation;

use crate::integrate::cycle::CycleError;
use crate::integrate::floquet::analyse;
use crate::integrate::newmark::StepError;
use crate::integrate::periodic::{steady_state_from, PeriodicError, PeriodicSettings, Scale};
use crate::params::{Acceleration, ParamError, Params};
use crate::physics::model::Model;
use crate::physics::{DofVec, NDOF};

pub use crate::integrate::floquet::{Stability, StabilityVerdict};
pub use crate::integrate::record::{RefinementWork, Stats, TimeSeries};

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
    /// Its tolerance, `numerics.periodic_tol`.
    pub periodic_tol: f64,
    /// `periodic_residual <= periodic_tol`.
    pub converged: bool,
    /// Whether the search started from a given state ([`simulate_from`]).
    pub warm_start: bool,
    /// Why the requested solver gave no periodic state, when `solver` is a
    /// fallback from rest (`simulate_model_from`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback_from: Option<String>,
    /// The steps per cycle requested, when the result was marched with more
    /// (`stats.steps_per_cycle`): after a failed step at the fewer
    /// (`simulate_model_from`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refined_from: Option<usize>,
}

/// A periodic cycle-start state X = (w, ẇ), w = [φ_w, α, η1, η2, u, ζ1, ζ2]
/// (rad, m) at t = 0: what a warm start ([`simulate_from`]) begins from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct PeriodicState {
    /// Coordinates w (rad, m).
    pub w: [f64; NDOF],
    /// Their rates ẇ (rad/s, m/s).
    pub wd: [f64; NDOF],
}

/// Half peak-to-peak amplitudes over the final cycle, in degrees.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct Amplitudes {
    /// Wing flapping angle φ_w.
    pub phi_w: f64,
    /// Wing-root pitch α.
    pub alpha: f64,
    /// Tip twist η(R).
    pub tip_twist: f64,
    /// Tip bending ζ(R).
    pub tip_bending: f64,
}

/// What one simulation reports.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct SimResult {
    /// Mean lift L̄ over the final cycle (N).
    pub mean_lift_n: f64,
    /// Net mean driver power P̄ (negative work recovered).
    pub mean_power_w: f64,
    /// Mean of max(P, 0) (no recovery).
    pub mean_positive_power_w: f64,
    /// Mean power delivered to the air, −Q_aero·q̇.
    pub mean_aero_dissipation_w: f64,
    /// Mean structural dissipation D̄_s = mean q̇_eᵀ β K_e q̇_e
    /// (docs/model.md §5.1; 0 without structural damping).
    #[serde(default)]
    pub mean_structural_dissipation_w: f64,
    /// L̄ / P̄.
    pub lift_per_power_n_per_w: f64,
    /// `status.converged` (kept for callers of the flat field).
    pub converged: bool,
    /// How the periodic state was found.
    pub status: Status,
    /// Floquet multipliers of the periodic orbit and the verdict.
    pub stability: Stability,
    /// The periodic cycle-start state (for warm starts of neighbours).
    pub periodic_state: PeriodicState,
    /// Cycles integrated (including the final, recorded one).
    pub cycles: usize,
    /// Half peak-to-peak amplitudes of the final cycle (degrees).
    pub amplitude_deg: Amplitudes,
    /// Phase lag of φ_w behind φ, first harmonic (degrees).
    pub phase_lag_deg: f64,
    /// Work counters.
    pub stats: Stats,
    /// The self-checks this result failed (`simulate::checks`); empty unless
    /// `numerics.allow_suspect` let a failing result through.
    #[serde(deserialize_with = "checks::read_violations")]
    pub suspect: Vec<Violation>,
    /// Time histories of the final (periodic) cycle.
    #[serde(skip)]
    pub final_cycle: TimeSeries,
    /// The final cycle as marched, where the design gradient
    /// ([`crate::simulate_with_gradient`]) starts from.
    #[serde(skip)]
    #[doc(hidden)]
    pub final_march: FinalMarch,
}

/// The final cycle's states (~70 kB at 400 steps), with the step data and
/// monodromy the periodic search built at its start where it has them
/// ([`crate::integrate::periodic::Periodic::cycle`]; ~250 kB more on the
/// half-period map, twice that on the full cycle). Not part of a result's
/// value: equality and `Debug` ignore it.
#[derive(Clone, Default)]
pub struct FinalMarch(pub Option<std::sync::Arc<crate::integrate::cycle::Marched>>);

impl PartialEq for FinalMarch {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for FinalMarch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FinalMarch")
    }
}

/// Where in the run a step failed: the cycle, the step within it and the
/// steps per cycle of the attempt (the last of the retries,
/// `simulate_model`).
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    /// Cycle (1-based, counted from the start of the search).
    pub cycle: usize,
    /// Step within the cycle (1-based), at t = step/steps · T.
    pub step: usize,
    /// Steps per cycle of the attempt.
    pub steps_per_cycle: usize,
    /// Steps per cycle of every attempt, in order.
    pub attempts: Vec<usize>,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let tried: Vec<String> = self.attempts.iter().map(usize::to_string).collect();
        write!(
            f,
            "cycle {}, step {} of {} (t = {:.4} T; steps per cycle tried: {})",
            self.cycle,
            self.step,
            self.steps_per_cycle,
            self.step as f64 / self.steps_per_cycle as f64,
            tried.join(", ")
        )
    }
}

/// Why a simulation produced no result.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A parameter out of its range.
    #[error("invalid parameter: {0}")]
    Param(#[from] ParamError),
    /// The state turned non-finite.
    #[error("simulation diverged: non-finite values at {at}, {what}")]
    NonFinite {
        /// Where.
        at: Place,
        /// `first in coordinate NAME`, or `singular step matrix`.
        what: String,
    },
    /// A Newmark step's Newton–Raphson iteration did not converge.
    #[error("Newton-Raphson failed at {at}: scaled correction {residual:.3e} after {iterations} iterations, largest in coordinate {coordinate}")]
    NewtonFailed {
        /// Where.
        at: Place,
        /// Newton iterations made.
        iterations: usize,
        /// The last scaled correction.
        residual: f64,
        /// The coordinate with the largest correction (`phi_w`, `alpha`,
        /// `eta1`, `eta2`, `u`, `zeta1`, `zeta2`).
        coordinate: &'static str,
    },
    /// One solver found no periodic state within `numerics.max_cycles`.
    #[error("no periodic state within {cycles} cycles at {steps_per_cycle} steps per cycle (cycle-start mismatch {residual:.3e}, tolerance {tol:.1e})")]
    NotPeriodic {
        /// Cycles integrated.
        cycles: usize,
        /// Steps per cycle.
        steps_per_cycle: usize,
        /// The smallest cycle-start mismatch reached.
        residual: f64,
        /// Its tolerance.
        tol: f64,
    },
    /// No solver reached a periodic state: the requested one, then Anderson
    /// mixing and plain marching from rest (`simulate_model_from`); the
    /// verdict says what plain marching from rest does instead.
    #[error("no periodic state: {requested}: {first}; {}; {verdict}", fallbacks(tried))]
    NoPeriodicState {
        /// The solver requested.
        requested: &'static str,
        /// Its error.
        first: Box<SimError>,
        /// Each fallback solver and its error.
        tried: Vec<(&'static str, SimError)>,
        /// What marching from rest does instead.
        verdict: Verdict,
    },
    /// The result failed a self-check (`simulate::checks`); set
    /// `numerics.allow_suspect = true` to get it flagged `suspect` instead.
    #[error("result rejected: {}", join(failed))]
    Invariant {
        /// The failed checks.
        failed: Vec<Violation>,
    },
}

/// What plain marching from rest does where no solver finds a periodic
/// state (the evidence of [`SimError::NoPeriodicState`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// It marches but does not settle: the smallest cycle-start mismatch
    /// stayed `residual` over `cycles` cycles.
    DoesNotSettle {
        /// Cycles marched.
        cycles: usize,
        /// The smallest cycle-start mismatch.
        residual: f64,
    },
    /// Its Newmark steps fail as well (Newton diverges from every start
    /// tried), at `steps_per_cycle` steps per cycle (after the refinements of
    /// `simulate_model_from`): the motion from rest runs away.
    RunsAway {
        /// Steps per cycle of the last attempt.
        steps_per_cycle: usize,
    },
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::DoesNotSettle { cycles, residual } => write!(
                f,
                "verdict: no periodic orbit attracts the motion from rest (it does not settle in {cycles} cycles, mismatch still {residual:.2e}), and the solvers found none nearby"
            ),
            Verdict::RunsAway { steps_per_cycle } => write!(
                f,
                "verdict: plain marching from rest fails too (its Newmark steps diverge, at {steps_per_cycle} steps per cycle as well: the motion runs away), and the solvers found no periodic orbit"
            ),
        }
    }
}

fn fallbacks(tried: &[(&'static str, SimError)]) -> String {
    let parts: Vec<String> = tried.iter().map(|(s, e)| format!("{s} from rest: {e}")).collect();
    parts.join("; ")
}

fn join(failed: &[Violation]) -> String {
    let parts: Vec<String> = failed.iter().map(ToString::to_string).collect();
    parts.join("; ")
}

/// Simulate `params` to periodic steady state and return the cycle means.
pub fn simulate(params: &Params) -> Result<SimResult, SimError> {
    let model = Model::new(params)?;
    judged(simulate_model(&model, &settings(params))?, params)
}

/// [`simulate`] starting the periodic search from `start` (e.g. the
/// `periodic_state` of a neighbouring design's result) instead of rest.
pub fn simulate_from(params: &Params, start: &PeriodicState) -> Result<SimResult, SimError> {
    let model = Model::new(params)?;
    judged(simulate_model_from(&model, &settings(params), Some(start))?, params)
}

/// `r` after its self-checks: an error naming the failed checks, or (with
/// `numerics.allow_suspect`) `r` with them in [`SimResult::suspect`].
pub fn judged(mut r: SimResult, params: &Params) -> Result<SimResult, SimError> {
    let failed = checks::violations(&r, params.air.density_kg_m3 > 0.0);
    if failed.is_empty() {
        Ok(r)
    } else if params.numerics.allow_suspect {
        r.suspect = failed;
        Ok(r)
    } else {
        Err(SimError::Invariant { failed })
    }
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
///
/// The requested solver runs first; after a failed step it is repeated with
/// twice the steps per cycle, up to `MAX_REFINEMENTS` (2) times. A solver with
/// fallbacks (`shooting`, `half-period`) is repeated only where its search
/// came within [`SETTLING`] of a periodic state before the step failed: one
/// that never came near one shows a motion that does not settle at its
/// steps, and its repetitions at finer steps would cost more of the same.
///
/// Where the requested solver finds no periodic state, Anderson mixing from
/// rest and then plain marching from rest are tried in turn, from the steps
/// per cycle the requested solver ended at (the finest, `most`, where it
/// stopped refining unsettled), each repeated with twice the
/// steps after a failed step within the same `MAX_REFINEMENTS` (2) doublings
/// of the requested steps: a step too long for the motion fails every
/// solver alike, and a designer would otherwise be told that a motion runs
/// away which a finer step marches to a periodic state. The first periodic
/// state found is returned, with [`Status::fallback_from`] saying why the
/// requested solver failed; its stability verdict is that of its own orbit
/// (an unstable orbit that mixing converges to is reported as unstable).
/// Where none finds one, [`SimError::NoPeriodicState`] carries every
/// solver's error and what plain marching from rest did ([`Verdict`]).
pub fn simulate_model_from(
    model: &Model,
    set: &PeriodicSettings,
    start: Option<&PeriodicState>,
) -> Result<SimResult, SimError> {
    let most = set.steps_per_cycle << MAX_REFINEMENTS;
    round(model, set, start, most).map(|mut r| {
        if r.stats.steps_per_cycle != set.steps_per_cycle {
            r.status.refined_from = Some(set.steps_per_cycle);
        }
        r
    })
}

/// The steps per cycle a failed search ended at (after its refinements).
fn first_steps(e: &SimError) -> Option<usize> {
    match e {
        SimError::NotPeriodic {
            steps_per_cycle, ..
        } => Some(*steps_per_cycle),
        SimError::NewtonFailed { at, .. } | SimError::NonFinite { at, .. } => {
            Some(at.steps_per_cycle)
        }
        _ => None,
    }
}

/// When a search is repeated with finer steps after a failed step.
#[derive(Clone, Copy, PartialEq)]
enum Refine {
    /// Always (within the doublings allowed).
    Always,
    /// Only where the search came within [`SETTLING`] of a periodic state.
    WhileSettling,
}

/// The smallest cycle-start mismatch (scaled ∞-norm) a search with
/// fallbacks must have reached before a failed step to be repeated at finer
/// steps. Measured (docs/numerics.md, *Cheap failures*): a shooting whose
/// repetition at twice the steps converges came to 1.6e-2 before its step
/// failed; the traced ones whose repetitions all fail, or that only a
/// fallback from rest settles, came no nearer than 0.28.
pub const SETTLING: f64 = 0.05;

/// [`simulate_model_from`] within `most` steps per cycle: the requested
/// solver (refined only while settling where fallbacks follow), then the
/// fallbacks from rest, refined after any failed step.
fn round(
    model: &Model,
    set: &PeriodicSettings,
    start: Option<&PeriodicState>,
    most: usize,
) -> Result<SimResult, SimError> {
    let fallbacks: &[Acceleration] = match set.acceleration {
        Acceleration::Shooting | Acceleration::HalfPeriod => &[Acceleration::Anderson, Acceleration::None],
        Acceleration::Anderson => &[Acceleration::None],
        Acceleration::None if start.is_some() => &[Acceleration::None],
        Acceleration::None => &[],
    };
    let refine = if fallbacks.is_empty() {
        Refine::Always
    } else {
        Refine::WhileSettling
    };
    let first = match search(model, set, start, most, refine) {
        Ok(r) => return Ok(r),
        Err(e) => e,
    };
    // The steps per cycle the requested solver ended at (after
    // refinements), or the finest where a failed step left it unsettled
    // below them: the steps its refinements would have reached, where the
    // fallbacks from rest march the motions that coarser steps cannot.
    let Some(mut steps) = first_steps(&first).filter(|_| !fallbacks.is_empty()) else {
        return Err(first);
    };
    if matches!(first, SimError::NewtonFailed { .. } | SimError::NonFinite { .. }) && 2 * steps <= most {
        steps = most;
    }
    let mut tried = Vec::new();
    for &acceleration in fallbacks {
        let fallback = PeriodicSettings {
            acceleration,
            steps_per_cycle: steps,
            ..*set
        };
        match search(model, &fallback, None, most, Refine::Always) {
            Ok(mut r) => {
                r.status.requested = set.acceleration;
                r.status.warm_start = false;
                r.status.fallback_from = Some(first.to_string());
                return Ok(r);
            }
            Err(e) => tried.push((acceleration.name(), e)),
        }
    }
    let verdict = match tried.last() {
        Some((_, SimError::NotPeriodic { cycles, residual, .. })) => Verdict::DoesNotSettle {
            cycles: *cycles,
            residual: *residual,
        },
        last => Verdict::RunsAway {
            steps_per_cycle: last
                .and_then(|(_, e)| first_steps(e))
                .unwrap_or(set.steps_per_cycle),
        },
    };
    Err(SimError::NoPeriodicState {
        requested: set.acceleration.name(),
        first: Box::new(first),
        tried,
        verdict,
    })
}

/// One solver's search, repeated with twice the steps per cycle after a
/// failed step (as `refine` says), up to `most` steps per cycle.
fn search(
    model: &Model,
    set: &PeriodicSettings,
    start: Option<&PeriodicState>,
    most: usize,
    refine: Refine,
) -> Result<SimResult, SimError> {
    let start = start.map(|s| (DofVec::from(s.w), DofVec::from(s.wd)));
    let mut attempt = *set;
    let mut attempts = Vec::new();
    loop {
        attempts.push(attempt.steps_per_cycle);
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
                    fallback_from: None,
                    refined_from: None,
                };
                // An orbit the half-period search handed over is not a
                // stable symmetric one: its refinements shoot on the
                // cycle map from the start.
                let refine_with = PeriodicSettings {
                    acceleration: if p.solver == Acceleration::Shooting {
                        Acceleration::Shooting
                    } else {
                        attempt.acceleration
                    },
                    ..attempt
                };
                let stability = refine_verdict(
                    model,
                    &refine_with,
                    &p.start,
                    orbit_stability(model, &p),
                    &mut p.stats.verdict_refinement,
                );
                let state = PeriodicState {
                    w: p.start.0.into(),
                    wd: p.start.1.into(),
                };
                let series = p.cycle.series(model);
                let mut r = reduce(series, p.stats, model.drive.frequency, status);
                r.final_march = FinalMarch(Some(std::sync::Arc::new(p.cycle)));
                r.stability = stability;
                r.periodic_state = state;
                return Ok(r);
            }
            Err(PeriodicError::NotPeriodic { cycles, residual }) => {
                return Err(SimError::NotPeriodic {
                    cycles,
                    steps_per_cycle: attempt.steps_per_cycle,
                    residual,
                    tol: set.tol,
                })
            }
            Err(PeriodicError::Step {
                cycle,
                error,
                lowest,
            }) => {
                let unsettled = refine == Refine::WhileSettling && lowest > SETTLING;
                if 2 * attempt.steps_per_cycle > most || unsettled {
                    let at = Place {
                        cycle,
                        step: error.step,
                        steps_per_cycle: attempt.steps_per_cycle,
                        attempts,
                    };
                    return Err(step_error(at, error));
                }
                attempt.steps_per_cycle *= 2;
            }
        }
    }
}

/// The Floquet verdict of a converged orbit's monodromy (default, not
/// stable, without one).
fn orbit_stability(model: &Model, p: &crate::integrate::periodic::Periodic) -> Stability {
    p.monodromy
        .as_ref()
        .map(|(m, offset)| Stability {
            monodromy_offset: *offset,
            ..analyse(&Scale::of(model).monodromy(m))
        })
        .unwrap_or_default()
}

/// Margins | |μ| − 1 | below which the verdict is refined
/// (the private `refine_verdict`): five times the largest change of the largest
/// multiplier from 400 to 1600 steps per cycle at the damped optima
/// (0.05, docs/numerics.md, *The verdict's error*).
pub const VERDICT_BAND: f64 = 0.25;

/// Doublings of the steps per cycle the verdict may be refined by.
pub const VERDICT_DOUBLINGS: usize = 3;

/// The verdict with its error (docs/numerics.md, *The verdict's error*):
/// where the margin | |μ| − 1 | of `s` is within [`VERDICT_BAND`], the
/// same orbit is solved again at twice the steps per cycle (shooting from
/// its periodic state) and the change of the largest multiplier is its
/// error estimate; the steps are doubled again, up to
/// [`VERDICT_DOUBLINGS`] times, until the margin exceeds the estimate
/// (`resolved`). The finest multipliers are reported and `stable` is
/// theirs. A refinement that fails leaves the last verdict unresolved.
/// The solves' work is added to `work`.
fn refine_verdict(
    model: &Model,
    set: &PeriodicSettings,
    start: &(DofVec, DofVec),
    mut s: Stability,
    work: &mut RefinementWork,
) -> Stability {
    s.verdict_steps = set.steps_per_cycle;
    let mut last = s.max_floquet_modulus;
    if !last.is_finite() || (last - 1.0).abs() > VERDICT_BAND {
        return s;
    }
    s.resolved = false;
    let (mut at, mut from) = (*set, *start);
    for _ in 0..VERDICT_DOUBLINGS {
        at.steps_per_cycle *= 2;
        if at.steps_per_cycle > crate::params::MAX_STEPS_PER_CYCLE {
            break;
        }
        work.solves += 1;
        let Ok(p) = steady_state_from(model, &at, Some(&from)) else {
            break;
        };
        work.add(&p.stats);
        let fine = orbit_stability(model, &p);
        if !fine.max_floquet_modulus.is_finite() {
            break;
        }
        let error = (fine.max_floquet_modulus - last).abs();
        last = fine.max_floquet_modulus;
        from = p.start;
        s = Stability {
            modulus_error: Some(error),
            verdict_steps: at.steps_per_cycle,
            resolved: (last - 1.0).abs() > error,
            ..fine
        };
        if s.resolved {
            break;
        }
    }
    s
}

/// Refinements (doublings of the steps per cycle) tried after a failed step.
const MAX_REFINEMENTS: usize = 2;

fn step_error(at: Place, e: CycleError) -> SimError {
    match e.error {
        StepError::NonFinite { coordinate } => SimError::NonFinite {
            at,
            what: coordinate.map_or_else(
                || "singular step matrix".to_string(),
                |i| format!("first in coordinate {}", crate::physics::dof::NAMES[i.min(NDOF - 1)]),
            ),
        },
        StepError::NoConvergence {
            iterations,
            correction,
            coordinate,
        } => SimError::NewtonFailed {
            at,
            iterations,
            residual: correction,
            coordinate: crate::physics::dof::NAMES[coordinate.min(NDOF - 1)],
        },
    }
}

/// The CSV columns of a [`TimeSeries`], in file order.
pub fn timeseries_columns(ts: &TimeSeries) -> [(&'static str, &[f64]); 18] {
    [
        ("t_s", &ts.t_s),
        ("phi_rad", &ts.phi),
        ("phi_w_rad", &ts.phi_w),
        ("alpha_rad", &ts.alpha),
        ("tip_twist_rad", &ts.tip_twist),
        ("tip_bending_rad", &ts.tip_bending),
        ("u_m", &ts.u_m),
        ("lift_n", &ts.lift_n),
        ("lift_translational_n", &ts.lift_translational_n),
        ("lift_rotational_n", &ts.lift_rotational_n),
        ("lift_coupling_n", &ts.lift_coupling_n),
        ("lift_added_mass_n", &ts.lift_added_mass_n),
        ("power_w", &ts.power_w),
        ("power_inertial_w", &ts.power_inertial_w),
        ("power_aero_w", &ts.power_aero_w),
        ("power_elastic_w", &ts.power_elastic_w),
        ("power_structural_w", &ts.power_structural_w),
        ("driver_torque_nm", &ts.driver_torque_nm),
    ]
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
        mean_structural_dissipation_w: mean(&s.power_structural_w),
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
        suspect: Vec::new(),
        final_cycle: series,
        final_march: FinalMarch::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed step's error names where it happened and in which coordinate.
    #[test]
    fn step_errors_name_the_coordinate() {
        let at = || Place {
            cycle: 3,
            step: 17,
            steps_per_cycle: 400,
            attempts: vec![400],
        };
        let err = |error| step_error(at(), CycleError { step: 17, error }).to_string();
        let e = err(StepError::NonFinite {
            coordinate: Some(crate::physics::dof::ALPHA),
        });
        assert!(e.ends_with("steps per cycle tried: 400), first in coordinate alpha"), "{e}");
        let e = err(StepError::NonFinite { coordinate: None });
        assert!(e.ends_with("singular step matrix"), "{e}");
        let e = err(StepError::NoConvergence {
            iterations: 50,
            correction: 2.0,
            coordinate: crate::physics::dof::U,
        });
        assert!(e.ends_with("after 50 iterations, largest in coordinate u"), "{e}");
    }
}
