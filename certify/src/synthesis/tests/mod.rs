//! Tests of the LMI gain synthesis: the encoding on programs with known solutions
//! (feasible and infeasible), the paper case's figures against the certificate, the
//! constraints, and the soundness of every synthesized gain at seeded points of the box
//! it claims.

use super::program::{Block, LmiProgram};
use super::*;
use crate::vertex::closed_loop_at;
use coreg_design::design::GainSource;
use coreg_design::linalg::eigenvalues;
use coreg_design::rng::SplitMix64;
use coreg_design::Scenario;

mod parts;

const PAPER: &str = include_str!("../../../../specs/paper.toml");

/// The paper scenario with its `[control]` placement replaced by `[control.lmi]`.
fn paper_with(lmi: &str) -> Scenario {
    let start = PAPER.find("[control]").expect("paper has [control]");
    let end = start
        + PAPER[start..]
            .find("\n[simulation]")
            .expect("then [simulation]");
    let text = format!(
        "{}[control]\nsample_time = 0.001\n\n[control.lmi]\n{lmi}\n{}",
        &PAPER[..start],
        &PAPER[end..]
    );
    Scenario::from_toml_str(&text).expect("valid scenario")
}

/// minimize t subject to [t 1; 1 1] ⪰ 0: the Schur complement t − 1 ≥ 0 gives t = 1.
#[test]
fn a_program_with_a_known_optimum_is_solved_to_it() {
    let program = LmiProgram {
        variables: 1,
        objective: vec![1.0],
        blocks: vec![Block {
            size: 2,
            f: Box::new(|x| Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 0) { x[0] } else { 1.0 })),
        }],
    };
    let solution = program.solve("known optimum", None);
    assert_eq!(solution.status, SdpStatus::Solved);
    assert!((solution.x[0] - 1.0).abs() < 1e-6, "{}", solution.x[0]);
    // The f64 residual is the block's smallest eigenvalue at x: 0 at t = 1, and −1/2 at
    // t = 0 ([0 1; 1 1] has eigenvalues (1 ± √5)/2).
    let at_zero = program.residual(&[0.0])[0].unwrap();
    assert!((at_zero - (1.0 - 5f64.sqrt()) / 2.0).abs() < 1e-14);
}

/// x ⪰ 0 (a 2×2 block x·I) and −x − 1 ≥ 0 together: infeasible, a status.
#[test]
fn an_infeasible_program_is_a_status_not_an_error() {
    let program = LmiProgram {
        variables: 1,
        objective: vec![0.0],
        blocks: vec![
            Block {
                size: 2,
                f: Box::new(|x| x[0] * Mat::<f64>::identity(2, 2)),
            },
            Block {
                size: 1,
                f: Box::new(|x| Mat::from_fn(1, 1, |_, _| -x[0] - 1.0)),
            },
        ],
    };
    let status = program.solve("infeasible", None).status;
    assert!(
        matches!(
            status,
            SdpStatus::PrimalInfeasible | SdpStatus::AlmostPrimalInfeasible
        ),
        "{status:?}"
    );
}

/// The spectral abscissa at ≥ 10⁴ seeded points of s·W (and at its 8 vertices) is at most
/// −α: the decay every synthesized figure claims, checked by eigenvalues alone.
fn assert_sound(d: &Design, scale: f64, alpha: f64, points: usize, seed: u64) {
    let agent = &d.agents[0];
    let iv = agent.uncertainty.intervals();
    let mut rng = SplitMix64::new(seed);
    let mut worst = f64::NEG_INFINITY;
    for t in 0..points + 8 {
        let w: [f64; 3] = std::array::from_fn(|j| {
            let (lo, hi) = (scale * iv[j].lo, scale * iv[j].hi);
            if t < 8 {
                if t >> j & 1 == 1 {
                    hi
                } else {
                    lo
                }
            } else {
                rng.uniform_in(lo, hi)
            }
        });
        let m = closed_loop_at(d, agent, w);
        let abscissa = eigenvalues(m.as_ref())
            .unwrap()
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        worst = worst.max(abscissa);
    }
    // α is proved by a Lyapunov function, the abscissa is its lower bound: −abscissa ≥ α.
    // The eigenvalues carry a rounding error of about k·ε·‖M‖ ≈ 1e-12 here.
    assert!(
        worst <= -alpha + 1e-9,
        "spectral abscissa {worst} > −α = {}",
        -alpha
    );
}

