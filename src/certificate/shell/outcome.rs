//! What a search gives: proven candidates, why each stage stopped, and the certificates.
//! Outcomes, not errors: "none found" is a [`StopReason`], never a proof that none exists.

use std::fmt;

use serde::Serialize;

use crate::certificate::basis::{Basis, ShellCandidate};
use crate::certificate::bnb::ShellReport;
use crate::certificate::format::{Certificate, ShellClaims};

use super::export::NotExported;

/// A candidate with the verifier's report proving it.
#[derive(Debug, Clone, PartialEq)]
pub struct Proven {
    /// The candidate (its box is the one proven).
    pub candidate: ShellCandidate,
    /// The verifier's report (proven).
    pub report: ShellReport,
}

impl Proven {
    /// The `M_σ` of the proven box.
    pub fn m_sigma(&self) -> f64 {
        self.candidate.pbox.m_sigma()
    }
}

/// Why a stage (or the walk, or a line of the plan) stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// The target `M_σ` is proven.
    TargetReached,
    /// The budget of SDP solves is spent.
    Budget {
        /// The budget.
        solves: usize,
    },
    /// The time limit passed; what was proven before stays proven.
    TimeLimit {
        /// The limit in seconds.
        seconds: f64,
    },
    /// The step in `M_σ` fell below the floor.
    StepFloor {
        /// The floor.
        min_step: f64,
        /// The last proven `M_σ`.
        at: f64,
    },
    /// The sampler found no point of the band: the walk cannot go on from this `V` (rays
    /// start inside the band once `V` at their origin is `≥ 1 − β`).
    NoSamples {
        /// Lower level of the band, `1 − β`.
        lo: f64,
        /// Upper level, `γ_b (1 + β)`.
        hi: f64,
        /// The rays' origin.
        origin: [f64; 3],
        /// `V` there.
        v_origin: f64,
    },
    /// The previous class's `V` written in this basis was not proven (verifier budget).
    LiftNotProven {
        /// The previous class.
        from: Basis,
        /// This stage's basis.
        to: Basis,
    },
    /// No budget was left for this stage after the reserve of the last class.
    NoBudgetLeft,
    /// A shrink stage ran all its rounds.
    RoundsDone {
        /// The rounds.
        rounds: usize,
    },
    /// A shrink stage reached the bound it was asked for.
    BoundReached {
        /// The f64 ball bound reached.
        bound: f64,
        /// The bound asked for.
        target: f64,
    },
    /// A shrink round gained less than 1e-4 of the bound.
    BoundStoppedImproving,
    /// A shrink round proved nothing.
    NoFurtherStep,
    /// E1 certifies no ellipsoid on the box for any `M_σ` tried: no seed.
    NoSeed {
        /// The largest `M_σ` tried.
        from: f64,
        /// The smallest.
        down_to: f64,
    },
    /// The E1 seed was not proven by the shell verifier (budget).
    SeedNotProven {
        /// Its `M_σ`.
        m_sigma: f64,
    },
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::TargetReached => write!(f, "target reached"),
            StopReason::Budget { solves } => write!(f, "budget of {solves} SDP solves spent"),
            StopReason::TimeLimit { seconds } => write!(f, "time limit of {seconds} s passed"),
            StopReason::StepFloor { min_step, at } => {
                write!(f, "step in M_σ below {min_step} at M_σ = {at}")
            }
            StopReason::NoSamples {
                lo,
                hi,
                origin: o,
                v_origin,
            } => write!(
                f,
                "no sample of the band {{{lo} ≤ V ≤ {hi}}} on rays from ({}, {}, {}), where V = \
                 {v_origin} (rays start inside the band once V there is ≥ 1 − β; \
                 rays from V's minimizer (RayOrigin::Minimizer) avoid it)",
                o[0], o[1], o[2]
            ),
            StopReason::LiftNotProven { from, to } => write!(
                f,
                "the {}'s V written in the {} basis was not proven (verifier budget)",
                from.name(),
                to.name()
            ),
            StopReason::NoBudgetLeft => {
                write!(f, "no budget left after the last class's reserve")
            }
            StopReason::RoundsDone { rounds } => write!(f, "{rounds} rounds done"),
            StopReason::BoundReached { bound, target } => {
                write!(f, "bound {bound} ≤ target {target}")
            }
            StopReason::BoundStoppedImproving => write!(f, "the bound stopped improving"),
            StopReason::NoFurtherStep => write!(f, "no further step proven"),
            StopReason::NoSeed { from, down_to } => write!(
                f,
                "E1 certifies no ellipsoid on the box for M_σ from {from} down to {down_to}"
            ),
            StopReason::SeedNotProven { m_sigma } => write!(
                f,
                "the E1 seed at M_σ = {m_sigma} was not proven by the shell verifier (budget)"
            ),
        }
    }
}

/// What a stage did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StageKind {
    /// Steps in `M_σ` towards the target.
    Walk,
    /// Bound shrinking at fixed Θ.
    Shrink,
}

/// One stage of a plan, as it ran.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageReport {
    /// What it did.
    pub kind: StageKind,
    /// Its basis.
    pub basis: Basis,
    /// Where it started (a proven `M_σ`).
    pub from_m_sigma: f64,
    /// The largest `M_σ` it proved.
    pub reached_m_sigma: f64,
    /// The smallest `M_σ` above `reached_m_sigma` it tried and could not prove.
    pub failed_at: Option<f64>,
    /// Why it stopped.
    pub stop: StopReason,
    /// SDP solves.
    pub solves: usize,
    /// Attempted steps (each an SDP and, when solved, a proof).
    pub attempts: usize,
    /// f64 ball bound `1/√t*` of `{V ≤ 1}` at the start and at the end (for bases that
    /// contain `e` linearly; `∞` without one).
    pub bound: [f64; 2],
    /// Wall-clock seconds.
    pub time_s: f64,
}

