//! Level-2 and level-3 BLAS: `dgemm_`, `dgemv_`, `dsymv_`, `dsyrk_`, `dsyr2k_`.
//!
//! Arguments are validated in the reference-BLAS order; on the first invalid one the
//! routine returns without touching memory (reference BLAS would call `XERBLA`).

use core::ffi::{c_char, c_int};

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, Par};

use crate::abi::{
    chr, extent, guard_blas, int, mat_ref, real, slice, slice_mut, vec_extent, vec_index,
};

/// `true` for the transpose options of a real matrix (`'T'`, and `'C'` which means the
/// same for reals).
fn is_trans(t: u8) -> bool {
    t == b'T' || t == b'C'
}

fn valid_trans(t: u8) -> bool {
    t == b'N' || is_trans(t)
}

fn valid_uplo(u: u8) -> bool {
    u == b'U' || u == b'L'
}

/// Rows of column `j` inside the stored triangle of an `n × n` matrix.
fn tri_rows(upper: bool, j: usize, n: usize) -> core::ops::Range<usize> {
    if upper {
        0..j + 1
    } else {
        j..n
    }
}

/// `C := beta·C` on `rows` of column `c`, with `beta = 0` writing exact zeros without
/// reading `C` (so NaN garbage never propagates).
fn scale_col(c: &mut [f64], beta: f64) {
    if beta == 0.0 {
        c.fill(0.0);
    } else if beta != 1.0 {
        c.iter_mut().for_each(|v| *v *= beta);
    }
}

/// General matrix–matrix product `C := α·op(A)·op(B) + β·C` (BLAS `DGEMM`).
///
/// `op(X)` is `X` for `'N'` and `Xᵀ` for `'T'` or `'C'` (case-insensitive); `op(A)` is
/// `m × k`, `op(B)` is `k × n`, `C` is `m × n`, all column-major with leading dimensions
/// `lda ≥ max(1, rows of A)`, `ldb ≥ max(1, rows of B)`, `ldc ≥ max(1, m)`.
///
/// Guarantees, as reference BLAS: `β = 0` sets `C` without reading it (NaN in the old
/// `C` does not propagate); `α = 0` or `k = 0` does not read `A` or `B`. The product is
/// computed by faer's `matmul`, sequentially. Invalid arguments (bad option, negative
/// dimension, too small leading dimension, null pointer) make it return without
/// touching memory.
///
/// # Safety
/// All pointers must be valid for the extents the BLAS interface implies; `C` must not
/// overlap `A` or `B`.
#[no_mangle]
pub unsafe extern "C" fn dgemm_(
    transa: *const c_char,
    transb: *const c_char,
    m: *const c_int,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    guard_blas(|| {
        let (ta, tb) = (chr(transa), chr(transb));
        let (Some(m), Some(n), Some(k)) = (int(m), int(n), int(k)) else {
            return;
        };
        let (Some(lda), Some(ldb), Some(ldc)) = (int(lda), int(ldb), int(ldc)) else {
            return;
        };
        let (Some(alpha), Some(beta)) = (real(alpha), real(beta)) else {
            return;
        };
        if !valid_trans(ta) || !valid_trans(tb) || m < 0 || n < 0 || k < 0 {
            return;
        }
        let (m, n, k) = (m as usize, n as usize, k as usize);
        let (ta, tb) = (is_trans(ta), is_trans(tb));
        let (rows_a, cols_a) = if ta { (k, m) } else { (m, k) };
        let (rows_b, cols_b) = if tb { (n, k) } else { (k, n) };
        if lda < 1 || (lda as usize) < rows_a || ldb < 1 || (ldb as usize) < rows_b {
            return;
        }
        if ldc < 1 || (ldc as usize) < m {
            return;
        }
        let (lda, ldb, ldc) = (lda as usize, ldb as usize, ldc as usize);
        if m == 0 || n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return;
        }
        if c.is_null() {
            return;
        }
        let compute = alpha != 0.0 && k > 0;
        if compute && (a.is_null() || b.is_null()) {
            return;
        }
        let cs = slice_mut(c, extent(m, n, ldc));
        if !compute || beta != 0.0 {
            for j in 0..n {
                scale_col(&mut cs[j * ldc..j * ldc + m], beta);
            }
        }
        if !compute {
            return;
        }
        let av = mat_ref(a, rows_a, cols_a, lda);
        let bv = mat_ref(b, rows_b, cols_b, ldb);
        let av = if ta { av.transpose() } else { av };
        let bv = if tb { bv.transpose() } else { bv };
        let cv = MatMut::from_column_major_slice_with_stride_mut(cs, m, n, ldc);
        let accum = if beta == 0.0 {
            Accum::Replace
        } else {
            Accum::Add
        };
        matmul(cv, accum, av, bv, alpha, Par::Seq);
    })
}

