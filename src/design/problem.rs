//! The wing design problem: maximise lift per power PL = L̄/P over the
//! `[optimize.variables]`, subject to the lift (and optional) constraints,
//! one [`simulate`] per evaluation.
//!
//! The optimizer sees normalised coordinates x ∈ [0, 1]ⁿ; each variable maps
//! x linearly or logarithmically onto its [min, max].

use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Mutex};

use serde::Serialize;

use super::spec::{
    DesignVariable, OptimizeSpec, PowerMeasure, UnresolvedVerdict, VariableSpec, Vehicle,
};
use crate::optimize::{ConstrainedProblem, Evaluation, Method, Settings};
use crate::params::{Params, ThoraxModel};
use crate::integrate::cycle::Marched;
use crate::simulate::{simulate, SimError, SimResult, Stability, TimeSeries};

/// Final cycles kept for the gradient, the most recent evaluations' (the
/// gradient of an older one simulates again).
const KEPT_MARCHES: usize = 16;

/// Why a design problem could not be set up (one line).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A field out of its range.
    #[error("{key} = {value}: {allowed}")]
    Invalid {
        /// The dotted key, e.g. `optimize.min_lift_n`.
        key: String,
        /// The value given.
        value: String,
        /// What is allowed, in words.
        allowed: String,
    },
    /// A missing section or a combination that cannot work.
    #[error("{0}")]
    Setup(String),
}

/// Why one design point could not be assessed (an infeasible point for the
/// optimizer, never a panic).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// A point with the wrong number of coordinates.
    #[error("expected {expected} variables, got {got}")]
    Dimension {
        /// The problem's number of design variables.
        expected: usize,
        /// The point's length.
        got: usize,
    },
    /// The simulation gave no result.
    #[error("{0}")]
    Simulation(#[from] SimError),
    /// The simulation ended without a periodic state.
    #[error("no periodic state after {cycles} cycles")]
    NotPeriodic {
        /// Cycles integrated.
        cycles: usize,
    },
    /// A result that failed a self-check (let through by
    /// `numerics.allow_suspect`): never a usable design point.
    #[error("suspect result: {0}")]
    Suspect(String),
    /// The mean power in PL is not positive.
    #[error("mean power {power:e} W is not positive: PL undefined")]
    PowerNotPositive {
        /// The mean power (W).
        power: f64,
    },
    /// PL is NaN or infinite.
    #[error("non-finite lift per power (lift {lift:e} N)")]
    NonFiniteObjective {
        /// The mean lift (N).
        lift: f64,
    },
    /// The exact gradient could not be formed at a periodic state.
    #[error("no gradient: {0}")]
    Gradient(#[from] super::gradient::GradientError),
    /// A driver-peak constraint on a result without its final cycle.
    #[error("constraint {constraint} has no value (no final cycle)")]
    NoFinalCycle {
        /// The constraint's key.
        constraint: &'static str,
    },
    /// `require_stable` on an orbit without Floquet multipliers.
    #[error("require_stable: no Floquet multipliers (the monodromy could not be decomposed)")]
    NoMultipliers,
    /// `require_stable` on a verdict whose margin stays within its error
    /// after the refinements, with `optimize.unresolved_verdict =
    /// "infeasible"`.
    #[error(
        "require_stable: verdict unresolved, largest |mu| {modulus:.4} ± {error:.2e} at {steps} steps per cycle (optimize.unresolved_verdict = \"infeasible\")"
    )]
    UnresolvedVerdict {
        /// The finest largest multiplier.
        modulus: f64,
        /// Its error estimate (NaN where a refinement failed before one).
        error: f64,
        /// The steps per cycle it was computed at.
        steps: usize,
    },
}

fn invalid(key: &str, value: impl ToString, allowed: impl ToString) -> DesignError {
    DesignError::Invalid {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

fn require_positive(key: &str, v: f64) -> Result<(), DesignError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be finite and > 0"))
    }
}

