//! The DOP853 integrator: workspace, step loop, step-size control and dense output.

// Component loops index several parallel arrays at once, like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use std::ops::ControlFlow;

use super::tableau::{
    Row, C, C10, C11, C12, C14, C15, C16, C2, C3, C4, C5, C6, C7, C8, C9, DENSE, ERR3, ERR5, ROW10,
    ROW11, ROW12, ROW14, ROW15, ROW16, ROW2, ROW3, ROW4, ROW5, ROW6, ROW7, ROW8, ROW9, WEIGHTS,
};
use super::{OdeError, Options, Stats, System};

/// Stage derivatives kept per step: 12 stages, the FSAL stage 13 and the dense stages 14–16.
const STAGES: usize = 16;
/// Index of the FSAL stage `F(t + h, y_new)`.
const FSAL: usize = 12;
/// Safety factor of the step-size controller (`dop853.f`: `SAFE`).
const SAFETY: f64 = 0.9;
/// Smallest step-size ratio `h_new / h` (`dop853.f`: `FAC1`).
const FAC1: f64 = 0.333;
/// Largest step-size ratio `h_new / h` (`dop853.f`: `FAC2`).
const FAC2: f64 = 6.0;
/// Exponent of the error in the controller: `1/8 − 0.2·beta` with `beta = 0`.
const EXPO: f64 = 1.0 / 8.0;

// The stage loop below spells out stages 2–12 with their nodes; keep `C` in step.
const _: () = assert!(C[1] == C2 && C[5] == C6 && C[11] == C12 && C[13] == C14);

/// The 7th-order continuous extension of one accepted step `[t_start, t_end]`.
///
/// `eval(t_start)` is the state at the start of the step and `eval(t_end)` the accepted
/// state at its end (both up to rounding in the last bits); in between the error is of the
/// order of the integration tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseStep<const N: usize> {
    t_start: f64,
    t_end: f64,
    h: f64,
    /// `dop853.f`'s `CONT`: `y(t_start + s·h) = c0 + s(c1 + (1−s)(c2 + s(c3 + (1−s)(c4 +
    /// s(c5 + (1−s)(c6 + s·c7))))))`.
    coef: [[f64; N]; 8],
}

impl<const N: usize> DenseStep<N> {
    fn zeroed() -> Self {
        Self {
            t_start: 0.0,
            t_end: 0.0,
            h: 0.0,
            coef: [[0.0; N]; 8],
        }
    }

    /// Start of the step.
    pub fn t_start(&self) -> f64 {
        self.t_start
    }

    /// End of the step (exactly the `t1` of the call for the last step).
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// The state at the start of the step, exactly as the integrator held it.
    pub fn y_start(&self) -> &[f64; N] {
        &self.coef[0]
    }

    /// The interpolated state at `t`. Meant for `t ∈ [t_start, t_end]`; outside it the
    /// polynomial is extrapolated (no panic, no accuracy guarantee).
    pub fn eval(&self, t: f64) -> [f64; N] {
        let mut out = [0.0; N];
        self.eval_into(t, &mut out);
        out
    }

    /// As [`eval`](Self::eval), writing into `out`.
    pub fn eval_into(&self, t: f64, out: &mut [f64; N]) {
        let s = (t - self.t_start) / self.h;
        let s1 = 1.0 - s;
        let c = &self.coef;
        for (i, o) in out.iter_mut().enumerate() {
            let conv = c[4][i] + s * (c[5][i] + s1 * (c[6][i] + s * c[7][i]));
            *o = c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * conv)));
        }
    }
}

/// DOP853 with a reusable workspace (no heap allocation per step or per call).
///
/// One value serves any number of [`integrate`](Self::integrate) calls; it holds no state
/// that carries from one call to the next except the options.
#[derive(Debug, Clone)]
pub struct Dop853<const N: usize> {
    opts: Options,
    /// Stage derivatives `k[i] = F(t + cᵢ·h, Yᵢ)`, 0-based stage index.
    k: [[f64; N]; STAGES],
    /// Argument `Yᵢ` of the stage being evaluated.
    y_stage: [f64; N],
    /// Candidate state at `t + h`.
    y_new: [f64; N],
    /// Continuous extension of the latest step that needed one.
    dense: DenseStep<N>,
}

