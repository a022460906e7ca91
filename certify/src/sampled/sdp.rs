//! The robust sampled-data LMI: posing it for Clarabel and verifying it in f64.
//!
//! See the parent module for the derivation. With `ν = col(X, X_k)` (2s),
//! `J1 = [I 0]`, `E = [I −I]`, `A_ν = [F + αI, θH]` (s × 2s) and
//!
//! ```text
//! Ω0 = He(J1ᵀ P A_ν) + He(N E) − Eᵀ Y E
//! L0 = [[Ω0 + h He(Eᵀ Y A_ν), √h A_νᵀ U], [√h U A_ν, −U]]   (τ = 0)
//! Lh = [[Ω0,                  √h N     ], [√h Nᵀ,    −U]]   (τ = h)
//! ```
//!
//! (the `√h` forms are congruent to the ones with `h` and `−hU`). Variables are P, U,
//! Y (s × s symmetric) and N (2s × s). Clarabel sees, in balanced coordinates
//! ([`Balancing`]: `X = T X̃`, under which every block transforms by congruence:
//! `P̃ = TᵀPT`, `Ũ = TᵀUT`, `Ỹ = TᵀYT`, `Ñ = diag(T, T)ᵀ N T`),
//!
//! ```text
//! min tr P̃   s.t.  P̃ ⪰ I,  Ỹ ⪰ εI,  −L_c(P̃, Ũ, Ỹ, Ñ) ⪰ ε I  (every cone c)
//! ```
//!
//! one cone per (vertex, θ ∈ {1, e^{αh}}, τ ∈ {0, h}); `U ≻ 0` follows from the `−U`
//! diagonal blocks. ε is the relative margin times `λ_min(TᵀT)` (the size of the
//! balanced continuous Lyapunov residual); Clarabel's interior-point answers sit close
//! to the boundary, so its margin is at least [`CLARABEL_MARGIN`] (absolute, in the
//! balanced coordinates where `P̃ ⪰ I`). Variables are packed as the upper triangles
//! of P̃, Ũ, Ỹ column by column, then Ñ column-major; every PSD cone uses Clarabel's
//! scaled upper-triangle vectorisation (off-diagonals × √2), as in [`super::super::lmi`].
//! Each LMI coefficient is a sum of `He(Lᵀ E_ab R)` for selector / data rows of L, R,
//! assembled as sparse outer products (no dense evaluation per variable).
//!
//! The independent check ([`verify_variables`]) rebuilds L0 and Lh from the mapped-back
//! variables in the original coordinates by plain matrix products (a different code
//! path from the Clarabel encoding) and takes faer's symmetric eigenvalues.

use crate::lmi::Balancing;
pub use crate::sdp::SdpStatus;
use coreg_design::linalg::EigenError;
use coreg_lapack::clarabel::algebra::CscMatrix;
use coreg_lapack::clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT,
};
use faer::{Mat, Side};

#[cfg(test)]
mod tests;

/// The decision variables of the sampled-data LMI, in original coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledVariables {
    /// P (s × s, ≻ 0): the quadratic part `XᵀPX`.
    pub p: Mat<f64>,
    /// U (s × s, ≻ 0): weight of `(h − τ)∫ẊᵀUẊ`.
    pub u: Mat<f64>,
    /// Y (s × s, ⪰ 0): weight of `(h − τ)(X − X_k)ᵀY(X − X_k)`.
    pub y: Mat<f64>,
    /// N (2s × s): the free-weighting matrix.
    pub n: Mat<f64>,
}

impl SampledVariables {
    /// Every variable times `c > 0` (the LMIs are homogeneous).
    pub fn scaled(&self, c: f64) -> Self {
        Self {
            p: &self.p * c,
            u: &self.u * c,
            y: &self.y * c,
            n: &self.n * c,
        }
    }

    /// The variables scaled to `λ_min(P) = 1` when P is positive definite (finite
    /// `λ_min(P) > 0`), else unchanged.
    ///
    /// # Errors
    /// [`EigenError`] if faer's symmetric eigensolver fails on P.
    pub fn normalised(&self) -> Result<Self, EigenError> {
        let mp = min_eig(&self.p)?;
        Ok(if mp > 0.0 && mp.is_finite() {
            self.scaled(1.0 / mp)
        } else {
            self.clone()
        })
    }
}

