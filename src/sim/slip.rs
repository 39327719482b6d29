//! Lateral slip profiles `σ(t)` (paper eq. (1): `v_y = σ v_x`).
//!
//! Open-loop profiles are functions of time (constant, sinc, sinusoid, bang-bang, seeded
//! random pieces); [`SlipProfile::Feedback`] picks σ from the state at the instants of a
//! zero-order hold, and [`SlipProfile::Custom`] is any closure of time and state. The
//! simulator integrates segment by segment between the [breakpoints](SlipProfile::next_breakpoint)
//! (docs/math.md §7); on each segment a piecewise-constant profile has one value
//! ([`SlipProfile::piece_value`]), fixed when the segment starts.

use std::f64::consts::PI;
use std::fmt;
use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use super::{check_finite, check_rule, SimError};

/// What a state-dependent slip (a closure or a feedback law) may read: the time-`t` postures,
/// the error (5), the reference inputs and the commanded forward speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipState {
    /// Reference posture `(x_ref, y_ref, θ_ref)`.
    pub q_ref: [f64; 3],
    /// Robot posture `(x, y, θ)`.
    pub q_pos: [f64; 3],
    /// Error (5) in the robot frame, `e3` not wrapped.
    pub e: [f64; 3],
    /// Reference forward speed.
    pub v_ref: f64,
    /// Reference angular speed.
    pub omega_ref: f64,
    /// Commanded forward speed `v_x = v_ref + k1 e1` of the law (7).
    pub v_x: f64,
}

/// Which function "sinc" means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SincConvention {
    /// `sin(πx)/(πx)` (MATLAB's `sinc`, NumPy's `np.sinc`): zeros at the nonzero integers.
    Normalized,
    /// `sin(x)/x`: zeros at the nonzero multiples of π.
    Unnormalized,
}

impl SincConvention {
    /// `sinc(x)` in this convention; `sinc(0) = 1` exactly.
    pub fn sinc(self, x: f64) -> f64 {
        let y = match self {
            SincConvention::Normalized => PI * x,
            SincConvention::Unnormalized => x,
        };
        if y == 0.0 {
            1.0
        } else {
            y.sin() / y
        }
    }

    /// The scale `k` of the argument: `sinc(x) = sin(kx)/(kx)`.
    fn scale(self) -> f64 {
        match self {
            SincConvention::Normalized => PI,
            SincConvention::Unnormalized => 1.0,
        }
    }

    /// `normalized` or `unnormalized`.
    pub fn name(self) -> &'static str {
        match self {
            SincConvention::Normalized => "normalized",
            SincConvention::Unnormalized => "unnormalized",
        }
    }

    /// The formula, e.g. `sin(pi x)/(pi x)`.
    pub fn formula(self) -> &'static str {
        match self {
            SincConvention::Normalized => "sin(pi x)/(pi x)",
            SincConvention::Unnormalized => "sin(x)/x",
        }
    }
}

/// The signature of a user-defined slip: `σ = f(t, state)`.
pub type SlipFn = dyn Fn(f64, &SlipState) -> f64 + Send + Sync;

/// A user-defined slip `σ(t, state)` — e.g. bang-bang on the sign of a Lyapunov derivative for
/// falsification. The closure must be deterministic and return finite values; it may jump only
/// at the listed breakpoints if integration accuracy matters (state-dependent switching is
/// integrated as is, at whatever step sizes the integrator picks).
#[derive(Clone)]
pub struct CustomSlip {
    name: String,
    f: Arc<SlipFn>,
    breakpoints: Vec<f64>,
    bound: Option<f64>,
}

impl CustomSlip {
    /// A named closure with the times where it jumps (any order; unsorted input is sorted) and,
    /// if known, a bound on `|σ|` (used for the scenario's parameter box).
    pub fn new(
        name: impl Into<String>,
        f: Arc<SlipFn>,
        mut breakpoints: Vec<f64>,
        bound: Option<f64>,
    ) -> Self {
        breakpoints.retain(|b| b.is_finite());
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        CustomSlip {
            name: name.into(),
            f,
            breakpoints,
            bound,
        }
    }
}

