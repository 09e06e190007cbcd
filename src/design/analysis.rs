//! What a designer needs to know about an optimum besides its value: which
//! variables sit on a bound of the box, which constraints are active, and
//! how sensitive PL is to each variable.
//!
//! **Bounds.** Variable i is on a bound when its normalised coordinate is
//! within [`ON_BOUND`] of 0 or 1; the optimum may then lie outside the box,
//! and widening that bound is suggested.
//!
//! **Active constraints.** Constraint g (normalised by its limit, see
//! [`Constraint`](super::Constraint)) is active when |g| ≤ [`ACTIVE`].
//!
//! **Sensitivity.** By two extra simulations per variable (not counted in
//! the optimizer's budget), at v·(1 ± 0.1) cut to the box with the other
//! variables fixed: ΔPL₊ = PL(1.1 v) − PL(v) and ΔPL₋ = PL(0.9 v) − PL(v),
//! with the lift constraint's value there, so the user sees which spring
//! needs a tight tolerance and whether a 10 % error breaks the constraint.
//! On a bound (within [`ON_BOUND`], as for the bound report) the step out
//! of the box is 0, not simulated, and reported as such. A step
//! that keeps every constraint and raises PL ([`Sensitivity::better_steps`])
//! shows the reported point is no local optimum: the optimizer stopped short.

use rayon::prelude::*;
use serde::Serialize;

use super::WingDesign;
use crate::optimize::{ConstrainedProblem, Evaluation};

/// Distance (normalised) to a bound that counts as on it.
pub const ON_BOUND: f64 = 1e-3;
/// |g| below this counts as an active constraint.
pub const ACTIVE: f64 = 1e-3;
/// The relative change of the sensitivity study.
pub const STEP: f64 = 0.1;

/// A variable on a bound of the box.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OnBound {
    pub variable: &'static str,
    /// "min" or "max".
    pub side: &'static str,
    pub value: f64,
    pub suggestion: String,
}

/// ΔPL for a ±10 % change of one variable.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    pub variable: &'static str,
    pub value: f64,
    /// PL(1.1 v) − PL(v) (None when the simulation failed).
    pub delta_pl_up: Option<f64>,
    /// PL(0.9 v) − PL(v).
    pub delta_pl_down: Option<f64>,
    /// Smallest constraint value g at 1.1 v and 0.9 v (< 0: infeasible;
    /// None with a ΔPL of 0: no step, the variable is on that bound).
    pub min_constraint_up: Option<f64>,
    pub min_constraint_down: Option<f64>,
}

/// A ±10 % step of one variable that keeps every constraint and raises PL.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BetterStep {
    pub variable: &'static str,
    /// The factor on the variable: 1.1 or 0.9 (the step cut to the box,
    /// as the sensitivity study cuts it).
    pub factor: f64,
    /// PL there minus PL at the reported point (> 0).
    pub delta_pl: f64,
}

impl Sensitivity {
    /// The steps of this study that are feasible and better than the point.
    pub fn better_steps(&self) -> Vec<BetterStep> {
        [
            (1.0 + STEP, self.delta_pl_up, self.min_constraint_up),
            (1.0 - STEP, self.delta_pl_down, self.min_constraint_down),
        ]
        .into_iter()
        .filter_map(|(factor, d, g)| match (d, g) {
            (Some(d), Some(g)) if d > 0.0 && g >= 0.0 => Some(BetterStep {
                variable: self.variable,
                factor,
                delta_pl: d,
            }),
            _ => None,
        })
        .collect()
    }
}

