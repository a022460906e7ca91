//! Fast tests of the synthesis's parts, each against a value found without the code under
//! test: the variable layout and block shapes as literals, every LMI block against the
//! module docs' formula built with nalgebra, the vertex plants and the Lyapunov matrix of
//! the whole plant against the one-axis ones (the permutation similarity of
//! `axis_permutation`), the bounds and norms in closed form, the searches' brackets and
//! solve counts on a feasibility known exactly, the paper's searches bracketed by
//! verified solves either side of the answer, and a small front against its searches.
//! Together they take 5–9 s in the mutation profile (against a minute for the paper's
//! end-to-end syntheses in `super`), so mutation runs of `synthesis/` use them as their
//! selection (`test(/^synthesis::tests::parts::/)` with the fast tests of `super`,
//! docs/mutants.md).

use super::super::front::problem_for;
use super::super::program::tri_index;
use super::super::*;
use super::{feasible_up_to_one, PAPER};
use coreg_design::internal_model::AgentParameters;
use coreg_design::linalg::spectral_abscissa;
use coreg_design::place::common_axis_gain;
use coreg_design::rng::SplitMix64;
use coreg_design::scenario::{InputBound, Interval, PoleDisk};
use coreg_design::Scenario;
use nalgebra::DMatrix;

/// The paper's placed design (its gain is not used: the synthesis makes its own).
fn paper_design() -> Design {
    coreg_design::design(&Scenario::from_toml_str(PAPER).expect("paper")).expect("design")
}

/// `[control.lmi]` with the objective and an optional gain bound, nothing else.
fn spec(objective: LmiObjective, max_gain_norm: Option<f64>) -> LmiSynthesisSpec {
    LmiSynthesisSpec {
        objective,
        max_gain_norm,
        max_input: None,
        pole_disk: None,
        max_damping_angle: None,
    }
}

const BOX_AT_0_1: LmiObjective = LmiObjective::LargestBox { decay_rate: 0.1 };

fn to_na(m: &Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn random(rng: &mut SplitMix64, rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.uniform_in(-1.0, 1.0))
}

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// `[a b; c d]` built with nalgebra.
fn stacked(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows() + c.nrows(), a.ncols() + b.ncols());
    out.view_mut((0, 0), a.shape()).copy_from(a);
    out.view_mut((0, a.ncols()), b.shape()).copy_from(b);
    out.view_mut((a.nrows(), 0), c.shape()).copy_from(c);
    out.view_mut((a.nrows(), a.ncols()), d.shape()).copy_from(d);
    out
}

fn assert_close(got: &Mat<f64>, want: &DMatrix<f64>, what: &str) {
    assert_eq!((got.nrows(), got.ncols()), want.shape(), "{what}: shape");
    let scale = want.amax().max(1.0);
    let err = (to_na(got) - want).amax();
    assert!(err <= 1e-13 * scale, "{what}: error {err} (scale {scale})");
}

/// The documented layout on x = (0, 1, …, 12) with k = 3, two inputs: Y's upper triangle
/// column by column, then Z column-major, then t.
#[test]
fn the_layout_reads_y_z_and_t_from_their_documented_places() {
    let layout = Layout { k: 3, n: 2 };
    assert_eq!(
        (layout.y_len(), layout.t_index(), layout.variables()),
        (6, 12, 13)
    );
    let x: Vec<f64> = (0..13).map(f64::from).collect();
    let y = DMatrix::from_row_slice(3, 3, &[0., 1., 3., 1., 2., 4., 3., 4., 5.]);
    let z = DMatrix::from_row_slice(2, 3, &[6., 8., 10., 7., 9., 11.]);
    assert_close(&layout.y(&x), &y, "Y");
    assert_close(&layout.z(&x), &z, "Z");
    assert_eq!(x[layout.t_index()], 12.0);
    assert_eq!(
        (
            tri_index(0, 0),
            tri_index(0, 2),
            tri_index(1, 2),
            tri_index(2, 2)
        ),
        (0, 3, 4, 5)
    );
}

#[test]
fn blocks2_places_each_block_at_its_corner() {
    let a = Mat::from_fn(1, 1, |_, _| 1.0);
    let b = Mat::from_fn(1, 2, |_, j| 2.0 + j as f64);
    let c = Mat::from_fn(2, 1, |i, _| 4.0 + i as f64);
    let d = Mat::from_fn(2, 2, |i, j| 6.0 + (2 * i + j) as f64);
    let want = DMatrix::from_row_slice(3, 3, &[1., 2., 3., 4., 6., 7., 5., 8., 9.]);
    assert_close(&blocks2(&a, &b, &c, &d), &want, "[A B; C D]");
}

/// `α′ = α + max(10⁻³α, 10⁻⁴)`: the absolute floor below α = 0.1, the relative part above.
#[test]
fn the_strict_margin_is_the_documented_one() {
    let near = |x: f64, y: f64| (x - y).abs() <= 4.0 * f64::EPSILON * y.abs();
    assert!(near(with_margin(0.0), 1e-4));
    assert!(near(with_margin(0.05), 0.05 + 1e-4));
    assert!(near(with_margin(1.0), 1.001));
    assert!(near(with_margin(10.0), 10.01));
}

