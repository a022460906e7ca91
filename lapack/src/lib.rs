//! # coreg-lapack — pure-Rust BLAS/LAPACK symbols for Clarabel's SDP support
//!
//! [Clarabel](clarabel) solves semidefinite programs (its `sdp` feature, the
//! [`PSDTriangleConeT`](clarabel::solver::PSDTriangleConeT) cone) by calling
//! dense BLAS/LAPACK routines through the `blas`/`lapack` crates, i.e. it
//! needs the Fortran symbols `dgemm_`, `dpotrf_`, … at link time. The usual
//! way to provide them (`sdp-openblas`, `sdp-mkl`, `sdp-netlib`,
//! `sdp-accelerate`) pulls in a system or C/Fortran library. coreg must
//! build with nothing but a Rust toolchain, so this crate **defines those
//! symbols itself** (`#[no_mangle] extern "C"`, Fortran calling convention)
//! and implements them on top of [faer].
//!
//! It depends on `clarabel` with features `sdp`, `blas-src`, `lapack-src`
//! and **no backend**: `blas-src`/`lapack-src` without a backend feature
//! are empty crates, so the only definitions of the symbols are the ones
//! here.
//!
//! ## Using it (the linking pattern)
//!
//! rustc only hands a dependency to the linker if the depending crate
//! actually uses it, and nothing in Clarabel names this crate. So every
//! binary, test or example that runs Clarabel must use `coreg-lapack`
//! somewhere:
//!
//! * **Preferred:** depend on `coreg-lapack` only and use the re-exported
//!   Clarabel, [`coreg_lapack::clarabel`](clarabel) (this also pins the
//!   Clarabel version and features):
//!   ```
//!   use coreg_lapack::clarabel::solver::{DefaultSolver, PSDTriangleConeT};
//!   ```
//! * A crate that depends on `clarabel` directly as well must name this
//!   crate once in the root of each binary / test / example target:
//!   ```
//!   use coreg_lapack as _;
//!   ```
//!   Without it the link fails with `undefined symbol: dgemm_` (and the
//!   other seven Clarabel needs). Both forms were verified with rustc's
//!   default `rust-lld` and with GNU ld (`-C linker-features=-lld`);
//!   `tests/link_pattern.rs` exercises the second form.
//! * [`link()`] is an explicit alternative to the `use` line (a call that
//!   references every symbol); it is never required.
//!
//! ## Routines
//!
//! Double precision only. The first eight are the ones Clarabel 0.11.1's
//! solver actually calls (verified in its `src/algebra/dense/blas/*.rs` and
//! by linking Clarabel without any backend); the rest are declared by
//! Clarabel's BLAS/LAPACK traits but unreachable from its solver, and are
//! provided because they are cheap.
//!
//! | symbol | Clarabel calls it with | implemented options | faer routine |
//! |---|---|---|---|
//! | `dgemm_`  | `transa, transb ∈ {N, T}` | `N`, `T`, `C` | `matmul` |
//! | `dsyrk_`  | `uplo = U`, `trans = N` | `U`/`L` × `N`/`T`/`C` | triangular `matmul` |
//! | `dsyr2k_` | `uplo = U`, `trans = N` | `U`/`L` × `N`/`T`/`C` | triangular `matmul` |
//! | `dpotrf_` | `uplo = L` (dense blocks ≥ 4×4) | `U`, `L` | `cholesky_in_place` (on a copy) |
//! | `dpotrs_` | `uplo = L` | `U`, `L` | triangular solves |
//! | `dsyevr_` | `jobz = N` (and `V`), `range = A`, `uplo = U`, `abstol = -1`, workspace query | `jobz` `N`/`V`; `range` `A`/`V`/`I`; `uplo` `U`/`L` | `self_adjoint_evd` |
//! | `dgesdd_` | `jobz = S`, workspace query | `A`, `S`, `O`, `N` | `svd` |
//! | `dgesvd_` | `jobu = jobvt = S` (only if its SVD engine is switched to QR; never by the solver) | `A`, `S`, `O`, `N` each | `svd` |
//! | `dgemv_`  | — | `N`, `T`, `C`, any nonzero `incx`/`incy` | `matmul` |
//! | `dsymv_`  | — | `U`, `L`, any nonzero `incx`/`incy` | triangular `matmul` |
//! | `dgesv_`  | — | (no options) | `lu_in_place` (partial pivoting) |
//!
//! Conventions, as in the reference implementations:
//! * all arguments by pointer, column-major arrays with leading dimensions
//!   (`ld ≥ max(1, rows)`), characters case-insensitive;
//! * BLAS: `beta = 0` never reads `C`/`y` (NaN garbage is discarded),
//!   `alpha = 0` never reads `A`/`B`/`x`; `dsyrk_`/`dsyr2k_` read and write
//!   only the `uplo` triangle of `C`;
//! * LAPACK: `info = -k` for an illegal `k`-th argument (same checks and
//!   order as LAPACK); `dpotrf_` returns `info = k > 0` when the leading
//!   minor of order `k` is not positive definite, and never touches the
//!   other triangle (Clarabel multiplies the factor as a full matrix and
//!   relies on its zero strict upper part); `dsyevr_` returns
//!   eigenvalues ascending with orthonormal eigenvectors in `Z` (`ldz`);
//!   the SVDs return singular values descending;
//! * workspace queries (`lwork = -1`; for `dsyevr_` also `liwork = -1`)
//!   only check the arguments and return a size in `work[0]`
//!   (`iwork[0]`): `dsyevr_` returns and enforces LAPACK's exact minimums
//!   `26n` / `10n`; the SVDs return LAPACK's documented sufficient sizes
//!   and accept any `lwork ≥ 1` (the work arrays are not used — faer
//!   allocates its own scratch).
//!
//! ## Accuracy
//!
//! Results have faer's accuracy: backward stable, errors of order
//! `ε·n·‖A‖` like LAPACK, but not bit-identical to reference LAPACK/OpenBLAS
//! (different blocking, eigen/SVD algorithms, and sign choices of singular
//! vectors / eigenvectors, which are only defined up to sign anyway).
//! `dsyevr_` ignores `abstol` and always computes to full working accuracy
//! (what `abstol ≤ 0` requests). All routines run single-threaded
//! (`Par::Seq`) and allocate their scratch on the heap.
//!
//! ## Unsupported / differences
//!
//! * single precision and complex routines (`sgemm_`, `zgemm_`, …) — Clarabel
//!   only instantiates `f64` in coreg, and none are linked;
//! * `dsyevr_`'s `abstol` (ignored, see above); `isuppz` is filled from the
//!   actual non-zero pattern of each returned eigenvector (for any `range`);
//! * `A` is left unchanged where LAPACK says it is "destroyed" (`dsyevr_`,
//!   SVDs without an `'O'` option) — callers may not rely on either;
//! * on non-convergence (NaN/Inf input) the eigen/SVD routines return
//!   `info = 1` without LAPACK's extra diagnostics (e.g. `dgesvd_`'s
//!   unconverged superdiagonal in `work`);
//! * illegal BLAS arguments print an `XERBLA`-style message to stderr and
//!   return (as OpenBLAS/MKL do; reference `XERBLA` would stop the program);
//!   LAPACK routines only set `info`.
//!
//! The [`psd`] module documents and implements Clarabel's scaled
//! upper-triangular vectorisation of PSD cone variables.

