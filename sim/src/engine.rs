//! The sampled-data simulation loop ([`simulate`]).
//!
//! Time advances in controller samples `t_k = k h` (computed as `k · h`, never by
//! accumulation). At each sample the engine
//! 1. evaluates the exact leader path `r_0(t_k)` and its derivatives,
//! 2. picks the active subgraph ([`Schedule::index_at_sample`]: switch instants are hit
//!    exactly when the dwell is a whole number of samples),
//! 3. lets the law compute the held inputs from the state at `t_k` (recording a row
//!    every `record_every` samples, estimates taken *before* the law steps),
//! 4. integrates the true plant over `[t_k, t_{k+1}]` with `plant_steps_per_sample`
//!    RK4 steps under that zero-order-hold input.
//!
//! A law that declares [`SampledLaw::continuous_feedback`] (the comparison law) is
//! instead evaluated at every RK4 stage, i.e. applied in continuous time; the recorded
//! input is the one at the sample instant.
//!
//! Before anything is allocated the run is checked against the resource budget
//! ([`crate::budget`]): the trace is sized to the rows recorded (one every
//! `record_every` samples), never to the horizon, so a long horizon with a coarse
//! record interval runs in constant memory. All buffers are allocated before the loop;
//! the loop itself allocates nothing (except the per-sample scoped threads of a large
//! swarm, [`crate::distributed::Distributed`]).

use crate::config::SimConfig;
use crate::error::SimError;
use crate::law::{SampleContext, SampledLaw};
use crate::metrics::{fill_metrics_with, MetricsScratch, Summary};
use crate::path::Path;
use crate::plant::Plant;
use crate::schedule::Schedule;
use crate::trace::{Layout, Trace};
use std::time::{Duration, Instant};

/// The result of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The run's name (from its config).
    pub name: String,
    /// The recorded time series.
    pub trace: Trace,
    /// Final and worst metrics.
    pub summary: Summary,
    /// Controller samples simulated.
    pub samples: usize,
    /// Wall-clock time of the loop.
    pub wall_time: Duration,
}

/// Flattens N vectors of length n.
pub(crate) fn flatten(rows: &[Vec<f64>]) -> Vec<f64> {
    rows.iter().flatten().copied().collect()
}

/// A progress callback that does nothing.
pub fn no_progress(_fraction: f64) {}

/// Everything the loop needs besides the law, preallocated.
pub(crate) struct Workspace {
    pub layout: Layout,
    pub schedule: Schedule,
    pub path: Path,
    pub offsets: Vec<f64>,
    pub r0: Vec<f64>,
    pub r0_dot: Vec<f64>,
    pub r0_ddot: Vec<f64>,
    pub estimates_r: Vec<f64>,
    pub estimates_zeta: Vec<f64>,
    pub trace: Trace,
    pub metrics: MetricsScratch,
}

impl Workspace {
    pub fn new(config: &SimConfig, estimates: bool) -> Self {
        let (n, agents) = (config.dimension, config.agents());
        let layout = Layout {
            n,
            agents,
            estimates,
        };
        let rows = crate::budget::trace_rows(config);
        Self {
            layout,
            schedule: Schedule::new(&config.network, config.sample_time),
            path: Path::new(&config.path),
            offsets: flatten(&config.offsets),
            r0: vec![0.0; n],
            r0_dot: vec![0.0; n],
            r0_ddot: vec![0.0; n],
            estimates_r: vec![0.0; n * agents],
            estimates_zeta: vec![0.0; n * agents],
            trace: Trace::with_capacity(layout, rows),
            metrics: MetricsScratch::default(),
        }
    }

    pub fn eval_path(&mut self, t: f64) {
        self.path.value_into(t, &mut self.r0);
        self.path.derivative_into(1, t, &mut self.r0_dot);
        self.path.derivative_into(2, t, &mut self.r0_ddot);
    }

    /// Records one row (estimates from `estimates_*` if the layout has them).
    pub fn record(
        &mut self,
        t: f64,
        positions: &[f64],
        velocities: &[f64],
        controls: &[f64],
    ) -> Result<(), SimError> {
        let layout = self.layout;
        let n = layout.n;
        let row = self.trace.push_row();
        row[Layout::TIME] = t;
        for a in 0..n {
            row[layout.path(a)] = self.r0[a];
        }
        for i in 0..layout.agents {
            for a in 0..n {
                let k = i * n + a;
                row[layout.position(i, a)] = positions[k];
                row[layout.velocity(i, a)] = velocities[k];
                row[layout.control(i, a)] = controls[k];
                if let (Some(cr), Some(cz)) =
                    (layout.path_estimate(i, a), layout.pseudo_position(i, a))
                {
                    row[cr] = self.estimates_r[k];
                    row[cz] = self.estimates_zeta[k];
                }
            }
        }
        if let Some(bad) = row.iter().position(|x| !x.is_finite()) {
            let what = layout.headers().get(bad).cloned().unwrap_or_default();
            return Err(SimError::Diverged { time: t, what });
        }
        fill_metrics_with(&layout, &self.offsets, row, &mut self.metrics);
        Ok(())
    }
}

/// Stage buffers of the continuous-feedback RK4 step.
struct Feedback {
    p: Vec<f64>,
    v: Vec<f64>,
    u: Vec<f64>,
    kp: [Vec<f64>; 4],
    kv: [Vec<f64>; 4],
}

