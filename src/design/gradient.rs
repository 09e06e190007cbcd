//! Exact design gradients of the cycle means at the periodic orbit
//! (docs/numerics.md, *Design gradients*).
//!
//! In scaled time τ = f t the Newmark steps of a cycle have fixed
//! coefficients, the driver angle φ(τ) is fixed and the period is 1, so the
//! frequency enters the equations as a parameter: ẇ = f w′, ẅ = f² w″. The
//! derivative Z of the scaled state (w, f w′, f² w″) with respect to a design
//! variable p obeys the same Newmark recurrence as the monodromy columns
//! ([`crate::integrate::cycle`]), with a forcing G, the derivative of the
//! residual in p at a fixed scaled state:
//!
//! S Z_a₊ = −(f_w Z_w,p + f_ẇ Z_v,p) − G,  Z_w₊ = Z_w,p + βΔt² Z_a₊,  Z_v₊ = Z_v,p + γΔt Z_a₊,
//!
//! solved with the step sensitivities L = −S⁻¹(f_w, f_ẇ) and the factorised
//! step matrices S of a sensitivity cycle: the periodic search's own, kept
//! with the final cycle where its last tangent cycle began within
//! [`MIRROR_LIMIT`] of the periodic state (on the half-period map the first
//! half's, the second half's being R L (R ⊕ R) and R S R of the instant half
//! a period earlier, [`Marched::step_at`]), else built along the final
//! cycle's states ([`linearise`]). G has three parts, none copied from the
//! residual:
//!
//! - the root springs' explicit dependence on k_α, k_φ and the driver angle
//!   (amplitude), from [`Model::spring_force`] in dual numbers;
//! - the frequency's, f_ẇ ẇ/f + f_ẅ 2ẅ/f, whose S⁻¹ image is
//!   −L_v ẇ/f + (I + γΔt L_v + βΔt² L_w) 2ẅ/f: from the step sensitivities
//!   alone, so whatever the residual's ẇ-dependence holds is in it;
//! - for the rigid thorax, the prescribed φ_w(τ) (amplitude, and the
//!   frequency's φ̇_w/f, 2φ̈_w/f): [`Model::dynamics`] in dual numbers along
//!   the φ_w direction (the plate energy does not depend on φ_w).
//!
//! The orbit's derivative solves (M − I) Z(0) = −Z(T)|_{Z(0)=0} in the scaled
//! norm with the shooting search's truncated SVD, and a second pass from
//! that Z(0) differentiates lift, torque and power at every sample by dual
//! numbers through [`Model::dynamics`] and [`Model::spring_force`].

use std::f64::consts::PI;

use nalgebra::{DMatrix, SMatrix};
use serde::Serialize;

use super::DesignVariable;
use crate::integrate::cycle::{linearise, march, Marched, Options};
use crate::integrate::dynamics::Dynamics;
use crate::integrate::newmark::Newmark;
use crate::integrate::periodic::{Scale, MIRROR_LIMIT, SINGULAR_CUTOFF};
use crate::integrate::record::Stats;
use crate::integrate::state::State;
use crate::params::Params;
use crate::physics::drive::Drive;
use crate::physics::jet::Jet;
use crate::physics::kinematics::Frame;
use crate::physics::model::Model;
use crate::physics::{dof, DofVec, NDOF};
use crate::simulate::{simulate, PeriodicState, SimError, SimResult};

/// The design variables differentiated, in [`DesignVariable`] order.
pub const VARIABLES: [DesignVariable; NV] = [
    DesignVariable::KAlpha,
    DesignVariable::KPhi,
    DesignVariable::Amplitude,
    DesignVariable::Frequency,
];
const NV: usize = 4;
const AMP: usize = 2;
const FREQ: usize = 3;
type Cols = SMatrix<f64, NDOF, NV>;
type J = Jet<NV>;

