//! The robot, the controller and the parameter box (docs/math.md §1).
//!
//! Error in the robot frame `e = (e1, e2, e3)` (paper eq. (5)), scheduling
//! parameters `θ = (v_ref, ω_ref, σ)` in the box
//! `Θ = [μ, M_v] × [−M_ω, M_ω] × [−M_σ, M_σ]`, Fierro–Lewis law (7) and the
//! closed loop `ė = f(θ, e) + g(θ)` of (8)–(10).

use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

/// A number as messages show it: Rust's shortest round-trip digits, in exponent form when the
/// plain form would be long (`|x| < 1e-5` or `|x| ≥ 1e16`), so `1e300` reads `1e300`, not a
/// 301-digit integer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// A value that violates a documented rule: the one shape of "bad input" in every layer
/// (model, embedding, certificate searches). `rule` is the rule it breaks, e.g. `k1 > 0`, or
/// [`InvalidValue::FINITE`] for a NaN or infinite number.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{}", self.message())]
pub struct InvalidValue {
    /// Name of the offending value.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule it must satisfy.
    pub rule: &'static str,
}

impl InvalidValue {
    /// The rule of numbers that must be finite.
    pub const FINITE: &'static str = "finite";

    /// `name = value` breaks `rule`.
    pub fn new(name: &'static str, value: f64, rule: &'static str) -> Self {
        InvalidValue { name, value, rule }
    }

    /// `name = value` is NaN or infinite.
    pub fn not_finite(name: &'static str, value: f64) -> Self {
        InvalidValue::new(name, value, Self::FINITE)
    }

    fn message(&self) -> String {
        if self.rule == Self::FINITE {
            format!("{} = {} is not a finite number", self.name, Num(self.value))
        } else {
            format!(
                "{} = {} violates the rule {}",
                self.name,
                Num(self.value),
                self.rule
            )
        }
    }
}

/// The model layer's error: an [`InvalidValue`].
pub type ModelError = InvalidValue;

fn finite(name: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InvalidValue::not_finite(name, value))
    }
}

fn positive(name: &'static str, value: f64, rule: &'static str) -> Result<f64, ModelError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(InvalidValue::new(name, value, rule))
    }
}

/// Gains of the Fierro–Lewis tracking law (7): `v_x = v_ref + k1 e1`,
/// `ω = ω_ref + k2 e2 v_ref + k3 e3`. All three are positive and finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    k1: f64,
    k2: f64,
    k3: f64,
}

impl Gains {
    /// The paper's gains `k1 = 1, k2 = 22, k3 = 0.8`.
    pub const PAPER: Gains = Gains {
        k1: 1.0,
        k2: 22.0,
        k3: 0.8,
    };

    /// Validated gains: each must be finite and strictly positive.
    pub fn new(k1: f64, k2: f64, k3: f64) -> Result<Self, ModelError> {
        Ok(Gains {
            k1: positive("k1", k1, "k1 > 0")?,
            k2: positive("k2", k2, "k2 > 0")?,
            k3: positive("k3", k3, "k3 > 0")?,
        })
    }
    /// `k1`, the longitudinal gain.
    pub fn k1(&self) -> f64 {
        self.k1
    }
    /// `k2`, the lateral gain (multiplied by `v_ref`).
    pub fn k2(&self) -> f64 {
        self.k2
    }
    /// `k3`, the heading gain.
    pub fn k3(&self) -> f64 {
        self.k3
    }

    /// Control law (7): `(v_x, ω)` for reference inputs and error `e`.
    pub fn control(&self, v_ref: f64, omega_ref: f64, e: &Vector3<f64>) -> (f64, f64) {
        (
            v_ref + self.k1 * e[0],
            omega_ref + self.k2 * e[1] * v_ref + self.k3 * e[2],
        )
    }
}

/// The parameter box `Θ = [μ, M_v] × [−M_ω, M_ω] × [−M_σ, M_σ]` with
/// `0 < μ ≤ M_v`, `M_ω ≥ 0`, `M_σ ≥ 0`, all finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamBox {
    mu: f64,
    m_v: f64,
    m_omega: f64,
    m_sigma: f64,
}

impl ParamBox {
    /// The box of the paper's reference trajectory (18) with `M_σ = 1`:
    /// `μ = 0.1`, `M_v = 0.1 + 0.3π`, `M_ω = 0.7`, `M_σ = 1`.
    pub fn paper() -> Self {
        ParamBox {
            mu: 0.1,
            m_v: 0.1 + 0.3 * std::f64::consts::PI,
            m_omega: 0.7,
            m_sigma: 1.0,
        }
    }

