//! The self-checks every result passes before it is reported: finite
//! values, the periodic energy balance, and the range of validity of the
//! plate model. A failure names the check, the value and the limit.

use serde::Serialize;

use super::SimResult;

/// Relative energy-balance tolerance per (2π/N)², N the steps per cycle
/// used. The balance |P̄ − D̄| / D̄ of the trapezoidal rule falls as N⁻²:
/// measured 0.028–0.058·(2π/N)² on the shipped benchmark, Nano Hummingbird
/// and RoboBee (and the benchmark with E = 10 GPa), 1.25 on the beetle
/// validation case, and up to 6.2 (|P̄ − D̄| / D̄ = 1.5e-3 at 400 steps) on
/// designs the global optimizer visits on the wing problem; 30 leaves ≥ 5×
/// over the worst of those (tol 7.4e-3 at the default 400 steps), while the
/// energy-creating states it exists for are off by orders of magnitude
/// (7e13 at a 1e9 Hz drive).
pub const BALANCE_PER_STEP2: f64 = 30.0;

/// Largest peak tip bending |ζ(R)| and tip twist |η(R)| (degrees). The
/// von Kármán strains of docs/model.md §3 drop the ½(∂u_d/∂x0)² term of the
/// Green strain, whose size relative to the kept ½(∂w_d/∂x0)² is θ²/4 for a
/// rotation θ: 1.7 % at 15°.
pub const MAX_ELASTIC_ANGLE_DEG: f64 = 15.0;

/// One failed check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// `finite`, `energy_balance`, `tip_bending` or `tip_twist`.
    pub check: &'static str,
    /// The checked quantity.
    pub value: f64,
    /// Its allowed limit.
    pub limit: f64,
    /// What was compared, in words.
    pub detail: String,
}

/// The names of the checks, for reading a recorded [`Violation`] back.
const CHECKS: [&str; 4] = ["finite", "energy_balance", "tip_bending", "tip_twist"];

/// Read recorded [`Violation`]s back (a resumed run's journal), their
/// check names mapped to the static ones.
pub fn read_violations<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Vec<Violation>, D::Error> {
    #[derive(serde::Deserialize)]
    struct Recorded {
        check: String,
        value: f64,
        limit: f64,
        detail: String,
    }
    let recorded = <Vec<Recorded> as serde::Deserialize>::deserialize(d)?;
    recorded
        .into_iter()
        .map(|r| {
            let check = CHECKS
                .into_iter()
                .find(|c| *c == r.check)
                .ok_or_else(|| serde::de::Error::custom(format!("unknown check {:?}", r.check)))?;
            Ok(Violation {
                check,
                value: r.value,
                limit: r.limit,
                detail: r.detail,
            })
        })
        .collect()
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} check failed: {}", self.check, self.detail)
    }
}

/// The energy-balance tolerance at `steps` per cycle.
pub fn balance_tolerance(steps: usize) -> f64 {
    BALANCE_PER_STEP2 * (2.0 * std::f64::consts::PI / steps as f64).powi(2)
}

/// Every check `r` fails (empty when it passes); `air` says whether the
/// model has air (ρ_f > 0).
pub fn violations(r: &SimResult, air: bool) -> Vec<Violation> {
    let mut out = Vec::new();
    if let Some(v) = non_finite(r) {
        out.push(v);
        return out;
    }
    out.extend(energy_balance(r, air));
    let s = &r.final_cycle;
    for (check, series) in [("tip_bending", &s.tip_bending), ("tip_twist", &s.tip_twist)] {
        let peak = series.iter().fold(0.0_f64, |m, x| m.max(x.abs())).to_degrees();
        if peak > MAX_ELASTIC_ANGLE_DEG {
            out.push(Violation {
                check,
                value: peak,
                limit: MAX_ELASTIC_ANGLE_DEG,
                detail: format!(
                    "peak {} {peak:.3}° exceeds {MAX_ELASTIC_ANGLE_DEG}°, the range of the \
                     moderate-rotation (von Kármán) plate model",
                    check.replace('_', " ")
                ),
            });
        }
    }
    out
}

fn non_finite(r: &SimResult) -> Option<Violation> {
    let a = &r.amplitude_deg;
    let means = [
        ("mean_lift_n", r.mean_lift_n),
        ("mean_power_w", r.mean_power_w),
        ("mean_positive_power_w", r.mean_positive_power_w),
        ("mean_aero_dissipation_w", r.mean_aero_dissipation_w),
        ("mean_structural_dissipation_w", r.mean_structural_dissipation_w),
        ("amplitude_deg.phi_w", a.phi_w),
        ("amplitude_deg.alpha", a.alpha),
        ("amplitude_deg.tip_twist", a.tip_twist),
        ("amplitude_deg.tip_bending", a.tip_bending),
        ("phase_lag_deg", r.phase_lag_deg),
    ];
    let bad = means.iter().find(|(_, v)| !v.is_finite()).copied().or_else(|| {
        super::timeseries_columns(&r.final_cycle)
            .into_iter()
            .find_map(|(name, xs)| xs.iter().find(|x| !x.is_finite()).map(|&x| (name, x)))
    })?;
    Some(Violation {
        check: "finite",
        value: bad.1,
        limit: f64::MAX,
        detail: format!("{} = {}", bad.0, bad.1),
    })
}

