//! What the integrator records: work counters ([`Stats`]) and the time
//! histories of a cycle ([`TimeSeries`]). Kept here, beside the integrator
//! that fills them, so `simulate` depends on `integrate` and never the reverse.

use serde::Serialize;

use super::state::State;
use crate::physics::dof;
use crate::physics::model::Model;

/// Work counters of one evaluation (written into every output).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
#[non_exhaustive]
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
    /// Exact Jacobians of the residual (dual-number passes, `Model::tangent`).
    pub jacobians: usize,
    /// Steps per cycle actually used (the requested number, doubled once or
    /// twice when Newton–Raphson failed at it; see `simulate::simulate_model`).
    pub steps_per_cycle: usize,
    /// Scaled cycle-start mismatch ‖X(T) − X(0)‖ of the final cycle.
    pub periodic_residual: f64,
    /// The verdict's refinement (the orbit solved again at finer steps,
    /// docs/numerics.md, *The verdict's error*), apart from the counters
    /// above; zero where the verdict was not refined.
    #[serde(default)]
    pub verdict_refinement: RefinementWork,
}

/// The work of the verdict's refinement solves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct RefinementWork {
    /// Solves at finer steps started (each from the last one's orbit).
    pub solves: usize,
    /// Cycles of the solves that converged (a failed one ends the
    /// refinement; so for the counters below).
    pub cycles: usize,
    /// Newmark steps.
    pub steps: usize,
    /// Newton iterations over all steps.
    pub newton_iterations: usize,
    /// Exact Jacobians of the residual.
    pub jacobians: usize,
}

impl RefinementWork {
    /// Counts the solve that produced `stats`.
    pub fn add(&mut self, stats: &Stats) {
        self.cycles += stats.cycles;
        self.steps += stats.steps;
        self.newton_iterations += stats.newton_iterations;
        self.jacobians += stats.jacobians;
    }
}

/// Time histories of the final (periodic) cycle, one entry per time step.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TimeSeries {
    /// Time from the start of the cycle (s).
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
    /// Lift L(t) (N).
    pub lift_n: Vec<f64>,
    /// Its translational circulatory part (N).
    pub lift_translational_n: Vec<f64>,
    /// Its rotational circulatory part (N).
    pub lift_rotational_n: Vec<f64>,
    /// Its translation–rotation coupling part (N).
    pub lift_coupling_n: Vec<f64>,
    /// Its added-mass part (N).
    pub lift_added_mass_n: Vec<f64>,
    /// Driver power P = Q_φ φ̇ and its energy-flow parts (W):
    /// P = d(kinetic)/dt + d(elastic)/dt + aerodynamic dissipation +
    /// structural dissipation (docs/model.md §5.1).
    pub power_w: Vec<f64>,
    /// d(kinetic energy)/dt (W).
    pub power_inertial_w: Vec<f64>,
    /// Aerodynamic dissipation −Q_aero·q̇ (W).
    pub power_aero_w: Vec<f64>,
    /// d(elastic energy)/dt (W).
    pub power_elastic_w: Vec<f64>,
    /// Structural-damping dissipation β q̇_eᵀ K_e q̇_e (W, docs/model.md §5.1).
    pub power_structural_w: Vec<f64>,
    /// Driver torque Q_φ (N·m), with P = Q_φ φ̇.
    pub driver_torque_nm: Vec<f64>,
}

impl TimeSeries {
    pub(crate) fn with_capacity(n: usize) -> TimeSeries {
        let v = || Vec::with_capacity(n);
        TimeSeries {
            t_s: v(),
            phi: v(),
            phi_w: v(),
            alpha: v(),
            tip_twist: v(),
            tip_bending: v(),
            u_m: v(),
            lift_n: v(),
            lift_translational_n: v(),
            lift_rotational_n: v(),
            lift_coupling_n: v(),
            lift_added_mass_n: v(),
            power_w: v(),
            power_inertial_w: v(),
            power_aero_w: v(),
            power_elastic_w: v(),
            power_structural_w: v(),
            driver_torque_nm: v(),
        }
    }

    /// Append the instant `s`, with the forces evaluated at that state.
    pub(crate) fn push(&mut self, model: &Model, s: &State) {
        let w = &s.w;
        let d = model.driver(s.t);
        let f = model.forces(&d, w, &s.wd, &s.wdd);
        let p = model.power(&d, w, &s.wd, &f);
        let l = f.lift;
        self.t_s.push(s.t);
        self.phi.push(d.phi);
        self.phi_w.push(w[dof::PHI_W]);
        self.alpha.push(w[dof::ALPHA]);
        self.tip_twist.push(w[dof::ETA2]);
        self.tip_bending.push(w[dof::ZETA2]);
        self.u_m.push(w[dof::U]);
        self.lift_n.push(l.iter().sum());
        self.lift_translational_n.push(l[0]);
        self.lift_rotational_n.push(l[1]);
        self.lift_coupling_n.push(l[2]);
        self.lift_added_mass_n.push(l[3]);
        self.power_w.push(p.driver);
        self.power_inertial_w.push(p.inertial);
        self.power_aero_w.push(p.aero);
        self.power_elastic_w.push(p.elastic);
        self.power_structural_w.push(p.structural);
        self.driver_torque_nm.push(model.driver_torque(&d, w, &f));
    }
}
