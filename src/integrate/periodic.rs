//! The periodic steady state (docs/model.md §5): the fixed point Φ(X) = X of the
//! cycle map X ↦ Φ(X), X = (w, ẇ) at the cycle start, in the scaled norm
//! (angles in rad, rates divided by 2πf, u divided by R), to
//! ‖Φ(X) − X‖∞ ≤ tol.
//!
//! Four solvers ([`Acceleration`]), all integrating the same equations with
//! the same Newmark steps (only the start state of each cycle differs; the
//! shooting's predictor cycles excepted, see below):
//!
//! - `shooting`: Newton's method on G(X) = Φ(X) − X with the
//!   monodromy matrix M = ∂Φ/∂X from tangent propagation
//!   ([`super::cycle::run`] with [`super::cycle::Options::with_monodromy`]):
//!   (M − I) ΔX = −G(X). [`PREDICTOR_CYCLES`] cycles from rest predict X,
//!   marched with a quarter of the steps ([`predictor_steps`]: X is a state
//!   at t = 0, whatever the step) and the dissipative Newmark rule
//!   γ = [`PREDICTOR_GAMMA`]:
//!   it damps the start-up ringing of the stiff plate modes (ωΔt of 1–3,
//!   undamped by the average-acceleration rule), which otherwise costs
//!   ~6 Newton iterations per step and leaves the predicted X far from
//!   periodic; no reported cycle is marched with it. Where shooting from
//!   that prediction fails, it is run once more from a plain (γ = ½)
//!   prediction ([`PREDICTOR_GAMMAS`]): the two fail at different designs
//!   near the resonances. The Newton
//!   step is limited to a trust radius that halves when a step fails to
//!   reduce ‖G‖∞ and doubles after a good one; between monodromy cycles
//!   the Newton matrix B ≈ M − I is updated by Broyden's rank-one secant
//!   formula after every accepted cycle from a mismatch below
//!   `SECANT_BELOW` (chord–Broyden iterations, a plain cycle each) while
//!   ‖G‖ shrinks to at most [`CHORD_RATIO`] of the last per cycle, and M
//!   is rebuilt otherwise; a search that converges just under the
//!   tolerance on a cycle with its monodromy takes one more Newton step
//!   with it (`POLISH`). Each shooting cycle starts its steps' Newton
//!   iterations from the previous cycle corrected by the step
//!   sensitivities of the last monodromy cycle
//!   ([`super::cycle::Options::reference`]), and a
//!   cycle that only steers the search is solved to a tolerance
//!   proportional to the mismatch (`INEXACT_FACTOR`), a predictor cycle
//!   to [`PREDICTOR_TOL`]; the cycle expected
//!   to converge is solved to full accuracy and run with its monodromy
//!   unless the last one was built within [`FLOQUET_OFFSET`] of it, so the
//!   reported stability is that of the converged orbit to that distance; a
//!   cycle on a symmetric orbit takes its second half's partial derivatives
//!   from its first half mirrored ([`MIRROR_LIMIT`]).
//! - `half-period` (default): where the equations have the half-period symmetry
//!   ([`Dynamics::half_period_reflection`], R) and a cycle an even number
//!   of steps, `shooting` that first solves the half-period map
//!   Ψ(X) = R X(T/2) = X instead, by the same Newton iteration on half
//!   cycles (∂Ψ/∂X = R T_h, T_h the first half's transition matrix): the
//!   cycle map is Φ = Ψ ∘ Ψ for every state, so a fixed point of Ψ is a
//!   symmetric periodic orbit, its full cycle is the first half followed by
//!   the second marched from Ψ(X) and reflected, and its monodromy is
//!   (R T_h)² (`Search::unfold`). That answer is kept when it converges on
//!   a stable orbit; otherwise (an unstable symmetric orbit, where an
//!   asymmetric one may attract the wing, or no convergence) the shooting
//!   on Φ runs from the same prediction, as `shooting` would.
//!   In both, when Newton stalls the search falls back to Anderson mixing
//!   from the best state reached.
//! - `anderson`: Anderson mixing of the cycle-start states ([`super::anderson`]).
//! - `none`: plain marching, cycle after cycle.
//!
//! The undamped in-plane mode u (docs/model.md §5): its Floquet multipliers are a
//! pair e^{±iθ} on the unit circle, θ ≠ 0 (mod 2π) unless u resonates with a
//! harmonic of the drive, so (M − I) is invertible in that mode and Newton
//! solves for the periodic (u, u̇) directly. The solve uses the SVD of
//! (M − I) with singular values below [`SINGULAR_CUTOFF`]·σ_max dropped (the
//! minimum-norm step), so a u multiplier at 1 (resonance) leaves that
//! direction where it is instead of a huge step; see docs/numerics.md.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use super::anderson::Anderson;
use super::cycle::{march, CycleError, Marched, Monodromy, Options, Steps, NX};
use super::newmark::Newmark;
pub use super::state::Scale;
use super::state::State;
use super::record::Stats;
use crate::params::Acceleration;
use super::dynamics::Dynamics;
use crate::physics::{DofVec, NDOF};

