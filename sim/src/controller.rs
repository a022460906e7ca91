//! The per-agent controller interface and the reference sampled-data controller.
//!
//! [`AgentController`] is what the simulator drives: each sample it hands the agent its
//! measured velocity and the messages it heard ([`Neighbour`]), gets back the control
//! input, and reads the agent's broadcast ([`Broadcast`], `(r_i, ζ_i)`) for its
//! neighbours' next sample.
//!
//! [`ReferenceController`] implements the discrete law of [`coreg_design::discrete`]
//! directly from the design matrices with dense, dynamically sized linear algebra:
//! `E(h) = e^{Ξ h}` comes from a matrix exponential, the observer's coupling response
//! `∫_0^h e^{(Ξ − μ d_i L Π) s} ds` from the Van Loan block `[[Ξ − μ d_i L Π, I], [0, 0]] h`
//! (nalgebra's Padé scaling-and-squaring) and the estimator's `φ = −expm1(−μ' d'_i h)/(μ' d'_i)`
//! from the closed form — not from the Taylor scaling-and-squaring and polynomials the
//! generated code uses, so agreement between the two is a real check of the generated
//! arithmetic. The matrices are computed when `dt` or the agent's link weights change
//! (cached otherwise) and stored as flat row-major arrays with preallocated scratch, so
//! a step with the same `dt` and weights as the previous one allocates nothing.
//!
//! `Box<dyn AgentController>` is itself an [`AgentController`], so controllers of
//! different types can be driven side by side.

use crate::dense::Dense;
use coreg_design::design::Design;
use coreg_design::linalg::expm;
use faer::Mat;
use std::sync::Arc;

/// One message heard this sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Neighbour<'a> {
    /// From the leader (node 0): the path value `r_0`.
    Leader {
        /// Link weight `a_i0 > 0`.
        weight: f64,
        /// `r_0` at this sample (n entries).
        path: &'a [f64],
    },
    /// From agent j.
    Agent {
        /// Link weight `a_ij > 0`.
        weight: f64,
        /// The sender's path estimate `r_j` (n entries).
        path_estimate: &'a [f64],
        /// The sender's pseudo position `ζ_j` (n entries).
        pseudo_position: &'a [f64],
        /// The measured relative position `p_j − p_i` (n entries).
        relative_position: &'a [f64],
    },
}

/// What an agent broadcasts: `(r_i, ζ_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Broadcast {
    /// Path estimate `r_i = Π η_i`.
    pub path_estimate: Vec<f64>,
    /// Pseudo position `ζ_i`.
    pub pseudo_position: Vec<f64>,
}

/// The compensator state `(η_i, ζ_i, z_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CompensatorState {
    /// Observer state η_i, n(m+1) entries (axis-major).
    pub eta: Vec<f64>,
    /// Pseudo position ζ_i, n entries.
    pub zeta: Vec<f64>,
    /// Internal-model state z_i, n(m+1) entries (axis-major).
    pub z: Vec<f64>,
}

/// Why a controller refused a sample (its state is left unchanged).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StepRejected(pub String);

/// A per-agent controller the simulator can drive.
///
/// Controllers are `Send`: large swarms are stepped on several threads (each agent on
/// one thread per sample, see [`crate::distributed::Distributed`]).
///
/// The hot-path methods write into caller-provided slices of length n so that a
/// simulation loop allocates nothing per sample.
pub trait AgentController: Send {
    /// Writes the current broadcast `(r_i, ζ_i)` into `path_estimate` and `pseudo_position`.
    fn broadcast_into(&self, path_estimate: &mut [f64], pseudo_position: &mut [f64]);
    /// The current compensator state (allocates; for inspection, not the hot path).
    fn state(&self) -> CompensatorState;
    /// One sample: writes `u_i` (held by the plant until the next sample) into `control`
    /// and advances the compensator by `dt`.
    ///
    /// # Errors
    /// [`StepRejected`] for non-finite inputs or `dt ≤ 0`; the state is unchanged.
    fn step(
        &mut self,
        velocity: &[f64],
        neighbours: &[Neighbour<'_>],
        dt: f64,
        control: &mut [f64],
    ) -> Result<(), StepRejected>;

    /// The current broadcast as owned vectors.
    fn broadcast(&self) -> Broadcast {
        let n = self.state().zeta.len();
        let mut b = Broadcast {
            path_estimate: vec![0.0; n],
            pseudo_position: vec![0.0; n],
        };
        self.broadcast_into(&mut b.path_estimate, &mut b.pseudo_position);
        b
    }
}

impl<T: AgentController + ?Sized> AgentController for Box<T> {
    fn broadcast_into(&self, path_estimate: &mut [f64], pseudo_position: &mut [f64]) {
        (**self).broadcast_into(path_estimate, pseudo_position);
    }

