//! Certification tests: the paper scenario certifies, deliberately bad scenarios are
//! reported (not crashed on), the per-axis Floquet reduction equals the full-size
//! monodromy, and random points inside the certified box are Hurwitz (falsification).

use super::network::{estimator_floquet, observer_floquet};
use super::*;
use coreg_design::design::design;
use coreg_design::linalg::{eigenvalues, expm, kron, spectral_abscissa, spectral_radius};
use coreg_design::rng::SplitMix64;
use coreg_design::scenario::Scenario;
use faer::Mat;
use sdp::SdpStatus;

/// The paper's scenario, as shipped.
pub(crate) const PAPER: &str = include_str!("../../specs/paper.toml");
/// The comparative scenario (docs/model.md §M11), as shipped.
pub(crate) const COMPARATIVE: &str = include_str!("../../specs/comparative.toml");

/// A necessary check over the 8 vertices at sample time `h` whose worst radius, at a
/// vertex, is `radius` (its rate `−ln ρ / h`): a report built by hand for a test.
pub(crate) fn vertex_check(h: f64, radius: f64) -> crate::sampled::NecessaryCheck {
    crate::sampled::NecessaryCheck {
        sample_time: h,
        worst_spectral_radius: radius,
        worst_w: [0.0; 3],
        worst_is_vertex: true,
        points_checked: 8,
        rate_per_second: -radius.ln() / h,
    }
}

/// The index and value of the largest of `values` (the first of equal ones; `(0, −∞)`
/// for none): the worst point of a check, recomputed by a test.
pub(crate) fn first_max(values: &[f64]) -> (usize, f64) {
    values
        .iter()
        .copied()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |m, (k, v)| if v > m.1 { (k, v) } else { m },
        )
}

/// The design and network of a scenario text the test requires to parse and design.
pub(crate) fn design_and_network(text: &str) -> (coreg_design::design::Design, Network) {
    let s = Scenario::from_toml_str(text).expect("the scenario parses");
    (design(&s).expect("the scenario designs"), s.network)
}

/// Options for tests of the continuous-time and network claims: the sampled-data LMI is
/// not solved (its own tests are in `sampled::tests` and `tests/simulate/sampled.rs`) and
/// the necessary and swarm checks use fewer points, so each certification is fast.
fn light() -> CertifyOptions {
    let d = CertifyOptions::default();
    CertifyOptions {
        sampled: sampled::SampledOptions {
            samples: 500,
            max_lmi_states: 0,
            ..d.sampled
        },
        swarm: swarm::SwarmOptions {
            points: 8,
            ..d.swarm
        },
        ..d
    }
}

fn certify_text(text: &str) -> Certification {
    certify_text_with(text, &light())
}

fn certify_text_with(text: &str, opts: &CertifyOptions) -> Certification {
    let s = Scenario::from_toml_str(text).unwrap();
    let d = design(&s).unwrap();
    certify(&d, &s.network, opts).unwrap()
}

fn verdict(c: &Certification, name_part: &str) -> (Verdict, String) {
    let claim = c
        .claims
        .iter()
        .find(|k| k.name.contains(name_part))
        .unwrap_or_else(|| panic!("no claim {name_part:?} in {:#?}", c.claims));
    (claim.verdict, claim.evidence.text())
}

/// The typed evidence of the claim whose name contains `name_part`.
fn evidence_of<'a>(c: &'a Certification, name_part: &str) -> &'a Evidence {
    &c.claims
        .iter()
        .find(|k| k.name.contains(name_part))
        .unwrap_or_else(|| panic!("no claim {name_part:?} in {:#?}", c.claims))
        .evidence
}

#[test]
fn paper_scenario_certifies() {
    let c = certify_text_with(PAPER, &CertifyOptions::default());
    assert!(c.all_pass(), "{:#?}", c.claims);
    // One design shared by the four agents: its four claims, then the network's and
    // the swarm's, each once, in report order.
    let all = vec![1, 2, 3, 4];
    let kinds: Vec<ClaimKind> = c.claims.iter().map(|c| c.kind.clone()).collect();
    assert_eq!(
        kinds,
        [
            ClaimKind::NominalHurwitz {
                agents: all.clone()
            },
            ClaimKind::VerticesHurwitz {
                agents: all.clone()
            },
            ClaimKind::QuadraticStability {
                agents: all.clone()
            },
            ClaimKind::SampledLoop { agents: all },
            ClaimKind::LeaderReachesEveryAgent,
            ClaimKind::AgentLinksUndirectedAndConnected,
            ClaimKind::ObserverConverges,
            ClaimKind::EstimatorConverges,
            ClaimKind::Swarm,
        ]
    );
    assert!(c.deployment.sample_time_certified);
    // The deployed controller: h_max below the necessary bound, rate set by the observer.
    let (h_max, _) = c.deployment.certified_sample_time_max.unwrap();
    let (h_nec, _) = c.deployment.necessary_sample_time_bound.unwrap();
    assert!(h_max >= 0.05 && h_max < h_nec, "{h_max} {h_nec}");
    let (rate, part) = c.deployment.predicted_rate.unwrap();
    assert_eq!(part, summary::Part::Observer);
    // The report states what was certified, at which h, with which parameters.
    let md = c.to_markdown();
    assert!(
        md.contains("Deployed controller at h = 0.001 s: CERTIFIED"),
        "{md}"
    );
    assert!(
        md.contains("μ = 10, μ' = 10") && md.contains("poles -5, -5.5"),
        "{md}"
    );
    assert!(
        (rate - c.network.observer.rate_per_second).abs() < 1e-2,
        "{rate}"
    );
    assert_eq!(c.robustness.len(), 1, "the four agents share one design");
    let r = &c.robustness[0];
    let cert = r.certificate.as_ref().unwrap();
    assert!(cert.decay_rate > 0.0 && cert.decay_rate <= r.rate_upper_bound);
    assert!(r.certified_scale >= 1.0 && r.certified_scale <= r.hurwitz_scale);
    // The observer radius against an independent dense monodromy, to its rounding bound
    // (the issue quotes ≈ 0.72 per 0.6 s period).
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    let (rho, tolerance) = independent_observer_radius(&d, &s.network);
    assert!(
        (c.network.observer.spectral_radius - rho).abs() <= tolerance,
        "{} vs {rho} ± {tolerance:.2e}",
        c.network.observer.spectral_radius
    );
    assert!(c.network.estimator.spectral_radius < 1.0);
}

#[test]
fn independent_check_confirms_the_certificate() {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    let c = certify(&d, &s.network, &light()).unwrap();
    let cert = c.robustness[0].certificate.as_ref().unwrap();
    let a = &d.agents[0];
    for m in vertex::vertex_closed_loops(&d, a, &a.uncertainty) {
        // Mᵀ P + P M + 2 α_P P ⪯ 0 (up to rounding) at every vertex.
        let lyap = m.transpose() * &cert.p + &cert.p * &m + &cert.p * (2.0 * cert.decay_rate);
        let sym = Mat::from_fn(lyap.nrows(), lyap.ncols(), |i, j| {
            0.5 * (lyap[(i, j)] + lyap[(j, i)])
        });
        let top = sym
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap()
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(top <= 1e-9 * cert.p.norm_l2(), "{top}");
    }
}

#[test]
fn random_points_inside_the_certified_box_are_hurwitz() {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    let c = certify(&d, &s.network, &light()).unwrap();
    let r = &c.robustness[0];
    let a = &d.agents[0];
    let b = a.uncertainty.scaled(r.certified_scale);
    let mut rng = SplitMix64(1477);
    let mut worst = f64::NEG_INFINITY;
    for _ in 0..3000 {
        let iv = b.intervals();
        let w: [f64; 3] = std::array::from_fn(|j| iv[j].lo + (iv[j].hi - iv[j].lo) * rng.uniform());
        let m = vertex::closed_loop_at(&d, a, w);
        worst = worst.max(spectral_abscissa(m.as_ref()).unwrap());
    }
    assert!(
        worst < 0.0,
        "a sampled point of s*·W is not Hurwitz: {worst}"
    );
}

