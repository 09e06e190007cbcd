//! Gradient-based SQP with a damped-BFGS Hessian and an l1-merit line
//! search (method `sqp`; docs/optimizers.md, *sqp*).
//!
//! The method works in the unit box u ∈ [0, 1]ⁿ of its region [l, h]
//! (uⱼ = (xⱼ − lⱼ)/(hⱼ − lⱼ)),
//! on the minimisation form F = −f, with the derivatives of
//! [`derivatives`]: the problem's gradients where it supplies them, forward
//! differences through the runner where it does not. At the iterate u:
//!
//! 1. **QP.** The step d solves
//!
//!    minimise ½ dᵀBd + ∇Fᵀd  s.t.  gᵢ + ∇gᵢᵀd ≥ 0,  −u ≤ d ≤ 1 − u,  |dⱼ| ≤ Δ,
//!
//!    with B the damped-BFGS approximation of the Lagrangian's Hessian
//!    ([`bfgs`]) from B₀ = I in the problem's coordinates (diag((hⱼ −
//!    lⱼ)²) in the unit box, as SLSQP starts) or, when the caller asks
//!    ([`Local`]; the global method's polish does), from the Lagrangian
//!    Hessian of differences of the exact gradients ([`initial_hessian`]),
//!    solved by Clarabel through the surrogate method's [`Subproblem`]
//!    (its trust region set wider than the box, so inactive; when the
//!    linearised constraints have no solution in the box, its restoration
//!    step minimises their l1 violation first). The QP's duals are the
//!    multipliers λ ≥ 0. The step bound Δ starts at 1 (or the caller's),
//!    doubles (up to 1) after a full step and is max(2α‖d‖∞,
//!    [`MIN_BOUND`]) after a step the line search shortened to α.
//! 2. **KKT test.** With those λ, the residuals of [`Kkt`] (stationarity
//!    of the Lagrangian projected on the active bounds, complementarity,
//!    feasibility) are filed with the runner; the run has `Converged` when
//!    the largest is ≤ `tol`, and stops with `Tolerance` when the step is
//!    shorter than `tol` (∞-norm, unit box) without passing it. A final
//!    iterate that violates constraints by rounding is followed by one
//!    evaluation that corrects their linearisation twice over, so the run
//!    ends with a feasible point beside it.
//! 3. **Line search** on the l1 merit φ(u) = F(u) + Σᵢ μᵢ max(0, −gᵢ(u))
//!    with penalties μᵢ = 2λᵢ, twice the QP's multipliers of this
//!    iteration: φ is an exact penalty with margin (Nocedal & Wright,
//!    *Numerical Optimization*, 2006, Th. 17.3: μᵢ > λᵢ), and d a descent
//!    direction of it (their Th. 18.2). The penalties follow the current
//!    multipliers, without the memory of an averaging rule (SLSQP's
//!    μᵢ ← max(λᵢ, (μᵢ + λᵢ)/2), D. Kraft, *A software package for
//!    sequential quadratic programming*, DFVLR-FB 88-28, 1988): averaged
//!    towards 2λᵢ, a penalty the start's multipliers raised stays high
//!    for several iterations and rejects steps the settled multipliers
//!    accept (HS18, docs/optimizers.md). Its directional derivative along
//!    d is
//!    D = ∇Fᵀd + Σᵢ μᵢ ((gᵢ + ∇gᵢᵀd)⁻ − gᵢ⁻); when the objective rises
//!    along d faster than half the penalised violation falls, the μᵢ of
//!    the constraints d reduces are raised until D ≤ −½ Σᵢ μᵢ (gᵢ⁻ −
//!    (gᵢ + ∇gᵢᵀd)⁻) < 0. The step length α starts
//!    at 1 and is accepted when φ(u + αd) ≤ φ(u) + 10⁻⁴ α D (Armijo); else
//!    α shrinks to the minimiser of the quadratic through φ(u), D and
//!    φ(u + αd), kept in [0.1α, 0.5α], and to α/2 when the evaluation
//!    failed (no periodic state, a NaN): a failure is a rejected trial.
//!    After [`MAX_TRIALS`] rejections B is reset to B₀ and the iteration is
//!    made again; a second failure in a row ends the run (`Stalled`).
//! 4. **Update.** At the accepted point the derivatives are taken again and
//!    B is updated with s = αd and the change of ∇ℒ = ∇F − Σ λᵢ∇gᵢ at the
//!    new λ. When the first line search after B₀ shortened its step, B₀'s
//!    scale was too small for the problem's curvature and the first update
//!    rescales it (Shanno–Phua, [`bfgs`]); after a full first step B₀ is
//!    kept, as SLSQP keeps it.
//!
//! Each iteration costs one evaluation and one gradient when the line
//! search takes the full step and the problem differentiates everything,
//! plus one evaluation per variable for the forward differences otherwise.

