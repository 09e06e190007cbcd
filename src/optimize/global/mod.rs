//! A global method (method `global`): local solve, space-filling design,
//! RBF-guided exploration, and polishing of every promising basin (by the
//! gradient method where the problem gives gradients).
//!
//! maximise f(x) s.t. gᵢ(x) ≥ 0, l ≤ x ≤ u, in unit coordinates
//! u = (x − l)/(u − l). With budget B:
//!
//! 1. **Local solve first.** The trust-region surrogate ([`SurrogateSolver`])
//!    runs from the start point on the whole box until it converges or has
//!    used ⌈B·`LOCAL_SHARE`⌉ evaluations. Problems with one basin are solved
//!    here, in the trust region's own evaluations.
//! 2. **Space-filling design.** A maximin Latin hypercube of N₀ = 3n + 2
//!    points (the best of `LHS_TRIES` seeded random hypercubes by the
//!    smallest distance to each other and to the points already evaluated),
//!    one parallel batch.
//! 3. **RBF exploration** in the manner of COBRA/SACOBRA (Regis, "Constrained
//!    optimization by radial basis function interpolation for high-dimensional
//!    expensive black-box problems with infeasible initial points", Eng.
//!    Optim. 46, 2014; Bagheri, Konen et al., "Self-adjusting parameter
//!    control for surrogate-assisted constrained optimization under limited
//!    budgets", Appl. Soft Comput. 61, 2017): cubic RBF models ([`rbf`]) of
//!    −f and of every gᵢ on all successful points and on the failed ones,
//!    imputed pessimistically (the worst −f and the smallest gᵢ of their
//!    `IMPUTE_NEIGHBOURS` nearest successful points, so the models see the
//!    holes of the box), each standardised and
//!    passed through plog(y) = sign(y)·ln(1 + |y|) (SACOBRA's guard against
//!    steep ranges). A batch holds one point per distance requirement
//!    ρ ∈ `DISTANCES`·√n: the minimiser of the model objective subject to
//!    the model constraints ĝᵢ ≥ 0 and ‖u − uⱼ‖ ≥ ρ from every evaluated and
//!    already chosen point (COBRA's distance-requirement cycle: large ρ
//!    explores, small ρ exploits) and at least `CONVERGED_RADIUS` from every
//!    local solve's end (the trust region has refined there; an exploiting
//!    point next to it is wasted), found on seeded random candidates (uniform
//!    and Gaussian around the best points) refined by a compass search on the
//!    models. Once the evaluated points fill the box so that no candidate is
//!    ρ away from all of them, ρ drops to `GAP_SHARE` of the widest such
//!    distance (otherwise the exploring point would silently vanish from
//!    every later batch). The batch is evaluated in parallel.
//! 4. **Polishing.** After every `ROUNDS_PER_POLISH` batches, the best
//!    *seed* is polished. Seeds are the successful points of the
//!    space-filling design and the exploration batches (not those of a local
//!    solve: it saw them and went elsewhere) with violation ≤
//!    `NEAR_FEASIBLE` (a nearly feasible point of high objective often lies
//!    next to a narrow feasible ridge), no better one within `SEED_RADIUS`,
//!    not within `SEED_RADIUS` of an earlier seed or of a local solve's end
//!    (unless feasible and better than that end: a better point near a local
//!    maximum lies in another basin), and within `COMPETITIVE` (relative) of
//!    the best feasible objective or, if feasible, at least `FAR_SEED` from
//!    every local solve's end and every earlier seed (an unexplored region:
//!    its own objective says little about the basin's best). A polish uses
//!    at most `POLISH_LEGS`·`polish_evaluations` = 18n evaluations (never
//!    into the final refinement's share); its end is marked: the ends are
//!    the run's alternatives. What polishes ([`Polisher`]):
//!    - when the problem gives gradients, the gradient method
//!      ([`sqp::solve`]) on the whole box from the seed, with B₀ the
//!      Lagrangian Hessian from differences of the exact gradients
//!      (n evaluations; a BFGS start B = I sends the first step to the
//!      step bound and the line search spends the next evaluations coming
//!      back) and a first step bound of `POLISH_BOX` (so the first steps
//!      stay in the seed's basin; full steps widen it, so the solve follows
//!      a ridge to its end);
//!    - otherwise the trust-region surrogate, restricted to the sub-box of
//!      half-width `POLISH_BOX` around the seed (so it stays in its basin),
//!      for at most `polish_evaluations` = 6n evaluations per leg; a leg
//!      stops as soon as its iterate reaches a face of the sub-box that is
//!      not a face of the box (the basin goes on), the sub-box moves there
//!      and the solve goes on (at most `MAX_LEGS` legs), from the points
//!      already evaluated: a leg (and step 5) skips the trust region's
//!      initial design when 2n+1 successful points lie within 2Δ₀ of its
//!      start.
//!
//! 5. **Final refinement.** The last ⌊B·`FINAL_SHARE`⌋ evaluations polish
//!    the best point: with gradients as in step 4 (none when the best point
//!    ends a polish that passed its KKT test), and a refinement that ends
//!    with budget left (converged, or stalled) gives the rest back to steps
//!    3–4, once; otherwise the trust region on the whole box from the best
//!    point (Δ₀ = 0.05 of the box), which also continues a local solve cut
//!    short by its cap.
//!
//! Steps 3–4 repeat until B − ⌊B·`FINAL_SHARE`⌋ evaluations are used.
//! Every random choice comes from `StdRng::seed_from_u64(seed)` and batches
//! are consumed in a fixed order, so a seed gives the same run on any
//! number of threads.

