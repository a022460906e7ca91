//! Unit tests of rendering on synthetic tables (no design needed).

use super::*;
use coreg_design::discrete::GainTable;
use mission::Mission;

/// Tables of the given sizes with varied, deterministic entries.
pub(crate) fn synthetic_tables(
    n: usize,
    m: usize,
    agents: usize,
    sets: usize,
    seed: u64,
) -> ControllerTables {
    let mut state = seed;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        match state % 5 {
            0 => 0.0,
            1 => (x * 40.0).round() / 2.0,
            2 => x * 1e-9,
            _ => x * 300.0,
        }
    };
    let mut inverse_factorials = vec![1.0];
    for j in 1..=m + 1 {
        let last = inverse_factorials[j - 1];
        inverse_factorials.push(last / j as f64);
    }
    ControllerTables {
        dimension: n,
        order: m,
        agent_count: agents,
        observer_mu: 10.0,
        estimator_mu: 10.0,
        sample_time: 0.001,
        observer_injection: (0..=m)
            .map(|k| 1.0 + k as f64 * 0.7320508075688772)
            .collect(),
        inverse_factorials,
        gains: (0..sets)
            .map(|_| GainTable {
                state_gain: (0..n)
                    .map(|_| (0..2 * n).map(|_| next()).collect())
                    .collect(),
                compensator_gain: (0..n)
                    .map(|_| (0..n * (m + 1)).map(|_| next()).collect())
                    .collect(),
            })
            .collect(),
        agent_gain: (0..agents).map(|i| i % sets).collect(),
        offsets: (0..agents)
            .map(|_| (0..n).map(|_| next()).collect())
            .collect(),
    }
}

/// The placeholder path and schedule of synthetic tables.
pub(crate) fn at_rest(t: &ControllerTables) -> Mission {
    Mission::at_rest(t.dimension, t.order)
}

/// The default limits with link-weight bound 1 (a scenario of unit weights).
pub(crate) fn limits() -> Limits {
    Limits::resolve(&ControllerLimits::default(), 1.0, Precision::F64)
}

pub(crate) fn options(name: &str) -> CodegenOptions {
    CodegenOptions {
        crate_name: name.into(),
        standalone: false,
        precision: Precision::F64,
        language: Language::Rust,
    }
}

/// A fresh path under the system temporary directory (not created), unique per call: the
/// crate's one scratch-directory helper (the writer's unit tests use it too).
pub(crate) fn temp_dir(label: &str) -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let k = COUNT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "coreg-codegen-unit-{label}-{}-{k}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn file<'a>(c: &'a GeneratedCrate, path: &str) -> &'a str {
    &c.files
        .iter()
        .find(|f| f.path == path)
        .unwrap_or_else(|| panic!("no {path}"))
        .contents
}

#[test]
fn renders_every_file_with_the_marker() {
    let t = synthetic_tables(3, 1, 4, 1, 1);
    let p = Provenance::new("paper", "text", None);
    let c = generate(
        &t,
        &at_rest(&t),
        &limits(),
        &p,
        &options("coreg-controller-x"),
    )
    .expect("renders");
    let paths: Vec<_> = c.files.iter().map(|f| f.path.as_str()).collect();
    assert_eq!(
        paths,
        ["Cargo.toml", "README.md", "examples/usage.rs", "src/lib.rs"]
    );
    for f in &c.files {
        let first = f.contents.lines().next().unwrap_or_default();
        assert!(first.contains(GENERATED_MARKER), "{}: {first}", f.path);
        assert!(
            f.contents.ends_with('\n') && !f.contents.ends_with("\n\n"),
            "{}",
            f.path
        );
    }
    let lib = file(&c, "src/lib.rs");
    assert!(lib.contains("\n#![no_std]\n#![forbid(unsafe_code)]\n"));
    assert!(lib.contains("pub const SCENARIO_HASH: u64 = 0x"));
    assert!(!file(&c, "Cargo.toml").contains("[workspace]"));
}

