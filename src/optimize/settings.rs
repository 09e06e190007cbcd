//! Run settings, stop reasons and errors shared by every method.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::problem::DynProblem;

/// The optimisation method: the one list of names, used by the problem
/// file (`optimize.method`, serde), the command line (`--method`, parsed by
/// [`FromStr`]) and the JSON output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// argmin's Nelder–Mead simplex on an exact-penalty merit, with restarts.
    NelderMead,
    /// argmin's particle swarm on the same merit, swarm evaluated in parallel.
    Pso,
    /// Derivative-free SQP trust-region method on quadratic models (COBYQA-like).
    Surrogate,
    /// A short particle swarm, then the surrogate method from its best point.
    Hybrid,
    /// Local solve, space-filling design, RBF exploration, and the surrogate
    /// method polishing every promising basin.
    Global,
    /// Gradient-based SQP: damped-BFGS Hessian, QP by Clarabel, l1-merit
    /// line search, KKT stopping test (forward differences where the
    /// problem gives no gradient).
    Sqp,
}

impl Method {
    /// Every method, in documentation order.
    pub const ALL: [Method; 6] = [
        Method::NelderMead,
        Method::Pso,
        Method::Surrogate,
        Method::Hybrid,
        Method::Global,
        Method::Sqp,
    ];

    /// The kebab-case name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::NelderMead => "nelder-mead",
            Method::Pso => "pso",
            Method::Surrogate => "surrogate",
            Method::Hybrid => "hybrid",
            Method::Global => "global",
            Method::Sqp => "sqp",
        }
    }

    fn valid_names() -> String {
        Method::ALL
            .iter()
            .map(|m| format!("\"{}\"", m.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = OptError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        Method::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(t))
            .ok_or_else(|| OptError::UnknownMethod {
                name: s.to_string(),
                valid: Method::valid_names(),
            })
    }
}

/// Settings of one run. `Settings::default()` is a sensible start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The optimizer; default `global` (one basin per local solve is not
    /// enough on multimodal problems, docs/optimizers.md).
    pub method: Method,
    /// Maximum number of real (non-memoised) evaluations; never exceeded
    /// (default 100, the global method's budget on the wing).
    pub budget: usize,
    /// Seed of every random choice (PSO swarm); equal seeds give equal runs.
    pub seed: u64,
    /// Relative tolerance: Nelder–Mead's simplex spread of merit values,
    /// the final trust-region radius `tol · max(uᵢ − lᵢ)` of the surrogate,
    /// and sqp's KKT residual and shortest step (unit box).
    pub tol: f64,
    /// Start point (default: the centre of the box); must lie in the box.
    pub start: Option<Vec<f64>>,
    /// Initial step (simplex size, trust-region radius); default
    /// `min(1, 0.2 · min(uᵢ − lᵢ))`.
    pub initial_radius: Option<f64>,
    /// PSO swarm size; default `max(10, 5n)`.
    pub swarm_size: Option<usize>,
    /// Share of the budget the hybrid method spends on PSO, in (0, 1).
    pub hybrid_share: f64,
    /// Penalty weight μ of the fixed exact penalty used by Nelder–Mead and
    /// PSO (the surrogate adapts its own μ from multiplier estimates).
    pub penalty: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            method: Method::Global,
            budget: 100,
            seed: 0,
            tol: 1e-6,
            start: None,
            initial_radius: None,
            swarm_size: None,
            hybrid_share: 0.3,
            penalty: 10.0,
        }
    }
}

/// A builder over the defaults: the options every method reads, then the
/// ones only some methods read, each named for its method.
///
/// ```
/// use flapopt::{Method, Settings};
/// let s = Settings::new(Method::Pso).budget(40).seed(3).pso_swarm_size(12);
/// assert_eq!((s.budget, s.seed, s.swarm_size), (40, 3, Some(12)));
/// ```
impl Settings {
    /// The defaults with `method`.
    pub fn new(method: Method) -> Settings {
        Settings {
            method,
            ..Settings::default()
        }
    }

    /// Every method: the evaluation budget ([`Settings::budget`]).
    pub fn budget(mut self, budget: usize) -> Settings {
        self.budget = budget;
        self
    }

    /// Every method: the seed of the random choices ([`Settings::seed`]).
    pub fn seed(mut self, seed: u64) -> Settings {
        self.seed = seed;
        self
    }

