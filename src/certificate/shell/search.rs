//! Counterexample-guided search for shell certificates `V = z(e)ᵀ P z(e)`
//! (`docs/math.md §9`).
//!
//! # The SDP (fixed `α`, `γ_b`, margin `m = c_m·α`)
//!
//! Variables: the symmetric `n × n` matrix `P` (`n` = [`Basis::dim`]) and a scalar `t`.
//! Given sample points `e_k` and the distinct corners `θ_j` of Θ (8, or 4 when `M_ω = 0`):
//!
//! ```text
//! maximize  t
//! subject to  P − t·E_lin ⪰ 0                                   (one PSD block of order n)
//!             ⟨P, M(θ_j, e_k)⟩ − α ≤ −m        for every k, j    (linear rows)
//!             ⟨P, z(e_k) z(e_k)ᵀ⟩ ≤ γ_b (1 + β_hi)   for every k    (linear rows)
//!             e_k·∇V(e_k) = ⟨P, z yᵀ + y zᵀ⟩ ≥ 0,  y = J_z(e_k) e_k   for every k
//!             V(0) = ⟨P, z(0) z(0)ᵀ⟩ ≤ ½                     (bases with a constant)
//!
//! M(θ, e) = z gᵀ + g zᵀ + α z zᵀ,   g = J_z(e) F(θ, e),   F = f(θ, e) + B w,  w = −v σ
//! ```
//!
//! where `E_lin` is the diagonal selector of the linear monomials of `z`
//! ([`Basis::linear_indices`]) and `⟨P, M⟩ = Σ_ij P_ij M_ij`. The row is exactly
//! `ψ(θ_j, e_k) ≤ −m` with `ψ = ∇V·F + α (V − 1)` ([`super::basis::psi_coefficients`]);
//! in the variables of [`crate::lmi`] (upper-triangle entries `p_ij`, `i ≤ j`) it reads
//! `α − m − Σ_i p_ii M_ii − Σ_{i<j} 2 p_ij M_ij ≥ 0`. `P − t E_lin ⪰ 0` gives
//! `V(e) ≥ t (z_L · z_L)`, so for bases that contain `e` linearly `{V ≤ 1}` lies in the ball
//! `‖e‖ ≤ 1/√t` (for [`Basis::Trig`] the bound is on `(e1, e2, sin e3)`).
//!
//! The samples `e_k` lie in the band `{1 − β_lo ≤ V_c ≤ γ_b (1 + β_hi)}` of the *current*
//! candidate `V_c` (the shell moves between iterations, so the band reaches past it), drawn
//! along random rays from the origin; counterexamples returned by the [`Check`] are added
//! and kept while they stay in the band. The last rows, `V(e_k) ≤ γ_b (1 + β_hi)`, are a
//! trust region: without them, scaling `P` up moves every sample outside `{V ≤ γ_b}`, where
//! nothing is required, and the sampled SDP is unbounded; with them the shell moves inward by
//! at most the band per iteration, and at a fixed point (samples drawn from the solution's own
//! band) they are inactive. The radial rows (V increases outward at the samples) and
//! `V(0) ≤ ½` keep the Gram form from vanishing on a surface away from the origin, which
//! would put the shell in a thin, steep layer between the samples.
//!
//! # The loop
//!
//! Seed: the E0 invariant ellipsoid `eᵀP₃e ≤ 1` ([`crate::certificate::ellipsoid::search`] on
//! the E0 vertices, the SDP of [`crate::certificate::ellipsoid::certify_ellipsoid`]) embedded
//! in the basis (`P[L_a, L_b] = P₃[a, b]`, zeros elsewhere), scaled down if its ball is
//! larger than [`SearchOptions::seed_radius`]. Then repeat: sample the band of the current
//! candidate, solve the SDP, hand the solution to the check, add its counterexamples, until
//! the check passes or [`SearchOptions::max_iters`] is spent. `α` is chosen by golden section
//! on `log α` (each probe a whole loop, warm-started from the best candidate so far), the
//! bound `1/√t` being minimized; after a pass, `γ_b` is raised by the check alone as far as
//! it allows (up to [`SearchOptions::gamma_max`]).
//!
//! A sampled check ([`SampledCheck`]) only falsifies: a pass there is reported as
//! [`CheckVerdict::NoCounterexample`] and [`Found::proven`] stays `false`. Only a rigorous
//! verifier plugged in as the [`Check`] returns [`CheckVerdict::Proven`]. A budget that ends
//! without a pass is [`SearchOutcome::NoneFound`] — "none found", never "none exists".
//! Everything is deterministic (seeded splitmix64).

use std::time::Instant;

use nalgebra::DMatrix;
use thiserror::Error;

use super::basis::{self, Basis, ShellCandidate};
use crate::certificate::ellipsoid::{self, EllipsoidSearch, Objective};
use crate::lmi::{LmiError, LmiProblem, MatExpr, ScalarVar, SdpSolver, SdpStatus, SymVar};
use crate::model::{Gains, ParamBox, Theta};

/// What a [`Check`] says about a candidate.
#[derive(Debug, Clone, PartialEq)]
pub enum CheckVerdict {
    /// Rigorously proven: `ψ ≤ 0` on the whole shell for every θ ∈ Θ.
    Proven,
    /// A falsifier (e.g. sampling) found no violation. Not a proof.
    NoCounterexample,
    /// Points of the shell where the inequality fails (or has too little margin).
    Counterexamples(Vec<[f64; 3]>),
    /// Neither proven nor refuted (e.g. a verifier's budget ran out); `points` are the places
    /// it could not settle, added to the samples like counterexamples.
    Inconclusive {
        /// Why.
        reason: String,
        /// Points to add (may be empty).
        points: Vec<[f64; 3]>,
    },
}

impl CheckVerdict {
    /// `proven`, `no_counterexample`, `counterexamples` or `inconclusive`.
    pub fn name(&self) -> &'static str {
        match self {
            CheckVerdict::Proven => "proven",
            CheckVerdict::NoCounterexample => "no_counterexample",
            CheckVerdict::Counterexamples(_) => "counterexamples",
            CheckVerdict::Inconclusive { .. } => "inconclusive",
        }
    }
}

/// The check a search consults after each SDP: a rigorous verifier or a falsifier.
pub trait Check {
    /// Judges a candidate (its own shell `{1 ≤ V ≤ γ_b}`, all of Θ).
    fn check(&mut self, candidate: &ShellCandidate) -> CheckVerdict;
}

