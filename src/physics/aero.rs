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
        // α_e = atan2(|V|, |U|), via the one-argument arctangent of a ratio ≤ 1.
        let (va, ua) = (m.v.abs(), m.u.abs());
        let alpha_e = if va <= ua {
            if ua > 0.0 {
                (va / ua).atan()
            } else {
                0.0
            }
        } else {
            0.5 * PI - (ua / va).atan()
        };
        let c_rot = self.cn_factor; // C_N(π/2)
        let uo = m.u * m.omega;
        // sin α_e = |V| / √(U² + V²) (saves evaluating the sine).
        let q = m.u * m.u + m.v * m.v;
        let sin_ae = if q > 0.0 { m.v.abs() / q.sqrt() } else { 0.0 };
        [
            Term {
                force: -sgn(m.v) * 0.5 * rho * q * (self.cn_factor * sin_ae) * c,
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
