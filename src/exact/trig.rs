//! Rational bounds on π and on sin, cos, `sin x / x` and `(1 − cos x)/x` at
//! rational arguments, each on a proven side of the true value.
//!
//! # Why truncated Taylor series bound these functions (for every `x ≥ 0`)
//!
//! Start from `cos t ≤ 1` for all `t` and integrate over `[0, x]`, `x ≥ 0`
//! (integration preserves inequalities): `sin x ≤ x`. Integrate again:
//! `1 − cos x ≤ x²/2`, i.e. `cos x ≥ 1 − x²/2`; again: `sin x ≥ x − x³/6`; again:
//! `cos x ≤ 1 − x²/2 + x⁴/24`; and so on. By induction, for every `x ≥ 0`, the
//! partial sums
//!
//! ```text
//! sin:  S_K = Σ_{k=0}^{K} (−1)^k x^(2k+1)/(2k+1)!
//! cos:  C_K = Σ_{k=0}^{K} (−1)^k x^(2k)/(2k)!
//! ```
//!
//! are **upper bounds when K is even and lower bounds when K is odd**. Dividing
//! by `x > 0` gives the same rule for `sin x / x = Σ (−1)^k x^(2k)/(2k+1)!` and
//! for `(1 − cos x)/x = Σ (−1)^k x^(2k+1)/(2k+2)!` (the latter from `C_{K+1}`:
//! `K + 1` odd makes `C_{K+1}` a lower bound of cos). At `x = 0` the series are
//! the exact values. Consecutive partial sums bracket the function, so the error
//! of `S_K` is at most the first omitted term. No monotonicity of the terms is
//! needed, unlike the usual alternating-series argument.
//!
//! The functions here sum until the first omitted term is below `2^−TRIG_BITS`
//! times the leading term, stop on a partial sum of the right parity, and round the
//! result outward to a dyadic rational of about [`TRIG_BITS`] bits. Their error is
//! thus below `2^(2 − TRIG_BITS)` times the leading term (`x` for sin, 1 for cos and
//! `sin x / x`, `x/2` for `(1 − cos x)/x`). The arguments accepted are
//! `0 ≤ x ≤` [`TRIG_ARG_MAX`] `= 4` (> π): the inequalities hold for every `x ≥ 0`,
//! but the accuracy statement is made for this range only.

use super::{q_int, q_ratio, round_down_dyadic, round_up_dyadic, to_f64, ExactError, Q};
use num_bigint::BigInt;
use num_traits::{One, Signed};

/// Largest argument accepted by the trigonometric bounds (the rule is
/// `0 ≤ x ≤ TRIG_ARG_MAX`).
pub const TRIG_ARG_MAX: i64 = 4;

/// Accuracy of the trigonometric bounds: error below `2^(2 − TRIG_BITS)` relative
/// to the leading Taylor term.
pub const TRIG_BITS: u32 = 64;

/// A rational lower bound of π: `3.141592653589793238462643383279` (π − 5.03·10⁻³¹).
pub fn pi_lower() -> Q {
    Q::new(
        BigInt::from(3_141_592_653_589_793_238_462_643_383_279_i128),
        BigInt::from(10).pow(30),
    )
}

/// A rational upper bound of π: `3.141592653589793238462643383280` (π + 4.97·10⁻³¹).
pub fn pi_upper() -> Q {
    Q::new(
        BigInt::from(3_141_592_653_589_793_238_462_643_383_280_i128),
        BigInt::from(10).pow(30),
    )
}

const RANGE_RULE: &str = "0 ≤ x ≤ 4 (the range of the proven accuracy)";

fn check_arg(x: &Q, what: &'static str) -> Result<(), ExactError> {
    if x.is_negative() || *x > q_int(TRIG_ARG_MAX) {
        Err(ExactError::OutOfRange {
            what,
            value: to_f64(x),
            rule: RANGE_RULE,
        })
    } else {
        Ok(())
    }
}

/// Terms after which summation stops even if the tolerance is not met (never
/// reached for `x ≤ 4`; any stopping point of the right parity is still sound).
const MAX_TERMS: u64 = 400;

