//! Kinematics of the clarified position field (docs/model.md §2):
//!
//! r(x0, y0; w) = R_φ(φ_w) R_α(α) ( r0 e_x + B(ζ(x0)) T(η(x0)) [(1 + u/R) x0, y0, 0]ᵀ ).
//!
//! r is affine in y0: r = R (p0 + y0 p1), with p0 the leading-edge point and
//! p1 = ∂r/∂y0 the unit chord vector pointing from the trailing edge to the
//! leading edge, both in the wing's pitched ("body") frame R = R_φ R_α.
//! Every vector here is in that body frame: the quantities the model needs
//! (JᵀJ, Jᵀa, normal velocities, lift = F e_n·e_Y) are frame-invariant dot
//! products, so R itself is never formed. With ω = φ̇_w a + α̇ e_x the body
//! angular velocity (a = R_αᵀ e_Y, which is also the lift direction), the
//! Jacobian columns are a×p, e_x×p and the shape derivatives of p, and the
//! body-frame acceleration is J ẅ + κ with
//! κ = (φ̇_w ȧ)×p + ω×(ω×p) + 2ω×ṗ + p̈|_(ẅ=0).
//!
//! [`position`] is the same field written once, generic over dual numbers,
//! in the inertial frame: the tests differentiate it to check this module.

use num_dual::DualNum;

use super::geometry::{Shape, Station};
use super::jet::{Real, V3};
use super::plane::{Xz, Yz};
use super::{dof, DofVec, Vec3, NDOF};

/// Wing-frame quantities shared by all stations at one instant.
#[derive(Clone, Copy, Debug)]
pub struct Frame<S = f64> {
    /// Flapping axis in the body frame, a = R_αᵀ e_Y = [0, cos α, −sin α]
    /// (also the lift direction).
    pub a: Yz<S>,
    /// Body angular velocity ω = φ̇_w a + α̇ e_x.
    pub omega: V3<S>,
    /// Velocity part of the angular acceleration, φ̇_w ȧ = φ̇_w α̇ [0, −sin α, −cos α].
    pub omega_dot_vel: Yz<S>,
}

impl<S: Real> Frame<S> {
    #[inline(always)]
    pub fn new(w: &[S; NDOF], wd: &[S; NDOF]) -> Frame<S> {
        let (sa, ca) = w[dof::ALPHA].sin_cos();
        let a = Yz::new(ca, -sa);
        let phid = wd[dof::PHI_W];
        let ad = wd[dof::ALPHA];
        Frame {
            a,
            omega: V3::new(ad, a.y * phid, a.z * phid),
            omega_dot_vel: Yz::new(-sa, -ca) * (phid * ad),
        }
    }
}

/// The components of a coordinate vector as an array (the generic code's form).
pub fn arr(v: &DofVec) -> [f64; NDOF] {
    std::array::from_fn(|i| v[i])
}

/// Kinematics of one spanwise station (body frame).
#[derive(Clone, Copy, Debug)]
pub struct Kin {
    /// Leading-edge point p0 and chord vector p1 = ∂r/∂y0 (TE → LE, unit).
    pub p0: Vec3,
    pub p1: Vec3,
    /// Plate normal e_n = B T e_z.
    pub n: Vec3,
    /// Jacobian columns ∂p0/∂w_i and ∂p1/∂w_i.
    pub j0: [Vec3; NDOF],
    pub j1: [Vec3; NDOF],
    /// Velocities J0 ẇ and J1 ẇ.
    pub v0: Vec3,
    pub v1: Vec3,
    /// Velocity-dependent accelerations κ0, κ1.
    pub k0: Vec3,
    pub k1: Vec3,
}

/// Geometry the kinematics needs.
#[derive(Clone, Copy, Debug)]
pub struct Geom {
    pub span: f64,
    pub root_offset: f64,
}

