//! The plate (docs/model.md §3): von Kármán strain energy and the inertia of the
//! distributed mass ρ_w h.
//!
//! With d = B T [(1 + u/R) x0, y0, 0]ᵀ − [x0, y0, 0]ᵀ every derivative of d is
//! affine in y0 at fixed x0, so the in-plane strains are polynomials of
//! degree ≤ 2 in y0 and the chordwise integral is exact with 3 Gauss points;
//! the spanwise integral uses Gauss–Legendre stations ([`super::geometry::gauss`]).
//!
//! U = ½ ∬ [h ε0ᵀ C ε0 + (h³/12) κᵀ C κ] dA,
//! ε0 = [u_x + ½w_x², v_y + ½w_y², u_y + v_x + w_x w_y], κ = [w_xx, w_yy, 2w_xy].
//!
//! The energy is written once, generic over dual numbers: the gradient ∂U/∂w
//! (residual) and Hessian (Newton iteration matrix) come from the same code.

use nalgebra::SVector;
use num_dual::{gradient, hessian, DualNum};

use super::geometry::Station;
use super::jet::{Jet, Real};
use super::kinematics::Kin;
use super::{DofMat, DofVec, NDOF};

/// Elastic plate constants.
#[derive(Clone, Copy, Debug)]
pub struct Plate {
    pub span: f64,
    pub chord: f64,
    pub thickness: f64,
    pub youngs: f64,
    pub poisson: f64,
}

/// The elastic coordinates [η1, η2, u, ζ1, ζ2] = w[2..7].
pub const ELASTIC: usize = 5;
const FIRST_ELASTIC: usize = 2;

/// 3-point Gauss–Legendre on [−1, 1].
const GL3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

impl Plate {
    /// Strain energy U of the elastic coordinates e = [η1, η2, u, ζ1, ζ2].
    pub fn energy<D: DualNum<Primitive = f64>>(&self, stations: &[Station], e: &[D; ELASTIC]) -> D {
        let mut total = D::from(0.0);
        for st in stations {
            total += self.line_energy(st, e) * st.weight;
        }
        total
    }

    /// Chord-integrated strain energy per unit span at one station.
    fn line_energy<D: DualNum<Primitive = f64>>(&self, st: &Station, e: &[D; ELASTIC]) -> D {
        let sh = &st.shape;
        let x0 = st.x0;
        let comb = |i: usize, n: &[f64; 2]| e[i].clone() * n[0] + e[i + 1].clone() * n[1];
        let (eta, deta, ddeta) = (comb(0, &sh.n), comb(0, &sh.dn), comb(0, &sh.ddn));
        let (zeta, dzeta, ddzeta) = (comb(3, &sh.n), comb(3, &sh.dn), comb(3, &sh.ddn));
        let s = e[2].clone() / self.span + 1.0;
        let (se, ce) = eta.sin_cos();
        let (sz, cz) = zeta.sin_cos();
        let one = D::from(1.0);
        // Affine-in-y0 coefficients (constant part, y0 part) of the derivatives of d.
        let ux = (
            s.clone() * cz.clone() - s.clone() * sz.clone() * dzeta.clone() * x0 - one.clone(),
            -(cz.clone() * se.clone() * dzeta.clone() + sz.clone() * ce.clone() * deta.clone()),
        );
        let uy = -(sz.clone() * se.clone());
        let vx1 = -(se.clone() * deta.clone());
        let vy = ce.clone() - one;
        let wx = (
            s.clone() * sz.clone() + s.clone() * cz.clone() * dzeta.clone() * x0,
            -(sz.clone() * se.clone() * dzeta.clone()) + cz.clone() * ce.clone() * deta.clone(),
        );
        let wy = cz.clone() * se.clone();
        let wxx = (
            s.clone() * cz.clone() * dzeta.clone() * 2.0
                + s.clone()
                    * x0
                    * (cz.clone() * ddzeta.clone() - sz.clone() * dzeta.clone() * dzeta.clone()),
            -(cz.clone() * se.clone() * dzeta.clone() * dzeta.clone())
                - sz.clone() * ce.clone() * deta.clone() * dzeta.clone() * 2.0
                - sz.clone() * se.clone() * ddzeta
                - cz.clone() * se.clone() * deta.clone() * deta.clone()
                + cz * ce * ddeta,
        );
        let wxy = wx.1.clone();
        let (h, c, nu) = (self.thickness, self.chord, self.poisson);
        let q = self.youngs / (1.0 - nu * nu);
        let ey = vy + wy.clone() * wy.clone() * 0.5;
        let mut sum = D::from(0.0);
        for (t, wgt) in GL3 {
            let y0 = 0.5 * c * (t - 1.0); // [−c, 0]
            let wxv = wx.0.clone() + wx.1.clone() * y0;
            let ex = ux.0.clone() + ux.1.clone() * y0 + wxv.clone() * wxv.clone() * 0.5;
            let g = uy.clone() + vx1.clone() * y0 + wxv * wy.clone();
            let kx = wxx.0.clone() + wxx.1.clone() * y0;
            let kxy = wxy.clone() * 2.0;
            let membrane = ex.clone() * ex.clone()
                + ex * ey.clone() * (2.0 * nu)
                + ey.clone() * ey.clone()
                + g.clone() * g * (0.5 * (1.0 - nu));
            let bending = kx.clone() * kx + kxy.clone() * kxy * (0.5 * (1.0 - nu));
            sum += (membrane * h + bending * (h * h * h / 12.0)) * (0.5 * q * 0.5 * c * wgt);
        }
        sum
    }

