//! Exact rational arithmetic for re-checking certificates (docs/math.md §6).
//!
//! `slipcert verify` never trusts a floating-point computation: every claim of a
//! certificate is re-derived in exact rationals [`Q`]. Every finite `f64` is a
//! dyadic rational and [`q`] converts it without rounding. On top of that this
//! module provides:
//!
//! - [`Dyadic`], exact `m · 2^e` arithmetic for ring expressions in f64 data (no gcd per
//!   operation; converts to the same reduced [`Q`]);
//! - [`QMat`], a small dense rational matrix (row-major) with exact products,
//!   block assembly, [`QMat::determinant`] and [`QMat::inverse`];
//! - definiteness tests by exact elimination: [`check_positive_definite`]
//!   (unpivoted LDLᵀ, Sylvester's criterion), [`check_positive_semidefinite`]
//!   (symmetric pivoting, with a negative principal minor as witness of failure),
//!   and certified eigenvalue brackets [`min_eigenvalue_bracket`] /
//!   [`max_eigenvalue_bracket`] found by exact bisection, used to say *by how much*
//!   a matrix inequality fails without an f64 eigen-solver;
//! - square roots rounded in a chosen direction: [`sqrt_lower`], [`sqrt_upper`];
//! - rational bounds on π and on sin, cos, `sin x / x`, `(1 − cos x)/x` at rational
//!   arguments, each on a stated side of the true value ([`sin_lower`],
//!   [`sinc_lower_quadratic`], [`one_minus_cos_over_x_sup_upper`], …);
//! - [`to_f64`] (correctly rounded) and [`fmt_q`] for reporting only; [`to_f64_down`],
//!   [`to_f64_up`] for stating bounds soundly, and [`w_bar_up`], the one rounding up of the
//!   perturbation bound `M_v·M_σ`.
//!
//! Results that are bounds are rounded, in their sound direction, to dyadic
//! rationals with about 64 significant bits ([`round_down_dyadic`],
//! [`round_up_dyadic`]) so that denominators stay small in later exact products.

use num_bigint::{BigInt, BigUint, Sign};
use num_integer::Integer;
use num_traits::{One, Signed, ToPrimitive, Zero};
use thiserror::Error;

mod definite;
mod dyadic;
mod matrix;
mod roots;
mod trig;

pub use definite::{
    check_negative_definite, check_negative_semidefinite, check_positive_definite,
    check_positive_semidefinite, max_eigenvalue_bracket, min_eigenvalue_bracket, Definiteness,
    EigenvalueBracket, Semidefiniteness,
};
pub use dyadic::Dyadic;
pub use matrix::QMat;
pub use roots::{sqrt_lower, sqrt_upper, SQRT_BITS};
pub use trig::{
    cos_lower, cos_upper, one_minus_cos_over_x_lower, one_minus_cos_over_x_sup_upper,
    one_minus_cos_over_x_upper, one_minus_cos_over_x_upper_linear, pi_lower, pi_upper, sin_lower,
    sin_upper, sinc_lower, sinc_lower_quadratic, sinc_upper, TRIG_ARG_MAX, TRIG_BITS,
};

/// An exact rational number (arbitrary-precision numerator and denominator,
/// always kept in lowest terms with a positive denominator).
pub type Q = num_rational::BigRational;

