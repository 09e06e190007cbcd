//! The design problem's gradients in the optimizer's unit box: the exact
//! orbit derivatives of [`super::gradient`] through the chain rule of each
//! variable's map (docs/numerics.md, *Design gradients*).
//!
//! A variable p on [min, max] maps u ∈ [0, 1] linearly, dp/du = max − min,
//! or logarithmically, dp/du = p ln(max/min). The objective PL = L̄/P
//! (P the power in PL) and the constraints that are cycle quantities — lift
//! (g = L̄/L_min − 1), power, peak driver torque and peak driver power
//! (g = 1 − q/limit) — get their exact rows; the pitch and tip-bending
//! amplitudes and the Floquet modulus get none (`None`: the method
//! differences them).

use super::gradient::{orbit_gradient, simulate_with_gradient, Gradient, Quantities};
use super::problem::{Constraint, EvalError, WingDesign};
use super::spec::{PowerMeasure, Scale};
use crate::optimize::Gradients;
use crate::physics::model::Model;
use crate::simulate::SimError;

/// One quantity of [`Quantities`].
type Pick = fn(&Quantities) -> f64;

impl WingDesign {
    /// The exact gradients at `x` (unit box): from the evaluation's own
    /// final cycle when it is still kept, else from a fresh simulation
    /// (the same cycle: [`crate::simulate::simulate`] is deterministic).
    pub fn unit_gradient(&self, x: &[f64]) -> Result<Gradients, EvalError> {
        let params = self.params_at(x);
        let vars: Vec<_> = self.variables().iter().map(|(v, _)| *v).collect();
        let g = match (self.result_at(x), self.march_at(x)) {
            (Some(r), Some(march)) => {
                let model = Model::new(&params).map_err(|e| EvalError::Simulation(SimError::from(e)))?;
                orbit_gradient(&model, r.stats.steps_per_cycle, &r.periodic_state, Some(&march), &vars)?
            }
            _ => simulate_with_gradient(&params, &vars)?.1,
        };
        Ok(self.chain(x, &g))
    }

    /// The rows of `g` (field units) in the unit box.
    fn chain(&self, x: &[f64], g: &Gradient) -> Gradients {
        let per_unit: Vec<f64> = self
            .variables()
            .iter()
            .zip(x)
            .map(|((_, v), &u)| match v.scale {
                Scale::Linear => v.max - v.min,
                Scale::Log => v.at_unit(u) * (v.max / v.min).ln(),
            })
            .collect();
        let row = |q: Pick, factor: f64| -> Vec<f64> {
            g.derivatives
                .iter()
                .zip(&per_unit)
                .map(|((_, d), w)| factor * q(d) * w)
                .collect()
        };
        let (pl, power): (Pick, Pick) = match self.power() {
            PowerMeasure::Net => (|q| q.lift_per_power_n_per_w, |q| q.mean_power_w),
            PowerMeasure::Positive => (
                |q| q.lift_per_positive_power_n_per_w,
                |q| q.mean_positive_power_w,
            ),
        };
        let constraints = self
            .constraints()
            .iter()
            .map(|c| match *c {
                Constraint::MinLiftN(l) => Some(row(|q| q.mean_lift_n, 1.0 / l)),
                Constraint::MaxPowerW(l) => Some(row(power, -1.0 / l)),
                Constraint::MaxDriverTorqueNm(l) => Some(row(|q| q.peak_driver_torque_nm, -1.0 / l)),
                Constraint::MaxDriverPowerW(l) => Some(row(|q| q.peak_driver_power_w, -1.0 / l)),
                Constraint::MaxPitchAmplitudeDeg(_)
                | Constraint::MaxTipBendingDeg(_)
                | Constraint::MaxFloquetModulus(_) => None,
            })
            .collect();
        Gradients {
            objective: row(pl, 1.0),
            constraints,
        }
    }
}
