//! Sampled-data certification of one agent's loop: the exact discrete closed loop
//! (necessary side) and a robust input-delay LMI (sufficient side).
//!
//! # The loop
//! The generated controller samples at `t_k`, holds `u_k = K1 col(p_k, v_k) + K2 z_k`
//! (zero-order hold) and updates the internal model by the exact ZOH of
//! `z' = 𝒢1 z + 𝒢2 ê` with ê held. With `X = col(x, z)` (s = n(m+3) states)
//!
//! ```text
//! X'(t) = F(w) X(t) + H(w) X(t_k),  t ∈ [t_k, t_{k+1}),  t_{k+1} − t_k ≤ h,
//! F = [[A(w), 0], [0, 𝒢1]],  H = [[B(w)K1, B(w)K2], [𝒢2 C, 0]],  F + H = Ā(w) + B̄(w)K,
//! ```
//!
//! both affine in w ∈ W ([`loop_matrices`]). (The controller uses the estimate ζ_k for
//! p_k; the estimation error is an exogenous, separately certified input, so the
//! autonomous loop is what is certified here.)
//!
//! # Necessary side ([`necessary`])
//! Periodic sampling at h maps `X_k ↦ Γ(w, h) X_k`, `Γ = e^{Fh} + (∫_0^h e^{Fs}ds) H`.
//! `ρ(Γ) < 1` at every w is necessary; it is checked at the 8 vertices and
//! [`SampledOptions::samples`] seeded random points. `h_nec` is the largest h on a
//! scan + bisection with every checked point Schur stable, and `−ln ρ / h` the discrete
//! decay rate per second that periodic sampling allows.
//!
//! # Sufficient side: an input-delay / Lyapunov–Krasovskii LMI
//! A variant of E. Fridman, "A refined input delay approach to sampled-data control",
//! *Automatica* 46 (2010) 421–427 (Ẋ eliminated instead of the descriptor form, one
//! free-weighting matrix). With τ = t − t_k ∈ [0, h), `X_k = X(t_k)`,
//!
//! ```text
//! V(t) = XᵀPX + (h − τ) ∫_{t_k}^t ẊᵀUẊ ds + (h − τ)(X − X_k)ᵀY(X − X_k),  P, U ≻ 0, Y ⪰ 0.
//! ```
//!
//! V ≥ XᵀPX; just before `t_{k+1}` the two extra terms are ≥ 0 (h − τ ≥ 0 because every
//! interval is ≤ h) and just after they vanish, so V does not increase across samples
//! and it suffices that V̇ < 0 between them. With `ν = col(X, X_k)`, `J1 = [I 0]`,
//! `E = [I −I]` (so X = J1ν, X − X_k = Eν), `A_ν = [F H]` (so Ẋ = A_ν ν):
//!
//! ```text
//! V̇ = 2XᵀPẊ − ∫ẊᵀUẊ + (h − τ)ẊᵀUẊ − (X − X_k)ᵀY(X − X_k) + 2(h − τ)(X − X_k)ᵀYẊ,
//! ```
//!
//! and for any N ∈ R^{2s×s}, from `∫_{t_k}^t |U^{1/2}Ẋ + U^{-1/2}Nᵀν|² ds ≥ 0` with
//! `∫Ẋ = Eν`: `−∫ẊᵀUẊ ≤ 2νᵀNEν + τ νᵀNU⁻¹Nᵀν`. Hence `V̇ ≤ νᵀΩ(τ)ν` with
//!
//! ```text
//! Ω(τ) = Ω0 + (h − τ) Ω1 + τ N U⁻¹ Nᵀ,
//! Ω0 = He(J1ᵀ P A_ν) + He(N E) − EᵀYE,     Ω1 = A_νᵀ U A_ν + He(EᵀY A_ν),
//! ```
//!
//! affine in τ, so `Ω(0) ≺ 0` and `Ω(h) ≺ 0` suffice. By Schur complements (scaled by
//! √h, a congruence) these are the LMIs, affine in (F, H) and hence in w,
//!
//! ```text
//! L0 = [[Ω0 + h He(EᵀY A_ν), √h A_νᵀU], [√h U A_ν, −U]] ≺ 0,
//! Lh = [[Ω0,                 √h N    ], [√h Nᵀ,    −U]] ≺ 0,
//! ```
//!
//! of size 3s, imposed at every vertex with common P, U, Y, N: they then hold on all of
//! W, proving exponential stability for every w ∈ W and every sampling sequence with
//! intervals ≤ h (variable sampling included).
//!
//! **Decay rate α.** `X̃ = e^{αt}X` satisfies `X̃' = (F + αI)X̃ + θ(t) H X̃(t_k)` with
//! `θ = e^{ατ} ∈ [1, e^{αh}]`. The argument above goes through pointwise in t with
//! `A_ν = [F + αI, θ(t)H]`. L0 and Lh are affine in θ for fixed w and affine in w for
//! fixed θ (multi-affine), so imposing them at `(F(w_v) + αI, θH(w_v))` for every vertex
//! and θ ∈ {1, e^{αh}} gives `Ω(0, θ), Ω(h, θ) ≺ 0` on the whole box × interval, and then
//! `Ω(τ, θ(τ)) ≺ 0` by affinity in τ. V(X̃) non-increasing gives `|X(t)| ≤ c e^{−αt}`.
//!
//! **Solving and strictness.** The LMIs are posed in balanced coordinates ([`sdp`]:
//! `X = T X̃` from [`Balancing::from_vertex_mean`], a congruence) with `P̃ ⪰ I` and
//! `−L_c ⪰ εI`. They are solved by a dense barrier method specialised to this structure
//! (`barrier`: rank-2 pieces over a Gram matrix give the Newton Hessian without any
//! per-variable matrix product); Clarabel's SDP interior point, through
//! `coreg_lapack::clarabel` with the same encoding as [`super::lmi`], is the optional
//! fallback for small blocks ([`SampledOptions::clarabel_max_states`]): measured, it
//! took 25–30 s for one 6-state block and did not finish one 12-state (paper) solve in
//! 15 minutes, against ≈ 0.1 s and ≈ 0.7 s for the barrier method. Every solution,
//! whichever solver produced it, is mapped back and re-verified in f64 in the original
//! coordinates ([`sdp::verify_variables`]: every cone rebuilt by matrix products, faer's
//! symmetric eigenvalues, a rounding allowance of `64 ε_mach ‖L‖_F`): a solver answer that
//! fails this check is [`SampledLmiOutcome::CheckFailed`], never a certificate. The
//! barrier's "infeasible" ([`SdpStatus::BarrierInfeasible`], a duality bound within its
//! normalising bounds) only steers the searches: it can make h_max or the rate
//! conservative, never certify anything false.
//!
//! **Monotonicity in h.** If (P, U, Y, N) satisfy the LMIs at h, they satisfy them at
//! every h' < h: Lh gives `Ω0 ≺ −hNU⁻¹Nᵀ ⪯ 0`, so `Ω0 + h'Ω1` is a convex combination of
//! `Ω0 ≺ 0` and `Ω0 + hΩ1 ≺ 0`, and `Ω0 + h'NU⁻¹Nᵀ ⪯ Ω0 + hNU⁻¹Nᵀ`; the θ interval
//! `[1, e^{αh'}]` shrinks as well. So feasibility is monotone in h and the h search is a
//! plain bisection; after every certified solve the same variables are stretched to the
//! largest h they still verify (eigenvalue checks only). Monotonicity in α is not
//! claimed; the α search is a bisection whose every reported value is verified.
//!
//! **Structure.** When F and H decouple (per-axis gains), the state splits into
//! independent blocks; the LMI of each block is solved separately (exact: the block
//! compressions of any full solution solve the block LMIs) and the block-diagonal
//! assembly is verified on the full loop. A vertex with `ρ(Γ(w_v, h)) ≥ e^{−αh}`
//! refutes a certificate before any solve ([`SampledLmiOutcome::Refuted`]).

