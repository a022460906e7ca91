//! The generated paper controller on an emulated Cortex-M4F: `firmware/` (cortex-m-rt +
//! semihosting) is built for `thumbv7em-none-eabihf` with the f64 crate and with the
//! f32 crate and run on QEMU's `mps2-an386` board under `-icount shift=0`; its outputs
//! must equal, bit for bit, the host's run of the same crate on the same input sequence
//! (`firmware/src/inputs.rs`, shared by `#[path]`). The test prints the instructions per
//! step (from SysTick, converted with the firmware's calibration loop), the stack's
//! high-water mark and the ELF's section sizes: the README's on-target table.
//!
//! Tools: the rustup target and `qemu-system-arm`. Without them the test says which is
//! missing and passes, unless `COREG_REQUIRE_TOOLS=1` (`.ci/run` installs both).

use crate::codegen::support::{repo, target_installed, tools_required};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[path = "../../firmware/src/inputs.rs"]
#[allow(dead_code)] // the firmware's constants the host does not need
mod inputs;

const TARGET: &str = "thumbv7em-none-eabihf";
/// The longest a QEMU run may take before it is killed.
const QEMU_LIMIT: Duration = Duration::from_secs(60);

/// `None` (with a message) when `tool` is missing and tools are optional.
fn require(present: bool, tool: &str, install: &str) -> Option<()> {
    if present {
        return Some(());
    }
    assert!(
        !tools_required(),
        "{tool} is missing (COREG_REQUIRE_TOOLS=1): {install}"
    );
    eprintln!("{tool} is missing: the on-target test is skipped ({install})");
    None
}

