//! Certificates `V = z(e)ᵀ P z(e)` on the true (nonlinear) dynamics, no polytope
//! (`docs/math.md §9`).
//!
//! For a candidate `V`, rate `α > 0` and basin level `γ_b > 1`, the claim is
//! `ψ(θ, e) = ∇V(e)·(f(θ, e) + B w(θ)) + α (V(e) − 1) ≤ 0` on the shell
//! `S = {1 ≤ V ≤ γ_b} ∩ R` for every `θ ∈ Θ` (`w = −v σ` tied to θ), with a box `R` on whose
//! boundary `V > γ_b`. Then `{V ≤ γ_b} ∩ R` is forward invariant, and along any trajectory in
//! it `V − 1 ≤ (V(t0) − 1) e^{−α (t − t0)}` while `V ≥ 1`: `{V ≤ 1} ∩ R` is invariant and
//! attracts every trajectory from `{V ≤ γ_b} ∩ R`.
//!
//! * [`basis`] — the named bases, `V`, `∇V`, `∇²V`, the dynamics for every scalar type, the
//!   candidate type;
//! * [`bnb`] — the rigorous branch-and-bound verifier and the sound bounds of `{V ≤ 1} ∩ R`;
//! * [`continuation`] — the homotopy search: from a proven candidate (an E1 ellipsoid seed),
//!   step `M_σ` with fixed band samples and a trust region, every accepted step proven by
//!   [`verify_shell`], the verifier's counterexamples added as samples; then shrink the bound
//!   at fixed Θ. (A first design with a free-moving shell and an E0 seed found no candidate on
//!   the paper's boxes: each SDP fitted its samples and grew steep between them, and the E0
//!   ellipsoid is not valid on the true dynamics even at M_σ = 0.005.)
//! * [`export`](mod@export) — a proven candidate written as a `"method": "shell"` certificate.

pub mod basis;
pub mod bnb;
pub mod continuation;
pub mod export;

pub use basis::{Basis, ShellCandidate, ShellError};
pub use bnb::{
    find_region, lin_bound_region, sublevel_bounds, verify_shell, verify_shell_in_region,
    BnbOptions, Counterexample, ShellReport, SublevelBounds, Verdict,
};
pub use export::{export, ShellExport};
