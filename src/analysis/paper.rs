//! The paper's reproduction as data: the five simulations of Table 1, Table 2 side by side with
//! the paper's values, both sinc conventions of simulation I, the straight-line equilibria
//! (`docs/math.md §8`), and the certificate analysis (Lemma 1 `§3`, invariant ellipsoids `§4`,
//! on E0 and E1 `§2`) with the falsification runs and the Lemma 1 `M_σ` frontier of the paper's
//! box, and per scenario box the committed shell certificate on the true dynamics (`§9`,
//! [`shell`]).
//!
//! [`reproduce`] computes everything and returns a [`Paper`]: the serializable
//! [`PaperReport`] (what `slipcert paper --json` prints and `report.json` holds), the raw
//! simulation results (for figures) and the certificates found (for export). Nothing here
//! prints, plots or writes files. The independent parts (the simulations, the certificate
//! searches, the stability analysis, the shell falsification) run in parallel on rayon's
//! pool; every result is collected in a fixed order, so the report is the same at any thread
//! count.

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::equilibrium::{straight_line, Equilibrium, EquilibriumError, Stability};
use crate::analysis::falsify::{falsify, FalsifyConfig, FalsifyError, Verdict};
use crate::analysis::frontier::{largest_m_sigma, Frontier};
use crate::analysis::stability::{
    critical, simulate_near, Behaviour, BehaviourConfig, CriticalSearch, Parameter, StabilityError,
};
use crate::certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome};
use crate::certificate::CertificateError;
use crate::certificate::{certify, Certificate, Lemma1Config, Lemma1Outcome};
use crate::embedding::Embedding;
use crate::model::{Gains, ModelError, ParamBox};
use crate::sim::scenario::PaperRow;
use crate::sim::{simulate, Sampling, Scenario, SimConfig, SimError, SimResult, SincConvention};

pub mod shell;

pub use shell::{
    shell_falsify_config, EmbeddedShell, ProofCheck, ShellCertificateReport, ShellFalsification,
    ShellScenarioResult, ShellScenarioRow, EMBEDDED_SHELL_CERTIFICATES,
};

/// The `schema` of a [`PaperReport`].
pub const REPORT_SCHEMA: &str = "slipcert-paper-report/2";

/// Start (s) of the steady part of the paper's reference (18): a straight line from here on.
pub const STEADY_FROM: f64 = 50.0;

/// Relative width of the final bracket of every `M_σ` frontier in the report.
pub const FRONTIER_REL_TOL: f64 = 1e-3;

/// Row I of Table 2 cannot tell the sinc conventions apart when both runs stay below this
/// `‖e‖` over the window (the integration tolerance is `1e−12`).
pub const SINC_INDISTINGUISHABLE: f64 = 1e-9;

/// Settings of [`reproduce`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperConfig {
    /// Sampling of the five simulations (what the caller needs for figures; the report itself
    /// needs only the window statistics, which every sampling yields).
    pub sampling: Sampling,
    /// Re-run the proofs of the embedded shell certificates ([`EMBEDDED_SHELL_CERTIFICATES`],
    /// the branch and bound of `verify`: several seconds of CPU for the three quartic
    /// certificates); otherwise they are reported as committed, proven by `slipcert verify`
    /// (which the test suite runs on every committed file).
    pub reprove_shell: bool,
}

impl Default for PaperConfig {
    /// [`Sampling::default`]: no output samples; the shell proofs are not re-run.
    fn default() -> Self {
        PaperConfig {
            sampling: Sampling::default(),
            reprove_shell: false,
        }
    }
}

/// Errors of [`reproduce`]: bad settings or a failure below (none occur for the defaults).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PaperError {
    /// A simulation failed.
    #[error("simulation {scenario}: {source}")]
    Simulation {
        /// Which (`I`…`V`, with the convention for the second run of I).
        scenario: String,
        /// Why.
        source: SimError,
    },
    /// A box could not be formed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A certificate search failed (settings, not outcomes).
    #[error(transparent)]
    Certificate(#[from] CertificateError),
    /// A falsification run failed.
    #[error(transparent)]
    Falsify(#[from] FalsifyError),
    /// An equilibrium could not be computed.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// The stability analysis of an equilibrium failed.
    #[error(transparent)]
    Stability(#[from] StabilityError),
    /// An embedded shell certificate is malformed (a build with a broken committed file).
    #[error("embedded certificate {file}: {reason}")]
    Embedded {
        /// Its file name.
        file: &'static str,
        /// What is wrong.
        reason: String,
    },
}

/// One finished paper simulation.
#[derive(Debug, Clone)]
pub struct PaperRun {
    /// Which.
    pub scenario: Scenario,
    /// Its configuration.
    pub config: SimConfig,
    /// Its result.
    pub result: SimResult,
}

/// A certificate found by [`reproduce`], with the file name the report refers to it by.
#[derive(Debug, Clone, PartialEq)]
pub struct FoundCertificate {
    /// File name (no folder), e.g. `cert_ii_steady_ellipsoid_e0.json`: the `file` field of
    /// the report's results.
    pub file: String,
    /// The exactly verified certificate.
    pub certificate: Certificate,
}

/// Everything [`reproduce`] computed.
#[derive(Debug, Clone)]
pub struct Paper {
    /// The report (serializable).
    pub report: PaperReport,
    /// The five simulations I–V (normalized sinc), with the samples asked for.
    pub runs: Vec<PaperRun>,
    /// Simulation I with the unnormalized sinc.
    pub unnormalized_i: SimResult,
    /// Every certificate found, in report order.
    pub certificates: Vec<FoundCertificate>,
    /// The embedded shell certificates as `(file name, committed JSON text)`, to be written
    /// next to the report (so that `slipcert verify` can be run on them).
    pub shell_files: Vec<(String, String)>,
}

/// The whole report. Field order is the order of `slipcert paper`'s text output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperReport {
    /// [`REPORT_SCHEMA`].
    pub schema: &'static str,
    /// The controller gains of every simulation and certificate.
    pub gains: GainsReport,
    /// Initial robot posture of every simulation.
    pub q0_pos: [f64; 3],
    /// Final time (s) of every simulation.
    pub t_end: f64,
    /// The five simulations, what they are and what they did.
    pub scenarios: Vec<ScenarioReport>,
    /// Table 2, one row per simulation.
    pub table2: Vec<Table2Row>,
    /// Simulation I under both sinc conventions.
    pub sinc_conventions: SincComparison,
    /// The straight-line equilibria of the simulations with constant slip there.
    pub equilibria: Vec<EquilibriumReport>,
    /// Certificates, frontiers and falsification.
    pub certificates: CertificateReport,
    /// Per scenario box with slip, the committed shell certificate on the true dynamics.
    pub shell_certificates: ShellCertificateReport,
}

/// Controller gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GainsReport {
    /// `k1`.
    pub k1: f64,
    /// `k2`.
    pub k2: f64,
    /// `k3`.
    pub k3: f64,
}

