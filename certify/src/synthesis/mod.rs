//! Robust state feedback by LMI synthesis over the vertices of the uncertainty box
//! (docs/model.md §M6), the gain source of `[control.lmi]`.
//!
//! **Formulation.** For one agent design the closed loop at the deviation w is
//! `M(w) = Ā(w) + B̄(w)K`, affine in w (eq. 26 with the true parameters). With the
//! change of variables `Z = K Y` (Bernussou, Peres & Geromel 1989; Boyd et al., *LMIs in
//! System and Control Theory* §7.2) the conditions below are LMIs in `(Y, Z, t)`, for the
//! 8 vertices `(A_v, B_v)` of the box s·W:
//!
//! ```text
//! Y ⪰ I,
//! −(A_v Y + Y A_vᵀ + B_v Z + Zᵀ B_vᵀ + 2α′Y) ⪰ 0          (every vertex v; decay α)
//! [ t I   Z ]
//! [ Zᵀ    Y ] ⪰ 0,  t ≤ κ²                                 (‖K‖₂ ≤ √t ≤ κ)
//! [ ρY          A_v Y + B_v Z − cY ]
//! [ (…)ᵀ        ρY                 ] ⪰ 0                    (poles in |λ − c| ≤ ρ)
//! −[ sinθ (S_v + S_vᵀ)   cosθ (S_v − S_vᵀ) ]
//!  [ cosθ (S_vᵀ − S_v)   sinθ (S_v + S_vᵀ) ] ⪰ 0          (|arg(−λ)| ≤ θ), S_v = A_v Y + B_v Z
//! ```
//!
//! minimizing t, under `t ≤ κ²` for a gain bound κ and `t ≤ (μ/r)²` for an input bound
//! (`max_input = { bound = μ, initial_error = r }`, below). As t appears in no other
//! constraint, such a bound holds for some solution iff it holds for the minimizer, so
//! it is checked on the verified minimizer (with what it proves: ‖K‖₂ ≤ κ by SVD, the
//! peak input in f64) instead of entering the SDP as a block `κ² − t ≥ 0`, which with κ
//! up to 10¹² is too badly scaled for the solver (it reported false infeasibility). The
//! searches stay exact: feasibility under the bound is still monotone in s and α.
//! With `P = Y⁻¹` the second line is `M_vᵀP + PM_v + 2α′P ⪯ 0` (a
//! congruence by P), affine in w, so the one Lyapunov function `xᵀPx` proves decay ≥ α′
//! on the convex hull of the vertices — the whole box s·W — and `K = ZY⁻¹`. The gain
//! block is the Schur complement `t I − Z Y⁻¹ Zᵀ ⪰ 0`, so `‖Z Y^{-1/2}‖₂ ≤ √t`, and with
//! `Y ⪰ I`, `‖K‖₂ = ‖Z Y^{-1/2} · Y^{-1/2}‖₂ ≤ √t`. The region blocks are Chilali &
//! Gahinet's (1996) disk and conic sector with the same Y, so every matrix of the hull
//! has its poles in the region. **Input bound** (Boyd et al. §7.2.3): `xᵀPx` does not
//! increase along any trajectory with w in the box, so from `‖x̄(0)‖₂ ≤ r` the state
//! stays in the ellipsoid `{xᵀY⁻¹x ≤ r²/λ_min(Y)}`, on which
//! `max ‖Kx‖₂ = r·‖ZY^{-1/2}‖₂/√λ_min(Y) ≤ r√t` — so the f64 value
//! `r·√(KYKᵀ/λ_min(Y))` of the verified solution (`peak_input_per_unit_error` times r)
//! at most μ proves `‖u(t)‖₂ ≤ μ` for all t ≥ 0.
//! The statement is about the agent's augmented loop as designed (the path known, the
//! estimates exact, continuous time); the deployed controller adds the estimators'
//! transients and sampling. The strict inequalities are imposed with a margin:
//! `α′ = α + max(10⁻³α, 10⁻⁴)`.
//!
//! **Reduction to one axis (exact).** The augmented plant is n identical axes,
//! `Ā(w) = I_n ⊗ A_a(w)`, `B̄(w) = I_n ⊗ b_a(w)` in the axis state order (the same
//! scalar parameters act on every axis), and so are the regions and the gain block.
//! The problem is therefore invariant under permuting the axes and under flipping the
//! sign of one axis; the LMIs are convex, so the average of a solution over that
//! group is a solution, and it is `Y = I_n ⊗ Y_a`, `Z = I_n ⊗ Z_a`. Solving the LMIs
//! for one axis (size m+3, one input) loses nothing, and `K = I_n ⊗ K_a` (assembled as
//! per-axis placement does, `assemble_block_gain`), `‖K‖₂ = ‖K_a‖₂`. The SDP shrinks from
//! n(m+3) to m+3 (for the paper, 12 → 4: about 100 times faster).
//!
//! **Conservatism.** (1) One P for the whole box (quadratic stability), where a
//! parameter-dependent P could certify more; (2) the gain bound through `Y ⪰ I` bounds
//! `‖K‖₂` by `√t`, not exactly; (3) the regions are imposed with the same Y as the decay
//! condition. The certified box scale of the synthesized gain, which `crate::certify`
//! computes with its own Lyapunov search for the fixed K, is at least the synthesis's.
//!
//! **Searches.** `objective = "scale"`: bisection on s in (0, s_lim), s_lim the scale at
//! which γ3 could reach 0 (no gain survives it), capped at [`SynthesisOptions::max_scale`].
//! `"rate"`: bisection on α in [0, α_max), α_max the disk's reach `ρ − c` or, with only
//! a gain bound, the first of 1, 2, 4, … found infeasible. Feasibility is monotone in
//! both, so the bisections are exact up to their tolerance.
//!
//! **Verification.** A solve counts as feasible only if (i) Clarabel reports `Solved` or
//! `AlmostSolved` (a candidate, whatever its accuracy),
//! (ii) every block evaluated in f64 at the solution from its own closure is positive
//! semidefinite to `10⁻⁹·‖block‖` (program's `residual`), and (iii) the assembled K and
//! `P = I_n ⊗ Y_a⁻¹` pass the certificate's independent check
//! `crate::lmi::verify_certificate` on the whole plant's vertex closed loops
//! `Ā_v + B̄_v K` at the rate α, with `‖K‖₂ ≤ κ` by SVD. The figures recorded are
//! the verified ones.

