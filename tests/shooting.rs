//! Newton shooting, the monodromy matrix and Floquet stability (docs/model.md §5,
//! docs/numerics.md): the shooting solver against plain marching and Anderson
//! mixing, the tangent-propagated monodromy against finite differences of
//! the cycle map and against the analytic multipliers of the linearised
//! plate, the benchmark's stability verdict, and warm starts.

use flapopt::integrate::cycle::{self, NX};
use flapopt::integrate::floquet::analyse;
use flapopt::integrate::newmark::Newmark;
use flapopt::integrate::periodic::Scale;
use flapopt::integrate::record::TimeSeries;
use flapopt::params::{Acceleration, Params, ThoraxModel};
use flapopt::physics::model::Model;
use flapopt::physics::{dof, DofMat, DofVec, NDOF};
use flapopt::simulate::{simulate, simulate_from, SimResult, Stats};
use flapopt::test_models::hawkmoth;
use nalgebra::{Complex, DMatrix};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn run(p: &Params) -> SimResult {
    simulate(p).unwrap_or_else(|e| panic!("{e}"))
}

fn benchmark(thorax: ThoraxModel) -> Params {
    let mut p = hawkmoth();
    p.thorax.model = thorax;
    p
}

fn newmark(p: &Params, steps: usize) -> Newmark {
    let rate = 2.0 * std::f64::consts::PI * p.drive.frequency_hz;
    Newmark::new(
        1.0 / p.drive.frequency_hz,
        steps,
        rate * rate,
        p.wing.span_m,
    )
}

/// Plain marching from rest for `cycles` cycles of `steps` steps: the last
/// cycle's series, or the 0-based cycle whose step failed and why.
fn march_from_rest(
    p: &Params,
    steps: usize,
    cycles: usize,
) -> Result<TimeSeries, (usize, cycle::CycleError)> {
    let m = Model::new(p).unwrap();
    let nm = newmark(p, steps);
    let mut stats = Stats::default();
    let (mut w, mut wd) = (DofVec::zeros(), DofVec::zeros());
    m.prescribe(&m.driver(0.0), &mut w, &mut wd, &mut DofVec::zeros());
    let mut last = None;
    for k in 0..cycles {
        let c = cycle::run(
            &m,
            &nm,
            steps,
            (&w, &wd),
            cycle::Options::plain(),
            &mut stats,
        )
        .map_err(|e| (k, e))?;
        (w, wd) = (c.end.w, c.end.wd);
        last = Some(c.series);
    }
    Ok(last.expect("at least one cycle"))
}

/// Shooting, Anderson mixing and plain marching reach the same
/// L̄ and P̄ within 1e-5 on the rigid and the compliant benchmark. Plain
/// marching never meets the tolerance (the in-plane ringing does not
/// decay), so it marches 40 cycles from rest and its last cycle is compared;
/// at 800 steps per cycle, as in `tests/periodic.rs`. With the rigid thorax
/// the u ringing, which the samples of a cycle do not resolve (ωΔt ≈ 6.5),
/// reaches the driver torque directly and makes the marched P̄ beat by
/// ±2.6e-4 from cycle to cycle (measured over cycles 10–80), so there the
/// marched cycle's mean aerodynamic dissipation D̄ is compared, which a
/// periodic orbit's P̄ equals (`tests/periodic.rs`); with the compliant
/// thorax the spring filters the ringing and P̄ itself is compared.
#[test]
fn shooting_matches_plain_marching_and_anderson() {
    for thorax in [ThoraxModel::Rigid, ThoraxModel::Compliant] {
        let mut p = benchmark(thorax);
        p.numerics.steps_per_cycle = 800;
        p.numerics.acceleration = Acceleration::Shooting;
        let shot = run(&p);
        assert_eq!(shot.status.solver, Acceleration::Shooting, "{thorax:?}");
        assert!(shot.status.converged && shot.status.periodic_residual <= 1e-7);
        let mut pa = p.clone();
        pa.numerics.acceleration = Acceleration::Anderson;
        let mixed = run(&pa);
        let s = march_from_rest(&p, 800, 40).unwrap_or_else(|(k, e)| panic!("cycle {k}: {e:?}"));
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let marched_power = match thorax {
            ThoraxModel::Rigid => mean(&s.power_aero_w),
            ThoraxModel::Compliant => mean(&s.power_w),
        };
        // 10× the measured ΔL̄, ΔP̄ (docs/verification.md).
        let (marched_bound, anderson_bound) = match thorax {
            ThoraxModel::Rigid => ((2.3e-5, 2.2e-5), (1.2e-9, 6.5e-8)),
            ThoraxModel::Compliant => ((8.8e-5, 5.4e-6), (9.2e-8, 7.9e-7)),
        };
        for (what, l, pw, bound) in [
            ("marched", mean(&s.lift_n), marched_power, marched_bound),
            (
                "anderson",
                mixed.mean_lift_n,
                mixed.mean_power_w,
                anderson_bound,
            ),
        ] {
            let (dl, dp) = (rel(l, shot.mean_lift_n), rel(pw, shot.mean_power_w));
            eprintln!("{thorax:?}: shooting vs {what}: ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}");
            assert!(
                dl < bound.0 && dp < bound.1,
                "{thorax:?} {what}: ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}"
            );
        }
    }
}

