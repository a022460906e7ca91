//! The design pipeline: scenario → every matrix of the scheme ([`Design`]).
//!
//! For a validated [`Scenario`] it computes, in order:
//!
//! 1. the leader ξ, π, Ξ, Π and η_0(0) ([`Exosystem`], eqs. 5–7);
//! 2. `χ ≻ 0` of the observer Riccati equation (10), `χ ξ^T + ξ χ − χ π^T π χ + I = 0`,
//!    solved as the control CARE of the dual pair (A = ξ^T, B = π^T, Q = I, R = 1) by
//!    [`crate::care::solve_care`], and the observer gain (11) `L = I_n ⊗ (χ π^T)`;
//! 3. the internal model G1, G2, 𝒢1, 𝒢2 and, per agent, the augmented nominal plant
//!    `(Ā°_i, B̄°_i)` (eqs. 24–26);
//! 4. per agent the gain `K_i = [K_i1 K_i2]` making `Ā°_i + B̄°_i K_i` Hurwitz, by robust
//!    MIMO placement ([`crate::place::place`]), per-axis single-input placement
//!    ([`crate::place::place_per_axis`]), the LQR of the nominal augmented plant
//!    ([`crate::lqr::lqr_gain`]), LMI synthesis over the uncertainty box (supplied by a
//!    [`GainSynthesizer`], [`design_with`]; `coreg-certify` has the one that solves the
//!    LMIs), or taken as given from the scenario; and the achieved nominal closed-loop
//!    spectrum.
//!
//! Agents with the same nominal parameters share one computation.
//!
//! A design never returns a wrong gain as a success. Every computed agent design is
//! checked on the loop that ships: the achieved poles are the eigenvalues of the
//! original-coordinate `Ā°_i + B̄°_i K_i` (measured after an exact power-of-two
//! balancing), matched to the requested ones; the worst relative error must be at most
//! `control.pole_tolerance` ([`DesignError::PolesMissed`] otherwise), and the nominal loop
//! must be Hurwitz — for a given, LQR or synthesized gain that is the only check
//! ([`DesignError::GivenGainNotHurwitz`], [`DesignError::GainNotHurwitz`]). Robustness over the uncertainty box is
//! certification's job.

use crate::care::{solve_care, CareError};
use crate::exosystem::Exosystem;
pub use crate::gain_synthesis::{
    GainSynthesizer, NoSynthesizer, SynthesisFailure, SynthesisFigures, SynthesisProblem,
    SynthesizedGain,
};
use crate::internal_model::{augmented_plant, axis_plant, AgentParameters, InternalModel};
use crate::linalg::{block_diag_repeat, Complex, EigenError};
use crate::lqr::lqr_gain;
use crate::place::{
    assemble_block_gain, closed_loop_poles, place, place_per_axis, worst_pole_match, PlaceError,
};
use crate::scenario::{GainDesign, Scenario, UncertaintyBox};
use faer::Mat;

/// How an agent's gain was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainSource {
    /// Robust MIMO eigenstructure assignment (KNV).
    Robust,
    /// Per-axis single-input placement, block-structured K.
    PerAxis,
    /// Given explicitly in the scenario.
    Given,
    /// The linear-quadratic regulator of the nominal augmented plant (`[control.lqr]`).
    Lqr,
    /// LMI synthesis over the uncertainty box (`[control.lmi]`).
    Lmi,
}

impl GainSource {
    /// The scenario keyword of this source.
    pub fn as_str(self) -> &'static str {
        match self {
            GainSource::Robust => "robust",
            GainSource::PerAxis => "per-axis",
            GainSource::Given => "given",
            GainSource::Lqr => "lqr",
            GainSource::Lmi => "lmi",
        }
    }
}

/// The design of one agent's control law (eq. 27).
#[derive(Debug, Clone, PartialEq)]
pub struct AgentDesign {
    /// Agent number, 1..=N.
    pub agent: usize,
    /// Nominal parameters γ°.
    pub nominal: AgentParameters,
    /// Uncertainty box W.
    pub uncertainty: UncertaintyBox,
    /// `Ā°_i` (eq. 26), size n(m+3).
    pub augmented_a: Mat<f64>,
    /// `B̄°_i` (eq. 26), n(m+3) × n.
    pub augmented_b: Mat<f64>,
    /// `K_i = [K_i1 K_i2]`, n × n(m+3).
    pub gain: Mat<f64>,
    /// How `gain` was obtained.
    pub gain_source: GainSource,
    /// The requested poles (`None` for a given gain).
    pub requested_poles: Option<Vec<Complex>>,
    /// Eigenvalues of `Ā°_i + B̄°_i K_i`, sorted (computed after an exact power-of-two
    /// balancing, [`crate::place::closed_loop_poles`]).
    pub achieved_poles: Vec<Complex>,
    /// Largest relative distance of an achieved pole from its requested one
    /// ([`crate::place::worst_pole_match`]); at most `control.pole_tolerance` in any
    /// design returned.
    pub max_relative_pole_error: Option<f64>,
    /// Condition number of the closed-loop eigenvector matrix, when placement reports it.
    pub eigenvector_condition: Option<f64>,
    /// What the LMI synthesis proved of `gain` (`None` for every other source).
    pub synthesis: Option<SynthesisFigures>,
}

