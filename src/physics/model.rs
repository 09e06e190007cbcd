//! The assembled equations of motion (docs/model.md §5):
//!
//! f(w, ẇ, ẅ; t) = Q_inertia + ∂V/∂w − Q_aero = 0,
//!
//! with Q_inertia = ∬ ρh Jᵀ r̈ dA (= M ẅ + velocity term), V the plate strain
//! energy plus the root springs ½k_α α² + ½k_φ(φ_w − φ)², and Q_aero the
//! blade-element forces of §4 projected with Jᵀe_n at their centres of
//! pressure (added mass included, so f is affine in ẅ).
//!
//! Thorax models: compliant, all seven wing coordinates are unknown and the
//! driver torque is Q_φ = k_φ(φ − φ_w) + m_r l² φ̈; rigid, φ_w ≡ φ(t) is
//! prescribed, the φ_w row is not solved, and Q_φ = f_φw + m_r l² φ̈ is the
//! torque the driver must supply.

use super::aero::{term, Aero, StripMotion};
use super::drive::Drive;
use super::geometry::{gauss, strips, Station};
use super::jet::{Jet, Real};
use super::kinematics::{
    arr, kin, normal, normal_at, Frame, Geom, Kin, Local, NormalKin, ShapeState,
};
use super::structure::{MassMoments, Plate};
use super::{dof, DofMat, DofVec, NDOF};
use crate::params::{ParamError, Params, SpanRule, ThoraxModel};

/// A flexible flapping wing, ready to evaluate.
#[derive(Clone, Debug)]
pub struct Model {
    pub geom: Geom,
    pub plate: Plate,
    pub mass: MassMoments,
    pub aero: Aero,
    pub drive: Drive,
    pub thorax: ThoraxModel,
    pub k_alpha: f64,
    pub k_phi: f64,
    /// Driving inertia m_r l².
    pub driver_inertia: f64,
    /// Aerodynamic stations along the span: midpoints of strips of width
    /// Δx, or Gauss–Legendre points (`numerics.span_rule`).
    pub strips: Vec<Station>,
    /// Gauss stations for the plate integrals.
    pub gauss: Vec<Station>,
    /// The structural damping matrix C = β K_e (docs/model.md §5.1): K_e the
    /// plate's stiffness at rest on the elastic coordinates, β = 2ζ_s/ω_1;
    /// zero rows and columns for φ_w and α, all zero when ζ_s = 0.
    pub damping: DofMat,
}

/// Driver angle and its rates at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Driver {
    pub phi: f64,
    pub phid: f64,
    pub phidd: f64,
}

/// Everything one evaluation of the equations yields.
#[derive(Clone, Copy, Debug, Default)]
pub struct Forces {
    /// f(w, ẇ, ẅ); in the rigid model row φ_w holds Q_φ − m_r l² φ̈.
    pub residual: DofVec,
    pub inertial: DofVec,
    /// ∂V/∂w.
    pub elastic: DofVec,
    /// Q_aero.
    pub aero: DofVec,
    /// The structural damping force C ẇ = −Q_d (docs/model.md §5.1).
    pub damping: DofVec,
    /// Lift parts: translational, rotational, coupling, added mass (N).
    pub lift: [f64; 4],
}

/// The partial derivatives of the residual f(w, ẇ, ẅ; t) at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangent {
    /// ∂f/∂w (tangent stiffness, elastic and inertial/aerodynamic parts).
    pub f_w: DofMat,
    /// ∂f/∂ẇ (gyroscopic and aerodynamic damping).
    pub f_wd: DofMat,
    /// ∂f/∂ẅ = M + M_am.
    pub f_wdd: DofMat,
}

/// Power flows at one instant (W): driver = inertial + elastic + aero +
/// structural.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Power {
    pub driver: f64,
    /// d(kinetic energy)/dt.
    pub inertial: f64,
    /// d(elastic energy)/dt.
    pub elastic: f64,
    /// Power delivered to the air, −Q_aero·ẇ.
    pub aero: f64,
    /// Structural dissipation D_s = ẇᵀ C ẇ ≥ 0 (docs/model.md §5.1).
    pub structural: f64,
}