mod barrier;
pub mod necessary;
pub mod sdp;
#[cfg(test)]
mod tests;

pub use necessary::{
    exact_discrete_map, loop_matrices, necessary_check, necessary_sample_time_bound, NecessaryCheck,
};
pub use sdp::{SampledMargins, SampledVariables, SdpStatus};

use crate::lmi::Balancing;
use coreg_design::design::{AgentDesign, Design};
use coreg_design::linalg::{spectral_abscissa, spectral_radius, EigenError};
use faer::Mat;

/// Tuning of the sampled-data checks and searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledOptions {
    /// Random points of W checked besides the 8 vertices (necessary side).
    pub samples: usize,
    /// Seed of the SplitMix64 generator of those points.
    pub seed: u64,
    /// Scan steps of the h_nec search over `(0, max_sample_time]`.
    pub h_grid: usize,
    /// Relative tolerance of the h bisections.
    pub h_tolerance: f64,
    /// Relative tolerance (of the upper bound) of the α bisection.
    pub rate_tolerance: f64,
    /// Upper limit of every h search, seconds.
    pub max_sample_time: f64,
    /// LMI margin ε relative to the balanced problem's scale.
    pub margin: f64,
    /// Clarabel iteration limit per solve.
    pub max_iter: u32,
    /// Blocks of at most this many states fall back to Clarabel when the barrier
    /// method decides nothing. Default 0 (off): Clarabel took 25 s for one 6-state
    /// block (16 cones of size 18) and did not finish a 12-state solve in 15 min
    /// (16 cones of size 36, dense scaling blocks), against 0.1 s and 0.7 s here.
    pub clarabel_max_states: usize,
    /// Largest loop size (states n(m+3)) for which [`certify_sampled_loop`] solves the
    /// LMI; larger loops get the necessary side only. (The LMI has O(s²) variables and
    /// 16–32 cones of size 3s: ~0.65 s per solve at s = 12.)
    pub max_lmi_states: usize,
}

