//! Invariant attracting ellipsoids (DESIGN.md §4): a far tighter ultimate bound than Lemma 1.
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

use nalgebra::{DMatrix, Matrix3};

use crate::lmi::{LmiError, LmiProblem, MatExpr, ScalarVar, SdpSolver, SymVar};

/// The α search stops when its two interior probes are within this relative distance of
/// the best bound found.
pub const BOUND_FLAT: f64 = 1e-3;

/// What the ellipsoid is made small in (JSON: `"norm"`, `"e1"`, `"e2"`, `"e3"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The radius of the smallest ball containing `E` (`1/sqrt(λ_min(P))`).
    Norm,
    /// The extent `sqrt((P⁻¹)_11)` of `E` along `e1`.
    E1,
    /// The extent along `e2`.
    E2,
    /// The extent along `e3`.
    E3,
}

impl Objective {
    /// The extent along `e_i` (`i` = 0, 1, 2).
    ///
    /// # Panics
    /// For `i > 2`.
    pub fn component(i: usize) -> Self {
        [Objective::E1, Objective::E2, Objective::E3][i]
    }

    /// The component index of a component objective (`None` for the norm).
    pub fn index(&self) -> Option<usize> {
        match self {
            Objective::Norm => None,
            Objective::E1 => Some(0),
            Objective::E2 => Some(1),
            Objective::E3 => Some(2),
        }
    }

    /// `norm`, `e1`, `e2` or `e3`.
    pub fn name(&self) -> &'static str {
        match self {
            Objective::Norm => "norm",
            Objective::E1 => "e1",
            Objective::E2 => "e2",
            Objective::E3 => "e3",
        }
    }

    /// Parses `norm`, `e1`, `e2`, `e3`.
    pub fn parse(s: &str) -> Option<Self> {
        [Objective::Norm, Objective::E1, Objective::E2, Objective::E3]
            .into_iter()
            .find(|o| o.name() == s)
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An (un-backed-off) solution of the ellipsoid search.
#[derive(Debug, Clone, PartialEq)]
pub struct EllipsoidSolution {
    /// `P` of `E = {eᵀPe ≤ 1}`.
    pub p: Matrix3<f64>,
    /// Decay rate `α` of `V − 1`.
    pub alpha: f64,
    /// Objective value: the certified bound it minimizes (radius or component extent), in f64.
    pub bound: f64,
    /// Number of SDP solves.
    pub solves: u32,
    /// Interior-point iterations, summed.
    pub iterations: u32,
    /// Solver time in seconds, summed.
    pub solve_time_s: f64,
}

/// Result of the search over `α`. Outcomes, not errors.
#[derive(Debug, Clone, PartialEq)]
pub enum EllipsoidSearch {
    /// The best ellipsoid found.
    Found(EllipsoidSolution),
    /// No `α` in the searched range gave a feasible SDP. This is *not* a proof that no
    /// invariant ellipsoid exists (α is sampled), and it is never reported as one.
    NotFound {
        /// Number of α values tried.
        tried: u32,
        /// Clarabel statuses seen (distinct).
        statuses: Vec<&'static str>,
    },
}

/// The fixed-α SDP, set up once; only the data change between α values.
struct AlphaSdp {
    solver: Option<SdpSolver>,
    vertices: Vec<DMatrix<f64>>,
    w_bar: f64,
    objective: Objective,
}

/// Options of [`search_with`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SearchOptions {
    /// Search `α` in `[lo, hi]` (clipped to `(0, α_max)`) instead of `[α_max·10⁻³, α_max)`.
    pub alpha_range: Option<(f64, f64)>,
}

fn alpha_problem(
    vertices: &[DMatrix<f64>],
    w_bar: f64,
    alpha: f64,
    objective: Objective,
) -> (LmiProblem, SymVar, ScalarVar) {
    let mut p = LmiProblem::new();
    let pv = p.symmetric(3);
    let s = p.scalar();
    let pe = MatExpr::sym(&pv);

    let b = DMatrix::from_column_slice(3, 1, &[0.0, 1.0, 0.0]);
    let corner = MatExpr::identity(1, -alpha / (w_bar * w_bar));
    for a in vertices {
        // [[AᵀP + PA + αP, PB], [BᵀP, −α/w̄²]] ⪯ 0
        let top = pe.clone().lyapunov(a).plus(&pe.clone().scaled(alpha));
        p.nsd(pe.bordered(&top, &b, &corner));
    }
    match objective.index() {
        None => {
            // P ⪰ sI, maximize s
            p.psd(pe.plus(&MatExpr::scalar_times(s, -DMatrix::identity(3, 3))));
            p.minimize_term(s, -1.0);
        }
        Some(i) => {
            // [[t, e_iᵀ], [e_i, P]] ⪰ 0, minimize t
            let tt = MatExpr::scalar_times(s, DMatrix::identity(1, 1));
            p.psd(component_lmi(&pe, i, tt));
            p.minimize_term(s, 1.0);
        }
    }
    (p, pv, s)
}