pub mod front;
mod program;

use crate::lmi::verify_certificate;
use crate::sdp::{SdpStatus, SolverTrace};
use coreg_design::design::{design_with, Design, DesignError};
use coreg_design::gain_synthesis::{
    GainSynthesizer, SynthesisFailure, SynthesisFigures, SynthesisProblem, SynthesizedGain,
};
use coreg_design::internal_model::{augmented_plant, axis_plant};
use coreg_design::place::{assemble_block_gain, axis_permutation};
use coreg_design::scenario::{LmiObjective, LmiSynthesisSpec, Scenario};
use faer::linalg::solvers::Solve;
use faer::Mat;
use program::{tri_index, Block, LmiProgram};

/// Settings of the searches.
#[derive(Debug, Clone)]
pub struct SynthesisOptions {
    /// The largest box scale searched (the certificate's own default cap, 100).
    pub max_scale: f64,
    /// A bisection stops when its interval is below this fraction of its upper end.
    pub relative_tolerance: f64,
    /// At most this many SDPs per search (a bisection, or the doubling before one).
    pub max_solves: usize,
    /// Progress lines (one per solve).
    pub trace: Option<SolverTrace>,
}

impl Default for SynthesisOptions {
    fn default() -> Self {
        Self {
            max_scale: 100.0,
            relative_tolerance: 1e-3,
            max_solves: 60,
            trace: None,
        }
    }
}

/// The [`GainSynthesizer`] that solves the LMIs of the module docs with Clarabel.
#[derive(Debug, Clone, Default)]
pub struct LmiSynthesizer {
    /// Search settings.
    pub options: SynthesisOptions,
}

/// The design of any scenario: [`coreg_design::design()`] for placement, LQR and given
/// gains, and LMI synthesis ([`LmiSynthesizer`] with default options) for `[control.lmi]`.
///
/// # Errors
/// As [`design_with`].
pub fn design(scenario: &Scenario) -> Result<Design, DesignError> {
    design_with(scenario, &LmiSynthesizer::default())
}

