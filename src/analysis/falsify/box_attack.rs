//! The box attack: how large the ultimate error of the robot gets on a box Θ, with no
//! certificate to aim at.
//!
//! [`box_attack`] runs a list of seeded trials ([`box_trials`]) of the closed loop over
//! `t ∈ [0, T]` with the inputs `σ(t) ∈ [−M_σ, M_σ]`, `v_ref(t) ∈ [μ, M_v]`,
//! `|ω_ref(t)| ≤ M_ω` all free to jump (piecewise constant), and measures the largest `‖e‖`
//! and `|e_i|` over the late window `[T/2, T]` — the ultimate bound as the trials found it.
//! The trials integrate the error dynamics (8)–(10) `ė = f(θ, e) + g(θ)` themselves (three
//! states, `e3` not wrapped: exactly the error of the six-state simulator,
//! `sim::robot`'s test), piece by piece, every piece a fresh integrator call, because the
//! receding-horizon adversary restarts candidate simulations from the current error.
//!
//! The adversaries ([`BoxAdversary`]):
//! - **receding horizon** ([`BoxAdversary::Receding`]): every `step` seconds, every candidate
//!   — `σ = ±M_σ` on each of the next `pieces` steps (`2^pieces` patterns), for every
//!   reference corner when the reference is adversarial — is simulated from the current
//!   error, and the first step of the one whose [`Energy`] at the end of the look-ahead is
//!   largest is applied (ties: the first candidate);
//! - **worst case** ([`BoxAdversary::WorstCase`]): zero-order-hold state feedback, on each
//!   hold the `σ = ±M_σ` (and reference corner) maximizing `d/dt` of the energy;
//! - **periodic bang-bang** across the resonance ([`super::resonance`]), **random switching**
//!   between `±M_σ`, **constant** `σ = ±M_σ` (the equilibria of docs/math.md §8).
//!
//! The reference of a trial ([`BoxReference`]) is a fixed corner of the `(v_ref, ω_ref)`
//! rectangle, random corners held for a dwell, or — for the two greedy adversaries — chosen
//! by the adversary with σ.
//!
//! ## The verdict
//! A trial **loops** at the first sample with `|e3| > π`: the heading error passed a half
//! turn (the robot can end aligned again with a lateral offset, or keep turning). It **spins
//! away** at the first sample with `‖e‖ > spin_norm`, or when the integrator fails (a step
//! size underflow or non-finite values): the trial stops there. The run's verdict
//! ([`BoxVerdict`]) is `SpinsAway` if a trial spun away (the earliest), else `Loops` if a
//! trial looped (the earliest), else `Bounded`.
//!
//! Deterministic: the trials are a function of `(gains, box, config)`, run in parallel on
//! rayon's global pool and collected in order — unless a `time_limit` skips trials.

use std::f64::consts::PI;
use std::ops::ControlFlow;
use std::time::Instant;

use rayon::prelude::*;

use super::report::{by_kind, Found, KindSummary};
use super::{resonance, rule, FalsifyError, FREQ_HI, FREQ_LO, MAX_TRIALS};
use crate::model::{Gains, ParamBox};
use crate::ode::{Dop853, OdeError, Options, System};
use crate::sim::slip::{splitmix64, splitmix_unit};

/// The quantity the greedy adversaries drive up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Energy {
    /// `‖e‖²`.
    Norm,
    /// `½(k2 v e2 + k3 e3)² + ½ k2 v² e3²`: the energy of the lateral/heading oscillator
    /// `ë3 + k3 ė3 + k2 v² e3 = …` of the straight-line linearization at the speed `v` (fixed,
    /// so that candidates at different reference corners are compared on one function).
    Oscillator {
        /// The speed of the oscillator (m/s).
        v: f64,
    },
    /// `e3²`: the heading error, whose growth past π is a loop.
    Heading,
}

impl Energy {
    /// The energy at `e`.
    pub fn value(self, gains: &Gains, e: &[f64; 3]) -> f64 {
        match self {
            Energy::Norm => e[0] * e[0] + e[1] * e[1] + e[2] * e[2],
            Energy::Oscillator { v } => {
                let a = gains.k2() * v * e[1] + gains.k3() * e[2];
                0.5 * a * a + 0.5 * gains.k2() * v * v * e[2] * e[2]
            }
            Energy::Heading => e[2] * e[2],
        }
    }

    /// `norm`, `energy at v = …` or `heading`.
    pub fn describe(self) -> String {
        match self {
            Energy::Oscillator { v } => format!("energy at v = {v:.4}"),
            other => other.name().into(),
        }
    }

    /// `norm`, `energy` or `heading`.
    pub fn name(self) -> &'static str {
        match self {
            Energy::Norm => "norm",
            Energy::Oscillator { .. } => "energy",
            Energy::Heading => "heading",
        }
    }
}