pub mod rbf;

use std::ops::Range;

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::runner::{Record, Runner, Solver};
use super::select::argmin;
use super::settings::{Bounds, OptError, StopReason};
use super::sqp;
use super::surrogate::{best_in, on_inner_face, SurrogateSolver};
use rbf::Rbf;

/// Share of the budget kept for the final refinement of the best point.
pub const FINAL_SHARE: f64 = 0.25;
/// Share of the budget the first local solve may use.
pub const LOCAL_SHARE: f64 = 0.35;
/// Random hypercubes tried for the maximin design.
const LHS_TRIES: usize = 20;
/// Distance requirements of one batch, times √n (unit coordinates).
pub const DISTANCES: [f64; 3] = [0.3, 0.05, 0.01];
/// When no candidate meets a distance requirement ρ, ρ drops to this share
/// of the largest distance of a candidate from the evaluated points.
pub const GAP_SHARE: f64 = 0.5;
/// Exploration batches between two polishing decisions.
const ROUNDS_PER_POLISH: usize = 2;
/// No better point within this unit distance makes a point a seed; a seed
/// this close to an earlier local solve is explored already.
pub const SEED_RADIUS: f64 = 0.15;
/// Seeds worse than the best by more than this share of |f_best| wait.
pub const COMPETITIVE: f64 = 0.1;
/// A feasible point at least this unit distance from every local solve's
/// end and every earlier seed is a seed however poor it is (when no
/// competitive seed is left): it may lie in an unexplored basin.
pub const FAR_SEED: f64 = 0.5;
/// Largest constraint violation of a polishing seed: a nearly feasible
/// point of high objective often lies next to a feasible ridge.
pub const NEAR_FEASIBLE: f64 = 0.15;
/// Budget of one polish, in legs of `polish_evaluations`: a leg ending on
/// an inner face of its sub-box is followed by a leg in the sub-box around
/// its end.
pub const POLISH_LEGS: usize = 3;
/// Most legs of one polish (legs that reach an inner face end early).
const MAX_LEGS: usize = 12;
/// Failed evaluations enter the RBF models with the worst objective and
/// the smallest constraint values of this many nearest successful points.
const IMPUTE_NEIGHBOURS: usize = 3;
/// Infill points keep this unit distance from every local solve's end: the
/// trust region has refined there already.
pub const CONVERGED_RADIUS: f64 = 0.05;
/// Half-width of a polishing sub-box (unit coordinates).
pub const POLISH_BOX: f64 = 0.15;
/// Random candidates per dimension for one infill point.
const CANDIDATES_PER_DIM: usize = 300;

