//! The plate's inertia and elasticity against finite differences of the
//! energies, and against the thin-plate results quoted in docs/model.md §3.

use flapopt::physics::model::{Driver, Model};
use flapopt::physics::{dof, DofVec, NDOF};
use flapopt::test_models::hawkmoth;

fn vacuum_model() -> Model {
    let mut p = hawkmoth();
    p.air.density_kg_m3 = 0.0;
    p.wing.root_offset_m = 0.005;
    Model::new(&p).unwrap()
}

fn state() -> (DofVec, DofVec, DofVec) {
    (
        DofVec::from_column_slice(&[0.6, -0.5, 0.15, 0.3, -2e-4, 0.08, -0.12]),
        DofVec::from_column_slice(&[120.0, -90.0, 35.0, 60.0, 0.05, -20.0, 45.0]),
        DofVec::from_column_slice(&[-8e3, 5e3, 3e3, -7e3, 4.0, 6e3, -9e3]),
    )
}

fn kinetic(m: &Model, w: &DofVec, wd: &DofVec) -> f64 {
    m.energy(&Driver::default(), w, wd).0
}

/// M(w) is the Hessian of T = ½ ∬ρh|ṙ|² in ẇ (T is quadratic in ẇ, so
/// central differences are exact up to rounding).
#[test]
fn mass_matrix_is_hessian_of_kinetic_energy() {
    let m = vacuum_model();
    let (w, wd, _) = state();
    let mm = m.mass_matrix(&w);
    let h = 1.0;
    for i in 0..NDOF {
        for j in 0..NDOF {
            let t = |si: f64, sj: f64| {
                let mut v = wd;
                v[i] += si * h;
                v[j] += sj * h;
                kinetic(&m, &w, &v)
            };
            let fd = (t(1.0, 1.0) - t(1.0, -1.0) - t(-1.0, 1.0) + t(-1.0, -1.0)) / (4.0 * h * h);
            let scale = (mm[(i, i)] * mm[(j, j)]).sqrt();
            assert!(
                (fd - mm[(i, j)]).abs() < 1e-7 * scale,
                "M[{i},{j}] {} vs {fd}",
                mm[(i, j)]
            );
        }
    }
    assert!((mm - mm.transpose()).amax() < 1e-12 * mm.amax());
}

/// The inertial force equals Lagrange's d/dt(∂T/∂ẇ) − ∂T/∂w, differentiated
/// numerically from T alone (checks the mass matrix and the velocity term).
#[test]
fn inertial_force_is_lagrange_of_kinetic_energy() {
    let m = vacuum_model();
    let (w, wd, wdd) = state();
    // Vacuum, no springs acting: inertial = residual − elastic.
    let f = m.forces(&Driver::default(), &w, &wd, &wdd);
    let p = |w: &DofVec, wd: &DofVec| m.mass_matrix(w) * wd; // ∂T/∂ẇ
    let dt = 1e-6;
    let fwd = p(&(w + wd * dt + wdd * (0.5 * dt * dt)), &(wd + wdd * dt));
    let bwd = p(&(w - wd * dt + wdd * (0.5 * dt * dt)), &(wd - wdd * dt));
    let dpdt = (fwd - bwd) / (2.0 * dt);
    let h = 1e-6;
    let dtdw = DofVec::from_fn(|i, _| {
        let mut a = w;
        let mut b = w;
        a[i] += h;
        b[i] -= h;
        (kinetic(&m, &a, &wd) - kinetic(&m, &b, &wd)) / (2.0 * h)
    });
    let lagrange = dpdt - dtdw;
    for i in 0..NDOF {
        let scale = f.inertial.amax();
        assert!(
            (f.inertial[i] - lagrange[i]).abs() < 1e-6 * scale,
            "row {i}: {} vs {}",
            f.inertial[i],
            lagrange[i]
        );
    }
}

/// ∂U/∂w from the dual-number gradient equals central differences of U.
#[test]
fn strain_energy_gradient_matches_finite_differences() {
    let m = vacuum_model();
    let (w, _, _) = state();
    let g = m.plate.gradient(&m.gauss, &w);
    for i in dof::ETA1..NDOF {
        let h = if i == dof::U { 1e-9 } else { 1e-6 };
        let mut a = w;
        let mut b = w;
        a[i] += h;
        b[i] -= h;
        let fd = (m.plate.energy_at(&m.gauss, &a) - m.plate.energy_at(&m.gauss, &b)) / (2.0 * h);
        assert!(
            (fd - g[i]).abs() < 1e-6 * g[i].abs().max(1e-3 * g.amax()),
            "dU/dw[{i}] {} vs {fd}",
            g[i]
        );
    }
    assert_eq!((g[dof::PHI_W], g[dof::ALPHA]), (0.0, 0.0));
}

