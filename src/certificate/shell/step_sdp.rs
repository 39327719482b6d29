//! The SDP of one step (`docs/math.md §9`). From a proven candidate `V_prev` it solves
//!
//! ```text
//! maximize   s + w_t · t / t_prev
//! subject to ψ_P(θ_j, e_k) ≤ −s·α        every distinct corner θ_j of the new box Θ', every sample e_k
//!            m ≤ s ≤ s_max
//!            |P̃_ij − P̃_prev,ij| ≤ ρ      (trust region, P = S P̃ S, S = diag(1/rms z_i))
//!            P − t·E_lin ⪰ 0
//! ```
//!
//! with the samples `e_k` fixed on `V_prev`'s extended shell ([`super::sampler`]) and, for the
//! richer bases, guard rows that keep the new shell inside the sampled band. The trust region
//! keeps the new shell where the samples are: an SDP free to move its shell fits the samples
//! and grows steep between them. Its answer is a proposal; the verifier decides.

use nalgebra::DMatrix;

use crate::certificate::basis::{self, Basis, ShellCandidate};
use crate::lmi::{LmiProblem, MatExpr, ScalarVar, SdpSolver, SdpStatus};
use crate::model::ParamBox;

use super::error::SearchError;
use super::options::{Guards, RowSelection, SearchOptions};
use super::record::SdpResult;
use super::sampler::Band;

/// One step SDP's data: the previous candidate, the new box, α, the trust region, the weight
/// of the bound and its previous value, the samples (band points and counterexamples) and the
/// band's guard points.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepProblem<'a> {
    /// The previous (proven) candidate: its basis, the trust region's centre.
    pub prev: &'a ShellCandidate,
    /// The box of the new candidate.
    pub pbox: &'a ParamBox,
    /// Its α.
    pub alpha: f64,
    /// The trust region.
    pub rho: f64,
    /// Weight `w_t` of `t / t_prev` in the objective.
    pub bound_weight: f64,
    /// `t` of the previous candidate.
    pub t_prev: f64,
    /// The sampled points.
    pub pts: &'a [[f64; 3]],
    /// The band (guard points, ray origin).
    pub band: &'a Band,
}

/// The answer of one step SDP.
pub(crate) struct StepSdp {
    /// How the SDP ended.
    pub result: SdpResult,
    /// The solution `P` (row-major), when solved.
    pub p: Option<Vec<f64>>,
    /// The optimal objective (when solved; read by the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    pub objective: f64,
    /// Sampled rows in the last SDP solved (all rows without the active set).
    pub rows_used: usize,
    /// SDP solves of the active-set loop.
    pub rounds: usize,
}

/// The sampled rows of the step SDP, dense: row `k` is
/// `c0 + Σ_j a_j P̃_j + a_m s ≥ 0` over the scaled entries `P̃_j` (upper triangle, row by
/// row) and the margin `s`; stored as `[c0, a_0 … a_{m−1}, a_m]`.
struct Rows {
    stride: usize,
    data: Vec<f64>,
}

impl Rows {
    fn new(m: usize) -> Rows {
        Rows {
            stride: m + 2,
            data: Vec::new(),
        }
    }
    fn len(&self) -> usize {
        self.data.len() / self.stride
    }
    fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.stride..(k + 1) * self.stride]
    }
    /// Appends `c0 + Σ a_j x_j + am·s ≥ 0` normalised by `‖(a, am)‖`.
    fn push(&mut self, c0: f64, a: &[f64], am: f64) {
        let norm = (a.iter().map(|x| x * x).sum::<f64>() + am * am)
            .sqrt()
            .max(1e-300);
        self.data.push(c0 / norm);
        self.data.extend(a.iter().map(|x| x / norm));
        self.data.push(am / norm);
    }
    /// The row's value `c0 + a·x + am·s` at a point.
    fn slack(&self, k: usize, x: &[f64], s: f64) -> f64 {
        let r = self.row(k);
        let m = self.stride - 2;
        let mut acc = r[0] + r[m + 1] * s;
        for j in 0..m {
            acc += r[1 + j] * x[j];
        }
        acc
    }
}

/// Active-set constants: rows kept at the start (the least slack under the previous
/// candidate), the stride of the even cover added to them, rows added per round, the
/// tolerance of the f64 check of all rows (they are normalised), and the rounds before the
/// loop falls back to every row.
const ACTIVE_INITIAL: usize = 1500;
const ACTIVE_COVER: usize = 1000;
const ACTIVE_ADD: usize = 1500;
const ACTIVE_TOL: f64 = 1e-7;
const ACTIVE_MAX_ROUNDS: usize = 12;