/// A violated precondition of an exact computation.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ExactError {
    /// An `f64` input is NaN or ±∞, which is no rational number.
    #[error("{value} is not a finite number: only finite f64 values are rationals")]
    NotFinite {
        /// The offending value.
        value: f64,
    },
    /// A matrix that must be symmetric is not (exactly).
    #[error(
        "matrix is not symmetric: entry ({row}, {col}) differs from entry ({col}, {row}); \
         definiteness is only defined here for exactly symmetric matrices"
    )]
    NotSymmetric {
        /// Row of the first differing entry (0-based, `row < col`).
        row: usize,
        /// Column of the first differing entry (0-based).
        col: usize,
    },
    /// A matrix to invert is singular (determinant exactly 0).
    #[error("matrix is singular (exact determinant 0): it has no inverse")]
    Singular,
    /// The operands of a matrix operation have incompatible shapes.
    #[error("{op}: incompatible shapes {}×{} and {}×{}", .left.0, .left.1, .right.0, .right.1)]
    DimensionMismatch {
        /// The operation, e.g. `"QMat::mul"`.
        op: &'static str,
        /// Shape (rows, cols) of the left operand.
        left: (usize, usize),
        /// Shape (rows, cols) of the right operand.
        right: (usize, usize),
    },
    /// An operation that needs a square matrix got a rectangular one.
    #[error("{op} needs a square matrix, got {rows}×{cols}")]
    NotSquare {
        /// The operation.
        op: &'static str,
        /// Rows of the argument.
        rows: usize,
        /// Columns of the argument.
        cols: usize,
    },
    /// An operation that needs at least one row and column got an empty matrix.
    #[error("{op} needs a non-empty matrix")]
    Empty {
        /// The operation.
        op: &'static str,
    },
    /// A flat entry list does not have `rows · cols` entries.
    #[error("a {rows}×{cols} matrix needs {} entries, got {len}", .rows * .cols)]
    BadShape {
        /// Requested rows.
        rows: usize,
        /// Requested columns.
        cols: usize,
        /// Number of entries supplied.
        len: usize,
    },
    /// An argument outside the range where a function's guarantee is proven.
    #[error("{what} = {} violates the rule {rule}", crate::model::Num(*.value))]
    OutOfRange {
        /// The argument, e.g. `"sin_lower argument"`.
        what: &'static str,
        /// Its value (rounded to f64 for the message).
        value: f64,
        /// The rule it must satisfy, e.g. `"0 ≤ x ≤ 4"`.
        rule: &'static str,
    },
}

/// The exact rational value of a finite `f64` (every finite double is a dyadic
/// rational `m · 2^e`; nothing is rounded). `-0.0` gives 0.
///
/// # Errors
/// [`ExactError::NotFinite`] for NaN and ±∞.
pub fn q(x: f64) -> Result<Q, ExactError> {
    // x = ±m · 2^e from its bits; lowest terms by the trailing zeros of m (no gcd)
    Ok(dyadic::Dyadic::from_f64(x)?.to_q())
}

/// The integer `n` as a rational.
pub fn q_int(n: i64) -> Q {
    Q::from_integer(BigInt::from(n))
}

/// The rational `n / d` in lowest terms.
///
/// # Panics
/// If `d == 0` (a programming error: the callers pass constants).
#[track_caller]
pub fn q_ratio(n: i64, d: i64) -> Q {
    assert!(d != 0, "q_ratio: zero denominator in {n}/0");
    Q::new(BigInt::from(n), BigInt::from(d))
}

/// `2^k` as a rational (any sign of `k`).
pub(crate) fn pow2(k: i64) -> Q {
    let p = BigInt::one() << k.unsigned_abs();
    if k >= 0 {
        Q::from_integer(p)
    } else {
        Q::new(BigInt::one(), p)
    }
}

/// Whether `n / d ≥ 2^e` for positive integers `n`, `d`.
fn ge_pow2(n: &BigUint, d: &BigUint, e: i64) -> bool {
    if e >= 0 {
        *n >= d << e.unsigned_abs()
    } else {
        (n << e.unsigned_abs()) >= *d
    }
}

/// `(n · 2^p, d)` or `(n, d · 2^−p)`: the fraction `n/d · 2^p` over integers.
fn scaled(n: &BigUint, d: &BigUint, p: i64) -> (BigUint, BigUint) {
    if p >= 0 {
        (n << p.unsigned_abs(), d.clone())
    } else {
        (n.clone(), d << p.unsigned_abs())
    }
}