/// One inequality constraint g ≥ 0, normalised by its limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", content = "limit", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Constraint {
    /// L̄ ≥ limit: g = L̄/limit − 1.
    MinLiftN(f64),
    /// P ≤ limit (the power in PL): g = 1 − P/limit.
    MaxPowerW(f64),
    /// Pitch amplitude ≤ limit: g = 1 − α/limit.
    MaxPitchAmplitudeDeg(f64),
    /// Tip bending amplitude ≤ limit: g = 1 − ζ/limit.
    MaxTipBendingDeg(f64),
    /// Peak driver torque max |Q_φ(t)| ≤ limit: g = 1 − peak/limit.
    MaxDriverTorqueNm(f64),
    /// Peak driver power max P(t) ≤ limit: g = 1 − peak/limit.
    MaxDriverPowerW(f64),
    /// `require_stable`: the largest Floquet multiplier (in-plane pair
    /// excluded) ≤ limit = 1: g = 1 − |μ|max/limit (NaN, so infeasible,
    /// when the orbit has no multipliers or its verdict is unresolved).
    MaxFloquetModulus(f64),
}

/// What the actuator must supply over the final cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DriverPeaks {
    /// max |Q_φ(t)| (N·m).
    pub torque_nm: f64,
    /// max P(t) (W): the largest power the driver delivers.
    pub power_w: f64,
}

impl DriverPeaks {
    /// The peaks of a recorded cycle; `None` when it holds no samples.
    pub fn of(ts: &TimeSeries) -> Option<DriverPeaks> {
        let max = |x: &mut dyn Iterator<Item = f64>| {
            x.fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
        };
        Some(DriverPeaks {
            torque_nm: max(&mut ts.driver_torque_nm.iter().map(|q| q.abs()))?,
            power_w: max(&mut ts.power_w.iter().copied())?,
        })
    }
}

impl Constraint {
    /// The `[optimize]` key that sets it (and its history.csv column, `g_` + name).
    pub fn name(&self) -> &'static str {
        match self {
            Constraint::MinLiftN(_) => "min_lift_n",
            Constraint::MaxPowerW(_) => "max_power_w",
            Constraint::MaxPitchAmplitudeDeg(_) => "max_pitch_amplitude_deg",
            Constraint::MaxTipBendingDeg(_) => "max_tip_bending_deg",
            Constraint::MaxDriverTorqueNm(_) => "max_driver_torque_nm",
            Constraint::MaxDriverPowerW(_) => "max_driver_power_w",
            Constraint::MaxFloquetModulus(_) => "require_stable",
        }
    }

    /// The constraint's limit (N, W, degrees, N·m, or 1 for the Floquet modulus).
    pub fn limit(&self) -> f64 {
        match *self {
            Constraint::MinLiftN(l)
            | Constraint::MaxPowerW(l)
            | Constraint::MaxPitchAmplitudeDeg(l)
            | Constraint::MaxTipBendingDeg(l)
            | Constraint::MaxDriverTorqueNm(l)
            | Constraint::MaxDriverPowerW(l)
            | Constraint::MaxFloquetModulus(l) => l,
        }
    }

    /// g(result) with `power` the power in PL; NaN for a driver-peak
    /// constraint when `r` carries no final cycle.
    pub fn value(&self, r: &SimResult, power: f64) -> f64 {
        let peaks = || DriverPeaks::of(&r.final_cycle);
        match *self {
            Constraint::MinLiftN(l) => r.mean_lift_n / l - 1.0,
            Constraint::MaxPowerW(l) => 1.0 - power / l,
            Constraint::MaxPitchAmplitudeDeg(l) => 1.0 - r.amplitude_deg.alpha / l,
            Constraint::MaxTipBendingDeg(l) => 1.0 - r.amplitude_deg.tip_bending / l,
            Constraint::MaxDriverTorqueNm(l) => peaks().map_or(f64::NAN, |p| 1.0 - p.torque_nm / l),
            Constraint::MaxDriverPowerW(l) => peaks().map_or(f64::NAN, |p| 1.0 - p.power_w / l),
            // An unresolved verdict (its margin within its error after
            // the refinements, `simulate::refine_verdict`) has no value
            // here: [`WingDesign::assess`] applies `optimize.unresolved_verdict`.
            Constraint::MaxFloquetModulus(_) if !r.stability.resolved => f64::NAN,
            Constraint::MaxFloquetModulus(l) => 1.0 - r.stability.max_floquet_modulus / l,
        }
    }
}

/// Optimizer choices from the file, overridden by the command line.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RunChoice {
    /// `None` for the optimizer's default.
    pub method: Option<Method>,
    /// Simulation budget ≥ 1; `None` for the optimizer's default.
    pub budget: Option<usize>,
    /// Seed of the stochastic optimizers; `None` for the default.
    pub seed: Option<u64>,
}