/// Every block of the program at a random point against the module docs' formula built
/// with nalgebra from the same Y, Z, t: `Y − I`, `−(S_v + S_vᵀ + 2α′Y)`, `[tI Z; Zᵀ Y]`,
/// the disk `[ρY, S_v − cY; (…)ᵀ, ρY]` and the sector
/// `−[sinθ(S_v + S_vᵀ), cosθ(S_v − S_vᵀ); cosθ(S_vᵀ − S_v), sinθ(S_v + S_vᵀ)]`, with
/// `S_v = A_v Y + B_v Z`; the objective is t. Two inputs (Z is 2 × 3), so that the
/// number of inputs and the number of states are not confused.
#[test]
fn the_program_blocks_are_the_documented_lmis() {
    let mut rng = SplitMix64::new(0x5eed_5a01);
    let (k, n, vertices) = (3, 2, 2);
    let (a, b): (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) = (0..vertices)
        .map(|_| (random(&mut rng, k, k), random(&mut rng, k, n)))
        .unzip();
    let v = Vertices {
        a: a.iter().map(to_faer).collect(),
        b: b.iter().map(to_faer).collect(),
    };
    let layout = Layout { k, n };
    let (center, radius, theta, alpha) = (-2.0, 1.5, 0.7_f64, 0.3);
    let mut full = spec(BOX_AT_0_1, Some(5.0));
    full.pole_disk = Some(PoleDisk { center, radius });
    full.max_damping_angle = Some(theta);
    let x: Vec<f64> = (0..layout.variables())
        .map(|_| rng.uniform_in(-1.0, 1.0))
        .collect();
    let mut y = DMatrix::zeros(k, k);
    for j in 0..k {
        for i in 0..=j {
            y[(i, j)] = x[j * (j + 1) / 2 + i];
            y[(j, i)] = y[(i, j)];
        }
    }
    let z = DMatrix::from_fn(n, k, |r, c| x[k * (k + 1) / 2 + c * n + r]);
    let t = x[x.len() - 1];
    let id = |size| DMatrix::<f64>::identity(size, size);
    let strict = alpha + (1e-3_f64 * alpha).max(1e-4);
    let s: Vec<DMatrix<f64>> = (0..vertices).map(|i| &a[i] * &y + &b[i] * &z).collect();
    let mut want = vec![&y - id(k)];
    want.extend(s.iter().map(|s| -(s + s.transpose() + 2.0 * strict * &y)));
    want.push(stacked(&(t * id(n)), &z, &z.transpose(), &y));
    want.extend(s.iter().map(|s| {
        let off = s - center * &y;
        stacked(&(radius * &y), &off, &off.transpose(), &(radius * &y))
    }));
    want.extend(s.iter().map(|s| {
        let (sum, diff) = (s + s.transpose(), s - s.transpose());
        -stacked(
            &(theta.sin() * &sum),
            &(theta.cos() * &diff),
            &(-theta.cos() * &diff),
            &(theta.sin() * &sum),
        )
    }));
    let lmis = program(&full, &v, layout, alpha);
    assert_eq!(lmis.variables, 13);
    let mut objective = vec![0.0; 13];
    objective[12] = 1.0;
    assert_eq!(lmis.objective, objective);
    assert_eq!(lmis.blocks.len(), want.len());
    for (i, (block, want)) in lmis.blocks.iter().zip(&want).enumerate() {
        assert_eq!(block.size, want.nrows(), "block {i}: size");
        assert_close(&(block.f)(&x), want, &format!("block {i}"));
    }
    // Without a region only the first 1 + V + 1 blocks are there.
    let plain = program(&spec(BOX_AT_0_1, None), &v, layout, alpha);
    assert_eq!(plain.blocks.len(), vertices + 2);
}

/// `min(κ², (μ/r)²)` over the bounds given.
#[test]
fn the_bound_on_t_is_the_smaller_squared_bound() {
    let mut s = spec(BOX_AT_0_1, None);
    assert_eq!(t_limit(&s), None);
    s.max_gain_norm = Some(3.0);
    assert_eq!(t_limit(&s), Some(9.0));
    s.max_input = Some(InputBound {
        bound: 10.0,
        initial_error: 2.0,
    });
    assert_eq!(t_limit(&s), Some(9.0));
    s.max_gain_norm = Some(6.0);
    assert_eq!(t_limit(&s), Some(25.0));
    s.max_gain_norm = None;
    assert_eq!(t_limit(&s), Some(25.0));
}

#[test]
fn the_gain_norm_is_the_largest_singular_value() {
    let d = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => 3.0,
        (1, 1) => -4.0,
        _ => 0.0,
    });
    assert_eq!(spectral_norm(&d), 4.0);
    let row = Mat::from_fn(1, 3, |_, j| [1.0, 2.0, 2.0][j]);
    assert!((spectral_norm(&row) - 3.0).abs() <= 8.0 * f64::EPSILON);
}

