//! The sampled-data controller law: the discretization every generated controller and
//! the reference implementation share, and the constant tables it needs.
//!
//! Each agent's compensator (eqs. 12, 15, 27) runs at sample instants `t_k` with step
//! `h = t_{k+1} − t_k` (given at run time), its inputs held over the step (zero-order
//! hold). Per axis `a`, with `ℓ = χ π^T ∈ R^{m+1}` (eq. 11), leader-path slot 0 of each
//! axis block being the path estimate `r_i = Π η_i`, `d_i = Σ_{j=0..N} a_ij` the agent's
//! total link weight this sample (leader included) and `d'_i = Σ_{j=1..N} a_ij` its
//! agent-link weight:
//!
//! ```text
//! ê_i      = ζ_i − r_i − r_fi                                        (eq. 27)
//! u_i      = K1 col(ζ_i, v_i) + K2 z_i                               (eq. 27, from the state at t_k)
//! η_{i,a} ← E(h) η_{i,a} + μ ψ(μ d_i, h) Σ_j a_ij (r_{j,a} − r_{i,a})    (eq. 12, j = 0..N)
//! ζ_i      ← ζ_i + h v_i + μ' φ(μ' d'_i, h) Σ_j a_ij (ζ_j − ζ_i − p_ji)  (eq. 15, j = 1..N)
//! z_{i,a}  ← E(h) z_{i,a} + g(h) ê_{i,a}                              (eq. 27)
//! ```
//!
//! where `E(h) = e^{ξ h}` (entries `h^{c−r}/(c−r)!` for `c ≥ r`), `F(h) = ∫_0^h e^{ξ s} ds`
//! (entries `h^{c−r+1}/(c−r+1)!`), `g(h) = F(h) e_{m+1}`, and the two *coupling
//! responses*
//!
//! ```text
//! ψ(c, h) = ∫_0^h e^{(ξ − c ℓ π) s} ds ℓ ∈ R^{m+1},      φ(c, h) = ∫_0^h e^{−c s} ds = (1 − e^{−c h})/c.
//! ```
//!
//! **Where the law comes from.** Over one step, write the agent's own state as its free
//! motion plus a deviation: `η_i(t_k + s) = e^{ξ s} η_i(t_k) + w(s)`. If the neighbours'
//! messages move like the agent's own prediction (the disagreement `r_j − r_i` held at its
//! sampled value), eq. 12 gives `w' = (ξ − μ d_i ℓ π) w + μ ℓ Σ_j a_ij (r_j − r_i)(t_k)`,
//! `w(0) = 0`, so `w(h) = μ ψ(μ d_i, h) Σ_j a_ij (r_j − r_i)(t_k)`: the leader's free
//! motion is exact and the agent's **own coupling is integrated exactly**; only the
//! neighbours' messages are held. The estimator is treated the same way (free motion
//! `ζ_i + s v_i`, own coupling `−μ' d'_i` exact). Consequences, each checked by a test:
//! - the consensus manifold is exact: with every disagreement zero, η_i follows the
//!   leader exactly and ζ_i − p_i stays constant under constant velocity;
//! - the estimator step `I − μ' diag(φ_i) L` has non-negative entries and unit row sums
//!   (`μ' φ_i d'_i = 1 − e^{−μ' d'_i h} < 1`) for **every** h, so the pseudo-position
//!   disagreement never grows (forward Euler needed `h μ' d'_i < 2`);
//! - an agent that hears only the leader has observer error step `E − c ψ(c, h) π`,
//!   which for m = 0 is exactly `e^{−c h}`.
//!
//! **Error order.** The internal-model update is the *exact* zero-order-hold
//! discretization (error 0 for held ê). The observer and estimator updates are exact for
//! the free motion and for the agent's own coupling, and hold the neighbours' relative
//! messages over the step: local error O(h²) in the neighbour terms, global O(h). The
//! control is held over the step, as the plant's zero-order-hold input. What is certified
//! about the resulting discrete error dynamics is in `certify::network` (observer and
//! estimator, exact discrete monodromy at h) and `certify::sampled` (each agent's loop).
//!
//! **Evaluation without libm.** E, F and g are polynomials in h. ψ and φ are computed by
//! [`held_input_response`]: a degree-[`TAYLOR_DEGREE`] Taylor series of the augmented
//! exponential after scaling by 2^{-s} (‖·‖₁ ≤ 1/2), then s squarings — additions and
//! multiplications only, so the generated `no_std` code runs the same algorithm with no
//! transcendental function.

