//! The problem side of a sweep: the problem as run, and each point's
//! parameters, built as if the point's axis values were given with `--set`
//! (so a swept field is validated exactly like an override).

use std::ops::Range;

use toml::Value;

use super::error::ProblemError;
use super::file::ProblemFile;
use super::overrides::Override;
use crate::design::Scale;
use crate::params::Params;
use crate::study::{point_result, run_points, Axis, Grid, PointResult, Shard, ThreadsError};

/// Why a sweep could not start.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// An axis names no problem field, or one of its values is refused.
    #[error("{arg} {axis}: {error}")]
    Axis {
        arg: &'static str,
        axis: String,
        error: Box<ProblemError>,
    },
    #[error("cannot write the problem as TOML: {0}")]
    Encode(String),
    #[error(transparent)]
    Threads(#[from] ThreadsError),
}

/// A sweep of one problem over a grid (or one shard of it).
#[derive(Debug)]
pub struct Sweep {
    /// The problem as run (file plus `--set`), without the swept values.
    pub problem: ProblemFile,
    pub origin: String,
    pub grid: Grid,
    pub shard: Shard,
    /// `problem` as TOML: each point is this text plus its axis values,
    /// loaded exactly like `--set`.
    text: String,
}

impl Sweep {
    /// Check every axis value against the problem (as `--set` would) before
    /// anything runs.
    pub fn new(
        problem: ProblemFile,
        origin: &str,
        grid: Grid,
        shard: Shard,
    ) -> Result<Sweep, SweepError> {
        let text = toml::to_string(&problem).map_err(|e| SweepError::Encode(e.to_string()))?;
        let sweep = Sweep {
            problem,
            origin: origin.to_string(),
            grid,
            shard,
            text,
        };
        for (axis, arg) in sweep.grid.axes.iter().zip(["--x", "--y"]) {
            for v in axis.values() {
                sweep
                    .load(&[axis_override(axis, v)])
                    .map_err(|error| SweepError::Axis {
                        arg,
                        axis: axis_text(axis),
                        error: Box::new(error),
                    })?;
            }
        }
        Ok(sweep)
    }

    fn load(&self, overrides: &[Override]) -> Result<ProblemFile, ProblemError> {
        ProblemFile::from_toml(&self.text, &self.origin, overrides)
    }

    /// The model parameters of point `index`.
    pub fn point_params(&self, index: usize) -> Result<Params, ProblemError> {
        let overrides: Vec<Override> = self
            .grid
            .axes
            .iter()
            .zip(self.grid.coordinates(index))
            .map(|(a, v)| axis_override(a, v))
            .collect();
        Ok(self.load(&overrides)?.params)
    }

    /// The lift requirement of the problem (`optimize.min_lift_n` or the
    /// `[vehicle]`'s weight share), for the iso-lines of the maps.
    pub fn min_lift_n(&self) -> Option<f64> {
        min_lift_n(&self.problem)
    }

    /// The point indices this sweep (shard) computes.
    pub fn indices(&self) -> Range<usize> {
        self.shard.points(self.grid.points())
    }

    /// Simulate point `index`.
    pub fn run_point(&self, index: usize) -> PointResult {
        let params = self.point_params(index).map_err(|e| e.to_string());
        point_result(index, self.grid.coordinates(index), params)
    }

    /// Run every point of the shard on `threads` worker threads, handing
    /// each result to `on_point` as it completes (see [`run_points`]).
    pub fn run<E: Send>(
        &self,
        threads: usize,
        on_point: &(dyn Fn(PointResult) -> Result<(), E> + Sync),
    ) -> Result<Result<(), E>, SweepError> {
        self.run_skipping(threads, &|_| false, on_point)
    }

    /// [`Sweep::run`] without the points `skip` says are done (`--resume`).
    pub fn run_skipping<E: Send>(
        &self,
        threads: usize,
        skip: &(dyn Fn(usize) -> bool + Sync),
        on_point: &(dyn Fn(PointResult) -> Result<(), E> + Sync),
    ) -> Result<Result<(), E>, SweepError> {
        Ok(run_points(
            &self.grid,
            self.shard,
            threads,
            skip,
            &|i| self.run_point(i),
            on_point,
        )?)
    }
}

/// The lift requirement of a problem, if it states one.
pub fn min_lift_n(problem: &ProblemFile) -> Option<f64> {
    problem
        .optimize
        .as_ref()
        .and_then(|o| o.min_lift_n)
        .or_else(|| problem.vehicle.as_ref().map(|v| v.min_lift_n()))
        .filter(|l| l.is_finite() && *l > 0.0)
}

/// The override that sets `axis` to `v` (an integer when `v` is whole, so
/// integer fields such as `numerics.strips` can be swept; real fields take
/// integers exactly).
fn axis_override(axis: &Axis, v: f64) -> Override {
    let value = if v.fract() == 0.0 && v.abs() < 2f64.powi(53) {
        Value::Integer(v as i64)
    } else {
        Value::Float(v)
    };
    Override {
        key: axis.field.split('.').map(str::to_string).collect(),
        text: format!("{}={v}", axis.field),
        value,
    }
}

/// The axis as the user wrote it, for messages.
fn axis_text(axis: &Axis) -> String {
    let scale = match axis.scale {
        Scale::Log => ":log",
        Scale::Linear => "",
    };
    format!("{}={}..{}:{}{scale}", axis.name, axis.min, axis.max, axis.n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::HAWKMOTH_BENCHMARK;

    fn sweep(x: &str, y: Option<&str>) -> Result<Sweep, SweepError> {
        let problem = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[]).unwrap();
        let x = Axis::parse("--x", x).unwrap();
        let y = y.map(|y| Axis::parse("--y", y).unwrap());
        Sweep::new(problem, "t", Grid::new(x, y).unwrap(), Shard::ALL)
    }

    #[test]
    fn points_set_their_fields() {
        let s = sweep(
            "k_alpha_nm_per_rad=1e-4..1e-3:2:log",
            Some("wing.youngs_modulus_pa=1e8..1e9:3"),
        )
        .unwrap();
        let p = s.point_params(5).unwrap();
        assert_eq!(p.hinge.k_alpha_nm_per_rad, 1e-3);
        assert_eq!(p.wing.youngs_modulus_pa, 1e9);
        let p = s.point_params(2).unwrap();
        assert_eq!(p.hinge.k_alpha_nm_per_rad, 1e-4);
        assert_eq!(p.wing.youngs_modulus_pa, 5.5e8);
        assert_eq!(s.min_lift_n(), Some(0.02));
        // Integer fields take whole values.
        let s = sweep("numerics.strips=10..20:3", None).unwrap();
        assert_eq!(s.point_params(1).unwrap().numerics.strips, 15);
    }

    #[test]
    fn bad_fields_and_values_are_refused_like_set() {
        for (x, needle) in [
            (
                "wing.spam=1..2:2",
                "--x wing.spam=1..2:2: t: unknown key `wing.spam`",
            ),
            ("wings.span_m=1..2:2", "unknown key `wings`"),
            (
                "wing.poisson_ratio=0.3..0.6:4",
                "wing.poisson_ratio = 0.5: must lie in",
            ),
            ("numerics.strips=10..20:4", "numerics.strips: invalid type"),
            ("thorax.model=1..2:2", "thorax.model"),
        ] {
            let e = sweep(x, None).unwrap_err().to_string();
            assert!(e.contains(needle), "{x}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }
}
