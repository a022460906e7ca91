//! The interface through which an LMI gain synthesizer supplies a robust gain.
//!
//! Solving LMIs is `coreg-certify`'s job (the only crate that links an SDP solver), but
//! the gain is part of the [`crate::Design`]. [`crate::design_with`] therefore asks a
//! [`GainSynthesizer`] for the gain of every agent design of a `[control.lmi]` scenario,
//! handing it the nominal augmented plant, the uncertainty box and the synthesis
//! specification ([`SynthesisProblem`]); the design then checks the returned gain like
//! any other (nominal loop Hurwitz) and records what the synthesizer proved
//! ([`SynthesisFigures`]). [`crate::design()`] uses [`NoSynthesizer`], which refuses.

use crate::internal_model::{AgentParameters, InternalModel};
use crate::scenario::{LmiSynthesisSpec, UncertaintyBox};
use faer::Mat;

/// Everything a synthesizer needs for one agent design.
#[derive(Debug, Clone, Copy)]
pub struct SynthesisProblem<'a> {
    /// Agent number (1-based) of the first agent with this design.
    pub agent: usize,
    /// Position dimension n.
    pub dimension: usize,
    /// Path order m.
    pub order: usize,
    /// Nominal parameters γ°.
    pub nominal: AgentParameters,
    /// The uncertainty box W.
    pub uncertainty: UncertaintyBox,
    /// The internal model (eq. 24), to build the plant at other parameters.
    pub internal_model: &'a InternalModel,
    /// `Ā°` (eq. 26).
    pub augmented_a: &'a Mat<f64>,
    /// `B̄°` (eq. 26).
    pub augmented_b: &'a Mat<f64>,
    /// `[control.lmi]`.
    pub spec: &'a LmiSynthesisSpec,
}

/// What the synthesizer proved of the gain it returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthesisFigures {
    /// The box scale s the synthesis covered: one Lyapunov function `xᵀY⁻¹x` decays at
    /// `decay_rate` at every vertex of s·W (checked in f64).
    pub box_scale: f64,
    /// The decay rate proved over s·W, 1/s.
    pub decay_rate: f64,
    /// `‖K‖₂`.
    pub gain_norm: f64,
    /// The certified peak input per unit initial error: `‖u(t)‖₂ ≤ this · ‖x̄(0)‖₂` for
    /// all t ≥ 0 and every w in s·W, from the invariant ellipsoids of `xᵀY⁻¹x`
    /// (`√(λ_max(KYKᵀ)/λ_min(Y))`, at least `‖K‖₂`; docs/model.md §M6).
    pub peak_input_per_unit_error: f64,
    /// The number of SDPs solved.
    pub solves: usize,
}

/// A synthesized gain and what was proved of it.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesizedGain {
    /// `K`, n × n(m+3).
    pub gain: Mat<f64>,
    /// The figures the synthesizer verified.
    pub figures: SynthesisFigures,
}

/// Why a synthesizer returned no gain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthesisFailure {
    /// No synthesizer was supplied ([`crate::design()`] alone cannot solve LMIs).
    #[error(
        "this scenario asks for LMI synthesis, which needs the SDP solver of coreg-certify \
         (coreg_certify::synthesis::design); coreg_design::design cannot run it"
    )]
    Unavailable,
    /// The LMIs are infeasible even at the least demanding setting searched.
    #[error("no gain exists within the constraints: {reason}")]
    Infeasible {
        /// What was tried, in words.
        reason: String,
    },
    /// The solver failed, or what it returned failed the independent f64 check.
    #[error("the synthesis failed: {reason}")]
    Failed {
        /// What failed, in words.
        reason: String,
    },
}

/// A source of LMI-synthesized gains.
pub trait GainSynthesizer {
    /// The gain for one agent design.
    ///
    /// # Errors
    /// [`SynthesisFailure`] when no gain satisfies the specification or the solve failed.
    fn synthesize(
        &self,
        problem: &SynthesisProblem<'_>,
    ) -> Result<SynthesizedGain, SynthesisFailure>;
}

/// The synthesizer of [`crate::design()`]: refuses every request
/// ([`SynthesisFailure::Unavailable`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoSynthesizer;

impl GainSynthesizer for NoSynthesizer {
    fn synthesize(&self, _: &SynthesisProblem<'_>) -> Result<SynthesizedGain, SynthesisFailure> {
        Err(SynthesisFailure::Unavailable)
    }
}