/// General matrix–vector product `y := α·op(A)·x + β·y` (BLAS `DGEMV`).
///
/// `A` is `m × n` column-major with `lda ≥ max(1, m)`; `op(A)` is `A` for `'N'`, `Aᵀ`
/// for `'T'`/`'C'`. `x` and `y` are strided with nonzero increments `incx`, `incy`; a
/// negative increment walks the vector backwards, as in reference BLAS.
///
/// Guarantees: `β = 0` sets `y` without reading it; `α = 0` does not read `A` or `x`.
/// Invalid arguments make it return without touching memory.
///
/// # Safety
/// All pointers must be valid for the extents the BLAS interface implies; `y` must not
/// overlap `A` or `x`.
#[no_mangle]
pub unsafe extern "C" fn dgemv_(
    trans: *const c_char,
    m: *const c_int,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    guard_blas(|| {
        let t = chr(trans);
        let (Some(m), Some(n), Some(lda)) = (int(m), int(n), int(lda)) else {
            return;
        };
        let (Some(incx), Some(incy)) = (int(incx), int(incy)) else {
            return;
        };
        let (Some(alpha), Some(beta)) = (real(alpha), real(beta)) else {
            return;
        };
        if !valid_trans(t) || m < 0 || n < 0 || lda < 1.max(m) || incx == 0 || incy == 0 {
            return;
        }
        let (m, n, lda) = (m as usize, n as usize, lda as usize);
        if m == 0 || n == 0 || (alpha == 0.0 && beta == 1.0) {
            return;
        }
        let t = is_trans(t);
        let (lenx, leny) = if t { (m, n) } else { (n, m) };
        if y.is_null() || (alpha != 0.0 && (a.is_null() || x.is_null())) {
            return;
        }
        let ys = slice_mut(y, vec_extent(leny, incy));
        let yi = |i: usize| vec_index(i, leny, incy);
        if beta != 1.0 {
            for i in 0..leny {
                let v = &mut ys[yi(i)];
                *v = if beta == 0.0 { 0.0 } else { beta * *v };
            }
        }
        if alpha == 0.0 {
            return;
        }
        let as_ = slice(a, extent(m, n, lda));
        let xs = slice(x, vec_extent(lenx, incx));
        let xi = |i: usize| vec_index(i, lenx, incx);
        for j in 0..n {
            let col = &as_[j * lda..j * lda + m];
            if t {
                let dot: f64 = col
                    .iter()
                    .enumerate()
                    .map(|(i, &aij)| aij * xs[xi(i)])
                    .sum();
                ys[yi(j)] += alpha * dot;
            } else {
                let s = alpha * xs[xi(j)];
                for (i, &aij) in col.iter().enumerate() {
                    ys[yi(i)] += s * aij;
                }
            }
        }
    })
}