/// Margins of an independent check (original coordinates, `λ_min(P) = 1` normalised
/// when P ≻ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledMargins {
    /// `λ_min(P)`.
    pub min_eig_p: f64,
    /// `λ_min(U)`.
    pub min_eig_u: f64,
    /// `λ_min(Y)`.
    pub min_eig_y: f64,
    /// `max` over every cone of `λ_max(L_c)`; must be < 0.
    pub max_lmi_eig: f64,
    /// The rounding allowance `64 ε_mach · max_c ‖L_c‖_F` the margins must clear.
    pub rounding: f64,
}

impl SampledMargins {
    /// `P ≻ 0`, `U ≻ 0`, `Y ⪰ 0` and every cone negative definite, each beyond the
    /// rounding allowance.
    pub fn certifies(&self) -> bool {
        self.min_eig_p > self.rounding
            && self.min_eig_u > self.rounding
            && self.min_eig_y >= 0.0
            && self.max_lmi_eig < -self.rounding
            && self.max_lmi_eig.is_finite()
    }
}

/// The LMI data at one (vertex, θ): `A_ν = [F + αI, θH]`.
pub(super) fn a_nu(f: &Mat<f64>, h: &Mat<f64>, alpha: f64, theta: f64) -> Mat<f64> {
    let s = f.nrows();
    Mat::from_fn(s, 2 * s, |i, j| {
        if j < s {
            f[(i, j)] + if i == j { alpha } else { 0.0 }
        } else {
            theta * h[(i, j - s)]
        }
    })
}

/// The θ values whose LMIs are imposed.
pub(super) fn thetas(alpha: f64, h: f64) -> Vec<f64> {
    if alpha > 0.0 {
        vec![1.0, (alpha * h).exp()]
    } else {
        vec![1.0]
    }
}

fn sym(a: &Mat<f64>) -> Mat<f64> {
    coreg_design::linalg::symmetric_part(a.as_ref())
}

fn sym_eigs(a: &Mat<f64>) -> Result<Vec<f64>, EigenError> {
    sym(a)
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| EigenError { dim: a.nrows() })
}

fn min_eig(a: &Mat<f64>) -> Result<f64, EigenError> {
    Ok(sym_eigs(a)?.into_iter().fold(f64::INFINITY, f64::min))
}

/// L0 and Lh (both 3s × 3s) at one `A_ν`, built by matrix products.
pub(super) fn lmi_pair(an: &Mat<f64>, v: &SampledVariables, h: f64) -> (Mat<f64>, Mat<f64>) {
    let s = v.p.nrows();
    let j1 = Mat::from_fn(s, 2 * s, |i, j| if i == j { 1.0 } else { 0.0 });
    let e = Mat::from_fn(s, 2 * s, |i, j| {
        if i == j {
            1.0
        } else if j == i + s {
            -1.0
        } else {
            0.0
        }
    });
    let pa = j1.transpose() * &v.p * an;
    let ne = &v.n * &e;
    let eye = e.transpose() * &v.y * &e;
    let omega0 = Mat::from_fn(2 * s, 2 * s, |i, j| {
        pa[(i, j)] + pa[(j, i)] + ne[(i, j)] + ne[(j, i)] - eye[(i, j)]
    });
    let eya = e.transpose() * &v.y * an;
    let ua = &v.u * an; // s × 2s
    let rh = h.sqrt();
    let l0 = Mat::from_fn(3 * s, 3 * s, |i, j| match (i < 2 * s, j < 2 * s) {
        (true, true) => omega0[(i, j)] + h * (eya[(i, j)] + eya[(j, i)]),
        (true, false) => rh * ua[(j - 2 * s, i)],
        (false, true) => rh * ua[(i - 2 * s, j)],
        (false, false) => -v.u[(i - 2 * s, j - 2 * s)],
    });
    let lh = Mat::from_fn(3 * s, 3 * s, |i, j| match (i < 2 * s, j < 2 * s) {
        (true, true) => omega0[(i, j)],
        (true, false) => rh * v.n[(i, j - 2 * s)],
        (false, true) => rh * v.n[(j, i - 2 * s)],
        (false, false) => -v.u[(i - 2 * s, j - 2 * s)],
    });
    (l0, lh)
}

