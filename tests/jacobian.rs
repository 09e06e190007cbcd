//! The exact step Jacobians (docs/numerics.md): `Model::tangent` (dual
//! numbers through the residual, the aerodynamics strip by strip) against central differences of the
//! residual and against the independent `Model::acceleration_jacobian`, and
//! the hand-written strain-energy gradient against the dual-number one, at
//! random states (docs/model.md §3, §5); and the half-period mirror symmetry the
//! monodromy cycles use (`Dynamics::half_period_reflection`).

use flapopt::integrate::dynamics::Dynamics;
use flapopt::params::{ThoraxModel, Waveform};
use flapopt::physics::geometry::gauss;
use flapopt::physics::model::Model;
use flapopt::physics::{DofMat, DofVec, NDOF};
use flapopt::test_models::hawkmoth;

/// A small deterministic generator (64-bit LCG) of values in [−1, 1].
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// A state with the benchmark's magnitudes: angles ~1 rad (elastic
    /// ones ~0.1), u ~1e-5 m, rates ~(2πf)·those, accelerations ~(2πf)²·those.
    fn state(&mut self) -> (DofVec, DofVec, DofVec) {
        let mag = [1.0, 0.8, 0.1, 0.15, 1e-5, 0.05, 0.08];
        let f = 2.0 * std::f64::consts::PI * 25.0;
        let mut v = |k: f64| DofVec::from_fn(|i, _| mag[i] * k * self.next());
        (v(1.0), v(f), v(f * f))
    }
}

/// Without and with structural damping (docs/model.md §5.1, ζ_s = 5 %: its
/// C ẇ enters ∂f/∂ẇ).
#[test]
fn tangent_matches_central_differences_of_the_residual() {
    for zeta in [0.0, 0.05] {
        let mut p = hawkmoth();
        p.wing.structural_damping_ratio = zeta;
        tangent_matches_differences(&Model::new(&p).unwrap());
    }
}

fn tangent_matches_differences(m: &Model) {
    let d = m.driver(0.013);
    let mut g = Lcg(7);
    for _ in 0..5 {
        let (w, wd, wdd) = g.state();
        // The 21-direction pass against differences; the fast form (∂f/∂ẅ
        // from `acceleration_jacobian`) against it below.
        let t = m.tangent_reference(&w, &wd, &wdd);
        let f = |x: [&DofVec; 3]| m.forces(&d, x[0], x[1], x[2]).residual;
        for (k, exact) in [t.f_w, t.f_wd, t.f_wdd].iter().enumerate() {
            let base = [w, wd, wdd][k];
            let mut fd = DofMat::zeros();
            for j in 0..NDOF {
                let h = 1e-4 * base[j].abs().max(1e-9);
                let (mut a, mut b) = (base, base);
                a[j] += h;
                b[j] -= h;
                let mut xa = [&w, &wd, &wdd];
                let mut xb = [&w, &wd, &wdd];
                xa[k] = &a;
                xb[k] = &b;
                fd.set_column(j, &((f(xa) - f(xb)) / (2.0 * h)));
            }
            // Column-wise, each column against its own scale. The
            // differences are only first-order accurate where a strip's
            // load is C¹ but not C² (V|V| at V = 0, |Ω|Ω at Ω = 0), hence
            // 1e-4 rather than the ~1e-9 of smooth terms.
            for j in 0..NDOF {
                let scale = exact.column(j).amax().max(1e-300);
                let err = (exact.column(j) - fd.column(j)).amax();
                assert!(
                    err <= 1e-4 * scale,
                    "∂f/∂x{k} column {j}: {err:e} of {scale:e}"
                );
            }
        }
        let aj = m.acceleration_jacobian(&w, &wd);
        assert!((aj - t.f_wdd).amax() <= 1e-12 * aj.amax());
        let (c_q, c_v) = (3e-9, 4e-5);
        let s_fast = m.step_matrix((&w, &wd, &wdd), (c_q, c_v));
        let s_ref = t.f_wdd + t.f_wd * c_v + t.f_w * c_q;
        assert!((s_fast - s_ref).amax() <= 1e-12 * s_ref.amax());
        // The fast form (aerodynamics through the strips' nine local
        // variables and the chain rule) column by column against the
        // reference, the common stiffness ∂²V/∂w² taken out of ∂f/∂w (its
        // entries are ~10⁹ times the aerodynamic ones).
        let fast = m.tangent(&w, &wd, &wdd);
        let k = m.stiffness(&w);
        for (a, b) in [
            (fast.f_w - k, t.f_w - k),
            (fast.f_wd, t.f_wd),
            (fast.f_wdd, t.f_wdd),
        ] {
            for j in 0..NDOF {
                let scale = b.column(j).amax();
                let err = (a.column(j) - b.column(j)).amax();
                assert!(err <= 1e-12 * scale, "column {j}: {err:e} of {scale:e}");
            }
        }
    }
}