impl Model {
    /// Build the model of validated parameters.
    pub fn new(p: &Params) -> Result<Model, ParamError> {
        p.validate()?;
        let w = &p.wing;
        let model = Model {
            geom: Geom {
                span: w.span_m,
                root_offset: w.root_offset_m,
            },
            plate: Plate {
                span: w.span_m,
                chord: w.chord_m,
                thickness: w.thickness_m,
                youngs: w.youngs_modulus_pa,
                poisson: w.poisson_ratio,
            },
            mass: MassMoments::new(w.density_kg_m3 * w.thickness_m, w.chord_m),
            aero: Aero::new(p.air.density_kg_m3, w.chord_m, w.span_m / w.chord_m),
            drive: Drive {
                amplitude: p.drive.amplitude_deg.to_radians(),
                frequency: p.drive.frequency_hz,
                waveform: p.drive.waveform,
                k: p.drive.triangle_k,
            },
            thorax: p.thorax.model,
            k_alpha: p.hinge.k_alpha_nm_per_rad,
            k_phi: p.thorax.k_phi_nm_per_rad,
            driver_inertia: p.thorax.driver_mass_kg * p.thorax.lever_m.powi(2),
            strips: match p.numerics.span_rule {
                SpanRule::Midpoint => strips(w.span_m, p.numerics.strips),
                SpanRule::Gauss => gauss(w.span_m, p.numerics.strips),
            },
            gauss: gauss(w.span_m, p.numerics.quadrature_points),
            damping: DofMat::zeros(),
        };
        model.with_structural_damping(w.structural_damping_ratio)
    }

    /// The model with Rayleigh stiffness-proportional damping of ratio
    /// `zeta` on its lowest elastic mode (docs/model.md §5.1): C = β K_e,
    /// β = 2ζ/ω_1, ω_1 the lowest in-vacuo frequency of the elastic
    /// coordinates at rest (as [`super::modes::elastic_modes`] reports it).
    pub fn with_structural_damping(mut self, zeta: f64) -> Result<Model, ParamError> {
        self.damping = DofMat::zeros();
        if zeta == 0.0 {
            return Ok(self);
        }
        // The elastic coordinates' block of K and M at rest (α, φ_w held).
        let zero = DofVec::zeros();
        let (k, m) = (self.stiffness(&zero), self.mass_matrix(&zero));
        let n = NDOF - dof::ETA1;
        let block = |a: &DofMat| {
            nalgebra::DMatrix::from_fn(n, n, |i, j| a[(dof::ETA1 + i, dof::ETA1 + j)])
        };
        let omega_1 = crate::linalg::generalized_symmetric_eigen(&block(&k), &block(&m))
            .and_then(|(lambda, _)| lambda.iter().copied().reduce(f64::min))
            .map(|lambda| lambda.max(0.0).sqrt())
            .filter(|w| w.is_finite() && *w > 0.0)
            .ok_or_else(|| {
                ParamError::new(
                    "wing.structural_damping_ratio",
                    zeta,
                    "needs a plate with a finite, positive lowest elastic frequency",
                )
            })?;
        self.damping = self.plate.hessian(&self.gauss, &DofVec::zeros()) * (2.0 * zeta / omega_1);
        Ok(self)
    }

    /// The structural damping force C ẇ (docs/model.md §5.1), written once
    /// for any scalar [`Real`]: f64 in the residual, [`Jet`] in its
    /// derivatives ([`Model::step_matrix`], [`Model::tangent_reference`]).
    #[inline(always)]
    fn damping_force<S: Real>(&self, wd: &[S; NDOF]) -> [S; NDOF] {
        std::array::from_fn(|i| {
            (0..NDOF).fold(S::from(0.0), |acc, j| acc + wd[j] * self.damping[(i, j)])
        })
    }

    /// Hold the driver still at φ = 0 (free-vibration studies).
    pub fn hold_driver(mut self) -> Self {
        self.drive.amplitude = 0.0;
        self
    }

