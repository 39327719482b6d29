//! # slipcert
//!
//! Computable robustness certificates for a differential-drive robot tracking a
//! trajectory under lateral wheel slip. (Crate-level mathematics: being written.)
#![warn(missing_docs)]

// The BLAS/LAPACK symbols Clarabel's PSD cone calls come from this crate; naming it
// keeps the linker from dropping them.
use faer_lapack as _;

pub mod analysis;
pub mod certificate;
pub mod cli;
pub mod embedding;
pub mod lmi;
pub mod model;
pub mod ode;
pub mod plot;
pub mod sim;