/// A verified solution of one synthesis LMI.
#[derive(Debug, Clone)]
struct Verified {
    gain: Mat<f64>,
    decay_rate: f64,
    gain_norm: f64,
    peak_input_per_unit_error: f64,
}

/// How one synthesis LMI ended.
enum Attempt {
    Feasible(Verified),
    /// Infeasible, or not solved to full accuracy, or failing the f64 check: in every
    /// case not a gain (the status says which).
    Refused(SdpStatus, &'static str),
}

/// The vertex matrices of the problem at one box scale.
struct Vertices {
    a: Vec<Mat<f64>>,
    b: Vec<Mat<f64>>,
}

/// The vertices of s·W: of one axis's plant (`axis`, for the LMIs) or of the whole
/// augmented plant (for the check of the assembled gain).
fn vertices_at(problem: &SynthesisProblem<'_>, scale: f64, axis: bool) -> Vertices {
    let corners = problem.uncertainty.vertices();
    let (mut a, mut b) = (Vec::with_capacity(8), Vec::with_capacity(8));
    for w in corners {
        let params = problem
            .nominal
            .perturbed([scale * w[0], scale * w[1], scale * w[2]]);
        let (av, bv) = if axis {
            axis_plant(problem.order, params)
        } else {
            augmented_plant(
                problem.dimension,
                problem.order,
                params,
                problem.internal_model,
            )
        };
        a.push(av);
        b.push(bv);
    }
    Vertices { a, b }
}

/// `P` of the whole plant from one axis's `P_a`: `I_n ⊗ P_a` in the axis order,
/// permuted to the augmented plant's state order ([`axis_permutation`]).
fn block_lyapunov(n: usize, m: usize, p_axis: &Mat<f64>) -> Mat<f64> {
    let k = m + 3;
    let perm = axis_permutation(n, m);
    let mut p = Mat::zeros(n * k, n * k);
    for a in 0..n {
        for i in 0..k {
            for j in 0..k {
                p[(perm[a * k + i], perm[a * k + j])] = p_axis[(i, j)];
            }
        }
    }
    p
}

/// The variable layout: svec-order entries of Y (k(k+1)/2), Z column-major (n·k), t.
#[derive(Clone, Copy)]
struct Layout {
    k: usize,
    n: usize,
}

impl Layout {
    fn y_len(self) -> usize {
        self.k * (self.k + 1) / 2
    }
    fn t_index(self) -> usize {
        self.y_len() + self.n * self.k
    }
    fn variables(self) -> usize {
        self.t_index() + 1
    }
    fn y(self, x: &[f64]) -> Mat<f64> {
        Mat::from_fn(self.k, self.k, |r, c| {
            let (i, j) = if r <= c { (r, c) } else { (c, r) };
            x[tri_index(i, j)]
        })
    }
    fn z(self, x: &[f64]) -> Mat<f64> {
        let base = self.y_len();
        Mat::from_fn(self.n, self.k, |r, c| x[base + c * self.n + r])
    }
}

/// `[A B; C D]`.
fn blocks2(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>) -> Mat<f64> {
    let (r1, c1) = (a.nrows(), a.ncols());
    Mat::from_fn(r1 + c.nrows(), c1 + b.ncols(), |i, j| {
        match (i < r1, j < c1) {
            (true, true) => a[(i, j)],
            (true, false) => b[(i, j - c1)],
            (false, true) => c[(i - r1, j)],
            (false, false) => d[(i - r1, j - c1)],
        }
    })
}

/// The strict-inequality margin added to a requested decay rate.
fn with_margin(alpha: f64) -> f64 {
    alpha + (1e-3 * alpha).max(1e-4)
}

/// The LMI program of the module docs at one box scale and decay rate.
fn program<'a>(
    spec: &LmiSynthesisSpec,
    v: &'a Vertices,
    layout: Layout,
    alpha: f64,
) -> LmiProgram<'a> {
    let (k, n) = (layout.k, layout.n);
    let mut blocks: Vec<Block<'a>> = Vec::new();
    blocks.push(Block {
        size: k,
        f: Box::new(move |x| &layout.y(x) - Mat::<f64>::identity(k, k)),
    });
    let alpha_strict = with_margin(alpha);
    for (a, b) in v.a.iter().zip(&v.b) {
        blocks.push(Block {
            size: k,
            f: Box::new(move |x| {
                let y = layout.y(x);
                let s = a * &y + b * layout.z(x);
                let lyap = &s + s.transpose() + (2.0 * alpha_strict) * &y;
                -lyap
            }),
        });
    }
    blocks.push(Block {
        size: n + k,
        f: Box::new(move |x| {
            let z = layout.z(x);
            let t = x[layout.t_index()];
            blocks2(
                &(t * Mat::<f64>::identity(n, n)),
                &z,
                &z.transpose().to_owned(),
                &layout.y(x),
            )
        }),
    });
    // The bounds `t ≤ κ²`, `t ≤ (μ/r)²` are not blocks of the program: it minimizes t,
    // and a bound on t is met by some solution iff it is met by the minimizer, so each is
    // a check of the verified solution (`attempt`, [`t_limit`]). (A block `κ² − t ≥ 0`
    // with κ up to 1e12 left Clarabel to report false infeasibility.)
    if let Some(disk) = spec.pole_disk {
        for (a, b) in v.a.iter().zip(&v.b) {
            blocks.push(Block {
                size: 2 * k,
                f: Box::new(move |x| {
                    let y = layout.y(x);
                    let off = a * &y + b * layout.z(x) - disk.center * &y;
                    let ry = disk.radius * &y;
                    blocks2(&ry, &off, &off.transpose().to_owned(), &ry)
                }),
            });
        }
    }
    if let Some(theta) = spec.max_damping_angle {
        let (sin, cos) = theta.sin_cos();
        for (a, b) in v.a.iter().zip(&v.b) {
            blocks.push(Block {
                size: 2 * k,
                f: Box::new(move |x| {
                    let s = a * &layout.y(x) + b * layout.z(x);
                    let sum = &s + s.transpose();
                    let diff = &s - s.transpose();
                    let diag = -sin * &sum;
                    blocks2(&diag, &(-cos * &diff), &(cos * &diff), &diag)
                }),
            });
        }
    }
    let mut objective = vec![0.0; layout.variables()];
    objective[layout.t_index()] = 1.0;
    LmiProgram {
        variables: layout.variables(),
        objective,
        blocks,
    }
}

