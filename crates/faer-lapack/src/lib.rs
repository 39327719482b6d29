//! The Fortran-ABI BLAS/LAPACK symbols that Clarabel's PSD cone calls, computed in pure
//! Rust by [faer](https://docs.rs/faer) 0.24.
//!
//! # What and for whom
//!
//! Clarabel 0.11.1 with features `sdp`, `blas-src`, `lapack-src` and no provider links
//! against the Fortran symbols declared by the `blas-sys`/`lapack-sys` crates. This
//! crate defines them with `#[no_mangle] extern "C"`, so a project that solves SDPs
//! builds with cargo alone: no system BLAS, no Fortran compiler, no download. The crate
//! that links Clarabel must name this one (`use faer_lapack as _;`), or the linker never
//! sees it.
//!
//! | symbol | routine | numerics |
//! |---|---|---|
//! | [`dgemm_`] | `C := α·op(A)·op(B) + β·C` | faer `matmul` |
//! | [`dgemv_`] | `y := α·op(A)·x + β·y` | direct loop |
//! | [`dsymv_`] | `y := α·A·x + β·y`, `A` symmetric | direct loop |
//! | [`dsyrk_`] | `C := α·A·Aᵀ + β·C` (or `Aᵀ·A`), one triangle | direct loop |
//! | [`dsyr2k_`] | `C := α·(A·Bᵀ + B·Aᵀ) + β·C` (or transposed), one triangle | direct loop |
//! | [`dpotrf_`] | Cholesky factorization | faer `llt` |
//! | [`dpotrs_`] | solve with a Cholesky factor | faer triangular solves |
//! | [`dsyevr_`] | symmetric eigenvalues (and vectors), `range = 'A'` | faer self-adjoint EVD |
//! | [`dgesdd_`], [`dgesvd_`] | singular value decomposition | faer SVD |
//! | [`dgesv_`] | LU solve with partial pivoting | faer partial-pivoting LU |
//!
//! # Contract
//!
//! - Signatures are exactly those of `blas-sys 0.7` / `lapack-sys 0.14` (no hidden
//!   string-length arguments). Matrices are column-major with leading dimensions
//!   `ld ≥ max(1, rows)`; `ld > rows` (sub-matrix views) is honoured. Character options
//!   are case-insensitive; for reals `'C'` means `'T'`.
//! - The documented semantics of each routine are implemented for the option subsets
//!   listed on it: everything BLAS defines for the five BLAS routines (including
//!   negative vector increments); for LAPACK, everything except `dsyevr_` with
//!   `range = 'V'`/`'I'`, which is rejected as a bad argument (`info = −2`).
//! - Invalid arguments are detected in LAPACK's order. LAPACK routines report the first
//!   as `info = −i` (`i` = 1-based argument position) and touch nothing; BLAS routines,
//!   which have no `info`, return without touching memory (reference BLAS would call
//!   `XERBLA`). A null pointer that would be dereferenced counts as a bad argument.
//! - Workspace: none is needed. A query (`lwork = −1`, and for `dsyevr_` also
//!   `liwork = −1`) writes `1` to `work[0]` (and `iwork[0]`) and touches nothing else;
//!   any `lwork ≥ 1` is accepted. Scratch memory comes from a per-thread buffer that is
//!   reused across calls, so Clarabel's inner loop does not allocate per call.
//! - `β = 0` never reads the output (NaN garbage does not propagate); `dsyrk_`,
//!   `dsyr2k_` and `dpotrf_` never touch the other triangle.
//! - Always sequential (`Par::Seq`): no threads are spawned, so callers can parallelize
//!   at a higher level.
//! - Never unwinds across the C ABI: the routines validate every size before handing
//!   it to faer and contain no `unwrap`, and as a second line of defence every body runs
//!   under `catch_unwind`; a caught panic (a bug here) makes LAPACK routines report
//!   [`INTERNAL_ERROR_INFO`] and BLAS routines return.
//! - Deviations from reference LAPACK (each stated on its routine): inputs that LAPACK
//!   destroys (`A` in `dsyevr_`, `dgesdd_`, `dgesvd_`) are left intact; a failing
//!   `dpotrf_` leaves `A` unchanged; non-finite input to the eigen/SVD drivers is
//!   handled explicitly; results agree with LAPACK's to rounding, not bit for bit, and
//!   eigen/singular vectors are unique only up to sign.
//!
//! # Safety
//!
//! Every routine is `unsafe`: as with any BLAS/LAPACK, the caller guarantees that the
//! pointers are valid for the extents the interface implies and that outputs do not
//! overlap inputs.
#![warn(missing_docs)]
#![allow(clippy::too_many_arguments)]

mod abi;
mod blas;
mod lapack;

#[cfg(test)]
mod testutil;

pub use abi::INTERNAL_ERROR_INFO;
pub use blas::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_};
pub use lapack::{dgesdd_, dgesv_, dgesvd_, dpotrf_, dpotrs_, dsyevr_};
