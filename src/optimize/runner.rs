//! The runner: the one driver of every method.
//!
//! A method is a [`Solver`]; the [`Runner`] owns everything a run shares —
//! the budget, the memo of evaluated points and the observers — and every
//! solver evaluates the problem only through it. It
//!
//! - projects x onto the box (problems are only evaluated inside it);
//! - memoises on the bit patterns of the projected x, so a point is never
//!   evaluated twice in a run;
//! - reserves budget before evaluating, so the number of real evaluations
//!   never exceeds the budget, also when batches run in parallel;
//! - turns failures, panics and non-finite values into `Err(reason)`
//!   records (infeasible points), never into a panic of the optimizer;
//! - keeps the history in reservation order and calls every observer once
//!   per finished evaluation, as soon as it finishes (from the thread that
//!   evaluated it, so observers must be `Sync`);
//! - stops the run when an observer returns [`ControlFlow::Break`] (Ctrl-C,
//!   a time limit): no new point is reserved after that, every solver sees
//!   [`Runner::exhausted`], the points of a batch not started yet are left
//!   out (a batch stops after the evaluations in flight) unless a later
//!   point of the history finished (those are evaluated at the end, so the
//!   history has no holes), and the result reports
//!   [`StopReason::Interrupted`] with every finished evaluation;
//! - replays recorded evaluations ([`Runner::replay`], for `--resume`): a
//!   reserved point that was recorded takes its recorded outcome instead of
//!   being evaluated, in the same place of the history and against the same
//!   budget, so a resumed run is the uninterrupted run, bit for bit.
//!
//! A batch ([`Runner::evaluate_batch`]) reserves its new points in input
//! order (a point's history index is fixed at reservation), evaluates them in
//! parallel with rayon (in the global pool, so no pools are nested) and
//! consumes the results by index, so histories — and so the runs — are the
//! same on any number of threads.

use std::collections::{BTreeMap, HashMap};
use std::ops::ControlFlow;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};

use rayon::prelude::*;

use super::failure::Failure;
use super::kkt::Kkt;
use super::problem::{ConstrainedProblem, DynProblem, Erased, Evaluation, Gradients};
use super::select::argmin;
use super::settings::{Bounds, Method, OptError, Settings, StopReason};

/// One evaluation, in the order it was made.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The point (inside the box).
    pub x: Vec<f64>,
    /// Its evaluation, or why it failed (a failure counts as infeasible).
    pub outcome: Result<Evaluation, Failure>,
}

impl Record {
    /// Largest constraint violation; infinite for a failure.
    pub fn violation(&self) -> f64 {
        match &self.outcome {
            Ok(e) => e.violation(),
            Err(_) => f64::INFINITY,
        }
    }

    /// True when the evaluation succeeded and every constraint holds.
    pub fn is_feasible(&self) -> bool {
        matches!(&self.outcome, Ok(e) if e.is_feasible())
    }

    /// Objective if the evaluation succeeded.
    pub fn objective(&self) -> Option<f64> {
        self.outcome.as_ref().ok().map(|e| e.objective)
    }
}

/// The result of a run.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct OptResult {
    /// The method that ran.
    pub method: Method,
    /// Number of real evaluations (= `history.len()`).
    pub evaluations: usize,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// Index in `history` of the best feasible point (largest objective).
    pub best: Option<usize>,
    /// Index in `history` of the successful point of smallest violation
    /// (ties: larger objective); `None` only if every evaluation failed.
    pub least_violation: Option<usize>,
    /// Local solves the run made (each ends in one basin's best point).
    pub basins_explored: usize,
    /// The distinct feasible local optima found, best first (the first is
    /// `best`), de-duplicated as `alternatives()` describes.
    pub alternatives: Vec<Alternative>,
    /// Every evaluation, in the order made.
    pub history: Vec<Record>,
    /// Evaluations of `history` taken from `Runner::replay` records
    /// instead of being computed.
    pub reused: usize,
    /// Gradients the problem computed (`Runner::gradient`; not in the
    /// evaluation budget, finite differences are evaluations).
    pub gradients: usize,
    /// The first-order optimality test at the best feasible point when a
    /// method made one there, else at the last point tested (`sqp`, and
    /// the global method's gradient polishes).
    pub kkt: Option<Kkt>,
}