/// γ3 = 8 with Δγ3 ∈ [−1, 1] reaches 0 at s = 8; a lower cap wins.
#[test]
fn the_scale_limit_is_where_the_input_gain_can_vanish() {
    let d = paper_design();
    let s = spec(BOX_AT_0_1, None);
    let problem = problem_for(&d, &d.agents[0], &s);
    assert_eq!(scale_limit(&problem, 100.0), 8.0);
    assert_eq!(scale_limit(&problem, 5.0), 5.0);
}

/// The vertex plants at s·W are the plants at `γ° + s·w` for the 8 corners w of W in
/// `UncertaintyBox::vertices`' order, and the whole plant is the one-axis plant on every
/// axis: `Πᵀ Ā_v Π = I_n ⊗ A_v`, `Πᵀ B̄_v = I_n ⊗ b_v` (Π from `axis_permutation`). At
/// s = 0 every vertex is the design's nominal `(Ā°, B̄°)`.
#[test]
fn the_vertex_plants_are_the_plants_at_the_scaled_corners() {
    let d = paper_design();
    let agent = &d.agents[0];
    let s = spec(BOX_AT_0_1, None);
    let mut problem = problem_for(&d, agent, &s);
    // A box whose corners are not ±1, so that s·w and s/w differ on every axis.
    problem.uncertainty.g1 = Interval { lo: -0.5, hi: 0.25 };
    problem.uncertainty.g3 = Interval { lo: -0.75, hi: 0.5 };
    let (n, m, k) = (3, 1, 4);
    let perm = axis_permutation(n, m);
    for scale in [0.0, 0.5, 3.0] {
        let axis = vertices_at(&problem, scale, true);
        let full = vertices_at(&problem, scale, false);
        assert_eq!(
            (axis.a.len(), axis.b.len(), full.a.len(), full.b.len()),
            (8, 8, 8, 8)
        );
        for (v, w) in problem.uncertainty.vertices().iter().enumerate() {
            let params = AgentParameters {
                g1: agent.nominal.g1 + scale * w[0],
                g2: agent.nominal.g2 + scale * w[1],
                g3: agent.nominal.g3 + scale * w[2],
            };
            let (aa, ba) = axis_plant(m, params);
            assert!(
                axis.a[v] == aa && axis.b[v] == ba,
                "axis vertex {v} at {scale}"
            );
            for r in 0..n * k {
                for c in 0..n * k {
                    let same_axis = r / k == c / k;
                    let want = if same_axis { aa[(r % k, c % k)] } else { 0.0 };
                    assert_eq!(full.a[v][(perm[r], perm[c])], want, "Ā entry ({r}, {c})");
                }
                for input in 0..n {
                    let want = if r / k == input { ba[(r % k, 0)] } else { 0.0 };
                    assert_eq!(full.b[v][(perm[r], input)], want, "B̄ entry ({r}, {input})");
                }
            }
            if scale == 0.0 {
                assert!(full.a[v] == agent.augmented_a && full.b[v] == agent.augmented_b);
            }
        }
    }
}

/// `block_lyapunov` is `I_n ⊗ P_a` in the whole plant's state order: with
/// `K = I_n ⊗ K_a` (assembled), the whole plant's loop is the axis loop on every axis, so
/// P proves exactly what `P_a` proves on one axis, and its spectrum is `P_a`'s n times.
#[test]
fn the_whole_plant_lyapunov_matrix_proves_what_the_axis_one_proves() {
    let d = paper_design();
    let agent = &d.agents[0];
    let (n, m, k) = (3, 1, 4);
    let mut rng = SplitMix64::new(0x5eed_5a02);
    let root = random(&mut rng, k, k);
    let p_axis = &root * root.transpose() + DMatrix::identity(k, k);
    // Any axis gain: the identity holds whether or not the loop is stable.
    let k_axis = to_faer(&(100.0 * random(&mut rng, 1, k)));
    let gain = assemble_block_gain(n, m, &vec![k_axis.clone(); n]).unwrap();
    let (aa, ba) = axis_plant(m, agent.nominal);
    let axis_loop = &aa + &ba * &k_axis;
    let whole_loop = &agent.augmented_a + &agent.augmented_b * &gain;
    let p = block_lyapunov(n, m, &to_faer(&p_axis));
    let on_axis = crate::lmi::verify_certificate(&[axis_loop], &to_faer(&p_axis)).unwrap();
    let whole = crate::lmi::verify_certificate(&[whole_loop], &p).unwrap();
    for (got, want) in [
        (whole.0, on_axis.0),
        (whole.1, on_axis.1),
        (whole.2, on_axis.2),
    ] {
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }
    let mut axis_ev: Vec<f64> = p_axis.symmetric_eigenvalues().iter().copied().collect();
    axis_ev.sort_by(f64::total_cmp);
    let mut whole_ev: Vec<f64> = to_na(&p).symmetric_eigenvalues().iter().copied().collect();
    whole_ev.sort_by(f64::total_cmp);
    for (i, ev) in whole_ev.iter().enumerate() {
        let want = axis_ev[i / n];
        assert!((ev - want).abs() <= 1e-12 * want, "{ev} vs {want}");
    }
}

