//! Dense barrier method for the sampled-data LMI (the fast path; Clarabel's SDP
//! interior point is far too slow at these cone sizes: 16–32 cones of size 3s = 36–45
//! with dense scaling blocks, minutes per solve).
//!
//! In balanced coordinates it solves the maximum-margin problem
//!
//! ```text
//! maximise t  over x = (P, U, Y, N), t
//! subject to  −L_c(x) − tI ⪰ 0  (every cone c of [`super::sdp`]),
//!             P − I ⪰ 0,  cI − P ⪰ 0,  cI − U ⪰ 0,  Y ⪰ 0,  cI − Y ⪰ 0,
//! ```
//!
//! following the central path of `−τ t − Σ log det G` by damped Newton steps (τ × 8
//! after each centring), and stops with x as soon as `t > ε` (strictly feasible with the
//! margin), or with "infeasible" when the duality bound `t* ≤ t + 2θ/τ` (θ = Σ cone
//! sizes) is below ε, or undecided after an iteration cap. A returned x is only a
//! candidate: the caller maps it back and verifies it in f64.
//!
//! Newton system: every LMI coefficient matrix is a short sum of rank-2 pieces
//! `c He(g_u g_vᵀ)` over a fixed set of generator vectors g (unit vectors, the rows of
//! `E` and of `A_ν`), so with the Gram matrix `Γ = GᵀWG` (`W = G_c⁻¹`) the Hessian
//! entries `tr(W A_i W A_j)` are sums of `2c c' (Γ_vx Γ_yu + Γ_vy Γ_xu)`: O(pieces²) per
//! cone, no q × q product per variable pair.

use super::sdp::{a_nu, lmi_pair, thetas, tri, unpack, SampledVariables};
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, Side};

/// How a barrier solve ended.
pub(super) enum BarrierOutcome {
    /// Strictly feasible balanced variables with margin t > ε.
    Feasible(Box<SampledVariables>),
    /// The duality bound proves the maximal margin below ε.
    Infeasible,
    /// Neither within the iteration cap.
    Undecided,
}

/// The bound c of the upper cones (P ⪰ I normalises the scale).
const UPPER: f64 = 1e5;
/// Newton steps over all centrings.
const MAX_NEWTON: usize = 150;

#[derive(Clone, Copy)]
struct Piece {
    var: usize,
    coef: f64,
    u: usize,
    v: usize,
}

struct ConeSpec {
    /// Generator vectors as columns (q × ng).
    gens: Mat<f64>,
    /// `D_x G = sign · Σ x_i A_i`.
    sign: f64,
    /// Whether `−tI` enters.
    has_t: bool,
    pieces: Vec<Piece>,
}

struct Layout {
    s: usize,
    ds: usize,
}

impl Layout {
    fn p(&self, a: usize, b: usize) -> usize {
        tri(a, b)
    }
    fn u(&self, a: usize, b: usize) -> usize {
        self.ds + tri(a, b)
    }
    fn y(&self, a: usize, b: usize) -> usize {
        2 * self.ds + tri(a, b)
    }
    fn n(&self, a: usize, b: usize) -> usize {
        3 * self.ds + a + 2 * self.s * b
    }
    fn nvars(&self) -> usize {
        3 * self.ds + 2 * self.s * self.s
    }
    /// The variables of x (of length [`Self::nvars`], the encoding's packing).
    fn unpack(&self, x: &[f64]) -> SampledVariables {
        unpack(self.s, x).expect("x has the layout's length")
    }
}

/// Pieces of a symmetric block term `coef · He(Lᵀ Z R)` with rows of L and R given as
/// generator indices `l(a)`, `r(b)`; `var(a, b)` the variable of entry (a ≤ b).
fn sym_pieces(
    out: &mut Vec<Piece>,
    s: usize,
    coef: f64,
    var: impl Fn(usize, usize) -> usize,
    l: impl Fn(usize) -> usize,
    r: impl Fn(usize) -> usize,
) {
    for b in 0..s {
        for a in 0..=b {
            let v = var(a, b);
            out.push(Piece {
                var: v,
                coef,
                u: l(a),
                v: r(b),
            });
            if a != b {
                out.push(Piece {
                    var: v,
                    coef,
                    u: l(b),
                    v: r(a),
                });
            }
        }
    }
}

