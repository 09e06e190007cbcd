//! One full evaluation (build the model, find the periodic state, reduce to
//! cycle means) of the default benchmark problem
//! (`problems/hawkmoth_benchmark.toml` at its default numerics): the
//! default cold evaluation beside the paper's reading (`cost`), the
//! periodic solvers side by side (half-period, the default, shooting and
//! Anderson mixing),
//! cold from rest, warm from a neighbour 2 % away in k_α and from the
//! design's own periodic state (the floor of a warm start), a cold
//! evaluation with its exact design gradient, the cost of the
//! Floquet analysis alone, and how the cost scales with strips and steps.
//! The work counters (`stats`) of each solver are printed once.
//!
//! `cargo bench --bench simulate` (filters: `cost`, `solvers`, `floquet`, `strips`,
//! `cold_span_rule`, `steps_per_cycle`). Kept short (10 samples), since one evaluation takes
//! about 0.1 s (Anderson mixing about 0.4 s).

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use flapopt::integrate::floquet::analyse;
use flapopt::params::{Acceleration, Params, SpanRule};
use flapopt::simulate::{simulate_from, PeriodicState};
use flapopt::test_models::hawkmoth;

fn evaluate(p: &Params) -> f64 {
    let r = flapopt::simulate(p).expect("the benchmark converges");
    r.mean_lift_n / r.mean_power_w
}

fn quick(c: &mut Criterion) -> criterion::BenchmarkGroup<'_, criterion::measurement::WallTime> {
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g
}

fn with(acc: Acceleration) -> Params {
    let mut p = hawkmoth();
    p.numerics.acceleration = acc;
    p
}

/// The default design with k_α 2 % larger, and the default design's
/// periodic state to start it from.
fn neighbour() -> (Params, PeriodicState) {
    let start = flapopt::simulate(&hawkmoth())
        .expect("converges")
        .periodic_state;
    let mut p = hawkmoth();
    p.hinge.k_alpha_nm_per_rad *= 1.02;
    (p, start)
}

/// The solvers compared side by side: shooting on the full cycle, the
/// default half-period search and Anderson mixing.
const SOLVERS: [Acceleration; 3] = [
    Acceleration::Shooting,
    Acceleration::HalfPeriod,
    Acceleration::Anderson,
];

fn solvers(c: &mut Criterion) {
    for acc in SOLVERS {
        let r = flapopt::simulate(&with(acc)).expect("converges");
        eprintln!(
            "{acc:?}: L̄ {:.10e} N, P̄ {:.10e} W, solver {:?}, stats {:?}",
            r.mean_lift_n, r.mean_power_w, r.status.solver, r.stats
        );
    }
    let (q, start) = neighbour();
    let w = simulate_from(&q, &start).expect("converges");
    eprintln!("warm (k_α +2 %): cycles {}, stats {:?}", w.cycles, w.stats);
    let mut g = quick(c);
    for acc in SOLVERS {
        let p = with(acc);
        g.bench_with_input(BenchmarkId::new("cold", format!("{acc:?}")), &p, |b, p| {
            b.iter(|| evaluate(p))
        });
    }
    // The same cold evaluation with the exact design gradient in all four
    // variables (two tangent passes with the search's step data, or with
    // those built along the final cycle, docs/numerics.md, *Design
    // gradients*).
    let p = with(Acceleration::Shooting);
    g.bench_function("cold_shooting_with_gradient", |b| {
        b.iter(|| {
            let (r, d) = flapopt::simulate_with_gradient(&p, &[]).expect("converges");
            r.mean_lift_n + d.derivatives[0].1.mean_lift_n
        })
    });
    g.bench_function("warm_shooting_kalpha_2pc", |b| {
        b.iter(|| simulate_from(&q, &start).expect("converges").mean_lift_n)
    });
    let mut qh = q.clone();
    qh.numerics.acceleration = Acceleration::HalfPeriod;
    let wh = simulate_from(&qh, &start).expect("converges");
    eprintln!("warm half-period (k_α +2 %): stats {:?}", wh.stats);
    g.bench_function("warm_half_period_kalpha_2pc", |b| {
        b.iter(|| simulate_from(&qh, &start).expect("converges").mean_lift_n)
    });
    // The best start a warm search can have: the design's own periodic
    // state (a floor for every warm start from a neighbour).
    let own = hawkmoth();
    let o = simulate_from(&own, &start).expect("converges");
    eprintln!("warm (own orbit): cycles {}, stats {:?}", o.cycles, o.stats);
    g.bench_function("warm_shooting_own_orbit", |b| {
        b.iter(|| simulate_from(&own, &start).expect("converges").mean_lift_n)
    });
    g.finish();
}

