//! `flapopt front` through the binary, with small numerics (10 strips, 100
//! or 200 steps per cycle).

mod common;

use common::{flapopt, scratch};

const SMALL: [&str; 6] = [
    "--set",
    "numerics.strips=10",
    "--set",
    "numerics.steps_per_cycle=100",
    "--budget",
    "6",
];

#[test]
fn front_csv_png_and_monotone_pl() {
    let dir = scratch("front");
    let out = dir.display().to_string();
    let mut args = vec!["front", "--min-lift", "0.01..0.03:3", "--out", &out];
    args.extend(SMALL);
    let run = flapopt(&args);
    assert!(run.success, "{}", run.stderr);
    // The rigid pass drops k_phi, saying so once.
    assert_eq!(
        run.stderr
            .lines()
            .filter(|l| l.contains("k_phi_nm_per_rad dropped"))
            .count(),
        1,
        "{}",
        run.stderr
    );

    let mut reader = csv::Reader::from_path(dir.join("front.csv")).expect("front.csv");
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "thorax",
            "min_lift_n",
            "k_alpha_nm_per_rad",
            "k_phi_nm_per_rad",
            "amplitude_deg",
            "mean_lift_n",
            "mean_power_w",
            "lift_per_power_n_per_w",
            "evaluations",
            "method",
            "budget",
            "feasible",
            "design_from_min_lift_n"
        ]
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    // 3 lifts × (compliant, rigid).
    assert_eq!(rows.len(), 6);
    let num = |r: &csv::StringRecord, i: usize| r[i].parse::<f64>().ok();
    for (k, thorax) in ["compliant", "rigid"].into_iter().enumerate() {
        let mine = &rows[3 * k..3 * k + 3];
        assert!(mine.iter().all(|r| &r[0] == thorax));
        let lifts: Vec<f64> = mine.iter().map(|r| num(r, 1).unwrap()).collect();
        for (l, want) in lifts.iter().zip([0.01, 0.02, 0.03]) {
            assert!((l - want).abs() < 1e-12, "{lifts:?}");
        }
        let mut previous = f64::INFINITY;
        for r in mine {
            let (evaluations, budget) = (num(r, 8).unwrap(), num(r, 10).unwrap());
            // --budget 6 caps every optimisation; a lift the way up
            // passed has two.
            assert!(budget == 6.0 || budget == 12.0, "{r:?}");
            assert!((1.0..=budget).contains(&evaluations), "{r:?}");
            // k_phi: present for the compliant thorax, empty for the rigid one.
            assert_eq!(r[3].is_empty(), thorax == "rigid", "{r:?}");
            if &r[11] == "true" {
                let (lift, power, pl) =
                    (num(r, 5).unwrap(), num(r, 6).unwrap(), num(r, 7).unwrap());
                assert!(
                    lift >= num(r, 1).unwrap() * (1.0 - 1e-12),
                    "feasible lift: {r:?}"
                );
                assert!(
                    num(r, 12).unwrap() >= num(r, 1).unwrap(),
                    "found at this or a higher lift"
                );
                // PL = L̄/P̄ (net power, the benchmark's measure).
                assert!((pl - lift / power).abs() <= 1e-12 * pl, "{r:?}");
                assert!(pl <= previous, "PL rises with the required lift: {r:?}");
                previous = pl;
            } else {
                previous = f64::NEG_INFINITY;
            }
        }
    }

    let file = std::fs::File::open(dir.join("front.png")).unwrap();
    let mut png = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; png.output_buffer_size()];
    let frame = png.next_frame(&mut buf).unwrap();
    assert_eq!((frame.width, frame.height), (960, 560));

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["rows"].as_array().unwrap().len(), 6);
    assert!(
        run.stdout.contains("compliant") && run.stdout.contains("rigid"),
        "{}",
        run.stdout
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_front_input_is_one_line() {
    for (range, needle) in [
        ("0.01..0.03:1", "N must be an integer in [2, 1000]"),
        ("0.03..0.01:3", "B must be > A"),
        ("-1..0.01:3", "A must be > 0"),
        ("0.01", "expected A..B:N"),
    ] {
        let arg = format!("--min-lift={range}");
        let run = flapopt(&["front", &arg]);
        assert_eq!(run.code, Some(2), "bad input: {range}: {}", run.stderr);
        let lines: Vec<&str> = run.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{}", run.stderr);
        assert!(lines[0].starts_with("error: --min-lift "), "{}", lines[0]);
        assert!(lines[0].contains(needle), "{}", lines[0]);
        assert!(run.stdout.is_empty());
    }
}

/// The front.csv rows of one `front --out dir` run with `extra` arguments
/// (`dir` removed afterwards).
fn front_rows(dir: &std::path::Path, extra: &[&str]) -> Vec<FrontCsvRow> {
    let out = dir.display().to_string();
    let mut args = vec!["front", "--out", &out];
    args.extend(extra);
    let run = flapopt(&args);
    assert!(run.success, "{}", run.stderr);
    let mut reader = csv::Reader::from_path(dir.join("front.csv")).expect("front.csv");
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let rows = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            let num = |name: &str| r[col(name)].parse::<f64>().unwrap_or(f64::NAN);
            FrontCsvRow {
                thorax: r[col("thorax")].to_string(),
                min_lift: num("min_lift_n"),
                pl: num("lift_per_power_n_per_w"),
                lift: num("mean_lift_n"),
                evaluations: num("evaluations") as usize,
                method: r[col("method")].to_string(),
                budget: num("budget") as usize,
                feasible: &r[col("feasible")] == "true",
                from: num("design_from_min_lift_n"),
            }
        })
        .collect();
    std::fs::remove_dir_all(dir).unwrap();
    rows
}