/// Number of terms: the first `K` of the parity asked for (`K` even for an upper
/// bound) with `t_{K+1} ≤ 2^−(tol_bits+1) · t_0`, where `t_{k+1} = t_k x² / m_k`,
/// `m_k = (2k+o+1)(2k+o+2)`. Estimated in f64 logarithms: any `K` of the right
/// parity gives a sound bound, so this choice only affects tightness (and the
/// estimate errs by far less than the one bit of margin).
fn terms_needed(x: &Q, o: u64, upper: bool, tol_bits: u32) -> u64 {
    let log2_y = 2.0 * to_f64(x).log2(); // −∞ for x = 0 (or below f64 range)
    let target = -f64::from(tol_bits) - 1.0;
    let mut log2_t = 0.0; // log2(t_k / t_0)
    let mut k: u64 = 0;
    loop {
        log2_t += log2_y - (((2 * k + o + 1) * (2 * k + o + 2)) as f64).log2();
        if k.is_multiple_of(2) == upper && (log2_t <= target || k >= MAX_TERMS) {
            return k;
        }
        k += 1;
    }
}

/// `(a, b)` with `a / b = Σ_{k=0}^{K} (−1)^k y^k / (m_0 ⋯ m_{k−1})`, `y = x²`, `K`
/// from [`terms_needed`], `b > 0`, evaluated by Horner's rule in integers
/// (`h_K = 1`, `h_k = 1 − (y/m_k) h_{k+1}`), without gcds. Times the leading term
/// `t_0` this is the partial sum `Σ_{k≤K} (−1)^k t_k`.
fn alternating_raw(x: &Q, o: u64, upper: bool, tol_bits: u32) -> (BigInt, BigInt) {
    let kk = terms_needed(x, o, upper, tol_bits);
    let u = x.numer() * x.numer();
    let v = x.denom() * x.denom();
    let mut a = BigInt::one();
    let mut b = BigInt::one();
    for k in (0..kk).rev() {
        let vmb = &v * BigInt::from((2 * k + o + 1) * (2 * k + o + 2)) * &b;
        a = &vmb - &u * &a;
        b = vmb;
    }
    (a, b)
}

/// The partial sum `Σ_{k=0}^{K} (−1)^k t_k`, `t_0 = first`, exactly (see
/// [`alternating_raw`]): an upper bound of the series' value when `upper`.
#[cfg(test)]
fn alternating(x: &Q, first: Q, o: u64, upper: bool, tol_bits: u32) -> Q {
    let (a, b) = alternating_raw(x, o, upper, tol_bits);
    Q::new(a, b) * first
}

/// The partial sum of [`alternating_raw`] times `first ≥ 0`, rounded outward to
/// [`TRIG_BITS`] bits.
fn bound(x: &Q, first: Q, o: u64, upper: bool) -> Q {
    let (a, b) = alternating_raw(x, o, upper, TRIG_BITS);
    // Unnormalized on purpose: the directed rounding below needs only b > 0.
    let s = Q::new_raw(a * first.numer(), b * first.denom());
    if upper {
        round_up_dyadic(&s, TRIG_BITS)
    } else {
        round_down_dyadic(&s, TRIG_BITS)
    }
}

/// A rational `≤ sin x`, within `2^(2 − TRIG_BITS)·x` of it.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn sin_lower(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "sin_lower argument")?;
    Ok(bound(x, x.clone(), 1, false))
}

/// A rational `≥ sin x`, within `2^(2 − TRIG_BITS)·x` of it.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn sin_upper(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "sin_upper argument")?;
    Ok(bound(x, x.clone(), 1, true))
}

/// A rational `≤ cos x`, within `2^(2 − TRIG_BITS)` of it.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn cos_lower(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "cos_lower argument")?;
    Ok(bound(x, q_int(1), 0, false))
}

/// A rational `≥ cos x`, within `2^(2 − TRIG_BITS)` of it.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn cos_upper(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "cos_upper argument")?;
    Ok(bound(x, q_int(1), 0, true))
}

/// A rational `≤ sin x / x` (value 1 at `x = 0`), within `2^(2 − TRIG_BITS)` of it.
///
/// `sin x / x` is decreasing on `[0, 4]` (its derivative is `(x cos x − sin x)/x²`
/// and `h = x cos x − sin x` has `h(0) = 0`, `h' = −x sin x`, so `h ≤ 0` on
/// `[0, π]`, and on `[π, 4]` `h` increases to `h(4) < −1.8`), so `sinc_lower(d)`
/// bounds `sin x / x` from below on all of `|x| ≤ d` (it is even).
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn sinc_lower(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "sinc_lower argument")?;
    Ok(bound(x, q_int(1), 1, false))
}

/// A rational `≥ sin x / x` (value 1 at `x = 0`), within `2^(2 − TRIG_BITS)` of it.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn sinc_upper(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "sinc_upper argument")?;
    Ok(bound(x, q_int(1), 1, true))
}

