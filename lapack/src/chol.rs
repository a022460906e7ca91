//! Cholesky factorisation and solve: `dpotrf_`, `dpotrs_` (both called by
//! Clarabel with `uplo = 'L'`; `'U'` is supported too), plus the LU solver
//! `dgesv_` (declared by Clarabel's LAPACK trait, not called by its solver).

use core::ffi::{c_char, c_int};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch, LltError};
use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_unit_lower_triangular_in_place,
    solve_upper_triangular_in_place,
};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Mat, Par};

use crate::util::{mat_mut, mat_ref, max1, rd_char, Uplo};

/// Cholesky factorisation of a symmetric positive definite `n × n` matrix:
/// `uplo = 'L'`: `A = L L^T`, `L` overwrites the lower triangle;
/// `uplo = 'U'`: `A = U^T U`, `U` overwrites the upper triangle.
/// The other strict triangle is neither read nor written.
///
/// `info`: `0` success; `-k` argument `k` illegal; `k > 0` the leading
/// minor of order `k` is not positive definite (the pivot `k` was `<= 0` or
/// NaN) and the factorisation could not be completed (columns `< k` hold
/// the partial factor, the others their input values).
///
/// # Safety
/// Fortran calling convention: all arguments valid pointers; `a` holds an
/// `lda × n` column-major array (may be dangling if `n == 0`).
#[no_mangle]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    let (n, lda) = (*n, *lda);
    let ul = Uplo::parse(rd_char(uplo));
    *info = if ul.is_none() {
        -1
    } else if n < 0 {
        -2
    } else if lda < max1(n) {
        -4
    } else {
        0
    };
    if *info != 0 || n == 0 {
        return;
    }
    let n = n as usize;
    let mut am = mat_mut(a, n, n, lda as usize);
    // faer factors the lower triangle; U^T U of the upper triangle is the
    // L L^T factorisation of the lower triangle of A^T. faer's blocked
    // algorithm uses the strict upper triangle of its argument as scratch
    // (Clarabel relies on LAPACK leaving it alone: it multiplies the factor
    // as a full matrix), so factor a lower-triangular copy and write back
    // only the referenced triangle.
    let upper = ul == Some(Uplo::Upper);
    let mut l = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        for i in j..n {
            l[(i, j)] = if upper { am[(j, i)] } else { am[(i, j)] };
        }
    }
    let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    let res = cholesky_in_place(
        l.as_mut(),
        Default::default(),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    );
    // On failure at pivot k LAPACK leaves the partial factor in columns < k;
    // write back those columns (the rest stays as the input).
    let done = match res {
        Ok(_) => n,
        Err(LltError::NonPositivePivot { index }) => {
            *info = index as c_int + 1;
            index
        }
    };
    for j in 0..done {
        for i in j..n {
            if upper {
                am[(j, i)] = l[(i, j)];
            } else {
                am[(i, j)] = l[(i, j)];
            }
        }
    }
}

/// Solves `A X = B` with the Cholesky factor computed by [`dpotrf_`]
/// (same `uplo`). `B` (`n × nrhs`, leading dimension `ldb`) is overwritten
/// by `X`. Only the `uplo` triangle of `a` is read.
///
/// `info`: `0` success, `-k` argument `k` illegal.
///
/// # Safety
/// Fortran calling convention: all arguments valid pointers; `a` holds an
/// `lda × n` array, `b` an `ldb × nrhs` array not overlapping `a` (either
/// may be dangling when empty).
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
    let (n, nrhs, lda, ldb) = (*n, *nrhs, *lda, *ldb);
    let ul = Uplo::parse(rd_char(uplo));
    *info = if ul.is_none() {
        -1
    } else if n < 0 {
        -2
    } else if nrhs < 0 {
        -3
    } else if lda < max1(n) {
        -5
    } else if ldb < max1(n) {
        -7
    } else {
        0
    };
    if *info != 0 || n == 0 || nrhs == 0 {
        return;
    }
    let (n, nrhs) = (n as usize, nrhs as usize);
    let am = mat_ref(a, n, n, lda as usize);
    let mut bm = mat_mut(b, n, nrhs, ldb as usize);
    // Express the factor as L (lower) with A = L L^T in both cases.
    let l = match ul {
        Some(Uplo::Upper) => am.transpose(),
        _ => am,
    };
    solve_lower_triangular_in_place(l, bm.rb_mut(), Par::Seq);
    solve_upper_triangular_in_place(l.transpose(), bm, Par::Seq);
}

/// Solves the general system `A X = B` by LU factorisation with partial
/// pivoting, `P A = L U`. On exit `a` holds `L` (unit diagonal not stored)
/// and `U`, `ipiv` the 1-based row interchanges (row `i` was swapped with
/// row `ipiv[i]`, applied in order `i = 1..n`, as in LAPACK) and `b` the
/// solution `X`.
///
/// `info`: `0` success; `-k` argument `k` illegal; `k > 0`: `U(k,k)` is
/// exactly zero, the factorisation is complete but `X` was not computed.
///
/// Not called by Clarabel 0.11's solver (declared by its LAPACK trait only).
///
/// # Safety
/// Fortran calling convention: all arguments valid pointers; `a` holds an
/// `lda × n` array, `ipiv` `n` integers, `b` an `ldb × nrhs` array; no
/// overlap.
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
    let (n, nrhs, lda, ldb) = (*n, *nrhs, *lda, *ldb);
    *info = if n < 0 {
        -1
    } else if nrhs < 0 {
        -2
    } else if lda < max1(n) {
        -4
    } else if ldb < max1(n) {
        -7
    } else {
        0
    };
    if *info != 0 || n == 0 {
        return;
    }
    let (n, nrhs) = (n as usize, nrhs as usize);
    let mut am = mat_mut(a, n, n, lda as usize);
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let mut mem = MemBuffer::new(lu_in_place_scratch::<usize, f64>(
        n,
        n,
        Par::Seq,
        Default::default(),
    ));
    let _ = lu_in_place(
        am.rb_mut(),
        &mut perm,
        &mut perm_inv,
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    );
    // faer builds `perm` from a sequence of interchanges (i, i + t_i);
    // recover that LAPACK-style sequence by replaying it.
    let ipiv = core::slice::from_raw_parts_mut(ipiv, n);
    let mut cur: Vec<usize> = (0..n).collect();
    let mut pos: Vec<usize> = (0..n).collect(); // pos[row] = index in cur
    for i in 0..n {
        let j = pos[perm[i]];
        ipiv[i] = (j + 1) as c_int;
        let (ri, rj) = (cur[i], cur[j]);
        cur.swap(i, j);
        pos[ri] = j;
        pos[rj] = i;
    }
    if let Some(k) = (0..n).find(|&k| am[(k, k)] == 0.0) {
        *info = k as c_int + 1;
        return;
    }
    if nrhs == 0 {
        return;
    }
    let mut bm = mat_mut(b, n, nrhs, ldb as usize);
    for (i, &p) in ipiv.iter().enumerate() {
        let p = p as usize - 1;
        if p != i {
            for c in 0..nrhs {
                let t = bm[(i, c)];
                bm[(i, c)] = bm[(p, c)];
                bm[(p, c)] = t;
            }
        }
    }
    solve_unit_lower_triangular_in_place(am.rb(), bm.rb_mut(), Par::Seq);
    solve_upper_triangular_in_place(am.rb(), bm, Par::Seq);
}
