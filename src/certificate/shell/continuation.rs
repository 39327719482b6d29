//! Homotopy search for shell certificates, every accepted step proven by the rigorous
//! verifier [`verify_shell`] (`docs/math.md §9`).
//!
//! # Why a homotopy
//!
//! An SDP fitted to samples of a shell that it is free to move fits the samples and gets steep
//! between them; the shell moves, counterexamples chase it. Here the shell cannot move far:
//! each step starts from a candidate that is already **proven** (for a box Θ), and solves
//!
//! ```text
//! maximize   s + w_t · t / t_prev
//! subject to ψ_P(θ_j, e_k) ≤ −s·α        every corner θ_j of the new box Θ', every sample e_k
//!            m ≤ s ≤ s_max
//!            |P̃_ij − P̃_prev,ij| ≤ ρ      (trust region, P = S P̃ S, S = diag(1/rms z_i))
//!            P − t·E_lin ⪰ 0
//! ```
//!
//! with the samples `e_k` fixed on the previous candidate's extended shell
//! `{1 − β ≤ V_prev ≤ γ_b (1 + β)}`, drawn along rays from the origin (directions scaled by the
//! set's extent, a few points per ray stratified between the two crossings, so the shell is
//! covered evenly). The trust region keeps the new shell inside the sampled band. The result
//! is handed to [`verify_shell`]; its counterexamples are added to the samples and the step
//! repeated, and a step that still fails is retried with half the trust region, then with
//! another α, then with half the step in `M_σ`. A quadratic seed (an E1 ellipsoid, whose
//! certificate already gives `V̇ ≤ −α (V − 1)` on a box that contains `{V ≤ γ_b}`) can be
//! lifted into a richer basis ([`lift`]) by putting its matrix into the `e`-block.
//!
//! After the target `M_σ` is reached, the same step at fixed Θ with the bound as the main objective shrinks the
//! bound `1/√t` ([`shrink`]). Nothing here claims anything a verifier did not prove; a budget
//! that ends is "none found", never "none exists".

use std::time::Instant;

use nalgebra::DMatrix;

use crate::certificate::basis::{self, Basis, ShellCandidate};
use crate::certificate::bnb::{verify_shell, BnbOptions, ShellReport, Verdict};
use thiserror::Error;

use crate::lmi::{LmiError, LmiProblem, MatExpr, ScalarVar, SdpSolver, SdpStatus};
use crate::model::{ParamBox, Theta};

/// Bad input or a numerical breakdown of the continuation (an infeasible SDP is not an error: it
/// is recorded in the trace and the step is retried smaller).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SearchError {
    /// An option or argument outside its range.
    #[error("invalid search input: {0}")]
    Input(String),
    /// The SDP was malformed (a bug) or Clarabel could not be set up.
    #[error(transparent)]
    Lmi(#[from] LmiError),
    /// The solver stopped without an answer.
    #[error("the SDP solver failed ({status}) at alpha = {alpha}")]
    Solver {
        /// Clarabel's status.
        status: &'static str,
        /// The α of the failing solve.
        alpha: f64,
    },
}

/// Options of [`continuation`] and [`shrink`].
#[derive(Debug, Clone)]
pub struct ContinuationOptions {
    /// Rays of the sampler.
    pub rays: usize,
    /// Points per ray (stratified between the crossings of the band's two levels).
    pub points_per_ray: usize,
    /// Band extension `β`: samples in `{1 − β ≤ V_prev ≤ γ_b (1 + β)}`.
    pub beta: f64,
    /// Least sampled margin `m` (fraction of α).
    pub margin: f64,
    /// Most sampled margin rewarded by the objective (fraction of α).
    pub margin_cap: f64,
    /// Weight of the bound `t / t_prev` in the objective during the `M_σ` homotopy.
    pub bound_weight: f64,
    /// Initial trust region `ρ` (in the scaled entries `P̃`).
    pub rho: f64,
    /// Smallest trust region tried before the step in `M_σ` is halved.
    pub min_rho: f64,
    /// Initial step `h` in `M_σ`.
    pub step: f64,
    /// Smallest step tried before giving up.
    pub min_step: f64,
    /// Rounds of "add the verifier's counterexamples and re-solve" per trust region.
    pub cex_rounds: usize,
    /// Multipliers of the previous α tried when a step fails (the first is used first).
    pub alpha_factors: Vec<f64>,
    /// Budget of SDP solves for the whole run.
    pub max_solves: usize,
    /// Options of the rigorous verifier.
    pub bnb: BnbOptions,
    /// Guard rows: `V ≤ 1 − β/2` at inner points, `V ≥ γ_b (1 + β/2)` at outer points of the
    /// rays, `e·∇V ≥ 0` at the band samples (the new shell stays where the samples are).
    /// Not used for [`Basis::Quadratic`], whose sublevel sets are ellipsoids already.
    pub guards: bool,
    /// Where the outer guard points sit along each ray, as multiples of the ray's crossing
    /// of `γ_b (1 + β)` (default `[1, 1.3]`).
    pub outer_guard_factors: Vec<f64>,
    /// Also require `e·∇V ≥ 0` at the outer guard points (`V` grows outward beyond the band
    /// too, so the new shell cannot reappear between the outer guards). Default `false`.
    pub outer_monotone: bool,
    /// Points added around each counterexample of the verifier: the corners and face centres
    /// of the boxes `e ± k·δ` (`k = 1 … cex_shells`, `δ_a = cex_spread · r_a`, `r` the
    /// verifier's region), 26 per `k`. Default 0 (only the counterexample itself).
    pub cex_shells: usize,
    /// Relative spread `δ_a / r_a` of the points around a counterexample.
    pub cex_spread: f64,
    /// Cast the sampler's rays (and the guards' `V grows outward`) from the f64 minimizer of
    /// the previous `V` instead of from 0: when the slip moves the sublevel set away from the
    /// origin, `V(0)` approaches 1 and rays from 0 miss much of the band. Default `false`.
    pub rays_from_minimum: bool,
    /// Enter the sampled rows by an active-set loop (the same SDP answer, far fewer rows per
    /// solve; see `solve_step`). `false`: every row in every solve.
    pub active_set: bool,
    /// Predictor of a step in `M_σ` from `m` to `m'`: the previous `V` dilated,
    /// `V(e/λ)` with `λ = (m'/m)^predictor`, is the centre of the trust region and the set
    /// the band is sampled on (`0`: the previous `V` itself). For the linearized error
    /// dynamics the push of the slip is linear in `M_σ` and `V(e/λ)` with `λ = m'/m` is
    /// exactly as good at `m'` as `V` at `m`, so `1` puts the samples where the new shell is
    /// expected. No predictor for [`Basis::Trig`] (no dilation of `sin e3`) nor in [`shrink`].
    /// Default `0` (the committed certificates were found without it); the frontier's lifted
    /// class sets it (`lift_predictor` of the frontier's configuration).
    pub predictor: f64,
    /// Called with every [`StepRecord`] as it is made (development; `None` in the library).
    pub progress: Option<fn(&StepRecord)>,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        ContinuationOptions {
            rays: 1500,
            points_per_ray: 3,
            beta: 0.05,
            margin: 0.02,
            margin_cap: 0.3,
            bound_weight: 0.05,
            rho: 0.05,
            min_rho: 0.005,
            step: 0.01,
            min_step: 0.001,
            cex_rounds: 3,
            alpha_factors: vec![1.0, 0.7, 1.4],
            max_solves: 400,
            bnb: BnbOptions {
                max_cells: 3_000_000,
                max_counterexamples: 64,
                ..BnbOptions::default()
            },
            guards: true,
            outer_guard_factors: vec![1.0, 1.3],
            outer_monotone: false,
            cex_shells: 0,
            cex_spread: 0.01,
            rays_from_minimum: false,
            active_set: true,
            predictor: 0.0,
            progress: None,
        }
    }
}