/// The deformed state of one station: its twist η, bending ζ and stretch
/// s = 1 + u/R with their rates, and the strip's leading-edge point p0, unit
/// chord vector p1, normal e_n and m = p1 × e_n = B e_x (body frame). The one
/// place every kinematic form below starts from.
#[derive(Clone, Copy, Debug)]
struct Pose<S> {
    x0: f64,
    nn: [f64; 2],
    s: S,
    sd: S,
    etad: S,
    zetad: S,
    se: S,
    ce: S,
    sz: S,
    cz: S,
    p0: Xz<S>,
    p1: V3<S>,
    n: V3<S>,
    m: Xz<S>,
}

/// A station's shape state: stretch s = 1 + u/R, twist η and bending ζ
/// (the mode sums at x0, docs/model.md §2) and their rates; with the frame, all
/// the strip kinematics depends on ([`normal_at`]).
#[derive(Clone, Copy, Debug)]
pub struct ShapeState<S> {
    pub s: S,
    pub sd: S,
    pub eta: S,
    pub etad: S,
    pub zeta: S,
    pub zetad: S,
}

impl<S: Real> ShapeState<S> {
    /// The shape state of station `st` at (w, ẇ).
    #[inline(always)]
    pub fn of(g: &Geom, st: &Station, w: &[S; NDOF], wd: &[S; NDOF]) -> ShapeState<S> {
        let nn = st.shape.n;
        let at = |v: &[S; NDOF], i: usize| v[i] * nn[0] + v[i + 1] * nn[1];
        ShapeState {
            s: w[dof::U] / g.span + 1.0,
            sd: wd[dof::U] / g.span,
            eta: at(w, dof::ETA1),
            etad: at(wd, dof::ETA1),
            zeta: at(w, dof::ZETA1),
            zetad: at(wd, dof::ZETA1),
        }
    }
}

impl<S: Real> Pose<S> {
    #[inline(always)]
    fn new(g: &Geom, st: &Station, w: &[S; NDOF], wd: &[S; NDOF]) -> Pose<S> {
        Pose::at(g, st, &ShapeState::of(g, st, w, wd))
    }

    #[inline(always)]
    fn at(g: &Geom, st: &Station, sh: &ShapeState<S>) -> Pose<S> {
        let nn = st.shape.n;
        let x0 = st.x0;
        let s = sh.s;
        let (se, ce) = sh.eta.sin_cos();
        let (sz, cz) = sh.zeta.sin_cos();
        let sx = s * x0;
        Pose {
            x0,
            nn,
            s,
            sd: sh.sd,
            etad: sh.etad,
            zetad: sh.zetad,
            se,
            ce,
            sz,
            cz,
            p0: Xz::new(sx * cz + g.root_offset, sx * sz),
            p1: V3::new(-(sz * se), ce, cz * se),
            n: V3::new(-(sz * ce), -se, cz * ce),
            m: Xz::new(cz, sz),
        }
    }
}

/// Station kinematics at state (w, ẇ).
pub fn kin(g: &Geom, st: &Station, w: &DofVec, wd: &DofVec, fr: &Frame) -> Kin {
    let (fa, om, odv) = (fr.a.to_na(), fr.omega.to_na(), fr.omega_dot_vel.to_na());
    let Pose {
        x0,
        nn,
        s,
        sd,
        etad,
        zetad,
        se,
        ce,
        sz,
        cz,
        p0,
        p1,
        n,
        ..
    } = Pose::new(g, st, &arr(w), &arr(wd));
    let (p0, p1, n) = (p0.to_na(), p1.to_na(), n.to_na());
    // Shape derivatives of p0, p1.
    let p0_s = Vec3::new(x0 * cz, 0.0, x0 * sz);
    let p0_z = Vec3::new(-s * x0 * sz, 0.0, s * x0 * cz);
    let p1_e = n;
    let p1_z = Vec3::new(-cz * se, 0.0, -sz * se);
    // Second shape derivatives (velocity-squared terms of p̈).
    let p0_zz = Vec3::new(-s * x0 * cz, 0.0, -s * x0 * sz);
    let p0_zs = Vec3::new(-x0 * sz, 0.0, x0 * cz);
    let p1_ee = -p1;
    let p1_ez = Vec3::new(-cz * ce, 0.0, -sz * ce);
    let p1_zz = Vec3::new(sz * se, 0.0, -cz * se);

    let z = Vec3::zeros();
    let ex = Vec3::x();
    let j0 = [
        fa.cross(&p0),
        ex.cross(&p0),
        z,
        z,
        p0_s / g.span,
        nn[0] * p0_z,
        nn[1] * p0_z,
    ];
    let j1 = [
        fa.cross(&p1),
        ex.cross(&p1),
        nn[0] * p1_e,
        nn[1] * p1_e,
        z,
        nn[0] * p1_z,
        nn[1] * p1_z,
    ];
    let p0d = p0_z * zetad + p0_s * sd;
    let p1d = p1_e * etad + p1_z * zetad;
    let p0dd = p0_zz * (zetad * zetad) + p0_zs * (2.0 * zetad * sd);
    let p1dd = p1_ee * (etad * etad) + p1_ez * (2.0 * etad * zetad) + p1_zz * (zetad * zetad);
    let kappa = |p: &Vec3, pd: &Vec3, pdd: &Vec3| {
        odv.cross(p) + om.cross(&om.cross(p)) + 2.0 * om.cross(pd) + pdd
    };
    Kin {
        p0,
        p1,
        n,
        j0,
        j1,
        v0: om.cross(&p0) + p0d,
        v1: om.cross(&p1) + p1d,
        k0: kappa(&p0, &p0d, &p0dd),
        k1: kappa(&p1, &p1d, &p1dd),
    }
}

