//! The evidence behind the input limits of `Params::validate` (docs/commands.md,
//! *Failure, resume and reproducibility*): the stored-cycle size behind the
//! steps-per-cycle cap, and why there is no bound on ω_max Δt of the
//! stiffest structural mode.

use flapopt::integrate::newmark::State;
use flapopt::params::{Params, STORED_BYTES_PER_STEP};
use flapopt::physics::model::Model;
use flapopt::physics::modes::{modes_at_rest, stiffest_resolved, DOF_NAMES};
use flapopt::simulate::{simulate, timeseries_columns, TimeSeries};
use flapopt::test_models::hawkmoth;

/// The per-step size quoted by the cap's message: one stored state plus one
/// sample of every recorded history.
#[test]
fn stored_bytes_per_step_is_a_state_and_a_sample() {
    let histories = timeseries_columns(&TimeSeries::default()).len();
    assert_eq!(histories, 18);
    assert_eq!(
        STORED_BYTES_PER_STEP,
        std::mem::size_of::<State>() + 8 * histories
    );
    assert_eq!(STORED_BYTES_PER_STEP, 320);
}

/// ω_max Δt of the stiffest bending/twist mode at `steps` per cycle.
fn stiffest_omega_dt(p: &Params, steps: usize) -> f64 {
    let modes = modes_at_rest(&Model::new(p).expect("model")).expect("modes");
    let m = stiffest_resolved(&modes).expect("a resolved mode");
    assert_ne!(DOF_NAMES[m.dominant], "u");
    m.omega / (p.drive.frequency_hz * steps as f64)
}

/// With E = 10 GPa the benchmark's stiffest bending/twist mode has
/// ω_max Δt = 22 at 200 steps, far from "resolved", yet L̄ and P̄ are
/// within 1.34e-4 and 2.95e-4 of 800 steps (measured; asserted within 10×):
/// average acceleration is unconditionally stable and the stiff modes
/// answer the drive quasi-statically, so the steps per cycle set the error.
#[test]
fn an_unresolved_stiff_mode_does_not_spoil_the_result() {
    let mut p = hawkmoth();
    p.wing.youngs_modulus_pa = 1e10;
    p.numerics.steps_per_cycle = 200;
    let w = stiffest_omega_dt(&p, 200);
    assert!((22.0..23.0).contains(&w), "ω_max Δt {w}");
    let coarse = simulate(&p).expect("200 steps");
    assert_eq!(coarse.stats.steps_per_cycle, 200, "no retry was needed");
    p.numerics.steps_per_cycle = 800;
    let fine = simulate(&p).expect("800 steps");
    let dl = (coarse.mean_lift_n / fine.mean_lift_n - 1.0).abs();
    let dp = (coarse.mean_power_w / fine.mean_power_w - 1.0).abs();
    eprintln!("E = 10 GPa, ω_max Δt {w:.1}: 200 vs 800 steps ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}");
    assert!(dl < 1.3e-3 && dp < 2.9e-3, "ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}");
}

/// The shipped benchmark itself runs with ω_max Δt = 3.57 at its 400 steps.
#[test]
fn the_benchmark_runs_its_stiffest_mode_unresolved() {
    let w = stiffest_omega_dt(&hawkmoth(), 400);
    assert!((w - 3.572).abs() < 5e-3, "ω_max Δt {w}");
}