/// A verified solve at the paper's box: the gain is `I_n ⊗ K_a`, its norm the SVD's, its
/// decay rate at least the one asked and at most what every vertex loop's eigenvalues
/// allow, its peak input between ‖K‖₂ and κ.
#[test]
fn a_feasible_attempt_carries_the_verified_figures_of_its_gain() {
    let d = paper_design();
    let agent = &d.agents[0];
    let s = spec(BOX_AT_0_1, Some(400.0));
    let problem = problem_for(&d, agent, &s);
    let Attempt::Feasible(v) = attempt(&problem, 1.0, 0.1, None) else {
        panic!("the paper box is feasible at κ = 400");
    };
    assert!(common_axis_gain(3, 1, &v.gain).is_some());
    let svd = to_na(&v.gain).singular_values();
    assert!((v.gain_norm - svd.max()).abs() <= 1e-12 * svd.max());
    assert!(v.gain_norm <= 400.0);
    assert!(v.decay_rate >= 0.1, "{}", v.decay_rate);
    let full = vertices_at(&problem, 1.0, false);
    for (a, b) in full.a.iter().zip(&full.b) {
        let abscissa = spectral_abscissa((a + b * &v.gain).as_ref()).unwrap();
        assert!(
            abscissa <= -v.decay_rate + 1e-9,
            "{abscissa} vs {}",
            v.decay_rate
        );
    }
    assert!(v.peak_input_per_unit_error >= v.gain_norm * (1.0 - 1e-12));
    assert!(v.peak_input_per_unit_error <= 400.0 * (1.0 + 1e-9));
}

/// The refusals, each with its reason: an LMI Clarabel proves infeasible (a decay rate far
/// beyond the disk a bounded gain can reach), and a minimizer outside a gain or an input
/// bound (the program minimizes t without the bound; the check refuses it).
#[test]
fn an_attempt_is_refused_for_infeasibility_and_for_each_bound() {
    let d = paper_design();
    let agent = &d.agents[0];
    let refused = |s: &LmiSynthesisSpec, alpha: f64| match attempt(
        &problem_for(&d, agent, s),
        1.0,
        alpha,
        None,
    ) {
        Attempt::Refused(status, why) => (status, why),
        Attempt::Feasible(v) => panic!("feasible: {v:?}"),
    };
    let (status, why) = refused(&spec(BOX_AT_0_1, None), 1e9);
    assert_eq!(why, "not solved");
    assert!(status.is_infeasible(), "{status:?}");
    let (status, why) = refused(&spec(BOX_AT_0_1, Some(1.0)), 0.1);
    assert_eq!(why, "the gain fails the certificate's check");
    assert!(matches!(
        status,
        SdpStatus::Solved | SdpStatus::AlmostSolved
    ));
    let mut by_input = spec(BOX_AT_0_1, None);
    by_input.max_input = Some(InputBound {
        bound: 1.0,
        initial_error: 1.0,
    });
    assert_eq!(
        refused(&by_input, 0.1).1,
        "the gain fails the certificate's check"
    );
    // The same input bound with room: accepted.
    by_input.max_input = Some(InputBound {
        bound: 1e4,
        initial_error: 1.0,
    });
    assert!(matches!(
        attempt(&problem_for(&d, agent, &by_input), 1.0, 0.1, None),
        Attempt::Feasible(_)
    ));
}

fn known(x: f64) -> Verified {
    match feasible_up_to_one(x) {
        Attempt::Feasible(v) => v,
        Attempt::Refused(..) => unreachable!("known values are feasible"),
    }
}

/// On a feasibility that holds exactly up to 1: from (0, 10) the interval halves until
/// it is below 10⁻³ of its upper end — 14 solves (10/2¹³ = 1.2·10⁻³ is not yet below it,
/// 10/2¹⁴ is), counted from the solves already made; `max_solves` cuts it.
#[test]
fn bisection_halves_to_its_relative_tolerance_or_its_solve_limit() {
    let options = SynthesisOptions::default();
    let mut solves = 7;
    let (lo, best) = bisect(
        0.0,
        10.0,
        known(0.0),
        &mut solves,
        &options,
        feasible_up_to_one,
    );
    assert_eq!(solves, 7 + 14);
    assert!(lo <= 1.0 && 1.0 - lo <= 1e-3, "{lo}");
    assert_eq!(best.decay_rate, lo, "the best is the last feasible solve");
    let capped = SynthesisOptions {
        max_solves: 5,
        ..SynthesisOptions::default()
    };
    let mut solves = 3;
    let (lo, _) = bisect(
        0.0,
        10.0,
        known(0.0),
        &mut solves,
        &capped,
        feasible_up_to_one,
    );
    // 5, 2.5, 1.25 refused; 0.625, 0.9375 feasible.
    assert_eq!((solves, lo), (3 + 5, 0.9375));
    // An interval already within tolerance takes no solve.
    let mut solves = 0;
    let (lo, _) = bisect(
        0.9995,
        1.0,
        known(0.9995),
        &mut solves,
        &options,
        feasible_up_to_one,
    );
    assert_eq!((solves, lo), (0, 0.9995));
}

