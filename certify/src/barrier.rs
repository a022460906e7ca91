//! Fast path for the common-Lyapunov LMI: a dense primal barrier method on the
//! maximum-margin problem.
//!
//! For vertices `M_v` (size k) and a rate α, with `N_v = M_v + αI`,
//!
//! ```text
//! maximise t  over P = Pᵀ, t
//! subject to  G_v(P, t) = −(N_vᵀP + P N_v) − tI ⪰ 0   (v = 1..V)
//!             G_0(P) = P − I ⪰ 0,   G_u(P) = c·I − P ⪰ 0.
//! ```
//!
//! The vertex LMIs are homogeneous in P, so t* > 0 iff a P with `P ≻ 0, N_vᵀP + P N_v ≺ 0`
//! and condition number below c exists (scale it into `I ⪯ P ⪯ cI`); `P ⪰ I` excludes
//! the trivial P = 0 (t* < 0 then proves infeasibility within the bound c). A strictly
//! feasible start always exists: P = 2I (twice the balancing reference, see
//! [`super::lmi::Balancing`]) and t below every `λ_min`. The method follows the
//! central path of `F_τ = −τ t − Σ_c log det G_c` by damped Newton steps (τ ×8 after
//! each centring) and stops
//! - with P as soon as an iterate has t > 0 (P strictly feasible);
//! - with "infeasible" when the duality bound `t* ≤ t + 2m/τ` (m = Σ cone sizes; the
//!   factor 2 covers the inexact centring) is negative — used only to steer bisections;
//!   a claim that no certificate exists is always confirmed by Clarabel;
//! - undecided after an iteration cap.
//!
//! Newton system: in the basis `E_ii`, `E_ij = e_ieⱼᵀ + eⱼeᵢᵀ` (coordinates `P_ij`,
//! i ≤ j) and t, the Hessian of `−log det G` is `tr(W D_aG W D_bG)` with `W = G⁻¹`. For a
//! vertex cone `D_X G = −(NᵀX + XN)`, and with `A = WNᵀ`, `B = NWNᵀ`
//! `tr(W(NᵀX+XN)W(NᵀY+YN)) = Σ X_bc Y_da (A_ab A_cd + B_ab W_cd + W_ab B_cd + A_ba A_dc)`
//! (from `tr(C X D Y) = Σ C_ab X_bc D_cd Y_da`). The sums over cones of these products
//! are two k²×k² tables, each one matrix product (k² × 3V × k²); a Hessian entry is then
//! a few table lookups, so the Hessian costs O(V k⁴) in matrix-product form instead of
//! the O(k⁶) of a generic SDP Schur complement. The dense (d+1)-system (d = k(k+1)/2) is
//! solved by Cholesky.

use crate::sdp::SolverTrace;
use coreg_design::linalg::symmetric_part;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::DenseSolveCore;
use faer::{Accum, Mat, Par, Side};

/// How a barrier solve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum BarrierOutcome {
    /// A strictly feasible P (margin t > 0, in the coordinates of the input).
    Feasible(Mat<f64>),
    /// The duality bound proves a negative maximal margin.
    Infeasible,
    /// Neither within the iteration cap (or the Newton system broke down).
    Undecided,
}

/// The normalising bound c of `P ⪯ cI`.
const UPPER: f64 = 1e4;
/// Newton steps over all centrings.
const MAX_NEWTON: usize = 400;

struct Cone {
    /// `G⁻¹`.
    w: Mat<f64>,
    /// `log det G`.
    logdet: f64,
}

fn cone(g: &Mat<f64>) -> Option<Cone> {
    let llt = g.llt(Side::Lower).ok()?;
    let l = llt.L();
    let k = g.nrows();
    let mut logdet = 0.0;
    for i in 0..k {
        let d = l[(i, i)];
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        logdet += 2.0 * d.ln();
    }
    let w = llt.inverse();
    Some(Cone { w, logdet })
}

fn sym(a: &Mat<f64>) -> Mat<f64> {
    symmetric_part(a.as_ref())
}

