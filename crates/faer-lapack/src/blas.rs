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

/// Largest `m`, `n`, `k` of the direct small-product path of [`dgemm_`].
const SMALL_PRODUCT_MAX: usize = 8;

/// Whether [`dgemm_`] computes `op(A)·op(B)` by [`small_product_fma`] instead of faer: for
/// `2 ≤ m, n, k ≤ SMALL_PRODUCT_MAX` (the 3×3 blocks of Clarabel's PSD cones, thousands of
/// calls per solve, where faer's dispatch costs several times the 27 multiply-adds) on an
/// x86-64 CPU with AVX2 and FMA. There faer runs nano-gemm's kernels, whose arithmetic per
/// entry is the same: `acc = a₀b₀`, then `acc = fma(a_l, b_l, acc)` for `l = 1 … k−1`, then
/// `c = α·acc` or `c = fma(α, acc, c)`; so both paths give bitwise the same result (a test
/// compares them), and the solver's iterates do not depend on the path. Vectors
/// (`m`, `n` or `k` = 1) and everything else keep faer.
fn small_product_available(m: usize, n: usize, k: usize) -> bool {
    let small = |x: usize| (2..=SMALL_PRODUCT_MAX).contains(&x);
    if !(small(m) && small(n) && small(k)) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The shape and scalars of a small product: `C := α·op(A)·op(B)` (`add = false`) or
/// `C := C + α·op(A)·op(B)` (`add = true`, `C` already scaled by `β`).
struct SmallOp {
    m: usize,
    n: usize,
    k: usize,
    alpha: f64,
    add: bool,
}

/// The small product of [`small_product_available`] on column-major storage: `(data,
/// leading dimension, transposed)` for `A` and `B`, `(data, ldc)` for `C`.
///
/// # Safety
/// The CPU must support FMA (x86-64); the slices must hold the extents the shapes imply.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn small_product_fma(
    op: &SmallOp,
    (a, lda, ta): (&[f64], usize, bool),
    (b, ldb, tb): (&[f64], usize, bool),
    (c, ldc): (&mut [f64], usize),
) {
    match (op.m, op.n, op.k) {
        // the PSD cones' cases (3×3 blocks of Lemma 1, 4×4 of the ellipsoid LMIs): operands
        // in registers, independent chains (the same arithmetic per entry as the loop below)
        (3, 3, 3) => return square_fma::<3>(op, (a, lda, ta), (b, ldb, tb), (c, ldc)),
        (4, 4, 4) => return square_fma::<4>(op, (a, lda, ta), (b, ldb, tb), (c, ldc)),
        _ => {}
    }
    for j in 0..op.n {
        for i in 0..op.m {
            // op(A)(i, l) and op(B)(l, j)
            let av = |l: usize| if ta { a[i * lda + l] } else { a[l * lda + i] };
            let bv = |l: usize| if tb { b[l * ldb + j] } else { b[j * ldb + l] };
            let mut acc = av(0) * bv(0);
            for l in 1..op.k {
                acc = av(l).mul_add(bv(l), acc);
            }
            let cij = &mut c[j * ldc + i];
            *cij = if op.add {
                op.alpha.mul_add(acc, *cij)
            } else {
                op.alpha * acc
            };
        }
    }
}