/// From 0.5 with first step 0.1: 0.6 and 0.8 feasible (the step doubling), 1.2 refused.
#[test]
fn the_gallop_doubles_its_step_to_a_bracket_or_its_cap() {
    let options = SynthesisOptions::default();
    let near = |x: f64, y: f64| (x - y).abs() < 1e-12;
    let mut solves = 2;
    let (lo, hi, best) = gallop(
        0.5,
        known(0.5),
        0.1,
        10.0,
        &mut solves,
        &options,
        feasible_up_to_one,
    );
    assert!(
        near(lo, 0.8) && near(hi, 1.2) && near(best.decay_rate, 0.8),
        "{lo} {hi}"
    );
    assert_eq!(solves, 2 + 3);
    // A cap at 1: the step to 1.2 is not made and the cap closes the bracket.
    let mut solves = 0;
    let (lo, hi, _) = gallop(
        0.5,
        known(0.5),
        0.1,
        1.0,
        &mut solves,
        &options,
        feasible_up_to_one,
    );
    assert!(near(lo, 0.8) && hi == 1.0, "{lo} {hi}");
    assert_eq!(solves, 2);
    // A step landing exactly on the cap is not made either.
    let mut solves = 0;
    let (lo, hi, _) = gallop(
        0.5,
        known(0.5),
        0.5,
        1.0,
        &mut solves,
        &options,
        feasible_up_to_one,
    );
    assert_eq!((lo, hi, solves), (0.5, 1.0, 0));
    let capped = SynthesisOptions {
        max_solves: 1,
        ..SynthesisOptions::default()
    };
    let mut solves = 4;
    let (lo, hi, _) = gallop(
        0.5,
        known(0.5),
        0.1,
        10.0,
        &mut solves,
        &capped,
        feasible_up_to_one,
    );
    assert!(near(lo, 0.6) && hi == 10.0, "{lo} {hi}");
    assert_eq!(solves, 4 + 1);
}

/// A warm start costs no solve; a cold one is one solve at 0, whose refusal is the typed
/// infeasibility with the reason, the check's words and the solver's status.
#[test]
fn the_starting_point_is_the_warm_start_or_one_solve_at_zero() {
    let mut solves = 0;
    let warm = Start {
        reached: Reached {
            value: 0.7,
            verified: known(0.7),
        },
        guess: None,
    };
    let (value, v) = starting_point(
        Some(warm),
        &mut solves,
        || unreachable!(),
        || unreachable!(),
    )
    .unwrap();
    assert_eq!((value, v.decay_rate, solves), (0.7, 0.7, 0));
    let (value, v) = starting_point(
        None,
        &mut solves,
        || feasible_up_to_one(0.25),
        || unreachable!(),
    )
    .unwrap();
    assert_eq!((value, v.decay_rate, solves), (0.0, 0.25, 1));
    let refusal = starting_point(
        None,
        &mut solves,
        || Attempt::Refused(SdpStatus::PrimalInfeasible, "not solved"),
        || "at the nominal plant".to_string(),
    );
    assert_eq!(solves, 2);
    match refusal {
        Err(SynthesisFailure::Infeasible { reason }) => assert_eq!(
            reason,
            "at the nominal plant: not solved (solver status PrimalInfeasible)"
        ),
        other => panic!("{other:?}"),
    }
}

/// A search's answer, bracketed by verified solves: the value is feasible (its gain is
/// returned) and a value one tolerance step above it is refused or beyond the cap.
fn assert_bracketed(value: f64, hi_end: f64, cap: f64, refused_above: impl Fn(f64) -> bool) {
    let above = value + 2e-2 * hi_end;
    assert!(
        above >= cap || refused_above(above),
        "{value}: {above} is still feasible"
    );
}

