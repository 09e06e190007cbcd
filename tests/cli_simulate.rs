//! Successful `flapopt simulate` runs through the binary.

mod common;

use common::{flapopt, problem_path, scratch};

fn json(args: &[&str]) -> serde_json::Value {
    let run = flapopt(args);
    assert!(run.success, "{args:?}: {}", run.stderr);
    serde_json::from_str(&run.stdout).expect("stdout is one JSON object")
}

#[test]
fn json_report_has_the_documented_keys() {
    let v = json(&["simulate", "--format", "json"]);
    for key in [
        "mean_lift_n",
        "mean_power_w",
        "mean_positive_power_w",
        "mean_aero_dissipation_w",
        "lift_per_power_n_per_w",
        "converged",
        "cycles",
        "phase_lag_deg",
        "stats",
        "problem",
        "version",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["phi_w", "alpha", "tip_twist", "tip_bending"] {
        assert!(v["amplitude_deg"][key].is_number(), "amplitude_deg.{key}");
    }
    assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["problem"]["drive"]["frequency_hz"], 25.0);
}

#[test]
fn default_problem_equals_the_benchmark_file() {
    let embedded = json(&["simulate", "--format", "json"]);
    let file = json(&[
        "simulate",
        &problem_path("hawkmoth_benchmark.toml"),
        "--format",
        "json",
    ]);
    assert_eq!(embedded, file);
}

#[test]
fn set_changes_the_run() {
    let v = json(&[
        "simulate",
        "--set",
        "drive.amplitude_deg=45",
        "--format",
        "json",
    ]);
    assert_eq!(v["problem"]["drive"]["amplitude_deg"], 45.0);
    // The result is the library's at 45° (bit for bit) and not the default's.
    let mut p = flapopt::Params::hawkmoth_benchmark();
    p.drive.amplitude_deg = 45.0;
    let lib = flapopt::simulate(&p).expect("simulates");
    assert_eq!(v["mean_lift_n"].as_f64(), Some(lib.mean_lift_n));
    assert_eq!(v["mean_power_w"].as_f64(), Some(lib.mean_power_w));
    let default = flapopt::simulate(&flapopt::Params::hawkmoth_benchmark()).expect("simulates");
    let ratio = lib.mean_lift_n / default.mean_lift_n;
    assert!((0.3..0.8).contains(&ratio), "L̄(45°)/L̄(60°) = {ratio}");
}

#[test]
fn text_summary_and_out_dir() {
    let dir = scratch("simulate-out").join("run");
    let dir_s = dir.display().to_string();
    let run = flapopt(&[
        "simulate",
        &problem_path("hawkmoth_benchmark.toml"),
        "--set",
        "thorax.model=rigid",
        "--out",
        &dir_s,
    ]);
    assert!(run.success, "{}", run.stderr);
    assert!(run.stdout.contains("lift per power"), "{}", run.stdout);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(summary["mean_lift_n"].is_number());
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t_s,phi_rad,phi_w_rad,alpha_rad"));
    assert_eq!(
        header.split(',').count(),
        18,
        "with power_structural_w and driver_torque_nm"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 400, "one row per step of the final cycle");
    assert!(rows.iter().all(|r| r.split(',').count() == 18));
}
