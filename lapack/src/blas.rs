//! Level-2/3 BLAS: `dgemm_`, `dsyrk_`, `dsyr2k_` (called by Clarabel) and
//! `dgemv_`, `dsymv_` (declared by Clarabel's BLAS trait, not called by its
//! solver; provided for completeness).
//!
//! Semantics follow the reference BLAS exactly, including the rules that
//! matter for correctness with uninitialised memory:
//! * `beta == 0`: `C`/`y` is never read (NaN/Inf garbage is overwritten);
//! * `alpha == 0` (or an empty inner dimension): `A`/`B`/`x` are never read;
//! * `dsyrk_`/`dsyr2k_`/`dsymv_` reference (read or write) only the `uplo`
//!   triangle of `C`/`A`.
//!
//! Illegal arguments are reported like the default `XERBLA` of
//! OpenBLAS/MKL: a message on stderr, and the call returns without touching
//! any output.

use core::ffi::{c_char, c_int};

use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::reborrow::ReborrowMut;
use faer::{Accum, MatRef, Par};

use crate::util::{lsame, mat_mut, mat_ref, max1, rd_char, scale, vec_mut, vec_ref, xerbla, Uplo};

/// Parses a BLAS `TRANS` option: `Some(false)` for `'N'`, `Some(true)` for
/// `'T'`/`'C'` (identical for real data), `None` otherwise.
fn parse_trans(c: c_char) -> Option<bool> {
    if lsame(c, b'N') {
        Some(false)
    } else if lsame(c, b'T') || lsame(c, b'C') {
        Some(true)
    } else {
        None
    }
}

fn tri_structure(uplo: Uplo) -> BlockStructure {
    match uplo {
        Uplo::Upper => BlockStructure::TriangularUpper,
        Uplo::Lower => BlockStructure::TriangularLower,
    }
}

/// `C := alpha * op(A) * op(B) + beta * C` (general matrix product).
///
/// `op(X)` is `X` for `'N'` and `X^T` for `'T'`/`'C'`; `op(A)` is `m × k`,
/// `op(B)` is `k × n`, `C` is `m × n`.
///
/// # Safety
/// Fortran calling convention: every argument is a valid pointer to
/// initialised data of the documented BLAS size. `a` must hold an
/// `lda × ka` column-major array (`ka = k` for `'N'`, else `m`), `b` an
/// `ldb × kb` array (`kb = n` for `'N'`, else `k`), `c` an `ldc × n`
/// array that does not overlap `a` or `b`. Array pointers may be dangling
/// when the corresponding matrix is empty.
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
    let (m, n, k) = (*m, *n, *k);
    let (lda, ldb, ldc) = (*lda, *ldb, *ldc);
    let ta = parse_trans(rd_char(transa));
    let tb = parse_trans(rd_char(transb));
    let nrowa = if ta == Some(false) { m } else { k };
    let nrowb = if tb == Some(false) { k } else { n };
    let info = if ta.is_none() {
        1
    } else if tb.is_none() {
        2
    } else if m < 0 {
        3
    } else if n < 0 {
        4
    } else if k < 0 {
        5
    } else if lda < max1(nrowa) {
        8
    } else if ldb < max1(nrowb) {
        10
    } else if ldc < max1(m) {
        13
    } else {
        0
    };
    if info != 0 {
        xerbla("DGEMM ", info);
        return;
    }
    let (ta, tb) = (ta.unwrap_or(false), tb.unwrap_or(false));
    let (alpha, beta) = (*alpha, *beta);
    if m == 0 || n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let (m, n, k) = (m as usize, n as usize, k as usize);
    let mut cm = mat_mut(c, m, n, ldc as usize);
    if alpha == 0.0 || k == 0 {
        scale(cm, beta, None);
        return;
    }
    let am = if ta {
        mat_ref(a, k, m, lda as usize).transpose()
    } else {
        mat_ref(a, m, k, lda as usize)
    };
    let bm = if tb {
        mat_ref(b, n, k, ldb as usize).transpose()
    } else {
        mat_ref(b, k, n, ldb as usize)
    };
    let acc = if beta == 0.0 {
        Accum::Replace
    } else {
        scale(cm.rb_mut(), beta, None);
        Accum::Add
    };
    matmul(cm, acc, am, bm, alpha, Par::Seq);
}

