//! Bad input to `flapopt simulate`: one-line errors, exit code 2 (bad input),
//! no panic; a run failure exits with 1.

mod common;

use common::{benchmark_text, flapopt, problem_path, scratch};

/// Assert a one-line `error: ...` naming every needle, exit code 2.
fn assert_error(args: &[&str], needles: &[&str]) {
    let run = flapopt(args);
    assert!(!run.success, "{args:?} succeeded: {}", run.stdout);
    assert_eq!(run.code, Some(2), "{args:?}: {}", run.stderr);
    assert!(
        !run.stderr.contains("panicked"),
        "{args:?} panicked: {}",
        run.stderr
    );
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {}", run.stderr);
    assert!(lines[0].starts_with("error: "), "{args:?}: {}", lines[0]);
    for needle in needles {
        assert!(
            lines[0].contains(needle),
            "{args:?}: `{needle}` not in {}",
            lines[0]
        );
    }
    assert!(run.stdout.is_empty(), "{args:?} printed: {}", run.stdout);
}

/// Write `text` as a problem file in a scratch directory; its path.
fn problem_file(name: &str, text: &str) -> String {
    let path = scratch(name).join("problem.toml");
    std::fs::write(&path, text).expect("write problem");
    path.display().to_string()
}

#[test]
fn missing_file_names_path_and_reason() {
    assert_error(
        &["simulate", "/nonexistent/p.toml"],
        &["/nonexistent/p.toml", "No such file"],
    );
}

#[test]
fn malformed_toml_gives_line_and_column() {
    let path = problem_file("syntax", "[wing]\nspan_m = 0.06\nchord_m = [\n");
    assert_error(
        &["simulate", &path],
        &[&path, "malformed TOML at line 3, column"],
    );
}

#[test]
fn unknown_keys_name_the_key_and_the_allowed_ones() {
    let path = problem_file("top", &format!("colour = \"red\"\n{}", benchmark_text()));
    assert_error(
        &["simulate", &path],
        &[
            "unknown key `colour`",
            "wing, hinge, thorax, drive, air, numerics, optimize, vehicle",
        ],
    );
    let text = benchmark_text().replacen("[hinge]\n", "[hinge]\nk_beta = 1\n", 1);
    let path = problem_file("section", &text);
    assert_error(
        &["simulate", &path],
        &["unknown key `hinge.k_beta`", "k_alpha_nm_per_rad"],
    );
}

#[test]
fn wrong_type_names_the_key() {
    let text = benchmark_text().replacen("span_m = 0.06", "span_m = \"wide\"", 1);
    let path = problem_file("type", &text);
    assert_error(
        &["simulate", &path],
        &["wing.span_m", "invalid type", "\"wide\""],
    );
}

#[test]
fn out_of_range_values_name_field_value_and_range() {
    for (set, needles) in [
        ("wing.span_m=0", ["wing.span_m = 0", "> 0"]),
        ("wing.chord_m=-0.02", ["wing.chord_m = -0.02", "> 0"]),
        ("wing.thickness_m=0", ["wing.thickness_m = 0", "> 0"]),
        (
            "wing.density_kg_m3=-50",
            ["wing.density_kg_m3 = -50", "> 0"],
        ),
        (
            "wing.youngs_modulus_pa=0",
            ["wing.youngs_modulus_pa = 0", "> 0"],
        ),
        (
            "wing.poisson_ratio=0.5",
            ["wing.poisson_ratio = 0.5", "(-1, 0.5)"],
        ),
        (
            "wing.poisson_ratio=-1.5",
            ["wing.poisson_ratio = -1.5", "(-1, 0.5)"],
        ),
        (
            "hinge.k_alpha_nm_per_rad=-1e-4",
            ["hinge.k_alpha_nm_per_rad = -0.0001", ">= 0"],
        ),
        (
            "thorax.k_phi_nm_per_rad=-0.03",
            ["thorax.k_phi_nm_per_rad = -0.03", ">= 0"],
        ),
        ("drive.frequency_hz=0", ["drive.frequency_hz = 0", "> 0"]),
        (
            "drive.amplitude_deg=0",
            ["drive.amplitude_deg = 0", "(0, 180]"],
        ),
        (
            "drive.amplitude_deg=190",
            ["drive.amplitude_deg = 190", "(0, 180]"],
        ),
        ("numerics.strips=2", ["numerics.strips = 2", "[4,"]),
        (
            "numerics.steps_per_cycle=10",
            ["numerics.steps_per_cycle = 10", "[20,"],
        ),
    ] {
        assert_error(&["simulate", "--set", set], &needles);
    }
}