impl OptResult {
    /// Best feasible objective after each evaluation (`None` before the first).
    pub fn best_so_far(&self) -> Vec<Option<f64>> {
        let mut best: Option<f64> = None;
        self.history
            .iter()
            .map(|r| {
                if let (true, Some(f)) = (r.is_feasible(), r.objective()) {
                    best = Some(best.map_or(f, |b| b.max(f)));
                }
                best
            })
            .collect()
    }

    /// Evaluations that are feasible.
    pub fn feasible_count(&self) -> usize {
        self.history.iter().filter(|r| r.is_feasible()).count()
    }

    /// Evaluations that failed.
    pub fn failed_count(&self) -> usize {
        self.history.iter().filter(|r| r.outcome.is_err()).count()
    }

    /// The best feasible record.
    pub fn best_record(&self) -> Option<&Record> {
        self.best.map(|i| &self.history[i])
    }

    /// The least-violation record.
    pub fn least_violation_record(&self) -> Option<&Record> {
        self.least_violation.map(|i| &self.history[i])
    }
}

/// One distinct local optimum of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Alternative {
    /// Index in the history.
    pub index: usize,
    /// Its objective.
    pub objective: f64,
    /// Relative margin to the best, (f_best − f) / |f_best| (0 for the best).
    pub margin: f64,
}

/// Two local optima closer than this (Euclidean, in coordinates scaled to
/// the unit box) are one.
pub const DISTINCT: f64 = 0.1;

/// The distinct feasible end points of the local solves (and the best
/// point), best first: each is dropped if a better one lies within
/// [`DISTINCT`] in unit coordinates.
pub(crate) fn alternatives(
    history: &[Record],
    bounds: &Bounds,
    best: Option<usize>,
    marked: &[usize],
) -> Vec<Alternative> {
    let Some(best) = best else {
        return Vec::new();
    };
    let mut candidates: Vec<(usize, f64)> = std::iter::once(best)
        .chain(marked.iter().copied())
        .filter(|&i| history[i].is_feasible())
        .filter_map(|i| history[i].objective().map(|f| (i, f)))
        .collect();
    candidates.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let unit = |i: usize| bounds.to_unit(&history[i].x);
    let mut kept: Vec<(usize, f64)> = Vec::new();
    for (i, f) in candidates {
        let u = unit(i);
        let near = kept.iter().any(|&(j, _)| {
            let v = unit(j);
            u.iter()
                .zip(&v)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt()
                < DISTINCT
        });
        if !near {
            kept.push((i, f));
        }
    }
    let top = kept.first().map_or(0.0, |k| k.1);
    kept.into_iter()
        .map(|(index, objective)| Alternative {
            index,
            objective,
            margin: if top != 0.0 {
                (top - objective) / top.abs()
            } else {
                0.0
            },
        })
        .collect()
}

/// Index of the best feasible record.
pub(crate) fn best_feasible(history: &[Record]) -> Option<usize> {
    argmax_by(history, |r| {
        r.is_feasible().then(|| r.objective()).flatten()
    })
}

/// Index of the successful record of least violation (ties: best objective).
pub(crate) fn least_violation(history: &[Record]) -> Option<usize> {
    let v = history
        .iter()
        .filter(|r| r.outcome.is_ok())
        .map(Record::violation)
        .fold(f64::INFINITY, f64::min);
    argmax_by(history, |r| {
        (r.outcome.is_ok() && r.violation() == v)
            .then(|| r.objective())
            .flatten()
    })
}

fn argmax_by(history: &[Record], key: impl Fn(&Record) -> Option<f64>) -> Option<usize> {
    argmin(history, |r| key(r).map(|k| -k)).map(|(i, _)| i)
}

type Key = Vec<u64>;

fn key(x: &[f64]) -> Key {
    x.iter().map(|v| v.to_bits()).collect()
}

struct State {
    /// Finished records, in reservation order (a contiguous prefix).
    history: Vec<Record>,
    /// Finished records whose predecessors are still being evaluated.
    waiting: BTreeMap<usize, Record>,
    /// Point → its history index (reserved or finished).
    memo: HashMap<Key, usize>,
    /// Evaluations reserved (done or pending); never exceeds the budget.
    reserved: usize,
    /// History indices of the local solves' end points, in order.
    local_optima: Vec<usize>,
    /// Records taken from the replayed ones.
    reused: usize,
    /// Gradients computed.
    gradients: usize,
    /// Every KKT test the solvers filed, in order.
    kkts: Vec<Kkt>,
}