impl fmt::Debug for CustomSlip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CustomSlip")
            .field("name", &self.name)
            .field("breakpoints", &self.breakpoints)
            .field("bound", &self.bound)
            .finish_non_exhaustive()
    }
}

/// The quadratic `W = eᵀQe` whose growth a [`FeedbackLaw::WorstCase`] slip maximizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quadratic {
    /// `W = eᵀQe` for this symmetric `Q` (e.g. a certificate's `P`).
    Matrix(Matrix3<f64>),
    /// `W = ‖e‖²`.
    Norm,
    /// The energy `½(k2 v e2 + k3 e3)² + ½ k2 v² e3²` of the lateral/heading oscillator of the
    /// straight-line linearization (`ė3` and `e3` of `ë3 + k3 ė3 + k2 v² e3 = −k2 v w`, with
    /// `v = v_ref`): maximizing its growth means `σ = M_σ sign(ė3)`, which drives the resonance.
    OscillatorEnergy {
        /// Gain `k2` of the law (7).
        k2: f64,
        /// Gain `k3`.
        k3: f64,
    },
}

impl Quadratic {
    /// `(Qe)₂`, the factor through which σ enters `d/dt (eᵀQe)` (see [`worst_sigma`]).
    pub fn qe2(&self, e: &[f64; 3], v_ref: f64) -> f64 {
        match *self {
            Quadratic::Matrix(q) => (q * Vector3::new(e[0], e[1], e[2]))[1],
            Quadratic::Norm => e[1],
            Quadratic::OscillatorEnergy { k2, k3 } => {
                let kv = k2 * v_ref;
                0.5 * kv * (kv * e[1] + k3 * e[2])
            }
        }
    }
}

/// The σ in `{−M_σ, +M_σ}` maximizing `d/dt (eᵀQe)` at `e`, given `(Qe)₂`: σ enters the error
/// dynamics (8)–(10) only through `−k1 σ e1 − v_ref σ = −σ v_x` in `ė2`, so the derivative is
/// affine in σ with slope `−2 (Qe)₂ v_x`, `v_x = v_ref + k1 e1`. Ties give `+M_σ`.
pub fn worst_sigma(qe2: f64, v_x: f64, m_sigma: f64) -> f64 {
    if -qe2 * v_x >= 0.0 {
        m_sigma
    } else {
        -m_sigma
    }
}

/// How a [`SlipProfile::Feedback`] slip chooses σ from the state at a hold instant.
#[derive(Clone)]
pub enum FeedbackLaw {
    /// The bound `±bound` that maximizes the growth of the quadratic ([`worst_sigma`]).
    WorstCase {
        /// Which quadratic.
        quadratic: Quadratic,
        /// The bound `M_σ ≥ 0` on `|σ|`.
        bound: f64,
    },
    /// A named closure of the state (its values must be finite and, if `bound` is given,
    /// within `±bound`).
    Custom {
        /// Name for reports.
        name: String,
        /// The law.
        law: Arc<dyn Fn(&SlipState) -> f64 + Send + Sync>,
        /// A bound on `|σ|`, if known.
        bound: Option<f64>,
    },
}

impl fmt::Debug for FeedbackLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FeedbackLaw::WorstCase { quadratic, bound } => f
                .debug_struct("WorstCase")
                .field("quadratic", quadratic)
                .field("bound", bound)
                .finish(),
            FeedbackLaw::Custom { name, bound, .. } => f
                .debug_struct("Custom")
                .field("name", name)
                .field("bound", bound)
                .finish_non_exhaustive(),
        }
    }
}

impl FeedbackLaw {
    /// σ for the state `s`.
    pub fn sigma(&self, s: &SlipState) -> f64 {
        match self {
            FeedbackLaw::WorstCase { quadratic, bound } => {
                worst_sigma(quadratic.qe2(&s.e, s.v_ref), s.v_x, *bound)
            }
            FeedbackLaw::Custom { law, .. } => law(s),
        }
    }
}