impl AgentDesign {
    /// `K_i1`, the n × 2n state-feedback block acting on `x̂_i = col(ζ_i, v_i)`.
    pub fn state_gain(&self) -> Mat<f64> {
        let n = self.gain.nrows();
        self.gain.as_ref().subcols(0, 2 * n).to_owned()
    }

    /// `K_i2`, the n × n(m+1) block acting on the compensator state `z_i`.
    pub fn compensator_gain(&self) -> Mat<f64> {
        let n = self.gain.nrows();
        let cols = self.gain.ncols() - 2 * n;
        self.gain.as_ref().subcols(2 * n, cols).to_owned()
    }

    /// `max Re λ(Ā°_i + B̄°_i K_i)`: negative iff the nominal loop is Hurwitz.
    pub fn nominal_spectral_abscissa(&self) -> f64 {
        self.achieved_poles
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Every matrix of the scheme for one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Name of the scenario.
    pub scenario_name: String,
    /// Position dimension n.
    pub dimension: usize,
    /// Path order m.
    pub order: usize,
    /// The virtual leader.
    pub exosystem: Exosystem,
    /// `χ` of eq. (10), (m+1)×(m+1), symmetric positive definite.
    pub chi: Mat<f64>,
    /// Relative residual of eq. (10) at `chi`.
    pub riccati_residual: f64,
    /// Observer gain `L = I_n ⊗ (χ π^T)` of eq. (11), n(m+1) × n.
    pub observer_gain: Mat<f64>,
    /// Observer coupling gain μ (eq. 12).
    pub observer_mu: f64,
    /// Estimator gain μ' (eq. 15).
    pub estimator_mu: f64,
    /// Controller sample time, seconds.
    pub sample_time: f64,
    /// The internal model (eq. 24).
    pub internal_model: InternalModel,
    /// Formation offsets `r_fi`.
    pub offsets: Vec<Vec<f64>>,
    /// Per-agent designs, agent 1 first.
    pub agents: Vec<AgentDesign>,
}

/// Why a design could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The observer Riccati equation (10) has no usable solution.
    #[error("observer Riccati equation (10): {0}")]
    Riccati(#[from] CareError),
    /// Pole placement failed for an agent.
    #[error("pole placement for agent {agent}: {source}")]
    Placement {
        /// Agent number (1-based).
        agent: usize,
        /// Why placement failed.
        source: PlaceError,
    },
    /// An eigenvalue computation did not converge.
    #[error("closed-loop spectrum of agent {agent}: {source}")]
    Spectrum {
        /// Agent number (1-based).
        agent: usize,
        /// The eigenvalue failure.
        source: EigenError,
    },
    /// The placed gain misses a requested pole by more than `control.pole_tolerance`, or
    /// leaves the nominal loop `Ā°_i + B̄°_i K_i` not Hurwitz.
    #[error(
        "pole placement ({method}) for agent {agent} missed the requested poles: pole {} was \
         placed at {}, relative error {} (control.pole_tolerance = {}); nominal loop {}; \
         eigenvector matrix cond(X) = {}, ‖K‖₂ = {}. The requested spectrum is too \
         ill-conditioned to place in f64: fewer repeated or widely spread complex poles, \
         slower (smaller) poles, placement = \"per-axis\", or a larger \
         control.pole_tolerance can help",
        fmt_pole(.requested), fmt_pole(.achieved), short(*.relative_error), short(*.tolerance),
        hurwitz_text(*.spectral_abscissa), .eigenvector_condition.map_or("unknown".to_string(), short),
        short(*.gain_norm)
    )]
    PolesMissed {
        /// Agent number (1-based).
        agent: usize,
        /// `"robust"` or `"per-axis"`.
        method: &'static str,
        /// The worst-placed requested pole.
        requested: Complex,
        /// The achieved pole matched to it.
        achieved: Complex,
        /// Their relative distance `|μ − λ| / |λ|`.
        relative_error: f64,
        /// `control.pole_tolerance`.
        tolerance: f64,
        /// `max Re λ(Ā°_i + B̄°_i K_i)` of the achieved loop.
        spectral_abscissa: f64,
        /// `cond₂` of the closed-loop eigenvector matrix reported by placement (`None`
        /// when it is not known, e.g. a defective per-axis loop).
        eigenvector_condition: Option<f64>,
        /// `‖K_i‖₂`.
        gain_norm: f64,
    },
    /// The LQR problem of `[control.lqr]` has no stabilizing solution (e.g. Q leaves an
    /// unstable mode of the augmented plant unobserved) or the solver failed.
    #[error(
        "LQR of agent {agent} ([control.lqr]): {source}; the weights must make every \
         unstable mode of Ā° visible in Q (detectability of (Q, Ā°))"
    )]
    Lqr {
        /// Agent number (1-based).
        agent: usize,
        /// The Riccati solver's verdict.
        source: CareError,
    },
    /// The LMI synthesis of `[control.lmi]` produced no gain.
    #[error("LMI gain synthesis for agent {agent} ([control.lmi]): {source}")]
    Synthesis {
        /// Agent number (1-based).
        agent: usize,
        /// Why.
        source: SynthesisFailure,
    },
    /// An LQR or synthesized gain leaves the nominal loop not Hurwitz (a numerical
    /// failure of its solver, never accepted).
    #[error(
        "the {method} gain of agent {agent} does not stabilize its nominal loop: pole {} has \
         real part {} ≥ 0 (‖K‖₂ = {})",
        fmt_pole(.worst_pole), short(.worst_pole.re), short(*.gain_norm)
    )]
    GainNotHurwitz {
        /// Agent number (1-based).
        agent: usize,
        /// `"lqr"` or `"lmi"`.
        method: &'static str,
        /// The achieved pole with the largest real part.
        worst_pole: Complex,
        /// `‖K_i‖₂`.
        gain_norm: f64,
    },
    /// The given `control.gain` does not make the nominal loop `Ā°_i + B̄°_i K_i` Hurwitz.
    #[error(
        "the given control.gain does not stabilize the nominal loop of agent {agent}: its \
         pole {} has real part {} ≥ 0 (‖K‖₂ = {}); a gain must make Ā° + B̄°K Hurwitz \
         before its robustness can be certified",
        fmt_pole(.worst_pole), short(.worst_pole.re), short(*.gain_norm)
    )]
    GivenGainNotHurwitz {
        /// Agent number (1-based).
        agent: usize,
        /// The achieved pole with the largest real part.
        worst_pole: Complex,
        /// `‖K_i‖₂`.
        gain_norm: f64,
    },
}