/// Largest Anderson step beyond the plain iterate, in units of the current
/// cycle-start mismatch.
const MAX_EXTRAPOLATION: f64 = 10.0;

/// Cycles without a new smallest mismatch before the mixing is restarted.
const STALL_CYCLES: usize = 8;
/// Plain cycles marched after a stall, before mixing resumes.
const PLAIN_CYCLES: usize = 4;

/// Plain marching gives up when the mismatch has not halved for this many
/// cycles (a lightly damped transient decays slowly), or sooner when its
/// trend cannot reach the tolerance within the cycle budget
/// ([`beyond_budget`]).
const GIVE_UP_CYCLES: usize = 50;
/// Anderson mixing gives up sooner: where it converges it halves the
/// mismatch within a few cycles; where the motion does not settle (e.g.
/// chaotic flapping near the primary resonance) more cycles only cost time.
const GIVE_UP_MIXING: usize = 25;

/// Plain cycles from rest before the first Newton step.
pub const PREDICTOR_CYCLES: usize = 4;
/// The predictor cycles take 1/`PREDICTOR_COARSENING` of the steps per
/// cycle, but at least [`PREDICTOR_MIN_STEPS`] (never more than the cycle's).
pub const PREDICTOR_COARSENING: usize = 4;
/// The fewest steps per predictor cycle.
pub const PREDICTOR_MIN_STEPS: usize = 100;

/// Steps per predictor cycle for cycles of `steps` steps.
pub fn predictor_steps(steps: usize) -> usize {
    (steps / PREDICTOR_COARSENING).max(PREDICTOR_MIN_STEPS.min(steps))
}

/// Keep the Broyden-updated Newton matrix while ‖G‖ shrinks to at most
/// this share of the last per cycle; rebuild the monodromy otherwise. A
/// chord cycle costs about a seventh of a monodromy cycle and each secant
/// update improves the next step, so a slow contraction still pays
/// (docs/numerics.md compares the variants measured).
pub const CHORD_RATIO: f64 = 0.9;
/// The contraction expected of the first Newton step after a monodromy is
/// built (its steering tolerance and whether it is run as the last cycle).
const NEWTON_CONTRACTION: f64 = 0.1;
/// Step tolerance of the predictor cycles, relative to the acceleration
/// scale (their end only predicts X; Newton corrects it).
pub const PREDICTOR_TOL: f64 = 0.1;
/// Newmark's γ in the predictor cycles (β = (γ + ½)²/4): numerical
/// dissipation of the stiff modes' start-up ringing; see [`Newmark::dissipative`].
pub const PREDICTOR_GAMMA: f64 = 0.6;
/// The predictors tried in turn from rest: the dissipative one, then plain
/// average acceleration (γ = ½, the rule of the reported cycles), whose
/// different start state lets Newton converge where the first failed (the
/// two fail at different designs near the resonances).
pub const PREDICTOR_GAMMAS: [f64; 2] = [PREDICTOR_GAMMA, 0.5];
/// Initial trust radius of the Newton step (scaled units, ∞-norm).
const TRUST_RADIUS: f64 = 0.5;
/// Relative singular-value cutoff of the Newton solve.
pub const SINGULAR_CUTOFF: f64 = 1e-12;
/// The Floquet multipliers may come from a monodromy built on a cycle that
/// began this close (scaled ∞-norm) to the periodic state (the multipliers
/// move by O(distance)); farther, the orbit's own cycle is run with it.
pub const FLOQUET_OFFSET: f64 = 1e-4;
/// How far (scaled ∞-norm) a sensitivity cycle's second-half state may be
/// from the mirror image of the first-half state half a period earlier to
/// take its reflected partial derivatives ([`super::cycle::Options::mirror`]):
/// a hundredth of [`FLOQUET_OFFSET`], to which the cycle's mirror offset
/// counts. Only a cycle on a symmetric orbit, converged to about the
/// tolerance, comes this close, so the steering cycles keep their exact
/// monodromies and the search its path (docs/numerics.md, *Half-period
/// symmetry*).
pub const MIRROR_LIMIT: f64 = 1e-6;
/// The secant updates are made only from states with a mismatch below
/// this (scaled ∞-norm), where the cycle map is nearly linear over a step;
/// farther out (e.g. the beetle's O(1) mismatches) a secant through a long
/// nonlinear step spoils B, and the chord keeps the last monodromy.
const SECANT_BELOW: f64 = 1e-2;
/// A search that converges on a cycle with its monodromy above this share
/// of the tolerance takes one more Newton step with that monodromy.
const POLISH: f64 = 1e-2;
/// Step tolerance of a steering cycle per unit of the current mismatch.
const INEXACT_FACTOR: f64 = 1e-3;
/// The loosest step tolerance of a steering cycle (relative).
const INEXACT_MAX: f64 = 1e-3;
/// Failed (rejected or non-contracting) Newton cycles before falling back to Anderson.
const NEWTON_FAILURES: usize = 6;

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
    /// A step of cycle `cycle` failed; `lowest` is the smallest cycle-start
    /// mismatch of the cycles the search completed before it (∞ if none):
    /// how near it came to a periodic state.
    Step {
        cycle: usize,
        error: CycleError,
        lowest: f64,
    },
    NotPeriodic { cycles: usize, residual: f64 },
}

