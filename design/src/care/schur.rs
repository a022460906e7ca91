//! Real Schur decomposition `A = U T Uᵀ` of a general real square matrix.
//!
//! faer 0.24 computes a real Schur form internally (for its eigenvalue routines) but does
//! not export it, so this module implements the textbook algorithm:
//!
//! 1. reduction to upper Hessenberg form by Householder reflections, accumulated in `U`;
//! 2. the Francis implicit double-shift QR iteration with the deflation criterion of
//!    Ahues & Tisseur, exceptional shifts every 10 stagnating sweeps, and the
//!    "two consecutive small subdiagonal entries" start, as in LAPACK `DLAHQR`;
//! 3. every converged 2×2 diagonal block is put in standard form (LAPACK `DLANV2`):
//!    a block with real eigenvalues is split into two 1×1 blocks, a block with complex
//!    eigenvalues `α ± iβ` has equal diagonal entries `α` and off-diagonal entries of
//!    opposite signs.
//!
//! So `T` is quasi-upper-triangular: `T[(k+1, k)] ≠ 0` exactly when rows/columns `k, k+1`
//! hold a complex-conjugate eigenvalue pair. `U` is orthogonal. The decomposition is
//! backward stable: `U T Uᵀ = A + E` with `‖E‖ = O(n ε ‖A‖)`.
//!
//! Cost: about `10 n³` flops for the Hessenberg step and `≈ 15 n³` for the QR iteration.
//!
//! Reference: G. H. Golub & C. F. Van Loan, *Matrix Computations*, 4th ed., §7.4–7.5;
//! E. Anderson et al., *LAPACK Users' Guide*, routines DGEHRD, DLAHQR, DLANV2.

use faer::{Mat, MatRef};

/// A real Schur decomposition `A = U T Uᵀ`.
#[derive(Debug, Clone)]
pub(crate) struct RealSchur {
    /// Quasi-upper-triangular factor with standardized 2×2 blocks.
    pub t: Mat<f64>,
    /// Orthogonal factor.
    pub u: Mat<f64>,
}

/// The QR iteration did not converge within `30·max(10, n)` sweeps per eigenvalue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SchurNoConvergence;

/// Computes the real Schur decomposition of the square matrix `a`.
///
/// The caller guarantees that `a` is square with finite entries.
pub(crate) fn real_schur(a: MatRef<'_, f64>) -> Result<RealSchur, SchurNoConvergence> {
    let n = a.nrows();
    let mut t = a.to_owned();
    let mut u = Mat::<f64>::identity(n, n);
    if n <= 1 {
        return Ok(RealSchur { t, u });
    }
    hessenberg_in_place(&mut t, &mut u);
    francis_qr(&mut t, &mut u)?;
    Ok(RealSchur { t, u })
}

/// Householder vector (LAPACK `DLARFG`): for `x = [alpha; tail]`, returns `(beta, tau)`
/// and overwrites `tail` with `v[1..]` such that `(I − τ v vᵀ) x = β e₁`, `v[0] = 1`.
fn householder(alpha: f64, tail: &mut [f64]) -> (f64, f64) {
    let tail_norm = tail.iter().fold(0.0_f64, |acc, &x| acc.hypot(x));
    if tail_norm == 0.0 {
        return (alpha, 0.0);
    }
    let beta = -alpha.hypot(tail_norm).copysign(alpha);
    let tau = (beta - alpha) / beta;
    let scale = 1.0 / (alpha - beta);
    for x in tail.iter_mut() {
        *x *= scale;
    }
    (beta, tau)
}

