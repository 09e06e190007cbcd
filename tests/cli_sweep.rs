//! `flapopt sweep` and `flapopt merge` through the binary, with small
//! numerics and small grids. References: `flapopt simulate` at the same
//! point, and the unsharded run for the merged shards.

mod common;

use std::fs;
use std::path::Path;

use common::{flapopt, scratch, Run};

/// Small numerics for every run here.
const SMALL: [&str; 4] = [
    "--set",
    "numerics.strips=10",
    "--set",
    "numerics.steps_per_cycle=100",
];

fn run_ok(args: &[&str]) -> Run {
    let run = flapopt(args);
    assert!(run.success, "{args:?}: {}", run.stderr);
    run
}

fn sweep(extra: &[&str]) -> Run {
    let mut args = vec!["sweep"];
    args.extend(SMALL);
    args.extend(extra);
    run_ok(&args)
}

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).expect("sweep.csv");
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn simulate_json(sets: &[&str]) -> serde_json::Value {
    let mut args = vec!["simulate", "--format", "json"];
    args.extend(SMALL);
    for s in sets {
        args.extend(["--set", s]);
    }
    serde_json::from_str(&run_ok(&args).stdout).unwrap()
}

/// The quantity columns and where `simulate --format json` has them.
const QUANTITY_KEYS: [(&str, &str); 11] = [
    ("mean_lift_n", "/mean_lift_n"),
    ("mean_power_w", "/mean_power_w"),
    ("mean_positive_power_w", "/mean_positive_power_w"),
    ("lift_per_power_n_per_w", "/lift_per_power_n_per_w"),
    ("phi_w_amplitude_deg", "/amplitude_deg/phi_w"),
    ("alpha_amplitude_deg", "/amplitude_deg/alpha"),
    ("tip_twist_amplitude_deg", "/amplitude_deg/tip_twist"),
    ("tip_bending_amplitude_deg", "/amplitude_deg/tip_bending"),
    ("phase_lag_deg", "/phase_lag_deg"),
    ("cycles", "/cycles"),
    ("max_floquet_modulus", "/stability/max_floquet_modulus"),
];

fn assert_row_equals_simulate(header: &[String], row: &[String], sim: &serde_json::Value) {
    let stable = header.iter().position(|h| h == "stable").unwrap();
    let expected = if sim["stability"]["stable"].as_bool().unwrap() {
        "1"
    } else {
        "0"
    };
    assert_eq!(row[stable], expected);
    for (column, pointer) in QUANTITY_KEYS {
        let k = header.iter().position(|h| h == column).unwrap();
        let ours: f64 = row[k].parse().unwrap();
        let reference = sim.pointer(pointer).and_then(|v| v.as_f64()).unwrap();
        assert_eq!(
            ours.to_bits(),
            reference.to_bits(),
            "{column}: {ours} vs {reference}"
        );
    }
    assert_eq!(row.last().unwrap(), "", "error column");
}

/// The header and RGB pixels of a PNG.
fn decode(path: &Path) -> (png::OutputInfo, Vec<u8>) {
    let decoder = png::Decoder::new(fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info, buf)
}

fn png_size(path: &Path) -> (u32, u32) {
    let (info, _) = decode(path);
    (info.width, info.height)
}

/// Pixels of exactly the failed-cell grey.
fn grey_pixels(path: &Path) -> usize {
    let (_, pixels) = decode(path);
    pixels.chunks(3).filter(|p| p == &[206, 204, 200]).count()
}

const PLOTTED: [&str; 8] = [
    "mean_lift_n",
    "mean_power_w",
    "lift_per_power_n_per_w",
    "phi_w_amplitude_deg",
    "alpha_amplitude_deg",
    "tip_twist_amplitude_deg",
    "tip_bending_amplitude_deg",
    "max_floquet_modulus",
];

