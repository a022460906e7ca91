//! Peak-memory driver of the large-swarm workload (`benches/support/large_swarm.rs`):
//! designs and simulates N agents (default 1000) for 10 s and prints the wall time of
//! the run and the size of its trace. Measure peak memory with
//! `/usr/bin/time -v target/release/examples/large_swarm [N]`.
//!
//! Also prints an FNV-1a digest of every recorded number's bits, so two builds can be
//! checked for bit-identical results; `LARGE_SWARM_NOISE=1` adds velocity and
//! relative-position noise (0.01, 0.02) to exercise the noise streams, and
//! `LARGE_SWARM_THREADS=t` steps the agents on t threads.

use coreg_sim::distributed::{reference_controllers, Distributed};
use coreg_sim::engine::{no_progress, simulate};
use coreg_sim::schedule::Schedule;
use std::time::Instant;

#[path = "../../benches/support/large_swarm.rs"]
mod workload;

fn main() {
    let agents = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let started = Instant::now();
    let (design, mut config) = workload::large_swarm(agents);
    if std::env::var_os("LARGE_SWARM_NOISE").is_some() {
        config.velocity_noise = 0.01;
        config.relative_position_noise = 0.02;
    }
    let designed = started.elapsed();
    let schedule = Schedule::new(&config.network, config.sample_time);
    let started = Instant::now();
    let controllers = reference_controllers(&design, &config).expect("controllers");
    let mut law = Distributed::new(controllers, &config, &schedule).expect("law");
    if let Some(threads) = std::env::var("LARGE_SWARM_THREADS")
        .ok()
        .and_then(|t| t.parse().ok())
    {
        law = law.with_threads(threads);
    }
    let run = simulate(&config, &mut law, &mut no_progress).expect("run");
    let total = started.elapsed();
    let mut digest: u64 = 0xcbf2_9ce4_8422_2325;
    for i in 0..run.trace.rows() {
        for x in run.trace.row(i) {
            for byte in x.to_bits().to_le_bytes() {
                digest = (digest ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    println!(
        "{agents} agents, {} s: design {:.2} s, run {:.3} s (loop {:.3} s), {} rows, trace {:.1} MB, final spread of e {:.3e}, digest {digest:016x}",
        config.horizon,
        designed.as_secs_f64(),
        total.as_secs_f64(),
        run.wall_time.as_secs_f64(),
        run.trace.rows(),
        run.trace.capacity_bytes() as f64 / 1e6,
        run.summary.metric("spread of e").map_or(f64::NAN, |m| m.final_value)
    );
}
