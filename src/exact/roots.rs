//! Square roots rounded in a chosen direction.
//!
//! For `x = n/d > 0` pick `k` with `x·4^k ≈ 4^SQRT_BITS`, take the integer square
//! root `s` of `⌊x·4^k⌋` (or the ceiling square root of `⌈x·4^k⌉`) and return
//! `s / 2^k`. Since `s² ≤ ⌊x·4^k⌋ ≤ x·4^k` (resp. `s² ≥ ⌈x·4^k⌉ ≥ x·4^k`) the
//! result is on the stated side of `√x` by construction, with no floating point.

use super::{pow2, to_f64, ExactError, Q};
use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{Signed, Zero};

/// Significant bits of the results of [`sqrt_lower`] and [`sqrt_upper`]: their
/// relative error is below `2^(2 − SQRT_BITS)` (≈ 2·10⁻¹⁹).
pub const SQRT_BITS: u32 = 64;

fn sqrt_directed(x: &Q, up: bool, what: &'static str) -> Result<Q, ExactError> {
    if x.is_negative() {
        return Err(ExactError::OutOfRange {
            what,
            value: to_f64(x),
            rule: "x ≥ 0",
        });
    }
    if x.is_zero() {
        return Ok(Q::zero());
    }
    let n = x.numer().magnitude();
    let d = x.denom().magnitude();
    // log2 x ∈ [e − 1, e + 1) with e = bits(n) − bits(d); k = SQRT_BITS − ⌊e/2⌋
    // makes x·4^k ≥ 4^(SQRT_BITS − 1), so s ≥ 2^(SQRT_BITS − 1).
    let e = n.bits() as i64 - d.bits() as i64;
    let k = i64::from(SQRT_BITS) - e.div_euclid(2);
    let two_k = 2 * k.unsigned_abs();
    let (num, den) = if k >= 0 {
        (n << two_k, d.clone())
    } else {
        (n.clone(), d << two_k)
    };
    let (t, r) = num.div_rem(&den);
    let s = if up {
        let t = if r.is_zero() { t } else { t + 1u32 };
        let s = t.sqrt();
        if &s * &s < t {
            s + 1u32
        } else {
            s
        }
    } else {
        t.sqrt()
    };
    Ok(Q::from_integer(BigInt::from(s)) * pow2(-k))
}

/// A dyadic rational `r ≥ 0` with `r² ≤ x`, within relative error `2^(2 − SQRT_BITS)`
/// of `√x` (exactly `√x` when that is a dyadic rational of at most `SQRT_BITS`
/// bits, e.g. `sqrt_lower(9/4) = 3/2`).
///
/// # Errors
/// [`ExactError::OutOfRange`] for `x < 0`.
pub fn sqrt_lower(x: &Q) -> Result<Q, ExactError> {
    sqrt_directed(x, false, "sqrt_lower argument")
}

/// A dyadic rational `r ≥ 0` with `r² ≥ x`, within relative error `2^(2 − SQRT_BITS)`
/// of `√x`.
///
/// # Errors
/// [`ExactError::OutOfRange`] for `x < 0`.
pub fn sqrt_upper(x: &Q) -> Result<Q, ExactError> {
    sqrt_directed(x, true, "sqrt_upper argument")
}

#[cfg(test)]
mod tests {
    use super::super::tests::Rng;
    use super::super::{q, q_int, q_ratio};
    use super::*;

    #[test]
    fn bounds_are_on_the_right_side_and_tight() {
        let mut rng = Rng(11);
        let mut xs: Vec<Q> = vec![q_ratio(1, 3), q_int(2), q_ratio(10_i64.pow(17) + 1, 7)];
        for _ in 0..500 {
            let v = rng.uniform(0.0, 1.0) * 2f64.powi((rng.next_u64() % 400) as i32 - 200);
            xs.push(q(v).unwrap());
        }
        let tol = pow2(2 - i64::from(SQRT_BITS));
        for x in xs {
            let lo = sqrt_lower(&x).unwrap();
            let hi = sqrt_upper(&x).unwrap();
            assert!(&lo * &lo <= x, "{x}");
            assert!(&hi * &hi >= x, "{x}");
            assert!(lo <= hi);
            // (hi − lo)/lo ≤ tol, and each is within tol of √x since √x ∈ [lo, hi].
            assert!(&hi - &lo <= &lo * &tol, "{x}");
            // Cross-check against f64 (only as a sanity check of the magnitude).
            let f = to_f64(&x).sqrt();
            assert!((to_f64(&lo) - f).abs() <= 4.0 * f64::EPSILON * f, "{x}");
            // Dyadic results keep denominators small.
            assert_eq!(lo.denom().magnitude().count_ones(), 1);
        }
    }

    #[test]
    fn exact_squares_and_edges() {
        assert_eq!(sqrt_lower(&q_ratio(9, 4)).unwrap(), q_ratio(3, 2));
        assert_eq!(sqrt_upper(&q_ratio(9, 4)).unwrap(), q_ratio(3, 2));
        assert_eq!(sqrt_upper(&q_int(1 << 40)).unwrap(), q_int(1 << 20));
        assert_eq!(sqrt_lower(&Q::zero()).unwrap(), Q::zero());
        let two = q_int(2);
        assert!(sqrt_lower(&two).unwrap() < sqrt_upper(&two).unwrap());
        let err = sqrt_upper(&q_ratio(-1, 2)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "sqrt_upper argument = -0.5 violates the rule x ≥ 0"
        );
        // Huge and tiny arguments.
        let big = pow2(3001);
        let lo = sqrt_lower(&big).unwrap();
        assert!(&lo * &lo <= big && lo > pow2(1500));
        let tiny = pow2(-3001);
        let hi = sqrt_upper(&tiny).unwrap();
        assert!(&hi * &hi >= tiny && hi < pow2(-1500));
    }
}
