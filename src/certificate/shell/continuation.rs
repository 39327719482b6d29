//! The two loops of the search, each from a proven candidate and each accepting only what
//! the verifier proved: the homotopy in `M_σ` ([`continue_in_m_sigma`]) and the shrinking of
//! the bound at fixed Θ ([`shrink`]). A budget that ends is "none found", never "none exists".

use std::time::Instant;

use crate::model::ParamBox;

use super::bound::lin_bound;
use super::error::SearchError;
use super::options::SearchOptions;
use super::outcome::{Proven, StopReason};
use super::record::StepRecord;
use super::step::{step, Limits, StepEnd};

/// Weight of `t / t_prev` in [`shrink`]: the bound dominates the margin term.
const SHRINK_WEIGHT: f64 = 100.0;

/// The attempts of a loop so far.
#[derive(Default)]
struct Tally {
    solves: usize,
    trace: Vec<StepRecord>,
}

/// One [`step`] whose attempts go to `tally` and to `on_step` as they are made.
fn traced_step(
    best: &Proven,
    pbox: &ParamBox,
    bound_weight: f64,
    opts: &SearchOptions,
    limits: &Limits,
    tally: &mut Tally,
    on_step: &mut dyn FnMut(&StepRecord),
) -> Result<StepEnd, SearchError> {
    let mut record = |r: StepRecord| {
        on_step(&r);
        tally.trace.push(r);
    };
    step(
        best,
        pbox,
        bound_weight,
        opts,
        limits,
        &mut tally.solves,
        &mut record,
    )
}

/// What a loop gives.
#[derive(Debug, Clone)]
pub(crate) struct LoopResult {
    /// The best proven candidate (the start if nothing better was proven).
    pub best: Proven,
    /// Why it stopped.
    pub stop: StopReason,
    /// Every attempt.
    pub trace: Vec<StepRecord>,
    /// SDP solves.
    pub solves: usize,
}

/// The homotopy in `M_σ` from `start` towards `target` with steps from `first_step` (grown by
/// 1.5 after a proven step, halved after a failed one) down to `min_step`: the proven
/// candidate with the largest `M_σ` reached.
pub(crate) fn continue_in_m_sigma(
    start: &Proven,
    target: f64,
    (first_step, min_step): (f64, f64),
    opts: &SearchOptions,
    limits: &Limits,
    on_step: &mut dyn FnMut(&StepRecord),
) -> Result<LoopResult, SearchError> {
    let mut best = start.clone();
    let mut tally = Tally::default();
    let mut h = first_step;
    let mut stop = StopReason::TargetReached;
    while best.m_sigma() < target {
        // the limits first: a step cut short by them halves h too, and is no failed step
        if let Some(why) = limits.exhausted(tally.solves) {
            stop = why;
            break;
        }
        if h < min_step {
            stop = StopReason::StepFloor {
                min_step,
                at: best.m_sigma(),
            };
            break;
        }
        let pbox = best
            .candidate
            .pbox
            .with_m_sigma((best.m_sigma() + h).min(target))?;
        match traced_step(
            &best,
            &pbox,
            opts.step.bound_weight,
            opts,
            limits,
            &mut tally,
            on_step,
        )? {
            StepEnd::Proven(p) => {
                best = *p;
                h *= 1.5;
            }
            StepEnd::Failed => h *= 0.5,
            StepEnd::NoSamples(why) => {
                stop = why;
                break;
            }
        }
    }
    if best.m_sigma() >= target {
        stop = StopReason::TargetReached;
    }
    Ok(LoopResult {
        best,
        stop,
        trace: tally.trace,
        solves: tally.solves,
    })
}

/// At fixed Θ, repeats the step with the bound as objective (weight [`SHRINK_WEIGHT`]) while
/// it proves a smaller `1/√t*`, at most `rounds` accepted steps and only while the bound is
/// above `until_bound`: the proven candidate with the
/// smallest bound (the start when no step made it smaller).
pub(crate) fn shrink(
    start: &Proven,
    (rounds, until_bound): (usize, f64),
    opts: &SearchOptions,
    limits: &Limits,
    on_step: &mut dyn FnMut(&StepRecord),
) -> Result<LoopResult, SearchError> {
    let mut best = start.clone();
    let mut tally = Tally::default();
    let mut stop = StopReason::RoundsDone { rounds };
    let mut bound = lin_bound(&best.candidate);
    let pbox: ParamBox = best.candidate.pbox;
    for _ in 0..rounds {
        if bound <= until_bound {
            stop = StopReason::BoundReached {
                bound,
                target: until_bound,
            };
            break;
        }
        if let Some(why) = limits.exhausted(tally.solves) {
            stop = why;
            break;
        }
        match traced_step(
            &best,
            &pbox,
            SHRINK_WEIGHT,
            opts,
            limits,
            &mut tally,
            on_step,
        )? {
            StepEnd::NoSamples(why) => {
                stop = why;
                break;
            }
            StepEnd::Proven(p) => {
                let b = lin_bound(&p.candidate);
                let gain = bound - b;
                // a proven step whose bound is larger is not kept (the objective trades the
                // bound against the margin)
                if gain > 0.0 {
                    best = *p;
                    bound = b;
                }
                if gain < 1e-4 * bound {
                    stop = StopReason::BoundStoppedImproving;
                    break;
                }
            }
            StepEnd::Failed => {
                stop = StopReason::NoFurtherStep;
                break;
            }
        }
    }
    Ok(LoopResult {
        best,
        stop,
        trace: tally.trace,
        solves: tally.solves,
    })
}

/// A stage's elapsed seconds (for its report).
pub(crate) fn seconds_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64()
}
