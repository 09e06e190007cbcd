//! The problem file's `[optimize]` and `[vehicle]` sections: what to
//! optimise, under which constraints, over which variables.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::params::Params;

/// `[optimize]`: the wing design problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct OptimizeSpec {
    /// What the optimizer maximises.
    #[serde(default)]
    pub objective: Objective,
    /// Which mean power divides the lift in PL.
    #[serde(default)]
    pub power: PowerMeasure,
    /// Constraint L̄ ≥ min_lift_n (or derived from `[vehicle]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_lift_n: Option<f64>,
    /// Optional constraint on the power in PL.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_power_w: Option<f64>,
    /// Optional constraint on the wing-root pitch amplitude.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_pitch_amplitude_deg: Option<f64>,
    /// Optional constraint on the tip bending amplitude.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_tip_bending_deg: Option<f64>,
    /// Optional constraint on the peak driver torque max |Q_φ(t)| over the cycle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_driver_torque_nm: Option<f64>,
    /// Optional constraint on the peak driver power max P(t) over the cycle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_driver_power_w: Option<f64>,
    /// Constraint: the optimum's orbit is stable (largest Floquet
    /// multiplier, in-plane pair excluded, ≤ 1).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub require_stable: bool,
    /// What `require_stable` makes of a verdict whose margin | |μ| − 1 |
    /// stays within its error estimate after up to three doublings of the
    /// steps (`stability.resolved` false; docs/numerics.md, *The verdict's
    /// error*): "infeasible" (the design is infeasible, the verdict and its
    /// error the reason), "finest" (the finest multiplier decides, as for a
    /// resolved verdict) or "stable" (the design counts as stable).
    #[serde(default)]
    pub unresolved_verdict: UnresolvedVerdict,
    /// The optimizer; the optimizer's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<crate::optimize::Method>,
    /// Maximum number of simulations; the optimizer's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Seed of the optimizer's random numbers; the optimizer's default when absent.
    pub seed: Option<u64>,
    /// The design variables, each with its box and scale.
    pub variables: BTreeMap<DesignVariable, VariableSpec>,
}

impl OptimizeSpec {
    /// Maximise PL (net power) over `variables`, with no constraint and
    /// the optimizer's defaults (the problem file's defaults); set the
    /// other fields after, e.g. `spec.min_lift_n = Some(0.018)`.
    pub fn new(variables: impl IntoIterator<Item = (DesignVariable, VariableSpec)>) -> OptimizeSpec {
        OptimizeSpec {
            objective: Objective::default(),
            power: PowerMeasure::default(),
            min_lift_n: None,
            max_power_w: None,
            max_pitch_amplitude_deg: None,
            max_tip_bending_deg: None,
            max_driver_torque_nm: None,
            max_driver_power_w: None,
            require_stable: false,
            unresolved_verdict: UnresolvedVerdict::default(),
            method: None,
            budget: None,
            seed: None,
            variables: variables.into_iter().collect(),
        }
    }
}

/// The objective of `[optimize]`.

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Maximise PL = L̄ / P.
    #[default]
    LiftPerPower,
}

/// What `require_stable` makes of a verdict whose margin | |μ| − 1 | stays
/// within its error estimate after the refinements of the step
/// (`optimize.unresolved_verdict`; `stability.resolved` false).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UnresolvedVerdict {
    /// The design is infeasible, with the verdict and its error as the
    /// reason.
    #[default]
    Infeasible,
    /// The finest multiplier decides, as for a resolved verdict:
    /// g = 1 − |μ|.
    Finest,
    /// The design counts as stable: g = max(1 − |μ|, 0).
    Stable,
}

/// Which mean power divides the lift in PL (`optimize.power`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PowerMeasure {
    /// Net mean power P̄ (negative work recovered).
    #[default]
    Net,
    /// Mean positive power P̄₊ (no recovery).
    Positive,
}

/// A model parameter the optimizer may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum DesignVariable {
    /// Wing-root pitch stiffness k_α (N·m/rad).
    #[serde(rename = "k_alpha_nm_per_rad")]
    KAlpha,
    /// Thorax stiffness k_φ (N·m/rad).
    #[serde(rename = "k_phi_nm_per_rad")]
    KPhi,
    /// Drive amplitude (degrees).
    #[serde(rename = "amplitude_deg")]
    Amplitude,
    /// Drive frequency (Hz).
    #[serde(rename = "frequency_hz")]
    Frequency,
}

