//! The exact discrete closed loop under periodic sampling (necessary side).
//!
//! Between samples `X' = F X + H X_k`, so one period of length h maps
//! `X_k ↦ Γ(w, h) X_k` with `Γ = e^{Fh} + (∫_0^h e^{Fs} ds) H`, the top blocks of
//! `exp([[F, H], [0, 0]] h)` (Van Loan). Periodic sampling at h is one admissible
//! sampling sequence, so `ρ(Γ(w, h)) < 1` at every w ∈ W is *necessary* for any
//! certificate at h, and a decay rate α certified for intervals ≤ h must satisfy
//! `α ≤ −ln ρ(Γ(w, h')) / h'` for every h' ≤ h.

use super::SampledOptions;
use coreg_design::design::{AgentDesign, Design};
use coreg_design::internal_model::augmented_plant;
use coreg_design::linalg::{expm, spectral_radius, EigenError};
use coreg_design::rng::SplitMix64;
use coreg_design::scenario::UncertaintyBox;
use faer::Mat;

/// `(F(w), H(w))` of the sampled loop `X' = F X + H X_k` at the deviation w.
///
/// With `(Ā(w), B̄(w))` from [`augmented_plant`] (`Ā = [[A, 0], [𝒢2 C, 𝒢1]]`),
/// `F = [[A, 0], [0, 𝒢1]]` (the parts acting on the current state) and
/// `H = B̄ K + [[0, 0], [𝒢2 C, 0]]` (the held control and the held error of the exact
/// ZOH internal-model update), so `F + H = Ā(w) + B̄(w) K`.
pub fn loop_matrices(design: &Design, agent: &AgentDesign, w: [f64; 3]) -> (Mat<f64>, Mat<f64>) {
    let (a, b) = augmented_plant(
        design.dimension,
        design.order,
        agent.nominal.perturbed(w),
        &design.internal_model,
    );
    let nx = 2 * design.dimension;
    let s = a.nrows();
    let lower_left = |i: usize, j: usize| i >= nx && j < nx;
    let f = Mat::from_fn(s, s, |i, j| if lower_left(i, j) { 0.0 } else { a[(i, j)] });
    let bk = &b * &agent.gain;
    let h = Mat::from_fn(s, s, |i, j| {
        bk[(i, j)] + if lower_left(i, j) { a[(i, j)] } else { 0.0 }
    });
    (f, h)
}

/// `exp([[F, H], [0, 0]] t)`, the 2s × 2s block exponential whose top blocks are
/// `e^{Ft}` and `(∫_0^t e^{Fs} ds) H`.
pub(super) fn block_exponential(f: &Mat<f64>, h: &Mat<f64>, t: f64) -> Mat<f64> {
    let s = f.nrows();
    let big = Mat::from_fn(2 * s, 2 * s, |i, j| match (i < s, j < s) {
        (true, true) => f[(i, j)] * t,
        (true, false) => h[(i, j - s)] * t,
        _ => 0.0,
    });
    expm(big.as_ref())
}

/// `Γ` from a block exponential: top-left plus top-right block.
pub(super) fn map_from_block(e: &Mat<f64>) -> Mat<f64> {
    let s = e.nrows() / 2;
    Mat::from_fn(s, s, |i, j| e[(i, j)] + e[(i, j + s)])
}

/// `Γ(F, H, h) = e^{Fh} + (∫_0^h e^{Fs} ds) H` for given loop matrices.
pub fn discrete_map_of(f: &Mat<f64>, h: &Mat<f64>, sample_time: f64) -> Mat<f64> {
    map_from_block(&block_exponential(f, h, sample_time))
}

/// The exact one-step map `Γ(w, h)` of agent `agent` at deviation w for periodic
/// sampling with period `h` (no validation: `h` should be finite and ≥ 0).
pub fn exact_discrete_map(design: &Design, agent: &AgentDesign, w: [f64; 3], h: f64) -> Mat<f64> {
    let (f, hm) = loop_matrices(design, agent, w);
    discrete_map_of(&f, &hm, h)
}

/// The checked points of W: its 8 vertices, then `samples` seeded uniform points.
pub(super) fn check_points(box_: &UncertaintyBox, samples: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut pts: Vec<[f64; 3]> = box_.vertices().to_vec();
    let iv = box_.intervals();
    let mut rng = SplitMix64(seed);
    for _ in 0..samples {
        pts.push(std::array::from_fn(|j| {
            iv[j].lo + rng.uniform() * (iv[j].hi - iv[j].lo)
        }));
    }
    pts
}

/// The spectral radius of Γ over the checked points at one sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct NecessaryCheck {
    /// The sample time h checked, seconds.
    pub sample_time: f64,
    /// `max ρ(Γ(w, h))` over the checked points.
    pub worst_spectral_radius: f64,
    /// The w attaining it.
    pub worst_w: [f64; 3],
    /// Whether the worst point is a vertex of W.
    pub worst_is_vertex: bool,
    /// Points checked (8 vertices + the random samples).
    pub points_checked: usize,
    /// The discrete decay rate the worst point allows, `−ln ρ / h` (1/s); negative if
    /// some point is not Schur stable.
    pub rate_per_second: f64,
}