/// The LMI cone at `A_ν` (balanced), τ = 0 or τ = h.
fn lmi_cone(lay: &Layout, an: &Mat<f64>, tau0: bool, h: f64) -> ConeSpec {
    let s = lay.s;
    let q = 3 * s;
    // Generators: units 0..q, E rows q..q+s, A_ν rows q+s..q+2s.
    let gens = Mat::from_fn(q, q + 2 * s, |i, g| {
        if g < q {
            if i == g {
                1.0
            } else {
                0.0
            }
        } else if g < q + s {
            let a = g - q;
            if i == a {
                1.0
            } else if i == s + a {
                -1.0
            } else {
                0.0
            }
        } else if i < 2 * s {
            an[(g - q - s, i)]
        } else {
            0.0
        }
    });
    let unit = |i: usize| i;
    let erow = |a: usize| q + a;
    let arow = |b: usize| q + s + b;
    let wrow = |a: usize| 2 * s + a;
    let mut pieces = Vec::new();
    // P: He(J1ᵀ P A_ν).
    sym_pieces(&mut pieces, s, 1.0, |a, b| lay.p(a, b), unit, arow);
    // Y: −EᵀYE.
    sym_pieces(&mut pieces, s, -0.5, |a, b| lay.y(a, b), erow, erow);
    // U: −U in the (ω, ω) block.
    sym_pieces(&mut pieces, s, -0.5, |a, b| lay.u(a, b), wrow, wrow);
    // N: He(N E).
    for b in 0..s {
        for a in 0..2 * s {
            pieces.push(Piece {
                var: lay.n(a, b),
                coef: 1.0,
                u: unit(a),
                v: erow(b),
            });
        }
    }
    let rh = h.sqrt();
    if tau0 {
        sym_pieces(&mut pieces, s, h, |a, b| lay.y(a, b), erow, arow);
        sym_pieces(&mut pieces, s, rh, |a, b| lay.u(a, b), wrow, arow);
    } else {
        for b in 0..s {
            for a in 0..2 * s {
                pieces.push(Piece {
                    var: lay.n(a, b),
                    coef: rh,
                    u: unit(a),
                    v: wrow(b),
                });
            }
        }
    }
    pieces.sort_by_key(|p| p.var);
    ConeSpec {
        gens,
        sign: -1.0,
        has_t: true,
        pieces,
    }
}

/// An s × s cone on one symmetric block: `G = const + sign · Z`.
fn block_cone(s: usize, sign: f64, var: impl Fn(usize, usize) -> usize) -> ConeSpec {
    let mut pieces = Vec::new();
    for b in 0..s {
        for a in 0..=b {
            let coef = if a == b { 0.5 } else { 1.0 };
            pieces.push(Piece {
                var: var(a, b),
                coef,
                u: a,
                v: b,
            });
        }
    }
    ConeSpec {
        gens: Mat::identity(s, s),
        sign,
        has_t: false,
        pieces,
    }
}

/// Σ_i x_i A_i of a cone, from its pieces (used by the consistency test).
#[cfg(test)]
fn pieces_matrix(c: &ConeSpec, x: &[f64]) -> Mat<f64> {
    let q = c.gens.nrows();
    let mut m = Mat::<f64>::zeros(q, q);
    for p in &c.pieces {
        for i in 0..q {
            for j in 0..q {
                let v = p.coef * x[p.var] * c.gens[(i, p.u)] * c.gens[(j, p.v)];
                m[(i, j)] += v;
                m[(j, i)] += v;
            }
        }
    }
    m
}

struct Problem {
    lay: Layout,
    /// `A_ν` per LMI cone with its τ kind.
    data: Vec<(Mat<f64>, bool)>,
    specs: Vec<ConeSpec>,
    h: f64,
}

struct Factor {
    w: Mat<f64>,
}

impl Problem {
    fn new(loops: &[(Mat<f64>, Mat<f64>)], h: f64, alpha: f64) -> Self {
        let s = loops[0].0.nrows();
        let lay = Layout {
            s,
            ds: s * (s + 1) / 2,
        };
        let mut data = Vec::new();
        let mut specs = Vec::new();
        for (f, hm) in loops {
            for theta in thetas(alpha, h) {
                let an = a_nu(f, hm, alpha, theta);
                for tau0 in [true, false] {
                    specs.push(lmi_cone(&lay, &an, tau0, h));
                    data.push((an.clone(), tau0));
                }
            }
        }
        let ds = lay.ds;
        specs.push(block_cone(s, 1.0, tri)); // P − I
        specs.push(block_cone(s, -1.0, tri)); // cI − P
        specs.push(block_cone(s, -1.0, move |a, b| ds + tri(a, b))); // cI − U
        specs.push(block_cone(s, 1.0, move |a, b| 2 * ds + tri(a, b))); // Y
        specs.push(block_cone(s, -1.0, move |a, b| 2 * ds + tri(a, b))); // cI − Y
        Self {
            lay,
            data,
            specs,
            h,
        }
    }