#[test]
fn output_is_a_pure_function_of_the_inputs() {
    let t = synthetic_tables(2, 3, 3, 2, 9);
    let p = Provenance::new("s", "scenario text", Some("all 7 claims PASS".into()));
    let a = generate(
        &t,
        &at_rest(&t),
        &limits(),
        &p,
        &options("coreg-controller-s"),
    )
    .expect("renders");
    let b = generate(
        &t.clone(),
        &at_rest(&t.clone()),
        &limits(),
        &p.clone(),
        &options("coreg-controller-s"),
    )
    .expect("renders");
    assert_eq!(a, b);
    let other = Provenance::new("s", "scenario text.", None);
    let c = generate(
        &t,
        &at_rest(&t),
        &limits(),
        &other,
        &options("coreg-controller-s"),
    )
    .expect("renders");
    assert_ne!(file(&a, "src/lib.rs"), file(&c, "src/lib.rs"));
    assert!(file(&a, "src/lib.rs").contains("Some(VERDICT)"));
    assert!(file(&c, "src/lib.rs").contains("CERTIFICATION: Option<&str> = None;"));
}

#[test]
fn every_table_entry_is_written_bit_for_bit() {
    let t = synthetic_tables(2, 2, 3, 2, 4);
    let c = generate(
        &t,
        &at_rest(&t),
        &limits(),
        &Provenance::new("s", "", None),
        &options("coreg-controller-s"),
    )
    .expect("renders");
    let lib = file(&c, "src/lib.rs");
    let values = t
        .gains
        .iter()
        .flat_map(|g| g.state_gain.iter().chain(&g.compensator_gain).flatten())
        .chain(t.offsets.iter().flatten())
        .chain(&t.observer_injection)
        .chain(&t.inverse_factorials);
    for &x in values {
        let lit = f64_literal(x).expect("finite");
        assert!(lib.contains(&lit), "{lit} missing");
    }
}

#[test]
fn standalone_crates_declare_an_empty_workspace() {
    let t = synthetic_tables(1, 0, 1, 1, 2);
    let mut o = options("coreg-controller-one");
    o.standalone = true;
    let c = generate(
        &t,
        &at_rest(&t),
        &limits(),
        &Provenance::new("one", "", None),
        &o,
    )
    .expect("renders");
    assert!(file(&c, "Cargo.toml").ends_with("\n[workspace]\n"));
}