/// `specs/paper.toml`'s placed gain: ‖K‖₂ from its SVD.
fn placed_gain_norm() -> f64 {
    let d = coreg_design::design(&Scenario::from_toml_str(PAPER).unwrap()).unwrap();
    d.agents[0].gain.singular_values().unwrap()[0]
}

#[test]
fn the_paper_box_is_certified_beyond_7_5_with_a_smaller_gain_than_placement() {
    let s = paper_with("objective = \"scale\"\ndecay_rate = 0.1\nmax_gain_norm = 400");
    let d = design(&s).expect("synthesis");
    let a = &d.agents[0];
    assert_eq!(a.gain_source, GainSource::Lmi);
    let figures = a.synthesis.expect("figures recorded");
    let placed = placed_gain_norm();
    assert!(figures.box_scale >= 7.5, "{figures:?}");
    // γ3° − 8·|Δγ3_lo| = 8 − 8 = 0: no gain survives s = 8.
    assert!(figures.box_scale < 8.0);
    assert!(
        figures.gain_norm <= 400.0 && figures.gain_norm < placed,
        "{figures:?} vs {placed}"
    );
    assert!(figures.decay_rate >= 0.1);
    // The bound is √t ≤ κ, and the peak input per unit error is at most √t (Y ⪰ I and the
    // gain block), so it is below κ too; a gain accepted on ‖K‖₂ ≤ κ alone (s = 7.90,
    // ‖K‖₂ = 388) has a peak of 773.
    assert!(
        figures.peak_input_per_unit_error <= 400.0 * (1.0 + 1e-6),
        "{figures:?}"
    );
    // The certificate, with its own Lyapunov search for the fixed K, agrees.
    let c = crate::certify(&d, &s.network, &crate::CertifyOptions::default()).unwrap();
    let r = &c.robustness[0];
    assert!(
        r.certified_scale >= 0.99 * figures.box_scale,
        "certify s* = {} below the synthesis's {}",
        r.certified_scale,
        figures.box_scale
    );
    assert!(r.certified_scale >= 7.5 && r.hurwitz_scale >= r.certified_scale);
    assert_sound(
        &d,
        figures.box_scale,
        figures.decay_rate,
        10_000,
        0x5eed_0001,
    );
}

#[test]
fn the_rate_objective_over_the_paper_box_is_sound_and_within_its_gain_bound() {
    let s = paper_with("objective = \"rate\"\nmax_gain_norm = 600");
    let d = design(&s).expect("synthesis");
    let figures = d.agents[0].synthesis.expect("figures");
    assert_eq!(figures.box_scale, 1.0);
    assert!(figures.gain_norm <= 600.0, "{figures:?}");
    // At least what the placed gain (‖K‖₂ ≈ 600) is certified for over W, α* = 3.37.
    assert!(figures.decay_rate >= 3.37, "{figures:?}");
    assert_sound(&d, 1.0, figures.decay_rate, 10_000, 0x5eed_0002);
}

#[test]
fn a_pole_disk_and_a_sector_hold_at_every_point_of_the_box() {
    let s = paper_with(
        "objective = \"scale\"\ndecay_rate = 0.5\npole_disk = { center = -6.0, radius = 5.5 }\n\
         max_damping_angle = 60.0",
    );
    let d = design(&s).expect("synthesis");
    let figures = d.agents[0].synthesis.expect("figures");
    assert!(figures.box_scale > 1.0, "{figures:?}");
    let agent = &d.agents[0];
    let iv = agent.uncertainty.intervals();
    let mut rng = SplitMix64::new(0x5eed_0003);
    let tan = 60f64.to_radians().tan();
    for _ in 0..10_000 {
        let w: [f64; 3] =
            std::array::from_fn(|j| figures.box_scale * rng.uniform_in(iv[j].lo, iv[j].hi));
        for z in eigenvalues(closed_loop_at(&d, agent, w).as_ref()).unwrap() {
            let in_disk = ((z.re + 6.0).powi(2) + z.im * z.im).sqrt() <= 5.5 + 1e-9;
            let in_sector = z.im.abs() <= tan * -z.re + 1e-9;
            assert!(in_disk && in_sector, "pole {z} at w = {w:?}");
        }
    }
    assert_sound(
        &d,
        figures.box_scale,
        figures.decay_rate,
        10_000,
        0x5eed_0004,
    );
}

