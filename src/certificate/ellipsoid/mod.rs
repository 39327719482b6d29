//! Invariant attracting ellipsoids (docs/math.md §4): a far tighter ultimate bound than Lemma 1.
//!
//! Find `P ≻ 0`, `α > 0` with, at every vertex `A_j`,
//!
//! ```text
//! M_j = [[A_jᵀP + PA_j + αP,  PB],
//!        [BᵀP,           −α / w̄²]]  ⪯ 0,        B = (0, 1, 0)ᵀ.
//! ```
//!
//! For `ė = A(t)e + Bw` with `A(t) ∈ conv{A_j}` and `|w| ≤ w̄` this gives
//! `V̇ ≤ −α (V − w²/w̄²) ≤ −α (V − 1)` for `V = eᵀPe`: the ellipsoid `E = {V ≤ 1}` is
//! invariant and attracts, `V(t) − 1 ≤ (V(t0) − 1) e^{−α(t − t0)}`. Certified ultimate
//! bounds: `‖e‖ ≤ r` whenever `P ⪰ I/r²`, and `|e_i| ≤ sqrt((P⁻¹)_ii)`.
//!
//! The LMI is bilinear in `(P, α)`: for fixed `α` it is an SDP, and `α` is searched by golden
//! section on `log α` inside `(0, α_max)`, where `α_max = 2 min_j min_i −Re λ_i(A_j)` (above
//! it `A_j + (α/2) I` is not Hurwitz and no `P` exists). Objectives: the ball (maximize `s`
//! with `P ⪰ sI`) or one component (minimize `t` with `[[t, e_iᵀ], [e_i, P]] ⪰ 0`, i.e.
//! `t ≥ (P⁻¹)_ii`).
//!
//! Export backs off so that every inequality holds strictly: with `m > 0`,
//! `P' = cP`, `α' = (1 − m)α`, `c = (1 − m)/(1 + m)` gives
//! `M_j(P', α') = c (M_j(P, α) + diag(−mαP, −mα/w̄²)) ≺ 0` whenever `M_j(P, α) ⪯ 0`.
//!
//! On E1 the vertices depend on a box domain the ellipsoid must lie in: [`e1`] iterates
//! domain → ellipsoid → domain until they are consistent.
//!
//! Files: [`search`](mod@search) (the α search), [`e1`] (the E1 domain iteration), `export`.

use crate::model::{Gains, ParamBox};

use super::error::CertificateError;

pub mod e1;
mod export;
pub mod search;

use export::{export, Exported};

pub use e1::{E1Step, StepFailure};
pub use search::{
    alpha_max, back_off, bound_of, search, search_with, EllipsoidSearch, EllipsoidSolution,
    Objective, SearchOptions, BOUND_FLAT,
};

/// Settings of an ellipsoid certificate search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipsoidConfig {
    /// The embedding (E0 here; E1 adds the domain iteration).
    pub embedding: crate::embedding::Embedding,
    /// What to minimize.
    pub objective: Objective,
    /// Largest number of golden-section steps on `log α`.
    pub alpha_steps: usize,
    /// Whether to record solve times (off for byte-reproducible output).
    pub record_time: bool,
    /// E1 only: the factorization of `f`.
    pub factorization: crate::embedding::e1::Factorization,
}

impl Default for EllipsoidConfig {
    fn default() -> Self {
        EllipsoidConfig {
            embedding: crate::embedding::Embedding::E0,
            objective: Objective::Norm,
            alpha_steps: 24,
            record_time: true,
            factorization: crate::embedding::e1::Factorization::Bilinear,
        }
    }
}

/// Why no ellipsoid certificate was found (none of these is a proof that none exists).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NotFound {
    /// No `α` in `(0, α_max)` gave a feasible SDP (E0).
    NoAlpha {
        /// Values of `α` tried.
        tried: u32,
        /// Distinct Clarabel statuses seen.
        statuses: Vec<&'static str>,
    },
    /// The backed-off ellipsoid does not lie inside its box domain (E1).
    OutsideDomain {
        /// The largest basin level inside the box (must exceed 1).
        level: f64,
    },
    /// The E1 domain iteration found no self-consistent box: its trace, step by step.
    DomainIteration(Vec<e1::E1Step>),
}