/// Window statistics of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowReport {
    /// Window start (s).
    pub t0: f64,
    /// Window end (s).
    pub t1: f64,
    /// Componentwise minimum of `e`.
    pub min: [f64; 3],
    /// Componentwise maximum of `e`.
    pub max: [f64; 3],
    /// Largest `‖e‖₂`.
    pub max_norm: f64,
}

impl WindowReport {
    /// Largest `|e_i|` over the window.
    pub fn max_abs(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.min[i].abs().max(self.max[i].abs()))
    }
}

/// One simulation of Table 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioReport {
    /// `I`…`V`.
    pub name: &'static str,
    /// The reference inputs, described.
    pub reference: String,
    /// The slip, described.
    pub slip: String,
    /// Integrator step attempts.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Time reached (s).
    pub t_reached: f64,
    /// `e(t_reached)`.
    pub final_error: [f64; 3],
    /// The steady-state window (`None`: not reached).
    pub window: Option<WindowReport>,
    /// Why the run diverged, if it did.
    pub diverged: Option<String>,
}

/// What the paper prints in Table 2 for one simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PaperValues {
    /// `e(800)`.
    Final {
        /// The printed values.
        e: [f64; 3],
    },
    /// Oscillatory: min and max of each component over the window.
    Envelope {
        /// Minima.
        min: [f64; 3],
        /// Maxima.
        max: [f64; 3],
    },
    /// No row: the robot spins away.
    SpinsAway,
}

/// Relative deviation `(ours − paper)/|paper|` of a Table 2 row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Deviation {
    /// Of `e(800)`.
    Final {
        /// Per component.
        e: [f64; 3],
    },
    /// Of the window extremes.
    Envelope {
        /// Of the minima.
        min: [f64; 3],
        /// Of the maxima.
        max: [f64; 3],
    },
}

/// One row of Table 2: ours next to the paper's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table2Row {
    /// `I`…`V`.
    pub simulation: &'static str,
    /// The paper's values.
    pub paper: PaperValues,
    /// Our `e(800)` (or at the time reached).
    pub final_error: [f64; 3],
    /// Our window statistics.
    pub window: Option<WindowReport>,
    /// Why our run diverged, if it did.
    pub diverged: Option<String>,
    /// Relative deviation (`None` for no paper row, or no window reached).
    pub deviation: Option<Deviation>,
    /// Envelope rows: whether the paper's `e2`, `e3` extremes lie inside our envelope.
    pub paper_envelope_inside: Option<bool>,
}

/// Simulation I under one sinc convention.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SincRun {
    /// The convention, described.
    pub convention: &'static str,
    /// `e(800)`.
    pub final_error: [f64; 3],
    /// Largest `‖e‖` over the window.
    pub window_max_norm: Option<f64>,
}

/// Simulation I under both sinc conventions against the paper's row I.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SincComparison {
    /// The paper's row I.
    pub paper_row: [f64; 3],
    /// `sin(πx)/(πx)` (used for the table and figures), then `sin(x)/x`.
    pub runs: [SincRun; 2],
    /// Both stay below [`SINC_INDISTINGUISHABLE`]: row I cannot tell them apart.
    pub indistinguishable: bool,
}

/// Linear stability type of an equilibrium (see [`Stability`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StabilityKind {
    /// Real negative eigenvalues.
    StableNode,
    /// Negative real parts, a complex pair.
    StableFocus,
    /// A complex pair with positive real part.
    UnstableFocus,
    /// A positive real eigenvalue.
    Unstable,
    /// Largest real part ≈ 0.
    Marginal,
}

impl From<Stability> for StabilityKind {
    fn from(s: Stability) -> Self {
        match s {
            Stability::StableNode => StabilityKind::StableNode,
            Stability::StableFocus => StabilityKind::StableFocus,
            Stability::UnstableFocus => StabilityKind::UnstableFocus,
            Stability::UnstableNode | Stability::Saddle => StabilityKind::Unstable,
            Stability::Marginal => StabilityKind::Marginal,
        }
    }
}

/// A complex number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComplexValue {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// The equilibrium of a simulation's straight part with constant slip (`docs/math.md §8`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EquilibriumReport {
    /// `II`…`V`.
    pub simulation: &'static str,
    /// The straight line's `v_ref`.
    pub v_ref: f64,
    /// The constant slip.
    pub sigma: f64,
    /// The equilibrium error `e*`.
    pub e: [f64; 3],
    /// Eigenvalues of the Jacobian there, by decreasing real part.
    pub eigenvalues: [ComplexValue; 3],
    /// Stability type.
    pub stability: StabilityKind,
    /// Whether locally exponentially stable.
    pub stable: bool,
    /// In words.
    pub description: &'static str,
    /// `max_i |e_i(800) − e*_i|`.
    pub distance_at_end: f64,
    /// The stability boundary along σ at this `v_ref` (first loss of stability in [0, 5]: the
    /// Hopf point for the paper's gains); `None` if there is none.
    pub critical_sigma: Option<f64>,
    /// What the linear analysis predicts, in words.
    pub predicted: &'static str,
    /// What this scenario's simulation does on its final line.
    pub simulated: RunBehaviour,
    /// What the robot does started `1e−3` off `e*` on the straight line
    /// ([`crate::analysis::stability::simulate_near`], default settings).
    pub near_equilibrium: Behaviour,
    /// The prediction and the scenario's simulation agree (stable ⇔ the run settles).
    pub agrees: bool,
}

