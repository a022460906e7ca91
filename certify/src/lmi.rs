//! Common quadratic Lyapunov certificate over the vertices, solved with Clarabel.
//!
//! For vertex closed-loop matrices `M_1, …, M_V` (size k) and a decay rate α ≥ 0 we
//! look for `P = P^T` with
//!
//! ```text
//! P ⪰ I,    M_v^T P + P M_v + 2αP ⪯ 0   (v = 1..V),
//! ```
//!
//! minimising `trace P`. Because the LMIs are affine in w, one such P proves
//! `V(x) = x^T P x` decreases at rate 2α along every `M(w)`, w in the convex hull of
//! the vertices — the whole box (quadratic stability). The largest α is found by
//! bisection (the problem is quasi-convex in α). Each P the solver returns is then
//! **verified independently** in f64: `λ_min(P) > 0` and, for every vertex,
//! `λ_max(M_v^T P + P M_v) < 0`, from faer's symmetric eigensolver. The rate reported is
//! the one that P itself proves, `α_P = min_v −λ_max(P^{-1/2}(M_v^T P + P M_v)P^{-1/2})/2`,
//! not the one requested of the solver. A solver status of `Solved` whose P fails the
//! independent check is reported as not certified.
//!
//! **Solving.** Every LMI is posed in balanced coordinates ([`Balancing`]: `x = T x̃`
//! with `T = U D^{-1/2}` from a reference Lyapunov matrix `P_ref = U D Uᵀ`, by default the
//! solution of `M̄ᵀP + PM̄ = −I` for the vertex mean `M̄`, or a certificate of a nearby
//! problem), where `P_ref` becomes `I`; this cures the false infeasibility that the raw
//! coordinates gave for larger designs (n = 3, m = 6). The balanced problem goes first to
//! the dense barrier method of [`super::barrier`] (Hessian in O(k⁴) per vertex); a P it
//! finds is mapped back and verified in the original coordinates like any other. Only
//! when it finds none does Clarabel decide ([`common_lyapunov`]): so a reported
//! infeasibility is always Clarabel's. [`common_lyapunov_quick`], for the steps of a
//! bisection, skips Clarabel and accepts the barrier's duality bound. Which method runs
//! and where progress lines go are [`SolverOptions`] (`crate::sdp`); outcomes carry the
//! typed [`SdpStatus`].
//!
//! **Clarabel encoding.** Variables `x` are the upper-triangle entries of P, column by
//! column (`(0,0), (0,1), (1,1), (0,2), …`). A PSD constraint `S ⪰ 0` is written
//! `s = b − A x ∈ PSDTriangleCone(k)` with `s` the *scaled* upper-triangle
//! vectorisation (off-diagonal entries × √2), Clarabel's convention.

use super::barrier::BarrierOutcome;
use crate::sdp::{solve_with_clarabel, LmiBackend, SdpStatus, SolverOptions, SolverTrace};
use coreg_design::linalg::{symmetric_part, EigenError};
// Clarabel through coreg-lapack, which also links the BLAS/LAPACK symbols its SDP
// support needs (implemented on faer; no system library).
use coreg_lapack::clarabel::algebra::CscMatrix;
use coreg_lapack::clarabel::solver::SupportedConeT;
use faer::{Mat, Side};

/// How one Clarabel solve ended, mapped to a verdict.
#[derive(Debug, Clone, PartialEq)]
pub enum LmiOutcome {
    /// A P was found and passed the independent check.
    Certified(LyapunovCertificate),
    /// The solver proved (or almost proved) the LMI infeasible at this α: no common
    /// quadratic Lyapunov function with this decay rate exists.
    Infeasible {
        /// The status that proved it (Clarabel's, or the barrier's duality bound in
        /// [`common_lyapunov_quick`]).
        status: SdpStatus,
    },
    /// A vertex is not stable at the requested rate (`spectral abscissa ≥ −α`): no
    /// certificate can exist, and no SDP was solved.
    VertexBound {
        /// `max_v` spectral abscissa of the vertices.
        abscissa: f64,
    },
    /// The solver returned a P that failed the independent f64 check.
    CheckFailed {
        /// The solver's status.
        status: SdpStatus,
        /// `λ_min(P)` found.
        min_eig_p: f64,
        /// `max_v λ_max(M_v^T P + P M_v)` found (must be < 0).
        max_vertex_eig: f64,
    },
    /// The solver stopped without an answer (iteration limit, numerical error, …).
    SolverFailed {
        /// The solver's status ([`SdpStatus::InvalidData`] for inconsistent input,
        /// [`SdpStatus::SetupFailed`] when Clarabel refused the problem).
        status: SdpStatus,
    },
}