    fn state(&self) -> CompensatorState {
        (**self).state()
    }

    fn step(
        &mut self,
        velocity: &[f64],
        neighbours: &[Neighbour<'_>],
        dt: f64,
        control: &mut [f64],
    ) -> Result<(), StepRejected> {
        (**self).step(velocity, neighbours, dt, control)
    }
}

/// The sample-time-dependent transition matrices, with the step they were built for.
#[derive(Debug, Clone, PartialEq)]
struct Transitions {
    dt: f64,
    /// `e^{Ξ h}`.
    e_obs: Dense,
    /// `e^{𝒢1 h}`.
    e_im: Dense,
    /// `(∫_0^h e^{𝒢1 s} ds) 𝒢2`.
    g_im: Dense,
}

/// The observer's coupling response for one step and total link weight d_i.
#[derive(Debug, Clone, PartialEq)]
struct ObserverCoupling {
    dt: f64,
    degree: f64,
    /// `μ Ψ_i(h) L` with `Ψ_i(h) = ∫_0^h e^{(Ξ − μ d_i L Π) s} ds`.
    gain: Dense,
}

/// `μ Ψ_i(h) L` (module docs), from the Van Loan block exponential.
fn observer_coupling(
    big_xi: &Mat<f64>,
    observer_gain: &Mat<f64>,
    own_coupling: &Mat<f64>,
    mu: f64,
    degree: f64,
    h: f64,
) -> ObserverCoupling {
    let a = big_xi - own_coupling * (mu * degree);
    let (_, integral) = zoh_pair(&a, h);
    ObserverCoupling {
        dt: h,
        degree,
        gain: Dense::from_mat(&(&integral * observer_gain * mu)),
    }
}

/// `μ' φ(μ' d'_i, h)` with `φ(c, h) = (1 − e^{−c h})/c` (`h` for c = 0), in closed form.
fn estimator_coupling(mu_prime: f64, degree: f64, h: f64) -> f64 {
    let c = mu_prime * degree;
    if c == 0.0 {
        mu_prime * h
    } else {
        -mu_prime * (-c * h).exp_m1() / c
    }
}

/// The discrete law on dense design matrices (see the module docs).
///
/// After construction a step allocates nothing unless `dt` differs from the previous
/// step's (then the transition matrices are recomputed from matrix exponentials).
#[derive(Debug, Clone)]
pub struct ReferenceController {
    n: usize,
    // Read-only tables are behind `Arc`s so that agents with bit-identical tables can
    // share one copy ([`ReferenceController::share_tables`]): a swarm's working set
    // then fits the caches.
    big_xi: Arc<Mat<f64>>,
    observer_gain: Arc<Mat<f64>>,
    stacked_g1: Arc<Mat<f64>>,
    stacked_g2: Arc<Mat<f64>>,
    big_pi: Arc<Dense>,
    /// `L Π`, the direction of the agent's own observer coupling.
    own_coupling: Arc<Mat<f64>>,
    k1: Arc<Dense>,
    k2: Arc<Dense>,
    mu: f64,
    mu_prime: f64,
    /// n(m + 1).
    nz: usize,
    /// The agent's state, offset and scratch in one allocation (so a step touches a
    /// few adjacent cache lines), in the order of [`AgentBuffers`].
    buffers: Vec<f64>,
    transitions: Arc<Transitions>,
    coupling: Arc<ObserverCoupling>,
    /// `(dt, d'_i, μ' φ)` of the last step: φ needs an `expm1`, recomputed only when
    /// the sample time or the agent-link degree changes (same function, same bits).
    estimator: (f64, f64, f64),
}

/// `(e^{A h}, ∫_0^h e^{A s} ds)` from the Van Loan block exponential.
fn zoh_pair(a: &Mat<f64>, h: f64) -> (Mat<f64>, Mat<f64>) {
    let k = a.nrows();
    let big = Mat::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
        (true, true) => a[(i, j)] * h,
        (true, false) if i + k == j => h,
        _ => 0.0,
    });
    let e = expm(big.as_ref());
    (
        e.as_ref().submatrix(0, 0, k, k).to_owned(),
        e.as_ref().submatrix(0, k, k, k).to_owned(),
    )
}