/// Method `global` (see the module docs).
#[derive(Clone, Copy, Debug, Default)]
pub struct GlobalSolver;

impl Solver for GlobalSolver {
    fn run(&mut self, runner: &Runner<'_>) -> Result<StopReason, OptError> {
        let settings = runner.settings();
        let bounds = runner.bounds().clone();
        let n = bounds.dim();
        let budget = runner.budget();
        let mut rng = StdRng::seed_from_u64(settings.seed);
        // 1. Local solve from the start.
        let local_cap = ((budget as f64) * LOCAL_SHARE).ceil() as usize;
        SurrogateSolver {
            max_used: Some(local_cap.max(2 * n + 2)),
            ..SurrogateSolver::default()
        }
        .run(runner)?;
        let mut tried = Tried {
            local: std::iter::once(0..runner.used()).collect(),
            seeds: Vec::new(),
        };
        if runner.exhausted() {
            return Ok(StopReason::Budget);
        }
        let polisher = Polisher::for_run(runner, &bounds);
        // 2. Space-filling design.
        let known = unit_points(runner, &bounds);
        let design = maximin_lhs(3 * n + 2, n, &known, &mut rng);
        let xs: Vec<Vec<f64>> = design.iter().map(|u| bounds.at_unit(u)).collect();
        runner.evaluate_batch(&xs);
        // 3–4. Explore, polish, repeat; keep the last share for step 5,
        // and explore on with whatever a converged step 5 leaves.
        let mut final_from = budget - ((budget as f64) * FINAL_SHARE) as usize;
        let mut round = 0;
        // Ends of polishes that converged: the best among them needs no
        // second polish.
        let mut converged = Vec::new();
        loop {
            while !runner.exhausted() && runner.used() < final_from {
                let batch = infill_batch(runner, &bounds, &mut rng);
                if batch.is_empty() {
                    return Ok(StopReason::Stalled);
                }
                let xs: Vec<Vec<f64>> = batch.iter().map(|u| bounds.at_unit(u)).collect();
                runner.evaluate_batch(&xs);
                round += 1;
                if round % ROUNDS_PER_POLISH == 0 && !runner.exhausted() {
                    let marked = runner.local_optima();
                    if let Some(seed) = runner.with_history(|h| seed(h, &bounds, &marked, &tried)) {
                        let from = runner.used();
                        let leg = polish_evaluations(n);
                        let until = (from + POLISH_LEGS * leg).min(final_from);
                        if let (StopReason::Converged | StopReason::Tolerance, Some(end)) =
                            polish(runner, &bounds, &seed, until, polisher)?
                        {
                            converged.push(end);
                        }
                        tried.local.push(from..runner.used());
                        tried.seeds.push(bounds.to_unit(&seed));
                    }
                }
            }
            if runner.exhausted() {
                return Ok(StopReason::Budget);
            }
            // 5. Refine the best point with what is left.
            let Some(best) = runner.with_history(|h| best_in(h, &bounds)) else {
                return Ok(StopReason::Budget);
            };
            let x = runner.record(best).x;
            let stop = match polisher {
                Polisher::TrustRegion => {
                    return SurrogateSolver {
                        start: Some(x),
                        initial_radius: Some(0.05 * bounds.min_range()),
                        reuse: true,
                        ..SurrogateSolver::default()
                    }
                    .run(runner)
                }
                Polisher::Gradient if converged.contains(&best) => StopReason::Converged,
                Polisher::Gradient => polish(runner, &bounds, &x, budget, polisher)?.0,
            };
            // A refinement that ends before the budget (converged, or
            // stalled) gives the rest back to exploration, once.
            if runner.exhausted() || final_from == budget {
                return Ok(stop);
            }
            final_from = budget;
        }
    }
}

