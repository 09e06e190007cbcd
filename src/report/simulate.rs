//! The report of one simulation: `summary.json`, `timeseries.csv` and the
//! text summary.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::format::{deg, qty};
use crate::output::{create_out_dir, to_json, write_text, OutputError, VERSION};
use crate::params::Params;
use crate::simulate::SimResult;
use crate::table::timeseries::{timeseries_columns, write_columns_csv};

/// The JSON object of one simulation: the result, the parameters as run,
/// and the crate version.
#[derive(Debug, Serialize)]
pub struct SimulateReport<'a> {
    #[serde(flatten)]
    pub result: &'a SimResult,
    pub problem: &'a Params,
    pub version: &'static str,
}

impl<'a> SimulateReport<'a> {
    pub fn new(result: &'a SimResult, problem: &'a Params) -> Self {
        SimulateReport {
            result,
            problem,
            version: VERSION,
        }
    }
}

/// Write `summary.json` and `timeseries.csv` of one simulation into `dir`.
pub fn write_simulate_outputs(
    dir: &Path,
    result: &SimResult,
    problem: &Params,
) -> Result<Vec<PathBuf>, OutputError> {
    create_out_dir(dir)?;
    let summary = dir.join("summary.json");
    write_text(&summary, &to_json(&SimulateReport::new(result, problem))?)?;
    let series = dir.join("timeseries.csv");
    write_columns_csv(&series, &timeseries_columns(&result.final_cycle))?;
    Ok(vec![summary, series])
}

/// " ± error at N steps per cycle" (", UNRESOLVED" after it where the
/// margin is within the error) where the verdict was refined; empty
/// elsewhere.
pub fn modulus_error_text(st: &crate::simulate::Stability) -> String {
    st.modulus_error.map_or(String::new(), |e| {
        format!(
            " ± {e:.2e} at {} steps per cycle{}",
            st.verdict_steps,
            if st.resolved { "" } else { ", UNRESOLVED" }
        )
    })
}