/// The monodromy matrix from tangent propagation equals central finite
/// differences of the cycle map at the rigid benchmark's periodic state
/// (in scaled units; Newton tolerance tightened so that the differences
/// resolve it). Measured 1.15e-5 of the largest entry with the default 16
/// Gauss points (6.3e-6 with 50 midpoint strips): the strip loads are C¹
/// but not C² where V or Ω change sign, so central differences are only
/// first-order accurate there, and a Gauss point carries more of the span
/// than a strip; asserted below 2e-5.
#[test]
fn monodromy_matches_finite_differences_of_the_cycle_map() {
    let p = benchmark(ThoraxModel::Rigid);
    let r = run(&p);
    let m = Model::new(&p).unwrap();
    let steps = r.stats.steps_per_cycle;
    let mut nm = newmark(&p, steps);
    nm.tol *= 1e-4;
    let sc = Scale::of(&m);
    let (w0, wd0) = (
        DofVec::from(r.periodic_state.w),
        DofVec::from(r.periodic_state.wd),
    );
    let x0 = sc.pack(&w0, &wd0);
    let mut stats = Stats::default();
    let c = cycle::run(
        &m,
        &nm,
        steps,
        (&w0, &wd0),
        cycle::Options::with_monodromy(),
        &mut stats,
    )
    .unwrap();
    let mono = sc.monodromy(&c.monodromy.unwrap());
    let h = 1e-5;
    let mut fd = DMatrix::<f64>::zeros(NX, NX);
    for j in 0..NX {
        if j % NDOF == dof::PHI_W {
            continue; // prescribed by the rigid thorax: zero column
        }
        let mut end = |s: f64| {
            let mut x = x0.clone();
            x[j] += s * h;
            let (w, wd) = sc.unpack(&x);
            let c = cycle::run(
                &m,
                &nm,
                steps,
                (&w, &wd),
                cycle::Options::plain(),
                &mut stats,
            )
            .unwrap();
            sc.pack(&c.end.w, &c.end.wd)
        };
        let col = (end(1.0) - end(-1.0)) / (2.0 * h);
        fd.set_column(j, &col);
    }
    let err = (&mono - &fd).amax();
    eprintln!("monodromy vs FD: {err:.2e} of max {:.2e}", mono.amax());
    assert!(err < 2e-5 * mono.amax(), "{err:e} vs {:e}", mono.amax());
}

