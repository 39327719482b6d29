//! One step of the search: from a proven candidate to a candidate on a new box (a larger
//! `M_σ`, or the same box with a smaller bound), proven by the verifier or not at all.
//!
//! The step SDP ([`super::step_sdp`]) proposes `P`; the verifier decides. Its counterexamples
//! join the samples and the SDP is solved again (`cex_rounds` times per trust region); an
//! infeasible SDP ends the α (a smaller trust region is a subset); a failed proof or a solver
//! breakdown halves the trust region down to `min_rho`; then the next α factor is tried.

use std::time::Instant;

use crate::certificate::basis::ShellCandidate;
use crate::certificate::bnb::{verify_shell, Verdict};
use crate::model::ParamBox;

use super::bound::{lin_bound, lin_t};
use super::error::SearchError;
use super::options::SearchOptions;
use super::outcome::{Proven, StopReason};
use super::record::{Checked, SdpResult, StepRecord};
use super::sampler::{around_counterexample, band_samples};
use super::step_sdp::{solve_step, StepProblem};
use super::transform::dilate;

/// What a line of the search may still spend: SDP solves and wall-clock time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    /// Most SDP solves of this stage.
    pub max_solves: usize,
    /// When the whole search must stop.
    pub deadline: Option<(Instant, f64)>,
}

impl Limits {
    /// Why nothing more may be spent after `solves`, if so.
    pub fn exhausted(&self, solves: usize) -> Option<StopReason> {
        if solves >= self.max_solves {
            return Some(StopReason::Budget {
                solves: self.max_solves,
            });
        }
        match self.deadline {
            Some((at, seconds)) if Instant::now() >= at => Some(StopReason::TimeLimit { seconds }),
            _ => None,
        }
    }
}

/// How one [`step`] ended (outcomes; `Err` is for bad input and breakdowns).
pub(crate) enum StepEnd {
    /// The step's candidate, proven (boxed: the other outcomes are small).
    Proven(Box<Proven>),
    /// Nothing proven (every trust region and α tried, or the limits reached).
    Failed,
    /// The sampler found no point of the band: the search cannot go on from this `V`.
    NoSamples(StopReason),
}

/// One step from `prev` to the box `pbox` with the objective weight `bound_weight`; every
/// attempt goes to `trace` and `on_step` as it is made, and counts against `limits`.
pub(crate) fn step(
    prev: &Proven,
    pbox: &ParamBox,
    bound_weight: f64,
    opts: &SearchOptions,
    limits: &Limits,
    solves: &mut usize,
    on_step: &mut dyn FnMut(StepRecord),
) -> Result<StepEnd, SearchError> {
    // the predictor (StepOptions::predictor): the dilated previous V centres the step
    let m_prev = prev.candidate.pbox.m_sigma();
    let predicted = (opts.step.predictor != 0.0 && pbox.m_sigma() > m_prev && m_prev > 0.0)
        .then(|| {
            dilate(
                &prev.candidate,
                (pbox.m_sigma() / m_prev).powf(opts.step.predictor),
            )
        })
        .flatten();
    let pc = predicted.as_ref().unwrap_or(&prev.candidate);
    let band = band_samples(pc, &opts.sampler);
    if band.shell.is_empty() {
        return Ok(StepEnd::NoSamples(StopReason::NoSamples {
            lo: 1.0 - opts.sampler.beta,
            hi: pc.gamma_b * (1.0 + opts.sampler.beta),
            origin: band.centre,
            v_origin: pc.v(&band.centre),
        }));
    }
    let t_prev = lin_t(pc).unwrap_or(1.0);
    for &af in &opts.step.alpha_factors {
        let alpha = pc.alpha * af;
        let mut rho = opts.step.rho;
        'rho: while rho >= opts.step.min_rho {
            let mut pts = band.shell.clone();
            for _ in 0..opts.step.cex_rounds.max(1) {
                if limits.exhausted(*solves).is_some() {
                    return Ok(StepEnd::Failed);
                }
                let ts = Instant::now();
                *solves += 1;
                let attempt = |sdp| StepRecord::attempt(pbox.m_sigma(), alpha, rho, pts.len(), sdp);
                let problem = StepProblem {
                    prev: pc,
                    pbox,
                    alpha,
                    rho,
                    bound_weight,
                    t_prev,
                    pts: &pts,
                    band: &band,
                };
                let sdp = solve_step(&problem, opts)?;
                let sdp_s = ts.elapsed().as_secs_f64();
                let tried = |result| StepRecord {
                    time_s: ts.elapsed().as_secs_f64(),
                    sdp_s,
                    sdp_rows: sdp.rows_used,
                    sdp_rounds: sdp.rounds,
                    ..attempt(result)
                };
                let p = match (sdp.result, &sdp.p) {
                    (SdpResult::Solved, Some(p)) => p,
                    // a breakdown on one SDP ends this trust region (recorded, never read as
                    // infeasibility); the search goes on with a smaller one
                    (SdpResult::SolverFailure(_), _) => {
                        on_step(tried(sdp.result));
                        break;
                    }
                    // a smaller trust region is a subset: infeasible too
                    _ => {
                        on_step(tried(sdp.result));
                        break 'rho;
                    }
                };
                // verify checks P ⪰ 0 exactly: prove (and later export) an exactly PSD P
                let Some(p) = super::export::exactly_psd(p, pc.basis.dim()) else {
                    on_step(tried(SdpResult::SolvedNotPsd));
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
                let report = verify_shell(&cand, &opts.verifier)?;
                on_step(StepRecord {
                    verdict: Some(Checked::of(&report.verdict)),
                    cells: report.cells,
                    bound: lin_bound(&cand),
                    counterexamples: report.counterexamples.iter().map(|c| c.e).collect(),
                    ..tried(SdpResult::Solved)
                });
                match report.verdict {
                    Verdict::Proven => {
                        return Ok(StepEnd::Proven(Box::new(Proven {
                            candidate: cand,
                            report,
                        })))
                    }
                    Verdict::Counterexample(_) => {
                        pts.extend(report.counterexamples.iter().map(|c| c.e));
                        if let (Some(r), true) = (report.region, opts.sampler.cex_shells > 0) {
                            for c in &report.counterexamples {
                                pts.extend(around_counterexample(&c.e, &r, &opts.sampler));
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
