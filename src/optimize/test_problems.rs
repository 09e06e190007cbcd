//! Hock–Schittkowski test problems as [`ConstrainedProblem`]s.
//!
//! From W. Hock & K. Schittkowski, *Test Examples for Nonlinear Programming
//! Codes*, Lecture Notes in Economics and Mathematical Systems 187,
//! Springer, 1981 (problem numbers as there); definitions, bounds and
//! starts cross-checked against the JuliaSmoothOptimizers
//! `OptimizationProblems.jl` models (`src/hs18.jl` … `src/hs65.jl`). They are stated as
//! minimise f(x) s.t. gᵢ(x) ≥ 0; here the objective is −f (to maximise).
//! Where the original has no (or one-sided) bounds a stated box around the
//! optimum is added, which leaves the optimum unchanged:
//! HS24 0 ≤ x ≤ 10; HS29 −10 ≤ x ≤ 10; HS35 0 ≤ x ≤ 10. HS65's start
//! (−5, 5, 0) is projected into its box, giving (−4.5, 4.5, 0).

use super::problem::{ConstrainedProblem, Evaluation, Gradients};
use super::settings::{Method, Settings};

/// One Hock–Schittkowski problem.
#[derive(Clone, Debug)]
pub struct HsProblem {
    /// "HS18", …
    pub name: &'static str,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Standard start point (projected into the box).
    pub start: Vec<f64>,
    /// Optimal value f* of the minimisation problem.
    pub f_star: f64,
    /// A minimiser x*.
    pub x_star: Vec<f64>,
    /// f(x) to minimise.
    pub f: fn(&[f64]) -> f64,
    /// g(x) ≥ 0.
    pub g: fn(&[f64]) -> Vec<f64>,
}

impl HsProblem {
    /// Solved to relative tolerance `tol`: |f(x) − f*| ≤ tol·|f*|, as used by
    /// the tests and the benchmark (every f* here is nonzero).
    pub fn solved(&self, objective: f64, tol: f64) -> bool {
        (-objective - self.f_star).abs() <= tol * self.f_star.abs()
    }
}

impl ConstrainedProblem for HsProblem {
    type Error = String;
    fn dimension(&self) -> usize {
        self.lower.len()
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (self.lower.clone(), self.upper.clone())
    }

    fn num_constraints(&self) -> usize {
        (self.g)(&self.x_star).len()
    }

    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
        Ok(Evaluation {
            objective: -(self.f)(x),
            constraints: (self.g)(x),
        })
    }
}

/// The stated budget and settings per method used by the test suite and
/// the benchmark on these problems (standard start, seed 1; PSO with a
/// swarm of 40).
pub fn reference_settings(method: Method, p: &HsProblem) -> Settings {
    let (budget, swarm) = match method {
        Method::NelderMead => (1500, None),
        Method::Pso => (10_000, Some(40)),
        Method::Surrogate => (80, None),
        Method::Hybrid => (120, None),
        Method::Global => (120, None),
        Method::Sqp => (80, None),
    };
    Settings {
        method,
        budget,
        seed: 1,
        tol: 1e-10,
        start: Some(p.start.clone()),
        swarm_size: swarm,
        ..Settings::default()
    }
}

const SQRT3: f64 = 1.732_050_807_568_877_2;

pub fn hs18() -> HsProblem {
    HsProblem {
        name: "HS18",
        lower: vec![2.0, 0.0],
        upper: vec![50.0, 50.0],
        start: vec![2.0, 2.0],
        f_star: 5.0,
        x_star: vec![250f64.sqrt(), 2.5f64.sqrt()],
        f: |x| 0.01 * x[0] * x[0] + x[1] * x[1],
        g: |x| vec![x[0] * x[1] - 25.0, x[0] * x[0] + x[1] * x[1] - 25.0],
    }
}

pub fn hs21() -> HsProblem {
    HsProblem {
        name: "HS21",
        lower: vec![2.0, -50.0],
        upper: vec![50.0, 50.0],
        // (−1, −1) projected into the box.
        start: vec![2.0, -1.0],
        f_star: -99.96,
        x_star: vec![2.0, 0.0],
        f: |x| 0.01 * x[0] * x[0] + x[1] * x[1] - 100.0,
        g: |x| vec![10.0 * x[0] - x[1] - 10.0],
    }
}

pub fn hs24() -> HsProblem {
    HsProblem {
        name: "HS24",
        lower: vec![0.0, 0.0],
        upper: vec![10.0, 10.0],
        start: vec![1.0, 0.5],
        f_star: -1.0,
        x_star: vec![3.0, SQRT3],
        f: |x| ((x[0] - 3.0).powi(2) - 9.0) * x[1].powi(3) / (27.0 * SQRT3),
        g: |x| {
            vec![
                x[0] / SQRT3 - x[1],
                x[0] + SQRT3 * x[1],
                6.0 - x[0] - SQRT3 * x[1],
            ]
        },
    }
}