/// A slip profile.
#[derive(Debug, Clone)]
pub enum SlipProfile {
    /// `σ(t) = s`.
    Constant(f64),
    /// `σ(t) = amplitude · e^{−decay·t} · sinc(t − center)`; the paper's simulation I is
    /// amplitude −2.8, decay 0.03, center 35 ([`SlipProfile::paper_sinc`]).
    Sinc {
        /// Amplitude (finite).
        amplitude: f64,
        /// Exponential decay rate (1/s), `≥ 0`.
        decay: f64,
        /// Time of the peak (s).
        center: f64,
        /// Which sinc.
        convention: SincConvention,
    },
    /// `σ(t) = amplitude · sin(2π·frequency·t + phase)`.
    Sinusoid {
        /// Amplitude.
        amplitude: f64,
        /// Frequency in Hz, `≥ 0`.
        frequency: f64,
        /// Phase in rad.
        phase: f64,
    },
    /// Piecewise constant: on `[k·dwell, (k+1)·dwell)` the value `amplitude·(2u_k − 1)`, with
    /// `u_k ∈ [0, 1)` the top 53 bits of the `k`-th output of splitmix64 seeded with `seed`.
    /// Deterministic and independent of how it is evaluated.
    RandomPiecewise {
        /// Seed of the generator.
        seed: u64,
        /// Bound on `|σ|`.
        amplitude: f64,
        /// Length of each constant piece (s), `> 0`.
        dwell: f64,
    },
    /// As [`SlipProfile::RandomPiecewise`] with only the extreme values: on piece `k`,
    /// `+amplitude` when `u_k ≥ ½`, else `−amplitude`.
    RandomSign {
        /// Seed of the generator.
        seed: u64,
        /// `|σ|`.
        amplitude: f64,
        /// Length of each constant piece (s), `> 0`.
        dwell: f64,
    },
    /// Periodic bang-bang `σ(t) = amplitude · sign(sin(omega·t + phase))` (`+amplitude` where
    /// the sine is 0); it jumps at the zeros of the sine.
    BangBang {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency (rad/s), `> 0`.
        omega: f64,
        /// Phase (rad).
        phase: f64,
    },
    /// Zero-order-hold state feedback: at each hold instant `k·hold` the law reads the state
    /// and σ keeps that value until the next instant (so the right-hand side stays smooth
    /// inside every integration segment).
    Feedback {
        /// Hold period (s), `> 0`.
        hold: f64,
        /// The law.
        law: FeedbackLaw,
    },
    /// A user closure.
    Custom(CustomSlip),
}

/// `u ∈ [0, 1)` from the top 53 bits of `splitmix64(seed, k)`.
pub fn splitmix_unit(seed: u64, k: u64) -> f64 {
    (splitmix64(seed, k) >> 11) as f64 / (1u64 << 53) as f64
}

/// The first multiple `k·period` (`k ≥ 1`) after `t`: the next boundary of the pieces
/// `[k·period, (k+1)·period)`. A `t` a hair below a boundary (within `1e−9` of a period, e.g.
/// a boundary computed as `k·period` and divided back) counts as on it, so no segment of
/// near-zero length is formed.
pub fn next_multiple(t: f64, period: f64) -> f64 {
    ((t / period + 1e-9).floor().max(0.0) + 1.0) * period
}

