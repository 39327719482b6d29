//! The SDPs of the Lemma 1 search: the largest ρ in one solve ([`optimal_rho`], stage 1), and
//! the fallback — the existence SDP (with its infeasibility ray) and the golden-section κ
//! search for the largest ρ ([`best_rho`], stages 2 and 3).

use nalgebra::{DMatrix, Matrix3};

use crate::lmi::{LmiError, LmiProblem, MatExpr, SdpOutcome, SdpSolver, SdpStatus, SymVar};

use super::{Infeasibility, KAPPA_FLAT};

/// The fixed-κ quality SDP `max c3 s.t. I ⪯ P ⪯ κI, A_jᵀP + PA_j ⪯ −c3 I`, set up once in
/// Clarabel; each [`KappaSdp::solve`] only replaces the data (κ enters `b`).
pub(crate) struct KappaSdp {
    solver: SdpSolver,
    vertices: Vec<DMatrix<f64>>,
    solves: u32,
    iterations: u32,
    time_s: f64,
}

/// `max c3 s.t. I ⪯ P ⪯ κI, A_jᵀP + PA_j + c3 I ⪯ 0`.
fn kappa_problem(
    vertices: &[DMatrix<f64>],
    kappa: f64,
) -> (LmiProblem, SymVar, crate::lmi::ScalarVar) {
    let mut p = LmiProblem::new();
    let pv = p.symmetric(3);
    let c3 = p.scalar();
    let pe = MatExpr::sym(&pv);
    p.psd(pe.clone().plus(&MatExpr::identity(3, -1.0)));
    p.psd(MatExpr::identity(3, kappa).plus(&pe.clone().scaled(-1.0)));
    for a in vertices {
        p.nsd(
            pe.clone()
                .lyapunov(a)
                .plus(&MatExpr::scalar_times(c3, DMatrix::identity(3, 3))),
        );
    }
    p.minimize_term(c3, -1.0);
    (p, pv, c3)
}

impl KappaSdp {
    /// Sets up the problem for these vertices at an initial `κ`.
    pub fn new(vertices: Vec<DMatrix<f64>>, kappa: f64) -> Result<Self, LmiError> {
        let (p, _, _) = kappa_problem(&vertices, kappa);
        Ok(KappaSdp {
            solver: SdpSolver::new(&p.compile()?)?,
            vertices,
            solves: 0,
            iterations: 0,
            time_s: 0.0,
        })
    }

    /// Solves at `κ`; returns the outcome with `P` and `c3`.
    pub fn solve(&mut self, kappa: f64) -> Result<(SdpOutcome, DMatrix<f64>, f64), LmiError> {
        let (p, pv, c3) = kappa_problem(&self.vertices, kappa);
        self.solver.update(&p.compile()?)?;
        let out = self.solver.solve();
        self.solves += 1;
        self.iterations += out.iterations;
        self.time_s += out.solve_time_s;
        let pm = out.sym_value(&pv);
        let c = out.value(c3);
        Ok((out, pm, c))
    }
}

/// `ρ` of a solution: `(c3/(2 c2))·sqrt(c1/c2)` with `c1, c2` the extreme eigenvalues of `P`
/// and `c3` the smallest eigenvalue of `−(A_jᵀP + PA_j)` over the vertices (all in f64).
pub(super) fn rho_of(p: &Matrix3<f64>, vertices: &[Matrix3<f64>]) -> (f64, f64, f64, f64) {
    let ev = p.symmetric_eigenvalues();
    let (c1, c2) = (ev.min(), ev.max());
    let c3 = vertices
        .iter()
        .map(|a| (-(a.transpose() * p + p * a)).symmetric_eigenvalues().min())
        .fold(f64::INFINITY, f64::min);
    let rho = if c1 > 0.0 && c3 > 0.0 {
        c3 / (2.0 * c2) * (c1 / c2).sqrt()
    } else {
        f64::NEG_INFINITY
    };
    (rho, c1, c2, c3)
}

fn to_m3(m: &DMatrix<f64>) -> Matrix3<f64> {
    let s = Matrix3::from_fn(|i, j| m[(i, j)]);
    (s + s.transpose()) * 0.5
}

/// The result of stages 2 and 3 (existence, then the κ search) on a vertex list, in f64.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum RhoSearch {
    /// A CQLF; the `P` with the largest ρ found (not yet backed off or verified).
    Found {
        /// The best `P`.
        p: Matrix3<f64>,
        /// Its ρ (f64 estimate).
        rho: f64,
        /// SDP solves.
        solves: u32,
        /// Interior-point iterations, summed.
        iterations: u32,
        /// Solver seconds, summed.
        solve_time_s: f64,
    },
    /// Clarabel claims that no CQLF exists (full accuracy): its ray, not yet checked exactly.
    NoCqlf {
        /// The ray's f64 summary.
        evidence: Infeasibility,
        /// The multipliers `Z_j` of the vertex constraints (exactly symmetric), in vertex order.
        z: Vec<Matrix3<f64>>,
    },
    /// The existence SDP ended without an answer.
    Trouble(String),
}