fn transitions(
    big_xi: &Mat<f64>,
    stacked_g1: &Mat<f64>,
    stacked_g2: &Mat<f64>,
    h: f64,
) -> Transitions {
    let (e_obs, _) = zoh_pair(big_xi, h);
    let (e_im, f_im) = zoh_pair(stacked_g1, h);
    Transitions {
        dt: h,
        e_obs: Dense::from_mat(&e_obs),
        e_im: Dense::from_mat(&e_im),
        g_im: Dense::from_mat(&(&f_im * stacked_g2)),
    }
}

impl ReferenceController {
    /// The controller of agent `agent` (1-based) with initial compensator state.
    ///
    /// Returns `None` if `agent` is out of range or a state vector has the wrong length.
    pub fn new(design: &Design, agent: usize, initial: &CompensatorState) -> Option<Self> {
        let d = design.agents.get(agent.checked_sub(1)?)?;
        let n = design.dimension;
        let nz = n * (design.order + 1);
        if initial.eta.len() != nz || initial.zeta.len() != n || initial.z.len() != nz {
            return None;
        }
        let offset = design.offsets.get(agent - 1)?.clone();
        if offset.len() != n {
            return None;
        }
        let h = if design.sample_time.is_finite() && design.sample_time > 0.0 {
            design.sample_time
        } else {
            1e-3
        };
        let transitions = transitions(
            &design.exosystem.big_xi,
            &design.internal_model.stacked_g1,
            &design.internal_model.stacked_g2,
            h,
        );
        let own_coupling = &design.observer_gain * &design.exosystem.big_pi;
        let coupling = observer_coupling(
            &design.exosystem.big_xi,
            &design.observer_gain,
            &own_coupling,
            design.observer_mu,
            0.0,
            h,
        );
        Some(Self {
            n,
            big_xi: Arc::new(design.exosystem.big_xi.clone()),
            observer_gain: Arc::new(design.observer_gain.clone()),
            stacked_g1: Arc::new(design.internal_model.stacked_g1.clone()),
            stacked_g2: Arc::new(design.internal_model.stacked_g2.clone()),
            big_pi: Arc::new(Dense::from_mat(&design.exosystem.big_pi)),
            own_coupling: Arc::new(own_coupling),
            k1: Arc::new(Dense::from_mat(&d.state_gain())),
            k2: Arc::new(Dense::from_mat(&d.compensator_gain())),
            mu: design.observer_mu,
            mu_prime: design.estimator_mu,
            nz,
            buffers: AgentBuffers::initial(initial, &offset),
            transitions: Arc::new(transitions),
            coupling: Arc::new(coupling),
            estimator: (f64::NAN, f64::NAN, f64::NAN),
        })
    }
}

/// The slices of [`ReferenceController`]'s single buffer, in storage order.
struct AgentBuffers<'a> {
    eta: &'a mut [f64],
    zeta: &'a mut [f64],
    z: &'a mut [f64],
    r: &'a mut [f64],
    obs: &'a mut [f64],
    est: &'a mut [f64],
    x_hat: &'a mut [f64],
    e_hat: &'a mut [f64],
    tmp: &'a mut [f64],
    offset: &'a mut [f64],
}

impl<'a> AgentBuffers<'a> {
    /// Entries of the buffer for dimension n and `nz` = n(m + 1).
    fn len(n: usize, nz: usize) -> usize {
        3 * nz + 8 * n
    }

    /// The buffer with the initial state and the formation offset, scratch zeroed
    /// (lengths checked by the caller).
    fn initial(initial: &CompensatorState, offset: &[f64]) -> Vec<f64> {
        let (n, nz) = (initial.zeta.len(), initial.eta.len());
        let mut buffers = vec![0.0; Self::len(n, nz)];
        let parts = AgentBuffers::split(&mut buffers, n, nz);
        parts.eta.copy_from_slice(&initial.eta);
        parts.zeta.copy_from_slice(&initial.zeta);
        parts.z.copy_from_slice(&initial.z);
        parts.offset.copy_from_slice(offset);
        buffers
    }