    /// The cone matrices at (x, t).
    fn cones(&self, x: &[f64], t: f64) -> Vec<Mat<f64>> {
        let v = self.lay.unpack(x);
        let s = self.lay.s;
        let mut out = Vec::with_capacity(self.specs.len());
        for (an, tau0) in &self.data {
            let (l0, lh) = lmi_pair(an, &v, self.h);
            let l = if *tau0 { l0 } else { lh };
            let q = l.nrows();
            out.push(Mat::from_fn(q, q, |i, j| {
                -0.5 * (l[(i, j)] + l[(j, i)]) - if i == j { t } else { 0.0 }
            }));
        }
        let eye = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        out.push(Mat::from_fn(s, s, |i, j| v.p[(i, j)] - eye(i, j)));
        out.push(Mat::from_fn(s, s, |i, j| UPPER * eye(i, j) - v.p[(i, j)]));
        out.push(Mat::from_fn(s, s, |i, j| UPPER * eye(i, j) - v.u[(i, j)]));
        out.push(v.y.clone());
        out.push(Mat::from_fn(s, s, |i, j| UPPER * eye(i, j) - v.y[(i, j)]));
        out
    }

    /// `−Σ log det G` and the inverses, `None` outside the domain.
    fn barrier(&self, x: &[f64], t: f64) -> Option<(f64, Vec<Factor>)> {
        let mut total = 0.0;
        let mut fs = Vec::with_capacity(self.specs.len());
        for g in self.cones(x, t) {
            let llt = g.llt(Side::Lower).ok()?;
            let l = llt.L();
            for i in 0..g.nrows() {
                let d = l[(i, i)];
                if !(d > 0.0 && d.is_finite()) {
                    return None;
                }
                total -= 2.0 * d.ln();
            }
            fs.push(Factor { w: llt.inverse() });
        }
        Some((total, fs))
    }

    /// Gradient and Hessian of `−τt − Σ log det G` in (x, t).
    fn newton_system(&self, fs: &[Factor], tau: f64) -> (Vec<f64>, Mat<f64>) {
        let m = self.lay.nvars();
        let mut g = vec![0.0; m + 1];
        let mut hbuf = vec![0.0; (m + 1) * (m + 1)];
        g[m] = -tau;
        for (spec, f) in self.specs.iter().zip(fs) {
            let wg = &f.w * &spec.gens;
            let gram = spec.gens.transpose() * &wg;
            let sign = spec.sign;
            for p in &spec.pieces {
                g[p.var] -= sign * 2.0 * p.coef * gram[(p.u, p.v)];
            }
            // Hessian over piece pairs, on flat row-major buffers: for each piece p the
            // rows Γ[u_p, ·] and Γ[v_p, ·] are read contiguously; pairs with p' ≥ p by
            // position are mirrored, and pairs within one variable get both orders.
            let ng = gram.ncols();
            let flat: Vec<f64> = (0..ng * ng).map(|k| gram[(k / ng, k % ng)]).collect();
            let ps = &spec.pieces;
            let dim = m + 1;
            for (k, p) in ps.iter().enumerate() {
                let gu = &flat[p.u * ng..(p.u + 1) * ng];
                let gv = &flat[p.v * ng..(p.v + 1) * ng];
                let row = p.var * dim;
                for (j, pp) in ps.iter().enumerate().skip(k) {
                    let val = 2.0 * p.coef * pp.coef * (gv[pp.u] * gu[pp.v] + gv[pp.v] * gu[pp.u]);
                    hbuf[row + pp.var] += val;
                    if j != k {
                        hbuf[pp.var * dim + p.var] += val;
                    }
                }
            }
            if spec.has_t {
                let w2 = wg.transpose() * &wg; // GᵀW²G
                let q = f.w.nrows();
                let mut trw = 0.0;
                let mut trw2 = 0.0;
                for i in 0..q {
                    trw += f.w[(i, i)];
                    for j in 0..q {
                        trw2 += f.w[(i, j)] * f.w[(i, j)];
                    }
                }
                g[m] += trw;
                hbuf[m * (m + 1) + m] += trw2;
                for p in ps {
                    let val = -sign * 2.0 * p.coef * w2[(p.u, p.v)];
                    hbuf[p.var * (m + 1) + m] += val;
                    hbuf[m * (m + 1) + p.var] += val;
                }
            }
        }
        let hess = Mat::from_fn(m + 1, m + 1, |i, j| hbuf[i * (m + 1) + j]);
        (g, hess)
    }
}

