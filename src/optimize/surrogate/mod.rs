//! Derivative-free trust-region SQP on quadratic models (method `surrogate`).
//!
//! The method follows **COBYQA** (T. M. Ragonneau, *Model-Based
//! Derivative-Free Optimization Methods and Software*, PhD thesis, Hong Kong
//! PolyU, 2022; Ragonneau & Zhang, COBYQA, 2023) in its main lines:
//!
//! 1. an initial design x₀, x₀ ± Δ₀eᵢ (one-sided at bounds, as BOBYQA),
//!    evaluated as one parallel batch;
//! 2. quadratic models of the objective and of every constraint, fitted by
//!    least-Frobenius-norm *updating* interpolation on the 2n+1 evaluated
//!    points nearest to the iterate ([`model`]);
//! 3. an SQP step: minimise a convex model of the Lagrangian subject to
//!    the linearised constraints, the box and ‖d‖ ≤ Δ, a second-order cone
//!    program solved by Clarabel, with a feasibility-restoration step when
//!    the linearised constraints miss the trust region ([`subproblem`]);
//! 4. a ratio test on the l1 exact-penalty merit, with μ raised from the
//!    multipliers, and Powell's two radii Δ ≥ ρ ([`trust_region`]);
//! 5. geometry-improving steps, when a step fails and the interpolation set
//!    is not Λ-poised in the trust region (Conn, Scheinberg & Vicente,
//!    *Introduction to Derivative-Free Optimization*, SIAM 2009, ch. 6):
//!    a far point, or the point of largest |ℓ_j| on the region, is replaced
//!    by the approximate maximiser of its Lagrange function.
//!
//! Differences from COBYQA: the interpolation set is not stored but
//! re-selected from the whole (memoised) history at every iteration, so
//! every evaluation — also PSO's in the hybrid method — can feed the
//! models, and the least-Frobenius-norm update is recomputed from scratch
//! (a (p+n+1)² KKT inverse, tiny for n ≤ 10) rather than updated; the
//! Byrd–Omojokun composite step is replaced by a single convex SOCP (the
//! Lagrangian Hessian projected onto the PSD cone, as the trust region
//! keeps steps bounded) with a Fletcher second-order correction from the
//! quadratic constraint models and a small interior margin κρ‖∇gᵢ‖ (κ = 10⁻³) so that
//! iterates stay *exactly* feasible on curved constraints; the merit is the
//! l1 (not l2) penalty; the iterate is the best merit point of the history.
//! Failed evaluations are never interpolated: they count as rejected steps.
//!
//! Stops: `Budget`; `Converged` when at the final resolution ρ_end =
//! tol·max(uᵢ−lᵢ) the model predicts no decrease beyond a short step with a
//! well-poised set; `Tolerance` when steps keep failing at ρ_end;
//! `Stalled` when no new point can be generated.

pub mod model;
pub mod subproblem;
pub mod trust_region;

use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::runner::{Record, Runner, Solver};
use super::select::argmin;
use super::settings::{Bounds, OptError, Settings, StopReason};
use model::{Interpolation, Quadratic};
use subproblem::{project_psd, Subproblem};
use trust_region::{merit, Radius, ETA_OK};

/// Λ above which the set counts as badly poised.
const LAMBDA_MAX: f64 = 10.0;
/// Interior margin factor κ.
const KAPPA_MARGIN: f64 = 1e-3;
/// Consecutive iterations without a new evaluation before giving up.
const MAX_IDLE: usize = 60;
/// With `reuse`, the initial design is skipped when 2n+1 successful points
/// lie within this many Δ₀ of the start.
const REUSE_RADIUS: f64 = 2.0;

/// A successful evaluation, as the models see it.
struct Point {
    x: DVector<f64>,
    f: f64,
    g: Vec<f64>,
}

/// The successful evaluations inside `region` (the run's box or a sub-box).
fn points(history: &[Record], region: &Bounds) -> Vec<Point> {
    history
        .iter()
        .filter(|r| region.contains(&r.x))
        .filter_map(|r| {
            r.outcome.as_ref().ok().map(|e| Point {
                x: DVector::from_column_slice(&r.x),
                f: e.objective,
                g: e.constraints.clone(),
            })
        })
        .collect()
}

