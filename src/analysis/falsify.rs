//! Falsification: trying hard to break a certificate with admissible inputs.
//!
//! A certificate ([`Guarantee`]) promises bounds on every trajectory of the closed loop whose
//! inputs stay in its box Θ and whose initial error lies in its basin. [`falsify`] runs many
//! full nonlinear simulations (the six-state model of [`crate::sim`]: reference unicycle and
//! robot with lateral slip, Fierro–Lewis law (7)) with adversarial slip `σ(t) ∈ [−M_σ, M_σ]`
//! and checks every claim densely along each trajectory. The adversaries ([`Adversary`]):
//!
//! - **worst case for a quadratic** `W = eᵀQe` ([`Adversary::WorstCase`]): `Ẇ` is affine in σ
//!   (σ enters `f` through `−k1 σ e1` in `ė2` and `g` through `−v_ref σ`), with
//!   `∂Ẇ/∂σ = −2 (Qe)₂ v_x`, `v_x = v_ref + k1 e1`; the adversary puts σ at the bound of that
//!   sign. Q is the certificate's own `P` (the pointwise worst case for its `V`), the identity,
//!   or the energy of the lateral/heading oscillator of the linearization (which pumps the
//!   resonance). State feedback makes the right-hand side discontinuous, so σ is held constant
//!   on a fixed grid of period [`FalsifyConfig::dt_hold`] (zero-order hold, decided from the
//!   state at each hold instant); every hold interval is a fresh integrator call.
//! - **periodic bang-bang** ([`Adversary::BangBang`]): `σ = M_σ sign(sin(ω t + φ))`, ω spread
//!   over `[FREQ_LO, FREQ_HI]·ω_res` with `ω_res` the oscillation frequency of the linearization at
//!   the trial's reference point ([`resonance`]).
//! - **seeded random piecewise-constant slip** ([`Adversary::RandomPiecewise`]) with dwell
//!   times around the resonance half-period.
//! - **constant slip** at `±M_σ` ([`Adversary::Constant`]): the equilibria of DESIGN.md §8.
//!
//! The reference is constant at a point of the box (cycling through the corners and the
//! centre of the `(v_ref, ω_ref)` rectangle), or with [`FalsifyConfig::vary_reference`]
//! piecewise constant with random values in the box.
//!
//! ## What is checked
//! Samples are taken from the integrator's 7th-order dense output at spacing at most
//! [`FalsifyConfig::check_step`] (and at every step end). With `V = eᵀPe`:
//!
//! - **Ellipsoids** (`alpha` present): from *every* sampled time `s` as initial time (the claim
//!   is time-invariant), `V(t) ≤ 1 + max(V(s) − 1, 0)·e^{−α (t − s)}`; the smallest such
//!   envelope `b(t)` is tracked ([`Claim::Attraction`]). Since the certificate states
//!   `P ⪰ I/radius²` and `component_bounds[i]² ≥ (P⁻¹)ᵢᵢ`, it also promises
//!   `‖e(t)‖ ≤ radius·√b(t)` ([`Claim::NormBound`]) and `|eᵢ(t)| ≤ component_bounds[i]·√b(t)`
//!   ([`Claim::ComponentBound`]); late in the run `b ≈ 1` and these are the ultimate bounds.
//! - **Lemma 1** (no `alpha`, an ultimate bound `u_b`): `V` does not increase outside the ball
//!   where the bound is reached, so `‖e(t)‖ ≤ max(κ‖e(s)‖, u_b)` for every earlier sample `s`
//!   inside the basin ball, `κ = √(λ_max(P)/λ_min(P))` ([`Claim::NormBound`]). Lemma 1 without
//!   an ultimate bound (not admissible) claims nothing to check.
//!
//! A sample breaks a claim when it exceeds the bound by more than the integration tolerance:
//! `value > bound·(1 + rel_tol) + slack`, with slack from an assumed absolute error
//! [`FalsifyConfig::state_tol`] of the computed error `e` (for `V`: `2‖Pe‖ε + λ_max(P) ε²`).
//!
//! ## Validity
//! A `local` certificate (embedding E0, the linearization) says nothing exact about the
//! nonlinear robot: its excursions are reported ([`Verdict::LocalExcursions`]), not failures.
//! Every other validity (`nonlinear`) is binding: an excursion is [`Verdict::Broken`].
//!
//! ## Tightness
//! The largest `‖e‖` and `|eᵢ|` over the late window `[t_end − late, t_end]` (after the
//! transients) are compared with the certified ultimate bounds: ratio = certified / found
//! (≥ 1 when the bound holds; close to 1 when it is tight).
//!
//! Deterministic: the trials are a function of the configuration (seed included), run in
//! parallel on rayon's global pool, and collected in order: same input, same report bits.

use std::f64::consts::PI;
use std::ops::ControlFlow;

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use thiserror::Error;

use crate::certificate::{Basin, Guarantee};
use crate::model::{linearization, Gains, ModelError, ParamBox, Theta};
use crate::ode::{Dop853, OdeError, Options, Stats};
use crate::sim::slip::splitmix64;
use crate::sim::{posture_error, ReferenceProfile, RobotSystem, SlipProfile};

/// Largest number of trials of one run (every trial's result is kept in memory).
pub const MAX_TRIALS: usize = 1_000_000;

/// Settings of a falsification run. [`FalsifyConfig::validate`] states the rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FalsifyConfig {
    /// Number of trajectories, `1 ≤ trials ≤` [`MAX_TRIALS`].
    pub trials: usize,
    /// Length of each simulation (s), finite and `> 0`.
    pub t_end: f64,
    /// Length of the late window (s) over which the found ultimate bounds are measured; the
    /// window is `[t_end − min(late_window, t_end/2), t_end]`. Finite and `> 0`.
    pub late_window: f64,
    /// Seed of every random choice (initial errors, random slip, random references).
    pub seed: u64,
    /// Piecewise-constant random references in the box instead of constant ones.
    pub vary_reference: bool,
    /// Zero-order-hold period (s) of the state-feedback adversaries, finite and `> 0`.
    pub dt_hold: f64,
    /// Largest spacing (s) of the dense samples on which the claims are checked, `> 0`.
    pub check_step: f64,
    /// Integrator options (default `rtol = atol = 1e−9`).
    pub options: Options,
    /// Relative tolerance of every bound check, finite and `≥ 0`.
    pub rel_tol: f64,
    /// Assumed absolute error of the computed error `e` (integration error), finite, `≥ 0`.
    pub state_tol: f64,
    /// For certificates valid everywhere (E0 ellipsoids): initial errors are drawn from
    /// `{eᵀPe ≤ scale²}`, i.e. the certified ellipsoid scaled by this factor. Finite, `> 0`.
    pub everywhere_scale: f64,
}