/// At rest with no air and the driver held, X = 0 is a periodic orbit of the
/// rigid-thorax wing whose monodromy is that of the linearised plate
/// M₀ẅ + K₀w = 0 (the velocity terms are quadratic). The trapezoidal rule
/// maps each mode's λ = ±iω to (1 + λΔt/2)/(1 − λΔt/2) per step, so the
/// multipliers are exactly those numbers to the N-th power; the slowest
/// mode's also approaches the continuous exp(λT) within N(ωΔt)³/12.
/// On the benchmark's periodic orbit (symmetric over half a period), a
/// monodromy cycle whose second half takes the reflected partial
/// derivatives of its first (`Options::mirror`) builds half the tangents and
/// agrees with the exact one (the same cycle built step by step) to the
/// order of its mirror offset; from rest, far from the orbit, it builds all.
#[test]
fn a_mirrored_monodromy_matches_the_exact_one_on_the_orbit() {
    let p = benchmark(ThoraxModel::Compliant);
    let r = run(&p);
    let m = Model::new(&p).unwrap();
    let steps = 400;
    let nm = newmark(&p, steps);
    let sc = Scale::of(&m);
    let limit = flapopt::integrate::periodic::MIRROR_LIMIT;
    let cycle = |(w, wd): (&DofVec, &DofVec), mirror| {
        let mut stats = Stats::default();
        let opts = cycle::Options {
            mirror,
            ..cycle::Options::with_monodromy()
        };
        let c = cycle::march(&m, &nm, steps, (w, wd), opts, &mut stats).unwrap();
        (
            sc.monodromy(&c.monodromy.unwrap()),
            c.mirror_offset,
            stats.jacobians,
        )
    };
    let (w, wd) = (r.periodic_state.w.into(), r.periodic_state.wd.into());
    let (exact, off0, n0) = cycle((&w, &wd), None);
    let (mirrored, off, n) = cycle((&w, &wd), Some(limit));
    let err = (&mirrored - &exact).amax();
    eprintln!(
        "mirror offset {off:.2e}: |ΔM| {err:.2e} of {:.2e}; tangents {n} vs {n0}",
        exact.amax()
    );
    // Each cycle also rebuilds a couple of step matrices in its Newton
    // iterations; the instants T/2, …, T take no tangents of their own.
    assert_eq!(off0, 0.0);
    assert_eq!(n0 - n, steps / 2 + 1);
    assert!(off > 0.0 && off <= limit, "{off:e}");
    assert!(err <= 10.0 * off * exact.amax(), "{err:e}");
    let (mu, mu0) = (analyse(&mirrored), analyse(&exact));
    assert!((mu.max_floquet_modulus - mu0.max_floquet_modulus).abs() < 1e-6);
    assert!((mu.in_plane_modulus - mu0.in_plane_modulus).abs() < 1e-6);
    let (rw, rwd) = flapopt::integrate::periodic::rest(&m);
    let (_, off, n) = cycle((&rw, &rwd), Some(limit));
    let (_, _, n0) = cycle((&rw, &rwd), None);
    assert_eq!((off, n), (0.0, n0));
}

/// `half-period` solves the half-period map Ψ(X) = R X(T/2) (its cycles
/// after the predictor take half the steps) and reports the full cycle as
/// the first half and the reflected second, with the monodromy (R T_h)².
/// Both are what the cycle map gives: one full cycle marched step by step
/// from the reported periodic state returns to it within the tolerance,
/// has the same L̄ and P̄ (to the steps' Newton tolerance) and the same
/// multipliers; and they agree with `shooting` as closely, with fewer
/// Jacobians (538 against 737 on the benchmark). `half-period` is the
/// default solver.
#[test]
fn the_half_period_search_reports_what_a_full_cycle_gives() {
    let mut p = benchmark(ThoraxModel::Compliant);
    assert_eq!(p.numerics.acceleration, Acceleration::HalfPeriod);
    p.numerics.acceleration = Acceleration::Shooting;
    let shot = run(&p);
    p.numerics.acceleration = Acceleration::HalfPeriod;
    let r = run(&p);
    assert_eq!(r.status.solver, Acceleration::HalfPeriod);
    assert!(
        rel(r.mean_lift_n, shot.mean_lift_n) < 1e-9
            && rel(r.mean_power_w, shot.mean_power_w) < 1e-9
    );
    assert!((r.stability.max_floquet_modulus - shot.stability.max_floquet_modulus).abs() < 1e-6);
    assert!(
        r.stats.jacobians < 600 && shot.stats.jacobians > 700,
        "{} vs {}",
        r.stats.jacobians,
        shot.stats.jacobians
    );
    let steps = p.numerics.steps_per_cycle;
    let predictor = flapopt::integrate::periodic::PREDICTOR_CYCLES;
    let coarse = flapopt::integrate::periodic::predictor_steps(steps);
    assert_eq!(
        r.stats.steps,
        predictor * coarse + (r.stats.cycles - predictor) * steps / 2,
        "{:?}",
        r.stats
    );
    let m = Model::new(&p).unwrap();
    let sc = Scale::of(&m);
    let (w, wd): (DofVec, DofVec) = (r.periodic_state.w.into(), r.periodic_state.wd.into());
    let c = cycle::run(
        &m,
        &newmark(&p, steps),
        steps,
        (&w, &wd),
        cycle::Options::with_monodromy(),
        &mut Stats::default(),
    )
    .unwrap();
    let mismatch = (sc.pack(&c.end.w, &c.end.wd) - sc.pack(&w, &wd)).amax();
    let lift = flapopt::simulate::mean(&c.series.lift_n);
    let power = flapopt::simulate::mean(&c.series.power_w);
    let full = analyse(&sc.monodromy(&c.monodromy.unwrap()));
    eprintln!(
        "full cycle: mismatch {mismatch:.2e} (reported {:.2e}); ΔL̄ {:.1e}, ΔP̄ {:.1e}; |μ| {} vs {}",
        r.stats.periodic_residual,
        rel(lift, r.mean_lift_n),
        rel(power, r.mean_power_w),
        full.max_floquet_modulus,
        r.stability.max_floquet_modulus
    );
    assert!(mismatch <= p.numerics.periodic_tol, "{mismatch:e}");
    // Up to the steps' Newton tolerance (the fresh cycle starts its steps
    // from extrapolation): 7e-9 and 5e-8, as between the solvers.
    assert!(rel(lift, r.mean_lift_n) < 1e-7 && rel(power, r.mean_power_w) < 1e-7);
    assert!((full.max_floquet_modulus - r.stability.max_floquet_modulus).abs() < 1e-6);
    assert!((full.in_plane_modulus - r.stability.in_plane_modulus).abs() < 1e-6);
}