#[test]
fn generated_code_is_rustfmt_clean_for_many_shapes() {
    let dir = temp_dir("rustfmt");
    let mut files = Vec::new();
    let long_name = "a-scenario-with-a-rather-long-name-that-pushes-every-line-far";
    let long_verdict = "6 of 7 claims PASS; NOT CERTIFIED: quadratic stability over W \
                        (agents 1, 2, 3, 4) \"quoted\" and non-ASCII: γ ≥ 0";
    let mut k = 0;
    for n in 1..=5 {
        for m in 0..=5 {
            k += 1;
            let agents = 1 + k % 5;
            let sets = 1 + k % 3;
            let t = synthetic_tables(n, m, agents, sets, k as u64);
            let (scenario, verdict) = if k % 2 == 0 {
                (long_name, Some(long_verdict.to_owned()))
            } else {
                ("s", None)
            };
            // Names whose `use` line in the example lands on every length around rustfmt's
            // limit (`use NAME::{EXAMPLE_IMPORTS};` of 96 to 101 columns), and long ones.
            let use_line = |name_len: usize| name_len + 9 + EXAMPLE_IMPORTS.len();
            let name = if k % 3 == 0 {
                format!("{}-{k}", &long_name[..50])
            } else if k % 3 == 1 && k < 20 {
                let target = 96 + (k / 3) % 6;
                let len = (1..=64).find(|&l| use_line(l) == target).expect("a length");
                format!("a{}", "b".repeat(len - 1))
            } else {
                default_crate_name(&format!("n{n}m{m}"))
            };
            let precision = if k % 2 == 1 {
                Precision::F32
            } else {
                Precision::F64
            };
            // Long literals in the limits (and a weight bound below 1, which the examples
            // use), the longest of each type.
            let limits = if k % 4 == 1 || k % 4 == 3 {
                let (weight, path, saturation) = match precision {
                    Precision::F64 => (0.30000000000000004, 1.2345678901234567e-300, f64::MAX),
                    Precision::F32 => (0.3, 1.2345678e-30, f64::from(f32::MAX)),
                };
                Limits::resolve(
                    &ControllerLimits {
                        max_link_weight: Some(weight),
                        max_path_magnitude: Some(path),
                        input_saturation: Some(saturation),
                    },
                    1.0,
                    precision,
                )
            } else {
                limits()
            };
            let mut opts = options(&name);
            opts.precision = precision;
            let c = generate(
                &t,
                &at_rest(&t),
                &limits,
                &Provenance::new(scenario, "", verdict),
                &opts,
            )
            .expect("renders");
            for f in c.files.iter().filter(|f| f.path.ends_with(".rs")) {
                let path = dir.join(format!("{k}-{}", f.path.replace('/', "-")));
                std::fs::create_dir_all(&dir).expect("temp dir");
                std::fs::write(&path, &f.contents).expect("write");
                files.push(path);
            }
        }
    }
    let out = std::process::Command::new("rustfmt")
        .args(["--check", "--edition", "2021"])
        .args(&files)
        .output()
        .expect("rustfmt is part of the toolchain");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn inconsistent_or_non_finite_tables_are_typed_errors() {
    let p = Provenance::new("s", "", None);
    let o = options("coreg-controller-s");
    let good = synthetic_tables(2, 1, 2, 1, 3);
    let mut t = good.clone();
    t.agent_gain[1] = 5;
    assert!(matches!(
        generate(&t, &at_rest(&t), &limits(), &p, &o),
        Err(CodegenError::InconsistentTables(_))
    ));
    let mut t = good.clone();
    t.gains[0].compensator_gain[1].pop();
    assert!(matches!(
        generate(&t, &at_rest(&t), &limits(), &p, &o),
        Err(CodegenError::InconsistentTables(_))
    ));
    let mut t = good.clone();
    t.inverse_factorials.push(0.0);
    assert!(matches!(
        generate(&t, &at_rest(&t), &limits(), &p, &o),
        Err(CodegenError::InconsistentTables(_))
    ));
    let mut t = good.clone();
    t.offsets.pop();
    assert!(matches!(
        generate(&t, &at_rest(&t), &limits(), &p, &o),
        Err(CodegenError::InconsistentTables(_))
    ));
    let mut t = good.clone();
    t.sample_time = 0.0;
    assert!(matches!(
        generate(&t, &at_rest(&t), &limits(), &p, &o),
        Err(CodegenError::InconsistentTables(_))
    ));
    let mut t = good.clone();
    t.gains[0].state_gain[1][2] = f64::NAN;
    match generate(&t, &at_rest(&t), &limits(), &p, &o) {
        Err(CodegenError::NonFinite { what }) => assert_eq!(what, "K1[1][2] of gain set 0"),
        other => panic!("{other:?}"),
    }
    let mut t = good;
    t.offsets[1][0] = f64::INFINITY;
    assert!(matches!(
        generate(&t, &at_rest(&t), &limits(), &p, &o),
        Err(CodegenError::NonFinite { .. })
    ));
}

#[test]
fn crate_names_are_checked_and_defaulted() {
    for bad in [
        "",
        "9lives",
        "a b",
        "crate",
        "std",
        "x\u{e9}",
        &"a".repeat(65),
    ] {
        assert!(validate_crate_name(bad).is_err(), "{bad:?}");
    }
    for good in ["coreg-controller-paper", "a", "A_b-9"] {
        assert!(validate_crate_name(good).is_ok(), "{good:?}");
    }
    assert_eq!(default_crate_name("paper"), "coreg-controller-paper");
    assert_eq!(
        default_crate_name("Fresh n2 / m3!"),
        "coreg-controller-fresh-n2-m3"
    );
    assert_eq!(default_crate_name("γγ"), "coreg-controller");
    assert!(default_crate_name(&"x".repeat(100)).len() <= 64);
    let t = synthetic_tables(1, 0, 1, 1, 1);
    assert!(matches!(
        generate(
            &t,
            &at_rest(&t),
            &limits(),
            &Provenance::new("s", "", None),
            &options("bad name")
        ),
        Err(CodegenError::InvalidCrateName { .. })
    ));
}

#[test]
fn write_crate_protects_foreign_files_and_removes_stale_generated_ones() {
    let t = synthetic_tables(2, 1, 2, 1, 8);
    let c = generate(
        &t,
        &at_rest(&t),
        &limits(),
        &Provenance::new("s", "", None),
        &options("coreg-controller-s"),
    )
    .expect("renders");
    let root = temp_dir("write");
    let dir = root.join("nested/crate");
    // A new directory (and missing parents) is created whole.
    let s = write::write_crate(&dir, &c).expect("writes");
    assert_eq!(s.written.len(), 4);
    assert!(std::fs::read_dir(dir.parent().expect("parent"))
        .expect("list")
        .all(|e| !e
            .expect("entry")
            .file_name()
            .to_string_lossy()
            .contains("coreg-tmp")));
    // Unchanged files are left alone; Cargo's target/ and Cargo.lock are ignored.
    std::fs::create_dir_all(dir.join("target/debug")).expect("target");
    std::fs::write(dir.join("target/debug/x"), "build output").expect("write");
    std::fs::write(dir.join("Cargo.lock"), "# lock").expect("write");
    let s = write::write_crate(&dir, &c).expect("writes");
    assert_eq!((s.written.len(), s.unchanged.len()), (0, 4));
    // A stale generated file is removed.
    let stale = dir.join("src/old.rs");
    std::fs::write(&stale, format!("// {GENERATED_MARKER} 0.0.1\n")).expect("write");
    let s = write::write_crate(&dir, &c).expect("writes");
    assert_eq!(s.removed, ["src/old.rs"]);
    assert!(!stale.exists());
    // A foreign file anywhere stops everything, before any write.
    let lib = dir.join("src/lib.rs");
    std::fs::write(&lib, format!("// {GENERATED_MARKER}\nedited")).expect("write");
    std::fs::write(dir.join("src/mine.rs"), "fn main() {}").expect("write");
    match write::write_crate(&dir, &c) {
        Err(write::WriteError::ForeignFile { file, .. }) => assert!(file.ends_with("src/mine.rs")),
        other => panic!("{other:?}"),
    }
    assert!(std::fs::read_to_string(&lib)
        .expect("lib")
        .ends_with("edited"));
    // A path that is a file is not a directory.
    let not_dir = root.join("file");
    std::fs::write(&not_dir, "x").expect("write");
    assert!(matches!(
        write::write_crate(&not_dir, &c),
        Err(write::WriteError::NotADirectory(_))
    ));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn certification_summaries_name_what_did_not_pass() {
    use coreg_certify::evidence::Evidence;
    use coreg_certify::{Claim, ClaimKind, Verdict};
    let claim = |name: &str, verdict| Claim {
        kind: ClaimKind::LeaderReachesEveryAgent,
        name: name.into(),
        test: String::new(),
        verdict,
        evidence: Evidence::LeaderReachesEveryAgent {
            unreachable: Vec::new(),
        },
        fix: None,
    };
    let claims = vec![
        claim("nominal", Verdict::Pass),
        claim("lmi", Verdict::NotCertified),
        claim("network", Verdict::Fail),
    ];
    let text = summary_of_claims(&claims);
    assert_eq!(
        text,
        "1 of 3 claims PASS; NOT CERTIFIED: lmi; FAIL: network"
    );
    assert_eq!(
        summary_of_claims(&claims[..1]),
        "all 1 claims PASS (coreg certify, default options)"
    );
}

/// The rendered constant `name` of `lib`: the text between `name: TYPE = ` and `;`.
fn constant<'a>(lib: &'a str, decl: &str) -> &'a str {
    let start = lib.find(decl).unwrap_or_else(|| panic!("no {decl}")) + decl.len();
    let end = start + lib[start..].find(';').expect("the item ends");
    &lib[start..end]
}