impl Default for FalsifyConfig {
    /// 200 trials of 200 s, late window 50 s, seed 0, constant references, hold 0.02 s,
    /// checks every 0.01 s, `rtol = atol = 1e−9`, `rel_tol = 1e−8`, `state_tol = 1e−7`,
    /// everywhere-scale 2.
    fn default() -> Self {
        FalsifyConfig {
            trials: 200,
            t_end: 200.0,
            late_window: 50.0,
            seed: 0,
            vary_reference: false,
            dt_hold: 0.02,
            check_step: 0.01,
            options: Options {
                rtol: 1e-9,
                atol: 1e-9,
                ..Options::default()
            },
            rel_tol: 1e-8,
            state_tol: 1e-7,
            everywhere_scale: 2.0,
        }
    }
}

/// Bad input to [`falsify`]: every message names the value and the rule it breaks.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FalsifyError {
    /// A configuration value that breaks its rule.
    #[error("{name} = {value} violates the rule {rule}")]
    Config {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule.
        rule: &'static str,
    },
    /// The guarantee cannot be used (e.g. `P` not symmetric positive definite).
    #[error("unusable guarantee: {0}")]
    Guarantee(String),
    /// The certificate's box is not a valid parameter box.
    #[error("certificate box: {0}")]
    Model(#[from] ModelError),
    /// The integrator refused its options.
    #[error("integrator: {0}")]
    Ode(#[from] OdeError),
}

fn rule(name: &'static str, value: f64, ok: bool, rule: &'static str) -> Result<(), FalsifyError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(FalsifyError::Config { name, value, rule })
    }
}

impl FalsifyConfig {
    /// Checks: `1 ≤ trials ≤ MAX_TRIALS`; `t_end`, `late_window`, `dt_hold`, `check_step`,
    /// `everywhere_scale` finite and `> 0`; `rel_tol`, `state_tol` finite and `≥ 0`; the
    /// integrator options valid.
    pub fn validate(&self) -> Result<(), FalsifyError> {
        rule(
            "trials",
            self.trials as f64,
            (1..=MAX_TRIALS).contains(&self.trials),
            "1 <= trials <= 1000000",
        )?;
        rule("t_end", self.t_end, self.t_end > 0.0, "t_end > 0")?;
        rule(
            "late_window",
            self.late_window,
            self.late_window > 0.0,
            "late_window > 0",
        )?;
        rule("dt_hold", self.dt_hold, self.dt_hold > 0.0, "dt_hold > 0")?;
        rule(
            "check_step",
            self.check_step,
            self.check_step > 0.0,
            "check_step > 0",
        )?;
        rule("rel_tol", self.rel_tol, self.rel_tol >= 0.0, "rel_tol >= 0")?;
        rule(
            "state_tol",
            self.state_tol,
            self.state_tol >= 0.0,
            "state_tol >= 0",
        )?;
        rule(
            "everywhere_scale",
            self.everywhere_scale,
            self.everywhere_scale > 0.0,
            "everywhere_scale > 0",
        )?;
        self.options.validate()?;
        Ok(())
    }

    /// The late window `[t_end − min(late_window, t_end/2), t_end]`.
    pub fn late_window_range(&self) -> (f64, f64) {
        (
            self.t_end - self.late_window.min(0.5 * self.t_end),
            self.t_end,
        )
    }
}

/// The quadratic whose growth a [`Adversary::WorstCase`] adversary maximizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The certificate's own `V = eᵀPe`.
    CertificateV,
    /// `‖e‖²`.
    Norm,
    /// The energy `½(k2 v e2 + k3 e3)² + ½ k2 v² e3²` of the lateral/heading oscillator of the
    /// straight-line linearization (`ė3` and `e3` of `ë3 + k3 ė3 + k2 v² e3 = −k2 v w`):
    /// maximizing its growth means `σ = M_σ sign(ė3)`, which drives the resonance.
    OscillatorEnergy,
}

impl Target {
    /// `cert-V`, `norm` or `energy`.
    pub fn name(self) -> &'static str {
        match self {
            Target::CertificateV => "cert-V",
            Target::Norm => "norm",
            Target::OscillatorEnergy => "energy",
        }
    }
}

/// How one trial chooses the slip `σ(t) ∈ [−M_σ, M_σ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Adversary {
    /// Zero-order-hold state feedback: on each hold interval σ is the bound whose sign
    /// maximizes `d/dt (eᵀQe)` at the interval's start.
    WorstCase {
        /// Which quadratic.
        target: Target,
    },
    /// `σ(t) = M_σ sign(sin(freq·t + phase))` (`+M_σ` where the sine is 0).
    BangBang {
        /// Angular frequency (rad/s), `> 0`.
        freq: f64,
        /// Phase (rad).
        phase: f64,
    },
    /// Constant on `[k·dwell, (k+1)·dwell)`: with `u_k` the top 53 bits of
    /// `splitmix64(seed, k)` in `[0, 1)`, `M_σ (2u_k − 1)`, or with `extreme` `±M_σ` by
    /// `u_k ≥ ½`.
    RandomPiecewise {
        /// Seed of the pieces.
        seed: u64,
        /// Piece length (s), `> 0`.
        dwell: f64,
        /// Only the values `±M_σ`.
        extreme: bool,
    },
    /// `σ(t) = sigma`.
    Constant {
        /// The value, `|sigma| ≤ M_σ`.
        sigma: f64,
    },
}