/// How one trial chooses the slip (and, for the greedy ones, the reference).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoxAdversary {
    /// Receding-horizon search: every `step` s the best of the `±M_σ` patterns over the next
    /// `pieces` steps (by `energy` at the end of the look-ahead) gives the next step's σ.
    Receding {
        /// What is maximized.
        energy: Energy,
        /// Decision period (s), `> 0`.
        step: f64,
        /// Steps of the look-ahead, `1..=MAX_PIECES`.
        pieces: usize,
    },
    /// Zero-order-hold state feedback maximizing `d/dt energy` on each hold.
    WorstCase {
        /// What is maximized.
        energy: Energy,
    },
    /// `σ = M_σ sign(sin(freq·t + phase))` (`+M_σ` where the sine is 0).
    BangBang {
        /// Angular frequency (rad/s), `> 0`.
        freq: f64,
        /// Phase (rad).
        phase: f64,
    },
    /// `±M_σ` on `[k·dwell, (k+1)·dwell)` by `splitmix_unit(seed, k) ≥ ½`.
    RandomSwitching {
        /// Seed of the pieces.
        seed: u64,
        /// Piece length (s), `> 0`.
        dwell: f64,
    },
    /// `σ = sigma`.
    Constant {
        /// The value.
        sigma: f64,
    },
}

/// Longest look-ahead of a receding-horizon adversary, in decision steps.
pub const MAX_PIECES: usize = 8;

impl BoxAdversary {
    /// The family: `receding-energy`, `worst-case-norm`, `bang-bang`, `random`, `constant`, …
    pub fn kind(&self) -> String {
        match self {
            BoxAdversary::Receding { energy, .. } => format!("receding-{}", energy.name()),
            BoxAdversary::WorstCase { energy } => format!("worst-case-{}", energy.name()),
            BoxAdversary::BangBang { .. } => "bang-bang".into(),
            BoxAdversary::RandomSwitching { .. } => "random".into(),
            BoxAdversary::Constant { .. } => "constant".into(),
        }
    }

    /// One line with the parameters.
    pub fn describe(&self) -> String {
        match self {
            BoxAdversary::Receding {
                energy,
                step,
                pieces,
            } => format!(
                "receding horizon on {} (step {step:.4} s, look-ahead {pieces} steps)",
                energy.describe()
            ),
            BoxAdversary::WorstCase { energy } => {
                format!("worst-case state feedback on {}", energy.describe())
            }
            BoxAdversary::BangBang { freq, phase } => {
                format!("bang-bang at {freq:.4} rad/s, phase {phase:.4}")
            }
            BoxAdversary::RandomSwitching { seed, dwell } => {
                format!("random switching (seed {seed}, dwell {dwell:.4} s)")
            }
            BoxAdversary::Constant { sigma } => format!("constant sigma = {sigma}"),
        }
    }

    fn greedy(&self) -> bool {
        matches!(
            self,
            BoxAdversary::Receding { .. } | BoxAdversary::WorstCase { .. }
        )
    }
}

/// The reference of a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoxReference {
    /// Constant at this `(v_ref, ω_ref)`.
    Fixed {
        /// Forward speed.
        v_ref: f64,
        /// Angular speed.
        omega_ref: f64,
    },
    /// On `[k·dwell, (k+1)·dwell)` the corner `⌊4·splitmix_unit(seed, k)⌋` (of the distinct
    /// corners, modulo their number).
    RandomCorners {
        /// Seed.
        seed: u64,
        /// Piece length (s), `> 0`.
        dwell: f64,
    },
    /// Chosen by a greedy adversary together with σ, among the corners.
    Adversarial,
}

impl BoxReference {
    /// One line.
    pub fn describe(&self) -> String {
        match self {
            BoxReference::Fixed { v_ref, omega_ref } => {
                format!("v_ref = {v_ref}, omega_ref = {omega_ref}")
            }
            BoxReference::RandomCorners { seed, dwell } => {
                format!("random corners (seed {seed}, dwell {dwell:.4} s)")
            }
            BoxReference::Adversarial => "adversarial corners".into(),
        }
    }
}

/// One trial of a box attack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxTrial {
    /// Position in the list.
    pub index: usize,
    /// The slip.
    pub adversary: BoxAdversary,
    /// The reference.
    pub reference: BoxReference,
    /// Initial error.
    pub e0: [f64; 3],
}

/// Inputs held constant on `[t0, t1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Start (s).
    pub t0: f64,
    /// End (s).
    pub t1: f64,
    /// Slip.
    pub sigma: f64,
    /// Reference forward speed.
    pub v_ref: f64,
    /// Reference angular speed.
    pub omega_ref: f64,
}