impl Default for SampledOptions {
    fn default() -> Self {
        Self {
            samples: 10_000,
            seed: 1477,
            h_grid: 64,
            h_tolerance: 1e-2,
            rate_tolerance: 1e-2,
            max_sample_time: 1.0,
            margin: 1e-6,
            max_iter: 200,
            clarabel_max_states: 0,
            max_lmi_states: usize::MAX,
        }
    }
}

/// A verified sampled-data certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledCertificate {
    /// Largest sampling interval h it covers, seconds.
    pub sample_time: f64,
    /// The decay rate α it proves, 1/s.
    pub decay_rate: f64,
    /// The variables (original coordinates, `λ_min(P) = 1`).
    pub variables: SampledVariables,
    /// The independent check's margins (`max_lmi_eig < 0`).
    pub margins: SampledMargins,
    /// Clarabel's status for the solve that produced it.
    pub solver: SdpStatus,
}

impl SampledCertificate {
    /// The Lyapunov matrix P.
    pub fn p(&self) -> &Mat<f64> {
        &self.variables.p
    }
}

/// How one sampled-data LMI ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SampledLmiOutcome {
    /// Solved and independently verified.
    Certified(Box<SampledCertificate>),
    /// A vertex's exact map already violates `ρ(Γ) < e^{−αh}`: no certificate can
    /// exist (no solve was made).
    Refuted {
        /// The offending `ρ(Γ(w_v, h))`.
        spectral_radius: f64,
        /// The vertex.
        w: [f64; 3],
    },
    /// Clarabel proved the LMI infeasible (for this functional; not a refutation of
    /// stability).
    Infeasible {
        /// The status.
        status: SdpStatus,
    },
    /// Clarabel returned a point that failed the independent check.
    CheckFailed {
        /// The status.
        status: SdpStatus,
        /// The margins found.
        margins: SampledMargins,
    },
    /// No usable answer (iteration limit, numerical trouble, invalid data).
    SolverFailed {
        /// The status.
        status: SdpStatus,
    },
}

