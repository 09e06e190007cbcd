//! One flapping cycle: from a cycle-start state (w, ẇ) at t = 0, take the
//! consistent ẅ, march `steps` Newmark steps to t = T, and record the time
//! histories (the cycle map X(0) ↦ X(T) of the periodic search), optionally
//! with its Jacobian, the monodromy matrix ∂X(T)/∂X(0).
//!
//! Tangent propagation: with (δw, δẇ, δẅ) the derivatives of the state with
//! respect to X(0) = (w0, ẇ0) (7 × 14 each), a Newmark step's equations
//! f(w_p + βΔt² ẅ₊, ẇ_p + γΔt ẅ₊, ẅ₊) = 0 differentiate to
//!
//! S δẅ₊ = −(∂f/∂w δw_p + ∂f/∂ẇ δẇ_p),  δw₊ = δw_p + βΔt² δẅ₊,  δẇ₊ = δẇ_p + γΔt δẅ₊,
//!
//! with S the step matrix at the converged new state (already factorised for
//! the next step's Newton iteration) and (δw_p, δẇ_p) the explicit Newmark
//! parts of the previous tangent. The start uses S = ∂f/∂ẅ (δẅ(0) from the
//! consistent acceleration). This is the exact derivative of the discrete
//! cycle map (up to the Newton tolerance of each step); the rigid thorax's
//! prescribed φ_w has zero tangent.
//!
//! Half-period symmetry ([`Options::mirror`]): where the equations have one
//! ([`Dynamics::half_period_reflection`], R), the partial derivatives at a
//! state of the second half are R ∂f R of those at the reflected state half
//! a period earlier, exactly when the two states are each other's mirror
//! images, as on a symmetric periodic orbit. A second-half step whose
//! converged (w, ẇ) is within the given distance of the reflected
//! first-half state (scaled ∞-norm as X, rates / 2πf; its ẅ follows from
//! them) takes those instead of building its own; the largest such
//! distance is [`Marched::mirror_offset`], the monodromy's departure from
//! the exact derivative being of that order (docs/numerics.md,
//! *Half-period symmetry*).

use super::newmark::{nan_max, Carry, Jacobian, Newmark, StepError};
use super::state::{Scale, State};
use super::record::{Stats, TimeSeries};
use super::dynamics::Dynamics;
use crate::physics::model::{Model, Tangent};
use crate::physics::{dof, DofMat, DofVec, NDOF};

pub use super::state::{Monodromy, Sens, NX};

/// A cycle's step data ([`Marched::local`], [`Marched::matrices`]), held
/// apart from its states while a search reuses them.
#[derive(Clone, Debug, Default)]
pub struct Steps {
    pub local: Vec<Sens>,
    pub matrices: Vec<Jacobian>,
}

/// The step data at one instant: L_k and S_k, or for a second-half instant
/// of a symmetric orbit those of the instant half a period earlier seen
/// through the reflection R (`r`): R L (R ⊕ R) and R S R (module docs).
#[derive(Clone, Copy, Debug)]
pub struct StepAt<'a> {
    pub local: Sens,
    jac: &'a Jacobian,
    r: Option<DofVec>,
}

impl StepAt<'_> {
    /// Solve S_k X = B.
    pub fn solve_many<const C: usize>(
        &self,
        b: &nalgebra::SMatrix<f64, NDOF, C>,
    ) -> Option<nalgebra::SMatrix<f64, NDOF, C>> {
        let Some(r) = self.r else {
            return self.jac.solve_many(b);
        };
        let flip = |m: &nalgebra::SMatrix<f64, NDOF, C>| {
            nalgebra::SMatrix::<f64, NDOF, C>::from_fn(|i, j| r[i] * m[(i, j)])
        };
        self.jac.solve_many(&flip(b)).map(|x| flip(&x))
    }
}

/// The end state of a cycle and its recorded histories.
#[derive(Clone, Debug)]
pub struct Cycle {
    pub end: State,
    pub series: TimeSeries,
    /// ∂X(T)/∂X(0), when requested ([`Options::sensitivity`]).
    pub monodromy: Option<Monodromy>,
}

