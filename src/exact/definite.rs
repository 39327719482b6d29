//! Exact definiteness tests and certified eigenvalue brackets.
//!
//! - Positive definiteness by the unpivoted LDLᵀ factorization: for a symmetric
//!   `M`, if the first `k` pivots are positive then pivot `k` equals
//!   `det M[0..=k] / det M[0..k]`, so all pivots are positive iff all leading
//!   principal minors are, which by Sylvester's criterion is iff `M ≻ 0`. The first
//!   non-positive pivot, if any, says which leading minor fails. The elimination
//!   runs fraction-free (Bareiss) on the integer matrix `L·M`, which yields the
//!   leading minors directly and takes no gcd inside the loop (≈ 8 µs for a 4×4 of
//!   f64 data, against ≈ 130 µs with normalized rationals).
//! - Positive semidefiniteness by LDLᵀ with symmetric (diagonal) pivoting: pick the
//!   largest remaining diagonal entry `p`; if `p > 0`, eliminate it (`M ⪰ 0` iff its
//!   Schur complement is, when the pivot is positive); if `p = 0`, `M ⪰ 0` iff the
//!   remaining block is zero (a PSD matrix with a zero diagonal entry has a zero
//!   row); a negative diagonal entry refutes. A refutation comes with a principal
//!   submatrix of `M` whose exact determinant is negative.
//! - Eigenvalue brackets by bisection on the shift `t` in the exact test
//!   "`M − tI ≻ 0`", started from Gershgorin's discs.

use super::{ExactError, QMat, Q};
use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, Zero};

/// Outcome of an exact positive-definiteness test (an outcome, not an error).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Definiteness {
    /// Every pivot of the unpivoted LDLᵀ is positive: the matrix is positive
    /// definite.
    PositiveDefinite {
        /// The smallest pivot (> 0).
        min_pivot: Q,
    },
    /// Pivot `index` (0-based) is the first that is `≤ 0`: the leading principal
    /// minor of order `index + 1` is `≤ 0`, so the matrix is not positive definite.
    NotPositiveDefinite {
        /// 0-based position of the first non-positive pivot.
        index: usize,
        /// Its value (`≤ 0`).
        pivot: Q,
    },
}

impl Definiteness {
    /// Whether the test succeeded.
    pub fn holds(&self) -> bool {
        matches!(self, Definiteness::PositiveDefinite { .. })
    }
}

/// Outcome of an exact positive-semidefiniteness test.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Semidefiniteness {
    /// The matrix is positive semidefinite.
    PositiveSemidefinite {
        /// Its rank (number of positive pivots).
        rank: usize,
    },
    /// The principal submatrix on `minor` (sorted 0-based indices) has a negative
    /// determinant, which refutes positive semidefiniteness.
    NotPositiveSemidefinite {
        /// Rows/columns of the refuting principal submatrix, sorted.
        minor: Vec<usize>,
        /// Its exact determinant (< 0).
        determinant: Q,
    },
}

impl Semidefiniteness {
    /// Whether the test succeeded.
    pub fn holds(&self) -> bool {
        matches!(self, Semidefiniteness::PositiveSemidefinite { .. })
    }
}

/// A certified bracket `lo ≤ λ ≤ hi` of an extreme eigenvalue `λ`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EigenvalueBracket {
    /// Lower end.
    pub lo: Q,
    /// Upper end.
    pub hi: Q,
}

/// Exact positive-definiteness test of a symmetric matrix by unpivoted LDLᵀ.
///
/// # Errors
/// [`ExactError::NotSquare`], [`ExactError::Empty`], or
/// [`ExactError::NotSymmetric`] naming the first asymmetric entry (symmetry is a
/// precondition, checked exactly).
pub fn check_positive_definite(m: &QMat) -> Result<Definiteness, ExactError> {
    m.require_symmetric("check_positive_definite")?;
    Ok(ldlt_unpivoted(m.rows(), m.as_slice(), false))
}

/// Exact negative-definiteness test: the positive-definiteness test of `−M`, so the
/// pivots reported are those of `−M` (`PositiveDefinite` means `M ≺ 0`).
///
/// # Errors
/// As [`check_positive_definite`].
pub fn check_negative_definite(m: &QMat) -> Result<Definiteness, ExactError> {
    m.require_symmetric("check_negative_definite")?;
    Ok(ldlt_unpivoted(m.rows(), m.as_slice(), true))
}