impl RunChoice {
    /// The run settings of `design` with these choices: the optimizer's
    /// defaults, started from the variables' `start` values.
    pub fn settings(&self, design: &WingDesign) -> Settings {
        let mut settings = Settings {
            start: design.start(),
            ..Settings::default()
        };
        if let Some(m) = self.method {
            settings.method = m;
        }
        if let Some(b) = self.budget {
            settings.budget = b;
        }
        if let Some(s) = self.seed {
            settings.seed = s;
        }
        settings
    }

    /// `cli` values win over the file's; checks the budget.
    pub fn resolve(spec: Option<&OptimizeSpec>, cli: &RunChoice) -> Result<RunChoice, DesignError> {
        let method = cli.method.or(spec.and_then(|s| s.method));
        let (budget_key, budget) = match cli.budget {
            Some(b) => ("--budget", Some(b)),
            None => ("optimize.budget", spec.and_then(|s| s.budget)),
        };
        if budget == Some(0) {
            return Err(invalid(budget_key, 0, format!("must be {}", super::BUDGET_RULE)));
        }
        Ok(RunChoice {
            method,
            budget,
            seed: cli.seed.or(spec.and_then(|s| s.seed)),
        })
    }
}

/// The wing design problem over a base problem's parameters.
#[derive(Debug)]
pub struct WingDesign {
    base: Params,
    variables: Vec<(DesignVariable, VariableSpec)>,
    power: PowerMeasure,
    constraints: Vec<Constraint>,
    unresolved: UnresolvedVerdict,
    /// Results by the bits of x (final cycles dropped), for the outputs.
    results: Mutex<HashMap<Vec<u64>, SimResult>>,
    /// The final cycles of the latest evaluations, by the bits of x.
    marches: Mutex<VecDeque<(Vec<u64>, Arc<Marched>)>>,
    /// What was changed from the file to make the problem well posed
    /// (one line each, for stderr).
    notices: Vec<String>,
}

impl WingDesign {
    /// The design problem over `params` described by `spec` (the
    /// `[optimize]` section) and, when given, `vehicle` (whose weight sets
    /// the lift constraint); `min_lift_n` (from `--min-lift`) replaces the
    /// lift constraint of either.
    pub fn new(
        params: &Params,
        spec: &OptimizeSpec,
        vehicle: Option<&Vehicle>,
        min_lift_n: Option<f64>,
    ) -> Result<Self, DesignError> {
        let base = params.clone();
        if spec.variables.is_empty() {
            return Err(invalid(
                "optimize.variables",
                "{}",
                "needs at least one of k_alpha_nm_per_rad, k_phi_nm_per_rad, amplitude_deg, frequency_hz",
            ));
        }
        if let Some(v) = vehicle {
            v.check()
                .map_err(|(key, value, allowed)| invalid(key, value, allowed))?;
        }
        let mut notices = Vec::new();
        let mut variables = Vec::new();
        for (&var, v) in &spec.variables {
            if var == DesignVariable::KPhi && base.thorax.model == ThoraxModel::Rigid {
                notices.push(format!(
                    "note: thorax.model = \"rigid\" has no k_phi: optimize.variables.{} dropped from the design variables",
                    var.key()
                ));
                continue;
            }
            check_variable(&base, var, v)?;
            variables.push((var, v.clone()));
        }
        if variables.is_empty() {
            return Err(invalid(
                "optimize.variables",
                "{}",
                "needs at least one variable besides k_phi_nm_per_rad for the rigid thorax",
            ));
        }
        let lift = match (min_lift_n, spec.min_lift_n, vehicle) {
            (Some(l), _, _) => {
                require_positive("--min-lift", l)?;
                l
            }
            (None, Some(l), Some(_)) => {
                return Err(invalid(
                    "optimize.min_lift_n",
                    l,
                    "give either optimize.min_lift_n or a [vehicle] section, not both",
                ))
            }
            (None, Some(l), None) => {
                require_positive("optimize.min_lift_n", l)?;
                l
            }
            (None, None, Some(v)) => v.min_lift_n(),
            (None, None, None) => return Err(DesignError::Setup(
                "no lift constraint: set optimize.min_lift_n, a [vehicle] section, or --min-lift"
                    .to_string(),
            )),
        };
        let mut constraints = vec![Constraint::MinLiftN(lift)];
        for (key, limit, make) in [
            (
                "optimize.max_power_w",
                spec.max_power_w,
                Constraint::MaxPowerW as fn(f64) -> _,
            ),
            (
                "optimize.max_pitch_amplitude_deg",
                spec.max_pitch_amplitude_deg,
                Constraint::MaxPitchAmplitudeDeg,
            ),
            (
                "optimize.max_tip_bending_deg",
                spec.max_tip_bending_deg,
                Constraint::MaxTipBendingDeg,
            ),
            (
                "optimize.max_driver_torque_nm",
                spec.max_driver_torque_nm,
                Constraint::MaxDriverTorqueNm,
            ),
            (
                "optimize.max_driver_power_w",
                spec.max_driver_power_w,
                Constraint::MaxDriverPowerW,
            ),
        ] {
            if let Some(l) = limit {
                require_positive(key, l)?;
                constraints.push(make(l));
            }
        }
        if spec.require_stable {
            constraints.push(Constraint::MaxFloquetModulus(1.0));
        }
        Ok(WingDesign {
            base,
            variables,
            power: spec.power,
            constraints,
            unresolved: spec.unresolved_verdict,
            results: Mutex::new(HashMap::new()),
            marches: Mutex::new(VecDeque::new()),
            notices,
        })
    }

