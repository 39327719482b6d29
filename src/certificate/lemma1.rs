//! Lemma 1 (Khalil, Lemma 9.2) certificates with a common quadratic Lyapunov function
//! `V = eᵀPe` over the vertices of an embedding (DESIGN.md §3).
//!
//! Search:
//! 1. *Existence* — `P ⪰ I`, `A_jᵀP + PA_j ⪯ −I` for all vertices, minimizing the `t` of
//!    `P ⪯ tI`. This system is feasible exactly when a common quadratic Lyapunov function
//!    (CQLF) exists (scale any strict solution). Clarabel's certificate of primal
//!    infeasibility (its dual ray) is only a claim: the ray is exported as a
//!    `lemma1-infeasibility` certificate and checked exactly (the Farkas conditions are
//!    derived in [`crate::certificate::verify`]); only a ray that passes is reported as
//!    [`Lemma1Outcome::NoCertificate`]. A ray that fails, and Clarabel's reduced-accuracy
//!    infeasibility (`AlmostPrimalInfeasible`), are [`Lemma1Outcome::Inconclusive`].
//! 2. *Quality* — ρ = (c3/c4)·sqrt(c1/c2) is scale-free in `P`; for fixed `κ` the SDP
//!    `max c3  s.t. I ⪯ P ⪯ κI, A_jᵀP + PA_j ⪯ −c3 I` is solved, and `κ` is searched by golden
//!    section on `log κ` for the largest ρ. One Clarabel problem is set up once and only its
//!    right-hand side `b` changes between `κ` values.
//! 3. *Export* — the constants are backed off (c1, c3 shrunk, c2 grown by a small relative
//!    margin, derived numbers rounded in their sound direction) and the certificate is
//!    checked by the exact verifier before it is returned; the margin grows until it passes.

use nalgebra::{DMatrix, Matrix3};

use crate::embedding::{e0_vertices, Embedding};
use crate::lmi::{LmiError, LmiProblem, MatExpr, SdpOutcome, SdpSolver, SdpStatus, SymVar};
use crate::model::{Gains, InvalidValue, ParamBox};

use super::error::CertificateError;

use super::file::{
    rows, Certificate, Claims, Domain, InfeasibilityClaims, Lemma1Claims, Margins, RayInfo,
    SolverInfo,
};

/// Relative flatness of ρ over the last four κ probes at which the κ search stops.
pub const KAPPA_FLAT: f64 = 1e-5;

/// Settings of a Lemma 1 search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lemma1Config {
    /// The embedding whose vertices are used.
    pub embedding: Embedding,
    /// Radius `d` of the ball domain `D = {‖e‖ < d}` of Lemma 1.
    pub domain: f64,
    /// Lemma 1's `β ∈ (0, 1)`.
    pub beta: f64,
    /// Largest number of golden-section steps on `log κ` (each one SDP solve); the search
    /// stops earlier once ρ is flat to [`KAPPA_FLAT`].
    pub kappa_steps: usize,
    /// Whether to record solve times (off for byte-reproducible output).
    pub record_time: bool,
    /// E1 only: the box `|e_i| ≤ d_i` the model is built on (default: `d_i = domain`);
    /// Lemma 1's ball is then `‖e‖ < min d_i`.
    pub e1_box: Option<[f64; 3]>,
    /// E1 only: the factorization of `f`.
    pub factorization: crate::embedding::e1::Factorization,
}