/// `Σ coefficient · k[index][i]` over one sparse row.
#[inline(always)]
fn dot<const N: usize, const M: usize>(row: &Row<M>, k: &[[f64; N]; STAGES], i: usize) -> f64 {
    let mut acc = 0.0;
    for &(j, a) in row {
        acc += a * k[j][i];
    }
    acc
}

#[inline(always)]
fn all_finite<const N: usize>(v: &[f64; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Evaluates one stage: `k[idx] = F(t + c·h, y + h·Σ row·k)`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage<S: System<N>, const N: usize, const M: usize>(
    sys: &mut S,
    k: &mut [[f64; N]; STAGES],
    y_stage: &mut [f64; N],
    y: &[f64; N],
    t: f64,
    h: f64,
    c: f64,
    row: &Row<M>,
    idx: usize,
) {
    for i in 0..N {
        y_stage[i] = y[i] + h * dot(row, k, i);
    }
    sys.rhs(t + c * h, y_stage, &mut k[idx]);
}

impl<const N: usize> Dop853<N> {
    /// A workspace for the given options, after [`Options::validate`].
    pub fn new(opts: Options) -> Result<Self, OdeError> {
        opts.validate()?;
        Ok(Self {
            opts,
            k: [[0.0; N]; STAGES],
            y_stage: [0.0; N],
            y_new: [0.0; N],
            dense: DenseStep::zeroed(),
        })
    }

    /// The options this workspace was built with.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// Integrates from t0 to t1 (> t0), updating y in place to y(t1). For every grid time g with
    /// t0 <= g <= t1 (sorted ascending), calls observer(g, &y(g)) using the 7th-order dense output
    /// (exactly y0 at g == t0 and the final state at g == t1). Each call starts fresh (no FSAL
    /// across calls: callers split at input breakpoints). Returns the counters of this call.
    ///
    /// Grid times are validated before anything is evaluated (duplicates are allowed and
    /// reported once each). A grid time that coincides with the end of a step receives that
    /// step's state itself. On an error, `y` holds the last accepted state and the observer
    /// has seen the grid times up to it.
    pub fn integrate<S: System<N>, O: FnMut(f64, &[f64; N])>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &mut [f64; N],
        grid: &[f64],
        observer: O,
    ) -> Result<Stats, OdeError> {
        let mut observer = observer;
        self.run(
            sys,
            t0,
            t1,
            y,
            grid,
            |t, y| {
                observer(t, y);
                ControlFlow::Continue(())
            },
            false,
            |_| ControlFlow::Continue(()),
        )
    }

    /// As [`integrate`](Self::integrate), with an observer that may end the call: when it
    /// returns `ControlFlow::Break(())` for a grid time, the call ends successfully at the end
    /// of the step holding that time (`y` then holds `y(step end)`), and the later grid times
    /// are not reported (a break at `t0` itself ends the call before the first step, with `y`
    /// unchanged). Continuous extensions are formed only for steps holding grid times,
    /// as in [`integrate`](Self::integrate).
    pub fn integrate_until<S: System<N>, O: FnMut(f64, &[f64; N]) -> ControlFlow<()>>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &mut [f64; N],
        grid: &[f64],
        observer: O,
    ) -> Result<Stats, OdeError> {
        self.run(sys, t0, t1, y, grid, observer, false, |_| {
            ControlFlow::Continue(())
        })
    }

    /// As [`integrate`](Self::integrate), and after every accepted step (and after the grid
    /// times inside it were reported) calls `on_step` with the step's continuous extension —
    /// e.g. to locate extrema or events densely. Returning `ControlFlow::Break(())` ends the
    /// call successfully at the end of that step: `y` then holds `y(step.t_end())` and the
    /// grid times after it are not reported. Every accepted step forms its dense output
    /// here (3 more evaluations per step; see the counters in the module documentation).
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_with_steps<S, O, P>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &mut [f64; N],
        grid: &[f64],
        observer: O,
        on_step: P,
    ) -> Result<Stats, OdeError>
    where
        S: System<N>,
        O: FnMut(f64, &[f64; N]),
        P: FnMut(&DenseStep<N>) -> ControlFlow<()>,
    {
        let mut observer = observer;
        self.run(
            sys,
            t0,
            t1,
            y,
            grid,
            |t, y| {
                observer(t, y);
                ControlFlow::Continue(())
            },
            true,
            on_step,
        )
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn run<S, O, P>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        y: &mut [f64; N],
        grid: &[f64],
        mut observer: O,
        always_dense: bool,
        mut on_step: P,
    ) -> Result<Stats, OdeError>
    where
        S: System<N>,
        O: FnMut(f64, &[f64; N]) -> ControlFlow<()>,
        P: FnMut(&DenseStep<N>) -> ControlFlow<()>,
    {
        if !(t0.is_finite() && t1.is_finite() && t0 < t1) {
            return Err(OdeError::InvalidInterval { t0, t1 });
        }
        let mut previous = t0;
        for (index, &t) in grid.iter().enumerate() {
            if !(t >= previous && t <= t1) {
                return Err(OdeError::InvalidGrid { index, t });
            }
            previous = t;
        }
        if !all_finite(y) {
            return Err(OdeError::NonFinite { t: t0 });
        }

        let mut stats = Stats::default();
        let mut next = 0; // first grid time not yet reported
        while next < grid.len() && grid[next] == t0 {
            next += 1;
            if observer(t0, y).is_break() {
                return Ok(stats);
            }
        }

        sys.rhs(t0, y, &mut self.k[0]);
        stats.rhs_evaluations += 1;
        if !all_finite(&self.k[0]) {
            return Err(OdeError::NonFinite { t: t0 });
        }

        let h_max = self.opts.h_max.min(t1 - t0);
        let mut h = match self.opts.h_init {
            Some(h) => h.min(h_max),
            None => {
                stats.rhs_evaluations += 1;
                self.initial_step(sys, t0, y, h_max)
            }
        };
        let (rtol, atol) = (self.opts.rtol, self.opts.atol);
        let mut t = t0;
        let mut last = false;
        let mut reject = false;
        let mut nonfinite = false; // the latest rejection was caused by NaN/∞

        loop {
            if stats.steps >= self.opts.max_steps {
                return Err(OdeError::TooManySteps {
                    t,
                    steps: stats.steps,
                });
            }
            if h.is_nan() || 0.1 * h.abs() <= t.abs() * f64::EPSILON {
                return Err(if nonfinite {
                    OdeError::NonFinite { t }
                } else {
                    OdeError::StepSizeUnderflow { t, h }
                });
            }
            if t + 1.01 * h > t1 {
                h = t1 - t;
                last = true;
            }
            stats.steps += 1;

            // Stages 2–12 (stage 1 is the FSAL derivative already in k[0]).
            let (k, ys) = (&mut self.k, &mut self.y_stage);
            stage(sys, k, ys, y, t, h, C2, &ROW2, 1);
            stage(sys, k, ys, y, t, h, C3, &ROW3, 2);
            stage(sys, k, ys, y, t, h, C4, &ROW4, 3);
            stage(sys, k, ys, y, t, h, C5, &ROW5, 4);
            stage(sys, k, ys, y, t, h, C6, &ROW6, 5);
            stage(sys, k, ys, y, t, h, C7, &ROW7, 6);
            stage(sys, k, ys, y, t, h, C8, &ROW8, 7);
            stage(sys, k, ys, y, t, h, C9, &ROW9, 8);
            stage(sys, k, ys, y, t, h, C10, &ROW10, 9);
            stage(sys, k, ys, y, t, h, C11, &ROW11, 10);
            stage(sys, k, ys, y, t, h, C12, &ROW12, 11);
            stats.rhs_evaluations += 11;

            // New state and Hairer's combined error estimate.
            let mut err5 = 0.0;
            let mut err3 = 0.0;
            for i in 0..N {
                let increment = dot(&WEIGHTS, k, i);
                let y1 = y[i] + h * increment;
                self.y_new[i] = y1;
                let sk = atol + rtol * y[i].abs().max(y1.abs());
                let e3 = (increment - dot(&ERR3, k, i)) / sk;
                let e5 = dot(&ERR5, k, i) / sk;
                err3 += e3 * e3;
                err5 += e5 * e5;
            }
            let mut deno = err5 + 0.01 * err3;
            if deno <= 0.0 {
                deno = 1.0;
            }
            let err = h.abs() * err5 * (1.0 / (N as f64 * deno)).sqrt();

            if !(err.is_finite() && all_finite(&self.y_new)) {
                // NaN/∞ in the stages: retry with the smallest allowed ratio.
                stats.rejected += 1;
                nonfinite = true;
                reject = true;
                last = false;
                h *= FAC1;
                continue;
            }
            nonfinite = false;
            let fac11 = err.powf(EXPO);
            if err > 1.0 {
                stats.rejected += 1;
                reject = true;
                last = false;
                h /= (1.0 / FAC1).min(fac11 / SAFETY);
                continue;
            }

            // Accepted.
            stats.accepted += 1;
            let t_new = if last { t1 } else { t + h };
            sys.rhs(t_new, &self.y_new, &mut self.k[FSAL]);
            stats.rhs_evaluations += 1;
            if !all_finite(&self.k[FSAL]) {
                *y = self.y_new;
                return Err(OdeError::NonFinite { t: t_new });
            }

            if always_dense || (next < grid.len() && grid[next] < t_new) {
                self.form_dense(sys, t, t_new, h, y);
                stats.rhs_evaluations += 3;
            }
            let mut stop = false;
            while !stop && next < grid.len() && grid[next] <= t_new {
                let g = grid[next];
                let flow = if g == t_new {
                    observer(g, &self.y_new)
                } else {
                    observer(g, &self.dense.eval(g))
                };
                stop = flow.is_break();
                next += 1;
            }
            *y = self.y_new;
            if stop || (always_dense && on_step(&self.dense).is_break()) {
                return Ok(stats);
            }
            if last {
                return Ok(stats);
            }
            self.k[0] = self.k[FSAL];
            t = t_new;

            let mut h_new = h / (1.0 / FAC2).max((1.0 / FAC1).min(fac11 / SAFETY));
            h_new = h_new.min(h_max);
            if reject {
                h_new = h_new.min(h);
            }
            reject = false;
            h = h_new;
        }
    }

    /// Hairer's `HINIT` for order 8: `h` with `h⁸·max(‖F‖, ‖F'‖) ≈ 0.01` from one explicit
    /// Euler step (one evaluation of `F`, written into `k[1]` as scratch).
    fn initial_step<S: System<N>>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y: &[f64; N],
        h_max: f64,
    ) -> f64 {
        let (rtol, atol) = (self.opts.rtol, self.opts.atol);
        let f0 = self.k[0];
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..N {
            let sk = atol + rtol * y[i].abs();
            dnf += (f0[i] / sk).powi(2);
            dny += (y[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(h_max);
        for i in 0..N {
            self.y_stage[i] = y[i] + h * f0[i];
        }
        sys.rhs(t0 + h, &self.y_stage, &mut self.k[1]);
        let mut der2 = 0.0;
        for i in 0..N {
            let sk = atol + rtol * y[i].abs();
            der2 += ((self.k[1][i] - f0[i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 8.0)
        };
        (100.0 * h).min(h1).min(h_max)
    }

    /// Forms the continuous extension of the accepted step `[t, t_new]` from the stages in
    /// `k` (with the FSAL stage), evaluating the three extra stages 14–16.
    fn form_dense<S: System<N>>(&mut self, sys: &mut S, t: f64, t_new: f64, h: f64, y: &[f64; N]) {
        let (k, ys) = (&mut self.k, &mut self.y_stage);
        stage(sys, k, ys, y, t, h, C14, &ROW14, 13);
        stage(sys, k, ys, y, t, h, C15, &ROW15, 14);
        stage(sys, k, ys, y, t, h, C16, &ROW16, 15);
        let d = &mut self.dense;
        d.t_start = t;
        d.t_end = t_new;
        d.h = h;
        for i in 0..N {
            let ydiff = self.y_new[i] - y[i];
            let bspl = h * k[0][i] - ydiff;
            d.coef[0][i] = y[i];
            d.coef[1][i] = ydiff;
            d.coef[2][i] = bspl;
            d.coef[3][i] = ydiff - h * k[FSAL][i] - bspl;
            for (r, row) in DENSE.iter().enumerate() {
                d.coef[4 + r][i] = h * dot(row, k, i);
            }
        }
    }
}