    /// The design variables with their boxes, in coordinate order.
    pub fn variables(&self) -> &[(DesignVariable, VariableSpec)] {
        &self.variables
    }

    /// The constraints, in the order of the evaluation's values.
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// Which mean power divides the lift in PL.
    pub fn power(&self) -> PowerMeasure {
        self.power
    }

    /// One-line notices about changes made to the file's problem (e.g. k_phi
    /// dropped for the rigid thorax), for stderr.
    pub fn notices(&self) -> &[String] {
        &self.notices
    }

    /// Physical variable values at normalised `x`.
    pub fn to_physical(&self, x: &[f64]) -> Vec<f64> {
        self.variables
            .iter()
            .zip(x)
            .map(|((_, v), &u)| v.at_unit(u))
            .collect()
    }

    /// The base parameters with the variables set from normalised `x`.
    pub fn params_at(&self, x: &[f64]) -> Params {
        let mut p = self.base.clone();
        for ((var, _), value) in self.variables.iter().zip(self.to_physical(x)) {
            var.set(&mut p, value);
        }
        p
    }

    /// Normalised start point when any variable gives `start`; the others
    /// start at the base problem's value (or mid-box when that lies outside).
    pub fn start(&self) -> Option<Vec<f64>> {
        self.variables
            .iter()
            .any(|(_, v)| v.start.is_some())
            .then(|| {
                self.variables
                    .iter()
                    .map(|(var, v)| {
                        let u = v.to_unit(v.start.unwrap_or_else(|| var.get(&self.base)));
                        if (0.0..=1.0).contains(&u) {
                            u
                        } else {
                            0.5
                        }
                    })
                    .collect()
            })
    }

    /// The power in PL for `r`.
    pub fn power_of(&self, r: &SimResult) -> f64 {
        match self.power {
            PowerMeasure::Net => r.mean_power_w,
            PowerMeasure::Positive => r.mean_positive_power_w,
        }
    }

    /// The simulation result of an evaluated point (without its final cycle).
    pub fn result_at(&self, x: &[f64]) -> Option<SimResult> {
        self.lock().get(&key(x)).cloned()
    }

    /// Files the result of an evaluation made by an earlier run (`--resume`),
    /// as if `x` had been evaluated here.
    pub fn remember(&self, x: &[f64], result: SimResult) {
        self.lock().insert(key(x), result);
    }

