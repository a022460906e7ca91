//! Certification tests: the paper scenario certifies, deliberately bad scenarios are
//! reported (not crashed on), the per-axis Floquet reduction equals the full-size
//! monodromy, and random points inside the certified box are Hurwitz (falsification).

use super::network::{estimator_floquet, observer_floquet};
use super::*;
use crate::design::design;
use crate::linalg::{expm, kron, spectral_abscissa, spectral_radius};
use crate::scenario::Scenario;
use faer::Mat;

const PAPER: &str = include_str!("../../../specs/paper.toml");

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
    (claim.verdict, claim.evidence.clone())
}

/// Deterministic SplitMix64 → uniform [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn paper_scenario_certifies() {
    let c = certify_text_with(PAPER, &CertifyOptions::default());
    assert!(c.all_pass(), "{:#?}", c.claims);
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
    let json = c.to_json();
    assert_eq!(json["deployment"]["sample_time_certified"], true);
    assert_eq!(json["provenance"]["sample_time"], 0.001);
    assert!(
        (rate - c.network.observer.rate_per_second).abs() < 1e-2,
        "{rate}"
    );
    assert_eq!(c.robustness.len(), 1, "the four agents share one design");
    let r = &c.robustness[0];
    let cert = r.certificate.as_ref().unwrap();
    assert!(cert.decay_rate > 0.0 && cert.decay_rate <= r.rate_upper_bound);
    assert!(r.certified_scale >= 1.0 && r.certified_scale <= r.hurwitz_scale);
    // The issue quotes ≈ 0.72 per 0.6 s period for the observer.
    assert!((c.network.observer.spectral_radius - 0.72).abs() < 0.01);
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
    let mut rng = Rng(1477);
    let mut worst = f64::NEG_INFINITY;
    for _ in 0..3000 {
        let iv = b.intervals();
        let w: [f64; 3] = std::array::from_fn(|j| iv[j].lo + (iv[j].hi - iv[j].lo) * rng.next());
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
    assert_eq!(verdict(&c, "quadratic stability").0, Verdict::Fail);
    assert!(!c.all_pass());
}

#[test]
fn hurwitz_vertices_without_a_common_lyapunov_function_are_not_certified() {
    // Between s* ≈ 4.46 and s_H ≈ 5.33 every vertex is Hurwitz but no common P exists.
    let text = PAPER.replace(
        "uncertainty = { g1 = [-1.0, 1.0], g2 = [-2.0, 2.0], g3 = [-1.0, 1.0] }",
        "uncertainty = { g1 = [-5.0, 5.0], g2 = [-10.0, 10.0], g3 = [-5.0, 5.0] }",
    )
    .replace(
        "true_uncertainty = [[0.5, -1.0, 0.3], [-0.8, 1.5, -0.6], [1.0, -2.0, 1.0], [-0.3, 0.7, -1.0]]",
        "",
    );
    let c = certify_text(&text);
    assert_eq!(verdict(&c, "all vertices of W Hurwitz").0, Verdict::Pass);
    let (v, evidence) = verdict(&c, "quadratic stability");
    assert_eq!(v, Verdict::NotCertified, "{evidence}");
    assert!(
        evidence.contains("no common quadratic Lyapunov function"),
        "{evidence}"
    );
    let r = &c.robustness[0];
    assert!(r.certified_scale < 1.0 && r.hurwitz_scale >= 1.0);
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
    assert_eq!(verdict(&c, "Assumption 1").0, Verdict::Pass);
}

#[test]
fn per_axis_floquet_equals_the_full_monodromy() {
    // Build the full n·N(m+1) observer error matrix I_N ⊗ Ξ − μ H ⊗ (L Π) directly.
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let d = design(&s).unwrap();
    let crate::scenario::Network::Switching { subgraphs, dwell } = &s.network else {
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
        lmi::LmiOutcome::Certified(c) => assert!(c.decay_rate >= 0.5 - 1e-6),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        lmi::common_lyapunov(&[unstable], 0.0).unwrap(),
        lmi::LmiOutcome::Infeasible { .. }
    ));
    // Rate above the spectral abscissa bound (−1) is infeasible.
    assert!(matches!(
        lmi::common_lyapunov(std::slice::from_ref(&stable), 1.5).unwrap(),
        lmi::LmiOutcome::Infeasible { .. }
    ));
    assert!(matches!(
        lmi::common_lyapunov(&[], 0.0).unwrap(),
        lmi::LmiOutcome::SolverFailed { .. }
    ));
    let search = lmi::max_decay_rate(&[stable], 1e-4, 1e-3).unwrap();
    let best = search.best.unwrap();
    assert!((best.decay_rate - 1.0).abs() < 2e-3, "{}", best.decay_rate);
}

const N3M6: &str = include_str!("../../../specs/n3m6.toml");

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
    let (mut lo, mut hi) = (0.0, 100.0);
    assert!(holds(lo) && !holds(hi));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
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