use crate::design::Design;
use crate::linalg::to_rows;

/// The constants of the sampled-data law, as plain numbers (what codegen formats).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerTables {
    /// Position dimension n.
    pub dimension: usize,
    /// Path order m.
    pub order: usize,
    /// Number of agents N.
    pub agent_count: usize,
    /// Observer coupling μ.
    pub observer_mu: f64,
    /// Estimator gain μ'.
    pub estimator_mu: f64,
    /// The design's sample time (the generated crate's default step).
    pub sample_time: f64,
    /// `ℓ = χ π^T` (m+1 entries), the per-axis observer injection (eq. 11).
    pub observer_injection: Vec<f64>,
    /// `1/j!` for `j = 0..=m+1`, the coefficients of `E(h)` and `F(h)`.
    pub inverse_factorials: Vec<f64>,
    /// Distinct gain sets `(K1, K2)` as arrays of rows.
    pub gains: Vec<GainTable>,
    /// Per agent (index 0 = agent 1): which entry of `gains` it uses.
    pub agent_gain: Vec<usize>,
    /// Per agent: the formation offset `r_fi`.
    pub offsets: Vec<Vec<f64>>,
}

/// One gain set `K = [K1 K2]`.
#[derive(Debug, Clone, PartialEq)]
pub struct GainTable {
    /// `K1`, n × 2n, acting on `col(ζ, v)`.
    pub state_gain: Vec<Vec<f64>>,
    /// `K2`, n × n(m+1), acting on `z`.
    pub compensator_gain: Vec<Vec<f64>>,
}

impl ControllerTables {
    /// Extracts the tables from a design.
    pub fn from_design(design: &Design) -> Self {
        let m = design.order;
        let observer_injection = (0..=m).map(|r| design.chi[(r, 0)]).collect();
        let mut inverse_factorials = Vec::with_capacity(m + 2);
        let mut f = 1.0;
        for j in 0..=m + 1 {
            if j > 0 {
                f /= j as f64;
            }
            inverse_factorials.push(f);
        }
        let mut gains: Vec<GainTable> = Vec::new();
        let mut agent_gain = Vec::with_capacity(design.agents.len());
        for agent in &design.agents {
            let table = GainTable {
                state_gain: to_rows(agent.state_gain().as_ref()),
                compensator_gain: to_rows(agent.compensator_gain().as_ref()),
            };
            let index = match gains.iter().position(|g| *g == table) {
                Some(k) => k,
                None => {
                    gains.push(table);
                    gains.len() - 1
                }
            };
            agent_gain.push(index);
        }
        Self {
            dimension: design.dimension,
            order: m,
            agent_count: design.agents.len(),
            observer_mu: design.observer_mu,
            estimator_mu: design.estimator_mu,
            sample_time: design.sample_time,
            observer_injection,
            inverse_factorials,
            gains,
            agent_gain,
            offsets: design.offsets.clone(),
        }
    }
}

/// Degree of the truncated Taylor series in [`held_input_response`]: with the scaled
/// argument's 1-norm ≤ 1/2 the truncation error is below `2^{-17}/17! ≈ 2e-20` relative.
pub const TAYLOR_DEGREE: usize = 16;

