//! The continuous-time reference: the compensator ODEs (12), (15), (27) integrated
//! jointly with the true plant by fixed-step RK4, over the same network and sensors
//! ([`simulate_continuous`]).
//!
//! This is the paper's scheme *without* sampling: the whole swarm's state
//! `col(p_i, v_i, η_i, ζ_i, z_i)_{i=1..N}` is one ODE,
//!
//! ```text
//! p_i' = v_i,   v_i' = γ_i1 p_i + γ_i2 v_i + γ_i3 u_i,   u_i = K_i1 col(ζ_i, v_i^m) + K_i2 z_i
//! η_i' = Ξ η_i + μ L Σ_{j=0..N} a_ij (r_j − r_i),          r_i = Π η_i, r_0 = r_0(t) exact
//! ζ_i' = v_i^m + μ' Σ_{j=1..N} a_ij (ζ_j − ζ_i − p_ji^m)
//! z_i' = 𝒢1 z_i + 𝒢2 (ζ_i − r_i − r_fi)
//! ```
//!
//! integrated with RK4 steps of `h / plant_steps_per_sample` (h the scenario's sample
//! time). A step never straddles a switch: it is split at the switch instant, so the
//! graph is constant on every RK4 step. Measurement noise (`v^m`, `p_ji^m`, same model as
//! [`crate::distributed`]) is drawn at each sample instant and at each switch, and held
//! in between (the continuous model has no natural noise bandwidth; holding it for one
//! sample matches the sampled-data runs). Rows are recorded at the same instants as the
//! sampled-data engine, so the two traces compare row by row; the difference is the
//! effect of sampling.

use crate::config::SimConfig;
use crate::dense::Dense;
use crate::distributed::{check_design, initial_compensator_states};
use crate::engine::{flatten, Run, Workspace};
use crate::error::SimError;
use crate::metrics::Summary;
use crate::plant::Plant;
use crate::rng::{streams, Rng};
use crate::schedule::CompiledGraph;
use coreg_design::design::Design;
use std::time::Instant;

/// Per-agent matrices of the continuous compensator.
struct Model {
    n: usize,
    nk: usize,
    big_xi: Dense,
    big_pi: Dense,
    gain_mu: Dense,
    g1: Dense,
    g2: Dense,
    k1: Vec<Dense>,
    k2: Vec<Dense>,
    mu_prime: f64,
    offsets: Vec<f64>,
}

impl Model {
    /// Slots of agent i's state: p, v, η, ζ, z.
    fn stride(&self) -> usize {
        3 * self.n + 2 * self.nk
    }
}

/// Scratch buffers of the derivative.
struct Scratch {
    r: Vec<f64>,
    obs: Vec<f64>,
    est: Vec<f64>,
    xhat: Vec<f64>,
    u: Vec<f64>,
    ehat: Vec<f64>,
}

/// Held noise: velocity per agent (N·n) and relative position per link slot
/// (N · max_degree · n).
struct Noise {
    velocity: Vec<f64>,
    relative: Vec<f64>,
    degree: usize,
}

#[allow(clippy::too_many_arguments)]
fn derivative(
    model: &Model,
    plant: &Plant,
    graph: &CompiledGraph,
    r0: &[f64],
    noise: &Noise,
    x: &[f64],
    dx: &mut [f64],
    s: &mut Scratch,
    controls: Option<&mut [f64]>,
) {
    let (n, nk, st) = (model.n, model.nk, model.stride());
    let agents = plant.agents();
    let mut controls = controls;
    for i in 0..agents {
        let xi = &x[i * st..(i + 1) * st];
        let (p, rest) = xi.split_at(n);
        let (v, rest) = rest.split_at(n);
        let (eta, rest) = rest.split_at(nk);
        let (zeta, z) = rest.split_at(n);
        model.big_pi.apply(eta, &mut s.r, true);
        s.obs.iter_mut().for_each(|o| *o = 0.0);
        s.est.iter_mut().for_each(|o| *o = 0.0);
        let (sources, weights) = graph.incoming(i + 1);
        for (slot, (&j, &w)) in sources.iter().zip(weights).enumerate() {
            if j == 0 {
                for a in 0..n {
                    s.obs[a] += w * (r0[a] - s.r[a]);
                }
            } else {
                let xj = &x[(j - 1) * st..j * st];
                let (pj, eta_j, zeta_j) = (
                    &xj[..n],
                    &xj[2 * n..2 * n + nk],
                    &xj[2 * n + nk..3 * n + nk],
                );
                for a in 0..n {
                    // r_j = Π η_j: slot 0 of each axis block.
                    let rj: f64 = model.big_pi_row(a, eta_j);
                    s.obs[a] += w * (rj - s.r[a]);
                    let pji = pj[a] - p[a] + noise.relative[(i * noise.degree + slot) * n + a];
                    s.est[a] += w * (zeta_j[a] - zeta[a] - pji);
                }
            }
        }
        for a in 0..n {
            s.xhat[a] = zeta[a];
            s.xhat[n + a] = v[a] + noise.velocity[i * n + a];
            s.ehat[a] = zeta[a] - s.r[a] - model.offsets[i * n + a];
        }
        model.k1[i].apply(&s.xhat, &mut s.u, true);
        model.k2[i].apply(z, &mut s.u, false);
        if let Some(c) = controls.as_deref_mut() {
            c[i * n..(i + 1) * n].copy_from_slice(&s.u);
        }
        let d = &mut dx[i * st..(i + 1) * st];
        let (dp, rest) = d.split_at_mut(n);
        let (dv, rest) = rest.split_at_mut(n);
        let (deta, rest) = rest.split_at_mut(nk);
        let (dzeta, dz) = rest.split_at_mut(n);
        for a in 0..n {
            dp[a] = v[a];
            dv[a] = plant.acceleration(i, p[a], v[a], s.u[a]);
            dzeta[a] = s.xhat[n + a] + model.mu_prime * s.est[a];
        }
        model.big_xi.apply(eta, deta, true);
        model.gain_mu.apply(&s.obs, deta, false);
        model.g1.apply(z, dz, true);
        model.g2.apply(&s.ehat, dz, false);
    }
}

