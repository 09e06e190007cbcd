//! Vehicle problems, time-history plots and the rigid-thorax notice through
//! the binary, with small numerics (10 strips, 100 steps per cycle) and
//! small budgets.

mod common;

use std::path::Path;

use common::{flapopt, problem_path, scratch};

const SMALL: [&str; 4] = [
    "--set",
    "numerics.strips=10",
    "--set",
    "numerics.steps_per_cycle=100",
];

fn run_ok(args: &[&str]) -> common::Run {
    let run = flapopt(args);
    assert!(run.success, "{args:?}: {}", run.stderr);
    run
}

/// Width and height of a PNG, after decoding every pixel.
fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).expect("decodable pixels");
    (frame.width, frame.height)
}

/// Columns of a CSV file by header name.
fn csv_columns(path: &Path) -> Vec<(String, Vec<f64>)> {
    let mut r = csv::Reader::from_path(path).expect("csv");
    let names: Vec<String> = r
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let mut cols: Vec<(String, Vec<f64>)> = names.into_iter().map(|n| (n, Vec::new())).collect();
    for rec in r.records() {
        for (c, v) in cols.iter_mut().zip(rec.expect("row").iter()) {
            c.1.push(v.parse().expect("a number"));
        }
    }
    cols
}

fn column<'a>(cols: &'a [(String, Vec<f64>)], name: &str) -> &'a [f64] {
    &cols
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .1
}

fn f(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v}"))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

