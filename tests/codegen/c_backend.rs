//! The C back end (`coreg codegen --lang c`): the generated C99 files compile without a
//! warning under a strict warning set, call no library function at all, and step bit for
//! bit like the Rust crate of the same design, in f64 and in f32, refusals included.
//!
//! The C compiler is `$CC` or `cc`. Without one the tests say so and pass, unless
//! `COREG_REQUIRE_TOOLS=1` (set by `.ci/run`, which installs one), where they fail naming
//! the tool.
//!
//! Bit for bit: both controllers are driven with the same inputs, exchanged as bit
//! patterns (a C driver program reads them from a file and prints every output's bits),
//! 300 steps per agent with random velocities, messages and step sizes and one input in
//! ten invalid (NaN, infinities, negative or too-heavy weights, path samples above the
//! bound, `dt ≤ 0`). At every step the status code, the offending message's index, the
//! control and the whole state must agree exactly. The two languages perform the same
//! IEEE operations in the same order (the C is compiled with `-ffp-contract=off`, so no
//! multiply-add is fused), so nothing less than equality is expected.

use super::support::{c_compiler, repo, tools_required, Rng, TempDir};
use coreg_codegen::{
    generate_from_scenario, CertificationPolicy, GeneratedCrate, Language, Precision,
    ScenarioCodegen,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The warning set of the issue, with `-Werror`.
const STRICT: [&str; 9] = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Werror",
    "-Wdouble-promotion",
    "-Wconversion",
    "-Wshadow",
    "-Wstrict-prototypes",
];

/// The paper scenario's C files in `precision` (certification skipped: the stepping does
/// not depend on it).
fn paper_c(precision: Precision) -> GeneratedCrate {
    let text = std::fs::read_to_string(repo().join("specs/paper.toml")).expect("scenario");
    generate_from_scenario(
        &text,
        &ScenarioCodegen {
            crate_name: Some("coreg-controller-paper"),
            precision,
            language: Language::C,
            ..ScenarioCodegen::with_policy(CertificationPolicy::Skip)
        },
    )
    .expect("the paper design renders in C")
}

fn write_files(krate: &GeneratedCrate, dir: &Path) {
    std::fs::create_dir_all(dir).expect("temp dir");
    for f in &krate.files {
        std::fs::write(dir.join(&f.path), &f.contents).expect("write");
    }
}

