//! Design studies over many simulations: parameter sweeps on a grid, in
//! shards for job arrays. (Building each point's parameters from a problem
//! file is `problem::sweep`; its files and pictures are `table` and `plot`.)

pub mod grid;
pub mod sweep;

pub use grid::{Axis, Grid, GridError, Shard};
pub use sweep::{point_result, run_points, PointResult, Quantity, ThreadsError, QUANTITIES};
