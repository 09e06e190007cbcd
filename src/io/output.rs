//! Output writers shared by the commands: the text summary, the JSON report,
//! the final-cycle CSV, and the output directory.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::format::{deg, qty};

use crate::params::Params;
use crate::simulate::SimResult;

/// The crate version written into every report.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot create output directory {path}: {reason}")]
    CreateDir { path: String, reason: String },
    #[error("cannot write {path}: {reason}")]
    Write { path: String, reason: String },
    #[error("cannot read {path}: {reason}")]
    Read { path: String, reason: String },
    #[error("cannot encode {what}: {reason}")]
    Encode { what: String, reason: String },
}

impl OutputError {
    pub fn write(path: &Path, reason: impl ToString) -> Self {
        OutputError::Write {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }
}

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

/// Pretty JSON text of `value` (one object, trailing newline).
pub fn to_json<T: Serialize + ?Sized>(value: &T) -> Result<String, OutputError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| OutputError::Encode {
        what: "JSON".to_string(),
        reason: e.to_string(),
    })?;
    text.push('\n');
    Ok(text)
}

/// Create `dir` (and its parents) if needed.
pub fn create_out_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::CreateDir {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })
}

/// Write `text` to `path` atomically: into `path` + `.tmp` beside it, then
/// renamed over `path`, so a reader (or a run killed mid-write) sees the old
/// file or the new one, never half of one.
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| OutputError::write(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| OutputError::write(path, e))
}

/// Write CSV `records` (the header first) to `path` atomically, as
/// [`write_text`] does.
pub fn write_csv_atomic<R, T>(
    path: &Path,
    records: impl IntoIterator<Item = R>,
) -> Result<(), OutputError>
where
    R: IntoIterator<Item = T>,
    T: AsRef<[u8]>,
{
    let encode = |e: &dyn std::fmt::Display| OutputError::write(path, e);
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.write_record(r).map_err(|e| encode(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| encode(&e))?;
    let text = String::from_utf8(bytes).map_err(|e| encode(&e))?;
    write_text(path, &text)
}

pub use crate::simulate::timeseries_columns;

/// Write named columns as CSV (a header row, then one row per index).
pub fn write_columns_csv(path: &Path, columns: &[(&str, &[f64])]) -> Result<(), OutputError> {
    let rows = columns.first().map_or(0, |(_, c)| c.len());
    if let Some((name, c)) = columns.iter().find(|(_, c)| c.len() != rows) {
        return Err(OutputError::write(
            path,
            format!("column {name} has {} rows, expected {rows}", c.len()),
        ));
    }
    let mut w = csv::Writer::from_path(path).map_err(|e| OutputError::write(path, e))?;
    w.write_record(columns.iter().map(|(name, _)| *name))
        .map_err(|e| OutputError::write(path, e))?;
    for i in 0..rows {
        w.write_record(columns.iter().map(|(_, c)| c[i].to_string()))
            .map_err(|e| OutputError::write(path, e))?;
    }
    w.flush().map_err(|e| OutputError::write(path, e))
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
    let _ = writeln!(
        t,
        "  stability                 {} (largest Floquet multiplier |μ| {:.4}; in-plane u pair |μ| {:.6}, excluded)",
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
    t
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::params::Acceleration;
    use crate::simulate::{Amplitudes, PeriodicState, Stability, Stats, Status, TimeSeries};

    /// A made-up result with a short final cycle.
    pub(crate) fn sample_result() -> SimResult {
        let n = 4;
        let col = |k: f64| (0..n).map(|i| k * i as f64).collect::<Vec<_>>();
        SimResult {
            mean_lift_n: 0.021,
            mean_power_w: 0.05,
            mean_positive_power_w: 0.07,
            mean_aero_dissipation_w: 0.04,
            lift_per_power_n_per_w: 0.42,
            converged: true,
            status: Status {
                solver: Acceleration::Shooting,
                requested: Acceleration::Shooting,
                periodic_residual: 3e-8,
                periodic_tol: 1e-7,
                converged: true,
                warm_start: false,
                fallback_from: None,
                refined_from: None,
            },
            stability: Stability {
                max_floquet_modulus: 0.63,
                stable: true,
                in_plane_modulus: 0.99999,
                in_plane_share: 0.84,
                in_plane_rule: "test",
                multipliers: vec![[0.99999, 0.0], [0.0, 0.63]],
                monodromy_offset: 0.0,
            },
            periodic_state: PeriodicState::default(),
            cycles: 12,
            amplitude_deg: Amplitudes {
                phi_w: 61.0,
                alpha: 40.0,
                tip_twist: 3.0,
                tip_bending: 2.0,
            },
            phase_lag_deg: 5.0,
            stats: Stats {
                cycles: 12,
                steps: 4800,
                ..Stats::default()
            },
            final_march: Default::default(),
            suspect: Vec::new(),
            final_cycle: TimeSeries {
                t_s: col(0.01),
                phi: col(1.0),
                phi_w: col(1.0),
                alpha: col(1.0),
                tip_twist: col(1.0),
                tip_bending: col(1.0),
                u_m: col(1.0),
                lift_n: col(1.0),
                lift_translational_n: col(1.0),
                lift_rotational_n: col(1.0),
                lift_coupling_n: col(1.0),
                lift_added_mass_n: col(1.0),
                power_w: col(1.0),
                power_inertial_w: col(1.0),
                power_aero_w: col(1.0),
                power_elastic_w: col(1.0),
                driver_torque_nm: col(1.0),
            },
        }
    }

    fn params() -> Params {
        crate::io::ProblemFile::from_toml(crate::io::problem::HAWKMOTH_BENCHMARK, "t", &[])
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
             power_w,power_inertial_w,power_aero_w,power_elastic_w,driver_torque_nm"
        );
        assert_eq!(lines.count(), 4);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn ragged_columns_are_an_error() {
        let path = std::env::temp_dir().join("flapopt-ragged.csv");
        let e = write_columns_csv(&path, &[("a", &[1.0, 2.0]), ("b", &[1.0])]).unwrap_err();
        assert!(e.to_string().contains("column b has 1 rows, expected 2"));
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

#[cfg(test)]
mod atomic_tests {
    use super::write_text;

    #[test]
    fn write_text_replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("flapopt-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("summary.json");
        write_text(&path, "old").unwrap();
        write_text(&path, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("summary.json")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