/// Stages 2 and 3 of the module docs for any vertex list: the existence SDP, then the
/// golden-section κ search (at most `kappa_steps` solves) for the largest ρ. (The search
/// [`crate::certificate::certify`] runs first is [`optimal_rho`], one solve.)
pub fn best_rho(verts: &[Matrix3<f64>], kappa_steps: usize) -> Result<RhoSearch, LmiError> {
    let dverts: Vec<DMatrix<f64>> = verts
        .iter()
        .map(|a| DMatrix::from_fn(3, 3, |i, j| a[(i, j)]))
        .collect();
    // 1. existence
    let mut fp = LmiProblem::new();
    let pv = fp.symmetric(3);
    let t = fp.scalar();
    let pe = MatExpr::sym(&pv);
    fp.psd(pe.clone().plus(&MatExpr::identity(3, -1.0)));
    fp.psd(MatExpr::scalar_times(t, DMatrix::identity(3, 3)).plus(&pe.clone().scaled(-1.0)));
    for a in &dverts {
        fp.nsd(pe.clone().lyapunov(a).plus(&MatExpr::identity(3, 1.0)));
    }
    fp.minimize_term(t, 1.0);
    let compiled = fp.compile()?;
    let mut solver = SdpSolver::new(&compiled)?;
    let feas = solver.solve();
    let kappa0 = match existence_verdict(feas.status) {
        Existence::Feasible => feas.value(t),
        Existence::Infeasible => {
            let (evidence, z) = infeasibility_ray(&fp, &feas, &dverts);
            return Ok(RhoSearch::NoCqlf { evidence, z });
        }
        Existence::Inconclusive(why) => return Ok(RhoSearch::Trouble(why)),
    };
    let p_feas = to_m3(&feas.sym_value(&pv));

    // 2. quality: golden section on log κ over [0, log κ0 + ln 1e3]
    let mut best = (rho_of(&p_feas, verts).0, p_feas);
    let mut ks = KappaSdp::new(dverts, kappa0.max(1.0))?;
    let mut eval = |log_k: f64, best: &mut (f64, Matrix3<f64>)| -> Result<f64, LmiError> {
        let (out, pm, _c3) = ks.solve(log_k.exp())?;
        if !out.status.is_solved() {
            return Ok(f64::NEG_INFINITY);
        }
        let pm = to_m3(&pm);
        let (rho, ..) = rho_of(&pm, verts);
        if rho > best.0 {
            *best = (rho, pm);
        }
        Ok(rho)
    };
    // ρ(κ) is flat once P ⪯ κI stops binding: stop when the last four values agree to
    // `KAPPA_FLAT` (relative) — more digits of ρ buy nothing, it is certified anyway.
    crate::certificate::golden::maximize(
        (0.0, kappa0.max(1.0).ln() + 1e3f64.ln()),
        kappa_steps,
        |log_k| eval(log_k, &mut best),
        |p| {
            let last = &p.values[p.values.len().saturating_sub(4)..];
            let (mn, mx) = last
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            last.len() == 4 && mn.is_finite() && mx - mn <= KAPPA_FLAT * mx.abs()
        },
    )?;
    Ok(RhoSearch::Found {
        p: best.1,
        rho: best.0,
        solves: 1 + ks.solves,
        iterations: feas.iterations + ks.iterations,
        solve_time_s: feas.solve_time_s + ks.time_s,
    })
}

/// The result of [`optimal_rho`]: the `P` of the largest ρ, in f64 (not yet backed off or
/// verified).
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalRho {
    /// How the solve ended (`Solved`, possibly with reduced accuracy, when `p` is meaningful).
    pub status: SdpStatus,
    /// The `P` found (normalized to `P ⪯ I`).
    pub p: Matrix3<f64>,
    /// Its ρ in f64 (`−∞` unless `P ≻ 0` and every vertex has `A_jᵀP + PA_j ≺ 0` in f64).
    pub rho: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Solver seconds.
    pub solve_time_s: f64,
}