/// Reduces `h` to upper Hessenberg form in place, accumulating the reflections into `u`.
fn hessenberg_in_place(h: &mut Mat<f64>, u: &mut Mat<f64>) {
    let n = h.nrows();
    let mut v = vec![0.0; n];
    for k in 0..n.saturating_sub(2) {
        let len = n - k - 1;
        v[0] = 1.0;
        for i in 1..len {
            v[i] = h[(k + 1 + i, k)];
        }
        let (beta, tau) = householder(h[(k + 1, k)], &mut v[1..len]);
        if tau == 0.0 {
            continue;
        }
        // H ← P H on rows k+1.., columns k..
        for j in k..n {
            let s: f64 = (0..len).map(|i| v[i] * h[(k + 1 + i, j)]).sum();
            for i in 0..len {
                h[(k + 1 + i, j)] -= tau * s * v[i];
            }
        }
        // H ← H P and U ← U P on columns k+1..
        for m in [&mut *h, &mut *u] {
            for i in 0..n {
                let s: f64 = (0..len).map(|l| m[(i, k + 1 + l)] * v[l]).sum();
                for l in 0..len {
                    m[(i, k + 1 + l)] -= tau * s * v[l];
                }
            }
        }
        h[(k + 1, k)] = beta;
        for i in k + 2..n {
            h[(i, k)] = 0.0;
        }
    }
}

/// Fortran `SIGN(a, b)`: `|a|` with the sign of `b` (`+` for `b = ±0`).
fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 {
        a.abs()
    } else {
        -a.abs()
    }
}