/// Runs `cc args` in `dir`; panics with the compiler's output on failure.
fn compile(cc: &str, dir: &Path, args: &[&str]) {
    let out = Command::new(cc)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the compiler runs");
    assert!(
        out.status.success(),
        "`{cc} {}` failed:\n{}{}",
        args.join(" "),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_c_files_compile_under_the_strict_warning_set_and_call_nothing() {
    let Some(cc) = c_compiler() else { return };
    for precision in [Precision::F64, Precision::F32] {
        let tmp = TempDir::new("c-strict");
        write_files(&paper_c(precision), tmp.path());
        for opt in ["-O0", "-O2"] {
            let mut args: Vec<&str> = STRICT.to_vec();
            args.extend([opt, "-ffp-contract=off", "-c", "coreg_controller_paper.c"]);
            compile(&cc, tmp.path(), &args);
            // No undefined symbol: not malloc, not libm, not even memcpy.
            match Command::new("nm")
                .args(["-u", "coreg_controller_paper.o"])
                .current_dir(tmp.path())
                .output()
            {
                Ok(out) if out.status.success() => {
                    let undefined = String::from_utf8_lossy(&out.stdout).trim().to_owned();
                    assert!(
                        undefined.is_empty(),
                        "{precision:?} {opt}: the object needs {undefined}"
                    );
                }
                _ => {
                    assert!(!tools_required(), "`nm` (binutils) not found");
                    eprintln!("`nm` not found: the undefined-symbol check is skipped");
                }
            }
        }
        let mut args: Vec<&str> = STRICT.to_vec();
        args.extend([
            "-O2",
            "-ffp-contract=off",
            "example.c",
            "coreg_controller_paper.c",
            "-o",
            "example",
        ]);
        compile(&cc, tmp.path(), &args);
        let out = Command::new(tmp.path().join("example"))
            .output()
            .expect("the example runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{stdout}");
        assert!(stdout.starts_with("after 1000 samples:"), "{stdout}");
    }
}

/// The driver: reads the initial state and the steps as bit patterns, prints each
/// step's status, index, control and state as bit patterns. `PREFIX`, `UPPER` and
/// `BITS` are substituted.
const DRIVER: &str = r#"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "coreg_controller_paper.h"

typedef PREFIX_real real;

static real read_real(FILE *in)
{
    unsigned long long bits;
    BITS narrow;
    real value;
    if (fscanf(in, "%llx", &bits) != 1) {
        exit(2);
    }
    narrow = (BITS)bits;
    memcpy(&value, &narrow, sizeof value);
    return value;
}

static void print_real(real value)
{
    BITS bits;
    memcpy(&bits, &value, sizeof bits);
    printf(" %llx", (unsigned long long)bits);
}

int main(int argc, char **argv)
{
    FILE *in = fopen(argv[argc - 1], "r");
    PREFIX_controller c;
    real eta[UPPER_STATES], zeta[UPPER_DIMENSION], z[UPPER_STATES];
    real velocity[UPPER_DIMENSION], control[UPPER_DIMENSION];
    PREFIX_message messages[8];
    unsigned long agent, steps, s, count, m, k, sender;
    if (!in || fscanf(in, "%lu %lu", &agent, &steps) != 2) {
        return 2;
    }
    for (k = 0; k < UPPER_STATES; k++) eta[k] = read_real(in);
    for (k = 0; k < UPPER_DIMENSION; k++) zeta[k] = read_real(in);
    for (k = 0; k < UPPER_STATES; k++) z[k] = read_real(in);
    if (PREFIX_init(&c, (size_t)agent, eta, zeta, z) != UPPER_OK) {
        return 3;
    }
    for (s = 0; s < steps; s++) {
        size_t index = 0;
        int status;
        real dt = read_real(in);
        for (k = 0; k < UPPER_DIMENSION; k++) velocity[k] = read_real(in);
        if (fscanf(in, "%lu", &count) != 1 || count > 8) {
            return 2;
        }
        for (m = 0; m < count; m++) {
            if (fscanf(in, "%lu", &sender) != 1) {
                return 2;
            }
            messages[m].sender = sender ? UPPER_FROM_AGENT : UPPER_FROM_LEADER;
            messages[m].weight = read_real(in);
            for (k = 0; k < UPPER_DIMENSION; k++) messages[m].path[k] = read_real(in);
            for (k = 0; k < UPPER_DIMENSION; k++) messages[m].pseudo_position[k] = read_real(in);
            for (k = 0; k < UPPER_DIMENSION; k++) messages[m].relative_position[k] = read_real(in);
        }
        for (k = 0; k < UPPER_DIMENSION; k++) control[k] = 0;
        status = (int)PREFIX_step(&c, velocity, messages, (size_t)count, dt, control, &index);
        printf("%d %lu", status, status == UPPER_OK ? 0UL : (unsigned long)index);
        PREFIX_state(&c, eta, zeta, z);
        for (k = 0; k < UPPER_DIMENSION; k++) print_real(status == UPPER_OK ? control[k] : 0);
        for (k = 0; k < UPPER_STATES; k++) print_real(eta[k]);
        for (k = 0; k < UPPER_DIMENSION; k++) print_real(zeta[k]);
        for (k = 0; k < UPPER_STATES; k++) print_real(z[k]);
        printf("\n");
    }
    return 0;
}
"#;

/// One message of a random step, in f64 (converted to the crate's type exactly once).
struct Message {
    agent: bool,
    weight: f64,
    vectors: [Vec<f64>; 3],
}

/// A random step: dt, the velocity, the messages; one input in ten is invalid.
fn random_step(
    rng: &mut Rng,
    n: usize,
    h: f64,
    (max_weight, max_path): (f64, f64),
) -> (f64, Vec<f64>, Vec<Message>) {
    let mut dt = [1e-3, 2.5e-3, 5e-3, 1e-2][rng.range(0, 4)];
    let mut velocity = rng.vector(n, -2.0, 2.0);
    let mut messages: Vec<Message> = (0..rng.range(0, 5))
        .map(|_| Message {
            agent: rng.range(0, 4) != 0,
            weight: rng.uniform(0.0, max_weight),
            vectors: [
                rng.vector(n, -3.0, 3.0),
                rng.vector(n, -3.0, 3.0),
                rng.vector(n, -3.0, 3.0),
            ],
        })
        .collect();
    if rng.range(0, 10) == 0 {
        let axis = rng.range(0, n);
        match rng.range(0, 8) {
            0 => dt = [0.0, -h, f64::NAN, f64::INFINITY][rng.range(0, 4)],
            1 => velocity[axis] = f64::NAN,
            k => {
                if messages.is_empty() {
                    messages.push(Message {
                        agent: false,
                        weight: 0.5,
                        vectors: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
                    });
                }
                let i = rng.range(0, messages.len());
                let m = &mut messages[i];
                match k {
                    2 => m.weight = -0.5,
                    3 => m.weight = 2.0 * max_weight,
                    4 => m.weight = f64::NAN,
                    5 => m.vectors[0][axis] = f64::INFINITY,
                    6 => m.vectors[2][axis] = f64::NEG_INFINITY,
                    _ => {
                        m.agent = false;
                        m.vectors[0][axis] = -2.0 * max_path;
                    }
                }
            }
        }
    }
    (dt, velocity, messages)
}

/// The Rust crate's status code of a step, as the C enum numbers it, and the index.
macro_rules! status_of {
    ($krate:ident, $result:expr) => {
        match $result {
            Ok(_) => (0, 0),
            Err($krate::StepError::InvalidSampleTime) => (1, 0),
            Err($krate::StepError::NonFiniteVelocity) => (2, 0),
            Err($krate::StepError::NonFiniteMessage { index }) => (3, index),
            Err($krate::StepError::NegativeWeight { index }) => (4, index),
            Err($krate::StepError::WeightAboveLimit { index }) => (5, index),
            Err($krate::StepError::PathAboveLimit { index }) => (6, index),
            Err($krate::StepError::NonFiniteResult) => (7, 0),
        }
    };
}

/// Drives the C controller (compiled into `driver`) and the Rust crate `$krate` with the
/// same 300 random steps per agent and compares every output bit for bit.
macro_rules! bit_for_bit {
    ($krate:ident, $float:ty, $driver:expr, $seed:expr) => {{
        use $krate as rust;
        let driver: &Path = $driver;
        let n = rust::DIMENSION;
        let l = rust::STATES;
        let cast = |x: f64| x as $float;
        let bits = |x: $float| format!("{:x}", x.to_bits());
        let mut rng = Rng::new($seed);
        let mut compared = 0usize;
        let mut refusals = 0usize;
        for agent in 1..=rust::AGENT_COUNT {
            let eta: Vec<$float> = rng.vector(l, -1.0, 1.0).into_iter().map(cast).collect();
            let zeta: Vec<$float> = rng.vector(n, -1.0, 1.0).into_iter().map(cast).collect();
            let z: Vec<$float> = rng.vector(l, -1.0, 1.0).into_iter().map(cast).collect();
            let mut ours = rust::Controller::with_state(
                agent,
                eta.clone().try_into().expect("L"),
                zeta.clone().try_into().expect("n"),
                z.clone().try_into().expect("L"),
            )
            .expect("agent");
            let steps = 300;
            let mut input = format!("{agent} {steps}\n");
            for x in eta.iter().chain(&zeta).chain(&z) {
                let _ = write!(input, "{} ", bits(*x));
            }
            input.push('\n');
            let mut expected = Vec::new();
            for _ in 0..steps {
                let limits = (
                    f64::from(rust::MAX_LINK_WEIGHT),
                    f64::from(rust::MAX_PATH_MAGNITUDE),
                );
                let (dt, velocity, messages) =
                    random_step(&mut rng, n, f64::from(rust::SAMPLE_TIME), limits);
                let (dt, velocity) = (cast(dt), velocity.into_iter().map(cast).collect::<Vec<_>>());
                let _ = write!(input, "{} ", bits(dt));
                for v in &velocity {
                    let _ = write!(input, "{} ", bits(*v));
                }
                let _ = write!(input, "{}", messages.len());
                let vector = |v: &[f64]| -> rust::Vector { core::array::from_fn(|a| cast(v[a])) };
                let rust_messages: Vec<rust::Neighbour> = messages
                    .iter()
                    .map(|m| {
                        let weight = cast(m.weight);
                        if m.agent {
                            rust::Neighbour::Agent {
                                weight,
                                path_estimate: vector(&m.vectors[0]),
                                pseudo_position: vector(&m.vectors[1]),
                                relative_position: vector(&m.vectors[2]),
                            }
                        } else {
                            rust::Neighbour::Leader {
                                weight,
                                path: vector(&m.vectors[0]),
                            }
                        }
                    })
                    .collect();
                for m in &messages {
                    let _ = write!(input, " {} {}", u8::from(m.agent), bits(cast(m.weight)));
                    for v in &m.vectors {
                        for x in v {
                            let _ = write!(input, " {}", bits(cast(*x)));
                        }
                    }
                }
                input.push('\n');
                let result = ours.step(&vector_of(&velocity), &rust_messages, dt);
                let (status, index) = status_of!(rust, result);
                refusals += usize::from(status != 0);
                let mut line = format!("{status} {index}");
                let control = result.map(|o| o.control).unwrap_or([0.0; rust::DIMENSION]);
                let (e, zt, zz) = ours.state();
                for x in control.iter().chain(e).chain(zt).chain(zz) {
                    let _ = write!(line, " {}", bits(*x));
                }
                expected.push(line);
            }
            let tmp = TempDir::new("c-steps");
            std::fs::create_dir_all(tmp.path()).expect("temp dir");
            let file = tmp.path().join("steps.txt");
            std::fs::write(&file, input).expect("write the steps");
            let out = Command::new(driver)
                .arg(&file)
                .output()
                .expect("the driver runs");
            assert!(out.status.success(), "driver failed: {:?}", out.status);
            let stdout = String::from_utf8_lossy(&out.stdout);
            let lines: Vec<&str> = stdout.lines().collect();
            assert_eq!(lines.len(), steps, "one output line per step");
            for (step, (c, r)) in lines.iter().zip(&expected).enumerate() {
                assert_eq!(
                    c,
                    r,
                    "{}: agent {agent}, step {step}: C and Rust differ",
                    stringify!($krate)
                );
                compared += 1;
            }
        }
        (compared, refusals)
    }};
}

/// A fixed-size copy (the velocity as the crate takes it).
fn vector_of<T: Copy, const K: usize>(v: &[T]) -> [T; K] {
    core::array::from_fn(|k| v[k])
}

/// Compiles the driver against the paper C files of `precision`; returns its path.
fn build_driver(cc: &str, dir: &Path, precision: Precision) -> PathBuf {
    write_files(&paper_c(precision), dir);
    let bits = match precision {
        Precision::F64 => "unsigned long long",
        Precision::F32 => "unsigned int",
    };
    let source = DRIVER
        .replace("PREFIX", "coreg_controller_paper")
        .replace("UPPER", "COREG_CONTROLLER_PAPER")
        .replace("BITS", bits);
    std::fs::write(dir.join("driver.c"), source).expect("write the driver");
    compile(
        cc,
        dir,
        &[
            "-std=c99",
            "-O2",
            "-ffp-contract=off",
            "driver.c",
            "coreg_controller_paper.c",
            "-o",
            "driver",
        ],
    );
    dir.join("driver")
}

#[test]
fn the_c_controller_steps_bit_for_bit_like_the_rust_crate() {
    let Some(cc) = c_compiler() else { return };
    let tmp = TempDir::new("c-driver");
    let wide = build_driver(&cc, &tmp.path().join("f64"), Precision::F64);
    let (compared, refusals) = bit_for_bit!(coreg_controller_paper, f64, &wide, 41);
    assert_eq!(compared, 4 * 300);
    assert!(
        refusals > 50,
        "{refusals} refusals: the invalid inputs are exercised"
    );
    let narrow = build_driver(&cc, &tmp.path().join("f32"), Precision::F32);
    let (compared, refusals) = bit_for_bit!(coreg_controller_paper_f32, f32, &narrow, 42);
    assert_eq!(compared, 4 * 300);
    assert!(refusals > 50, "{refusals} refusals");
    eprintln!("C and Rust agree bit for bit over 2 × 1200 steps (f64, f32)");
}

/// Prints the C files' path at a few times and the subgraph of the first samples, with
/// the link table, as bit patterns and integers.
const SCHEDULE_DRIVER: &str = r#"
#include <stdio.h>
#include <string.h>
#include "coreg_controller_paper.h"

int main(void)
{
    static const double times[4] = { 0.0, 0.5, 3.25, 17.0 };
    size_t i, a;
    unsigned long k;
    for (i = 0; i < 4; i++) {
        coreg_controller_paper_real r[COREG_CONTROLLER_PAPER_DIMENSION];
        coreg_controller_paper_leader_path((coreg_controller_paper_real)times[i], r);
        for (a = 0; a < COREG_CONTROLLER_PAPER_DIMENSION; a++) {
            BITS bits;
            memcpy(&bits, &r[a], sizeof bits);
            printf("%llx ", (unsigned long long)bits);
        }
    }
    printf("\n");
    for (k = 0; k < 1300; k++) {
        printf("%lu ", (unsigned long)coreg_controller_paper_subgraph_at_sample(k));
    }
    printf("\n");
    for (i = 0; i < COREG_CONTROLLER_PAPER_LINK_COUNT; i++) {
        BITS bits;
        memcpy(&bits, &coreg_controller_paper_links[i].weight, sizeof bits);
        printf("%lu %lu %lu %llx ", (unsigned long)coreg_controller_paper_links[i].subgraph,
            (unsigned long)coreg_controller_paper_links[i].from,
            (unsigned long)coreg_controller_paper_links[i].to, (unsigned long long)bits);
    }
    printf("\n");
    return 0;
}
"#;

/// The C files' path, schedule and links against the Rust crate's.
macro_rules! same_mission {
    ($krate:ident, $float:ty, $cc:expr, $dir:expr, $precision:expr) => {{
        use $krate as rust;
        let dir: &Path = $dir;
        write_files(&paper_c($precision), dir);
        let bits = match $precision {
            Precision::F64 => "unsigned long long",
            Precision::F32 => "unsigned int",
        };
        std::fs::write(
            dir.join("schedule.c"),
            SCHEDULE_DRIVER.replace("BITS", bits),
        )
        .expect("write the driver");
        compile(
            $cc,
            dir,
            &[
                "-std=c99",
                "-O2",
                "-ffp-contract=off",
                "schedule.c",
                "coreg_controller_paper.c",
                "-o",
                "schedule",
            ],
        );
        let out = Command::new(dir.join("schedule"))
            .output()
            .expect("the driver runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let lines: Vec<&str> = stdout.lines().collect();
        let mut path = String::new();
        for t in [0.0, 0.5, 3.25, 17.0] {
            for x in rust::leader_path(t as $float) {
                let _ = write!(path, "{:x} ", x.to_bits());
            }
        }
        assert_eq!(lines[0].trim_end(), path.trim_end(), "the leader's path");
        let subgraphs: Vec<String> = (0..1300u64)
            .map(|k| rust::subgraph_at_sample(k).to_string())
            .collect();
        assert_eq!(lines[1].trim_end(), subgraphs.join(" "), "the schedule");
        let links: Vec<String> = rust::links()
            .map(|l| {
                format!(
                    "{} {} {} {:x}",
                    l.subgraph,
                    l.from,
                    l.to,
                    l.weight.to_bits()
                )
            })
            .collect();
        assert_eq!(lines[2].trim_end(), links.join(" "), "the links");
    }};
}

#[test]
fn the_c_files_record_the_path_and_schedule_of_the_rust_crate() {
    let Some(cc) = c_compiler() else { return };
    let tmp = TempDir::new("c-mission");
    same_mission!(
        coreg_controller_paper,
        f64,
        &cc,
        &tmp.path().join("f64"),
        Precision::F64
    );
    same_mission!(
        coreg_controller_paper_f32,
        f32,
        &cc,
        &tmp.path().join("f32"),
        Precision::F32
    );
}