fn floquet(c: &mut Criterion) {
    // The eigen-analysis of an already built monodromy matrix.
    let p = hawkmoth();
    let m = flapopt::physics::model::Model::new(&p).unwrap();
    let r = flapopt::simulate(&p).expect("converges");
    let (w, wd) = (r.periodic_state.w.into(), r.periodic_state.wd.into());
    let nm = flapopt::integrate::newmark::Newmark::new(
        m.drive.period(),
        400,
        (2.0 * std::f64::consts::PI / m.drive.period()).powi(2),
        m.geom.span,
    );
    let mut stats = Default::default();
    let mono = flapopt::integrate::cycle::run(
        &m,
        &nm,
        400,
        (&w, &wd),
        flapopt::integrate::cycle::Options::with_monodromy(),
        &mut stats,
    )
    .expect("cycle")
    .monodromy
    .expect("requested");
    let scaled = flapopt::integrate::periodic::Scale::of(&m).monodromy(&mono);
    let mut g = quick(c);
    g.bench_function("floquet_eigen_analysis", |b| {
        b.iter(|| analyse(&scaled).max_floquet_modulus)
    });
    // One cycle from the orbit's start, marched without recording its
    // histories, with or without its monodromy.
    use flapopt::integrate::cycle::{march, Options};
    let mut cycle = |opts: Options| {
        march(&m, &nm, 400, (&w, &wd), opts, &mut stats)
            .expect("cycle")
            .end
            .t
    };
    g.bench_function("cycle_with_monodromy", |b| {
        b.iter(|| cycle(Options::with_monodromy()))
    });
    // The same, with the second half's tangents reflected from the first
    // half's (half-period symmetry, as the search's cycle on the orbit).
    g.bench_function("cycle_with_mirrored_monodromy", |b| {
        b.iter(|| {
            cycle(Options {
                mirror: Some(flapopt::integrate::periodic::MIRROR_LIMIT),
                ..Options::with_monodromy()
            })
        })
    });
    g.bench_function("cycle_plain", |b| b.iter(|| cycle(Options::plain())));
    // The kernels one step is made of, at the orbit's cycle start.
    let (d, wdd) = (m.driver(0.0), w * 0.0 + wd * 1.0);
    g.bench_function("kernel_residual", |b| {
        b.iter(|| m.forces(&d, &w, &wd, &wdd).residual[1])
    });
    g.bench_function("kernel_tangent", |b| {
        b.iter(|| m.tangent(&w, &wd, &wdd).f_w[(1, 1)])
    });
    g.bench_function("kernel_step_matrix", |b| {
        b.iter(|| m.step_matrix((&w, &wd, &wdd), nm.coefficients())[(1, 1)])
    });
    g.finish();
}

fn strips(c: &mut Criterion) {
    let mut g = quick(c);
    for n in [25, 50, 100] {
        let mut p = hawkmoth();
        p.numerics.strips = n;
        g.bench_with_input(BenchmarkId::new("strips", n), &p, |b, p| {
            b.iter(|| evaluate(p))
        });
    }
    g.finish();
}

/// The span rules side by side, cold from rest with the verdict: the
/// paper's 50 midpoint strips and the Gauss–Legendre rule at the points the
/// convergence study of docs/numerics.md (*The span integral*) chose.
fn span_rule(c: &mut Criterion) {
    let mut g = quick(c);
    for (rule, n) in [
        (SpanRule::Midpoint, 50),
        (SpanRule::Gauss, 16),
        (SpanRule::Gauss, 8),
    ] {
        let mut p = hawkmoth();
        p.numerics.span_rule = rule;
        p.numerics.strips = n;
        g.bench_with_input(
            BenchmarkId::new("cold_span_rule", format!("{}_{n}", rule.name())),
            &p,
            |b, p| b.iter(|| evaluate(p)),
        );
    }
    g.finish();
}

/// The cost target side by side in one run: the default cold evaluation
/// (the file's numerics: `half-period`, 16 Gauss points, verdict included),
/// the paper's reading (`shooting` on 50 midpoint strips), `shooting` on the
/// default span rule, and the default with its exact design gradient in all
/// four variables.
fn cost(c: &mut Criterion) {
    let mut g = quick(c);
    let mut paper = with(Acceleration::Shooting);
    paper.numerics.span_rule = SpanRule::Midpoint;
    paper.numerics.strips = 50;
    let cases = [
        ("default", hawkmoth()),
        ("shooting_midpoint_50", paper),
        ("shooting_gauss_16", with(Acceleration::Shooting)),
    ];
    for (name, p) in &cases {
        g.bench_with_input(BenchmarkId::new("cost", name), p, |b, p| {
            b.iter(|| evaluate(p))
        });
    }
    let p = hawkmoth();
    g.bench_function(BenchmarkId::new("cost", "default_with_gradient"), |b| {
        b.iter(|| {
            let (r, d) = flapopt::simulate_with_gradient(&p, &[]).expect("converges");
            r.mean_lift_n + d.derivatives[0].1.mean_lift_n
        })
    });
    g.finish();
}

fn steps(c: &mut Criterion) {
    let mut g = quick(c);
    for n in [200, 400, 800] {
        let mut p = hawkmoth();
        p.numerics.steps_per_cycle = n;
        g.bench_with_input(BenchmarkId::new("steps_per_cycle", n), &p, |b, p| {
            b.iter(|| evaluate(p))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No plots: they need system fonts, and medians are what is reported.
    config = Criterion::default().without_plots();
    targets = cost, solvers, floquet, strips, span_rule, steps
}
criterion_main!(benches);
