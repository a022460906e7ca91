//! Vertex checks of robust stability over the uncertainty box (docs/model.md §M7).
//!
//! The true closed loop of agent i is `M(w) = Ā_i(w) + B̄_i(w) K_i` with
//! `Ā_i(w), B̄_i(w)` built from `γ° + w` (eq. 26 with the true parameters). `M` is affine
//! in w, so over the box W it ranges over the convex hull of its 2^3 vertex values
//! `M_v`. Every `M_v` being Hurwitz is *necessary* for robust stability, not sufficient
//! (the Hurwitz set is not convex); the common-Lyapunov certificate ([`super::lmi`])
//! closes that gap.

use coreg_design::design::{AgentDesign, Design};
use coreg_design::internal_model::augmented_plant;
use coreg_design::linalg::{eigenvalues, Complex, EigenError};
use coreg_design::scenario::UncertaintyBox;
use faer::Mat;

/// `Ā(w) + B̄(w) K` for one agent at the deviation `w = (Δγ1, Δγ2, Δγ3)`.
pub fn closed_loop_at(design: &Design, agent: &AgentDesign, w: [f64; 3]) -> Mat<f64> {
    let (a, b) = augmented_plant(
        design.dimension,
        design.order,
        agent.nominal.perturbed(w),
        &design.internal_model,
    );
    &a + &b * &agent.gain
}

/// The closed-loop matrices at the 8 vertices of `box_`, in [`UncertaintyBox::vertices`] order.
pub fn vertex_closed_loops(
    design: &Design,
    agent: &AgentDesign,
    box_: &UncertaintyBox,
) -> Vec<Mat<f64>> {
    box_.vertices()
        .iter()
        .map(|&w| closed_loop_at(design, agent, w))
        .collect()
}

/// Spectrum at one vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct VertexSpectrum {
    /// The deviation w at this vertex.
    pub w: [f64; 3],
    /// Eigenvalues of `M_v`, sorted.
    pub eigenvalues: Vec<Complex>,
    /// `max Re λ(M_v)`.
    pub spectral_abscissa: f64,
}

/// Vertex spectra of one agent.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentVertices {
    /// Agent number, 1-based.
    pub agent: usize,
    /// The 8 vertices.
    pub vertices: Vec<VertexSpectrum>,
    /// Index (into `vertices`) of the vertex with the largest spectral abscissa.
    pub worst: usize,
}

impl AgentVertices {
    /// The worst vertex.
    pub fn worst_vertex(&self) -> &VertexSpectrum {
        &self.vertices[self.worst]
    }

    /// Whether all 8 vertex matrices are Hurwitz.
    pub fn all_hurwitz(&self) -> bool {
        self.worst_vertex().spectral_abscissa < 0.0
    }
}

/// Vertex spectra of one agent over `s·W_i` (its own box, scaled about w = 0).
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn agent_vertices(
    design: &Design,
    agent: &AgentDesign,
    scale: f64,
) -> Result<AgentVertices, EigenError> {
    let box_ = agent.uncertainty.scaled(scale);
    let mut vertices = Vec::with_capacity(8);
    for (w, m) in box_
        .vertices()
        .into_iter()
        .zip(vertex_closed_loops(design, agent, &box_))
    {
        let ev = eigenvalues(m.as_ref())?;
        let alpha = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        vertices.push(VertexSpectrum {
            w,
            eigenvalues: ev,
            spectral_abscissa: alpha,
        });
    }
    let worst = (0..vertices.len())
        .max_by(|&a, &b| {
            vertices[a]
                .spectral_abscissa
                .total_cmp(&vertices[b].spectral_abscissa)
        })
        .unwrap_or(0);
    Ok(AgentVertices {
        agent: agent.agent,
        vertices,
        worst,
    })
}

/// Largest scale `s ≤ s_max` such that every vertex of `t·W` is Hurwitz for all `t ≤ s`.
///
/// The vertex abscissa need not be monotone in s, so a uniform scan of `grid` steps
/// finds the first failing scale, and bisection (to relative `tolerance`) refines the
/// boundary between the last passing and first failing scan point. Returns `s_max` if
/// nothing fails on the scan, and 0 if the nominal point itself is not Hurwitz.
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn largest_hurwitz_scale(
    design: &Design,
    agent: &AgentDesign,
    s_max: f64,
    grid: usize,
    tolerance: f64,
) -> Result<f64, EigenError> {
    let ok = |s: f64| -> Result<bool, EigenError> {
        Ok(agent_vertices(design, agent, s)?.all_hurwitz())
    };
    if !ok(0.0)? {
        return Ok(0.0);
    }
    let grid = grid.max(1);
    let mut lo = 0.0;
    let mut hi = None;
    for k in 1..=grid {
        let s = s_max * k as f64 / grid as f64;
        if ok(s)? {
            lo = s;
        } else {
            hi = Some(s);
            break;
        }
    }
    let Some(mut hi) = hi else {
        return Ok(s_max);
    };
    while hi - lo > tolerance * hi.max(f64::MIN_POSITIVE) {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}