/// The integer matrix `L·A` (row-major, optionally negated) and `L`, the least
/// common multiple of the entries' denominators (a power of two for f64 data).
fn integer_scaled(a: &[Q], negate: bool) -> (Vec<BigInt>, BigInt) {
    // all denominators powers of two (f64 data): L is the largest, no gcd needed
    let ks: Option<Vec<u64>> = a
        .iter()
        .map(|x| super::matrix::dyadic_parts(x).map(|p| p.1))
        .collect();
    if let Some(ks) = ks {
        let k = ks.iter().copied().max().unwrap_or(0);
        let w = a
            .iter()
            .zip(&ks)
            .map(|(x, kx)| {
                let v = x.numer() << (k - kx);
                if negate {
                    -v
                } else {
                    v
                }
            })
            .collect();
        return (w, BigInt::one() << k);
    }
    let mut l = BigInt::one();
    for x in a {
        if !x.denom().is_one() {
            l = l.lcm(x.denom());
        }
    }
    let w = a
        .iter()
        .map(|x| {
            let v = x.numer() * (&l / x.denom());
            if negate {
                -v
            } else {
                v
            }
        })
        .collect();
    (w, l)
}

/// Unpivoted LDLᵀ of the symmetric row-major `n × n` matrix `a` (or `−a`), done
/// fraction-free (Bareiss) on `N = L·a` with integer `L > 0`, so that no gcd is
/// ever taken inside the elimination.
///
/// After step `k` the diagonal entry `N[k][k]` is the leading principal minor
/// `D_{k+1}(N)` (Bareiss' identity; the division by the previous minor is exact),
/// so the LDLᵀ pivot of `a` is `d_k = D_{k+1}(N) / (D_k(N) · L)`, positive iff
/// `D_{k+1}(N) > 0` once the earlier ones are.
fn ldlt_unpivoted(n: usize, a: &[Q], negate: bool) -> Definiteness {
    let (mut w, l) = integer_scaled(a, negate);
    // minors[k] = D_k(N), D_0 = 1.
    let mut minors: Vec<BigInt> = Vec::with_capacity(n + 1);
    minors.push(BigInt::one());
    for k in 0..n {
        let p = w[k * n + k].clone();
        if !p.is_positive() {
            return Definiteness::NotPositiveDefinite {
                index: k,
                pivot: Q::new(p, &minors[k] * &l),
            };
        }
        let prev = &minors[k];
        for i in k + 1..n {
            for j in k + 1..=i {
                let t = &p * &w[i * n + j] - &w[i * n + k] * &w[j * n + k];
                debug_assert!((&t % prev).is_zero(), "Bareiss division must be exact");
                w[i * n + j] = t / prev;
            }
        }
        minors.push(p);
    }
    // Smallest d_k = D_{k+1} / (D_k L) by cross-multiplication (all D_k > 0).
    let mut best = 0;
    for k in 1..n {
        if &minors[k + 1] * &minors[best] < &minors[best + 1] * &minors[k] {
            best = k;
        }
    }
    Definiteness::PositiveDefinite {
        min_pivot: Q::new(minors[best + 1].clone(), &minors[best] * &l),
    }
}

/// Exact positive-semidefiniteness test by LDLᵀ with symmetric pivoting; a failure
/// carries a principal minor that is exactly negative.
///
/// # Errors
/// As [`check_positive_definite`].
pub fn check_positive_semidefinite(m: &QMat) -> Result<Semidefiniteness, ExactError> {
    m.require_symmetric("check_positive_semidefinite")?;
    Ok(psd_pivoted(m.rows(), m.as_slice().to_vec()))
}

/// Exact negative-semidefiniteness test: the PSD test of `−M` (a refuting minor
/// is a principal minor of `−M`).
///
/// # Errors
/// As [`check_positive_definite`].
pub fn check_negative_semidefinite(m: &QMat) -> Result<Semidefiniteness, ExactError> {
    m.require_symmetric("check_negative_semidefinite")?;
    Ok(psd_pivoted(m.rows(), m.neg().as_slice().to_vec()))
}

