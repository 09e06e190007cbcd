//! Checks of the periodic steady state (docs/model.md §5) on the hawkmoth
//! benchmark: energy balance, numerical convergence, the rigid limit of the
//! compliant thorax, half-cycle symmetry, and the periodic-state solver.

use flapopt::integrate::{cycle, newmark::Newmark};
use flapopt::params::{Acceleration, Params, ThoraxModel};
use flapopt::physics::{model::Model, DofVec};
use flapopt::simulate::{simulate, SimResult, Stats};
use flapopt::test_models::hawkmoth;

/// Bound on the stiff compliant thorax's α amplitude against the rigid one
/// (10× the measured 5.05e-4).
const ALPHA_BOUND: f64 = 5e-3;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn run(p: &Params) -> SimResult {
    simulate(p).unwrap_or_else(|e| panic!("{e}"))
}

fn rigid() -> Params {
    let mut p = hawkmoth();
    p.thorax.model = ThoraxModel::Rigid;
    p
}

/// Over a periodic cycle kinetic and elastic energy return to their start,
/// so the net mean driver power equals the mean aerodynamic dissipation:
/// measured 1.43e-5 (compliant) and 7.38e-6 (rigid), asserted within 10×.
#[test]
fn mean_driver_power_equals_aerodynamic_dissipation() {
    for (p, bound) in [(hawkmoth(), 1.4e-4), (rigid(), 7e-5)] {
        let r = run(&p);
        let e = rel(r.mean_power_w, r.mean_aero_dissipation_w);
        eprintln!("{:?}: P̄ vs dissipation {e:.2e}", p.thorax.model);
        assert!(
            e < bound,
            "{:?}: P̄ {} vs D̄ {} ({e:.1e})",
            p.thorax.model,
            r.mean_power_w,
            r.mean_aero_dissipation_w
        );
        assert!(r.mean_power_w > 0.0 && r.mean_lift_n > 0.0);
    }
}

/// Doubling the steps per cycle moves L̄ and P̄ by 7.62e-5 and 2.19e-5,
/// doubling the default 16 Gauss points of the span rule by 1.55e-11 and
/// 6.29e-11 (measured; 1.94e-5 and 5.64e-5 from 50 to 100 midpoint
/// strips); asserted within 10× of each.
#[test]
fn results_converge_in_steps_and_strips() {
    let base = run(&hawkmoth());
    let mut fine_t = hawkmoth();
    fine_t.numerics.steps_per_cycle *= 2;
    let mut fine_x = hawkmoth();
    fine_x.numerics.strips *= 2;
    for (what, p, bound_l, bound_p) in [
        ("steps", fine_t, 7.6e-4, 2.2e-4),
        ("strips", fine_x, 1.6e-10, 6.3e-10),
    ] {
        let r = run(&p);
        let (dl, dp) = (
            rel(r.mean_lift_n, base.mean_lift_n),
            rel(r.mean_power_w, base.mean_power_w),
        );
        eprintln!("doubling {what}: ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}");
        assert!(
            dl < bound_l && dp < bound_p,
            "doubling {what}: ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}"
        );
    }
}

/// A compliant thorax 10³× stiffer than the wing's inertial stiffness
/// I(2πf)² (I: the φ_w entry of ∂f/∂ẅ, plate plus added mass, at rest)
/// reproduces the rigid thorax: ΔL̄ 2.94e-5, ΔP̄ 2.74e-4, Δα amplitude
/// 5.05e-4 (measured), asserted within 10×.
#[test]
fn stiff_compliant_thorax_approaches_rigid_limit() {
    let mut p = hawkmoth();
    let m = Model::new(&p).unwrap();
    let inertia = m.acceleration_jacobian(&DofVec::zeros(), &DofVec::zeros())[(0, 0)];
    let omega = 2.0 * std::f64::consts::PI * p.drive.frequency_hz;
    p.thorax.k_phi_nm_per_rad = 1e3 * inertia * omega * omega;
    let stiff = run(&p);
    let r = run(&rigid());
    eprintln!(
        "stiff compliant vs rigid: ΔL̄ {:.2e}, ΔP̄ {:.2e}, Δα amplitude {:.2e}, lag {:.3}°",
        rel(stiff.mean_lift_n, r.mean_lift_n),
        rel(stiff.mean_power_w, r.mean_power_w),
        rel(stiff.amplitude_deg.alpha, r.amplitude_deg.alpha),
        stiff.phase_lag_deg
    );
    for (name, a, b, bound) in [
        ("L̄", stiff.mean_lift_n, r.mean_lift_n, 2.9e-4),
        ("P̄", stiff.mean_power_w, r.mean_power_w, 2.7e-3),
        (
            "α amplitude",
            stiff.amplitude_deg.alpha,
            r.amplitude_deg.alpha,
            ALPHA_BOUND,
        ),
    ] {
        assert!(rel(a, b) < bound, "{name}: compliant {a} vs rigid {b}");
    }
    assert!(
        stiff.phase_lag_deg.abs() < 0.5,
        "lag {}",
        stiff.phase_lag_deg
    );
}

