//! Interruption and resume through the binary: a run killed part-way with
//! a real SIGKILL, then the same command with `--resume`, must reuse every
//! evaluation that reached the disk, compute only the rest, and end with
//! the files of an uninterrupted run, byte for byte. Small numerics (12
//! strips, 200 steps per cycle: ~0.3 s per simulation).

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{flapopt, scratch};

const SMALL: [&str; 4] = [
    "--set",
    "numerics.strips=12",
    "--set",
    "numerics.steps_per_cycle=200",
];

fn with_out(args: &[&str], out: &Path) -> Vec<String> {
    let mut v: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    v.extend(SMALL.iter().map(|s| s.to_string()));
    v.extend(["--threads".into(), "2".into(), "--out".into()]);
    v.push(out.display().to_string());
    v
}

fn run_ok(args: &[String]) -> common::Run {
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = flapopt(&refs);
    assert!(run.success, "{args:?}: {}", run.stderr);
    run
}

/// The lines of `path` that end in a newline.
fn whole_lines(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let end = text.rfind('\n').map_or(0, |i| i + 1);
    text[..end].lines().map(String::from).collect()
}

/// Start `args`, wait until `file` has `lines` whole lines, SIGKILL it.
fn kill_after(args: &[String], file: &Path, lines: usize) {
    let mut child = started_until(args, file, lines, Stdio::null());
    child.kill().expect("SIGKILL");
    let status = child.wait().expect("child reaped");
    assert!(!status.success(), "killed, not finished: {status}");
}

/// Start `args` and wait until `file` has `lines` whole lines.
fn started_until(args: &[String], file: &Path, lines: usize, stderr: Stdio) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_flapopt"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .expect("the flapopt binary starts");
    let started = Instant::now();
    while whole_lines(file).len() < lines {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "{} never reached {lines} lines",
            file.display()
        );
        if let Some(status) = child.try_wait().expect("child status") {
            panic!("the run ended ({status}) before it could be killed");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

fn stamp(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).expect("run.json"))
        .expect("run.json is JSON")
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for name in names {
        let read = |d: &Path| std::fs::read(d.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            read(a) == read(b),
            "{name} differs from the uninterrupted run's"
        );
    }
}

/// Kill part-way, resume, compare with an uninterrupted run; returns the
/// lines of `journal` before the resume and after it.
fn kill_and_resume(
    name: &str,
    args: &[&str],
    journal: &str,
    header_lines: usize,
) -> (PathBuf, PathBuf, Vec<String>, Vec<String>) {
    let dir = scratch(name);
    let (whole, cut) = (dir.join("whole"), dir.join("cut"));
    run_ok(&with_out(args, &whole));
    let cut_args = with_out(args, &cut);
    kill_after(&cut_args, &cut.join(journal), header_lines + 3);
    let before = whole_lines(&cut.join(journal));
    let mut resume = cut_args.clone();
    resume.push("--resume".into());
    let run = run_ok(&resume);
    assert!(run.stderr.contains("resumed:"), "{}", run.stderr);
    let after = whole_lines(&cut.join(journal));
    (whole, cut, before, after)
}

#[test]
fn killed_optimize_resumes_to_the_same_result() {
    // PSO: the first swarm (15 particles) is one parallel batch, killed
    // in the middle.
    let args = [
        "optimize", "--method", "pso", "--seed", "3", "--budget", "16",
    ];
    let (whole, cut, before, after) =
        kill_and_resume("resume-optimize", &args, "evaluations.jsonl", 0);
    let total = whole_lines(&whole.join("evaluations.jsonl"));
    assert!(
        before.len() < total.len(),
        "killed part-way: {} of {}",
        before.len(),
        total.len()
    );
    let s = stamp(&cut);
    assert_eq!(s["finished"], true);
    assert_eq!(
        s["evaluations_reused"],
        before.len(),
        "every recorded evaluation reused"
    );
    assert_eq!(
        s["evaluations_computed"],
        total.len() - before.len(),
        "none computed twice"
    );
    // Nothing lost, nothing twice: the journal holds the uninterrupted
    // run's evaluations, each once.
    let set = |l: &[String]| l.iter().cloned().collect::<BTreeSet<_>>();
    assert_eq!(after.len(), total.len());
    assert_eq!(set(&after), set(&total));
    assert!(set(&before).is_subset(&set(&after)));
    same_files(
        &whole,
        &cut,
        &["summary.json", "history.csv", "timeseries.csv"],
    );
}

#[test]
fn killed_sweep_resumes_to_the_same_table() {
    let args = ["sweep", "--x", "amplitude_deg=30..70:10"];
    let (whole, cut, before, after) = kill_and_resume("resume-sweep", &args, "sweep.csv", 1);
    let points = before.len() - 1;
    assert!(points < 10, "killed part-way: {points} of 10 points");
    let s = stamp(&cut);
    assert_eq!(s["evaluations_reused"], points);
    assert_eq!(s["evaluations_computed"], 10 - points);
    assert_eq!(after.len(), 11, "header and every point once");
    same_files(&whole, &cut, &["sweep.csv", "sweep.json"]);
}