/// The reported cycle quantities (values, or their derivatives in one
/// variable, per unit of the variable's field).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Quantities {
    /// Mean lift L̄ (N).
    pub mean_lift_n: f64,
    /// Mean driver power P̄ (W).
    pub mean_power_w: f64,
    /// Mean of max(P, 0): its derivative is the mean of dP over the samples
    /// with P > 0 (one-sided where a sample has P = 0).
    pub mean_positive_power_w: f64,
    /// L̄ / P̄.
    pub lift_per_power_n_per_w: f64,
    /// L̄ / P̄₊.
    pub lift_per_positive_power_n_per_w: f64,
    /// max |Q_φ| over the samples: the derivative is that of the sample
    /// attaining it (one-sided where two samples tie).
    pub peak_driver_torque_nm: f64,
    /// max P over the samples (the same rule).
    pub peak_driver_power_w: f64,
}

impl Quantities {
    /// The quantities by name (JSON keys), in a fixed order.
    pub fn named(&self) -> [(&'static str, f64); 7] {
        [
            ("mean_lift_n", self.mean_lift_n),
            ("mean_power_w", self.mean_power_w),
            ("mean_positive_power_w", self.mean_positive_power_w),
            ("lift_per_power_n_per_w", self.lift_per_power_n_per_w),
            ("lift_per_positive_power_n_per_w", self.lift_per_positive_power_n_per_w),
            ("peak_driver_torque_nm", self.peak_driver_torque_nm),
            ("peak_driver_power_w", self.peak_driver_power_w),
        ]
    }

    /// The quantities of a simulation result, as [`Gradient::values`] holds them.
    pub fn of(r: &SimResult) -> Quantities {
        let peaks = super::DriverPeaks::of(&r.final_cycle);
        Quantities {
            mean_lift_n: r.mean_lift_n,
            mean_power_w: r.mean_power_w,
            mean_positive_power_w: r.mean_positive_power_w,
            lift_per_power_n_per_w: r.lift_per_power_n_per_w,
            lift_per_positive_power_n_per_w: r.mean_lift_n / r.mean_positive_power_w,
            peak_driver_torque_nm: peaks.as_ref().map_or(f64::NAN, |p| p.torque_nm),
            peak_driver_power_w: peaks.as_ref().map_or(f64::NAN, |p| p.power_w),
        }
    }
}

/// The derivatives of the cycle quantities at the periodic orbit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Gradient {
    /// The quantities themselves, recomputed on the differentiated cycle.
    pub values: Quantities,
    /// Each requested variable and the derivatives in it.
    pub derivatives: Vec<(DesignVariable, Quantities)>,
    /// The variables' values (field units).
    pub at: Vec<f64>,
}

impl Gradient {
    /// The elasticity ∂ln PL/∂ln p of the i-th variable.
    pub fn elasticity(&self, i: usize) -> f64 {
        self.at[i] * self.derivatives[i].1.lift_per_power_n_per_w / self.values.lift_per_power_n_per_w
    }
}

/// Why no gradient was computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GradientError {
    /// The simulation itself failed.
    #[error(transparent)]
    Simulation(#[from] SimError),
    /// The sensitivity cycle from the periodic state failed.
    #[error("the sensitivity cycle from the periodic state failed at step {step}")]
    Cycle {
        /// The step of the cycle where Newton failed.
        step: usize,
    },
    /// (M − I) could not be decomposed.
    #[error("the orbit's derivative is undefined: (M − I) has no usable decomposition")]
    Singular,
}

/// [`simulate`] and the exact derivatives of its cycle quantities in
/// `variables` (all four when empty).
pub fn simulate_with_gradient(
    params: &Params,
    variables: &[DesignVariable],
) -> Result<(SimResult, Gradient), GradientError> {
    let r = simulate(params)?;
    let model = Model::new(params).map_err(SimError::from)?;
    let reference = r.final_march.0.as_deref();
    let g = orbit_gradient(&model, r.stats.steps_per_cycle, &r.periodic_state, reference, variables)?;
    Ok((r, g))
}