#[test]
fn scenario_limits_are_compiled_in_and_documented() {
    let t = synthetic_tables(2, 1, 2, 1, 9);
    let given = ControllerLimits {
        max_link_weight: Some(2.5),
        max_path_magnitude: Some(1e4),
        input_saturation: Some(30.0),
    };
    let c = generate(
        &t,
        &at_rest(&t),
        &Limits::resolve(&given, 1.0, Precision::F64),
        &Provenance::new("s", "", None),
        &options("coreg-controller-s"),
    )
    .expect("renders");
    let lib = file(&c, "src/lib.rs");
    assert_eq!(constant(lib, "pub const MAX_LINK_WEIGHT: f64 = "), "2.5");
    assert_eq!(
        constant(lib, "pub const MAX_PATH_MAGNITUDE: f64 = "),
        "10000.0"
    );
    assert_eq!(
        constant(lib, "pub const INPUT_SATURATION: Option<f64> = "),
        "Some(30.0)"
    );
    assert!(lib.contains("`control.limits.max_link_weight` of the scenario"));
    let readme = file(&c, "README.md");
    assert!(readme.contains("| input saturation (`INPUT_SATURATION`) | `Some(30.0)` | active"));
    assert!(readme.contains("The certificate does not cover saturation"));
}

#[test]
fn default_limits_refuse_the_issue_9_inputs() {
    // specs/paper.toml gives no [control.limits]: every link weight of its network is 1.
    let scenario = Scenario::from_toml_str(include_str!("../../specs/paper.toml")).expect("paper");
    let limits = Limits::for_scenario(&scenario, Precision::F64);
    assert_eq!(
        limits.max_link_weight,
        Bound {
            value: 1.0,
            source: BoundSource::Default
        }
    );
    assert_eq!(limits.max_path_magnitude.source, BoundSource::Default);
    assert_eq!(limits.max_path_magnitude.value, 2f64.powi(512));
    assert_eq!(limits.input_saturation, None);
    // Issue 9: a weight of 1e300 and a path of f64::MAX are above the defaults.
    assert!(1e300 > limits.max_link_weight.value);
    assert!(f64::MAX > limits.max_path_magnitude.value);
    let c = generate(
        &synthetic_tables(3, 1, 4, 1, 1),
        &at_rest(&synthetic_tables(3, 1, 4, 1, 1)),
        &limits,
        &Provenance::new("paper", "", None),
        &options("coreg-controller-paper"),
    )
    .expect("renders");
    let lib = file(&c, "src/lib.rs");
    assert_eq!(constant(lib, "pub const MAX_LINK_WEIGHT: f64 = "), "1.0");
    assert_eq!(
        constant(lib, "pub const MAX_PATH_MAGNITUDE: f64 = "),
        "1.3407807929942597e154"
    );
    assert_eq!(
        constant(lib, "pub const INPUT_SATURATION: Option<f64> = "),
        "None"
    );
    assert!(file(&c, "README.md")
        .contains("| input saturation (`INPUT_SATURATION`) | `None` | not active"));
}

