//! One flapping cycle: from a cycle-start state (w, ẇ) at t = 0, take the
//! consistent ẅ, march `steps` Newmark steps to t = T, and record the time
//! histories (the cycle map X(0) ↦ X(T) of the periodic search).

use super::newmark::{Newmark, State, Step, StepError};
use crate::physics::model::Model;
use crate::physics::{dof, DofVec};
use crate::simulate::{Stats, TimeSeries};

/// The end state of a cycle and its recorded histories.
#[derive(Clone, Debug)]
pub struct Cycle {
    pub end: State,
    pub series: TimeSeries,
}

/// A failed step within a cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleError {
    pub step: usize,
    pub error: StepError,
}

impl TimeSeries {
    fn with_capacity(n: usize) -> TimeSeries {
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
        }
    }

    fn push(&mut self, model: &Model, s: &Step) {
        let w = &s.state.w;
        let p = model.power(&s.driver, w, &s.state.wd, &s.forces);
        let l = s.forces.lift;
        self.t_s.push(s.state.t);
        self.phi.push(s.driver.phi);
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
    }
}

/// Run one cycle of `steps` steps from (w0, ẇ0) at t = 0. The series holds
/// the states at t = Δt, 2Δt, …, T (one period, each instant once).
pub fn run(
    model: &Model,
    nm: &Newmark,
    steps: usize,
    w0: &DofVec,
    wd0: &DofVec,
    stats: &mut Stats,
) -> Result<Cycle, CycleError> {
    let err = |step| move |error| CycleError { step, error };
    let mut s = nm
        .initial(model, 0.0, w0, wd0, stats)
        .map_err(err(0))?
        .state;
    let mut series = TimeSeries::with_capacity(steps);
    let mut jac = None;
    let mut prev = None;
    for k in 1..=steps {
        let st = nm
            .step(model, &s, prev.as_ref(), &mut jac, stats)
            .map_err(err(k))?;
        prev = Some(s.wdd);
        series.push(model, &st);
        s = st.state;
    }
    Ok(Cycle { end: s, series })
}
