//! Structural modes of the wing at rest: the generalized eigenvalues of the
//! tangent stiffness ∂²V/∂w² and the plate mass matrix M at w = 0
//! (docs/model.md §3), K v = ω² M v. Air and added mass are left out, so the
//! frequencies are upper bounds of the wetted ones; in the rigid model the
//! prescribed φ_w is left out too.

use nalgebra::DMatrix;

use super::model::Model;
use super::{dof, DofVec, NDOF};

/// One undamped mode at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Angular frequency ω (rad/s).
    pub omega: f64,
    /// The coordinate with the largest share of the mode's kinetic energy
    /// (an index of [`dof`]).
    pub dominant: usize,
    /// That coordinate's share of the kinetic energy, in [0, 1].
    pub share: f64,
}

/// Names of the coordinates, by [`dof`] index.
pub const DOF_NAMES: [&str; NDOF] = ["phi_w", "alpha", "eta1", "eta2", "u", "zeta1", "zeta2"];

/// The modes of `model` at rest, slowest first; `None` when M is not
/// positive definite or an eigenvalue is not finite.
pub fn modes_at_rest(model: &Model) -> Option<Vec<Mode>> {
    let first = usize::from(model.is_rigid());
    modes_of(model, &(first..NDOF).collect::<Vec<_>>())
}

/// The in-vacuo modes of the plate's elastic coordinates (η1, η2, u, ζ1,
/// ζ2) at rest with α and φ_w held (docs/model.md §5.1), slowest first.
pub fn elastic_modes(model: &Model) -> Option<Vec<Mode>> {
    modes_of(model, &(dof::ETA1..NDOF).collect::<Vec<_>>())
}

/// The modes K v = ω² M v of the coordinates `keep` (the others held).
fn modes_of(model: &Model, keep: &[usize]) -> Option<Vec<Mode>> {
    let zero = DofVec::zeros();
    let n = keep.len();
    let (k_full, m_full) = (model.stiffness(&zero), model.mass_matrix(&zero));
    let k = DMatrix::from_fn(n, n, |i, j| k_full[(keep[i], keep[j])]);
    let m = DMatrix::from_fn(n, n, |i, j| m_full[(keep[i], keep[j])]);
    let (lambdas, vectors) = crate::linalg::generalized_symmetric_eigen(&k, &m)?;
    let mut out = Vec::with_capacity(n);
    for (i, &lambda) in lambdas.iter().enumerate() {
        if !lambda.is_finite() {
            return None;
        }
        // Kinetic shares v_i (M v)_i of the mode v.
        let v = vectors.column(i);
        let mv = &m * v;
        let energy: Vec<f64> = (0..n).map(|j| (v[j] * mv[j]).abs()).collect();
        let total: f64 = energy.iter().sum();
        let (j, &e) = energy
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        out.push(Mode {
            omega: lambda.max(0.0).sqrt(),
            dominant: keep[j],
            share: if total > 0.0 { e / total } else { 0.0 },
        });
    }
    out.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    Some(out)
}

/// The stiffest mode the time integration has to resolve: every mode but
/// the in-plane u mode, which is left unresolved by design (docs/model.md §5:
/// its frequency is far above 1/Δt and the periodic solver takes its (u, u̇)
/// as unknowns, docs/numerics.md).
pub fn stiffest_resolved(modes: &[Mode]) -> Option<Mode> {
    modes
        .iter()
        .filter(|m| m.dominant != dof::U)
        .copied()
        .max_by(|a, b| a.omega.total_cmp(&b.omega))
}