impl<F: FnMut(&ShellCandidate) -> CheckVerdict> Check for F {
    fn check(&mut self, candidate: &ShellCandidate) -> CheckVerdict {
        self(candidate)
    }
}

/// A dense sampled f64 check: **falsification only**. Samples the shell along random rays,
/// refines the worst points locally, and reports points with `ψ > −required·α`.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledCheck {
    /// Number of sample points in the shell.
    pub points: usize,
    /// Required margin as a fraction of α: a point fails when `ψ > −required·α`.
    pub required: f64,
    /// Seed of the sampler (each call advances it, so repeated checks see new points).
    pub seed: u64,
    /// Most counterexamples returned per call (the worst ones).
    pub max_counterexamples: usize,
    /// Number of worst points refined by a local search inside the shell.
    pub refine: usize,
    /// The largest `ψ` seen by the last call (after refinement).
    pub last_worst: f64,
}

impl Default for SampledCheck {
    fn default() -> Self {
        SampledCheck {
            points: 100_000,
            required: 0.02,
            seed: 0x5eed_c4ec,
            max_counterexamples: 400,
            refine: 40,
            last_worst: f64::NAN,
        }
    }
}

impl Check for SampledCheck {
    fn check(&mut self, cand: &ShellCandidate) -> CheckVerdict {
        let ev = Evaluator::new(cand);
        let Some(t) = lin_bound_t(cand.basis, &ev.p) else {
            return CheckVerdict::Inconclusive {
                reason: "P − t E_lin ⪰ 0 holds for no t > 0: V does not bound e".into(),
                points: Vec::new(),
            };
        };
        let mut rng = Rng(self.seed);
        self.seed = rng.next_u64();
        let pts = ray_samples(&ev, t, 1.0, cand.gamma_b, self.points, &mut rng);
        let mut scored: Vec<(f64, [f64; 3])> = pts.iter().map(|e| (ev.psi_max(e), *e)).collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        // local refinement of the worst points: random perturbations, shrinking steps
        let scale = (1.0 / t).sqrt();
        let mut refined = Vec::new();
        for &(mut best, mut e) in scored.iter().take(self.refine) {
            let mut step = 0.02 * scale;
            for _ in 0..60 {
                let d = rng.direction();
                let cand_e = [e[0] + step * d[0], e[1] + step * d[1], e[2] + step * d[2]];
                let v = ev.v(&cand_e);
                if (1.0..=cand.gamma_b).contains(&v) {
                    let p = ev.psi_max(&cand_e);
                    if p > best {
                        best = p;
                        e = cand_e;
                        continue;
                    }
                }
                step *= 0.9;
            }
            refined.push((best, e));
        }
        scored.extend(refined);
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        self.last_worst = scored.first().map_or(f64::NEG_INFINITY, |x| x.0);
        let limit = -self.required * cand.alpha;
        let bad: Vec<[f64; 3]> = scored
            .iter()
            .take_while(|(p, _)| *p > limit)
            .take(self.max_counterexamples)
            .map(|(_, e)| *e)
            .collect();
        if pts.is_empty() {
            CheckVerdict::Inconclusive {
                reason: "no shell point found by sampling".into(),
                points: Vec::new(),
            }
        } else if bad.is_empty() {
            CheckVerdict::NoCounterexample
        } else {
            CheckVerdict::Counterexamples(bad)
        }
    }
}

/// How `α` is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AlphaChoice {
    /// One value.
    Fixed(f64),
    /// Golden section on `log α` in `[lo, hi]` with at most `probes` loops.
    Golden {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Most probes (each a whole counterexample-guided loop).
        probes: usize,
    },
}

/// Settings of [`search`].
#[derive(Debug, Clone, PartialEq)]
pub struct SearchOptions {
    /// The decay rate or its search range.
    pub alpha: AlphaChoice,
    /// The basin level the SDP is posed with (the shell `{1 ≤ V ≤ γ_b}`).
    pub gamma_b: f64,
    /// After a pass, `γ_b` is raised by factors of `gamma_step` while the check passes, up to
    /// this level (`≤ gamma_b`: no raising).
    pub gamma_max: f64,
    /// Factor by which `γ_b` is raised after a pass.
    pub gamma_step: f64,
    /// SDP margin as a fraction of α: rows are `ψ ≤ −margin·α` (room for the verifier).
    pub margin: f64,
    /// Band of the samples around the current shell: `1 − band.0 ≤ V ≤ γ_b (1 + band.1)`.
    pub band: (f64, f64),
    /// New shell samples per iteration.
    pub samples_per_iter: usize,
    /// Shell samples of this many recent iterations are kept (counterexamples are kept
    /// while they stay in the band).
    pub keep_iters: usize,
    /// Most counter-guided iterations (SDP solves) per α.
    pub max_iters: usize,
    /// The seed ellipsoid is scaled so that its ball radius is at most this.
    pub seed_radius: f64,
    /// Seed of the sampler.
    pub seed: u64,
    /// Weight of `tr P̃` (the diagonally rescaled `P`, see the module docs) in the objective:
    /// keeps the directions the samples do not pin down small.
    pub regularization: f64,
    /// Print one line per iteration to stderr (development aid).
    pub trace: bool,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            alpha: AlphaChoice::Golden {
                lo: 0.02,
                hi: 1.0,
                probes: 6,
            },
            gamma_b: 1.2,
            gamma_max: 2.0,
            gamma_step: 1.1,
            margin: 0.2,
            band: (0.05, 0.15),
            samples_per_iter: 1500,
            keep_iters: 3,
            max_iters: 25,
            seed_radius: 1.0,
            seed: 0x51ce_2026,
            regularization: 1e-3,
            trace: false,
        }
    }
}

/// Counts and times of a search.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SearchStats {
    /// SDP solves, all α probes together.
    pub sdp_solves: u32,
    /// Scalar variables of the SDP (`n(n+1)/2 + 1`).
    pub sdp_vars: usize,
    /// Largest number of linear rows (sampled inequalities) in one SDP.
    pub sdp_rows_max: usize,
    /// Counterexample-guided iterations of the α probe that produced the result.
    pub iterations: u32,
    /// α values probed.
    pub alpha_probes: u32,
    /// Counterexample points received from the check, all probes together.
    pub counterexamples: usize,
    /// Calls of the check.
    pub checks: u32,
    /// Clarabel's solve time, summed (s).
    pub solve_time_s: f64,
    /// Wall-clock time of the search (s).
    pub wall_time_s: f64,
    /// α probes that ended on a solver failure (numerical trouble).
    pub solver_failures: u32,
    /// One line per SDP + check when [`SearchOptions::trace`] is set (data, not printed).
    pub trace: Vec<String>,
}

