//! Quadratic models by least-Frobenius-norm updating interpolation.
//!
//! Given the centre x_k, points y_j = x_k + s_j (j = 1..p, n+1 ≤ p) with
//! values f_j and a prior Hessian H₀ (the previous model's), the model
//!
//! q(s) = c + gᵀs + ½ sᵀ(H₀ + D)s
//!
//! interpolates q(s_j) = f_j and has the least ‖D‖_F among all such
//! quadratics (Powell, "Least Frobenius norm updating of quadratic models
//! that satisfy interpolation conditions", Math. Program. 100, 2004; used
//! by NEWUOA, BOBYQA and COBYQA). Its solution is D = Σ_j λ_j ŝ_j ŝ_jᵀ/σ²
//! with (λ, c, ĝ) from the KKT system
//!
//! ⎡ A   Xᵀ⎤ ⎡λ⎤   ⎡r⎤      A_ij = ½(ŝ_iᵀŝ_j)²,  X = [1 … 1; ŝ_1 … ŝ_p],
//! ⎣ X   0 ⎦ ⎣θ⎦ = ⎣0⎦,     r_j = f_j − ½ s_jᵀH₀s_j,  θ = (c, ĝ),
//!
//! in scaled offsets ŝ_j = s_j/σ (σ = largest ‖s_j‖) for conditioning,
//! g = ĝ/σ. With p = n+1 points D = 0 (a linear update); with
//! p = (n+1)(n+2)/2 poised points q is the full quadratic interpolant. The
//! KKT matrix is inverted once per iteration; the objective, every
//! constraint and every Lagrange function ℓ_j (data e_j, H₀ = 0) are then
//! one matrix–vector product each. A tiny ridge on A keeps the system
//! solvable and smooths noisy data slightly.

use nalgebra::{DMatrix, DVector};

use crate::optimize::select::argmin;

/// q(s) = c + gᵀs + ½ sᵀHs around a centre.
#[derive(Clone, Debug)]
pub struct Quadratic {
    pub c: f64,
    pub g: DVector<f64>,
    pub h: DMatrix<f64>,
}

impl Quadratic {
    pub fn value(&self, s: &DVector<f64>) -> f64 {
        self.c + self.g.dot(s) + 0.5 * s.dot(&(&self.h * s))
    }
}

/// Relative ridge added to the diagonal of A.
const RIDGE: f64 = 1e-10;

/// An interpolation set with its inverted KKT matrix.
pub struct Interpolation {
    /// Offsets s_j = y_j − x_k.
    pub offsets: Vec<DVector<f64>>,
    sigma: f64,
    inverse: DMatrix<f64>,
}

impl Interpolation {
    /// Builds the set; `None` if it is not poised for linear interpolation.
    pub fn new(offsets: Vec<DVector<f64>>) -> Option<Self> {
        let p = offsets.len();
        let n = offsets.first()?.len();
        if p < n + 1 {
            return None;
        }
        let sigma = offsets.iter().map(|s| s.norm()).fold(0.0, f64::max);
        if sigma <= 0.0 {
            return None;
        }
        let scaled: Vec<DVector<f64>> = offsets.iter().map(|s| s / sigma).collect();
        let dim = p + n + 1;
        let mut kkt = DMatrix::zeros(dim, dim);
        for i in 0..p {
            for j in 0..p {
                kkt[(i, j)] = 0.5 * scaled[i].dot(&scaled[j]).powi(2);
            }
            kkt[(i, i)] += RIDGE;
            kkt[(p, i)] = 1.0;
            kkt[(i, p)] = 1.0;
            for k in 0..n {
                kkt[(p + 1 + k, i)] = scaled[i][k];
                kkt[(i, p + 1 + k)] = scaled[i][k];
            }
        }
        // Linear poisedness: X must have full row rank n+1.
        let x = kkt.view((p, 0), (n + 1, p)).into_owned();
        let sv = x.singular_values();
        let (smin, smax) = sv
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
        if smin.is_nan() || smin <= 1e-8 * smax {
            return None;
        }
        let inverse = kkt.try_inverse()?;
        if inverse.iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(Interpolation {
            offsets,
            sigma,
            inverse,
        })
    }

