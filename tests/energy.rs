//! Conservation of mechanical energy (docs/model.md §3, §5): aerodynamics off,
//! driver held still, released from a pitch and twist offset, T + V must stay
//! constant; Newmark's average-acceleration rule conserves it up to the
//! nonlinearity of the model (second order in Δt), so 0.1 % over 20 periods
//! of the slowest mode at 800 steps per period (the stiff twist mode then has
//! ω Δt ≈ 0.5).

use flapopt::integrate::newmark::{Carry, Newmark, State};
use flapopt::physics::model::Model;
use flapopt::physics::{dof, DofVec};
use flapopt::simulate::Stats;
use flapopt::test_models::hawkmoth;

#[test]
fn free_vibration_conserves_energy() {
    let mut p = hawkmoth();
    p.air.density_kg_m3 = 0.0;
    let m = Model::new(&p).unwrap().hold_driver();
    let mut w = DofVec::zeros();
    w[dof::ALPHA] = 0.3;
    w[dof::ETA1] = 0.002;
    w[dof::ETA2] = 0.004;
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
    let mut jac = Carry::default();
    let mut worst: f64 = 0.0;
    let mut alpha_max: f64 = 0.0;
    for _ in 0..20 * steps_per_period {
        s = nm.step(&m, &s, &s.wdd, &mut jac, &mut stats).unwrap();
        worst = worst.max((energy(&s) / e0 - 1.0).abs());
        alpha_max = alpha_max.max(s.w[dof::ALPHA].abs());
    }
    assert!(
        worst < 1e-3,
        "energy drift {worst:.2e} (slowest period {period:.2e} s)"
    );
    // The motion is a real oscillation, not a wing at rest.
    assert!(alpha_max > 0.25, "{alpha_max}");
}