/// The human summary of one simulation.
pub fn simulate_text(origin: &str, r: &SimResult) -> String {
    let a = &r.amplitude_deg;
    let s = &r.stats;
    let mut t = String::new();
    // Writing into a String cannot fail.
    let _ = writeln!(t, "flapopt {VERSION} simulate: {origin}");
    let _ = writeln!(t, "  mean lift L̄               {}", qty(r.mean_lift_n, "N"));
    let _ = writeln!(
        t,
        "  mean power P̄              {}",
        qty(r.mean_power_w, "W")
    );
    let _ = writeln!(
        t,
        "  mean positive power P̄₊    {}",
        qty(r.mean_positive_power_w, "W")
    );
    let _ = writeln!(
        t,
        "  aerodynamic dissipation   {}",
        qty(r.mean_aero_dissipation_w, "W")
    );
    let _ = writeln!(
        t,
        "  structural dissipation    {}",
        qty(r.mean_structural_dissipation_w, "W")
    );
    let _ = writeln!(
        t,
        "  lift per power PL = L̄/P̄   {}",
        qty(r.lift_per_power_n_per_w, "N/W")
    );
    let _ = writeln!(
        t,
        "  amplitudes                φ_w {}, α {}, tip twist {}, tip bending {}",
        deg(a.phi_w),
        deg(a.alpha),
        deg(a.tip_twist),
        deg(a.tip_bending)
    );
    let _ = writeln!(t, "  phase lag of φ_w behind φ {}", deg(r.phase_lag_deg));
    let _ = writeln!(
        t,
        "  periodic state            {} after {} cycles (mismatch {:.2e}, tolerance {:.1e}, solver {:?})",
        if r.status.converged {
            "converged"
        } else {
            "NOT converged"
        },
        r.cycles,
        r.status.periodic_residual,
        r.status.periodic_tol,
        r.status.solver
    );
    if let Some(why) = &r.status.fallback_from {
        let _ = writeln!(
            t,
            "  fallback                  {} from rest, because {} found none: {why}",
            r.status.solver.name(),
            r.status.requested.name()
        );
    }
    for v in &r.suspect {
        let _ = writeln!(t, "  SUSPECT                   {v}");
    }
    let st = &r.stability;
    let error = modulus_error_text(st);
    let _ = writeln!(
        t,
        "  stability                 {} (largest Floquet multiplier |μ| {:.4}{error}; in-plane u pair |μ| {:.6}, excluded)",
        st.verdict(),
        st.max_floquet_modulus,
        st.in_plane_modulus
    );
    let refined = r.status.refined_from.map_or(String::new(), |n| {
        format!(", refined from the {n} requested: a step or every solver failed at fewer")
    });
    let _ = writeln!(
        t,
        "  work                      {} steps ({} per cycle{refined}), {} Newton iterations, {} residuals, {} factorizations",
        s.steps, s.steps_per_cycle, s.newton_iterations, s.residual_evaluations, s.factorizations
    );
    let v = &s.verdict_refinement;
    if v.solves > 0 {
        let _ = writeln!(
            t,
            "  verdict refinement        {} solve{} up to {} steps per cycle: {} steps, {} Newton iterations, {} exact Jacobians",
            v.solves,
            if v.solves == 1 { "" } else { "s" },
            st.verdict_steps,
            v.steps,
            v.newton_iterations,
            v.jacobians
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::tests::sample_result;

    fn params() -> Params {
        crate::problem::ProblemFile::from_toml(crate::problem::HAWKMOTH_BENCHMARK, "t", &[])
            .unwrap()
            .params
    }

    #[test]
    fn report_has_result_problem_and_version() {
        let r = sample_result();
        let p = params();
        let v: serde_json::Value =
            serde_json::from_str(&to_json(&SimulateReport::new(&r, &p)).unwrap()).unwrap();
        for key in [
            "mean_lift_n",
            "mean_power_w",
            "mean_positive_power_w",
            "mean_aero_dissipation_w",
            "mean_structural_dissipation_w",
            "lift_per_power_n_per_w",
            "converged",
            "status",
            "stability",
            "cycles",
            "phase_lag_deg",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        assert_eq!(v["amplitude_deg"]["tip_bending"], 2.0);
        assert_eq!(v["stats"]["steps"], 4800);
        assert_eq!(v["status"]["solver"], "shooting");
        assert_eq!(v["status"]["periodic_tol"], 1e-7);
        assert_eq!(v["stability"]["stable"], true);
        assert_eq!(v["stability"]["max_floquet_modulus"], 0.63);
        assert_eq!(v["stability"]["multipliers"][1][1], 0.63);
        assert_eq!(v["problem"]["wing"]["span_m"], 0.06);
        assert_eq!(v["version"], VERSION);
        assert!(v.get("final_cycle").is_none());
    }

    #[test]
    fn writes_summary_and_timeseries() {
        let dir = std::env::temp_dir().join(format!("flapopt-out-{}", std::process::id()));
        let files =
            write_simulate_outputs(&dir.join("nested"), &sample_result(), &params()).unwrap();
        assert_eq!(files.len(), 2);
        let csv = std::fs::read_to_string(&files[1]).unwrap();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next().unwrap(),
            "t_s,phi_rad,phi_w_rad,alpha_rad,tip_twist_rad,tip_bending_rad,u_m,lift_n,\
             lift_translational_n,lift_rotational_n,lift_coupling_n,lift_added_mass_n,\
             power_w,power_inertial_w,power_aero_w,power_elastic_w,power_structural_w,\
             driver_torque_nm"
        );
        assert_eq!(lines.count(), 4);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn text_summary_mentions_the_numbers() {
        let t = simulate_text("x.toml", &sample_result());
        assert!(t.contains("x.toml") && t.contains("converged after 12 cycles"));
        assert!(t.contains("4800 steps"));
        assert!(t.contains("mean lift L̄               0.0210 N"), "{t}");
        assert!(t.contains("φ_w 61.0°, α 40.0°"), "{t}");
        assert!(t.contains("PL = L̄/P̄   0.420 N/W"), "{t}");
    }
}