impl Feedback {
    fn new(len: usize) -> Self {
        let z = || vec![0.0; len];
        Self {
            p: z(),
            v: z(),
            u: z(),
            kp: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
        }
    }

    /// One RK4 step of length `dt` from `t` with the input re-evaluated at every stage.
    #[allow(clippy::too_many_arguments)]
    fn step<L: SampledLaw + ?Sized>(
        &mut self,
        plant: &mut Plant,
        law: &mut L,
        ws: &mut Workspace,
        graph_index: usize,
        sample: usize,
        t: f64,
        dt: f64,
        h: f64,
    ) -> Result<(), SimError> {
        let n = plant.dimension();
        let coeff = [0.0, 0.5, 0.5, 1.0];
        for stage in 0..4 {
            let c = coeff[stage];
            for q in 0..self.p.len() {
                let (dp, dv) = if stage == 0 {
                    (0.0, 0.0)
                } else {
                    (self.kp[stage - 1][q], self.kv[stage - 1][q])
                };
                self.p[q] = plant.positions[q] + c * dt * dp;
                self.v[q] = plant.velocities[q] + c * dt * dv;
            }
            ws.eval_path(t + c * dt);
            let ctx = SampleContext {
                sample,
                time: t + c * dt,
                sample_time: h,
                graph_index,
                graph: ws.schedule.graph(graph_index),
                positions: &self.p,
                velocities: &self.v,
                path: &ws.r0,
                path_velocity: &ws.r0_dot,
                path_acceleration: &ws.r0_ddot,
            };
            law.sample(&ctx, &mut self.u)?;
            for q in 0..self.p.len() {
                self.kp[stage][q] = self.v[q];
                self.kv[stage][q] = plant.acceleration(q / n, self.p[q], self.v[q], self.u[q]);
            }
        }
        for q in 0..self.p.len() {
            plant.positions[q] += dt / 6.0
                * (self.kp[0][q] + 2.0 * self.kp[1][q] + 2.0 * self.kp[2][q] + self.kp[3][q]);
            plant.velocities[q] += dt / 6.0
                * (self.kv[0][q] + 2.0 * self.kv[1][q] + 2.0 * self.kv[2][q] + self.kv[3][q]);
        }
        Ok(())
    }
}

/// Runs `law` on the true agents of `config` over the horizon.
///
/// `progress` is called with the completed fraction about a hundred times per run.
///
/// # Errors
/// [`SimError::Config`] for an invalid config, [`SimError::Budget`] for a run whose
/// trace or work exceeds the budget ([`crate::budget::check`]), [`SimError::Controller`]
/// if a controller rejects a sample, [`SimError::Diverged`] if the state becomes
/// non-finite.
pub fn simulate<L: SampledLaw + ?Sized>(
    config: &SimConfig,
    law: &mut L,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, SimError> {
    config.validate()?;
    crate::budget::check(config, law.has_estimates(), law.continuous_feedback())?;
    let started = Instant::now();
    let (n, agents) = (config.dimension, config.agents());
    let mut ws = Workspace::new(config, law.has_estimates());
    let mut plant = Plant::new(
        n,
        config.true_parameters.clone(),
        flatten(&config.initial_positions),
        flatten(&config.initial_velocities),
    );
    let mut controls = vec![0.0; n * agents];
    let h = config.sample_time;
    let steps = config.plant_steps_per_sample;
    let dt = h / steps as f64;
    let samples = config.samples();
    let every = config.record_every();
    let stride = (samples / 100).max(1);
    let mut feedback = Feedback::new(n * agents);
    for k in 0..samples {
        let t = k as f64 * h;
        ws.eval_path(t);
        let graph_index = ws.schedule.index_at_sample(k);
        let recording = k % every == 0;
        if recording && ws.layout.estimates {
            law.estimates_into(&mut ws.estimates_r, &mut ws.estimates_zeta);
        }
        {
            let ctx = SampleContext {
                sample: k,
                time: t,
                sample_time: h,
                graph_index,
                graph: ws.schedule.graph(graph_index),
                positions: &plant.positions,
                velocities: &plant.velocities,
                path: &ws.r0,
                path_velocity: &ws.r0_dot,
                path_acceleration: &ws.r0_ddot,
            };
            law.sample(&ctx, &mut controls)?;
        }
        if recording {
            ws.record(t, &plant.positions, &plant.velocities, &controls)?;
        }
        if law.continuous_feedback() {
            for s in 0..steps {
                let ts = t + s as f64 * dt;
                feedback.step(&mut plant, law, &mut ws, graph_index, k, ts, dt, h)?;
            }
        } else {
            for _ in 0..steps {
                plant.rk4_step(&controls, dt);
            }
        }
        if k % stride == 0 {
            progress(k as f64 / samples as f64);
        }
    }
    let t_end = samples as f64 * h;
    ws.eval_path(t_end);
    if ws.layout.estimates {
        law.estimates_into(&mut ws.estimates_r, &mut ws.estimates_zeta);
    }
    ws.record(t_end, &plant.positions, &plant.velocities, &controls)?;
    progress(1.0);
    let summary = Summary::of(&ws.trace);
    Ok(Run {
        name: config.name.clone(),
        trace: ws.trace,
        summary,
        samples,
        wall_time: started.elapsed(),
    })
}
