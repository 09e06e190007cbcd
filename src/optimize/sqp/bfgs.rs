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
//! Procedure 18.2). Before the first update B = I is rescaled to
//! (yᵀy / sᵀy) I when sᵀy > 0 (Shanno–Phua), which sets its size from the
//! problem's own curvature.

use nalgebra::{DMatrix, DVector};

/// The damping threshold 0.2 and factor 0.8 of Powell's rule.
const DAMP: f64 = 0.2;

/// A positive-definite approximation of the Lagrangian Hessian.
#[derive(Clone, Debug)]
pub struct Bfgs {
    /// The matrix B.
    pub b: DMatrix<f64>,
    /// Whether B has been updated (or rescaled) since it was last I.
    updated: bool,
}

impl Bfgs {
    /// B = I (n × n).
    pub fn new(n: usize) -> Bfgs {
        Bfgs {
            b: DMatrix::identity(n, n),
            updated: false,
        }
    }

    /// B = `b` (symmetric positive definite), taken as it is: the first
    /// update does not rescale it.
    pub fn from(b: DMatrix<f64>) -> Bfgs {
        Bfgs { b, updated: true }
    }

    /// Back to B = I (after a step the line search could not accept).
    pub fn reset(&mut self) {
        *self = Bfgs::new(self.b.nrows());
    }

    /// The damped update with step `s` and gradient change `y`; a step
    /// too short to carry curvature (sᵀBs not positive) leaves B as it is.
    pub fn update(&mut self, s: &DVector<f64>, y: &DVector<f64>) {
        let sy = s.dot(y);
        if !self.updated && sy > 0.0 {
            self.b *= y.dot(y) / sy;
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
        let mut b = Bfgs::new(2);
        let s = DVector::from_vec(vec![0.3, -0.2]);
        b.update(&s, &(&h * &s));
        assert!((&b.b * &s - &h * &s).amax() < 1e-12);
        let neg = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 1.0]);
        let s = DVector::from_vec(vec![1.0, 0.1]);
        b.update(&s, &(&neg * &s));
        let eig = b.b.clone().symmetric_eigen().eigenvalues;
        assert!(eig.iter().all(|&v| v > 0.0), "{eig}");
    }
}