/// Independent f64 check of variables for the loops `(F_v, H_v)` at sample time h and
/// rate α: every cone (vertex × θ × τ) rebuilt by matrix products in the given
/// coordinates. The variables are first normalised to `λ_min(P) = 1` when `P ≻ 0`.
///
/// # Errors
/// [`EigenError`] if faer's symmetric eigensolver fails.
pub fn verify_variables(
    loops: &[(Mat<f64>, Mat<f64>)],
    h: f64,
    alpha: f64,
    vars: &SampledVariables,
) -> Result<SampledMargins, EigenError> {
    let v = vars.normalised()?;
    let mut m = SampledMargins {
        min_eig_p: min_eig(&v.p)?,
        min_eig_u: min_eig(&v.u)?,
        min_eig_y: min_eig(&v.y)?,
        max_lmi_eig: f64::NEG_INFINITY,
        rounding: 0.0,
    };
    let mut norm = v.p.norm_l2().max(v.u.norm_l2());
    for (f, hm) in loops {
        for theta in thetas(alpha, h) {
            let an = a_nu(f, hm, alpha, theta);
            let (l0, lh) = lmi_pair(&an, &v, h);
            for l in [l0, lh] {
                norm = norm.max(l.norm_l2());
                let top = sym_eigs(&l)?.into_iter().fold(f64::NEG_INFINITY, f64::max);
                m.max_lmi_eig = m
                    .max_lmi_eig
                    .max(if top.is_nan() { f64::INFINITY } else { top });
            }
        }
    }
    m.rounding = 64.0 * f64::EPSILON * norm;
    Ok(m)
}

/// Column-major upper-triangle index of (i, j), i ≤ j.
pub(super) fn tri(i: usize, j: usize) -> usize {
    j * (j + 1) / 2 + i
}

/// A sparse row vector of length q.
type Row = Vec<(usize, f64)>;

/// One term `coef · He(Lᵀ Z R)` of a cone, Z one of the variable blocks.
struct Term<'a> {
    var: Var,
    coef: f64,
    /// Rows of L (indexed by Z's row).
    l: &'a [Row],
    /// Rows of R (indexed by Z's column).
    r: &'a [Row],
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Var {
    P,
    U,
    Y,
    N,
}

/// The smallest margin ε used with Clarabel, absolute in balanced coordinates (a
/// relative 1e-6 left its answers violating the LMI by ≈ 3e-6 in the f64 check, a
/// relative 1e-3 within rounding of the boundary).
pub const CLARABEL_MARGIN: f64 = 1e-3;

