//! The E1 domain iteration for invariant ellipsoids (docs/math.md §2, §4).
//!
//! An ellipsoid certificate on E1 needs its ellipsoid inside the box `D = {|e_i| ≤ d_i}` its
//! vertex model is built on, so that trajectories starting in it never leave `D` (where the
//! vertex inequalities hold). The iteration works on boxes only:
//!
//! 1. *start*: the E0 ellipsoid; its extents (times `domain_level`) are the first box;
//! 2. *grow*: solve the α search on the box's E1 vertices; if the ellipsoid's extents `c(d)`
//!    fit in `d` (with [`CONTAINMENT_MARGIN`]) the box is self-consistent, otherwise widen
//!    `d ← max(d, c(d)·(1 + slack))`. `d ↦ c(d)` is monotone, so from below this increases to
//!    the least self-consistent box, if any; it gives up when the heading extent would reach
//!    [`D3_MAX`] (`sin e3/e3` is only bounded away from 0 below π);
//! 3. *shrink*: the next box is the current ellipsoid's extents × (1 + slack) (smaller ranges,
//!    a smaller ellipsoid), kept while it is again self-consistent and smaller.
//!
//! Every step is recorded ([`E1Step`], with a typed [`StepFailure`]). The certified basin of
//! attraction is the largest level set `{eᵀPe ≤ γ_b}` inside `D`, formed at export.

use nalgebra::Matrix3;

use super::search::{
    bound_of, search, search_with, EllipsoidSearch, EllipsoidSolution, Objective, SearchOptions,
};
use crate::embedding::e0_vertices;
use crate::embedding::e1::{E1Built, E1Error, E1Intervals, E1Model, Factorization};
use crate::model::{Gains, InvalidValue, ParamBox};

use crate::certificate::error::CertificateError;

/// Relative room between the ellipsoid's extents and its box, so that the export back-off
/// (which grows `E` by at most `1e-5` relative) keeps `E` strictly inside `D`.
pub const CONTAINMENT_MARGIN: f64 = 1e-4;

/// Settings of the E1 ellipsoid search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct E1EllipsoidConfig {
    /// What to minimize.
    pub objective: Objective,
    /// The first box is the E0 ellipsoid's extents (`e1`, `e2` both the larger of the two)
    /// times this factor (> 1); the growth phase widens it as needed.
    pub domain_level: f64,
    /// Largest number of domain iterations.
    pub max_iterations: usize,
    /// Golden-section steps on `log α` per iteration.
    pub alpha_steps: usize,
    /// The factorization of `f`.
    pub factorization: Factorization,
}

impl Default for E1EllipsoidConfig {
    fn default() -> Self {
        E1EllipsoidConfig {
            objective: Objective::Norm,
            domain_level: 1.05,
            max_iterations: 8,
            alpha_steps: 16,
            factorization: Factorization::Bilinear,
        }
    }
}

/// One step of the domain iteration, for the report.
#[derive(Debug, Clone, PartialEq)]
pub struct E1Step {
    /// 0 for the starting E0 ellipsoid, then 1, 2, …
    pub iteration: usize,
    /// Half-widths of the bounding box of the domain of this step.
    pub domain_box: [f64; 3],
    /// Range of the commanded turn rate `Ω` over the domain.
    pub omega: [f64; 2],
    /// Number of vertices.
    pub vertices: usize,
    /// The bound reached (the objective's), or `None` when the SDP had no solution.
    pub bound: Option<f64>,
    /// Why this step failed, if it did.
    pub failure: Option<StepFailure>,
}

/// Why one step of the domain iteration failed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StepFailure {
    /// Not even the linearization E0 has an invariant ellipsoid (Clarabel statuses seen).
    NoE0Ellipsoid {
        /// Distinct solver statuses.
        statuses: Vec<&'static str>,
    },
    /// The parameter ranges over the step's box could not be formed.
    Intervals(E1Error),
    /// No `α` gave an ellipsoid for the model on the box.
    NoAlpha {
        /// Values of `α` tried.
        tried: u32,
        /// Distinct solver statuses.
        statuses: Vec<&'static str>,
    },
    /// The heading extent the ellipsoid needs grew to `d3 ≥` [`D3_MAX`]: no
    /// self-consistent box below π.
    HeadingExtent {
        /// The heading extent reached.
        d3: f64,
    },
    /// The growth phase ended without a self-consistent box.
    NoSelfConsistentBox {
        /// Growth steps made.
        steps: usize,
    },
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepFailure::NoE0Ellipsoid { statuses } => write!(
                f,
                "no invariant ellipsoid even for the linearization E0 ({})",
                statuses.join(", ")
            ),
            StepFailure::Intervals(e) => write!(
                f,
                "the parameter ranges over the domain could not be formed: {e}"
            ),
            StepFailure::NoAlpha { tried, statuses } => write!(
                f,
                "no α in (0, α_max) gave an ellipsoid inside the box ({tried} tried; {})",
                statuses.join(", ")
            ),
            StepFailure::HeadingExtent { d3 } => write!(
                f,
                "the heading extent the ellipsoid needs grew to {d3:.3} rad (≥ {D3_MAX}): no self-consistent box below π"
            ),
            StepFailure::NoSelfConsistentBox { steps } => {
                write!(f, "no self-consistent box within {steps} growth steps")
            }
        }
    }
}