#[test]
fn hand_strain_gradient_matches_dual_gradient_at_random_states() {
    let p = hawkmoth();
    let m = Model::new(&p).unwrap();
    let st = gauss(p.wing.span_m, 8);
    let mut g = Lcg(11);
    for _ in 0..50 {
        let (mut w, _, _) = g.state();
        // Up to large angles, where the library sine is used.
        let k = 1.0 + 4.0 * g.next().abs();
        w *= k;
        let (a, b) = (m.plate.gradient(&st, &w), m.plate.gradient_dual(&st, &w));
        assert!((a - b).amax() <= 1e-12 * b.amax(), "{a} vs {b}");
    }
}

/// f(Rw, Rẇ, Rẅ; t + T/2) = R f(w, ẇ, ẅ; t) and ∂f there = R ∂f R, with R
/// the wing's mirror signs (φ_w, α, η, ζ reversed, u kept; docs/model.md §§1–4),
/// at random states and times, for both thorax models and waveforms: the
/// symmetry holds to rounding, not approximately (it is what lets a cycle's
/// second half reuse its first half's partial derivatives).
#[test]
fn the_equations_are_mirror_symmetric_over_half_a_period() {
    let mut g = Lcg(11);
    for (thorax, waveform) in [
        (ThoraxModel::Compliant, Waveform::Harmonic),
        (ThoraxModel::Rigid, Waveform::Harmonic),
        (ThoraxModel::Compliant, Waveform::SmoothedTriangle),
    ] {
        let mut p = hawkmoth();
        p.thorax.model = thorax;
        p.drive.waveform = waveform;
        let m = Model::new(&p).unwrap();
        let r = m.half_period_reflection().expect("the wing is symmetric");
        let rr = r * r.transpose();
        let half = 0.5 * m.drive.period();
        let (mut worst_f, mut worst_t) = (0.0f64, 0.0f64);
        for _ in 0..5 {
            let (mut w, mut wd, mut wdd) = g.state();
            let t = 0.5 * (g.next() + 1.0) * half;
            let (d, d2) = (m.driver(t), m.driver(t + half));
            m.prescribe(&d, &mut w, &mut wd, &mut wdd);
            let (rw, rwd, rwdd) = (
                r.component_mul(&w),
                r.component_mul(&wd),
                r.component_mul(&wdd),
            );
            // The prescribed φ_w of the rigid thorax reflects with the driver.
            assert!(
                (d2.phi + d.phi).abs() <= 1e-12 * d.phi.abs().max(1e-3),
                "{thorax:?}"
            );
            let f = m.forces(&d, &w, &wd, &wdd).residual;
            let f2 = m.forces(&d2, &rw, &rwd, &rwdd).residual;
            let err = (f2 - r.component_mul(&f)).amax();
            // Measured ≤ 8.0e-19 relative (rounding in the aerodynamic sums).
            assert!(
                err <= 8e-18 * f.amax(),
                "{thorax:?} {waveform:?}: {err:e} of {:e}",
                f.amax()
            );
            worst_f = worst_f.max(err / f.amax());
            let (a, b) = (m.tangent(&w, &wd, &wdd), m.tangent(&rw, &rwd, &rwdd));
            for (x, y) in [(a.f_w, b.f_w), (a.f_wd, b.f_wd), (a.f_wdd, b.f_wdd)] {
                let err = (y - x.component_mul(&rr)).amax();
                // Measured 0: the tangent is mirrored exactly.
                assert!(
                    err <= 1e-18 * x.amax(),
                    "{thorax:?}: {err:e} of {:e}",
                    x.amax()
                );
                worst_t = worst_t.max(err / x.amax());
            }
        }
        eprintln!("{thorax:?} {waveform:?}: f {worst_f:.1e}, ∂f {worst_t:.1e} (relative)");
    }
}