/// The balanced SDP of one block in Clarabel's form `min cᵀx s.t. b − Ax ∈ K`
/// (no quadratic term): the variables packed as in the module docs, the rows of
/// `P̃ − I`, then `Ỹ − εI`, then `−L_c − εI` for every cone c in the order (loop,
/// θ ∈ [`thetas`], τ ∈ {0, h}), each PSD cone in the scaled upper-triangle vectorisation.
struct SampledProblem {
    /// States s of the block.
    states: usize,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cost: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

/// The balanced SDP for one block of loops (already balanced); `None` without loops.
fn sampled_problem(
    loops: &[(Mat<f64>, Mat<f64>)],
    h: f64,
    alpha: f64,
    margin: f64,
) -> Option<SampledProblem> {
    let (f0, _) = loops.first()?;
    let s = f0.nrows();
    let q = 3 * s;
    let ds = s * (s + 1) / 2;
    let dq = q * (q + 1) / 2;
    let nvars = 3 * ds + 2 * s * s;
    let unit = |i: usize| -> Row { vec![(i, 1.0)] };
    // Selector rows (shared by every cone).
    let x_rows: Vec<Row> = (0..s).map(unit).collect(); // [J1, 0]
    let nu_rows: Vec<Row> = (0..2 * s).map(unit).collect(); // [I_2s, 0]
    let e_rows: Vec<Row> = (0..s).map(|i| vec![(i, 1.0), (s + i, -1.0)]).collect(); // [E, 0]
    let w_rows: Vec<Row> = (0..s).map(|i| unit(2 * s + i)).collect(); // [0, 0, I]
    let rh = h.sqrt();
    // Cones: (A_ν rows, τ = 0?).
    let mut cones: Vec<(Vec<Row>, bool)> = Vec::new();
    for (f, hm) in loops {
        for theta in thetas(alpha, h) {
            let an = a_nu(f, hm, alpha, theta);
            let rows: Vec<Row> = (0..s)
                .map(|i| {
                    (0..2 * s)
                        .filter(|&j| an[(i, j)] != 0.0)
                        .map(|j| (j, an[(i, j)]))
                        .collect()
                })
                .collect();
            cones.push((rows.clone(), true));
            cones.push((rows, false));
        }
    }
    let nc = cones.len();
    let nrows = 2 * ds + nc * dq;
    let var_offset = |v: Var| match v {
        Var::P => 0,
        Var::U => ds,
        Var::Y => 2 * ds,
        Var::N => 3 * ds,
    };
    // Per-variable columns: (row, value) lists.
    let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nvars];
    let sqrt2 = std::f64::consts::SQRT_2;
    // P − I ⪰ 0 and Y ⪰ 0: A = −svec(basis).
    for j in 0..s {
        for i in 0..=j {
            let val = if i == j { -1.0 } else { -sqrt2 };
            columns[var_offset(Var::P) + tri(i, j)].push((tri(i, j), val));
            columns[var_offset(Var::Y) + tri(i, j)].push((ds + tri(i, j), val));
        }
    }
    let mut scratch = vec![0.0; q * q];
    let mut touched: Vec<(usize, usize)> = Vec::new();
    for (c, (an_rows, tau0)) in cones.iter().enumerate() {
        let base = 2 * ds + c * dq;
        let mut terms = vec![
            Term {
                var: Var::P,
                coef: 1.0,
                l: &x_rows,
                r: an_rows,
            },
            Term {
                var: Var::N,
                coef: 1.0,
                l: &nu_rows,
                r: &e_rows,
            },
            Term {
                var: Var::Y,
                coef: -0.5,
                l: &e_rows,
                r: &e_rows,
            },
            Term {
                var: Var::U,
                coef: -0.5,
                l: &w_rows,
                r: &w_rows,
            },
        ];
        if *tau0 {
            terms.push(Term {
                var: Var::Y,
                coef: h,
                l: &e_rows,
                r: an_rows,
            });
            terms.push(Term {
                var: Var::U,
                coef: rh,
                l: &w_rows,
                r: an_rows,
            });
        } else {
            terms.push(Term {
                var: Var::N,
                coef: rh,
                l: &nu_rows,
                r: &w_rows,
            });
        }
        for var in [Var::P, Var::U, Var::Y, Var::N] {
            let (nr, nc_) = if var == Var::N { (2 * s, s) } else { (s, s) };
            for b in 0..nc_ {
                let a_range = if var == Var::N { 0..nr } else { 0..b + 1 };
                for a in a_range {
                    let col = var_offset(var)
                        + if var == Var::N {
                            a + 2 * s * b
                        } else {
                            tri(a, b)
                        };
                    // Basis: E_ab (+ E_ba for symmetric off-diagonal).
                    let mut pairs = vec![(a, b)];
                    if var != Var::N && a != b {
                        pairs.push((b, a));
                    }
                    for t in terms.iter().filter(|t| t.var == var) {
                        for &(ra, cb) in &pairs {
                            for &(i, li) in &t.l[ra] {
                                for &(j, rj) in &t.r[cb] {
                                    let v = t.coef * li * rj;
                                    // He: (i, j) and (j, i).
                                    scratch[i * q + j] += v;
                                    scratch[j * q + i] += v;
                                    touched.push((i.min(j), i.max(j)));
                                }
                            }
                        }
                    }
                    touched.sort_unstable();
                    touched.dedup();
                    for &(i, j) in &touched {
                        let v = scratch[i * q + j];
                        scratch[i * q + j] = 0.0;
                        scratch[j * q + i] = 0.0;
                        if v != 0.0 {
                            let scale = if i == j { 1.0 } else { sqrt2 };
                            columns[col].push((base + tri(i, j), v * scale));
                        }
                    }
                    touched.clear();
                }
            }
        }
    }
    let mut colptr = Vec::with_capacity(nvars + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for col in &mut columns {
        col.sort_by_key(|&(r, _)| r);
        for &(r, v) in col.iter() {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(nrows, nvars, colptr, rowval, nzval);
    let mut b = vec![0.0; nrows];
    for i in 0..s {
        b[tri(i, i)] = -1.0;
    }
    for i in 0..s {
        // Y ⪰ εI (Y ⪰ 0 strictly, so rounding cannot push it out of the cone).
        b[ds + tri(i, i)] = -margin;
    }
    for c in 0..nc {
        for i in 0..q {
            b[2 * ds + c * dq + tri(i, i)] = -margin;
        }
    }
    let mut cost = vec![0.0; nvars];
    for i in 0..s {
        cost[var_offset(Var::P) + tri(i, i)] = 1.0;
    }
    let mut cones: Vec<SupportedConeT<f64>> = vec![
        SupportedConeT::PSDTriangleConeT(s),
        SupportedConeT::PSDTriangleConeT(s),
    ];
    cones.extend((0..nc).map(|_| SupportedConeT::PSDTriangleConeT(q)));
    Some(SampledProblem {
        states: s,
        a,
        b,
        cost,
        cones,
    })
}

/// The variables of a packed point x of [`sampled_problem`] (`None` unless x has the
/// problem's length): upper triangles of P, U, Y column by column, then N column-major.
pub(super) fn unpack(s: usize, x: &[f64]) -> Option<SampledVariables> {
    let ds = s * (s + 1) / 2;
    if x.len() != 3 * ds + 2 * s * s {
        return None;
    }
    let symm = |off: usize| {
        Mat::from_fn(s, s, |r, c| {
            let (i, j) = if r <= c { (r, c) } else { (c, r) };
            x[off + tri(i, j)]
        })
    };
    Some(SampledVariables {
        p: symm(0),
        u: symm(ds),
        y: symm(2 * ds),
        n: Mat::from_fn(2 * s, s, |a, b| x[3 * ds + a + 2 * s * b]),
    })
}

/// Builds and solves the balanced SDP for one block of loops (already balanced).
/// Returns the status and, when Clarabel returned a finite point, the balanced
/// variables; `InvalidData` without loops, `SetupFailed` when Clarabel refuses the data.
pub(super) fn solve_balanced(
    loops: &[(Mat<f64>, Mat<f64>)],
    h: f64,
    alpha: f64,
    margin: f64,
    max_iter: u32,
) -> (SdpStatus, Option<SampledVariables>) {
    let Some(problem) = sampled_problem(loops, h, alpha, margin) else {
        return (SdpStatus::InvalidData, None);
    };
    let nvars = problem.cost.len();
    let quad = CscMatrix::<f64>::zeros((nvars, nvars));
    let Ok(settings) = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(max_iter)
        .build()
    else {
        return (SdpStatus::SetupFailed, None);
    };
    let Ok(mut solver) = DefaultSolver::new(
        &quad,
        &problem.cost,
        &problem.a,
        &problem.b,
        &problem.cones,
        settings,
    ) else {
        return (SdpStatus::SetupFailed, None);
    };
    solver.solve();
    let status = SdpStatus::from_clarabel(solver.solution.status);
    let x = &solver.solution.x;
    if x.iter().any(|v| !v.is_finite()) {
        return (status, None);
    }
    (status, unpack(problem.states, x))
}

/// Maps balanced variables back: `P = T^{-T} P̃ T⁻¹` (same for U, Y) and
/// `N = diag(T, T)^{-T} Ñ T⁻¹`.
pub(super) fn to_original(bal: &Balancing, v: &SampledVariables) -> SampledVariables {
    let s = v.p.nrows();
    let ti = &bal.t_inv;
    let top = ti.transpose() * v.n.as_ref().subrows(0, s) * ti;
    let bot = ti.transpose() * v.n.as_ref().subrows(s, s) * ti;
    SampledVariables {
        p: bal.to_original(&v.p),
        u: bal.to_original(&v.u),
        y: bal.to_original(&v.y),
        n: Mat::from_fn(
            2 * s,
            s,
            |i, j| if i < s { top[(i, j)] } else { bot[(i - s, j)] },
        ),
    }
}

/// `λ_min(TᵀT)`, the scale of the balanced problem's margins.
pub(super) fn margin_scale(bal: &Balancing) -> Result<f64, EigenError> {
    min_eig(&(bal.t.transpose() * &bal.t))
}
