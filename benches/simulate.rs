//! One full evaluation (build the model, march from rest to the periodic
//! state, reduce to cycle means) of the default benchmark problem
//! (`problems/hawkmoth_benchmark.toml` at its default numerics), and how its
//! cost scales with the aerodynamic strips and the steps per cycle.
//!
//! `cargo bench --bench simulate`. Kept short (10 samples, ~3 s per group
//! point), since one evaluation takes a few hundred milliseconds.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use flapopt::params::Params;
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

fn default_benchmark(c: &mut Criterion) {
    let p = hawkmoth();
    let mut g = quick(c);
    g.bench_function("hawkmoth_default", |b| b.iter(|| evaluate(&p)));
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
    targets = default_benchmark, strips, steps
}
criterion_main!(benches);
