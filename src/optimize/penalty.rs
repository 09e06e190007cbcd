//! The exact-penalty merit used by the direct-search methods.
//!
//! Minimisation form, with F = −f the objective to minimise:
//!
//! φ_μ(x) = F(x) + μ · Σᵢ max(0, −gᵢ(x)),
//!
//! the l1 exact penalty: for μ larger than every Lagrange multiplier, a
//! strict local minimiser of the constrained problem is one of φ_μ
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Thm 17.3).
//! Failed evaluations get the finite cost [`FAILURE_COST`]; all costs are
//! clamped to ±[`COST_CAP`], so the argmin solvers always see finite,
//! non-NaN numbers (infinite costs hang argmin's Nelder–Mead, NaN makes it
//! error out; argmin issues #600/#601).

use super::failure::Failure;
use super::problem::Evaluation;

/// Cost of a failed evaluation (above every capped cost).
pub const FAILURE_COST: f64 = 1e15;
/// Magnitude cap of finite costs.
pub const COST_CAP: f64 = 1e14;

/// The l1 exact penalty φ_μ.
#[derive(Clone, Copy, Debug)]
pub struct Penalty {
    pub mu: f64,
}

impl Penalty {
    /// Σᵢ max(0, −gᵢ).
    pub fn l1_violation(e: &Evaluation) -> f64 {
        e.constraints.iter().map(|g| (-g).max(0.0)).sum()
    }

    /// φ_μ of an outcome (finite, see module docs).
    pub fn cost(&self, outcome: &Result<Evaluation, Failure>) -> f64 {
        match outcome {
            Ok(e) => {
                let c = -e.objective + self.mu * Self::l1_violation(e);
                if c.is_nan() {
                    FAILURE_COST
                } else {
                    c.clamp(-COST_CAP, COST_CAP)
                }
            }
            Err(_) => FAILURE_COST,
        }
    }
}
