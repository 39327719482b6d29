//! [`QMat`]: a small dense rational matrix with exact operations.

use super::{q, ExactError, Q};
use num_bigint::BigInt;
use num_traits::{One, Zero};

/// `(n, k)` with `x = n / 2^k` when the denominator of `x` (in lowest terms) is a power of
/// two, as for every value that came from an `f64` and every sum or product of such values.
pub(crate) fn dyadic_parts(x: &Q) -> Option<(&BigInt, u64)> {
    let d = x.denom();
    let k = d.bits().checked_sub(1)?;
    (d.trailing_zeros() == Some(k)).then_some((x.numer(), k))
}

/// The rational `n / 2^k` in lowest terms, built without a gcd: the common factors of a
/// dyadic fraction are the numerator's trailing zero bits.
pub(crate) fn from_dyadic(n: BigInt, k: u64) -> Q {
    if n.is_zero() {
        return Q::zero();
    }
    let s = n.trailing_zeros().unwrap_or(0).min(k);
    let n = n >> s;
    if s == k {
        Q::from_integer(n)
    } else {
        Q::new_raw(n, BigInt::one() << (k - s))
    }
}

/// The entries of every matrix as integers over one common power of two: `(N, k)` with
/// `m_i = N_i / 2^k` for the entries of all the `mats` in order, or `None` when some
/// entry is not dyadic. Exact products and sums of these integers need no gcd, which
/// normalized rational arithmetic takes at every operation (≈ 40× slower on 3×3 products
/// of f64 data).
fn common_dyadic(mats: &[&QMat]) -> Option<(Vec<BigInt>, u64)> {
    let mut k = 0;
    for m in mats {
        for x in &m.data {
            k = k.max(dyadic_parts(x)?.1);
        }
    }
    let ints = mats
        .iter()
        .flat_map(|m| m.data.iter())
        .map(|x| {
            let (n, kx) = dyadic_parts(x).expect("checked above");
            n << (k - kx)
        })
        .collect();
    Some((ints, k))
}

/// A dense `rows × cols` matrix of exact rationals, stored row-major.
///
/// Meant for the 3×3 and 4×4 matrices of certificate checks: every operation is
/// exact, shapes are checked and a mismatch is an [`ExactError`], never a panic.
/// Element access by index (`get`, `set`, `m[(i, j)]`) panics when out of bounds,
/// like slice indexing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QMat {
    rows: usize,
    cols: usize,
    data: Vec<Q>,
}

impl QMat {
    /// The `rows × cols` zero matrix.
    pub fn zeros(rows: usize, cols: usize) -> QMat {
        QMat {
            rows,
            cols,
            data: vec![Q::zero(); rows * cols],
        }
    }

    /// The `n × n` identity.
    pub fn identity(n: usize) -> QMat {
        let mut m = QMat::zeros(n, n);
        for i in 0..n {
            m.data[i * n + i] = Q::one();
        }
        m
    }

    /// The square matrix with `diag` on its diagonal and zeros elsewhere.
    pub fn diagonal(diag: &[Q]) -> QMat {
        let n = diag.len();
        let mut m = QMat::zeros(n, n);
        for (i, d) in diag.iter().enumerate() {
            m.data[i * n + i] = d.clone();
        }
        m
    }

    /// The column vector (`n × 1`) with entries `v`.
    pub fn column(v: &[Q]) -> QMat {
        QMat {
            rows: v.len(),
            cols: 1,
            data: v.to_vec(),
        }
    }

    /// The `1 × 1` matrix `[x]` (for block assembly).
    pub fn scalar(x: Q) -> QMat {
        QMat {
            rows: 1,
            cols: 1,
            data: vec![x],
        }
    }

