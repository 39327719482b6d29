//! Where the robot stops settling on a straight line, and what it does instead
//! (docs/math.md §8).
//!
//! On a straight reference `(v_ref, ω_ref = 0)` with constant slip σ the closed loop has the
//! forward equilibrium `e*(v_ref, σ)` of [`crate::analysis::equilibrium`]. Its Jacobian's
//! eigenvalue with the largest real part decides the local picture; where that real part
//! crosses zero the equilibrium loses stability — for the paper's gains through a complex pair
//! (a Hopf point, the birth of the oscillation of simulation III).
//!
//! - [`critical`](mod@critical): the stability boundary along one parameter (σ at fixed
//!   `v_ref`, or `v_ref` at fixed σ) by scanning the largest real part and bisecting every
//!   sign change, with the crossing eigenvalues.
//! - [`behaviour`]: what the simulator does near the equilibrium — settles, approaches,
//!   oscillates on a limit cycle (period and extremes from a long run), departs or spins away.
//!   The linear analysis predicts; this confirms on the nonlinear six-state robot.
//! - [`map`]: the stability map over a `(v_ref, σ)` grid, the boundary curve, the paper's
//!   operating points I–V, and optionally the simulated behaviour past the boundary.
//!
//! Everything here is an f64 analysis and simulation, not a certificate.

pub mod behaviour;
pub mod critical;
pub mod map;

pub use behaviour::{simulate_near, Behaviour, BehaviourConfig, SimulatedBehaviour};
pub use critical::{
    confirm, critical, Confirmation, CriticalReport, CriticalSearch, Crossing, Parameter, SideCheck,
};
pub use map::{stability_map, Axis, MapConfig, MapPoint, OperatingPoint, StabilityMap};

use crate::analysis::equilibrium::EquilibriumError;
use crate::sim::SimError;

/// Errors of this module: bad input (named value and rule) or a failure below.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StabilityError {
    /// A value that breaks a documented rule.
    #[error(transparent)]
    Invalid(#[from] crate::model::InvalidValue),
    /// The equilibrium could not be computed.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// A confirming simulation failed (not a diverging robot: that is an outcome).
    #[error(transparent)]
    Simulation(#[from] SimError),
}