/// The bound on t of the module docs: `min(κ², (μ/r)²)` over the bounds given.
fn t_limit(spec: &LmiSynthesisSpec) -> Option<f64> {
    [
        spec.max_gain_norm,
        spec.max_input.map(|m| m.bound / m.initial_error),
    ]
    .into_iter()
    .flatten()
    .map(|root| root * root)
    .reduce(f64::min)
}

/// `‖K‖₂` by SVD (∞ if the SVD fails).
fn spectral_norm(k: &Mat<f64>) -> f64 {
    k.singular_values()
        .ok()
        .and_then(|s| s.first().copied())
        .unwrap_or(f64::INFINITY)
}

/// The certified peak input per unit initial error of the gain `K_a = Z Y⁻¹` of one axis
/// (the same on every axis): `xᵀY⁻¹x` does not increase along any trajectory in the box,
/// so from `‖x̄(0)‖₂ ≤ 1` the state stays in `{xᵀY⁻¹x ≤ 1/λ_min(Y)}`, on which
/// `max ‖Kx‖₂ = ‖K Y^{1/2}‖₂ / √λ_min(Y) = √(λ_max(KYKᵀ)/λ_min(Y))` (KYKᵀ is 1×1 per axis
/// and block diagonal over the axes). `∞` if Y's eigenvalues fail or are not positive.
fn peak_input_per_unit_error(axis_gain: &Mat<f64>, y: &Mat<f64>) -> f64 {
    let lowest = y
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .ok()
        .and_then(|ev| ev.into_iter().reduce(f64::min));
    // One input per axis: KYKᵀ is the scalar λ_max.
    let kykt = axis_gain * y * axis_gain.transpose();
    let top = kykt[(0, 0)];
    match lowest {
        Some(l) if l > 0.0 => (top / l).sqrt(),
        _ => f64::INFINITY,
    }
}

