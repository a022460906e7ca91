//! A small linear matrix inequality program and its Clarabel encoding.
//!
//! A program has real variables `x ∈ ℝᵈ`, a linear objective `cᵀx` to minimize and
//! blocks `F_b(x) = F_b0 + Σᵢ xᵢ F_bi ⪰ 0`, each an affine symmetric matrix function of
//! x given as a closure. The coefficient matrices are found by evaluating the closure at
//! 0 and at every unit vector (`F_bi = F_b(eᵢ) − F_b(0)`), so a block is written the way
//! the mathematics reads (`A Y + Y Aᵀ + B Z + Zᵀ Bᵀ`) and never assembled by hand.
//!
//! **Encoding** (the lifted form of `crate::lmi`): one slack vector `s_b` per block,
//! tied to x by `s_b − Σᵢ xᵢ svec(F_bi) = svec(F_b0)` (a zero cone), and each PSD cone
//! acting on its own slack. Clarabel's PSD cone takes the scaled upper triangle
//! (off-diagonal entries × √2), column by column. A block of size 1 is a nonnegativity
//! constraint.
//!
//! [`LmiProgram::residual`] evaluates every block at a point in f64 directly from its
//! closure (not from the encoding), the check every solution is put to.

use crate::sdp::{solve_with_clarabel, SdpStatus, SolverTrace};
use coreg_lapack::clarabel::algebra::CscMatrix;
use coreg_lapack::clarabel::solver::SupportedConeT;
use faer::{Mat, Side};

/// `x ↦ F(x)`: an affine symmetric matrix function of the variables.
pub(crate) type AffineMatrix<'a> = Box<dyn Fn(&[f64]) -> Mat<f64> + 'a>;

/// One block `F(x) ⪰ 0`.
pub(crate) struct Block<'a> {
    /// Size of F.
    pub size: usize,
    /// `x ↦ F(x)`, affine in x, symmetric.
    pub f: AffineMatrix<'a>,
}

/// Minimize `cᵀx` subject to every block.
pub(crate) struct LmiProgram<'a> {
    /// Number of variables d.
    pub variables: usize,
    /// The objective c (length d).
    pub objective: Vec<f64>,
    /// The blocks.
    pub blocks: Vec<Block<'a>>,
}

/// Column-major upper-triangle index of entry (i, j), i ≤ j.
pub(crate) fn tri_index(i: usize, j: usize) -> usize {
    j * (j + 1) / 2 + i
}

/// The scaled upper-triangle vectorization Clarabel's PSD cone uses.
fn svec(m: &Mat<f64>) -> Vec<f64> {
    let k = m.nrows();
    let mut out = vec![0.0; k * (k + 1) / 2];
    for j in 0..k {
        for i in 0..=j {
            let scale = if i == j {
                1.0
            } else {
                std::f64::consts::SQRT_2
            };
            out[tri_index(i, j)] = scale * 0.5 * (m[(i, j)] + m[(j, i)]);
        }
    }
    out
}

/// How one solve ended: the status and the variables (empty if it could not start).
pub(crate) struct ProgramSolution {
    pub status: SdpStatus,
    pub x: Vec<f64>,
}

impl LmiProgram<'_> {
    /// Solves the program with Clarabel.
    pub fn solve(&self, label: &str, trace: Option<&SolverTrace>) -> ProgramSolution {
        let d = self.variables;
        let zero = vec![0.0; d];
        // Per block: svec of F(0) and of each coefficient F(eᵢ) − F(0).
        let mut constants = Vec::with_capacity(self.blocks.len());
        let mut coefficients: Vec<Vec<(usize, f64)>> = vec![Vec::new(); d];
        let mut row = 0;
        let mut unit = zero.clone();
        for block in &self.blocks {
            let f0 = (block.f)(&zero);
            let c0 = svec(&f0);
            for (i, column) in coefficients.iter_mut().enumerate() {
                unit[i] = 1.0;
                let fi = (block.f)(&unit);
                unit[i] = 0.0;
                let ci = svec(&fi);
                for (t, (&a, &b)) in ci.iter().zip(&c0).enumerate() {
                    let v = a - b;
                    if v != 0.0 {
                        // s − Σ xᵢ svec(Fᵢ) = svec(F0): A has −svec(Fᵢ) in x's columns.
                        column.push((row + t, -v));
                    }
                }
            }
            row += c0.len();
            constants.push(c0);
        }
        let zero_rows = row;
        let slacks = zero_rows;
        let nvars = d + slacks;
        let nrows = 2 * zero_rows;
        let mut colptr = Vec::with_capacity(nvars + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for column in &coefficients {
            for &(r, v) in column {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        // Slack t: +1 in its zero-cone row, −1 in its PSD-cone row (s_psd = s_b).
        for t in 0..slacks {
            rowval.push(t);
            nzval.push(1.0);
            rowval.push(zero_rows + t);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(nrows, nvars, colptr, rowval, nzval);
        let mut b = Vec::with_capacity(nrows);
        for c0 in &constants {
            b.extend_from_slice(c0);
        }
        b.resize(nrows, 0.0);
        let mut q = self.objective.clone();
        q.resize(nvars, 0.0);
        let p = CscMatrix::<f64>::zeros((nvars, nvars));
        let mut cones: Vec<SupportedConeT<f64>> = vec![SupportedConeT::ZeroConeT(zero_rows)];
        cones.extend(self.blocks.iter().map(|block| {
            if block.size == 1 {
                SupportedConeT::NonnegativeConeT(1)
            } else {
                SupportedConeT::PSDTriangleConeT(block.size)
            }
        }));
        let blocks = self.blocks.len();
        let (status, x) = solve_with_clarabel(
            (&p, &q, &a, &b),
            &cones,
            d,
            || format!("{label} ({d} variables, {blocks} blocks)"),
            trace,
        );
        ProgramSolution { status, x }
    }

    /// The smallest eigenvalue of every block at `x`, from the blocks' closures in f64
    /// (`None` where faer's symmetric eigensolver fails).
    pub fn residual(&self, x: &[f64]) -> Vec<Option<f64>> {
        self.blocks
            .iter()
            .map(|block| {
                let f = (block.f)(x);
                let sym =
                    Mat::from_fn(block.size, block.size, |i, j| 0.5 * (f[(i, j)] + f[(j, i)]));
                sym.self_adjoint_eigenvalues(Side::Lower)
                    .ok()
                    .map(|e| e.into_iter().fold(f64::INFINITY, f64::min))
            })
            .collect()
    }
}