pub mod bfgs;
pub mod derivatives;

use nalgebra::{DMatrix, DVector};

use super::kkt::Kkt;
use super::runner::{Runner, Solver};
use super::settings::{Bounds, OptError, StopReason};
use super::surrogate::subproblem::Subproblem;
use bfgs::Bfgs;
use derivatives::Point;

/// Rejected trial steps of one line search before B is reset.
pub const MAX_TRIALS: usize = 8;
/// The Armijo fraction of the predicted merit decrease.
const ARMIJO: f64 = 1e-4;
/// The smallest step bound (∞-norm, unit box) a short step sets.
pub const MIN_BOUND: f64 = 0.01;
/// Clarabel's gap and feasibility tolerance for the QP.
const QP_TOL: f64 = 1e-10;
/// Distance (unit box) within which a QP step is put onto a bound.
const SNAP: f64 = 1e-7;
/// Halvings toward the box centre of a start point whose evaluation fails.
const START_SHRINKS: usize = 8;

/// The SQP method (see the module docs).
#[derive(Clone, Copy, Debug, Default)]
pub struct SqpSolver;

impl Solver for SqpSolver {
    fn run(&mut self, runner: &Runner<'_>) -> Result<StopReason, OptError> {
        let bounds = runner.bounds().clone();
        let start = runner.settings().start_point(&bounds);
        let tol = runner.settings().tol;
        let how = Local {
            tol,
            until: runner.budget(),
            bound: 1.0,
            curvature: false,
            margin: derivatives::MARGIN,
        };
        let (stop, last) = solve(runner, &bounds, &start, how);
        if let Some(i) = last {
            runner.mark_local_optimum(i);
        }
        Ok(stop)
    }
}

/// How one SQP solve runs.
#[derive(Clone, Copy, Debug)]
pub struct Local {
    /// The KKT residual that passes and the shortest step (unit box).
    pub tol: f64,
    /// No new iteration once the run has used this many evaluations.
    pub until: usize,
    /// The first step bound Δ (∞-norm, unit box of the region).
    pub bound: f64,
    /// Start from the Lagrangian Hessian of [`derivatives::hessians`]
    /// (n more evaluations, see [`initial_hessian`]) instead of B = I.
    pub curvature: bool,
    /// A constraint the problem does not differentiate is differenced
    /// (n more evaluations per iterate) where it holds by less than this
    /// ([`derivatives::MARGIN`] for method sqp); elsewhere the QP ignores
    /// it and the merit still rejects a step that breaks it.
    pub margin: f64,
}