impl Kin {
    /// J0ᵀ x and J1ᵀ x for a body-frame vector x.
    pub fn project(&self, x: &Vec3) -> (DofVec, DofVec) {
        (
            DofVec::from_fn(|i, _| self.j0[i].dot(x)),
            DofVec::from_fn(|i, _| self.j1[i].dot(x)),
        )
    }

    /// Body-frame accelerations (J0 ẅ + κ0, J1 ẅ + κ1).
    pub fn accel(&self, wdd: &DofVec) -> (Vec3, Vec3) {
        let mut a0 = self.k0;
        let mut a1 = self.k1;
        for i in 0..NDOF {
            a0 += self.j0[i] * wdd[i];
            a1 += self.j1[i] * wdd[i];
        }
        (a0, a1)
    }
}

/// The shape state of one station for the inertia ([`Local::accel`],
/// [`Local::project`]; the aerodynamic strips use [`normal`]). These use the structure of J instead
/// of forming its 14 columns: with m = p1 × e_n = B e_x = (cos ζ, 0, sin ζ),
///
/// J0 ẅ = ω̇_a × p0 + ∂p0/∂s s̈ + ∂p0/∂ζ ζ̈,  J1 ẅ = ω̇_a × p1 + e_n η̈ + ∂p1/∂ζ ζ̈,
///
/// (ω̇_a = φ̈_w a + α̈ e_x) and for any body vectors b0, b1
///
/// J0ᵀb0 + J1ᵀb1 = [a·c, c_x, N1 e_n·b1, N2 e_n·b1, ∂p0/∂s·b0/R, N1 d, N2 d],
/// c = p0×b0 + p1×b1, d = ∂p0/∂ζ·b0 + ∂p1/∂ζ·b1.
///
/// `tests/structure.rs` checks the residual they give against the one built
/// from [`kin`]. Generic over the scalar ([`Real`]) for exact Jacobians.
#[derive(Clone, Copy, Debug)]
pub struct Local<S> {
    x0: f64,
    inv_span: f64,
    nn: [f64; 2],
    /// s = 1 + u/R and its rate.
    s: S,
    sd: S,
    etad: S,
    zetad: S,
    se: S,
    ce: S,
    p0: Xz<S>,
    p1: V3<S>,
    n: V3<S>,
    /// m = p1 × e_n.
    m: Xz<S>,
    /// ∂p0/∂ζ, ∂p0/∂s, ∂p1/∂ζ.
    p0_z: Xz<S>,
    p0_s: Xz<S>,
    p1_z: Xz<S>,
    /// Shape rates ṗ0, ṗ1 (frame rotation excluded).
    p0d: Xz<S>,
    p1d: V3<S>,
}