/// The derivatives at the periodic orbit from `start` (a periodic state of
/// `model` at `steps` steps per cycle). `reference`, the search's final
/// cycle from `start`, is used as it is when it carries the step data and
/// monodromy of the search (as [`simulate`] keeps them where its last
/// tangent cycle began within [`MIRROR_LIMIT`] of `start`), else with
/// those built along its states ([`linearise`], no step solved again);
/// without it, a sensitivity cycle is marched from `start`.
pub fn orbit_gradient(
    model: &Model,
    steps: usize,
    start: &PeriodicState,
    reference: Option<&Marched>,
    variables: &[DesignVariable],
) -> Result<Gradient, GradientError> {
    let scale = Scale::of(model);
    let nm = Newmark::new(model.drive.period(), steps, scale.rate * scale.rate, model.geom.span);
    let (w0, wd0) = (DofVec::from(start.w), DofVec::from(start.wd));
    let mut stats = Stats::default();
    let r = model.half_period_reflection();
    let kept = reference.filter(|c| c.states.len() == steps && c.start.w == w0);
    let exact = kept.filter(|c| {
        c.monodromy.is_some()
            && c.mirror_offset <= MIRROR_LIMIT
            && (0..=steps).all(|k| c.step_at(k, steps, r.as_ref()).is_some())
    });
    let marched;
    let cycle = match (exact, kept) {
        (Some(c), _) => c,
        (None, Some(c)) => {
            marched = linearise(model, &nm, c, Some(MIRROR_LIMIT), &mut stats)
                .map_err(|e| GradientError::Cycle { step: e.step })?;
            &marched
        }
        (None, None) => {
            let opts = Options {
                reference: reference.filter(|c| c.states.len() == steps),
                mirror: Some(MIRROR_LIMIT),
                ..Options::with_monodromy()
            };
            marched = march(model, &nm, steps, (&w0, &wd0), opts, &mut stats)
                .map_err(|e| GradientError::Cycle { step: e.step })?;
            &marched
        }
    };
    let pass = Pass {
        model,
        nm,
        cycle,
        reflection: r,
        unit: Drive { amplitude: 1.0, ..model.drive },
    };
    let zero = (Cols::zeros(), Cols::zeros());
    let end = pass.run(zero, |_, _| {}).ok_or(GradientError::Cycle { step: 0 })?;
    let z0 = orbit_derivative(&scale, cycle.monodromy.as_ref(), end)?;
    let mut samples = Vec::with_capacity(steps);
    pass.run(z0, |s, d| samples.push(pass.sample(s, d)))
        .ok_or(GradientError::Cycle { step: 0 })?;
    Ok(reduce(model, &samples, variables))
}

/// Z(0) from (M − I) Z(0) = −Z(T) in the scaled norm, with the singular
/// values below [`SINGULAR_CUTOFF`]·σ_max dropped as in the shooting search.
fn orbit_derivative(
    scale: &Scale,
    m: Option<&crate::integrate::state::Monodromy>,
    (zw, zv): (Cols, Cols),
) -> Result<(Cols, Cols), GradientError> {
    let m = m.ok_or(GradientError::Singular)?;
    let a = scale.monodromy(m) - DMatrix::<f64>::identity(2 * NDOF, 2 * NDOF);
    let svd = crate::linalg::svd(&a).ok_or(GradientError::Singular)?;
    let cutoff = SINGULAR_CUTOFF * svd.singular_values.max();
    let f = |i: usize| scale.factor(i);
    let rhs = DMatrix::from_fn(2 * NDOF, NV, |i, j| {
        -(if i < NDOF { zw[(i, j)] } else { zv[(i - NDOF, j)] }) / f(i)
    });
    let x = svd.solve(&rhs, cutoff).map_err(|_| GradientError::Singular)?;
    if !x.iter().all(|v| v.is_finite()) {
        return Err(GradientError::Singular);
    }
    let w = Cols::from_fn(|i, j| x[(i, j)] * f(i));
    let v = Cols::from_fn(|i, j| x[(NDOF + i, j)] * f(NDOF + i));
    Ok((w, v))
}