    /// Splits a buffer of [`AgentBuffers::len`] entries.
    #[inline]
    fn split(buffers: &'a mut [f64], n: usize, nz: usize) -> Self {
        let (eta, rest) = buffers.split_at_mut(nz);
        let (zeta, rest) = rest.split_at_mut(n);
        let (z, rest) = rest.split_at_mut(nz);
        let (r, rest) = rest.split_at_mut(n);
        let (obs, rest) = rest.split_at_mut(n);
        let (est, rest) = rest.split_at_mut(n);
        let (x_hat, rest) = rest.split_at_mut(2 * n);
        let (e_hat, rest) = rest.split_at_mut(n);
        let (tmp, offset) = rest.split_at_mut(nz);
        Self {
            eta,
            zeta,
            z,
            r,
            obs,
            est,
            x_hat,
            e_hat,
            tmp,
            offset,
        }
    }
}

/// Distinct tables kept per kind by [`ReferenceController::share_tables`] (bounds its
/// comparisons to `N × SHARED_TABLES_MAX` per kind).
const SHARED_TABLES_MAX: usize = 64;

/// Replaces `item` by an earlier bit-identical entry of `pool`, or adds it to `pool`.
fn intern<T>(pool: &mut Vec<Arc<T>>, item: &mut Arc<T>, same: impl Fn(&T, &T) -> bool) {
    if let Some(found) = pool.iter().find(|p| same(p, item)) {
        *item = Arc::clone(found);
    } else if pool.len() < SHARED_TABLES_MAX {
        pool.push(Arc::clone(item));
    }
}

/// Same shape and the same bits in every entry.
fn same_mat(a: &Mat<f64>, b: &Mat<f64>) -> bool {
    a.nrows() == b.nrows()
        && a.ncols() == b.ncols()
        && (0..a.nrows())
            .all(|i| (0..a.ncols()).all(|j| a[(i, j)].to_bits() == b[(i, j)].to_bits()))
}

impl ReferenceController {
    /// Makes the controllers share one copy of every read-only table (design matrices,
    /// gains, transition and coupling matrices) that is bit-identical between them.
    ///
    /// Results do not change (a shared table has the same bits as the copy it
    /// replaces, and a controller that recomputes a table gets its own); only the
    /// memory the swarm's steps touch shrinks, so that a large swarm's tables stay in
    /// the caches.
    /// `(η, ζ, z)`, read-only.
    fn state_parts(&self) -> (&[f64], &[f64], &[f64]) {
        let (n, nz) = (self.n, self.nz);
        let (eta, rest) = self.buffers.split_at(nz);
        let (zeta, rest) = rest.split_at(n);
        (eta, zeta, &rest[..nz])
    }

    pub fn share_tables(controllers: &mut [ReferenceController]) {
        let (mut mats, mut dense, mut transitions, mut couplings) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let same_t = |a: &Transitions, b: &Transitions| {
            a.dt.to_bits() == b.dt.to_bits()
                && a.e_obs.same_bits(&b.e_obs)
                && a.e_im.same_bits(&b.e_im)
                && a.g_im.same_bits(&b.g_im)
        };
        let same_c = |a: &ObserverCoupling, b: &ObserverCoupling| {
            a.dt.to_bits() == b.dt.to_bits()
                && a.degree.to_bits() == b.degree.to_bits()
                && a.gain.same_bits(&b.gain)
        };
        for c in controllers {
            for m in [
                &mut c.big_xi,
                &mut c.observer_gain,
                &mut c.stacked_g1,
                &mut c.stacked_g2,
                &mut c.own_coupling,
            ] {
                intern(&mut mats, m, same_mat);
            }
            for d in [&mut c.big_pi, &mut c.k1, &mut c.k2] {
                intern(&mut dense, d, Dense::same_bits);
            }
            intern(&mut transitions, &mut c.transitions, same_t);
            intern(&mut couplings, &mut c.coupling, same_c);
        }
    }
}

impl AgentController for ReferenceController {
    fn broadcast_into(&self, path_estimate: &mut [f64], pseudo_position: &mut [f64]) {
        let (eta, zeta, _) = self.state_parts();
        self.big_pi.apply(eta, path_estimate, true);
        for (p, z) in pseudo_position.iter_mut().zip(zeta) {
            *p = *z;
        }
    }

