//! Newmark's average-acceleration method (γ = ½, β = ¼) on the implicit
//! equations f(w, ẇ, ẅ; t) = 0:
//!
//! w₊ = w + Δt ẇ + Δt² [(½ − β) ẅ + β ẅ₊],  ẇ₊ = ẇ + Δt [(1 − γ) ẅ + γ ẅ₊],
//!
//! solved for ẅ₊ by Newton–Raphson with the exact step matrix
//!
//! S = ∂f/∂ẅ + γΔt ∂f/∂ẇ + βΔt² ∂f/∂w
//!
//! from [`Dynamics::step_matrix`] (for the wing, dual numbers through the
//! residual; no finite differences). S is LU-factorised and reused over
//! steps while Newton contracts quickly (modified Newton): it is rebuilt at
//! the current iterate when the correction grows, at the next iterate when
//! it contracts by less than [`REFRESH_RATIO`]. A cycle that propagates
//! tangents ([`super::cycle`]) forms S at every converged step from the
//! partial derivatives it needs anyway ([`Newmark::matrix_of`]) and hands
//! it to the next step's Newton iteration.
//! The Newton start is the caller's: a damped extrapolation of ẅ
//! ([`PREDICTOR_SLOPE`]) or an earlier cycle's ẅ at the same instant
//! ([`super::cycle`]).
//!
//! Stopping rule (Hairer & Wanner, Solving ODEs II, §IV.8, as in their
//! RADAU5): stop when η‖δ‖ ≤ tol, with η = θ/(1 − θ) from the observed
//! contraction θ of the matrix in use. The first iteration of a step has no
//! θ of its own and uses the previous step's η raised to the power 0.8
//! ([`Carry::eta`]; the power moves an old small η towards 1, so a step
//! every few re-measures θ); without one it needs ‖δ‖ ≤ tol.

use super::dynamics::Dynamics;
use crate::physics::model::Tangent;
use crate::physics::{dof, DofMat, DofVec, NDOF};

type Lu = nalgebra::LU<f64, nalgebra::Const<NDOF>, nalgebra::Const<NDOF>>;

/// The factorised step matrix S, carried from step to step.
#[derive(Clone, Debug)]
pub struct Jacobian {
    lu: Lu,
}

/// What a step's Newton iteration hands on to the next step.
#[derive(Clone, Debug, Default)]
pub struct Carry {
    /// The factorised step matrix to start with (rebuilt when `None`).
    pub jac: Option<Jacobian>,
    /// The last observed η = θ/(1 − θ) of a reused matrix (θ the contraction
    /// ‖δ_k‖/‖δ_{k−1}‖), for the first iteration's stopping test.
    pub eta: Option<f64>,
}

impl Jacobian {
    /// Solve S x = b.
    pub fn solve(&self, b: &DofVec) -> Option<DofVec> {
        self.lu.solve(b)
    }

    /// Solve S X = B for several right-hand sides.
    pub fn solve_many<const C: usize>(
        &self,
        b: &nalgebra::SMatrix<f64, NDOF, C>,
    ) -> Option<nalgebra::SMatrix<f64, NDOF, C>> {
        self.lu.solve(b)
    }
}

/// Slope of the Newton start ẅ₊ ≈ ẅ + c (ẅ − ẅ₋). The start's error is
/// dominated by the ringing of the stiff, lightly damped twist mode (ωΔt of
/// 1–3, a discrete phase θ of π/2–2π/3 per step), not by the smooth forced
/// response: for a sequence e^{inθ} the error |e^{iθ} − 1 − c(1 − e^{−iθ})|
/// is least near c = −½ at θ = 2π/3, while linear extrapolation (c = 1) is
/// worst. On the benchmark spread (`examples/spread.rs`) c = −½ takes 5 %
/// (median) fewer residual evaluations per step than c = 1 (−10 % on the
/// default problem); only the Newton start changes, not the solution.
pub const PREDICTOR_SLOPE: f64 = -0.5;
/// Rebuild the step matrix when Newton contracts by less than this.
pub const REFRESH_RATIO: f64 = 0.4;
use super::record::Stats;
pub use super::state::State;

