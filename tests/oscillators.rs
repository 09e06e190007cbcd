//! Seven forced linear single-degree-of-freedom oscillators
//! (`test_models::Oscillators`) through the wing's integrator: the periodic
//! state by Newton shooting and the Floquet multipliers of its monodromy
//! against the analytic values e^{λT} and the response F/(k − mΩ² + icΩ).

use flapopt::integrate::floquet::analyse;
use flapopt::integrate::periodic::{steady_state, PeriodicSettings, Scale};
use flapopt::params::Acceleration;
use flapopt::physics::{dof, NDOF};
use flapopt::test_models::Oscillators;
use nalgebra::Complex;

fn solve(osc: &Oscillators, steps: usize) -> flapopt::integrate::periodic::Periodic {
    let set = PeriodicSettings {
        steps_per_cycle: steps,
        max_cycles: 50,
        tol: 1e-10,
        acceleration: Acceleration::Shooting,
    };
    steady_state(osc, &set).unwrap_or_else(|e| panic!("{e:?}"))
}

/// The computed multipliers (scaled monodromy, as `simulate` reports them).
fn multipliers(osc: &Oscillators, steps: usize) -> Vec<Complex<f64>> {
    let p = solve(osc, steps);
    let (m, offset) = p.monodromy.expect("a monodromy");
    assert!(offset <= 1e-4);
    let s = analyse(&Scale::of(osc).monodromy(&m));
    s.multipliers
        .iter()
        .map(|&[re, im]| Complex::new(re, im))
        .collect()
}

fn closest(mu: &[Complex<f64>], e: Complex<f64>) -> f64 {
    mu.iter()
        .map(|m| (m - e).norm())
        .fold(f64::INFINITY, f64::min)
}

/// Each oscillator's pair of multipliers: exactly the trapezoidal rule's
/// ((1 + λΔt/2)/(1 − λΔt/2))^N, and e^{λT} within the rule's error, which
/// falls as Δt² (doubling the steps divides it by 4).
#[test]
fn multipliers_are_the_analytic_exp_lambda_t() {
    let osc = Oscillators::new();
    let t = osc.period;
    let mut errors = [[0.0f64; NDOF]; 2];
    for (j, steps) in [400usize, 800].into_iter().enumerate() {
        let mu = multipliers(&osc, steps);
        assert_eq!(mu.len(), 2 * NDOF);
        let dt = t / steps as f64;
        for (i, error) in errors[j].iter_mut().enumerate() {
            for l in osc.exponents(i) {
                let half = l * (dt / 2.0);
                let discrete = ((Complex::new(1.0, 0.0) + half) / (Complex::new(1.0, 0.0) - half))
                    .powi(steps as i32);
                let d = closest(&mu, discrete);
                assert!(
                    d < 1e-9,
                    "oscillator {i}, {steps} steps: {discrete} missing ({d:.1e}); {mu:?}"
                );
                let exact = (l * t).exp();
                let e = closest(&mu, exact);
                // The rule's phase error, N (ω_n Δt)³ / 12, bounds it (×2).
                let bound = 2.0 * steps as f64 * (l.norm() * dt).powi(3) / 12.0;
                assert!(e < bound, "oscillator {i}: {e} > {bound}");
                *error = error.max(e);
            }
        }
    }
    eprintln!("|μ − e^(λT)| at 400 / 800 steps: {errors:?}");
    for (i, (e400, e800)) in errors[0].iter().zip(&errors[1]).enumerate() {
        let ratio = e400 / e800;
        assert!(
            (3.5..4.5).contains(&ratio),
            "oscillator {i}: error ratio {ratio}"
        );
    }
}