/// Why a trial stopped before `t_end` (it spun away).
#[derive(Debug, Clone, PartialEq)]
pub enum Escape {
    /// `‖e‖` exceeded [`BoxAttackConfig::spin_norm`] (the value reached).
    Norm(f64),
    /// The integrator failed.
    Integrator(OdeError),
}

/// What one trial did.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxTrialResult {
    /// The trial.
    pub trial: BoxTrial,
    /// Largest `‖e‖` over the late window (0 when not reached).
    pub late_max_norm: f64,
    /// When it was reached.
    pub late_max_norm_t: f64,
    /// Largest `|e_i|` over the late window.
    pub late_max_abs: [f64; 3],
    /// Samples in the late window.
    pub late_samples: usize,
    /// Largest `‖e‖` over the whole run.
    pub max_norm: f64,
    /// First sample with `|e3| > π`.
    pub loop_t: Option<f64>,
    /// The spin-away, with its time.
    pub escape: Option<(f64, Escape)>,
    /// The time reached.
    pub t_reached: f64,
    /// The inputs applied, in order (replay them with [`box_trajectory`]).
    pub pieces: Vec<Piece>,
}

/// The conclusion of a box attack (the definitions are in the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum BoxVerdict {
    /// No trial looped or spun away.
    Bounded,
    /// A trial's heading error passed ±π (the earliest such trial and time).
    Loops {
        /// Time (s).
        t: f64,
        /// Trial index.
        trial: usize,
    },
    /// A trial's `‖e‖` passed `spin_norm` or its integration failed (the earliest).
    SpinsAway {
        /// Time (s).
        t: f64,
        /// Trial index.
        trial: usize,
    },
}

impl BoxVerdict {
    /// `bounded`, `loops` or `spins-away`.
    pub fn name(&self) -> &'static str {
        match self {
            BoxVerdict::Bounded => "bounded",
            BoxVerdict::Loops { .. } => "loops",
            BoxVerdict::SpinsAway { .. } => "spins-away",
        }
    }

    /// The trial that broke the box, if one did.
    pub fn trial(&self) -> Option<usize> {
        match *self {
            BoxVerdict::Bounded => None,
            BoxVerdict::Loops { trial, .. } | BoxVerdict::SpinsAway { trial, .. } => Some(trial),
        }
    }
}

/// Settings of a box attack. [`BoxAttackConfig::validate`] states the rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxAttackConfig {
    /// Number of trials, `1 ≤ trials ≤` [`MAX_TRIALS`].
    pub trials: usize,
    /// Length of each simulation (s), finite and `> 0`; the late window is `[t_end/2, t_end]`.
    pub t_end: f64,
    /// Seed of every random choice.
    pub seed: u64,
    /// Largest `‖e(0)‖` of the small initial errors (a third of the trials start at 0),
    /// finite and `≥ 0`.
    pub initial_error: f64,
    /// Zero-order-hold period (s) of the worst-case feedback, finite and `> 0`.
    pub hold: f64,
    /// Largest spacing (s) of the samples measured (dense output), finite and `> 0`.
    pub sample_step: f64,
    /// `‖e‖` past which a trial spins away, finite and `> π`.
    pub spin_norm: f64,
    /// Integrator options.
    pub options: Options,
    /// Wall-clock budget (s): trials not started by then are skipped (the report says how
    /// many). `None`: no limit. Finite and `> 0`.
    pub time_limit: Option<f64>,
}

impl Default for BoxAttackConfig {
    /// 60 trials of 200 s, seed 0, `‖e(0)‖ ≤ 0.1`, hold 0.02 s, samples every 0.02 s,
    /// spin-away at `‖e‖ > 50`, `rtol = atol = 1e−9`, no time limit.
    fn default() -> Self {
        BoxAttackConfig {
            trials: 60,
            t_end: 200.0,
            seed: 0,
            initial_error: 0.1,
            hold: 0.02,
            sample_step: 0.02,
            spin_norm: 50.0,
            options: Options {
                rtol: 1e-9,
                atol: 1e-9,
                ..Options::default()
            },
            time_limit: None,
        }
    }
}

impl BoxAttackConfig {
    /// Checks: `1 ≤ trials ≤ MAX_TRIALS`; `t_end`, `hold`, `sample_step` finite and `> 0`;
    /// `initial_error` finite and `≥ 0`; `spin_norm` finite and `> π`; `time_limit` (if any)
    /// finite and `> 0`; the integrator options valid.
    pub fn validate(&self) -> Result<(), FalsifyError> {
        rule(
            "trials",
            self.trials as f64,
            (1..=MAX_TRIALS).contains(&self.trials),
            "1 <= trials <= 1000000",
        )?;
        rule("t_end", self.t_end, self.t_end > 0.0, "t_end > 0")?;
        rule(
            "initial_error",
            self.initial_error,
            self.initial_error >= 0.0,
            "initial_error >= 0",
        )?;
        rule("hold", self.hold, self.hold > 0.0, "hold > 0")?;
        rule(
            "sample_step",
            self.sample_step,
            self.sample_step > 0.0,
            "sample_step > 0",
        )?;
        rule(
            "spin_norm",
            self.spin_norm,
            self.spin_norm > PI,
            "spin_norm > pi",
        )?;
        if let Some(l) = self.time_limit {
            rule("time_limit", l, l > 0.0, "time_limit > 0")?;
        }
        self.options.validate()?;
        Ok(())
    }