/// What a scenario's run does over its window, read from its window statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum RunBehaviour {
    /// Every component varies by at most [`SETTLED_SWING`] over the window.
    Settles,
    /// The error keeps oscillating over the window.
    Oscillates {
        /// Componentwise minima over the window.
        min: [f64; 3],
        /// Componentwise maxima.
        max: [f64; 3],
    },
    /// The heading error left `|e3| ≤ 4π`: the robot spins away.
    SpinsAway {
        /// The simulator's sentence.
        reason: String,
    },
    /// The run diverged otherwise.
    Diverges {
        /// The simulator's sentence.
        reason: String,
    },
}

/// Largest swing `max_i (max e_i − min e_i)` over the window of a run that settles.
pub const SETTLED_SWING: f64 = 1e-6;

/// Which part of the paper a box covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoxPart {
    /// The paper's box `v_ref ∈ [0.1, 0.1 + 0.3π]`, `|ω_ref| ≤ 0.7`, `|σ| ≤ 1`.
    Paper,
    /// The whole run of a simulation.
    WholeRun,
    /// A simulation from [`STEADY_FROM`] on (constant inputs).
    Steady,
}

/// A parameter box's bounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoxBounds {
    /// `μ ≤ v_ref`.
    pub mu: f64,
    /// `v_ref ≤ M_v`.
    pub m_v: f64,
    /// `|ω_ref| ≤ M_ω`.
    pub m_omega: f64,
    /// `|σ| ≤ M_σ`.
    pub m_sigma: f64,
}

impl From<&ParamBox> for BoxBounds {
    fn from(b: &ParamBox) -> Self {
        BoxBounds {
            mu: b.mu(),
            m_v: b.m_v(),
            m_omega: b.m_omega(),
            m_sigma: b.m_sigma(),
        }
    }
}

/// Lemma 1 on one box (E0: local).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Lemma1Result {
    /// Exactly verified.
    Certified {
        /// Ultimate bound `u_b`; `None` when not admissible (Lemma 1 promises no bound).
        u_b: Option<f64>,
        /// The admissible perturbation bound `ρ`.
        rho: f64,
        /// File of the certificate ([`FoundCertificate::file`]).
        file: String,
    },
    /// No common quadratic Lyapunov function exists (infeasible SDP).
    NoCertificate,
    /// The solver failed.
    Inconclusive {
        /// Why.
        reason: String,
    },
}

/// Why a "not found" ellipsoid search failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum NotFoundCause {
    /// The E1 domain iteration found no self-consistent domain with `|e3| < π`.
    NoSelfConsistentDomain,
    /// No `α` gave a feasible SDP.
    NoFeasibleAlpha,
}

/// Why an ellipsoid search was not run on a box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SkipReason {
    /// Lemma 1 proved that no CQLF exists; an invariant ellipsoid would be one.
    NoCqlf,
    /// `δ = M_v M_σ = 0`: no perturbation to bound.
    NoPerturbation,
    /// The E1 search starts from an E0 ellipsoid, and there is none.
    NoE0Ellipsoid,
    /// E1 is searched only on straight-line boxes (the (18) boxes have none at these `M_σ`).
    NotAStraightLine,
}

/// An invariant-ellipsoid search on one box.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
#[non_exhaustive]
pub enum EllipsoidResult {
    /// Exactly verified.
    Certified {
        /// Bound on `‖e‖`.
        radius: f64,
        /// Bounds on `|e_i|`.
        component_bounds: [f64; 3],
        /// File of the certificate ([`FoundCertificate::file`]).
        file: String,
    },
    /// The search found none (not a proof that none exists).
    NotFound {
        /// Why, classified.
        cause: NotFoundCause,
        /// Why, in words.
        reason: String,
    },
    /// The solver failed.
    Inconclusive {
        /// Why.
        reason: String,
    },
    /// Not searched.
    Skipped {
        /// Why not.
        why: SkipReason,
    },
}

impl EllipsoidResult {
    /// The component bounds when certified.
    pub fn component_bounds(&self) -> Option<[f64; 3]> {
        match self {
            EllipsoidResult::Certified {
                component_bounds, ..
            } => Some(*component_bounds),
            _ => None,
        }
    }
}

/// The certificates of one box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxResult {
    /// Short key, e.g. `ii_steady` (used in file names).
    pub key: String,
    /// Label, e.g. `II steady (t ≥ 50 s)`.
    pub label: String,
    /// The simulation it comes from (`None`: the paper's box).
    pub simulation: Option<&'static str>,
    /// Which part.
    pub part: BoxPart,
    /// Whether it is the box of the simulation's steady state (for V: its whole run).
    pub steady_state: bool,
    /// The bounds.
    pub bounds: BoxBounds,
    /// Lemma 1 (E0).
    pub lemma1: Lemma1Result,
    /// Invariant ellipsoid on E0 (local).
    pub ellipsoid_e0: EllipsoidResult,
    /// Invariant ellipsoid on E1 (nonlinear, on its basin).
    pub ellipsoid_e1: EllipsoidResult,
}

/// A bisection bracket on `M_σ`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontierReport {
    /// Upper end of the searched interval.
    pub hi: f64,
    /// Relative width of the final bracket.
    pub rel_tol: f64,
    /// Largest `M_σ` with a certificate.
    pub certified: Option<f64>,
    /// Smallest `M_σ` proven to have none.
    pub refuted: Option<f64>,
    /// Smallest `M_σ` at which the search found none without a proof.
    pub not_found: Option<f64>,
    /// Where the solver failed.
    pub inconclusive: Vec<f64>,
    /// Probes made.
    pub probes: usize,
}

