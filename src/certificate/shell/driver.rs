//! The one driver of the search: runs a [`NonlinearPlan`] on a box. Parallelism is decided
//! here and nowhere else: the branches run side by side (each deterministic on its own, so
//! the answers do not depend on the threads); the verifier parallelizes its cells below.

use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use crate::certificate::basis::Basis;
use crate::model::{Gains, ParamBox};

use super::bound::lin_bound;
use super::continuation::{continue_in_m_sigma, seconds_since, shrink, LoopResult};
use super::error::SearchError;
use super::export::{export, ShellExport};
use super::options::SearchOptions;
use super::outcome::{
    BranchOutcome, BranchStatus, ExportFailure, NonlinearOutcome, Proven, StageKind, StageReport,
    StopReason, WalkReport, WalkStatus,
};
use super::plan::{Branch, ExportWhen, NonlinearPlan, Stage, Start};
use super::record::{Event, Line, StepRecord};
use super::seed::{prove, seed_at_or_below};
use super::step::Limits;
use super::transform::{can_lift, lift};

/// An observer shared by the driver's threads (one call at a time).
type Observer<'a> = &'a (dyn Fn(&Event<'_>) + Sync);

/// Checks that the search can run on `pbox`: `M_v > 0` (without speed the slip does not act).
pub fn check_box(pbox: &ParamBox) -> Result<(), SearchError> {
    if pbox.m_v() > 0.0 {
        Ok(())
    } else {
        Err(SearchError::Option {
            name: "m_v",
            value: pbox.m_v(),
            rule: "M_v > 0 (without speed the slip does not act)",
        })
    }
}

/// Runs `plan` on `pbox` (its `M_σ` replaced by the plan's target where the plan says so)
/// with the controller `gains`, telling `observer` what happens as it happens.
///
/// Every candidate it reports was proven by the rigorous verifier on the true dynamics, and
/// every certificate it returns was written and re-checked by the full `verify`. A stop below
/// the target is "none found beyond", never "none exists". `Err` for bad input (the plan's
/// [`NonlinearPlan::validate`], a box that is not one) or a breakdown below the search (a
/// malformed SDP); a failed or infeasible SDP is part of the outcome.
pub fn certify_nonlinear<F>(
    gains: &Gains,
    pbox: &ParamBox,
    plan: &NonlinearPlan,
    observer: F,
) -> Result<NonlinearOutcome, SearchError>
where
    F: FnMut(&Event<'_>) + Send,
{
    plan.validate()?;
    let t0 = Instant::now();
    let target = plan.target_m_sigma(pbox.m_sigma());
    check_box(&pbox.with_m_sigma(target)?)?;
    let observer = Mutex::new(observer);
    let emit = |e: &Event<'_>| {
        // a panicking observer poisons the lock: the search goes on without it
        if let Ok(mut f) = observer.lock() {
            f(e)
        }
    };
    let limits = Limits {
        max_solves: plan.budget,
        deadline: plan.time_limit.map(|d| (t0 + d, d.as_secs_f64())),
    };
    let walk = run_walk(gains, pbox, plan, target, &limits, &emit)?;
    let walk_certificate = match (&walk.best, plan.export_walk) {
        (Some(b), true) => Some(export_line(b, plan, Line::Walk, &emit)?),
        _ => None,
    };
    let left = plan.budget.saturating_sub(walk.solves);
    let branches: Vec<BranchOutcome> = plan
        .branches
        .par_iter()
        .map(|b| {
            let limits = Limits {
                max_solves: left,
                ..limits
            };
            run_branch(b, &walk, plan, target, &limits, &emit)
        })
        .collect::<Result<_, _>>()?;
    let solves = walk.solves
        + branches
            .iter()
            .flat_map(|b| &b.stages)
            .map(|s| s.solves)
            .sum::<usize>();
    Ok(NonlinearOutcome {
        target_m_sigma: target,
        walk,
        walk_certificate,
        branches,
        solves,
        time_s: seconds_since(t0),
    })
}

/// A proven start, or how the walk ends without one.
type StartOutcome = Result<Proven, (WalkStatus, StopReason)>;

/// The start of the walk: the proven seed (or given candidate) and its `M_σ`, or why there is
/// none.
fn start(
    gains: &Gains,
    pbox: &ParamBox,
    plan: &NonlinearPlan,
    target: f64,
) -> Result<(Option<f64>, StartOutcome), SearchError> {
    let verifier = &plan.walk[0].options.verifier;
    let (m0, cand) = match &plan.start {
        Start::Candidate(c) => (c.pbox.m_sigma(), (**c).clone()),
        Start::Seed { halvings } => match seed_at_or_below(gains, pbox, target, *halvings)? {
            Some(s) => s,
            None => {
                let down_to = target / f64::from(1u32 << (*halvings).min(31));
                let why = StopReason::NoSeed {
                    from: target,
                    down_to,
                };
                return Ok((None, Err((WalkStatus::NoSeed, why))));
            }
        },
    };
    Ok((
        Some(m0),
        prove(&cand, verifier)?.ok_or((
            WalkStatus::SeedNotProven,
            StopReason::SeedNotProven { m_sigma: m0 },
        )),
    ))
}

/// The walk of the plan: its classes in order, each from the furthest proven candidate, each
/// only while the target is not reached.
fn run_walk(
    gains: &Gains,
    pbox: &ParamBox,
    plan: &NonlinearPlan,
    target: f64,
    limits: &Limits,
    emit: Observer<'_>,
) -> Result<WalkReport, SearchError> {
    let t0 = Instant::now();
    let (seed_m_sigma, start) = start(gains, pbox, plan, target)?;
    let mut walk = WalkReport {
        status: WalkStatus::Stalled,
        seed_m_sigma,
        stages: Vec::new(),
        stop: StopReason::TargetReached,
        failed_at: None,
        solves: 0,
        best: None,
        time_s: 0.0,
    };
    let mut best = match start {
        Ok(p) => p,
        Err((status, why)) => {
            walk.status = status;
            walk.stop = why;
            walk.time_s = seconds_since(t0);
            return Ok(walk);
        }
    };
    let m0 = seed_m_sigma.unwrap_or(target);
    emit(&Event::Seeded { m_sigma: m0 });
    let last = plan.walk.len() - 1;
    for (k, class) in plan.walk.iter().enumerate() {
        if best.m_sigma() >= target {
            break;
        }
        let from = best.m_sigma();
        let left = limits.max_solves.saturating_sub(walk.solves);
        if left == 0 {
            walk.stop = StopReason::Budget {
                solves: limits.max_solves,
            };
            break;
        }
        // the classes before the last leave it its share of the budget
        let reserve = match plan.reserve_last {
            Some(r) if k < last => r.most.min(limits.max_solves / r.divisor),
            _ => 0,
        };
        let Some(left) = left.checked_sub(reserve).filter(|&l| l > 0) else {
            let mut report = starting(StageKind::Walk, class.basis, &best);
            report.stop = StopReason::NoBudgetLeft;
            emit(&Event::StageDone {
                line: Line::Walk,
                report: &report,
            });
            walk.stages.push(report);
            continue;
        };
        let stage_limits = Limits {
            max_solves: left,
            ..*limits
        };
        let (report, proven) = walk_stage(
            &best,
            class.basis,
            &class.options,
            (target, m0),
            &stage_limits,
            Line::Walk,
            emit,
        )?;
        walk.solves += report.solves;
        walk.stop = report.stop.clone();
        let (reached, failed_at) = (report.reached_m_sigma, report.failed_at);
        walk.stages.push(report);
        match proven {
            // the previous class's candidate is kept when the richer class gets no further
            // (the lifted V is the same function: the simpler basis says so)
            Some(p) => {
                walk.failed_at = failed_at;
                if reached > from {
                    best = p;
                }
            }
            // the lift was not proven: the walk ends with the previous class
            None => break,
        }
    }
    if best.m_sigma() >= target {
        walk.status = WalkStatus::Reached;
        walk.failed_at = None;
        walk.stop = StopReason::TargetReached;
    }
    walk.best = Some(best);
    walk.time_s = seconds_since(t0);
    Ok(walk)
}

/// The report of a stage of `kind` in `basis` about to start from `from`, before it ran.
fn starting(kind: StageKind, basis: Basis, from: &Proven) -> StageReport {
    StageReport {
        kind,
        basis,
        from_m_sigma: from.m_sigma(),
        reached_m_sigma: from.m_sigma(),
        failed_at: None,
        stop: StopReason::TargetReached,
        solves: 0,
        attempts: 0,
        bound: [lin_bound(&from.candidate); 2],
        time_s: 0.0,
    }
}

/// The smallest attempted `M_σ` of `trace` above `reached`.
fn failed_beyond(trace: &[StepRecord], reached: f64) -> Option<f64> {
    trace
        .iter()
        .map(|r| r.m_sigma)
        .filter(|&m| m > reached)
        .fold(None, |a: Option<f64>, m| Some(a.map_or(m, |a| a.min(m))))
}

/// One walk stage: `from` written in `basis` (proven again when lifted) and continued towards
/// the target. `None` when the lifted `V` was not proven.
fn walk_stage(
    from: &Proven,
    basis: Basis,
    options: &SearchOptions,
    (target, seed): (f64, f64),
    limits: &Limits,
    line: Line,
    emit: Observer<'_>,
) -> Result<(StageReport, Option<Proven>), SearchError> {
    let ts = Instant::now();
    let from_m = from.m_sigma();
    let mut report = starting(StageKind::Walk, basis, from);
    let start = if from.candidate.basis == basis {
        from.clone()
    } else {
        match prove(&lift(&from.candidate, basis)?, &options.verifier)? {
            Some(p) => p,
            None => {
                report.stop = StopReason::LiftNotProven {
                    from: from.candidate.basis,
                    to: basis,
                };
                report.time_s = seconds_since(ts);
                emit(&Event::StageDone {
                    line,
                    report: &report,
                });
                return Ok((report, None));
            }
        }
    };
    let steps = options.walk.resolve(target, from_m, seed);
    let mut on_step = |r: &StepRecord| {
        emit(&Event::Step {
            line,
            basis,
            record: r,
        })
    };
    let res = continue_in_m_sigma(&start, target, steps, options, limits, &mut on_step)?;
    finish_report(&mut report, &res, ts);
    report.failed_at = failed_beyond(&res.trace, report.reached_m_sigma);
    emit(&Event::StageDone {
        line,
        report: &report,
    });
    Ok((report, Some(res.best)))
}

/// Fills a report from a loop's result.
fn finish_report(report: &mut StageReport, res: &LoopResult, ts: Instant) {
    report.reached_m_sigma = res.best.m_sigma();
    report.stop = res.stop.clone();
    report.solves = res.solves;
    report.attempts = res.trace.len();
    report.bound[1] = lin_bound(&res.best.candidate);
    report.time_s = seconds_since(ts);
}

/// One branch from the walk's end (the plan's module page).
fn run_branch(
    branch: &Branch,
    walk: &WalkReport,
    plan: &NonlinearPlan,
    target: f64,
    limits: &Limits,
    emit: Observer<'_>,
) -> Result<BranchOutcome, SearchError> {
    let line = Line::Branch(branch.basis);
    let mut out = BranchOutcome {
        basis: branch.basis,
        status: BranchStatus::NoSeed,
        stages: Vec::new(),
    };
    let Some(q) = &walk.best else {
        out.status = BranchStatus::NoStart(walk.stop.clone());
        return Ok(out);
    };
    if !can_lift(q.candidate.basis, branch.basis) {
        return Ok(out); // NoSeed: the walk's V is not a function of this basis
    }
    let same_basis = q.candidate.basis == branch.basis;
    let at_target = |p: &Proven| p.m_sigma() >= target;
    if !same_basis && at_target(q) && !branch.shrinks() && branch.export == ExportWhen::AtTarget {
        // the lift is the same function of e: the walk's certificate says it all
        out.status = BranchStatus::SameAsWalk;
        return Ok(out);
    }
    let seed = walk.seed_m_sigma.unwrap_or(target);
    let verifier = branch
        .stages
        .iter()
        .find_map(|s| match s {
            Stage::Walk(o) => Some(&o.verifier),
            Stage::Shrink(_) => None,
        })
        .unwrap_or(&plan.export);
    let mut best = if same_basis {
        q.clone()
    } else {
        match prove(&lift(&q.candidate, branch.basis)?, verifier)? {
            Some(p) => p,
            None => {
                out.status = BranchStatus::NoneFound {
                    reached: q.m_sigma(),
                    from: q.m_sigma(),
                    stop: StopReason::LiftNotProven {
                        from: q.candidate.basis,
                        to: branch.basis,
                    },
                };
                return Ok(out);
            }
        }
    };
    // the walk's stall, for a branch in its basis that takes no steps of its own
    let mut last_walk: Option<(f64, StopReason)> = (!at_target(&best)).then(|| {
        (
            seed,
            walk.stages
                .first()
                .map_or(walk.stop.clone(), |s| s.stop.clone()),
        )
    });
    for stage in &branch.stages {
        if matches!(stage, Stage::Shrink(_))
            && !at_target(&best)
            && branch.export == ExportWhen::AtTarget
        {
            break; // shrinking below the target gives nothing to report
        }
        let ts = Instant::now();
        let mut report = starting(StageKind::Walk, branch.basis, &best);
        let mut on_step = |r: &StepRecord| {
            emit(&Event::Step {
                line,
                basis: branch.basis,
                record: r,
            })
        };
        let res = match stage {
            Stage::Walk(o) => {
                let steps = o.walk.resolve(target, best.m_sigma(), seed);
                continue_in_m_sigma(&best, target, steps, o, limits, &mut on_step)?
            }
            Stage::Shrink(s) => {
                report.kind = StageKind::Shrink;
                // shrink rounds are bounded by their count (and the plan's whole budget)
                let shrink_limits = Limits {
                    max_solves: plan.budget,
                    ..*limits
                };
                let rounds = (s.rounds, s.until_bound);
                shrink(&best, rounds, &s.options, &shrink_limits, &mut on_step)?
            }
        };
        finish_report(&mut report, &res, ts);
        if report.kind == StageKind::Walk {
            report.failed_at = failed_beyond(&res.trace, report.reached_m_sigma);
            last_walk = Some((report.from_m_sigma, report.stop.clone()));
        }
        emit(&Event::StageDone {
            line,
            report: &report,
        });
        out.stages.push(report);
        best = res.best;
        if !at_target(&best) && branch.export == ExportWhen::AtTarget {
            break;
        }
    }
    if !at_target(&best) && branch.export == ExportWhen::AtTarget {
        let (from, stop) = last_walk.unwrap_or((seed, walk.stop.clone()));
        out.status = BranchStatus::NoneFound {
            reached: best.m_sigma(),
            from,
            stop,
        };
        return Ok(out);
    }
    out.status = match export_line(&best, plan, line, emit)? {
        Ok(c) => BranchStatus::Certified(c),
        Err(f) => BranchStatus::ExportFailed(f),
    };
    Ok(out)
}

/// The export of a line's proven candidate (proof, bounds, full re-verification).
fn export_line(
    best: &Proven,
    plan: &NonlinearPlan,
    line: Line,
    emit: Observer<'_>,
) -> Result<Result<Box<crate::certificate::format::Certificate>, ExportFailure>, SearchError> {
    let te = Instant::now();
    let out = match export(&best.candidate, &plan.export)? {
        ShellExport::Certified(c) => Ok(c),
        ShellExport::Refuted(x) => Err(ExportFailure::Refuted { e: x.e }),
        ShellExport::Inconclusive(why) => Err(ExportFailure::Inconclusive(why)),
    };
    emit(&Event::Exported {
        line,
        basis: best.candidate.basis,
        time_s: seconds_since(te),
    });
    Ok(out)
}