#[test]
fn bad_overrides_are_one_line_errors() {
    assert_error(
        &["simulate", "--set", "wing.colour=red"],
        &[
            "unknown key `wing.colour`",
            "--set wing.colour=red",
            "span_m",
        ],
    );
    assert_error(
        &["simulate", "--set", "tail.span_m=1"],
        &["unknown key `tail`", "wing, hinge"],
    );
    assert_error(
        &["simulate", "--set", "wing.span_m"],
        &["--set wing.span_m", "section.key=value"],
    );
    assert_error(
        &["simulate", "--set", "wing.span_m=0.0.1"],
        &["--set wing.span_m=0.0.1", "TOML number"],
    );
    assert_error(
        &["simulate", "--set", "thorax.model=floppy"],
        &[
            "thorax.model",
            "unknown variant `floppy`",
            "`rigid` or `compliant`",
        ],
    );
}

#[test]
fn override_reaches_the_field_it_names() {
    // A valid override passes validation; an invalid value after it is
    // reported for its own field, so the override landed where it says.
    assert_error(
        &[
            "simulate",
            "--set",
            "wing.span_m=0.05",
            "--set",
            "wing.chord_m=0",
        ],
        &["wing.chord_m = 0"],
    );
    assert_error(
        &["simulate", "--set", "drive.amplitude_deg=-3"],
        &["drive.amplitude_deg = -3"],
    );
}

/// Where no solver finds a periodic state (k_φ 3e-3 at 80°, near the
/// primary φ_w resonance), the one-line error gives the requested solver's
/// failure, each fallback from rest (Anderson mixing's at the 4× steps per
/// cycle its own retries end at) and the verdict.
#[test]
fn failed_search_reports_every_solver_and_a_verdict() {
    let run = flapopt(&[
        "simulate",
        "--set",
        "thorax.k_phi_nm_per_rad=3e-3",
        "--set",
        "drive.amplitude_deg=80",
        "--set",
        "numerics.strips=10",
        "--set",
        "numerics.steps_per_cycle=100",
    ]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    for needle in [
        "error: simulation failed: no periodic state: half-period: ",
        "; anderson from rest: Newton-Raphson failed at cycle ",
        " of 400 (t = ",
        "; none from rest: ",
        "; verdict: ",
    ] {
        assert!(
            run.stderr.contains(needle),
            "`{needle}` not in {}",
            run.stderr
        );
    }
}

/// Unaffordable or meaningless inputs are refused with the reason.
#[test]
fn unaffordable_and_unresolvable_inputs_are_refused() {
    assert_error(
        &["simulate", "--set", "numerics.steps_per_cycle=10000000"],
        &[
            "numerics.steps_per_cycle = 10000000",
            "[20, 100000]",
            "128 MB",
        ],
    );
    // A reported case: 1e9 Hz exited 0 with a steady state creating energy.
    assert_error(
        &["simulate", "--set", "drive.frequency_hz=1e9"],
        &[
            "drive.frequency_hz = 1000000000",
            "must be <= 260.6487 Hz",
            "3.948e8 m/s, above Mach 0.3 (103 m/s)",
        ],
    );
}

/// Below the tip-speed limit the 1e9 Hz drive (amplitude 1e-7°) still
/// fails its energy balance: a run failure naming the check, unless
/// `numerics.allow_suspect` asks for the result flagged `suspect`.
#[test]
fn result_failing_a_check_is_an_error_or_suspect() {
    let sets = [
        "--set",
        "drive.frequency_hz=1e9",
        "--set",
        "drive.amplitude_deg=1e-7",
    ];
    let run = flapopt(&[&["simulate"][..], &sets].concat());
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(
        run.stderr.starts_with(
            "error: simulation failed: result rejected: energy_balance check failed: |P̄ - D̄| / D̄ = "
        ) && run.stderr.contains("exceeds 7.40e-3 (= 30·(2π/N)², N = 400 steps per cycle)"),
        "{}",
        run.stderr
    );
    let json = [
        &[
            "simulate",
            "--format",
            "json",
            "--set",
            "numerics.allow_suspect=true",
        ][..],
        &sets,
    ]
    .concat();
    let run = flapopt(&json);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).expect("json");
    assert_eq!(
        v["suspect"].as_array().map(Vec::len),
        Some(1),
        "{}",
        run.stdout
    );
    assert_eq!(v["suspect"][0]["check"], "energy_balance");
    assert!(v["suspect"][0]["value"].as_f64().is_some_and(|x| x > 1.0));
    assert_eq!(
        v["suspect"][0]["limit"].as_f64(),
        Some(flapopt::simulate::checks::balance_tolerance(400))
    );
}