#[test]
fn linear_multipliers_match_the_trapezoidal_and_continuous_values() {
    let mut p = benchmark(ThoraxModel::Rigid);
    p.air.density_kg_m3 = 0.0;
    let m = Model::new(&p).unwrap().hold_driver();
    let steps = 400;
    let nm = newmark(&p, steps);
    let mut stats = Stats::default();
    let z = DofVec::zeros();
    let c = cycle::run(
        &m,
        &nm,
        steps,
        (&z, &z),
        cycle::Options::with_monodromy(),
        &mut stats,
    )
    .unwrap();
    let mu: Vec<Complex<f64>> = c
        .monodromy
        .unwrap()
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    // Modal frequencies of the six unprescribed coordinates: K v = ω² M v.
    let free = |a: &DofMat| a.view((1, 1), (NDOF - 1, NDOF - 1)).clone_owned();
    let (mm, kk) = (free(&m.mass_matrix(&z)), free(&m.stiffness(&z)));
    let li = mm.cholesky().unwrap().l().try_inverse().unwrap();
    let omegas: Vec<f64> = (&li * kk * li.transpose())
        .symmetric_eigenvalues()
        .iter()
        .map(|l| l.sqrt())
        .collect();
    let dt = nm.dt;
    let n = steps as i32;
    let mut expected = vec![Complex::new(0.0, 0.0); 2];
    for &w in &omegas {
        let l = Complex::new(0.0, w * dt / 2.0);
        let zed = ((Complex::new(1.0, 0.0) + l) / (Complex::new(1.0, 0.0) - l)).powi(n);
        expected.push(zed);
        expected.push(zed.conj());
    }
    for e in &expected {
        let d = mu
            .iter()
            .map(|m| (m - e).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 1e-8,
            "expected multiplier {e} missing (closest {d:.1e}); got {mu:?}"
        );
    }
    let slow = omegas.iter().copied().fold(f64::INFINITY, f64::min);
    let t = n as f64 * dt;
    let cont = Complex::new(0.0, slow * t).exp();
    let bound = n as f64 * (slow * dt).powi(3) / 12.0;
    let d = mu
        .iter()
        .map(|m| (m - cont).norm())
        .fold(f64::INFINITY, f64::min);
    eprintln!("slowest ω {slow:.1} rad/s: |μ − exp(iωT)| {d:.2e} (bound {bound:.2e})");
    assert!(d <= 1.01 * bound + 1e-10, "{d:e} > {bound:e}");
}