    pub fn len(&self) -> usize {
        self.offsets.len()
    }

    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }

    pub fn dim(&self) -> usize {
        self.offsets[0].len()
    }

    /// Largest distance of a point from the centre.
    pub fn radius(&self) -> f64 {
        self.sigma
    }

    /// The least-‖H − H₀‖_F interpolant of `values` (one per point).
    pub fn fit(&self, values: &[f64], prior: &DMatrix<f64>) -> Quadratic {
        let residual: Vec<f64> = self
            .offsets
            .iter()
            .zip(values)
            .map(|(s, f)| f - 0.5 * s.dot(&(prior * s)))
            .collect();
        self.solve(&residual, prior.clone())
    }

    /// Lagrange function ℓ_j (ℓ_j(s_i) = δ_ij, least ‖H‖_F).
    pub fn lagrange(&self, j: usize) -> Quadratic {
        let n = self.dim();
        let mut e = vec![0.0; self.len()];
        e[j] = 1.0;
        self.solve(&e, DMatrix::zeros(n, n))
    }

    fn solve(&self, residual: &[f64], prior: DMatrix<f64>) -> Quadratic {
        let p = self.len();
        let n = self.dim();
        let mut rhs = DVector::zeros(p + n + 1);
        rhs.rows_mut(0, p).copy_from_slice(residual);
        let sol = &self.inverse * rhs;
        let mut h = prior;
        // D = Σ λ_j ŝ_j ŝ_jᵀ / σ² = Σ λ_j s_j s_jᵀ / σ⁴.
        let s4 = self.sigma.powi(4);
        for (j, s) in self.offsets.iter().enumerate() {
            h += (sol[j] / s4) * (s * s.transpose());
        }
        Quadratic {
            c: sol[p],
            g: sol.rows(p + 1, n) / self.sigma,
            h: 0.5 * (&h + h.transpose()),
        }
    }

    /// Approximate Λ-poisedness in the trust region: for each ℓ_j the
    /// largest |ℓ_j(d)| over candidate steps (±Δ along ∇ℓ_j(0), along the
    /// coordinate axes, and ℓ_j's stationary point along ∇ℓ_j), each kept
    /// inside the box `lo ≤ d ≤ hi`, as in Powell's cheap alternative to
    /// maximising |ℓ_j| on the ball. Returns (Λ_j, argmax d) per point.
    pub fn poisedness(
        &self,
        delta: f64,
        lo: &DVector<f64>,
        hi: &DVector<f64>,
    ) -> Vec<(f64, DVector<f64>)> {
        let n = self.dim();
        (0..self.len())
            .map(|j| {
                let l = self.lagrange(j);
                let gn = l.g.norm();
                let mut cands: Vec<DVector<f64>> = Vec::with_capacity(2 * n + 3);
                if gn > 0.0 {
                    let u = &l.g / gn;
                    cands.push(&u * delta);
                    cands.push(&u * -delta);
                    let curv = u.dot(&(&l.h * &u));
                    if curv != 0.0 {
                        let t = -gn / curv;
                        if t.abs() < delta {
                            cands.push(&u * t);
                        }
                    }
                }
                for i in 0..n {
                    let mut e = DVector::zeros(n);
                    e[i] = delta;
                    cands.push(e.clone());
                    cands.push(-e);
                }
                let cands: Vec<DVector<f64>> = cands
                    .into_iter()
                    .map(|d| d.zip_zip_map(lo, hi, |v, a, b| v.clamp(a, b)))
                    .collect();
                argmin(&cands, |d| Some(-l.value(d).abs()))
                    .map_or((0.0, DVector::zeros(n)), |(i, v)| (-v, cands[i].clone()))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_quadratic_is_reproduced() {
        // f = 1 + 2a − b + a² + ab + 3b² from 6 poised points.
        let f = |s: &DVector<f64>| {
            1.0 + 2.0 * s[0] - s[1] + s[0] * s[0] + s[0] * s[1] + 3.0 * s[1] * s[1]
        };
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [-1.0, 0.0],
            [0.0, -1.0],
            [1.0, 1.0],
        ];
        let offsets: Vec<DVector<f64>> = pts.iter().map(|p| DVector::from_row_slice(p)).collect();
        let values: Vec<f64> = offsets.iter().map(f).collect();
        let set = Interpolation::new(offsets).expect("poised");
        let q = set.fit(&values, &DMatrix::zeros(2, 2));
        let t = DVector::from_row_slice(&[0.3, -0.7]);
        assert!((q.value(&t) - f(&t)).abs() < 1e-6);
        assert!((q.h[(0, 1)] - 1.0).abs() < 1e-6);
    }
}