/// `floor(log2(n / d))` for positive integers `n`, `d`.
fn floor_log2(n: &BigUint, d: &BigUint) -> i64 {
    // n/d ∈ [2^(bn−bd−1), 2^(bn−bd+1)), so one comparison decides.
    let e = n.bits() as i64 - d.bits() as i64;
    if ge_pow2(n, d, e) {
        e
    } else {
        e - 1
    }
}

/// The `f64` nearest to `x` (ties to even), as IEEE division would produce it:
/// values beyond the largest double give ±∞, tiny values round to subnormals or
/// ±0. Exact for every `x` that is itself a double (`to_f64(&q(v)?) == v`).
/// Numerators and denominators of any size are handled through bit lengths, never
/// by converting them to `f64` first. For reporting only: no decision of the
/// verifier may depend on this value.
pub fn to_f64(x: &Q) -> f64 {
    let n = x.numer().magnitude();
    let d = x.denom().magnitude();
    if n.is_zero() {
        return 0.0;
    }
    let e = floor_log2(n, d); // 2^e ≤ |x| < 2^(e+1)
    let magnitude = if e > 1023 {
        f64::INFINITY
    } else {
        let normal = e >= -1022;
        // Scale so that the integer part of |x|·2^p is the 53-bit significand
        // (normal) or the multiple of 2^−1074 (subnormal).
        let p = if normal { 52 - e } else { 1074 };
        let (num, den) = scaled(n, d, p);
        let (mut m, r) = num.div_rem(&den);
        match (&r << 1u32).cmp(&den) {
            std::cmp::Ordering::Greater => m += 1u32,
            std::cmp::Ordering::Equal if m.is_odd() => m += 1u32,
            _ => {}
        }
        // m ≤ 2^53 by the choice of p.
        let m = m.to_u64().unwrap_or(u64::MAX);
        if normal {
            let (m, e) = if m == 1 << 53 {
                (1u64 << 52, e + 1)
            } else {
                (m, e)
            };
            if e > 1023 {
                f64::INFINITY
            } else {
                f64::from_bits(((e + 1023) as u64) << 52 | (m - (1 << 52)))
            }
        } else {
            // m ≤ 2^52; m = 2^52 encodes the smallest normal number 2^−1022.
            f64::from_bits(m)
        }
    };
    if x.is_negative() {
        -magnitude
    } else {
        magnitude
    }
}

fn round_dyadic(x: &Q, bits: u32, up: bool) -> Q {
    if x.is_zero() {
        return Q::zero();
    }
    let n = x.numer().magnitude();
    let d = x.denom().magnitude();
    // |x| ≥ 2^(bn−bd−1), so |x|·2^p ≥ 2^(bits−1) and the integer part keeps
    // at least `bits` significant bits.
    let p = i64::from(bits) - (n.bits() as i64 - d.bits() as i64);
    let (num, den) = scaled(n, d, p);
    let (mut m, r) = num.div_rem(&den);
    // Round the magnitude away from zero when that moves x in the wanted direction.
    let away = up != x.is_negative();
    if away && !r.is_zero() {
        m += 1u32;
    }
    let sign = if x.is_negative() {
        Sign::Minus
    } else {
        Sign::Plus
    };
    Q::from_integer(BigInt::from_biguint(sign, m)) * pow2(-p)
}

/// A dyadic rational `m · 2^k` with `|m| ≤ 2^(bits+1)` that is `≤ x`, with relative
/// error below `2^(1 − bits)` (`x` itself when it already fits). Keeps denominators
/// small for later exact products.
pub fn round_down_dyadic(x: &Q, bits: u32) -> Q {
    round_dyadic(x, bits, false)
}

/// A dyadic rational `m · 2^k` with `|m| ≤ 2^(bits+1)` that is `≥ x`, with relative
/// error below `2^(1 − bits)` (`x` itself when it already fits).
pub fn round_up_dyadic(x: &Q, bits: u32) -> Q {
    round_dyadic(x, bits, true)
}