/// One sample's lift, driver torque and power with their derivatives.
#[derive(Clone, Copy, Debug)]
struct Sample {
    lift: J,
    torque: J,
    power: J,
}

/// One propagation of the parameter tangents through a sensitivity cycle.
struct Pass<'a> {
    model: &'a Model,
    nm: Newmark,
    cycle: &'a Marched,
    /// The half-period reflection, for a cycle whose step data reach T/2.
    reflection: Option<DofVec>,
    /// The drive of unit amplitude (φ is linear in φ_m).
    unit: Drive,
}

/// The total derivatives (w, ẇ, ẅ) of a state in the variables.
struct Total {
    w: Cols,
    wd: Cols,
    wdd: Cols,
    /// The driver's (φ, φ̇, φ̈).
    phi: [J; 3],
}

impl Pass<'_> {
    /// The driver (φ, φ̇, φ̈) at time t and their derivatives at fixed τ:
    /// φ_m scales all three (per degree), f scales φ̇ by f and φ̈ by f².
    fn driver(&self, t: f64) -> [J; 3] {
        let d = self.model.driver(t);
        let u = self.unit.state(t);
        let f = self.model.drive.frequency;
        let jet = |v: f64, amp: f64, freq: f64| {
            let mut d = [0.0; NV];
            d[AMP] = amp * PI / 180.0;
            d[FREQ] = freq;
            Jet { v, d }
        };
        [
            jet(d.phi, u.0, 0.0),
            jet(d.phid, u.1, d.phid / f),
            jet(d.phidd, u.2, 2.0 * d.phidd / f),
        ]
    }

    /// The known part E of the total derivative at state s: the frequency's
    /// ẇ/f, 2ẅ/f and (rigid thorax) the prescribed φ_w row; with `pinned`,
    /// E without the φ_w row (the part the step sensitivities carry).
    fn known(&self, s: &State, phi: &[J; 3], pinned: bool) -> (Cols, Cols, Cols) {
        let f = self.model.drive.frequency;
        let (mut w, mut wd, mut wdd) = (Cols::zeros(), Cols::zeros(), Cols::zeros());
        wd.set_column(FREQ, &(s.wd / f));
        wdd.set_column(FREQ, &(s.wdd * (2.0 / f)));
        if self.model.is_rigid() {
            let i = dof::PHI_W;
            for (m, p) in [(&mut w, &phi[0]), (&mut wd, &phi[1]), (&mut wdd, &phi[2])] {
                for j in 0..NV {
                    m[(i, j)] = if pinned { 0.0 } else { p.d[j] };
                }
            }
        }
        (w, wd, wdd)
    }

    /// The state as jets with derivatives d.
    fn jets(v: &DofVec, d: &Cols) -> [J; NDOF] {
        std::array::from_fn(|i| Jet {
            v: v[i],
            d: std::array::from_fn(|j| d[(i, j)]),
        })
    }

    /// The residual's derivative G_J at fixed scaled state: root springs in
    /// k_α, k_φ, φ, and (rigid thorax) the prescribed φ_w row.
    fn explicit(&self, s: &State, phi: &[J; 3]) -> Cols {
        let m = self.model;
        let (ka, kp) = (Jet::seed(m.k_alpha, 0), Jet::seed(m.k_phi, 1));
        let w = Self::jets(&s.w, &Cols::zeros());
        let springs = m.spring_force(ka, kp, phi[0], &w);
        let mut g = Cols::from_fn(|i, j| springs[i].d[j]);
        if m.is_rigid() {
            let (full_w, full_wd, full_wdd) = self.known(s, phi, false);
            let (pw, pwd, pwdd) = self.known(s, phi, true);
            let (inertial, aero, _) = m.dynamics(
                &Self::jets(&s.w, &(full_w - pw)),
                &Self::jets(&s.wd, &(full_wd - pwd)),
                &Self::jets(&s.wdd, &(full_wdd - pwdd)),
            );
            g += Cols::from_fn(|i, j| inertial[i].d[j] - aero[i].d[j]);
            g.row_mut(dof::PHI_W).fill(0.0);
        }
        g
    }

    /// March the tangents from Z(0) = z0 (w, ẇ parts), calling `at` with
    /// every recorded state (t = Δt, …, T) and its total derivative;
    /// returns Z(T).
    fn run(&self, z0: (Cols, Cols), mut at: impl FnMut(&State, &Total)) -> Option<(Cols, Cols)> {
        let c = self.cycle;
        let (mut zw, mut zv, mut za) = (z0.0, z0.1, Cols::zeros());
        for k in 0..=c.states.len() {
            let s = if k == 0 { &c.start } else { &c.states[k - 1] };
            let (pw, pv, (cq, cv)) = if k == 0 {
                (zw, zv, (0.0, 0.0))
            } else {
                let (pw, pv) = self.nm.predict(&zw, &zv, &za);
                (pw, pv, self.nm.coefficients())
            };
            let step = c.step_at(k, c.states.len(), self.reflection.as_ref())?;
            let (lw, lv) = (step.local.fixed_columns::<NDOF>(0), step.local.fixed_columns::<NDOF>(NDOF));
            let phi = self.driver(s.t);
            let (_, ev, ea) = self.known(s, &phi, true);
            // S⁻¹ G_L, the frequency's part, from the step sensitivities.
            let freq = -(lv * ev) + ea + lv * ea * cv + lw * ea * cq;
            let solved = step.solve_many(&-self.explicit(s, &phi))?;
            za = lw * pw + lv * pv + solved - freq;
            zw = pw + za * cq;
            zv = pv + za * cv;
            if k > 0 {
                let (ew, ev, ea) = self.known(s, &phi, false);
                at(
                    s,
                    &Total {
                        w: zw + ew,
                        wd: zv + ev,
                        wdd: za + ea,
                        phi,
                    },
                );
            }
        }
        Some((zw, zv))
    }

    /// Lift, torque and power at state s with their derivatives, by dual
    /// numbers through the residual's own code.
    fn sample(&self, s: &State, d: &Total) -> Sample {
        let m = self.model;
        let w = Self::jets(&s.w, &d.w);
        let (wd, wdd) = (Self::jets(&s.wd, &d.wd), Self::jets(&s.wdd, &d.wdd));
        let (ka, kp) = (Jet::seed(m.k_alpha, 0), Jet::seed(m.k_phi, 1));
        let springs = m.spring_force(ka, kp, d.phi[0], &w);
        let i = dof::PHI_W;
        // Q_φ: the φ_w row of the residual (rigid; the plate energy has no
        // φ_w row) or the series spring's k_φ(φ − φ_w) (compliant, where
        // only the aerodynamics are needed, for the lift).
        let (lift, spring_or_wing) = if m.is_rigid() {
            let (inertial, aero, lift) = m.dynamics(&w, &wd, &wdd);
            (lift, inertial[i] - aero[i] + springs[i])
        } else {
            let frame = Frame::new(&w, &wd);
            (m.aerodynamic(&frame, &w, &wd, &wdd).1, -springs[i])
        };
        let torque = spring_or_wing + d.phi[2] * m.driver_inertia;
        Sample {
            lift: lift[0] + lift[1] + lift[2] + lift[3],
            torque,
            power: torque * d.phi[1],
        }
    }
}

