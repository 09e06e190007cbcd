//! Floquet stability of a periodic orbit: the eigenvalues μ of the
//! monodromy matrix M = ∂Φ/∂X at the orbit (the multipliers). A
//! perturbation of the orbit along an eigenvector is multiplied by μ per
//! cycle, so the orbit is (linearly) stable when every |μ| < 1.
//!
//! The undamped in-plane mode u (docs/model.md §5) has a pair of multipliers on
//! or near the unit circle; it is identified as the eigenvalue whose
//! eigenvector has the largest share of (u, u̇) in the scaled coordinates
//! (|v_u|² + |v_u̇|²)/‖v‖², together with its complex conjugate (or, when
//! real, the next-largest share). Its modulus is reported apart
//! (`in_plane_modulus`) and `stable` is decided by the others. The
//! eigenvalues come from nalgebra's real Schur form ([`crate::linalg`],
//! bounded iterations), the eigenvectors from inverse iteration on them.

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use crate::physics::{dof, NDOF};

/// The stability verdict of a periodic orbit.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Stability {
    /// Largest |μ| with the in-plane pair excluded.
    pub max_floquet_modulus: f64,
    /// `max_floquet_modulus < 1`.
    pub stable: bool,
    /// Largest |μ| of the in-plane (u) pair.
    pub in_plane_modulus: f64,
    /// The (u, u̇) share of the in-plane eigenvector, and how the pair was
    /// identified.
    pub in_plane_share: f64,
    /// How the in-plane pair was identified (in words).
    #[serde(skip_deserializing, default = "rule")]
    pub in_plane_rule: &'static str,
    /// All multipliers as (re, im), by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// How far (scaled ∞-norm) from the periodic state the cycle whose
    /// monodromy gave these multipliers began (0: the orbit's own cycle),
    /// plus that cycle's mirror offset (`integrate::cycle::Marched::
    /// mirror_offset`); at most `integrate::periodic::FLOQUET_OFFSET`.
    pub monodromy_offset: f64,
    /// The estimated discretisation error of `max_floquet_modulus`: its
    /// change over the last doubling of the steps per cycle, computed only
    /// where the margin | |μ| − 1 | was within `simulate::VERDICT_BAND`
    /// (docs/numerics.md, *The verdict's error*); `None` elsewhere.
    #[serde(default)]
    pub modulus_error: Option<f64>,
    /// The steps per cycle of the orbit these multipliers belong to (twice
    /// or more the result's where the verdict was refined; 0 when unknown).
    #[serde(default)]
    pub verdict_steps: usize,
    /// Whether the margin | |μ| − 1 | exceeds `modulus_error` (true where
    /// the margin is beyond the band and no error was estimated; false
    /// without multipliers; a record without the field reads as true).
    #[serde(default = "unrefined")]
    pub resolved: bool,
}

impl Default for Stability {
    fn default() -> Self {
        Stability {
            max_floquet_modulus: f64::NAN,
            stable: false,
            in_plane_modulus: f64::NAN,
            in_plane_share: f64::NAN,
            in_plane_rule: RULE,
            multipliers: Vec::new(),
            monodromy_offset: f64::NAN,
            modulus_error: None,
            verdict_steps: 0,
            resolved: false,
        }
    }
}

/// The stability of an orbit in a word ([`Stability::verdict`]); its
/// `Display` is "stable", "UNSTABLE" or "UNKNOWN".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
pub enum StabilityVerdict {
    /// Every multiplier (in-plane pair excluded) inside the unit circle.
    #[serde(rename = "stable")]
    Stable,
    /// A multiplier on or outside the unit circle.
    #[serde(rename = "UNSTABLE")]
    Unstable,
    /// No multipliers could be computed (no monodromy, or one that could
    /// not be decomposed).
    #[serde(rename = "UNKNOWN")]
    Unknown,
}

impl std::fmt::Display for StabilityVerdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StabilityVerdict::Stable => "stable",
            StabilityVerdict::Unstable => "UNSTABLE",
            StabilityVerdict::Unknown => "UNKNOWN",
        })
    }
}

