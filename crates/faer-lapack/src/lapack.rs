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
            // The factorization works in a copy: faer may write the strictly upper part
            // of its input, and the caller's other triangle must stay untouched.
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