/// Symmetric matrix–vector product `y := α·A·x + β·y` (BLAS `DSYMV`).
///
/// Only the `uplo` triangle (`'U'` or `'L'`) of the `n × n` column-major `A`
/// (`lda ≥ max(1, n)`) is read; the other triangle is implied by symmetry. Increments
/// as in [`dgemv_`].
///
/// Guarantees: `β = 0` sets `y` without reading it; `α = 0` does not read `A` or `x`.
/// Invalid arguments make it return without touching memory.
///
/// # Safety
/// All pointers must be valid for the extents the BLAS interface implies; `y` must not
/// overlap `A` or `x`.
#[no_mangle]
pub unsafe extern "C" fn dsymv_(
    uplo: *const c_char,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    guard_blas(|| {
        let u = chr(uplo);
        let (Some(n), Some(lda)) = (int(n), int(lda)) else {
            return;
        };
        let (Some(incx), Some(incy)) = (int(incx), int(incy)) else {
            return;
        };
        let (Some(alpha), Some(beta)) = (real(alpha), real(beta)) else {
            return;
        };
        if !valid_uplo(u) || n < 0 || lda < 1.max(n) || incx == 0 || incy == 0 {
            return;
        }
        let (n, lda) = (n as usize, lda as usize);
        if n == 0 || (alpha == 0.0 && beta == 1.0) {
            return;
        }
        if y.is_null() || (alpha != 0.0 && (a.is_null() || x.is_null())) {
            return;
        }
        let ys = slice_mut(y, vec_extent(n, incy));
        let yi = |i: usize| vec_index(i, n, incy);
        if beta != 1.0 {
            for i in 0..n {
                let v = &mut ys[yi(i)];
                *v = if beta == 0.0 { 0.0 } else { beta * *v };
            }
        }
        if alpha == 0.0 {
            return;
        }
        let as_ = slice(a, extent(n, n, lda));
        let xs = slice(x, vec_extent(n, incx));
        let xi = |i: usize| vec_index(i, n, incx);
        let upper = u == b'U';
        for j in 0..n {
            let col = &as_[j * lda..j * lda + n];
            let s = alpha * xs[xi(j)];
            let mut dot = 0.0;
            // strictly-off-diagonal part of column j inside the stored triangle
            let off = if upper { 0..j } else { j + 1..n };
            for i in off {
                ys[yi(i)] += s * col[i];
                dot += col[i] * xs[xi(i)];
            }
            ys[yi(j)] += s * col[j] + alpha * dot;
        }
    })
}

/// Symmetric rank-k update `C := α·A·Aᵀ + β·C` (`trans = 'N'`, `A` is `n × k`) or
/// `C := α·Aᵀ·A + β·C` (`trans = 'T'`/`'C'`, `A` is `k × n`) (BLAS `DSYRK`).
///
/// Only the `uplo` triangle (`'U'`/`'L'`) of the `n × n` matrix `C` is read and
/// written; the other triangle is untouched. `lda ≥ max(1, rows of A)`,
/// `ldc ≥ max(1, n)`.
///
/// Guarantees: `β = 0` sets the triangle without reading it; `α = 0` or `k = 0` does
/// not read `A`. Invalid arguments make it return without touching memory.
///
/// # Safety
/// All pointers must be valid for the extents the BLAS interface implies; `C` must not
/// overlap `A`.
#[no_mangle]
pub unsafe extern "C" fn dsyrk_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    guard_blas(|| {
        let (u, t) = (chr(uplo), chr(trans));
        let (Some(n), Some(k), Some(lda), Some(ldc)) = (int(n), int(k), int(lda), int(ldc)) else {
            return;
        };
        let (Some(alpha), Some(beta)) = (real(alpha), real(beta)) else {
            return;
        };
        if !valid_uplo(u) || !valid_trans(t) || n < 0 || k < 0 {
            return;
        }
        let t = is_trans(t);
        let rows_a = if t { k } else { n };
        if lda < 1.max(rows_a) || ldc < 1.max(n) {
            return;
        }
        let (n, k, lda, ldc) = (n as usize, k as usize, lda as usize, ldc as usize);
        if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return;
        }
        let compute = alpha != 0.0 && k > 0;
        if c.is_null() || (compute && a.is_null()) {
            return;
        }
        let upper = u == b'U';
        let cs = slice_mut(c, extent(n, n, ldc));
        let (ar, ac) = if t { (k, n) } else { (n, k) };
        let as_ = if compute {
            slice(a, extent(ar, ac, lda))
        } else {
            &[]
        };
        for j in 0..n {
            let rows = tri_rows(upper, j, n);
            let cj = &mut cs[j * ldc + rows.start..j * ldc + rows.end];
            if !compute || !t {
                scale_col(cj, beta);
            }
            if !compute {
                continue;
            }
            if t {
                // C(i, j) = α·A(:, i)ᵀ A(:, j) + β·C(i, j)
                let aj = &as_[j * lda..j * lda + k];
                for (cij, i) in cj.iter_mut().zip(rows) {
                    let ai = &as_[i * lda..i * lda + k];
                    let dot: f64 = ai.iter().zip(aj).map(|(p, q)| p * q).sum();
                    *cij = if beta == 0.0 {
                        alpha * dot
                    } else {
                        alpha * dot + beta * *cij
                    };
                }
            } else {
                // C(:, j) += Σ_l α·A(j, l)·A(:, l)
                for l in 0..k {
                    let al = &as_[l * lda..l * lda + n];
                    let s = alpha * al[j];
                    for (cij, &ail) in cj.iter_mut().zip(&al[rows.clone()]) {
                        *cij += s * ail;
                    }
                }
            }
        }
    })
}

