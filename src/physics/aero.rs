//! Quasi-steady blade-element aerodynamics (MODEL.md §4).
//!
//! For a chordwise strip with normal e_n and chord unit vector e_c (LE → TE):
//! V = e_n·v_LE, U = e_c·v_LE, Ω = e_n·ė_c (normal velocity V + Ωξ at a
//! distance ξ behind the LE), A = e_n·a_LE, Ω̇_n = e_n·ë_c.
//! α_e = atan2(|V|, |U|), C_N(α_e) = 2π AR sin α_e / (2 + √(AR² + 4)).
//! Six normal forces per unit span, positive along +e_n, each at its centre
//! of pressure ξ (fraction of c behind the LE):
//!
//! | term | force | ξ/c |
//! |---|---|---|
//! | translational | −sgn(V) ½ρ(U²+V²) C_N(α_e) c | α_e/π |
//! | rotational | −sgn(Ω) ½ρ C_rot Ω² c³/3 | 3/4 |
//! | coupling, circulatory | (3π/4) ρ c² U Ω | 1/4 |
//! | coupling, non-circulatory | (π/4) ρ c² U Ω | 3/4 |
//! | added mass, translational | −(π/4) ρ c² A | 1/2 |
//! | added mass, rotational | −(π/8) ρ c³ Ω̇_n | 9/16 |

use std::f64::consts::PI;

/// Strip aerodynamic constants.
#[derive(Clone, Copy, Debug)]
pub struct Aero {
    /// Fluid density ρ_f.
    pub rho: f64,
    pub chord: f64,
    /// C_N slope factor 2π AR / (2 + √(AR² + 4)), so C_N = factor · sin α_e.
    pub cn_factor: f64,
}

/// Normal-velocity kinematics of a strip.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StripMotion {
    pub v: f64,
    pub u: f64,
    pub omega: f64,
    pub a: f64,
    pub omega_dot: f64,
}

/// Index of each term in [`Aero::forces`].
pub mod term {
    pub const TRANSLATIONAL: usize = 0;
    pub const ROTATIONAL: usize = 1;
    pub const COUPLING_CIRC: usize = 2;
    pub const COUPLING_NONCIRC: usize = 3;
    pub const ADDED_MASS_TRANS: usize = 4;
    pub const ADDED_MASS_ROT: usize = 5;
}

/// One force term: force per unit span along +e_n and its centre ξ (m behind LE).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Term {
    pub force: f64,
    pub xi: f64,
}

fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Aero {
    pub fn new(rho: f64, chord: f64, aspect_ratio: f64) -> Aero {
        let ar = aspect_ratio;
        Aero {
            rho,
            chord,
            cn_factor: 2.0 * PI * ar / (2.0 + (ar * ar + 4.0).sqrt()),
        }
    }

    /// C_N(α_e).
    pub fn normal_coefficient(&self, alpha_e: f64) -> f64 {
        self.cn_factor * alpha_e.sin()
    }

    /// The six terms of the table, in the order of [`term`].
    pub fn forces(&self, m: &StripMotion) -> [Term; 6] {
        let (rho, c) = (self.rho, self.chord);
        let alpha_e = m.v.abs().atan2(m.u.abs());
        let c_rot = self.cn_factor; // C_N(π/2)
        let uo = m.u * m.omega;
        [
            Term {
                force: -sgn(m.v) * 0.5 * rho * (m.u * m.u + m.v * m.v) * self.normal_coefficient(alpha_e) * c,
                xi: alpha_e / PI * c,
            },
            Term {
                force: -sgn(m.omega) * 0.5 * rho * c_rot * m.omega * m.omega * c.powi(3) / 3.0,
                xi: 0.75 * c,
            },
            Term {
                force: 0.75 * PI * rho * c * c * uo,
                xi: 0.25 * c,
            },
            Term {
                force: 0.25 * PI * rho * c * c * uo,
                xi: 0.75 * c,
            },
            Term {
                force: -0.25 * PI * rho * c * c * m.a,
                xi: 0.5 * c,
            },
            Term {
                force: -0.125 * PI * rho * c.powi(3) * m.omega_dot,
                xi: 9.0 / 16.0 * c,
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aero() -> Aero {
        Aero::new(1.225, 0.02, 3.0)
    }

    /// The translational force opposes the normal velocity, and at α_e = 90°
    /// equals ½ρV²C_rot·c (pure plunge).
    #[test]
    fn translational_force_opposes_normal_velocity() {
        let a = aero();
        for v in [-3.0, 2.0] {
            let f = a.forces(&StripMotion { v, u: -5.0, ..Default::default() })[term::TRANSLATIONAL];
            assert!(f.force * v < 0.0);
        }
        let f = a.forces(&StripMotion { v: 2.0, ..Default::default() })[term::TRANSLATIONAL];
        assert!((f.force + 0.5 * 1.225 * 4.0 * a.cn_factor * 0.02).abs() < 1e-15);
        assert!((f.xi - 0.01).abs() < 1e-15); // centre at c/2 for α_e = π/2
    }

    /// Kramer effect: translating LE-first (U < 0) while pitching so that the
    /// TE normal velocity has the sign of V adds to the translational force.
    #[test]
    fn pitching_up_adds_to_normal_force() {
        let a = aero();
        let base = StripMotion { v: 1.0, u: -5.0, ..Default::default() };
        let total = |m: &StripMotion| {
            let f = a.forces(m);
            f[term::TRANSLATIONAL].force + f[term::COUPLING_CIRC].force + f[term::COUPLING_NONCIRC].force
        };
        let pitching = StripMotion { omega: 40.0, ..base };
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
            let f = a.forces(&StripMotion { omega: 30.0 * s, a: 50.0 * s, omega_dot: 900.0 * s, ..Default::default() });
            assert!(f[term::ROTATIONAL].force * s < 0.0);
            assert!(f[term::ADDED_MASS_TRANS].force * s < 0.0);
            assert!(f[term::ADDED_MASS_ROT].force * s < 0.0);
        }
        // Added mass of a plate: −(π/4)ρc²·(normal acceleration at mid-chord),
        // split into the A and Ω̇ parts (Theodorsen's non-circulatory lift).
        let m = StripMotion { a: 10.0, omega_dot: 300.0, ..Default::default() };
        let f = a.forces(&m);
        let total = f[term::ADDED_MASS_TRANS].force + f[term::ADDED_MASS_ROT].force;
        assert!((total + 0.25 * PI * 1.225 * 4e-4 * (10.0 + 0.01 * 300.0)).abs() < 1e-15);
    }

    #[test]
    fn no_motion_no_force() {
        let f = aero().forces(&StripMotion::default());
        assert!(f.iter().all(|t| t.force == 0.0 && t.xi.is_finite()));
    }
}
