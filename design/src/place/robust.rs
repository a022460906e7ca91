//! Robust multi-input eigenstructure assignment (Kautsky, Nichols & Van Dooren 1985,
//! method 0), with an exact rank-two step for conjugate pairs.
//!
//! See the parent module for the mathematics. Implementation notes:
//! - `X⁻¹` is maintained by Sherman–Morrison(–Woodbury) updates, so a column update costs
//!   `O(n²)` and a sweep `O(n³)`; it is refreshed from scratch every
//!   [`REFRESH_EVERY`] sweeps. The determinant ratio of every accepted update has modulus
//!   `≥ 1` (the current column is a feasible choice with ratio 1), so the updates never
//!   divide by a small number.
//! - All-real pole sets run in real arithmetic (`T = f64`); otherwise `T = c64`, with
//!   real-pole columns kept exactly real.
#![allow(clippy::needless_range_loop)]

use faer::c64;

use super::kernels::{
    dotc, dotu, invert, lu_factor, lu_solve, matmul, null_space_of_adjoint, Dense, Scal,
};
use super::poles::{multiplicities, PoleItem};
use super::{PlaceError, PlaceOptions};

/// `X⁻¹` is recomputed from `X` every this many sweeps to flush update drift.
pub(crate) const REFRESH_EVERY: usize = 8;

/// Data shared by every pole: the SVD `B = U Σ Vᵀ` split at the rank `r`.
pub(crate) struct RobustSetup {
    pub a: Dense<f64>,
    /// Left singular vectors of `B`, `n × n` (`U₀ = U[:, ..r]`, `U₁ = U[:, r..]`).
    pub u: Dense<f64>,
    /// The `r` nonzero singular values.
    pub sigma: Vec<f64>,
    /// Right singular vectors of `B`, `m × m`.
    pub v: Dense<f64>,
    /// `Aᵀ U₁`, `n × (n − r)`.
    pub atu1: Dense<f64>,
    pub r: usize,
}

/// Output of [`knv`].
pub(crate) struct KnvResult {
    pub gain: Dense<f64>,
    pub condition: f64,
    pub iterations: usize,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Real,
    PairFirst,
    PairSecond,
}

#[derive(Clone, Copy, Debug)]
struct Column {
    kind: Kind,
    space: usize,
    lam: c64,
}

fn breakdown(what: &str) -> PlaceError {
    PlaceError::Breakdown {
        what: what.to_string(),
    }
}

/// Residual of `x` against the first `k` (orthonormal) columns of `q` into `z`, by
/// `passes` rounds of classical Gram–Schmidt; returns `‖z‖`.
fn residual<T: Scal>(q: &Dense<T>, k: usize, x: &[T], z: &mut [T], passes: usize) -> f64 {
    z.copy_from_slice(x);
    for _ in 0..passes {
        for c in 0..k {
            let qc = q.col(c);
            let h = dotc(qc, z);
            for (zi, qi) in z.iter_mut().zip(qc) {
                *zi -= *qi * h;
            }
        }
    }
    super::kernels::norm2(z)
}