impl SampledLmiOutcome {
    /// The certificate, if any.
    pub fn certificate(self) -> Option<SampledCertificate> {
        match self {
            Self::Certified(c) => Some(*c),
            _ => None,
        }
    }
}

/// Where the h and α searches probe first, as a fraction of their upper bound: the
/// certified/necessary ratios measured on the shipped scenarios are 0.87–0.93, so a
/// first probe at 0.85 usually certifies and leaves a short bracket (it costs one extra
/// solve when it fails).
const FIRST_PROBE: f64 = 0.85;

/// One decoupled block of the state.
struct Block {
    index: Vec<usize>,
    balancing: Balancing,
    /// Balanced `(F̃_v, H̃_v)`.
    loops: Vec<(Mat<f64>, Mat<f64>)>,
    margin_scale: f64,
}

/// The vertex loops of one agent, with their decomposition and balancings.
struct LoopData {
    vertices: Vec<[f64; 3]>,
    loops: Vec<(Mat<f64>, Mat<f64>)>,
    blocks: Vec<Block>,
}

fn components(loops: &[(Mat<f64>, Mat<f64>)], s: usize) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..s).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for (f, h) in loops {
        for i in 0..s {
            for j in 0..s {
                if f[(i, j)] != 0.0 || h[(i, j)] != 0.0 {
                    let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                    parent[a] = b;
                }
            }
        }
    }
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    for i in 0..s {
        let r = root(&mut parent, i);
        match groups.iter_mut().find(|(g, _)| *g == r) {
            Some((_, v)) => v.push(i),
            None => groups.push((r, vec![i])),
        }
    }
    groups.into_iter().map(|(_, v)| v).collect()
}

impl LoopData {
    fn new(design: &Design, agent: &AgentDesign) -> Result<Self, EigenError> {
        let vertices = agent.uncertainty.vertices().to_vec();
        let loops: Vec<_> = vertices
            .iter()
            .map(|&w| loop_matrices(design, agent, w))
            .collect();
        Self::from_loops(vertices, loops)
    }

    /// The loops `(F_v, H_v)` of the given vertices, split into decoupled blocks, each
    /// balanced by the Lyapunov matrix of its vertex mean.
    fn from_loops(
        vertices: Vec<[f64; 3]>,
        loops: Vec<(Mat<f64>, Mat<f64>)>,
    ) -> Result<Self, EigenError> {
        let s = loops.first().map_or(0, |(f, _)| f.nrows());
        let mut blocks = Vec::new();
        for index in components(&loops, s) {
            let k = index.len();
            let sub = |m: &Mat<f64>| Mat::from_fn(k, k, |i, j| m[(index[i], index[j])]);
            let sub_loops: Vec<_> = loops.iter().map(|(f, h)| (sub(f), sub(h))).collect();
            let closed: Vec<Mat<f64>> = sub_loops.iter().map(|(f, h)| f + h).collect();
            let balancing = Balancing::from_vertex_mean(&closed);
            let balanced = sub_loops
                .iter()
                .map(|(f, h)| (balancing.to_balanced(f), balancing.to_balanced(h)))
                .collect();
            let margin_scale = sdp::margin_scale(&balancing)?;
            blocks.push(Block {
                index,
                balancing,
                loops: balanced,
                margin_scale,
            });
        }
        Ok(Self {
            vertices,
            loops,
            blocks,
        })
    }