/// The cone matrices at (P, t): vertex cones first, then `P − I`, then `cI − P`.
fn cone_matrices(ns: &[Mat<f64>], p: &Mat<f64>, t: f64) -> Vec<Mat<f64>> {
    let k = p.nrows();
    let mut out = Vec::with_capacity(ns.len() + 2);
    for n in ns {
        let x = n.transpose() * p;
        out.push(Mat::from_fn(k, k, |i, j| {
            -(x[(i, j)] + x[(j, i)]) - if i == j { t } else { 0.0 }
        }));
    }
    out.push(Mat::from_fn(k, k, |i, j| {
        p[(i, j)] - if i == j { 1.0 } else { 0.0 }
    }));
    out.push(Mat::from_fn(k, k, |i, j| {
        if i == j {
            UPPER - p[(i, j)]
        } else {
            -p[(i, j)]
        }
    }));
    out
}

/// Barrier value (−Σ log det), `None` outside the domain.
fn barrier(ns: &[Mat<f64>], p: &Mat<f64>, t: f64) -> Option<(f64, Vec<Cone>)> {
    let mut total = 0.0;
    let mut cones = Vec::with_capacity(ns.len() + 2);
    for g in cone_matrices(ns, p, t) {
        let c = cone(&g)?;
        total -= c.logdet;
        cones.push(c);
    }
    Some((total, cones))
}

/// Solves the maximum-margin problem for `vertices` and rate `alpha` (see the module
/// docs). Vertices must be square of one size (checked by the caller).
pub fn solve(vertices: &[Mat<f64>], alpha: f64, trace: Option<&SolverTrace>) -> BarrierOutcome {
    let Some(first) = vertices.first() else {
        return BarrierOutcome::Undecided;
    };
    let k = first.nrows();
    let ns: Vec<Mat<f64>> = vertices
        .iter()
        .map(|m| m + Mat::<f64>::identity(k, k) * alpha)
        .collect();
    // Basis index → (i, j), i ≤ j.
    let pairs: Vec<(usize, usize)> = (0..k).flat_map(|j| (0..=j).map(move |i| (i, j))).collect();
    let d = pairs.len();
    let nvar = d + 1;
    let m_total = (k * (ns.len() + 2)) as f64;
    let mut p = Mat::<f64>::identity(k, k) * 2.0;
    // Start t one below the smallest eigenvalue of every t-free cone matrix.
    let mut t = {
        let mut lo = f64::INFINITY;
        for (c, g) in cone_matrices(&ns, &p, 0.0).iter().enumerate() {
            if c >= ns.len() {
                continue;
            }
            match sym(g).self_adjoint_eigenvalues(Side::Lower) {
                Ok(ev) => lo = ev.into_iter().fold(lo, f64::min),
                Err(_) => return BarrierOutcome::Undecided,
            }
        }
        lo - 1.0_f64.max(lo.abs())
    };
    let mut tau = 1.0 / t.abs().max(1e-3);
    let Some((mut phi, mut cones)) = barrier(&ns, &p, t) else {
        return BarrierOutcome::Undecided;
    };
    let mut newton = 0;
    let mut work = HessianWork::new();
    loop {
        // Centre for this τ.
        loop {
            if newton == MAX_NEWTON {
                SolverTrace::emit(trace, || {
                    format!("barrier: undecided after {newton} Newton steps (the cap)")
                });
                return BarrierOutcome::Undecided;
            }
            newton += 1;
            let (g, h) = gradient_hessian(&ns, &cones, &pairs, tau, &mut work);
            let Ok(llt) = h.llt(Side::Lower) else {
                return BarrierOutcome::Undecided;
            };
            let rhs = Mat::from_fn(nvar, 1, |i, _| -g[i]);
            let mut step = rhs.clone();
            faer::linalg::solvers::Solve::solve_in_place(&llt, step.as_mut());
            let decrement: f64 = (0..nvar).map(|i| -g[i] * step[(i, 0)]).sum();
            if !decrement.is_finite() {
                return BarrierOutcome::Undecided;
            }
            if decrement < 1e-2 {
                break;
            }
            let f0 = -tau * t + phi;
            let mut s = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                let mut p_new = p.clone();
                for (a, &(i, j)) in pairs.iter().enumerate() {
                    p_new[(i, j)] += s * step[(a, 0)];
                    if i != j {
                        p_new[(j, i)] += s * step[(a, 0)];
                    }
                }
                let t_new = t + s * step[(d, 0)];
                if let Some((phi_new, cones_new)) = barrier(&ns, &p_new, t_new) {
                    if -tau * t_new + phi_new <= f0 - 0.25 * s * decrement {
                        p = p_new;
                        t = t_new;
                        phi = phi_new;
                        cones = cones_new;
                        accepted = true;
                        break;
                    }
                }
                s *= 0.5;
            }
            if !accepted {
                break;
            }
            if t > 0.0 {
                SolverTrace::emit(trace, || {
                    format!("barrier: feasible after {newton} Newton steps, τ {tau:.3e}, t {t:.3e}")
                });
                return BarrierOutcome::Feasible(p);
            }
        }
        SolverTrace::emit(trace, || {
            format!("barrier: newton {newton}, τ {tau:.3e}, t {t:.6e}")
        });
        // A centring ends before a step (small decrement) or with none accepted, so t is
        // the last accepted step's, already found ≤ 0 above (or the start's, ≤ 0).
        if t + 2.0 * m_total / tau < 0.0 {
            SolverTrace::emit(trace, || {
                format!(
                    "barrier: infeasible after {newton} Newton steps, t ≤ {:.3e}",
                    t + 2.0 * m_total / tau
                )
            });
            return BarrierOutcome::Infeasible;
        }
        tau *= 8.0;
        if !tau.is_finite() {
            return BarrierOutcome::Undecided;
        }
    }
}