/// The initial design around `x0`: x₀ ± Δeᵢ, one-sided (+Δ, +2Δ or
/// −Δ, −2Δ) where a bound is within Δ.
fn initial_design(x0: &[f64], delta: f64, lower: &[f64], upper: &[f64]) -> Vec<Vec<f64>> {
    let mut pts = vec![x0.to_vec()];
    for i in 0..x0.len() {
        let (a, b) = if x0[i] - delta < lower[i] {
            (delta, 2.0 * delta)
        } else if x0[i] + delta > upper[i] {
            (-delta, -2.0 * delta)
        } else {
            (delta, -delta)
        };
        for s in [a, b] {
            let mut p = x0.to_vec();
            p[i] += s;
            pts.push(p);
        }
    }
    pts
}

/// State of the method between iterations.
struct Run<'e, 'a> {
    eval: &'e Runner<'a>,
    n: usize,
    m: usize,
    mu: f64,
    multipliers: Vec<f64>,
    /// Prior Hessians: of F = −f, then of each gᵢ.
    priors: Vec<DMatrix<f64>>,
    radius: Radius,
    rho_end: f64,
    rng: StdRng,
    /// The box the method works in (the run's, or a sub-box of it).
    region: Bounds,
}

/// Models around the iterate.
struct Models {
    xk: DVector<f64>,
    fk: f64,
    gk: Vec<f64>,
    set: Interpolation,
    /// Model of F = −f, then models of gᵢ (all in d = x − x_k).
    objective: Quadratic,
    constraints: Vec<Quadratic>,
}

enum Next {
    Continue,
    Stop(StopReason),
}

impl Run<'_, '_> {
    fn merit_of(&self, p: &Point) -> f64 {
        merit(self.mu, p.f, p.g.iter().copied())
    }

    /// Index of the best merit point (ties: the earlier).
    fn iterate(&self, pts: &[Point]) -> Option<usize> {
        argmin(pts, |p| Some(self.merit_of(p))).map(|(i, _)| i)
    }

    /// Interpolation set size 2n+1 (COBYQA's default; fuller sets fit
    /// wild Hessians on the ill-poised sets that descent paths produce).
    fn points_wanted(&self) -> usize {
        2 * self.n + 1
    }

    /// Box of d around `xk`.
    fn step_box(&self, xk: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let b = &self.region;
        let lo = DVector::from_iterator(self.n, (0..self.n).map(|i| b.lower[i] - xk[i]));
        let hi = DVector::from_iterator(self.n, (0..self.n).map(|i| b.upper[i] - xk[i]));
        (lo, hi)
    }

    /// Fits the models on the 2n+1 points nearest to the iterate.
    fn models(&mut self, pts: &[Point]) -> Option<Models> {
        let k = self.iterate(pts)?;
        let xk = pts[k].x.clone();
        let mut order: Vec<(f64, usize)> = pts
            .iter()
            .enumerate()
            .map(|(i, p)| ((&p.x - &xk).norm(), i))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let chosen: Vec<usize> = order
            .iter()
            .take(self.points_wanted())
            .map(|o| o.1)
            .collect();
        let offsets = chosen.iter().map(|&i| &pts[i].x - &xk).collect();
        let set = Interpolation::new(offsets)?;
        let fvals: Vec<f64> = chosen.iter().map(|&i| -pts[i].f).collect();
        let objective = set.fit(&fvals, &self.priors[0]);
        let constraints: Vec<Quadratic> = (0..self.m)
            .map(|c| {
                let v: Vec<f64> = chosen.iter().map(|&i| pts[i].g[c]).collect();
                set.fit(&v, &self.priors[1 + c])
            })
            .collect();
        self.priors[0] = objective.h.clone();
        for (p, q) in self.priors[1..].iter_mut().zip(&constraints) {
            *p = q.h.clone();
        }
        Some(Models {
            xk,
            fk: pts[k].f,
            gk: pts[k].g.clone(),
            set,
            objective,
            constraints,
        })
    }

    /// Model merit Φ(d) split into (model F, model l1 violation).
    fn model_merit(&self, md: &Models, d: &DVector<f64>) -> (f64, f64) {
        let v = md
            .constraints
            .iter()
            .map(|q| (-q.value(d)).max(0.0))
            .sum::<f64>();
        (md.objective.value(d), v)
    }