impl E1Step {
    /// A step that failed before any SDP could be set up on its box.
    fn failed(iteration: usize, domain_box: [f64; 3], why: StepFailure) -> Self {
        E1Step {
            iteration,
            domain_box,
            omega: [f64::NAN; 2],
            vertices: 0,
            bound: None,
            failure: Some(why),
        }
    }
}

/// A self-consistent E1 ellipsoid: the solution, its domain and the intervals it used.
#[derive(Debug, Clone, PartialEq)]
pub struct E1Ellipsoid {
    /// `P`, `α` and the bound (not backed off).
    pub solution: EllipsoidSolution,
    /// The box `|e_i| ≤ d_i` the vertex inequalities hold on.
    pub domain: [f64; 3],
    /// The sound parameter intervals over the domain.
    pub intervals: E1Intervals,
    /// What the certificate records about the model (factorization and used intervals).
    pub record: E1Model,
    /// The vertices built from them.
    pub vertices: Vec<Matrix3<f64>>,
}

/// Result of the domain iteration: the best self-consistent ellipsoid (if any) and the trace.
#[derive(Debug, Clone, PartialEq)]
pub struct E1Search {
    /// The best ellipsoid found.
    pub best: Option<E1Ellipsoid>,
    /// Every step, in order.
    pub steps: Vec<E1Step>,
    /// SDP solves, iterations and solver time, summed.
    pub solves: u32,
    /// Interior-point iterations, summed.
    pub iterations: u32,
    /// Solver seconds, summed.
    pub solve_time_s: f64,
}

/// Runs the domain iteration of the module docs.
pub fn e1_ellipsoid(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &E1EllipsoidConfig,
) -> Result<E1Search, CertificateError> {
    if !(cfg.domain_level.is_finite() && cfg.domain_level > 1.0) {
        return Err(InvalidValue::new("domain_level", cfg.domain_level, "domain_level > 1").into());
    }
    let w_bar = crate::exact::w_bar_up(pbox.m_v(), pbox.m_sigma());
    let mut out = E1Search {
        best: None,
        steps: Vec::new(),
        solves: 0,
        iterations: 0,
        solve_time_s: 0.0,
    };
    // start: the E0 ellipsoid
    let e0 = e0_vertices(gains, pbox);
    let start = match search(&e0, w_bar, cfg.objective, cfg.alpha_steps)? {
        EllipsoidSearch::Found(s) => s,
        EllipsoidSearch::NotFound { statuses, .. } => {
            out.steps.push(E1Step {
                iteration: 0,
                domain_box: [0.0; 3],
                omega: [0.0; 2],
                vertices: e0.len(),
                bound: None,
                failure: Some(StepFailure::NoE0Ellipsoid { statuses }),
            });
            return Ok(out);
        }
    };
    out.account(&start);
    out.steps.push(E1Step {
        iteration: 0,
        domain_box: [f64::INFINITY; 3],
        omega: [-pbox.m_omega(), pbox.m_omega()],
        vertices: e0.len(),
        bound: Some(start.bound),
        failure: None,
    });
    let comps = |p: &Matrix3<f64>| [0, 1, 2].map(|i| bound_of(p, Objective::component(i)));
    let b0 = comps(&start.p);
    let r12 = b0[0].max(b0[1]);
    // 1. grow: d ← max(d, c(d)·(1 + slack)) with c(d) the extents of the best ellipsoid for
    // the model on the box d. The map d ↦ c(d) is monotone (a larger box has a larger vertex
    // hull), so from below the iteration increases to the least self-consistent box, if there
    // is one (c(d) ≤ d: the ellipsoid lies in the box its model holds on); it gives up when
    // the heading extent would reach π.
    let mut d = [r12, r12, b0[2]].map(|x| x * cfg.domain_level);
    let mut alpha = start.alpha;
    let mut k = 0;
    let mut best: Option<E1Ellipsoid> = None;
    for _ in 0..GROW_STEPS {
        k += 1;
        let Some(found) = box_step(
            gains,
            pbox,
            cfg,
            w_bar,
            d,
            Some((alpha / 2.0, alpha * 2.0)),
            k,
            &mut out,
        )?
        else {
            break;
        };
        alpha = found.solution.alpha;
        let c = comps(&found.solution.p);
        if inside(&c, &d) {
            best = Some(found);
            break;
        }
        for i in 0..3 {
            d[i] = d[i].max(c[i] * (1.0 + GROW_SLACK));
        }
        if d[2] >= D3_MAX {
            out.steps.push(E1Step::failed(
                k,
                d,
                StepFailure::HeadingExtent { d3: d[2] },
            ));
            break;
        }
    }
    let Some(mut best) = best else {
        if out.steps.last().is_some_and(|s| s.failure.is_none()) {
            out.steps.push(E1Step::failed(
                k,
                d,
                StepFailure::NoSelfConsistentBox { steps: GROW_STEPS },
            ));
        }
        return Ok(out);
    };
    // 2. shrink: the next box is the current ellipsoid's extents × (1 + slack); a smaller box
    // has smaller parameter ranges, so its ellipsoid is smaller (kept only if it is again
    // inside its box and smaller)
    for _ in 0..cfg.max_iterations {
        k += 1;
        let d = comps(&best.solution.p).map(|x| x * (1.0 + SHRINK_SLACK));
        let a = best.solution.alpha;
        match box_step(
            gains,
            pbox,
            cfg,
            w_bar,
            d,
            Some((a / 2.0, a * 2.0)),
            k,
            &mut out,
        )? {
            Some(found)
                if inside(&comps(&found.solution.p), &d)
                    && found.solution.bound < best.solution.bound =>
            {
                let enough = found.solution.bound > best.solution.bound * 0.99;
                best = found;
                if enough {
                    break;
                }
            }
            _ => break,
        }
    }
    out.best = Some(best);
    Ok(out)
}

