//! Body-frame 3-vectors with a structurally zero component (docs/model.md
//! §2): the leading-edge point p0, m = p1 × e_n = B e_x and their shape
//! derivatives lie in the xz-plane ([`Xz`]), the flapping axis a = R_αᵀ e_Y
//! and φ̇_w ȧ in the yz-plane ([`Yz`]). Their products skip the zero
//! component, and give the same values as the full [`V3`] products (the
//! dropped terms are exact zeros).

use std::ops::{Add, Mul, Neg, Sub};

use super::jet::{Real, V3};

/// (x, 0, z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xz<S> {
    pub x: S,
    pub z: S,
}

/// (0, y, z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Yz<S> {
    pub y: S,
    pub z: S,
}

impl<S: Real> Xz<S> {
    #[inline(always)]
    pub fn new(x: S, z: S) -> Xz<S> {
        Xz { x, z }
    }
    /// The full vector.
    #[inline(always)]
    pub fn full(&self) -> V3<S> {
        V3::new(self.x, S::from(0.0), self.z)
    }
    #[inline(always)]
    pub fn dot(&self, o: &V3<S>) -> S {
        self.x * o.x + self.z * o.z
    }
    /// self × o.
    #[inline(always)]
    pub fn cross(&self, o: &V3<S>) -> V3<S> {
        V3::new(-(self.z * o.y), self.z * o.x - self.x * o.z, self.x * o.y)
    }
    /// o × self.
    #[inline(always)]
    pub fn crossed(&self, o: &V3<S>) -> V3<S> {
        V3::new(o.y * self.z, o.z * self.x - o.x * self.z, -(o.y * self.x))
    }
    /// Multiply by a constant.
    #[inline(always)]
    pub fn scale(&self, k: f64) -> Xz<S> {
        Xz::new(self.x * k, self.z * k)
    }
}

impl Xz<f64> {
    pub fn to_na(self) -> super::Vec3 {
        super::Vec3::new(self.x, 0.0, self.z)
    }
}

impl<S: Real> Yz<S> {
    #[inline(always)]
    pub fn new(y: S, z: S) -> Yz<S> {
        Yz { y, z }
    }
    #[inline(always)]
    pub fn dot(&self, o: &V3<S>) -> S {
        self.y * o.y + self.z * o.z
    }
    /// The dot product with an xz-plane vector (the z parts alone).
    #[inline(always)]
    pub fn dot_xz(&self, o: &Xz<S>) -> S {
        self.z * o.z
    }
}

impl Yz<f64> {
    pub fn to_na(self) -> super::Vec3 {
        super::Vec3::new(0.0, self.y, self.z)
    }
}

impl<S: Real> Mul<S> for Xz<S> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: S) -> Self {
        Xz::new(self.x * k, self.z * k)
    }
}

impl<S: Real> Mul<S> for Yz<S> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: S) -> Self {
        Yz::new(self.y * k, self.z * k)
    }
}

impl<S: Real> Add for Xz<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Xz::new(self.x + o.x, self.z + o.z)
    }
}

impl<S: Real> Neg for Xz<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Xz::new(-self.x, -self.z)
    }
}

impl<S: Real> Add<Xz<S>> for V3<S> {
    type Output = V3<S>;
    #[inline(always)]
    fn add(self, o: Xz<S>) -> V3<S> {
        V3::new(self.x + o.x, self.y, self.z + o.z)
    }
}

impl<S: Real> Sub<Xz<S>> for V3<S> {
    type Output = V3<S>;
    #[inline(always)]
    fn sub(self, o: Xz<S>) -> V3<S> {
        V3::new(self.x - o.x, self.y, self.z - o.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every product equals the full vectors' product, bit for bit.
    #[test]
    fn planar_products_equal_full_products() {
        let v = V3::new(0.3_f64, -1.7, 2.9);
        let (p, q) = (Xz::new(-0.8_f64, 1.3), Yz::new(0.6_f64, -2.2));
        let qf = V3::new(0.0, q.y, q.z);
        assert_eq!(p.dot(&v), p.full().dot(&v));
        assert_eq!(p.dot(&v), v.dot(&p.full()));
        assert_eq!(p.cross(&v), p.full().cross(&v));
        assert_eq!(p.crossed(&v), v.cross(&p.full()));
        assert_eq!(q.dot(&v), qf.dot(&v));
        assert_eq!(q.dot(&v), v.dot(&qf));
        assert_eq!(q.dot_xz(&p), qf.dot(&p.full()));
        assert_eq!(v + p, v + p.full());
        assert_eq!(v - p, v - p.full());
        assert_eq!((p * 1.9).full(), p.full() * 1.9);
    }
}