/// What polishes a basin: the gradient method ([`sqp::solve`]) when the
/// problem differentiates its objective, else the trust-region surrogate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Polisher {
    Gradient,
    TrustRegion,
}

impl Polisher {
    /// The gradient method when the problem gives a gradient at the best
    /// successful point so far.
    fn for_run(runner: &Runner<'_>, bounds: &Bounds) -> Polisher {
        let best = runner.with_history(|h| best_in(h, bounds));
        match best.and_then(|i| runner.gradient(i)) {
            Some(Ok(_)) => Polisher::Gradient,
            _ => Polisher::TrustRegion,
        }
    }
}

/// Evaluations a polishing local solve may use.
fn polish_evaluations(n: usize) -> usize {
    6 * n
}

/// Polishes the basin of `x` (problem coordinates), never beyond
/// evaluation `until`; the end is marked as a local optimum. Returns why
/// the (last) local solve stopped and, for the gradient method, the
/// history index of its end.
///
/// - [`Polisher::Gradient`]: one SQP solve on the whole box from `x`, its
///   step bound at first `POLISH_BOX` (so its first steps stay in the
///   basin; full steps widen it and the solve follows a ridge to its end).
/// - [`Polisher::TrustRegion`]: the surrogate in the sub-box of
///   half-width `POLISH_BOX` around `x`, legs of at most
///   `polish_evaluations` each. A leg ends early once its iterate reaches
///   a face of the sub-box that is not a face of the box (the basin goes
///   on beyond it); the next leg re-centres the sub-box there and starts
///   from the points already evaluated (no new initial design when enough
///   lie near).
fn polish(
    runner: &Runner<'_>,
    bounds: &Bounds,
    x: &[f64],
    until: usize,
    polisher: Polisher,
) -> Result<(StopReason, Option<usize>), OptError> {
    if polisher == Polisher::Gradient {
        let how = sqp::Local {
            tol: runner.settings().tol,
            until,
            bound: POLISH_BOX,
            curvature: true,
            margin: 0.0,
        };
        let (stop, end) = sqp::solve(runner, bounds, x, how);
        if let Some(i) = end {
            runner.mark_local_optimum(i);
        }
        return Ok((stop, end));
    }
    let mut x = x.to_vec();
    let leg = polish_evaluations(bounds.dim());
    let mut stop = StopReason::Budget;
    for _ in 0..MAX_LEGS {
        if runner.used() >= until {
            break;
        }
        let region = bounds.around(&x, POLISH_BOX);
        let leg_stop = SurrogateSolver {
            start: Some(x.clone()),
            initial_radius: Some(0.25 * region.min_range()),
            region: Some(region.clone()),
            max_used: Some(until.min(runner.used() + leg)),
            reuse: true,
            face_stop: Some(bounds.clone()),
        }
        .run(runner)?;
        stop = leg_stop;
        let Some(end) = runner.with_history(|h| best_in(h, &region)) else {
            break;
        };
        let end = runner.record(end).x;
        if runner.exhausted() || end == x || !on_inner_face(&end, &region, bounds) {
            break;
        }
        x = end;
    }
    Ok((stop, None))
}