impl Model {
    fn big_pi_row(&self, a: usize, eta: &[f64]) -> f64 {
        let mut out = [0.0];
        // Row a of Π applied to η (Π is n × nk).
        self.big_pi.apply_row(a, eta, &mut out);
        out[0]
    }
}

/// Buffers of a recorded row.
struct Recorder {
    tmp: Vec<f64>,
    positions: Vec<f64>,
    velocities: Vec<f64>,
}

impl Recorder {
    /// Records the row at `t` (the inputs are those the law applies at `t`).
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        model: &Model,
        plant: &Plant,
        ws: &mut Workspace,
        x: &[f64],
        t: f64,
        controls: &mut [f64],
        noise: &Noise,
        scratch: &mut Scratch,
    ) -> Result<(), SimError> {
        let (n, nk, st) = (model.n, model.nk, model.stride());
        ws.eval_path(t);
        let graph = ws.schedule.graph(ws.schedule.index_at_time(t));
        derivative(
            model,
            plant,
            graph,
            &ws.r0,
            noise,
            x,
            &mut self.tmp,
            scratch,
            Some(controls),
        );
        for i in 0..plant.agents() {
            let xi = &x[i * st..(i + 1) * st];
            self.positions[i * n..(i + 1) * n].copy_from_slice(&xi[..n]);
            self.velocities[i * n..(i + 1) * n].copy_from_slice(&xi[n..2 * n]);
            model.big_pi.apply(
                &xi[2 * n..2 * n + nk],
                &mut ws.estimates_r[i * n..(i + 1) * n],
                true,
            );
            ws.estimates_zeta[i * n..(i + 1) * n].copy_from_slice(&xi[2 * n + nk..3 * n + nk]);
        }
        ws.record(t, &self.positions, &self.velocities, controls)
    }
}

fn draw_noise(
    noise: &mut Noise,
    config: &SimConfig,
    graph: &CompiledGraph,
    vrng: &mut Rng,
    prng: &mut Rng,
) {
    let (nv, np) = (config.velocity_noise, config.relative_position_noise);
    if nv > 0.0 {
        noise
            .velocity
            .iter_mut()
            .for_each(|x| *x = vrng.uniform(-nv, nv));
    }
    if np > 0.0 {
        let n = config.dimension;
        for i in 0..config.agents() {
            let links = graph.incoming(i + 1).0.len();
            for x in &mut noise.relative[i * noise.degree * n..(i * noise.degree + links) * n] {
                *x = prng.uniform(-np, np);
            }
        }
    }
}

