//! Settings the checked-in examples do not cover: a random (n, m) generated into a
//! temporary directory outside the repository and tested there with Cargo, and a
//! bare-metal build of a generated crate.
//!
//! The random setting is drawn from a seed, `COREG_FRESH_SEED` if set, else a fixed one,
//! so a failure is reproducible; the test prints the seed and the setting.

use super::support::{
    assert_rustfmt_clean, target_installed, tools_required, Rng, TempDir, EXAMPLES,
};
use coreg_codegen::write::write_crate;
use coreg_codegen::{generate_from_scenario, CertificationPolicy, Precision, ScenarioCodegen};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// The bare-metal target tried by [`a_generated_crate_builds_for_a_bare_metal_target`].
const BARE_METAL: &str = "thumbv7em-none-eabihf";

/// A valid scenario for dimension `n` and path order `m`, everything else random.
fn scenario_text(rng: &mut Rng, n: usize, m: usize) -> String {
    let agents = rng.range(1, 4);
    let mut s = format!(
        "name = \"fresh-n{n}-m{m}\"\n\
         description = \"random setting of the fresh-setting test\"\n\n\
         [agents]\ncount = {agents}\ndimension = {n}\nnominal = ["
    );
    // Two nominal models, dealt at random: one or two gain sets.
    let models = [
        "{ g1 = 5.0, g2 = -10.0, g3 = 8.0 }",
        "{ g1 = 2.0, g2 = -4.0, g3 = 5.0 }",
    ];
    for i in 0..agents {
        let _ = write!(
            s,
            "{}{}",
            if i > 0 { ", " } else { "" },
            models[rng.range(0, 2)]
        );
    }
    s += "]\nuncertainty = { g1 = [-0.5, 0.5], g2 = [-1.0, 1.0], g3 = [-0.5, 0.5] }\n\n";
    let vectors = |rng: &mut Rng, count: usize| {
        let rows: Vec<String> = (0..count)
            .map(|_| format!("{:?}", rng.vector(n, -2.0, 2.0)))
            .collect();
        format!("[{}]", rows.join(", "))
    };
    let _ = writeln!(s, "[path]\ncoefficients = {}\n", vectors(rng, m + 1));
    let _ = writeln!(s, "[formation]\noffsets = {}\n", vectors(rng, agents));
    s += "[network]\nedges = [{ from = 0, to = 1 }";
    for i in 1..agents {
        let _ = write!(s, ", {{ between = [{i}, {}] }}", i + 1);
    }
    s += "]\n\n[observer]\nmu = 10.0\n\n[estimator]\nmu = 10.0\n\n[control]\n";
    s += "placement = \"per-axis\"\npoles = [";
    let poles: Vec<String> = (0..n * (m + 3))
        .map(|k| format!("{:?}", -2.0 - 0.5 * (k / n) as f64 - 0.01 * (k % n) as f64))
        .collect();
    s += &poles.join(", ");
    s += "]\nsample_time = 0.001\n";
    // Scenario-given limits, so the crate's own tests check that they are enforced (a
    // link-weight bound at or above the network's weight 1 — below it the scenario is
    // refused — a path bound, and the saturation clamp).
    let weight = [1.0, 2.5][rng.range(0, 2)];
    let _ = write!(
        s,
        "\n[control.limits]\nmax_link_weight = {weight:?}\nmax_path_magnitude = 1e4\n\
         input_saturation = 50.0\n"
    );
    s
}

/// Runs `cargo <args>` in `dir` with its own target directory, offline.
fn cargo(dir: &Path, target: &Path, args: &[&str]) -> std::process::Output {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    Command::new(cargo)
        .args(args)
        .arg("--offline")
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target)
        .output()
        .expect("cargo runs")
}

