//! The optimizers on the wing design problem, against a dense grid:
//! surrogate, hybrid and Nelder–Mead within 1 %, PSO within 2 %.
//!
//! Problem: the hawkmoth benchmark (`min_lift_n = 0.02`) over two variables,
//! k_α (log, 1e-4..3e-3 N·m/rad) and the stroke amplitude (30..80°), with
//! k_φ fixed at the file's 3e-2 N·m/rad and small numerics (12 strips,
//! 200 steps per cycle) so one simulation costs ~0.25 s.
//!
//! Reference: a 17 × 17 grid over the normalised box [0, 1]² (steps of a
//! factor 1.24 in k_α and 3.1° in amplitude), refined by a 9 × 9 grid over
//! the coarse cells either side of the best feasible grid point, cut to the
//! box (≤ 370 simulations, in parallel with rayon). The optimizer,
//! with a budget of 60 simulations, must return a feasible point
//! with PL ≥ 0.99 · the grid's best feasible PL (beating it is fine: the
//! lift constraint is active, and the optimizer can sit on it exactly).
//!
//! The landscape (print it with `--nocapture`) is not one smooth hill:
//! below k_α ≈ 1.7e-4 the mean lift turns negative (PL jumps from ≈ −0.15
//! to ≈ +0.1 between two grid rows); lift reaches 0.02 N only for
//! k_α ≳ 3.4e-4 at large amplitude, and PL falls with k_α there, so the
//! optimum (PL ≈ 0.205 N/W) sits in the corner where the lift constraint
//! meets the 80° amplitude bound. A few isolated grid points fail to
//! simulate (no periodic state within 200 cycles) inside otherwise smooth
//! regions; they count as infeasible. The whole file takes 80–130 s in
//! release on the 2-core machine (~490 simulations).

use std::sync::OnceLock;

use flapopt::{optimize, ConstrainedProblem, Evaluation, Method, Settings};
use flapopt::{parse_overrides, ProblemFile};
use flapopt::{DesignVariable, EvalError, WingDesign};

/// The shipped benchmark problem file.
const HAWKMOTH_BENCHMARK: &str = include_str!("../problems/hawkmoth_benchmark.toml");
use rayon::prelude::*;

/// Points per axis of the coarse grid.
const COARSE: usize = 17;
/// Points per axis of the refinement grid (over ±1 coarse cell).
const FINE: usize = 9;
/// Budget of the local methods here (the file's before `global` became the default).
const BUDGET: usize = 60;
/// Accepted shortfall against the grid's best.
const REL: f64 = 0.01;

const NUMERICS: [&str; 2] = ["numerics.strips=12", "numerics.steps_per_cycle=200"];

/// The two-variable wing design problem.
fn design() -> WingDesign {
    let overrides = parse_overrides(&NUMERICS).expect("overrides parse");
    let mut problem =
        ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "benchmark", &overrides).expect("benchmark");
    if let Some(spec) = problem.optimize.as_mut() {
        spec.variables.remove(&DesignVariable::KPhi);
    }
    let design = problem.design(None).expect("valid design problem");
    assert_eq!(design.dimension(), 2);
    design
}

/// A grid point and its evaluation.
struct Point {
    x: Vec<f64>,
    eval: Result<Evaluation, EvalError>,
}

/// `m × m` points evenly spaced over [lo₀, hi₀] × [lo₁, hi₁].
fn grid(m: usize, lo: [f64; 2], hi: [f64; 2]) -> Vec<Vec<f64>> {
    let at = |k: usize, i: usize| lo[k] + i as f64 / (m - 1) as f64 * (hi[k] - lo[k]);
    (0..m)
        .flat_map(|i| (0..m).map(move |j| vec![at(0, i), at(1, j)]))
        .collect()
}

fn evaluate_all(design: &WingDesign, xs: Vec<Vec<f64>>) -> Vec<Point> {
    xs.into_par_iter()
        .map(|x| {
            let eval = design.evaluate(&x);
            Point { x, eval }
        })
        .collect()
}

/// Best feasible PL and its point.
fn best_feasible(points: &[Point]) -> Option<(f64, Vec<f64>)> {
    points
        .iter()
        .filter_map(|p| match &p.eval {
            Ok(e) if e.is_feasible() => Some((e.objective, p.x.clone())),
            _ => None,
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// The grid reference: best feasible PL over the coarse and refined grids.
fn reference() -> &'static (f64, Vec<f64>) {
    static REFERENCE: OnceLock<(f64, Vec<f64>)> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let design = design();
        let coarse = evaluate_all(&design, grid(COARSE, [0.0; 2], [1.0; 2]));
        print_landscape(&coarse);
        let (pl, x) = best_feasible(&coarse).expect("the coarse grid has a feasible point");
        let h = 1.0 / (COARSE - 1) as f64;
        let lo = x.iter().map(|v| (v - h).max(0.0)).collect::<Vec<_>>();
        let hi = x.iter().map(|v| (v + h).min(1.0)).collect::<Vec<_>>();
        let fine = evaluate_all(&design, grid(FINE, [lo[0], lo[1]], [hi[0], hi[1]]));
        let (fine_pl, fine_x) = best_feasible(&fine).unwrap_or((pl, x.clone()));
        let best = if fine_pl > pl {
            (fine_pl, fine_x)
        } else {
            (pl, x)
        };
        eprintln!(
            "grid best feasible PL {:.6} N/W at x = {:?} (coarse {pl:.6})",
            best.0, best.1
        );
        best
    })
}

