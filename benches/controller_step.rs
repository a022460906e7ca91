//! Criterion benchmark of one controller step (one agent, one sample) of the generated
//! paper crate (`coreg_controller_paper`) against the reference controller
//! (`coreg_sim::controller::ReferenceController`, the same discrete law on dense,
//! dynamically sized matrices), on the same realistic inputs:
//!
//! - `d1`: one agent message — the paper's switching graph has one edge per subgraph,
//!   so an agent hears at most one neighbour per sample;
//! - `d3`: three messages (the leader and two agents), a denser graph.
//!
//! The generated crate is timed directly in f64 (`paper`) and in f32 (`paper-f32`,
//! `coreg codegen --precision f32`, the same inputs rounded to f32), the C back end's
//! twins likewise (`paper-c`, `paper-c-f32`: `generated/paper-c*`, compiled by `build.rs`
//! with `-O2 -ffp-contract=off`, called through FFI), and behind the simulator's
//! [`AgentController`] adapter of the verification tests (`paper-adapter`, what the
//! closed-loop runs drive: it copies the borrowed messages into fixed-size ones).
//!
//! Before timing, the bench prints (stderr) the arithmetic lower bound of a step:
//! the floating-point operation count of the generated `step` ([`step_flops`]) and the
//! time it takes at one scalar fused multiply-add per cycle at the clock read from
//! `/proc/cpuinfo`.
//!
//! Run with `cargo bench --manifest-path benches/Cargo.toml --bench controller_step`. Targets: within 3× of the bound,
//! ≥ 10× faster than the reference controller.

use coreg_controller_paper as paper;
use coreg_controller_paper_f32 as paper_f32;
use coreg_sim::controller::{AgentController, Neighbour, ReferenceController};
use coreg_sim::distributed::initial_compensator_states;
use coreg_sim::SimConfig;
use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use std::hint::black_box;

mod support;

/// The C controllers of the paper (`generated/paper-c`, `generated/paper-c-f32`, compiled
/// by `build.rs`), declared with the layouts of their headers (n = 3, m = 1).
macro_rules! c_controller {
    ($module:ident, $real:ty, $bits:ty, $init:literal, $step:literal) => {
        mod $module {
            /// `<p>_message`.
            #[repr(C)]
            #[derive(Clone, Copy)]
            pub struct Message {
                /// 0: leader, 1: agent (a C enum, `int`-sized).
                pub sender: std::ffi::c_int,
                pub weight: $real,
                pub path: [$real; 3],
                pub pseudo_position: [$real; 3],
                pub relative_position: [$real; 3],
            }

            #[repr(C)]
            struct Coupling {
                key: [$bits; 3],
                observer: [$real; 2],
                estimator: $real,
            }

            /// `<p>_controller` (fields private to the C code).
            #[repr(C)]
            pub struct Controller {
                agent: usize,
                gain_set: usize,
                eta: [$real; 6],
                zeta: [$real; 3],
                z: [$real; 6],
                eta_carry: [$real; 6],
                zeta_carry: [$real; 3],
                z_carry: [$real; 6],
                coupling: Coupling,
            }

            extern "C" {
                #[link_name = $init]
                fn init(
                    c: *mut Controller,
                    agent: usize,
                    eta: *const $real,
                    zeta: *const $real,
                    z: *const $real,
                ) -> std::ffi::c_int;
                #[link_name = $step]
                fn step(
                    c: *mut Controller,
                    velocity: *const $real,
                    messages: *const Message,
                    count: usize,
                    dt: $real,
                    control: *mut $real,
                    index: *mut usize,
                ) -> std::ffi::c_int;
            }

            impl Controller {
                /// Agent `agent` from the state `(eta, zeta, z)`.
                pub fn new(agent: usize, eta: &[$real; 6], zeta: &[$real; 3], z: &[$real; 6]) -> Box<Self> {
                    let mut c = Box::new(std::mem::MaybeUninit::<Controller>::uninit());
                    // SAFETY: the C function initialises every field of the struct it is
                    // given (or returns an error, checked); the pointers are to arrays of
                    // the sizes the header declares.
                    unsafe {
                        let status = init(c.as_mut_ptr(), agent, eta.as_ptr(), zeta.as_ptr(), z.as_ptr());
                        assert_eq!(status, 0, "init");
                        Box::from_raw(Box::into_raw(c).cast::<Controller>())
                    }
                }

                /// One step; the status code (0 on success).
                pub fn step(&mut self, velocity: &[$real; 3], messages: &[Message], dt: $real, control: &mut [$real; 3]) -> std::ffi::c_int {
                    let mut index = 0;
                    // SAFETY: every pointer is to an array of the size the header declares;
                    // `messages` has `messages.len()` entries.
                    unsafe {
                        step(self, velocity.as_ptr(), messages.as_ptr(), messages.len(), dt, control.as_mut_ptr(), &mut index)
                    }
                }
            }
        }
    };
}