impl Adversary {
    /// The kind, for grouping in reports: `worst-case(cert-V)`, `bang-bang`, `random`,
    /// `random-extreme`, `constant`, …
    pub fn kind(&self) -> String {
        match self {
            Adversary::WorstCase { target } => format!("worst-case({})", target.name()),
            Adversary::BangBang { .. } => "bang-bang".into(),
            Adversary::RandomPiecewise { extreme: false, .. } => "random".into(),
            Adversary::RandomPiecewise { extreme: true, .. } => "random-extreme".into(),
            Adversary::Constant { .. } => "constant".into(),
        }
    }

    /// A one-line description with the parameters.
    pub fn describe(&self) -> String {
        match self {
            Adversary::WorstCase { target } => format!(
                "worst case for {} (sigma at the bound maximizing its growth, zero-order hold)",
                target.name()
            ),
            Adversary::BangBang { freq, phase } => {
                format!("bang-bang sign(sin({freq:.5} t + {phase:.4}))")
            }
            Adversary::RandomPiecewise {
                seed,
                dwell,
                extreme,
            } => format!(
                "random piecewise {} dwell {dwell:.4} s seed {seed}",
                if *extreme { "+-M" } else { "uniform" }
            ),
            Adversary::Constant { sigma } => format!("constant sigma = {sigma}"),
        }
    }
}

/// The reference inputs of one trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReferencePlan {
    /// Constant `(v_ref, ω_ref)`.
    Constant {
        /// Forward speed.
        v_ref: f64,
        /// Angular speed.
        omega_ref: f64,
    },
    /// Constant on `[k·dwell, (k+1)·dwell)` with values drawn (seeded) from the box: each of
    /// `v_ref`, `ω_ref` at one of its bounds with probability ½, else uniform.
    RandomPiecewise {
        /// Seed.
        seed: u64,
        /// Piece length (s), `> 0`.
        dwell: f64,
    },
}

impl ReferencePlan {
    /// A one-line description.
    pub fn describe(&self) -> String {
        match self {
            ReferencePlan::Constant { v_ref, omega_ref } => {
                format!("const v_ref={v_ref} omega_ref={omega_ref}")
            }
            ReferencePlan::RandomPiecewise { seed, dwell } => {
                format!("random piecewise in the box, dwell {dwell:.3} s, seed {seed}")
            }
        }
    }
}

/// How a trial's initial error was drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// `e0 = 0`.
    Zero,
    /// On the boundary of the sampled basin (scaled by `1 − 1e−9` to stay inside).
    Boundary,
    /// Uniform inside the sampled basin.
    Interior,
}

/// One trajectory to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trial {
    /// Index in the run.
    pub index: usize,
    /// The slip.
    pub adversary: Adversary,
    /// The reference inputs.
    pub reference: ReferencePlan,
    /// The initial error `e(0)`.
    pub e0: [f64; 3],
    /// How `e0` was drawn.
    pub start: Start,
}

/// A claim of the certificate that a trajectory can break.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Claim {
    /// `V(t) ≤ 1 + max(V(s) − 1, 0) e^{−α (t − s)}` (ellipsoids).
    Attraction,
    /// `‖e(t)‖ ≤ radius·√b(t)` (ellipsoids) or `≤ max(κ‖e(s)‖, u_b)` (Lemma 1).
    NormBound,
    /// `|e_i(t)| ≤ component_bounds[i]·√b(t)` (ellipsoids), `i` 0-based.
    ComponentBound(usize),
}

impl Claim {
    /// A short description of the claim.
    pub fn describe(&self) -> String {
        match self {
            Claim::Attraction => "V(t) <= 1 + max(V(s) - 1, 0) exp(-alpha (t - s))".into(),
            Claim::NormBound => "|e(t)| <= certified norm bound".into(),
            Claim::ComponentBound(i) => format!("|e{}(t)| <= certified component bound", i + 1),
        }
    }

    fn slot(&self) -> usize {
        match self {
            Claim::Attraction => 0,
            Claim::NormBound => 1,
            Claim::ComponentBound(i) => 2 + i,
        }
    }
}

/// A sample where a trajectory exceeded a claimed bound beyond the tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excursion {
    /// The claim.
    pub claim: Claim,
    /// Time of the sample.
    pub t: f64,
    /// The value (`V`, `‖e‖` or `|e_i|`).
    pub value: f64,
    /// The bound at that time (without tolerance).
    pub bound: f64,
    /// The error `e` at that time.
    pub e: [f64; 3],
}

impl Excursion {
    /// `value / bound`.
    pub fn ratio(&self) -> f64 {
        self.value / self.bound
    }
}

/// The outcome of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    /// The trial.
    pub trial: Trial,
    /// Largest `‖e‖` over the late window (0 if the window was not reached).
    pub late_max_norm: f64,
    /// When it occurred.
    pub late_max_norm_t: f64,
    /// Largest `|e_i|` over the late window.
    pub late_max_abs: [f64; 3],
    /// Largest `V = eᵀPe` over the late window.
    pub late_max_v: f64,
    /// Number of late-window samples.
    pub late_samples: usize,
    /// Largest `‖e‖` over the whole run.
    pub max_norm: f64,
    /// Per claim the sample exceeding its bound by the largest ratio (only claims broken
    /// beyond the tolerance), in the order attraction, norm, e1, e2, e3.
    pub excursions: Vec<Excursion>,
    /// `Some(reason)` when the run stopped before `t_end` (diverged: `‖e‖ > 1e3` or
    /// non-finite, or the integrator gave up).
    pub stopped: Option<String>,
    /// Time reached.
    pub t_reached: f64,
    /// The error at `t_reached`.
    pub final_error: [f64; 3],
    /// Integrator work.
    pub stats: Stats,
    /// Integration segments (fresh integrator calls).
    pub segments: usize,
}

/// The conclusion of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// No trajectory left a certified bound.
    Held,
    /// Trajectories left bounds of a `local` certificate (allowed: it speaks about the
    /// linearization only).
    LocalExcursions,
    /// A trajectory left a bound of a binding (`nonlinear`) certificate: a bug somewhere.
    Broken,
}