/// The rigid benchmark's orbit is stable and its neutral in-plane pair is
/// found: finite differences of the same model give |μ| = 0.999995
/// with an eigenvector 84 % u for the pair and 0.63 for the next.
#[test]
fn rigid_benchmark_is_stable_with_a_neutral_in_plane_pair() {
    let r = run(&benchmark(ThoraxModel::Rigid));
    let s = &r.stability;
    eprintln!(
        "rigid: in-plane |μ| {:.7} (share {:.3}), max other {:.4}",
        s.in_plane_modulus, s.in_plane_share, s.max_floquet_modulus
    );
    assert!(s.stable);
    assert!((s.in_plane_modulus - 0.999995).abs() < 2e-6);
    assert!((s.in_plane_share - 0.84).abs() < 0.01);
    assert!((s.max_floquet_modulus - 0.63).abs() < 0.005);
    assert_eq!(s.multipliers.len(), NX);
}

/// A warm start from a neighbour's periodic state (k_α 2 % away) reaches
/// the same orbit as a cold start, in fewer cycles.
/// The iteration target: a cold search of the benchmark takes at most 2
/// Newton iterations per Newmark step on average. `shooting` builds two
/// monodromies (one to steer, one on the orbit for its stability, whose
/// second half reflects its first; docs/speed.md): 6 780 iterations over
/// 3 600 steps and 737 Jacobians when measured (938 with both monodromies
/// built step by step). `half-period` (the default) builds both on half
/// cycles: 3 414 iterations over 2 000 steps and 538 Jacobians.
#[test]
fn cold_benchmark_takes_at_most_two_newton_iterations_per_step() {
    // (solver, Jacobians measured): a count above 1.25× the measured one
    // means the search took another path.
    for (solver, measured) in [
        (Acceleration::Shooting, 737),
        (Acceleration::HalfPeriod, 538),
    ] {
        let mut p = benchmark(ThoraxModel::Compliant);
        p.numerics.acceleration = solver;
        let r = run(&p);
        assert_eq!(r.status.solver, solver);
        assert_eq!(r.status.refined_from, None);
        let s = &r.stats;
        let per_step = s.newton_iterations as f64 / s.steps as f64;
        eprintln!("{solver:?} {s:?}: {per_step:.3} iterations per step");
        assert!(per_step <= 2.0, "{per_step}");
        // The steering and the orbit's monodromy cycles' tangents, plus the
        // few step matrices the other cycles rebuild.
        let cap = measured * 5 / 4;
        assert!(
            (measured * 4 / 5..cap).contains(&s.jacobians),
            "{solver:?}: {}",
            s.jacobians
        );
        assert!(r.stability.monodromy_offset <= flapopt::integrate::periodic::FLOQUET_OFFSET);
    }
}

#[test]
fn warm_start_from_a_neighbour() {
    let p = benchmark(ThoraxModel::Compliant);
    let cold = run(&p);
    let mut q = p.clone();
    q.hinge.k_alpha_nm_per_rad *= 1.02;
    let q_cold = run(&q);
    let warm = simulate_from(&q, &cold.periodic_state).unwrap();
    eprintln!("cycles: cold {}, warm {}", q_cold.cycles, warm.cycles);
    assert!(warm.status.warm_start && warm.status.converged);
    assert!(rel(warm.mean_lift_n, q_cold.mean_lift_n) < 1e-6);
    assert!(rel(warm.mean_power_w, q_cold.mean_power_w) < 1e-6);
    assert!(
        warm.cycles < q_cold.cycles,
        "{} vs {}",
        warm.cycles,
        q_cold.cycles
    );
}