    fn state(&self) -> CompensatorState {
        CompensatorState {
            eta: self.state_parts().0.to_vec(),
            zeta: self.state_parts().1.to_vec(),
            z: self.state_parts().2.to_vec(),
        }
    }

    fn step(
        &mut self,
        velocity: &[f64],
        neighbours: &[Neighbour<'_>],
        dt: f64,
        control: &mut [f64],
    ) -> Result<(), StepRejected> {
        let n = self.n;
        if control.len() != n {
            return Err(StepRejected(format!(
                "control buffer must have {n} entries"
            )));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(StepRejected(format!(
                "sample time must be finite and > 0, got {dt}"
            )));
        }
        let finite = |v: &[f64]| v.len() == n && v.iter().all(|x| x.is_finite());
        if !finite(velocity) {
            return Err(StepRejected("velocity: wrong length or non-finite".into()));
        }
        // Validate every message before touching any state.
        for (k, msg) in neighbours.iter().enumerate() {
            let ok = match *msg {
                Neighbour::Leader { weight, path } => weight.is_finite() && finite(path),
                Neighbour::Agent {
                    weight,
                    path_estimate,
                    pseudo_position,
                    relative_position,
                } => {
                    weight.is_finite()
                        && finite(path_estimate)
                        && finite(pseudo_position)
                        && finite(relative_position)
                }
            };
            if !ok {
                return Err(StepRejected(format!("message {k}: non-finite")));
            }
        }
        if self.transitions.dt != dt {
            self.transitions = Arc::new(transitions(
                &self.big_xi,
                &self.stacked_g1,
                &self.stacked_g2,
                dt,
            ));
        }
        let AgentBuffers {
            eta,
            zeta,
            z,
            r,
            obs,
            est,
            x_hat,
            e_hat,
            tmp,
            offset,
        } = AgentBuffers::split(&mut self.buffers, n, self.nz);
        self.big_pi.apply(eta, r, true);
        obs.iter_mut().for_each(|x| *x = 0.0);
        est.iter_mut().for_each(|x| *x = 0.0);
        // d_i (every link, leader included) and d'_i (agent links) of this sample.
        let mut observer_degree = 0.0;
        let mut estimator_degree = 0.0;
        for msg in neighbours {
            match *msg {
                Neighbour::Leader { weight, path } => {
                    observer_degree += weight;
                    for a in 0..n {
                        obs[a] += weight * (path[a] - r[a]);
                    }
                }
                Neighbour::Agent {
                    weight,
                    path_estimate,
                    pseudo_position,
                    relative_position,
                } => {
                    observer_degree += weight;
                    estimator_degree += weight;
                    for a in 0..n {
                        obs[a] += weight * (path_estimate[a] - r[a]);
                        est[a] += weight * (pseudo_position[a] - zeta[a] - relative_position[a]);
                    }
                }
            }
        }
        for a in 0..n {
            e_hat[a] = zeta[a] - r[a] - offset[a];
            x_hat[a] = zeta[a];
            x_hat[n + a] = velocity[a];
        }
        // u = K1 col(ζ, v) + K2 z, from the state at t_k.
        self.k1.apply(x_hat, control, true);
        self.k2.apply(z, control, false);
        if self.coupling.dt != dt || self.coupling.degree != observer_degree {
            self.coupling = Arc::new(observer_coupling(
                &self.big_xi,
                &self.observer_gain,
                &self.own_coupling,
                self.mu,
                observer_degree,
                dt,
            ));
        }
        if self.estimator.0 != dt || self.estimator.1 != estimator_degree {
            self.estimator = (
                dt,
                estimator_degree,
                estimator_coupling(self.mu_prime, estimator_degree, dt),
            );
        }
        let estimator_gain = self.estimator.2;
        let t = &self.transitions;
        // η ← E η + μ Ψ_i L Σ a_ij (r_j − r_i)
        tmp.copy_from_slice(eta);
        t.e_obs.apply(tmp, eta, true);
        self.coupling.gain.apply(obs, eta, false);
        // ζ ← ζ + h v + μ' φ Σ a_ij (ζ_j − ζ_i − p_ji)
        for a in 0..n {
            zeta[a] += dt * velocity[a] + estimator_gain * est[a];
        }
        // z ← E z + g ê
        tmp.copy_from_slice(z);
        t.e_im.apply(tmp, z, true);
        t.g_im.apply(e_hat, z, false);
        Ok(())
    }
}