#[test]
fn oversized_box_fails_at_a_named_vertex() {
    let text = PAPER.replace(
        "uncertainty = { g1 = [-1.0, 1.0], g2 = [-2.0, 2.0], g3 = [-1.0, 1.0] }",
        "uncertainty = { g1 = [-1.0, 1.0], g2 = [-2.0, 2.0], g3 = [-7.9, 1.0] }",
    );
    let c = certify_text(&text);
    let (v, evidence) = verdict(&c, "all vertices of W Hurwitz");
    assert_eq!(v, Verdict::Fail, "{evidence}");
    assert!(
        evidence.contains("Δγ3) = (") && evidence.contains("-7.9"),
        "{evidence}"
    );
    match evidence_of(&c, "all vertices of W Hurwitz") {
        Evidence::VerticesHurwitz {
            worst_w,
            spectral_abscissa,
            hurwitz_scale,
            ..
        } => {
            // γ3 = 8 − 7.9 = 0.1 at the worst vertex: the loop has lost most of its gain.
            assert_eq!(worst_w[2], -7.9);
            assert!(*spectral_abscissa >= 0.0, "{spectral_abscissa}");
            assert!(*hurwitz_scale < 1.0, "{hurwitz_scale}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(verdict(&c, "quadratic stability").0, Verdict::Fail);
    assert!(!c.all_pass());
}

/// The paper scenario with its uncertainty box W five times as large (and no true
/// uncertainty, which would lie outside it): between s* ≈ 4.46 and s_H ≈ 5.33 of the
/// paper's W, so every vertex is Hurwitz but no common P exists.
fn paper_with_five_times_the_box() -> String {
    PAPER.replace(
        "uncertainty = { g1 = [-1.0, 1.0], g2 = [-2.0, 2.0], g3 = [-1.0, 1.0] }",
        "uncertainty = { g1 = [-5.0, 5.0], g2 = [-10.0, 10.0], g3 = [-5.0, 5.0] }",
    )
    .replace(
        "true_uncertainty = [[0.5, -1.0, 0.3], [-0.8, 1.5, -0.6], [1.0, -2.0, 1.0], [-0.3, 0.7, -1.0]]",
        "",
    )
}

#[test]
fn hurwitz_vertices_without_a_common_lyapunov_function_are_not_certified() {
    let c = certify_text(&paper_with_five_times_the_box());
    assert_eq!(verdict(&c, "all vertices of W Hurwitz").0, Verdict::Pass);
    let (v, evidence) = verdict(&c, "quadratic stability");
    assert_eq!(v, Verdict::NotCertified, "{evidence}");
    assert!(
        evidence.contains("no common quadratic Lyapunov function"),
        "{evidence}"
    );
    assert!(
        matches!(
            evidence_of(&c, "quadratic stability"),
            Evidence::QuadraticStability {
                finding: QuadraticFinding::Infeasible | QuadraticFinding::VertexBound { .. },
                ..
            }
        ),
        "{evidence}"
    );
    let r = &c.robustness[0];
    assert!(r.certified_scale < 1.0 && r.hurwitz_scale >= 1.0);
    // With no certificate of W itself the s* search starts from its own solve at the
    // nominal point and still finds the paper's s* ≈ 4.46 (in units of the paper's W,
    // ±0.005 rounding), inside the bracket its bisection justifies, [s*, s*/(1 − τ*)].
    let tau = light().certified_scale_tolerance;
    let s_star = 5.0 * r.certified_scale;
    assert!(
        s_star - 0.005 <= 4.46 && 4.46 <= s_star / (1.0 - tau) + 0.005,
        "{s_star}"
    );
}

#[test]
fn the_reported_sdp_solves_are_the_solves_made() {
    // With the Clarabel-only backend every LMI solve sends exactly one `clarabel:` trace
    // line; the count an agent's robustness reports must be that number, whether the
    // s* search starts from the certificate of W (the paper) or from a solve of its own
    // (a box five times as large, with no certificate of W).
    use sdp::{LmiBackend, SolverTrace};
    use std::sync::{Arc, Mutex};
    for text in [PAPER.to_owned(), paper_with_five_times_the_box()] {
        let (d, _) = design_and_network(&text);
        let solves = Arc::new(Mutex::new(0usize));
        let sink = Arc::clone(&solves);
        let trace = SolverTrace::new(move |l| {
            if l.starts_with("clarabel: ") {
                *sink.lock().expect("not poisoned") += 1;
            }
        });
        let opts = CertifyOptions {
            solver: SolverOptions {
                lmi_backend: LmiBackend::ClarabelOnly,
                trace: Some(trace),
            },
            ..light()
        };
        let r = agent_robustness(&d, &d.agents[0], &opts).expect("eigenvalues");
        let made = *solves.lock().expect("not poisoned");
        assert!(made > 0);
        assert_eq!(r.sdp_solves, made, "{}", d.scenario_name);
    }
}

#[test]
fn an_agent_that_never_hears_anyone_fails_assumption_1() {
    // Agent 4's only link (G4: 3 — 4 and G6: 1 — 4) are redirected away from it.
    let text = PAPER
        .replace(
            "edges = [{ between = [3, 4] }]",
            "edges = [{ between = [2, 3] }]",
        )
        .replace(
            "edges = [{ between = [1, 4] }]",
            "edges = [{ between = [1, 3] }]",
        );
    let c = certify_text(&text);
    let (v, evidence) = verdict(&c, "Assumption 1");
    assert_eq!(v, Verdict::Fail);
    assert!(evidence.contains("agent 4"), "{evidence}");
    assert_eq!(verdict(&c, "Assumption 2").0, Verdict::Fail);
    assert_eq!(verdict(&c, "observer error converges").0, Verdict::Fail);
    // The isolated agent's pseudo-position never agrees with anyone's: its mode has
    // ρ = 1 exactly, which no margin lets pass (the old check compared ρ < 1 and
    // passed 0.9999999999999997).
    let (v, evidence) = verdict(&c, "pseudo-position disagreement converges");
    assert_eq!(v, Verdict::Fail, "{evidence}");
    assert!(evidence.contains("agent(s) 4 isolated"), "{evidence}");
    assert!(!c.deployment.sample_time_certified);
    assert!(c
        .deployment
        .failed_claims
        .iter()
        .any(|n| n.starts_with("pseudo-position")));
}

#[test]
fn a_directed_agent_link_fails_assumption_2() {
    let text = PAPER.replace(
        "edges = [{ between = [3, 4] }]",
        "edges = [{ from = 3, to = 4 }]",
    );
    let c = certify_text(&text);
    let (v, evidence) = verdict(&c, "Assumption 2");
    assert_eq!(v, Verdict::Fail);
    assert!(evidence.contains("directed agent link 3 → 4"), "{evidence}");
    assert_eq!(
        evidence_of(&c, "Assumption 2"),
        &Evidence::AgentLinksUndirectedAndConnected {
            // The fourth subgraph (index 3) holds the one-way link.
            directed_links: vec![crate::network::DirectedLink {
                subgraph: 3,
                from: 3,
                to: 4
            }],
            agent_components: vec![vec![1, 2, 3, 4]],
        }
    );
    assert_eq!(verdict(&c, "Assumption 1").0, Verdict::Pass);
}

#[test]
fn per_axis_floquet_equals_the_full_monodromy() {
    // Build the full n·N(m+1) observer error matrix I_N ⊗ Ξ − μ H ⊗ (L Π) directly.
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    let coreg_design::scenario::Network::Switching { subgraphs, dwell } = &s.network else {
        unreachable!()
    };
    let n_agents = d.agents.len();
    let lpi = &d.observer_gain * &d.exosystem.big_pi;
    let mut phi = Mat::<f64>::identity(n_agents * lpi.nrows(), n_agents * lpi.nrows());
    for g in subgraphs {
        let (_, h) = g.laplacian_and_leader_matrix();
        let m = kron(
            Mat::<f64>::identity(n_agents, n_agents).as_ref(),
            d.exosystem.big_xi.as_ref(),
        ) - kron(h.as_ref(), lpi.as_ref()) * d.observer_mu;
        phi = expm((m * *dwell).as_ref()) * &phi;
    }
    let full = spectral_radius(phi.as_ref()).unwrap();
    let per_axis = observer_floquet(&d, &s.network).unwrap().spectral_radius;
    assert!(
        (full - per_axis).abs() <= 1e-10 * full,
        "{full} vs {per_axis}"
    );
    let est = estimator_floquet(&d, &s.network).unwrap();
    assert!(est.spectral_radius < 1.0 && est.rate_per_second > 0.0);
}

#[test]
fn lmi_statuses_on_small_known_cases() {
    let stable = Mat::from_fn(2, 2, |i, j| [[-1.0, 2.0], [0.0, -3.0]][i][j]);
    let unstable = Mat::from_fn(2, 2, |i, j| [[0.5, 1.0], [0.0, -1.0]][i][j]);
    match lmi::common_lyapunov(std::slice::from_ref(&stable), 0.5).unwrap() {
        lmi::LmiOutcome::Certified(c) => {
            assert!(c.decay_rate >= 0.5 - 1e-6);
            // The default backend: the barrier finds it, Clarabel is not needed.
            assert_eq!(c.solver_status, SdpStatus::BarrierFeasible);
        }
        other => panic!("{other:?}"),
    }
    // An unstable matrix: infeasibility is Clarabel's certificate, never the barrier's.
    match lmi::common_lyapunov(&[unstable], 0.0).unwrap() {
        lmi::LmiOutcome::Infeasible { status } => assert!(
            matches!(
                status,
                SdpStatus::PrimalInfeasible | SdpStatus::AlmostPrimalInfeasible
            ),
            "{status:?}"
        ),
        other => panic!("{other:?}"),
    }
    // Rate above the spectral abscissa bound (−1) is infeasible.
    assert!(matches!(
        lmi::common_lyapunov(std::slice::from_ref(&stable), 1.5).unwrap(),
        lmi::LmiOutcome::Infeasible { .. }
    ));
    let invalid = lmi::LmiOutcome::SolverFailed {
        status: SdpStatus::InvalidData,
    };
    assert_eq!(lmi::common_lyapunov(&[], 0.0).unwrap(), invalid);
    let odd = Mat::<f64>::zeros(2, 3);
    assert_eq!(lmi::common_lyapunov(&[odd], 0.0).unwrap(), invalid);
    assert_eq!(
        lmi::common_lyapunov(std::slice::from_ref(&stable), f64::NAN).unwrap(),
        invalid
    );
    let search = lmi::max_decay_rate(
        std::slice::from_ref(&stable),
        1e-4,
        1e-3,
        &Default::default(),
    )
    .unwrap();
    let best = search.best.unwrap();
    assert!((best.decay_rate - 1.0).abs() < 2e-3, "{}", best.decay_rate);
    // A floor above the vertex bound (abscissa −1): refused before any solve.
    let refused = lmi::max_decay_rate(&[stable], 1.5, 1e-3, &Default::default()).unwrap();
    assert_eq!(refused.solves, 0);
    let Some(lmi::LmiOutcome::VertexBound { abscissa }) = refused.failure else {
        panic!("{:?}", refused.failure);
    };
    assert!((abscissa + 1.0).abs() <= 8.0 * f64::EPSILON, "{abscissa}");
}

#[test]
fn the_solver_backend_and_trace_are_options() {
    use sdp::{LmiBackend, SolverOptions};
    let stable = Mat::from_fn(2, 2, |i, j| [[-1.0, 2.0], [0.0, -3.0]][i][j]);
    let (trace, lines) = sdp::tests::collecting_trace();
    let clarabel_only = SolverOptions {
        lmi_backend: LmiBackend::ClarabelOnly,
        trace: Some(trace.clone()),
    };
    let outcome =
        lmi::common_lyapunov_with(std::slice::from_ref(&stable), 0.5, None, &clarabel_only)
            .unwrap();
    let lmi::LmiOutcome::Certified(c) = outcome else {
        panic!("{outcome:?}");
    };
    assert!(
        matches!(c.solver_status, SdpStatus::Solved | SdpStatus::AlmostSolved),
        "Clarabel, not the barrier: {:?}",
        c.solver_status
    );
    assert!(c.decay_rate >= 0.5 - 1e-6);
    {
        let seen = lines.lock().expect("not poisoned");
        assert_eq!(seen.len(), 1, "one Clarabel solve, no barrier: {seen:?}");
        assert!(seen[0].starts_with("clarabel: common-Lyapunov LMI (k = 2, 1 vertices"));
    }
    // The default backend traces the barrier's steps and never calls Clarabel here.
    let barrier = SolverOptions {
        trace: Some(trace),
        ..SolverOptions::default()
    };
    lines.lock().expect("not poisoned").clear();
    let outcome =
        lmi::common_lyapunov_with(std::slice::from_ref(&stable), 0.5, None, &barrier).unwrap();
    assert!(matches!(outcome, lmi::LmiOutcome::Certified(_)));
    let seen = lines.lock().expect("not poisoned");
    assert!(
        !seen.is_empty() && seen.iter().all(|l| l.starts_with("barrier: ")),
        "{seen:?}"
    );
    assert!(seen.last().is_some_and(|l| l.contains("feasible")));
}

const N3M6: &str = include_str!("../../specs/n3m6.toml");

#[test]
fn n3m6_certifies_at_scale_one_with_a_verified_p() {
    // Used to report a false PrimalInfeasible at scale 0 (conditioning) before balancing.
    let s = Scenario::from_toml_str(N3M6).unwrap();
    let d = design(&s).unwrap();
    let c = certify(&d, &s.network, &light()).unwrap();
    let (v, evidence) = verdict(&c, "quadratic stability");
    assert_eq!(v, Verdict::Pass, "{evidence}");
    let r = &c.robustness[0];
    assert!(r.certified_scale >= 1.0, "{}", r.certified_scale);
    let cert = r.certificate.as_ref().unwrap();
    let a = &d.agents[0];
    let vs = vertex::vertex_closed_loops(&d, a, &a.uncertainty);
    let (min_eig, max_vertex, rate) = lmi::verify_certificate(&vs, &cert.p).unwrap();
    assert!(min_eig > 0.0 && max_vertex < 0.0 && rate > 0.0);
    // Scale 0 (the nominal loop alone) is certified too, with no solver disagreement.
    let v0 = vertex::vertex_closed_loops(&d, a, &a.uncertainty.scaled(0.0));
    assert!(matches!(
        lmi::common_lyapunov(&v0, 1e-4).unwrap(),
        lmi::LmiOutcome::Certified(_)
    ));
}

#[test]
fn balancing_is_a_congruence_and_maps_certificates_back() {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    let a = &d.agents[0];
    let vs = vertex::vertex_closed_loops(&d, a, &a.uncertainty);
    let b = lmi::Balancing::from_vertex_mean(&vs);
    let k = vs[0].nrows();
    // T T⁻¹ = I.
    let id = &b.t * &b.t_inv - Mat::<f64>::identity(k, k);
    assert!(id.norm_max() < 1e-9, "{}", id.norm_max());
    // A certificate found for the balanced vertices maps back to one for the originals,
    // and the Lyapunov forms agree by congruence: T^T (M^T P + P M) T = M̃^T P̃ + P̃ M̃.
    let balanced: Vec<Mat<f64>> = vs.iter().map(|m| b.to_balanced(m)).collect();
    let lmi::LmiOutcome::Certified(c) = lmi::common_lyapunov(&balanced, 1.0).unwrap() else {
        panic!("balanced LMI not certified")
    };
    let p = b.to_original(&c.p);
    let (min_eig, max_vertex, rate) = lmi::verify_certificate(&vs, &p).unwrap();
    assert!(min_eig > 0.0 && max_vertex < 0.0, "{min_eig} {max_vertex}");
    assert!(
        (rate - c.decay_rate).abs() <= 1e-6 * c.decay_rate.max(1.0),
        "{rate} vs {}",
        c.decay_rate
    );
    for (m, mt) in vs.iter().zip(&balanced) {
        let orig = b.t.transpose() * (m.transpose() * &p + &p * m) * &b.t;
        let bal = mt.transpose() * &c.p + &c.p * mt;
        let scale = bal.norm_max().max(1.0);
        assert!((orig - bal).norm_max() <= 1e-8 * scale);
    }
}

#[test]
fn fixed_p_rate_agrees_with_a_bisection_on_that_p() {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    let a = &d.agents[0];
    let vs = vertex::vertex_closed_loops(&d, a, &a.uncertainty);
    let lmi::LmiOutcome::Certified(c) = lmi::common_lyapunov(&vs, 0.5).unwrap() else {
        panic!("not certified")
    };
    let exact = lmi::fixed_p_rate(&vs, &c.p).unwrap();
    let holds = |alpha: f64| {
        vs.iter().all(|m| {
            let l = m.transpose() * &c.p + &c.p * m + &c.p * (2.0 * alpha);
            let sym = Mat::from_fn(l.nrows(), l.ncols(), |i, j| 0.5 * (l[(i, j)] + l[(j, i)]));
            sym.self_adjoint_eigenvalues(faer::Side::Lower)
                .unwrap()
                .into_iter()
                .fold(f64::NEG_INFINITY, f64::max)
                <= 0.0
        })
    };
    let (lo, hi) = (0.0, 100.0);
    assert!(holds(lo) && !holds(hi));
    let lo = bisect(lo, hi, &holds);
    assert!(
        (exact - lo).abs() <= 1e-6 * exact,
        "{exact} vs bisection {lo}"
    );
    // The fixed-P scale prediction is exact on the affine family too.
    let nominal = vertex::closed_loop_at(&d, a, [0.0; 3]);
    let s_max = lmi::fixed_p_scale(&nominal, &vs, &c.p, 1e-4).unwrap();
    let at = |s: f64| {
        let v = vertex::vertex_closed_loops(&d, a, &a.uncertainty.scaled(s));
        lmi::fixed_p_rate(&v, &c.p).unwrap()
    };
    assert!(at(s_max * (1.0 - 1e-6)) >= 1e-4 * (1.0 - 1e-6) && at(s_max * (1.0 + 1e-3)) < 1e-4);
}

// ---------------------------------------------------------------------------------------
// s_H and s* pinned from both sides, and the observer radius against an independent
// monodromy. Everything independent is built here from the design's matrices and eq. 2
// with nalgebra (the code under test uses faer's eigensolvers and vertex.rs).
// ---------------------------------------------------------------------------------------

use nalgebra::DMatrix;
use std::sync::OnceLock;

/// The paper scenario's design and its certification with [`light`] options (the scale
/// searches use the default tolerances), computed once for the tests that read them.
fn paper_light() -> &'static (Scenario, Design, Certification) {
    static CELL: OnceLock<(Scenario, Design, Certification)> = OnceLock::new();
    CELL.get_or_init(|| {
        let s = Scenario::from_toml_str(PAPER).unwrap();
        let d = design(&s).unwrap();
        let c = certify(&d, &s.network, &light()).unwrap();
        (s, d, c)
    })
}

/// `M(w) = Ā(γ° + w) + B̄(γ° + w) K` built from the design's nominal matrices and eq. 2,
/// independently of `vertex::closed_loop_at`: only the velocity rows `n..2n` depend on γ
/// (`v_i' = γ1 p_i + γ2 v_i + γ3 u_i`, `u = K x`), so the deviation adds Δγ1 at
/// `(n+i, i)`, Δγ2 at `(n+i, n+i)` and `Δγ3 K_i` (row i of K) to row `n+i`.
fn independent_closed_loop(a: &AgentDesign, w: [f64; 3]) -> DMatrix<f64> {
    let n = a.gain.nrows();
    let k = a.gain.ncols();
    let nominal = &a.augmented_a + &a.augmented_b * &a.gain;
    let mut m = DMatrix::from_fn(k, k, |i, j| nominal[(i, j)]);
    for i in 0..n {
        m[(n + i, i)] += w[0];
        m[(n + i, n + i)] += w[1];
        for j in 0..k {
            m[(n + i, j)] += w[2] * a.gain[(i, j)];
        }
    }
    m
}

/// The 8 corners of `s·W`, each parameter at `s·lo` or `s·hi` (order irrelevant here).
fn independent_vertices(a: &AgentDesign, s: f64) -> Vec<DMatrix<f64>> {
    let iv = [a.uncertainty.g1, a.uncertainty.g2, a.uncertainty.g3];
    (0..8)
        .map(|corner: usize| {
            let w: [f64; 3] = std::array::from_fn(|j| {
                s * if corner >> j & 1 == 1 {
                    iv[j].hi
                } else {
                    iv[j].lo
                }
            });
            independent_closed_loop(a, w)
        })
        .collect()
}

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// The largest vertex spectral abscissa of `s·W`, from nalgebra's Schur form.
fn worst_vertex_abscissa(a: &AgentDesign, s: f64) -> f64 {
    independent_vertices(a, s)
        .into_iter()
        .flat_map(|m| {
            m.complex_eigenvalues()
                .iter()
                .map(|z| z.re)
                .collect::<Vec<_>>()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Bound on the rounding error of a computed eigenvalue of M: a backward-stable Francis
/// iteration returns the exact eigenvalues of `M + E`, `‖E‖₂ ≤ c·k·ε·‖M‖_F` (c = 10
/// covers the Householder and Givens constants for k ≤ 24), moved by at most κ(λ)‖E‖.
/// The vertex loops here are well conditioned (the paper's cond(X) is below 1e3 at the
/// nominal point, see `place::tests::paper_plant_knv`), so κ ≤ 1e3 is assumed, and any
/// abscissa further from 0 than this has a certain sign.
fn abscissa_rounding(a: &AgentDesign, s: f64) -> f64 {
    independent_vertices(a, s)
        .iter()
        .map(|m| 10.0 * m.nrows() as f64 * f64::EPSILON * m.norm() * 1e3)
        .fold(0.0, f64::max)
}

#[test]
fn hurwitz_scale_is_pinned_from_both_sides_by_independent_eigenvalues() {
    let (_, d, c) = paper_light();
    let opts = light();
    let a = &d.agents[0];
    let s_h = c.robustness[0].hurwitz_scale;
    // The search returns the lower end `lo` of a bracket [lo, hi] with a Hurwitz `lo`, a
    // non-Hurwitz `hi` and `hi − lo ≤ τ·hi`, so `hi ≤ lo/(1 − τ) < lo·(1 + 2τ)` for τ ≤ ½:
    // s_H(1 − 2τ) must be Hurwitz and s_H(1 + 2τ) past the boundary.
    let tau = opts.scale_tolerance;
    let below = s_h * (1.0 - 2.0 * tau);
    let above = s_h * (1.0 + 2.0 * tau);
    let (lo_abs, hi_abs) = (
        worst_vertex_abscissa(a, below),
        worst_vertex_abscissa(a, above),
    );
    assert!(
        lo_abs < -abscissa_rounding(a, below),
        "s_H = {s_h}: a vertex of {below}·W is not Hurwitz ({lo_abs})"
    );
    assert!(
        hi_abs > abscissa_rounding(a, above),
        "s_H = {s_h}: every vertex of {above}·W is Hurwitz ({hi_abs})"
    );
    // An independent search for the first loss of stability along t·W, t ∈ [0, 8]
    // (8 = γ3°/|min Δγ3|, where γ3 reaches 0): a scan of 800 points (spacing 0.01, finer
    // than the 0.125 of the code's 64-point grid) and a bisection to the last bit.
    let limit = a.nominal.g3 / -a.uncertainty.g3.lo;
    assert_eq!(limit, 8.0);
    let hurwitz = |t: f64| worst_vertex_abscissa(a, t) < 0.0;
    let first_bad = (1..=800)
        .map(|k| limit * k as f64 / 800.0)
        .find(|&t| !hurwitz(t))
        .expect("the paper loop loses stability before γ3 reaches 0");
    let (lo, hi) = (first_bad - limit / 800.0, first_bad);
    let lo = bisect(lo, hi, &hurwitz);
    let reference = lo;
    // The code's s_H is the lower end of a bracket of relative width τ around the same
    // boundary: reference·(1 − τ) ≤ s_H ≤ reference (the boundary itself is located to
    // the rounding of the abscissa divided by its slope, ≪ τ).
    assert!(
        s_h <= reference * (1.0 + 1e-9) && s_h >= reference * (1.0 - tau),
        "s_H = {s_h} vs independent {reference}"
    );
    // The figure quoted in the docs, s_H ≈ 5.33, to its two decimals (±0.005 rounding);
    // the independent boundary is exact to far better than that.
    assert!((reference - 5.33).abs() <= 0.005, "{reference}");
}

/// `true` if `Q` is positive definite by a successful Cholesky factorization (which, in
/// f64, proves `Q + E ≻ 0` for a tiny E; the margins asserted below exceed it).
fn cholesky_ok(q: &DMatrix<f64>) -> bool {
    let sym = (q + q.transpose()) * 0.5;
    sym.cholesky().is_some()
}

#[test]
fn certified_scale_is_pinned_from_both_sides_by_the_lmi() {
    let (_, d, c) = paper_light();
    let opts = light();
    let a = &d.agents[0];
    let r = &c.robustness[0];
    let s_star = r.certified_scale;
    // The s* bisection stops with a certified `lo` and an uncertified `hi`,
    // `hi − lo ≤ τ*·hi`, so as for s_H the LMI must be feasible at s*(1 − 2τ*) and not at
    // s*(1 + 2τ*) (> hi).
    let tau = opts.certified_scale_tolerance;
    let below = independent_vertices(a, s_star * (1.0 - 2.0 * tau));
    let lmi::LmiOutcome::Certified(cert) = lmi::common_lyapunov(
        &below.iter().map(to_faer).collect::<Vec<_>>(),
        opts.strictness,
    )
    .unwrap() else {
        panic!(
            "s* = {s_star}: the LMI is not certified at {}·W",
            s_star * (1.0 - 2.0 * tau)
        )
    };
    // Independent f64 check of the returned P (nalgebra's Cholesky, vertex matrices built
    // here): P ≻ 0 and −(MᵀP + PM) ≻ 0 at every vertex.
    let p = DMatrix::from_fn(cert.p.nrows(), cert.p.ncols(), |i, j| cert.p[(i, j)]);
    assert!(cholesky_ok(&p), "P is not positive definite");
    for m in &below {
        let lyap = m.transpose() * &p + &p * m;
        assert!(cholesky_ok(&(-lyap)), "MᵀP + PM is not negative definite");
    }
    let above = independent_vertices(a, s_star * (1.0 + 2.0 * tau));
    let outcome = lmi::common_lyapunov(
        &above.iter().map(to_faer).collect::<Vec<_>>(),
        opts.strictness,
    )
    .expect("an infeasible LMI is a status, not an error");
    assert!(
        !matches!(outcome, lmi::LmiOutcome::Certified(_)),
        "s* = {s_star}: the LMI is still certified at {}·W: {outcome:?}",
        s_star * (1.0 + 2.0 * tau)
    );
    // The figure quoted in the docs, s* ≈ 4.46 (±0.005 rounding), lies in the bracket the
    // bisection justifies, [s*, s*/(1 − τ*)].
    assert!(
        s_star - 0.005 <= 4.46 && 4.46 <= s_star / (1.0 - tau) + 0.005,
        "{s_star}"
    );
    assert!(s_star <= r.hurwitz_scale);
}

/// The paper text with the `[network]` section's subgraphs replaced by one subgraph per
/// entry of `subgraphs` (each an `edges = [...]` line), dwell 0.1 s.
pub(super) fn paper_with_subgraphs(subgraphs: &[&str]) -> String {
    let start = PAPER.find("[network]").expect("paper has a network");
    let end = PAPER.find("[observer]").expect("paper has an observer");
    let mut net = String::from("[network]\ndwell = 0.1\n");
    for s in subgraphs {
        net.push_str("[[network.subgraphs]]\n");
        net.push_str(s);
        net.push('\n');
    }
    net.push('\n');
    format!("{}{net}{}", &PAPER[..start], &PAPER[end..])
}

#[test]
fn agents_hearing_only_each_other_fail_both_assumptions_by_name() {
    // Union 0 → 1, 0 → 2, 1 — 2, 3 — 4: agents 3 and 4 have incoming edges, but only
    // from each other; the agents' union has the components {1, 2} and {3, 4}.
    let c = certify_text(&paper_with_subgraphs(&[
        "edges = [{ from = 0, to = 1 }]",
        "edges = [{ between = [1, 2] }]",
        "edges = [{ from = 0, to = 2 }]",
        "edges = [{ between = [3, 4] }]",
    ]));
    assert_eq!(c.network.unreachable_agents, vec![3, 4]);
    let (v, evidence) = verdict(&c, "Assumption 1");
    assert_eq!(v, Verdict::Fail);
    assert_eq!(evidence, "not reachable from the leader: agents 3, 4");
    assert_eq!(
        evidence_of(&c, "Assumption 1"),
        &Evidence::LeaderReachesEveryAgent {
            unreachable: vec![3, 4]
        }
    );
    assert_eq!(c.network.agent_components_text(), "{1, 2} {3, 4}");
    let (v, evidence) = verdict(&c, "Assumption 2");
    assert_eq!(v, Verdict::Fail);
    assert_eq!(
        evidence,
        "agents' union is disconnected: components {1, 2} {3, 4}"
    );
}

#[test]
fn a_reversed_leader_edge_is_refused_by_the_reader() {
    // An agent → leader edge cannot reach certification: the leader never receives.
    let text = PAPER.replace(
        "edges = [{ from = 0, to = 1 }]",
        "edges = [{ from = 1, to = 0 }]",
    );
    match Scenario::from_toml_str(&text) {
        Err(coreg_design::scenario::ScenarioError::Invalid { problems }) => {
            assert_eq!(problems.len(), 1, "{problems:?}");
            assert_eq!(
                problems[0].to_string(),
                "network.subgraphs[0].edges[0].to: points into node 0: the leader never receives"
            );
        }
        other => panic!("a reversed leader edge was not refused: {other:?}"),
    }
}

#[test]
fn a_directed_chain_reaches_every_agent_but_fails_assumption_2() {
    // 0 → 1 → 2 → 3 → 4, one directed edge per subgraph: only agent 1 hears the leader,
    // every agent is reachable, and each agent link lacks its reverse.
    let c = certify_text(&paper_with_subgraphs(&[
        "edges = [{ from = 0, to = 1 }]",
        "edges = [{ from = 1, to = 2 }]",
        "edges = [{ from = 2, to = 3 }]",
        "edges = [{ from = 3, to = 4 }]",
    ]));
    assert!(c.network.unreachable_agents.is_empty());
    assert_eq!(
        verdict(&c, "Assumption 1"),
        (Verdict::Pass, "every agent is reachable".to_owned())
    );
    let (v, evidence) = verdict(&c, "Assumption 2");
    assert_eq!(v, Verdict::Fail);
    assert_eq!(
        evidence,
        "subgraph 2 has directed agent link 1 → 2 without its reverse; \
         subgraph 3 has directed agent link 2 → 3 without its reverse; \
         subgraph 4 has directed agent link 3 → 4 without its reverse"
    );
}

#[test]
fn an_agent_hearing_only_an_unreachable_agent_is_unreachable() {
    // 0 → 1, 4 → 3, 3 → 2: agent 2 hears only 3, 3 hears only 4, 4 hears no one.
    let c = certify_text(&paper_with_subgraphs(&[
        "edges = [{ from = 0, to = 1 }]",
        "edges = [{ from = 4, to = 3 }]",
        "edges = [{ from = 3, to = 2 }]",
    ]));
    assert_eq!(c.network.unreachable_agents, vec![2, 3, 4]);
    let (v, evidence) = verdict(&c, "Assumption 1");
    assert_eq!(v, Verdict::Fail);
    assert_eq!(evidence, "not reachable from the leader: agents 2, 3, 4");
    let (v, evidence) = verdict(&c, "Assumption 2");
    assert_eq!(v, Verdict::Fail);
    assert_eq!(
        evidence,
        "subgraph 2 has directed agent link 4 → 3 without its reverse; \
         subgraph 3 has directed agent link 3 → 2 without its reverse; \
         agents' union is disconnected: components {1} {2, 3, 4}"
    );
}

/// The continuous observer-error monodromy radius of `network`, computed densely and
/// independently of `network::monodromy` (which multiplies per-component blocks), with
/// a bound on the difference of two f64 evaluations of it. Per axis the error matrix of
/// subgraph g is `M_g = I_N ⊗ ξ − μ H_g ⊗ (ℓ e₁ᵀ)`, `ℓ = χ e₁`, `H_g = L_g + diag(a_i0)`
/// assembled here from the edge list; `Φ = e^{M_K τ} ⋯ e^{M_1 τ}`.
fn independent_observer_radius(
    d: &Design,
    network: &coreg_design::scenario::Network,
) -> (f64, f64) {
    let coreg_design::scenario::Network::Switching { subgraphs, dwell } = network else {
        panic!("a switching network is expected")
    };
    let n_agents = d.agents.len();
    let k = d.order + 1;
    let size = n_agents * k;
    let xi = &d.exosystem.xi;
    let ell: Vec<f64> = (0..k).map(|r| d.chi[(r, 0)]).collect();
    let u = f64::EPSILON / 2.0;
    let mut phi = DMatrix::<f64>::identity(size, size);
    let mut factor_norms = Vec::new();
    let mut exponent_norms = Vec::new();
    for g in subgraphs {
        let mut h = DMatrix::<f64>::zeros(n_agents, n_agents);
        for e in &g.edges {
            h[(e.to - 1, e.to - 1)] += e.weight;
            if e.from > 0 {
                h[(e.to - 1, e.from - 1)] -= e.weight;
            }
        }
        let m = DMatrix::from_fn(size, size, |row, col| {
            let (i, r) = (row / k, row % k);
            let (j, c) = (col / k, col % k);
            let own = if i == j { xi[(r, c)] } else { 0.0 };
            let coupling = if c == 0 {
                d.observer_mu * h[(i, j)] * ell[r]
            } else {
                0.0
            };
            own - coupling
        }) * *dwell;
        exponent_norms.push(m.norm());
        let e = m.exp();
        factor_norms.push(e.norm());
        phi = e * phi;
    }
    let ev = phi.complex_eigenvalues();
    let lambda = ev
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap();
    let rho = lambda.norm();
    // Condition number κ(λ) = ‖x‖‖y‖/|yᴴx| of the dominant eigenvalue, from the right and
    // left null vectors of Φ − λI (the singular vectors of its smallest singular value).
    let shifted = phi.map(|x| nalgebra::Complex::new(x, 0.0))
        - DMatrix::<nalgebra::Complex<f64>>::identity(size, size) * lambda;
    let svd = shifted.svd(true, true);
    let smallest = svd.singular_values.argmin().0;
    let x = svd.v_t.as_ref().unwrap().row(smallest).adjoint();
    let y = svd.u.as_ref().unwrap().column(smallest).into_owned();
    let kappa = x.norm() * y.norm() / y.dotc(&x).norm();
    // Rounding of one evaluation of Φ (Frobenius norms): a scaling-and-squaring Padé
    // exponential has forward error ≲ c·n·u·‖Mτ‖·‖e^{Mτ}‖, a matrix product adds
    // c·n·u·‖A‖‖B‖, propagated through the other factors; c = 10 covers the constants for
    // n ≤ 24. The computed eigenvalue then moves by ≤ κ(λ)·(‖δΦ‖ + c·n·u·‖Φ‖) (the
    // Francis iteration's backward error). The code under test and this function make
    // independent errors of this size, hence the factor 2.
    let c = 10.0 * size as f64 * u;
    let product: f64 = factor_norms.iter().product();
    let delta_phi: f64 = exponent_norms
        .iter()
        .map(|mn| c * (1.0 + mn) * product)
        .sum();
    let tolerance = 2.0 * kappa * (delta_phi + c * phi.norm());
    (rho, tolerance)
}

#[test]
fn the_observer_radius_equals_an_independent_dense_monodromy() {
    let (s, d, c) = paper_light();
    let (rho, tolerance) = independent_observer_radius(d, &s.network);
    let reported = &c.network.observer;
    assert_eq!(reported.radius.method, network::RadiusMethod::ExactDense);
    assert!(
        (reported.spectral_radius - rho).abs() <= tolerance,
        "reported {} vs independent {rho} (tolerance {tolerance:.2e})",
        reported.spectral_radius
    );
    // The tolerance is a rounding bound, not a band: it is far below the third decimal
    // of the issue's ≈ 0.72 per 0.6 s period, which the value also matches.
    assert!(tolerance < 1e-9, "{tolerance}");
    assert!((rho - 0.72).abs() < 0.005, "{rho}");
    assert!((reported.period - 0.6).abs() <= 4.0 * f64::EPSILON);
}

/// The scenario's minimum rate reaches the network certificate: the paper observer's
/// discrete rate is −ln ρ / T = −ln 0.7219 / 0.6 s ≈ 0.54 1/s, so a required 1 1/s fails
/// the observer claim and 0.3 1/s passes it (the default 0.01 1/s would pass both).
#[test]
fn the_minimum_rate_option_decides_the_observer_claim() {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    for (minimum_rate, passes) in [(0.3, true), (1.0, false)] {
        let opts = CertifyOptions {
            minimum_rate,
            ..light()
        };
        let c = certify(&d, &s.network, &opts).unwrap();
        assert_eq!(c.network.options.min_rate, minimum_rate);
        let (v, evidence) = verdict(&c, "observer error converges");
        assert_eq!(
            v == Verdict::Pass,
            passes,
            "r_min = {minimum_rate}: {evidence}"
        );
    }
}

/// The scan ends at the cap it is given: on the paper agent every vertex stays Hurwitz up
/// to s_H ≈ 5.332 (pinned independently above), so a cap of 5 is returned exactly, a cap
/// of 8 gives s_H itself, and a nominal point that is not Hurwitz gives 0. A scan that
/// stepped past its cap (or off the uniform grid `s_max·k/grid`) would bisect to s_H
/// instead of returning 5.
#[test]
fn the_hurwitz_scan_stops_at_its_cap() {
    let (_, d, _) = paper_light();
    let a = &d.agents[0];
    let opts = CertifyOptions::default();
    let capped = largest_hurwitz_scale(d, a, 5.0, opts.scale_grid, opts.scale_tolerance).unwrap();
    assert_eq!(capped, 5.0);
    let full = largest_hurwitz_scale(d, a, 8.0, opts.scale_grid, opts.scale_tolerance).unwrap();
    assert!(
        (full - 5.332).abs() < 5.332 * 2.0 * opts.scale_tolerance,
        "{full}"
    );
    // A single grid step: the bisection alone brackets the boundary from [0, 8].
    let one = largest_hurwitz_scale(d, a, 8.0, 1, opts.scale_tolerance).unwrap();
    assert!(
        (one - full).abs() <= 2.0 * opts.scale_tolerance * full,
        "{one} vs {full}"
    );
}

/// A vertex on the imaginary axis (spectral abscissa exactly 0) is not Hurwitz.
#[test]
fn a_vertex_on_the_imaginary_axis_is_not_hurwitz() {
    let at = |alpha: f64| vertex::AgentVertices {
        agent: 1,
        vertices: vec![vertex::VertexSpectrum {
            w: [0.0; 3],
            eigenvalues: vec![coreg_design::linalg::Complex::new(alpha, 1.0)],
            spectral_abscissa: alpha,
        }],
        worst: 0,
    };
    assert!(!at(0.0).all_hurwitz());
    assert!(!at(1e-300).all_hurwitz());
    assert!(at(-1e-300).all_hurwitz());
}

/// The lower end after sixty halvings of `[lo, hi]` keeping `holds(lo)` and `!holds(hi)`
/// (a bracket of relative width 2^-60, below f64 resolution of the boundary).
fn bisect(mut lo: f64, mut hi: f64, holds: &dyn Fn(f64) -> bool) -> f64 {
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The plain-text and Markdown reports carry every claim with its verdict and evidence,
/// the closing count, and mark exactly the worst vertex (the one the vertex claim names).
#[test]
fn the_reports_carry_every_claim_and_mark_the_worst_vertex() {
    let (_, _, c) = paper_light();
    let text = c.to_text();
    for claim in &c.claims {
        let head = format!("{:<14} {}\n", claim.verdict.as_str(), claim.name);
        let body = format!("{:<14} {}\n", "", claim.evidence.text());
        assert!(text.contains(&(head + &body)), "{}: {text}", claim.name);
    }
    let passed = c
        .claims
        .iter()
        .filter(|x| x.verdict == Verdict::Pass)
        .count();
    assert!(text.ends_with(&format!("\n{passed} of {} claims pass\n", c.claims.len())));
    let markdown = c.to_markdown();
    let r = &c.robustness[0];
    let marked: Vec<&str> = markdown.lines().filter(|l| l.contains("(worst)")).collect();
    assert_eq!(marked.len(), 1, "{marked:?}");
    assert!(marked[0].starts_with(&format!("| {} (worst) |", r.vertices.worst)));
}

/// The stable finding ids of the paper's claims: the three claim kinds with several
/// possible reasons carry theirs, the others none.
#[test]
fn the_paper_claims_carry_their_finding_ids() {
    let (_, _, c) = paper_light();
    let finding = |part: &str| {
        c.claims
            .iter()
            .find(|k| k.name.contains(part))
            .unwrap_or_else(|| panic!("no claim {part:?}"))
            .evidence
            .finding()
    };
    assert_eq!(finding("quadratic stability"), Some("certified"));
    // The light options solve no sampled-data LMI (`max_lmi_states = 0`).
    assert_eq!(finding("sampled-data loop"), Some("not_attempted"));
    assert_eq!(finding("swarm interconnection"), Some("checked"));
    assert_eq!(finding("Assumption 1"), None);
    assert_eq!(finding("nominal closed loop"), None);
}

#[test]
fn the_input_gain_scale_limit_is_where_gamma3_can_reach_zero() {
    use coreg_design::scenario::Interval;
    let w = |lo: f64, hi: f64| Interval { lo, hi };
    // γ3° = 8 with Δγ3 ∈ [−1, 2]: γ3° + s·Δγ3 reaches 0 at s = 8/1 (the lower end moves
    // it toward 0); γ3° = −8 with the same box: at s = 8/2 (the upper end does).
    assert_eq!(input_gain_scale_limit(8.0, w(-1.0, 2.0), 100.0), 8.0);
    assert_eq!(input_gain_scale_limit(-8.0, w(-1.0, 2.0), 100.0), 4.0);
    // Capped; and a box that only pushes away from 0 never reaches it: the cap.
    assert_eq!(input_gain_scale_limit(8.0, w(-1.0, 2.0), 5.0), 5.0);
    assert_eq!(input_gain_scale_limit(8.0, w(0.5, 2.0), 5.0), 5.0);
    assert_eq!(input_gain_scale_limit(-8.0, w(-1.0, -0.5), 5.0), 5.0);
    assert_eq!(input_gain_scale_limit(8.0, w(0.0, 2.0), 5.0), 5.0);
    // (γ3° = 0 never reaches this: the scenario refuses it, `agents.nominal.g3`.)
}

/// Sample-time figures with the given certified step and nothing else found.
fn sample_times(certified_max: Option<(f64, summary::Part)>) -> deployed::SampleTimeFigures {
    deployed::SampleTimeFigures {
        certified_max,
        necessary_bound: None,
        candidates_checked: 0,
    }
}

#[test]
fn a_fix_names_a_smaller_certified_step_only_when_there_is_one() {
    let lower = sample_times(Some((0.05, summary::Part::Swarm)));
    assert_eq!(
        fix_at_h(&lower, 0.1, "redesign"),
        "lower the sample time to at most 0.05 s (the largest certified step that divides \
         the dwell; limited by the swarm interconnection); otherwise: redesign"
    );
    // Not smaller than h (equal, or larger), or none: only the rest.
    assert_eq!(fix_at_h(&lower, 0.05, "redesign"), "redesign");
    assert_eq!(fix_at_h(&lower, 0.01, "redesign"), "redesign");
    assert_eq!(fix_at_h(&sample_times(None), 0.1, "redesign"), "redesign");
    // A passing claim carries no fix; any other verdict does.
    let evidence = Evidence::NominalHurwitz {
        spectral_abscissa: -1.0,
    };
    for (verdict, fixed) in [
        (Verdict::Pass, false),
        (Verdict::Fail, true),
        (Verdict::NotCertified, true),
    ] {
        let c = claim(ClaimKind::Swarm, "n", "t", verdict, evidence.clone()).with_fix("do it");
        assert_eq!(c.fix.is_some(), fixed, "{verdict:?}");
        assert_eq!((c.name.as_str(), c.test.as_str()), ("n", "t"));
    }
}

#[test]
fn agents_differing_in_their_box_or_gain_alone_are_certified_apart() {
    // The paper's four identical agents with agent 3's box and agent 4's gain changed:
    // three distinct designs, each with its own robustness figures and sampled loop.
    let (s, d, _) = paper_light();
    let mut d = d.clone();
    d.agents[2].uncertainty.g2.hi += 0.1;
    d.agents[3].gain[(0, 0)] *= 1.01;
    let c = certify(&d, &s.network, &light()).expect("certifies");
    let groups: Vec<Vec<usize>> = c.robustness.iter().map(|r| r.agents.clone()).collect();
    assert_eq!(groups, [vec![1, 2], vec![3], vec![4]]);
    assert_eq!(c.sampled.len(), 3);
    assert_eq!(
        c.provenance
            .poles
            .iter()
            .map(|(m, _)| m.clone())
            .collect::<Vec<_>>(),
        groups
    );
}

#[test]
fn verdicts_and_claim_kinds_have_their_documented_names_and_agents() {
    use ClaimKind::*;
    assert_eq!(
        [Verdict::Pass, Verdict::Fail, Verdict::NotCertified].map(Verdict::as_str),
        ["PASS", "FAIL", "NOT CERTIFIED"]
    );
    let agents = vec![2, 3];
    let kinds = [
        (
            NominalHurwitz {
                agents: agents.clone(),
            },
            "nominal_hurwitz",
        ),
        (
            VerticesHurwitz {
                agents: agents.clone(),
            },
            "vertices_hurwitz",
        ),
        (
            QuadraticStability {
                agents: agents.clone(),
            },
            "quadratic_stability",
        ),
        (
            SampledLoop {
                agents: agents.clone(),
            },
            "sampled_loop",
        ),
        (LeaderReachesEveryAgent, "assumption_1"),
        (AgentLinksUndirectedAndConnected, "assumption_2"),
        (ObserverConverges, "observer"),
        (EstimatorConverges, "estimator"),
        (Swarm, "swarm"),
    ];
    for (i, (kind, id)) in kinds.iter().enumerate() {
        assert_eq!(kind.as_str(), *id);
        let want: &[usize] = if i < 4 { &agents } else { &[] };
        assert_eq!(kind.agents(), want, "{id}");
    }
}

#[test]
fn a_certification_passes_only_when_every_claim_does() {
    // The paper's light certification with every claim marked passing passes; one claim
    // failing, or only not certified, and it does not.
    let (_, _, c) = paper_light();
    let mut c = c.clone();
    for claim in &mut c.claims {
        claim.verdict = Verdict::Pass;
    }
    assert!(c.all_pass());
    for other in [Verdict::Fail, Verdict::NotCertified] {
        let mut one = c.clone();
        one.claims[3].verdict = other;
        assert!(!one.all_pass(), "{other:?}");
    }
}

#[test]
fn a_fixed_p_certifies_a_box_only_where_all_its_conditions_hold() {
    // The paper's certificate P (rate α_P at s = 1) certifies W itself; not a box beyond
    // s_H ≈ 5.33 (a vertex is not Hurwitz there), not with a rate above its own, and not
    // as −P (not positive definite).
    let (_, d, c) = paper_light();
    let a = &d.agents[0];
    let cert = c.robustness[0].certificate.as_ref().expect("certified");
    let p = &cert.p;
    let rate = cert.decay_rate;
    assert!(p_certifies(d, a, 1.0, p, 0.5 * rate).expect("eigenvalues"));
    assert!(!p_certifies(d, a, 8.0, p, 0.0).expect("eigenvalues"));
    assert!(!p_certifies(d, a, 1.0, p, 2.0 * rate + 1.0).expect("eigenvalues"));
    let minus = p * -1.0;
    assert!(!p_certifies(d, a, 1.0, &minus, 0.0).expect("eigenvalues"));
}

#[test]
fn stretch_returns_the_confirmed_prediction_or_bisects_above_its_lower_end() {
    // `stretch`'s contract: the exact limit λ of a fixed P (`lmi::fixed_p_scale`), shrunk
    // by half the scale tolerance, when P certifies it and it is not below `lo`; `hi` when
    // P certifies `hi`; otherwise a bisection on [lo, hi] ending with hi − lo ≤ tol·hi,
    // so its result lies only somewhere in [λ(1 − tol), λ]. The confirmed prediction is
    // exactly λ(1 − tol/2) (to rounding), which a bisection on [0, hi] would reach only by
    // chance: with tol = 10⁻² and five brackets, the result says the prediction was taken.
    let (_, d, c) = paper_light();
    let a = &d.agents[0];
    let p = &c.robustness[0].certificate.as_ref().expect("certified").p;
    let opts = CertifyOptions {
        scale_tolerance: 1e-2,
        ..light()
    };
    let tol = opts.scale_tolerance;
    let nominal = vertex::closed_loop_at(d, a, [0.0; 3]);
    let unit = vertex_closed_loops(d, a, &a.uncertainty);
    let limit = lmi::fixed_p_scale(&nominal, &unit, p, opts.strictness).expect("eigenvalues");
    // λ is P's limit, independently of the prediction: P certifies just below, not above.
    let certifies = |s: f64| p_certifies(d, a, s, p, opts.strictness).expect("eigenvalues");
    assert!(certifies(limit * (1.0 - 1e-6)) && !certifies(limit * (1.0 + 1e-4)));
    let stretched = |lo: f64, hi: f64| stretch(d, a, p, lo, hi, &opts).expect("eigenvalues");
    // The prediction, confirmed, whatever the bracket.
    for hi in [
        1.5 * limit,
        2.0 * limit,
        3.7 * limit,
        10.0 * limit,
        1e3 * limit,
    ] {
        let s = stretched(0.0, hi);
        assert!(
            (s - limit * (1.0 - 0.5 * tol)).abs() <= 1e-12 * limit,
            "hi = {hi}: {s} against λ = {limit}"
        );
    }
    // `hi` itself below the prediction: exactly `hi`.
    assert_eq!(stretched(0.0, 0.5 * limit), 0.5 * limit);
    // `lo` above the shrunk prediction (the prediction is not taken): `hi` exactly when P
    // certifies it, else a bisection ending in [lo, λ] at a scale P certifies.
    let lo = limit * (1.0 - 0.1 * tol);
    let hi = limit * (1.0 - 0.05 * tol);
    assert_eq!(stretched(lo, hi), hi);
    for hi in [1.5 * limit, 2.0 * limit, 3.7 * limit] {
        let s = stretched(lo, hi);
        assert!(
            s >= lo && s <= limit && certifies(s),
            "[{lo}, {hi}]: {s} against λ = {limit}"
        );
    }
    // A prediction the eigenvalue check refutes (twice the limit) leaves the bisection
    // from `lo = 0`: it ends with hi − lo ≤ tol·hi around λ, so in [λ(1 − tol), λ].
    for hi in [1.5 * limit, 3.7 * limit, 10.0 * limit] {
        let s = stretch_from_prediction(d, a, p, 2.0 * limit, 0.0, hi, &opts).expect("eigenvalues");
        assert!(
            s >= limit * (1.0 - tol) && s <= limit && certifies(s),
            "[0, {hi}], prediction 2λ: {s} against λ = {limit}"
        );
    }
}

#[test]
fn the_sampled_claim_follows_the_loop_report() {
    use sampled::sdp::{SampledMargins, SampledVariables};
    use sampled::SampledCertificate;
    let certificate = |decay_rate: f64| SampledCertificate {
        sample_time: 0.05,
        decay_rate,
        variables: SampledVariables {
            p: Mat::identity(2, 2),
            u: Mat::identity(2, 2),
            y: Mat::zeros(2, 2),
            n: Mat::zeros(4, 2),
        },
        margins: SampledMargins {
            min_eig_p: 1.0,
            min_eig_u: 1.0,
            min_eig_y: 0.0,
            max_lmi_eig: -0.25,
            rounding: 1e-12,
        },
        solver: SdpStatus::Solved,
    };
    let report = |radius: f64, at_h: Option<f64>, solves: usize, h_max: f64| SampledLoopReport {
        agent: 1,
        necessary: vertex_check(0.05, radius),
        necessary_bound: 0.4,
        certified_h_max: h_max,
        certificate_h_max: None,
        tightness: h_max / 0.4,
        certificate_at_h: at_h.map(certificate),
        rate_at_h: at_h.unwrap_or(0.0),
        solves,
    };
    let times = sample_times(None);
    let judged = |r: &SampledLoopReport, minimum_rate: f64| {
        let opts = CertifyOptions {
            minimum_rate,
            ..light()
        };
        let c = sampled_claim(r, &[1, 2], 0.05, &opts, &times);
        let Evidence::SampledLoop { at_h, .. } = &c.evidence else {
            panic!("{:?}", c.evidence)
        };
        (c.verdict, *at_h, c.fix.clone())
    };
    let certified = report(0.9, Some(0.5), 3, 0.2);
    // A certificate at h passes when its rate meets the minimum (a tie included).
    for minimum in [0.0, 0.4, 0.5] {
        let (v, at_h, fix) = judged(&certified, minimum);
        assert_eq!(v, Verdict::Pass, "minimum {minimum}");
        assert!(
            matches!(at_h, SampledFinding::Certified { decay_rate, max_lmi_eig, min_eig_p, .. }
                if decay_rate == 0.5 && max_lmi_eig == -0.25 && min_eig_p == 1.0),
            "{at_h:?}"
        );
        assert_eq!(fix, None);
    }
    // Below the minimum it fails with both rates named, and the fix names the loop's h_max.
    let (v, at_h, fix) = judged(&certified, 0.6);
    assert_eq!(v, Verdict::Fail);
    assert!(
        matches!(at_h, SampledFinding::BelowMinimum { decay_rate, minimum_rate }
            if decay_rate == 0.5 && minimum_rate == 0.6),
        "{at_h:?}"
    );
    assert!(
        fix.as_deref()
            .is_some_and(|f| f.contains("certified up to 0.20000 s")),
        "{fix:?}"
    );
    // A point whose exact map is not Schur refutes, whatever the LMI gave.
    let (v, at_h, _) = judged(&report(1.0, Some(0.5), 3, 0.2), 0.0);
    assert_eq!((v, at_h), (Verdict::Fail, SampledFinding::Refuted));
    // No certificate: "not attempted" only when nothing was solved and nothing certified.
    let (v, at_h, fix) = judged(&report(0.9, None, 0, 0.0), 0.0);
    assert_eq!(v, Verdict::NotCertified);
    assert!(
        matches!(at_h, SampledFinding::NotAttempted { max_lmi_states } if max_lmi_states == light().sampled.max_lmi_states),
        "{at_h:?}"
    );
    assert!(
        fix.as_deref()
            .is_some_and(|f| f.contains("no sample time is certified")),
        "{fix:?}"
    );
    for (solves, h_max) in [(2, 0.0), (0, 0.1), (4, 0.1)] {
        let (v, at_h, _) = judged(&report(0.9, None, solves, h_max), 0.0);
        assert_eq!(
            (v, at_h),
            (Verdict::NotCertified, SampledFinding::NoCertificate),
            "{solves} solves, h_max {h_max}"
        );
    }
}

#[test]
fn the_swarm_claim_passes_only_a_contracting_check_at_the_minimum_rate() {
    let check = |radius: f64, rate: f64| {
        SwarmFinding::Checked(swarm::SwarmCheck {
            sample_time: 0.05,
            period: 0.4,
            steps_per_period: 8,
            worst_spectral_radius: radius,
            rate_per_second: rate,
            worst_point: vec![[0.0; 3]; 4],
            points_checked: 8,
            consensus_modes: 3,
            consensus_residual: 0.0,
        })
    };
    let times = sample_times(None);
    let judged = |s: &SwarmFinding, minimum_rate: f64| {
        let opts = CertifyOptions {
            minimum_rate,
            ..light()
        };
        swarm_claim(s, 0.05, &opts, &times)
    };
    // Contracting at 2/s: passes a minimum of 1/s or 2/s (a tie), fails one of 3/s.
    let contracting = check(0.9, 2.0);
    for (minimum, verdict) in [
        (1.0, Verdict::Pass),
        (2.0, Verdict::Pass),
        (3.0, Verdict::Fail),
    ] {
        let c = judged(&contracting, minimum);
        assert_eq!(c.verdict, verdict, "minimum {minimum}");
        assert_eq!(c.fix.is_some(), verdict != Verdict::Pass);
        assert!(
            matches!(&c.evidence, Evidence::Swarm { finding, sample_time, minimum_rate }
                if finding == &contracting && *sample_time == 0.05 && *minimum_rate == minimum),
            "{:?}",
            c.evidence
        );
        assert_eq!(c.kind, ClaimKind::Swarm);
    }
    // Not contracting (ρ = 1) fails whatever rate it states.
    assert_eq!(judged(&check(1.0, 5.0), 0.0).verdict, Verdict::Fail);
    // No monodromy, or no equilibrium family: not certified, with the fix.
    for finding in [
        SwarmFinding::NotCommensurate,
        SwarmFinding::NotApplicable("γ3 = 0".into()),
    ] {
        let c = judged(&finding, 0.0);
        assert_eq!(c.verdict, Verdict::NotCertified, "{finding:?}");
        assert!(
            c.fix.as_deref().is_some_and(|f| f.contains("larger μ'")),
            "{:?}",
            c.fix
        );
    }
}

#[test]
fn the_continuous_time_claims_read_the_design_and_the_robustness_figures() {
    let (s, d, c) = paper_light();
    let a = &d.agents[0];
    // The nominal claim's α° is the closed loop's spectral abscissa, recomputed here from
    // Ā° + B̄° K (nalgebra), and it passes; so does quadratic stability, with the
    // certificate the robustness search found.
    let independent = independent_closed_loop(a, [0.0; 3])
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let Evidence::NominalHurwitz { spectral_abscissa } =
        evidence_of(c, "nominal closed loop Hurwitz")
    else {
        panic!("nominal evidence")
    };
    assert!(
        (spectral_abscissa - independent).abs() <= 1e-9 * independent.abs(),
        "{spectral_abscissa} against {independent}"
    );
    assert_eq!(verdict(c, "nominal closed loop Hurwitz").0, Verdict::Pass);
    assert_eq!(verdict(c, "quadratic stability").0, Verdict::Pass);
    assert!(matches!(
        evidence_of(c, "quadratic stability"),
        Evidence::QuadraticStability {
            finding: QuadraticFinding::Certified { .. },
            ..
        }
    ));
    // A hand-built design whose gain is negated (the design step refuses such a gain;
    // the library takes any `Design`): its poles, recomputed, have positive real parts,
    // and the nominal claim fails with that abscissa, as does quadratic stability.
    let mut bad = d.clone();
    for agent in &mut bad.agents {
        agent.gain = &agent.gain * -1.0;
        let closed = &agent.augmented_a + &agent.augmented_b * &agent.gain;
        agent.achieved_poles = eigenvalues(closed.as_ref()).expect("eigenvalues");
    }
    let alpha = bad.agents[0].nominal_spectral_abscissa();
    assert!(alpha > 0.0, "{alpha}");
    let cb = certify(&bad, &s.network, &light()).expect("certifies");
    assert_eq!(verdict(&cb, "nominal closed loop Hurwitz").0, Verdict::Fail);
    assert_eq!(
        evidence_of(&cb, "nominal closed loop Hurwitz"),
        &Evidence::NominalHurwitz {
            spectral_abscissa: alpha
        }
    );
    assert_eq!(verdict(&cb, "quadratic stability").0, Verdict::Fail);
}

#[test]
fn the_deployment_summary_reads_every_part_and_every_claim() {
    let (_, _, c) = paper_light();
    let (net, swarm) = (&c.network, &c.swarm);
    let rate_of = |p: &network::PartCertificate| {
        p.discrete
            .floquet()
            .expect("the paper's schedule has a monodromy")
            .floquet
            .rate_per_second
    };
    let SwarmFinding::Checked(check) = swarm else {
        panic!("{swarm:?}")
    };
    // The paper: every part converges, at the rates its own figures state.
    let rates = other_part_rates(net, swarm);
    assert_eq!(
        rates,
        [
            (
                Some(rate_of(&net.observer_certificate)),
                summary::Part::Observer
            ),
            (
                Some(rate_of(&net.estimator_certificate)),
                summary::Part::Estimator
            ),
            (Some(check.rate_per_second), summary::Part::Swarm),
        ]
    );
    assert!(rates.iter().all(|(r, _)| r.is_some_and(|r| r > 0.0)));
    // A part with no positive rate (zero, or diverging) has none; nor a swarm that does
    // not contract.
    for bad_rate in [0.0, -0.5] {
        let mut worse = net.clone();
        if let network::DiscreteOutcome::Monodromy(f) = &mut worse.observer_certificate.discrete {
            f.floquet.rate_per_second = bad_rate;
        }
        assert_eq!(other_part_rates(&worse, swarm)[0].0, None, "{bad_rate}");
    }
    let mut diverging = check.clone();
    diverging.worst_spectral_radius = 1.0;
    assert_eq!(
        other_part_rates(net, &SwarmFinding::Checked(diverging))[2].0,
        None
    );
    // The summary: certified at h only when every claim passes; the failed ones named;
    // the predicted rate the slowest part's when every part has one.
    let times = deployed::SampleTimeFigures {
        certified_max: Some((0.05, summary::Part::Swarm)),
        necessary_bound: None,
        candidates_checked: 3,
    };
    let evidence = Evidence::NominalHurwitz {
        spectral_abscissa: -1.0,
    };
    let passing: Vec<Claim> = ["one", "two"]
        .iter()
        .map(|n| claim(ClaimKind::Swarm, n, "t", Verdict::Pass, evidence.clone()))
        .collect();
    let all = deployment_summary(0.05, &passing, &[], net, swarm, &times);
    assert!(all.sample_time_certified && all.failed_claims.is_empty());
    assert_eq!(all.certified_sample_time_max, times.certified_max);
    let slowest = rates
        .iter()
        .filter_map(|(r, p)| r.map(|r| (r, *p)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(all.predicted_rate, slowest);
    let mut one_fails = passing.clone();
    one_fails[1].verdict = Verdict::NotCertified;
    let some = deployment_summary(0.05, &one_fails, &[], net, swarm, &times);
    assert!(!some.sample_time_certified);
    assert_eq!(some.failed_claims, vec!["two".to_owned()]);
}
