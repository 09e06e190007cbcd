//! Physical sign checks of each quasi-steady term on a single strip
//! (docs/model.md §4), with the thin-airfoil magnitudes they must equal.

use flapopt::physics::aero::{term, Aero, StripMotion};
use std::f64::consts::PI;

fn aero() -> Aero {
    Aero::new(1.225, 0.02, 3.0)
}

/// The translational force opposes the normal velocity, and at α_e = 90°
/// equals ½ρV²C_rot·c (pure plunge).
#[test]
fn translational_force_opposes_normal_velocity() {
    let a = aero();
    for v in [-3.0, 2.0] {
        let f = a.forces(&StripMotion {
            v,
            u: -5.0,
            ..Default::default()
        })[term::TRANSLATIONAL];
        assert!(f.force * v < 0.0);
    }
    let f = a.forces(&StripMotion {
        v: 2.0,
        ..Default::default()
    })[term::TRANSLATIONAL];
    assert!((f.force + 0.5 * 1.225 * 4.0 * a.cn_factor * 0.02).abs() < 1e-15);
    assert!((f.xi - 0.01).abs() < 1e-15); // centre at c/2 for α_e = π/2
}

/// Kramer effect: translating LE-first (U < 0) while pitching so that the
/// TE normal velocity has the sign of V adds to the translational force.
#[test]
fn pitching_up_adds_to_normal_force() {
    let a = aero();
    let base = StripMotion {
        v: 1.0,
        u: -5.0,
        ..Default::default()
    };
    let total = |m: &StripMotion| {
        let f = a.forces(m);
        f[term::TRANSLATIONAL].force
            + f[term::COUPLING_CIRC].force
            + f[term::COUPLING_NONCIRC].force
    };
    let pitching = StripMotion {
        omega: 40.0,
        ..base
    };
    assert!(total(&base) < 0.0);
    assert!(total(&pitching) < total(&base));
    // Its size is the thin-airfoil value π ρ c² U Ω in all.
    let f = a.forces(&pitching);
    let coupling = f[term::COUPLING_CIRC].force + f[term::COUPLING_NONCIRC].force;
    assert!((coupling - PI * 1.225 * 4e-4 * -5.0 * 40.0).abs() < 1e-12);
}

/// Rotational damping opposes Ω; added mass opposes the normal acceleration.
#[test]
fn rotational_and_added_mass_signs() {
    let a = aero();
    for s in [-1.0, 1.0] {
        let f = a.forces(&StripMotion {
            omega: 30.0 * s,
            a: 50.0 * s,
            omega_dot: 900.0 * s,
            ..Default::default()
        });
        assert!(f[term::ROTATIONAL].force * s < 0.0);
        assert!(f[term::ADDED_MASS_TRANS].force * s < 0.0);
        assert!(f[term::ADDED_MASS_ROT].force * s < 0.0);
    }
    // Added mass of a plate: −(π/4)ρc²·(normal acceleration at mid-chord),
    // split into the A and Ω̇ parts (Theodorsen's non-circulatory lift).
    let m = StripMotion {
        a: 10.0,
        omega_dot: 300.0,
        ..Default::default()
    };
    let f = a.forces(&m);
    let total = f[term::ADDED_MASS_TRANS].force + f[term::ADDED_MASS_ROT].force;
    assert!((total + 0.25 * PI * 1.225 * 4e-4 * (10.0 + 0.01 * 300.0)).abs() < 1e-15);
}

#[test]
fn no_motion_no_force() {
    let f = aero().forces(&StripMotion::default());
    assert!(f.iter().all(|t| t.force == 0.0 && t.xi.is_finite()));
}