impl DesignVariable {
    /// The key in `[optimize.variables]` (and the history.csv column).
    pub fn key(self) -> &'static str {
        match self {
            DesignVariable::KAlpha => "k_alpha_nm_per_rad",
            DesignVariable::KPhi => "k_phi_nm_per_rad",
            DesignVariable::Amplitude => "amplitude_deg",
            DesignVariable::Frequency => "frequency_hz",
        }
    }

    /// The dotted model field it sets.
    pub fn field(self) -> &'static str {
        match self {
            DesignVariable::KAlpha => "hinge.k_alpha_nm_per_rad",
            DesignVariable::KPhi => "thorax.k_phi_nm_per_rad",
            DesignVariable::Amplitude => "drive.amplitude_deg",
            DesignVariable::Frequency => "drive.frequency_hz",
        }
    }

    fn slot(self, p: &mut Params) -> &mut f64 {
        match self {
            DesignVariable::KAlpha => &mut p.hinge.k_alpha_nm_per_rad,
            DesignVariable::KPhi => &mut p.thorax.k_phi_nm_per_rad,
            DesignVariable::Amplitude => &mut p.drive.amplitude_deg,
            DesignVariable::Frequency => &mut p.drive.frequency_hz,
        }
    }

    /// Its value in `p`.
    pub fn get(self, p: &Params) -> f64 {
        match self {
            DesignVariable::KAlpha => p.hinge.k_alpha_nm_per_rad,
            DesignVariable::KPhi => p.thorax.k_phi_nm_per_rad,
            DesignVariable::Amplitude => p.drive.amplitude_deg,
            DesignVariable::Frequency => p.drive.frequency_hz,
        }
    }

    /// Sets it in `p`.
    pub fn set(self, p: &mut Params, value: f64) {
        *self.slot(p) = value;
    }
}

/// `[optimize.variables.NAME]`: the box of one variable, in physical units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    /// Lower bound of the box, in the variable's unit.
    pub min: f64,
    /// Upper bound of the box, in the variable's unit.
    pub max: f64,
    /// How the optimizer moves through [min, max]: evenly, or evenly in log.
    #[serde(default)]
    pub scale: Scale,
    /// Optional starting value (physical units, inside [min, max]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
}

/// How [min, max] maps onto the optimizer's [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scale {
    /// Uniform in the value.
    #[default]
    Linear,
    /// Uniform in its logarithm (min > 0).
    Log,
}

impl VariableSpec {
    /// The box [min, max] on `scale`, no start value.
    pub fn new(min: f64, max: f64, scale: Scale) -> VariableSpec {
        VariableSpec {
            min,
            max,
            scale,
            start: None,
        }
    }

    /// Physical value at normalised coordinate `u` (clamped to [0, 1]).
    pub fn at_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if u == 1.0 {
            return self.max;
        }
        let v = match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => self.min * (self.max / self.min).powf(u),
        };
        v.clamp(self.min, self.max)
    }

    /// Normalised coordinate of physical value `v`.
    pub fn to_unit(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.min) / (self.max - self.min),
            Scale::Log => (v.ln() - self.min.ln()) / (self.max.ln() - self.min.ln()),
        }
    }
}

/// What `optimize.budget` (and `--budget`) allows.
pub const BUDGET_RULE: &str = "an integer >= 1 (simulations)";
/// What `optimize.seed` (and `--seed`) allows.
pub const SEED_RULE: &str = "an integer in [0, 18446744073709551615]";
/// What `vehicle.wings` allows.
const WINGS_RULE: &str = "an integer >= 1";

/// The whole-number fields of `[optimize]` and `[vehicle]` with what each
/// allows, in words, for the problem file's type errors.
pub const INTEGER_RULES: [(&str, &str); 3] = [
    ("optimize.budget", BUDGET_RULE),
    ("optimize.seed", SEED_RULE),
    ("vehicle.wings", WINGS_RULE),
];