pub fn hs29() -> HsProblem {
    HsProblem {
        name: "HS29",
        lower: vec![-10.0; 3],
        upper: vec![10.0; 3],
        start: vec![1.0, 1.0, 1.0],
        f_star: -16.0 * std::f64::consts::SQRT_2,
        x_star: vec![4.0, 2.0 * std::f64::consts::SQRT_2, 2.0],
        f: |x| -x[0] * x[1] * x[2],
        g: |x| vec![48.0 - x[0] * x[0] - 2.0 * x[1] * x[1] - 4.0 * x[2] * x[2]],
    }
}

pub fn hs30() -> HsProblem {
    HsProblem {
        name: "HS30",
        lower: vec![1.0, -10.0, -10.0],
        upper: vec![10.0, 10.0, 10.0],
        start: vec![1.0, 1.0, 1.0],
        f_star: 1.0,
        x_star: vec![1.0, 0.0, 0.0],
        f: |x| x[0] * x[0] + x[1] * x[1] + x[2] * x[2],
        g: |x| vec![x[0] * x[0] + x[1] * x[1] - 1.0],
    }
}

pub fn hs35() -> HsProblem {
    HsProblem {
        name: "HS35",
        lower: vec![0.0; 3],
        upper: vec![10.0; 3],
        start: vec![0.5, 0.5, 0.5],
        f_star: 1.0 / 9.0,
        x_star: vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0],
        f: |x| {
            9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2]
                + 2.0 * x[0] * x[0]
                + 2.0 * x[1] * x[1]
                + x[2] * x[2]
                + 2.0 * x[0] * x[1]
                + 2.0 * x[0] * x[2]
        },
        g: |x| vec![3.0 - x[0] - x[1] - 2.0 * x[2]],
    }
}

pub fn hs65() -> HsProblem {
    HsProblem {
        name: "HS65",
        lower: vec![-4.5, -4.5, -5.0],
        upper: vec![4.5, 4.5, 5.0],
        start: vec![-4.5, 4.5, 0.0],
        f_star: 0.953_528_856_7,
        x_star: vec![3.650_461_821, 3.650_461_68, 4.620_417_050_7],
        f: |x| (x[0] - x[1]).powi(2) + (x[0] + x[1] - 10.0).powi(2) / 9.0 + (x[2] - 5.0).powi(2),
        g: |x| vec![48.0 - x[0] * x[0] - x[1] * x[1] - x[2] * x[2]],
    }
}

/// All seven problems, in order.
pub fn all() -> Vec<HsProblem> {
    vec![hs18(), hs21(), hs24(), hs29(), hs30(), hs35(), hs65()]
}

/// An [`HsProblem`] with the analytic gradients of f and g (of the
/// minimisation problem as stated; [`ConstrainedProblem::gradient`] negates
/// ∇f for the maximised objective).
#[derive(Clone, Debug)]
pub struct Analytic {
    pub problem: HsProblem,
    /// ∇f(x).
    pub df: fn(&[f64]) -> Vec<f64>,
    /// ∇gᵢ(x), one row per constraint.
    pub dg: fn(&[f64]) -> Vec<Vec<f64>>,
}

impl ConstrainedProblem for Analytic {
    type Error = String;
    fn dimension(&self) -> usize {
        self.problem.dimension()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.problem.bounds()
    }
    fn num_constraints(&self) -> usize {
        self.problem.num_constraints()
    }
    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
        self.problem.evaluate(x)
    }
    fn gradient(&self, x: &[f64]) -> Option<Result<Gradients, String>> {
        Some(Ok(Gradients {
            objective: (self.df)(x).iter().map(|d| -d).collect(),
            constraints: (self.dg)(x).into_iter().map(Some).collect(),
        }))
    }
}