/// Whether extents `c` lie in the box `d` with room for the export back-off.
fn inside(c: &[f64; 3], d: &[f64; 3]) -> bool {
    (0..3).all(|i| c[i] <= d[i] * (1.0 - CONTAINMENT_MARGIN))
}

/// Largest number of growth steps.
const GROW_STEPS: usize = 12;

/// Heading extents at or beyond this are not attempted (`sin e3/e3` is sound up to π).
pub const D3_MAX: f64 = 3.1;

/// Growth of a box beyond the extents of the ellipsoid that did not fit in it.
const GROW_SLACK: f64 = 0.1;

/// Slack of the shrinking boxes over the current ellipsoid's extents.
const SHRINK_SLACK: f64 = 0.02;

/// One E1 ellipsoid SDP for the model on the box `d` (the containment is checked by the caller).
#[allow(clippy::too_many_arguments)]
fn box_step(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &E1EllipsoidConfig,
    w_bar: f64,
    d: [f64; 3],
    alpha_range: Option<(f64, f64)>,
    k: usize,
    out: &mut E1Search,
) -> Result<Option<E1Ellipsoid>, CertificateError> {
    let (verts, iv, record) = match E1Built::new(gains, pbox, d, cfg.factorization) {
        Ok(E1Built {
            vertices,
            intervals,
            record,
        }) => (vertices, intervals, record),
        Err(e) => {
            out.steps
                .push(E1Step::failed(k, d, StepFailure::Intervals(e)));
            return Ok(None);
        }
    };
    let opts = SearchOptions { alpha_range };
    match search_with(&verts, w_bar, cfg.objective, cfg.alpha_steps, &opts)? {
        EllipsoidSearch::Found(s) => {
            out.account(&s);
            out.steps.push(E1Step {
                iteration: k,
                domain_box: d,
                omega: iv.omega,
                vertices: verts.len(),
                bound: Some(s.bound),
                failure: None,
            });
            Ok(Some(E1Ellipsoid {
                solution: s,
                domain: d,
                intervals: iv,
                record,
                vertices: verts,
            }))
        }
        EllipsoidSearch::NotFound { tried, statuses } => {
            out.solves += tried;
            out.steps.push(E1Step {
                iteration: k,
                domain_box: d,
                omega: iv.omega,
                vertices: verts.len(),
                bound: None,
                failure: Some(StepFailure::NoAlpha { tried, statuses }),
            });
            Ok(None)
        }
    }
}

impl E1Search {
    fn account(&mut self, s: &EllipsoidSolution) {
        self.solves += s.solves;
        self.iterations += s.iterations;
        self.solve_time_s += s.solve_time_s;
    }
}

/// The step-by-step account of a failed (or successful) domain iteration.
pub fn trace_text(steps: &[E1Step]) -> String {
    let mut s = String::from("E1 domain iteration:");
    for st in steps {
        let dom = if st.iteration == 0 {
            "E0 (linearization)".to_string()
        } else {
            format!(
                "box |e| ≤ [{:.3e}, {:.3e}, {:.3e}], Ω ∈ ±{:.3}, {} vertices",
                st.domain_box[0], st.domain_box[1], st.domain_box[2], st.omega[1], st.vertices
            )
        };
        let res = match (&st.bound, &st.failure) {
            (_, Some(f)) => format!("FAILED: {f}"),
            (Some(b), None) => format!("ellipsoid bound {b:.4e}"),
            (None, None) => "—".into(),
        };
        s.push_str(&format!("\n  step {}: {dom}: {res}", st.iteration));
    }
    s
}