/// Standardized Schur factorization of a real 2×2 matrix (LAPACK `DLANV2`).
///
/// Returns `[a, b, c, d, cs, sn]` with
/// `[[a0, b0], [c0, d0]] = [[cs, −sn], [sn, cs]] · [[a, b], [c, d]] · [[cs, sn], [−sn, cs]]`,
/// where either `c = 0` (real eigenvalues `a`, `d`) or `a = d` and `b c < 0`.
fn standardize_2x2(mut a: f64, mut b: f64, mut c: f64, mut d: f64) -> [f64; 6] {
    const MULTPL: f64 = 4.0;
    let eps = f64::EPSILON;
    // 2^-485: the base power nearest sqrt(safmin / eps), as in DLANV2.
    let safmn2 = 2.0_f64.powi(-485);
    let safmx2 = 1.0 / safmn2;
    let (cs, sn);
    if c == 0.0 {
        cs = 1.0;
        sn = 0.0;
    } else if b == 0.0 {
        // Swap rows and columns.
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && sign(1.0, b) != sign(1.0, c) {
        cs = 1.0;
        sn = 0.0;
    } else {
        let mut temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * sign(1.0, b) * sign(1.0, c);
        let scale = p.abs().max(bcmax);
        let mut z = (p / scale) * p + (bcmax / scale) * bcmis;
        if z >= MULTPL * eps {
            // Real eigenvalues.
            z = p + sign(scale.sqrt() * z.sqrt(), p);
            a = d + z;
            d -= (bcmax / z) * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // Complex or (almost) equal real eigenvalues: make the diagonal equal.
            let mut sigma = b + c;
            for _ in 0..20 {
                let s = temp.abs().max(sigma.abs());
                if s >= safmx2 {
                    sigma *= safmn2;
                    temp *= safmn2;
                } else if s <= safmn2 {
                    sigma *= safmx2;
                    temp *= safmx2;
                } else {
                    break;
                }
            }
            p = 0.5 * temp;
            let tau = sigma.hypot(temp);
            let mut cs1 = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            let mut sn1 = -(p / (tau * cs1)) * sign(1.0, sigma);
            let aa = a * cs1 + b * sn1;
            let bb = -a * sn1 + b * cs1;
            let cc = c * cs1 + d * sn1;
            let dd = -c * sn1 + d * cs1;
            a = aa * cs1 + cc * sn1;
            b = bb * cs1 + dd * sn1;
            c = -aa * sn1 + cc * cs1;
            d = -bb * sn1 + dd * cs1;
            let mid = 0.5 * (a + d);
            a = mid;
            d = mid;
            if c != 0.0 {
                if b != 0.0 {
                    if sign(1.0, b) == sign(1.0, c) {
                        // Real eigenvalues: reduce to upper triangular form.
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        p = sign(sab * sac, c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = mid + p;
                        d = mid - p;
                        b -= c;
                        c = 0.0;
                        let cs2 = sab * tau;
                        let sn2 = sac * tau;
                        let t = cs1 * cs2 - sn1 * sn2;
                        sn1 = cs1 * sn2 + sn1 * cs2;
                        cs1 = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs1;
                    cs1 = -sn1;
                    sn1 = t;
                }
            }
            cs = cs1;
            sn = sn1;
        }
    }
    [a, b, c, d, cs, sn]
}

/// Plane rotation of two columns `(x, y) ← (c x + s y, c y − s x)` (BLAS `DROT`).
fn rotate_cols(
    m: &mut Mat<f64>,
    rows: std::ops::Range<usize>,
    j1: usize,
    j2: usize,
    c: f64,
    s: f64,
) {
    for r in rows {
        let (x, y) = (m[(r, j1)], m[(r, j2)]);
        m[(r, j1)] = c * x + s * y;
        m[(r, j2)] = c * y - s * x;
    }
}

/// Plane rotation of two rows `(x, y) ← (c x + s y, c y − s x)`.
fn rotate_rows(
    m: &mut Mat<f64>,
    cols: std::ops::Range<usize>,
    i1: usize,
    i2: usize,
    c: f64,
    s: f64,
) {
    for j in cols {
        let (x, y) = (m[(i1, j)], m[(i2, j)]);
        m[(i1, j)] = c * x + s * y;
        m[(i2, j)] = c * y - s * x;
    }
}

/// Francis double-shift QR iteration on the upper Hessenberg `h` (full Schur form wanted),
/// accumulating the transformations into `z` (LAPACK `DLAHQR` with `WANTT = WANTZ = true`).
fn francis_qr(h: &mut Mat<f64>, z: &mut Mat<f64>) -> Result<(), SchurNoConvergence> {
    const EXCEPTIONAL_EVERY: usize = 10;
    const DAT1: f64 = 0.75;
    const DAT2: f64 = -0.4375;
    let n = h.nrows();
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let mut kdefl = 0usize;
    // `i` is the last row of the active (not yet deflated) window.
    let mut i = n - 1;
    loop {
        let mut l = 0usize;
        let mut converged = false;
        for _ in 0..=itmax {
            // Look for a single negligible subdiagonal entry.
            let mut k = i;
            while k > l {
                let sub = h[(k, k - 1)].abs();
                if sub <= smlnum {
                    break;
                }
                let mut tst = h[(k - 1, k - 1)].abs() + h[(k, k)].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[(k - 1, k - 2)].abs();
                    }
                    if k + 1 < n {
                        tst += h[(k + 1, k)].abs();
                    }
                }
                if sub <= ulp * tst {
                    let sup = h[(k - 1, k)].abs();
                    let (ab, ba) = (sub.max(sup), sub.min(sup));
                    let dif = (h[(k - 1, k - 1)] - h[(k, k)]).abs();
                    let hkk = h[(k, k)].abs();
                    let (aa, bb) = (hkk.max(dif), hkk.min(dif));
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[(l, l - 1)] = 0.0;
            }
            if l + 1 >= i {
                converged = true;
                break;
            }
            kdefl += 1;

            // Shifts: eigenvalues of the trailing 2×2 block, or exceptional shifts.
            let (mut h11, mut h12, mut h21, mut h22);
            if kdefl % (2 * EXCEPTIONAL_EVERY) == 0 {
                let s = h[(i, i - 1)].abs() + h[(i - 1, i - 2)].abs();
                h11 = DAT1 * s + h[(i, i)];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else if kdefl % EXCEPTIONAL_EVERY == 0 {
                let s = h[(l + 1, l)].abs() + h[(l + 2, l + 1)].abs();
                h11 = DAT1 * s + h[(l, l)];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = h[(i - 1, i - 1)];
                h21 = h[(i, i - 1)];
                h12 = h[(i - 1, i)];
                h22 = h[(i, i)];
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                (rt1r, rt1i, rt2r, rt2i) = (0.0, 0.0, 0.0, 0.0);
            } else {
                h11 /= s;
                h21 /= s;
                h12 /= s;
                h22 /= s;
                let tr = (h11 + h22) / 2.0;
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    // Complex conjugate shifts.
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    // Real shifts: use the one closer to h22 twice.
                    let (r1, r2) = (tr + rtdisc, tr - rtdisc);
                    let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
                        r1
                    } else {
                        r2
                    };
                    rt1r = r * s;
                    rt2r = rt1r;
                    rt1i = 0.0;
                    rt2i = 0.0;
                }
            }

            // Look for two consecutive small subdiagonal entries.
            let mut m = i - 2;
            let mut v = [0.0_f64; 3];
            loop {
                let mut h21s = h[(m + 1, m)];
                let s = (h[(m, m)] - rt2r).abs() + rt2i.abs() + h21s.abs();
                h21s /= s;
                v[0] = h21s * h[(m, m + 1)] + (h[(m, m)] - rt1r) * ((h[(m, m)] - rt2r) / s)
                    - rt1i * (rt2i / s);
                v[1] = h21s * (h[(m, m)] + h[(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                for x in v.iter_mut() {
                    *x /= s;
                }
                if m == l {
                    break;
                }
                let h00 = h[(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h11 = v[0].abs()
                    * (h[(m - 1, m - 1)].abs() + h[(m, m)].abs() + h[(m + 1, m + 1)].abs());
                if h00 <= ulp * h11 {
                    break;
                }
                m -= 1;
            }

            // Double-shift QR sweep (bulge chase) over rows m..=i.
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    for r in 0..nr {
                        v[r] = h[(k + r, k - 1)];
                    }
                }
                let (beta, t1) = householder(v[0], &mut v[1..nr]);
                if k > m {
                    h[(k, k - 1)] = beta;
                    h[(k + 1, k - 1)] = 0.0;
                    if k + 2 <= i {
                        h[(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    // Equivalent to negating H(k, k−1), robust when v underflows.
                    h[(k, k - 1)] *= 1.0 - t1;
                }
                let v2 = v[1];
                let t2 = t1 * v2;
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    for j in k..n {
                        let sum = h[(k, j)] + v2 * h[(k + 1, j)] + v3 * h[(k + 2, j)];
                        h[(k, j)] -= sum * t1;
                        h[(k + 1, j)] -= sum * t2;
                        h[(k + 2, j)] -= sum * t3;
                    }
                    for j in 0..=(k + 3).min(i) {
                        let sum = h[(j, k)] + v2 * h[(j, k + 1)] + v3 * h[(j, k + 2)];
                        h[(j, k)] -= sum * t1;
                        h[(j, k + 1)] -= sum * t2;
                        h[(j, k + 2)] -= sum * t3;
                    }
                    for j in 0..n {
                        let sum = z[(j, k)] + v2 * z[(j, k + 1)] + v3 * z[(j, k + 2)];
                        z[(j, k)] -= sum * t1;
                        z[(j, k + 1)] -= sum * t2;
                        z[(j, k + 2)] -= sum * t3;
                    }
                } else if nr == 2 {
                    for j in k..n {
                        let sum = h[(k, j)] + v2 * h[(k + 1, j)];
                        h[(k, j)] -= sum * t1;
                        h[(k + 1, j)] -= sum * t2;
                    }
                    for j in 0..=i {
                        let sum = h[(j, k)] + v2 * h[(j, k + 1)];
                        h[(j, k)] -= sum * t1;
                        h[(j, k + 1)] -= sum * t2;
                    }
                    for j in 0..n {
                        let sum = z[(j, k)] + v2 * z[(j, k + 1)];
                        z[(j, k)] -= sum * t1;
                        z[(j, k + 1)] -= sum * t2;
                    }
                }
            }
        }
        if !converged {
            return Err(SchurNoConvergence);
        }
        if l + 1 == i {
            // A 2×2 block converged: standardize it and apply the rotation everywhere.
            let [a, b, c, d, cs, sn] =
                standardize_2x2(h[(i - 1, i - 1)], h[(i - 1, i)], h[(i, i - 1)], h[(i, i)]);
            h[(i - 1, i - 1)] = a;
            h[(i - 1, i)] = b;
            h[(i, i - 1)] = c;
            h[(i, i)] = d;
            rotate_rows(h, i + 1..n, i - 1, i, cs, sn);
            rotate_cols(h, 0..i - 1, i - 1, i, cs, sn);
            rotate_cols(z, 0..n, i - 1, i, cs, sn);
        }
        kdefl = 0;
        if l == 0 {
            return Ok(());
        }
        i = l - 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks `U T Uᵀ = A`, `UᵀU = I` and the standardized quasi-triangular structure.
    fn check(a: &Mat<f64>) {
        let n = a.nrows();
        let RealSchur { t, u } = real_schur(a.as_ref()).expect("Schur form converges");
        let eps = f64::EPSILON;
        let scale = a.norm_l2().max(f64::MIN_POSITIVE);
        let recon = &u * &t * u.transpose();
        let err = (&recon - a).norm_l2() / scale;
        assert!(
            err <= 50.0 * n as f64 * eps,
            "reconstruction error {err:e}, n = {n}"
        );
        let orth = (u.transpose() * &u - Mat::<f64>::identity(n, n)).norm_l2();
        assert!(
            orth <= 50.0 * n as f64 * eps,
            "orthogonality error {orth:e}"
        );
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(t[(i, j)], 0.0, "T[{i},{j}] below the subdiagonal");
            }
        }
        let mut k = 0;
        while k + 1 < n {
            if t[(k + 1, k)] != 0.0 {
                assert_eq!(
                    t[(k, k)],
                    t[(k + 1, k + 1)],
                    "2×2 block with unequal diagonal"
                );
                assert!(
                    t[(k, k + 1)] * t[(k + 1, k)] < 0.0,
                    "2×2 block with real eigenvalues"
                );
                if k + 2 < n {
                    assert_eq!(t[(k + 2, k + 1)], 0.0, "adjacent 2×2 blocks overlap");
                }
                k += 2;
            } else {
                k += 1;
            }
        }
    }

    #[test]
    fn random_matrices() {
        let mut rng = crate::rng::SplitMix64(7);
        for n in 0..=30 {
            for _ in 0..3 {
                let a = Mat::from_fn(n, n, |_, _| rng.uniform_in(-1.0, 1.0));
                check(&a);
            }
        }
    }

    #[test]
    fn structured_hard_cases() {
        for n in 1..=12 {
            // Cyclic permutation: all eigenvalues on the unit circle, the classic
            // stall case for unshifted/plain Francis QR.
            check(&Mat::from_fn(n, n, |i, j| {
                f64::from(u8::from((i + 1) % n == j))
            }));
            // Nilpotent Jordan block and its transpose.
            check(&Mat::from_fn(n, n, |i, j| f64::from(u8::from(i + 1 == j))));
            check(&Mat::from_fn(n, n, |i, j| f64::from(u8::from(j + 1 == i))));
            // Zero, identity, skew-symmetric, and symmetric tridiagonal.
            check(&Mat::zeros(n, n));
            check(&Mat::<f64>::identity(n, n));
            check(&Mat::from_fn(n, n, |i, j| (i as f64) - (j as f64)));
            check(&Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
                0 => -2.0,
                1 => 1.0,
                _ => 0.0,
            }));
            // Badly scaled: graded entries over 30 orders of magnitude.
            check(&Mat::from_fn(n, n, |i, j| {
                10f64.powi(i as i32 * 3 - j as i32 * 2)
            }));
        }
    }

    #[test]
    fn standardization_of_2x2() {
        let cases = [
            [1.0, 2.0, 3.0, 4.0],
            [0.0, 1.0, -1.0, 0.0],
            [1.0, 0.0, 5.0, 2.0],
            [3.0, -1.0, 1.0, 3.0],
            [1.0, 1e-20, -1e-20, 1.0],
            [2.0, 4.0, 1.0, 2.0],
        ];
        for [a0, b0, c0, d0] in cases {
            let [a, b, c, d, cs, sn] = standardize_2x2(a0, b0, c0, d0);
            let q = Mat::from_fn(2, 2, |i, j| [[cs, -sn], [sn, cs]][i][j]);
            let t = Mat::from_fn(2, 2, |i, j| [[a, b], [c, d]][i][j]);
            let orig = Mat::from_fn(2, 2, |i, j| [[a0, b0], [c0, d0]][i][j]);
            let err = (&q * &t * q.transpose() - &orig).norm_l2();
            assert!(err <= 1e-15 * orig.norm_l2(), "{err:e}");
            assert!(c == 0.0 || (a == d && b * c < 0.0));
        }
    }
}