/// The sizes of the solver's largest buffers for a k×k LMI: the kernel tables are
/// `entries × entries` with `entries = k²`, the Hessian `nvar × nvar` with
/// `nvar = k(k+1)/2 + 1` (the resource budget, `super::budget`, estimates from these).
pub(crate) fn work_sizes(k: usize) -> (usize, usize) {
    (k * k, k * (k + 1) / 2 + 1)
}

/// Buffers of the Hessian kernel tables, reused across Newton steps.
struct HessianWork {
    left: Mat<f64>,
    right: Mat<f64>,
    a_only: Mat<f64>,
    s_table: Mat<f64>,
    t_table: Mat<f64>,
}

impl HessianWork {
    fn new() -> Self {
        let empty = || Mat::<f64>::zeros(0, 0);
        Self {
            left: empty(),
            right: empty(),
            a_only: empty(),
            s_table: empty(),
            t_table: empty(),
        }
    }

    fn resize(&mut self, entries: usize, width: usize, vertices: usize) {
        self.left.resize_with(entries, width, |_, _| 0.0);
        self.right.resize_with(entries, width, |_, _| 0.0);
        self.a_only.resize_with(entries, vertices, |_, _| 0.0);
        self.s_table.resize_with(entries, entries, |_, _| 0.0);
        self.t_table.resize_with(entries, entries, |_, _| 0.0);
    }
}