    /// Validated box. Rules: all finite, `0 < μ ≤ M_v`, `M_ω ≥ 0`, `M_σ ≥ 0`.
    pub fn new(mu: f64, m_v: f64, m_omega: f64, m_sigma: f64) -> Result<Self, ModelError> {
        positive("mu", mu, "0 < mu <= m_v")?;
        finite("m_v", m_v)?;
        if m_v < mu {
            return Err(InvalidValue::new("m_v", m_v, "0 < mu <= m_v"));
        }
        for (name, v, rule) in [
            ("m_omega", m_omega, "m_omega >= 0"),
            ("m_sigma", m_sigma, "m_sigma >= 0"),
        ] {
            finite(name, v)?;
            if v < 0.0 {
                return Err(InvalidValue::new(name, v, rule));
            }
        }
        Ok(ParamBox {
            mu,
            m_v,
            m_omega,
            m_sigma,
        })
    }

    /// The same box with another `M_σ` (validated).
    pub fn with_m_sigma(&self, m_sigma: f64) -> Result<Self, ModelError> {
        ParamBox::new(self.mu, self.m_v, self.m_omega, m_sigma)
    }

    /// Lower bound `μ` of `v_ref`.
    pub fn mu(&self) -> f64 {
        self.mu
    }
    /// Upper bound `M_v` of `v_ref`.
    pub fn m_v(&self) -> f64 {
        self.m_v
    }
    /// Bound `M_ω` of `|ω_ref|`.
    pub fn m_omega(&self) -> f64 {
        self.m_omega
    }
    /// Bound `M_σ` of `|σ|`.
    pub fn m_sigma(&self) -> f64 {
        self.m_sigma
    }
    /// The perturbation bound `δ = w̄ = M_v M_σ` (‖g‖ ≤ δ).
    pub fn delta(&self) -> f64 {
        self.m_v * self.m_sigma
    }

    /// The distinct corners of Θ, in the order of [`ParamBox::corners`] (a degenerate box,
    /// `μ = M_v` or `M_ω = 0`, has fewer than 8).
    pub fn distinct_corners(&self) -> Vec<Theta> {
        let mut out: Vec<Theta> = Vec::with_capacity(8);
        for th in self.corners() {
            if !out.contains(&th) {
                out.push(th);
            }
        }
        out
    }

    /// The 8 corners `(v_ref, ω_ref, σ)` of Θ in a fixed order
    /// (v slowest, σ fastest; lower end first).
    pub fn corners(&self) -> [Theta; 8] {
        let mut out = [Theta::default(); 8];
        let mut k = 0;
        for v in [self.mu, self.m_v] {
            for w in [-self.m_omega, self.m_omega] {
                for s in [-self.m_sigma, self.m_sigma] {
                    out[k] = Theta {
                        v_ref: v,
                        omega_ref: w,
                        sigma: s,
                    };
                    k += 1;
                }
            }
        }
        out
    }

    /// Whether `θ` lies in the box (closed).
    pub fn contains(&self, th: &Theta) -> bool {
        th.v_ref >= self.mu
            && th.v_ref <= self.m_v
            && th.omega_ref.abs() <= self.m_omega
            && th.sigma.abs() <= self.m_sigma
    }
}

/// One value of the scheduling parameters `θ = (v_ref, ω_ref, σ)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Theta {
    /// Reference forward speed.
    pub v_ref: f64,
    /// Reference angular speed.
    pub omega_ref: f64,
    /// Lateral slip parameter, `v_y = σ v_x`.
    pub sigma: f64,
}

/// Nominal closed loop `f(θ, e)` of (9).
pub fn f(gains: &Gains, th: &Theta, e: &Vector3<f64>) -> Vector3<f64> {
    let (k1, k2, k3) = (gains.k1, gains.k2, gains.k3);
    let omega = th.omega_ref + k2 * e[1] * th.v_ref + k3 * e[2];
    Vector3::new(
        -k1 * e[0] + e[1] * omega + th.v_ref * (e[2].cos() - 1.0),
        -e[0] * (omega + k1 * th.sigma) + th.v_ref * e[2].sin(),
        -k2 * e[1] * th.v_ref - k3 * e[2],
    )
}

/// Nonvanishing perturbation `g(θ) = (0, −v_ref σ, 0)` of (10).
pub fn g(th: &Theta) -> Vector3<f64> {
    Vector3::new(0.0, -th.v_ref * th.sigma, 0.0)
}

/// Full closed loop `ė = f(θ, e) + g(θ)`.
pub fn error_rhs(gains: &Gains, th: &Theta, e: &Vector3<f64>) -> Vector3<f64> {
    f(gains, th, e) + g(th)
}