    /// The matrix whose entry `(i, j)` is `f(i, j)`.
    pub fn from_fn(rows: usize, cols: usize, mut f: impl FnMut(usize, usize) -> Q) -> QMat {
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(f(i, j));
            }
        }
        QMat { rows, cols, data }
    }

    /// The matrix with row-major entries `data`.
    ///
    /// # Errors
    /// [`ExactError::BadShape`] unless `data.len() == rows · cols`.
    pub fn from_vec(rows: usize, cols: usize, data: Vec<Q>) -> Result<QMat, ExactError> {
        if data.len() != rows * cols {
            return Err(ExactError::BadShape {
                rows,
                cols,
                len: data.len(),
            });
        }
        Ok(QMat { rows, cols, data })
    }

    /// The exact rational value of a row-major `f64` matrix.
    ///
    /// # Errors
    /// [`ExactError::BadShape`] on a wrong length, [`ExactError::NotFinite`] on a
    /// NaN or infinite entry.
    pub fn from_f64_slice(rows: usize, cols: usize, data: &[f64]) -> Result<QMat, ExactError> {
        if data.len() != rows * cols {
            return Err(ExactError::BadShape {
                rows,
                cols,
                len: data.len(),
            });
        }
        let data = data.iter().map(|&x| q(x)).collect::<Result<Vec<_>, _>>()?;
        Ok(QMat { rows, cols, data })
    }

    /// The exact rational value of an `f64` matrix given as rows, e.g.
    /// `QMat::from_f64_rows(&[[1.0, 2.0], [3.0, 4.0]])`.
    ///
    /// # Errors
    /// [`ExactError::NotFinite`] on a NaN or infinite entry.
    pub fn from_f64_rows<const C: usize>(rows: &[[f64; C]]) -> Result<QMat, ExactError> {
        let flat: Vec<f64> = rows.iter().flatten().copied().collect();
        QMat::from_f64_slice(rows.len(), C, &flat)
    }

    /// The entries rounded to nearest `f64` (row-major), for reports only.
    pub fn to_f64_vec(&self) -> Vec<f64> {
        self.data.iter().map(super::to_f64).collect()
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Whether `rows == cols`.
    pub fn is_square(&self) -> bool {
        self.rows == self.cols
    }

    /// The row-major entries.
    pub fn as_slice(&self) -> &[Q] {
        &self.data
    }

    /// Entry `(i, j)`.
    ///
    /// # Panics
    /// If `i ≥ rows` or `j ≥ cols`.
    #[track_caller]
    pub fn get(&self, i: usize, j: usize) -> &Q {
        assert!(
            i < self.rows && j < self.cols,
            "QMat index ({i}, {j}) out of bounds"
        );
        &self.data[i * self.cols + j]
    }

    /// Sets entry `(i, j)` to `x`.
    ///
    /// # Panics
    /// If `i ≥ rows` or `j ≥ cols`.
    #[track_caller]
    pub fn set(&mut self, i: usize, j: usize, x: Q) {
        assert!(
            i < self.rows && j < self.cols,
            "QMat index ({i}, {j}) out of bounds"
        );
        self.data[i * self.cols + j] = x;
    }

    /// The transpose.
    pub fn transpose(&self) -> QMat {
        QMat::from_fn(self.cols, self.rows, |i, j| self.get(j, i).clone())
    }

    fn same_shape(&self, other: &QMat, op: &'static str) -> Result<(), ExactError> {
        if self.rows == other.rows && self.cols == other.cols {
            Ok(())
        } else {
            Err(ExactError::DimensionMismatch {
                op,
                left: (self.rows, self.cols),
                right: (other.rows, other.cols),
            })
        }
    }

    /// `self + other`.
    ///
    /// # Errors
    /// [`ExactError::DimensionMismatch`] unless the shapes agree.
    pub fn add(&self, other: &QMat) -> Result<QMat, ExactError> {
        self.same_shape(other, "QMat::add")?;
        if let Some(m) = self.dyadic_combine(other, false) {
            return Ok(m);
        }
        let data = self
            .data
            .iter()
            .zip(&other.data)
            .map(|(a, b)| a + b)
            .collect();
        Ok(QMat { data, ..*self })
    }

    /// `self − other`.
    ///
    /// # Errors
    /// [`ExactError::DimensionMismatch`] unless the shapes agree.
    pub fn sub(&self, other: &QMat) -> Result<QMat, ExactError> {
        self.same_shape(other, "QMat::sub")?;
        if let Some(m) = self.dyadic_combine(other, true) {
            return Ok(m);
        }
        let data = self
            .data
            .iter()
            .zip(&other.data)
            .map(|(a, b)| a - b)
            .collect();
        Ok(QMat { data, ..*self })
    }

    /// The matrix product `self · other`.
    ///
    /// # Errors
    /// [`ExactError::DimensionMismatch`] unless `self.cols == other.rows`.
    pub fn mul(&self, other: &QMat) -> Result<QMat, ExactError> {
        if self.cols != other.rows {
            return Err(ExactError::DimensionMismatch {
                op: "QMat::mul",
                left: (self.rows, self.cols),
                right: (other.rows, other.cols),
            });
        }
        if let Some((ints, k)) = common_dyadic(&[self, other]) {
            // self = A / 2^k, other = B / 2^k: the product is AB / 2^(2k)
            let (a, b) = ints.split_at(self.data.len());
            let n = self.cols;
            return Ok(QMat::from_fn(self.rows, other.cols, |i, j| {
                let mut s = BigInt::zero();
                for l in 0..n {
                    let x = &a[i * n + l];
                    if !x.is_zero() {
                        s += x * &b[l * other.cols + j];
                    }
                }
                from_dyadic(s, 2 * k)
            }));
        }
        Ok(QMat::from_fn(self.rows, other.cols, |i, j| {
            let mut s = Q::zero();
            for k in 0..self.cols {
                let a = self.get(i, k);
                if !a.is_zero() {
                    s += a * other.get(k, j);
                }
            }
            s
        }))
    }

    /// `c · self`.
    pub fn scale(&self, c: &Q) -> QMat {
        if let Some((cn, ck)) = dyadic_parts(c) {
            if let Some((ints, k)) = common_dyadic(&[self]) {
                let data = ints.iter().map(|x| from_dyadic(x * cn, k + ck)).collect();
                return QMat { data, ..*self };
            }
        }
        let data = self.data.iter().map(|a| a * c).collect();
        QMat { data, ..*self }
    }

    /// `−self`.
    pub fn neg(&self) -> QMat {
        let data = self.data.iter().map(|a| -a).collect();
        QMat { data, ..*self }
    }

    /// `self + t·I` (square matrices).
    ///
    /// # Errors
    /// [`ExactError::NotSquare`] for a rectangular matrix.
    pub fn shift_diagonal(&self, t: &Q) -> Result<QMat, ExactError> {
        self.require_square("QMat::shift_diagonal")?;
        let mut m = self.clone();
        for i in 0..self.rows {
            m.data[i * self.cols + i] += t;
        }
        Ok(m)
    }

    /// The matrix assembled from a grid of blocks, e.g.
    /// `QMat::from_blocks(&[[&m, &b], [&bt, &c]])` for `[[M, b], [bᵀ, c]]`.
    /// The blocks of one block row must have the same number of rows, and those of
    /// one block column the same number of columns.
    ///
    /// # Errors
    /// [`ExactError::DimensionMismatch`] naming the first inconsistent block.
    pub fn from_blocks<const C: usize>(blocks: &[[&QMat; C]]) -> Result<QMat, ExactError> {
        let Some(first) = blocks.first() else {
            return Ok(QMat::zeros(0, 0));
        };
        let widths: Vec<usize> = first.iter().map(|b| b.cols).collect();
        let mut heights = Vec::with_capacity(blocks.len());
        for row in blocks {
            let h = row.first().map_or(0, |b| b.rows);
            for (b, (&w, reference)) in row.iter().zip(widths.iter().zip(first.iter())) {
                if b.rows != h {
                    return Err(ExactError::DimensionMismatch {
                        op: "QMat::from_blocks (blocks of one block row need equal heights)",
                        left: (row[0].rows, row[0].cols),
                        right: (b.rows, b.cols),
                    });
                }
                if b.cols != w {
                    return Err(ExactError::DimensionMismatch {
                        op: "QMat::from_blocks (blocks of one block column need equal widths)",
                        left: (reference.rows, reference.cols),
                        right: (b.rows, b.cols),
                    });
                }
            }
            heights.push(h);
        }
        let rows: usize = heights.iter().sum();
        let cols: usize = widths.iter().sum();
        let mut m = QMat::zeros(rows, cols);
        let mut r0 = 0;
        for (row, &h) in blocks.iter().zip(&heights) {
            let mut c0 = 0;
            for b in row {
                for i in 0..h {
                    for j in 0..b.cols {
                        m.data[(r0 + i) * cols + c0 + j] = b.get(i, j).clone();
                    }
                }
                c0 += b.cols;
            }
            r0 += h;
        }
        Ok(m)
    }

    /// The bordered matrix `[[M, b], [bᵀ, c]]` for square `M` (`n × n`) and a column
    /// `b` (`n × 1`): symmetric whenever `M` is.
    ///
    /// # Errors
    /// [`ExactError::DimensionMismatch`] if `b` is not an `n × 1` column.
    pub fn bordered(m: &QMat, b: &QMat, c: &Q) -> Result<QMat, ExactError> {
        m.require_square("QMat::bordered")?;
        if b.rows != m.rows || b.cols != 1 {
            return Err(ExactError::DimensionMismatch {
                op: "QMat::bordered (b must be an n×1 column)",
                left: (m.rows, m.cols),
                right: (b.rows, b.cols),
            });
        }
        QMat::from_blocks(&[[m, b], [&b.transpose(), &QMat::scalar(c.clone())]])
    }

    /// The principal submatrix on the index set `idx` (rows and columns `idx`, in
    /// that order).
    ///
    /// # Panics
    /// If an index is out of bounds.
    #[track_caller]
    pub fn principal_submatrix(&self, idx: &[usize]) -> QMat {
        QMat::from_fn(idx.len(), idx.len(), |i, j| {
            self.get(idx[i], idx[j]).clone()
        })
    }

    /// The first pair `(i, j)`, `i < j`, in row-major order with `m[i][j] ≠ m[j][i]`;
    /// `None` for an exactly symmetric matrix, and also for a rectangular one
    /// (use [`QMat::is_symmetric`] to test both).
    pub fn first_asymmetry(&self) -> Option<(usize, usize)> {
        if !self.is_square() {
            return None;
        }
        (0..self.rows)
            .flat_map(|i| (i + 1..self.cols).map(move |j| (i, j)))
            .find(|&(i, j)| self.get(i, j) != self.get(j, i))
    }

    /// Whether the matrix is square and exactly equal to its transpose.
    pub fn is_symmetric(&self) -> bool {
        self.is_square() && self.first_asymmetry().is_none()
    }

    /// `self ± other` (same shape) over a common power of two, when every entry is dyadic.
    fn dyadic_combine(&self, other: &QMat, subtract: bool) -> Option<QMat> {
        let (ints, k) = common_dyadic(&[self, other])?;
        let (a, b) = ints.split_at(self.data.len());
        let data = a
            .iter()
            .zip(b)
            .map(|(x, y)| from_dyadic(if subtract { x - y } else { x + y }, k))
            .collect();
        Some(QMat { data, ..*self })
    }

    pub(crate) fn require_square(&self, op: &'static str) -> Result<(), ExactError> {
        if self.is_square() {
            Ok(())
        } else {
            Err(ExactError::NotSquare {
                op,
                rows: self.rows,
                cols: self.cols,
            })
        }
    }

    /// `Ok` for a square, exactly symmetric, non-empty matrix.
    pub(crate) fn require_symmetric(&self, op: &'static str) -> Result<(), ExactError> {
        self.require_square(op)?;
        if self.rows == 0 {
            return Err(ExactError::Empty { op });
        }
        match self.first_asymmetry() {
            Some((row, col)) => Err(ExactError::NotSymmetric { row, col }),
            None => Ok(()),
        }
    }

    /// The exact determinant, by Gaussian elimination with row exchanges (the
    /// determinant of the 0×0 matrix is 1).
    ///
    /// # Errors
    /// [`ExactError::NotSquare`] for a rectangular matrix.
    pub fn determinant(&self) -> Result<Q, ExactError> {
        self.require_square("QMat::determinant")?;
        let n = self.rows;
        let mut a = self.data.clone();
        let mut det = Q::one();
        for k in 0..n {
            let Some(p) = (k..n).find(|&i| !a[i * n + k].is_zero()) else {
                return Ok(Q::zero());
            };
            if p != k {
                for j in 0..n {
                    a.swap(p * n + j, k * n + j);
                }
                det = -det;
            }
            let pivot = a[k * n + k].clone();
            for i in k + 1..n {
                if a[i * n + k].is_zero() {
                    continue;
                }
                let l = &a[i * n + k] / &pivot;
                for j in k + 1..n {
                    let t = &l * &a[k * n + j];
                    a[i * n + j] -= t;
                }
            }
            det *= pivot;
        }
        Ok(det)
    }

    /// The exact inverse, by Gauss–Jordan elimination on `[A | I]` with row
    /// exchanges; `A · A⁻¹ = I` holds exactly.
    ///
    /// # Errors
    /// [`ExactError::NotSquare`] for a rectangular matrix, [`ExactError::Singular`]
    /// when the determinant is exactly 0.
    pub fn inverse(&self) -> Result<QMat, ExactError> {
        self.require_square("QMat::inverse")?;
        let n = self.rows;
        let w = 2 * n;
        let mut a = vec![Q::zero(); n * w];
        for i in 0..n {
            for j in 0..n {
                a[i * w + j] = self.get(i, j).clone();
            }
            a[i * w + n + i] = Q::one();
        }
        for k in 0..n {
            let p = (k..n)
                .find(|&i| !a[i * w + k].is_zero())
                .ok_or(ExactError::Singular)?;
            if p != k {
                for j in 0..w {
                    a.swap(p * w + j, k * w + j);
                }
            }
            let inv_pivot = a[k * w + k].recip();
            for j in k..w {
                a[k * w + j] *= &inv_pivot;
            }
            for i in 0..n {
                if i == k || a[i * w + k].is_zero() {
                    continue;
                }
                let l = a[i * w + k].clone();
                for j in k..w {
                    let t = &l * &a[k * w + j];
                    a[i * w + j] -= t;
                }
            }
        }
        Ok(QMat::from_fn(n, n, |i, j| a[i * w + n + j].clone()))
    }
}

