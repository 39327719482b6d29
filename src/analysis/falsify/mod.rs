//! Falsification: trying hard to break a certificate with admissible inputs.
//!
//! A certificate ([`Guarantee`]) promises bounds on every trajectory of the closed loop whose
//! inputs stay in its box Θ and whose initial error lies in its basin. [`falsify`] runs many
//! full nonlinear simulations (the six-state model of [`crate::sim`]: reference unicycle and
//! robot with lateral slip, Fierro–Lewis law (7), run on the simulator's segment driver
//! [`crate::sim::Driver`]) with adversarial slip `σ(t) ∈ [−M_σ, M_σ]` and checks every claim
//! densely along each trajectory. Every adversary is a [`crate::sim::SlipProfile`]
//! ([`Adversary::slip`]); the submodules:
//!
//! - [`adversaries`]: the slips and references of the trials, the resonance they aim at;
//! - [`trials`](mod@trials): the trial list (seeded) and running one trial;
//! - [`checks`]: the certificate's claims checked along a trajectory;
//! - [`report`]: the summary of a run;
//! - [`box_attack`](mod@box_attack): no certificate — the strongest adversaries against the box
//!   itself, measuring the ultimate error and whether the robot loops or spins away.
//!
//! The adversaries ([`Adversary`]):
//!
//! - **worst case for a quadratic** `W = eᵀQe` ([`Adversary::WorstCase`]): `Ẇ` is affine in σ
//!   (σ enters `f` through `−k1 σ e1` in `ė2` and `g` through `−v_ref σ`), with
//!   `∂Ẇ/∂σ = −2 (Qe)₂ v_x`, `v_x = v_ref + k1 e1`; the adversary puts σ at the bound of that
//!   sign. Q is the certificate's own `P` (the pointwise worst case for its `V`), the identity,
//!   or the energy of the lateral/heading oscillator of the linearization (which pumps the
//!   resonance). State feedback makes the right-hand side discontinuous, so σ is held constant
//!   on a fixed grid of period [`FalsifyConfig::dt_hold`] (zero-order hold, decided from the
//!   state at each hold instant: [`crate::sim::SlipProfile::Feedback`]); every hold interval
//!   is a fresh integrator call.
//! - **periodic bang-bang** ([`Adversary::BangBang`]): `σ = M_σ sign(sin(ω t + φ))`, ω spread
//!   over `[FREQ_LO, FREQ_HI]·ω_res` with `ω_res` the oscillation frequency of the linearization at
//!   the trial's reference point ([`resonance`]).
//! - **seeded random piecewise-constant slip** ([`Adversary::RandomPiecewise`]) with dwell
//!   times around the resonance half-period.
//! - **constant slip** at `±M_σ` ([`Adversary::Constant`]): the equilibria of docs/math.md §8.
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
//! - **Shell certificates** (`V = z(e)ᵀPz(e)` of any basis, basin `{V ≤ γ_b} ∩ R`): initial
//!   errors are drawn inside the basin (on its boundary along a ray, or inside), the
//!   attraction envelope is checked as for ellipsoids (so `V` enters `{V ≤ 1}` and stays),
//!   `‖e‖ ≤ radius` and `|eᵢ| ≤ component_bounds[i]` at the samples where the envelope or `V`
//!   is `≤ 1` (the bounds are of `{V ≤ 1} ∩ R`), and `e(t) ∈ R` at every sample
//!   ([`Claim::Region`]): the claim holds only inside `R`, whose boundary lies outside the
//!   basin, so a trajectory that leaves `R` breaks the certificate.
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

use rayon::prelude::*;
use thiserror::Error;

use crate::certificate::Guarantee;
use crate::model::{Gains, ModelError};
use crate::ode::{OdeError, Options};
use crate::sim::Driver;

pub mod adversaries;
pub mod box_attack;
#[cfg(test)]
mod box_tests;
pub mod checks;
pub mod report;
#[cfg(test)]
mod tests;
pub mod trials;

pub use crate::sim::postures_for_error;
pub use crate::sim::slip::worst_sigma;
pub use adversaries::{resonance, Adversary, ReferencePlan, Target, FREQ_HI, FREQ_LO};
pub use box_attack::{
    box_attack, box_trajectory, box_trials, run_box_trial, BoxAdversary, BoxAttackConfig,
    BoxAttackReport, BoxReference, BoxTrial, BoxTrialResult, BoxVerdict, Energy, Escape, Piece,
    TrajectorySample,
};
pub use checks::{Claim, Excursion, StopReason};
pub use report::{FalsifyReport, Found, KindSummary, Verdict};
pub use trials::{run_one, trials, Start, Trial, TrialResult};

use checks::Prepared;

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
#[non_exhaustive]
pub enum FalsifyError {
    /// A configuration value that breaks its rule.
    #[error("{name} = {} violates the rule {rule}", crate::model::Num(*.value))]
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
    let list = trials::make_trials(gains, &prep, cfg)?;
    let results: Vec<TrialResult> = list
        .par_iter()
        .map_init(
            || Driver::new(cfg.options),
            |driver, trial| {
                let driver = driver.as_mut().map_err(|e| FalsifyError::Ode(e.clone()))?;
                let r = trials::run_trial(driver, gains, &prep, cfg, trial);
                progress();
                Ok(r)
            },
        )
        .collect::<Result<_, FalsifyError>>()?;
    let b = &prep.pbox;
    Ok(report::summarize(
        cfg,
        &prep,
        g,
        resonance(gains, 0.5 * (b.mu() + b.m_v()), 0.0),
        results,
    ))
}