/// Runs KNV method 0 for the sorted pole `items` and returns the gain `K` (`m × n`,
/// closed loop `A + B K`), `cond₂` of the unit-column eigenvector matrix, and the number
/// of sweeps. Requires `r ≥ 2` (a rank-one `B` takes the single-input deflation, where
/// every `S_j` is a line and there is nothing to optimise), multiplicities `≤ r`, and a
/// controllable pair.
pub(crate) fn knv<T: Scal>(
    s: &RobustSetup,
    items: &[PoleItem],
    opts: &PlaceOptions,
) -> Result<KnvResult, PlaceError> {
    let n = s.a.nrows;
    let r = s.r;
    let p = n - r;
    let m = s.v.nrows;

    // Null spaces S_j of U₁ᵀ(A − λ_j I), one per distinct pole.
    let mult = multiplicities(items);
    let mut spaces: Vec<Dense<T>> = Vec::with_capacity(mult.len());
    let mut nh = Dense::<T>::zeros(n, p);
    let mut taus = Vec::with_capacity(p);
    let mut columns: Vec<Column> = Vec::with_capacity(n);
    for (si, (item, count)) in mult.iter().enumerate() {
        let lam = item.upper();
        let lamc = T::from_c(lam.conj());
        nh.reset(n, p);
        for c in 0..p {
            for i in 0..n {
                *nh.at_mut(i, c) = T::from_re(s.atu1.at(i, c)) - lamc.scale(s.u.at(i, r + c));
            }
        }
        let mut sp = Dense::zeros(0, 0);
        null_space_of_adjoint(&mut nh, &mut taus, &mut sp);
        spaces.push(sp);
        for _ in 0..*count {
            match item {
                PoleItem::Real(_) => columns.push(Column {
                    kind: Kind::Real,
                    space: si,
                    lam,
                }),
                PoleItem::Pair { .. } => {
                    columns.push(Column {
                        kind: Kind::PairFirst,
                        space: si,
                        lam,
                    });
                    columns.push(Column {
                        kind: Kind::PairSecond,
                        space: si,
                        lam: lam.conj(),
                    });
                }
            }
        }
    }
    if columns.len() != n {
        return Err(breakdown("internal pole bookkeeping mismatch"));
    }

    let mut x = initial_vectors(&spaces, &columns, n, r)?;

    // Sweeps. `y = X⁻ᵀ` is stored so that rows of `X⁻¹` are contiguous columns.
    let mut lu = Dense::zeros(0, 0);
    let mut piv = Vec::with_capacity(n);
    let mut xt = Dense::zeros(0, 0);
    let mut y = Dense::zeros(0, 0);
    if !invert_transposed(&x, &mut xt, &mut lu, &mut piv, &mut y) {
        return Err(breakdown("initial eigenvector matrix is singular"));
    }
    let mut row1 = vec![T::ZERO; n];
    let mut row2 = vec![T::ZERO; n];
    let mut newx = vec![T::ZERO; n];
    let mut newxc = vec![T::ZERO; n];
    let mut y1 = vec![T::ZERO; n];
    let mut y2 = vec![T::ZERO; n];
    let mut alpha = vec![T::ZERO; r];
    let mut beta = vec![T::ZERO; r];
    let mut coef = vec![T::ZERO; r];
    let mut iterations = 0;
    for sweep in 0..opts.max_iterations {
        if sweep > 0 && sweep % REFRESH_EVERY == 0 {
            let snapshot = y.clone();
            if !invert_transposed(&x, &mut xt, &mut lu, &mut piv, &mut y) {
                y = snapshot;
            }
        }
        // Product of the |det| ratios of this sweep (each ≥ 1), logged when large.
        let mut growth = 1.0_f64;
        let mut log_growth = 0.0_f64;
        let mut j = 0;
        while j < n {
            let col = columns[j];
            let sp = &spaces[col.space];
            match col.kind {
                Kind::Real => {
                    row1.copy_from_slice(y.col(j));
                    // α = Sᵀ Re(r_j)ᵀ; S is real here.
                    let mut an = 0.0;
                    for k in 0..r {
                        let sk = sp.col(k);
                        let mut acc = 0.0;
                        for i in 0..n {
                            acc += sk[i].re() * row1[i].re();
                        }
                        alpha[k] = T::from_re(acc);
                        an += acc * acc;
                    }
                    let an = an.sqrt();
                    if !(an > 0.0 && an.is_finite()) {
                        j += 1;
                        continue;
                    }
                    newx.iter_mut().for_each(|v| *v = T::ZERO);
                    for k in 0..r {
                        let f = alpha[k].scale(1.0 / an);
                        let sk = sp.col(k);
                        for i in 0..n {
                            newx[i] += T::from_re(sk[i].re()) * f;
                        }
                    }
                    if changed_little(&newx, x.col(j)) {
                        j += 1;
                        continue;
                    }
                    apply_inverse(&y, &newx, &mut y1);
                    let ratio = y1[j];
                    if !(ratio.abs() >= 1e-8 && ratio.abs().is_finite()) {
                        j += 1;
                        continue;
                    }
                    y1[j] -= T::ONE;
                    let inv_ratio = T::ONE / ratio;
                    for c in 0..n {
                        let f = y1[c] * inv_ratio;
                        if f == T::ZERO {
                            continue;
                        }
                        let yc = y.col_mut(c);
                        for i in 0..n {
                            yc[i] -= row1[i] * f;
                        }
                    }
                    x.col_mut(j).copy_from_slice(&newx);
                    growth *= ratio.abs();
                    j += 1;
                }
                Kind::PairFirst => {
                    row1.copy_from_slice(y.col(j));
                    row2.copy_from_slice(y.col(j + 1));
                    // α_k = r s_k, β_k = r conj(s_k); objective |αᵀc|² − |βᵀc̄|².
                    let (mut pp, mut qq, mut t) = (0.0, 0.0, T::ZERO);
                    for k in 0..r {
                        let sk = sp.col(k);
                        let (mut a, mut b) = (T::ZERO, T::ZERO);
                        for i in 0..n {
                            a += row1[i] * sk[i];
                            b += row1[i] * sk[i].conj();
                        }
                        alpha[k] = a;
                        beta[k] = b;
                        pp += a.abs2();
                        qq += b.abs2();
                        t += a * b;
                    }
                    // M = u uᴴ − w wᴴ, u = conj(α), w = β; extreme eigenvalue μ.
                    let disc = ((pp + qq) * (pp + qq) - 4.0 * t.abs2()).max(0.0).sqrt();
                    let mu = if pp >= qq {
                        0.5 * (pp - qq + disc)
                    } else {
                        0.5 * (pp - qq - disc)
                    };
                    let (ya, yb) = {
                        let c1 = (t, T::from_re(mu - pp));
                        let c2 = (T::from_re(mu + qq), -t.conj());
                        if c1.0.abs2() + c1.1.abs2() >= c2.0.abs2() + c2.1.abs2() {
                            c1
                        } else {
                            c2
                        }
                    };
                    let mut cn = 0.0;
                    for k in 0..r {
                        coef[k] = ya * alpha[k].conj() + yb * beta[k];
                        cn += coef[k].abs2();
                    }
                    let cn = cn.sqrt();
                    if !(cn > 0.0 && cn.is_finite()) {
                        j += 2;
                        continue;
                    }
                    newx.iter_mut().for_each(|v| *v = T::ZERO);
                    for k in 0..r {
                        let f = coef[k].scale(1.0 / cn);
                        let sk = sp.col(k);
                        for i in 0..n {
                            newx[i] += sk[i] * f;
                        }
                    }
                    // Align the free phase with the current column to avoid churn.
                    let ph = dotc(&newx, x.col(j)).phase();
                    for v in newx.iter_mut() {
                        *v *= ph;
                    }
                    if changed_little(&newx, x.col(j)) {
                        j += 2;
                        continue;
                    }
                    for i in 0..n {
                        newxc[i] = newx[i].conj();
                    }
                    apply_inverse(&y, &newx, &mut y1);
                    apply_inverse(&y, &newxc, &mut y2);
                    let (c00, c01, c10, c11) = (y1[j], y2[j], y1[j + 1], y2[j + 1]);
                    let det = c00 * c11 - c01 * c10;
                    if !(det.abs() >= 1e-8 && det.abs().is_finite()) {
                        j += 2;
                        continue;
                    }
                    let id = T::ONE / det;
                    let (i00, i01, i10, i11) = (c11 * id, -(c01 * id), -(c10 * id), c00 * id);
                    y1[j] -= T::ONE;
                    y2[j + 1] -= T::ONE;
                    for c in 0..n {
                        let f1 = y1[c] * i00 + y2[c] * i10;
                        let f2 = y1[c] * i01 + y2[c] * i11;
                        let yc = y.col_mut(c);
                        for i in 0..n {
                            yc[i] -= row1[i] * f1 + row2[i] * f2;
                        }
                    }
                    x.col_mut(j).copy_from_slice(&newx);
                    x.col_mut(j + 1).copy_from_slice(&newxc);
                    growth *= det.abs();
                    j += 2;
                }
                Kind::PairSecond => j += 1,
            }
            if growth > 1e100 {
                log_growth += growth.ln();
                growth = 1.0;
            }
        }
        log_growth += growth.ln();
        iterations = sweep + 1;
        if log_growth <= opts.tolerance {
            break;
        }
    }

    // Real eigenvector matrix X_r and M = X_r Λ_r X_r⁻¹; gain K = V_r Σ_r⁻¹ U₀ᵀ (M − A).
    let mut xr = Dense::<f64>::zeros(n, n);
    let mut xl = Dense::<f64>::zeros(n, n);
    for j in 0..n {
        let col = columns[j];
        match col.kind {
            Kind::Real => {
                for i in 0..n {
                    let v = x.at(i, j).re();
                    *xr.at_mut(i, j) = v;
                    *xl.at_mut(i, j) = v * col.lam.re;
                }
            }
            Kind::PairFirst => {
                let (a, b) = (col.lam.re, col.lam.im);
                for i in 0..n {
                    let z = x.at(i, j).to_c();
                    *xr.at_mut(i, j) = z.re;
                    *xr.at_mut(i, j + 1) = z.im;
                    *xl.at_mut(i, j) = a * z.re - b * z.im;
                    *xl.at_mut(i, j + 1) = b * z.re + a * z.im;
                }
            }
            Kind::PairSecond => {}
        }
    }
    let mut ax = Dense::zeros(0, 0);
    matmul(&s.a, &xr, &mut ax);
    // W = U₀ᵀ (XΛ − A X), r × n, stored transposed (n × r) as right-hand sides.
    let mut wt = Dense::<f64>::zeros(n, r);
    for k in 0..r {
        let uk = s.u.col(k);
        for j in 0..n {
            let mut acc = 0.0;
            for i in 0..n {
                acc += uk[i] * (xl.at(i, j) - ax.at(i, j));
            }
            *wt.at_mut(j, k) = acc;
        }
    }
    // Solve X_rᵀ K̂ᵀ = Wᵀ.
    let mut xrt = Dense::<f64>::zeros(n, n);
    for j in 0..n {
        for i in 0..n {
            *xrt.at_mut(j, i) = xr.at(i, j);
        }
    }
    let mut pivr = Vec::with_capacity(n);
    if !lu_factor(&mut xrt, &mut pivr) {
        return Err(breakdown("final eigenvector matrix is singular"));
    }
    for k in 0..r {
        lu_solve(&xrt, &pivr, wt.col_mut(k));
    }
    // K = V_r Σ_r⁻¹ K̂.
    let mut gain = Dense::<f64>::zeros(m, n);
    for k in 0..r {
        let inv_s = 1.0 / s.sigma[k];
        let vk = s.v.col(k);
        for j in 0..n {
            let kh = wt.at(j, k) * inv_s;
            for i in 0..m {
                *gain.at_mut(i, j) += vk[i] * kh;
            }
        }
    }
    if !gain.is_finite() {
        return Err(breakdown("gain is not finite"));
    }
    // cond₂ of the complex unit-column eigenvector matrix: pair columns scaled by √2.
    for j in 0..n {
        if matches!(columns[j].kind, Kind::PairFirst | Kind::PairSecond) {
            for v in xr.col_mut(j) {
                *v *= std::f64::consts::SQRT_2;
            }
        }
    }
    let condition = super::kernels::condition_number(&xr);
    Ok(KnvResult {
        gain,
        condition,
        iterations,
    })
}