/// The normal-direction kinematics one aerodynamic strip needs (see
/// [`normal`]). The projections J0ᵀe_n, J1ᵀe_n have only these nonzeros:
/// `J0ᵀe_n = [j0n[0], j0n[1], 0, 0, 0, N1 j0n[2], N2 j0n[2]]`,
/// `J1ᵀe_n = [j1n[0], j1n[1], N1, N2, 0, 0, 0]`.
#[derive(Clone, Copy, Debug)]
pub struct NormalKin<S = f64> {
    pub j0n: [S; 3],
    pub j1n: [S; 2],
    /// V = e_n·v_LE, U = e_c·v_LE = −p1·v_LE, Ω = e_n·ė_c = −e_n·ṗ1.
    pub v: S,
    pub u: S,
    pub omega: S,
    /// e_n·κ0 and e_n·κ1 (so A = e_n·κ0 + J0ᵀe_n·ẅ, Ω̇_n = −e_n·κ1 − J1ᵀe_n·ẅ).
    pub k0n: S,
    pub k1n: S,
    /// e_n·a, the normal's lift component.
    pub up: S,
}

impl NormalKin<f64> {
    /// J0ᵀe_n and J1ᵀe_n as full vectors, for a station with shape values `nn`.
    pub fn projections(&self, nn: &[f64; 2]) -> (DofVec, DofVec) {
        let [a0, b0, z0] = self.j0n;
        let [a1, b1] = self.j1n;
        (
            DofVec::from([a0, b0, 0.0, 0.0, 0.0, nn[0] * z0, nn[1] * z0]),
            DofVec::from([a1, b1, nn[0], nn[1], 0.0, 0.0, 0.0]),
        )
    }
}

/// Normal projections of one aerodynamic strip, from the station's shape
/// state alone. With m = p1 × e_n = (cos ζ, 0, sin ζ), c0 = p0 × e_n,
/// ∂p0/∂s ⟂ e_n, ∂p1/∂ζ = −sin η m ⟂ e_n, ∂p0/∂ζ·e_n = s x0 cos η:
///
/// J0ᵀe_n = [a·c0, c0_x, 0, 0, 0, N1 s x0 cos η, N2 s x0 cos η],
/// J1ᵀe_n = [a·m, m_x, N1, N2, 0, 0, 0],
/// V = ω·c0 + s x0 cos η ζ̇, U = −ω·(p0×p1) − s x0 sin η ζ̇, Ω = −ω·m − η̇,
/// e_n·κ0 = ω̇_v·c0 + (ω·e_n)(ω·p0) − |ω|² e_n·p0 + 2ω·(ṗ0×e_n) + 2 x0 cos η ζ̇ ṡ,
/// e_n·κ1 = ω̇_v·m + (ω·e_n)(ω·p1) + 2 sin η ζ̇ ω·p1 − sin η cos η ζ̇²,
///
/// where ṗ0 × e_n = s x0 ζ̇ sin η m − x0 ṡ p1 (from ∂p0/∂ζ = s x0 m_ζ,
/// m_ζ × e_n = sin η m, m × e_n = −p1) and e_n·p0 = −r0 sin ζ cos η.
#[inline(always)]
pub fn normal<S: Real>(
    g: &Geom,
    st: &Station,
    w: &[S; NDOF],
    wd: &[S; NDOF],
    fr: &Frame<S>,
) -> NormalKin<S> {
    normal_at(g, st, &ShapeState::of(g, st, w, wd), fr)
}

