//! `flapopt init`: the written problem files load and run as written (with
//! small numerics, 10 strips and 100 steps per cycle, and a small budget),
//! an existing file is kept unless `--force`, and a bad path is one error
//! line.

mod common;

use common::{benchmark_text, flapopt, problem_path, run_ok, scratch, SMALL};

fn with_small<'a>(args: &[&'a str]) -> Vec<&'a str> {
    args.iter().copied().chain(SMALL).collect()
}

#[test]
fn benchmark_is_written_and_simulates() {
    let dir = scratch("init-benchmark");
    let file = dir.join("mine.toml");
    let file = file.to_str().unwrap();
    let run = run_ok(&["init", file]);
    assert!(
        run.stdout.contains("the hawkmoth benchmark"),
        "{}",
        run.stdout
    );
    assert_eq!(std::fs::read_to_string(file).unwrap(), benchmark_text());
    let sim = run_ok(&with_small(&["simulate", file]));
    assert!(sim.stdout.contains("converged after"), "{}", sim.stdout);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The vehicle skeleton simulates, and `optimize` sizes it for the weight
/// share of one wing, m g / wings with the file's own mass and wing count.
#[test]
fn vehicle_skeleton_simulates_and_optimizes() {
    let dir = scratch("init-vehicle");
    let file = dir.join("vehicle.toml");
    let file = file.to_str().unwrap();
    run_ok(&["init", file, "--vehicle"]);
    let text = std::fs::read_to_string(file).unwrap();
    assert_eq!(
        text,
        std::fs::read_to_string(problem_path("vehicle_template.toml")).unwrap()
    );
    assert!(text.contains("(assumed)"));
    let sim = run_ok(&with_small(&["simulate", file]));
    assert!(sim.stdout.contains("converged after"), "{}", sim.stdout);

    let run = run_ok(&with_small(&[
        "optimize", file, "--budget", "4", "--format", "json",
    ]));
    let report: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let table: toml::Table = text.parse().unwrap();
    let mass = table["vehicle"]["mass_kg"].as_float().unwrap();
    let wings = table["vehicle"]["wings"].as_integer().unwrap() as f64;
    let limit = report["constraints"][0]["limit"].as_f64().unwrap();
    assert_eq!(report["constraints"][0]["kind"], "min_lift_n");
    assert!((limit - mass * 9.81 / wings).abs() < 1e-15, "{limit}");
    assert_eq!(report["evaluations"], 4);
    assert_eq!(report["vehicle"]["mass_kg"], mass);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_existing_file_is_kept_without_force() {
    let dir = scratch("init-force");
    let file = dir.join("p.toml");
    let file = file.to_str().unwrap();
    run_ok(&["init", file, "--vehicle"]);
    let run = flapopt(&["init", file]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(
        run.stderr.contains(file) && run.stderr.contains("--force"),
        "{}",
        run.stderr
    );
    let kept = std::fs::read_to_string(file).unwrap();
    assert!(kept.contains("[vehicle]"), "the file was changed");
    run_ok(&["init", file, "--force"]);
    assert_eq!(std::fs::read_to_string(file).unwrap(), benchmark_text());
    // Only the file itself is left: the atomic write's temporary is gone.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_path_is_one_error_line() {
    let dir = scratch("init-bad");
    let missing = dir.join("no/such/dir/p.toml");
    let missing = missing.to_str().unwrap();
    let run = flapopt(&["init", missing]);
    assert!(!run.success);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(
        run.stderr.starts_with("error: cannot write") && run.stderr.contains(missing),
        "{}",
        run.stderr
    );
    // A directory is no file name, with or without --force.
    let d = dir.to_str().unwrap();
    for args in [vec!["init", d], vec!["init", d, "--force"]] {
        let run = flapopt(&args);
        assert_eq!(run.code, Some(2), "{args:?}: {}", run.stderr);
        assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    }
    let run = flapopt(&["init"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
}