/// How to march a cycle.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options<'a> {
    /// Propagate the tangents: the monodromy matrix and each step's δẅ.
    pub sensitivity: bool,
    /// An earlier cycle of the same model and step count whose ẅ at each
    /// instant, corrected to first order by the step sensitivities L_k,
    /// ẅ_k ≈ ẅ_k,ref + L_k (p_k − p_k,ref), is the Newton start of each
    /// step, with p_k = (w_p, ẇ_p) the explicit Newmark part of the step
    /// (known before it is solved; the default start is
    /// [`Newmark::extrapolate`]). The start is off by O(|p − p_ref|²),
    /// whatever made the two cycles differ (their start states or the
    /// Newton errors of earlier steps), so near a periodic orbit a step
    /// converges in one iteration; only the start changes, not the
    /// solution. A step whose Newton iteration fails from its start is
    /// solved once more from the other one (or from ẅ of the last step)
    /// with a fresh matrix.
    pub reference: Option<&'a Marched>,
    /// L_k = ∂ẅ_k/∂p_k at each instant (`Marched::local` of the reference
    /// or of an earlier cycle near it); empty for a zeroth-order start.
    pub local: &'a [Sens],
    /// The factorised step matrices S_k of an earlier cycle at each instant
    /// (`Marched::matrices`), each step's first Newton matrix in place of
    /// the one carried over from the previous step: exact at the same
    /// instant of a nearby cycle, so modified Newton contracts by O(|ΔX|)
    /// (the carried one is a step Δt away, where the stiff modes have
    /// turned); empty (or of another step count) to carry the matrix over.
    /// Only with these does a step's first Newton iteration use the previous
    /// step's contraction estimate ([`super::newmark::Carry::eta`]).
    pub matrices: &'a [Jacobian],
    /// With sensitivities, how far (scaled ∞-norm of (w, ẇ)) from the
    /// reflected first-half state a second-half step may be to take its
    /// partial derivatives (module docs); `None` builds every step's own
    /// (the exact derivative).
    pub mirror: Option<f64>,
}

impl Options<'_> {
    /// A plain cycle.
    pub fn plain() -> Options<'static> {
        Options::default()
    }

    /// A cycle with its monodromy matrix.
    pub fn with_monodromy() -> Options<'static> {
        Options {
            sensitivity: true,
            ..Options::default()
        }
    }
}

/// A marched cycle: its states at t = Δt, …, T (the histories are evaluated
/// from them only for the cycle that is reported, [`Marched::series`]).
#[derive(Clone, Debug)]
pub struct Marched {
    /// The cycle-start state X(0) = (w, ẇ) and its consistent ẅ.
    pub start: State,
    pub end: State,
    pub states: Vec<State>,
    pub monodromy: Option<Monodromy>,
    /// The step sensitivities L_k = ∂ẅ_k/∂(w_p, ẇ_p) = −S⁻¹ (∂f/∂w, ∂f/∂ẇ)
    /// at t = 0, Δt, …, T (empty without sensitivities; for the periodic
    /// search's final cycle on the half-period map, to T/2 only:
    /// [`Marched::step_at`]).
    pub local: Vec<Sens>,
    /// The step matrices S_k at the same instants, factorised (the tangent
    /// propagation builds them anyway).
    pub matrices: Vec<Jacobian>,
    /// The largest distance between a second-half state and the reflected
    /// first-half state whose partial derivatives it took ([`Options::mirror`];
    /// 0 when none did: the monodromy is then the exact derivative).
    pub mirror_offset: f64,
}

impl Marched {
    /// The recorded histories, with the forces at each accepted state.
    pub fn series(&self, model: &Model) -> TimeSeries {
        let mut series = TimeSeries::with_capacity(self.states.len());
        for s in &self.states {
            series.push(model, s);
        }
        series
    }