/// The coarse PL table (rows k_α, columns amplitude; `-` infeasible, `x` failed),
/// shown with `--nocapture`.
fn print_landscape(points: &[Point]) {
    let mut table = String::from("coarse grid PL (rows: k_alpha low→high, cols: amplitude):\n");
    for row in points.chunks(COARSE) {
        for p in row {
            let cell = match &p.eval {
                Ok(e) if e.is_feasible() => format!("{:6.4}", e.objective),
                Ok(e) => format!("-{:5.3}", e.objective),
                Err(_) => "     x".to_string(),
            };
            table.push_str(&cell);
            table.push(' ');
        }
        table.push('\n');
    }
    for p in points {
        if let Err(reason) = &p.eval {
            table.push_str(&format!("failed at {:?}: {reason}\n", p.x));
        }
    }
    eprint!("{table}");
}

/// The method's best feasible PL with the file's budget, within `rel` of
/// the grid's best.
fn check(method: Method, rel: f64) {
    let (grid_pl, grid_x) = reference();
    let design = design();
    let settings = Settings {
        method,
        budget: BUDGET,
        seed: 1,
        ..Settings::default()
    };
    let r = optimize(&design, &settings, None).expect("valid settings");
    assert!(r.evaluations <= BUDGET);
    let best = r
        .best_record()
        .unwrap_or_else(|| panic!("{method}: no feasible point in {BUDGET} evaluations"));
    assert!(best.is_feasible());
    let pl = best.objective().unwrap_or(f64::NAN);
    eprintln!(
        "{method}: PL {pl:.6} at {:?} after {} evaluations ({}); grid {grid_pl:.6} at {grid_x:?}",
        best.x, r.evaluations, r.stop_reason
    );
    assert!(
        pl >= (1.0 - rel) * grid_pl,
        "{method}: PL {pl} < (1 - {rel}) · grid best {grid_pl} (at {grid_x:?}); optimizer at {:?}",
        best.x
    );
}

#[test]
fn surrogate_matches_the_grid() {
    check(Method::Surrogate, REL);
}

#[test]
fn hybrid_matches_the_grid() {
    check(Method::Hybrid, REL);
}

#[test]
fn nelder_mead_on_the_wing() {
    check(Method::NelderMead, REL);
}

/// PSO's swarm of 15 gets 4 iterations from 60 evaluations: measured 1.55 %
/// short of the grid's best (PL 0.20148 vs 0.20466), so 2 % here.
#[test]
#[ignore = "slow (a PSO run on the wing); .ci/run runs it"]
fn pso_on_the_wing() {
    check(Method::Pso, 0.02);
}

#[test]
fn the_sensitivity_study_takes_no_step_out_of_a_bound() {
    // The RoboBee file's optimum sits at the amplitude's lower bound with a
    // normalised coordinate a few ulps above 0: its −10 % step, cut to the
    // box, moved the amplitude by ~1e-15 and was reported as a step that
    // "raises PL" (+0.00000). On a bound (within ON_BOUND, the bound
    // report's own test) the step is 0 and not simulated; one coordinate
    // farther away it is a real step, simulated like any other.
    let design = design();
    let amplitude = 1;
    let pl = |x: &[f64]| design.evaluate(x).expect("simulates").objective;
    for (u, on_bound) in [(0.0, true), (1e-12, true), (2e-3, false)] {
        let x = [0.8, u];
        let s = &design.sensitivity(&x, pl(&x))[amplitude];
        assert_eq!(s.variable, "amplitude_deg");
        if on_bound {
            assert_eq!((s.delta_pl_down, s.min_constraint_down), (Some(0.0), None));
            assert!(s.better_steps().iter().all(|b| b.factor > 1.0), "{s:?}");
        } else {
            // The step cut to the box: down to the bound itself.
            let want = pl(&[0.8, 0.0]) - pl(&x);
            let got = s.delta_pl_down.expect("simulated");
            assert!((got - want).abs() <= 1e-12, "{got} against {want}");
            assert!(s.min_constraint_down.is_some(), "{s:?}");
        }
        // The up step is simulated either way: 1.1 × the amplitude.
        let v = design.to_physical(&x)[amplitude];
        let up = design.variables()[amplitude].1.to_unit(1.1 * v);
        let want = pl(&[0.8, up]) - pl(&x);
        let got = s.delta_pl_up.expect("simulated");
        assert!((got - want).abs() <= 1e-12, "{got} against {want}");
    }
}
