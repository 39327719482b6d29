//! Adaptive explicit Runge–Kutta integration of order 8: DOP853 of Hairer, Nørsett and
//! Wanner (*Solving Ordinary Differential Equations I*, 2nd ed., §II.10), written in-house.
//!
//! The module depends on nothing else in the crate. It solves `ẏ = F(t, y)`, `y ∈ ℝᴺ`, with
//! `N` a compile-time constant, on one interval `[t0, t1]` per call:
//!
//! - **Method.** The 12-stage, order-8 formula of `dop853.f` with its coefficients (nodes
//!   `c12 = c13 = 1`, so right-hand sides that depend on `t` are handled correctly). The
//!   last stage of an accepted step is the first of the next (FSAL) *within one call*; every
//!   call starts afresh with `F(t0, y0)`, so callers split the interval at discontinuities
//!   of their inputs.
//! - **Error control.** As `dop853.f`: with `skᵢ = atol + rtol·max(|y0ᵢ|, |y1ᵢ|)`, the
//!   5th-order estimate `e5` and the 3rd-order estimate `e3` are combined into
//!   `err = |h|·Σ(e5ᵢ/skᵢ)² / √(N·(Σ(e5ᵢ/skᵢ)² + 0.01·Σ(e3ᵢ/skᵢ)²))`; a step is accepted
//!   when `err ≤ 1`. The new step is `h·min(6, max(0.333, 0.9·err^(-1/8)))` (safety 0.9,
//!   `fac1 = 0.333`, `fac2 = 6`, `beta = 0`, Hairer's defaults), capped by `h_max`, and never
//!   larger than the step just accepted when the previous attempt was rejected.
//! - **Non-finite values.** A step whose stages produce NaN or ±∞ is rejected and retried
//!   with `h·0.333`; if the step size then underflows the call fails with
//!   [`OdeError::NonFinite`]. A non-finite initial state or `F(t0, y0)`, or a non-finite
//!   derivative at an accepted state, fails at once with [`OdeError::NonFinite`].
//! - **End of the interval.** When `t + 1.01·h ≥ t1` the step is shortened to land exactly
//!   on `t1` (the returned state is at `t1` itself, not at a rounded `t + h`).
//! - **Step-size underflow.** When `|h| ≤ 10·ε·|t|` (ε = `f64::EPSILON`) the call fails
//!   with [`OdeError::StepSizeUnderflow`].
//! - **Dense output.** The 7th-order continuous extension of `dop853.f` (three extra
//!   stages per step, formed only for the steps that need it): [`DenseStep::eval`].
//!
//! ## Counters
//! For one successful call, [`Stats`] satisfies
//! `steps = accepted + rejected` and
//! `rhs_evaluations = 1 + H + 11·steps + accepted + 3·D`, where `H = 1` when the initial step
//! comes from Hairer's heuristic (`h_init = None`) and `0` otherwise, and `D` is the number of
//! accepted steps whose continuous extension was formed: with [`Dop853::integrate`], the
//! steps whose open interval `(t_start, t_end)` contains a grid time; with
//! [`Dop853::integrate_with_steps`], every accepted step. (Rejections during the first
//! step count too, unlike `dop853.f`'s `NREJCT`.)
//!
//! No heap allocation happens in [`Dop853::new`] or [`Dop853::integrate`]: the workspace is
//! a set of fixed-size arrays inside [`Dop853`].

mod dop853;
mod tableau;

pub use dop853::{DenseStep, Dop853};

use std::ops::AddAssign;

/// Right-hand side of ẏ = F(t, y), dimension N.
pub trait System<const N: usize> {
    /// Writes F(t, y) into dy.
    fn rhs(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]);
}

/// Integrator settings. Checked by [`Dop853::new`]:
/// `rtol` finite and `> 10·ε`, `atol` finite and `> 0`, `h_init` (if given) finite and `> 0`,
/// `h_max > 0` (may be `+∞`), `max_steps ≥ 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Relative tolerance (default `1e-12`).
    pub rtol: f64,
    /// Absolute tolerance (default `1e-12`).
    pub atol: f64,
    /// First trial step; `None` (default) uses Hairer's initial-step heuristic `HINIT`,
    /// which costs one extra right-hand-side evaluation.
    pub h_init: Option<f64>,
    /// Largest step taken (default `f64::INFINITY`; the interval length caps it anyway).
    pub h_max: f64,
    /// Largest number of step attempts (accepted + rejected) per call (default 10,000,000).
    pub max_steps: u64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            rtol: 1e-12,
            atol: 1e-12,
            h_init: None,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
        }
    }
}

impl Options {
    /// Checks the rules listed on [`Options`]; the error names the violated rule.
    pub fn validate(&self) -> Result<(), OdeError> {
        let fail = |what, value| Err(OdeError::InvalidOptions { what, value });
        if !(self.rtol.is_finite() && self.rtol > 10.0 * f64::EPSILON) {
            return fail("rtol must be finite and > 10·f64::EPSILON", self.rtol);
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return fail("atol must be finite and > 0", self.atol);
        }
        if let Some(h) = self.h_init {
            if !(h.is_finite() && h > 0.0) {
                return fail("h_init must be finite and > 0", h);
            }
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return fail("h_max must be > 0 (+inf allowed)", self.h_max);
        }
        if self.max_steps == 0 {
            return fail("max_steps must be >= 1", 0.0);
        }
        Ok(())
    }
}

/// Counters of one or several integrate calls (accumulate with += via AddAssign).
/// The relations between them are stated in the [module documentation](self).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Step attempts, accepted or rejected.
    pub steps: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (error too large or non-finite stages).
    pub rejected: u64,
    /// Calls of [`System::rhs`].
    pub rhs_evaluations: u64,
}

impl AddAssign for Stats {
    fn add_assign(&mut self, other: Self) {
        self.steps += other.steps;
        self.accepted += other.accepted;
        self.rejected += other.rejected;
        self.rhs_evaluations += other.rhs_evaluations;
    }
}

/// Why an integration could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OdeError {
    /// An [`Options`] field violates its rule.
    #[error("invalid ODE options: {what} (got {value:?})")]
    InvalidOptions {
        /// The rule that was violated, naming the field.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The interval is not `t0 < t1` with both ends finite.
    #[error("invalid interval [{t0}, {t1}]: need finite t0 < t1")]
    InvalidInterval {
        /// Start of the interval.
        t0: f64,
        /// End of the interval.
        t1: f64,
    },
    /// A grid time is out of order or outside `[t0, t1]`.
    #[error("invalid output grid at index {index} (t = {t}): times must be ascending and inside [t0, t1]")]
    InvalidGrid {
        /// Index of the first offending grid time.
        index: usize,
        /// Its value.
        t: f64,
    },
    /// The step size fell below `10·ε·|t|`.
    #[error("step size underflow at t = {t} (h = {h})")]
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The state or its derivative became NaN or infinite.
    #[error("state or derivative is not finite at t = {t}")]
    NonFinite {
        /// Time at which it happened (for rejected steps: the start of the step).
        t: f64,
    },
    /// `max_steps` step attempts did not reach `t1`.
    #[error("too many steps: {steps} attempts reached only t = {t}")]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// Step attempts made.
        steps: u64,
    },
}

#[cfg(test)]
mod tests;
