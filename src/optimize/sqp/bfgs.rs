//! Powell's damped BFGS update of the Lagrangian Hessian.
//!
//! With the step s = u₊ − u and the change of the Lagrangian's gradient
//! y = ∇ℒ(u₊, λ₊) − ∇ℒ(u, λ₊), the update
//!
//! B₊ = B − B s sᵀB / sᵀBs + ŷ ŷᵀ / sᵀŷ,   ŷ = θ y + (1 − θ) B s,
//!
//! takes θ = 1 when sᵀy ≥ 0.2 sᵀBs and θ = 0.8 sᵀBs / (sᵀBs − sᵀy)
//! otherwise, so sᵀŷ ≥ 0.2 sᵀBs > 0 and B stays positive definite also
//! where the Lagrangian has negative curvature (M. J. D. Powell, *A fast
//! algorithm for nonlinearly constrained optimization calculations*,
//! LNM 630, 1978; Nocedal & Wright, *Numerical Optimization*, 2006,
//! Procedure 18.2). B starts as a positive diagonal B₀ (the identity in
//! the problem's coordinates, [`super`]); a first update asked to rescale
//! multiplies it by yᵀB₀⁻¹y / sᵀy when sᵀy > 0 (Shanno–Phua: the
//! identity's scale set from the problem's own curvature along s,
//! Nocedal & Wright eq. 6.20, here in the metric of B₀).

use nalgebra::{DMatrix, DVector};

/// The damping threshold 0.2 and factor 0.8 of Powell's rule.
const DAMP: f64 = 0.2;

/// A positive-definite approximation of the Lagrangian Hessian.
#[derive(Clone, Debug)]
pub struct Bfgs {
    /// The matrix B.
    pub b: DMatrix<f64>,
    /// Whether B has been updated (or rescaled) since it was last B₀.
    updated: bool,
    /// The diagonal of B₀.
    initial: DVector<f64>,
}

impl Bfgs {
    /// B = B₀ = diag(`initial`), every entry positive.
    pub fn new(initial: DVector<f64>) -> Bfgs {
        Bfgs {
            b: DMatrix::from_diagonal(&initial),
            updated: false,
            initial,
        }
    }

    /// B = `b` (symmetric positive definite), taken as it is: the first
    /// update does not rescale it; a reset returns to diag(`initial`).
    pub fn from(b: DMatrix<f64>, initial: DVector<f64>) -> Bfgs {
        Bfgs {
            b,
            updated: true,
            initial,
        }
    }

    /// Back to B = B₀ (after a step the line search could not accept).
    pub fn reset(&mut self) {
        *self = Bfgs::new(self.initial.clone());
    }

    /// The damped update with step `s` and gradient change `y`, B₀
    /// rescaled first when `rescale` and this is the first update; a step
    /// too short to carry curvature (sᵀBs not positive) leaves B as it is.
    pub fn update(&mut self, s: &DVector<f64>, y: &DVector<f64>, rescale: bool) {
        let sy = s.dot(y);
        if !self.updated && rescale && sy > 0.0 {
            let yby = y.iter().zip(&self.initial).map(|(v, w)| v * v / w).sum::<f64>();
            self.b *= yby / sy;
        }
        self.updated = true;
        let bs = &self.b * s;
        let sbs = s.dot(&bs);
        if !(sbs > 0.0 && sbs.is_finite()) {
            return;
        }
        let theta = if sy >= DAMP * sbs {
            1.0
        } else {
            (1.0 - DAMP) * sbs / (sbs - sy)
        };
        let yh = theta * y + (1.0 - theta) * &bs;
        let syh = s.dot(&yh);
        let next = &self.b - &bs * bs.transpose() / sbs + &yh * yh.transpose() / syh;
        if next.iter().all(|v| v.is_finite()) {
            self.b = 0.5 * (&next + next.transpose());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a quadratic with Hessian H the undamped update satisfies the
    /// secant equation B₊s = y; with negative curvature (sᵀy < 0) the
    /// damped B₊ stays positive definite.
    #[test]
    fn secant_equation_and_damping() {
        let h = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 3.0]);
        let mut b = Bfgs::new(DVector::from_element(2, 1.0));
        let s = DVector::from_vec(vec![0.3, -0.2]);
        b.update(&s, &(&h * &s), true);
        assert!((&b.b * &s - &h * &s).amax() < 1e-12);
        let neg = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 1.0]);
        let s = DVector::from_vec(vec![1.0, 0.1]);
        b.update(&s, &(&neg * &s), true);
        let eig = b.b.clone().symmetric_eigen().eigenvalues;
        assert!(eig.iter().all(|&v| v > 0.0), "{eig}");
    }
}
