//! The PNG pictures: one simulated cycle, an optimizer's convergence, the
//! efficiency front and a sweep's maps, all in one house style.

pub mod convergence;
pub mod front;
pub mod map;
pub mod style;
pub mod timeseries;