/// `true` if `a` and `b` agree to about machine precision (unit vectors).
#[inline]
fn changed_little<T: Scal>(a: &[T], b: &[T]) -> bool {
    let mut d = 0.0;
    for (x, y) in a.iter().zip(b) {
        d += (*x - *y).abs2();
    }
    d <= 1e-28
}

/// `out = X⁻¹ v` given `y = X⁻ᵀ`: `out_c = y[:, c] · v`.
#[inline]
fn apply_inverse<T: Scal>(y: &Dense<T>, v: &[T], out: &mut [T]) {
    for (c, o) in out.iter_mut().enumerate() {
        *o = dotu(y.col(c), v);
    }
}

/// `y = X⁻ᵀ` (the inverse of `Xᵀ`, formed in `xt`); `false` if singular.
fn invert_transposed<T: Scal>(
    x: &Dense<T>,
    xt: &mut Dense<T>,
    lu: &mut Dense<T>,
    piv: &mut Vec<usize>,
    y: &mut Dense<T>,
) -> bool {
    let n = x.nrows;
    xt.reset(n, n);
    for j in 0..n {
        for i in 0..n {
            *xt.at_mut(j, i) = x.at(i, j);
        }
    }
    invert(xt, lu, piv, y)
}

/// Greedy initial eigenvectors: column by column, the candidate in `span(S_j)` farthest
/// from the span of the columns already chosen. Candidates are the basis vectors `s_k`
/// and, for conjugate pairs, `(s_k + i s_l)/√2`; a pair is scored by the volume its
/// two columns add. Candidates are scored with one Gram–Schmidt pass; the chosen one is
/// orthogonalised twice before it joins the basis.
fn initial_vectors<T: Scal>(
    spaces: &[Dense<T>],
    columns: &[Column],
    n: usize,
    r: usize,
) -> Result<Dense<T>, PlaceError> {
    let mut x = Dense::<T>::zeros(n, n);
    let mut q = Dense::<T>::zeros(n, n);
    let mut kq = 0;
    let mut cand = vec![T::ZERO; n];
    let mut candc = vec![T::ZERO; n];
    let mut z1 = vec![T::ZERO; n];
    let mut z2 = vec![T::ZERO; n];
    let mut best = vec![T::ZERO; n];
    let iu = T::from_c(c64::new(0.0, 1.0));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let mut j = 0;
    while j < n {
        let col = columns[j];
        let sp = &spaces[col.space];
        match col.kind {
            Kind::Real => {
                let mut best_score = 0.0;
                for k in 0..r {
                    let nrm = residual(&q, kq, sp.col(k), &mut z1, 1);
                    if nrm > best_score {
                        best_score = nrm;
                        best.copy_from_slice(sp.col(k));
                    }
                }
                let nrm = residual(&q, kq, &best, &mut z1, 2);
                if !(best_score > 1e-12 && nrm > 1e-12) {
                    return Err(breakdown(
                        "no linearly independent initial eigenvector for a real pole",
                    ));
                }
                x.col_mut(j).copy_from_slice(&best);
                for (qi, zi) in q.col_mut(kq).iter_mut().zip(&z1) {
                    *qi = zi.scale(1.0 / nrm);
                }
                kq += 1;
                j += 1;
            }
            Kind::PairFirst => {
                let mut best_score = 0.0;
                // Score of a candidate: ‖residual(x)‖ · ‖residual(x̄ | x)‖, with the
                // normalised first residual parked in column kq of q.
                let mut score = |cand: &[T], q: &mut Dense<T>, passes: usize| -> f64 {
                    let n1 = residual(q, kq, cand, &mut z1, passes);
                    if n1.is_nan() || n1 <= 1e-300 {
                        return 0.0;
                    }
                    for i in 0..n {
                        candc[i] = cand[i].conj();
                        *q.at_mut(i, kq) = z1[i].scale(1.0 / n1);
                    }
                    let n2 = residual(q, kq + 1, &candc, &mut z2, passes);
                    n1 * n2
                };
                for k in 0..r {
                    cand.copy_from_slice(sp.col(k));
                    let sc = score(&cand, &mut q, 1);
                    if sc > best_score {
                        best_score = sc;
                        best.copy_from_slice(&cand);
                    }
                    for l in k + 1..r {
                        let (sk, sl) = (sp.col(k), sp.col(l));
                        for i in 0..n {
                            cand[i] = (sk[i] + iu * sl[i]).scale(h);
                        }
                        let sc = score(&cand, &mut q, 1);
                        if sc > best_score {
                            best_score = sc;
                            best.copy_from_slice(&cand);
                        }
                    }
                }
                let sc = score(&best, &mut q, 2);
                let n2 = super::kernels::norm2(&z2);
                if !(best_score > 1e-12 && sc > 1e-12 && n2 > 0.0) {
                    return Err(breakdown(
                        "no linearly independent initial eigenvectors for a conjugate pair",
                    ));
                }
                x.col_mut(j).copy_from_slice(&best);
                for i in 0..n {
                    *x.at_mut(i, j + 1) = best[i].conj();
                }
                // column kq already holds the normalised first residual of `best`
                for (qi, zi) in q.col_mut(kq + 1).iter_mut().zip(&z2) {
                    *qi = zi.scale(1.0 / n2);
                }
                kq += 2;
                j += 2;
            }
            Kind::PairSecond => j += 1,
        }
    }
    Ok(x)
}