    pub fn is_rigid(&self) -> bool {
        self.thorax == ThoraxModel::Rigid
    }

    pub fn driver(&self, t: f64) -> Driver {
        let (phi, phid, phidd) = self.drive.state(t);
        Driver { phi, phid, phidd }
    }

    /// Impose the rigid thorax's φ_w ≡ φ on a state (no-op when compliant).
    pub fn prescribe(&self, d: &Driver, w: &mut DofVec, wd: &mut DofVec, wdd: &mut DofVec) {
        if self.is_rigid() {
            w[dof::PHI_W] = d.phi;
            wd[dof::PHI_W] = d.phid;
            wdd[dof::PHI_W] = d.phidd;
        }
    }

    fn kin_at(&self, st: &Station, w: &DofVec, wd: &DofVec, fr: &Frame) -> Kin {
        kin(&self.geom, st, w, wd, fr)
    }

    /// ∂V/∂w: plate strain energy and root springs.
    fn elastic_force(&self, d: &Driver, w: &DofVec) -> DofVec {
        let springs = self.spring_force(self.k_alpha, self.k_phi, d.phi, &arr(w));
        self.plate.gradient(&self.gauss, w) + DofVec::from(springs)
    }

    /// The root springs' force ∂/∂w of ½k_α α² + ½k_φ(φ_w − φ)² (docs/model.md
    /// §3; no thorax spring in the rigid model), written once for any scalar
    /// [`Real`]: f64 in the residual, [`Jet`] in the design gradients, whose
    /// directions include k_α, k_φ and the driver angle φ.
    #[inline(always)]
    pub fn spring_force<S: Real>(&self, k_alpha: S, k_phi: S, phi: S, w: &[S; NDOF]) -> [S; NDOF] {
        let mut g = [S::from(0.0); NDOF];
        g[dof::ALPHA] = k_alpha * w[dof::ALPHA];
        if !self.is_rigid() {
            g[dof::PHI_W] = k_phi * (w[dof::PHI_W] - phi);
        }
        g
    }

    /// Strip motion and the strip's projections J0ᵀe_n, J1ᵀe_n.
    fn strip_motion(k: &Kin, wdd: &DofVec) -> (StripMotion, DofVec, DofVec) {
        let (a0, a1) = k.accel(wdd);
        let (j0n, j1n) = k.project(&k.n);
        let m = StripMotion {
            v: k.n.dot(&k.v0),
            u: -k.p1.dot(&k.v0),
            omega: -k.n.dot(&k.v1),
            a: k.n.dot(&a0),
            omega_dot: -k.n.dot(&a1),
        };
        (m, j0n, j1n)
    }