    /// ∂U/∂w (zero in the φ_w and α rows), by reverse-mode differentiation of
    /// `line_energy` written out by hand (`line_gradient`);
    /// `tests` check it against [`Plate::gradient_dual`], the same energy
    /// differentiated by dual numbers.
    pub fn gradient(&self, stations: &[Station], w: &DofVec) -> DofVec {
        let e: [f64; ELASTIC] = std::array::from_fn(|i| w[FIRST_ELASTIC + i]);
        let mut out = DofVec::zeros();
        for st in stations {
            let g = self.line_gradient(st, &e);
            for i in 0..ELASTIC {
                out[FIRST_ELASTIC + i] += g[i] * st.weight;
            }
        }
        out
    }

    /// ∂U/∂w by forward-mode dual numbers on the generic [`Plate::energy`].
    pub fn gradient_dual(&self, stations: &[Station], w: &DofVec) -> DofVec {
        let e = SVector::<f64, ELASTIC>::from_fn(|i, _| w[FIRST_ELASTIC + i]);
        let (_, g) = gradient(
            |x: SVector<_, ELASTIC>| {
                let arr: [_; ELASTIC] = std::array::from_fn(|i| x[i]);
                self.energy(stations, &arr)
            },
            &e,
        );
        let mut out = DofVec::zeros();
        out.fixed_rows_mut::<ELASTIC>(FIRST_ELASTIC).copy_from(&g);
        out
    }

