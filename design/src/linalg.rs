//! Small dense linear-algebra helpers shared by the design modules, on top of faer.
//!
//! Everything here is a thin, documented wrapper: Kronecker products, identity blocks,
//! eigenvalues with a typed error, the spectral abscissa, and conversion of matrices to
//! arrays of rows for JSON output. Matrices are `faer::Mat<f64>` throughout the crate.

use faer::{c64, Mat, MatRef};

/// A complex number (re, im) as used for eigenvalues and poles.
pub type Complex = c64;

/// Failure of an eigenvalue computation (faer's QR iteration did not converge).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("eigenvalue iteration did not converge for a {dim}×{dim} matrix")]
pub struct EigenError {
    /// Dimension of the matrix whose eigenvalues were requested.
    pub dim: usize,
}

/// The symmetric part `(A + Aᵀ)/2` of a square matrix: what every solver here applies
/// to a matrix that is symmetric in exact arithmetic (Lyapunov and Riccati iterates, the
/// LMI blocks) to remove the rounding-level asymmetry. (Entry by entry
/// `0.5 · (a_ij + a_ji)`, so the result is exactly symmetric.)
pub fn symmetric_part(a: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// Kronecker product `a ⊗ b`.
pub fn kron(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let (ar, ac) = (a.nrows(), a.ncols());
    let (br, bc) = (b.nrows(), b.ncols());
    Mat::from_fn(ar * br, ac * bc, |i, j| {
        a[(i / br, j / bc)] * b[(i % br, j % bc)]
    })
}

/// `I_k ⊗ b`: `k` copies of `b` on the block diagonal.
pub fn block_diag_repeat(k: usize, b: MatRef<'_, f64>) -> Mat<f64> {
    kron(Mat::<f64>::identity(k, k).as_ref(), b)
}

/// Eigenvalues of a general real square matrix, sorted by (real part, imaginary part).
///
/// # Errors
/// [`EigenError`] if faer's Schur iteration does not converge.
pub fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<Complex>, EigenError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut ev = a
        .to_owned()
        .eigenvalues()
        .map_err(|_| EigenError { dim: n })?;
    sort_complex(&mut ev);
    Ok(ev)
}

/// `cond₂(V)` of the eigenvector matrix of a general real square matrix, its columns
/// scaled to unit norm (the sensitivity of the eigenvalues to perturbations, Bauer–Fike);
/// ∞ for a defective (numerically) matrix.
///
/// # Errors
/// [`EigenError`] if faer's eigendecomposition or the SVD of V does not converge.
pub fn eigenvector_condition(a: MatRef<'_, f64>) -> Result<f64, EigenError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(1.0);
    }
    let evd = a.to_owned().eigen().map_err(|_| EigenError { dim: n })?;
    let u = evd.U();
    let scaled = Mat::<c64>::from_fn(n, n, |i, j| {
        let norm = (0..n).map(|r| u[(r, j)].norm_sqr()).sum::<f64>().sqrt();
        u[(i, j)] / norm
    });
    let s = scaled
        .singular_values()
        .map_err(|_| EigenError { dim: n })?;
    let (largest, smallest) = (s[0], s[n - 1]);
    Ok(if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    })
}

/// Sorts complex numbers by real part, then imaginary part (total order on finite values).
pub fn sort_complex(v: &mut [Complex]) {
    v.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
}

/// Spectral abscissa `max Re λ(a)`; `-inf` for an empty matrix.
///
/// # Errors
/// [`EigenError`] if the eigenvalue iteration does not converge.
pub fn spectral_abscissa(a: MatRef<'_, f64>) -> Result<f64, EigenError> {
    Ok(eigenvalues(a)?
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Frobenius norm.
pub fn norm_fro(a: MatRef<'_, f64>) -> f64 {
    a.norm_l2()
}

/// The matrix as an array of rows (the JSON layout used by every coreg output).
pub fn to_rows(a: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)]).collect())
        .collect()
}

/// Builds a matrix from an array of rows. Returns `None` if the rows are ragged.
pub fn from_rows(rows: &[Vec<f64>]) -> Option<Mat<f64>> {
    let nr = rows.len();
    let nc = rows.first().map_or(0, Vec::len);
    if rows.iter().any(|r| r.len() != nc) {
        return None;
    }
    Some(Mat::from_fn(nr, nc, |i, j| rows[i][j]))
}