#[test]
fn one_axis_rows_equal_simulate_and_plots_decode() {
    let dir = scratch("sweep-1d");
    let out = dir.to_str().unwrap();
    sweep(&[
        "--x",
        "amplitude_deg=40..60:3",
        "--out",
        out,
        "--threads",
        "2",
    ]);
    let (header, rows) = csv_rows(&dir.join("sweep.csv"));
    assert_eq!(
        header.join(","),
        "index,amplitude_deg,mean_lift_n,mean_power_w,mean_positive_power_w,\
         lift_per_power_n_per_w,phi_w_amplitude_deg,alpha_amplitude_deg,\
         tip_twist_amplitude_deg,tip_bending_amplitude_deg,phase_lag_deg,cycles,steps_per_cycle,\
         max_floquet_modulus,stable,max_floquet_modulus_error,verdict_resolved,error"
    );
    assert_eq!(rows.len(), 3);
    let index: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    let x: Vec<&str> = rows.iter().map(|r| r[1].as_str()).collect();
    assert_eq!((index, x), (vec!["0", "1", "2"], vec!["40", "50", "60"]));
    assert_row_equals_simulate(
        &header,
        &rows[1],
        &simulate_json(&["drive.amplitude_deg=50"]),
    );
    for q in PLOTTED {
        assert_eq!(
            png_size(&dir.join(format!("plot_{q}.png"))),
            (900, 560),
            "{q}"
        );
    }
    let d: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(d["points"], 3);
    assert_eq!(d["axes"][0]["field"], "drive.amplitude_deg");
    assert_eq!(d["problem"]["numerics"]["strips"], 10);
    assert_eq!(d["min_lift_n"], 0.02);
    assert_eq!(d["version"], env!("CARGO_PKG_VERSION"));
}

/// A Newmark step whose Newton iteration diverges from the previous
/// shooting cycle's state is retried from the plain extrapolation: on this
/// small-numerics axis, point 4 (k_α = 6.47e-4) failed at cycle 2 with
/// "scaled correction 6.5e11 … in phi_w" between neighbours that converge.
#[test]
fn a_diverging_step_is_retried_from_the_plain_start() {
    let text = sweep(&["--x", "k_alpha_nm_per_rad=4e-4..1.5e-3:12:log"]).stdout;
    assert!(
        text.lines().next().unwrap().contains("12 points, 0 failed"),
        "{text}"
    );
}

/// The corner of the shipped `[optimize]` box where a dense grid
/// failed (k_φ 3e-3..4.4e-3 at 60–80°, near the primary φ_w resonance):
/// every point either has a periodic state, stable or not, or an error that
/// names every solver tried and the verdict on what plain marching from
/// rest does; no bare "no periodic state" is left.
#[test]
fn the_failing_corner_is_solved_or_explained() {
    let args = [
        "--x",
        "k_phi_nm_per_rad=3e-3..4.4e-3:4:log",
        "--y",
        "amplitude_deg=60..80:5",
        "--format",
        "json",
    ];
    let rows: serde_json::Value = serde_json::from_str(&sweep(&args).stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 20);
    let mut failed = 0;
    for r in rows {
        match r["error"].as_str() {
            // `stable` is 1 or 0 in the rows.
            None => assert!(matches!(r["stable"].as_u64(), Some(0 | 1)), "{r}"),
            Some(e) => {
                failed += 1;
                for needle in [
                    "half-period: ",
                    "anderson from rest: ",
                    "none from rest: ",
                    "verdict: ",
                ] {
                    assert!(e.contains(needle), "`{needle}` not in {e}");
                }
            }
        }
    }
    // Most of the corner has an orbit (the failures are at 75–80°).
    assert!(failed <= 6, "{failed} of 20 failed");
}

#[test]
fn stdout_table_and_json_without_out() {
    let args = [
        "--x",
        "k_alpha_nm_per_rad=4e-4..8e-4:2:log",
        "--set",
        "numerics.max_cycles=60",
    ];
    let text = sweep(&args).stdout;
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    assert!(lines[0].contains("2 points, 0 failed"), "{text}");
    assert!(
        lines[1].contains("k_alpha_nm_per_rad (N·m/rad)") && lines[1].contains("PL (N/W)"),
        "{text}"
    );
    let last: Vec<&str> = lines[3].split_whitespace().collect();
    assert_eq!(last[..2], ["1", "8e-4"], "{text}");
    let mut json_args = args.to_vec();
    json_args.extend(["--format", "json"]);
    let rows: serde_json::Value = serde_json::from_str(&sweep(&json_args).stdout).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 2);
    let sim = simulate_json(&["hinge.k_alpha_nm_per_rad=8e-4", "numerics.max_cycles=60"]);
    assert_eq!(rows[1]["k_alpha_nm_per_rad"], 8e-4);
    assert_eq!(rows[1]["mean_lift_n"], sim["mean_lift_n"]);
    assert_eq!(rows[1]["cycles"], sim["cycles"]);
    assert_eq!(rows[1]["error"], serde_json::Value::Null);
}