    /// The SQP step (with second-order correction), or `None`.
    fn step(&self, md: &Models) -> Option<subproblem::Step> {
        let mut hl = md.objective.h.clone();
        for (l, q) in self.multipliers.iter().zip(&md.constraints) {
            hl -= *l * &q.h;
        }
        let b = project_psd(&hl);
        let grads: Vec<DVector<f64>> = md.constraints.iter().map(|q| q.g.clone()).collect();
        let delta = self.radius.delta;
        let margins: Vec<f64> = md
            .gk
            .iter()
            .zip(&grads)
            .map(|(&c, a)| {
                if c >= 0.0 {
                    KAPPA_MARGIN * self.radius.rho * a.norm()
                } else {
                    0.0
                }
            })
            .collect();
        let (lo, hi) = self.step_box(&md.xk);
        let sub = Subproblem {
            hessian: &b,
            gradient: &md.objective.g,
            values: &md.gk,
            gradients: &grads,
            margins: &margins,
            lo: &lo,
            hi: &hi,
            delta,
            tol: subproblem::DEFAULT_TOL,
        };
        let first = sub.solve()?;
        if first.restoration {
            return Some(first);
        }
        // Second-order correction: shift by the modelled curvature.
        let corrected: Vec<f64> = md
            .gk
            .iter()
            .zip(&md.constraints)
            .map(|(&c, q)| c + 0.5 * first.d.dot(&(&q.h * &first.d)))
            .collect();
        let needs = md
            .constraints
            .iter()
            .zip(&margins)
            .any(|(q, &b)| q.value(&first.d) < b);
        if !needs {
            return Some(first);
        }
        let soc = Subproblem {
            values: &corrected,
            ..sub
        };
        match soc.solve() {
            Some(s) if !s.restoration => Some(s),
            _ => Some(first),
        }
    }

    /// A geometry-improving point, or `None` if the set is well poised.
    fn geometry_point(&self, md: &Models) -> Option<DVector<f64>> {
        let delta = self.radius.delta;
        let (lo, hi) = self.step_box(&md.xk);
        let pois = md.set.poisedness(delta, &lo, &hi);
        // Score: |ℓ_j| weighted by distance (BOBYQA's choice of the point to drop).
        let (j, score) = argmin(pois.iter().zip(&md.set.offsets), |((l, _), s)| {
            Some(-l * (s.norm() / delta).max(1.0).powi(3))
        })
        .map(|(j, k)| (j, -k))?;
        let far = md.set.radius() > 2.0 * delta;
        if !far && score <= LAMBDA_MAX {
            return None;
        }
        let d = &pois[j].1;
        (d.norm() > 0.0).then(|| &md.xk + d)
    }

    /// Evaluates `x` projected onto the region (the step solver meets the
    /// bounds only to its tolerance, and a point just outside a sub-box
    /// would be invisible to the models: the same step again and again);
    /// returns `None` if the budget is spent.
    fn evaluate(&self, x: &DVector<f64>) -> Option<(usize, bool)> {
        let before = self.eval.used();
        let i = self.eval.evaluate(&self.region.project(x.as_slice()))?;
        Some((i, self.eval.used() > before))
    }

    /// A random point in the box (used only when nothing evaluated succeeds).
    fn random_point(&mut self) -> Vec<f64> {
        let b = &self.region;
        (0..self.n)
            .map(|i| self.rng.random_range(b.lower[i]..b.upper[i]))
            .collect()
    }

    /// Reduces ρ, or reports that the final resolution is reached.
    fn reduce(&mut self, converged: bool) -> Next {
        if self.radius.rho <= self.rho_end {
            Next::Stop(if converged {
                StopReason::Converged
            } else {
                StopReason::Tolerance
            })
        } else {
            self.radius.reduce(self.rho_end);
            Next::Continue
        }
    }

    /// Geometry step if the set needs one, else a ρ reduction.
    fn improve_or_reduce(&mut self, md: &Models, converged: bool) -> Next {
        if let Some(y) = self.geometry_point(md) {
            match self.evaluate(&y) {
                None => return Next::Stop(StopReason::Budget),
                Some((_, true)) => return Next::Continue,
                Some((_, false)) => {}
            }
        }
        self.reduce(converged)
    }