/// The box search at κ = 60 (s* ≈ 2, well inside the cap 8), cold and warm, and the rate
/// search over W at κ = 600, cold (doubling from 1), warm and inside a pole disk (capped
/// by its reach): each answer feasible and bracketed to its tolerance, the warm start
/// finding the cold answer. The solves each search makes are measured figures, pinned:
/// the gallop's first step, the choice of a gallop and the doubling's start and growth
/// decide how many SDPs a search costs, not its answer, so only the count shows a change
/// to them (a deliberate change re-measures them); so does the doubling's solve limit.
#[test]
fn the_searches_end_within_their_tolerance_of_a_refused_value() {
    let d = paper_design();
    let agent = &d.agents[0];
    let options = SynthesisOptions {
        relative_tolerance: 1e-2,
        ..SynthesisOptions::default()
    };
    let boxes = spec(BOX_AT_0_1, Some(60.0));
    let problem = problem_for(&d, agent, &boxes);
    let mut solves = 0;
    let cold = largest_box(&problem, 0.1, None, &options, &mut solves).unwrap();
    assert!(cold.value > 0.5 && cold.value < 7.5, "{}", cold.value);
    assert!(cold.verified.decay_rate >= 0.1);
    let refused = |s: f64| matches!(attempt(&problem, s, 0.1, None), Attempt::Refused(..));
    assert_bracketed(cold.value, 8.0, 8.0, refused);
    // 1 at 0, then the bisection of (0, 8) to 10⁻² of its upper end: at most 10 more.
    assert!((2..=11).contains(&solves), "{solves}");
    assert_eq!(solves, 8, "the cold box search's solves (pinned)");
    // Warm from half the answer, with and without a good guess.
    for (guess, pinned) in [(None, 7), (Some(cold.value), 5)] {
        let mut warm_solves = 0;
        let start = Start {
            reached: Reached {
                value: 0.5 * cold.value,
                verified: known(0.5),
            },
            guess,
        };
        let warm = largest_box(&problem, 0.1, Some(start), &options, &mut warm_solves).unwrap();
        assert!(
            (warm.value - cold.value).abs() <= 2.0 * 2e-2 * cold.value.max(1.0),
            "{guess:?}: {} vs {}",
            warm.value,
            cold.value
        );
        assert_eq!(
            warm_solves, pinned,
            "{guess:?}: the warm box search's solves (pinned)"
        );
    }
    // The rate over W.
    let rates = spec(LmiObjective::FastestDecay { scale: 1.0 }, Some(600.0));
    let problem = problem_for(&d, agent, &rates);
    let mut solves = 0;
    let fastest = fastest_decay(&problem, 1.0, None, &options, &mut solves).unwrap();
    assert!(fastest.value >= 3.37, "{}", fastest.value);
    assert!(fastest.verified.decay_rate >= fastest.value);
    let refused = |a: f64| matches!(attempt(&problem, 1.0, a, None), Attempt::Refused(..));
    assert_bracketed(fastest.value, 2.0 * fastest.value, MAX_RATE, refused);
    assert_eq!(solves, 10, "the cold rate search's solves (pinned)");
    // Warm from half the rate, without a guess: a gallop from there.
    let mut warm_solves = 0;
    let start = Start {
        reached: Reached {
            value: 0.5 * fastest.value,
            verified: known(0.5),
        },
        guess: None,
    };
    let warm = fastest_decay(&problem, 1.0, Some(start), &options, &mut warm_solves).unwrap();
    assert!(
        (warm.value - fastest.value).abs() <= 2.0 * 2e-2 * fastest.value,
        "{} vs {}",
        warm.value,
        fastest.value
    );
    assert_eq!(warm_solves, 9, "the warm rate search's solves (pinned)");
    // The doubling stops at the solve limit, which each search counts for itself: one
    // solve at 0, then one doubling step (to 1) and one bisection step (0.5), or two of
    // each (1, 2; then 1.5, 1.75).
    for (max_solves, pinned, value) in [(1, 3, 0.5), (2, 5, 1.75)] {
        let limited = SynthesisOptions {
            max_solves,
            ..options.clone()
        };
        let mut limited_solves = 0;
        let short = fastest_decay(&problem, 1.0, None, &limited, &mut limited_solves).unwrap();
        assert_eq!(
            (limited_solves, short.value),
            (pinned, value),
            "limit {max_solves}"
        );
    }
    // Inside the disk |λ + 6| ≤ 5.5 no rate reaches 11.5.
    let mut disk = rates;
    disk.pole_disk = Some(PoleDisk {
        center: -6.0,
        radius: 5.5,
    });
    let problem = problem_for(&d, agent, &disk);
    let mut solves = 0;
    let inside = fastest_decay(&problem, 1.0, None, &options, &mut solves).unwrap();
    assert!(
        inside.value > 0.5 && inside.value < 11.5,
        "{}",
        inside.value
    );
    let refused = |a: f64| matches!(attempt(&problem, 1.0, a, None), Attempt::Refused(..));
    assert_bracketed(inside.value, 11.5, 11.5, refused);
    assert_eq!(solves, 11, "the rate search in the disk's solves (pinned)");
}

