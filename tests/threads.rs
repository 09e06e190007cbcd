//! Reproducibility through the binary: the same inputs and seed give the
//! same files, byte for byte, on 1, 2 and 4 worker threads; only the
//! recorded thread count differs. Small numerics (12 strips, 200 steps per
//! cycle).

mod common;

use std::path::Path;

use common::{flapopt, scratch};

/// Run `args --threads N --out dir/tN` for N = 1, 2, 4; returns the dirs.
fn on_threads(name: &str, args: &[&str]) -> Vec<std::path::PathBuf> {
    let dir = scratch(name);
    [1, 2, 4]
        .iter()
        .map(|n| {
            let out = dir.join(format!("t{n}"));
            let (n, o) = (n.to_string(), out.display().to_string());
            let mut a = args.to_vec();
            a.extend([
                "--set",
                "numerics.strips=12",
                "--set",
                "numerics.steps_per_cycle=200",
                "--threads",
                &n,
                "--out",
                &o,
            ]);
            let run = flapopt(&a);
            assert!(run.success, "{a:?}: {}", run.stderr);
            out
        })
        .collect()
}

/// `dir/name` as JSON, with its `threads` checked and then removed.
fn json_without_threads(dir: &Path, name: &str, threads: usize) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(name)).expect(name);
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(v["threads"], threads, "{name} records the thread count");
    v.as_object_mut().expect("an object").remove("threads");
    v
}

fn bytes(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).expect(name)
}

#[test]
fn optimize_is_bit_identical_on_1_2_and_4_threads() {
    for method in ["pso", "surrogate"] {
        let dirs = on_threads(
            &format!("threads-optimize-{method}"),
            &[
                "optimize", "--method", method, "--seed", "5", "--budget", "12",
            ],
        );
        let first = json_without_threads(&dirs[0], "summary.json", 1);
        assert_eq!(first["seed"], 5);
        assert_eq!(first["version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(first["problem"]["numerics"]["strips"], 12);
        if method == "pso" {
            assert_eq!(first["evaluations"], 12, "the whole budget");
        }
        for (dir, n) in dirs.iter().zip([1, 2, 4]).skip(1) {
            assert_eq!(
                json_without_threads(dir, "summary.json", n),
                first,
                "{method}: summary.json on {n} threads"
            );
            for name in ["history.csv", "timeseries.csv"] {
                assert!(
                    bytes(dir, name) == bytes(&dirs[0], name),
                    "{method}: {name} on {n} threads"
                );
            }
        }
    }
}

#[test]
fn sweep_is_bit_identical_on_1_2_and_4_threads() {
    let dirs = on_threads(
        "threads-sweep",
        &[
            "sweep",
            "--x",
            "amplitude_deg=30..70:3",
            "--y",
            "k_alpha_nm_per_rad=2e-4..2e-3:2:log",
        ],
    );
    let first = json_without_threads(&dirs[0], "sweep.json", 1);
    assert_eq!(first["problem"]["numerics"]["steps_per_cycle"], 200);
    for (dir, n) in dirs.iter().zip([1, 2, 4]).skip(1) {
        assert_eq!(json_without_threads(dir, "sweep.json", n), first);
        assert!(
            bytes(dir, "sweep.csv") == bytes(&dirs[0], "sweep.csv"),
            "sweep.csv on {n} threads"
        );
    }
}

#[test]
fn front_records_seed_and_threads_and_bad_thread_counts_are_refused() {
    let mut args = common::SMALL_FRONT.to_vec();
    args.extend(["4", "--seed", "2"]);
    let dirs = on_threads("threads-front", &args);
    let first = json_without_threads(&dirs[0], "summary.json", 1);
    assert_eq!(first["seed"], 2);
    for (dir, n) in dirs.iter().zip([1, 2, 4]).skip(1) {
        assert_eq!(json_without_threads(dir, "summary.json", n), first);
        assert!(bytes(dir, "front.csv") == bytes(&dirs[0], "front.csv"));
    }
    for command in [
        vec!["optimize", "--budget", "2"],
        vec!["front", "--min-lift", "0.01..0.02:2"],
    ] {
        let mut a = command.clone();
        a.extend(["--threads", "0"]);
        let run = flapopt(&a);
        assert_eq!(run.code, Some(2), "{a:?}: {}", run.stderr);
        assert!(
            run.stderr
                .contains("--threads 0: must be an integer in [1, 1024]"),
            "{}",
            run.stderr
        );
    }
}