    /// The late window `[t_end/2, t_end]`.
    pub fn late_window(&self) -> (f64, f64) {
        (0.5 * self.t_end, self.t_end)
    }
}

/// Everything a box attack found.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxAttackReport {
    /// The configuration.
    pub config: BoxAttackConfig,
    /// The box.
    pub pbox: ParamBox,
    /// The distinct `(v_ref, ω_ref)` corners.
    pub corners: Vec<(f64, f64)>,
    /// [`super::resonance`] at `(M_v, 0)` (rad/s): the fastest oscillation the trials aim at.
    pub resonance: f64,
    /// Results per trial that ran, in order.
    pub trials: Vec<BoxTrialResult>,
    /// Trials skipped by the time limit.
    pub skipped: usize,
    /// Largest late `‖e‖`.
    pub worst_norm: Option<Found>,
    /// Largest late `|e_i|`.
    pub worst_components: Option<[Found; 3]>,
    /// Per adversary kind, sorted by kind.
    pub by_kind: Vec<KindSummary>,
    /// The conclusion.
    pub verdict: BoxVerdict,
}

impl BoxAttackReport {
    /// The trial whose trajectory shows the result: the verdict's, else the largest late
    /// `‖e‖`'s.
    pub fn witness(&self) -> Option<&BoxTrialResult> {
        let i = self.verdict.trial().or(self.worst_norm.map(|f| f.trial))?;
        self.trials.iter().find(|r| r.trial.index == i)
    }
}

