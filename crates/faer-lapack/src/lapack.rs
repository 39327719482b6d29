//! LAPACK drivers: `dpotrf_`, `dpotrs_`, `dsyevr_`, `dgesdd_`, `dgesvd_`, `dgesv_`.
//!
//! Every routine validates its arguments in LAPACK's order and reports the first bad
//! one as `info = −i` without touching memory. Workspace arrays are never needed:
//! a workspace query (`lwork = −1`) reports `1` and any `lwork ≥ 1` is accepted;
//! scratch memory comes from a reused per-thread buffer.

use core::ffi::{c_char, c_int};

use faer::dyn_stack::{MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::lu::partial_pivoting as plu;
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::prelude::{Reborrow, ReborrowMut};
use faer::{ColMut, MatMut, MatRef, Par};

use crate::abi::{chr, extent, guard_lapack, int, mat_mut, mat_ref, slice_mut, with_scratch};

/// `Some(x as usize)` for `x ≥ lo`, else `None` (a failed argument check).
fn at_least(x: Option<c_int>, lo: c_int) -> Option<usize> {
    match x {
        Some(v) if v >= lo => Some(v as usize),
        _ => None,
    }
}

/// `true` when every entry of the `m × n` column-major matrix is finite.
fn all_finite(a: MatRef<'_, f64>) -> bool {
    (0..a.ncols()).all(|j| a.col(j).iter().all(|v| v.is_finite()))
}

/// `true` when every entry of the `uplo` triangle of the `n × n` matrix is finite.
fn triangle_finite(a: MatRef<'_, f64>, upper: bool) -> bool {
    let n = a.nrows();
    (0..n).all(|j| {
        let rows = if upper { 0..j + 1 } else { j..n };
        rows.into_iter().all(|i| a[(i, j)].is_finite())
    })
}

/// Cholesky factorization of a symmetric positive definite matrix (LAPACK `DPOTRF`).
///
/// On entry the `uplo` triangle (`'U'` or `'L'`) of the `n × n` column-major `A`
/// (`lda ≥ max(1, n)`) holds the matrix; on success (`info = 0`) that triangle holds
/// `U` with `A = UᵀU` (`'U'`) or `L` with `A = LLᵀ` (`'L'`).
///
/// Guarantees: the strictly other triangle is never read or written. `info = i > 0`
/// when the leading minor of order `i` is not positive definite — a pivot that is
/// `≤ 0`, NaN or infinite counts as not positive definite — and then `A` is left
/// unchanged (LAPACK leaves a partial factor; callers must not rely on either).
/// Computed by faer's `llt` in a scratch copy, sequentially.
///
/// # Safety
/// Pointers must be valid for the extents the LAPACK interface implies.
#[no_mangle]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    guard_lapack(info, || {
        let u = chr(uplo);
        if u != b'U' && u != b'L' {
            return -1;
        }
        let Some(n) = at_least(int(n), 0) else {
            return -2;
        };
        let Some(lda) = at_least(int(lda), n.max(1) as c_int) else {
            return -4;
        };
        if n == 0 {
            return 0;
        }
        if a.is_null() {
            return -3;
        }
        let upper = u == b'U';
        let a = slice_mut(a, extent(n, n, lda));
        let params = Default::default();
        let req = StackReq::new::<f64>(n * n).and(llt::factor::cholesky_in_place_scratch::<f64>(
            n,
            Par::Seq,
            params,
        ));
        with_scratch(req, |stack| {
            let (mut buf, stack) = stack.make_with(n * n, |_| 0.0f64);
            // The factorization works in a copy: faer does not document that it leaves
            // the strictly upper part of its input alone, and the caller's other
            // triangle must stay untouched (Clarabel relies on it staying zero).
            for j in 0..n {
                for i in j..n {
                    buf[i + j * n] = if upper {
                        a[j + i * lda]
                    } else {
                        a[i + j * lda]
                    };
                }
            }
            let l = MatMut::from_column_major_slice_mut(&mut buf, n, n);
            match llt::factor::cholesky_in_place(l, Default::default(), Par::Seq, stack, params) {
                Ok(_) => {
                    for j in 0..n {
                        for i in j..n {
                            let v = buf[i + j * n];
                            if upper {
                                a[j + i * lda] = v;
                            } else {
                                a[i + j * lda] = v;
                            }
                        }
                    }
                    0
                }
                Err(llt::factor::LltError::NonPositivePivot { index }) => (index + 1) as c_int,
            }
        })
    })
}

/// Solves `A·X = B` with the Cholesky factor from [`dpotrf_`] (LAPACK `DPOTRS`).
///
/// `A` (`n × n`, `lda ≥ max(1, n)`) holds `U` (`'U'`) or `L` (`'L'`) in its `uplo`
/// triangle — only that triangle is read; `B` (`n × nrhs`, `ldb ≥ max(1, n)`) is
/// overwritten by `X`. Triangular solves by faer, sequentially. Like LAPACK it does not
/// check the factor for zero pivots.
///
/// # Safety
/// Pointers must be valid for the extents the LAPACK interface implies; `B` must not
/// overlap `A`.
#[no_mangle]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    guard_lapack(info, || {
        let u = chr(uplo);
        if u != b'U' && u != b'L' {
            return -1;
        }
        let Some(n) = at_least(int(n), 0) else {
            return -2;
        };
        let Some(nrhs) = at_least(int(nrhs), 0) else {
            return -3;
        };
        let Some(lda) = at_least(int(lda), n.max(1) as c_int) else {
            return -5;
        };
        let Some(ldb) = at_least(int(ldb), n.max(1) as c_int) else {
            return -7;
        };
        if n == 0 || nrhs == 0 {
            return 0;
        }
        if a.is_null() {
            return -4;
        }
        if b.is_null() {
            return -6;
        }
        let av = mat_ref(a, n, n, lda);
        // A = UᵀU: Uᵀ is the lower factor, read through a transposed view.
        let l = if u == b'U' { av.transpose() } else { av };
        let bv = mat_mut(b, n, nrhs, ldb);
        llt::solve::solve_in_place(l, bv, Par::Seq, MemStack::new(&mut []));
        0
    })
}