/// Shared core of `dsyrk_`/`dsyr2k_`: `C_tri := beta * C_tri +
/// alpha * sum_p lhs_p * rhs_p` on the `uplo` triangle only.
fn tri_update(
    mut c: faer::MatMut<'_, f64>,
    uplo: Uplo,
    alpha: f64,
    beta: f64,
    terms: &[(MatRef<'_, f64>, MatRef<'_, f64>)],
) {
    let mut acc = if beta == 0.0 {
        Accum::Replace
    } else {
        scale(c.rb_mut(), beta, Some(uplo));
        Accum::Add
    };
    for &(l, r) in terms {
        triangular::matmul(
            c.rb_mut(),
            tri_structure(uplo),
            acc,
            l,
            BlockStructure::Rectangular,
            r,
            BlockStructure::Rectangular,
            alpha,
            Par::Seq,
        );
        acc = Accum::Add;
    }
}

/// Symmetric rank-k update on one triangle of `C` (`n × n`):
/// `'N'`: `C := alpha * A * A^T + beta * C` with `A` `n × k`;
/// `'T'`/`'C'`: `C := alpha * A^T * A + beta * C` with `A` `k × n`.
/// Only the `uplo` (`'U'`/`'L'`) triangle of `C` is read or written.
///
/// # Safety
/// Fortran calling convention: every argument is a valid pointer; `a` holds
/// an `lda × ka` column-major array (`ka = k` for `'N'`, else `n`), `c` an
/// `ldc × n` array not overlapping `a`. Array pointers may be dangling when
/// the corresponding matrix is empty.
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
    let (n, k, lda, ldc) = (*n, *k, *lda, *ldc);
    let ul = Uplo::parse(rd_char(uplo));
    let tr = parse_trans(rd_char(trans));
    let nrowa = if tr == Some(false) { n } else { k };
    let info = if ul.is_none() {
        1
    } else if tr.is_none() {
        2
    } else if n < 0 {
        3
    } else if k < 0 {
        4
    } else if lda < max1(nrowa) {
        7
    } else if ldc < max1(n) {
        10
    } else {
        0
    };
    if info != 0 {
        xerbla("DSYRK ", info);
        return;
    }
    let (ul, tr) = (ul.unwrap_or(Uplo::Upper), tr.unwrap_or(false));
    let (alpha, beta) = (*alpha, *beta);
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let (n, k) = (n as usize, k as usize);
    let cm = mat_mut(c, n, n, ldc as usize);
    if alpha == 0.0 || k == 0 {
        scale(cm, beta, Some(ul));
        return;
    }
    // op = A (n × k) for 'N', A^T for 'T'; C := alpha op op^T + beta C
    let op = if tr {
        mat_ref(a, k, n, lda as usize).transpose()
    } else {
        mat_ref(a, n, k, lda as usize)
    };
    tri_update(cm, ul, alpha, beta, &[(op, op.transpose())]);
}

/// Symmetric rank-2k update on one triangle of `C` (`n × n`):
/// `'N'`: `C := alpha * (A * B^T + B * A^T) + beta * C` with `A`, `B`
/// `n × k`; `'T'`/`'C'`: `C := alpha * (A^T * B + B^T * A) + beta * C` with
/// `A`, `B` `k × n`. Only the `uplo` triangle of `C` is read or written.
///
/// # Safety
/// Fortran calling convention: every argument is a valid pointer; `a`/`b`
/// hold `lda × ka` / `ldb × ka` column-major arrays (`ka = k` for `'N'`,
/// else `n`), `c` an `ldc × n` array not overlapping `a` or `b`. Array
/// pointers may be dangling when the corresponding matrix is empty.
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
    let (n, k, lda, ldb, ldc) = (*n, *k, *lda, *ldb, *ldc);
    let ul = Uplo::parse(rd_char(uplo));
    let tr = parse_trans(rd_char(trans));
    let nrowa = if tr == Some(false) { n } else { k };
    let info = if ul.is_none() {
        1
    } else if tr.is_none() {
        2
    } else if n < 0 {
        3
    } else if k < 0 {
        4
    } else if lda < max1(nrowa) {
        7
    } else if ldb < max1(nrowa) {
        9
    } else if ldc < max1(n) {
        12
    } else {
        0
    };
    if info != 0 {
        xerbla("DSYR2K", info);
        return;
    }
    let (ul, tr) = (ul.unwrap_or(Uplo::Upper), tr.unwrap_or(false));
    let (alpha, beta) = (*alpha, *beta);
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let (n, k) = (n as usize, k as usize);
    let cm = mat_mut(c, n, n, ldc as usize);
    if alpha == 0.0 || k == 0 {
        scale(cm, beta, Some(ul));
        return;
    }
    let (opa, opb) = if tr {
        (
            mat_ref(a, k, n, lda as usize).transpose(),
            mat_ref(b, k, n, ldb as usize).transpose(),
        )
    } else {
        (
            mat_ref(a, n, k, lda as usize),
            mat_ref(b, n, k, ldb as usize),
        )
    };
    tri_update(
        cm,
        ul,
        alpha,
        beta,
        &[(opa, opb.transpose()), (opb, opa.transpose())],
    );
}