/// The bound of docs/math.md §6, `sin x / x ≥ 1 − x²/6` (the partial sum with `K = 1`),
/// exactly. Looser than [`sinc_lower`] by about `x⁴/120`.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn sinc_lower_quadratic(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "sinc_lower_quadratic argument")?;
    Ok(q_int(1) - x * x / q_int(6))
}

/// A rational `≤ (1 − cos x)/x` (value 0 at `x = 0`), within `2^(1 − TRIG_BITS)·x`
/// of it.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn one_minus_cos_over_x_lower(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "one_minus_cos_over_x_lower argument")?;
    Ok(bound(x, x / q_int(2), 2, false))
}

/// A rational `≥ (1 − cos x)/x` (value 0 at `x = 0`), within `2^(1 − TRIG_BITS)·x`
/// of it. Note that `(1 − cos x)/x` is **not** monotone on `[0, π]` (it peaks at
/// `x* ≈ 2.3311`); for a bound over an interval `[0, d]` use
/// [`one_minus_cos_over_x_sup_upper`].
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn one_minus_cos_over_x_upper(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "one_minus_cos_over_x_upper argument")?;
    Ok(bound(x, x / q_int(2), 2, true))
}

/// The bound of docs/math.md §6, `(1 − cos x)/x ≤ x/2` (the partial sum with `K = 0`),
/// exactly. Since `x/2` is increasing it also bounds `(1 − cos t)/t` for all
/// `0 ≤ t ≤ x`.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ x ≤ 4`.
pub fn one_minus_cos_over_x_upper_linear(x: &Q) -> Result<Q, ExactError> {
    check_arg(x, "one_minus_cos_over_x_upper_linear argument")?;
    Ok(x / q_int(2))
}

/// A dyadic rational just below `x* ≈ 2.33112237041442`, the maximizer of
/// `(1 − cos x)/x` on `[0, 4]`: `(⌊x*·2^48⌋ − 1)/2^48`, so `x* − X_STAR_LOWER ∈
/// [2^−48, 2^−47]`. That it lies below `x*` is checked exactly in the tests
/// (`g(X_STAR_LOWER) > 0` with `g` below).
fn x_star_lower() -> Q {
    q_ratio(656_152_614_922_087, 1 << 48)
}