impl FrontierReport {
    fn new(f: Frontier, hi: f64) -> Self {
        FrontierReport {
            hi,
            rel_tol: FRONTIER_REL_TOL,
            certified: f.certified,
            refuted: f.refuted,
            not_found: f.not_found,
            inconclusive: f.inconclusive,
            probes: f.probes,
        }
    }
}

/// What the report's own boxes on one straight line (`v_ref`, `ω_ref = 0`) say about its E1
/// (nonlinear) ellipsoid frontier: the largest `M_σ` among them with an E1 ellipsoid and the
/// smallest where the search found none. Not a bisection: `slipcert frontier --embedding e1
/// --method ellipsoid` finds the largest `M_σ` of a line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StraightLineE1 {
    /// The line's speed.
    pub v_ref: f64,
    /// Largest `M_σ` of a box on this line with an E1 ellipsoid (`None`: no box has one).
    pub certified: Option<f64>,
    /// Smallest `M_σ` of a box on this line where the E1 search found none (`None`: none such).
    pub not_found: Option<f64>,
}

/// Outcome of a falsification run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum FalsifyVerdict {
    /// No trajectory left a certified bound.
    Held,
    /// Trajectories left bounds of a local certificate (allowed).
    LocalExcursions,
    /// A trajectory left a bound of a binding certificate: a bug somewhere.
    Broken,
}

impl From<Verdict> for FalsifyVerdict {
    fn from(v: Verdict) -> Self {
        match v {
            Verdict::Held => FalsifyVerdict::Held,
            Verdict::LocalExcursions => FalsifyVerdict::LocalExcursions,
            Verdict::Broken => FalsifyVerdict::Broken,
        }
    }
}

/// Settings shared by the report's falsification runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FalsifySettings {
    /// Trials per certificate.
    pub trials: usize,
    /// Length of each trial (s).
    pub t_end: f64,
    /// Late window (s) over which the found bounds are measured.
    pub late_window: f64,
    /// Seed.
    pub seed: u64,
}

/// One falsification run of an ellipsoid certificate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FalsificationResult {
    /// [`BoxResult::key`] of the box.
    pub key: String,
    /// [`BoxResult::label`] of the box.
    pub label: String,
    /// `E0` or `E1`.
    pub embedding: &'static str,
    /// Certified bound on `‖e‖`.
    pub certified_norm: Option<f64>,
    /// Largest late `‖e‖` found.
    pub found_norm: Option<f64>,
    /// Certified / found.
    pub norm_ratio: Option<f64>,
    /// The conclusion.
    pub verdict: FalsifyVerdict,
}

/// A simulation's steady state next to the E0 ellipsoid bounds of its steady box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyStateCheck {
    /// `I`…`V`.
    pub simulation: &'static str,
    /// Largest `|e_i|` over the window (`None`: diverged or window not reached).
    pub max_abs: Option<[f64; 3]>,
    /// The E0 ellipsoid bounds `|e_i|` of the steady box, when certified.
    pub e0_component_bounds: Option<[f64; 3]>,
    /// Per component: the simulated amplitude exceeds the E0 (linearization) bound.
    pub outside_e0: [bool; 3],
}

/// The certificate analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertificateReport {
    /// Lemma 1 for the paper's box.
    pub paper_box: BoxResult,
    /// Largest `M_σ` with a Lemma 1 certificate for the paper's box.
    pub lemma1_frontier: FrontierReport,
    /// Each simulation's whole-run box and steady box (when different).
    pub boxes: Vec<BoxResult>,
    /// Settings of the falsification runs.
    pub falsify_settings: FalsifySettings,
    /// Falsification of the ellipsoid certificates of the E1-searched boxes.
    pub falsification: Vec<FalsificationResult>,
    /// The steady states against the E0 bounds.
    pub steady_states: Vec<SteadyStateCheck>,
    /// The E1 ellipsoid results of the straight-line boxes per line, in order of first
    /// appearance.
    pub nonlinear_lines: Vec<StraightLineE1>,
}

/// Falsification settings for the report: fewer, shorter trials than `slipcert falsify`'s
/// defaults (the whole report stays fast).
pub fn falsify_config() -> FalsifyConfig {
    FalsifyConfig {
        trials: 16,
        t_end: 100.0,
        late_window: 40.0,
        ..Default::default()
    }
}

/// Runs the five simulations (and I with the unnormalized sinc) and everything else: the
/// certificate searches, which need only the scenarios' configurations, alongside the
/// simulations; the equilibria and the shell rows, which read the runs, after them.
pub fn reproduce(cfg: &PaperConfig) -> Result<Paper, PaperError> {
    reproduce_with(cfg, |_, _| ()).map(|(paper, ())| paper)
}

