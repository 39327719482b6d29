//! Analyses built on certificates and simulations.
//!
//! - [`frontier`]: admissibility frontiers (bisection on `M_σ` for the largest box with a
//!   certificate).
//!
//! - [`map`]: admissibility maps, the frontier of every certificate kind in the
//!   `(M_v, M_σ)` plane, with monotonicity checked.
//! - [`equilibrium`]: equilibria on a straight reference with constant slip, their Jacobian,
//!   eigenvalues and stability (docs/math.md §8).
//! - [`stability`]: the stability boundary (Hopf points) along σ or `v_ref`, the stability map
//!   over a `(v_ref, σ)` grid, and what the simulator does past the boundary.
//! - [`falsify`]: adversarial simulations that try to break a certificate's bounds.
//! - [`paper`]: the paper's reproduction (simulations, Table 2, equilibria, certificates) as a
//!   serializable report.

pub mod equilibrium;
pub mod falsify;
pub mod frontier;
pub mod map;
pub mod paper;
pub mod stability;
pub mod tune;