#[test]
fn failed_points_are_rows_with_errors_and_grey_on_maps() {
    // Two cycles (max_cycles = 2) cannot reach a periodic state; thirty can.
    let dir = scratch("sweep-failed");
    let out = dir.to_str().unwrap();
    sweep(&[
        "--x",
        "numerics.max_cycles=2..30:2",
        "--y",
        "amplitude_deg=50..60:2",
        "--out",
        out,
    ]);
    let (header, rows) = csv_rows(&dir.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    for failed in [&rows[0], &rows[2]] {
        assert!(
            failed[3..header.len() - 1].iter().all(String::is_empty),
            "{failed:?}"
        );
        assert!(
            failed
                .last()
                .unwrap()
                .contains("no periodic state within 2 cycles"),
            "{failed:?}"
        );
    }
    assert_row_equals_simulate(
        &header,
        &rows[3],
        &simulate_json(&["numerics.max_cycles=30", "drive.amplitude_deg=60"]),
    );
    for q in PLOTTED {
        let map = dir.join(format!("map_{q}.png"));
        assert_eq!(png_size(&map), (900, 680), "{q}");
        // Two of four cells (each ~ 300 × 270 pixels) are grey.
        let grey = grey_pixels(&map);
        assert!((40_000..200_000).contains(&grey), "{q}: {grey} grey pixels");
    }
    // A sweep without failures has no grey.
    let ok = scratch("sweep-ok-map");
    sweep(&[
        "--x",
        "numerics.max_cycles=29..30:2",
        "--y",
        "amplitude_deg=50..60:2",
        "--out",
        ok.to_str().unwrap(),
    ]);
    assert_eq!(grey_pixels(&ok.join("map_mean_lift_n.png")), 0);
}

#[test]
fn merged_shards_equal_the_unsharded_sweep() {
    let base = scratch("sweep-shards");
    let axes = [
        "--x",
        "k_alpha_nm_per_rad=3e-4..1e-3:3:log",
        "--y",
        "amplitude_deg=50..60:2",
    ];
    let whole = base.join("whole");
    let mut args = axes.to_vec();
    args.extend(["--out", whole.to_str().unwrap()]);
    sweep(&args);
    let mut shard_dirs = Vec::new();
    for i in 0..4 {
        let dir = base.join(format!("shard{i}"));
        let shard = format!("{i}/4");
        let mut args = axes.to_vec();
        args.extend([
            "--shard",
            &shard,
            "--threads",
            "1",
            "--out",
            dir.to_str().unwrap(),
        ]);
        sweep(&args);
        // A shard writes its own rows and no pictures.
        let (_, rows) = csv_rows(&dir.join("sweep.csv"));
        let expected: Vec<String> = (i * 6 / 4..(i + 1) * 6 / 4)
            .map(|k| k.to_string())
            .collect();
        assert_eq!(
            rows.iter().map(|r| r[0].clone()).collect::<Vec<_>>(),
            expected
        );
        assert!(!dir.join("map_mean_lift_n.png").exists());
        shard_dirs.push(dir);
    }
    let merged = base.join("merged");
    let mut args = vec!["merge"];
    // Any order.
    let dirs: Vec<&str> = shard_dirs
        .iter()
        .rev()
        .map(|d| d.to_str().unwrap())
        .collect();
    args.extend(&dirs);
    args.extend(["--out", merged.to_str().unwrap()]);
    let run = run_ok(&args);
    assert!(run.stdout.contains("merge: 4 shards"), "{}", run.stdout);
    assert_eq!(
        fs::read(merged.join("sweep.csv")).unwrap(),
        fs::read(whole.join("sweep.csv")).unwrap(),
    );
    // The descriptors agree on all but the thread count, which a merged
    // sweep (whose shards may have used different ones) leaves out.
    let json = |d: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&fs::read_to_string(d.join("sweep.json")).unwrap()).unwrap()
    };
    let mut expected = json(&whole);
    assert!(expected["threads"].is_u64(), "the whole sweep's threads");
    expected.as_object_mut().unwrap().remove("threads");
    assert_eq!(json(&merged), expected, "sweep.json");
    assert_eq!(csv_rows(&merged.join("sweep.csv")).1.len(), 6);
    for q in PLOTTED {
        assert_eq!(png_size(&merged.join(format!("map_{q}.png"))), (900, 680));
    }

    // Refusals: duplicates, a missing shard, another sweep, an unfinished shard.
    let s: Vec<&str> = shard_dirs.iter().map(|d| d.to_str().unwrap()).collect();
    let refused = base.join("refused");
    let r = refused.to_str().unwrap();
    let other = base.join("other");
    let mut args = axes.to_vec();
    args.extend([
        "--set",
        "wing.youngs_modulus_pa=2e9",
        "--shard",
        "3/4",
        "--out",
        other.to_str().unwrap(),
    ]);
    sweep(&args);
    let cut = base.join("cut");
    fs::create_dir_all(&cut).unwrap();
    fs::copy(shard_dirs[3].join("sweep.json"), cut.join("sweep.json")).unwrap();
    let text = fs::read_to_string(shard_dirs[3].join("sweep.csv")).unwrap();
    fs::write(
        cut.join("sweep.csv"),
        text.lines().take(2).collect::<Vec<_>>().join("\n"),
    )
    .unwrap();
    for (dirs, needle) in [
        (vec![s[0], s[1], s[2], s[2]], "are both shard 2/4"),
        (vec![s[0], s[1], s[3]], "shard 2/4 is missing"),
        (
            vec![s[0], s[1], s[2], other.to_str().unwrap()],
            "are not shards of one sweep: the problems differ at wing.youngs_modulus_pa (1000000000.0 vs 2000000000.0)",
        ),
        (vec![s[0], s[1], s[2], cut.to_str().unwrap()], "1 of 2 points missing (first: point 5)"),
        (vec![s[0], whole.to_str().unwrap()], "split into 4 and 1 shards"),
        (vec![s[0], base.to_str().unwrap()], "cannot read sweep.json"),
    ] {
        let mut args = vec!["merge"];
        args.extend(&dirs);
        args.extend(["--out", r]);
        let run = flapopt(&args);
        assert_eq!(run.code, Some(2), "{dirs:?}");
        assert!(run.stderr.starts_with("error: ") && run.stderr.contains(needle), "{}", run.stderr);
        assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
        assert!(!refused.exists(), "nothing written for {dirs:?}");
    }
}