#[test]
fn an_unreachable_gain_bound_is_a_typed_infeasibility() {
    let s = paper_with("objective = \"scale\"\ndecay_rate = 0.1\nmax_gain_norm = 0.01");
    match design(&s) {
        Err(DesignError::Synthesis {
            agent: 1,
            source: SynthesisFailure::Infeasible { reason },
        }) => assert!(reason.contains("nominal plant"), "{reason}"),
        other => panic!("expected an infeasibility, got {other:?}"),
    }
}

#[test]
fn the_design_crate_alone_refuses_synthesis() {
    let s = paper_with("objective = \"scale\"\ndecay_rate = 0.1");
    assert!(matches!(
        coreg_design::design(&s),
        Err(DesignError::Synthesis {
            agent: 1,
            source: SynthesisFailure::Unavailable
        })
    ));
}

/// The paper's front: monotone in the bound, every gain within its bound, the points
/// agreeing with a direct synthesis at the same bound, and the placed gain dominated:
/// some bound below the placed ‖K‖₂ certifies a faster decay over W than its α* = 3.37.
#[test]
fn the_paper_front_is_monotone_and_dominates_the_placed_gain() {
    use super::front::{tradeoff, TradeoffOptions};
    let paper = Scenario::from_toml_str(PAPER).unwrap();
    let placed = coreg_design::design(&paper).unwrap();
    let placed_norm = placed_gain_norm();
    let options = TradeoffOptions::default();
    let front = tradeoff(&placed, &placed.agents[0], &options).unwrap();
    assert_eq!(front.points.len(), 20);
    let boxes: Vec<(f64, f64)> = front.points.iter().filter_map(|p| p.largest_box).collect();
    let rates: Vec<(f64, f64)> = front
        .points
        .iter()
        .filter_map(|p| p.fastest_decay)
        .collect();
    assert_eq!(
        boxes.len(),
        20,
        "every bound above the smallest is feasible at s = 0"
    );
    // Over W (s = 1 > s*(κ₀) ≈ 0.01) the smallest bound may be infeasible; the next ones
    // reach s*(κ) > 1 (the table in the README) and so stabilize W.
    assert!(rates.len() >= 19, "{rates:?}");
    for w in front.points.windows(2) {
        let (a, b) = (w[0], w[1]);
        assert!(b.gain_bound > a.gain_bound);
        if let (Some(x), Some(y)) = (a.largest_box, b.largest_box) {
            assert!(y.0 >= x.0, "s* decreased: {x:?} → {y:?}");
        }
        if let (Some(x), Some(y)) = (a.fastest_decay, b.fastest_decay) {
            assert!(y.0 >= x.0, "α* decreased: {x:?} → {y:?}");
        }
    }
    for p in &front.points {
        for (_, norm) in p.largest_box.iter().chain(&p.fastest_decay) {
            assert!(*norm <= p.gain_bound * (1.0 + 1e-9), "{p:?}");
        }
    }
    // s* approaches the hard limit 8 (γ3 reaches 0) from below.
    let (s_last, _) = *boxes.last().unwrap();
    assert!(s_last > 7.8 && s_last < 8.0, "{s_last}");
    // The gains of the strongest bound, each at the box and rate it claims.
    let last = front.points.len() - 1;
    let with_gain = |gain: &Mat<f64>| {
        let mut d = placed.clone();
        d.agents[0].gain = gain.clone();
        d
    };
    let (s_max, _) = front.points[last].largest_box.unwrap();
    let box_gain = front.gains[last].largest_box.as_ref().unwrap();
    assert_sound(&with_gain(box_gain), s_max, 0.1, 10_000, 0x5eed_0007);
    let (alpha_max, _) = front.points[last].fastest_decay.unwrap();
    let rate_gain = front.gains[last].fastest_decay.as_ref().unwrap();
    assert_sound(&with_gain(rate_gain), 1.0, alpha_max, 10_000, 0x5eed_0008);
    let dominating = front.points.iter().find(|p| {
        p.gain_bound < placed_norm && p.fastest_decay.is_some_and(|(alpha, _)| alpha >= 3.37)
    });
    assert!(dominating.is_some(), "{front:#?}");
    // One point against a synthesis of its own (no warm start): the same s* to the two
    // bisections' tolerances (each a fraction of its bracket's upper end, at most 8).
    let p = front.points[10];
    let s = paper_with(&format!(
        "objective = \"scale\"\ndecay_rate = 0.1\nmax_gain_norm = {}",
        p.gain_bound
    ));
    let direct = design(&s).unwrap().agents[0].synthesis.unwrap();
    let (s_front, _) = p.largest_box.unwrap();
    let tolerance =
        8.0 * (options.search.relative_tolerance + SynthesisOptions::default().relative_tolerance);
    assert!(
        (direct.box_scale - s_front).abs() <= tolerance,
        "{direct:?} vs {p:?}"
    );
}