/// [`normal`] from the station's shape state.
#[inline(always)]
pub fn normal_at<S: Real>(g: &Geom, st: &Station, sh: &ShapeState<S>, fr: &Frame<S>) -> NormalKin<S> {
    let Pose {
        x0,
        s,
        sd,
        etad,
        zetad: zd,
        se,
        ce,
        sz,
        p0,
        p1,
        n,
        m,
        ..
    } = Pose::at(g, st, sh);
    let r0 = g.root_offset;
    let sx = s * x0;
    let c0 = p0.cross(&n);
    let om = fr.omega;
    let (om_n, om_m, om_p1) = (om.dot(&n), m.dot(&om), om.dot(&p1));
    let sxc = sx * ce;
    NormalKin {
        j0n: [fr.a.dot(&c0), c0.x, sxc],
        j1n: [fr.a.dot_xz(&m), m.x],
        v: om.dot(&c0) + sxc * zd,
        u: -om.dot(&p0.cross(&p1)) - sx * se * zd,
        omega: -om_m - etad,
        k0n: fr.omega_dot_vel.dot(&c0)
            + om_n * p0.dot(&om)
            + om.norm_squared() * sz * ce * r0
            + (sx * se * zd * om_m - sd * om_p1 * x0) * 2.0
            + ce * zd * sd * (2.0 * x0),
        k1n: fr.omega_dot_vel.dot_xz(&m) + om_n * om_p1 + se * zd * om_p1 * 2.0 - se * ce * zd * zd,
        up: fr.a.dot(&n),
    }
}

impl<S: Real> Local<S> {
    #[inline(always)]
    pub fn new(g: &Geom, st: &Station, w: &[S; NDOF], wd: &[S; NDOF]) -> Local<S> {
        Local::at(g, st, &ShapeState::of(g, st, w, wd))
    }

    /// [`Local::new`] from the station's shape state.
    #[inline(always)]
    pub fn at(g: &Geom, st: &Station, sh: &ShapeState<S>) -> Local<S> {
        let Pose {
            x0,
            nn,
            s,
            sd,
            etad,
            zetad,
            se,
            ce,
            sz,
            cz,
            p0,
            p1,
            n,
            m,
        } = Pose::at(g, st, sh);
        let sx = s * x0;
        let p0_z = Xz::new(-(sx * sz), sx * cz);
        let p0_s = m.scale(x0);
        let p1_z = m * (-se);
        Local {
            x0,
            inv_span: 1.0 / g.span,
            nn,
            s,
            sd,
            etad,
            zetad,
            se,
            ce,
            p0,
            p1,
            n,
            m,
            p0_z,
            p0_s,
            p1_z,
            p0d: p0_z * zetad + p0_s * sd,
            p1d: n * etad + p1_z * zetad,
        }
    }

    /// Full body-frame accelerations (J0 ẅ + κ0, J1 ẅ + κ1).
    #[inline(always)]
    pub fn accel(&self, fr: &Frame<S>, wdd: &[S; NDOF]) -> (V3<S>, V3<S>) {
        let nn = self.nn;
        let om = fr.omega;
        // ω̇ = φ̇_w ȧ + φ̈_w a + α̈ e_x.
        let (odv, a, phidd) = (fr.omega_dot_vel, fr.a, wdd[dof::PHI_W]);
        let om_dot = V3::new(wdd[dof::ALPHA], odv.y + a.y * phidd, odv.z + a.z * phidd);
        let etadd = wdd[dof::ETA1] * nn[0] + wdd[dof::ETA2] * nn[1];
        let zetadd = wdd[dof::ZETA1] * nn[0] + wdd[dof::ZETA2] * nn[1];
        let sdd = wdd[dof::U] * self.inv_span;
        let (zd, sd, ed) = (self.zetad, self.sd, self.etad);
        let x0 = self.x0;
        let s = self.s;
        // Second shape derivatives, with m_ζ = ∂m/∂ζ = (−sin ζ, 0, cos ζ):
        // ∂²p0/∂ζ² = −s x0 m, ∂²p0/∂ζ∂s = x0 m_ζ,
        // ∂²p1/∂η² = −p1, ∂²p1/∂η∂ζ = −cos η m, ∂²p1/∂ζ² = −sin η m_ζ.
        let mz = Xz::new(-self.m.z, self.m.x);
        let p0dd = self.m * (-(s * (zd * zd) * x0)) + mz * (zd * sd * (2.0 * x0));
        let p1dd =
            self.p1 * (-(ed * ed)) - self.m * (ed * zd * self.ce * 2.0) - mz * (zd * zd * self.se);
        let a0 = self.p0.crossed(&om_dot)
            + om.cross(&self.p0.crossed(&om))
            + self.p0d.crossed(&om).scale(2.0)
            + p0dd
            + self.p0_s * sdd
            + self.p0_z * zetadd;
        let a1 = om_dot.cross(&self.p1)
            + om.cross(&om.cross(&self.p1))
            + om.cross(&self.p1d).scale(2.0)
            + p1dd
            + self.n * etadd
            + self.p1_z * zetadd;
        (a0, a1)
    }