/// Solves and verifies the synthesis LMI at one box scale and decay rate.
fn attempt(
    problem: &SynthesisProblem<'_>,
    scale: f64,
    alpha: f64,
    trace: Option<&SolverTrace>,
) -> Attempt {
    let (n, m) = (problem.dimension, problem.order);
    let layout = Layout { k: m + 3, n: 1 };
    let v = vertices_at(problem, scale, true);
    let lmis = program(problem.spec, &v, layout, alpha);
    let label = format!("gain synthesis (s = {scale:.6e}, α = {alpha:.6e})");
    let solution = lmis.solve(&label, trace);
    // A reduced-accuracy solution is accepted as a candidate: what proves it is the f64
    // check below, not the solver's status.
    if !matches!(solution.status, SdpStatus::Solved | SdpStatus::AlmostSolved) {
        return Attempt::Refused(solution.status, "not solved");
    }
    let x = &solution.x;
    // (ii) every block PSD to 1e-9 of its size, evaluated from its closure in f64.
    for (block, lowest) in lmis.blocks.iter().zip(lmis.residual(x)) {
        let f = (block.f)(x);
        let size = f.norm_l2().max(1.0);
        match lowest {
            Some(l) if l >= -1e-9 * size => {}
            _ => return Attempt::Refused(solution.status, "a block fails the f64 check"),
        }
    }
    let y = layout.y(x);
    let z = layout.z(x);
    let Ok(llt) = y.llt(faer::Side::Lower) else {
        return Attempt::Refused(solution.status, "Y is not positive definite");
    };
    // K_a = Z Y⁻¹ = (Y⁻¹ Zᵀ)ᵀ (Y symmetric), the same on every axis.
    let axis_gain = llt.solve(z.transpose()).transpose().to_owned();
    let peak_input_per_unit_error = peak_input_per_unit_error(&axis_gain, &y);
    let Ok(gain) = assemble_block_gain(n, m, &vec![axis_gain; n]) else {
        return Attempt::Refused(solution.status, "the gain could not be assembled");
    };
    let p = block_lyapunov(n, m, &llt.solve(Mat::<f64>::identity(layout.k, layout.k)));
    // The check is on the whole plant's vertex loops, the matrices that ship.
    let full = vertices_at(problem, scale, false);
    let loops: Vec<Mat<f64>> = full
        .a
        .iter()
        .zip(&full.b)
        .map(|(a, b)| a + b * &gain)
        .collect();
    // (iii) the certificate's own check of P = Y⁻¹ on the vertex loops.
    let Ok((min_eig_p, _, decay_rate)) = verify_certificate(&loops, &p) else {
        return Attempt::Refused(solution.status, "eigenvalues failed");
    };
    let gain_norm = spectral_norm(&gain);
    // The bounds: on the minimized t (the program's form of them, module docs), and on
    // what they prove, ‖K‖₂ by SVD and the peak input in f64.
    let t = x[layout.t_index()];
    let bound_ok = t_limit(problem.spec).is_none_or(|limit| t <= limit)
        && problem
            .spec
            .max_gain_norm
            .is_none_or(|kappa| gain_norm <= kappa)
        && problem
            .spec
            .max_input
            .is_none_or(|m| m.initial_error * peak_input_per_unit_error <= m.bound);
    if !(min_eig_p > 0.0 && decay_rate >= alpha && decay_rate > 0.0 && bound_ok) {
        return Attempt::Refused(solution.status, "the gain fails the certificate's check");
    }
    Attempt::Feasible(Verified {
        gain,
        decay_rate,
        gain_norm,
        peak_input_per_unit_error,
    })
}

/// The scale at which γ3 could reach 0 over s·W (no gain survives beyond it), capped.
fn scale_limit(problem: &SynthesisProblem<'_>, cap: f64) -> f64 {
    crate::input_gain_scale_limit(problem.nominal.g3, problem.uncertainty.g3, cap)
}

/// Bisection of a monotone feasibility on `(lo, hi)`: `lo` feasible (with `best`), `hi`
/// infeasible or the search's cap.
fn bisect(
    mut lo: f64,
    mut hi: f64,
    mut best: Verified,
    solves: &mut usize,
    options: &SynthesisOptions,
    mut try_at: impl FnMut(f64) -> Attempt,
) -> (f64, Verified) {
    let first = *solves;
    while hi - lo > options.relative_tolerance * hi && *solves - first < options.max_solves {
        let mid = 0.5 * (lo + hi);
        *solves += 1;
        match try_at(mid) {
            Attempt::Feasible(v) => {
                lo = mid;
                best = v;
            }
            Attempt::Refused(..) => hi = mid,
        }
    }
    (lo, best)
}