    /// Evaluate the equations of motion at (w, ẇ, ẅ) with driver state `d`:
    /// [`Model::dynamics`] in f64 plus the elastic force.
    pub fn forces(&self, d: &Driver, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> Forces {
        let (inertial, aero, lift) = self.dynamics(&arr(w), &arr(wd), &arr(wdd));
        self.assemble(d, (w, wd), DofVec::from(inertial), DofVec::from(aero), lift)
    }

    /// The inertial force ∬ρh Jᵀr̈ dA, Q_aero and the lift parts at
    /// (w, ẇ, ẅ), written once for any scalar [`Real`] (f64 for the residual,
    /// [`Jet`] for its exact Jacobian, [`Model::tangent`]).
    ///
    /// Per station this uses the projected kinematics of [`Local`] and
    /// [`normal`] (no Jacobian columns are formed); the six aerodynamic terms of a strip act
    /// along the same e_n, so they enter as one force F = Σ F_t and one
    /// moment about the LE, Σ F_t ξ_t ([`Aero::strip_load`]):
    /// Q = Δx (F J0ᵀe_n − Σ F_t ξ_t J1ᵀe_n).
    /// [`Model::forces_reference`] is the term-by-term form it is tested
    /// against.
    #[allow(clippy::type_complexity)]
    #[inline(always)]
    pub fn dynamics<S: Real>(
        &self,
        w: &[S; NDOF],
        wd: &[S; NDOF],
        wdd: &[S; NDOF],
    ) -> ([S; NDOF], [S; NDOF], [S; 4]) {
        let fr = Frame::new(w, wd);
        let inertial = self.inertial(&fr, w, wd, wdd);
        let (aero, lift) = self.aerodynamic(&fr, w, wd, wdd);
        (inertial, aero, lift)
    }

    /// ∬ρh Jᵀr̈ dA by Gauss quadrature ([`Model::dynamics`]'s first part).
    #[inline(always)]
    fn inertial<S: Real>(
        &self,
        fr: &Frame<S>,
        w: &[S; NDOF],
        wd: &[S; NDOF],
        wdd: &[S; NDOF],
    ) -> [S; NDOF] {
        let [m0, m1, m2] = self.mass.0;
        let mut inertial = [S::from(0.0); NDOF];
        for st in &self.gauss {
            let loc = Local::new(&self.geom, st, w, wd);
            let (a0, a1) = loc.accel(fr, wdd);
            let b0 = (a0.scale(m0) + a1.scale(m1)).scale(st.weight);
            let b1 = (a0.scale(m1) + a1.scale(m2)).scale(st.weight);
            for (q, p) in inertial.iter_mut().zip(loc.project(fr, &b0, &b1)) {
                *q += p;
            }
        }
        inertial
    }

    /// Q_aero and the lift parts, strip by strip ([`Model::strip_share`]),
    /// accumulated by the nonzero rows of Q_aero (see `NormalKin`): φ_w, α,
    /// η (×N1, N2), ζ (×N1, N2); Q_u ≡ 0.
    #[allow(clippy::type_complexity)]
    #[inline(always)]
    pub(crate) fn aerodynamic<S: Real>(
        &self,
        fr: &Frame<S>,
        w: &[S; NDOF],
        wd: &[S; NDOF],
        wdd: &[S; NDOF],
    ) -> ([S; NDOF], [S; 4]) {
        let zero = S::from(0.0);
        let mut lift = [zero; 4];
        if self.aero.rho <= 0.0 {
            return ([zero; NDOF], lift);
        }
        let (mut q_phi, mut q_alpha) = (zero, zero);
        let (mut q_eta, mut q_zeta) = ([zero; 2], [zero; 2]);
        for st in &self.strips {
            let share = self.strip_share(st, fr, &ShapeState::of(&self.geom, st, w, wd), wdd);
            for (l, p) in lift.iter_mut().zip(share.lift) {
                *l += p;
            }
            q_phi += share.phi;
            q_alpha += share.alpha;
            let nn = st.shape.n;
            for k in 0..2 {
                q_eta[k] -= share.moment * nn[k];
                q_zeta[k] += share.zeta * nn[k];
            }
        }
        let aero = [
            q_phi, q_alpha, q_eta[0], q_eta[1], zero, q_zeta[0], q_zeta[1],
        ];
        (aero, lift)
    }

    /// One strip's share of Q_aero (strip width applied): F = Σ F_t and the
    /// moment about the LE Σ F_t ξ_t ([`Aero::strip_load`]) projected,
    /// Δx (F J0ᵀe_n − Σ F_t ξ_t J1ᵀe_n). Its state enters only through the
    /// frame, the station's [`ShapeState`] and ẅ.
    #[inline(always)]
    fn strip_share<S: Real>(
        &self,
        st: &Station,
        fr: &Frame<S>,
        sh: &ShapeState<S>,
        wdd: &[S; NDOF],
    ) -> StripShare<S> {
        let nk = normal_at(&self.geom, st, sh, fr);
        let nn = st.shape.n;
        let etadd = wdd[dof::ETA1] * nn[0] + wdd[dof::ETA2] * nn[1];
        let zetadd = wdd[dof::ZETA1] * nn[0] + wdd[dof::ZETA2] * nn[1];
        let [j0a, j0b, j0z] = nk.j0n;
        let [j1a, j1b] = nk.j1n;
        let m = StripMotion {
            v: nk.v,
            u: nk.u,
            omega: nk.omega,
            a: nk.k0n + j0a * wdd[dof::PHI_W] + j0b * wdd[dof::ALPHA] + j0z * zetadd,
            omega_dot: -(nk.k1n + j1a * wdd[dof::PHI_W] + j1b * wdd[dof::ALPHA] + etadd),
        };
        let load = self.aero.strip_load(&m);
        let up = nk.up * st.weight;
        let (f, mo) = (load.force * st.weight, load.moment * st.weight);
        StripShare {
            phi: f * j0a - mo * j1a,
            alpha: f * j0b - mo * j1b,
            moment: mo,
            zeta: f * j0z,
            lift: load.parts.map(|p| p * up),
        }
    }

    /// ∂Q_aero/∂w and ∂Q_aero/∂ẇ. A strip's share depends on (w, ẇ) only
    /// through nine local variables, ℓ = (α, φ̇_w, α̇, u, u̇, η, η̇, ζ, ζ̇)
    /// (the frame and the strip's [`ShapeState`], η = N1 η1 + N2 η2 and so
    /// on), so each share ([`Model::strip_share`]) is differentiated by a
    /// [`Jet`] in those nine directions and mapped to the fourteen of
    /// (w, ẇ) by the chain rule ([`chain`]).
    fn aerodynamic_tangent(&self, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> (DofMat, DofMat) {
        let (mut q_w, mut q_wd) = (DofMat::zeros(), DofMat::zeros());
        if self.aero.rho <= 0.0 {
            return (q_w, q_wd);
        }
        let constant = |v: &DofVec| -> [Loc; NDOF] { std::array::from_fn(|i| Loc::from(v[i])) };
        let (mut wl, mut wdl, wddl) = (constant(w), constant(wd), constant(wdd));
        wl[dof::ALPHA] = Loc::seed(w[dof::ALPHA], 0);
        wdl[dof::PHI_W] = Loc::seed(wd[dof::PHI_W], 1);
        wdl[dof::ALPHA] = Loc::seed(wd[dof::ALPHA], 2);
        let fr = Frame::new(&wl, &wdl);
        let (wa, wda) = (arr(w), arr(wd));
        for st in &self.strips {
            let v = ShapeState::of(&self.geom, st, &wa, &wda);
            let sh = ShapeState {
                s: Loc::seed(w[dof::U], 3) / self.geom.span + 1.0,
                sd: Loc::seed(wd[dof::U], 4) / self.geom.span,
                eta: Loc::seed(v.eta, 5),
                etad: Loc::seed(v.etad, 6),
                zeta: Loc::seed(v.zeta, 7),
                zetad: Loc::seed(v.zetad, 8),
            };
            let share = self.strip_share(st, &fr, &sh, &wddl);
            let nn = &st.shape.n;
            let mut add = |row: usize, d: &[f64; LOCAL], c: f64| {
                let (gw, gwd) = chain(d, nn);
                for j in 0..NDOF {
                    q_w[(row, j)] += c * gw[j];
                    q_wd[(row, j)] += c * gwd[j];
                }
            };
            add(dof::PHI_W, &share.phi.d, 1.0);
            add(dof::ALPHA, &share.alpha.d, 1.0);
            for (k, n) in nn.iter().enumerate() {
                add(dof::ETA1 + k, &share.moment.d, -n);
                add(dof::ZETA1 + k, &share.zeta.d, *n);
            }
        }
        (q_w, q_wd)
    }

    /// Add a strip's added mass ∂(−Q_aero)/∂ẅ to `out` (§4's two
    /// added-mass terms; not symmetric), from its projections J0ᵀe_n,
    /// J1ᵀe_n: Δx [m_t (J0ᵀe_n − ½c J1ᵀe_n)(J0ᵀe_n)ᵀ − m_r (J0ᵀe_n −
    /// 9c/16 J1ᵀe_n)(J1ᵀe_n)ᵀ], by the nonzero columns of each.
    fn add_added_mass(&self, st: &Station, nk: &NormalKin, out: &mut DofMat) {
        let (j0n, j1n) = nk.projections(&st.shape.n);
        let (rho, c) = (self.aero.rho, self.aero.chord);
        let mt = 0.25 * std::f64::consts::PI * rho * c * c * st.weight;
        let mr = 0.125 * std::f64::consts::PI * rho * c.powi(3) * st.weight;
        let (x, y) = (j0n - j1n * (0.5 * c), j0n - j1n * (9.0 / 16.0 * c));
        for j in [dof::PHI_W, dof::ALPHA, dof::ZETA1, dof::ZETA2] {
            out.column_mut(j).axpy(j0n[j] * mt, &x, 1.0);
        }
        for j in [dof::PHI_W, dof::ALPHA, dof::ETA1, dof::ETA2] {
            out.column_mut(j).axpy(-j1n[j] * mr, &y, 1.0);
        }
    }

    /// The exact partial derivatives of the residual f(w, ẇ, ẅ) at one
    /// instant: ∂f/∂w and ∂f/∂ẇ by dual numbers through the code of
    /// [`Model::dynamics`], of inertia with 14 directions ([`Jet`]) and of
    /// the aerodynamics strip by strip with 9 ([`Model::aerodynamic_tangent`]),
    /// ∂f/∂ẅ by [`Model::acceleration_jacobian`] (f is affine in ẅ), and the elastic
    /// part ∂²V/∂w² by [`Model::stiffness`]. [`Model::tangent_reference`]
    /// differentiates all three in one 21-direction pass; tests hold the two
    /// together.
    pub fn tangent(&self, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> Tangent {
        type J = Jet<{ 2 * NDOF }>;
        let (ws, wds) = (seed(w, 0), seed(wd, 1));
        let fr = Frame::new(&ws, &wds);
        let wddc = std::array::from_fn(|i| J::from(wdd[i]));
        let inertial = self.inertial::<J>(&fr, &ws, &wds, &wddc);
        let (q_w, q_wd) = self.aerodynamic_tangent(w, wd, wdd);
        let part = |k: usize| DofMat::from_fn(|i, j| inertial[i].d[k * NDOF + j]);
        Tangent {
            f_w: part(0) - q_w + self.stiffness(w),
            // ∂(C ẇ)/∂ẇ = C ([`Model::damping_force`]).
            f_wd: part(1) - q_wd + self.damping,
            f_wdd: self.acceleration_jacobian(w, wd),
        }
    }

    /// The Newmark step matrix S = ∂f/∂ẅ + c_v ∂f/∂ẇ + c_q ∂f/∂w alone, as
    /// the derivative of f(w + c_q a, ẇ + c_v a, ẅ + a) in a: one pass of
    /// [`Jet`] with 7 directions through [`Model::dynamics`] plus c_q ∂²V/∂w²
    /// (half the directions of [`Model::tangent`], for the Newton matrix of
    /// a step that needs no sensitivities).
    pub fn step_matrix(
        &self,
        (w, wd, wdd): (&DofVec, &DofVec, &DofVec),
        (c_q, c_v): (f64, f64),
    ) -> DofMat {
        type J = Jet<NDOF>;
        let along = |v: &DofVec, c: f64| -> [J; NDOF] {
            std::array::from_fn(|i| {
                let mut d = [0.0; NDOF];
                d[i] = c;
                Jet { v: v[i], d }
            })
        };
        let wdj = along(wd, c_v);
        let (inertial, aero, _) = self.dynamics::<J>(&along(w, c_q), &wdj, &along(wdd, 1.0));
        let damping = self.damping_force(&wdj);
        DofMat::from_fn(|i, j| inertial[i].d[j] + damping[i].d[j] - aero[i].d[j])
            + self.stiffness(w) * c_q
    }

    /// [`Model::tangent`] with every part from one dual-number pass ([`Jet`]
    /// with 21 directions through [`Model::dynamics`]): the reference the
    /// faster form is tested against.
    pub fn tangent_reference(&self, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> Tangent {
        let wds = seed(wd, 1);
        let (inertial, aero, _) =
            self.dynamics::<Jet<{ 3 * NDOF }>>(&seed(w, 0), &wds, &seed(wdd, 2));
        let damping = self.damping_force(&wds);
        let part = |k: usize| {
            DofMat::from_fn(|i, j| {
                let d = k * NDOF + j;
                inertial[i].d[d] + damping[i].d[d] - aero[i].d[d]
            })
        };
        Tangent {
            f_w: part(0) + self.stiffness(w),
            f_wd: part(1),
            f_wdd: part(2),
        }
    }

    /// f = inertia + ∂V/∂w + C ẇ − Q_aero, with the parts kept.
    fn assemble(
        &self,
        d: &Driver,
        (w, wd): (&DofVec, &DofVec),
        inertial: DofVec,
        aero: DofVec,
        lift: [f64; 4],
    ) -> Forces {
        let elastic = self.elastic_force(d, w);
        let damping = DofVec::from(self.damping_force(&arr(wd)));
        Forces {
            residual: inertial + elastic + damping - aero,
            inertial,
            elastic,
            aero,
            damping,
            lift,
        }
    }

    /// [`Model::forces`] written term by term from the full Jacobian columns
    /// of [`kin`] (the reference the fast form is tested against).
    pub fn forces_reference(&self, d: &Driver, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> Forces {
        let fr = Frame::new(&arr(w), &arr(wd));
        let mut inertial = DofVec::zeros();
        for st in &self.gauss {
            let k = self.kin_at(st, w, wd, &fr);
            let (a0, a1) = k.accel(wdd);
            inertial += self.mass.force(&k, &a0, &a1) * st.weight;
        }
        let mut aero = DofVec::zeros();
        let mut lift = [0.0; 4];
        if self.aero.rho > 0.0 {
            for st in &self.strips {
                let k = self.kin_at(st, w, wd, &fr);
                let (m, j0n, j1n) = Self::strip_motion(&k, wdd);
                let up = k.n.dot(&fr.a.to_na()) * st.weight;
                for (i, t) in self.aero.forces(&m).iter().enumerate() {
                    aero += (j0n - j1n * t.xi) * (t.force * st.weight);
                    lift[LIFT_PART[i]] += t.force * up;
                }
            }
        }
        self.assemble(d, (w, wd), inertial, aero, lift)
    }

    /// Plate mass matrix M(w) = ∬ ρh JᵀJ dA.
    pub fn mass_matrix(&self, w: &DofVec) -> DofMat {
        let fr = Frame::new(&arr(w), &[0.0; NDOF]);
        self.gauss.iter().fold(DofMat::zeros(), |m, st| {
            m + self.mass.matrix(&self.kin_at(st, w, &DofVec::zeros(), &fr)) * st.weight
        })
    }

    /// ∂f/∂ẅ = M + M_am exactly (f is affine in ẅ; M_am, the added mass of
    /// §4, is not symmetric).
    pub fn acceleration_jacobian(&self, w: &DofVec, wd: &DofVec) -> DofMat {
        let mut s = self.mass_matrix(w);
        if self.aero.rho > 0.0 {
            let fr = Frame::new(&arr(w), &arr(wd));
            for st in &self.strips {
                self.add_added_mass(st, &normal(&self.geom, st, &arr(w), &arr(wd), &fr), &mut s);
            }
        }
        s
    }

    /// Tangent stiffness ∂²V/∂w² (plate and root springs).
    pub fn stiffness(&self, w: &DofVec) -> DofMat {
        let mut k = self.plate.hessian(&self.gauss, w);
        k[(dof::ALPHA, dof::ALPHA)] += self.k_alpha;
        if !self.is_rigid() {
            k[(dof::PHI_W, dof::PHI_W)] += self.k_phi;
        }
        k
    }

    /// Driver torque Q_φ.
    pub fn driver_torque(&self, d: &Driver, w: &DofVec, f: &Forces) -> f64 {
        let spring_or_wing = if self.is_rigid() {
            f.residual[dof::PHI_W]
        } else {
            self.k_phi * (d.phi - w[dof::PHI_W])
        };
        spring_or_wing + self.driver_inertia * d.phidd
    }

    /// Power flows: P = Q_φ φ̇ = dT/dt + dV/dt + (−Q_aero·ẇ) + ẇᵀCẇ.
    pub fn power(&self, d: &Driver, w: &DofVec, wd: &DofVec, f: &Forces) -> Power {
        let spring_driver_side = if self.is_rigid() {
            0.0
        } else {
            self.k_phi * (d.phi - w[dof::PHI_W]) * d.phid
        };
        Power {
            driver: self.driver_torque(d, w, f) * d.phid,
            inertial: wd.dot(&f.inertial) + self.driver_inertia * d.phidd * d.phid,
            elastic: wd.dot(&f.elastic) + spring_driver_side,
            aero: -wd.dot(&f.aero),
            structural: wd.dot(&f.damping),
        }
    }

    /// (kinetic, potential) energy.
    pub fn energy(&self, d: &Driver, w: &DofVec, wd: &DofVec) -> (f64, f64) {
        let fr = Frame::new(&arr(w), &arr(wd));
        let kinetic: f64 = self
            .gauss
            .iter()
            .map(|st| self.mass.kinetic(&self.kin_at(st, w, wd, &fr)) * st.weight)
            .sum::<f64>()
            + 0.5 * self.driver_inertia * d.phid * d.phid;
        let mut potential =
            self.plate.energy_at(&self.gauss, w) + 0.5 * self.k_alpha * w[dof::ALPHA].powi(2);
        if !self.is_rigid() {
            potential += 0.5 * self.k_phi * (w[dof::PHI_W] - d.phi).powi(2);
        }
        (kinetic, potential)
    }
}

/// Jets of the seven entries of `v`, seeded in directions k·NDOF + i.
fn seed<const N: usize>(v: &DofVec, k: usize) -> [Jet<N>; NDOF] {
    std::array::from_fn(|i| Jet::seed(v[i], k * NDOF + i))
}

/// The local variables of a strip's share ([`Model::aerodynamic_tangent`]).
const LOCAL: usize = 9;
type Loc = Jet<LOCAL>;

/// ∂/∂w and ∂/∂ẇ of a strip's share from its derivatives d in the local
/// variables ℓ of [`Model::aerodynamic_tangent`] (N = `nn`, the shape values).
fn chain(d: &[f64; LOCAL], nn: &[f64; 2]) -> ([f64; NDOF], [f64; NDOF]) {
    let (mut gw, mut gwd) = ([0.0; NDOF], [0.0; NDOF]);
    gw[dof::ALPHA] = d[0];
    gwd[dof::PHI_W] = d[1];
    gwd[dof::ALPHA] = d[2];
    gw[dof::U] = d[3];
    gwd[dof::U] = d[4];
    for k in 0..2 {
        gw[dof::ETA1 + k] = d[5] * nn[k];
        gwd[dof::ETA1 + k] = d[6] * nn[k];
        gw[dof::ZETA1 + k] = d[7] * nn[k];
        gwd[dof::ZETA1 + k] = d[8] * nn[k];
    }
    (gw, gwd)
}

/// One strip's share of Q_aero ([`Model::strip_share`]): its φ_w and α
/// rows, the moment and ζ force the η and ζ rows take times the shape
/// values (Q_ηk −= moment N_k, Q_ζk += zeta N_k), and its lift parts.
#[derive(Clone, Copy, Debug)]
struct StripShare<S> {
    phi: S,
    alpha: S,
    moment: S,
    zeta: S,
    lift: [S; 4],
}

/// Which lift part each aerodynamic term adds to.
const LIFT_PART: [usize; 6] = {
    let mut p = [0; 6];
    p[term::TRANSLATIONAL] = 0;
    p[term::ROTATIONAL] = 1;
    p[term::COUPLING_CIRC] = 2;
    p[term::COUPLING_NONCIRC] = 2;
    p[term::ADDED_MASS_TRANS] = 3;
    p[term::ADDED_MASS_ROT] = 3;
    p
};