c_controller!(c_f64, f64, u64, "coreg_controller_paper_init", "coreg_controller_paper_step");
c_controller!(c_f32, f32, u32, "coreg_controller_paper_f32_init", "coreg_controller_paper_f32_step");

#[allow(dead_code)] // the bench drives only the paper adapter
#[path = "../tests/simulate/generated.rs"]
mod generated;

/// Floating-point operations of one `Controller::step` of a generated crate with
/// position dimension `n`, path order `m` (`s = m + 1` states per axis), `leaders`
/// leader messages and `agents` agent messages (`d = leaders + agents`), counted from
/// the generated code (`generated/paper/src/lib.rs`), a multiply feeding an add counted
/// once (one fused multiply-add), every other add, subtract or multiply once:
///
/// ```text
/// messages     2n·d_L + 5n·d_A       leader: (r_0 − r_i)·w + Σ: sub + FMA per axis;
///                                    agent: the same for r_j, plus (ζ_j − ζ_i − p_ji)·w
///                                    + Σ: 2 sub + FMA per axis
/// control      n²(s + 2)             u = K1 col(ζ, v) + K2 z: n rows of 2n + ns FMAs
/// coefficients 2(s + 1)              c_j = h^j/j!: one multiply for c_j, one for h^{j+1}
/// injection    s(s + 1)/2 + s        μ F(h) ℓ: triangular FMAs, then × μ per row
/// per axis     n(s² + 15s + 11)      ê: 2 sub; the steps of η and z from the higher
///                                    slots: s(s−1) FMAs; + F ℓ Σ and + g ê: 2s FMAs;
///                                    ζ's step (v h + μ' Σ): 2 FMAs; each of the 2s + 1
///                                    entries added with its carry: 1 add + TwoSum (6)
/// ```
///
/// total `2n·d_L + 5n·d_A + n²(s+2) + n(s² + 15s + 11) + s(s+1)/2 + 3s + 2`.
/// Finiteness checks (comparisons, no arithmetic) are not counted, so this is a lower
/// bound on the work, not a model of the instruction count. For the paper (n = 3,
/// m = 1) with one agent message it is 197 (104 before compensated summation).
///
/// The time bound printed from it assumes one scalar FMA per cycle at the nominal
/// clock; a superscalar core (two FP ports, SSE2 pairs, turbo above the `cpu MHz` a VM
/// reports) can beat it, so a step measured below it is not an error.
fn step_flops(n: usize, m: usize, leaders: usize, agents: usize) -> usize {
    let s = m + 1;
    let messages = 2 * n * leaders + 5 * n * agents;
    let control = n * n * (s + 2);
    let coefficients = 2 * (s + 1);
    let injection = s * (s + 1) / 2 + s;
    let axes = n * (s * s + 15 * s + 11);
    messages + control + coefficients + injection + axes
}

/// The clock in MHz from the first "cpu MHz" line of `/proc/cpuinfo`, if any.
fn clock_mhz() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines()
        .find(|l| l.starts_with("cpu MHz"))
        .and_then(|l| l.split(':').nth(1))
        .and_then(|v| v.trim().parse().ok())
}

/// Prints the operation count of `label` and its time at one FMA per cycle.
fn print_bound(label: &str, leaders: usize, agents: usize, mhz: Option<f64>) {
    let flops = step_flops(paper::DIMENSION, paper::ORDER, leaders, agents);
    let bound = match mhz {
        Some(f) => format!("{:.1} ns at {f:.0} MHz", flops as f64 / f * 1e3),
        None => "unknown (no cpu MHz in /proc/cpuinfo)".to_string(),
    };
    eprintln!(
        "controller_step/{label}: n = {}, m = {}, d = {} ({leaders} leader, {agents} agent): \
         {flops} flops (FMA = 1); bound at 1 FMA/cycle: {bound}",
        paper::DIMENSION,
        paper::ORDER,
        leaders + agents
    );
}

/// Owned inputs of one sample: velocity, dt and the message fields (leader first).
struct Inputs {
    velocity: Vec<f64>,
    dt: f64,
    leader_path: Option<Vec<f64>>,
    /// One per agent message.
    agents: Vec<AgentMessage>,
}

/// The owned fields of one agent message.
struct AgentMessage {
    weight: f64,
    /// `r_j`.
    path_estimate: Vec<f64>,
    /// `ζ_j`.
    pseudo_position: Vec<f64>,
    /// `p_j − p_i`.
    relative_position: Vec<f64>,
}