/// An independently verified common Lyapunov matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct LyapunovCertificate {
    /// The Lyapunov matrix P (k×k, symmetric positive definite).
    pub p: Mat<f64>,
    /// `λ_min(P)` from faer (> 0).
    pub min_eig_p: f64,
    /// `max_v λ_max(M_v^T P + P M_v)` from faer (< 0).
    pub max_vertex_eig: f64,
    /// The decay rate P proves, `α_P` (> 0), 1/s.
    pub decay_rate: f64,
    /// The status of the solve that produced P.
    pub solver_status: SdpStatus,
}

/// Column-major upper-triangle index of entry (i, j), i ≤ j.
fn tri_index(i: usize, j: usize) -> usize {
    j * (j + 1) / 2 + i
}

/// Appends the svec-scaled entries of a symmetric matrix given as a closure over i ≤ j.
fn push_svec(
    col: &mut Vec<(usize, f64)>,
    row_offset: usize,
    k: usize,
    entry: impl Fn(usize, usize) -> f64,
) {
    let sqrt2 = std::f64::consts::SQRT_2;
    for j in 0..k {
        for i in 0..=j {
            let v = entry(i, j);
            if v != 0.0 {
                let scale = if i == j { 1.0 } else { sqrt2 };
                col.push((row_offset + tri_index(i, j), v * scale));
            }
        }
    }
}

/// Builds and solves the SDP for one α. Returns Clarabel's status and x (empty when the
/// solve could not start: [`SdpStatus::SetupFailed`]).
///
/// The problem is posed in *lifted* form: besides the d = k(k+1)/2 entries of P there is
/// one slack vector `s_v = −svec(T_v(P))` per vertex (`T_v(P) = M_v^T P + P M_v + 2αP`),
/// tied to P by equality constraints, and each PSD cone acts on its own slack only.
/// The direct form (every cone acting on all of P) is equivalent but its KKT matrix
/// fills in completely under QDLDL's minimum-degree ordering (about 20× slower here).
fn solve_sdp(
    vertices: &[Mat<f64>],
    alpha: f64,
    trace: Option<&SolverTrace>,
) -> (SdpStatus, Vec<f64>) {
    let problem = lmi_problem(vertices, alpha);
    let (k, nv) = (vertices[0].nrows(), vertices.len());
    solve_with_clarabel(
        (&problem.p, &problem.q, &problem.a, &problem.b),
        &problem.cones,
        problem.entries,
        || format!("common-Lyapunov LMI (k = {k}, {nv} vertices, α = {alpha:.6e})"),
        trace,
    )
}

/// The data of the lifted SDP of [`solve_sdp`] in Clarabel's form `min ½xᵀPx + qᵀx`,
/// `b − Ax ∈ cones`, with `x = (P's upper triangle in [`tri_index`] order, s_1, …, s_V)`.
struct LmiProblem {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    /// `d = k(k+1)/2`, the entries of P (the leading part of x).
    entries: usize,
}