    /// J0ᵀb0 + J1ᵀb1 for body vectors b0, b1.
    #[inline(always)]
    pub fn project(&self, fr: &Frame<S>, b0: &V3<S>, b1: &V3<S>) -> [S; NDOF] {
        let nn = self.nn;
        let c = self.p0.cross(b0) + self.p1.cross(b1);
        let nb = self.n.dot(b1);
        let d = self.p0_z.dot(b0) + self.p1_z.dot(b1);
        [
            fr.a.dot(&c),
            c.x,
            nb * nn[0],
            nb * nn[1],
            self.p0_s.dot(b0) * self.inv_span,
            d * nn[0],
            d * nn[1],
        ]
    }
}

/// The position field r(x0, y0; w) in the inertial frame, written once for
/// any scalar type (f64 or dual numbers). Reference for [`kin`].
pub fn position<D: DualNum<Primitive = f64>>(g: &Geom, x0: f64, y0: f64, w: &[D; NDOF]) -> [D; 3] {
    let sh = Shape::at(x0, g.span);
    let eta = w[dof::ETA1].clone() * sh.n[0] + w[dof::ETA2].clone() * sh.n[1];
    let zeta = w[dof::ZETA1].clone() * sh.n[0] + w[dof::ZETA2].clone() * sh.n[1];
    let s = w[dof::U].clone() / g.span + 1.0;
    // T(η) = R_x(η) applied to [s x0, y0, 0].
    let (se, ce) = eta.sin_cos();
    let t = [s * x0, ce * y0, se * y0];
    // B(ζ): x' = cos ζ x − sin ζ z, z' = sin ζ x + cos ζ z.
    let (sz, cz) = zeta.sin_cos();
    let b = [
        cz.clone() * t[0].clone() - sz.clone() * t[2].clone() + g.root_offset,
        t[1].clone(),
        sz * t[0].clone() + cz * t[2].clone(),
    ];
    // R_α: y' = cos α y − sin α z, z' = sin α y + cos α z.
    let (sa, ca) = w[dof::ALPHA].sin_cos();
    let ra = [
        b[0].clone(),
        ca.clone() * b[1].clone() - sa.clone() * b[2].clone(),
        sa * b[1].clone() + ca * b[2].clone(),
    ];
    // R_φ: x' = cos φ x + sin φ z, z' = −sin φ x + cos φ z.
    let (sp, cp) = w[dof::PHI_W].sin_cos();
    [
        cp.clone() * ra[0].clone() + sp.clone() * ra[2].clone(),
        ra[1].clone(),
        cp * ra[2].clone() - sp * ra[0].clone(),
    ]
}