/// The converged cycle (started from the periodic state) and the counters.
#[derive(Clone, Debug)]
pub struct Periodic {
    /// The final cycle, from `start`, with the step data ([`Marched::local`],
    /// [`Marched::matrices`]) and monodromy of the last cycle marched with
    /// tangents when that began within [`MIRROR_LIMIT`] of `start` (its
    /// distance in [`Marched::mirror_offset`]; on the half-period map the
    /// first half's step data, the second half's being their mirror images),
    /// else without them.
    pub cycle: Marched,
    /// The orbit's monodromy matrix and how far (scaled ∞-norm) from
    /// `start` the cycle it was built on began: 0 when it is the final
    /// cycle's, at most [`FLOQUET_OFFSET`] otherwise.
    pub monodromy: Option<(Monodromy, f64)>,
    /// The periodic cycle-start state X = (w, ẇ) (unscaled).
    pub start: (DofVec, DofVec),
    /// The solver that produced the final state (`anderson` when shooting
    /// fell back to it).
    pub solver: Acceleration,
    pub stats: Stats,
}

/// The cycle-start state of rest in the neutral position (the rigid thorax
/// imposes φ̇_w = φ̇(0)).
pub fn rest<M: Dynamics>(model: &M) -> (DofVec, DofVec) {
    let (mut w, mut wd) = (DofVec::zeros(), DofVec::zeros());
    model.prescribe(&model.input(0.0), &mut w, &mut wd, &mut DofVec::zeros());
    (w, wd)
}

/// The search state shared by the solvers: the model, the step rule, the
/// counters and the cycle budget.
struct Search<'a, M> {
    model: &'a M,
    nm: Newmark,
    set: &'a PeriodicSettings,
    scale: Scale,
    stats: Stats,
    /// The last shooting cycle and the tangents δẅ of the last one marched
    /// with them: the Newton start of each step of every later cycle
    /// ([`Options::reference`]), the Anderson fallback's included (it keeps
    /// the last shooting cycle; only the starts depend on it).
    reference: Option<Marched>,
    /// Those tangents (the step sensitivities) and the step matrices of
    /// the same cycle (each step's first Newton matrix in later cycles,
    /// [`Options::matrices`]).
    steps: Arc<Steps>,
    /// The last cycle marched with tangents.
    exact: Option<Exact>,
    /// Whether the shooting (not the predictor or the fallback) is running.
    shooting: bool,
    /// The reflection signs r while the shooting runs on the half-period
    /// map Ψ(X) = R X(T/2) ([`Search::predict_and_shoot`], [`Search::unfold`]).
    half: Option<DofVec>,
    /// The smallest cycle-start mismatch of any cycle completed so far
    /// (what a failed step reports, [`PeriodicError::Step`]).
    lowest: f64,
}

/// How accurately a cycle's steps are solved.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Accuracy {
    /// Newton to the full step tolerance ([`Newmark::new`]).
    Full,
    /// A cycle whose end only steers the search (an inexact-Newton cycle):
    /// the step tolerance is [`INEXACT_FACTOR`] × this mismatch, within
    /// [full, [`INEXACT_MAX`]] (relative to the acceleration scale).
    Steer(f64),
    /// A predictor cycle from rest: the loosest steering tolerance,
    /// Newmark's rule with this γ ([`PREDICTOR_GAMMAS`]) and this many
    /// steps ([`predictor_steps`], or the cycle's where those fail).
    Predict { gamma: f64, steps: usize },
}

/// The last cycle marched with tangents: its monodromy, the scaled start
/// it was built from, its [`Marched::mirror_offset`] and its step data.
struct Exact {
    monodromy: Monodromy,
    at: DVector<f64>,
    mirror: f64,
    steps: Arc<Steps>,
}

/// One evaluated cycle: start x, end g = Φ(x), mismatch ‖g − x‖∞.
struct Eval {
    x: DVector<f64>,
    g: DVector<f64>,
    residual: f64,
    cycle: Marched,
    /// Whether its steps were solved to the full tolerance.
    full: bool,
}