/// The peak-input figure against closed forms: `√(KYKᵀ/λ_min(Y))`.
#[test]
fn the_peak_input_figure_is_the_invariant_ellipsoid_bound() {
    let diag = |d: &[f64]| Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 });
    let row = |r: &[f64]| Mat::from_fn(1, r.len(), |_, j| r[j]);
    // Y = diag(4, 1): the ellipsoid through the unit ball is {xᵀY⁻¹x ≤ 1}; K = e₁ᵀ
    // reaches √4 on it, K = e₂ᵀ only 1.
    assert_eq!(
        peak_input_per_unit_error(&row(&[1.0, 0.0]), &diag(&[4.0, 1.0])),
        2.0
    );
    assert_eq!(
        peak_input_per_unit_error(&row(&[0.0, 1.0]), &diag(&[4.0, 1.0])),
        1.0
    );
    // Y = diag(2, 8), K = (1, 1): KYKᵀ = 10, λ_min = 2.
    let v = peak_input_per_unit_error(&row(&[1.0, 1.0]), &diag(&[2.0, 8.0]));
    assert!((v - 5f64.sqrt()).abs() <= 4.0 * f64::EPSILON, "{v}");
    // A Y that is not positive definite proves nothing: ∞, also where KYKᵀ/λ_min would be
    // 0/0 (K in the null space) or −0 (a negative eigenvalue).
    for (k, y) in [
        ([1.0, 1.0], [1.0, 0.0]),
        ([1.0, 0.0], [0.0, 1.0]),
        ([1.0, 1.0], [1.0, -1.0]),
    ] {
        assert_eq!(
            peak_input_per_unit_error(&row(&k), &diag(&y)),
            f64::INFINITY,
            "{k:?} {y:?}"
        );
    }
}

/// `max_input`: the certified bound holds along simulated trajectories from initial
/// errors on the sphere of its radius, at seeded points of the box, including the
/// initial error that makes ‖u(0)‖₂ = r‖K‖₂ (so the figure is at least what is reached).
#[test]
fn the_input_bound_holds_along_trajectories_from_its_ball_of_initial_errors() {
    let (bound, radius) = (50.0, 0.5);
    let s = paper_with(&format!(
        "objective = \"rate\"\nmax_input = {{ bound = {bound}, initial_error = {radius} }}"
    ));
    let d = design(&s).expect("synthesis");
    let agent = &d.agents[0];
    let figures = agent.synthesis.expect("figures");
    let certified = radius * figures.peak_input_per_unit_error;
    assert!(certified <= bound, "{figures:?}");
    // In the program the input bound is t ≤ (μ/r)², the same constraint as a gain bound
    // κ = μ/r = 100: the two syntheses are the same SDPs and must agree exactly.
    let by_norm = design(&paper_with("objective = \"rate\"\nmax_gain_norm = 100")).unwrap();
    let same = by_norm.agents[0].synthesis.unwrap();
    assert_eq!(
        (same.decay_rate, same.gain_norm),
        (figures.decay_rate, figures.gain_norm)
    );
    assert_eq!(by_norm.agents[0].gain, agent.gain);
    assert!(
        figures.peak_input_per_unit_error >= figures.gain_norm,
        "{figures:?}"
    );
    assert!(figures.decay_rate > 0.0);
    let k = &agent.gain;
    let states = k.ncols();
    let svd = k.svd().expect("svd");
    let worst_direction: Vec<f64> = (0..states).map(|i| svd.V()[(i, 0)]).collect();
    let iv = agent.uncertainty.intervals();
    let mut rng = SplitMix64::new(0x5eed_0005);
    let (dt, steps) = (0.002, 1500);
    let mut reached = 0.0_f64;
    for trial in 0..200 {
        let w: [f64; 3] = std::array::from_fn(|j| rng.uniform_in(iv[j].lo, iv[j].hi));
        let step = coreg_design::linalg::expm((closed_loop_at(&d, agent, w) * dt).as_ref());
        let direction: Vec<f64> = if trial % 10 == 0 {
            worst_direction.clone()
        } else {
            (0..states).map(|_| rng.normal()).collect()
        };
        let norm = direction.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut x = Mat::from_fn(states, 1, |i, _| radius * direction[i] / norm);
        for _ in 0..steps {
            let u = k * &x;
            reached = reached.max(u.norm_l2());
            x = &step * &x;
        }
    }
    // Rounding: ‖u‖ is formed from 12 products of size ≤ ‖K‖·r.
    assert!(
        reached <= certified * (1.0 + 1e-9),
        "‖u‖ reached {reached} > certified {certified}"
    );
    let initial = radius * figures.gain_norm;
    assert!(reached >= initial * (1.0 - 1e-9), "{reached} < {initial}");
    assert_sound(&d, 1.0, figures.decay_rate, 10_000, 0x5eed_0006);
}