fn assert_success(what: &str, out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{what} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_random_new_setting_generates_a_crate_whose_tests_pass() {
    let seed = std::env::var("COREG_FRESH_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(7);
    let mut rng = Rng::new(seed);
    let (n, m) = (rng.range(1, 5), rng.range(0, 5));
    eprintln!("fresh setting: seed {seed}, n = {n}, m = {m}");
    let text = scenario_text(&mut rng, n, m);
    // Both precisions: the f32 crate's own tests hold it to tolerances derived from f32's
    // unit roundoff, in the same random setting.
    for precision in [Precision::F64, Precision::F32] {
        let float = precision.type_name();
        let krate = generate_from_scenario(
            &text,
            &ScenarioCodegen {
                standalone: true,
                precision,
                ..ScenarioCodegen::with_policy(CertificationPolicy::Skip)
            },
        )
        .unwrap_or_else(|e| panic!("seed {seed}, {float}: {e}\nscenario:\n{text}"));
        let lib = krate
            .files
            .iter()
            .find(|f| f.path == "src/lib.rs")
            .expect("lib.rs");
        // The scenario's limits are compiled in; the crate's own tests enforce them.
        for item in [
            format!("pub const MAX_PATH_MAGNITUDE: {float} = 10000.0;"),
            format!("pub const INPUT_SATURATION: Option<{float}> = Some(50.0);"),
        ] {
            assert!(lib.contents.contains(&item), "lib.rs lacks `{item}`");
        }
        let tmp = TempDir::new("fresh");
        let dir = tmp.path().join("crate");
        write_crate(&dir, &krate).expect("writes the crate");
        assert_rustfmt_clean(&[dir.join("src/lib.rs"), dir.join("examples/usage.rs")]);
        let out = cargo(&dir, &tmp.path().join("target"), &["test"]);
        assert_success(
            &format!("`cargo test` of the n = {n}, m = {m} {float} crate (seed {seed})"),
            &out,
        );
        // The unit tests and the doc test both ran.
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.matches("test result: ok.").count() >= 2, "{stdout}");
    }
}

/// `#![no_std]` in the generated `lib.rs` is what guarantees the crate needs no `std`
/// (a use of `std` does not compile under it). When a bare-metal target's `core` is
/// installed (`rustup target add thumbv7em-none-eabihf`), this also builds the paper
/// crate for it; otherwise it says so and checks only the attribute.
#[test]
fn a_generated_crate_builds_for_a_bare_metal_target() {
    let example = &EXAMPLES[0];
    let krate = generate_from_scenario(
        &example.scenario_text(),
        &ScenarioCodegen {
            crate_name: Some(example.name),
            standalone: true,
            precision: example.precision,
            ..ScenarioCodegen::with_policy(CertificationPolicy::Skip)
        },
    )
    .expect("paper crate");
    let lib = krate
        .files
        .iter()
        .find(|f| f.path == "src/lib.rs")
        .expect("lib.rs");
    assert!(lib.contents.contains("\n#![no_std]\n"));
    assert!(lib.contents.contains("\n#![forbid(unsafe_code)]\n"));
    if !target_installed(BARE_METAL) {
        // `.ci/run` installs the target and sets COREG_REQUIRE_TOOLS=1: there a missing
        // target is a failure, not a skip.
        assert!(
            !tools_required(),
            "the rustup target {BARE_METAL} is not installed and COREG_REQUIRE_TOOLS=1 is set: \
             install it with `rustup target add {BARE_METAL}`"
        );
        eprintln!(
            "SKIPPED the bare-metal build: the rustup target {BARE_METAL} is not installed \
             (`rustup target add {BARE_METAL}`); checked the #![no_std] attribute only"
        );
        return;
    }
    let tmp = TempDir::new("bare-metal");
    let dir = tmp.path().join("crate");
    write_crate(&dir, &krate).expect("writes the crate");
    let out = cargo(
        &dir,
        &tmp.path().join("target"),
        &["build", "--lib", "--release", "--target", BARE_METAL],
    );
    assert_success(&format!("`cargo build --target {BARE_METAL}`"), &out);
}

/// The host-target half of the `no_std` guarantee, run whether or not a bare-metal
/// target is installed: a `#![no_std]` static library with its own panic handler and
/// `panic = "abort"` depends on the generated paper crate and calls
/// `Controller::step`. It builds and links only if nothing in the dependency graph
/// needs `std` (a `std` dependency would clash with the probe's `#[panic_handler]`).
#[test]
fn a_generated_crate_links_into_a_no_std_static_library() {
    let example = &EXAMPLES[0];
    let krate = generate_from_scenario(
        &example.scenario_text(),
        &ScenarioCodegen {
            crate_name: Some(example.name),
            standalone: false,
            precision: example.precision,
            ..ScenarioCodegen::with_policy(CertificationPolicy::Skip)
        },
    )
    .expect("paper crate");
    let tmp = TempDir::new("no-std-probe");
    write_crate(&tmp.path().join("controller"), &krate).expect("writes the crate");
    let probe = tmp.path().join("probe");
    std::fs::create_dir_all(&probe).expect("probe directory");
    std::fs::write(
        probe.join("Cargo.toml"),
        format!(
            "[package]\nname = \"no-std-probe\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n\
             [lib]\npath = \"lib.rs\"\ncrate-type = [\"staticlib\"]\n\n\
             [dependencies]\n{} = {{ path = \"../controller\" }}\n\n\
             [profile.dev]\npanic = \"abort\"\n\n[profile.release]\npanic = \"abort\"\n\n\
             [workspace]\n",
            example.name
        ),
    )
    .expect("probe manifest");
    std::fs::write(
        probe.join("lib.rs"),
        format!(
            "#![no_std]\n\
             use {}::{{Controller, Neighbour}};\n\
             #[panic_handler]\n\
             fn panic(_: &core::panic::PanicInfo) -> ! {{ loop {{}} }}\n\
             #[no_mangle]\n\
             pub extern \"C\" fn probe_step(x: f64) -> f64 {{\n\
             \x20   let Ok(mut c) = Controller::new(1) else {{ return f64::NAN }};\n\
             \x20   let heard = [Neighbour::Leader {{ weight: 1.0, path: [x; 3] }}];\n\
             \x20   match c.step(&[0.0; 3], &heard, 0.001) {{\n\
             \x20       Ok(out) => out.control[0],\n\
             \x20       Err(_) => f64::NAN,\n\
             \x20   }}\n\
             }}\n",
            example.name.replace('-', "_")
        ),
    )
    .expect("probe source");
    let out = cargo(&probe, &tmp.path().join("target"), &["build", "--release"]);
    assert_success(
        "`cargo build` of a no_std static library using the crate",
        &out,
    );
}