/// Largest number of halvings [`held_input_response`] applies (enough for any finite
/// f64 norm, whose exponent is at most 1024).
pub const MAX_HALVINGS: usize = 1100;

/// `(e^{A h}, ∫_0^h e^{A s} ds b)` for a k×k matrix `a` (row-major, `k*k` entries) and a
/// vector `b` (k entries): the free transition and the response to a held unit input of
/// `x' = A x + b u`, `x(0) = 0`.
///
/// Computed as in the module docs: the augmented matrix `[[A, b], [0, 0]] h` is scaled
/// by `2^{-s}` until its 1-norm is ≤ 1/2, its exponential taken from a degree
/// [`TAYLOR_DEGREE`] Taylor series, and then squared s times through the block identity
/// `(E, f)² = (E², E f + f)`. Additions and multiplications only (the generated
/// controllers run the same steps). Non-finite input gives non-finite output (never a
/// panic); `a.len() != b.len()²` is a caller bug and panics.
pub fn held_input_response(a: &[f64], b: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let k = b.len();
    assert_eq!(
        a.len(),
        k * k,
        "held_input_response: a must be k×k with k = b.len()"
    );
    // 1-norm of [[A h, b h], [0, 0]]: the largest column sum.
    let mut norm = 0.0f64;
    for c in 0..k {
        let col: f64 = (0..k).map(|r| a[r * k + c].abs()).sum();
        norm = norm.max(col);
    }
    norm = norm.max(b.iter().map(|x| x.abs()).sum());
    norm *= h.abs();
    let mut t = h;
    let mut halvings = 0;
    while norm > 0.5 && halvings < MAX_HALVINGS {
        norm *= 0.5;
        t *= 0.5;
        halvings += 1;
    }
    // Taylor series: E = Σ (A t)^j / j!, f = Σ A^j b t^{j+1}/(j+1)!.
    let mut e = vec![0.0; k * k];
    let mut term = vec![0.0; k * k];
    for i in 0..k {
        e[i * k + i] = 1.0;
        term[i * k + i] = 1.0;
    }
    let mut f: Vec<f64> = b.iter().map(|x| x * t).collect();
    let mut f_term = f.clone();
    let mut next = vec![0.0; k * k];
    let mut f_next = vec![0.0; k];
    for j in 1..=TAYLOR_DEGREE {
        let scale = t / j as f64;
        let f_scale = t / (j + 1) as f64;
        for r in 0..k {
            for c in 0..k {
                let mut acc = 0.0;
                for l in 0..k {
                    acc += term[r * k + l] * a[l * k + c];
                }
                next[r * k + c] = acc * scale;
            }
            let mut acc = 0.0;
            for l in 0..k {
                acc += a[r * k + l] * f_term[l];
            }
            f_next[r] = acc * f_scale;
        }
        core::mem::swap(&mut term, &mut next);
        core::mem::swap(&mut f_term, &mut f_next);
        for (x, y) in e.iter_mut().zip(&term) {
            *x += y;
        }
        for (x, y) in f.iter_mut().zip(&f_term) {
            *x += y;
        }
    }
    for _ in 0..halvings {
        for r in 0..k {
            let mut acc = f[r];
            for l in 0..k {
                acc += e[r * k + l] * f[l];
            }
            f_next[r] = acc;
            for c in 0..k {
                let mut acc = 0.0;
                for l in 0..k {
                    acc += e[r * k + l] * e[l * k + c];
                }
                next[r * k + c] = acc;
            }
        }
        core::mem::swap(&mut e, &mut next);
        core::mem::swap(&mut f, &mut f_next);
    }
    (e, f)
}