impl Inputs {
    /// Agent 1's sample at t = 0 of `config`, hearing the leader (if `leader`) and
    /// agents 2, 3, … (`agents` of them) with their seeded initial broadcasts.
    fn new(config: &SimConfig, leader: bool, agents: usize) -> Self {
        let states = initial_compensator_states(config);
        let n = config.dimension;
        let p = &config.initial_positions;
        let r = |j: usize| -> Vec<f64> {
            (0..n)
                .map(|a| states[j].eta[a * (config.order() + 1)])
                .collect()
        };
        Self {
            velocity: config.initial_velocities[0].clone(),
            dt: config.sample_time,
            leader_path: leader.then(|| config.path[0].clone()),
            agents: (1..=agents)
                .map(|j| {
                    let rel = (0..n).map(|a| p[j][a] - p[0][a]).collect();
                    AgentMessage {
                        weight: 1.0,
                        path_estimate: r(j),
                        pseudo_position: states[j].zeta.clone(),
                        relative_position: rel,
                    }
                })
                .collect(),
        }
    }

    fn sim_messages(&self) -> Vec<Neighbour<'_>> {
        let leader = self
            .leader_path
            .iter()
            .map(|path| Neighbour::Leader { weight: 1.0, path });
        let agents = self.agents.iter().map(|m| Neighbour::Agent {
            weight: m.weight,
            path_estimate: &m.path_estimate,
            pseudo_position: &m.pseudo_position,
            relative_position: &m.relative_position,
        });
        leader.chain(agents).collect()
    }

    fn paper_f32_messages(&self) -> Vec<paper_f32::Neighbour> {
        let arr = |v: &[f64]| -> paper_f32::Vector { std::array::from_fn(|k| v[k] as f32) };
        let leader = self
            .leader_path
            .iter()
            .map(|path| paper_f32::Neighbour::Leader {
                weight: 1.0,
                path: arr(path),
            });
        let agents = self.agents.iter().map(|m| paper_f32::Neighbour::Agent {
            weight: m.weight as f32,
            path_estimate: arr(&m.path_estimate),
            pseudo_position: arr(&m.pseudo_position),
            relative_position: arr(&m.relative_position),
        });
        leader.chain(agents).collect()
    }

    fn paper_messages(&self) -> Vec<paper::Neighbour> {
        let arr = |v: &[f64]| -> paper::Vector { v.try_into().expect("n entries") };
        let leader = self
            .leader_path
            .iter()
            .map(|path| paper::Neighbour::Leader {
                weight: 1.0,
                path: arr(path),
            });
        let agents = self.agents.iter().map(|m| paper::Neighbour::Agent {
            weight: m.weight,
            path_estimate: arr(&m.path_estimate),
            pseudo_position: arr(&m.pseudo_position),
            relative_position: arr(&m.relative_position),
        });
        leader.chain(agents).collect()
    }
}

/// Times `controller.step` through the simulator's [`AgentController`] interface on
/// `inputs` (the controller is generic, not `dyn`: no virtual call in the timing).
fn bench_through_interface<C: AgentController>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: String,
    mut controller: C,
    inputs: &Inputs,
    messages: &[Neighbour<'_>],
) {
    let mut control = vec![0.0; inputs.velocity.len()];
    group.bench_function(name, |b| {
        b.iter(|| {
            controller
                .step(
                    black_box(&inputs.velocity),
                    black_box(messages),
                    black_box(inputs.dt),
                    &mut control,
                )
                .expect("valid step");
            black_box(&control);
        })
    });
}