    /// The final cycle of a recent evaluation at `x`.
    pub(crate) fn march_at(&self, x: &[f64]) -> Option<Arc<Marched>> {
        let k = key(x);
        let kept = self.marches.lock().unwrap_or_else(|e| e.into_inner());
        kept.iter().find(|(q, _)| *q == k).map(|(_, m)| m.clone())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<Vec<u64>, SimResult>> {
        self.results.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Objective and constraints from one result, or why it is unusable.
    pub fn assess(&self, r: &SimResult) -> Result<Evaluation, EvalError> {
        if !r.converged {
            return Err(EvalError::NotPeriodic { cycles: r.cycles });
        }
        if let Some(v) = r.suspect.first() {
            return Err(EvalError::Suspect(v.to_string()));
        }
        let power = self.power_of(r);
        if !(power.is_finite() && power > 0.0) {
            return Err(EvalError::PowerNotPositive { power });
        }
        let objective = r.mean_lift_n / power;
        if !objective.is_finite() {
            return Err(EvalError::NonFiniteObjective {
                lift: r.mean_lift_n,
            });
        }
        let mut constraints = Vec::with_capacity(self.constraints.len());
        for c in &self.constraints {
            let g = match *c {
                Constraint::MaxFloquetModulus(l) => self.stability_value(&r.stability, l)?,
                _ => c.value(r, power),
            };
            if !g.is_finite() {
                return Err(EvalError::NoFinalCycle { constraint: c.name() });
            }
            constraints.push(g);
        }
        Ok(Evaluation {
            objective,
            constraints,
        })
    }
}

impl WingDesign {
    /// `require_stable`'s g = 1 − |μ|max/limit, with an unresolved verdict
    /// taken as `optimize.unresolved_verdict` says.
    fn stability_value(&self, s: &Stability, limit: f64) -> Result<f64, EvalError> {
        let modulus = s.max_floquet_modulus;
        if s.multipliers.is_empty() || !modulus.is_finite() {
            return Err(EvalError::NoMultipliers);
        }
        let g = 1.0 - modulus / limit;
        match self.unresolved {
            _ if s.resolved => Ok(g),
            UnresolvedVerdict::Infeasible => Err(EvalError::UnresolvedVerdict {
                modulus,
                error: s.modulus_error.unwrap_or(f64::NAN),
                steps: s.verdict_steps,
            }),
            UnresolvedVerdict::Finest => Ok(g),
            UnresolvedVerdict::Stable => Ok(g.max(0.0)),
        }
    }
}

fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Bounds, scale, start, and model validity at both ends of one variable.
fn check_variable(base: &Params, var: DesignVariable, v: &VariableSpec) -> Result<(), DesignError> {
    let at = |what: &str| format!("optimize.variables.{}.{what}", var.key());
    if !v.min.is_finite() {
        return Err(invalid(&at("min"), v.min, "must be finite"));
    }
    if !(v.max.is_finite() && v.max > v.min) {
        return Err(invalid(
            &at("max"),
            v.max,
            format!("must be finite and > min = {}", v.min),
        ));
    }
    if v.scale == super::Scale::Log && v.min <= 0.0 {
        return Err(invalid(
            &at("min"),
            v.min,
            "must be > 0 for scale = \"log\"",
        ));
    }
    if let Some(s) = v.start {
        if !(v.min..=v.max).contains(&s) {
            return Err(invalid(
                &at("start"),
                s,
                format!("must lie in [min, max] = [{}, {}]", v.min, v.max),
            ));
        }
    }
    if var == DesignVariable::KPhi && base.thorax.model == ThoraxModel::Rigid {
        return Err(DesignError::Setup(format!(
            "optimize.variables.{}: needs thorax.model = \"compliant\" (the rigid thorax has no k_phi)",
            var.key()
        )));
    }
    for (what, value) in [("min", v.min), ("max", v.max)] {
        let mut p = base.clone();
        var.set(&mut p, value);
        p.validate()
            .map_err(|e| invalid(&at(what), value, format!("{} {}", e.field, e.allowed)))?;
    }
    Ok(())
}

impl ConstrainedProblem for WingDesign {
    type Error = EvalError;

    fn dimension(&self) -> usize {
        self.variables.len()
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; self.dimension()], vec![1.0; self.dimension()])
    }

    fn num_constraints(&self) -> usize {
        self.constraints.len()
    }

    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, EvalError> {
        if x.len() != self.dimension() {
            return Err(EvalError::Dimension {
                expected: self.dimension(),
                got: x.len(),
            });
        }
        let mut r = simulate(&self.params_at(x))?;
        let evaluation = self.assess(&r);
        r.final_cycle = TimeSeries::default();
        if let Some(m) = std::mem::take(&mut r.final_march).0 {
            let mut kept = self.marches.lock().unwrap_or_else(|e| e.into_inner());
            if kept.len() == KEPT_MARCHES {
                kept.pop_front();
            }
            kept.push_back((key(x), m));
        }
        self.lock().insert(key(x), r);
        evaluation
    }

