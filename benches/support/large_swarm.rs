//! The large-swarm workload shared by the `large_swarm` bench and the `large_swarm`
//! example of `coreg-sim` (peak-memory driver): N agents in the plane (n = 2) tracking
//! a straight line (m = 1), linked in a ring plus one seeded random chord per agent,
//! the leader heard by agent 1; 1 kHz controller, 10 s, a row recorded every 0.1 s.

use coreg_design::design::{design, Design};
use coreg_design::scenario::Scenario;
use coreg_sim::SimConfig;
use std::fmt::Write;

/// Simulated time of the workload, seconds.
pub const HORIZON: f64 = 10.0;
/// Interval between recorded rows, seconds (a decimated trace: 101 rows).
pub const RECORD_INTERVAL: f64 = 0.1;

/// The scenario text of `agents` agents (ring + seeded chords).
pub fn scenario_text(agents: usize, seed: u64) -> String {
    let mut s = String::new();
    let mut state = seed;
    let mut next = move || {
        // SplitMix64: a seeded, dependency-free draw of the chords.
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let list = |f: &dyn Fn(usize) -> String| (0..agents).map(f).collect::<Vec<_>>().join(", ");
    let angle = |i: usize| 2.0 * std::f64::consts::PI * i as f64 / agents as f64;
    let _ = writeln!(s, "name = \"swarm{agents}\"");
    let _ = writeln!(s, "[agents]\ncount = {agents}\ndimension = 2");
    let _ = writeln!(s, "nominal = {{ g1 = 5.0, g2 = -10.0, g3 = 8.0 }}");
    let _ = writeln!(
        s,
        "uncertainty = {{ g1 = [-1.0, 1.0], g2 = [-2.0, 2.0], g3 = [-1.0, 1.0] }}"
    );
    let _ = writeln!(s, "[path]\ncoefficients = [[-10.0, 5.0], [2.0, 4.0]]");
    let radius = agents as f64 / 4.0;
    let _ = writeln!(
        s,
        "[formation]\noffsets = [{}]",
        list(&|i| format!(
            "[{:.6}, {:.6}]",
            radius * angle(i).cos(),
            radius * angle(i).sin()
        ))
    );
    let mut edges = vec!["{ from = 0, to = 1 }".to_string()];
    for i in 1..=agents {
        let j = i % agents + 1;
        if j != i {
            edges.push(format!("{{ between = [{i}, {j}] }}"));
        }
    }
    // Each unordered pair at most once (the scenario validator rejects duplicates).
    let mut chords = std::collections::BTreeSet::new();
    for i in 1..=agents {
        let j = (next() % agents as u64) as usize + 1;
        if j != i
            && j != i % agents + 1
            && i != j % agents + 1
            && chords.insert((i.min(j), i.max(j)))
        {
            edges.push(format!("{{ between = [{i}, {j}] }}"));
        }
    }
    let _ = writeln!(s, "[network]\nedges = [{}]", edges.join(", "));
    let _ = writeln!(s, "[observer]\nmu = 10.0\n[estimator]\nmu = 10.0");
    let _ = writeln!(
        s,
        "[control]\nplacement = \"per-axis\"\npoles = [-5.0, -5.5, -6.0, -6.5, -5.0, -5.5, -6.0, -6.5]\nsample_time = 0.001"
    );
    let _ = writeln!(
        s,
        "[simulation]\nhorizon = {HORIZON}\nplant_steps_per_sample = 1\nseed = 1477"
    );
    let _ = writeln!(
        s,
        "initial_positions = [{}]",
        list(&|i| format!(
            "[{:.6}, {:.6}]",
            (radius + 1.0) * angle(i).cos(),
            radius * angle(i).sin()
        ))
    );
    let _ = writeln!(
        s,
        "initial_velocities = [{}]",
        list(&|_| "[0.1, 0.2]".into())
    );
    let _ = writeln!(s, "controller_initial_range = [0.0, 0.5]");
    let _ = writeln!(
        s,
        "true_uncertainty = [{}]",
        list(&|i| format!(
            "[{:.2}, {:.2}, {:.2}]",
            0.5 - (i % 3) as f64 * 0.4,
            -1.0,
            0.3
        ))
    );
    let _ = writeln!(s, "velocity_noise = 0.0\nrelative_position_noise = 0.0");
    s
}

/// The design and run config of the workload with `agents` agents.
pub fn large_swarm(agents: usize) -> (Design, SimConfig) {
    let scenario = Scenario::from_toml_str(&scenario_text(agents, 1477)).expect("valid scenario");
    let design = design(&scenario).expect("design");
    let mut config = SimConfig::from_scenario(&scenario).expect("simulation");
    config.record_interval = RECORD_INTERVAL;
    (design, config)
}