impl NotFound {
    /// Whether the E1 iteration stopped because the heading extent the ellipsoid needs
    /// reached [`e1::D3_MAX`] (no self-consistent domain below `|e3| < π`).
    pub fn heading_extent_exceeded(&self) -> bool {
        match self {
            NotFound::DomainIteration(steps) => steps
                .iter()
                .any(|s| matches!(s.failure, Some(e1::StepFailure::HeadingExtent { .. }))),
            _ => false,
        }
    }
}

impl std::fmt::Display for NotFound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotFound::NoAlpha { tried, statuses } => write!(
                f,
                "no feasible SDP at {tried} values of alpha in (0, alpha_max) (statuses: {})",
                statuses.join(", ")
            ),
            NotFound::OutsideDomain { level } => write!(
                f,
                "the ellipsoid is not inside its domain (basin level {level:.6} ≤ 1)"
            ),
            NotFound::DomainIteration(steps) => f.write_str(&e1::trace_text(steps)),
        }
    }
}

/// Result of an ellipsoid certificate search. Outcomes, not errors.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EllipsoidOutcome {
    /// An exactly verified certificate.
    Certified(Box<crate::certificate::format::Certificate>),
    /// No certificate was found (not a proof that none exists).
    NotFound {
        /// Why.
        reason: NotFound,
    },
    /// The solver's answer could not be turned into a verified certificate.
    Inconclusive {
        /// What went wrong.
        reason: String,
    },
}

/// Searches an invariant-ellipsoid certificate for the E0 vertices of a box.
/// `Err` only for inputs the method cannot take (`M_v·M_σ = 0`: no perturbation).
pub fn certify_ellipsoid(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &EllipsoidConfig,
) -> Result<EllipsoidOutcome, CertificateError> {
    use crate::certificate::format::{Domain, SolverInfo};
    if pbox.delta() <= 0.0 {
        return Err(crate::model::InvalidValue::new(
            "m_sigma",
            pbox.m_sigma(),
            "m_v·m_sigma > 0 for the ellipsoid method (without slip the error converges to 0)",
        )
        .into());
    }
    if cfg.embedding == crate::embedding::Embedding::E1 {
        return certify_e1_ellipsoid(gains, pbox, cfg);
    }
    let verts = crate::embedding::VertexModel::E0
        .build(gains, pbox)?
        .vertices;
    let w_bar = crate::exact::w_bar_up(pbox.m_v(), pbox.m_sigma());
    let sol = match search(&verts, w_bar, cfg.objective, cfg.alpha_steps)? {
        EllipsoidSearch::Found(s) => s,
        EllipsoidSearch::NotFound { tried, statuses } => {
            return Ok(EllipsoidOutcome::NotFound {
                reason: NotFound::NoAlpha { tried, statuses },
            })
        }
    };
    let solver = SolverInfo {
        status: "solved".into(),
        iterations: sol.iterations,
        solves: sol.solves,
        solve_time_s: cfg.record_time.then_some(sol.solve_time_s),
    };
    Ok(export(
        gains,
        pbox,
        cfg,
        &verts,
        &sol,
        w_bar,
        &Exported {
            domain: Domain::Unbounded,
            model: None,
        },
        solver,
    ))
}

/// An E1 (nonlinear) invariant-ellipsoid certificate: the domain iteration, then export.
/// `NotFound` carries where the search failed, step by step.
fn certify_e1_ellipsoid(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &EllipsoidConfig,
) -> Result<EllipsoidOutcome, CertificateError> {
    use crate::certificate::format::{Domain, SolverInfo};
    use e1::{e1_ellipsoid, E1EllipsoidConfig};
    let e1cfg = E1EllipsoidConfig {
        objective: cfg.objective,
        alpha_steps: cfg.alpha_steps.min(16),
        factorization: cfg.factorization,
        ..E1EllipsoidConfig::default()
    };
    let res = e1_ellipsoid(gains, pbox, &e1cfg)?;
    let Some(best) = &res.best else {
        return Ok(EllipsoidOutcome::NotFound {
            reason: NotFound::DomainIteration(res.steps),
        });
    };
    let solver = SolverInfo {
        status: "solved".into(),
        iterations: res.iterations,
        solves: res.solves,
        solve_time_s: cfg.record_time.then_some(res.solve_time_s),
    };
    Ok(export(
        gains,
        pbox,
        cfg,
        &best.vertices,
        &best.solution,
        crate::exact::w_bar_up(pbox.m_v(), pbox.m_sigma()),
        &Exported {
            domain: Domain::Box(best.domain),
            model: Some(best.record.clone()),
        },
        solver,
    ))
}
