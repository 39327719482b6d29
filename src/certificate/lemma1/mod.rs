//! Lemma 1 (Khalil, Lemma 9.2) certificates with a common quadratic Lyapunov function
//! `V = eᵀPe` over the vertices of an embedding (docs/math.md §3).
//!
//! Search:
//! 1. *Largest ρ, in one solve* — ρ = (c3/c4)·sqrt(c1/c2) is scale-free in `P`; with `c2 = 1`
//!    and `c1 = m` it is `c3·√m/2`, and `c3^{2/3} m^{1/3}` is concave (a weighted geometric
//!    mean), so `max τ  s.t.  mI ⪯ P ⪯ I, A_jᵀP + PA_j ⪯ −c3 I, (c3, m, τ) ∈ K_pow(2/3)`
//!    attains the largest ρ of any `P` ([`optimal_rho`]; docs/math.md §3). When its `P`
//!    passes stage 4 that is the answer. Otherwise (no CQLF, solver trouble, or a `P` that
//!    fails the exact check) the search falls back on stages 2–3.
//! 2. *Existence* (fallback) — `P ⪰ I`, `A_jᵀP + PA_j ⪯ −I` for all vertices, minimizing the `t` of
//!    `P ⪯ tI`. This system is feasible exactly when a common quadratic Lyapunov function
//!    (CQLF) exists (scale any strict solution). Clarabel's certificate of primal
//!    infeasibility (its dual ray) is only a claim: the ray is exported as a
//!    `lemma1-infeasibility` certificate and checked exactly (the Farkas conditions are
//!    derived in [`crate::certificate::verify`]); only a ray that passes is reported as
//!    [`Lemma1Outcome::NoCertificate`]. A ray that fails, and Clarabel's reduced-accuracy
//!    infeasibility (`AlmostPrimalInfeasible`), are [`Lemma1Outcome::Inconclusive`].
//! 3. *Quality by κ search* (fallback) — for fixed `κ` the SDP
//!    `max c3  s.t. I ⪯ P ⪯ κI, A_jᵀP + PA_j ⪯ −c3 I` is solved, and `κ` is searched by golden
//!    section on `log κ` for the largest ρ ([`best_rho`]). One Clarabel problem is set up once
//!    and only its right-hand side `b` changes between `κ` values.
//! 4. *Export* — the constants are backed off (c1, c3 shrunk, c2 grown by a small relative
//!    margin, derived numbers rounded in their sound direction) and the certificate is
//!    checked by the exact verifier before it is returned; the margin grows until it passes.
//!
//! On E1 the vertices depend on the domain; [`Lemma1Domain::BestRadius`] searches the radius
//! maximizing `ρ(d)·d` ([`best_radius`]).
//!
//! Files: [`search`] (stages 1–3), `export` (the order of the stages, stage 4 and
//! the infeasibility proof),
//! `best_radius` (the E1 radius search).

use crate::embedding::e1::Factorization;
use crate::embedding::Embedding;
use crate::model::{Gains, ParamBox};

use super::error::CertificateError;
use super::format::Certificate;

mod best_radius;
mod export;
pub mod search;
#[cfg(test)]
mod tests;

pub use best_radius::{best_radius, BEST_RADIUS_STEPS};
pub use search::{best_rho, optimal_rho, OptimalRho, RhoSearch};

/// Relative flatness of ρ over the last four κ probes at which the fallback κ search stops.
pub const KAPPA_FLAT: f64 = 1e-5;

/// Lemma 1's domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lemma1Domain {
    /// The ball `‖e‖ < d` (E1: the model is built on the box `|e_i| ≤ d`, which contains it).
    Ball(f64),
    /// E1 only: the model's box `|e_i| ≤ d_i`; Lemma 1's ball is `‖e‖ < min d_i`.
    Box([f64; 3]),
    /// E1 only: search the radius `d` maximizing `ρ(d)·d` ([`best_radius`]).
    BestRadius,
}

