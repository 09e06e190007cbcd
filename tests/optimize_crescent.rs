//! Optimizer honesty on a thin feasible crescent at a bound
//! ([`crescent`]): PSO spends its budget (restarting a collapsed swarm) or
//! says why it stopped, never calling a collapse the budget.

use flapopt::optimize::test_problems::{crescent, reference_settings, HsProblem};
use flapopt::optimize::{optimize, Method, StopReason};

/// With the default swarm of 10 the swarm collapses onto memoised points at
/// the bound: before restarts it stopped after 2 547 of 10 000 evaluations
/// and reported `budget`. Now every evaluation of the budget is made.
#[test]
fn pso_on_the_crescent_spends_its_budget() {
    let p = crescent();
    let mut s = reference_settings(Method::Pso, &p);
    s.swarm_size = None;
    let r = optimize(&p, &s, None).expect("valid settings");
    assert_eq!(r.stop_reason, StopReason::Budget);
    assert_eq!((r.evaluations, r.history.len()), (10_000, 10_000));
    let best = r.best_record().expect("a feasible point");
    assert!(
        p.solved(best.objective().expect("value"), 1e-4),
        "{:?}",
        best.x
    );
}

/// A box one ulp wide holds at most 2² distinct points: once they are
/// evaluated a fresh swarm finds nothing new, and the run says `collapsed`
/// (not `budget`) after at most 4 of its 10 000 evaluations.
#[test]
fn pso_on_a_one_point_box_reports_collapsed() {
    let p = HsProblem {
        name: "point",
        lower: vec![0.25, 0.5],
        upper: vec![0.25_f64.next_up(), 0.5_f64.next_up()],
        start: vec![0.25, 0.5],
        f_star: -0.5,
        x_star: vec![0.25, 0.5],
        f: |x| -x[1],
        g: |x| vec![1.0 - x[0]],
    };
    let s = reference_settings(Method::Pso, &p);
    let r = optimize(&p, &s, None).expect("valid settings");
    assert_eq!(r.stop_reason, StopReason::Collapsed);
    assert!((1..=4).contains(&r.evaluations), "{}", r.evaluations);
    assert_eq!(r.stop_reason.name(), "collapsed");
}