    /// The exact gradients of PL and of the lift, power and driver-peak
    /// constraints ([`WingDesign::unit_gradient`]); the other constraints'
    /// rows are `None`.
    fn gradient(&self, x: &[f64]) -> Option<Result<crate::optimize::Gradients, EvalError>> {
        if x.len() != self.dimension() {
            return Some(Err(EvalError::Dimension {
                expected: self.dimension(),
                got: x.len(),
            }));
        }
        Some(self.unit_gradient(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{BEETLE_VALIDATION, HAWKMOTH_BENCHMARK};
    use crate::problem::{parse_overrides, ProblemFile};

    fn problem(text: &str, sets: &[&str]) -> ProblemFile {
        ProblemFile::from_toml(text, "t", &parse_overrides(sets).unwrap()).unwrap()
    }

    fn design_err(sets: &[&str]) -> String {
        problem(HAWKMOTH_BENCHMARK, sets)
            .design(None)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn benchmark_design_maps_the_box() {
        let d = problem(HAWKMOTH_BENCHMARK, &[]).design(None).unwrap();
        assert_eq!(d.dimension(), 3);
        assert_eq!(d.num_constraints(), 1);
        assert_eq!(d.constraints()[0], Constraint::MinLiftN(0.02));
        let names: Vec<_> = d.variables().iter().map(|(v, _)| v.key()).collect();
        assert_eq!(
            names,
            ["k_alpha_nm_per_rad", "k_phi_nm_per_rad", "amplitude_deg"]
        );
        let p = d.params_at(&[0.0, 1.0, 0.5]);
        assert!((p.hinge.k_alpha_nm_per_rad - 1e-4).abs() < 1e-15);
        assert!((p.thorax.k_phi_nm_per_rad - 0.3).abs() < 1e-12);
        assert!((p.drive.amplitude_deg - 55.0).abs() < 1e-12);
        assert_eq!(p.wing, d.base.wing);
        assert!(d.start().is_none());
    }

    #[test]
    fn start_fills_in_the_base_values() {
        let d = problem(
            HAWKMOTH_BENCHMARK,
            &["optimize.variables.amplitude_deg.start=55"],
        )
        .design(None)
        .unwrap();
        let s = d.start().unwrap();
        let phys = d.to_physical(&s);
        assert!((phys[0] - 5e-4).abs() < 1e-12, "base k_alpha");
        assert!((phys[1] - 3e-2).abs() < 1e-12, "base k_phi");
        assert!((phys[2] - 55.0).abs() < 1e-12);
    }

    #[test]
    fn bad_design_input_is_one_line() {
        for (sets, needle) in [
            (
                vec!["optimize.variables.amplitude_deg.min=90"],
                "optimize.variables.amplitude_deg.max = 80: must be finite and > min = 90",
            ),
            (
                vec!["optimize.variables.k_alpha_nm_per_rad.min=0"],
                "k_alpha_nm_per_rad.min = 0: must be > 0 for scale = \"log\"",
            ),
            (
                vec!["optimize.variables.amplitude_deg.start=10"],
                "amplitude_deg.start = 10: must lie in [min, max] = [30, 80]",
            ),
            (
                vec!["optimize.variables.amplitude_deg.max=200"],
                "amplitude_deg.max = 200: drive.amplitude_deg must lie in (0, 180]",
            ),
            (
                vec!["vehicle.mass_kg=0"],
                "vehicle.mass_kg = 0: must be finite and > 0",
            ),
            (
                vec!["optimize.min_lift_n=0"],
                "optimize.min_lift_n = 0: must be finite and > 0",
            ),
            (
                vec!["vehicle.mass_kg=0.004"],
                "give either optimize.min_lift_n or a [vehicle] section, not both",
            ),
            (vec!["optimize.max_power_w=-1"], "optimize.max_power_w = -1"),
        ] {
            let e = design_err(&sets);
            assert!(e.contains(needle), "{sets:?}: {e}");
            assert!(!e.contains('\n'));
        }
        let e = problem(BEETLE_VALIDATION, &[]).design(None).unwrap_err();
        assert!(e.to_string().contains("no [optimize] section"));
    }

    #[test]
    fn rigid_thorax_drops_k_phi_with_a_notice() {
        let d = problem(HAWKMOTH_BENCHMARK, &["thorax.model=rigid"])
            .design(None)
            .unwrap();
        let names: Vec<_> = d.variables().iter().map(|(v, _)| v.key()).collect();
        assert_eq!(names, ["k_alpha_nm_per_rad", "amplitude_deg"]);
        assert_eq!(d.notices().len(), 1);
        assert!(d.notices()[0].contains("optimize.variables.k_phi_nm_per_rad dropped"));
        assert!(problem(HAWKMOTH_BENCHMARK, &[])
            .design(None)
            .unwrap()
            .notices()
            .is_empty());
        // Only k_phi left: nothing to optimise.
        let mut p = problem(HAWKMOTH_BENCHMARK, &["thorax.model=rigid"]);
        if let Some(o) = p.optimize.as_mut() {
            o.variables.retain(|&v, _| v == DesignVariable::KPhi);
        }
        let e = p.design(None).unwrap_err().to_string();
        assert!(e.contains("besides k_phi_nm_per_rad"), "{e}");
    }

    #[test]
    fn driver_peak_constraints() {
        let d = problem(
            HAWKMOTH_BENCHMARK,
            &[
                "optimize.max_driver_torque_nm=4",
                "optimize.max_driver_power_w=2",
            ],
        )
        .design(None)
        .unwrap();
        assert_eq!(d.num_constraints(), 3);
        let mut r = crate::report::fixtures::tests::sample_result();
        // sample torque and power columns are 0, 1, 2, 3: peaks 3 and 3.
        let peaks = DriverPeaks::of(&r.final_cycle).unwrap();
        assert_eq!((peaks.torque_nm, peaks.power_w), (3.0, 3.0));
        r.final_cycle.driver_torque_nm[1] = -5.0;
        assert_eq!(DriverPeaks::of(&r.final_cycle).unwrap().torque_nm, 5.0);
        let e = d.assess(&r).unwrap();
        assert!((e.constraints[1] - (1.0 - 5.0 / 4.0)).abs() < 1e-12);
        assert!((e.constraints[2] - (1.0 - 3.0 / 2.0)).abs() < 1e-12);
        r.final_cycle = TimeSeries::default();
        assert_eq!(
            d.assess(&r).unwrap_err(),
            EvalError::NoFinalCycle {
                constraint: "max_driver_torque_nm"
            }
        );
    }

    #[test]
    fn stability_constraint() {
        let d = problem(HAWKMOTH_BENCHMARK, &["optimize.require_stable=true"])
            .design(None)
            .unwrap();
        assert_eq!(d.num_constraints(), 2);
        let mut r = crate::report::fixtures::tests::sample_result();
        // The sample orbit's largest multiplier is 0.63: g = 1 − 0.63.
        assert!((d.assess(&r).unwrap().constraints[1] - 0.37).abs() < 1e-12);
        r.stability.max_floquet_modulus = 1.2;
        let e = d.assess(&r).unwrap();
        assert!((e.constraints[1] + 0.2).abs() < 1e-12);
        assert!(!e.is_feasible());
        // A non-boolean is refused with the field named.
        let e = ProblemFile::from_toml(
            HAWKMOTH_BENCHMARK,
            "t",
            &parse_overrides(&["optimize.require_stable=2"]).unwrap(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("require_stable"), "{e}");
    }

    /// `optimize.unresolved_verdict`: an unresolved verdict is infeasible
    /// with its figures as the reason (the default), decided by the finest
    /// multiplier, or counted as stable; a wrong value is named with the
    /// allowed ones.
    #[test]
    fn unresolved_verdict_choice() {
        let design = |choice: &str| {
            problem(
                HAWKMOTH_BENCHMARK,
                &["optimize.require_stable=true", choice],
            )
            .design(None)
            .unwrap()
        };
        let mut r = crate::report::fixtures::tests::sample_result();
        r.stability.max_floquet_modulus = 1.02;
        r.stability.modulus_error = Some(0.05);
        r.stability.verdict_steps = 3200;
        r.stability.resolved = false;
        let e = design("optimize.require_stable=true").assess(&r).unwrap_err();
        assert_eq!(
            e,
            EvalError::UnresolvedVerdict {
                modulus: 1.02,
                error: 0.05,
                steps: 3200
            }
        );
        assert!(e.to_string().contains("1.0200 ± 5.00e-2 at 3200"), "{e}");
        let g = |choice: &str, r: &SimResult| design(choice).assess(r).unwrap().constraints[1];
        assert_eq!(
            design("optimize.unresolved_verdict=infeasible").assess(&r).unwrap_err(),
            e
        );
        assert!((g("optimize.unresolved_verdict=finest", &r) + 0.02).abs() < 1e-12);
        assert_eq!(g("optimize.unresolved_verdict=stable", &r), 0.0);
        r.stability.max_floquet_modulus = 0.97;
        assert!((g("optimize.unresolved_verdict=stable", &r) - 0.03).abs() < 1e-12);
        // A resolved verdict is the same under every choice.
        r.stability.max_floquet_modulus = 1.02;
        r.stability.resolved = true;
        for choice in ["infeasible", "finest", "stable"] {
            let choice = format!("optimize.unresolved_verdict={choice}");
            assert!((g(&choice, &r) + 0.02).abs() < 1e-12);
        }
        r.stability.multipliers.clear();
        assert_eq!(
            design("optimize.unresolved_verdict=stable").assess(&r).unwrap_err(),
            EvalError::NoMultipliers
        );
        let e = ProblemFile::from_toml(
            HAWKMOTH_BENCHMARK,
            "t",
            &parse_overrides(&["optimize.unresolved_verdict=maybe"]).unwrap(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("optimize.unresolved_verdict: unknown variant `maybe`, expected one of `infeasible`, `finest`, `stable`"),
            "{e}"
        );
    }

    #[test]
    fn lift_constraint_from_vehicle_or_cli() {
        let mut p = problem(HAWKMOTH_BENCHMARK, &["vehicle.mass_kg=0.004"]);
        if let Some(o) = p.optimize.as_mut() {
            o.min_lift_n = None;
        }
        let d = p.design(None).unwrap();
        assert!((d.constraints()[0].limit() - 0.004 * 9.81 / 2.0).abs() < 1e-12);
        let d = p.design(Some(0.05)).unwrap();
        assert_eq!(d.constraints()[0], Constraint::MinLiftN(0.05));
        if let Some(o) = p.optimize.as_mut() {
            o.max_tip_bending_deg = Some(5.0);
        }
        let e = problem(HAWKMOTH_BENCHMARK, &[])
            .design(Some(-1.0))
            .unwrap_err();
        assert!(e.to_string().contains("--min-lift = -1"));
        assert_eq!(p.design(None).unwrap().num_constraints(), 2);
    }

    #[test]
    fn run_choice_checks_method_and_budget() {
        let p = problem(HAWKMOTH_BENCHMARK, &[]);
        let spec = p.optimize.as_ref();
        let r = RunChoice::resolve(spec, &RunChoice::default()).unwrap();
        assert_eq!(r.method, Some(Method::Global));
        assert_eq!((r.budget, r.seed), (Some(100), Some(1)));
        let cli = RunChoice {
            method: Some(Method::Pso),
            budget: Some(10),
            seed: Some(7),
        };
        assert_eq!(RunChoice::resolve(spec, &cli).unwrap(), cli);
        let zero = RunChoice {
            budget: Some(0),
            ..RunChoice::default()
        };
        let e = RunChoice::resolve(spec, &zero).unwrap_err().to_string();
        assert!(e.starts_with("--budget = 0"), "{e}");
    }

    #[test]
    fn assessment_of_a_result() {
        let d = problem(HAWKMOTH_BENCHMARK, &[]).design(None).unwrap();
        let mut r = crate::report::fixtures::tests::sample_result();
        let e = d.assess(&r).unwrap();
        assert!((e.objective - 0.021 / 0.05).abs() < 1e-12);
        assert!((e.constraints[0] - (0.021 / 0.02 - 1.0)).abs() < 1e-12);
        assert!(e.is_feasible());
        r.mean_power_w = 0.0;
        assert!(d
            .assess(&r)
            .unwrap_err()
            .to_string()
            .contains("not positive"));
        r.converged = false;
        assert!(d
            .assess(&r)
            .unwrap_err()
            .to_string()
            .contains("no periodic state"));
    }

    #[test]
    fn failed_simulation_is_an_infeasible_point() {
        let d = problem(HAWKMOTH_BENCHMARK, &["numerics.max_cycles=1"])
            .design(None)
            .unwrap();
        if let Err(reason) = d.evaluate(&[0.5, 0.5, 0.5]) {
            assert!(!reason.to_string().is_empty());
        }
        assert!(d
            .evaluate(&[0.5])
            .unwrap_err()
            .to_string()
            .contains("expected 3 variables"));
    }
}