/// `[[t, e_iᵀ], [e_i, P]]`, which is `⪰ 0` exactly when `(P⁻¹)_ii ≤ t` (for `P ≻ 0`).
fn component_lmi(pe: &MatExpr, i: usize, t: MatExpr) -> MatExpr {
    let mut c = DMatrix::zeros(4, 4);
    c[(0, i + 1)] = 1.0;
    c[(i + 1, 0)] = 1.0;
    MatExpr::constant(c)
        .plus(&t.embed(4, 0))
        .plus(&pe.embed(4, 1))
}

impl AlphaSdp {
    fn solve(
        &mut self,
        alpha: f64,
    ) -> Result<(crate::lmi::SdpOutcome, Matrix3<f64>, f64), LmiError> {
        let (p, pv, s) = alpha_problem(&self.vertices, self.w_bar, alpha, self.objective);
        let c = p.compile()?;
        match &mut self.solver {
            Some(sv) => sv.update(&c)?,
            None => self.solver = Some(SdpSolver::new(&c)?),
        }
        let out = self.solver.as_mut().expect("set above").solve();
        let pm = out.sym_value(&pv);
        let pm = Matrix3::from_fn(|i, j| 0.5 * (pm[(i, j)] + pm[(j, i)]));
        let v = out.value(s);
        Ok((out, pm, v))
    }
}

/// `α_max = 2 min_j min_i −Re λ_i(A_j)`: no invariant ellipsoid exists for `α ≥ α_max`.
pub fn alpha_max(vertices: &[Matrix3<f64>]) -> f64 {
    vertices
        .iter()
        .map(|a| {
            a.complex_eigenvalues()
                .iter()
                .map(|l| -l.re)
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min)
        * 2.0
}

/// Whether `P ≻ 0` and every vertex LMI holds in f64 up to a relative `1e-7` (a screen for
/// solver output; the exact check comes at export).
fn satisfies_f64(p: &Matrix3<f64>, alpha: f64, w_bar: f64, vertices: &[Matrix3<f64>]) -> bool {
    if p.symmetric_eigenvalues().min() <= 0.0 {
        return false;
    }
    vertices.iter().all(|a| {
        let x = a.transpose() * p + p * a + p * alpha;
        let mut m = nalgebra::Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&x);
        for k in 0..3 {
            m[(k, 3)] = p[(k, 1)];
            m[(3, k)] = p[(k, 1)];
        }
        m[(3, 3)] = -alpha / (w_bar * w_bar);
        let scale = m.abs().max();
        m.symmetric_eigenvalues().max() <= 1e-7 * scale
    })
}

/// The certified bound an f64 `P` gives for an objective.
pub fn bound_of(p: &Matrix3<f64>, objective: Objective) -> f64 {
    match objective.index() {
        None => 1.0 / p.symmetric_eigenvalues().min().sqrt(),
        Some(i) => p
            .try_inverse()
            .map_or(f64::INFINITY, |pi| pi[(i, i)].sqrt()),
    }
}

/// Searches `α ∈ [α_max·10⁻³, α_max)` (golden section on `log α`, `steps` solves at most)
/// for the smallest ellipsoid in the objective.
pub fn search(
    vertices: &[Matrix3<f64>],
    w_bar: f64,
    objective: Objective,
    steps: usize,
) -> Result<EllipsoidSearch, LmiError> {
    search_with(vertices, w_bar, objective, steps, &SearchOptions::default())
}