/// A candidate with the verifier's report proving it.
#[derive(Debug, Clone, PartialEq)]
pub struct Proven {
    /// The candidate (its box is the one proven).
    pub candidate: ShellCandidate,
    /// The verifier's report ([`Verdict::Proven`]).
    pub report: ShellReport,
}

/// One attempted step (data, for the caller to print).
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// `M_σ` of the attempted box.
    pub m_sigma: f64,
    /// α of the attempt.
    pub alpha: f64,
    /// Trust region of the attempt.
    pub rho: f64,
    /// Samples in the SDP.
    pub samples: usize,
    /// SDP status name (`solved`, `primal_infeasible`, …).
    pub sdp: &'static str,
    /// Verifier verdict name (`proven`, `counterexample`, `inconclusive`), if it ran.
    pub verdict: Option<&'static str>,
    /// Verifier cells, if it ran.
    pub cells: u64,
    /// f64 bound `1/√t*` of the candidate, if any.
    pub bound: f64,
    /// Seconds (SDP + verifier).
    pub time_s: f64,
    /// Seconds of the SDP (all active-set rounds).
    pub sdp_s: f64,
    /// Sampled rows in the last SDP solved (of all the rows of the step).
    pub sdp_rows: usize,
    /// SDP solves of the active-set loop.
    pub sdp_rounds: usize,
    /// The verifier's counterexample points of this attempt (added to the samples of the
    /// next solve), empty unless it was refuted.
    pub counterexamples: Vec<[f64; 3]>,
}

impl StepRecord {
    /// An attempt at `m_sigma`, `alpha`, `rho` with `samples` samples whose SDP ended as `sdp`,
    /// before anything else is known: no verifier run (`verdict: None`, 0 cells, bound NaN, no
    /// counterexamples), times, rows and rounds 0 — the record's other fields are set with
    /// struct update syntax where the step knows them.
    fn attempt(m_sigma: f64, alpha: f64, rho: f64, samples: usize, sdp: &'static str) -> Self {
        StepRecord {
            m_sigma,
            alpha,
            rho,
            samples,
            sdp,
            verdict: None,
            cells: 0,
            bound: f64::NAN,
            time_s: 0.0,
            sdp_s: 0.0,
            sdp_rows: 0,
            sdp_rounds: 0,
            counterexamples: Vec::new(),
        }
    }
}

/// What [`continuation`] / [`shrink`] return.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationResult {
    /// The best proven candidate: largest `M_σ` reached (for [`continuation`]) or smallest
    /// bound (for [`shrink`]); the start if nothing better was proven.
    pub best: Proven,
    /// Whether the target was reached.
    pub reached: bool,
    /// Why it stopped, in words.
    pub reason: String,
    /// Every attempt.
    pub trace: Vec<StepRecord>,
    /// SDP solves.
    pub solves: usize,
    /// Wall-clock seconds.
    pub time_s: f64,
}

/// The quadratic candidate `V = eᵀ P₃ e` of an ellipsoid certificate (`P₃`, α, basin level),
/// on the box `pbox`.
pub fn quadratic_seed(
    p3: &[[f64; 3]; 3],
    alpha: f64,
    gamma_b: f64,
    gains: &crate::model::Gains,
    pbox: &ParamBox,
) -> ShellCandidate {
    let mut p = vec![0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            // exact symmetry from the upper triangle
            p[i * 3 + j] = p3[i.min(j)][i.max(j)];
        }
    }
    ShellCandidate {
        basis: Basis::Quadratic,
        p,
        alpha,
        gamma_b,
        gains: *gains,
        pbox: *pbox,
    }
}

/// The quadratic seed from the E1 ellipsoid certificate of `pbox`
/// ([`crate::certificate::ellipsoid::certify_ellipsoid`] with embedding E1; its exactly
/// verified `V̇ ≤ −α (V − 1)` holds on a box containing `{V ≤ γ_basin}`). `Ok(None)` when E1
/// certifies nothing on this box (or gives no finite basin level).
pub fn e1_seed(
    gains: &crate::model::Gains,
    pbox: &ParamBox,
) -> Result<Option<ShellCandidate>, SearchError> {
    use crate::certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome};
    use crate::certificate::format::{Claims, Level};
    let cfg = EllipsoidConfig {
        embedding: crate::embedding::Embedding::E1,
        ..EllipsoidConfig::default()
    };
    let out =
        certify_ellipsoid(gains, pbox, &cfg).map_err(|e| SearchError::Input(e.to_string()))?;
    let EllipsoidOutcome::Certified(cert) = out else {
        return Ok(None);
    };
    let Claims::Ellipsoid(cl) = &cert.claims else {
        return Ok(None);
    };
    let Level::Value(gamma) = cl.basin_gamma else {
        return Ok(None);
    };
    if gamma.is_nan() || gamma <= 1.0 {
        return Ok(None);
    }
    Ok(Some(quadratic_seed(&cl.p, cl.alpha, gamma, gains, pbox)))
}

