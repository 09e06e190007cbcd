//! Merit function, ratio test and radius update.
//!
//! Merit (minimisation form): the l1 exact penalty
//! φ_μ(x) = −f(x) + μ Σᵢ max(0, −gᵢ(x)), and its model
//! Φ_μ(d) = −q_f(d) + μ Σᵢ max(0, −q_gᵢ(d)) with the quadratic models.
//! The step d is judged by ρ = (φ(x_k) − φ(x_k+d)) / (Φ(0) − Φ(d)).
//! μ is raised to 2·max λᵢ whenever the subproblem multipliers exceed it,
//! so that φ_μ stays exact (Nocedal & Wright 2006, §18.3).
//!
//! Radius update (Conn, Gould & Toint, *Trust-Region Methods*, SIAM 2000,
//! §6.1, with Powell's resolution ρ ≤ Δ from UOBYQA/BOBYQA, lowered only
//! when the model is good but steps fail or are short):
//! ρ_ratio ≥ 0.7 → Δ ← min(max(Δ, 2‖d‖), Δ_max); 0.1 ≤ ρ_ratio < 0.7 → Δ
//! kept; ρ_ratio < 0.1 → Δ ← max(Δ/2, ρ). Lowering ρ: ρ ← ρ/10, or
//! √(ρ ρ_end) within 16 ρ_end, and Δ ← max(Δ/2, ρ) (BOBYQA's rule).

/// Ratio thresholds.
pub const ETA_GOOD: f64 = 0.7;
pub const ETA_OK: f64 = 0.1;

/// l1 merit of values (objective to maximise, constraints g ≥ 0).
pub fn merit(mu: f64, objective: f64, constraints: impl IntoIterator<Item = f64>) -> f64 {
    -objective + mu * constraints.into_iter().map(|g| (-g).max(0.0)).sum::<f64>()
}

/// Trust-region radius Δ with its floor ρ (Δ ≥ ρ), both shrinking.
#[derive(Clone, Copy, Debug)]
pub struct Radius {
    pub delta: f64,
    pub rho: f64,
    pub max: f64,
}

impl Radius {
    /// Update after a step of length `step` with ratio `ratio`.
    pub fn update(&mut self, ratio: f64, step: f64) {
        if ratio >= ETA_GOOD {
            self.delta = self.delta.max(2.0 * step).min(self.max);
        } else if ratio >= ETA_OK {
            self.delta = self.delta.max(self.rho);
        } else {
            self.delta = (0.5 * self.delta).max(self.rho);
        }
    }

    /// Lower the resolution ρ (when the model is good but steps fail or
    /// are short): ρ ← ρ/10 (ρ/2 near the end), Δ ← max(Δ/2, ρ).
    pub fn reduce(&mut self, rho_end: f64) {
        let r = if self.rho > 16.0 * rho_end {
            0.1 * self.rho
        } else if self.rho > 2.0 * rho_end {
            (self.rho * rho_end).sqrt()
        } else {
            rho_end
        };
        self.rho = r.max(rho_end);
        self.delta = (0.5 * self.delta).max(self.rho);
    }
}