#[test]
fn vehicle_report_agrees_with_its_time_series() {
    let dir = scratch("vehicle");
    let out = dir.display().to_string();
    let problem = problem_path("nano_hummingbird.toml");
    let mut args = vec!["optimize", problem.as_str(), "--budget", "6", "--out", &out];
    args.extend(SMALL);
    let text = run_ok(&args).stdout;
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let v = &summary["vehicle"];
    // The file's vehicle: 19 g, two wings, 0.444 W·h at efficiency 0.5.
    assert_eq!(f(v, "mass_kg"), 0.019);
    assert_eq!(v["wings"], 2);
    assert!(close(f(v, "weight_n"), 0.019 * 9.81, 1e-12));
    assert!(close(
        f(v, "total_lift_n"),
        2.0 * f(v, "lift_per_wing_n"),
        1e-12
    ));
    assert!(close(
        f(v, "lift_to_weight"),
        f(v, "total_lift_n") / f(v, "weight_n"),
        1e-12
    ));
    assert!(close(
        f(v, "total_power_w"),
        2.0 * f(v, "power_per_wing_w"),
        1e-12
    ));
    assert!(close(
        f(v, "specific_power_w_per_kg"),
        f(v, "total_power_w") / 0.019,
        1e-12
    ));
    assert!(close(
        f(v, "hover_time_s"),
        0.444 * 3600.0 * 0.5 / f(v, "total_power_w"),
        1e-12
    ));
    assert_eq!(v["power_measure"], "positive", "the file's power measure");

    // The reported point is the best (or least-violation) point of the run.
    let point = if summary["feasible"] == true {
        &summary["best"]
    } else {
        &summary["least_violation"]
    };
    assert_eq!(v["feasible"], summary["feasible"]);
    assert_eq!(f(v, "lift_per_wing_n"), f(point, "mean_lift_n"));
    assert_eq!(
        f(v, "k_alpha_nm_per_rad"),
        f(&point["variables"], "k_alpha_nm_per_rad")
    );
    assert_eq!(
        f(v, "k_phi_nm_per_rad"),
        f(&point["variables"], "k_phi_nm_per_rad")
    );
    assert_eq!(
        f(v, "amplitude_deg"),
        f(&point["variables"], "amplitude_deg")
    );

    // Against the best design's final cycle in timeseries.csv.
    let cols = csv_columns(&dir.join("timeseries.csv"));
    let torque = column(&cols, "driver_torque_nm");
    let power = column(&cols, "power_w");
    let dphi: Vec<f64> = {
        let phi = column(&cols, "phi_rad");
        let t = column(&cols, "t_s");
        (1..phi.len())
            .map(|i| (phi[i] - phi[i - 1]) / (t[i] - t[i - 1]))
            .collect()
    };
    let steps = point["result"]["stats"]["steps_per_cycle"]
        .as_u64()
        .unwrap();
    assert!(
        [100, 200, 400].contains(&steps),
        "requested or refined: {steps}"
    );
    assert_eq!(torque.len() as u64, steps, "one row per step");
    let peak_torque = torque.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    let peak_power = power.iter().fold(f64::NEG_INFINITY, |m, &p| m.max(p));
    assert_eq!(f(v, "peak_driver_torque_nm"), peak_torque);
    assert_eq!(f(v, "peak_driver_power_w"), peak_power);
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let positive: Vec<f64> = power.iter().map(|p| p.max(0.0)).collect();
    assert!(close(f(v, "power_per_wing_w"), mean(&positive), 1e-9));
    assert!(peak_torque >= mean(torque).abs() && peak_torque > 0.0);
    assert!(peak_power >= mean(power));
    // P = Q_φ φ̇: the largest power is at most peak torque × peak rate.
    let peak_rate = dphi.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(
        peak_power <= 1.05 * peak_torque * peak_rate,
        "{peak_power} vs {peak_torque}·{peak_rate}"
    );

    assert!(
        text.contains("vehicle: 19.0 g, 2 wings, weight 0.186 N"),
        "{text}"
    );
    assert!(text.contains("hover time: "), "{text}");
    assert!(
        text.contains("k_α ") && text.contains("N·m/rad") && text.contains("°"),
        "{text}"
    );
    // optimize --out: the best design's pictures too.
    for name in [
        "flapping_angles.png",
        "wing_deformation.png",
        "lift.png",
        "power.png",
    ] {
        assert_eq!(png_size(&dir.join(name)), (960, 540), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The shipped vehicles: their weight sets the lift constraint, and their
/// wings (at the file's start values, 20 strips) reach a periodic state
/// with the small deformations the plate model is meant for.
#[test]
fn vehicle_problems_simulate_within_the_model() {
    for (name, mass) in [("nano_hummingbird.toml", 0.019), ("robobee.toml", 80e-6)] {
        let path = problem_path(name);
        let p = flapopt::problem::ProblemFile::load(Some(path.as_ref()), &[]).unwrap();
        let d = p.design(None).unwrap();
        assert_eq!(
            d.constraints()[0].limit(),
            mass * 9.81 / 2.0,
            "{name}: half the weight"
        );
        let v: serde_json::Value = serde_json::from_str(
            &run_ok(&[
                "simulate",
                &path,
                "--set",
                "numerics.strips=20",
                "--format",
                "json",
            ])
            .stdout,
        )
        .unwrap();
        assert_eq!(v["converged"], true, "{name}");
        let a = &v["amplitude_deg"];
        assert!(
            f(a, "tip_bending") < 5.0 && f(a, "tip_twist") < 2.0,
            "{name}: {a}"
        );
        // Mean lift of one wing at 60° is within a factor 10 of its weight share.
        let share = mass * 9.81 / 2.0;
        let lift = f(&v, "mean_lift_n");
        assert!(
            lift > share / 10.0 && lift < share * 10.0,
            "{name}: {lift} vs {share}"
        );
    }
}

#[test]
fn driver_limits_are_constraints() {
    let problem = problem_path("nano_hummingbird.toml");
    let mut args = vec![
        "optimize",
        problem.as_str(),
        "--budget",
        "3",
        "--format",
        "json",
        "--set",
        "optimize.max_driver_torque_nm=1e-9",
        "--set",
        "optimize.max_driver_power_w=1e-9",
    ];
    args.extend(SMALL);
    let v: serde_json::Value = serde_json::from_str(&run_ok(&args).stdout).unwrap();
    let kinds: Vec<&str> = v["constraints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["kind"].as_str().unwrap())
        .collect();
    // The lift, the two driver limits, then the file's `require_stable`.
    assert_eq!(
        kinds,
        [
            "min_lift_n",
            "max_driver_torque_nm",
            "max_driver_power_w",
            "max_floquet_modulus"
        ]
    );
    // No wing flaps on a nano-newton-metre: nothing is feasible, and the
    // reported g values are 1 − peak/limit of the vehicle's own peaks.
    assert_eq!(v["feasible"], false);
    let g = &v["least_violation"]["constraints"];
    let veh = &v["vehicle"];
    assert!(close(
        f(g, "max_driver_torque_nm"),
        1.0 - f(veh, "peak_driver_torque_nm") / 1e-9,
        1e-12
    ));
    assert!(close(
        f(g, "max_driver_power_w"),
        1.0 - f(veh, "peak_driver_power_w") / 1e-9,
        1e-12
    ));
}

#[test]
fn simulate_plots_four_pictures() {
    let dir = scratch("plots");
    let out = dir.display().to_string();
    let mut args = vec!["simulate", "--out", &out, "--plot"];
    args.extend(SMALL);
    let text = run_ok(&args).stdout;
    for name in [
        "flapping_angles.png",
        "wing_deformation.png",
        "lift.png",
        "power.png",
    ] {
        assert!(text.contains(name), "{text}");
        assert_eq!(png_size(&dir.join(name)), (960, 540), "{name}");
    }
    // Without --plot, no pictures.
    let plain = scratch("plots-none");
    let plain_out = plain.display().to_string();
    let mut args = vec!["simulate", "--out", &plain_out];
    args.extend(SMALL);
    run_ok(&args);
    assert!(!plain.join("lift.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&plain).unwrap();
}

#[test]
fn rigid_thorax_drops_k_phi_with_a_notice() {
    let mut args = vec![
        "optimize",
        "--set",
        "thorax.model=rigid",
        "--budget",
        "3",
        "--format",
        "json",
    ];
    args.extend(SMALL);
    let run = run_ok(&args);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{}", run.stderr);
    assert!(lines[0].starts_with("note: "), "{}", lines[0]);
    assert!(
        lines[0].contains("optimize.variables.k_phi_nm_per_rad dropped"),
        "{}",
        lines[0]
    );
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let point = if v["feasible"] == true {
        &v["best"]
    } else {
        &v["least_violation"]
    };
    let vars = point["variables"].as_object().unwrap();
    let keys: Vec<&str> = vars.keys().map(String::as_str).collect();
    assert_eq!(keys, ["amplitude_deg", "k_alpha_nm_per_rad"]);
    // The compliant default prints no notice.
    let mut args = vec!["optimize", "--budget", "2", "--format", "json"];
    args.extend(SMALL);
    assert_eq!(run_ok(&args).stderr, "");
}

/// One-line `error: ...` with every needle, exit 2 (bad input), nothing on stdout.
fn assert_error(args: &[&str], needles: &[&str]) {
    let run = flapopt(args);
    assert_eq!(run.code, Some(2), "bad input: {args:?}: {}", run.stderr);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: {}", run.stderr);
    assert!(lines[0].starts_with("error: "), "{}", lines[0]);
    for n in needles {
        assert!(lines[0].contains(n), "{args:?}: `{n}` not in {}", lines[0]);
    }
    assert!(run.stdout.is_empty());
}

#[test]
fn bad_vehicle_and_plot_input() {
    let hb = problem_path("nano_hummingbird.toml");
    for (set, needles) in [
        (
            "vehicle.mass_kg=0",
            ["vehicle.mass_kg = 0", "must be finite and > 0"],
        ),
        (
            "vehicle.mass_kg=-0.019",
            ["vehicle.mass_kg = -0.019", "must be finite and > 0"],
        ),
        (
            "vehicle.battery_wh=0",
            ["vehicle.battery_wh = 0", "must be finite and > 0"],
        ),
        (
            "vehicle.drivetrain_efficiency=1.2",
            ["vehicle.drivetrain_efficiency = 1.2", "(0, 1]"],
        ),
        (
            "vehicle.lift_margin=-1",
            ["vehicle.lift_margin = -1", "> 0"],
        ),
    ] {
        assert_error(&["optimize", &hb, "--set", set], &needles);
        // --min-lift replaces the vehicle's lift, but the vehicle is still checked.
        assert_error(
            &["optimize", &hb, "--min-lift", "0.05", "--set", set],
            &needles[..1],
        );
    }
    assert_error(&["simulate", "--plot"], &["--plot needs --out DIR"]);
}