/// The distinct `(v_ref, ω_ref)` corners of the box, `(M_v, 0)`-side first:
/// `(M_v, M_ω), (M_v, −M_ω), (μ, M_ω), (μ, −M_ω)` without duplicates.
pub fn reference_corners(b: &ParamBox) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(4);
    for p in [
        (b.m_v(), b.m_omega()),
        (b.m_v(), -b.m_omega()),
        (b.mu(), b.m_omega()),
        (b.mu(), -b.m_omega()),
    ] {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// The trial list (a function of its arguments). Cycles through ten families: receding
/// horizon on the oscillator energy at `M_v` (look-ahead 3 and 4 steps) and on `‖e‖²`
/// (3 steps), the step 1/12 to 1/3 of the resonance period at `(M_v, 0)` (the fastest
/// oscillation of the box); worst-case feedback on the oscillator energy at `M_v`, on `‖e‖²`
/// and on the oscillator energy at `(μ + M_v)/2`; two bang-bang frequencies in `[FREQ_LO, FREQ_HI]·ω_res`, random switching with
/// dwell around the resonance half-period, constant `±M_σ`. Greedy trials on a box with
/// several corners choose the reference (every other trial) or hold a corner; the others hold
/// a corner or jump between random corners. Every third trial starts at `e = 0`, the others at
/// a seeded error of norm `≤ initial_error`.
pub fn box_trials(gains: &Gains, pbox: &ParamBox, cfg: &BoxAttackConfig) -> Vec<BoxTrial> {
    let corners = reference_corners(pbox);
    let m = pbox.m_sigma();
    let golden = 0.618_033_988_749_894_9;
    (0..cfg.trials)
        .map(|i| {
            let seed = splitmix64(cfg.seed ^ 0xB0C5_A77A_C4ED_0000, i as u64);
            let u = |k: u64| splitmix_unit(seed, k);
            let round = i / 10;
            let corner = corners[(round + i) % corners.len()];
            let w_res = resonance(gains, corner.0, corner.1).max(1e-6);
            let period = 2.0 * PI / w_res;
            // the fastest oscillation of the box: the decision steps of the receding search
            let fast = 2.0 * PI / resonance(gains, pbox.m_v(), 0.0).max(1e-6);
            let osc = Energy::Oscillator { v: pbox.m_v() };
            let mid = Energy::Oscillator {
                v: 0.5 * (pbox.mu() + pbox.m_v()),
            };
            let adversary = match i % 10 {
                k @ 0..=2 => BoxAdversary::Receding {
                    energy: [osc, Energy::Norm, osc][k],
                    step: fast / 12.0
                        * [[1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [1.5, 2.5, 4.0]][k][round % 3],
                    pieces: [3, 3, 4][k],
                },
                k @ 3..=5 => BoxAdversary::WorstCase {
                    energy: [osc, Energy::Norm, mid][k - 3],
                },
                6 | 7 => {
                    let x = (0.5 + (2 * round + i % 2) as f64 * golden).fract();
                    BoxAdversary::BangBang {
                        freq: w_res * FREQ_LO * (FREQ_HI / FREQ_LO).powf(x),
                        phase: 2.0 * PI * u(1),
                    }
                }
                8 => BoxAdversary::RandomSwitching {
                    seed: splitmix64(seed, 2),
                    dwell: 0.5 * period * (0.5 + u(3)),
                },
                _ => BoxAdversary::Constant {
                    sigma: if round % 2 == 0 { m } else { -m },
                },
            };
            let reference = if corners.len() > 1 && adversary.greedy() && round % 2 == 0 {
                BoxReference::Adversarial
            } else if corners.len() > 1 && !adversary.greedy() && round % 2 == 1 {
                BoxReference::RandomCorners {
                    seed: splitmix64(seed, 4),
                    dwell: period * (0.5 + 4.0 * u(5)),
                }
            } else {
                BoxReference::Fixed {
                    v_ref: corner.0,
                    omega_ref: corner.1,
                }
            };
            let e0 = if i % 3 == 0 {
                [0.0; 3]
            } else {
                let d = [u(6) - 0.5, u(7) - 0.5, u(8) - 0.5];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-12);
                let r = cfg.initial_error * u(9).cbrt();
                d.map(|x| x / n * r)
            };
            BoxTrial {
                index: i,
                adversary,
                reference,
                e0,
            }
        })
        .collect()
}

/// The error dynamics (8)–(10) with inputs constant on a piece.
#[derive(Debug, Clone, Copy)]
struct ErrorSystem {
    k1: f64,
    k2: f64,
    k3: f64,
    v: f64,
    w: f64,
    s: f64,
}

impl ErrorSystem {
    fn new(gains: &Gains) -> Self {
        ErrorSystem {
            k1: gains.k1(),
            k2: gains.k2(),
            k3: gains.k3(),
            v: 0.0,
            w: 0.0,
            s: 0.0,
        }
    }

    fn set(&mut self, p: &Piece) {
        self.v = p.v_ref;
        self.w = p.omega_ref;
        self.s = p.sigma;
    }

    /// `ė` at `e`.
    #[inline(always)]
    fn eval(&self, e: &[f64; 3]) -> [f64; 3] {
        let omega = self.w + self.k2 * e[1] * self.v + self.k3 * e[2];
        let (s3, c3) = e[2].sin_cos();
        [
            -self.k1 * e[0] + e[1] * omega + self.v * (c3 - 1.0),
            -e[0] * (omega + self.k1 * self.s) + self.v * s3 - self.v * self.s,
            -self.k2 * e[1] * self.v - self.k3 * e[2],
        ]
    }
}

impl System<3> for ErrorSystem {
    #[inline(always)]
    fn rhs(&mut self, _t: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
        *dy = self.eval(y);
    }
}

/// Running statistics of the samples of one trial.
struct Tally {
    late_from: f64,
    spin_norm: f64,
    late_max_norm: f64,
    late_max_norm_t: f64,
    late_max_abs: [f64; 3],
    late_samples: usize,
    max_norm: f64,
    loop_t: Option<f64>,
    spun: Option<(f64, f64)>,
}

impl Tally {
    fn new(cfg: &BoxAttackConfig) -> Self {
        Tally {
            late_from: cfg.late_window().0,
            spin_norm: cfg.spin_norm,
            late_max_norm: 0.0,
            late_max_norm_t: 0.0,
            late_max_abs: [0.0; 3],
            late_samples: 0,
            max_norm: 0.0,
            loop_t: None,
            spun: None,
        }
    }

    /// Records the sample; `Break` when the trial spun away.
    fn sample(&mut self, t: f64, e: &[f64; 3]) -> ControlFlow<()> {
        let n = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        if !n.is_finite() || n > self.spin_norm {
            self.spun = Some((t, n));
            return ControlFlow::Break(());
        }
        self.max_norm = self.max_norm.max(n);
        if self.loop_t.is_none() && e[2].abs() > PI {
            self.loop_t = Some(t);
        }
        if t >= self.late_from {
            self.late_samples += 1;
            if n > self.late_max_norm {
                self.late_max_norm = n;
                self.late_max_norm_t = t;
            }
            for (m, x) in self.late_max_abs.iter_mut().zip(e) {
                *m = m.max(x.abs());
            }
        }
        ControlFlow::Continue(())
    }
}

/// Integrates one piece from `e` (in place), sampling at spacing `≤ step` (the end
/// included) into `on_sample`. `Ok(false)` when `on_sample` stopped it.
fn advance(
    solver: &mut Dop853<3>,
    sys: &mut ErrorSystem,
    p: &Piece,
    e: &mut [f64; 3],
    step: f64,
    on_sample: &mut dyn FnMut(f64, &[f64; 3]) -> ControlFlow<()>,
) -> Result<bool, OdeError> {
    sys.set(p);
    let mut stopped = false;
    solver.integrate_with_steps(
        sys,
        p.t0,
        p.t1,
        e,
        &[],
        |_, _| {},
        |s| {
            let (a, b) = (s.t_start(), s.t_end());
            let n = ((b - a) / step).ceil().max(1.0) as usize;
            let mut y = [0.0; 3];
            for k in 1..=n {
                let tk = if k == n {
                    b
                } else {
                    a + (b - a) * k as f64 / n as f64
                };
                s.eval_into(tk, &mut y);
                if on_sample(tk, &y).is_break() {
                    stopped = true;
                    return ControlFlow::Break(());
                }
            }
            ControlFlow::Continue(())
        },
    )?;
    Ok(!stopped)
}

/// Integrates one piece from `e` (in place) without sampling (a candidate of the search).
fn advance_plain(
    solver: &mut Dop853<3>,
    sys: &mut ErrorSystem,
    p: &Piece,
    e: &mut [f64; 3],
) -> Result<(), OdeError> {
    sys.set(p);
    solver.integrate(sys, p.t0, p.t1, e, &[], |_, _| {})?;
    Ok(())
}

/// The per-trial context of the piece choice.
struct Chooser<'a> {
    gains: &'a Gains,
    m: f64,
    corners: &'a [(f64, f64)],
    cfg: &'a BoxAttackConfig,
    trial: &'a BoxTrial,
}