/// A number in short form: 4 significant digits, exponent notation outside [1e-3, 1e4).
fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e4).contains(&a) {
        let s = format!("{x:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{x:.3e}")
    }
}

fn fmt_pole(z: &Complex) -> String {
    if z.im == 0.0 {
        short(z.re)
    } else if z.im > 0.0 {
        format!("{}+{}i", short(z.re), short(z.im))
    } else {
        format!("{}-{}i", short(z.re), short(-z.im))
    }
}

fn hurwitz_text(abscissa: f64) -> String {
    if abscissa < 0.0 {
        format!("Hurwitz (spectral abscissa {})", short(abscissa))
    } else {
        format!("NOT Hurwitz (spectral abscissa {})", short(abscissa))
    }
}

/// `‖K‖₂` (largest singular value; the Frobenius norm if the SVD fails).
fn spectral_norm(k: &Mat<f64>) -> f64 {
    if k.nrows() == 0 || k.ncols() == 0 {
        return 0.0;
    }
    k.singular_values()
        .ok()
        .and_then(|s| s.first().copied())
        .unwrap_or_else(|| k.norm_l2())
}

fn spectral_abscissa_of(poles: &[Complex]) -> f64 {
    poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}

/// The acceptance check of one computed agent design (see the module docs).
///
/// # Errors
/// [`DesignError::PolesMissed`] or [`DesignError::GivenGainNotHurwitz`].
fn check_agent_design(d: &AgentDesign, tolerance: f64) -> Result<(), DesignError> {
    let abscissa = spectral_abscissa_of(&d.achieved_poles);
    match &d.requested_poles {
        None => {
            if abscissa < 0.0 {
                return Ok(());
            }
            let worst_pole = d
                .achieved_poles
                .iter()
                .copied()
                .max_by(|x, y| x.re.total_cmp(&y.re))
                .unwrap_or(Complex::new(f64::NAN, 0.0));
            let gain_norm = spectral_norm(&d.gain);
            Err(match d.gain_source {
                GainSource::Given | GainSource::Robust | GainSource::PerAxis => {
                    DesignError::GivenGainNotHurwitz {
                        agent: d.agent,
                        worst_pole,
                        gain_norm,
                    }
                }
                GainSource::Lqr | GainSource::Lmi => DesignError::GainNotHurwitz {
                    agent: d.agent,
                    method: d.gain_source.as_str(),
                    worst_pole,
                    gain_norm,
                },
            })
        }
        Some(requested) => {
            let worst = worst_pole_match(requested, &d.achieved_poles);
            let relative_error = worst.map_or(f64::INFINITY, |w| w.relative_error);
            if relative_error <= tolerance && abscissa < 0.0 {
                return Ok(());
            }
            let nan = Complex::new(f64::NAN, 0.0);
            Err(DesignError::PolesMissed {
                agent: d.agent,
                method: d.gain_source.as_str(),
                requested: worst.map_or(nan, |w| w.requested),
                achieved: worst.map_or(nan, |w| w.achieved),
                relative_error,
                tolerance,
                spectral_abscissa: abscissa,
                eigenvector_condition: d.eigenvector_condition.filter(|c| c.is_finite()),
                gain_norm: spectral_norm(&d.gain),
            })
        }
    }
}