#![allow(clippy::too_many_arguments)]

mod blas;
mod chol;
mod eig;
pub mod psd;
mod svd;
mod util;

pub use blas::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_};
pub use chol::{dgesv_, dpotrf_, dpotrs_};
pub use eig::dsyevr_;
pub use svd::{dgesdd_, dgesvd_};
pub use util::last_illegal_argument;

/// The Clarabel crate this crate provides BLAS/LAPACK for (version 0.11,
/// features `sdp`, `blas-src`, `lapack-src`, no backend). Using Clarabel
/// through this path guarantees the symbols are linked.
pub use clarabel;

/// Names of the Fortran symbols this crate defines, the eight called by
/// Clarabel 0.11's solver first.
pub const SYMBOLS: [&str; 11] = [
    "dgemm_", "dsyrk_", "dsyr2k_", "dpotrf_", "dpotrs_", "dsyevr_", "dgesdd_", "dgesvd_", "dgemv_",
    "dsymv_", "dgesv_",
];

/// References every symbol of this crate from the caller.
///
/// An explicit, greppable alternative to `use coreg_lapack as _;`: calling
/// it (e.g. first thing in `main`) makes the crate "used" and creates
/// references to all its symbols from the caller's object file, so they
/// are linked whatever the linker or library order. Not required with the
/// patterns in the [crate docs](crate). It does nothing at run time beyond
/// passing the symbol addresses to an optimisation barrier.
#[inline(never)]
pub fn link() {
    let addrs: [*const (); 11] = [
        dgemm_ as *const (),
        dsyrk_ as *const (),
        dsyr2k_ as *const (),
        dpotrf_ as *const (),
        dpotrs_ as *const (),
        dsyevr_ as *const (),
        dgesdd_ as *const (),
        dgesvd_ as *const (),
        dgemv_ as *const (),
        dsymv_ as *const (),
        dgesv_ as *const (),
    ];
    core::hint::black_box(addrs);
}