/// A candidate the check accepted.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// The candidate (with the raised `γ_b`).
    pub candidate: ShellCandidate,
    /// Whether the check proved it ([`CheckVerdict::Proven`]); `false` for a falsifier's pass.
    pub proven: bool,
    /// `1/√t*` with `t* = max{t : P − t E_lin ⪰ 0}` (f64): the ball containing `{V ≤ 1}`.
    pub bound: f64,
    /// `√((P⁻¹)_ii)`-type bounds `1/√t_i`, `t_i = max{t : P − t E_ii ⪰ 0}` (f64).
    pub component_bounds: [f64; 3],
    /// Counts and times.
    pub stats: SearchStats,
}

/// Result of [`search`]. Outcomes, not errors.
#[derive(Debug, Clone, PartialEq)]
pub enum SearchOutcome {
    /// A candidate the check accepted.
    Found(Box<Found>),
    /// The budget ended without one: none found (not a proof that none exists).
    NoneFound {
        /// Why, in words.
        reason: String,
        /// Counts and times.
        stats: SearchStats,
    },
}

/// Bad input or a numerical breakdown.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SearchError {
    /// An option or argument outside its range.
    #[error("invalid search input: {0}")]
    Input(String),
    /// The SDP was malformed (a bug) or Clarabel could not be set up.
    #[error(transparent)]
    Lmi(#[from] LmiError),
    /// The solver stopped without an answer at every α probe that ran.
    #[error("the SDP solver failed ({status}) at alpha = {alpha}")]
    Solver {
        /// Clarabel's status.
        status: &'static str,
        /// The α of the failing solve.
        alpha: f64,
    },
}

/// Searches a shell certificate for `gains` on `pbox` in `basis`, consulting `check` after
/// every SDP (module docs). `Err` only for bad input or a solver breakdown.
pub fn search(
    gains: &Gains,
    pbox: &ParamBox,
    basis: Basis,
    opts: &SearchOptions,
    check: &mut impl Check,
) -> Result<SearchOutcome, SearchError> {
    validate(opts)?;
    let start = Instant::now();
    let mut stats = SearchStats {
        sdp_vars: basis.dim() * (basis.dim() + 1) / 2 + 1,
        ..SearchStats::default()
    };
    let Some((seed, _)) = seed_p(gains, pbox, basis, opts.seed_radius)? else {
        stats.wall_time_s = start.elapsed().as_secs_f64();
        return Ok(SearchOutcome::NoneFound {
            reason: "no E0 ellipsoid to seed the search".into(),
            stats,
        });
    };
    let ctx = Ctx {
        gains: *gains,
        pbox: *pbox,
        basis,
        corners: distinct_corners(pbox),
    };
    let mut rng = Rng(opts.seed);
    let mut best: Option<Found> = None;
    let mut last_reason = String::new();
    let mut failure: Option<SearchError> = None;
    let mut probe = |alpha: f64,
                     best: &mut Option<Found>,
                     stats: &mut SearchStats|
     -> Result<f64, SearchError> {
        stats.alpha_probes += 1;
        let warm = best
            .as_ref()
            .map(|b| to_dmatrix(&b.candidate.p, basis.dim()));
        let start_p = warm.unwrap_or_else(|| seed.clone());
        match run_alpha(&ctx, alpha, opts, &start_p, check, &mut rng, stats) {
            Ok(AlphaResult::Passed(f)) => {
                let b = f.bound;
                if best.as_ref().is_none_or(|x| b < x.bound) {
                    *best = Some(*f);
                }
                Ok(-b)
            }
            Ok(AlphaResult::Failed(reason)) => {
                last_reason = format!("alpha = {alpha:.4}: {reason}");
                Ok(f64::NEG_INFINITY)
            }
            Err(e @ SearchError::Solver { .. }) => {
                stats.solver_failures += 1;
                last_reason = format!("alpha = {alpha:.4}: {e}");
                failure = Some(e);
                Ok(f64::NEG_INFINITY)
            }
            Err(e) => Err(e),
        }
    };
    match opts.alpha {
        AlphaChoice::Fixed(a) => {
            probe(a, &mut best, &mut stats)?;
        }
        AlphaChoice::Golden { lo, hi, probes } => {
            super::super::golden::maximize(
                (lo.ln(), hi.ln()),
                probes.max(2),
                |la| probe(la.exp(), &mut best, &mut stats),
                |p| p.bracket.1 - p.bracket.0 < 0.05,
            )?;
        }
    }
    stats.wall_time_s = start.elapsed().as_secs_f64();
    match best {
        Some(mut f) => {
            let iterations = f.stats.iterations;
            f.stats = SearchStats {
                iterations,
                ..stats
            };
            Ok(SearchOutcome::Found(Box::new(f)))
        }
        None => match failure {
            Some(e) if stats.solver_failures == stats.alpha_probes => Err(e),
            _ => Ok(SearchOutcome::NoneFound {
                reason: format!("none found ({last_reason})"),
                stats,
            }),
        },
    }
}

fn validate(o: &SearchOptions) -> Result<(), SearchError> {
    let bad = |s: String| Err(SearchError::Input(s));
    match o.alpha {
        AlphaChoice::Fixed(a) if !(a.is_finite() && a > 0.0) => {
            return bad(format!("alpha = {a} must be finite and > 0"))
        }
        AlphaChoice::Golden { lo, hi, .. } if !(lo > 0.0 && hi > lo && hi.is_finite()) => {
            return bad(format!(
                "alpha range [{lo}, {hi}] must satisfy 0 < lo < hi < inf"
            ))
        }
        _ => {}
    }
    if !(o.gamma_b.is_finite() && o.gamma_b > 1.0) {
        return bad(format!("gamma_b = {} must be finite and > 1", o.gamma_b));
    }
    if !(o.gamma_step > 1.0 && o.gamma_max.is_finite()) {
        return bad("gamma_step must be > 1 and gamma_max finite".into());
    }
    if !(o.margin.is_finite() && o.margin >= 0.0 && o.margin < 1.0) {
        return bad(format!("margin = {} must lie in [0, 1)", o.margin));
    }
    if !(o.band.0 >= 0.0 && o.band.0 < 1.0 && o.band.1 >= 0.0 && o.band.1.is_finite()) {
        return bad("band must satisfy 0 ≤ band.0 < 1, 0 ≤ band.1 < inf".into());
    }
    if o.samples_per_iter == 0 || o.max_iters == 0 || o.keep_iters == 0 {
        return bad("samples_per_iter, max_iters and keep_iters must be positive".into());
    }
    if !(o.seed_radius.is_finite() && o.seed_radius > 0.0) {
        return bad(format!("seed_radius = {} must be > 0", o.seed_radius));
    }
    Ok(())
}