/// How the plan's walk ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WalkStatus {
    /// The target itself is proven.
    Reached,
    /// The walk stopped below the target: none found beyond the last proven `M_σ` — not a
    /// proof that none exists.
    Stalled,
    /// E1 certifies no ellipsoid on the box down to the last halving: no start.
    NoSeed,
    /// The E1 seed was not proven by the shell verifier (budget): no start.
    SeedNotProven,
}

/// Why a proven candidate gave no certificate file.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ExportFailure {
    /// The export's proof found a counterexample (the search's proof was of another budget:
    /// a bug if it happens).
    Refuted {
        /// The point.
        e: [f64; 3],
    },
    /// The export could not decide or write it (budget, no region, or the written file failed
    /// its re-check).
    Inconclusive(NotExported),
}

impl fmt::Display for ExportFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExportFailure::Refuted { e } => write!(f, "the candidate was refuted at e = {e:?}"),
            ExportFailure::Inconclusive(why) => write!(f, "{why}"),
        }
    }
}

/// The walk: its classes in order, from the E1 seed towards the target.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkReport {
    /// How it ended.
    pub status: WalkStatus,
    /// The `M_σ` of the E1 seed.
    pub seed_m_sigma: Option<f64>,
    /// The classes walked, in order.
    pub stages: Vec<StageReport>,
    /// Why it stopped (the last stage's reason, or the seed's).
    pub stop: StopReason,
    /// The smallest `M_σ` above the last proven one that was tried and not proven.
    pub failed_at: Option<f64>,
    /// SDP solves.
    pub solves: usize,
    /// The last proven candidate (the furthest in `M_σ`; of the simpler class when a richer
    /// one got no further, the same `V`).
    pub best: Option<Proven>,
    /// Wall-clock seconds.
    pub time_s: f64,
}

/// What one branch of a plan gave.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum BranchStatus {
    /// A certificate at the target, proven, written and re-verified by `verify`.
    Certified(Box<Certificate>),
    /// The walk's own `V` written in this basis (no step, no shrink): the same function, so
    /// the same certificate as the walk's; not exported twice.
    SameAsWalk,
    /// The walk had no start (no seed, or the seed was not proven): why.
    NoStart(StopReason),
    /// The branch's basis cannot hold the walk's `V` (it is not a function of its `z`).
    NoSeed,
    /// No candidate at the target was proven (not a proof that none exists).
    NoneFound {
        /// The largest `M_σ` proven in this branch.
        reached: f64,
        /// Where the branch started.
        from: f64,
        /// Why its last stage stopped.
        stop: StopReason,
    },
    /// A candidate was proven at the target but could not be exported.
    ExportFailed(ExportFailure),
}

/// A branch of a plan, as it ran.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchOutcome {
    /// The branch's basis.
    pub basis: Basis,
    /// What it gave.
    pub status: BranchStatus,
    /// Its stages.
    pub stages: Vec<StageReport>,
}

impl BranchOutcome {
    /// The certificate, if certified.
    pub fn certificate(&self) -> Option<&Certificate> {
        match &self.status {
            BranchStatus::Certified(c) => Some(c),
            _ => None,
        }
    }
}

/// What [`super::certify_nonlinear`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearOutcome {
    /// The target `M_σ`.
    pub target_m_sigma: f64,
    /// The walk.
    pub walk: WalkReport,
    /// The export of the walk's last proven candidate, when the plan asks for it:
    /// `Ok` the certificate, `Err` why there is none.
    pub walk_certificate: Option<Result<Box<Certificate>, ExportFailure>>,
    /// The branches, in the plan's order.
    pub branches: Vec<BranchOutcome>,
    /// SDP solves, all lines.
    pub solves: usize,
    /// Wall-clock seconds (exports included).
    pub time_s: f64,
}

impl NonlinearOutcome {
    /// The certificate a user wants: of the branches' certificates the one with the smallest
    /// `‖e‖` bound (on a tie the later branch: the plans list the simpler bases last, and a
    /// lifted `V` is the same function), else the walk's.
    pub fn certificate(&self) -> Option<&Certificate> {
        let radius = |c: &Certificate| c.shell_claims().map_or(f64::INFINITY, |s| s.radius);
        let best = self
            .branches
            .iter()
            .rev()
            .filter_map(BranchOutcome::certificate)
            .fold(None::<&Certificate>, |acc, c| match acc {
                Some(a) if radius(a) <= radius(c) => Some(a),
                _ => Some(c),
            });
        best.or(match &self.walk_certificate {
            Some(Ok(c)) => Some(c),
            _ => None,
        })
    }

    /// The claims of [`NonlinearOutcome::certificate`].
    pub fn claims(&self) -> Option<&ShellClaims> {
        self.certificate().and_then(Certificate::shell_claims)
    }

    /// The largest `M_σ` proven by the walk (`None` without a start).
    pub fn proven_m_sigma(&self) -> Option<f64> {
        self.walk.best.as_ref().map(Proven::m_sigma)
    }
}
