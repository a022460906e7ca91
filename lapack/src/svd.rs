//! Singular value decompositions `dgesdd_` and `dgesvd_`.
//!
//! Clarabel calls `dgesdd_` with `jobz = 'S'` (its default
//! divide-and-conquer engine; square matrices from the PSD cone scaling and
//! chordal PSD completion) after an `lwork = -1` query, and `dgesvd_` with
//! `jobu = jobvt = 'S'` only if its SVD engine is switched to the QR
//! algorithm (which the 0.11 solver never does). Every `jobz` / `jobu` /
//! `jobvt` option (`'A'`, `'S'`, `'O'`, `'N'`) is implemented here.
//!
//! Both routines compute the same thing with faer's SVD (bidiagonalisation
//! + divide and conquer / QR); they differ only in their interfaces.

use core::ffi::{c_char, c_int};

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
use faer::{Mat, Par};

use crate::util::{lsame, mat_mut, mat_ref, max1, rd_char, set_work_size};

/// What to do with one side's singular vectors.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Job {
    /// all `m` (resp. `n`) vectors into the dedicated array
    All,
    /// the first `min(m, n)` vectors into the dedicated array
    Some,
    /// the first `min(m, n)` vectors overwrite `A`
    Overwrite,
    /// no vectors
    None,
}

impl Job {
    fn parse(c: c_char) -> Option<Self> {
        if lsame(c, b'A') {
            Some(Job::All)
        } else if lsame(c, b'S') {
            Some(Job::Some)
        } else if lsame(c, b'O') {
            Some(Job::Overwrite)
        } else if lsame(c, b'N') {
            Some(Job::None)
        } else {
            None
        }
    }

    fn compute(self) -> ComputeSvdVectors {
        match self {
            Job::All => ComputeSvdVectors::Full,
            Job::Some | Job::Overwrite => ComputeSvdVectors::Thin,
            Job::None => ComputeSvdVectors::No,
        }
    }
}