    /// The step data at instant k of a cycle of `steps` steps: its own, or
    /// where it reaches only T/2, for k > steps/2 the mirror image
    /// (reflection `r`, [`Dynamics::half_period_reflection`]) of that at
    /// k − steps/2.
    pub fn step_at(&self, k: usize, steps: usize, r: Option<&DofVec>) -> Option<StepAt<'_>> {
        let half = steps / 2;
        if self.local.len() == steps + 1 || k <= half {
            let (local, jac) = (*self.local.get(k)?, self.matrices.get(k)?);
            return Some(StepAt { local, jac, r: None });
        }
        let r = *r.filter(|_| steps.is_multiple_of(2) && self.local.len() == half + 1)?;
        let (l, jac) = (self.local.get(k - half)?, self.matrices.get(k - half)?);
        let local = Sens::from_fn(|i, j| r[i] * l[(i, j)] * r[j % NDOF]);
        Some(StepAt { local, jac, r: Some(r) })
    }

    fn into_cycle(self, model: &Model) -> Cycle {
        Cycle {
            series: self.series(model),
            end: self.end,
            monodromy: self.monodromy,
        }
    }

    /// The Newton start at instant k (0 = the cycle start) of a step whose
    /// explicit part is p = (w_p, ẇ_p) (coefficients c of ẅ₊ in w₊ and
    /// ẇ₊), when this cycle is its reference.
    fn guess(&self, k: usize, local: &[Sens], (wp, vp): (&DofVec, &DofVec), c: (f64, f64)) -> DofVec {
        let s = if k == 0 { &self.start } else { &self.states[k - 1] };
        match local.get(k) {
            Some(l) => {
                // The reference's explicit part, from w₊ = w_p + c_q ẅ₊.
                let dw = wp - (s.w - s.wdd * c.0);
                let dv = vp - (s.wd - s.wdd * c.1);
                let dp = nalgebra::SVector::<f64, NX>::from_fn(|i, _| {
                    if i < NDOF {
                        dw[i]
                    } else {
                        dv[i - NDOF]
                    }
                });
                s.wdd + l * dp
            }
            None => s.wdd,
        }
    }
}

/// A failed step within a cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleError {
    pub step: usize,
    pub error: StepError,
}

/// Run one cycle of `steps` steps from (w0, ẇ0) at t = 0 and record it. The
/// series holds the states at t = Δt, 2Δt, …, T (one period, each instant
/// once).
pub fn run(
    model: &Model,
    nm: &Newmark,
    steps: usize,
    (w0, wd0): (&DofVec, &DofVec),
    opts: Options,
    stats: &mut Stats,
) -> Result<Cycle, CycleError> {
    Ok(march(model, nm, steps, (w0, wd0), opts, stats)?.into_cycle(model))
}

/// The tangent (δw, δẇ, δẅ) of the current state.
struct Tangents {
    w: Sens,
    wd: Sens,
    wdd: Sens,
}

impl Tangents {
    /// δX(0) = identity (the prescribed φ_w of the rigid thorax excluded).
    fn start(model: &impl Dynamics) -> Tangents {
        let mut w = Sens::zeros();
        let mut wd = Sens::zeros();
        for i in 0..NDOF {
            w[(i, i)] = 1.0;
            wd[(i, NDOF + i)] = 1.0;
        }
        if model.pinned() {
            w.row_mut(dof::PHI_W).fill(0.0);
            wd.row_mut(dof::PHI_W).fill(0.0);
        }
        Tangents {
            w,
            wd,
            wdd: Sens::zeros(),
        }
    }

    /// Solve S δẅ = −(f_w δw_p + f_ẇ δẇ_p) and complete the step with
    /// coefficients (c_q, c_v) (zero for the start, where δw = δw_p).
    /// Returns the step sensitivity L = −S⁻¹ (f_w, f_ẇ) (δẅ = L (δw_p,
    /// δẇ_p), solved apart so the monodromy keeps its own rounding).
    fn advance(
        &mut self,
        model: &impl Dynamics,
        t: &Tangent,
        jac: &Jacobian,
        (wp, vp): (Sens, Sens),
        (c_q, c_v): (f64, f64),
    ) -> Option<Sens> {
        let mut f = Sens::zeros();
        f.fixed_columns_mut::<NDOF>(0).copy_from(&-t.f_w);
        f.fixed_columns_mut::<NDOF>(NDOF).copy_from(&-t.f_wd);
        let mut rhs = -(t.f_w * wp + t.f_wd * vp);
        if model.pinned() {
            f.row_mut(dof::PHI_W).fill(0.0);
            rhs.row_mut(dof::PHI_W).fill(0.0);
        }
        let l = jac.solve_many(&f)?;
        let a = jac.solve_many(&rhs)?;
        self.w = wp + a * c_q;
        self.wd = vp + a * c_v;
        self.wdd = a;
        Some(l)
    }

    fn monodromy(&self) -> Monodromy {
        let mut m = Monodromy::zeros();
        m.fixed_rows_mut::<NDOF>(0).copy_from(&self.w);
        m.fixed_rows_mut::<NDOF>(NDOF).copy_from(&self.wd);
        m
    }
}