/// Newmark parameters and the Newton stopping rule.
#[derive(Clone, Copy, Debug)]
pub struct Newmark {
    pub dt: f64,
    pub beta: f64,
    pub gamma: f64,
    /// Stop when the scaled correction ‖δẅ‖∞ ≤ tol.
    pub tol: f64,
    pub max_iterations: usize,
    /// Divides ẅ_u in the scaled norm (u is a length, the rest are angles).
    pub u_scale: f64,
    /// Typical angular acceleration (2πf)², for tolerances and FD steps.
    pub accel_scale: f64,
}

/// Why a step failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// A non-finite residual or correction: `coordinate` is the first
    /// coordinate (an index of [`dof::NAMES`]) where it appeared; `None` for
    /// a singular step matrix.
    NonFinite { coordinate: Option<usize> },
    /// Newton did not converge; `coordinate` had the largest scaled
    /// correction at the last iteration (an index of [`dof::NAMES`]).
    NoConvergence {
        iterations: usize,
        correction: f64,
        coordinate: usize,
    },
}

impl Newmark {
    /// Average acceleration with `steps` per period `period`.
    pub fn new(period: f64, steps: usize, accel_scale: f64, u_scale: f64) -> Newmark {
        Newmark {
            dt: period / steps as f64,
            beta: 0.25,
            gamma: 0.5,
            tol: 1e-7 * accel_scale,
            max_iterations: 50,
            u_scale,
            accel_scale,
        }
    }

    /// The same rule with γ > ½ and β = (γ + ½)²/4: unconditionally stable
    /// and dissipative (Hughes, The Finite Element Method, §9.1), first-order
    /// accurate; it damps modes with ωΔt ≳ 1 within a few steps and the
    /// drive-frequency motion (ωΔt ≈ 2π/N) by a damping ratio of only about
    /// (γ − ½)·π/N.
    pub fn dissipative(self, gamma: f64) -> Newmark {
        Newmark {
            gamma,
            beta: 0.25 * (gamma + 0.5) * (gamma + 0.5),
            ..self
        }
    }

    /// The coordinate of the largest scaled entry of x.
    fn largest(&self, x: &DofVec) -> usize {
        (0..NDOF)
            .max_by(|&a, &b| {
                let s = |i: usize| (x[i] / if i == dof::U { self.u_scale } else { 1.0 }).abs();
                s(a).total_cmp(&s(b))
            })
            .unwrap_or(0)
    }

    fn scaled_norm(&self, x: &DofVec) -> f64 {
        (0..x.len())
            .map(|i| {
                if i == dof::U {
                    x[i] / self.u_scale
                } else {
                    x[i]
                }
                .abs()
            })
            .fold(0.0, nan_max)
    }

    /// The exact step matrix S = ∂f/∂ẅ + c_v ∂f/∂ẇ + c_q ∂f/∂w at (w, ẇ, ẅ)
    /// from [`Dynamics::step_matrix`], factorised.
    fn jacobian(
        &self,
        model: &impl Dynamics,
        x: (&DofVec, &DofVec, &DofVec),
        c: (f64, f64),
        stats: &mut Stats,
    ) -> Jacobian {
        stats.jacobians += 1;
        factorise(model, model.step_matrix(x, c), stats)
    }

    /// S = ∂f/∂ẅ + c_v ∂f/∂ẇ + c_q ∂f/∂w from given partial derivatives
    /// (coefficients c, [`Newmark::coefficients`]; (0, 0) at the cycle
    /// start), factorised: the matrix of the tangent propagation
    /// ([`super::cycle`]), which also starts the next step's Newton iteration.
    pub fn matrix_of(
        &self,
        model: &impl Dynamics,
        t: &Tangent,
        (c_q, c_v): (f64, f64),
        stats: &mut Stats,
    ) -> Jacobian {
        factorise(model, t.f_wdd + t.f_wd * c_v + t.f_w * c_q, stats)
    }