fn psd_pivoted(n: usize, mut a: Vec<Q>) -> Semidefiniteness {
    let mut active: Vec<usize> = (0..n).collect();
    let mut chosen: Vec<usize> = Vec::with_capacity(n);
    // Product of the pivots so far = det of the principal submatrix on `chosen`.
    let mut det_chosen = Q::from_integer(1.into());
    let refute = |mut minor: Vec<usize>, determinant: Q| {
        minor.sort_unstable();
        Semidefiniteness::NotPositiveSemidefinite { minor, determinant }
    };
    while !active.is_empty() {
        // A negative diagonal entry d of the Schur complement: det M[chosen ∪ {i}]
        // = det M[chosen] · d < 0.
        if let Some(&i) = active.iter().find(|&&i| a[i * n + i].is_negative()) {
            let mut minor = chosen.clone();
            minor.push(i);
            return refute(minor, &det_chosen * &a[i * n + i]);
        }
        let (pos, &r) = active
            .iter()
            .enumerate()
            .max_by(|(_, &i), (_, &j)| a[i * n + i].cmp(&a[j * n + j]))
            .unwrap_or((0, &0));
        let pivot = a[r * n + r].clone();
        if pivot.is_zero() {
            // All remaining diagonal entries are 0: PSD iff the block is 0. A nonzero
            // a_ij gives the 2×2 minor −a_ij² < 0 of the Schur complement.
            for (x, &i) in active.iter().enumerate() {
                for &j in &active[x + 1..] {
                    let aij = &a[i * n + j];
                    if !aij.is_zero() {
                        let mut minor = chosen.clone();
                        minor.extend([i, j]);
                        return refute(minor, -(&det_chosen * aij * aij));
                    }
                }
            }
            return Semidefiniteness::PositiveSemidefinite { rank: chosen.len() };
        }
        active.swap_remove(pos);
        for &i in &active {
            if a[i * n + r].is_zero() {
                continue;
            }
            let l = &a[i * n + r] / &pivot;
            for &j in &active {
                if !a[r * n + j].is_zero() {
                    let t = &l * &a[r * n + j];
                    a[i * n + j] -= t;
                }
            }
        }
        det_chosen *= &pivot;
        chosen.push(r);
    }
    Semidefiniteness::PositiveSemidefinite { rank: chosen.len() }
}