/// The largest ρ = (c3/(2c2))·sqrt(c1/c2) over all `P`, in one SDP. ρ is scale-free in `P`, so
/// normalize `c2 = 1`: with `c1 = m`, ρ = c3·√m / 2, and `(2ρ)^{2/3} = c3^{2/3} m^{1/3}` is a
/// weighted geometric mean — concave — so
///
/// `max τ  s.t.  mI ⪯ P ⪯ I,  A_jᵀP + PA_j ⪯ −c3 I,  (c3, m, τ) ∈ K_pow(2/3)`
///
/// (`x^{2/3} y^{1/3} ≥ |z|`) attains the largest ρ exactly (up to the solver's tolerance)
/// instead of searching κ = c2/c1. When no CQLF exists its optimum is τ = 0; the verdict and
/// the infeasibility proof then come from the existence SDP of [`best_rho`].
pub fn optimal_rho(verts: &[Matrix3<f64>]) -> Result<OptimalRho, LmiError> {
    let mut q = LmiProblem::new();
    let pv = q.symmetric(3);
    let c3 = q.scalar();
    let m = q.scalar();
    let tau = q.scalar();
    let pe = MatExpr::sym(&pv);
    q.psd(
        pe.clone()
            .plus(&MatExpr::scalar_times(m, -DMatrix::identity(3, 3))),
    );
    q.psd(MatExpr::identity(3, 1.0).plus(&pe.clone().scaled(-1.0)));
    for a in verts {
        let a = DMatrix::from_fn(3, 3, |i, j| a[(i, j)]);
        q.nsd(
            pe.clone()
                .lyapunov(&a)
                .plus(&MatExpr::scalar_times(c3, DMatrix::identity(3, 3))),
        );
    }
    q.power_cone(2.0 / 3.0, c3, m, tau);
    q.minimize_term(tau, -1.0);
    // Tighter gaps than the default 1e-8: τ = (2ρ)^{2/3} is small for a small ρ (3.5e-4 at
    // ρ = 3e-6, the paper box at the CQLF frontier), where an absolute gap of 1e-8 would be
    // 3e-5 relative; at 1e-12 / 1e-10 no certificate of the throughput bench's 1,000 is looser
    // than the golden-section search's (at about 10 % more CPU).
    let mut settings = crate::lmi::default_settings();
    settings.tol_gap_abs = 1e-12;
    settings.tol_gap_rel = 1e-10;
    let out = SdpSolver::with_settings(&q.compile()?, settings)?.solve();
    let p = to_m3(&out.sym_value(&pv));
    let rho = if out.status.is_solved() && p.iter().all(|x| x.is_finite()) {
        rho_of(&p, verts).0
    } else {
        f64::NEG_INFINITY
    };
    Ok(OptimalRho {
        status: out.status,
        p,
        rho,
        iterations: out.iterations,
        solve_time_s: out.solve_time_s,
    })
}

/// What the existence SDP's status says, before any exact check.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Existence {
    /// A point was found (full or reduced accuracy: it is only a starting point).
    Feasible,
    /// Full-accuracy primal infeasibility: a ray to check exactly.
    Infeasible,
    /// Anything else, including reduced-accuracy infeasibility.
    Inconclusive(String),
}

/// The status mapping of stage 2 (existence). `AlmostPrimalInfeasible` is never taken as a proof.
pub(super) fn existence_verdict(status: SdpStatus) -> Existence {
    match status {
        SdpStatus::Solved { .. } => Existence::Feasible,
        SdpStatus::PrimalInfeasible {
            reduced_accuracy: false,
        } => Existence::Infeasible,
        SdpStatus::PrimalInfeasible {
            reduced_accuracy: true,
        } => Existence::Inconclusive(
            "existence SDP ended with Clarabel status almost_primal_infeasible \
             (reduced-accuracy infeasibility is not a proof)"
                .into(),
        ),
        other => Existence::Inconclusive(format!(
            "existence SDP ended with Clarabel status {}",
            other.name()
        )),
    }
}

/// Summarizes Clarabel's infeasibility ray for the existence problem and returns its vertex
/// multipliers `Z_j`, normalized to `max |Z| = 1` (a power-of-two scaling, so exactly), and
/// exactly symmetric.
fn infeasibility_ray(
    problem: &LmiProblem,
    out: &SdpOutcome,
    verts: &[DMatrix<f64>],
) -> (Infeasibility, Vec<Matrix3<f64>>) {
    // constraint order: [P − I ⪰ 0, tI − P ⪰ 0, −(AᵀP+PA) − I ⪰ 0 …]
    let z0 = out.dual_block(problem, 0);
    let zt = out.dual_block(problem, 1);
    let zj: Vec<DMatrix<f64>> = (0..verts.len())
        .map(|k| out.dual_block(problem, k + 2))
        .collect();
    let scale = zj
        .iter()
        .chain([&z0, &zt])
        .map(|z| z.abs().max())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    // Stationarity in P: Z0 − Zt − Σ (A Zj + Zj Aᵀ) = 0
    let mut r = &z0 - &zt;
    for (a, z) in verts.iter().zip(&zj) {
        r -= a * z + z * a.transpose();
    }
    let min_eig = zj
        .iter()
        .chain([&z0, &zt])
        .map(|z| z.clone().symmetric_eigenvalues().min())
        .fold(f64::INFINITY, f64::min);
    let trace = (z0.trace() + zj.iter().map(|z| z.trace()).sum::<f64>()) / scale;
    // dividing by a power of two is exact (short of underflow) and keeps Z_j symmetric
    let pow2 = 2f64.powi(scale.log2().ceil() as i32);
    let z = zj
        .iter()
        .map(|m| Matrix3::from_fn(|i, j| 0.5 * (m[(i, j)] + m[(j, i)]) / pow2))
        .collect();
    (
        Infeasibility {
            status: out.status.name(),
            trace,
            residual: r.abs().max() / scale,
            min_eigenvalue: min_eig / scale,
            iterations: out.iterations,
            solve_time_s: out.solve_time_s,
        },
        z,
    )
}