impl State {
    /// Files a finished record; moves every record that is now contiguous.
    fn finish(&mut self, index: usize, record: Record) {
        self.waiting.insert(index, record);
        while let Some(r) = self.waiting.remove(&self.history.len()) {
            self.history.push(r);
        }
    }
}

/// Observer called once per finished evaluation; `Break` stops the run.
pub type Observer<'a> = &'a (dyn Fn(&Record) -> ControlFlow<()> + Sync);

/// One optimisation method, driven by a [`Runner`].
///
/// The existing methods are loops with restarts and inner argmin executors
/// rather than uniform iterations, so the trait is one call: run until done
/// and say why. A solver evaluates only through the runner, and stops when
/// [`Runner::exhausted`] turns true (budget spent or an observer stopped
/// the run).
pub trait Solver {
    /// Runs the method to its end; errors are internal solver failures.
    fn run(&mut self, runner: &Runner<'_>) -> Result<StopReason, OptError>;
}

/// The driver of one run (see the module docs).
pub struct Runner<'a> {
    problem: Box<dyn DynProblem + 'a>,
    bounds: Bounds,
    settings: Settings,
    observers: Vec<Observer<'a>>,
    /// Recorded outcomes by point ([`Runner::replay`]).
    recorded: HashMap<Key, Result<Evaluation, Failure>>,
    stopped: AtomicBool,
    state: Mutex<State>,
    done: Condvar,
}

impl<'a> Runner<'a> {
    /// A runner for `problem` under `settings` (checked here).
    pub fn new<P: ConstrainedProblem + ?Sized>(
        problem: &'a P,
        settings: &Settings,
    ) -> Result<Self, OptError> {
        let problem: Box<dyn DynProblem + 'a> = Box::new(Erased(problem));
        let bounds = settings.validate(problem.as_ref())?;
        Ok(Runner {
            problem,
            bounds,
            settings: settings.clone(),
            observers: Vec::new(),
            recorded: HashMap::new(),
            stopped: AtomicBool::new(false),
            state: Mutex::new(State {
                history: Vec::new(),
                waiting: BTreeMap::new(),
                memo: HashMap::new(),
                reserved: 0,
                local_optima: Vec::new(),
                reused: 0,
                gradients: 0,
                kkts: Vec::new(),
            }),
            done: Condvar::new(),
        })
    }

    /// Adds an observer (called once per finished evaluation).
    pub fn observe(mut self, observer: Observer<'a>) -> Self {
        self.observers.push(observer);
        self
    }

    /// Outcomes recorded by an earlier run of the same problem and settings:
    /// a point among them is not evaluated again, its recorded outcome is
    /// used (and observed) when the run reserves it. Points are taken as
    /// given (not projected): record the `x` of the history.
    pub fn replay(mut self, recorded: Vec<(Vec<f64>, Result<Evaluation, Failure>)>) -> Self {
        self.recorded
            .extend(recorded.into_iter().map(|(x, o)| (key(&x), o)));
        self
    }

    /// Runs the method of the settings.
    pub fn run(self) -> Result<OptResult, OptError> {
        let mut solver = super::solver_for(&self.settings);
        self.run_with(solver.as_mut())
    }

    /// Runs `solver` (any method, also one defined outside the crate).
    pub fn run_with(self, solver: &mut dyn Solver) -> Result<OptResult, OptError> {
        let stop = solver.run(&self)?;
        Ok(self.into_result(stop))
    }