    /// Solve f(w, ẇ, ẅ) = 0 for ẅ with w = wp + c_q ẅ, ẇ = vp + c_v ẅ,
    /// starting from `guess`; returns the new state. The factorised
    /// step matrix in `jac` is reused from earlier steps while Newton
    /// contracts by at least [`REFRESH_RATIO`] per iteration, and rebuilt
    /// otherwise: at the current iterate, before stepping, when the
    /// correction grows; at the next iterate when it merely contracts slowly.
    /// `carry.jac` is left holding the matrix last used.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        model: &impl Dynamics,
        t: f64,
        (wp, vp): (&DofVec, &DofVec),
        c: (f64, f64),
        guess: &DofVec,
        carry: &mut Carry,
        stats: &mut Stats,
    ) -> Result<State, StepError> {
        let d = &model.input(t);
        // The first iteration's η: the previous step's, raised to 0.8.
        let first_eta = carry.eta.map(|e| e.max(f64::EPSILON).powf(0.8));
        let at = |a: &DofVec| {
            let (mut w, mut wd, mut wdd) = (wp + a * c.0, vp + a * c.1, *a);
            model.prescribe(d, &mut w, &mut wd, &mut wdd);
            (w, wd, wdd)
        };
        let rigid = model.pinned();
        let mut a = *guess;
        let mut prev = f64::INFINITY;
        let mut fresh = false;
        for it in 1..=self.max_iterations {
            let (w, wd, wdd) = at(&a);
            let mut r = model.residual(d, &w, &wd, &wdd);
            stats.residual_evaluations += 1;
            stats.newton_iterations += 1;
            if rigid {
                r[dof::PHI_W] = 0.0;
            }
            let here = (&w, &wd, &wdd);
            // Whether this iteration uses the matrix of the previous one.
            let mut same = it > 1;
            let j = match carry.jac.take() {
                Some(j) => j,
                None => {
                    (fresh, same) = (true, false);
                    self.jacobian(model, here, c, stats)
                }
            };
            let singular = StepError::NonFinite { coordinate: None };
            let mut delta = j.solve(&(-r)).ok_or(singular)?;
            let mut corr = self.scaled_norm(&delta);
            let mut j = j;
            // A carried-over matrix whose correction grows (or is not
            // finite) is rebuilt here, at the current iterate, before its
            // step is taken: a diverging step would move the iterate far
            // away, where the rebuilt matrix would then be formed.
            if !fresh && (corr > prev || !corr.is_finite()) {
                j = self.jacobian(model, here, c, stats);
                delta = j.solve(&(-r)).ok_or(singular)?;
                corr = self.scaled_norm(&delta);
                (fresh, same) = (true, false);
            }
            if !corr.is_finite() {
                let bad = |v: &DofVec| (0..NDOF).find(|&i| !v[i].is_finite());
                return Err(StepError::NonFinite {
                    coordinate: bad(&r).or_else(|| bad(&delta)),
                });
            }
            // Converged when the correction, or the error left after it,
            // η‖δ‖ with η = θ/(1 − θ) and θ the observed contraction of the
            // same matrix (Hairer & Wanner, Solving ODEs II, §IV.8), is
            // ≤ tol; the first iteration uses the previous step's η.
            let theta = corr / prev;
            let left = if same && theta < 1.0 {
                let eta = theta / (1.0 - theta);
                carry.eta = Some(eta);
                eta * corr
            } else if it == 1 && !fresh {
                first_eta.map_or(corr, |e| e.min(1.0) * corr)
            } else {
                corr
            };
            if corr <= self.tol || left <= self.tol {
                // Accept the corrected ẅ; the recorded histories are
                // evaluated at the accepted state
                // ([`super::record::TimeSeries::push`]).
                let (w, wd, wdd) = at(&(a + delta));
                carry.jac = Some(j);
                return Ok(State { t, w, wd, wdd });
            }
            if it == self.max_iterations {
                return Err(StepError::NoConvergence {
                    iterations: it,
                    correction: corr,
                    coordinate: self.largest(&delta),
                });
            }
            a += delta;
            // Slow contraction: rebuild the matrix at the next iterate.
            if corr <= REFRESH_RATIO * prev {
                carry.jac = Some(j);
            }
            prev = corr;
        }
        unreachable!("the loop returns on its last iteration")
    }

    /// The consistent acceleration at a given (t, w, ẇ): f is affine in ẅ.
    /// `carry` receives ∂f/∂ẅ there (the initial step's matrix).
    #[allow(clippy::too_many_arguments)]
    pub fn initial(
        &self,
        model: &impl Dynamics,
        t: f64,
        (w, wd): (&DofVec, &DofVec),
        guess: &DofVec,
        carry: &mut Carry,
        stats: &mut Stats,
    ) -> Result<State, StepError> {
        self.solve(model, t, (w, wd), (0.0, 0.0), guess, carry, stats)
    }

    /// The coefficients (c_q, c_v) = (βΔt², γΔt) of ẅ₊ in w₊ and ẇ₊.
    pub fn coefficients(&self) -> (f64, f64) {
        (self.beta * self.dt * self.dt, self.gamma * self.dt)
    }

    /// The explicit parts (w_p, ẇ_p) of w₊ and ẇ₊: w₊ = w_p + βΔt² ẅ₊,
    /// ẇ₊ = ẇ_p + γΔt ẅ₊. Linear in (w, ẇ, ẅ), so it also maps tangents.
    pub fn predict<C: nalgebra::Dim, St>(
        &self,
        w: &nalgebra::Matrix<f64, nalgebra::Const<NDOF>, C, St>,
        wd: &nalgebra::Matrix<f64, nalgebra::Const<NDOF>, C, St>,
        wdd: &nalgebra::Matrix<f64, nalgebra::Const<NDOF>, C, St>,
    ) -> (
        nalgebra::OMatrix<f64, nalgebra::Const<NDOF>, C>,
        nalgebra::OMatrix<f64, nalgebra::Const<NDOF>, C>,
    )
    where
        St: nalgebra::Storage<f64, nalgebra::Const<NDOF>, C>,
        nalgebra::DefaultAllocator: nalgebra::allocator::Allocator<nalgebra::Const<NDOF>, C>,
    {
        let (dt, b, g) = (self.dt, self.beta, self.gamma);
        (
            w + wd * dt + wdd * (dt * dt * (0.5 - b)),
            wd + wdd * (dt * (1.0 - g)),
        )
    }

    /// The default Newton start ẅ₊ ≈ ẅ + [`PREDICTOR_SLOPE`] (ẅ − ẅ₋) from
    /// the previous step's `prev_wdd` when given (else ẅ of `s`).
    pub fn extrapolate(s: &State, prev_wdd: Option<&DofVec>) -> DofVec {
        prev_wdd.map_or(s.wdd, |p| s.wdd + (s.wdd - p) * PREDICTOR_SLOPE)
    }

    /// One step from `s`, Newton starting from `guess` (e.g.
    /// [`Newmark::extrapolate`]); the reused step matrix is `carry.jac`.
    pub fn step(
        &self,
        model: &impl Dynamics,
        s: &State,
        guess: &DofVec,
        carry: &mut Carry,
        stats: &mut Stats,
    ) -> Result<State, StepError> {
        let (wp, vp) = self.predict(&s.w, &s.wd, &s.wdd);
        let st = self.solve(
            model,
            s.t + self.dt,
            (&wp, &vp),
            self.coefficients(),
            guess,
            carry,
            stats,
        )?;
        stats.steps += 1;
        Ok(st)
    }
}

/// The larger of m and v, or NaN if v is (f64::max would drop a NaN): the
/// fold of the scaled ∞-norms, so a non-finite state is never "small".
pub(super) fn nan_max(m: f64, v: f64) -> f64 {
    if v > m || v.is_nan() {
        v
    } else {
        m
    }
}

/// LU-factorise a step matrix (a prescribed φ_w's row and column pinned).
fn factorise(model: &impl Dynamics, mut s: DofMat, stats: &mut Stats) -> Jacobian {
    stats.factorizations += 1;
    if model.pinned() {
        pin_first(&mut s);
    }
    Jacobian { lu: s.lu() }
}

/// Replace row and column 0 by the identity (φ_w prescribed).
fn pin_first(s: &mut DofMat) {
    s.row_mut(dof::PHI_W).fill(0.0);
    s.column_mut(dof::PHI_W).fill(0.0);
    s[(dof::PHI_W, dof::PHI_W)] = 1.0;
}