/// A certified bracket of the smallest eigenvalue of a symmetric matrix `M`, found
/// without any floating-point eigen-solver.
///
/// Guarantees: `M − lo·I ⪰ 0` and `M − hi·I` is not positive definite, hence
/// `lo ≤ λ_min(M) ≤ hi`. The start is Gershgorin's bracket
/// `lo = minᵢ (mᵢᵢ − Σ_{j≠i} |mᵢⱼ|)`, `hi = minᵢ mᵢᵢ`; each of the `steps` bisection
/// steps halves it by one exact [`check_positive_definite`] of `M − t·I`, so the
/// width is at most `(hi − lo)/2^steps` of the initial one (the bracket stops
/// early only when it is a single point). So `hi < 0` proves `M` is not PSD, and
/// `lo > 0` proves `M ≻ 0`.
///
/// # Errors
/// As [`check_positive_definite`].
pub fn min_eigenvalue_bracket(m: &QMat, steps: u32) -> Result<EigenvalueBracket, ExactError> {
    m.require_symmetric("min_eigenvalue_bracket")?;
    let n = m.rows();
    let mut lo: Option<Q> = None;
    let mut hi: Option<Q> = None;
    for i in 0..n {
        let d = m.get(i, i);
        let radius: Q = (0..n)
            .filter(|&j| j != i)
            .map(|j| m.get(i, j).abs())
            .fold(Q::zero(), |s, x| s + x);
        let g = d - radius;
        if lo.as_ref().is_none_or(|l| g < *l) {
            lo = Some(g);
        }
        if hi.as_ref().is_none_or(|h| d < h) {
            hi = Some(d.clone());
        }
    }
    let (mut lo, mut hi) = (lo.unwrap_or_else(Q::zero), hi.unwrap_or_else(Q::zero));
    let two = Q::from_integer(2.into());
    for _ in 0..steps {
        if lo == hi {
            break;
        }
        let mid = (&lo + &hi) / &two;
        let shifted = m.shift_diagonal(&-&mid)?;
        if ldlt_unpivoted(n, shifted.as_slice(), false).holds() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(EigenvalueBracket { lo, hi })
}

/// A certified bracket of the largest eigenvalue of a symmetric matrix `M`:
/// `hi·I − M ⪰ 0` and `lo·I − M` is not positive definite, hence
/// `lo ≤ λ_max(M) ≤ hi` (the [`min_eigenvalue_bracket`] of `−M`, negated). So
/// `lo > 0` proves that `M ⪯ 0` fails, by at least `lo`.
///
/// # Errors
/// As [`check_positive_definite`].
pub fn max_eigenvalue_bracket(m: &QMat, steps: u32) -> Result<EigenvalueBracket, ExactError> {
    m.require_symmetric("max_eigenvalue_bracket")?;
    let b = min_eigenvalue_bracket(&m.neg(), steps)?;
    Ok(EigenvalueBracket {
        lo: -b.hi,
        hi: -b.lo,
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::Rng;
    use super::super::{pow2, q, q_int, q_ratio, to_f64};
    use super::*;
    use nalgebra::Matrix4;

    /// Oracle: PSD iff every principal minor (all 2^n − 1 of them) is ≥ 0.
    fn psd_by_minors(m: &QMat) -> bool {
        let n = m.rows();
        (1u32..(1 << n)).all(|mask| {
            let idx: Vec<usize> = (0..n).filter(|&i| mask & (1 << i) != 0).collect();
            !m.principal_submatrix(&idx)
                .determinant()
                .unwrap()
                .is_negative()
        })
    }

    /// Oracle: PD iff every leading principal minor is > 0 (Sylvester).
    fn pd_by_leading_minors(m: &QMat) -> bool {
        let n = m.rows();
        (1..=n).all(|k| {
            let idx: Vec<usize> = (0..k).collect();
            m.principal_submatrix(&idx)
                .determinant()
                .unwrap()
                .is_positive()
        })
    }

    /// Oracle: the textbook unpivoted LDLᵀ in rationals (lower triangle).
    fn ldlt_rational(n: usize, mut a: Vec<Q>) -> Definiteness {
        let mut min_pivot: Option<Q> = None;
        for k in 0..n {
            let pivot = a[k * n + k].clone();
            if !pivot.is_positive() {
                return Definiteness::NotPositiveDefinite { index: k, pivot };
            }
            for i in k + 1..n {
                if a[i * n + k].is_zero() {
                    continue;
                }
                let l = &a[i * n + k] / &pivot;
                // Schur complement, lower triangle: a_ij −= a_ik a_jk / p  (j ≤ i).
                for j in k + 1..=i {
                    if !a[j * n + k].is_zero() {
                        let t = &l * &a[j * n + k];
                        a[i * n + j] -= t;
                    }
                }
            }
            if min_pivot.as_ref().is_none_or(|mp| pivot < *mp) {
                min_pivot = Some(pivot);
            }
        }
        // n ≥ 1 is guaranteed by the callers, so a pivot was recorded.
        Definiteness::PositiveDefinite {
            min_pivot: min_pivot.unwrap_or_else(Q::zero),
        }
    }

    fn f64_cholesky_ok(a: &Matrix4<f64>) -> bool {
        a.cholesky().is_some()
    }

    /// R D Rᵀ for a rational R with non-trivial entries and the chosen diagonal D.
    fn rdrt(d: [Q; 4]) -> QMat {
        let r = QMat::from_vec(
            4,
            4,
            [[3, 1, -2, 1], [1, 4, 1, -1], [-1, 2, 5, 2], [2, -1, 1, 3]]
                .iter()
                .flatten()
                .map(|&x| q_ratio(x, 3))
                .collect(),
        )
        .unwrap();
        r.mul(&QMat::diagonal(&d))
            .unwrap()
            .mul(&r.transpose())
            .unwrap()
    }

    #[test]
    fn rejects_non_symmetric_and_rectangular() {
        let m = QMat::from_f64_rows(&[[1.0, 2.0, 0.0], [2.0, 1.0, 3.0], [0.0, 3.5, 1.0]]).unwrap();
        let err = check_positive_definite(&m).unwrap_err();
        assert_eq!(err, ExactError::NotSymmetric { row: 1, col: 2 });
        assert_eq!(
            err.to_string(),
            "matrix is not symmetric: entry (1, 2) differs from entry (2, 1); \
             definiteness is only defined here for exactly symmetric matrices"
        );
        assert!(check_positive_semidefinite(&m).is_err());
        assert!(min_eigenvalue_bracket(&m, 10).is_err());
        assert!(matches!(
            check_negative_definite(&QMat::zeros(2, 3)),
            Err(ExactError::NotSquare { .. })
        ));
        assert!(matches!(
            check_positive_definite(&QMat::zeros(0, 0)),
            Err(ExactError::Empty { .. })
        ));
    }

    #[test]
    fn pivots_are_ratios_of_leading_minors() {
        // [[4, 2], [2, 3]]: pivots 4 and 3 − 1 = 2.
        let m = QMat::from_f64_rows(&[[4.0, 2.0], [2.0, 3.0]]).unwrap();
        assert_eq!(
            check_positive_definite(&m).unwrap(),
            Definiteness::PositiveDefinite {
                min_pivot: q_int(2)
            }
        );
        // [[1, 2], [2, 1]]: second pivot 1 − 4 = −3 at index 1.
        let m = QMat::from_f64_rows(&[[1.0, 2.0], [2.0, 1.0]]).unwrap();
        assert_eq!(
            check_positive_definite(&m).unwrap(),
            Definiteness::NotPositiveDefinite {
                index: 1,
                pivot: q_int(-3)
            }
        );
        // R D Rᵀ with positive D: PD, and negated it is ND.
        let d = [q_int(1), q_int(2), q_ratio(1, 7), q_int(5)];
        let a = rdrt(d.clone());
        let got = check_positive_definite(&a).unwrap();
        assert!(got.holds());
        assert_eq!(got, ldlt_rational(4, a.as_slice().to_vec()));
        // With R = identity the pivots are D itself: min pivot 1/7.
        assert_eq!(
            check_positive_definite(&QMat::diagonal(&d)).unwrap(),
            Definiteness::PositiveDefinite {
                min_pivot: q_ratio(1, 7)
            }
        );
        assert!(check_negative_definite(&a.neg()).unwrap().holds());
        assert!(!check_negative_definite(&a).unwrap().holds());
    }

    #[test]
    fn singular_psd_is_psd_but_not_pd() {
        let a = rdrt([q_int(1), q_int(2), q_int(3), Q::zero()]);
        assert_eq!(a.determinant().unwrap(), Q::zero());
        match check_positive_definite(&a).unwrap() {
            Definiteness::NotPositiveDefinite { index, pivot } => {
                assert_eq!(index, 3);
                assert_eq!(pivot, Q::zero());
            }
            other => panic!("singular matrix declared PD: {other:?}"),
        }
        assert_eq!(
            check_positive_semidefinite(&a).unwrap(),
            Semidefiniteness::PositiveSemidefinite { rank: 3 }
        );
        assert!(psd_by_minors(&a));
        // λ_min = 0 exactly: the bracket must contain 0 and be tight.
        let b = min_eigenvalue_bracket(&a, 80).unwrap();
        assert!(b.lo <= Q::zero() && Q::zero() <= b.hi, "{b:?}");
        assert!(&b.hi - &b.lo < pow2(-60));
        // The zero matrix and a rank-1 matrix.
        assert_eq!(
            check_positive_semidefinite(&QMat::zeros(3, 3)).unwrap(),
            Semidefiniteness::PositiveSemidefinite { rank: 0 }
        );
        let v = QMat::column(&[q_int(1), q_int(-2), q_ratio(1, 2)]);
        let rank1 = v.mul(&v.transpose()).unwrap();
        assert_eq!(
            check_positive_semidefinite(&rank1).unwrap(),
            Semidefiniteness::PositiveSemidefinite { rank: 1 }
        );
    }

    #[test]
    fn tiny_negative_eigenvalue_is_caught_exactly() {
        let eps = q_ratio(1, 100_000_000_000_000); // D₄ = ∓1e-14: λ_min ≈ ∓3.8e-16
        let bad = rdrt([q_int(1), q_int(2), q_int(3), -eps.clone()]);
        let good = rdrt([q_int(1), q_int(2), q_int(3), eps.clone()]);
        assert!(!check_positive_definite(&bad).unwrap().holds());
        assert!(check_positive_definite(&good).unwrap().holds());
        let witness = check_positive_semidefinite(&bad).unwrap();
        match &witness {
            Semidefiniteness::NotPositiveSemidefinite { minor, determinant } => {
                assert!(determinant.is_negative());
                assert_eq!(
                    bad.principal_submatrix(minor).determinant().unwrap(),
                    *determinant
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(check_positive_semidefinite(&good).unwrap().holds());
        // The bracket certifies the sign of λ_min of both twins.
        let b = min_eigenvalue_bracket(&bad, 120).unwrap();
        assert!(
            b.hi.is_negative(),
            "{:e} {:e}",
            to_f64(&b.lo),
            to_f64(&b.hi)
        );
        let g = min_eigenvalue_bracket(&good, 120).unwrap();
        assert!(
            g.lo.is_positive(),
            "{:e} {:e}",
            to_f64(&g.lo),
            to_f64(&g.hi)
        );
        // At the scale of f64 rounding the f64 pipeline (round the entries, then
        // Cholesky) gets the exact matrix's verdict wrong; the exact test never
        // does. D₄ = ±k·10⁻¹⁷ gives λ_min ≈ ±0.38·k·10⁻¹⁸ (exactly bracketed).
        let as_f64 = |m: &QMat| Matrix4::from_row_slice(&m.to_f64_vec());
        let mut f64_wrong = 0;
        for k in [1, 10, 30, 100, 300, 1000, 3000] {
            for sign in [-1, 1] {
                let d4 = q_ratio(sign * k, 100_000_000_000_000_000);
                let m = rdrt([q_int(1), q_int(2), q_int(3), d4]);
                let exact = check_positive_definite(&m).unwrap().holds();
                assert_eq!(exact, sign > 0, "k = {k}");
                let b = min_eigenvalue_bracket(&m, 120).unwrap();
                assert!(if sign > 0 {
                    b.lo.is_positive()
                } else {
                    b.hi.is_negative()
                });
                if f64_cholesky_ok(&as_f64(&m)) != exact {
                    f64_wrong += 1;
                }
            }
        }
        // Deterministic IEEE arithmetic: 6 of these 14 f64 verdicts are wrong (e.g.
        // k = 1, sign −1, declared PD).
        assert!(f64_wrong >= 3, "{f64_wrong}");
    }

    #[test]
    fn agrees_with_f64_on_well_separated_random_matrices() {
        let mut rng = Rng(42);
        let (mut pd, mut not_pd) = (0, 0);
        for _ in 0..400 {
            let mut a = Matrix4::<f64>::zeros();
            for i in 0..4 {
                for j in 0..=i {
                    let x = rng.uniform(-2.0, 2.0);
                    a[(i, j)] = x;
                    a[(j, i)] = x;
                }
                a[(i, i)] += rng.uniform(0.0, 8.0);
            }
            let lam = a.symmetric_eigen().eigenvalues.min();
            if lam.abs() < 1e-3 {
                continue;
            }
            let m = QMat::from_f64_slice(4, 4, a.as_slice()).unwrap(); // symmetric, so order is moot
            let exact = check_positive_definite(&m).unwrap();
            assert_eq!(exact, ldlt_rational(4, m.as_slice().to_vec()));
            assert_eq!(exact.holds(), f64_cholesky_ok(&a), "{a}");
            assert_eq!(exact.holds(), lam > 0.0);
            assert_eq!(exact.holds(), pd_by_leading_minors(&m));
            let semi = check_positive_semidefinite(&m).unwrap();
            assert_eq!(semi.holds(), psd_by_minors(&m));
            assert_eq!(semi.holds(), exact.holds()); // λ_min is far from 0
            if let Semidefiniteness::NotPositiveSemidefinite { minor, determinant } = &semi {
                assert!(determinant.is_negative());
                assert_eq!(
                    m.principal_submatrix(minor).determinant().unwrap(),
                    *determinant
                );
            }
            // The certified bracket contains the f64 eigenvalue (up to its error).
            let b = min_eigenvalue_bracket(&m, 50).unwrap();
            let (lo, hi) = (to_f64(&b.lo), to_f64(&b.hi));
            assert!(lo - 1e-12 <= lam && lam <= hi + 1e-12, "{lo} {lam} {hi}");
            assert!(hi - lo < 1e-12);
            let lam_max = a.symmetric_eigen().eigenvalues.max();
            let bm = max_eigenvalue_bracket(&m, 50).unwrap();
            assert!(to_f64(&bm.lo) - 1e-12 <= lam_max && lam_max <= to_f64(&bm.hi) + 1e-12);
            if exact.holds() {
                pd += 1;
            } else {
                not_pd += 1;
            }
        }
        assert!(pd > 50 && not_pd > 50, "{pd} PD, {not_pd} not PD");
    }

    #[test]
    fn psd_pivoting_matches_minor_enumeration_on_degenerate_matrices() {
        // Small integer entries make zero pivots and rank deficiency common.
        let mut rng = Rng(7);
        let mut seen = [0usize; 2];
        for _ in 0..600 {
            let n = 1 + (rng.next_u64() % 4) as usize;
            let k = 1 + (rng.next_u64() % 3) as usize;
            let b = QMat::from_fn(n, k, |_, _| q_int((rng.next_u64() % 5) as i64 - 2));
            let mut m = b.mul(&b.transpose()).unwrap();
            if rng.next_u64().is_multiple_of(2) {
                // Perturb one symmetric pair, often breaking semidefiniteness.
                let (i, j) = (
                    (rng.next_u64() % n as u64) as usize,
                    (rng.next_u64() % n as u64) as usize,
                );
                let d = q_int((rng.next_u64() % 3) as i64 - 1);
                let v = m.get(i, j) + &d;
                m.set(i, j, v.clone());
                m.set(j, i, v);
            }
            // Fraction-free LDLᵀ = textbook rational LDLᵀ, pivot values included.
            let pd = check_positive_definite(&m).unwrap();
            assert_eq!(pd, ldlt_rational(n, m.as_slice().to_vec()));
            assert_eq!(pd.holds(), pd_by_leading_minors(&m));
            let nd = check_negative_definite(&m).unwrap();
            assert_eq!(nd, ldlt_rational(n, m.neg().as_slice().to_vec()));
            let got = check_positive_semidefinite(&m).unwrap();
            assert_eq!(got.holds(), psd_by_minors(&m), "{m:?}");
            seen[usize::from(got.holds())] += 1;
            match got {
                Semidefiniteness::NotPositiveSemidefinite { minor, determinant } => {
                    assert!(determinant.is_negative());
                    assert_eq!(
                        m.principal_submatrix(&minor).determinant().unwrap(),
                        determinant
                    );
                }
                Semidefiniteness::PositiveSemidefinite { rank } => {
                    // rank = n − dim ker; compare with the determinant test for full rank.
                    assert_eq!(rank == n, !m.determinant().unwrap().is_zero());
                }
            }
            let neg = check_negative_semidefinite(&m.neg()).unwrap();
            assert_eq!(neg.holds(), psd_by_minors(&m));
        }
        assert!(seen[0] > 50 && seen[1] > 50, "{seen:?}");
    }

    #[test]
    fn bracket_uses_exact_dyadic_inputs() {
        // diag(0.1, 3) in f64: λ_min is the double nearest 0.1, exactly.
        let m = QMat::from_f64_rows(&[[0.1, 0.0], [0.0, 3.0]]).unwrap();
        let b = min_eigenvalue_bracket(&m, 200).unwrap();
        let tenth = q(0.1).unwrap();
        assert!(b.lo <= tenth && tenth <= b.hi);
        // Gershgorin is exact for a diagonal matrix: lo = hi from the start.
        assert_eq!(b.lo, b.hi);
        let m = QMat::from_f64_rows(&[[2.0, 1.0], [1.0, 2.0]]).unwrap(); // eigenvalues 1, 3
        let b = min_eigenvalue_bracket(&m, 60).unwrap();
        assert!(b.lo <= q_int(1) && q_int(1) <= b.hi && &b.hi - &b.lo <= pow2(-59));
        let b = max_eigenvalue_bracket(&m, 60).unwrap();
        assert!(b.lo <= q_int(3) && q_int(3) <= b.hi && &b.hi - &b.lo <= pow2(-59));
    }
}