/// [`reproduce`], calling `on_runs` with the five runs and I's unnormalized-sinc run as soon
/// as the simulations are done, alongside the rest of the work (e.g. to draw the figures while
/// the certificates are searched); returns its result next to the [`Paper`].
///
/// Everything that does not read a simulation starts at once, in parallel with the
/// simulations: the certificate searches with their falsification runs, the equilibria with
/// their stability analysis, and the falsification of the shell certificates the scenario
/// boxes pick (a function of the certificate alone). What reads the runs (distances to the
/// equilibria, the simulated behaviour, the window amplitudes) is assembled at the end.
pub fn reproduce_with<R: Send>(
    cfg: &PaperConfig,
    on_runs: impl FnOnce(&[PaperRun], &SimResult) -> R + Send,
) -> Result<(Paper, R), PaperError> {
    let jobs = sim_jobs();
    let gains = jobs[0].2.gains;
    let configs: Vec<(Scenario, SimConfig)> = jobs[..Scenario::ALL.len()]
        .iter()
        .map(|(_, s, c)| (*s, c.clone()))
        .collect();
    let scenarios: Vec<Scenario> = configs.iter().map(|(s, _)| *s).collect();
    let (from_runs, (certificates, (analyses, shell_plan))) = rayon::join(
        || -> Result<_, PaperError> {
            let (runs, unnormalized_i) = run_all(jobs, &cfg.sampling)?;
            let hooked = on_runs(&runs, &unnormalized_i);
            Ok((runs, unnormalized_i, hooked))
        },
        || {
            rayon::join(
                || certificate_search(&gains, &configs),
                || {
                    rayon::join(
                        || equilibrium_analyses(&configs),
                        || shell::shell_plan(&gains, &scenarios, cfg.reprove_shell),
                    )
                },
            )
        },
    );
    let (runs, unnormalized_i, hooked) = from_runs?;
    let equilibria = equilibria(analyses?, &runs);
    let (shell_certificates, shell_files) =
        shell::shell_report(&gains, &shell_plan?, &runs, cfg.reprove_shell)?;
    let (certificates, found) = certificate_report(certificates?, &runs);
    let scenarios = runs.iter().map(scenario_report).collect();
    let table2 = runs.iter().map(table2_row).collect();
    let sinc_conventions = sinc_comparison(&runs[0].result, &unnormalized_i);
    let report = PaperReport {
        schema: REPORT_SCHEMA,
        gains: GainsReport {
            k1: gains.k1(),
            k2: gains.k2(),
            k3: gains.k3(),
        },
        q0_pos: runs[0].config.q0_pos,
        t_end: runs[0].config.t_end,
        scenarios,
        table2,
        sinc_conventions,
        equilibria,
        certificates,
        shell_certificates,
    };
    Ok((
        Paper {
            report,
            runs,
            unnormalized_i,
            certificates: found,
            shell_files,
        },
        hooked,
    ))
}

/// The five scenarios plus scenario I with the other sinc convention (last).
fn sim_jobs() -> Vec<(String, Scenario, SimConfig)> {
    let mut jobs: Vec<(String, Scenario, SimConfig)> = Scenario::ALL
        .iter()
        .map(|&s| (s.name().to_string(), s, s.config()))
        .collect();
    jobs.push((
        "I (unnormalized sinc)".to_string(),
        Scenario::I,
        Scenario::I.config_with_sinc(SincConvention::Unnormalized),
    ));
    jobs
}

fn run_all(
    jobs: Vec<(String, Scenario, SimConfig)>,
    sampling: &Sampling,
) -> Result<(Vec<PaperRun>, SimResult), PaperError> {
    // Longest first (IV integrates its spin-away to the end: most of the simulation work), so
    // that it does not start last on a busy pool; collected back in job order.
    let order = [3, 2, 0, 5, 1, 4];
    debug_assert_eq!(order.len(), jobs.len());
    let mut slots: Vec<Option<(String, Scenario, SimConfig)>> =
        jobs.into_iter().map(Some).collect();
    let ordered: Vec<(usize, (String, Scenario, SimConfig))> = order
        .iter()
        .map(|&i| (i, slots[i].take().expect("each job once")))
        .collect();
    let mut done = ordered
        .into_par_iter()
        .with_max_len(1)
        .map(|(i, (name, scenario, config))| {
            let result = simulate(&config, sampling).map_err(|source| PaperError::Simulation {
                scenario: name,
                source,
            })?;
            Ok((
                i,
                PaperRun {
                    scenario,
                    config,
                    result,
                },
            ))
        })
        .collect::<Result<Vec<_>, PaperError>>()?;
    done.sort_by_key(|(i, _)| *i);
    let mut runs: Vec<PaperRun> = done.into_iter().map(|(_, r)| r).collect();
    let other = runs.pop().expect("six runs").result;
    Ok((runs, other))
}

fn window_report(r: &SimResult) -> Option<WindowReport> {
    r.window.map(|w| WindowReport {
        t0: w.t0,
        t1: w.t1,
        min: w.min,
        max: w.max,
        max_norm: w.max_norm,
    })
}

fn diverged(r: &SimResult) -> Option<String> {
    r.diverged.as_ref().map(ToString::to_string)
}

fn scenario_report(run: &PaperRun) -> ScenarioReport {
    let r = &run.result;
    ScenarioReport {
        name: run.scenario.name(),
        reference: run.config.reference.describe(),
        slip: run.config.slip.describe(),
        steps: r.stats.steps,
        rhs_evaluations: r.stats.rhs_evaluations,
        t_reached: r.t_reached,
        final_error: r.final_error,
        window: window_report(r),
        diverged: diverged(r),
    }
}

fn rel_dev(got: f64, want: f64) -> f64 {
    (got - want) / want.abs()
}

fn table2_row(run: &PaperRun) -> Table2Row {
    let r = &run.result;
    let window = window_report(r);
    let (paper, deviation, inside) = match run.scenario.paper_table2() {
        PaperRow::Final(p) => (
            PaperValues::Final { e: p },
            Some(Deviation::Final {
                e: std::array::from_fn(|i| rel_dev(r.final_error[i], p[i])),
            }),
            None,
        ),
        PaperRow::Envelope { min, max } => (
            PaperValues::Envelope { min, max },
            window.map(|w| Deviation::Envelope {
                min: std::array::from_fn(|i| rel_dev(w.min[i], min[i])),
                max: std::array::from_fn(|i| rel_dev(w.max[i], max[i])),
            }),
            window.map(|w| (1..3).all(|i| w.min[i] <= min[i] && max[i] <= w.max[i])),
        ),
        PaperRow::SpinsAway => (PaperValues::SpinsAway, None, None),
    };
    Table2Row {
        simulation: run.scenario.name(),
        paper,
        final_error: r.final_error,
        window,
        diverged: diverged(r),
        deviation,
        paper_envelope_inside: inside,
    }
}