impl NecessaryCheck {
    /// Whether every checked point is Schur stable (`ρ < 1`).
    pub fn all_schur(&self) -> bool {
        self.worst_spectral_radius < 1.0
    }
}

/// Spectral radius of Γ at the 8 vertices and `opts.samples` seeded random points of W.
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn necessary_check(
    design: &Design,
    agent: &AgentDesign,
    h: f64,
    opts: &SampledOptions,
) -> Result<NecessaryCheck, EigenError> {
    let pts = check_points(&agent.uncertainty, opts.samples, opts.seed);
    let mut worst = (f64::NEG_INFINITY, [0.0; 3], 0usize);
    for (k, &w) in pts.iter().enumerate() {
        let rho = spectral_radius(exact_discrete_map(design, agent, w, h).as_ref())?;
        if rho > worst.0 || !rho.is_finite() {
            worst = (if rho.is_finite() { rho } else { f64::INFINITY }, w, k);
        }
    }
    Ok(NecessaryCheck {
        sample_time: h,
        worst_spectral_radius: worst.0,
        worst_w: worst.1,
        worst_is_vertex: worst.2 < 8,
        points_checked: pts.len(),
        rate_per_second: -worst.0.ln() / h,
    })
}

/// Largest h on the scan grid + bisection with every point of `pts` Schur stable.
///
/// The scan uses `opts.h_grid` steps of `Δ = opts.max_sample_time / h_grid`; the block
/// exponential at Δ is computed once per point and its powers give the grid exactly
/// (semigroup property). Each point is scanned only up to the first failing grid point
/// found so far. The bracket (last passing, first failing grid point) is then bisected
/// to relative `opts.h_tolerance`, every point checked at each midpoint (the witness
/// that failed first). Returns `max_sample_time` if no grid point fails. The bound is
/// the first failure the scan sees: a loop that is Schur again later (an oscillatory loop
/// sampled near its period) keeps the first edge, but a failing window narrower than Δ
/// between two passing grid points is not seen.
pub(super) fn schur_bound(
    loops: &[(Mat<f64>, Mat<f64>)],
    opts: &SampledOptions,
) -> Result<f64, EigenError> {
    let grid = opts.h_grid.max(1);
    let dt = opts.max_sample_time / grid as f64;
    let mut first_fail = grid + 1;
    let mut witness = 0usize;
    for (k, (f, hm)) in loops.iter().enumerate() {
        let step = block_exponential(f, hm, dt);
        let mut power = step.clone();
        let limit = first_fail;
        for j in 1..limit {
            if j > 1 {
                power = &power * &step;
            }
            let rho = spectral_radius(map_from_block(&power).as_ref())?;
            if rho >= 1.0 || rho.is_nan() {
                first_fail = j;
                witness = k;
                break;
            }
        }
    }
    if first_fail > grid {
        return Ok(opts.max_sample_time);
    }
    let mut lo = (first_fail - 1) as f64 * dt;
    let mut hi = first_fail as f64 * dt;
    let schur_at = |t: f64, k: usize| -> Result<bool, EigenError> {
        let (f, hm) = &loops[k];
        Ok(spectral_radius(discrete_map_of(f, hm, t).as_ref())? < 1.0)
    };
    while hi - lo > opts.h_tolerance * hi {
        let mid = 0.5 * (lo + hi);
        let mut ok = schur_at(mid, witness)?;
        if ok {
            for k in 0..loops.len() {
                if k != witness && !schur_at(mid, k)? {
                    ok = false;
                    witness = k;
                    break;
                }
            }
        }
        if ok {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// The necessary sample-time bound h_nec: the largest h such that Γ is Schur stable at
/// every checked point (8 vertices + `opts.samples` seeded points) for every h' ≤ h on
/// the scan grid, refined by bisection of the first crossing (ρ need not be monotone
/// in h, hence the scan). No certificate can exist beyond it. Returns 0 when the loop
/// is unstable already at the first bisection point near 0 (e.g. F + H not Hurwitz).
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn necessary_sample_time_bound(
    design: &Design,
    agent: &AgentDesign,
    opts: &SampledOptions,
) -> Result<f64, EigenError> {
    let loops: Vec<_> = check_points(&agent.uncertainty, opts.samples, opts.seed)
        .into_iter()
        .map(|w| loop_matrices(design, agent, w))
        .collect();
    schur_bound(&loops, opts)
}

/// [`necessary_sample_time_bound`] on the 8 vertices only (cheap; an upper bound on it).
pub(super) fn vertex_sample_time_bound(
    design: &Design,
    agent: &AgentDesign,
    opts: &SampledOptions,
) -> Result<f64, EigenError> {
    let loops: Vec<_> = agent
        .uncertainty
        .vertices()
        .into_iter()
        .map(|w| loop_matrices(design, agent, w))
        .collect();
    schur_bound(&loops, opts)
}