/// [`small_product_fma`] for `m = n = k = N`, unrolled.
///
/// # Safety
/// As [`small_product_fma`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
#[inline]
unsafe fn square_fma<const N: usize>(
    op: &SmallOp,
    (a, lda, ta): (&[f64], usize, bool),
    (b, ldb, tb): (&[f64], usize, bool),
    (c, ldc): (&mut [f64], usize),
) {
    let mut x = [[0.0; N]; N];
    let mut y = [[0.0; N]; N];
    for r in 0..N {
        for l in 0..N {
            x[r][l] = if ta { a[r * lda + l] } else { a[l * lda + r] };
            y[l][r] = if tb { b[l * ldb + r] } else { b[r * ldb + l] };
        }
    }
    for j in 0..N {
        for i in 0..N {
            let mut acc = x[i][0] * y[0][j];
            for l in 1..N {
                acc = x[i][l].mul_add(y[l][j], acc);
            }
            let cij = &mut c[j * ldc + i];
            *cij = if op.add {
                op.alpha.mul_add(acc, *cij)
            } else {
                op.alpha * acc
            };
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
unsafe fn small_product_fma(
    _: &SmallOp,
    _: (&[f64], usize, bool),
    _: (&[f64], usize, bool),
    _: (&mut [f64], usize),
) {
    unreachable!("small_product_available is false off x86-64")
}

/// General matrix–matrix product `C := α·op(A)·op(B) + β·C` (BLAS `DGEMM`).
///
/// `op(X)` is `X` for `'N'` and `Xᵀ` for `'T'` or `'C'` (case-insensitive); `op(A)` is
/// `m × k`, `op(B)` is `k × n`, `C` is `m × n`, all column-major with leading dimensions
/// `lda ≥ max(1, rows of A)`, `ldb ≥ max(1, rows of B)`, `ldc ≥ max(1, m)`.
///
/// Guarantees, as reference BLAS: `β = 0` sets `C` without reading it (NaN in the old
/// `C` does not propagate); `α = 0` or `k = 0` does not read `A` or `B`. The product is
/// computed by faer's `matmul`, sequentially (small products by the same arithmetic without
/// faer's dispatch: `small_product_available`). Invalid arguments (bad option, negative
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
        if small_product_available(m, n, k) {
            let asl = slice(a, extent(rows_a, cols_a, lda));
            let bsl = slice(b, extent(rows_b, cols_b, ldb));
            let op = SmallOp {
                m,
                n,
                k,
                alpha,
                add: beta != 0.0,
            };
            // SAFETY: the CPU has FMA (checked by small_product_available)
            unsafe { small_product_fma(&op, (asl, lda, ta), (bsl, ldb, tb), (cs, ldc)) };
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

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the matrix formulas
mod tests {
    use super::*;
    use crate::testutil::*;

    fn ch(c: u8) -> c_char {
        c as c_char
    }

    /// `op(X)` as a compact matrix.
    fn op(x: &Cm, trans: u8) -> Cm {
        if is_trans(trans.to_ascii_uppercase()) {
            x.transpose()
        } else {
            x.dense()
        }
    }

    /// Storage outside the logical part (padding rows) is bitwise unchanged.
    fn padding_unchanged(before: &Cm, after: &Cm) -> bool {
        (0..before.cols).all(|j| {
            (before.rows..before.ld)
                .all(|i| before.get(i, j).to_bits() == after.get(i, j).to_bits())
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn gemm(
        ta: u8,
        tb: u8,
        m: i32,
        n: i32,
        k: i32,
        alpha: f64,
        a: &Cm,
        b: &Cm,
        beta: f64,
        c: &mut Cm,
    ) {
        let (lda, ldb, ldc) = (a.ld_i32(), b.ld_i32(), c.ld_i32());
        unsafe {
            dgemm_(
                &ch(ta),
                &ch(tb),
                &m,
                &n,
                &k,
                &alpha,
                a.ptr(),
                &lda,
                b.ptr(),
                &ldb,
                &beta,
                c.ptr_mut(),
                &ldc,
            )
        }
    }

    #[test]
    fn dgemm_matches_naive_product_for_all_transposes_and_padded_views() {
        let mut rng = Rng::new(1);
        let sizes = [
            (1, 1, 1),
            (3, 4, 5),
            (7, 2, 9),
            (4, 4, 4),
            (10, 10, 10),
            (33, 17, 40),
        ];
        for &(m, n, k) in &sizes {
            for ta in [b'N', b'T', b'C', b't'] {
                for tb in [b'N', b'T', b'c', b'n'] {
                    for beta in [0.0, 1.0, -0.7] {
                        let alpha = 2.0 * rng.uniform();
                        let (ra, ca) = if is_trans(ta.to_ascii_uppercase()) {
                            (k, m)
                        } else {
                            (m, k)
                        };
                        let (rb, cb) = if is_trans(tb.to_ascii_uppercase()) {
                            (n, k)
                        } else {
                            (k, n)
                        };
                        let a = Cm::random(&mut rng, ra, ca, 2, f64::NAN);
                        let b = Cm::random(&mut rng, rb, cb, 3, f64::NAN);
                        let mut c = Cm::random(&mut rng, m, n, 1, f64::NAN);
                        if beta == 0.0 {
                            for j in 0..n {
                                for i in 0..m {
                                    c.set(i, j, f64::NAN);
                                }
                            }
                        }
                        let c0 = c.clone();
                        gemm(
                            ta, tb, m as i32, n as i32, k as i32, alpha, &a, &b, beta, &mut c,
                        );
                        let ab = naive_mul(&op(&a, ta), &op(&b, tb));
                        let scale = alpha.abs() * k as f64 * a.norm_max() * b.norm_max()
                            + if beta == 0.0 {
                                0.0
                            } else {
                                beta.abs() * c0.norm_max()
                            };
                        let tol = 4.0 * EPS * (k as f64 + 2.0) * scale;
                        for j in 0..n {
                            for i in 0..m {
                                let old = if beta == 0.0 {
                                    0.0
                                } else {
                                    beta * c0.get(i, j)
                                };
                                let want = alpha * ab.get(i, j) + old;
                                let got = c.get(i, j);
                                assert!(
                                    (got - want).abs() <= tol,
                                    "{m}x{n}x{k} {ta}{tb} beta={beta}: C({i},{j}) = {got}, want {want}"
                                );
                            }
                        }
                        assert!(padding_unchanged(&c0, &c));
                    }
                }
            }
        }
    }

    /// The direct small-product path gives bitwise what faer's `matmul` (nano-gemm) gives,
    /// for every shape it takes, every transpose, padded views, `β` ∈ {0, 1, other} and data
    /// with cancellation, so Clarabel's iterates are the same on either path.
    #[test]
    fn small_products_are_bitwise_those_of_faer() {
        use faer::{Accum, MatMut, MatRef, Par};
        let mut rng = Rng::new(9);
        let mut checked = 0;
        for m in 1..=SMALL_PRODUCT_MAX + 1 {
            for n in 1..=SMALL_PRODUCT_MAX + 1 {
                for (k, case) in
                    (1..=SMALL_PRODUCT_MAX + 1).flat_map(|k| (0..12).map(move |c| (k, c)))
                {
                    let ta = [b'N', b'T'][case % 2];
                    let tb = [b'N', b'T'][(case / 2) % 2];
                    let beta = [0.0, 1.0, -0.7][case / 4];
                    let alpha = [1.0, -1.0, 0.3 + rng.uniform()][(m + k + case) % 3];
                    let (ra, ca) = if ta == b'T' { (k, m) } else { (m, k) };
                    let (rb, cb) = if tb == b'T' { (n, k) } else { (k, n) };
                    // entries of mixed magnitude and sign: rounding matters
                    let big =
                        |rng: &mut Rng| rng.uniform() * 10f64.powi((rng.next_u64() % 7) as i32 - 3);
                    let a = Cm::from_fn(ra, ca, 1, |_, _| 0.0);
                    let mut a = a;
                    let mut b = Cm::from_fn(rb, cb, 2, |_, _| 0.0);
                    for j in 0..ca {
                        for i in 0..ra {
                            a.set(i, j, big(&mut rng));
                        }
                    }
                    for j in 0..cb {
                        for i in 0..rb {
                            b.set(i, j, big(&mut rng));
                        }
                    }
                    let mut c = Cm::random(&mut rng, m, n, 1, f64::NAN);
                    let mut want = c.clone();
                    gemm(
                        ta, tb, m as i32, n as i32, k as i32, alpha, &a, &b, beta, &mut c,
                    );
                    // faer directly, as dgemm_ called it before the small path
                    for j in 0..n {
                        for i in 0..m {
                            let v = want.get(i, j);
                            want.set(i, j, if beta == 0.0 { 0.0 } else { beta * v });
                        }
                    }
                    let av = MatRef::from_column_major_slice_with_stride(&a.data, ra, ca, a.ld);
                    let bv = MatRef::from_column_major_slice_with_stride(&b.data, rb, cb, b.ld);
                    let av = if ta == b'T' { av.transpose() } else { av };
                    let bv = if tb == b'T' { bv.transpose() } else { bv };
                    let ld = want.ld;
                    let len = want.data.len();
                    let wv = MatMut::from_column_major_slice_with_stride_mut(
                        &mut want.data[..len],
                        m,
                        n,
                        ld,
                    );
                    let accum = if beta == 0.0 {
                        Accum::Replace
                    } else {
                        Accum::Add
                    };
                    faer::linalg::matmul::matmul(wv, accum, av, bv, alpha, Par::Seq);
                    for j in 0..n {
                        for i in 0..m {
                            assert_eq!(
                                c.get(i, j).to_bits(),
                                want.get(i, j).to_bits(),
                                "{m}x{n}x{k} {ta}{tb} alpha={alpha} beta={beta}: C({i},{j})"
                            );
                        }
                    }
                    checked += usize::from(small_product_available(m, n, k));
                }
            }
        }
        // on an x86-64 CPU with FMA the small path really ran (7³ shapes, 12 cases each)
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            assert_eq!(checked, 12 * (SMALL_PRODUCT_MAX - 1).pow(3));
        }
    }

    #[test]
    fn dgemm_alpha_zero_or_k_zero_scales_c_without_reading_a_b() {
        let mut rng = Rng::new(2);
        let a = Cm::new(5, 3, 5, f64::NAN);
        let b = Cm::new(3, 4, 3, f64::NAN);
        let c0 = Cm::random(&mut rng, 5, 4, 0, 0.0);
        let mut c = c0.clone();
        gemm(b'N', b'N', 5, 4, 3, 0.0, &a, &b, 2.0, &mut c);
        for j in 0..4 {
            for i in 0..5 {
                assert_eq!(c.get(i, j), 2.0 * c0.get(i, j));
            }
        }
        let mut c = c0.clone();
        gemm(b'N', b'N', 5, 4, 0, 1.5, &a, &b, -1.0, &mut c);
        for j in 0..4 {
            for i in 0..5 {
                assert_eq!(c.get(i, j), -c0.get(i, j));
            }
        }
        let mut c = Cm::new(5, 4, 5, f64::NAN);
        gemm(b'N', b'N', 5, 4, 3, 0.0, &a, &b, 0.0, &mut c);
        assert!(c.data.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn dgemm_bad_arguments_touch_nothing() {
        let mut rng = Rng::new(3);
        let a = Cm::random(&mut rng, 4, 4, 0, 0.0);
        let b = Cm::random(&mut rng, 4, 4, 0, 0.0);
        let c0 = Cm::random(&mut rng, 4, 4, 0, 0.0);
        let cases: [(u8, u8, i32, i32, i32); 5] = [
            (b'X', b'N', 4, 4, 4),
            (b'N', b'Q', 4, 4, 4),
            (b'N', b'N', -1, 4, 4),
            (b'N', b'N', 4, -2, 4),
            (b'N', b'N', 4, 4, -3),
        ];
        for (ta, tb, m, n, k) in cases {
            let mut c = c0.clone();
            gemm(ta, tb, m, n, k, 1.0, &a, &b, 0.0, &mut c);
            assert!(c.same_bits(&c0), "{ta} {tb} {m} {n} {k}");
        }
        // leading dimensions too small: lda < m (A is m × k for 'N'), ldb < k, ldc < m
        let mut c = c0.clone();
        gemm(b'N', b'N', 5, 4, 4, 1.0, &a, &b, 0.0, &mut c);
        assert!(c.same_bits(&c0));
        let mut c = c0.clone();
        gemm(b'N', b'N', 4, 4, 5, 1.0, &a, &b, 0.0, &mut c);
        assert!(c.same_bits(&c0));
        let mut c = c0.clone();
        gemm(b'T', b'T', 4, 5, 4, 1.0, &a, &b, 0.0, &mut c);
        assert!(c.same_bits(&c0));
    }

    /// A strided vector buffer: logical entries from `vals`, gaps hold `gap`.
    fn strided(vals: &[f64], inc: i32, gap: f64) -> Vec<f64> {
        let len = vals.len();
        let mut buf = vec![
            gap;
            if len == 0 {
                0
            } else {
                (len - 1) * inc.unsigned_abs() as usize + 1
            }
        ];
        for (i, &v) in vals.iter().enumerate() {
            buf[logical(i, len, inc)] = v;
        }
        buf
    }

    /// BLAS position of logical element `i` (negative increments walk backwards).
    fn logical(i: usize, len: usize, inc: i32) -> usize {
        let s = inc.unsigned_abs() as usize;
        if inc > 0 {
            i * s
        } else {
            (len - 1 - i) * s
        }
    }

    #[test]
    fn dgemv_matches_naive_with_strides_both_transposes() {
        let mut rng = Rng::new(4);
        for &(m, n) in &[(1, 1), (3, 5), (6, 2), (9, 9)] {
            for t in [b'N', b'T', b'c'] {
                for (incx, incy) in [(1, 1), (2, 3), (-1, 1), (-3, -2), (1, -1)] {
                    for beta in [0.0, 1.0, 0.5] {
                        let alpha = rng.uniform() * 3.0;
                        let a = Cm::random(&mut rng, m, n, 2, f64::NAN);
                        let tr = is_trans(t.to_ascii_uppercase());
                        let (lenx, leny) = if tr { (m, n) } else { (n, m) };
                        let xv: Vec<f64> = (0..lenx).map(|_| rng.uniform()).collect();
                        let yv: Vec<f64> = (0..leny)
                            .map(|_| if beta == 0.0 { f64::NAN } else { rng.uniform() })
                            .collect();
                        let x = strided(&xv, incx, f64::NAN);
                        let mut y = strided(&yv, incy, 777.0);
                        let (mi, ni, lda) = (m as i32, n as i32, a.ld_i32());
                        unsafe {
                            dgemv_(
                                &ch(t),
                                &mi,
                                &ni,
                                &alpha,
                                a.ptr(),
                                &lda,
                                x.as_ptr(),
                                &incx,
                                &beta,
                                y.as_mut_ptr(),
                                &incy,
                            )
                        };
                        let opa = op(&a, t);
                        for i in 0..leny {
                            let dot: f64 = (0..lenx).map(|l| opa.get(i, l) * xv[l]).sum();
                            let old = if beta == 0.0 { 0.0 } else { beta * yv[i] };
                            let want = alpha * dot + old;
                            let got = y[logical(i, leny, incy)];
                            let tol =
                                4.0 * EPS * (lenx as f64 + 2.0) * (alpha.abs() * lenx as f64 + 1.0);
                            assert!(
                                (got - want).abs() <= tol,
                                "{m}x{n} {t} inc {incx},{incy}: {got} vs {want}"
                            );
                        }
                        let touched: Vec<usize> =
                            (0..leny).map(|i| logical(i, leny, incy)).collect();
                        for (p, v) in y.iter().enumerate() {
                            if !touched.contains(&p) {
                                assert_eq!(*v, 777.0);
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn dgemv_bad_arguments_and_alpha_zero() {
        let a = Cm::new(3, 3, 3, f64::NAN);
        let x = [f64::NAN; 3];
        let y0 = [1.0, 2.0, 3.0];
        let (three, one, zero, bad_ld) = (3, 1, 0, 2);
        // alpha = 0, beta = 2: y scaled, A and x (NaN) unread
        let mut y = y0;
        unsafe {
            dgemv_(
                &ch(b'N'),
                &three,
                &three,
                &0.0,
                a.ptr(),
                &three,
                x.as_ptr(),
                &one,
                &2.0,
                y.as_mut_ptr(),
                &one,
            )
        };
        assert_eq!(y, [2.0, 4.0, 6.0]);
        for (t, lda, incx, incy) in [
            (b'Z', three, one, one),
            (b'N', bad_ld, one, one),
            (b'N', three, zero, one),
            (b'N', three, one, zero),
        ] {
            let mut y = y0;
            unsafe {
                dgemv_(
                    &ch(t),
                    &three,
                    &three,
                    &1.0,
                    a.ptr(),
                    &lda,
                    x.as_ptr(),
                    &incx,
                    &0.0,
                    y.as_mut_ptr(),
                    &incy,
                )
            };
            assert_eq!(y, y0);
        }
    }

    /// Symmetric matrix with the `uplo` triangle random and the other triangle NaN.
    fn half_symmetric(rng: &mut Rng, n: usize, upper: bool, pad: usize) -> (Cm, Cm) {
        let full = {
            let r = Cm::random(rng, n, n, 0, 0.0);
            Cm::from_fn(
                n,
                n,
                0,
                |i, j| if i <= j { r.get(i, j) } else { r.get(j, i) },
            )
        };
        let mut half = Cm::new(n, n, n + pad, f64::NAN);
        for j in 0..n {
            for i in 0..n {
                if (upper && i <= j) || (!upper && i >= j) {
                    half.set(i, j, full.get(i, j));
                }
            }
        }
        (full, half)
    }

    #[test]
    fn dsymv_reads_one_triangle_and_matches_naive() {
        let mut rng = Rng::new(5);
        for n in [1, 2, 4, 7, 12] {
            for uplo in [b'U', b'L', b'l'] {
                for (incx, incy) in [(1, 1), (2, -1), (-2, 3)] {
                    for beta in [0.0, -1.5] {
                        let alpha = rng.uniform();
                        let (full, half) =
                            half_symmetric(&mut rng, n, uplo.eq_ignore_ascii_case(&b'U'), 2);
                        let xv: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
                        let yv: Vec<f64> = (0..n)
                            .map(|_| if beta == 0.0 { f64::NAN } else { rng.uniform() })
                            .collect();
                        let x = strided(&xv, incx, f64::NAN);
                        let mut y = strided(&yv, incy, 777.0);
                        let (ni, lda) = (n as i32, half.ld_i32());
                        unsafe {
                            dsymv_(
                                &ch(uplo),
                                &ni,
                                &alpha,
                                half.ptr(),
                                &lda,
                                x.as_ptr(),
                                &incx,
                                &beta,
                                y.as_mut_ptr(),
                                &incy,
                            )
                        };
                        for i in 0..n {
                            let dot: f64 = (0..n).map(|l| full.get(i, l) * xv[l]).sum();
                            let want = alpha * dot + if beta == 0.0 { 0.0 } else { beta * yv[i] };
                            let got = y[logical(i, n, incy)];
                            assert!(
                                (got - want).abs() <= 8.0 * EPS * (n as f64 + 2.0),
                                "{got} vs {want}"
                            );
                        }
                    }
                }
            }
        }
        // bad uplo: y untouched
        let a = Cm::new(2, 2, 2, 1.0);
        let x = [1.0, 1.0];
        let mut y = [5.0, 6.0];
        unsafe {
            dsymv_(
                &ch(b'X'),
                &2,
                &1.0,
                a.ptr(),
                &2,
                x.as_ptr(),
                &1,
                &0.0,
                y.as_mut_ptr(),
                &1,
            )
        };
        assert_eq!(y, [5.0, 6.0]);
    }

    /// Checks the `uplo` triangle of `c` against `want` and that the rest of the storage
    /// (other triangle, padding) is bitwise as in `c0`.
    fn check_triangle(c: &Cm, c0: &Cm, want: &Cm, upper: bool, tol: f64, what: &str) {
        let n = c.rows;
        for j in 0..n {
            for i in 0..c.ld {
                let in_tri = i < n && if upper { i <= j } else { i >= j };
                if in_tri {
                    let (got, w) = (c.get(i, j), want.get(i, j));
                    assert!(
                        (got - w).abs() <= tol,
                        "{what}: C({i},{j}) = {got}, want {w}"
                    );
                } else {
                    assert_eq!(
                        c.get(i, j).to_bits(),
                        c0.get(i, j).to_bits(),
                        "{what}: ({i},{j}) touched"
                    );
                }
            }
        }
    }

    /// `C` with the `uplo` triangle random (or NaN when `beta = 0`), the other triangle
    /// a sentinel, padding NaN.
    fn tri_c(rng: &mut Rng, n: usize, upper: bool, nan_tri: bool) -> Cm {
        let mut c = Cm::new(n, n, n + 2, f64::NAN);
        for j in 0..n {
            for i in 0..n {
                let in_tri = if upper { i <= j } else { i >= j };
                let v = if !in_tri {
                    555.0
                } else if nan_tri {
                    f64::NAN
                } else {
                    rng.uniform()
                };
                c.set(i, j, v);
            }
        }
        c
    }

    #[test]
    fn dsyrk_writes_one_triangle_matching_naive() {
        let mut rng = Rng::new(6);
        for &(n, k) in &[(1, 1), (4, 3), (4, 4), (6, 9), (10, 2), (15, 15)] {
            for uplo in [b'U', b'L'] {
                for t in [b'N', b'T', b'C'] {
                    for beta in [0.0, 1.0, 0.3] {
                        let upper = uplo == b'U';
                        let alpha = 2.0 * rng.uniform();
                        let tr = is_trans(t);
                        let a = if tr {
                            Cm::random(&mut rng, k, n, 1, f64::NAN)
                        } else {
                            Cm::random(&mut rng, n, k, 3, f64::NAN)
                        };
                        let mut c = tri_c(&mut rng, n, upper, beta == 0.0);
                        let c0 = c.clone();
                        let (ni, ki, lda, ldc) = (n as i32, k as i32, a.ld_i32(), c.ld_i32());
                        unsafe {
                            dsyrk_(
                                &ch(uplo),
                                &ch(t),
                                &ni,
                                &ki,
                                &alpha,
                                a.ptr(),
                                &lda,
                                &beta,
                                c.ptr_mut(),
                                &ldc,
                            )
                        };
                        let opa = op(&a, t);
                        let aat = naive_mul(&opa, &opa.transpose());
                        let want = Cm::from_fn(n, n, 0, |i, j| {
                            alpha * aat.get(i, j)
                                + if beta == 0.0 {
                                    0.0
                                } else {
                                    beta * c0.get(i, j)
                                }
                        });
                        let tol = 4.0 * EPS * (k as f64 + 2.0) * (alpha.abs() * k as f64 + 1.0);
                        check_triangle(
                            &c,
                            &c0,
                            &want,
                            upper,
                            tol,
                            &format!("syrk {n}x{k} {uplo} {t} beta={beta}"),
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn dsyrk_alpha_zero_and_bad_arguments() {
        let a = Cm::new(3, 3, 3, f64::NAN);
        let mut rng = Rng::new(7);
        let c0 = tri_c(&mut rng, 3, true, false);
        let mut c = c0.clone();
        unsafe {
            dsyrk_(
                &ch(b'U'),
                &ch(b'N'),
                &3,
                &3,
                &0.0,
                a.ptr(),
                &3,
                &0.0,
                c.ptr_mut(),
                &c0.ld_i32(),
            )
        };
        check_triangle(&c, &c0, &Cm::new(3, 3, 3, 0.0), true, 0.0, "alpha=0 beta=0");
        for (u, t, n, lda) in [
            (b'X', b'N', 3, 3),
            (b'U', b'Y', 3, 3),
            (b'U', b'N', -1, 3),
            (b'U', b'N', 3, 2),
        ] {
            let mut c = c0.clone();
            unsafe {
                dsyrk_(
                    &ch(u),
                    &ch(t),
                    &n,
                    &3,
                    &1.0,
                    a.ptr(),
                    &lda,
                    &0.0,
                    c.ptr_mut(),
                    &c0.ld_i32(),
                )
            };
            assert!(c.same_bits(&c0));
        }
    }

    #[test]
    fn dsyr2k_writes_one_triangle_matching_naive() {
        let mut rng = Rng::new(8);
        for &(n, k) in &[(1, 1), (3, 2), (4, 4), (7, 5), (12, 3)] {
            for uplo in [b'U', b'L'] {
                for t in [b'N', b'T'] {
                    for beta in [0.0, 1.0, -2.0] {
                        let upper = uplo == b'U';
                        let alpha = rng.uniform();
                        let tr = is_trans(t);
                        let (r, cc) = if tr { (k, n) } else { (n, k) };
                        let a = Cm::random(&mut rng, r, cc, 2, f64::NAN);
                        let b = Cm::random(&mut rng, r, cc, 1, f64::NAN);
                        let mut c = tri_c(&mut rng, n, upper, beta == 0.0);
                        let c0 = c.clone();
                        let (ni, ki, lda, ldb, ldc) =
                            (n as i32, k as i32, a.ld_i32(), b.ld_i32(), c.ld_i32());
                        unsafe {
                            dsyr2k_(
                                &ch(uplo),
                                &ch(t),
                                &ni,
                                &ki,
                                &alpha,
                                a.ptr(),
                                &lda,
                                b.ptr(),
                                &ldb,
                                &beta,
                                c.ptr_mut(),
                                &ldc,
                            )
                        };
                        let (oa, ob) = (op(&a, t), op(&b, t));
                        let abt = naive_mul(&oa, &ob.transpose());
                        let want = Cm::from_fn(n, n, 0, |i, j| {
                            alpha * (abt.get(i, j) + abt.get(j, i))
                                + if beta == 0.0 {
                                    0.0
                                } else {
                                    beta * c0.get(i, j)
                                }
                        });
                        let tol = 8.0 * EPS * (k as f64 + 2.0) * (alpha.abs() * k as f64 + 2.0);
                        check_triangle(
                            &c,
                            &c0,
                            &want,
                            upper,
                            tol,
                            &format!("syr2k {n}x{k} {uplo} {t} beta={beta}"),
                        );
                    }
                }
            }
        }
        // Clarabel's own unit example: upper triangle only, C = 2(ABᵀ + BAᵀ) + I
        let a = Cm::from_fn(3, 2, 0, |i, j| [[1., -5.], [-4., 3.], [2., 6.]][i][j]);
        let b = Cm::from_fn(3, 2, 0, |i, j| [[4., 5.], [2., -2.], [-3., -2.]][i][j]);
        let mut c = identity(3);
        unsafe {
            dsyr2k_(
                &ch(b'U'),
                &ch(b'N'),
                &3,
                &2,
                &2.0,
                a.ptr(),
                &3,
                b.ptr(),
                &3,
                &1.0,
                c.ptr_mut(),
                &3,
            )
        };
        let want = [[-83., 22., 90.], [0., -55., -4.], [0., 0., -71.]];
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(c.get(i, j), want[i][j]);
            }
        }
    }
}