    /// Vertex with the largest `ρ(Γ(w_v, h))`.
    fn worst_vertex_radius(&self, h: f64) -> Result<(f64, [f64; 3]), EigenError> {
        let mut worst = (f64::NEG_INFINITY, [0.0; 3]);
        for ((f, hm), &w) in self.loops.iter().zip(&self.vertices) {
            let rho = spectral_radius(necessary::discrete_map_of(f, hm, h).as_ref())?;
            let rho = if rho.is_nan() { f64::INFINITY } else { rho };
            if rho > worst.0 {
                worst = (rho, w);
            }
        }
        Ok(worst)
    }

    fn verify(
        &self,
        h: f64,
        alpha: f64,
        v: &SampledVariables,
    ) -> Result<SampledMargins, EigenError> {
        sdp::verify_variables(&self.loops, h, alpha, v)
    }

    /// Solves every block, assembles and verifies.
    fn certify(
        &self,
        h: f64,
        alpha: f64,
        opts: &SampledOptions,
    ) -> Result<SampledLmiOutcome, EigenError> {
        if !(h > 0.0 && h.is_finite() && alpha >= 0.0 && alpha.is_finite()) || self.loops.is_empty()
        {
            return Ok(SampledLmiOutcome::SolverFailed {
                status: SdpStatus::InvalidData,
            });
        }
        let (rho, w) = self.worst_vertex_radius(h)?;
        if rho.is_nan() || rho >= (-alpha * h).exp() {
            return Ok(SampledLmiOutcome::Refuted {
                spectral_radius: rho,
                w,
            });
        }
        self.solve_and_verify(h, alpha, opts)
    }

    /// The solves and the check, without the necessary pre-check.
    fn solve_and_verify(
        &self,
        h: f64,
        alpha: f64,
        opts: &SampledOptions,
    ) -> Result<SampledLmiOutcome, EigenError> {
        let s = self.loops[0].0.nrows();
        let mut full = SampledVariables {
            p: Mat::zeros(s, s),
            u: Mat::zeros(s, s),
            y: Mat::zeros(s, s),
            n: Mat::zeros(2 * s, s),
        };
        let mut status = SdpStatus::Solved;
        for b in &self.blocks {
            let eps = opts.margin * b.margin_scale;
            let (st, vars) = match barrier::solve(&b.loops, h, alpha, eps) {
                barrier::BarrierOutcome::Feasible(v) => (SdpStatus::BarrierFeasible, Some(*v)),
                barrier::BarrierOutcome::Infeasible => (SdpStatus::BarrierInfeasible, None),
                barrier::BarrierOutcome::Undecided if b.index.len() <= opts.clarabel_max_states => {
                    let eps = sdp::CLARABEL_MARGIN.max(eps);
                    sdp::solve_balanced(&b.loops, h, alpha, eps, opts.max_iter)
                }
                barrier::BarrierOutcome::Undecided => (SdpStatus::BarrierUndecided, None),
            };
            if st.severity() > status.severity() {
                status = st;
            }
            if st.is_infeasible() {
                return Ok(SampledLmiOutcome::Infeasible { status: st });
            }
            let Some(vars) = vars else {
                return Ok(SampledLmiOutcome::SolverFailed { status: st });
            };
            let v = sdp::to_original(&b.balancing, &vars);
            let k = b.index.len();
            for i in 0..k {
                for j in 0..k {
                    let (gi, gj) = (b.index[i], b.index[j]);
                    full.p[(gi, gj)] = v.p[(i, j)];
                    full.u[(gi, gj)] = v.u[(i, j)];
                    full.y[(gi, gj)] = v.y[(i, j)];
                    full.n[(gi, gj)] = v.n[(i, j)];
                    full.n[(s + gi, gj)] = v.n[(k + i, j)];
                }
            }
        }
        self.judge(full, h, alpha, status)
    }