/// The observer's per-axis injection over one step, `μ ψ(μ d_i, h)` (module docs), for
/// path order `observer_injection.len() − 1`, observer gain `mu`, the agent's total link
/// weight `in_degree = d_i = Σ_{j=0..N} a_ij` and step `h`.
pub fn observer_step_injection(
    observer_injection: &[f64],
    mu: f64,
    in_degree: f64,
    h: f64,
) -> Vec<f64> {
    let k = observer_injection.len();
    let c = mu * in_degree;
    // A = ξ − c ℓ π: ones on the superdiagonal, −c ℓ in column 0.
    let mut a = vec![0.0; k * k];
    for r in 0..k {
        if r + 1 < k {
            a[r * k + r + 1] = 1.0;
        }
        a[r * k] -= c * observer_injection[r];
    }
    let (_, f) = held_input_response(&a, observer_injection, h);
    f.into_iter().map(|x| mu * x).collect()
}

/// The estimator's coupling factor over one step, `μ' φ(μ' d'_i, h)` (module docs), for
/// estimator gain `mu` and the agent's agent-link weight `in_degree = d'_i`.
pub fn estimator_step_gain(mu: f64, in_degree: f64, h: f64) -> f64 {
    let (_, f) = held_input_response(&[-mu * in_degree], &[1.0], h);
    mu * f[0]
}

