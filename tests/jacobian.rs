//! The exact step Jacobians (docs/numerics.md): `Model::tangent` (dual
//! numbers through the residual, the aerodynamics strip by strip) against central differences of the
//! residual and against the independent `Model::acceleration_jacobian`, and
//! the hand-written strain-energy gradient against the dual-number one, at
//! random states (MODEL.md §3, §5).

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

#[test]
fn tangent_matches_central_differences_of_the_residual() {
    let m = Model::new(&hawkmoth()).unwrap();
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