/// The synthesizer's figures are its search's: the box objective reports the box found,
/// the rate objective the box it was given, and both the verified gain's figures and
/// the solves made.
#[test]
fn the_synthesizer_reports_its_searchs_figures() {
    let d = paper_design();
    let agent = &d.agents[0];
    let synthesizer = LmiSynthesizer {
        options: SynthesisOptions {
            relative_tolerance: 1e-2,
            ..SynthesisOptions::default()
        },
    };
    let boxes = spec(BOX_AT_0_1, Some(60.0));
    let problem = problem_for(&d, agent, &boxes);
    let got = synthesizer.synthesize(&problem).unwrap();
    let mut solves = 0;
    let direct = largest_box(&problem, 0.1, None, &synthesizer.options, &mut solves).unwrap();
    assert_eq!(got.figures.box_scale, direct.value);
    assert_eq!(got.figures.solves, solves);
    assert_eq!(got.figures.decay_rate, direct.verified.decay_rate);
    assert_eq!(got.figures.gain_norm, direct.verified.gain_norm);
    assert_eq!(
        got.figures.peak_input_per_unit_error,
        direct.verified.peak_input_per_unit_error
    );
    assert!(got.gain == direct.verified.gain);
    let rates = spec(LmiObjective::FastestDecay { scale: 0.5 }, Some(60.0));
    let problem = problem_for(&d, agent, &rates);
    let got = synthesizer.synthesize(&problem).unwrap();
    let mut solves = 0;
    let direct = fastest_decay(&problem, 0.5, None, &synthesizer.options, &mut solves).unwrap();
    assert_eq!(got.figures.box_scale, 0.5);
    assert_eq!(got.figures.decay_rate, direct.verified.decay_rate);
    assert_eq!(got.figures.solves, solves);
}

/// A small front of the paper (3 bounds over a range of 10, searches to 10 %): its options
/// echoed, the smallest gain norm the nominal synthesis's, the bounds geometric from 1.01
/// times it, the first point exactly a cold search at its bound and the others within
/// the tolerances of one, every norm the reported gain's own ‖K‖₂ within its bound, and
/// the solves counted one trace line each.
#[test]
fn a_small_front_is_its_searches_at_geometric_bounds() {
    use super::super::front::{tradeoff, TradeoffOptions};
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    let d = paper_design();
    let agent = &d.agents[0];
    let count = Arc::new(AtomicUsize::new(0));
    let sink = Arc::clone(&count);
    let search = SynthesisOptions {
        relative_tolerance: 0.1,
        trace: Some(crate::sdp::SolverTrace::new(move |_| {
            sink.fetch_add(1, Ordering::SeqCst);
        })),
        ..SynthesisOptions::default()
    };
    let options = TradeoffOptions {
        points: 3,
        decay_rate: 0.2,
        scale: 0.5,
        bound_range: 10.0,
        cover_gain_norm: None,
        search: search.clone(),
    };
    let front = tradeoff(&d, agent, &options).unwrap();
    assert_eq!(front.solves, count.load(Ordering::SeqCst));
    assert_eq!((front.agent, front.decay_rate, front.scale), (1, 0.2, 0.5));
    let quiet = SynthesisOptions {
        trace: None,
        ..search
    };
    let free = spec(LmiObjective::LargestBox { decay_rate: 0.2 }, None);
    let mut at_zero = quiet.clone();
    at_zero.max_scale = 0.0;
    let mut solves = 0;
    let nominal = largest_box(
        &problem_for(&d, agent, &free),
        0.2,
        None,
        &at_zero,
        &mut solves,
    )
    .unwrap();
    assert_eq!(front.smallest_gain_norm, nominal.verified.gain_norm);
    assert_eq!((front.points.len(), front.gains.len()), (3, 3));
    for (i, (point, gains)) in front.points.iter().zip(&front.gains).enumerate() {
        let want = 1.01 * front.smallest_gain_norm * 10f64.powf(i as f64 / 2.0);
        assert!((point.gain_bound - want).abs() <= 1e-12 * want, "bound {i}");
        let bounded = |objective| spec(objective, Some(point.gain_bound));
        let boxes = bounded(LmiObjective::LargestBox { decay_rate: 0.2 });
        let rates = bounded(LmiObjective::FastestDecay { scale: 0.5 });
        let mut n = 0;
        let cold_box = largest_box(&problem_for(&d, agent, &boxes), 0.2, None, &quiet, &mut n);
        let cold_rate = fastest_decay(&problem_for(&d, agent, &rates), 0.5, None, &quiet, &mut n);
        for (found, gain) in [
            (point.largest_box, &gains.largest_box),
            (point.fastest_decay, &gains.fastest_decay),
        ] {
            assert_eq!(found.is_some(), gain.is_some());
            if let (Some((_, norm)), Some(gain)) = (found, gain) {
                assert_eq!(norm, spectral_norm(gain));
                assert!(norm <= point.gain_bound);
            }
        }
        if i == 0 {
            // No warm start for the first bound: the same searches exactly (the bound
            // just above the nominal optimum may be refused: ‖K‖₂ ≤ √t only).
            let value = |r: &Result<Reached, SynthesisFailure>| r.as_ref().ok().map(|r| r.value);
            assert_eq!(point.largest_box.map(|p| p.0), value(&cold_box));
            assert_eq!(point.fastest_decay.map(|p| p.0), value(&cold_rate));
            if let (Some(g), Ok(r)) = (&gains.largest_box, &cold_box) {
                assert!(*g == r.verified.gain);
            }
        } else {
            let (s, _) = point.largest_box.expect("a box above the first bound");
            let (alpha, _) = point.fastest_decay.expect("a rate above the first bound");
            let (cold_box, cold_rate) = (cold_box.unwrap(), cold_rate.unwrap());
            // Two bisections, each to 10 % of its upper end (the box's at most 8).
            assert!(
                (s - cold_box.value).abs() <= 2.0 * 0.1 * 8.0,
                "{s} vs {}",
                cold_box.value
            );
            let top = 2.0 * alpha.max(cold_rate.value);
            assert!(
                (alpha - cold_rate.value).abs() <= 2.0 * 0.1 * top,
                "{alpha}"
            );
        }
    }
    // A design's norm to cover: the last bound is 3 times it when the range is too short
    // (only the bounds are read here: one solve a search).
    let cheap = SynthesisOptions {
        relative_tolerance: 0.5,
        max_solves: 1,
        ..quiet
    };
    let cover = 50.0 * front.smallest_gain_norm;
    let covering = TradeoffOptions {
        points: 2,
        cover_gain_norm: Some(cover),
        search: cheap.clone(),
        ..options.clone()
    };
    let front = tradeoff(&d, agent, &covering).unwrap();
    let last = front.points[1].gain_bound;
    assert!((last - 3.0 * cover).abs() <= 1e-12 * last, "{last}");
    // A norm not finite is ignored, and one within the range does not shorten it.
    for ignored in [f64::NAN, f64::INFINITY, 0.5 * front.smallest_gain_norm] {
        let front = tradeoff(
            &d,
            agent,
            &TradeoffOptions {
                points: 2,
                cover_gain_norm: Some(ignored),
                search: cheap.clone(),
                ..options.clone()
            },
        )
        .unwrap();
        let want = 10.1 * front.smallest_gain_norm;
        assert!(
            (front.points[1].gain_bound - want).abs() <= 1e-12 * want,
            "{ignored}"
        );
    }
}