/// Over a periodic cycle the kinetic and elastic energies return to their
/// start, so P̄ = D̄ = D̄_aero + D̄_s (docs/model.md §5, §5.1). Relative to D̄
/// with air; without air D̄ = D̄_s (0 without structural damping) and P̄ −
/// D̄ is compared with P̄₊.
fn energy_balance(r: &SimResult, air: bool) -> Option<Violation> {
    let (p, d) = (
        r.mean_power_w,
        r.mean_aero_dissipation_w + r.mean_structural_dissipation_w,
    );
    let (scale, against) = if air {
        (d, "D̄")
    } else {
        (r.mean_positive_power_w, "P̄₊ (no air)")
    };
    let tol = balance_tolerance(r.stats.steps_per_cycle);
    let rel = (p - d).abs() / scale;
    if scale > 0.0 && rel <= tol {
        return None;
    }
    Some(Violation {
        check: "energy_balance",
        value: rel,
        limit: tol,
        detail: format!(
            "|P̄ - D̄| / {against} = {rel:.3e} (P̄ {p:.4e} W, D̄ = D̄_aero + D̄_s {d:.4e} W) exceeds {tol:.2e} \
             (= {BALANCE_PER_STEP2}·(2π/N)², N = {} steps per cycle)",
            r.stats.steps_per_cycle
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::tests::sample_result;

    /// The sample result with P̄ = D̄ (to `rel`), 400 steps per cycle and
    /// small elastic angles: it passes every check.
    fn balanced(rel: f64) -> SimResult {
        let mut r = sample_result();
        r.mean_power_w = r.mean_aero_dissipation_w * (1.0 + rel);
        r.stats.steps_per_cycle = 400;
        r.final_cycle.tip_bending = vec![0.0, 0.1, -0.1, 0.0];
        r.final_cycle.tip_twist = vec![0.0, 0.05, -0.05, 0.0];
        r
    }

    fn checks(r: &SimResult, air: bool) -> Vec<&'static str> {
        violations(r, air).iter().map(|v| v.check).collect()
    }

    #[test]
    fn a_balanced_result_passes() {
        assert!(violations(&balanced(1e-5), true).is_empty());
        assert_eq!(balance_tolerance(400), 30.0 * (2.0 * std::f64::consts::PI / 400.0).powi(2));
    }

    #[test]
    fn energy_balance_fails_beyond_its_tolerance() {
        let tol = balance_tolerance(400);
        assert!(violations(&balanced(0.99 * tol), true).is_empty());
        let v = violations(&balanced(1.01 * tol), true);
        assert_eq!(v.len(), 1);
        assert_eq!((v[0].check, v[0].limit), ("energy_balance", tol));
        assert!((v[0].value / (1.01 * tol) - 1.0).abs() < 1e-9, "{}", v[0].value);
        // Negative dissipation with air fails whatever the mismatch.
        let mut r = balanced(0.0);
        r.mean_aero_dissipation_w = -1e-9;
        r.mean_power_w = -1e-9;
        assert_eq!(checks(&r, true), ["energy_balance"]);
        // Without air P̄ is compared with P̄₊: a small P̄ passes.
        r.mean_aero_dissipation_w = 0.0;
        r.mean_power_w = 1e-3 * tol * r.mean_positive_power_w;
        assert!(checks(&r, false).is_empty());
    }

    #[test]
    fn non_finite_values_name_the_quantity() {
        let mut r = balanced(0.0);
        r.final_cycle.driver_torque_nm[2] = f64::NAN;
        let v = violations(&r, true);
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].check, "finite");
        assert_eq!(v[0].detail, "driver_torque_nm = NaN");
        let mut r = balanced(0.0);
        r.mean_lift_n = f64::INFINITY;
        assert_eq!(violations(&r, true)[0].detail, "mean_lift_n = inf");
    }

    #[test]
    fn elastic_angles_beyond_the_plate_model_fail() {
        let mut r = balanced(0.0);
        r.final_cycle.tip_bending[1] = -16f64.to_radians();
        r.final_cycle.tip_twist[2] = 14.9f64.to_radians();
        let v = violations(&r, true);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!((v[0].check, v[0].limit), ("tip_bending", 15.0));
        assert!((v[0].value - 16.0).abs() < 1e-9);
        r.final_cycle.tip_twist[2] = 15.1f64.to_radians();
        assert_eq!(checks(&r, true), ["tip_bending", "tip_twist"]);
    }

    #[test]
    fn violations_read_back_as_written() {
        let v = vec![Violation {
            check: "tip_twist",
            value: 15.8,
            limit: 15.0,
            detail: "peak tip twist".into(),
        }];
        let text = serde_json::to_string(&v).unwrap();
        let mut de = serde_json::Deserializer::from_str(&text);
        assert_eq!(read_violations(&mut de).unwrap(), v);
        let bad = text.replace("tip_twist", "tip_wist");
        let mut de = serde_json::Deserializer::from_str(&bad);
        assert!(read_violations(&mut de).is_err());
    }
}
