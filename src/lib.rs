//! flapopt: spring design for flexible flapping wings.
//!
//! Give it a wing, a drive and a lift requirement; it simulates the flexible
//! wing to its periodic steady state (docs/model.md §1–§5) and finds the wing-root
//! pitch stiffness k_α, thorax stiffness k_φ and flapping amplitude that give
//! the most lift per watt.
//!
//! ```
//! use flapopt::{optimize, simulate, Method, Params, ProblemFile, Settings};
//!
//! let mut params = Params::hawkmoth_benchmark();
//! params.numerics.strips = 10; // coarse, to keep the example fast
//! params.numerics.steps_per_cycle = 100;
//! let r = simulate(&params)?;
//! println!("L = {:.4} N, P = {:.4} W", r.mean_lift_n, r.mean_power_w);
//!
//! params.hinge.k_alpha_nm_per_rad = 7e-4;
//! let mut problem = ProblemFile::hawkmoth_benchmark();
//! problem.params = params;
//! let design = problem.design(Some(0.018))?; // maximise PL at L ≥ 0.018 N
//! let settings = Settings::new(Method::Surrogate).budget(12).seed(1);
//! let run = optimize(&design, &settings, None)?;
//! let best = run.best_record().expect("at least one evaluation");
//! println!("{:?} → PL {:?}", design.to_physical(&best.x), best.objective());
//! # Ok::<(), flapopt::Error>(())
//! ```
//!
//! Features: `cli` (default) builds the `flapopt` command line (clap,
//! indicatif, ctrlc); `cargo build --lib --no-default-features` builds the
//! simulator, the design problem and the optimizers alone. The plots of the
//! command line's `--out` files are drawn by plotters (pure Rust, no system
//! libraries), which the library's output code uses too, so it has no
//! feature of its own. Python bindings live in `python/` (the `flapopt`
//! package, built with maturin).
//!
//! The public API is this page: parameters ([`Params`], loaded from a problem
//! file by [`ProblemFile`]), one simulation ([`simulate`] → [`SimResult`]),
//! the design problem ([`WingDesign`], built from [`Params`] and an
//! [`OptimizeSpec`]) and the optimizers ([`optimize()`] with [`Settings`]),
//! with one [`Error`] that any of them converts into.
//!
//! Module map (physics is specified in docs/model.md, cited by section); the
//! modules themselves are internal (the `internals` feature exposes them to
//! this crate's own tests, benches and examples):
//! - `params`: the problem file's physical sections and their validation;
//! - `physics`: kinematics, plate structure, quasi-steady aerodynamics,
//!   drive waveforms, and the assembled equations of motion;
//! - `integrate`: Newmark time stepping and the periodic steady state;
//! - `linalg`: dense decompositions with bounded iterations;
//! - `simulate`: one evaluation, rest → periodic state → cycle means;
//! - `optimize`: generic constrained optimizers (they never see the wing);
//! - `design`: the wing design problem (`[optimize]`, `[vehicle]`);
//! - `study`: parameter sweeps over a grid, sharded for job arrays;
//! - `problem`: problem files and `--set` overrides, turned into a model;
//! - `format`: numbers for people (three significant figures and a unit);
//! - `output`: the output directory and atomic writes shared by every file;
//! - `report`: text summaries and `summary.json`;
//! - `table`: CSV tables, the resume journal and sweep shards;
//! - `plot`: the PNG pictures;
//! - `cli`: the `flapopt` command line (the `cli` feature).

#![cfg_attr(not(feature = "internals"), warn(missing_docs))]

/// Declares internal modules: `pub(crate)`, or public but hidden from the
/// documentation under the `internals` feature (for this crate's tests,
/// benches and examples, which test the internals themselves).
macro_rules! internal {
    ($($(#[$doc:meta])* $name:ident;)*) => {$(
        $(#[$doc])*
        #[cfg(feature = "internals")]
        #[doc(hidden)]
        pub mod $name;
        $(#[$doc])*
        #[cfg(not(feature = "internals"))]
        #[allow(dead_code, unused_imports)]
        pub(crate) mod $name;
    )*};
}

internal! {
    design;
    integrate;
    format;
    output;
    plot;
    problem;
    report;
    table;
    /// Dense decompositions with bounded iterations.
    linalg;
    optimize;
    params;
    physics;
    simulate;
    study;
    /// Problems with known answers, shared by tests, benches and examples.
    test_models;
}

/// The `flapopt` command line (used by the binary; not part of the library API).
/// Its doc comments are clap's help texts, which name `[sections]` of the
/// problem file: they are no intra-doc links.
#[cfg(feature = "cli")]
#[doc(hidden)]
#[allow(missing_docs)]
#[allow(rustdoc::broken_intra_doc_links, rustdoc::private_intra_doc_links)]
pub mod cli;

mod error;

pub use design::{
    simulate_with_gradient, Constraint, DesignError, DesignVariable, EvalError, Gradient,
    GradientError, Objective, OptimizeSpec, PowerMeasure, Quantities, RunChoice, Scale,
    UnresolvedVerdict, VariableSpec, Vehicle, WingDesign,
};
pub use error::Error;
pub use optimize::{
    optimize, optimize_until, Alternative, ConstrainedProblem, Evaluation, Failure, Method,
    OptError, OptResult, Record, Settings, StopReason,
};
pub use params::{
    Acceleration, Air, Drive, Hinge, Numerics, ParamError, Params, Thorax, ThoraxModel, Waveform,
    Wing,
};
pub use problem::{
    parse_overrides, Override, ProblemError, ProblemFile, DEFAULT_ORIGIN, HAWKMOTH_BENCHMARK,
};
pub use simulate::{
    simulate, simulate_from, Amplitudes, PeriodicState, Place, RefinementWork, SimError, SimResult,
    Stability, StabilityVerdict, Stats, Status, TimeSeries, Verdict, Violation,
};