fn sinc_comparison(normalized: &SimResult, unnormalized: &SimResult) -> SincComparison {
    let paper_row = match Scenario::I.paper_table2() {
        PaperRow::Final(p) => p,
        _ => [f64::NAN; 3],
    };
    let run = |convention, r: &SimResult| SincRun {
        convention,
        final_error: r.final_error,
        window_max_norm: r.window.map(|w| w.max_norm),
    };
    let runs = [
        run("normalized sin(pi x)/(pi x)", normalized),
        run("unnormalized sin(x)/x", unnormalized),
    ];
    let indistinguishable = runs.iter().all(|r| {
        r.window_max_norm
            .is_some_and(|n| n < SINC_INDISTINGUISHABLE)
    });
    SincComparison {
        paper_row,
        runs,
        indistinguishable,
    }
}

/// The equilibrium of a scenario's steady regime with its stability analysis: what
/// [`equilibria`] reports, computed from the configuration alone (alongside the simulations).
struct EquilibriumAnalysis {
    scenario: Scenario,
    v_ref: f64,
    sigma: f64,
    q: Equilibrium,
    critical_sigma: Option<f64>,
    near: Behaviour,
}

fn equilibrium_analyses(
    configs: &[(Scenario, SimConfig)],
) -> Result<Vec<EquilibriumAnalysis>, PaperError> {
    let jobs: Vec<_> = configs
        .iter()
        .filter_map(|(s, c)| s.steady_regime().map(|r| (*s, c, r)))
        .collect();
    jobs.into_par_iter()
        .map(|(scenario, config, (v_ref, sigma))| {
            let gains = &config.gains;
            let q = straight_line(gains, v_ref, sigma)?;
            let c = critical(gains, &CriticalSearch::new(Parameter::Sigma, v_ref))?;
            let near = simulate_near(gains, &q, &BehaviourConfig::default())?;
            Ok(EquilibriumAnalysis {
                scenario,
                v_ref,
                sigma,
                q,
                critical_sigma: c.critical.map(|c| c.value),
                near: near.behaviour,
            })
        })
        .collect()
}

fn equilibria(analyses: Vec<EquilibriumAnalysis>, runs: &[PaperRun]) -> Vec<EquilibriumReport> {
    analyses
        .into_iter()
        .map(|a| {
            let run = runs
                .iter()
                .find(|r| r.scenario == a.scenario)
                .expect("a run per scenario");
            let q = &a.q;
            let distance_at_end = (0..3)
                .map(|i| (run.result.final_error[i] - q.e[i]).abs())
                .fold(0.0, f64::max);
            let simulated = run_behaviour(&run.result);
            let stable = q.stability.is_stable();
            EquilibriumReport {
                simulation: run.scenario.name(),
                v_ref: a.v_ref,
                sigma: a.sigma,
                e: [q.e[0], q.e[1], q.e[2]],
                eigenvalues: q.eigenvalues.map(|z| ComplexValue { re: z.re, im: z.im }),
                stability: q.stability.into(),
                stable,
                description: q.stability.describe(),
                distance_at_end,
                critical_sigma: a.critical_sigma,
                predicted: if stable {
                    "settles at e*"
                } else {
                    "leaves e*: oscillates around it (limit cycle) or spins away"
                },
                agrees: stable == (simulated == RunBehaviour::Settles),
                simulated,
                near_equilibrium: a.near,
            }
        })
        .collect()
}

fn run_behaviour(r: &SimResult) -> RunBehaviour {
    if let Some(d @ crate::sim::Divergence::HeadingError { .. }) = &r.diverged {
        return RunBehaviour::SpinsAway {
            reason: d.to_string(),
        };
    }
    if let Some(d) = &r.diverged {
        return RunBehaviour::Diverges {
            reason: d.to_string(),
        };
    }
    match r.window {
        Some(w) if (0..3).all(|i| w.max[i] - w.min[i] <= SETTLED_SWING) => RunBehaviour::Settles,
        Some(w) => RunBehaviour::Oscillates {
            min: w.min,
            max: w.max,
        },
        None => RunBehaviour::Diverges {
            reason: "the run did not reach its window".to_string(),
        },
    }
}

/// One box to certify.
struct BoxJob {
    key: String,
    label: String,
    simulation: Option<&'static str>,
    part: BoxPart,
    steady_state: bool,
    pbox: ParamBox,
    /// Search the E1 ellipsoid and falsify the ellipsoids (straight-line boxes).
    with_e1: bool,
}

/// What one box produced.
struct BoxOutcome {
    result: BoxResult,
    falsified: Vec<FalsificationResult>,
    found: Vec<FoundCertificate>,
}

fn box_jobs(configs: &[(Scenario, SimConfig)]) -> Result<Vec<BoxJob>, PaperError> {
    let paper = ParamBox::paper();
    let mut jobs = vec![BoxJob {
        key: "paper".to_string(),
        label: format!(
            "paper box: v_ref ∈ [{}, {:.4}], |ω_ref| ≤ {}, |σ| ≤ {}",
            paper.mu(),
            paper.m_v(),
            paper.m_omega(),
            paper.m_sigma()
        ),
        simulation: None,
        part: BoxPart::Paper,
        steady_state: false,
        pbox: paper,
        with_e1: false,
    }];
    for (scenario, config) in configs {
        let name = scenario.name();
        let key = name.to_lowercase();
        let whole = config
            .param_box()
            .map_err(|source| PaperError::Simulation {
                scenario: name.to_string(),
                source,
            })?;
        let steady = steady_box(config)?;
        if let Some(b) = whole {
            // the E1 column only for the straight-line boxes (the (18) box has a nonlinear
            // certificate only at much smaller M_σ: see `slipcert frontier --embedding e1`)
            let straight = b.mu() == b.m_v() && b.m_omega() == 0.0;
            jobs.push(BoxJob {
                key: format!("{key}_whole"),
                label: format!("{name} whole run"),
                simulation: Some(name),
                part: BoxPart::WholeRun,
                steady_state: steady == whole,
                pbox: b,
                with_e1: straight,
            });
        }
        if let Some(b) = steady {
            if steady != whole {
                jobs.push(BoxJob {
                    key: format!("{key}_steady"),
                    label: format!("{name} steady (t ≥ {STEADY_FROM} s)"),
                    simulation: Some(name),
                    part: BoxPart::Steady,
                    steady_state: true,
                    pbox: b,
                    with_e1: true,
                });
            }
        }
    }
    Ok(jobs)
}