/// [`search`] with an `α` bracket.
pub fn search_with(
    vertices: &[Matrix3<f64>],
    w_bar: f64,
    objective: Objective,
    steps: usize,
    opts: &SearchOptions,
) -> Result<EllipsoidSearch, LmiError> {
    let amax = alpha_max(vertices);
    if !(amax.is_finite() && amax > 0.0) {
        return Ok(EllipsoidSearch::NotFound {
            tried: 0,
            statuses: vec!["a vertex matrix is not Hurwitz"],
        });
    }
    let mut sdp = AlphaSdp {
        solver: None,
        vertices: vertices
            .iter()
            .map(|a| DMatrix::from_fn(3, 3, |i, j| a[(i, j)]))
            .collect(),
        w_bar,
        objective,
    };
    let mut best: Option<EllipsoidSolution> = None;
    let mut statuses: Vec<&'static str> = Vec::new();
    let (mut solves, mut iterations, mut time) = (0u32, 0u32, 0.0f64);
    let mut eval = |log_a: f64, best: &mut Option<EllipsoidSolution>| -> Result<f64, LmiError> {
        let alpha = log_a.exp();
        let (out, pm, _) = sdp.solve(alpha)?;
        solves += 1;
        iterations += out.iterations;
        time += out.solve_time_s;
        if !out.status.is_solved() {
            if !statuses.contains(&out.status.name()) {
                statuses.push(out.status.name());
            }
            return Ok(f64::INFINITY);
        }
        let b = bound_of(&pm, objective);
        if !b.is_finite() || !satisfies_f64(&pm, alpha, w_bar, vertices) {
            // a "solved" status whose point does not satisfy the LMIs (reduced accuracy
            // near infeasibility) is no candidate
            if !statuses.contains(&"solved_but_violated") {
                statuses.push("solved_but_violated");
            }
            return Ok(f64::INFINITY);
        }
        if best.as_ref().is_none_or(|x| b < x.bound) {
            *best = Some(EllipsoidSolution {
                p: pm,
                alpha,
                bound: b,
                solves: 0,
                iterations: 0,
                solve_time_s: 0.0,
            });
        }
        Ok(b)
    };
    // minimize the bound over log α
    let top = amax * (1.0 - 1e-6);
    let (a_lo, a_hi) = match opts.alpha_range {
        Some((l, h)) => (l.max(amax * 1e-6).min(top), h.min(top)),
        None => (amax * 1e-3, top),
    };
    // minimize the bound over log α (maximize its negative); stop once both interior values
    // are within BOUND_FLAT of the best: the bound is certified whatever α is, so more digits
    // of the optimum buy nothing
    super::golden::maximize(
        (a_lo.ln(), a_hi.ln().max(a_lo.ln())),
        steps,
        |log_a| eval(log_a, &mut best).map(|b| -b),
        |p| {
            let b = p.values.iter().fold(f64::NEG_INFINITY, |a, &x| a.max(x));
            let worst = p.interior.0.min(p.interior.1);
            (p.bracket.1 - p.bracket.0) < 1e-4 || (b - worst) <= BOUND_FLAT * (-b)
        },
    )?;
    Ok(match best {
        Some(mut b) => {
            b.solves = solves;
            b.iterations = iterations;
            b.solve_time_s = time;
            EllipsoidSearch::Found(b)
        }
        None => EllipsoidSearch::NotFound {
            tried: solves,
            statuses,
        },
    })
}

/// The backed-off pair `(P', α')` of the module docs for relative margin `m`.
pub fn back_off(p: &Matrix3<f64>, alpha: f64, m: f64) -> (Matrix3<f64>, f64) {
    let c = (1.0 - m) / (1.0 + m);
    (p * c, alpha * (1.0 - m))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For A = diag(−a1, −a2, −a3), B = e2 and |w| ≤ w̄, the smallest invariant ellipsoid
    /// has extent w̄/a2 along e2 (α = a2, p2 = a2²/w̄²), which is also the smallest ball
    /// radius when the other directions are free.
    #[test]
    fn diagonal_system_attains_the_closed_form_bound() {
        let a = Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.5, -2.0, -3.0));
        let w_bar = 0.3;
        for obj in [Objective::Norm, Objective::E2] {
            let sol = match search(&[a], w_bar, obj, 40).unwrap() {
                EllipsoidSearch::Found(s) => s,
                other => panic!("{other:?}"),
            };
            assert!(
                (sol.bound - w_bar / 2.0).abs() < 1e-4,
                "{obj:?}: {}",
                sol.bound
            );
            assert!(
                (sol.alpha - 2.0).abs() < 0.05,
                "{obj:?}: alpha {}",
                sol.alpha
            );
        }
    }

    #[test]
    fn alpha_max_is_twice_the_smallest_decay_rate() {
        let a = Matrix3::new(-1.0, 2.0, 0.0, -2.0, -1.0, 0.0, 0.0, 0.0, -0.25);
        assert!((alpha_max(&[a]) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn unstable_vertex_gives_not_found() {
        let a = Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.0, 0.1, -1.0));
        assert!(matches!(
            search(&[a], 0.1, Objective::Norm, 10).unwrap(),
            EllipsoidSearch::NotFound { .. }
        ));
    }

    /// The back-off keeps M_j ≺ 0: check numerically on the diagonal example.
    #[test]
    fn back_off_makes_the_lmi_strict() {
        let a = Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.5, -2.0, -3.0));
        let w_bar = 0.3;
        let sol = match search(&[a], w_bar, Objective::Norm, 40).unwrap() {
            EllipsoidSearch::Found(s) => s,
            other => panic!("{other:?}"),
        };
        let (p, al) = back_off(&sol.p, sol.alpha, 1e-4);
        let x = a.transpose() * p + p * a + p * al;
        let mut m = nalgebra::Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&x);
        for k in 0..3 {
            m[(k, 3)] = p[(k, 1)];
            m[(3, k)] = p[(k, 1)];
        }
        m[(3, 3)] = -al / (w_bar * w_bar);
        assert!(m.symmetric_eigenvalues().max() < 0.0);
    }
}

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
    DomainIteration(Vec<super::nonlinear::E1Step>),
}