/// The largest value found and the trial that found it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// The value.
    pub value: f64,
    /// Index of the trial.
    pub trial: usize,
}

/// The largest late-window values found by one adversary kind.
#[derive(Debug, Clone, PartialEq)]
pub struct KindSummary {
    /// [`Adversary::kind`].
    pub kind: String,
    /// Trials of this kind.
    pub trials: usize,
    /// Largest late `‖e‖`.
    pub late_max_norm: f64,
    /// Largest late `|e_i|`.
    pub late_max_abs: [f64; 3],
}

/// Everything a falsification run found.
#[derive(Debug, Clone, PartialEq)]
pub struct FalsifyReport {
    /// The configuration used.
    pub config: FalsifyConfig,
    /// Whether the certificate's claims bind the nonlinear robot (validity not `local`).
    pub binding: bool,
    /// Oscillation frequency (rad/s) of the linearization at the box's reference point
    /// ([`resonance`] at the centre of the `(v_ref, ω_ref)` rectangle).
    pub resonance: f64,
    /// The late window.
    pub late_window: (f64, f64),
    /// Per trial, in order.
    pub trials: Vec<TrialResult>,
    /// Largest late `‖e‖` (over trials that reached the window).
    pub found_norm: Option<Found>,
    /// Largest late `|e_i|`.
    pub found_components: Option<[Found; 3]>,
    /// Certified / found for `‖e‖` (when both exist).
    pub norm_ratio: Option<f64>,
    /// Certified / found per component.
    pub component_ratios: Option<[f64; 3]>,
    /// Per adversary kind, sorted by kind.
    pub by_kind: Vec<KindSummary>,
    /// Per claim the worst excursion over all trials with its trial index.
    pub worst_excursions: Vec<(usize, Excursion)>,
    /// Trials that stopped early.
    pub stopped: Vec<usize>,
    /// The conclusion.
    pub verdict: Verdict,
}

/// `|Im λ|` of the oscillatory eigenvalue pair of the linearization (15) at
/// `(v_ref, ω_ref, σ = 0)`; if all eigenvalues are real, the undamped lateral/heading
/// frequency `√k2 v_ref`.
pub fn resonance(gains: &Gains, v_ref: f64, omega_ref: f64) -> f64 {
    let a = linearization(
        gains,
        &Theta {
            v_ref,
            omega_ref,
            sigma: 0.0,
        },
    );
    let im = a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.im.abs())
        .fold(0.0, f64::max);
    if im > 1e-9 {
        im
    } else {
        gains.k2().sqrt() * v_ref
    }
}

/// The postures `(q_ref, q_pos)` with the reference at the origin heading along +x that
/// realize the error `e` of (5): `θ = −e3`, `q_pos = −R(θ)ᵀ (e1, e2)` — the exact inverse of
/// [`posture_error`] (up to rounding).
pub fn postures_for_error(e: &[f64; 3]) -> ([f64; 3], [f64; 3]) {
    let theta = -e[2];
    let (s, c) = theta.sin_cos();
    let dx = c * e[0] - s * e[1];
    let dy = s * e[0] + c * e[1];
    ([0.0, 0.0, 0.0], [-dx, -dy, theta])
}

/// The σ in `{−M_σ, +M_σ}` maximizing `d/dt (eᵀQe)` at `e`, given `(Qe)₂`: the derivative
/// is affine in σ with slope `−2 (Qe)₂ v_x`, `v_x = v_ref + k1 e1`. Ties give `+M_σ`.
pub fn worst_sigma(qe2: f64, v_x: f64, m_sigma: f64) -> f64 {
    if -qe2 * v_x >= 0.0 {
        m_sigma
    } else {
        -m_sigma
    }
}

/// `u ∈ [0, 1)` from the top 53 bits of `splitmix64(seed, k)`.
fn unit(seed: u64, k: u64) -> f64 {
    (splitmix64(seed, k) >> 11) as f64 / (1u64 << 53) as f64
}

/// A standard normal from two uniforms (Box–Muller).
fn normal(seed: u64, k: u64) -> f64 {
    let u1 = 1.0 - unit(seed, 2 * k); // (0, 1]
    let u2 = unit(seed, 2 * k + 1);
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// The guarantee in the form the checks use.
#[derive(Debug, Clone)]
struct Prepared {
    p: Matrix3<f64>,
    /// `L⁻ᵀ` with `P = LLᵀ`: `e = L⁻ᵀ u` has `eᵀPe = ‖u‖²`.
    l_inv_t: Matrix3<f64>,
    lam_max: f64,
    kind: Kind,
    basin: Basin,
    m_sigma: f64,
    pbox: ParamBox,
    binding: bool,
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Ellipsoid {
        alpha: f64,
        radius: Option<f64>,
        components: Option<[f64; 3]>,
    },
    Lemma1 {
        u_b: Option<f64>,
        kappa: f64,
    },
}

fn positive_finite(what: &str, x: f64) -> Result<f64, FalsifyError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(FalsifyError::Guarantee(format!(
            "{what} = {x} must be finite and > 0"
        )))
    }
}