#[test]
fn bad_input_is_one_line_and_writes_nothing() {
    let dir = scratch("sweep-bad");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--x", "amplitude_deg=30..60:1"],
            "--x amplitude_deg=30..60:1: N = 1: a range needs at least 2 points",
        ),
        (
            vec!["--x", "amplitude_deg=60..30:3"],
            "MIN = 60 must be below MAX = 30",
        ),
        (
            vec!["--x", "k_phi_nm_per_rad=0..1:3:log"],
            "a log range needs MIN > 0 (got 0)",
        ),
        (vec!["--x", "k_beta=1..2:3"], "unknown variable `k_beta`"),
        (vec!["--x", "wing.spam=1..2:2"], "unknown key `wing.spam`"),
        (
            vec!["--x", "wing.poisson_ratio=0.3..0.6:2"],
            "wing.poisson_ratio = 0.6",
        ),
        (vec!["--y", "amplitude_deg=30..60:3"], "--y needs --x"),
        (vec![], "sweep needs --x"),
        (
            vec!["--x", "amplitude_deg=30..60:3", "--shard", "4/4"],
            "--shard 4/4: shard index 4 out of range 0..3",
        ),
        (
            vec!["--x", "amplitude_deg=30..60:3", "--shard", "x"],
            "--shard x: expected I/N",
        ),
        (
            vec!["--x", "amplitude_deg=30..60:3", "--threads", "0"],
            "--threads 0",
        ),
        (
            vec![
                "--x",
                "amplitude_deg=30..60:3",
                "--y",
                "drive.amplitude_deg=1..2:2",
            ],
            "sweeps the same field as --x",
        ),
    ] {
        let mut all = vec!["sweep"];
        all.extend(&args);
        all.extend(["--out", out]);
        let run = flapopt(&all);
        assert_eq!(run.code, Some(2), "{args:?}: {}", run.stderr);
        assert!(
            run.stderr.starts_with("error: ") && run.stderr.contains(needle),
            "{args:?}: {}",
            run.stderr
        );
        assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
        assert!(!Path::new(out).exists(), "{args:?} wrote {out}");
    }
}