/// All eigenvalues, and optionally eigenvectors, of a symmetric matrix (LAPACK
/// `DSYEVR`), restricted to `range = 'A'`.
///
/// `jobz = 'N'` computes eigenvalues only, `'V'` also eigenvectors; `uplo` (`'U'`/`'L'`)
/// selects the triangle of the `n × n` `A` (`lda ≥ max(1, n)`) that is read. On success
/// `m = n`, `w[0..n]` holds the eigenvalues in ascending order and, for `'V'`, the
/// columns of `Z` (`ldz ≥ n`) are orthonormal eigenvectors in the same order, with
/// `isuppz[2i], isuppz[2i+1]` the first and last (1-based) nonzero row of column `i`.
///
/// Contract and deviations from LAPACK:
/// - `range = 'V'` or `'I'` is not supported and reported as `info = −2`; `vl`, `vu`,
///   `il`, `iu` and `abstol` are never read (faer picks its own tolerance).
/// - A workspace query (`lwork = −1` or `liwork = −1`) writes `1` to `work[0]` and
///   `iwork[0]` and touches nothing else; any `lwork, liwork ≥ 1` is accepted.
/// - With `jobz = 'N'`, `Z` and `isuppz` are never written (a 1-element `Z` is fine).
/// - `A` is not modified (LAPACK destroys it).
/// - If the referenced triangle contains NaN or ±∞, `w` (and `Z` for `'V'`) is filled
///   with NaN, `m = n` and `info = 0`, so the caller's own NaN checks decide.
/// - `info = 1` if faer's QR iteration does not converge.
///
/// # Safety
/// Pointers must be valid for the extents the LAPACK interface implies; outputs must
/// not overlap `A` or each other.
#[no_mangle]
pub unsafe extern "C" fn dsyevr_(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    vl: *const f64,
    vu: *const f64,
    il: *const c_int,
    iu: *const c_int,
    abstol: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
    info: *mut c_int,
) {
    let _ = (vl, vu, il, iu, abstol);
    guard_lapack(info, || {
        let jz = chr(jobz);
        if jz != b'N' && jz != b'V' {
            return -1;
        }
        let wantz = jz == b'V';
        if chr(range) != b'A' {
            return -2;
        }
        let ul = chr(uplo);
        if ul != b'U' && ul != b'L' {
            return -3;
        }
        let Some(n) = at_least(int(n), 0) else {
            return -4;
        };
        let Some(lda) = at_least(int(lda), n.max(1) as c_int) else {
            return -6;
        };
        let min_ldz = if wantz { n.max(1) } else { 1 } as c_int;
        let Some(ldz) = at_least(int(ldz), min_ldz) else {
            return -15;
        };
        let (Some(lwork), Some(liwork)) = (int(lwork), int(liwork)) else {
            return if int(lwork).is_none() { -18 } else { -20 };
        };
        let query = lwork == -1 || liwork == -1;
        if !query && lwork < 1 {
            return -18;
        }
        if !query && liwork < 1 {
            return -20;
        }
        if work.is_null() {
            return -17;
        }
        if iwork.is_null() {
            return -19;
        }
        *work = 1.0;
        *iwork = 1;
        if query {
            return 0;
        }
        if m.is_null() {
            return -12;
        }
        if n == 0 {
            *m = 0;
            return 0;
        }
        if a.is_null() {
            return -5;
        }
        if w.is_null() {
            return -13;
        }
        if wantz && z.is_null() {
            return -14;
        }
        if wantz && isuppz.is_null() {
            return -16;
        }
        let upper = ul == b'U';
        let av = mat_ref(a, n, n, lda);
        let ws = slice_mut(w, n);
        let mut zv = if wantz {
            Some(mat_mut(z, n, n, ldz))
        } else {
            None
        };
        if !triangle_finite(av, upper) {
            ws.fill(f64::NAN);
            if let Some(zv) = zv.as_mut() {
                zv.fill(f64::NAN);
            }
        } else {
            // faer reads the lower triangle; the upper one is the lower of Aᵀ.
            let lower = if upper { av.transpose() } else { av };
            let compute = if wantz {
                ComputeEigenvectors::Yes
            } else {
                ComputeEigenvectors::No
            };
            let params = Default::default();
            let req = evd::self_adjoint_evd_scratch::<f64>(n, compute, Par::Seq, params);
            let s = ColMut::from_slice_mut(ws).as_diagonal_mut();
            let zr = zv.as_mut().map(|z| z.rb_mut());
            let done = with_scratch(req, |stack| {
                evd::self_adjoint_evd(lower, s, zr, Par::Seq, stack, params)
            });
            if done.is_err() {
                return 1;
            }
        }
        *m = n as c_int;
        if let Some(zv) = zv {
            let sup = slice_mut(isuppz, 2 * n);
            for j in 0..n {
                let col = zv.rb().col(j);
                let first = (0..n).find(|&i| col[i] != 0.0);
                let last = (0..n).rev().find(|&i| col[i] != 0.0);
                let (lo, hi) = match (first, last) {
                    (Some(lo), Some(hi)) => (lo + 1, hi + 1),
                    _ => (1, n),
                };
                sup[2 * j] = lo as c_int;
                sup[2 * j + 1] = hi as c_int;
            }
        }
        0
    })
}

/// Where an SVD factor goes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Dest {
    /// not computed
    Skip,
    /// into the caller's array with this leading dimension
    Array(*mut f64, usize),
    /// over the input matrix `A` (job `'O'`)
    OverA,
}

/// Shared SVD driver: `A` is `m × n` (`mn = min(m, n) > 0`), `u_full`/`vt_full` choose
/// `m` columns of `U` / `n` rows of `Vᵀ` instead of `mn`. Returns 0, or 1 if faer's
/// iteration does not converge.
#[allow(clippy::too_many_arguments)]
unsafe fn svd_into(
    m: usize,
    n: usize,
    a: *mut f64,
    lda: usize,
    s: *mut f64,
    u_dest: Dest,
    u_full: bool,
    vt_dest: Dest,
    vt_full: bool,
) -> c_int {
    let mn = m.min(n);
    let ucols = if u_full { m } else { mn };
    let vtrows = if vt_full { n } else { mn };
    let job = |d: Dest, full: bool| match (d, full) {
        (Dest::Skip, _) => ComputeSvdVectors::No,
        (_, true) => ComputeSvdVectors::Full,
        (_, false) => ComputeSvdVectors::Thin,
    };
    let (ju, jv) = (job(u_dest, u_full), job(vt_dest, vt_full));
    let (want_u, want_v) = (u_dest != Dest::Skip, vt_dest != Dest::Skip);
    let params = Default::default();
    let req = StackReq::all_of(&[
        StackReq::new::<f64>(if want_u { m * ucols } else { 0 }),
        StackReq::new::<f64>(if want_v { n * vtrows } else { 0 }),
        svd::svd_scratch::<f64>(m, n, ju, jv, Par::Seq, params),
    ]);
    let ss = slice_mut(s, mn);
    with_scratch(req, |stack| {
        let (mut ubuf, stack) = stack.make_with(if want_u { m * ucols } else { 0 }, |_| 0.0);
        let (mut vbuf, stack) = stack.make_with(if want_v { n * vtrows } else { 0 }, |_| 0.0);
        let uv = want_u.then(|| MatMut::from_column_major_slice_mut(&mut ubuf, m, ucols));
        let vv = want_v.then(|| MatMut::from_column_major_slice_mut(&mut vbuf, n, vtrows));
        let sv = ColMut::from_slice_mut(ss).as_diagonal_mut();
        let done = {
            let av = mat_ref(a, m, n, lda);
            svd::svd(av, sv, uv, vv, Par::Seq, stack, params)
        };
        if done.is_err() {
            return 1;
        }
        // A is no longer read: the factors may now overwrite it.
        let target = |d: Dest| match d {
            Dest::Array(p, ld) => Some((p, ld)),
            Dest::OverA => Some((a, lda)),
            Dest::Skip => None,
        };
        if let Some((p, ld)) = target(u_dest) {
            let dst = slice_mut(p, extent(m, ucols, ld));
            for j in 0..ucols {
                dst[j * ld..j * ld + m].copy_from_slice(&ubuf[j * m..(j + 1) * m]);
            }
        }
        if let Some((p, ld)) = target(vt_dest) {
            // faer returns V (n × vtrows); LAPACK wants Vᵀ (vtrows × n).
            let dst = slice_mut(p, extent(vtrows, n, ld));
            for j in 0..n {
                for i in 0..vtrows {
                    dst[i + j * ld] = vbuf[j + i * n];
                }
            }
        }
        0
    })
}