/// Settings of a Lemma 1 search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lemma1Config {
    /// The embedding whose vertices are used.
    pub embedding: Embedding,
    /// Lemma 1's domain (default: the ball `‖e‖ < 1`).
    pub domain: Lemma1Domain,
    /// Lemma 1's `β ∈ (0, 1)`.
    pub beta: f64,
    /// Largest number of golden-section steps on `log κ` (each one SDP solve) of the fallback
    /// κ search, which runs only when the one-shot SDP of [`optimal_rho`] does not yield a
    /// certificate; it stops earlier once ρ is flat to [`KAPPA_FLAT`].
    pub kappa_steps: usize,
    /// Whether to record solve times (off for byte-reproducible output).
    pub record_time: bool,
    /// E1 only: the factorization of `f`.
    pub factorization: Factorization,
}

impl Default for Lemma1Config {
    fn default() -> Self {
        Lemma1Config {
            embedding: Embedding::E0,
            domain: Lemma1Domain::Ball(1.0),
            beta: 0.9,
            kappa_steps: 14,
            record_time: true,
            factorization: Factorization::Bilinear,
        }
    }
}

/// Evidence that no common quadratic Lyapunov function exists: Clarabel's certificate of
/// primal infeasibility for `P ⪰ I, A_jᵀP + PA_j ⪯ −I`.
///
/// The certificate is a set of PSD matrices `Z_0` (for `P ⪰ I`) and `Z_j` (vertex `j`) with
/// `Z_0 = Σ_j (A_j Z_j + Z_j A_jᵀ)` and `tr Z_0 + Σ_j tr Z_j > 0`; any such set proves
/// infeasibility (Farkas). The numbers here say how well the returned ray satisfies that.
#[derive(Debug, Clone, PartialEq)]
pub struct Infeasibility {
    /// Clarabel's status name (`primal_infeasible` or `almost_primal_infeasible`).
    pub status: &'static str,
    /// `tr Z_0 + Σ tr Z_j` of the ray normalized to `max_j ‖Z_j‖ = 1`.
    pub trace: f64,
    /// `‖Z_0 − Σ_j (A_j Z_j + Z_j A_jᵀ)‖_max` of the normalized ray.
    pub residual: f64,
    /// Smallest eigenvalue over all blocks of the normalized ray (≥ −tolerance).
    pub min_eigenvalue: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Solver seconds.
    pub solve_time_s: f64,
}

/// An exactly checked proof that no common quadratic Lyapunov function exists.
#[derive(Debug, Clone, PartialEq)]
pub struct NoCqlf {
    /// The solver's ray, summarized in f64.
    pub evidence: Infeasibility,
    /// The proof as a certificate (`"method": "lemma1-infeasibility"`) that has passed
    /// [`crate::certificate::verify::verify`].
    pub certificate: Certificate,
}

/// Result of a Lemma 1 search. Outcomes, not errors.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Lemma1Outcome {
    /// A certificate that has passed the exact check.
    Certified(Box<Certificate>),
    /// No common quadratic Lyapunov function exists for this box and embedding: the
    /// solver's Farkas ray passed the exact check.
    NoCertificate(Box<NoCqlf>),
    /// The solver failed, or its answer could not be turned into an exactly verified
    /// certificate. Neither existence nor non-existence is established.
    Inconclusive {
        /// What went wrong.
        reason: String,
    },
}

/// Runs the Lemma 1 search for a box (see the module docs for the stages); with
/// [`Lemma1Domain::BestRadius`] the E1 radius search of [`best_radius`] (at most
/// [`BEST_RADIUS_STEPS`] radii).
pub fn certify(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
) -> Result<Lemma1Outcome, CertificateError> {
    match cfg.domain {
        Lemma1Domain::BestRadius => Ok(best_radius(gains, pbox, cfg, BEST_RADIUS_STEPS)?.0),
        _ => export::certify_fixed(gains, pbox, cfg),
    }
}
