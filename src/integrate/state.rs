//! The integrator's state: one instant (w, ẇ, ẅ at t), the cycle-start
//! state X = (w, ẇ) of the cycle map, its scaling and the monodromy type
//! (docs/model.md §5).

use nalgebra::{DMatrix, DVector};

use super::dynamics::Dynamics;
use crate::physics::{dof, DofVec, NDOF};

/// The state at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub t: f64,
    pub w: DofVec,
    pub wd: DofVec,
    pub wdd: DofVec,
}

/// The state dimension 2·NDOF of the cycle map.
pub const NX: usize = 2 * NDOF;
/// A tangent block: the derivative of one 7-vector with respect to X(0).
pub type Sens = nalgebra::SMatrix<f64, NDOF, NX>;
/// The monodromy matrix ∂X(T)/∂X(0), X = (w, ẇ) (unscaled).
pub type Monodromy = nalgebra::SMatrix<f64, NX, NX>;

/// The scaling of X: angles in rad, rates / 2πf, u / R.
#[derive(Clone, Copy, Debug)]
pub struct Scale {
    pub rate: f64,
    pub span: f64,
}

impl Scale {
    pub fn of(model: &impl Dynamics) -> Scale {
        Scale {
            rate: 2.0 * std::f64::consts::PI / model.period(),
            span: model.length_scale(),
        }
    }

    /// Unscaled X_i = factor(i) · scaled X_i.
    pub fn factor(&self, i: usize) -> f64 {
        let u = if i % NDOF == dof::U { self.span } else { 1.0 };
        if i < NDOF {
            u
        } else {
            u * self.rate
        }
    }

    pub fn pack(&self, w: &DofVec, wd: &DofVec) -> DVector<f64> {
        DVector::from_fn(NX, |i, _| if i < NDOF { w[i] } else { wd[i - NDOF] })
            .component_div(&self.factors())
    }

    pub fn unpack(&self, x: &DVector<f64>) -> (DofVec, DofVec) {
        let w = DofVec::from_fn(|i, _| x[i] * self.factor(i));
        let wd = DofVec::from_fn(|i, _| x[NDOF + i] * self.factor(NDOF + i));
        (w, wd)
    }

    fn factors(&self) -> DVector<f64> {
        DVector::from_fn(NX, |i, _| self.factor(i))
    }

    /// The monodromy in scaled coordinates, D⁻¹ M D.
    pub fn monodromy(&self, m: &Monodromy) -> DMatrix<f64> {
        DMatrix::from_fn(NX, NX, |i, j| m[(i, j)] * self.factor(j) / self.factor(i))
    }
}