/// Singular value decomposition `A = U·Σ·Vᵀ` (LAPACK `DGESDD`).
///
/// `A` is `m × n` (`lda ≥ max(1, m)`). `jobz`: `'A'` all `m` columns of `U` and `n`
/// rows of `Vᵀ`; `'S'` the first `min(m, n)` of each; `'O'` as LAPACK (the thin `U`
/// over `A` when `m ≥ n` with `Vᵀ` `n × n` in `VT`, else `U` `m × m` in `U` and the
/// thin `Vᵀ` over `A`); `'N'` singular values only. `s` gets the `min(m, n)` singular
/// values, nonnegative and sorted nonincreasing.
///
/// Contract and deviations from LAPACK: the workspace query (`lwork = −1`) writes `1`
/// to `work[0]` and touches nothing else; any `lwork ≥ 1` is accepted and `iwork` is
/// never used. `A` is not modified unless `jobz = 'O'`. As in LAPACK ≥ 3.7, a NaN (here
/// also ±∞) in `A` gives `info = −4`; `info = 1` if faer's iteration does not converge.
/// Computed by faer's SVD, sequentially.
///
/// # Safety
/// Pointers must be valid for the extents the LAPACK interface implies; outputs must
/// not overlap `A` or each other.
#[no_mangle]
pub unsafe extern "C" fn dgesdd_(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    info: *mut c_int,
) {
    let _ = iwork;
    guard_lapack(info, || {
        let jz = chr(jobz);
        if !matches!(jz, b'A' | b'S' | b'O' | b'N') {
            return -1;
        }
        let Some(m) = at_least(int(m), 0) else {
            return -2;
        };
        let Some(n) = at_least(int(n), 0) else {
            return -3;
        };
        let mn = m.min(n);
        let Some(lda) = at_least(int(lda), m.max(1) as c_int) else {
            return -5;
        };
        let u_needed = jz == b'A' || jz == b'S' || (jz == b'O' && m < n);
        let Some(ldu) = at_least(int(ldu), if u_needed { m.max(1) } else { 1 } as c_int) else {
            return -8;
        };
        let min_ldvt = match jz {
            b'A' => n.max(1),
            b'S' => mn.max(1),
            b'O' if m >= n => n.max(1),
            _ => 1,
        };
        let Some(ldvt) = at_least(int(ldvt), min_ldvt as c_int) else {
            return -10;
        };
        let Some(lwork) = int(lwork) else {
            return -12;
        };
        if lwork < 1 && lwork != -1 {
            return -12;
        }
        if work.is_null() {
            return -11;
        }
        *work = 1.0;
        if lwork == -1 || mn == 0 {
            return 0;
        }
        if a.is_null() {
            return -4;
        }
        if s.is_null() {
            return -6;
        }
        let vt_needed = jz == b'A' || jz == b'S' || (jz == b'O' && m >= n);
        if u_needed && u.is_null() {
            return -7;
        }
        if vt_needed && vt.is_null() {
            return -9;
        }
        if !all_finite(mat_ref(a, m, n, lda)) {
            return -4;
        }
        let (ud, vd) = match jz {
            b'N' => (Dest::Skip, Dest::Skip),
            b'O' if m >= n => (Dest::OverA, Dest::Array(vt, ldvt)),
            b'O' => (Dest::Array(u, ldu), Dest::OverA),
            _ => (Dest::Array(u, ldu), Dest::Array(vt, ldvt)),
        };
        let full = jz == b'A';
        svd_into(m, n, a, lda, s, ud, full, vd, full)
    })
}

/// Singular value decomposition `A = U·Σ·Vᵀ` (LAPACK `DGESVD`).
///
/// `A` is `m × n` (`lda ≥ max(1, m)`). `jobu` / `jobvt`: `'A'` all `m` columns of `U` /
/// all `n` rows of `Vᵀ`; `'S'` the first `min(m, n)`; `'O'` the first `min(m, n)` over
/// `A` (not both `'O'`, `info = −2`); `'N'` none. `s` gets the `min(m, n)` singular
/// values, nonnegative and sorted nonincreasing.
///
/// Contract and deviations from LAPACK: the workspace query (`lwork = −1`) writes `1`
/// to `work[0]` and touches nothing else; any `lwork ≥ 1` is accepted. `A` is not
/// modified unless a job is `'O'`. A NaN or ±∞ in `A` gives `info = −5` (the position
/// of `A`; reference LAPACK has no such check); `info = 1` if faer's iteration does not
/// converge. Computed by faer's SVD, sequentially.
///
/// # Safety
/// Pointers must be valid for the extents the LAPACK interface implies; outputs must
/// not overlap `A` or each other.
#[no_mangle]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    info: *mut c_int,
) {
    guard_lapack(info, || {
        let (ju, jv) = (chr(jobu), chr(jobvt));
        if !matches!(ju, b'A' | b'S' | b'O' | b'N') {
            return -1;
        }
        if !matches!(jv, b'A' | b'S' | b'O' | b'N') || (ju == b'O' && jv == b'O') {
            return -2;
        }
        let Some(m) = at_least(int(m), 0) else {
            return -3;
        };
        let Some(n) = at_least(int(n), 0) else {
            return -4;
        };
        let mn = m.min(n);
        let Some(lda) = at_least(int(lda), m.max(1) as c_int) else {
            return -6;
        };
        let u_array = ju == b'A' || ju == b'S';
        let Some(ldu) = at_least(int(ldu), if u_array { m.max(1) } else { 1 } as c_int) else {
            return -9;
        };
        let min_ldvt = match jv {
            b'A' => n.max(1),
            b'S' => mn.max(1),
            _ => 1,
        };
        let Some(ldvt) = at_least(int(ldvt), min_ldvt as c_int) else {
            return -11;
        };
        let Some(lwork) = int(lwork) else {
            return -13;
        };
        if lwork < 1 && lwork != -1 {
            return -13;
        }
        if work.is_null() {
            return -12;
        }
        *work = 1.0;
        if lwork == -1 || mn == 0 {
            return 0;
        }
        if a.is_null() {
            return -5;
        }
        if s.is_null() {
            return -7;
        }
        let vt_array = jv == b'A' || jv == b'S';
        if u_array && u.is_null() {
            return -8;
        }
        if vt_array && vt.is_null() {
            return -10;
        }
        if !all_finite(mat_ref(a, m, n, lda)) {
            return -5;
        }
        let dest = |job: u8, p: *mut f64, ld: usize| match job {
            b'A' | b'S' => Dest::Array(p, ld),
            b'O' => Dest::OverA,
            _ => Dest::Skip,
        };
        svd_into(
            m,
            n,
            a,
            lda,
            s,
            dest(ju, u, ldu),
            ju == b'A',
            dest(jv, vt, ldvt),
            jv == b'A',
        )
    })
}