/// The seven problems of [`all`] with their analytic gradients, in order.
pub fn analytic() -> Vec<Analytic> {
    let a = |problem, df, dg| Analytic { problem, df, dg };
    vec![
        a(hs18(), |x| vec![0.02 * x[0], 2.0 * x[1]], |x| {
            vec![vec![x[1], x[0]], vec![2.0 * x[0], 2.0 * x[1]]]
        }),
        a(hs21(), |x| vec![0.02 * x[0], 2.0 * x[1]], |_| vec![vec![10.0, -1.0]]),
        a(
            hs24(),
            |x| {
                let c = 27.0 * SQRT3;
                vec![
                    2.0 * (x[0] - 3.0) * x[1].powi(3) / c,
                    3.0 * ((x[0] - 3.0).powi(2) - 9.0) * x[1] * x[1] / c,
                ]
            },
            |_| vec![vec![1.0 / SQRT3, -1.0], vec![1.0, SQRT3], vec![-1.0, -SQRT3]],
        ),
        a(
            hs29(),
            |x| vec![-x[1] * x[2], -x[0] * x[2], -x[0] * x[1]],
            |x| vec![vec![-2.0 * x[0], -4.0 * x[1], -8.0 * x[2]]],
        ),
        a(
            hs30(),
            |x| vec![2.0 * x[0], 2.0 * x[1], 2.0 * x[2]],
            |x| vec![vec![2.0 * x[0], 2.0 * x[1], 0.0]],
        ),
        a(
            hs35(),
            |x| {
                vec![
                    -8.0 + 4.0 * x[0] + 2.0 * x[1] + 2.0 * x[2],
                    -6.0 + 4.0 * x[1] + 2.0 * x[0],
                    -4.0 + 2.0 * x[2] + 2.0 * x[0],
                ]
            },
            |_| vec![vec![-1.0, -1.0, -2.0]],
        ),
        a(
            hs65(),
            |x| {
                let s = 2.0 * (x[0] + x[1] - 10.0) / 9.0;
                vec![2.0 * (x[0] - x[1]) + s, -2.0 * (x[0] - x[1]) + s, 2.0 * (x[2] - 5.0)]
            },
            |x| vec![vec![-2.0 * x[0], -2.0 * x[1], -2.0 * x[2]]],
        ),
    ]
}

/// A thin crescent at a bound (not a Hock–Schittkowski problem): maximise
/// x₂ over [0, 1]² inside the circle of radius 0.3 about (0, 0.5) and
/// outside the circle of radius 0.29 about (−0.02, 0.5). The feasible set
/// is a crescent 0.01–0.03 wide (about 1 % of the box), whose upper tip
/// touches the bound x₁ = 0; the optimum is that tip, x* = (0, 0.8),
/// f* = −0.8 (g₁ active, g₂ = 0.0063).
pub fn crescent() -> HsProblem {
    HsProblem {
        name: "crescent",
        lower: vec![0.0, 0.0],
        upper: vec![1.0, 1.0],
        start: vec![0.5, 0.5],
        f_star: -0.8,
        x_star: vec![0.0, 0.8],
        f: |x| -x[1],
        g: |x| {
            vec![
                0.09 - x[0] * x[0] - (x[1] - 0.5).powi(2),
                (x[0] + 0.02).powi(2) + (x[1] - 0.5).powi(2) - 0.0841,
            ]
        },
    }
}

/// A stand-in for the wing problem: n variables in [0, 1]ⁿ, a smooth
/// non-separable objective ("lift") to maximise, one curved upper limit
/// ("power") that is active at the optimum, deterministic pseudo-noise of
/// relative amplitude `noise` (like a simulation converged to a tolerance)
/// and a failing corner (x₁ > 0.9 and xₙ > 0.9: "no periodic state").
#[derive(Clone, Debug)]
pub struct WingLike {
    pub n: usize,
    pub noise: f64,
}

impl WingLike {
    /// Noise-free objective and constraint.
    pub fn smooth(&self, x: &[f64]) -> (f64, f64) {
        let lift = 1.0
            + x.iter()
                .enumerate()
                .map(|(i, &v)| {
                    let c = 0.9 - 0.25 * i as f64;
                    -(1.0 + i as f64) * (v - c).powi(2)
                })
                .sum::<f64>()
            + 0.5 * x[0] * x[1];
        let power = 0.8 - x[0] * x[0] - 0.5 * x[1] - 0.25 * x[1] * x[1] - 0.2 * x[0] * x[2];
        (lift, power)
    }

    /// Pseudo-noise in [−1, 1] from the bits of x (deterministic).
    fn jitter(x: &[f64]) -> f64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in x {
            h ^= v.to_bits();
            h = h.wrapping_mul(0x1000_0000_01b3);
            h ^= h >> 29;
        }
        (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

impl ConstrainedProblem for WingLike {
    type Error = String;
    fn dimension(&self) -> usize {
        self.n
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; self.n], vec![1.0; self.n])
    }

    fn num_constraints(&self) -> usize {
        1
    }

    fn evaluate(&self, x: &[f64]) -> Result<Evaluation, String> {
        if x[0] > 0.9 && x[self.n - 1] > 0.9 {
            return Err("no periodic state".into());
        }
        let (lift, power) = self.smooth(x);
        let e = self.noise * Self::jitter(x);
        Ok(Evaluation {
            objective: lift * (1.0 + e),
            constraints: vec![power + 0.1 * e],
        })
    }
}