    fn iteration(&mut self) -> Next {
        let pts = self.eval.with_history(|h| points(h, &self.region));
        if pts.is_empty() {
            let x = self.random_point();
            return self.probe(&x);
        }
        let Some(md) = self.models(&pts) else {
            return self.repair_linear(&pts);
        };
        let delta = self.radius.delta;
        let Some(step) = self.step(&md) else {
            return self.improve_or_reduce(&md, false);
        };
        let dn = step.d.norm();
        if dn < 0.5 * self.radius.rho {
            return self.improve_or_reduce(&md, true);
        }
        // Penalty update: exactness and descent of the model merit.
        let lmax = step.multipliers.iter().fold(0.0_f64, |a, &b| a.max(b));
        self.mu = self.mu.max(2.0 * lmax);
        let (f0, v0) = self.model_merit(&md, &DVector::zeros(self.n));
        let (f1, v1) = self.model_merit(&md, &step.d);
        let (pf, pv) = (f0 - f1, v0 - v1);
        if pv > 0.0 && pf + self.mu * pv < 0.5 * self.mu * pv {
            self.mu = -2.0 * pf / pv;
        }
        self.multipliers = step.multipliers;
        let pred = pf + self.mu * pv;
        let phi0 = merit(self.mu, md.fk, md.gk.iter().copied());
        let x = &md.xk + &step.d;
        let Some((i, _)) = self.evaluate(&x) else {
            return Next::Stop(StopReason::Budget);
        };
        let trial = self.eval.record(i);
        let ratio = match &trial.outcome {
            Ok(e) if pred > 0.0 => {
                (phi0 - merit(self.mu, e.objective, e.constraints.iter().copied())) / pred
            }
            _ => -1.0,
        };
        self.radius.update(ratio, dn);
        if ratio >= ETA_OK {
            return Next::Continue;
        }
        // A poor step: improve the geometry if needed; at the floor Δ = ρ
        // with a good set, lower the resolution ρ.
        let floor = self.radius.rho * (1.0 + 1e-12);
        if delta <= floor && self.radius.delta <= floor {
            return self.improve_or_reduce(&md, false);
        }
        match self.geometry_point(&md) {
            Some(y) => self.probe(y.as_slice()),
            None => Next::Continue,
        }
    }

    /// Evaluates `y` (to enrich the models); stops if the budget is spent.
    fn probe(&self, y: &[f64]) -> Next {
        match self.eval.evaluate(&self.region.project(y)) {
            None => Next::Stop(StopReason::Budget),
            Some(_) => Next::Continue,
        }
    }

    /// Too few poised points: add x_k ± Δeᵢ for a missing direction.
    fn repair_linear(&mut self, pts: &[Point]) -> Next {
        let Some(k) = self.iterate(pts) else {
            return Next::Stop(StopReason::Stalled);
        };
        let xk: Vec<f64> = pts[k].x.iter().copied().collect();
        let b = self.region.clone();
        let design = initial_design(&xk, self.radius.delta, &b.lower, &b.upper);
        for y in design {
            if self.eval.lookup(&y).is_none() {
                return self.probe(&y);
            }
        }
        self.reduce(false)
    }
}

/// Runs the method from `start` with initial radius `delta0` in `bounds`,
/// with the cap and options of `solver`.
fn run_from(
    eval: &Runner<'_>,
    settings: &Settings,
    start: &[f64],
    delta0: f64,
    bounds: Bounds,
    solver: &SurrogateSolver,
) -> Result<StopReason, OptError> {
    let cap = solver.max_used.unwrap_or(usize::MAX);
    let (reuse, face_stop) = (solver.reuse, solver.face_stop.as_ref());
    let n = bounds.dim();
    let m = eval.num_constraints();
    let rho_end = (settings.tol * bounds.max_range()).min(delta0);
    let x0 = bounds.project(start);
    let x0v = DVector::from_column_slice(&x0);
    let near = eval.with_history(|h| {
        points(h, &bounds)
            .iter()
            .filter(|p| (&p.x - &x0v).norm() <= REUSE_RADIUS * delta0)
            .count()
    });
    if !reuse || near < 2 * n + 1 {
        eval.evaluate_batch(&initial_design(&x0, delta0, &bounds.lower, &bounds.upper));
    }
    let mut run = Run {
        eval,
        n,
        m,
        mu: 0.0,
        multipliers: vec![0.0; m],
        priors: vec![DMatrix::zeros(n, n); m + 1],
        radius: Radius {
            delta: delta0,
            rho: delta0,
            max: bounds.max_range(),
        },
        rho_end,
        rng: StdRng::seed_from_u64(settings.seed),
        region: bounds.clone(),
    };
    // Initial μ: make the least-violation point win against the best
    // objective unless the objective difference is dominated.
    run.mu = initial_mu(&eval.with_history(|h| points(h, &bounds)));
    let mut idle = 0;
    loop {
        if eval.exhausted() || eval.used() >= cap {
            return Ok(StopReason::Budget);
        }
        let before = eval.used();
        if let Next::Stop(r) = run.iteration() {
            return Ok(r);
        }
        if let Some(outer) = face_stop {
            let pts = eval.with_history(|h| points(h, &run.region));
            if let Some(k) = run.iterate(&pts) {
                if on_inner_face(pts[k].x.as_slice(), &run.region, outer) {
                    return Ok(StopReason::Budget);
                }
            }
        }
        idle = if eval.used() > before { 0 } else { idle + 1 };
        if idle > MAX_IDLE {
            return Ok(StopReason::Stalled);
        }
    }
}