impl std::ops::Index<(usize, usize)> for QMat {
    type Output = Q;
    #[track_caller]
    fn index(&self, (i, j): (usize, usize)) -> &Q {
        self.get(i, j)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{q_int, q_ratio};
    use super::*;

    fn m3() -> QMat {
        QMat::from_f64_rows(&[[2.0, -1.0, 0.5], [0.25, 3.0, 1.0], [1.0, 0.0, -4.0]]).unwrap()
    }

    #[test]
    fn constructors_and_access() {
        let m = m3();
        assert_eq!((m.rows(), m.cols()), (3, 3));
        assert_eq!(m[(1, 0)], q_ratio(1, 4));
        assert_eq!(*m.get(2, 2), q_int(-4));
        let mut z = QMat::zeros(2, 3);
        z.set(1, 2, q_int(5));
        assert_eq!(z.as_slice()[5], q_int(5));
        assert_eq!(QMat::identity(3).mul(&m).unwrap(), m);
        assert_eq!(
            QMat::from_vec(2, 2, vec![q_int(1); 3])
                .unwrap_err()
                .to_string(),
            "a 2×2 matrix needs 4 entries, got 3"
        );
        assert!(matches!(
            QMat::from_f64_rows(&[[1.0, f64::NAN]]),
            Err(ExactError::NotFinite { .. })
        ));
        assert_eq!(
            QMat::from_f64_slice(1, 2, &[0.1, 0.2])
                .unwrap()
                .to_f64_vec(),
            vec![0.1, 0.2]
        );
        assert_eq!(
            QMat::diagonal(&[q_int(1), q_int(2)]),
            QMat::from_f64_rows(&[[1.0, 0.0], [0.0, 2.0]]).unwrap()
        );
    }

    #[test]
    fn arithmetic_is_exact_and_shape_checked() {
        let m = m3();
        let t = m.transpose();
        assert_eq!(t[(0, 1)], m[(1, 0)]);
        let s = m.add(&t).unwrap();
        assert!(s.is_symmetric());
        assert!(!m.is_symmetric());
        assert_eq!(m.first_asymmetry(), Some((0, 1)));
        assert_eq!(m.sub(&m).unwrap(), QMat::zeros(3, 3));
        assert_eq!(m.scale(&q_int(2)), m.add(&m).unwrap());
        assert_eq!(m.neg().add(&m).unwrap(), QMat::zeros(3, 3));
        // (AB)ᵀ = BᵀAᵀ on a rectangular product.
        let r = QMat::from_f64_rows(&[[1.0, 2.0], [0.5, -1.0], [3.0, 0.125]]).unwrap();
        let ab = m.mul(&r).unwrap();
        assert_eq!((ab.rows(), ab.cols()), (3, 2));
        assert_eq!(ab.transpose(), r.transpose().mul(&t).unwrap());
        assert_eq!(ab[(0, 0)], q_int(3)); // 2 − 0.5 + 1.5
        let err = r.mul(&r).unwrap_err();
        assert_eq!(
            err.to_string(),
            "QMat::mul: incompatible shapes 3×2 and 3×2"
        );
        assert!(matches!(
            m.add(&r),
            Err(ExactError::DimensionMismatch { .. })
        ));
        assert_eq!(
            m.shift_diagonal(&q_int(1)).unwrap(),
            m.add(&QMat::identity(3)).unwrap()
        );
        assert!(matches!(
            r.shift_diagonal(&q_int(1)),
            Err(ExactError::NotSquare { .. })
        ));
    }

    /// The gcd-free dyadic paths of `mul`, `add`, `sub` and `scale` give exactly the
    /// reduced fractions of entry-by-entry rational arithmetic, also when one operand is not
    /// dyadic (the general path) and for entries that cancel to zero or to integers.
    #[test]
    fn dyadic_fast_paths_equal_normalized_rational_arithmetic() {
        use super::super::tests::Rng;
        let reference_mul = |a: &QMat, b: &QMat| {
            QMat::from_fn(a.rows, b.cols, |i, j| {
                (0..a.cols).fold(Q::zero(), |s, k| s + a.get(i, k) * b.get(k, j))
            })
        };
        let same = |x: &QMat, y: &QMat| {
            assert_eq!(x.rows, y.rows);
            for (a, b) in x.data.iter().zip(&y.data) {
                assert_eq!((a.numer(), a.denom()), (b.numer(), b.denom()));
            }
        };
        let mut rng = Rng(11);
        for round in 0..200 {
            let entry = |rng: &mut Rng| match rng.next_u64() % 6 {
                0 => 0.0,
                1 => (rng.next_u64() % 9) as f64 - 4.0,
                2 => rng.uniform(-1.0, 1.0) * 1e-12,
                _ => rng.uniform(-70.0, 70.0),
            };
            let data_a: Vec<f64> = (0..9).map(|_| entry(&mut rng)).collect();
            let data_b: Vec<f64> = (0..12).map(|_| entry(&mut rng)).collect();
            let a = QMat::from_f64_slice(3, 3, &data_a).unwrap();
            let mut b = QMat::from_f64_slice(3, 4, &data_b).unwrap();
            if round % 5 == 0 {
                b.set(1, 2, q_ratio(1, 3)); // not dyadic: the general path
            }
            same(&a.mul(&b).unwrap(), &reference_mul(&a, &b));
            let c = a.transpose();
            same(
                &a.add(&c).unwrap(),
                &QMat::from_fn(3, 3, |i, j| a.get(i, j) + c.get(i, j)),
            );
            same(
                &a.sub(&c).unwrap(),
                &QMat::from_fn(3, 3, |i, j| a.get(i, j) - c.get(i, j)),
            );
            same(&a.sub(&a).unwrap(), &QMat::zeros(3, 3));
            let t = q(entry(&mut rng)).unwrap();
            same(&b.scale(&t), &QMat::from_fn(3, 4, |i, j| b.get(i, j) * &t));
        }
    }

    #[test]
    fn block_assembly() {
        let m = m3().add(&m3().transpose()).unwrap();
        let b = QMat::column(&[q_int(1), q_int(2), q_int(3)]);
        let c = q_ratio(-1, 2);
        let big = QMat::bordered(&m, &b, &c).unwrap();
        assert_eq!((big.rows(), big.cols()), (4, 4));
        assert!(big.is_symmetric());
        assert_eq!(big[(3, 3)], c);
        assert_eq!(big[(3, 1)], q_int(2));
        assert_eq!(big[(1, 3)], q_int(2));
        assert_eq!(big.principal_submatrix(&[0, 1, 2]), m);
        let err = QMat::from_blocks(&[[&m, &b], [&b, &m]]).unwrap_err();
        assert!(matches!(err, ExactError::DimensionMismatch { .. }), "{err}");
        assert!(QMat::bordered(&m, &b.transpose(), &c).is_err());
        let row = QMat::from_blocks(&[[&b, &b]]).unwrap();
        assert_eq!((row.rows(), row.cols()), (3, 2));
    }

    #[test]
    fn determinant_and_inverse() {
        let m = m3();
        // Cofactor expansion by hand: 2(−12 − 0) + 1(−1 − 1) + 0.5(0 − 3) = −27.5.
        assert_eq!(m.determinant().unwrap(), q_ratio(-55, 2));
        let inv = m.inverse().unwrap();
        assert_eq!(m.mul(&inv).unwrap(), QMat::identity(3));
        assert_eq!(inv.mul(&m).unwrap(), QMat::identity(3));
        // det(A⁻¹) = 1/det(A), det(AB) = det A det B.
        assert_eq!(inv.determinant().unwrap(), q_ratio(-2, 55));
        let mm = m.mul(&m.transpose()).unwrap();
        assert_eq!(mm.determinant().unwrap(), q_ratio(55 * 55, 4));
        // A zero leading entry needs a row exchange.
        let p = QMat::from_f64_rows(&[[0.0, 1.0], [1.0, 0.0]]).unwrap();
        assert_eq!(p.determinant().unwrap(), q_int(-1));
        assert_eq!(p.inverse().unwrap(), p);
        let singular =
            QMat::from_f64_rows(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]]).unwrap();
        assert_eq!(singular.determinant().unwrap(), Q::zero());
        assert_eq!(singular.inverse().unwrap_err(), ExactError::Singular);
        assert!(matches!(
            QMat::zeros(2, 3).determinant(),
            Err(ExactError::NotSquare { .. })
        ));
        assert_eq!(QMat::zeros(0, 0).determinant().unwrap(), Q::one());
    }
}