/// The box of a simulation's inputs from [`STEADY_FROM`] on: constant inputs, so a degenerate
/// box; `None` if the slip is not bounded there.
fn steady_box(c: &SimConfig) -> Result<Option<ParamBox>, PaperError> {
    let t0 = STEADY_FROM.min(c.t_end);
    let (vmin, vmax, wmax) = c.reference.bounds(t0, c.t_end);
    Ok(match c.slip.abs_bound(t0, c.t_end) {
        Some(sb) => Some(ParamBox::new(vmin, vmax, wmax, sb)?),
        None => None,
    })
}

fn ellipsoid_result(
    o: &EllipsoidOutcome,
    file: String,
    found: &mut Vec<FoundCertificate>,
) -> EllipsoidResult {
    match o {
        EllipsoidOutcome::Certified(c) => {
            let claims = c.ellipsoid_claims().expect("an ellipsoid certificate");
            let r = EllipsoidResult::Certified {
                radius: claims.radius,
                component_bounds: claims.component_bounds,
                file: file.clone(),
            };
            found.push(FoundCertificate {
                file,
                certificate: (**c).clone(),
            });
            r
        }
        EllipsoidOutcome::NotFound { reason } => EllipsoidResult::NotFound {
            cause: if reason.heading_extent_exceeded() {
                NotFoundCause::NoSelfConsistentDomain
            } else {
                NotFoundCause::NoFeasibleAlpha
            },
            reason: reason.to_string(),
        },
        EllipsoidOutcome::Inconclusive { reason } => EllipsoidResult::Inconclusive {
            reason: reason.to_string(),
        },
    }
}

fn certify_box(gains: &Gains, job: &BoxJob) -> Result<BoxOutcome, PaperError> {
    let pbox = &job.pbox;
    let mut found = Vec::new();
    let lemma1_outcome = certify(
        gains,
        pbox,
        &Lemma1Config {
            record_time: false,
            ..Lemma1Config::default()
        },
    )?;
    let lemma1 = match &lemma1_outcome {
        Lemma1Outcome::Certified(c) => {
            let claims = c.lemma1_claims().expect("a Lemma 1 certificate");
            let file = format!("cert_{}_lemma1.json", job.key);
            let r = Lemma1Result::Certified {
                u_b: claims.u_b,
                rho: claims.rho,
                file: file.clone(),
            };
            found.push(FoundCertificate {
                file,
                certificate: (**c).clone(),
            });
            r
        }
        Lemma1Outcome::NoCertificate(_) => Lemma1Result::NoCertificate,
        Lemma1Outcome::Inconclusive { reason } => Lemma1Result::Inconclusive {
            reason: reason.to_string(),
        },
    };
    // An invariant ellipsoid gives AᵀP + PA ≺ −αP at every vertex, a CQLF: where Lemma 1's
    // existence SDP proved there is none, there is no ellipsoid either.
    let e0 = if lemma1 == Lemma1Result::NoCertificate {
        Err(SkipReason::NoCqlf)
    } else if pbox.delta() <= 0.0 {
        Err(SkipReason::NoPerturbation)
    } else {
        Ok(certify_ellipsoid(
            gains,
            pbox,
            &EllipsoidConfig {
                record_time: false,
                ..EllipsoidConfig::default()
            },
        )?)
    };
    // the nonlinear (E1) ellipsoid needs an E0 one to start from
    let e1 = if !job.with_e1 {
        Err(SkipReason::NotAStraightLine)
    } else if !matches!(e0, Ok(EllipsoidOutcome::Certified(_))) {
        Err(SkipReason::NoE0Ellipsoid)
    } else {
        Ok(certify_ellipsoid(
            gains,
            pbox,
            &EllipsoidConfig {
                embedding: Embedding::E1,
                record_time: false,
                ..EllipsoidConfig::default()
            },
        )?)
    };
    let mut falsified = Vec::new();
    let mut results = Vec::new();
    for (name, o) in [("E0", &e0), ("E1", &e1)] {
        let file = format!("cert_{}_ellipsoid_{}.json", job.key, name.to_lowercase());
        results.push(match o {
            Err(why) => EllipsoidResult::Skipped { why: *why },
            Ok(o) => ellipsoid_result(o, file, &mut found),
        });
        if let (true, Ok(EllipsoidOutcome::Certified(c))) = (job.with_e1, o) {
            let rep = falsify(gains, &c.guarantee(), &falsify_config(), &|| {})?;
            falsified.push(FalsificationResult {
                key: job.key.clone(),
                label: job.label.clone(),
                embedding: name,
                certified_norm: c.ellipsoid_claims().map(|e| e.radius),
                found_norm: rep.found_norm.map(|f| f.value),
                norm_ratio: rep.norm_ratio,
                verdict: rep.verdict.into(),
            });
        }
    }
    let ellipsoid_e1 = results.pop().expect("two results");
    let ellipsoid_e0 = results.pop().expect("two results");
    Ok(BoxOutcome {
        result: BoxResult {
            key: job.key.clone(),
            label: job.label.clone(),
            simulation: job.simulation,
            part: job.part,
            steady_state: job.steady_state,
            bounds: pbox.into(),
            lemma1,
            ellipsoid_e0,
            ellipsoid_e1,
        },
        falsified,
        found,
    })
}

