//! The dense decompositions the crate uses, with a bounded number of
//! iterations: nalgebra's `svd`, `complex_eigenvalues` and
//! `symmetric_eigen` iterate until they converge, which a matrix with a
//! non-finite entry, or one spanning too many orders of magnitude, never
//! does (a simulation with k_α = 1e300 N·m/rad hung in `svd` for minutes).
//! Here such a matrix gives `None`, and the caller treats it as a failed
//! Newton matrix (the periodic search), an unknown stability verdict (the
//! Floquet analysis), no modes (the structure at rest) or no curvature (the
//! surrogate's PSD projection). Each uses nalgebra's own tolerance, so a
//! matrix nalgebra reduces gives the same result to the bit.

use nalgebra::{Complex, DMatrix, DVector, Dyn, SymmetricEigen, SVD};

/// The most QR sweeps either decomposition may take: a 14 × 14 matrix
/// converges in a few dozen; this many means it will not.
pub const MAX_ITERATIONS: usize = 10_000;

/// The SVD of `m` (both singular-vector sets), or `None`. The same
/// tolerance as nalgebra's `svd` (5 ε), so a matrix it reduces gives the
/// same result to the bit.
pub fn svd(m: &DMatrix<f64>) -> Option<SVD<f64, Dyn, Dyn>> {
    finite(m)?
        .clone()
        .try_svd(true, true, 5.0 * f64::EPSILON, MAX_ITERATIONS)
}

/// The eigenvalues of the square matrix `m` (from its real Schur form, with
/// the tolerance of nalgebra's `complex_eigenvalues`), or `None`.
pub fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let schur = finite(m)?.clone().try_schur(f64::EPSILON, MAX_ITERATIONS)?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// The eigen-decomposition of the symmetric matrix `m` (its lower
/// triangle), or `None`.
pub fn symmetric_eigen(m: &DMatrix<f64>) -> Option<SymmetricEigen<f64, Dyn>> {
    SymmetricEigen::try_new(finite(m)?.clone(), f64::EPSILON, MAX_ITERATIONS)
}

/// The generalized symmetric eigenproblem K v = λ M v with M symmetric
/// positive definite, by Cholesky reduction A = L⁻¹ K L⁻ᵀ: the eigenvalues
/// λ and the eigenvectors v = L⁻ᵀ y (M-orthonormal), or `None` when M is not
/// positive definite or a matrix is not finite.
pub fn generalized_symmetric_eigen(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let l_inv = finite(m)?.clone().cholesky()?.l().try_inverse()?;
    let a = &l_inv * finite(k)? * l_inv.transpose();
    let eig = symmetric_eigen(&((&a + a.transpose()) * 0.5))?;
    let vectors = l_inv.transpose() * eig.eigenvectors;
    Some((eig.eigenvalues, vectors))
}

fn finite(m: &DMatrix<f64>) -> Option<&DMatrix<f64>> {
    m.iter().all(|v| v.is_finite()).then_some(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_matrix_has_no_decomposition() {
        let mut m = DMatrix::<f64>::identity(3, 3);
        m[(1, 2)] = f64::INFINITY;
        assert!(svd(&m).is_none());
        assert!(eigenvalues(&m).is_none());
        assert!(symmetric_eigen(&m).is_none());
        m[(1, 2)] = f64::NAN;
        assert!(svd(&m).is_none());
        assert!(eigenvalues(&m).is_none());
    }

    /// Where nalgebra's unbounded iterations converge, the bounded ones give
    /// the same numbers to the bit (the periodic search's path must not
    /// move): 14 × 14 matrices like a monodromy minus I, seeded.
    #[test]
    fn bounded_iterations_change_no_bit_where_nalgebra_converges() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..20 {
            let m = DMatrix::from_fn(14, 14, |_, _| next() * 10f64.powf(6.0 * next()));
            let (a, b) = (svd(&m).expect("converges"), m.clone().svd(true, true));
            assert_eq!(a.singular_values, b.singular_values);
            assert_eq!((a.u, a.v_t), (b.u, b.v_t));
            let mu = eigenvalues(&m).expect("converges");
            let want: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
            assert_eq!(mu, want);
            let sym = &m + m.transpose();
            let (a, b) = (symmetric_eigen(&sym).expect("converges"), sym.clone().symmetric_eigen());
            assert_eq!((a.eigenvalues, a.eigenvectors), (b.eigenvalues, b.eigenvectors));
        }
    }

    /// A rotation by θ scaled by r: singular values r, r and eigenvalues
    /// r e^{±iθ} (analytic).
    #[test]
    fn a_scaled_rotation_decomposes_exactly() {
        let (r, t) = (2.5_f64, 0.7_f64);
        let m = DMatrix::from_row_slice(2, 2, &[r * t.cos(), -r * t.sin(), r * t.sin(), r * t.cos()]);
        let s = svd(&m).expect("converges");
        assert!(s.singular_values.iter().all(|v| (v - r).abs() < 1e-14));
        let mut mu = eigenvalues(&m).expect("converges");
        mu.sort_by(|a, b| a.im.total_cmp(&b.im));
        let want = [Complex::from_polar(r, -t), Complex::from_polar(r, t)];
        for (got, want) in mu.iter().zip(want) {
            assert!((got - want).norm() < 1e-14, "{got} against {want}");
        }
    }
}
