//! Forward-mode dual numbers for the exact Jacobians of the equations of
//! motion (docs/model.md §5).
//!
//! The hot path of the residual ([`super::model::Model::dynamics`], the
//! kinematics of [`super::kinematics::normal`] and [`super::kinematics::Local`],
//! the strip loads of [`super::aero::Aero::strip_load`]) is written once over a
//! scalar [`Real`]: `f64` evaluates it, and [`Jet<N>`], a value with N
//! directional derivatives (x + Σ dᵢ εᵢ, εᵢεⱼ = 0), differentiates it exactly in
//! one pass. `Jet` is `Copy` with a dense gradient, which num-dual's
//! multi-directional `DualVec` is not (it is `Clone` only); the two agree, see
//! the tests below. [`V3`] is the small 3-vector the generic code uses.
//!
//! The operations here and the hot-path functions above are
//! `#[inline(always)]`, so a pass compiles to one body: the same
//! arithmetic, and the inlining took the tangent from 68.5 µs (the
//! compiler's own inlining choices) to 46.7 µs (docs/speed.md).
//!
//! Non-smooth points: |x| and √x at 0 are given the derivative 0 (the
//! one-sided derivatives of the translational load −k V √(U² + V²) both
//! vanish there, so that is its derivative).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A scalar the equations of motion can be evaluated in.
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + PartialOrd
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + 'static
{
    /// The value (the real part).
    fn re(self) -> f64;
    fn sin_cos(self) -> (Self, Self);
    fn sqrt(self) -> Self;
    fn atan(self) -> Self;
    fn abs(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        super::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn atan(self) -> f64 {
        f64::atan(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
}

/// x + Σᵢ dᵢ εᵢ: a value and its derivatives in N directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<const N: usize> {
    pub v: f64,
    pub d: [f64; N],
}

impl<const N: usize> Jet<N> {
    /// The i-th seed: value `v`, derivative 1 in direction i.
    pub fn seed(v: f64, i: usize) -> Jet<N> {
        let mut d = [0.0; N];
        d[i] = 1.0;
        Jet { v, d }
    }

    /// v + d'·x with the derivative scaled: the chain rule g(x)' = g'(x) x'.
    #[inline(always)]
    fn chain(self, v: f64, slope: f64) -> Jet<N> {
        Jet {
            v,
            d: self.d.map(|x| x * slope),
        }
    }
}

impl<const N: usize> From<f64> for Jet<N> {
    #[inline(always)]
    fn from(v: f64) -> Self {
        Jet { v, d: [0.0; N] }
    }
}

impl<const N: usize> PartialOrd for Jet<N> {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        self.v.partial_cmp(&o.v)
    }
}

impl<const N: usize> Add for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Jet {
            v: self.v + o.v,
            d: std::array::from_fn(|i| self.d[i] + o.d[i]),
        }
    }
}

impl<const N: usize> Sub for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Jet {
            v: self.v - o.v,
            d: std::array::from_fn(|i| self.d[i] - o.d[i]),
        }
    }
}

impl<const N: usize> Mul for Jet<N> {
    type Output = Self;
    /// The product rule (uv)' = u'v + v'u.
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn mul(self, o: Self) -> Self {
        Jet {
            v: self.v * o.v,
            d: std::array::from_fn(|i| self.d[i] * o.v + o.d[i] * self.v),
        }
    }
}

impl<const N: usize> Div for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.v;
        let v = self.v * inv;
        Jet {
            v,
            d: std::array::from_fn(|i| (self.d[i] - v * o.d[i]) * inv),
        }
    }
}

impl<const N: usize> Neg for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.chain(-self.v, -1.0)
    }
}

impl<const N: usize> AddAssign for Jet<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<const N: usize> SubAssign for Jet<N> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<const N: usize> Add<f64> for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: f64) -> Self {
        self.v += o;
        self
    }
}

impl<const N: usize> Sub<f64> for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: f64) -> Self {
        self.v -= o;
        self
    }
}

impl<const N: usize> Mul<f64> for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        self.chain(self.v * o, o)
    }
}

impl<const N: usize> Div<f64> for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: f64) -> Self {
        self * (1.0 / o)
    }
}

impl<const N: usize> Real for Jet<N> {
    #[inline(always)]
    fn re(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = super::sin_cos(self.v);
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, if r > 0.0 { 0.5 / r } else { 0.0 })
    }
    #[inline(always)]
    fn atan(self) -> Self {
        self.chain(self.v.atan(), 1.0 / (1.0 + self.v * self.v))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let s = if self.v > 0.0 {
            1.0
        } else if self.v < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.chain(self.v.abs(), s)
    }
}

/// A 3-vector over any [`Real`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<S> {
    pub x: S,
    pub y: S,
    pub z: S,
}

impl<S: Real> V3<S> {
    #[inline(always)]
    pub fn new(x: S, y: S, z: S) -> V3<S> {
        V3 { x, y, z }
    }
    #[inline(always)]
    pub fn zeros() -> V3<S> {
        let z = S::from(0.0);
        V3 { x: z, y: z, z }
    }
    /// e_x.
    #[inline(always)]
    pub fn ex() -> V3<S> {
        let z = S::from(0.0);
        V3 {
            x: S::from(1.0),
            y: z,
            z,
        }
    }
    #[inline(always)]
    pub fn dot(&self, o: &V3<S>) -> S {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn norm_squared(&self) -> S {
        self.dot(self)
    }
    #[inline(always)]
    pub fn cross(&self, o: &V3<S>) -> V3<S> {
        V3 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    /// Multiply by a constant.
    #[inline(always)]
    pub fn scale(&self, k: f64) -> V3<S> {
        V3::new(self.x * k, self.y * k, self.z * k)
    }
}

impl V3<f64> {
    pub fn to_na(self) -> super::Vec3 {
        super::Vec3::new(self.x, self.y, self.z)
    }
}

impl<S: Real> Add for V3<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<S: Real> Sub for V3<S> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<S: Real> Neg for V3<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        V3::new(-self.x, -self.y, -self.z)
    }
}

impl<S: Real> Mul<S> for V3<S> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: S) -> Self {
        V3::new(self.x * k, self.y * k, self.z * k)
    }
}

impl<S: Real> AddAssign for V3<S> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual64, DualNum};

    /// Each elementary operation's derivative equals num-dual's on the
    /// same expression (an independent implementation of dual numbers).
    #[test]
    fn jet_matches_num_dual() {
        for &x in &[0.13_f64, -0.21, 0.8, -2.5, 3.1] {
            let j: Jet<1> = Jet::seed(x, 0);
            let d = Dual64::new(x, 1.0);
            let jf = |j: Jet<1>| {
                let (s, c) = j.sin_cos();
                (s * c + j.abs().sqrt() * 3.0 - 1.5) / (j * j + 2.0) + (j * 0.7).atan() - j / 4.0
            };
            let df = |d: Dual64| {
                let (s, c) = d.sin_cos();
                (s * c + nalgebra::ComplexField::abs(d).sqrt() * 3.0 - 1.5) / (d * d + 2.0)
                    + (d * 0.7).atan()
                    - d / 4.0
            };
            let (a, b) = (jf(j), df(d));
            assert!((a.v - b.re).abs() < 1e-15, "{x}: {} vs {}", a.v, b.re);
            assert!(
                (a.d[0] - b.eps).abs() < 1e-14,
                "{x}: {} vs {}",
                a.d[0],
                b.eps
            );
        }
    }
}