/// The partial derivatives a sensitivity cycle takes at each converged state:
/// its own, or (half-period symmetry, [`Options::mirror`]) those of the
/// reflected state half a period earlier.
struct Partials {
    /// The reflection signs r, the signs r_i r_j of R ∂f R and the
    /// distance to use them within.
    mirror: Option<(DofVec, DofMat, f64)>,
    scale: Scale,
    half: usize,
    /// The first half's states and partial derivatives, t = 0, …, T/2.
    first: Vec<(State, Tangent)>,
    offset: f64,
}

impl Partials {
    fn new(model: &impl Dynamics, steps: usize, mirror: Option<f64>) -> Partials {
        let r = model.half_period_reflection().filter(|_| steps.is_multiple_of(2));
        let mirror = r.zip(mirror).map(|(r, limit)| (r, r * r.transpose(), limit));
        Partials {
            mirror,
            scale: Scale::of(model),
            half: steps / 2,
            first: Vec::with_capacity(if mirror.is_some() { steps / 2 + 1 } else { 0 }),
            offset: 0.0,
        }
    }

    /// The scaled distance of state s from the mirror image of p.
    fn distance(&self, r: &DofVec, s: &State, p: &State) -> f64 {
        let sc = &self.scale;
        (0..NDOF)
            .map(|i| {
                let f = sc.factor(i);
                let a = (s.w[i] - r[i] * p.w[i]) / f;
                let b = (s.wd[i] - r[i] * p.wd[i]) / (f * sc.rate);
                a.abs().max(b.abs())
            })
            .fold(0.0, nan_max)
    }

    /// The partial derivatives at the converged state of instant k.
    fn at(&mut self, model: &impl Dynamics, k: usize, s: &State, stats: &mut Stats) -> Tangent {
        let Some((r, rr, limit)) = self.mirror else {
            return own(model, s, stats);
        };
        if k < self.half {
            let t = own(model, s, stats);
            self.first.push((*s, t));
            return t;
        }
        let (p, t) = self.first[k - self.half];
        let d = self.distance(&r, s, &p);
        let tangent = if d <= limit {
            self.offset = self.offset.max(d);
            Tangent {
                f_w: t.f_w.component_mul(&rr),
                f_wd: t.f_wd.component_mul(&rr),
                f_wdd: t.f_wdd.component_mul(&rr),
            }
        } else {
            own(model, s, stats)
        };
        if k == self.half {
            // The partner of instant T.
            self.first.push((*s, tangent));
        }
        tangent
    }
}

/// The partial derivatives built at the state.
fn own(model: &impl Dynamics, s: &State, stats: &mut Stats) -> Tangent {
    stats.jacobians += 1;
    model.tangent(&s.w, &s.wd, &s.wdd)
}

/// March one cycle from (w0, ẇ0) as `opts` says.
pub fn march(
    model: &impl Dynamics,
    nm: &Newmark,
    steps: usize,
    (w0, wd0): (&DofVec, &DofVec),
    opts: Options,
    stats: &mut Stats,
) -> Result<Marched, CycleError> {
    let err = |step| move |error| CycleError { step, error };
    let sensitivity = opts.sensitivity;
    let reference = opts.reference.filter(|r| r.states.len() == steps);
    let given = if opts.matrices.len() == steps + 1 {
        opts.matrices
    } else {
        &[]
    };
    let guess = |k: usize, p: (&DofVec, &DofVec), c| reference.map(|r| r.guess(k, opts.local, p, c));
    let mut j0 = Carry {
        jac: given.first().cloned(),
        eta: None,
    };
    let first = nm
        .initial(
            model,
            0.0,
            (w0, wd0),
            &guess(0, (w0, wd0), (0.0, 0.0)).unwrap_or_else(DofVec::zeros),
            &mut j0,
            stats,
        )
        .map_err(err(0))?;
    // Only a cycle with sensitivities takes partial derivatives; S at each
    // converged state is also the next step's first Newton matrix.
    let mut tangents = sensitivity.then(|| Propagation::new(model, steps, opts.mirror));
    let mut propagate = |k: usize, st: &State, carry: &mut Carry, stats: &mut Stats| {
        if let Some(p) = tangents.as_mut() {
            carry.jac = Some(p.at(model, nm, k, st, stats)?);
        }
        Ok(())
    };
    propagate(0, &first, &mut j0, stats)?;
    let mut s = first;
    let mut states = Vec::with_capacity(steps);
    let mut carry = Carry::default();
    let mut prev = None;
    for k in 1..=steps {
        let plain = Newmark::extrapolate(&s, prev.as_ref());
        // The explicit part is needed only for a start from the reference.
        let g = match reference {
            Some(_) => {
                let (wp, vp) = nm.predict(&s.w, &s.wd, &s.wdd);
                guess(k, (&wp, &vp), nm.coefficients()).unwrap_or(plain)
            }
            None => plain,
        };
        match given.get(k) {
            Some(m) => carry.jac = Some(m.clone()),
            // A carried matrix's contraction varies from step to step: the
            // first iteration's η test only with the matrices of an
            // earlier cycle at the same instants.
            None => carry.eta = None,
        }
        let st = match nm.step(model, &s, &g, &mut carry, stats) {
            Ok(st) => st,
            // Newton diverged from its start: once more from the other
            // start (the extrapolation, or ẅ of the last step) with a
            // freshly built matrix; the first failure is the one reported.
            Err(first) => {
                carry = Carry::default();
                let other = if g == plain { s.wdd } else { plain };
                nm.step(model, &s, &other, &mut carry, stats)
                    .map_err(|_| CycleError { step: k, error: first })?
            }
        };
        propagate(k, &st, &mut carry, stats)?;
        prev = Some(s.wdd);
        states.push(st);
        s = st;
    }
    let mut cycle = Marched {
        start: first,
        end: s,
        states,
        monodromy: None,
        local: Vec::new(),
        matrices: Vec::new(),
        mirror_offset: 0.0,
    };
    if let Some(p) = tangents {
        p.finish(&mut cycle);
    }
    Ok(cycle)
}