/// `χ` of eq. (10) and its relative residual, for path order `m`.
///
/// # Errors
/// [`CareError`] from the Riccati solver (cannot happen for the observable pair
/// (π, ξ), but the solver's verdict is passed on rather than assumed).
pub fn observer_riccati(exosystem: &Exosystem) -> Result<(Mat<f64>, f64), CareError> {
    let k = exosystem.order + 1;
    let a = exosystem.xi.transpose().to_owned();
    let b = exosystem.pi.transpose().to_owned();
    let q = Mat::<f64>::identity(k, k);
    let r = Mat::<f64>::identity(1, 1);
    let solution = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())?;
    Ok((solution.x, solution.relative_residual))
}

/// Runs the whole design for a validated scenario, with no LMI synthesizer: a
/// `[control.lmi]` scenario is refused with [`DesignError::Synthesis`]
/// ([`SynthesisFailure::Unavailable`]); `coreg_certify::synthesis::design` runs those.
///
/// # Errors
/// As [`design_with`].
pub fn design(scenario: &Scenario) -> Result<Design, DesignError> {
    design_with(scenario, &NoSynthesizer)
}

/// Runs the whole design for a validated scenario; `synthesizer` supplies the gain of
/// every agent design of a `[control.lmi]` scenario.
///
/// # Errors
/// [`DesignError`] naming the agent: the Riccati solver or pole placement fails (e.g.
/// poles that cannot be dealt to the axes for `per-axis`), the achieved poles miss the
/// requested ones by more than `control.pole_tolerance` or the nominal loop is not
/// Hurwitz ([`DesignError::PolesMissed`]), or a given gain does not make the nominal
/// loop Hurwitz ([`DesignError::GivenGainNotHurwitz`]); the LQR has no stabilizing
/// solution ([`DesignError::Lqr`]); the synthesizer finds no gain
/// ([`DesignError::Synthesis`]); an LQR or synthesized gain is not Hurwitz on the nominal
/// loop ([`DesignError::GainNotHurwitz`]).
pub fn design_with(
    scenario: &Scenario,
    synthesizer: &dyn GainSynthesizer,
) -> Result<Design, DesignError> {
    let (n, m) = (scenario.dimension, scenario.order());
    let exosystem = Exosystem::from_coefficients(&scenario.path);
    let (chi, riccati_residual) = observer_riccati(&exosystem)?;
    let chi_pi_t = &chi * exosystem.pi.transpose();
    let observer_gain = block_diag_repeat(n, chi_pi_t.as_ref());
    let internal_model = InternalModel::new(n, m);

    let mut agents: Vec<AgentDesign> = Vec::with_capacity(scenario.agent_count());
    for (i, spec) in scenario.agents.iter().enumerate() {
        let agent = i + 1;
        if let Some(same) = agents
            .iter()
            .find(|d| d.nominal == spec.nominal && d.uncertainty == spec.uncertainty)
        {
            agents.push(AgentDesign {
                agent,
                ..same.clone()
            });
            continue;
        }
        let (a, b) = augmented_plant(n, m, spec.nominal, &internal_model);
        let placement_error = |source| DesignError::Placement { agent, source };
        // The spectrum of Ā° + B̄°K for a gain that placement did not measure.
        let measured = |gain: &Mat<f64>| {
            closed_loop_poles(a.as_ref(), b.as_ref(), gain.as_ref()).map_err(
                |source| match source {
                    PlaceError::Eigen(source) => DesignError::Spectrum { agent, source },
                    source => DesignError::Placement { agent, source },
                },
            )
        };
        let mut synthesis = None;
        // Placement already reports the closed-loop spectrum it achieved (recomputed from
        // Ā° + B̄°K by the placement routine itself); a given gain needs it computed here.
        let (gain, source, requested, rel_err, cond, achieved) = match &scenario.control.gain_design
        {
            GainDesign::Robust { poles } => {
                let p = place(a.as_ref(), b.as_ref(), poles).map_err(placement_error)?;
                (
                    p.gain,
                    GainSource::Robust,
                    Some(poles.clone()),
                    Some(p.max_relative_pole_error),
                    Some(p.eigenvector_condition),
                    p.achieved_poles,
                )
            }
            GainDesign::PerAxis { poles } => {
                let (axis_a, axis_b) = axis_plant(m, spec.nominal);
                let p = place_per_axis(axis_a.as_ref(), axis_b.as_ref(), n, poles)
                    .map_err(placement_error)?;
                (
                    assemble_block_gain(n, m, &p.axis_gains).map_err(placement_error)?,
                    GainSource::PerAxis,
                    Some(poles.clone()),
                    Some(p.max_relative_pole_error),
                    p.eigenvector_condition,
                    p.achieved_poles,
                )
            }
            GainDesign::Given { gain } => (
                gain.clone(),
                GainSource::Given,
                None,
                None,
                None,
                measured(gain)?,
            ),
            GainDesign::Lqr { q, r } => {
                let gain = lqr_gain(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                    .map_err(|source| DesignError::Lqr { agent, source })?;
                let achieved = measured(&gain)?;
                (gain, GainSource::Lqr, None, None, None, achieved)
            }
            GainDesign::Lmi(lmi) => {
                let problem = SynthesisProblem {
                    agent,
                    dimension: n,
                    order: m,
                    nominal: spec.nominal,
                    uncertainty: spec.uncertainty,
                    internal_model: &internal_model,
                    augmented_a: &a,
                    augmented_b: &b,
                    spec: lmi,
                };
                let found = synthesizer
                    .synthesize(&problem)
                    .map_err(|source| DesignError::Synthesis { agent, source })?;
                synthesis = Some(found.figures);
                let achieved = measured(&found.gain)?;
                (found.gain, GainSource::Lmi, None, None, None, achieved)
            }
        };
        // The loop that ships: the achieved poles of the original-coordinate
        // Ā° + B̄°K. Robust placement and a given gain measured exactly that matrix
        // already; per-axis placement measured its axis blocks, so the full loop is
        // measured and matched again here.
        let (achieved, rel_err) = match (source, &requested) {
            (GainSource::PerAxis, Some(req)) => {
                let full = closed_loop_poles(a.as_ref(), b.as_ref(), gain.as_ref())
                    .map_err(|source| DesignError::Placement { agent, source })?;
                let err = worst_pole_match(req, &full).map_or(f64::INFINITY, |w| w.relative_error);
                (full, Some(err))
            }
            _ => (achieved, rel_err),
        };
        let computed = AgentDesign {
            agent,
            nominal: spec.nominal,
            uncertainty: spec.uncertainty,
            augmented_a: a,
            augmented_b: b,
            gain,
            gain_source: source,
            requested_poles: requested,
            achieved_poles: achieved,
            max_relative_pole_error: rel_err,
            eigenvector_condition: cond,
            synthesis,
        };
        check_agent_design(&computed, scenario.control.pole_tolerance)?;
        agents.push(computed);
    }

    Ok(Design {
        scenario_name: scenario.name.clone(),
        dimension: n,
        order: m,
        exosystem,
        chi,
        riccati_residual,
        observer_gain,
        observer_mu: scenario.observer_mu,
        estimator_mu: scenario.estimator_mu,
        sample_time: scenario.control.sample_time,
        internal_model,
        offsets: scenario.offsets.clone(),
        agents,
    })
}

#[cfg(test)]
#[path = "design_tests.rs"]
mod tests;