    fn judge(
        &self,
        vars: SampledVariables,
        h: f64,
        alpha: f64,
        status: SdpStatus,
    ) -> Result<SampledLmiOutcome, EigenError> {
        let margins = self.verify(h, alpha, &vars)?;
        if margins.certifies() {
            let variables = vars.normalised()?;
            Ok(SampledLmiOutcome::Certified(Box::new(SampledCertificate {
                sample_time: h,
                decay_rate: alpha,
                margins: self.verify(h, alpha, &variables)?,
                variables,
                solver: status,
            })))
        } else if status.is_solved() {
            Ok(SampledLmiOutcome::CheckFailed { status, margins })
        } else {
            Ok(SampledLmiOutcome::SolverFailed { status })
        }
    }

    /// The largest h in `[c.sample_time, hi]` the certificate's own variables still
    /// verify (at its rate), by bisection on eigenvalue checks (valid by monotonicity).
    fn stretch(
        &self,
        c: SampledCertificate,
        hi: f64,
        tol: f64,
    ) -> Result<SampledCertificate, EigenError> {
        let alpha = c.decay_rate;
        let ok = |h: f64| -> Result<bool, EigenError> {
            Ok(self.verify(h, alpha, &c.variables)?.certifies())
        };
        let mut lo = c.sample_time;
        let mut hi = hi;
        if hi <= lo {
            return Ok(c);
        }
        if ok(hi)? {
            lo = hi;
        } else {
            while hi - lo > tol * hi {
                let mid = 0.5 * (lo + hi);
                if ok(mid)? {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        if lo == c.sample_time {
            return Ok(c);
        }
        let margins = self.verify(lo, alpha, &c.variables)?;
        Ok(SampledCertificate {
            sample_time: lo,
            margins,
            ..c
        })
    }

    /// Upper bound on any certified rate at h: `min_v −ln ρ(Γ(w_v, h))/h` and the
    /// continuous vertex bound `−max_v abscissa(F_v + H_v)`.
    fn rate_bound(&self, h: f64) -> Result<f64, EigenError> {
        let (rho, _) = self.worst_vertex_radius(h)?;
        let mut bound = -rho.ln() / h;
        for (f, hm) in &self.loops {
            bound = bound.min(-spectral_abscissa((f + hm).as_ref())?);
        }
        Ok(bound)
    }
}

/// Solves the sampled-data LMI for sample-time bound `h` (every interval ≤ h) and decay
/// rate `alpha ≥ 0` over the agent's box W, and verifies the answer in f64.
///
/// # Errors
/// [`EigenError`] if an eigenvalue computation fails; infeasibility and solver trouble
/// are outcomes.
pub fn certify_sample_time(
    design: &Design,
    agent: &AgentDesign,
    h: f64,
    alpha: f64,
    opts: &SampledOptions,
) -> Result<SampledLmiOutcome, EigenError> {
    LoopData::new(design, agent)?.certify(h, alpha, opts)
}

/// Independent check of given variables for the agent at `(h, alpha)` (original
/// coordinates; see [`sdp::verify_variables`]).
///
/// # Errors
/// [`EigenError`] if the symmetric eigensolver fails.
pub fn verify_sampled(
    design: &Design,
    agent: &AgentDesign,
    h: f64,
    alpha: f64,
    vars: &SampledVariables,
) -> Result<SampledMargins, EigenError> {
    LoopData::new(design, agent)?.verify(h, alpha, vars)
}

fn max_rate(
    data: &LoopData,
    h: f64,
    opts: &SampledOptions,
) -> Result<(Option<SampledCertificate>, usize), EigenError> {
    let upper = data.rate_bound(h)?;
    if upper.is_nan() || upper <= 0.0 {
        return Ok((None, 0));
    }
    // First probe just below the typical ratio of certified to bound rate; only if it
    // fails is the rate-0 LMI asked whether anything is certified at all.
    let mut solves = 1;
    let probe = FIRST_PROBE * upper;
    let (mut best, mut hi) = match data.certify(h, probe, opts)?.certificate() {
        Some(c) => (c, upper),
        None => {
            solves += 1;
            match data.certify(h, 0.0, opts)?.certificate() {
                Some(c) => (c, probe),
                None => return Ok((None, solves)),
            }
        }
    };
    let tol = opts.rate_tolerance * upper;
    let stretch_rate = |c: &SampledCertificate, hi: f64| -> Result<f64, EigenError> {
        // Largest α in [c.rate, hi] the same variables verify (bisection; each value
        // it returns is verified).
        let mut lo = c.decay_rate;
        let mut hi = hi;
        while hi - lo > tol {
            let mid = 0.5 * (lo + hi);
            if data.verify(h, mid, &c.variables)?.certifies() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(lo)
    };
    let mut lo = stretch_rate(&best, hi)?;
    if lo > best.decay_rate {
        best = SampledCertificate {
            decay_rate: lo,
            margins: data.verify(h, lo, &best.variables)?,
            ..best
        };
    }
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        solves += 1;
        match data.certify(h, mid, opts)? {
            SampledLmiOutcome::Certified(c) => {
                let c = *c;
                let r = stretch_rate(&c, hi)?;
                lo = r.max(mid);
                best = if r > mid {
                    SampledCertificate {
                        decay_rate: r,
                        margins: data.verify(h, r, &c.variables)?,
                        ..c
                    }
                } else {
                    c
                };
            }
            _ => hi = mid,
        }
    }
    Ok((Some(best), solves))
}

/// The largest decay rate certified at sample-time bound h: a first probe at
/// 0.85 · bound, then (if it fails) the rate-0 LMI (none → `None`), then bisection of
/// the bracket to `rate_tolerance · bound`, with
/// `bound = min(min_v −ln ρ(Γ(w_v, h))/h, −max_v abscissa(F_v + H_v))` (periodic
/// sampling at h, and h' → 0, are admissible sequences). After each certified solve the
/// same variables are pushed to the largest rate they verify. Returns the best verified
/// certificate and the number of SDP solves.
///
/// # Errors
/// [`EigenError`] if an eigenvalue computation fails.
pub fn max_certified_decay_rate(
    design: &Design,
    agent: &AgentDesign,
    h: f64,
    opts: &SampledOptions,
) -> Result<(Option<SampledCertificate>, usize), EigenError> {
    max_rate(&LoopData::new(design, agent)?, h, opts)
}

fn largest_h(
    data: &LoopData,
    hi: f64,
    opts: &SampledOptions,
) -> Result<(f64, Option<SampledCertificate>, usize), EigenError> {
    let mut lo = 0.0;
    let mut hi = hi;
    let mut best: Option<SampledCertificate> = None;
    let mut solves = 0;
    let mut probe = Some(FIRST_PROBE * hi);
    while hi - lo > opts.h_tolerance * hi {
        let mid = probe.take().unwrap_or(0.5 * (lo + hi));
        solves += 1;
        match data.certify(mid, 0.0, opts)? {
            SampledLmiOutcome::Certified(c) => {
                let c = data.stretch(*c, hi, opts.h_tolerance)?;
                lo = c.sample_time;
                best = Some(c);
            }
            _ => hi = mid,
        }
    }
    Ok((lo, best, solves))
}

/// The largest certified sample-time bound h_max (rate 0, strict margins): bisection on
/// `(0, h_v]` (first probe at 0.85 h_v) with `h_v` the vertex-only necessary bound (the LMI cannot certify beyond
/// it), valid because feasibility is monotone in h (module docs); each certificate is
/// stretched to the largest h its variables verify. Returns `(h_max, certificate at
/// h_max, SDP solves)`; `(0, None, _)` if nothing is certified.
///
/// # Errors
/// [`EigenError`] if an eigenvalue computation fails.
pub fn largest_certified_sample_time(
    design: &Design,
    agent: &AgentDesign,
    opts: &SampledOptions,
) -> Result<(f64, Option<SampledCertificate>, usize), EigenError> {
    let data = LoopData::new(design, agent)?;
    let hi = necessary::vertex_sample_time_bound(design, agent, opts)?;
    largest_h(&data, hi, opts)
}

/// The sampled-data figures of one agent design.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLoopReport {
    /// Agent number (1-based).
    pub agent: usize,
    /// Necessary check at the scenario's h.
    pub necessary: NecessaryCheck,
    /// h_nec.
    pub necessary_bound: f64,
    /// Certified h_max (0 if none).
    pub certified_h_max: f64,
    /// The certificate at h_max.
    pub certificate_h_max: Option<SampledCertificate>,
    /// `h_max / h_nec`.
    pub tightness: f64,
    /// The best-rate certificate at the scenario's h, if any.
    pub certificate_at_h: Option<SampledCertificate>,
    /// Its rate (0 if none), 1/s.
    pub rate_at_h: f64,
    /// SDP solves in total.
    pub solves: usize,
}

/// Every sampled-data figure of one agent at the sample time h, with as few LMI solves
/// as the certificate's claims need:
/// - the necessary check at h over the vertices and [`SampledOptions::samples`] seeded
///   points; the necessary bound h_nec scanned on the 8 vertices only (a vertex that
///   stops being Schur refutes, whatever the samples say), bisected to 0.1 %;
/// - the certified h_max by bisection below the vertex bound (the loop's own figure);
/// - the rate at h by **one** solve at `α = min(target, 0.95 × the rate the exact map
///   allows at h)`, `target` being the slowest rate of the scheme's other parts (a faster
///   loop rate cannot change the predicted rate); only if that solve fails is the rate
///   bisected.
///
/// Loops of more than [`SampledOptions::max_lmi_states`] states get the necessary side
/// only (no solve; h_max 0, no certificate).
///
/// # Errors
/// [`EigenError`] if an eigenvalue computation fails.
pub fn certify_sampled_loop(
    design: &Design,
    agent: &AgentDesign,
    h: f64,
    target: Option<f64>,
    opts: &SampledOptions,
) -> Result<SampledLoopReport, EigenError> {
    let necessary = necessary_check(design, agent, h, opts)?;
    let vertices_only = SampledOptions {
        samples: 0,
        h_tolerance: opts.h_tolerance.min(1e-3),
        ..*opts
    };
    let necessary_bound = necessary_sample_time_bound(design, agent, &vertices_only)?;
    let (mut h_max, mut cert, mut solves, mut at_h) = (0.0, None, 0, None);
    if agent.augmented_a.nrows() <= opts.max_lmi_states {
        let data = LoopData::new(design, agent)?;
        let hi = necessary::vertex_sample_time_bound(design, agent, opts)?;
        (h_max, cert, solves) = largest_h(&data, hi, opts)?;
        // Every point Schur (ρ < 1) is exactly a positive rate −ln ρ / h (h > 0).
        if necessary.all_schur() {
            let ceiling = 0.95 * necessary.rate_per_second;
            let alpha = target.map_or(ceiling, |t| t.min(ceiling));
            solves += 1;
            if let SampledLmiOutcome::Certified(c) = data.certify(h, alpha, opts)? {
                at_h = Some(*c);
            } else {
                let (c, n) = max_rate(&data, h, opts)?;
                solves += n;
                at_h = c;
            }
        }
    }
    Ok(SampledLoopReport {
        agent: agent.agent,
        necessary,
        necessary_bound,
        certified_h_max: h_max,
        certificate_h_max: cert,
        tightness: if necessary_bound > 0.0 {
            h_max / necessary_bound
        } else {
            0.0
        },
        rate_at_h: at_h.as_ref().map_or(0.0, |c| c.decay_rate),
        certificate_at_h: at_h,
        solves,
    })
}