impl<M: Dynamics> Search<'_, M> {
    fn cycles_left(&self) -> bool {
        self.stats.cycles < self.set.max_cycles
    }

    /// Run one cycle from scaled x at full accuracy.
    fn eval(&mut self, x: &DVector<f64>, sensitivity: bool) -> Result<Eval, PeriodicError> {
        self.eval_at(x, sensitivity, Accuracy::Full)
    }

    /// Run one cycle from scaled x; once shooting has run a cycle, the steps
    /// start from [`Search::reference`].
    fn eval_at(
        &mut self,
        x: &DVector<f64>,
        sensitivity: bool,
        accuracy: Accuracy,
    ) -> Result<Eval, PeriodicError> {
        let (w0, wd0) = self.scale.unpack(x);
        // The rigid thorax's φ_w is prescribed: a state's φ_w entries are
        // those of the driver, whatever x says.
        let cycle = self.stats.cycles + 1;
        let mut nm = self.nm;
        if let Accuracy::Steer(mismatch) = accuracy {
            let rel = (INEXACT_FACTOR * mismatch).min(INEXACT_MAX);
            nm.tol = nm.tol.max(rel * nm.accel_scale);
        }
        let mut steps = self.set.steps_per_cycle;
        let half = self.half.filter(|_| self.shooting);
        if half.is_some() {
            steps /= 2;
        }
        if let Accuracy::Predict { gamma, steps: n } = accuracy {
            nm.tol = nm.tol.max(PREDICTOR_TOL * nm.accel_scale);
            steps = n;
            nm.dt = self.model.period() / steps as f64;
            nm = nm.dissipative(gamma);
        }
        let opts = Options {
            sensitivity,
            reference: self.reference.as_ref(),
            local: &self.steps.local,
            matrices: &self.steps.matrices,
            mirror: half.is_none().then_some(MIRROR_LIMIT),
        };
        let mut c = march(
            self.model,
            &nm,
            steps,
            (&w0, &wd0),
            opts,
            &mut self.stats,
        )
        .map_err(|error| PeriodicError::Step {
            cycle,
            error,
            lowest: self.lowest,
        })?;
        let end = match half {
            Some(r) => {
                // Ψ(X) = R X(T/2), ∂Ψ/∂X = R T_h.
                if let Some(m) = c.monodromy.as_mut() {
                    for i in 0..NX {
                        m.row_mut(i).scale_mut(r[i % NDOF]);
                    }
                }
                reflect(&c.end, &r, 0.0)
            }
            None => c.end,
        };
        if let Some(m) = c.monodromy {
            // Moved out of the cycle: only the search's copy is read.
            let steps = Arc::new(Steps {
                local: std::mem::take(&mut c.local),
                matrices: std::mem::take(&mut c.matrices),
            });
            if self.shooting {
                self.steps = Arc::clone(&steps);
            }
            self.exact = Some(Exact {
                monodromy: m,
                at: self.scale.pack(&w0, &wd0),
                mirror: c.mirror_offset,
                steps,
            });
        }
        if self.shooting {
            self.reference = Some(c.clone());
        }
        self.stats.cycles = cycle;
        let x = self.scale.pack(&w0, &wd0);
        let g = self.scale.pack(&end.w, &end.wd);
        let residual = (&g - &x).amax();
        self.stats.periodic_residual = residual;
        self.lowest = self.lowest.min(residual);
        Ok(Eval {
            x,
            g,
            residual,
            cycle: c,
            full: accuracy == Accuracy::Full,
        })
    }

    fn done(&mut self, e: Eval, solver: Acceleration) -> Periodic {
        let start = self.scale.unpack(&e.x);
        let distance = self.exact_distance(&e.x);
        let exact = self
            .exact
            .take()
            .zip(distance)
            .filter(|(_, d)| *d <= FLOQUET_OFFSET);
        let mut cycle = e.cycle;
        (cycle.local, cycle.matrices, cycle.monodromy) = (Vec::new(), Vec::new(), None);
        let monodromy = exact.as_ref().map(|(x, d)| (x.monodromy, *d));
        if let Some((x, d)) = exact.filter(|(_, d)| *d <= MIRROR_LIMIT) {
            // The search's own reference goes first, so the step data is moved.
            self.steps = Arc::default();
            let steps = Arc::try_unwrap(x.steps).unwrap_or_else(|s| (*s).clone());
            (cycle.local, cycle.matrices) = (steps.local, steps.matrices);
            (cycle.monodromy, cycle.mirror_offset) = (Some(x.monodromy), d);
        }
        Periodic {
            cycle,
            monodromy,
            start,
            solver,
            stats: self.stats.clone(),
        }
    }

    /// How far from scaled x the last monodromy was built: its start's
    /// distance plus its mirror offset.
    fn exact_distance(&self, x: &DVector<f64>) -> Option<f64> {
        self.exact
            .as_ref()
            .map(|x0| (&x0.at - x).amax() + x0.mirror)
    }

    /// Whether the last monodromy was built within [`FLOQUET_OFFSET`] of
    /// scaled x.
    fn exact_near(&self, x: &DVector<f64>) -> bool {
        self.exact_distance(x).is_some_and(|d| d <= FLOQUET_OFFSET)
    }

    /// Newton shooting from x; `Ok(Err(x))` hands the best state reached to
    /// the fallback.
    fn shoot(&mut self, x0: DVector<f64>) -> Result<Result<Periodic, DVector<f64>>, PeriodicError> {
        let eye = DMatrix::<f64>::identity(NX, NX);
        let scale = self.scale;
        // The Newton matrix B ≈ M − I (scaled): exact after a monodromy
        // cycle, secant-updated after an accepted chord cycle.
        let mut b = DMatrix::<f64>::zeros(NX, NX);
        // Whether B is the exact M − I of `best`.
        let mut current = true;
        let mut svd = None;
        let mut best = self.eval_at(&x0, true, Accuracy::Steer(f64::INFINITY))?;
        // Whether `best` is new since B was last formed from a monodromy
        // (its own, if it carries one, then replaces B once).
        let mut adopt = true;
        let mut radius = TRUST_RADIUS;
        let mut failures = 0;
        // Contraction of the last accepted step, and whether the next cycle
        // carries its monodromy.
        let mut ratio = NEWTON_CONTRACTION;
        loop {
            if let (true, Some(m)) = (adopt, best.cycle.monodromy.as_ref()) {
                b = scale.monodromy(m) - &eye;
                svd = crate::linalg::svd(&b);
            }
            adopt = false;
            if best.residual <= self.set.tol {
                let floquet = self.exact_near(&best.x);
                if !floquet || !best.full {
                    // Converged on a steering cycle, or far from the last
                    // monodromy: the orbit at full accuracy and its
                    // stability are wanted, so run it once more (and go on
                    // from there should it land above the tolerance).
                    let x = best.x.clone();
                    best = self.eval_at(&x, !floquet, Accuracy::Full)?;
                    current = best.cycle.monodromy.is_some();
                    adopt = true;
                    continue;
                }
                if let (Some(_), Some(s)) = (&best.cycle.monodromy, &svd) {
                    // Converged with the orbit's exact monodromy but maybe
                    // only just (a chord–Broyden finish): one Newton step
                    // with it leaves ‖G‖ far below the tolerance, so the
                    // orbit is reproducible even where it is unstable.
                    if best.residual > POLISH * self.set.tol && self.cycles_left() {
                        if let Some(dx) = newton_step(s, &best) {
                            match self.eval_at(&(&best.x + dx), false, Accuracy::Full) {
                                Ok(t) if t.residual < best.residual => best = t,
                                Ok(_) | Err(PeriodicError::Step { .. }) => {}
                                Err(e) => return Err(e),
                            }
                        }
                    }
                }
                let best = match self.half {
                    Some(r) => match self.unfold(best, r) {
                        Ok(Ok(full)) => full,
                        Ok(Err(g)) => return Ok(Err(g)),
                        Err(PeriodicError::Step { .. }) => return Ok(Err(x0)),
                        Err(e) => return Err(e),
                    },
                    None => best,
                };
                let solver = if self.half.is_some() {
                    Acceleration::HalfPeriod
                } else {
                    Acceleration::Shooting
                };
                return Ok(Ok(self.done(best, solver)));
            }
            if failures >= NEWTON_FAILURES {
                return Ok(Err(best.g));
            }
            if !self.cycles_left() {
                return Err(PeriodicError::NotPeriodic {
                    cycles: self.stats.cycles,
                    residual: best.residual,
                });
            }
            let Some(s) = svd.as_ref() else {
                return Ok(Err(best.g));
            };
            let Some(mut dx) = newton_step(s, &best) else {
                return Ok(Err(best.g));
            };
            let step = dx.amax();
            if step > radius {
                dx *= radius / step;
            }
            // Rebuild M when the chord iteration contracts slowly; the cycle
            // expected to converge is run at full accuracy, and with its
            // monodromy unless the last one was built within FLOQUET_OFFSET.
            let expected = ratio * best.residual;
            let last = expected <= self.set.tol;
            let x = &best.x + dx;
            let sensitivity = ratio > CHORD_RATIO || (last && !self.exact_near(&x));
            let accuracy = if last {
                Accuracy::Full
            } else {
                Accuracy::Steer(expected)
            };
            let trial = match self.eval_at(&x, sensitivity, accuracy) {
                Ok(t) => t,
                // A step into a state the integrator cannot march from:
                // shrink the trust region and try again from the best state.
                Err(PeriodicError::Step { .. }) => {
                    radius = 0.25 * step.min(radius);
                    failures += 1;
                    continue;
                }
                Err(err) => return Err(err),
            };
            if trial.residual < best.residual {
                if trial.cycle.monodromy.is_none() && best.residual <= SECANT_BELOW {
                    broyden(&mut b, &(&trial.x - &best.x), &(&trial.g - &trial.x - (&best.g - &best.x)));
                    svd = crate::linalg::svd(&b);
                }
                ratio = trial.residual / best.residual;
                if step >= radius {
                    radius *= 2.0;
                }
                if ratio > 0.5 {
                    failures += 1;
                }
                current = trial.cycle.monodromy.is_some();
                best = trial;
                adopt = true;
            } else if !current {
                // Rejected with a monodromy from an earlier state: rebuild it
                // at the best state (the same cycle once more) and retry.
                let x = best.x.clone();
                best = self.eval_at(&x, true, Accuracy::Steer(best.residual))?;
                current = true;
                adopt = true;
                ratio = NEWTON_CONTRACTION;
            } else {
                // Rejected with the exact monodromy: shorter steps.
                radius = 0.5 * step.min(radius);
                failures += 1;
            }
        }
    }

    /// The full cycle from a fixed point x of the half-period map: its first
    /// half (`e`, from x) and the second, marched from Ψ(x) = R X(T/2) and
    /// reflected (the equations' symmetry: Φ = Ψ ∘ Ψ for every state), and
    /// the monodromy (R T_h)² of the full cycle from the last half-period
    /// one, exact on the orbit to |Ψ(x) − x|, which counts to its
    /// distance. `Ok(Err(Ψ(x)))` when the full cycle's mismatch is above
    /// the tolerance.
    fn unfold(&mut self, e: Eval, r: DofVec) -> Result<Result<Eval, DVector<f64>>, PeriodicError> {
        let (w, wd) = self.scale.unpack(&e.g);
        let opts = Options {
            sensitivity: false,
            reference: Some(&e.cycle),
            local: &self.steps.local,
            matrices: &self.steps.matrices,
            mirror: None,
        };
        let cycle = self.stats.cycles + 1;
        let steps = self.set.steps_per_cycle / 2;
        let second = march(self.model, &self.nm, steps, (&w, &wd), opts, &mut self.stats)
            .map_err(|error| PeriodicError::Step {
            cycle,
            error,
            lowest: self.lowest,
        })?;
        self.stats.cycles = cycle;
        let shift = 0.5 * self.model.period();
        let mut full = e.cycle;
        full.states
            .extend(second.states.iter().map(|s| reflect(s, &r, shift)));
        full.end = reflect(&second.end, &r, shift);
        full.monodromy = None;
        full.local.clear();
        full.matrices.clear();
        if let Some(x) = self.exact.as_mut() {
            x.monodromy = x.monodromy * x.monodromy;
            x.mirror += e.residual;
        }
        let g = self.scale.pack(&full.end.w, &full.end.wd);
        let residual = (&g - &e.x).amax();
        self.stats.periodic_residual = residual;
        self.lowest = self.lowest.min(residual);
        if residual > self.set.tol {
            return Ok(Err(e.g));
        }
        Ok(Ok(Eval {
            x: e.x,
            g,
            residual,
            cycle: full,
            full: e.full,
        }))
    }

    /// `count` predictor cycles of `steps` steps with Newmark's γ from x
    /// (fewer when the cycle budget is short: the shooting keeps at least
    /// one cycle of what remains); the predicted cycle-start state.
    fn predict(
        &mut self,
        x: &DVector<f64>,
        gamma: f64,
        steps: usize,
        count: usize,
    ) -> Result<DVector<f64>, PeriodicError> {
        let left = self.set.max_cycles.saturating_sub(self.stats.cycles);
        let mut x = x.clone();
        for _ in 0..count.min(left.saturating_sub(1)) {
            x = self.eval_at(&x, false, Accuracy::Predict { gamma, steps })?.g;
        }
        Ok(x)
    }

    /// Forget the last shooting's cycle, step data and monodromy (another
    /// attempt, or another map, starts afresh).
    fn forget(&mut self) {
        (self.reference, self.exact) = (None, None);
        self.steps = Arc::default();
    }

    /// Predictor cycles with Newmark's γ (none on a warm start), then Newton
    /// shooting, with the search's shooting state reset first.
    fn predict_and_shoot(
        &mut self,
        mut x: DVector<f64>,
        warm: bool,
        gamma: f64,
    ) -> Result<Result<Periodic, DVector<f64>>, PeriodicError> {
        self.forget();
        let predictor = if warm { 0 } else { PREDICTOR_CYCLES };
        let full = self.set.steps_per_cycle;
        let coarse = predictor_steps(full);
        if predictor > 0 {
            // Coarse predictor cycles; where one of their steps fails (too
            // long a step for a large motion), the predictor starts over
            // with the full steps.
            x = match self.predict(&x, gamma, coarse, predictor) {
                Err(PeriodicError::Step { .. }) if coarse != full => {
                    self.predict(&x, gamma, full, predictor)?
                }
                other => other?,
            };
        }
        self.shooting = true;
        // On the half-period map first, where the equations have the
        // symmetry and a cycle has an even number of steps; where that
        // finds no symmetric periodic state, on the cycle map.
        let r = self
            .model
            .half_period_reflection()
            .filter(|_| self.set.acceleration == Acceleration::HalfPeriod)
            .filter(|_| self.set.steps_per_cycle.is_multiple_of(2));
        if r.is_some() {
            self.half = r;
            let shot = self.shoot(x.clone());
            self.half = None;
            // A stable symmetric orbit is the answer; an unstable one is
            // not (an asymmetric orbit may attract the wing), nor a search
            // that found none: the cycle map's search from x decides.
            if let Ok(Ok(p)) = shot {
                if stable(&p, &self.scale) {
                    self.shooting = false;
                    return Ok(Ok(p));
                }
            }
            self.forget();
        }
        let shot = self.shoot(x);
        self.shooting = false;
        shot
    }

    /// Anderson mixing (`anderson`) or plain marching (`none`) from x.
    fn mix(&mut self, mut x: DVector<f64>, anderson_on: bool) -> Result<Periodic, PeriodicError> {
        let solver = if anderson_on {
            Acceleration::Anderson
        } else {
            Acceleration::None
        };
        let mut anderson = Anderson::new(NDOF);
        let mut residual = f64::INFINITY;
        // The end state of the last completed cycle: a state the wing really
        // reaches, to fall back on when a mixed start state fails.
        let mut reached: Option<DVector<f64>> = None;
        let (mut best, mut since_best, mut plain_left) = (f64::INFINITY, 0, 0);
        // Progress: the lowest mismatch, and the cycles since it last halved.
        let (mut lowest, mut since_lowest) = (f64::INFINITY, 0);
        let give_up = |cycles, residual| PeriodicError::NotPeriodic { cycles, residual };
        let mut first = true;
        while self.cycles_left() {
            let e = match self.eval(&x, false) {
                Ok(e) => e,
                Err(error) => match reached.take() {
                    // An extrapolated start failed: restart plainly from there.
                    Some(g) if anderson_on => {
                        anderson = Anderson::new(NDOF);
                        x = g;
                        continue;
                    }
                    _ => return Err(error),
                },
            };
            residual = e.residual;
            if residual <= self.set.tol {
                // The orbit's stability: the converged start once more, with
                // its monodromy (the same cycle up to the step tolerance).
                // Should that repetition land just above the tolerance (an
                // unstable orbit magnifies the step errors), the converged
                // cycle is the one reported, with the repetition's monodromy.
                let fin = self.eval(&e.x, true)?;
                let reported = if fin.residual <= self.set.tol {
                    fin
                } else {
                    self.stats.periodic_residual = e.residual;
                    e
                };
                return Ok(self.done(reported, solver));
            }
            if residual < 0.5 * lowest {
                (lowest, since_lowest) = (residual, 0);
            } else {
                since_lowest += 1;
                let give_up_cycles = if anderson_on {
                    GIVE_UP_MIXING
                } else {
                    GIVE_UP_CYCLES
                };
                let hopeless = !anderson_on
                    && beyond_budget(since_lowest, lowest, self.set.tol, self.set.max_cycles.saturating_sub(self.stats.cycles));
                if since_lowest >= give_up_cycles || hopeless {
                    return Err(give_up(self.stats.cycles, lowest.min(residual)));
                }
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
                plain_left = plain_left.max(PLAIN_CYCLES);
                since_best = 0;
                best = residual;
            }
            let g = e.g;
            x = if !anderson_on || first || plain_left > 0 {
                // Plain cycles first (from rest the map is far from linear)
                // and after a stall.
                plain_left = plain_left.saturating_sub(1);
                g.clone()
            } else {
                let next = anderson.next(&e.x, &g);
                // Distrust extrapolations far beyond the current mismatch.
                if (&next - &g).amax() > MAX_EXTRAPOLATION * residual {
                    anderson = Anderson::new(NDOF);
                    g.clone()
                } else {
                    next
                }
            };
            first = false;
            reached = Some(g);
        }
        Err(give_up(self.stats.cycles, residual))
    }
}

