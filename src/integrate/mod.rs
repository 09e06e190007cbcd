//! Time integration (docs/model.md §5) of any [`dynamics::Dynamics`]: Newmark stepping with Newton–Raphson on
//! exact Jacobians ([`newmark`]), one flapping cycle with its monodromy
//! matrix ([`cycle`]), the periodic steady state as a fixed point of the
//! cycle map by Newton shooting or Anderson mixing ([`periodic`],
//! [`anderson`]), and the orbit's Floquet multipliers ([`floquet`]).

pub mod anderson;
pub mod cycle;
pub mod dynamics;
pub mod floquet;
pub mod newmark;
pub mod periodic;
pub mod record;
pub mod state;
