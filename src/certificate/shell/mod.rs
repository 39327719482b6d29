//! The search for shell certificates `V = z(e)ᵀ P z(e)` on the true (nonlinear) dynamics
//! (`docs/math.md §9`). What a shell certificate claims, its bases and the rigorous verifier
//! live below this search ([`crate::certificate::basis`], [`crate::certificate::bnb`]); the
//! search proposes candidates and keeps only what the verifier proved.
//!
//! * [`continuation`] — the homotopy search: from a proven candidate (an E1 ellipsoid seed),
//!   step `M_σ` with fixed band samples and a trust region, every accepted step proven by
//!   the verifier, its counterexamples added as samples; then shrink the bound at fixed Θ.
//! * [`export`](mod@export) — a proven candidate written as a `"method": "shell"` certificate.

pub mod continuation;
pub mod export;

pub use export::{export, ShellExport};
