//! Shared helpers for the Fortran-ABI entry points: character options,
//! error reporting and raw-pointer → faer view conversion.

use core::ffi::{c_char, c_int};
use core::ptr::NonNull;

use faer::reborrow::ReborrowMut;
use faer::{MatMut, MatRef};

/// LAPACK's `LSAME`: case-insensitive comparison of a Fortran `CHARACTER*1`
/// argument against an (upper-case ASCII) option letter.
#[inline]
pub(crate) fn lsame(c: c_char, opt: u8) -> bool {
    (c as u8).eq_ignore_ascii_case(&opt)
}

/// Reads a `CHARACTER*1` argument passed by pointer.
///
/// # Safety
/// `p` must be valid for a one-byte read.
#[inline]
pub(crate) unsafe fn rd_char(p: *const c_char) -> c_char {
    *p
}

/// `max(1, x)`, the usual lower bound for a leading dimension.
#[inline]
pub(crate) fn max1(x: c_int) -> c_int {
    x.max(1)
}

std::thread_local! {
    /// The last illegal BLAS argument reported on this thread (routine, argument).
    static LAST_ILLEGAL_ARGUMENT: core::cell::Cell<Option<(&'static str, c_int)>> =
        const { core::cell::Cell::new(None) };
}

/// Reports an illegal argument of a BLAS routine. The reference `XERBLA` prints and
/// `STOP`s the program, OpenBLAS/MKL print and return; this library neither prints nor
/// stops: it records the report for [`crate::last_illegal_argument`] and returns (BLAS
/// routines have no `info` argument, and leave their outputs untouched).
pub(crate) fn xerbla(name: &'static str, arg: c_int) {
    LAST_ILLEGAL_ARGUMENT.with(|last| last.set(Some((name, arg))));
}

/// The last illegal argument a BLAS routine of this library reported on the calling
/// thread: the routine's name as LAPACK spells it (e.g. `"DGEMM "`) and the 1-based
/// argument number, or `None` if none was reported. (A BLAS call reports on the thread
/// that makes it, so a caller checks right after its own call.)
pub fn last_illegal_argument() -> Option<(&'static str, c_int)> {
    LAST_ILLEGAL_ARGUMENT.with(core::cell::Cell::get)
}

/// Writes a workspace size into `work[0]` as LAPACK does (a `DOUBLE
/// PRECISION` holding an integer value).
///
/// # Safety
/// `work` must be valid for writing one `f64`.
#[inline]
pub(crate) unsafe fn set_work_size(work: *mut f64, size: usize) {
    if !work.is_null() {
        *work = size as f64;
    }
}

#[inline]
fn nonnull_or_dangling<T>(p: *const T, empty: bool) -> *const T {
    if empty || p.is_null() {
        NonNull::<T>::dangling().as_ptr()
    } else {
        p
    }
}

/// Column-major `m × n` view of Fortran array storage with leading
/// dimension `ld` (row stride 1, column stride `ld`).
///
/// For an empty matrix the pointer is never dereferenced and may be null or
/// dangling.
///
/// # Safety
/// When `m > 0 && n > 0`, `p` must be valid for reads of the elements
/// `p[i + j * ld]`, `i < m`, `j < n`, for the lifetime `'a`, and not be
/// mutated through another pointer during that time. `ld >= m` is assumed
/// (callers check it first).
#[inline]
pub(crate) unsafe fn mat_ref<'a>(p: *const f64, m: usize, n: usize, ld: usize) -> MatRef<'a, f64> {
    let p = nonnull_or_dangling(p, m == 0 || n == 0);
    MatRef::from_raw_parts(p, m, n, 1, ld as isize)
}

/// Mutable column-major `m × n` view with leading dimension `ld`.
///
/// # Safety
/// As [`mat_ref`], with the region valid for writes and not aliased by any
/// other live view or pointer for `'a`.
#[inline]
pub(crate) unsafe fn mat_mut<'a>(p: *mut f64, m: usize, n: usize, ld: usize) -> MatMut<'a, f64> {
    let p = nonnull_or_dangling(p, m == 0 || n == 0) as *mut f64;
    MatMut::from_raw_parts_mut(p, m, n, 1, ld as isize)
}

/// `len × 1` view of a BLAS vector with increment `inc` (`inc != 0`).
///
/// BLAS semantics for a negative increment: element `i` is
/// `x[(len - 1 - i) * |inc|]`, i.e. the vector is traversed backwards from
/// the end of the storage.
///
/// # Safety
/// When `len > 0`, `x` must be valid for reads of `x[k * |inc|]`,
/// `k < len`, for `'a`.
#[inline]
pub(crate) unsafe fn vec_ref<'a>(x: *const f64, len: usize, inc: c_int) -> MatRef<'a, f64> {
    if len == 0 {
        return mat_ref(x, 0, 1, 1);
    }
    let base = if inc < 0 {
        x.add((len - 1) * inc.unsigned_abs() as usize)
    } else {
        x
    };
    MatRef::from_raw_parts(base, len, 1, inc as isize, len as isize)
}

/// Mutable counterpart of [`vec_ref`].
///
/// # Safety
/// As [`vec_ref`], valid for writes and unaliased for `'a`.
#[inline]
pub(crate) unsafe fn vec_mut<'a>(x: *mut f64, len: usize, inc: c_int) -> MatMut<'a, f64> {
    if len == 0 {
        return mat_mut(x, 0, 1, 1);
    }
    let base = if inc < 0 {
        x.add((len - 1) * inc.unsigned_abs() as usize)
    } else {
        x
    };
    MatMut::from_raw_parts_mut(base, len, 1, inc as isize, len as isize)
}

/// Which triangle of a symmetric matrix is stored / referenced.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Uplo {
    Upper,
    Lower,
}

impl Uplo {
    pub(crate) fn parse(c: c_char) -> Option<Self> {
        if lsame(c, b'U') {
            Some(Uplo::Upper)
        } else if lsame(c, b'L') {
            Some(Uplo::Lower)
        } else {
            None
        }
    }
}

/// `C := beta * C` restricted to a triangle (`Some`) or the full matrix
/// (`None`). `beta == 0` writes exact zeros without reading `C` (so NaN/Inf
/// garbage is discarded, as BLAS requires); `beta == 1` is a no-op.
pub(crate) fn scale(mut c: MatMut<'_, f64>, beta: f64, tri: Option<Uplo>) {
    if beta == 1.0 {
        return;
    }
    let (m, n) = (c.nrows(), c.ncols());
    for j in 0..n {
        let (lo, hi) = match tri {
            None => (0, m),
            Some(Uplo::Upper) => (0, (j + 1).min(m)),
            Some(Uplo::Lower) => (j.min(m), m),
        };
        for i in lo..hi {
            let x = c.rb_mut().get_mut(i, j);
            *x = if beta == 0.0 { 0.0 } else { beta * *x };
        }
    }
}