/// The E1 results of the straight-line boxes, per line in order of first appearance: the
/// largest `M_σ` with an E1 ellipsoid and the smallest where the search found none.
fn straight_lines(boxes: &[BoxResult]) -> Vec<StraightLineE1> {
    let mut lines: Vec<StraightLineE1> = Vec::new();
    for b in boxes {
        let (certified, not_found) = match b.ellipsoid_e1 {
            EllipsoidResult::Certified { .. } => (true, false),
            EllipsoidResult::NotFound { .. } => (false, true),
            EllipsoidResult::Inconclusive { .. } | EllipsoidResult::Skipped { .. } => continue,
        };
        let (v, m) = (b.bounds.mu, b.bounds.m_sigma);
        let i = match lines.iter().position(|l| l.v_ref == v) {
            Some(i) => i,
            None => {
                lines.push(StraightLineE1 {
                    v_ref: v,
                    certified: None,
                    not_found: None,
                });
                lines.len() - 1
            }
        };
        let l = &mut lines[i];
        if certified {
            l.certified = Some(l.certified.map_or(m, |c| c.max(m)));
        }
        if not_found {
            l.not_found = Some(l.not_found.map_or(m, |n| n.min(m)));
        }
    }
    lines
}

/// The certificate searches, which need only the scenarios' configurations.
struct CertificateSearch {
    lemma1_frontier: FrontierReport,
    outcomes: Vec<BoxOutcome>,
}

/// The paper box's Lemma 1 frontier alongside every box's certificates (each box with its
/// falsification runs), in parallel.
fn certificate_search(
    gains: &Gains,
    configs: &[(Scenario, SimConfig)],
) -> Result<CertificateSearch, PaperError> {
    let jobs = box_jobs(configs)?;
    let paper = jobs[0].pbox;
    let (lemma1_frontier, outcomes) = rayon::join(
        || {
            largest_m_sigma(
                gains,
                &paper,
                &Lemma1Config {
                    record_time: false,
                    kappa_steps: 6,
                    ..Lemma1Config::default()
                },
                paper.m_sigma(),
                FRONTIER_REL_TOL,
            )
            .map(|f| FrontierReport::new(f, paper.m_sigma()))
        },
        || {
            jobs.par_iter()
                .map(|j| certify_box(gains, j))
                .collect::<Result<Vec<_>, PaperError>>()
        },
    );
    Ok(CertificateSearch {
        lemma1_frontier: lemma1_frontier?,
        outcomes: outcomes?,
    })
}

/// The certificate section: the searches' results next to the simulated steady states.
fn certificate_report(
    search: CertificateSearch,
    runs: &[PaperRun],
) -> (CertificateReport, Vec<FoundCertificate>) {
    let mut outcomes = search.outcomes.into_iter();
    let first = outcomes.next().expect("the paper box");
    let mut boxes = Vec::new();
    let mut falsification = Vec::new();
    let mut found = first.found;
    for o in outcomes {
        boxes.push(o.result);
        falsification.extend(o.falsified);
        found.extend(o.found);
    }
    let steady_states = runs
        .iter()
        .map(|run| {
            let name = run.scenario.name();
            let max_abs = match (&run.result.diverged, window_report(&run.result)) {
                (None, Some(w)) => Some(w.max_abs()),
                _ => None,
            };
            let e0_component_bounds = boxes
                .iter()
                .find(|b| b.simulation == Some(name) && b.steady_state)
                .and_then(|b| b.ellipsoid_e0.component_bounds());
            let outside_e0 = match (max_abs, e0_component_bounds) {
                (Some(a), Some(b)) => std::array::from_fn(|i| a[i] > b[i]),
                _ => [false; 3],
            };
            SteadyStateCheck {
                simulation: name,
                max_abs,
                e0_component_bounds,
                outside_e0,
            }
        })
        .collect();
    let fc = falsify_config();
    let nonlinear_lines = straight_lines(&boxes);
    (
        CertificateReport {
            paper_box: first.result,
            lemma1_frontier: search.lemma1_frontier,
            boxes,
            falsify_settings: FalsifySettings {
                trials: fc.trials,
                t_end: fc.t_end,
                late_window: fc.late_window,
                seed: fc.seed,
            },
            falsification,
            steady_states,
            nonlinear_lines,
        },
        found,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e1_box(v: f64, m_sigma: f64, e1: EllipsoidResult) -> BoxResult {
        BoxResult {
            key: String::new(),
            label: String::new(),
            simulation: None,
            part: BoxPart::Steady,
            steady_state: true,
            bounds: (&ParamBox::new(v, v, 0.0, m_sigma).unwrap()).into(),
            lemma1: Lemma1Result::NoCertificate,
            ellipsoid_e0: EllipsoidResult::Skipped {
                why: SkipReason::NoCqlf,
            },
            ellipsoid_e1: e1,
        }
    }

    #[test]
    fn straight_lines_bracket_the_e1_frontier_by_the_boxes_per_speed() {
        let yes = || EllipsoidResult::Certified {
            radius: 1.0,
            component_bounds: [1.0; 3],
            file: String::new(),
        };
        let no = || EllipsoidResult::NotFound {
            cause: NotFoundCause::NoFeasibleAlpha,
            reason: String::new(),
        };
        let skipped = || EllipsoidResult::Skipped {
            why: SkipReason::NotAStraightLine,
        };
        let boxes = [
            e1_box(0.6, 0.01, yes()),
            e1_box(0.6, 1.0, no()),
            e1_box(0.3, 0.5, no()),
            e1_box(0.6, 0.02, yes()),
            e1_box(0.6, 0.1, no()),
            e1_box(0.9, 0.001, skipped()),
            e1_box(
                0.6,
                0.05,
                EllipsoidResult::Inconclusive {
                    reason: String::new(),
                },
            ),
        ];
        let l = |v, certified, not_found| StraightLineE1 {
            v_ref: v,
            certified,
            not_found,
        };
        assert_eq!(
            straight_lines(&boxes),
            vec![l(0.6, Some(0.02), Some(0.1)), l(0.3, None, Some(0.5))]
        );
    }
}