/// From a feasible `lo`, steps up by `step`, doubling it after each feasible step, until
/// a step is infeasible or reaches `cap`: the bracket `(lo, hi)` for a bisection (a warm
/// start when the answer is known to be a little above `lo`).
#[allow(clippy::too_many_arguments)]
fn gallop(
    mut lo: f64,
    mut best: Verified,
    mut step: f64,
    cap: f64,
    solves: &mut usize,
    options: &SynthesisOptions,
    mut try_at: impl FnMut(f64) -> Attempt,
) -> (f64, f64, Verified) {
    let first = *solves;
    loop {
        let next = lo + step;
        if next >= cap || *solves - first >= options.max_solves {
            return (lo, cap, best);
        }
        *solves += 1;
        match try_at(next) {
            Attempt::Feasible(v) => {
                lo = next;
                best = v;
                step *= 2.0;
            }
            Attempt::Refused(..) => return (lo, next, best),
        }
    }
}

/// From a feasible `lo`, probes just below and just above `guess` (an extrapolation of
/// a front's previous points, so usually within a few tolerances of the answer) and so
/// brackets the answer within `6 × relative_tolerance` when the guess is good; when the
/// answer lies above both probes it gallops on from there ([`gallop`], first step
/// `fallback_step`). Every probe is a verified solve, so a bad guess costs at most two
/// solves and never a wrong bracket (feasibility is monotone).
#[allow(clippy::too_many_arguments)]
fn approach(
    mut lo: f64,
    mut best: Verified,
    guess: f64,
    fallback_step: f64,
    cap: f64,
    solves: &mut usize,
    options: &SynthesisOptions,
    mut try_at: impl FnMut(f64) -> Attempt,
) -> (f64, f64, Verified) {
    let width = 3.0 * options.relative_tolerance * guess;
    for probe in [guess - width, guess + width] {
        if !(probe > lo && probe < cap) {
            continue;
        }
        *solves += 1;
        match try_at(probe) {
            Attempt::Feasible(v) => {
                lo = probe;
                best = v;
            }
            Attempt::Refused(..) => return (lo, probe, best),
        }
    }
    gallop(
        lo,
        best,
        fallback_step.max(2.0 * width),
        cap,
        solves,
        options,
        try_at,
    )
}

/// Where a search starts: the warm start's value and gain, or else the value 0 proved
/// by `first` (one solve), whose refusal is [`SynthesisFailure::Infeasible`] with the
/// reason `what`.
fn starting_point(
    start: Option<Start>,
    solves: &mut usize,
    first: impl FnOnce() -> Attempt,
    what: impl FnOnce() -> String,
) -> Result<(f64, Verified), SynthesisFailure> {
    if let Some(s) = start {
        return Ok((s.reached.value, s.reached.verified));
    }
    *solves += 1;
    match first() {
        Attempt::Feasible(v) => Ok((0.0, v)),
        Attempt::Refused(status, why) => Err(SynthesisFailure::Infeasible {
            reason: refused_text(&what(), status, why),
        }),
    }
}

fn refused_text(at: &str, status: SdpStatus, why: &str) -> String {
    format!("{at}: {why} (solver status {status:?})")
}

/// Where a warm search starts: a value known feasible with its gain (the previous point
/// of a front, feasible at the next, larger bound) and optionally a guess of the answer
/// extrapolated from the points before ([`approach`]).
pub(crate) struct Start {
    /// The feasible value.
    pub reached: Reached,
    /// The extrapolated answer, if any.
    pub guess: Option<f64>,
}

/// A verified point of a search: the box scale or decay rate reached and its gain.
#[derive(Debug, Clone)]
pub(crate) struct Reached {
    /// The box scale (`largest_box`) or decay rate (`fastest_decay`) proved.
    pub value: f64,
    verified: Verified,
}