/// The verdict: every multiplier inside the unit circle (stable), the pair
/// of the in-plane coordinate u identified as such (its eigenvector is all
/// (u, u̇)) and reported apart, the largest of the rest e^{−ζω_n T} of the
/// least damped other oscillator.
#[test]
fn stability_verdict_and_the_in_plane_pair() {
    let osc = Oscillators::new();
    let p = solve(&osc, 800);
    let s = analyse(&Scale::of(&osc).monodromy(&p.monodromy.unwrap().0));
    let modulus = |i: usize| (osc.exponents(i)[0] * osc.period).exp().norm();
    assert!(s.stable);
    assert!(
        (s.in_plane_share - 1.0).abs() < 1e-9,
        "{}",
        s.in_plane_share
    );
    let u_err = (s.in_plane_modulus / modulus(dof::U) - 1.0).abs();
    eprintln!("in-plane |μ| relative error {u_err:.2e}");
    assert!(u_err < 1e-3, "{u_err}"); // measured 2.1e-4
    let rest = (0..NDOF)
        .filter(|&i| i != dof::U)
        .map(modulus)
        .fold(0.0, f64::max);
    let rest_err = (s.max_floquet_modulus / rest - 1.0).abs();
    eprintln!("largest other |μ| relative error {rest_err:.2e}");
    assert!(
        rest_err < 4.4e-6, // measured 4.4e-7
        "{} vs {rest}",
        s.max_floquet_modulus
    );
}

/// The periodic state that shooting finds is the forced response
/// Re[X e^{iΩt}] at t = 0, to the rule's O(Δt²) error.
#[test]
fn periodic_state_is_the_forced_response() {
    let osc = Oscillators::new();
    let (x, v) = osc.periodic_state();
    let err = |steps| {
        let p = solve(&osc, steps);
        assert_eq!(p.solver, Acceleration::Shooting);
        let (w, wd) = p.start;
        let scale = osc.omega();
        (0..NDOF)
            .map(|i| {
                let size = x[i].hypot(v[i] / scale);
                ((w[i] - x[i]).abs().max((wd[i] - v[i]).abs() / scale)) / size
            })
            .fold(0.0, f64::max)
    };
    let (e400, e800) = (err(400), err(800));
    eprintln!("periodic state error {e400:.2e} (400 steps), {e800:.2e} (800)");
    // Measured 7.61e-5 and 1.90e-5: the trapezoidal rule's O(Δt²).
    assert!(e400 < 7.6e-4, "{e400}");
    assert!((3.5..4.5).contains(&(e400 / e800)), "{e400} {e800}");
}