/// General matrix-vector product `y := alpha * op(A) * x + beta * y`, `A`
/// `m × n`; `x`/`y` have increments `incx`/`incy` (negative increments
/// traverse the vector backwards, as in BLAS).
///
/// Not called by Clarabel 0.11's solver (declared by its BLAS trait only).
///
/// # Safety
/// Fortran calling convention: every argument is a valid pointer; `a` holds
/// an `lda × n` column-major array, `x` and `y` hold
/// `1 + (len - 1) * |inc|` elements for their respective lengths, and `y`
/// does not overlap `a` or `x`.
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
    let (m, n, lda, incx, incy) = (*m, *n, *lda, *incx, *incy);
    let tr = parse_trans(rd_char(trans));
    let info = if tr.is_none() {
        1
    } else if m < 0 {
        2
    } else if n < 0 {
        3
    } else if lda < max1(m) {
        6
    } else if incx == 0 {
        8
    } else if incy == 0 {
        11
    } else {
        0
    };
    if info != 0 {
        xerbla("DGEMV ", info);
        return;
    }
    let tr = tr.unwrap_or(false);
    let (alpha, beta) = (*alpha, *beta);
    if m == 0 || n == 0 || (alpha == 0.0 && beta == 1.0) {
        return;
    }
    let (m, n) = (m as usize, n as usize);
    let (lenx, leny) = if tr { (m, n) } else { (n, m) };
    let mut ym = vec_mut(y, leny, incy);
    if alpha == 0.0 {
        scale(ym, beta, None);
        return;
    }
    let am = mat_ref(a, m, n, lda as usize);
    let am = if tr { am.transpose() } else { am };
    let xm = vec_ref(x, lenx, incx);
    let acc = if beta == 0.0 {
        Accum::Replace
    } else {
        scale(ym.rb_mut(), beta, None);
        Accum::Add
    };
    matmul(ym, acc, am, xm, alpha, Par::Seq);
}

/// Symmetric matrix-vector product `y := alpha * A * x + beta * y`, with
/// `A` (`n × n`) given by its `uplo` triangle only.
///
/// Not called by Clarabel 0.11's solver (declared by its BLAS trait only).
///
/// # Safety
/// Fortran calling convention: every argument is a valid pointer; `a` holds
/// an `lda × n` column-major array (only the `uplo` triangle is read), `x`
/// and `y` hold `1 + (n - 1) * |inc|` elements, `y` does not overlap `a` or
/// `x`.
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
    let (n, lda, incx, incy) = (*n, *lda, *incx, *incy);
    let ul = Uplo::parse(rd_char(uplo));
    let info = if ul.is_none() {
        1
    } else if n < 0 {
        2
    } else if lda < max1(n) {
        5
    } else if incx == 0 {
        7
    } else if incy == 0 {
        10
    } else {
        0
    };
    if info != 0 {
        xerbla("DSYMV ", info);
        return;
    }
    let ul = ul.unwrap_or(Uplo::Upper);
    let (alpha, beta) = (*alpha, *beta);
    if n == 0 || (alpha == 0.0 && beta == 1.0) {
        return;
    }
    let n = n as usize;
    let mut ym = vec_mut(y, n, incy);
    if alpha == 0.0 {
        scale(ym, beta, None);
        return;
    }
    let am = mat_ref(a, n, n, lda as usize);
    let xm = vec_ref(x, n, incx);
    let acc = if beta == 0.0 {
        Accum::Replace
    } else {
        scale(ym.rb_mut(), beta, None);
        Accum::Add
    };
    // A = T + S^T where T is the stored triangle (with diagonal) and S its
    // strict part: reads only the stored triangle.
    let (tri, strict) = match ul {
        Uplo::Upper => (
            BlockStructure::TriangularUpper,
            BlockStructure::StrictTriangularLower,
        ),
        Uplo::Lower => (
            BlockStructure::TriangularLower,
            BlockStructure::StrictTriangularUpper,
        ),
    };
    let rect = BlockStructure::Rectangular;
    triangular::matmul(ym.rb_mut(), rect, acc, am, tri, xm, rect, alpha, Par::Seq);
    triangular::matmul(
        ym,
        rect,
        Accum::Add,
        am.transpose(),
        strict,
        xm,
        rect,
        alpha,
        Par::Seq,
    );
}
