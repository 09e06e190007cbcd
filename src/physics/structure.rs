//! The plate (MODEL.md §3): von Kármán strain energy and the inertia of the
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
use super::kinematics::Kin;
use super::{DofMat, DofVec};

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

    /// ∂U/∂w (zero in the φ_w and α rows).
    pub fn gradient(&self, stations: &[Station], w: &DofVec) -> DofVec {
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

    /// ∂²U/∂w² (tangent stiffness).
    pub fn hessian(&self, stations: &[Station], w: &DofVec) -> DofMat {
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

    /// Per-unit-span mass matrix ∫ ρh JᵀJ dy0.
    pub fn matrix(&self, k: &Kin) -> DofMat {
        let [m0, m1, m2] = self.0;
        DofMat::from_fn(|i, j| {
            m0 * k.j0[i].dot(&k.j0[j])
                + m1 * (k.j0[i].dot(&k.j1[j]) + k.j1[i].dot(&k.j0[j]))
                + m2 * k.j1[i].dot(&k.j1[j])
        })
    }

    /// Per-unit-span kinetic energy ½ ∫ ρh |ṙ|² dy0.
    pub fn kinetic(&self, k: &Kin) -> f64 {
        let [m0, m1, m2] = self.0;
        0.5 * (m0 * k.v0.norm_squared() + 2.0 * m1 * k.v0.dot(&k.v1) + m2 * k.v1.norm_squared())
    }
}

/// Sum a per-station quantity over stations with their weights.
pub fn integrate<T, F>(stations: &[Station], zero: T, mut f: F) -> T
where
    T: std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
    F: FnMut(&Station) -> T,
{
    stations
        .iter()
        .fold(zero, |acc, st| acc + f(st) * st.weight)
}
