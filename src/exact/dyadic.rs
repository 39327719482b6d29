//! [`Dyadic`]: exact arithmetic on numbers `m · 2^e`, the values of f64 data and of their
//! sums, differences and products, without the gcd that normalized rationals take at every
//! operation.
//!
//! Every finite `f64` is dyadic and so is every ring expression in them; the E0 vertex
//! matrices and the derived numbers of a Lemma 1 certificate are such expressions. Computing
//! them as [`Q`] costs a gcd of multi-limb integers per operation (binary gcd, quadratic in
//! the bit length); as [`Dyadic`] a product is one integer product and a sum one shift and
//! one integer sum. [`Dyadic::to_q`] gives the same reduced fraction as the rational
//! computation (tested), so a verifier using it decides exactly the same claims.

use num_bigint::BigInt;
use num_traits::{One, Zero};

use super::{ExactError, Q};

/// The exact number `m · 2^e` (not normalized: `m` may be even; compare through
/// [`Dyadic::to_q`]).
#[derive(Debug, Clone)]
pub struct Dyadic {
    m: BigInt,
    e: i64,
}

impl Dyadic {
    /// The exact value of a finite `f64`.
    ///
    /// # Errors
    /// [`ExactError::NotFinite`] for NaN and ±∞.
    pub fn from_f64(x: f64) -> Result<Dyadic, ExactError> {
        if !x.is_finite() {
            return Err(ExactError::NotFinite { value: x });
        }
        let bits = x.to_bits();
        let biased = ((bits >> 52) & 0x7ff) as i64;
        let frac = bits & ((1u64 << 52) - 1);
        let (m, e) = if biased == 0 {
            (frac, -1074)
        } else {
            (frac | (1u64 << 52), biased - 1075)
        };
        let m = BigInt::from(m);
        Ok(Dyadic {
            m: if bits >> 63 == 1 { -m } else { m },
            e,
        })
    }

    /// The integer `n`.
    pub fn from_integer(n: i64) -> Dyadic {
        Dyadic {
            m: BigInt::from(n),
            e: 0,
        }
    }

    /// The value as a rational in lowest terms (the common factors of `m / 2^−e` are the
    /// trailing zero bits of `m`, so no gcd is taken).
    pub fn to_q(&self) -> Q {
        if self.m.is_zero() {
            return Q::zero();
        }
        let tz = self.m.trailing_zeros().unwrap_or(0);
        let e = self.e + tz as i64;
        let n = &self.m >> tz;
        if e >= 0 {
            Q::from_integer(n << e.unsigned_abs())
        } else {
            Q::new_raw(n, BigInt::one() << e.unsigned_abs())
        }
    }
}

impl std::ops::Add for Dyadic {
    type Output = Dyadic;
    fn add(self, o: Dyadic) -> Dyadic {
        if self.m.is_zero() {
            return o;
        }
        if o.m.is_zero() {
            return self;
        }
        let e = self.e.min(o.e);
        Dyadic {
            m: (self.m << (self.e - e).unsigned_abs()) + (o.m << (o.e - e).unsigned_abs()),
            e,
        }
    }
}

impl std::ops::Neg for Dyadic {
    type Output = Dyadic;
    fn neg(self) -> Dyadic {
        Dyadic {
            m: -self.m,
            e: self.e,
        }
    }
}

impl std::ops::Sub for Dyadic {
    type Output = Dyadic;
    fn sub(self, o: Dyadic) -> Dyadic {
        self + (-o)
    }
}

impl std::ops::Mul for Dyadic {
    type Output = Dyadic;
    fn mul(self, o: Dyadic) -> Dyadic {
        Dyadic {
            m: self.m * o.m,
            e: self.e + o.e,
        }
    }
}

impl<'a> std::ops::Mul<&'a Dyadic> for &'a Dyadic {
    type Output = Dyadic;
    fn mul(self, o: &Dyadic) -> Dyadic {
        Dyadic {
            m: &self.m * &o.m,
            e: self.e + o.e,
        }
    }
}

impl crate::model::Field for Dyadic {
    fn zero() -> Self {
        Dyadic::from_integer(0)
    }
    fn one() -> Self {
        Dyadic::from_integer(1)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{q, tests::Rng};
    use super::*;

    fn same(a: &Q, b: &Q) {
        assert_eq!((a.numer(), a.denom()), (b.numer(), b.denom()));
    }

    /// Ring expressions in f64 data give the same reduced fractions as in `Q`, including
    /// cancellation to zero and to integers, subnormals and huge values.
    #[test]
    fn ring_operations_equal_rational_arithmetic() {
        let mut rng = Rng(3);
        let pick = |rng: &mut Rng| match rng.next_u64() % 7 {
            0 => 0.0,
            1 => -0.0,
            2 => (rng.next_u64() % 7) as f64 - 3.0,
            3 => rng.uniform(-1.0, 1.0) * 1e-310,
            4 => rng.uniform(-1.0, 1.0) * 1e200,
            _ => rng.uniform(-50.0, 50.0),
        };
        for _ in 0..3000 {
            let (x, y, z) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
            let (dx, dy, dz) = (
                Dyadic::from_f64(x).unwrap(),
                Dyadic::from_f64(y).unwrap(),
                Dyadic::from_f64(z).unwrap(),
            );
            let (qx, qy, qz) = (q(x).unwrap(), q(y).unwrap(), q(z).unwrap());
            same(&dx.to_q(), &qx);
            same(
                &(dx.clone() * dy.clone() - dz.clone()).to_q(),
                &(&qx * &qy - &qz),
            );
            same(
                &(-(dx.clone() + dy.clone()) * dz.clone()).to_q(),
                &(-(&qx + &qy) * &qz),
            );
            same(&(&dx * &dx).to_q(), &(&qx * &qx));
            same(&(dx.clone() - dx.clone()).to_q(), &Q::zero());
        }
        assert!(Dyadic::from_f64(f64::NAN).is_err());
    }
}