/// Whether plain marching's mismatch trend rules out reaching `tol` in the
/// `left` cycles of the budget: the lowest mismatch `lowest` has not halved
/// for `since` cycles, so at best it halves every `since` cycles from now on,
/// and the tolerance is still `since`·log₂(`lowest`/`tol`) cycles away.
fn beyond_budget(since: usize, lowest: f64, tol: f64, left: usize) -> bool {
    since as f64 * (lowest / tol).log2() > left as f64
}

/// Whether the orbit's multipliers say stable (none known: not).
fn stable(p: &Periodic, scale: &Scale) -> bool {
    p.monodromy
        .as_ref()
        .is_some_and(|(m, _)| super::floquet::analyse(&scale.monodromy(m)).stable)
}

/// State s reflected, R s, and `shift` later.
fn reflect(s: &State, r: &DofVec, shift: f64) -> State {
    State {
        t: s.t + shift,
        w: s.w.component_mul(r),
        wd: s.wd.component_mul(r),
        wdd: s.wdd.component_mul(r),
    }
}

/// The Newton step ΔX = −B⁻¹ G(X) at `e` from the SVD of B, singular
/// values below [`SINGULAR_CUTOFF`]·σ_max dropped; `None` when it is not
/// finite.
fn newton_step(s: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, e: &Eval) -> Option<DVector<f64>> {
    let cutoff = SINGULAR_CUTOFF * s.singular_values.max();
    s.solve(&(&e.x - &e.g), cutoff)
        .ok()
        .filter(|dx| dx.amax().is_finite())
}