/// Uniform twist rate θ' (η = θ'x0: η1 = θ'R/2, η2 = θ'R) stores
/// U = ½ (G h³ c / 3) θ'² R, the torsional rigidity of a thin strip.
#[test]
fn pure_twist_has_thin_strip_torsional_rigidity() {
    let m = vacuum_model();
    let pl = m.plate;
    let theta = 1e-3;
    let mut w = DofVec::zeros();
    w[dof::ETA1] = theta * pl.span / 2.0;
    w[dof::ETA2] = theta * pl.span;
    let g = pl.youngs / (2.0 * (1.0 + pl.poisson));
    let expected = 0.5 * g * pl.thickness.powi(3) * pl.chord / 3.0 * theta * theta * pl.span;
    let u = pl.energy_at(&m.gauss, &w);
    assert!((u / expected - 1.0).abs() < 1e-4, "{u} vs {expected}");
}

/// Small bending stores U = ½ D c ∫ (w_xx)² dx0 with D = E h³ / 12(1 − ν²),
/// w = x0 ζ(x0) (membrane energy is of fourth order and negligible here).
#[test]
fn pure_bending_has_plate_rigidity() {
    let m = vacuum_model();
    let pl = m.plate;
    let (z1, z2) = (2e-5, 5e-5);
    let mut w = DofVec::zeros();
    w[dof::ZETA1] = z1;
    w[dof::ZETA2] = z2;
    let r = pl.span;
    // ζ = b1 x + b2 x², w_xx = 2ζ' + xζ'' = 2b1 + 6 b2 x.
    let b1 = (4.0 * z1 - z2) / r;
    let b2 = 2.0 * (z2 - 2.0 * z1) / (r * r);
    let int = 4.0 * b1 * b1 * r + 12.0 * b1 * b2 * r * r + 12.0 * b2 * b2 * r.powi(3);
    let d = pl.youngs * pl.thickness.powi(3) / (12.0 * (1.0 - pl.poisson.powi(2)));
    let expected = 0.5 * d * pl.chord * int;
    let u = pl.energy_at(&m.gauss, &w);
    assert!((u / expected - 1.0).abs() < 1e-3, "{u} vs {expected}");
}

/// von Kármán stiffening: bending with u = 0 stretches the mid-plane
/// (ε_x ≈ ½ x0² ζ'² > 0); the in-plane coordinate u relaxes it by moving
/// the tip rootward (u < 0), lowering U. Found by Newton on ∂U/∂u = 0.
#[test]
fn in_plane_mode_relaxes_bending_stretch() {
    let m = vacuum_model();
    let pl = m.plate;
    let mut w = DofVec::zeros();
    w[dof::ZETA1] = 0.05;
    w[dof::ZETA2] = 0.15;
    let u0 = pl.energy_at(&m.gauss, &w);
    for _ in 0..20 {
        let g = pl.gradient(&m.gauss, &w)[dof::U];
        let k = pl.hessian(&m.gauss, &w)[(dof::U, dof::U)];
        w[dof::U] -= g / k;
    }
    assert!(pl.gradient(&m.gauss, &w)[dof::U].abs() < 1e-9 * u0 / pl.span);
    assert!(w[dof::U] < 0.0, "u* = {}", w[dof::U]);
    let relaxed = pl.energy_at(&m.gauss, &w);
    assert!(relaxed < u0, "{relaxed} vs {u0}");
}

/// The fast residual (projected kinematics, one force and moment per strip)
/// agrees with the term-by-term reference built from the full Jacobian
/// columns, in air and in vacuum, at a generic state and at rest.
#[test]
fn fast_forces_match_reference() {
    let (w, wd, wdd) = state();
    let mut p = hawkmoth();
    p.wing.root_offset_m = 0.005;
    let air = Model::new(&p).unwrap();
    let d = Driver {
        phi: 0.3,
        phid: 50.0,
        phidd: -1e3,
    };
    for m in [&air, &vacuum_model()] {
        for (w, wd, wdd) in [
            (w, wd, wdd),
            (w, DofVec::zeros(), wdd),
            (w * 0.0, wd, wdd * 0.0),
        ] {
            let f = m.forces(&d, &w, &wd, &wdd);
            let r = m.forces_reference(&d, &w, &wd, &wdd);
            let close = |a: &DofVec, b: &DofVec| (a - b).amax() <= 1e-12 * b.amax() + 1e-300;
            assert!(
                close(&f.inertial, &r.inertial),
                "{} vs {}",
                f.inertial,
                r.inertial
            );
            assert!(close(&f.aero, &r.aero), "{} vs {}", f.aero, r.aero);
            assert!(close(&f.residual, &r.residual));
            for (a, b) in f.lift.iter().zip(&r.lift) {
                assert!((a - b).abs() <= 1e-12 * b.abs() + 1e-300, "{a} vs {b}");
            }
        }
    }
}
