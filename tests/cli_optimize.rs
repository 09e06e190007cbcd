//! `flapopt optimize` through the binary, with a tiny budget and small
//! numerics (12 strips, 200 steps per cycle, 8 simulations: a few seconds
//! per run). Bad settings (budget 0, unknown method) are checked in
//! `tests/cli.rs`.

mod common;

use common::{flapopt, scratch};

/// Small numerics and budget shared by every run here.
const SMALL: [&str; 6] = [
    "--set",
    "numerics.strips=12",
    "--set",
    "numerics.steps_per_cycle=200",
    "--budget",
    "8",
];

/// `flapopt optimize SMALL extra...`, which must succeed.
fn optimize(extra: &[&str]) -> common::Run {
    let mut args = vec!["optimize"];
    args.extend(SMALL);
    args.extend(extra);
    let run = flapopt(&args);
    assert!(run.success, "{args:?}: {}", run.stderr);
    run
}

fn json(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["--format", "json"];
    args.extend(extra);
    let run = optimize(&args);
    serde_json::from_str(&run.stdout).expect("stdout is one JSON object")
}

#[test]
fn json_report_has_the_documented_keys() {
    let v = json(&["--method", "pso", "--seed", "3"]);
    assert_eq!(v["method"], "pso");
    assert_eq!(v["evaluations"], 8);
    assert_eq!(v["stop_reason"], "budget");
    assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["problem"]["numerics"]["strips"], 12);
    assert_eq!(v["settings"]["budget"], 8);
    assert!(v["feasible"].is_boolean());
    let best = if v["feasible"] == true {
        &v["best"]
    } else {
        &v["least_violation"]
    };
    for key in ["k_alpha_nm_per_rad", "k_phi_nm_per_rad", "amplitude_deg"] {
        assert!(best["variables"][key].is_number(), "best.variables.{key}");
    }
    let lift = best["mean_lift_n"].as_f64().expect("mean_lift_n");
    let power = best["mean_power_w"].as_f64().expect("mean_power_w");
    let pl = best["lift_per_power_n_per_w"]
        .as_f64()
        .expect("lift_per_power_n_per_w");
    assert!(power > 0.0);
    assert!((pl - lift / power).abs() <= 1e-12 * pl.abs(), "PL = L/P");
    assert_eq!(best["feasible"], v["feasible"]);
    let g = best["constraints"]["min_lift_n"].as_f64().expect("g");
    assert!((g - (lift / 0.02 - 1.0)).abs() < 1e-12, "g = L/0.02 - 1");
}