/// Unit coordinates of every evaluated point.
fn unit_points(runner: &Runner<'_>, bounds: &Bounds) -> Vec<Vec<f64>> {
    runner.with_history(|h| h.iter().map(|r| bounds.to_unit(&r.x)).collect())
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Smallest distance from `u` to any of `set` (∞ for an empty set).
fn nearest(u: &[f64], set: &[Vec<f64>]) -> f64 {
    set.iter()
        .map(|v| distance(u, v))
        .fold(f64::INFINITY, f64::min)
}

/// The best of `LHS_TRIES` random Latin hypercubes of `count` points in
/// [0, 1]ⁿ by their smallest distance (to each other and to `known`).
fn maximin_lhs(count: usize, n: usize, known: &[Vec<f64>], rng: &mut StdRng) -> Vec<Vec<f64>> {
    let mut best: (f64, Vec<Vec<f64>>) = (f64::NEG_INFINITY, Vec::new());
    for _ in 0..LHS_TRIES {
        let mut columns: Vec<Vec<f64>> = (0..n)
            .map(|_| {
                let mut strata: Vec<f64> = (0..count)
                    .map(|k| (k as f64 + rng.random::<f64>()) / count as f64)
                    .collect();
                // Fisher–Yates shuffle with the seeded generator.
                for i in (1..count).rev() {
                    strata.swap(i, rng.random_range(0..=i));
                }
                strata
            })
            .collect();
        let points: Vec<Vec<f64>> = (0..count)
            .map(|k| columns.iter_mut().map(|c| c[k]).collect())
            .collect();
        let mut score = f64::INFINITY;
        for (i, p) in points.iter().enumerate() {
            score = score.min(nearest(p, &points[..i])).min(nearest(p, known));
        }
        if score > best.0 {
            best = (score, points);
        }
    }
    best.1
}

/// plog(y) = sign(y)·ln(1 + |y|).
fn plog(y: f64) -> f64 {
    y.signum() * y.abs().ln_1p()
}

/// Column-wise standardisation by the standard deviation, keeping zero at
/// zero for constraints (`centre = false`), then plog.
fn transform(values: &mut [f64], centre: bool) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let scale = if sd > 0.0 { sd } else { 1.0 };
    let shift = if centre { mean } else { 0.0 };
    for v in values.iter_mut() {
        *v = plog((*v - shift) / scale);
    }
}

/// Adds every failed point `failed` (unit coordinates) to the model data
/// as a pessimistic guess: the worst objective and, per constraint, the
/// smallest value among its `IMPUTE_NEIGHBOURS` nearest successful points
/// (the entries of `centres` and `columns` on entry). Dropping failures leaves the models
/// blind to the holes of the box, and the exploration proposes points in
/// them again and again.
fn impute(centres: &mut Vec<Vec<f64>>, columns: &mut [Vec<f64>], failed: &[Vec<f64>]) {
    let ok = centres.len();
    for u in failed {
        if centres.iter().any(|c| distance(c, u) < 1e-9) {
            continue;
        }
        let mut order: Vec<(f64, usize)> = (0..ok).map(|j| (distance(&centres[j], u), j)).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let near: Vec<usize> = order.iter().take(IMPUTE_NEIGHBOURS).map(|o| o.1).collect();
        for (k, c) in columns.iter_mut().enumerate() {
            // Column 0 holds −f (worst: largest); constraints: smallest.
            let pick = |a: f64, b: f64| if k == 0 { a.max(b) } else { a.min(b) };
            let start = if k == 0 { f64::NEG_INFINITY } else { f64::INFINITY };
            let v = near.iter().map(|&j| c[j]).fold(start, pick);
            c.push(v);
        }
        centres.push(u.clone());
    }
}

/// Models of (−f, g₁ … g_m) on the successful points and the failed ones
/// (imputed, see [`impute`]), in unit coordinates.
struct Models {
    rbf: Rbf,
    /// Unit coordinates of every evaluated point (also failed ones).
    evaluated: Vec<Vec<f64>>,
    /// The best points so far (unit), around which candidates cluster.
    elite: Vec<Vec<f64>>,
}