/// Why a warm start 2 % away still builds a monodromy of its own
/// (docs/numerics.md, *Warm starts*): the multiplier pair led by the pitch
/// α rotates by ~15° per 1 % of k_α (17.3° → 48.1° at +2 %), so the
/// neighbour's M − I is no Newton matrix for the design. A chord iteration
/// X ← X − (M_A − I)⁻¹ G_B(X) contracts, to first order, at the spectral
/// radius of I − (M_A − I)⁻¹(M_B − I): 0.94. The in-plane pair is not the
/// cause: it stays at 62.3°, |μ − 1| ≈ 1.04, so M − I is well conditioned.
#[test]
fn a_neighbours_monodromy_is_no_newton_matrix_two_percent_away() {
    let p = benchmark(ThoraxModel::Compliant);
    let mut q = p.clone();
    q.hinge.k_alpha_nm_per_rad *= 1.02;
    let orbit = |p: &Params| {
        let model = Model::new(p).unwrap();
        let set = flapopt::simulate::settings(p);
        let o = flapopt::integrate::periodic::steady_state(&model, &set).unwrap();
        let (m, offset) = o.monodromy.expect("the orbit's monodromy");
        assert!(offset <= flapopt::integrate::periodic::FLOQUET_OFFSET);
        Scale::of(&model).monodromy(&m)
    };
    let (ma, mb) = (orbit(&p), orbit(&q));
    // Multipliers sorted by modulus: the in-plane pair first, then the α pair.
    let pairs = |m: &DMatrix<f64>| {
        let s = analyse(m);
        let mu: Vec<Complex<f64>> = s
            .multipliers
            .iter()
            .map(|z| Complex::new(z[0], z[1]))
            .collect();
        assert!((mu[0].norm() - s.in_plane_modulus).abs() < 1e-12);
        let angle = |z: Complex<f64>| z.arg().abs().to_degrees();
        (mu[0], angle(mu[0]), angle(mu[2]))
    };
    let (ua, ua_deg, alpha_a) = pairs(&ma);
    let (_, ub_deg, alpha_b) = pairs(&mb);
    eprintln!("in-plane {ua_deg:.2}° → {ub_deg:.2}°, α pair {alpha_a:.1}° → {alpha_b:.1}°");
    assert!((ua_deg - 62.3).abs() < 1.0 && (ua_deg - ub_deg).abs() < 0.5);
    assert!(((ua - Complex::new(1.0, 0.0)).norm() - 1.04).abs() < 0.05);
    assert!((alpha_a - 17.3).abs() < 2.0 && (alpha_b - 48.1).abs() < 2.0);
    let eye = DMatrix::<f64>::identity(NX, NX);
    let e = &eye - (&ma - &eye).lu().solve(&(&mb - &eye)).unwrap();
    let rho = e
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    eprintln!("chord rate with the neighbour's monodromy: {rho:.3}");
    assert!((rho - 0.94).abs() < 0.03, "{rho}");
}

/// The beetle validation case (bending ~40°): Anderson mixing converges to
/// a periodic state that plain marching from rest does not settle on
/// (docs/numerics.md); its Floquet multipliers say why: a pair outside the
/// unit circle, so the orbit is reported unstable. The orbit also fails
/// its self-checks (peak tip bending 36.4°, tip twist 15.8°, beyond the
/// plate model's 15°), so it is only reported with
/// `numerics.allow_suspect`, and flagged.
#[test]
fn mixing_converges_to_an_unstable_beetle_orbit() {
    let mut p = flapopt::test_models::beetle();
    // The shipped file sets allow_suspect; without it the orbit is refused.
    assert!(p.numerics.allow_suspect);
    p.numerics.allow_suspect = false;
    p.numerics.acceleration = Acceleration::Anderson;
    let e = flapopt::simulate(&p).expect_err("the beetle orbit fails its checks");
    assert!(
        e.to_string()
            .contains("tip_bending check failed: peak tip bending 36."),
        "{e}"
    );
    p.numerics.allow_suspect = true;
    let r = run(&p);
    let failed: Vec<&str> = r.suspect.iter().map(|v| v.check).collect();
    assert_eq!(failed, ["tip_bending", "tip_twist"]);
    let s = &r.stability;
    eprintln!(
        "beetle: max |μ| {:.4}, in-plane {:.4}",
        s.max_floquet_modulus, s.in_plane_modulus
    );
    assert!(r.status.converged);
    assert!(!s.stable);
    assert!(s.max_floquet_modulus > 1.2, "{}", s.max_floquet_modulus);
}