impl WingDesign {
    /// The variables of normalised `x` that sit on a bound.
    pub fn on_bounds(&self, x: &[f64]) -> Vec<OnBound> {
        self.variables()
            .iter()
            .zip(x)
            .filter_map(|((var, spec), &u)| {
                let (side, value, verb) = if u <= ON_BOUND {
                    ("min", spec.min, "lower")
                } else if u >= 1.0 - ON_BOUND {
                    ("max", spec.max, "raise")
                } else {
                    return None;
                };
                Some(OnBound {
                    variable: var.key(),
                    side,
                    value,
                    suggestion: format!(
                        "{verb} optimize.variables.{}.{side} (now {value:e}): the optimum may lie beyond it",
                        var.key()
                    ),
                })
            })
            .collect()
    }

    /// Names of the constraints active in `e`.
    pub fn active_constraints(&self, e: &Evaluation) -> Vec<&'static str> {
        self.constraints()
            .iter()
            .zip(&e.constraints)
            .filter(|(_, g)| g.abs() <= ACTIVE)
            .map(|(c, _)| c.name())
            .collect()
    }

    /// ΔPL per ±10 % of each variable at normalised `x` with objective
    /// `pl` (2n simulations, in parallel).
    pub fn sensitivity(&self, x: &[f64], pl: f64) -> Vec<Sensitivity> {
        let physical = self.to_physical(x);
        // The step cut to the box; None when that leaves less than ON_BOUND
        // of it (the variable is on that bound, as `on_bounds` says): a
        // step of ~0 would only measure the last digits of PL.
        let moved = |i: usize, factor: f64| -> Option<Vec<f64>> {
            let (_, spec) = &self.variables()[i];
            let mut y = x.to_vec();
            y[i] = spec
                .to_unit((physical[i] * factor).clamp(spec.min, spec.max))
                .clamp(0.0, 1.0);
            ((y[i] - x[i]).abs() > ON_BOUND).then_some(y)
        };
        let n = x.len();
        let points: Vec<Option<Vec<f64>>> = (0..n)
            .flat_map(|i| [moved(i, 1.0 + STEP), moved(i, 1.0 - STEP)])
            .collect();
        let outcomes: Vec<Option<Evaluation>> = points
            .par_iter()
            .map(|y| self.evaluate(y.as_ref()?).ok())
            .collect();
        let delta = |k: usize| -> (Option<f64>, Option<f64>) {
            if points[k].is_none() {
                return (Some(0.0), None); // no step out of the box
            }
            let e = outcomes[k].as_ref();
            (
                e.map(|e| e.objective - pl),
                e.map(|e| e.constraints.iter().copied().fold(f64::INFINITY, f64::min)),
            )
        };
        (0..n)
            .map(|i| {
                let (up, gu) = delta(2 * i);
                let (down, gd) = delta(2 * i + 1);
                Sensitivity {
                    variable: self.variables()[i].0.key(),
                    value: physical[i],
                    delta_pl_up: up,
                    delta_pl_down: down,
                    min_constraint_up: gu,
                    min_constraint_down: gd,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn better_steps_are_the_feasible_improvements() {
        // The RoboBee file's surrogate optimum (60 simulations): 0.9 × the
        // amplitude kept both constraints and raised PL by 0.00658 N/W.
        let s = Sensitivity {
            variable: "amplitude_deg",
            value: 41.259,
            delta_pl_up: Some(-0.01787),
            delta_pl_down: Some(0.00658),
            min_constraint_up: Some(0.236),
            min_constraint_down: Some(0.183),
        };
        assert_eq!(
            s.better_steps(),
            vec![BetterStep {
                variable: "amplitude_deg",
                factor: 1.0 - STEP,
                delta_pl: 0.00658
            }]
        );
        // Infeasible, no better, failed, or out of the box (0, no g): none.
        let none = [
            (Some(0.002), Some(-0.505)),
            (Some(-0.001), Some(0.2)),
            (None, None),
            (Some(0.0), None),
        ];
        for (d, g) in none {
            let s = Sensitivity {
                delta_pl_up: d,
                min_constraint_up: g,
                delta_pl_down: d,
                min_constraint_down: g,
                ..s.clone()
            };
            assert!(s.better_steps().is_empty(), "{d:?}, {g:?}");
        }
    }
}
