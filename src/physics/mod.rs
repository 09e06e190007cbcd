//! The physics of MODEL.md: geometry and shapes (§1–2), kinematics (§2),
//! plate structure (§3), quasi-steady aerodynamics (§4), drive (§5), and the
//! assembled equations of motion ([`model`]).

pub mod aero;
pub mod drive;
pub mod geometry;
pub mod kinematics;
pub mod model;
pub mod structure;

/// Number of wing degrees of freedom, `w = [φ_w, α, η1, η2, u, ζ1, ζ2]`.
/// (The driver angle φ, MODEL.md's q₀, is prescribed and kept apart.)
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
}

pub type Vec3 = nalgebra::Vector3<f64>;
pub type DofVec = nalgebra::SVector<f64, NDOF>;
pub type DofMat = nalgebra::SMatrix<f64, NDOF, NDOF>;