#[test]
fn out_dir_has_summary_history_and_plot() {
    let dir = scratch("optimize-out");
    let out = dir.join("run");
    let out_arg = out.display().to_string();
    let run = optimize(&["--out", &out_arg]);
    assert!(run.stdout.contains("summary.json"), "{}", run.stdout);

    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("summary.json is JSON");
    assert_eq!(summary["method"], "global", "the file's method");
    // The analysis of the best point: alternatives (the first is the best),
    // bounds, active constraints, and two extra simulations per variable.
    if summary["feasible"] == true {
        let alternatives = summary["alternatives"].as_array().expect("alternatives");
        assert_eq!(alternatives[0]["index"], summary["best"]["index"]);
        assert_eq!(alternatives[0]["margin_to_best"], 0.0);
        let sensitivity = summary["sensitivity"].as_array().expect("sensitivity");
        assert_eq!(sensitivity.len(), 3, "one row per variable");
        assert!(summary["on_bounds"].is_array());
        assert!(summary["active_constraints"].is_array());
    }
    assert!(summary["basins_explored"].as_u64().is_some());
    let evaluations = summary["evaluations"].as_u64().expect("evaluations");
    assert!((1..=8).contains(&evaluations));

    let csv = std::fs::read_to_string(out.join("history.csv")).expect("history.csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("index,k_alpha_nm_per_rad,k_phi_nm_per_rad,amplitude_deg,"));
    assert_eq!(
        lines.len() as u64,
        evaluations + 1,
        "one row per evaluation"
    );
    // The reported point (best, or least violation when none is feasible)
    // is its row of the history, feasible exactly when the run is.
    let feasible = summary["feasible"] == true;
    assert_eq!(summary["best"].is_null(), !feasible, "best iff feasible");
    let key = if feasible { "best" } else { "least_violation" };
    let i = summary[key]["index"].as_u64().expect("reported index");
    let row = lines[i as usize + 1];
    assert!(row.starts_with(&format!("{i},")), "{row}");
    let flag = if feasible { ",true," } else { ",false," };
    assert!(row.contains(flag), "{key} row feasible = {feasible}: {row}");

    let png = std::fs::read(out.join("convergence.png")).expect("convergence.png");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn unreachable_lift_reports_the_least_violation() {
    let v = json(&["--min-lift", "10"]);
    assert_eq!(v["feasible"], false);
    assert!(v["best"].is_null());
    let least = &v["least_violation"];
    let lift = least["mean_lift_n"].as_f64().expect("mean_lift_n");
    let violation = least["violation"].as_f64().expect("violation");
    // g = L̄/10 − 1 < 0, violation = −g.
    assert!((violation - (1.0 - lift / 10.0)).abs() < 1e-12, "{least}");
    assert!(violation > 0.9, "no design gets near 10 N: {violation}");
    assert_eq!(v["constraints"][0]["limit"], 10.0);

    let text = optimize(&["--min-lift", "10"]).stdout;
    assert!(text.contains("no feasible point found"), "{text}");
    assert!(text.contains("violation"), "{text}");
}

#[test]
fn a_point_short_of_a_local_optimum_is_flagged() {
    // Eight Nelder–Mead simulations stop far from an optimum: the ±10 %
    // sensitivity steps that keep every constraint and raise PL are listed,
    // and they are exactly the sensitivity rows with ΔPL > 0 and g ≥ 0.
    let args = ["--method", "nelder-mead"];
    let v = json(&args);
    let better = v["better_steps"].as_array().expect("better_steps");
    let mut expected = Vec::new();
    for s in v["sensitivity"].as_array().expect("sensitivity") {
        for (factor, d, g) in [
            (1.1, &s["delta_pl_up"], &s["min_constraint_up"]),
            (0.9, &s["delta_pl_down"], &s["min_constraint_down"]),
        ] {
            if let (Some(d), Some(g)) = (d.as_f64(), g.as_f64()) {
                if d > 0.0 && g >= 0.0 {
                    expected.push((s["variable"].as_str().unwrap().to_string(), factor, d));
                }
            }
        }
    }
    assert!(
        !expected.is_empty(),
        "8 simulations reached an optimum: {v}"
    );
    let got: Vec<(String, f64, f64)> = better
        .iter()
        .map(|b| {
            (
                b["variable"].as_str().unwrap().to_string(),
                b["factor"].as_f64().unwrap(),
                b["delta_pl"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(got, expected);
    let text = optimize(&args).stdout;
    assert!(text.contains("not a local optimum: "), "{text}");
}

#[test]
#[ignore = "slow (a multi-seed run and its single-seed twins); .ci/run runs it"]
fn several_seeds_report_the_best_of_the_single_seed_runs() {
    // Reference: the same optimisation run seed by seed (each run is
    // deterministic per seed, so every figure must match to the bit).
    let common = ["--method", "pso", "--min-lift", "0.005"];
    let single: Vec<serde_json::Value> = (4..7)
        .map(|seed| {
            let seed = seed.to_string();
            let mut args = common.to_vec();
            args.extend(["--seed", &seed]);
            json(&args)
        })
        .collect();
    let pl = |v: &serde_json::Value| v["best"]["lift_per_power_n_per_w"].as_f64();
    let mut args = common.to_vec();
    args.extend(["--seed", "4", "--seeds", "3"]);
    let v = json(&args);
    let runs = v["seeds"]["runs"].as_array().expect("seeds.runs");
    assert_eq!(runs.len(), 3);
    let pls: Vec<f64> = single.iter().map(|s| pl(s).expect("feasible")).collect();
    let top = pls.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let best = pls.iter().position(|&p| p == top).expect("a best");
    for (k, (row, s)) in runs.iter().zip(&single).enumerate() {
        assert_eq!(row["seed"], 4 + k as u64);
        assert_eq!(
            row["lift_per_power_n_per_w"].as_f64(),
            pl(s),
            "seed {}",
            4 + k
        );
        assert_eq!(row["variables"], s["best"]["variables"]);
        let margin = row["margin_to_best"].as_f64().expect("margin");
        assert!((margin - (top - pls[k]) / top).abs() < 1e-15, "{margin}");
    }
    // The reported answer is the best seed's whole report.
    assert_eq!(v["seeds"]["best_seed"], 4 + best as u64);
    assert_eq!(v["seed"], 4 + best as u64);
    assert_eq!(v["best"], single[best]["best"]);
    let agreeing = pls.iter().filter(|&&p| (top - p) / top <= 0.01).count();
    assert_eq!(v["seeds"]["agreeing"], agreeing);
    let text = optimize(&args).stdout;
    assert!(
        text.contains(&format!(
            "seeds: {agreeing} of 3 runs end within 1 % of the best PL"
        )),
        "{text}"
    );
    // Without --seeds there is no seeds object.
    assert!(single[0].get("seeds").is_none());
}