/// `E(h) = e^{ξ h}` and `F(h) = ∫_0^h e^{ξ s} ds` for path order m, as dense
/// (m+1)×(m+1) arrays of rows (reference form of the polynomials above).
pub fn transition_matrices(order: usize, h: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let k = order + 1;
    let mut powers = vec![1.0; k + 1];
    let mut inv_fact = vec![1.0; k + 1];
    for j in 1..=k {
        powers[j] = powers[j - 1] * h;
        inv_fact[j] = inv_fact[j - 1] / j as f64;
    }
    let e = (0..k)
        .map(|r| {
            (0..k)
                .map(|c| {
                    if c >= r {
                        powers[c - r] * inv_fact[c - r]
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let f = (0..k)
        .map(|r| {
            (0..k)
                .map(|c| {
                    if c >= r {
                        powers[c - r + 1] * inv_fact[c - r + 1]
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    (e, f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exosystem::shift_matrix;
    use crate::linalg::expm;
    use faer::Mat;

    /// `(e^{Ah}, ∫_0^h e^{As} ds b)` by the Van Loan block exponential (Padé, nalgebra):
    /// an independent evaluation of what [`held_input_response`] computes.
    fn van_loan(a: &[f64], b: &[f64], h: f64) -> (Mat<f64>, Vec<f64>) {
        let k = b.len();
        let big = Mat::from_fn(k + 1, k + 1, |i, j| match (i < k, j < k) {
            (true, true) => a[i * k + j] * h,
            (true, false) => b[i] * h,
            _ => 0.0,
        });
        let ex = expm(big.as_ref());
        (
            ex.as_ref().submatrix(0, 0, k, k).to_owned(),
            (0..k).map(|i| ex[(i, k)]).collect(),
        )
    }

    /// `from_design` on a scenario with two nominal models over three agents (agents 1
    /// and 2 share one): every table against the design it came from.
    #[test]
    fn controller_tables_hold_the_design_and_share_equal_gains() {
        let text = include_str!("../../codegen/scenarios/n2m3.toml");
        let scenario = crate::scenario::Scenario::from_toml_str(text).expect("n2m3 scenario");
        let design = crate::design::design(&scenario).expect("n2m3 design");
        let t = ControllerTables::from_design(&design);
        let (n, m) = (2, 3);
        assert_eq!((t.dimension, t.order, t.agent_count), (n, m, 3));
        assert_eq!(t.sample_time, design.sample_time);
        assert_eq!(
            (t.observer_mu, t.estimator_mu),
            (design.observer_mu, design.estimator_mu)
        );
        // 1/j! for j = 0..=m+1, against exact literals (each within one rounding).
        let exact = [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0];
        assert_eq!(t.inverse_factorials.len(), m + 2);
        for (j, (&got, &want)) in t.inverse_factorials.iter().zip(&exact).enumerate() {
            assert!((got - want).abs() <= f64::EPSILON * want, "1/{j}! = {got}");
        }
        // ℓ is the first column of χ.
        assert_eq!(t.observer_injection.len(), m + 1);
        for r in 0..=m {
            assert_eq!(t.observer_injection[r], design.chi[(r, 0)]);
        }
        // Agents 1 and 2 (same nominal model) share gain set 0; agent 3 has its own.
        assert_eq!(t.agent_gain, vec![0, 0, 1]);
        assert_eq!(t.gains.len(), 2);
        for (i, agent) in design.agents.iter().enumerate() {
            let set = &t.gains[t.agent_gain[i]];
            assert_eq!(set.state_gain.len(), n);
            assert_eq!(set.compensator_gain.len(), n);
            for r in 0..n {
                assert_eq!(set.state_gain[r].len(), 2 * n);
                assert_eq!(set.compensator_gain[r].len(), n * (m + 1));
                for c in 0..2 * n {
                    assert_eq!(set.state_gain[r][c], agent.gain[(r, c)], "agent {i} K1");
                }
                for c in 0..n * (m + 1) {
                    assert_eq!(
                        set.compensator_gain[r][c],
                        agent.gain[(r, 2 * n + c)],
                        "agent {i} K2"
                    );
                }
            }
        }
        assert_ne!(t.gains[0], t.gains[1]);
        assert_eq!(t.offsets, design.offsets);
    }

    #[test]
    fn held_input_response_matches_the_van_loan_exponential() {
        // Seeded random matrices of growing norm (scaling and squaring engaged): the
        // relative error is bounded by a small multiple of eps · k · (squarings + degree).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for k in 1..6 {
            for &scale in &[0.01, 1.0, 30.0, 400.0] {
                // Stable-ish random A (shifted), so e^{Ah} does not overflow.
                let mut a: Vec<f64> = (0..k * k).map(|_| uniform() * scale).collect();
                for i in 0..k {
                    a[i * k + i] -= 1.5 * scale * k as f64;
                }
                let b: Vec<f64> = (0..k).map(|_| uniform()).collect();
                for &h in &[1e-3, 0.05, 0.3] {
                    let (e, f) = held_input_response(&a, &b, h);
                    let (e_ref, f_ref) = van_loan(&a, &b, h);
                    let norm_e = (0..k * k)
                        .map(|i| e_ref[(i / k, i % k)].abs())
                        .fold(1e-300, f64::max);
                    let norm_f = f_ref.iter().map(|x| x.abs()).fold(1e-300, f64::max);
                    for i in 0..k * k {
                        let d = (e[i] - e_ref[(i / k, i % k)]).abs();
                        assert!(
                            d <= 1e-12 * norm_e,
                            "k={k} scale={scale} h={h}: E off by {d:e}"
                        );
                    }
                    for i in 0..k {
                        let d = (f[i] - f_ref[i]).abs();
                        assert!(
                            d <= 1e-12 * norm_f,
                            "k={k} scale={scale} h={h}: f off by {d:e}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn estimator_gain_is_the_closed_form_phi() {
        for &(mu, d, h) in &[
            (10.0, 1.0, 1e-3),
            (10.0, 2.0, 0.1),
            (10.0, 3.0, 0.7),
            (1e3, 5.0, 2.0),
        ] {
            let c: f64 = mu * d;
            let phi = -(-c * h).exp_m1() / c;
            let got = estimator_step_gain(mu, d, h);
            assert!(
                (got - mu * phi).abs() <= 8.0 * f64::EPSILON * mu * phi,
                "{got} vs {}",
                mu * phi
            );
            // Row sums of I − μ' diag(φ) L stay non-negative for every h: μ' φ d' < 1.
            assert!(got * d < 1.0);
        }
        // No agent links: φ(0, h) = h (free integration of the velocity).
        assert!((estimator_step_gain(10.0, 0.0, 0.3) - 10.0 * 0.3).abs() <= 1e-15);
    }

    #[test]
    fn observer_injection_without_coupling_is_the_exosystem_integral() {
        // d_i = 0: ψ(0, h) = F(h) ℓ, the held-input integral of the free exosystem.
        for m in 0..6 {
            let ell: Vec<f64> = (0..=m).map(|r| 1.0 + r as f64 * 0.5).collect();
            let h = 0.2;
            let (_, f) = transition_matrices(m, h);
            let got = observer_step_injection(&ell, 3.0, 0.0, h);
            for r in 0..=m {
                let want: f64 = 3.0 * (0..=m).map(|c| f[r][c] * ell[c]).sum::<f64>();
                assert!((got[r] - want).abs() <= 1e-14 * (1.0 + want.abs()));
            }
        }
    }

    #[test]
    fn coupled_observer_injection_is_the_van_loan_integral_of_the_coupled_exosystem() {
        // d_i > 0 and m ≥ 1: ψ(c, h) = ∫_0^h e^{(ξ − c ℓ π) s} ds ℓ with π = e_1ᵀ, the
        // coupling in column 0 only. The matrix is built here from ξ and ℓ and integrated
        // by the Padé-based Van Loan exponential; both evaluations are accurate to a few
        // ε·k·‖(A h, ℓ h)‖ (here ≤ 2), so 64 ε k bounds their difference.
        for m in 1..6 {
            let k = m + 1;
            let ell: Vec<f64> = (0..k).map(|r| 1.0 + r as f64 * 0.5).collect();
            let (mu, d, h) = (3.0, 1.5, 0.2);
            let xi = shift_matrix(m);
            let a: Vec<f64> = (0..k * k)
                .map(|idx| {
                    let (r, c) = (idx / k, idx % k);
                    xi[(r, c)] - if c == 0 { mu * d * ell[r] } else { 0.0 }
                })
                .collect();
            let (_, want) = van_loan(&a, &ell, h);
            let got = observer_step_injection(&ell, mu, d, h);
            for r in 0..k {
                let w = mu * want[r];
                assert!(
                    (got[r] - w).abs() <= 64.0 * f64::EPSILON * k as f64 * (1.0 + w.abs()),
                    "m = {m}, row {r}: {} vs {w}",
                    got[r]
                );
            }
        }
    }

    #[test]
    fn leader_only_observer_error_is_exact_for_a_constant_path() {
        // m = 0 (ℓ = χ = 1): the error step E − c ψ π must be exactly e^{−c h}.
        for &(mu, d, h) in &[
            (10.0, 1.0, 0.001),
            (10.0, 1.0, 0.1),
            (10.0, 2.0, 1.0),
            (5.0, 0.5, 3.0),
        ] {
            let c: f64 = mu * d;
            let inj = observer_step_injection(&[1.0], mu, d, h);
            let step = 1.0 - d * inj[0];
            let exact = (-c * h).exp();
            assert!((step - exact).abs() <= 1e-14, "{step} vs {exact}");
        }
    }

    #[test]
    fn transition_polynomials_match_the_matrix_exponential() {
        for m in 0..7 {
            let h = 0.37;
            let k = m + 1;
            let (e, f) = transition_matrices(m, h);
            // Van Loan: exp([[ξ, I], [0, 0]] h) = [[E, F], [0, I]].
            let xi = shift_matrix(m);
            let big = Mat::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
                (true, true) => xi[(i, j)] * h,
                (true, false) if i == j - k => h,
                _ => 0.0,
            });
            let ex = expm(big.as_ref());
            for r in 0..k {
                for c in 0..k {
                    assert!((ex[(r, c)] - e[r][c]).abs() <= 1e-14 * (1.0 + e[r][c].abs()));
                    assert!((ex[(r, c + k)] - f[r][c]).abs() <= 1e-14 * (1.0 + f[r][c].abs()));
                }
            }
        }
    }
}