/// μ₀ = spread of objective values / spread of l1 violations (≥ 1e-8).
fn initial_mu(pts: &[Point]) -> f64 {
    let spread = |v: Vec<f64>| {
        let (a, b) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if b > a {
            b - a
        } else {
            0.0
        }
    };
    let fs = spread(pts.iter().map(|p| p.f).collect());
    let vs = spread(
        pts.iter()
            .map(|p| p.g.iter().map(|g| (-g).max(0.0)).sum())
            .collect(),
    );
    if vs > 0.0 {
        (fs / vs).max(1e-8)
    } else {
        1e-8
    }
}

/// Method `surrogate`, from `start` (default: the settings' start) with
/// initial radius `initial_radius` (default: [`Settings::radius`]).
///
/// `region` (default: the run's box) restricts the method to a sub-box:
/// its steps, its design and the points its models see (the global method
/// polishes one basin at a time this way); `max_used` stops it with
/// `Budget` once the runner has used that many evaluations. With `reuse`
/// the initial design is skipped when 2n+1 successful points already lie
/// within `REUSE_RADIUS`·Δ₀ of the start (a polish leg or a refinement
/// inside explored ground: the models start from those points). With
/// `face_stop` = the run's box, the method stops (`Budget`) as soon as its
/// iterate reaches a face of `region` that is not a face of that box (the
/// global method then moves the sub-box).
#[derive(Clone, Debug, Default)]
pub struct SurrogateSolver {
    pub start: Option<Vec<f64>>,
    pub initial_radius: Option<f64>,
    pub region: Option<Bounds>,
    pub max_used: Option<usize>,
    pub reuse: bool,
    pub face_stop: Option<Bounds>,
}

/// Distance (share of the range) within which a point lies on a face.
const FACE_TOL: f64 = 1e-3;

/// Whether `x` lies on a face of `region` that is not a face of `bounds`.
pub(crate) fn on_inner_face(x: &[f64], region: &Bounds, bounds: &Bounds) -> bool {
    (0..x.len()).any(|i| {
        let tol = FACE_TOL * (bounds.upper[i] - bounds.lower[i]);
        let low = region.lower[i] > bounds.lower[i] && x[i] - region.lower[i] <= tol;
        let high = region.upper[i] < bounds.upper[i] && region.upper[i] - x[i] <= tol;
        low || high
    })
}

impl Solver for SurrogateSolver {
    fn run(&mut self, eval: &Runner<'_>) -> Result<StopReason, OptError> {
        let settings = eval.settings();
        let region = self.region.clone().unwrap_or_else(|| eval.bounds().clone());
        let start = match &self.start {
            Some(s) => region.project(s),
            None => region.project(&settings.start_point(eval.bounds())),
        };
        let delta0 = self
            .initial_radius
            .unwrap_or(settings.radius(eval.bounds()))
            .min(0.5 * region.min_range());
        let stop = run_from(eval, settings, &start, delta0, region.clone(), self)?;
        if let Some(i) = eval.with_history(|h| best_in(h, &region)) {
            eval.mark_local_optimum(i);
        }
        Ok(stop)
    }
}

/// Index of the best feasible record inside `region` (else the one of
/// least violation there).
pub(crate) fn best_in(history: &[Record], region: &Bounds) -> Option<usize> {
    let inside = |r: &Record| region.contains(&r.x);
    argmin(history, |r| {
        (inside(r) && r.is_feasible())
            .then(|| r.objective().map(|f| -f))
            .flatten()
    })
    .or_else(|| {
        argmin(history, |r| {
            (inside(r) && r.outcome.is_ok()).then(|| r.violation())
        })
    })
    .map(|(i, _)| i)
}
