//! Anderson acceleration of a fixed-point iteration x = G(x) (Walker & Ni,
//! "Anderson acceleration for fixed-point iterations", SIAM J. Numer. Anal.
//! 49, 2011; the "type II" form). With residuals f_k = G(x_k) − x_k and the
//! last m differences ΔF, ΔG, the next iterate is
//!
//! x_{k+1} = G(x_k) − ΔG γ,   γ = argmin ‖f_k − ΔF γ‖₂.
//!
//! For a linear map this is GMRES on (I − G′) x = b: it converges in at most
//! dim + 1 iterations, also through modes that do not decay at all (the
//! undamped in-plane mode u, docs/model.md §5). If the residual grows by more than
//! `restart_growth` the memory is cleared and a plain step taken.

use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct Anderson {
    memory: usize,
    restart_growth: f64,
    prev: Option<(DVector<f64>, DVector<f64>)>, // (f_{k−1}, G(x_{k−1}))
    df: Vec<DVector<f64>>,
    dg: Vec<DVector<f64>>,
    last_norm: f64,
}

impl Anderson {
    pub fn new(memory: usize) -> Anderson {
        Anderson {
            memory,
            restart_growth: 1e9,
            prev: None,
            df: Vec::new(),
            dg: Vec::new(),
            last_norm: f64::INFINITY,
        }
    }

    /// Next iterate from x_k and g = G(x_k).
    pub fn next(&mut self, x: &DVector<f64>, g: &DVector<f64>) -> DVector<f64> {
        let f = g - x;
        let norm = f.norm();
        if norm > self.restart_growth * self.last_norm {
            self.df.clear();
            self.dg.clear();
            self.prev = None;
        }
        self.last_norm = norm;
        if let Some((fp, gp)) = self.prev.take() {
            self.df.push(&f - fp);
            self.dg.push(g - gp);
            if self.df.len() > self.memory {
                self.df.remove(0);
                self.dg.remove(0);
            }
        }
        self.prev = Some((f.clone(), g.clone()));
        if self.df.is_empty() {
            return g.clone();
        }
        let dfm = DMatrix::from_columns(&self.df);
        let dgm = DMatrix::from_columns(&self.dg);
        match crate::linalg::svd(&dfm).map(|s| s.solve(&f, 1e-12 * norm.max(f64::MIN_POSITIVE))) {
            Some(Ok(gamma)) if gamma.iter().all(|v| v.is_finite()) => g - dgm * gamma,
            _ => g.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear contraction with an undamped rotation block (multipliers on
    /// the unit circle, like the u mode) converges in ≤ dim + 2 iterations,
    /// where the plain iteration never would.
    #[test]
    fn converges_through_undamped_rotation() {
        let th: f64 = 2.1;
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                th.cos(),
                -th.sin(),
                0.0,
                0.0,
                th.sin(),
                th.cos(),
                0.0,
                0.0,
                0.0,
                0.0,
                0.9,
                0.05,
                0.0,
                0.0,
                0.0,
                -0.7,
            ],
        );
        let b = DVector::from_row_slice(&[1.0, -2.0, 0.5, 3.0]);
        let exact = (DMatrix::identity(4, 4) - &a).lu().solve(&b).unwrap();
        let mut acc = Anderson::new(6);
        let mut x = DVector::zeros(4);
        let mut it = 0;
        while (&x - &exact).norm() > 1e-10 {
            let g = &a * &x + &b;
            x = acc.next(&x, &g);
            it += 1;
            assert!(it <= 6, "not converged after {it}");
        }
    }
}