impl Prepared {
    fn new(g: &Guarantee) -> Result<Self, FalsifyError> {
        let b = &g.param_box;
        let pbox = ParamBox::new(b.mu, b.m_v, b.m_omega, b.m_sigma)?;
        let p = Matrix3::from_fn(|i, j| g.p[i][j]);
        if p.iter().any(|x| !x.is_finite()) {
            return Err(FalsifyError::Guarantee("P has a non-finite entry".into()));
        }
        let scale = p.amax();
        if (p - p.transpose()).amax() > 1e-9 * scale {
            return Err(FalsifyError::Guarantee("P is not symmetric".into()));
        }
        let chol = p
            .cholesky()
            .ok_or_else(|| FalsifyError::Guarantee("P is not positive definite".into()))?;
        let l_inv_t = chol
            .l()
            .try_inverse()
            .ok_or_else(|| FalsifyError::Guarantee("P is not positive definite".into()))?
            .transpose();
        let eig = p.symmetric_eigenvalues();
        let (lam_min, lam_max) = (eig.min(), eig.max());
        if lam_min <= 0.0 {
            return Err(FalsifyError::Guarantee("P is not positive definite".into()));
        }
        let kind = match g.alpha {
            Some(alpha) => Kind::Ellipsoid {
                alpha: positive_finite("alpha", alpha)?,
                radius: g
                    .norm_bound
                    .map(|r| positive_finite("norm bound", r))
                    .transpose()?,
                components: g
                    .component_bounds
                    .map(|c| -> Result<[f64; 3], FalsifyError> {
                        for x in c {
                            positive_finite("component bound", x)?;
                        }
                        Ok(c)
                    })
                    .transpose()?,
            },
            None => Kind::Lemma1 {
                u_b: g
                    .norm_bound
                    .map(|r| positive_finite("norm bound", r))
                    .transpose()?,
                kappa: (lam_max / lam_min).sqrt(),
            },
        };
        match g.basin {
            Basin::Everywhere => {}
            Basin::Ball(r) => {
                positive_finite("basin radius", r)?;
            }
            Basin::Level(gamma) => {
                positive_finite("basin level", gamma)?;
            }
        }
        Ok(Prepared {
            p,
            l_inv_t,
            lam_max,
            kind,
            basin: g.basin,
            m_sigma: pbox.m_sigma(),
            pbox,
            binding: g.validity != "local",
        })
    }

    fn v(&self, e: &Vector3<f64>) -> f64 {
        e.dot(&(self.p * e))
    }
}

/// Builds the trial list of a run (deterministic in `cfg`). Trial `i` uses adversary kind
/// `i mod 10` (worst case for the certificate's V, for the oscillator energy and for ‖e‖;
/// four bang-bang trials with frequencies spread over `[FREQ_LO, FREQ_HI]·ω_res` by a golden-ratio
/// sequence; two random piecewise; one constant `±M_σ`) and start `i mod 3` (zero, basin
/// boundary, interior).
pub fn trials(
    gains: &Gains,
    g: &Guarantee,
    cfg: &FalsifyConfig,
) -> Result<Vec<Trial>, FalsifyError> {
    cfg.validate()?;
    let prep = Prepared::new(g)?;
    Ok(make_trials(gains, &prep, cfg))
}

fn make_trials(gains: &Gains, prep: &Prepared, cfg: &FalsifyConfig) -> Vec<Trial> {
    let b = &prep.pbox;
    let corners = reference_points(b);
    let m = prep.m_sigma;
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let mut bang = 0usize;
    let mut constant = 0usize;
    let mut random = 0usize;
    (0..cfg.trials)
        .map(|i| {
            let seed = splitmix64(cfg.seed ^ 0x5EED_FA15_1F1E_0000, i as u64);
            let reference = if cfg.vary_reference {
                ReferencePlan::RandomPiecewise {
                    seed: splitmix64(seed, 100),
                    dwell: 2.0 + 8.0 * unit(seed, 101),
                }
            } else {
                let (v_ref, omega_ref) = corners[(i / 10) % corners.len()];
                ReferencePlan::Constant { v_ref, omega_ref }
            };
            let (v0, w0) = match reference {
                ReferencePlan::Constant { v_ref, omega_ref } => (v_ref, omega_ref),
                ReferencePlan::RandomPiecewise { .. } => (0.5 * (b.mu() + b.m_v()), 0.0),
            };
            let w_res = resonance(gains, v0, w0);
            let adversary = match i % 10 {
                0 => Adversary::WorstCase {
                    target: Target::CertificateV,
                },
                1 => Adversary::WorstCase {
                    target: Target::OscillatorEnergy,
                },
                2 => Adversary::WorstCase {
                    target: Target::Norm,
                },
                3..=6 => {
                    let u = (0.5 + bang as f64 * golden).fract();
                    bang += 1;
                    Adversary::BangBang {
                        freq: w_res * FREQ_LO * (FREQ_HI / FREQ_LO).powf(u),
                        phase: 2.0 * PI * unit(seed, 1),
                    }
                }
                7 | 8 => {
                    random += 1;
                    Adversary::RandomPiecewise {
                        seed: splitmix64(seed, 2),
                        dwell: PI / w_res * (0.5 + 1.5 * unit(seed, 3)),
                        extreme: random % 2 == 1,
                    }
                }
                _ => {
                    constant += 1;
                    Adversary::Constant {
                        sigma: if constant % 2 == 1 { m } else { -m },
                    }
                }
            };
            let start = match i % 3 {
                0 => Start::Zero,
                1 => Start::Boundary,
                _ => Start::Interior,
            };
            let e0 = initial_error(prep, cfg, start, seed);
            Trial {
                index: i,
                adversary,
                reference,
                e0,
                start,
            }
        })
        .collect()
}

