//! Problems with known answers, shared by tests, benches and examples. They
//! are the shipped problem files (embedded), so there is one source of truth.

use nalgebra::Complex;

use crate::integrate::dynamics::Dynamics;
use crate::params::Params;
use crate::physics::model::Tangent;
use crate::physics::{DofMat, DofVec, NDOF};

/// The hawkmoth-like benchmark of docs/model.md §6 (compliant thorax), with the
/// readings of the doubtful printed values used by the shipped problem file.
pub fn hawkmoth() -> Params {
    Params::hawkmoth_benchmark()
}

/// The rhinoceros-beetle validation case of docs/model.md §6.
pub fn beetle() -> Params {
    Params::beetle_validation()
}

/// Seven uncoupled linear oscillators m ẍ + c ẋ + k x = F cos(Ωt), one per
/// coordinate, forced with period T = 2π/Ω: each coordinate is a
/// single-degree-of-freedom forced oscillator with known answers,
///
/// - Floquet multipliers e^{λ±T}, λ± = −ζω_n ± iω_n√(1 − ζ²), ω_n = √(k/m),
///   ζ = c/(2√(km)); the average-acceleration Newmark rule (the trapezoidal
///   rule on the first-order form) maps them exactly to
///   ((1 + λΔt/2)/(1 − λΔt/2))^N for N steps of Δt;
/// - the periodic response x(t) = Re[X e^{iΩt}], X = F/(k − mΩ² + icΩ).
///
/// It runs through the same integrator as the wing
/// ([`crate::integrate::dynamics::Dynamics`]).
#[derive(Clone, Debug)]
pub struct Oscillators {
    pub mass: [f64; NDOF],
    pub damping: [f64; NDOF],
    pub stiffness: [f64; NDOF],
    pub force: [f64; NDOF],
    /// The forcing period T (s).
    pub period: f64,
}

impl Oscillators {
    /// Natural frequencies 0.45–7 × Ω and damping ratios 0.02–0.3 (each
    /// below and above the forcing), T = 0.04 s (25 Hz, like the wing).
    pub fn new() -> Oscillators {
        let period = 0.04;
        let omega = 2.0 * std::f64::consts::PI / period;
        let ratio = [0.45, 0.8, 1.3, 2.1, 3.0, 4.5, 7.0];
        let zeta = [0.05, 0.1, 0.02, 0.2, 0.08, 0.3, 0.15];
        let mass = [1.0, 2.0, 0.5, 1.5, 1.0, 0.8, 1.2];
        Oscillators {
            mass,
            damping: std::array::from_fn(|i| 2.0 * zeta[i] * mass[i] * ratio[i] * omega),
            stiffness: std::array::from_fn(|i| mass[i] * (ratio[i] * omega).powi(2)),
            force: std::array::from_fn(|i| mass[i] * omega * omega * 0.1 * (i + 1) as f64),
            period,
        }
    }

    /// The forcing frequency Ω (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.period
    }

    /// The continuous-time exponents λ± of coordinate i.
    pub fn exponents(&self, i: usize) -> [Complex<f64>; 2] {
        let (m, c, k) = (self.mass[i], self.damping[i], self.stiffness[i]);
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let re = -zeta * wn;
        let im = wn * (1.0 - zeta * zeta).sqrt();
        [Complex::new(re, im), Complex::new(re, -im)]
    }

    /// The periodic state (x, ẋ) at t = 0.
    pub fn periodic_state(&self) -> (DofVec, DofVec) {
        let om = self.omega();
        let amp = |i: usize| {
            let den = Complex::new(self.stiffness[i] - self.mass[i] * om * om, self.damping[i] * om);
            Complex::new(self.force[i], 0.0) / den
        };
        (
            DofVec::from_fn(|i, _| amp(i).re),
            DofVec::from_fn(|i, _| (Complex::new(0.0, om) * amp(i)).re),
        )
    }
}

impl Default for Oscillators {
    fn default() -> Self {
        Oscillators::new()
    }
}

impl Dynamics for Oscillators {
    /// cos(Ωt).
    type Input = f64;
    fn input(&self, t: f64) -> f64 {
        (self.omega() * t).cos()
    }
    fn residual(&self, d: &f64, w: &DofVec, wd: &DofVec, wdd: &DofVec) -> DofVec {
        DofVec::from_fn(|i, _| {
            self.mass[i] * wdd[i] + self.damping[i] * wd[i] + self.stiffness[i] * w[i] - self.force[i] * d
        })
    }
    fn tangent(&self, _w: &DofVec, _wd: &DofVec, _wdd: &DofVec) -> Tangent {
        let diag = |a: &[f64; NDOF]| DofMat::from_diagonal(&DofVec::from(*a));
        Tangent {
            f_w: diag(&self.stiffness),
            f_wd: diag(&self.damping),
            f_wdd: diag(&self.mass),
        }
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn length_scale(&self) -> f64 {
        1.0
    }
}

/// A small deterministic generator (64-bit LCG, Knuth's MMIX constants) of
/// values uniform in [0, 1), for the seeded random designs of the studies.
#[derive(Clone, Debug)]
pub struct Lcg(pub u64);

impl Lcg {
    /// The next value in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