/// The `k`-th output (k = 0, 1, …) of the splitmix64 generator started from state `seed`.
pub fn splitmix64(seed: u64, k: u64) -> u64 {
    let mut z = seed.wrapping_add(k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn random_piece(t: f64, dwell: f64) -> u64 {
    let k = (t / dwell).floor();
    if k <= 0.0 {
        0
    } else {
        k as u64
    }
}

impl SlipProfile {
    /// The paper's simulation I slip, `σ(t) = −2.8 e^{−0.03 t} sinc(t − 35)`.
    pub fn paper_sinc(convention: SincConvention) -> Self {
        SlipProfile::Sinc {
            amplitude: -2.8,
            decay: 0.03,
            center: 35.0,
            convention,
        }
    }

    /// `σ` at time `t` and state `s` (only [`SlipProfile::Custom`] and
    /// [`SlipProfile::Feedback`] read the state; the latter applies its law to `s` as a hold
    /// instant would).
    pub fn eval(&self, t: f64, s: &SlipState) -> f64 {
        self.eval_on_piece(t, t, s)
    }

    /// The value of a profile that is constant between its breakpoints on the piece holding
    /// `hint`, `None` for profiles that vary in time ([`SlipProfile::Sinc`],
    /// [`SlipProfile::Sinusoid`], [`SlipProfile::Custom`]). [`SlipProfile::Feedback`] applies
    /// its law to `s`, the state at the start of the piece.
    pub fn piece_value(&self, hint: f64, s: &SlipState) -> Option<f64> {
        match self {
            SlipProfile::Constant(c) => Some(*c),
            SlipProfile::RandomPiecewise {
                seed,
                amplitude,
                dwell,
            } => Some(amplitude * (2.0 * splitmix_unit(*seed, random_piece(hint, *dwell)) - 1.0)),
            SlipProfile::RandomSign {
                seed,
                amplitude,
                dwell,
            } => Some(if splitmix_unit(*seed, random_piece(hint, *dwell)) >= 0.5 {
                *amplitude
            } else {
                -amplitude
            }),
            SlipProfile::BangBang {
                amplitude,
                omega,
                phase,
            } => Some(if (omega * hint + phase).sin() >= 0.0 {
                *amplitude
            } else {
                -amplitude
            }),
            SlipProfile::Feedback { law, .. } => Some(law.sigma(s)),
            SlipProfile::Sinc { .. } | SlipProfile::Sinusoid { .. } | SlipProfile::Custom(_) => {
                None
            }
        }
    }

    /// `σ` at `t` using the constant piece that contains `hint` (piecewise profiles only; the
    /// simulator passes the midpoint of the current integration segment).
    pub fn eval_on_piece(&self, t: f64, hint: f64, s: &SlipState) -> f64 {
        if let Some(v) = self.piece_value(hint, s) {
            return v;
        }
        match self {
            SlipProfile::Sinc {
                amplitude,
                decay,
                center,
                convention,
            } => amplitude * (-decay * t).exp() * convention.sinc(t - center),
            SlipProfile::Sinusoid {
                amplitude,
                frequency,
                phase,
            } => amplitude * (2.0 * PI * frequency * t + phase).sin(),
            SlipProfile::Custom(c) => (c.f)(t, s),
            // Piecewise constant: answered by `piece_value` above.
            _ => unreachable!("piecewise-constant profiles have a piece value"),
        }
    }

    /// The first time after `t` where `σ` may jump (`+∞` if none): for the random profiles
    /// and the hold instants of [`SlipProfile::Feedback`] the next multiple of the period
    /// ([`next_multiple`]), for [`SlipProfile::BangBang`] the next zero of the sine, for
    /// [`SlipProfile::Custom`] its next listed breakpoint. Always `> t`.
    pub fn next_breakpoint(&self, t: f64) -> f64 {
        match self {
            SlipProfile::RandomPiecewise { dwell, .. } | SlipProfile::RandomSign { dwell, .. } => {
                next_multiple(t, *dwell)
            }
            SlipProfile::Feedback { hold, .. } => next_multiple(t, *hold),
            SlipProfile::BangBang { omega, phase, .. } => {
                let x = omega * t + phase;
                let mut n = (x / PI).floor() + 1.0;
                let mut next = (n * PI - phase) / omega;
                if next <= t + 1e-12 * (1.0 + t) {
                    n += 1.0;
                    next = (n * PI - phase) / omega;
                }
                next
            }
            SlipProfile::Custom(c) => {
                let i = c.breakpoints.partition_point(|&b| b <= t);
                c.breakpoints.get(i).copied().unwrap_or(f64::INFINITY)
            }
            SlipProfile::Constant(_) | SlipProfile::Sinc { .. } | SlipProfile::Sinusoid { .. } => {
                f64::INFINITY
            }
        }
    }

    /// The times in `(t0, t1)` where `σ` may jump, sorted increasing (the chain of
    /// [`SlipProfile::next_breakpoint`] from `t0`).
    pub fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        let mut out = Vec::new();
        let mut t = self.next_breakpoint(t0);
        while t < t1 {
            out.push(t);
            t = self.next_breakpoint(t);
        }
        out
    }

    /// An upper bound on `|σ(t)|` over `[t0, t1]`, `None` if unknown (a custom closure without a
    /// stated bound). Exact for constant, sinusoid (if a full period fits) and random profiles;
    /// for the sinc, the maximum of the envelope `|A| e^{−decay t} min(1, 1/(k|t − center|))`,
    /// which dominates `|σ|` because `|sin y| ≤ 1` and `|sin y / y| ≤ 1`.
    pub fn abs_bound(&self, t0: f64, t1: f64) -> Option<f64> {
        match self {
            SlipProfile::Constant(c) => Some(c.abs()),
            SlipProfile::Sinusoid { amplitude, .. } => Some(amplitude.abs()),
            SlipProfile::RandomPiecewise { amplitude, .. }
            | SlipProfile::RandomSign { amplitude, .. }
            | SlipProfile::BangBang { amplitude, .. } => Some(amplitude.abs()),
            SlipProfile::Feedback { law, .. } => match law {
                FeedbackLaw::WorstCase { bound, .. } => Some(bound.abs()),
                FeedbackLaw::Custom { bound, .. } => *bound,
            },
            SlipProfile::Sinc {
                amplitude,
                decay,
                center,
                convention,
            } => {
                // The envelope is quasi-convex left of center − 1/k, falling from center − 1/k
                // on, so its maximum over [t0, t1] sits at one of these candidates.
                let k = convention.scale();
                let env = |t: f64| {
                    amplitude.abs()
                        * (-decay * t).exp()
                        * (1.0f64).min(1.0 / (k * (t - center).abs()))
                };
                let cands = [t0, t1, center - 1.0 / k, center + 1.0 / k];
                Some(
                    cands
                        .iter()
                        .filter(|&&c| c >= t0 && c <= t1)
                        .map(|&c| env(c))
                        .fold(0.0, f64::max),
                )
            }
            SlipProfile::Custom(c) => c.bound,
        }
    }

    /// Checks the parameters: all finite, `decay ≥ 0`, `frequency ≥ 0`, `dwell > 0`,
    /// bang-bang `omega > 0`, `hold > 0`, a worst-case bound `≥ 0`.
    pub fn validate(&self) -> Result<(), SimError> {
        match self {
            SlipProfile::Constant(c) => {
                check_finite("sigma", *c)?;
            }
            SlipProfile::Sinc {
                amplitude,
                decay,
                center,
                ..
            } => {
                check_finite("sinc amplitude", *amplitude)?;
                check_rule("sinc decay", *decay, *decay >= 0.0, "decay >= 0")?;
                check_finite("sinc center", *center)?;
            }
            SlipProfile::Sinusoid {
                amplitude,
                frequency,
                phase,
            } => {
                check_finite("sinusoid amplitude", *amplitude)?;
                check_rule(
                    "sinusoid frequency",
                    *frequency,
                    *frequency >= 0.0,
                    "frequency >= 0",
                )?;
                check_finite("sinusoid phase", *phase)?;
            }
            SlipProfile::RandomPiecewise {
                amplitude, dwell, ..
            } => {
                check_finite("random amplitude", *amplitude)?;
                check_rule("random dwell", *dwell, *dwell > 0.0, "dwell > 0")?;
            }
            SlipProfile::RandomSign {
                amplitude, dwell, ..
            } => {
                check_finite("random amplitude", *amplitude)?;
                check_rule("random dwell", *dwell, *dwell > 0.0, "dwell > 0")?;
            }
            SlipProfile::BangBang {
                amplitude,
                omega,
                phase,
            } => {
                check_finite("bang-bang amplitude", *amplitude)?;
                check_rule("bang-bang omega", *omega, *omega > 0.0, "omega > 0")?;
                check_finite("bang-bang phase", *phase)?;
            }
            SlipProfile::Feedback { hold, law } => {
                check_rule("hold", *hold, *hold > 0.0, "hold > 0")?;
                if let FeedbackLaw::WorstCase { quadratic, bound } = law {
                    check_rule("feedback bound", *bound, *bound >= 0.0, "bound >= 0")?;
                    if let Quadratic::Matrix(q) = quadratic {
                        for &x in q.iter() {
                            check_finite("feedback quadratic entry", x)?;
                        }
                    }
                }
            }
            SlipProfile::Custom(_) => {}
        }
        Ok(())
    }

    /// A description for reports that names the sinc convention, e.g.
    /// `-2.8 exp(-0.03 t) sinc(t - 35), sinc normalized: sin(pi x)/(pi x)`.
    pub fn describe(&self) -> String {
        match self {
            SlipProfile::Constant(c) => format!("const sigma={c}"),
            SlipProfile::Sinc {
                amplitude,
                decay,
                center,
                convention,
            } => format!(
                "{amplitude} exp(-{decay} t) sinc(t - {center}), sinc {}: {}",
                convention.name(),
                convention.formula()
            ),
            SlipProfile::Sinusoid {
                amplitude,
                frequency,
                phase,
            } => format!("{amplitude} sin(2 pi {frequency} t + {phase})"),
            SlipProfile::RandomPiecewise {
                seed,
                amplitude,
                dwell,
            } => format!(
                "random piecewise constant |sigma| <= {amplitude}, dwell {dwell} s, seed {seed}"
            ),
            SlipProfile::RandomSign {
                seed,
                amplitude,
                dwell,
            } => format!(
                "random piecewise constant sigma = +-{amplitude}, dwell {dwell} s, seed {seed}"
            ),
            SlipProfile::BangBang {
                amplitude,
                omega,
                phase,
            } => format!("{amplitude} sign(sin({omega} t + {phase}))"),
            SlipProfile::Feedback { hold, law } => match law {
                FeedbackLaw::WorstCase { quadratic, bound } => format!(
                    "worst case +-{bound} for {}, zero-order hold {hold} s",
                    match quadratic {
                        Quadratic::Matrix(_) => "a quadratic e'Qe",
                        Quadratic::Norm => "|e|^2",
                        Quadratic::OscillatorEnergy { .. } => "the oscillator energy",
                    }
                ),
                FeedbackLaw::Custom { name, .. } => {
                    format!("feedback {name}, zero-order hold {hold} s")
                }
            },
            SlipProfile::Custom(c) => format!("custom: {}", c.name),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st() -> SlipState {
        SlipState::default()
    }

    #[test]
    fn sinc_conventions_at_known_points() {
        let n = SincConvention::Normalized;
        let u = SincConvention::Unnormalized;
        assert_eq!(n.sinc(0.0), 1.0);
        assert_eq!(u.sinc(0.0), 1.0);
        assert!((n.sinc(0.5) - 2.0 / PI).abs() < 1e-15);
        assert!(n.sinc(1.0).abs() < 1e-16 && n.sinc(-3.0).abs() < 1e-16);
        assert!(u.sinc(PI).abs() < 1e-16);
        assert!((u.sinc(PI / 2.0) - 2.0 / PI).abs() < 1e-15);
        assert!((u.sinc(1.0) - 1f64.sin()).abs() < 1e-16);
        // The paper's peak: σ(35) = −2.8 e^{−1.05}, the same for both conventions.
        for c in [n, u] {
            let s = SlipProfile::paper_sinc(c).eval(35.0, &st());
            assert!((s + 2.8 * (-1.05f64).exp()).abs() < 1e-15);
        }
        // One second later they differ: normalized has a zero there, unnormalized does not.
        assert!(SlipProfile::paper_sinc(n).eval(36.0, &st()).abs() < 1e-16);
        let s36 = SlipProfile::paper_sinc(u).eval(36.0, &st());
        assert!((s36 + 2.8 * (-1.08f64).exp() * 1f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn sinc_bound_dominates_dense_samples_and_is_tight() {
        for c in [SincConvention::Normalized, SincConvention::Unnormalized] {
            let p = SlipProfile::paper_sinc(c);
            let b = p.abs_bound(0.0, 800.0).unwrap();
            let mut m = 0.0f64;
            for i in 0..=800_000 {
                m = m.max(p.eval(i as f64 * 1e-3, &st()).abs());
            }
            assert!(m <= b, "{c:?}: sampled {m} > bound {b}");
            assert!(b < 1.1 * m, "{c:?}: bound {b} far above {m}");
        }
    }

    #[test]
    fn random_is_seeded_reproducible_and_piecewise() {
        let p = SlipProfile::RandomPiecewise {
            seed: 42,
            amplitude: 0.3,
            dwell: 2.0,
        };
        let q = p.clone();
        let a: Vec<f64> = (0..50).map(|i| p.eval(i as f64 * 0.7, &st())).collect();
        let b: Vec<f64> = (0..50).map(|i| q.eval(i as f64 * 0.7, &st())).collect();
        assert_eq!(a, b);
        assert!(a.iter().all(|x| x.abs() <= 0.3));
        assert_eq!(p.eval(2.1, &st()), p.eval(3.9, &st()));
        assert_ne!(p.eval(1.9, &st()), p.eval(2.1, &st()));
        // On the piece [0, 2) evaluated at its right end: that piece's value.
        assert_eq!(p.eval_on_piece(2.0, 1.0, &st()), p.eval(1.0, &st()));
        let other = SlipProfile::RandomPiecewise {
            seed: 43,
            amplitude: 0.3,
            dwell: 2.0,
        };
        assert_ne!(p.eval(0.5, &st()), other.eval(0.5, &st()));
        assert_eq!(p.breakpoints(0.0, 7.0), vec![2.0, 4.0, 6.0]);
        assert_eq!(p.breakpoints(4.0, 8.0), vec![6.0]);
        // Mean of many pieces is near 0 (the generator is not degenerate).
        let mean: f64 = (0..10_000)
            .map(|k| p.eval(2.0 * k as f64 + 1.0, &st()))
            .sum::<f64>()
            / 10_000.0;
        assert!(mean.abs() < 0.01, "mean {mean}");
    }

    #[test]
    fn bang_bang_switches_at_the_zeros_of_its_sine() {
        let p = SlipProfile::BangBang {
            amplitude: 0.2,
            omega: 2.0,
            phase: 0.5,
        };
        p.validate().unwrap();
        let b = p.breakpoints(0.0, 10.0);
        // Zeros of sin(2t + 0.5): t = (nπ − 0.5)/2.
        assert_eq!(b.len(), 6);
        for (i, &t) in b.iter().enumerate() {
            assert!(((i + 1) as f64 * PI - 0.5 - 2.0 * t).abs() < 1e-14);
        }
        // Between zeros the value is the sign of the sine.
        for w in b.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let s = p.piece_value(mid, &st()).unwrap();
            assert_eq!(s, 0.2 * (2.0 * mid + 0.5).sin().signum());
        }
        // A time a hair before a zero does not form an empty segment.
        assert!(p.next_breakpoint(b[0] - 1e-15) > b[0]);
        assert_eq!(p.abs_bound(0.0, 1.0), Some(0.2));
    }

    #[test]
    fn random_sign_takes_only_the_extremes() {
        let p = SlipProfile::RandomSign {
            seed: 5,
            amplitude: 0.3,
            dwell: 1.5,
        };
        let u = SlipProfile::RandomPiecewise {
            seed: 5,
            amplitude: 0.3,
            dwell: 1.5,
        };
        let mut plus = 0;
        for k in 0..1000 {
            let t = 1.5 * k as f64 + 0.7;
            let s = p.eval(t, &st());
            assert!(s == 0.3 || s == -0.3);
            // The same draw as the uniform profile: +M exactly where it is ≥ 0.
            assert_eq!(s > 0.0, u.eval(t, &st()) >= 0.0);
            plus += (s > 0.0) as usize;
        }
        assert!((400..600).contains(&plus), "{plus}");
        assert_eq!(p.breakpoints(0.0, 5.0), vec![1.5, 3.0, 4.5]);
    }

    #[test]
    fn worst_case_feedback_maximizes_the_growth_of_its_quadratic() {
        let q = Matrix3::new(2.0, 0.3, 0.0, 0.3, 1.0, 0.2, 0.0, 0.2, 0.5);
        let law = FeedbackLaw::WorstCase {
            quadratic: Quadratic::Matrix(q),
            bound: 0.1,
        };
        let p = SlipProfile::Feedback { hold: 0.02, law };
        assert_eq!(p.next_breakpoint(0.0), 0.02);
        assert_eq!(p.next_breakpoint(0.04), 0.06);
        let mut s = st();
        s.e = [0.1, 0.2, -0.3];
        s.v_ref = 0.6;
        s.v_x = 0.7;
        // (Qe)₂ = 0.03 + 0.2 − 0.06 = 0.17 > 0 and v_x > 0: the slope −2 (Qe)₂ v_x < 0.
        assert_eq!(p.eval(0.0, &s), -0.1);
        s.v_x = -0.7;
        assert_eq!(p.eval(0.0, &s), 0.1);
        assert_eq!(p.abs_bound(0.0, 1.0), Some(0.1));
        assert_eq!(worst_sigma(0.0, 1.0, 0.1), 0.1, "ties give +M");
        let energy = Quadratic::OscillatorEnergy { k2: 22.0, k3: 0.8 };
        let kv = 22.0 * 0.6;
        assert_eq!(
            energy.qe2(&[0.0, 0.2, -0.3], 0.6),
            0.5 * kv * (kv * 0.2 + 0.8 * -0.3)
        );
        assert_eq!(
            SlipProfile::Feedback {
                hold: 0.0,
                law: FeedbackLaw::WorstCase {
                    quadratic: Quadratic::Norm,
                    bound: 0.1
                }
            }
            .validate()
            .unwrap_err()
            .to_string(),
            "hold = 0 violates the rule hold > 0"
        );
    }

    #[test]
    fn splitmix64_matches_the_reference_stream() {
        // Reference outputs of splitmix64 from state 0 (Vigna's splitmix64.c).
        assert_eq!(splitmix64(0, 0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0, 1), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn custom_reads_state_and_validation_rules() {
        let c = CustomSlip::new(
            "bang-bang on e2",
            Arc::new(|_t, s: &SlipState| if s.e[1] > 0.0 { 0.2 } else { -0.2 }),
            vec![3.0, 1.0, 3.0],
            Some(0.2),
        );
        let p = SlipProfile::Custom(c);
        let mut s = st();
        s.e[1] = 1.0;
        assert_eq!(p.eval(0.0, &s), 0.2);
        s.e[1] = -1.0;
        assert_eq!(p.eval(0.0, &s), -0.2);
        assert_eq!(p.breakpoints(0.0, 10.0), vec![1.0, 3.0]);
        assert_eq!(p.abs_bound(0.0, 1.0), Some(0.2));
        assert_eq!(
            SlipProfile::RandomPiecewise {
                seed: 1,
                amplitude: 0.1,
                dwell: 0.0
            }
            .validate()
            .unwrap_err()
            .to_string(),
            "random dwell = 0 violates the rule dwell > 0"
        );
        assert_eq!(
            SlipProfile::Constant(f64::INFINITY)
                .validate()
                .unwrap_err()
                .to_string(),
            "sigma = inf is not a finite number"
        );
        assert!(SlipProfile::paper_sinc(SincConvention::Normalized)
            .describe()
            .contains("normalized: sin(pi x)/(pi x)"));
    }
}