/// `[vehicle]`: sets the lift constraint from the weight to carry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Vehicle {
    /// Total mass m of the vehicle.
    pub mass_kg: f64,
    /// Number of identical wings sharing the weight.
    #[serde(default = "default_wings")]
    pub wings: u32,
    /// Factor on the weight share of one wing.
    #[serde(default = "default_lift_margin")]
    pub lift_margin: f64,
    /// Battery energy (W·h); with `drivetrain_efficiency`, gives the hover time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_wh: Option<f64>,
    /// Battery-to-wing efficiency in (0, 1] (electronics, motor, transmission).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drivetrain_efficiency: Option<f64>,
}

fn default_wings() -> u32 {
    2
}
fn default_lift_margin() -> f64 {
    1.0
}

/// Standard gravity (m/s²).
pub const GRAVITY_M_S2: f64 = 9.81;

impl Vehicle {
    /// A vehicle of `mass_kg` on two wings, no lift margin and no battery
    /// (the problem file's defaults); set the other fields after.
    pub fn new(mass_kg: f64) -> Vehicle {
        Vehicle {
            mass_kg,
            wings: default_wings(),
            lift_margin: default_lift_margin(),
            battery_wh: None,
            drivetrain_efficiency: None,
        }
    }

    /// Mean lift one wing must produce: margin · m · g / wings.
    pub fn min_lift_n(&self) -> f64 {
        self.lift_margin * self.mass_kg * GRAVITY_M_S2 / f64::from(self.wings)
    }

    /// Weight m · g (N).
    pub fn weight_n(&self) -> f64 {
        self.mass_kg * GRAVITY_M_S2
    }

    /// Hover time (s) on the battery at a total mechanical power (W), when
    /// both `battery_wh` and `drivetrain_efficiency` are given.
    pub fn hover_time_s(&self, total_power_w: f64) -> Option<f64> {
        Some(self.battery_wh? * 3600.0 * self.drivetrain_efficiency? / total_power_w)
    }

    /// Each field in range: (key, value, what is allowed) of the first that is not.
    pub fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.mass_kg) {
            return Err(("vehicle.mass_kg", self.mass_kg, "must be finite and > 0"));
        }
        if self.wings == 0 {
            return Err(("vehicle.wings", 0.0, "must be an integer >= 1"));
        }
        if !positive(self.lift_margin) {
            return Err((
                "vehicle.lift_margin",
                self.lift_margin,
                "must be finite and > 0",
            ));
        }
        if let Some(b) = self.battery_wh.filter(|&b| !positive(b)) {
            return Err(("vehicle.battery_wh", b, "must be finite and > 0"));
        }
        if let Some(e) = self
            .drivetrain_efficiency
            .filter(|&e| !(positive(e) && e <= 1.0))
        {
            return Err(("vehicle.drivetrain_efficiency", e, "must lie in (0, 1]"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_round_trip() {
        for scale in [Scale::Linear, Scale::Log] {
            let v = VariableSpec {
                min: 1e-4,
                max: 3e-3,
                scale,
                start: None,
            };
            assert_eq!(v.at_unit(0.0), 1e-4);
            assert_eq!(v.at_unit(1.0), 3e-3);
            assert_eq!(v.at_unit(-0.5), 1e-4);
            assert!((v.to_unit(v.at_unit(0.3)) - 0.3).abs() < 1e-12);
        }
        let log = VariableSpec {
            min: 1e-4,
            max: 1e-2,
            scale: Scale::Log,
            start: None,
        };
        assert!((log.at_unit(0.5) - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn vehicle_lift_share() {
        let mut v = Vehicle {
            mass_kg: 0.004,
            wings: 2,
            lift_margin: 1.0,
            battery_wh: None,
            drivetrain_efficiency: Some(0.5),
        };
        assert!((v.min_lift_n() - 0.01962).abs() < 1e-12);
        assert_eq!(v.hover_time_s(1.0), None, "no battery");
        v.battery_wh = Some(0.1);
        // 0.1 W·h · 3600 s/h · 0.5 / 2 W = 90 s.
        assert!((v.hover_time_s(2.0).unwrap() - 90.0).abs() < 1e-12);
        assert_eq!(v.check(), Ok(()));
        v.drivetrain_efficiency = Some(1.5);
        assert_eq!(v.check().unwrap_err().0, "vehicle.drivetrain_efficiency");
        v.drivetrain_efficiency = None;
        v.mass_kg = -0.01;
        assert_eq!(v.check().unwrap_err().0, "vehicle.mass_kg");
    }
}