/// A bound far above any gain the synthesis needs (κ = 10¹², the largest accepted; an
/// input bound of ratio 10²⁴) is no constraint: the synthesis must succeed, at least as
/// fast as under a tight bound. (Written into the SDP as `κ² − t ≥ 0` it made Clarabel
/// report infeasibility.)
#[test]
fn a_loose_bound_is_not_mistaken_for_infeasibility() {
    let tight = design(&paper_with("objective = \"rate\"\nmax_gain_norm = 600")).unwrap();
    let tight = tight.agents[0].synthesis.unwrap().decay_rate;
    for lmi in [
        "objective = \"rate\"\nmax_gain_norm = 1e12",
        "objective = \"rate\"\nmax_input = { bound = 1e12, initial_error = 1e-12 }",
    ] {
        let d = design(&paper_with(lmi)).unwrap_or_else(|e| panic!("{lmi}: {e}"));
        let figures = d.agents[0].synthesis.unwrap();
        assert!(figures.decay_rate >= tight, "{lmi}: {figures:?} vs {tight}");
        assert_sound(&d, 1.0, figures.decay_rate, 10_000, 0x5eed_0009);
    }
    let d = design(&paper_with("decay_rate = 0.1\nmax_gain_norm = 1e12")).unwrap();
    assert!(d.agents[0].synthesis.unwrap().box_scale > 7.8);
}

/// A feasibility that holds exactly for values ≤ 1, with a placeholder gain.
fn feasible_up_to_one(x: f64) -> Attempt {
    if x <= 1.0 {
        Attempt::Feasible(Verified {
            gain: Mat::zeros(1, 1),
            decay_rate: x,
            gain_norm: 0.0,
            peak_input_per_unit_error: 0.0,
        })
    } else {
        Attempt::Refused(SdpStatus::PrimalInfeasible, "above 1")
    }
}

/// `approach` around a guess: a good guess brackets the answer between its two probes
/// (two solves), a low one gallops on from the upper probe, a high one stops at the lower
/// probe; the bracket always holds the answer 1.
#[test]
fn approach_brackets_the_answer_around_its_guess() {
    let options = SynthesisOptions {
        relative_tolerance: 1e-3,
        ..SynthesisOptions::default()
    };
    // `approach` from the known value `lo` with `guess`, first gallop step `step` and
    // `cap`: the bracket and the solves it took.
    let run = |lo: f64, guess: f64, step: f64, cap: f64| {
        let Attempt::Feasible(known) = feasible_up_to_one(lo) else {
            unreachable!("the known value is feasible")
        };
        let mut solves = 0;
        let (lo, hi, _) = approach(
            lo,
            known,
            guess,
            step,
            cap,
            &mut solves,
            &options,
            feasible_up_to_one,
        );
        (lo, hi, solves)
    };
    let near = |x: f64, y: f64| (x - y).abs() < 1e-12;
    let (lo, hi, solves) = run(0.5, 1.0, 0.1, 10.0);
    assert_eq!(solves, 2);
    assert!(near(lo, 0.997) && near(hi, 1.003), "{lo} {hi}");
    // Too low: both probes (0.7976, 0.8024) are feasible, and the gallop from the upper
    // one (steps 0.1, 0.2) finds the bracket (0.9024, 1.1024).
    let (lo, hi, solves) = run(0.5, 0.8, 0.1, 10.0);
    assert!(near(lo, 0.9024) && near(hi, 1.1024), "{lo} {hi}");
    assert_eq!(solves, 2 + 2);
    // A guess at or below the known value skips the probes it cannot use.
    let (lo, hi, solves) = run(0.5, 0.5, 0.4, 10.0);
    assert!(near(lo, 0.9015) && near(hi, 1.7015), "{lo} {hi}");
    assert_eq!(solves, 1 + 2);
    // Too high: the first probe fails, and the bracket is (0.5, 1.994).
    let (lo, hi, solves) = run(0.5, 2.0, 0.1, 10.0);
    assert_eq!((lo, solves), (0.5, 1));
    assert!(near(hi, 1.994), "{hi}");
    // A probe that lands exactly on the known value or on the cap is not made.
    let width = 3.0 * options.relative_tolerance * 1.0;
    assert_eq!(
        run(1.0 - width, 1.0, 0.1, 10.0),
        (1.0 - width, 1.0 + width, 1)
    );
    assert_eq!(
        run(0.5, 1.0, 0.1, 1.0 + width),
        (1.0 - width, 1.0 + width, 1)
    );
    // A guess beyond the cap leaves the search to the gallop, which stops at the cap.
    let (lo, hi, _) = run(0.5, 50.0, 0.1, 0.9);
    assert!((0.5..=0.9).contains(&lo) && hi == 0.9, "{lo} {hi}");
}