/// A rational `≥ max_{0 ≤ x ≤ d} (1 − cos x)/x`, hence `≥ |cos e − 1|/|e|` for every
/// `|e| ≤ d` (the function is odd): the interval bound E1 needs for `c(e3)`
/// (docs/math.md §2).
///
/// Proof: with `f = (1 − cos x)/x`, `f' = g/x²`, `g = x sin x − (1 − cos x)`,
/// `g(0) = 0`, `g' = x cos x`. So `g` increases on `[0, π/2]` and decreases on
/// `[π/2, 3π/2] ⊃ [π/2, 4]` with `g(π) = −2`: `g` has one zero `x*` in
/// `(π/2, π)`, `f` increases on `[0, x*]` and decreases on `[x*, 4]`, and
/// `f(x*) = sin x*`. For `d ≤ X` (a rational `X < x*`, see the tests) the result is
/// [`one_minus_cos_over_x_upper`]`(d)`; for `d > X` it is `sin_upper(X) ≥ sin x*`
/// (sin decreases on `[π/2, π]` and `π/2 < X < x*`), which bounds `f` everywhere on
/// `[0, 4]`. Tight within about `5·10⁻¹⁵`.
///
/// # Errors
/// [`ExactError::OutOfRange`] unless `0 ≤ d ≤ 4`.
pub fn one_minus_cos_over_x_sup_upper(d: &Q) -> Result<Q, ExactError> {
    check_arg(d, "one_minus_cos_over_x_sup_upper argument")?;
    let x = x_star_lower();
    if *d <= x {
        Ok(bound(d, d / q_int(2), 2, true))
    } else {
        Ok(bound(&x, x.clone(), 1, true))
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::Rng;
    use super::super::{pow2, q};
    use super::*;
    use num_traits::Zero;

    /// Exact bracket [lo, hi] of a series at x with error ~2^−200: lo and hi are
    /// partial sums of opposite parity, no rounding.
    fn sandwich(x: &Q, first: Q, o: u64) -> (Q, Q) {
        (
            alternating(x, first.clone(), o, false, 200),
            alternating(x, first, o, true, 200),
        )
    }

    /// Oracle: `Σ_{k=0}^{K} (−1)^k t_k` term by term in rationals, with `t_0 = first ≥ 0` and
    /// `t_{k+1} = t_k x² / ((2k+o+1)(2k+o+2))`, stopped at the first `K` of the parity
    /// asked for (`K` even for an upper bound) whose next term is `≤ 2^−tol_bits · t_0`.
    fn alternating_rational(x: &Q, first: Q, o: u64, upper: bool, tol_bits: u32) -> Q {
        let x2 = x * x;
        let tol = &first * pow2(-i64::from(tol_bits));
        let mut term = first;
        let mut sum = Q::zero();
        let mut k: u64 = 0;
        loop {
            if k.is_multiple_of(2) {
                sum += &term;
            } else {
                sum -= &term;
            }
            let next =
                &term * &x2 / Q::from_integer(BigInt::from((2 * k + o + 1) * (2 * k + o + 2)));
            if k.is_multiple_of(2) == upper && (next <= tol || k >= MAX_TERMS) {
                return sum;
            }
            term = next;
            k += 1;
        }
    }

    fn sample_points() -> Vec<Q> {
        let mut rng = Rng(5);
        let mut xs: Vec<Q> = [0.0, 1e-300, 1e-8, 0.5, 1.0, 2.0, 2.5, 3.0, 3.1, 4.0]
            .iter()
            .map(|&v| q(v).unwrap())
            .collect();
        xs.push(pi_lower());
        xs.push(pi_upper());
        xs.push(q_ratio(1, 3));
        for _ in 0..150 {
            xs.push(q(rng.uniform(0.0, 4.0)).unwrap());
        }
        xs
    }

    type Bound = fn(&Q) -> Result<Q, ExactError>;
    /// (name, lower, upper, leading term, factorial offset, f64 reference)
    type Family = (&'static str, Bound, Bound, fn(&Q) -> Q, u64, fn(f64) -> f64);

    fn families() -> Vec<Family> {
        vec![
            ("sin", sin_lower, sin_upper, |x| x.clone(), 1, f64::sin),
            ("cos", cos_lower, cos_upper, |_| q_int(1), 0, f64::cos),
            (
                "sinc",
                sinc_lower,
                sinc_upper,
                |_| q_int(1),
                1,
                |x| {
                    if x == 0.0 {
                        1.0
                    } else {
                        x.sin() / x
                    }
                },
            ),
            (
                "1mcos/x",
                one_minus_cos_over_x_lower,
                one_minus_cos_over_x_upper,
                |x| x / q_int(2),
                2,
                |x| {
                    if x == 0.0 {
                        0.0
                    } else {
                        // 2 sin²(x/2)/x avoids the cancellation in 1 − cos x.
                        2.0 * (x / 2.0).sin().powi(2) / x
                    }
                },
            ),
        ]
    }

    #[test]
    fn bounds_are_on_the_proven_side_and_tight() {
        for (name, lower, upper, lead, o, _) in families() {
            for x in sample_points() {
                let lo = lower(&x).unwrap();
                let hi = upper(&x).unwrap();
                let (s_lo, s_hi) = sandwich(&x, lead(&x), o);
                // True value ∈ [s_lo, s_hi], width ~2^−200: a bound on the wrong
                // side (off by ≥ 2^−70 or so) would leave it.
                assert!(s_lo <= s_hi);
                assert!(lo <= s_hi, "{name} lower above the value at {x}");
                assert!(hi >= s_lo, "{name} upper below the value at {x}");
                let tol = lead(&x) * pow2(2 - i64::from(TRIG_BITS));
                assert!(
                    &s_lo - &lo <= tol && &hi - &s_hi <= tol,
                    "{name} loose at {x}"
                );
                // Rounded to short dyadics.
                for b in [&lo, &hi] {
                    assert!(
                        b.numer().magnitude().bits() <= u64::from(TRIG_BITS) + 2,
                        "{name} {x}"
                    );
                    assert_eq!(b.denom().magnitude().count_ones(), 1, "{name} {x}");
                }
            }
        }
    }

    #[test]
    fn horner_sums_equal_term_by_term_sums() {
        // Same K (the term-by-term oracle stops on the exact criterion, Horner's on
        // the f64 estimate with one bit of margin), so compare with equal K forced
        // by a margin-free tolerance where they agree, and bound the gap elsewhere.
        for x in sample_points() {
            for (o, first) in [(1, x.clone()), (0, q_int(1)), (2, &x / q_int(2))] {
                for upper in [false, true] {
                    let h = alternating(&x, first.clone(), o, upper, 70);
                    let r = alternating_rational(&x, first.clone(), o, upper, 71);
                    let r_loose = alternating_rational(&x, first.clone(), o, upper, 69);
                    // Same side: partial sums of one parity are monotone in K here
                    // (terms decrease for k ≥ 2 when x ≤ 4), so h lies between.
                    let (lo, hi) = if upper {
                        (&r, &r_loose)
                    } else {
                        (&r_loose, &r)
                    };
                    assert!(*lo <= h && h <= *hi, "x = {x}, o = {o}, upper = {upper}");
                }
            }
        }
        assert_eq!(
            alternating(&q_int(1), q_int(1), 1, false, 64),
            alternating_rational(&q_int(1), q_int(1), 1, false, 64)
        );
    }

    #[test]
    fn bounds_match_f64_functions() {
        for (name, lower, upper, _, _, f) in families() {
            for x in sample_points() {
                let v = to_f64(&x);
                let want = f(v);
                let slack =
                    4.0 * f64::EPSILON * want.abs().max(if name == "sin" { v } else { 1.0 });
                for b in [lower(&x).unwrap(), upper(&x).unwrap()] {
                    let got = to_f64(&b);
                    assert!(
                        (got - want).abs() <= slack.max(1e-300),
                        "{name}({v}) = {want}, bound {got}"
                    );
                }
            }
        }
    }

    #[test]
    fn note_bounds_are_looser_and_on_the_right_side() {
        for x in sample_points() {
            let v = to_f64(&x);
            if v < 0.1 {
                // Below, the series stop after the note's own term and the outward
                // rounding of the tight bound may cross it.
                continue;
            }
            let quad = sinc_lower_quadratic(&x).unwrap();
            assert!(quad <= sinc_lower(&x).unwrap(), "{x}");
            let lin = one_minus_cos_over_x_upper_linear(&x).unwrap();
            assert!(lin >= one_minus_cos_over_x_upper(&x).unwrap(), "{x}");
            // Against f64: the gap x⁴/120 − x⁶/5040 (resp. x³/24 − x⁵/720) is far
            // above f64 rounding for x ≥ 0.1.
            assert!(to_f64(&quad) < (v.sin() / v) - 1e-10, "{v}");
            let f = 2.0 * (v / 2.0).sin().powi(2) / v;
            assert!(to_f64(&lin) > f + 1e-8, "{v}");
        }
        // The tighter alternating bounds of the brief, exactly: at x = 3,
        // 1 − x²/6 ≤ sinc ≤ 1 − x²/6 + x⁴/120.
        let x = q_int(3);
        let s = sinc_lower(&x).unwrap();
        assert!(sinc_lower_quadratic(&x).unwrap() <= s);
        assert!(sinc_upper(&x).unwrap() <= q_int(1) - q_ratio(9, 6) + q_ratio(81, 120));
        let c = one_minus_cos_over_x_upper(&x).unwrap();
        assert!(c <= q_ratio(3, 2) - q_ratio(27, 24) + q_ratio(243, 720));
    }

    #[test]
    fn monotonicity_is_certified() {
        // On a grid of step 1/64: sin increases on [0, π/2], cos decreases on
        // [0, π], sin x/x decreases on [0, 4] — the bounds are tight enough to show it.
        let grid: Vec<Q> = (0..=256).map(|i| q_ratio(i, 64)).collect();
        for w in grid.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            assert!(
                sinc_upper(b).unwrap() < sinc_lower(a).unwrap(),
                "sinc at {a}"
            );
            if *b <= pi_lower() {
                assert!(cos_upper(b).unwrap() < cos_lower(a).unwrap(), "cos at {a}");
            }
            if b * q_int(2) <= pi_lower() {
                assert!(sin_upper(a).unwrap() < sin_lower(b).unwrap(), "sin at {a}");
            }
        }
        // h(4) = 4 cos 4 − sin 4 < −1.8, the fact behind sinc's monotonicity on [π, 4].
        let four = q_int(4);
        let h4 = &four * cos_upper(&four).unwrap() - sin_lower(&four).unwrap();
        assert!(h4 < q_ratio(-18, 10));
    }

    #[test]
    fn pythagoras_holds_between_the_bounds() {
        // On [0, π/2] sin, cos ≥ 0, so the squared bounds bracket sin² + cos² = 1.
        for x in sample_points() {
            if x.clone() * q_int(2) > pi_lower() {
                continue;
            }
            let (sl, su) = (sin_lower(&x).unwrap(), sin_upper(&x).unwrap());
            let (cl, cu) = (cos_lower(&x).unwrap(), cos_upper(&x).unwrap());
            let sl = if sl.is_negative() { Q::zero() } else { sl };
            assert!(&sl * &sl + &cl * &cl <= q_int(1), "{x}");
            assert!(&su * &su + &cu * &cu >= q_int(1), "{x}");
        }
    }

    #[test]
    fn pi_bounds_are_certified_by_the_sign_of_sin() {
        // sin > 0 on (0, π) and sin < 0 on (π, 2π); exact 200-bit partial sums of
        // the proven sides show sin(pi_lower) > 0 > sin(pi_upper): π is between.
        let lo = pi_lower();
        let hi = pi_upper();
        assert!(alternating(&lo, lo.clone(), 1, false, 200).is_positive());
        assert!(alternating(&hi, hi.clone(), 1, true, 200).is_negative());
        // And against the 36-digit expansion π = 3.14159265358979323846264338327950288…
        let digits = Q::new(
            BigInt::parse_bytes(b"314159265358979323846264338327950288", 10).unwrap(),
            BigInt::from(10).pow(35),
        );
        assert!(lo < digits && digits < hi);
        assert!(&hi - &lo <= pow2(-99));
        // f64::consts::PI is the double just below π; the next double is above.
        let pi_f64 = q(std::f64::consts::PI).unwrap();
        let next = q(f64::from_bits(std::f64::consts::PI.to_bits() + 1)).unwrap();
        assert!(pi_f64 < lo && hi < next);
        // 355/113 is a (classical) upper bound.
        assert!(q_ratio(355, 113) > hi);
    }

    #[test]
    fn sup_of_one_minus_cos_over_x() {
        // X = x_star_lower() lies below x*: g(X) = X sin X − (1 − cos X) > 0 from
        // proven lower bounds, and X > π/2. It is also close: g < 0 at X + 2^−46.
        let x = x_star_lower();
        let g_lo = &x * sin_lower(&x).unwrap() - q_int(1) + cos_lower(&x).unwrap();
        assert!(g_lo.is_positive());
        assert!(x.clone() * q_int(2) > pi_upper());
        let y = &x + pow2(-46);
        let g_hi = &y * sin_upper(&y).unwrap() - q_int(1) + cos_upper(&y).unwrap();
        assert!(g_hi.is_negative());

        let f = |v: f64| {
            if v == 0.0 {
                0.0
            } else {
                2.0 * (v / 2.0).sin().powi(2) / v
            }
        };
        let sup_true = 0.724_611_353_776_708_5_f64; // sin x*, x* = 2.331122370414422…
        for d in [0.0, 0.5, 1.5, 2.0, 2.33, 2.3311, 2.34, 2.5, 3.0, 3.1, 4.0] {
            let b = one_minus_cos_over_x_sup_upper(&q(d).unwrap()).unwrap();
            let bf = to_f64(&b);
            // Above f on a fine grid of [0, d] …
            let grid_max = (1..=4000)
                .map(|i| f(d * f64::from(i) / 4000.0))
                .fold(0.0_f64, f64::max);
            assert!(bf >= grid_max - 1e-15, "d = {d}: {bf} < {grid_max}");
            // … and tight: the true sup is f(min(d, x*)).
            let want = if d < 2.331_122_370_414_42 {
                f(d)
            } else {
                sup_true
            };
            assert!((bf - want).abs() < 1e-14, "d = {d}: {bf} vs {want}");
        }
        // Past the peak the pointwise bound at d is NOT a bound on [0, d].
        let d = q(3.0).unwrap();
        assert!(
            one_minus_cos_over_x_upper(&d).unwrap() < one_minus_cos_over_x_sup_upper(&d).unwrap()
        );
    }

    #[test]
    fn arguments_outside_the_range_are_rejected() {
        let err = sin_lower(&q_ratio(-1, 2)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "sin_lower argument = -0.5 violates the rule 0 ≤ x ≤ 4 (the range of the proven accuracy)"
        );
        assert!(cos_upper(&q_ratio(41, 10)).is_err());
        assert!(sinc_lower(&q_ratio(-1, 1_000_000)).is_err());
        assert!(one_minus_cos_over_x_sup_upper(&q_int(5)).is_err());
        assert!(sinc_lower_quadratic(&q_int(4)).is_ok());
        assert!(sinc_lower_quadratic(&(q_int(4) + pow2(-60))).is_err());
    }
}