/// The `(v_ref, ω_ref)` points of constant references: the rectangle's corners and centre
/// (duplicates removed, so a straight box with `μ = M_v`, `M_ω = 0` has one point).
fn reference_points(b: &ParamBox) -> Vec<(f64, f64)> {
    let mut pts = vec![
        (b.m_v(), 0.0),
        (b.mu(), -b.m_omega()),
        (b.m_v(), b.m_omega()),
        (b.mu(), b.m_omega()),
        (b.m_v(), -b.m_omega()),
        (0.5 * (b.mu() + b.m_v()), 0.0),
    ];
    let mut out: Vec<(f64, f64)> = Vec::new();
    for p in pts.drain(..) {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// Draws `e0` inside the basin: for `Level(γ)` the set `{eᵀPe ≤ γ}`, for `Everywhere`
/// `{eᵀPe ≤ scale²}`, for `Ball(r)` the ball `‖e‖ < r`. Boundary points are scaled by
/// `1 − 1e−9` so that rounding keeps them inside.
fn initial_error(prep: &Prepared, cfg: &FalsifyConfig, start: Start, seed: u64) -> [f64; 3] {
    if start == Start::Zero {
        return [0.0; 3];
    }
    let mut d = Vector3::new(normal(seed, 10), normal(seed, 11), normal(seed, 12));
    let n = d.norm();
    if n > 0.0 {
        d /= n;
    } else {
        d = Vector3::new(0.0, 0.0, 1.0);
    }
    let frac = match start {
        Start::Boundary => 1.0 - 1e-9,
        _ => unit(seed, 13).cbrt() * (1.0 - 1e-9),
    };
    let e = match prep.basin {
        Basin::Ball(r) => d * (r * frac),
        Basin::Level(gamma) => prep.l_inv_t * d * (gamma.sqrt() * frac),
        Basin::Everywhere => prep.l_inv_t * d * (cfg.everywhere_scale * frac),
    };
    [e[0], e[1], e[2]]
}

/// Runs the falsification of `g` (with the controller `gains`) as `cfg` says: builds the
/// trials, runs them in parallel (rayon's global pool), calls `progress` once after each
/// finished trial (from any thread), and summarizes. Errors only for bad input
/// ([`FalsifyError`]); broken claims are outcomes ([`FalsifyReport::verdict`]).
/// Deterministic in `(gains, g, cfg)`.
pub fn falsify(
    gains: &Gains,
    g: &Guarantee,
    cfg: &FalsifyConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<FalsifyReport, FalsifyError> {
    cfg.validate()?;
    let prep = Prepared::new(g)?;
    let list = make_trials(gains, &prep, cfg);
    let results: Vec<TrialResult> = list
        .par_iter()
        .map_init(
            || Dop853::<6>::new(cfg.options),
            |solver, trial| {
                let solver = solver.as_mut().map_err(|e| FalsifyError::Ode(e.clone()))?;
                let r = run_trial(solver, gains, &prep, cfg, trial);
                progress();
                Ok(r)
            },
        )
        .collect::<Result<_, FalsifyError>>()?;
    let b = &prep.pbox;
    Ok(summarize(
        cfg,
        &prep,
        g,
        resonance(gains, 0.5 * (b.mu() + b.m_v()), 0.0),
        results,
    ))
}

/// Runs one trial (public for tests and benchmarks of single trajectories).
pub fn run_one(
    gains: &Gains,
    g: &Guarantee,
    cfg: &FalsifyConfig,
    trial: &Trial,
) -> Result<TrialResult, FalsifyError> {
    cfg.validate()?;
    let prep = Prepared::new(g)?;
    let mut solver = Dop853::<6>::new(cfg.options)?;
    Ok(run_trial(&mut solver, gains, &prep, cfg, trial))
}

fn summarize(
    cfg: &FalsifyConfig,
    prep: &Prepared,
    g: &Guarantee,
    resonance: f64,
    trials: Vec<TrialResult>,
) -> FalsifyReport {
    let reached: Vec<&TrialResult> = trials.iter().filter(|r| r.late_samples > 0).collect();
    let best = |f: &dyn Fn(&TrialResult) -> f64| -> Option<Found> {
        reached
            .iter()
            .map(|r| Found {
                value: f(r),
                trial: r.trial.index,
            })
            .fold(None, |acc: Option<Found>, x| match acc {
                Some(a) if a.value >= x.value => Some(a),
                _ => Some(x),
            })
    };
    let found_norm = best(&|r| r.late_max_norm);
    let found_components = match (
        best(&|r| r.late_max_abs[0]),
        best(&|r| r.late_max_abs[1]),
        best(&|r| r.late_max_abs[2]),
    ) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let norm_ratio = match (g.norm_bound, found_norm) {
        (Some(b), Some(f)) => Some(b / f.value),
        _ => None,
    };
    let component_ratios = match (g.component_bounds, found_components) {
        (Some(c), Some(f)) => Some([c[0] / f[0].value, c[1] / f[1].value, c[2] / f[2].value]),
        _ => None,
    };
    let mut by_kind: Vec<KindSummary> = Vec::new();
    for r in &trials {
        let kind = r.trial.adversary.kind();
        let pos = match by_kind.iter().position(|k| k.kind == kind) {
            Some(p) => p,
            None => {
                by_kind.push(KindSummary {
                    kind,
                    trials: 0,
                    late_max_norm: 0.0,
                    late_max_abs: [0.0; 3],
                });
                by_kind.len() - 1
            }
        };
        let k = &mut by_kind[pos];
        k.trials += 1;
        k.late_max_norm = k.late_max_norm.max(r.late_max_norm);
        for i in 0..3 {
            k.late_max_abs[i] = k.late_max_abs[i].max(r.late_max_abs[i]);
        }
    }
    by_kind.sort_by(|a, b| a.kind.cmp(&b.kind));
    let mut worst: [Option<(usize, Excursion)>; 5] = [None; 5];
    for r in &trials {
        for x in &r.excursions {
            let s = x.claim.slot();
            if worst[s].is_none_or(|(_, w)| x.ratio() > w.ratio()) {
                worst[s] = Some((r.trial.index, *x));
            }
        }
    }
    let worst_excursions: Vec<(usize, Excursion)> = worst.iter().flatten().copied().collect();
    let stopped: Vec<usize> = trials
        .iter()
        .filter(|r| r.stopped.is_some())
        .map(|r| r.trial.index)
        .collect();
    let any = !worst_excursions.is_empty() || !stopped.is_empty();
    let verdict = match (any, prep.binding) {
        (false, _) => Verdict::Held,
        (true, false) => Verdict::LocalExcursions,
        (true, true) => Verdict::Broken,
    };
    FalsifyReport {
        config: *cfg,
        binding: prep.binding,
        resonance,
        late_window: cfg.late_window_range(),
        trials,
        found_norm,
        found_components,
        norm_ratio,
        component_ratios,
        by_kind,
        worst_excursions,
        stopped,
        verdict,
    }
}

/// Lowest bang-bang frequency, relative to the linearization's `ω_res`. Below 0.8 because
/// large oscillations soften the loop (`sin e3 / e3 < 1`): on the straight box v_ref = 0.3,
/// M_σ = 0.5 the worst frequency is about 0.8·ω_res.
pub const FREQ_LO: f64 = 0.6;
/// Highest bang-bang frequency, relative to `ω_res`.
pub const FREQ_HI: f64 = 1.3;

/// Divergence rule: `‖e‖` beyond this stops a trial.
const DIVERGED_NORM: f64 = 1e3;
/// Longest integration segment (s) between re-centerings of the postures.
const MAX_SEGMENT: f64 = 5.0;

/// The dense checks of one trajectory.
struct Checker<'a> {
    prep: &'a Prepared,
    cfg: &'a FalsifyConfig,
    late_start: f64,
    /// Ellipsoids: the smallest certified `V − 1` envelope so far (decayed to `last_t`).
    excess: f64,
    /// Lemma 1: the smallest `‖e(s)‖` over samples inside the basin ball.
    min_norm_in_basin: f64,
    last_t: f64,
    worst: [Option<Excursion>; 5],
    late_max_norm: f64,
    late_max_norm_t: f64,
    late_max_abs: [f64; 3],
    late_max_v: f64,
    late_samples: usize,
    max_norm: f64,
    stop: Option<String>,
}

impl<'a> Checker<'a> {
    fn new(prep: &'a Prepared, cfg: &'a FalsifyConfig, e0: &[f64; 3]) -> Self {
        let e = Vector3::new(e0[0], e0[1], e0[2]);
        let v0 = prep.v(&e);
        Checker {
            prep,
            cfg,
            late_start: cfg.late_window_range().0,
            excess: (v0 - 1.0).max(0.0),
            min_norm_in_basin: e.norm(),
            last_t: 0.0,
            worst: [None; 5],
            late_max_norm: 0.0,
            late_max_norm_t: 0.0,
            late_max_abs: [0.0; 3],
            late_max_v: 0.0,
            late_samples: 0,
            max_norm: 0.0,
            stop: None,
        }
    }

    fn record(&mut self, claim: Claim, t: f64, value: f64, bound: f64, e: &[f64; 3]) {
        let x = Excursion {
            claim,
            t,
            value,
            bound,
            e: *e,
        };
        let slot = &mut self.worst[claim.slot()];
        if slot.is_none_or(|w| x.ratio() > w.ratio()) {
            *slot = Some(x);
        }
    }

    /// Checks one sample; `false` when the trial must stop (diverged).
    fn observe(&mut self, t: f64, e: &[f64; 3]) -> bool {
        let ev = Vector3::new(e[0], e[1], e[2]);
        let norm = ev.norm();
        if !norm.is_finite() || norm > DIVERGED_NORM {
            self.stop = Some(format!(
                "diverged: |e| = {norm:.3e} at t = {t:.3} s exceeds {DIVERGED_NORM:.0e}"
            ));
            if let Some(bound) = self.norm_bound_now() {
                self.record(Claim::NormBound, t, norm, bound, e);
            }
            return false;
        }
        self.max_norm = self.max_norm.max(norm);
        let pe = self.prep.p * ev;
        let v = ev.dot(&pe);
        let (rel, eps) = (self.cfg.rel_tol, self.cfg.state_tol);
        match self.prep.kind {
            Kind::Ellipsoid {
                alpha,
                radius,
                components,
            } => {
                self.excess *= (-alpha * (t - self.last_t)).exp();
                let bound = 1.0 + self.excess;
                let slack = 2.0 * pe.norm() * eps + self.prep.lam_max * eps * eps;
                if v > bound * (1.0 + rel) + slack {
                    self.record(Claim::Attraction, t, v, bound, e);
                }
                let root = bound.sqrt();
                if let Some(r) = radius {
                    if norm > r * root * (1.0 + rel) + eps {
                        self.record(Claim::NormBound, t, norm, r * root, e);
                    }
                }
                if let Some(c) = components {
                    for i in 0..3 {
                        if e[i].abs() > c[i] * root * (1.0 + rel) + eps {
                            self.record(Claim::ComponentBound(i), t, e[i].abs(), c[i] * root, e);
                        }
                    }
                }
                self.excess = self.excess.min((v - 1.0).max(0.0));
            }
            Kind::Lemma1 { u_b, kappa } => {
                if let Some(u_b) = u_b {
                    let bound = (kappa * self.min_norm_in_basin).max(u_b);
                    if norm > bound * (1.0 + rel) + eps {
                        self.record(Claim::NormBound, t, norm, bound, e);
                    }
                    let inside = match self.prep.basin {
                        Basin::Ball(r) => norm < r,
                        Basin::Level(gamma) => v <= gamma,
                        Basin::Everywhere => true,
                    };
                    if inside {
                        self.min_norm_in_basin = self.min_norm_in_basin.min(norm);
                    }
                }
            }
        }
        self.last_t = t;
        if t >= self.late_start {
            self.late_samples += 1;
            if norm > self.late_max_norm {
                self.late_max_norm = norm;
                self.late_max_norm_t = t;
            }
            for (m, x) in self.late_max_abs.iter_mut().zip(e) {
                *m = m.max(x.abs());
            }
            self.late_max_v = self.late_max_v.max(v);
        }
        true
    }

    /// The current norm bound (for reporting a divergence).
    fn norm_bound_now(&self) -> Option<f64> {
        match self.prep.kind {
            Kind::Ellipsoid { radius, .. } => radius.map(|r| r * (1.0 + self.excess).sqrt()),
            Kind::Lemma1 { u_b, kappa } => u_b.map(|u| (kappa * self.min_norm_in_basin).max(u)),
        }
    }
}

/// The index `k ≥ 0` of the piece `[k·dwell, (k+1)·dwell)` that a segment starting at `t`
/// integrates: `t` a hair below a piece boundary (the boundary computed as `k·dwell` and
/// divided back) counts as on it, so no zero-length segment is ever formed.
fn piece(t: f64, dwell: f64) -> f64 {
    (t / dwell + 1e-9).floor().max(0.0)
}

/// The reference inputs at time `t` and the end of their constant piece.
fn reference_at(plan: &ReferencePlan, b: &ParamBox, t: f64) -> (f64, f64, f64) {
    match *plan {
        ReferencePlan::Constant { v_ref, omega_ref } => (v_ref, omega_ref, f64::INFINITY),
        ReferencePlan::RandomPiecewise { seed, dwell } => {
            let k = piece(t, dwell) as u64;
            let pick = |lo: f64, hi: f64, j: u64| {
                let u = unit(seed, 4 * k + j);
                if u < 0.25 {
                    lo
                } else if u < 0.5 {
                    hi
                } else {
                    lo + (hi - lo) * unit(seed, 4 * k + j + 2)
                }
            };
            let v = pick(b.mu(), b.m_v(), 0);
            let w = pick(-b.m_omega(), b.m_omega(), 1);
            (v, w, (k + 1) as f64 * dwell)
        }
    }
}

/// The slip on the segment starting at `t` (state `e`, reference speed `v_ref`) and the time
/// until which it holds. `hold_k` is the index of the current hold interval.
fn slip_at(
    adv: &Adversary,
    prep: &Prepared,
    gains: &Gains,
    cfg: &FalsifyConfig,
    t: f64,
    e: &[f64; 3],
    v_ref: f64,
) -> (f64, f64) {
    let m = prep.m_sigma;
    match *adv {
        Adversary::WorstCase { target } => {
            let k = piece(t, cfg.dt_hold) + 1.0;
            let next = k * cfg.dt_hold;
            let ev = Vector3::new(e[0], e[1], e[2]);
            let qe2 = match target {
                Target::CertificateV => (prep.p * ev)[1],
                Target::Norm => e[1],
                Target::OscillatorEnergy => {
                    let kv = gains.k2() * v_ref;
                    0.5 * kv * (kv * e[1] + gains.k3() * e[2])
                }
            };
            let v_x = v_ref + gains.k1() * e[0];
            (worst_sigma(qe2, v_x, m), next)
        }
        Adversary::BangBang { freq, phase } => {
            let x = freq * t + phase;
            let mut n = (x / PI).floor() + 1.0;
            let mut next = (n * PI - phase) / freq;
            if next <= t + 1e-12 * (1.0 + t) {
                n += 1.0;
                next = (n * PI - phase) / freq;
            }
            let mid = freq * 0.5 * (t + next) + phase;
            (if mid.sin() >= 0.0 { m } else { -m }, next)
        }
        Adversary::RandomPiecewise {
            seed,
            dwell,
            extreme,
        } => {
            let k = piece(t, dwell);
            let u = unit(seed, k as u64);
            let s = if extreme {
                if u >= 0.5 {
                    m
                } else {
                    -m
                }
            } else {
                m * (2.0 * u - 1.0)
            };
            (s, (k + 1.0) * dwell)
        }
        Adversary::Constant { sigma } => (sigma, f64::INFINITY),
    }
}

fn run_trial(
    solver: &mut Dop853<6>,
    gains: &Gains,
    prep: &Prepared,
    cfg: &FalsifyConfig,
    trial: &Trial,
) -> TrialResult {
    let mut chk = Checker::new(prep, cfg, &trial.e0);
    let mut stats = Stats::default();
    let mut segments = 0usize;
    let mut e = trial.e0;
    let mut t = 0.0;
    let t_end = cfg.t_end;
    let mut alive = chk.observe(0.0, &e);
    while alive && t < t_end {
        let (v_ref, omega_ref, ref_next) = reference_at(&trial.reference, &prep.pbox, t);
        let (sigma, slip_next) = slip_at(&trial.adversary, prep, gains, cfg, t, &e, v_ref);
        let mut t1 = ref_next.min(slip_next).min(t + MAX_SEGMENT);
        if t1 >= t_end || t_end - t1 <= 1e-9 * t_end {
            t1 = t_end;
        }
        if t1 <= t {
            // Cannot happen with the piece rule above; stop rather than loop.
            chk.stop = Some(format!("internal: empty segment at t = {t}"));
            break;
        }
        let reference = ReferenceProfile::Constant {
            v: v_ref,
            omega: omega_ref,
        };
        let slip = SlipProfile::Constant(sigma);
        let mut sys = RobotSystem::new(*gains, &reference, &slip);
        // Re-centre: the reference at the origin, the robot realizing e (rigid motions of the
        // plane leave the closed loop invariant), so positions stay O(|e|).
        let (q_ref, q_pos) = postures_for_error(&e);
        let mut y = [q_ref[0], q_ref[1], q_ref[2], q_pos[0], q_pos[1], q_pos[2]];
        let check_step = cfg.check_step;
        let r = solver.integrate_with_steps(
            &mut sys,
            t,
            t1,
            &mut y,
            &[],
            |_, _| {},
            |step| {
                let (a, b) = (step.t_start(), step.t_end());
                let n = ((b - a) / check_step).ceil().max(1.0) as usize;
                let mut yk = [0.0; 6];
                for k in 1..=n {
                    let tk = if k == n {
                        b
                    } else {
                        a + (b - a) * k as f64 / n as f64
                    };
                    step.eval_into(tk, &mut yk);
                    let ek = posture_error(&[yk[0], yk[1], yk[2]], &[yk[3], yk[4], yk[5]]);
                    if !chk.observe(tk, &ek) {
                        return ControlFlow::Break(());
                    }
                }
                ControlFlow::Continue(())
            },
        );
        segments += 1;
        match r {
            Ok(s) => {
                stats += s;
                if chk.stop.is_some() {
                    alive = false;
                } else {
                    e = posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
                    t = t1;
                }
            }
            Err(err) => {
                chk.stop = Some(format!("integration stopped: {err}"));
                alive = false;
            }
        }
    }
    let t_reached = if chk.stop.is_some() { chk.last_t } else { t };
    TrialResult {
        trial: *trial,
        late_max_norm: chk.late_max_norm,
        late_max_norm_t: chk.late_max_norm_t,
        late_max_abs: chk.late_max_abs,
        late_max_v: chk.late_max_v,
        late_samples: chk.late_samples,
        max_norm: chk.max_norm,
        excursions: chk.worst.iter().flatten().copied().collect(),
        stopped: chk.stop,
        t_reached,
        final_error: e,
        stats,
        segments,
    }
}

#[cfg(test)]
mod tests;