    /// Nelder–Mead and the surrogate: the relative tolerance
    /// ([`Settings::tol`]).
    pub fn tol(mut self, tol: f64) -> Settings {
        self.tol = tol;
        self
    }

    /// Every method: the start point ([`Settings::start`]).
    pub fn start(mut self, start: Vec<f64>) -> Settings {
        self.start = Some(start);
        self
    }

    /// Nelder–Mead and the surrogate: the initial step
    /// ([`Settings::initial_radius`]).
    pub fn initial_radius(mut self, radius: f64) -> Settings {
        self.initial_radius = Some(radius);
        self
    }

    /// PSO (and the PSO phase of hybrid): the swarm size
    /// ([`Settings::swarm_size`]).
    pub fn pso_swarm_size(mut self, n: usize) -> Settings {
        self.swarm_size = Some(n);
        self
    }

    /// Hybrid: the share of the budget spent on PSO
    /// ([`Settings::hybrid_share`]).
    pub fn hybrid_share(mut self, share: f64) -> Settings {
        self.hybrid_share = share;
        self
    }

    /// Nelder–Mead and PSO: the exact-penalty weight μ
    /// ([`Settings::penalty`]).
    pub fn penalty(mut self, mu: f64) -> Settings {
        self.penalty = mu;
        self
    }
}

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum StopReason {
    /// The evaluation budget (or PSO's iteration count derived from it) is spent.
    Budget,
    /// A step-size tolerance was reached (trust radius / simplex size).
    Tolerance,
    /// The method's own convergence test passed (stationary merit).
    Converged,
    /// No progress is possible (e.g. every restart failed to improve).
    Stalled,
    /// An observer stopped the run (Ctrl-C, a time limit).
    Interrupted,
    /// PSO: a fresh swarm evaluated no new point (all its particles on
    /// points already evaluated), so the budget cannot be spent.
    Collapsed,
}

impl StopReason {
    /// The kebab-case name used in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Budget => "budget",
            StopReason::Tolerance => "tolerance",
            StopReason::Converged => "converged",
            StopReason::Stalled => "stalled",
            StopReason::Interrupted => "interrupted",
            StopReason::Collapsed => "collapsed",
        }
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Errors of [`optimize`](super::optimize): bad settings or problem, or an
/// internal solver error. Failed evaluations are not errors.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OptError {
    /// A method name that is none of [`Method::ALL`].
    #[error("unknown method \"{name}\"; valid methods are {valid}")]
    UnknownMethod {
        /// The name given.
        name: String,
        /// The valid names, quoted.
        valid: String,
    },
    /// `budget` is 0.
    #[error("the evaluation budget must be at least 1")]
    ZeroBudget,
    /// The problem has no variables.
    #[error("problem has dimension 0")]
    ZeroDimension,
    /// The bounds' lengths differ from the dimension.
    #[error("bounds have lengths {lower} and {upper}, expected {expected}")]
    BoundsLength {
        /// The dimension.
        expected: usize,
        /// Length of the lower bounds.
        lower: usize,
        /// Length of the upper bounds.
        upper: usize,
    },
    /// A variable's bounds are not finite with lower < upper.
    #[error("bounds of variable {index} are invalid: lower {lower}, upper {upper} (need finite lower < upper)")]
    InvalidBounds {
        /// The variable (0-based).
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// The start point's length differs from the dimension.
    #[error("start point has length {got}, expected {expected}")]
    StartLength {
        /// The dimension.
        expected: usize,
        /// The start point's length.
        got: usize,
    },
    /// A start component outside its bounds.
    #[error("start point component {index} = {value} lies outside [{lower}, {upper}]")]
    StartOutOfBounds {
        /// The component (0-based).
        index: usize,
        /// Its value.
        value: f64,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A setting out of its range (the message names it).
    #[error("invalid setting: {0}")]
    InvalidSetting(String),
    /// A solver failed internally.
    #[error("internal solver error: {0}")]
    Solver(String),
}

/// Validated box of a problem.
#[derive(Clone, Debug)]
pub struct Bounds {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

impl Bounds {
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    pub fn min_range(&self) -> f64 {
        self.ranges().fold(f64::INFINITY, f64::min)
    }

    pub fn max_range(&self) -> f64 {
        self.ranges().fold(0.0, f64::max)
    }

    fn ranges(&self) -> impl Iterator<Item = f64> + '_ {
        self.lower.iter().zip(&self.upper).map(|(l, u)| u - l)
    }

    /// Projection onto the box (non-finite components go to the centre).
    pub fn project(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&v, (&l, &u))| {
                if v.is_finite() {
                    v.clamp(l, u) + 0.0 // + 0.0 turns −0.0 into 0.0
                } else {
                    0.5 * (l + u)
                }
            })
            .collect()
    }

    /// True when `x` lies in the box (bounds included).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(&v, (&l, &u))| l <= v && v <= u)
    }

    /// The sub-box of half-width `r · (uᵢ − lᵢ)` around `x`, cut to the box.
    pub fn around(&self, x: &[f64], r: f64) -> Bounds {
        let (lower, upper) = x
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&v, (&l, &u))| ((v - r * (u - l)).max(l), (v + r * (u - l)).min(u)))
            .unzip();
        Bounds { lower, upper }
    }

    /// `x` in unit coordinates (uᵢ − lᵢ scaled to 1).
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&v, (&l, &u))| (v - l) / (u - l))
            .collect()
    }

    /// The point at unit coordinates `u`.
    pub fn at_unit(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&v, (&l, &u))| l + v * (u - l))
            .collect()
    }

    pub fn centre(&self) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| 0.5 * (l + u))
            .collect()
    }
}