impl Stability {
    /// The verdict: stable, unstable, or unknown when no multipliers could
    /// be computed (`stable` is then false, so `require_stable` rejects the
    /// design).
    pub fn verdict(&self) -> StabilityVerdict {
        match (self.stable, self.multipliers.is_empty()) {
            (true, _) => StabilityVerdict::Stable,
            (false, false) => StabilityVerdict::Unstable,
            (false, true) => StabilityVerdict::Unknown,
        }
    }
}

/// A recorded verdict without the `resolved` field was never refined.
fn unrefined() -> bool {
    true
}

/// The rule of a recorded result read back (this code has only one).
fn rule() -> &'static str {
    RULE
}

const RULE: &str = "largest (u, u_dot) share of the scaled eigenvector, with its conjugate";

/// An eigenvector of `m` for the eigenvalue `mu` by inverse iteration
/// (normalised; zero if the shifted system cannot be solved).
fn eigenvector(m: &DMatrix<Complex<f64>>, mu: Complex<f64>) -> DVector<Complex<f64>> {
    let n = m.nrows();
    // A shift a little off μ keeps the system solvable; the iteration then
    // converges to μ's eigenvector at the rate |shift|/|gap|.
    let shift = mu + Complex::new(1e-10, 1e-10) * (1.0 + mu.norm());
    let a = m - DMatrix::<Complex<f64>>::identity(n, n) * shift;
    let lu = a.lu();
    let mut v = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.3));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(x) if x.norm().is_finite() && x.norm() > 0.0 => v = x.unscale(x.norm()),
            _ => return DVector::zeros(n),
        }
    }
    v
}

/// The (u, u̇) share of a scaled-state eigenvector.
fn in_plane_share(v: &DVector<Complex<f64>>) -> f64 {
    let u = v[dof::U].norm_sqr() + v[NDOF + dof::U].norm_sqr();
    let all = v.norm_squared();
    if all > 0.0 {
        u / all
    } else {
        0.0
    }
}

/// A multiplier μ with its eigenvector in the scaled state X = (w, ẇ).
pub type Eigenpair = (Complex<f64>, DVector<Complex<f64>>);

/// The multipliers μ of the scaled monodromy matrix `m` (X = (w, ẇ), rates
/// over 2πf and u over R, [`super::state::Scale::monodromy`]), by
/// decreasing |μ|, each with its normalised eigenvector (inverse
/// iteration; zero where the shifted system cannot be solved). Its squared
/// entries are the shares of the coordinates in the mode, which tell which
/// coordinate carries a multiplier (docs/numerics.md, *The verdict's
/// convergence*). `None` when the eigenvalues cannot be computed.
pub fn eigenpairs(m: &DMatrix<f64>) -> Option<Vec<Eigenpair>> {
    let mut mu = crate::linalg::eigenvalues(m)?;
    mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let mc = m.map(|v| Complex::new(v, 0.0));
    Some(mu.into_iter().map(|l| (l, eigenvector(&mc, l))).collect())
}