impl Models {
    fn new(history: &[Record], bounds: &Bounds) -> Option<Models> {
        let ok: Vec<&Record> = history.iter().filter(|r| r.outcome.is_ok()).collect();
        let m = ok.first()?.outcome.as_ref().ok()?.constraints.len();
        let mut centres: Vec<Vec<f64>> = ok.iter().map(|r| bounds.to_unit(&r.x)).collect();
        let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(ok.len()); m + 1];
        for r in &ok {
            if let Ok(e) = &r.outcome {
                columns[0].push(-e.objective);
                for (c, g) in columns[1..].iter_mut().zip(&e.constraints) {
                    c.push(*g);
                }
            }
        }
        let failed: Vec<Vec<f64>> = history
            .iter()
            .filter(|r| r.outcome.is_err())
            .map(|r| bounds.to_unit(&r.x))
            .collect();
        impute(&mut centres, &mut columns, &failed);
        for (k, c) in columns.iter_mut().enumerate() {
            transform(c, k == 0);
        }
        let values = DMatrix::from_fn(centres.len(), m + 1, |i, k| columns[k][i]);
        let rbf = Rbf::fit(&centres, &values)?;
        // Elite: the five best by (violation, −f).
        let mut order: Vec<usize> = (0..ok.len()).collect();
        order.sort_by(|&a, &b| {
            let key = |r: &Record| (r.violation(), -r.objective().unwrap_or(f64::NAN));
            let (ka, kb) = (key(ok[a]), key(ok[b]));
            ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        });
        let elite = order.iter().take(5).map(|&i| centres[i].clone()).collect();
        Some(Models {
            rbf,
            evaluated: history.iter().map(|r| bounds.to_unit(&r.x)).collect(),
            elite,
        })
    }

    /// Score to minimise: the model objective where the models predict
    /// feasibility, else 10⁶ plus the model violation (feasibility first).
    fn score(&self, u: &[f64]) -> f64 {
        let v = self.rbf.eval(u);
        let violation: f64 = v[1..].iter().map(|g| (-g).max(0.0)).sum();
        if violation > 0.0 {
            1e6 + violation
        } else {
            v[0]
        }
    }
}

/// One batch of infill points (unit coordinates), one per distance.
fn infill_batch(runner: &Runner<'_>, bounds: &Bounds, rng: &mut StdRng) -> Vec<Vec<f64>> {
    let n = bounds.dim();
    let Some(models) = runner.with_history(|h| Models::new(h, bounds)) else {
        // Too few successful points to model: explore at random.
        return vec![(0..n).map(|_| rng.random::<f64>()).collect()];
    };
    let mut taken = models.evaluated.clone();
    let mut batch = Vec::new();
    let marked = runner.local_optima();
    let converged: Vec<Vec<f64>> =
        runner.with_history(|h| marked.iter().map(|&i| bounds.to_unit(&h[i].x)).collect());
    for &d in &DISTANCES {
        let rho = d * (n as f64).sqrt();
        if let Some(u) = infill_point(&models, &taken, &converged, rho, rng) {
            taken.push(u.clone());
            batch.push(u);
        }
    }
    batch
}