/// Computes the SVD of the `m × n` matrix stored at `a` and scatters the
/// results following `ju` (left vectors) / `jv` (right vectors, written
/// transposed as `V^T`). Returns `false` if the SVD did not converge or
/// produced non-finite values.
///
/// # Safety
/// `a` is `lda × n`, `s` has `min(m, n)` entries, `u` is `ldu × ucols`
/// (`ucols = m` for `All`, `min(m,n)` for `Some`), `vt` is `ldvt × n`
/// (`n` rows for `All`, `min(m,n)` for `Some`); `m, n > 0`.
#[allow(clippy::too_many_arguments)]
unsafe fn svd_core(
    ju: Job,
    jv: Job,
    m: usize,
    n: usize,
    a: *mut f64,
    lda: usize,
    s: *mut f64,
    u: *mut f64,
    ldu: usize,
    vt: *mut f64,
    ldvt: usize,
) -> bool {
    let mn = m.min(n);
    let (cu, cv) = (ju.compute(), jv.compute());
    let ucols = if ju == Job::All { m } else { mn };
    let vcols = if jv == Job::All { n } else { mn };
    let mut um = Mat::<f64>::zeros(if cu == ComputeSvdVectors::No { 0 } else { m }, ucols);
    let mut vm = Mat::<f64>::zeros(if cv == ComputeSvdVectors::No { 0 } else { n }, vcols);
    let mut sd = Diag::<f64>::zeros(mn);
    let mut mem = MemBuffer::new(svd_scratch::<f64>(
        m,
        n,
        cu,
        cv,
        Par::Seq,
        Default::default(),
    ));
    let res = svd(
        mat_ref(a, m, n, lda),
        sd.as_mut(),
        (cu != ComputeSvdVectors::No).then_some(um.as_mut()),
        (cv != ComputeSvdVectors::No).then_some(vm.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    );
    let sv = sd.column_vector();
    if res.is_err() || (0..mn).any(|i| !sv[i].is_finite()) {
        return false;
    }
    // faer sorts nonincreasingly and returns nonnegative values; LAPACK
    // guarantees the same, so copy straight through.
    for i in 0..mn {
        *s.add(i) = sv[i];
    }
    match ju {
        Job::All | Job::Some => mat_mut(u, m, ucols, ldu).copy_from(&um),
        Job::Overwrite => mat_mut(a, m, mn, lda).copy_from(&um),
        Job::None => {}
    }
    match jv {
        Job::All | Job::Some => mat_mut(vt, vcols, n, ldvt).copy_from(vm.transpose()),
        Job::Overwrite => mat_mut(a, mn, n, lda).copy_from(vm.transpose()),
        Job::None => {}
    }
    true
}

/// Singular value decomposition `A = U Σ V^T` of a real `m × n` matrix
/// (LAPACK's divide-and-conquer driver interface).
///
/// * `jobz = 'A'`: all `m` columns of `U` (`ldu ≥ m`) and all `n` rows of
///   `V^T` (`ldvt ≥ n`);
/// * `'S'`: the first `min(m,n)` columns of `U` / rows of `V^T`
///   (`ldu ≥ m`, `ldvt ≥ min(m,n)`);
/// * `'O'`: if `m ≥ n` the first `n` columns of `U` overwrite `A` and
///   `V^T` goes to `vt`; otherwise `U` goes to `u` and the first `m` rows of
///   `V^T` overwrite `A`;
/// * `'N'`: singular values only.
///
/// `s[0..min(m,n)]` receives the singular values in descending order. For
/// `jobz != 'O'` `A` is left unchanged (LAPACK only promises it is
/// destroyed). `iwork` (`8·min(m,n)`) is not used.
///
/// Workspace: `lwork = -1` returns LAPACK's documented sufficient size in
/// `work[0]`; otherwise any `lwork ≥ 1` is accepted (the array is not used
/// beyond `work[0]`), `lwork < 1` gives `info = -12`.
///
/// `info`: `0` success; `-k` argument `k` illegal; `1` no convergence
/// (e.g. NaN/Inf input).
///
/// # Safety
/// Fortran calling convention: all arguments valid pointers to arrays of
/// the LAPACK-documented sizes (`a` `lda × n`, `s` `min(m,n)`, `u`/`vt` as
/// required by `jobz`, `work` `max(1, lwork)`), no overlap between outputs
/// and inputs.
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
    let (m, n, lda, ldu, ldvt, lwork) = (*m, *n, *lda, *ldu, *ldvt, *lwork);
    let job = Job::parse(rd_char(jobz));
    let mn = m.min(n);
    let (wa, ws, wo) = (
        job == Some(Job::All),
        job == Some(Job::Some),
        job == Some(Job::Overwrite),
    );
    *info = if job.is_none() {
        -1
    } else if m < 0 {
        -2
    } else if n < 0 {
        -3
    } else if lda < max1(m) {
        -5
    } else if ldu < 1 || ((wa || ws) && ldu < m) || (wo && m < n && ldu < m) {
        -8
    } else if ldvt < 1 || (wa && ldvt < n) || (ws && ldvt < mn) || (wo && m >= n && ldvt < n) {
        -10
    } else {
        0
    };
    if *info == 0 {
        let (mnu, mxu) = (mn.max(0) as usize, m.max(n).max(0) as usize);
        let opt = match job {
            Some(Job::None) => 3 * mnu + mxu.max(7 * mnu),
            Some(Job::Overwrite) => 3 * mnu + mxu.max(5 * mnu * mnu + 4 * mnu),
            Some(Job::Some) => 4 * mnu * mnu + 7 * mnu,
            _ => 4 * mnu * mnu + 6 * mnu + mxu,
        };
        set_work_size(work, opt.max(1));
        if lwork < 1 && lwork != -1 {
            *info = -12;
        }
    }
    if *info != 0 || lwork == -1 || m == 0 || n == 0 {
        return;
    }
    let (mu, nu) = (m as usize, n as usize);
    // 'O' maps to one overwritten side and one side in its own array.
    let (ju, jv) = match job.unwrap_or(Job::None) {
        Job::Overwrite if mu >= nu => (Job::Overwrite, Job::Some),
        Job::Overwrite => (Job::Some, Job::Overwrite),
        j => (j, j),
    };
    if !svd_core(
        ju,
        jv,
        mu,
        nu,
        a,
        lda as usize,
        s,
        u,
        ldu as usize,
        vt,
        ldvt as usize,
    ) {
        *info = 1;
    }
}