impl Default for Lemma1Config {
    fn default() -> Self {
        Lemma1Config {
            embedding: Embedding::E0,
            domain: 1.0,
            beta: 0.9,
            kappa_steps: 14,
            record_time: true,
            e1_box: None,
            factorization: crate::embedding::e1::Factorization::Bilinear,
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

/// The fixed-κ quality SDP `max c3 s.t. I ⪯ P ⪯ κI, A_jᵀP + PA_j ⪯ −c3 I`, set up once in
/// Clarabel; each [`KappaSdp::solve`] only replaces the data (κ enters `b`).
pub struct KappaSdp {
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
fn rho_of(p: &Matrix3<f64>, vertices: &[Matrix3<f64>]) -> (f64, f64, f64, f64) {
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

/// The vertex matrices of the linearization E0 for this box (no domain needed).
pub fn vertices(embedding: Embedding, gains: &Gains, pbox: &ParamBox) -> Vec<Matrix3<f64>> {
    match embedding {
        Embedding::E0 => e0_vertices(gains, pbox),
        Embedding::E1 => {
            unreachable!("E1 vertices depend on a domain: use vertex_model")
        }
    }
}

/// The vertices a Lemma 1 search uses, the domain they hold on and (E1) the model.
#[derive(Debug, Clone, PartialEq)]
pub struct VertexModel {
    /// The vertex matrices.
    pub vertices: Vec<Matrix3<f64>>,
    /// The domain of the certificate: E0 the ball `‖e‖ < d`, E1 the box of the model.
    pub domain: Domain,
    /// Lemma 1's ball radius `d` (E1: the largest ball in the box, `min d_i`).
    pub radius: f64,
    /// E1: the factorization and the parameter intervals.
    pub model: Option<super::file::E1Model>,
}

/// Builds the [`VertexModel`] of a search.
pub fn vertex_model(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
) -> Result<VertexModel, CertificateError> {
    match cfg.embedding {
        Embedding::E0 => Ok(VertexModel {
            vertices: e0_vertices(gains, pbox),
            domain: Domain::Ball(cfg.domain),
            radius: cfg.domain,
            model: None,
        }),
        Embedding::E1 => {
            use crate::embedding::e1::{e1_intervals, e1_vertices, E1Domain};
            let b = cfg.e1_box.unwrap_or([cfg.domain; 3]);
            let f = cfg.factorization;
            let iv = e1_intervals(gains, pbox, &E1Domain::Box(b), f)?;
            Ok(VertexModel {
                vertices: e1_vertices(gains, &iv, f),
                domain: Domain::Box(b),
                radius: b[0].min(b[1]).min(b[2]),
                model: Some(super::file::E1Model::new(f, &iv)),
            })
        }
    }
}

/// The result of stages 1 and 2 (existence, then the κ search) on a vertex list, in f64.
#[derive(Debug, Clone, PartialEq)]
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

/// Stages 1 and 2 of the module docs for any vertex list: the existence SDP, then the
/// golden-section κ search (at most `kappa_steps` solves) for the largest ρ.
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
    super::golden::maximize(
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

/// What the existence SDP's status says, before any exact check.
#[derive(Debug, Clone, PartialEq)]
enum Existence {
    /// A point was found (full or reduced accuracy: it is only a starting point).
    Feasible,
    /// Full-accuracy primal infeasibility: a ray to check exactly.
    Infeasible,
    /// Anything else, including reduced-accuracy infeasibility.
    Inconclusive(String),
}

/// The status mapping of stage 1. `AlmostPrimalInfeasible` is never taken as a proof.
fn existence_verdict(status: SdpStatus) -> Existence {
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

/// Turns a full-accuracy infeasibility ray into a `lemma1-infeasibility` certificate and
/// checks it exactly: [`Lemma1Outcome::NoCertificate`] when it passes,
/// [`Lemma1Outcome::Inconclusive`] (with the first failed claim) when not.
fn infeasibility_outcome(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
    vm: &VertexModel,
    evidence: Infeasibility,
    z: &[Matrix3<f64>],
) -> Lemma1Outcome {
    let domain = match vm.domain {
        Domain::Box(b) => Domain::Box(b),
        _ => Domain::Unbounded,
    };
    let certificate = Certificate::header(
        gains,
        pbox,
        cfg.embedding,
        Claims::Lemma1Infeasibility(InfeasibilityClaims {
            domain,
            z: z.iter().map(rows).collect(),
            vertices: vm.vertices.iter().map(rows).collect(),
            ray: RayInfo {
                trace: evidence.trace,
                residual: evidence.residual,
                min_eigenvalue: evidence.min_eigenvalue,
            },
            model: vm.model.clone(),
        }),
        SolverInfo {
            status: evidence.status.to_string(),
            iterations: evidence.iterations,
            solves: 1,
            solve_time_s: cfg.record_time.then_some(evidence.solve_time_s),
        },
    );
    let report = super::verify::verify(&certificate);
    if report.is_valid() {
        Lemma1Outcome::NoCertificate(Box::new(NoCqlf {
            evidence,
            certificate,
        }))
    } else {
        Lemma1Outcome::Inconclusive {
            reason: format!(
                "Clarabel reported infeasibility, but its Farkas ray failed the exact check ({})",
                report.first_failure().unwrap_or_default()
            ),
        }
    }
}

/// Runs the Lemma 1 search for a box (see the module docs for the three stages).
pub fn certify(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
) -> Result<Lemma1Outcome, CertificateError> {
    if !(cfg.domain.is_finite() && cfg.domain > 0.0) {
        return Err(InvalidValue::new("domain", cfg.domain, "domain > 0 and finite").into());
    }
    if !(cfg.beta > 0.0 && cfg.beta < 1.0) {
        return Err(InvalidValue::new("beta", cfg.beta, "0 < beta < 1").into());
    }
    if let Some(b) = cfg.e1_box {
        if let Some(x) = b.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return Err(InvalidValue::new("domain", *x, "every d_i > 0 and finite").into());
        }
    }
    let vm = vertex_model(gains, pbox, cfg)?;
    let (p, solves, iterations, time_s) = match best_rho(&vm.vertices, cfg.kappa_steps)? {
        RhoSearch::Found {
            p,
            solves,
            iterations,
            solve_time_s,
            ..
        } => (p, solves, iterations, solve_time_s),
        RhoSearch::NoCqlf { evidence, z } => {
            return Ok(infeasibility_outcome(gains, pbox, cfg, &vm, evidence, &z))
        }
        RhoSearch::Trouble(reason) => return Ok(Lemma1Outcome::Inconclusive { reason }),
    };

    // 3. export with back-off, checked exactly
    let solver_info = SolverInfo {
        status: "solved".to_string(),
        iterations,
        solves,
        solve_time_s: if cfg.record_time { Some(time_s) } else { None },
    };
    let mut margin = 1e-9;
    let mut last_failure = String::new();
    while margin <= 1e-3 {
        match export(gains, pbox, cfg, &vm, &p, margin, &solver_info) {
            Some(cert) => {
                let report = super::verify::verify(&cert);
                if report.is_valid() {
                    return Ok(Lemma1Outcome::Certified(Box::new(cert)));
                }
                last_failure = report.first_failure().unwrap_or_default();
            }
            None => {
                last_failure = "the solution is not a strict Lyapunov function in f64".into();
                break;
            }
        }
        margin *= 10.0;
    }
    Ok(Lemma1Outcome::Inconclusive {
        reason: format!("no backed-off certificate passed the exact check ({last_failure})"),
    })
}

/// Builds the exported certificate with relative back-off `margin`; `None` when the solution
/// is not strictly feasible even in f64.
fn export(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
    vm: &VertexModel,
    p: &Matrix3<f64>,
    margin: f64,
    solver: &SolverInfo,
) -> Option<Certificate> {
    let verts = &vm.vertices;
    let (_, l1, l2, l3) = rho_of(p, verts);
    if !(l1 > 0.0 && l3 > 0.0) {
        return None;
    }
    let c1 = l1 * (1.0 - margin);
    let c2 = l2 * (1.0 + margin);
    let c3 = l3 * (1.0 - margin);
    let c4 = 2.0 * c2;
    let down = |x: f64| x * (1.0 - 8.0 * f64::EPSILON);
    let up = |x: f64| x * (1.0 + 8.0 * f64::EPSILON);
    let rho = down(c3 / c4 * (c1 / c2).sqrt());
    let delta = crate::exact::w_bar_up(pbox.m_v(), pbox.m_sigma());
    let d = vm.radius;
    let beta = cfg.beta;
    let delta_max = down(rho * beta * d);
    let u_b = up(delta / (rho * beta));
    let basin_radius = down((c1 / c2).sqrt() * d);
    let decay_rate = down((1.0 - beta) * c3 / (2.0 * c2));
    let lmi_margins: Vec<f64> = verts
        .iter()
        .map(|a| (-(a.transpose() * p + p * a)).symmetric_eigenvalues().min() - c3)
        .collect();
    Some(Certificate::header(
        gains,
        pbox,
        cfg.embedding,
        Claims::Lemma1(Lemma1Claims {
            domain: vm.domain,
            beta,
            p: rows(p),
            c1,
            c2,
            c3,
            c4,
            rho,
            delta,
            delta_max,
            admissible: delta < delta_max,
            u_b,
            basin_radius,
            decay_rate,
            vertices: verts.iter().map(rows).collect(),
            margins: Margins {
                backoff: margin,
                p_eigenvalues: [l1 - c1, c2 - l2],
                lmi: lmi_margins,
            },
            model: vm.model.clone(),
        }),
        solver.clone(),
    ))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::verify::verify;

    fn reproducible() -> Lemma1Config {
        Lemma1Config {
            record_time: false,
            ..Lemma1Config::default()
        }
    }

    #[test]
    fn paper_box_has_no_e0_cqlf() {
        let b = ParamBox::new(0.1, 1.0425, 0.7, 1.0).unwrap();
        match certify(&Gains::PAPER, &b, &reproducible()).unwrap() {
            Lemma1Outcome::NoCertificate(no) => {
                let ev = &no.evidence;
                assert_eq!(ev.status, "primal_infeasible");
                assert!(verify(&no.certificate).is_valid());
                let back = Certificate::from_json(&no.certificate.to_json()).unwrap();
                assert_eq!(back, no.certificate);
                // the Farkas ray is a real one: positive trace, small residual, PSD blocks
                assert!(ev.trace > 0.0);
                assert!(ev.residual < 1e-6, "{ev:?}");
                assert!(ev.min_eigenvalue > -1e-6, "{ev:?}");
            }
            other => panic!("expected no certificate, got {other:?}"),
        }
    }

    /// Clarabel's reduced-accuracy infeasibility is never a proof, whatever the ray.
    #[test]
    fn reduced_accuracy_infeasibility_is_inconclusive() {
        let st = |r| SdpStatus::PrimalInfeasible {
            reduced_accuracy: r,
        };
        assert_eq!(existence_verdict(st(false)), Existence::Infeasible);
        assert!(
            matches!(existence_verdict(st(true)), Existence::Inconclusive(w)
            if w.contains("almost_primal_infeasible"))
        );
        assert!(matches!(
            existence_verdict(SdpStatus::NumericalTrouble {
                reason: "MaxIterations"
            }),
            Existence::Inconclusive(_)
        ));
    }

    /// The exact check decides: the paper box's ray proves infeasibility; the same ray with
    /// one multiplier made indefinite, or all but one dropped, does not, and the outcome is
    /// inconclusive (never "no certificate").
    #[test]
    fn a_ray_that_does_not_prove_infeasibility_is_inconclusive() {
        let b = ParamBox::new(0.1, 1.0425, 0.7, 1.0).unwrap();
        let cfg = reproducible();
        let vm = vertex_model(&Gains::PAPER, &b, &cfg).unwrap();
        let RhoSearch::NoCqlf { evidence, z } = best_rho(&vm.vertices, 4).unwrap() else {
            panic!("the paper box has no CQLF")
        };
        let ok = infeasibility_outcome(&Gains::PAPER, &b, &cfg, &vm, evidence.clone(), &z);
        assert!(matches!(ok, Lemma1Outcome::NoCertificate(_)), "{ok:?}");
        let mut bad = z.clone();
        bad[0][(0, 0)] = -1.0;
        let out = infeasibility_outcome(&Gains::PAPER, &b, &cfg, &vm, evidence.clone(), &bad);
        assert!(
            matches!(&out, Lemma1Outcome::Inconclusive { reason } if reason.contains("Z_1 ⪰ 0")),
            "{out:?}"
        );
        // one vertex alone is stable: its multiplier alone cannot prove anything
        let mut one = vec![Matrix3::zeros(); z.len()];
        one[0] = z[0];
        let out = infeasibility_outcome(&Gains::PAPER, &b, &cfg, &vm, evidence, &one);
        assert!(
            matches!(&out, Lemma1Outcome::Inconclusive { reason } if reason.contains("Z_0")),
            "{out:?}"
        );
    }

    #[test]
    fn straight_slow_box_is_certified_and_verifies() {
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
        let cert = match certify(&Gains::PAPER, &b, &reproducible()).unwrap() {
            Lemma1Outcome::Certified(c) => c,
            other => panic!("expected a certificate, got {other:?}"),
        };
        assert_eq!(cert.validity, crate::embedding::Validity::Local);
        assert_eq!(cert.embedding, Embedding::E0);
        let report = verify(&cert);
        assert!(report.is_valid(), "{:?}", report.first_failure());
        let c = cert.lemma1_claims().unwrap();
        assert!(c.c1 > 0.0 && c.c3 > 0.0 && c.c2 >= c.c1);
        // ρ is the certified quantity: recompute from the constants
        let rho = c.c3 / c.c4 * (c.c1 / c.c2).sqrt();
        assert!(c.rho <= rho && c.rho > 0.999 * rho);
        assert!((c.u_b * c.rho * c.beta - b.delta()).abs() < 1e-12 * c.u_b.max(1.0));
    }

    /// ρ is scale-free in P and the κ search is golden section: a finer search must not
    /// find a much better ρ than the default one (within 2%).
    #[test]
    fn kappa_search_is_converged() {
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
        let rho_with = |steps| match certify(
            &Gains::PAPER,
            &b,
            &Lemma1Config {
                kappa_steps: steps,
                ..reproducible()
            },
        )
        .unwrap()
        {
            Lemma1Outcome::Certified(c) => c.lemma1_claims().unwrap().rho,
            other => panic!("{other:?}"),
        };
        let (coarse, fine) = (rho_with(14), rho_with(40));
        assert!(fine >= coarse * 0.999);
        assert!(coarse >= fine * 0.98, "coarse {coarse} vs fine {fine}");
    }

    #[test]
    fn same_input_gives_identical_certificates() {
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
        let a = certify(&Gains::PAPER, &b, &reproducible()).unwrap();
        let c = certify(&Gains::PAPER, &b, &reproducible()).unwrap();
        match (a, c) {
            (Lemma1Outcome::Certified(a), Lemma1Outcome::Certified(c)) => {
                assert_eq!(a.to_json(), c.to_json())
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_settings_are_errors_naming_the_rule() {
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
        let e = certify(
            &Gains::PAPER,
            &b,
            &Lemma1Config {
                beta: 1.0,
                ..reproducible()
            },
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "beta = 1 violates the rule 0 < beta < 1");
        let e = certify(
            &Gains::PAPER,
            &b,
            &Lemma1Config {
                domain: -1.0,
                ..reproducible()
            },
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "domain = -1 violates the rule domain > 0 and finite"
        );
    }
}