/// Standard normal deviate (Box–Muller) from the seeded generator.
fn normal(rng: &mut StdRng) -> f64 {
    let a: f64 = rng.random::<f64>().max(1e-300);
    let b: f64 = rng.random();
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

/// The best model score at distance ≥ ρ from `taken` (see module docs).
fn infill_point(
    models: &Models,
    taken: &[Vec<f64>],
    converged: &[Vec<f64>],
    rho: f64,
    rng: &mut StdRng,
) -> Option<Vec<f64>> {
    let n = models.elite.first().map_or(0, Vec::len);
    let count = CANDIDATES_PER_DIM * n;
    let mut candidates: Vec<Vec<f64>> = Vec::with_capacity(2 * count);
    for _ in 0..count {
        candidates.push((0..n).map(|_| rng.random::<f64>()).collect());
    }
    for k in 0..count {
        let centre = &models.elite[k % models.elite.len()];
        let sigma = if k % 2 == 0 { 0.02 } else { 0.1 };
        candidates.push(
            centre
                .iter()
                .map(|&c| (c + sigma * normal(rng)).clamp(0.0, 1.0))
                .collect(),
        );
    }
    // Late in a run no candidate may lie ρ from every point: then the
    // requirement drops to `GAP_SHARE` of the widest gap among them, so
    // the exploring point of a batch is never lost.
    let widest = candidates
        .iter()
        .map(|u| nearest(u, taken))
        .fold(0.0, f64::max);
    let rho = rho.min(GAP_SHARE * widest);
    let allowed = |u: &[f64]| nearest(u, taken) >= rho && nearest(u, converged) >= CONVERGED_RADIUS;
    let (i, _) = argmin(&candidates, |u| allowed(u).then(|| models.score(u)))?;
    // Compass search on the models from the best candidate.
    let mut u = candidates[i].clone();
    let mut value = models.score(&u);
    let mut step = 0.05;
    while step > 1e-3 {
        let mut moved = false;
        for k in 0..n {
            for s in [step, -step] {
                let mut v = u.clone();
                v[k] = (v[k] + s).clamp(0.0, 1.0);
                if allowed(&v) {
                    let f = models.score(&v);
                    if f < value {
                        (u, value, moved) = (v, f, true);
                    }
                }
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    Some(u)
}

/// What the local solves and polishes have covered.
struct Tried {
    /// Evaluations made by local solves (never seeds: a solve saw them).
    local: Vec<Range<usize>>,
    /// Seeds polished so far (unit coordinates).
    seeds: Vec<Vec<f64>>,
}

/// The best unexplored, competitive seed (problem coordinates): a
/// successful point of violation ≤ `NEAR_FEASIBLE` (see the module docs).
fn seed(history: &[Record], bounds: &Bounds, marked: &[usize], tried: &Tried) -> Option<Vec<f64>> {
    let candidates: Vec<(Vec<f64>, f64, bool)> = history
        .iter()
        .enumerate()
        .filter(|(i, r)| r.violation() <= NEAR_FEASIBLE && !tried.local.iter().any(|l| l.contains(i)))
        .map(|(_, r)| r)
        .filter_map(|r| r.objective().map(|f| (bounds.to_unit(&r.x), f, r.is_feasible())))
        .collect();
    let best = history
        .iter()
        .filter(|r| r.is_feasible())
        .filter_map(Record::objective)
        .fold(f64::NEG_INFINITY, f64::max);
    let explored: Vec<(Vec<f64>, f64)> = marked
        .iter()
        .map(|&i| {
            let f = history[i].objective().unwrap_or(f64::NEG_INFINITY);
            (bounds.to_unit(&history[i].x), f)
        })
        .collect();
    let (i, _) = argmin(&candidates, |(u, f, feasible)| {
        let isolated = !candidates
            .iter()
            .any(|(v, g, _)| g > f && distance(u, v) < SEED_RADIUS);
        // A local solve ends at a local maximum: a better feasible point
        // near it lies in another basin (a better infeasible one need not).
        let fresh = explored.iter().all(|(e, fe)| {
            distance(u, e) >= SEED_RADIUS || (*feasible && f > fe && distance(u, e) > 1e-3)
        }) && nearest(u, &tried.seeds) >= SEED_RADIUS;
        let competitive = best == f64::NEG_INFINITY || *f >= best - COMPETITIVE * best.abs();
        // A feasible point far from every basin explored so far may lead
        // to another one, however poor it is itself.
        let far = *feasible
            && explored.iter().all(|(e, _)| distance(u, e) >= FAR_SEED)
            && nearest(u, &tried.seeds) >= FAR_SEED;
        (isolated && fresh && (competitive || far)).then_some(-f)
    })?;
    Some(bounds.at_unit(&candidates[i].0))
}