#[test]
fn extrapolation_is_geometric_and_only_for_growing_positive_values() {
    use super::front::extrapolated;
    assert_eq!(extrapolated(Some(2.0), 4.0), Some(8.0));
    assert_eq!(extrapolated(Some(4.0), 2.0), None);
    assert_eq!(extrapolated(Some(4.0), 4.0), None);
    assert_eq!(extrapolated(Some(0.0), 1.0), None);
    assert_eq!(extrapolated(Some(-1.0), 1.0), None);
    assert_eq!(extrapolated(None, 3.0), None);
    // A sweep's guesses: none until two values are known, then v₂²/v₁ times the running
    // answer/guess ratio.
    let mut g = super::front::Guesses::default();
    assert_eq!(g.next(1.0), None);
    assert_eq!(g.next(2.0), Some(4.0));
    g.record(4.0, 3.0);
    assert_eq!(g.next(3.0), Some(4.5 * 0.75));
    g.record(4.0, 2.0);
    assert_eq!(g.next(4.0), Some(16.0 / 3.0 * 0.375));
}

/// The SDP counts a synthesis and a front report are the solves made: one trace line each.
#[test]
fn the_reported_solve_counts_are_the_solves_made() {
    use super::front::{tradeoff, TradeoffOptions};
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    let counted = || {
        let count = Arc::new(AtomicUsize::new(0));
        let sink = Arc::clone(&count);
        let trace = crate::sdp::SolverTrace::new(move |_| {
            sink.fetch_add(1, Ordering::SeqCst);
        });
        (count, trace)
    };
    let (count, trace) = counted();
    let synthesizer = LmiSynthesizer {
        options: SynthesisOptions {
            trace: Some(trace),
            ..SynthesisOptions::default()
        },
    };
    let s = paper_with("objective = \"scale\"\ndecay_rate = 0.1\nmax_gain_norm = 400");
    let d = design_with(&s, &synthesizer).unwrap();
    assert_eq!(
        d.agents[0].synthesis.unwrap().solves,
        count.load(Ordering::SeqCst)
    );
    let paper = Scenario::from_toml_str(PAPER).unwrap();
    let placed = coreg_design::design(&paper).unwrap();
    let (count, trace) = counted();
    let defaults = TradeoffOptions::default();
    let options = TradeoffOptions {
        points: 4,
        search: SynthesisOptions {
            trace: Some(trace),
            ..defaults.search.clone()
        },
        ..defaults
    };
    let front = tradeoff(&placed, &placed.agents[0], &options).unwrap();
    assert_eq!(front.solves, count.load(Ordering::SeqCst));
}

/// The rate objective inside a pole disk: the decay search is capped by the disk's reach
/// `radius − center` (11.5 here), and the rate found is sound and inside it.
#[test]
fn the_rate_objective_within_a_pole_disk_is_capped_by_its_reach() {
    let d = design(&paper_with(
        "objective = \"rate\"\npole_disk = { center = -6.0, radius = 5.5 }",
    ))
    .expect("synthesis");
    let figures = d.agents[0].synthesis.expect("figures");
    assert!(
        figures.decay_rate > 1.0 && figures.decay_rate < 11.5,
        "{figures:?}"
    );
    assert_sound(&d, 1.0, figures.decay_rate, 10_000, 0x5eed_000a);
}