/// The cycle means, ratios and peaks of the samples and their derivatives.
fn reduce(model: &Model, samples: &[Sample], variables: &[DesignVariable]) -> Gradient {
    let n = samples.len() as f64;
    let mean = |f: &dyn Fn(&Sample) -> J| samples.iter().fold(J::from(0.0), |a, s| a + f(s)) / n;
    let lift = mean(&|s| s.lift);
    let power = mean(&|s| s.power);
    let positive = mean(&|s| if s.power.v > 0.0 { s.power } else { J::from(0.0) });
    let peak = |f: &dyn Fn(&Sample) -> J| {
        samples
            .iter()
            .map(f)
            .fold(None, |m: Option<J>, v| match m {
                Some(m) if m.v >= v.v => Some(m),
                _ => Some(v),
            })
            .unwrap_or(J::from(f64::NAN))
    };
    let torque = peak(&|s| if s.torque.v < 0.0 { -s.torque } else { s.torque });
    let peak_power = peak(&|s| s.power);
    let q = [lift, power, positive, lift / power, lift / positive, torque, peak_power];
    let pick = |get: &dyn Fn(&J) -> f64| Quantities {
        mean_lift_n: get(&q[0]),
        mean_power_w: get(&q[1]),
        mean_positive_power_w: get(&q[2]),
        lift_per_power_n_per_w: get(&q[3]),
        lift_per_positive_power_n_per_w: get(&q[4]),
        peak_driver_torque_nm: get(&q[5]),
        peak_driver_power_w: get(&q[6]),
    };
    let chosen: Vec<DesignVariable> = if variables.is_empty() {
        VARIABLES.to_vec()
    } else {
        variables.to_vec()
    };
    let index = |v: DesignVariable| VARIABLES.iter().position(|&x| x == v).unwrap_or(0);
    let value = |v: DesignVariable| match v {
        DesignVariable::KAlpha => model.k_alpha,
        DesignVariable::KPhi => model.k_phi,
        DesignVariable::Amplitude => model.drive.amplitude.to_degrees(),
        DesignVariable::Frequency => model.drive.frequency,
    };
    Gradient {
        values: pick(&|j| j.v),
        at: chosen.iter().map(|&v| value(v)).collect(),
        derivatives: chosen
            .iter()
            .map(|&v| (v, pick(&|j| j.d[index(v)])))
            .collect(),
    }
}