/// The arithmetic the Jacobian (and the vertex formulas built on it) needs: implemented by
/// `f64` and by exact rationals.
pub trait Field:
    Clone + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// The additive identity.
    fn zero() -> Self;
    /// The multiplicative identity.
    fn one() -> Self;
}

impl Field for f64 {
    fn zero() -> Self {
        0.0
    }
    fn one() -> Self {
        1.0
    }
}

impl Field for num_rational::BigRational {
    fn zero() -> Self {
        num_traits::Zero::zero()
    }
    fn one() -> Self {
        num_traits::One::one()
    }
}

/// The Jacobian `∂f/∂e` of (9) at `(θ, e) = ((v, w, s), e)`, row-major, for any number type;
/// `sin_e3`, `cos_e3` are the sine and cosine of `e[2]` (supplied, since a number type need not
/// have them). With `Ω = w + k2 v e2 + k3 e3`:
///
/// ```text
/// [ −k1,          Ω + k2 v e2,   k3 e2 − v sin e3 ]
/// [ −k1 s − Ω,    −k2 v e1,      −k3 e1 + v cos e3 ]
/// [ 0,            −k2 v,         −k3               ]
/// ```
/// `g` does not depend on `e`, so this is also `∂(f + g)/∂e`. The one formula of the crate:
/// [`jacobian`], [`linearization`] and the E0 vertices are this function.
#[allow(clippy::too_many_arguments)]
pub fn jacobian_generic<T: Field>(
    k1: &T,
    k2: &T,
    k3: &T,
    v: &T,
    w: &T,
    s: &T,
    e: &[T; 3],
    sin_e3: &T,
    cos_e3: &T,
) -> [[T; 3]; 3] {
    let k2v = k2.clone() * v.clone();
    let omega = w.clone() + k2v.clone() * e[1].clone() + k3.clone() * e[2].clone();
    [
        [
            -k1.clone(),
            omega.clone() + k2v * e[1].clone(),
            k3.clone() * e[1].clone() - v.clone() * sin_e3.clone(),
        ],
        [
            -(k1.clone() * s.clone()) - omega,
            -k2.clone() * v.clone() * e[0].clone(),
            -k3.clone() * e[0].clone() + v.clone() * cos_e3.clone(),
        ],
        [T::zero(), -k2.clone() * v.clone(), -k3.clone()],
    ]
}

/// [`jacobian_generic`] at `e = 0`, the paper's (15):
/// `[[−k1, w, 0], [−k1 s − w, 0, v], [0, −k2 v, −k3]]` (row-major), for any number type.
///
/// The origin is passed as `−0` in every component: in floating point `x + (−0) = x` for
/// every `x` (also `x = −0`), so the vanishing terms leave the entries exactly as (15) writes
/// them, sign of zero included.
pub fn linearization_generic<T: Field>(k1: &T, k2: &T, k3: &T, v: &T, w: &T, s: &T) -> [[T; 3]; 3] {
    let z = -T::zero();
    let origin = [z.clone(), z.clone(), z.clone()];
    jacobian_generic(k1, k2, k3, v, w, s, &origin, &z, &T::one())
}

fn matrix(a: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| a[i][j])
}

/// The Jacobian `∂f/∂e = ∂(f + g)/∂e` at `(θ, e)` ([`jacobian_generic`] in f64).
pub fn jacobian(gains: &Gains, th: &Theta, e: &Vector3<f64>) -> Matrix3<f64> {
    let (s3, c3) = e[2].sin_cos();
    matrix(jacobian_generic(
        &gains.k1,
        &gains.k2,
        &gains.k3,
        &th.v_ref,
        &th.omega_ref,
        &th.sigma,
        &[e[0], e[1], e[2]],
        &s3,
        &c3,
    ))
}