    /// Gradient of [`Plate::line_energy`] in e: the same forward sweep in f64,
    /// then the adjoints (x̄ = ∂L/∂x) of every intermediate in reverse order,
    /// down to the angles (η̄ = s̄_η cos η − c̄_η sin η, likewise ζ) and
    /// through the shape functions to e.
    fn line_gradient<S: Real>(&self, st: &Station, e: &[S; ELASTIC]) -> [S; ELASTIC] {
        let sh = &st.shape;
        let x0 = st.x0;
        let zero = S::from(0.0);
        let comb = |i: usize, n: &[f64; 2]| e[i] * n[0] + e[i + 1] * n[1];
        let (eta, deta, ddeta) = (comb(0, &sh.n), comb(0, &sh.dn), comb(0, &sh.ddn));
        let (zeta, dzeta, ddzeta) = (comb(3, &sh.n), comb(3, &sh.dn), comb(3, &sh.ddn));
        let s = e[2] / self.span + 1.0;
        let (se, ce) = eta.sin_cos();
        let (sz, cz) = zeta.sin_cos();
        // Forward sweep (as in line_energy).
        let ux0 = s * cz - s * sz * dzeta * x0 - 1.0;
        let ux1 = -(cz * se * dzeta + sz * ce * deta);
        let uy = -(sz * se);
        let vx1 = -(se * deta);
        let vy = ce - 1.0;
        let wx0 = s * sz + s * cz * dzeta * x0;
        let wx1 = -(sz * se * dzeta) + cz * ce * deta;
        let wy = cz * se;
        let wxx0 = s * cz * dzeta * 2.0 + s * (cz * ddzeta - sz * dzeta * dzeta) * x0;
        let wxx1 = -(cz * se * dzeta * dzeta)
            - sz * ce * deta * dzeta * 2.0
            - sz * se * ddzeta
            - cz * se * deta * deta
            + cz * ce * ddeta;
        let (h, c, nu) = (self.thickness, self.chord, self.poisson);
        let q = self.youngs / (1.0 - nu * nu);
        let ey = vy + wy * wy * 0.5;
        // Adjoints of the chordwise sum.
        let (mut b_ux0, mut b_ux1, mut b_uy, mut b_vx1) = (zero, zero, zero, zero);
        let (mut b_wx0, mut b_wx1, mut b_wy, mut b_ey) = (zero, zero, zero, zero);
        let (mut b_wxx0, mut b_wxx1) = (zero, zero);
        for (t, wgt) in GL3 {
            let y0 = 0.5 * c * (t - 1.0);
            let scale = 0.5 * q * 0.5 * c * wgt;
            let (hm, hb) = (h * scale, h * h * h / 12.0 * scale);
            let wxv = wx0 + wx1 * y0;
            let ex = ux0 + ux1 * y0 + wxv * wxv * 0.5;
            let g = uy + vx1 * y0 + wxv * wy;
            let kx = wxx0 + wxx1 * y0;
            let kxy = wx1 * 2.0;
            let b_ex = (ex * 2.0 + ey * (2.0 * nu)) * hm;
            b_ey += (ex * (2.0 * nu) + ey * 2.0) * hm;
            let b_g = g * (hm * (1.0 - nu));
            let b_kx = kx * (hb * 2.0);
            let b_kxy = kxy * (hb * (1.0 - nu));
            b_ux0 += b_ex;
            b_ux1 += b_ex * y0;
            let b_wxv = b_ex * wxv + b_g * wy;
            b_uy += b_g;
            b_vx1 += b_g * y0;
            b_wy += b_g * wxv;
            b_wxx0 += b_kx;
            b_wxx1 += b_kx * y0;
            b_wx1 += b_kxy * 2.0 + b_wxv * y0;
            b_wx0 += b_wxv;
        }
        let b_vy = b_ey;
        b_wy += b_ey * wy;
        // Down to s, sin/cos of the angles and the shape derivatives.
        let (mut b_s, mut b_se, mut b_ce, mut b_sz, mut b_cz) = (zero, zero, zero, zero, zero);
        let (mut b_deta, mut b_dzeta, mut b_ddeta, mut b_ddzeta) = (zero, zero, zero, zero);
        // ux0 = s cz − s sz ζ' x0 − 1
        b_s += b_ux0 * (cz - sz * dzeta * x0);
        b_cz += b_ux0 * s;
        b_sz -= b_ux0 * s * dzeta * x0;
        b_dzeta -= b_ux0 * s * sz * x0;
        // ux1 = −cz se ζ' − sz ce η'
        b_cz -= b_ux1 * se * dzeta;
        b_se -= b_ux1 * cz * dzeta;
        b_dzeta -= b_ux1 * cz * se;
        b_sz -= b_ux1 * ce * deta;
        b_ce -= b_ux1 * sz * deta;
        b_deta -= b_ux1 * sz * ce;
        // uy = −sz se
        b_sz -= b_uy * se;
        b_se -= b_uy * sz;
        // vx1 = −se η'
        b_se -= b_vx1 * deta;
        b_deta -= b_vx1 * se;
        // vy = ce − 1
        b_ce += b_vy;
        // wx0 = s sz + s cz ζ' x0
        b_s += b_wx0 * (sz + cz * dzeta * x0);
        b_sz += b_wx0 * s;
        b_cz += b_wx0 * s * dzeta * x0;
        b_dzeta += b_wx0 * s * cz * x0;
        // wx1 = −sz se ζ' + cz ce η'
        b_sz -= b_wx1 * se * dzeta;
        b_se -= b_wx1 * sz * dzeta;
        b_dzeta -= b_wx1 * sz * se;
        b_cz += b_wx1 * ce * deta;
        b_ce += b_wx1 * cz * deta;
        b_deta += b_wx1 * cz * ce;
        // wy = cz se
        b_cz += b_wy * se;
        b_se += b_wy * cz;
        // wxx0 = 2 s cz ζ' + s x0 (cz ζ'' − sz ζ'²)
        b_s += b_wxx0 * (cz * dzeta * 2.0 + (cz * ddzeta - sz * dzeta * dzeta) * x0);
        b_cz += b_wxx0 * s * (dzeta * 2.0 + ddzeta * x0);
        b_sz -= b_wxx0 * s * dzeta * dzeta * x0;
        b_dzeta += b_wxx0 * s * (cz * 2.0 - sz * dzeta * (2.0 * x0));
        b_ddzeta += b_wxx0 * s * cz * x0;
        // wxx1 = −cz se ζ'² − 2 sz ce η' ζ' − sz se ζ'' − cz se η'² + cz ce η''
        b_cz += b_wxx1 * (ce * ddeta - se * (dzeta * dzeta + deta * deta));
        b_se -= b_wxx1 * (cz * (dzeta * dzeta + deta * deta) + sz * ddzeta);
        b_sz -= b_wxx1 * (ce * deta * dzeta * 2.0 + se * ddzeta);
        b_ce += b_wxx1 * (cz * ddeta - sz * deta * dzeta * 2.0);
        b_dzeta -= b_wxx1 * (cz * se * dzeta + sz * ce * deta) * 2.0;
        b_deta -= b_wxx1 * (sz * ce * dzeta + cz * se * deta) * 2.0;
        b_ddzeta -= b_wxx1 * sz * se;
        b_ddeta += b_wxx1 * cz * ce;
        let b_eta = b_se * ce - b_ce * se;
        let b_zeta = b_sz * cz - b_cz * sz;
        let back = |k: usize, b: S, bd: S, bdd: S| b * sh.n[k] + bd * sh.dn[k] + bdd * sh.ddn[k];
        [
            back(0, b_eta, b_deta, b_ddeta),
            back(1, b_eta, b_deta, b_ddeta),
            b_s / self.span,
            back(0, b_zeta, b_dzeta, b_ddzeta),
            back(1, b_zeta, b_dzeta, b_ddzeta),
        ]
    }

