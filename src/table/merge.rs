//! `sweep.json`, the descriptor beside every `sweep.csv`, and `flapopt
//! merge`: joining the shards of one sweep back into the whole.
//!
//! Shards belong together when their descriptors agree on everything but
//! the shard index: crate version, the problem as run (compared by
//! content, not by file name), the axes and the point count. Every shard
//! index of `0..N` must be given once, and each shard's `sweep.csv` must
//! hold exactly its own points, once each.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::output::{to_json, write_text, OutputError, VERSION};
use super::journal::first_difference;
use crate::problem::sweep::Sweep;
use super::sweep::{row_index, sweep_header, SweepTable};
use crate::study::{Axis, Shard};

/// The descriptor file's name.
pub const DESCRIPTOR: &str = "sweep.json";
/// The table's file name.
pub const TABLE: &str = "sweep.csv";

/// What a sweep directory holds: which sweep, and which shard of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepDescriptor {
    pub version: String,
    /// Where the problem came from (informative; not compared by merge).
    pub origin: String,
    /// The problem as run (file plus `--set`), without the swept values.
    pub problem: Value,
    pub axes: Vec<Axis>,
    /// Points of the whole sweep.
    pub points: usize,
    /// The lift requirement drawn as an iso-line on the maps.
    pub min_lift_n: Option<f64>,
    /// Absent for a whole sweep (and a merged one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Worker threads of the run (absent for a merged sweep; the results
    /// do not depend on them, and merge does not compare them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
}

/// Why shards cannot be merged (one line).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct MergeError(pub String);

impl SweepDescriptor {
    /// The descriptor of `sweep`; `shard` when run with `--shard`.
    pub fn new(
        sweep: &Sweep,
        shard: Option<Shard>,
        threads: Option<usize>,
    ) -> Result<Self, OutputError> {
        let problem = serde_json::to_value(&sweep.problem).map_err(|e| OutputError::Encode {
            what: "the problem".to_string(),
            reason: e.to_string(),
        })?;
        Ok(SweepDescriptor {
            version: VERSION.to_string(),
            origin: sweep.origin.clone(),
            problem,
            axes: sweep.grid.axes.clone(),
            points: sweep.grid.points(),
            min_lift_n: sweep.min_lift_n(),
            shard,
            threads,
        })
    }

    /// What `--resume` compares: all but where the problem came from and
    /// the thread count.
    pub fn fingerprint(&self) -> Value {
        let mut v = serde_json::to_value(self).unwrap_or(Value::Null);
        if let Value::Object(o) = &mut v {
            o.remove("origin");
            o.remove("threads");
        }
        v
    }

    pub fn shard(&self) -> Shard {
        self.shard.unwrap_or(Shard::ALL)
    }

    /// Write `dir/sweep.json`.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, OutputError> {
        let path = dir.join(DESCRIPTOR);
        write_text(&path, &to_json(self)?)?;
        Ok(path)
    }

    /// Read `dir/sweep.json`.
    pub fn read(dir: &Path) -> Result<Self, MergeError> {
        let path = dir.join(DESCRIPTOR);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            MergeError(format!(
                "{}: cannot read {DESCRIPTOR} ({e}): not a sweep output directory",
                dir.display()
            ))
        })?;
        let d: SweepDescriptor = serde_json::from_str(&text).map_err(|e| {
            MergeError(format!(
                "{}: malformed sweep descriptor: {e}",
                path.display()
            ))
        })?;
        let malformed = |why: &str| {
            MergeError(format!(
                "{}: malformed sweep descriptor: {why}",
                path.display()
            ))
        };
        let grid = d.axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.n));
        if !(1..=2).contains(&d.axes.len()) || d.axes.iter().any(|a| a.n < 2) {
            return Err(malformed("needs one or two axes of at least 2 points"));
        }
        if grid != Some(d.points) {
            return Err(malformed("points is not the product of the axes' N"));
        }
        let shard = d.shard();
        if shard.count == 0 || shard.index >= shard.count {
            return Err(MergeError(format!(
                "{}: shard {}/{} out of range",
                path.display(),
                shard.index,
                shard.count
            )));
        }
        Ok(d)
    }

    /// What differs between two sweeps, if anything but the shard index.
    fn difference(&self, other: &SweepDescriptor) -> Option<String> {
        if self.version != other.version {
            return Some(format!(
                "written by flapopt {} and {}",
                self.version, other.version
            ));
        }
        if let Some(at) = first_difference(&self.problem, &other.problem, "") {
            return Some(format!("the problems differ at {at}"));
        }
        if self.axes != other.axes {
            let axis = |d: &SweepDescriptor| {
                d.axes
                    .iter()
                    .map(|a| format!("{}={}..{}:{}", a.name, a.min, a.max, a.n))
                    .collect::<Vec<_>>()
                    .join(" × ")
            };
            return Some(format!(
                "the axes differ ({} vs {})",
                axis(self),
                axis(other)
            ));
        }
        if self.points != other.points || self.min_lift_n != other.min_lift_n {
            return Some("the grids differ".to_string());
        }
        if self.shard().count != other.shard().count {
            return Some(format!(
                "split into {} and {} shards",
                self.shard().count,
                other.shard().count
            ));
        }
        None
    }
}