/// Solves the balanced maximum-margin problem (module docs) for a margin ε > 0 (the
/// start has t ≤ 0), within [`MAX_NEWTON`] Newton steps.
pub(super) fn solve(
    loops: &[(Mat<f64>, Mat<f64>)],
    h: f64,
    alpha: f64,
    margin: f64,
) -> BarrierOutcome {
    let mut newton_steps = 0;
    follow_central_path(loops, h, alpha, margin, MAX_NEWTON, &mut newton_steps)
}

/// The path-following of [`solve`], counting its Newton steps in `newton` (the Newton
/// systems solved over all centrings; 0 when the solve ends before its first step, with
/// no loops or a start outside the barrier's domain): undecided once `max_newton` of them
/// have not decided it.
fn follow_central_path(
    loops: &[(Mat<f64>, Mat<f64>)],
    h: f64,
    alpha: f64,
    margin: f64,
    max_newton: usize,
    newton: &mut usize,
) -> BarrierOutcome {
    if loops.is_empty() {
        return BarrierOutcome::Undecided;
    }
    let prob = Problem::new(loops, h, alpha);
    let lay = &prob.lay;
    let s = lay.s;
    let m = lay.nvars();
    // Start: P = 2I, U = u0 I, Y = 0.1 I, N = 0.
    let an_norm = prob
        .data
        .iter()
        .map(|(an, _)| an.norm_l2())
        .fold(0.0, f64::max)
        .max(1.0);
    let u0 = (1.0 / (h * an_norm * an_norm)).min(1.0);
    let mut x = vec![0.0; m];
    for i in 0..s {
        x[lay.p(i, i)] = 2.0;
        x[lay.u(i, i)] = u0;
        x[lay.y(i, i)] = 0.1;
    }
    let mut t = {
        let mut lo = f64::INFINITY;
        for (k, g) in prob.cones(&x, 0.0).iter().enumerate() {
            if !prob.specs[k].has_t {
                continue;
            }
            match g.self_adjoint_eigenvalues(Side::Lower) {
                Ok(ev) => lo = ev.into_iter().fold(lo, f64::min),
                Err(_) => return BarrierOutcome::Undecided,
            }
        }
        lo - 1.0_f64.max(lo.abs())
    };
    let theta_total: f64 = prob.specs.iter().map(|c| c.gens.nrows() as f64).sum();
    let mut tau = 1.0 / t.abs().max(1e-3);
    let Some((mut phi, mut fs)) = prob.barrier(&x, t) else {
        return BarrierOutcome::Undecided;
    };
    loop {
        loop {
            if *newton == max_newton {
                return BarrierOutcome::Undecided;
            }
            *newton += 1;
            let (g, hess) = prob.newton_system(&fs, tau);
            let Ok(llt) = hess.llt(Side::Lower) else {
                return BarrierOutcome::Undecided;
            };
            let mut step = Mat::from_fn(m + 1, 1, |i, _| -g[i]);
            llt.solve_in_place(step.as_mut());
            let decrement: f64 = (0..=m).map(|i| -g[i] * step[(i, 0)]).sum();
            if !decrement.is_finite() {
                return BarrierOutcome::Undecided;
            }
            if decrement < 1e-2 {
                break;
            }
            let f0 = -tau * t + phi;
            let mut len = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                let x_new: Vec<f64> = (0..m).map(|i| x[i] + len * step[(i, 0)]).collect();
                let t_new = t + len * step[(m, 0)];
                if let Some((phi_new, fs_new)) = prob.barrier(&x_new, t_new) {
                    if -tau * t_new + phi_new <= f0 - 0.25 * len * decrement {
                        x = x_new;
                        t = t_new;
                        phi = phi_new;
                        fs = fs_new;
                        accepted = true;
                        break;
                    }
                }
                len *= 0.5;
            }
            if !accepted {
                break;
            }
            if t > margin {
                return BarrierOutcome::Feasible(Box::new(lay.unpack(&x)));
            }
        }
        // A centring ends before a step (small decrement) or with none accepted, so t is
        // the last accepted step's, already found ≤ margin above (or the start's, ≤ 0).
        if t + 2.0 * theta_total / tau < margin {
            return BarrierOutcome::Infeasible;
        }
        tau *= 8.0;
        if !tau.is_finite() {
            return BarrierOutcome::Undecided;
        }
    }
}

#[cfg(test)]
mod tests;