/// The wing at rest, without air and with the driver held, is a linear
/// oscillator M q̈ + C q̇ + K q = 0 about its (trivial) periodic orbit, with
/// the Rayleigh damping C = β K_e of docs/model.md §5.1 (ζ_s = 2 %): the
/// multipliers of its monodromy are, exactly, the trapezoidal rule's map
/// ((1 + λΔt/2)/(1 − λΔt/2))^N of the eigenvalues λ of the quadratic
/// eigenproblem (λ²M + λC + K)v = 0 (measured to 1.6e-13, asserted within
/// 10×), and e^{λT} within the rule's error for the modes the step resolves
/// (|λ|Δt < 0.1); and the lowest elastic mode with α and φ_w held has the
/// damping ratio ζ_s.
#[test]
fn the_damped_wing_at_rest_has_multipliers_exp_lambda_t() {
    use flapopt::physics::model::Model;
    use flapopt::physics::modes::elastic_modes;
    use nalgebra::DMatrix;
    let zeta = 0.02;
    let mut p = flapopt::test_models::hawkmoth();
    p.air.density_kg_m3 = 0.0;
    p.wing.structural_damping_ratio = zeta;
    let m = Model::new(&p).unwrap().hold_driver();
    let steps = 800;
    let set = PeriodicSettings {
        steps_per_cycle: steps,
        max_cycles: 20,
        tol: 1e-10,
        acceleration: Acceleration::Shooting,
    };
    let per = steady_state(&m, &set).unwrap_or_else(|e| panic!("{e:?}"));
    let (mono, _) = per.monodromy.expect("a monodromy");
    let mu: Vec<Complex<f64>> = analyse(&Scale::of(&m).monodromy(&mono))
        .multipliers
        .iter()
        .map(|&[re, im]| Complex::new(re, im))
        .collect();
    let t = m.drive.period();
    let dt = t / steps as f64;
    let one = Complex::new(1.0, 0.0);
    // λ from the first-order form [[0, I], [−M⁻¹K, −M⁻¹C]].
    let zero = flapopt::physics::DofVec::zeros();
    let mass = m.mass_matrix(&zero);
    let minv = mass.try_inverse().unwrap();
    let (mk, mc) = (-minv * m.stiffness(&zero), -minv * m.damping);
    let a = DMatrix::from_fn(2 * NDOF, 2 * NDOF, |i, j| match (i < NDOF, j < NDOF) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - NDOF == i)),
        (false, true) => mk[(i - NDOF, j)],
        (false, false) => mc[(i - NDOF, j - NDOF)],
    });
    // The first-order form's eigenvalues lose ~ε‖A‖ to the stiff u mode's
    // ω²; Newton on the complex-symmetric (λ²M + λC + K)v = 0 restores
    // them: λ ← λ − vᵀQv / vᵀQ′v, v by inverse iteration.
    let cplx = |x: &flapopt::physics::DofMat| x.map(|e| Complex::new(e, 0.0));
    let (mm, cc, kk) = (cplx(&mass), cplx(&m.damping), cplx(&m.stiffness(&zero)));
    let lambdas: Vec<Complex<f64>> = a
        .complex_eigenvalues()
        .iter()
        .map(|&l0| {
            let mut l = l0;
            for _ in 0..4 {
                let q = mm * (l * l) + cc * l + kk;
                let Some(v) = q
                    .lu()
                    .solve(&nalgebra::SVector::<Complex<f64>, NDOF>::repeat(one))
                else {
                    break;
                };
                let v = v.unscale(v.norm());
                let dq = mm * (l * 2.0) + cc;
                let step = (v.transpose() * q * v)[0] / (v.transpose() * dq * v)[0];
                if step.is_finite() {
                    l -= step;
                }
            }
            l
        })
        .collect();
    for l in lambdas.iter() {
        let discrete = ((one + l * (dt / 2.0)) / (one - l * (dt / 2.0))).powi(steps as i32);
        let d = closest(&mu, discrete);
        assert!(d < 1.6e-12, "λ {l}: {discrete} missing ({d:.1e}); {mu:?}");
        if l.norm() * dt < 0.1 {
            let exact = (l * t).exp();
            let bound = 2.0 * steps as f64 * (l.norm() * dt).powi(3) / 12.0 + 1e-9;
            let e = closest(&mu, exact);
            assert!(e < bound, "λ {l}: |μ − e^(λT)| {e:.1e} > {bound:.1e}");
        }
    }
    // The lowest elastic mode with α and φ_w held has the damping ratio
    // vᵀCv / (2ω_1 vᵀMv) = ζ_s.
    let omega_1 = elastic_modes(&m).unwrap()[0].omega;
    let e = 2..NDOF;
    let block = |x: &flapopt::physics::DofMat| {
        DMatrix::from_fn(NDOF - 2, NDOF - 2, |i, j| x[(e.start + i, e.start + j)])
    };
    let (me, ke, ce) = (block(&mass), block(&m.stiffness(&zero)), block(&m.damping));
    let l_inv = me.clone().cholesky().unwrap().l().try_inverse().unwrap();
    let eig = (&l_inv * &ke * l_inv.transpose()).symmetric_eigen();
    let i = eig.eigenvalues.imin();
    let v = l_inv.transpose() * eig.eigenvectors.column(i);
    let ratio = v.dot(&(&ce * &v)) / (2.0 * omega_1 * v.dot(&(&me * &v)));
    assert!((eig.eigenvalues[i].sqrt() / omega_1 - 1.0).abs() < 1e-12);
    assert!(
        (ratio / zeta - 1.0).abs() < 1e-12,
        "modal damping ratio {ratio}"
    );
}