/// One SQP solve inside `region` (the run's box, or a sub-box of it) from
/// `start`, as `how` says; returns why it stopped and the history index of
/// its final iterate.
pub fn solve(
    runner: &Runner<'_>,
    region: &Bounds,
    start: &[f64],
    how: Local,
) -> (StopReason, Option<usize>) {
    let Local {
        tol,
        until,
        bound,
        curvature,
        margin,
    } = how;
    let Some(mut x) = start_point(runner, region, start, margin) else {
        let stop = if runner.exhausted() {
            StopReason::Budget
        } else {
            StopReason::Stalled
        };
        return (stop, None);
    };
    let n = x.u.len();
    // B₀ = I in the problem's coordinates: diag((hⱼ − lⱼ)²) in the unit box.
    let widths = region.lower.iter().zip(&region.upper).map(|(l, h)| (h - l).powi(2));
    let b0 = DVector::from_iterator(n, widths);
    let mut bfgs = match curvature {
        true => initial_hessian(runner, region, &x)
            .map_or_else(|| Bfgs::new(b0.clone()), |b| Bfgs::from(b, b0.clone())),
        false => Bfgs::new(b0),
    };
    let mut fresh = true;
    let mut bound = bound.clamp(MIN_BOUND, 1.0);
    loop {
        if runner.exhausted() || runner.used() >= until {
            return (StopReason::Budget, Some(x.index));
        }
        let Some((d, lambda)) = qp(&x, &bfgs, bound) else {
            if fresh {
                return (StopReason::Stalled, Some(x.index));
            }
            bfgs.reset();
            fresh = true;
            continue;
        };
        let kkt = Kkt::at(x.index, &x.u, (x.f, &x.df), (&x.g, &x.dg), &lambda);
        let converged = kkt.residual() <= tol;
        runner.file_kkt(kkt);
        if converged || d.amax() <= tol {
            restore(runner, region, &x);
            let stop = if converged {
                StopReason::Converged
            } else {
                StopReason::Tolerance
            };
            return (stop, Some(x.index));
        }
        let m = x.g.len();
        // The penalties twice the QP's multipliers, then the raise that
        // makes d a descent direction of the merit (module docs, 3).
        let mut mu: Vec<f64> = lambda.iter().map(|l| 2.0 * l).collect();
        let v0: Vec<f64> = x.g.iter().map(|c| (-c).max(0.0)).collect();
        let vlin: Vec<f64> = x.g.iter().zip(&x.dg).map(|(c, a)| (-(c + a.dot(&d))).max(0.0)).collect();
        let slope = x.df.dot(&d);
        let weighted = |mu: &[f64]| (0..m).map(|j| mu[j] * (v0[j] - vlin[j])).sum::<f64>();
        let reduced: f64 = (0..m).map(|j| v0[j] - vlin[j]).sum();
        if reduced > 0.0 && slope - weighted(&mu) > -0.5 * weighted(&mu) {
            let need = 2.0 * slope / reduced;
            for j in 0..m {
                if v0[j] > vlin[j] {
                    mu[j] = mu[j].max(need);
                }
            }
        }
        let descent = slope - weighted(&mu);
        let accepted = if descent < 0.0 {
            line_search(runner, region, &x, &d, &mu, descent)
        } else {
            Search::Rejected
        };
        let full;
        let i = match accepted {
            Search::Accepted(i, alpha) => {
                full = alpha == 1.0;
                let taken = alpha * d.amax();
                bound = if alpha == 1.0 {
                    bound.max(2.0 * taken).min(1.0)
                } else {
                    (2.0 * taken).max(MIN_BOUND)
                };
                i
            }
            Search::Budget => return (StopReason::Budget, Some(x.index)),
            Search::Rejected if fresh => return (StopReason::Stalled, Some(x.index)),
            Search::Rejected => {
                bound = 1.0;
                bfgs.reset();
                fresh = true;
                continue;
            }
        };
        let Some(next) = derivatives::point(runner, region, i, margin) else {
            let stop = if runner.exhausted() {
                StopReason::Budget
            } else {
                StopReason::Stalled
            };
            return (stop, Some(x.index));
        };
        let s = &next.u - &x.u;
        let y = lagrangian_gradient(&next, &lambda) - lagrangian_gradient(&x, &lambda);
        bfgs.update(&s, &y, !full);
        fresh = false;
        x = next;
    }
}

/// Smallest eigenvalue of [`initial_hessian`], relative to its largest.
const EIGEN_FLOOR: f64 = 1e-3;

/// B₀ = H_F − Σ λᵢ H_gᵢ at `x` from [`derivatives::hessians`], with λ the
/// least-squares multipliers of the constraints that hold within
/// [`derivatives::MARGIN`] (∇F ≈ Σ λᵢ∇gᵢ, negative ones dropped), its
/// eigenvalues raised to [`EIGEN_FLOOR`] of the largest so that B₀ is
/// positive definite (the constraints bound the steps along directions of
/// negative curvature). `None` when the differences cannot be formed or
/// B₀ has no positive eigenvalue.
pub fn initial_hessian(runner: &Runner<'_>, region: &Bounds, x: &Point) -> Option<DMatrix<f64>> {
    let (hf, hg) = derivatives::hessians(runner, region, x)?;
    let near: Vec<usize> = (0..x.g.len())
        .filter(|&i| x.g[i] < derivatives::MARGIN && x.dg[i].amax() > 0.0)
        .collect();
    let mut b = hf;
    if !near.is_empty() {
        let n = x.u.len();
        let a = DMatrix::from_fn(n, near.len(), |j, c| x.dg[near[c]][j]);
        let lambda = a.pseudo_inverse(1e-12).ok()? * &x.df;
        for (c, &i) in near.iter().enumerate() {
            b -= lambda[c].max(0.0) * &hg[i];
        }
    }
    let eig = crate::linalg::symmetric_eigen(&(0.5 * (&b + b.transpose())))?;
    let top = eig.eigenvalues.max();
    if !(top > 0.0 && top.is_finite()) {
        return None;
    }
    let floored = eig.eigenvalues.map(|v| v.max(EIGEN_FLOOR * top));
    let v = &eig.eigenvectors;
    let out = v * DMatrix::from_diagonal(&floored) * v.transpose();
    Some(0.5 * (&out + out.transpose()))
}