/// The same beetle from the default search (shooting, which stalls and
/// hands its best state to Anderson mixing) also ends on an unstable
/// periodic orbit, and says so. The beetle has more than one: the default
/// search lands on L̄ 0.0422 N with a real leading multiplier 3.37 (a
/// saddle), Anderson mixing from rest on L̄ 0.0425 N with a complex pair of
/// modulus 1.33, angle ≈ 139° (a secondary Hopf, Neimark–Sacker,
/// instability). Either way the wing
/// started from rest does not settle on a periodic motion here (plain
/// marching does not settle within 400 cycles, docs/numerics.md). Each
/// orbit is a fixed point of the cycle map: Anderson mixing started from
/// it stays on it.
#[test]
fn default_search_reaches_an_unstable_beetle_orbit_and_says_so() {
    let p = flapopt::test_models::beetle();
    let mut q = p.clone();
    q.numerics.acceleration = Acceleration::Anderson;
    let (a, b) = (run(&p), run(&q));
    eprintln!(
        "beetle default: L̄ {:.5} N, max |μ| {:.4}; anderson: L̄ {:.5} N, max |μ| {:.4}",
        a.mean_lift_n,
        a.stability.max_floquet_modulus,
        b.mean_lift_n,
        b.stability.max_floquet_modulus
    );
    for r in [&a, &b] {
        assert!(r.status.converged && !r.stability.stable);
        assert!(r.stability.max_floquet_modulus > 1.2);
        let again = simulate_from(&q, &r.periodic_state).unwrap();
        assert!((again.mean_lift_n / r.mean_lift_n - 1.0).abs() < 1e-6);
        assert!(again.cycles <= 3, "{}", again.cycles);
    }
    // Anderson's orbit: a complex leading pair, lost by oscillation.
    let [m0, m1] = [b.stability.multipliers[0], b.stability.multipliers[1]];
    assert!((m0[0] - m1[0]).abs() < 1e-9 && (m0[1] + m1[1]).abs() < 1e-9);
    let (modulus, angle) = (m0[0].hypot(m0[1]), m0[1].atan2(m0[0]).abs().to_degrees());
    assert!((modulus - 1.33).abs() < 0.01, "{modulus}");
    assert!((angle - 139.0).abs() < 2.0, "{angle}");
}

/// A step too long for the motion fails every solver alike. At k_α 1.14e-3,
/// k_φ 8.05e-3 and 60° with 10 midpoint strips and 100 steps per cycle
/// (with 10 Gauss points 100 steps converge), shooting
/// does not converge and plain marching's steps from rest diverge, which
/// was reported as "the motion runs away"; at 200 steps plain marching from
/// rest settles on a periodic motion. The search is repeated at the finer
/// steps (`simulate::simulate_model_from`) and returns that orbit, stable,
/// with the marched cycle's L̄ and P̄.
#[test]
fn a_runaway_verdict_is_rechecked_with_finer_steps() {
    let mut p = hawkmoth();
    p.hinge.k_alpha_nm_per_rad = 1.135e-3;
    p.thorax.k_phi_nm_per_rad = 8.05e-3;
    p.drive.amplitude_deg = 60.0;
    p.numerics.span_rule = flapopt::params::SpanRule::Midpoint;
    p.numerics.strips = 10;
    p.numerics.steps_per_cycle = 100;
    let r = run(&p);
    assert_eq!(r.stats.steps_per_cycle, 200);
    assert_eq!(r.status.refined_from, Some(100));
    assert!(
        r.status.converged && r.stability.stable,
        "{:?}",
        r.stability
    );
    // At 100 steps a step of the second cycle from rest diverges (measured).
    let coarse = march_from_rest(&p, 100, 40);
    eprintln!("100 steps: {:?}", coarse.as_ref().err());
    assert!(coarse.is_err(), "plain marching at 100 steps did not fail");
    // 60 cycles at 200 steps: the in-plane ringing, which plain marching
    // does not damp, leaves ΔL̄ 1.3e-6 and ΔP̄ 1.9e-8 (measured); 10× that.
    let s = march_from_rest(&p, 200, 60).unwrap_or_else(|(k, e)| panic!("cycle {k}: {e:?}"));
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let (dl, dp) = (
        rel(mean(&s.lift_n), r.mean_lift_n),
        rel(mean(&s.power_w), r.mean_power_w),
    );
    eprintln!("marched at 200 steps vs the result: ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}");
    assert!(dl < 1.3e-5 && dp < 1.9e-7, "ΔL̄ {dl:.2e}, ΔP̄ {dp:.2e}");
}