/// Longest piece (s): long constant inputs are cut so that every piece is a short call.
const MAX_PIECE: f64 = 5.0;

impl Chooser<'_> {
    /// The reference on `[t, …)` for a non-greedy choice, and when it next changes.
    fn reference_at(&self, t: f64) -> ((f64, f64), f64) {
        match self.trial.reference {
            BoxReference::Fixed { v_ref, omega_ref } => ((v_ref, omega_ref), f64::INFINITY),
            BoxReference::RandomCorners { seed, dwell } => {
                let k = (t / dwell + 1e-9).floor().max(0.0);
                let c = (4.0 * splitmix_unit(seed, k as u64)) as usize % self.corners.len();
                (self.corners[c], (k + 1.0) * dwell)
            }
            // the greedy adversaries choose it; the others never get it
            BoxReference::Adversarial => (self.corners[0], f64::INFINITY),
        }
    }

    /// The corners a greedy adversary may choose from at `t`.
    fn choices(&self, t: f64) -> Vec<(f64, f64)> {
        match self.trial.reference {
            BoxReference::Adversarial => self.corners.to_vec(),
            _ => vec![self.reference_at(t).0],
        }
    }

    /// The next piece from `(t, e)`.
    fn next(
        &self,
        solver: &mut Dop853<3>,
        sys: &mut ErrorSystem,
        t: f64,
        e: &[f64; 3],
    ) -> Result<Piece, OdeError> {
        let t_end = self.cfg.t_end;
        let clip = |t1: f64| {
            let t1 = t1.min(t + MAX_PIECE);
            if t1 >= t_end - 1e-9 * t_end {
                t_end
            } else {
                t1
            }
        };
        let m = self.m;
        let piece = |t1: f64, sigma: f64, (v, w): (f64, f64)| Piece {
            t0: t,
            t1,
            sigma,
            v_ref: v,
            omega_ref: w,
        };
        Ok(match self.trial.adversary {
            BoxAdversary::Constant { sigma } => {
                let (r, next) = self.reference_at(t);
                piece(clip(next), sigma, r)
            }
            BoxAdversary::BangBang { freq, phase } => {
                let (r, next) = self.reference_at(t);
                // the next zero of sin(freq t + phase) after t
                let x = freq * t + phase;
                let k = (x / PI + 1e-9).floor();
                let switch = ((k + 1.0) * PI - phase) / freq;
                let sigma = if (k as i64).rem_euclid(2) == 0 { m } else { -m };
                piece(clip(switch.min(next)), sigma, r)
            }
            BoxAdversary::RandomSwitching { seed, dwell } => {
                let (r, next) = self.reference_at(t);
                let k = (t / dwell + 1e-9).floor().max(0.0);
                let sigma = if splitmix_unit(seed, k as u64) >= 0.5 {
                    m
                } else {
                    -m
                };
                piece(clip(((k + 1.0) * dwell).min(next)), sigma, r)
            }
            BoxAdversary::WorstCase { energy } => {
                let t1 = clip(t + self.cfg.hold);
                let mut best: Option<(f64, Piece)> = None;
                for r in self.choices(t) {
                    for sigma in [m, -m] {
                        let p = piece(t1, sigma, r);
                        sys.set(&p);
                        let de = sys.eval(e);
                        let h = 1e-6;
                        let ep = [0, 1, 2].map(|i| e[i] + h * de[i]);
                        let em = [0, 1, 2].map(|i| e[i] - h * de[i]);
                        let rate = (energy.value(self.gains, &ep) - energy.value(self.gains, &em))
                            / (2.0 * h);
                        if best.as_ref().is_none_or(|(b, _)| rate > *b) {
                            best = Some((rate, p));
                        }
                    }
                }
                best.map(|(_, p)| p).expect("at least one corner")
            }
            BoxAdversary::Receding {
                energy,
                step,
                pieces,
            } => {
                let t1 = clip(t + step);
                let mut best: Option<(f64, Piece)> = None;
                for r in self.choices(t) {
                    for pattern in 0..(1usize << pieces) {
                        let mut y = *e;
                        let mut a = t;
                        let mut ok = true;
                        for k in 0..pieces {
                            let sigma = if pattern >> k & 1 == 0 { m } else { -m };
                            let p = piece(a + step, sigma, r);
                            let p = Piece { t0: a, ..p };
                            if advance_plain(solver, sys, &p, &mut y).is_err() {
                                ok = false;
                                break;
                            }
                            a += step;
                        }
                        // a candidate that breaks the integrator is the best there is
                        let value = if ok {
                            let v = energy.value(self.gains, &y);
                            if v.is_finite() {
                                v
                            } else {
                                f64::INFINITY
                            }
                        } else {
                            f64::INFINITY
                        };
                        if best.as_ref().is_none_or(|(b, _)| value > *b) {
                            let sigma = if pattern & 1 == 0 { m } else { -m };
                            best = Some((value, piece(t1, sigma, r)));
                        }
                    }
                }
                best.map(|(_, p)| p).expect("at least one corner")
            }
        })
    }
}

