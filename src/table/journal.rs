//! What `--resume` reads back from an output directory.
//!
//! - `run.json` (the stamp): the command, the crate version and a
//!   fingerprint of everything that decides the results (the problem as run
//!   and the result-relevant arguments), written before anything runs; a
//!   resume whose fingerprint differs is refused. At the end of a run it
//!   also says how many evaluations were reused and computed.
//! - `evaluations.jsonl` (the journal of `optimize` and `front`): one line
//!   per computed evaluation, appended and flushed as it finishes. Floats
//!   are stored as their bit patterns and the simulation result as TOML
//!   (which keeps NaN), so everything reads back bit for bit. A line cut
//!   short by a kill is dropped (that evaluation is computed again).

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::output::{to_json, write_text, OutputError, VERSION};
use crate::design::WingDesign;
use crate::optimize::{Evaluation, Failure, Record};
use crate::simulate::SimResult;

/// The stamp's file name.
pub const STAMP: &str = "run.json";
/// The journal's file name.
pub const JOURNAL: &str = "evaluations.jsonl";

/// `run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stamp {
    pub command: String,
    pub version: String,
    /// What decides the results (compared on `--resume`).
    pub fingerprint: Value,
    /// Whether the run ended (false while running and after an interruption).
    #[serde(default)]
    pub finished: bool,
    /// Of the last run in the directory: evaluations (sweep: points) taken
    /// from the directory, and computed.
    #[serde(default)]
    pub evaluations_reused: usize,
    #[serde(default)]
    pub evaluations_computed: usize,
}

/// Why `--resume` cannot continue (bad input: exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("--resume: {dir}: {why}")]
pub struct ResumeError {
    pub dir: String,
    pub why: String,
}

impl Stamp {
    /// Start a run of `command` in `dir`. With `resume`, the directory's
    /// stamp must have the same command, version and fingerprint (a
    /// directory without one has nothing to resume: the run starts afresh);
    /// returns whether earlier results are reused.
    pub fn begin(
        dir: &Path,
        command: &str,
        fingerprint: Value,
        resume: bool,
    ) -> Result<(Stamp, bool), ResumeError> {
        let stamp = Stamp {
            command: command.to_string(),
            version: VERSION.to_string(),
            fingerprint,
            finished: false,
            evaluations_reused: 0,
            evaluations_computed: 0,
        };
        let refuse = |why: String| ResumeError {
            dir: dir.display().to_string(),
            why,
        };
        let path = dir.join(STAMP);
        let resuming = resume && path.exists();
        if resuming {
            let old: Stamp = std::fs::read_to_string(&path)
                .map_err(|e| e.to_string())
                .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
                .map_err(|e| refuse(format!("cannot read {STAMP} ({e})")))?;
            let differs = if old.command != stamp.command {
                Some(format!("command ({} vs {command})", old.command))
            } else if old.version != stamp.version {
                Some(format!("flapopt version ({} vs {VERSION})", old.version))
            } else {
                first_difference(&old.fingerprint, &stamp.fingerprint, "")
            };
            if let Some(what) = differs {
                return Err(refuse(format!(
                    "holds a run with different inputs, at {what}; repeat its command exactly, or drop --resume to start afresh"
                )));
            }
        }
        stamp
            .write(dir)
            .map_err(|e| refuse(format!("cannot write {STAMP} ({e})")))?;
        Ok((stamp, resuming))
    }

    /// Rewrite `dir/run.json` (atomically).
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        write_text(&dir.join(STAMP), &to_json(self)?)
    }

    /// Record the end (or the interruption) of the run.
    pub fn finish(
        mut self,
        dir: &Path,
        finished: bool,
        reused: usize,
        computed: usize,
    ) -> Result<(), OutputError> {
        self.finished = finished;
        self.evaluations_reused = reused;
        self.evaluations_computed = computed;
        self.write(dir)
    }
}

/// One line of the journal.
#[derive(Debug, Serialize, Deserialize)]
struct Line {
    /// Which optimisation of the command (`front`: thorax and lift).
    run: String,
    /// Bits of x.
    x: Vec<u64>,
    /// Bits of the objective and constraints; absent for a failure.
    objective: Option<u64>,
    constraints: Vec<u64>,
    failure: Option<Failure>,
    /// The simulation result (without its final cycle) as TOML.
    result: Option<String>,
    /// A result was there but could not be encoded: not replayed (the
    /// point is simulated again on resume).
    #[serde(default)]
    lost: bool,
}

type Recorded = (Result<Evaluation, Failure>, Option<SimResult>);

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|v| v.to_bits()).collect()
}

fn floats(b: &[u64]) -> Vec<f64> {
    b.iter().map(|&b| f64::from_bits(b)).collect()
}