/// The SDP of the module page. With [`RowSelection::ActiveSet`] the sampled rows enter by an active-set
/// loop: solve with the rows nearest to active under `prev` plus an even cover, check every
/// row in f64 at the solution, add the violated ones, re-solve; the answer is the full-row
/// SDP's (a relaxation whose optimum satisfies every row is optimal for all of them; an
/// infeasible relaxation means an infeasible full problem).
pub(crate) fn solve_step(
    problem: &StepProblem<'_>,
    opts: &SearchOptions,
) -> Result<StepSdp, SearchError> {
    let StepProblem {
        prev,
        rho,
        bound_weight,
        t_prev,
        pts,
        ..
    } = *problem;
    let basis = prev.basis;
    let n = basis.dim();
    let s = scaling(basis, pts);
    let pairs: Vec<(usize, usize)> = (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect();
    let m = pairs.len();
    let mut rows = Rows::new(m);
    if opts.step.guards != Guards::Off && basis != Basis::Quadratic {
        guard_rows(&mut rows, problem, &s, &pairs, opts);
    }
    psi_rows(&mut rows, problem, &s, &pairs);
    let total = rows.len();
    let prev_scaled: Vec<f64> = pairs
        .iter()
        .map(|&(i, j)| prev.p[i * n + j] / (s[i] * s[j]))
        .collect();
    let mut active = first_rows(&rows, &prev_scaled, opts);
    let mut in_set = vec![false; total];
    for &k in &active {
        in_set[k] = true;
    }
    let mut rounds = 0;
    loop {
        rounds += 1;
        active.sort_unstable();
        let mut prob = LmiProblem::new();
        let pv = prob.symmetric(n);
        let t = prob.scalar();
        let marg = prob.scalar();
        let vars: Vec<ScalarVar> = pairs.iter().map(|&(i, j)| pv.entry(i, j)).collect();
        let mut e_lin = DMatrix::zeros(n, n);
        for i in basis.linear_indices() {
            e_lin[(i, i)] = 1.0 / (s[i] * s[i]);
        }
        prob.psd(MatExpr::sym(&pv).plus(&MatExpr::scalar_times(t, -e_lin)));
        prob.minimize_term(marg, -1.0);
        prob.minimize_term(t, -bound_weight / t_prev);
        // m ≤ s ≤ s_max
        prob.linear_geq(-opts.step.margin, &[(marg, 1.0)]);
        prob.linear_geq(opts.step.margin_cap, &[(marg, -1.0)]);
        // trust region on P̃
        for (k, &v) in vars.iter().enumerate() {
            prob.linear_geq(rho - prev_scaled[k], &[(v, 1.0)]);
            prob.linear_geq(rho + prev_scaled[k], &[(v, -1.0)]);
        }
        let mut terms: Vec<(ScalarVar, f64)> = Vec::with_capacity(m + 1);
        for &k in &active {
            let r = rows.row(k);
            terms.clear();
            terms.extend(vars.iter().zip(&r[1..=m]).map(|(&v, &c)| (v, c)));
            if r[m + 1] != 0.0 {
                terms.push((marg, r[m + 1]));
            }
            prob.linear_geq(r[0], &terms);
        }
        let out = SdpSolver::new(&prob.compile()?)?.solve();
        let result = match out.status {
            SdpStatus::Solved { .. } => SdpResult::Solved,
            SdpStatus::PrimalInfeasible { .. } => SdpResult::PrimalInfeasible,
            SdpStatus::DualInfeasible { .. } => SdpResult::DualInfeasible,
            SdpStatus::NumericalTrouble { reason } => SdpResult::SolverFailure(reason),
        };
        if result != SdpResult::Solved {
            // a relaxation of the full problem is infeasible: so is the full problem (and a
            // breakdown is no answer at all)
            return Ok(StepSdp {
                result,
                p: None,
                objective: f64::NAN,
                rows_used: active.len(),
                rounds,
            });
        }
        let x: Vec<f64> = vars.iter().map(|&v| out.value(v)).collect();
        let sm = out.value(marg);
        if active.len() < total {
            let mut viol: Vec<(f64, usize)> = (0..total)
                .filter(|&k| !in_set[k])
                .filter_map(|k| {
                    let sl = rows.slack(k, &x, sm);
                    (sl < -ACTIVE_TOL).then_some((sl, k))
                })
                .collect();
            if !viol.is_empty() {
                if rounds >= ACTIVE_MAX_ROUNDS {
                    // give up on the loop: every row
                    active = (0..total).collect();
                    in_set.iter_mut().for_each(|b| *b = true);
                } else {
                    viol.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
                    for &(_, k) in viol.iter().take(ACTIVE_ADD) {
                        in_set[k] = true;
                        active.push(k);
                    }
                }
                continue;
            }
        }
        let pt = out.sym_value(&pv);
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            for j in i..n {
                let x = s[i] * pt[(i, j)] * s[j];
                p[i * n + j] = x;
                p[j * n + i] = x;
            }
        }
        return Ok(StepSdp {
            result,
            p: Some(p),
            objective: out.objective,
            rows_used: active.len(),
            rounds,
        });
    }
}

