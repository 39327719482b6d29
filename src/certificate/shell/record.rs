//! What the search reports while it runs: one [`StepRecord`] per attempted step, and the
//! [`Event`]s an observer receives.

use std::fmt;

use serde::Serialize;

use crate::certificate::basis::Basis;
use crate::certificate::bnb::Verdict;

use super::outcome::StageReport;

/// How the SDP of an attempt ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SdpResult {
    /// Solved: a candidate `P`.
    Solved,
    /// Solved, but no small shift of the diagonal makes `P` exactly PSD: no candidate.
    SolvedNotPsd,
    /// Clarabel's certificate of primal infeasibility: no `P` fits the samples.
    PrimalInfeasible,
    /// Clarabel's certificate of dual infeasibility.
    DualInfeasible,
    /// The solver stopped without an answer (Clarabel's status name): recorded, never read
    /// as infeasibility; the step goes on with a smaller trust region.
    SolverFailure(&'static str),
}

impl fmt::Display for SdpResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SdpResult::Solved => "solved",
            SdpResult::SolvedNotPsd => "solved_not_psd",
            SdpResult::PrimalInfeasible => "primal_infeasible",
            SdpResult::DualInfeasible => "dual_infeasible",
            SdpResult::SolverFailure(status) => status,
        })
    }
}

/// What the verifier said of an attempt's candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Checked {
    /// Proven: the step is accepted.
    Proven,
    /// Refuted at a point: the point joins the samples.
    Counterexample,
    /// Undecided within the verifier's budget.
    Inconclusive,
}

impl Checked {
    /// The kind of a verifier's verdict.
    pub fn of(v: &Verdict) -> Checked {
        match v {
            Verdict::Proven => Checked::Proven,
            Verdict::Counterexample(_) => Checked::Counterexample,
            Verdict::Inconclusive(_) => Checked::Inconclusive,
        }
    }
}

impl fmt::Display for Checked {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Checked::Proven => "proven",
            Checked::Counterexample => "counterexample",
            Checked::Inconclusive => "inconclusive",
        })
    }
}

/// One attempted step: an SDP and, when it gave a candidate, the verifier's verdict.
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
    /// How the SDP ended.
    pub sdp: SdpResult,
    /// The verifier's verdict, if it ran.
    pub verdict: Option<Checked>,
    /// Verifier cells, if it ran.
    pub cells: u64,
    /// f64 bound `1/√t*` of the candidate, if any (NaN otherwise).
    pub bound: f64,
    /// Seconds (SDP + verifier).
    pub time_s: f64,
    /// Seconds of the SDP (all active-set rounds).
    pub sdp_s: f64,
    /// Sampled rows in the last SDP solved.
    pub sdp_rows: usize,
    /// SDP solves of the active-set loop.
    pub sdp_rounds: usize,
    /// The verifier's counterexamples (added to the samples of the next solve).
    pub counterexamples: Vec<[f64; 3]>,
}

impl StepRecord {
    /// An attempt whose SDP ended as `sdp`, before anything else is known: no verifier run,
    /// times, rows and rounds 0 (the step sets what it learns by struct update).
    pub(crate) fn attempt(
        m_sigma: f64,
        alpha: f64,
        rho: f64,
        samples: usize,
        sdp: SdpResult,
    ) -> Self {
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

/// Which line of a plan an event comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// The plan's walk (its classes in order).
    Walk,
    /// The branch of this basis (after the walk).
    Branch(Basis),
}

/// What the search tells an observer while it runs (from the driver's threads in turn: an
/// observer is called by one thread at a time).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum Event<'a> {
    /// The E1 seed at this `M_σ` was proven by the verifier: the walk starts.
    Seeded {
        /// Its `M_σ`.
        m_sigma: f64,
    },
    /// A step was attempted in a stage of this basis.
    Step {
        /// The line.
        line: Line,
        /// The stage's basis.
        basis: Basis,
        /// The attempt.
        record: &'a StepRecord,
    },
    /// A stage ended.
    StageDone {
        /// The line.
        line: Line,
        /// Its report.
        report: &'a StageReport,
    },
    /// A candidate was exported (proof, bounds, full re-verification).
    Exported {
        /// The line.
        line: Line,
        /// The candidate's basis.
        basis: Basis,
        /// Seconds.
        time_s: f64,
    },
}