    /// ∂²U/∂w² (tangent stiffness): forward-mode dual numbers ([`Jet`], five
    /// directions) through the hand-written gradient `line_gradient`;
    /// `tests` check it against [`Plate::hessian_dual`], the second-order
    /// dual numbers of the generic energy.
    pub fn hessian(&self, stations: &[Station], w: &DofVec) -> DofMat {
        let e: [Jet<ELASTIC>; ELASTIC] =
            std::array::from_fn(|i| Jet::seed(w[FIRST_ELASTIC + i], i));
        let mut out = DofMat::zeros();
        for st in stations {
            let g = self.line_gradient(st, &e);
            for i in 0..ELASTIC {
                for j in 0..ELASTIC {
                    out[(FIRST_ELASTIC + i, FIRST_ELASTIC + j)] += g[i].d[j] * st.weight;
                }
            }
        }
        out
    }

    /// ∂²U/∂w² by second-order dual numbers on the generic [`Plate::energy`].
    pub fn hessian_dual(&self, stations: &[Station], w: &DofVec) -> DofMat {
        let e = SVector::<f64, ELASTIC>::from_fn(|i, _| w[FIRST_ELASTIC + i]);
        let (_, _, h) = hessian(
            |x: SVector<_, ELASTIC>| {
                let arr: [_; ELASTIC] = std::array::from_fn(|i| x[i]);
                self.energy(stations, &arr)
            },
            &e,
        );
        let mut out = DofMat::zeros();
        out.fixed_view_mut::<ELASTIC, ELASTIC>(FIRST_ELASTIC, FIRST_ELASTIC)
            .copy_from(&h);
        out
    }