#[test]
fn the_default_link_weight_bound_is_the_largest_link_of_the_network() {
    let text = include_str!("../../specs/paper.toml").replace(
        "edges = [{ between = [2, 3] }]",
        "edges = [{ between = [2, 3], weight = 2.5 }, { from = 0, to = 2, weight = 0.5 }]",
    );
    let scenario = Scenario::from_toml_str(&text).expect("valid scenario");
    // The heaviest link of any subgraph (2 — 3, weight 2.5; every other link weighs 1 or
    // 0.5). A link may appear once per graph, so no weights add up.
    assert_eq!(
        Limits::for_scenario(&scenario, Precision::F64)
            .max_link_weight
            .value,
        2.5
    );
    let given = text.replace(
        "sample_time = 0.001",
        "sample_time = 0.001\n[control.limits]\nmax_link_weight = 7.0",
    );
    let scenario = Scenario::from_toml_str(&given).expect("valid scenario");
    assert_eq!(
        Limits::for_scenario(&scenario, Precision::F64).max_link_weight,
        Bound {
            value: 7.0,
            source: BoundSource::Scenario
        }
    );
}

#[test]
fn invalid_limits_are_typed_errors() {
    let t = synthetic_tables(2, 1, 2, 1, 3);
    let p = Provenance::new("s", "", None);
    let o = options("coreg-controller-s");
    for (given, what) in [
        (
            ControllerLimits {
                max_link_weight: Some(0.0),
                ..ControllerLimits::default()
            },
            "max_link_weight",
        ),
        (
            ControllerLimits {
                max_path_magnitude: Some(f64::INFINITY),
                ..ControllerLimits::default()
            },
            "max_path_magnitude",
        ),
        (
            ControllerLimits {
                input_saturation: Some(f64::NAN),
                ..ControllerLimits::default()
            },
            "input_saturation",
        ),
    ] {
        match generate(
            &t,
            &at_rest(&t),
            &Limits::resolve(&given, 1.0, Precision::F64),
            &p,
            &o,
        ) {
            Err(CodegenError::InvalidLimit { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{what}: {other:?}"),
        }
    }
}

/// The n = 2, m = 3 scenario with its poles spread over a wider range (the k-th of the
/// 12 times `30^(k/11)`) and a finer sample time: a gain of ‖K‖ ≈ 1e8.
fn ill_conditioned_scenario() -> String {
    let text = include_str!("../scenarios/n2m3.toml");
    let poles = [
        -2.0, -2.5, -3.0, -3.5, -4.0, -4.5, -5.0, -5.5, -6.0, -6.5, -7.0, -7.5f64,
    ];
    let spread: Vec<String> = poles
        .iter()
        .enumerate()
        .map(|(k, p)| format!("{:?}", p * 30f64.powf(k as f64 / 11.0)))
        .collect();
    let start = text.find("poles = [").expect("the scenario lists poles");
    let end = start + text[start..].find(']').expect("the list ends") + 1;
    format!(
        "{}poles = [{}]{}",
        &text[..start],
        spread.join(", "),
        &text[end..]
    )
    .replace("sample_time = 0.001", "sample_time = 0.0001")
}

#[test]
fn an_ill_conditioned_gain_is_refused_in_f32_with_its_figure_and_rendered_in_f64() {
    let text = ill_conditioned_scenario();
    let refused = generate_from_scenario(
        &text,
        &ScenarioCodegen {
            precision: Precision::F32,
            ..ScenarioCodegen::with_policy(CertificationPolicy::Skip)
        },
    );
    let Err(CodegenError::IllConditioned {
        agent,
        precision,
        figure,
        limit,
        gamma,
        gain_norm,
        peak,
    }) = refused
    else {
        panic!("expected a refusal, got {refused:?}");
    };
    assert_eq!((precision, limit), ("f32", MAX_CONTROL_ROUNDING));
    assert!(figure > limit && figure.is_finite(), "{figure}");
    assert!(gain_norm > 1e7, "{gain_norm}");
    assert_eq!(figure, gamma * gain_norm * peak);
    // The refused agent is the worst one: its figure is the largest of the design's.
    let scenario = Scenario::from_toml_str(&text).expect("valid scenario");
    let d = design(&scenario).expect("design");
    let figures: Vec<f64> = d
        .agents
        .iter()
        .map(|a| {
            control_rounding(
                a.augmented_a.as_ref(),
                a.augmented_b.as_ref(),
                a.gain.as_ref(),
                Precision::F32.unit_roundoff(),
            )
            .expect("figure")
            .figure
        })
        .collect();
    let largest = figures.iter().copied().fold(0.0, f64::max);
    assert_eq!(figures[agent - 1], largest);
    assert_eq!(figure, largest);
    let message = refused.unwrap_err().to_string();
    for part in [
        format!("agent {agent}"),
        "too ill-conditioned for f32".to_owned(),
        "--precision f64".to_owned(),
    ] {
        assert!(message.contains(&part), "{message}");
    }
    // The same design in f64 is rendered (its figure is not asked for).
    generate_from_scenario(
        &text,
        &ScenarioCodegen {
            precision: Precision::F64,
            ..ScenarioCodegen::with_policy(CertificationPolicy::Skip)
        },
    )
    .expect("the f64 crate renders");
}

#[test]
fn the_paper_design_is_accepted_in_f32_and_records_its_figure() {
    let text = include_str!("../../specs/paper.toml");
    let c = generate_from_scenario(
        text,
        &ScenarioCodegen {
            precision: Precision::F32,
            ..ScenarioCodegen::with_policy(CertificationPolicy::Skip)
        },
    )
    .expect("the paper design is well conditioned for f32");
    let lib = file(&c, "src/lib.rs");
    assert!(lib.contains("Control-rounding figure"));
    let scenario = Scenario::from_toml_str(text).expect("paper");
    let worst = worst_control_rounding(&design(&scenario).expect("design"), Precision::F32)
        .expect("figures");
    assert!(worst.rounding.figure < MAX_CONTROL_ROUNDING);
    assert!(lib.contains(&format!(
        "F = {:.3e} (agent {}",
        worst.rounding.figure, worst.agent
    )));
    assert_eq!(constant(lib, "pub const SAMPLE_TIME: f32 = "), "0.001");
    // The f64 check is no check: f64 is the design's own precision.
    assert_eq!(
        precision_check(&design(&scenario).expect("design"), Precision::F64),
        Ok(None)
    );
}

#[test]
fn f32_crates_have_the_f32_defaults_and_refuse_values_beyond_the_f32_range() {
    let scenario = Scenario::from_toml_str(include_str!("../../specs/paper.toml")).expect("paper");
    let limits = Limits::for_scenario(&scenario, Precision::F32);
    assert_eq!(limits.max_path_magnitude.value, 2f64.powi(64));
    assert_eq!(
        limits.max_path_magnitude.value,
        Precision::F32.default_max_path_magnitude()
    );
    let mut o = options("coreg-controller-paper");
    o.precision = Precision::F32;
    let t = synthetic_tables(3, 1, 4, 1, 1);
    let c = generate(
        &t,
        &at_rest(&t),
        &limits,
        &Provenance::new("paper", "", None),
        &o,
    )
    .expect("renders");
    let lib = file(&c, "src/lib.rs");
    assert_eq!(
        constant(lib, "pub const MAX_PATH_MAGNITUDE: f32 = "),
        "1.8446744e19"
    );
    assert!(lib.contains("pub type Vector = [f32; DIMENSION];"));
    assert!(lib.contains("key: [u32; 3],"));
    // A limit beyond the f32 range is refused by name; the f64 crate takes it.
    let given = ControllerLimits {
        max_path_magnitude: Some(1e300),
        ..ControllerLimits::default()
    };
    match generate(
        &t,
        &at_rest(&t),
        &Limits::resolve(&given, 1.0, Precision::F32),
        &Provenance::new("paper", "", None),
        &o,
    ) {
        Err(CodegenError::OutOfRange {
            what,
            value,
            precision: "f32",
        }) => assert_eq!((what.as_str(), value), ("max_path_magnitude", 1e300)),
        other => panic!("expected OutOfRange, got {other:?}"),
    }
    generate(
        &t,
        &at_rest(&t),
        &Limits::resolve(&given, 1.0, Precision::F64),
        &Provenance::new("paper", "", None),
        &options("coreg-controller-paper"),
    )
    .expect("in the f64 range");
    // So is a table entry, with its name.
    let mut big = t.clone();
    big.gains[0].state_gain[1][2] = -1e39;
    match generate(
        &big,
        &at_rest(&big),
        &limits,
        &Provenance::new("paper", "", None),
        &o,
    ) {
        Err(e @ CodegenError::OutOfRange { .. }) => {
            assert!(e.to_string().contains("K1[1][2] of gain set 0"), "{e}")
        }
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn the_mission_is_the_scenarios_path_and_schedule() {
    let scenario = Scenario::from_toml_str(include_str!("../../specs/paper.toml")).expect("paper");
    let m = Mission::from_scenario(&scenario);
    assert_eq!(m.path, scenario.path);
    assert_eq!((m.dwell, m.samples_per_dwell), (Some(0.1), Some(100)));
    assert_eq!(m.subgraph_count, 6);
    // G1: 0 → 1, G2: 1 — 2, G3: 2 — 3, G4: 3 — 4, G5: 0 → 3, G6: 1 — 4 (an undirected
    // link once in each direction), sorted by subgraph, receiver, sender.
    let expected = [
        (0, 0, 1),
        (1, 2, 1),
        (1, 1, 2),
        (2, 3, 2),
        (2, 2, 3),
        (3, 4, 3),
        (3, 3, 4),
        (4, 0, 3),
        (5, 4, 1),
        (5, 1, 4),
    ];
    let links: Vec<(usize, usize, usize)> =
        m.links.iter().map(|l| (l.subgraph, l.from, l.to)).collect();
    assert_eq!(links, expected);
    assert!(m.links.iter().all(|l| l.weight == 1.0));
    // A static network: no dwell, one graph; a dwell that is no whole number of samples.
    let fixed = include_str!("../scenarios/n2m3.toml");
    let scenario = Scenario::from_toml_str(fixed).expect("n2m3");
    let m = Mission::from_scenario(&scenario);
    if matches!(scenario.network, coreg_design::scenario::Network::Static(_)) {
        assert_eq!(
            (m.dwell, m.samples_per_dwell, m.subgraph_count),
            (None, None, 1)
        );
    }
    let odd = include_str!("../../specs/paper.toml").replace("dwell = 0.1", "dwell = 0.1005");
    let m = Mission::from_scenario(&Scenario::from_toml_str(&odd).expect("valid"));
    assert_eq!((m.dwell, m.samples_per_dwell), (Some(0.1005), None));
}

#[test]
fn inconsistent_missions_are_refused() {
    let t = synthetic_tables(2, 1, 3, 1, 5);
    let p = Provenance::new("s", "", None);
    let o = options("coreg-controller-s");
    let mut short = at_rest(&t);
    short.path.pop();
    let mut narrow = at_rest(&t);
    narrow.path[0].pop();
    let mut none = at_rest(&t);
    none.subgraph_count = 0;
    let link = |subgraph, from, to| mission::Link {
        subgraph,
        from,
        to,
        weight: 1.0,
    };
    let mut cases = vec![short, narrow, none];
    for bad in [
        link(1, 0, 1),
        link(0, 0, 0),
        link(0, 0, 4),
        link(0, 4, 1),
        link(0, 2, 2),
    ] {
        let mut m = at_rest(&t);
        m.links.push(bad);
        cases.push(m);
    }
    for m in &cases {
        assert!(
            matches!(
                generate(&t, m, &limits(), &p, &o),
                Err(CodegenError::InconsistentTables(_))
            ),
            "{m:?}"
        );
    }
    // The edges of the valid ranges are accepted.
    let mut edge = at_rest(&t);
    edge.links = vec![link(0, 0, 1), link(0, 3, 2), link(0, 1, 3)];
    generate(&t, &edge, &limits(), &p, &o).expect("valid links");
}