#[derive(Debug)]
struct FrontCsvRow {
    thorax: String,
    min_lift: f64,
    pl: f64,
    lift: f64,
    evaluations: usize,
    method: String,
    budget: usize,
    feasible: bool,
    from: f64,
}

/// Without `--method`, the lifts between the highest and the lowest step
/// with sqp from their neighbour's optimum: at each of them the front is
/// within 0.1 % in PL of the global method's own optimisation at that lift
/// (`flapopt optimize --min-lift`, 100 simulations), for at most a step's
/// budget, and a step that found its own design ends on the lift
/// constraint (the KKT point: PL falls with the required lift, so the
/// constraint is active there). Measured (rigid thorax, 10 strips, 200
/// steps per cycle): PL 0.21938 and 0.21103 N/W at 15 and 20 mN, equal to
/// the global method's to 4 digits, in 45 (a step down and a step up) and
/// 9 simulations; the lift met to 4e-8.
#[test]
fn front_steps_with_sqp_between_global_ends() {
    let small = [
        "--set",
        "thorax.model=rigid",
        "--set",
        "numerics.strips=10",
        "--set",
        "numerics.steps_per_cycle=200",
    ];
    let mut args = small.to_vec();
    args.extend(["--min-lift", "0.01..0.025:4"]);
    let rows = front_rows(&scratch("front-stepped"), &args);
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert!(r.feasible && r.thorax == "rigid", "{r:?}");
        assert!(r.evaluations <= r.budget, "{r:?}");
        if r.min_lift == 0.01 || r.min_lift == 0.025 {
            assert_eq!((r.method.as_str(), r.budget), ("global", 100), "{r:?}");
            continue;
        }
        // One step down, and one up where the way up passed.
        assert_eq!(r.method, "sqp", "{r:?}");
        assert!(r.budget == 30 || r.budget == 60, "{r:?}");
        if r.from == r.min_lift {
            assert!(
                (r.lift / r.min_lift - 1.0).abs() <= 1e-6,
                "lift active: {r:?}"
            );
        }
        let lift = r.min_lift.to_string();
        let mut args = small.to_vec();
        args.extend(["optimize", "--min-lift", &lift, "--format", "json"]);
        args.rotate_left(small.len());
        let run = flapopt(&args);
        assert!(run.success, "{}", run.stderr);
        let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
        let global = v["best"]["lift_per_power_n_per_w"].as_f64().unwrap();
        assert!(
            r.pl >= global * (1.0 - 1e-3),
            "stepped {r:?} vs global {global}"
        );
    }
}