/// The same `V` in a richer basis: the quadratic matrix goes into the `e`-block
/// ([`Basis::linear_indices`]), zeros elsewhere. From [`Basis::Quadratic`] into a basis
/// that contains `e` linearly (for [`Basis::Trig`] `e3` would become `sin e3`: a different V),
/// and from [`Basis::Quartic`] into [`Basis::Sextic`] (whose `z` begins with the quartic's:
/// the quartic's matrix is the leading block).
pub fn lift(cand: &ShellCandidate, to: Basis) -> Result<ShellCandidate, SearchError> {
    if cand.basis == Basis::Quartic && to == Basis::Sextic {
        let (m, n) = (cand.basis.dim(), to.dim());
        let mut p = vec![0.0; n * n];
        for i in 0..m {
            p[i * n..i * n + m].copy_from_slice(&cand.p[i * m..(i + 1) * m]);
        }
        return Ok(ShellCandidate {
            basis: to,
            p,
            ..cand.clone()
        });
    }
    if cand.basis != Basis::Quadratic || !to.contains_e_linearly() {
        return Err(SearchError::Input(format!(
            "cannot lift a {} candidate into the {} basis",
            cand.basis.name(),
            to.name()
        )));
    }
    let n = to.dim();
    let l = to.linear_indices();
    let mut p = vec![0.0; n * n];
    for a in 0..3 {
        for b in 0..3 {
            p[l[a] * n + l[b]] = cand.p[a * 3 + b];
        }
    }
    Ok(ShellCandidate {
        basis: to,
        p,
        ..cand.clone()
    })
}

/// `V(e/λ)` (the sublevel sets scaled by `λ`), the same α, γ_b and box; `None` for a basis
/// without polynomial degrees ([`Basis::degrees`]) or a `λ` that is not finite and positive.
pub fn dilate(cand: &ShellCandidate, lambda: f64) -> Option<ShellCandidate> {
    if !(lambda.is_finite() && lambda > 0.0) {
        return None;
    }
    let d = cand.basis.degrees()?;
    let n = d.len();
    let mut p = cand.p.clone();
    for i in 0..n {
        for j in 0..n {
            p[i * n + j] *= lambda.powi(-(d[i] + d[j]));
        }
    }
    Some(ShellCandidate { p, ..cand.clone() })
}

/// Runs the verifier on `cand`; `Ok(Some)` when proven.
pub fn prove(cand: &ShellCandidate, opts: &BnbOptions) -> Result<Option<Proven>, SearchError> {
    let report = verify_shell(cand, opts).map_err(|e| SearchError::Input(e.to_string()))?;
    Ok(matches!(report.verdict, Verdict::Proven).then(|| Proven {
        candidate: cand.clone(),
        report,
    }))
}

fn with_m_sigma(pbox: &ParamBox, m_sigma: f64) -> Result<ParamBox, SearchError> {
    pbox.with_m_sigma(m_sigma)
        .map_err(|e| SearchError::Input(e.to_string()))
}

/// The homotopy in `M_σ` from a proven candidate towards `target_m_sigma` (module docs).
/// Returns the proven candidate with the largest `M_σ` reached. `Err` for bad input, never for
/// "not found"; a solver breakdown (numerical trouble) on one SDP ends that attempt — it is
/// recorded in the trace under Clarabel's status name and the step is retried smaller, never
/// read as infeasibility.
pub fn continuation(
    start: &Proven,
    target_m_sigma: f64,
    opts: &ContinuationOptions,
) -> Result<ContinuationResult, SearchError> {
    let t0 = Instant::now();
    let mut best = start.clone();
    let mut trace = Vec::new();
    let mut solves = 0usize;
    let mut h = opts.step;
    let mut reason = String::new();
    while best.candidate.pbox.m_sigma() < target_m_sigma {
        // the budget first: a step cut short by it halves h too, and is no failed step
        if solves >= opts.max_solves {
            reason = format!("budget of {} SDP solves spent", opts.max_solves);
            break;
        }
        if h < opts.min_step {
            reason = format!(
                "step in M_σ below {} at M_σ = {}",
                opts.min_step,
                best.candidate.pbox.m_sigma()
            );
            break;
        }
        let s = (best.candidate.pbox.m_sigma() + h).min(target_m_sigma);
        let pbox = with_m_sigma(&best.candidate.pbox, s)?;
        match step(
            &best,
            &pbox,
            opts.bound_weight,
            opts,
            &mut trace,
            &mut solves,
        )? {
            StepEnd::Proven(p) => {
                best = *p;
                h *= 1.5;
            }
            StepEnd::Failed => h *= 0.5,
            StepEnd::NoSamples(why) => {
                reason = why;
                break;
            }
        }
    }
    let reached = best.candidate.pbox.m_sigma() >= target_m_sigma;
    if reached {
        reason = "target reached".into();
    }
    Ok(ContinuationResult {
        best,
        reached,
        reason,
        trace,
        solves,
        time_s: t0.elapsed().as_secs_f64(),
    })
}

/// Weight of `t / t_prev` in [`shrink`]: the bound dominates the margin term.
const SHRINK_WEIGHT: f64 = 100.0;

/// At fixed Θ, repeats the step with the bound as objective (`w_t` = [`SHRINK_WEIGHT`]) while it proves a
/// smaller `1/√t*`, at most `rounds` accepted steps; returns the proven candidate with the
/// smallest bound (the start when no step made it smaller). `reached` is true when the bound is at most `target_bound`.
pub fn shrink(
    start: &Proven,
    target_bound: f64,
    rounds: usize,
    opts: &ContinuationOptions,
) -> Result<ContinuationResult, SearchError> {
    let t0 = Instant::now();
    let mut best = start.clone();
    let mut trace = Vec::new();
    let mut solves = 0usize;
    let mut reason = format!("{rounds} rounds done");
    let mut bound = lin_bound(&best.candidate);
    for _ in 0..rounds {
        if bound <= target_bound {
            reason = format!("bound {bound} ≤ target {target_bound}");
            break;
        }
        if solves >= opts.max_solves {
            reason = format!("budget of {} SDP solves spent", opts.max_solves);
            break;
        }
        let pbox = best.candidate.pbox;
        match step(&best, &pbox, SHRINK_WEIGHT, opts, &mut trace, &mut solves)? {
            StepEnd::NoSamples(why) => {
                reason = why;
                break;
            }
            StepEnd::Proven(p) => {
                let b = lin_bound(&p.candidate);
                let gain = bound - b;
                // a proven step whose bound is larger is not kept (the objective trades the
                // bound against the margin: measured, a quadratic round on II's box went
                // from 0.614 to 0.658 with a wide band)
                if gain > 0.0 {
                    best = *p;
                    bound = b;
                }
                if gain < 1e-4 * bound {
                    reason = "the bound stopped improving".into();
                    break;
                }
            }
            StepEnd::Failed => {
                reason = "no further step proven".into();
                break;
            }
        }
    }
    let reached = bound <= target_bound;
    Ok(ContinuationResult {
        best,
        reached,
        reason,
        trace,
        solves,
        time_s: t0.elapsed().as_secs_f64(),
    })
}

