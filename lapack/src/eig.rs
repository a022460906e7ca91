//! Symmetric eigensolver `dsyevr_`.
//!
//! Clarabel calls it with `jobz = 'N'` (eigenvalues only; PSD cone step
//! length) and `jobz = 'V'` (not reached by the 0.11 solver, but part of its
//! engine), always `range = 'A'`, `uplo = 'U'`, `abstol = -1` and a workspace
//! query (`lwork = liwork = -1`) first. All of `jobz = 'N'/'V'`,
//! `range = 'A'/'V'/'I'` and `uplo = 'U'/'L'` are implemented.
//!
//! The eigen-decomposition itself is faer's self-adjoint EVD (Householder
//! tridiagonalisation + implicit QR / divide and conquer), not LAPACK's
//! MRRR. `abstol` is accepted and ignored: faer always works to full
//! working accuracy, which is at least what `abstol <= 0` asks of LAPACK.

use core::ffi::{c_char, c_int};

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::{Mat, Par};

use crate::util::{lsame, mat_mut, mat_ref, max1, rd_char, set_work_size, Uplo};

/// Which eigenvalues `dsyevr_` selects.
enum Range {
    All,
    /// half-open interval `(vl, vu]`
    Value(f64, f64),
    /// 1-based inclusive index range `il..=iu`
    Index(usize, usize),
}

/// Selected eigenvalues (and optionally eigenvectors) of a real symmetric
/// `n × n` matrix given by its `uplo` triangle.
///
/// * `jobz`: `'N'` eigenvalues only, `'V'` eigenvalues and eigenvectors.
/// * `range`: `'A'` all, `'V'` those in the half-open interval `(vl, vu]`,
///   `'I'` the `il`-th through `iu`-th (1-based, ascending).
/// * On exit `m` is the number of eigenvalues found, `w[0..m]` holds them in
///   ascending order and (for `'V'`) column `j < m` of `Z` (`n × m`,
///   leading dimension `ldz`) the orthonormal eigenvector for `w[j]`;
///   `isuppz[2j..2j+2]` the 1-based first/last non-zero row of that column.
///   `Z` is not referenced for `jobz = 'N'`. `A` is left unchanged (LAPACK
///   only promises it is destroyed).
/// * Workspace: `lwork >= max(1, 26n)`, `liwork >= max(1, 10n)` as in
///   LAPACK (the arrays are not otherwise used). If `lwork == -1` or
///   `liwork == -1` only the argument checks run and the sizes are returned
///   in `work[0]` / `iwork[0]`.
/// * `info`: `0` success; `-k` argument `k` illegal; `1` the eigensolver
///   failed to converge (e.g. NaN/Inf input).
///
/// # Safety
/// Fortran calling convention: every argument is a valid pointer to data of
/// the LAPACK-documented size: `a` `lda × n`; `w` `n`; `z` `ldz × m` when
/// `jobz = 'V'` (unused otherwise); `isuppz` `2·max(1, m)`; `work`
/// `max(1, lwork)`; `iwork` `max(1, liwork)`. No output overlaps another
/// argument.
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
    let _ = abstol;
    let (jz, rg) = (rd_char(jobz), rd_char(range));
    let (n, lda, ldz, lwork, liwork) = (*n, *lda, *ldz, *lwork, *liwork);
    let wantz = lsame(jz, b'V');
    let alleig = lsame(rg, b'A');
    let valeig = lsame(rg, b'V');
    let indeig = lsame(rg, b'I');
    let ul = Uplo::parse(rd_char(uplo));
    let lquery = lwork == -1 || liwork == -1;
    let lwmin = max1(26 * n);
    let liwmin = max1(10 * n);

    *info = 0;
    if !(wantz || lsame(jz, b'N')) {
        *info = -1;
    } else if !(alleig || valeig || indeig) {
        *info = -2;
    } else if ul.is_none() {
        *info = -3;
    } else if n < 0 {
        *info = -4;
    } else if lda < max1(n) {
        *info = -6;
    } else if valeig && n > 0 && *vu <= *vl {
        *info = -8;
    } else if indeig && (*il < 1 || *il > max1(n)) {
        *info = -9;
    } else if indeig && (*iu < n.min(*il) || *iu > n) {
        *info = -10;
    } else if ldz < 1 || (wantz && ldz < n) {
        *info = -15;
    }
    if *info == 0 {
        set_work_size(work, lwmin as usize);
        if !iwork.is_null() {
            *iwork = liwmin;
        }
        if lwork < lwmin && !lquery {
            *info = -18;
        } else if liwork < liwmin && !lquery {
            *info = -20;
        }
    }
    if *info != 0 || lquery {
        return;
    }
    *m = 0;
    if n == 0 {
        return;
    }
    let sel = if valeig {
        Range::Value(*vl, *vu)
    } else if indeig {
        Range::Index(*il as usize, *iu as usize)
    } else {
        Range::All
    };
    let n = n as usize;
    let am = mat_ref(a, n, n, lda as usize);
    // faer reads the lower triangle; the upper triangle of A is the lower
    // triangle of A^T.
    let lower = match ul {
        Some(Uplo::Upper) => am.transpose(),
        _ => am,
    };

    let compute = if wantz {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let mut s = Diag::<f64>::zeros(n);
    let mut u = if wantz {
        Mat::<f64>::zeros(n, n)
    } else {
        Mat::<f64>::zeros(0, 0)
    };
    let mut mem = MemBuffer::new(self_adjoint_evd_scratch::<f64>(
        n,
        compute,
        Par::Seq,
        Default::default(),
    ));
    let res = self_adjoint_evd(
        lower,
        s.as_mut(),
        if wantz { Some(u.as_mut()) } else { None },
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    );
    if res.is_err() {
        *info = 1;
        return;
    }
    let evals = s.column_vector();
    if (0..n).any(|i| !evals[i].is_finite()) {
        *info = 1;
        return;
    }
    // faer returns eigenvalues in nondecreasing order; enforce it anyway
    // (stable sort keeps the vectors paired).
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| evals[i].total_cmp(&evals[j]));

    let chosen: Vec<usize> = match sel {
        Range::All => order,
        Range::Index(lo, hi) => order[lo - 1..hi].to_vec(),
        Range::Value(lo, hi) => order
            .into_iter()
            .filter(|&i| evals[i] > lo && evals[i] <= hi)
            .collect(),
    };
    let mcount = chosen.len();
    *m = mcount as c_int;
    for (dst, &src) in chosen.iter().enumerate() {
        *w.add(dst) = evals[src];
    }
    if wantz && mcount > 0 {
        let mut zm = mat_mut(z, n, mcount, ldz as usize);
        for (dst, &src) in chosen.iter().enumerate() {
            let mut first = 0usize;
            let mut last = 0usize;
            for i in 0..n {
                let v = u[(i, src)];
                zm[(i, dst)] = v;
                if v != 0.0 {
                    if first == 0 {
                        first = i + 1;
                    }
                    last = i + 1;
                }
            }
            if !isuppz.is_null() {
                *isuppz.add(2 * dst) = first as c_int;
                *isuppz.add(2 * dst + 1) = last as c_int;
            }
        }
    }
}
