//! The first-order (Karush–Kuhn–Tucker) optimality test of a point.
//!
//! In the unit box u ∈ [0, 1]ⁿ and the minimisation form F = −f, a point
//! with multipliers λ ≥ 0 of the constraints gᵢ ≥ 0 is first-order optimal
//! when
//!
//! - **stationarity**: r = ∇F − Σᵢ λᵢ∇gᵢ vanishes in every free
//!   coordinate, is ≥ 0 where uⱼ sits on its lower bound and ≤ 0 where it
//!   sits on its upper bound (the bounds' multipliers take up the rest);
//! - **complementarity**: λᵢ gᵢ = 0;
//! - **feasibility**: gᵢ ≥ 0.
//!
//! The residuals are the largest violations of each, the first two divided
//! by 1 + |F| (so they are relative where |F| is large, absolute where it
//! is small), the last in the constraints' own (for the wing: normalised)
//! units.

use nalgebra::DVector;
use serde::Serialize;

/// A coordinate this close to a bound of the unit box is on it.
pub const ON_BOUND: f64 = 1e-9;

/// The KKT residuals and multipliers at one evaluated point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Kkt {
    /// History index of the point.
    pub index: usize,
    /// Largest projected |∇F − Σ λᵢ∇gᵢ| (unit box) over 1 + |F|.
    pub stationarity: f64,
    /// Largest |λᵢ gᵢ| over 1 + |F|.
    pub complementarity: f64,
    /// Largest constraint violation max(0, −gᵢ).
    pub feasibility: f64,
    /// λᵢ ≥ 0 of every constraint (0 for an inactive one), in the
    /// problem's order: −λᵢ is the derivative of the optimal objective f*
    /// in a shift of gᵢ's right-hand side (gᵢ ≥ δ).
    pub multipliers: Vec<f64>,
}

impl Kkt {
    /// The test at a point u of the unit box with objective F = −f, its
    /// gradient `df` = ∇F, constraint values `g`, their gradients `dg` (all
    /// in unit coordinates) and multipliers `lambda`.
    pub fn at(
        index: usize,
        u: &DVector<f64>,
        (f, df): (f64, &DVector<f64>),
        (g, dg): (&[f64], &[DVector<f64>]),
        lambda: &[f64],
    ) -> Kkt {
        let mut r = df.clone();
        for (l, a) in lambda.iter().zip(dg) {
            r -= *l * a;
        }
        let projected = r.iter().zip(u.iter()).map(|(&rj, &uj)| {
            if uj <= ON_BOUND {
                (-rj).max(0.0)
            } else if uj >= 1.0 - ON_BOUND {
                rj.max(0.0)
            } else {
                rj.abs()
            }
        });
        let scale = 1.0 + f.abs();
        let largest = |it: &mut dyn Iterator<Item = f64>| it.fold(0.0_f64, f64::max);
        Kkt {
            index,
            stationarity: largest(&mut projected.into_iter()) / scale,
            complementarity: largest(&mut lambda.iter().zip(g).map(|(l, c)| (l * c).abs())) / scale,
            feasibility: largest(&mut g.iter().map(|c| (-c).max(0.0))),
            multipliers: lambda.to_vec(),
        }
    }

    /// The largest of the three residuals.
    pub fn residual(&self) -> f64 {
        self.stationarity.max(self.complementarity).max(self.feasibility)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min x₁ + x₂ on the unit box with g = x₁ − 0.5 ≥ 0: at (0.5, 0) the
    /// multiplier λ = 1 makes it stationary (x₂ on its lower bound takes
    /// the rest); λ = 0.5 leaves 0.5 of ∇F, over 1 + |F| = 1.5.
    #[test]
    fn stationarity_projects_on_the_bounds() {
        let u = DVector::from_vec(vec![0.5, 0.0]);
        let df = DVector::from_vec(vec![1.0, 1.0]);
        let dg = [DVector::from_vec(vec![1.0, 0.0])];
        let k = Kkt::at(3, &u, (0.5, &df), (&[0.0], &dg), &[1.0]);
        assert_eq!((k.stationarity, k.complementarity, k.feasibility), (0.0, 0.0, 0.0));
        let k = Kkt::at(3, &u, (0.5, &df), (&[0.0], &dg), &[0.5]);
        assert!((k.stationarity - 0.5 / 1.5).abs() < 1e-15);
        let k = Kkt::at(3, &u, (0.5, &df), (&[-0.1], &dg), &[1.0]);
        assert!((k.feasibility - 0.1).abs() < 1e-15);
        assert!((k.residual() - 0.1).abs() < 1e-15);
    }
}