/// Singular value decomposition `A = U Σ V^T` of a real `m × n` matrix
/// (LAPACK's QR-iteration driver interface).
///
/// * `jobu = 'A'`: all `m` columns of `U` in `u` (`ldu ≥ m`); `'S'`: the
///   first `min(m,n)` columns in `u`; `'O'`: the first `min(m,n)` columns
///   overwrite `A`; `'N'`: none.
/// * `jobvt = 'A'`: all `n` rows of `V^T` in `vt` (`ldvt ≥ n`); `'S'`: the
///   first `min(m,n)` rows (`ldvt ≥ min(m,n)`); `'O'`: the first `min(m,n)`
///   rows overwrite `A`; `'N'`: none. `jobu` and `jobvt` cannot both be
///   `'O'` (`info = -2`).
///
/// `s[0..min(m,n)]` receives the singular values in descending order.
/// Without an `'O'` option `A` is left unchanged.
///
/// Workspace: `lwork = -1` returns LAPACK's documented minimum
/// `max(1, 3·min(m,n) + max(m,n), 5·min(m,n))` in `work[0]`; otherwise any
/// `lwork ≥ 1` is accepted, `lwork < 1` gives `info = -13`.
///
/// `info`: `0` success; `-k` argument `k` illegal; `1` no convergence.
/// (Unlike LAPACK, `work[1..]` does not receive an unconverged
/// superdiagonal.)
///
/// # Safety
/// Fortran calling convention: all arguments valid pointers to arrays of
/// the LAPACK-documented sizes, no overlap between outputs and inputs.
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
    let (m, n, lda, ldu, ldvt, lwork) = (*m, *n, *lda, *ldu, *ldvt, *lwork);
    let ju = Job::parse(rd_char(jobu));
    let jv = Job::parse(rd_char(jobvt));
    let mn = m.min(n);
    let uas = matches!(ju, Some(Job::All | Job::Some));
    *info = if ju.is_none() {
        -1
    } else if jv.is_none() || (ju == Some(Job::Overwrite) && jv == Some(Job::Overwrite)) {
        -2
    } else if m < 0 {
        -3
    } else if n < 0 {
        -4
    } else if lda < max1(m) {
        -6
    } else if ldu < 1 || (uas && ldu < m) {
        -9
    } else if ldvt < 1 || (jv == Some(Job::All) && ldvt < n) || (jv == Some(Job::Some) && ldvt < mn)
    {
        -11
    } else {
        0
    };
    if *info == 0 {
        let (mnu, mxu) = (mn.max(0) as usize, m.max(n).max(0) as usize);
        set_work_size(work, (3 * mnu + mxu).max(5 * mnu).max(1));
        if lwork < 1 && lwork != -1 {
            *info = -13;
        }
    }
    if *info != 0 || lwork == -1 || m == 0 || n == 0 {
        return;
    }
    if !svd_core(
        ju.unwrap_or(Job::None),
        jv.unwrap_or(Job::None),
        m as usize,
        n as usize,
        a,
        lda as usize,
        s,
        u,
        ldu as usize,
        vt,
        ldvt as usize,
    ) {
        *info = 1;
    }
}
