//! The grid corner with no periodic orbit (k_α 1e-4, k_φ 3e-3 near the
//! primary φ_w resonance, amplitudes 40–80°) at small numerics (6 Gauss
//! points, 400 steps per cycle): each amplitude gets the verdict "no periodic
//! orbit attracts the motion from rest" at a bounded cost, and 30° its
//! periodic orbit, with both shooting solvers (docs/numerics.md, *Cheap
//! failures*).

use flapopt::params::{Acceleration, Params};
use flapopt::simulate::{simulate, SimError, Verdict};

fn corner(amplitude_deg: f64, acceleration: Acceleration) -> Params {
    let mut p = flapopt::test_models::hawkmoth();
    p.hinge.k_alpha_nm_per_rad = 1e-4;
    p.thorax.k_phi_nm_per_rad = 3e-3;
    p.drive.amplitude_deg = amplitude_deg;
    p.numerics.strips = 6;
    p.numerics.steps_per_cycle = 400;
    p.numerics.acceleration = acceleration;
    p
}

/// Newmark steps of the cycles a failed search's error names (cycles × steps
/// per cycle of each solver's last attempt; earlier attempts that failed a
/// step are not counted).
fn reported_steps(e: &SimError) -> usize {
    match e {
        SimError::NotPeriodic {
            cycles,
            steps_per_cycle,
            ..
        } => cycles * steps_per_cycle,
        SimError::NewtonFailed { at, .. } | SimError::NonFinite { at, .. } => {
            at.cycle * at.steps_per_cycle
        }
        SimError::NoPeriodicState { first, tried, .. } => {
            reported_steps(first) + tried.iter().map(|(_, e)| reported_steps(e)).sum::<usize>()
        }
        _ => 0,
    }
}

/// Measured (shooting, half-period): 30° converges (L̄ −2.3595e-2 N, from
/// Anderson mixing after shooting stalls); 40–80° each fail with "does not
/// settle", the errors naming 1.42e5, 7.5e4, 6.8e4, 6.4e4 and 6.2e4 steps
/// (shooting; half-period 1.49e5, 7.5e4, 7.2e4, 6.4e4, 6.2e4), 4.1e5 and
/// 4.2e5 in all, against 1.31e5, 2.10e5, 1.78e5, 1.63e5 and 1.54e5 (8.4e5)
/// where every failed step of the shooting is retried at 800 and 1600 steps
/// and plain marching runs 50 cycles without halving its mismatch. Bounds:
/// 1.6e5 each and 5e5 in all.
fn check(acceleration: Acceleration) {
    let ok = simulate(&corner(30.0, acceleration)).expect("30° has a periodic orbit");
    assert!(
        ok.status.converged && ok.stability.stable,
        "{:?}",
        ok.status
    );
    assert!(
        (ok.mean_lift_n / -2.3595e-2 - 1.0).abs() < 1e-3,
        "{}",
        ok.mean_lift_n
    );
    let (mut worst, mut total) = (0, 0);
    for amplitude in [40.0, 50.0, 60.0, 70.0, 80.0] {
        let e = simulate(&corner(amplitude, acceleration)).expect_err("no periodic orbit");
        let text = e.to_string();
        assert!(
            text.contains(
                "verdict: no periodic orbit attracts the motion from rest (it does not settle in "
            ),
            "{amplitude}°: {text}"
        );
        let SimError::NoPeriodicState { verdict, tried, .. } = &e else {
            panic!("{amplitude}°: {text}");
        };
        assert!(
            matches!(verdict, Verdict::DoesNotSettle { .. }),
            "{verdict:?}"
        );
        let names: Vec<&str> = tried.iter().map(|(name, _)| *name).collect();
        assert_eq!(names, ["anderson", "none"], "{amplitude}°");
        let steps = reported_steps(&e);
        eprintln!("{acceleration:?} {amplitude}°: {steps} steps named; {text}");
        worst = worst.max(steps);
        total += steps;
    }
    assert!(worst <= 160_000, "{worst} steps");
    assert!(total <= 500_000, "{total} steps in all");
}

#[test]
fn the_corner_fails_cheaply_with_shooting() {
    check(Acceleration::Shooting);
}

#[test]
fn the_corner_fails_cheaply_with_the_half_period_solver() {
    check(Acceleration::HalfPeriod);
}