struct Ctx {
    gains: Gains,
    pbox: ParamBox,
    basis: Basis,
    corners: Vec<Theta>,
}

enum AlphaResult {
    Passed(Box<Found>),
    Failed(String),
}

/// The corners of Θ without repeats (`M_ω = 0` gives 4).
fn distinct_corners(pbox: &ParamBox) -> Vec<Theta> {
    let mut out: Vec<Theta> = Vec::new();
    for c in pbox.corners() {
        if !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// One counterexample-guided loop at fixed α.
#[allow(clippy::too_many_arguments)]
fn run_alpha(
    ctx: &Ctx,
    alpha: f64,
    opts: &SearchOptions,
    start_p: &DMatrix<f64>,
    check: &mut impl Check,
    rng: &mut Rng,
    stats: &mut SearchStats,
) -> Result<AlphaResult, SearchError> {
    let n = ctx.basis.dim();
    let mut current = start_p.clone();
    let mut recent: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut cex: Vec<[f64; 3]> = Vec::new();
    let (lo, hi) = (1.0 - opts.band.0, opts.gamma_b * (1.0 + opts.band.1));
    for it in 0..opts.max_iters {
        let cur_ev = Evaluator::from_parts(ctx, &current, alpha);
        let Some(t_cur) = lin_bound_t(ctx.basis, &current) else {
            return Ok(AlphaResult::Failed("the current V does not bound e".into()));
        };
        let fresh = ray_samples(&cur_ev, t_cur, lo, hi, opts.samples_per_iter, rng);
        recent.push(fresh);
        if recent.len() > opts.keep_iters {
            recent.remove(0);
        }
        // counterexamples stay while inside the band of the current candidate
        cex.retain(|e| {
            let v = cur_ev.v(e);
            v >= lo && v <= hi
        });
        let mut pts: Vec<[f64; 3]> = Vec::new();
        for r in &recent {
            pts.extend(r.iter().filter(|e| {
                let v = cur_ev.v(e);
                v >= lo && v <= hi
            }));
        }
        pts.extend(cex.iter().copied());
        if pts.is_empty() {
            return Ok(AlphaResult::Failed("no sample in the band".into()));
        }
        let (problem, pv, _t, scale) =
            build_sdp(ctx, alpha, opts.margin, hi, opts.regularization, &pts);
        stats.sdp_rows_max = stats.sdp_rows_max.max(problem.linear_rows().len());
        let out = SdpSolver::new(&problem.compile()?)?.solve();
        stats.sdp_solves += 1;
        stats.solve_time_s += out.solve_time_s;
        match out.status {
            SdpStatus::Solved { .. } => {}
            SdpStatus::PrimalInfeasible { .. } => {
                return Ok(AlphaResult::Failed(format!(
                    "sampled SDP infeasible at iteration {it} ({} points)",
                    pts.len()
                )))
            }
            SdpStatus::DualInfeasible { .. } => {
                return Ok(AlphaResult::Failed(format!(
                    "sampled SDP unbounded at iteration {it}"
                )))
            }
            SdpStatus::NumericalTrouble { reason } => {
                return Err(SearchError::Solver {
                    status: reason,
                    alpha,
                })
            }
        }
        let p = {
            let pt = out.sym_value(&pv);
            DMatrix::from_fn(n, n, |i, j| scale[i] * pt[(i, j)] * scale[j])
        };
        let cand = candidate(ctx, &p, alpha, opts.gamma_b);
        stats.checks += 1;
        let tc = Instant::now();
        let verdict = check.check(&cand);
        if opts.trace {
            let ev = Evaluator::new(&cand);
            let (mut wmax, mut vmin, mut vmax) =
                (f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
            for e in &pts {
                wmax = wmax.max(ev.psi_max(e));
                let v = ev.v(e);
                vmin = vmin.min(v);
                vmax = vmax.max(v);
            }
            stats.trace.push(format!(
                "  own samples: max psi {wmax:.4}, V in [{vmin:.3}, {vmax:.3}], V(0) {:.3}",
                ev.v(&[0.0; 3])
            ));
            stats.trace.push(format!(
                "alpha {alpha:.4} it {it}: {} points, {} rows, t {:.4} (bound {:.4}), solve {:.2} s ({} ipm its, {}), check {:.2} s: {}{}",
                pts.len(),
                problem.linear_rows().len(),
                lin_bound_t(ctx.basis, &p).unwrap_or(0.0),
                1.0 / lin_bound_t(ctx.basis, &p).unwrap_or(0.0).sqrt(),
                out.solve_time_s,
                out.iterations,
                out.status.name(),
                tc.elapsed().as_secs_f64(),
                verdict.name(),
                match &verdict {
                    CheckVerdict::Counterexamples(c) => {
                        let ev = Evaluator::new(&cand);
                        format!(
                            " ({}; worst psi {:.4} at ({:.3}, {:.3}, {:.3}))",
                            c.len(),
                            ev.psi_max(&c[0]),
                            c[0][0],
                            c[0][1],
                            c[0][2]
                        )
                    }
                    _ => String::new(),
                }
            ));
        }
        match verdict {
            v @ (CheckVerdict::Proven | CheckVerdict::NoCounterexample) => {
                let proven = v == CheckVerdict::Proven;
                let cand = raise_gamma(cand, opts, check, proven, stats);
                let pm = to_dmatrix(&cand.p, n);
                let Some(tb) = lin_bound_t(ctx.basis, &pm) else {
                    return Ok(AlphaResult::Failed("accepted V does not bound e".into()));
                };
                let comp = component_bounds(ctx.basis, &pm);
                return Ok(AlphaResult::Passed(Box::new(Found {
                    candidate: cand,
                    proven,
                    bound: 1.0 / tb.sqrt(),
                    component_bounds: comp,
                    stats: SearchStats {
                        iterations: it as u32 + 1,
                        ..SearchStats::default()
                    },
                })));
            }
            CheckVerdict::Counterexamples(c) => {
                stats.counterexamples += c.len();
                cex.extend(c);
            }
            CheckVerdict::Inconclusive { reason, points } => {
                if points.is_empty() {
                    return Ok(AlphaResult::Failed(format!("check inconclusive: {reason}")));
                }
                stats.counterexamples += points.len();
                cex.extend(points);
            }
        }
        current = p;
    }
    Ok(AlphaResult::Failed(format!(
        "no candidate passed the check in {} iterations",
        opts.max_iters
    )))
}

/// Raises `γ_b` by [`SearchOptions::gamma_step`] while the check keeps passing in the same way.
fn raise_gamma(
    mut cand: ShellCandidate,
    opts: &SearchOptions,
    check: &mut impl Check,
    proven: bool,
    stats: &mut SearchStats,
) -> ShellCandidate {
    loop {
        let g = cand.gamma_b * opts.gamma_step;
        if g > opts.gamma_max * (1.0 + 1e-12) {
            return cand;
        }
        let trial = ShellCandidate {
            gamma_b: g,
            ..cand.clone()
        };
        stats.checks += 1;
        let ok = match check.check(&trial) {
            CheckVerdict::Proven => true,
            CheckVerdict::NoCounterexample => !proven,
            _ => false,
        };
        if !ok {
            return cand;
        }
        cand = trial;
    }
}

/// The fixed-α SDP of the module docs at the points `pts`.
fn build_sdp(
    ctx: &Ctx,
    alpha: f64,
    margin: f64,
    cap: f64,
    regularization: f64,
    pts: &[[f64; 3]],
) -> (LmiProblem, SymVar, ScalarVar, Vec<f64>) {
    let n = ctx.basis.dim();
    // P = S P̃ S with S = diag(s), s_i = 1/rms of z_i over the points: P̃ is O(1)
    let zs: Vec<Vec<f64>> = pts.iter().map(|e| ctx.basis.eval(e)).collect();
    let scale: Vec<f64> = (0..n)
        .map(|i| {
            let ms = zs.iter().map(|z| z[i] * z[i]).sum::<f64>() / zs.len().max(1) as f64;
            if ms > 0.0 {
                1.0 / ms.sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let mut prob = LmiProblem::new();
    let pv = prob.symmetric(n);
    let t = prob.scalar();
    let mut e_lin = DMatrix::zeros(n, n);
    for i in ctx.basis.linear_indices() {
        e_lin[(i, i)] = 1.0 / (scale[i] * scale[i]);
    }
    prob.psd(MatExpr::sym(&pv).plus(&MatExpr::scalar_times(t, -e_lin)));
    prob.minimize_term(t, -1.0);
    for i in 0..n {
        prob.minimize_term(pv.entry(i, i), regularization);
    }
    let mut terms = Vec::with_capacity(n * (n + 1) / 2);
    let push = |prob: &mut LmiProblem, constant: f64, terms: &mut Vec<(ScalarVar, f64)>| {
        // into P̃ variables, then scaled to unit norm (same feasible set, better conditioning)
        let mut k = 0;
        for i in 0..n {
            for j in i..n {
                terms[k].1 *= scale[i] * scale[j];
                k += 1;
            }
        }
        let norm = terms
            .iter()
            .map(|(_, a)| a * a)
            .sum::<f64>()
            .sqrt()
            .max(1e-300);
        for (_, a) in terms.iter_mut() {
            *a /= norm;
        }
        prob.linear_geq(constant / norm, terms);
    };
    // V(0) ≤ ½: the origin stays well inside {V ≤ 1} (a Gram form can otherwise vanish on a
    // surface away from 0 and put its shell in a thin steep layer)
    {
        let z0 = ctx.basis.eval(&[0.0; 3]);
        terms.clear();
        for i in 0..n {
            for j in i..n {
                let c = if i == j {
                    z0[i] * z0[i]
                } else {
                    2.0 * z0[i] * z0[j]
                };
                terms.push((pv.entry(i, j), -c));
            }
        }
        if terms.iter().any(|(_, a)| *a != 0.0) {
            push(&mut prob, 0.5, &mut terms);
        }
    }
    for (e, z) in pts.iter().zip(&zs) {
        // radial monotonicity at the point: e·∇V = 2 zᵀ P J_z e ≥ 0
        let (_, jz) = ctx.basis.jacobian(e);
        let y: Vec<f64> = jz
            .iter()
            .map(|r| r[0] * e[0] + r[1] * e[1] + r[2] * e[2])
            .collect();
        terms.clear();
        for i in 0..n {
            for j in i..n {
                let c = if i == j {
                    2.0 * z[i] * y[i]
                } else {
                    2.0 * (z[i] * y[j] + y[i] * z[j])
                };
                terms.push((pv.entry(i, j), c));
            }
        }
        push(&mut prob, 0.0, &mut terms);
        // trust region: the point stays below the top of the band, V(e) ≤ cap
        terms.clear();
        for i in 0..n {
            for j in i..n {
                let c = if i == j {
                    z[i] * z[i]
                } else {
                    2.0 * z[i] * z[j]
                };
                terms.push((pv.entry(i, j), -c));
            }
        }
        push(&mut prob, cap, &mut terms);
        for th in &ctx.corners {
            let constant = psi_row(ctx, &pv, th, alpha, margin, e, &mut terms);
            push(&mut prob, constant, &mut terms);
        }
    }
    (prob, pv, t, scale)
}

/// The row `α − m − ⟨P, M(θ, e)⟩ ≥ 0` in the upper-triangle variables (`terms` is filled;
/// the constant is returned).
fn psi_row(
    ctx: &Ctx,
    pv: &SymVar,
    th: &Theta,
    alpha: f64,
    margin: f64,
    e: &[f64; 3],
    terms: &mut Vec<(ScalarVar, f64)>,
) -> f64 {
    let n = ctx.basis.dim();
    let m = basis::psi_coefficients(ctx.basis, &ctx.gains, th, alpha, e);
    terms.clear();
    for i in 0..n {
        for j in i..n {
            let c = if i == j {
                m[i * n + i]
            } else {
                m[i * n + j] + m[j * n + i]
            };
            terms.push((pv.entry(i, j), -c));
        }
    }
    alpha - margin * alpha
}

fn candidate(ctx: &Ctx, p: &DMatrix<f64>, alpha: f64, gamma_b: f64) -> ShellCandidate {
    let n = ctx.basis.dim();
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            // exact symmetry: use the upper entry for both
            v[i * n + j] = p[(i.min(j), i.max(j))];
        }
    }
    ShellCandidate {
        basis: ctx.basis,
        p: v,
        alpha,
        gamma_b,
        gains: ctx.gains,
        pbox: ctx.pbox,
    }
}

fn to_dmatrix(p: &[f64], n: usize) -> DMatrix<f64> {
    DMatrix::from_row_slice(n, n, p)
}

/// The seed: the E0 ellipsoid embedded in the basis (module docs) and its α; `None` when E0
/// has none.
fn seed_p(
    gains: &Gains,
    pbox: &ParamBox,
    basis: Basis,
    seed_radius: f64,
) -> Result<Option<(DMatrix<f64>, f64)>, SearchError> {
    let w_bar = pbox.delta();
    if w_bar <= 0.0 {
        return Err(SearchError::Input(
            "M_v·M_σ must be > 0 (without slip the error converges to 0)".into(),
        ));
    }
    let verts = crate::embedding::e0_vertices(gains, pbox);
    let (p3, alpha) = match ellipsoid::search(&verts, w_bar, Objective::Norm, 24)? {
        EllipsoidSearch::Found(s) => (s.p, s.alpha),
        EllipsoidSearch::NotFound { .. } => return Ok(None),
    };
    let radius = 1.0 / p3.symmetric_eigenvalues().min().sqrt();
    let scale = if radius > seed_radius {
        (radius / seed_radius).powi(2)
    } else {
        1.0
    };
    Ok(Some((embed_quadratic(basis, &(p3 * scale)), alpha)))
}

/// `P` of the basis with `P[L_a, L_b] = p3[a, b]` and zeros elsewhere, so that `V = eᵀp3 e`
/// (for [`Basis::Trig`]: with `sin e3` in place of `e3`).
fn embed_quadratic(basis: Basis, p3: &nalgebra::Matrix3<f64>) -> DMatrix<f64> {
    let n = basis.dim();
    let l = basis.linear_indices();
    let mut p = DMatrix::zeros(n, n);
    for a in 0..3 {
        for b in 0..3 {
            p[(l[a], l[b])] = p3[(a, b)];
        }
    }
    p
}

/// `max{t ≥ 0 : P − t·E ⪰ 0}` for a diagonal selector `E` of the indices `idx`, by
/// bisection on the smallest eigenvalue (`None` if no `t > 0` works).
fn max_shift(p: &DMatrix<f64>, idx: &[usize]) -> Option<f64> {
    let sym = (p + p.transpose()) * 0.5;
    let scale = sym.abs().max().max(f64::MIN_POSITIVE);
    let ok = |t: f64| {
        let mut m = sym.clone();
        for &i in idx {
            m[(i, i)] -= t;
        }
        m.symmetric_eigenvalues().min() >= -1e-9 * scale
    };
    // t ≤ min diagonal entry on idx
    let mut hi = idx
        .iter()
        .map(|&i| sym[(i, i)])
        .fold(f64::INFINITY, f64::min);
    if hi.is_nan() || hi <= 0.0 || !ok(0.0) {
        return None;
    }
    let mut lo = 0.0;
    if ok(hi) {
        return Some(hi);
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo > 0.0).then_some(lo)
}

/// `t* = max{t : P − t E_lin ⪰ 0}` (f64).
fn lin_bound_t(basis: Basis, p: &DMatrix<f64>) -> Option<f64> {
    max_shift(p, &basis.linear_indices())
}

fn to_dm(basis: Basis, p: &[f64]) -> DMatrix<f64> {
    to_dmatrix(p, basis.dim())
}

/// `1/√t_i` with `t_i = max{t : P − t E_ii ⪰ 0}` for the linear monomials (f64):
/// `V ≥ t_i z_i²`, so `|z_i| ≤ 1/√t_i` on `{V ≤ 1}`.
fn component_bounds(basis: Basis, p: &DMatrix<f64>) -> [f64; 3] {
    basis
        .linear_indices()
        .map(|i| max_shift(p, &[i]).map_or(f64::INFINITY, |t| 1.0 / t.sqrt()))
}

/// f64 evaluation of `V` and of `max_θ ψ` at points, for sampling.
struct Evaluator<'a> {
    basis: Basis,
    p: DMatrix<f64>,
    pflat: Vec<f64>,
    alpha: f64,
    gains: Gains,
    corners: std::borrow::Cow<'a, [Theta]>,
}

impl<'a> Evaluator<'a> {
    fn new(c: &ShellCandidate) -> Evaluator<'static> {
        Evaluator {
            basis: c.basis,
            p: to_dm(c.basis, &c.p),
            pflat: c.p.clone(),
            alpha: c.alpha,
            gains: c.gains,
            corners: std::borrow::Cow::Owned(distinct_corners(&c.pbox)),
        }
    }

    fn from_parts(ctx: &'a Ctx, p: &DMatrix<f64>, alpha: f64) -> Evaluator<'a> {
        let n = p.nrows();
        let mut pflat = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                pflat[i * n + j] = p[(i, j)];
            }
        }
        Evaluator {
            basis: ctx.basis,
            p: p.clone(),
            pflat,
            alpha,
            gains: ctx.gains,
            corners: std::borrow::Cow::Borrowed(&ctx.corners),
        }
    }

    fn v(&self, e: &[f64; 3]) -> f64 {
        basis::v_value(self.basis, &self.pflat, e)
    }

    /// `max_j ψ(θ_j, e)`: `z`, `J_z`, `P z` once, then `F` per corner.
    fn psi_max(&self, e: &[f64; 3]) -> f64 {
        let (z, j) = self.basis.jacobian(e);
        let y = basis::mat_vec(&self.pflat, &z);
        let v: f64 = z.iter().zip(&y).map(|(a, b)| a * b).sum();
        let mut grad = [0.0; 3];
        for (k, yk) in y.iter().enumerate() {
            for a in 0..3 {
                grad[a] += 2.0 * j[k][a] * yk;
            }
        }
        let base = self.alpha * (v - 1.0);
        self.corners
            .iter()
            .map(|th| {
                let f = basis::error_rhs(&self.gains, th, e);
                grad[0] * f[0] + grad[1] * f[1] + grad[2] * f[2] + base
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Points with `lo ≤ V ≤ hi`, along random rays from the origin: each ray is scanned on a
/// grid up to `r_max = √(hi/t)` (beyond it `V ≥ t r² > hi`); in each grid cell the band is
/// located by bisection (so thin, steep parts of the shell are found too) and a few points
/// per ray are drawn uniformly over the in-band length.
fn ray_samples(
    ev: &Evaluator<'_>,
    t: f64,
    lo: f64,
    hi: f64,
    count: usize,
    rng: &mut Rng,
) -> Vec<[f64; 3]> {
    const GRID: usize = 48;
    const PER_RAY: usize = 3;
    let mut r_max = (hi / t).sqrt() * 1.0001;
    if !ev.basis.contains_e_linearly() {
        r_max = r_max.min(std::f64::consts::PI);
    }
    let h = r_max / GRID as f64;
    // every other ray is shape-adapted: d ∝ Q^{-1/2} u with Q the block of P on the linear
    // monomials, so needle-like directions of {V ≤ 1} (which set the ball bound) are sampled
    let shape = {
        let l = ev.basis.linear_indices();
        let q = nalgebra::Matrix3::from_fn(|a, b| ev.p[(l[a], l[b])]);
        let eig = q.symmetric_eigen();
        let top = eig.eigenvalues.max().max(f64::MIN_POSITIVE);
        let inv_sqrt = eig.eigenvalues.map(|x| 1.0 / x.max(1e-8 * top).sqrt());
        eig.eigenvectors
            * nalgebra::Matrix3::from_diagonal(&inv_sqrt)
            * eig.eigenvectors.transpose()
    };
    let mut out = Vec::with_capacity(count);
    let mut rays = 0usize;
    let mut segs: Vec<(f64, f64, f64)> = Vec::with_capacity(GRID);
    while out.len() < count && rays < 20 * count + 100 {
        rays += 1;
        let mut d = rng.direction();
        if rays.is_multiple_of(2) {
            let w = shape * nalgebra::Vector3::from(d);
            let n = w.norm();
            if n > 0.0 && n.is_finite() {
                d = [w[0] / n, w[1] / n, w[2] / n];
            }
        }
        let at = |r: f64| ev.v(&[r * d[0], r * d[1], r * d[2]]);
        segs.clear();
        let mut total = 0.0;
        let mut prev = at(0.0);
        for k in 0..GRID {
            let (r0, r1) = (k as f64 * h, (k + 1) as f64 * h);
            let v1 = at(r1);
            if let Some((a, b)) = band_interval(&at, (r0, prev), (r1, v1), lo, hi) {
                total += b - a;
                segs.push((a, b, total));
            }
            prev = v1;
        }
        if total <= 0.0 {
            continue;
        }
        for _ in 0..PER_RAY {
            if out.len() == count {
                break;
            }
            let u = rng.uniform() * total;
            let &(a, b, cum) = segs
                .iter()
                .find(|s| s.2 >= u)
                .unwrap_or(&segs[segs.len() - 1]);
            let r = b - (cum - u).clamp(0.0, b - a);
            let e = [r * d[0], r * d[1], r * d[2]];
            let v = ev.v(&e);
            if v >= lo && v <= hi {
                out.push(e);
            }
        }
    }
    out
}

/// The part of `[r0, r1]` where `lo ≤ V ≤ hi`, assuming `V` monotone on the cell (ends
/// `v0 = V(r0)`, `v1 = V(r1)`), by bisection on the crossings.
fn band_interval(
    at: &impl Fn(f64) -> f64,
    (r0, v0): (f64, f64),
    (r1, v1): (f64, f64),
    lo: f64,
    hi: f64,
) -> Option<(f64, f64)> {
    let (vmin, vmax) = (v0.min(v1), v0.max(v1));
    if vmax < lo || vmin > hi {
        return None;
    }
    let cross = |level: f64| {
        // root of V = level in [r0, r1] (V monotone, level between v0 and v1)
        let (mut a, mut b) = (r0, r1);
        let inc = v1 >= v0;
        for _ in 0..40 {
            let m = 0.5 * (a + b);
            if (at(m) < level) == inc {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    };
    let ra = if vmin >= lo { None } else { Some(cross(lo)) };
    let rb = if vmax <= hi { None } else { Some(cross(hi)) };
    let (a, b) = if v1 >= v0 {
        (ra.unwrap_or(r0), rb.unwrap_or(r1))
    } else {
        (rb.unwrap_or(r0), ra.unwrap_or(r1))
    };
    (b > a).then_some((a, b))
}

/// splitmix64, for reproducible sampling without a dependency.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on the unit sphere (normalized Gaussian, Box–Muller).
    fn direction(&mut self) -> [f64; 3] {
        loop {
            let mut g = [0.0; 3];
            for x in &mut g {
                let u1 = self.uniform().max(1e-300);
                let u2 = self.uniform();
                *x = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            }
            let n = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            if n > 1e-12 {
                return [g[0] / n, g[1] / n, g[2] / n];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx(basis: Basis, pbox: ParamBox) -> Ctx {
        Ctx {
            gains: Gains::PAPER,
            pbox,
            basis,
            corners: distinct_corners(&pbox),
        }
    }

    fn random_sym(rng: &mut Rng, n: usize) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |_, _| rng.uniform() * 2.0 - 1.0);
        &a * a.transpose() + DMatrix::identity(n, n) * 0.1
    }

    /// The SDP's sampled rows are exactly ψ: at random P and points, the row value
    /// `c + Σ a_v x_v` (undoing the unit-norm and diagonal scaling) equals `−ψ − m` from a
    /// direct f64 evaluation of ψ, for every corner and basis; and the cap row is `cap − V`.
    #[test]
    fn sampled_rows_are_exactly_psi() {
        let mut rng = Rng(42);
        let pbox = ParamBox::new(0.1, 0.5, 0.7, 0.2).unwrap();
        for basis in super::super::basis::ALL_BASES {
            let c = ctx(basis, pbox);
            let n = basis.dim();
            let pts: Vec<[f64; 3]> = (0..5)
                .map(|_| [0.0; 3].map(|_: f64| rng.uniform() - 0.5))
                .collect();
            let (alpha, margin, cap) = (0.3, 0.2, 1.7);
            let (prob, pv, _t, scale) = build_sdp(&c, alpha, margin, cap, 0.0, &pts);
            let p = random_sym(&mut rng, n);
            // the LMI variables hold P̃ = S⁻¹ P S⁻¹
            let mut x = vec![0.0; prob.n_vars()];
            for i in 0..n {
                for j in i..n {
                    x[pv.entry(i, j).index()] = p[(i, j)] / (scale[i] * scale[j]);
                }
            }
            let cand = candidate(&c, &p, alpha, 1.2);
            let rows = prob.linear_rows();
            let per_point = 2 + c.corners.len();
            let first = rows.len() - pts.len() * per_point;
            assert!(first <= 1);
            let rows = &rows[first..];
            for (k, e) in pts.iter().enumerate() {
                let r = &rows[k * per_point + 1];
                let norm = r.terms.iter().map(|(_, a)| a * a).sum::<f64>().sqrt();
                assert!((norm - 1.0).abs() < 1e-12);
                let v = cand.v(e);
                let undo = cap / r.constant;
                assert!(((r.eval(&x) * undo) - (cap - v)).abs() < 1e-9 * (1.0 + v.abs()));
                for (j, th) in c.corners.iter().enumerate() {
                    let r = &rows[k * per_point + 2 + j];
                    let want = -cand.psi(th, e) - margin * alpha;
                    let undo = (alpha - margin * alpha) / r.constant;
                    let got = r.eval(&x) * undo;
                    assert!(
                        (got - want).abs() < 1e-9 * (1.0 + want.abs()),
                        "{basis:?}: {got} vs {want}"
                    );
                }
                // the sampler's ψ agrees with the candidate's
                let ev = Evaluator::new(&cand);
                let (direct, _) = cand.psi_max_corner(e);
                assert!((ev.psi_max(e) - direct).abs() < 1e-9 * (1.0 + direct.abs()));
                assert!((ev.v(e) - v).abs() < 1e-12 * (1.0 + v));
            }
        }
    }

    fn tiny_box() -> ParamBox {
        ParamBox::new(0.6, 0.6, 0.0, 0.01).unwrap()
    }

    fn quick_opts() -> SearchOptions {
        SearchOptions {
            alpha: AlphaChoice::Fixed(0.1),
            samples_per_iter: 150,
            max_iters: 3,
            gamma_max: 1.2,
            ..SearchOptions::default()
        }
    }

    /// On a tiny box the E0 ellipsoid, embedded in each basis and scaled so that the shell
    /// is `{1.5 ≤ eᵀP₃e ≤ 1.8}` (where E0 leaves room: `V̇ ≤ −α(V − 1)`), with half its α,
    /// passes the sampled check (the linearization is accurate there).
    #[test]
    fn the_e0_seed_passes_the_sampled_check_on_a_tiny_box() {
        // M_σ = 10⁻⁴: the E0 ellipsoid (a model of f at e = 0) is small enough for the
        // nonlinear terms (k2 v e2², …) not to matter; at M_σ = 0.01 they already do
        let pbox = ParamBox::new(0.6, 0.6, 0.0, 1e-4).unwrap();
        for basis in [Basis::Quadratic, Basis::Quartic] {
            let (p, alpha) = seed_p(&Gains::PAPER, &pbox, basis, 10.0).unwrap().unwrap();
            let cand = candidate(&ctx(basis, pbox), &(p / 1.5), 0.5 * alpha, 1.2);
            let mut check = SampledCheck {
                points: 5_000,
                ..SampledCheck::default()
            };
            let v = check.check(&cand);
            assert!(
                v == CheckVerdict::NoCounterexample,
                "{basis:?}: {}",
                v.name()
            );
            assert!(check.last_worst < 0.0);
        }
    }

    /// A check that rejects the first candidate with one point: the point is counted, a
    /// second SDP is solved with more rows, and the second candidate is accepted (but not
    /// reported as proven).
    #[test]
    fn the_loop_adds_the_checks_counterexamples() {
        let pbox = tiny_box();
        let mut calls = 0;
        let mut check = |c: &ShellCandidate| {
            calls += 1;
            if calls == 1 {
                let ev = Evaluator::new(c);
                let t = lin_bound_t(c.basis, &ev.p).unwrap();
                let r = 1.05 / t.sqrt();
                CheckVerdict::Counterexamples(vec![[0.0, 0.0, r]])
            } else {
                CheckVerdict::NoCounterexample
            }
        };
        let out = search(
            &Gains::PAPER,
            &pbox,
            Basis::Quadratic,
            &quick_opts(),
            &mut check,
        )
        .unwrap();
        let SearchOutcome::Found(f) = out else {
            panic!("{out:?}")
        };
        assert!(!f.proven);
        assert_eq!(f.stats.counterexamples, 1);
        assert_eq!(f.stats.iterations, 2);
        assert_eq!(f.stats.sdp_solves, 2);
        assert!(f.bound.is_finite() && f.bound > 0.0);
        assert_eq!(calls, 2);
    }

    /// IV's box (straight 0.6 m/s, M_σ = 1: the robot spins away) yields no candidate.
    #[test]
    fn simulation_iv_box_yields_none_found() {
        let pbox = ParamBox::new(0.6, 0.6, 0.0, 1.0).unwrap();
        let mut check = SampledCheck {
            points: 5_000,
            ..SampledCheck::default()
        };
        let out = search(
            &Gains::PAPER,
            &pbox,
            Basis::Quadratic,
            &quick_opts(),
            &mut check,
        )
        .unwrap();
        assert!(matches!(out, SearchOutcome::NoneFound { .. }), "{out:?}");
    }

    #[test]
    fn bad_options_are_input_errors() {
        let opts = SearchOptions {
            gamma_b: 1.0,
            ..quick_opts()
        };
        let mut check = |_: &ShellCandidate| CheckVerdict::NoCounterexample;
        assert!(matches!(
            search(
                &Gains::PAPER,
                &tiny_box(),
                Basis::Quadratic,
                &opts,
                &mut check
            ),
            Err(SearchError::Input(_))
        ));
    }
}