    /// U at w.
    pub fn energy_at(&self, stations: &[Station], w: &DofVec) -> f64 {
        let e: [f64; ELASTIC] = std::array::from_fn(|i| w[FIRST_ELASTIC + i]);
        self.energy(stations, &e)
    }
}

/// Chordwise mass moments of a strip: ρh ∫ y0^k dy0 over [−c, 0], k = 0, 1, 2.
#[derive(Clone, Copy, Debug)]
pub struct MassMoments(pub [f64; 3]);

impl MassMoments {
    pub fn new(areal_density: f64, chord: f64) -> Self {
        MassMoments([
            areal_density * chord,
            -areal_density * chord * chord / 2.0,
            areal_density * chord.powi(3) / 3.0,
        ])
    }

    /// Per-unit-span inertial generalized force ∫ ρh Jᵀ a dy0.
    pub fn force(
        &self,
        k: &Kin,
        a0: &nalgebra::Vector3<f64>,
        a1: &nalgebra::Vector3<f64>,
    ) -> DofVec {
        let [m0, m1, m2] = self.0;
        let (j0a0, j1a0) = k.project(a0);
        let (j0a1, j1a1) = k.project(a1);
        j0a0 * m0 + (j0a1 + j1a0) * m1 + j1a1 * m2
    }

    /// Per-unit-span mass matrix ∫ ρh JᵀJ dy0 (J = J0 + y0 J1), formed for
    /// i ≤ j and mirrored (each entry is symmetric in i and j as written).
    pub fn matrix(&self, k: &Kin) -> DofMat {
        let [m0, m1, m2] = self.0;
        let mut m = DofMat::zeros();
        for j in 0..NDOF {
            for i in 0..=j {
                let v = m0 * k.j0[i].dot(&k.j0[j])
                    + m1 * (k.j0[i].dot(&k.j1[j]) + k.j1[i].dot(&k.j0[j]))
                    + m2 * k.j1[i].dot(&k.j1[j]);
                m[(i, j)] = v;
                m[(j, i)] = v;
            }
        }
        m
    }

    /// Per-unit-span kinetic energy ½ ∫ ρh |ṙ|² dy0.
    pub fn kinetic(&self, k: &Kin) -> f64 {
        let [m0, m1, m2] = self.0;
        0.5 * (m0 * k.v0.norm_squared() + 2.0 * m1 * k.v0.dot(&k.v1) + m2 * k.v1.norm_squared())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::geometry::gauss;

    /// The hand-written reverse-mode gradient (and its forward-mode
    /// derivative, the Hessian) equals the dual-number gradient (Hessian) of
    /// the generic energy, in the small-angle and the large-angle
    /// (library sine) regime, with and without stretch.
    #[test]
    fn hand_gradient_matches_dual_gradient() {
        let plate = Plate {
            span: 0.06,
            chord: 0.02,
            thickness: 0.001,
            youngs: 1e9,
            poisson: 0.3,
        };
        let st = gauss(plate.span, 8);
        for w in [
            [0.0, 0.0, 0.03, -0.02, 3e-5, 0.04, 0.07],
            [0.0, 0.0, -0.6, 0.9, -2e-3, 0.5, -1.1],
            [0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, -2e-4],
        ] {
            let w = DofVec::from(w);
            let (a, b) = (plate.gradient(&st, &w), plate.gradient_dual(&st, &w));
            assert!((a - b).amax() <= 1e-12 * b.amax(), "{a} vs {b}");
            let (a, b) = (plate.hessian(&st, &w), plate.hessian_dual(&st, &w));
            assert!((a - b).amax() <= 1e-12 * b.amax(), "{a} vs {b}");
        }
    }
}