/// The start point, or the first successful one of its halvings toward the
/// box centre, with its derivatives.
fn start_point(runner: &Runner<'_>, region: &Bounds, start: &[f64], margin: f64) -> Option<Point> {
    let centre = DVector::from_element(start.len(), 0.5);
    let mut u = DVector::from_vec(region.to_unit(&region.project(start)));
    for _ in 0..=START_SHRINKS {
        let i = runner.evaluate(&region.at_unit(u.as_slice()))?;
        if runner.record(i).outcome.is_ok() {
            return derivatives::point(runner, region, i, margin);
        }
        u = &centre + 0.5 * (&u - &centre);
    }
    None
}

/// At a final iterate that violates constraints by their rounding (SQP
/// meets an active constraint from either side), one evaluation at the
/// least-norm step that twice corrects their linearisation, u − Aᵀ(AAᵀ)⁻¹·2g
/// (A the violated constraints' gradients), so the run ends with a
/// feasible point beside it.
fn restore(runner: &Runner<'_>, region: &Bounds, x: &Point) {
    let violated: Vec<usize> = (0..x.g.len()).filter(|&i| x.g[i] < 0.0).collect();
    if violated.is_empty() {
        return;
    }
    let n = x.u.len();
    let a = nalgebra::DMatrix::from_fn(violated.len(), n, |r, j| x.dg[violated[r]][j]);
    let rhs = DVector::from_iterator(violated.len(), violated.iter().map(|&i| -2.0 * x.g[i]));
    let Ok(pinv) = a.pseudo_inverse(1e-12) else {
        return;
    };
    let u = (&x.u + pinv * rhs).map(|v| v.clamp(0.0, 1.0));
    if u.iter().all(|v| v.is_finite()) {
        runner.evaluate(&region.at_unit(u.as_slice()));
    }
}

/// The QP step (in the unit box, and within `bound` of u in every
/// coordinate) and its multipliers.
fn qp(x: &Point, bfgs: &Bfgs, bound: f64) -> Option<(DVector<f64>, Vec<f64>)> {
    let n = x.u.len();
    let lo = x.u.map(|v| (-v).max(-bound));
    let hi = x.u.map(|v| (1.0 - v).min(bound));
    let margins = vec![0.0; x.g.len()];
    let step = Subproblem {
        hessian: &bfgs.b,
        gradient: &x.df,
        values: &x.g,
        gradients: &x.dg,
        margins: &margins,
        lo: &lo,
        hi: &hi,
        delta: 2.0 * (n as f64).sqrt(),
        tol: QP_TOL,
    }
    .solve()?;
    // The interior-point solution meets an active bound only to its
    // tolerance: a step within SNAP of a bound goes onto it.
    let d = step.d.zip_zip_map(&lo, &hi, |v, l, h| {
        if v - l <= SNAP {
            l
        } else if h - v <= SNAP {
            h
        } else {
            v
        }
    });
    Some((d, step.multipliers))
}

/// ∇ℒ = ∇F − Σ λᵢ ∇gᵢ at `p`.
fn lagrangian_gradient(p: &Point, lambda: &[f64]) -> DVector<f64> {
    let mut r = p.df.clone();
    for (l, a) in lambda.iter().zip(&p.dg) {
        r -= *l * a;
    }
    r
}

/// How a line search ended.
enum Search {
    /// The history index of the accepted point and its step length α.
    Accepted(usize, f64),
    /// Every trial was rejected.
    Rejected,
    /// The budget ran out (or the run was stopped).
    Budget,
}

/// Backtracking on the l1 merit with penalty `rho` along `d` (directional
/// derivative `descent` < 0) from `x`.
fn line_search(
    runner: &Runner<'_>,
    region: &Bounds,
    x: &Point,
    d: &DVector<f64>,
    mu: &[f64],
    descent: f64,
) -> Search {
    let merit = |f: f64, g: &[f64]| f + mu.iter().zip(g).map(|(w, c)| w * (-c).max(0.0)).sum::<f64>();
    let phi0 = merit(x.f, &x.g);
    let mut alpha = 1.0_f64;
    for _ in 0..MAX_TRIALS {
        let u = (&x.u + alpha * d).map(|v| v.clamp(0.0, 1.0));
        let Some(i) = runner.evaluate(&region.at_unit(u.as_slice())) else {
            return Search::Budget;
        };
        match runner.record(i).outcome {
            Ok(e) => {
                let phi = merit(-e.objective, &e.constraints);
                if phi <= phi0 + ARMIJO * alpha * descent {
                    return Search::Accepted(i, alpha);
                }
                // Minimiser of the quadratic through φ(0), φ'(0) and φ(α).
                let curvature = phi - phi0 - descent * alpha;
                let shrink = if curvature > 0.0 {
                    -descent * alpha / (2.0 * curvature)
                } else {
                    0.5
                };
                alpha *= shrink.clamp(0.1, 0.5);
            }
            Err(_) => alpha *= 0.5,
        }
    }
    Search::Rejected
}