/// One variable and quantity of [`check_gradient`]: the exact derivative
/// beside central differences of [`simulate`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckRow {
    pub variable: DesignVariable,
    pub quantity: &'static str,
    pub exact: f64,
    /// (relative step, central difference, |difference − exact| / max(|exact|, |difference|)).
    pub central: Vec<(f64, f64, f64)>,
}

/// The relative steps [`check_gradient`] takes by default.
pub const CHECK_STEPS: [f64; 3] = [1e-3, 1e-4, 1e-5];

/// The exact derivatives at `params` beside central differences of
/// [`simulate`] at each relative step (two warm-started simulations per
/// variable and step, from the periodic state): the user's own check, in
/// the manner of OpenMDAO's `check_totals`. Where a step's difference
/// disagrees with its neighbours the perturbed search found another orbit,
/// or the quantity is non-smooth there (a peak changing sample).
pub fn check_gradient(
    params: &Params,
    variables: &[DesignVariable],
    steps: &[f64],
) -> Result<(SimResult, Gradient, Vec<CheckRow>), GradientError> {
    let (r, g) = simulate_with_gradient(params, variables)?;
    let mut rows = Vec::new();
    for ((v, d), &x) in g.derivatives.iter().zip(&g.at) {
        let mut diffs = Vec::new();
        for &rel in steps {
            let h = rel * if x == 0.0 { 1.0 } else { x.abs() };
            let at = |s: f64| -> Result<[(&'static str, f64); 7], GradientError> {
                let mut p = params.clone();
                v.set(&mut p, x + s * h);
                Ok(Quantities::of(&crate::simulate::simulate_from(&p, &r.periodic_state)?).named())
            };
            let (a, b) = (at(1.0)?, at(-1.0)?);
            diffs.push((rel, std::array::from_fn::<f64, 7, _>(|i| (a[i].1 - b[i].1) / (2.0 * h))));
        }
        for (i, (name, exact)) in d.named().into_iter().enumerate() {
            let central = diffs
                .iter()
                .map(|(rel, q)| {
                    let big = exact.abs().max(q[i].abs());
                    let e = if big > 0.0 { (q[i] - exact).abs() / big } else { 0.0 };
                    (*rel, q[i], e)
                })
                .collect();
            rows.push(CheckRow { variable: *v, quantity: name, exact, central });
        }
    }
    Ok((r, g, rows))
}