/// Builds [`LmiProblem`] for vertices of one size k ≥ 1 (validated by the caller).
fn lmi_problem(vertices: &[Mat<f64>], alpha: f64) -> LmiProblem {
    let k = vertices[0].nrows();
    let d = k * (k + 1) / 2;
    let nv = vertices.len();
    let nvars = d * (nv + 1);
    // Rows: [0, d): PSD cone P − I; [d, d + nv·d): zero cone s_v + svec(T_v(P)) = 0;
    // [d + nv·d, d + 2·nv·d): PSD cones on s_v.
    let zero_base = d;
    let psd_base = d + nv * d;
    let nrows = d + 2 * nv * d;
    let mut colptr = Vec::with_capacity(nvars + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    let mut col: Vec<(usize, f64)> = Vec::new();
    for j in 0..k {
        for i in 0..=j {
            col.clear();
            // P ⪰ I  ⇔  svec(P) − svec(I) ∈ PSD: A = −svec(E_ij), b = −svec(I).
            push_svec(
                &mut col,
                0,
                k,
                |r, c| if (r, c) == (i, j) { -1.0 } else { 0.0 },
            );
            // E has ones at (i, j) and (j, i). X = M^T E: X[r][j] += M[i][r], X[r][i] += M[j][r] (i ≠ j).
            for (v, m) in vertices.iter().enumerate() {
                let x = |r: usize, c: usize| -> f64 {
                    let mut s = 0.0;
                    if c == j {
                        s += m[(i, r)];
                    }
                    if c == i && i != j {
                        s += m[(j, r)];
                    }
                    s
                };
                let e = |r: usize, c: usize| -> f64 {
                    if (r == i && c == j) || (r == j && c == i) {
                        1.0
                    } else {
                        0.0
                    }
                };
                // T(E)_{rc} = X_{rc} + X_{cr} + 2α E_{rc}; only rows/cols i, j are non-zero.
                push_svec(&mut col, zero_base + v * d, k, |r, c| {
                    if r != i && r != j && c != i && c != j {
                        0.0
                    } else {
                        x(r, c) + x(c, r) + 2.0 * alpha * e(r, c)
                    }
                });
            }
            col.sort_by_key(|&(r, _)| r);
            for &(r, v) in &col {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
    }
    // Slack columns: +1 in its zero-cone row, −1 in its PSD-cone row.
    for v in 0..nv {
        for t in 0..d {
            rowval.push(zero_base + v * d + t);
            nzval.push(1.0);
            rowval.push(psd_base + v * d + t);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
    }
    let a = CscMatrix::new(nrows, nvars, colptr, rowval, nzval);
    let mut b = vec![0.0; nrows];
    for i in 0..k {
        b[tri_index(i, i)] = -1.0;
    }
    let mut q = vec![0.0; nvars];
    for i in 0..k {
        // trace(P): 1 on diagonal entries.
        q[tri_index(i, i)] = 1.0;
    }
    let p = CscMatrix::<f64>::zeros((nvars, nvars));
    let mut cones: Vec<SupportedConeT<f64>> = vec![SupportedConeT::PSDTriangleConeT(k)];
    cones.push(SupportedConeT::ZeroConeT(nv * d));
    cones.extend((0..nv).map(|_| SupportedConeT::PSDTriangleConeT(k)));
    LmiProblem {
        p,
        q,
        a,
        b,
        cones,
        entries: d,
    }
}

fn unpack(k: usize, x: &[f64]) -> Mat<f64> {
    Mat::from_fn(k, k, |r, c| {
        let (i, j) = if r <= c { (r, c) } else { (c, r) };
        x[tri_index(i, j)]
    })
}

fn sym_eigenvalues(a: &Mat<f64>) -> Result<Vec<f64>, EigenError> {
    let sym = symmetric_part(a.as_ref());
    sym.self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| EigenError { dim: a.nrows() })
}

/// Independent f64 check of a candidate P: `(λ_min(P), max_v λ_max(M_v^T P + P M_v), α_P)`.
///
/// `α_P` is the decay rate P proves (−∞ if P is not positive definite).
///
/// # Errors
/// [`EigenError`] if faer's symmetric eigensolver fails.
pub fn verify_certificate(
    vertices: &[Mat<f64>],
    p: &Mat<f64>,
) -> Result<(f64, f64, f64), EigenError> {
    let k = p.nrows();
    let sym_p = symmetric_part(p.as_ref());
    let evd = sym_p
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError { dim: k })?;
    let d = evd.S().column_vector();
    let min_eig_p = (0..k).map(|i| d[i]).fold(f64::INFINITY, f64::min);
    let mut max_vertex_eig = f64::NEG_INFINITY;
    let mut rate = f64::INFINITY;
    // P^{-1/2} = U D^{-1/2} U^T (only meaningful when P ≻ 0).
    let u = evd.U();
    let p_inv_sqrt = Mat::from_fn(k, k, |i, j| {
        (0..k)
            .map(|t| u[(i, t)] * u[(j, t)] / d[t].max(f64::MIN_POSITIVE).sqrt())
            .sum::<f64>()
    });
    for m in vertices {
        let lyap = m.transpose() * &sym_p + &sym_p * m;
        let top = sym_eigenvalues(&lyap)?
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        max_vertex_eig = max_vertex_eig.max(top);
        let scaled = &p_inv_sqrt * &lyap * &p_inv_sqrt;
        let top_scaled = sym_eigenvalues(&scaled)?
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        rate = rate.min(-top_scaled / 2.0);
    }
    if min_eig_p <= 0.0 {
        rate = f64::NEG_INFINITY;
    }
    Ok((min_eig_p, max_vertex_eig, rate))
}

/// A similarity `x = T x̃` that makes the LMI well conditioned: `T = U D^{-1/2}` from the
/// eigendecomposition `P_ref = U D Uᵀ` of a reference Lyapunov matrix. In the new
/// coordinates `M̃ = T⁻¹ M T = D^{1/2} Uᵀ M U D^{-1/2}`, and a matrix `P̃` for the `M̃_v`
/// maps back to `P = T^{-T} P̃ T⁻¹ = U D^{1/2} P̃ D^{1/2} Uᵀ` with
/// `M_vᵀP + P M_v + 2αP = T^{-T}(M̃_vᵀP̃ + P̃M̃_v + 2αP̃)T⁻¹` — a congruence, so the LMIs
/// hold in one set of coordinates iff they hold in the other (and infeasibility too).
/// `P_ref` itself becomes `P̃ = I`, so a reference that (nearly) certifies the vertices
/// puts the SDP's solution near the centre of its cone.
#[derive(Debug, Clone, PartialEq)]
pub struct Balancing {
    /// `T`, with `x = T x̃`.
    pub t: Mat<f64>,
    /// `T⁻¹`.
    pub t_inv: Mat<f64>,
}

impl Balancing {
    /// The identity transform (no balancing).
    pub fn identity(k: usize) -> Self {
        Self {
            t: Mat::identity(k, k),
            t_inv: Mat::identity(k, k),
        }
    }

    /// The balancing built from a symmetric positive definite `p_ref` (`None` if `p_ref`
    /// is empty, not square, not finite or not positive definite to working precision).
    pub fn from_reference(p_ref: &Mat<f64>) -> Option<Self> {
        let k = p_ref.nrows();
        if k == 0 || p_ref.ncols() != k || !p_ref.as_ref().is_all_finite() {
            return None;
        }
        let sym = symmetric_part(p_ref.as_ref());
        let evd = sym.self_adjoint_eigen(Side::Lower).ok()?;
        let d = evd.S().column_vector();
        let top = (0..k).map(|i| d[i]).fold(0.0, f64::max);
        if (0..k).any(|i| d[i] <= top * 1e3 * f64::EPSILON) {
            return None;
        }
        let u = evd.U();
        let t = Mat::from_fn(k, k, |i, j| u[(i, j)] / d[j].sqrt());
        let t_inv = Mat::from_fn(k, k, |i, j| d[i].sqrt() * u[(j, i)]);
        Some(Self { t, t_inv })
    }

    /// The balancing from the Lyapunov matrix of the vertex mean `M̄`
    /// (`M̄ᵀP + P M̄ = −I`), or the identity (of the first vertex's size) when `M̄` is not
    /// Hurwitz, the solve fails, or the vertices are not square of one size.
    pub fn from_vertex_mean(vertices: &[Mat<f64>]) -> Self {
        let k = vertices.first().map_or(0, Mat::nrows);
        if vertices.iter().any(|m| m.nrows() != k || m.ncols() != k) {
            return Self::identity(k);
        }
        let mut mean = Mat::<f64>::zeros(k, k);
        for m in vertices {
            mean += m;
        }
        mean *= 1.0 / vertices.len().max(1) as f64;
        coreg_design::care::solve_lyapunov(mean.as_ref(), Mat::<f64>::identity(k, k).as_ref())
            .ok()
            .and_then(|p| Self::from_reference(&p))
            .unwrap_or_else(|| Self::identity(k))
    }

    /// `T⁻¹ M T`.
    pub fn to_balanced(&self, m: &Mat<f64>) -> Mat<f64> {
        &self.t_inv * m * &self.t
    }

    /// `P = T^{-T} P̃ T⁻¹` (symmetrised).
    pub fn to_original(&self, p_tilde: &Mat<f64>) -> Mat<f64> {
        let p = self.t_inv.transpose() * p_tilde * &self.t_inv;
        symmetric_part(p.as_ref())
    }
}

/// The decay rate a fixed `P ≻ 0` proves over `vertices`, exactly:
/// `α(P) = min_v λ_min(−(M_vᵀP + P M_v), 2P)` (smallest eigenvalue of the pencil), i.e.
/// `min_v −λ_max(L⁻¹(M_vᵀP + P M_v)L^{-T})/2` with `P = L Lᵀ`. Every α ≤ α(P) satisfies
/// `M_vᵀP + P M_v + 2αP ⪯ 0` at every vertex and no larger α does. `−∞` if P is not
/// positive definite.
///
/// # Errors
/// [`EigenError`] if the symmetric eigensolver fails.
pub fn fixed_p_rate(vertices: &[Mat<f64>], p: &Mat<f64>) -> Result<f64, EigenError> {
    Ok(verify_certificate(vertices, p)?.2)
}

/// The largest `s ≥ 0` for which a fixed `P ≻ 0` proves rate `alpha` along the ray
/// `M_v(s) = M_0 + s Δ_v` (`Δ_v = M_v − M_0`, exact for the affine family `M(w)` with
/// box vertices `s·w_v`): with `N = −(M_0ᵀP + P M_0 + 2αP) ≻ 0` and
/// `G_v = Δ_vᵀP + PΔ_v`, the LMI `−N + s G_v ⪯ 0` holds iff
/// `s ≤ 1/λ_max(N^{-1/2} G_v N^{-1/2})` (no limit if that λ_max ≤ 0). Returns 0 if
/// `N` is not positive definite, `f64::INFINITY` if no vertex limits s. Callers must
/// still check the result on the actual vertex matrices (it is a prediction, exact only
/// up to rounding and the affinity of the family).
///
/// # Errors
/// [`EigenError`] if the symmetric eigensolver fails.
pub fn fixed_p_scale(
    nominal: &Mat<f64>,
    vertices: &[Mat<f64>],
    p: &Mat<f64>,
    alpha: f64,
) -> Result<f64, EigenError> {
    let k = p.nrows();
    let lyap = |m: &Mat<f64>| -> Mat<f64> {
        let x = m.transpose() * p;
        Mat::from_fn(k, k, |i, j| x[(i, j)] + x[(j, i)])
    };
    let l0 = lyap(nominal);
    let n = Mat::from_fn(k, k, |i, j| {
        -(l0[(i, j)] + 2.0 * alpha * 0.5 * (p[(i, j)] + p[(j, i)]))
    });
    let evd = n
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError { dim: k })?;
    let d = evd.S().column_vector();
    if (0..k).any(|i| d[i] <= 0.0 || !d[i].is_finite()) {
        return Ok(0.0);
    }
    let u = evd.U();
    let n_inv_sqrt = Mat::from_fn(k, k, |i, j| {
        (0..k)
            .map(|t| u[(i, t)] * u[(j, t)] / d[t].sqrt())
            .sum::<f64>()
    });
    let mut s = f64::INFINITY;
    for m in vertices {
        let g = lyap(&(m - nominal));
        let scaled = &n_inv_sqrt * &g * &n_inv_sqrt;
        let top = sym_eigenvalues(&scaled)?
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        if top > 0.0 {
            s = s.min(1.0 / top);
        }
    }
    Ok(s)
}

/// Looks for a common Lyapunov matrix with decay rate `alpha` over `vertices`.
///
/// The SDP is solved in the coordinates of [`Balancing::from_vertex_mean`]; the P
/// returned is mapped back and verified in the original coordinates.
///
/// All vertices must be square of one size k ≥ 1 (an empty list, or matrices of
/// different sizes, or non-finite data, give [`LmiOutcome::SolverFailed`] with
/// [`SdpStatus::InvalidData`]). Default [`SolverOptions`]; [`common_lyapunov_with`]
/// takes a hint and options.
///
/// # Errors
/// [`EigenError`] if the independent eigenvalue check fails to converge.
pub fn common_lyapunov(vertices: &[Mat<f64>], alpha: f64) -> Result<LmiOutcome, EigenError> {
    common_lyapunov_with(vertices, alpha, None, &SolverOptions::default())
}

/// [`common_lyapunov`] balanced with the reference `hint` (typically a certificate of
/// a nearby problem) instead of the vertex-mean Lyapunov matrix; an unusable hint
/// (not positive definite, wrong size) falls back to the default balancing.
///
/// # Errors
/// [`EigenError`] if the independent eigenvalue check fails to converge.
pub fn common_lyapunov_with(
    vertices: &[Mat<f64>],
    alpha: f64,
    hint: Option<&Mat<f64>>,
    solver: &SolverOptions,
) -> Result<LmiOutcome, EigenError> {
    solve_lmi(vertices, alpha, hint, false, solver)
}

/// [`common_lyapunov_with`] for steering a bisection: Clarabel is never called; the
/// barrier fast path's duality bound is accepted as "infeasible"
/// ([`SdpStatus::BarrierInfeasible`]) and its failure to decide as
/// [`LmiOutcome::SolverFailed`] ([`SdpStatus::BarrierUndecided`]); with
/// [`LmiBackend::ClarabelOnly`] Clarabel decides as in [`common_lyapunov_with`]. A certificate is verified exactly as in [`common_lyapunov`];
/// only a negative answer is less authoritative, which can make a searched bound
/// conservative but never certifies anything false.
///
/// # Errors
/// [`EigenError`] if the independent eigenvalue check fails to converge.
pub fn common_lyapunov_quick(
    vertices: &[Mat<f64>],
    alpha: f64,
    hint: Option<&Mat<f64>>,
    solver: &SolverOptions,
) -> Result<LmiOutcome, EigenError> {
    solve_lmi(vertices, alpha, hint, true, solver)
}

/// Maps a balanced-coordinate P̃ back, normalises it to `λ_min(P) = 1` and verifies it
/// on the original vertices.
fn verified(
    vertices: &[Mat<f64>],
    balancing: &Balancing,
    p_tilde: &Mat<f64>,
    status: SdpStatus,
) -> Result<LmiOutcome, EigenError> {
    let p = balancing.to_original(p_tilde);
    let (min_eig_p, _, _) = verify_certificate(&[], &p)?;
    let p = if min_eig_p > 0.0 && min_eig_p.is_finite() {
        p * (1.0 / min_eig_p)
    } else {
        p
    };
    let (min_eig_p, max_vertex_eig, decay_rate) = verify_certificate(vertices, &p)?;
    if min_eig_p > 0.0 && max_vertex_eig < 0.0 && decay_rate > 0.0 {
        Ok(LmiOutcome::Certified(LyapunovCertificate {
            p,
            min_eig_p,
            max_vertex_eig,
            decay_rate,
            solver_status: status,
        }))
    } else {
        Ok(LmiOutcome::CheckFailed {
            status,
            min_eig_p,
            max_vertex_eig,
        })
    }
}

fn solve_lmi(
    vertices: &[Mat<f64>],
    alpha: f64,
    hint: Option<&Mat<f64>>,
    quick: bool,
    solver: &SolverOptions,
) -> Result<LmiOutcome, EigenError> {
    let invalid = Ok(LmiOutcome::SolverFailed {
        status: SdpStatus::InvalidData,
    });
    // No vertices, vertices not square of one non-zero size, or non-finite data.
    let Some(first) = vertices.first() else {
        return invalid;
    };
    let k = first.nrows();
    if k == 0 || vertices.iter().any(|m| m.nrows() != k || m.ncols() != k) {
        return invalid;
    }
    if !alpha.is_finite() || vertices.iter().any(|m| !m.as_ref().is_all_finite()) {
        return invalid;
    }
    let trace = solver.trace.as_ref();
    let balancing = hint
        // (`from_reference` refuses a hint that is not square.)
        .filter(|h| h.nrows() == k)
        .and_then(Balancing::from_reference)
        .unwrap_or_else(|| Balancing::from_vertex_mean(vertices));
    let balanced: Vec<Mat<f64>> = vertices.iter().map(|m| balancing.to_balanced(m)).collect();
    if solver.lmi_backend == LmiBackend::BarrierThenClarabel {
        match super::barrier::solve(&balanced, alpha, trace) {
            BarrierOutcome::Feasible(p_tilde) => {
                let out = verified(vertices, &balancing, &p_tilde, SdpStatus::BarrierFeasible)?;
                if matches!(out, LmiOutcome::Certified(_)) {
                    return Ok(out);
                }
            }
            BarrierOutcome::Infeasible if quick => {
                return Ok(LmiOutcome::Infeasible {
                    status: SdpStatus::BarrierInfeasible,
                })
            }
            _ if quick => {
                return Ok(LmiOutcome::SolverFailed {
                    status: SdpStatus::BarrierUndecided,
                })
            }
            _ => {}
        }
    }
    let (status, x) = solve_sdp(&balanced, alpha, trace);
    match status {
        SdpStatus::Solved | SdpStatus::AlmostSolved => {
            verified(vertices, &balancing, &unpack(k, &x), status)
        }
        SdpStatus::PrimalInfeasible | SdpStatus::AlmostPrimalInfeasible => {
            Ok(LmiOutcome::Infeasible { status })
        }
        _ => Ok(LmiOutcome::SolverFailed { status }),
    }
}

/// Result of the decay-rate search.
#[derive(Debug, Clone, PartialEq)]
pub struct DecayRateSearch {
    /// The best independently verified certificate found (largest `α_P`), if any.
    pub best: Option<LyapunovCertificate>,
    /// Upper bound on any common-P rate: `−max_v max Re λ(M_v)`.
    pub upper_bound: f64,
    /// Number of SDPs solved.
    pub solves: usize,
    /// The outcome at the smallest α tried when nothing was certified.
    pub failure: Option<LmiOutcome>,
}

/// Maximises the certified decay rate α: first just below the vertex bound (often
/// attained within tolerance, one solve), otherwise by bisection on `[α_floor, bound]`.
///
/// `upper_bound` is `−max_v` (spectral abscissa of `M_v`) — no common P can prove a
/// faster rate than the slowest vertex. Bisection stops when the bracket is below
/// `relative_tolerance · upper_bound`. If even `α_floor` fails, `best` is `None` and
/// `failure` says why.
///
/// # Errors
/// [`EigenError`] if an eigenvalue computation fails.
pub fn max_decay_rate(
    vertices: &[Mat<f64>],
    alpha_floor: f64,
    relative_tolerance: f64,
    solver: &SolverOptions,
) -> Result<DecayRateSearch, EigenError> {
    let mut abscissa = f64::NEG_INFINITY;
    for m in vertices {
        abscissa = abscissa.max(coreg_design::linalg::spectral_abscissa(m.as_ref())?);
    }
    let upper_bound = -abscissa;
    let mut search = DecayRateSearch {
        best: None,
        upper_bound,
        solves: 0,
        failure: None,
    };
    if upper_bound <= alpha_floor {
        search.failure = Some(LmiOutcome::VertexBound { abscissa });
        return Ok(search);
    }
    // The vertex bound is often nearly attained: try just below it first.
    let near_bound = upper_bound * (1.0 - relative_tolerance);
    if near_bound > alpha_floor {
        search.solves += 1;
        if let LmiOutcome::Certified(c) = common_lyapunov_quick(vertices, near_bound, None, solver)?
        {
            search.best = Some(c);
            return Ok(search);
        }
    }
    search.solves += 1;
    match common_lyapunov_with(vertices, alpha_floor, None, solver)? {
        LmiOutcome::Certified(c) => search.best = Some(c),
        other => {
            search.failure = Some(other);
            return Ok(search);
        }
    }
    let mut lo = search
        .best
        .as_ref()
        .map_or(alpha_floor, |c| c.decay_rate.min(upper_bound));
    let mut hi = near_bound.max(lo);
    while hi - lo > relative_tolerance * upper_bound {
        let mid = 0.5 * (lo + hi);
        search.solves += 1;
        let hint = search.best.as_ref().map(|b| b.p.clone());
        match common_lyapunov_quick(vertices, mid, hint.as_ref(), solver)? {
            LmiOutcome::Certified(c) => {
                lo = c.decay_rate.max(mid).min(hi);
                if search
                    .best
                    .as_ref()
                    .is_none_or(|b| c.decay_rate > b.decay_rate)
                {
                    search.best = Some(c);
                }
            }
            _ => hi = mid,
        }
    }
    Ok(search)
}

#[cfg(test)]
pub(crate) mod tests;