impl Settings {
    /// Checks the settings against the problem; returns the box.
    pub(crate) fn validate(&self, problem: &dyn DynProblem) -> Result<Bounds, OptError> {
        if self.budget == 0 {
            return Err(OptError::ZeroBudget);
        }
        let n = problem.dimension();
        if n == 0 {
            return Err(OptError::ZeroDimension);
        }
        let (lower, upper) = problem.bounds();
        if lower.len() != n || upper.len() != n {
            return Err(OptError::BoundsLength {
                expected: n,
                lower: lower.len(),
                upper: upper.len(),
            });
        }
        for (index, (&l, &u)) in lower.iter().zip(&upper).enumerate() {
            if !(l.is_finite() && u.is_finite() && l < u) {
                return Err(OptError::InvalidBounds {
                    index,
                    lower: l,
                    upper: u,
                });
            }
        }
        if let Some(start) = &self.start {
            if start.len() != n {
                return Err(OptError::StartLength {
                    expected: n,
                    got: start.len(),
                });
            }
            for (index, &value) in start.iter().enumerate() {
                // `!(a <= v <= b)` also rejects NaN.
                if !(lower[index] <= value && value <= upper[index]) {
                    return Err(OptError::StartOutOfBounds {
                        index,
                        value,
                        lower: lower[index],
                        upper: upper[index],
                    });
                }
            }
        }
        if !(self.tol > 0.0 && self.tol.is_finite()) {
            return Err(OptError::InvalidSetting(format!(
                "tol must be positive and finite, got {}",
                self.tol
            )));
        }
        if let Some(r) = self.initial_radius {
            if !(r > 0.0 && r.is_finite()) {
                return Err(OptError::InvalidSetting(format!(
                    "initial_radius must be positive and finite, got {r}"
                )));
            }
        }
        if self.swarm_size == Some(0) {
            return Err(OptError::InvalidSetting("swarm_size must be ≥ 1".into()));
        }
        if !(self.hybrid_share > 0.0 && self.hybrid_share < 1.0) {
            return Err(OptError::InvalidSetting(format!(
                "hybrid_share must lie in (0, 1), got {}",
                self.hybrid_share
            )));
        }
        if !(self.penalty > 0.0 && self.penalty.is_finite()) {
            return Err(OptError::InvalidSetting(format!(
                "penalty must be positive and finite, got {}",
                self.penalty
            )));
        }
        Ok(Bounds { lower, upper })
    }

    /// Start point: the given one or the centre of the box.
    pub fn start_point(&self, bounds: &Bounds) -> Vec<f64> {
        match &self.start {
            Some(s) => bounds.project(s),
            None => bounds.centre(),
        }
    }

    /// Initial step length (see [`Settings::initial_radius`]).
    pub fn radius(&self, bounds: &Bounds) -> f64 {
        self.initial_radius
            .unwrap_or_else(|| (0.2 * bounds.min_range()).min(1.0))
            .min(0.5 * bounds.min_range())
    }
}
