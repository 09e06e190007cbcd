//! Quasi-steady blade-element aerodynamics (docs/model.md §4).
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

use super::jet::Real;

/// Strip aerodynamic constants.
#[derive(Clone, Copy, Debug)]
pub struct Aero {
    /// Fluid density ρ_f.
    pub rho: f64,
    pub chord: f64,
    /// C_N slope factor 2π AR / (2 + √(AR² + 4)), so C_N = factor · sin α_e.
    pub cn_factor: f64,
    /// The table's constant factors, for [`Aero::strip_load`]: ½ρ C_N' c,
    /// ½ρ C_rot c³/3, (3π/4)ρc², (π/4)ρc², (π/8)ρc³.
    k: [f64; 5],
}

/// The resultant of a strip's six terms: normal force per unit span
/// F = Σ F_t, its moment about the LE Σ F_t ξ_t, and the lift parts
/// (translational, rotational, coupling, added mass) per unit e_n·e_Y.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StripLoad<S = f64> {
    pub force: S,
    pub moment: S,
    pub parts: [S; 4],
}

/// Normal-velocity kinematics of a strip.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StripMotion<S = f64> {
    pub v: S,
    pub u: S,
    pub omega: S,
    pub a: S,
    pub omega_dot: S,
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

/// α_e = atan2(|V|, |U|) ∈ [0, π/2], via the one-argument arctangent of a
/// ratio ≤ 1.
#[inline(always)]
fn effective_angle<S: Real>(m: &StripMotion<S>) -> S {
    let (va, ua) = (m.v.abs(), m.u.abs());
    if va <= ua {
        if ua.re() > 0.0 {
            (va / ua).atan()
        } else {
            S::from(0.0)
        }
    } else {
        -(ua / va).atan() + 0.5 * PI
    }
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
        let cn_factor = 2.0 * PI * ar / (2.0 + (ar * ar + 4.0).sqrt());
        let c = chord;
        Aero {
            rho,
            chord,
            cn_factor,
            k: [
                0.5 * rho * cn_factor * c,
                0.5 * rho * cn_factor * c.powi(3) / 3.0,
                0.75 * PI * rho * c * c,
                0.25 * PI * rho * c * c,
                0.125 * PI * rho * c.powi(3),
            ],
        }
    }

    /// The six terms of [`Aero::forces`] summed into one [`StripLoad`]
    /// (what the residual needs), with the constant factors precomputed and
    /// the translational force written as −½ρ C_N' c V √(U² + V²)
    /// (= −sgn V ½ρ (U² + V²) C_N' sin α_e c).
    #[inline(always)]
    pub fn strip_load<S: Real>(&self, m: &StripMotion<S>) -> StripLoad<S> {
        let c = self.chord;
        let [k_tr, k_rot, k_cc, k_cn, k_ar] = self.k;
        let alpha_e = effective_angle(m);
        let trans = m.v * (m.u * m.u + m.v * m.v).sqrt() * (-k_tr);
        let rot = m.omega * m.omega.abs() * (-k_rot);
        let uo = m.u * m.omega;
        let (circ, noncirc) = (uo * k_cc, uo * k_cn);
        let (am_t, am_r) = (m.a * (-k_cn), m.omega_dot * (-k_ar));
        StripLoad {
            force: trans + rot + circ + noncirc + am_t + am_r,
            moment: (trans * alpha_e * (1.0 / PI)
                + (rot + noncirc) * 0.75
                + circ * 0.25
                + am_t * 0.5
                + am_r * (9.0 / 16.0))
                * c,
            parts: [trans, rot, circ + noncirc, am_t + am_r],
        }
    }

    /// C_N(α_e).
    pub fn normal_coefficient(&self, alpha_e: f64) -> f64 {
        self.cn_factor * alpha_e.sin()
    }

    /// The six terms of the table, in the order of [`term`].
    pub fn forces(&self, m: &StripMotion) -> [Term; 6] {
        let (rho, c) = (self.rho, self.chord);
        let alpha_e = effective_angle(m);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The summed load equals the six terms of the table.
    #[test]
    fn strip_load_sums_the_table() {
        let a = Aero::new(1.225, 0.02, 3.0);
        for (v, u, omega) in [
            (3.0, -7.0, 40.0),
            (-5.0, 2.0, -90.0),
            (8.0, 0.5, 0.0),
            (0.0, 0.0, 12.0),
            (-0.3, -0.0, 5.0),
        ] {
            let m = StripMotion {
                v,
                u,
                omega,
                a: -4e3,
                omega_dot: 7e4,
            };
            let t = a.forces(&m);
            let l = a.strip_load(&m);
            let force: f64 = t.iter().map(|t| t.force).sum();
            let moment: f64 = t.iter().map(|t| t.force * t.xi).sum();
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-13 * (y.abs() + 1e-6);
            assert!(close(l.force, force), "{} vs {force}", l.force);
            assert!(close(l.moment, moment), "{} vs {moment}", l.moment);
            let parts = [
                t[term::TRANSLATIONAL].force,
                t[term::ROTATIONAL].force,
                t[term::COUPLING_CIRC].force + t[term::COUPLING_NONCIRC].force,
                t[term::ADDED_MASS_TRANS].force + t[term::ADDED_MASS_ROT].force,
            ];
            for (x, y) in l.parts.iter().zip(parts) {
                assert!(close(*x, y), "{x} vs {y}");
            }
        }
    }
}