/// Floquet analysis of the scaled monodromy matrix `m` (X = (w, ẇ)); the
/// default (no multipliers, not stable) when its eigenvalues cannot be
/// computed (a non-finite entry, or no convergence).
pub fn analyse(m: &DMatrix<f64>) -> Stability {
    let Some(pairs) = eigenpairs(m) else {
        return Stability::default();
    };
    let (mu, shares): (Vec<Complex<f64>>, Vec<f64>) =
        pairs.iter().map(|(l, v)| (*l, in_plane_share(v))).unzip();
    let first = (0..mu.len())
        .max_by(|&a, &b| shares[a].total_cmp(&shares[b]))
        .unwrap_or(0);
    let l = mu[first];
    let partner = (0..mu.len()).filter(|&k| k != first).min_by(|&a, &b| {
        let key = |k: usize| {
            if l.im.abs() > 1e-12 * l.norm() {
                (mu[k] - l.conj()).norm()
            } else {
                // A real in-plane multiplier: the next-largest share.
                -shares[k]
            }
        };
        key(a).total_cmp(&key(b))
    });
    let in_plane = |k: usize| k == first || Some(k) == partner;
    let max_rest = (0..mu.len())
        .filter(|&k| !in_plane(k))
        .map(|k| mu[k].norm())
        .fold(0.0, f64::max);
    let in_plane_modulus = (0..mu.len())
        .filter(|&k| in_plane(k))
        .map(|k| mu[k].norm())
        .fold(0.0, f64::max);
    Stability {
        max_floquet_modulus: max_rest,
        stable: max_rest < 1.0,
        in_plane_modulus,
        in_plane_share: shares[first],
        in_plane_rule: RULE,
        multipliers: mu.iter().map(|c| [c.re, c.im]).collect(),
        monodromy_offset: 0.0,
        modulus_error: None,
        verdict_steps: 0,
        resolved: max_rest.is_finite(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A matrix similar to a block-diagonal one with known eigenvalues: a
    /// rotation pair of modulus `r` in the (u, u̇) coordinates (the in-plane
    /// mode), a pair of modulus `a` in (α, α̇) and real modes elsewhere.
    fn constructed(r: f64, a: f64) -> DMatrix<f64> {
        let n = 2 * NDOF;
        let mut m = DMatrix::<f64>::zeros(n, n);
        let (iu, iv) = (dof::U, NDOF + dof::U);
        let th: f64 = 2.3;
        m[(iu, iu)] = r * th.cos();
        m[(iu, iv)] = -r * th.sin();
        m[(iv, iu)] = r * th.sin();
        m[(iv, iv)] = r * th.cos();
        let (ia, ib) = (dof::ALPHA, NDOF + dof::ALPHA);
        m[(ia, ia)] = a * 0.4_f64.cos();
        m[(ia, ib)] = -a * 0.4_f64.sin();
        m[(ib, ia)] = a * 0.4_f64.sin();
        m[(ib, ib)] = a * 0.4_f64.cos();
        for k in 0..n {
            if ![iu, iv, ia, ib].contains(&k) {
                m[(k, k)] = 0.05 + 0.04 * k as f64;
            }
        }
        // A similarity transform mixing the non-u coordinates keeps the spectrum.
        let mut t = DMatrix::<f64>::identity(n, n);
        t[(ia, dof::ETA1)] = 0.3;
        t[(dof::ZETA2, ib)] = -0.2;
        let ti = t.clone().try_inverse().unwrap();
        &t * m * ti
    }

    /// The analysis finds all moduli and the in-plane pair, and bases the
    /// verdict on the rest: stable with a slightly growing u pair
    /// (|μ_u| = 1.002, the compliant benchmark's case), unstable with an
    /// α pair at 1.3.
    #[test]
    fn known_spectrum_and_in_plane_pair() {
        let r = 1.002;
        let s = analyse(&constructed(r, 0.63));
        let n = 2 * NDOF;
        assert!(
            (s.in_plane_modulus - r).abs() < 1e-10,
            "{}",
            s.in_plane_modulus
        );
        assert!(
            (s.max_floquet_modulus - 0.63).abs() < 1e-10,
            "{}",
            s.max_floquet_modulus
        );
        assert!(s.stable);
        assert!(
            (s.in_plane_share - 1.0).abs() < 1e-9,
            "{}",
            s.in_plane_share
        );
        assert_eq!(s.multipliers.len(), n);
        let top = s.multipliers[0];
        assert!(((top[0] * top[0] + top[1] * top[1]).sqrt() - r).abs() < 1e-10);
        let u = analyse(&constructed(r, 1.3));
        assert!(!u.stable);
        assert!((u.max_floquet_modulus - 1.3).abs() < 1e-10);
        assert!((u.in_plane_modulus - r).abs() < 1e-10);
    }
}