/// Runs one trial (for tests and experiments with single trials; [`box_attack`] runs the list).
pub fn run_box_trial(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &BoxAttackConfig,
    trial: &BoxTrial,
) -> Result<BoxTrialResult, FalsifyError> {
    cfg.validate()?;
    let mut solver = Dop853::<3>::new(cfg.options)?;
    Ok(run_trial(
        &mut solver,
        gains,
        pbox,
        &reference_corners(pbox),
        cfg,
        trial,
    ))
}

fn run_trial(
    solver: &mut Dop853<3>,
    gains: &Gains,
    pbox: &ParamBox,
    corners: &[(f64, f64)],
    cfg: &BoxAttackConfig,
    trial: &BoxTrial,
) -> BoxTrialResult {
    let chooser = Chooser {
        gains,
        m: pbox.m_sigma(),
        corners,
        cfg,
        trial,
    };
    let mut sys = ErrorSystem::new(gains);
    let mut tally = Tally::new(cfg);
    let mut e = trial.e0;
    let mut t = 0.0;
    let mut pieces = Vec::new();
    let mut escape = None;
    let _ = tally.sample(0.0, &e);
    while t < cfg.t_end && tally.spun.is_none() {
        let p = match chooser.next(solver, &mut sys, t, &e) {
            Ok(p) => p,
            Err(err) => {
                escape = Some((t, Escape::Integrator(err)));
                break;
            }
        };
        pieces.push(p);
        match advance(
            solver,
            &mut sys,
            &p,
            &mut e,
            cfg.sample_step,
            &mut |ts, y| tally.sample(ts, y),
        ) {
            Ok(true) => t = p.t1,
            Ok(false) => break,
            Err(err) => {
                escape = Some((t, Escape::Integrator(err)));
                break;
            }
        }
    }
    if let Some((ts, n)) = tally.spun {
        escape = Some((ts, Escape::Norm(n)));
    }
    BoxTrialResult {
        trial: *trial,
        late_max_norm: tally.late_max_norm,
        late_max_norm_t: tally.late_max_norm_t,
        late_max_abs: tally.late_max_abs,
        late_samples: tally.late_samples,
        max_norm: tally.max_norm,
        loop_t: tally.loop_t,
        t_reached: escape.as_ref().map_or(cfg.t_end, |(ts, _)| *ts),
        escape,
        pieces,
    }
}

