//! Running a sweep: one simulation per grid point, in parallel on a local
//! rayon pool, each point handed to a callback as it completes (nothing but
//! its cycle means is kept). How a point's parameters are built from the
//! problem file is `problem::sweep`'s business.

use rayon::prelude::*;

use super::grid::{Grid, Shard};
use crate::params::Params;
use crate::simulate::{simulate, SimResult};

/// One reported quantity of a point: its CSV column, its symbol and name,
/// its unit, and whether it gets a picture.
#[derive(Debug)]
pub struct Quantity {
    pub column: &'static str,
    pub symbol: &'static str,
    pub name: &'static str,
    pub unit: &'static str,
    pub plotted: bool,
    /// The value of a simulation (public so studies can map derived quantities).
    pub get: fn(&SimResult) -> f64,
}

impl Quantity {
    /// `name (unit)`, for axis and colour-bar labels (no symbol: the
    /// plot font has no combining macron for L̄ and P̄).
    pub fn label(&self) -> String {
        match self.unit {
            "" => self.name.to_string(),
            u => format!("{} ({u})", self.name),
        }
    }
}

/// What every point reports, in CSV column order.
pub const QUANTITIES: [Quantity; 15] = [
    Quantity {
        column: "mean_lift_n",
        symbol: "L̄",
        name: "mean lift",
        unit: "N",
        plotted: true,
        get: |r| r.mean_lift_n,
    },
    Quantity {
        column: "mean_power_w",
        symbol: "P̄",
        name: "mean power",
        unit: "W",
        plotted: true,
        get: |r| r.mean_power_w,
    },
    Quantity {
        column: "mean_positive_power_w",
        symbol: "P̄₊",
        name: "mean positive power",
        unit: "W",
        plotted: false,
        get: |r| r.mean_positive_power_w,
    },
    Quantity {
        column: "lift_per_power_n_per_w",
        symbol: "PL",
        name: "lift per power",
        unit: "N/W",
        plotted: true,
        get: |r| r.lift_per_power_n_per_w,
    },
    Quantity {
        column: "phi_w_amplitude_deg",
        symbol: "φ_w",
        name: "wing flapping amplitude",
        unit: "°",
        plotted: true,
        get: |r| r.amplitude_deg.phi_w,
    },
    Quantity {
        column: "alpha_amplitude_deg",
        symbol: "α",
        name: "root pitch amplitude",
        unit: "°",
        plotted: true,
        get: |r| r.amplitude_deg.alpha,
    },
    Quantity {
        column: "tip_twist_amplitude_deg",
        symbol: "θ_tip",
        name: "tip twist amplitude",
        unit: "°",
        plotted: true,
        get: |r| r.amplitude_deg.tip_twist,
    },
    Quantity {
        column: "tip_bending_amplitude_deg",
        symbol: "ζ_tip",
        name: "tip bending amplitude",
        unit: "°",
        plotted: true,
        get: |r| r.amplitude_deg.tip_bending,
    },
    Quantity {
        column: "phase_lag_deg",
        symbol: "lag",
        name: "φ_w lag behind φ",
        unit: "°",
        plotted: false,
        get: |r| r.phase_lag_deg,
    },
    Quantity {
        column: "cycles",
        symbol: "cycles",
        name: "cycles to periodic state",
        unit: "",
        plotted: false,
        get: |r| r.cycles as f64,
    },
    Quantity {
        column: "steps_per_cycle",
        symbol: "steps",
        name: "steps per cycle marched (more than requested after a refinement)",
        unit: "",
        plotted: false,
        get: |r| r.stats.steps_per_cycle as f64,
    },
    Quantity {
        column: "max_floquet_modulus",
        symbol: "|μ|max",
        name: "largest Floquet multiplier (in-plane pair excluded)",
        unit: "",
        plotted: true,
        get: |r| r.stability.max_floquet_modulus,
    },
    Quantity {
        column: "stable",
        symbol: "stable",
        name: "stable orbit (1) or not (0)",
        unit: "",
        plotted: false,
        get: |r| f64::from(u8::from(r.stability.stable)),
    },
    Quantity {
        column: "max_floquet_modulus_error",
        symbol: "±|μ|",
        name: "error estimate of the largest Floquet multiplier (NaN where its margin is beyond the refinement band)",
        unit: "",
        plotted: false,
        get: |r| r.stability.modulus_error.unwrap_or(f64::NAN),
    },
    Quantity {
        column: "verdict_resolved",
        symbol: "resolved",
        name: "the verdict's margin exceeds its error (1) or not (0)",
        unit: "",
        plotted: false,
        get: |r| f64::from(u8::from(r.stability.resolved)),
    },
];

/// The result of one point: its index, its axis values, and either the
/// [`QUANTITIES`] (in order) or why the simulation failed.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    pub index: usize,
    pub coordinates: Vec<f64>,
    pub outcome: Result<Vec<f64>, String>,
}

/// The worker pool could not start.
#[derive(Debug, thiserror::Error)]
#[error("cannot start {threads} worker threads: {reason}")]
pub struct ThreadsError {
    pub threads: usize,
    pub reason: String,
}

/// Simulate one point from its parameters (or the reason it has none),
/// keeping only the [`QUANTITIES`].
pub fn point_result(
    index: usize,
    coordinates: Vec<f64>,
    params: Result<Params, String>,
) -> PointResult {
    let outcome = params
        .and_then(|p| simulate(&p).map_err(|e| e.to_string()))
        .and_then(|r| match r.suspect.first() {
            // A suspect result (numerics.allow_suspect) is a failed point.
            Some(v) => Err(format!("suspect result: {v}")),
            None => Ok(QUANTITIES.iter().map(|q| (q.get)(&r)).collect()),
        });
    PointResult {
        index,
        coordinates,
        outcome,
    }
}

/// Run the points of `shard` of `grid` on `threads` worker threads,
/// leaving out those `skip` says are done: `point` computes one,
/// `on_point` receives each as it completes (in completion order); the
/// first error of `on_point` stops the run and is returned.
///
/// Every point is its own task, taken by whichever thread is free (point
/// costs differ by up to 4× near the resonances, so longer tasks leave a
/// thread idle at the end), and every point starts from rest, so its
/// result does not depend on the order (warm starts from the predecessor
/// were measured not to pay: `examples/warm_start_saving.rs`).
pub fn run_points<E: Send>(
    grid: &Grid,
    shard: Shard,
    threads: usize,
    skip: &(dyn Fn(usize) -> bool + Sync),
    point: &(dyn Fn(usize) -> PointResult + Sync),
    on_point: &(dyn Fn(PointResult) -> Result<(), E> + Sync),
) -> Result<Result<(), E>, ThreadsError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ThreadsError {
            threads,
            reason: e.to_string(),
        })?;
    let block = shard.points(grid.points());
    Ok(pool.install(|| {
        block
            .into_par_iter()
            .with_max_len(1)
            .filter(|&index| !skip(index))
            .try_for_each(|index| on_point(point(index)))
    }))
}
