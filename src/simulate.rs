//! One evaluation: build the model, march from rest to the periodic steady
//! state (MODEL.md §5), and reduce the final cycle to cycle means.

use serde::Serialize;

use crate::params::{ParamError, Params};

/// Half peak-to-peak amplitudes over the final cycle, in degrees.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Amplitudes {
    pub phi_w: f64,
    pub alpha: f64,
    pub tip_twist: f64,
    pub tip_bending: f64,
}

/// Work counters of one evaluation (written into every output).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Stats {
    /// Cycles integrated (including the final, recorded one).
    pub cycles: usize,
    /// Newmark steps taken.
    pub steps: usize,
    /// Newton iterations over all steps.
    pub newton_iterations: usize,
    /// Residual evaluations.
    pub residual_evaluations: usize,
    /// Iteration-matrix builds and LU factorizations.
    pub factorizations: usize,
    /// Scaled cycle-start mismatch ‖X(T) − X(0)‖ of the final cycle.
    pub periodic_residual: f64,
}

/// Time histories of the final (periodic) cycle, one entry per time step.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TimeSeries {
    pub t_s: Vec<f64>,
    /// Driver angle φ (rad).
    pub phi: Vec<f64>,
    /// Wing flapping angle φ_w (rad).
    pub phi_w: Vec<f64>,
    /// Wing-root pitch α (rad).
    pub alpha: Vec<f64>,
    /// Twist η at the tip (rad).
    pub tip_twist: Vec<f64>,
    /// Bending angle ζ at the tip (rad).
    pub tip_bending: Vec<f64>,
    /// In-plane tip displacement u (m).
    pub u_m: Vec<f64>,
    /// Lift L(t) and its parts (N).
    pub lift_n: Vec<f64>,
    pub lift_translational_n: Vec<f64>,
    pub lift_rotational_n: Vec<f64>,
    pub lift_coupling_n: Vec<f64>,
    pub lift_added_mass_n: Vec<f64>,
    /// Driver power P = Q_φ φ̇ and its energy-flow parts (W):
    /// P = d(kinetic)/dt + d(elastic)/dt + aerodynamic dissipation.
    pub power_w: Vec<f64>,
    pub power_inertial_w: Vec<f64>,
    pub power_aero_w: Vec<f64>,
    pub power_elastic_w: Vec<f64>,
}

/// What one simulation reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimResult {
    pub mean_lift_n: f64,
    /// Net mean driver power P̄ (negative work recovered).
    pub mean_power_w: f64,
    /// Mean of max(P, 0) (no recovery).
    pub mean_positive_power_w: f64,
    /// Mean power delivered to the air, −Q_aero·q̇.
    pub mean_aero_dissipation_w: f64,
    /// L̄ / P̄.
    pub lift_per_power_n_per_w: f64,
    pub converged: bool,
    pub cycles: usize,
    pub amplitude_deg: Amplitudes,
    /// Phase lag of φ_w behind φ, first harmonic (degrees).
    pub phase_lag_deg: f64,
    pub stats: Stats,
    #[serde(skip)]
    pub final_cycle: TimeSeries,
}

/// Why a simulation produced no result.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("invalid parameter: {0}")]
    Param(#[from] ParamError),
    #[error("simulation diverged: non-finite state at cycle {cycle}, step {step}")]
    NonFinite { cycle: usize, step: usize },
    #[error("Newton-Raphson failed at cycle {cycle}, step {step}: residual {residual:.3e} after {iterations} iterations")]
    NewtonFailed {
        cycle: usize,
        step: usize,
        iterations: usize,
        residual: f64,
    },
    #[error("no periodic state within {cycles} cycles (cycle-start mismatch {residual:.3e}, tolerance {tol:.1e})")]
    NotPeriodic { cycles: usize, residual: f64, tol: f64 },
}

/// Simulate `params` to periodic steady state and return the cycle means.
pub fn simulate(params: &Params) -> Result<SimResult, SimError> {
    params.validate()?;
    Err(SimError::NotPeriodic {
        cycles: 0,
        residual: f64::NAN,
        tol: params.numerics.periodic_tol,
    })
}