/// Runs the box attack on `pbox` with the controller `gains`: builds [`box_trials`], runs them
/// in parallel (rayon's global pool), calls `progress` after each finished trial (from any
/// thread), and summarizes. Errors only for bad input; loops and spin-aways are outcomes
/// ([`BoxAttackReport::verdict`]).
pub fn box_attack(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &BoxAttackConfig,
    progress: &(dyn Fn(&BoxTrialResult) + Sync),
) -> Result<BoxAttackReport, FalsifyError> {
    cfg.validate()?;
    let corners = reference_corners(pbox);
    let list = box_trials(gains, pbox, cfg);
    let started = Instant::now();
    let over = || {
        cfg.time_limit
            .is_some_and(|l| started.elapsed().as_secs_f64() > l)
    };
    let results: Vec<Option<BoxTrialResult>> = list
        .par_iter()
        .map_init(
            || Dop853::<3>::new(cfg.options),
            |solver, trial| {
                let solver = solver.as_mut().map_err(|e| FalsifyError::Ode(e.clone()))?;
                if over() {
                    return Ok(None);
                }
                let r = run_trial(solver, gains, pbox, &corners, cfg, trial);
                progress(&r);
                Ok(Some(r))
            },
        )
        .collect::<Result<_, FalsifyError>>()?;
    let skipped = results.iter().filter(|r| r.is_none()).count();
    let trials: Vec<BoxTrialResult> = results.into_iter().flatten().collect();
    Ok(summarize(gains, pbox, cfg, corners, trials, skipped))
}

fn summarize(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &BoxAttackConfig,
    corners: Vec<(f64, f64)>,
    trials: Vec<BoxTrialResult>,
    skipped: usize,
) -> BoxAttackReport {
    let best = |f: &dyn Fn(&BoxTrialResult) -> f64| -> Option<Found> {
        trials
            .iter()
            .filter(|r| r.late_samples > 0)
            .fold(None, |acc: Option<Found>, r| match acc {
                Some(a) if a.value >= f(r) => Some(a),
                _ => Some(Found {
                    value: f(r),
                    trial: r.trial.index,
                }),
            })
    };
    let worst_norm = best(&|r| r.late_max_norm);
    let worst_components = match (
        best(&|r| r.late_max_abs[0]),
        best(&|r| r.late_max_abs[1]),
        best(&|r| r.late_max_abs[2]),
    ) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let by_kind = by_kind(
        trials
            .iter()
            .map(|r| (r.trial.adversary.kind(), r.late_max_norm, r.late_max_abs)),
    );
    let earliest = |f: &dyn Fn(&BoxTrialResult) -> Option<f64>| {
        trials
            .iter()
            .filter_map(|r| f(r).map(|t| (t, r.trial.index)))
            .fold(None, |acc: Option<(f64, usize)>, x| match acc {
                Some(a) if a.0 <= x.0 => Some(a),
                _ => Some(x),
            })
    };
    let verdict = if let Some((t, trial)) = earliest(&|r| r.escape.as_ref().map(|(t, _)| *t)) {
        BoxVerdict::SpinsAway { t, trial }
    } else if let Some((t, trial)) = earliest(&|r| r.loop_t) {
        BoxVerdict::Loops { t, trial }
    } else {
        BoxVerdict::Bounded
    };
    BoxAttackReport {
        config: *cfg,
        pbox: *pbox,
        corners,
        resonance: resonance(gains, pbox.m_v(), 0.0),
        trials,
        skipped,
        worst_norm,
        worst_components,
        by_kind,
        verdict,
    }
}

/// One sample of a replayed trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectorySample {
    /// Time (s).
    pub t: f64,
    /// Error (5), `e3` not wrapped.
    pub e: [f64; 3],
    /// Slip.
    pub sigma: f64,
    /// Reference forward speed.
    pub v_ref: f64,
    /// Reference angular speed.
    pub omega_ref: f64,
}

/// The trajectory of a trial, replayed from its pieces with the run's integrator options
/// (the same calls, so the same numbers), sampled at spacing `≤ step` (`> 0`) after `e0` at
/// `t = 0`; it ends where the trial ended.
pub fn box_trajectory(
    gains: &Gains,
    cfg: &BoxAttackConfig,
    result: &BoxTrialResult,
    step: f64,
) -> Result<Vec<TrajectorySample>, FalsifyError> {
    cfg.validate()?;
    rule("step", step, step > 0.0, "step > 0")?;
    let mut solver = Dop853::<3>::new(cfg.options)?;
    let mut sys = ErrorSystem::new(gains);
    let mut e = result.trial.e0;
    let first = result.pieces.first();
    let mut out = vec![TrajectorySample {
        t: 0.0,
        e,
        sigma: first.map_or(0.0, |p| p.sigma),
        v_ref: first.map_or(0.0, |p| p.v_ref),
        omega_ref: first.map_or(0.0, |p| p.omega_ref),
    }];
    let spin = cfg.spin_norm;
    for p in &result.pieces {
        let mut keep_going = true;
        let r = advance(&mut solver, &mut sys, p, &mut e, step, &mut |t, y| {
            out.push(TrajectorySample {
                t,
                e: *y,
                sigma: p.sigma,
                v_ref: p.v_ref,
                omega_ref: p.omega_ref,
            });
            let n = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]).sqrt();
            if !n.is_finite() || n > spin {
                keep_going = false;
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        if r.is_err() || !keep_going {
            break;
        }
    }
    Ok(out)
}