/// How one [`step`] ended (outcomes; `Err` is for bad input and breakdowns).
enum StepEnd {
    /// The step's candidate, proven (boxed: the other outcomes are small).
    Proven(Box<Proven>),
    /// Nothing proven (every trust region and α tried, or the budget ran out).
    Failed,
    /// The sampler found no point of the band: the walk cannot go on from this `V` (the
    /// reason says why; e.g. rays cast from 0 once `V(0) ≥ 1 − β`).
    NoSamples(String),
}

/// One step from `prev` to the box `pbox`: trust regions from `opts.rho` down to
/// `opts.min_rho`, α factors, counterexample rounds.
fn step(
    prev: &Proven,
    pbox: &ParamBox,
    bound_weight: f64,
    opts: &ContinuationOptions,
    trace: &mut Vec<StepRecord>,
    solves: &mut usize,
) -> Result<StepEnd, SearchError> {
    // the predictor (the option's page): the dilated previous V centres the step
    let m_prev = prev.candidate.pbox.m_sigma();
    let predicted = (opts.predictor != 0.0 && pbox.m_sigma() > m_prev && m_prev > 0.0)
        .then(|| {
            dilate(
                &prev.candidate,
                (pbox.m_sigma() / m_prev).powf(opts.predictor),
            )
        })
        .flatten();
    let pc = predicted.as_ref().unwrap_or(&prev.candidate);
    let band = band_samples(pc, opts);
    let base = band.shell.clone();
    if base.is_empty() {
        let o = band.centre;
        return Ok(StepEnd::NoSamples(format!(
            "no sample of the band {{{} ≤ V ≤ {}}} on rays from ({}, {}, {}), where V = {} \
             (rays start inside the band once V there is ≥ 1 − β; \
             rays_from_minimum casts them from V's minimizer)",
            1.0 - opts.beta,
            pc.gamma_b * (1.0 + opts.beta),
            o[0],
            o[1],
            o[2],
            pc.v(&o)
        )));
    }
    let t_prev = lin_t(pc).unwrap_or(1.0);
    for &af in &opts.alpha_factors {
        let alpha = pc.alpha * af;
        let mut rho = opts.rho;
        'rho: while rho >= opts.min_rho {
            let mut pts = base.clone();
            for _ in 0..opts.cex_rounds.max(1) {
                if *solves >= opts.max_solves {
                    return Ok(StepEnd::Failed);
                }
                let ts = Instant::now();
                *solves += 1;
                let attempt = |sdp| StepRecord::attempt(pbox.m_sigma(), alpha, rho, pts.len(), sdp);
                let sdp = solve_step(
                    pc,
                    pbox,
                    alpha,
                    rho,
                    bound_weight,
                    t_prev,
                    &pts,
                    &band,
                    opts,
                );
                let sdp = match sdp {
                    Ok(x) => x,
                    // a solver breakdown on one SDP ends this attempt (recorded, never read as
                    // infeasibility); the search goes on with a smaller trust region
                    Err(SearchError::Solver { status, .. }) => {
                        record(
                            opts,
                            trace,
                            StepRecord {
                                time_s: ts.elapsed().as_secs_f64(),
                                sdp_s: ts.elapsed().as_secs_f64(),
                                ..attempt(status)
                            },
                        );
                        break;
                    }
                    Err(e) => return Err(e),
                };
                let sdp_s = ts.elapsed().as_secs_f64();
                let Some(p) = sdp.p else {
                    record(
                        opts,
                        trace,
                        StepRecord {
                            time_s: ts.elapsed().as_secs_f64(),
                            sdp_s,
                            sdp_rows: sdp.rows_used,
                            sdp_rounds: sdp.rounds,
                            ..attempt(sdp.status)
                        },
                    );
                    // a smaller trust region is a subset: infeasible too
                    break 'rho;
                };
                // verify checks P ⪰ 0 exactly: prove (and later export) an exactly PSD P
                let Some(p) = super::export::exactly_psd(&p, pc.basis.dim()) else {
                    record(
                        opts,
                        trace,
                        StepRecord {
                            time_s: ts.elapsed().as_secs_f64(),
                            sdp_s,
                            sdp_rows: sdp.rows_used,
                            sdp_rounds: sdp.rounds,
                            ..attempt("solved_not_psd")
                        },
                    );
                    break;
                };
                let cand = ShellCandidate {
                    basis: pc.basis,
                    p,
                    alpha,
                    gamma_b: pc.gamma_b,
                    gains: pc.gains,
                    pbox: *pbox,
                };
                let report = verify_shell(&cand, &opts.bnb)
                    .map_err(|e| SearchError::Input(e.to_string()))?;
                record(
                    opts,
                    trace,
                    StepRecord {
                        verdict: Some(report.verdict.name()),
                        cells: report.cells,
                        bound: lin_bound(&cand),
                        time_s: ts.elapsed().as_secs_f64(),
                        sdp_s,
                        sdp_rows: sdp.rows_used,
                        sdp_rounds: sdp.rounds,
                        counterexamples: report.counterexamples.iter().map(|c| c.e).collect(),
                        ..attempt(sdp.status)
                    },
                );
                match report.verdict {
                    Verdict::Proven => {
                        return Ok(StepEnd::Proven(Box::new(Proven {
                            candidate: cand,
                            report,
                        })))
                    }
                    Verdict::Counterexample(_) => {
                        pts.extend(report.counterexamples.iter().map(|c| c.e));
                        if let (Some(r), true) = (report.region, opts.cex_shells > 0) {
                            for c in &report.counterexamples {
                                pts.extend(neighbours(&c.e, &r, opts));
                            }
                        }
                    }
                    Verdict::Inconclusive(_) => break,
                }
            }
            rho *= 0.5;
        }
    }
    Ok(StepEnd::Failed)
}