/// Symmetric rank-2k update `C := α·(A·Bᵀ + B·Aᵀ) + β·C` (`trans = 'N'`, `A`, `B` are
/// `n × k`) or `C := α·(Aᵀ·B + Bᵀ·A) + β·C` (`trans = 'T'`/`'C'`, `A`, `B` are `k × n`)
/// (BLAS `DSYR2K`).
///
/// Only the `uplo` triangle of `C` is read and written. `lda`, `ldb ≥ max(1, rows of
/// A)`, `ldc ≥ max(1, n)`.
///
/// Guarantees: `β = 0` sets the triangle without reading it; `α = 0` or `k = 0` does
/// not read `A` or `B`. Invalid arguments make it return without touching memory.
///
/// # Safety
/// All pointers must be valid for the extents the BLAS interface implies; `C` must not
/// overlap `A` or `B`.
#[no_mangle]
pub unsafe extern "C" fn dsyr2k_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    guard_blas(|| {
        let (u, t) = (chr(uplo), chr(trans));
        let (Some(n), Some(k)) = (int(n), int(k)) else {
            return;
        };
        let (Some(lda), Some(ldb), Some(ldc)) = (int(lda), int(ldb), int(ldc)) else {
            return;
        };
        let (Some(alpha), Some(beta)) = (real(alpha), real(beta)) else {
            return;
        };
        if !valid_uplo(u) || !valid_trans(t) || n < 0 || k < 0 {
            return;
        }
        let t = is_trans(t);
        let rows_ab = if t { k } else { n };
        if lda < 1.max(rows_ab) || ldb < 1.max(rows_ab) || ldc < 1.max(n) {
            return;
        }
        let (n, k) = (n as usize, k as usize);
        let (lda, ldb, ldc) = (lda as usize, ldb as usize, ldc as usize);
        if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return;
        }
        let compute = alpha != 0.0 && k > 0;
        if c.is_null() || (compute && (a.is_null() || b.is_null())) {
            return;
        }
        let upper = u == b'U';
        let cs = slice_mut(c, extent(n, n, ldc));
        let (r, cc) = if t { (k, n) } else { (n, k) };
        let (as_, bs): (&[f64], &[f64]) = if compute {
            (slice(a, extent(r, cc, lda)), slice(b, extent(r, cc, ldb)))
        } else {
            (&[], &[])
        };
        for j in 0..n {
            let rows = tri_rows(upper, j, n);
            let cj = &mut cs[j * ldc + rows.start..j * ldc + rows.end];
            if !compute || !t {
                scale_col(cj, beta);
            }
            if !compute {
                continue;
            }
            if t {
                // C(i, j) = α·(A(:, i)ᵀ B(:, j) + B(:, i)ᵀ A(:, j)) + β·C(i, j)
                let aj = &as_[j * lda..j * lda + k];
                let bj = &bs[j * ldb..j * ldb + k];
                for (cij, i) in cj.iter_mut().zip(rows) {
                    let ai = &as_[i * lda..i * lda + k];
                    let bi = &bs[i * ldb..i * ldb + k];
                    let mut dot = 0.0;
                    for l in 0..k {
                        dot += ai[l] * bj[l] + bi[l] * aj[l];
                    }
                    *cij = if beta == 0.0 {
                        alpha * dot
                    } else {
                        alpha * dot + beta * *cij
                    };
                }
            } else {
                // C(:, j) += Σ_l α·(B(j, l)·A(:, l) + A(j, l)·B(:, l))
                for l in 0..k {
                    let al = &as_[l * lda..l * lda + n];
                    let bl = &bs[l * ldb..l * ldb + n];
                    let (sa, sb) = (alpha * bl[j], alpha * al[j]);
                    for ((cij, &ail), &bil) in
                        cj.iter_mut().zip(&al[rows.clone()]).zip(&bl[rows.clone()])
                    {
                        *cij += sa * ail + sb * bil;
                    }
                }
            }
        }
    })
}