impl NotFound {
    /// Whether the E1 iteration stopped because the heading extent the ellipsoid needs
    /// reached [`super::nonlinear::D3_MAX`] (no self-consistent domain below `|e3| < π`).
    pub fn heading_extent_exceeded(&self) -> bool {
        match self {
            NotFound::DomainIteration(steps) => steps.iter().any(|s| {
                matches!(
                    s.failure,
                    Some(super::nonlinear::StepFailure::HeadingExtent { .. })
                )
            }),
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
            NotFound::DomainIteration(steps) => f.write_str(&super::nonlinear::trace_text(steps)),
        }
    }
}

/// Result of an ellipsoid certificate search. Outcomes, not errors.
#[derive(Debug, Clone, PartialEq)]
pub enum EllipsoidOutcome {
    /// An exactly verified certificate.
    Certified(Box<super::Certificate>),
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
    gains: &crate::model::Gains,
    pbox: &crate::model::ParamBox,
    cfg: &EllipsoidConfig,
) -> Result<EllipsoidOutcome, super::error::CertificateError> {
    use super::file::{Domain, SolverInfo};
    if pbox.delta() <= 0.0 {
        return Err(crate::model::InvalidValue::new(
            "m_sigma",
            pbox.m_sigma(),
            "m_v·m_sigma > 0 for the ellipsoid method (without slip the error converges to 0)",
        )
        .into());
    }
    if cfg.embedding == crate::embedding::Embedding::E1 {
        return super::nonlinear::certify_e1_ellipsoid(gains, pbox, cfg);
    }
    let verts = super::lemma1::vertices(cfg.embedding, gains, pbox);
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

/// What an exported ellipsoid certificate states beside `P`, `α` and the bounds.
pub(crate) struct Exported {
    /// The domain (E0: unbounded; E1: the model's box).
    pub domain: super::file::Domain,
    /// E1: the model.
    pub model: Option<super::file::E1Model>,
}

/// Backs off, assembles and exactly checks an ellipsoid certificate (margin grown until it
/// passes). E1 basins: the largest `γ_b` with `{eᵀPe ≤ γ_b}` in the box, which must be > 1.
#[allow(clippy::too_many_arguments)]
pub(crate) fn export(
    gains: &crate::model::Gains,
    pbox: &crate::model::ParamBox,
    cfg: &EllipsoidConfig,
    verts: &[Matrix3<f64>],
    sol: &EllipsoidSolution,
    w_bar: f64,
    what: &Exported,
    solver: super::file::SolverInfo,
) -> EllipsoidOutcome {
    use super::file::{rows, Claims, Domain, EllipsoidClaims, Level, UnboundedLabel};
    let up = |x: f64| x * (1.0 + 1e-9);
    let mut m = 1e-7;
    let mut last = String::new();
    while m <= 1e-2 {
        let (p, alpha) = back_off(&sol.p, sol.alpha, m);
        let radius = up(bound_of(&p, Objective::Norm));
        let comp = [0, 1, 2].map(|i| up(bound_of(&p, Objective::component(i))));
        let basin_gamma = match what.domain {
            Domain::Box(d) => {
                let pinv = p.try_inverse().unwrap_or_else(Matrix3::zeros);
                let g = (0..3)
                    .map(|i| d[i] * d[i] / pinv[(i, i)])
                    .fold(f64::INFINITY, f64::min)
                    * (1.0 - 1e-9);
                if g.is_nan() || g <= 1.0 {
                    return EllipsoidOutcome::NotFound {
                        reason: NotFound::OutsideDomain { level: g },
                    };
                }
                Level::Value(g)
            }
            _ => Level::Unbounded(UnboundedLabel::Unbounded),
        };
        let claims = EllipsoidClaims {
            domain: what.domain,
            objective: cfg.objective,
            p: rows(&p),
            alpha,
            w_bar,
            radius,
            component_bounds: comp,
            basin_gamma,
            vertices: verts.iter().map(rows).collect(),
            backoff: m,
            model: what.model.clone(),
        };
        let cert = super::Certificate::header(
            gains,
            pbox,
            cfg.embedding,
            Claims::Ellipsoid(claims),
            solver.clone(),
        );
        let report = super::verify::verify(&cert);
        if report.is_valid() {
            return EllipsoidOutcome::Certified(Box::new(cert));
        }
        last = report.first_failure().unwrap_or_default();
        m *= 10.0;
    }
    EllipsoidOutcome::Inconclusive {
        reason: format!("no backed-off ellipsoid passed the exact check ({last})"),
    }
}