#[test]
fn killed_front_resumes_to_the_same_front() {
    // 2 lifts × 2 thoraxes × 6 simulations.
    let mut args = common::SMALL_FRONT.to_vec();
    args.push("6");
    let (whole, cut, before, after) =
        kill_and_resume("resume-front", &args, "evaluations.jsonl", 0);
    let total = whole_lines(&whole.join("evaluations.jsonl"));
    assert!(before.len() < total.len(), "killed part-way");
    let s = stamp(&cut);
    assert_eq!(s["evaluations_reused"], before.len());
    assert_eq!(s["evaluations_computed"], total.len() - before.len());
    assert_eq!(after.len(), total.len());
    same_files(&whole, &cut, &["summary.json", "front.csv"]);
}

#[test]
fn resume_with_other_inputs_is_refused() {
    let dir = scratch("resume-refused");
    let out = dir.join("run");
    let args = ["sweep", "--x", "amplitude_deg=30..40:2"];
    run_ok(&with_out(&args, &out));
    let before = std::fs::read(out.join("sweep.csv")).expect("sweep.csv");
    for (other, needle) in [
        (vec!["sweep", "--x", "amplitude_deg=30..50:2"], "at axes"),
        (
            vec![
                "sweep",
                "--x",
                "amplitude_deg=30..40:2",
                "--set",
                "wing.span_m=0.05",
            ],
            "at problem.wing.span_m (0.06 vs 0.05)",
        ),
        (
            vec!["optimize", "--budget", "2"],
            "command (sweep vs optimize)",
        ),
    ] {
        let mut a = with_out(&other, &out);
        a.push("--resume".into());
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let run = flapopt(&refs);
        assert_eq!(run.code, Some(2), "{other:?}: {}", run.stderr);
        assert_eq!(run.stderr.trim().lines().count(), 1, "{}", run.stderr);
        assert!(
            run.stderr.starts_with("error: --resume: "),
            "{}",
            run.stderr
        );
        assert!(run.stderr.contains(needle), "{other:?}: {}", run.stderr);
    }
    assert_eq!(
        std::fs::read(out.join("sweep.csv")).expect("sweep.csv"),
        before,
        "a refused resume leaves the directory alone"
    );
    // --resume needs --out.
    let run = flapopt(&["sweep", "--x", "amplitude_deg=30..40:2", "--resume"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
}

/// Ctrl-C (SIGINT): the run stops after the evaluations in flight (before
/// its first swarm is done), exits with 130, writes the summary of what it
/// has and prints the command that continues it; that command ends with
/// the uninterrupted run's files.
#[test]
fn ctrl_c_stops_cleanly_and_says_how_to_resume() {
    let dir = scratch("resume-ctrl-c");
    let (whole, cut) = (dir.join("whole"), dir.join("cut"));
    let args = [
        "optimize", "--method", "pso", "--seed", "4", "--budget", "16",
    ];
    run_ok(&with_out(&args, &whole));
    let journal = cut.join("evaluations.jsonl");
    let child = started_until(&with_out(&args, &cut), &journal, 2, Stdio::piped());
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let out = child.wait_with_output().expect("child reaped");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    let kept = whole_lines(&journal).len();
    assert!(
        kept < 15,
        "stopped inside the first swarm: {kept} evaluations"
    );
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error: interrupted: "))
        .unwrap_or_else(|| panic!("no interruption message: {stderr}"));
    assert!(
        line.contains(&format!("{kept} evaluations kept in")),
        "{line}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).expect("summary"))
            .expect("JSON");
    assert_eq!(summary["stop_reason"], "interrupted");
    assert_eq!(stamp(&cut)["finished"], false);
    let (_, command) = line
        .split_once("continue with: ")
        .expect("a resume command");
    let words: Vec<&str> = command.split(' ').collect();
    assert_eq!(words.last(), Some(&"--resume"), "{command}");
    let run = flapopt(&words[1..]);
    assert!(run.success, "{command}: {}", run.stderr);
    assert_eq!(stamp(&cut)["evaluations_reused"], kept);
    same_files(
        &whole,
        &cut,
        &["summary.json", "history.csv", "timeseries.csv"],
    );
}

#[test]
fn killed_optimize_with_seeds_resumes_to_the_same_result() {
    // Three seeds × 8 simulations, killed during the second seed's run:
    // the first seed's evaluations and the second's recorded ones are
    // reused, and the report (the best seed's, with every seed's row) is
    // the uninterrupted run's.
    let args = [
        "optimize", "--method", "pso", "--seed", "3", "--budget", "8", "--seeds", "3",
    ];
    let (whole, cut, before, after) =
        kill_and_resume("resume-optimize-seeds", &args, "evaluations.jsonl", 9);
    let total = whole_lines(&whole.join("evaluations.jsonl"));
    assert_eq!(total.len(), 24);
    assert!(
        before.len() > 8 && before.len() < 24,
        "killed in seed 4: {}",
        before.len()
    );
    let s = stamp(&cut);
    assert_eq!(s["evaluations_reused"], before.len());
    assert_eq!(s["evaluations_computed"], 24 - before.len());
    let set = |l: &[String]| l.iter().cloned().collect::<BTreeSet<_>>();
    assert_eq!(set(&after), set(&total));
    same_files(
        &whole,
        &cut,
        &["summary.json", "history.csv", "timeseries.csv"],
    );
}