/// The points around a counterexample `e` ([`ContinuationOptions::cex_shells`]).
fn neighbours(e: &[f64; 3], r: &[f64; 3], opts: &ContinuationOptions) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(26 * opts.cex_shells);
    for k in 1..=opts.cex_shells {
        let d = r.map(|ra| k as f64 * opts.cex_spread * ra);
        for u in 0..27 {
            if u == 13 {
                continue;
            }
            let o = [u / 9, (u / 3) % 3, u % 3].map(|x| x as f64 - 1.0);
            out.push([0, 1, 2].map(|a| (e[a] + o[a] * d[a]).clamp(-r[a], r[a])));
        }
    }
    out
}

fn record(opts: &ContinuationOptions, trace: &mut Vec<StepRecord>, r: StepRecord) {
    if let Some(f) = opts.progress {
        f(&r);
    }
    trace.push(r);
}

struct StepSdp {
    status: &'static str,
    p: Option<Vec<f64>>,
    /// The optimal objective (when solved; read by the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    objective: f64,
    /// Sampled rows in the last SDP solved (all rows without the active set).
    rows_used: usize,
    /// SDP solves of the active-set loop.
    rounds: usize,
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

/// The SDP of the module docs. With `opts.active_set` the sampled rows enter by an active-set
/// loop: solve with the rows nearest to active under `prev` plus an even cover, check every
/// row in f64 at the solution, add the violated ones, re-solve; the answer is the full-row
/// SDP's (a relaxation whose optimum satisfies every row is optimal for all of them; an
/// infeasible relaxation means an infeasible full problem).
#[allow(clippy::too_many_arguments)]
fn solve_step(
    prev: &ShellCandidate,
    pbox: &ParamBox,
    alpha: f64,
    rho: f64,
    bound_weight: f64,
    t_prev: f64,
    pts: &[[f64; 3]],
    band: &Band,
    opts: &ContinuationOptions,
) -> Result<StepSdp, SearchError> {
    let basis = prev.basis;
    let n = basis.dim();
    let m = n * (n + 1) / 2;
    let zs: Vec<Vec<f64>> = pts.iter().map(|e| basis.eval(e)).collect();
    // P = S P̃ S, S = diag(s), s_i = 1/rms(z_i) over the samples
    let s: Vec<f64> = (0..n)
        .map(|i| {
            let ms = zs.iter().map(|z| z[i] * z[i]).sum::<f64>() / zs.len() as f64;
            if ms > 0.0 {
                1.0 / ms.sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let pairs: Vec<(usize, usize)> = (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect();
    let mut rows = Rows::new(m);
    let mut a = vec![0.0; m];
    // guards: the new shell stays inside the sampled band along each ray, V grows outward
    if opts.guards && basis != Basis::Quadratic {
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
        let lo = 1.0 - opts.beta / 2.0;
        let hi = prev.gamma_b * (1.0 + opts.beta / 2.0);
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
        let monotone: Vec<&[f64; 3]> = if opts.outer_monotone {
            pts.iter().chain(&band.outer).collect()
        } else {
            pts.iter().collect()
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
    let corners = distinct_corners(pbox);
    for e in pts {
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
    let total = rows.len();
    let prev_scaled: Vec<f64> = pairs
        .iter()
        .map(|&(i, j)| prev.p[i * n + j] / (s[i] * s[j]))
        .collect();
    // the rows of the first solve
    let mut active: Vec<usize> = if opts.active_set && total > ACTIVE_INITIAL + ACTIVE_COVER {
        let mut order: Vec<(f64, usize)> = (0..total)
            .map(|k| (rows.slack(k, &prev_scaled, opts.margin), k))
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
    };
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
        prob.linear_geq(-opts.margin, &[(marg, 1.0)]);
        prob.linear_geq(opts.margin_cap, &[(marg, -1.0)]);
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
        let status = match out.status {
            SdpStatus::Solved { .. } => "solved",
            SdpStatus::PrimalInfeasible { .. } => "primal_infeasible",
            SdpStatus::DualInfeasible { .. } => "dual_infeasible",
            SdpStatus::NumericalTrouble { reason } => {
                return Err(SearchError::Solver {
                    status: reason,
                    alpha,
                })
            }
        };
        if status != "solved" {
            // a relaxation of the full problem is infeasible: so is the full problem
            return Ok(StepSdp {
                status,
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
            status,
            p: Some(p),
            objective: out.objective,
            rows_used: active.len(),
            rounds,
        });
    }
}

fn distinct_corners(pbox: &ParamBox) -> Vec<Theta> {
    let mut out: Vec<Theta> = Vec::new();
    for th in pbox.corners() {
        if !out.contains(&th) {
            out.push(th);
        }
    }
    out
}

/// `t* = max{t : P − t E_lin ⪰ 0}` (f64 eigenvalue bisection), `None` if no `t > 0`.
fn lin_t(c: &ShellCandidate) -> Option<f64> {
    let n = c.basis.dim();
    let p = DMatrix::from_row_slice(n, n, &c.p);
    let idx = c.basis.linear_indices();
    let scale = p.abs().max().max(f64::MIN_POSITIVE);
    let ok = |t: f64| {
        let mut m = p.clone();
        for &i in &idx {
            m[(i, i)] -= t;
        }
        m.symmetric_eigenvalues().min() >= -1e-12 * scale
    };
    let mut hi = idx.iter().map(|&i| p[(i, i)]).fold(f64::INFINITY, f64::min);
    if hi.is_nan() || hi <= 0.0 || !ok(0.0) {
        return None;
    }
    if ok(hi) {
        return Some(hi);
    }
    let mut lo = 0.0;
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if ok(m) {
            lo = m;
        } else {
            hi = m;
        }
    }
    (lo > 0.0).then_some(lo)
}

/// `1/√t*` (f64; `∞` without a `t* > 0`): the ball containing `{V ≤ 1}` for bases that
/// contain `e` linearly. Sound bounds come from [`crate::certificate::bnb::sublevel_bounds`].
pub fn lin_bound(c: &ShellCandidate) -> f64 {
    lin_t(c).map_or(f64::INFINITY, |t| 1.0 / t.sqrt())
}

/// Deterministic samples of `{1 − β ≤ V ≤ γ_b (1 + β)}` of `c` along rays from 0: directions
/// from a Fibonacci sphere scaled by the set's extent along the axes, `points_per_ray`
/// stratified points between the first crossing of `1 − β` and of `γ_b (1 + β)`.
pub fn band_samples(c: &ShellCandidate, opts: &ContinuationOptions) -> Band {
    let lo = 1.0 - opts.beta;
    let hi = c.gamma_b * (1.0 + opts.beta);
    let v = |e: &[f64; 3]| basis::v_value(c.basis, &c.p, e);
    let mut band = Band::default();
    let o = if opts.rays_from_minimum {
        v_minimizer(c)
    } else {
        [0.0; 3]
    };
    band.centre = o;
    if v(&o) >= lo {
        return band;
    }
    // first crossing of `level` along u from o (march, then bisect)
    let cross = |u: &[f64; 3], level: f64| -> Option<f64> {
        let at = |s: f64| [o[0] + s * u[0], o[1] + s * u[1], o[2] + s * u[2]];
        let (mut a, mut h) = (0.0, 1e-3);
        while a < 20.0 {
            let b = a + h;
            if v(&at(b)) > level {
                let (mut l, mut r) = (a, b);
                for _ in 0..40 {
                    let m = 0.5 * (l + r);
                    if v(&at(m)) > level {
                        r = m;
                    } else {
                        l = m;
                    }
                }
                return Some(0.5 * (l + r));
            }
            a = b;
            h = (h * 1.1).min(0.02);
        }
        None
    };
    let mut ext = [0.0f64; 3];
    for a in 0..3 {
        for sg in [-1.0, 1.0] {
            let mut u = [0.0; 3];
            u[a] = sg;
            ext[a] = ext[a].max(cross(&u, hi).unwrap_or(1.0));
        }
    }
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let k = opts.points_per_ray.max(1);
    let out = &mut band.shell;
    for i in 0..opts.rays {
        let y = 1.0 - 2.0 * (i as f64 + 0.5) / opts.rays as f64;
        let rad = (1.0 - y * y).sqrt();
        let th = golden * i as f64;
        let d = [rad * th.cos() * ext[0], y * ext[1], rad * th.sin() * ext[2]];
        let at = |s: f64| [o[0] + s * d[0], o[1] + s * d[1], o[2] + s * d[2]];
        let (Some(s0), Some(s1)) = (cross(&d, lo), cross(&d, hi)) else {
            continue;
        };
        // stratified, with a per-ray offset from the golden ratio
        let off = (i as f64 * 0.618_033_988_749_895).fract();
        for j in 0..k {
            let f = (j as f64 + off) / k as f64;
            let s = s0 + (s1 - s0) * f;
            out.push(at(s));
        }
        // the exact crossings too (the shell's faces)
        if k >= 2 {
            out.push(at(s0));
            out.push(at(s1));
        }
        for f in [0.5, 1.0] {
            band.inner.push(at(f * s0));
        }
        for &f in &opts.outer_guard_factors {
            band.outer.push(at(f * s1));
        }
    }
    band
}

/// Samples of a band ([`band_samples`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Band {
    /// Points of the extended shell `{1 − β ≤ V_prev ≤ γ_b (1 + β)}`.
    pub shell: Vec<[f64; 3]>,
    /// Points with `V_prev ≤ 1 − β` (on the inner crossing and half-way to 0).
    pub inner: Vec<[f64; 3]>,
    /// Points with `V_prev ≥ γ_b (1 + β)` (at [`ContinuationOptions::outer_guard_factors`]
    /// times the outer crossing).
    pub outer: Vec<[f64; 3]>,
    /// Where the rays start (0, or the minimizer of `V_prev` with
    /// [`ContinuationOptions::rays_from_minimum`]).
    pub centre: [f64; 3],
}

/// An f64 minimizer of `V` (damped Newton from 0, each step accepted only if `V` decreases;
/// a proposal for the sampler, not a claim).
fn v_minimizer(c: &ShellCandidate) -> [f64; 3] {
    use nalgebra::{Matrix3, Vector3};
    let v = |e: &[f64; 3]| basis::v_value(c.basis, &c.p, e);
    let mut x = [0.0; 3];
    let mut vx = v(&x);
    for _ in 0..60 {
        let (_, g, h) = basis::v_hessian(c.basis, &c.p, &x);
        let hm = Matrix3::from_fn(|i, j| h[i][j]);
        let gv = Vector3::new(g[0], g[1], g[2]);
        let scale = hm.diagonal().abs().max().max(1e-12);
        let mut lam = 0.0;
        let mut moved = false;
        for _ in 0..40 {
            let m = hm + Matrix3::identity() * lam;
            if let Some(d) = m.cholesky().map(|ch| ch.solve(&(-gv))) {
                let xn = [x[0] + d[0], x[1] + d[1], x[2] + d[2]];
                let vn = v(&xn);
                if vn.is_finite() && vn < vx {
                    moved = (vx - vn) > 1e-15 * vx.abs().max(1.0);
                    x = xn;
                    vx = vn;
                    break;
                }
            }
            lam = if lam == 0.0 { 1e-6 * scale } else { lam * 4.0 };
        }
        if !moved {
            break;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Gains;

    /// The committed E1 ellipsoid certificate on the straight 0.6 m/s line, M_σ = 0.05.
    fn e1_seed() -> ShellCandidate {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/certificates/e1-both-straight-v0.6-msigma0.05.json"
        );
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let c = doc["certificates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["method"] == "ellipsoid")
            .unwrap();
        let mut p3 = [[0.0; 3]; 3];
        for (i, row) in p3.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = c["p"][i][j].as_f64().unwrap();
            }
        }
        let pbox = ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap();
        quadratic_seed(
            &p3,
            c["alpha"].as_f64().unwrap(),
            c["basin_gamma"].as_f64().unwrap(),
            &Gains::PAPER,
            &pbox,
        )
    }

    fn coarse() -> ContinuationOptions {
        ContinuationOptions {
            rays: 400,
            points_per_ray: 3,
            max_solves: 12,
            ..ContinuationOptions::default()
        }
    }

    #[test]
    fn a_dilated_v_is_v_of_the_scaled_error() {
        let q = lift(&e1_seed(), Basis::Quartic).unwrap();
        // a generic quartic: every entry nonzero, so every degree pair is exercised
        let n = q.basis.dim();
        let mut c = q.clone();
        for i in 0..n {
            for j in 0..n {
                c.p[i * n + j] +=
                    0.01 * (1.0 + ((i + j) % 3) as f64) + if i == j { 1.0 } else { 0.0 };
            }
        }
        let lam = 1.37;
        let d = dilate(&c, lam).unwrap();
        for e in [[0.1, -0.05, 0.3], [-0.2, 0.07, -0.4], [0.0, 0.0, 0.0]] {
            let s = [e[0] / lam, e[1] / lam, e[2] / lam];
            let (a, b) = (
                basis::v_value(d.basis, &d.p, &e),
                basis::v_value(c.basis, &c.p, &s),
            );
            assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
        }
        // the quadratic: P / λ²; no dilation of the trig basis
        let s = e1_seed();
        assert_eq!(dilate(&s, 2.0).unwrap().p[0], s.p[0] / 4.0);
        assert!(dilate(
            &ShellCandidate {
                basis: Basis::Trig,
                p: vec![0.0; 49],
                ..s.clone()
            },
            2.0
        )
        .is_none());
        assert!(dilate(&s, 0.0).is_none());
    }

    /// `V = (e − c)ᵀ Q (e − c) + v_min` written in the quartic basis (constant and linear
    /// blocks only): its minimizer is `c`, its minimum `v_min`.
    fn shifted_quadratic(c: [f64; 3], v_min: f64) -> ShellCandidate {
        let q = [[40.0, 3.0, 0.5], [3.0, 30.0, -1.0], [0.5, -1.0, 4.0]];
        let n = Basis::Quartic.dim();
        let mut p = vec![0.0; n * n];
        let qc: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| q[i][j] * c[j]).sum())
            .collect();
        p[0] = (0..3).map(|i| c[i] * qc[i]).sum::<f64>() + v_min;
        for i in 0..3 {
            p[i + 1] = -qc[i];
            p[(i + 1) * n] = -qc[i];
            for j in 0..3 {
                p[(i + 1) * n + j + 1] = q[i][j];
            }
        }
        ShellCandidate {
            basis: Basis::Quartic,
            p,
            alpha: 0.1,
            gamma_b: 1.2,
            gains: Gains::PAPER,
            pbox: ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap(),
        }
    }

    #[test]
    fn a_quartic_lifted_into_the_sextic_is_the_same_v() {
        let mut q = lift(&e1_seed(), Basis::Quartic).unwrap();
        for (k, x) in q.p.iter_mut().enumerate() {
            let (i, j) = (k / 10, k % 10);
            *x += 0.01 * (1.0 + ((i + j) % 4) as f64);
        }
        let s = lift(&q, Basis::Sextic).unwrap();
        assert_eq!(s.basis, Basis::Sextic);
        for e in [[0.1, -0.05, 0.3], [-0.2, 0.07, -0.4], [0.0, 0.0, 0.0]] {
            let (a, b) = (q.v(&e), s.v(&e));
            assert!((a - b).abs() <= 1e-14 * (1.0 + a.abs()), "{a} vs {b}");
        }
        // only quadratic -> richer and quartic -> sextic
        assert!(lift(&s, Basis::Quartic).is_err());
        assert!(lift(&q, Basis::Lifted).is_err());
        // the sextic dilates like a polynomial: the cubic entries by λ^(3 + deg)
        let d = dilate(&s, 2.0).unwrap();
        let e = [0.3, -0.1, 0.5];
        let half = [0.15, -0.05, 0.25];
        assert!((d.v(&e) - s.v(&half)).abs() <= 1e-13);
    }

    #[test]
    fn the_minimizer_of_a_shifted_quadratic_is_its_centre() {
        let c = [-0.05, 0.03, 0.2];
        let x = v_minimizer(&shifted_quadratic(c, 0.4));
        for a in 0..3 {
            assert!((x[a] - c[a]).abs() < 1e-9, "{x:?} vs {c:?}");
        }
    }

    #[test]
    fn rays_from_the_minimum_sample_a_band_that_misses_the_origin() {
        // V(0) = 1.25 > 1 − β: rays from 0 find no band; from the minimizer they do, and
        // every sample lies where it is said to
        let cand = shifted_quadratic([-0.15, 0.1, 0.3], 0.3);
        let opts = ContinuationOptions {
            rays: 200,
            ..ContinuationOptions::default()
        };
        assert!(cand.v(&[0.0; 3]) > 1.0 - opts.beta);
        assert!(band_samples(&cand, &opts).shell.is_empty());
        let o = ContinuationOptions {
            rays_from_minimum: true,
            outer_guard_factors: vec![1.0, 1.2, 1.5],
            ..opts
        };
        let band = band_samples(&cand, &o);
        assert!((band.centre[0] + 0.15).abs() < 1e-9);
        assert!(band.shell.len() >= 3 * 200);
        let (lo, hi) = (1.0 - o.beta, cand.gamma_b * (1.0 + o.beta));
        for e in &band.shell {
            let v = cand.v(e);
            assert!(v >= lo - 1e-6 && v <= hi + 1e-6, "V = {v}");
        }
        for e in &band.inner {
            assert!(cand.v(e) <= lo + 1e-6);
        }
        assert_eq!(band.outer.len(), 3 * band.inner.len() / 2);
        for e in &band.outer {
            assert!(cand.v(e) >= hi - 1e-6);
        }
    }

    #[test]
    fn the_points_around_a_counterexample_are_26_per_shell_inside_r() {
        let opts = ContinuationOptions {
            cex_shells: 2,
            cex_spread: 0.1,
            ..ContinuationOptions::default()
        };
        let r = [1.0, 2.0, 4.0];
        let e = [0.95, 0.0, -1.0];
        let pts = neighbours(&e, &r, &opts);
        assert_eq!(pts.len(), 52);
        assert!(!pts.contains(&e));
        // the first shell: offsets ±0.1 r (clamped to R at e1 = 1)
        assert!(pts.contains(&[0.85, -0.2, -1.4]));
        assert!(pts.contains(&[1.0, 0.2, -0.6]));
        assert!(pts.contains(&[0.75, 0.4, -1.8]));
        for p in &pts {
            for a in 0..3 {
                assert!(p[a].abs() <= r[a]);
            }
        }
    }

    #[test]
    fn the_committed_e1_ellipsoid_is_a_proven_shell_candidate() {
        let seed = e1_seed();
        let p = prove(&seed, &coarse().bnb)
            .unwrap()
            .expect("E1 seed proven");
        assert!(p.report.margin <= 0.0);
        assert!(p.report.region.is_some());
    }

    /// A proven `V` whose value at 0 lies inside the sampling band leaves rays from 0 no band
    /// to sample: the walk ends with that reason (an outcome), not an input error (exit 2 in
    /// the CLI); from `V`'s minimizer the same step samples.
    #[test]
    fn a_band_without_samples_ends_the_walk_with_its_reason() {
        use crate::certificate::format::CertificateFile;
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/certificates/shell-quartic-paper-box-msigma0.04838.json"
        ))
        .unwrap();
        let f = CertificateFile::from_json(&text).unwrap();
        let cand = ShellCandidate::from_certificate(&f.certificates[0]).unwrap();
        let v0 = cand.v(&[0.0; 3]);
        assert!(v0 > 0.9 && v0 < 1.0, "V(0) = {v0}");
        let start = prove(&cand, &coarse().bnb)
            .unwrap()
            .expect("the committed file is proven");
        let opts = ContinuationOptions {
            beta: 0.1,
            ..coarse()
        };
        let res = continuation(&start, 0.05, &opts).unwrap();
        assert!(!res.reached);
        assert_eq!(res.solves, 0);
        assert!(
            res.reason.contains("no sample of the band"),
            "{}",
            res.reason
        );
        assert!(!band_samples(
            &cand,
            &ContinuationOptions {
                rays_from_minimum: true,
                ..opts
            }
        )
        .shell
        .is_empty());
    }

    /// A walk that spends its budget says so, even when the cut-short step also took the step
    /// below its floor (here every failed step does: `min_step = step`).
    #[test]
    fn a_spent_budget_is_reported_as_the_budget() {
        let start = prove(&e1_seed(), &coarse().bnb).unwrap().unwrap();
        let opts = ContinuationOptions {
            max_solves: 1,
            step: 0.05,
            min_step: 0.05,
            ..coarse()
        };
        let res = continuation(&start, 0.5, &opts).unwrap();
        assert!(!res.reached);
        assert_eq!(res.solves, 1);
        assert!(
            res.reason.contains("budget of 1 SDP solves"),
            "{}",
            res.reason
        );
    }

    #[test]
    fn one_homotopy_step_on_the_line_is_proven() {
        let start = prove(&e1_seed(), &coarse().bnb).unwrap().unwrap();
        let res = continuation(&start, 0.06, &coarse()).unwrap();
        assert!(res.reached, "{}: {:?}", res.reason, res.trace);
        assert_eq!(res.best.candidate.pbox.m_sigma(), 0.06);
        assert!(matches!(res.best.report.verdict, Verdict::Proven));
        // and the verifier agrees when re-run from scratch
        let again = verify_shell(&res.best.candidate, &coarse().bnb).unwrap();
        assert!(matches!(again.verdict, Verdict::Proven));
    }

    /// Both ways of solving one step SDP on the same data: `(active-set, all rows, rows)`.
    fn both_ways(m_sigma: f64, margin: f64) -> (StepSdp, StepSdp, usize) {
        let seed = e1_seed();
        let opts = ContinuationOptions { margin, ..coarse() };
        let band = band_samples(&seed, &opts);
        let pbox = with_m_sigma(&seed.pbox, m_sigma).unwrap();
        let t_prev = lin_t(&seed).unwrap();
        let solve = |active_set: bool| {
            let o = ContinuationOptions {
                active_set,
                ..opts.clone()
            };
            solve_step(
                &seed,
                &pbox,
                seed.alpha,
                o.rho,
                o.bound_weight,
                t_prev,
                &band.shell,
                &band,
                &o,
            )
            .unwrap()
        };
        // ψ rows: every sample at both distinct corners of the straight box
        (solve(true), solve(false), 2 * band.shell.len())
    }

    #[test]
    fn the_active_set_loop_gives_the_full_row_sdp_answer() {
        let (act, full, rows) = both_ways(0.06, coarse().margin);
        assert_eq!((act.status, full.status), ("solved", "solved"));
        assert_eq!(full.rows_used, rows);
        assert_eq!(full.rounds, 1);
        // far fewer rows, possibly several rounds, the same optimum
        assert!(act.rows_used < rows, "{} of {rows}", act.rows_used);
        let (a, f) = (act.objective, full.objective);
        assert!((a - f).abs() <= 1e-6 * (1.0 + f.abs()), "{a} vs {f}");
        let (pa, pf) = (act.p.unwrap(), full.p.unwrap());
        let scale = pf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diff = pa
            .iter()
            .zip(&pf)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(diff <= 1e-3 * scale, "P differs by {diff} (scale {scale})");
        // an infeasible twin: a margin of 29% of α on a box three times wider
        let (act, full, _) = both_ways(0.15, 0.29);
        assert_eq!(full.status, "primal_infeasible");
        assert_eq!(act.status, full.status);
    }

    /// A proven shrink step can end with a larger ball bound (its objective trades the bound
    /// against the margin; with a wide band the quadratic's does on the committed 0.08
    /// certificate): it is not kept.
    #[test]
    fn shrink_never_returns_a_larger_bound_than_its_start() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/certificates/shell-quadratic-straight-v0.6-msigma0.08.json"
        );
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let mut p3 = [[0.0; 3]; 3];
        for (i, row) in p3.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = doc["p"][i][j].as_f64().unwrap();
            }
        }
        let seed = quadratic_seed(
            &p3,
            doc["alpha"].as_f64().unwrap(),
            doc["gamma_b"].as_f64().unwrap(),
            &Gains::PAPER,
            &ParamBox::new(0.6, 0.6, 0.0, 0.08).unwrap(),
        );
        let start = prove(&seed, &coarse().bnb).unwrap().unwrap();
        let b0 = lin_bound(&start.candidate);
        let o = ContinuationOptions {
            beta: 0.5,
            rho: 0.2,
            rays: 1500,
            ..coarse()
        };
        let r = shrink(&start, 0.0, 2, &o).unwrap();
        let worse = r
            .trace
            .iter()
            .any(|s| s.verdict == Some("proven") && s.bound > b0);
        assert!(
            worse,
            "this box's first proven step is looser than the seed"
        );
        assert!(lin_bound(&r.best.candidate) <= b0);
        assert_eq!(r.best.candidate, start.candidate);
    }

    #[test]
    fn nothing_is_proven_on_the_box_of_simulation_iv() {
        let mut seed = e1_seed();
        seed.pbox = ParamBox::new(0.6, 0.6, 0.0, 1.0).unwrap();
        let opts = coarse();
        assert!(prove(&seed, &opts.bnb).unwrap().is_none());
        let start = prove(&e1_seed(), &opts.bnb).unwrap().unwrap();
        let res = continuation(
            &start,
            1.0,
            &ContinuationOptions {
                step: 0.95,
                min_step: 0.5,
                ..opts
            },
        )
        .unwrap();
        assert!(!res.reached);
        assert!(res.best.candidate.pbox.m_sigma() < 1.0);
    }
}
