//! Lateral slip profiles `σ(t)` (paper eq. (1): `v_y = σ v_x`).

use std::f64::consts::PI;
use std::fmt;
use std::sync::Arc;

use super::robot::SlipState;
use super::{check_finite, check_rule, SimError};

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
    /// A user closure.
    Custom(CustomSlip),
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

    /// `σ` at time `t` and state `s` (only [`SlipProfile::Custom`] reads the state).
    pub fn eval(&self, t: f64, s: &SlipState) -> f64 {
        self.eval_on_piece(t, t, s)
    }

    /// `σ` at `t` using the constant piece that contains `hint` (piecewise profiles only; the
    /// simulator passes the midpoint of the current integration segment).
    pub fn eval_on_piece(&self, t: f64, hint: f64, s: &SlipState) -> f64 {
        match self {
            SlipProfile::Constant(c) => *c,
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
            SlipProfile::RandomPiecewise {
                seed,
                amplitude,
                dwell,
            } => {
                let u = (splitmix64(*seed, random_piece(hint, *dwell)) >> 11) as f64
                    / (1u64 << 53) as f64;
                amplitude * (2.0 * u - 1.0)
            }
            SlipProfile::Custom(c) => (c.f)(t, s),
        }
    }

    /// The times in `(t0, t1)` where `σ` jumps, sorted increasing.
    pub fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        match self {
            SlipProfile::RandomPiecewise { dwell, .. } => {
                let mut out = Vec::new();
                let mut k = (t0 / dwell).floor().max(0.0) + 1.0;
                while k * dwell < t1 {
                    if k * dwell > t0 {
                        out.push(k * dwell);
                    }
                    k += 1.0;
                }
                out
            }
            SlipProfile::Custom(c) => c
                .breakpoints
                .iter()
                .filter(|&&b| b > t0 && b < t1)
                .copied()
                .collect(),
            _ => Vec::new(),
        }
    }

    /// An upper bound on `|σ(t)|` over `[t0, t1]`, `None` if unknown (a custom closure without a
    /// stated bound). Exact for constant, sinusoid (if a full period fits) and random profiles;
    /// for the sinc, the maximum of the envelope `|A| e^{−decay t} min(1, 1/(k|t − center|))`,
    /// which dominates `|σ|` because `|sin y| ≤ 1` and `|sin y / y| ≤ 1`.
    pub fn abs_bound(&self, t0: f64, t1: f64) -> Option<f64> {
        match self {
            SlipProfile::Constant(c) => Some(c.abs()),
            SlipProfile::Sinusoid { amplitude, .. } => Some(amplitude.abs()),
            SlipProfile::RandomPiecewise { amplitude, .. } => Some(amplitude.abs()),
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

    /// Checks the parameters: all finite, `decay ≥ 0`, `frequency ≥ 0`, `dwell > 0`.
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