/// The largest box scale at which the LMIs are feasible with decay `alpha`. `start`, a
/// scale already known feasible with its gain, shortens the search (a front sweeps
/// gain bounds upward, so the previous point's scale is feasible at the next bound).
///
/// # Errors
/// [`SynthesisFailure::Infeasible`] if not even the nominal plant (scale 0) admits a gain.
fn largest_box(
    problem: &SynthesisProblem<'_>,
    alpha: f64,
    start: Option<Start>,
    options: &SynthesisOptions,
    solves: &mut usize,
) -> Result<Reached, SynthesisFailure> {
    let trace = options.trace.as_ref();
    let warm = start.is_some();
    let guess = start.as_ref().and_then(|s| s.guess);
    let (lo, first) = starting_point(
        start,
        solves,
        || attempt(problem, 0.0, alpha, trace),
        || {
            format!(
                "even the nominal plant (box scale 0) admits no gain with decay rate {alpha} \
                 within the constraints"
            )
        },
    )?;
    let cap = scale_limit(problem, options.max_scale);
    let try_at = |s| attempt(problem, s, alpha, trace);
    let step = 0.2 * (cap - lo);
    let (lo, hi, first) = match guess {
        Some(g) => approach(lo, first, g, step, cap, solves, options, try_at),
        None if warm => gallop(lo, first, step, cap, solves, options, try_at),
        None => (lo, cap, first),
    };
    let (value, verified) = bisect(lo, hi, first, solves, options, try_at);
    Ok(Reached { value, verified })
}

/// The largest decay rate at which the LMIs are feasible over `scale`·W; `start` as in
/// [`largest_box`].
///
/// # Errors
/// [`SynthesisFailure::Infeasible`] if no gain stabilizes the box within the constraints.
fn fastest_decay(
    problem: &SynthesisProblem<'_>,
    scale: f64,
    start: Option<Start>,
    options: &SynthesisOptions,
    solves: &mut usize,
) -> Result<Reached, SynthesisFailure> {
    let trace = options.trace.as_ref();
    let warm = start.is_some();
    let guess = start.as_ref().and_then(|s| s.guess);
    let (mut lo, mut best) = starting_point(
        start,
        solves,
        || attempt(problem, scale, 0.0, trace),
        || format!("no gain stabilizes the box scaled by {scale} within the constraints"),
    )?;
    let try_at = |a| attempt(problem, scale, a, trace);
    let reach = problem.spec.pole_disk.map(|disk| disk.radius - disk.center);
    let hi = match (reach, warm) {
        (Some(reach), false) => reach,
        (reach, true) => {
            let (cap, step) = (reach.unwrap_or(MAX_RATE), 0.2 * lo.max(0.05));
            let (l, h, b) = match guess {
                Some(g) => approach(lo, best, g, step, cap, solves, options, try_at),
                None => gallop(lo, best, step, cap, solves, options, try_at),
            };
            lo = l;
            best = b;
            h
        }
        (None, false) => {
            // Double from above the known rate until infeasible (capped).
            let mut hi = (2.0 * lo).max(1.0);
            let first = *solves;
            loop {
                *solves += 1;
                match attempt(problem, scale, hi, trace) {
                    Attempt::Feasible(v)
                        if hi < MAX_RATE && *solves - first < options.max_solves =>
                    {
                        lo = hi;
                        best = v;
                        hi *= 2.0;
                    }
                    _ => break hi,
                }
            }
        }
    };
    let (value, verified) = bisect(lo, hi, best, solves, options, try_at);
    Ok(Reached { value, verified })
}

/// The cap of the decay-rate search, 1/s (the supported pole magnitude).
const MAX_RATE: f64 = 1e6;

impl GainSynthesizer for LmiSynthesizer {
    fn synthesize(
        &self,
        problem: &SynthesisProblem<'_>,
    ) -> Result<SynthesizedGain, SynthesisFailure> {
        let mut solves = 0;
        let (box_scale, found) = match problem.spec.objective {
            LmiObjective::LargestBox { decay_rate } => {
                let r = largest_box(problem, decay_rate, None, &self.options, &mut solves)?;
                (r.value, r.verified)
            }
            LmiObjective::FastestDecay { scale } => {
                let r = fastest_decay(problem, scale, None, &self.options, &mut solves)?;
                (scale, r.verified)
            }
        };
        Ok(SynthesizedGain {
            figures: SynthesisFigures {
                box_scale,
                decay_rate: found.decay_rate,
                gain_norm: found.gain_norm,
                peak_input_per_unit_error: found.peak_input_per_unit_error,
                solves,
            },
            gain: found.gain,
        })
    }
}

#[cfg(test)]
mod tests;