/// `x` as a short decimal with 6 significant digits for reports, e.g. `"0.25"`,
/// `"-1.41421"`, `"3.2e-9"`, `"1.5e12"`; exactly `"0"` for zero. Goes through
/// [`to_f64`], so it is a display, not a value to compute with.
pub fn fmt_q(x: &Q) -> String {
    if x.is_zero() {
        return "0".to_string();
    }
    fmt_f64_short(to_f64(x))
}

fn fmt_f64_short(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-4..1e6).contains(&a) {
        // Fixed notation with 6 significant digits, trailing zeros trimmed.
        let int_digits = a.log10().floor() as i32 + 1;
        let decimals = (6 - int_digits).max(0) as usize;
        let s = format!("{v:.decimals$}");
        // Rounding may carry into a new digit (999999.7 → "1000000"); fine for display.
        trim_fraction(&s)
    } else {
        let s = format!("{v:.5e}");
        match s.split_once('e') {
            Some((mantissa, exp)) => format!("{}e{exp}", trim_fraction(mantissa)),
            None => s,
        }
    }
}

fn trim_fraction(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

// ---------------------------------------------------------------------------------------------
// Directed conversion to f64
// ---------------------------------------------------------------------------------------------

/// The largest f64 `≤ x` (`−f64::MAX` … `−∞` never: values below `−f64::MAX` give `−∞`,
/// values above `f64::MAX` give `f64::MAX`). States a lower bound soundly, where [`to_f64`]
/// only rounds to nearest.
pub fn to_f64_down(x: &Q) -> f64 {
    let f = to_f64(x);
    if f == f64::INFINITY {
        return f64::MAX;
    }
    match q(f) {
        Ok(qf) if qf > *x => f.next_down(),
        _ => f,
    }
}

/// The smallest f64 `≥ x` (values below `−f64::MAX` give `−f64::MAX`, values above
/// `f64::MAX` give `+∞`).
pub fn to_f64_up(x: &Q) -> f64 {
    let f = to_f64(x);
    if f == f64::NEG_INFINITY {
        return -f64::MAX;
    }
    match q(f) {
        Ok(qf) if qf < *x => f.next_up(),
        _ => f,
    }
}

/// The perturbation bound `w̄ ≥ M_v·M_σ` every certificate states (the bound on
/// `|w| = |v_ref σ|`, docs/math.md §1), as an f64 that is *proven* `≥` the exact product.
///
/// It is the f64 product times `1 + 4ε`, rounded to nearest: for a normal product the
/// relative error of the two roundings is below `2·2⁻⁵³ < 4ε`, so the result exceeds the
/// exact product. The claim is checked here in exact arithmetic, and when it does not hold
/// (an underflowing product) the exact product rounded up ([`to_f64_up`]) is returned.
/// Non-finite or negative inputs are returned as the f64 product (the callers validate
/// their box first).
pub fn w_bar_up(m_v: f64, m_sigma: f64) -> f64 {
    let y = m_v * m_sigma * (1.0 + 4.0 * f64::EPSILON);
    match (q(m_v), q(m_sigma), q(y)) {
        (Ok(a), Ok(b), Ok(qy)) => {
            let x = a * b;
            if qy >= x {
                y
            } else {
                to_f64_up(&x)
            }
        }
        _ => m_v * m_sigma,
    }
}

#[cfg(test)]
pub(crate) mod tests {
    /// `w_bar_up` is never below the exact product, stays within a few ulps of it, and
    /// falls back to the exact rounding up when the f64 product underflows.
    #[test]
    fn w_bar_up_is_an_upper_bound_of_the_exact_product() {
        for (a, b) in [
            (1.0425, 1.0),
            (0.1 + 0.3 * std::f64::consts::PI, 0.53125),
            (0.6, 0.1),
            (0.3, 0.5),
            (0.6, 0.05),
            (1e-200, 1e-200),
            (0.0, 0.7),
        ] {
            let w = w_bar_up(a, b);
            let x = q(a).unwrap() * q(b).unwrap();
            assert!(q(w).unwrap() >= x, "{a} * {b}");
            assert!(w <= to_f64_up(&x) * (1.0 + 8.0 * f64::EPSILON) || w == to_f64_up(&x));
        }
        assert!(w_bar_up(1e-200, 1e-200) > 0.0);
    }

    use super::*;

    /// Deterministic splitmix64 stream for seeded tests.
    pub(crate) struct Rng(pub u64);
    impl Rng {
        pub fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// Uniform in [lo, hi).
        pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
        }
        /// Uniform in the closed interval, with the ends themselves drawn 1/8 of the time each.
        pub fn with_ends(&mut self, lo: f64, hi: f64) -> f64 {
            match self.next_u64() % 8 {
                0 => lo,
                1 => hi,
                _ => self.uniform(lo, hi),
            }
        }
    }

    #[test]
    fn q_is_exact_and_rejects_non_finite() {
        assert_eq!(
            q(0.1).unwrap(),
            Q::new(3602879701896397_i64.into(), (1i64 << 55).into())
        );
        assert_eq!(q(-0.0).unwrap(), Q::zero());
        assert_ne!(q(1e300).unwrap() * q(1e-300).unwrap(), q_int(1));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = q(bad).unwrap_err();
            assert!(matches!(err, ExactError::NotFinite { .. }));
            assert!(err.to_string().contains(&format!("{bad}")), "{err}");
        }
        assert_eq!(
            q(f64::INFINITY).unwrap_err().to_string(),
            "inf is not a finite number: only finite f64 values are rationals"
        );
        assert_eq!(q_ratio(6, -4), Q::new((-3).into(), 2.into()));
        assert_eq!(q_int(-7) + q_ratio(1, 2), q_ratio(-13, 2));
    }

    /// The gcd-free conversion gives the same reduced fraction (numerator and denominator)
    /// as num-rational's own, for normal, subnormal, integer and huge doubles of both signs.
    #[test]
    fn q_equals_num_rationals_from_float_in_lowest_terms() {
        let mut rng = Rng(7);
        let mut xs = vec![
            1.0,
            0.5,
            3.0,
            6.0,
            0.1,
            1e300,
            1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            2.5e-320,
            (1u64 << 53) as f64,
            2f64.powi(80) * 3.0,
        ];
        for _ in 0..2000 {
            xs.push(f64::from_bits(
                rng.next_u64() & !(0x7ffu64 << 52) | (rng.next_u64() % 2047) << 52,
            ));
        }
        for x in xs {
            for v in [x, -x] {
                let a = q(v).unwrap();
                let b = Q::from_float(v).unwrap();
                assert_eq!((a.numer(), a.denom()), (b.numer(), b.denom()), "{v:e}");
            }
        }
    }

    #[test]
    fn to_f64_round_trips_every_kind_of_double() {
        let mut rng = Rng(1);
        let mut specials = vec![
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            f64::from_bits(1),
            f64::from_bits((1 << 52) - 1),
            1.0,
            -2.5,
            std::f64::consts::PI,
            1e-310,
        ];
        for _ in 0..2000 {
            // Random bit patterns cover all exponents, subnormals included.
            let v = f64::from_bits(rng.next_u64());
            if v.is_finite() {
                specials.push(v);
            }
        }
        for v in specials {
            let back = to_f64(&q(v).unwrap());
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e}");
        }
    }

    #[test]
    fn to_f64_rounds_quotients_like_ieee_division() {
        // IEEE division of exactly representable integers is correctly rounded,
        // so it is an independent oracle for to_f64(a/b).
        let mut rng = Rng(2);
        let big = BigInt::one() << 3000u32; // huge numerator and denominator
        for _ in 0..3000 {
            let a = (rng.next_u64() >> (11 + rng.next_u64() % 40)) as i64 + 1;
            let b = (rng.next_u64() >> (11 + rng.next_u64() % 40)) as i64 + 1;
            let expect = a as f64 / b as f64;
            let x = q_ratio(a, b);
            assert_eq!(to_f64(&x), expect, "{a}/{b}");
            let huge = Q::new(BigInt::from(a) * &big, BigInt::from(b) * &big);
            assert_eq!(to_f64(&huge), expect);
            assert_eq!(to_f64(&-x), -expect);
            // Scaled into the subnormal range: a·2^−1060 is an exact double, so one
            // IEEE division still rounds once.
            let tiny = q_ratio(a, b) * pow2(-1060);
            let a_tiny = a as f64 * 2f64.powi(-1060);
            assert_eq!(q(a_tiny).unwrap(), q_int(a) * pow2(-1060));
            assert_eq!(to_f64(&tiny), a_tiny / b as f64, "{a}/{b}");
        }
    }

    #[test]
    fn to_f64_overflow_and_underflow_edges() {
        let max = q(f64::MAX).unwrap();
        let half_ulp = pow2(970);
        // Below the halfway point: MAX. At the halfway point the tie goes to even,
        // which is 2^1024, i.e. infinity (as IEEE rounding does).
        assert_eq!(to_f64(&(&max + pow2(969))), f64::MAX);
        assert_eq!(to_f64(&(&max + &half_ulp)), f64::INFINITY);
        assert_eq!(to_f64(&-(&max + &half_ulp)), f64::NEG_INFINITY);
        assert_eq!(to_f64(&pow2(5000)), f64::INFINITY);
        assert_eq!(to_f64(&pow2(-1075)), 0.0); // tie between 0 and 2^-1074: even = 0
        assert_eq!(to_f64(&(pow2(-1075) + pow2(-1200))), f64::from_bits(1));
        assert_eq!(to_f64(&pow2(-5000)), 0.0);
        assert_eq!(to_f64(&q_ratio(1, 3)), 1.0 / 3.0);
    }

    #[test]
    fn dyadic_rounding_is_directed_and_tight() {
        let mut rng = Rng(3);
        for _ in 0..500 {
            let a = (rng.next_u64() >> 1) as i64 - (1 << 62);
            let b = (rng.next_u64() >> 2) as i64 + 1;
            let x = q_ratio(a, b) * pow2((rng.next_u64() % 200) as i64 - 100);
            let lo = round_down_dyadic(&x, 64);
            let hi = round_up_dyadic(&x, 64);
            assert!(lo <= x && x <= hi);
            // Relative width below 2^-63 and denominators are powers of two.
            assert!((&hi - &lo) <= x.abs() * pow2(-63));
            assert!(lo.denom().magnitude().count_ones() == 1);
            assert!(hi.denom().magnitude().count_ones() == 1);
        }
        let third = q_ratio(1, 3);
        assert!(round_down_dyadic(&third, 8) < third && round_up_dyadic(&third, 8) > third);
        assert_eq!(round_down_dyadic(&q_ratio(3, 4), 8), q_ratio(3, 4));
        assert_eq!(round_up_dyadic(&Q::zero(), 8), Q::zero());
    }

    #[test]
    fn fmt_q_is_short() {
        assert_eq!(fmt_q(&Q::zero()), "0");
        assert_eq!(fmt_q(&q_ratio(1, 4)), "0.25");
        assert_eq!(fmt_q(&q_ratio(-1, 3)), "-0.333333");
        assert_eq!(fmt_q(&q_int(123456)), "123456");
        assert_eq!(fmt_q(&q(3.2e-9).unwrap()), "3.2e-9");
        assert_eq!(fmt_q(&q(-1.5e12).unwrap()), "-1.5e12");
        assert_eq!(fmt_q(&q(std::f64::consts::SQRT_2).unwrap()), "1.41421");
        assert_eq!(fmt_q(&pow2(5000)), "inf");
    }
}