/// Solves `A·X = B` by LU factorization with partial pivoting (LAPACK `DGESV`).
///
/// `A` (`n × n`, `lda ≥ max(1, n)`) is overwritten by the factors `L` (unit lower,
/// diagonal not stored) and `U` of `P·A = L·U`; `ipiv[i]` (1-based) is the row that
/// row `i` was interchanged with, in order, exactly as LAPACK's `DGETRF` reports it;
/// `B` (`n × nrhs`, `ldb ≥ max(1, n)`) is overwritten by `X`.
///
/// Guarantees: `info = i > 0` when `U(i, i)` is exactly zero (the first such `i`);
/// then `B` is not modified, and entries of `L` and `U` after that pivot are
/// unspecified (faer continues with non-finite values where LAPACK skips the scaling).
/// Computed by faer's partial-pivoting LU, sequentially.
///
/// # Safety
/// Pointers must be valid for the extents the LAPACK interface implies; `A`, `B` and
/// `ipiv` must not overlap.
#[no_mangle]
pub unsafe extern "C" fn dgesv_(
    n: *const c_int,
    nrhs: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    ipiv: *mut c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    guard_lapack(info, || {
        let Some(n) = at_least(int(n), 0) else {
            return -1;
        };
        let Some(nrhs) = at_least(int(nrhs), 0) else {
            return -2;
        };
        let Some(lda) = at_least(int(lda), n.max(1) as c_int) else {
            return -4;
        };
        let Some(ldb) = at_least(int(ldb), n.max(1) as c_int) else {
            return -7;
        };
        if n == 0 {
            return 0;
        }
        if a.is_null() {
            return -3;
        }
        if ipiv.is_null() {
            return -5;
        }
        if nrhs > 0 && b.is_null() {
            return -6;
        }
        let params = Default::default();
        let req = StackReq::all_of(&[
            StackReq::new::<usize>(n).array(4),
            plu::factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, params),
            plu::solve::solve_in_place_scratch::<usize, f64>(n, nrhs, Par::Seq),
        ]);
        let ipiv = slice_mut(ipiv, n);
        with_scratch(req, |stack| {
            let (mut perm, stack) = stack.make_with(n, |i| i);
            let (mut perm_inv, stack) = stack.make_with(n, |i| i);
            let (mut row_at, stack) = stack.make_with(n, |i| i);
            let (mut pos_of, stack) = stack.make_with(n, |i| i);
            let mut lu = mat_mut(a, n, n, lda);
            let (_, p) = plu::factor::lu_in_place(
                lu.rb_mut(),
                &mut perm,
                &mut perm_inv,
                Par::Seq,
                stack,
                params,
            );
            // faer reports the permutation (row i of P·A is row perm[i] of A); LAPACK
            // reports the interchanges. Replaying GEPP's swaps recovers them uniquely:
            // step i brings row perm[i] from its current position (≥ i) to i.
            let fwd = p.arrays().0;
            for i in 0..n {
                let src = pos_of[fwd[i]];
                ipiv[i] = (src + 1) as c_int;
                let (ri, rs) = (row_at[i], row_at[src]);
                row_at.swap(i, src);
                pos_of[ri] = src;
                pos_of[rs] = i;
            }
            let lu = lu.rb();
            if let Some(i) = (0..n).find(|&i| lu[(i, i)] == 0.0) {
                return (i + 1) as c_int;
            }
            if nrhs > 0 {
                let bv = mat_mut(b, n, nrhs, ldb);
                plu::solve::solve_in_place(lu, lu, p, bv, Par::Seq, stack);
            }
            0
        })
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

    fn potrf(uplo: u8, a: &mut Cm) -> c_int {
        let (n, lda, mut info) = (a.rows as c_int, a.ld_i32(), 99);
        unsafe { dpotrf_(&ch(uplo), &n, a.ptr_mut(), &lda, &mut info) };
        info
    }

    fn potrs(uplo: u8, a: &Cm, b: &mut Cm) -> c_int {
        let (n, nrhs, lda, ldb, mut info) =
            (a.rows as c_int, b.cols as c_int, a.ld_i32(), b.ld_i32(), 99);
        unsafe {
            dpotrs_(
                &ch(uplo),
                &n,
                &nrhs,
                a.ptr(),
                &lda,
                b.ptr_mut(),
                &ldb,
                &mut info,
            )
        };
        info
    }

    /// A random SPD matrix `MᵀM + n·10⁻²·I`.
    fn random_spd(rng: &mut Rng, n: usize) -> Cm {
        let m = Cm::random(rng, n, n, 0, 0.0);
        let mut a = naive_mul(&m.transpose(), &m);
        for i in 0..n {
            a.set(i, i, a.get(i, i) + 0.01 * n as f64);
        }
        a
    }

    /// `a` in padded storage with the `uplo` triangle copied and everything else NaN.
    fn one_triangle(a: &Cm, upper: bool, pad: usize) -> Cm {
        let n = a.rows;
        let mut h = Cm::new(n, n, n + pad, f64::NAN);
        for j in 0..n {
            for i in 0..n {
                if (upper && i <= j) || (!upper && i >= j) {
                    h.set(i, j, a.get(i, j));
                }
            }
        }
        h
    }

    /// The factor stored in the `uplo` triangle, as a lower-triangular `L` with `A = LLᵀ`.
    fn lower_factor(f: &Cm, upper: bool) -> Cm {
        let n = f.rows;
        Cm::from_fn(n, n, 0, |i, j| match (i >= j, upper) {
            (false, _) => 0.0,
            (true, true) => f.get(j, i),
            (true, false) => f.get(i, j),
        })
    }

    /// Entries outside the `uplo` triangle (other triangle and padding) are bitwise equal.
    fn outside_triangle_unchanged(before: &Cm, after: &Cm, upper: bool) -> bool {
        let n = before.rows;
        (0..n).all(|j| {
            (0..before.ld).all(|i| {
                let inside = i < n && if upper { i <= j } else { i >= j };
                inside || before.get(i, j).to_bits() == after.get(i, j).to_bits()
            })
        })
    }

    #[test]
    fn dpotrf_factors_spd_both_uplo_and_never_touches_other_triangle() {
        let mut rng = Rng::new(11);
        for n in [1, 2, 3, 4, 5, 8, 10, 17, 40] {
            for uplo in [b'U', b'L', b'u', b'l'] {
                let upper = uplo.eq_ignore_ascii_case(&b'U');
                let a = random_spd(&mut rng, n);
                let mut f = one_triangle(&a, upper, 2);
                let f0 = f.clone();
                assert_eq!(potrf(uplo, &mut f), 0, "n={n} {uplo}");
                assert!(
                    outside_triangle_unchanged(&f0, &f, upper),
                    "n={n} {uplo}: other triangle touched"
                );
                let l = lower_factor(&f, upper);
                assert!((0..n).all(|i| l.get(i, i) > 0.0));
                let r = sub(&naive_mul(&l, &l.transpose()), &a).norm_max();
                assert!(
                    r <= 10.0 * EPS * n as f64 * a.norm_max(),
                    "n={n} {uplo}: residual {r}"
                );
            }
        }
    }

    #[test]
    fn dpotrf_hilbert_is_factored_to_backward_accuracy() {
        for n in [4, 8, 11] {
            for upper in [true, false] {
                let a = hilbert(n);
                let mut f = one_triangle(&a, upper, 1);
                assert_eq!(potrf(if upper { b'U' } else { b'L' }, &mut f), 0);
                let l = lower_factor(&f, upper);
                let r = sub(&naive_mul(&l, &l.transpose()), &a).norm_max();
                assert!(
                    r <= 10.0 * EPS * n as f64 * a.norm_max(),
                    "hilbert {n}: {r}"
                );
            }
        }
    }

    #[test]
    fn dpotrf_reports_first_non_pd_leading_minor_and_leaves_a_unchanged() {
        let mut rng = Rng::new(12);
        let n = 6;
        // A = L·D·Lᵀ with unit lower L and D = diag(1, 1, 1, −1, 1, 1): minors 1..3 are PD,
        // the 4th is not.
        let mut l = identity(n);
        for j in 0..n {
            for i in j + 1..n {
                l.set(i, j, rng.uniform());
            }
        }
        let d = [1.0, 1.0, 1.0, -1.0, 1.0, 1.0];
        let ld = Cm::from_fn(n, n, 0, |i, j| l.get(i, j) * d[j]);
        let a = naive_mul(&ld, &l.transpose());
        for upper in [true, false] {
            let uplo = if upper { b'U' } else { b'L' };
            let mut f = one_triangle(&a, upper, 1);
            let f0 = f.clone();
            assert_eq!(potrf(uplo, &mut f), 4);
            assert!(f.same_bits(&f0), "A modified on failure");
            // NaN on the diagonal: the minor of that order is not PD
            let mut g = one_triangle(&random_spd(&mut rng, n), upper, 0);
            g.set(2, 2, f64::NAN);
            assert_eq!(potrf(uplo, &mut g), 3);
            // NaN off the diagonal (row 4, column 1) poisons pivot 5
            let mut h = one_triangle(&random_spd(&mut rng, n), upper, 0);
            if upper {
                h.set(1, 4, f64::NAN);
            } else {
                h.set(4, 1, f64::NAN);
            }
            assert_eq!(potrf(uplo, &mut h), 5);
            // zero matrix: the first minor already fails
            let mut z = Cm::new(n, n, n, 0.0);
            assert_eq!(potrf(uplo, &mut z), 1);
        }
    }

    #[test]
    fn dpotrf_bad_arguments_report_position_and_touch_nothing() {
        let a0 = hilbert(4);
        let mut a = a0.clone();
        let (mut info, n, bad_n, lda, bad_lda) = (0, 4, -1, 4, 3);
        unsafe { dpotrf_(&ch(b'X'), &n, a.ptr_mut(), &lda, &mut info) };
        assert_eq!(info, -1);
        unsafe { dpotrf_(&ch(b'L'), &bad_n, a.ptr_mut(), &lda, &mut info) };
        assert_eq!(info, -2);
        unsafe { dpotrf_(&ch(b'L'), &n, a.ptr_mut(), &bad_lda, &mut info) };
        assert_eq!(info, -4);
        unsafe { dpotrf_(&ch(b'L'), &n, core::ptr::null_mut(), &lda, &mut info) };
        assert_eq!(info, -3);
        assert!(a.same_bits(&a0));
        let zero = 0;
        unsafe { dpotrf_(&ch(b'L'), &zero, core::ptr::null_mut(), &1, &mut info) };
        assert_eq!(info, 0);
    }

    #[test]
    fn dpotrs_solves_with_either_factor() {
        let mut rng = Rng::new(13);
        for n in [1, 4, 9, 20] {
            for nrhs in [1, 3] {
                for (upper, a) in [(true, random_spd(&mut rng, n)), (false, hilbert(n.min(10)))] {
                    let n = a.rows;
                    let uplo = if upper { b'U' } else { b'L' };
                    let mut f = one_triangle(&a, upper, 1);
                    assert_eq!(potrf(uplo, &mut f), 0);
                    let b = Cm::random(&mut rng, n, nrhs, 2, f64::NAN);
                    let mut x = b.clone();
                    assert_eq!(potrs(uplo, &f, &mut x), 0);
                    assert!(
                        (0..nrhs).all(|j| (n..x.ld).all(|i| x.get(i, j).is_nan())),
                        "padding written"
                    );
                    let r = sub(&naive_mul(&a, &x.dense()), &b.dense()).norm_max();
                    let tol = 20.0 * EPS * n as f64 * a.norm_max() * x.dense().norm_max();
                    assert!(r <= tol, "n={n} {uplo}: residual {r} > {tol}");
                }
            }
        }
        let a = identity(3);
        let mut b = Cm::new(3, 1, 3, 1.0);
        let mut info = 0;
        for (uplo, n, nrhs, lda, ldb, want) in [
            (b'Q', 3, 1, 3, 3, -1),
            (b'L', -3, 1, 3, 3, -2),
            (b'L', 3, -1, 3, 3, -3),
            (b'L', 3, 1, 2, 3, -5),
            (b'L', 3, 1, 3, 2, -7),
        ] {
            unsafe {
                dpotrs_(
                    &ch(uplo),
                    &n,
                    &nrhs,
                    a.ptr(),
                    &lda,
                    b.ptr_mut(),
                    &ldb,
                    &mut info,
                )
            };
            assert_eq!(info, want);
        }
        assert!(b.data.iter().all(|&v| v == 1.0));
    }

    /// Calls `dsyevr_` like Clarabel: a workspace query, then the computation.
    /// Returns `(info, m)`.
    fn syevr(
        jobz: u8,
        uplo: u8,
        a: &mut Cm,
        w: &mut [f64],
        z: &mut [f64],
        ldz: c_int,
    ) -> (c_int, c_int) {
        let (n, lda) = (a.rows as c_int, a.ld_i32());
        let (vl, vu, il, iu, abstol) = (0.0, 0.0, 0, 0, -1.0);
        let mut isuppz = vec![-7; 2 * a.rows.max(1)];
        let (mut work, mut iwork) = (vec![0.0; 1], vec![0; 1]);
        let (mut m, mut info) = (-1, 99);
        let (mut lwork, mut liwork) = (-1, -1);
        for pass in 0..2 {
            unsafe {
                dsyevr_(
                    &ch(jobz),
                    &ch(b'A'),
                    &ch(uplo),
                    &n,
                    a.ptr_mut(),
                    &lda,
                    &vl,
                    &vu,
                    &il,
                    &iu,
                    &abstol,
                    &mut m,
                    w.as_mut_ptr(),
                    z.as_mut_ptr(),
                    &ldz,
                    isuppz.as_mut_ptr(),
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &liwork,
                    &mut info,
                )
            };
            if info != 0 {
                return (info, m);
            }
            if pass == 0 {
                assert_eq!(m, -1, "query wrote m");
                lwork = work[0] as c_int;
                liwork = iwork[0];
                assert!(lwork >= 1 && liwork >= 1);
                work.resize(lwork as usize, 0.0);
                iwork.resize(liwork as usize, 0);
            }
        }
        if jobz == b'V' {
            for j in 0..a.rows {
                let (lo, hi) = (isuppz[2 * j], isuppz[2 * j + 1]);
                assert!(1 <= lo && lo <= hi && hi <= n, "isuppz {lo} {hi}");
                let col = &z[j * ldz as usize..j * ldz as usize + a.rows];
                assert!(col
                    .iter()
                    .enumerate()
                    .all(|(i, &v)| (lo as usize <= i + 1 && i < hi as usize) || v == 0.0));
            }
        } else {
            assert!(
                isuppz.iter().all(|&v| v == -7),
                "isuppz written for jobz = 'N'"
            );
        }
        (info, m)
    }

    #[test]
    fn dsyevr_workspace_query_writes_sizes_only() {
        let n = 6;
        let a0 = hilbert(n);
        let mut a = a0.clone();
        let mut w = vec![123.0; n];
        let mut z = vec![456.0; n * n];
        let mut isuppz = vec![-7; 2 * n];
        let (nn, lda, ldz, mut m, mut info) = (n as c_int, n as c_int, n as c_int, -5, 99);
        for (lwork, liwork) in [(-1, -1), (-1, 10), (10, -1)] {
            let mut work = [0.0, 42.0, 42.0];
            let mut iwork = [0, 42, 42];
            unsafe {
                dsyevr_(
                    &ch(b'V'),
                    &ch(b'A'),
                    &ch(b'U'),
                    &nn,
                    a.ptr_mut(),
                    &lda,
                    &0.0,
                    &0.0,
                    &0,
                    &0,
                    &-1.0,
                    &mut m,
                    w.as_mut_ptr(),
                    z.as_mut_ptr(),
                    &ldz,
                    isuppz.as_mut_ptr(),
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &liwork,
                    &mut info,
                )
            };
            assert_eq!(info, 0);
            assert!(work[0] >= 1.0 && iwork[0] >= 1);
            assert_eq!((work[1], work[2], iwork[1], iwork[2]), (42.0, 42.0, 42, 42));
            assert!(a.same_bits(&a0));
            assert!(w.iter().all(|&v| v == 123.0) && z.iter().all(|&v| v == 456.0));
            assert!(isuppz.iter().all(|&v| v == -7) && m == -5);
        }
    }

    #[test]
    fn dsyevr_eigenvalues_ascending_and_match_known_spectrum() {
        let mut rng = Rng::new(14);
        for n in [1, 2, 3, 4, 5, 6, 8, 10, 16, 30] {
            for uplo in [b'U', b'L'] {
                let q = random_orthogonal(&mut rng, n);
                // spectrum with a repeated eigenvalue and a tight cluster
                let mut lam: Vec<f64> = (0..n).map(|_| 10.0 * rng.uniform()).collect();
                if n >= 3 {
                    lam[1] = lam[0];
                    lam[2] = lam[0] + 1e-9;
                }
                let a = sym_from_spectrum(&q, &lam);
                let mut h = one_triangle(&a, uplo == b'U', 3);
                let mut w = vec![f64::NAN; n];
                let mut z = [777.0];
                let (info, m) = syevr(b'N', uplo, &mut h, &mut w, &mut z, n as c_int);
                assert_eq!((info, m), (0, n as c_int));
                assert_eq!(z[0], 777.0, "z written for jobz = 'N'");
                assert!(w.windows(2).all(|p| p[0] <= p[1]), "not ascending: {w:?}");
                lam.sort_by(f64::total_cmp);
                let tol = 10.0 * EPS * n as f64 * a.norm_max().max(1.0);
                for (got, want) in w.iter().zip(&lam) {
                    assert!((got - want).abs() <= tol, "n={n} {uplo}: {got} vs {want}");
                }
            }
        }
        // Clarabel's own 4×4 example (reached through LAPACK for n ≥ 4)
        let rows = [
            [3., 2., 4., 0.],
            [2., 0., 2., 0.],
            [4., 2., 3., 0.],
            [0., 0., 0., 9.],
        ];
        let mut a = Cm::from_fn(4, 4, 0, |i, j| rows[i][j]);
        let mut w = [0.0; 4];
        assert_eq!(syevr(b'N', b'U', &mut a, &mut w, &mut [0.0], 4).0, 0);
        for (got, want) in w.iter().zip([-1.0, -1.0, 8.0, 9.0]) {
            assert!((got - want).abs() < 1e-13);
        }
    }

    #[test]
    fn dsyevr_eigenvectors_orthonormal_with_small_residual() {
        let mut rng = Rng::new(15);
        let mut cases: Vec<Cm> = [1, 2, 4, 5, 7, 12, 25]
            .iter()
            .map(|&n| {
                let s = Cm::random(&mut rng, n, n, 0, 0.0);
                Cm::from_fn(n, n, 0, |i, j| s.get(i, j) + s.get(j, i))
            })
            .collect();
        cases.push(hilbert(9));
        for a in cases {
            let n = a.rows;
            for uplo in [b'U', b'L'] {
                let ldz = n + 2;
                let mut h = one_triangle(&a, uplo == b'U', 1);
                let mut w = vec![0.0; n];
                let mut z = vec![f64::NAN; ldz * n];
                let (info, m) = syevr(b'V', uplo, &mut h, &mut w, &mut z, ldz as c_int);
                assert_eq!((info, m), (0, n as c_int));
                assert!(w.windows(2).all(|p| p[0] <= p[1]));
                assert!(
                    (0..n).all(|j| (n..ldz).all(|i| z[i + j * ldz].is_nan())),
                    "Z padding written"
                );
                let zm = Cm::from_fn(n, n, 0, |i, j| z[i + j * ldz]);
                let az = naive_mul(&a, &zm);
                let zl = Cm::from_fn(n, n, 0, |i, j| zm.get(i, j) * w[j]);
                let tol = 20.0 * EPS * n as f64 * a.norm_max();
                let r = sub(&az, &zl).norm_max();
                assert!(r <= tol, "n={n} {uplo}: residual {r} > {tol}");
                let o = sub(&naive_mul(&zm.transpose(), &zm), &identity(n)).norm_max();
                assert!(o <= 20.0 * EPS * n as f64, "n={n}: orthogonality {o}");
                // the same eigenvalues without vectors
                let mut h2 = one_triangle(&a, uplo == b'U', 0);
                let mut w2 = vec![0.0; n];
                assert_eq!(
                    syevr(b'N', uplo, &mut h2, &mut w2, &mut [0.0], n as c_int).0,
                    0
                );
                assert!(w.iter().zip(&w2).all(|(x, y)| (x - y).abs() <= tol));
            }
        }
    }

    #[test]
    fn dsyevr_non_finite_input_gives_nan_eigenvalues_not_an_error() {
        let mut a = hilbert(5);
        a.set(1, 3, f64::NAN);
        let mut w = [0.0; 5];
        assert_eq!(syevr(b'N', b'U', &mut a, &mut w, &mut [0.0], 5), (0, 5));
        assert!(w.iter().all(|v| v.is_nan()));
        // the NaN sits in the unreferenced triangle for uplo = 'L': a normal result
        let mut w = [0.0; 5];
        assert_eq!(syevr(b'N', b'L', &mut a, &mut w, &mut [0.0], 5), (0, 5));
        assert!(w.iter().all(|v| v.is_finite() && *v > 0.0));
    }

    #[test]
    fn dsyevr_bad_arguments_report_position() {
        let n = 4;
        let mut a = hilbert(n);
        let mut w = [0.0; 4];
        let mut z = [0.0; 16];
        let mut isuppz = [0; 8];
        let (mut work, mut iwork) = ([0.0; 4], [0; 4]);
        let (mut m, mut info) = (0, 0);
        // (jobz, range, uplo, n, lda, ldz, lwork, liwork, expected info)
        type Case = (u8, u8, u8, c_int, c_int, c_int, c_int, c_int, c_int);
        let cases: [Case; 10] = [
            (b'X', b'A', b'U', 4, 4, 4, 4, 4, -1),
            (b'N', b'I', b'U', 4, 4, 4, 4, 4, -2),
            (b'N', b'V', b'U', 4, 4, 4, 4, 4, -2),
            (b'N', b'A', b'Z', 4, 4, 4, 4, 4, -3),
            (b'N', b'A', b'U', -1, 4, 4, 4, 4, -4),
            (b'N', b'A', b'U', 4, 3, 4, 4, 4, -6),
            (b'V', b'A', b'U', 4, 4, 3, 4, 4, -15),
            (b'N', b'A', b'U', 4, 4, 0, 4, 4, -15),
            (b'N', b'A', b'U', 4, 4, 1, 0, 4, -18),
            (b'N', b'A', b'U', 4, 4, 1, 4, 0, -20),
        ];
        for (jobz, range, uplo, nn, lda, ldz, lwork, liwork, want) in cases {
            let a0 = a.clone();
            unsafe {
                dsyevr_(
                    &ch(jobz),
                    &ch(range),
                    &ch(uplo),
                    &nn,
                    a.ptr_mut(),
                    &lda,
                    &0.0,
                    &1.0,
                    &1,
                    &2,
                    &-1.0,
                    &mut m,
                    w.as_mut_ptr(),
                    z.as_mut_ptr(),
                    &ldz,
                    isuppz.as_mut_ptr(),
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &liwork,
                    &mut info,
                )
            };
            assert_eq!(
                info, want,
                "{}{}{} n={nn}",
                jobz as char, range as char, uplo as char
            );
            assert!(a.same_bits(&a0));
        }
    }

    // ---- SVD ----

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Svd {
        Dd(u8),
        Qr(u8, u8),
    }

    struct SvdOut {
        info: c_int,
        a: Cm,
        s: Vec<f64>,
        u: Cm,
        vt: Cm,
    }

    /// Runs the driver like Clarabel (query, then compute) with padded `U`/`VT`.
    fn run_svd(kind: Svd, a0: &Cm) -> SvdOut {
        let (m, n) = (a0.rows, a0.cols);
        let mn = m.min(n);
        let mut a = padded(a0, 2, f64::NAN);
        let mut s = vec![f64::NAN; mn];
        let mut u = Cm::new(m, m, m + 1, f64::NAN);
        let mut vt = Cm::new(n, n, n + 3, f64::NAN);
        let (mi, ni, lda, ldu, ldvt) =
            (m as c_int, n as c_int, a.ld_i32(), u.ld_i32(), vt.ld_i32());
        let mut work = vec![0.0; 1];
        let mut iwork = vec![0; 8 * mn];
        let (mut lwork, mut info) = (-1, 99);
        for pass in 0..2 {
            unsafe {
                match kind {
                    Svd::Dd(j) => dgesdd_(
                        &ch(j),
                        &mi,
                        &ni,
                        a.ptr_mut(),
                        &lda,
                        s.as_mut_ptr(),
                        u.ptr_mut(),
                        &ldu,
                        vt.ptr_mut(),
                        &ldvt,
                        work.as_mut_ptr(),
                        &lwork,
                        iwork.as_mut_ptr(),
                        &mut info,
                    ),
                    Svd::Qr(ju, jv) => dgesvd_(
                        &ch(ju),
                        &ch(jv),
                        &mi,
                        &ni,
                        a.ptr_mut(),
                        &lda,
                        s.as_mut_ptr(),
                        u.ptr_mut(),
                        &ldu,
                        vt.ptr_mut(),
                        &ldvt,
                        work.as_mut_ptr(),
                        &lwork,
                        &mut info,
                    ),
                }
            }
            if info != 0 {
                break;
            }
            if pass == 0 {
                assert!(s.iter().all(|v| v.is_nan()), "query wrote s");
                lwork = work[0] as c_int;
                assert!(lwork >= 1);
                work.resize(lwork as usize, 0.0);
            }
        }
        SvdOut { info, a, s, u, vt }
    }

    /// Checks one SVD: sorted singular values, orthonormal factors, reconstruction,
    /// untouched padding; `ucols`/`vtrows` are how many vectors each job returns.
    fn check_svd(kind: Svd, a0: &Cm) {
        let (m, n) = (a0.rows, a0.cols);
        let mn = m.min(n);
        let out = run_svd(kind, a0);
        assert_eq!(out.info, 0, "{kind:?} {m}x{n}");
        let s = &out.s;
        assert!(s.iter().all(|&v| v >= 0.0), "{s:?}");
        assert!(
            s.windows(2).all(|p| p[0] >= p[1]),
            "not nonincreasing: {s:?}"
        );
        let (ju, jv) = match kind {
            Svd::Dd(j) => match j.to_ascii_uppercase() {
                b'O' if m >= n => (b'O', b'S'),
                b'O' => (b'S', b'O'),
                j => (j, j),
            },
            Svd::Qr(ju, jv) => (ju.to_ascii_uppercase(), jv.to_ascii_uppercase()),
        };
        let count = |j: u8, full: usize| match j {
            b'A' => full,
            b'S' | b'O' => mn,
            _ => 0,
        };
        let (ucols, vtrows) = (count(ju, m), count(jv, n));
        // where each factor lives
        let uf = if ju == b'O' { &out.a } else { &out.u };
        let vf = if jv == b'O' { &out.a } else { &out.vt };
        let um = Cm::from_fn(m, ucols, 0, |i, j| uf.get(i, j));
        let vtm = Cm::from_fn(vtrows, n, 0, |i, j| vf.get(i, j));
        let tol = 30.0 * EPS * (m.max(n) as f64) * a0.norm_max().max(1e-300);
        let otol = 30.0 * EPS * (m.max(n) as f64);
        if ucols > 0 {
            let o = sub(&naive_mul(&um.transpose(), &um), &identity(ucols)).norm_max();
            assert!(o <= otol, "{kind:?} {m}x{n}: UᵀU − I = {o}");
        }
        if vtrows > 0 {
            let o = sub(&naive_mul(&vtm, &vtm.transpose()), &identity(vtrows)).norm_max();
            assert!(o <= otol, "{kind:?} {m}x{n}: VᵀV − I = {o}");
        }
        if ucols > 0 && vtrows > 0 {
            let us = Cm::from_fn(m, mn, 0, |i, j| um.get(i, j) * s[j]);
            let vk = Cm::from_fn(mn, n, 0, |i, j| vtm.get(i, j));
            let r = sub(&naive_mul(&us, &vk), a0).norm_max();
            assert!(r <= tol * 10.0, "{kind:?} {m}x{n}: reconstruction {r}");
        }
        // padding and unused parts of U/VT untouched; A intact unless a job is 'O'
        if ju != b'O' {
            assert!((0..m)
                .all(|j| (0..out.u.ld).all(|i| (i < m && j < ucols) || out.u.get(i, j).is_nan())));
        }
        if jv != b'O' {
            assert!(
                (0..n).all(|j| (0..out.vt.ld).all(|i| (i < vtrows) || out.vt.get(i, j).is_nan()))
            );
        }
        if ju != b'O' && jv != b'O' {
            assert!(out.a.same_bits(&padded(a0, 2, f64::NAN)), "A modified");
        }
    }

    #[test]
    fn svd_drivers_reconstruct_with_sorted_values_for_every_job_and_shape() {
        let mut rng = Rng::new(16);
        let shapes = [
            (1, 1),
            (1, 4),
            (4, 1),
            (4, 4),
            (5, 3),
            (3, 5),
            (8, 8),
            (20, 7),
            (7, 20),
        ];
        let kinds = [
            Svd::Dd(b'S'),
            Svd::Dd(b'A'),
            Svd::Dd(b'N'),
            Svd::Dd(b'O'),
            Svd::Dd(b's'),
            Svd::Qr(b'S', b'S'),
            Svd::Qr(b'A', b'A'),
            Svd::Qr(b'N', b'N'),
            Svd::Qr(b'S', b'N'),
            Svd::Qr(b'N', b'A'),
            Svd::Qr(b'O', b'S'),
            Svd::Qr(b'A', b'O'),
        ];
        for &(m, n) in &shapes {
            let a = Cm::random(&mut rng, m, n, 0, 0.0);
            for kind in kinds {
                check_svd(kind, &a);
            }
        }
        // ill-conditioned and rank-deficient inputs
        let mut rank1 = Cm::new(6, 6, 6, 0.0);
        for j in 0..6 {
            for i in 0..6 {
                rank1.set(i, j, (i + 1) as f64 * (j as f64 - 2.5));
            }
        }
        for a in [hilbert(8), rank1, Cm::new(5, 5, 5, 0.0)] {
            check_svd(Svd::Dd(b'S'), &a);
            check_svd(Svd::Qr(b'S', b'S'), &a);
        }
    }

    #[test]
    fn svd_values_match_known_spectrum_and_agree_between_drivers() {
        let mut rng = Rng::new(17);
        for &(m, n) in &[(4, 4), (6, 4), (4, 6), (10, 10)] {
            let mn = m.min(n);
            let (q1, q2) = (
                random_orthogonal(&mut rng, m),
                random_orthogonal(&mut rng, n),
            );
            let sigma: Vec<f64> = (0..mn).map(|i| 10f64.powi(-(i as i32))).collect();
            let a = Cm::from_fn(m, n, 0, |i, j| {
                (0..mn)
                    .map(|l| q1.get(i, l) * sigma[l] * q2.get(j, l))
                    .sum()
            });
            let dd = run_svd(Svd::Dd(b'N'), &a);
            let qr = run_svd(Svd::Qr(b'N', b'N'), &a);
            assert_eq!((dd.info, qr.info), (0, 0));
            for i in 0..mn {
                let tol = 30.0 * EPS * m.max(n) as f64;
                assert!(
                    (dd.s[i] - sigma[i]).abs() <= tol,
                    "{} vs {}",
                    dd.s[i],
                    sigma[i]
                );
                assert!((qr.s[i] - sigma[i]).abs() <= tol);
            }
        }
    }

    #[test]
    fn svd_nan_and_bad_arguments_are_reported() {
        let mut a = hilbert(4);
        a.set(2, 1, f64::NAN);
        assert_eq!(run_svd(Svd::Dd(b'S'), &a).info, -4);
        assert_eq!(run_svd(Svd::Qr(b'S', b'S'), &a).info, -5);
        let mut b = hilbert(4);
        b.set(0, 3, f64::INFINITY);
        assert_eq!(run_svd(Svd::Dd(b'N'), &b).info, -4);
        assert_eq!(run_svd(Svd::Dd(b'X'), &hilbert(3)).info, -1);
        assert_eq!(run_svd(Svd::Qr(b'X', b'S'), &hilbert(3)).info, -1);
        assert_eq!(run_svd(Svd::Qr(b'S', b'X'), &hilbert(3)).info, -2);
        assert_eq!(run_svd(Svd::Qr(b'O', b'O'), &hilbert(3)).info, -2);

        let mut a = hilbert(4);
        let a0 = a.clone();
        let mut s = [0.0; 4];
        let mut u = [0.0; 16];
        let mut vt = [0.0; 16];
        let mut work = [0.0; 4];
        let mut iwork = [0; 32];
        let mut info = 0;
        // dgesdd: m < 0, lda < m, ldu < m, ldvt < min(m, n), lwork = 0
        for (m, lda, ldu, ldvt, lwork, want) in [
            (-1, 4, 4, 4, 4, -2),
            (4, 3, 4, 4, 4, -5),
            (4, 4, 3, 4, 4, -8),
            (4, 4, 4, 3, 4, -10),
            (4, 4, 4, 4, 0, -12),
        ] {
            unsafe {
                dgesdd_(
                    &ch(b'S'),
                    &m,
                    &4,
                    a.ptr_mut(),
                    &lda,
                    s.as_mut_ptr(),
                    u.as_mut_ptr(),
                    &ldu,
                    vt.as_mut_ptr(),
                    &ldvt,
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &mut info,
                )
            };
            assert_eq!(info, want);
        }
        // dgesvd: n < 0, lda < m, ldu < m, ldvt < n for 'A', lwork = 0
        for (n, lda, ldu, ldvt, lwork, want) in [
            (-1, 4, 4, 4, 4, -4),
            (4, 3, 4, 4, 4, -6),
            (4, 4, 3, 4, 4, -9),
            (4, 4, 4, 3, 4, -11),
            (4, 4, 4, 4, -2, -13),
        ] {
            unsafe {
                dgesvd_(
                    &ch(b'S'),
                    &ch(b'A'),
                    &4,
                    &n,
                    a.ptr_mut(),
                    &lda,
                    s.as_mut_ptr(),
                    u.as_mut_ptr(),
                    &ldu,
                    vt.as_mut_ptr(),
                    &ldvt,
                    work.as_mut_ptr(),
                    &lwork,
                    &mut info,
                )
            };
            assert_eq!(info, want);
        }
        assert!(a.same_bits(&a0));
        assert!(s.iter().chain(&u).chain(&vt).all(|&v| v == 0.0));
    }

    // ---- LU ----

    fn gesv(a: &mut Cm, ipiv: &mut [c_int], b: &mut Cm) -> c_int {
        let (n, nrhs, lda, ldb, mut info) =
            (a.rows as c_int, b.cols as c_int, a.ld_i32(), b.ld_i32(), 99);
        unsafe {
            dgesv_(
                &n,
                &nrhs,
                a.ptr_mut(),
                &lda,
                ipiv.as_mut_ptr(),
                b.ptr_mut(),
                &ldb,
                &mut info,
            )
        };
        info
    }

    /// Applies LAPACK's interchanges to the rows of `a`: `P·A`.
    fn apply_ipiv(a: &Cm, ipiv: &[c_int]) -> Cm {
        let mut p = a.dense();
        for (i, &r) in ipiv.iter().enumerate() {
            let r = r as usize - 1;
            for j in 0..p.cols {
                let (x, y) = (p.get(i, j), p.get(r, j));
                p.set(i, j, y);
                p.set(r, j, x);
            }
        }
        p
    }

    #[test]
    fn dgesv_solves_and_reports_lapack_interchanges() {
        let mut rng = Rng::new(18);
        let mut cases: Vec<Cm> = [1, 2, 4, 7, 16, 40]
            .iter()
            .map(|&n| Cm::random(&mut rng, n, n, 0, 0.0))
            .collect();
        cases.push(hilbert(10));
        for a0 in cases {
            let n = a0.rows;
            for nrhs in [1, 3] {
                let mut lu = padded(&a0, 2, f64::NAN);
                let mut ipiv = vec![0; n];
                let b = Cm::random(&mut rng, n, nrhs, 1, f64::NAN);
                let mut x = b.clone();
                assert_eq!(gesv(&mut lu, &mut ipiv, &mut x), 0, "n={n}");
                assert!(
                    ipiv.iter()
                        .enumerate()
                        .all(|(i, &p)| (i as c_int + 1) <= p && p <= n as c_int),
                    "{ipiv:?}"
                );
                let xd = x.dense();
                let r = sub(&naive_mul(&a0, &xd), &b.dense()).norm_max();
                let tol = 30.0 * EPS * n as f64 * a0.norm_max() * xd.norm_max();
                assert!(r <= tol, "n={n}: residual {r} > {tol}");
                // P·A = L·U with LAPACK's interchanges and the stored factors
                let l = Cm::from_fn(n, n, 0, |i, j| {
                    if i > j {
                        lu.get(i, j)
                    } else if i == j {
                        1.0
                    } else {
                        0.0
                    }
                });
                let u = Cm::from_fn(n, n, 0, |i, j| if i <= j { lu.get(i, j) } else { 0.0 });
                let e = sub(&apply_ipiv(&a0, &ipiv), &naive_mul(&l, &u)).norm_max();
                assert!(
                    e <= 30.0 * EPS * n as f64 * a0.norm_max(),
                    "n={n}: PA − LU = {e}"
                );
                // partial pivoting: multipliers bounded by 1
                assert!((0..n).all(|j| (j + 1..n).all(|i| l.get(i, j).abs() <= 1.0)));
                assert!((0..nrhs).all(|j| x.get(n, j).is_nan()), "padding written");
            }
        }
        // a zero leading entry forces an interchange: ipiv = [2, 2]
        let mut a = Cm::from_fn(2, 2, 0, |i, j| if i == j { 0.0 } else { 1.0 });
        let mut b = Cm::from_fn(2, 1, 0, |i, _| (i + 1) as f64);
        let mut ipiv = [0; 2];
        assert_eq!(gesv(&mut a, &mut ipiv, &mut b), 0);
        assert_eq!(ipiv, [2, 2]);
        assert_eq!((b.get(0, 0), b.get(1, 0)), (2.0, 1.0));
    }

    #[test]
    fn dgesv_exactly_singular_reports_pivot_and_leaves_b() {
        let mut rng = Rng::new(19);
        let n = 5;
        let mut a = Cm::random(&mut rng, n, n, 0, 0.0);
        for i in 0..n {
            a.set(i, 2, 0.0);
        }
        let b0 = Cm::random(&mut rng, n, 2, 0, 0.0);
        let mut b = b0.clone();
        let mut ipiv = [0; 5];
        assert_eq!(gesv(&mut a, &mut ipiv, &mut b), 3);
        assert!(b.same_bits(&b0));
        let mut z = Cm::new(3, 3, 3, 0.0);
        let mut b = Cm::new(3, 1, 3, 1.0);
        assert_eq!(gesv(&mut z, &mut [0; 3], &mut b), 1);
        // bad arguments
        let mut a = identity(3);
        let mut b = Cm::new(3, 1, 3, 1.0);
        let mut info = 0;
        for (n, nrhs, lda, ldb, want) in [
            (-1, 1, 3, 3, -1),
            (3, -1, 3, 3, -2),
            (3, 1, 2, 3, -4),
            (3, 1, 3, 2, -7),
        ] {
            unsafe {
                dgesv_(
                    &n,
                    &nrhs,
                    a.ptr_mut(),
                    &lda,
                    [0; 3].as_mut_ptr(),
                    b.ptr_mut(),
                    &ldb,
                    &mut info,
                )
            };
            assert_eq!(info, want);
        }
        assert!(a.same_bits(&identity(3)) && b.data.iter().all(|&v| v == 1.0));
    }
}
