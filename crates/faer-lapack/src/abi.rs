//! Reading Fortran-ABI arguments, viewing column-major buffers, scratch memory and
//! the panic guard shared by all exported routines.

use core::cell::Cell;
use core::ffi::{c_char, c_int};
use core::mem::MaybeUninit;
use std::panic::{catch_unwind, AssertUnwindSafe};

use faer::dyn_stack::{MemStack, StackReq};
use faer::{MatMut, MatRef};

/// Reads an integer argument; `None` for a null pointer.
///
/// # Safety
/// `p` is null or points to a readable `c_int`.
#[inline]
pub(crate) unsafe fn int(p: *const c_int) -> Option<c_int> {
    if p.is_null() {
        None
    } else {
        Some(*p)
    }
}

/// Reads a real argument; `None` for a null pointer.
///
/// # Safety
/// `p` is null or points to a readable `f64`.
#[inline]
pub(crate) unsafe fn real(p: *const f64) -> Option<f64> {
    if p.is_null() {
        None
    } else {
        Some(*p)
    }
}

/// Reads a character option, upper-cased (LAPACK's `LSAME` is case-insensitive);
/// `0` for a null pointer, which matches no option.
///
/// # Safety
/// `p` is null or points to a readable `c_char`.
#[inline]
pub(crate) unsafe fn chr(p: *const c_char) -> u8 {
    if p.is_null() {
        0
    } else {
        (*p as u8).to_ascii_uppercase()
    }
}

/// Number of elements spanned by a column-major `m × n` matrix with leading
/// dimension `ld`: zero for an empty matrix, otherwise `ld·(n−1) + m`.
#[inline]
pub(crate) fn extent(m: usize, n: usize, ld: usize) -> usize {
    if m == 0 || n == 0 {
        0
    } else {
        ld * (n - 1) + m
    }
}

/// Elements spanned by a strided vector of `len` entries with increment `inc ≠ 0`.
#[inline]
pub(crate) fn vec_extent(len: usize, inc: c_int) -> usize {
    if len == 0 {
        0
    } else {
        (len - 1) * inc.unsigned_abs() as usize + 1
    }
}

/// Index of the `i`-th logical element of a strided vector of `len` entries, following
/// the BLAS convention that a negative increment walks the storage backwards.
#[inline]
pub(crate) fn vec_index(i: usize, len: usize, inc: c_int) -> usize {
    let step = inc.unsigned_abs() as usize;
    if inc > 0 {
        i * step
    } else {
        (len - 1 - i) * step
    }
}

/// A shared slice of `len` elements at `p`; empty (and `p` unread) when `len == 0`.
///
/// # Safety
/// When `len > 0`, `p` is non-null and `len` elements are readable and not mutated
/// for the lifetime `'a`.
#[inline]
pub(crate) unsafe fn slice<'a>(p: *const f64, len: usize) -> &'a [f64] {
    if len == 0 {
        &[]
    } else {
        core::slice::from_raw_parts(p, len)
    }
}

/// A mutable slice of `len` elements at `p`; empty (and `p` unread) when `len == 0`.
///
/// # Safety
/// When `len > 0`, `p` is non-null, `len` elements are writable and nothing else
/// accesses them for the lifetime `'a`.
#[inline]
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, len: usize) -> &'a mut [T] {
    if len == 0 {
        &mut []
    } else {
        core::slice::from_raw_parts_mut(p, len)
    }
}

/// A faer view of the column-major `m × n` matrix at `p` with leading dimension
/// `ld ≥ max(1, m)`.
///
/// # Safety
/// As for [`slice`] with `len = extent(m, n, ld)`.
#[inline]
pub(crate) unsafe fn mat_ref<'a>(p: *const f64, m: usize, n: usize, ld: usize) -> MatRef<'a, f64> {
    let s = slice(p, extent(m, n, ld));
    if s.is_empty() {
        MatRef::from_column_major_slice(&[], m, n)
    } else {
        MatRef::from_column_major_slice_with_stride(s, m, n, ld)
    }
}

/// A mutable faer view of the column-major `m × n` matrix at `p` with leading
/// dimension `ld ≥ max(1, m)`.
///
/// # Safety
/// As for [`slice_mut`] with `len = extent(m, n, ld)`.
#[inline]
pub(crate) unsafe fn mat_mut<'a>(p: *mut f64, m: usize, n: usize, ld: usize) -> MatMut<'a, f64> {
    let s = slice_mut(p, extent(m, n, ld));
    if s.is_empty() {
        MatMut::from_column_major_slice_mut(&mut [], m, n)
    } else {
        MatMut::from_column_major_slice_with_stride_mut(s, m, n, ld)
    }
}

/// Scratch buffers larger than this many bytes are not kept for reuse, so a single
/// large call does not pin memory to the thread.
const CACHE_LIMIT_BYTES: usize = 1 << 20;

thread_local! {
    static SCRATCH: Cell<Vec<MaybeUninit<u8>>> = const { Cell::new(Vec::new()) };
}

/// Runs `f` with a stack of at least `req` bytes of scratch memory.
///
/// Memory comes from a per-thread buffer that grows to the largest request seen (up to
/// [`CACHE_LIMIT_BYTES`]) and is reused, so repeated small calls do not allocate. A
/// nested call (none happens today) simply gets a fresh buffer.
pub(crate) fn with_scratch<R>(req: StackReq, f: impl FnOnce(&mut MemStack) -> R) -> R {
    let bytes = req.unaligned_bytes_required();
    let mut buf = SCRATCH.try_with(Cell::take).unwrap_or_default();
    if buf.len() < bytes {
        buf.resize(bytes, MaybeUninit::uninit());
    }
    let r = f(MemStack::new(&mut buf[..bytes]));
    if buf.len() <= CACHE_LIMIT_BYTES {
        let _ = SCRATCH.try_with(|cell| cell.set(buf));
    }
    r
}

/// The `info` value reported when a routine hits an internal failure (a panic inside
/// this crate, which would otherwise abort the process at the FFI boundary).
pub const INTERNAL_ERROR_INFO: c_int = c_int::MIN;

/// Runs a BLAS body; a panic is caught (never unwinds across the C ABI) and the
/// routine simply returns.
#[inline]
pub(crate) fn guard_blas(f: impl FnOnce()) {
    let _ = catch_unwind(AssertUnwindSafe(f));
}

/// Runs a LAPACK body returning `info` and stores it through `info` (if non-null); a
/// panic is caught and reported as [`INTERNAL_ERROR_INFO`].
///
/// # Safety
/// `info` is null or points to a writable `c_int`.
#[inline]
pub(crate) unsafe fn guard_lapack(info: *mut c_int, f: impl FnOnce() -> c_int) {
    let code = catch_unwind(AssertUnwindSafe(f)).unwrap_or(INTERNAL_ERROR_INFO);
    if !info.is_null() {
        *info = code;
    }
}