/// Matrix exponential `e^a` (nalgebra's scaling-and-squaring Padé approximant, Higham 2005).
pub fn expm(a: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    let na = nalgebra::DMatrix::from_fn(n, n, |i, j| a[(i, j)]);
    let e = na.exp();
    Mat::from_fn(n, n, |i, j| e[(i, j)])
}

/// Spectral radius `max |λ(a)|`; 0 for an empty matrix.
///
/// # Errors
/// [`EigenError`] if the eigenvalue iteration does not converge.
pub fn spectral_radius(a: MatRef<'_, f64>) -> Result<f64, EigenError> {
    Ok(eigenvalues(a)?.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [[1, 1], [0, 2]] has unit eigenvectors e₁ and (1, 1)/√2: VᵀV = [[1, c], [c, 1]]
    /// with c = 1/√2, so cond(V) = √((1 + c)/(1 − c)) = 1 + √2; a symmetric matrix has
    /// orthonormal eigenvectors, cond 1.
    #[test]
    fn eigenvector_conditions_match_the_closed_forms() {
        let a = Mat::from_fn(2, 2, |i, j| [[1.0, 1.0], [0.0, 2.0]][i][j]);
        let c = eigenvector_condition(a.as_ref()).unwrap();
        assert!((c - (1.0 + 2f64.sqrt())).abs() < 1e-12, "{c}");
        let mut rng = crate::rng::SplitMix64(7);
        let b = Mat::from_fn(6, 6, |_, _| rng.normal());
        let sym = symmetric_part(b.as_ref());
        let c = eigenvector_condition(sym.as_ref()).unwrap();
        assert!((c - 1.0).abs() < 1e-10, "{c}");
    }

    #[test]
    fn the_symmetric_part_is_symmetric_and_keeps_the_quadratic_form() {
        let mut rng = crate::rng::SplitMix64(1477);
        let a = Mat::from_fn(5, 5, |_, _| rng.normal());
        let s = symmetric_part(a.as_ref());
        for i in 0..5 {
            for j in 0..5 {
                assert_eq!(s[(i, j)], s[(j, i)], "exactly symmetric");
                assert_eq!(s[(i, j)], 0.5 * (a[(i, j)] + a[(j, i)]));
            }
        }
        // xᵀ S x = xᵀ A x (the skew part contributes nothing), to rounding.
        let x = Mat::from_fn(5, 1, |_, _| rng.normal());
        let form = |m: &Mat<f64>| (x.transpose() * m * &x)[(0, 0)];
        let scale = (x.transpose() * &x)[(0, 0)] * norm_fro(a.as_ref());
        assert!((form(&s) - form(&a)).abs() <= 32.0 * f64::EPSILON * scale);
    }

    #[test]
    fn kron_matches_definition() {
        let a = Mat::from_fn(2, 3, |i, j| (i * 3 + j) as f64 + 1.0);
        let b = Mat::from_fn(3, 2, |i, j| (i as f64) - 2.0 * (j as f64));
        let k = kron(a.as_ref(), b.as_ref());
        assert_eq!((k.nrows(), k.ncols()), (6, 6));
        for i in 0..6 {
            for j in 0..6 {
                assert_eq!(k[(i, j)], a[(i / 3, j / 2)] * b[(i % 3, j % 2)]);
            }
        }
    }

    #[test]
    fn eigenvalues_of_rotation_are_conjugate_pair() {
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => -2.0,
            (1, 0) => 2.0,
            _ => -1.0,
        });
        let ev = eigenvalues(a.as_ref()).unwrap();
        assert!((ev[0].re + 1.0).abs() < 1e-14 && (ev[0].im + 2.0).abs() < 1e-14);
        assert!((ev[1].re + 1.0).abs() < 1e-14 && (ev[1].im - 2.0).abs() < 1e-14);
        assert!((spectral_abscissa(a.as_ref()).unwrap() + 1.0).abs() < 1e-14);
    }

    #[test]
    fn expm_of_nilpotent_shift_is_taylor_polynomial() {
        let t = 0.7;
        let a = Mat::from_fn(3, 3, |i, j| if j == i + 1 { t } else { 0.0 });
        let e = expm(a.as_ref());
        let want = [[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((e[(i, j)] - want[i][j]).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn rows_round_trip() {
        let a = Mat::from_fn(3, 2, |i, j| (i as f64) * 0.1 - j as f64);
        let b = from_rows(&to_rows(a.as_ref())).unwrap();
        assert_eq!(a, b);
        assert!(from_rows(&[vec![1.0], vec![1.0, 2.0]]).is_none());
    }
}