/// Each unusable option alone is refused, with the values in the reason; the usable
/// edges are not.
#[test]
fn a_front_refuses_each_unusable_option() {
    use super::super::front::{tradeoff, TradeoffOptions};
    let d = paper_design();
    let good = TradeoffOptions::default();
    for bad in [
        TradeoffOptions {
            points: 1,
            ..good.clone()
        },
        TradeoffOptions {
            bound_range: 1.0,
            ..good.clone()
        },
        TradeoffOptions {
            bound_range: f64::NAN,
            ..good.clone()
        },
        TradeoffOptions {
            bound_range: f64::INFINITY,
            ..good.clone()
        },
        TradeoffOptions {
            decay_rate: -0.1,
            ..good.clone()
        },
        TradeoffOptions {
            decay_rate: f64::INFINITY,
            ..good.clone()
        },
        TradeoffOptions {
            scale: 0.0,
            ..good.clone()
        },
        TradeoffOptions {
            scale: f64::NAN,
            ..good.clone()
        },
    ] {
        match tradeoff(&d, &d.agents[0], &bad) {
            Err(SynthesisFailure::Failed { reason }) => assert!(
                reason.contains(&format!(
                    "got {} points, range {}, α {}, scale {}",
                    bad.points, bad.bound_range, bad.decay_rate, bad.scale
                )),
                "{reason}"
            ),
            other => panic!("{bad:?}: {other:?}"),
        }
    }
    // The edges that are usable: two points, a decay rate of 0 (one solve a search).
    let edge = TradeoffOptions {
        points: 2,
        decay_rate: 0.0,
        search: SynthesisOptions {
            relative_tolerance: 0.5,
            max_solves: 1,
            ..SynthesisOptions::default()
        },
        ..good
    };
    let front = tradeoff(&d, &d.agents[0], &edge).expect("usable");
    assert_eq!((front.points.len(), front.decay_rate), (2, 0.0));
}

/// Agents with the same model share one front; an agent with its own model gets its own.
#[test]
fn fronts_are_one_per_distinct_agent_model() {
    use super::super::front::TradeoffOptions;
    let mut d = paper_design();
    // As few solves as a front can make: two points, two solves a search.
    let options = TradeoffOptions {
        points: 2,
        search: SynthesisOptions {
            relative_tolerance: 0.5,
            max_solves: 2,
            ..SynthesisOptions::default()
        },
        ..TradeoffOptions::default()
    };
    let one = LmiSynthesizer::fronts(&d, &options).unwrap();
    assert_eq!(one.iter().map(|f| f.agent).collect::<Vec<_>>(), vec![1]);
    d.agents[2].nominal.g1 = 4.0;
    d.agents[3].uncertainty.g2.hi = 1.5;
    let three = LmiSynthesizer::fronts(&d, &options).unwrap();
    assert_eq!(
        three.iter().map(|f| f.agent).collect::<Vec<_>>(),
        vec![1, 3, 4]
    );
}