#[test]
fn bad_output_directory_is_reported() {
    let file = problem_file("outfile", "not a directory");
    assert_error(
        &["simulate", "--out", &file],
        &["cannot create output directory", &file],
    );
}

#[test]
fn bad_format_is_rejected_by_the_parser() {
    let run = flapopt(&["simulate", "--format", "xml"]);
    assert!(!run.success);
    assert!(run.stderr.contains("xml"), "{}", run.stderr);
}

#[test]
fn shipped_problems_parse_and_validate() {
    for name in [
        "hawkmoth_benchmark.toml",
        "beetle_validation.toml",
        "nano_hummingbird.toml",
        "robobee.toml",
    ] {
        let path = problem_path(name);
        let p = flapopt::ProblemFile::load(Some(path.as_ref()), &[]);
        assert!(p.is_ok(), "{name}: {:?}", p.err());
    }
}

#[test]
fn embedded_default_is_the_benchmark_file() {
    assert_eq!(flapopt::problem::HAWKMOTH_BENCHMARK, benchmark_text());
    let embedded = flapopt::ProblemFile::load(None, &[]).expect("default");
    let path = problem_path("hawkmoth_benchmark.toml");
    let file = flapopt::ProblemFile::load(Some(path.as_ref()), &[]).expect("file");
    assert_eq!(embedded, file);
}

#[test]
fn help_lists_the_subcommand() {
    let run = flapopt(&["--help"]);
    assert!(run.success);
    assert!(run.stdout.contains("simulate"));
}