fn qemu_present() -> bool {
    Command::new("qemu-system-arm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Builds the firmware (`f32`: with the f32 crate) and returns a copy of the ELF.
fn build(f32: bool) -> PathBuf {
    let dir = repo().join("firmware");
    let target_dir = repo().join("target/firmware");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command
        .args(["build", "--release", "--target", TARGET])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", &target_dir)
        // The outer build's flags are for the host.
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    if f32 {
        command.args(["--features", "f32"]);
    }
    let out = command.output().expect("cargo runs");
    assert!(
        out.status.success(),
        "building the firmware failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let elf = target_dir.join(TARGET).join("release/coreg-firmware");
    let copy = target_dir.join(if f32 {
        "firmware-f32.elf"
    } else {
        "firmware-f64.elf"
    });
    std::fs::copy(&elf, &copy).expect("copy the ELF");
    copy
}

/// Runs `elf` on QEMU's mps2-an386 (Cortex-M4F) and returns its semihosting output
/// (written to a file beside the ELF: a pipe left unread while waiting would fill and
/// stop QEMU).
fn run_on_qemu(elf: &Path) -> String {
    let log = elf.with_extension("out");
    let stdout = std::fs::File::create(&log).expect("create the output file");
    let mut child = Command::new("qemu-system-arm")
        .args([
            "-machine",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
            "-nographic",
            "-monitor",
            "none",
            "-serial",
            "none",
            "-semihosting-config",
            "enable=on,target=native",
            "-icount",
            "shift=0,align=off,sleep=off",
            "-kernel",
        ])
        .arg(elf)
        .stdout(stdout)
        .stderr(Stdio::null())
        .spawn()
        .expect("qemu-system-arm runs");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait for qemu") {
            let output = std::fs::read_to_string(&log).expect("read the output");
            assert!(
                status.success(),
                "the firmware failed on QEMU ({status}):\n{output}"
            );
            return output;
        }
        if start.elapsed() > QEMU_LIMIT {
            let _ = child.kill();
            panic!("the firmware did not finish on QEMU within {QEMU_LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The host's lines for `sequence`, as the firmware prints them.
macro_rules! host_lines {
    ($krate:ident, $float:ty, $name:literal, $sequence:expr) => {{
        use $krate as c;
        let vector =
            |v: &[f64; inputs::N]| -> c::Vector { core::array::from_fn(|a| v[a] as $float) };
        let bits = |x: $float| u64::from(x.to_bits());
        let mut agent = c::Controller::new(1).expect("agent 1");
        let mut rng = inputs::SplitMix64(inputs::SEED);
        let mut lines = Vec::new();
        for k in 0..inputs::STEPS {
            let sample = inputs::next_sample(&mut rng, $sequence);
            let messages: Vec<c::Neighbour> = sample.messages[..sample.count]
                .iter()
                .map(|m| {
                    if m.agent {
                        c::Neighbour::Agent {
                            weight: m.weight as $float,
                            path_estimate: vector(&m.path),
                            pseudo_position: vector(&m.pseudo),
                            relative_position: vector(&m.relative),
                        }
                    } else {
                        c::Neighbour::Leader {
                            weight: m.weight as $float,
                            path: vector(&m.path),
                        }
                    }
                })
                .collect();
            lines.push(
                match agent.step(&vector(&sample.velocity), &messages, c::SAMPLE_TIME) {
                    Ok(out) => {
                        let u = out.control;
                        format!(
                            "{} {k} {:x} {:x} {:x}",
                            $name,
                            bits(u[0]),
                            bits(u[1]),
                            bits(u[2])
                        )
                    }
                    Err(e) => format!("{} {k} refused {e:?}", $name),
                },
            );
        }
        lines
    }};
}

/// The sizes of the ELF32 sections `names` (0 for a missing one).
fn section_sizes(elf: &Path, names: &[&str]) -> Vec<u64> {
    let bytes = std::fs::read(elf).expect("read the ELF");
    assert_eq!(&bytes[..5], b"\x7fELF\x01", "an ELF32 file");
    let u16_at = |at: usize| u64::from(u16::from_le_bytes([bytes[at], bytes[at + 1]]));
    let u32_at = |at: usize| {
        u64::from(u32::from_le_bytes([
            bytes[at],
            bytes[at + 1],
            bytes[at + 2],
            bytes[at + 3],
        ]))
    };
    let (shoff, shentsize, shnum, shstrndx) =
        (u32_at(0x20), u16_at(0x2e), u16_at(0x30), u16_at(0x32));
    let header = |i: u64| (shoff + i * shentsize) as usize;
    let strings = u32_at(header(shstrndx) + 0x10) as usize;
    let name_of = |i: u64| {
        let start = strings + u32_at(header(i)) as usize;
        let end = start + bytes[start..].iter().position(|&b| b == 0).unwrap_or(0);
        String::from_utf8_lossy(&bytes[start..end]).into_owned()
    };
    names
        .iter()
        .map(|name| {
            (0..shnum)
                .find(|&i| name_of(i) == *name)
                .map_or(0, |i| u32_at(header(i) + 0x14))
        })
        .collect()
}

/// One variant's figures: (name, instructions per step for varying and steady inputs,
/// stack bytes).
struct Figures {
    instructions: [f64; 2],
    stack: [u64; 2],
}

/// Checks the firmware's output against the host's lines and extracts its figures.
fn check_output(output: &str, host: &[Vec<String>; 2], what: &str) -> Figures {
    let calibration: Vec<u64> = output
        .lines()
        .find(|l| l.starts_with("calibration "))
        .expect("a calibration line")
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    let [instructions, ticks] = calibration[..] else {
        panic!("calibration line: {calibration:?}");
    };
    let per_tick = instructions as f64 / ticks as f64;
    let mut figures = Figures {
        instructions: [0.0; 2],
        stack: [0; 2],
    };
    for (s, name) in ["varying", "steady"].iter().enumerate() {
        let lines: Vec<&str> = output
            .lines()
            .filter(|l| l.starts_with(&format!("{name} ")) && !l.contains(" ticks "))
            .collect();
        assert_eq!(
            lines.len(),
            host[s].len(),
            "{what} {name}: one line per sample"
        );
        for (k, (ours, theirs)) in lines.iter().zip(&host[s]).enumerate() {
            assert_eq!(
                ours, theirs,
                "{what} {name}: sample {k} differs from the host"
            );
        }
        let summary: Vec<u64> = output
            .lines()
            .find(|l| l.starts_with(&format!("{name} ticks ")))
            .expect("a summary line")
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect();
        let [step_ticks, overhead, stack] = summary[..] else {
            panic!("summary line: {summary:?}");
        };
        figures.instructions[s] =
            (step_ticks.saturating_sub(overhead)) as f64 * per_tick / inputs::STEPS as f64;
        figures.stack[s] = stack;
    }
    figures
}

#[test]
fn the_paper_controller_runs_on_an_emulated_cortex_m4f_bit_for_bit_like_the_host() {
    if require(
        target_installed(TARGET),
        &format!("the rustup target {TARGET}"),
        &format!("rustup target add {TARGET}"),
    )
    .is_none()
        || require(
            qemu_present(),
            "qemu-system-arm",
            "apt-get install qemu-system-arm",
        )
        .is_none()
    {
        return;
    }
    let host64 = [
        host_lines!(
            coreg_controller_paper,
            f64,
            "varying",
            inputs::Sequence::Varying
        ),
        host_lines!(
            coreg_controller_paper,
            f64,
            "steady",
            inputs::Sequence::Steady
        ),
    ];
    let host32 = [
        host_lines!(
            coreg_controller_paper_f32,
            f32,
            "varying",
            inputs::Sequence::Varying
        ),
        host_lines!(
            coreg_controller_paper_f32,
            f32,
            "steady",
            inputs::Sequence::Steady
        ),
    ];
    let mut rows = Vec::new();
    for (f32, host, what) in [(false, &host64, "f64"), (true, &host32, "f32")] {
        let elf = build(f32);
        let output = run_on_qemu(&elf);
        let figures = check_output(&output, host, what);
        let sizes = section_sizes(&elf, &[".text", ".rodata", ".data", ".bss"]);
        rows.push((what, figures, sizes));
    }
    eprintln!("| precision | instructions per step (coupling recomputed / cached) | stack | .text | .rodata | .data + .bss |");
    for (what, f, s) in &rows {
        eprintln!(
            "| {what} | {:.0} / {:.0} | {} B | {} B | {} B | {} B |",
            f.instructions[0],
            f.instructions[1],
            f.stack[0].max(f.stack[1]),
            s[0],
            s[1],
            s[2] + s[3]
        );
        assert!(f.instructions.iter().all(|&x| x.is_finite() && x > 0.0));
    }
    // The single-precision FPU at work: the f32 law is far cheaper than the emulated f64.
    let (wide, narrow) = (&rows[0].1, &rows[1].1);
    assert!(narrow.instructions[1] * 4.0 < wide.instructions[1]);
}
