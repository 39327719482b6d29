//! Analyses built on certificates and simulations: admissibility frontiers.
//!
//! - [`equilibrium`]: equilibria on a straight reference with constant slip, their Jacobian,
//!   eigenvalues and stability (DESIGN.md §8).

pub mod equilibrium;
pub mod frontier;