/// The rotation R = R_φ(φ_w) R_α(α) (body → inertial).
pub fn rotation(w: &DofVec) -> nalgebra::Matrix3<f64> {
    let (sp, cp) = w[dof::PHI_W].sin_cos();
    let (sa, ca) = w[dof::ALPHA].sin_cos();
    let rp = nalgebra::Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let ra = nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
    rp * ra
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::geometry::Shape;
    use nalgebra::SVector;
    use num_dual::{gradient, Dual2_64};

    fn sample() -> (Geom, DofVec, DofVec, DofVec) {
        let g = Geom {
            span: 0.05,
            root_offset: 0.004,
        };
        let w = DofVec::from_column_slice(&[0.7, -0.4, 0.2, 0.35, -0.001, 0.1, -0.15]);
        let wd = DofVec::from_column_slice(&[30.0, -80.0, 40.0, 55.0, 0.2, -25.0, 60.0]);
        let wdd = DofVec::from_column_slice(&[-9e3, 4e3, 2e3, -6e3, 30.0, 8e3, -1e4]);
        (g, w, wd, wdd)
    }

    /// The strip's normal projections agree with the full Jacobian columns.
    #[test]
    fn normal_projections_match_full_kinematics() {
        let (g, w, wd, _) = sample();
        for x0 in [0.0, 0.012, 0.031, 0.05] {
            let st = Station {
                x0,
                weight: 1.0,
                shape: Shape::at(x0, g.span),
            };
            let fr = Frame::new(&arr(&w), &arr(&wd));
            let k = kin(&g, &st, &w, &wd, &fr);
            let nk = normal(&g, &st, &arr(&w), &arr(&wd), &fr);
            let (j0n, j1n) = k.project(&k.n);
            let (f0, f1) = nk.projections(&st.shape.n);
            assert!((j0n - f0).amax() < 1e-15 && (j1n - f1).amax() < 1e-15);
            let pairs = [
                (nk.v, k.n.dot(&k.v0)),
                (nk.u, -k.p1.dot(&k.v0)),
                (nk.omega, -k.n.dot(&k.v1)),
                (nk.k0n, k.n.dot(&k.k0)),
                (nk.k1n, k.n.dot(&k.k1)),
                (nk.up, k.n.dot(&fr.a.to_na())),
            ];
            for (i, (a, b)) in pairs.into_iter().enumerate() {
                assert!((a - b).abs() <= 1e-12 * (b.abs() + 1.0), "{i}: {a} vs {b}");
            }
        }
    }

    /// Jacobian columns and κ agree with automatic differentiation of the
    /// generic position field (inertial frame), at LE and at a chord point.
    #[test]
    fn kinematics_match_autodiff_of_position() {
        let (g, w, wd, wdd) = sample();
        let x0 = 0.031;
        let st = Station {
            x0,
            weight: 1.0,
            shape: Shape::at(x0, g.span),
        };
        let fr = Frame::new(&arr(&w), &arr(&wd));
        let k = kin(&g, &st, &w, &wd, &fr);
        let r = rotation(&w);
        for (y0, j, kap) in [(0.0, &k.j0, k.k0), (-0.013, &k.j1, k.k1)] {
            let col = |i: usize| {
                if y0 == 0.0 {
                    j[i]
                } else {
                    k.j0[i] + y0 * j[i]
                }
            };
            let kappa = if y0 == 0.0 { kap } else { k.k0 + y0 * kap };
            for c in 0..3 {
                let (_, grad) = gradient(
                    |x: SVector<_, NDOF>| {
                        let arr: [_; NDOF] = std::array::from_fn(|i| x[i]);
                        position(&g, x0, y0, &arr)[c]
                    },
                    &SVector::<f64, NDOF>::from(w),
                );
                for i in 0..NDOF {
                    let body = (r * col(i))[c];
                    assert!(
                        (body - grad[i]).abs() < 1e-12,
                        "J[{c},{i}] {body} vs {}",
                        grad[i]
                    );
                }
                // d²/dε² r(w + ε ẇ) = ẇᵀ∇²r ẇ = R κ.
                let arr: [Dual2_64; NDOF] =
                    std::array::from_fn(|i| Dual2_64::new(w[i], wd[i], 0.0));
                let p = position(&g, x0, y0, &arr)[c];
                let rk = (r * kappa)[c];
                assert!(
                    (p.v2 - rk).abs() < 1e-9 * (1.0 + rk.abs()),
                    "κ[{c}] {} vs {rk}",
                    p.v2
                );
                // Velocity J ẇ.
                let v = if y0 == 0.0 { k.v0 } else { k.v0 + y0 * k.v1 };
                assert!(((r * v)[c] - p.v1).abs() < 1e-11);
            }
        }
        // Acceleration assembly and orthonormality of the strip frame.
        let (a0, _) = k.accel(&wdd);
        assert!((a0 - (k.k0 + (0..NDOF).map(|i| k.j0[i] * wdd[i]).sum::<Vec3>())).norm() < 1e-9);
        assert!((k.p1.norm() - 1.0).abs() < 1e-14 && k.n.dot(&k.p1).abs() < 1e-14);
    }
}