    /// The validated settings of the run.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The validated box.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// Number of constraints m.
    pub fn num_constraints(&self) -> usize {
        self.problem.num_constraints()
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A poisoned lock only means an observer panicked; the data is intact.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// True once an observer stopped the run.
    pub fn interrupted(&self) -> bool {
        self.stopped.load(Ordering::SeqCst)
    }

    /// True when no new point can be evaluated any more (budget spent or
    /// the run stopped by an observer).
    pub fn exhausted(&self) -> bool {
        self.interrupted() || self.lock().reserved >= self.settings.budget
    }

    /// Real evaluations reserved or made so far.
    pub fn used(&self) -> usize {
        self.lock().reserved
    }

    /// The evaluation budget.
    pub fn budget(&self) -> usize {
        self.settings.budget
    }

    /// A copy of record `i`.
    pub fn record(&self, i: usize) -> Record {
        self.lock().history[i].clone()
    }

    /// Runs `f` on the finished history so far.
    pub fn with_history<T>(&self, f: impl FnOnce(&[Record]) -> T) -> T {
        f(&self.lock().history)
    }

    /// Notes record `i` as the end point of one local solve (one basin
    /// explored); the result's alternatives are drawn from these.
    pub fn mark_local_optimum(&self, i: usize) {
        self.lock().local_optima.push(i);
    }

    /// The end points marked so far by [`Runner::mark_local_optimum`].
    pub fn local_optima(&self) -> Vec<usize> {
        self.lock().local_optima.clone()
    }

    /// Files a KKT test (the result's [`OptResult::kkt`] is the last one
    /// filed at the best feasible point, or else the last one filed).
    pub fn file_kkt(&self, kkt: Kkt) {
        self.lock().kkts.push(kkt);
    }

    /// The problem's gradients at record `i` (a successful evaluation), or
    /// `None` when the problem supplies none. A panic, rows of the wrong
    /// length or non-finite entries are a failure; a constraint row the
    /// problem leaves out stays `None`.
    pub fn gradient(&self, i: usize) -> Option<Result<Gradients, Failure>> {
        let x = self.record(i).x;
        let (n, m) = (self.bounds.dim(), self.problem.num_constraints());
        let out = catch_unwind(AssertUnwindSafe(|| self.problem.gradient(&x)))
            .unwrap_or(Some(Err(Failure::Panicked)))?;
        self.lock().gradients += 1;
        Some(out.and_then(|g| {
            if g.constraints.len() != m {
                return Err(Failure::ConstraintCount {
                    got: g.constraints.len(),
                    expected: m,
                });
            }
            let rows = std::iter::once(&g.objective).chain(g.constraints.iter().flatten());
            for row in rows {
                if row.len() != n {
                    return Err(Failure::Problem(format!(
                        "a gradient row has {} entries, expected {n}",
                        row.len()
                    )));
                }
                if let Some(&v) = row.iter().find(|v| !v.is_finite()) {
                    return Err(Failure::Problem(format!("non-finite gradient entry {v}")));
                }
            }
            Ok(g)
        }))
    }

    /// Index of the record at `x` (projected), if evaluated already.
    pub fn lookup(&self, x: &[f64]) -> Option<usize> {
        let st = self.lock();
        st.memo
            .get(&key(&self.bounds.project(x)))
            .copied()
            .filter(|&i| i < st.history.len())
    }

    /// Evaluates one point; see [`Runner::evaluate_batch`].
    pub fn evaluate(&self, x: &[f64]) -> Option<usize> {
        self.evaluate_batch(&[x.to_vec()])[0]
    }

    /// Evaluates the points (projected onto the box) and returns their
    /// history indices; `None` where the budget (or a stop) did not allow a
    /// new evaluation.
    pub fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Option<usize>> {
        let points: Vec<Vec<f64>> = xs.iter().map(|x| self.bounds.project(x)).collect();
        let keys: Vec<Key> = points.iter().map(|x| key(x)).collect();
        // 1. Reserve new points, in order: their history index is fixed here.
        let mut fresh: Vec<(usize, usize)> = Vec::new();
        {
            let mut st = self.lock();
            for (i, k) in keys.iter().enumerate() {
                if st.memo.contains_key(k) || self.interrupted() {
                    continue;
                }
                if st.reserved < self.settings.budget {
                    let index = st.reserved;
                    st.reserved += 1;
                    st.memo.insert(k.clone(), index);
                    fresh.push((i, index));
                }
            }
        }
        // 2. Evaluate them in parallel; file and observe each as it finishes
        //    (after a stop, points not started yet are skipped).
        fresh.par_iter().for_each(|&(i, index)| {
            self.run_point(&points[i], &keys[i], index, true);
        });
        // 3. Resolve every point, waiting for ones another batch evaluates
        //    (after a stop, a point not in the history has no index).
        let mut st = self.lock();
        let mut result = Vec::with_capacity(keys.len());
        for k in &keys {
            let slot = st.memo.get(k).copied();
            match slot {
                Some(index) => {
                    while st.history.len() <= index && !self.interrupted() {
                        st = self.done.wait(st).unwrap_or_else(|e| e.into_inner());
                    }
                    result.push((index < st.history.len()).then_some(index));
                }
                None => result.push(None),
            }
        }
        result
    }

    /// Evaluates (or replays) one reserved point, observes it and files it
    /// under `index`; returns false, doing nothing, when `skip_if_stopped`
    /// and the run has stopped.
    fn run_point(&self, x: &[f64], k: &Key, index: usize, skip_if_stopped: bool) -> bool {
        if skip_if_stopped && self.interrupted() {
            return false;
        }
        let outcome = match self.recorded.get(k) {
            Some(o) => {
                self.lock().reused += 1;
                o.clone()
            }
            None => self.evaluate_raw(x),
        };
        let record = Record {
            x: x.to_vec(),
            outcome,
        };
        // Every observer sees every record, also after one said stop.
        let mut stop = false;
        for obs in &self.observers {
            stop |= obs(&record).is_break();
        }
        if stop {
            self.stopped.store(true, Ordering::SeqCst);
        }
        self.lock().finish(index, record);
        self.done.notify_all();
        true
    }

    /// Calls the problem, turning panics and malformed values into failures.
    fn evaluate_raw(&self, x: &[f64]) -> Result<Evaluation, Failure> {
        let m = self.problem.num_constraints();
        let out = catch_unwind(AssertUnwindSafe(|| self.problem.evaluate(x)))
            .unwrap_or(Err(Failure::Panicked))?;
        if !out.objective.is_finite() {
            return Err(Failure::NonFiniteObjective(out.objective));
        }
        if out.constraints.len() != m {
            return Err(Failure::ConstraintCount {
                got: out.constraints.len(),
                expected: m,
            });
        }
        if let Some(&g) = out.constraints.iter().find(|g| !g.is_finite()) {
            return Err(Failure::NonFiniteConstraint(g));
        }
        Ok(out)
    }

    /// Evaluates the points skipped after a stop that lie below one that
    /// finished, so the history holds every finished evaluation, with no
    /// holes (called once every batch is over).
    fn fill_holes(&self) {
        let holes: Vec<(Key, usize)> = {
            let st = self.lock();
            let Some(&last) = st.waiting.keys().next_back() else {
                return;
            };
            st.memo
                .iter()
                .filter(|&(_, &i)| i < last && i >= st.history.len() && !st.waiting.contains_key(&i))
                .map(|(k, &i)| (k.clone(), i))
                .collect()
        };
        holes.par_iter().for_each(|(k, index)| {
            let x: Vec<f64> = k.iter().map(|&b| f64::from_bits(b)).collect();
            self.run_point(&x, k, *index, false);
        });
    }

    /// Finishes the run; an observer's stop wins over the solver's reason.
    fn into_result(self, stop_reason: StopReason) -> OptResult {
        self.fill_holes();
        let stop_reason = if self.interrupted() {
            StopReason::Interrupted
        } else {
            stop_reason
        };
        let st = self.state.into_inner().unwrap_or_else(|e| e.into_inner());
        let history = st.history;
        let best = best_feasible(&history);
        OptResult {
            method: self.settings.method,
            evaluations: history.len(),
            stop_reason,
            best,
            least_violation: least_violation(&history),
            basins_explored: st.local_optima.len(),
            alternatives: alternatives(&history, &self.bounds, best, &st.local_optima),
            history,
            reused: st.reused,
            gradients: st.gradients,
            kkt: best
                .and_then(|b| st.kkts.iter().rev().find(|k| k.index == b))
                .or(st.kkts.last())
                .cloned(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// −x² subject to x ≤ 0 on [−1, 1], NaN above 0.5; counts its calls
    /// and, when the flag is set, takes 100 ms at x = 0.
    struct Square(AtomicUsize, bool);

    impl ConstrainedProblem for Square {
        type Error = String;
        fn dimension(&self) -> usize {
            1
        }
        fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![-1.0], vec![1.0])
        }
        fn num_constraints(&self) -> usize {
            1
        }
        fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
            self.0.fetch_add(1, Ordering::SeqCst);
            if self.1 && x[0] == 0.0 {
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
            if x[0] > 0.5 {
                return Ok(Evaluation {
                    objective: f64::NAN,
                    constraints: vec![0.0],
                });
            }
            Ok(Evaluation {
                objective: -x[0] * x[0],
                constraints: vec![x[0]],
            })
        }
    }

    #[test]
    fn batches_dedupe_project_and_respect_the_budget() {
        let p = Square(AtomicUsize::new(0), false);
        let settings = Settings {
            budget: 3,
            ..Settings::default()
        };
        let eval = Runner::new(&p, &settings).expect("valid");
        // 2.0 and 1.0 project to the same point; −0.0 and 0.0 are one key.
        let xs = [
            vec![2.0],
            vec![1.0],
            vec![-0.0],
            vec![0.0],
            vec![0.25],
            vec![-0.5],
        ];
        let idx = eval.evaluate_batch(&xs);
        assert_eq!(idx, vec![Some(0), Some(0), Some(1), Some(1), Some(2), None]);
        assert_eq!(p.0.load(Ordering::SeqCst), 3);
        assert!(eval.exhausted());
        // Memoised points are still answered after the budget is spent.
        assert_eq!(eval.evaluate(&[0.0]), Some(1));
        let r = eval.into_result(StopReason::Budget);
        assert_eq!(r.history[0].x, vec![1.0]);
        assert!(r.history[0].outcome.is_err(), "NaN objective is a failure");
        assert_eq!(r.best, Some(1)); // x = 0: feasible, objective 0
        assert_eq!(r.least_violation, Some(1));
    }

    /// A run that replays part of an earlier run's history evaluates only
    /// the rest and ends with the same result.
    #[test]
    fn replay_reuses_recorded_outcomes_and_changes_nothing() {
        let settings = Settings {
            method: Method::Pso,
            budget: 12,
            ..Settings::default()
        };
        let p = Square(AtomicUsize::new(0), false);
        let full = Runner::new(&p, &settings).expect("valid").run().expect("runs");
        let n = full.evaluations;
        assert!(n > 5, "{n} evaluations");
        assert_eq!(p.0.load(Ordering::SeqCst), n);
        let recorded: Vec<_> = full.history[..5]
            .iter()
            .map(|r| (r.x.clone(), r.outcome.clone()))
            .collect();
        let q = Square(AtomicUsize::new(0), false);
        let resumed = Runner::new(&q, &settings)
            .expect("valid")
            .replay(recorded)
            .run()
            .expect("runs");
        assert_eq!(q.0.load(Ordering::SeqCst), n - 5, "only the rest is evaluated");
        assert_eq!(resumed.reused, 5);
        assert_eq!(resumed.history, full.history);
        assert_eq!(resumed.best, full.best);
        assert_eq!(resumed.stop_reason, full.stop_reason);
    }

    /// After a stop, the points of a batch not started yet are left out.
    #[test]
    fn a_stop_leaves_out_the_rest_of_the_batch() {
        let p = Square(AtomicUsize::new(0), false);
        let settings = Settings {
            budget: 10,
            ..Settings::default()
        };
        let stop = |_: &Record| ControlFlow::Break(());
        let runner = Runner::new(&p, &settings).expect("valid").observe(&stop);
        let xs: Vec<Vec<f64>> = (0..5).map(|i| vec![-0.1 * i as f64]).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool");
        let idx = pool.install(|| runner.evaluate_batch(&xs));
        assert_eq!(p.0.load(Ordering::SeqCst), 1, "one in flight, then stop");
        assert_eq!(idx.iter().filter(|i| i.is_some()).count(), 1, "{idx:?}");
        assert!(runner.exhausted());
        let r = runner.into_result(StopReason::Budget);
        assert_eq!(r.stop_reason, StopReason::Interrupted);
        assert_eq!(r.history.len(), 1);
    }

    /// A stop that comes from a later point of a batch while an earlier one
    /// is still waiting to start (two threads, the first point slow) still
    /// ends with every finished evaluation in the history, and no hole.
    #[test]
    fn a_stop_keeps_every_finished_evaluation() {
        let p = Square(AtomicUsize::new(0), true);
        let settings = Settings {
            budget: 10,
            ..Settings::default()
        };
        let seen = AtomicUsize::new(0);
        // Stop on the first point of the second half of the batch.
        let stop = |r: &Record| {
            seen.fetch_add(1, Ordering::SeqCst);
            if r.x[0] == -0.4 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let runner = Runner::new(&p, &settings).expect("valid").observe(&stop);
        let xs: Vec<Vec<f64>> = (0..8).map(|i| vec![-0.1 * i as f64]).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("pool");
        pool.install(|| runner.evaluate_batch(&xs));
        let r = runner.into_result(StopReason::Budget);
        assert_eq!(r.stop_reason, StopReason::Interrupted);
        let n = seen.load(Ordering::SeqCst);
        assert_eq!(r.history.len(), n, "every observed evaluation is kept");
        assert_eq!(p.0.load(Ordering::SeqCst), n, "and evaluated once");
        assert!((5..8).contains(&n), "{n}: points 0..=4 kept, the rest left out");
        for (k, rec) in r.history.iter().enumerate() {
            assert_eq!(rec.x, xs[k], "history in reservation order");
        }
    }
}