fn controller_step(c: &mut Criterion) {
    let (design, config) = support::paper_standard();
    let initial = initial_compensator_states(&config).remove(0);

    let mhz = clock_mhz();
    let cases = [("d1", false, 1), ("d3", true, 2)];
    for (label, leader, agents) in cases {
        print_bound(label, usize::from(leader), agents, mhz);
    }

    let mut group = c.benchmark_group("controller_step");
    for (label, leader, agents) in cases {
        let inputs = Inputs::new(&config, leader, agents);
        let velocity: paper::Vector = inputs.velocity.as_slice().try_into().expect("n");
        let messages = inputs.paper_messages();
        let sim_messages = inputs.sim_messages();
        let dt = inputs.dt;
        let arr = |v: &[f64]| -> paper::StateVector { v.try_into().expect("n(m+1)") };

        // The state drifts while the same inputs are replayed (the plant is not in the
        // loop) but stays finite over any bench run; the arithmetic is data-independent.
        let mut generated = paper::Controller::with_state(
            1,
            arr(&initial.eta),
            initial.zeta.as_slice().try_into().expect("n"),
            arr(&initial.z),
        )
        .expect("agent 1");
        group.bench_function(format!("paper/{label}"), |b| {
            b.iter(|| {
                black_box(
                    generated
                        .step(black_box(&velocity), black_box(&messages), black_box(dt))
                        .expect("valid step"),
                )
            })
        });

        let narrow = |v: &[f64]| -> Vec<f32> { v.iter().map(|&x| x as f32).collect() };
        let velocity_f32: paper_f32::Vector = std::array::from_fn(|k| inputs.velocity[k] as f32);
        let messages_f32 = inputs.paper_f32_messages();
        let mut single = paper_f32::Controller::with_state(
            1,
            narrow(&initial.eta).try_into().expect("n(m+1)"),
            narrow(&initial.zeta).try_into().expect("n"),
            narrow(&initial.z).try_into().expect("n(m+1)"),
        )
        .expect("agent 1");
        let dt_f32 = dt as f32;
        group.bench_function(format!("paper-f32/{label}"), |b| {
            b.iter(|| {
                black_box(
                    single
                        .step(
                            black_box(&velocity_f32),
                            black_box(&messages_f32),
                            black_box(dt_f32),
                        )
                        .expect("valid step"),
                )
            })
        });

        // The C twins, on the same inputs (f32: the same rounding as the Rust f32 crate).
        let c_messages = || -> (Vec<c_f64::Message>, Vec<c_f32::Message>) {
            let mut wide = Vec::new();
            let mut thin = Vec::new();
            let arr = |v: &[f64]| -> [f64; 3] { std::array::from_fn(|k| v[k]) };
            let arr32 = |v: &[f64]| -> [f32; 3] { std::array::from_fn(|k| v[k] as f32) };
            if let Some(path) = &inputs.leader_path {
                wide.push(c_f64::Message { sender: 0, weight: 1.0, path: arr(path), pseudo_position: [0.0; 3], relative_position: [0.0; 3] });
                thin.push(c_f32::Message { sender: 0, weight: 1.0, path: arr32(path), pseudo_position: [0.0; 3], relative_position: [0.0; 3] });
            }
            for m in &inputs.agents {
                wide.push(c_f64::Message { sender: 1, weight: m.weight, path: arr(&m.path_estimate), pseudo_position: arr(&m.pseudo_position), relative_position: arr(&m.relative_position) });
                thin.push(c_f32::Message { sender: 1, weight: m.weight as f32, path: arr32(&m.path_estimate), pseudo_position: arr32(&m.pseudo_position), relative_position: arr32(&m.relative_position) });
            }
            (wide, thin)
        };
        let (wide_messages, thin_messages) = c_messages();
        let state64 = |v: &[f64]| -> [f64; 6] { std::array::from_fn(|k| v[k]) };
        let state32 = |v: &[f64]| -> [f32; 6] { std::array::from_fn(|k| v[k] as f32) };
        let mut c_wide = c_f64::Controller::new(
            1,
            &state64(&initial.eta),
            &std::array::from_fn(|k| initial.zeta[k]),
            &state64(&initial.z),
        );
        let mut c_thin = c_f32::Controller::new(
            1,
            &state32(&initial.eta),
            &std::array::from_fn(|k| initial.zeta[k] as f32),
            &state32(&initial.z),
        );
        let c_velocity: [f64; 3] = std::array::from_fn(|k| inputs.velocity[k]);
        let mut c_control = [0.0f64; 3];
        group.bench_function(format!("paper-c/{label}"), |b| {
            b.iter(|| {
                let status = c_wide.step(
                    black_box(&c_velocity),
                    black_box(&wide_messages),
                    black_box(dt),
                    &mut c_control,
                );
                black_box((status, c_control))
            })
        });
        let mut c_control32 = [0.0f32; 3];
        group.bench_function(format!("paper-c-f32/{label}"), |b| {
            b.iter(|| {
                let status = c_thin.step(
                    black_box(&velocity_f32),
                    black_box(&thin_messages),
                    black_box(dt_f32),
                    &mut c_control32,
                );
                black_box((status, c_control32))
            })
        });

        let adapter = generated::Paper::for_config(&config).remove(0);
        bench_through_interface(
            &mut group,
            format!("paper-adapter/{label}"),
            adapter,
            &inputs,
            &sim_messages,
        );
        let reference = ReferenceController::new(&design, 1, &initial).expect("agent 1");
        bench_through_interface(
            &mut group,
            format!("reference/{label}"),
            reference,
            &inputs,
            &sim_messages,
        );
    }
    group.finish();
}

criterion_group!(benches, controller_step);
criterion_main!(benches);