/// `s_i = 1/rms(z_i)` over the samples: `P = S P̃ S`, `S = diag(s)`, so the SDP's entries
/// are of one scale.
fn scaling(basis: Basis, pts: &[[f64; 3]]) -> Vec<f64> {
    let n = basis.dim();
    let zs: Vec<Vec<f64>> = pts.iter().map(|e| basis.eval(e)).collect();
    (0..n)
        .map(|i| {
            let ms = zs.iter().map(|z| z[i] * z[i]).sum::<f64>() / zs.len() as f64;
            if ms > 0.0 {
                1.0 / ms.sqrt()
            } else {
                1.0
            }
        })
        .collect()
}

/// The guard rows: the new shell stays inside the sampled band along each ray (`V ≤ 1 − β/2`
/// at the inner points, `V ≥ γ_b (1 + β/2)` at the outer ones), and `V` grows outward from
/// the rays' origin at the samples (and at the outer points with
/// [`Guards::BandAndOutward`]).
fn guard_rows(
    rows: &mut Rows,
    problem: &StepProblem<'_>,
    s: &[f64],
    pairs: &[(usize, usize)],
    opts: &SearchOptions,
) {
    let (basis, band) = (problem.prev.basis, problem.band);
    let mut a = vec![0.0; pairs.len()];
    let v_coefs = |e: &[f64; 3], sign: f64, a: &mut [f64]| {
        let z = basis.eval(e);
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let c = if i == j {
                z[i] * z[i]
            } else {
                2.0 * z[i] * z[j]
            };
            a[k] = sign * c * s[i] * s[j];
        }
    };
    let lo = 1.0 - opts.sampler.beta / 2.0;
    let hi = problem.prev.gamma_b * (1.0 + opts.sampler.beta / 2.0);
    for e in &band.inner {
        // lo − V(e) ≥ 0
        v_coefs(e, -1.0, &mut a);
        rows.push(lo, &a, 0.0);
    }
    for e in &band.outer {
        // V(e) − hi ≥ 0
        v_coefs(e, 1.0, &mut a);
        rows.push(-hi, &a, 0.0);
    }
    let monotone: Vec<&[f64; 3]> = if opts.step.guards == Guards::BandAndOutward {
        problem.pts.iter().chain(&band.outer).collect()
    } else {
        problem.pts.iter().collect()
    };
    let o = band.centre;
    for e in monotone {
        // (e − o)·∇V = 2 zᵀ P (J_z (e − o)) ≥ 0
        let (z, jz) = basis.jacobian(e);
        let d = [e[0] - o[0], e[1] - o[1], e[2] - o[2]];
        let y: Vec<f64> = jz
            .iter()
            .map(|r| r[0] * d[0] + r[1] * d[1] + r[2] * d[2])
            .collect();
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let c = if i == j {
                2.0 * z[i] * y[i]
            } else {
                2.0 * (z[i] * y[j] + y[i] * z[j])
            };
            a[k] = c * s[i] * s[j];
        }
        rows.push(0.0, &a, 0.0);
    }
}

/// The rows of the claim: `ψ_P(θ_j, e_k) ≤ −s·α` at every sample and distinct corner.
fn psi_rows(rows: &mut Rows, problem: &StepProblem<'_>, s: &[f64], pairs: &[(usize, usize)]) {
    let (prev, alpha) = (problem.prev, problem.alpha);
    let (basis, n) = (prev.basis, prev.basis.dim());
    let mut a = vec![0.0; pairs.len()];
    let corners = problem.pbox.distinct_corners();
    for e in problem.pts {
        for th in &corners {
            let mc = basis::psi_coefficients(basis, &prev.gains, th, alpha, e);
            for (k, &(i, j)) in pairs.iter().enumerate() {
                let c = if i == j {
                    mc[i * n + i]
                } else {
                    mc[i * n + j] + mc[j * n + i]
                };
                a[k] = -c * s[i] * s[j];
            }
            // α − ⟨P, M⟩ − s α ≥ 0
            rows.push(alpha, &a, -alpha);
        }
    }
}

/// The rows of the first solve: with [`RowSelection::ActiveSet`] (and enough rows) the
/// [`ACTIVE_INITIAL`] of least slack under the previous candidate plus an even cover of
/// [`ACTIVE_COVER`]; else every row.
fn first_rows(rows: &Rows, prev_scaled: &[f64], opts: &SearchOptions) -> Vec<usize> {
    let total = rows.len();
    if opts.step.rows == RowSelection::ActiveSet && total > ACTIVE_INITIAL + ACTIVE_COVER {
        let mut order: Vec<(f64, usize)> = (0..total)
            .map(|k| (rows.slack(k, prev_scaled, opts.step.margin), k))
            .collect();
        order.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut pick = vec![false; total];
        for &(_, k) in order.iter().take(ACTIVE_INITIAL) {
            pick[k] = true;
        }
        let stride = total.div_ceil(ACTIVE_COVER);
        for k in (0..total).step_by(stride) {
            pick[k] = true;
        }
        (0..total).filter(|&k| pick[k]).collect()
    } else {
        (0..total).collect()
    }
}