/// Jacobian `∂f/∂e` at `e = 0`, the paper's (15) ([`linearization_generic`] in f64):
/// `[[−k1, ω_ref, 0], [−k1 σ − ω_ref, 0, v_ref], [0, −k2 v_ref, −k3]]`.
pub fn linearization(gains: &Gains, th: &Theta) -> Matrix3<f64> {
    matrix(linearization_generic(
        &gains.k1,
        &gains.k2,
        &gains.k3,
        &th.v_ref,
        &th.omega_ref,
        &th.sigma,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_gains_with_named_rule() {
        let e = Gains::new(1.0, -2.0, 0.8).unwrap_err();
        assert_eq!(e.to_string(), "k2 = -2 violates the rule k2 > 0");
        let e = Gains::new(f64::NAN, 2.0, 0.8).unwrap_err();
        assert_eq!(e.to_string(), "k1 = NaN is not a finite number");
    }

    #[test]
    fn numbers_in_messages_use_exponents_only_when_the_plain_form_is_long() {
        let shown = |x: f64| Num(x).to_string();
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-1e-300), "-1e-300");
        assert_eq!(shown(2.5e16), "2.5e16");
        assert_eq!(shown(0.6), "0.6");
        assert_eq!(shown(1e-5), "0.00001");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(f64::NAN), "NaN");
        let e = InvalidValue::new("m_v", 1e308, "m_v <= 1e6");
        assert_eq!(e.to_string(), "m_v = 1e308 violates the rule m_v <= 1e6");
    }

    #[test]
    fn rejects_mu_above_mv() {
        let e = ParamBox::new(0.7, 0.6, 0.0, 0.1).unwrap_err();
        assert_eq!(e.to_string(), "m_v = 0.6 violates the rule 0 < mu <= m_v");
        assert!(ParamBox::new(0.0, 0.6, 0.0, 0.1).is_err());
        assert!(ParamBox::new(0.1, 0.6, -0.1, 0.1).is_err());
        assert!(ParamBox::new(0.1, 0.6, 0.1, f64::INFINITY).is_err());
    }

    #[test]
    fn linearization_matches_finite_differences_of_f() {
        let gains = Gains::new(1.3, 7.0, 0.9).unwrap();
        let th = Theta {
            v_ref: 0.7,
            omega_ref: -0.3,
            sigma: 0.4,
        };
        let a = linearization(&gains, &th);
        let h = 1e-6;
        for j in 0..3 {
            let mut ep = Vector3::zeros();
            ep[j] = h;
            let col = (f(&gains, &th, &ep) - f(&gains, &th, &(-ep))) / (2.0 * h);
            for i in 0..3 {
                assert!((col[i] - a[(i, j)]).abs() < 1e-8, "entry ({i},{j})");
            }
        }
    }

    #[test]
    fn jacobian_matches_finite_differences_away_from_the_origin() {
        let gains = Gains::new(1.3, 7.0, 0.9).unwrap();
        let th = Theta {
            v_ref: 0.7,
            omega_ref: -0.3,
            sigma: 0.4,
        };
        let e = Vector3::new(0.2, -0.4, 1.1);
        let jac = jacobian(&gains, &th, &e);
        let h = 1e-6;
        for j in 0..3 {
            let mut d = Vector3::zeros();
            d[j] = h;
            let col = (f(&gains, &th, &(e + d)) - f(&gains, &th, &(e - d))) / (2.0 * h);
            for i in 0..3 {
                assert!((col[i] - jac[(i, j)]).abs() < 1e-8, "entry ({i},{j})");
            }
        }
    }

    #[test]
    fn linearization_is_15_to_the_bit_sign_of_zero_included() {
        // The entries of (15) as written, against the one Jacobian at the origin.
        for (k1, w, s) in [
            (1.0, 0.0, 0.1),
            (1.0, -0.0, -0.1),
            (2.5, 0.7, 0.0),
            (1.0, -0.3, -0.0),
        ] {
            let gains = Gains::new(k1, 22.0, 0.8).unwrap();
            let th = Theta {
                v_ref: 0.6,
                omega_ref: w,
                sigma: s,
            };
            let want = [
                -k1,
                w,
                0.0,
                -(k1 * s) - w,
                0.0,
                0.6,
                0.0,
                -(22.0 * 0.6),
                -0.8,
            ];
            let got = linearization(&gains, &th);
            for i in 0..3 {
                for j in 0..3 {
                    assert_eq!(
                        got[(i, j)].to_bits(),
                        want[3 * i + j].to_bits(),
                        "({i},{j}) w={w} s={s}"
                    );
                }
            }
            let z = Vector3::zeros();
            assert_eq!(jacobian(&gains, &th, &z), got);
        }
    }

    #[test]
    fn f_vanishes_at_origin_and_g_is_lateral() {
        let th = Theta {
            v_ref: 0.5,
            omega_ref: 0.2,
            sigma: -0.3,
        };
        assert_eq!(f(&Gains::PAPER, &th, &Vector3::zeros()), Vector3::zeros());
        assert_eq!(g(&th), Vector3::new(0.0, 0.15, 0.0));
    }

    #[test]
    fn corners_cover_the_box() {
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
        let c = b.corners();
        assert_eq!(c.len(), 8);
        assert!(c.iter().all(|t| b.contains(t)));
        assert_eq!(
            c[0],
            Theta {
                v_ref: 0.1,
                omega_ref: -0.7,
                sigma: -0.1
            }
        );
        assert_eq!(
            c[7],
            Theta {
                v_ref: 0.6,
                omega_ref: 0.7,
                sigma: 0.1
            }
        );
    }
}