/// Broyden's rank-one secant update of B ≈ ∂G/∂X after a step Δx that
/// changed G by ΔG: B ← B + (ΔG − B Δx) Δxᵀ / |Δx|² (the "good" update,
/// Dennis & Schnabel, Numerical Methods for Unconstrained Optimization,
/// §8.1): the least change of B for which B Δx = ΔG.
fn broyden(b: &mut DMatrix<f64>, dx: &DVector<f64>, dg: &DVector<f64>) {
    let n2 = dx.norm_squared();
    if n2 > 0.0 {
        let u = (dg - &*b * dx) / n2;
        *b += u * dx.transpose();
    }
}

/// Find the periodic steady state of `model`, starting from rest.
pub fn steady_state<M: Dynamics>(model: &M, set: &PeriodicSettings) -> Result<Periodic, PeriodicError> {
    steady_state_from(model, set, None)
}

/// Find the periodic steady state of `model` from the cycle-start state
/// `start` (a warm start, e.g. a neighbouring design's periodic state), or
/// from rest. A warm start skips the predictor cycles of `shooting`.
pub fn steady_state_from<M: Dynamics>(
    model: &M,
    set: &PeriodicSettings,
    start: Option<&(DofVec, DofVec)>,
) -> Result<Periodic, PeriodicError> {
    let period = model.period();
    let scale = Scale::of(model);
    let nm = Newmark::new(
        period,
        set.steps_per_cycle,
        scale.rate * scale.rate,
        model.length_scale(),
    );
    let mut search = Search {
        model,
        nm,
        set,
        scale,
        stats: Stats::default(),
        reference: None,
        steps: Arc::default(),
        exact: None,
        shooting: false,
        half: None,
        lowest: f64::INFINITY,
    };
    let (w, wd) = start.copied().unwrap_or_else(|| rest(model));
    let x = scale.pack(&w, &wd);
    match set.acceleration {
        Acceleration::None => search.mix(x, false),
        Acceleration::Anderson => search.mix(x, true),
        Acceleration::Shooting | Acceleration::HalfPeriod => {
            // A warm start has no predictor, so one attempt; from rest,
            // one per predictor. Then Anderson mixing from the best state
            // an attempt handed over, else the last attempt's error.
            let gammas = if start.is_some() {
                &PREDICTOR_GAMMAS[..1]
            } else {
                &PREDICTOR_GAMMAS[..]
            };
            let (mut handed, mut error) = (None, None);
            for (k, &gamma) in gammas.iter().enumerate() {
                if k > 0 && !search.cycles_left() {
                    break;
                }
                match search.predict_and_shoot(x.clone(), start.is_some(), gamma) {
                    Ok(Ok(p)) => return Ok(p),
                    Ok(Err(best)) => handed = handed.or(Some(best)),
                    Err(e) => error = Some(e),
                }
            }
            match (handed, error) {
                (Some(best), _) => search.mix(best, true),
                (None, Some(e)) => Err(e),
                (None, None) => unreachable!("every attempt returns or records"),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Broyden's update is the least change of B that satisfies the secant
    /// equation (Dennis & Schnabel §8.1): B₊ Δx = ΔG, and B₊ v = B v for
    /// every v ⊥ Δx.
    #[test]
    fn broyden_update_meets_the_secant_equation_and_changes_nothing_else() {
        let n = 5;
        let mut b = DMatrix::from_fn(n, n, |i, j| 1.0 / (1.0 + i as f64 + 2.0 * j as f64));
        let b0 = b.clone();
        let dx = DVector::from_fn(n, |i, _| (i as f64 - 1.5) * 0.3);
        let dg = DVector::from_fn(n, |i, _| (2.0 * i as f64).sin());
        broyden(&mut b, &dx, &dg);
        assert!((&b * &dx - &dg).amax() < 1e-14);
        // A vector orthogonal to Δx: e_0 minus its projection on Δx.
        let e0 = DVector::from_fn(n, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let v = &e0 - &dx * (dx.dot(&e0) / dx.norm_squared());
        assert!(v.dot(&dx).abs() < 1e-15);
        assert!((&b * &v - &b0 * &v).amax() < 1e-14);
    }
}