#[test]
fn bad_design_input_is_one_line() {
    let var = |v: &str, rest: &str| format!("optimize.variables.{v}.{rest}");
    for (args, needles) in [
        (
            vec!["--set".to_string(), var("amplitude_deg", "min=80")],
            vec!["optimize.variables.amplitude_deg.max = 80", "> min = 80"],
        ),
        (
            vec!["--set".to_string(), var("k_phi_nm_per_rad", "min=-1")],
            vec!["k_phi_nm_per_rad.min = -1", "> 0 for scale = \"log\""],
        ),
        (
            vec!["--set".to_string(), var("k_alpha_nm_per_rad", "start=1")],
            vec![
                "k_alpha_nm_per_rad.start = 1",
                "[min, max] = [0.0001, 0.003]",
            ],
        ),
        (
            vec!["--set".to_string(), var("k_beta", "min=1")],
            vec![
                "optimize.variables",
                "unknown variant `k_beta`",
                "k_alpha_nm_per_rad",
            ],
        ),
        (
            vec!["--set".to_string(), var("amplitude_deg", "scale=cubic")],
            vec![
                "amplitude_deg.scale",
                "unknown variant `cubic`",
                "`linear` or `log`",
            ],
        ),
        (
            vec!["--set".to_string(), "optimize.colour=1".to_string()],
            vec!["unknown key `optimize.colour`", "min_lift_n"],
        ),
        (
            vec!["--budget".to_string(), "0".to_string()],
            vec!["--budget = 0", ">= 1"],
        ),
        (
            vec!["--set".to_string(), "optimize.budget=0".to_string()],
            vec!["optimize.budget = 0"],
        ),
        // A number that does not parse: clap's error names the range too.
        (
            vec!["--budget".to_string(), "1.5".to_string()],
            vec!["'1.5' for '--budget <N>'", "must be an integer >= 1"],
        ),
        (
            vec!["--seed".to_string(), "-1".to_string()],
            vec!["'-1' for '--seed <N>'", "[0, 18446744073709551615]"],
        ),
        (
            vec!["--seeds".to_string(), "0".to_string()],
            vec!["--seeds = 0", "an integer in [1, 1000]"],
        ),
        (
            vec!["--seeds".to_string(), "1001".to_string()],
            vec!["--seeds = 1001", "an integer in [1, 1000]"],
        ),
        (
            vec!["--seeds".to_string(), "two".to_string()],
            vec!["'two' for '--seeds <N>'", "an integer in [1, 1000]"],
        ),
        (
            ["--seed", "18446744073709551615", "--seeds", "2"]
                .map(String::from)
                .to_vec(),
            vec!["--seeds = 2", "would pass 18446744073709551615"],
        ),
        (
            vec!["--threads".to_string(), "two".to_string()],
            vec![
                "'two' for '--threads <N>'",
                "must be an integer in [1, 1024]",
            ],
        ),
        (
            vec!["--min-lift".to_string(), "abc".to_string()],
            vec!["'abc' for '--min-lift <N>'", "a finite number > 0"],
        ),
        (
            vec!["--min-lift".to_string(), "-0.01".to_string()],
            vec!["--min-lift = -0.01", "> 0"],
        ),
        (
            vec!["--method".to_string(), "gradient".to_string()],
            vec![
                "invalid value 'gradient' for '--method <M>'",
                "nelder-mead, pso, surrogate, hybrid",
            ],
        ),
        (
            vec!["--set".to_string(), "optimize.method=gradient".to_string()],
            vec![
                "optimize.method",
                "unknown variant `gradient`",
                "`nelder-mead`, `pso`, `surrogate`, `hybrid`",
            ],
        ),
        (
            vec!["--set".to_string(), "vehicle.mass_kg=0.004".to_string()],
            vec!["optimize.min_lift_n", "[vehicle]", "not both"],
        ),
        (
            vec!["--min-lift".to_string(), "0".to_string()],
            vec!["--min-lift = 0", "> 0"],
        ),
        (
            vec!["--set".to_string(), "vehicle.mass_kg=-0.01".to_string()],
            vec!["vehicle.mass_kg = -0.01", "must be finite and > 0"],
        ),
        (
            vec![problem_path("beetle_validation.toml")],
            vec!["beetle_validation.toml", "no [optimize] section"],
        ),
    ] {
        let mut full = vec!["optimize"];
        full.extend(args.iter().map(String::as_str));
        let needles: Vec<&str> = needles.to_vec();
        assert_error(&full, &needles);
    }
}

#[test]
fn run_failure_exits_with_1() {
    // One cycle cannot reach the periodic state: the run fails, the input is fine.
    let run = flapopt(&["simulate", "--set", "numerics.max_cycles=1"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(
        run.stderr.starts_with("error: simulation failed"),
        "{}",
        run.stderr
    );
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
}

#[test]
fn help_documents_exit_codes() {
    let run = flapopt(&["--help"]);
    assert!(run.success);
    assert!(
        run.stdout.contains("Exit codes: 0 success, 2 bad input"),
        "{}",
        run.stdout
    );
}
