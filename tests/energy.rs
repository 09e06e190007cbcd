//! Conservation of mechanical energy (docs/model.md §3, §5): aerodynamics off,
//! driver held still, released from a pitch and twist offset, T + V must stay
//! constant; Newmark's average-acceleration rule conserves it up to the
//! nonlinearity of the model (second order in Δt), so 0.1 % over 20 periods
//! of the slowest mode at 800 steps per period (the stiff twist mode then has
//! ω Δt ≈ 0.5). With structural damping (docs/model.md §5.1) T + V falls by
//! exactly what the damping force dissipates, ∫ ẇᵀ C ẇ dt.

use flapopt::integrate::newmark::{Carry, Newmark, State};
use flapopt::physics::model::Model;
use flapopt::physics::{dof, DofVec};
use flapopt::simulate::Stats;
use flapopt::test_models::hawkmoth;

#[test]
fn free_vibration_conserves_energy() {
    let (drift, dissipated) = free_vibration(0.0, 1.0);
    assert!(drift < 1e-3, "energy drift {drift:.2e}");
    assert_eq!(dissipated, 0.0);
}

/// T + V + ∫ẇᵀCẇ dt stays constant at ζ_s = 2 %, released from a small
/// offset (a thousandth of the one above, where the equations are linear
/// and the trapezoidal rule's energy balance is exact): measured drift
/// 1.35e-8, asserted within 10×, while the damping takes 13.4 % of the
/// energy (asserted above 5 %).
#[test]
fn damped_free_vibration_loses_what_the_damping_dissipates() {
    let (drift, dissipated) = free_vibration(0.02, 1e-3);
    eprintln!("drift {drift:.2e}, dissipated {dissipated:.3} of the initial energy");
    assert!(drift < 1.4e-7, "energy drift {drift:.2e}");
    assert!(dissipated > 0.05, "{dissipated}");
}

/// Release the wing (no air, driver held) from a pitch and twist offset
/// with structural damping ratio `zeta` and march 20 periods of the slowest
/// mode: the largest |(T + V + W_d)/E0 − 1| and the dissipated W_d/E0, W_d
/// the damping's work Σ Δt v̄ᵀ C v̄ (v̄ the step's mean rate, the
/// trapezoidal rule's).
fn free_vibration(zeta: f64, size: f64) -> (f64, f64) {
    let mut p = hawkmoth();
    p.air.density_kg_m3 = 0.0;
    p.wing.structural_damping_ratio = zeta;
    let m = Model::new(&p).unwrap().hold_driver();
    let mut w = DofVec::zeros();
    w[dof::ALPHA] = 0.3 * size;
    w[dof::ETA1] = 0.002 * size;
    w[dof::ETA2] = 0.004 * size;
    // Slowest linearised mode: smallest eigenvalue of L⁻¹ K L⁻ᵀ, M = L Lᵀ.
    let l = m.mass_matrix(&w).cholesky().unwrap().l();
    let li = l.try_inverse().unwrap();
    let k = m.stiffness(&DofVec::zeros());
    let omega_min = (li * k * li.transpose())
        .symmetric_eigenvalues()
        .min()
        .sqrt();
    let period = 2.0 * std::f64::consts::PI / omega_min;
    let steps_per_period = 800;
    let nm = Newmark::new(
        period,
        steps_per_period,
        omega_min * omega_min,
        p.wing.span_m,
    );
    let mut stats = Stats::default();
    let d = m.driver(0.0);
    let mut s: State = nm
        .initial(
            &m,
            0.0,
            (&w, &DofVec::zeros()),
            &DofVec::zeros(),
            &mut Carry::default(),
            &mut stats,
        )
        .unwrap();
    let energy = |s: &State| {
        let (t, v) = m.energy(&d, &s.w, &s.wd);
        t + v
    };
    let e0 = energy(&s);
    let dt = period / steps_per_period as f64;
    let mut jac = Carry::default();
    let (mut worst, mut alpha_max, mut dissipated) = (0.0f64, 0.0f64, 0.0);
    for _ in 0..20 * steps_per_period {
        let next = nm.step(&m, &s, &s.wdd, &mut jac, &mut stats).unwrap();
        let v = (s.wd + next.wd) * 0.5;
        dissipated += dt * v.dot(&(m.damping * v));
        s = next;
        worst = worst.max(((energy(&s) + dissipated) / e0 - 1.0).abs());
        alpha_max = alpha_max.max(s.w[dof::ALPHA].abs());
    }
    // The motion is a real oscillation, not a wing at rest.
    assert!(alpha_max > 0.25 * size, "{alpha_max}");
    (worst, dissipated / e0)
}