/// Runs the continuous-time scheme of `design` on the true agents of `config`.
///
/// # Errors
/// [`SimError::Config`] for an invalid config or a design that does not fit it,
/// [`SimError::Budget`] for a run above the budget ([`crate::budget::check`]; every RK4
/// stage evaluates the compensators), [`SimError::Diverged`] if the state becomes
/// non-finite.
pub fn simulate_continuous(
    config: &SimConfig,
    design: &Design,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, SimError> {
    config.validate()?;
    crate::budget::check(config, true, true)?;
    check_design(design, config)?;
    let started = Instant::now();
    let (n, agents) = (config.dimension, config.agents());
    let nk = n * (config.order() + 1);
    let model = Model {
        n,
        nk,
        big_xi: Dense::from_mat(&design.exosystem.big_xi),
        big_pi: Dense::from_mat(&design.exosystem.big_pi),
        gain_mu: Dense::from_mat(&(&design.observer_gain * design.observer_mu)),
        g1: Dense::from_mat(&design.internal_model.stacked_g1),
        g2: Dense::from_mat(&design.internal_model.stacked_g2),
        k1: design
            .agents
            .iter()
            .map(|a| Dense::from_mat(&a.state_gain()))
            .collect(),
        k2: design
            .agents
            .iter()
            .map(|a| Dense::from_mat(&a.compensator_gain()))
            .collect(),
        mu_prime: design.estimator_mu,
        offsets: flatten(&config.offsets),
    };
    let st = model.stride();
    let plant = Plant::new(n, config.true_parameters.clone(), Vec::new(), Vec::new());
    let mut ws = Workspace::new(config, true);
    let mut x = vec![0.0; agents * st];
    for (i, s0) in initial_compensator_states(config).iter().enumerate() {
        let xi = &mut x[i * st..(i + 1) * st];
        xi[..n].copy_from_slice(&config.initial_positions[i]);
        xi[n..2 * n].copy_from_slice(&config.initial_velocities[i]);
        xi[2 * n..2 * n + nk].copy_from_slice(&s0.eta);
        xi[2 * n + nk..3 * n + nk].copy_from_slice(&s0.zeta);
        xi[3 * n + nk..].copy_from_slice(&s0.z);
    }
    let mut scratch = Scratch {
        r: vec![0.0; n],
        obs: vec![0.0; n],
        est: vec![0.0; n],
        xhat: vec![0.0; 2 * n],
        u: vec![0.0; n],
        ehat: vec![0.0; n],
    };
    let degree = ws.schedule.max_in_degree().max(1);
    let mut noise = Noise {
        velocity: vec![0.0; agents * n],
        relative: vec![0.0; agents * degree * n],
        degree,
    };
    let mut vrng = Rng::stream(config.seed, streams::VELOCITY_NOISE);
    let mut prng = Rng::stream(config.seed, streams::RELATIVE_POSITION_NOISE);
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) =
        (x.clone(), x.clone(), x.clone(), x.clone(), x.clone());
    let mut controls = vec![0.0; agents * n];
    let h = config.sample_time;
    let samples = config.samples();
    let every = config.record_every();
    let stride = (samples / 100).max(1);
    let sub = h / config.plant_steps_per_sample as f64;
    let mut rec = Recorder {
        tmp: x.clone(),
        positions: vec![0.0; agents * n],
        velocities: vec![0.0; agents * n],
    };
    let mut current;
    for k in 0..samples {
        let t0 = k as f64 * h;
        let t1 = (k + 1) as f64 * h;
        let gi = ws.schedule.index_at_time(t0);
        draw_noise(
            &mut noise,
            config,
            ws.schedule.graph(gi),
            &mut vrng,
            &mut prng,
        );
        current = gi;
        if k % every == 0 {
            rec.record(
                &model,
                &plant,
                &mut ws,
                &x,
                t0,
                &mut controls,
                &noise,
                &mut scratch,
            )?;
        }
        let mut t = t0;
        while t < t1 - 1e-12 * h {
            let mut te = (t + sub).min(t1);
            if t1 - te < 1e-9 * h {
                te = t1;
            }
            if let Some(ts) = ws.schedule.next_switch_in(t, te) {
                te = ts;
            }
            let gi = ws.schedule.index_at_time(t);
            if gi != current {
                draw_noise(
                    &mut noise,
                    config,
                    ws.schedule.graph(gi),
                    &mut vrng,
                    &mut prng,
                );
                current = gi;
            }
            let graph = ws.schedule.graph(gi);
            let dt = te - t;
            let path_at = |tt: f64, out: &mut Vec<f64>| ws.path.value_into(tt, out);
            let mut r0 = std::mem::take(&mut ws.r0);
            path_at(t, &mut r0);
            derivative(
                &model,
                &plant,
                graph,
                &r0,
                &noise,
                &x,
                &mut k1,
                &mut scratch,
                None,
            );
            for q in 0..x.len() {
                tmp[q] = x[q] + 0.5 * dt * k1[q];
            }
            path_at(t + 0.5 * dt, &mut r0);
            derivative(
                &model,
                &plant,
                graph,
                &r0,
                &noise,
                &tmp,
                &mut k2,
                &mut scratch,
                None,
            );
            for q in 0..x.len() {
                tmp[q] = x[q] + 0.5 * dt * k2[q];
            }
            derivative(
                &model,
                &plant,
                graph,
                &r0,
                &noise,
                &tmp,
                &mut k3,
                &mut scratch,
                None,
            );
            for q in 0..x.len() {
                tmp[q] = x[q] + dt * k3[q];
            }
            path_at(te, &mut r0);
            derivative(
                &model,
                &plant,
                graph,
                &r0,
                &noise,
                &tmp,
                &mut k4,
                &mut scratch,
                None,
            );
            for q in 0..x.len() {
                x[q] += dt / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
            }
            ws.r0 = r0;
            t = te;
        }
        if k % stride == 0 {
            progress(k as f64 / samples as f64);
        }
    }
    rec.record(
        &model,
        &plant,
        &mut ws,
        &x,
        samples as f64 * h,
        &mut controls,
        &noise,
        &mut scratch,
    )?;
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