impl Line {
    fn new(run: &str, record: &Record, result: Option<&SimResult>) -> Line {
        let ok = record.outcome.as_ref().ok();
        let encoded = result.map(toml::to_string);
        Line {
            run: run.to_string(),
            x: bits(&record.x),
            objective: ok.map(|e| e.objective.to_bits()),
            constraints: ok.map(|e| bits(&e.constraints)).unwrap_or_default(),
            failure: record.outcome.as_ref().err().cloned(),
            result: encoded.clone().and_then(Result::ok),
            lost: encoded.is_some_and(|e| e.is_err()),
        }
    }

    /// The recorded evaluation, if the line is whole and consistent.
    fn decode(&self) -> Option<Recorded> {
        if self.lost {
            return None;
        }
        let outcome = match (&self.objective, &self.failure) {
            (Some(f), None) => Ok(Evaluation {
                objective: f64::from_bits(*f),
                constraints: floats(&self.constraints),
            }),
            (None, Some(e)) => Err(e.clone()),
            _ => return None,
        };
        let result = match &self.result {
            Some(text) => Some(toml::from_str::<SimResult>(text).ok()?),
            None => None,
        };
        Some((outcome, result))
    }
}

/// The journal of one `optimize` or `front` run (see the module docs).
/// Safe to append to from the optimizer's worker threads.
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
    /// What the directory held when the run started, by run and x bits.
    recorded: HashMap<(String, Vec<u64>), Recorded>,
    /// Lines appended by this run.
    appended: AtomicUsize,
}

impl Journal {
    /// Open `dir`'s journal: emptied for a fresh run; for a resumed one,
    /// its whole, readable lines are kept (and the file rewritten to
    /// them, so appends start on a line of their own).
    pub fn open(dir: &Path, resume: bool) -> Result<Journal, OutputError> {
        let path = dir.join(JOURNAL);
        let mut recorded = HashMap::new();
        let mut kept = String::new();
        if resume {
            for line in complete_lines(&read_if_present(&path)?) {
                let Ok(l) = serde_json::from_str::<Line>(line) else {
                    continue;
                };
                if let Some(rec) = l.decode() {
                    if recorded.insert((l.run, l.x), rec).is_none() {
                        kept.push_str(line);
                        kept.push('\n');
                    }
                }
            }
        }
        write_text(&path, &kept)?;
        let file = OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| OutputError::write(&path, e))?;
        Ok(Journal {
            path,
            file: Mutex::new(file),
            recorded,
            appended: AtomicUsize::new(0),
        })
    }

    /// Evaluations read back from the directory.
    pub fn recorded(&self) -> usize {
        self.recorded.len()
    }

    /// Evaluations this run computed (appended to the journal).
    pub fn appended(&self) -> usize {
        self.appended.load(Ordering::SeqCst)
    }

    /// The recorded evaluations of optimisation `run`, for
    /// `Runner::replay`; their simulation results are filed in `design`.
    pub fn replay(
        &self,
        run: &str,
        design: &WingDesign,
    ) -> Vec<(Vec<f64>, Result<Evaluation, Failure>)> {
        self.recorded
            .iter()
            .filter(|((r, _), _)| r == run)
            .map(|((_, x), (outcome, result))| {
                let x = floats(x);
                if let Some(r) = result {
                    design.remember(&x, r.clone());
                }
                (x, outcome.clone())
            })
            .collect()
    }

    /// Append one finished evaluation of optimisation `run` and flush it
    /// (one already recorded is not written again).
    pub fn append(
        &self,
        run: &str,
        record: &Record,
        result: Option<&SimResult>,
    ) -> Result<(), OutputError> {
        if self
            .recorded
            .contains_key(&(run.to_string(), bits(&record.x)))
        {
            return Ok(());
        }
        let mut text = serde_json::to_string(&Line::new(run, record, result))
            .map_err(|e| OutputError::write(&self.path, e))?;
        text.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(text.as_bytes())
            .and_then(|()| f.flush())
            .map_err(|e| OutputError::write(&self.path, e))?;
        self.appended.fetch_add(1, Ordering::SeqCst);
        Ok(())
    }
}

/// The text of `path`; empty when there is no such file.
pub fn read_if_present(path: &Path) -> Result<String, OutputError> {
    match std::fs::read_to_string(path) {
        Ok(t) => Ok(t),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(String::new()),
        Err(e) => Err(OutputError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        }),
    }
}

/// The lines of `text` that end in a newline (a kill may cut the last).
pub fn complete_lines(text: &str) -> impl Iterator<Item = &str> {
    let whole = text.rfind('\n').map_or("", |end| &text[..end]);
    whole.lines().filter(|l| !l.is_empty())
}