/// The step data and monodromy of an already marched cycle at its states
/// as they are (no step solved again; partial derivatives mirrored as
/// `mirror` says, [`Options::mirror`]): what [`march`] with sensitivities
/// would have built along the same states.
pub fn linearise(
    model: &impl Dynamics,
    nm: &Newmark,
    cycle: &Marched,
    mirror: Option<f64>,
    stats: &mut Stats,
) -> Result<Marched, CycleError> {
    let mut p = Propagation::new(model, cycle.states.len(), mirror);
    for (k, s) in std::iter::once(&cycle.start).chain(&cycle.states).enumerate() {
        p.at(model, nm, k, s, stats)?;
    }
    let mut out = Marched {
        local: Vec::new(),
        matrices: Vec::new(),
        ..cycle.clone()
    };
    p.finish(&mut out);
    Ok(out)
}

/// The tangent propagation along a cycle's converged states.
struct Propagation {
    partials: Partials,
    tangents: Tangents,
    local: Vec<Sens>,
    matrices: Vec<Jacobian>,
}

impl Propagation {
    fn new(model: &impl Dynamics, steps: usize, mirror: Option<f64>) -> Propagation {
        Propagation {
            partials: Partials::new(model, steps, mirror),
            tangents: Tangents::start(model),
            local: Vec::with_capacity(steps + 1),
            matrices: Vec::with_capacity(steps + 1),
        }
    }

    /// S at the converged state of instant k from its partial derivatives,
    /// and the tangent step with it. The start's tangent is δX(0) itself
    /// (δw = δw_p).
    fn at(
        &mut self,
        model: &impl Dynamics,
        nm: &Newmark,
        k: usize,
        st: &State,
        stats: &mut Stats,
    ) -> Result<Jacobian, CycleError> {
        let tg = &mut self.tangents;
        let (explicit, c) = if k == 0 {
            ((tg.w, tg.wd), (0.0, 0.0))
        } else {
            (nm.predict(&tg.w, &tg.wd, &tg.wdd), nm.coefficients())
        };
        let t = self.partials.at(model, k, st, stats);
        let jac = nm.matrix_of(model, &t, c, stats);
        let singular = CycleError {
            step: k,
            error: StepError::NonFinite { coordinate: None },
        };
        self.local.push(tg.advance(model, &t, &jac, explicit, c).ok_or(singular)?);
        self.matrices.push(jac.clone());
        Ok(jac)
    }

    /// The monodromy, step data and mirror offset, into `cycle`.
    fn finish(self, cycle: &mut Marched) {
        cycle.monodromy = Some(self.tangents.monodromy());
        (cycle.local, cycle.matrices) = (self.local, self.matrices);
        cycle.mirror_offset = self.partials.offset;
    }
}