/// A whole sweep joined from its shards.
#[derive(Debug)]
pub struct Merged {
    pub descriptor: SweepDescriptor,
    pub table: SweepTable,
}

/// Join the shard directories `dirs` (in any order) into one sweep,
/// checking that they are the shards of one sweep, each given once, each
/// complete.
pub fn merge_shards(dirs: &[PathBuf]) -> Result<Merged, MergeError> {
    let descriptors = dirs
        .iter()
        .map(|d| SweepDescriptor::read(d))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(first) = descriptors.first() else {
        return Err(MergeError(
            "merge needs at least one shard directory".to_string(),
        ));
    };
    let count = first.shard().count;
    let mut owner: Vec<Option<&PathBuf>> = vec![None; count];
    for (dir, d) in dirs.iter().zip(&descriptors) {
        if let Some(why) = first.difference(d) {
            return Err(MergeError(format!(
                "{} and {} are not shards of one sweep: {why}",
                dirs[0].display(),
                dir.display()
            )));
        }
        let i = d.shard().index;
        if let Some(other) = owner[i].replace(dir) {
            return Err(MergeError(format!(
                "{} and {} are both shard {i}/{count}",
                other.display(),
                dir.display()
            )));
        }
    }
    if let Some(i) = owner.iter().position(Option::is_none) {
        return Err(MergeError(format!(
            "shard {i}/{count} is missing ({} of {count} shards given)",
            dirs.len()
        )));
    }
    let header = sweep_header(&first.axes);
    let mut rows = Vec::with_capacity(first.points);
    for (dir, d) in dirs.iter().zip(&descriptors) {
        let path = dir.join(TABLE);
        let table = SweepTable::read(&path).map_err(|e| MergeError(e.to_string()))?;
        if table.header != header {
            return Err(MergeError(format!(
                "{}: columns differ from the sweep's ({})",
                path.display(),
                header.join(",")
            )));
        }
        let own = d.shard().points(d.points);
        let mut seen = vec![false; own.len()];
        for r in &table.rows {
            let i = row_index(r);
            if !own.contains(&i) {
                return Err(MergeError(format!(
                    "{}: point {i} is not in shard {}/{count} (points {}..{})",
                    path.display(),
                    d.shard().index,
                    own.start,
                    own.end
                )));
            }
            if std::mem::replace(&mut seen[i - own.start], true) {
                return Err(MergeError(format!(
                    "{}: point {i} appears twice",
                    path.display()
                )));
            }
        }
        if let Some(k) = seen.iter().position(|s| !s) {
            return Err(MergeError(format!(
                "{}: {} of {} points missing (first: point {}); did the shard finish?",
                path.display(),
                seen.iter().filter(|s| !**s).count(),
                own.len(),
                own.start + k
            )));
        }
        rows.extend(table.rows);
    }
    let mut descriptor = first.clone();
    descriptor.shard = None;
    descriptor.threads = None;
    Ok(Merged {
        descriptor,
        table: SweepTable::new(header, rows),
    })
}