/// Gradient and Hessian of `F_τ = −τ t − Σ log det G_c` in the coordinates (P_ij, t).
fn gradient_hessian(
    ns: &[Mat<f64>],
    cones: &[Cone],
    pairs: &[(usize, usize)],
    tau: f64,
    work: &mut HessianWork,
) -> (Vec<f64>, Mat<f64>) {
    let d = pairs.len();
    let nvar = d + 1;
    let k = ns.first().map_or(0, Mat::nrows);
    let mut g = vec![0.0; nvar];
    let mut h = Mat::<f64>::zeros(nvar, nvar);
    g[d] = -tau;
    let inner = |s: &Mat<f64>, (i, j): (usize, usize)| -> f64 {
        if i == j {
            s[(i, i)]
        } else {
            s[(i, j)] + s[(j, i)]
        }
    };
    let trace = |s: &Mat<f64>| -> f64 { (0..s.nrows()).map(|i| s[(i, i)]).sum() };
    let nv = ns.len();
    let kk = k * k;
    // Columns of the kernel tables below (entry index e = row + k·col): per vertex cone
    // A = WNᵀ, B = NWNᵀ and W, per box cone W; see the kernel comment.
    work.resize(kk, 3 * nv + (cones.len() - nv), nv);
    let HessianWork {
        left,
        right,
        a_only,
        s_table,
        t_table,
    } = work;
    let store = |dst: &mut Mat<f64>, column: usize, m: &Mat<f64>| {
        for j in 0..k {
            for i in 0..k {
                dst[(i + k * j, column)] = m[(i, j)];
            }
        }
    };
    for (c, cone) in cones.iter().enumerate() {
        let w = &cone.w;
        if c < nv {
            let n = &ns[c];
            // ∂(−log det G)/∂X = <N W + W Nᵀ, X>; ∂/∂t = tr W.
            let grad = n * w + w * n.transpose();
            for (a, &ij) in pairs.iter().enumerate() {
                g[a] += inner(&grad, ij);
            }
            g[d] += trace(w);
            // H[X, t] = <N W² + W² Nᵀ, X>; H[t, t] = tr W².
            let w2 = w * w;
            let cross = n * &w2 + &w2 * n.transpose();
            for (x, &ij) in pairs.iter().enumerate() {
                h[(x, d)] += inner(&cross, ij);
            }
            h[(d, d)] += trace(&w2);
            let a = w * n.transpose();
            let b = n * &a;
            store(left, c, &a);
            store(left, nv + c, &b);
            store(left, 2 * nv + c, w);
            store(right, c, &a);
            store(right, nv + c, w);
            store(right, 2 * nv + c, &b);
            store(a_only, c, &a);
        } else {
            // G = P − I or G = cI − P (no t); Hessian kernel W_ab W_cd.
            let sign = if c == nv { -1.0 } else { 1.0 };
            for (a, &ij) in pairs.iter().enumerate() {
                g[a] += sign * inner(w, ij);
            }
            store(left, 2 * nv + c, w);
            store(right, 2 * nv + c, w);
        }
    }
    // Two k²×k² kernel tables, each one matrix product over the cones:
    //   S[(a,b),(c,d)] = Σ_v (A_ab A_cd + B_ab W_cd + W_ab B_cd) + Σ_box W_ab W_cd,
    //   T[(a,b),(c,d)] = Σ_v A_ab A_cd,
    // so the Hessian entry of basis pair (X, Y) is Σ over their supports of
    // S[(a,b),(c,d)] + T[(b,a),(d,c)] (table lookups).
    // Every entry of left, right and a_only was written above.
    matmul(
        s_table.as_mut(),
        Accum::Replace,
        left.as_ref(),
        right.transpose(),
        1.0,
        Par::Seq,
    );
    matmul(
        t_table.as_mut(),
        Accum::Replace,
        a_only.as_ref(),
        a_only.transpose(),
        1.0,
        Par::Seq,
    );
    // Coordinates (b, c) of the basis matrix E_ij: both orders off the diagonal.
    let support = |(i, j): (usize, usize)| -> ([(usize, usize); 2], usize) {
        if i == j {
            ([(i, i), (i, i)], 1)
        } else {
            ([(i, j), (j, i)], 2)
        }
    };
    for (x, &ij) in pairs.iter().enumerate() {
        let (sx, lx) = support(ij);
        for (y, &pq) in pairs.iter().enumerate().skip(x) {
            let (sy, ly) = support(pq);
            let mut v = 0.0;
            for &(b, cc) in &sx[..lx] {
                for &(dd, a) in &sy[..ly] {
                    // Σ X_bc Y_da (…): entries (a, b) and (c, d) of the cone matrices.
                    v += s_table[(a + k * b, cc + k * dd)] + t_table[(b + k * a, dd + k * cc)];
                }
            }
            h[(x, y)] += v;
        }
    }
    for x in 0..nvar {
        for y in 0..x {
            h[(x, y)] = h[(y, x)];
        }
    }
    (g, h)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The value of `F_τ` at (P, t) given as a coordinate vector (P_ij for i ≤ j, then t).
    fn objective(ns: &[Mat<f64>], pairs: &[(usize, usize)], x: &[f64], tau: f64) -> f64 {
        let k = ns[0].nrows();
        let mut p = Mat::<f64>::zeros(k, k);
        for (a, &(i, j)) in pairs.iter().enumerate() {
            p[(i, j)] = x[a];
            p[(j, i)] = x[a];
        }
        let t = x[pairs.len()];
        let (phi, _) = barrier(ns, &p, t).expect("inside the domain");
        -tau * t + phi
    }

    /// The closed-form gradient and Hessian agree with central differences of `F_τ` on
    /// a seeded random instance (a strictly feasible point of three 4×4 vertex cones).
    #[test]
    fn gradient_and_hessian_match_finite_differences() {
        let k = 4;
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let ns: Vec<Mat<f64>> = (0..3)
            .map(|_| Mat::from_fn(k, k, |i, j| if i == j { -3.0 } else { 0.0 } + 0.5 * next()))
            .collect();
        let pairs: Vec<(usize, usize)> =
            (0..k).flat_map(|j| (0..=j).map(move |i| (i, j))).collect();
        let d = pairs.len();
        // P = 2I + small symmetric perturbation, t well inside.
        let mut x: Vec<f64> = pairs
            .iter()
            .map(|&(i, j)| if i == j { 2.0 } else { 0.0 } + 0.05 * next())
            .collect();
        x.push(0.5);
        let tau = 0.7;
        let mut p = Mat::<f64>::zeros(k, k);
        for (a, &(i, j)) in pairs.iter().enumerate() {
            p[(i, j)] = x[a];
            p[(j, i)] = x[a];
        }
        let (_, cones) = barrier(&ns, &p, x[d]).expect("strictly feasible start");
        let (g, h) = gradient_hessian(&ns, &cones, &pairs, tau, &mut HessianWork::new());
        let step = 1e-5;
        let grad_at = |x: &[f64]| -> Vec<f64> {
            (0..=d)
                .map(|a| {
                    let (mut up, mut down) = (x.to_vec(), x.to_vec());
                    up[a] += step;
                    down[a] -= step;
                    (objective(&ns, &pairs, &up, tau) - objective(&ns, &pairs, &down, tau))
                        / (2.0 * step)
                })
                .collect()
        };
        let g_fd = grad_at(&x);
        let scale = g.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for a in 0..=d {
            assert!(
                (g[a] - g_fd[a]).abs() <= 1e-6 * scale,
                "gradient {a}: {} vs {}",
                g[a],
                g_fd[a]
            );
        }
        let hscale = (0..=d).fold(1.0_f64, |m, a| m.max(h[(a, a)].abs()));
        for b in 0..=d {
            let (mut up, mut down) = (x.clone(), x.clone());
            up[b] += 1e-4;
            down[b] -= 1e-4;
            let (gu, gd) = (grad_at(&up), grad_at(&down));
            for a in 0..=d {
                let fd = (gu[a] - gd[a]) / 2e-4;
                assert!(
                    (h[(a, b)] - fd).abs() <= 1e-4 * hscale,
                    "Hessian ({a}, {b}): {} vs {fd}",
                    h[(a, b)]
                );
            }
        }
    }

    /// The eigenvalues of a symmetric faer matrix, computed by nalgebra (independent
    /// of the faer Cholesky the solver uses), ascending.
    fn symmetric_eigenvalues(m: &Mat<f64>) -> Vec<f64> {
        let k = m.nrows();
        let a = nalgebra::DMatrix::from_fn(k, k, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
        let mut ev: Vec<f64> = a.symmetric_eigenvalues().iter().copied().collect();
        ev.sort_by(f64::total_cmp);
        ev
    }

    /// Asserts that `p` is what `Feasible` promises: `I ≺ P ≺ cI` and
    /// `(M_v + αI)ᵀP + P(M_v + αI) ≺ 0` for every vertex, each checked by its
    /// eigenvalues.
    fn assert_strictly_feasible(vertices: &[Mat<f64>], alpha: f64, p: &Mat<f64>) {
        let k = p.nrows();
        let ev = symmetric_eigenvalues(p);
        assert!(ev[0] > 1.0, "λ_min(P) = {} must exceed 1", ev[0]);
        assert!(
            ev[k - 1] < UPPER,
            "λ_max(P) = {} must be below c",
            ev[k - 1]
        );
        for (v, m) in vertices.iter().enumerate() {
            let n = m + Mat::<f64>::identity(k, k) * alpha;
            let lyap = n.transpose() * p + p * &n;
            let top = symmetric_eigenvalues(&lyap)[k - 1];
            assert!(
                top < 0.0,
                "vertex {v}: λ_max(NᵀP + PN) = {top} must be negative"
            );
        }
    }

    /// Solves with a trace and returns the outcome with the trace's lines.
    fn solve_traced(vertices: &[Mat<f64>], alpha: f64) -> (BarrierOutcome, Vec<String>) {
        let (trace, lines) = crate::sdp::tests::collecting_trace();
        let outcome = solve(vertices, alpha, Some(&trace));
        let lines = lines.lock().expect("trace lock").clone();
        (outcome, lines)
    }

    /// How a traced solve ended and after how many Newton steps, from its last trace
    /// line ("feasible after N", "infeasible after N", "undecided after N").
    fn traced_end(lines: &[String]) -> (&'static str, usize) {
        let last = lines.last().map_or("", String::as_str);
        for end in ["feasible", "infeasible", "undecided"] {
            let prefix = format!("barrier: {end} after ");
            if let Some(n) = last.strip_prefix(prefix.as_str()) {
                let steps = n.split(' ').next().and_then(|n| n.parse().ok());
                return (end, steps.unwrap_or_else(|| panic!("no count: {last}")));
            }
        }
        panic!("no end traced: {lines:?}")
    }

    /// The Newton steps of each solve, as the trace reports them, measured when this
    /// test was written and pinned: the start, the centring stop, the line search, τ's
    /// growth and the duality bound's cone count decide how many steps a solve takes but
    /// not its answer (a feasible P is verified by the caller; the others are refusals),
    /// so only its cost shows a change to them. A deliberate change to the path-following
    /// changes these figures: re-measure them and say why in the commit. At α = 1 the
    /// single vertex −I₃ has t* = 0 and the solve ends at the cap after exactly
    /// [`MAX_NEWTON`] steps.
    #[test]
    fn the_newton_steps_of_each_solve_are_pinned() {
        let identity = vec![Mat::<f64>::identity(3, 3) * -1.0];
        let cases: [(Vec<Mat<f64>>, f64, &str, usize); 17] = [
            (identity.clone(), 0.0, "feasible", 1),
            (identity.clone(), 0.5, "feasible", 1),
            (identity.clone(), 0.99, "feasible", 7),
            (identity.clone(), 1.0, "undecided", MAX_NEWTON),
            (identity.clone(), 1.01, "infeasible", 23),
            (identity.clone(), 1.5, "infeasible", 13),
            (identity, 4.0, "infeasible", 13),
            (shear_pair(0.0), 0.0, "feasible", 1),
            (shear_pair(1.8), 0.0, "feasible", 2),
            (shear_pair(2.2), 0.0, "infeasible", 25),
            (shear_pair(3.0), 0.0, "infeasible", 18),
            (shear_pair(10.0), 0.0, "infeasible", 16),
            (shear_pair(1.5), 0.2, "feasible", 4),
            (shear_pair(1.5), 0.24, "feasible", 6),
            (shear_pair(1.5), 0.26, "infeasible", 30),
            (shear_pair(1.5), 0.3, "infeasible", 23),
            (shear_pair(1.5), 0.5, "infeasible", 18),
        ];
        for (vertices, alpha, end, steps) in cases {
            let (outcome, lines) = solve_traced(&vertices, alpha);
            assert_eq!(traced_end(&lines), (end, steps), "α = {alpha}: {lines:?}");
            let ended = match outcome {
                BarrierOutcome::Feasible(_) => "feasible",
                BarrierOutcome::Infeasible => "infeasible",
                BarrierOutcome::Undecided => "undecided",
            };
            assert_eq!(ended, end, "α = {alpha}");
        }
    }

    /// The pair of Shorten & Narendra's example, `A₁ = [−1 a; 0 −1]`, `A₂ = [−1 0; a −1]`
    /// (also the `lmi` tests' known case).
    pub(crate) fn shear_pair(a: f64) -> Vec<Mat<f64>> {
        vec![
            Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => a,
                (0, 0) | (1, 1) => -1.0,
                _ => 0.0,
            }),
            Mat::from_fn(2, 2, |i, j| match (i, j) {
                (1, 0) => a,
                (0, 0) | (1, 1) => -1.0,
                _ => 0.0,
            }),
        ]
    }

    /// The cone matrices at (P, t), entry by entry for a full symmetric P (k = 3, two
    /// vertices): `−(N_vᵀP + PN_v) − tI`, then `P − I`, then `cI − P`.
    #[test]
    fn cone_matrices_are_the_documented_constraints() {
        let k = 3;
        let p = Mat::from_fn(k, k, |i, j| {
            if i == j {
                5.0 + i as f64
            } else {
                0.5 + (i + j) as f64
            }
        });
        let ns: Vec<Mat<f64>> = (0..2)
            .map(|v| Mat::from_fn(k, k, |i, j| (v + 1) as f64 * (i as f64 - 2.0 * j as f64)))
            .collect();
        let t = 0.75;
        let cones = cone_matrices(&ns, &p, t);
        assert_eq!(cones.len(), 4);
        let eye = Mat::<f64>::identity(k, k);
        for (v, n) in ns.iter().enumerate() {
            let want = -(n.transpose() * &p + &p * n) - &eye * t;
            assert_eq!(cones[v], want, "vertex {v}");
        }
        assert_eq!(cones[2], &p - &eye);
        assert_eq!(cones[3], &eye * UPPER - &p);
    }

    /// No vertex, no problem to decide.
    #[test]
    fn no_vertices_is_undecided() {
        assert_eq!(solve(&[], 0.0, None), BarrierOutcome::Undecided);
    }

    /// One vertex `M = −I₃`: `NᵀP + PN = 2(α − 1)P`, so a certificate exists exactly
    /// for α < 1. At α = 1, N = 0 exactly and the maximal margin is t* = 0: neither a
    /// strictly feasible P nor a negative duality bound exists, so the honest outcome is
    /// `Undecided` — never `Feasible`.
    #[test]
    fn a_single_vertex_is_feasible_exactly_below_its_decay_rate() {
        let m = vec![Mat::<f64>::identity(3, 3) * -1.0];
        for alpha in [0.0, 0.5, 0.99] {
            let (outcome, lines) = solve_traced(&m, alpha);
            let BarrierOutcome::Feasible(p) = outcome else {
                panic!("α = {alpha}: {outcome:?}, expected Feasible");
            };
            assert_strictly_feasible(&m, alpha, &p);
            // The start has t ≤ 0, so a feasible stop takes at least one Newton step.
            let (end, steps) = traced_end(&lines);
            assert_eq!(end, "feasible", "α = {alpha}: {lines:?}");
            assert!(
                (1..=MAX_NEWTON).contains(&steps),
                "α = {alpha}: {steps} steps"
            );
        }
        for alpha in [1.01, 1.5, 4.0] {
            let (outcome, lines) = solve_traced(&m, alpha);
            assert_eq!(outcome, BarrierOutcome::Infeasible, "α = {alpha}");
            assert!(
                lines
                    .iter()
                    .any(|l| l.starts_with("barrier: infeasible after")),
                "α = {alpha}: the trace names the duality bound: {lines:?}"
            );
        }
        // At α = 1 the centrings go on until the Newton-step cap: the counts the trace
        // reports grow with each centring and never pass the cap.
        let (outcome, lines) = solve_traced(&m, 1.0);
        assert_eq!(outcome, BarrierOutcome::Undecided);
        let counts: Vec<usize> = lines
            .iter()
            .filter_map(|l| l.strip_prefix("barrier: newton "))
            .filter_map(|rest| rest.split(',').next()?.parse().ok())
            .collect();
        assert!(counts.len() >= 2, "{lines:?}");
        assert!(counts.windows(2).all(|w| w[0] < w[1]), "{counts:?}");
        assert!(counts.iter().all(|&c| c <= MAX_NEWTON), "{counts:?}");
    }

    /// Two second-order Hurwitz matrices have a common quadratic Lyapunov function iff
    /// neither `A₁A₂` nor `A₁A₂⁻¹` has a negative real eigenvalue (Shorten & Narendra,
    /// 1998). For the shear pair `A₁A₂⁻¹` has trace `2 − a²` and determinant 1, so a CQLF
    /// exists iff a < 2. With rate α, `N_v = (1 − α)·(pair with a/(1 − α))`, so at
    /// a = 1.5 the largest certified rate is α* = 1 − a/2 = 0.25.
    #[test]
    fn two_vertices_follow_the_shorten_narendra_condition() {
        for a in [0.0, 1.0, 1.8] {
            let m = shear_pair(a);
            match solve(&m, 0.0, None) {
                BarrierOutcome::Feasible(p) => assert_strictly_feasible(&m, 0.0, &p),
                other => panic!("a = {a}: {other:?}, expected Feasible"),
            }
        }
        for a in [2.2, 3.0, 10.0] {
            assert_eq!(
                solve(&shear_pair(a), 0.0, None),
                BarrierOutcome::Infeasible,
                "a = {a}"
            );
        }
        let m = shear_pair(1.5);
        for alpha in [0.1, 0.2] {
            match solve(&m, alpha, None) {
                BarrierOutcome::Feasible(p) => assert_strictly_feasible(&m, alpha, &p),
                other => panic!("α = {alpha}: {other:?}, expected Feasible"),
            }
        }
        for alpha in [0.3, 0.5] {
            assert_eq!(
                solve(&m, alpha, None),
                BarrierOutcome::Infeasible,
                "α = {alpha}"
            );
        }
    }
}