/// Under the harmonic drive the hover system is symmetric under the
/// reflection z → −z with t → t + T/2 (docs/model.md §1: r(−w) = S r(w)), so
/// α(t + T/2) = −α(t), u(t + T/2) = u(t), and both half-strokes lift equally.
#[test]
fn half_cycle_symmetry_under_harmonic_drive() {
    for p in [hawkmoth(), rigid()] {
        let r = run(&p);
        let s = &r.final_cycle;
        let n = s.alpha.len();
        let h = n / 2;
        let amp = r.amplitude_deg.alpha.to_radians();
        for k in 0..h {
            assert!(
                (s.alpha[k + h] + s.alpha[k]).abs() < 1e-4 * amp,
                "α at step {k}"
            );
            assert!((s.phi_w[k + h] + s.phi_w[k]).abs() < 1e-4 * amp);
        }
        let down: f64 = s.lift_n[..h].iter().sum();
        let up: f64 = s.lift_n[h..].iter().sum();
        assert!(rel(down, up) < 1e-3, "downstroke {down} vs upstroke {up}");
    }
}

/// Solving for the periodic state (Newton shooting, u included) and plain
/// marching from rest give the same L̄ and P̄: march 40 cycles (the undamped
/// in-plane ringing never lets plain marching meet the tolerance) and
/// compare the last cycle's means. At 800 steps per cycle (as before the
/// exact Jacobians, whose plain march at 400 failed within 40 cycles).
/// Measured ΔL̄ 8.88e-6, ΔP̄ 5.44e-7; asserted within 10×.
#[test]
fn periodic_solver_does_not_move_the_means() {
    let mut p = hawkmoth();
    p.numerics.steps_per_cycle = 800;
    let solved = run(&p);
    assert_eq!(p.numerics.acceleration, Acceleration::HalfPeriod);
    let m = Model::new(&p).unwrap();
    let rate = 2.0 * std::f64::consts::PI * p.drive.frequency_hz;
    let steps = solved.stats.steps_per_cycle;
    let nm = Newmark::new(
        1.0 / p.drive.frequency_hz,
        steps,
        rate * rate,
        p.wing.span_m,
    );
    let mut stats = Stats::default();
    let (mut w, mut wd) = (DofVec::zeros(), DofVec::zeros());
    let mut last = None;
    for _ in 0..40 {
        let c = cycle::run(
            &m,
            &nm,
            steps,
            (&w, &wd),
            cycle::Options::plain(),
            &mut stats,
        )
        .unwrap_or_else(|e| panic!("{e:?}"));
        (w, wd) = (c.end.w, c.end.wd);
        last = Some(c.series);
    }
    let s = last.unwrap();
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let (l, pw) = (mean(&s.lift_n), mean(&s.power_w));
    eprintln!(
        "marched vs solved: ΔL̄ {:.2e}, ΔP̄ {:.2e}",
        rel(l, solved.mean_lift_n),
        rel(pw, solved.mean_power_w)
    );
    assert!(
        rel(l, solved.mean_lift_n) < 8.8e-5,
        "L̄ marched {l} vs solved {}",
        solved.mean_lift_n
    );
    assert!(
        rel(pw, solved.mean_power_w) < 5.4e-6,
        "P̄ marched {pw} vs solved {}",
        solved.mean_power_w
    );
}

/// With structural damping (docs/model.md §5.1) the driver supplies both
/// dissipations, P̄ = D̄_aero + D̄_s, to the trapezoidal rule's O(Δt²):
/// measured 1.31e-5 at ζ_s = 2 % and 1.36e-5 at 5 % (D̄_s/D̄ = 7.4e-4 and
/// 1.7e-3, so leaving D̄_s out would fail), asserted within 10×; D̄_s grows
/// with ζ_s; and without air P̄ = D̄_s alone, measured 1.44e-4, asserted
/// within 10×.
#[test]
fn mean_driver_power_equals_both_dissipations_with_structural_damping() {
    let mut last = 0.0;
    for zeta in [0.02, 0.05] {
        let mut p = hawkmoth();
        p.wing.structural_damping_ratio = zeta;
        let r = run(&p);
        let (a, s) = (r.mean_aero_dissipation_w, r.mean_structural_dissipation_w);
        let e = rel(r.mean_power_w, a + s);
        eprintln!(
            "ζ_s {zeta}: P̄ {:.6e}, D̄_aero {a:.6e}, D̄_s {s:.3e}, balance {e:.2e}",
            r.mean_power_w
        );
        assert!(
            e < 1.4e-4,
            "ζ_s {zeta}: P̄ {} vs {a} + {s} ({e:.1e})",
            r.mean_power_w
        );
        assert!(s > last, "ζ_s {zeta}: D̄_s {s} not above {last}");
        last = s;
    }
    // Without air the structural damping is all the driver feeds.
    let mut p = hawkmoth();
    p.wing.structural_damping_ratio = 0.02;
    p.air.density_kg_m3 = 0.0;
    let r = run(&p);
    let e = rel(r.mean_power_w, r.mean_structural_dissipation_w);
    eprintln!(
        "no air: P̄ {:.6e}, D̄_s {:.6e}, balance {e:.2e}",
        r.mean_power_w, r.mean_structural_dissipation_w
    );
    assert_eq!(r.mean_aero_dissipation_w, 0.0);
    assert!(
        e < 1.4e-3,
        "no air: P̄ {} vs D̄_s {} ({e:.1e})",
        r.mean_power_w,
        r.mean_structural_dissipation_w
    );
}