/// The first leaf path where two JSON values differ, with both values.
pub(crate) fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| {
                first_difference(
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                    &join(k),
                )
            })
        }
        _ if a == b => None,
        _ => Some(format!("{path} ({a} vs {b})")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{ProblemFile, HAWKMOTH_BENCHMARK};
    use crate::simulate::simulate;
    use serde_json::json;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("flapopt-journal-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A simulation result (with NaN and awkward floats) and an evaluation
    /// come back from the journal bit for bit; a cut last line is dropped.
    #[test]
    fn journal_reads_back_bit_for_bit() {
        let dir = scratch("bits");
        let problem = ProblemFile::from_toml(
            HAWKMOTH_BENCHMARK,
            "t",
            &crate::problem::parse_overrides(&[
                "numerics.strips=8".to_string(),
                "numerics.steps_per_cycle=100".to_string(),
            ])
            .unwrap(),
        )
        .unwrap();
        let design = problem.design(None).unwrap();
        let mut sim = simulate(&problem.params).unwrap();
        sim.final_cycle = Default::default();
        sim.stability.in_plane_share = f64::NAN;
        sim.phase_lag_deg = -0.0;
        let ok = Record {
            x: vec![0.1 + 0.2, 1.0 / 3.0, 5e-324],
            outcome: Ok(Evaluation {
                objective: 0.1 + 0.7,
                constraints: vec![-1e-300],
            }),
        };
        let failed = Record {
            x: vec![0.5, 0.5, 0.5],
            outcome: Err(Failure::Problem(
                "Newton-Raphson failed, \"badly\"".to_string(),
            )),
        };
        let j = Journal::open(&dir, false).unwrap();
        j.append("a", &ok, Some(&sim)).unwrap();
        j.append("a", &failed, None).unwrap();
        drop(j);
        // A kill in the middle of a third line.
        let mut f = OpenOptions::new().append(true).open(dir.join(JOURNAL)).unwrap();
        f.write_all(b"{\"run\":\"a\",\"x\":[1").unwrap();
        drop(f);
        let j = Journal::open(&dir, true).unwrap();
        assert_eq!(j.recorded(), 2);
        let mut back = j.replay("a", &design);
        back.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]));
        assert_eq!(bits(&back[0].0), bits(&ok.x));
        assert_eq!(back[0].1, ok.outcome);
        assert_eq!(back[1].1, failed.outcome);
        let r = design.result_at(&ok.x).expect("filed in the design");
        assert_eq!(format!("{r:?}"), format!("{sim:?}"));
        assert!(j.replay("b", &design).is_empty());
        // Recorded lines are not written twice; the cut line is gone.
        j.append("a", &ok, Some(&sim)).unwrap();
        let text = std::fs::read_to_string(dir.join(JOURNAL)).unwrap();
        assert_eq!(text.lines().count(), 2, "{text}");
        assert!(text.ends_with('\n'));
        // A fresh run empties it.
        drop(Journal::open(&dir, false).unwrap());
        assert_eq!(std::fs::read_to_string(dir.join(JOURNAL)).unwrap(), "");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A line whose result could not be encoded is not replayed.
    #[test]
    fn lost_results_are_not_replayed() {
        let rec = Record {
            x: vec![0.5],
            outcome: Err(Failure::Problem("failed".to_string())),
        };
        let mut line = Line::new("", &rec, None);
        assert!(!line.lost);
        assert!(line.decode().is_some());
        line.lost = true;
        assert!(line.decode().is_none());
    }

    #[test]
    fn stamps_refuse_other_inputs() {
        let dir = scratch("stamp");
        let fp = json!({"settings": {"budget": 8}});
        let (_, resuming) = Stamp::begin(&dir, "optimize", fp.clone(), true).unwrap();
        assert!(!resuming, "nothing to resume yet");
        let (_, resuming) = Stamp::begin(&dir, "optimize", fp.clone(), true).unwrap();
        assert!(resuming);
        let e = Stamp::begin(&dir, "optimize", json!({"settings": {"budget": 9}}), true)
            .expect_err("other budget");
        assert_eq!(
            e.to_string(),
            format!(
                "--resume: {}: holds a run with different inputs, at settings.budget (8 vs 9); \
                 repeat its command exactly, or drop --resume to start afresh",
                dir.display()
            )
        );
        let e = Stamp::begin(&dir, "sweep", fp.clone(), true).expect_err("other command");
        assert!(e.to_string().contains("command (optimize vs sweep)"), "{e}");
        // Without --resume the directory is taken over.
        let (_, resuming) = Stamp::begin(&dir, "sweep", fp, false).unwrap();
        assert!(!resuming);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn differences_name_the_leaf() {
        let a = json!({"wing": {"span_m": 0.06, "e": 1}, "x": [1]});
        let b = json!({"wing": {"span_m": 0.05, "e": 1}, "x": [1]});
        assert_eq!(
            first_difference(&a, &b, "").unwrap(),
            "wing.span_m (0.06 vs 0.05)"
        );
        assert_eq!(first_difference(&a, &a, ""), None);
        let c = json!({"wing": {"span_m": 0.06, "e": 1}});
        assert_eq!(first_difference(&a, &c, "").unwrap(), "x ([1] vs null)");
    }
}
