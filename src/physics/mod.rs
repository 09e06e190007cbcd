//! The physics of docs/model.md: geometry and shapes (§1–2), kinematics (§2),
//! plate structure (§3), quasi-steady aerodynamics (§4), drive (§5), and the
//! assembled equations of motion ([`model`]).

pub mod aero;
pub mod drive;
pub mod geometry;
pub mod jet;
pub mod kinematics;
pub mod model;
pub mod modes;
pub mod plane;
pub mod structure;

/// Number of wing degrees of freedom, `w = [φ_w, α, η1, η2, u, ζ1, ζ2]`.
/// (The driver angle φ, docs/model.md's q₀, is prescribed and kept apart.)
pub const NDOF: usize = 7;

/// Indices into the wing coordinate vector.
pub mod dof {
    pub const PHI_W: usize = 0;
    pub const ALPHA: usize = 1;
    pub const ETA1: usize = 2;
    pub const ETA2: usize = 3;
    pub const U: usize = 4;
    pub const ZETA1: usize = 5;
    pub const ZETA2: usize = 6;
    /// The coordinates' names, by index (for messages).
    pub const NAMES: [&str; super::NDOF] = ["phi_w", "alpha", "eta1", "eta2", "u", "zeta1", "zeta2"];
}

pub type Vec3 = nalgebra::Vector3<f64>;
pub type DofVec = nalgebra::SVector<f64, NDOF>;
pub type DofMat = nalgebra::SMatrix<f64, NDOF, NDOF>;

/// sin x and cos x. The elastic angles η(x0), ζ(x0) evaluated at every
/// station of every residual are small, so for |x| ≤ ¼ this sums the Taylor
/// series to x¹³ and x¹⁴ (truncation below 10⁻²⁰ relative, i.e. the result
/// is the correctly rounded value to within an ulp or two); otherwise it
/// calls the library.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= 0.25 {
        const S: [f64; 6] = [
            -1.0 / 6.0,
            1.0 / 120.0,
            -1.0 / 5040.0,
            1.0 / 362_880.0,
            -1.0 / 39_916_800.0,
            1.0 / 6_227_020_800.0,
        ];
        const C: [f64; 7] = [
            -1.0 / 2.0,
            1.0 / 24.0,
            -1.0 / 720.0,
            1.0 / 40_320.0,
            -1.0 / 3_628_800.0,
            1.0 / 479_001_600.0,
            -1.0 / 87_178_291_200.0,
        ];
        let x2 = x * x;
        let s = S.iter().rev().fold(0.0, |acc, &c| acc * x2 + c);
        let c = C.iter().rev().fold(0.0, |acc, &k| acc * x2 + k);
        (x + x * x2 * s, 1.0 + x2 * c)
    } else {
        x.sin_cos()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn sin_cos_matches_library() {
        let mut worst: f64 = 0.0;
        for k in -4000..=4000 {
            let x = k as f64 * 1.0e-4 + 1.234_567e-7;
            let (s, c) = super::sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst
                .max((s - s0).abs() / s0.abs())
                .max((c - c0).abs() / c0.abs());
        }
        assert!(worst < 4.0 * f64::EPSILON, "{worst:e}");
    }
}
