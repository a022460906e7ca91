//! A bare-metal test firmware: the generated paper controller (`generated/paper`, or
//! `generated/paper-f32` with the `f32` feature) on an emulated Cortex-M4F (QEMU
//! `mps2-an386`), agent 1 stepped through the fixed input sequence of `inputs.rs`.
//!
//! For each of the two sequences of `inputs.rs` (`varying`: the coupling responses
//! recomputed every sample; `steady`: computed once, then cached), it prints one line per
//! sample (the sequence's name, K and the bit patterns of the control, in hex), then
//! `NAME ticks T overhead T0 stack B`: the SysTick ticks spent inside
//! `Controller::step` over all samples (the timer read just before and after each call),
//! the ticks of as many empty read pairs, and the deepest the stack went while stepping
//! (found by painting it first, in a pass without output); then it exits with status 0.
//! First it prints `calibration I instructions T ticks` for a loop of known instruction
//! count (I instructions took T ticks). Under `-icount shift=0` QEMU's virtual clock
//! advances by a fixed time per instruction and SysTick counts that clock, so ticks are a
//! deterministic measure of instructions (20 per tick, as the calibration shows, with
//! QEMU 7.2); the host test converts with the calibration, not with an assumed clock.

#![no_std]
#![no_main]

use core::panic::PanicInfo;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};

#[cfg(not(feature = "f32"))]
use coreg_controller_paper as controller;
#[cfg(feature = "f32")]
use coreg_controller_paper_f32 as controller;

#[path = "inputs.rs"]
mod inputs;

/// The controller's floating-point type.
#[cfg(not(feature = "f32"))]
type Float = f64;
#[cfg(feature = "f32")]
type Float = f32;

/// Bytes of stack painted below the current stack pointer before stepping.
const PAINT: usize = 16 * 1024;
const PATTERN: u32 = 0xC0DE_5EED;
/// Iterations of the calibration loop.
const CALIBRATION_LOOPS: u32 = 1_000_000;

#[panic_handler]
fn panic(info: &PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

fn vector(v: &[f64; inputs::N]) -> controller::Vector {
    core::array::from_fn(|a| v[a] as Float)
}

/// The bit pattern of x, widened to u64.
fn bits(x: Float) -> u64 {
    x.to_bits().into()
}

/// Fills the `PAINT` bytes below the stack pointer (less a margin for this function's
/// own frame) with `PATTERN`; returns the lowest painted address.
#[inline(never)]
fn paint_stack() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let low = sp - PAINT;
    let high = sp - 256;
    let mut at = low;
    while at < high {
        // SAFETY: [low, high) is unused stack below the live frames of this
        // single-threaded firmware (4 MiB of RAM, the stack at its top).
        unsafe { core::ptr::write_volatile(at as *mut u32, PATTERN) };
        at += 4;
    }
    low
}

/// The deepest painted word that was overwritten: the stack's low-water mark.
fn low_water(low: usize, sp: usize) -> usize {
    let mut at = low;
    while at < sp {
        // SAFETY: reads of the painted region, which is plain RAM.
        if unsafe { core::ptr::read_volatile(at as *const u32) } != PATTERN {
            return at;
        }
        at += 4;
    }
    sp
}

/// SysTick ticks from `start` to `end` of its 24-bit down-counter.
fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & 0x00FF_FFFF
}

/// Steps agent 1 through the input sequence, handing each sample's result to `report`
/// and adding the ticks spent in `step` (and in an empty timer read pair) to the totals.
fn run(
    sequence: inputs::Sequence,
    report: &mut dyn FnMut(usize, Result<controller::Vector, controller::StepError>),
    ticks: &mut u32,
    overhead: &mut u32,
) {
    let Ok(mut agent) = controller::Controller::new(1) else {
        hprintln!("no agent 1");
        debug::exit(debug::EXIT_FAILURE);
        return;
    };
    let mut rng = inputs::SplitMix64(inputs::SEED);
    for k in 0..inputs::STEPS {
        let sample = inputs::next_sample(&mut rng, sequence);
        let velocity = vector(&sample.velocity);
        let messages: [controller::Neighbour; inputs::MAX_MESSAGES] =
            core::array::from_fn(|i| {
                let m = &sample.messages[i];
                if m.agent {
                    controller::Neighbour::Agent {
                        weight: m.weight as Float,
                        path_estimate: vector(&m.path),
                        pseudo_position: vector(&m.pseudo),
                        relative_position: vector(&m.relative),
                    }
                } else {
                    controller::Neighbour::Leader {
                        weight: m.weight as Float,
                        path: vector(&m.path),
                    }
                }
            });
        let heard = &messages[..sample.count];
        let empty_start = SYST::get_current();
        let empty_end = SYST::get_current();
        *overhead += elapsed(empty_start, empty_end);
        let start = SYST::get_current();
        let result = agent.step(&velocity, heard, controller::SAMPLE_TIME);
        let end = SYST::get_current();
        *ticks += elapsed(start, end);
        report(k, result.map(|out| out.control));
    }
}

#[entry]
fn main() -> ! {
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();

    // Calibration: `delay(2 n)` is a loop of n iterations of two instructions
    // (`subs`, `bne`), so the ticks it takes give the instructions per tick.
    let start = SYST::get_current();
    cortex_m::asm::delay(2 * CALIBRATION_LOOPS);
    let end = SYST::get_current();
    hprintln!(
        "calibration {} instructions {} ticks",
        2 * CALIBRATION_LOOPS,
        elapsed(start, end)
    );
    for (name, sequence) in [
        ("varying", inputs::Sequence::Varying),
        ("steady", inputs::Sequence::Steady),
    ] {
        // Pass 1, measured: the stack painted, no output while stepping.
        let sp = cortex_m::register::msp::read() as usize;
        let low = paint_stack();
        let (mut ticks, mut overhead) = (0u32, 0u32);
        run(sequence, &mut |_, _| {}, &mut ticks, &mut overhead);
        let deepest = low_water(low, sp);
        // Pass 2: the same samples, every output printed.
        let (mut unused_ticks, mut unused_overhead) = (0u32, 0u32);
        run(
            sequence,
            &mut |k, result| match result {
                Ok(u) => hprintln!(
                    "{} {} {:x} {:x} {:x}",
                    name,
                    k,
                    bits(u[0]),
                    bits(u[1]),
                    bits(u[2])
                ),
                Err(e) => hprintln!("{} {} refused {:?}", name, k, e),
            },
            &mut unused_ticks,
            &mut unused_overhead,
        );
        hprintln!("{} ticks {} overhead {} stack {}", name, ticks, overhead, sp - deepest);
    }
    debug::exit(debug::EXIT_SUCCESS);
    loop {}
}
