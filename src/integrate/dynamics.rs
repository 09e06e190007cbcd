//! The equations the integrator marches, behind one trait: implicit
//! second-order equations f(w, ẇ, ẅ; t) = 0 in the NDOF coordinates, with
//! their exact partial derivatives (docs/model.md §5). The wing
//! ([`crate::physics::model::Model`]) is one implementation; the
//! integrator ([`super::newmark`], [`super::cycle`], [`super::periodic`])
//! sees only this trait, so problems with known answers (`test_models::
//! Oscillators`, seven forced linear oscillators) run through the same code.

use crate::physics::model::{Driver, Model, Tangent};
use crate::physics::{DofMat, DofVec};

/// Implicit equations f(w, ẇ, ẅ; t) = 0, periodic in t.
pub trait Dynamics {
    /// What the equations need of the time t (the driver's state).
    type Input: Copy;
    /// The input at time t.
    fn input(&self, t: f64) -> Self::Input;
    /// The residual f(w, ẇ, ẅ; t).
    fn residual(&self, d: &Self::Input, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> DofVec;
    /// The partial derivatives ∂f/∂w, ∂f/∂ẇ, ∂f/∂ẅ (independent of t).
    fn tangent(&self, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> Tangent;
    /// The Newmark step matrix S = ∂f/∂ẅ + c_v ∂f/∂ẇ + c_q ∂f/∂w.
    fn step_matrix(&self, (w, wd, wdd): (&DofVec, &DofVec, &DofVec), (c_q, c_v): (f64, f64)) -> DofMat {
        let t = self.tangent(w, wd, wdd);
        t.f_wdd + t.f_wd * c_v + t.f_w * c_q
    }
    /// Whether coordinate 0 is prescribed by the input (its row of f is
    /// not solved; its row and column of S are pinned).
    fn pinned(&self) -> bool {
        false
    }
    /// Overwrite the prescribed coordinates with their values at `d`.
    fn prescribe(&self, _d: &Self::Input, _w: &mut DofVec, _wd: &mut DofVec, _wdd: &mut DofVec) {}
    /// A half-period symmetry, when the equations have one: signs r
    /// (±1, R = diag r) with f(Rw, Rẇ, Rẅ; t + T/2) = R f(w, ẇ, ẅ; t) for
    /// all states and times, so the partial derivatives at (Rw, Rẇ, Rẅ) are
    /// R ∂f R. A cycle's second half then repeats the first reflected, up
    /// to how far its states are from the reflected ones ([`super::cycle`]).
    fn half_period_reflection(&self) -> Option<DofVec> {
        None
    }
    /// The period T of the input.
    fn period(&self) -> f64;
    /// The length that divides the in-plane coordinate u in scaled norms.
    fn length_scale(&self) -> f64;
}

/// The flapping wing (docs/model.md §§2–4): the driver's state is the input, the
/// rigid thorax prescribes φ_w.
impl Dynamics for Model {
    type Input = Driver;
    fn input(&self, t: f64) -> Driver {
        self.driver(t)
    }
    fn residual(&self, d: &Driver, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> DofVec {
        self.forces(d, w, wd, wdd).residual
    }
    fn tangent(&self, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> Tangent {
        Model::tangent(self, w, wd, wdd)
    }
    fn step_matrix(&self, x: (&DofVec, &DofVec, &DofVec), c: (f64, f64)) -> DofMat {
        Model::step_matrix(self, x, c)
    }
    fn pinned(&self) -> bool {
        self.is_rigid()
    }
    fn prescribe(&self, d: &Driver, w: &mut DofVec, wd: &mut DofVec, wdd: &mut DofVec) {
        Model::prescribe(self, d, w, wd, wdd)
    }
    /// The mirror image in the vertical plane of the span and the
    /// flapping axis (Z → −Z, docs/model.md §1): R_φ(φ_w), R_α(α), T(η), B(ζ)
    /// turn into their inverses and (1 + u/R)x0 stays, so φ_w, α, η, ζ
    /// change sign and u does not; the energies are even, e_n and the
    /// signed quantities V, Ω, A, Ω̇ of §4 change sign with it (U and the
    /// lift do not), and every driver waveform is odd over half a period,
    /// φ(t + T/2) = −φ(t) ([`crate::physics::drive`]); a held driver is 0.
    fn half_period_reflection(&self) -> Option<DofVec> {
        let mut r = DofVec::repeat(-1.0);
        r[crate::physics::dof::U] = 1.0;
        Some(r)
    }
    fn period(&self) -> f64 {
        self.drive.period()
    }
    fn length_scale(&self) -> f64 {
        self.geom.span
    }
}
