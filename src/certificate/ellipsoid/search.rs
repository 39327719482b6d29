//! The α search of the invariant-ellipsoid LMI (module docs of [`super`]): for fixed `α` an
//! SDP, `α` by golden section on `log α`.

use nalgebra::{DMatrix, Matrix3};

pub use crate::certificate::format::Objective;
use crate::lmi::{LmiError, LmiProblem, MatExpr, ScalarVar, SdpSolver, SymVar};

/// The α search stops when its two interior probes are within this relative distance of
/// the best bound found.
pub const BOUND_FLAT: f64 = 1e-3;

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
#[non_exhaustive]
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
    let scaled = !(1e-3..=1e3).contains(&w_bar);
    let mut sdp = AlphaSdp {
        solver: None,
        vertices: vertices
            .iter()
            .map(|a| DMatrix::from_fn(3, 3, |i, j| a[(i, j)]))
            .collect(),
        // Outside w̄ ∈ [1e-3, 1e3] the SDP is solved for w̄ = 1 and its P scaled by 1/w̄²:
        // scaling P by c = 1/w̄² scales every vertex LMI [[AᵀP + PA + αP, PB], [BᵀP, −α/w̄²]]
        // (taken at w̄ = 1) by c, so both problems have the same solutions, but −α/w̄² =
        // −α·10²⁰ (M_σ = 1e-10) left the solver with no feasible point (issue 10: "none
        // found" below M_σ = 1e-10). Inside the range the SDP is left as it was, so the
        // certificates of ordinary boxes stay byte-identical.
        w_bar: if scaled { 1.0 } else { w_bar },
        objective,
    };
    let unscale = if scaled { 1.0 / (w_bar * w_bar) } else { 1.0 };
    if !unscale.is_finite() {
        return Ok(EllipsoidSearch::NotFound {
            tried: 0,
            statuses: vec!["w_bar too small to scale P by 1/w_bar² in f64"],
        });
    }
    let mut best: Option<EllipsoidSolution> = None;
    let mut statuses: Vec<&'static str> = Vec::new();
    let (mut solves, mut iterations, mut time) = (0u32, 0u32, 0.0f64);
    let mut eval = |log_a: f64, best: &mut Option<EllipsoidSolution>| -> Result<f64, LmiError> {
        let alpha = log_a.exp();
        let (out, pm, _) = sdp.solve(alpha)?;
        let pm = pm * unscale;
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
    crate::certificate::golden::maximize(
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

    /// Issue 10: the straight-line E0 search said "none found" for M_σ ≤ 1e-10 (w̄ = 6e-11)
    /// but certified 1e-8; the ellipsoid scales with w̄, so tiny slip must work as well.
    #[test]
    fn tiny_slip_finds_the_scaled_ellipsoid() {
        let a = Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.5, -2.0, -3.0));
        for w_bar in [6e-11, 1e-6, 1e4] {
            let sol = match search(&[a], w_bar, Objective::Norm, 40).unwrap() {
                EllipsoidSearch::Found(s) => s,
                other => panic!("{w_bar}: {other:?}"),
            };
            assert!(
                (sol.bound / (w_bar / 2.0) - 1.0).abs() < 1e-3,
                "{w_bar}: {}",
                sol.bound
            );
        }
    }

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
